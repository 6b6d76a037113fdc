//! `hexaflex montecarlo`, `sweep` and `sensitivity`: their JSON and file contracts, and clean
//! failures on bad input.

use crate::common;

use std::path::Path;

use common::{assert_fails, json, run};

const ATHENA: &str = include_str!("../../../../examples/athena.toml");

#[test]
fn montecarlo_json_has_the_documented_shape_and_does_not_depend_on_threads() {
    let args = [
        "montecarlo",
        "--json",
        "-q",
        "--samples",
        "50000",
        "--seed",
        "7",
    ];
    let one = json(&[&args[..], &["--threads", "1"]].concat());
    let two = json(&[&args[..], &["--threads", "2"]].concat());
    for key in [
        "samples",
        "failed_samples",
        "seed",
        "threads",
        "frequencies",
        "worst",
    ] {
        assert!(one.get(key).is_some(), "no `{key}`");
    }
    assert_eq!(one["samples"], 50000);
    assert_eq!(one["seed"], 7);
    assert_eq!(one["threads"], 1);
    assert_eq!(two["threads"], 2);
    assert_eq!(one["frequencies"], two["frequencies"]);
    assert_eq!(one["worst"], two["worst"]);
    let f = one["frequencies"].as_array().unwrap();
    assert_eq!(f.len(), 6);
    for (m, mode) in f.iter().enumerate() {
        assert_eq!(mode["mode"], m + 1);
        let mean = mode["mean_hz"].as_f64().unwrap();
        let (lo, hi) = (
            mode["min_hz"].as_f64().unwrap(),
            mode["max_hz"].as_f64().unwrap(),
        );
        assert!(lo < mean && mean < hi);
        let p50 = mode["percentiles"]["p50"].as_f64().unwrap();
        assert!(lo < p50 && p50 < hi);
        assert!(mode["std_hz"].as_f64().unwrap() > 0.0);
    }
    // The paper's frequencies are the centre of the spread.
    assert!((f[0]["mean_hz"].as_f64().unwrap() - 120.28).abs() < 1.0);
    let worst = &one["worst"];
    assert!(worst["frequencies_hz"][0].as_f64().unwrap() <= f[0]["min_hz"].as_f64().unwrap());
    assert!(
        worst["parameters"]["leg_lengths_m"]
            .as_array()
            .unwrap()
            .len()
            == 6
    );
}

/// Reads a `.npy` file written by hexaflex: (rows, columns, values).
fn read_npy(path: &Path) -> (usize, usize, Vec<f64>) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..8], b"\x93NUMPY\x01\x00");
    let header_len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let header = std::str::from_utf8(&bytes[10..10 + header_len]).unwrap();
    assert!(header.contains("'descr': '<f8'") && header.contains("'fortran_order': False"));
    assert_eq!((10 + header_len) % 64, 0);
    let shape = header.split("'shape': (").nth(1).unwrap();
    let dims: Vec<usize> = shape
        .split(')')
        .next()
        .unwrap()
        .split(',')
        .filter_map(|s| s.trim().parse().ok())
        .collect();
    let values: Vec<f64> = bytes[10 + header_len..]
        .chunks(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect();
    assert_eq!(values.len(), dims[0] * dims[1]);
    (dims[0], dims[1], values)
}

#[test]
fn every_sample_goes_to_npy_and_csv_consistently_with_the_statistics() {
    let dir = tempfile::tempdir().unwrap();
    let npy = dir.path().join("samples.npy");
    let csv = dir.path().join("samples.csv");
    let base = [
        "montecarlo",
        "--json",
        "-q",
        "--samples",
        "3000",
        "--mass-rel",
        "0.5",
    ];
    let stats = json(&[&base[..], &["--samples-out", npy.to_str().unwrap()]].concat());
    json(&[&base[..], &["--samples-out", csv.to_str().unwrap()]].concat());
    let (rows, cols, v) = read_npy(&npy);
    assert_eq!((rows, cols), (3000, 66));
    let failed = (0..rows).filter(|r| v[r * cols + 1] != 0.0).count();
    assert_eq!(failed as u64, stats["failed_samples"].as_u64().unwrap());
    assert!(failed > 0, "σ = 50% on the mass makes some masses negative");
    let f1: Vec<f64> = (0..rows)
        .filter(|r| v[r * cols + 1] == 0.0)
        .map(|r| v[r * cols + 2])
        .collect();
    let mean = f1.iter().sum::<f64>() / f1.len() as f64;
    let reported = stats["frequencies"][0]["mean_hz"].as_f64().unwrap();
    assert!(
        (mean / reported - 1.0).abs() < 1e-12,
        "{mean} vs {reported}"
    );
    // Failed rows: a non-positive mass (column 56) and NaN frequencies.
    let r = (0..rows).find(|r| v[r * cols + 1] == 3.0).unwrap();
    assert!(v[r * cols + 56] <= 0.0 && v[r * cols + 2].is_nan());
    // The CSV holds the same numbers.
    let text = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 3001);
    assert_eq!(lines[0].split(',').count(), 66);
    let row5: Vec<f64> = lines[6].split(',').map(|s| s.parse().unwrap()).collect();
    for (c, x) in row5.iter().enumerate() {
        let y = v[5 * cols + c];
        assert!(
            x == &y || (x.is_nan() && y.is_nan()),
            "column {c}: {x} vs {y}"
        );
    }
}

#[test]
fn montecarlo_bad_input_fails_cleanly() {
    assert_fails(
        &["montecarlo", "--samples", "0"],
        &["--samples", "positive"],
    );
    assert_fails(
        &["montecarlo", "--samples", "-5"],
        &["--samples", "positive"],
    );
    assert_fails(&["montecarlo", "--samples", "many"], &["--samples"]);
    assert_fails(&["montecarlo", "--threads", "0"], &["--threads"]);
    assert_fails(&["montecarlo", "--mass-rel", "-0.1"], &["--mass-rel"]);
    assert_fails(
        &["montecarlo", "--percentiles", "5,120"],
        &["--percentiles"],
    );
    assert_fails(
        &["montecarlo", "--distribution", "cauchy"],
        &["--distribution"],
    );
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("out.txt");
    assert_fails(
        &[
            "montecarlo",
            "--samples",
            "10",
            "--samples-out",
            bad.to_str().unwrap(),
        ],
        &[".csv or .npy"],
    );
    assert!(
        std::fs::read_dir(dir.path()).unwrap().next().is_none(),
        "nothing written"
    );
    // A negative tolerance in the model file names its key and line.
    let model = dir.path().join("model.toml");
    std::fs::write(
        &model,
        ATHENA.replace("mass_rel = 0.01", "mass_rel = -0.01"),
    )
    .unwrap();
    let line = ATHENA
        .lines()
        .position(|l| l.starts_with("mass_rel"))
        .unwrap()
        + 1;
    assert_fails(
        &["montecarlo", model.to_str().unwrap()],
        &[
            "tolerances.mass_rel",
            "must not be negative",
            &format!("line {line}:"),
        ],
    );
    std::fs::write(
        &model,
        ATHENA.replace("distribution = \"normal\"", "distribution = \"cauchy\""),
    )
    .unwrap();
    assert_fails(
        &["montecarlo", model.to_str().unwrap()],
        &["tolerances.distribution"],
    );
}

#[test]
fn sweeps_give_csv_and_json_grids_and_report_invalid_points() {
    let (code, csv, stderr) = run(&[
        "sweep",
        "-q",
        "--param",
        "geometry.leg_length=0.2:0.7:3",
        "--param",
        "platform.mass=5:15:2",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 1 + 6);
    assert!(lines[0].starts_with("geometry.leg_length,platform.mass,status,f1_hz"));
    // Row-major: the first axis outer.
    assert!(lines[1].starts_with("0.2,5,") && lines[2].starts_with("0.2,15,"));
    assert!(lines[1].contains("too short"), "{}", lines[1]);
    assert!(lines[5].starts_with("0.7,5,ok,"));
    let v = json(&[
        "sweep",
        "-q",
        "--json",
        "--param",
        "geometry.base_angle_deg=20:30:6",
    ]);
    let points = v["points"].as_array().unwrap();
    assert_eq!(points.len(), 6);
    // 26 deg is the paper's case.
    let paper = &points[3];
    assert_eq!(paper["values"][0], 26.0);
    let f1 = paper["result"]["frequencies_hz"][0].as_f64().unwrap();
    assert!((f1 - 120.2847).abs() < 1e-3, "{f1}");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep.csv");
    let (code, stdout, _) = run(&[
        "sweep",
        "-q",
        "--param",
        "platform.mass=5:15:11",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0);
    assert!(stdout.is_empty());
    assert_eq!(std::fs::read_to_string(&out).unwrap().lines().count(), 12);
}

#[test]
fn sweep_bad_input_fails_cleanly() {
    assert_fails(
        &["sweep", "--param", "geometry.height=1:2:3"],
        &[
            "unknown parameter `geometry.height`",
            "geometry.base_angle_deg",
            "platform.inertia[0-2][0-2]",
        ],
    );
    assert_fails(
        &["sweep", "--param", "platform.mass=1:2"],
        &["start:stop:count"],
    );
    assert_fails(&["sweep", "--param", "platform.mass=1:2:0"], &["count"]);
    assert_fails(&["sweep", "--param", "platform.mass=1:2:-3"], &["count"]);
    assert_fails(
        &[
            "sweep",
            "--param",
            "platform.mass=1:2:3",
            "--param",
            "platform.mass=1:2:3",
        ],
        &["twice"],
    );
    assert_fails(&["sweep"], &["required arguments"]);
}

#[test]
fn sensitivities_print_and_check_against_finite_differences() {
    let v = json(&["sensitivity", "-q", "--json", "--check"]);
    let params = v["parameters"].as_array().unwrap();
    assert_eq!(params.len(), 19);
    let deviations = v["finite_difference_relative_deviation"]
        .as_array()
        .unwrap();
    assert!(
        deviations.iter().all(|d| d.as_f64().unwrap() < 1e-6),
        "{deviations:?}"
    );
    // f ∝ sqrt(E A): normalised sensitivity 1/2 for every mode.
    let e = params
        .iter()
        .find(|p| p["key"] == "legs.youngs_modulus")
        .unwrap();
    for n in e["normalised"].as_array().unwrap() {
        assert!((n.as_f64().unwrap() - 0.5).abs() < 1e-9);
    }
    let (code, text, _) = run(&["sensitivity", "-q"]);
    assert_eq!(code, 0);
    assert!(text.contains("(p / f) df/dp") && text.contains("geometry.base_angle_deg"));
}

#[test]
fn montecarlo_on_a_free_base_samples_the_whole_models_flexible_modes() {
    // The spacecraft (free base, two solar arrays): analyze's frequencies are the whole
    // model's flexible modes; Monte Carlo's nominal is them, with one statistic, one CSV
    // column and one shape per mode, the shapes over the whole model's DOFs.
    let model = common::example("spacecraft.toml");
    let model = model.to_str().unwrap();
    let analyze = json(&["analyze", "--json", "-q", model]);
    let want: Vec<f64> = analyze["frequencies_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let n = want.len();
    assert!(n > 6, "{n} flexible modes");
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("samples.csv");
    let out = json(&[
        "montecarlo",
        "--json",
        "-q",
        "--samples",
        "2000",
        "--leg-stiffness-rel",
        "0.02",
        "--attachment-point-m",
        "1e-4",
        "--samples-out",
        csv.to_str().unwrap(),
        model,
    ]);
    let stats = out["frequencies"].as_array().unwrap();
    assert_eq!(stats.len(), n);
    assert_eq!(out["failed_samples"], 0);
    let nominal = out["nominal_frequencies_hz"].as_array().unwrap();
    assert_eq!(nominal.len(), n);
    for (j, (f, g)) in nominal.iter().zip(&want).enumerate() {
        let f = f.as_f64().unwrap();
        assert!((f / g - 1.0).abs() < 1e-10, "mode {}: {f} vs {g}", j + 1);
        assert!(stats[j]["std_hz"].as_f64().unwrap() > 0.0, "mode {}", j + 1);
    }
    let physics: Vec<&str> = out["physics"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p.as_str().unwrap())
        .collect();
    assert!(physics.contains(&"free base") && physics.contains(&"appendages"));
    assert_eq!(out["path"], "general");
    let worst = &out["worst"];
    assert_eq!(worst["frequencies_hz"].as_array().unwrap().len(), n);
    assert_eq!(worst["dofs"], analyze["dofs"]);
    let shapes = worst["mode_shapes"].as_array().unwrap();
    assert_eq!(shapes.len(), n);
    let dofs = analyze["dofs"].as_array().unwrap().len();
    assert!(shapes.iter().all(|s| s.as_array().unwrap().len() == dofs));
    let text = std::fs::read_to_string(&csv).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let frequencies: Vec<String> = (1..=n).map(|j| format!("f{j}_hz")).collect();
    assert_eq!(header[2..2 + n], frequencies[..]);
    assert_eq!(header[2 + n], "k1_n_per_m");
    assert_eq!(header.len(), 60 + n);
    assert_eq!(text.lines().count(), 2001);
}
