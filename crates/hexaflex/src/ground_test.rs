//! The ground test against flight: a hexapod's frequencies in its 1 g ground test, the 0 g
//! springback once the weight is gone, and its frequencies in flight at the relaxed pose.
//!
//! The ground test's stiffness includes the weight's tensions and geometric stiffness
//! ([`crate::preload`]); the flight pose is the whole model commanded to the springback
//! ([`crate::pose`]).

use nalgebra::DVector;

use crate::geometry::LEG_COUNT;
use crate::math::{Vec3, Vec6, to_dynamic};
use crate::model::Model;
use crate::modes::{Modes, ModesError};

/// The frequencies of a hexapod in its 1 g ground test and in 0 g flight.
///
/// The model's geometry is the ground test's: the platform's weight loads the legs there. In
/// orbit the weight is gone, the legs relax and the platform springs back by
///
/// ```text
/// x_s = K⁻¹ (-[W; r_c × W])        (translation m, rotation vector rad, at the reference point)
/// ```
///
/// (`K` the ground stiffness: the first-order solution of the 0 g equilibrium, its error of order
/// `|x_s|² / l`). The flight frequencies are those of the whole model commanded to that relaxed
/// pose ([`crate::pose::posed_model`]) with the legs carrying their preloads alone.
#[derive(Debug, Clone, PartialEq)]
pub struct GravityEffect {
    /// Gravity in the ground test (m/s², platform frame).
    pub gravity_m_per_s2: Vec3,
    /// The leg tensions on the ground (N, tension positive).
    pub ground_tensions_n: [f64; LEG_COUNT],
    /// The natural frequencies on the ground (Hz, ascending).
    pub ground_hz: DVector<f64>,
    /// The springback to the 0 g equilibrium: translation (m) and rotation vector (rad) of the
    /// reference point, platform frame.
    pub springback: Vec6,
    /// The natural frequencies in flight at the relaxed pose, with the preloads alone (Hz,
    /// ascending).
    pub flight_hz: DVector<f64>,
    /// The flight frequencies had the platform stayed at the 1 g pose (Hz, ascending): the
    /// springback's effect is `flight_hz - flight_at_ground_pose_hz`.
    pub flight_at_ground_pose_hz: DVector<f64>,
}

impl GravityEffect {
    /// `flight - ground` per mode (Hz), in ascending order of each.
    pub fn difference_hz(&self) -> DVector<f64> {
        &self.flight_hz - &self.ground_hz
    }
}

/// Why the ground-versus-flight comparison failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GravityEffectError {
    /// An eigenproblem failed.
    #[error(transparent)]
    Modes(#[from] ModesError),
    /// The ground stiffness is singular: no springback.
    #[error("the ground-test stiffness is singular: the 0 g springback has no solution")]
    Singular,
    /// The relaxed pose cannot be built.
    #[error("the relaxed 0 g pose: {0}")]
    Pose(#[from] crate::kinematics::KinematicsError),
}

/// The 1 g versus 0 g comparison, or `None` for a model without gravity.
pub fn gravity_effect(model: &Model) -> Result<Option<GravityEffect>, GravityEffectError> {
    if model.gravity_m_per_s2 == Vec3::zeros() {
        return Ok(None);
    }
    let ground = model.assembled();
    let ground_modes = Modes::try_new(&to_dynamic(&ground.stiffness), &to_dynamic(&ground.mass))?;
    let w = model.weight_n();
    let moment = (model.platform.center_of_mass_m - model.reference_m).cross(&w);
    let load = -Vec6::new(w.x, w.y, w.z, moment.x, moment.y, moment.z);
    let springback = ground
        .stiffness
        .lu()
        .solve(&load)
        .ok_or(GravityEffectError::Singular)?;
    let mut orbit = model.clone();
    orbit.gravity_m_per_s2 = Vec3::zeros();
    let at_ground_pose = orbit.assembled();
    let at_ground_pose = Modes::try_new(
        &to_dynamic(&at_ground_pose.stiffness),
        &to_dynamic(&at_ground_pose.mass),
    )?;
    let pose = crate::kinematics::Pose::new(
        springback.fixed_rows::<3>(0).into_owned(),
        springback.fixed_rows::<3>(3).into_owned(),
    );
    let relaxed = crate::pose::posed_model(&orbit, &pose)?.assembled();
    let flight = Modes::try_new(&to_dynamic(&relaxed.stiffness), &to_dynamic(&relaxed.mass))?;
    Ok(Some(GravityEffect {
        gravity_m_per_s2: model.gravity_m_per_s2,
        ground_tensions_n: ground.tensions_n,
        ground_hz: ground_modes.frequencies_hz(),
        springback,
        flight_hz: flight.frequencies_hz(),
        flight_at_ground_pose_hz: at_ground_pose.frequencies_hz(),
    }))
}
