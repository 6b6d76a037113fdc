//! `hexaflex export --format fmu`, checked with FMPy (`tests/fmu_check.py`): FMPy's validator
//! accepts the FMU, and FMPy's simulations of it, Model Exchange (its CVode integrator) and
//! Co-Simulation, under a step and a short pulse, equal the exact response of the exported
//! state space (SciPy's matrix exponential of the JSON export's `A`, `B`) to 1e-6 of each
//! output's peak; on a damped model (physical states) and an undamped 6-6 hexapod (modal
//! states). The archive's layout is read here with the zip crate.

use crate::common;

use std::io::Read as _;
use std::path::{Path, PathBuf};
use std::process::Command as Process;

use common::{assert_fails, gough66, ok};
use serde_json::Value;

const CHECK: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fmu_check.py");

fn fmpy_available(test: &str) -> bool {
    common::python_imports(test, &["fmpy", "scipy", "numpy"], "fmpy scipy numpy")
}

/// Exports `model` with `names` as an FMU and as JSON into `dir`.
fn export(dir: &Path, model: &Path, names: &[&str], tag: &str) -> (PathBuf, PathBuf) {
    let fmu = dir.join(format!("{tag}.fmu"));
    let json = dir.join(format!("{tag}.json"));
    for (format, out) in [("fmu", &fmu), ("json", &json)] {
        let mut args = vec!["export", "-q", model.to_str().unwrap()];
        args.extend(names);
        if format == "json" && !names.contains(&"--outputs") {
            // The FMU's default outputs: the platform DOFs and their rates.
            args.extend([
                "--outputs",
                "x,y,z,rx,ry,rz,x_dot,y_dot,z_dot,rx_dot,ry_dot,rz_dot",
            ]);
        }
        args.extend(["--format", format, "--out", out.to_str().unwrap()]);
        ok(&args);
    }
    (fmu, json)
}

fn check(fmu: &Path, json: &Path, input: usize) -> Value {
    let out = Process::new("python3")
        .arg(CHECK)
        .arg(fmu)
        .arg(json)
        .arg(input.to_string())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn fmpy_validates_and_simulates_the_fmu_like_the_exact_solution() {
    if !fmpy_available("fmpy_validates_and_simulates_the_fmu...") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let damped = common::example("athena_modal_damping.toml");
    let cases: [(&Path, &[&str], usize, &str); 3] = [
        (
            &damped,
            &["--inputs", "fx,leg2", "--outputs", "x,ry,leg3,z_dot,leg2"],
            1,
            "damped",
        ),
        (&gough66(), &[], 0, "undamped"),
        (&gough66(), &["--inputs", "tz,fy"], 0, "undamped-tz"),
    ];
    for (model, names, input, tag) in cases {
        let (fmu, json) = export(dir.path(), model, names, tag);
        let v = check(&fmu, &json, input);
        assert_eq!(
            v["problems"],
            serde_json::json!([]),
            "{tag}: {}",
            v["problems"]
        );
        for (key, err) in v["errors"].as_object().unwrap() {
            let err = err.as_f64().unwrap();
            eprintln!(
                "{tag}, {key}: {err:.1e} of the peak ({} samples)",
                v["samples"][key]
            );
            assert!(err < 1e-6, "{tag} {key}: {err:e}");
        }
        let exported: Value =
            serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        // Variables carry the export's names and units; a leg output named like an input is
        // renamed.
        let outputs: Vec<String> = exported["outputs"]
            .as_array()
            .unwrap()
            .iter()
            .map(|o| {
                let o = o.as_str().unwrap();
                if exported["inputs"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .any(|i| i == o)
                {
                    format!("{o}_out")
                } else {
                    o.to_string()
                }
            })
            .collect();
        assert_eq!(v["outputs"], serde_json::json!(outputs), "{tag}");
        assert_eq!(v["inputs"], exported["inputs"], "{tag}");
        for (name, unit) in outputs
            .iter()
            .zip(exported["units"]["outputs"].as_array().unwrap())
        {
            assert_eq!(&v["units"][name], unit, "{tag} {name}");
        }
    }
}

#[test]
fn the_archive_holds_the_description_the_binary_and_the_data() {
    let dir = tempfile::tempdir().unwrap();
    let (fmu, _) = export(
        dir.path(),
        &gough66(),
        &["--outputs", "z,leg1_dot"],
        "layout",
    );
    let file = std::fs::File::open(&fmu).unwrap();
    let mut zip = zip::ZipArchive::new(file).unwrap();
    let mut names: Vec<String> = zip.file_names().map(String::from).collect();
    names.sort();
    let binary = names
        .iter()
        .find(|n| n.starts_with("binaries/"))
        .cloned()
        .unwrap();
    assert!(
        binary.ends_with("/hexaflex_fmu.so")
            || binary.ends_with("/hexaflex_fmu.dylib")
            || binary.ends_with("/hexaflex_fmu.dll"),
        "{binary}"
    );
    assert!(
        names.contains(&"modelDescription.xml".to_string()),
        "{names:?}"
    );
    assert!(
        names.contains(&"resources/hexaflex.txt".to_string()),
        "{names:?}"
    );
    let mut xml = String::new();
    zip.by_name("modelDescription.xml")
        .unwrap()
        .read_to_string(&mut xml)
        .unwrap();
    let mut data = String::new();
    zip.by_name("resources/hexaflex.txt")
        .unwrap()
        .read_to_string(&mut data)
        .unwrap();
    let guid = data.lines().nth(1).unwrap().strip_prefix("guid ").unwrap();
    assert!(xml.contains(&format!("guid=\"{guid}\"")));
    assert!(xml.contains(r#"modelIdentifier="hexaflex_fmu""#));
    assert!(xml.contains(r#"name="leg1_dot" valueReference="#));
    let mut so = Vec::new();
    zip.by_name(&binary).unwrap().read_to_end(&mut so).unwrap();
    assert!(so.len() > 10_000, "{} bytes", so.len());
    // The same model gives the same FMU.
    let again = dir.path().join("again.fmu");
    ok(&[
        "export",
        "-q",
        gough66().to_str().unwrap(),
        "--outputs",
        "z,leg1_dot",
        "--format",
        "fmu",
        "--out",
        again.to_str().unwrap(),
    ]);
    let mut zip2 = zip::ZipArchive::new(std::fs::File::open(&again).unwrap()).unwrap();
    let mut data2 = String::new();
    zip2.by_name("resources/hexaflex.txt")
        .unwrap()
        .read_to_string(&mut data2)
        .unwrap();
    assert_eq!(data, data2);
}

#[test]
fn fmu_export_errors_are_one_line_and_leave_no_file() {
    let dir = tempfile::tempdir().unwrap();
    assert_fails(
        &["export", "-q", "--format", "fmu"],
        &["give --out FILE.fmu"],
    );
    let out = dir.path().join("x.fmu");
    assert_fails(
        &[
            "export",
            "-q",
            "--format",
            "fmu",
            "--two-port",
            "--out",
            out.to_str().unwrap(),
        ],
        &["--format fmu exports the state space"],
    );
    assert_fails(
        &[
            "export",
            "-q",
            "--format",
            "fmu",
            "--outputs",
            "x,wobble",
            "--out",
            out.to_str().unwrap(),
        ],
        &["unknown output `wobble`"],
    );
    let damped = common::example("athena_modal_damping.toml");
    assert_fails(
        &[
            "export",
            "-q",
            damped.to_str().unwrap(),
            "--realization",
            "modal",
            "--format",
            "fmu",
            "--out",
            out.to_str().unwrap(),
        ],
        &["modal realisation is for undamped models"],
    );
    let missing = dir.path().join("no").join("x.fmu");
    assert_fails(
        &[
            "export",
            "-q",
            "--format",
            "fmu",
            "--out",
            missing.to_str().unwrap(),
        ],
        &["cannot write"],
    );
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}
