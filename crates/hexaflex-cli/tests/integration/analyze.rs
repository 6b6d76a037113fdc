//! `hexaflex analyze` on the built-in case: the JSON contract and the paper's numbers.

use assert_cmd::Command;
use serde_json::Value;

fn analyze_json(extra: &[&str]) -> Value {
    let out = Command::cargo_bin("hexaflex")
        .unwrap()
        .args(["analyze", "--json"])
        .args(extra)
        .output()
        .unwrap();
    assert!(out.status.success());
    serde_json::from_slice(&out.stdout).unwrap()
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap()
}

#[test]
fn json_has_the_documented_shape_and_the_papers_numbers() {
    let v = analyze_json(&[]);
    assert_eq!(v["name"], "ATHENA hexapod case study");
    let f: Vec<f64> = v["frequencies_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(num)
        .collect();
    let expected = [120.2847, 120.2847, 193.2751, 351.6652, 399.7358, 399.7358];
    for (a, b) in f.iter().zip(expected) {
        assert!((a - b).abs() < 1e-4, "{a} vs {b}");
    }
    assert_eq!(v["stiffness"].as_array().unwrap().len(), 6);
    assert!((num(&v["stiffness"][2][2]) - 4.8822e7).abs() < 0.0005 * 4.8822e7);
    assert_eq!(v["mass_matrix"][5][5], 11.25);
    assert_eq!(v["mode_shapes"].as_array().unwrap().len(), 6);
    assert_eq!(v["geometry"]["base_points"].as_array().unwrap().len(), 6);
    assert_eq!(
        v["geometry"]["platform_points"].as_array().unwrap().len(),
        6
    );
    assert!((num(&v["geometry"]["derived"]["height_m"]) - 0.6112523).abs() < 1e-7);
    let cases = v["impulse_responses"].as_array().unwrap();
    let inputs: Vec<&str> = cases.iter().map(|c| c["input"].as_str().unwrap()).collect();
    assert_eq!(inputs, ["fx", "fy", "fz", "tx", "ty", "tz"]);
    for c in cases {
        assert_eq!(num(&c["impulse"]), 0.01);
        let dofs: Vec<&str> = c["outputs"]
            .as_array()
            .unwrap()
            .iter()
            .map(|o| o["dof"].as_str().unwrap())
            .collect();
        assert_eq!(dofs, ["x", "y", "z", "rx", "ry", "rz"]);
    }
    // fz excites z alone, at 351.67 Hz, with amplitude p / (m ω) = 0.01 / (10 · 2π · 351.6652).
    let z = &cases[2]["outputs"][2]["terms"];
    assert_eq!(z.as_array().unwrap().len(), 1);
    let amp = 0.01 / (10.0 * std::f64::consts::TAU * 351.6652);
    assert!((num(&z[0]["amplitude"]) - amp).abs() < 1e-6 * amp);
}

#[test]
fn the_impulse_option_scales_the_amplitudes() {
    let a = analyze_json(&[]);
    let b = analyze_json(&["--impulse", "0.02"]);
    let amp = |v: &Value| num(&v["impulse_responses"][0]["outputs"][0]["terms"][0]["amplitude"]);
    assert!((amp(&b) / amp(&a) - 2.0).abs() < 1e-12);
}

#[test]
fn a_bad_option_value_is_refused() {
    let out = Command::cargo_bin("hexaflex")
        .unwrap()
        .args(["analyze", "--impulse=-1"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8(out.stderr).unwrap().contains("positive"));
}

#[test]
fn version_and_help() {
    let out = Command::cargo_bin("hexaflex")
        .unwrap()
        .arg("--version")
        .output()
        .unwrap();
    assert!(
        String::from_utf8(out.stdout)
            .unwrap()
            .starts_with("hexaflex 0.")
    );
    let out = Command::cargo_bin("hexaflex")
        .unwrap()
        .args(["analyze", "--help"])
        .output()
        .unwrap();
    let help = String::from_utf8(out.stdout).unwrap();
    assert!(help.contains("--json") && help.contains("--impulse"));
}
