//! Time integration of the linear two-body model `M ẍ + C ẋ + K x = f(t)` (the paper's
//! verification simulator, Section 4.3), with three methods:
//!
//! | integrator | file | order | stability | use |
//! | --- | --- | --- | --- | --- |
//! | [`Integrator::Rk4`] | [`rk4`] | 4 | explicit: `‖R(λh)‖ ≤ 1` for every eigenvalue `λ` | the paper's fixed-step solver |
//! | [`Integrator::Exact`] | [`exact`] | exact for piecewise-linear `f` | unconditional | the high-accuracy reference |
//! | [`Integrator::Newmark`] | [`newmark`] | 2 | unconditional (A-stable) | stiff or long runs |
//!
//! # State and conventions
//!
//! The state is the displacement `q` (m, rad: the system's DOFs in its own order, for the
//! hexapod `[x, y, z, rx, ry, rz]` of the platform at the reference point, then the base's on a
//! free base) and the velocity `v = q̇`. A simulation starts from rest (`q = v = 0`) at `t = 0`;
//! an impulse sets `v(0⁺) = M⁻¹ p` (see [`excitation`]). The steps are fixed, `t_k = k h`
//! (computed as `k · h`, not accumulated); the simulated span is `n h ≥ duration` with
//! `n = ⌈duration / h⌉` (a ratio within 1e-9 of an integer is taken as that integer).
//!
//! # Step size
//!
//! Either in seconds or as steps per period of the highest natural frequency of `(K, M)`
//! (the paper: "a frequency 100 times higher than the highest dynamics frequency",
//! [`DEFAULT_STEPS_PER_PERIOD`]). A run of more than [`MAX_STEPS`] steps is refused, and so is an
//! RK4 step outside its stability region (the error gives the largest stable step).
//!
//! Sources: Hairer, Nørsett and Wanner, *Solving Ordinary Differential Equations I* (RK4, its
//! stability function); Van Loan, "Computing integrals involving the matrix exponential", IEEE
//! TAC 23 (1978) (the exact discretisation); Newmark, "A method of computation for structural
//! dynamics", ASCE J. Eng. Mech. 85 (1959), and Hughes, *The Finite Element Method*, §9.1
//! (average acceleration).

pub mod exact;
pub mod excitation;
pub mod legs;
pub mod linear;
pub mod newmark;
pub mod rk4;

use nalgebra::{Complex, DMatrix, DVector};

use crate::modes::ModesError;
use crate::system::LinearSystem;

pub use excitation::{Excitation, History, HistoryError};
pub use linear::simulate;

/// The paper's step: 100 steps per period of the highest mode (Section 4.3).
pub const DEFAULT_STEPS_PER_PERIOD: f64 = 100.0;

/// The most steps one simulation may take: 1e8 steps of a 12-DOF system is minutes of RK4 on
/// one core and gigabytes of samples; a longer run is almost certainly a step given in the
/// wrong unit.
pub const MAX_STEPS: u64 = 100_000_000;

/// `|R(λ h)|` above `1 + STABILITY_SLACK` counts as growth (round-off allowance).
pub const STABILITY_SLACK: f64 = 1e-12;

/// Eigenvalues of the state matrix smaller than this fraction of the largest belong to
/// rigid-body modes (a double eigenvalue 0 that round-off splits into tiny pairs); RK4 is
/// exact on them, so the stability check skips them.
pub const RIGID_EIGENVALUE_FRACTION: f64 = 1e-6;

/// A time-integration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Integrator {
    /// Classical fourth-order Runge-Kutta on the first-order form, fixed step.
    Rk4,
    /// Exact discretisation: the matrix exponential with a first-order hold on the force.
    Exact,
    /// Newmark's average-acceleration method (`β = 1/4`, `γ = 1/2`).
    Newmark,
}

impl Integrator {
    /// Every integrator, in the order they are documented.
    pub const ALL: [Integrator; 3] = [Integrator::Rk4, Integrator::Exact, Integrator::Newmark];

    /// The command-line name: `rk4`, `exact`, `newmark`.
    pub fn name(self) -> &'static str {
        match self {
            Integrator::Rk4 => "rk4",
            Integrator::Exact => "exact",
            Integrator::Newmark => "newmark",
        }
    }

    /// The global order of accuracy (`None` for the exact discretisation).
    pub fn order(self) -> Option<u32> {
        match self {
            Integrator::Rk4 => Some(4),
            Integrator::Exact => None,
            Integrator::Newmark => Some(2),
        }
    }
}

impl std::fmt::Display for Integrator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Integrator {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Integrator::ALL
            .into_iter()
            .find(|i| i.name() == s)
            .ok_or_else(|| format!("unknown integrator `{s}` (expected rk4, exact or newmark)"))
    }
}

/// How the step is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepSize {
    /// A step in seconds.
    Seconds(f64),
    /// Steps per period of the highest natural frequency of `(K, M)`.
    PerPeriod(f64),
}

/// How long to simulate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Duration {
    /// A span in seconds.
    Seconds(f64),
    /// A number of periods of the lowest non-zero natural frequency.
    SlowestPeriods(f64),
}

/// The minimum span: 20 periods of the slowest mode, enough for the identification to
/// resolve frequencies far better than one part in a million.
pub const DEFAULT_PERIODS: f64 = 20.0;

/// What to simulate and how.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimSettings {
    /// The method.
    pub integrator: Integrator,
    /// The step.
    pub step: StepSize,
    /// The span.
    pub duration: Duration,
    /// Keep every `output_every`-th step (1: every step).
    pub output_every: usize,
}

impl Default for SimSettings {
    /// RK4 at the paper's 100 steps per period, over [`DEFAULT_PERIODS`] periods of the slowest
    /// mode, every step kept.
    fn default() -> Self {
        Self {
            integrator: Integrator::Rk4,
            step: StepSize::PerPeriod(DEFAULT_STEPS_PER_PERIOD),
            duration: Duration::SlowestPeriods(DEFAULT_PERIODS),
            output_every: 1,
        }
    }
}

/// Why a simulation cannot run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// Stopped by a cancellation request ([`crate::cancel`]).
    #[error(transparent)]
    Cancelled(#[from] crate::cancel::Cancelled),
    /// A step, duration or count is zero, negative or not finite.
    #[error("{what} must be a positive finite number (got {value})")]
    NotPositive {
        /// `step`, `steps per period`, `duration`, `periods` or `output interval`.
        what: &'static str,
        /// The value given.
        value: f64,
    },
    /// A number is NaN or infinite.
    #[error("{what} must be finite")]
    NotFinite {
        /// What was not finite.
        what: &'static str,
    },
    /// The run would take more than [`MAX_STEPS`] steps.
    #[error(
        "{steps:.3e} steps exceed the limit of {limit:.0e}: use a step of at least {min_step_s:.3e} s or a shorter duration"
    )]
    TooManySteps {
        /// Steps the run would need.
        steps: f64,
        /// [`MAX_STEPS`].
        limit: f64,
        /// The smallest step that fits the limit (s).
        min_step_s: f64,
    },
    /// An explicit step outside the stability region.
    #[error(
        "{integrator} step {step_s:.4e} s is unstable for the mode at {frequency_hz:.4} Hz: use a step below {stable_step_s:.4e} s (or the exact or newmark integrator)"
    )]
    UnstableStep {
        /// The explicit method.
        integrator: Integrator,
        /// The step given (s).
        step_s: f64,
        /// The largest stable step (s).
        stable_step_s: f64,
        /// `|λ| / 2π` of the limiting eigenvalue (Hz).
        frequency_hz: f64,
    },
    /// A load vector does not fit the system.
    #[error("load has {got} entries; the system has {expected} DOFs")]
    LoadSize {
        /// DOFs of the system.
        expected: usize,
        /// Entries given.
        got: usize,
    },
    /// An initial displacement does not fit the system.
    #[error("initial displacement has {got} entries; the system has {expected} DOFs")]
    InitialSize {
        /// DOFs of the system.
        expected: usize,
        /// Entries given.
        got: usize,
    },
    /// The step or span is defined by a mode, and there is none (every mode rigid).
    #[error("the system has no flexible mode to define {what} by")]
    NoFlexibleMode {
        /// `the step` or `the duration`.
        what: &'static str,
    },
    /// The output buffers do not fit in memory.
    #[error(
        "the response needs {bytes:.3e} bytes of memory, more than is available: use a shorter duration, a longer step or a sparser output"
    )]
    OutOfMemory {
        /// The bytes the samples need.
        bytes: f64,
    },
    /// The system's matrices have no modes (mass not positive definite, unstable stiffness).
    #[error(transparent)]
    Modes(#[from] ModesError),
    /// A matrix of the method is singular.
    #[error("{0}")]
    Singular(&'static str),
}

/// A simulated response, sampled at fixed times.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeSeries {
    /// Sample times (s), `t_k = k · every · h`.
    pub times_s: Vec<f64>,
    /// `displacements[dof][k]`: each DOF's displacement (m, rad) at each sample.
    pub displacements: Vec<Vec<f64>>,
    /// `velocities[dof][k]`: each DOF's velocity (m/s, rad/s) at each sample.
    pub velocities: Vec<Vec<f64>>,
    /// The DOF names, in state order.
    pub dofs: Vec<String>,
    /// The method that produced it.
    pub integrator: Integrator,
    /// The integration step (s).
    pub step_s: f64,
    /// The steps taken.
    pub steps: u64,
}

impl TimeSeries {
    /// The sampling interval (s).
    pub fn sample_interval_s(&self) -> f64 {
        match self.times_s.as_slice() {
            [a, b, ..] => b - a,
            _ => self.step_s,
        }
    }

    /// The displacement history of a DOF by name.
    pub fn displacement(&self, dof: &str) -> Option<&[f64]> {
        let i = self.dofs.iter().position(|d| d == dof)?;
        Some(&self.displacements[i])
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.times_s.len()
    }

    /// Whether there is no sample.
    pub fn is_empty(&self) -> bool {
        self.times_s.is_empty()
    }
}

/// The step (s) and the step count a setting means for a system.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resolved {
    /// The step (s).
    pub step_s: f64,
    /// The steps to take.
    pub steps: u64,
    /// The simulated span `steps · step_s` (s).
    pub duration_s: f64,
    /// The highest natural frequency (Hz), which the per-period step refers to.
    pub highest_frequency_hz: f64,
    /// The lowest non-zero natural frequency (Hz), which the default duration refers to.
    pub lowest_frequency_hz: f64,
}

/// The step and span a setting means, before the step-count bound: what a run would take.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// The step (s).
    pub step_s: f64,
    /// The span asked for (s).
    pub duration_s: f64,
    /// The steps it would take (possibly beyond [`MAX_STEPS`]).
    pub steps_f: f64,
    /// The highest natural frequency (Hz).
    pub highest_frequency_hz: f64,
    /// The lowest non-zero natural frequency (Hz).
    pub lowest_frequency_hz: f64,
}

/// The step, span and step count of the settings (every value checked but the count's bound).
pub fn resolve_unbounded(
    system: &LinearSystem,
    settings: &SimSettings,
) -> Result<Estimate, SimError> {
    if settings.output_every == 0 {
        return Err(SimError::NotPositive {
            what: "output interval",
            value: 0.0,
        });
    }
    let f = system.modes()?.frequencies_hz();
    let highest = f.iter().copied().fold(0.0_f64, f64::max);
    let lowest = f
        .iter()
        .copied()
        .filter(|&x| x > 0.0)
        .fold(f64::INFINITY, f64::min);
    let positive = |what, value: f64| {
        if value.is_finite() && value > 0.0 {
            Ok(value)
        } else {
            Err(SimError::NotPositive { what, value })
        }
    };
    let step_s = match settings.step {
        StepSize::Seconds(h) => positive("step", h)?,
        StepSize::PerPeriod(n) => {
            let n = positive("steps per period", n)?;
            if highest <= 0.0 {
                return Err(SimError::NoFlexibleMode { what: "the step" });
            }
            1.0 / (n * highest)
        }
    };
    let duration_s = match settings.duration {
        Duration::Seconds(t) => positive("duration", t)?,
        Duration::SlowestPeriods(p) => {
            let p = positive("periods", p)?;
            if !lowest.is_finite() {
                return Err(SimError::NoFlexibleMode {
                    what: "the duration",
                });
            }
            p / lowest
        }
    };
    let ratio = duration_s / step_s;
    let steps_f = if (ratio - ratio.round()).abs() <= 1e-9 * ratio {
        ratio.round()
    } else {
        ratio.ceil()
    };
    Ok(Estimate {
        step_s,
        duration_s,
        steps_f,
        highest_frequency_hz: highest,
        lowest_frequency_hz: lowest,
    })
}

/// Turns the settings into a step and a step count, checking every bound (see the module doc).
pub fn resolve(system: &LinearSystem, settings: &SimSettings) -> Result<Resolved, SimError> {
    let e = resolve_unbounded(system, settings)?;
    let steps = e.steps_f;
    if steps.is_nan() || steps > MAX_STEPS as f64 {
        return Err(SimError::TooManySteps {
            steps,
            limit: MAX_STEPS as f64,
            min_step_s: e.duration_s / MAX_STEPS as f64,
        });
    }
    let steps = (steps as u64).max(1);
    Ok(Resolved {
        step_s: e.step_s,
        steps,
        duration_s: steps as f64 * e.step_s,
        highest_frequency_hz: e.highest_frequency_hz,
        lowest_frequency_hz: e.lowest_frequency_hz,
    })
}

/// The first-order state matrix `A = [[0, I], [-M⁻¹K, -M⁻¹C]]` and `M⁻¹`.
pub(crate) fn state_matrix(
    system: &LinearSystem,
) -> Result<(DMatrix<f64>, DMatrix<f64>), SimError> {
    let n = system.len();
    let chol = system
        .mass()
        .clone()
        .cholesky()
        .ok_or(SimError::Modes(ModesError::MassNotPositiveDefinite))?;
    let m_inv = chol.inverse();
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    a.view_mut((0, n), (n, n))
        .copy_from(&DMatrix::identity(n, n));
    a.view_mut((n, 0), (n, n))
        .copy_from(&(-(&m_inv * system.stiffness())));
    a.view_mut((n, n), (n, n))
        .copy_from(&(-(&m_inv * system.damping())));
    Ok((a, m_inv))
}

/// The eigenvalues `λ` (1/s) of the state matrix: `±iω` for undamped modes, `-σ ± iω_d` for
/// damped ones, 0 (double) for rigid-body modes.
pub fn state_eigenvalues(system: &LinearSystem) -> Result<Vec<Complex<f64>>, SimError> {
    let (a, _) = state_matrix(system)?;
    Ok(a.complex_eigenvalues().iter().copied().collect())
}

/// RK4's stability function `R(z) = 1 + z + z²/2 + z³/6 + z⁴/24`: one step maps a mode
/// `e^{λt}` to `R(λh)` times itself.
pub fn rk4_amplification(z: Complex<f64>) -> Complex<f64> {
    let one = Complex::new(1.0, 0.0);
    one + z * (one + z * (one / 2.0 + z * (one / 6.0 + z / 24.0)))
}

/// The largest step (s) for which RK4 does not amplify any mode of the system, and the
/// frequency `|λ|/2π` (Hz) of the mode that limits it (`None` with no flexible mode).
///
/// For each eigenvalue `λ` the stability boundary along the ray `s λ, s > 0` is found by a scan
/// (0.1% of `3/|λ|` per point, RK4's region lying within `|z| < 2.8`) and a bisection capped at
/// 100 halvings.
pub fn rk4_stable_step(system: &LinearSystem) -> Result<Option<(f64, f64)>, SimError> {
    let lambdas = state_eigenvalues(system)?;
    let largest = lambdas.iter().fold(0.0_f64, |a, l| a.max(l.norm()));
    let mut best: Option<(f64, f64)> = None;
    for l in lambdas {
        let r = l.norm();
        if r <= RIGID_EIGENVALUE_FRACTION * largest || r == 0.0 {
            continue;
        }
        let grows = |s: f64| rk4_amplification(l * s).norm() > 1.0 + STABILITY_SLACK;
        let ds = 3.0 / r / 1000.0;
        let mut hi = ds;
        while !grows(hi) && hi < 10.0 / r {
            hi += ds;
        }
        let mut lo = hi - ds;
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if grows(mid) {
                hi = mid;
            } else {
                lo = mid;
            }
            if hi - lo <= 1e-15 * hi {
                break;
            }
        }
        if best.is_none_or(|(s, _)| lo < s) {
            best = Some((lo, r / std::f64::consts::TAU));
        }
    }
    Ok(best)
}

/// One integration step of a method, from `t` to `t + h`.
pub(crate) trait Stepper {
    /// Advances `(q, v)` by one step starting at `t_s`.
    fn step(&mut self, t_s: f64, q: &mut DVector<f64>, v: &mut DVector<f64>);
}
