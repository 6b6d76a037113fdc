//! `hexaflex check`: the model's `[requirements]`, each with its value, limit and margin; exits
//! non-zero when one fails (for continuous-integration pipelines).

use std::fmt::Write;
use std::path::PathBuf;

use anyhow::{Result, bail};
use clap::Args as ClapArgs;
use hexaflex::requirements::RequirementsReport;
use serde::Serialize;

use crate::load::load;
use crate::output::emit;

/// Arguments of `hexaflex check`.
#[derive(ClapArgs)]
pub struct Args {
    /// Model file (TOML) with a `[requirements]` table.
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
struct OutcomeReport {
    key: &'static str,
    value: f64,
    limit: f64,
    unit: &'static str,
    margin: f64,
    relative_margin: f64,
    passed: bool,
    detail: String,
}

#[derive(Serialize)]
struct LoadReport {
    wrench: [f64; 6],
    leg_forces_n: [f64; 6],
    leg_deflections_m: [f64; 6],
}

/// The JSON shape of `check --json`.
#[derive(Serialize)]
struct Report {
    name: String,
    physics: Vec<&'static str>,
    passed: bool,
    requirements: Vec<OutcomeReport>,
    quasi_static_load: Option<LoadReport>,
}

/// Runs the subcommand.
pub fn run(args: &Args) -> Result<()> {
    let mut loaded = load(args.model.as_deref(), args.quiet)?;
    crate::cmd::analyze::analysed_model(&mut loaded, args.massless_legs);
    let r = RequirementsReport::try_new(&loaded.model)?;
    let report = Report {
        physics: crate::cmd::analyze::physics_names(&loaded.model),
        name: loaded.model.name.clone(),
        passed: r.failed().next().is_none(),
        requirements: r
            .outcomes
            .iter()
            .map(|o| OutcomeReport {
                key: o.key,
                value: o.value,
                limit: o.limit,
                unit: o.unit,
                margin: o.margin,
                relative_margin: o.relative_margin(),
                passed: o.passed,
                detail: o.detail.clone(),
            })
            .collect(),
        quasi_static_load: r.load.map(|l| LoadReport {
            wrench: l.wrench.into(),
            leg_forces_n: l.leg_forces_n,
            leg_deflections_m: l.leg_deflections_m,
        }),
    };
    // No NaN or infinity reaches the output, in either form.
    crate::finite::check(&report)?;
    if args.json {
        emit(None, &crate::output::json(&report)?)?;
    } else {
        emit(None, &text(&report))?;
    }
    if r.outcomes.is_empty() && !args.quiet {
        eprintln!(
            "warning: {}: no [requirements] in the model: nothing to check",
            loaded.origin()
        );
    }
    let failed: Vec<String> = r
        .failed()
        .map(|o| format!("{} (margin {:.4e} {})", o.key, o.margin, o.unit))
        .collect();
    if !failed.is_empty() {
        bail!(
            "{} of {} requirement(s) not met: {}",
            failed.len(),
            r.outcomes.len(),
            failed.join(", ")
        );
    }
    Ok(())
}

fn text(r: &Report) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "{}: requirements", r.name);
    if let Some(l) = &r.quasi_static_load {
        let f: Vec<String> = l.leg_forces_n.iter().map(|x| format!("{x:.1}")).collect();
        let _ = writeln!(
            o,
            "  quasi-static load on the platform [{}] N, N m: leg forces [{}] N (tension positive)",
            l.wrench.map(|x| format!("{x:.1}")).join(", "),
            f.join(", ")
        );
    }
    let _ = writeln!(
        o,
        "  {:<24} {:>14} {:>14} {:>14} {:>9}  status  where",
        "requirement", "value", "limit", "margin", "margin %"
    );
    for q in &r.requirements {
        let _ = writeln!(
            o,
            "  {:<24} {:>11.4e} {:<2} {:>11.4e} {:<2} {:>+11.4e} {:<2} {:>+8.1}%  {:<6}  {}",
            q.key,
            q.value,
            q.unit,
            q.limit,
            q.unit,
            q.margin,
            q.unit,
            100.0 * q.relative_margin,
            if q.passed { "pass" } else { "FAIL" },
            q.detail
        );
    }
    o
}
