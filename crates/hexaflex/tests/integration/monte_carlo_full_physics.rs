//! Monte Carlo's fast path on the whole model: beam legs (anisotropic Timoshenko sections,
//! every end condition), flexure joints, a given leg matrix, strut masses, preloads and
//! gravity, on a 6-6 hexapod with rounded, asymmetric coordinates (not the paper's). Each
//! toleranced sample's frequencies from the batched fast path agree with the general path's
//! (the as-built model assembled by `assembled.rs`, solved by `modes.rs`) to 1e-12 relative,
//! sample by sample, and a run's statistics do not depend on the number of threads.

use hexaflex::Model;
use hexaflex::fast::LANES;
use hexaflex::model::Tolerances;
use hexaflex::uncertainty::general::GeneralPath;
use hexaflex::uncertainty::{MonteCarlo, RunOptions, Summary};

const GEOMETRY: &str = r#"
[geometry]
kind = "points"
base_points = [
  [0.3029, -0.1471, -0.3118],
  [0.3359, -0.0241, -0.3118],
  [-0.0239, 0.3359, -0.3118],
  [-0.1471, 0.3029, -0.3118],
  [-0.2788, -0.1888, -0.3118],
  [-0.1888, -0.2788, -0.3118],
]
platform_points = [
  [0.1888, 0.2788, 0.0000],
  [0.0241, -0.3359, 0.0000],
  [-0.3359, 0.0241, 0.0000],
  [0.2788, 0.1888, 0.0000],
  [0.1471, -0.3029, 0.0000],
  [-0.3029, 0.1471, 0.0000],
]
[platform]
mass = 12.0
inertia = [[0.27, 0.01, 0], [0.01, 0.29, -0.005], [0, -0.005, 0.54]]
center_of_mass = [0.0005, -0.002, 0.08]
[reference]
point = [0.01, 0.0, 0.02]
"#;

/// Every tolerance, the leg terms' included (relative ones of a few per cent).
const TOLERANCES: [f64; 6] = [0.02, 1e-4, 1e-4, 0.01, 0.002, 1e-3];
const LEG_TERM_TOLERANCES: [f64; 4] = [0.05, 0.05, 0.05, 5.0];

/// `(name, [legs] and the rest)`.
const MODELS: [(&str, &str); 8] = [
    (
        "clamped anisotropic Timoshenko beams",
        r#"[legs]
kind = "beam"
youngs_modulus = 70e9
cross_section = 2e-4
shear_modulus = 26e9
second_moment_x = 4e-9
second_moment_y = 2.5e-9
torsion_constant = 6e-9
beam_theory = "timoshenko"
shear_coefficient = 0.85
end_conditions = "clamped"
"#,
    ),
    (
        "rigid struts between flexures",
        r#"[legs]
kind = "beam"
youngs_modulus = 70e9
cross_section = 2e-4
end_conditions = "pinned"
[legs.joints]
base_bending_stiffness = 2000.0
base_torsion_stiffness = 500.0
platform_bending_stiffness = 1500.0
platform_torsion_stiffness = 300.0
"#,
    ),
    (
        "beams clamped at the base on a platform flexure",
        r#"[legs]
kind = "beam"
youngs_modulus = 70e9
cross_section = 2e-4
poissons_ratio = 0.33
section = "solid-circle"
end_conditions = "clamped-pinned"
[legs.joints]
platform_bending_stiffness = 800.0
"#,
    ),
    (
        "per-leg end conditions",
        r#"[legs]
kind = "beam"
youngs_modulus = 70e9
cross_section = 2e-4
poissons_ratio = 0.33
section = "solid-circle"
beam_theory = "euler-bernoulli"
end_conditions = "clamped"
per_leg = [{ end_conditions = "pinned-clamped" }, {}, { end_conditions = "pinned" }, {}, { end_conditions = "clamped-pinned" }, {}]
"#,
    ),
    (
        "a given leg matrix",
        r#"[legs]
kind = "matrix"
matrix = [
  [3.0e4, 0, 0, 0, 2.0e3, 0],
  [0, 2.5e4, 0, -1.5e3, 0, 0],
  [0, 0, 1.1e7, 0, 0, 0],
  [0, -1.5e3, 0, 120.0, 0, 0],
  [2.0e3, 0, 0, 0, 150.0, 0],
  [0, 0, 0, 0, 0, 80.0],
]
"#,
    ),
    (
        "axial legs, preloads only from the tolerance",
        r#"[legs]
kind = "axial"
stiffness = 1.2e7
"#,
    ),
    (
        "axial legs with strut masses",
        r#"[legs]
kind = "axial"
stiffness = 1.2e7
[legs.strut]
mass = 0.4
"#,
    ),
    (
        "preloaded beams under tilted gravity, with strut masses",
        r#"[legs]
kind = "beam"
youngs_modulus = 70e9
cross_section = 2e-4
poissons_ratio = 0.33
section = "solid-circle"
end_conditions = "clamped"
preload = 200.0
[legs.strut]
mass = 0.3
[environment]
gravity = [0.5, -0.3, -9.81]
"#,
    ),
];

fn model(legs: &str) -> Model {
    Model::from_toml_str(&format!("name = \"test\"\n{GEOMETRY}{legs}"))
        .unwrap()
        .0
}

fn tolerances() -> Tolerances {
    Tolerances::from_values(TOLERANCES, Default::default()).with_leg_terms(LEG_TERM_TOLERANCES)
}

#[test]
fn every_sample_agrees_with_the_general_path_to_1e_12() {
    for (name, legs) in MODELS {
        let model = model(legs);
        let mc = MonteCarlo::try_new(&model, tolerances(), 5).unwrap();
        let fast = mc.fast_model().unwrap();
        assert!(fast.is_full(), "{name}: not on the full fast path");
        let general = GeneralPath::new(&model);
        let mut worst = 0.0_f64;
        let mut solved = 0;
        for batch in 0..40u64 {
            let parts: Vec<_> = (0..LANES as u64)
                .map(|l| mc.sampler().draw(batch * LANES as u64 + l))
                .collect();
            let lanes = std::array::from_fn(|l| parts[l].1.is_ok().then_some(&parts[l].0));
            let got = fast.solve_lanes(lanes);
            let want = general.solve_lanes(fast.assembler(), lanes);
            let quick = fast.frequencies_lanes(lanes);
            for l in 0..LANES {
                if lanes[l].is_none() {
                    continue;
                }
                crate::common::assert_same_frequencies_without_shapes(&quick, &got, l, name);
                assert_eq!(got.status(l), Ok(()), "{name}: sample {batch}/{l}");
                assert_eq!(want[l].status, Ok(()), "{name}: sample {batch}/{l}");
                let (f, g) = (got.frequencies_hz(l), want[l].frequencies_hz);
                for j in 0..6 {
                    worst = worst.max((f[j] / g[j] - 1.0).abs());
                }
                solved += 1;
            }
        }
        assert!(solved > 300, "{name}: {solved} samples");
        assert!(worst < 1e-12, "{name}: relative difference {worst:e}");
    }
}

#[test]
fn the_nominal_model_is_analyzes() {
    for (name, legs) in MODELS {
        let model = model(legs);
        let mc = MonteCarlo::try_new(&model, tolerances(), 1).unwrap();
        let fast = mc.fast_model().unwrap();
        let nominal = fast.solve(fast.nominal());
        let a = model.assembled();
        let modes = hexaflex::modes::Modes::try_new(
            &hexaflex::math::to_dynamic(&a.stiffness),
            &hexaflex::math::to_dynamic(&a.mass),
        )
        .unwrap();
        for (j, (f, g)) in nominal
            .frequencies_hz
            .iter()
            .zip(modes.frequencies_hz().iter())
            .enumerate()
        {
            assert!((f / g - 1.0).abs() < 1e-12, "{name}: mode {j}: {f} vs {g}");
        }
    }
}

fn run(mc: &MonteCarlo, samples: u64, threads: usize) -> Summary {
    let options = RunOptions {
        samples,
        threads: Some(threads),
        percentiles: vec![1.0, 50.0, 99.0],
        keep_samples: false,
        keep_frequencies: false,
        max_table_samples: hexaflex::uncertainty::DEFAULT_MAX_TABLE_SAMPLES,
    };
    mc.run(&options, &|_| {}, &mut |_| Ok(())).unwrap()
}

#[test]
fn full_models_give_the_same_statistics_on_one_thread_and_on_three() {
    for (name, legs) in [MODELS[0], MODELS[7]] {
        let mc = MonteCarlo::try_new(&model(legs), tolerances(), 2026).unwrap();
        let (one, three) = (run(&mc, 20_000, 1), run(&mc, 20_000, 3));
        assert_eq!(
            Summary { threads: 0, ..one },
            Summary {
                threads: 0,
                ..three
            },
            "{name}"
        );
    }
}

#[test]
fn the_general_path_run_has_the_fast_runs_statistics() {
    let mc = MonteCarlo::try_new(&model(MODELS[0].1), tolerances(), 9).unwrap();
    let fast = run(&mc, 4000, 2);
    let general = run(&mc.clone().with_general_path(), 4000, 2);
    assert_eq!(fast.failed_samples, general.failed_samples);
    for (a, b) in fast.frequencies.iter().zip(&general.frequencies) {
        for (x, y) in [
            (a.mean_hz, b.mean_hz),
            (a.min_hz, b.min_hz),
            (a.max_hz, b.max_hz),
        ] {
            assert!((x / y - 1.0).abs() < 1e-12, "mode {}: {x} vs {y}", a.mode);
        }
        assert!((a.std_hz / b.std_hz - 1.0).abs() < 1e-8, "mode {}", a.mode);
    }
}
