//! The nonlinear multibody hexapod: the validation model of the paper's Section 4.4 (which used
//! Simscape Multibody), built here so that nobody needs MATLAB to check a hexapod model.
//!
//! # Model
//!
//! * The platform is a rigid body with full large-rotation dynamics. Its pose is the world
//!   position `x_P` of its reference material point (the model's reference point `o`) and its
//!   rotation `R_P` (a unit quaternion, [`rotation`]). The world frame is the platform frame
//!   `{P}` at equilibrium, so at equilibrium `x_P = o`, `R_P = I`.
//! * The base is fixed, or a free rigid body (a spacecraft main body) with its own pose
//!   `(x_B, R_B)`, its reference material point also at `o` at equilibrium.
//! * Six struts ([`strut`]): leg `i` joins base point `B_i = x_B + R_B (b_i - o)` to platform
//!   point `P_i = x_P + R_P (p_i - o)`; its length is exact, `L_i = |P_i - B_i|`, and its force
//!   acts along the current leg line, `f_i = T_i + k_i (L_i - L_i,eq) + c_i L̇_i` (tension
//!   positive; the free length is the equilibrium length `L_i,eq` less `T_i/k_i`). A strut may
//!   have mass: two bodies on a universal, a prismatic and a spherical joint.
//! * What a leg has beyond its axial strut (a beam's bending, shear and torsion, flexure joints,
//!   a given leg matrix, a beam's beam-column terms under tension) is a finite-motion elastic
//!   link between base and platform, and given modal damping a viscous link carrying the
//!   equivalent model's classical `C` ([`link`]).
//! * Gravity, where the model has it (`[environment] gravity = g`, platform axes, which are the
//!   world's at equilibrium), on a fixed base: each body's weight `m g` acts at its centre of
//!   mass (the platform's generalised force `[W; ρ × W]`, potential `-W · x_c`; the strut
//!   bodies' through their Jacobians). The nominal pose is the loaded equilibrium, as in the
//!   equivalent model ([`crate::preload`]): the legs' tensions there carry the weights, from
//!   this model's own statics `Σ_i T_i [u_i; ρ_i × u_i] = Q_w` (`Q_w` the weights' generalised
//!   force at rest; `[W; ρ_c × W]` with massless struts). Gravity on a free base is refused by
//!   name.
//! * External loads are impulses at `t = 0` (or load histories, [`simulation`]).
//!
//! The generalised speeds `ν` are the free bodies' twists `[v; ω]` (world axes, at `o`), so
//! the platform's DOF order is `[x, y, z, rx, ry, rz]` as everywhere in hexaflex; with a free base
//! the base's six follow. The equations of motion `M(q) ν̇ = Q(q, ν)` are assembled from the
//! bodies by Kane's method ([`body`], [`dynamics`]), each strut's configuration following from
//! the platform (and base) pose by exact inverse kinematics; [`integrator`] steps them on the
//! Lie group `(R³ × SO(3))ⁿ`, [`simulation`] runs and watches them, [`mod@linearize`] gives the
//! linear model about equilibrium.
//!
//! Units: SI (m, kg, s, N, rad).

pub mod body;
pub mod dynamics;
pub mod integrator;
pub mod linearize;
pub mod link;
pub mod rotation;
pub mod segmented;
pub mod simulation;
pub mod strut;

pub use dynamics::{DynamicsError, Hexapod, Pose, State};
pub use integrator::Rkmk4;
pub use linearize::{Linearization, linearize};
pub use simulation::{SimulationOptions, Trajectory, simulate};

/// Why a multibody model cannot be built, linearised or simulated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MultibodyError {
    /// Stopped by a cancellation request ([`crate::cancel`]).
    #[error(transparent)]
    Cancelled(#[from] crate::cancel::Cancelled),
    /// The legs' preloads leave a net wrench on the platform at the nominal pose.
    #[error(
        "leg preloads do not balance at the nominal pose (net force {force_n:.3e} N, net moment {moment_n_m:.3e} N m): it is not an equilibrium"
    )]
    PreloadNotBalanced {
        /// `|Σ T_i u_i|` (N).
        force_n: f64,
        /// `|Σ r_i × T_i u_i|` (N m).
        moment_n_m: f64,
    },
    /// The model holds something the multibody model does not carry (appendages, hysteretic
    /// damping, gravity on a free base).
    #[error("the multibody model cannot represent {0}")]
    Unsupported(String),
    /// A leg-mass ratio outside `(0, 1]`.
    #[error(
        "leg mass ratio {ratio} must lie in (0, 1] (each strut weighs the ratio times the platform)"
    )]
    MassRatio {
        /// The ratio given.
        ratio: f64,
    },
    /// The dynamics have no value at a pose (outside a simulation).
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
    /// A simulation stopped.
    #[error("simulation stopped at t = {time_s:.6e} s (step {step}): {cause}; state: {state}")]
    Simulation {
        /// When (s).
        time_s: f64,
        /// After how many steps.
        step: usize,
        /// Why.
        cause: SimulationFailure,
        /// The state when it stopped, described.
        state: String,
    },
    /// A step or duration that is not positive and finite.
    #[error("{name} must be a positive finite number of seconds (got {value_s})")]
    NotPositive {
        /// `step` or `duration`.
        name: &'static str,
        /// The value (s).
        value_s: f64,
    },
    /// More steps than [`simulation::MAX_STEPS`].
    #[error("{steps} steps exceed the limit of {limit}: use a larger step or a shorter duration")]
    TooManySteps {
        /// Steps asked for.
        steps: f64,
        /// The limit.
        limit: usize,
    },
}

/// Why a simulation stopped early.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimulationFailure {
    /// The dynamics failed (a leg collapsed, a joint locked).
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
    /// The total energy (with the work of the dampers) left its initial value: the integration
    /// is unstable.
    #[error(
        "diverged: total energy went from {initial_j:.6e} J to {now_j:.6e} J (more than {:.0}% off; is the step too large?)",
        100.0 * simulation::DIVERGENCE_ENERGY
    )]
    EnergyDeparted {
        /// Energy at the start (J).
        initial_j: f64,
        /// Energy plus damper work now (J).
        now_j: f64,
    },
    /// A state variable became NaN or infinite.
    #[error("diverged: the state is no longer finite")]
    NotFinite,
}
