//! # hexaflex
//!
//! A flexible model of a hexapod (Stewart platform): its 6x6 Cartesian stiffness, its natural
//! modes and its analytic impulse response, following "Derivation and Verification of a
//! Flexible Hexapod Model for Multi-Body Space Observatories", with the paper's printed errors
//! corrected (see the README's errata).
//!
//! ## Pipeline
//!
//! ```text
//! model file (TOML) ─▶ model::Model ─▶ geometry + leg ─▶ stiffness::K, inertia::M
//!                                   ─▶ modes (K v = λ M v) ─▶ response (sums of sines)
//! ```
//!
//! Beyond the paper's axial legs: [`leg`] (beams, flexure joints, a given 6x6, the FE modal
//! summary), [`preload`] (geometric stiffness, the 1 g ground test), [`damping`] (`C` and the
//! damped modes) and [`contributions`] (what each part adds to each frequency); `K` and `C`
//! include them all.
//!
//! ## Conventions (fixed throughout)
//!
//! * SI units: m, kg, s, N, rad. Angles in model files are in degrees where the key says `_deg`.
//! * Platform frame `{P}` at equilibrium; for the 6-3 layout its origin is the centre of the
//!   platform attachment plane, `z` from the base towards the platform, `x` towards azimuth 0.
//! * DOF order `[x, y, z, rx, ry, rz]`: the twist `[translation; small rotation]` of the
//!   platform at the reference point; wrenches `[fx, fy, fz, tx, ty, tz]` at the same point.
//! * `K = Σᵢ kᵢ Jᵢᵀ Jᵢ`, `Jᵢ = [uᵢᵀ, (rᵢ × uᵢ)ᵀ]`, `uᵢ` from base point to platform point, `rᵢ`
//!   from the reference point to the platform point.
//!
//! ## Example
//!
//! ```
//! use hexaflex::{Analysis, Model};
//!
//! let model = Model::athena();
//! let analysis = Analysis::try_new(&model, 0.01).unwrap();
//! let f = analysis.modes.frequencies_hz();
//! assert!((f[0] - 120.2847).abs() < 1e-3);
//! ```

pub mod analysis;
pub mod assembled;
pub mod cancel;
pub mod contributions;
pub mod damping;
pub mod dof;
pub mod fast;
pub mod finite;
pub mod freqresp;
pub mod geometry;
pub mod ground_test;
pub mod identify;
pub mod inertia;
pub mod input;
pub mod kinematics;
pub mod leg;
pub mod limits;
pub mod load;
pub mod matching;
pub mod math;
pub mod modal_mass;
pub mod mode_tracking;
pub mod model;
pub mod modes;
pub mod multibody;
pub mod nastran;
pub mod pose;
pub mod preload;
pub mod requirements;
pub mod response;
pub mod sensitivity;
pub mod sim;
pub mod spacecraft;
pub mod state_space;
pub mod stiffness;
pub mod summary;
pub mod sweep;
pub mod system;
pub mod two_port;
pub mod uncertainty;
pub mod validation;
pub mod verification;
pub mod workspace;

pub use analysis::Analysis;
pub use input::{ModelError, Warning};
pub use model::Model;
pub use system::LinearSystem;

/// The README's Rust examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeDoctests;
