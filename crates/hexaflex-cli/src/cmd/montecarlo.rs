//! `hexaflex montecarlo`: the spread of the natural frequencies under manufacturing tolerances.
//!
//! The frequencies are the model's: the platform's six on a fixed base; on a free base
//! (`base.kind = "free"`, with or without `[[appendages]]`) the whole model's `n` flexible modes,
//! those of `analyze` ([`hexaflex::uncertainty`]). Every per-mode output (the text table, the
//! JSON `frequencies`, the samples file's `f1_hz .. fn_hz`, the histogram's panels) has `n`
//! entries.
//!
//! The tolerances come from the model file's `[tolerances]` table, each overridable on the
//! command line. `--json` prints
//! `{ samples, failed_samples, seed, threads, frequencies: [{ mode, mean_hz, std_hz, min_hz,
//! max_hz, percentiles: { "p5": ... } }], worst, failed_example, failures_by_kind, tolerances,
//! nominal_frequencies_hz }` on stdout; the timing goes to stderr, so that stdout is the same
//! for a given seed whatever the number of threads.

use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result, anyhow, bail};
use clap::Args as ClapArgs;
use hexaflex::model::{Distribution, Tolerances};
use hexaflex::uncertainty::{
    BLOCK_SAMPLES, DEFAULT_MAX_TABLE_SAMPLES, DEFAULT_PERCENTILES, FAILURE_KINDS, MonteCarlo,
    RunOptions, Summary,
};
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;

use crate::load::load;
use crate::output::{self, emit};
use crate::plot::histogram::{self, Panel};
use crate::plot::{Figure, Format};
use crate::samples_file::SamplesFile;

/// Default sample count: a few tenths of a second, enough for percentiles to two digits.
const DEFAULT_SAMPLES: &str = "1000000";

/// Runs shorter than this many samples show no progress bar (they finish in a blink).
const PROGRESS_MIN_SAMPLES: u64 = 2_000_000;

/// Arguments of `hexaflex montecarlo`.
#[derive(ClapArgs)]
pub struct Args {
    /// Model file (TOML) with a `[tolerances]` table. Without one, the paper's case with the
    /// tolerances of `examples/athena.toml`.
    pub model: Option<PathBuf>,
    /// Number of samples.
    #[arg(long, short = 'n', default_value = DEFAULT_SAMPLES, value_parser = positive_count, allow_hyphen_values = true)]
    pub samples: u64,
    /// Seed of the random streams (sample i of seed S is always the same sample).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Worker threads (default: one per core). The statistics do not depend on it.
    #[arg(long, value_parser = positive_threads, allow_hyphen_values = true)]
    pub threads: Option<usize>,
    /// Percentiles to report, comma-separated, each in [0, 100].
    #[arg(long, value_delimiter = ',', default_values_t = DEFAULT_PERCENTILES, value_parser = percent, allow_hyphen_values = true)]
    pub percentiles: Vec<f64>,
    /// Write every sample to this file, CSV or NPY by its extension (.csv, .npy).
    #[arg(long, value_name = "FILE")]
    pub samples_out: Option<PathBuf>,
    /// Draw a histogram of each frequency to this figure (.svg or .png).
    #[arg(long, value_name = "FILE")]
    pub histogram: Option<PathBuf>,
    /// Refuse a run estimated to take longer than this (minutes; the estimate times one block
    /// of samples first).
    #[arg(long, default_value_t = 10.0, value_parser = crate::cmd::analyze::positive_f64, allow_hyphen_values = true)]
    pub max_minutes: f64,
    /// Print one JSON object on stdout instead of text.
    #[arg(long)]
    pub json: bool,
    /// No warnings, progress bar or timing on stderr.
    #[arg(long, short)]
    pub quiet: bool,
    /// Override tolerances.leg_stiffness_rel (relative, one standard deviation).
    #[arg(long, value_parser = non_negative, allow_hyphen_values = true)]
    pub leg_stiffness_rel: Option<f64>,
    /// Override tolerances.attachment_point_m (m, each coordinate).
    #[arg(long, value_parser = non_negative, allow_hyphen_values = true)]
    pub attachment_point_m: Option<f64>,
    /// Override tolerances.leg_length_m (m).
    #[arg(long, value_parser = non_negative, allow_hyphen_values = true)]
    pub leg_length_m: Option<f64>,
    /// Override tolerances.mass_rel (relative).
    #[arg(long, value_parser = non_negative, allow_hyphen_values = true)]
    pub mass_rel: Option<f64>,
    /// Override tolerances.inertia_rel (relative, each entry).
    #[arg(long, value_parser = non_negative, allow_hyphen_values = true)]
    pub inertia_rel: Option<f64>,
    /// Override tolerances.center_of_mass_m (m, each coordinate).
    #[arg(long, value_parser = non_negative, allow_hyphen_values = true)]
    pub center_of_mass_m: Option<f64>,
    /// Override tolerances.bending_stiffness_rel (relative, each leg's bending term).
    #[arg(long, value_parser = non_negative, allow_hyphen_values = true)]
    pub bending_stiffness_rel: Option<f64>,
    /// Override tolerances.joint_stiffness_rel (relative, each leg's flexure-joint term).
    #[arg(long, value_parser = non_negative, allow_hyphen_values = true)]
    pub joint_stiffness_rel: Option<f64>,
    /// Override tolerances.strut_mass_rel (relative, each strut's mass).
    #[arg(long, value_parser = non_negative, allow_hyphen_values = true)]
    pub strut_mass_rel: Option<f64>,
    /// Override tolerances.preload_n (N, each leg's preload).
    #[arg(long, value_parser = non_negative, allow_hyphen_values = true)]
    pub preload_n: Option<f64>,
    /// Override tolerances.distribution.
    #[arg(long, value_enum)]
    pub distribution: Option<DistributionArg>,
    /// Take the struts massless (the paper's equivalent model).
    #[arg(long)]
    pub massless_legs: bool,
}

/// `--distribution`.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum DistributionArg {
    /// Gaussian.
    Normal,
    /// Uniform on ±√3 σ.
    Uniform,
}

/// A positive whole number, also in exponent notation (`1e6`).
fn positive_count(s: &str) -> Result<u64, String> {
    let v = match s.trim().parse::<i128>() {
        Ok(v) => v,
        Err(_) => match s.trim().parse::<f64>() {
            Ok(f) if f.is_finite() && f.fract() == 0.0 && f.abs() < 1e38 => f as i128,
            _ => return Err(format!("`{s}` is not a whole number")),
        },
    };
    if v >= 1 && v <= i128::from(u64::MAX) {
        Ok(v as u64)
    } else {
        Err(format!("must be a positive whole number (got {s})"))
    }
}

/// The time of one pass over `options.samples` (s), from one block of samples timed on one
/// thread, spread over the run's threads.
fn estimate_s(mc: &MonteCarlo, options: &RunOptions) -> f64 {
    // A run of a few blocks is short on either path: not worth a pilot.
    if options.samples <= 16 * BLOCK_SAMPLES as u64 {
        return 0.0;
    }
    let pilot = RunOptions {
        samples: options.samples.min(BLOCK_SAMPLES as u64),
        threads: Some(1),
        keep_samples: false,
        keep_frequencies: false,
        ..options.clone()
    };
    let started = Instant::now();
    if mc.run(&pilot, &|_| {}, &mut |_| Ok(())).is_err() {
        return 0.0;
    }
    let per_sample = started.elapsed().as_secs_f64() / pilot.samples as f64;
    let threads = options
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    per_sample * options.samples as f64 / threads as f64
}

/// Memory a run keeps per sample and mode: one frequency (the exact percentiles need them
/// all).
const BYTES_PER_FREQUENCY: f64 = 8.0;

fn positive_threads(s: &str) -> Result<usize, String> {
    match s.trim().parse::<i64>() {
        Ok(v) if (1..=4096).contains(&v) => Ok(v as usize),
        Ok(v) => Err(format!("must be between 1 and 4096 (got {v})")),
        Err(_) => Err(format!("`{s}` is not an integer")),
    }
}

fn non_negative(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("`{s}` is not a number"))?;
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(format!("must be a finite number, zero or more (got {s})"))
    }
}

fn percent(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("`{s}` is not a number"))?;
    if (0.0..=100.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!("a percentile must lie in [0, 100] (got {s})"))
    }
}

/// Runs the subcommand.
pub fn run(args: &Args) -> Result<()> {
    let mut loaded = load(args.model.as_deref(), args.quiet)?;
    crate::cmd::analyze::analysed_model(&mut loaded, args.massless_legs);
    let mut tolerances = loaded.model.tolerances;
    let overrides = [
        args.leg_stiffness_rel,
        args.attachment_point_m,
        args.leg_length_m,
        args.mass_rel,
        args.inertia_rel,
        args.center_of_mass_m,
    ];
    let mut values = tolerances.values();
    for (v, o) in values.iter_mut().zip(overrides) {
        if let Some(o) = o {
            *v = o;
        }
    }
    let distribution = match args.distribution {
        Some(DistributionArg::Normal) => Distribution::Normal,
        Some(DistributionArg::Uniform) => Distribution::Uniform,
        None => tolerances.distribution,
    };
    let mut leg_terms = tolerances.leg_term_values();
    let leg_overrides = [
        args.bending_stiffness_rel,
        args.joint_stiffness_rel,
        args.strut_mass_rel,
        args.preload_n,
    ];
    for (v, o) in leg_terms.iter_mut().zip(leg_overrides) {
        if let Some(o) = o {
            *v = o;
        }
    }
    tolerances = Tolerances::from_values(values, distribution).with_leg_terms(leg_terms);
    if tolerances.is_zero() && !args.quiet {
        eprintln!(
            "warning: every tolerance is zero: each sample is the nominal model (set [tolerances] or --leg-stiffness-rel, ...)"
        );
    }
    if let Some(path) = &args.histogram {
        Format::of_figure_path(path).context("--histogram")?;
    }
    let mut options = RunOptions {
        samples: args.samples,
        threads: args.threads,
        percentiles: args.percentiles.clone(),
        keep_samples: args.samples_out.is_some(),
        keep_frequencies: false,
        max_table_samples: DEFAULT_MAX_TABLE_SAMPLES,
    };
    let mc = MonteCarlo::try_new(&loaded.model, tolerances, args.seed).context("montecarlo")?;
    // Beyond the table's limit the run streams (three passes, bounded memory): only the table
    // is user-sized.
    crate::budget::ensure_fits(
        &format!("--samples {}", args.samples),
        args.samples.min(options.max_table_samples as u64) as f64,
        BYTES_PER_FREQUENCY * mc.modes() as f64,
        "ask for fewer samples (the exact percentiles keep every sample's frequencies)",
    )?;
    let passes = MonteCarlo::passes(&options);
    let estimate = estimate_s(&mc, &options) * passes as f64;
    if estimate > args.max_minutes * 60.0 {
        bail!(
            "--samples {}: the run would take about {:.0} minutes{}, more than --max-minutes {}: ask for fewer samples or raise --max-minutes",
            args.samples,
            estimate / 60.0,
            if passes > 1 {
                " (three passes: beyond 2^24 samples the samples are computed again instead of kept)"
            } else {
                ""
            },
            args.max_minutes
        );
    }
    let mut samples_file = match &args.samples_out {
        Some(path) => Some(SamplesFile::create(path, args.samples, mc.modes())?),
        None => None,
    };
    let show_bar =
        !args.quiet && std::io::stderr().is_terminal() && args.samples >= PROGRESS_MIN_SAMPLES;
    let bar = if show_bar {
        let style = ProgressStyle::with_template(
            "{bar:40.cyan/blue} {human_pos}/{human_len} samples  {per_sec}  eta {eta}",
        )
        .map_err(|e| anyhow!("progress bar: {e}"))?;
        ProgressBar::new(args.samples * passes).with_style(style)
    } else {
        ProgressBar::hidden()
    };
    options.keep_samples = samples_file.is_some();
    let started = Instant::now();
    let summary = mc
        .run(
            &options,
            &|n| bar.inc(n),
            &mut |records| match &mut samples_file {
                Some(f) => f.write(records),
                None => Ok(()),
            },
        )
        .context("montecarlo")?;
    let elapsed_s = started.elapsed().as_secs_f64();
    bar.finish_and_clear();
    if let Some(f) = samples_file {
        f.commit()?;
    }
    check_finite(&summary)?;
    if let Some(path) = &args.histogram {
        histogram_figure(&loaded.model.name, &summary)?
            .save(path)
            .context("--histogram")?;
    }
    if args.json {
        let report = hexaflex::summary::montecarlo::report(&summary, &loaded.model, &mc);
        emit(None, &output::json(&report)?)?;
    } else {
        emit(None, &text(&loaded.origin(), &loaded.model.name, &summary))?;
    }
    if !args.quiet {
        eprintln!(
            "{} samples in {:.3} s: {:.3} million samples per second ({} threads, {} kernels)",
            summary.samples,
            elapsed_s,
            summary.samples as f64 / elapsed_s / 1e6,
            summary.threads,
            mc.kernels()
        );
    }
    Ok(())
}

/// The run's numbers that reach the output (the JSON object is built with `json!`, which
/// would turn a NaN into `null` silently).
fn check_finite(s: &Summary) -> Result<()> {
    #[derive(Serialize)]
    struct Checked<'a> {
        frequencies: &'a [hexaflex::uncertainty::FrequencyStatistics],
        nominal_frequencies_hz: &'a [f64],
        worst_frequencies_hz: Option<&'a [f64]>,
        worst_mode_shapes: Option<&'a [Vec<f64>]>,
    }
    Ok(crate::finite::check(&Checked {
        frequencies: &s.frequencies,
        nominal_frequencies_hz: &s.nominal_frequencies_hz,
        worst_frequencies_hz: s.worst.as_ref().map(|w| &w.result.frequencies_hz[..]),
        worst_mode_shapes: s.worst.as_ref().map(|w| &w.result.shapes[..]),
    })?)
}

/// One histogram panel per mode, from the run's histograms.
fn histogram_figure(model_name: &str, summary: &Summary) -> Result<Figure> {
    if summary.histograms.is_empty() {
        bail!("every sample failed: there is nothing to draw");
    }
    let panels: Vec<Panel> = summary
        .histograms
        .iter()
        .zip(&summary.frequencies)
        .map(|(h, f)| Panel {
            label: format!("mode {}", f.mode),
            histogram: h.clone(),
            mean: f.mean_hz,
            std: f.std_hz,
        })
        .collect();
    let subtitle = format!(
        "{} samples (seed {}), {} failed; frequency (Hz) against samples per bin",
        summary.samples, summary.seed, summary.failed_samples
    );
    histogram::figure(
        &format!("Monte Carlo frequencies: {model_name}"),
        &subtitle,
        &panels,
        3,
        "montecarlo-histogram",
    )
}

/// The text report.
fn text(origin: &str, name: &str, s: &Summary) -> String {
    let mut out = String::new();
    let t = &s.tolerances;
    let _ = writeln!(out, "Monte Carlo over manufacturing tolerances: {name}");
    let _ = writeln!(out, "  model: {origin}");
    let _ = writeln!(
        out,
        "  tolerances (one standard deviation, {}): leg stiffness {} %, attachment points {} mm, leg lengths {} mm, mass {} %, inertia {} %, centre of mass {} mm",
        match t.distribution {
            Distribution::Normal => "normal",
            Distribution::Uniform => "uniform",
        },
        100.0 * t.leg_stiffness_rel,
        1e3 * t.attachment_point_m,
        1e3 * t.leg_length_m,
        100.0 * t.mass_rel,
        100.0 * t.inertia_rel,
        1e3 * t.center_of_mass_m
    );
    let _ = writeln!(
        out,
        "  samples {}, seed {}, threads {}; failed {}",
        s.samples, s.seed, s.threads, s.failed_samples
    );
    if s.failed_samples > 0 {
        let kinds: Vec<String> = FAILURE_KINDS
            .iter()
            .zip(s.failures_by_kind)
            .filter(|(_, n)| *n > 0)
            .map(|(k, n)| format!("{k} {n}"))
            .collect();
        let _ = writeln!(out, "  failed by kind: {}", kinds.join(", "));
    }
    if let Some(f) = &s.first_failure {
        let _ = writeln!(out, "  first failed sample: #{}: {}", f.index, f.result);
    }
    out.push('\n');
    if s.frequencies.is_empty() {
        let _ = writeln!(out, "No valid sample: no statistics.");
        return out;
    }
    let _ = write!(
        out,
        "  mode  nominal Hz     mean Hz      std Hz      min Hz      max Hz"
    );
    for &(p, _) in &s.frequencies[0].percentiles {
        let _ = write!(out, "{:>12}", format!("p{p} Hz"));
    }
    out.push('\n');
    for f in &s.frequencies {
        let _ = write!(
            out,
            "  {:>4}{:>12.4}{:>12.4}{:>12.4}{:>12.4}{:>12.4}",
            f.mode,
            s.nominal_frequencies_hz[f.mode - 1],
            f.mean_hz,
            f.std_hz,
            f.min_hz,
            f.max_hz
        );
        for &(_, v) in &f.percentiles {
            let _ = write!(out, "{v:>12.4}");
        }
        out.push('\n');
    }
    if let Some(w) = &s.worst {
        let p = &w.parameters;
        let _ = writeln!(out, "\nWorst sample (lowest first frequency): #{}", w.index);
        let fmt = |v: &[f64]| {
            v.iter()
                .map(|x| format!("{x:.6e}"))
                .collect::<Vec<_>>()
                .join(" ")
        };
        let _ = writeln!(
            out,
            "  frequencies Hz        {}",
            fmt(&w.result.frequencies_hz)
        );
        let _ = writeln!(
            out,
            "  leg stiffness N/m     {}",
            fmt(&p.leg_stiffness_n_per_m)
        );
        let _ = writeln!(out, "  leg lengths m         {}", fmt(&p.leg_lengths_m));
        let _ = writeln!(out, "  mass kg               {:.6e}", p.mass_kg);
        let _ = writeln!(
            out,
            "  inertia kg m^2        {} (xx yy zz xy xz yz)",
            fmt(&p.inertia_kg_m2)
        );
        let _ = writeln!(out, "  centre of mass m      {}", fmt(&p.center_of_mass_m));
        let shape = &w.result.shapes[0];
        let dofs: Vec<String> = s
            .dofs
            .iter()
            .zip(shape)
            .map(|(n, v)| format!("{n} {v:.4e}"))
            .collect();
        let _ = writeln!(out, "  mode 1 shape          {}", dofs.join(", "));
        let _ = writeln!(
            out,
            "  (attachment points: --json or --samples-out give every coordinate)"
        );
    }
    out
}
