//! `hexaflex sensitivity`: the derivative of each natural frequency with respect to each
//! numeric model key, analytically (`hexaflex::sensitivity`), as a table of normalised
//! sensitivities `(p / f) df/dp` (for keys whose value is zero, where that is zero by
//! definition, `df/dp` in Hz per unit instead), or as JSON. `--check` compares every value
//! with finite differences of the re-solved model.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args as ClapArgs;
use hexaflex::sensitivity::Sensitivities;
use hexaflex::summary::sensitivity::largest;

use crate::load::load;

/// Arguments of `hexaflex sensitivity`.
#[derive(ClapArgs)]
pub struct Args {
    /// Model file (TOML). Without one, the paper's built-in case study.
    pub model: Option<PathBuf>,
    /// Print one JSON object on stdout instead of text.
    #[arg(long)]
    pub json: bool,
    /// Also compute every derivative by central differences of the re-solved model and state
    /// a verdict: exit 1 when any key deviates by more than `--tolerance`.
    #[arg(long)]
    pub check: bool,
    /// The largest relative deviation `--check` accepts.
    #[arg(long, default_value_t = 1e-6, value_parser = crate::cmd::analyze::positive_f64)]
    pub tolerance: f64,
    /// Print no warnings.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Runs the subcommand.
pub fn run(args: &Args) -> Result<()> {
    let loaded = load(args.model.as_deref(), args.quiet)?;
    let resolve = crate::load::resolver(args.model.as_deref());
    let s = Sensitivities::try_new_with(&loaded.file, &resolve).context("sensitivity")?;
    // Relative deviation of each key's analytic derivatives from finite differences.
    let deviations = if args.check {
        Some(hexaflex::summary::sensitivity::deviations(&loaded, &s)?)
    } else {
        None
    };
    crate::finite::check(&(&s, &deviations))?;
    if args.json {
        let v = hexaflex::summary::sensitivity::report(
            &loaded,
            &s,
            deviations.as_deref().map(|d| (d, args.tolerance)),
        )?;
        crate::output::emit(None, &crate::output::json(&v)?)?;
        return verdict(deviations.as_deref(), args.tolerance);
    }
    let mut out = String::new();
    let _ = writeln!(out, "Frequency sensitivities: {}", loaded.model.name);
    let _ = writeln!(out, "  model: {}", loaded.origin());
    let _ = write!(
        out,
        "\nNormalised sensitivities (p / f) df/dp\n{:<28}{:>14}",
        "key", "value"
    );
    let freq_header = |out: &mut String| {
        for f in &s.frequencies_hz {
            let _ = write!(out, "{:>11}", format!("{f:.2} Hz"));
        }
        out.push('\n');
    };
    freq_header(&mut out);
    for p in s.parameters.iter().filter(|p| p.value != 0.0) {
        let _ = write!(out, "{:<28}{:>14.6e}", p.key, p.value);
        for &v in &p.normalised {
            let _ = write!(out, "{:>11.4}", clean(v));
        }
        out.push('\n');
    }
    let zero: Vec<_> = s.parameters.iter().filter(|p| p.value == 0.0).collect();
    if !zero.is_empty() {
        let _ = write!(
            out,
            "\nKeys whose value is zero: df/dp (Hz per unit of the key)\n{:<42}",
            "key"
        );
        freq_header(&mut out);
        for p in zero {
            let _ = write!(out, "{:<42}", p.key);
            for &v in &p.frequency_derivatives_hz {
                let _ = write!(out, "{:>11.3e}", clean(v));
            }
            out.push('\n');
        }
    }
    let _ = writeln!(
        out,
        "\nRepeated frequencies: the pair's two derivatives, ascending (the lower mode gets the smaller)."
    );
    if let Some(d) = &deviations {
        let worst = largest(d);
        let _ = writeln!(
            out,
            "Finite-difference check: largest relative deviation {worst:.2e} over {} keys, tolerance {:.1e}: {}",
            d.len(),
            args.tolerance,
            if worst <= args.tolerance {
                "PASS"
            } else {
                "FAIL"
            }
        );
    }
    crate::output::emit(None, &out)?;
    verdict(deviations.as_deref(), args.tolerance)
}

/// `Err` (exit 1) when the check ran and failed.
fn verdict(deviations: Option<&[f64]>, tolerance: f64) -> Result<()> {
    match deviations {
        Some(d) if largest(d).is_nan() || largest(d) > tolerance => anyhow::bail!(
            "sensitivity --check failed: largest relative deviation {:.2e} from central differences exceeds the tolerance {tolerance:.1e}",
            largest(d)
        ),
        _ => Ok(()),
    }
}

/// Rounds away the round-off of a derivative that is zero by symmetry (below 1e-12 of one).
fn clean(v: f64) -> f64 {
    if v.abs() < 1e-12 { 0.0 } else { v }
}
