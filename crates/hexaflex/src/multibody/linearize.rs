//! Linearisation of the multibody model about its equilibrium: `M`, `C`, `K`, the modes and a
//! state-space model.
//!
//! # Coordinates
//!
//! `q = [δ_P; θ_P]` (and `[δ_B; θ_B]` for a free base): `x = o + δ`, `R = exp(θ)`, so at
//! equilibrium `q̇ = ν` and the DOFs are hexaflex's `[x, y, z, rx, ry, rz]` at the reference
//! point (`base_x, ...` for the base), those of [`crate::system::LinearSystem::of_model`].
//!
//! ```text
//! M = M(q₀)                         the assembled mass matrix, exact
//! K = -∂Q/∂q (q₀, ν = 0)            central differences of the generalised forces
//! C = -∂Q/∂ν (q₀, ν = 0)            central differences (zero when no leg has a damper)
//! ```
//!
//! At rest the velocity-product terms are quadratic in `ν` and cancel in the central
//! difference; where the preloads balance (checked by [`super::Hexapod::try_new`]) `Q(q₀) = 0`
//! and the choice of rotation coordinates does not enter `K`.
//!
//! # Step (Nocedal and Wright, *Numerical Optimization*, §8.1)
//!
//! A central difference has truncation error `~h² |Q'''|` and round-off `~ε |Q| / h`. The
//! leg force is nearly linear in `q`, with curvature on the scale of the leg length `ℓ`
//! (`Q''' ~ k/ℓ²`), and its round-off is that of a length `ε ℓ`: the error relative to `k` is
//! `(h/ℓ)² + ε ℓ/h`, smallest near `h = ε^{1/3} ℓ ≈ 6e-6 ℓ`. [`FD_STEP_RELATIVE`] = 1e-6 (of the
//! mechanism's length scale for translations; rad for rotations) gives about `1e-10`. The
//! result is checked against a second difference at twice the step: their largest difference,
//! relative to `max|K|`, is reported as [`Linearization::stiffness_fd_error`].

use nalgebra::DMatrix;

use super::MultibodyError;
use super::body::Speeds;
use super::dynamics::Hexapod;
use crate::dof::rigid_names;
use crate::math::max_abs;
use crate::modes::{Modes, ModesError};
use crate::state_space::{StateSpace, StateSpaceError};
use crate::system::LinearSystem;

/// The finite-difference step, relative (module doc).
pub const FD_STEP_RELATIVE: f64 = 1e-6;

/// The linear model of the multibody hexapod about equilibrium.
#[derive(Debug, Clone, PartialEq)]
pub struct Linearization {
    system: LinearSystem,
    translation_step_m: f64,
    rotation_step_rad: f64,
    stiffness_fd_error: f64,
}

/// Linearises `hexapod` about its equilibrium (module doc).
pub fn linearize(hexapod: &Hexapod) -> Result<Linearization, MultibodyError> {
    let n = hexapod.speeds_len();
    let length = hexapod
        .struts()
        .iter()
        .flat_map(|s| [s.base_point_m, s.platform_point_m])
        .map(|p| p.norm())
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    let translation_step_m = FD_STEP_RELATIVE * length;
    let rotation_step_rad = FD_STEP_RELATIVE;
    let equilibrium = hexapod.equilibrium();
    let mass_full = hexapod.assemble(&equilibrium)?.mass;
    let mass = DMatrix::from_fn(n, n, |i, j| mass_full[(i, j)]);
    let forces = |q: &Speeds, nu: &Speeds| -> Result<Speeds, MultibodyError> {
        Ok(hexapod.assemble(&hexapod.state_at(q, nu))?.forces)
    };
    let step_of = |j: usize| {
        if j % 6 < 3 {
            translation_step_m
        } else {
            rotation_step_rad
        }
    };
    let jacobian = |scale: f64, wrt_speeds: bool| -> Result<DMatrix<f64>, MultibodyError> {
        let mut out = DMatrix::zeros(n, n);
        for j in 0..n {
            let h = scale * step_of(j);
            let mut e = Speeds::zeros();
            e[j] = h;
            let zero = Speeds::zeros();
            let (plus, minus) = if wrt_speeds {
                (forces(&zero, &e)?, forces(&zero, &(-e))?)
            } else {
                (forces(&e, &zero)?, forces(&(-e), &zero)?)
            };
            for i in 0..n {
                out[(i, j)] = -(plus[i] - minus[i]) / (2.0 * h);
            }
        }
        Ok(out)
    };
    let stiffness = jacobian(1.0, false)?;
    let check = jacobian(2.0, false)?;
    let stiffness_fd_error =
        max_abs(&(&stiffness - &check)) / max_abs(&stiffness).max(f64::MIN_POSITIVE);
    let damped = hexapod.is_damped();
    let damping = if damped {
        jacobian(1.0, true)?
    } else {
        DMatrix::zeros(n, n)
    };
    let dofs = rigid_names(n > 6).collect();
    let system = match LinearSystem::try_new(mass, damping, stiffness, dofs) {
        Ok(s) => s,
        Err(e) => unreachable!("the matrices are n x n by construction: {e}"),
    };
    Ok(Linearization {
        system,
        translation_step_m,
        rotation_step_rad,
        stiffness_fd_error,
    })
}

impl Linearization {
    /// `M q̈ + C q̇ + K q = f`, DOFs named as [`LinearSystem::of_model`] names them.
    pub fn system(&self) -> &LinearSystem {
        &self.system
    }

    /// The undamped modes.
    pub fn modes(&self) -> Result<Modes, ModesError> {
        self.system.modes()
    }

    /// The translation and rotation steps used (m, rad).
    pub fn steps(&self) -> (f64, f64) {
        (self.translation_step_m, self.rotation_step_rad)
    }

    /// `max|K_h - K_2h| / max|K|`: the finite differences' error estimate.
    pub fn stiffness_fd_error(&self) -> f64 {
        self.stiffness_fd_error
    }

    /// The state-space model `(A, B, C, D)` of the linearised system with the named inputs and
    /// outputs of [`crate::state_space`] (`model` is the one `hexapod` was built from).
    pub fn state_space(
        &self,
        model: &crate::model::Model,
        inputs: &[String],
        outputs: &[String],
    ) -> Result<StateSpace, StateSpaceError> {
        StateSpace::try_from_system(model, &self.system, inputs, outputs)
    }
}
