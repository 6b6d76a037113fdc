//! `hexaflex validate` and `hexaflex bode` through the command line: output shapes, and every
//! class of bad input (options, strut keys in the model file, a leg through zero length, a
//! diverging simulation) failing cleanly with one line and a non-zero exit.

use std::path::PathBuf;

use assert_cmd::Command;
use serde_json::Value;

const ATHENA: &str = include_str!("../../../../examples/athena.toml");

/// Runs `hexaflex ARGS...` with the model text `model` (if any) as a temporary file first.
fn run(model: Option<&str>, args: &[&str]) -> (i32, String, String) {
    let dir = tempfile::tempdir().unwrap();
    let mut cmd = Command::cargo_bin("hexaflex").unwrap();
    cmd.arg(args[0]);
    if let Some(text) = model {
        let path: PathBuf = dir.path().join("model.toml");
        std::fs::write(&path, text).unwrap();
        cmd.arg(&path);
    }
    cmd.args(&args[1..]);
    let out = cmd.output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

/// Asserts a clean failure: exit 1 (or clap's 2), nothing on stdout, one error line containing
/// every needle, no panic.
fn assert_fails(model: Option<&str>, args: &[&str], needles: &[&str]) {
    let (code, stdout, stderr) = run(model, args);
    assert!(code == 1 || code == 2, "exit {code}, stderr: {stderr}");
    assert!(stdout.is_empty(), "stdout: {stdout}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let errors: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error")).collect();
    assert_eq!(errors.len(), 1, "stderr: {stderr}");
    for n in needles {
        assert!(stderr.contains(n), "`{n}` not in `{stderr}`");
    }
}

fn with_struts(table: &str) -> String {
    format!("{ATHENA}\n[legs.strut]\n{table}\n")
}

#[test]
fn bode_json_has_the_documented_shape_and_peaks_at_the_modes() {
    let (code, stdout, stderr) = run(
        None,
        &[
            "bode",
            "-q",
            "--input",
            "fx",
            "--output",
            "ry",
            "--json",
            "--from-hz",
            "50",
            "--to-hz",
            "500",
            "--points",
            "2000",
        ],
    );
    assert_eq!(code, 0, "{stderr}");
    let v: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["input"], "fx");
    assert_eq!(v["output"], "ry");
    let f: Vec<f64> = v["frequencies_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(f.len(), 2000);
    assert!(f.windows(2).all(|w| w[1] > w[0]));
    let curves = v["curves"].as_array().unwrap();
    assert_eq!(curves.len(), 4);
    assert!(curves[0]["leg_mass_ratio"].is_null());
    assert_eq!(curves[3]["leg_mass_ratio"], 0.01);
    for c in curves {
        for key in ["label", "magnitude", "magnitude_db", "phase_deg"] {
            assert!(!c[key].is_null(), "{key}");
        }
        let m: Vec<f64> = c["magnitude"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let db: Vec<f64> = c["magnitude_db"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        assert!((db[7] - 20.0 * m[7].log10()).abs() < 1e-9);
    }
    // fx drives ry through the x-ry modes at 120.28 and 399.74 Hz: the equivalent curve's two
    // largest local maxima sit there.
    let m: Vec<f64> = curves[0]["magnitude"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let mut peaks: Vec<(f64, f64)> = (1..m.len() - 1)
        .filter(|&k| m[k] > m[k - 1] && m[k] > m[k + 1])
        .map(|k| (m[k], f[k]))
        .collect();
    peaks.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut top: Vec<f64> = peaks.iter().take(2).map(|p| p.1).collect();
    top.sort_by(f64::total_cmp);
    assert!((top[0] / 120.2847 - 1.0).abs() < 2e-3, "{top:?}");
    assert!((top[1] / 399.7358 - 1.0).abs() < 2e-3, "{top:?}");
}

#[test]
fn validate_json_has_the_documented_shape() {
    let (code, stdout, stderr) = run(
        None,
        &[
            "validate",
            "-q",
            "--json",
            "--input",
            "fz",
            "--leg-mass-ratio",
            "0.01",
        ],
    );
    assert_eq!(code, 0, "{stderr}");
    let v: Value = serde_json::from_str(&stdout).unwrap();
    let cases = v["impulse_cases"].as_array().unwrap();
    assert_eq!(cases.len(), 1);
    assert_eq!(cases[0]["input"], "fz");
    assert!(cases[0]["energy_relative_drift"].as_f64().unwrap() < 1e-6);
    let term = &cases[0]["outputs"][0]["terms"][0];
    assert_eq!(cases[0]["outputs"][0]["dof"], "z");
    for key in [
        "expected_frequency_hz",
        "identified_frequency_hz",
        "expected_amplitude",
        "identified_amplitude",
        "frequency_rel_error",
        "amplitude_rel_error",
    ] {
        assert!(term[key].is_number(), "{key}");
    }
    assert!(term["frequency_rel_error"].as_f64().unwrap() < 1e-5);
    let study = v["mass_study"].as_array().unwrap();
    assert_eq!(study.len(), 1);
    assert_eq!(study[0]["leg_mass_ratio"], 0.01);
    for key in [
        "frequencies_hz",
        "identified_frequencies_hz",
        "relative_shift",
    ] {
        let list = study[0][key].as_array().unwrap();
        assert_eq!(list.len(), 6, "{key}");
    }
    let f: Vec<f64> = study[0]["frequencies_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(f.windows(2).all(|w| w[1] >= w[0]), "ascending");
    assert_eq!(v["pass"], true);
}

#[test]
fn bode_csv_has_one_row_per_frequency() {
    let (code, stdout, stderr) = run(
        None,
        &[
            "bode",
            "-q",
            "--csv",
            "--points",
            "5",
            "--leg-mass-ratio",
            "0.01",
        ],
    );
    assert_eq!(code, 0, "{stderr}");
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 6);
    assert!(lines[0].starts_with("frequency_hz,equivalent model: magnitude"));
    assert_eq!(lines[1].split(',').count(), 7);
}

#[test]
fn model_file_struts_match_the_same_leg_mass_ratio() {
    let text = with_struts("mass_ratio = 0.01");
    let (code, stdout, stderr) = run(
        Some(&text),
        &[
            "bode",
            "-q",
            "--json",
            "--points",
            "40",
            "--leg-mass-ratio",
            "0.01",
        ],
    );
    assert_eq!(code, 0, "{stderr}");
    let v: Value = serde_json::from_str(&stdout).unwrap();
    let curves = v["curves"].as_array().unwrap();
    assert_eq!(curves.len(), 3);
    assert_eq!(curves[1]["label"], "multibody (model-file struts)");
    assert_eq!(curves[1]["leg_mass_ratio"], 0.01);
    assert_eq!(curves[1]["magnitude"], curves[2]["magnitude"]);
    // 0.1 kg per strut written as a mass gives the same model as the ratio.
    let (_, by_mass, _) = run(
        Some(&with_struts("mass = 0.1")),
        &[
            "bode",
            "-q",
            "--json",
            "--points",
            "40",
            "--leg-mass-ratio",
            "0.01",
        ],
    );
    let w: Value = serde_json::from_str(&by_mass).unwrap();
    assert_eq!(w["curves"][1]["magnitude"], curves[1]["magnitude"]);
}

#[test]
fn bad_bode_options_fail_cleanly() {
    for r in ["0", "1.5", "-0.1", "nan"] {
        assert_fails(
            None,
            &["bode", "-q", "--leg-mass-ratio", r],
            &["--leg-mass-ratio"],
        );
    }
    assert_fails(
        None,
        &["bode", "-q", "--input", "fq"],
        &["--input", "`fq`", "fx, fy, fz, tx, ty, tz"],
    );
    assert_fails(
        None,
        &["bode", "-q", "--output", "base_x"],
        &["--output", "`base_x`"],
    );
    assert_fails(
        None,
        &["bode", "-q", "--from-hz", "100", "--to-hz", "10"],
        &["--from-hz", "0 < from < to"],
    );
    assert_fails(
        None,
        &["bode", "-q", "--damping-ratio", "-1"],
        &["--damping-ratio"],
    );
}

#[test]
fn bad_strut_keys_fail_cleanly_naming_the_key() {
    let cases: [(&str, &[&str]); 7] = [
        ("mass = -0.1", &["legs.strut.mass", "must not be negative"]),
        (
            "mass_ratio = 1.5",
            &["legs.strut.mass_ratio", "must lie in (0, 1]"],
        ),
        (
            "mass_ratio = 0.0",
            &["legs.strut.mass_ratio", "must lie in (0, 1]"],
        ),
        ("mass = 0.1\nmass_ratio = 0.01", &["legs.strut", "one of"]),
        (
            "lower = { mass = 0.05, inertia = [[1e-3, 0, 0], [0, 1e-3, 0], [0, 0, -1e-4]], center_of_mass = [0, 0, 0.17] }\nupper = { mass = 0.05, inertia = [[1e-3, 0, 0], [0, 1e-3, 0], [0, 0, 1e-4]], center_of_mass = [0, 0, -0.17] }",
            &["legs.strut.lower.inertia", "not positive definite"],
        ),
        (
            "lower = { mass = -0.05, inertia = [[1e-3, 0, 0], [0, 1e-3, 0], [0, 0, 1e-4]], center_of_mass = [0, 0, 0.17] }\nupper = { mass = 0.05, inertia = [[1e-3, 0, 0], [0, 1e-3, 0], [0, 0, 1e-4]], center_of_mass = [0, 0, -0.17] }",
            &["legs.strut.lower.mass", "must be positive"],
        ),
        (
            "lower = { mass = 0.05, inertia = [[1e-3, 0, 0], [0, 1e-3, 0], [0, 0, 1e-4]], center_of_mass = [0, 0, 0.17] }",
            &["legs.strut.upper", "go together"],
        ),
    ];
    for (table, needles) in cases {
        let text = with_struts(table);
        assert_fails(Some(&text), &["bode", "-q"], needles);
    }
    // A line number where the key is known.
    let text = with_struts("mass = -0.1");
    let line = text.lines().position(|l| l == "mass = -0.1").unwrap() + 1;
    assert_fails(Some(&text), &["bode", "-q"], &[&format!("line {line}:")]);
}

#[test]
fn bad_validate_options_fail_cleanly() {
    assert_fails(
        None,
        &["validate", "-q", "--leg-mass-ratio", "2"],
        &["--leg-mass-ratio", "(0, 1]"],
    );
    assert_fails(
        None,
        &["validate", "-q", "--input", "fw"],
        &["--input", "`fw`"],
    );
    assert_fails(
        None,
        &["validate", "-q", "--dt", "1e-12", "--input", "fz"],
        &["steps exceed the limit"],
    );
    assert_fails(
        None,
        &["validate", "-q", "--duration", "-1"],
        &["--duration"],
    );
}

#[test]
fn what_the_multibody_model_cannot_carry_is_refused() {
    let text = ATHENA.replacen("cross_section", "loss_factor = 0.02\ncross_section", 1);
    let why = "cannot represent leg 1's hysteretic loss factor";
    assert_fails(Some(&text), &["validate", "-q"], &[why]);
    // bode draws the equivalent model's curve and says why the multibody curves are left out.
    let (code, stdout, stderr) = run(Some(&text), &["bode", "-q", "--json"]);
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stdout.contains("multibody curves not drawn") && stdout.contains(why),
        "{stdout}"
    );
}

/// Given modal damping is carried as the equivalent model's classical damping matrix between
/// base and platform: the paper's hexapod with unequal ratios validates, its identified decay
/// rates those of the damped modes.
#[test]
fn modal_damping_is_carried_as_a_viscous_link() {
    assert_validates(&format!(
        "{ATHENA}\n[damping]\nmodal_ratios = [0.005, 0.005, 0.01, 0.01, 0.02, 0.02]\n"
    ));
}

/// `validate` on the model `text` exits 0 and passes every check.
fn assert_validates(text: &str) {
    let (code, stdout, stderr) = run(Some(text), &["validate", "-q"]);
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stdout.contains("PASS") && !stdout.contains("FAIL"),
        "{stdout}"
    );
}

/// Gravity is carried (the nominal pose the loaded equilibrium): the paper's hexapod in 1 g
/// validates, its multibody `K` the equivalent model's loaded one.
#[test]
fn a_hexapod_under_gravity_validates() {
    assert_validates(&format!(
        "{ATHENA}\n[environment]\ngravity = [0.3, -0.2, -9.81]\n"
    ));
}

#[test]
fn a_leg_through_zero_length_stops_the_simulation_with_time_and_state() {
    // 1e5 N s up on 10 kg: the platform swings through the base.
    assert_fails(
        None,
        &["validate", "-q", "--input", "fz", "--impulse", "1e5"],
        &[
            "case fz",
            "simulation stopped at t = ",
            "passes through zero length",
            "state: displacement",
        ],
    );
}

#[test]
fn a_diverging_simulation_stops_cleanly() {
    // ω h = 2π 400 Hz 2 ms = 5 > 2√2: RK4 is unstable.
    assert_fails(
        None,
        &["validate", "-q", "--input", "tx", "--dt", "2e-3"],
        &[
            "case tx",
            "simulation stopped at t = ",
            "diverged",
            "state: displacement",
        ],
    );
}

/// The README's output blocks of these commands are what they print today.
#[test]
fn readme_blocks_show_the_current_output() {
    let readme = include_str!("../../../../README.md");
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    for marker in README_BLOCKS {
        let start_tag = format!("<!-- {marker}:start -->\n```text\n$ hexaflex ");
        let start = readme.find(&start_tag).expect(marker) + start_tag.len();
        let end = readme
            .find(&format!("```\n<!-- {marker}:end -->"))
            .expect(marker);
        let (command, shown) = readme[start..end].split_once('\n').unwrap();
        let out = Command::cargo_bin("hexaflex")
            .unwrap()
            .current_dir(root)
            .args(command.split_whitespace())
            .output()
            .unwrap();
        assert!(out.status.success(), "{marker}");
        assert_eq!(
            shown.trim_end(),
            String::from_utf8(out.stdout).unwrap().trim_end(),
            "regenerate the README block {marker} from `hexaflex {command}`"
        );
    }
}

/// The README blocks checked above.
const README_BLOCKS: &[&str] = &["bode-output", "validate-output"];

/// A beam-leg model with modal damping: `--json` carries the linearised `C` against the
/// equivalent one and the discretised-strut study, whose error falls at order 2 to below 1e-8;
/// an axial-leg model has no such study.
#[test]
fn beam_struts_are_validated_discretised_and_the_damping_linearised() {
    let beams = include_str!("../../../../examples/athena_clamped_beams.toml");
    let (code, stdout, stderr) = run(Some(beams), &["validate", "-q", "--json", "--input", "fz"]);
    assert_eq!(code, 0, "{stderr}");
    let v: Value = serde_json::from_str(&stdout).unwrap();
    let c = v["linearization"]["damping_rel_error"].as_f64().unwrap();
    assert!(c < 1e-8, "C relative error {c:e}");
    let rows = v["segmented_struts"].as_array().unwrap();
    assert!(rows.len() >= 4);
    let last = rows.last().unwrap()["stiffness_rel_error"]
        .as_f64()
        .unwrap();
    assert!(last < 1e-8, "finest discretisation {last:e}");
    let first = rows[0]["stiffness_rel_error"].as_f64().unwrap();
    assert!(
        first > 100.0 * last,
        "no convergence: {first:e} to {last:e}"
    );
    for r in &rows[1..] {
        let order = r["observed_order"].as_f64().unwrap();
        assert!((1.9..2.1).contains(&order), "observed order {order}");
    }
    let (code, stdout, _) = run(None, &["validate", "-q", "--json", "--input", "fz"]);
    assert_eq!(code, 0);
    let v: Value = serde_json::from_str(&stdout).unwrap();
    assert!(v["segmented_struts"].is_null());
    assert!(v["linearization"]["damping_rel_error"].is_null());
}
