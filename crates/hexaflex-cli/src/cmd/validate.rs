//! `hexaflex validate`: the equivalent-stiffness model against the nonlinear multibody hexapod
//! (the paper's Section 4.4): linearisation, the Table A2 impulses identified, the strut-mass
//! study and, on request, the amplitude sweep.

use std::fmt::Write;
use std::path::PathBuf;

use anyhow::{Result, bail};
use clap::Args as ClapArgs;
use hexaflex::multibody::simulation::DEFAULT_STEPS_PER_PERIOD;
use hexaflex::response::TABLE_A2_IMPULSE;
use hexaflex::summary::validate::{Options, Report, checks};
use hexaflex::validation::{
    DEFAULT_LEG_MASS_RATIOS, DEFAULT_SWEEP_TOLERANCE, PAPER_CRITERION, Validation,
};

use crate::cmd::analyze::positive_f64;
use crate::load::{Loaded, load};
use crate::output::emit;

/// Arguments of `hexaflex validate`.
#[derive(ClapArgs)]
pub struct Args {
    /// Model file (TOML). Without one, the paper's built-in case study.
    pub model: Option<PathBuf>,
    /// Print one JSON object on stdout instead of text.
    #[arg(long)]
    pub json: bool,
    /// Impulse of each Table A2 case (N s for forces, N m s for torques).
    #[arg(long, default_value_t = TABLE_A2_IMPULSE, value_parser = positive_f64, allow_negative_numbers = true)]
    pub impulse: f64,
    /// Run one case only: fx, fy, fz, tx, ty or tz.
    #[arg(long)]
    pub input: Option<String>,
    /// Pass tolerance on relative frequency and amplitude errors (the paper's 10%).
    #[arg(long, default_value_t = PAPER_CRITERION, value_parser = positive_f64, allow_negative_numbers = true)]
    pub tolerance: f64,
    /// Leg-mass ratios of the strut-mass study (each strut's mass over the platform's, in
    /// (0, 1]), comma-separated.
    #[arg(long, value_delimiter = ',', default_values_t = DEFAULT_LEG_MASS_RATIOS, allow_negative_numbers = true)]
    pub leg_mass_ratio: Vec<f64>,
    /// Steps per period of the highest linearised mode.
    #[arg(long, default_value_t = DEFAULT_STEPS_PER_PERIOD as f64, value_parser = positive_f64, allow_negative_numbers = true)]
    pub steps_per_period: f64,
    /// The step in seconds (instead of --steps-per-period).
    #[arg(long, value_parser = positive_f64, allow_negative_numbers = true, conflicts_with = "steps_per_period")]
    pub dt: Option<f64>,
    /// Simulated span in seconds (default: 20 periods of the slowest mode).
    #[arg(long, value_parser = positive_f64, allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Also scale the impulse over six decades and report where linearity ends.
    #[arg(long)]
    pub amplitude_sweep: bool,
    /// The sweep's threshold on the relative frequency drift.
    #[arg(long, default_value_t = DEFAULT_SWEEP_TOLERANCE, value_parser = positive_f64, allow_negative_numbers = true)]
    pub sweep_tolerance: f64,
    /// Print no warnings.
    #[arg(long, short)]
    pub quiet: bool,
}

impl Args {
    /// The options as the library takes them.
    fn options(&self) -> Options {
        Options {
            impulse: self.impulse,
            input: self.input.clone(),
            tolerance: self.tolerance,
            leg_mass_ratio: self.leg_mass_ratio.clone(),
            steps_per_period: self.steps_per_period,
            dt: self.dt,
            duration: self.duration,
            amplitude_sweep: self.amplitude_sweep,
            sweep_tolerance: self.sweep_tolerance,
        }
    }
}

/// Runs the subcommand.
pub fn run(args: &Args) -> Result<()> {
    let loaded = load(args.model.as_deref(), args.quiet)?;
    let options = args.options();
    options.settings()?;
    let bar = crate::cmd::verify::spinner(
        args.quiet,
        "validate",
        "nonlinear multibody simulations and identification",
    );
    let v = hexaflex::summary::validate::run(&loaded, &options);
    bar.finish_and_clear();
    let v = v?;
    let report = Report::new(&loaded, &v);
    crate::finite::check(&report)?;
    let out = if args.json {
        crate::output::json(&report)?
    } else {
        text(&loaded, &v)
    };
    emit(None, &out)?;
    if !v.pass() {
        let (passed, total) = checks(&v);
        bail!(
            "validation failed: {} of {total} oscillations outside the {} tolerance (see the report)",
            total - passed,
            v.tolerance
        );
    }
    Ok(())
}

fn opt(x: Option<f64>, f: impl Fn(f64) -> String) -> String {
    x.map_or_else(|| "-".to_string(), f)
}

fn text(loaded: &Loaded, v: &Validation) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "{}", loaded.model.name);
    let _ = writeln!(out, "  model: {}", loaded.origin());
    let r = &v.run;
    let _ = writeln!(
        out,
        "  nonlinear multibody model ({} base{}), {}: step {:.4e} s ({:.0} per period of the highest mode), {:.4} s ({} steps)",
        if v.free_base { "free" } else { "fixed" },
        if v.free_base {
            "; outputs relative to it"
        } else {
            ""
        },
        r.integrator.to_uppercase(),
        r.step_s,
        r.steps_per_period,
        r.duration_s,
        r.steps
    );
    let _ = writeln!(
        out,
        "{}",
        hexaflex_report::report::verification::record_text(&v.record, r.duration_s)
    );
    let (below, clusters) = v
        .impulse_cases
        .iter()
        .fold((0, 0), |(b, k), c| (b + c.below_floor, k + c.clusters));
    let _ = writeln!(
        out,
        "  checked: terms of at least {:e} of each case's largest oscillation; {below} terms below that floor not checked; {clusters} clusters of near-degenerate terms compared by their combined response",
        hexaflex::validation::MIN_TERM_RATIO
    );
    let l = &v.linearization;
    let _ = writeln!(
        out,
        "\nLinearisation about equilibrium (central differences, steps {:.1e} m, {:.1e} rad)",
        l.fd_steps[0], l.fd_steps[1]
    );
    let _ = writeln!(
        out,
        "  K against the equivalent model: {:.2e} relative (finite-difference estimate {:.2e})",
        l.stiffness_rel_error, l.fd_error_estimate
    );
    if let Some(c) = l.damping_rel_error {
        let _ = writeln!(out, "  C against the equivalent model: {c:.2e} relative");
    }
    let _ = writeln!(
        out,
        "  {:>4} {:>14} {:>14} {:>11}",
        "mode", "equivalent Hz", "linearised Hz", "rel. diff"
    );
    for (j, (a, b)) in l
        .equivalent_frequencies_hz
        .iter()
        .zip(&l.frequencies_hz)
        .enumerate()
    {
        let _ = writeln!(
            out,
            "  {:>4} {a:>14.6} {b:>14.6} {:>11.2e}",
            j + 1,
            (b - a).abs() / a
        );
    }
    if let Some(rows) = &v.segmented_struts {
        let _ = writeln!(
            out,
            "\nBeam struts discretised (rigid segments joined by the section's springs), linearised against the equivalent K (goal {:e} at the finest)",
            hexaflex::validation::SEGMENTED_TOLERANCE
        );
        let _ = writeln!(
            out,
            "  {:>8} {:>12} {:>8}",
            "segments", "K rel. err", "order"
        );
        for r in rows {
            let _ = writeln!(
                out,
                "  {:>8} {:>12.3e} {:>8}",
                r.segments,
                r.stiffness_rel_error,
                opt(r.observed_order, |o| format!("{o:.3}"))
            );
        }
    }
    let _ = writeln!(
        out,
        "\nTable A2 impulses ({} N s / N m s) through the nonlinear model, identified blind; tolerance {}",
        v.impulse, v.tolerance
    );
    let _ = writeln!(
        out,
        "  {:<5} {:<4} {:<9} {:>12} {:>12} {:>9} {:>13} {:>13} {:>9}  pass",
        "input", "dof", "term", "f Hz", "f id. Hz", "f err", "amplitude", "amp. id.", "amp err",
    );
    for c in &v.impulse_cases {
        for o in &c.outputs {
            for t in &o.terms {
                let _ = writeln!(
                    out,
                    "  {:<5} {:<4} {:<9} {:>12.6} {:>12} {:>9} {:>13.6e} {:>13} {:>9}  {}",
                    c.input,
                    o.dof,
                    t.kind,
                    t.expected_frequency_hz,
                    opt(t.identified_frequency_hz, |x| format!("{x:.6}")),
                    opt(t.frequency_rel_error, |x| format!("{x:.2e}")),
                    t.expected_amplitude,
                    opt(t.identified_amplitude, |x| format!("{x:.6e}")),
                    opt(t.amplitude_rel_error, |x| format!("{x:.2e}")),
                    if !t.checked {
                        "below floor"
                    } else if t.pass {
                        "yes"
                    } else {
                        "NO"
                    }
                );
            }
        }
        let _ = writeln!(
            out,
            "  {:<5} energy balance {:.2e} relative",
            c.input, c.energy_relative_drift
        );
    }
    let (passed, total) = checks(v);
    let _ = writeln!(
        out,
        "  {passed} of {total} oscillations within {}: {}",
        v.tolerance,
        if v.pass() { "PASS" } else { "FAIL" }
    );
    let _ = writeln!(
        out,
        "\nStrut mass (each strut two slender rods, r times the platform's mass; f0 the equivalent model)"
    );
    for row in &v.mass_study {
        let _ = writeln!(
            out,
            "  r = {}: linearised vs exact small-motion {:.1e}, identified vs exact {}{}, energy {:.1e}",
            row.leg_mass_ratio,
            row.linearized_rel_error,
            opt(row.identified_rel_error, |x| format!("{x:.1e}")),
            match row.clustered_modes {
                0 => String::new(),
                n => format!(
                    " ({n} modes closer than the record resolves: as clusters, against the exact model's response identified alike)"
                ),
            },
            row.energy_relative_drift
        );
        let _ = writeln!(
            out,
            "  {:>4} {:>12} {:>12} {:>12} {:>11} {:>10}",
            "mode", "linear. Hz", "exact Hz", "ident. Hz", "shift", "shift / r"
        );
        for j in 0..row.frequencies_hz.len() {
            let _ = writeln!(
                out,
                "  {:>4} {:>12.5} {:>12.5} {:>12} {:>11.3e} {:>10.4}",
                j + 1,
                row.frequencies_hz[j],
                row.exact_frequencies_hz[j],
                opt(row.identified_frequencies_hz[j], |x| format!("{x:.5}")),
                row.relative_shift[j],
                row.relative_shift[j] / row.leg_mass_ratio
            );
        }
    }
    if let Some(s) = &v.amplitude_sweep {
        let _ = writeln!(
            out,
            "\nAmplitude sweep (largest primary-frequency drift from the linear model over the cases)"
        );
        let _ = writeln!(
            out,
            "  {:>12} {:>14} {:>14} {:>12} {:>10}",
            "impulse", "peak transl. m", "peak rot. rad", "f drift", "energy"
        );
        for l in &s.levels {
            let _ = writeln!(
                out,
                "  {:>12.3e} {:>14.3e} {:>14.3e} {:>12} {:>10.1e}{}",
                l.impulse,
                l.peak_translation_m,
                l.peak_rotation_rad,
                opt(l.max_frequency_drift, |x| format!("{x:.2e}")),
                l.energy_relative_drift,
                l.failure
                    .as_ref()
                    .map_or(String::new(), |f| format!("  stopped: {f}"))
            );
        }
        let _ = match s.linear_up_to_impulse {
            Some(i) => writeln!(
                out,
                "  linear to within {} up to an impulse of {i:.3e} N s",
                s.tolerance
            ),
            None => writeln!(
                out,
                "  the frequency drift exceeds {} at every level",
                s.tolerance
            ),
        };
    }
    out
}
