//! `hexaflex export` through the command line: the JSON, `.npy`, Python, MATLAB and CSV forms
//! hold the same model, that model reproduces the frequency response of the second-order
//! system it came from (computed here as `e_outᵀ (K - ω² M + jω C)⁻¹ f_in` from `M`, `C`,
//! `K` and the attachment points), including when python-control rebuilds it from the JSON,
//! the `.npy` files and the generated script; the two-port stiffness against the legs; and bad
//! input as one clear error line.

use crate::common;

use std::path::Path;
use std::process::Command as Process;

use common::{assert_fails, ok};
use hexaflex::Model;
use hexaflex::system::LinearSystem;
use nalgebra::{Complex, DMatrix, DVector};
use serde_json::Value;

const SPACECRAFT_PATH: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../examples/spacecraft.toml"
);

const GOUGH66_PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/gough66.toml");

fn matrix(v: &Value) -> DMatrix<f64> {
    let rows = v.as_array().unwrap();
    let cols = rows.first().map_or(0, |r| r.as_array().unwrap().len());
    DMatrix::from_fn(rows.len(), cols, |i, j| rows[i][j].as_f64().unwrap())
}

fn spacecraft() -> Model {
    let text = std::fs::read_to_string(SPACECRAFT_PATH).unwrap();
    Model::from_toml_str(&text).unwrap().0
}

/// A leg's Jacobian row from the points: `[u; (p - o) × u]`.
fn leg_row(model: &Model, leg: usize) -> [f64; 6] {
    let l = &model.geometry.legs()[leg];
    let u = (l.platform_point_m - l.base_point_m).normalize();
    let m = (l.platform_point_m - model.reference_m).cross(&u);
    [u.x, u.y, u.z, m.x, m.y, m.z]
}

/// The generalised force of an input, from the points (a leg force acts on both bodies).
fn input_vector(model: &Model, n: usize, name: &str) -> DVector<f64> {
    let axes = ["fx", "fy", "fz", "tx", "ty", "tz"];
    let mut f = DVector::zeros(n);
    if let Some(i) = name.strip_prefix("leg") {
        let j = leg_row(model, i.parse::<usize>().unwrap() - 1);
        for k in 0..6 {
            f[k] = j[k];
            if n > 6 {
                f[6 + k] = -j[k];
            }
        }
    } else if let Some(a) = name.strip_prefix("base_") {
        f[6 + axes.iter().position(|x| *x == a).unwrap()] = 1.0;
    } else {
        f[axes.iter().position(|x| *x == name).unwrap()] = 1.0;
    }
    f
}

/// The row that reads an output's displacement from `x` (a leg: its length change).
fn output_vector(model: &Model, sys: &LinearSystem, name: &str) -> DVector<f64> {
    if name.starts_with("leg") {
        return input_vector(model, sys.len(), name);
    }
    let mut e = DVector::zeros(sys.len());
    e[sys.dof_index(name).unwrap()] = 1.0;
    e
}

/// `e_outᵀ (K - ω² M + jω C)⁻¹ f_in` (times jω for a `_dot` output).
fn direct(model: &Model, inputs: &[&str], outputs: &[&str], omega: f64) -> DMatrix<Complex<f64>> {
    let sys = LinearSystem::of_model(model);
    let n = sys.len();
    let z = DMatrix::from_fn(n, n, |i, j| {
        Complex::new(
            sys.stiffness()[(i, j)] - omega * omega * sys.mass()[(i, j)],
            omega * sys.damping()[(i, j)],
        )
    });
    let lu = z.lu();
    DMatrix::from_fn(outputs.len(), inputs.len(), |r, c| {
        let f = input_vector(model, n, inputs[c]).map(|v| Complex::new(v, 0.0));
        let x = lu.solve(&f).unwrap();
        let (stem, factor) = match outputs[r].strip_suffix("_dot") {
            Some(s) => (s, Complex::new(0.0, omega)),
            None => (outputs[r], Complex::new(1.0, 0.0)),
        };
        let e = output_vector(model, &sys, stem);
        factor * (0..n).map(|k| x[k] * e[k]).sum::<Complex<f64>>()
    })
}

/// The worst difference relative to each channel's peak over the sweep; a channel below 1e-12
/// of its column's largest peak (zero by symmetry) is measured against that largest peak.
fn channel_relative_error(a: &[DMatrix<Complex<f64>>], b: &[DMatrix<Complex<f64>>]) -> f64 {
    let (rows, cols) = b[0].shape();
    let mut worst = 0.0_f64;
    for c in 0..cols {
        let peak = |r: usize| b.iter().map(|h| h[(r, c)].norm()).fold(0.0, f64::max);
        let column = (0..rows).map(peak).fold(0.0, f64::max);
        for r in 0..rows {
            let scale = if peak(r) < 1e-12 * column {
                column
            } else {
                peak(r)
            };
            let err = a
                .iter()
                .zip(b)
                .map(|(x, y)| (x[(r, c)] - y[(r, c)]).norm())
                .fold(0.0, f64::max);
            worst = worst.max(err / scale);
        }
    }
    worst
}

const INPUTS: [&str; 4] = ["base_tx", "leg1", "fz", "base_fy"];
const OUTPUTS: [&str; 5] = ["rx", "base_rz", "array_plus_y_q1", "x_dot", "leg2"];

/// 0.3 Hz to 2 kHz, through the array and hexapod resonances (rad/s).
fn omegas() -> Vec<f64> {
    (0..120)
        .map(|k| std::f64::consts::TAU * 0.3 * (2000.0f64 / 0.3).powf(k as f64 / 119.0))
        .collect()
}

fn export_json(dir: &Path) -> (std::path::PathBuf, Value) {
    let path = dir.join("sys.json");
    ok(&[
        "export",
        SPACECRAFT_PATH,
        "--inputs",
        &INPUTS.join(","),
        "--outputs",
        &OUTPUTS.join(","),
        "--out",
        path.to_str().unwrap(),
    ]);
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    (path, v)
}

#[test]
fn the_json_export_reproduces_the_second_order_frequency_response() {
    let dir = tempfile::tempdir().unwrap();
    let (_, v) = export_json(dir.path());
    for key in [
        "A",
        "B",
        "C",
        "D",
        "states",
        "inputs",
        "outputs",
        "units",
        "reference_point",
    ] {
        assert!(v.get(key).is_some(), "{key} missing");
    }
    let model = spacecraft();
    let n = LinearSystem::of_model(&model).len();
    let (a, b, c, d) = (
        matrix(&v["A"]),
        matrix(&v["B"]),
        matrix(&v["C"]),
        matrix(&v["D"]),
    );
    assert_eq!(a.shape(), (2 * n, 2 * n));
    assert_eq!(b.shape(), (2 * n, INPUTS.len()));
    assert_eq!(c.shape(), (OUTPUTS.len(), 2 * n));
    assert_eq!(v["states"][n], "x_dot");
    assert_eq!(v["units"]["outputs"][2], "kg^0.5 m");
    let mut h_ss = Vec::new();
    let mut h_direct = Vec::new();
    for w in omegas() {
        let s = DMatrix::from_fn(2 * n, 2 * n, |i, j| {
            Complex::new(-a[(i, j)], if i == j { w } else { 0.0 })
        });
        let x = s.lu().solve(&b.map(|v| Complex::new(v, 0.0))).unwrap();
        h_ss.push(c.map(|v| Complex::new(v, 0.0)) * x + d.map(|v| Complex::new(v, 0.0)));
        h_direct.push(direct(&model, &INPUTS, &OUTPUTS, w));
    }
    let rel = channel_relative_error(&h_ss, &h_direct);
    eprintln!("JSON export (Rust evaluation) vs second-order model: {rel:e}");
    assert!(rel < 1e-9, "{rel:e}");
}

/// Whether `python3` can import python-control and numpy.
const PYTHON: &str = r#"
import json, sys
import numpy as np
import control

json_path, npy_dir, script_path, omega_path = sys.argv[1:5]
omegas = json.load(open(omega_path))
d = json.load(open(json_path))
from_json = control.StateSpace(np.array(d["A"]), np.array(d["B"]), np.array(d["C"]), np.array(d["D"]))
from_npy = control.StateSpace(*(np.load(f"{npy_dir}/{m}.npy") for m in "ABCD"))
namespace = {}
exec(open(script_path).read(), namespace)
from_script = namespace["system"]()
out = {}
for name, s in [("json", from_json), ("npy", from_npy), ("python", from_script)]:
    h = np.array([s(1j * w, squeeze=False) for w in omegas])
    out[name] = {"re": h.real.tolist(), "im": h.imag.tolist(),
                 "inputs": list(s.input_labels), "outputs": list(s.output_labels)}
print(json.dumps(out))
"#;

#[test]
fn python_control_rebuilds_the_export_and_reproduces_the_frequency_response() {
    if !common::python_imports(
        "python_control_rebuilds_the_export...",
        &["control", "numpy"],
        "control numpy",
    ) {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let (json_path, _) = export_json(dir.path());
    let npy_dir = dir.path().join("npy");
    let script = dir.path().join("sys.py");
    let names = [
        "--inputs",
        &INPUTS.join(","),
        "--outputs",
        &OUTPUTS.join(","),
    ];
    let mut args = vec!["export", SPACECRAFT_PATH];
    args.extend(names);
    for (format, out) in [("npy", &npy_dir), ("python", &script)] {
        let mut a = args.clone();
        a.extend(["--format", format, "--out", out.to_str().unwrap()]);
        ok(&a);
    }
    let omega_path = dir.path().join("omegas.json");
    std::fs::write(&omega_path, serde_json::to_string(&omegas()).unwrap()).unwrap();
    let py = dir.path().join("check.py");
    std::fs::write(&py, PYTHON).unwrap();
    let out = Process::new("python3")
        .arg(&py)
        .args([&json_path, &npy_dir, &script, &omega_path])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "python failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let model = spacecraft();
    let reference: Vec<_> = omegas()
        .iter()
        .map(|&w| direct(&model, &INPUTS, &OUTPUTS, w))
        .collect();
    for loader in ["json", "npy", "python"] {
        let r = &v[loader];
        let h: Vec<DMatrix<Complex<f64>>> = (0..reference.len())
            .map(|k| {
                DMatrix::from_fn(OUTPUTS.len(), INPUTS.len(), |i, j| {
                    Complex::new(
                        r["re"][k][i][j].as_f64().unwrap(),
                        r["im"][k][i][j].as_f64().unwrap(),
                    )
                })
            })
            .collect();
        let rel = channel_relative_error(&h, &reference);
        eprintln!("python-control from {loader} vs second-order model: {rel:e}");
        assert!(rel < 1e-9, "{loader}: {rel:e}");
        if loader == "python" {
            assert_eq!(r["inputs"], serde_json::json!(INPUTS));
            assert_eq!(r["outputs"], serde_json::json!(OUTPUTS));
        }
    }
}

/// The numbers of a MATLAB matrix literal `NAME = [ ... ];` in the script.
fn matlab_matrix(script: &str, name: &str) -> DMatrix<f64> {
    let start = script.find(&format!("\n{name} = [\n")).unwrap() + name.len() + 6;
    let end = start + script[start..].find("];").unwrap();
    let rows: Vec<Vec<f64>> = script[start..end]
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect();
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

#[test]
fn matlab_csv_and_json_hold_the_same_bits() {
    let dir = tempfile::tempdir().unwrap();
    let (_, v) = export_json(dir.path());
    let mut args = vec![
        "export".to_string(),
        SPACECRAFT_PATH.to_string(),
        "--inputs".into(),
        INPUTS.join(","),
        "--outputs".into(),
        OUTPUTS.join(","),
    ];
    let script = {
        let mut a = args.clone();
        a.extend(["--format".into(), "matlab".into()]);
        ok(&a.iter().map(String::as_str).collect::<Vec<_>>())
    };
    assert!(script.contains("sys = ss(A, B, C, D);"));
    assert!(script.contains("sys.InputName = inputs;"));
    for (cell, key) in [
        ("state_units", "states"),
        ("input_units", "inputs"),
        ("output_units", "outputs"),
    ] {
        let units: Vec<String> = v["units"][key]
            .as_array()
            .unwrap()
            .iter()
            .map(|u| format!("'{}'", u.as_str().unwrap()))
            .collect();
        assert!(
            script.contains(&format!("{cell} = {{{}}};", units.join(", "))),
            "{cell}"
        );
    }
    for property in [
        "StateUnit = state_units",
        "InputUnit = input_units",
        "OutputUnit = output_units",
    ] {
        assert!(script.contains(&format!("sys.{property};")), "{property}");
    }
    let csv_dir = dir.path().join("csv");
    args.extend([
        "--format".into(),
        "csv".into(),
        "--out".into(),
        csv_dir.to_str().unwrap().into(),
    ]);
    ok(&args.iter().map(String::as_str).collect::<Vec<_>>());
    for name in ["A", "B", "C"] {
        let from_json = matrix(&v[name]);
        assert_eq!(matlab_matrix(&script, name), from_json, "{name}");
        let csv = std::fs::read_to_string(csv_dir.join(format!("{name}.csv"))).unwrap();
        let rows: Vec<Vec<f64>> = csv
            .lines()
            .skip(1)
            .map(|l| l.split(',').skip(1).map(|x| x.parse().unwrap()).collect())
            .collect();
        let from_csv = DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j]);
        assert_eq!(from_csv, from_json, "{name}");
    }
    let meta: Value =
        serde_json::from_str(&std::fs::read_to_string(csv_dir.join("system.json")).unwrap())
            .unwrap();
    assert_eq!(meta["inputs"], v["inputs"]);
}

#[test]
fn the_two_port_stiffness_is_the_sum_over_legs_at_both_reference_points() {
    let out = ok(&["export", "-q", "--two-port", "--base-point=0.1,0,-0.6"]);
    let v: Value = serde_json::from_str(&out).unwrap();
    let k2 = matrix(&v["stiffness"]);
    assert_eq!(k2.shape(), (12, 12));
    let model = Model::athena();
    let ob = nalgebra::Vector3::new(0.1, 0.0, -0.6);
    let mut direct = DMatrix::zeros(12, 12);
    for (i, l) in model.geometry.legs().iter().enumerate() {
        let k = 70e9 * 1e-4 / (l.platform_point_m - l.base_point_m).norm();
        let u = (l.platform_point_m - l.base_point_m).normalize();
        let mp = (l.platform_point_m - model.reference_m).cross(&u);
        let mb = (l.base_point_m - ob).cross(&u);
        let g = DVector::from_vec(vec![
            u.x, u.y, u.z, mp.x, mp.y, mp.z, -u.x, -u.y, -u.z, -mb.x, -mb.y, -mb.z,
        ]);
        let _ = i;
        direct += k * &g * g.transpose();
    }
    assert!((&k2 - &direct).amax() < 1e-12 * direct.amax());
    assert_eq!(
        v["base_reference_point"],
        serde_json::json!([0.1, 0.0, -0.6])
    );
    assert_eq!(v["dofs"][6], "base_x");
}

#[test]
fn bad_names_and_options_are_one_line_errors() {
    assert_fails(
        &["export", "-q", "--inputs", "fx,fq"],
        &["unknown input `fq`", "fx, fy, fz"],
    );
    assert_fails(
        &["export", "-q", "--outputs", "x,wobble"],
        &["unknown output `wobble`"],
    );
    assert_fails(
        &["export", "-q", "--inputs", "base_tz"],
        &["input `base_tz` belongs to the main body", "base is fixed"],
    );
    assert_fails(
        &["export", "-q", "--inputs", "fx,fx"],
        &["input `fx` is listed twice"],
    );
    assert_fails(
        &["export", SPACECRAFT_PATH, "--outputs", "array_plus_y_q4"],
        &["unknown output `array_plus_y_q4`", "array_plus_y_q3"],
    );
    assert_fails(&["export", "-q", "--format", "npy"], &["give --out DIR"]);
    assert_fails(
        &["export", "-q", "--two-port", "--inputs", "fx"],
        &["do not apply to --two-port"],
    );
    assert_fails(
        &["export", "-q", "--base-point=0,0,0"],
        &["--base-point applies to --two-port and --format nastran only"],
    );
    assert_fails(
        &["export", "-q", "--format", "mat"],
        &["give --out FILE.mat"],
    );
}

#[test]
fn a_failed_write_leaves_nothing_behind() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("missing").join("sys.json");
    assert_fails(
        &["export", "-q", "--out", target.to_str().unwrap()],
        &["cannot write", "sys.json"],
    );
    assert!(!target.exists());
    // A second export replaces the first whole.
    let path = dir.path().join("sys.json");
    ok(&["export", "-q", "--out", path.to_str().unwrap()]);
    ok(&[
        "export",
        "-q",
        "--inputs",
        "fz",
        "--out",
        path.to_str().unwrap(),
    ]);
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(v["inputs"], serde_json::json!(["fz"]));
    let leftovers = std::fs::read_dir(dir.path()).unwrap().count();
    assert_eq!(leftovers, 1);
}

const PYTHON_AT_HZ: &str = r#"
import json, sys
import numpy as np
import control

d = json.load(open(sys.argv[1]))
hz = json.load(open(sys.argv[2]))
s = control.StateSpace(np.array(d["A"]), np.array(d["B"]), np.array(d["C"]), np.array(d["D"]))
h = np.array([s(2j * np.pi * f, squeeze=False)[0][0] for f in hz])
print(json.dumps({"re": h.real.tolist(), "im": h.imag.tolist()}))
"#;

#[test]
fn the_export_rebuilt_by_python_control_gives_hexaflex_bode_s_curve() {
    if !common::python_imports(
        "the_export_rebuilt_by_python_control...",
        &["control", "numpy"],
        "control numpy",
    ) {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    for (input, output, model) in [
        ("fx", "ry", None),
        ("tz", "rz", None),
        ("fz", "z", Some(GOUGH66_PATH)),
    ] {
        let mut bode = vec!["bode", "--input", input, "--output", output, "--json", "-q"];
        bode.extend(["--from-hz", "20", "--to-hz", "600", "--points", "80"]);
        let mut export = vec!["export", "--inputs", input, "--outputs", output, "-q"];
        if let Some(m) = model {
            bode.push(m);
            export.push(m);
        }
        let curves: Value = serde_json::from_str(&ok(&bode)).unwrap();
        let equivalent = curves["curves"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["leg_mass_ratio"].is_null())
            .unwrap();
        let hz: Vec<f64> = curves["frequencies_hz"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let json_path = dir.path().join(format!("{input}-{output}.json"));
        std::fs::write(&json_path, ok(&export)).unwrap();
        let hz_path = dir.path().join("hz.json");
        std::fs::write(&hz_path, serde_json::to_string(&hz).unwrap()).unwrap();
        let py = dir.path().join("at_hz.py");
        std::fs::write(&py, PYTHON_AT_HZ).unwrap();
        let out = Process::new("python3")
            .arg(&py)
            .args([&json_path, &hz_path])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: Value = serde_json::from_slice(&out.stdout).unwrap();
        let mut worst = 0.0f64;
        for k in 0..hz.len() {
            let magnitude = equivalent["magnitude"][k].as_f64().unwrap();
            let phase = equivalent["phase_deg"][k].as_f64().unwrap().to_radians();
            let bode_h = Complex::from_polar(magnitude, phase);
            let python_h = Complex::new(v["re"][k].as_f64().unwrap(), v["im"][k].as_f64().unwrap());
            worst = worst.max((python_h - bode_h).norm() / bode_h.norm());
        }
        eprintln!("python-control on the export vs hexaflex bode, {input} -> {output}: {worst:e}");
        assert!(worst < 1e-9, "{input} -> {output}: {worst:e}");
    }
}

const LOADMAT: &str = r#"
import json, sys
import numpy as np
import scipy.io

m = scipy.io.loadmat(sys.argv[1])
out = {}
for k, v in m.items():
    if k.startswith("__"):
        continue
    if v.dtype == object:
        out[k] = [str(x[0]) if x.size else "" for x in v.ravel()]
    else:
        out[k] = v.tolist()
out["__header__"] = m["__header__"].decode()
print(json.dumps(out))
"#;

#[test]
fn scipy_reads_the_mat_file_back_bit_for_bit() {
    if !common::python_imports(
        "scipy_reads_the_mat_file_back...",
        &["scipy.io", "numpy"],
        "scipy numpy",
    ) {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let (_, v) = export_json(dir.path());
    let mat = dir.path().join("sys.mat");
    let two = dir.path().join("k.mat");
    let mut args = vec![
        "export".to_string(),
        SPACECRAFT_PATH.to_string(),
        "--inputs".into(),
        INPUTS.join(","),
        "--outputs".into(),
        OUTPUTS.join(","),
    ];
    args.extend([
        "--format".into(),
        "mat".into(),
        "--out".into(),
        mat.to_str().unwrap().into(),
    ]);
    ok(&args.iter().map(String::as_str).collect::<Vec<_>>());
    ok(&[
        "export",
        "-q",
        "--two-port",
        "--format",
        "mat",
        "--out",
        two.to_str().unwrap(),
    ]);
    let py = dir.path().join("loadmat.py");
    std::fs::write(&py, LOADMAT).unwrap();
    let read = |path: &Path| -> Value {
        let out = Process::new("python3").arg(&py).arg(path).output().unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let m = read(&mat);
    for name in ["A", "B", "C", "D"] {
        assert_eq!(matrix(&m[name]), matrix(&v[name]), "{name}");
    }
    for (cell, key) in [
        ("states", "states"),
        ("inputs", "inputs"),
        ("outputs", "outputs"),
    ] {
        assert_eq!(m[cell], v[key], "{cell}");
    }
    assert_eq!(m["output_units"], v["units"]["outputs"]);
    assert!(
        m["__header__"]
            .as_str()
            .unwrap()
            .starts_with("MATLAB 5.0 MAT-file")
    );
    let k = read(&two);
    let json: Value = serde_json::from_str(&ok(&["export", "-q", "--two-port"])).unwrap();
    assert_eq!(matrix(&k["K"]), matrix(&json["stiffness"]));
    assert_eq!(k["dofs"], json["dofs"]);
}

#[test]
fn undamped_exports_have_no_eigenvalue_right_of_the_imaginary_axis() {
    // The default (modal) realisation of undamped models: every eigenvalue of A, as nalgebra's
    // real Schur form computes it, has a real part of exactly zero. The physical realisation
    // of the same model shows the round-off that this avoids.
    let dir = tempfile::tempdir().unwrap();
    let gough = common::gough66();
    for (model, outputs) in [
        (None, "x,ry,leg4"),
        (Some(gough.to_str().unwrap()), "z,rz_dot"),
        (Some(SPACECRAFT_PATH), "rx,base_rz,array_plus_y_q1"),
    ] {
        let mut args = vec!["export", "-q", "--outputs", outputs, "--inputs", "fx,leg1"];
        args.extend(model);
        let v: Value = serde_json::from_str(&ok(&args)).unwrap();
        let sys = match model {
            Some(p) => LinearSystem::of_model(
                &Model::from_toml_str(&std::fs::read_to_string(p).unwrap())
                    .unwrap()
                    .0,
            ),
            None => LinearSystem::of_model(&Model::athena()),
        };
        if !sys.is_undamped() {
            assert_eq!(v["realization"], "physical");
            continue;
        }
        assert_eq!(v["realization"], "modal");
        let eig = matrix(&v["A"]).complex_eigenvalues();
        let worst = eig.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
        eprintln!("{model:?}: largest real part of an eigenvalue of A: {worst:e}");
        assert!(worst <= 0.0, "{worst:e}");
        let physical: Value = {
            let mut a = args.clone();
            a.extend(["--realization", "physical"]);
            serde_json::from_str(&ok(&a)).unwrap()
        };
        let rounded = matrix(&physical["A"])
            .complex_eigenvalues()
            .iter()
            .map(|z| z.re.abs())
            .fold(0.0, f64::max);
        eprintln!("{model:?}: the physical realisation's largest |real part|: {rounded:e}");
    }
    let _ = dir;
}
