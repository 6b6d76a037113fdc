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

use crate::dof::{Dof, rigid_names};
use crate::math::{Mat6, Vec3, to_dynamic};
use crate::model::{Appendage, Base, Model};
use crate::modes::{Modes, ModesError};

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

/// An input name that is not one of a system's.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("unknown input `{name}` (expected one of {known})")]
pub struct UnknownInput {
    /// The name given.
    pub name: String,
    /// The system's inputs, comma-separated.
    pub known: String,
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
        let a = model.assembled();
        Self::of_parts(model, &a.stiffness, &model.damping_matrix(), || a.mass)
    }

    /// [`Self::of_model`] with the hexapod's `K` and `C` at the reference point given rather
    /// than derived from the model's legs: an as-built Monte Carlo sample's, whose factors on
    /// the legs' terms a [`Model`] does not hold ([`crate::uncertainty::general`]). Everything
    /// else (the platform's and the struts' masses, the base, the appendages) is the model's.
    pub fn of_model_with(model: &Model, k: &Mat6, c: &Mat6) -> Self {
        Self::of_parts(model, k, c, || model.mass_matrix())
    }

    /// The system of `model` with the hexapod's `K` and `C` given, and on a fixed base its `M`
    /// (platform and struts, asked for only there: on a free base the masses are the bodies'
    /// and the struts' two-body matrix).
    fn of_parts(model: &Model, k: &Mat6, c: &Mat6, fixed_base_mass: impl FnOnce() -> Mat6) -> Self {
        let k = to_dynamic(k);
        let c = to_dynamic(c);
        match model.base {
            Base::Fixed => Self {
                mass: to_dynamic(&fixed_base_mass()),
                damping: c,
                stiffness: k,
                dofs: rigid_names(false).collect(),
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
                    dofs: rigid_names(true).collect(),
                };
                if model.appendages.is_empty() {
                    return two_body;
                }
                two_body.with_appendages(&model.appendages, &model.reference_m)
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

    /// The name of the input that does work on coordinate `i`: a rigid body's load (`fx`,
    /// `base_tz`, [`crate::dof`]) for its coordinate, the coordinate's own name (a modal force)
    /// for any other.
    pub fn input_name(&self, i: usize) -> String {
        let dof = &self.dofs[i];
        dof.parse::<Dof>()
            .map_or_else(|_| dof.clone(), |d| d.load().name())
    }

    /// Every input's name, in coordinate order.
    pub fn input_names(&self) -> Vec<String> {
        (0..self.len()).map(|i| self.input_name(i)).collect()
    }

    /// The coordinate that the input `name` does work on ([`Self::input_name`]'s inverse).
    pub fn input_index(&self, name: &str) -> Result<usize, UnknownInput> {
        (0..self.len())
            .find(|&i| self.input_name(i) == name)
            .ok_or_else(|| UnknownInput {
                name: name.to_string(),
                known: self.input_names().join(", "),
            })
    }

    /// Whether `C = 0`.
    pub fn is_undamped(&self) -> bool {
        self.damping.iter().all(|&c| c == 0.0)
    }

    /// The two-body system extended by appendages on the base (DOFs 6 to 11) in hybrid
    /// coordinates ([`crate::spacecraft`] states the equations).
    fn with_appendages(self, appendages: &[Appendage], reference_m: &Vec3) -> Self {
        const BASE: usize = 6;
        let n = self.len();
        let total = n + appendages.iter().map(Appendage::mode_count).sum::<usize>();
        let grow = |a: &DMatrix<f64>| {
            let mut out = DMatrix::zeros(total, total);
            out.view_mut((0, 0), (n, n)).copy_from(a);
            out
        };
        let mut out = Self {
            mass: grow(&self.mass),
            damping: grow(&self.damping),
            stiffness: grow(&self.stiffness),
            dofs: self.dofs,
        };
        let mut col = n;
        for app in appendages {
            let l = app.participation_at(reference_m);
            let count = app.mode_count();
            out.mass.view_mut((BASE, col), (6, count)).copy_from(&l);
            out.mass
                .view_mut((col, BASE), (count, 6))
                .copy_from(&l.transpose());
            for (j, omega) in app.angular_frequencies().enumerate() {
                out.mass[(col + j, col + j)] = 1.0;
                out.stiffness[(col + j, col + j)] = omega * omega;
                out.damping[(col + j, col + j)] = 2.0 * app.damping_ratios[j] * omega;
            }
            out.dofs.extend(app.dof_names());
            col += count;
        }
        out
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
    fn inputs_are_named_by_the_coordinate_they_do_work_on() {
        let text = include_str!("../../../examples/spacecraft.toml");
        let (model, _) = Model::from_toml_str(text).unwrap();
        let system = LinearSystem::of_model(&model);
        let names = system.input_names();
        assert_eq!(names[..3], ["fx", "fy", "fz"]);
        assert_eq!(names[9], "base_tx");
        // An appendage's modal coordinate is driven by its modal force, named as itself.
        assert_eq!(names[12], system.dofs()[12]);
        assert!(names[12].starts_with("array_plus_y"), "{names:?}");
        for (i, name) in names.iter().enumerate() {
            assert_eq!(system.input_index(name), Ok(i));
        }
        // A DOF's own name is not an input, nor is an unknown name.
        for bad in ["x", "base_rz", "fq"] {
            let e = system.input_index(bad).unwrap_err();
            assert!(
                e.to_string().contains(&format!("unknown input `{bad}`")),
                "{e}"
            );
        }
    }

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
