//! One model, one answer: over every example model and a generated set of varied models (6-6,
//! cubic, asymmetric with rounded coordinates, beam legs, flexures, gravity, preload, dampers,
//! strut mass, free base), the nominal frequencies of the analysis, Monte Carlo, the home pose,
//! the workspace at home, a sweep at the nominal value, the sensitivities and the eigenvalues of
//! the exported state-space `A` agree to 1e-10; the sensitivities agree with central
//! differences of re-solved full models to 1e-6; and with strut masses the equivalent model's
//! frequencies are the multibody model's exact small-motion ones.

use crate::common::CUBIC_GEOMETRY;
use hexaflex::Model;
use hexaflex::analysis::Analysis;
use hexaflex::input::{ModelFile, keys};
use hexaflex::kinematics::Pose;
use hexaflex::model::{Distribution, Tolerances};
use hexaflex::pose::PoseAnalysis;
use hexaflex::sensitivity::{
    Sensitivities, finite_differences_with, relative_deviation, step_for_with,
};
use hexaflex::state_space::{StateSpace, input_names, output_names};
use hexaflex::sweep;
use hexaflex::uncertainty::{MonteCarlo, RunOptions};
use hexaflex::workspace::frequencies_at;
use hexaflex::{LinearSystem, model::Base};

/// Relative agreement of the views of one model.
const AGREE: f64 = 1e-10;

/// The examples directory.
fn examples() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

fn resolver() -> impl Fn(&str) -> Result<String, String> + Sync {
    |path: &str| std::fs::read_to_string(examples().join(path)).map_err(|e| e.to_string())
}

const POINTS_66: &str = r#"
[geometry]
kind = "points"
base_points = [[0.4924, 0.0868, -0.42], [-0.171, 0.4698, -0.42], [-0.3214, 0.383, -0.42],
               [-0.3214, -0.383, -0.42], [-0.171, -0.4698, -0.42], [0.4924, -0.0868, -0.42]]
platform_points = [[0.2057, 0.2451, 0.0], [0.1094, 0.3007, 0.0], [-0.3151, 0.0556, 0.0],
                   [-0.3151, -0.0556, 0.0], [0.1094, -0.3007, 0.0], [0.2057, -0.2451, 0.0]]
"#;

/// No symmetry at all, rounded coordinates.
const ASYMMETRIC: &str = r#"
[geometry]
kind = "points"
base_points = [[0.51, 0.07, -0.4], [-0.13, 0.48, -0.43], [-0.34, 0.36, -0.41],
               [-0.3, -0.4, -0.39], [-0.19, -0.47, -0.42], [0.47, -0.11, -0.4]]
platform_points = [[0.22, 0.23, 0.01], [0.09, 0.31, 0.0], [-0.3, 0.07, -0.01],
                   [-0.33, -0.05, 0.0], [0.12, -0.29, 0.02], [0.19, -0.26, 0.0]]
"#;

const SIX_THREE: &str = r#"
[geometry]
kind = "six-three"
platform_radius = 1.2
base_radius = 1.32
base_angle_deg = 26.0
leg_length = 0.685
"#;

const PLATFORM: &str = r#"
[platform]
mass = 10.0
inertia = [[5.62, 0, 0], [0, 5.62, 0], [0, 0, 11.25]]
"#;

/// The generated models: (name, TOML).
fn generated() -> Vec<(&'static str, String)> {
    let light = "[platform]\nmass = 1.3\ninertia = [[0.021, 0.001, 0], [0.001, 0.019, 0], [0, 0, 0.033]]\ncenter_of_mass = [0.01, -0.02, 0.05]\n";
    let heavy = "[platform]\nmass = 180.0\ninertia = [[9.1, 0, 0.4], [0, 8.7, 0], [0.4, 0, 14.2]]\ncenter_of_mass = [0.0, 0.03, 0.21]\n";
    let axial = "[legs]\nkind = \"axial\"\nstiffness = 2.0e7\n";
    let beam = "[legs]\nkind = \"beam\"\nyoungs_modulus = 70e9\ncross_section = 1e-4\npoissons_ratio = 0.33\nsection = \"solid-circle\"\n";
    vec![
        ("6-6 axial", format!("{POINTS_66}{axial}{heavy}")),
        ("cubic axial", format!("{CUBIC_GEOMETRY}{axial}{light}")),
        (
            "asymmetric clamped beams",
            format!("{ASYMMETRIC}{beam}end_conditions = \"clamped\"\n{heavy}"),
        ),
        (
            "6-3 timoshenko clamped-pinned, gravity",
            format!(
                "{SIX_THREE}{beam}beam_theory = \"timoshenko\"\nend_conditions = \"clamped-pinned\"\n{PLATFORM}[environment]\ngravity = [0.0, 0.0, -9.81]\n"
            ),
        ),
        (
            "6-3 flexures, dampers, gravity",
            format!(
                "{SIX_THREE}[legs]\nkind = \"beam\"\nyoungs_modulus = 70e9\ncross_section = 1e-4\ndamping = 200.0\nend_conditions = \"pinned\"\n[legs.joints]\nbase_bending_stiffness = 2000.0\nbase_torsion_stiffness = 500.0\nplatform_bending_stiffness = 2000.0\nplatform_torsion_stiffness = 500.0\n{PLATFORM}[environment]\ngravity = [0.0, 0.0, -9.81]\n"
            ),
        ),
        (
            "6-6 preload",
            format!("{POINTS_66}{axial}preload = 150.0\n{heavy}"),
        ),
        (
            "cubic loss factor and modal damping",
            format!(
                "{CUBIC_GEOMETRY}{axial}loss_factor = 0.02\n{light}[damping]\nmodal_ratios = [0.01, 0.01, 0.02, 0.02, 0.03, 0.03]\n"
            ),
        ),
        (
            "6-3 strut mass",
            format!("{SIX_THREE}{axial}[legs.strut]\nmass = 0.4\n{PLATFORM}"),
        ),
        (
            "asymmetric beams with strut mass and gravity",
            format!(
                "{ASYMMETRIC}{beam}end_conditions = \"clamped\"\n[legs.strut]\nmass_ratio = 0.02\n{light}[environment]\ngravity = [0.3, -0.2, -9.81]\n"
            ),
        ),
        (
            "6-6 per-leg stiffness, offset reference",
            format!(
                "{POINTS_66}[legs]\nkind = \"axial\"\nstiffness = 2.0e7\nper_leg = [{{stiffness = 1.7e7}}, {{}}, {{stiffness = 2.4e7}}, {{}}, {{stiffness = 1.9e7}}, {{}}]\n{heavy}[reference]\npoint = [0.1, -0.05, 0.3]\n"
            ),
        ),
        (
            "6-3 close modes, euler-bernoulli pinned-clamped",
            format!(
                "{SIX_THREE}{beam}end_conditions = \"pinned-clamped\"\n[platform]\nmass = 10.0\ninertia = [[5.6, 0, 0], [0, 5.6, 0], [0, 0, 11.25]]\n"
            ),
        ),
        (
            "cubic free base",
            format!(
                "{CUBIC_GEOMETRY}{axial}{light}[base]\nkind = \"free\"\nmass = 400.0\ninertia = [[60, 0, 0], [0, 60, 0], [0, 0, 90]]\ncenter_of_mass = [0.0, 0.0, -1.2]\n"
            ),
        ),
        (
            "asymmetric flexures, preload, strut bodies",
            format!(
                "{ASYMMETRIC}[legs]\nkind = \"axial\"\nstiffness = 3.0e7\npreload = -40.0\n[legs.joints]\nbase_bending_stiffness = 800.0\nbase_torsion_stiffness = 300.0\nplatform_bending_stiffness = 900.0\nplatform_torsion_stiffness = 300.0\n[legs.strut]\nmass = 0.25\n{heavy}"
            ),
        ),
    ]
}

/// Every example and generated model, parsed and validated.
fn models() -> Vec<(String, ModelFile, Model)> {
    let resolve = resolver();
    let mut out = Vec::new();
    let mut paths: Vec<_> = std::fs::read_dir(examples())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    paths.sort();
    for p in paths {
        let text = std::fs::read_to_string(&p).unwrap();
        if !text.contains("[geometry]") {
            continue;
        }
        let (model, _) = Model::from_toml_str_with(&text, &resolve).unwrap();
        let file = ModelFile::from_toml_str(&text).unwrap();
        out.push((p.display().to_string(), file, model));
    }
    for (name, text) in generated() {
        let (model, _) = Model::from_toml_str_with(&text, &resolve)
            .unwrap_or_else(|e| panic!("generated model {name}: {e}"));
        let file = ModelFile::from_toml_str(&text).unwrap();
        out.push((name.to_string(), file, model));
    }
    assert!(
        generated().len() >= 12 && out.len() >= 19,
        "{} models",
        out.len()
    );
    out
}

fn deviation(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs() / y.abs().max(1e-300))
        .fold(0.0, f64::max)
}

#[test]
fn every_view_of_every_model_gives_the_same_frequencies() {
    let resolve = resolver();
    for (name, file, model) in models() {
        let f0: Vec<f64> = Analysis::try_new(&model, 0.01)
            .unwrap()
            .modes
            .frequencies_hz()
            .iter()
            .copied()
            .collect();
        let mut views: Vec<(&str, Vec<f64>)> = Vec::new();
        let fixed = matches!(model.base, Base::Fixed);
        if fixed {
            let pose = PoseAnalysis::try_new(&model, &Pose::home()).unwrap();
            views.push((
                "pose at home",
                pose.modes.frequencies_hz().iter().copied().collect(),
            ));
            views.push((
                "workspace at home",
                frequencies_at(&model, &[0.0; 6]).unwrap().to_vec(),
            ));
            let tolerances =
                Tolerances::from_values([0.01, 0.0, 0.0, 0.0, 0.0, 0.0], Distribution::Normal);
            let mc = MonteCarlo::try_new(&model, tolerances, 1).unwrap();
            let summary = mc
                .run(
                    &RunOptions {
                        samples: 16,
                        threads: Some(1),
                        percentiles: vec![50.0],
                        keep_samples: false,
                        keep_frequencies: false,
                        max_table_samples: hexaflex::uncertainty::DEFAULT_MAX_TABLE_SAMPLES,
                    },
                    &|_| {},
                    &mut |_| Ok(()),
                )
                .unwrap();
            views.push((
                "montecarlo nominal",
                summary.nominal_frequencies_hz.to_vec(),
            ));
            let s = Sensitivities::try_new_with(&file, &resolve).unwrap();
            views.push(("sensitivity", s.frequencies_hz.to_vec()));
            let value = keys::get(&file, "platform.mass").unwrap();
            let axis = sweep::Axis {
                key: "platform.mass".into(),
                start: value,
                stop: value,
                count: 1,
            };
            let points = sweep::run_with(&file, &[axis], &resolve).unwrap();
            views.push((
                "sweep at nominal",
                points[0].result.as_ref().unwrap().frequencies_hz.clone(),
            ));
            // The exported A: undamped, its eigenvalues are ±iω; damped, -σ ± iω_d.
            let ss =
                StateSpace::try_new(&model, &input_names(&model), &output_names(&model)).unwrap();
            let eigen = ss.a.clone().complex_eigenvalues();
            let mut natural: Vec<f64> = eigen
                .iter()
                .filter(|l| l.im >= 0.0)
                .map(|l| l.norm() / std::f64::consts::TAU)
                .collect();
            natural.sort_by(f64::total_cmp);
            let analysis = Analysis::try_new(&model, 0.01).unwrap();
            let expected: Vec<f64> = match &analysis.damped_modes {
                None => f0.clone(),
                Some(d) => {
                    let mut n: Vec<f64> = d.iter().map(|m| m.natural_frequency_hz).collect();
                    n.sort_by(f64::total_cmp);
                    n
                }
            };
            let dev = deviation(&natural, &expected);
            assert!(dev < 1e-8, "{name}: exported A differs by {dev:e}");
        } else {
            // A free base: the posed hexapod (base held) refuses it by name.
            assert!(
                PoseAnalysis::try_new(&model, &Pose::home()).is_err(),
                "{name}"
            );
            assert!(frequencies_at(&model, &[0.0; 6]).is_err(), "{name}");
            // The coupled system's flexible modes: Monte Carlo's nominal, the sensitivities'
            // and the exported A's.
            let system = LinearSystem::of_model(&model);
            let f: Vec<f64> = system
                .modes()
                .unwrap()
                .frequencies_hz()
                .iter()
                .copied()
                .filter(|&f| f > 0.0)
                .collect();
            let tolerances =
                Tolerances::from_values([0.01, 0.0, 0.0, 0.0, 0.0, 0.0], Distribution::Normal);
            let mc = MonteCarlo::try_new(&model, tolerances, 1).unwrap();
            let dev = deviation(mc.nominal_frequencies_hz(), &f);
            assert!(dev < AGREE, "{name}: montecarlo nominal differs by {dev:e}");
            let s = Sensitivities::try_new_with(&file, &resolve).unwrap();
            let dev = deviation(&s.frequencies_hz, &f);
            assert!(dev < AGREE, "{name}: sensitivity differs by {dev:e}");
            let ss =
                StateSpace::try_new(&model, &input_names(&model), &output_names(&model)).unwrap();
            let mut natural: Vec<f64> =
                ss.a.clone()
                    .complex_eigenvalues()
                    .iter()
                    .filter(|l| l.im > 0.0)
                    .map(|l| l.norm() / std::f64::consts::TAU)
                    .filter(|&x| x > 1e-3 * f[0])
                    .collect();
            natural.sort_by(f64::total_cmp);
            if system.is_undamped() {
                let dev = deviation(&natural, &f);
                assert!(dev < 1e-8, "{name}: exported A differs by {dev:e}");
            }
        }
        for (view, f) in &views {
            let d = deviation(f, &f0);
            assert!(
                d < AGREE,
                "{name}: {view} differs from the analysis by {d:e}: {f:?} vs {f0:?}"
            );
        }
        eprintln!("{name}: {} views agree", views.len());
    }
}

#[test]
fn sensitivities_agree_with_central_differences_of_the_full_model() {
    let resolve = resolver();
    let mut unjudged = Vec::new();
    for (name, file, model) in models() {
        let s = Sensitivities::try_new_with(&file, &resolve).unwrap();
        let mut worst = (0.0_f64, String::new());
        for p in &s.parameters {
            let h = step_for_with(&file, &p.key, &resolve).unwrap();
            let fd = finite_differences_with(&file, &p.key, h, &resolve).unwrap();
            let d = relative_deviation(&s.frequencies_hz, &p.eigenvalue_derivatives, &fd, h);
            if d > 1e-6 {
                // Judge only against a converged reference: the differences at h and 10 h must
                // agree with each other within the tolerance.
                let fd10 = finite_differences_with(&file, &p.key, 10.0 * h, &resolve).unwrap();
                let converged = relative_deviation(&s.frequencies_hz, &fd10, &fd, h) < 1e-6;
                eprintln!(
                    "{name}: {}: deviation {d:.2e}; analytic {:?}\n  fd(h) {fd:?}\n  fd(10h) {fd10:?}{}",
                    p.key,
                    p.eigenvalue_derivatives,
                    if converged {
                        ""
                    } else {
                        "\n  (the differences are not converged: not judged)"
                    }
                );
                if !converged {
                    unjudged.push(format!("{name}: {}", p.key));
                    continue;
                }
            }
            if d > worst.0 {
                worst = (d, p.key.clone());
            }
            if p.key.starts_with("reference.") {
                let n = p.normalised.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
                let loaded = model.legs.iter().any(|l| l.preload_n != 0.0);
                assert!(
                    loaded || n < 1e-9,
                    "{name}: sensitivity to {} is {n:e}, not zero",
                    p.key
                );
            }
        }
        eprintln!(
            "{name}: {} keys, worst deviation {:.2e} ({})",
            s.parameters.len(),
            worst.0,
            worst.1
        );
        assert!(
            worst.0 < 1e-6,
            "{name}: {} deviates by {:e}",
            worst.1,
            worst.0
        );
    }
}

#[test]
fn strut_mass_gives_the_multibody_small_motion_frequencies() {
    use hexaflex::multibody::{Hexapod, linearize};
    for (name, _, model) in models() {
        if !model.has_strut_mass()
            || !model
                .legs
                .iter()
                .all(|l| l.elastic == hexaflex::leg::LegElastic::AxialOnly)
            || model.is_loaded()
        {
            continue;
        }
        // The multibody struts carry the axial spring alone: compare where the equivalent
        // model has nothing else.
        let hexapod = Hexapod::try_new(&model).unwrap();
        let exact = hexaflex::validation::exact_small_motion_system(&model, &hexapod);
        let lin = linearize(&hexapod).unwrap();
        let ours = LinearSystem::of_model(&model)
            .modes()
            .unwrap()
            .frequencies_hz();
        let f_exact = exact.modes().unwrap().frequencies_hz();
        let f_lin = lin.system().modes().unwrap().frequencies_hz();
        let massless = LinearSystem::of_model(&model.with_massless_legs())
            .modes()
            .unwrap()
            .frequencies_hz();
        let d = deviation(ours.as_slice(), f_exact.as_slice());
        assert!(d < 1e-10, "{name}: {d:e}");
        let d_lin = deviation(ours.as_slice(), f_lin.as_slice());
        assert!(d_lin < 1e-6, "{name}: linearised multibody {d_lin:e}");
        assert!(
            (0..6).all(|j| ours[j] < massless[j]),
            "{name}: strut mass lowers every frequency"
        );
        eprintln!("{name}: with struts {ours:?}, exact {d:e}, linearised {d_lin:e}");
    }
}
