//! The example corpus: `verify`, `validate` and `report` on every model in `examples/`, each
//! expected to pass. A model the nonlinear multibody model cannot carry (appendages, hysteretic
//! damping) is refused by `validate` with the
//! feature named, and its report says "not applicable, because ..." in the validation and
//! strut-mass sections and counts those checks as not applicable.

use crate::common;

use std::path::{Path, PathBuf};

use common::run;

fn examples() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let mut out: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("examples/ exists")
        .map(|e| e.expect("a directory entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        // A model has a geometry; the other TOML files are tables a model refers to (a leg's
        // modal summary).
        .filter(|p| {
            std::fs::read_to_string(p).is_ok_and(|t| t.lines().any(|l| l.trim() == "[geometry]"))
        })
        .collect();
    out.sort();
    out
}

/// What `validate` says of a model the multibody model cannot carry.
const NOT_CARRIED: &str = "the multibody model cannot represent";

#[test]
fn the_corpus_holds_the_issue_s_hexapods() {
    let names: Vec<String> = examples()
        .iter()
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    for n in [
        "cubic_secondary_mirror",
        "gough66",
        "as_built_asymmetric",
        "heavy_payload_rig",
    ] {
        assert!(names.iter().any(|x| x == n), "{n} missing from {names:?}");
    }
}

#[test]
fn every_example_verifies() {
    for ex in examples() {
        let path = ex.to_str().unwrap();
        let (code, stdout, stderr) = run(&["verify", "-q", path]);
        assert_eq!(code, 0, "{path}: {stderr}\n{stdout}");
        assert!(!stdout.contains("FAIL"), "{path}:\n{stdout}");
        assert!(
            !stdout.contains("NaN") && !stdout.contains("inf"),
            "{path}:\n{stdout}"
        );
    }
}

#[test]
fn every_example_validates_or_is_refused_with_the_feature_named() {
    for ex in examples() {
        let path = ex.to_str().unwrap();
        let (code, stdout, stderr) = run(&["validate", "-q", path]);
        if code == 0 {
            assert!(stdout.contains("PASS"), "{path}:\n{stdout}");
            assert!(!stdout.contains(" NO"), "{path}:\n{stdout}");
        } else {
            // Only the flexible appendages are beyond the multibody model.
            assert!(
                path.ends_with("spacecraft.toml"),
                "{path} refused: {stderr}"
            );
            assert!(stdout.is_empty(), "{path}: {stdout}");
            let errors: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error:")).collect();
            assert_eq!(errors.len(), 1, "{path}: {stderr}");
            assert!(errors[0].contains(NOT_CARRIED), "{path}: {stderr}");
        }
    }
}

#[test]
fn every_example_gets_a_whole_report_that_passes() {
    let tmp = tempfile::tempdir().unwrap();
    for ex in examples() {
        let path = ex.to_str().unwrap();
        let out = tmp.path().join(ex.file_stem().unwrap());
        let (code, _, stderr) = run(&["report", "-q", path, "--out", out.to_str().unwrap()]);
        assert_eq!(code, 0, "{path}: {stderr}");
        let html = std::fs::read_to_string(out.join("index.html")).unwrap();
        assert!(
            html.contains("verdict pass"),
            "{path}: the summary is not PASS"
        );
        assert!(!html.contains(">FAIL<"), "{path}: a row fails");
        for s in [
            "id=\"verification\"",
            "id=\"validation\"",
            "id=\"strut-mass\"",
        ] {
            assert!(html.contains(s), "{path}: no {s} section");
        }
        assert!(
            !html.contains(">inf<") && !html.contains(">NaN<"),
            "{path}: a table prints inf or NaN"
        );
        assert!(
            html.contains("Validation: not applicable, because")
                || html.contains("Validation: the Table A2 impulses through the nonlinear model"),
            "{path}: the validation section neither validates nor says why not"
        );
        assert!(has_bode(&out), "{path}: no Bode figure");
    }
}

fn has_bode(report: &Path) -> bool {
    std::fs::read_dir(report.join("figures"))
        .map(|d| {
            d.filter_map(Result::ok)
                .any(|e| e.file_name().to_string_lossy().starts_with("bode-"))
        })
        .unwrap_or(false)
}
