//! The fast path against the general one: for toleranced samples of the paper's hexapod (and
//! exactly and nearly repeated frequencies), the batched solver's frequencies agree with
//! `modes.rs` (nalgebra's Cholesky and symmetric QR on the model's `K` and `M`) to 1e-12
//! relative, its shapes are mass-normalised and satisfy `K φ = λ M φ`, and each lane's result
//! is independent of the other lanes and of the backend.
//!
//! The reference assembles the parts independently: full Newton on the platform's pose in the
//! base frame, with the exact exponential map and the exact Jacobian.

use crate::common;

use common::reference_matrices;
use hexaflex::fast::batch_eigen::symmetric_eigen_batch;
use hexaflex::fast::{Backend, FastModel, LANES, SampleParameters, SolveFailure};
use hexaflex::math::{Mat6, Vec3};
use hexaflex::modes::Modes;
use hexaflex::{Model, math::to_dynamic};
use nalgebra::{DMatrix, SymmetricEigen};
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rand_xoshiro::Xoshiro256PlusPlus;

/// A sample of `nominal` with every parameter perturbed by `scale` times a unit normal
/// (relative for stiffness, mass and inertia; metres for positions and lengths).
fn perturbed(
    nominal: &SampleParameters,
    scale: f64,
    rng: &mut Xoshiro256PlusPlus,
) -> SampleParameters {
    let mut n = || -> f64 { StandardNormal.sample(rng) };
    let mut s = *nominal;
    for i in 0..6 {
        for c in 0..3 {
            s.base_points_m[i][c] += scale * n();
            s.platform_points_m[i][c] += scale * n();
        }
        s.leg_lengths_m[i] += scale * n();
        s.leg_stiffness_n_per_m[i] *= 1.0 + 10.0 * scale * n();
    }
    s.mass_kg *= 1.0 + 10.0 * scale * n();
    for k in 0..3 {
        s.inertia_kg_m2[k] *= 1.0 + scale * n();
        s.center_of_mass_m[k] += scale * n();
    }
    s
}

/// Checks one fast solution against the general path; returns the largest relative frequency
/// error.
fn check(model: &FastModel, s: &SampleParameters) -> f64 {
    let sol = model.solve(s);
    assert_eq!(sol.status, Ok(()), "{s:?}");
    let (k, m) = reference_matrices(s, Vec3::from(model.reference_m()));
    let reference = Modes::try_new(&to_dynamic(&k), &to_dynamic(&m)).unwrap();
    let f_ref = reference.frequencies_hz();
    let mut worst = 0.0_f64;
    for j in 0..6 {
        worst = worst.max((sol.frequencies_hz[j] / f_ref[j] - 1.0).abs());
    }
    let phi = DMatrix::from_fn(6, 6, |dof, j| sol.shapes[j][dof]);
    let (kd, md) = (to_dynamic(&k), to_dynamic(&m));
    let gram = phi.transpose() * &md * &phi;
    assert!(
        (gram - DMatrix::identity(6, 6)).amax() < 1e-12,
        "Φᵀ M Φ ≠ I"
    );
    let lambda_max = sol.eigenvalues[5];
    for j in 0..6 {
        let v = phi.column(j);
        let r = &kd * v - sol.eigenvalues[j] * (&md * v);
        let scale = lambda_max * (&md * v).norm();
        assert!(
            r.norm() < 1e-12 * scale,
            "residual of mode {j}: {}",
            r.norm() / scale
        );
    }
    worst
}

fn athena() -> FastModel {
    FastModel::try_new(&Model::athena()).unwrap()
}

#[test]
fn the_nominal_model_matches_the_general_path_exactly_repeated_pairs_included() {
    let model = athena();
    let worst = check(&model, &model.nominal().clone());
    assert!(worst < 1e-12, "{worst}");
    let f = model.solve(model.nominal()).frequencies_hz;
    assert!((f[0] - 120.2847).abs() < 1e-3 && (f[0] - f[1]).abs() < 1e-9 * f[0]);
}

#[test]
fn toleranced_samples_match_the_general_path() {
    let model = athena();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
    let mut worst = 0.0_f64;
    for scale in [1e-9, 1e-6, 1e-4, 1e-3, 1e-2] {
        for _ in 0..40 {
            let s = perturbed(model.nominal(), scale, &mut rng);
            worst = worst.max(check(&model, &s));
        }
    }
    assert!(worst < 1e-12, "largest relative frequency error {worst:e}");
}

#[test]
fn an_offset_centre_of_mass_and_reference_point_match_the_general_path() {
    let mut m = Model::athena();
    m.platform.center_of_mass_m = Vec3::new(0.05, -0.02, 0.3);
    m.reference_m = Vec3::new(-0.1, 0.2, 0.15);
    let model = FastModel::try_new(&m).unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(8);
    for _ in 0..20 {
        let s = perturbed(model.nominal(), 1e-4, &mut rng);
        assert!(check(&model, &s) < 1e-12);
    }
}

#[test]
fn near_repeated_pairs_keep_their_subspaces() {
    // A tiny asymmetry splits the 120 Hz and 400 Hz pairs by about 1e-10 relative: the
    // individual vectors are ill-determined, the pair's subspace is not.
    let model = athena();
    let mut s = *model.nominal();
    s.leg_stiffness_n_per_m[0] *= 1.0 + 1e-10;
    let sol = model.solve(&s);
    let (k, m) = reference_matrices(&s, Vec3::zeros());
    let reference = Modes::try_new(&to_dynamic(&k), &to_dynamic(&m)).unwrap();
    let md = to_dynamic(&m);
    for pair in [[0usize, 1], [4, 5]] {
        // Projector onto the reference pair's subspace, in the M metric.
        let basis = reference.shapes().columns(pair[0], 2).into_owned();
        for &j in &pair {
            let v = nalgebra::DVector::from_column_slice(&sol.shapes[j]);
            let coords = basis.transpose() * &md * &v;
            let outside = &v - &basis * coords;
            assert!((outside.transpose() * &md * &outside)[(0, 0)].sqrt() < 1e-9);
        }
    }
    assert!(check(&model, &s) < 1e-12);
}

#[test]
fn each_lane_is_independent_of_its_batch_and_of_the_backend() {
    let model = athena();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(9);
    let samples: Vec<SampleParameters> = (0..LANES)
        .map(|i| perturbed(model.nominal(), 10f64.powi(-(i as i32) - 2), &mut rng))
        .collect();
    let mut batch = vec![model.solve(model.nominal()); LANES];
    model.solve_batch(&samples, &mut batch);
    for (s, b) in samples.iter().zip(&batch) {
        assert_eq!(model.solve(s), *b);
    }
    if Backend::Avx512.is_supported() {
        let avx2 = model.clone().with_backend(Backend::Avx2);
        let mut other = batch.clone();
        avx2.solve_batch(&samples, &mut other);
        assert_eq!(batch, other, "AVX-512 and AVX2 differ");
    }
    let portable = model.clone().with_backend(Backend::Portable);
    for (s, b) in samples.iter().zip(&batch) {
        let p = portable.solve(s);
        assert_eq!(b.status, Ok(()));
        assert_eq!(p.status, Ok(()));
        for j in 0..6 {
            let d = (p.frequencies_hz[j] / b.frequencies_hz[j] - 1.0).abs();
            assert!(
                d < 1e-13,
                "mode {j}: {d:e} {:?} {:?}",
                p.frequencies_hz,
                b.frequencies_hz
            );
        }
    }
}

/// The frequencies-only solve (the Monte Carlo's) gives the full solve's frequencies and
/// statuses bit for bit, on every backend, and NaN shapes.
#[test]
fn a_solve_without_shapes_has_the_same_frequencies_bit_for_bit() {
    let nominal = *athena().nominal();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(23);
    let backends = [Backend::Avx512, Backend::Avx2, Backend::Portable];
    for backend in backends.into_iter().filter(|b| b.is_supported()) {
        let model = athena().with_backend(backend);
        for _ in 0..30 {
            let parts: [SampleParameters; LANES] =
                std::array::from_fn(|_| perturbed(&nominal, 2e-4, &mut rng));
            let lanes = std::array::from_fn(|l| (l != 3).then_some(&parts[l]));
            let (full, quick) = (model.solve_lanes(lanes), model.frequencies_lanes(lanes));
            for l in 0..LANES {
                let context = format!("{backend:?}");
                common::assert_same_frequencies_without_shapes(&quick, &full, l, &context);
            }
        }
    }
}

#[test]
fn parts_that_cannot_be_assembled_are_reported() {
    let model = athena();
    let mut s = *model.nominal();
    // A leg shorter than the distance between its points can never reach.
    s.leg_lengths_m[2] = 0.2;
    assert!(matches!(
        model.solve(&s).status,
        Err(SolveFailure::Unassembled { .. })
    ));
}

#[test]
fn the_batched_solver_matches_nalgebra_on_dense_matrices() {
    // Random dense symmetric matrices, not nearly diagonal: the solver's worst case.
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(10);
    let matrices: Vec<Mat6> = (0..64)
        .map(|i| {
            let b = Mat6::from_fn(|_, _| StandardNormal.sample(&mut rng));
            let a = b * b.transpose();
            if i % 4 == 0 {
                // Two eigenvalues within 1e-11 of each other.
                let e = SymmetricEigen::new(a);
                let mut d = e.eigenvalues;
                d[1] = d[0] * (1.0 + 1e-11);
                e.eigenvectors * Mat6::from_diagonal(&d) * e.eigenvectors.transpose()
            } else {
                a
            }
        })
        .collect();
    for (m, (values, vectors, converged)) in matrices
        .iter()
        .zip(symmetric_eigen_batch(Backend::detect(), &matrices))
    {
        assert!(converged);
        let mut reference: Vec<f64> = SymmetricEigen::new(*m)
            .eigenvalues
            .iter()
            .copied()
            .collect();
        reference.sort_by(f64::total_cmp);
        let scale = reference[5];
        for j in 0..6 {
            assert!((values[j] - reference[j]).abs() < 1e-13 * scale);
        }
        assert!((vectors.transpose() * vectors - Mat6::identity()).amax() < 1e-14);
        let r = m * vectors - vectors * Mat6::from_diagonal(&values);
        assert!(r.amax() < 1e-13 * scale);
    }
}

/// Every order of six eigenvalues (distinct, and with two exact and one near pair), on a
/// diagonal matrix, comes out sorted with the eigenvectors a permutation, on every backend this
/// machine runs: the sorting network compiled as each kernel is.
#[test]
fn every_order_of_the_eigenvalues_is_sorted_on_every_backend() {
    fn permutations(v: Vec<usize>) -> Vec<Vec<usize>> {
        if v.len() <= 1 {
            return vec![v];
        }
        let mut out = Vec::new();
        for i in 0..v.len() {
            let mut rest = v.clone();
            let first = rest.remove(i);
            for mut p in permutations(rest) {
                p.insert(0, first);
                out.push(p);
            }
        }
        out
    }
    let orders = permutations((0..6).collect());
    for values in [
        [1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
        [1.0, 1.0, 3.0, 4.0, 6.0, 6.0 + 1e-12],
    ] {
        let matrices: Vec<Mat6> = orders
            .iter()
            .map(|p| Mat6::from_diagonal(&hexaflex::math::Vec6::from_fn(|i, _| values[p[i]])))
            .collect();
        for backend in [Backend::Avx512, Backend::Avx2, Backend::Portable] {
            if !backend.is_supported() {
                continue;
            }
            for (k, (sorted, vectors, converged)) in symmetric_eigen_batch(backend, &matrices)
                .into_iter()
                .enumerate()
            {
                assert!(converged);
                assert_eq!(
                    sorted.as_slice(),
                    &values[..],
                    "{backend:?} {:?}",
                    orders[k]
                );
                let gram = vectors.transpose() * vectors;
                assert_eq!(gram, Mat6::identity(), "{backend:?} {:?}", orders[k]);
            }
        }
    }
}
