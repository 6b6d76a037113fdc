//! One test per class of bad model input: each must exit non-zero with one line on stderr that
//! names the key and the problem (and the line where the parser knows it), and never panic.

use std::path::PathBuf;

use assert_cmd::Command;

const ATHENA: &str = include_str!("../../../../examples/athena.toml");

/// Writes `text` to a temporary model file and runs `hexaflex analyze` on it.
fn analyze(text: &str) -> (i32, String, String) {
    let dir = tempfile::tempdir().unwrap();
    let path: PathBuf = dir.path().join("model.toml");
    std::fs::write(&path, text).unwrap();
    let out = Command::cargo_bin("hexaflex")
        .unwrap()
        .arg("analyze")
        .arg(&path)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

/// The paper's model with one line replaced.
fn athena_with(old: &str, new: &str) -> String {
    assert!(
        ATHENA.contains(old),
        "fixture line `{old}` not in athena.toml"
    );
    ATHENA.replacen(old, new, 1)
}

/// Asserts a clean failure: exit 1, nothing on stdout, one error line containing every needle.
fn assert_fails(text: &str, needles: &[&str]) {
    let (code, stdout, stderr) = analyze(text);
    assert_eq!(code, 1, "stderr: {stderr}");
    assert!(stdout.is_empty(), "stdout: {stdout}");
    let errors: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(errors.len(), 1, "stderr: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    for n in needles {
        assert!(errors[0].contains(n), "`{n}` not in `{}`", errors[0]);
    }
}

fn line_of(text: &str, needle: &str) -> String {
    let n = text.lines().position(|l| l.contains(needle)).unwrap() + 1;
    format!("line {n}:")
}

#[test]
fn syntax_error() {
    let text = athena_with("mass = 10.0", "mass = = 10.0");
    assert_fails(&text, &["TOML syntax error", &line_of(&text, "mass = =")]);
}

#[test]
fn unknown_key() {
    let text = athena_with("mass = 10.0", "mass = 10.0\nmas = 3.0");
    assert_fails(
        &text,
        &[
            "platform.mas",
            "unknown field",
            &line_of(&text, "mas = 3.0"),
        ],
    );
}

#[test]
fn missing_value() {
    let text = athena_with("mass = 10.0", "");
    assert_fails(&text, &["platform", "missing field `mass`"]);
    let text = athena_with("leg_length = 0.685", "");
    assert_fails(&text, &["geometry.leg_length", "missing"]);
}

#[test]
fn nan_and_infinity() {
    let text = athena_with("mass = 10.0", "mass = nan");
    assert_fails(
        &text,
        &["platform.mass", "finite", &line_of(&text, "mass = nan")],
    );
    let text = athena_with(
        "center_of_mass = [0.0, 0.0, 0.0]",
        "center_of_mass = [0.0, inf, 0.0]",
    );
    assert_fails(&text, &["platform.center_of_mass[1]", "finite"]);
}

#[test]
fn non_positive_mass_stiffness_or_modulus() {
    let text = athena_with("mass = 10.0", "mass = -1.0");
    assert_fails(
        &text,
        &[
            "platform.mass",
            "must be positive",
            &line_of(&text, "mass = -1.0"),
        ],
    );
    let text = athena_with("youngs_modulus = 70e9", "youngs_modulus = 0");
    assert_fails(&text, &["legs.youngs_modulus", "must be positive"]);
    let text = athena_with(
        "kind = \"beam\"\nyoungs_modulus = 70e9       # E (Pa)\ncross_section = 1e-4",
        "kind = \"axial\"\nstiffness = -5e6",
    );
    assert_fails(&text, &["legs.stiffness", "must be positive"]);
}

#[test]
fn per_leg_errors_name_the_leg() {
    let per_leg = "per_leg = [{ stiffness = 1e7 }, { stiffness = 1e7 }, { stiffness = 0.0 }, { stiffness = 1e7 }, { stiffness = 1e7 }, { stiffness = 1e7 }]";
    let text = athena_with(
        "cross_section = 1e-4",
        &format!("cross_section = 1e-4\n{per_leg}"),
    );
    assert_fails(&text, &["legs.per_leg[2].stiffness", "must be positive"]);
    let text = athena_with(
        "cross_section = 1e-4",
        "cross_section = 1e-4\nper_leg = [{ stiffness = 1e7 }]",
    );
    assert_fails(&text, &["legs.per_leg", "6 entries"]);
}

#[test]
fn inertia_not_symmetric_or_not_positive_definite() {
    let text = athena_with(
        "[[5.62, 0, 0], [0, 5.62, 0]",
        "[[5.62, 0.5, 0], [0, 5.62, 0]",
    );
    assert_fails(&text, &["platform.inertia", "not symmetric"]);
    let text = athena_with(
        "[[5.62, 0, 0], [0, 5.62, 0]",
        "[[-5.62, 0, 0], [0, 5.62, 0]",
    );
    assert_fails(&text, &["platform.inertia", "not positive definite"]);
}

#[test]
fn inertia_breaking_the_triangle_inequality() {
    // Beyond 1%: rejected.
    let text = athena_with("[0, 0, 11.25]]", "[0, 0, 11.5]]");
    assert_fails(&text, &["platform.inertia", "triangle inequality"]);
    // The paper's own tensor, 0.09% over: accepted with a warning.
    let (code, stdout, stderr) = analyze(ATHENA);
    assert_eq!(code, 0);
    assert!(stdout.contains("120.2847"));
    assert!(
        stderr.starts_with("warning:")
            && stderr.contains("platform.inertia")
            && stderr.contains("triangle")
    );
}

#[test]
fn leg_too_short() {
    let text = athena_with("leg_length = 0.685", "leg_length = 0.25");
    assert_fails(
        &text,
        &[
            "geometry.leg_length",
            "too short",
            &line_of(&text, "leg_length = 0.25"),
        ],
    );
}

const POINTS: &str = r#"
name = "points"
[geometry]
kind = "points"
base_points = [[1, 0, -1], [0.5, 0.866, -1], [-0.5, 0.866, -1], [-1, 0, -1], [-0.5, -0.866, -1], [0.5, -0.866, -1]]
platform_points = PLATFORM
[legs]
kind = "axial"
stiffness = 1e7
[platform]
mass = 10.0
inertia = [[1, 0, 0], [0, 1, 0], [0, 0, 1.5]]
"#;

#[test]
fn coincident_attachment_points() {
    let platform = "[[1, 0, -1], [0.5, 0.866, 0], [-0.5, 0.866, 0], [-1, 0, 0], [-0.5, -0.866, 0], [0.5, -0.866, 0]]";
    assert_fails(
        &POINTS.replace("PLATFORM", platform),
        &["geometry.platform_points[0]", "leg 1", "coincide"],
    );
}

#[test]
fn singular_stiffness_names_the_free_motions() {
    // Six vertical legs: x, y and rz are free.
    let platform = "[[1, 0, 0], [0.5, 0.866, 0], [-0.5, 0.866, 0], [-1, 0, 0], [-0.5, -0.866, 0], [0.5, -0.866, 0]]";
    assert_fails(
        &POINTS.replace("PLATFORM", platform),
        &[
            "geometry",
            "singular stiffness",
            "translation along x",
            "translation along y",
            "rotation about z",
        ],
    );
}

#[test]
fn wrong_kind_keys_and_types() {
    let text = athena_with("kind = \"six-three\"", "kind = \"five-two\"");
    assert_fails(&text, &["geometry.kind", "unknown variant"]);
    let text = athena_with("mass = 10.0", "mass = \"ten\"");
    assert_fails(&text, &["platform.mass", "invalid type"]);
    let text = athena_with(
        "cross_section = 1e-4",
        "cross_section = 1e-4\nstiffness = 1e7",
    );
    assert_fails(&text, &["legs.stiffness", "not allowed"]);
}

#[test]
fn unreadable_file() {
    let out = Command::cargo_bin("hexaflex")
        .unwrap()
        .args(["analyze", "/nonexistent/model.toml"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(
        stderr.starts_with("error: cannot read model file /nonexistent/model.toml"),
        "{stderr}"
    );
    assert_eq!(stderr.lines().count(), 1);
}

#[test]
fn garbage_bytes_do_not_panic() {
    let (code, _, stderr) = analyze("\u{0}\u{1}[[[===\"\n\t]]]]");
    assert_eq!(code, 1);
    assert!(stderr.starts_with("error:") && !stderr.contains("panicked"));
}
