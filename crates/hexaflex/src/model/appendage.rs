//! A flexible appendage (solar array, antenna) of a free base, as cantilevered modal data;
//! [`crate::spacecraft`] couples it to the main body.

use nalgebra::DMatrix;

use crate::math::{Vec3, to_dynamic, transport};

/// A flexible appendage cantilevered on the main body ([`crate::spacecraft`] couples it). `frequencies_hz`,
/// `damping_ratios` and the columns of `participation` agree in number (the model file's
/// validation ensures it; a hand-built value must too).
#[derive(Debug, Clone, PartialEq)]
pub struct Appendage {
    /// A label, used in DOF names (`<name>_q<j>`).
    pub name: String,
    /// The clamped root `a` (m, `{P}` at equilibrium).
    pub attachment_point_m: Vec3,
    /// Cantilevered natural frequencies (Hz), all positive.
    pub frequencies_hz: Vec<f64>,
    /// Modal damping ratios, one per mode, non-negative.
    pub damping_ratios: Vec<f64>,
    /// The participation matrix `L_a` (6xN) at the attachment point, `{P}` axes.
    pub participation: DMatrix<f64>,
}

impl Appendage {
    /// Number of modes.
    pub fn mode_count(&self) -> usize {
        self.frequencies_hz.len()
    }

    /// `L = T(a - o)ᵀ L_a`: the participation for the main body's twist at `reference_m`.
    pub fn participation_at(&self, reference_m: &Vec3) -> DMatrix<f64> {
        let t = to_dynamic(&transport(&(self.attachment_point_m - reference_m)));
        t.transpose() * &self.participation
    }

    /// The names of its modal DOFs, `<name>_q1`, `<name>_q2`, ...
    pub fn dof_names(&self) -> Vec<String> {
        (1..=self.mode_count())
            .map(|j| format!("{}_q{j}", self.name))
            .collect()
    }

    /// Angular frequencies `ω_j` (rad/s).
    pub fn angular_frequencies(&self) -> impl Iterator<Item = f64> + '_ {
        self.frequencies_hz
            .iter()
            .map(|f| std::f64::consts::TAU * f)
    }
}
