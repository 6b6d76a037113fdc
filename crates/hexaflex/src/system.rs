//! The linear second-order system `M ẍ + C ẋ + K x = f(t)` of a model: the platform alone on a
//! fixed base (6 DOF), or platform and free base joined by the hexapod (12 DOF).
//!
//! # DOFs
//!
//! * Fixed base: `x = x_P`, the platform's twist at the reference point `o`, DOF names `x, y, z,
//!   rx, ry, rz`.
//! * Free base: `x = [x_P; x_B]`, where `x_B` is the base body's twist, also taken at the point
//!   `o` (the material point of the base body that coincides with `o` at equilibrium), names
//!   `x, ..., rz, base_x, ..., base_rz`. Each leg's length changes by `J_i (x_P - x_B)` (the leg
//!   direction is along `p_i - b_i`, so `J_i` is the same row for both ends), hence the link
//!
//!   ```text
//!   K₁₂ = [  K  -K ]      C₁₂ = [  C  -C ]      M₁₂ = [ M_P   0  ]
//!         [ -K   K ]            [ -C   C ]            [  0   M_B ]
//!   ```
//!
//!   with `M_B` the base body's mass matrix at `o`, plus the struts' small-motion mass matrix
//!   in `[x_P; x_B]` (its off-diagonal blocks couple the two bodies; [`crate::assembled`]).
//!   The system has six rigid-body modes.
//!
//! * Free base with flexible appendages (`[[appendages]]`): the modal coordinates of each
//!   appendage follow, named `<name>_q<j>`, coupled to the base in hybrid coordinates (see
//!   [`crate::spacecraft`]).
//!
//! Forces `f` are the wrenches at `o` on each body (force, moment about `o`), in `{P}` axes.

use nalgebra::DMatrix;

use crate::analysis::to_dynamic;
use crate::math::Mat6;
use crate::model::{Base, Model};
use crate::modes::{Modes, ModesError};
use crate::stiffness::DOF_NAMES;

/// Why matrices do not form a linear system.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SystemError {
    /// The matrices or the DOF names disagree in size.
    #[error("system matrices must be square and of one size, with one name per DOF ({detail})")]
    Shape {
        /// What disagreed.
        detail: String,
    },
}

/// `M ẍ + C ẋ + K x = f(t)`, with named DOFs.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearSystem {
    mass: DMatrix<f64>,
    damping: DMatrix<f64>,
    stiffness: DMatrix<f64>,
    dofs: Vec<String>,
}

impl LinearSystem {
    /// A system from its matrices (SI units) and DOF names.
    pub fn try_new(
        mass: DMatrix<f64>,
        damping: DMatrix<f64>,
        stiffness: DMatrix<f64>,
        dofs: Vec<String>,
    ) -> Result<Self, SystemError> {
        let n = dofs.len();
        for (name, m) in [
            ("mass", &mass),
            ("damping", &damping),
            ("stiffness", &stiffness),
        ] {
            if m.shape() != (n, n) {
                return Err(SystemError::Shape {
                    detail: format!("{name} is {}x{}, {n} DOF names", m.nrows(), m.ncols()),
                });
            }
        }
        Ok(Self {
            mass,
            damping,
            stiffness,
            dofs,
        })
    }

    /// The model's system: 6 DOF on a fixed base, 12 on a free one (see the module doc).
    pub fn of_model(model: &Model) -> Self {
        Self::of_model_with(model, &model.stiffness().matrix, &model.damping_matrix())
    }

    /// [`Self::of_model`] with the hexapod's `K` and `C` at the reference point given rather
    /// than derived from the model's legs: an as-built Monte Carlo sample's, whose factors on
    /// the legs' terms a [`Model`] does not hold ([`crate::uncertainty::general`]). Everything
    /// else (the platform's and the struts' masses, the base, the appendages) is the model's.
    pub fn of_model_with(model: &Model, k: &Mat6, c: &Mat6) -> Self {
        let k = to_dynamic(k);
        let c = to_dynamic(c);
        let names = DOF_NAMES.iter().map(|s| s.to_string());
        match model.base {
            Base::Fixed => Self {
                mass: to_dynamic(&model.mass_matrix()),
                damping: c,
                stiffness: k,
                dofs: names.collect(),
            },
            Base::Free(body) => {
                let m_b = to_dynamic(&body.mass_matrix_at(&model.reference_m));
                let struts = crate::assembled::strut_mass_matrix_two_body(
                    &model.geometry,
                    &model.legs,
                    &model.reference_m,
                );
                let platform = to_dynamic(&model.platform_mass_matrix());
                let two_body = Self {
                    mass: block_diagonal(&platform, &m_b) + struts,
                    damping: link(&c),
                    stiffness: link(&k),
                    dofs: names
                        .chain(DOF_NAMES.iter().map(|s| format!("base_{s}")))
                        .collect(),
                };
                if model.appendages.is_empty() {
                    return two_body;
                }
                let (mass, damping, stiffness, dofs) = crate::spacecraft::with_appendages(
                    &two_body,
                    &model.appendages,
                    &model.reference_m,
                    6,
                );
                Self {
                    mass,
                    damping,
                    stiffness,
                    dofs,
                }
            }
        }
    }

    /// Number of DOFs.
    pub fn len(&self) -> usize {
        self.dofs.len()
    }

    /// Whether the system has no DOF.
    pub fn is_empty(&self) -> bool {
        self.dofs.is_empty()
    }

    /// `M` (kg, kg m, kg m²).
    pub fn mass(&self) -> &DMatrix<f64> {
        &self.mass
    }

    /// `C` (N s/m, ...).
    pub fn damping(&self) -> &DMatrix<f64> {
        &self.damping
    }

    /// `K` (N/m, ...).
    pub fn stiffness(&self) -> &DMatrix<f64> {
        &self.stiffness
    }

    /// The DOF names, in order.
    pub fn dofs(&self) -> &[String] {
        &self.dofs
    }

    /// Index of a DOF by name.
    pub fn dof_index(&self, name: &str) -> Option<usize> {
        self.dofs.iter().position(|d| d == name)
    }

    /// Whether `C = 0`.
    pub fn is_undamped(&self) -> bool {
        self.damping.iter().all(|&c| c == 0.0)
    }

    /// The undamped modes of `(K, M)`.
    pub fn modes(&self) -> Result<Modes, ModesError> {
        Modes::try_new(&self.stiffness, &self.mass)
    }
}

/// `diag(a, b)`.
fn block_diagonal(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    let (n, m) = (a.nrows(), b.nrows());
    let mut out = DMatrix::zeros(n + m, n + m);
    out.view_mut((0, 0), (n, n)).copy_from(a);
    out.view_mut((n, n), (m, m)).copy_from(b);
    out
}

/// The two-body link matrix `[[A, -A], [-A, A]]`.
fn link(a: &DMatrix<f64>) -> DMatrix<f64> {
    let n = a.nrows();
    let mut out = DMatrix::zeros(2 * n, 2 * n);
    out.view_mut((0, 0), (n, n)).copy_from(a);
    out.view_mut((n, n), (n, n)).copy_from(a);
    out.view_mut((0, n), (n, n)).copy_from(&(-a));
    out.view_mut((n, 0), (n, n)).copy_from(&(-a));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::inertia::RigidBody;
    use approx::assert_relative_eq;

    #[test]
    fn a_free_base_adds_six_rigid_body_modes() {
        let mut model = Model::athena();
        let platform = model.platform;
        model.base = Base::Free(RigidBody {
            mass_kg: 1000.0,
            center_of_mass_m: nalgebra::Vector3::new(0.0, 0.0, -1.5),
            ..platform
        });
        let sys = LinearSystem::of_model(&model);
        assert_eq!(sys.len(), 12);
        assert_eq!(sys.dofs()[6], "base_x");
        let f = sys.modes().unwrap().frequencies_hz();
        assert!(f.iter().take(6).all(|&x| x == 0.0), "{f}");
        assert!(f.iter().skip(6).all(|&x| x > 100.0), "{f}");
    }

    #[test]
    fn a_fixed_base_is_the_core_model() {
        let model = Model::athena();
        let sys = LinearSystem::of_model(&model);
        assert_eq!(sys.len(), 6);
        assert!(sys.is_undamped());
        assert_relative_eq!(
            sys.modes().unwrap().frequencies_hz()[0],
            120.2847,
            max_relative = 1e-6
        );
    }
}
