//! Checks of the core model against computations that do not use its own formulas: the
//! Hessian of the legs' strain energy from exact leg lengths, invariance under a change of
//! reference point or frame, and the equation of motion itself.

use approx::assert_relative_eq;
use hexaflex::geometry::Geometry;
use hexaflex::math::{Mat6, Vec3, Vec6, rotation6, to_dynamic};
use hexaflex::modes::Modes;
use hexaflex::response::ImpulseResponse;
use hexaflex::{Analysis, Model};
use nalgebra::{DVector, Rotation3};

/// Strain energy `½ Σ kᵢ (Lᵢ(x) - Lᵢ₀)²` of the legs when the platform undergoes the finite
/// displacement `x = [δ; θ]` about `reference`: rotation `exp([θ]×)` about the reference point,
/// then translation `δ`. Leg lengths are computed exactly from the moved points.
fn strain_energy(model: &Model, x: &Vec6) -> f64 {
    let o = model.reference_m;
    let rot = Rotation3::new(Vec3::new(x[3], x[4], x[5]));
    let delta = Vec3::new(x[0], x[1], x[2]);
    let k = model.axial_stiffnesses_n_per_m();
    model
        .geometry
        .legs()
        .iter()
        .zip(k)
        .map(|(leg, k)| {
            let moved = o + delta + rot * (leg.platform_point_m - o);
            let stretch = (moved - leg.base_point_m).norm() - leg.length_m;
            0.5 * k * stretch * stretch
        })
        .sum()
}

/// Central finite-difference Hessian of the strain energy at the equilibrium.
fn fd_hessian(model: &Model, h: f64) -> Mat6 {
    let e = |i: usize| Vec6::from_fn(|r, _| if r == i { h } else { 0.0 });
    Mat6::from_fn(|a, b| {
        let (ea, eb) = (e(a), e(b));
        (strain_energy(model, &(ea + eb))
            - strain_energy(model, &(ea - eb))
            - strain_energy(model, &(eb - ea))
            + strain_energy(model, &(-ea - eb)))
            / (4.0 * h * h)
    })
}

fn with_reference(mut model: Model, reference: Vec3) -> Model {
    model.reference_m = reference;
    model
}

#[test]
fn stiffness_is_the_hessian_of_the_strain_energy() {
    for reference in [Vec3::zeros(), Vec3::new(0.2, -0.1, 0.35)] {
        let model = with_reference(Model::athena(), reference);
        let k = model.stiffness().matrix;
        let h = fd_hessian(&model, 1e-5);
        let scale = k.abs().max();
        assert!(
            (k - h).abs().max() < 1e-6 * scale,
            "K - H = {:e}",
            (k - h).abs().max()
        );
    }
}

#[test]
fn frequencies_do_not_depend_on_the_reference_point() {
    let base = Analysis::try_new(&Model::athena(), 0.01).unwrap();
    for reference in [Vec3::new(0.0, 0.0, -0.3), Vec3::new(0.5, -0.7, 1.2)] {
        let moved = Analysis::try_new(&with_reference(Model::athena(), reference), 0.01).unwrap();
        assert_relative_eq!(
            moved.modes.frequencies_hz(),
            base.modes.frequencies_hz(),
            max_relative = 1e-10
        );
        // The stiffness itself does change: it is seen from another point.
        assert!((moved.stiffness.matrix - base.stiffness.matrix).abs().max() > 1e5);
    }
}

#[test]
fn moving_the_centre_of_mass_changes_the_body_and_its_frequencies() {
    let mut model = Model::athena();
    model.platform.center_of_mass_m = Vec3::new(0.0, 0.0, 0.2);
    let shifted = Analysis::try_new(&model, 0.01).unwrap();
    let base = Analysis::try_new(&Model::athena(), 0.01).unwrap();
    assert!((shifted.modes.frequencies_hz()[0] - base.modes.frequencies_hz()[0]).abs() > 1.0);
}

#[test]
fn rotating_the_whole_hexapod_rotates_k_and_keeps_the_frequencies() {
    let model = Model::athena();
    let q = Rotation3::from_euler_angles(0.3, -1.1, 2.0);
    let base = model.geometry.base_points().map(|p| q * p);
    let platform = model.geometry.platform_points().map(|p| q * p);
    let mut rotated = model.clone();
    rotated.geometry = Geometry::try_from_points(base, platform).unwrap();
    rotated.platform.inertia_kg_m2 =
        q.matrix() * model.platform.inertia_kg_m2 * q.matrix().transpose();
    let q6 = rotation6(&q);
    let expected = q6 * model.stiffness().matrix * q6.transpose();
    assert_relative_eq!(
        rotated.stiffness().matrix,
        expected,
        epsilon = 1e-8 * expected.abs().max()
    );
    let f0 = Analysis::try_new(&model, 0.01)
        .unwrap()
        .modes
        .frequencies_hz();
    let f1 = Analysis::try_new(&rotated, 0.01)
        .unwrap()
        .modes
        .frequencies_hz();
    assert_relative_eq!(f0, f1, max_relative = 1e-10);
}

#[test]
fn the_papers_frame_gives_the_papers_signs() {
    // Seen from a frame rotated 180° about x, K has exactly Eq. 28's signs.
    let q6 = rotation6(&Rotation3::from_axis_angle(
        &Vec3::x_axis(),
        std::f64::consts::PI,
    ));
    let k = q6 * Model::athena().stiffness().matrix * q6.transpose() / 1e7;
    assert_relative_eq!(k[(0, 4)], -0.4130, max_relative = 5e-4);
    assert_relative_eq!(k[(1, 3)], 0.4130, max_relative = 5e-4);
}

#[test]
fn analytic_response_satisfies_the_equation_of_motion() {
    let a = Analysis::try_new(&Model::athena(), 0.01).unwrap();
    let k = a.stiffness.matrix;
    let m = a.mass_matrix;
    let w = DVector::from_vec(vec![0.01, -0.02, 0.005, 0.003, 0.01, -0.004]);
    let r = ImpulseResponse::new(&a.modes, &w);
    // M ẋ(0⁺) = w: the impulse is the jump in momentum.
    let p0 = to_dynamic(&m) * r.velocity(0.0);
    assert_relative_eq!(p0, w, max_relative = 1e-9);
    assert_relative_eq!(r.displacement(0.0).norm(), 0.0, epsilon = 1e-20);
    for t in [1.3e-4, 2.1e-3, 0.0377] {
        let residual = to_dynamic(&m) * r.acceleration(t) + to_dynamic(&k) * r.displacement(t);
        let scale = (to_dynamic(&k) * r.displacement(t)).norm();
        assert!(
            residual.norm() < 1e-9 * scale,
            "t = {t}: residual {:e}",
            residual.norm()
        );
    }
}

#[test]
fn mode_shapes_are_mass_normalised_and_diagonalise_k() {
    let a = Analysis::try_new(&Model::athena(), 0.01).unwrap();
    let phi = a.modes.shapes();
    let m = to_dynamic(&a.mass_matrix);
    let k = to_dynamic(&a.stiffness.matrix);
    let identity = phi.transpose() * &m * phi;
    assert_relative_eq!(identity, nalgebra::DMatrix::identity(6, 6), epsilon = 1e-12);
    let d = phi.transpose() * &k * phi;
    let lambda = a.modes.eigenvalues();
    for i in 0..6 {
        for j in 0..6 {
            let want = if i == j { lambda[i] } else { 0.0 };
            assert!((d[(i, j)] - want).abs() < 1e-9 * lambda.max());
        }
    }
}

#[test]
fn repeated_pairs_are_aligned_with_the_axes_as_in_eq34() {
    // The 120 Hz pair: mode 1 moves x and ry only, mode 2 y and rx only (Eq. 34's P11, P51 and
    // P22, P42), whatever basis the eigen-solver happened to return.
    let a = Analysis::try_new(&Model::athena(), 0.01).unwrap();
    let phi = a.modes.shapes();
    for (mode, zero) in [(0usize, [1usize, 2, 3, 5]), (1, [0, 2, 4, 5])] {
        for d in zero {
            assert!(
                phi[(d, mode)].abs() < 1e-12,
                "mode {mode} dof {d}: {}",
                phi[(d, mode)]
            );
        }
    }
    assert!(phi[(0, 0)] > 0.0 && phi[(1, 1)] > 0.0);
}

#[test]
fn single_dof_closed_form_through_the_generic_solver() {
    let k = nalgebra::DMatrix::from_element(1, 1, 1e6);
    let m = nalgebra::DMatrix::from_element(1, 1, 2.5);
    let modes = Modes::try_new(&k, &m).unwrap();
    assert_relative_eq!(
        modes.frequencies_hz()[0],
        (1e6_f64 / 2.5).sqrt() / std::f64::consts::TAU,
        max_relative = 1e-14
    );
}
