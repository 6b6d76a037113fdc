//! `hexaflex verify`: the paper's verification (Section 4.3). The linear two-body model is
//! integrated under each Table A2 impulse, its oscillations identified blind and compared with
//! the analytic ones; `--convergence` repeats it for RK4 at 10 to 160 steps per period;
//! `--history FILE` integrates a wrench time history and compares the integrator with the exact
//! discretisation. Exit status 1 when a check fails. A damped model is checked against its
//! decaying analytic response: damped frequencies, complex amplitudes and decay rates.
//! Everything goes to stdout through [`crate::output::emit`], so a closed pipe (`| head`) ends
//! the command quietly.

use std::fmt::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, anyhow, bail};
use clap::Args as ClapArgs;
use hexaflex::LinearSystem;
use hexaflex::identify::Component;
use hexaflex::model::Base;
use hexaflex::response::TABLE_A2_IMPULSE;
use hexaflex::sim::excitation::History;
use hexaflex::sim::{
    self, DEFAULT_PERIODS, DEFAULT_STEPS_PER_PERIOD, Duration, Excitation, Integrator, SimSettings,
    StepSize, TimeSeries,
};
use hexaflex::verification::{
    CONVERGENCE_STEPS_PER_PERIOD, Convergence, DECAY_RATE_TOLERANCE, EXACT_ABOVE_STEPS,
    PAPER_TOLERANCE, RecordChoice, TermCheck, TermKind, Verification, VerifySettings, convergence,
    input_name, verify_system_with,
};
use serde::Serialize;

use crate::load::{Loaded, load};
use crate::output::emit;

/// A progress bar with the elapsed time on stderr (cases done of the cases), hidden with
/// `--quiet` or when stderr is not a terminal; it appears only after a run has taken a moment.
pub fn progress_bar(quiet: bool, prefix: &str) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if quiet || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(0);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{prefix} [{elapsed_precise}] [{bar:30}] {pos}/{len} cases {msg}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    bar.set_prefix(prefix.to_string());
    bar.enable_steady_tick(std::time::Duration::from_millis(250));
    bar
}

/// The convergence study passes when RK4's observed order is within this range of 4.
const ORDER_RANGE: std::ops::RangeInclusive<f64> = 3.5..=4.5;

/// The exact discretisation must reach this relative error in the convergence study.
const EXACT_LIMIT: f64 = 1e-9;

/// Arguments of `hexaflex verify`.
#[derive(ClapArgs)]
pub struct Args {
    /// Model file (TOML). Without one, the paper's built-in case study.
    pub model: Option<PathBuf>,
    /// Print one JSON object on stdout instead of text.
    #[arg(long)]
    pub json: bool,
    /// Integration method: rk4, exact (matrix exponential) or newmark (average acceleration)
    /// [default: rk4, or exact where RK4 would need more than 400000 steps per case].
    #[arg(long)]
    pub integrator: Option<Integrator>,
    /// Steps per period of the highest mode [default: 100, the paper's].
    #[arg(
        long,
        value_name = "N",
        conflicts_with = "dt",
        allow_hyphen_values = true
    )]
    pub steps_per_period: Option<f64>,
    /// Integration step in seconds (instead of --steps-per-period).
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub dt: Option<f64>,
    /// Simulated span in seconds [default: 20 periods of the slowest mode].
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub duration: Option<f64>,
    /// Run one case: fx, fy, fz, tx, ty, tz (or base_fx, ... on a free base).
    #[arg(long, value_name = "NAME")]
    pub input: Option<String>,
    /// Write each case's simulated time series to DIR/verify_<input>.csv.
    #[arg(long, value_name = "DIR")]
    pub csv: Option<PathBuf>,
    /// Convergence study: RK4 at 10, 20, 40, 80 and 160 steps per period, and the exact method.
    #[arg(long, conflicts_with_all = ["steps_per_period", "dt", "history"])]
    pub convergence: bool,
    /// Integrate a wrench history (CSV: time,fx,fy,fz,tx,ty,tz[,base_fx..base_tz]) and compare
    /// the integrator with the exact discretisation (exact when the sample times fall on steps).
    #[arg(long, value_name = "FILE")]
    pub history: Option<PathBuf>,
    /// Impulse of each case (N s for forces, N m s for torques).
    #[arg(long, default_value_t = TABLE_A2_IMPULSE, allow_hyphen_values = true)]
    pub impulse: f64,
    /// Relative amplitude tolerance.
    #[arg(long, default_value_t = PAPER_TOLERANCE, value_name = "REL", allow_hyphen_values = true)]
    pub amplitude_tolerance: f64,
    /// Relative frequency tolerance.
    #[arg(long, default_value_t = PAPER_TOLERANCE, value_name = "REL", allow_hyphen_values = true)]
    pub frequency_tolerance: f64,
    /// Relative decay-rate tolerance (damped models).
    #[arg(long, default_value_t = DECAY_RATE_TOLERANCE, value_name = "REL", allow_hyphen_values = true)]
    pub decay_rate_tolerance: f64,
    /// Print no warnings.
    #[arg(long, short)]
    pub quiet: bool,
}

/// A positive finite option value, or an error naming the option.
fn positive(option: &str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        bail!("{option}: must be a positive finite number (got {value})")
    }
}

impl Args {
    fn sim_settings(&self) -> Result<SimSettings> {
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

    /// The options that set the step and span, for error messages.
    fn step_options(&self) -> String {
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
}

/// Runs the subcommand.
pub fn run(args: &Args) -> Result<()> {
    let sim_settings = args.sim_settings()?;
    positive("--impulse", args.impulse)?;
    positive("--amplitude-tolerance", args.amplitude_tolerance)?;
    positive("--frequency-tolerance", args.frequency_tolerance)?;
    positive("--decay-rate-tolerance", args.decay_rate_tolerance)?;
    // Read the history before anything runs, so a bad file stops everything.
    let history = match &args.history {
        Some(p) => {
            let text = crate::load::read_text(p, "history file")?;
            Some(History::from_csv_str(&text).map_err(|e| anyhow!("{}: {e}", p.display()))?)
        }
        None => None,
    };
    let loaded = load(args.model.as_deref(), args.quiet)?;
    let system = LinearSystem::of_model(&loaded.model);
    let inputs = match &args.input {
        Some(name) => {
            let i = (0..system.len())
                .find(|&i| input_name(i) == *name)
                .ok_or_else(|| {
                    let names: Vec<String> = (0..system.len()).map(input_name).collect();
                    anyhow!(
                        "--input: unknown input `{name}` (expected one of {})",
                        names.join(", ")
                    )
                })?;
            Some(vec![i])
        }
        None => None,
    };
    let settings = VerifySettings {
        sim: sim_settings,
        impulse: args.impulse,
        inputs,
        amplitude_tolerance: args.amplitude_tolerance,
        frequency_tolerance: args.frequency_tolerance,
        decay_rate_tolerance: args.decay_rate_tolerance,
        keep_series: args.csv.is_some(),
        exact_above_steps: match args.integrator {
            Some(_) => None,
            None => Some(EXACT_ABOVE_STEPS),
        },
        ..VerifySettings::default()
    };
    let context = || args.step_options();
    if let Some(h) = history {
        return run_history(args, &loaded, &system, h, &sim_settings);
    }
    if args.convergence {
        let c =
            convergence(&system, &settings, &CONVERGENCE_STEPS_PER_PERIOD).with_context(context)?;
        let pass = convergence_passes(&c);
        if args.json {
            let report = ConvergenceJson {
                name: loaded.model.name.clone(),
                source: loaded.origin(),
                base: base_name(&loaded),
                duration: "20 periods of the slowest mode, unless --duration",
                errors: "largest relative errors of the primary oscillations over the cases",
                convergence: c.rows.clone(),
                observed_order: c.observed_order,
                observed_amplitude_order: c.observed_amplitude_order,
                pass,
            };
            emit(None, &crate::output::json(&report)?)?;
        } else {
            emit(None, &convergence_text(&loaded, &c))?;
        }
        if !pass {
            bail!(
                "convergence check failed: observed order {:.2} (expected {}..{}) or exact method above {EXACT_LIMIT:e}",
                c.observed_order,
                ORDER_RANGE.start(),
                ORDER_RANGE.end()
            );
        }
        return Ok(());
    }
    let bar = progress_bar(args.quiet, "verify");
    let v = verify_system_with(&system, &settings, &mut |done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    })
    .with_context(context)?;
    bar.finish_and_clear();
    // Build every output before writing any, so that nothing is half-written.
    let files: Vec<(PathBuf, String)> = match &args.csv {
        Some(dir) => v
            .cases
            .iter()
            .filter_map(|c| {
                c.series
                    .as_ref()
                    .map(|s| (dir.join(format!("verify_{}.csv", c.input)), series_csv(s)))
            })
            .collect(),
        None => Vec::new(),
    };
    if let Some(dir) = &args.csv {
        write_files(dir, &files)?;
    }
    let report = Report::new(&loaded, &v);
    crate::finite::check(&report)?;
    if args.json {
        emit(None, &crate::output::json(&report)?)?;
    } else {
        emit(None, &text(&loaded, &v))?;
    }
    let (passed, total) = v.checks();
    if !v.pass() {
        bail!(
            "verification failed: {} of {total} checked oscillations outside tolerance (see the report)",
            total - passed
        );
    }
    Ok(())
}

fn convergence_passes(c: &Convergence) -> bool {
    let exact_ok = c.rows.iter().filter(|r| r.integrator == "exact").all(|r| {
        r.max_amplitude_rel_error < EXACT_LIMIT && r.max_frequency_rel_error < EXACT_LIMIT
    });
    ORDER_RANGE.contains(&c.observed_order) && exact_ok
}

fn base_name(loaded: &Loaded) -> &'static str {
    match loaded.model.base {
        Base::Fixed => "fixed",
        Base::Free(_) => "free",
    }
}

/// Creates `dir` and writes every file.
fn write_files(dir: &Path, files: &[(PathBuf, String)]) -> Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("--csv: cannot create directory {}", dir.display()))?;
    for (path, body) in files {
        std::fs::write(path, body)
            .with_context(|| format!("--csv: cannot write {}", path.display()))?;
    }
    Ok(())
}

/// A time series as CSV: `time_s` and every DOF's displacement.
fn series_csv(s: &TimeSeries) -> String {
    let mut out = String::from("time_s");
    for d in &s.dofs {
        let _ = write!(out, ",{d}");
    }
    out.push('\n');
    for (k, t) in s.times_s.iter().enumerate() {
        let _ = write!(out, "{t:e}");
        for d in &s.displacements {
            let _ = write!(out, ",{:e}", d[k]);
        }
        out.push('\n');
    }
    out
}

/// The JSON shape of `verify --json`.
#[derive(Serialize)]
struct Report {
    name: String,
    source: String,
    base: &'static str,
    dofs: Vec<String>,
    damped: bool,
    frequencies_hz: Vec<f64>,
    integrator: &'static str,
    step_s: f64,
    steps_per_period: f64,
    steps: u64,
    switched_to_exact: bool,
    sample_every: usize,
    duration_s: f64,
    record: RecordChoice,
    slowest_periods: f64,
    impulse: f64,
    identification: &'static str,
    min_term_ratio: f64,
    below_floor: usize,
    clusters: usize,
    thresholds: Thresholds,
    cases: Vec<CaseJson>,
    checks: usize,
    passed: usize,
    pass: bool,
}

#[derive(Serialize)]
struct Thresholds {
    amplitude_rel: f64,
    frequency_rel: f64,
    /// Damped models only.
    #[serde(skip_serializing_if = "Option::is_none")]
    decay_rate_rel: Option<f64>,
}

#[derive(Serialize)]
struct CaseJson {
    input: String,
    largest: f64,
    floor: f64,
    outputs: Vec<OutputJson>,
    silent_outputs: Vec<hexaflex::verification::SilentOutput>,
    pass: bool,
}

#[derive(Serialize)]
struct OutputJson {
    dof: String,
    terms: Vec<TermJson>,
    unexpected_components: Vec<Component>,
    residual_rms: f64,
    below_floor: usize,
    clusters: usize,
    pass: bool,
}

#[derive(Serialize)]
struct TermJson {
    kind: TermKind,
    expected_frequency_hz: f64,
    identified_frequency_hz: Option<f64>,
    expected_amplitude: f64,
    identified_amplitude: Option<f64>,
    frequency_rel_error: Option<f64>,
    amplitude_rel_error: Option<f64>,
    frequency_std_hz: Option<f64>,
    amplitude_std: Option<f64>,
    identified_phase_rad: Option<f64>,
    expected_decay_rate_per_s: f64,
    identified_decay_rate_per_s: Option<f64>,
    /// Damped models: `|σ_id - σ| / σ` (or `|σ_id| / ω_d` where `σ = 0`).
    #[serde(skip_serializing_if = "Option::is_none")]
    decay_rate_rel_error: Option<f64>,
    /// Damped models: the standard deviation of the identified decay rate (1/s).
    #[serde(skip_serializing_if = "Option::is_none")]
    decay_rate_std_per_s: Option<f64>,
    /// Damped models: the analytic `B` of `e^{-σt} B cos(ωt)` (non-zero with non-classical
    /// damping); `expected_amplitude` is then the `A` of `A sin(ωt)`.
    #[serde(skip_serializing_if = "Option::is_none")]
    expected_cos_amplitude: Option<f64>,
    /// Damped models: the identified cosine coefficient.
    #[serde(skip_serializing_if = "Option::is_none")]
    identified_cos_amplitude: Option<f64>,
    /// The analytic terms it stands for (a cluster's count, else 1).
    members: usize,
    /// Whether the amplitude takes part in the check (every checked term's does).
    amplitude_checked: bool,
    checked: bool,
    pass: bool,
}

impl TermJson {
    fn new(t: &TermCheck, damped: bool) -> Self {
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
            pass: t.pass,
        }
    }
}

impl Report {
    fn new(loaded: &Loaded, v: &Verification) -> Self {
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
            sample_every: v.sample_every,
            duration_s: v.duration_s,
            record: v.record,
            slowest_periods: v.slowest_periods,
            impulse: v.impulse,
            identification: "blind: Hann-windowed FFT seeds, variable-projection least squares",
            min_term_ratio: v.min_term_ratio,
            below_floor: v.below_floor_and_clusters().0,
            clusters: v.below_floor_and_clusters().1,
            thresholds: Thresholds {
                amplitude_rel: v.amplitude_tolerance,
                frequency_rel: v.frequency_tolerance,
                decay_rate_rel: v.damped.then_some(v.decay_rate_tolerance),
            },
            cases: v
                .cases
                .iter()
                .map(|c| CaseJson {
                    input: c.input.clone(),
                    largest: c.largest,
                    floor: c.floor,
                    outputs: c
                        .outputs
                        .iter()
                        .map(|o| OutputJson {
                            dof: o.dof.clone(),
                            terms: o.terms.iter().map(|t| TermJson::new(t, v.damped)).collect(),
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
struct ConvergenceJson {
    name: String,
    source: String,
    base: &'static str,
    duration: &'static str,
    errors: &'static str,
    convergence: Vec<hexaflex::verification::ConvergenceRow>,
    observed_order: f64,
    observed_amplitude_order: f64,
    pass: bool,
}

/// A relative error for the text report.
fn rel(x: Option<f64>) -> String {
    x.map_or_else(|| "-".to_string(), |v| format!("{v:.2e}"))
}

fn unit(dof: &str) -> &'static str {
    if dof.trim_start_matches("base_").starts_with('r') {
        "rad"
    } else {
        "m"
    }
}

fn text(loaded: &Loaded, v: &Verification) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "Verification (paper Section 4.3): {}\n  model: {}",
        loaded.model.name,
        loaded.origin()
    );
    let freqs: Vec<String> = v.frequencies_hz.iter().map(|f| format!("{f:.4}")).collect();
    let _ = writeln!(
        o,
        "  system: {} base, {} DOF, {}; modes {} Hz",
        base_name(loaded),
        v.dofs.len(),
        if v.damped { "damped" } else { "undamped" },
        freqs.join(", ")
    );
    let _ = writeln!(
        o,
        "  integrator: {}, step {:.6e} s ({:.1} steps per period of {:.4} Hz), {} steps over {:.6} s ({:.1} periods of {:.4} Hz)",
        v.integrator,
        v.step_s,
        v.steps_per_period,
        v.highest_frequency_hz,
        v.steps,
        v.duration_s,
        v.slowest_periods,
        v.lowest_frequency_hz
    );
    let _ = writeln!(
        o,
        "  identification: blind (Hann-windowed FFT seeds, variable-projection least squares{})",
        if v.damped { ", decay rates" } else { "" }
    );
    if v.switched_to_exact {
        let _ = writeln!(
            o,
            "  integrator: exact discretisation, because RK4 at 100 steps per period would take more than {EXACT_ABOVE_STEPS} steps per case"
        );
    }
    if let Some(r) = &v.two_rate {
        let _ = writeln!(
            o,
            "  two-rate record: every {:.6e} s until {:.6} s (by then every term above {:.4} Hz has decayed below 1e-6 of its floor), every {:.6e} s after ({} + {} steps)",
            r.step_s,
            r.until_s,
            r.above_hz,
            r.step_s * r.every as f64,
            r.dense_steps,
            r.sparse_steps
        );
    }
    if v.sample_every > 1 {
        let _ = writeln!(
            o,
            "  identification samples: every {}th step ({:.1} per period of the highest mode)",
            v.sample_every,
            v.steps_per_period / v.sample_every as f64
        );
    }
    let _ = writeln!(o, "{}", record_text(&v.record, v.duration_s));
    let (below, clusters) = v.below_floor_and_clusters();
    let _ = writeln!(
        o,
        "  checked: terms of at least {:e} of each case's largest oscillation; {below} terms below that floor listed, not checked; {clusters} clusters of near-degenerate terms compared by their combined response",
        v.min_term_ratio
    );
    if v.unresolvable() > 0 {
        let _ = writeln!(
            o,
            "  unresolvable: {} secondary terms found but determined by the record only to more than half the amplitude tolerance (the identification's standard deviation), not checked",
            v.unresolvable()
        );
    }
    if v.damped {
        let _ = writeln!(
            o,
            "  expected: the complex modes' decaying sines e^(-decay t) (A sin(w t) + B cos(w t)); A error: that of A + iB (B in --json)"
        );
        let _ = writeln!(
            o,
            "  impulse {} N s or N m s; tolerances: amplitude {:e}, frequency {:e}, decay rate {:e} (relative)\n",
            v.impulse, v.amplitude_tolerance, v.frequency_tolerance, v.decay_rate_tolerance
        );
    } else {
        let _ = writeln!(
            o,
            "  impulse {} N s or N m s; tolerances: amplitude {:e}, frequency {:e} (relative)\n",
            v.impulse, v.amplitude_tolerance, v.frequency_tolerance
        );
    }
    // Damped models get three more columns: the decay rates and their error.
    let decay_header = if v.damped {
        format!(
            "  {:>12} {:>12} {:>9}",
            "expected 1/s", "found 1/s", "decay err"
        )
    } else {
        String::new()
    };
    let _ = writeln!(
        o,
        "  {:<6} {:<8} {:<9} {:>13} {:>13} {:>9}{decay_header}  {:>19} {:>19} {:>10}  result",
        "input",
        "output",
        "term",
        "expected Hz",
        "found Hz",
        "f error",
        "expected ampl.",
        "found ampl.",
        "A error"
    );
    for c in &v.cases {
        for out in &c.outputs {
            let u = unit(&out.dof);
            for t in &out.terms {
                let kind = match t.kind {
                    TermKind::Primary => "primary",
                    TermKind::Secondary => "secondary",
                    TermKind::Cluster => "cluster",
                    TermKind::Drift => "drift",
                };
                let u = if t.kind == TermKind::Drift {
                    format!("{u}/s")
                } else {
                    u.to_string()
                };
                let result = if t.unresolvable {
                    "unresolvable"
                } else if !t.checked {
                    "below floor"
                } else if t.pass {
                    "pass"
                } else {
                    "FAIL"
                };
                let decay = match (v.damped, t.kind) {
                    (false, _) => String::new(),
                    (true, TermKind::Drift) => format!("  {:>12} {:>12} {:>9}", "-", "-", "-"),
                    (true, _) => format!(
                        "  {:>12.6} {:>12} {:>9}",
                        t.expected.decay_rate_per_s,
                        t.identified
                            .map_or("-".to_string(), |c| format!("{:.6}", c.decay_rate_per_s)),
                        rel(t.decay_rate_rel_error)
                    ),
                };
                let _ = writeln!(
                    o,
                    "  {:<6} {:<8} {:<9} {:>13.6} {:>13} {:>9}{decay}  {:>19} {:>19} {:>10}  {result}",
                    c.input,
                    out.dof,
                    kind,
                    t.expected.frequency_hz,
                    t.identified_frequency_hz
                        .map_or("-".to_string(), |f| format!("{f:.6}")),
                    rel(t.frequency_rel_error),
                    format!("{:.8e} {u}", t.expected.amplitude),
                    t.identified_amplitude
                        .map_or("-".to_string(), |a| format!("{a:.8e} {u}")),
                    rel(t.amplitude_rel_error),
                );
            }
            for x in &out.unexpected {
                let decay = if v.damped {
                    format!("  {:>12} {:>12.6} {:>9}", "-", x.decay_rate_per_s, "")
                } else {
                    String::new()
                };
                let _ = writeln!(
                    o,
                    "  {:<6} {:<8} {:<9} {:>13} {:>13.6} {:>9}{decay}  {:>19} {:>19}",
                    c.input,
                    out.dof,
                    "unexpect.",
                    "-",
                    x.frequency_hz,
                    "",
                    "",
                    format!("{:.8e} {u}", x.amplitude)
                );
            }
        }
        for s in c.silent.iter().filter(|s| !s.pass) {
            let _ = writeln!(
                o,
                "  {:<6} {:<8} moves by {:.3e} ({:.2e} of the case's largest term, more than the {:.2e} its terms allow): FAIL",
                c.input, s.dof, s.peak, s.relative_peak, s.relative_bound
            );
        }
    }
    let (passed, total) = v.checks();
    let _ = write!(o, "\n{passed} of {total} checked oscillations pass");
    if let Some((a, f)) = v.max_errors(&[TermKind::Primary]) {
        let _ = write!(
            o,
            "; largest primary errors: amplitude {a:.2e}, frequency {f:.2e}"
        );
        if v.damped
            && let Some(d) = v.max_decay_rate_error(&[TermKind::Primary])
        {
            let _ = write!(o, ", decay rate {d:.2e}");
        }
    }
    o.push('\n');
    o
}

/// A spinner with the elapsed time on stderr for a run with no countable steps, hidden with
/// `--quiet` or when stderr is not a terminal.
pub fn spinner(quiet: bool, prefix: &str, message: &str) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if quiet || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new_spinner();
    bar.set_style(
        indicatif::ProgressStyle::with_template("{prefix} [{elapsed_precise}] {spinner} {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_spinner()),
    );
    bar.set_prefix(prefix.to_string());
    bar.set_message(message.to_string());
    bar.enable_steady_tick(std::time::Duration::from_millis(250));
    bar
}

/// How the record length was chosen, in one line (shared with `validate`).
pub fn record_text(r: &RecordChoice, duration_s: f64) -> String {
    match (r.resolving_s, r.closest_pair_hz) {
        (Some(t), Some((f1, f2))) if r.capped => format!(
            "  record: {duration_s:.6} s; the closest checked pair, {f1:.4} and {f2:.4} Hz, needs {t:.4} s to be resolved (over the automatic limit): close pairs are compared as clusters; --duration {t:.4} would resolve them"
        ),
        (Some(t), Some((f1, f2))) if r.lengthened => format!(
            "  record: {duration_s:.6} s, lengthened from {:.6} s to resolve the closest checked pair, {f1:.4} and {f2:.4} Hz ({t:.4} s needed)",
            r.requested_s
        ),
        _ => {
            format!("  record: {duration_s:.6} s, which resolves every pair of checked frequencies")
        }
    }
}

fn convergence_text(loaded: &Loaded, c: &Convergence) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "Convergence study: {}\n  model: {}\n  every Table A2 case; largest relative errors of the primary oscillations\n",
        loaded.model.name,
        loaded.origin()
    );
    let _ = writeln!(
        o,
        "  {:<10} {:>12} {:>12} {:>16} {:>16}",
        "integrator", "steps/period", "step s", "amplitude error", "frequency error"
    );
    for r in &c.rows {
        let _ = writeln!(
            o,
            "  {:<10} {:>12} {:>12.4e} {:>16.3e} {:>16.3e}",
            r.integrator,
            r.steps_per_period,
            r.step_s,
            r.max_amplitude_rel_error,
            r.max_frequency_rel_error
        );
    }
    let _ = writeln!(
        o,
        "\n  observed RK4 order: {:.2} from the frequency errors (RK4's phase error is of order 4)\n  amplitude errors fall at order {:.2} (RK4's dissipation, theta^6/144 per step, is of order 5 over a fixed span)",
        c.observed_order, c.observed_amplitude_order
    );
    o
}

/// The JSON shape of `verify --history --json`.
#[derive(Serialize)]
struct HistoryJson {
    name: String,
    source: String,
    history: String,
    integrator: &'static str,
    step_s: f64,
    steps: u64,
    duration_s: f64,
    outputs: Vec<HistoryOutput>,
}

#[derive(Serialize)]
struct HistoryOutput {
    dof: String,
    peak: f64,
    max_difference_from_exact: f64,
    relative_difference: f64,
}

/// `--history`: the integrator against the exact discretisation at the same step.
fn run_history(
    args: &Args,
    loaded: &Loaded,
    system: &LinearSystem,
    history: History,
    settings: &SimSettings,
) -> Result<()> {
    let path = args.history.as_deref().unwrap_or(Path::new("history"));
    let mut settings = *settings;
    if args.duration.is_none() {
        let periods = sim::resolve(system, &settings)
            .with_context(|| args.step_options())?
            .duration_s;
        let end = history.times_s().last().copied().unwrap_or(0.0);
        settings.duration = Duration::Seconds(periods.max(end));
    }
    let excitation = Excitation::History(history);
    let series = sim::simulate(system, &excitation, &settings)
        .with_context(|| format!("{}: {}", path.display(), args.step_options()))?;
    let reference = sim::simulate(
        system,
        &excitation,
        &SimSettings {
            integrator: Integrator::Exact,
            ..settings
        },
    )
    .with_context(|| format!("{}: exact reference", path.display()))?;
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
    if let Some(dir) = &args.csv {
        write_files(dir, &[(dir.join("history.csv"), series_csv(&series))])?;
    }
    let report = HistoryJson {
        name: loaded.model.name.clone(),
        source: loaded.origin(),
        history: path.display().to_string(),
        integrator: series.integrator.name(),
        step_s: series.step_s,
        steps: series.steps,
        duration_s: series.steps as f64 * series.step_s,
        outputs,
    };
    crate::finite::check(&report)?;
    if args.json {
        emit(None, &crate::output::json(&report)?)?;
    } else {
        let mut o = String::new();
        let _ = writeln!(
            o,
            "Wrench history {}: {}\n  model: {}\n  integrator {}, step {:.6e} s, {} steps over {:.6} s; reference: the exact discretisation at the same step\n",
            report.history,
            report.name,
            report.source,
            report.integrator,
            report.step_s,
            report.steps,
            report.duration_s
        );
        let _ = writeln!(
            o,
            "  {:<8} {:>14} {:>22} {:>10}",
            "dof", "peak", "max diff. from exact", "relative"
        );
        for r in &report.outputs {
            let u = unit(&r.dof);
            let _ = writeln!(
                o,
                "  {:<8} {:>14} {:>22} {:>10.2e}",
                r.dof,
                format!("{:.4e} {u}", r.peak),
                format!("{:.4e} {u}", r.max_difference_from_exact),
                r.relative_difference
            );
        }
        emit(None, &o)?;
    }
    Ok(())
}
