//! `hexaflex spacecraft` and `hexaflex check` through the command line, and the model-file keys
//! of this feature (appendages, limits, requirements) as one clear error line each when wrong.

use assert_cmd::Command;
use serde_json::Value;

const SPACECRAFT: &str = include_str!("../../../../examples/spacecraft.toml");

fn run_on(text: &str, args: &[&str]) -> (i32, String, String) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("model.toml");
    std::fs::write(&path, text).unwrap();
    let out = Command::cargo_bin("hexaflex")
        .unwrap()
        .arg(args[0])
        .arg(&path)
        .args(&args[1..])
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

/// The example with one piece of text replaced.
fn with(old: &str, new: &str) -> String {
    assert!(SPACECRAFT.contains(old), "`{old}` not in the example");
    SPACECRAFT.replacen(old, new, 1)
}

/// Exit 1, nothing on stdout, one error line naming the key and the problem (and the line).
fn assert_model_fails(text: &str, needles: &[&str]) {
    let (code, stdout, stderr) = run_on(text, &["spacecraft"]);
    assert_eq!(code, 1, "stderr: {stderr}");
    assert!(stdout.is_empty(), "stdout: {stdout}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let errors: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(errors.len(), 1, "stderr: {stderr}");
    for n in needles {
        assert!(errors[0].contains(n), "`{n}` not in `{}`", errors[0]);
    }
}

fn line_of(text: &str, needle: &str) -> String {
    format!(
        "line {}:",
        text.lines().position(|l| l.contains(needle)).unwrap() + 1
    )
}

#[test]
fn the_coupling_report_lists_rigid_hexapod_and_appendage_modes() {
    let (code, stdout, stderr) = run_on(SPACECRAFT, &["spacecraft", "--json"]);
    assert_eq!(code, 0, "{stderr}");
    let v: Value = serde_json::from_str(&stdout).unwrap();
    let modes = v["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 18);
    let kind = |k: &str| modes.iter().filter(|m| m["subsystem"] == k).count();
    assert_eq!(kind("rigid body"), 6);
    assert_eq!(kind("hexapod"), 6);
    assert_eq!(kind("array_plus_y") + kind("array_minus_y"), 6);
    assert_eq!(v["dofs"][12], "array_plus_y_q1");
    // The hexapod's first coupled mode sits above the fixed-base one (the main body recoils).
    let first_hexapod = modes.iter().find(|m| m["subsystem"] == "hexapod").unwrap();
    assert!(first_hexapod["shift_percent"].as_f64().unwrap() > 0.0);
    let (code, text, _) = run_on(SPACECRAFT, &["spacecraft"]);
    assert_eq!(code, 0);
    assert!(
        text.contains("Closest hexapod and appendage modes"),
        "{text}"
    );
}

#[test]
fn check_reports_margins_and_passes() {
    let (code, stdout, stderr) = run_on(SPACECRAFT, &["check", "--json"]);
    assert_eq!(code, 0, "{stderr}");
    let v: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["passed"], true);
    let req = v["requirements"].as_array().unwrap();
    assert_eq!(req.len(), 4);
    for r in req {
        let (value, limit, margin) = (
            r["value"].as_f64().unwrap(),
            r["limit"].as_f64().unwrap(),
            r["margin"].as_f64().unwrap(),
        );
        let expected = if r["key"].as_str().unwrap().starts_with("min_") {
            value - limit
        } else {
            limit - value
        };
        assert_eq!(margin, expected, "{r}");
    }
}

#[test]
fn a_failed_requirement_exits_non_zero_after_the_report() {
    let text = with(
        "min_first_frequency_hz = 100.0",
        "min_first_frequency_hz = 150.0",
    );
    let (code, stdout, stderr) = run_on(&text, &["check"]);
    assert_eq!(code, 1, "{stderr}");
    assert!(stdout.contains("FAIL"), "{stdout}");
    let errors: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(errors.len(), 1, "{stderr}");
    assert!(
        errors[0].contains("1 of 4 requirement(s) not met: min_first_frequency_hz (margin -2.97"),
        "{}",
        errors[0]
    );
    let text = with("max_leg_force_n = 1000.0", "max_leg_force_n = 300.0");
    let (code, _, stderr) = run_on(&text, &["check"]);
    assert_eq!(code, 1);
    assert!(stderr.contains("max_leg_force_n (margin -3.98"), "{stderr}");
}

#[test]
fn appendage_data_errors_name_the_key() {
    let text = with(
        "frequencies_hz = [0.9, 2.6, 5.8]",
        "frequencies_hz = [0.9, 0.0, 5.8]",
    );
    assert_model_fails(
        &text,
        &[
            "appendages[0].frequencies_hz[1]",
            "appendage frequency must be positive (got 0 Hz)",
            &line_of(&text, "frequencies_hz = [0.9, 0.0"),
        ],
    );
    let text = with(
        "frequencies_hz = [0.9, 2.6, 5.8]",
        "frequencies_hz = [0.9, -2.6, 5.8]",
    );
    assert_model_fails(&text, &["got -2.6 Hz"]);
    let text = with("  [0.0,  0.0,  0.0],\n", "");
    assert_model_fails(
        &text,
        &[
            "appendages[0].participation",
            "participation matrix must be 6x3",
            "got 5 rows",
        ],
    );
    let text = with("  [3.91, 0.0,  0.0],\n", "  [3.91, 0.0],\n");
    assert_model_fails(&text, &["must be 6x3", "got 2 entries in row 3"]);
    let text = with(
        "damping_ratios = [0.005, 0.005, 0.005]",
        "damping_ratios = [0.005, 0.005]",
    );
    assert_model_fails(
        &text,
        &[
            "appendages[0].damping_ratios",
            "one damping ratio per mode: 3 (got 2)",
        ],
    );
    let text = with(
        "kind = \"free\"\nmass = 500.0",
        "kind = \"free\"\nmass = 20.0",
    );
    assert_model_fails(
        &text,
        &["appendages: ", "modal masses exceed the main body's"],
    );
    let text = with("name = \"array_minus_y\"", "name = \"array_plus_y\"");
    assert_model_fails(&text, &["appendages[1].name", "used by another appendage"]);
    let text = with("name = \"array_minus_y\"", "name = \"array minus y\"");
    assert_model_fails(&text, &["appendages[1].name", "letters, digits"]);
    let text = with("[base]\nkind = \"free\"", "[base]\nkind = \"fixed\"")
        .replace("mass = 500.0\n", "")
        .replace("inertia = [[350, 0, 0], [0, 180, 0], [0, 0, 340]]\n", "")
        .replace("center_of_mass = [0.0, 0.0, -1.4]\n", "");
    assert_model_fails(&text, &["appendages: not allowed", "base.kind = \"free\""]);
    let text = with(
        "frequencies_hz = [0.9, 2.6, 5.8]",
        "frequencies = [0.9, 2.6, 5.8]",
    );
    assert_model_fails(&text, &["appendages[0]", "unknown field `frequencies`"]);
}

#[test]
fn limit_and_requirement_errors_name_the_key() {
    let text = with("stroke = [-0.01, 0.01]", "stroke = [0.01, -0.01]");
    assert_model_fails(
        &text,
        &[
            "legs.stroke",
            "min <= 0 <= max",
            &line_of(&text, "stroke ="),
        ],
    );
    let text = with("stroke = [-0.01, 0.01]", "stroke = [-0.9, 0.01]");
    assert_model_fails(&text, &["legs.stroke", "to nothing"]);
    let text = with(
        "max_base_joint_angle_deg = 5.0",
        "max_base_joint_angle_deg = 190.0",
    );
    assert_model_fails(
        &text,
        &[
            "legs.max_base_joint_angle_deg",
            "strictly between 0 and 180",
        ],
    );
    let text = with(
        "quasi_static_acceleration = [30.0, 0.0, 75.0]   # launch: 3 g lateral, 7.5 g axial (m/s^2)\n",
        "",
    );
    assert_model_fails(
        &text,
        &["requirements.max_leg_force_n", "missing: a load case"],
    );
    let text = with(
        "min_mode_separation_hz = 50.0",
        "min_mode_separation_hz = -5.0",
    );
    assert_model_fails(
        &text,
        &["requirements.min_mode_separation_hz", "must be positive"],
    );
    let text = format!(
        "{}\n[requirements]\nmin_mode_separation_hz = 5.0\n",
        include_str!("../../../../examples/athena.toml")
    );
    assert_model_fails(
        &text,
        &[
            "requirements.min_mode_separation_hz",
            "needs [[appendages]]",
        ],
    );
}

#[test]
fn the_spacecraft_report_needs_a_free_base() {
    let out = Command::cargo_bin("hexaflex")
        .unwrap()
        .args(["spacecraft", "-q"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(stderr.contains("the base is fixed"), "{stderr}");
}

/// One model, one answer: `analyze` on a free-base model gives the whole model's flexible
/// frequencies (the ones `spacecraft` couples), with the hexapod on a held base beside them
/// (the ones `spacecraft` calls fixed-base), and its mode shapes span the whole model's DOFs.
#[test]
fn analyze_gives_the_whole_model_s_frequencies_and_the_held_base_beside_them() {
    let json = |args: &[&str]| -> Value {
        let (code, stdout, stderr) = run_on(SPACECRAFT, args);
        assert_eq!(code, 0, "{stderr}");
        serde_json::from_str(&stdout).unwrap()
    };
    let analyze = json(&["analyze", "--json", "-q"]);
    let coupled = json(&["spacecraft", "--json", "-q"]);
    let numbers = |v: &Value| -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let flexible: Vec<f64> = coupled["modes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["frequency_hz"].as_f64().unwrap())
        .filter(|&f| f > 0.0)
        .collect();
    let whole = numbers(&analyze["frequencies_hz"]);
    assert_eq!(whole.len(), flexible.len());
    for (a, b) in whole.iter().zip(&flexible) {
        assert!((a - b).abs() <= 1e-9 * b, "analyze {a} vs spacecraft {b}");
    }
    let held = numbers(&analyze["held_base"]["frequencies_hz"]);
    for (a, b) in held.iter().zip(&numbers(&coupled["fixed_base_hz"])) {
        assert!((a - b).abs() <= 1e-9 * b, "held base {a} vs fixed base {b}");
    }
    let dofs = analyze["dofs"].as_array().unwrap().len();
    assert_eq!(dofs, coupled["dofs"].as_array().unwrap().len());
    assert_eq!(analyze["rigid_body_modes"].as_u64(), Some(6));
    for shape in analyze["mode_shapes"].as_array().unwrap() {
        assert_eq!(shape.as_array().unwrap().len(), dofs);
    }
}
