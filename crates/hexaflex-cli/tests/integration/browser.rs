//! The report in a real browser: Debian's Chromium opens `index.html` from disk, headless, and
//! must render it (a non-blank screenshot; a DOM that holds the tables and figures) without
//! the page making any network request (Chromium's own net log, checked against a control
//! page that does make one). The embedded font must be the one the browser uses.
//!
//! `.ci/run` installs Chromium. Where there is none (a developer machine without it) the test
//! says so on the terminal, bypassing the test harness's capture, and is skipped: it never
//! passes silently. `HEXAFLEX_CHROMIUM` may name another Chromium binary.

use crate::common;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

use common::hexaflex;
use scraper::{Html, Selector};

/// The flags that make headless Chromium work here: no sandbox (root), no GPU, and none of
/// its background services (their connections are refused on a closed network).
const FLAGS: [&str; 9] = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--no-first-run",
    "--disable-component-update",
    "--disable-sync",
    "--disable-quic",
    "--hide-scrollbars",
];

/// Seconds Chromium may take for one page before the test gives up on it.
const TIMEOUT_S: &str = "90";

fn chromium() -> Option<PathBuf> {
    if let Ok(p) = std::env::var("HEXAFLEX_CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    ["/usr/bin/chromium", "/usr/bin/chromium-browser"]
        .iter()
        .map(PathBuf::from)
        .find(|p| p.is_file())
}

/// Says `message` on the terminal even though the harness captures test output.
fn say(message: &str) {
    if let Ok(mut tty) = std::fs::OpenOptions::new().write(true).open("/dev/stderr") {
        let _ = writeln!(tty, "{message}");
    }
    eprintln!("{message}");
}

/// Runs Chromium on `url` with extra arguments in a fresh profile under `dir`; returns stdout.
fn run_chromium(chromium: &Path, dir: &Path, tag: &str, url: &str, extra: &[String]) -> String {
    let profile = dir.join(format!("profile-{tag}"));
    let out = Command::new("timeout")
        .arg(TIMEOUT_S)
        .arg(chromium)
        .args(FLAGS)
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(extra)
        .arg(url)
        .output()
        .expect("chromium runs");
    assert!(
        out.status.success(),
        "chromium failed ({:?}): {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).to_string()
}

/// The URLs the page itself asked for, from a Chromium net log: URL requests whose initiator
/// is an origin (a `file://` page's origin is `null`). Chromium's own background requests
/// have the initiator "not an origin".
fn page_requests(net_log: &Path) -> Vec<String> {
    let log: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(net_log).expect("net log written"))
            .expect("net log is JSON");
    let start_job = log["constants"]["logEventTypes"]["URL_REQUEST_START_JOB"]
        .as_u64()
        .expect("net log constants");
    log["events"]
        .as_array()
        .expect("net log events")
        .iter()
        .filter(|e| e["type"].as_u64() == Some(start_job))
        .filter(|e| e["params"]["initiator"].as_str() != Some("not an origin"))
        .filter_map(|e| e["params"]["url"].as_str().map(str::to_string))
        .collect()
}

fn file_url(p: &Path) -> String {
    format!("file://{}", p.canonicalize().unwrap().display())
}

/// Fraction of pixels of a PNG that are not near-white, and the number of distinct colours.
fn ink(png: &Path) -> (f64, usize) {
    let pixmap = resvg::tiny_skia::Pixmap::load_png(png).expect("a PNG screenshot");
    let px = pixmap.pixels();
    let inked = px
        .iter()
        .filter(|p| p.red() < 200 || p.green() < 200 || p.blue() < 200)
        .count();
    let colours: std::collections::BTreeSet<(u8, u8, u8)> = px
        .iter()
        .step_by(7)
        .map(|p| (p.red(), p.green(), p.blue()))
        .collect();
    (inked as f64 / px.len() as f64, colours.len())
}

#[test]
fn the_report_renders_in_chromium_without_network_requests() {
    let Some(chromium) = chromium() else {
        say(
            "SKIPPED browser test: no Chromium (/usr/bin/chromium); install Debian's chromium (.ci/run does) or set HEXAFLEX_CHROMIUM",
        );
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let report = dir.path().join("report");
    hexaflex()
        .args(["report", "--quiet", "--out"])
        .arg(&report)
        .assert()
        .success();
    let url = file_url(&report.join("index.html"));

    // The DOM after loading: the tables and figures are there.
    let net_log = dir.path().join("net.json");
    let dom = run_chromium(
        &chromium,
        dir.path(),
        "dom",
        &url,
        &[
            format!("--log-net-log={}", net_log.display()),
            "--dump-dom".into(),
        ],
    );
    let html = Html::parse_document(&dom);
    let captions: Vec<String> = html
        .select(&Selector::parse("table caption").unwrap())
        .map(|c| c.text().collect())
        .collect();
    for want in [
        "Every check of this report",
        "K at the reference point",
        "Analytic oscillations",
        "Validation: the Table A2 impulses through the nonlinear model",
        "Strut-mass study: flexible frequencies per leg-mass ratio",
    ] {
        assert!(
            captions.iter().any(|c| c.starts_with(want)),
            "DOM lacks {want:?}: {captions:?}"
        );
    }
    assert!(html.select(&Selector::parse("img").unwrap()).count() >= 8);
    // The 3D mode view is there, and its script ran (it writes the caption).
    assert_eq!(
        html.select(&Selector::parse(".hexaflex-mode-view canvas").unwrap())
            .count(),
        1
    );
    let caption: String = html
        .select(&Selector::parse(".mv-caption").unwrap())
        .flat_map(|c| c.text())
        .collect();
    assert!(caption.starts_with("Mode 1 at 120.28 Hz"), "{caption:?}");
    let requests = page_requests(&net_log);
    assert!(
        requests.is_empty(),
        "the page made network requests: {requests:?}"
    );

    // The control: a page that does request something is caught by the same check.
    let control = dir.path().join("control.html");
    std::fs::write(
        &control,
        "<!DOCTYPE html><html><body><img src=\"http://127.0.0.1:9/x.png\" alt=\"x\"></body></html>",
    )
    .unwrap();
    let control_log = dir.path().join("control.json");
    run_chromium(
        &chromium,
        dir.path(),
        "control",
        &file_url(&control),
        &[
            format!("--log-net-log={}", control_log.display()),
            "--dump-dom".into(),
        ],
    );
    assert_eq!(page_requests(&control_log), ["http://127.0.0.1:9/x.png"]);

    // A screenshot: the page is drawn (text, tables, coloured figures), not blank.
    let shot = dir.path().join("shot.png");
    run_chromium(
        &chromium,
        dir.path(),
        "shot",
        &url,
        &[
            format!("--screenshot={}", shot.display()),
            "--window-size=1280,2400".into(),
        ],
    );
    let (fraction, colours) = ink(&shot);
    assert!(
        fraction > 0.03,
        "screenshot nearly blank: {fraction:.4} inked"
    );
    assert!(colours > 50, "screenshot has only {colours} colours");
}

#[test]
fn chromium_draws_figure_text_with_the_embedded_font() {
    let Some(chromium) = chromium() else {
        say("SKIPPED browser font test: no Chromium (/usr/bin/chromium)");
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let svg_path = dir.path().join("modes.svg");
    hexaflex()
        .args(["plot", "modes", "--quiet", "--out"])
        .arg(&svg_path)
        .assert()
        .success();
    let svg = std::fs::read_to_string(&svg_path).unwrap();
    let list = "HexaflexSans, 'DejaVu Sans', sans-serif";
    assert!(svg.contains(list));
    // Three variants: as written; the embedded font with monospace as the only fallback; and
    // a missing font with monospace. If the embedded font loads, the first two render alike
    // and the third differs.
    let variants = [
        ("as-written", svg.clone()),
        (
            "embedded-or-mono",
            svg.replace(list, "HexaflexSans, monospace"),
        ),
        ("mono", svg.replace(list, "NoSuchFontAnywhere, monospace")),
    ];
    let mut shots = Vec::new();
    for (tag, text) in &variants {
        let page = dir.path().join(format!("{tag}.svg"));
        std::fs::write(&page, text).unwrap();
        let shot = dir.path().join(format!("{tag}.png"));
        run_chromium(
            &chromium,
            dir.path(),
            tag,
            &file_url(&page),
            &[
                format!("--screenshot={}", shot.display()),
                "--window-size=1200,600".into(),
            ],
        );
        shots.push(resvg::tiny_skia::Pixmap::load_png(&shot).unwrap());
    }
    let differ = |a: &resvg::tiny_skia::Pixmap, b: &resvg::tiny_skia::Pixmap| {
        a.pixels()
            .iter()
            .zip(b.pixels())
            .filter(|(p, q)| p != q)
            .count()
    };
    assert_eq!(
        differ(&shots[0], &shots[1]),
        0,
        "the embedded font is not used"
    );
    assert!(
        differ(&shots[0], &shots[2]) > 1000,
        "the control did not change the text"
    );
}

/// The console messages a page logged (Chromium's `--enable-logging=stderr` lines
/// `INFO:CONSOLE... "message", source: URL (line)`), for pages under `dir`.
fn console_messages(stderr: &str) -> Vec<String> {
    stderr
        .lines()
        .filter(|l| l.contains(":CONSOLE") && l.contains("source: file://"))
        .map(str::to_string)
        .collect()
}

/// Runs Chromium like [`run_chromium`], returning stderr too.
fn run_chromium_logged(
    chromium: &Path,
    dir: &Path,
    tag: &str,
    url: &str,
    extra: &[&str],
) -> (String, String) {
    let profile = dir.join(format!("profile-{tag}"));
    let out = Command::new("timeout")
        .arg(TIMEOUT_S)
        .arg(chromium)
        .args(FLAGS)
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(["--enable-logging=stderr", "--v=0"])
        .args(extra)
        .arg(url)
        .output()
        .expect("chromium runs");
    assert!(out.status.success(), "chromium failed ({:?})", out.status);
    (
        String::from_utf8_lossy(&out.stdout).to_string(),
        String::from_utf8_lossy(&out.stderr).to_string(),
    )
}

#[test]
fn the_3d_mode_view_renders_and_animates_without_console_errors() {
    let Some(chromium) = chromium() else {
        say("SKIPPED browser 3D view test: no Chromium (/usr/bin/chromium)");
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let page = dir.path().join("modes.html");
    hexaflex()
        .args(["plot", "modes", "--quiet", "--out"])
        .arg(&page)
        .assert()
        .success();
    let url = file_url(&page);
    // The DOM after the script ran: the caption names mode 1 and its effective masses, and
    // nothing was logged to the console.
    let (dom, stderr) = run_chromium_logged(&chromium, dir.path(), "dom", &url, &["--dump-dom"]);
    let html = Html::parse_document(&dom);
    let caption: String = html
        .select(&Selector::parse(".mv-caption").unwrap())
        .flat_map(|c| c.text())
        .collect();
    assert!(
        caption.starts_with("Mode 1 at 120.28 Hz. Effective mass: "),
        "{caption:?}"
    );
    assert!(caption.contains(" kg ("), "{caption:?}");
    let messages = console_messages(&stderr);
    assert!(messages.is_empty(), "console: {messages:?}");
    // Two screenshots 1.1 s apart (after the page has loaded even on a busy machine): the
    // canvas is drawn (not blank, in colour) and the platform has moved between them (its
    // period is 2 s, so 1.1 s apart is another phase).
    let mut shots = Vec::new();
    for (tag, ms) in [("early", "1500"), ("late", "2600")] {
        let shot = dir.path().join(format!("{tag}.png"));
        run_chromium_logged(
            &chromium,
            dir.path(),
            tag,
            &url,
            &[
                &format!("--timeout={ms}"),
                &format!("--screenshot={}", shot.display()),
                "--window-size=900,760",
            ],
        );
        let (fraction, colours) = ink(&shot);
        assert!(
            fraction > 0.005,
            "{tag}: the view is nearly blank ({fraction:.4})"
        );
        assert!(colours > 20, "{tag}: only {colours} colours");
        shots.push(resvg::tiny_skia::Pixmap::load_png(&shot).unwrap());
    }
    let moved = shots[0]
        .pixels()
        .iter()
        .zip(shots[1].pixels())
        .filter(|(a, b)| a != b)
        .count();
    assert!(moved > 200, "the two frames differ in {moved} pixels only");

    // The control: the same check catches a page whose script fails.
    let broken = dir.path().join("broken.html");
    std::fs::write(
        &broken,
        "<!DOCTYPE html><html><body><script>undefinedFunction();</script></body></html>",
    )
    .unwrap();
    let (_, stderr) = run_chromium_logged(
        &chromium,
        dir.path(),
        "broken",
        &file_url(&broken),
        &["--dump-dom"],
    );
    assert_eq!(console_messages(&stderr).len(), 1, "{stderr}");
}
