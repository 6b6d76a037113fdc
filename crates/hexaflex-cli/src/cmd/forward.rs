//! `hexaflex forward`: the platform pose of six leg lengths (forward kinematics by Newton's
//! method), with the iterations it took.

use std::fmt::Write;
use std::path::PathBuf;

use anyhow::Result;
use clap::Args as ClapArgs;
use hexaflex::kinematics::{FORWARD_MAX_ITERATIONS, ForwardOptions, forward};
use hexaflex::limits::check_stroke;
use hexaflex::pose::PoseAnalysis;
use serde::Serialize;

use crate::cmd::pose::pose_of;
use crate::load::load;
use crate::output::emit;
use crate::values::{six, vec3};

/// Arguments of `hexaflex forward`.
#[derive(ClapArgs)]
pub struct Args {
    /// Model file (TOML). Without one, the paper's built-in case study.
    pub model: Option<PathBuf>,
    /// The six leg lengths `L1,...,L6` (m), between attachment points.
    #[arg(long, value_parser = six, allow_hyphen_values = true)]
    pub leg_lengths: [f64; 6],
    /// Where Newton's method starts: translation `X,Y,Z` (m). Default: the home pose.
    #[arg(long, value_parser = vec3, allow_hyphen_values = true, default_value = "0,0,0")]
    pub start_translation: [f64; 3],
    /// Where Newton's method starts: rotation vector `RX,RY,RZ` (deg).
    #[arg(long, value_parser = vec3, allow_hyphen_values = true, default_value = "0,0,0")]
    pub start_rotation_deg: [f64; 3],
    /// Iteration cap of Newton's method.
    #[arg(long, default_value_t = FORWARD_MAX_ITERATIONS)]
    pub max_iterations: usize,
    /// Print one JSON object on stdout instead of text.
    #[arg(long)]
    pub json: bool,
    /// Print no warnings.
    #[arg(long, short)]
    pub quiet: bool,
}

/// The JSON shape of `forward --json`.
#[derive(Serialize)]
struct Report {
    name: String,
    leg_lengths_m: [f64; 6],
    translation: [f64; 3],
    rotation_deg: [f64; 3],
    iterations: usize,
    residual_m: f64,
    units: Units,
}

#[derive(Serialize)]
struct Units {
    translation: &'static str,
    rotation_deg: &'static str,
}

/// Runs the subcommand.
pub fn run(args: &Args) -> Result<()> {
    let loaded = load(args.model.as_deref(), args.quiet)?;
    let model = &loaded.model;
    check_stroke(&model.limits, &model.geometry, &args.leg_lengths)
        .map_err(|e| anyhow::anyhow!("--leg-lengths: {e}"))?;
    let options = ForwardOptions {
        start: pose_of(&args.start_translation, &args.start_rotation_deg),
        max_iterations: args.max_iterations,
        ..ForwardOptions::default()
    };
    let s = forward(
        &model.geometry,
        &model.reference_m,
        &args.leg_lengths,
        &options,
    )?;
    // The pose must also respect the joint limits and restrain the platform.
    PoseAnalysis::try_new(model, &s.pose)?;
    let report = Report {
        name: model.name.clone(),
        leg_lengths_m: args.leg_lengths,
        translation: s.pose.translation_m.into(),
        rotation_deg: s.pose.rotation_vector_rad().map(f64::to_degrees).into(),
        iterations: s.iterations,
        residual_m: s.residual_m,
        units: Units {
            translation: "m: displacement of the reference point, platform frame at equilibrium",
            rotation_deg: "deg: rotation vector about the reference point (axis times angle)",
        },
    };
    if args.json {
        emit(
            None,
            &(serde_json::to_string_pretty(&report)?
                + "
"),
        )?;
    } else {
        let mut o = String::new();
        // Nine decimals; round-off below the last one is shown as 0, not -0.
        let d = |x: f64| if x.abs() < 5e-10 { 0.0 } else { x };
        let v = |x: [f64; 3], s: f64| {
            format!(
                "[{:.9}, {:.9}, {:.9}]",
                d(x[0] * s),
                d(x[1] * s),
                d(x[2] * s)
            )
        };
        let _ = writeln!(o, "{}: forward kinematics", report.name);
        let _ = writeln!(o, "  translation   {} mm", v(report.translation, 1e3));
        let _ = writeln!(
            o,
            "  rotation      {} deg (rotation vector)",
            v(report.rotation_deg, 1.0)
        );
        let _ = writeln!(
            o,
            "  converged in {} Newton iteration(s), largest leg length residual {:.3e} m",
            report.iterations, report.residual_m
        );
        emit(None, &o)?;
    }
    Ok(())
}
