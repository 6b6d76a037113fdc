//! `hexaflex forward`: the platform pose of six leg lengths (forward kinematics by Newton's
//! method), with the iterations it took.

use std::fmt::Write;
use std::path::PathBuf;

use anyhow::Result;
use clap::Args as ClapArgs;
use hexaflex::kinematics::{
    FORWARD_MAX_ITERATIONS, ForwardOptions, KinematicsError, Pose, forward, jacobian,
    posed_geometry,
};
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
    let s = match forward(
        &model.geometry,
        &model.reference_m,
        &args.leg_lengths,
        &options,
    ) {
        Ok(s) => s,
        Err(
            e @ (KinematicsError::NotConverged { stalled: true, .. }
            | KinematicsError::Singular { .. }),
        ) => {
            // Newton's method stalled: say whether the lengths are reachable at all (a run
            // stopped by --max-iterations is reported as it is).
            let closest = closest_pose(
                &model.geometry,
                &model.reference_m,
                &args.leg_lengths,
                &options.start,
            );
            let scale = model.geometry.length_scale_m(&model.reference_m);
            let tolerance_m =
                options.tolerance_rel * args.leg_lengths.iter().fold(scale, |a, l| a.max(l.abs()));
            match closest {
                Some((pose, _, worst)) if worst <= tolerance_m.max(1e-9 * scale) => {
                    // Reachable: least squares found the pose; Newton polishes it from there.
                    let polish = ForwardOptions {
                        start: pose,
                        ..options
                    };
                    forward(
                        &model.geometry,
                        &model.reference_m,
                        &args.leg_lengths,
                        &polish,
                    )
                    .map_err(|e2| {
                        anyhow::anyhow!(
                            "{e}; the lengths are reachable (least squares reaches them to {worst:.3e} m) but Newton's method does not converge there: {e2}"
                        )
                    })?
                }
                Some((_, leg, worst)) => anyhow::bail!(
                    "{e}; the leg lengths appear unreachable: the closest pose least squares finds from the start pose still misses leg {} by {:.6e} m (try another --start-translation or --start-rotation-deg if they should be reachable)",
                    leg + 1,
                    worst
                ),
                None => anyhow::bail!(
                    "{e}; the leg lengths appear unreachable: least squares from the start pose reaches no valid pose"
                ),
            }
        }
        Err(e) => return Err(e.into()),
    };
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
    // No NaN or infinity reaches the output, in either form.
    crate::finite::check(&report)?;
    if args.json {
        emit(None, &crate::output::json(&report)?)?;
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

/// Iterations of the least-squares search for the closest pose.
const CLOSEST_MAX_ITERATIONS: usize = 500;

/// The pose whose leg lengths are closest to `lengths_m` in the least-squares sense, found
/// from `start` by Levenberg-Marquardt (Marquardt's diagonal scaling, the damping divided by 3
/// on success and multiplied by 4 on failure): the pose, the leg with the largest residual and
/// that residual (m). `None` when no valid pose is reached. Where the lengths are reachable the
/// residual goes to zero; where they are not it stops at the nearest local minimum, the
/// evidence the error message reports.
fn closest_pose(
    home: &hexaflex::geometry::Geometry,
    reference_m: &hexaflex::math::Vec3,
    lengths_m: &[f64; 6],
    start: &Pose,
) -> Option<(Pose, usize, f64)> {
    use hexaflex::math::{Mat6, Vec6};
    let residual = |pose: &Pose| -> Option<(Vec6, Mat6)> {
        let g = posed_geometry(home, reference_m, pose).ok()?;
        let r = Vec6::from_fn(|i, _| g.legs()[i].length_m - lengths_m[i]);
        r.iter()
            .all(|v| v.is_finite())
            .then(|| (r, jacobian(&g, reference_m)))
    };
    let mut pose = *start;
    let (mut r, mut j) = residual(&pose)?;
    let mut damping = 1e-3;
    for _ in 0..CLOSEST_MAX_ITERATIONS {
        let jtj = j.transpose() * j;
        let g = j.transpose() * r;
        if g.amax() <= 1e-15 * (1.0 + jtj.amax()) || r.amax() == 0.0 {
            break;
        }
        let mut step_taken = false;
        for _ in 0..40 {
            let mut a = jtj;
            for d in 0..6 {
                a[(d, d)] += damping * jtj[(d, d)].max(1e-300);
            }
            let Some(step) = a.cholesky().map(|c| c.solve(&(-g))) else {
                damping *= 4.0;
                continue;
            };
            let trial = pose.displaced(&step);
            match residual(&trial) {
                Some((r2, j2)) if r2.norm_squared() < r.norm_squared() => {
                    (pose, r, j) = (trial, r2, j2);
                    damping = (damping / 3.0).max(1e-12);
                    step_taken = true;
                    break;
                }
                _ => damping *= 4.0,
            }
        }
        if !step_taken {
            break;
        }
    }
    let leg = (0..6).max_by(|&a, &b| r[a].abs().total_cmp(&r[b].abs()))?;
    Some((pose, leg, r[leg].abs()))
}
