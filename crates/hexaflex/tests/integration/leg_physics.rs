//! Leg physics beyond the axial term, checked against computations that do not use the code's
//! own formulas: the Hessian of the total potential from the exact kinematics of the joints and
//! of the loaded legs (central finite differences), closed forms, the equation of motion, and
//! the eigenvalues of the state matrix in physical coordinates.

use approx::assert_relative_eq;
use hexaflex::contributions::frequency_contributions;
use hexaflex::damping::DampedSystem;
use hexaflex::input::modal_summary::ModalSummary;
use hexaflex::leg::joint::{Joint, Rotational};
use hexaflex::leg::{LegChain, LegElastic, Strut};
use hexaflex::math::{Mat6, Vec3, Vec6, to_dynamic};
use hexaflex::modes::Modes;
use hexaflex::response::ImpulseResponse;
use hexaflex::stiffness::hexapod_stiffness;
use hexaflex::{Analysis, Model};
use nalgebra::{DMatrix, DVector, Quaternion, Rotation3, UnitQuaternion};

const LEG_MODES: &str = include_str!("../../../../examples/athena_leg_modes.toml");
const MODAL_MODEL: &str = include_str!("../../../../examples/athena_modal_summary.toml");

/// Central finite-difference Hessian of `f` at 0 with step `h`.
fn fd_hessian(f: &dyn Fn(&Vec6) -> f64, h: f64) -> Mat6 {
    let e = |i: usize| Vec6::from_fn(|r, _| if r == i { h } else { 0.0 });
    Mat6::from_fn(|a, b| {
        let (ea, eb) = (e(a), e(b));
        (f(&(ea + eb)) - f(&(ea - eb)) - f(&(eb - ea)) + f(&(-ea - eb))) / (4.0 * h * h)
    })
}

/// Central finite-difference gradient of `f` at 0.
fn fd_gradient(f: &dyn Fn(&Vec6) -> f64, h: f64) -> Vec6 {
    Vec6::from_fn(|i, _| {
        let e = Vec6::from_fn(|r, _| if r == i { h } else { 0.0 });
        (f(&e) - f(&-e)) / (2.0 * h)
    })
}

/// The platform point of leg `i` after the finite twist `x` about the reference point:
/// rotation `exp([θ]×)` about `o`, then translation `δ`.
fn moved(model: &Model, p: &Vec3, x: &Vec6) -> Vec3 {
    let o = model.reference_m;
    let rot = Rotation3::new(Vec3::new(x[3], x[4], x[5]));
    o + Vec3::new(x[0], x[1], x[2]) + rot * (p - o)
}

fn rel_max(a: &Mat6, b: &Mat6) -> f64 {
    (a - b).abs().max() / b.abs().max()
}

#[test]
fn axial_only_legs_are_the_core_model_bit_for_bit() {
    let model = Model::athena();
    let core = hexapod_stiffness(
        &model.geometry,
        &model.axial_stiffnesses_n_per_m(),
        &model.reference_m,
    );
    assert_eq!(model.stiffness().matrix, core.matrix);
    assert_eq!(model.damping_matrix(), Mat6::zeros());
    // Spelling out the paper's defaults changes nothing either.
    let explicit = hexaflex::input::ATHENA_TOML.replace(
        "cross_section = 1e-4",
        "cross_section = 1e-4\nend_conditions = \"pinned\"\ndamping = 0.0\npreload = 0.0\nloss_factor = 0.0\n[legs.joints]",
    );
    let (m2, _) = Model::from_toml_str(&explicit).unwrap();
    assert!(m2.legs.iter().all(|l| l.elastic == LegElastic::AxialOnly));
    assert_eq!(m2.stiffness().matrix, core.matrix);
    let a = Analysis::try_new(&m2, 0.01).unwrap();
    let b = Analysis::try_new(&model, 0.01).unwrap();
    assert_eq!(a.modes, b.modes);
    assert_eq!(a.table_a2, b.table_a2);
    assert!(a.damped_modes.is_none());
}

/// Flexure stiffnesses per leg: (base bending, base torsion, platform bending, platform
/// torsion), N m/rad, all different so that no symmetry hides an error.
const FLEXURES: [[f64; 4]; 6] = [
    [3.0e4, 2.0e3, 5.0e4, 4.0e3],
    [2.5e4, 0.0, 4.0e4, 3.0e3],
    [6.0e4, 1.0e3, 1.0e4, 0.0],
    [4.0e4, 5.0e3, 3.0e4, 2.0e3],
    [1.5e4, 2.5e3, 6.0e4, 1.5e3],
    [5.0e4, 3.5e3, 2.0e4, 4.5e3],
];

fn spring(k: f64) -> Rotational {
    Rotational::Spring { n_m_per_rad: k }
}

fn with_flexures(mut model: Model) -> Model {
    for (leg, f) in model.legs.iter_mut().zip(FLEXURES) {
        leg.elastic = LegElastic::Chain(
            LegChain::try_new(
                Strut::Rigid,
                Joint {
                    bending: spring(f[0]),
                    torsion: spring(f[1]),
                },
                Joint {
                    bending: spring(f[2]),
                    torsion: spring(f[3]),
                },
            )
            .unwrap(),
        );
    }
    model
}

/// The rotation angle of a unit quaternion, accurately for small angles.
fn angle(q: &UnitQuaternion<f64>) -> f64 {
    let (w, v) = (q.w.abs(), q.imag().norm());
    2.0 * v.atan2(w)
}

/// The joints' strain energy of every leg under the finite twist `x`, from the exact
/// kinematics of a rigid strut between two joints at the attachment points (see the module
/// doc of `hexaflex::leg::chain`): the strut follows the line from the base point to the moved
/// platform point; the base joint bends by the swing of that line; the platform joint bends by
/// the swing of the platform relative to the strut; the strut's roll about its axis splits the
/// twist between the two torsion springs so as to minimise their energy.
fn joint_energy(model: &Model, x: &Vec6) -> f64 {
    let q_theta = UnitQuaternion::from_scaled_axis(Vec3::new(x[3], x[4], x[5]));
    model
        .geometry
        .legs()
        .iter()
        .zip(FLEXURES)
        .map(|(leg, f)| {
            let u0 = leg.unit;
            let p = moved(model, &leg.platform_point_m, x);
            let u = (p - leg.base_point_m).normalize();
            // Base joint: the swing from u0 to u, angle atan2(|u0 × u|, u0 · u).
            let base_bend = u0.cross(&u).norm().atan2(u0.dot(&u));
            // The swing as a quaternion: (1 + u0 · u, u0 × u), normalised.
            let c = u0.cross(&u);
            let q_sw =
                UnitQuaternion::from_quaternion(Quaternion::new(1.0 + u0.dot(&u), c.x, c.y, c.z));
            let q_l = UnitQuaternion::from_rotation_matrix(&leg.frame());
            // The platform relative to the strut, in leg axes: W = L⁻¹ S⁻¹ R(θ) L.
            let mut w = q_l.inverse() * q_sw.inverse() * q_theta * q_l;
            if w.w < 0.0 {
                w = UnitQuaternion::from_quaternion(-w.into_inner());
            }
            let twist = 2.0 * w.k.atan2(w.w);
            let q_twist = UnitQuaternion::from_axis_angle(&Vec3::z_axis(), twist);
            let platform_bend = angle(&(w * q_twist.inverse()));
            let torsion = if f[1] > 0.0 && f[3] > 0.0 {
                f[1] * f[3] / (f[1] + f[3])
            } else {
                0.0
            };
            0.5 * f[0] * base_bend * base_bend
                + 0.5 * f[2] * platform_bend * platform_bend
                + 0.5 * torsion * twist * twist
        })
        .sum()
}

/// The legs' axial strain energy `½ k (L - l)²` under the finite twist `x`.
fn axial_energy(model: &Model, x: &Vec6) -> f64 {
    let k = model.axial_stiffnesses_n_per_m();
    model
        .geometry
        .legs()
        .iter()
        .zip(k)
        .map(|(leg, k)| {
            let stretch =
                (moved(model, &leg.platform_point_m, x) - leg.base_point_m).norm() - leg.length_m;
            0.5 * k * stretch * stretch
        })
        .sum()
}

#[test]
fn flexure_joints_match_the_hessian_of_the_exact_joint_kinematics() {
    for reference in [Vec3::zeros(), Vec3::new(0.2, -0.1, 0.35)] {
        let mut model = with_flexures(Model::athena());
        model.reference_m = reference;
        let k = model.stiffness().matrix;
        let h = fd_hessian(&|x| axial_energy(&model, x) + joint_energy(&model, x), 1e-5);
        assert!(
            rel_max(&k, &h) < 1e-6,
            "K vs Hessian: {:e}",
            rel_max(&k, &h)
        );
        // The joints' part alone, against its own scale (it is ~1e-3 of K).
        let axial = hexapod_stiffness(
            &model.geometry,
            &model.axial_stiffnesses_n_per_m(),
            &reference,
        )
        .matrix;
        let hj = fd_hessian(&|x| joint_energy(&model, x), 1e-5);
        let kj = k - axial;
        assert!(
            kj.abs().max() > 1e4,
            "the joints must matter: {}",
            kj.abs().max()
        );
        assert!(
            rel_max(&kj, &hj) < 1e-6,
            "joints vs Hessian: {:e}",
            rel_max(&kj, &hj)
        );
    }
}

/// A model in a tilted 1 g field with its centre of mass off the reference point, legs with
/// flexures and some preloads.
fn loaded_model(preload: bool) -> Model {
    let mut model = with_flexures(Model::athena());
    model.platform.center_of_mass_m = Vec3::new(0.05, -0.03, 0.12);
    model.reference_m = Vec3::new(-0.1, 0.2, 0.3);
    model.gravity_m_per_s2 = Vec3::new(0.8, -0.5, -9.7);
    if preload {
        for (i, leg) in model.legs.iter_mut().enumerate() {
            leg.preload_n = 150.0 * (i as f64 - 2.5);
        }
    }
    model
}

/// The load part of the total potential: `Σ Tᵢ (Lᵢ - lᵢ) - W · c(x) - R · x`, with `R` the
/// wrench that holds the preloads (a dead load linear in the twist).
fn load_potential(model: &Model, x: &Vec6) -> f64 {
    let t = model.leg_tensions_n();
    let legs: f64 = model
        .geometry
        .legs()
        .iter()
        .zip(t)
        .map(|(leg, t)| {
            t * ((moved(model, &leg.platform_point_m, x) - leg.base_point_m).norm() - leg.length_m)
        })
        .sum();
    let weight = model
        .weight_n()
        .dot(&moved(model, &model.platform.center_of_mass_m, x));
    legs - weight - model.preload_residual_wrench().dot(x)
}

#[test]
fn the_geometric_stiffness_is_the_hessian_of_the_total_potential() {
    for preload in [false, true] {
        let model = loaded_model(preload);
        // The tensions are an equilibrium: the potential is stationary.
        let g = fd_gradient(&|x| load_potential(&model, x), 1e-6);
        assert!(g.norm() < 1e-6, "gradient {g}");
        let kg = model.geometric_stiffness();
        let h = fd_hessian(&|x| load_potential(&model, x), 1e-4);
        assert!(
            rel_max(&kg, &h) < 1e-6,
            "K_G vs Hessian: {:e}\n{kg}\n{h}",
            rel_max(&kg, &h)
        );
        // And the whole K against the whole potential.
        let total = |x: &Vec6| {
            axial_energy(&model, x) + joint_energy(&model, x) + load_potential(&model, x)
        };
        let k = model.stiffness().matrix;
        let h = fd_hessian(&total, 1e-5);
        assert!(
            rel_max(&k, &h) < 1e-6,
            "K vs Hessian: {:e}",
            rel_max(&k, &h)
        );
    }
}

#[test]
fn with_the_weight_carried_the_frequencies_do_not_depend_on_the_reference_point() {
    let base = loaded_model(false);
    let f0 = Analysis::try_new(&base, 0.01)
        .unwrap()
        .modes
        .frequencies_hz();
    for reference in [Vec3::zeros(), Vec3::new(0.7, -0.4, -0.9)] {
        let mut moved_model = base.clone();
        moved_model.reference_m = reference;
        let f1 = Analysis::try_new(&moved_model, 0.01)
            .unwrap()
            .modes
            .frequencies_hz();
        assert_relative_eq!(f0, f1, max_relative = 1e-10);
    }
    // Without the weight's own load stiffness, diag(0, (W · r_c) I - sym(W r_cᵀ)), the
    // frequencies would depend on the reference point: this test can fail.
    let without_weight_term = |model: &Model| {
        let w = model.weight_n();
        let rc = model.platform.center_of_mass_m - model.reference_m;
        let b = nalgebra::Matrix3::identity() * w.dot(&rc)
            - (w * rc.transpose() + rc * w.transpose()) * 0.5;
        let mut k = model.stiffness().matrix;
        let mut rot = k.fixed_view_mut::<3, 3>(3, 3);
        rot -= b;
        Modes::try_new(&to_dynamic(&k), &to_dynamic(&model.mass_matrix()))
            .unwrap()
            .frequencies_hz()
    };
    let mut far = base.clone();
    far.reference_m = Vec3::new(0.7, -0.4, -0.9);
    let (a, b) = (without_weight_term(&base), without_weight_term(&far));
    assert!(
        (&a - &b).abs().max() > 1e-7 * a.max(),
        "the weight term should matter: {a} vs {b}"
    );
}

#[test]
fn the_ground_test_lowers_the_vertical_mode_by_the_string_stiffness() {
    // The z mode of the paper's case is pure z: its stiffness changes by Σ (T/l)(1 - u_z²),
    // with each leg carrying T = -W / (6 cos γ).
    let mut model = Model::athena();
    model.gravity_m_per_s2 = Vec3::new(0.0, 0.0, -9.81);
    let effect = hexaflex::ground_test::gravity_effect(&model)
        .unwrap()
        .unwrap();
    let gamma = model.geometry.six_three().unwrap().1.leg_angle_rad;
    let t = -98.1 / (6.0 * gamma.cos());
    let dk = 6.0 * t / 0.685 * gamma.sin().powi(2);
    let kzz = Model::athena().stiffness().matrix[(2, 2)];
    // At the 1 g pose, so that the string stiffness alone makes the difference (the relaxed
    // pose's springback adds its own change, checked elsewhere).
    let f = effect.flight_at_ground_pose_hz[3];
    let difference = &effect.flight_at_ground_pose_hz - &effect.ground_hz;
    let expected = -0.5 * dk / kzz * f;
    assert_relative_eq!(difference[3], expected, max_relative = 1e-4);
    assert!(difference.iter().all(|&d| d > 0.0), "compression softens");
}

#[test]
fn the_modal_summary_reproduces_the_beam_leg() {
    let summary = ModalSummary::from_toml_str(LEG_MODES).unwrap();
    let (reduction, warnings) = summary.axial_reduction().unwrap();
    assert!(warnings.is_empty(), "{warnings:?}");
    assert_eq!(reduction.retained_fraction, 1.0);
    assert_eq!(reduction.axial_mode_count, 1);
    let beam = 70e9 * 1e-4 / 0.685;
    assert_relative_eq!(
        reduction.axial_stiffness_n_per_m(),
        beam,
        max_relative = 1e-9
    );
    // The whole model, through the file resolver, equals the beam model.
    let resolve = |path: &str| {
        assert_eq!(path, "athena_leg_modes.toml");
        Ok(LEG_MODES.to_string())
    };
    let (model, _) = Model::from_toml_str_with(MODAL_MODEL, &resolve).unwrap();
    let k = model.stiffness().matrix;
    let k_beam = Model::athena().stiffness().matrix;
    assert!(rel_max(&k, &k_beam) < 1e-9, "{:e}", rel_max(&k, &k_beam));
    for k in model.axial_stiffnesses_n_per_m() {
        assert_relative_eq!(k, beam, max_relative = 1e-9);
    }
    // Without a resolver the model cannot be read, and says why.
    let e = Model::from_toml_str(MODAL_MODEL).unwrap_err();
    assert_eq!(e.key, "legs.modal_summary");
    assert!(e.to_string().contains("resolver"), "{e}");
}

#[test]
fn a_leg_matrix_at_a_point_of_the_leg_reproduces_the_axial_leg() {
    let text = hexaflex::input::ATHENA_TOML.replace(
        "kind = \"beam\"\nyoungs_modulus = 70e9       # E (Pa)\ncross_section = 1e-4",
        "kind = \"matrix\"\nmatrix_point = [0.0, 0.0, -0.4]\nmatrix = [[0,0,0,0,0,0],[0,0,0,0,0,0],[0,0,10218978.102189781,0,0,0],[0,0,0,0,0,0],[0,0,0,0,0,0],[0,0,0,0,0,0]]",
    );
    let (model, _) = Model::from_toml_str(&text).unwrap();
    let k_beam = Model::athena().stiffness().matrix;
    assert!(rel_max(&model.stiffness().matrix, &k_beam) < 1e-12);
}

/// A damped model whose damping is not classical: leg dampers that differ from leg to leg.
fn non_classical() -> Model {
    let mut model = Model::athena();
    for (i, leg) in model.legs.iter_mut().enumerate() {
        leg.damping_n_s_per_m = 100.0 + 150.0 * i as f64;
    }
    model
}

#[test]
fn damped_responses_satisfy_the_equation_of_motion() {
    let mut classical = Model::athena();
    classical.modal_damping = Some([0.01, 0.02, 0.03, 0.04, 0.05, 0.06]);
    for model in [non_classical(), classical] {
        let k = to_dynamic(&model.stiffness().matrix);
        let m = to_dynamic(&model.mass_matrix());
        let c = to_dynamic(&model.damping_matrix());
        let modes = Modes::try_new(&k, &m).unwrap();
        let system = DampedSystem::try_new(&modes, &c).unwrap();
        let w = DVector::from_vec(vec![0.01, -0.02, 0.005, 0.003, 0.01, -0.004]);
        let r = ImpulseResponse::try_damped(&system, &w).unwrap();
        assert_relative_eq!(&m * r.velocity(0.0), w, max_relative = 1e-9);
        assert!(r.displacement(0.0).norm() < 1e-9 * r.terms(0)[0].magnitude());
        for t in [1.3e-4, 2.1e-3, 0.0377] {
            let residual = &m * r.acceleration(t) + &c * r.velocity(t) + &k * r.displacement(t);
            let scale = (&k * r.displacement(t)).norm();
            assert!(
                residual.norm() < 1e-8 * scale,
                "t = {t}: {:e}",
                residual.norm() / scale
            );
        }
    }
}

#[test]
fn damped_modes_are_the_eigenvalues_of_the_state_matrix() {
    let model = non_classical();
    let k = to_dynamic(&model.stiffness().matrix);
    let m = to_dynamic(&model.mass_matrix());
    let c = to_dynamic(&model.damping_matrix());
    let system = DampedSystem::try_new(&Modes::try_new(&k, &m).unwrap(), &c).unwrap();
    assert!(!system.is_classical());
    // [[0, I], [-M⁻¹K, -M⁻¹C]] in physical coordinates.
    let minv = m.clone().try_inverse().unwrap();
    let mut a = DMatrix::zeros(12, 12);
    a.view_mut((0, 6), (6, 6))
        .copy_from(&DMatrix::identity(6, 6));
    a.view_mut((6, 0), (6, 6)).copy_from(&(-&minv * &k));
    a.view_mut((6, 6), (6, 6)).copy_from(&(-&minv * &c));
    let eigenvalues = a.complex_eigenvalues();
    for mode in system.modes() {
        let lambda = nalgebra::Complex::new(
            -mode.decay_rate_per_s,
            std::f64::consts::TAU * mode.frequency_hz,
        );
        let nearest = eigenvalues
            .iter()
            .map(|e| (e - lambda).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(nearest < 1e-9 * lambda.norm(), "{lambda}: {nearest:e}");
        assert_relative_eq!(
            mode.damping_ratio,
            mode.decay_rate_per_s / (std::f64::consts::TAU * mode.natural_frequency_hz),
            max_relative = 1e-12
        );
    }
}

#[test]
fn a_uniform_loss_factor_damps_every_mode_by_half_of_it() {
    let mut model = with_flexures(Model::athena());
    for leg in &mut model.legs {
        leg.loss_factor = 0.02;
    }
    let ratios = model.modal_damping_ratios().unwrap();
    for z in ratios {
        assert_relative_eq!(z, 0.01, max_relative = 1e-9);
    }
    let a = Analysis::try_new(&model, 0.01).unwrap();
    for mode in a.damped_modes.unwrap() {
        assert_relative_eq!(mode.damping_ratio, 0.01, max_relative = 1e-9);
    }
}

#[test]
fn the_contributions_add_up_to_the_frequencies() {
    let model = loaded_model(true);
    let c = frequency_contributions(&model).unwrap();
    let f = Analysis::try_new(&model, 0.01)
        .unwrap()
        .modes
        .frequencies_hz();
    for (a, b) in c.total_hz().iter().zip(f.iter()) {
        assert_relative_eq!(*a, *b, max_relative = 1e-12);
    }
    assert!(c.joints_hz.iter().all(|&d| d > 0.0), "{:?}", c.joints_hz);
    assert!(
        c.bending_hz.iter().all(|&d| d == 0.0),
        "rigid struts bend nowhere"
    );
}

#[test]
fn the_linear_system_carries_the_full_k_and_c_and_bode_peaks_are_finite() {
    let text = include_str!("../../../../examples/athena_clamped_beams.toml");
    let (model, _) = Model::from_toml_str(text).unwrap();
    let system = hexaflex::LinearSystem::of_model(&model);
    assert_eq!(*system.stiffness(), to_dynamic(&model.stiffness().matrix));
    assert_eq!(*system.damping(), to_dynamic(&model.damping_matrix()));
    // The vertical mode is pure z: at its natural frequency the receptance z/fz of
    // (K - ω² M + i ω C) is 1 / (i ω c_zz) with c_zz = 2 ζ ω m, so |H| = 1 / (2 ζ K_zz).
    let k = system.stiffness().map(|x| nalgebra::Complex::new(x, 0.0));
    let m = system.mass().map(|x| nalgebra::Complex::new(x, 0.0));
    let c = system.damping().map(|x| nalgebra::Complex::new(x, 0.0));
    let f = system.modes().unwrap().frequencies_hz()[3];
    let w = std::f64::consts::TAU * f;
    let dynamic =
        &k - &m * nalgebra::Complex::new(w * w, 0.0) + &c * nalgebra::Complex::new(0.0, w);
    let h = dynamic.try_inverse().unwrap();
    let expected = 1.0 / (2.0 * 0.01 * model.stiffness().matrix[(2, 2)]);
    assert_relative_eq!(h[(2, 2)].norm(), expected, max_relative = 1e-9);
}

mod properties {
    use super::*;
    use hexaflex::leg::beam::{BeamSection, BeamTheory};
    use proptest::prelude::*;
    use proptest::test_runner::{Config, RngSeed};

    /// The paper's hexapod with random isotropic legs: rigid struts or Timoshenko beams
    /// between random rigid, spherical or flexure joints (chains that would be rigid skipped).
    fn legs() -> impl Strategy<Value = Model> {
        prop::array::uniform6((
            any::<bool>(),
            prop::array::uniform4(prop_oneof![Just(-1.0), Just(0.0), 1e2..1e5_f64]),
            1e-11..1e-8_f64,
        ))
        .prop_map(|legs| {
            let mut model = Model::athena();
            for (props, (beam, joints, i)) in model.legs.iter_mut().zip(legs) {
                let r = |k: f64| {
                    if k < 0.0 {
                        Rotational::Rigid
                    } else {
                        Rotational::Spring { n_m_per_rad: k }
                    }
                };
                let strut = if beam {
                    Strut::Beam(
                        BeamSection::try_new(
                            70e9,
                            26e9,
                            1e-4,
                            [i, i],
                            2.0 * i,
                            BeamTheory::Timoshenko {
                                shear_coefficient: 0.85,
                            },
                        )
                        .unwrap(),
                    )
                } else {
                    Strut::Rigid
                };
                let base = Joint {
                    bending: r(joints[0]),
                    torsion: r(joints[1]),
                };
                let platform = Joint {
                    bending: r(joints[2]),
                    torsion: r(joints[3]),
                };
                if let Ok(chain) = LegChain::try_new(strut, base, platform) {
                    props.elastic = LegElastic::Chain(chain);
                }
            }
            model
        })
    }

    fn config() -> Config {
        Config {
            cases: 64,
            rng_seed: RngSeed::Fixed(0x4c45_4753),
            ..Config::default()
        }
    }

    proptest! {
        #![proptest_config(config())]

        #[test]
        fn k_is_symmetric_positive_definite_and_at_least_the_axial_k(model in legs()) {
            let k = model.stiffness().matrix;
            let scale = k.abs().max();
            prop_assert!((k - k.transpose()).abs().max() <= 1e-12 * scale);
            let axial = hexapod_stiffness(&model.geometry, &model.axial_stiffnesses_n_per_m(), &model.reference_m).matrix;
            // Bending and joints only add: K - K_axial is positive semi-definite.
            let extra = nalgebra::SymmetricEigen::new(k - axial).eigenvalues;
            prop_assert!(extra.min() >= -1e-9 * scale, "{extra}");
        }

        #[test]
        fn rotating_everything_rotates_k_and_moving_the_reference_keeps_the_frequencies(
            model in legs(),
            angles in prop::array::uniform3(-3.0..3.0_f64),
            shift in prop::array::uniform3(-1.0..1.0_f64),
        ) {
            let q = Rotation3::from_euler_angles(angles[0], angles[1], angles[2]);
            let mut rotated = model.clone();
            rotated.geometry = hexaflex::geometry::Geometry::try_from_points(
                model.geometry.base_points().map(|p| q * p),
                model.geometry.platform_points().map(|p| q * p),
            ).unwrap();
            let q6 = hexaflex::math::rotation6(&q);
            let expected = q6 * model.stiffness().matrix * q6.transpose();
            prop_assert!(rel_max(&rotated.stiffness().matrix, &expected) < 1e-9);
            let mut moved_model = model.clone();
            moved_model.reference_m += Vec3::from(shift);
            let f0 = Analysis::try_new(&model, 0.01).unwrap().modes.frequencies_hz();
            let f1 = Analysis::try_new(&moved_model, 0.01).unwrap().modes.frequencies_hz();
            for (a, b) in f0.iter().zip(f1.iter()) {
                prop_assert!((a - b).abs() <= 1e-8 * a, "{a} vs {b}");
            }
        }
    }
}
