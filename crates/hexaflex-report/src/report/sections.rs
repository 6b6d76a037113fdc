//! The report's sections, in reading order: provenance, summary, model, geometry, stiffness and
//! mass, modes, Table A2, verification, validation, time responses, strut mass with the Bode
//! diagrams, workspace. Each section writes its tables and adds its figures.

use anyhow::{Context, Result};
use hexaflex::dof::{DOF_NAMES, Dof, LOAD_NAMES};
use hexaflex::input::ATHENA_TOML;
use hexaflex::math::to_dynamic;
use hexaflex::modal_mass::ModalMass;
use hexaflex::validation::DEFAULT_LEG_MASS_RATIOS;
use hexaflex::workspace::{Axis, Grid, NelderMead, WorkspaceMap};
use hexaflex::{Analysis, Model};

use super::checks::{self, Check, Relation};
use super::html::{Page, esc, fixed, sci};
use super::{FIGURES_DIR, Report, sha256_hex};
use crate::plot::{self, Figure};
use hexaflex::load::Loaded;

/// Reports progress while the report is built (a progress bar, or nothing).
pub trait Progress {
    /// Starts a step with this description.
    fn step(&mut self, what: &str);
}

/// Starts a step, or stops the build if a cancellation is requested ([`hexaflex::cancel`]:
/// Ctrl-C in the Python package), so that nothing is written after an interruption.
fn step(progress: &mut dyn Progress, what: &str) -> Result<()> {
    hexaflex::cancel::check()?;
    progress.step(what);
    Ok(())
}

/// What the report is built from.
pub struct Inputs<'a> {
    /// The model and where it came from.
    pub loaded: &'a Loaded,
    /// The model file's text (the built-in case's for no file).
    pub text: &'a str,
    /// The Table A2 impulse (N s, N m s).
    pub impulse: f64,
}

/// Builds the whole report.
pub fn build(inputs: &Inputs<'_>, progress: &mut dyn Progress) -> Result<Report> {
    let model: &Model = &inputs.loaded.model;
    step(progress, "core model")?;
    let analysis = Analysis::try_new(model, inputs.impulse).context("modal analysis")?;
    let paper_case = inputs.text == ATHENA_TOML;
    let mut checks = checks::core(&analysis, paper_case);
    step(progress, "verification simulations")?;
    let verification = super::verification::run(model, inputs.impulse, None);
    match &verification {
        Ok(v) => checks.extend(super::verification::checks(v)),
        // A verification that cannot run is a failed check, never a silent omission.
        Err(_) => checks.push(Check::above(
            "Verification",
            "The verification simulations ran (1 = yes)",
            0.0,
            0.5,
        )),
    }
    step(
        progress,
        "validation simulations (nonlinear multibody model)",
    )?;
    let validation = super::validation::run(model, inputs.impulse, None, &DEFAULT_LEG_MASS_RATIOS);
    // A model the multibody hexapod cannot represent is not validated, and the page says why;
    // a validation that applies and fails to run is a failed check.
    let not_applicable = validation.as_ref().err().and_then(not_applicable_reason);
    match (&validation, &not_applicable) {
        (Ok(v), _) => checks.extend(super::validation::checks(model, v, paper_case)),
        (Err(_), Some(reason)) => {
            for (section, what) in [
                (
                    "Validation",
                    "Validation against the nonlinear multibody model",
                ),
                ("Strut mass", "Strut-mass study of the multibody model"),
            ] {
                checks.push(Check::not_applicable(section, what, reason.clone()));
            }
        }
        (Err(_), None) => checks.push(Check::above(
            "Validation",
            "The validation simulations ran (1 = yes)",
            0.0,
            0.5,
        )),
    }
    let mut figures: Vec<Figure> = Vec::new();
    let mut body = Page::new();
    let mut nav: Vec<(String, String)> = Vec::new();

    step(progress, "geometry figure")?;
    figures.push(plot::geometry::figure(model, None)?);
    step(progress, "mode figures")?;
    let mass = ModalMass::new(&analysis.modes, &to_dynamic(&analysis.mass_matrix));
    figures.push(plot::modes::figure(
        &model.name,
        &analysis.modes,
        &mass,
        &DOF_NAMES,
    )?);
    for j in 0..analysis.modes.len() {
        figures.push(plot::geometry::figure(
            model,
            Some((
                &analysis.modes,
                plot::geometry::ModeRequest {
                    index: j,
                    modal_coordinate: None,
                },
            )),
        )?);
    }

    step(progress, "workspace map")?;
    let span_m = WORKSPACE_SPAN_OF_LEG
        * model
            .geometry
            .legs()
            .iter()
            .map(|l| l.length_m)
            .sum::<f64>()
        / 6.0;
    let swept = Axis {
        min: -span_m,
        max: span_m,
        count: WORKSPACE_COUNT,
    };
    let grid = Grid::try_new([
        swept,
        swept,
        Axis::fixed(0.0),
        Axis::fixed(0.0),
        Axis::fixed(0.0),
        Axis::fixed(0.0),
    ])?;
    let workspace = WorkspaceMap::try_new(model, &grid, 1, &NelderMead::default());
    if let Ok(map) = &workspace {
        figures.push(plot::workspace::figure(&model.name, map)?);
    }

    step(progress, "time-response figures")?;
    let sims = super::response::Simulations {
        verification: verification.as_ref().ok(),
        validation: validation.as_ref().ok(),
    };
    let mut responses: Vec<(usize, usize, Option<String>)> = Vec::new();
    for &(input, output) in &RESPONSE_CASES {
        match super::response::figure(model, inputs.impulse, &sims, (input, output)) {
            Ok(fig) => {
                figures.push(fig);
                responses.push((input, output, None));
            }
            Err(e) => responses.push((input, output, Some(format!("{e:#}")))),
        }
    }

    step(progress, "frequency responses")?;
    let (bode_in, bode_out) = BODE_CASE;
    let excited: Vec<f64> = analysis.table_a2[bode_in]
        .terms(bode_out)
        .iter()
        .map(|t| t.frequency_hz)
        .collect();
    // Zoomed on the lowest and the highest mode the input excites in the output (the paper's
    // Figs. 8 and 9), or unzoomed when it excites none.
    let zooms: Vec<(&str, Option<f64>)> = match (excited.first(), excited.last()) {
        (Some(&lo), Some(&hi)) if hi != lo => vec![("low", Some(lo)), ("high", Some(hi))],
        (Some(&lo), _) => vec![("low", Some(lo))],
        _ => vec![("", None)],
    };
    let mut bodes: Vec<(String, Option<f64>)> = Vec::new();
    for (tag, zoom_hz) in zooms {
        let mut fig = crate::bode::bode_figure(
            model,
            &crate::bode::BodeRequest {
                input: bode_in,
                output: bode_out,
                from_hz: BODE_FROM_HZ,
                to_hz: BODE_TO_HZ,
                points: BODE_POINTS,
                zoom_hz,
                leg_mass_ratios: &DEFAULT_LEG_MASS_RATIOS,
                damping_ratio: None,
            },
        )?;
        if !tag.is_empty() {
            fig.name = format!("{}-{tag}", fig.name);
        }
        bodes.push((fig.name.clone(), zoom_hz));
        figures.push(fig);
    }

    step(progress, "writing the page")?;
    let hash = sha256_hex(inputs.text.as_bytes());
    let version = env!("CARGO_PKG_VERSION");
    body.raw(&format!("<h1>{}</h1>", esc(&model.name)));
    body.p(
        "A hexaflex report: the flexible model of a hexapod, its modes and responses (\"Derivation and Verification of a Flexible Hexapod Model for Multi-Body Space Observatories\", with the paper's errata corrected).",
    );
    let failed = checks.iter().filter(|c| c.failed()).count();
    let na = checks.iter().filter(|c| c.not_applicable.is_some()).count();
    let applied = checks.len() - na;
    let na_note = if na > 0 {
        format!(" ({na} not applicable, said why below)")
    } else {
        String::new()
    };
    // Provenance.
    body.table(
        "meta",
        "Provenance",
        &["item", "value"],
        &[
            vec!["software".into(), format!("hexaflex {}", esc(version))],
            vec!["model".into(), esc(&inputs.loaded.origin())],
            vec!["model file SHA-256".into(), format!("<code>{hash}</code>")],
            vec![
                "Table A2 impulse".into(),
                format!("{} N s (forces), N m s (torques)", fixed(inputs.impulse, 4)),
            ],
        ],
    );

    // Summary.
    nav.push(("summary".into(), "Summary".into()));
    body.h2("summary", "Summary: checks against their thresholds");
    let verdict = if failed == 0 {
        format!(
            "<span class=\"verdict pass\">PASS: all {applied} checks within their thresholds{na_note}</span>"
        )
    } else {
        format!(
            "<span class=\"verdict fail\">FAIL: {failed} of {applied} checks outside their thresholds{na_note}</span>"
        )
    };
    body.p_html(&verdict);
    summary_table(&mut body, &checks);

    // Model.
    nav.push(("model".into(), "Model and units".into()));
    body.h2("model", "Model and units");
    body.table(
        "meta",
        "Units and conventions",
        &["quantity", "unit / convention"],
        &[
            vec!["lengths, positions".into(), "m (platform frame {P} at equilibrium; z from the base towards the platform)".into()],
            vec!["angles".into(), "rad (degrees only in model keys ending in _deg)".into()],
            vec!["DOF order".into(), "[x, y, z, rx, ry, rz]: translation and small rotation of the platform at the reference point".into()],
            vec!["wrenches".into(), "[fx, fy, fz, tx, ty, tz]: N and N m about the reference point".into()],
            vec!["stiffness K".into(), "N/m, N/rad, N m/m and N m/rad by block".into()],
            vec!["mass matrix M".into(), "kg, kg m and kg m² by block".into()],
            vec!["impulses".into(), "N s and N m s".into()],
            vec!["frequencies".into(), "Hz".into()],
        ],
    );
    body.table(
        "meta",
        "Platform and reference point",
        &["quantity", "value"],
        &[
            vec![
                "platform mass".into(),
                format!("{} kg", fixed(model.platform.mass_kg, 4)),
            ],
            vec![
                "centre of mass".into(),
                vec3(&model.platform.center_of_mass_m, "m"),
            ],
            vec!["reference point".into(), vec3(&model.reference_m, "m")],
            vec![
                "base".into(),
                match model.base {
                    hexaflex::model::Base::Fixed => "fixed".into(),
                    hexaflex::model::Base::Free(b) => {
                        format!("free body, {} kg", fixed(b.mass_kg, 3))
                    }
                },
            ],
        ],
    );
    body.h3("Model file");
    body.p(&format!("{} (SHA-256 {hash})", inputs.loaded.origin()));
    body.pre(inputs.text);

    // Geometry.
    nav.push(("geometry".into(), "Geometry".into()));
    body.h2("geometry", "Geometry");
    if let Some((p, d)) = model.geometry.six_three() {
        body.table(
            "derived",
            "6-3 parameters and derived quantities (Eqs. 1-5)",
            &["symbol", "quantity", "value"],
            &[
                vec![
                    "r_P".into(),
                    "platform radius".into(),
                    format!("{} mm", fixed(1e3 * p.platform_radius_m, 4)),
                ],
                vec![
                    "r_B".into(),
                    "base radius".into(),
                    format!("{} mm", fixed(1e3 * p.base_radius_m, 4)),
                ],
                vec![
                    "β".into(),
                    "base angle".into(),
                    format!("{} deg", fixed(p.base_angle_rad.to_degrees(), 4)),
                ],
                vec![
                    "l".into(),
                    "leg length".into(),
                    format!("{} mm", fixed(1e3 * p.leg_length_m, 4)),
                ],
                vec![
                    "s".into(),
                    "bipod base length (Eq. 1)".into(),
                    format!("{} mm", fixed(1e3 * d.bipod_base_length_m, 4)),
                ],
                vec![
                    "α".into(),
                    "bipod angle at the platform (Eq. 2)".into(),
                    format!("{} deg", fixed(d.bipod_angle_rad.to_degrees(), 4)),
                ],
                vec![
                    "d".into(),
                    "bipod middle to platform radius (Eq. 3)".into(),
                    format!("{} mm", fixed(1e3 * d.offset_m, 4)),
                ],
                vec![
                    "h".into(),
                    "platform height above the base (Eq. 4)".into(),
                    format!("{} mm", fixed(1e3 * d.height_m, 4)),
                ],
                vec![
                    "γ".into(),
                    "leg angle from the vertical (Eq. 5)".into(),
                    format!("{} deg", fixed(d.leg_angle_rad.to_degrees(), 4)),
                ],
            ],
        );
    }
    let k_axial = model.axial_stiffnesses_n_per_m();
    let legs = model.geometry.legs();
    let rows: Vec<Vec<String>> = (0..6)
        .map(|i| {
            let (b, p) = (legs[i].base_point_m, legs[i].platform_point_m);
            vec![
                format!("{}", i + 1),
                fixed(b.x, 5),
                fixed(b.y, 5),
                fixed(b.z, 5),
                fixed(p.x, 5),
                fixed(p.y, 5),
                fixed(p.z, 5),
                fixed(legs[i].length_m, 6),
                sci(k_axial[i], 6),
            ]
        })
        .collect();
    body.table(
        "legs",
        "Attachment points (m, platform frame), leg lengths (m) and axial stiffnesses (N/m)",
        &[
            "leg",
            "base x",
            "base y",
            "base z",
            "platform x",
            "platform y",
            "platform z",
            "length",
            "k axial",
        ],
        &rows,
    );
    body.figure(
        &fig_src("geometry"),
        &figures[0].title,
        "Top and side views of the attachment points, the numbered legs, the reference point and the platform frame axes, at equal scale.",
    );

    // Stiffness and mass.
    nav.push(("matrices".into(), "K and M".into()));
    body.h2("matrices", "Stiffness K and mass matrix M");
    let r = model.reference_m;
    body.matrix(
        &format!(
            "K at the reference point ({}, {}, {}) m, platform frame (N/m, N/rad, N m/rad)",
            fixed(r.x, 4),
            fixed(r.y, 4),
            fixed(r.z, 4)
        ),
        &analysis.stiffness.matrix,
        &DOF_NAMES,
    );
    body.matrix(
        "M at the reference point (kg, kg m, kg m²)",
        &analysis.mass_matrix,
        &DOF_NAMES,
    );

    // Modes.
    nav.push(("modes".into(), "Modes".into()));
    body.h2("modes", "Natural modes");
    if let hexaflex::model::Base::Free(_) = model.base {
        let system = hexaflex::system::LinearSystem::of_model(model);
        let whole = system.modes().context("the whole model's modes")?;
        let rows: Vec<Vec<String>> = whole
            .flexible()
            .frequencies_hz()
            .iter()
            .enumerate()
            .map(|(k, &f)| vec![format!("{}", k + 1), fixed(f, 4)])
            .collect();
        body.p(&format!(
            "With its free base the model has {} DOFs ({}). Its flexible modes are listed first, its rigid-body modes left out (hexaflex spacecraft splits their strain energy between the subsystems). K, M, the modes below and the Table A2 oscillations describe the hexapod with its base held; the verification simulates the whole model.",
            system.len(),
            system.dofs().join(", ")
        ));
        body.table(
            "whole-model",
            "The whole model's flexible modes",
            &["mode", "frequency (Hz)"],
            &rows,
        );
    }
    let f = analysis.modes.frequencies_hz();
    let shapes = analysis.modes.shapes();
    let mut header = vec!["mode", "frequency (Hz)", "dominant DOFs (effective mass)"];
    let shape_heads: Vec<String> = DOF_NAMES.iter().map(|d| format!("φ {d}")).collect();
    header.extend(shape_heads.iter().map(String::as_str));
    let rows: Vec<Vec<String>> = (0..analysis.modes.len())
        .map(|j| {
            let max = shapes.column(j).iter().fold(0.0_f64, |a, v| a.max(v.abs()));
            let mut named: Vec<(usize, f64)> = (0..6)
                .map(|r| (r, mass.fraction(j, r)))
                .filter(|&(_, v)| v >= 0.01)
                .collect();
            named.sort_by(|a, b| b.1.total_cmp(&a.1));
            let mut row = vec![
                format!("{}", j + 1),
                fixed(f[j], 4),
                named
                    .iter()
                    .map(|&(r, v)| format!("{} {}%", DOF_NAMES[r], fixed(100.0 * v, 1)))
                    .collect::<Vec<_>>()
                    .join(", "),
            ];
            row.extend((0..6).map(|r| {
                let v = shapes[(r, j)];
                sci(if v.abs() < 1e-12 * max { 0.0 } else { v }, 5)
            }));
            row
        })
        .collect();
    body.table(
        "modes",
        "Frequencies, effective mass fractions and mass-normalised mode shapes (ΦᵀMΦ = I; m/√kg, rad/√kg)",
        &header,
        &rows,
    );
    body.figure(
        &fig_src("modes"),
        &figures[1].title,
        "Natural frequencies (left) and the share of each DOF's mass carried by each mode (right; columns sum to 100%).",
    );
    for j in 0..analysis.modes.len() {
        body.figure(
            &fig_src(&format!("mode-shape-{}", j + 1)),
            &format!("{}, mode {}", figures[2 + j].title, j + 1),
            &format!(
                "Mode {} at {} Hz: the platform displaced along the mode shape (exaggerated), the rest pose dashed.",
                j + 1,
                fixed(f[j], 2)
            ),
        );
    }
    body.h3("Interactive 3D view: drag to rotate, choose a mode to animate it");
    body.raw(&plot::mode3d::section(model, &analysis.modes, &mass)?);

    // Table A2.
    nav.push(("table-a2".into(), "Table A2".into()));
    body.h2("table-a2", "Impulse responses (Table A2)");
    body.p(&format!(
        "x_i(t) = Σ A sin(2π f t) for an impulse of {} N s (forces) or N m s (torques) on one input; terms at one frequency merged.",
        fixed(inputs.impulse, 4)
    ));
    let mut rows: Vec<Vec<String>> = Vec::new();
    for (k, response) in analysis.table_a2.iter().enumerate() {
        for (d, dof) in DOF_NAMES.iter().enumerate() {
            for t in response.terms(d) {
                rows.push(vec![
                    LOAD_NAMES[k].to_string(),
                    dof.to_string(),
                    fixed(t.frequency_hz, 4),
                    format!("{} {}", sci(t.amplitude, 7), Dof::PLATFORM[d].unit()),
                ]);
            }
        }
    }
    body.table(
        "table-a2",
        "Analytic oscillations of each output for each Table A2 input",
        &["input", "output", "frequency (Hz)", "amplitude"],
        &rows,
    );
    // Verification.
    nav.push(("verification".into(), "Verification".into()));
    body.h2(
        "verification",
        "Verification: the linear model integrated in time (Section 4.3)",
    );
    match &verification {
        Ok(v) => super::verification::section(&mut body, v),
        Err(e) => body.p(&format!("The verification could not run: {e:#}.")),
    }

    // Validation.
    nav.push(("validation".into(), "Validation".into()));
    body.h2(
        "validation",
        "Validation: the nonlinear multibody model (Section 4.4)",
    );
    match (&validation, &not_applicable) {
        (Ok(v), _) => super::validation::section(&mut body, v),
        (Err(_), Some(reason)) => body.p(&format!(
            "Validation: not applicable, because {reason}. The equivalent model is verified above; the nonlinear multibody model does not carry this model's physics, so it cannot validate it."
        )),
        (Err(e), None) => body.p(&format!("The validation could not run: {e:#}.")),
    }

    // Time responses.
    nav.push(("responses".into(), "Time responses".into()));
    body.h2(
        "responses",
        "Time responses: analytic, verification and validation (Figs. 4-7)",
    );
    for (input, output, failure) in &responses {
        let (i, o) = (LOAD_NAMES[*input], DOF_NAMES[*output]);
        match failure {
            None => body.figure(
                &fig_src(&format!("response-{i}-{o}")),
                &format!("{}: {o} response to an {i} impulse", model.name),
                &format!(
                    "The {o} response to the {i} impulse: the analytic response, the verification simulation (linear two-body model) and the validation simulation (nonlinear multibody model) overlaid (top); each simulation minus the analytic response on its own scale (bottom)."
                ),
            ),
            Some(e) => body.p(&format!("No {o} response figure for the {i} impulse: {e}.")),
        }
    }

    // Strut mass and frequency responses.
    nav.push(("strut-mass".into(), "Strut mass".into()));
    body.h2(
        "strut-mass",
        "Strut mass: frequencies and Bode diagrams (Figs. 8-9)",
    );
    match (&validation, &not_applicable) {
        (Ok(v), _) => super::validation::mass_study_section(&mut body, v),
        (Err(_), Some(reason)) => body.p(&format!(
            "Strut-mass study: not applicable, because {reason}. The Bode diagrams below show the equivalent model only."
        )),
        (Err(e), None) => body.p(&format!(
            "No strut-mass study: the validation could not run: {e:#}."
        )),
    }
    let (i, o) = (LOAD_NAMES[bode_in], DOF_NAMES[bode_out]);
    body.p(&format!(
        "Magnitude and phase of H(jω) = e_outᵀ (K − ω²M + jωC)⁻¹ e_in from {i} to {o}, {BODE_FROM_HZ} to {BODE_TO_HZ} Hz ({BODE_POINTS} log-spaced frequencies), for the equivalent model and the linearised multibody model at leg-mass ratios {} (the curves of hexaflex bode), each zoomed to ±5% around a mode the input excites in the output.",
        DEFAULT_LEG_MASS_RATIOS.map(|r| r.to_string()).join(", ")
    ));
    for (name, zoom_hz) in &bodes {
        body.figure(
            &fig_src(name),
            &format!("{}: {i} → {o} frequency response", model.name),
            &match zoom_hz {
                Some(f) => format!(
                    "From the {i} input to the {o} output, zoomed around the {} Hz mode.",
                    fixed(*f, 2)
                ),
                None => format!("From the {i} input to the {o} output."),
            },
        );
    }

    // Workspace.
    nav.push(("workspace".into(), "Workspace".into()));
    body.h2(
        "workspace",
        "Workspace: the first frequency over platform translations",
    );
    match &workspace {
        Ok(map) => {
            let worst = map.worst_case.map_or_else(
                || format!("lowest on the grid {} Hz", fixed(map.grid_worst_hz(), 4)),
                |w| {
                    format!(
                        "worst case {} Hz at x = {} mm, y = {} mm ({} Nelder-Mead iterations{})",
                        fixed(w.frequency_hz, 4),
                        fixed(1e3 * w.coordinates[0], 2),
                        fixed(1e3 * w.coordinates[1], 2),
                        w.iterations,
                        if w.converged { "" } else { ", not converged" }
                    )
                },
            );
            body.p(&format!(
                "Mode 1 over x, y translations of ±{} mm ({}% of the mean leg length), {} × {} poses, {} reachable; {worst}.",
                fixed(1e3 * span_m, 1),
                fixed(100.0 * WORKSPACE_SPAN_OF_LEG, 0),
                WORKSPACE_COUNT,
                WORKSPACE_COUNT,
                map.reachable()
            ));
            body.figure(
                &fig_src("workspace"),
                &format!("{}: mode 1 frequency over the workspace", model.name),
                "The first natural frequency at each commanded pose (legs at their commanded lengths, k = EA/l recomputed), the worst pose marked.",
            );
        }
        Err(e) => body.p(&format!("No workspace map: {e}.")),
    }

    if let Some(quantity) = body.non_finite() {
        anyhow::bail!(
            "the report would show a number that is not finite ({quantity}): a model value is outside the range this computation can represent"
        );
    }
    let html = body.document(&format!("hexaflex report: {}", model.name), &nav);
    Ok(Report {
        html,
        figures,
        checks,
    })
}

/// The report's time responses: fx → x and fx → ry, the paper's Figs. 4-7 (a force's primary
/// translation and the rotation it induces).
const RESPONSE_CASES: [(usize, usize); 2] = [(0, 0), (0, 4)];
/// The report's Bode diagrams: fx → ry, the paper's Figs. 8-9.
const BODE_CASE: (usize, usize) = (0, 4);
/// The band of the report's Bode diagrams (Hz): a decade below the paper's lowest mode to past
/// its highest.
const BODE_FROM_HZ: f64 = 10.0;
const BODE_TO_HZ: f64 = 1000.0;
/// Log-grid points of the report's Bode diagrams.
const BODE_POINTS: usize = 2000;

/// Half-width of the report's workspace grid, as a fraction of the mean leg length: 3%, about
/// ±20 mm for the paper's case, the order of a pointing hexapod's positioning stroke.
const WORKSPACE_SPAN_OF_LEG: f64 = 0.03;

/// Grid points per swept axis of the report's workspace map: 15 × 15 = 225 poses, a smooth map
/// at a few milliseconds.
const WORKSPACE_COUNT: usize = 15;

/// Why the validation does not apply to a model (the multibody model cannot carry something
/// it holds), or `None` when the error is a real failure.
fn not_applicable_reason(e: &anyhow::Error) -> Option<String> {
    use hexaflex::multibody::MultibodyError;
    use hexaflex::validation::ValidateError;
    e.chain()
        .find_map(|c| match c.downcast_ref::<ValidateError>() {
            Some(ValidateError::Multibody {
                error: error @ MultibodyError::Unsupported(_),
                ..
            }) => Some(error.to_string()),
            _ => None,
        })
}

fn fig_src(name: &str) -> String {
    format!("{FIGURES_DIR}/{name}.svg")
}

fn vec3(v: &hexaflex::math::Vec3, unit: &str) -> String {
    format!(
        "({}, {}, {}) {unit}",
        fixed(v.x, 4),
        fixed(v.y, 4),
        fixed(v.z, 4)
    )
}

/// The summary table: one row per check.
fn summary_table(body: &mut Page, checks: &[Check]) {
    let rows: Vec<Vec<String>> = checks
        .iter()
        .map(|c| {
            if let Some(reason) = &c.not_applicable {
                return vec![
                    esc(c.section),
                    esc(&c.name),
                    "—".into(),
                    "—".into(),
                    format!("<span class=\"na\">not applicable</span>: {}", esc(reason)),
                ];
            }
            let rel = match c.relation {
                Relation::AtMost => "≤",
                Relation::Above => ">",
            };
            vec![
                esc(c.section),
                esc(&c.name),
                sci(c.value, 3),
                format!("{rel} {}", sci(c.threshold, 2)),
                if c.passed() {
                    "<span class=\"pass\">pass</span>".into()
                } else {
                    "<span class=\"fail\">FAIL</span>".into()
                },
            ]
        })
        .collect();
    body.table(
        "summary",
        "Every check of this report",
        &["section", "check", "value", "threshold", "result"],
        &rows,
    );
}
