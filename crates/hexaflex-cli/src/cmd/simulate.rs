//! `hexaflex simulate`: the simulators as a tool of their own. The linear equivalent model
//! (`M q̈ + C q̇ + K q = f(t)`, any of the integrators of [`hexaflex::sim`]) or, with
//! `--nonlinear`, the multibody hexapod ([`hexaflex::multibody`], RKMK4) under an impulse, a
//! step, a half-sine pulse, a linear sine sweep or a CSV load history, from rest or from an
//! initial displacement.
//!
//! # Output
//!
//! One row per kept sample, columns (SI units):
//!
//! ```text
//! time_s, <dof>..., <dof>_rate..., leg1_length_m..leg6_length_m, leg1_force_n..leg6_force_n
//! ```
//!
//! The DOFs are the model's (`x, y, z, rx, ry, rz`, then `base_*` on a free base, then the
//! appendages' modal coordinates). Linear model: `q` and `q̇`, leg lengths and axial forces to
//! first order ([`hexaflex::sim::legs`]). Nonlinear model: each free body's configuration
//! `[x - o; log R]` and its world twist `ν = [v; ω]` (`ω` equals `d/dt log R` to first order
//! only), the exact leg lengths and forces `T + k (L - L_eq) + c L̇`. The loads are wrenches at
//! the reference point in `{P}` axes, which for the nonlinear model are the world axes: a load
//! keeps its direction as the platform turns.
//!
//! `--out FILE.csv` or `FILE.npy` writes the table atomically (`.npy`: a `float64` matrix, the
//! column names in the JSON summary); without `--out` the CSV goes to stdout. `--json` prints a
//! summary instead (`steps`, `step_s`, `wall_s`: the integration alone, from the first step to
//! the last, set-up and output excluded).
//!
//! # Defaults (why)
//!
//! * Step: 100 steps per period of the highest mode for the linear model (the paper's), 200 for
//!   the nonlinear one (its energy drift, [`hexaflex::multibody::simulation`]); the periods are
//!   the equivalent model's, which are the multibody model's small-motion ones.
//! * Duration: 20 periods of the slowest flexible mode (the verification's span).
//! * Amplitude: the paper's Table A2 impulse, 0.01 N s (N m s for a torque), for an impulse; 1 N
//!   (N m) for the other excitations.
//! * Half-sine: half a period of the highest mode, short enough to ring every mode. Sweep: from
//!   half the lowest flexible frequency to twice the highest, over the whole duration.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, anyhow, bail};
use clap::Args as ClapArgs;
use hexaflex::LinearSystem;
use hexaflex::model::Base;
use hexaflex::multibody::Hexapod;
use hexaflex::multibody::body::Speeds;
use hexaflex::multibody::simulation::{
    DEFAULT_STEPS_PER_PERIOD as NONLINEAR_STEPS_PER_PERIOD, SimulationOptions, simulate_with,
};
use hexaflex::response::TABLE_A2_IMPULSE;
use hexaflex::sim::excitation::History;
use hexaflex::sim::legs::{LegMaps, relative_twist};
use hexaflex::sim::linear::{fit_load, run_with};
use hexaflex::sim::{
    DEFAULT_PERIODS, DEFAULT_STEPS_PER_PERIOD, Duration, Excitation, Integrator, SimSettings,
    StepSize, resolve,
};
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use crate::load::{Loaded, load};
use crate::output::{emit, write_atomically};

/// Runs of at least this many steps show a progress bar (on a terminal, without `--quiet`):
/// below it a run takes well under a second.
const PROGRESS_FROM_STEPS: u64 = 200_000;

/// Arguments of `hexaflex simulate`.
#[derive(ClapArgs)]
pub struct Args {
    /// Model file (TOML). Without one, the paper's built-in case study.
    pub model: Option<PathBuf>,
    /// Simulate the nonlinear multibody hexapod (RKMK4) instead of the linear equivalent model.
    #[arg(long)]
    pub nonlinear: bool,
    /// The loaded DOF: fx, fy, fz, tx, ty, tz (or base_fx, ... on a free base) [default: fx].
    #[arg(long, value_name = "NAME")]
    pub input: Option<String>,
    /// The load history: impulse, step, half-sine, sweep, or csv:FILE (time,fx,...,tz per line).
    #[arg(long, value_name = "KIND", default_value = "impulse")]
    pub excitation: String,
    /// Impulse (N s, N m s) or peak load (N, N m) [default: 0.01 for an impulse, else 1].
    #[arg(long, allow_hyphen_values = true)]
    pub amplitude: Option<f64>,
    /// Length of the half-sine pulse in seconds [default: half a period of the highest mode].
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub pulse_duration: Option<f64>,
    /// Sweep start frequency [default: half the lowest flexible frequency].
    #[arg(long, value_name = "HZ", allow_hyphen_values = true)]
    pub sweep_from_hz: Option<f64>,
    /// Sweep end frequency [default: twice the highest frequency].
    #[arg(long, value_name = "HZ", allow_hyphen_values = true)]
    pub sweep_to_hz: Option<f64>,
    /// Initial displacement, DOF=VALUE pairs (m, rad), comma-separated: x=1e-6,rz=2e-5.
    #[arg(long, value_name = "DOF=VALUE,...")]
    pub initial: Option<String>,
    /// Integration step in seconds (instead of --steps-per-period).
    #[arg(
        long,
        value_name = "SECONDS",
        conflicts_with = "steps_per_period",
        allow_hyphen_values = true
    )]
    pub dt: Option<f64>,
    /// Steps per period of the highest mode [default: 100, or 200 with --nonlinear].
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub steps_per_period: Option<f64>,
    /// Simulated span in seconds [default: 20 periods of the slowest flexible mode].
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub duration: Option<f64>,
    /// Integration method: rk4, exact or newmark (--nonlinear: rk4 only, as RKMK4) [default: rk4].
    #[arg(long)]
    pub integrator: Option<Integrator>,
    /// Keep every N-th step in the output.
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub sample_every: usize,
    /// Write the time series to FILE (.csv or .npy) instead of CSV on stdout.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Print a JSON summary on stdout (steps, step_s, wall_s, ...) instead of the CSV.
    #[arg(long)]
    pub json: bool,
    /// Print no warnings and no progress bar.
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

/// The output format of `--out`.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Format {
    Csv,
    Npy,
}

fn out_format(path: &Path) -> Result<Format> {
    match path.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("csv") => Ok(Format::Csv),
        Some(e) if e.eq_ignore_ascii_case("npy") => Ok(Format::Npy),
        _ => bail!(
            "--out {}: the file must end in .csv or .npy",
            path.display()
        ),
    }
}

/// The excitation kind named by `--excitation`, before the model is known.
enum Kind {
    Impulse,
    Step,
    HalfSine,
    Sweep,
    Csv(PathBuf),
}

impl Kind {
    fn parse(text: &str) -> Result<Self> {
        Ok(match text {
            "impulse" => Kind::Impulse,
            "step" => Kind::Step,
            "half-sine" => Kind::HalfSine,
            "sweep" => Kind::Sweep,
            _ => match text.strip_prefix("csv:") {
                Some(path) if !path.is_empty() => Kind::Csv(PathBuf::from(path)),
                _ => bail!(
                    "--excitation: unknown excitation `{text}` (expected impulse, step, half-sine, sweep or csv:FILE)"
                ),
            },
        })
    }

    fn name(&self) -> &'static str {
        match self {
            Kind::Impulse => "impulse",
            Kind::Step => "step",
            Kind::HalfSine => "half-sine",
            Kind::Sweep => "sweep",
            Kind::Csv(_) => "csv",
        }
    }
}

/// The excitation's description in the summary.
#[derive(Serialize)]
struct ExcitationJson {
    kind: &'static str,
    /// The loaded DOF (absent for a CSV history).
    #[serde(skip_serializing_if = "Option::is_none")]
    input: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    amplitude: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pulse_duration_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    sweep_from_hz: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    sweep_to_hz: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    file: Option<String>,
}

/// The JSON summary of `simulate --json`.
#[derive(Serialize)]
struct Summary {
    name: String,
    source: String,
    model: &'static str,
    base: &'static str,
    integrator: &'static str,
    excitation: ExcitationJson,
    dofs: Vec<String>,
    columns: Vec<String>,
    steps: u64,
    step_s: f64,
    duration_s: f64,
    sample_every: usize,
    samples: usize,
    /// Seconds of integration (module doc).
    wall_s: f64,
    /// `wall_s / steps`, in microseconds.
    us_per_step: f64,
    /// The largest absolute value of each column over the run (time excluded), by name.
    peaks: Vec<Peak>,
    /// Nonlinear model: the largest relative departure of the energy balance.
    #[serde(skip_serializing_if = "Option::is_none")]
    energy_relative_drift: Option<f64>,
    /// Whether the leg forces carry all of the model's damping (no modal damping ratios or loss
    /// factors).
    leg_forces_include_all_damping: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    out: Option<String>,
}

#[derive(Serialize)]
struct Peak {
    column: String,
    max_abs: f64,
}

/// The simulated table: column names and rows.
struct Table {
    columns: Vec<String>,
    /// Row-major, `columns.len()` values per row.
    values: Vec<f64>,
}

impl Table {
    fn new(dofs: &[String]) -> Self {
        let mut columns = vec!["time_s".to_string()];
        columns.extend(dofs.iter().cloned());
        columns.extend(dofs.iter().map(|d| format!("{d}_rate")));
        columns.extend((1..=6).map(|i| format!("leg{i}_length_m")));
        columns.extend((1..=6).map(|i| format!("leg{i}_force_n")));
        Self {
            columns,
            values: Vec::new(),
        }
    }

    fn rows(&self) -> usize {
        self.values.len() / self.columns.len()
    }

    fn push(&mut self, t: f64, q: &[f64], v: &[f64], lengths: &[f64; 6], forces: &[f64; 6]) {
        self.values.push(t);
        self.values.extend_from_slice(q);
        self.values.extend_from_slice(v);
        self.values.extend_from_slice(lengths);
        self.values.extend_from_slice(forces);
    }

    fn csv(&self) -> String {
        let mut out = self.columns.join(",");
        out.push('\n');
        for row in self.values.chunks(self.columns.len()) {
            for (c, x) in row.iter().enumerate() {
                if c > 0 {
                    out.push(',');
                }
                let _ = write!(out, "{x:e}");
            }
            out.push('\n');
        }
        out
    }

    fn npy(&self) -> Vec<u8> {
        crate::npy::matrix(&DMatrix::from_row_slice(
            self.rows(),
            self.columns.len(),
            &self.values,
        ))
    }

    fn peaks(&self) -> Vec<Peak> {
        let width = self.columns.len();
        (1..width)
            .map(|c| Peak {
                column: self.columns[c].clone(),
                max_abs: self
                    .values
                    .iter()
                    .skip(c)
                    .step_by(width)
                    .fold(0.0_f64, |m, x| m.max(x.abs())),
            })
            .collect()
    }
}

/// A progress bar over the steps on stderr: only for long runs, on a terminal, without
/// `--quiet`.
fn progress_bar(quiet: bool, steps: u64) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if quiet || steps < PROGRESS_FROM_STEPS || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(steps);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "simulate [{elapsed_precise}] [{bar:30}] {pos}/{len} steps (eta {eta})",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    bar
}

/// Times the integration: started by the run's first progress call, stopped by its last.
struct Clock {
    bar: indicatif::ProgressBar,
    start: Option<Instant>,
    wall_s: f64,
}

impl Clock {
    fn tick(&mut self, done: u64, total: u64) {
        if done == 0 {
            self.start = Some(Instant::now());
        }
        self.bar.set_position(done);
        if done == total
            && let Some(s) = self.start
        {
            self.wall_s = s.elapsed().as_secs_f64();
        }
    }
}

/// `--initial`: a displacement with one entry per DOF.
fn initial_displacement(text: &str, dofs: &[String]) -> Result<DVector<f64>> {
    let mut q = DVector::zeros(dofs.len());
    for pair in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (name, value) = pair
            .split_once('=')
            .ok_or_else(|| anyhow!("--initial: `{pair}` is not DOF=VALUE"))?;
        let (name, value) = (name.trim(), value.trim());
        let i = dofs.iter().position(|d| d == name).ok_or_else(|| {
            anyhow!(
                "--initial: unknown DOF `{name}` (expected one of {})",
                dofs.join(", ")
            )
        })?;
        let v: f64 = value
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite())
            .ok_or_else(|| anyhow!("--initial: {name} = `{value}` is not a finite number"))?;
        q[i] = v;
    }
    Ok(q)
}

/// Runs the subcommand.
pub fn run(args: &Args) -> Result<()> {
    // Every option is checked before anything runs or is read.
    let kind = Kind::parse(&args.excitation)?;
    let format = args.out.as_deref().map(out_format).transpose()?;
    if let Some(out) = &args.out {
        crate::output::check_target(out).with_context(|| format!("--out {}", out.display()))?;
    }
    if args.sample_every == 0 {
        bail!("--sample-every: must be at least 1");
    }
    let step = match (args.dt, args.steps_per_period) {
        (Some(dt), _) => StepSize::Seconds(positive("--dt", dt)?),
        (None, Some(n)) => StepSize::PerPeriod(positive("--steps-per-period", n)?),
        (None, None) => StepSize::PerPeriod(if args.nonlinear {
            NONLINEAR_STEPS_PER_PERIOD as f64
        } else {
            DEFAULT_STEPS_PER_PERIOD
        }),
    };
    let duration = match args.duration {
        Some(t) => Duration::Seconds(positive("--duration", t)?),
        None => Duration::SlowestPeriods(DEFAULT_PERIODS),
    };
    let integrator = args.integrator.unwrap_or(Integrator::Rk4);
    if args.nonlinear && integrator != Integrator::Rk4 {
        bail!(
            "--integrator {integrator}: the nonlinear model is integrated by RK4 on the Lie group (RKMK4) only: use --integrator rk4 or leave it out"
        );
    }
    if let Some(a) = args.amplitude
        && !a.is_finite()
    {
        bail!("--amplitude: must be a finite number (got {a})");
    }
    let only = |given: bool, option: &str, kinds: &str| -> Result<()> {
        if given {
            bail!(
                "{option} applies to --excitation {kinds} only (got --excitation {})",
                args.excitation
            );
        }
        Ok(())
    };
    only(
        args.pulse_duration.is_some() && !matches!(kind, Kind::HalfSine),
        "--pulse-duration",
        "half-sine",
    )?;
    only(
        (args.sweep_from_hz.is_some() || args.sweep_to_hz.is_some())
            && !matches!(kind, Kind::Sweep),
        "--sweep-from-hz/--sweep-to-hz",
        "sweep",
    )?;
    if matches!(kind, Kind::Csv(_)) && args.amplitude.is_some() {
        bail!("--amplitude does not apply to --excitation csv:FILE: the file gives the loads");
    }
    let pulse_duration = args
        .pulse_duration
        .map(|t| positive("--pulse-duration", t))
        .transpose()?;
    let sweep_from = args
        .sweep_from_hz
        .map(|f| positive("--sweep-from-hz", f))
        .transpose()?;
    let sweep_to = args
        .sweep_to_hz
        .map(|f| positive("--sweep-to-hz", f))
        .transpose()?;
    let history = match &kind {
        Kind::Csv(path) => {
            let text = crate::load::read_text(path, "load history")?;
            Some(History::from_csv_str(&text).map_err(|e| anyhow!("{}: {e}", path.display()))?)
        }
        _ => None,
    };

    let loaded = load(args.model.as_deref(), args.quiet)?;
    let system = LinearSystem::of_model(&loaded.model);
    let n = system.len();
    let hexapod = if args.nonlinear {
        Some(Hexapod::try_new(&loaded.model).context("--nonlinear")?)
    } else {
        None
    };
    let settings = SimSettings {
        integrator,
        step,
        duration,
        output_every: args.sample_every,
    };
    let resolved = resolve(&system, &settings)?;
    // The kept samples: the table (8 bytes a value), its CSV text (at most 25 bytes a value) and
    // the linear run's own record of `q` and `q̇`, all held at once.
    let width = (1 + 2 * n + 12) as f64;
    crate::budget::ensure_fits(
        &format!("{} steps kept every {}", resolved.steps, args.sample_every),
        (resolved.steps / args.sample_every as u64 + 1) as f64,
        width * 33.0 + (1 + 2 * n) as f64 * 8.0,
        "use a larger --sample-every, a shorter --duration or a longer step",
    )?;
    let initial = args
        .initial
        .as_deref()
        .map(|t| initial_displacement(t, system.dofs()))
        .transpose()?;

    // The excitation.
    let input = if history.is_some() {
        if args.input.is_some() {
            bail!("--input does not apply to --excitation csv:FILE: the file gives every load");
        }
        None
    } else {
        let name = args.input.as_deref().unwrap_or("fx");
        let i = system
            .input_index(name)
            .map_err(|e| anyhow!("--input: {e}"))?;
        Some(i)
    };
    let amplitude = match kind {
        Kind::Csv(_) => None,
        Kind::Impulse => Some(args.amplitude.unwrap_or(TABLE_A2_IMPULSE)),
        _ => Some(args.amplitude.unwrap_or(1.0)),
    };
    let load_vector = || {
        let mut load = DVector::zeros(n);
        if let (Some(i), Some(a)) = (input, amplitude) {
            load[i] = a;
        }
        load
    };
    let mut description = ExcitationJson {
        kind: kind.name(),
        input: input.map(|i| system.input_name(i)),
        amplitude,
        pulse_duration_s: None,
        sweep_from_hz: None,
        sweep_to_hz: None,
        file: None,
    };
    let excitation = match &kind {
        Kind::Impulse => Excitation::Impulse {
            load: load_vector(),
        },
        Kind::Step => Excitation::Step {
            load: load_vector(),
        },
        Kind::HalfSine => {
            let t = pulse_duration.unwrap_or(0.5 / resolved.highest_frequency_hz);
            description.pulse_duration_s = Some(t);
            Excitation::HalfSine {
                load: load_vector(),
                duration_s: t,
            }
        }
        Kind::Sweep => {
            let from = sweep_from.unwrap_or(0.5 * resolved.lowest_frequency_hz);
            let to = sweep_to.unwrap_or(2.0 * resolved.highest_frequency_hz);
            if !(from.is_finite() && to.is_finite()) {
                bail!(
                    "--excitation sweep: the model has no flexible mode to choose the sweep's frequencies by: give --sweep-from-hz and --sweep-to-hz"
                );
            }
            description.sweep_from_hz = Some(from);
            description.sweep_to_hz = Some(to);
            Excitation::Sweep {
                load: load_vector(),
                start_hz: from,
                end_hz: to,
                duration_s: resolved.duration_s,
            }
        }
        Kind::Csv(path) => {
            description.file = Some(path.display().to_string());
            let h = history.clone().context("the history was read above")?;
            fit_load(n, &DVector::zeros(h.columns()))
                .map_err(|e| anyhow!("{}: {e}", path.display()))?;
            Excitation::History(h)
        }
    };

    let legs = LegMaps::of_model(&loaded.model);
    let free_base = matches!(loaded.model.base, Base::Free(_));
    let mut table = Table::new(system.dofs());
    let mut clock = Clock {
        bar: progress_bar(args.quiet, resolved.steps),
        start: None,
        wall_s: 0.0,
    };
    let mut energy_relative_drift = None;
    let step_options = || {
        format!(
            "--integrator {integrator}, step {:.4e} s, {} steps",
            resolved.step_s, resolved.steps
        )
    };
    match &hexapod {
        None => {
            let series = run_with(
                &system,
                &excitation,
                integrator,
                (resolved.step_s, resolved.steps, args.sample_every),
                initial.as_ref(),
                &mut |done, total| clock.tick(done, total),
            )
            .with_context(step_options)?;
            let mut q = vec![0.0; n];
            let mut v = vec![0.0; n];
            for (k, &t) in series.times_s.iter().enumerate() {
                for i in 0..n {
                    q[i] = series.displacements[i][k];
                    v[i] = series.velocities[i][k];
                }
                let x = relative_twist(|i| q[i], free_base);
                let x_rate = relative_twist(|i| v[i], free_base);
                table.push(t, &q, &v, &legs.lengths_m(&x), &legs.forces_n(&x, &x_rate));
            }
        }
        Some(hexapod) => {
            let m = hexapod.speeds_len();
            let mut q0 = Speeds::zeros();
            if let Some(q) = &initial {
                q0.rows_mut(0, m).copy_from(&q.rows(0, m));
            }
            let mut state = hexapod.state_at(&q0, &Speeds::zeros());
            let padded = |f: DVector<f64>| -> Speeds {
                let f = fit_load(m, &f).unwrap_or_else(|_| DVector::zeros(m));
                let mut out = Speeds::zeros();
                out.rows_mut(0, m).copy_from(&f);
                out
            };
            if let Some(p) = excitation.impulse() {
                let a = hexapod
                    .assemble(&state)
                    .context("--nonlinear: the initial pose")?;
                state.speeds = hexapod
                    .solve(&a.mass, &padded(p.clone()))
                    .context("--nonlinear: the initial pose")?;
            }
            let force = |t: f64| padded(excitation.force(t));
            let load: Option<&dyn Fn(f64) -> Speeds> = (!excitation.is_free()).then_some(&force);
            let options = SimulationOptions {
                step_s: resolved.step_s,
                duration_s: resolved.duration_s,
                sample_every: args.sample_every,
            };
            let run = simulate_with(
                hexapod,
                &state,
                load,
                &options,
                &mut |s, a| {
                    let q = hexapod.coordinates(s);
                    table.push(
                        s.time_s,
                        &q.as_slice()[..m],
                        &s.speeds.as_slice()[..m],
                        &a.lengths_m,
                        &hexapod.leg_forces_n(a),
                    );
                },
                &mut |done, total| clock.tick(done as u64, total as u64),
            )
            .with_context(step_options)?;
            energy_relative_drift = Some(run.energy_relative_drift);
        }
    }
    clock.bar.finish_and_clear();

    let summary = Summary {
        name: loaded.model.name.clone(),
        source: loaded.origin(),
        model: if args.nonlinear {
            "nonlinear multibody"
        } else {
            "linear equivalent"
        },
        base: if free_base { "free" } else { "fixed" },
        integrator: if args.nonlinear {
            "rkmk4"
        } else {
            integrator.name()
        },
        excitation: description,
        dofs: system.dofs().to_vec(),
        columns: table.columns.clone(),
        steps: resolved.steps,
        step_s: resolved.step_s,
        duration_s: resolved.duration_s,
        sample_every: args.sample_every,
        samples: table.rows(),
        wall_s: clock.wall_s,
        us_per_step: 1e6 * clock.wall_s / resolved.steps as f64,
        peaks: table.peaks(),
        energy_relative_drift,
        leg_forces_include_all_damping: legs.damping_is_complete(),
        out: args.out.as_ref().map(|p| p.display().to_string()),
    };
    crate::finite::check(&table.values).context("the simulated response is not finite")?;
    match (&args.out, format) {
        (Some(path), Some(Format::Csv)) => write_atomically(path, table.csv().as_bytes())?,
        (Some(path), Some(Format::Npy)) => write_atomically(path, &table.npy())?,
        _ => {}
    }
    if args.json {
        emit(None, &crate::output::json(&summary)?)?;
    } else if args.out.is_none() {
        emit(None, &table.csv())?;
    } else {
        emit(None, &text(&summary, &loaded))?;
    }
    Ok(())
}

/// The one-paragraph summary printed when the table went to a file.
fn text(s: &Summary, loaded: &Loaded) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{} ({}): {} model, {} integrator, {} excitation",
        loaded.model.name, s.source, s.model, s.integrator, s.excitation.kind
    );
    let _ = writeln!(
        out,
        "{} steps of {:.4e} s ({:.4e} s), {} samples to {}",
        s.steps,
        s.step_s,
        s.duration_s,
        s.samples,
        s.out.as_deref().unwrap_or("-")
    );
    let _ = writeln!(
        out,
        "integration: {:.3} s ({:.3} us/step)",
        s.wall_s, s.us_per_step
    );
    if let Some(d) = s.energy_relative_drift {
        let _ = writeln!(out, "energy balance: largest relative departure {d:.3e}");
    }
    out
}
