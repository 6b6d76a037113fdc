//! Frequency responses of a linear system `M ẍ + C ẋ + K x = f`: the transfer from one input
//! (a generalised force: a wrench component at the reference point) to one output DOF.
//!
//! # Definition
//!
//! For `f = e_in F e^{jωt}` the steady response is `x = H(jω) F e^{jωt}` with
//!
//! ```text
//! H(jω) = e_outᵀ (K - ω² M + jω C)⁻¹ e_in          (SI: m/N, rad/N, m/(N m), rad/(N m))
//! |H|,   20 log₁₀ |H| dB (re 1 SI unit),   arg H in degrees, in (-180, 180]
//! ```
//!
//! solved by LU with partial pivoting (Golub and Van Loan, §3.4) at each frequency.
//!
//! # Poles
//!
//! An undamped system (`C = 0`) has `|H| = ∞` at its natural frequencies. A grid point within
//! [`POLE_GAP`] (relative) of a natural frequency is moved to that distance from it, on the side
//! it was on (below it if exactly on it), so a pole is never hit exactly; [`with_modal_damping`]
//! instead adds a small damping ratio `ζ` to every mode on request.

use nalgebra::{Complex, DMatrix, DVector};

use crate::modes::ModesError;
use crate::system::{LinearSystem, UnknownInput};

/// Closest relative distance of a grid point to an undamped pole: `1e-6`, where `|H|` is about
/// `5e5` times the static response, far above any plot and far from overflow.
pub const POLE_GAP: f64 = 1e-6;

/// The most grid points: far more than any plot needs; a guard against a typo.
pub const MAX_POINTS: usize = 1_000_000;

/// Why a frequency response cannot be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FreqRespError {
    /// A bad grid.
    #[error(
        "frequency grid needs 0 < from < to and 2 to {MAX_POINTS} points (got from {from_hz} Hz, to {to_hz} Hz, {points} points)"
    )]
    Grid {
        /// Lowest frequency (Hz).
        from_hz: f64,
        /// Highest frequency (Hz).
        to_hz: f64,
        /// Points.
        points: usize,
    },
    /// An input or output index outside the system.
    #[error("DOF index {index} outside the system's {len} DOFs")]
    Dof {
        /// The index.
        index: usize,
        /// The system's size.
        len: usize,
    },
    /// `K - ω²M + jωC` is singular at a grid point.
    #[error("the dynamic stiffness is singular at {frequency_hz} Hz (a pole)")]
    Singular {
        /// The frequency (Hz).
        frequency_hz: f64,
    },
    /// A damping ratio that is negative or not finite.
    #[error("damping ratio must be a finite number >= 0 (got {0})")]
    DampingRatio(f64),
    /// The modes needed for modal damping failed.
    #[error(transparent)]
    Modes(#[from] ModesError),
    /// An input name the system does not have.
    #[error(transparent)]
    UnknownInput(#[from] UnknownInput),
    /// An output name the system does not have.
    #[error("`{name}` is not a DOF of this model (one of {dofs})")]
    UnknownOutput {
        /// The name given.
        name: String,
        /// The DOFs there are, comma-separated.
        dofs: String,
    },
}

/// The DOF indices of the transfer from the input `input` (`fx` ... `tz`, `base_fx` ...) to the
/// output DOF `output` (`x` ... `rz`, `base_x` ...) of `system`.
pub fn transfer_dofs(
    system: &LinearSystem,
    input: &str,
    output: &str,
) -> Result<(usize, usize), FreqRespError> {
    let input_index = system.input_index(input)?;
    let output_index = system
        .dof_index(output)
        .ok_or_else(|| FreqRespError::UnknownOutput {
            name: output.to_string(),
            dofs: system.dofs().join(", "),
        })?;
    Ok((input_index, output_index))
}

/// `points` frequencies from `from_hz` to `to_hz`, equally spaced in `log f`, both ends included.
pub fn log_grid(from_hz: f64, to_hz: f64, points: usize) -> Result<Vec<f64>, FreqRespError> {
    let ok = from_hz.is_finite()
        && to_hz.is_finite()
        && from_hz > 0.0
        && to_hz > from_hz
        && (2..=MAX_POINTS).contains(&points);
    if !ok {
        return Err(FreqRespError::Grid {
            from_hz,
            to_hz,
            points,
        });
    }
    let (a, b) = (from_hz.ln(), to_hz.ln());
    Ok((0..points)
        .map(|i| {
            if i + 1 == points {
                to_hz
            } else {
                (a + (b - a) * i as f64 / (points - 1) as f64).exp()
            }
        })
        .collect())
}

/// The grid with every point kept at least [`POLE_GAP`] (relative) from each of `poles_hz`.
pub fn avoiding_poles(grid_hz: &[f64], poles_hz: &[f64]) -> Vec<f64> {
    grid_hz
        .iter()
        .map(|&f| {
            let mut f = f;
            for &p in poles_hz.iter().filter(|p| **p > 0.0) {
                if (f - p).abs() < POLE_GAP * p {
                    f = if f > p {
                        p * (1.0 + POLE_GAP)
                    } else {
                        p * (1.0 - POLE_GAP)
                    };
                }
            }
            f
        })
        .collect()
}

/// `system` with `C` replaced by modal damping of ratio `ratio` on every mode:
/// `C = M Φ diag(2 ζ ω_j) Φᵀ M` (`Φ` mass-normalised, so `Φᵀ C Φ = diag(2 ζ ω_j)`).
pub fn with_modal_damping(
    system: &LinearSystem,
    ratio: f64,
) -> Result<LinearSystem, FreqRespError> {
    if !(ratio.is_finite() && ratio >= 0.0) {
        return Err(FreqRespError::DampingRatio(ratio));
    }
    let modes = system.modes()?;
    let phi = modes.shapes();
    let d = DMatrix::from_diagonal(&modes.angular_frequencies().map(|w| 2.0 * ratio * w));
    let mphi = system.mass() * phi;
    let c = &mphi * d * mphi.transpose();
    match LinearSystem::try_new(
        system.mass().clone(),
        c,
        system.stiffness().clone(),
        system.dofs().to_vec(),
    ) {
        Ok(s) => Ok(s),
        Err(e) => unreachable!("same sizes as a valid system: {e}"),
    }
}

/// `H(jω)` on a grid.
#[derive(Debug, Clone, PartialEq)]
pub struct FrequencyResponse {
    frequencies_hz: Vec<f64>,
    values: Vec<Complex<f64>>,
}

impl FrequencyResponse {
    /// `H(j 2π f)` from DOF `input` (a generalised force) to DOF `output`, at each of
    /// `frequencies_hz` (module doc).
    pub fn try_new(
        system: &LinearSystem,
        input: usize,
        output: usize,
        frequencies_hz: &[f64],
    ) -> Result<Self, FreqRespError> {
        let n = system.len();
        for index in [input, output] {
            if index >= n {
                return Err(FreqRespError::Dof { index, len: n });
            }
        }
        let c = |m: &DMatrix<f64>| m.map(|v| Complex::new(v, 0.0));
        let (m, d, k) = (c(system.mass()), c(system.damping()), c(system.stiffness()));
        let mut e = DVector::from_element(n, Complex::new(0.0, 0.0));
        e[input] = Complex::new(1.0, 0.0);
        let mut values = Vec::with_capacity(frequencies_hz.len());
        for &f in frequencies_hz {
            let w = std::f64::consts::TAU * f;
            let dynamic = &k - &m * Complex::new(w * w, 0.0) + &d * Complex::new(0.0, w);
            let x = dynamic
                .lu()
                .solve(&e)
                .filter(|x| x.iter().all(|v| v.re.is_finite() && v.im.is_finite()))
                .ok_or(FreqRespError::Singular { frequency_hz: f })?;
            values.push(x[output]);
        }
        Ok(Self {
            frequencies_hz: frequencies_hz.to_vec(),
            values,
        })
    }

    /// The grid (Hz).
    pub fn frequencies_hz(&self) -> &[f64] {
        &self.frequencies_hz
    }

    /// `H` at each frequency.
    pub fn values(&self) -> &[Complex<f64>] {
        &self.values
    }

    /// `|H|` (SI output per input).
    pub fn magnitude(&self) -> Vec<f64> {
        self.values.iter().map(|h| h.norm()).collect()
    }

    /// `20 log₁₀ |H|` (dB re 1 SI unit).
    pub fn magnitude_db(&self) -> Vec<f64> {
        self.values
            .iter()
            .map(|h| 20.0 * h.norm().log10())
            .collect()
    }

    /// `arg H` (deg), in `(-180, 180]`.
    pub fn phase_deg(&self) -> Vec<f64> {
        self.values
            .iter()
            .map(|h| {
                let p = h.im.atan2(h.re).to_degrees();
                if p <= -180.0 { p + 360.0 } else { p }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn oscillator(c: f64) -> LinearSystem {
        let m = DMatrix::from_element(1, 1, 2.0);
        let k = DMatrix::from_element(1, 1, 800.0);
        LinearSystem::try_new(m, DMatrix::from_element(1, 1, c), k, vec!["x".into()]).unwrap()
    }

    #[test]
    fn a_single_oscillator_has_the_textbook_response() {
        // ω_n = 20 rad/s; H = 1 / (k - ω² m + jωc).
        let sys = oscillator(4.0);
        let f = [0.5, 20.0 / std::f64::consts::TAU, 10.0];
        let h = FrequencyResponse::try_new(&sys, 0, 0, &f).unwrap();
        for (i, &fi) in f.iter().enumerate() {
            let w = std::f64::consts::TAU * fi;
            let expected = Complex::new(1.0, 0.0) / Complex::new(800.0 - 2.0 * w * w, 4.0 * w);
            assert_relative_eq!(h.values()[i].re, expected.re, max_relative = 1e-12);
            assert_relative_eq!(h.values()[i].im, expected.im, max_relative = 1e-12);
        }
        // At resonance the phase is -90 degrees and |H| = 1 / (c ω_n).
        assert_relative_eq!(h.phase_deg()[1], -90.0, epsilon = 1e-9);
        assert_relative_eq!(h.magnitude()[1], 1.0 / (4.0 * 20.0), max_relative = 1e-12);
        assert_relative_eq!(h.magnitude_db()[0], 20.0 * h.magnitude()[0].log10());
    }

    #[test]
    fn the_grid_is_logarithmic_and_keeps_off_the_poles() {
        let g = log_grid(1.0, 1000.0, 4).unwrap();
        assert_relative_eq!(
            g.as_slice(),
            [1.0, 10.0, 100.0, 1000.0].as_slice(),
            max_relative = 1e-12
        );
        let moved = avoiding_poles(&g, &[10.0, 999.9999999]);
        assert_relative_eq!(moved[1], 10.0 * (1.0 - POLE_GAP));
        assert_relative_eq!(moved[3], 999.9999999 * (1.0 + POLE_GAP));
        assert!(log_grid(10.0, 1.0, 5).is_err());
        assert!(log_grid(0.0, 1.0, 5).is_err());
        assert!(log_grid(1.0, 2.0, 1).is_err());
        // An undamped oscillator evaluated next to its pole stays finite, and in phase below it.
        let f_n = 20.0 / std::f64::consts::TAU;
        let grid = avoiding_poles(&[f_n], &[f_n]);
        let h = FrequencyResponse::try_new(&oscillator(0.0), 0, 0, &grid).unwrap();
        // |H| = 1 / (k · 2e-6): 5e5 times the static 1/k.
        assert!(h.magnitude()[0].is_finite() && h.magnitude()[0] > 1e5 / 800.0);
        assert_eq!(h.phase_deg()[0], 0.0);
    }

    /// The direct solve against the modal sum `H = Σ_j φ_out,j φ_in,j / (ω_j² - ω²)` (mass-normalised
    /// modes), for every input and output of the paper's hexapod.
    #[test]
    fn the_direct_solve_is_the_modal_sum() {
        let sys = LinearSystem::of_model(&crate::Model::athena());
        let modes = sys.modes().unwrap();
        let (phi, w2) = (modes.shapes(), modes.eigenvalues());
        let f = [17.0, 150.0, 375.0, 2000.0];
        for input in 0..6 {
            for output in 0..6 {
                let h = FrequencyResponse::try_new(&sys, input, output, &f).unwrap();
                for (k, fk) in f.iter().enumerate() {
                    let w = std::f64::consts::TAU * fk;
                    let modal: f64 = (0..6)
                        .map(|j| phi[(output, j)] * phi[(input, j)] / (w2[j] - w * w))
                        .sum();
                    // Round-off scale: the largest modal terms at this frequency.
                    let scale = (0..6)
                        .map(|j| phi.column(j).amax().powi(2) / (w2[j] - w * w).abs())
                        .sum::<f64>();
                    assert!(
                        (h.values()[k].re - modal).abs() <= 1e-10 * scale,
                        "{input} {output} {fk}"
                    );
                    assert_eq!(h.values()[k].im, 0.0);
                }
            }
        }
    }

    #[test]
    fn modal_damping_gives_the_requested_ratio() {
        let sys = with_modal_damping(&oscillator(0.0), 0.02).unwrap();
        // c = 2 ζ ω_n m = 2 * 0.02 * 20 * 2.
        assert_relative_eq!(sys.damping()[(0, 0)], 1.6, max_relative = 1e-12);
        assert!(with_modal_damping(&oscillator(0.0), -1.0).is_err());
    }
}
