//! `hexaflex bode`: the frequency response from one input wrench component to one output DOF,
//! for the equivalent model and for the linearised multibody model at each leg-mass ratio.

use std::fmt::Write;
use std::path::PathBuf;

use anyhow::{Result, bail};
use clap::Args as ClapArgs;
use hexaflex::validation::DEFAULT_LEG_MASS_RATIOS;

use crate::bode::{Report, Request, compute, unit};
use crate::load::load;
use crate::output::emit;

/// Arguments of `hexaflex bode`.
#[derive(ClapArgs)]
pub struct Args {
    /// Model file (TOML). Without one, the paper's built-in case study.
    pub model: Option<PathBuf>,
    /// Input: a wrench component on the platform at the reference point (fx, fy, fz, tx, ty,
    /// tz), or on a free base (base_fx, ...).
    #[arg(long, default_value = "fx")]
    pub input: String,
    /// Output DOF: x, y, z, rx, ry, rz (or base_x, ... for a free base).
    #[arg(long, default_value = "x")]
    pub output: String,
    /// Leg-mass ratios (each strut's mass over the platform's, in (0, 1]), comma-separated.
    #[arg(long, value_delimiter = ',', default_values_t = DEFAULT_LEG_MASS_RATIOS, allow_negative_numbers = true)]
    pub leg_mass_ratio: Vec<f64>,
    /// Lowest frequency (Hz).
    #[arg(long, default_value_t = 10.0, allow_negative_numbers = true)]
    pub from_hz: f64,
    /// Highest frequency (Hz).
    #[arg(long, default_value_t = 1000.0, allow_negative_numbers = true)]
    pub to_hz: f64,
    /// Grid points, logarithmically spaced.
    #[arg(long, default_value_t = 400)]
    pub points: usize,
    /// Add this modal damping ratio to every mode of every curve (default: the model's own
    /// damping; an undamped model's poles are stepped around, never hit).
    #[arg(long, allow_negative_numbers = true)]
    pub damping_ratio: Option<f64>,
    /// Print one JSON object on stdout instead of text.
    #[arg(long)]
    pub json: bool,
    /// Print CSV on stdout instead of text.
    #[arg(long, conflicts_with = "json")]
    pub csv: bool,
    /// Print no warnings.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Runs the subcommand.
pub fn run(args: &Args) -> Result<()> {
    let loaded = load(args.model.as_deref(), args.quiet)?;
    let model = &loaded.model;
    // Each point of each curve keeps a frequency, a magnitude and a phase, and a line of text.
    crate::budget::ensure_fits(
        &format!("--points {}", args.points),
        args.points as f64 * (1 + args.leg_mass_ratio.len()) as f64,
        256.0,
        "ask for fewer points",
    )?;
    let report = compute(
        model,
        &Request {
            input: &args.input,
            output: &args.output,
            leg_mass_ratios: &args.leg_mass_ratio,
            from_hz: args.from_hz,
            to_hz: args.to_hz,
            points: args.points,
            damping_ratio: args.damping_ratio,
        },
    )?;
    crate::finite::check(&report)?;
    let out = if args.json {
        crate::output::json(&report)?
    } else if args.csv {
        csv(&report)
    } else {
        text(&loaded.origin(), model, &report)?
    };
    emit(None, &out)
}

/// A CSV field, quoted when it holds a comma or a quote.
fn field(s: &str) -> String {
    if s.contains([',', '"']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn csv(r: &Report) -> String {
    let mut out = String::from("frequency_hz");
    for c in &r.curves {
        for q in ["magnitude", "magnitude_db", "phase_deg"] {
            out.push(',');
            out.push_str(&field(&format!("{}: {q}", c.label)));
        }
    }
    out.push('\n');
    for (k, f) in r.frequencies_hz.iter().enumerate() {
        let _ = write!(out, "{f:.9e}");
        for c in &r.curves {
            let _ = write!(
                out,
                ",{:.9e},{:.6},{:.6}",
                c.magnitude[k], c.magnitude_db[k], c.phase_deg[k]
            );
        }
        out.push('\n');
    }
    out
}

fn text(origin: &str, model: &hexaflex::Model, r: &Report) -> Result<String> {
    let mut out = String::new();
    writeln!(out, "{}", model.name)?;
    writeln!(out, "  model: {origin}")?;
    writeln!(
        out,
        "\nFrequency response {} -> {} ({} curves; |H| in dB re 1 {}, phase in deg)",
        r.input,
        r.output,
        r.curves.len(),
        unit(&r.input, &r.output)
    )?;
    for (i, c) in r.curves.iter().enumerate() {
        writeln!(out, "  [{}] {}", i + 1, c.label)?;
    }
    for n in &r.notes {
        writeln!(out, "  note: {n}")?;
    }
    if r.frequencies_hz.is_empty() {
        bail!("empty grid");
    }
    write!(out, "\n  {:>12}", "f Hz")?;
    for i in 0..r.curves.len() {
        write!(out, "  {:>9} {:>8}", format!("[{}] dB", i + 1), "phase")?;
    }
    out.push('\n');
    for (k, f) in r.frequencies_hz.iter().enumerate() {
        write!(out, "  {f:>12.4}")?;
        for c in &r.curves {
            write!(out, "  {:>9.2} {:>8.1}", c.magnitude_db[k], c.phase_deg[k])?;
        }
        out.push('\n');
    }
    Ok(out)
}
