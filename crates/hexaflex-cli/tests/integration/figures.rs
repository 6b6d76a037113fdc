//! `hexaflex plot`: every figure kind renders for the paper's case and for a second, different
//! model (a 6-6 hexapod given by points); the SVGs are well-formed XML with the expected data
//! series, labelled axes and an embedded font, and reference nothing on the network; PNGs
//! decode and are not blank; bad requests fail cleanly and write nothing.

use crate::common;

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
    // The cells of z and rz read 100 (whole percentages without ".0"; the frequency axis has
    // its own "100" tick).
    let hundreds = facts.texts.iter().filter(|t| *t == "100").count();
    assert!(hundreds >= 2, "{hundreds}");
    assert!(!facts.texts.iter().any(|t| t.ends_with(".0")));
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
    // Hysteretic loss factors have no time-domain counterpart in the multibody model.
    let athena = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/athena.toml"),
    )
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("lossy.toml");
    std::fs::write(
        &model,
        athena.replacen("cross_section", "loss_factor = 0.02\ncross_section", 1),
    )
    .unwrap();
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
    let e = plot_fails(&["modes", "--out", &file("a.gif")], dir.path());
    assert!(e.contains("unknown figure format `.gif`"), "{e}");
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
        &["response", "--output", "base_rz", "--out", &file("a.svg")],
        dir.path(),
    );
    assert!(e.contains("`base_rz` is the base's"), "{e}");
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

/// The numbers of every `d` attribute of the data paths (those with a `data-series`).
fn data_path_numbers(svg: &str) -> Vec<String> {
    let mut out = Vec::new();
    for element in svg.split("<path ").skip(1) {
        let element = element.split("/>").next().unwrap();
        if !element.contains("data-series=") {
            continue;
        }
        let d = element
            .split("d=\"")
            .nth(1)
            .unwrap()
            .split('"')
            .next()
            .unwrap();
        out.extend(
            d.split(['M', 'L', 'Z', ' '])
                .filter(|s| !s.is_empty())
                .map(str::to_string),
        );
    }
    out
}

#[test]
fn curves_are_drawn_to_a_hundredth_of_a_pixel_and_the_png_is_the_svg_rendered() {
    let dir = tempfile::tempdir().unwrap();
    for (args, name) in [
        (&["bode", "--input", "fx", "--output", "ry"][..], "bode"),
        (&["response", "--analytic-only"][..], "response"),
        (&["geometry", "--mode", "2"][..], "geometry"),
    ] {
        let svg_path = dir.path().join(format!("{name}.svg"));
        let png_path = dir.path().join(format!("{name}.png"));
        for out in [&svg_path, &png_path] {
            hexaflex()
                .arg("plot")
                .args(args)
                .args(["--quiet", "--out"])
                .arg(out)
                .assert()
                .success();
        }
        let svg = std::fs::read_to_string(&svg_path).unwrap();
        // plotters' integer polylines (its axis lines) carry no data.
        assert!(
            svg.split("<polyline").skip(1).all(|e| !e
                .split("/>")
                .next()
                .unwrap()
                .contains("data-series")),
            "{name}: a data series as an integer polyline"
        );
        let numbers = data_path_numbers(&svg);
        assert!(numbers.len() > 20, "{name}: {} numbers", numbers.len());
        assert!(
            numbers
                .iter()
                .all(|n| n.split_once('.').is_some_and(|(_, f)| f.len() == 2)),
            "{name}: not every coordinate has two decimals"
        );
        let fractional = numbers.iter().filter(|n| !n.ends_with(".00")).count();
        assert!(
            fractional * 10 > numbers.len() * 8,
            "{name}: only {fractional} of {} coordinates are off the pixel grid",
            numbers.len()
        );
        // The PNG is the SVG rendered by resvg with the embedded font, at twice its size.
        let mut db = resvg::usvg::fontdb::Database::new();
        db.load_font_data(
            std::fs::read(
                Path::new(env!("CARGO_MANIFEST_DIR"))
                    .join("../hexaflex-report/fonts/DejaVuSans.ttf"),
            )
            .unwrap(),
        );
        db.set_sans_serif_family("DejaVu Sans");
        let options = resvg::usvg::Options {
            fontdb: std::sync::Arc::new(db),
            font_family: "DejaVu Sans".into(),
            ..Default::default()
        };
        let tree = resvg::usvg::Tree::from_str(&svg, &options).unwrap();
        let size = tree.size().to_int_size();
        let mut pixmap =
            resvg::tiny_skia::Pixmap::new(2 * size.width(), 2 * size.height()).unwrap();
        pixmap.fill(resvg::tiny_skia::Color::WHITE);
        resvg::render(
            &tree,
            resvg::tiny_skia::Transform::from_scale(2.0, 2.0),
            &mut pixmap.as_mut(),
        );
        let png = resvg::tiny_skia::Pixmap::load_png(&png_path).unwrap();
        assert_eq!(
            (png.width(), png.height()),
            (pixmap.width(), pixmap.height())
        );
        let differ = png
            .pixels()
            .iter()
            .zip(pixmap.pixels())
            .filter(|(a, b)| a != b)
            .count();
        assert_eq!(differ, 0, "{name}: the PNG is not the SVG rendered");
    }
}

#[test]
fn a_pdf_is_a_valid_document_of_the_figure() {
    let dir = tempfile::tempdir().unwrap();
    let pdf = dir.path().join("modes.pdf");
    hexaflex()
        .args(["plot", "modes", "--quiet", "--out"])
        .arg(&pdf)
        .assert()
        .success();
    let bytes = std::fs::read(&pdf).unwrap();
    assert!(bytes.starts_with(b"%PDF-"), "not a PDF header");
    let tail = String::from_utf8_lossy(&bytes[bytes.len().saturating_sub(64)..]).to_string();
    assert!(tail.trim_end().ends_with("%%EOF"), "{tail:?}");
    // The cross-reference table's offset points at the table.
    let at = bytes
        .windows(9)
        .rposition(|w| w == b"startxref")
        .expect("a startxref");
    let offset: usize = String::from_utf8_lossy(&bytes[at + 9..])
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        bytes[offset..].starts_with(b"xref"),
        "startxref {offset} is not the table"
    );
    // --format overrides the extension.
    let other = dir.path().join("modes.bin");
    hexaflex()
        .args(["plot", "modes", "--quiet", "--format", "pdf", "--out"])
        .arg(&other)
        .assert()
        .success();
    assert!(std::fs::read(&other).unwrap().starts_with(b"%PDF-"));
    // Poppler renders it to the figure's size (1200 x 600 px at 96 dpi: 900 x 450 pt), when
    // installed.
    let ppm = dir.path().join("page");
    match std::process::Command::new("pdftoppm")
        .args(["-r", "96", "-png", "-singlefile"])
        .arg(&pdf)
        .arg(&ppm)
        .output()
    {
        Ok(out) if out.status.success() => {
            let png = resvg::tiny_skia::Pixmap::load_png(ppm.with_extension("png")).unwrap();
            assert_eq!((png.width(), png.height()), (1200, 600));
            let ink = png
                .pixels()
                .iter()
                .filter(|p| p.red() < 200 || p.green() < 200 || p.blue() < 200)
                .count();
            assert!(ink * 50 > png.pixels().len(), "the rendered page is blank");
        }
        _ => eprintln!("pdftoppm not available: the PDF is checked by its structure only"),
    }
}

#[test]
fn plot_modes_writes_the_3d_view_as_a_self_contained_page() {
    let dir = tempfile::tempdir().unwrap();
    for model in [None, Some(gough66())] {
        let out = dir.path().join("modes.html");
        let mut cmd = hexaflex();
        cmd.args(["plot", "modes", "--quiet", "--out"]).arg(&out);
        if let Some(m) = &model {
            cmd.arg(m);
        }
        cmd.assert().success();
        let html = std::fs::read_to_string(&out).unwrap();
        let doc = scraper::Html::parse_document(&html);
        assert!(doc.errors.is_empty(), "{:?}", doc.errors);
        let sel = |s: &str| scraper::Selector::parse(s).unwrap();
        assert_eq!(doc.select(&sel("canvas")).count(), 1);
        assert_eq!(doc.select(&sel("button[data-mode]")).count(), 6);
        assert!(doc.select(&sel("script[src]")).next().is_none());
        assert!(!html.contains("http://") && !html.contains("https://"));
        // The data: six modes with their frequencies (those of `analyze`).
        let data: serde_json::Value = serde_json::from_str(
            &doc.select(&sel("script[type='application/json']"))
                .next()
                .unwrap()
                .text()
                .collect::<String>(),
        )
        .unwrap();
        for n in 1..=6 {
            let f = data["modes"][n - 1]["frequency_hz"].as_f64().unwrap();
            assert!((f / frequency_hz(model.as_deref(), n) - 1.0).abs() < 1e-12);
        }
    }
    let empty = tempfile::tempdir().unwrap();
    let html = empty.path().join("g.html").to_string_lossy().to_string();
    let e = plot_fails(&["geometry", "--out", &html], empty.path());
    assert!(e.contains("HTML is the interactive 3D view"), "{e}");
}

/// One `<text>` of an SVG: its content and the attributes that place it.
#[derive(Debug, Clone)]
struct TextItem {
    text: String,
    attrs: std::collections::BTreeMap<String, String>,
}

/// Every `<text>` of `svg`.
fn text_items(svg: &str) -> Vec<TextItem> {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(svg);
    let mut out = Vec::new();
    let mut current: Option<TextItem> = None;
    loop {
        match reader.read_event().unwrap() {
            Event::Start(e) if e.name().as_ref() == b"text" => {
                let attrs = e
                    .attributes()
                    .map(|a| {
                        let a = a.unwrap();
                        (
                            String::from_utf8_lossy(a.key.as_ref()).to_string(),
                            a.normalized_value(quick_xml::XmlVersion::Implicit1_0)
                                .unwrap()
                                .to_string(),
                        )
                    })
                    .collect();
                current = Some(TextItem {
                    text: String::new(),
                    attrs,
                });
            }
            Event::Text(t) => {
                if let Some(c) = &mut current {
                    c.text.push_str(&t.decode().unwrap());
                }
            }
            Event::GeneralRef(r) => {
                if let Some(c) = &mut current {
                    c.text.push(match r.decode().unwrap().as_ref() {
                        "amp" => '&',
                        "lt" => '<',
                        "gt" => '>',
                        "quot" => '"',
                        _ => '\'',
                    });
                }
            }
            Event::End(e) if e.name().as_ref() == b"text" => {
                if let Some(mut c) = current.take() {
                    c.text = c.text.trim().to_string();
                    out.push(c);
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    out
}

/// The box `(x0, y0, x1, y1)` a text covers on the page, from DejaVu Sans' own tables: the
/// advance widths of its characters, the cap height above the baseline and the descender
/// below it; `text-anchor`, `dy` (em, ex: the x-height) and `rotate(a, cx, cy)` as SVG defines
/// them.
fn text_box(item: &TextItem, face: &ttf_parser::Face<'_>) -> (f64, f64, f64, f64) {
    let num = |k: &str| item.attrs.get(k).map_or(0.0, |v| v.parse::<f64>().unwrap());
    let size = num("font-size");
    let upm = f64::from(face.units_per_em());
    let em = |units: f64| units / upm * size;
    let width: f64 = item
        .text
        .chars()
        .map(|c| {
            em(face
                .glyph_index(c)
                .and_then(|g| face.glyph_hor_advance(g))
                .map_or(0.6 * upm, f64::from))
        })
        .sum();
    // The x-height (OS/2 sxHeight, or the height of the glyph "x" where the table has none).
    let x_height = em(f64::from(face.x_height().unwrap_or_else(|| {
        face.glyph_bounding_box(face.glyph_index('x').unwrap())
            .unwrap()
            .y_max
    })));
    // The cap height (OS/2 sCapHeight, or the height of the glyph "H").
    let cap = em(f64::from(face.capital_height().unwrap_or_else(|| {
        face.glyph_bounding_box(face.glyph_index('H').unwrap())
            .unwrap()
            .y_max
    })));
    let descender = em(-f64::from(face.descender()));
    let (x, y) = (num("x"), num("y"));
    let dy = match item.attrs.get("dy").map(String::as_str) {
        Some(v) if v.ends_with("em") => v.trim_end_matches("em").parse::<f64>().unwrap() * size,
        Some(v) if v.ends_with("ex") => v.trim_end_matches("ex").parse::<f64>().unwrap() * x_height,
        Some(v) => v.parse::<f64>().unwrap(),
        None => 0.0,
    };
    let x0 = match item.attrs.get("text-anchor").map(String::as_str) {
        Some("middle") => x - width / 2.0,
        Some("end") => x - width,
        _ => x,
    };
    let baseline = y + dy;
    let corners = [
        (x0, baseline - cap),
        (x0 + width, baseline - cap),
        (x0, baseline + descender),
        (x0 + width, baseline + descender),
    ];
    let rotated: Vec<(f64, f64)> = match item.attrs.get("transform") {
        Some(t) if t.starts_with("rotate(") => {
            let v: Vec<f64> = t
                .trim_start_matches("rotate(")
                .trim_end_matches(')')
                .split(',')
                .map(|s| s.trim().parse().unwrap())
                .collect();
            let (a, cx, cy) = (v[0].to_radians(), v[1], v[2]);
            corners
                .iter()
                .map(|&(px, py)| {
                    (
                        cx + (px - cx) * a.cos() - (py - cy) * a.sin(),
                        cy + (px - cx) * a.sin() + (py - cy) * a.cos(),
                    )
                })
                .collect()
        }
        Some(t) => panic!("unexpected transform {t}"),
        None => corners.to_vec(),
    };
    rotated.iter().fold(
        (f64::MAX, f64::MAX, f64::MIN, f64::MIN),
        |(a, b, c, d), &(x, y)| (a.min(x), b.min(y), c.max(x), d.max(y)),
    )
}

/// Pairs of texts of `svg` whose boxes overlap by more than half a pixel each way.
fn overlapping_texts(svg: &str, face: &ttf_parser::Face<'_>) -> Vec<String> {
    let items: Vec<(TextItem, (f64, f64, f64, f64))> = text_items(svg)
        .into_iter()
        .filter(|t| !t.text.is_empty())
        .map(|t| {
            let b = text_box(&t, face);
            (t, b)
        })
        .collect();
    let mut out = Vec::new();
    for i in 0..items.len() {
        for j in i + 1..items.len() {
            let (a, b) = (items[i].1, items[j].1);
            let w = a.2.min(b.2) - a.0.max(b.0);
            let h = a.3.min(b.3) - a.1.max(b.1);
            if w > 0.5 && h > 0.5 {
                out.push(format!(
                    "{:?} and {:?} ({w:.1} x {h:.1} px)",
                    items[i].0.text, items[j].0.text
                ));
            }
        }
    }
    out
}

/// Every figure the command draws for `model`: the report's (geometry, modes, every mode
/// shape, the workspace map, time responses, Bode diagrams), a one- and a two-parameter sweep,
/// the Monte Carlo histogram; as (name, SVG).
fn every_figure(model: &Path, dir: &Path) -> Vec<(String, String)> {
    let figures = dir.join("figures");
    std::fs::create_dir_all(&figures).unwrap();
    // The report always comes out for a valid model; its figures are all of this one's.
    let report = hexaflex()
        .args(["report", "--quiet", "--out"])
        .arg(dir.join("report"))
        .arg("--figures")
        .arg(&figures)
        .arg(model)
        .output()
        .unwrap();
    assert!(
        report.status.success(),
        "{}: {}",
        model.display(),
        String::from_utf8_lossy(&report.stderr)
    );
    let runs: [&[&str]; 3] = [
        &["sweep", "--param", "platform.mass=5:40:15", "--plot"],
        &[
            "sweep",
            "--param",
            "platform.mass=5:40:6",
            "--param",
            "legs.youngs_modulus=5e10:2e11:5",
            "--plot",
        ],
        &[
            "montecarlo",
            "--samples",
            "400",
            "--seed",
            "3",
            "--leg-stiffness-rel",
            "0.02",
            "--histogram",
        ],
    ];
    for (k, args) in runs.iter().enumerate() {
        let out = figures.join(format!("extra-{k}.svg"));
        let run = hexaflex()
            .args(*args)
            .arg(&out)
            .arg(model)
            .arg("--quiet")
            .output()
            .unwrap();
        // A model without the swept key (a 6-6 by points has no Young's modulus to sweep,
        // say) draws no figure; every other request must draw (Monte Carlo on a free base
        // included: its whole model's flexible modes).
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert!(
            run.status.success()
                || stderr.contains("unknown parameter")
                || stderr.contains("failed at every point"),
            "{}: {args:?}: {stderr}",
            model.display()
        );
    }
    let mut out: Vec<(String, String)> = std::fs::read_dir(&figures)
        .unwrap()
        .map(|e| {
            let p = e.unwrap().path();
            (
                p.file_name().unwrap().to_string_lossy().to_string(),
                std::fs::read_to_string(&p).unwrap(),
            )
        })
        .collect();
    out.sort();
    out
}

#[test]
fn no_text_overlaps_another_in_any_figure_of_any_example() {
    let font = std::fs::read(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../hexaflex-report/fonts/DejaVuSans.ttf"),
    )
    .unwrap();
    let face = ttf_parser::Face::parse(&font, 0).unwrap();
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let mut models: Vec<_> = std::fs::read_dir(&examples)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    models.sort();
    assert!(models.len() >= 8, "{models:?}");
    let mut problems = Vec::new();
    let mut figures = 0;
    for model in &models {
        // Example files that are not whole models (a leg's modal data) are not drawn.
        let analyze = hexaflex()
            .args(["analyze", "--quiet"])
            .arg(model)
            .output()
            .unwrap();
        if !analyze.status.success() {
            continue;
        }
        let dir = tempfile::tempdir().unwrap();
        for (name, svg) in every_figure(model, dir.path()) {
            figures += 1;
            let stem = model.file_stem().unwrap().to_string_lossy();
            for o in overlapping_texts(&svg, &face) {
                problems.push(format!("{stem}/{name}: {o}"));
            }
            // Tick labels are nice numbers: never a needless ".0".
            for t in text_items(&svg) {
                let numeric = t
                    .text
                    .chars()
                    .all(|c| c.is_ascii_digit() || ".−-kM".contains(c));
                if numeric && t.text.ends_with(".0") {
                    problems.push(format!("{stem}/{name}: tick {:?}", t.text));
                }
            }
        }
    }
    assert!(figures > 6 * 12, "only {figures} figures");
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn the_overlap_check_sees_an_overprint() {
    // The check itself can fail: two labels at one place overlap, two far apart do not.
    let font = std::fs::read(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../hexaflex-report/fonts/DejaVuSans.ttf"),
    )
    .unwrap();
    let face = ttf_parser::Face::parse(&font, 0).unwrap();
    let svg = |x2: i32| {
        format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\"><text x=\"100\" y=\"50\" dy=\"0.5ex\" text-anchor=\"middle\" font-size=\"11.29\">2</text><text x=\"{x2}\" y=\"52\" dy=\"0.5ex\" text-anchor=\"middle\" font-size=\"11.29\">5</text><text x=\"10\" y=\"200\" transform=\"rotate(270, 10, 200)\" font-size=\"13.7\">Frequency (Hz)</text></svg>"
        )
    };
    assert_eq!(overlapping_texts(&svg(104), &face).len(), 1);
    assert!(overlapping_texts(&svg(115), &face).is_empty());
}
