//! `hexaflex plot KIND [MODEL] --out FILE`: one figure, as SVG, PNG or PDF (from the
//! extension or `--format`); `plot modes --out FILE.html` writes the interactive 3D view.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Args as ClapArgs, ValueEnum};
use hexaflex::Analysis;
use hexaflex::dof::{Body, DOF_NAMES, Dof, LOAD_NAMES, Load, NameError};
use hexaflex::math::to_dynamic;
use hexaflex::modal_mass::ModalMass;
use hexaflex::response::TABLE_A2_IMPULSE;
use hexaflex::validation::DEFAULT_LEG_MASS_RATIOS;
use hexaflex::workspace::{NelderMead, WorkspaceMap};

use super::workspace::PoseGrid;
use crate::bode::{BodeRequest, bode_figure};
use crate::load::load;
use crate::plot::{self, Figure, Format};

/// The figures `hexaflex plot` draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Kind {
    /// Top and side views: attachment points, numbered legs, reference point, frame axes
    /// (with --mode N, the platform displaced along mode N beside the rest pose).
    Geometry,
    /// The natural frequencies and each mode's modal effective mass fractions per DOF.
    Modes,
    /// One output's response to one Table A2 impulse: the analytic sum of sines with the
    /// verification (linear) and validation (nonlinear multibody) simulations overlaid, and
    /// their residuals below.
    Response,
    /// Magnitude and phase from --input to --output over --from-hz..--to-hz for the equivalent
    /// model and the linearised multibody model at each --leg-mass-ratio, with a zoomed panel
    /// around one mode (--zoom-mode).
    Bode,
    /// A mode's frequency over a grid of poses: a heat map over two swept coordinates (the
    /// worst pose marked), or all six frequencies along one.
    Workspace,
}

/// Arguments of `hexaflex plot`.
#[derive(ClapArgs)]
pub struct Args {
    /// Which figure.
    #[arg(value_enum)]
    pub kind: Kind,
    /// Model file (TOML). Without one, the paper's built-in case study.
    pub model: Option<PathBuf>,
    /// Output file; `.svg`, `.png` or `.pdf` (the format follows the extension, or
    /// --format); `plot modes` also writes `.html`, the interactive 3D view of the modes.
    #[arg(long, short)]
    pub out: PathBuf,
    /// The output format, whatever the extension of --out.
    #[arg(long, value_enum)]
    pub format: Option<Format>,
    /// geometry: draw the platform displaced along this mode (1 = lowest frequency);
    /// workspace: the mode whose frequency is mapped (default 1).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    pub mode: Option<u32>,
    /// workspace: the grid of poses (--x, --y, --z in m, --rx-deg, --ry-deg, --rz-deg in deg,
    /// each VALUE or MIN:MAX:COUNT).
    #[command(flatten)]
    pub poses: PoseGrid,
    /// geometry --mode: the modal coordinate q (kg^½ m) to displace by; default: the largest
    /// attachment-point displacement drawn at 15% of the platform's size.
    #[arg(long, requires = "mode", value_parser = finite_f64)]
    pub modal_coordinate: Option<f64>,
    /// response: the input that receives the impulse (fx, fy, fz, tx, ty, tz).
    #[arg(long, default_value = "fx", value_parser = input_name)]
    pub input: usize,
    /// response: the output DOF to draw (x, y, z, rx, ry, rz).
    #[arg(long, default_value = "x", value_parser = dof_name)]
    pub output: usize,
    /// response: the impulse (N s for forces, N m s for torques).
    #[arg(long, default_value_t = TABLE_A2_IMPULSE, value_parser = crate::cmd::analyze::positive_f64)]
    pub impulse: f64,
    /// response: the time span (s) of the analytic response alone; default: ten periods of
    /// the output's slowest oscillation. (With the simulations, the span is theirs: 20 periods
    /// of the slowest mode.)
    #[arg(long, value_parser = crate::cmd::analyze::positive_f64)]
    pub duration: Option<f64>,
    /// response: draw the analytic response only, without the simulations and their
    /// residuals.
    #[arg(long)]
    pub analytic_only: bool,
    /// bode: lowest frequency (Hz).
    #[arg(long, default_value_t = 10.0, value_parser = crate::cmd::analyze::positive_f64)]
    pub from_hz: f64,
    /// bode: highest frequency (Hz).
    #[arg(long, default_value_t = 1000.0, value_parser = crate::cmd::analyze::positive_f64)]
    pub to_hz: f64,
    /// bode: frequencies on the logarithmic grid (`hexaflex bode --points`; the zoom has its
    /// own grid).
    #[arg(long, default_value_t = 2000, value_parser = clap::value_parser!(u32).range(2..=1_000_000))]
    pub points: u32,
    /// bode: the mode to zoom on (1 = lowest); default: the lowest mode the input excites in
    /// the output.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    pub zoom_mode: Option<u32>,
    /// bode: the leg-mass ratios of the linearised multibody curves (each strut's mass over the
    /// platform's, in (0, 1]), comma-separated, as `hexaflex bode`'s.
    #[arg(long, value_delimiter = ',', default_values_t = DEFAULT_LEG_MASS_RATIOS, allow_negative_numbers = true)]
    pub leg_mass_ratio: Vec<f64>,
    /// bode: add this modal damping ratio to every mode of every curve, as `hexaflex bode
    /// --damping-ratio` (default: the model's own damping, undamped poles stepped around).
    #[arg(long, allow_negative_numbers = true)]
    pub damping_ratio: Option<f64>,
    /// Print no warnings.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Periods of the slowest oscillation shown by default: enough to see the beating of two
/// modes, few enough to see each period.
const DEFAULT_PERIODS: f64 = 10.0;

/// Largest number of samples of a drawn response (before decimation), a limit on memory.
const MAX_SAMPLES: f64 = 2e6;

/// A clap value parser for a finite number.
pub fn finite_f64(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("`{s}` is not a number"))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("must be a finite number (got {s})"))
    }
}

/// A clap value parser for one of the platform's DOFs (`x` ... `rz`), as its axis.
pub fn dof_name(s: &str) -> Result<usize, String> {
    platform_axis(s.parse::<Dof>().map(|d| (d.body(), d.axis())), s)
}

/// A clap value parser for one of the platform's loads (`fx` ... `tz`), as its axis.
pub fn input_name(s: &str) -> Result<usize, String> {
    platform_axis(s.parse::<Load>().map(|l| (l.body(), l.axis())), s)
}

/// The axis of a parsed platform name; a free base's is refused (the figures draw the platform).
fn platform_axis(parsed: Result<(Body, usize), NameError>, s: &str) -> Result<usize, String> {
    match parsed {
        Ok((Body::Platform, axis)) => Ok(axis),
        Ok((Body::Base, _)) => Err(format!(
            "`{s}` is the base's; the figures draw the platform's"
        )),
        Err(e) => Err(e.to_string()),
    }
}

/// Runs the subcommand.
pub fn run(args: &Args) -> Result<()> {
    // Check the file name before any work, so a bad extension fails fast.
    let format = match args.format {
        Some(f) => f,
        None => Format::of_path(&args.out).context("--out")?,
    };
    if format == Format::Html && args.kind != Kind::Modes {
        anyhow::bail!(
            "--out {}: HTML is the interactive 3D view of the modes, written by `plot modes`; use a .svg, .png or .pdf file for this figure",
            args.out.display()
        );
    }
    if !matches!(args.kind, Kind::Response | Kind::Bode)
        && (args.duration.is_some() || args.input != 0 || args.output != 0)
    {
        anyhow::bail!(
            "--input, --output and --duration apply to `plot response` and `plot bode` only"
        );
    }
    if args.kind == Kind::Bode && args.to_hz <= args.from_hz {
        anyhow::bail!(
            "--to-hz {} must exceed --from-hz {}",
            args.to_hz,
            args.from_hz
        );
    }
    if args.kind != Kind::Bode
        && (args.damping_ratio.is_some() || args.leg_mass_ratio != DEFAULT_LEG_MASS_RATIOS)
    {
        anyhow::bail!("--leg-mass-ratio and --damping-ratio apply to `plot bode` only");
    }
    if args.mode.is_some() && !matches!(args.kind, Kind::Geometry | Kind::Workspace) {
        anyhow::bail!("--mode applies to `plot geometry` and `plot workspace` only");
    }
    if args.kind != Kind::Workspace
        && args
            .poses
            .axes()
            .iter()
            .any(|a| a.count > 1 || a.min != 0.0)
    {
        anyhow::bail!("--x ... --rz-deg apply to `plot workspace` only");
    }
    let loaded = load(args.model.as_deref(), args.quiet)?;
    let model = &loaded.model;
    let figure: Figure = match args.kind {
        Kind::Geometry => match args.mode {
            Some(m) => {
                let analysis =
                    Analysis::try_new(model, TABLE_A2_IMPULSE).context("modal analysis")?;
                plot::geometry::figure(
                    model,
                    Some((
                        &analysis.modes,
                        plot::geometry::ModeRequest {
                            index: m as usize - 1,
                            modal_coordinate: args.modal_coordinate,
                        },
                    )),
                )?
            }
            None => plot::geometry::figure(model, None)?,
        },
        Kind::Modes => {
            let analysis = Analysis::try_new(model, TABLE_A2_IMPULSE).context("modal analysis")?;
            let mass = ModalMass::new(&analysis.modes, &to_dynamic(&analysis.mass_matrix));
            if format == Format::Html {
                let page = plot::mode3d::page(model, &analysis.modes, &mass)?;
                crate::output::write_atomically(&args.out, page.as_bytes())?;
                if !args.quiet {
                    eprintln!(
                        "wrote {}: {}: natural modes in 3D (interactive)",
                        args.out.display(),
                        model.name
                    );
                }
                return Ok(());
            }
            plot::modes::figure(&model.name, &analysis.modes, &mass, &DOF_NAMES)?
        }
        Kind::Response => {
            if !args.analytic_only && args.duration.is_none() {
                let verification =
                    crate::report::verification::run(model, args.impulse, Some(args.input))?;
                let validation =
                    crate::report::validation::run(model, args.impulse, Some(args.input), &[]);
                if let Err(e) = &validation
                    && !args.quiet
                {
                    eprintln!("warning: the validation simulation is not drawn: {e:#}");
                }
                crate::report::response::figure(
                    model,
                    args.impulse,
                    &crate::report::response::Simulations {
                        verification: Some(&verification),
                        validation: validation.as_ref().ok(),
                    },
                    (args.input, args.output),
                )?
            } else {
                let analysis = Analysis::try_new(model, args.impulse).context("modal analysis")?;
                response_figure(
                    &model.name,
                    &analysis,
                    &ResponseRequest {
                        input: args.input,
                        output: args.output,
                        impulse: args.impulse,
                        duration_s: args.duration,
                    },
                )?
            }
        }
        Kind::Bode => {
            let analysis = Analysis::try_new(model, TABLE_A2_IMPULSE).context("modal analysis")?;
            let zoom_hz = zoom_frequency(&analysis, args)?;
            bode_figure(
                model,
                &BodeRequest {
                    input: args.input,
                    output: args.output,
                    from_hz: args.from_hz,
                    to_hz: args.to_hz,
                    points: args.points as usize,
                    zoom_hz,
                    leg_mass_ratios: &args.leg_mass_ratio,
                    damping_ratio: args.damping_ratio,
                },
            )?
        }
        Kind::Workspace => {
            let grid = args.poses.grid()?;
            let mode = args.mode.unwrap_or(1) as usize;
            let map = WorkspaceMap::try_new(model, &grid, mode, &NelderMead::default())?;
            plot::workspace::figure(&model.name, &map)?
        }
    };
    figure.save_as(&args.out, format)?;
    if !args.quiet {
        eprintln!(
            "wrote {}: {} ({})",
            args.out.display(),
            figure.title,
            figure.series.join(", ")
        );
    }
    Ok(())
}

/// What a response figure shows.
pub struct ResponseRequest {
    /// Input index (`fx` ... `tz`).
    pub input: usize,
    /// Output DOF index.
    pub output: usize,
    /// The impulse (N s, N m s).
    pub impulse: f64,
    /// The time span (s); `None` for ten periods of the output's slowest oscillation.
    pub duration_s: Option<f64>,
}

/// The analytic response figure of one Table A2 case (`--analytic-only` or `--duration`).
pub fn response_figure(name: &str, analysis: &Analysis, args: &ResponseRequest) -> Result<Figure> {
    let response = &analysis.table_a2[args.input];
    let terms = response.terms(args.output);
    let input = LOAD_NAMES[args.input];
    let output = DOF_NAMES[args.output];
    crate::report::response::require_response(args.input, args.output, |d| {
        !response.terms(d).is_empty()
    })?;
    let slowest = terms
        .iter()
        .map(|t| t.frequency_hz)
        .filter(|f| *f > 0.0)
        .fold(f64::INFINITY, f64::min);
    let fastest = terms.iter().map(|t| t.frequency_hz).fold(0.0, f64::max);
    let duration = args.duration_s.unwrap_or(if slowest.is_finite() {
        DEFAULT_PERIODS / slowest
    } else {
        1.0
    });
    // 50 samples per period of the fastest oscillation, at least 2000 in all.
    let samples = (50.0 * fastest * duration).clamp(2000.0, MAX_SAMPLES);
    if 50.0 * fastest * duration > MAX_SAMPLES {
        anyhow::bail!(
            "--duration {duration} s: more than {MAX_SAMPLES:e} samples at 50 per period of {fastest:.1} Hz; give a shorter duration"
        );
    }
    let n = samples as usize;
    let points: Vec<(f64, f64)> = (0..=n)
        .map(|i| {
            let t = duration * i as f64 / n as f64;
            (t, terms.iter().map(|x| x.value(t)).sum())
        })
        .collect();
    let unit_in = if args.input < 3 { "N s" } else { "N m s" };
    let plot = plot::response::ResponsePlot {
        title: format!("{name}: {output} response to an {input} impulse"),
        subtitle: format!(
            "Impulse {} {unit_in} on {input} at t = 0, platform at rest; analytic sum of sines (Eqs. 11-18)",
            args.impulse
        ),
        output,
        rotation: args.output >= 3,
        analytic: plot::response::Curve {
            label: "analytic (equivalent stiffness model)".to_string(),
            points,
        },
        simulations: Vec::new(),
    };
    plot::response::figure(&plot)
}

/// The zoom: the chosen mode's frequency, or the lowest mode this input moves this output with.
fn zoom_frequency(analysis: &Analysis, args: &Args) -> Result<Option<f64>> {
    let freqs = analysis.modes.frequencies_hz();
    let excited = analysis.table_a2[args.input].terms(args.output);
    Ok(match args.zoom_mode {
        Some(m) => {
            let j = m as usize - 1;
            if j >= freqs.len() {
                anyhow::bail!("--zoom-mode {m}: the model has modes 1 to {}", freqs.len());
            }
            Some(freqs[j])
        }
        None => excited.first().map(|t| t.frequency_hz),
    })
}
