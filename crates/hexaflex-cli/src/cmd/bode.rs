//! `hexaflex bode`: the frequency response from one input wrench component to one output DOF,
//! for the equivalent model and for the linearised multibody model at each leg-mass ratio.

use std::fmt::Write;
use std::path::PathBuf;

use anyhow::{Context, Result, anyhow, bail};
use clap::Args as ClapArgs;
use hexaflex::freqresp::{
    FreqRespError, FrequencyResponse, avoiding_poles, log_grid, transfer_dofs, with_modal_damping,
};
use hexaflex::multibody::strut::with_leg_mass_ratio;
use hexaflex::multibody::{Hexapod, MultibodyError, linearize};
use hexaflex::system::LinearSystem;
use hexaflex::validation::{DEFAULT_LEG_MASS_RATIOS, strut_mass_ratios};
use serde::Serialize;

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

/// The JSON shape of `bode --json`; also what `hexaflex plot bode` draws.
#[derive(Serialize)]
pub struct Report {
    /// The input's name.
    pub input: String,
    /// The output's name.
    pub output: String,
    /// The grid (Hz), undamped poles stepped around.
    pub frequencies_hz: Vec<f64>,
    /// The equivalent model's curve first, then the multibody models'.
    pub curves: Vec<Curve>,
    /// Why curves are missing: the multibody curves of a model the multibody model cannot
    /// carry are left out and this says why (the equivalent model's curve is always drawn).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}

/// One model's frequency response on the grid.
#[derive(Serialize)]
pub struct Curve {
    /// The model (`equivalent model`, `multibody (leg mass ratio 0.01)`).
    pub label: String,
    /// Each strut's mass over the platform's (`None` for the equivalent model).
    pub leg_mass_ratio: Option<f64>,
    /// `|H|` (SI output per input).
    pub magnitude: Vec<f64>,
    /// `20 log10 |H|`.
    pub magnitude_db: Vec<f64>,
    /// `arg H` (deg).
    pub phase_deg: Vec<f64>,
}

/// What to compute: the transfer from `input` to `output` of the equivalent model and of the
/// linearised multibody model at each leg-mass ratio, on a log grid.
pub struct Request<'a> {
    /// A wrench component on the platform (`fx` ... `tz`) or a free base (`base_fx` ...).
    pub input: &'a str,
    /// An output DOF (`x` ... `rz`, `base_x` ...).
    pub output: &'a str,
    /// The leg-mass ratios.
    pub leg_mass_ratios: &'a [f64],
    /// Lowest frequency (Hz).
    pub from_hz: f64,
    /// Highest frequency (Hz).
    pub to_hz: f64,
    /// Log-grid points.
    pub points: usize,
    /// Modal damping added to every mode of every curve (`None`: the model's own).
    pub damping_ratio: Option<f64>,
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

/// The frequency responses of `request` (the one implementation behind `hexaflex bode` and the
/// Bode figures).
pub fn compute(model: &hexaflex::Model, request: &Request<'_>) -> Result<Report> {
    let equivalent = LinearSystem::of_model(model);
    let (input, output) =
        transfer_dofs(&equivalent, request.input, request.output).map_err(|e| match e {
            FreqRespError::UnknownInput { .. } => anyhow!("--input: {e}"),
            _ => anyhow!("--output: {e}"),
        })?;
    let grid = log_grid(request.from_hz, request.to_hz, request.points)
        .context("--from-hz/--to-hz/--points")?;
    // The curves' systems: the equivalent model, the model's own struts when they weigh
    // something, then each ratio.
    let mut systems: Vec<(String, Option<f64>, LinearSystem)> =
        vec![("equivalent model".into(), None, equivalent.clone())];
    // Each ratio is checked first, so that a bad --leg-mass-ratio is refused on any model.
    let massive = request
        .leg_mass_ratios
        .iter()
        .map(|&r| with_leg_mass_ratio(model, r).map(|m| (r, m)))
        .collect::<Result<Vec<_>, _>>()
        .context("--leg-mass-ratio")?;
    let mut notes = Vec::new();
    match Hexapod::try_new(model) {
        // The multibody curves where the multibody model applies; the equivalent one always.
        Err(e @ MultibodyError::Unsupported(_)) => {
            notes.push(format!("multibody curves not drawn: {e}"));
        }
        Err(e) => return Err(e).context("multibody model"),
        Ok(hexapod) => {
            let own = strut_mass_ratios(model);
            if own.iter().any(|&r| r > 0.0) {
                let lin = linearize(&hexapod).context("linearisation")?;
                let mean = own.iter().sum::<f64>() / own.len() as f64;
                systems.push((
                    "multibody (model-file struts)".into(),
                    Some(mean),
                    lin.system().clone(),
                ));
            }
            for (r, massive) in &massive {
                let hexapod = Hexapod::try_new(massive).context("multibody model")?;
                let lin = linearize(&hexapod).context("linearisation")?;
                systems.push((
                    format!("multibody (leg mass ratio {r})"),
                    Some(*r),
                    lin.system().clone(),
                ));
            }
        }
    }
    if let Some(z) = request.damping_ratio {
        for s in &mut systems {
            s.2 = with_modal_damping(&s.2, z).context("--damping-ratio")?;
        }
    }
    let mut poles = Vec::new();
    for (label, _, s) in &systems {
        if s.is_undamped() {
            let f = s.modes().with_context(|| format!("{label}: modes"))?;
            poles.extend(f.frequencies_hz().iter().copied());
        }
    }
    let frequencies_hz = avoiding_poles(&grid, &poles);
    let mut curves = Vec::new();
    for (label, ratio, s) in &systems {
        let h = FrequencyResponse::try_new(s, input, output, &frequencies_hz)
            .with_context(|| label.clone())?;
        curves.push(Curve {
            label: label.clone(),
            leg_mass_ratio: *ratio,
            magnitude: h.magnitude(),
            magnitude_db: h.magnitude_db(),
            phase_deg: h.phase_deg(),
        });
    }
    Ok(Report {
        input: request.input.to_string(),
        output: request.output.to_string(),
        frequencies_hz,
        curves,
        notes,
    })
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

/// The unit of `|H|` for this input and output.
pub fn unit(input: &str, output: &str) -> &'static str {
    let torque = input.trim_start_matches("base_").starts_with('t');
    let rotation = output.trim_start_matches("base_").starts_with('r');
    match (rotation, torque) {
        (false, false) => "m/N",
        (true, false) => "rad/N",
        (false, true) => "m/(N m)",
        (true, true) => "rad/(N m)",
    }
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
