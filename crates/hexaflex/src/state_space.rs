//! State-space models for control design: `(A, B, C, D)` of a model's linear system with named
//! inputs and outputs.
//!
//! # Model
//!
//! From `M ẍ + C ẋ + K x = F u` ([`crate::system::LinearSystem`]: the fixed-base hexapod, the
//! free base, or the free-floating spacecraft with appendages) and the outputs
//! `y = Cx x + Cv ẋ`, with the states ordered `s = [x; ẋ]`:
//!
//! ```text
//! A = [    0        I    ]     B = [   0    ]     C = [Cx  Cv]     D = 0
//!     [ -M⁻¹K   -M⁻¹C    ]         [ M⁻¹ F  ]
//! ```
//!
//! `M⁻¹` is applied through the Cholesky factor of `M`. Every DOF is a twist component at the
//! reference point `o` in `{P}` axes (platform, then base), or an appendage's modal
//! coordinate.
//!
//! # Inputs (columns of `F`)
//!
//! * `fx, fy, fz, tx, ty, tz`: a wrench on the platform at `o` (N, N m);
//! * `base_fx`, ..., `base_tz`: a wrench on the main body at `o` (free base only);
//! * `leg1`, ..., `leg6`: an actuator force along leg `i` (N, positive extending the leg,
//!   pushing the platform away from the base). It enters as `Jᵢᵀ f` on the platform and
//!   `-Jᵢᵀ f` on the base, `Jᵢ = [uᵢᵀ, (rᵢ × uᵢ)ᵀ]` at `o` ([`crate::leg::jacobian_row`]).
//!
//! # Outputs (rows of `Cx`, `Cv`)
//!
//! * a DOF name (`x`, ..., `rz`, `base_x`, ..., `<appendage>_q<j>`): its displacement;
//! * `<dof>_dot`: its velocity;
//! * `leg1`, ..., `leg6`: the leg's length change `Jᵢ (x_P - x_B)` (m), `leg<i>_dot` its rate.
//!
//! # Modal realisation (undamped systems)
//!
//! [`StateSpace::to_modal`] writes the same input-output model in the states of the undamped
//! modes (`K φₖ = ωₖ² M φₖ`, `φₖᵀ M φₖ = 1`, `x = Σ φₖ qₖ`): per mode, in mode order,
//! `zₖ = [ωₖ qₖ; q̇ₖ]`, so that `A = diag([[0, ωₖ], [-ωₖ, 0]])` (`[[0, 1], [0, 0]]` with
//! `zₖ = [qₖ; q̇ₖ]` for a rigid-body mode, `ωₖ = 0`), `B` has the rows `[0; φₖᵀ F]` and `C` the
//! columns `[Cx φₖ / ωₖ, Cv φₖ]`. Its eigenvalues, as any eigenvalue solver computes them from
//! the 2x2 blocks, are `±jωₖ` with a real part of exactly zero, where the physical
//! realisation's `-M⁻¹K` gives real parts of round-off size and either sign (an undamped model
//! that looks unstable).
//!
//! # Frequency response
//!
//! `H(jω) = C (jω I - A)⁻¹ B + D`, by LU decomposition with partial pivoting (Golub and Van
//! Loan, §3.4) of the complex matrix.

use nalgebra::{Complex, DMatrix};

use crate::dof::{Body, Dof, Load, coordinate_units};
use crate::geometry::LEG_COUNT;
use crate::leg::jacobian_row;
use crate::math::Vec3;
use crate::model::{Base, Model};
use crate::system::LinearSystem;

/// Why a state-space model cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StateSpaceError {
    /// An input name is not one this model has.
    #[error("unknown input `{name}` (this model's inputs: {known})")]
    UnknownInput {
        /// The name given.
        name: String,
        /// The names this model accepts.
        known: String,
    },
    /// An output name is not one this model has.
    #[error("unknown output `{name}` (this model's outputs: {known})")]
    UnknownOutput {
        /// The name given.
        name: String,
        /// The names this model accepts.
        known: String,
    },
    /// A main-body input or output on a model whose base is fixed.
    #[error(
        "{kind} `{name}` belongs to the main body, but the base is fixed (base.kind = \"fixed\")"
    )]
    FixedBase {
        /// `input` or `output`.
        kind: &'static str,
        /// The name.
        name: String,
    },
    /// A name is listed twice.
    #[error("{kind} `{name}` is listed twice")]
    Duplicate {
        /// `input` or `output`.
        kind: &'static str,
        /// The name.
        name: String,
    },
    /// No input or no output.
    #[error("at least one {0} is needed")]
    Empty(&'static str),
    /// The mass matrix has no Cholesky factor.
    #[error("mass matrix is not positive definite")]
    MassNotPositiveDefinite,
    /// The modal realisation of a damped system.
    #[error(
        "the modal realisation is for undamped models, and this one has damping; use the physical one"
    )]
    Damped,
    /// The modes of the system could not be computed.
    #[error("the modal realisation needs the modes: {0}")]
    Modes(String),
}

/// A continuous-time state-space model with named states, inputs and outputs (SI units).
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    /// `A` (n x n), n = 2 x DOFs.
    pub a: DMatrix<f64>,
    /// `B` (n x inputs).
    pub b: DMatrix<f64>,
    /// `C` (outputs x n).
    pub c: DMatrix<f64>,
    /// `D` (outputs x inputs), zero.
    pub d: DMatrix<f64>,
    /// State names: the DOFs, then `<dof>_dot`.
    pub states: Vec<String>,
    /// Input names.
    pub inputs: Vec<String>,
    /// Output names.
    pub outputs: Vec<String>,
    /// The unit of each state.
    pub state_units: Vec<&'static str>,
    /// The unit of each input.
    pub input_units: Vec<&'static str>,
    /// The unit of each output.
    pub output_units: Vec<&'static str>,
    /// The reference point `o` where the twists and wrenches are taken (m, `{P}`).
    pub reference_m: Vec3,
}

/// The states of a state space.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Realization {
    /// Modal for an undamped model, physical for a damped one.
    Auto,
    /// `[x; dx/dt]`.
    Physical,
    /// `[ω q; dq/dt]` per undamped mode (undamped models only).
    Modal,
}

/// The inputs a model offers, in order.
pub fn input_names(model: &Model) -> Vec<String> {
    let mut out: Vec<String> = Load::PLATFORM.map(Load::name).to_vec();
    if matches!(model.base, Base::Free(_)) {
        out.extend(Dof::BASE.map(|d| d.load().name()));
    }
    out.extend((1..=LEG_COUNT).map(|i| format!("leg{i}")));
    out
}

/// The outputs a model offers, in order.
pub fn output_names(model: &Model) -> Vec<String> {
    let dofs = LinearSystem::of_model(model).dofs().to_vec();
    let legs: Vec<String> = (1..=LEG_COUNT).map(|i| format!("leg{i}")).collect();
    let mut out = dofs.clone();
    out.extend(legs.iter().cloned());
    out.extend(dofs.iter().map(|d| format!("{d}_dot")));
    out.extend(legs.iter().map(|l| format!("{l}_dot")));
    out
}

impl StateSpace {
    /// The state-space model of a model's linear system with the named inputs and outputs.
    pub fn try_new(
        model: &Model,
        inputs: &[String],
        outputs: &[String],
    ) -> Result<Self, StateSpaceError> {
        Self::try_from_system(model, &LinearSystem::of_model(model), inputs, outputs)
    }

    /// The same for another linear system of the model with the same DOFs (a linearised
    /// multibody model, say: [`crate::multibody::Linearization::system`]).
    pub fn try_from_system(
        model: &Model,
        sys: &LinearSystem,
        inputs: &[String],
        outputs: &[String],
    ) -> Result<Self, StateSpaceError> {
        let n = sys.len();
        let free = matches!(model.base, Base::Free(_));
        let jac: Vec<[f64; 6]> = model
            .geometry
            .legs()
            .iter()
            .map(|l| jacobian_row(l, &model.reference_m).into())
            .collect();
        check_names("input", inputs)?;
        check_names("output", outputs)?;
        // F: one column per input.
        let mut f = DMatrix::zeros(n, inputs.len());
        let mut input_units = Vec::with_capacity(inputs.len());
        for (col, name) in inputs.iter().enumerate() {
            let unknown = || StateSpaceError::UnknownInput {
                name: name.clone(),
                known: input_names(model).join(", "),
            };
            if let Some(leg) = leg_index(name) {
                for k in 0..6 {
                    f[(k, col)] = jac[leg][k];
                    if free {
                        f[(6 + k, col)] = -jac[leg][k];
                    }
                }
                input_units.push("N");
            } else {
                let load = name.parse::<Load>().map_err(|_| unknown())?;
                if load.body() == Body::Base && !free {
                    return Err(StateSpaceError::FixedBase {
                        kind: "input",
                        name: name.clone(),
                    });
                }
                f[(load.dof().index(), col)] = 1.0;
                input_units.push(load.unit());
            }
        }
        // Cx, Cv: one row per output.
        let mut cx = DMatrix::zeros(outputs.len(), n);
        let mut cv = DMatrix::zeros(outputs.len(), n);
        let mut output_units = Vec::with_capacity(outputs.len());
        for (row, name) in outputs.iter().enumerate() {
            let (stem, rate) = match name.strip_suffix("_dot") {
                Some(stem) => (stem, true),
                None => (name.as_str(), false),
            };
            let target = if rate { &mut cv } else { &mut cx };
            if let Some(leg) = leg_index(stem) {
                for k in 0..6 {
                    target[(row, k)] = jac[leg][k];
                    if free {
                        target[(row, 6 + k)] = -jac[leg][k];
                    }
                }
                output_units.push(if rate { "m/s" } else { "m" });
            } else if let Some(k) = sys.dof_index(stem) {
                target[(row, k)] = 1.0;
                let (u, du) = coordinate_units(stem);
                output_units.push(if rate { du } else { u });
            } else if !free && stem.parse::<Dof>().is_ok_and(|d| d.body() == Body::Base) {
                return Err(StateSpaceError::FixedBase {
                    kind: "output",
                    name: name.clone(),
                });
            } else {
                return Err(StateSpaceError::UnknownOutput {
                    name: name.clone(),
                    known: output_names(model).join(", "),
                });
            }
        }
        let m = (sys.mass() + sys.mass().transpose()) * 0.5;
        let chol = m
            .cholesky()
            .ok_or(StateSpaceError::MassNotPositiveDefinite)?;
        let minv_k = chol.solve(sys.stiffness());
        let minv_c = chol.solve(sys.damping());
        let minv_f = chol.solve(&f);
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        a.view_mut((0, n), (n, n)).fill_with_identity();
        a.view_mut((n, 0), (n, n)).copy_from(&(-minv_k));
        a.view_mut((n, n), (n, n)).copy_from(&(-minv_c));
        let mut b = DMatrix::zeros(2 * n, inputs.len());
        b.view_mut((n, 0), (n, inputs.len())).copy_from(&minv_f);
        let mut c = DMatrix::zeros(outputs.len(), 2 * n);
        c.view_mut((0, 0), (outputs.len(), n)).copy_from(&cx);
        c.view_mut((0, n), (outputs.len(), n)).copy_from(&cv);
        let dofs = sys.dofs();
        let states = dofs
            .iter()
            .cloned()
            .chain(dofs.iter().map(|d| format!("{d}_dot")))
            .collect();
        let state_units = dofs
            .iter()
            .map(|d| coordinate_units(d).0)
            .chain(dofs.iter().map(|d| coordinate_units(d).1))
            .collect();
        Ok(Self {
            a,
            b,
            c,
            d: DMatrix::zeros(outputs.len(), inputs.len()),
            states,
            inputs: inputs.to_vec(),
            outputs: outputs.to_vec(),
            state_units,
            input_units,
            output_units,
            reference_m: model.reference_m,
        })
    }

    /// The state space of `model` in `realization` (the one choice of `hexaflex export` and
    /// the Python package): [`Realization::Auto`] is modal for an undamped model, physical for
    /// a damped one. Returns it and whether it is modal.
    pub fn try_realized(
        model: &Model,
        inputs: &[String],
        outputs: &[String],
        realization: Realization,
    ) -> Result<(Self, bool), StateSpaceError> {
        let physical = Self::try_new(model, inputs, outputs)?;
        let sys = LinearSystem::of_model(model);
        let modal = match realization {
            Realization::Physical => false,
            Realization::Modal => true,
            Realization::Auto => sys.is_undamped(),
        };
        if modal {
            Ok((physical.to_modal(&sys)?, true))
        } else {
            Ok((physical, false))
        }
    }

    /// The modal realisation of this (physical, undamped) model of `sys` (see the module doc);
    /// states `mode<k>`, `mode<k>_dot` (`k` from 1, ascending frequency).
    pub fn to_modal(&self, sys: &LinearSystem) -> Result<Self, StateSpaceError> {
        if !sys.is_undamped() {
            return Err(StateSpaceError::Damped);
        }
        let modes = sys
            .modes()
            .map_err(|e| StateSpaceError::Modes(e.to_string()))?;
        let n = sys.len();
        let (inputs, outputs) = (self.b.ncols(), self.c.nrows());
        let phi = modes.shapes();
        let omega = modes.angular_frequencies();
        // φᵀ F = φᵀ M (M⁻¹ F), with M⁻¹ F the lower block of B.
        let modal_force = phi.transpose() * sys.mass() * self.b.rows(n, n);
        let cx_phi = self.c.columns(0, n) * phi;
        let cv_phi = self.c.columns(n, n) * phi;
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        let mut b = DMatrix::zeros(2 * n, inputs);
        let mut c = DMatrix::zeros(outputs, 2 * n);
        let mut states = Vec::with_capacity(2 * n);
        let mut state_units = Vec::with_capacity(2 * n);
        for k in 0..n {
            let (q, v) = (2 * k, 2 * k + 1);
            let w = omega[k];
            if w > 0.0 {
                a[(q, v)] = w;
                a[(v, q)] = -w;
                c.column_mut(q).copy_from(&(cx_phi.column(k) / w));
                state_units.push("kg^0.5 m/s");
            } else {
                a[(q, v)] = 1.0;
                c.column_mut(q).copy_from(&cx_phi.column(k));
                state_units.push("kg^0.5 m");
            }
            c.column_mut(v).copy_from(&cv_phi.column(k));
            b.row_mut(v).copy_from(&modal_force.row(k));
            states.push(format!("mode{}", k + 1));
            states.push(format!("mode{}_dot", k + 1));
            state_units.push("kg^0.5 m/s");
        }
        Ok(Self {
            a,
            b,
            c,
            states,
            state_units,
            ..self.clone()
        })
    }

    /// `H(jω) = C (jω I - A)⁻¹ B + D` at the angular frequency `omega` (rad/s), or `None` when
    /// `jω` is an eigenvalue of `A` (an undamped resonance, or `ω = 0` with rigid-body modes).
    pub fn frequency_response(&self, omega: f64) -> Option<DMatrix<Complex<f64>>> {
        let n = self.a.nrows();
        let s = Complex::new(0.0, omega);
        let lhs = DMatrix::from_fn(n, n, |i, j| {
            let diag = if i == j { s } else { Complex::new(0.0, 0.0) };
            diag - Complex::new(self.a[(i, j)], 0.0)
        });
        let rhs = self.b.map(|v| Complex::new(v, 0.0));
        let x = lhs.lu().solve(&rhs)?;
        let c = self.c.map(|v| Complex::new(v, 0.0));
        let d = self.d.map(|v| Complex::new(v, 0.0));
        Some(c * x + d)
    }
}

/// `leg<i>` with `1 ≤ i ≤ 6`, as the index `i - 1`.
fn leg_index(name: &str) -> Option<usize> {
    let i: usize = name.strip_prefix("leg")?.parse().ok()?;
    (1..=LEG_COUNT).contains(&i).then(|| i - 1)
}

fn check_names(kind: &'static str, names: &[String]) -> Result<(), StateSpaceError> {
    if names.is_empty() {
        return Err(StateSpaceError::Empty(kind));
    }
    for (i, n) in names.iter().enumerate() {
        if names[..i].contains(n) {
            return Err(StateSpaceError::Duplicate {
                kind,
                name: n.clone(),
            });
        }
    }
    Ok(())
}

/// The DOF names of the fixed-base system, for documentation and defaults.
pub fn platform_dofs() -> Vec<String> {
    Dof::PLATFORM.map(Dof::name).to_vec()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_static_force_gives_the_static_deflection() {
        // At ω → 0 the fixed-base response is K⁻¹.
        let model = Model::athena();
        let ss = StateSpace::try_new(&model, &platform_dofs_inputs(), &platform_dofs()).unwrap();
        let h = ss.frequency_response(1e-6).unwrap();
        let kinv = model.stiffness().matrix.try_inverse().unwrap();
        for i in 0..6 {
            for j in 0..6 {
                let rel = (h[(i, j)].re - kinv[(i, j)]).abs() / kinv.amax();
                assert!(rel < 1e-9, "{i} {j}: {rel}");
            }
        }
    }

    #[test]
    fn the_modal_realisation_has_the_same_response_and_imaginary_poles() {
        let model = Model::athena();
        let inputs = ["fx".to_string(), "leg2".to_string()];
        let outputs = ["ry".to_string(), "leg3_dot".to_string(), "z".to_string()];
        let physical = StateSpace::try_new(&model, &inputs, &outputs).unwrap();
        let modal = physical.to_modal(&LinearSystem::of_model(&model)).unwrap();
        for w in [1.0, 700.0, 2000.0, 9000.0] {
            let (h1, h2) = (
                physical.frequency_response(w).unwrap(),
                modal.frequency_response(w).unwrap(),
            );
            let rel = (&h1 - &h2).map(|z| z.norm()).amax() / h1.map(|z| z.norm()).amax();
            assert!(rel < 1e-10, "{w}: {rel:e}");
        }
        let eig = modal.a.clone().complex_eigenvalues();
        assert!(eig.iter().all(|z| z.re <= 0.0), "{eig}");
        assert_eq!(modal.states[1], "mode1_dot");
    }

    fn platform_dofs_inputs() -> Vec<String> {
        Load::PLATFORM.map(Load::name).to_vec()
    }

    #[test]
    fn unknown_names_are_errors() {
        let model = Model::athena();
        let e = StateSpace::try_new(&model, &["fq".into()], &["x".into()]).unwrap_err();
        assert!(e.to_string().starts_with("unknown input `fq`"), "{e}");
        let e = StateSpace::try_new(&model, &["base_fx".into()], &["x".into()]).unwrap_err();
        assert!(matches!(e, StateSpaceError::FixedBase { .. }));
        let e = StateSpace::try_new(&model, &["fx".into()], &["leg7".into()]).unwrap_err();
        assert!(matches!(e, StateSpaceError::UnknownOutput { .. }));
    }
}
