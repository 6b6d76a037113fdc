//! `hexaflex verify --json`: the paper's verification (Section 4.3) as the command and the
//! Python package report it. [`Options`] holds the command's options (the same names, the same
//! defaults and the same refusals, each naming its option); [`run`], [`convergence`] and
//! [`history`] run the three studies and return their JSON shapes ([`Report`],
//! [`ConvergenceReport`], [`HistoryReport`]). Units: s, Hz, N s or N m s (impulses), m or rad
//! (amplitudes and displacements), 1/s (decay rates); tolerances are relative.

use serde::Serialize;

use super::SummaryError;
use crate::LinearSystem;
use crate::identify::Component;
use crate::load::Loaded;
use crate::model::Base;
use crate::response::TABLE_A2_IMPULSE;
use crate::sim::excitation::History;
use crate::sim::{
    self, DEFAULT_PERIODS, DEFAULT_STEPS_PER_PERIOD, Duration, Excitation, Integrator, SimSettings,
    StepSize, TimeSeries,
};
use crate::verification::{
    CONVERGENCE_STEPS_PER_PERIOD, Convergence, DECAY_RATE_TOLERANCE, EXACT_ABOVE_STEPS,
    PAPER_TOLERANCE, RecordChoice, TermCheck, TermKind, Verification, VerifySettings,
    verify_system_with,
};

/// The convergence study passes when RK4's observed order is within this range of 4.
pub const ORDER_RANGE: std::ops::RangeInclusive<f64> = 3.5..=4.5;

/// The exact discretisation must reach this relative error in the convergence study.
pub const EXACT_LIMIT: f64 = 1e-9;

/// The options of `hexaflex verify` (see its `--help`); `None` is the command's default.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// `rk4`, `exact` or `newmark` [default: rk4, or exact where RK4 would need more than
    /// [`EXACT_ABOVE_STEPS`] steps per case].
    pub integrator: Option<Integrator>,
    /// Steps per period of the highest mode [default: 100, the paper's].
    pub steps_per_period: Option<f64>,
    /// The integration step (s), instead of `steps_per_period`.
    pub dt: Option<f64>,
    /// The simulated span (s) [default: 20 periods of the slowest mode].
    pub duration: Option<f64>,
    /// One case only: `fx` .. `tz` (`base_fx` .. on a free base).
    pub input: Option<String>,
    /// The impulse of each case (N s for forces, N m s for torques).
    pub impulse: f64,
    /// Relative amplitude tolerance.
    pub amplitude_tolerance: f64,
    /// Relative frequency tolerance.
    pub frequency_tolerance: f64,
    /// Relative decay-rate tolerance (damped models).
    pub decay_rate_tolerance: f64,
    /// Keep each case's simulated time series (`--csv`).
    pub keep_series: bool,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            integrator: None,
            steps_per_period: None,
            dt: None,
            duration: None,
            input: None,
            impulse: TABLE_A2_IMPULSE,
            amplitude_tolerance: PAPER_TOLERANCE,
            frequency_tolerance: PAPER_TOLERANCE,
            decay_rate_tolerance: DECAY_RATE_TOLERANCE,
            keep_series: false,
        }
    }
}

/// A positive finite option value, or an error naming the option.
fn positive(option: &str, value: f64) -> Result<f64, SummaryError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(SummaryError(format!(
            "{option}: must be a positive finite number (got {value})"
        )))
    }
}

impl Options {
    /// The integration settings; refuses a step, step count or span that is not positive.
    pub fn sim_settings(&self) -> Result<SimSettings, SummaryError> {
        let step = match (self.dt, self.steps_per_period) {
            (Some(dt), _) => StepSize::Seconds(positive("--dt", dt)?),
            (None, Some(n)) => StepSize::PerPeriod(positive("--steps-per-period", n)?),
            (None, None) => StepSize::PerPeriod(DEFAULT_STEPS_PER_PERIOD),
        };
        let duration = match self.duration {
            Some(t) => Duration::Seconds(positive("--duration", t)?),
            None => Duration::SlowestPeriods(DEFAULT_PERIODS),
        };
        Ok(SimSettings {
            integrator: self.integrator.unwrap_or(Integrator::Rk4),
            step,
            duration,
            output_every: 1,
        })
    }

    /// Refuses every option value the command refuses before it loads the model, in the
    /// command's order: the step and span, the impulse, the tolerances.
    pub fn check(&self) -> Result<SimSettings, SummaryError> {
        if self.dt.is_some() && self.steps_per_period.is_some() {
            return Err(SummaryError(
                "--dt: cannot be used with --steps-per-period (give the step one way)".into(),
            ));
        }
        let sim = self.sim_settings()?;
        positive("--impulse", self.impulse)?;
        positive("--amplitude-tolerance", self.amplitude_tolerance)?;
        positive("--frequency-tolerance", self.frequency_tolerance)?;
        positive("--decay-rate-tolerance", self.decay_rate_tolerance)?;
        Ok(sim)
    }

    /// The options that set the step and span, for error messages.
    pub fn step_options(&self) -> String {
        let mut parts = vec![format!(
            "--integrator {}",
            self.integrator.unwrap_or(Integrator::Rk4)
        )];
        if let Some(dt) = self.dt {
            parts.push(format!("--dt {dt:e}"));
        }
        if let Some(n) = self.steps_per_period {
            parts.push(format!("--steps-per-period {n}"));
        }
        if let Some(t) = self.duration {
            parts.push(format!("--duration {t:e}"));
        }
        parts.join(" ")
    }

    /// The library's settings for `system`; refuses an unknown `input`.
    pub fn settings(&self, system: &LinearSystem) -> Result<VerifySettings, SummaryError> {
        let sim = self.check()?;
        let inputs = match &self.input {
            Some(name) => {
                let i = system
                    .input_index(name)
                    .map_err(|e| SummaryError(format!("--input: {e}")))?;
                Some(vec![i])
            }
            None => None,
        };
        Ok(VerifySettings {
            sim,
            impulse: self.impulse,
            inputs,
            amplitude_tolerance: self.amplitude_tolerance,
            frequency_tolerance: self.frequency_tolerance,
            decay_rate_tolerance: self.decay_rate_tolerance,
            keep_series: self.keep_series,
            exact_above_steps: match self.integrator {
                Some(_) => None,
                None => Some(EXACT_ABOVE_STEPS),
            },
            ..VerifySettings::default()
        })
    }
}

/// The impulse verification of `loaded` with `options`, reporting `(cases done, cases)` to
/// `progress`.
pub fn run(
    loaded: &Loaded,
    options: &Options,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Verification, SummaryError> {
    let system = LinearSystem::of_model(&loaded.model);
    let settings = options.settings(&system)?;
    verify_system_with(&system, &settings, progress)
        .map_err(|e| SummaryError::context(&options.step_options(), &e))
}

/// The convergence study (RK4 at [`CONVERGENCE_STEPS_PER_PERIOD`], and the exact method) of
/// `loaded`; `options`' step and integrator are not used.
pub fn convergence(loaded: &Loaded, options: &Options) -> Result<ConvergenceReport, SummaryError> {
    let system = LinearSystem::of_model(&loaded.model);
    let settings = options.settings(&system)?;
    let c = crate::verification::convergence(&system, &settings, &CONVERGENCE_STEPS_PER_PERIOD)
        .map_err(|e| SummaryError::context(&options.step_options(), &e))?;
    Ok(ConvergenceReport::new(loaded, &c))
}

/// Refuses the options that cannot go together (the command's argument parser refuses them
/// before this): `--convergence` sets its own steps and runs no history.
pub fn check_study(
    options: &Options,
    convergence: bool,
    history: bool,
) -> Result<(), SummaryError> {
    let with = if !convergence {
        None
    } else if options.dt.is_some() {
        Some("--dt")
    } else if options.steps_per_period.is_some() {
        Some("--steps-per-period")
    } else if history {
        Some("--history")
    } else {
        None
    };
    match with {
        Some(option) => Err(SummaryError(format!(
            "--convergence: cannot be used with {option}"
        ))),
        None => options.check().map(|_| ()),
    }
}

/// Reads the wrench history at `path` (CSV: `time,fx,fy,fz,tx,ty,tz[,base_fx..base_tz]`).
pub fn read_history(path: &std::path::Path) -> Result<History, SummaryError> {
    let text = crate::load::read_text(path, "history file").map_err(|e| SummaryError::of(&e))?;
    History::from_csv_str(&text).map_err(|e| SummaryError(format!("{}: {e}", path.display())))
}

/// Whether the convergence study passes: RK4's observed order in [`ORDER_RANGE`] and the
/// exact method below [`EXACT_LIMIT`].
pub fn convergence_passes(c: &Convergence) -> bool {
    let exact_ok = c.rows.iter().filter(|r| r.integrator == "exact").all(|r| {
        r.max_amplitude_rel_error < EXACT_LIMIT && r.max_frequency_rel_error < EXACT_LIMIT
    });
    ORDER_RANGE.contains(&c.observed_order) && exact_ok
}

/// `fixed` or `free`.
pub fn base_name(loaded: &Loaded) -> &'static str {
    match loaded.model.base {
        Base::Fixed => "fixed",
        Base::Free(_) => "free",
    }
}

/// The JSON shape of `verify --json`.
#[derive(Serialize)]
pub struct Report {
    pub name: String,
    pub source: String,
    pub base: &'static str,
    pub dofs: Vec<String>,
    pub damped: bool,
    pub frequencies_hz: Vec<f64>,
    pub integrator: &'static str,
    pub step_s: f64,
    pub steps_per_period: f64,
    pub steps: u64,
    pub switched_to_exact: bool,
    /// The two-rate record, when one was run (then `step_s` is its fine step and `steps` its
    /// fine and coarse steps together).
    pub two_rate: Option<crate::verification::TwoRateRecord>,
    pub sample_every: usize,
    pub duration_s: f64,
    pub record: RecordChoice,
    pub slowest_periods: f64,
    pub impulse: f64,
    pub identification: &'static str,
    pub min_term_ratio: f64,
    pub below_floor: usize,
    pub clusters: usize,
    /// Secondary terms found but determined by the record only to more than half the
    /// amplitude tolerance: not checked.
    pub unresolvable: usize,
    pub thresholds: Thresholds,
    pub cases: Vec<CaseReport>,
    pub checks: usize,
    pub passed: usize,
    pub pass: bool,
}

/// The tolerances a verification applied.
#[derive(Serialize)]
pub struct Thresholds {
    pub amplitude_rel: f64,
    pub frequency_rel: f64,
    /// Damped models only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub decay_rate_rel: Option<f64>,
}

/// One impulse case.
#[derive(Serialize)]
pub struct CaseReport {
    pub input: String,
    pub largest: f64,
    pub floor: f64,
    pub outputs: Vec<OutputReport>,
    pub silent_outputs: Vec<crate::verification::SilentOutput>,
    pub pass: bool,
}

/// One output DOF of a case.
#[derive(Serialize)]
pub struct OutputReport {
    pub dof: String,
    pub terms: Vec<TermReport>,
    pub unexpected_components: Vec<Component>,
    pub residual_rms: f64,
    pub below_floor: usize,
    pub clusters: usize,
    pub pass: bool,
}

/// One analytic term (or cluster, or drift) of an output and what was identified.
#[derive(Serialize)]
pub struct TermReport {
    pub kind: TermKind,
    pub expected_frequency_hz: f64,
    pub identified_frequency_hz: Option<f64>,
    pub expected_amplitude: f64,
    pub identified_amplitude: Option<f64>,
    pub frequency_rel_error: Option<f64>,
    pub amplitude_rel_error: Option<f64>,
    pub frequency_std_hz: Option<f64>,
    pub amplitude_std: Option<f64>,
    pub identified_phase_rad: Option<f64>,
    pub expected_decay_rate_per_s: f64,
    pub identified_decay_rate_per_s: Option<f64>,
    /// Damped models: `|σ_id - σ| / σ` (or `|σ_id| / ω_d` where `σ = 0`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub decay_rate_rel_error: Option<f64>,
    /// Damped models: the standard deviation of the identified decay rate (1/s).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub decay_rate_std_per_s: Option<f64>,
    /// Damped models: the analytic `B` of `e^{-σt} B cos(ωt)` (non-zero with non-classical
    /// damping); `expected_amplitude` is then the `A` of `A sin(ωt)`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub expected_cos_amplitude: Option<f64>,
    /// Damped models: the identified cosine coefficient.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub identified_cos_amplitude: Option<f64>,
    /// The analytic terms it stands for (a cluster's count, else 1).
    pub members: usize,
    /// Whether the amplitude takes part in the check (every checked term's does).
    pub amplitude_checked: bool,
    pub checked: bool,
    /// Found, but determined by the record only to more than half the amplitude tolerance.
    pub unresolvable: bool,
    pub pass: bool,
}

impl TermReport {
    pub fn new(t: &TermCheck, damped: bool) -> Self {
        let oscillation = (damped || t.kind == TermKind::Cluster) && t.kind != TermKind::Drift;
        Self {
            kind: t.kind,
            expected_frequency_hz: t.expected.frequency_hz,
            identified_frequency_hz: t.identified_frequency_hz,
            expected_amplitude: t.expected.amplitude,
            identified_amplitude: t.identified_amplitude,
            frequency_rel_error: t.frequency_rel_error,
            amplitude_rel_error: t.amplitude_rel_error,
            frequency_std_hz: t.identified.map(|c| c.frequency_std_hz),
            amplitude_std: t.amplitude_std,
            identified_phase_rad: t.identified.map(|c| c.phase_rad),
            expected_decay_rate_per_s: t.expected.decay_rate_per_s,
            identified_decay_rate_per_s: t.identified.map(|c| c.decay_rate_per_s),
            decay_rate_rel_error: t.decay_rate_rel_error,
            decay_rate_std_per_s: t
                .identified
                .filter(|_| oscillation)
                .map(|c| c.decay_rate_std_per_s),
            expected_cos_amplitude: oscillation.then_some(t.expected.cos_amplitude),
            identified_cos_amplitude: t.identified_cos_amplitude,
            members: t.members,
            amplitude_checked: t.checked,
            checked: t.checked,
            unresolvable: t.unresolvable,
            pass: t.pass,
        }
    }
}

impl Report {
    /// The report of the verification `v` of `loaded`.
    pub fn new(loaded: &Loaded, v: &Verification) -> Self {
        let (passed, checks) = v.checks();
        Self {
            name: loaded.model.name.clone(),
            source: loaded.origin(),
            base: base_name(loaded),
            dofs: v.dofs.clone(),
            damped: v.damped,
            frequencies_hz: v.frequencies_hz.clone(),
            integrator: v.integrator.name(),
            step_s: v.step_s,
            steps_per_period: v.steps_per_period,
            steps: v.steps,
            switched_to_exact: v.switched_to_exact,
            two_rate: v.two_rate,
            sample_every: v.sample_every,
            duration_s: v.duration_s,
            record: v.record,
            slowest_periods: v.slowest_periods,
            impulse: v.impulse,
            identification: "blind: Hann-windowed FFT seeds, variable-projection least squares",
            min_term_ratio: v.min_term_ratio,
            below_floor: v.below_floor_and_clusters().0,
            clusters: v.below_floor_and_clusters().1,
            unresolvable: v.unresolvable(),
            thresholds: Thresholds {
                amplitude_rel: v.amplitude_tolerance,
                frequency_rel: v.frequency_tolerance,
                decay_rate_rel: v.damped.then_some(v.decay_rate_tolerance),
            },
            cases: v
                .cases
                .iter()
                .map(|c| CaseReport {
                    input: c.input.clone(),
                    largest: c.largest,
                    floor: c.floor,
                    outputs: c
                        .outputs
                        .iter()
                        .map(|o| OutputReport {
                            dof: o.dof.clone(),
                            terms: o
                                .terms
                                .iter()
                                .map(|t| TermReport::new(t, v.damped))
                                .collect(),
                            unexpected_components: o.unexpected.clone(),
                            residual_rms: o.residual_rms,
                            below_floor: o.below_floor,
                            clusters: o.clusters,
                            pass: o.pass,
                        })
                        .collect(),
                    silent_outputs: c.silent.clone(),
                    pass: c.pass,
                })
                .collect(),
            checks,
            passed,
            pass: v.pass(),
        }
    }
}

/// The JSON shape of `verify --convergence --json`.
#[derive(Serialize)]
pub struct ConvergenceReport {
    pub name: String,
    pub source: String,
    pub base: &'static str,
    pub duration: &'static str,
    pub errors: &'static str,
    pub convergence: Vec<crate::verification::ConvergenceRow>,
    pub observed_order: f64,
    pub observed_amplitude_order: f64,
    pub pass: bool,
}

impl ConvergenceReport {
    /// The report of the study `c` of `loaded`.
    pub fn new(loaded: &Loaded, c: &Convergence) -> Self {
        Self {
            name: loaded.model.name.clone(),
            source: loaded.origin(),
            base: base_name(loaded),
            duration: "20 periods of the slowest mode, unless --duration",
            errors: "largest relative errors of the primary oscillations over the cases",
            convergence: c.rows.clone(),
            observed_order: c.observed_order,
            observed_amplitude_order: c.observed_amplitude_order,
            pass: convergence_passes(c),
        }
    }
}

/// The JSON shape of `verify --history --json`.
#[derive(Serialize)]
pub struct HistoryReport {
    pub name: String,
    pub source: String,
    pub history: String,
    pub integrator: &'static str,
    pub step_s: f64,
    pub steps: u64,
    pub duration_s: f64,
    pub outputs: Vec<HistoryOutput>,
}

/// One DOF of a history run (m or rad).
#[derive(Serialize)]
pub struct HistoryOutput {
    pub dof: String,
    pub peak: f64,
    pub max_difference_from_exact: f64,
    pub relative_difference: f64,
}

/// A wrench history integrated with `options` and compared with the exact discretisation at
/// the same step (the span, unless `options.duration`: the default span or the history's end,
/// whichever is longer); `path` names the history in the report and in errors. Returns the
/// report and the integrated series.
pub fn history(
    loaded: &Loaded,
    options: &Options,
    history: History,
    path: &str,
) -> Result<(HistoryReport, TimeSeries), SummaryError> {
    let system = LinearSystem::of_model(&loaded.model);
    let mut settings = options.settings(&system)?.sim;
    if options.duration.is_none() {
        let periods = sim::resolve(&system, &settings)
            .map_err(|e| SummaryError::context(&options.step_options(), &e))?
            .duration_s;
        let end = history.times_s().last().copied().unwrap_or(0.0);
        settings.duration = Duration::Seconds(periods.max(end));
    }
    let excitation = Excitation::History(history);
    let series = sim::simulate(&system, &excitation, &settings)
        .map_err(|e| SummaryError::context(&format!("{path}: {}", options.step_options()), &e))?;
    let reference = sim::simulate(
        &system,
        &excitation,
        &SimSettings {
            integrator: Integrator::Exact,
            ..settings
        },
    )
    .map_err(|e| SummaryError::context(&format!("{path}: exact reference"), &e))?;
    let largest = reference
        .displacements
        .iter()
        .flatten()
        .fold(0.0_f64, |a, x| a.max(x.abs()));
    let outputs: Vec<HistoryOutput> = series
        .dofs
        .iter()
        .enumerate()
        .map(|(i, dof)| {
            let peak = reference.displacements[i]
                .iter()
                .fold(0.0_f64, |a, x| a.max(x.abs()));
            let diff = series.displacements[i]
                .iter()
                .zip(&reference.displacements[i])
                .fold(0.0_f64, |a, (x, y)| a.max((x - y).abs()));
            HistoryOutput {
                dof: dof.clone(),
                peak,
                max_difference_from_exact: diff,
                // A DOF at round-off (below 1e-12 of the largest response) has no meaningful
                // relative difference.
                relative_difference: if peak > 1e-12 * largest {
                    diff / peak
                } else {
                    0.0
                },
            }
        })
        .collect();
    let report = HistoryReport {
        name: loaded.model.name.clone(),
        source: loaded.origin(),
        history: path.to_string(),
        integrator: series.integrator.name(),
        step_s: series.step_s,
        steps: series.steps,
        duration_s: series.steps as f64 * series.step_s,
        outputs,
    };
    Ok((report, series))
}
