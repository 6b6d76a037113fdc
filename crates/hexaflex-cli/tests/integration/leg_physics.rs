//! `hexaflex analyze` with leg physics beyond the axial term: the shipped examples, the JSON
//! keys for damping, gravity and the contributions, and one test per class of bad input (each
//! a one-line error naming the key, exit status 1, nothing on stdout).

use std::path::{Path, PathBuf};

use assert_cmd::Command;
use serde_json::Value;

const ATHENA: &str = include_str!("../../../../examples/athena.toml");
const LEG_MODES: &str = include_str!("../../../../examples/athena_leg_modes.toml");
const MODAL_MODEL: &str = include_str!("../../../../examples/athena_modal_summary.toml");

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

/// Runs `hexaflex analyze` with the given arguments.
fn run(args: &[&str]) -> (i32, String, String) {
    let out = Command::cargo_bin("hexaflex")
        .unwrap()
        .arg("analyze")
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

/// Writes the files (name, text) into a temporary directory and analyses the first.
fn analyze_files(files: &[(&str, &str)], extra: &[&str]) -> (i32, String, String) {
    let dir = tempfile::tempdir().unwrap();
    for (name, text) in files {
        std::fs::write(dir.path().join(name), text).unwrap();
    }
    let model = dir.path().join(files[0].0);
    let mut args = vec![model.to_str().unwrap()];
    args.extend_from_slice(extra);
    run(&args)
}

fn json_of(path: &Path) -> Value {
    let (code, stdout, stderr) = run(&[path.to_str().unwrap(), "--json", "--quiet"]);
    assert_eq!(code, 0, "{stderr}");
    serde_json::from_str(&stdout).unwrap()
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap()
}

/// Asserts a clean failure: exit 1, nothing on stdout, one error line containing every needle.
fn assert_fails(files: &[(&str, &str)], needles: &[&str]) {
    let (code, stdout, stderr) = analyze_files(files, &[]);
    assert_eq!(code, 1, "stderr: {stderr}");
    assert!(stdout.is_empty(), "stdout: {stdout}");
    let errors: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(errors.len(), 1, "stderr: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    for n in needles {
        assert!(errors[0].contains(n), "`{n}` not in `{}`", errors[0]);
    }
}

/// The paper's model with its `[legs]` table replaced.
fn athena_legs(legs: &str) -> String {
    let start = ATHENA.find("[legs]").unwrap();
    let end = ATHENA.find("[platform]").unwrap();
    format!("{}{legs}\n\n{}", &ATHENA[..start], &ATHENA[end..])
}

const BEAM: &str = "[legs]\nkind = \"beam\"\nyoungs_modulus = 70e9\ncross_section = 1e-4";

#[test]
fn the_modal_summary_example_gives_the_beams_axial_stiffness() {
    let modal = json_of(&examples().join("athena_modal_summary.toml"));
    let beam = json_of(&examples().join("athena.toml"));
    for i in 0..6 {
        let a = num(&modal["leg_stiffness_n_per_m"][i]);
        let b = num(&beam["leg_stiffness_n_per_m"][i]);
        assert!((a / b - 1.0).abs() < 1e-9, "{a} vs {b}");
        assert!((b / 1.0219e7 - 1.0).abs() < 5e-5);
        let summary = &modal["leg_physics"][i]["modal_summary"];
        assert_eq!(summary["mode"], 6);
        assert_eq!(num(&summary["retained_fraction"]), 1.0);
    }
    for j in 0..6 {
        let a = num(&modal["frequencies_hz"][j]);
        let b = num(&beam["frequencies_hz"][j]);
        assert!((a / b - 1.0).abs() < 1e-9, "{a} vs {b}");
    }
}

#[test]
fn the_ground_test_example_reports_damping_gravity_and_contributions() {
    let v = json_of(&examples().join("athena_ground_test.toml"));
    let c = v["damping_matrix"].as_array().unwrap();
    assert_eq!(c.len(), 6);
    // Six equal dampers along the legs: C_zz = 6 c u_z².
    let gamma = num(&v["geometry"]["derived"]["leg_angle_deg"]).to_radians();
    assert!((num(&c[2][2]) / (6.0 * 200.0 * gamma.cos().powi(2)) - 1.0).abs() < 1e-12);
    let modes = v["damped_modes"].as_array().unwrap();
    assert_eq!(modes.len(), 6);
    for (m, f) in modes.iter().zip(v["frequencies_hz"].as_array().unwrap()) {
        let zeta = num(&m["damping_ratio"]);
        assert!(zeta > 0.0 && zeta < 0.05, "{zeta}");
        // ω_d = ω_n √(1 - ζ²), and ω_n is the undamped frequency to within the damping's
        // non-proportional part.
        assert!((num(&m["natural_frequency_hz"]) / num(f) - 1.0).abs() < 1e-6);
        assert!(num(&m["frequency_hz"]) < num(&m["natural_frequency_hz"]));
        assert!(num(&m["decay_rate"]) > 0.0);
    }
    for case in v["impulse_responses"].as_array().unwrap() {
        for out in case["outputs"].as_array().unwrap() {
            for t in out["terms"].as_array().unwrap() {
                assert!(num(&t["decay_rate"]) > 0.0, "{t}");
            }
        }
    }
    let g = &v["gravity"];
    assert_eq!(num(&g["gravity_m_per_s2"][2]), -9.81);
    for t in g["ground_leg_tensions_n"].as_array().unwrap() {
        assert!((num(t) + 98.1 / (6.0 * gamma.cos())).abs() < 1e-9, "{t}");
    }
    for d in g["flight_minus_ground_hz"].as_array().unwrap() {
        // The unloaded legs stiffen the modes; the relaxed 0 g pose may move one either way.
        assert!(num(d).abs() < 0.01, "{d}");
    }
    let fc = &v["frequency_contributions"];
    for j in 0..6 {
        let total = num(&fc["axial_hz"][j])
            + num(&fc["bending_hz"][j])
            + num(&fc["joints_hz"][j])
            + num(&fc["preload_hz"][j]);
        assert!((total / num(&v["frequencies_hz"][j]) - 1.0).abs() < 1e-12);
        assert!(num(&fc["joints_hz"][j]) > 0.0);
        assert!(num(&fc["preload_hz"][j]) < 0.0);
    }
    // The text report has the sections.
    let (code, text, _) = run(&[
        examples().join("athena_ground_test.toml").to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 0);
    for section in [
        "Leg physics",
        "Ground test",
        "Stiffness contributions",
        "Damped modes",
        "decay 1/s",
    ] {
        assert!(text.contains(section), "no `{section}` in\n{text}");
    }
}

#[test]
fn clamped_beams_add_bending_and_modal_damping_is_exact() {
    let v = json_of(&examples().join("athena_clamped_beams.toml"));
    let fc = &v["frequency_contributions"];
    for j in 0..6 {
        let bending = num(&fc["bending_hz"][j]);
        assert!(
            bending > 0.0 && bending / num(&fc["axial_hz"][j]) < 2e-3,
            "{bending}"
        );
        assert!((num(&v["damped_modes"][j]["damping_ratio"]) - 0.01).abs() < 1e-12);
    }
    // Classical damping: no cosine parts.
    assert!(
        !serde_json::to_string(&v["impulse_responses"])
            .unwrap()
            .contains("cos_amplitude")
    );
}

#[test]
fn the_paper_case_json_has_no_damping_keys() {
    let v = json_of(&examples().join("athena.toml"));
    assert!(v.get("damping_matrix").is_none() && v.get("damped_modes").is_none());
    assert!(v.get("gravity").is_none());
    let text = serde_json::to_string(&v["impulse_responses"]).unwrap();
    assert!(!text.contains("decay_rate"));
    assert!(
        v["frequency_contributions"]["bending_hz"]
            .as_array()
            .unwrap()
            .iter()
            .all(|x| num(x) == 0.0)
    );
}

#[test]
fn a_leg_matrix_that_is_not_symmetric_positive_semi_definite() {
    let row = |i: usize, d: f64| {
        let mut r = [0.0; 6];
        r[i] = d;
        format!("{r:?}")
    };
    let mut rows: Vec<String> = (0..6).map(|i| row(i, 1e6)).collect();
    rows[0] = "[1e6, 5e5, 0.0, 0.0, 0.0, 0.0]".into();
    let legs = format!("[legs]\nkind = \"matrix\"\nmatrix = [{}]", rows.join(", "));
    assert_fails(
        &[("m.toml", &athena_legs(&legs))],
        &["legs.matrix", "not symmetric"],
    );
    let mut rows: Vec<String> = (0..6).map(|i| row(i, 1e6)).collect();
    rows[4] = row(4, -3.0);
    let legs = format!("[legs]\nkind = \"matrix\"\nmatrix = [{}]", rows.join(", "));
    assert_fails(
        &[("m.toml", &athena_legs(&legs))],
        &["legs.matrix", "not positive semi-definite", "line"],
    );
}

#[test]
fn a_modal_summary_with_fractions_above_one_or_a_bad_generalised_mass() {
    let bad = LEG_MODES.replace(
        "effective_mass_fraction = [0, 0, 1.0, 0, 0, 0]",
        "effective_mass_fraction = [0, 0, 1.3, 0, 0, 0]",
    );
    assert_fails(
        &[("m.toml", MODAL_MODEL), ("athena_leg_modes.toml", &bad)],
        &[
            "legs.modal_summary",
            "athena_leg_modes.toml",
            "modes[5].effective_mass_fraction[2]",
            "cannot exceed 1",
        ],
    );
    let bad = LEG_MODES.replacen("generalized_mass = 1.0", "generalized_mass = -1.0", 1);
    assert_fails(
        &[("m.toml", MODAL_MODEL), ("athena_leg_modes.toml", &bad)],
        &[
            "legs.modal_summary",
            "modes[0].generalized_mass",
            "must be positive",
        ],
    );
    assert_fails(
        &[("m.toml", MODAL_MODEL)],
        &["legs.modal_summary", "cannot read"],
    );
}

#[test]
fn a_damping_ratio_outside_zero_to_one() {
    for (ratios, index) in [
        ("[0.01, 0.01, 1.0, 0.01, 0.01, 0.01]", 2),
        ("[-0.1, 0, 0, 0, 0, 0]", 0),
    ] {
        let text = format!("{ATHENA}\n[damping]\nmodal_ratios = {ratios}\n");
        assert_fails(
            &[("m.toml", &text)],
            &[&format!("damping.modal_ratios[{index}]"), "[0, 1)"],
        );
    }
    let text = format!("{ATHENA}\n[damping]\nmodal_ratios = [0.01]\n");
    assert_fails(&[("m.toml", &text)], &["damping.modal_ratios", "6 entries"]);
    let legs = format!("{BEAM}\nloss_factor = 2.5");
    assert_fails(
        &[("m.toml", &athena_legs(&legs))],
        &["legs.loss_factor", "[0, 2)"],
    );
}

#[test]
fn a_compressive_preload_beyond_the_euler_load() {
    // Solid round rods clamped at both ends: P = 4 π² E I / l², I = A² / (4π).
    let p_cr = 4.0 * std::f64::consts::PI.powi(2) * 70e9 * (1e-8 / (4.0 * std::f64::consts::PI))
        / 0.685f64.powi(2);
    let legs = format!(
        "{BEAM}\nsection = \"solid-circle\"\npoissons_ratio = 0.33\npreload = {}",
        -1.01 * p_cr
    );
    let (code, _, stderr) = analyze_files(&[("m.toml", &athena_legs(&legs))], &[]);
    assert_eq!(code, 1);
    assert!(
        stderr.contains("legs.preload") && stderr.contains("clamped-clamped"),
        "{stderr}"
    );
    // The message states the buckling load.
    let stated: f64 = stderr
        .split("Euler buckling load ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no buckling load in {stderr}"));
    assert!((stated / p_cr - 1.0).abs() < 1e-6, "{stated} vs {p_cr}");
    // Just below it, the model is accepted (with a warning that preloads need an external wrench).
    let legs = format!(
        "{BEAM}\nsection = \"solid-circle\"\npoissons_ratio = 0.33\npreload = {}",
        -0.5 * p_cr
    );
    let (code, _, stderr) = analyze_files(&[("m.toml", &athena_legs(&legs))], &[]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stderr.contains("legs.preload") && stderr.contains("statically determinate"));
}

#[test]
fn bad_joints_and_end_conditions() {
    let legs = format!("{BEAM}\n[legs.joints]\nbase_bending_stiffness = -5.0");
    assert_fails(
        &[("m.toml", &athena_legs(&legs))],
        &["legs.joints.base_bending_stiffness", "must not be negative"],
    );
    let legs = format!("{BEAM}\n[legs.joints]\nbase_bend = 5.0");
    assert_fails(
        &[("m.toml", &athena_legs(&legs))],
        &["legs.joints.base_bend", "unknown field"],
    );
    // A strut that is rigid in bending, clamped at both ends, could not move sideways.
    let legs = format!("{BEAM}\nend_conditions = \"clamped\"");
    assert_fails(
        &[("m.toml", &athena_legs(&legs))],
        &["legs.end_conditions", "cannot deform"],
    );
    // A per-leg matrix names its leg.
    let per_leg = "per_leg = [{}, {}, {}, { kind = \"matrix\", matrix = [[1, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0], [0, 0, -1, 0, 0, 0], [0, 0, 0, 1, 0, 0], [0, 0, 0, 0, 1, 0], [0, 0, 0, 0, 0, 1]] }, {}, {}]";
    let legs = format!("{BEAM}\n{per_leg}");
    assert_fails(
        &[("m.toml", &athena_legs(&legs))],
        &["legs.per_leg[3].matrix", "not positive semi-definite"],
    );
}

#[test]
fn gravity_on_a_free_base_is_refused() {
    let text = format!(
        "{ATHENA}\n[base]\nkind = \"free\"\nmass = 1000.0\ninertia = [[500, 0, 0], [0, 500, 0], [0, 0, 800]]\n[environment]\ngravity = [0, 0, -9.81]\n"
    );
    assert_fails(&[("m.toml", &text)], &["environment.gravity", "free fall"]);
}

#[test]
fn the_readme_shows_the_current_leg_physics_output() {
    let readme = include_str!("../../../../README.md");
    let marker = "<!-- leg-physics-output:start -->\n```text\n";
    let start = readme.find(marker).expect("start marker") + marker.len();
    let end = readme
        .find("```\n<!-- leg-physics-output:end -->")
        .expect("end marker");
    let (code, text, _) = run(&[
        examples().join("athena_ground_test.toml").to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 0);
    // Each block of the excerpt is a section of the output, verbatim.
    for block in readme[start..end].split("\n\n") {
        assert!(
            text.contains(block.trim_end()),
            "regenerate the README block from `hexaflex analyze examples/athena_ground_test.toml`:\n{block}"
        );
    }
}
