//! The hexapod's stiffness, modes and frequencies at any pose of its workspace.
//!
//! # What "K at a pose" means
//!
//! The hexapod is *commanded* to the pose: each actuated leg is set to the length the pose
//! needs (inverse kinematics, [`crate::kinematics`]), so the legs' free lengths are the
//! commanded lengths and the pose is an equilibrium in which every leg carries its preload and
//! its share of the platform's weight, as at home. The model at the pose is the whole model on
//! the posed geometry ([`posed_model`]), assembled like the home one ([`crate::assembled`]):
//!
//! ```text
//! K(q) = Σᵢ T(rᵢ)ᵀ R₆ᵢ(q) K_L,i(lᵢ) R₆ᵢ(q)ᵀ T(rᵢ) + K_G(q),     M(q) = M_P + Σᵢ M_strut,i(q)
//! ```
//!
//! with the posed legs in the displaced platform frame `{P'}` at the displaced reference point:
//! each leg's whole leg-frame stiffness `K_L` (axial `E A / l` at the commanded length, bending
//! and flexure joints at that length) turns with the leg's frame `{L_i}(q)` (the leg frame of
//! [`crate::geometry`] built on the posed leg direction); the geometric stiffness `K_G(q)` is
//! that of the preloads and of the weight's leg tensions at the pose (gravity expressed in
//! `{P'}` axes, `g' = Rᵀ g`); each strut's small-motion mass matrix is the posed strut's. The
//! elastic terms are the Hessian of the legs' strain energy at the pose; the tension terms
//! `kᵢ (lᵢ - lᵢ*) ∇²lᵢ` of a passive hexapod pushed off home do not arise, because every leg is
//! at its commanded free length.
//!
//! The platform carries its own frame, so its mass matrix in `{P'}` axes at the displaced
//! reference point is the home one, and the modes at a pose solve `K(q) v = λ M(q) v`.
//!
//! At the home pose the posed geometry is the model's, bit for bit, and so are `K` and `M`.

use nalgebra::DMatrix;

use crate::geometry::{Geometry, LEG_COUNT};
use crate::kinematics::{KinematicsError, Pose, jacobian, posed_geometry};
use crate::limits::{JointAngles, LimitViolation, check_limits, joint_angles};
use crate::math::{Mat6, Vec3, to_dynamic};
use crate::model::Model;
use crate::modes::{Modes, ModesError};
use crate::stiffness::{Stiffness, StiffnessError, check_restrains_all_motions};

/// Why a pose cannot be analysed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PoseError {
    /// A coordinate of the pose is NaN or infinite.
    #[error("pose coordinates must be finite numbers")]
    NotFinite,
    /// The legs cannot reach the pose.
    #[error(transparent)]
    Kinematics(#[from] KinematicsError),
    /// The pose is outside the stroke or joint limits.
    #[error("pose is unreachable: {0}")]
    Limit(LimitViolation),
    /// The legs do not restrain the platform at the pose.
    #[error("singular configuration at this pose: {0}")]
    Singular(StiffnessError),
    /// The eigenproblem failed.
    #[error(transparent)]
    Modes(#[from] ModesError),
    /// The model holds what the posed hexapod cannot carry ([`POSED_CANNOT_CARRY`]).
    #[error(transparent)]
    Unsupported(#[from] crate::assembled::Unsupported),
}

/// What the posed hexapod (the platform on its legs, base held) cannot carry: the whole
/// model of a free base and its appendages (`hexaflex analyze` and `spacecraft` give it at the
/// nominal pose).
pub const POSED_CANNOT_CARRY: &[crate::assembled::Physics] = &[
    crate::assembled::Physics::FreeBase,
    crate::assembled::Physics::Appendages,
];

// Manual conversions: the messages above already include the inner error, so it is not also
// given as the error's source (which would print it twice in a chain).
impl From<LimitViolation> for PoseError {
    fn from(e: LimitViolation) -> Self {
        Self::Limit(e)
    }
}

impl From<StiffnessError> for PoseError {
    fn from(e: StiffnessError) -> Self {
        Self::Singular(e)
    }
}

/// The whole model commanded to `pose`, in the displaced platform frame `{P'}` (module doc):
/// the posed legs, gravity in `{P'}` axes, everything else the model's.
pub fn posed_model(model: &Model, pose: &Pose) -> Result<Model, KinematicsError> {
    let mut posed = model.clone();
    posed.geometry = posed_geometry(&model.geometry, &model.reference_m, pose)?;
    if model.gravity_m_per_s2 != Vec3::zeros() {
        posed.gravity_m_per_s2 = pose.rotation_matrix().transpose() * model.gravity_m_per_s2;
    }
    Ok(posed)
}

/// A hexapod at a commanded pose: legs, stiffness and modes (see the module doc).
#[derive(Debug, Clone)]
pub struct PoseAnalysis {
    /// The pose.
    pub pose: Pose,
    /// The legs in the displaced platform frame `{P'}`.
    pub geometry: Geometry,
    /// Commanded leg lengths (m).
    pub leg_lengths_m: [f64; LEG_COUNT],
    /// Their change from the home lengths (m).
    pub leg_length_changes_m: [f64; LEG_COUNT],
    /// Each leg's axial stiffness at its commanded length (N/m).
    pub axial_stiffness_n_per_m: [f64; LEG_COUNT],
    /// The joint angles.
    pub joint_angles: JointAngles,
    /// The leg Jacobian (rows `Jᵢ`) at the displaced reference point, `{P'}` axes.
    pub jacobian: Mat6,
    /// `K(q)` (every term, module doc) at the displaced reference point in `{P'}` axes; its
    /// `reference_m` is the
    /// reference point's coordinates in `{P'}` (the same numbers as at home).
    pub stiffness: Stiffness,
    /// The modes of `(K(q), M)`.
    pub modes: Modes,
}

impl PoseAnalysis {
    /// The model commanded to `pose`: kinematics, limits, stiffness, modes.
    pub fn try_new(model: &Model, pose: &Pose) -> Result<Self, PoseError> {
        model.refuse("pose", POSED_CANNOT_CARRY)?;
        if !(pose.translation_m.iter().all(|v| v.is_finite())
            && pose.rotation.coords.iter().all(|v| v.is_finite()))
        {
            return Err(PoseError::NotFinite);
        }
        let reference = model.reference_m;
        let posed = posed_model(model, pose)?;
        let geometry = posed.geometry.clone();
        let angles = joint_angles(&model.geometry, &geometry, &pose.rotation_matrix());
        check_limits(&model.limits, &model.geometry, &geometry, &angles)?;
        let legs = geometry.legs();
        let leg_lengths_m = legs.map(|l| l.length_m);
        let home = model.geometry.legs();
        let leg_length_changes_m = std::array::from_fn(|i| leg_lengths_m[i] - home[i].length_m);
        let axial_stiffness_n_per_m = posed.axial_stiffnesses_n_per_m();
        let assembled = posed.assembled();
        let stiffness = Stiffness {
            matrix: assembled.stiffness,
            reference_m: reference,
        };
        check_restrains_all_motions(&stiffness.matrix, geometry.length_scale_m(&reference))?;
        let modes = Modes::try_new(&to_dynamic(&stiffness.matrix), &to_dynamic(&assembled.mass))?;
        Ok(Self {
            pose: *pose,
            jacobian: jacobian(&geometry, &reference),
            geometry,
            leg_lengths_m,
            leg_length_changes_m,
            axial_stiffness_n_per_m,
            joint_angles: angles,
            stiffness,
            modes,
        })
    }

    /// The displaced reference point `o + t` (m, `{P}` at equilibrium).
    pub fn displaced_reference_m(&self, model: &Model) -> Vec3 {
        model.reference_m + self.pose.translation_m
    }

    /// `K(q)` as a dynamically sized matrix.
    pub fn stiffness_dynamic(&self) -> DMatrix<f64> {
        to_dynamic(&self.stiffness.matrix)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_home_pose_is_the_core_model_bit_for_bit() {
        let model = Model::athena();
        let a = PoseAnalysis::try_new(&model, &Pose::home()).unwrap();
        assert_eq!(a.stiffness, model.stiffness());
        assert_eq!(a.leg_length_changes_m, [0.0; 6]);
    }

    #[test]
    fn a_longer_leg_is_softer() {
        // Rising along z lengthens every leg: k = EA/l drops and the legs turn towards z.
        let model = Model::athena();
        let up =
            PoseAnalysis::try_new(&model, &Pose::new(Vec3::new(0.0, 0.0, 0.02), Vec3::zeros()))
                .unwrap();
        for (k, k0) in up
            .axial_stiffness_n_per_m
            .iter()
            .zip(model.axial_stiffnesses_n_per_m())
        {
            assert!(*k < k0);
        }
    }
}
