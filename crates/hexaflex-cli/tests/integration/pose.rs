//! `hexaflex pose`, `forward` and `workspace` through the command line: values against
//! independent computations from the model's points, and every kind of bad input (a pose
//! beyond the stroke, a singular pose, forward kinematics that does not converge, malformed
//! options) as one clear error line.

use crate::common;

use std::path::PathBuf;

use assert_cmd::Command;
use common::{assert_fails, json, run};
use serde_json::Value;

const ATHENA: &str = include_str!("../../../../examples/athena.toml");

/// The paper's model with a stroke, in a temporary file.
fn with_stroke(dir: &tempfile::TempDir) -> PathBuf {
    let path = dir.path().join("stroke.toml");
    std::fs::write(
        &path,
        ATHENA.replace(
            "cross_section = 1e-4 ",
            "stroke = [-0.01, 0.01]\ncross_section = 1e-4 ",
        ),
    )
    .unwrap();
    path
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn home_pose_stiffness_is_analyzes() {
    let pose = json(&["pose", "-q", "--json"]);
    let analyze = json(&["analyze", "-q", "--json"]);
    assert_eq!(pose["stiffness"], analyze["stiffness"]);
    assert_eq!(pose["frequencies_hz"], analyze["frequencies_hz"]);
}

#[test]
fn leg_lengths_at_a_pose_are_the_distances_between_the_moved_points() {
    let pose = json(&[
        "pose",
        "-q",
        "--json",
        "--translation=0.004,-0.002,0.003",
        "--rotation-deg=0,0,1.5",
    ]);
    let analyze = json(&["analyze", "-q", "--json"]);
    let base = analyze["geometry"]["base_points"].as_array().unwrap();
    let platform = analyze["geometry"]["platform_points"].as_array().unwrap();
    let lengths = floats(&pose["leg_lengths_m"]);
    let (s, c) = 1.5f64.to_radians().sin_cos();
    for i in 0..6 {
        let p = floats(&platform[i]);
        let b = floats(&base[i]);
        // A rotation of 1.5 deg about z through the origin (the reference point), then t.
        let moved = [
            c * p[0] - s * p[1] + 0.004,
            s * p[0] + c * p[1] - 0.002,
            p[2] + 0.003,
        ];
        let l = ((moved[0] - b[0]).powi(2) + (moved[1] - b[1]).powi(2) + (moved[2] - b[2]).powi(2))
            .sqrt();
        assert!((lengths[i] - l).abs() < 1e-14, "leg {}", i + 1);
    }
    assert_eq!(floats(&pose["rotation_deg"])[2], 1.5);
    assert_ne!(pose["stiffness"], analyze["stiffness"]);
}

#[test]
fn forward_returns_the_pose_that_pose_commands() {
    let pose = json(&[
        "pose",
        "-q",
        "--json",
        "--translation=-0.003,0.001,0.002",
        "--rotation-deg=0.4,-0.3,0.8",
    ]);
    let lengths: Vec<String> = floats(&pose["leg_lengths_m"])
        .iter()
        .map(|l| format!("{l:e}"))
        .collect();
    let fwd = json(&[
        "forward",
        "-q",
        "--json",
        "--leg-lengths",
        &lengths.join(","),
    ]);
    let t = floats(&fwd["translation"]);
    let r = floats(&fwd["rotation_deg"]);
    for (a, b) in t.iter().zip([-0.003, 0.001, 0.002]) {
        assert!((a - b).abs() < 1e-12, "{t:?}");
    }
    for (a, b) in r.iter().zip([0.4, -0.3, 0.8]) {
        assert!((a - b).abs() < 1e-12f64.to_degrees(), "{r:?}");
    }
    let iterations = fwd["iterations"].as_u64().unwrap();
    assert!((2..10).contains(&iterations), "{iterations}");
}

#[test]
fn a_pose_beyond_the_stroke_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let model = with_stroke(&dir);
    let m = model.to_str().unwrap();
    assert_fails(
        &["pose", m, "--translation=0,0,0.02"],
        &[
            "pose is unreachable",
            "leg 1 beyond its stroke",
            "[-0.01, 0.01] m",
        ],
    );
    // Within the stroke it works.
    assert_eq!(run(&["pose", m, "--translation=0,0,0.005"]).0, 0);
}

#[test]
fn a_singular_pose_is_an_error() {
    // The platform lowered into the base plane: every leg lies flat.
    assert_fails(
        &["pose", "-q", "--translation=0,0,-0.6112522926252507"],
        &["singular configuration", "translation along z"],
    );
}

#[test]
fn forward_kinematics_that_does_not_converge_is_an_error() {
    assert_fails(
        &[
            "forward",
            "-q",
            "--leg-lengths",
            "0.685,0.685,0.685,0.685,0.685,1.5",
        ],
        &[
            "forward kinematics did not converge after",
            "iteration(s)",
            "residual",
        ],
    );
    assert_fails(
        &[
            "forward",
            "-q",
            "--leg-lengths",
            "0.685,0.685,0.685,0.685,0.685,0.7",
            "--max-iterations",
            "1",
        ],
        &["did not converge after 1 iteration(s)"],
    );
}

#[test]
fn forward_with_a_length_beyond_the_stroke_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let model = with_stroke(&dir);
    assert_fails(
        &[
            "forward",
            model.to_str().unwrap(),
            "--leg-lengths",
            "0.685,0.685,0.7,0.685,0.685,0.685",
        ],
        &["--leg-lengths", "leg 3 beyond its stroke"],
    );
}

#[test]
fn malformed_options_name_the_option() {
    for (args, needle) in [
        (
            vec!["pose", "--translation", "1,2"],
            "expected 3 comma-separated numbers",
        ),
        (
            vec!["pose", "--rotation-deg", "1,x,2"],
            "`x` is not a number",
        ),
        (vec!["forward", "--leg-lengths", "1,2,3"], "expected 6"),
        (
            vec!["workspace", "--z", "0:1:1"],
            "count must be at least 2",
        ),
    ] {
        let (code, stdout, stderr) = run(&args);
        assert_eq!(code, 2, "{stderr}");
        assert!(stdout.is_empty());
        let first = stderr.lines().next().unwrap();
        assert!(first.starts_with("error: invalid value"), "{first}");
        assert!(first.contains(needle), "{first}");
        assert!(first.contains(&format!("'{}", args[1])), "{first}");
    }
}

#[test]
fn workspace_csv_has_one_row_per_pose_and_the_json_agrees_with_pose() {
    let dir = tempfile::tempdir().unwrap();
    let model = with_stroke(&dir);
    let m = model.to_str().unwrap();
    let csv_path = dir.path().join("map.csv");
    let (code, _, stderr) = run(&[
        "workspace",
        m,
        "--z=-0.015:0.015:4",
        "--rx-deg=-1:1:3",
        "--format",
        "csv",
        "--out",
        csv_path.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let csv = std::fs::read_to_string(&csv_path).unwrap();
    let rows: Vec<&str> = csv.lines().collect();
    assert!(rows[0].starts_with("x_m,y_m,z_m,rx_deg,ry_deg,rz_deg,reachable,f1_hz"));
    assert_eq!(rows.len(), 1 + 12);
    // z = ±15 mm is beyond the ±10 mm stroke.
    assert!(rows[1].contains(",false,") && rows[1].contains("beyond its stroke"));
    let map = json(&[
        "workspace",
        m,
        "--z=-0.015:0.015:4",
        "--rx-deg=-1:1:3",
        "--format",
        "json",
    ]);
    assert_eq!(map["poses"], 12);
    // Only z = ±5 mm without tilt: rx = ±1 deg moves the platform points (1.2 m out) by
    // ±21 mm vertically, beyond the stroke.
    assert_eq!(map["reachable"], 2);
    // The worst grid pose's frequency is what `pose` gives there.
    let worst = &map["grid_worst"];
    let t = floats(&worst["translation"]);
    let r = floats(&worst["rotation_deg"]);
    let pose = json(&[
        "pose",
        m,
        "--json",
        &format!("--translation={:e},{:e},{:e}", t[0], t[1], t[2]),
        &format!("--rotation-deg={:e},{:e},{:e}", r[0], r[1], r[2]),
    ]);
    assert_eq!(pose["frequencies_hz"][0], map["grid_worst_hz"]);
    let search = map["worst_case"]["frequency_hz"].as_f64().unwrap();
    assert!(search <= map["grid_worst_hz"].as_f64().unwrap());
}

#[test]
fn a_workspace_with_nothing_reachable_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let model = with_stroke(&dir);
    assert_fails(
        &["workspace", model.to_str().unwrap(), "--z=0.02:0.03:3"],
        &["no pose of the grid is reachable", "beyond its stroke"],
    );
    assert_fails(
        &["workspace", "-q", "--mode", "7"],
        &["mode 7 does not exist"],
    );
    assert_fails(
        &[
            "workspace",
            "-q",
            "--x=0:1:1000",
            "--y=0:1:1000",
            "--z=0:1:1000",
        ],
        &["more than the 1000000 allowed"],
    );
}

/// The README's output blocks of this feature's commands (`pose`, `forward`, `workspace`,
/// `spacecraft`, `check`) are what the commands print today.
#[test]
fn readme_blocks_show_the_current_output() {
    let readme = include_str!("../../../../README.md");
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    for marker in [
        "pose-output",
        "forward-output",
        "workspace-output",
        "spacecraft-output",
        "check-output",
    ] {
        let start_tag = format!("<!-- {marker}:start -->\n```text\n$ hexaflex ");
        let start = readme.find(&start_tag).expect(marker) + start_tag.len();
        let end = readme
            .find(&format!("```\n<!-- {marker}:end -->"))
            .expect(marker);
        let (command, shown) = readme[start..end].split_once('\n').unwrap();
        let out = Command::cargo_bin("hexaflex")
            .unwrap()
            .current_dir(root)
            .args(command.split_whitespace())
            .output()
            .unwrap();
        assert!(out.status.success(), "{marker}");
        assert_eq!(
            shown.trim_end(),
            String::from_utf8(out.stdout).unwrap().trim_end(),
            "regenerate the README block {marker} from `hexaflex {command}`"
        );
    }
}
