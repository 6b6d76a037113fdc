//! `hexaflex pose --json`: the hexapod commanded to a pose: leg lengths, joint angles, the
//! Jacobian and the stiffness at the displaced reference point in the displaced platform
//! frame's axes, and the natural frequencies.

use serde::Serialize;

use crate::kinematics::Pose;
use crate::load::Loaded;
use crate::math::{Mat6, Vec3};
use crate::pose::PoseAnalysis;

/// The pose of a translation (m) and a rotation vector (deg) about the reference point.
pub fn pose_of(translation: &[f64; 3], rotation_deg: &[f64; 3]) -> Pose {
    Pose::new(
        Vec3::from(*translation),
        Vec3::from(*rotation_deg).map(f64::to_radians),
    )
}

#[derive(Debug, Clone, Serialize)]
pub struct Units {
    pub translation: &'static str,
    pub rotation_deg: &'static str,
    pub stiffness: &'static str,
    pub frame: &'static str,
}

/// The JSON shape of `pose --json`.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    pub name: String,
    pub source: String,
    pub physics: Vec<&'static str>,
    pub units: Units,
    pub translation: [f64; 3],
    pub rotation_deg: [f64; 3],
    pub reference_point: [f64; 3],
    pub displaced_reference_point: [f64; 3],
    pub leg_lengths_m: [f64; 6],
    pub leg_length_changes_m: [f64; 6],
    pub leg_stiffness_n_per_m: [f64; 6],
    pub base_joint_angles_deg: [f64; 6],
    pub platform_joint_angles_deg: [f64; 6],
    pub jacobian: [[f64; 6]; 6],
    pub stiffness: [[f64; 6]; 6],
    pub frequencies_hz: Vec<f64>,
}

pub const UNITS: Units = Units {
    translation: "m: displacement of the reference point, platform frame at equilibrium",
    rotation_deg: "deg: rotation vector about the reference point (axis times angle)",
    stiffness: "N/m, N/rad, N m/rad by block, DOF order [x, y, z, rx, ry, rz]",
    frame: "stiffness and jacobian at the displaced reference point, in the displaced platform frame's axes",
};

fn rows(m: &Mat6) -> [[f64; 6]; 6] {
    std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]))
}

impl Report {
    /// The summary of `a`, the pose analysis of `loaded`'s model.
    pub fn new(loaded: &Loaded, a: &PoseAnalysis) -> Self {
        let model = &loaded.model;
        let deg = |v: [f64; 6]| v.map(f64::to_degrees);
        Self {
            name: model.name.clone(),
            source: loaded.origin(),
            physics: super::physics_names(model),
            units: UNITS,
            translation: a.pose.translation_m.into(),
            rotation_deg: a.pose.rotation_vector_rad().map(f64::to_degrees).into(),
            reference_point: model.reference_m.into(),
            displaced_reference_point: a.displaced_reference_m(model).into(),
            leg_lengths_m: a.leg_lengths_m,
            leg_length_changes_m: a.leg_length_changes_m,
            leg_stiffness_n_per_m: a.axial_stiffness_n_per_m,
            base_joint_angles_deg: deg(a.joint_angles.base_rad),
            platform_joint_angles_deg: deg(a.joint_angles.platform_rad),
            jacobian: rows(&a.jacobian),
            stiffness: rows(&a.stiffness.matrix),
            frequencies_hz: a.modes.frequencies_hz().iter().copied().collect(),
        }
    }
}
