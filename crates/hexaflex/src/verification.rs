//! The verification of the paper's Section 4.3, done openly: the linear two-body model (the
//! platform joined to the base by the 6-dof link `K`, optionally `C`; the base fixed or free)
//! is integrated in time under each Table A2 impulse, the oscillations of every output DOF are
//! identified blind from the simulated signal ([`crate::identify`]) and compared with the
//! analytic ones.
//!
//! # What is compared
//!
//! * **Expected terms** come from one function, [`expected_terms`]: the analytic impulse
//!   response ([`crate::response::ImpulseResponse`]), one term per distinct frequency, and for a
//!   free base one drift term (frequency 0, amplitude the rate) per output.
//!   * Undamped (`C = 0`): `A sin(ωt)` with signed `A` (Eqs. 11-18).
//!   * Damped (`C ≠ 0`): `e^{-σt} (A sin(ω_d t) + B cos(ω_d t))` from the complex modes
//!     ([`crate::damping::DampedSystem`], [`crate::response::ImpulseResponse::try_damped`]):
//!     damped frequency `ω_d = Im λ`, decay rate `σ = -Re λ`; `B = 0` for classical damping,
//!     non-zero where the damping couples the undamped modes. An over-damped mode has no such
//!     term and the verification refuses the model ([`VerifyError::Damping`]).
//! * **Outputs**: every DOF with an expected term. Terms smaller than
//!   [`VerifySettings::min_term_ratio`] of the output's largest oscillation (by `√(A² + B²)`)
//!   are listed but not checked (below what the identification separates from integration
//!   error).
//! * **Identification**: blind (no frequencies given), with decay rates when `C ≠ 0`
//!   ([`IdentifyOptions::damped`]), with a trend on a free base. Each expected oscillation is
//!   matched to the unused identified component of nearest frequency within [`MATCH_WINDOW`];
//!   the drift to the fitted slope.
//! * **Errors** are relative. Frequency: `|f_id - f| / f`. Amplitude, undamped:
//!   `|A_id - A| / |A|` with `A_id` = [`crate::identify::Component::signed_amplitude`]; damped:
//!   the error of the complex amplitude `A + iB`, `|(a_id - A) + i(b_id - B)| / |A + iB|` with
//!   `a_id`, `b_id` the identified sine and cosine coefficients, so that a wrong phase counts as
//!   well as a wrong size. Decay rate (damped models only): `|σ_id - σ| / σ`, or `|σ_id| / ω_d`
//!   (an error in the damping ratio) for a mode the damping leaves undamped (`σ = 0`, to
//!   [`UNDAMPED_DECAY_RATIO`]).
//! * **Pass/fail**: a term passes when its errors are within the tolerances (default the
//!   paper's 1e-5 for amplitude and frequency, [`DECAY_RATE_TOLERANCE`] for the decay rate). An
//!   output also fails when an unexpected component exceeds the amplitude tolerance times its
//!   largest expected term, and a case fails when a DOF with no expected response moves by more
//!   than the amplitude tolerance times the case's largest expected term.
//!
//! The convergence study ([`convergence`]) repeats the verification with RK4 at several steps
//! per period and fits the observed order `p` from `error ∝ (steps per period)^-p` by least
//! squares in log-log: from the frequency errors, the global phase error of RK4 (`θ⁴/120`, order
//! 4); the amplitude errors, RK4's numerical dissipation averaged over the record, fall at order
//! 5 (see [`crate::sim::rk4`]) and are fitted separately.

use nalgebra::DVector;

use crate::damping::{DampedSystem, DampingError};
use crate::identify::{Component, IdentifyError, IdentifyOptions, identify};
use crate::model::Model;
use crate::modes::Modes;
use crate::response::{INPUT_NAMES, ImpulseResponse, TABLE_A2_IMPULSE};
use crate::sim::{
    self, DEFAULT_STEPS_PER_PERIOD, Excitation, Integrator, SimError, SimSettings, StepSize,
    TimeSeries,
};
use crate::system::LinearSystem;

/// The paper's threshold for amplitude and frequency errors (Section 4.1: "low relative errors
/// (<0.001%) are expected").
pub const PAPER_TOLERANCE: f64 = 1e-5;

/// The default threshold for decay-rate errors: the requirement that the identified
/// decay rates of the simulated impulse response match the complex eigenvalues to 1e-4
/// relative. RK4 at the paper's step is far inside it (its error in `σ` is about `θ⁴/24` plus
/// `θ⁵/(144 ζ)` relative, `θ = ωh`: 1e-6 at `ζ = 0.001`).
pub const DECAY_RATE_TOLERANCE: f64 = 1e-4;

/// A decay rate below this fraction of its mode's damped angular frequency (`ζ < 1e-12`) is
/// the round-off of a damping that leaves the mode undamped (a modal ratio of 0 turned into
/// `C` and back), and is taken as 0.
pub const UNDAMPED_DECAY_RATIO: f64 = 1e-12;

/// The steps per period of the convergence study: a factor 16 in step, from the coarsest step
/// that still resolves the highest mode well (10) upwards by halvings.
pub const CONVERGENCE_STEPS_PER_PERIOD: [f64; 5] = [10.0, 20.0, 40.0, 80.0, 160.0];

/// An identified component matches an expected term when their frequencies differ by less
/// than this fraction (1%: far above any integrator error verified here, far below the
/// separation of distinct modes).
pub const MATCH_WINDOW: f64 = 0.01;

/// What to verify and how.
#[derive(Debug, Clone, PartialEq)]
pub struct VerifySettings {
    /// The integrator and its step and span (default: RK4, 100 steps per period of the highest
    /// mode, 20 periods of the slowest).
    pub sim: SimSettings,
    /// The impulse of each case (N s, N m s). Default: Table A2's 0.01.
    pub impulse: f64,
    /// The input DOFs (indices into the system's DOFs). `None`: the six platform inputs.
    pub inputs: Option<Vec<usize>>,
    /// Relative amplitude tolerance. Default [`PAPER_TOLERANCE`].
    pub amplitude_tolerance: f64,
    /// Relative frequency tolerance. Default [`PAPER_TOLERANCE`].
    pub frequency_tolerance: f64,
    /// Relative decay-rate tolerance (damped models). Default [`DECAY_RATE_TOLERANCE`].
    pub decay_rate_tolerance: f64,
    /// Terms below this fraction of the output's largest oscillation are not checked. Default
    /// 1e-4: ten times the identifier's detection floor (1e-5), so that a checked term is always
    /// sought.
    pub min_term_ratio: f64,
    /// The identifier's options (`damped` and `trend` are set from the system).
    pub identify: IdentifyOptions,
    /// Keep each case's time series in the result (for plotting).
    pub keep_series: bool,
}

impl Default for VerifySettings {
    fn default() -> Self {
        Self {
            sim: SimSettings::default(),
            impulse: TABLE_A2_IMPULSE,
            inputs: None,
            amplitude_tolerance: PAPER_TOLERANCE,
            frequency_tolerance: PAPER_TOLERANCE,
            decay_rate_tolerance: DECAY_RATE_TOLERANCE,
            min_term_ratio: 1e-4,
            identify: IdentifyOptions::default(),
            keep_series: false,
        }
    }
}

/// Why a verification cannot run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VerifyError {
    /// The simulation cannot run.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The damped analytic response does not exist (an over-damped mode) or cannot be
    /// computed.
    #[error(transparent)]
    Damping(#[from] DampingError),
    /// A signal cannot be identified.
    #[error("identification of {dof} under {input}: {source}")]
    Identify {
        /// The input case.
        input: String,
        /// The output DOF.
        dof: String,
        /// Why.
        source: IdentifyError,
    },
    /// An input index is not a DOF of the system.
    #[error("input {index} is not a DOF of the {dofs}-DOF system")]
    Input {
        /// The index given.
        index: usize,
        /// The system's DOFs.
        dofs: usize,
    },
    /// A tolerance or ratio is not a positive finite number.
    #[error("{what} must be a positive finite number (got {value})")]
    NotPositive {
        /// Which setting.
        what: &'static str,
        /// Its value.
        value: f64,
    },
}

/// One expected oscillation (or drift) of one output:
/// `e^{-σt} (A sin(2π f t) + B cos(2π f t))`, or the drift `A t` when `f = 0`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ExpectedTerm {
    /// Frequency (Hz), damped when the system is; 0 for a drift.
    pub frequency_hz: f64,
    /// Signed amplitude `A` of `sin(ωt)` (m, rad), or the drift rate (m/s, rad/s).
    pub amplitude: f64,
    /// Amplitude `B` of `cos(ωt)` (m, rad): non-zero only with non-classical damping.
    pub cos_amplitude: f64,
    /// Decay rate `σ` (1/s) of `e^{-σt}`; 0 when undamped.
    pub decay_rate_per_s: f64,
}

impl ExpectedTerm {
    /// The size of the oscillation, `√(A² + B²)` (m, rad; `|A|` for a drift).
    pub fn magnitude(&self) -> f64 {
        self.amplitude.hypot(self.cos_amplitude)
    }
}

/// The analytic response of `system` (with its undamped `modes`) to the impulse `impulse`
/// (N s, N m s, one entry per DOF): [`ImpulseResponse::new`] when `C = 0`, the complex modes'
/// decaying sines ([`ImpulseResponse::try_damped`]) otherwise.
pub fn analytic_response(
    system: &LinearSystem,
    modes: &Modes,
    impulse: &DVector<f64>,
) -> Result<ImpulseResponse, VerifyError> {
    if system.is_undamped() {
        Ok(ImpulseResponse::new(modes, impulse))
    } else {
        let damped = DampedSystem::try_new(modes, system.damping())?;
        Ok(ImpulseResponse::try_damped(&damped, impulse)?)
    }
}

/// The expected response of every output DOF to the impulse `impulse` (see the module doc):
/// undamped sines when `C = 0`, decaying sines from the complex modes otherwise. This is the
/// one source of analytic terms of the verification.
pub fn expected_terms(
    system: &LinearSystem,
    modes: &Modes,
    impulse: &DVector<f64>,
) -> Result<Vec<Vec<ExpectedTerm>>, VerifyError> {
    Ok(analytic_response(system, modes, impulse)?
        .outputs()
        .iter()
        .map(|terms| {
            terms
                .iter()
                .map(|t| ExpectedTerm {
                    frequency_hz: t.frequency_hz,
                    amplitude: t.amplitude,
                    cos_amplitude: t.cos_amplitude,
                    decay_rate_per_s: if t.decay_rate_per_s.abs()
                        <= UNDAMPED_DECAY_RATIO * std::f64::consts::TAU * t.frequency_hz
                    {
                        0.0
                    } else {
                        t.decay_rate_per_s
                    },
                })
                .collect()
        })
        .collect())
}

/// The role of a term in its output.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum TermKind {
    /// The largest oscillation of the output.
    Primary,
    /// Any other oscillation.
    Secondary,
    /// A rigid-body drift (free base).
    Drift,
}

/// One expected term against its identified counterpart.
#[derive(Debug, Clone, PartialEq)]
pub struct TermCheck {
    /// Its role.
    pub kind: TermKind,
    /// The analytic term.
    pub expected: ExpectedTerm,
    /// The matched component (`None` for a drift or when nothing matched).
    pub identified: Option<Component>,
    /// The identified frequency (Hz); 0 for a drift.
    pub identified_frequency_hz: Option<f64>,
    /// The identified amplitude of `sin(ωt)`: undamped, the signed amplitude
    /// ([`Component::signed_amplitude`]); damped, the sine coefficient
    /// ([`Component::sine_coefficient`]); for a drift, the fitted rate.
    pub identified_amplitude: Option<f64>,
    /// The identified cosine coefficient ([`Component::cosine_coefficient`]); damped models only.
    pub identified_cos_amplitude: Option<f64>,
    /// Its standard deviation.
    pub amplitude_std: Option<f64>,
    /// `|f_id - f| / f` (`None` for a drift).
    pub frequency_rel_error: Option<f64>,
    /// `|A_id - A| / |A|`, or for a damped model the complex amplitude's (module doc).
    pub amplitude_rel_error: Option<f64>,
    /// `|σ_id - σ| / σ` (or `|σ_id| / ω_d` where `σ = 0`); damped oscillations only.
    pub decay_rate_rel_error: Option<f64>,
    /// Whether the term is checked (large enough, see [`VerifySettings::min_term_ratio`]).
    pub checked: bool,
    /// Whether it is within the tolerances (true when not checked).
    pub pass: bool,
}

/// One output DOF of one case.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputCheck {
    /// The DOF name.
    pub dof: String,
    /// The expected terms and what was identified for each.
    pub terms: Vec<TermCheck>,
    /// Identified components that match no expected term.
    pub unexpected: Vec<Component>,
    /// The identification's residual RMS.
    pub residual_rms: f64,
    /// Whether every checked term passed and no large unexpected component was found.
    pub pass: bool,
}

/// A DOF with no expected response.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SilentOutput {
    /// The DOF name.
    pub dof: String,
    /// Its largest simulated `|q|` (m, rad).
    pub peak: f64,
    /// `peak` over the case's largest expected amplitude.
    pub relative_peak: f64,
    /// `relative_peak` within the amplitude tolerance.
    pub pass: bool,
}

/// One impulse case.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseCheck {
    /// The input's name (`fx`, ..., `tz`, `base_fx`, ...).
    pub input: String,
    /// The input's DOF index.
    pub input_index: usize,
    /// The outputs with an expected response.
    pub outputs: Vec<OutputCheck>,
    /// The outputs without one.
    pub silent: Vec<SilentOutput>,
    /// The simulated response, when kept.
    pub series: Option<TimeSeries>,
    /// Whether every output and silent DOF passed.
    pub pass: bool,
}

/// A whole verification.
#[derive(Debug, Clone, PartialEq)]
pub struct Verification {
    /// The integrator.
    pub integrator: Integrator,
    /// The step (s).
    pub step_s: f64,
    /// Steps per period of the highest mode that this step is.
    pub steps_per_period: f64,
    /// Steps taken per case.
    pub steps: u64,
    /// The simulated span (s).
    pub duration_s: f64,
    /// Periods of the slowest flexible mode in the span.
    pub slowest_periods: f64,
    /// The highest natural frequency (Hz).
    pub highest_frequency_hz: f64,
    /// The lowest non-zero natural frequency (Hz).
    pub lowest_frequency_hz: f64,
    /// The impulse of each case (N s, N m s).
    pub impulse: f64,
    /// Whether `C ≠ 0` (decaying analytic terms, identification with decay rates).
    pub damped: bool,
    /// The system's DOF names.
    pub dofs: Vec<String>,
    /// The natural frequencies of `(K, M)` (Hz), ascending; zeros are rigid-body modes.
    pub frequencies_hz: Vec<f64>,
    /// The tolerances used.
    pub amplitude_tolerance: f64,
    /// The tolerances used.
    pub frequency_tolerance: f64,
    /// The tolerances used (applied to damped models only).
    pub decay_rate_tolerance: f64,
    /// The cases.
    pub cases: Vec<CaseCheck>,
}

impl Verification {
    /// Whether every case passed.
    pub fn pass(&self) -> bool {
        self.cases.iter().all(|c| c.pass)
    }

    /// `(passed, total)` checked terms.
    pub fn checks(&self) -> (usize, usize) {
        let terms = self
            .cases
            .iter()
            .flat_map(|c| &c.outputs)
            .flat_map(|o| &o.terms)
            .filter(|t| t.checked);
        terms.fold((0, 0), |(p, n), t| (p + usize::from(t.pass), n + 1))
    }

    /// The largest relative `(amplitude, frequency)` errors over the checked oscillation terms
    /// of the given kinds (`None` if some such term was not identified).
    pub fn max_errors(&self, kinds: &[TermKind]) -> Option<(f64, f64)> {
        let mut out = (0.0_f64, 0.0_f64);
        for t in self
            .cases
            .iter()
            .flat_map(|c| &c.outputs)
            .flat_map(|o| &o.terms)
            .filter(|t| t.checked && kinds.contains(&t.kind))
        {
            out.0 = out.0.max(t.amplitude_rel_error?);
            if t.kind != TermKind::Drift {
                out.1 = out.1.max(t.frequency_rel_error?);
            }
        }
        Some(out)
    }

    /// The largest relative decay-rate error over the checked oscillation terms of the given
    /// kinds: `Some(0)` for an undamped model, `None` if some such term was not identified.
    pub fn max_decay_rate_error(&self, kinds: &[TermKind]) -> Option<f64> {
        let mut out = 0.0_f64;
        for t in self
            .cases
            .iter()
            .flat_map(|c| &c.outputs)
            .flat_map(|o| &o.terms)
            .filter(|t| self.damped && t.checked && t.kind != TermKind::Drift)
            .filter(|t| kinds.contains(&t.kind))
        {
            out = out.max(t.decay_rate_rel_error?);
        }
        Some(out)
    }
}

/// The name of input DOF `i` of a system: `fx`..`tz` for the platform, `base_fx`.. for the base.
pub fn input_name(i: usize) -> String {
    if i < 6 {
        INPUT_NAMES[i].to_string()
    } else if i < 12 {
        format!("base_{}", INPUT_NAMES[i - 6])
    } else {
        format!("dof{i}")
    }
}

/// Verifies a model's linear system (see the module doc).
pub fn verify(model: &Model, settings: &VerifySettings) -> Result<Verification, VerifyError> {
    verify_system(&LinearSystem::of_model(model), settings)
}

/// Verifies any linear system (see the module doc).
pub fn verify_system(
    system: &LinearSystem,
    settings: &VerifySettings,
) -> Result<Verification, VerifyError> {
    for (what, value) in [
        ("impulse", settings.impulse),
        ("amplitude tolerance", settings.amplitude_tolerance),
        ("frequency tolerance", settings.frequency_tolerance),
        ("decay-rate tolerance", settings.decay_rate_tolerance),
        ("minimum term ratio", settings.min_term_ratio),
    ] {
        if !(value.is_finite() && value > 0.0) {
            return Err(VerifyError::NotPositive { what, value });
        }
    }
    let n = system.len();
    let modes = system.modes().map_err(SimError::from)?;
    let resolved = sim::resolve(system, &settings.sim)?;
    let inputs = settings
        .inputs
        .clone()
        .unwrap_or_else(|| (0..n.min(6)).collect());
    if let Some(&index) = inputs.iter().find(|&&i| i >= n) {
        return Err(VerifyError::Input { index, dofs: n });
    }
    let damped = !system.is_undamped();
    let free = modes.eigenvalues().iter().any(|&l| l == 0.0);
    let options = IdentifyOptions {
        damped,
        trend: free,
        ..settings.identify.clone()
    };
    let mut cases = Vec::with_capacity(inputs.len());
    for &input in &inputs {
        let mut load = DVector::zeros(n);
        load[input] = settings.impulse;
        let expected = expected_terms(system, &modes, &load)?;
        let series = sim::linear::run(
            system,
            &Excitation::Impulse { load: load.clone() },
            settings.sim.integrator,
            resolved.step_s,
            resolved.steps,
            1,
        )?;
        cases.push(check_case(
            system, settings, &options, input, &expected, series,
        )?);
    }
    Ok(Verification {
        integrator: settings.sim.integrator,
        step_s: resolved.step_s,
        steps_per_period: 1.0 / (resolved.step_s * resolved.highest_frequency_hz),
        steps: resolved.steps,
        duration_s: resolved.duration_s,
        slowest_periods: resolved.duration_s * resolved.lowest_frequency_hz,
        highest_frequency_hz: resolved.highest_frequency_hz,
        lowest_frequency_hz: resolved.lowest_frequency_hz,
        impulse: settings.impulse,
        damped,
        dofs: system.dofs().to_vec(),
        frequencies_hz: modes.frequencies_hz().iter().copied().collect(),
        amplitude_tolerance: settings.amplitude_tolerance,
        frequency_tolerance: settings.frequency_tolerance,
        decay_rate_tolerance: settings.decay_rate_tolerance,
        cases,
    })
}

/// Identifies and checks every output of one case.
fn check_case(
    system: &LinearSystem,
    settings: &VerifySettings,
    options: &IdentifyOptions,
    input: usize,
    expected: &[Vec<ExpectedTerm>],
    series: TimeSeries,
) -> Result<CaseCheck, VerifyError> {
    let name = input_name(input);
    let case_largest = expected
        .iter()
        .flatten()
        .filter(|t| t.frequency_hz > 0.0)
        .fold(0.0_f64, |a, t| a.max(t.magnitude()));
    let dt = series.sample_interval_s();
    let mut outputs = Vec::new();
    let mut silent = Vec::new();
    for (dof, terms) in expected.iter().enumerate() {
        let signal = &series.displacements[dof];
        let dof_name = system.dofs()[dof].clone();
        if terms.is_empty() {
            let peak = signal.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
            let relative_peak = if case_largest > 0.0 {
                peak / case_largest
            } else {
                peak
            };
            silent.push(SilentOutput {
                dof: dof_name,
                peak,
                relative_peak,
                pass: relative_peak <= settings.amplitude_tolerance,
            });
            continue;
        }
        let id = identify(signal, dt, options).map_err(|source| VerifyError::Identify {
            input: name.clone(),
            dof: dof_name.clone(),
            source,
        })?;
        outputs.push(check_output(settings, options.damped, dof_name, terms, &id));
    }
    let pass = outputs.iter().all(|o| o.pass) && silent.iter().all(|s| s.pass);
    Ok(CaseCheck {
        input: name,
        input_index: input,
        outputs,
        silent,
        series: settings.keep_series.then_some(series),
        pass,
    })
}

/// Matches the identified components to the expected terms of one output; `damped` selects
/// the damped comparison (complex amplitude, decay rate; module doc).
fn check_output(
    settings: &VerifySettings,
    damped: bool,
    dof: String,
    terms: &[ExpectedTerm],
    id: &crate::identify::Identification,
) -> OutputCheck {
    let largest = terms
        .iter()
        .filter(|t| t.frequency_hz > 0.0)
        .fold(0.0_f64, |a, t| a.max(t.magnitude()));
    let mut used = vec![false; id.components.len()];
    let mut order: Vec<usize> = (0..terms.len()).collect();
    order.sort_by(|&a, &b| terms[b].magnitude().total_cmp(&terms[a].magnitude()));
    let mut checks: Vec<Option<TermCheck>> = vec![None; terms.len()];
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    for &i in &order {
        let e = terms[i];
        let check = if e.frequency_hz == 0.0 {
            let slope = id.trend.map(|t| (t.slope_per_s, t.slope_std_per_s));
            let amplitude_rel_error = slope.map(|(s, _)| rel(s, e.amplitude));
            let pass = amplitude_rel_error.is_some_and(|x| x <= settings.amplitude_tolerance);
            TermCheck {
                kind: TermKind::Drift,
                expected: e,
                identified: None,
                identified_frequency_hz: slope.map(|_| 0.0),
                identified_amplitude: slope.map(|(s, _)| s),
                identified_cos_amplitude: None,
                amplitude_std: slope.map(|(_, s)| s),
                frequency_rel_error: None,
                amplitude_rel_error,
                decay_rate_rel_error: None,
                checked: true,
                pass,
            }
        } else {
            let kind = if e.magnitude() == largest {
                TermKind::Primary
            } else {
                TermKind::Secondary
            };
            let best = id
                .components
                .iter()
                .enumerate()
                .filter(|(j, c)| !used[*j] && rel(c.frequency_hz, e.frequency_hz) <= MATCH_WINDOW)
                .min_by(|a, b| {
                    rel(a.1.frequency_hz, e.frequency_hz)
                        .total_cmp(&rel(b.1.frequency_hz, e.frequency_hz))
                })
                .map(|(j, c)| (j, *c));
            if let Some((j, _)) = best {
                used[j] = true;
            }
            let checked = e.magnitude() >= settings.min_term_ratio * largest;
            let c = best.map(|(_, c)| c);
            let frequency_rel_error = c.map(|c| rel(c.frequency_hz, e.frequency_hz));
            let (identified_amplitude, identified_cos_amplitude, amplitude_rel_error) = if damped {
                (
                    c.map(|c| c.sine_coefficient()),
                    c.map(|c| c.cosine_coefficient()),
                    c.map(|c| {
                        (c.sine_coefficient() - e.amplitude)
                            .hypot(c.cosine_coefficient() - e.cos_amplitude)
                            / e.magnitude()
                    }),
                )
            } else {
                (
                    c.map(|c| c.signed_amplitude()),
                    None,
                    c.map(|c| rel(c.signed_amplitude(), e.amplitude)),
                )
            };
            let decay_rate_rel_error = c.filter(|_| damped).map(|c| {
                let scale = if e.decay_rate_per_s > 0.0 {
                    e.decay_rate_per_s
                } else {
                    std::f64::consts::TAU * e.frequency_hz
                };
                (c.decay_rate_per_s - e.decay_rate_per_s).abs() / scale
            });
            let pass = !checked
                || (frequency_rel_error.is_some_and(|x| x <= settings.frequency_tolerance)
                    && amplitude_rel_error.is_some_and(|x| x <= settings.amplitude_tolerance)
                    && (!damped
                        || decay_rate_rel_error
                            .is_some_and(|x| x <= settings.decay_rate_tolerance)));
            TermCheck {
                kind,
                expected: e,
                identified: c,
                identified_frequency_hz: c.map(|c| c.frequency_hz),
                identified_amplitude,
                identified_cos_amplitude,
                amplitude_std: c.map(|c| c.amplitude_std),
                frequency_rel_error,
                amplitude_rel_error,
                decay_rate_rel_error,
                checked,
                pass,
            }
        };
        checks[i] = Some(check);
    }
    let terms: Vec<TermCheck> = checks.into_iter().flatten().collect();
    let unexpected: Vec<Component> = id
        .components
        .iter()
        .zip(&used)
        .filter(|(_, u)| !**u)
        .map(|(c, _)| *c)
        .collect();
    let quiet = unexpected
        .iter()
        .all(|c| c.amplitude <= settings.amplitude_tolerance * largest);
    let pass = quiet && terms.iter().all(|t| t.pass);
    OutputCheck {
        dof,
        terms,
        unexpected,
        residual_rms: id.residual_rms,
        pass,
    }
}

/// One row of the convergence study.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ConvergenceRow {
    /// The integrator.
    pub integrator: &'static str,
    /// Steps per period of the highest mode.
    pub steps_per_period: f64,
    /// The step (s).
    pub step_s: f64,
    /// The largest relative amplitude error of a primary oscillation.
    pub max_amplitude_rel_error: f64,
    /// The largest relative frequency error of a primary oscillation.
    pub max_frequency_rel_error: f64,
}

/// The convergence study.
#[derive(Debug, Clone, PartialEq)]
pub struct Convergence {
    /// RK4 at each steps-per-period, then the exact discretisation at the paper's step.
    pub rows: Vec<ConvergenceRow>,
    /// The order fitted to RK4's frequency errors (about 4).
    pub observed_order: f64,
    /// The order fitted to RK4's amplitude errors (about 5, see the module doc).
    pub observed_amplitude_order: f64,
}

/// Runs the convergence study (see the module doc) over the given steps per period; the
/// duration, impulse, inputs and tolerances come from `settings`.
pub fn convergence(
    system: &LinearSystem,
    settings: &VerifySettings,
    steps_per_period: &[f64],
) -> Result<Convergence, VerifyError> {
    let mut rows = Vec::new();
    let runs = steps_per_period
        .iter()
        .map(|&n| (Integrator::Rk4, n))
        .chain([(Integrator::Exact, DEFAULT_STEPS_PER_PERIOD)]);
    for (integrator, n) in runs {
        let s = VerifySettings {
            sim: SimSettings {
                integrator,
                step: StepSize::PerPeriod(n),
                ..settings.sim
            },
            keep_series: false,
            ..settings.clone()
        };
        let v = verify_system(system, &s)?;
        let (a, f) = v
            .max_errors(&[TermKind::Primary])
            .unwrap_or((f64::INFINITY, f64::INFINITY));
        rows.push(ConvergenceRow {
            integrator: integrator.name(),
            steps_per_period: n,
            step_s: v.step_s,
            max_amplitude_rel_error: a,
            max_frequency_rel_error: f,
        });
    }
    let rk4: Vec<&ConvergenceRow> = rows.iter().filter(|r| r.integrator == "rk4").collect();
    let order = |err: &dyn Fn(&ConvergenceRow) -> f64| {
        let pts: Vec<(f64, f64)> = rk4
            .iter()
            .map(|r| (r.steps_per_period.ln(), err(r)))
            .filter(|(_, e)| e.is_finite() && *e > 0.0)
            .map(|(x, e)| (x, e.ln()))
            .collect();
        -slope(&pts)
    };
    Ok(Convergence {
        observed_order: order(&|r| r.max_frequency_rel_error),
        observed_amplitude_order: order(&|r| r.max_amplitude_rel_error),
        rows,
    })
}

/// The least-squares slope of `y` on `x` (NaN with fewer than two points).
fn slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    if points.len() < 2 {
        return f64::NAN;
    }
    let (mx, my) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x / n, b + y / n));
    let (sxy, sxx) = points.iter().fold((0.0, 0.0), |(a, b), (x, y)| {
        (a + (x - mx) * (y - my), b + (x - mx) * (x - mx))
    });
    sxy / sxx
}
