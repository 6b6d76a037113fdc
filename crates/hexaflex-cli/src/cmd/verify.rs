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

use anyhow::{Context, Result, bail};
use clap::Args as ClapArgs;
use hexaflex::dof::coordinate_units;
use hexaflex::response::TABLE_A2_IMPULSE;
use hexaflex::sim::excitation::History;
use hexaflex::sim::{Integrator, TimeSeries};
use hexaflex::summary::verify::{
    ConvergenceReport, EXACT_LIMIT, ORDER_RANGE, Options, Report, base_name,
};
use hexaflex::verification::{
    DECAY_RATE_TOLERANCE, EXACT_ABOVE_STEPS, PAPER_TOLERANCE, TermKind, Verification,
};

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

impl Args {
    /// The options as the library takes them.
    fn options(&self) -> Options {
        Options {
            integrator: self.integrator,
            steps_per_period: self.steps_per_period,
            dt: self.dt,
            duration: self.duration,
            input: self.input.clone(),
            impulse: self.impulse,
            amplitude_tolerance: self.amplitude_tolerance,
            frequency_tolerance: self.frequency_tolerance,
            decay_rate_tolerance: self.decay_rate_tolerance,
            keep_series: self.csv.is_some(),
        }
    }
}

/// Runs the subcommand.
pub fn run(args: &Args) -> Result<()> {
    let options = args.options();
    options.check()?;
    // Read the history before anything runs, so a bad file stops everything.
    let history = match &args.history {
        Some(p) => Some(hexaflex::summary::verify::read_history(p)?),
        None => None,
    };
    let loaded = load(args.model.as_deref(), args.quiet)?;
    if let Some(h) = history {
        return run_history(args, &options, &loaded, h);
    }
    if args.convergence {
        let report = hexaflex::summary::verify::convergence(&loaded, &options)?;
        if args.json {
            emit(None, &crate::output::json(&report)?)?;
        } else {
            emit(None, &convergence_text(&loaded, &report))?;
        }
        if !report.pass {
            bail!(
                "convergence check failed: observed order {:.2} (expected {}..{}) or exact method above {EXACT_LIMIT:e}",
                report.observed_order,
                ORDER_RANGE.start(),
                ORDER_RANGE.end()
            );
        }
        return Ok(());
    }
    let bar = progress_bar(args.quiet, "verify");
    let v = hexaflex::summary::verify::run(&loaded, &options, &mut |done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    })?;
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

/// A relative error for the text report.
fn rel(x: Option<f64>) -> String {
    x.map_or_else(|| "-".to_string(), |v| format!("{v:.2e}"))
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
    let _ = writeln!(
        o,
        "{}",
        hexaflex_report::report::verification::record_text(&v.record, v.duration_s)
    );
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
            let u = coordinate_units(&out.dof).0;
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

fn convergence_text(loaded: &Loaded, c: &ConvergenceReport) -> String {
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
    for r in &c.convergence {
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

/// `--history`: the integrator against the exact discretisation at the same step.
fn run_history(args: &Args, options: &Options, loaded: &Loaded, history: History) -> Result<()> {
    let path = args.history.as_deref().unwrap_or(Path::new("history"));
    let (report, series) =
        hexaflex::summary::verify::history(loaded, options, history, &path.display().to_string())?;
    if let Some(dir) = &args.csv {
        write_files(dir, &[(dir.join("history.csv"), series_csv(&series))])?;
    }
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
            let u = coordinate_units(&r.dof).0;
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
