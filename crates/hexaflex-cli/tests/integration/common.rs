//! Helpers shared by the figure, report and browser tests: running the command, and reading
//! SVG (as strict XML, with quick-xml) and HTML (with html5ever, through scraper).

#![allow(dead_code)]

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use assert_cmd::Command;
use quick_xml::events::Event;

/// The `hexaflex` binary.
pub fn hexaflex() -> Command {
    Command::cargo_bin("hexaflex").expect("the hexaflex binary is built")
}

/// Runs `hexaflex ARGS`: exit status, stdout, stderr.
pub fn run(args: &[&str]) -> (i32, String, String) {
    let out = hexaflex().args(args).output().expect("hexaflex runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8(out.stdout).expect("UTF-8 stdout"),
        String::from_utf8(out.stderr).expect("UTF-8 stderr"),
    )
}

/// Runs `hexaflex ARGS`, which must succeed; its stdout.
pub fn ok(args: &[&str]) -> String {
    let (code, stdout, stderr) = run(args);
    assert_eq!(code, 0, "{stderr}");
    stdout
}

/// Runs `hexaflex ARGS`, which must succeed and print JSON; the JSON.
pub fn json(args: &[&str]) -> serde_json::Value {
    serde_json::from_str(&ok(args)).expect("JSON on stdout")
}

/// Exit 1 (2 for a command-line usage error), nothing on stdout, no panic, exactly one error
/// line containing every needle.
pub fn assert_fails(args: &[&str], needles: &[&str]) {
    let (code, stdout, stderr) = run(args);
    assert!(code == 1 || code == 2, "exit {code}, stderr: {stderr}");
    assert!(stdout.is_empty(), "stdout: {stdout}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let errors: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(errors.len(), 1, "stderr: {stderr}");
    for n in needles {
        assert!(errors[0].contains(n), "`{n}` not in `{}`", errors[0]);
    }
}

/// The second example model: a 6-6 hexapod given by points.
pub fn gough66() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/gough66.toml")
}

/// What a test needs to know of an SVG figure.
#[derive(Debug, Default)]
pub struct SvgFacts {
    /// The distinct `data-series` labels.
    pub series: BTreeSet<String>,
    /// The content of every `<text>` element, trimmed.
    pub texts: Vec<String>,
    /// The `<title>`.
    pub title: String,
    /// Whether a `<style>` carries an `@font-face` with a base64 data URL.
    pub embedded_font: bool,
    /// Every `href`, `xlink:href` and `src` attribute value, and every `url(...)` in styles.
    pub references: Vec<String>,
}

/// Parses `svg` as XML (panicking on any well-formedness error) and collects its facts.
pub fn parse_svg(svg: &str) -> SvgFacts {
    let mut reader = quick_xml::Reader::from_str(svg);
    reader.config_mut().check_end_names = true;
    let mut facts = SvgFacts::default();
    let mut stack: Vec<String> = Vec::new();
    let mut text = String::new();
    let mut root_seen = false;
    loop {
        let event = reader.read_event().unwrap_or_else(|e| {
            panic!(
                "SVG is not well-formed XML at {}: {e}",
                reader.buffer_position()
            )
        });
        match event {
            Event::Start(e) => {
                let name = element(&e, &mut facts, &mut root_seen);
                stack.push(name);
                text.clear();
            }
            Event::Empty(e) => {
                element(&e, &mut facts, &mut root_seen);
            }
            Event::End(_) => {
                if let Some(name) = stack.pop() {
                    match name.as_str() {
                        "text" => facts.texts.push(text.trim().to_string()),
                        "title" => facts.title = text.trim().to_string(),
                        "style" => {
                            facts.embedded_font |= text.contains("@font-face")
                                && text.contains("data:font/ttf;base64,");
                            for part in text.split("url(").skip(1) {
                                facts
                                    .references
                                    .push(part.split(')').next().unwrap_or("").to_string());
                            }
                        }
                        _ => {}
                    }
                }
                text.clear();
            }
            Event::Text(t) => text.push_str(&t.decode().expect("UTF-8 text")),
            Event::GeneralRef(r) => match r.resolve_char_ref().expect("character reference") {
                Some(c) => text.push(c),
                None => text.push(match r.decode().expect("entity").as_ref() {
                    "amp" => '&',
                    "lt" => '<',
                    "gt" => '>',
                    "quot" => '"',
                    "apos" => '\'',
                    other => panic!("unknown entity &{other};"),
                }),
            },
            Event::Eof => break,
            _ => {}
        }
    }
    assert!(root_seen, "no <svg> element");
    assert!(stack.is_empty(), "unclosed elements: {stack:?}");
    facts
}

/// Records an element's attributes; returns its name.
fn element(
    e: &quick_xml::events::BytesStart<'_>,
    facts: &mut SvgFacts,
    root_seen: &mut bool,
) -> String {
    let name = String::from_utf8_lossy(e.name().as_ref()).to_string();
    if !*root_seen {
        assert_eq!(name, "svg", "the root element is <svg>");
        *root_seen = true;
    }
    for a in e.attributes() {
        let a = a.expect("well-formed attribute");
        let key = String::from_utf8_lossy(a.key.as_ref()).to_string();
        let value = a
            .normalized_value(quick_xml::XmlVersion::Implicit1_0)
            .expect("attribute value")
            .to_string();
        match key.as_str() {
            "data-series" => {
                facts.series.insert(value);
            }
            "href" | "xlink:href" | "src" => facts.references.push(value),
            _ => {}
        }
    }
    name
}

/// Whether `reference` points to the network.
pub fn is_remote(reference: &str) -> bool {
    let r = reference
        .trim()
        .trim_matches(|c| c == '"' || c == '\'')
        .to_ascii_lowercase();
    r.starts_with("http:")
        || r.starts_with("https:")
        || r.starts_with("//")
        || r.starts_with("ftp:")
}

/// The example model `name` of the repository's `examples/`.
pub fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(name)
}

/// Whether `python3` can import every one of `modules` (Python's names); when not, says on
/// stderr that `test` is SKIPPED and what installs them (written to the stream directly, so
/// that it shows even when the harness captures output: the test is skipped, not passed).
pub fn python_imports(test: &str, modules: &[&str], pip_packages: &str) -> bool {
    let ok = std::process::Command::new("python3")
        .args(["-c", &format!("import {}", modules.join(", "))])
        .output()
        .is_ok_and(|o| o.status.success());
    if !ok {
        use std::io::Write as _;
        let _ = writeln!(
            std::io::stderr(),
            "SKIPPED {test}: python3 cannot import {} (`python3 -m pip install {pip_packages}`, as .ci/run does)",
            modules.join(", ")
        );
    }
    ok
}
