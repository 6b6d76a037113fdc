//! `hexaflex simulate` against independent computations: the closed-form impulse response of an
//! uncoupled mode, the conservation of energy (and the legs' strain energy from their forces),
//! the static equilibrium a damped step response settles to (and the legs' forces balancing
//! the load), the nonlinear model against the linear one at small amplitude; the output files;
//! and every class of bad input (one error line, non-zero exit, nothing on stdout, nothing
//! written).

use crate::common;

use std::path::Path;

use common::{assert_fails, gough66, json, ok, run};
use nalgebra::{DMatrix, DVector, Vector3};
use serde_json::Value;

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn matrix6(v: &Value) -> DMatrix<f64> {
    DMatrix::from_fn(6, 6, |r, c| num(&v[r][c]))
}

fn vec3(v: &Value) -> Vector3<f64> {
    Vector3::new(num(&v[0]), num(&v[1]), num(&v[2]))
}

/// A CSV table from the command: the header and the rows.
struct Table {
    columns: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Table {
    fn parse(text: &str) -> Self {
        let mut lines = text.lines();
        let columns = lines
            .next()
            .expect("a header")
            .split(',')
            .map(str::to_string)
            .collect();
        let rows = lines
            .map(|l| l.split(',').map(|x| x.parse().expect("a number")).collect())
            .collect();
        Self { columns, rows }
    }

    fn column(&self, name: &str) -> Vec<f64> {
        let c = self
            .columns
            .iter()
            .position(|n| n == name)
            .unwrap_or_else(|| panic!("no column {name}"));
        self.rows.iter().map(|r| r[c]).collect()
    }

    /// The six values `prefix` + DOF (or leg) columns at row `k`.
    fn six(&self, k: usize, names: &[String]) -> DVector<f64> {
        DVector::from_iterator(
            names.len(),
            names.iter().map(|n| {
                let c = self.columns.iter().position(|x| x == n).unwrap();
                self.rows[k][c]
            }),
        )
    }
}

const DOFS: [&str; 6] = ["x", "y", "z", "rx", "ry", "rz"];

fn names(f: impl Fn(&str) -> String) -> Vec<String> {
    DOFS.iter().map(|d| f(d)).collect()
}

fn leg_names(what: &str) -> Vec<String> {
    (1..=6).map(|i| format!("leg{i}_{what}")).collect()
}

#[test]
fn an_uncoupled_mode_rings_as_the_closed_form_sine() {
    // The paper's hexapod is symmetric about z with its centre of mass at the reference point:
    // heave is a mode of its own, z(t) = p / (m ω) sin(ω t) with ω² = K_zz / m.
    let analyze = json(&["analyze", "-q", "--json"]);
    let k_zz = num(&analyze["stiffness"][2][2]);
    let m = num(&analyze["mass_matrix"][2][2]);
    let omega = (k_zz / m).sqrt();
    let p = 0.02;
    for (integrator, tolerance) in [("exact", 1e-9), ("rk4", 1e-4), ("newmark", 1e-9)] {
        let csv = ok(&[
            "simulate",
            "-q",
            "--input",
            "fz",
            "--amplitude",
            "0.02",
            "--integrator",
            integrator,
        ]);
        let t = Table::parse(&csv);
        let peak = p / (m * omega);
        let times = t.column("time_s");
        let h = times[1] - times[0];
        // Newmark's average acceleration is the trapezoidal rule: it keeps the amplitude and
        // turns each step by φ = 2 atan(ωh/2) instead of ωh (Hughes, §9.1), exactly.
        let phase_rate = if integrator == "newmark" {
            2.0 * (omega * h / 2.0).atan() / h
        } else {
            omega
        };
        let mut worst: f64 = 0.0;
        for (time, z) in times.iter().zip(t.column("z")) {
            worst = worst.max((z - peak * (phase_rate * time).sin()).abs());
        }
        assert!(
            worst < tolerance * peak,
            "{integrator}: {worst:e} of {peak:e}"
        );
        for other in ["x", "y", "rx", "ry", "rz"] {
            let largest = t.column(other).iter().fold(0.0_f64, |a, x| a.max(x.abs()));
            assert!(
                largest < 1e-9 * peak,
                "{integrator}: {other} moved {largest:e}"
            );
        }
        // The rate column is the velocity p/m cos(ωt).
        let v0 = t.column("z_rate")[0];
        assert!((v0 - p / m).abs() < 1e-12 * p / m, "{v0}");
    }
}

#[test]
fn energy_is_conserved_and_the_leg_forces_carry_the_strain_energy() {
    // The 6-6 mount (not the paper's): coupled modes, axial legs of 2e7 N/m, no damping.
    let model = gough66();
    let model = model.to_str().unwrap();
    let analyze = json(&["analyze", "-q", "--json", model]);
    let k = matrix6(&analyze["stiffness"]);
    let mass = matrix6(&analyze["mass_matrix"]);
    let csv = ok(&[
        "simulate",
        model,
        "-q",
        "--input",
        "tx",
        "--amplitude",
        "0.05",
        "--integrator",
        "exact",
        "--sample-every",
        "7",
    ]);
    let t = Table::parse(&csv);
    assert!(t.rows.len() > 100);
    let mut p = DVector::zeros(6);
    p[3] = 0.05;
    let initial = 0.5 * p.dot(&(mass.clone().cholesky().unwrap().solve(&p)));
    let (qs, vs) = (names(|d| d.to_string()), names(|d| format!("{d}_rate")));
    let mut strain_seen: f64 = 0.0;
    for k_row in 0..t.rows.len() {
        let q = t.six(k_row, &qs);
        let v = t.six(k_row, &vs);
        let strain = 0.5 * q.dot(&(&k * &q));
        let energy = 0.5 * v.dot(&(&mass * &v)) + strain;
        assert!(
            (energy - initial).abs() < 1e-9 * initial,
            "row {k_row}: {energy:e} vs {initial:e}"
        );
        // Σ f²/2k: the legs' strain energy from their forces.
        let forces = t.six(k_row, &leg_names("force_n"));
        let legs = forces.iter().map(|f| f * f / (2.0 * 2.0e7)).sum::<f64>();
        assert!((legs - strain).abs() < 1e-9 * initial, "row {k_row}");
        strain_seen = strain_seen.max(strain);
    }
    assert!(strain_seen > 0.5 * initial);
}

/// The 6-6 mount with an axial damper in each leg, as a model file in `dir`.
fn damped_mount(dir: &Path) -> String {
    let text = std::fs::read_to_string(gough66())
        .unwrap()
        .replace("stiffness = 2.0e7", "stiffness = 2.0e7\ndamping = 4000.0");
    let path = dir.join("damped.toml");
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_string()
}

#[test]
fn a_damped_step_settles_to_the_static_deflection_and_the_legs_balance_the_load() {
    let dir = tempfile::tempdir().unwrap();
    let model = damped_mount(dir.path());
    let analyze = json(&["analyze", "-q", "--json", &model]);
    let k = matrix6(&analyze["stiffness"]);
    let mut load = DVector::zeros(6);
    load[1] = 50.0; // fy, N
    let expected = k.clone().lu().solve(&load).unwrap();
    let geometry = &analyze["geometry"];
    for nonlinear in [false, true] {
        let mut args = vec![
            "simulate",
            &model,
            "-q",
            "--excitation",
            "step",
            "--input",
            "fy",
            "--amplitude",
            "50",
            "--duration",
            "0.4",
            "--sample-every",
            "50",
        ];
        if nonlinear {
            args.push("--nonlinear");
        }
        let t = Table::parse(&ok(&args));
        let last = t.rows.len() - 1;
        let q = t.six(last, &names(|d| d.to_string()));
        let scale = expected.amax();
        assert!(
            (&q - &expected).amax() < 1e-5 * scale,
            "nonlinear {nonlinear}: {q} vs {expected}"
        );
        // At rest the legs' forces balance the load: Σ f_i u_i = F, Σ f_i p_i × u_i = M (the
        // forces on the platform are -f_i u_i, tension positive).
        let forces = t.six(last, &leg_names("force_n"));
        let mut wrench = DVector::zeros(6);
        for i in 0..6 {
            let b = vec3(&geometry["base_points"][i]);
            let p = vec3(&geometry["platform_points"][i]);
            let u = (p - b).normalize();
            let m = p.cross(&u);
            for j in 0..3 {
                wrench[j] += forces[i] * u[j];
                wrench[j + 3] += forces[i] * m[j];
            }
        }
        assert!(
            (&wrench - &load).amax() < 1e-4 * 50.0,
            "nonlinear {nonlinear}: {wrench}"
        );
    }
}

#[test]
fn the_nonlinear_model_follows_the_linear_one_at_small_amplitude() {
    for model in [None, Some(gough66())] {
        let mut common = vec!["simulate".to_string()];
        if let Some(m) = &model {
            common.push(m.to_str().unwrap().to_string());
        }
        common.extend(
            [
                "-q",
                "--input",
                "ty",
                "--amplitude",
                "1e-3",
                "--steps-per-period",
                "200",
                "--initial",
                "x=1e-7",
                "--duration",
                "0.05",
            ]
            .map(String::from),
        );
        let args: Vec<&str> = common.iter().map(String::as_str).collect();
        let linear = Table::parse(&ok(&args));
        let mut with = args.clone();
        with.push("--nonlinear");
        let nonlinear = Table::parse(&ok(&with));
        assert_eq!(linear.columns, nonlinear.columns);
        assert_eq!(linear.rows.len(), nonlinear.rows.len());
        // Four groups of columns (displacements, rates, leg lengths, leg forces), each compared
        // by its change from the first sample, to 1e-4 of the column's own range and 1e-6 of
        // the group's largest: a DOF the linear model leaves still moves in the nonlinear one
        // by second-order terms, (1e-7 m)² / 1 m, and round-off in the leg lengths, 1e-16 m.
        for group in 0..4 {
            let columns: Vec<&String> = linear.columns[1 + 6 * group..7 + 6 * group]
                .iter()
                .collect();
            let range = |name: &str| {
                let a = linear.column(name);
                a.iter().map(|x| (x - a[0]).abs()).fold(0.0_f64, f64::max)
            };
            let largest = columns.iter().map(|c| range(c)).fold(0.0_f64, f64::max);
            assert!(largest > 0.0);
            for name in columns {
                let (a, b) = (linear.column(name), nonlinear.column(name));
                let worst = a
                    .iter()
                    .zip(&b)
                    .map(|(x, y)| (x - y).abs())
                    .fold(0.0_f64, f64::max);
                assert!(
                    worst <= 1e-4 * range(name) + 1e-6 * largest,
                    "{model:?} {name}: {worst:e} of {:e}",
                    range(name)
                );
            }
        }
    }
}

#[test]
fn the_json_summary_has_the_issue_s_fields() {
    let v = json(&[
        "simulate",
        "-q",
        "--json",
        "--excitation",
        "sweep",
        "--duration",
        "0.1",
    ]);
    assert!(num(&v["steps"]) > 1000.0);
    assert!(num(&v["step_s"]) > 0.0);
    assert!(num(&v["wall_s"]) >= 0.0);
    assert_eq!(v["integrator"], "rk4");
    assert_eq!(v["model"], "linear equivalent");
    let analyze = json(&["analyze", "-q", "--json"]);
    let f: Vec<f64> = analyze["frequencies_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(num)
        .collect();
    let (lo, hi) = (f[0], f[5]);
    assert!((num(&v["excitation"]["sweep_from_hz"]) - 0.5 * lo).abs() < 1e-9 * lo);
    assert!((num(&v["excitation"]["sweep_to_hz"]) - 2.0 * hi).abs() < 1e-9 * hi);
    // 100 steps per period of the highest mode, over 0.1 s.
    assert!((num(&v["step_s"]) * hi * 100.0 - 1.0).abs() < 1e-9);
    assert_eq!(num(&v["steps"]), (0.1 / num(&v["step_s"])).ceil());
    let columns = v["columns"].as_array().unwrap();
    assert_eq!(columns.len(), 1 + 12 + 12);
    assert_eq!(columns[0], "time_s");
    assert_eq!(columns[24], "leg6_force_n");
    let nl = json(&[
        "simulate",
        "-q",
        "--json",
        "--nonlinear",
        "--duration",
        "0.02",
    ]);
    assert_eq!(nl["integrator"], "rkmk4");
    assert!(num(&nl["energy_relative_drift"]) < 1e-6);
}

#[test]
fn npy_and_csv_files_hold_the_same_table_and_a_half_sine_and_a_history_agree() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("run.csv");
    let npy = dir.path().join("run.npy");
    let base = [
        "simulate",
        "-q",
        "--excitation",
        "half-sine",
        "--pulse-duration",
        "0.004",
        "--amplitude",
        "3",
        "--dt",
        "1e-5",
        "--duration",
        "0.02",
        "--integrator",
        "exact",
    ];
    for out in [&csv, &npy] {
        let mut args = base.to_vec();
        args.extend(["--out", out.to_str().unwrap()]);
        let text = ok(&args);
        assert!(text.contains("integration:"), "{text}");
    }
    let table = Table::parse(&std::fs::read_to_string(&csv).unwrap());
    let bytes = std::fs::read(&npy).unwrap();
    assert_eq!(&bytes[..6], b"\x93NUMPY");
    let header_len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let header = std::str::from_utf8(&bytes[10..10 + header_len]).unwrap();
    let shape = format!("({}, {})", table.rows.len(), table.columns.len());
    assert!(header.contains(&shape), "{header} vs {shape}");
    let data: Vec<f64> = bytes[10 + header_len..]
        .chunks(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect();
    let flat: Vec<f64> = table.rows.iter().flatten().copied().collect();
    assert_eq!(data, flat);
    // The same pulse sampled every 1e-5 s as a history: linear between samples, so the exact
    // integrator differs from the sine by the interpolation error only, (π h/T)²/8 ~ 1e-5.
    let history = dir.path().join("pulse.csv");
    let mut text = String::from("time,fx,fy,fz,tx,ty,tz\n");
    for k in 0..=400 {
        let t = k as f64 * 1e-5;
        let f = 3.0 * (std::f64::consts::PI * t / 0.004).sin();
        text.push_str(&format!("{t:e},{f:e},0,0,0,0,0\n"));
    }
    std::fs::write(&history, text).unwrap();
    let from_history = Table::parse(&ok(&[
        "simulate",
        "-q",
        "--excitation",
        &format!("csv:{}", history.display()),
        "--dt",
        "1e-5",
        "--duration",
        "0.02",
        "--integrator",
        "exact",
    ]));
    let (a, b) = (table.column("x"), from_history.column("x"));
    let peak = a.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    assert!(peak > 0.0);
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() < 1e-4 * peak, "{x:e} vs {y:e}");
    }
}

#[test]
fn bad_histories_get_one_line_naming_the_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&str, &[&str]); 5] = [
        (
            "time,fx,fy,fz,tx,ty,tz\n0,1,0,0,0,0,0\n0.2,1,0,0,0,0,0\n0.1,0,0,0,0,0,0\n",
            &["line 4, column 1 (time)", "does not increase"],
        ),
        (
            "0,1,0,0,0,0,0\n0.1,NaN,0,0,0,0,0\n",
            &["line 2, column 2 (fx)", "not finite"],
        ),
        (
            "0,1,0,0,0,0,0\n0.1,1,0,0,0,0\n",
            &["line 2", "expected 7 fields, found 6"],
        ),
        ("0,1,0,0\n0.1,1,0,0\n", &["line 1", "found 4"]),
        (
            "time,fx,fy,fz,tx,ty,tq\n0,1,0,0,0,0,0\n",
            &["line 1, column 7", "`tq` should be `tz`"],
        ),
    ];
    for (k, (text, needles)) in cases.iter().enumerate() {
        let path = dir.path().join(format!("bad{k}.csv"));
        std::fs::write(&path, text).unwrap();
        let out = dir.path().join("never.csv");
        let excitation = format!("csv:{}", path.display());
        let mut all = needles.to_vec();
        let shown = path.display().to_string();
        all.push(&shown);
        assert_fails(
            &[
                "simulate",
                "--excitation",
                &excitation,
                "--out",
                out.to_str().unwrap(),
            ],
            &all,
        );
        assert!(!out.exists());
    }
    // A base wrench on a fixed base does not fit.
    let path = dir.path().join("base.csv");
    std::fs::write(
        &path,
        "0,1,0,0,0,0,0,1,0,0,0,0,0\n0.1,1,0,0,0,0,0,1,0,0,0,0,0\n",
    )
    .unwrap();
    assert_fails(
        &[
            "simulate",
            "--excitation",
            &format!("csv:{}", path.display()),
        ],
        &["12 entries", "6 DOFs"],
    );
    assert_fails(
        &["simulate", "--excitation", "csv:/no/such/file.csv"],
        &["cannot read load history", "/no/such/file.csv"],
    );
}

#[test]
fn bad_options_get_one_line_naming_the_option() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("never.csv");
    let out = out.to_str().unwrap();
    let cases: [(&[&str], &[&str]); 21] = [
        (&["--excitation", "chirp"], &["--excitation", "`chirp`"]),
        (&["--excitation", "csv:"], &["--excitation"]),
        (&["--input", "fw"], &["--input", "`fw`", "fx, fy"]),
        (&["--dt", "0"], &["--dt", "positive"]),
        (&["--dt", "-1e-5"], &["--dt", "positive"]),
        (&["--steps-per-period", "nan"], &["--steps-per-period"]),
        (&["--duration", "inf"], &["--duration"]),
        (&["--amplitude", "nan"], &["--amplitude", "finite"]),
        (&["--sample-every", "0"], &["--sample-every"]),
        (&["--integrator", "euler"], &["euler"]),
        (
            &["--nonlinear", "--integrator", "newmark"],
            &["--integrator newmark", "RKMK4"],
        ),
        (
            &["--pulse-duration", "0.01"],
            &["--pulse-duration", "half-sine"],
        ),
        (
            &["--excitation", "half-sine", "--pulse-duration", "0"],
            &["--pulse-duration", "positive"],
        ),
        (&["--sweep-to-hz", "100"], &["--sweep-to-hz", "sweep"]),
        (
            &["--excitation", "sweep", "--sweep-from-hz", "-3"],
            &["--sweep-from-hz", "positive"],
        ),
        (&["--initial", "x"], &["--initial", "DOF=VALUE"]),
        (&["--initial", "q=1"], &["--initial", "`q`", "x, y"]),
        (&["--initial", "x=nan"], &["--initial", "finite"]),
        (&["--dt", "1e-12", "--duration", "10"], &["steps exceed"]),
        (&["--dt", "2e-3"], &["unstable", "rk4"]),
        (
            &["--dt", "1e-7", "--duration", "9"],
            &["needs about", "--sample-every"],
        ),
    ];
    for (extra, needles) in cases {
        let mut args = vec!["simulate", "--out", out];
        args.extend_from_slice(extra);
        assert_fails(&args, needles);
        assert!(!Path::new(out).exists(), "{extra:?}");
    }
    assert_fails(
        &[
            "simulate",
            "--out",
            dir.path().join("a.json").to_str().unwrap(),
        ],
        &["--out", ".csv or .npy"],
    );
    assert_fails(
        &["simulate", "--out", dir.path().to_str().unwrap()],
        &["--out"],
    );
    // The multibody model refuses what it cannot carry, by name.
    let spacecraft = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/spacecraft.toml");
    assert_fails(
        &[
            "simulate",
            spacecraft.to_str().unwrap(),
            "--nonlinear",
            "-q",
        ],
        &["--nonlinear", "appendages"],
    );
    let (code, stdout, _) = run(&[
        "simulate",
        "-q",
        "--excitation",
        "csv:x.csv",
        "--amplitude",
        "2",
    ]);
    assert_eq!(code, 1);
    assert!(stdout.is_empty());
}

#[test]
fn the_nonlinear_model_agrees_with_exudyn() {
    // Exudyn (a tool nobody here wrote) integrates the same rigid platform on six springs by
    // its own RK44 (crates/hexaflex/benches/exudyn_hexapod.py); after 4000 steps of the same
    // size both must hold the same pose to the integrators' round-off.
    if !common::python_imports(
        "the_nonlinear_model_agrees_with_exudyn",
        &["exudyn", "numpy"],
        "exudyn numpy",
    ) {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let analysis = dir.path().join("athena.json");
    std::fs::write(&analysis, ok(&["analyze", "-q", "--json"])).unwrap();
    let script =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../hexaflex/benches/exudyn_hexapod.py");
    let out = std::process::Command::new("python3")
        .arg(&script)
        .arg(&analysis)
        .args([
            "--steps", "4000", "--repeat", "1", "--input", "tx", "--json",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // Exudyn prints its own warnings on stdout (the inertia's triangle inequality): the JSON is
    // the last line.
    let stdout = String::from_utf8(out.stdout).unwrap();
    let exudyn: Value = serde_json::from_str(stdout.lines().last().unwrap_or_default()).unwrap();
    let step_s = num(&exudyn["step_s"]);
    let t = Table::parse(&ok(&[
        "simulate",
        "-q",
        "--nonlinear",
        "--input",
        "tx",
        "--amplitude",
        "0.01",
        "--dt",
        &format!("{step_s:e}"),
        "--duration",
        &format!("{:e}", 4000.0 * step_s),
        "--sample-every",
        "4000",
    ]));
    let last = t.rows.len() - 1;
    assert!((t.column("time_s")[last] - 4000.0 * step_s).abs() < 1e-12);
    let ours = t.six(last, &names(|d| d.to_string()));
    let theirs: Vec<f64> = (0..3)
        .map(|i| num(&exudyn["position_m"][i]))
        .chain((0..3).map(|i| num(&exudyn["rotation_rad"][i])))
        .collect();
    // The rotation about x and the y translation it couples with ring; the rest stays near 0.
    let scale = theirs.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    assert!(scale > 1e-9, "{theirs:?}");
    for i in 0..6 {
        assert!(
            (ours[i] - theirs[i]).abs() < 1e-6 * scale,
            "{}: {:e} vs Exudyn {:e}",
            DOFS[i],
            ours[i],
            theirs[i]
        );
    }
}

#[test]
fn the_strut_body_model_agrees_with_exudyn_s_constrained_model() {
    // Exudyn builds the same hexapod with twelve strut bodies as a constrained multibody model
    // (universal, prismatic and spherical joints; crates/hexaflex/benches/exudyn_hexapod_struts.py)
    // and integrates it by generalised-alpha, a second-order method: its small-motion
    // frequencies (by its own constraint projection) and its mass matrix must be the analysis's,
    // and its histories must converge on `simulate --nonlinear`'s (RKMK4, whose error at this
    // step is far below the others') at second order.
    if !common::python_imports(
        "the_strut_body_model_agrees_with_exudyn_s_constrained_model",
        &["exudyn", "numpy"],
        "exudyn numpy",
    ) {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("struts.toml");
    let athena = std::fs::read_to_string(common::example("athena.toml")).unwrap();
    std::fs::write(&model, athena + "\n[legs.strut]\nmass_ratio = 0.01\n").unwrap();
    let model = model.to_str().unwrap();
    let analysis = dir.path().join("struts.json");
    std::fs::write(&analysis, ok(&["analyze", "-q", "--json", model])).unwrap();
    let step_s = 1.0 / (200.0 * 399.7358);
    let history = dir.path().join("h.csv");
    ok(&[
        "simulate",
        "-q",
        "--nonlinear",
        model,
        "--input",
        "tx",
        "--dt",
        &format!("{step_s:e}"),
        "--duration",
        &format!("{:e}", 1000.0 * step_s),
        "--sample-every",
        "10",
        "--out",
        history.to_str().unwrap(),
    ]);
    let script =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../hexaflex/benches/exudyn_hexapod_struts.py");
    let exudyn = |divisor: f64| -> Value {
        let out = std::process::Command::new("python3")
            .arg(&script)
            .arg(&analysis)
            .args([
                "--model", model, "--input", "tx", "--steps", "10", "--repeat", "1",
            ])
            .args(["--dt", &format!("{:e}", step_s / divisor), "--json"])
            .arg("--compare")
            .arg(&history)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        // Exudyn prints its own lines on stdout: the JSON is the last one.
        let stdout = String::from_utf8(out.stdout).unwrap();
        serde_json::from_str(stdout.lines().last().unwrap_or_default()).unwrap()
    };
    let (half, quarter) = (exudyn(2.0), exudyn(4.0));
    assert!(num(&half["frequency_rel_to_analysis"]) < 1e-9, "{half}");
    assert!(num(&half["mass_matrix_rel_to_analysis"]) < 1e-12, "{half}");
    // y and rx ring after a tx impulse; the other DOFs stay at round-off.
    for dof in ["y", "rx"] {
        let (e2, e4) = (
            num(&half["history"]["max_difference_rel"][dof]),
            num(&quarter["history"]["max_difference_rel"][dof]),
        );
        assert!(e4 < 3e-4, "{dof}: {e4:e} of the peak at dt/4");
        assert!(
            (3.5..4.5).contains(&(e2 / e4)),
            "{dof}: errors {e2:e} at dt/2, {e4:e} at dt/4: not second order"
        );
    }
}
