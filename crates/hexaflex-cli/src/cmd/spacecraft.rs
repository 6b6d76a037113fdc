//! `hexaflex spacecraft`: the free-floating spacecraft's coupled modes (rigid-body, hexapod,
//! appendage) and the coupling report: strain-energy shares, shifts from the uncoupled modes,
//! which modes interact and the closest hexapod-appendage pair.

use std::fmt::Write;
use std::path::PathBuf;

use anyhow::Result;
use clap::Args as ClapArgs;
use hexaflex::spacecraft::{CouplingReport, INTERACTION_FRACTION, Subsystem};
use serde::Serialize;

use crate::load::load;
use crate::output::emit;

/// Arguments of `hexaflex spacecraft`.
#[derive(ClapArgs)]
pub struct Args {
    /// Model file (TOML) with `[base] kind = "free"`. Without one, the paper's built-in case
    /// (whose base is fixed, so this fails).
    pub model: Option<PathBuf>,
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

#[derive(Serialize)]
struct ModeReport {
    mode: usize,
    frequency_hz: f64,
    subsystem: String,
    strain_energy_fractions: Vec<(String, f64)>,
    uncoupled_hz: Option<f64>,
    shift_percent: Option<f64>,
    interacts: bool,
}

#[derive(Serialize)]
struct ClosestReport {
    hexapod_mode: usize,
    appendage_mode: usize,
    separation_hz: f64,
}

/// The JSON shape of `spacecraft --json`.
#[derive(Serialize)]
struct Report {
    name: String,
    physics: Vec<&'static str>,
    dofs: Vec<String>,
    fixed_base_hz: Vec<f64>,
    cantilevered_hz: Vec<(String, Vec<f64>)>,
    interaction_fraction: f64,
    modes: Vec<ModeReport>,
    closest: Option<ClosestReport>,
}

/// Runs the subcommand.
pub fn run(args: &Args) -> Result<()> {
    let mut loaded = load(args.model.as_deref(), args.quiet)?;
    crate::cmd::analyze::analysed_model(&mut loaded, args.massless_legs);
    let model = &loaded.model;
    let c = CouplingReport::try_new(model)?;
    let parts: Vec<String> = std::iter::once("hexapod".to_string())
        .chain(model.appendages.iter().map(|a| a.name.clone()))
        .collect();
    let report = Report {
        physics: crate::cmd::analyze::physics_names(&loaded.model),
        name: model.name.clone(),
        dofs: hexaflex::LinearSystem::of_model(model).dofs().to_vec(),
        fixed_base_hz: c.fixed_base_hz.clone(),
        cantilevered_hz: c.cantilevered_hz.clone(),
        interaction_fraction: INTERACTION_FRACTION,
        modes: c
            .modes
            .iter()
            .enumerate()
            .map(|(j, m)| ModeReport {
                mode: j + 1,
                frequency_hz: m.frequency_hz,
                subsystem: c.subsystem_name(m.subsystem),
                strain_energy_fractions: parts
                    .iter()
                    .cloned()
                    .zip(m.strain_energy_fractions.iter().copied())
                    .collect(),
                uncoupled_hz: m.uncoupled_hz,
                shift_percent: m.relative_shift().map(|s| 100.0 * s),
                interacts: m.interacts,
            })
            .collect(),
        closest: c.closest.map(|s| ClosestReport {
            hexapod_mode: s.hexapod_mode + 1,
            appendage_mode: s.appendage_mode + 1,
            separation_hz: s.separation_hz,
        }),
    };
    // No NaN or infinity reaches the output, in either form.
    crate::finite::check(&report)?;
    if args.json {
        emit(None, &crate::output::json(&report)?)?;
        return Ok(());
    }
    let mut o = String::new();
    let _ = writeln!(o, "{}: free-floating spacecraft", report.name);
    let _ = writeln!(
        o,
        "  {} DOFs: platform and main body twists at the reference point, then {} appendage mode(s)",
        report.dofs.len(),
        report.dofs.len() - 12
    );
    let _ = writeln!(
        o,
        "  hexapod on a fixed base: {} Hz",
        join(&report.fixed_base_hz)
    );
    for (name, f) in &report.cantilevered_hz {
        let _ = writeln!(o, "  {name} cantilevered: {} Hz", join(f));
    }
    let _ = writeln!(
        o,
        "\nCoupled modes (strain-energy shares; * = another subsystem holds at least {:.0}%)",
        100.0 * INTERACTION_FRACTION
    );
    let _ = write!(o, "  mode  frequency Hz  subsystem       ");
    for p in &parts {
        let _ = write!(o, "{:>14}", truncate(p, 13));
    }
    let _ = writeln!(o, "   uncoupled Hz    shift");
    for (m, cm) in report.modes.iter().zip(&c.modes) {
        let _ = write!(
            o,
            "  {:>4} {:>13.4}  {:<15}{}",
            m.mode,
            m.frequency_hz,
            truncate(&m.subsystem, 15),
            if m.interacts { "*" } else { " " }
        );
        if cm.subsystem == Subsystem::RigidBody {
            let _ = writeln!(o, "{:>width$}", "rigid-body mode", width = 14 * parts.len());
            continue;
        }
        for (_, f) in &m.strain_energy_fractions {
            let _ = write!(o, "{:>13.2}%", 100.0 * f);
        }
        match (m.uncoupled_hz, m.shift_percent) {
            (Some(u), Some(s)) => {
                let _ = writeln!(o, " {u:>14.4} {s:>+7.2}%");
            }
            _ => o.push('\n'),
        }
    }
    if let Some(cl) = &report.closest {
        let _ = writeln!(
            o,
            "\nClosest hexapod and appendage modes: {} and {}, {:.4} Hz apart",
            cl.hexapod_mode, cl.appendage_mode, cl.separation_hz
        );
    }
    emit(None, &o)?;
    Ok(())
}

fn join(f: &[f64]) -> String {
    f.iter()
        .map(|x| format!("{x:.4}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn truncate(s: &str, n: usize) -> String {
    s.chars().take(n).collect()
}
