//! What each part of the hexapod's stiffness adds to each natural frequency: the legs' axial
//! terms (the paper's model), the struts' bending, shear and torsion, the flexure joints, and
//! the geometric stiffness of the preloads and the weight.
//!
//! # Method
//!
//! `K = K_axial + K_bending + K_joints + K_preload`, each summed over the legs at the
//! reference point ([`crate::leg::LegProperties::leg_frame_parts`] for the first three,
//! [`crate::preload`] for the last). The parts are added one at a time, in that order, and
//! the frequencies recomputed after each (`f_j` is the `j`-th lowest frequency at every step):
//!
//! ```text
//! axial_hz   = f(K_axial)
//! bending_hz = f(K_axial + K_bending) - f(K_axial)
//! joints_hz  = f(K_elastic) - f(K_axial + K_bending)
//! preload_hz = f(K) - f(K_elastic)
//! ```
//!
//! so that the four add up to the model's frequencies exactly. Joints in series with a strut
//! do not add like springs in parallel, so "bending" is the strut's with its flexures freed
//! (spherical) and "joints" what the flexures add to that; both are never negative. For the
//! paper's axial legs every increment is exactly zero.

use nalgebra::DVector;

use crate::math::{Mat6, to_dynamic};
use crate::model::Model;
use crate::modes::{Modes, ModesError};

pub use crate::assembled::StiffnessParts;

impl Model {
    /// `K` split into its parts (module doc).
    pub fn stiffness_parts(&self) -> StiffnessParts {
        self.assembled().parts
    }
}

/// The natural frequencies of the axial model and what each further part adds (Hz, each in
/// the ascending order of its step; module doc).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FrequencyContributions {
    /// The frequencies with the axial terms alone (the paper's model).
    pub axial_hz: Vec<f64>,
    /// What the struts' bending adds.
    pub bending_hz: Vec<f64>,
    /// What the flexure joints add.
    pub joints_hz: Vec<f64>,
    /// What the preloads and the weight add (negative for compression).
    pub preload_hz: Vec<f64>,
}

impl FrequencyContributions {
    /// Whether anything beyond the axial terms changes a frequency.
    pub fn beyond_axial(&self) -> bool {
        self.bending_hz
            .iter()
            .chain(&self.joints_hz)
            .chain(&self.preload_hz)
            .any(|&f| f != 0.0)
    }

    /// The model's frequencies: the sum of the four (Hz).
    pub fn total_hz(&self) -> Vec<f64> {
        (0..self.axial_hz.len())
            .map(|j| self.axial_hz[j] + self.bending_hz[j] + self.joints_hz[j] + self.preload_hz[j])
            .collect()
    }
}

/// The frequency contributions of a model (module doc).
pub fn frequency_contributions(model: &Model) -> Result<FrequencyContributions, ModesError> {
    let assembled = model.assembled();
    let m = to_dynamic(&assembled.mass);
    let frequencies = |k: &Mat6| -> Result<DVector<f64>, ModesError> {
        Ok(Modes::try_new(&to_dynamic(k), &m)?.frequencies_hz())
    };
    let parts = assembled.parts;
    // From the model's own K down, so that the total is the model's frequencies exactly and a
    // part that is exactly zero adds exactly nothing.
    let elastic_k = assembled.elastic;
    let elastic = frequencies(&elastic_k)?;
    let total = if model.is_loaded() {
        frequencies(&assembled.stiffness)?
    } else {
        elastic.clone()
    };
    let with_bending = if parts.joints == Mat6::zeros() {
        elastic.clone()
    } else {
        frequencies(&(parts.axial + parts.bending))?
    };
    let axial = if parts.bending == Mat6::zeros() {
        with_bending.clone()
    } else {
        frequencies(&parts.axial)?
    };
    let diff = |a: &DVector<f64>, b: &DVector<f64>| (a - b).iter().copied().collect();
    Ok(FrequencyContributions {
        axial_hz: axial.iter().copied().collect(),
        bending_hz: diff(&with_bending, &axial),
        joints_hz: diff(&elastic, &with_bending),
        preload_hz: diff(&total, &elastic),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_papers_legs_add_nothing_beyond_the_axial_terms() {
        let c = frequency_contributions(&Model::athena()).unwrap();
        assert!(!c.beyond_axial());
        assert!((c.axial_hz[0] - 120.2847).abs() < 1e-3);
    }
}
