//! Analytic frequency sensitivities against central finite differences of the re-solved model,
//! to 1e-6 relative, for every key of the paper's case (two repeated pairs) and of a general
//! 6-6 hexapod (per-leg axial legs, offset centre of mass and reference point, products of
//! inertia).

use hexaflex::input::{ModelFile, keys};
use hexaflex::sensitivity::{Sensitivities, finite_differences, step_for};

const GENERAL: &str = r#"
name = "general 6-6"
[geometry]
kind = "points"
base_points = [[0.9, 0.95, -0.6], [0.4, 1.25, -0.62], [-1.3, 0.3, -0.58],
               [-1.25, -0.3, -0.61], [0.35, -1.3, -0.6], [0.95, -0.9, -0.59]]
platform_points = [[0.65, 1.0, 0.02], [0.55, 1.05, -0.01], [-1.2, 0.05, 0.0],
                   [-1.18, -0.06, 0.01], [0.6, -1.0, 0.0], [0.62, -1.06, 0.03]]
[legs]
kind = "axial"
stiffness = 1e7
per_leg = [{ stiffness = 1.1e7 }, {}, { stiffness = 0.9e7 }, {}, {}, { stiffness = 1.3e7 }]
[platform]
mass = 12.0
inertia = [[6.0, 0.2, -0.1], [0.2, 5.5, 0.15], [-0.1, 0.15, 10.0]]
center_of_mass = [0.03, -0.02, 0.15]
[reference]
point = [0.1, 0.05, 0.2]
"#;

/// Checks every key; returns how many there were.
fn check_all(file: &ModelFile) -> usize {
    let s = Sensitivities::try_new(file).unwrap();
    let lambda_max = (s.frequencies_hz[5] * std::f64::consts::TAU).powi(2);
    for p in &s.parameters {
        let h = step_for(file, &p.key).unwrap();
        let fd = finite_differences(file, &p.key, h).unwrap();
        let largest = fd.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        for (j, &f) in fd.iter().enumerate() {
            let a = p.eigenvalue_derivatives[j];
            // 1e-6 relative. A derivative that vanishes (the paper's case is symmetric: moving
            // its centre of mass along x changes no frequency to first order, only splits the
            // pairs to second order, which the finite differences see as O(h) noise) is
            // compared with the natural scale λ_j / p (p the key's scale), at 1e-7, and with
            // the differences' own round-off ε λ_max / h.
            let lambda_j = (s.frequencies_hz[j] * std::f64::consts::TAU).powi(2);
            let scale = h / hexaflex::sensitivity::FINITE_DIFFERENCE_STEP;
            let floor =
                1e-9 * largest + 1e-7 * lambda_j / scale + 100.0 * f64::EPSILON * lambda_max / h;
            assert!(
                (a - f).abs() <= 1e-6 * f.abs() + floor,
                "{} mode {}: analytic {a:e}, finite differences {f:e}",
                p.key,
                j + 1,
            );
        }
    }
    s.parameters.len()
}

#[test]
fn every_key_of_the_papers_case_agrees_with_finite_differences() {
    let file = ModelFile::from_toml_str(hexaflex::input::ATHENA_TOML).unwrap();
    let n = check_all(&file);
    // 4 geometry, 2 leg, mass, 6 inertia, 3 centre of mass, 3 reference point.
    assert_eq!(n, 19);
}

#[test]
fn every_key_of_a_general_hexapod_agrees_with_finite_differences() {
    let file = ModelFile::from_toml_str(GENERAL).unwrap();
    let n = check_all(&file);
    // 36 point coordinates, legs.stiffness, 3 per-leg stiffnesses, mass, 6 inertia, 3 + 3.
    assert_eq!(n, 36 + 1 + 3 + 1 + 6 + 3 + 3);
}

#[test]
fn the_reference_point_does_not_move_the_frequencies() {
    for text in [hexaflex::input::ATHENA_TOML, GENERAL] {
        let file = ModelFile::from_toml_str(text).unwrap();
        let s = Sensitivities::try_new(&file).unwrap();
        let lambda_max = (s.frequencies_hz[5] * std::f64::consts::TAU).powi(2);
        for p in s
            .parameters
            .iter()
            .filter(|p| p.key.starts_with("reference"))
        {
            for &d in &p.eigenvalue_derivatives {
                // Per metre: against λ_max per metre.
                assert!(d.abs() < 1e-9 * lambda_max, "{}: {d}", p.key);
            }
        }
    }
}

#[test]
fn repeated_pairs_split_by_a_parameter_get_the_pairs_derivatives() {
    // I_xx alone breaks the x/y symmetry: the 120 Hz pair's two modes react differently
    // (the x-ry mode does, the y-rx mode does not, or the other way round), and an arbitrary
    // basis of the pair would give some mixture.
    let file = ModelFile::from_toml_str(hexaflex::input::ATHENA_TOML).unwrap();
    let s = Sensitivities::try_new(&file).unwrap();
    let p = s
        .parameters
        .iter()
        .find(|p| p.key == "platform.inertia[0][0]")
        .unwrap();
    let d = &p.eigenvalue_derivatives;
    assert!(d[0] < 0.5 * d[1] || d[1] == 0.0, "{d:?}");
    assert!(d[0] <= d[1] && d[4] <= d[5]);
    // Mass keeps the symmetry: equal derivatives within each pair.
    let m = s
        .parameters
        .iter()
        .find(|p| p.key == "platform.mass")
        .unwrap();
    let d = &m.eigenvalue_derivatives;
    assert!((d[0] - d[1]).abs() < 1e-9 * d[0].abs());
    // A heavier platform lowers every translation frequency: f ∝ m^-1/2 for the z mode.
    let z = m.normalised[3];
    assert!((z + 0.5).abs() < 1e-9, "{z}");
}

#[test]
fn damping_and_unknown_keys_are_not_parameters() {
    let file = ModelFile::from_toml_str(GENERAL).unwrap();
    let edited = keys::set(&file, "legs.stiffness", 1.2e7).unwrap();
    assert!(finite_differences(&edited, "geometry.kind", 1.0).is_err());
    assert!(finite_differences(&edited, "platform.inertia[1][0]", 1e-4).is_err());
}
