//! The validated model: plain typed data, every value finite and physically admissible.
//!
//! It is built at the input edge ([`crate::input`]: the model file, parsed and validated once)
//! and read by every analysis. It holds no file syntax and no key paths.

use crate::geometry::{Geometry, LEG_COUNT};
use crate::inertia::RigidBody;
use crate::leg::LegProperties;
use crate::limits::LegLimits;
use crate::math::Vec3;

mod appendage;
mod requirements;
mod tolerances;

pub use appendage::Appendage;
pub use requirements::Requirements;
pub use tolerances::{Distribution, LEG_TERM_TOLERANCE_KEYS, TOLERANCE_KEYS, Tolerances};

/// A validated hexapod model: every value finite and physically admissible, the stiffness
/// restraining every motion.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// A human-readable name.
    pub name: String,
    /// The attachment points at equilibrium.
    pub geometry: Geometry,
    /// Each leg's properties, in leg order.
    pub legs: [LegProperties; LEG_COUNT],
    /// The moving platform.
    pub platform: RigidBody,
    /// The point where `K` and `M` are expressed (m, platform frame).
    pub reference_m: Vec3,
    /// The body the legs stand on.
    pub base: Base,
    /// Each leg's stroke and joint angle limits, in leg order (default: none).
    pub limits: [LegLimits; LEG_COUNT],
    /// Flexible appendages on a free base (default: none).
    pub appendages: Vec<Appendage>,
    /// Design requirements checked by `hexaflex check` (default: none).
    pub requirements: Requirements,
    /// Gravity (m/s², platform frame): zero in orbit, `[0, 0, -9.81]` for a ground test with
    /// `z` up. It loads the legs with the platform's weight ([`crate::preload`]).
    pub gravity_m_per_s2: Vec3,
    /// Given damping ratios of the six modes of the platform on its legs (fixed base,
    /// ascending undamped frequency), `None` for none ([`crate::damping`]).
    pub modal_damping: Option<[f64; LEG_COUNT]>,
    /// The manufacturing tolerances the Monte Carlo samples (`[tolerances]`; default: none).
    pub tolerances: Tolerances,
}

/// The body the legs stand on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Base {
    /// Fixed: the base points do not move.
    Fixed,
    /// A free rigid body (a spacecraft main body) carrying the base points; its inertia in
    /// platform axes, its centre of mass in the platform frame at equilibrium.
    Free(RigidBody),
}
