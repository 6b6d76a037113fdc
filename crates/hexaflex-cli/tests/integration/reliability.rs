//! Reliability at the command's edge: every subcommand run with extreme option values exits
//! cleanly (a result, or one error line; never a panic, an abort or a NaN); outputs never
//! replace what is not a regular file; interruptions leave no temporary file; model text never
//! reaches the terminal raw; huge or endless inputs are refused.

use crate::common;

use std::path::Path;
use std::process::Stdio;

use common::{gough66, run};

/// A clean exit: 0 with an output free of NaN and infinities, or 1 or 2 with exactly one
/// error line and nothing on stdout; never a panic or a signal.
fn assert_clean(args: &[&str]) -> (i32, String, String) {
    let (code, stdout, stderr) = run(args);
    let shown = format!("hexaflex {}: exit {code}\nstderr: {stderr}", args.join(" "));
    assert!(matches!(code, 0..=2), "{shown}");
    assert!(!stderr.contains("panicked"), "{shown}");
    // JSON cannot hold NaN (the command's check refuses it before serde_json would write
    // `null`); its strings may name one in a failure's reason. Text is scanned for words.
    if code == 0 {
        if serde_json::from_str::<serde_json::Value>(&stdout).is_ok() {
            return (code, stdout, stderr);
        }
        for bad in ["NaN", "inf"] {
            let found = stdout
                .split(|c: char| !c.is_ascii_alphanumeric())
                .any(|w| w == bad);
            assert!(!found, "`{bad}` in the output of {shown}\n{stdout}");
        }
    } else {
        assert!(stdout.is_empty(), "{shown}\nstdout: {stdout}");
        let errors = stderr.lines().filter(|l| l.starts_with("error:")).count();
        assert_eq!(errors, 1, "{shown}");
    }
    (code, stdout, stderr)
}

/// Exits with an error whose line contains every needle.
fn assert_refused(args: &[&str], needles: &[&str]) {
    let (code, _, stderr) = assert_clean(args);
    assert_ne!(code, 0, "hexaflex {} succeeded", args.join(" "));
    for n in needles {
        assert!(stderr.contains(n), "`{n}` not in {stderr}");
    }
}

#[test]
fn every_subcommand_survives_extreme_option_values() {
    let huge = "18446744073709551615";
    let cases: &[&[&str]] = &[
        &["analyze", "--impulse", "1e308", "--json"],
        &["analyze", "--impulse", "5e-324", "--json"],
        &["analyze", "--impulse", "-1"],
        &["analyze", "--impulse", "nan"],
        &["montecarlo", "-q", "--samples", huge],
        &[
            "montecarlo",
            "-q",
            "--samples",
            "1e9",
            "--max-minutes",
            "0.001",
        ],
        &["montecarlo", "-q", "--samples", "0"],
        &["montecarlo", "-q", "--seed", "-1"],
        &[
            "montecarlo",
            "-q",
            "--seed",
            huge,
            "--samples",
            "64",
            "--json",
        ],
        &["montecarlo", "-q", "--threads", "0"],
        &["montecarlo", "-q", "--threads", huge],
        &["montecarlo", "-q", "--percentiles", "101"],
        &[
            "montecarlo",
            "-q",
            "--samples",
            "64",
            "--leg-stiffness-rel",
            "1e308",
            "--json",
        ],
        &[
            "montecarlo",
            "-q",
            "--samples",
            "64",
            "--mass-rel",
            "1e300",
            "--json",
        ],
        &[
            "montecarlo",
            "-q",
            "--samples",
            "64",
            "--center-of-mass-m",
            "1e200",
            "--json",
        ],
        &["montecarlo", "-q", "--leg-length-m", "-1"],
        &[
            "sweep",
            "-q",
            "--param",
            "platform.mass_kg=1e-300:1e300:3",
            "--json",
        ],
        &[
            "sweep",
            "-q",
            "--param",
            "platform.mass_kg=1:2:1000000000000",
        ],
        &["sweep", "-q", "--param", "platform.mass_kg=1:2:-1"],
        &["sensitivity", "-q", "--json"],
        &["bode", "-q", "--points", huge],
        &["bode", "-q", "--points", "0"],
        &["bode", "-q", "--from-hz", "-1"],
        &["bode", "-q", "--to-hz", "1e308", "--points", "10", "--json"],
        &["bode", "-q", "--damping-ratio", "-1"],
        &["pose", "-q", "--translation", "1e308,0,0"],
        &["pose", "-q", "--translation", "nan,0,0"],
        &["pose", "-q", "--rotation-deg", "1e300,0,0"],
        &["pose", "-q", "--translation", "-0.001,0,0", "--json"],
        &[
            "forward",
            "-q",
            "--leg-lengths",
            "1e308,1e308,1e308,1e308,1e308,1e308",
        ],
        &["forward", "-q", "--leg-lengths", "0,0,0,0,0,0"],
        &["forward", "-q", "--leg-lengths", "-1,-1,-1,-1,-1,-1"],
        &[
            "forward",
            "-q",
            "--leg-lengths",
            "1,1,1,1,1,1",
            "--max-iterations",
            "0",
        ],
        &[
            "forward",
            "-q",
            "--leg-lengths",
            "1,1,1,1,1,1",
            "--max-iterations",
            "-1",
        ],
        &[
            "workspace",
            "-q",
            "--x",
            "-1:1:100000000",
            "--y",
            "-1:1:100000000",
        ],
        &["workspace", "-q", "--x", "-1e300:1e300:3"],
        &["workspace", "-q", "--mode", "0"],
        &["workspace", "-q", "--mode", "7"],
        &["workspace", "-q", "--mode", "-1"],
        &["spacecraft", "-q", "--json"],
        &["export", "-q", "--base-point", "1e308,0,0", "--two-port"],
        &["check", "-q", "--json"],
        &["verify", "-q", "--duration", "-1"],
        &["verify", "-q", "--dt", "-1"],
        &["verify", "-q", "--dt", "1e-300"],
        &["verify", "-q", "--duration", "1e300"],
        &["verify", "-q", "--impulse", "1e308"],
        &["verify", "-q", "--steps-per-period", "1e300"],
        &["validate", "-q", "--duration", "-1"],
        &["validate", "-q", "--dt", "1e-300"],
        &["validate", "-q", "--tolerance", "0"],
        &[
            "plot",
            "geometry",
            "-q",
            "--mode",
            "0",
            "--out",
            "/tmp/never.svg",
        ],
        &[
            "plot",
            "geometry",
            "-q",
            "--mode",
            "99",
            "--out",
            "/tmp/never.svg",
        ],
    ];
    for args in cases {
        assert_clean(args);
    }
}

#[test]
fn negative_values_are_values_and_the_message_says_what_is_wrong() {
    assert_refused(
        &["montecarlo", "--seed", "-1"],
        &["--seed", "must not be negative"],
    );
    assert_refused(&["verify", "--duration", "-1"], &["--duration", "positive"]);
    assert_refused(
        &["workspace", "--mode", "-2"],
        &["--mode", "must not be negative"],
    );
}

#[test]
fn sizes_beyond_the_memory_are_refused_with_the_estimate() {
    // Beyond 2^24 samples the run streams (its memory bounded): what refuses it is the time
    // estimate (or, on a machine without 0.8 GB to spare, the table's memory).
    let (code, _, stderr) = assert_clean(&["montecarlo", "--samples", "18446744073709551615"]);
    assert_ne!(code, 0);
    assert!(
        stderr.contains("--samples 18446744073709551615"),
        "{stderr}"
    );
    assert!(
        stderr.contains("more than --max-minutes 10") || stderr.contains("of memory"),
        "{stderr}"
    );
    assert_refused(
        &["montecarlo", "--samples", "3e7", "--max-minutes", "0.001"],
        &["--samples 30000000", "three passes", "--max-minutes"],
    );
    assert_refused(&["bode", "--points", "1e12"], &["--points"]);
    assert_refused(
        &["bode", "--points", "1000000000000"],
        &["--points 1000000000000", "needs about"],
    );
}

#[test]
fn outputs_never_replace_special_files_or_what_the_user_had() {
    let dir = tempfile::tempdir().unwrap();
    // A FIFO is refused, not replaced by a regular file.
    let fifo = dir.path().join("pipe.json");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if made.is_ok_and(|s| s.success()) {
        assert_refused(
            &["export", "-q", "--out", fifo.to_str().unwrap()],
            &["FIFO", "not a regular file"],
        );
        let kind = std::fs::symlink_metadata(&fifo).unwrap().file_type();
        assert!(!kind.is_file());
    }
    // A character device (as root, --out /dev/null once replaced the system's /dev/null).
    assert_refused(
        &["export", "-q", "--out", "/dev/null"],
        &["/dev/null", "character device"],
    );
    assert!(!std::fs::metadata("/dev/null").unwrap().is_file());
    // A link to the terminal or to stdout.
    let link = dir.path().join("out.json");
    std::os::unix::fs::symlink("/proc/self/fd/1", &link).unwrap();
    assert_refused(
        &["export", "-q", "--out", link.to_str().unwrap()],
        &["symbolic link"],
    );
    assert!(std::fs::symlink_metadata(&link).unwrap().is_symlink());
    // Nothing temporary is left.
    let left: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(".hexaflex"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn endless_and_huge_inputs_are_refused() {
    assert_refused(&["analyze", "/dev/zero"], &["/dev/zero", "MiB limit"]);
    assert_refused(&["analyze", "/dev/urandom"], &["/dev/urandom", "MiB limit"]);
    let dir = tempfile::tempdir().unwrap();
    assert_refused(
        &["analyze", dir.path().to_str().unwrap()],
        &["is a directory"],
    );
    let bytes = dir.path().join("binary.toml");
    std::fs::write(&bytes, b"name = \"\xff\xfe\"\n").unwrap();
    assert_refused(&["analyze", bytes.to_str().unwrap()], &["not UTF-8"]);
}

#[test]
fn model_text_reaches_the_terminal_escaped() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(gough66()).unwrap();
    let name_line = text
        .lines()
        .find(|l| l.trim_start().starts_with("name"))
        .unwrap();
    let evil = text.replacen(
        name_line,
        "name = \"bench \\u001b]0;owned\\u0007\\u001b[2J\\u009b31m\\u202eevil\"",
        1,
    );
    let path = dir.path().join("evil.toml");
    std::fs::write(&path, evil).unwrap();
    for args in [
        vec!["analyze", "-q", path.to_str().unwrap()],
        vec!["analyze", "-q", "--json", path.to_str().unwrap()],
        vec!["check", "-q", path.to_str().unwrap()],
    ] {
        let (_, stdout, stderr) = run(&args);
        for (what, out) in [("stdout", &stdout), ("stderr", &stderr)] {
            let raw = out
                .chars()
                .find(|&c| (c.is_control() && c != '\n' && c != '\t') || c == '\u{202e}');
            assert!(raw.is_none(), "{what} of {args:?} has {raw:?}: {out:?}");
        }
        if args.contains(&"--json") {
            // Still JSON, and the name reads back as written.
            let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
            let name = v["name"]
                .as_str()
                .or(v["model"].as_str())
                .unwrap_or_default();
            assert!(name.contains('\u{1b}') && name.contains('\u{202e}'), "{v}");
        } else {
            assert!(stdout.contains("\\u001b"), "{stdout}");
        }
    }
}

/// Sends `signal` to a `montecarlo --samples-out` run once its temporary file exists; the run
/// must exit with `expected`, say so in one line, and leave nothing behind.
fn interrupted(signal: &str, expected: i32) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("samples.csv");
    let child = std::process::Command::new(assert_cmd::cargo::cargo_bin("hexaflex"))
        .args([
            "montecarlo",
            "-q",
            "--max-minutes",
            "1000",
            "--samples",
            "20000000",
        ])
        .arg("--samples-out")
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let temporary = |d: &Path| {
        std::fs::read_dir(d)
            .unwrap()
            .flatten()
            .any(|e| e.file_name().to_string_lossy().starts_with(".hexaflex-"))
    };
    let started = std::time::Instant::now();
    while !temporary(dir.path()) {
        assert!(
            started.elapsed().as_secs() < 60,
            "no temporary file appeared"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    std::thread::sleep(std::time::Duration::from_millis(300));
    let killed = std::process::Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr).to_string();
    assert_eq!(output.status.code(), Some(expected), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.contains("interrupted"), "{stderr}");
    let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn sigint_and_sigterm_remove_the_temporary_files() {
    interrupted("-INT", 130);
    interrupted("-TERM", 143);
}

#[test]
fn a_report_never_deletes_what_it_did_not_write() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("mine");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("thesis.tex"), b"years of work").unwrap();
    assert_refused(
        &["report", "-q", "--out", out.to_str().unwrap()],
        &["not empty", "--force"],
    );
    let (code, _, stderr) = run(&["report", "-q", "--force", "--out", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{stderr}");
    assert_eq!(
        std::fs::read(out.join("thesis.tex")).unwrap(),
        b"years of work"
    );
    assert!(out.join("index.html").is_file() && out.join("figures/geometry.svg").is_file());
}

/// The six frequencies `analyze --json` gives for `text`.
fn frequencies_of(text: &str) -> Vec<f64> {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.toml");
    std::fs::write(&path, text).unwrap();
    let (code, stdout, stderr) = run(&["analyze", "-q", "--json", path.to_str().unwrap()]);
    assert_eq!(code, 0, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    v["frequencies_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_f64().unwrap())
        .collect()
}

#[test]
fn extreme_but_valid_models_give_their_frequencies() {
    let text = std::fs::read_to_string(gough66()).unwrap();
    let nominal = frequencies_of(&text);
    let close = |a: &[f64], b: &[f64], rel: f64| {
        a.iter()
            .zip(b)
            .all(|(x, y)| (x - y).abs() <= rel * x.abs().max(y.abs()))
    };
    // A platform a billion times lighter or heavier (mass and inertia): f scales as 1/√c.
    let inertia = "inertia = [[0.9, 0, 0], [0, 0.9, 0], [0, 0, 1.2]]";
    assert!(text.contains(inertia) && text.contains("mass = 25.0 "));
    for c in [1e-9_f64, 1e9] {
        let scaled = text
            .replace("mass = 25.0 ", &format!("mass = {} ", 25.0 * c))
            .replace(
                inertia,
                &format!(
                    "inertia = [[{}, 0, 0], [0, {}, 0], [0, 0, {}]]",
                    0.9 * c,
                    0.9 * c,
                    1.2 * c
                ),
            );
        let expected: Vec<f64> = nominal.iter().map(|f| f / c.sqrt()).collect();
        let got = frequencies_of(&scaled);
        assert!(close(&got, &expected, 1e-9), "{got:?} {expected:?}");
    }
    // The reference point 1 km away: the same mechanism, the same frequencies (it was refused as
    // a "singular stiffness").
    let far = text.replace("point = [0.0, 0.0, 0.0]", "point = [1000.0, 0.0, 0.0]");
    assert_ne!(far, text);
    let got = frequencies_of(&far);
    assert!(close(&got, &nominal, 1e-6), "{got:?} {nominal:?}");
    // The centre of mass 1 km away spans frequencies beyond what the solution resolves: a
    // refusal that says so, never a 0 Hz mode.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("far.toml");
    std::fs::write(
        &path,
        text.replace(
            "center_of_mass = [0.0, 0.0, 0.06]",
            "center_of_mass = [1000.0, 0.0, 0.06]",
        ),
    )
    .unwrap();
    assert_refused(
        &["analyze", "-q", path.to_str().unwrap()],
        &["span more than can be resolved"],
    );
}
