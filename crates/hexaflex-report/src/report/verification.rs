//! The report's verification section (the paper's Section 4.3): the linear two-body model
//! integrated in time under each Table A2 impulse (`hexaflex::verification`, RK4 at its
//! defaults), the oscillations identified blind from the signal and compared with the analytic
//! ones; a table of every checked term and the checks against the tolerances (its time series
//! feed the response figures, `super::response`).

use anyhow::{Context, Result};
use hexaflex::Model;
use hexaflex::verification::{RecordChoice, Verification, VerifySettings, verify};

use super::checks::Check;
use super::html::{Page, fixed, sci};

/// Runs the verification with its time series kept, for every Table A2 input or only `input`.
pub fn run(model: &Model, impulse: f64, input: Option<usize>) -> Result<Verification> {
    let settings = VerifySettings {
        impulse,
        keep_series: true,
        inputs: input.map(|i| vec![i]),
        ..VerifySettings::default()
    };
    verify(model, &settings).context("verification")
}

/// The verification's checks: every checked term's amplitude and frequency errors (over the
/// identified ones; a checked term that was not identified is counted by its own check, so that
/// no value is infinite).
pub fn checks(v: &Verification) -> Vec<Check> {
    const S: &str = "Verification";
    let (mut amp, mut freq, mut missing) = (0.0_f64, 0.0_f64, 0usize);
    for case in &v.cases {
        for out in &case.outputs {
            for t in out.terms.iter().filter(|t| t.checked) {
                match t.amplitude_rel_error {
                    Some(e) => amp = amp.max(e),
                    None => missing += 1,
                }
                if let Some(e) = t.frequency_rel_error {
                    freq = freq.max(e);
                }
            }
        }
    }
    let silent = v
        .cases
        .iter()
        .flat_map(|c| c.silent.iter().map(|s| s.relative_peak - s.relative_bound))
        .fold(0.0, f64::max);
    vec![
        Check::at_most(
            S,
            "Checked terms identified: terms not found",
            missing as f64,
            0.0,
        ),
        Check::at_most(
            S,
            "Identified amplitudes: max relative error",
            amp,
            v.amplitude_tolerance,
        ),
        Check::at_most(
            S,
            "Identified frequencies: max relative error",
            freq,
            v.frequency_tolerance,
        ),
        Check::at_most(
            S,
            "DOFs without a checked response move no more than their terms allow: max excess over the bound, relative to the case's largest amplitude",
            silent,
            0.0,
        ),
        Check::above(
            S,
            "Every case passes its own checks (1 = yes)",
            f64::from(u8::from(v.pass())),
            0.5,
        ),
    ]
}

/// The section's table.
pub fn section(body: &mut Page, v: &Verification) {
    // HTML: the numbers carry <sup> exponents (no user text here).
    body.p_html(&format!(
        "{}, step {} s ({} steps per period of the {} Hz mode), {} s simulated ({} periods of the slowest mode); tolerances {} (amplitude) and {} (frequency), relative.",
        v.integrator,
        sci(v.step_s, 4),
        fixed(v.steps_per_period, 1),
        fixed(v.highest_frequency_hz, 2),
        fixed(v.duration_s, 4),
        fixed(v.slowest_periods, 1),
        sci(v.amplitude_tolerance, 2),
        sci(v.frequency_tolerance, 2)
    ));
    let (below, clusters) = v.below_floor_and_clusters();
    body.p(&format!(
        "{} Terms of at least {} of each case's largest oscillation are checked; {below} terms below that floor are listed, not checked; {clusters} clusters of near-degenerate terms are compared by their combined response (a reference identification of the sampled analytic signal).{}",
        record_text(&v.record, v.duration_s).trim(),
        v.min_term_ratio,
        if v.switched_to_exact {
            " The exact discretisation replaced RK4, which would have needed too many steps."
        } else {
            ""
        }
    ));
    let mut rows = Vec::new();
    for case in &v.cases {
        for out in &case.outputs {
            for t in &out.terms {
                rows.push(vec![
                    case.input.clone(),
                    out.dof.clone(),
                    format!("{:?}", t.kind).to_lowercase(),
                    fixed(t.expected.frequency_hz, 4),
                    t.identified_frequency_hz
                        .map_or("—".into(), |f| fixed(f, 4)),
                    sci(t.expected.amplitude, 7),
                    t.identified_amplitude.map_or("—".into(), |a| sci(a, 7)),
                    t.frequency_rel_error.map_or("—".into(), |e| sci(e, 2)),
                    t.amplitude_rel_error.map_or("—".into(), |e| sci(e, 2)),
                    if !t.checked {
                        "below floor".into()
                    } else if t.pass {
                        "<span class=\"pass\">pass</span>".into()
                    } else {
                        "<span class=\"fail\">FAIL</span>".into()
                    },
                ]);
            }
        }
    }
    body.table(
        "verification",
        "Verification: analytic and identified oscillations of every output of every Table A2 case",
        &[
            "input",
            "output",
            "term",
            "expected f (Hz)",
            "identified f (Hz)",
            "expected amplitude",
            "identified amplitude",
            "f rel. error",
            "amplitude rel. error",
            "result",
        ],
        &rows,
    );
}

/// How the record length was chosen, in one line (shared with `validate`).
pub fn record_text(r: &RecordChoice, duration_s: f64) -> String {
    match (r.resolving_s, r.closest_pair_hz) {
        (Some(t), Some((f1, f2))) if r.capped => format!(
            "  record: {duration_s:.6} s; the closest checked pair, {f1:.4} and {f2:.4} Hz, needs {t:.4} s to be resolved (over the automatic limit): close pairs are compared as clusters; --duration {t:.4} would resolve them"
        ),
        (Some(t), Some((f1, f2))) if r.lengthened => format!(
            "  record: {duration_s:.6} s, lengthened from {:.6} s to resolve the closest checked pair, {f1:.4} and {f2:.4} Hz ({t:.4} s needed)",
            r.requested_s
        ),
        _ => {
            format!("  record: {duration_s:.6} s, which resolves every pair of checked frequencies")
        }
    }
}
