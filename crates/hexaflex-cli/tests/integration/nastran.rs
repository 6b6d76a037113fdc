//! `hexaflex export --format nastran`, read back by pyNastran (`tests/nastran_check.py`, which
//! assembles the matrices from the cards by the Nastran Quick Reference Guide's definitions):
//! no warning or error while reading, the stiffness (DMIG, GENEL or CBUSH) equal to `export
//! --two-port` and the platform's mass to the model's `M` to 1e-12 of their largest terms, in
//! large and free field (small field to its 8-character precision), on models that are not the
//! paper's: an asymmetric 6-6 hexapod with products of inertia, an off-axis centre of mass and
//! an off-centre reference point; a ground-test model with dampers and weight; a free base.
//! Refusals are one line and leave no file.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::Command as Process;

use common::{assert_fails, gough66, ok};
use hexaflex::Model;
use nalgebra::DMatrix;
use serde_json::Value;
use sha2::Digest as _;

const CHECK: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/nastran_check.py");

/// Whether `python3` can import pyNastran and numpy; prints SKIPPED when not.
fn pynastran_available(test: &str) -> bool {
    common::python_imports(test, &["pyNastran", "numpy"], "pyNastran numpy")
}

/// The 6-6 example made asymmetric: one base point moved, products of inertia, the centre of
/// mass off every axis, the reference point off-centre.
fn asymmetric(dir: &Path, free_base: bool) -> PathBuf {
    let text = std::fs::read_to_string(gough66())
        .unwrap()
        .replace(
            "[0.492403876506104, 0.08682408883346517, -0.42]",
            "[0.47, 0.11, -0.43]",
        )
        .replace(
            "inertia = [[0.9, 0, 0], [0, 0.9, 0], [0, 0, 1.2]]",
            "inertia = [[0.9, 0.05, -0.03], [0.05, 0.8, 0.02], [-0.03, 0.02, 1.2]]",
        )
        .replace(
            "center_of_mass = [0.0, 0.0, 0.06]",
            "center_of_mass = [0.013, -0.021, 0.06]",
        )
        .replace("point = [0.0, 0.0, 0.0]", "point = [0.01, 0.02, 0.03]");
    let text = if free_base {
        text + "\n[base]\nkind = \"free\"\nmass = 300.0\ninertia = [[40, 1, 0], [1, 50, 2], [0, 2, 60]]\ncenter_of_mass = [0.05, -0.02, -0.9]\n"
    } else {
        text
    };
    let path = dir.join(if free_base { "free.toml" } else { "asym.toml" });
    std::fs::write(&path, text).unwrap();
    path
}

fn matrix(v: &Value) -> DMatrix<f64> {
    let rows = v.as_array().unwrap();
    DMatrix::from_fn(rows.len(), rows[0].as_array().unwrap().len(), |i, j| {
        rows[i][j].as_f64().unwrap()
    })
}

/// Runs the pyNastran check on `bdf`; its JSON, after asserting it logged nothing.
fn read_back(bdf: &Path) -> Value {
    let out = Process::new("python3")
        .arg(CHECK)
        .arg(bdf)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        v["messages"],
        serde_json::json!([]),
        "pyNastran: {}",
        v["messages"]
    );
    v
}

/// `export --two-port` of `model` at `base`.
fn two_port(model: &Path, base: &str) -> DMatrix<f64> {
    let v: Value = serde_json::from_str(&ok(&[
        "export",
        "-q",
        model.to_str().unwrap(),
        "--two-port",
        &format!("--base-point={base}"),
    ]))
    .unwrap();
    matrix(&v["stiffness"])
}

fn relative(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).amax() / b.amax()
}

fn model(path: &Path) -> Model {
    Model::from_toml_str(&std::fs::read_to_string(path).unwrap())
        .unwrap()
        .0
}

#[test]
fn pynastran_reads_the_stiffness_and_mass_of_an_asymmetric_hexapod() {
    if !pynastran_available("pynastran_reads_the_stiffness_and_mass...") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let path = asymmetric(dir.path(), false);
    let base = "0.02,-0.01,-0.4";
    let reference = two_port(&path, base);
    let m = model(&path);
    let mass = hexaflex::math::to_dynamic(&m.mass_matrix());
    for (stiffness, field, tolerance) in [
        ("dmig", "large", 1e-12),
        ("dmig", "free", 1e-15),
        ("genel", "large", 1e-12),
        ("genel", "free", 1e-15),
        ("dmig", "small", 1e-4),
    ] {
        let bdf = dir.path().join(format!("{stiffness}-{field}.bdf"));
        ok(&[
            "export",
            "-q",
            path.to_str().unwrap(),
            "--format",
            "nastran",
            "--stiffness",
            stiffness,
            "--field",
            field,
            &format!("--base-point={base}"),
            "--out",
            bdf.to_str().unwrap(),
        ]);
        let v = read_back(&bdf);
        let k = matrix(&v["stiffness"]);
        let rel_k = relative(&k, &reference);
        let rel_m = relative(&matrix(&v["mass"]["1"]), &mass);
        eprintln!("{stiffness}, {field} field: stiffness {rel_k:.1e}, mass {rel_m:.1e}");
        assert!(rel_k < tolerance, "{stiffness} {field}: K {rel_k:e}");
        assert!(rel_m < tolerance, "{stiffness} {field}: M {rel_m:e}");
        let grids = &v["grids"];
        let o = m.reference_m;
        let at = |g: &str, i: usize| grids[g][i].as_f64().unwrap();
        assert!((at("1", 0) - o.x).abs() + (at("1", 2) - o.z).abs() < tolerance);
        assert!((at("2", 0) - 0.02).abs() + (at("2", 2) + 0.4).abs() < tolerance);
        assert_eq!(v["grid_cp_cd"]["1"], serde_json::json!([1, 1]));
        let text = std::fs::read_to_string(&bdf).unwrap();
        let sha: String = sha2::Sha256::digest(std::fs::read(&path).unwrap())
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect();
        assert!(text.contains(&format!("$ model SHA-256: {sha}")), "{text}");
    }
}

#[test]
fn damping_ids_offsets_and_a_free_base_read_back() {
    if !pynastran_available("damping_ids_offsets_and_a_free_base_read_back") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    // Dampers and the weight (whose load stiffness makes K non-symmetric): DMIG, IFO 1 if so.
    let ground = common::example("athena_ground_test.toml");
    let bdf = dir.path().join("ground.bdf");
    ok(&[
        "export",
        "-q",
        ground.to_str().unwrap(),
        "--format",
        "nastran",
        "--damping",
        "--id-offset",
        "1000",
        "--base-point=0,0,-1.2",
        "--out",
        bdf.to_str().unwrap(),
    ]);
    let v = read_back(&bdf);
    assert_eq!(v["stiffness_name"], "KHX1000");
    assert_eq!(v["damping_name"], "BHX1000");
    assert!(v["grids"]["1001"].is_array() && v["grids"]["1002"].is_array());
    let rel = relative(&matrix(&v["stiffness"]), &two_port(&ground, "0,0,-1.2"));
    assert!(rel < 1e-12, "{rel:e}");
    // The damping: the same link form from the model's C, built here from the leg dampers.
    let m = model(&ground);
    let c = hexaflex::two_port::two_port_of(
        &m.damping_matrix(),
        &m.reference_m,
        &nalgebra::Vector3::new(0.0, 0.0, -1.2),
    );
    let mut direct = DMatrix::zeros(12, 12);
    let ob = nalgebra::Vector3::new(0.0, 0.0, -1.2);
    for (i, l) in m.geometry.legs().iter().enumerate() {
        let u = (l.platform_point_m - l.base_point_m).normalize();
        let mp = (l.platform_point_m - m.reference_m).cross(&u);
        let mb = (l.base_point_m - ob).cross(&u);
        let g = nalgebra::DVector::from_vec(vec![
            u.x, u.y, u.z, mp.x, mp.y, mp.z, -u.x, -u.y, -u.z, -mb.x, -mb.y, -mb.z,
        ]);
        direct += m.legs[i].damping_n_s_per_m * &g * g.transpose();
    }
    assert!(relative(&c, &direct) < 1e-12);
    assert!(relative(&matrix(&v["damping"]), &direct) < 1e-12);

    // A free base: its body is a CONM2 on the base GRID.
    let free = asymmetric(dir.path(), true);
    let bdf = dir.path().join("free.bdf");
    ok(&[
        "export",
        "-q",
        free.to_str().unwrap(),
        "--format",
        "nastran",
        "--stiffness",
        "genel",
        "--out",
        bdf.to_str().unwrap(),
    ]);
    let v = read_back(&bdf);
    let m = model(&free);
    let hexaflex::model::Base::Free(body) = m.base else {
        panic!("free base")
    };
    let ob = hexaflex::two_port::base_centroid_m(&m.geometry);
    let mb = hexaflex::math::to_dynamic(&body.mass_matrix_at(&ob));
    assert!(relative(&matrix(&v["mass"]["2"]), &mb) < 1e-12);
}

#[test]
fn a_cbush_is_written_where_it_is_exact_and_refused_elsewhere() {
    let dir = tempfile::tempdir().unwrap();
    let bdf = dir.path().join("bush.bdf");
    // The paper's hexapod is symmetric: K decouples on its axis, in axes it shares.
    ok(&[
        "export",
        "-q",
        "--format",
        "nastran",
        "--stiffness",
        "cbush",
        "--base-point=0,0,-0.5",
        "--out",
        bdf.to_str().unwrap(),
    ]);
    if pynastran_available("a_cbush_is_written_where_it_is_exact...") {
        let v = read_back(&bdf);
        let athena = common::example("athena.toml");
        let rel = relative(&matrix(&v["stiffness"]), &two_port(&athena, "0,0,-0.5"));
        eprintln!("CBUSH against the two-port: {rel:.1e}");
        assert!(rel < 1e-12, "{rel:e}");
        assert_eq!(v["cards"]["CBUSH"], 1);
    }
    let asym = asymmetric(dir.path(), false);
    let refused = dir.path().join("refused.bdf");
    assert_fails(
        &[
            "export",
            asym.to_str().unwrap(),
            "--format",
            "nastran",
            "--stiffness",
            "cbush",
            "--out",
            refused.to_str().unwrap(),
        ],
        &[
            "--stiffness cbush",
            "no CBUSH is exact",
            "use --stiffness dmig",
        ],
    );
    assert!(!refused.exists());
}

#[test]
fn strut_mass_is_written_on_both_grids_and_adds_up_to_the_models_mass() {
    if !pynastran_available("strut_mass_is_written_on_both_grids...") {
        return;
    }
    // Struts as general bodies, their centres of mass off the leg axis.
    let dir = tempfile::tempdir().unwrap();
    let path = asymmetric(dir.path(), false);
    let (lower, upper) = (0.11, 0.07);
    let text = std::fs::read_to_string(&path).unwrap()
        + &format!(
            "\n[legs.strut]\nlower = {{ mass = {lower}, inertia = [[3e-3, 1e-4, 0], [1e-4, 3e-3, 0], [0, 0, 2e-4]], center_of_mass = [0.004, 0, 0.15] }}\nupper = {{ mass = {upper}, inertia = [[1e-3, 0, 0], [0, 1e-3, 0], [0, 0, 1e-4]], center_of_mass = [0, -0.003, -0.12] }}\n"
        );
    std::fs::write(&path, text).unwrap();
    let base = "0.02,-0.01,-0.4";
    let bdf = dir.path().join("struts.bdf");
    ok(&[
        "export",
        "-q",
        path.to_str().unwrap(),
        "--format",
        "nastran",
        "--field",
        "free",
        &format!("--base-point={base}"),
        "--out",
        bdf.to_str().unwrap(),
    ]);
    let v = read_back(&bdf);
    assert_eq!(v["strut_mass_name"], "MHEX");
    let struts = matrix(&v["strut_mass"]);
    let platform = matrix(&v["mass"]["1"]);
    // The base GRID clamped: the CONM2 and the struts' platform block are the model's M.
    let m = model(&path);
    let mass = hexaflex::math::to_dynamic(&m.mass_matrix());
    let on_platform = &platform + struts.view((0, 0), (6, 6));
    let rel = relative(&on_platform, &mass);
    eprintln!("CONM2 + M2GG platform block vs the model's M: {rel:.1e}");
    assert!(rel < 1e-14, "{rel:e}");
    assert!((&mass - &platform).amax() > 1e-3 * mass.amax());
    // Rigid translations of the pair move every strut body with it: their kinetic energy is
    // that of the six struts' whole mass, whatever their distribution.
    let total = 6.0 * (lower + upper);
    for axis in 0..3 {
        let mut x = DMatrix::zeros(12, 1);
        x[axis] = 1.0;
        x[6 + axis] = 1.0;
        let e = (x.transpose() * &struts * &x)[(0, 0)];
        assert!(
            (e / total - 1.0).abs() < 1e-13,
            "axis {axis}: {e} vs {total}"
        );
    }
    assert!((&struts - struts.transpose()).amax() == 0.0);
    let text = std::fs::read_to_string(&bdf).unwrap();
    assert!(text.contains("select it with M2GG = MHEX"), "{text}");
}

#[test]
fn what_bulk_data_cannot_hold_is_refused_in_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.bdf");
    let out_s = out.to_str().unwrap();
    let spacecraft = common::example("spacecraft.toml");
    assert_fails(
        &[
            "export",
            spacecraft.to_str().unwrap(),
            "--format",
            "nastran",
            "--out",
            out_s,
        ],
        &["appendages", "cannot be written as Nastran bulk data"],
    );
    assert_fails(
        &[
            "export",
            "-q",
            "--format",
            "nastran",
            "--damping",
            "--out",
            out_s,
        ],
        &["--damping", "no damping"],
    );
    assert_fails(
        &[
            "export",
            "-q",
            "--format",
            "nastran",
            "--id-offset",
            "100000",
            "--out",
            out_s,
        ],
        &["--id-offset 100000", "below 100000"],
    );
    assert_fails(
        &["export", "-q", "--stiffness", "genel"],
        &["--stiffness applies to --format nastran only"],
    );
    assert_fails(
        &["export", "-q", "--format", "nastran", "--inputs", "fx"],
        &["do not apply to --two-port or --format nastran"],
    );
    assert!(!out.exists());
    let missing = dir.path().join("no").join("x.bdf");
    assert_fails(
        &[
            "export",
            "-q",
            "--format",
            "nastran",
            "--out",
            missing.to_str().unwrap(),
        ],
        &["cannot write"],
    );
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}
