//! `hexaflex check`: the model's `[requirements]`, each with its value, limit and margin; exits
//! non-zero when one fails (for continuous-integration pipelines).

use std::fmt::Write;
use std::path::PathBuf;

use anyhow::{Result, bail};
use clap::Args as ClapArgs;
use hexaflex::requirements::RequirementsReport;
use hexaflex::summary::check::Report;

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

/// Runs the subcommand.
pub fn run(args: &Args) -> Result<()> {
    let mut loaded = load(args.model.as_deref(), args.quiet)?;
    crate::cmd::analyze::analysed_model(&mut loaded, args.massless_legs);
    let r = RequirementsReport::try_new(&loaded.model)?;
    let report = Report::new(&loaded.model, &r);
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
