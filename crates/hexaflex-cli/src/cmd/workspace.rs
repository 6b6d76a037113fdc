//! `hexaflex workspace`: natural frequencies over a grid of poses, the lowest found and the
//! worst-case pose from a local search, as a text summary, CSV or JSON. (A heat-map figure is
//! for the plotting subcommands.)

use std::fmt::Write;
use std::path::PathBuf;

use anyhow::Result;
use clap::{Args as ClapArgs, ValueEnum};
use hexaflex::dof::DOF_NAMES;
use hexaflex::workspace::{Axis, Grid, GridPoint, NelderMead, WorkspaceMap, WorstCase};
use serde::Serialize;

use crate::load::load;
use crate::output::emit;
use crate::values::{AxisSpec, axis};

/// Output formats of `hexaflex workspace`.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// A summary for the terminal.
    Text,
    /// One row per grid pose.
    Csv,
    /// One JSON object: the grid, every pose, the worst grid pose and the search's result.
    Json,
}

/// A grid of poses: each coordinate `VALUE` (fixed) or `MIN:MAX:COUNT`, the rotations forming
/// the rotation vector about the reference point (shared by `workspace` and `plot workspace`).
#[derive(ClapArgs, Debug, Clone, Copy)]
pub struct PoseGrid {
    /// Translation x of the reference point (m).
    #[arg(long, value_parser = axis, allow_hyphen_values = true, default_value = "0")]
    pub x: AxisSpec,
    /// Translation y (m).
    #[arg(long, value_parser = axis, allow_hyphen_values = true, default_value = "0")]
    pub y: AxisSpec,
    /// Translation z (m).
    #[arg(long, value_parser = axis, allow_hyphen_values = true, default_value = "0")]
    pub z: AxisSpec,
    /// Rotation vector component x (deg).
    #[arg(long, value_parser = axis, allow_hyphen_values = true, default_value = "0")]
    pub rx_deg: AxisSpec,
    /// Rotation vector component y (deg).
    #[arg(long, value_parser = axis, allow_hyphen_values = true, default_value = "0")]
    pub ry_deg: AxisSpec,
    /// Rotation vector component z (deg).
    #[arg(long, value_parser = axis, allow_hyphen_values = true, default_value = "0")]
    pub rz_deg: AxisSpec,
}

impl PoseGrid {
    /// The six coordinates, translations in m and rotations in deg.
    pub fn axes(&self) -> [AxisSpec; 6] {
        [
            self.x,
            self.y,
            self.z,
            self.rx_deg,
            self.ry_deg,
            self.rz_deg,
        ]
    }

    /// The library's grid (rotations in rad).
    pub fn grid(&self) -> Result<Grid> {
        let r = 1f64.to_radians();
        let scales = [1.0, 1.0, 1.0, r, r, r];
        let axes = std::array::from_fn(|k| {
            let s = self.axes()[k];
            Axis {
                min: s.min * scales[k],
                max: s.max * scales[k],
                count: s.count,
            }
        });
        Ok(Grid::try_new(axes)?)
    }
}

/// Arguments of `hexaflex workspace`. Each coordinate is `VALUE` (fixed) or `MIN:MAX:COUNT`;
/// rotations form the rotation vector about the reference point.
#[derive(ClapArgs)]
pub struct Args {
    /// Model file (TOML). Without one, the paper's built-in case study.
    pub model: Option<PathBuf>,
    #[command(flatten)]
    pub poses: PoseGrid,
    /// The mode whose frequency is minimised, from 1. Default 1: the first natural frequency,
    /// the one stiffness requirements bound.
    #[arg(long, default_value_t = 1)]
    pub mode: usize,
    /// Iteration cap of the Nelder-Mead search.
    #[arg(long, default_value_t = NelderMead::default().max_iterations)]
    pub max_iterations: usize,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
    /// Write to this file (atomically) instead of stdout.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print no warnings.
    #[arg(long, short)]
    pub quiet: bool,
    /// Take the struts massless (the paper's equivalent model).
    #[arg(long)]
    pub massless_legs: bool,
}

/// Runs the subcommand.
pub fn run(args: &Args) -> Result<()> {
    let mut loaded = load(args.model.as_deref(), args.quiet)?;
    crate::cmd::analyze::analysed_model(&mut loaded, args.massless_legs);
    let grid = args.poses.grid()?;
    let search = NelderMead {
        max_iterations: args.max_iterations,
        ..NelderMead::default()
    };
    let map = WorkspaceMap::try_new(&loaded.model, &grid, args.mode, &search)?;
    let report = Report::new(&loaded.model.name, &map);
    crate::finite::check(&report)?;
    let out = match args.format {
        Format::Text => text(&loaded.model.name, &map),
        Format::Csv => csv(&map),
        Format::Json => {
            let mut report = serde_json::to_value(Report::new(&loaded.model.name, &map))?;
            report["physics"] =
                serde_json::json!(crate::cmd::analyze::physics_names(&loaded.model));
            crate::output::json(&report)?
        }
    };
    emit(args.out.as_deref(), &out)
}

/// Translation in m and rotation vector in deg of grid coordinates `[t; φ]`.
fn split(c: &[f64; 6]) -> ([f64; 3], [f64; 3]) {
    (
        [c[0], c[1], c[2]],
        [c[3].to_degrees(), c[4].to_degrees(), c[5].to_degrees()],
    )
}

fn csv(map: &WorkspaceMap) -> String {
    let mut o = String::from(
        "x_m,y_m,z_m,rx_deg,ry_deg,rz_deg,reachable,f1_hz,f2_hz,f3_hz,f4_hz,f5_hz,f6_hz,reason\n",
    );
    for p in &map.points {
        let (t, r) = split(&p.coordinates);
        let _ = write!(
            o,
            "{:e},{:e},{:e},{:e},{:e},{:e},",
            t[0], t[1], t[2], r[0], r[1], r[2]
        );
        match &p.frequencies_hz {
            Ok(f) => {
                let f: Vec<String> = f.iter().map(|x| format!("{x:e}")).collect();
                let _ = writeln!(o, "true,{},", f.join(","));
            }
            Err(reason) => {
                let _ = writeln!(o, "false,,,,,,,\"{}\"", reason.replace('"', "'"));
            }
        }
    }
    o
}

#[derive(Serialize)]
struct PointReport {
    translation: [f64; 3],
    rotation_deg: [f64; 3],
    frequencies_hz: Option<[f64; 6]>,
    unreachable: Option<String>,
}

impl PointReport {
    fn new(p: &GridPoint) -> Self {
        let (translation, rotation_deg) = split(&p.coordinates);
        Self {
            translation,
            rotation_deg,
            frequencies_hz: p.frequencies_hz.as_ref().ok().copied(),
            unreachable: p.frequencies_hz.as_ref().err().cloned(),
        }
    }
}

#[derive(Serialize)]
struct WorstReport {
    translation: [f64; 3],
    rotation_deg: [f64; 3],
    frequency_hz: f64,
    iterations: usize,
    evaluations: usize,
    converged: bool,
}

impl WorstReport {
    fn new(w: &WorstCase) -> Self {
        let (translation, rotation_deg) = split(&w.coordinates);
        Self {
            translation,
            rotation_deg,
            frequency_hz: w.frequency_hz,
            iterations: w.iterations,
            evaluations: w.evaluations,
            converged: w.converged,
        }
    }
}

#[derive(Serialize)]
struct AxisReport {
    coordinate: &'static str,
    unit: &'static str,
    min: f64,
    max: f64,
    count: usize,
}

/// The JSON shape of `workspace --format json`.
#[derive(Serialize)]
struct Report {
    name: String,
    mode: usize,
    grid: Vec<AxisReport>,
    poses: usize,
    reachable: usize,
    grid_worst: PointReport,
    grid_worst_hz: f64,
    worst_case: Option<WorstReport>,
    points: Vec<PointReport>,
}

impl Report {
    fn new(name: &str, map: &WorkspaceMap) -> Self {
        Self {
            name: name.to_string(),
            mode: map.mode,
            grid: map
                .grid
                .axes
                .iter()
                .enumerate()
                .map(|(k, a)| {
                    let s = if k < 3 { 1.0 } else { 1f64.to_degrees() };
                    AxisReport {
                        coordinate: DOF_NAMES[k],
                        unit: if k < 3 { "m" } else { "deg" },
                        min: a.min * s,
                        max: a.max * s,
                        count: a.count,
                    }
                })
                .collect(),
            poses: map.points.len(),
            reachable: map.reachable(),
            grid_worst: PointReport::new(&map.points[map.grid_worst]),
            grid_worst_hz: map.grid_worst_hz(),
            worst_case: map.worst_case.as_ref().map(WorstReport::new),
            points: map.points.iter().map(PointReport::new).collect(),
        }
    }
}

fn text(name: &str, map: &WorkspaceMap) -> String {
    let mut o = String::new();
    let pose = |c: &[f64; 6]| {
        let (t, r) = split(c);
        format!(
            "translation [{:.4}, {:.4}, {:.4}] mm, rotation [{:.4}, {:.4}, {:.4}] deg",
            t[0] * 1e3,
            t[1] * 1e3,
            t[2] * 1e3,
            r[0],
            r[1],
            r[2]
        )
    };
    let _ = writeln!(o, "{name}: workspace map of mode {}", map.mode);
    let _ = writeln!(
        o,
        "  {} poses, {} reachable (the others beyond a stroke or joint limit, or singular)",
        map.points.len(),
        map.reachable()
    );
    let _ = writeln!(
        o,
        "  lowest on the grid   {:>10.4} Hz at {}",
        map.grid_worst_hz(),
        pose(&map.points[map.grid_worst].coordinates)
    );
    if let Some(w) = &map.worst_case {
        let _ = writeln!(
            o,
            "  worst case (search)  {:>10.4} Hz at {}",
            w.frequency_hz,
            pose(&w.coordinates)
        );
        let _ = writeln!(
            o,
            "  Nelder-Mead from the grid's worst pose: {} iteration(s), {} evaluation(s), {}",
            w.iterations,
            w.evaluations,
            if w.converged {
                "converged"
            } else {
                "stopped at the iteration cap"
            }
        );
    }
    o
}
