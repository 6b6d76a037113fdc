//! `hexaflex plot KIND [MODEL] --out FILE`: one figure, as SVG or PNG (from the extension).

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Args as ClapArgs, ValueEnum};
use hexaflex::Analysis;
use hexaflex::analysis::to_dynamic;
use hexaflex::modal_mass::ModalMass;
use hexaflex::response::TABLE_A2_IMPULSE;
use hexaflex::stiffness::DOF_NAMES;
use hexaflex::workspace::{Axis, Grid, NelderMead, WorkspaceMap};

use crate::load::load;
use crate::plot::{self, Figure, Format};
use crate::values::{AxisSpec, axis};

/// The figures `hexaflex plot` draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Kind {
    /// Top and side views: attachment points, numbered legs, reference point, frame axes
    /// (with --mode N, the platform displaced along mode N beside the rest pose).
    Geometry,
    /// The natural frequencies and each mode's modal effective mass fractions per DOF.
    Modes,
    /// One output's response to one Table A2 impulse: the analytic sum of sines, with any
    /// available simulation overlaid and its residual below.
    Response,
    /// Magnitude and phase from --input to --output over --from-hz..--to-hz, with a zoomed
    /// panel around one mode (--zoom-mode).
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
    /// Output file; `.svg` or `.png` (the format follows the extension).
    #[arg(long, short)]
    pub out: PathBuf,
    /// geometry: draw the platform displaced along this mode (1 = lowest frequency);
    /// workspace: the mode whose frequency is mapped (default 1).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    pub mode: Option<u32>,
    /// workspace: translation x of the reference point (m), VALUE or MIN:MAX:COUNT.
    #[arg(long, value_parser = axis, allow_hyphen_values = true, default_value = "0")]
    pub x: AxisSpec,
    /// workspace: translation y (m).
    #[arg(long, value_parser = axis, allow_hyphen_values = true, default_value = "0")]
    pub y: AxisSpec,
    /// workspace: translation z (m).
    #[arg(long, value_parser = axis, allow_hyphen_values = true, default_value = "0")]
    pub z: AxisSpec,
    /// workspace: rotation vector component x (deg).
    #[arg(long, value_parser = axis, allow_hyphen_values = true, default_value = "0")]
    pub rx_deg: AxisSpec,
    /// workspace: rotation vector component y (deg).
    #[arg(long, value_parser = axis, allow_hyphen_values = true, default_value = "0")]
    pub ry_deg: AxisSpec,
    /// workspace: rotation vector component z (deg).
    #[arg(long, value_parser = axis, allow_hyphen_values = true, default_value = "0")]
    pub rz_deg: AxisSpec,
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
    /// the output's slowest oscillation. (With the simulation, the span is the verification's.)
    #[arg(long, value_parser = crate::cmd::analyze::positive_f64)]
    pub duration: Option<f64>,
    /// response: draw the analytic response only, without the verification simulation and
    /// its residual.
    #[arg(long)]
    pub analytic_only: bool,
    /// bode: lowest frequency (Hz).
    #[arg(long, default_value_t = 10.0, value_parser = crate::cmd::analyze::positive_f64)]
    pub from_hz: f64,
    /// bode: highest frequency (Hz).
    #[arg(long, default_value_t = 1000.0, value_parser = crate::cmd::analyze::positive_f64)]
    pub to_hz: f64,
    /// bode: frequencies on the logarithmic grid.
    #[arg(long, default_value_t = 2000, value_parser = clap::value_parser!(u32).range(2..=1_000_000))]
    pub points: u32,
    /// bode: the mode to zoom on (1 = lowest); default: the lowest mode the input excites in
    /// the output.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    pub zoom_mode: Option<u32>,
    /// Print no warnings.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Half-width of the Bode zoom window, as a fraction of the mode's frequency: ±5%, wide enough
/// for the few-percent shifts of strut mass, narrow enough to separate them.
const ZOOM_HALF_WIDTH: f64 = 0.05;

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

/// A clap value parser for an output DOF name (`x`, `y`, `z`, `rx`, `ry`, `rz`), as its index.
pub fn dof_name(s: &str) -> Result<usize, String> {
    DOF_NAMES
        .iter()
        .position(|d| *d == s)
        .ok_or_else(|| format!("unknown DOF `{s}` (use one of {})", DOF_NAMES.join(", ")))
}

/// A clap value parser for an input wrench component (`fx` ... `tz`), as its index.
pub fn input_name(s: &str) -> Result<usize, String> {
    hexaflex::response::INPUT_NAMES
        .iter()
        .position(|d| *d == s)
        .ok_or_else(|| {
            format!(
                "unknown input `{s}` (use one of {})",
                hexaflex::response::INPUT_NAMES.join(", ")
            )
        })
}

/// Runs the subcommand.
pub fn run(args: &Args) -> Result<()> {
    // Check the file name before any work, so a bad extension fails fast.
    Format::of_path(&args.out).context("--out")?;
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
    if args.mode.is_some() && !matches!(args.kind, Kind::Geometry | Kind::Workspace) {
        anyhow::bail!("--mode applies to `plot geometry` and `plot workspace` only");
    }
    let axes = [
        args.x,
        args.y,
        args.z,
        args.rx_deg,
        args.ry_deg,
        args.rz_deg,
    ];
    if args.kind != Kind::Workspace && axes.iter().any(|a| a.count > 1 || a.min != 0.0) {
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
            plot::modes::figure(&model.name, &analysis.modes, &mass, &DOF_NAMES)?
        }
        Kind::Response => {
            let analysis = Analysis::try_new(model, args.impulse).context("modal analysis")?;
            if !args.analytic_only && args.duration.is_none() {
                let v = crate::report::verification::run(model, args.impulse, Some(args.input))?;
                let response = &analysis.table_a2[args.input];
                if response.terms(args.output).is_empty() {
                    let output = DOF_NAMES[args.output];
                    anyhow::bail!(
                        "--output {output}: the {} impulse does not move {output} (outputs with a response: {})",
                        hexaflex::response::INPUT_NAMES[args.input],
                        (0..6)
                            .filter(|&d| !response.terms(d).is_empty())
                            .map(|d| DOF_NAMES[d])
                            .collect::<Vec<_>>()
                            .join(", ")
                    );
                }
                crate::report::verification::figure(
                    model,
                    &v,
                    &analysis.table_a2[args.input],
                    (args.input, args.output),
                )?
                .ok_or_else(|| anyhow::anyhow!("the verification kept no time series"))?
            } else {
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
            bode_figure(
                model,
                &analysis,
                &BodeRequest {
                    input: args.input,
                    output: args.output,
                    from_hz: args.from_hz,
                    to_hz: args.to_hz,
                    points: args.points as usize,
                    zoom_mode: args.zoom_mode.map(|m| m as usize),
                },
            )?
        }
        Kind::Workspace => {
            let r = 1f64.to_radians();
            let to_axis = |s: &AxisSpec, scale: f64| Axis {
                min: s.min * scale,
                max: s.max * scale,
                count: s.count,
            };
            let grid = Grid::try_new([
                to_axis(&args.x, 1.0),
                to_axis(&args.y, 1.0),
                to_axis(&args.z, 1.0),
                to_axis(&args.rx_deg, r),
                to_axis(&args.ry_deg, r),
                to_axis(&args.rz_deg, r),
            ])?;
            let mode = args.mode.unwrap_or(1) as usize;
            let map = WorkspaceMap::try_new(model, &grid, mode, &NelderMead::default())?;
            plot::workspace::figure(&model.name, &map)?
        }
    };
    figure.save(&args.out)?;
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

/// The response figure of one Table A2 case (analytic; simulations join it when their
/// simulators are part of the build).
pub fn response_figure(name: &str, analysis: &Analysis, args: &ResponseRequest) -> Result<Figure> {
    let response = &analysis.table_a2[args.input];
    let terms = response.terms(args.output);
    let input = hexaflex::response::INPUT_NAMES[args.input];
    let output = DOF_NAMES[args.output];
    if terms.is_empty() {
        anyhow::bail!(
            "--output {output}: the {input} impulse does not move {output} (outputs with a response: {})",
            (0..6)
                .filter(|&d| !response.terms(d).is_empty())
                .map(|d| DOF_NAMES[d])
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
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

/// Points of the dense linear grid in the zoom window.
const ZOOM_POINTS: usize = 400;

/// What a Bode figure shows.
pub struct BodeRequest {
    /// Input index (`fx` ... `tz`).
    pub input: usize,
    /// Output DOF index.
    pub output: usize,
    /// Lowest frequency (Hz).
    pub from_hz: f64,
    /// Highest frequency (Hz).
    pub to_hz: f64,
    /// Points of the log grid.
    pub points: usize,
    /// The mode to zoom on (from 1), or the lowest excited one.
    pub zoom_mode: Option<usize>,
}

/// The zoom: the chosen mode's frequency, or the lowest mode this input moves this output with.
fn zoom_frequency(analysis: &Analysis, args: &BodeRequest) -> Result<Option<f64>> {
    let freqs = analysis.modes.frequencies_hz();
    let excited = analysis.table_a2[args.input].terms(args.output);
    Ok(match args.zoom_mode {
        Some(m) => {
            let j = m - 1;
            if j >= freqs.len() {
                anyhow::bail!("--zoom-mode {m}: the model has modes 1 to {}", freqs.len());
            }
            Some(freqs[j])
        }
        None => excited.first().map(|t| t.frequency_hz),
    })
}

/// The Bode figure of the equivalent model from `--input` to `--output` (the strut-mass curves
/// join it when the multibody model is part of the build).
pub fn bode_figure(
    model: &hexaflex::Model,
    analysis: &Analysis,
    args: &BodeRequest,
) -> Result<Figure> {
    let input = hexaflex::response::INPUT_NAMES[args.input];
    let output = DOF_NAMES[args.output];
    let ss = hexaflex::state_space::StateSpace::try_new(
        model,
        &[input.to_string()],
        &[output.to_string()],
    )?;
    let n = args.points;
    let (a, b) = (args.from_hz.ln(), args.to_hz.ln());
    let zoom_hz = zoom_frequency(analysis, args)?;
    // The log grid, plus a dense linear one in the zoom window so the zoomed peak is smooth.
    let mut grid: Vec<f64> = (0..n)
        .map(|i| (a + (b - a) * i as f64 / (n - 1) as f64).exp())
        .collect();
    if let Some(f) = zoom_hz {
        let (lo, hi) = (f * (1.0 - ZOOM_HALF_WIDTH), f * (1.0 + ZOOM_HALF_WIDTH));
        grid.extend((0..ZOOM_POINTS).map(|i| lo + (hi - lo) * i as f64 / (ZOOM_POINTS - 1) as f64));
        grid.retain(|f| *f >= args.from_hz && *f <= args.to_hz);
        grid.sort_by(f64::total_cmp);
    }
    let mut frequencies_hz = Vec::with_capacity(grid.len());
    let mut magnitude = Vec::with_capacity(grid.len());
    let mut phase_deg = Vec::with_capacity(grid.len());
    for f in grid {
        // A frequency exactly on an undamped pole has no finite response: it is left out.
        if let Some(h) = ss.frequency_response(std::f64::consts::TAU * f) {
            let h = h[(0, 0)];
            frequencies_hz.push(f);
            magnitude.push(h.norm());
            phase_deg.push(h.arg().to_degrees());
        }
    }
    let unit = format!(
        "{}/{}",
        if args.output < 3 { "m" } else { "rad" },
        if args.input < 3 { "N" } else { "(N m)" }
    );
    plot::bode::figure(&plot::bode::BodePlot {
        title: format!("{}: {input} → {output} frequency response", model.name),
        subtitle: format!(
            "H(jω) = C (jωI − A)⁻¹ B of the equivalent stiffness model, undamped; {n} log-spaced frequencies"
        ),
        frequencies_hz,
        curves: vec![plot::bode::BodeCurve {
            label: "equivalent stiffness model".to_string(),
            magnitude,
            phase_deg,
        }],
        unit,
        zoom: zoom_hz
            .filter(|f| *f > args.from_hz && *f < args.to_hz)
            .map(|f| (f, ZOOM_HALF_WIDTH * f)),
        name: format!("bode-{input}-{output}"),
    })
}
