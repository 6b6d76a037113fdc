//! The figures of `hexaflex montecarlo --histogram` and `hexaflex sweep --plot`: well-formed
//! SVG with the expected series and labels, drawn from the run's own statistics, for the paper's
//! case and a second model; bad figure requests fail before any work and write nothing.

use crate::common;

use std::path::Path;

use common::{SvgFacts, gough66, hexaflex, parse_svg};
use serde_json::Value;

/// Runs `hexaflex ARGS FLAG DIR/figure.svg --quiet` and parses the figure and stdout.
fn with_figure(args: &[&str], flag: &str, model: Option<&Path>) -> (SvgFacts, String) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("figure.svg");
    let mut cmd = hexaflex();
    cmd.args(args);
    if let Some(m) = model {
        cmd.arg(m);
    }
    let run = cmd.arg(flag).arg(&out).arg("--quiet").assert().success();
    let stdout = String::from_utf8(run.get_output().stdout.clone()).unwrap();
    let facts = parse_svg(&std::fs::read_to_string(&out).unwrap());
    assert!(facts.embedded_font, "the SVG embeds its font");
    (facts, stdout)
}

fn modes(n: usize) -> Vec<String> {
    (1..=n).map(|m| format!("mode {m}")).collect()
}

#[test]
fn the_histogram_has_one_panel_per_mode_with_the_run_s_mean_and_deviation() {
    for model in [None, Some(gough66())] {
        let args = [
            "montecarlo",
            "--samples",
            "3000",
            "--seed",
            "7",
            "--leg-stiffness-rel",
            "0.02",
            "--json",
        ];
        let (facts, stdout) = with_figure(&args, "--histogram", model.as_deref());
        let summary: Value = serde_json::from_str(&stdout).unwrap();
        for entry in [
            "samples per bin",
            "mean of the samples",
            "mean ± 1σ (sample standard deviation)",
        ] {
            assert!(
                facts.texts.iter().any(|t| t == entry),
                "legend lacks {entry}"
            );
        }
        assert_eq!(
            facts.series,
            ["mean", "mean ± 1σ", "samples per bin"]
                .map(String::from)
                .into_iter()
                .collect()
        );
        for (m, f) in summary["frequencies"]
            .as_array()
            .unwrap()
            .iter()
            .enumerate()
        {
            let heading = format!(
                "mode {}: {:.3} ± {:.3} Hz",
                m + 1,
                f["mean_hz"].as_f64().unwrap(),
                f["std_hz"].as_f64().unwrap()
            );
            assert!(
                facts.texts.contains(&heading),
                "{heading} in {:?}",
                facts.texts
            );
        }
        assert_eq!(
            facts
                .texts
                .iter()
                .filter(|t| *t == "Frequency (Hz)")
                .count(),
            6
        );
    }
}

#[test]
fn a_one_axis_sweep_draws_every_mode_and_a_two_axis_sweep_a_heat_map() {
    let (facts, _) = with_figure(
        &["sweep", "--param", "geometry.base_angle_deg=10:60:11"],
        "--plot",
        None,
    );
    // Every mode, and (the grid is coarse: 5° steps) the shading of ambiguous intervals.
    let mut expected: std::collections::BTreeSet<String> = modes(6).into_iter().collect();
    expected.insert("mode tracking ambiguous (MAC < 0.8 or a rival > 0.5)".into());
    assert!(
        facts.series.is_subset(&expected) && facts.series.len() >= 6,
        "{:?}",
        facts.series
    );
    assert!(
        facts
            .texts
            .iter()
            .any(|t| t == "geometry.base_angle_deg (deg)")
    );
    assert!(facts.texts.iter().any(|t| t == "Natural frequency (Hz)"));

    // Descending axes are drawn ascending.
    let (facts, _) = with_figure(
        &[
            "sweep",
            "--param",
            "geometry.base_angle_deg=60:10:6",
            "--param",
            "geometry.leg_length=0.9:0.5:5",
            "--plot-mode",
            "3",
        ],
        "--plot",
        None,
    );
    assert!(facts.series.contains("f3 (Hz)"), "{:?}", facts.series);
    assert!(facts.texts.iter().any(|t| t == "geometry.leg_length (m)"));
    assert!(
        facts
            .texts
            .iter()
            .any(|t| t == "geometry.base_angle_deg (deg)")
    );

    let (facts, _) = with_figure(
        &["sweep", "--param", "platform.mass=5:20:4"],
        "--plot",
        Some(&gough66()),
    );
    assert!(modes(6).iter().all(|m| facts.series.contains(m)));
    assert!(facts.texts.iter().any(|t| t == "platform.mass (kg)"));
}

/// Asserts a failure with one `error:` line holding every needle, nothing on stdout and no
/// figure written.
fn fails_without_figure(args: &[&str], figure: &str, needles: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(figure);
    let out = hexaflex()
        .args(args)
        .arg(&path)
        .arg("--quiet")
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(out.stdout.is_empty());
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    for n in needles {
        assert!(stderr.contains(n), "`{n}` not in `{stderr}`");
    }
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

#[test]
fn bad_figure_requests_fail_cleanly() {
    fails_without_figure(
        &["montecarlo", "--samples", "10", "--histogram"],
        "h.gif",
        &["--histogram", "unknown figure format `.gif`"],
    );
    fails_without_figure(
        &["montecarlo", "--samples", "10", "--histogram"],
        "h.html",
        &["--histogram", "HTML is the interactive 3D view"],
    );
    fails_without_figure(
        &["sweep", "--param", "platform.mass=5:20:4", "--plot"],
        "s",
        &["--plot", "no file extension"],
    );
    fails_without_figure(
        &[
            "sweep",
            "--param",
            "platform.mass=5:20:4",
            "--param",
            "geometry.leg_length=0.6:0.8:3",
            "--plot-mode",
            "7",
            "--plot",
        ],
        "s.svg",
        &["--plot-mode 7", "6 modes"],
    );
}
