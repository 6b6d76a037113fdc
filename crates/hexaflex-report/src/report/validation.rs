//! The report's validation and strut-mass sections (the paper's Section 4.4): the equivalent
//! model against the nonlinear multibody hexapod, through the library's
//! `hexaflex::validation::validate` (what `hexaflex validate` runs, at its defaults): the
//! linearisation, the Table A2 impulses integrated by RKMK4 and identified blind against the
//! analytic response with the paper's 10% criterion and each run's energy balance, and the
//! strut-mass study (linearised, exact small-motion and identified frequencies at each leg-mass
//! ratio, and their shift from the equivalent model). The checks hold the thresholds of the
//! validation issue (see the constants).

use anyhow::{Context, Result};
use hexaflex::Model;
use hexaflex::system::LinearSystem;
use hexaflex::validation::{ValidateSettings, Validation, validate};

use super::checks::Check;
use super::html::{Page, fixed, sci};

/// The linearised `K` against the equivalent model's, relative to `max|K|`: 1e-8, the validation
/// issue's number (central differences reach about 1e-10).
pub const LINEARIZATION_TOLERANCE: f64 = 1e-8;

/// The discretised beam struts' observed order of convergence may differ from the midpoint
/// rule's 2 by this much.
pub const ORDER_TOLERANCE: f64 = 0.1;

/// The largest energy departure of a run, `max |E + W_d - E(0)| / E(0)`: 1e-6, the validation
/// issue's bound for 0.5 s at the default step (the runs here are shorter).
pub const ENERGY_TOLERANCE: f64 = 1e-6;

/// Linearised and identified frequencies against the exact small-motion mass matrix of the
/// strut model: 1e-4 relative, the validation issue's number.
pub const STRUT_MASS_TOLERANCE: f64 = 1e-4;

/// The paper's case with massless struts: identified frequencies within 1e-5 relative of the
/// analytic ones, the validation issue's number.
pub const PAPER_FREQUENCY_TOLERANCE: f64 = 1e-5;

/// The paper's case: primary amplitudes within 1e-4 relative (the paper's Simscape model's).
pub const PAPER_AMPLITUDE_TOLERANCE: f64 = 1e-4;

/// Runs the validation as `hexaflex validate` does at its defaults, with the trajectories kept,
/// for every Table A2 input or only `input`, and the strut-mass study at `leg_mass_ratios`.
pub fn run(
    model: &Model,
    impulse: f64,
    input: Option<usize>,
    leg_mass_ratios: &[f64],
) -> Result<Validation> {
    let settings = ValidateSettings {
        impulse,
        inputs: input.map(|i| vec![i]),
        leg_mass_ratios: leg_mass_ratios.to_vec(),
        keep_series: true,
        ..ValidateSettings::default()
    };
    validate(model, &settings).context("validation")
}

/// The largest of the `values` present (0 with none): a missing one (a term not identified)
/// is counted by [`missing`]'s own check, so that no value is infinite.
fn worst(values: impl Iterator<Item = Option<f64>>) -> f64 {
    values.flatten().fold(0.0_f64, f64::max)
}

/// How many of `values` are missing.
fn missing(values: impl Iterator<Item = Option<f64>>) -> f64 {
    values.filter(Option::is_none).count() as f64
}

/// The validation's and the strut-mass study's checks; `paper_case` adds the validation
/// issue's tighter numbers for the paper's case.
pub fn checks(model: &Model, v: &Validation, paper_case: bool) -> Vec<Check> {
    const S: &str = "Validation";
    const M: &str = "Strut mass";
    let terms = || {
        v.impulse_cases
            .iter()
            .flat_map(|c| &c.outputs)
            .flat_map(|o| &o.terms)
            .filter(|t| t.checked)
    };
    // A damped model's expected amplitudes are the undamped ones: reported, not checked.
    let amplitudes_exact = LinearSystem::of_model(model).is_undamped();
    let freq = worst(terms().map(|t| t.frequency_rel_error));
    let amp = worst(terms().map(|t| t.amplitude_rel_error));
    let primary_amp = worst(
        terms()
            .filter(|t| t.kind == "primary")
            .map(|t| t.amplitude_rel_error),
    );
    let energy = v
        .impulse_cases
        .iter()
        .map(|c| c.energy_relative_drift)
        .fold(0.0, f64::max);
    let pct = fixed(100.0 * v.tolerance, 0);
    let mut out = vec![
        Check::at_most(
            S,
            "Checked terms identified in the nonlinear runs: terms not found",
            missing(terms().map(|t| t.frequency_rel_error)),
            0.0,
        ),
        Check::at_most(
            S,
            "Linearised multibody K against the equivalent K: max |ΔK| / max |K|",
            v.linearization.stiffness_rel_error,
            LINEARIZATION_TOLERANCE,
        ),
    ];
    if let Some(c) = v.linearization.damping_rel_error {
        out.push(Check::at_most(
            S,
            "Linearised multibody C against the equivalent C: max |ΔC| / max |C|",
            c,
            LINEARIZATION_TOLERANCE,
        ));
    }
    if let Some(rows) = &v.segmented_struts
        && let (Some(first), Some(last)) = (rows.get(1), rows.last())
    {
        out.push(Check::at_most(
            S,
            format!(
                "Beam struts as {} rigid segments: linearised K against the equivalent K, max |ΔK| / max |K|",
                last.segments
            ),
            last.stiffness_rel_error,
            hexaflex::validation::SEGMENTED_TOLERANCE,
        ));
        out.push(Check::at_most(
            S,
            format!(
                "Beam struts discretised: observed order of the K error from {} to {} segments, its distance from 2",
                rows[0].segments, first.segments
            ),
            first.observed_order.map_or(f64::INFINITY, |o| (o - 2.0).abs()),
            ORDER_TOLERANCE,
        ));
    }
    out.extend([
        Check::at_most(
            S,
            format!(
                "Table A2 impulses through the nonlinear model: identified frequencies, max relative error (paper's {pct}% criterion)"
            ),
            freq,
            v.tolerance,
        ),
    ]);
    if amplitudes_exact {
        out.push(Check::at_most(
            S,
            format!(
                "Table A2 impulses through the nonlinear model: identified amplitudes, max relative error (paper's {pct}% criterion)"
            ),
            amp,
            v.tolerance,
        ));
    }
    out.push(Check::above(
        S,
        format!("Every Table A2 case within the paper's {pct}% criterion (1 = yes)"),
        f64::from(u8::from(v.pass())),
        0.5,
    ));
    out.push(Check::at_most(
        S,
        "Energy balance of the nonlinear runs: max |E + W_d − E(0)| / E(0)",
        energy,
        ENERGY_TOLERANCE,
    ));
    if paper_case {
        out.push(Check::at_most(
            S,
            "Paper's case: identified frequencies against the analytic ones, max relative error",
            freq,
            PAPER_FREQUENCY_TOLERANCE,
        ));
        out.push(Check::at_most(
            S,
            "Paper's case: identified primary amplitudes, max relative error",
            primary_amp,
            PAPER_AMPLITUDE_TOLERANCE,
        ));
    }
    if !v.mass_study.is_empty() {
        let rows = &v.mass_study;
        out.push(Check::at_most(
            M,
            "Linearised frequencies against the exact small-motion mass matrix, max relative error over the ratios",
            rows.iter().map(|r| r.linearized_rel_error).fold(0.0, f64::max),
            STRUT_MASS_TOLERANCE,
        ));
        out.push(Check::at_most(
            M,
            "Strut-mass runs: modes not identified",
            missing(rows.iter().map(|r| r.identified_rel_error)),
            0.0,
        ));
        out.push(Check::at_most(
            M,
            "Identified frequencies against the exact small-motion mass matrix, max relative error over the ratios",
            worst(rows.iter().map(|r| r.identified_rel_error)),
            STRUT_MASS_TOLERANCE,
        ));
        out.push(Check::at_most(
            M,
            "Energy balance of the strut-mass runs: max |E + W_d − E(0)| / E(0)",
            rows.iter()
                .map(|r| r.energy_relative_drift)
                .fold(0.0, f64::max),
            ENERGY_TOLERANCE,
        ));
    }
    out
}

fn opt(x: Option<f64>, f: impl Fn(f64) -> String) -> String {
    x.map_or_else(|| "—".to_string(), f)
}

fn verdict(pass: bool) -> String {
    if pass {
        "<span class=\"pass\">pass</span>".into()
    } else {
        "<span class=\"fail\">FAIL</span>".into()
    }
}

/// The validation section's text and tables: the run, the linearisation, every identified
/// term of every Table A2 case, and each case's energy balance.
pub fn section(body: &mut Page, v: &Validation) {
    let r = &v.run;
    // HTML: the numbers carry <sup> exponents (no user text here).
    body.p_html(&format!(
        "The nonlinear multibody hexapod ({} base{}; struts {}), integrated by {}: step {} s ({} steps per period of the highest linearised mode), {} s ({} steps) per run, sampled every {} s for the identification; tolerance {} (the paper's criterion), relative.",
        if v.free_base { "free" } else { "fixed" },
        if v.free_base {
            ", outputs relative to it"
        } else {
            ""
        },
        if v.strut_mass_ratios.iter().all(|&m| m == 0.0) {
            "massless".to_string()
        } else {
            format!(
                "of the model file, {} of the platform's mass each on average",
                sci(v.strut_mass_ratios.iter().sum::<f64>() / 6.0, 3)
            )
        },
        r.integrator.to_uppercase(),
        sci(r.step_s, 4),
        fixed(r.steps_per_period, 0),
        fixed(r.duration_s, 4),
        r.steps,
        sci(r.sample_interval_s, 4),
        v.tolerance
    ));
    let l = &v.linearization;
    // HTML: the numbers carry <sup> exponents (no user text here).
    body.p_html(&format!(
        "Linearisation about equilibrium by central differences (steps {} m, {} rad): K against the equivalent model {} relative (finite-difference error estimate {}).",
        sci(l.fd_steps[0], 1),
        sci(l.fd_steps[1], 1),
        sci(l.stiffness_rel_error, 2),
        sci(l.fd_error_estimate, 2)
    ));
    if let Some(c) = l.damping_rel_error {
        body.p_html(&format!(
            "C (the legs' dampers and the modal damping, a viscous link between base and platform in the multibody model) against the equivalent model: {} relative.",
            sci(c, 2)
        ));
    }
    if let Some(segmented) = &v.segmented_struts {
        let rows: Vec<Vec<String>> = segmented
            .iter()
            .map(|r| {
                vec![
                    format!("{}", r.segments),
                    sci(r.stiffness_rel_error, 3),
                    opt(r.observed_order, |o| fixed(o, 3)),
                ]
            })
            .collect();
        body.table(
            "validation-segmented",
            "Validation: the multibody model with each beam strut as rigid segments joined by the section's springs (a Hencky chain with shear, no beam formula), linearised against the equivalent K",
            &["segments", "K rel. error", "observed order"],
            &rows,
        );
    }
    let rows: Vec<Vec<String>> = l
        .equivalent_frequencies_hz
        .iter()
        .zip(&l.frequencies_hz)
        .enumerate()
        .map(|(j, (a, b))| {
            vec![
                format!("{}", j + 1),
                fixed(*a, 6),
                fixed(*b, 6),
                sci((b - a).abs() / a, 2),
            ]
        })
        .collect();
    body.table(
        "validation",
        "Validation: linearised multibody frequencies against the equivalent model",
        &[
            "mode",
            "equivalent (Hz)",
            "linearised (Hz)",
            "rel. difference",
        ],
        &rows,
    );
    let mut rows = Vec::new();
    for c in &v.impulse_cases {
        for o in &c.outputs {
            for t in &o.terms {
                rows.push(vec![
                    c.input.clone(),
                    o.dof.clone(),
                    t.kind.to_string(),
                    fixed(t.expected_frequency_hz, 6),
                    opt(t.identified_frequency_hz, |f| fixed(f, 6)),
                    opt(t.frequency_rel_error, |e| sci(e, 2)),
                    sci(t.expected_amplitude, 6),
                    opt(t.identified_amplitude, |a| sci(a, 6)),
                    opt(t.amplitude_rel_error, |e| sci(e, 2)),
                    if t.checked {
                        verdict(t.pass)
                    } else {
                        "below floor".into()
                    },
                ]);
            }
        }
    }
    body.table(
        "validation",
        "Validation: the Table A2 impulses through the nonlinear model, identified against the analytic response",
        &[
            "input",
            "output",
            "term",
            "analytic f (Hz)",
            "identified f (Hz)",
            "f rel. error",
            "analytic amplitude",
            "identified amplitude",
            "amplitude rel. error",
            "result",
        ],
        &rows,
    );
    let rows: Vec<Vec<String>> = v
        .impulse_cases
        .iter()
        .map(|c| {
            let checked = || {
                c.outputs
                    .iter()
                    .flat_map(|o| &o.terms)
                    .filter(|t| t.checked)
            };
            let n = checked().count();
            let passed = checked().filter(|t| t.pass).count();
            vec![
                c.input.clone(),
                format!("{passed} of {n}"),
                sci(c.energy_relative_drift, 2),
                verdict(c.pass),
            ]
        })
        .collect();
    body.table(
        "validation",
        "Validation: each case's oscillations within the criterion and its energy balance",
        &[
            "input",
            "oscillations within the criterion",
            "energy balance |E + W_d − E(0)| / E(0)",
            "result",
        ],
        &rows,
    );
}

/// The strut-mass section's tables: every flexible mode at each leg-mass ratio (linearised,
/// exact, identified, shift), and the agreement per ratio.
pub fn mass_study_section(body: &mut Page, v: &Validation) {
    body.p(
        "Each strut two uniform slender rods of half the leg length (the lower hinged at the base joint, the upper hanging from the platform joint), together r times the platform's mass. Per ratio: the linearised multibody frequencies, those of the exact small-motion mass matrix M + Σ M_strut (from the struts' kinetic energy), those identified from one nonlinear run with all six impulse components at once, and the shift (f_r − f_0) / f_0 of the linearised frequency from the equivalent model's f_0.",
    );
    let f0 = &v.linearization.equivalent_frequencies_hz;
    let mut rows = Vec::new();
    for row in &v.mass_study {
        for j in 0..row.frequencies_hz.len() {
            rows.push(vec![
                format!("{}", row.leg_mass_ratio),
                format!("{}", j + 1),
                f0.get(j).map_or("—".into(), |f| fixed(*f, 5)),
                fixed(row.frequencies_hz[j], 5),
                fixed(row.exact_frequencies_hz[j], 5),
                opt(row.identified_frequencies_hz[j], |f| fixed(f, 5)),
                sci(row.relative_shift[j], 4),
                fixed(row.relative_shift[j] / row.leg_mass_ratio, 4),
            ]);
        }
    }
    body.table(
        "mass-study",
        "Strut-mass study: flexible frequencies per leg-mass ratio",
        &[
            "leg mass ratio r",
            "mode",
            "equivalent f_0 (Hz)",
            "linearised (Hz)",
            "exact (Hz)",
            "identified (Hz)",
            "shift",
            "shift / r",
        ],
        &rows,
    );
    let rows: Vec<Vec<String>> = v
        .mass_study
        .iter()
        .map(|r| {
            vec![
                format!("{}", r.leg_mass_ratio),
                sci(r.linearized_rel_error, 2),
                opt(r.identified_rel_error, |e| sci(e, 2)),
                sci(r.energy_relative_drift, 2),
            ]
        })
        .collect();
    body.table(
        "mass-study",
        "Strut-mass study: agreement with the exact small-motion model per ratio",
        &[
            "leg mass ratio r",
            "linearised vs exact, max rel.",
            "identified vs exact, max rel.",
            "energy balance",
        ],
        &rows,
    );
}
