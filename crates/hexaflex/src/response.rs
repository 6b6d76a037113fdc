//! The analytic impulse response as a sum of sines (the paper's Eqs. 11-18 and Table A2).
//!
//! # Model
//!
//! `M ẍ + K x = w δ(t)` from rest: the impulse `w` (N s, N m s; Table A2 prints N and N m,
//! `PAPER-NOTES.md` item 5) sets the initial velocity `ẋ(0⁺) = M⁻¹ w`. With mass-normalised
//! modes `Φ` (`Φᵀ M Φ = I`, so `P⁻¹ M⁻¹ = Φᵀ` in Eq. 11's notation):
//!
//! ```text
//! x_i(t) = Σ_j Φ_ij α_j sin(ω_j t),    α_j = u_j / ω_j,    u = Φᵀ w          (Eqs. 14-18)
//! ```
//!
//! A rigid-body mode (`ω_j = 0`) contributes the drift `Φ_ij u_j t` instead.
//!
//! The amplitudes `Φ_ij α_j` do not depend on how the modes are normalised, but the split of a
//! repeated frequency into modes is arbitrary; the sum of the terms at one frequency is not.
//! So terms are reported per distinct frequency: terms whose frequencies differ by less than
//! [`crate::modes::REPEATED_TOLERANCE`] (relative) are merged, and terms smaller than
//! [`NEGLIGIBLE_AMPLITUDE`] times the largest term of the whole response (all outputs of the
//! same impulse) are dropped.

use nalgebra::DVector;

use crate::modes::{Modes, repeated};

/// Terms below this fraction of the response's largest term are dropped as round-off.
pub const NEGLIGIBLE_AMPLITUDE: f64 = 1e-12;

/// The paper's Table A2 impulse: 0.01 N s for forces, 0.01 N m s for torques.
pub const TABLE_A2_IMPULSE: f64 = 0.01;

/// The names of the six impulse inputs, in DOF order.
pub const INPUT_NAMES: [&str; 6] = ["fx", "fy", "fz", "tx", "ty", "tz"];

/// One oscillation of one output DOF.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Term {
    /// Frequency `f = ω / 2π` (Hz). Zero for a rigid-body drift.
    pub frequency_hz: f64,
    /// Amplitude (m or rad) of `sin(ω t)`; for a drift (`f = 0`), the rate (m/s or rad/s) that
    /// multiplies `t`.
    pub amplitude: f64,
}

impl Term {
    /// The term's value at time `t` (s).
    pub fn value(&self, t: f64) -> f64 {
        let omega = std::f64::consts::TAU * self.frequency_hz;
        if omega == 0.0 {
            self.amplitude * t
        } else {
            self.amplitude * (omega * t).sin()
        }
    }

    /// The term's rate of change at time `t` (s).
    pub fn rate(&self, t: f64) -> f64 {
        let omega = std::f64::consts::TAU * self.frequency_hz;
        if omega == 0.0 {
            self.amplitude
        } else {
            self.amplitude * omega * (omega * t).cos()
        }
    }

    /// The term's second derivative at time `t` (s).
    pub fn acceleration(&self, t: f64) -> f64 {
        let omega = std::f64::consts::TAU * self.frequency_hz;
        -self.amplitude * omega * omega * (omega * t).sin()
    }
}

/// The response of every output DOF to one impulse.
#[derive(Debug, Clone, PartialEq)]
pub struct ImpulseResponse {
    impulse: DVector<f64>,
    outputs: Vec<Vec<Term>>,
}

impl ImpulseResponse {
    /// The response of the system with the given modes to the impulse `impulse` (N s, N m s).
    ///
    /// # Panics
    ///
    /// If `impulse` does not have one entry per DOF of `modes` (a programming error).
    pub fn new(modes: &Modes, impulse: &DVector<f64>) -> Self {
        let n = modes.len();
        assert_eq!(
            impulse.len(),
            n,
            "impulse size must match the number of DOFs"
        );
        let shapes = modes.shapes();
        let omegas = modes.angular_frequencies();
        let frequencies = modes.frequencies_hz();
        let u = shapes.transpose() * impulse;
        let mut outputs: Vec<Vec<Term>> = (0..n)
            .map(|i| {
                let mut terms: Vec<Term> = Vec::new();
                for j in 0..n {
                    let alpha = if omegas[j] == 0.0 {
                        u[j]
                    } else {
                        u[j] / omegas[j]
                    };
                    let amplitude = shapes[(i, j)] * alpha;
                    match terms.last_mut() {
                        Some(last) if repeated(last.frequency_hz, frequencies[j]) => {
                            last.amplitude += amplitude
                        }
                        _ => terms.push(Term {
                            frequency_hz: frequencies[j],
                            amplitude,
                        }),
                    }
                }
                terms
            })
            .collect();
        let largest = outputs
            .iter()
            .flatten()
            .fold(0.0_f64, |a, t| a.max(t.amplitude.abs()));
        for terms in &mut outputs {
            terms.retain(|t| t.amplitude.abs() > NEGLIGIBLE_AMPLITUDE * largest);
        }
        Self {
            impulse: impulse.clone(),
            outputs,
        }
    }

    /// The impulse that excites the response (N s, N m s).
    pub fn impulse(&self) -> &DVector<f64> {
        &self.impulse
    }

    /// The oscillations of output DOF `dof`, by ascending frequency.
    pub fn terms(&self, dof: usize) -> &[Term] {
        &self.outputs[dof]
    }

    /// The oscillations of every output DOF.
    pub fn outputs(&self) -> &[Vec<Term>] {
        &self.outputs
    }

    /// The displacement `x(t)` (m, rad).
    pub fn displacement(&self, t: f64) -> DVector<f64> {
        DVector::from_iterator(
            self.outputs.len(),
            self.outputs
                .iter()
                .map(|ts| ts.iter().map(|x| x.value(t)).sum()),
        )
    }

    /// The velocity `ẋ(t)` (m/s, rad/s).
    pub fn velocity(&self, t: f64) -> DVector<f64> {
        DVector::from_iterator(
            self.outputs.len(),
            self.outputs
                .iter()
                .map(|ts| ts.iter().map(|x| x.rate(t)).sum()),
        )
    }

    /// The acceleration `ẍ(t)` (m/s², rad/s²).
    pub fn acceleration(&self, t: f64) -> DVector<f64> {
        DVector::from_iterator(
            self.outputs.len(),
            self.outputs
                .iter()
                .map(|ts| ts.iter().map(|x| x.acceleration(t)).sum()),
        )
    }
}

/// The six unit cases of Table A2: each input axis alone, with the given impulse (N s or N m s).
/// Entry `k` is the response to input [`INPUT_NAMES`]`[k]`.
pub fn table_a2(modes: &Modes, impulse: f64) -> Vec<ImpulseResponse> {
    (0..modes.len())
        .map(|k| {
            let mut w = DVector::zeros(modes.len());
            w[k] = impulse;
            ImpulseResponse::new(modes, &w)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use nalgebra::DMatrix;

    #[test]
    fn a_single_oscillator_rings_at_v0_over_omega() {
        let k = DMatrix::from_element(1, 1, 400.0);
        let m = DMatrix::from_element(1, 1, 4.0);
        let modes = Modes::try_new(&k, &m).unwrap();
        let r = ImpulseResponse::new(&modes, &DVector::from_element(1, 2.0));
        // ω = 10 rad/s, v0 = 0.5 m/s: x(t) = 0.05 sin(10 t).
        let [term] = r.terms(0) else {
            panic!("one term")
        };
        assert_relative_eq!(
            term.frequency_hz,
            10.0 / std::f64::consts::TAU,
            max_relative = 1e-14
        );
        assert_relative_eq!(term.amplitude, 0.05, max_relative = 1e-14);
    }

    #[test]
    fn a_free_mass_drifts() {
        let k = DMatrix::from_element(1, 1, 0.0);
        let m = DMatrix::from_element(1, 1, 2.0);
        let modes = Modes::try_new(&k, &m).unwrap();
        let r = ImpulseResponse::new(&modes, &DVector::from_element(1, 3.0));
        assert_relative_eq!(r.displacement(2.0)[0], 3.0, max_relative = 1e-14);
    }
}
