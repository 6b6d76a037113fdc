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
//!
//! # With damping
//!
//! `M ẍ + C ẋ + K x = w δ(t)` rings in decaying sines ([`crate::damping`]):
//!
//! ```text
//! x_i(t) = Σ_k exp(-σ_k t) (A_ik sin(ω_k t) + B_ik cos(ω_k t))
//! ```
//!
//! with damped frequency `ω_k` and decay rate `σ_k = ζ_k ω_n,k` (1/s). With classical damping
//! each mode is `Φ_ij u_j / ω_d,j exp(-σ_j t) sin(ω_d,j t)` and `B = 0`; with non-classical
//! damping the complex modes give both parts (their `B` sum to zero at `t = 0`). Terms are
//! merged when both their frequencies and their decay rates are repeated.

use nalgebra::DVector;

use crate::damping::{DampedSystem, DampingError, Pole};
use crate::modes::{Modes, repeated};

/// Terms below this fraction of the response's largest term are dropped as round-off.
pub const NEGLIGIBLE_AMPLITUDE: f64 = 1e-12;

/// The paper's Table A2 impulse: 0.01 N s for forces, 0.01 N m s for torques.
pub const TABLE_A2_IMPULSE: f64 = 0.01;

/// One oscillation of one output DOF: `exp(-σ t) (A sin(ω t) + B cos(ω t))`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Term {
    /// Frequency `f = ω / 2π` (Hz), damped when the system is. Zero for a rigid-body drift.
    pub frequency_hz: f64,
    /// Amplitude `A` (m or rad) of `sin(ω t)`; for a drift (`f = 0`), the rate (m/s or rad/s)
    /// that multiplies `t`.
    pub amplitude: f64,
    /// Decay rate `σ` of the envelope `exp(-σ t)` (1/s); 0 without damping.
    #[serde(rename = "decay_rate", skip_serializing_if = "is_zero")]
    pub decay_rate_per_s: f64,
    /// Amplitude `B` (m or rad) of `cos(ω t)`: non-zero only with non-classical damping.
    #[serde(skip_serializing_if = "is_zero")]
    pub cos_amplitude: f64,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl Term {
    /// An undamped term `A sin(2π f t)` (a drift `A t` when `f = 0`).
    pub fn new(frequency_hz: f64, amplitude: f64) -> Self {
        Self {
            frequency_hz,
            amplitude,
            decay_rate_per_s: 0.0,
            cos_amplitude: 0.0,
        }
    }

    /// The size of the oscillation, `√(A² + B²)` (m or rad).
    pub fn magnitude(&self) -> f64 {
        self.amplitude.hypot(self.cos_amplitude)
    }

    /// The `n`-th time derivative at `t` (s), `n = 0, 1, 2`.
    fn derivative(&self, t: f64, order: u32) -> f64 {
        let omega = std::f64::consts::TAU * self.frequency_hz;
        let sigma = self.decay_rate_per_s;
        if omega == 0.0 && sigma == 0.0 {
            // A drift A t.
            return match order {
                0 => self.amplitude * t,
                1 => self.amplitude,
                _ => 0.0,
            };
        }
        // d/dt e^{-σt}(a sin + b cos) = e^{-σt}((-σ a - ω b) sin + (ω a - σ b) cos).
        let (mut a, mut b) = (self.amplitude, self.cos_amplitude);
        for _ in 0..order {
            (a, b) = (-sigma * a - omega * b, omega * a - sigma * b);
        }
        (-sigma * t).exp() * (a * (omega * t).sin() + b * (omega * t).cos())
    }

    /// The term's value at time `t` (s).
    pub fn value(&self, t: f64) -> f64 {
        self.derivative(t, 0)
    }

    /// The term's rate of change at time `t` (s).
    pub fn rate(&self, t: f64) -> f64 {
        self.derivative(t, 1)
    }

    /// The term's second derivative at time `t` (s).
    pub fn acceleration(&self, t: f64) -> f64 {
        self.derivative(t, 2)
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
                        _ => terms.push(Term::new(frequencies[j], amplitude)),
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

    /// The response of a damped system to the impulse `impulse` (N s, N m s), as decaying
    /// sines (module doc). Fails for an over-damped mode, whose response does not oscillate.
    ///
    /// # Panics
    ///
    /// If `impulse` does not have one entry per DOF of `system` (a programming error).
    pub fn try_damped(system: &DampedSystem, impulse: &DVector<f64>) -> Result<Self, DampingError> {
        let n = system.len();
        assert_eq!(
            impulse.len(),
            n,
            "impulse size must match the number of DOFs"
        );
        let poles: Vec<Pole> = system.impulse_poles(impulse)?;
        let mut outputs: Vec<Vec<Term>> = (0..n)
            .map(|i| {
                let mut terms: Vec<Term> = Vec::new();
                for p in &poles {
                    let term = Term {
                        frequency_hz: p.frequency_hz,
                        amplitude: p.sin_amplitude[i],
                        decay_rate_per_s: p.decay_rate_per_s,
                        cos_amplitude: p.cos_amplitude[i],
                    };
                    match terms.last_mut() {
                        Some(last)
                            if repeated(last.frequency_hz, term.frequency_hz)
                                && repeated(last.decay_rate_per_s, term.decay_rate_per_s) =>
                        {
                            last.amplitude += term.amplitude;
                            last.cos_amplitude += term.cos_amplitude;
                        }
                        _ => terms.push(term),
                    }
                }
                terms
            })
            .collect();
        let largest = outputs
            .iter()
            .flatten()
            .fold(0.0_f64, |a, t| a.max(t.magnitude()));
        for terms in &mut outputs {
            terms.retain(|t| t.magnitude() > NEGLIGIBLE_AMPLITUDE * largest);
            for t in terms.iter_mut() {
                if t.cos_amplitude.abs() <= NEGLIGIBLE_AMPLITUDE * largest {
                    t.cos_amplitude = 0.0;
                }
            }
        }
        Ok(Self {
            impulse: impulse.clone(),
            outputs,
        })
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
/// Entry `k` is the response to input [`crate::dof::LOAD_NAMES`]`[k]`.
pub fn table_a2(modes: &Modes, impulse: f64) -> Vec<ImpulseResponse> {
    (0..modes.len())
        .map(|k| {
            let mut w = DVector::zeros(modes.len());
            w[k] = impulse;
            ImpulseResponse::new(modes, &w)
        })
        .collect()
}

/// The six Table A2 cases of a damped system (see [`table_a2`]).
pub fn table_a2_damped(
    system: &DampedSystem,
    impulse: f64,
) -> Result<Vec<ImpulseResponse>, DampingError> {
    (0..system.len())
        .map(|k| {
            let mut w = DVector::zeros(system.len());
            w[k] = impulse;
            ImpulseResponse::try_damped(system, &w)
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
