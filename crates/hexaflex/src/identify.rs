//! Blind identification of the oscillations in a sampled signal: windowed-FFT seeding with
//! peak interpolation, then nonlinear least squares by variable projection, with uncertainty
//! estimates.
//!
//! # Model
//!
//! ```text
//! y(t_k) ≈ Σ_j A_j e^{-σ_j t_k} sin(2π f_j t_k + φ_j)  [+ c₀ + c₁ t_k]        t_k = k Δt
//!        = Σ_j e^{-σ_j t_k} (a_j sin ω_j t_k + b_j cos ω_j t_k) [+ ...],  a_j = A_j cos φ_j, b_j = A_j sin φ_j
//! ```
//!
//! with `A_j ≥ 0`, `φ_j ∈ (-π, π]`, `ω_j = 2π f_j`; `σ_j = 0` unless [`IdentifyOptions::damped`];
//! the constant and linear trend (a free body's drift) only with [`IdentifyOptions::trend`].
//! The analytic impulse response is `Σ A sin(ωt)` with signed `A`
//! ([`crate::response::Term`]); [`Component::signed_amplitude`] gives that form.
//!
//! # Method
//!
//! 1. **Seeds** (unless the user gives frequencies): the residual (the signal, detrended when
//!    `trend`) is multiplied by a Hann window, zero-padded ([`IdentifyOptions::zero_padding`])
//!    and transformed (rustfft); the largest local maximum of `|X|` is located between bins by a
//!    parabola through the logarithms of the three bins around it (Gaussian interpolation;
//!    Gasior and Gonzalez, CERN-AB-2004-023), its amplitude estimated as `2|X| / Σ w`.
//! 2. **Refinement** by variable projection (Golub and Pereyra, SIAM J. Numer. Anal. 10 (1973);
//!    Kaufman's Jacobian, BIT 15 (1975)): for the nonlinear parameters `θ = (ω_j [, σ_j])` the
//!    linear coefficients `(a_j, b_j [, c₀, c₁])` are the least-squares solution (a thin QR
//!    by reorthogonalised Gram-Schmidt, [`thin_qr`]), and `θ` minimises the projected residual `‖(I - P(θ)) y‖²` by Levenberg-Marquardt
//!    (Marquardt's diagonal scaling), at most [`IdentifyOptions::max_iterations`] iterations.
//!    A damped search also seeds from ever shorter prefixes of the record (each
//!    [`PREFIX_FACTOR`] shorter, down to [`MIN_PREFIX`] samples) weighted by the falling half
//!    of a Hann window: a stiff, damped mode that dies out within the first percent of a record
//!    sized for the slowest mode has no peak in the whole record's windowed spectrum, but
//!    stands out in a prefix. A prefix's candidate is tried when the whole record's is not
//!    accepted. A two-rate record ([`identify_two_rate`]) seeds from its sparse part, then its
//!    dense part and the prefixes of that.
//! 3. **Greedy search**: components are added one at a time from the residual's spectrum, all
//!    refined jointly after each addition, while there are fewer than
//!    [`IdentifyOptions::max_components`], the new peak lies at least
//!    [`IdentifyOptions::min_separation`] record resolutions `1/T` from the others, its estimated
//!    amplitude is at least [`IdentifyOptions::min_relative_amplitude`] of the largest, and the
//!    fit improves significantly: `ΔRSS / σ̂² ≥ 2 ln(m/2) + `[`IdentifyOptions::detection_threshold`]
//!    (the largest of `m/2` periodogram ordinates of white noise is about `2 ln(m/2)`; the
//!    margin makes a false detection less likely than `e^{-threshold/2}`). With user seeds the
//!    fit starts from exactly those frequencies and searches for nothing else.
//! 4. **Uncertainty**: the asymptotic covariance `σ̂² (JᵀJ)⁻¹` of the full parameter vector, `J`
//!    the Jacobian of the model in every parameter at the solution and
//!    `σ̂² = RSS / (m - p)` (Seber and Wild, *Nonlinear Regression*, §2.1), propagated to `A`
//!    and `φ` to first order. It assumes white residuals: on noise-free simulated signals it is
//!    a scale of the round-off and integration error, not a statistical bound.
//!
//! Frequencies are sought in `[1/T, 0.98 f_Nyquist]`, `T` the record length (the window's).
//! A component may decay by up to [`MAX_DECAY_PER_SAMPLE`] per sample, dying out well within
//! the record.
//!
//! The basis is evaluated by a resynchronised rotation recurrence ([`damped_sin_cos`]) and the
//! Jacobian of the refinement from the basis itself: the sines and cosines were most of the
//! identification's cost.

use nalgebra::{DMatrix, DVector};
use rustfft::FftPlanner;
use rustfft::num_complex::Complex;

/// Options of [`identify`]. Every default says why it is that value.
#[derive(Debug, Clone, PartialEq)]
pub struct IdentifyOptions {
    /// The most components to find. Default 8: a hexapod on a free base has six distinct
    /// flexible frequencies at most, plus margin.
    pub max_components: usize,
    /// Start from these frequencies (Hz) and search no others.
    pub seed_frequencies_hz: Option<Vec<f64>>,
    /// Fit a decay rate `σ_j` per component. Default off (an undamped model).
    pub damped: bool,
    /// Fit a constant and a linear trend. Default off (a fixed base does not drift).
    pub trend: bool,
    /// Components whose estimated amplitude is below this fraction of the largest are not
    /// sought. Default 1e-5: ten times the error RK4 leaves at 100 steps per period (about 1e-6
    /// of the largest oscillation), so such a component could not be told from integration
    /// error.
    pub min_relative_amplitude: f64,
    /// The significance margin of a new component over the noise (see the module doc). Default
    /// 30: a false detection in white noise has probability below `e^{-15}`.
    pub detection_threshold: f64,
    /// The least frequency separation from the components already found, in record resolutions
    /// `1/T`, for a new seed. Default 1: one Rayleigh resolution; closer peaks are not separated
    /// by the spectrum and an error in a large component can masquerade as a neighbour.
    pub min_separation: f64,
    /// Levenberg-Marquardt iteration cap per fit. Default 100 (a fit from a good seed converges
    /// in under 20).
    pub max_iterations: usize,
    /// FFT length as a multiple of the next power of two of the signal length. Default 4:
    /// bins of `1/(4T)` or finer, which the peak interpolation refines well within the
    /// convergence basin of the least squares.
    pub zero_padding: usize,
}

impl Default for IdentifyOptions {
    fn default() -> Self {
        Self {
            max_components: 8,
            seed_frequencies_hz: None,
            damped: false,
            trend: false,
            min_relative_amplitude: 1e-5,
            detection_threshold: 30.0,
            min_separation: 1.0,
            max_iterations: 100,
            zero_padding: 4,
        }
    }
}

/// One identified oscillation `A e^{-σt} sin(2π f t + φ)` with its standard deviations.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Component {
    /// `f` (Hz).
    pub frequency_hz: f64,
    /// `A ≥ 0` (the signal's unit).
    pub amplitude: f64,
    /// `φ ∈ (-π, π]` (rad).
    pub phase_rad: f64,
    /// `σ` (1/s); 0 when the fit was undamped.
    pub decay_rate_per_s: f64,
    /// Standard deviation of `f` (Hz).
    pub frequency_std_hz: f64,
    /// Standard deviation of `A`.
    pub amplitude_std: f64,
    /// Standard deviation of `φ` (rad).
    pub phase_std_rad: f64,
    /// Standard deviation of `σ` (1/s); 0 when undamped.
    pub decay_rate_std_per_s: f64,
}

impl Component {
    /// The coefficient of `e^{-σt} sin(ωt)`: `A cos φ`.
    pub fn sine_coefficient(&self) -> f64 {
        self.amplitude * self.phase_rad.cos()
    }

    /// The coefficient of `e^{-σt} cos(ωt)`: `A sin φ`.
    pub fn cosine_coefficient(&self) -> f64 {
        self.amplitude * self.phase_rad.sin()
    }

    /// `±A`, the sign of `cos φ`: the amplitude of `A sin(ωt)` for a phase near 0 or π, to
    /// compare with the analytic impulse response's signed amplitudes.
    pub fn signed_amplitude(&self) -> f64 {
        if self.phase_rad.cos() < 0.0 {
            -self.amplitude
        } else {
            self.amplitude
        }
    }

    /// The phase folded to `(-π/2, π/2]`, the deviation from a pure `±sin(ωt)` (rad).
    pub fn phase_from_sine_rad(&self) -> f64 {
        let p = self.phase_rad;
        if p > std::f64::consts::FRAC_PI_2 {
            p - std::f64::consts::PI
        } else if p <= -std::f64::consts::FRAC_PI_2 {
            p + std::f64::consts::PI
        } else {
            p
        }
    }

    /// The component's value at `t` (s).
    pub fn value(&self, t_s: f64) -> f64 {
        self.amplitude
            * (-self.decay_rate_per_s * t_s).exp()
            * (std::f64::consts::TAU * self.frequency_hz * t_s + self.phase_rad).sin()
    }
}

/// The fitted trend `c₀ + c₁ t`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Trend {
    /// `c₀` (the signal's unit).
    pub offset: f64,
    /// `c₁` (unit per second).
    pub slope_per_s: f64,
    /// Standard deviation of `c₀`.
    pub offset_std: f64,
    /// Standard deviation of `c₁`.
    pub slope_std_per_s: f64,
}

/// The result of [`identify`].
#[derive(Debug, Clone, PartialEq)]
pub struct Identification {
    /// The components, by ascending frequency.
    pub components: Vec<Component>,
    /// `sqrt(RSS / m)` of the final fit.
    pub residual_rms: f64,
    /// The trend, when fitted.
    pub trend: Option<Trend>,
    /// Whether the last fit met its tolerance within the iteration cap.
    pub converged: bool,
    /// Levenberg-Marquardt iterations over all fits.
    pub iterations: usize,
    /// Samples `m`.
    pub samples: usize,
    /// The record length `T = (m - 1) Δt` (s).
    pub duration_s: f64,
}

/// Why a signal cannot be identified.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IdentifyError {
    /// The sampling interval is not a positive finite number.
    #[error("sampling interval must be a positive finite number (got {0} s)")]
    NotPositiveInterval(f64),
    /// Too few samples.
    #[error("{samples} samples are too few (at least {min})")]
    TooShort {
        /// Samples given.
        samples: usize,
        /// The least accepted.
        min: usize,
    },
    /// A sample is NaN or infinite.
    #[error("sample {index} is not finite ({value})")]
    NotFinite {
        /// Its index.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// A seed frequency is outside `(0, f_Nyquist)`.
    #[error("seed frequency {frequency_hz} Hz is outside (0, {nyquist_hz}) Hz")]
    BadSeed {
        /// The seed.
        frequency_hz: f64,
        /// Half the sampling rate.
        nyquist_hz: f64,
    },
    /// The seeded fit has no solution (coincident seeds, say).
    #[error("the least-squares fit from the seed frequencies is singular")]
    Singular,
}

/// The least number of samples (and at least four per fitted parameter).
pub const MIN_SAMPLES: usize = 16;

/// Identifies the oscillations of `signal`, sampled every `dt_s` seconds (see the module doc).
pub fn identify(
    signal: &[f64],
    dt_s: f64,
    options: &IdentifyOptions,
) -> Result<Identification, IdentifyError> {
    identify_two_rate(signal, dt_s, TwoRate::Uniform, options)
}

/// How a record is sampled: uniformly, or densely then sparsely ([`identify_two_rate`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum TwoRate {
    /// Every sample `Δt` apart.
    Uniform,
    /// The first `dense` samples `Δt` apart (`t = k Δt`), the rest `every · Δt` apart from
    /// `t = dense · Δt` on; `dense` is a multiple of `every`, so that every `every`-th sample
    /// is one uniform record of the whole span.
    Sparse {
        /// Samples on the fine grid.
        dense: usize,
        /// The sparse interval in fine steps.
        every: usize,
    },
}

/// [`identify`] of a record sampled as `sampling` says, `dt_s` the fine interval: a
/// least-squares fit needs no uniform grid, so a record whose fast components die out early
/// keeps them sampled finely only while they live. The spectrum of the sparse part seeds the
/// slow components, that of the dense part and its prefixes the fast ones.
pub fn identify_two_rate(
    signal: &[f64],
    dt_s: f64,
    sampling: TwoRate,
    options: &IdentifyOptions,
) -> Result<Identification, IdentifyError> {
    if !(dt_s.is_finite() && dt_s > 0.0) {
        return Err(IdentifyError::NotPositiveInterval(dt_s));
    }
    let m = signal.len();
    let sampling = match sampling {
        TwoRate::Sparse { dense, every }
            if every > 1 && dense >= MIN_SAMPLES && dense < m && dense.is_multiple_of(every) =>
        {
            (dense, every)
        }
        _ => (m, 1),
    };
    if m < MIN_SAMPLES {
        return Err(IdentifyError::TooShort {
            samples: m,
            min: MIN_SAMPLES,
        });
    }
    if let Some((index, &value)) = signal.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(IdentifyError::NotFinite { index, value });
    }
    let problem = Problem::new(signal, dt_s, sampling, options);
    let nyquist_hz = 0.5 / dt_s;
    let mut iterations = 0;
    let fit = if let Some(seeds) = &options.seed_frequencies_hz {
        for &f in seeds {
            if !(f.is_finite() && f > 0.0 && f < nyquist_hz) {
                return Err(IdentifyError::BadSeed {
                    frequency_hz: f,
                    nyquist_hz,
                });
            }
        }
        let need = 4 * problem.parameter_count(seeds.len());
        if m < need {
            return Err(IdentifyError::TooShort {
                samples: m,
                min: need,
            });
        }
        let theta = seeds
            .iter()
            .map(|f| (std::f64::consts::TAU * f, 0.0))
            .collect();
        let fit = problem.refine(theta).ok_or(IdentifyError::Singular)?;
        iterations += fit.iterations;
        fit
    } else {
        problem.search(options, &mut iterations)
    };
    Ok(problem.report(&fit, iterations))
}

/// The signal and the fixed parts of the model.
struct Problem {
    y: DVector<f64>,
    t: Vec<f64>,
    duration_s: f64,
    dt_s: f64,
    /// Samples on the fine grid, and the sparse interval in fine steps (module doc).
    dense: usize,
    every: usize,
    damped: bool,
    trend: bool,
    max_iterations: usize,
    zero_padding: usize,
}

/// A converged (or capped) fit: nonlinear parameters `(ω, σ)` per component and the linear
/// coefficients `[a₁, b₁, a₂, b₂, ..., (c₀, c₁')]` (`c₁' = c₁ T`).
#[derive(Debug, Clone)]
struct Fit {
    theta: Vec<(f64, f64)>,
    coeffs: DVector<f64>,
    residual: DVector<f64>,
    rss: f64,
    iterations: usize,
    converged: bool,
}

/// The projection onto the basis at one `θ`.
struct Projection {
    /// The basis `Φ(θ)` (its columns `e^{-σt} sin ωt, e^{-σt} cos ωt` give the Jacobian).
    phi: DMatrix<f64>,
    q: DMatrix<f64>,
    coeffs: DVector<f64>,
    residual: DVector<f64>,
    rss: f64,
}

/// Relative step (and RSS decrease) below which a fit has converged.
const TOLERANCE: f64 = 1e-12;

/// A basis whose QR diagonal spans more than this ratio is rank deficient.
const RANK_TOLERANCE: f64 = 1e-12;

/// The thin QR factorisation `A = Q R` of a tall `m × p` matrix by classical Gram-Schmidt with
/// one reorthogonalisation ("twice is enough": Giraud, Langou and Rozložník, Comput. Math.
/// Appl. 50 (2005)): `Q` (`m × p`) has orthonormal columns to round-off for any numerically
/// full-rank `A`, and `R` (`p × p`) is upper triangular with a positive diagonal. `None` when
/// a diagonal entry is NaN or below [`RANK_TOLERANCE`] times the largest (rank deficient).
///
/// Written here rather than nalgebra's Householder QR: the basis is tall (up to a few hundred
/// thousand samples by a few dozen columns) and is factorised at every trial step of the
/// refinement, where the explicit thin `Q` is needed; the column-wise dot products and updates
/// on contiguous columns below run several times faster than reflecting column by column and
/// then forming `Q` from the reflectors.
fn thin_qr(a: &DMatrix<f64>) -> Option<(DMatrix<f64>, DMatrix<f64>)> {
    let (m, p) = a.shape();
    let mut q = a.clone();
    let mut r = DMatrix::zeros(p, p);
    let mut c = vec![0.0; p];
    for j in 0..p {
        let (done, rest) = q.as_mut_slice().split_at_mut(j * m);
        let v = &mut rest[..m];
        for _ in 0..2 {
            for (i, ci) in c.iter_mut().take(j).enumerate() {
                *ci = dot(&done[i * m..(i + 1) * m], v);
            }
            for (i, &ci) in c.iter().take(j).enumerate() {
                for (x, &qi) in v.iter_mut().zip(&done[i * m..(i + 1) * m]) {
                    *x -= ci * qi;
                }
                r[(i, j)] += ci;
            }
        }
        let norm = dot(v, v).sqrt();
        r[(j, j)] = norm;
        if norm > 0.0 {
            v.iter_mut().for_each(|x| *x /= norm);
        }
    }
    let (lo, hi) = r
        .diagonal()
        .iter()
        .fold((f64::INFINITY, 0.0_f64), |(a, b), &x| (a.min(x), b.max(x)));
    if lo.is_nan() || lo <= RANK_TOLERANCE * hi {
        return None;
    }
    Some((q, r))
}

/// `Σ aᵢ bᵢ` with four running sums (vectorisable; the order is fixed, so deterministic).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut s = [0.0; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            s[k] += x[k] * y[k];
        }
    }
    (s[0] + s[1]) + (s[2] + s[3]) + tail
}

/// The most a component may grow over the record, `-σ T` (its basis must stay finite).
const MAX_GROWTH: f64 = 700.0;

/// The most a component may decay per sample, `σ Δt`: one that falls faster lives in fewer
/// samples than it has parameters. A component may die out well within the record (a stiff,
/// damped mode in a record sized for the slowest one): its basis columns then underflow to 0
/// harmlessly.
pub const MAX_DECAY_PER_SAMPLE: f64 = 0.5;

/// The shortest prefix of the record whose spectrum seeds a damped search (samples).
pub const MIN_PREFIX: usize = 64;

/// Each seeding prefix of a damped search is this factor shorter than the previous one.
pub const PREFIX_FACTOR: usize = 8;

/// Samples between two exact evaluations in [`damped_sin_cos`].
const RESYNC: usize = 16;

/// Calls `f(k, e^{-σt} sin ωt, e^{-σt} cos ωt)` at `t = k Δt` for `k < m`: by the rotation (and
/// decay) recurrence `(s, c) ← (s c_Δ + c s_Δ, c c_Δ - s s_Δ)` from an exact `sin_cos` every
/// [`RESYNC`] samples, so that the round-off of the recurrence stays within a few ulps (and the
/// cost is a few multiplications, not a `sin_cos`, per sample: the basis is evaluated at every
/// Levenberg-Marquardt trial).
fn damped_sin_cos(
    w: f64,
    s: f64,
    (t0, dt): (f64, f64),
    m: usize,
    mut f: impl FnMut(usize, f64, f64),
) {
    let (sd, cd) = (w * dt).sin_cos();
    let ed = if s == 0.0 { 1.0 } else { (-s * dt).exp() };
    let mut k = 0;
    while k < m {
        let t = t0 + k as f64 * dt;
        let (mut sn, mut cs) = (w * t).sin_cos();
        let mut e = if s == 0.0 { 1.0 } else { (-s * t).exp() };
        for i in k..(k + RESYNC).min(m) {
            f(i, e * sn, e * cs);
            (sn, cs) = (sn * cd + cs * sd, cs * cd - sn * sd);
            e *= ed;
        }
        k += RESYNC;
    }
}

impl Problem {
    fn new(
        signal: &[f64],
        dt_s: f64,
        (dense, every): (usize, usize),
        options: &IdentifyOptions,
    ) -> Self {
        let m = signal.len();
        let t: Vec<f64> = (0..m)
            .map(|k| {
                if k < dense {
                    k as f64 * dt_s
                } else {
                    (dense + (k - dense) * every) as f64 * dt_s
                }
            })
            .collect();
        Self {
            y: DVector::from_column_slice(signal),
            duration_s: t[m - 1],
            t,
            dt_s,
            dense,
            every,
            damped: options.damped,
            trend: options.trend,
            max_iterations: options.max_iterations,
            zero_padding: options.zero_padding.max(1),
        }
    }

    fn m(&self) -> usize {
        self.y.len()
    }

    /// Calls `f(k, e^{-σt} sin ωt, e^{-σt} cos ωt)` at every sample (by [`damped_sin_cos`] on
    /// each uniform part).
    fn each_sample(&self, w: f64, s: f64, mut f: impl FnMut(usize, f64, f64)) {
        damped_sin_cos(w, s, (0.0, self.dt_s), self.dense, &mut f);
        let rest = self.m() - self.dense;
        if rest > 0 {
            let t0 = self.dense as f64 * self.dt_s;
            let dt = self.every as f64 * self.dt_s;
            damped_sin_cos(w, s, (t0, dt), rest, |k, es, ec| f(self.dense + k, es, ec));
        }
    }

    /// The record whose spectrum seeds the slow components, and its interval: the whole record
    /// when it is uniform, else its sparse part (the dense part sampled coarsely would alias
    /// the fast components that live there onto slow frequencies).
    fn uniform_view(&self, r: &DVector<f64>) -> (Vec<f64>, f64) {
        let r = r.as_slice();
        let x = if self.m() - self.dense >= MIN_SAMPLES {
            r[self.dense..].to_vec()
        } else {
            r.iter()
                .take(self.dense)
                .step_by(self.every)
                .chain(&r[self.dense..])
                .copied()
                .collect()
        };
        (x, self.every as f64 * self.dt_s)
    }

    /// Linear plus nonlinear parameters for `k` components.
    fn parameter_count(&self, k: usize) -> usize {
        k * if self.damped { 4 } else { 3 } + if self.trend { 2 } else { 0 }
    }

    /// The basis matrix: `e^{-σt} sin ωt, e^{-σt} cos ωt` per component, then `1, t/T`.
    fn basis(&self, theta: &[(f64, f64)]) -> DMatrix<f64> {
        let m = self.m();
        let p = 2 * theta.len() + if self.trend { 2 } else { 0 };
        let mut phi = DMatrix::zeros(m, p);
        for (j, &(w, s)) in theta.iter().enumerate() {
            self.each_sample(w, s, |k, es, ec| {
                phi[(k, 2 * j)] = es;
                phi[(k, 2 * j + 1)] = ec;
            });
        }
        if self.trend {
            let c = 2 * theta.len();
            for (k, &t) in self.t.iter().enumerate() {
                phi[(k, c)] = 1.0;
                phi[(k, c + 1)] = t / self.duration_s;
            }
        }
        phi
    }

    /// The least-squares coefficients and residual at `θ`, or `None` if the basis is singular.
    fn project(&self, theta: &[(f64, f64)]) -> Option<Projection> {
        let phi = self.basis(theta);
        if phi.ncols() == 0 {
            let rss = self.y.norm_squared();
            return Some(Projection {
                phi,
                q: DMatrix::zeros(self.m(), 0),
                coeffs: DVector::zeros(0),
                residual: self.y.clone(),
                rss,
            });
        }
        let (q, r) = thin_qr(&phi)?;
        let qty = q.tr_mul(&self.y);
        let coeffs = r.solve_upper_triangular(&qty)?;
        let residual = &self.y - &q * &qty;
        let rss = residual.norm_squared();
        Some(Projection {
            phi,
            q,
            coeffs,
            residual,
            rss,
        })
    }

    /// Whether the nonlinear parameters are admissible.
    fn admissible(&self, theta: &[(f64, f64)]) -> bool {
        let nyquist = std::f64::consts::PI / self.dt_s;
        theta.iter().all(|&(w, s)| {
            w > 0.0
                && w < nyquist
                && s.is_finite()
                && s * self.duration_s > -MAX_GROWTH
                && s * self.dt_s < MAX_DECAY_PER_SAMPLE
        })
    }

    /// Levenberg-Marquardt on the projected residual from `θ₀`; `None` if the basis is singular
    /// at the start.
    fn refine(&self, theta0: Vec<(f64, f64)>) -> Option<Fit> {
        let mut theta = theta0;
        let mut proj = self.project(&theta)?;
        let per = if self.damped { 2 } else { 1 };
        let nq = per * theta.len();
        let mut lambda = 1e-3;
        let mut iterations = 0;
        let mut converged = nq == 0;
        while !converged && iterations < self.max_iterations {
            iterations += 1;
            // Kaufman's Jacobian of the projected residual: -P⊥ (∂Φ/∂θ_j) c.
            let mut jac = DMatrix::zeros(self.m(), nq);
            // ∂/∂ω (e sin, e cos) = t (e cos, -e sin); ∂/∂σ = -t (e sin, e cos): the basis's
            // own columns times t.
            for j in 0..theta.len() {
                let (a, b) = (proj.coeffs[2 * j], proj.coeffs[2 * j + 1]);
                for (k, &t) in self.t.iter().enumerate() {
                    let (es, ec) = (proj.phi[(k, 2 * j)], proj.phi[(k, 2 * j + 1)]);
                    jac[(k, per * j)] = t * (a * ec - b * es);
                    if self.damped {
                        jac[(k, per * j + 1)] = -t * (a * es + b * ec);
                    }
                }
            }
            let qtj = proj.q.tr_mul(&jac);
            jac -= &proj.q * qtj;
            jac.neg_mut();
            let jtj = jac.tr_mul(&jac);
            let g = jac.tr_mul(&proj.residual);
            let mut accepted = None;
            for _ in 0..30 {
                let mut lhs = jtj.clone();
                for i in 0..nq {
                    lhs[(i, i)] += lambda * jtj[(i, i)].max(f64::MIN_POSITIVE);
                }
                let Some(delta) = lhs.lu().solve(&(-&g)) else {
                    lambda *= 4.0;
                    continue;
                };
                let trial: Vec<(f64, f64)> = theta
                    .iter()
                    .enumerate()
                    .map(|(j, &(w, s))| {
                        (
                            w + delta[per * j],
                            if self.damped {
                                s + delta[per * j + 1]
                            } else {
                                s
                            },
                        )
                    })
                    .collect();
                if self.admissible(&trial)
                    && let Some(p) = self.project(&trial)
                    && p.rss <= proj.rss
                {
                    accepted = Some((trial, p, delta));
                    break;
                }
                lambda *= 4.0;
            }
            let Some((trial, p, delta)) = accepted else {
                // No step lowers the residual: θ is a minimum to working precision.
                converged = true;
                break;
            };
            let small_step = theta.iter().enumerate().all(|(j, &(w, s))| {
                delta[per * j].abs() <= TOLERANCE * w
                    && (!self.damped
                        || delta[per * j + 1].abs()
                            <= TOLERANCE * (s.abs() + w.max(1.0 / self.duration_s)))
            });
            let small_gain = proj.rss - p.rss <= TOLERANCE * TOLERANCE * proj.rss;
            theta = trial;
            proj = p;
            lambda = (lambda / 3.0).max(1e-12);
            converged = small_step || small_gain;
        }
        Some(Fit {
            theta,
            coeffs: proj.coeffs,
            residual: proj.residual,
            rss: proj.rss,
            iterations,
            converged,
        })
    }

    /// Spectral peaks of `r`, sampled every `dt_s`: `(frequency Hz, amplitude estimate)`,
    /// largest first. A whole record is Hann-windowed; a prefix (`half`) is weighted by the
    /// falling half of a Hann window (`1` at `t = 0`), which keeps the start of the record
    /// where a fast-decaying component lives.
    fn peaks(&self, r: &[f64], dt_s: f64, half: bool) -> Vec<(f64, f64)> {
        let m = r.len();
        let n = m.next_power_of_two() * self.zero_padding;
        let mut buf: Vec<Complex<f64>> = vec![Complex::new(0.0, 0.0); n];
        let mut wsum = 0.0;
        for k in 0..m {
            let x = k as f64 / (m - 1) as f64;
            let w = if half {
                0.5 * (1.0 + (std::f64::consts::PI * x).cos())
            } else {
                0.5 * (1.0 - (std::f64::consts::TAU * x).cos())
            };
            wsum += w;
            buf[k] = Complex::new(w * r[k], 0.0);
        }
        FftPlanner::new().plan_fft_forward(n).process(&mut buf);
        let mag: Vec<f64> = buf[..n / 2 + 1].iter().map(|c| c.norm()).collect();
        let df = 1.0 / (n as f64 * dt_s);
        let mut out = Vec::new();
        for j in 1..n / 2 {
            let (a, b, c) = (mag[j - 1], mag[j], mag[j + 1]);
            if b > a && b >= c && b > 0.0 {
                let (la, lb, lc) = (a.max(1e-300).ln(), b.ln(), c.max(1e-300).ln());
                let den = la - 2.0 * lb + lc;
                let d = if den < 0.0 {
                    (0.5 * (la - lc) / den).clamp(-0.5, 0.5)
                } else {
                    0.0
                };
                let peak = (lb - 0.25 * (la - lc) * d).exp();
                out.push(((j as f64 + d) * df, 2.0 * peak / wsum));
            }
        }
        out.sort_by(|x, y| y.1.total_cmp(&x.1));
        out
    }

    /// The greedy search of the module doc.
    fn search(&self, options: &IdentifyOptions, iterations: &mut usize) -> Fit {
        let m = self.m();
        let resolution_hz = 1.0 / self.duration_s;
        let f_min = resolution_hz;
        let threshold = 2.0 * (m as f64 / 2.0).ln() + options.detection_threshold;
        // The fit with no oscillation (the trend alone, or nothing).
        let mut current = match self.refine(Vec::new()) {
            Some(f) => f,
            None => Fit {
                theta: Vec::new(),
                coeffs: DVector::zeros(0),
                residual: self.y.clone(),
                rss: self.y.norm_squared(),
                iterations: 0,
                converged: true,
            },
        };
        // The windows whose spectra seed the search: the whole record, then (damped) ever
        // shorter prefixes, where a component that dies out early stands above the rest.
        // `None` is the whole record (on its sparse grid), `Some(n)` the first `n` samples.
        let mut windows = vec![None];
        let mut prefix = if self.dense < m {
            self.dense
        } else {
            m / PREFIX_FACTOR
        };
        while (self.damped || self.dense < m) && prefix >= MIN_PREFIX {
            windows.push(Some(prefix));
            prefix /= PREFIX_FACTOR;
        }
        let mut largest = 0.0_f64;
        'grow: while current.theta.len() < options.max_components && current.rss > 0.0 {
            if m < 4 * self.parameter_count(current.theta.len() + 1) {
                break;
            }
            let found: Vec<f64> = current
                .theta
                .iter()
                .map(|(w, _)| w / std::f64::consts::TAU)
                .collect();
            for &window in &windows {
                let (x, dt) = match window {
                    None => self.uniform_view(&current.residual),
                    Some(n) => (current.residual.as_slice()[..n].to_vec(), self.dt_s),
                };
                let low = f_min.max(1.0 / ((x.len() - 1) as f64 * dt));
                let f_max = 0.98 * 0.5 / dt;
                let candidate = self
                    .peaks(&x, dt, window.is_some())
                    .into_iter()
                    .find(|&(f, _)| {
                        f >= low
                            && f <= f_max
                            && found
                                .iter()
                                .all(|g| (f - g).abs() >= options.min_separation * resolution_hz)
                    });
                let Some((f, amplitude)) = candidate else {
                    continue;
                };
                if amplitude <= 0.0 || amplitude < options.min_relative_amplitude * largest {
                    continue;
                }
                let mut theta = current.theta.clone();
                theta.push((std::f64::consts::TAU * f, 0.0));
                let Some(trial) = self.refine(theta) else {
                    continue;
                };
                *iterations += trial.iterations;
                let dof = m
                    .saturating_sub(self.parameter_count(trial.theta.len()))
                    .max(1);
                let sigma2 = trial.rss / dof as f64;
                let gain = current.rss - trial.rss;
                let significant = sigma2 == 0.0 && gain > 0.0 || gain >= threshold * sigma2;
                let amplitudes: Vec<f64> = (0..trial.theta.len())
                    .map(|j| trial.coeffs[2 * j].hypot(trial.coeffs[2 * j + 1]))
                    .collect();
                let top = amplitudes.iter().copied().fold(0.0, f64::max);
                let all_real = amplitudes
                    .iter()
                    .all(|&a| a >= options.min_relative_amplitude * top);
                let mut freqs: Vec<f64> = trial.theta.iter().map(|(w, _)| *w).collect();
                freqs.sort_by(f64::total_cmp);
                let distinct = freqs
                    .windows(2)
                    .all(|w| w[1] - w[0] > 1e-3 * std::f64::consts::TAU * resolution_hz);
                // A component driven below the lowest frequency sought is no oscillation (a
                // decaying exponential standing in for a trend).
                let in_band = freqs
                    .first()
                    .is_none_or(|&w| w >= 0.5 * std::f64::consts::TAU * f_min);
                if significant && all_real && distinct && in_band {
                    largest = top;
                    current = trial;
                    continue 'grow;
                }
            }
            break;
        }
        current
    }

    /// The components, trend and uncertainties of a fit.
    fn report(&self, fit: &Fit, iterations: usize) -> Identification {
        let m = self.m();
        let k = fit.theta.len();
        let per = if self.damped { 4 } else { 3 };
        let np = self.parameter_count(k);
        // The Jacobian of the model in every parameter: per component (ω, [σ,] a, b), then
        // (c₀, c₁'); columns scaled to unit norm for the inversion.
        let mut jac = DMatrix::zeros(m, np);
        for (j, &(w, s)) in fit.theta.iter().enumerate() {
            let (a, b) = (fit.coeffs[2 * j], fit.coeffs[2 * j + 1]);
            let c0 = per * j;
            let t = &self.t;
            self.each_sample(w, s, |r, es, ec| {
                jac[(r, c0)] = t[r] * (a * ec - b * es);
                let mut c = c0 + 1;
                if self.damped {
                    jac[(r, c)] = -t[r] * (a * es + b * ec);
                    c += 1;
                }
                jac[(r, c)] = es;
                jac[(r, c + 1)] = ec;
            });
        }
        if self.trend {
            for (r, &t) in self.t.iter().enumerate() {
                jac[(r, np - 2)] = 1.0;
                jac[(r, np - 1)] = t / self.duration_s;
            }
        }
        let dof = m.saturating_sub(np).max(1);
        let sigma2 = fit.rss / dof as f64;
        let cov = covariance(jac, sigma2);
        let var = |i: usize| cov.as_ref().map_or(f64::NAN, |c| c[(i, i)].max(0.0));
        let mut components: Vec<Component> = fit
            .theta
            .iter()
            .enumerate()
            .map(|(j, &(w, s))| {
                let (a, b) = (fit.coeffs[2 * j], fit.coeffs[2 * j + 1]);
                let amplitude = a.hypot(b);
                let c0 = per * j;
                let (ia, ib) = if self.damped {
                    (c0 + 2, c0 + 3)
                } else {
                    (c0 + 1, c0 + 2)
                };
                let quad = |ga: f64, gb: f64| {
                    cov.as_ref().map_or(f64::NAN, |c| {
                        (ga * ga * c[(ia, ia)]
                            + 2.0 * ga * gb * c[(ia, ib)]
                            + gb * gb * c[(ib, ib)])
                            .max(0.0)
                            .sqrt()
                    })
                };
                let (amplitude_std, phase_std_rad) = if amplitude > 0.0 {
                    (
                        quad(a / amplitude, b / amplitude),
                        quad(-b / (amplitude * amplitude), a / (amplitude * amplitude)),
                    )
                } else {
                    (f64::NAN, f64::NAN)
                };
                Component {
                    frequency_hz: w / std::f64::consts::TAU,
                    amplitude,
                    phase_rad: b.atan2(a),
                    decay_rate_per_s: s,
                    frequency_std_hz: var(c0).sqrt() / std::f64::consts::TAU,
                    amplitude_std,
                    phase_std_rad,
                    decay_rate_std_per_s: if self.damped { var(c0 + 1).sqrt() } else { 0.0 },
                }
            })
            .collect();
        components.sort_by(|x, y| x.frequency_hz.total_cmp(&y.frequency_hz));
        let trend = self.trend.then(|| Trend {
            offset: fit.coeffs[2 * k],
            slope_per_s: fit.coeffs[2 * k + 1] / self.duration_s,
            offset_std: var(np - 2).sqrt(),
            slope_std_per_s: var(np - 1).sqrt() / self.duration_s,
        });
        Identification {
            components,
            residual_rms: (fit.rss / m as f64).sqrt(),
            trend,
            converged: fit.converged,
            iterations,
            samples: m,
            duration_s: self.duration_s,
        }
    }
}

/// `σ² (JᵀJ)⁻¹` by the QR of the column-scaled `J`; `None` if `J` is rank deficient.
fn covariance(mut jac: DMatrix<f64>, sigma2: f64) -> Option<DMatrix<f64>> {
    let np = jac.ncols();
    if np == 0 {
        return Some(DMatrix::zeros(0, 0));
    }
    let scale: Vec<f64> = jac
        .column_iter()
        .map(|c| c.norm().max(f64::MIN_POSITIVE))
        .collect();
    for (j, s) in scale.iter().enumerate() {
        jac.column_mut(j).scale_mut(1.0 / s);
    }
    let r = jac.qr().r();
    let r_inv = r.solve_upper_triangular(&DMatrix::identity(np, np))?;
    let mut cov = &r_inv * r_inv.transpose() * sigma2;
    for i in 0..np {
        for j in 0..np {
            cov[(i, j)] /= scale[i] * scale[j];
        }
    }
    Some(cov)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thin_qr_is_a_qr_with_orthonormal_columns_even_for_a_close_pair() {
        // Sines and cosines of two frequencies 1e-4 apart over 5000 samples (an ill-conditioned
        // basis, as a close pair gives), a decaying pair and a constant column.
        let m = 5000;
        let dt = 1e-4;
        let cols: Vec<Box<dyn Fn(f64) -> f64>> = vec![
            Box::new(|t: f64| (std::f64::consts::TAU * 100.0 * t).sin()),
            Box::new(|t: f64| (std::f64::consts::TAU * 100.0 * t).cos()),
            Box::new(|t: f64| (std::f64::consts::TAU * 100.01 * t).sin()),
            Box::new(|t: f64| (std::f64::consts::TAU * 100.01 * t).cos()),
            Box::new(|t: f64| (-3.0 * t).exp() * (std::f64::consts::TAU * 731.0 * t).sin()),
            Box::new(|_| 1.0),
        ];
        let a = DMatrix::from_fn(m, cols.len(), |k, j| cols[j](k as f64 * dt));
        let (q, r) = thin_qr(&a).expect("full rank");
        let p = cols.len();
        let orthonormality = (q.tr_mul(&q) - DMatrix::identity(p, p)).abs().max();
        assert!(orthonormality < 1e-14, "{orthonormality:e}");
        let reconstruction = (&q * &r - &a).abs().max() / a.abs().max();
        assert!(reconstruction < 1e-14, "{reconstruction:e}");
        for i in 0..p {
            assert!(r[(i, i)] > 0.0);
            for j in 0..i {
                assert_eq!(r[(i, j)], 0.0);
            }
        }
        // The same R, up to the signs of its rows, as nalgebra's Householder QR.
        let householder = a.clone().qr().r();
        for i in 0..p {
            let sign = householder[(i, i)].signum();
            for j in i..p {
                let diff = (sign * householder[(i, j)] - r[(i, j)]).abs();
                assert!(
                    diff < 1e-9 * r[(j, j)].max(r[(i, i)]),
                    "R[{i},{j}]: {diff:e}"
                );
            }
        }
        // A repeated column is rank deficient.
        let mut b = a.clone();
        b.set_column(5, &a.column(0).clone_owned());
        assert!(thin_qr(&b).is_none());
    }

    #[test]
    fn one_sinusoid_is_recovered_exactly() {
        let dt = 1e-3;
        let y: Vec<f64> = (0..2000)
            .map(|k| 0.7 * (std::f64::consts::TAU * 37.3 * k as f64 * dt + 0.4).sin())
            .collect();
        let id = identify(&y, dt, &IdentifyOptions::default()).unwrap();
        assert_eq!(id.components.len(), 1, "{:?}", id.components);
        let c = id.components[0];
        assert!((c.frequency_hz / 37.3 - 1.0).abs() < 1e-12, "{c:?}");
        assert!((c.amplitude / 0.7 - 1.0).abs() < 1e-12, "{c:?}");
        assert!((c.phase_rad - 0.4).abs() < 1e-11, "{c:?}");
    }

    #[test]
    fn bad_input_is_an_error() {
        let o = IdentifyOptions::default();
        assert!(matches!(
            identify(&[0.0; 100], 0.0, &o),
            Err(IdentifyError::NotPositiveInterval(_))
        ));
        assert!(matches!(
            identify(&[0.0; 4], 1.0, &o),
            Err(IdentifyError::TooShort { .. })
        ));
        let mut y = vec![0.0; 100];
        y[7] = f64::NAN;
        assert!(matches!(
            identify(&y, 1.0, &o),
            Err(IdentifyError::NotFinite { index: 7, .. })
        ));
        let seeded = IdentifyOptions {
            seed_frequencies_hz: Some(vec![0.7]),
            ..o
        };
        assert!(matches!(
            identify(&[1.0; 100], 1.0, &seeded),
            Err(IdentifyError::BadSeed { .. })
        ));
    }

    #[test]
    fn a_zero_signal_has_no_component() {
        let id = identify(&[0.0; 64], 1e-3, &IdentifyOptions::default()).unwrap();
        assert!(id.components.is_empty());
        assert_eq!(id.residual_rms, 0.0);
    }
}
