//! A model's design requirements, as data; [`crate::requirements`] evaluates them.

use crate::math::{Vec3, Vec6};

/// The requirements of a model. `None` is no requirement.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Requirements {
    /// Lowest acceptable first natural frequency, base hard-mounted (Hz).
    pub min_first_frequency_hz: Option<f64>,
    /// Largest acceptable axial leg force under the quasi-static load (N).
    pub max_leg_force_n: Option<f64>,
    /// Largest acceptable elastic leg length change under the quasi-static load (m).
    pub max_leg_deflection_m: Option<f64>,
    /// The base's quasi-static acceleration (m/s², `{P}` axes).
    pub quasi_static_acceleration_m_per_s2: Vec3,
    /// The external quasi-static wrench on the platform at the reference point (N, N m).
    pub quasi_static_wrench: Vec6,
    /// Smallest acceptable separation between hexapod and appendage modes (Hz).
    pub min_mode_separation_hz: Option<f64>,
}

impl Requirements {
    /// Whether no requirement is set.
    pub fn is_empty(&self) -> bool {
        self.min_first_frequency_hz.is_none()
            && self.max_leg_force_n.is_none()
            && self.max_leg_deflection_m.is_none()
            && self.min_mode_separation_hz.is_none()
    }

    /// Whether a quasi-static load is given.
    pub fn has_load(&self) -> bool {
        self.quasi_static_acceleration_m_per_s2 != Vec3::zeros()
            || self.quasi_static_wrench != Vec6::zeros()
    }
}
