//! `hexaflex report`: the page is valid HTML5 (no parse error), holds the tables it promises,
//! references only figures that exist beside it (each a well-formed SVG) and nothing on the
//! network; it carries the model file and its hash; bad output paths fail cleanly and leave
//! nothing half-written.

use crate::common;

use std::path::Path;

use common::{gough66, hexaflex, is_remote, parse_svg};
use scraper::{Html, Selector};
use sha2::Digest;

/// Runs `hexaflex report [MODEL] --out DIR/report` and returns the parsed page and its text.
fn report(model: Option<&Path>, dir: &Path) -> (Html, String) {
    let out = dir.join("report");
    let mut cmd = hexaflex();
    cmd.arg("report");
    if let Some(m) = model {
        cmd.arg(m);
    }
    cmd.arg("--out").arg(&out).arg("--quiet").assert().success();
    let text = std::fs::read_to_string(out.join("index.html")).unwrap();
    let html = Html::parse_document(&text);
    assert!(
        html.errors.is_empty(),
        "HTML parse errors: {:?}",
        html.errors
    );
    (html, text)
}

fn select<'a>(html: &'a Html, css: &str) -> Vec<scraper::ElementRef<'a>> {
    html.select(&Selector::parse(css).unwrap()).collect()
}

fn text_of(e: &scraper::ElementRef<'_>) -> String {
    e.text().collect::<String>()
}

/// The rows (cells as text) of the table whose caption starts with `caption`.
fn table(html: &Html, caption: &str) -> Vec<Vec<String>> {
    let tables = select(html, "table");
    let t = tables
        .iter()
        .find(|t| {
            t.select(&Selector::parse("caption").unwrap())
                .next()
                .is_some_and(|c| text_of(&c).starts_with(caption))
        })
        .unwrap_or_else(|| panic!("no table captioned {caption:?}"));
    t.select(&Selector::parse("tbody tr").unwrap())
        .map(|r| {
            r.select(&Selector::parse("td").unwrap())
                .map(|c| text_of(&c))
                .collect()
        })
        .collect()
}

fn sha256(bytes: &[u8]) -> String {
    sha2::Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

#[test]
fn the_papers_report_is_valid_complete_and_self_contained() {
    let dir = tempfile::tempdir().unwrap();
    let (html, text) = report(None, dir.path());
    let root = dir.path().join("report");
    // Tables it promises.
    for caption in [
        "Provenance",
        "Every check of this report",
        "Units and conventions",
        "6-3 parameters and derived quantities",
        "Attachment points",
        "K at the reference point",
        "M at the reference point",
        "Frequencies, effective mass fractions",
        "Analytic oscillations",
        "Verification: analytic and identified oscillations",
        "Validation: linearised multibody frequencies against the equivalent model",
        "Validation: the Table A2 impulses through the nonlinear model",
        "Validation: each case's oscillations within the criterion and its energy balance",
        "Strut-mass study: flexible frequencies per leg-mass ratio",
        "Strut-mass study: agreement with the exact small-motion model per ratio",
    ] {
        table(&html, caption);
    }
    validation_tables_hold_the_papers_numbers(&html);
    // The verification identified every primary term within the paper's 1e-5 (issue 3's
    // numbers: RK4 at 100 steps per period), each row with both values.
    let verification = table(&html, "Verification: analytic and identified oscillations");
    assert!(verification.len() >= 18, "{} rows", verification.len());
    for row in verification.iter().filter(|r| r[2] == "primary") {
        assert_eq!(row[9], "pass", "{row:?}");
        assert!(row[4] != "—" && row[6] != "—", "{row:?}");
    }
    // Table A2 has 18 oscillations (the paper's table; README).
    assert_eq!(table(&html, "Analytic oscillations").len(), 18);
    // Six modes at the paper's frequencies (PAPER-NOTES: 120.2847 ... 399.7358 Hz).
    let modes = table(&html, "Frequencies, effective mass fractions");
    let f: Vec<f64> = modes.iter().map(|r| r[1].parse().unwrap()).collect();
    for (got, want) in f
        .iter()
        .zip([120.2847, 120.2847, 193.2751, 351.6652, 399.7358, 399.7358])
    {
        assert!((got - want).abs() < 1e-3, "{got} vs {want}");
    }
    // Every check passes, and the paper's comparisons are among them, the validation's and the
    // strut-mass study's with their thresholds (the paper's 10%, issue 4's 1e-8, 1e-6, 1e-4).
    let checks = table(&html, "Every check of this report");
    assert!(checks.iter().all(|r| r[4] == "pass"), "{checks:?}");
    for (section, threshold) in [
        ("Validation", "≤ 1.0×10−1"),
        ("Validation", "≤ 1.0×10−8"),
        ("Validation", "≤ 1.0×10−6"),
        ("Validation", "≤ 1.0×10−5"),
        ("Strut mass", "≤ 1.0×10−4"),
    ] {
        assert!(
            checks.iter().any(|r| r[0] == section && r[3] == threshold),
            "no {section} check at {threshold}: {checks:?}"
        );
    }
    assert!(
        checks
            .iter()
            .filter(|r| r[1].starts_with("Paper's case"))
            .count()
            >= 2
    );
    assert!(text.contains("PASS: all"));
    // Markup is never shown as text (a regression: exponents in paragraphs were escaped).
    assert!(!text.contains("&lt;sup&gt;"), "escaped <sup> in the page");
    // Provenance: the version and the hash of the built-in model file's text.
    let prov = table(&html, "Provenance");
    assert_eq!(
        prov[0][1],
        format!("hexaflex {}", env!("CARGO_PKG_VERSION"))
    );
    let model_text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/athena.toml"),
    )
    .unwrap();
    assert_eq!(prov[2][1], sha256(model_text.as_bytes()));
    let pre = select(&html, "pre");
    assert!(
        pre.iter().any(|p| text_of(p) == model_text),
        "the model file is shown verbatim"
    );
    // Every figure referenced exists and is a well-formed SVG with an embedded font; nothing
    // points to the network; the only scripts are the 3D mode view's, inlined.
    let imgs = select(&html, "img");
    assert!(imgs.len() >= 13, "{} figures", imgs.len());
    // The time responses (Figs. 4-7) overlay both simulations on the analytic response, and
    // the Bode diagrams (Figs. 8-9) hold the equivalent model and the three strut masses.
    let srcs: Vec<&str> = imgs
        .iter()
        .map(|i| i.value().attr("src").unwrap())
        .collect();
    for (name, series) in [
        ("figures/response-fx-x.svg", 5),
        ("figures/response-fx-ry.svg", 5),
        ("figures/bode-fx-ry-low.svg", 4),
        ("figures/bode-fx-ry-high.svg", 4),
    ] {
        assert!(srcs.contains(&name), "{name} not in {srcs:?}");
        let facts = parse_svg(&std::fs::read_to_string(root.join(name)).unwrap());
        assert_eq!(facts.series.len(), series, "{name}: {:?}", facts.series);
    }
    for img in &imgs {
        let src = img.value().attr("src").unwrap();
        assert!(!is_remote(src), "{src}");
        let svg = std::fs::read_to_string(root.join(src)).unwrap_or_else(|e| panic!("{src}: {e}"));
        let facts = parse_svg(&svg);
        assert!(facts.embedded_font, "{src}");
        assert!(
            facts.references.iter().all(|r| !is_remote(r)),
            "{src}: {:?}",
            facts.references
        );
        assert!(img.value().attr("alt").is_some_and(|a| !a.is_empty()));
    }
    for e in select(&html, "[src], [href]") {
        for attr in ["src", "href"] {
            if let Some(v) = e.value().attr(attr) {
                assert!(!is_remote(v), "{attr}={v}");
            }
        }
    }
    // The 3D mode view's data (JSON) and its script, both inlined.
    let scripts = select(&html, "script");
    assert_eq!(scripts.len(), 2);
    assert!(scripts.iter().all(|s| s.value().attr("src").is_none()));
    assert_eq!(scripts[0].value().attr("type"), Some("application/json"));
    assert!(text_of(&scripts[1]).contains("canvas"));
    assert!(select(&html, "link").is_empty());
    // No temporary directory is left beside the report.
    let left: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    assert_eq!(left, ["report"]);
}

/// A table cell's number: plain (`120.28`) or in the report's scientific form
/// (`1.31084×10−6`, the exponent a superscript).
fn number(cell: &str) -> f64 {
    let plain = cell.replace('−', "-");
    let (mantissa, exponent) = plain.split_once("×10").unwrap_or((&plain, "0"));
    let parse = |s: &str| -> f64 { s.parse().unwrap_or_else(|e| panic!("{cell:?}: {e}")) };
    parse(mantissa) * 10f64.powf(parse(exponent))
}

/// The validation tables of the paper's case: every Table A2 oscillation identified within
/// issue 4's numbers, and the strut-mass study consistent with itself (each shift recomputed
/// from its frequencies, linearised and identified frequencies within 1e-4 of the exact ones,
/// the shifts falling in proportion to the ratio).
fn validation_tables_hold_the_papers_numbers(html: &Html) {
    let rows = table(
        html,
        "Validation: the Table A2 impulses through the nonlinear model",
    );
    // Table A2's 18 oscillations (README), like `hexaflex validate`.
    assert_eq!(rows.len(), 18);
    for r in &rows {
        assert_eq!(r[9], "pass", "{r:?}");
        let (f, f_id) = (number(&r[3]), number(&r[4]));
        assert!((f_id - f).abs() <= 1e-5 * f, "{r:?}");
        if r[2] == "primary" {
            let (a, a_id) = (number(&r[6]), number(&r[7]));
            assert!((a_id - a).abs() <= 1e-4 * a.abs(), "{r:?}");
        }
    }
    let cases = table(
        html,
        "Validation: each case's oscillations within the criterion and its energy balance",
    );
    assert_eq!(cases.len(), 6);
    assert!(cases.iter().all(|r| number(&r[2]) < 1e-6 && r[3] == "pass"));
    let study = table(
        html,
        "Strut-mass study: flexible frequencies per leg-mass ratio",
    );
    assert_eq!(study.len(), 18, "three ratios, six modes");
    for r in &study {
        let (ratio, f0, lin, exact, id, shift) = (
            number(&r[0]),
            number(&r[2]),
            number(&r[3]),
            number(&r[4]),
            number(&r[5]),
            number(&r[6]),
        );
        // Frequencies printed to 1e-5 Hz, shifts to four digits.
        assert!(
            ((lin - f0) / f0 - shift).abs() <= 1e-5 / f0 + 1e-3 * shift.abs(),
            "{r:?}"
        );
        assert!((lin - exact).abs() <= 1e-4 * exact && (id - exact).abs() <= 1e-4 * exact);
        // Strut mass lowers every mode, by 1 to 2 times the ratio (README: 1.0 to 1.8).
        assert!(
            shift < 0.0 && (-shift / ratio) > 0.9 && (-shift / ratio) < 2.0,
            "{r:?}"
        );
    }
}

#[test]
fn a_points_model_gets_its_own_report() {
    let dir = tempfile::tempdir().unwrap();
    let (html, _) = report(Some(&gough66()), dir.path());
    let legs = table(&html, "Attachment points");
    assert_eq!(legs.len(), 6);
    assert_eq!(legs[0][1], "0.49240");
    // No 6-3 table and no paper comparison for a model that is not the paper's.
    assert!(
        select(&html, "caption")
            .iter()
            .all(|c| !text_of(c).starts_with("6-3"))
    );
    let checks = table(&html, "Every check of this report");
    assert!(checks.iter().all(|r| !r[1].starts_with("Paper's case")));
    assert!(checks.iter().all(|r| r[4] == "pass"), "{checks:?}");
    let text = std::fs::read_to_string(gough66()).unwrap();
    assert!(select(&html, "pre").iter().any(|p| text_of(p) == text));
}

#[test]
fn a_second_run_replaces_the_report_and_figures_can_be_exported() {
    let dir = tempfile::tempdir().unwrap();
    report(None, dir.path());
    // The user's own file in the report directory.
    std::fs::write(dir.path().join("report/notes.txt"), b"mine").unwrap();
    let figures = dir.path().join("figs");
    std::fs::create_dir(&figures).unwrap();
    // Without --force a non-empty directory is refused, and left as it was.
    let a = hexaflex()
        .args(["report", "--quiet", "--out"])
        .arg(dir.path().join("report"))
        .arg(gough66())
        .assert()
        .failure();
    let e = String::from_utf8_lossy(&a.get_output().stderr).to_string();
    assert!(e.contains("not empty") && e.contains("--force"), "{e}");
    let page = std::fs::read_to_string(dir.path().join("report/index.html")).unwrap();
    assert!(!page.contains("6-6 Gough-Stewart bench mount"));
    hexaflex()
        .args(["report", "--quiet", "--force", "--out"])
        .arg(dir.path().join("report"))
        .arg("--figures")
        .arg(&figures)
        .arg(gough66())
        .assert()
        .success();
    let page = std::fs::read_to_string(dir.path().join("report/index.html")).unwrap();
    assert!(page.contains("6-6 Gough-Stewart bench mount"));
    // Only the report's own files were replaced.
    assert_eq!(
        std::fs::read(dir.path().join("report/notes.txt")).unwrap(),
        b"mine"
    );
    for name in ["geometry.svg", "modes.svg", "mode-shape-1.svg"] {
        parse_svg(&std::fs::read_to_string(figures.join(name)).unwrap());
    }
}

#[test]
fn bad_output_paths_fail_cleanly_and_leave_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let fails = |out: &Path| {
        let a = hexaflex()
            .args(["report", "--quiet", "--out"])
            .arg(out)
            .assert()
            .failure();
        let e = String::from_utf8_lossy(&a.get_output().stderr).to_string();
        assert_eq!(e.lines().count(), 1, "{e}");
        e
    };
    // A missing parent directory.
    let e = fails(&dir.path().join("missing/report"));
    assert!(e.contains("does not exist"), "{e}");
    // A non-empty directory is refused without --force.
    let other = dir.path().join("photos");
    std::fs::create_dir(&other).unwrap();
    std::fs::write(other.join("cat.jpg"), b"meow").unwrap();
    let e = fails(&other);
    assert!(e.contains("not empty"), "{e}");
    assert_eq!(std::fs::read(other.join("cat.jpg")).unwrap(), b"meow");
    // A file in the way.
    std::fs::write(dir.path().join("file"), b"x").unwrap();
    let e = fails(&dir.path().join("file"));
    assert!(e.contains("not a directory"), "{e}");
    // An unwritable place (even for root).
    let e = fails(Path::new("/proc/hexaflex-report"));
    assert!(e.contains("/proc/hexaflex-report"), "{e}");
    assert!(!Path::new("/proc/hexaflex-report").exists());
    // Nothing was left behind.
    let mut left: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    left.sort();
    assert_eq!(left, ["file", "photos"]);
    // --figures must be an existing directory; checked before anything is written.
    let a = hexaflex()
        .args(["report", "--quiet", "--out"])
        .arg(dir.path().join("r"))
        .arg("--figures")
        .arg(dir.path().join("nope"))
        .assert()
        .failure();
    assert!(String::from_utf8_lossy(&a.get_output().stderr).contains("--figures"));
    assert!(!dir.path().join("r").exists());
}

#[test]
fn the_readme_figures_exist_and_match_what_the_report_writes() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let shown: Vec<&str> = readme
        .split("](docs/figures/")
        .skip(1)
        .map(|rest| rest.split(')').next().unwrap())
        .collect();
    assert!(
        shown.len() >= 3,
        "the README shows the report's headline figures"
    );
    for name in &shown {
        let svg = std::fs::read_to_string(root.join("docs/figures").join(name))
            .unwrap_or_else(|e| panic!("docs/figures/{name}: {e}"));
        assert!(parse_svg(&svg).embedded_font);
    }
    // docs/figures holds exactly the figures the documented command writes.
    let dir = tempfile::tempdir().unwrap();
    let figures = dir.path().join("figures");
    std::fs::create_dir(&figures).unwrap();
    hexaflex()
        .args(["report", "--quiet", "--out"])
        .arg(dir.path().join("report"))
        .arg("--figures")
        .arg(&figures)
        .assert()
        .success();
    let names = |d: &Path| {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
            .collect();
        v.sort();
        v
    };
    assert_eq!(
        names(&root.join("docs/figures")),
        names(&figures),
        "regenerate docs/figures with the README's command"
    );
}

#[test]
fn without_a_terminal_there_is_no_progress_bar_and_quiet_prints_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = hexaflex()
        .args(["report", "--out"])
        .arg(dir.path().join("r"))
        .assert()
        .success();
    let stderr = String::from_utf8_lossy(&out.get_output().stderr).to_string();
    // The built-in model's inertia warning and the closing line, nothing drawn.
    assert!(
        !stderr.contains('\u{1b}') && !stderr.contains('\r'),
        "{stderr:?}"
    );
    assert_eq!(stderr.lines().count(), 2, "{stderr}");
    assert!(stderr.lines().last().unwrap().starts_with("wrote "));
    let out = hexaflex()
        .args(["report", "--quiet", "--force", "--out"])
        .arg(dir.path().join("r"))
        .assert()
        .success();
    assert!(out.get_output().stderr.is_empty());
}
