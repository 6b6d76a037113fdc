//! Properties of the modal solution under scaling (seeded proptest): the frequencies do not
//! depend on the units (one factor on `K` and `M`, a unit per coordinate), scale as `1/√c`
//! with the mass, and a positive definite `K` (a fixed base) never gets a zero frequency,
//! however far apart its frequencies lie, nor a wrong one near the float limits.

use hexaflex::modes::{Modes, ModesError};
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

fn config() -> Config {
    Config {
        cases: 200,
        rng_seed: RngSeed::Fixed(16),
        failure_persistence: None,
        ..Config::default()
    }
}

/// A random symmetric positive definite n x n matrix `A Aᵀ + δ I`, entries of order one.
fn spd(n: usize) -> impl Strategy<Value = DMatrix<f64>> {
    (prop::collection::vec(-1.0..1.0_f64, n * n), 0.05..1.0_f64).prop_map(move |(v, d)| {
        let a = DMatrix::from_vec(n, n, v);
        &a * a.transpose() + DMatrix::identity(n, n) * d
    })
}

fn frequencies(k: &DMatrix<f64>, m: &DMatrix<f64>) -> Vec<f64> {
    Modes::try_new(k, m)
        .unwrap()
        .frequencies_hz()
        .iter()
        .copied()
        .collect()
}

fn close(a: &[f64], b: &[f64], rel: f64) -> bool {
    a.iter()
        .zip(b)
        .all(|(x, y)| (x - y).abs() <= rel * x.abs().max(y.abs()))
}

proptest! {
    #![proptest_config(config())]

    /// One factor on both matrices (a change of force unit) leaves the frequencies unchanged,
    /// from 1e-250 to 1e250.
    #[test]
    fn one_factor_on_k_and_m_leaves_the_frequencies(
        k in spd(6), m in spd(6), exponent in -250.0..250.0_f64,
    ) {
        let c = 10f64.powf(exponent);
        let f = frequencies(&k, &m);
        let g = frequencies(&(&k * c), &(&m * c));
        prop_assert!(close(&f, &g, 1e-9), "{f:?} {g:?}");
    }

    /// The mass times c: the frequencies over √c (a platform of nanograms or of kilotonnes).
    #[test]
    fn the_frequencies_scale_as_one_over_the_root_of_the_mass(
        k in spd(6), m in spd(6), exponent in -150.0..150.0_f64,
    ) {
        let c = 10f64.powf(exponent);
        let f: Vec<f64> = frequencies(&k, &m).iter().map(|f| f / c.sqrt()).collect();
        let g = frequencies(&k, &(&m * c));
        prop_assert!(close(&f, &g, 1e-9), "{f:?} {g:?}");
    }

    /// A unit per coordinate (`S K S`, `S M S`, `S` diagonal from 1e-6 to 1e6: millimetres and
    /// kilometres, milliradians) leaves the frequencies unchanged.
    #[test]
    fn the_units_of_the_coordinates_do_not_matter(
        k in spd(6), m in spd(6), exponents in prop::array::uniform6(-6.0..6.0_f64),
    ) {
        let s = DMatrix::from_diagonal(&DVector::from_iterator(
            6,
            exponents.iter().map(|e| 10f64.powf(*e)),
        ));
        let f = frequencies(&k, &m);
        let g = frequencies(&(&s * &k * &s), &(&s * &m * &s));
        prop_assert!(close(&f, &g, 1e-7), "{f:?} {g:?}");
    }

    /// Frequencies anywhere in the float range, spread over nine decades of ω²: none is zero,
    /// and each is the closed form.
    #[test]
    fn a_definite_stiffness_has_no_zero_frequency(
        spread in prop::array::uniform6(0.0..9.0_f64),
        masses in prop::array::uniform6(-10.0..10.0_f64),
        level in -100.0..100.0_f64,
    ) {
        let m = DVector::from_iterator(6, masses.iter().map(|e| 10f64.powf(*e)));
        let lambdas: Vec<f64> = spread.iter().map(|e| 10f64.powf(level + e)).collect();
        let k = DVector::from_iterator(6, lambdas.iter().zip(m.iter()).map(|(l, m)| l * m));
        let mut exact: Vec<f64> = lambdas
            .iter()
            .map(|l| l.sqrt() / std::f64::consts::TAU)
            .collect();
        exact.sort_by(f64::total_cmp);
        let f = frequencies(&DMatrix::from_diagonal(&k), &DMatrix::from_diagonal(&m));
        prop_assert!(f.iter().all(|f| *f > 0.0), "{f:?}");
        prop_assert!(close(&f, &exact, 1e-12), "{f:?} {exact:?}");
    }
}

/// A rotated diagonal problem: `Qᵀ diag(λ) Q`, `M = I`.
fn rotated(lambdas: &[f64; 6]) -> DMatrix<f64> {
    let q = nalgebra::Rotation3::from_euler_angles(0.3, -0.7, 1.1);
    let mut rot = DMatrix::<f64>::identity(6, 6);
    for i in 0..3 {
        for j in 0..3 {
            rot[(i, j)] = q[(i, j)];
            rot[(i + 3, j + 3)] = q[(j, i)];
        }
    }
    &rot * DMatrix::from_diagonal(&DVector::from_row_slice(lambdas)) * rot.transpose()
}

#[test]
fn a_mode_far_below_the_others_is_resolved_or_refused_never_zero() {
    // ω² over eight decades: resolved, the lowest to the solver's precision ε·λ_max.
    let lambdas = [1.0, 2.0, 3.0, 1e3, 5.0e7, 1e8];
    let modes = Modes::try_new(&rotated(&lambdas), &DMatrix::identity(6, 6)).unwrap();
    for (got, want) in modes.eigenvalues().iter().zip(lambdas) {
        assert!((got - want).abs() <= 1e-6 * want, "{got} against {want}");
    }
    // Over fourteen decades the lowest is below the precision: refused, not 0 Hz.
    let lambdas = [1e-6, 1.0, 2.0, 3.0, 5.0e7, 1e8];
    let e = Modes::try_new(&rotated(&lambdas), &DMatrix::identity(6, 6)).unwrap_err();
    assert!(matches!(e, ModesError::Unresolvable { .. }), "{e}");
    // A semi-definite K (a free body) keeps its exactly-zero rigid-body mode.
    let lambdas = [0.0, 1.0, 2.0, 3.0, 5.0e7, 1e8];
    let modes = Modes::try_new(&rotated(&lambdas), &DMatrix::identity(6, 6)).unwrap();
    assert_eq!(modes.eigenvalues()[0], 0.0);
}

#[test]
fn non_finite_or_unrepresentable_problems_are_refused_by_name() {
    let m = DMatrix::<f64>::identity(6, 6);
    let mut k = DMatrix::<f64>::identity(6, 6);
    k[(2, 2)] = f64::INFINITY;
    assert_eq!(
        Modes::try_new(&k, &m),
        Err(ModesError::NotFinite {
            matrix: "stiffness"
        })
    );
    let e = Modes::try_new(&m, &(&m * f64::NAN)).unwrap_err();
    assert!(
        e.to_string().contains("mass matrix has a non-finite entry"),
        "{e}"
    );
    // ω² = 1e300 / 1e-300 is beyond the doubles: refused, not inf.
    let e = Modes::try_new(&(&m * 1e300), &(&m * 1e-300)).unwrap_err();
    assert!(matches!(e, ModesError::OutOfRange { .. }), "{e}");
    // The largest representable stiffness against a unit mass is still answered.
    let f = Modes::try_new(&(&m * 1e300), &m).unwrap().frequencies_hz();
    assert!((f[0] - 1e150 / std::f64::consts::TAU).abs() <= 1e-12 * f[0]);
}
