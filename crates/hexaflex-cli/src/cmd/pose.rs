//! `hexaflex pose`: the hexapod commanded to a pose: leg lengths, joint angles, the stiffness
//! at the displaced reference point in the displaced platform frame's axes, and the natural
//! frequencies.

use std::fmt::Write;
use std::path::PathBuf;

use anyhow::Result;
use clap::Args as ClapArgs;
use hexaflex::dof::DOF_NAMES;
use hexaflex::kinematics::Pose;
use hexaflex::math::Mat6;
use hexaflex::pose::PoseAnalysis;
use hexaflex::summary::pose::Report;

use crate::load::load;
use crate::output::emit;
use crate::table::matrix6;
use crate::values::vec3;

/// Arguments of `hexaflex pose`.
#[derive(ClapArgs)]
pub struct Args {
    /// Model file (TOML). Without one, the paper's built-in case study.
    pub model: Option<PathBuf>,
    /// Displacement of the reference point `X,Y,Z` (m, platform frame at equilibrium).
    #[arg(long, value_parser = vec3, allow_hyphen_values = true, default_value = "0,0,0")]
    pub translation: [f64; 3],
    /// Rotation about the reference point as a rotation vector `RX,RY,RZ` (deg): axis and
    /// angle in one vector.
    #[arg(long, value_parser = vec3, allow_hyphen_values = true, default_value = "0,0,0")]
    pub rotation_deg: [f64; 3],
    /// Print one JSON object on stdout instead of text.
    #[arg(long)]
    pub json: bool,
    /// Print no warnings.
    #[arg(long, short)]
    pub quiet: bool,
    /// Take the struts massless (the paper's equivalent model).
    #[arg(long)]
    pub massless_legs: bool,
}

/// The pose given on the command line.
pub fn pose_of(translation: &[f64; 3], rotation_deg: &[f64; 3]) -> Pose {
    hexaflex::summary::pose::pose_of(translation, rotation_deg)
}

/// Runs the subcommand.
pub fn run(args: &Args) -> Result<()> {
    let mut loaded = load(args.model.as_deref(), args.quiet)?;
    crate::cmd::analyze::analysed_model(&mut loaded, args.massless_legs);
    let pose = pose_of(&args.translation, &args.rotation_deg);
    let analysis = PoseAnalysis::try_new(&loaded.model, &pose)?;
    let report = Report::new(&loaded, &analysis);
    // No NaN or infinity reaches the output, in either form.
    crate::finite::check(&report)?;
    if args.json {
        emit(None, &crate::output::json(&report)?)?;
    } else {
        emit(None, &text(&report))?;
    }
    Ok(())
}

/// Entries below this fraction of the matrix's largest are round-off, shown as 0 in text.
const SHOW_AS_ZERO: f64 = 1e-12;

fn text(r: &Report) -> String {
    let mut o = String::new();
    let v = |x: [f64; 3], s: f64| format!("[{:.4}, {:.4}, {:.4}]", x[0] * s, x[1] * s, x[2] * s);
    let _ = writeln!(o, "{} at a commanded pose\n  model: {}", r.name, r.source);
    let _ = writeln!(
        o,
        "  translation {} mm, rotation vector {} deg, about the reference point {} m\n",
        v(r.translation, 1e3),
        v(r.rotation_deg, 1.0),
        v(r.reference_point, 1.0)
    );
    let _ = writeln!(
        o,
        "Legs at their commanded lengths (k = EA/l at that length for beam legs)"
    );
    let _ = writeln!(
        o,
        "  leg   length m   change mm   k_axial N/m   base joint deg   platform joint deg"
    );
    for i in 0..6 {
        let _ = writeln!(
            o,
            "  {:>3} {:>10.6} {:>+11.4} {:>13.6e} {:>16.4} {:>20.4}",
            i + 1,
            r.leg_lengths_m[i],
            r.leg_length_changes_m[i] * 1e3,
            r.leg_stiffness_n_per_m[i],
            r.base_joint_angles_deg[i],
            r.platform_joint_angles_deg[i]
        );
    }
    let _ = writeln!(
        o,
        "\nStiffness K at the displaced reference point {} m, displaced platform axes (N/m, N/rad, N m/rad)",
        v(r.displaced_reference_point, 1.0)
    );
    let max = r
        .stiffness
        .iter()
        .flatten()
        .fold(0.0_f64, |a, x| a.max(x.abs()));
    let k = Mat6::from_fn(|i, j| {
        let x = r.stiffness[i][j];
        if x.abs() < SHOW_AS_ZERO * max { 0.0 } else { x }
    });
    o.push_str(&matrix6(&k, &DOF_NAMES));
    let _ = writeln!(o, "\nNatural frequencies (Hz)");
    for (j, f) in r.frequencies_hz.iter().enumerate() {
        let _ = writeln!(o, "  mode {}  {:>10.4}", j + 1, f);
    }
    o
}
