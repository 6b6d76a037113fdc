//! `hexaflex sweep`: the frequencies on a one- or two-parameter grid over numeric model keys,
//! as CSV (default) or JSON, on stdout or into a file.
//!
//! CSV columns: the swept keys, `status` (`ok` or the error at that point), `f1_hz` ..
//! (6 on a fixed base, 12 on a free one), `kxx_n_per_m`, `kyy_n_per_m`, `kzz_n_per_m`,
//! `krxrx_n_m_per_rad`, `kryry_n_m_per_rad`, `krzrz_n_m_per_rad` (the diagonal of `K`),
//! `k1_n_per_m` .. `k6_n_per_m` (leg stiffnesses) and, for a six-three geometry,
//! `bipod_base_length_m`, `bipod_angle_deg`, `offset_m`, `height_m`, `leg_angle_deg`.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::Args as ClapArgs;
use hexaflex::sweep::{self, Axis, Point};

use crate::load::load;
use crate::plot::Format;

/// Arguments of `hexaflex sweep`.
#[derive(ClapArgs)]
pub struct Args {
    /// Model file (TOML). Without one, the paper's built-in case study.
    pub model: Option<PathBuf>,
    /// An axis `key=start:stop:count` (count values, both ends included); give one or two.
    #[arg(
        long = "param",
        value_name = "KEY=START:STOP:COUNT",
        required = true,
        allow_hyphen_values = true
    )]
    pub params: Vec<String>,
    /// Print JSON instead of CSV.
    #[arg(long)]
    pub json: bool,
    /// Write to this file instead of stdout (written whole or not at all).
    #[arg(long, short, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Draw the sweep to this figure (.svg or .png): every frequency against the parameter
    /// for one axis, a heat map of one mode's frequency (`--plot-mode`) for two.
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// The mode (1-based) a two-parameter sweep's heat map shows.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u16).range(1..))]
    pub plot_mode: u16,
    /// Refuse a sweep estimated to take longer than this (minutes; the estimate, from timing
    /// the first point, is printed on stderr for any run over a few seconds).
    #[arg(long, default_value_t = 10.0, value_parser = crate::cmd::analyze::positive_f64)]
    pub max_minutes: f64,
    /// Print no warnings.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Runs longer than this (s) say their estimate on stderr before they start.
const ANNOUNCE_S: f64 = 5.0;

/// The estimated wall time (s) of a sweep over `axes`: one point timed (the best of three),
/// times the points, over the cores.
fn estimate_s(file: &hexaflex::input::file::ModelFile, axes: &[Axis]) -> f64 {
    let first: Vec<Axis> = axes
        .iter()
        .map(|a| Axis {
            count: 1,
            stop: a.start,
            ..a.clone()
        })
        .collect();
    let one = (0..3)
        .map(|_| {
            let t = std::time::Instant::now();
            let _ = sweep::run(file, &first);
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min);
    let points: f64 = axes.iter().map(|a| a.count as f64).product();
    one * points / rayon_threads()
}

/// The cores the sweep runs on.
fn rayon_threads() -> f64 {
    std::thread::available_parallelism().map_or(1.0, |n| n.get() as f64)
}

/// Runs the subcommand.
pub fn run(args: &Args) -> Result<()> {
    let loaded = load(args.model.as_deref(), args.quiet)?;
    let axes = args
        .params
        .iter()
        .map(|s| Axis::parse(s))
        .collect::<Result<Vec<_>, _>>()?;
    if let Some(path) = &args.plot {
        Format::of_figure_path(path).context("--plot")?;
    }
    // Each point keeps its result and, for the output, its text: about a kilobyte.
    let count: f64 = axes.iter().map(|a| a.count as f64).product();
    crate::budget::ensure_fits(
        &format!("a sweep grid of {count} points"),
        count,
        1024.0,
        "use fewer points per axis",
    )?;
    let estimate = estimate_s(&loaded.file, &axes);
    if estimate > args.max_minutes * 60.0 {
        bail!(
            "the sweep would take about {:.0} minutes ({count} points), more than --max-minutes {}: use fewer points or raise --max-minutes",
            estimate / 60.0,
            args.max_minutes
        );
    }
    if estimate > ANNOUNCE_S && !args.quiet {
        eprintln!("sweep: {count} points, about {estimate:.0} s");
    }
    let resolve = crate::load::resolver(args.model.as_deref());
    let points = sweep::run_with(&loaded.file, &axes, &resolve)?;
    // No NaN or infinity reaches the output (a failed point is reported as failed).
    for (i, p) in points.iter().enumerate() {
        if let Ok(r) = &p.result {
            crate::finite::check(r)
                .with_context(|| format!("sweep point {i} at {:?}", p.values))?;
        }
    }
    if let Some(path) = &args.plot {
        let figure = crate::plot::sweep::figure(
            &loaded.model.name,
            &axes,
            &points,
            usize::from(args.plot_mode),
        )?;
        figure.save(path).context("--plot")?;
    }
    let body = if args.json {
        let report = hexaflex::summary::sweep::report(&loaded, &axes, &points);
        crate::output::json(&report)?
    } else {
        csv(&axes, &points)
    };
    crate::output::emit(args.output.as_deref(), &body)
}

/// A CSV field, quoted when it holds a comma, a quote or a newline.
fn field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn csv(axes: &[Axis], points: &[Point]) -> String {
    let frequencies = points
        .iter()
        .find_map(|p| p.result.as_ref().ok())
        .map_or(6, |r| r.frequencies_hz.len());
    let six_three = points
        .iter()
        .any(|p| p.result.as_ref().is_ok_and(|r| r.six_three.is_some()));
    let mut header: Vec<String> = axes.iter().map(|a| field(&a.key)).collect();
    header.push("status".into());
    header.extend((1..=frequencies).map(|j| format!("f{j}_hz")));
    header.extend(
        [
            "kxx_n_per_m",
            "kyy_n_per_m",
            "kzz_n_per_m",
            "krxrx_n_m_per_rad",
            "kryry_n_m_per_rad",
            "krzrz_n_m_per_rad",
        ]
        .map(String::from),
    );
    header.extend((1..=6).map(|i| format!("k{i}_n_per_m")));
    if six_three {
        header.extend(
            [
                "bipod_base_length_m",
                "bipod_angle_deg",
                "offset_m",
                "height_m",
                "leg_angle_deg",
            ]
            .map(String::from),
        );
    }
    let columns = header.len();
    let mut out = header.join(",") + "\n";
    for p in points {
        let mut row: Vec<String> = p.values.iter().map(|v| v.to_string()).collect();
        match &p.result {
            Ok(r) => {
                row.push("ok".into());
                row.extend(r.frequencies_hz.iter().map(|v| v.to_string()));
                row.extend(r.stiffness_diagonal.iter().map(|v| v.to_string()));
                row.extend(r.leg_stiffness_n_per_m.iter().map(|v| v.to_string()));
                if let Some(d) = &r.six_three {
                    row.extend(
                        [
                            d.bipod_base_length_m,
                            d.bipod_angle_rad.to_degrees(),
                            d.offset_m,
                            d.height_m,
                            d.leg_angle_rad.to_degrees(),
                        ]
                        .map(|v| v.to_string()),
                    );
                }
            }
            Err(e) => row.push(field(e)),
        }
        row.resize(columns, String::new());
        out += &(row.join(",") + "\n");
    }
    out
}
