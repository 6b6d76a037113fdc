//! `hexaflex plot`: every figure kind renders for the paper's case and for a second, different
//! model (a 6-6 hexapod given by points); the SVGs are well-formed XML with the expected data
//! series, labelled axes and an embedded font, and reference nothing on the network; PNGs
//! decode and are not blank; bad requests fail cleanly and write nothing.

mod common;

use std::collections::BTreeSet;
use std::path::Path;

use common::{SvgFacts, gough66, hexaflex, is_remote, parse_svg};

/// Runs `hexaflex plot ARGS --out DIR/NAME` and parses the SVG.
fn plot_svg(args: &[&str], model: Option<&Path>) -> SvgFacts {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("figure.svg");
    let mut cmd = hexaflex();
    cmd.arg("plot").args(args);
    if let Some(m) = model {
        cmd.arg(m);
    }
    cmd.arg("--out").arg(&out).arg("--quiet").assert().success();
    let svg = std::fs::read_to_string(&out).unwrap();
    let facts = parse_svg(&svg);
    assert!(facts.embedded_font, "the SVG embeds its font");
    assert!(
        facts.references.iter().all(|r| !is_remote(r)),
        "remote references: {:?}",
        facts.references
    );
    facts
}

fn set(items: &[&str]) -> BTreeSet<String> {
    items.iter().map(|s| s.to_string()).collect()
}

fn has_text(facts: &SvgFacts, text: &str) -> bool {
    facts.texts.iter().any(|t| t == text)
}

const GEOMETRY_SERIES: [&str; 5] = [
    "legs",
    "base attachment points",
    "platform attachment points",
    "reference point",
    "platform frame axes",
];

#[test]
fn geometry_renders_for_both_models() {
    for (model, name) in [
        (None, "ATHENA hexapod case study"),
        (Some(gough66()), "6-6 Gough-Stewart bench mount"),
    ] {
        let facts = plot_svg(&["geometry"], model.as_deref());
        assert_eq!(facts.series, set(&GEOMETRY_SERIES), "{name}");
        for label in [
            "x (m)",
            "y (m)",
            "z (m)",
            "Top view (looking down −z)",
            "Side view (from −y)",
        ] {
            assert!(
                has_text(&facts, label),
                "{name}: no axis label {label:?}: {:?}",
                facts.texts
            );
        }
        for leg in 1..=6 {
            assert!(
                has_text(&facts, &leg.to_string()),
                "{name}: leg {leg} not numbered"
            );
        }
        assert!(facts.title.contains(name), "{}", facts.title);
    }
}

#[test]
fn a_mode_shape_is_drawn_beside_the_rest_pose() {
    let facts = plot_svg(&["geometry", "--mode", "3"], None);
    let mut expected = set(&GEOMETRY_SERIES);
    expected.insert("rest pose".into());
    assert_eq!(facts.series, expected);
    // Mode 3 of the paper's case is the 193.28 Hz torsion about z (PAPER-NOTES: 193.2751 Hz).
    assert!(
        facts
            .texts
            .iter()
            .any(|t| t.starts_with("Mode 3 at 193.28 Hz (effective mass: rz 100%)")),
        "{:?}",
        facts.texts
    );
    let facts = plot_svg(
        &["geometry", "--mode", "6", "--modal-coordinate", "0.2"],
        Some(&gough66()),
    );
    assert!(facts.series.contains("rest pose"));
    assert!(facts.texts.iter().any(|t| t.contains("q = 0.200")));
}

#[test]
fn the_mode_chart_shows_six_frequencies_and_the_fractions_per_dof() {
    for model in [None, Some(gough66())] {
        let facts = plot_svg(&["modes"], model.as_deref());
        let mut expected = set(&["natural frequency"]);
        for d in ["x", "y", "z", "rx", "ry", "rz"] {
            expected.insert(format!("effective mass fraction {d}"));
            assert!(has_text(&facts, d), "no DOF column {d}");
        }
        assert_eq!(facts.series, expected);
        assert!(has_text(&facts, "Natural frequency (Hz)"));
        assert!(has_text(
            &facts,
            "Modal effective mass fraction per DOF (%)"
        ));
        for j in 1..=6 {
            assert!(has_text(&facts, &format!("mode {j}")));
        }
    }
    // The paper's frequencies (Eq. 30, PAPER-NOTES): 120.2847 (twice), 193.2751, 351.6652,
    // 399.7358 (twice); z and rz are pure modes, 100% each.
    let facts = plot_svg(&["modes"], None);
    for f in ["120.28 Hz", "193.28 Hz", "351.67 Hz", "399.74 Hz"] {
        assert!(has_text(&facts, f), "no {f}");
    }
    assert_eq!(facts.texts.iter().filter(|t| *t == "100.0").count(), 2);
}

/// The response figure's five series: the analytic response, both simulations and their
/// residuals.
const RESPONSE_SERIES: [&str; 5] = [
    "analytic (equivalent stiffness model)",
    "verification: linear two-body model (rk4)",
    "validation: nonlinear multibody model (rkmk4)",
    "verification: linear two-body model (rk4) − analytic",
    "validation: nonlinear multibody model (rkmk4) − analytic",
];

#[test]
fn the_response_figure_overlays_both_simulations_and_their_residuals() {
    // fx -> x: 1.31 µm at 120 Hz (Table A2), so the axis is in µm.
    let facts = plot_svg(&["response", "--input", "fx", "--output", "x"], None);
    assert_eq!(facts.series, set(&RESPONSE_SERIES));
    assert!(has_text(&facts, "Time (ms)"));
    assert!(has_text(&facts, "x (µm)"), "{:?}", facts.texts);
    assert!(has_text(
        &facts,
        "Residual: simulation − analytic (own scale)"
    ));
    // Both residuals are far smaller than the response (issue 3: 1e-5, issue 4: 1e-4 of the
    // amplitude at most): the residual axis has its own, smaller SI prefix.
    let residual = facts
        .texts
        .iter()
        .find(|t| t.starts_with("Δx ("))
        .expect("a residual axis");
    assert!(
        ["(nm)", "(pm)", "(fm)", "(am)"]
            .iter()
            .any(|p| residual.ends_with(p)),
        "{residual}"
    );
    // The subtitle names both integrators and their steps.
    assert!(
        facts
            .texts
            .iter()
            .any(|t| t.contains("linear two-body model, rk4 at")
                && t.contains("nonlinear multibody model, RKMK4 at")),
        "{:?}",
        facts.texts
    );
    // The induced rotation (the paper's Figs. 5 and 7) and another model.
    let facts = plot_svg(&["response", "--input", "fx", "--output", "ry"], None);
    assert_eq!(facts.series, set(&RESPONSE_SERIES));
    assert!(
        facts
            .texts
            .iter()
            .any(|t| t.starts_with("ry (") && t.ends_with("rad)"))
    );
    let facts = plot_svg(
        &["response", "--input", "ty", "--output", "ry"],
        Some(&gough66()),
    );
    assert_eq!(facts.series, set(&RESPONSE_SERIES));
    // Analytic only, for another model.
    let facts = plot_svg(
        &[
            "response",
            "--input",
            "tz",
            "--output",
            "rz",
            "--duration",
            "0.02",
        ],
        Some(&gough66()),
    );
    assert_eq!(
        facts.series,
        set(&["analytic (equivalent stiffness model)"])
    );
    assert!(
        facts
            .texts
            .iter()
            .any(|t| t.starts_with("rz (") && t.ends_with("rad)"))
    );
}

#[test]
fn a_model_the_multibody_model_cannot_represent_draws_the_verification_alone() {
    let model =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/athena_modal_damping.toml");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r.svg");
    let run = hexaflex()
        .args([
            "plot", "response", "--input", "fx", "--output", "x", "--out",
        ])
        .arg(&out)
        .arg(&model)
        .assert()
        .success();
    let stderr = String::from_utf8_lossy(&run.get_output().stderr).to_string();
    assert!(
        stderr.contains("warning: the validation simulation is not drawn"),
        "{stderr}"
    );
    let facts = parse_svg(&std::fs::read_to_string(&out).unwrap());
    assert_eq!(
        facts.series,
        set(&[
            "analytic (equivalent stiffness model)",
            "verification: linear two-body model (rk4)",
            "verification: linear two-body model (rk4) − analytic",
        ])
    );
}

#[test]
fn a_png_decodes_and_is_not_blank() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("modes.png");
    hexaflex()
        .args(["plot", "modes", "--quiet", "--out"])
        .arg(&out)
        .assert()
        .success();
    let png = resvg::tiny_skia::Pixmap::load_png(&out).expect("a PNG");
    assert_eq!((png.width(), png.height()), (2400, 1200));
    let ink = png
        .pixels()
        .iter()
        .filter(|p| p.red() < 200 || p.green() < 200 || p.blue() < 200)
        .count();
    let fraction = ink as f64 / png.pixels().len() as f64;
    assert!(fraction > 0.02, "only {fraction:.4} of the image is drawn");
}

/// Runs a `plot` that must fail; returns stderr and checks nothing was written to `dir`.
fn plot_fails(args: &[&str], dir: &Path) -> String {
    let out = hexaflex()
        .arg("plot")
        .args(args)
        .arg("--quiet")
        .assert()
        .failure();
    let stderr = String::from_utf8_lossy(&out.get_output().stderr).to_string();
    let left: Vec<_> = std::fs::read_dir(dir).unwrap().collect();
    assert!(left.is_empty(), "files left behind: {left:?}");
    stderr
}

#[test]
fn bad_requests_fail_with_one_clear_line_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let file = |name: &str| dir.path().join(name).to_string_lossy().to_string();
    let e = plot_fails(&["spectrum", "--out", &file("a.svg")], dir.path());
    assert!(e.contains("invalid value 'spectrum'"), "{e}");
    let e = plot_fails(&["modes", "--out", &file("a.pdf")], dir.path());
    assert!(e.contains("unknown figure format `.pdf`"), "{e}");
    let e = plot_fails(
        &["response", "--output", "q", "--out", &file("a.svg")],
        dir.path(),
    );
    assert!(e.contains("unknown DOF `q`"), "{e}");
    let e = plot_fails(
        &["response", "--input", "mx", "--out", &file("a.svg")],
        dir.path(),
    );
    assert!(e.contains("unknown input `mx`"), "{e}");
    let e = plot_fails(
        &[
            "response",
            "--input",
            "fz",
            "--output",
            "x",
            "--out",
            &file("a.svg"),
        ],
        dir.path(),
    );
    assert!(e.contains("does not move x"), "{e}");
    let e = plot_fails(
        &["geometry", "--mode", "7", "--out", &file("a.svg")],
        dir.path(),
    );
    assert!(e.contains("modes 1 to 6"), "{e}");
    let e = plot_fails(&["geometry", "--out", &file("missing/a.svg")], dir.path());
    assert!(
        e.starts_with("error: cannot write") && e.lines().count() == 1,
        "{e}"
    );
    // An unwritable place (even for root): /proc does not take new files.
    let e = plot_fails(
        &["geometry", "--out", "/proc/hexaflex-test.svg"],
        dir.path(),
    );
    assert!(e.contains("cannot write /proc/hexaflex-test.svg"), "{e}");
}

#[test]
fn the_workspace_map_is_a_heat_map_over_two_coordinates_or_lines_over_one() {
    for model in [None, Some(gough66())] {
        let facts = plot_svg(
            &["workspace", "--x", "-0.01:0.01:5", "--rz-deg", "-1:1:4"],
            model.as_deref(),
        );
        assert!(
            facts.series.contains("mode 1 frequency (Hz)"),
            "{:?}",
            facts.series
        );
        assert!(
            facts
                .series
                .iter()
                .any(|s| s.starts_with("worst case found: "))
        );
        assert_eq!(facts.series.len(), 2);
        assert!(has_text(&facts, "x translation (mm)"));
        assert!(has_text(&facts, "rz rotation (deg)"));
        assert!(has_text(&facts, "mode 1 frequency (Hz)"));
    }
    let facts = plot_svg(&["workspace", "--z", "-0.01:0.01:7"], None);
    let modes: Vec<String> = (1..=6).map(|j| format!("mode {j}")).collect();
    assert_eq!(facts.series, modes.into_iter().collect());
    assert!(has_text(&facts, "Natural frequency (Hz)"));
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("w.svg").to_string_lossy().to_string();
    let e = plot_fails(&["workspace", "--out", &out], dir.path());
    assert!(e.contains("sweep one or two pose coordinates"), "{e}");
    let e = plot_fails(&["modes", "--x", "-1:1:3", "--out", &out], dir.path());
    assert!(e.contains("apply to `plot workspace` only"), "{e}");
}

/// The curves of `hexaflex bode` at the default leg-mass ratios.
const BODE_SERIES: [&str; 4] = [
    "equivalent model",
    "multibody (leg mass ratio 0.0001)",
    "multibody (leg mass ratio 0.001)",
    "multibody (leg mass ratio 0.01)",
];

/// `hexaflex bode --json ARGS [MODEL]`, parsed.
fn bode_json(args: &[&str], model: Option<&Path>) -> serde_json::Value {
    let mut cmd = hexaflex();
    cmd.args(["bode", "--json", "--quiet"]).args(args);
    if let Some(m) = model {
        cmd.arg(m);
    }
    let out = cmd.assert().success();
    serde_json::from_slice(&out.get_output().stdout).unwrap()
}

/// The model's `n`-th natural frequency (from 1), from `hexaflex analyze --json`.
fn frequency_hz(model: Option<&Path>, n: usize) -> f64 {
    let mut cmd = hexaflex();
    cmd.args(["analyze", "--json", "--quiet"]);
    if let Some(m) = model {
        cmd.arg(m);
    }
    let out = cmd.assert().success();
    let v: serde_json::Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    v["frequencies_hz"][n - 1].as_f64().unwrap()
}

#[test]
fn the_bode_diagram_draws_the_curves_of_hexaflex_bode_with_a_zoom() {
    for model in [None, Some(gough66())] {
        let facts = plot_svg(
            &["bode", "--input", "fx", "--output", "ry"],
            model.as_deref(),
        );
        assert_eq!(facts.series, set(&BODE_SERIES));
        // The same curves, by label, as `hexaflex bode --json`.
        let json = bode_json(&["--input", "fx", "--output", "ry"], model.as_deref());
        let labels: BTreeSet<String> = json["curves"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c["label"].as_str().unwrap().to_string())
            .collect();
        assert_eq!(facts.series, labels);
        for label in [
            "|H| (dB re 1 rad/N)",
            "Phase (deg)",
            "Frequency (Hz)",
            "Magnitude",
            "Phase",
            "Peak in the window",
        ] {
            assert!(has_text(&facts, label), "{label}: {:?}", facts.texts);
        }
        assert!(
            facts
                .texts
                .iter()
                .any(|t| t.starts_with("Zoom: magnitude near "))
        );
    }
    // The paper's fx -> ry response starts at its 120.28 Hz mode (Table A2).
    let facts = plot_svg(&["bode", "--input", "fx", "--output", "ry"], None);
    assert!(
        has_text(&facts, "Zoom: magnitude near 120.3 Hz"),
        "{:?}",
        facts.texts
    );
    // Zoomed on mode 5 (the paper's Fig. 9): each curve's peak in the window is the peak of
    // `hexaflex bode --json` on the same window (±5% around mode 5, 2001 points), and the
    // strut mass moves it down (1% struts: 1.7%, README).
    let facts = plot_svg(
        &[
            "bode",
            "--input",
            "fx",
            "--output",
            "ry",
            "--zoom-mode",
            "5",
        ],
        None,
    );
    let f5 = frequency_hz(None, 5);
    let (lo, hi) = (f5 * (1.0 - 0.05), f5 * (1.0 + 0.05));
    let json = bode_json(
        &[
            "--input",
            "fx",
            "--output",
            "ry",
            "--from-hz",
            &lo.to_string(),
            "--to-hz",
            &hi.to_string(),
            "--points",
            "2001",
        ],
        None,
    );
    let f: Vec<f64> = json["frequencies_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let mut peaks = Vec::new();
    for c in json["curves"].as_array().unwrap() {
        let m: Vec<f64> = c["magnitude"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let k = (0..m.len()).max_by(|&a, &b| m[a].total_cmp(&m[b])).unwrap();
        let label = format!("peak {:.4} Hz", f[k]);
        assert!(has_text(&facts, &label), "{label}: {:?}", facts.texts);
        peaks.push(f[k]);
    }
    assert!((peaks[0] - f5).abs() < 1e-4 * f5, "{peaks:?} vs {f5}");
    assert!(peaks.windows(2).all(|w| w[1] < w[0]), "{peaks:?}");
    assert!(
        (peaks[3] / peaks[0] - 1.0 + 0.0175).abs() < 1e-3,
        "{peaks:?}"
    );
    let facts = plot_svg(
        &[
            "bode",
            "--input",
            "tz",
            "--output",
            "rz",
            "--zoom-mode",
            "3",
            "--leg-mass-ratio",
            "0.02",
        ],
        None,
    );
    assert_eq!(
        facts.series,
        set(&["equivalent model", "multibody (leg mass ratio 0.02)"])
    );
    assert!(has_text(&facts, "|H| (dB re 1 rad/(N m))"));
    assert!(has_text(&facts, "Zoom: magnitude near 193.3 Hz"));
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("b.svg").to_string_lossy().to_string();
    let e = plot_fails(
        &["bode", "--from-hz", "100", "--to-hz", "10", "--out", &out],
        dir.path(),
    );
    assert!(e.contains("--to-hz 10 must exceed --from-hz 100"), "{e}");
    let e = plot_fails(
        &["bode", "--leg-mass-ratio", "2", "--out", &out],
        dir.path(),
    );
    assert!(e.contains("--leg-mass-ratio"), "{e}");
    let e = plot_fails(&["bode", "--output", "rq", "--out", &out], dir.path());
    assert!(e.contains("unknown DOF `rq`"), "{e}");
    let e = plot_fails(
        &["modes", "--leg-mass-ratio", "0.1", "--out", &out],
        dir.path(),
    );
    assert!(e.contains("apply to `plot bode` only"), "{e}");
}
