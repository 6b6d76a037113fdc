//! `hexaflex verify`: the JSON shape of the issue, the paper's numbers through the command,
//! the convergence study, time series files, damped models (decay rates), a closed stdout
//! pipe, and every class of bad input (one error line, non-zero exit, nothing on stdout,
//! nothing written).

use crate::common;

use std::process::Stdio;

use common::{json, run};
use serde_json::Value;

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn verify_json_has_the_issue_s_shape_and_the_paper_s_numbers() {
    let v = json(&["verify", "-q", "--json"]);
    assert_eq!(v["integrator"], "rk4");
    assert!((num(&v["steps_per_period"]) - 100.0).abs() < 1e-9);
    assert!(num(&v["step_s"]) > 0.0);
    assert!(num(&v["duration_s"]) * 120.2847 >= 20.0);
    assert_eq!(v["pass"], true);
    let cases = v["cases"].as_array().unwrap();
    let inputs: Vec<&str> = cases.iter().map(|c| c["input"].as_str().unwrap()).collect();
    assert_eq!(inputs, ["fx", "fy", "fz", "tx", "ty", "tz"]);
    // The expected terms are `analyze`'s Table A2 oscillations, term for term.
    let analyze = json(&["analyze", "-q", "--json"]);
    let mut primaries = 0;
    for (c, a) in cases
        .iter()
        .zip(analyze["impulse_responses"].as_array().unwrap())
    {
        let expected: Vec<(String, f64, f64)> = a["outputs"]
            .as_array()
            .unwrap()
            .iter()
            .flat_map(|o| {
                o["terms"].as_array().unwrap().iter().map(move |t| {
                    (
                        o["dof"].as_str().unwrap().to_string(),
                        num(&t["frequency_hz"]),
                        num(&t["amplitude"]),
                    )
                })
            })
            .collect();
        let mut got = Vec::new();
        for o in c["outputs"].as_array().unwrap() {
            for t in o["terms"].as_array().unwrap() {
                for key in [
                    "expected_frequency_hz",
                    "identified_frequency_hz",
                    "expected_amplitude",
                    "identified_amplitude",
                    "frequency_rel_error",
                    "amplitude_rel_error",
                ] {
                    assert!(t[key].is_number(), "{key} missing in {t}");
                }
                let (fe, ae) = (
                    num(&t["frequency_rel_error"]),
                    num(&t["amplitude_rel_error"]),
                );
                assert!(fe < 1e-5 && ae < 1e-5, "{t}");
                if t["kind"] == "primary" {
                    primaries += 1;
                    assert!(fe < 1e-6, "{t}");
                }
                got.push((
                    o["dof"].as_str().unwrap().to_string(),
                    num(&t["expected_frequency_hz"]),
                    num(&t["expected_amplitude"]),
                ));
            }
        }
        got.sort_by(|a, b| a.partial_cmp(b).unwrap());
        let mut expected = expected;
        expected.sort_by(|a, b| a.partial_cmp(b).unwrap());
        assert_eq!(got, expected);
    }
    assert_eq!(primaries, 10);
}

#[test]
fn the_exact_integrator_reaches_round_off_and_text_output_says_pass() {
    let v = json(&["verify", "-q", "--json", "--integrator", "exact"]);
    assert_eq!(v["integrator"], "exact");
    for t in v["cases"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|c| c["outputs"].as_array().unwrap())
        .flat_map(|o| o["terms"].as_array().unwrap())
    {
        assert!(
            num(&t["frequency_rel_error"]) < 1e-9 && num(&t["amplitude_rel_error"]) < 1e-9,
            "{t}"
        );
    }
    let (code, stdout, _) = run(&["verify", "-q", "--integrator", "exact", "--input", "fz"]);
    assert_eq!(code, 0);
    assert!(
        stdout.contains("1 of 1 checked oscillations pass"),
        "{stdout}"
    );
    assert!(stdout.contains("fz     z        primary"), "{stdout}");
}

#[test]
fn the_convergence_study_shows_fourth_order() {
    let v = json(&["verify", "-q", "--convergence", "--json"]);
    let order = num(&v["observed_order"]);
    assert!((3.5..=4.5).contains(&order), "{order}");
    let rows = v["convergence"].as_array().unwrap();
    let spp: Vec<f64> = rows
        .iter()
        .filter(|r| r["integrator"] == "rk4")
        .map(|r| num(&r["steps_per_period"]))
        .collect();
    assert_eq!(spp, [10.0, 20.0, 40.0, 80.0, 160.0]);
    for r in rows {
        assert!(
            r["max_amplitude_rel_error"].is_number() && r["max_frequency_rel_error"].is_number()
        );
    }
    let exact = rows.iter().find(|r| r["integrator"] == "exact").unwrap();
    assert!(num(&exact["max_amplitude_rel_error"]) < 1e-9);
    assert_eq!(v["pass"], true);
}

const GROUND_TEST: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../examples/athena_ground_test.toml"
);
const MODAL_DAMPING: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../examples/athena_modal_damping.toml"
);

#[test]
fn a_damped_model_is_checked_against_analyze_s_decaying_terms_with_decay_rates() {
    for model in [GROUND_TEST, MODAL_DAMPING] {
        let v = json(&["verify", "-q", "--json", model]);
        assert_eq!(v["damped"], true);
        assert_eq!(v["pass"], true);
        assert_eq!(num(&v["thresholds"]["decay_rate_rel"]), 1e-4);
        let analyze = json(&["analyze", "-q", "--json", model]);
        let mut oscillations = 0;
        for (c, a) in v["cases"]
            .as_array()
            .unwrap()
            .iter()
            .zip(analyze["impulse_responses"].as_array().unwrap())
        {
            for o in c["outputs"].as_array().unwrap() {
                let analytic = a["outputs"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .find(|x| x["dof"] == o["dof"])
                    .unwrap()["terms"]
                    .as_array()
                    .unwrap();
                for t in o["terms"].as_array().unwrap() {
                    // The expected term is analyze's decaying sine, frequency, A, B and σ.
                    let f = num(&t["expected_frequency_hz"]);
                    let x = analytic
                        .iter()
                        .find(|x| num(&x["frequency_hz"]) == f)
                        .unwrap_or_else(|| panic!("{t} not in {analytic:?}"));
                    assert_eq!(num(&t["expected_amplitude"]), num(&x["amplitude"]));
                    // (analyze leaves out a zero `cos_amplitude`: classical damping)
                    let b = x.get("cos_amplitude").map_or(0.0, num);
                    assert_eq!(num(&t["expected_cos_amplitude"]), b);
                    let sigma = num(&t["expected_decay_rate_per_s"]);
                    assert_eq!(sigma, num(&x["decay_rate"]));
                    // ... and the identified decay rate is within issue 6's 1e-4 of it.
                    let found = num(&t["identified_decay_rate_per_s"]);
                    let error = num(&t["decay_rate_rel_error"]);
                    assert!(((found - sigma) / sigma).abs() < 1e-4, "{t}");
                    assert!((error - ((found - sigma) / sigma).abs()).abs() < 1e-12 * error);
                    assert!(num(&t["decay_rate_std_per_s"]) >= 0.0);
                    assert!(num(&t["amplitude_rel_error"]) < 1e-5, "{t}");
                    oscillations += 1;
                }
            }
        }
        assert_eq!(oscillations, 18);
        let (code, stdout, _) = run(&["verify", "-q", "--input", "fz", model]);
        assert_eq!(code, 0);
        assert!(stdout.contains("tolerances: amplitude 1e-5, frequency 1e-5, decay rate 1e-4"));
        assert!(
            stdout.contains("expected 1/s    found 1/s decay err"),
            "{stdout}"
        );
        assert!(stdout.contains(", decay rate "), "{stdout}");
    }
    // The undamped report has no decay columns or keys.
    let (_, stdout, _) = run(&["verify", "-q", "--input", "fz"]);
    assert!(!stdout.contains("decay"), "{stdout}");
    let v = json(&["verify", "-q", "--json", "--input", "fz"]);
    assert!(v["thresholds"].get("decay_rate_rel").is_none());
    let t = &v["cases"][0]["outputs"][0]["terms"][0];
    for key in [
        "decay_rate_rel_error",
        "expected_cos_amplitude",
        "decay_rate_std_per_s",
    ] {
        assert!(t.get(key).is_none(), "{key} in {t}");
    }
}

#[test]
fn the_decay_rate_tolerance_can_fail_a_damped_model() {
    // RK4's decay-rate error at 100 steps per period is 3e-7 on the 400 Hz modes.
    let (code, stdout, stderr) = run(&[
        "verify",
        "-q",
        "--input",
        "fx",
        "--decay-rate-tolerance",
        "1e-8",
        MODAL_DAMPING,
    ]);
    assert_eq!(code, 1);
    assert!(stdout.contains("FAIL"), "{stdout}");
    assert!(stderr.starts_with("error: verification failed"), "{stderr}");
    assert_fails(
        &["verify", "--decay-rate-tolerance", "0", MODAL_DAMPING],
        &["--decay-rate-tolerance", "must be a positive"],
    );
}

#[test]
fn a_closed_stdout_pipe_ends_verify_and_analyze_quietly() {
    // As `hexaflex verify | head -1` with the reader gone before anything is written: the
    // command still exits 0, with no panic and no error.
    for args in [
        &["verify", "-q"][..],
        &["verify", "-q", "--json"],
        &["analyze", "-q"],
        &["analyze", "-q", "--json"],
    ] {
        let mut child = std::process::Command::new(assert_cmd::cargo::cargo_bin("hexaflex"))
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        let stderr = String::from_utf8(out.stderr).unwrap();
        assert!(stderr.is_empty(), "{args:?}: {stderr}");
        assert_eq!(out.status.code(), Some(0), "{args:?}");
    }
}

#[test]
fn csv_files_hold_each_case_s_time_series() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("series");
    let (code, _, stderr) = run(&[
        "verify",
        "-q",
        "--integrator",
        "exact",
        "--csv",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    for input in ["fx", "fy", "fz", "tx", "ty", "tz"] {
        let text = std::fs::read_to_string(out.join(format!("verify_{input}.csv"))).unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some("time_s,x,y,z,rx,ry,rz"));
        assert_eq!(lines.count(), 6648);
    }
    // fz excites the 351.67 Hz heave mode alone: z(t) = 0.01 / (10 ω) sin(ω t), ω² = K33 / m.
    let text = std::fs::read_to_string(out.join("verify_fz.csv")).unwrap();
    let omega = (4.8822e7_f64 / 10.0).sqrt();
    for line in text.lines().skip(1).step_by(997) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let expected = 0.01 / (10.0 * omega) * (omega * v[0]).sin();
        assert!(
            (v[3] - expected).abs() < 1e-3 * 0.01 / (10.0 * omega),
            "{line}"
        );
    }
}

#[test]
fn a_failed_verification_prints_the_report_and_exits_1() {
    // Newmark's period error at 100 steps per period (3.3e-4) is above the 1e-5 tolerance.
    let (code, stdout, stderr) = run(&["verify", "-q", "--integrator", "newmark", "--input", "fz"]);
    assert_eq!(code, 1);
    assert!(stdout.contains("FAIL"), "{stdout}");
    assert!(
        stderr.starts_with("error: verification failed: 1 of 1"),
        "{stderr}"
    );
    // ... and passes with a tolerance that admits it.
    let (code, _, _) = run(&[
        "verify",
        "-q",
        "--integrator",
        "newmark",
        "--input",
        "fz",
        "--frequency-tolerance",
        "1e-3",
    ]);
    assert_eq!(code, 0);
}

#[test]
fn a_wrench_history_is_integrated_and_compared_with_the_exact_method() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("load.csv");
    std::fs::write(
        &path,
        "time,fx,fy,fz,tx,ty,tz\n0,0,0,0,0,0,0\n0.001,10,0,0,0,0,0\n0.002,0,0,0,0,0,0\n",
    )
    .unwrap();
    let v = json(&[
        "verify",
        "-q",
        "--json",
        "--history",
        path.to_str().unwrap(),
    ]);
    let outputs = v["outputs"].as_array().unwrap();
    let x = outputs.iter().find(|o| o["dof"] == "x").unwrap();
    assert!(num(&x["peak"]) > 1e-7);
    assert!(num(&x["relative_difference"]) < 1e-4, "{x}");
}

/// Asserts a clean failure: non-zero exit, nothing on stdout, one error line with every needle.
fn assert_fails(args: &[&str], needles: &[&str]) {
    let (code, stdout, stderr) = run(args);
    assert_ne!(code, 0, "{args:?}: {stderr}");
    assert!(stdout.is_empty(), "{args:?}: {stdout}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let errors: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(errors.len(), 1, "{stderr}");
    for n in needles {
        assert!(errors[0].contains(n), "`{n}` not in `{}`", errors[0]);
    }
}

#[test]
fn bad_options_fail_cleanly() {
    assert_fails(&["verify", "--dt", "0"], &["--dt", "must be a positive"]);
    assert_fails(
        &["verify", "--dt", "-1e-5"],
        &["--dt", "must be a positive"],
    );
    assert_fails(
        &["verify", "--duration", "0"],
        &["--duration", "must be a positive"],
    );
    assert_fails(
        &["verify", "--duration", "-2"],
        &["--duration", "must be a positive"],
    );
    assert_fails(
        &["verify", "--steps-per-period", "0"],
        &["--steps-per-period", "must be a positive"],
    );
    assert_fails(
        &["verify", "--impulse", "0"],
        &["--impulse", "must be a positive"],
    );
    assert_fails(
        &["verify", "-q", "--dt", "1e-12"],
        &[
            "--dt 1e-12",
            "exceed the limit of 4000000",
            "shorten --duration or use a larger step",
        ],
    );
    assert_fails(
        &["verify", "-q", "--dt", "2e-3"],
        &[
            "rk4 step 2.0000e-3 s is unstable",
            "399.7358 Hz",
            "use a step below 1.1261e-3 s",
        ],
    );
    assert_fails(
        &["verify", "-q", "--input", "fw"],
        &["--input", "unknown input `fw`", "fx, fy"],
    );
    assert_fails(
        &["verify", "--integrator", "euler"],
        &["unknown integrator `euler`"],
    );
}

#[test]
fn a_malformed_history_names_the_line_and_column_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.csv");
    let out = dir.path().join("out");
    std::fs::write(
        &path,
        "time,fx,fy,fz,tx,ty,tz\n0,0,0,0,0,0,0\n0.1,1,2,oops,0,0,0\n",
    )
    .unwrap();
    let p = path.to_str().unwrap();
    assert_fails(
        &[
            "verify",
            "-q",
            "--history",
            p,
            "--csv",
            out.to_str().unwrap(),
        ],
        &["bad.csv", "line 3, column 4 (fz)", "`oops` is not a number"],
    );
    assert!(!out.exists());
    let missing = dir.path().join("missing.csv");
    assert_fails(
        &["verify", "-q", "--history", missing.to_str().unwrap()],
        &["cannot read history file"],
    );
    // An unstable step fails before any file is written.
    assert_fails(
        &[
            "verify",
            "-q",
            "--dt",
            "2e-3",
            "--csv",
            out.to_str().unwrap(),
        ],
        &["unstable"],
    );
    assert!(!out.exists());
}

#[test]
fn readme_shows_the_current_verify_output() {
    let readme = include_str!("../../../../README.md");
    let marker = "<!-- verify-output:start -->\n```text\n";
    let start = readme.find(marker).expect("start marker") + marker.len();
    let end = readme
        .find("```\n<!-- verify-output:end -->")
        .expect("end marker");
    let (code, stdout, stderr) = run(&["verify"]);
    assert_eq!(code, 0);
    assert_eq!(
        readme[start..end].trim_end(),
        format!("{stderr}{stdout}").trim_end(),
        "regenerate the README block from `hexaflex verify`"
    );
}
