//! The nonlinear multibody hexapod against independent computations: a free rigid body's
//! invariants and Dzhanibekov's flip, the integrator's order, the linear model at tiny
//! amplitude, finite differences of the assembled mass matrix and velocity-product terms, the
//! massless linearisation against `K`, and the massive one against the struts' kinetic energy.

use approx::assert_relative_eq;
use hexaflex::geometry::leg_frame;
use hexaflex::inertia::RigidBody;
use hexaflex::leg::{StrutBody, StrutMass};
use hexaflex::math::{Mat3, Vec3};
use hexaflex::model::{Base, Model};
use hexaflex::multibody::body::{BodyInertia, MassMatrix, PointMotion, Speeds};
use hexaflex::multibody::dynamics::{DynamicsError, Pose, State};
use hexaflex::multibody::integrator::{LieDynamics, Rkmk4};
use hexaflex::multibody::strut::{StrutPose, direction_on_free_body, with_leg_mass_ratio};
use hexaflex::multibody::{
    Hexapod, SimulationOptions, linearize, rotation, simulate, simulation::DEFAULT_STEPS_PER_PERIOD,
};
use hexaflex::response::ImpulseResponse;
use hexaflex::system::LinearSystem;
use nalgebra::{DMatrix, DVector, UnitQuaternion};

/// One free rigid body, its pose at its centre of mass, no forces.
struct FreeBody(BodyInertia);

impl LieDynamics for FreeBody {
    fn free_bodies(&self) -> usize {
        1
    }
    fn rates(&self, state: &State) -> Result<(Speeds, f64), DynamicsError> {
        let r = state.poses[0].rotation.to_rotation_matrix().into_inner();
        let motion = self
            .0
            .free_motion(state.poses[0].position_m, r, 0, &state.speeds);
        let mut m = MassMatrix::zeros();
        let mut q = Speeds::zeros();
        self.0.accumulate(&motion, &Vec3::zeros(), &mut m, &mut q);
        let m6 = m.fixed_view::<6, 6>(0, 0).into_owned();
        let q6 = q.fixed_rows::<6>(0).into_owned();
        let mut out = Speeds::zeros();
        out.fixed_rows_mut::<6>(0)
            .copy_from(&m6.cholesky().unwrap().solve(&q6));
        Ok((out, 0.0))
    }
}

fn spinning_body(omega: Vec3) -> (FreeBody, State) {
    let body = BodyInertia {
        mass_kg: 2.0,
        inertia_kg_m2: Mat3::from_diagonal(&Vec3::new(1.0, 2.0, 3.0)),
        center_of_mass_m: Vec3::zeros(),
    };
    let mut speeds = Speeds::zeros();
    speeds[0] = 0.1;
    speeds.fixed_rows_mut::<3>(3).copy_from(&omega);
    let state = State {
        time_s: 0.0,
        poses: [Pose::default(); 2],
        speeds,
        dissipated_j: 0.0,
    };
    (FreeBody(body), state)
}

fn invariants(body: &FreeBody, s: &State) -> (f64, Vec3) {
    let r = s.poses[0].rotation.to_rotation_matrix().into_inner();
    let i = body.0.world_inertia(&r);
    let w = s.speeds.fixed_rows::<3>(3).into_owned();
    (0.5 * w.dot(&(i * w)), i * w)
}

#[test]
fn a_free_body_keeps_energy_and_momentum_and_flips_about_its_intermediate_axis() {
    let (body, mut state) = spinning_body(Vec3::new(1e-3, 2.0, 1e-3));
    let (e0, h0) = invariants(&body, &state);
    let integrator = Rkmk4 { step_s: 2e-3 };
    let mut min_alignment = 1.0_f64;
    let mut max_alignment = -1.0_f64;
    for _ in 0..10_000 {
        state = integrator.step(&body, &state).unwrap();
        // The intermediate (y) body axis against the fixed angular momentum.
        let axis = state.poses[0].rotation * Vec3::y();
        let alignment = axis.dot(&h0) / h0.norm();
        min_alignment = min_alignment.min(alignment);
        max_alignment = max_alignment.max(alignment);
    }
    let (e, h) = invariants(&body, &state);
    assert_relative_eq!(e, e0, max_relative = 1e-9);
    assert_relative_eq!(h, h0, epsilon = 1e-9 * h0.norm());
    // The centre of mass moved uniformly: x = v t.
    assert_relative_eq!(
        state.poses[0].position_m.x,
        0.1 * state.time_s,
        max_relative = 1e-12
    );
    // Dzhanibekov: the axis starts along H, turns over (alignment near -1) and comes back.
    assert!(
        min_alignment < -0.99,
        "no flip: min alignment {min_alignment}"
    );
    assert!(max_alignment > 0.999);
    // The rotation stayed a rotation.
    assert_relative_eq!(state.poses[0].rotation.norm(), 1.0, epsilon = 1e-15);
}

#[test]
fn rkmk4_converges_at_order_four_on_the_free_body() {
    let run = |h: f64| {
        let (body, mut state) = spinning_body(Vec3::new(0.3, 2.0, -0.7));
        let steps = (1.0 / h).round() as usize;
        let integrator = Rkmk4 { step_s: h };
        for _ in 0..steps {
            state = integrator.step(&body, &state).unwrap();
        }
        (state.poses[0].rotation, state.speeds)
    };
    let (r_ref, w_ref) = run(1.0 / 1600.0);
    let error = |h: f64| {
        let (r, w) = run(h);
        rotation::log(&(r * r_ref.inverse())).norm() + (w - w_ref).norm()
    };
    let (e1, e2) = (error(1.0 / 50.0), error(1.0 / 100.0));
    let order = (e1 / e2).log2();
    eprintln!("RKMK4 free body: errors {e1:e}, {e2:e}, order {order}");
    assert!(
        (3.7..4.3).contains(&order),
        "observed order {order} ({e1:e}, {e2:e})"
    );
}

/// A model's multibody hexapod after the impulse `impulse` from rest, run for `duration_s` at
/// `steps_per_period` steps per period of its highest linearised mode.
pub(crate) fn run_athena(
    model: &Model,
    impulse: [f64; 6],
    duration_s: f64,
    steps_per_period: usize,
) -> (Hexapod, hexaflex::multibody::Trajectory, f64) {
    let hexapod = Hexapod::try_new(model).unwrap();
    let f_max = linearize(&hexapod)
        .unwrap()
        .modes()
        .unwrap()
        .frequencies_hz()
        .max();
    let step_s = 1.0 / (f_max * steps_per_period as f64);
    let mut w = Speeds::zeros();
    for (i, v) in impulse.iter().enumerate() {
        w[i] = *v;
    }
    let initial = hexapod.impulse_state(&w).unwrap();
    let t = simulate(
        &hexapod,
        &initial,
        &SimulationOptions {
            step_s,
            duration_s,
            sample_every: 1,
        },
    )
    .unwrap();
    (hexapod, t, step_s)
}

#[test]
fn a_platform_on_six_springs_at_tiny_amplitude_follows_the_linear_model() {
    let model = Model::athena();
    let modes = LinearSystem::of_model(&model).modes().unwrap();
    let mut errors = Vec::new();
    for scale in [1.0, 10.0] {
        let impulse = [0.01 * scale, 0.0, 0.0, 0.0, 0.005 * scale, 0.002 * scale];
        let (_, trajectory, step_s) = run_athena(&model, impulse, 0.02, DEFAULT_STEPS_PER_PERIOD);
        let analytic = ImpulseResponse::new(&modes, &DVector::from_row_slice(&impulse));
        let mut worst = 0.0_f64;
        let mut peak = 0.0_f64;
        for (k, x) in trajectory.displacements.iter().enumerate() {
            let expected = analytic.displacement(k as f64 * step_s);
            for i in 0..6 {
                worst = worst.max((x[i] - expected[i]).abs());
                peak = peak.max(expected[i].abs());
            }
        }
        errors.push(worst / peak);
    }
    eprintln!("tiny amplitude: relative errors {errors:?}");
    // Geometric nonlinearity is of relative size |x| / l ≈ 2e-6 here; the integrator's is 1e-9.
    assert!(errors[0] < 2e-5, "relative error {}", errors[0]);
    // And it grows with the amplitude, as a nonlinearity must.
    assert!(errors[1] > 5.0 * errors[0], "{errors:?}");
}

#[test]
fn the_undamped_energy_drifts_below_1e6_over_half_a_second_and_falls_at_order_four() {
    let model = Model::athena();
    // tz and tx excite the 193 and 400 Hz modes: the worst case for the step.
    let drift = |spp: usize| {
        run_athena(&model, [0.0, 0.0, 0.0, 0.01, 0.0, 0.0], 0.5, spp)
            .1
            .energy_relative_drift
    };
    let (d1, d2) = (
        drift(DEFAULT_STEPS_PER_PERIOD),
        drift(2 * DEFAULT_STEPS_PER_PERIOD),
    );
    eprintln!("energy drift over 0.5 s: {d1:e} (200/period), {d2:e} (400/period)");
    assert!(d1 < 1e-6, "drift {d1:e}");
    let order = (d1 / d2).log2();
    assert!(order > 3.7, "drift falls at order {order} ({d1:e}, {d2:e})");
}

fn free_base_athena() -> Model {
    let mut model = Model::athena();
    model.base = Base::Free(RigidBody {
        mass_kg: 80.0,
        inertia_kg_m2: Mat3::new(40.0, 1.0, -2.0, 1.0, 50.0, 0.5, -2.0, 0.5, 60.0),
        center_of_mass_m: Vec3::new(0.05, -0.02, -1.1),
    });
    model
}

#[test]
fn the_massless_linearisation_reproduces_k_and_m() {
    for model in [Model::athena(), free_base_athena()] {
        let hexapod = Hexapod::try_new(&model).unwrap();
        let lin = linearize(&hexapod).unwrap();
        let expected = LinearSystem::of_model(&model);
        let k = lin.system().stiffness();
        let scale = hexaflex::math::max_abs(expected.stiffness());
        let err = hexaflex::math::max_abs(&(k - expected.stiffness())) / scale;
        eprintln!(
            "massless K relative error {err:e}, fd estimate {:e}",
            lin.stiffness_fd_error()
        );
        assert!(err < 1e-8, "K relative error {err:e}");
        assert!(lin.stiffness_fd_error() < 1e-8);
        assert_relative_eq!(lin.system().mass(), expected.mass(), epsilon = 1e-12);
        let f = lin.modes().unwrap().frequencies_hz();
        let f0 = expected.modes().unwrap().frequencies_hz();
        for (a, b) in f.iter().zip(f0.iter()) {
            assert!((a - b).abs() <= 1e-8 * b.max(1.0), "{a} vs {b}");
        }
    }
}

/// A state off equilibrium with all speeds non-zero.
fn off_equilibrium(hexapod: &Hexapod) -> State {
    off_equilibrium_by(hexapod, 0.02)
}

/// A state displaced by about `scale` (m, rad) in every coordinate, all speeds non-zero.
pub(crate) fn off_equilibrium_by(hexapod: &Hexapod, scale: f64) -> State {
    let n = hexapod.speeds_len();
    let q = Speeds::from_fn(|i, _| {
        if i < n {
            scale * ((i as f64) * 1.7 + 0.3).sin()
        } else {
            0.0
        }
    });
    let nu = Speeds::from_fn(|i, _| {
        if i < n {
            0.9 * ((i as f64) * 2.3 + 1.1).cos()
        } else {
            0.0
        }
    });
    hexapod.state_at(&q, &nu)
}

/// The state moved along its speeds for a time `t` (ν constant: `x + v t`, `exp(ω t) R`).
fn moved(hexapod: &Hexapod, s: &State, t: f64) -> State {
    let mut out = *s;
    for k in 0..hexapod.speeds_len() / 6 {
        let v = s.speeds.fixed_rows::<3>(6 * k).into_owned();
        let w = s.speeds.fixed_rows::<3>(6 * k + 3).into_owned();
        out.poses[k] = Pose {
            position_m: s.poses[k].position_m + t * v,
            rotation: rotation::exp(&(t * w)) * s.poses[k].rotation,
        };
    }
    out
}

/// A strut body's centre of mass, rotation, analytic twist, analytic bias and inertia.
type StrutBodyState = (Vec3, Mat3, [f64; 6], [f64; 6], BodyInertia);

/// Each strut body's (centre of mass, rotation, analytic twist, analytic bias) at a state.
fn strut_bodies(hexapod: &Hexapod, s: &State) -> Vec<StrutBodyState> {
    let nu = &s.speeds;
    let rp = s.poses[0].rotation.to_rotation_matrix().into_inner();
    let rb = if hexapod.is_free_base() {
        s.poses[1].rotation.to_rotation_matrix().into_inner()
    } else {
        Mat3::identity()
    };
    let mut out = Vec::new();
    for strut in hexapod.struts() {
        let p =
            PointMotion::on_free_body(s.poses[0].position_m, rp * strut.platform_point_m, 0, nu);
        let (b, a) = if hexapod.is_free_base() {
            (
                PointMotion::on_free_body(s.poses[1].position_m, rb * strut.base_point_m, 6, nu),
                direction_on_free_body(rb * strut.joint_axis, 6, nu),
            )
        } else {
            (
                PointMotion::fixed(hexapod.reference_m() + strut.base_point_m),
                PointMotion::fixed(strut.joint_axis),
            )
        };
        let m = strut.motion(&b, &p, &a, &rb, nu).unwrap();
        for (body, motion) in [(strut.lower, m.lower), (strut.upper, m.upper)] {
            if let (Some(body), Some(motion)) = (body, motion) {
                let twist: [f64; 6] = motion.twist.into();
                let bias: [f64; 6] = motion.bias.into();
                out.push((motion.center_of_mass_m, motion.rotation, twist, bias, body));
            }
        }
    }
    out
}

fn general_struts(model: &Model) -> Model {
    let mut model = model.clone();
    for (i, leg) in model.legs.iter_mut().enumerate() {
        let k = i as f64;
        let inertia = |a: f64| Mat3::new(a, 1e-4, 2e-4, 1e-4, 1.2 * a, -1e-4, 2e-4, -1e-4, 0.3 * a);
        leg.strut = StrutMass::Bodies {
            lower: StrutBody {
                mass_kg: 0.08 + 0.01 * k,
                inertia_kg_m2: inertia(2e-3),
                center_of_mass_m: Vec3::new(0.01, -0.005, 0.15),
            },
            upper: StrutBody {
                mass_kg: 0.05,
                inertia_kg_m2: inertia(1e-3),
                center_of_mass_m: Vec3::new(-0.004, 0.006, -0.2),
            },
        };
    }
    model
}

#[test]
fn strut_body_velocities_and_velocity_products_match_finite_differences() {
    for model in [
        general_struts(&Model::athena()),
        general_struts(&free_base_athena()),
    ] {
        let hexapod = Hexapod::try_new(&model).unwrap();
        let s = off_equilibrium(&hexapod);
        let h = 1e-5;
        let now = strut_bodies(&hexapod, &s);
        let plus = strut_bodies(&hexapod, &moved(&hexapod, &s, h));
        let minus = strut_bodies(&hexapod, &moved(&hexapod, &s, -h));
        for ((c, r, twist, bias, _), ((cp, rp, tp, _, _), (cm, rm, tm, _, _))) in
            now.iter().zip(plus.iter().zip(minus.iter()))
        {
            let v_fd = (cp - cm) / (2.0 * h);
            let w_fd =
                rotation::log(&UnitQuaternion::from_matrix(&(rp * rm.transpose()))) / (2.0 * h);
            let a_fd = (cp - 2.0 * c + cm) / (h * h);
            let alpha_fd =
                (Vec3::new(tp[3], tp[4], tp[5]) - Vec3::new(tm[3], tm[4], tm[5])) / (2.0 * h);
            let a_lin =
                (Vec3::new(tp[0], tp[1], tp[2]) - Vec3::new(tm[0], tm[1], tm[2])) / (2.0 * h);
            let _ = r;
            assert_relative_eq!(
                Vec3::new(twist[0], twist[1], twist[2]),
                v_fd,
                epsilon = 1e-8
            );
            assert_relative_eq!(
                Vec3::new(twist[3], twist[4], twist[5]),
                w_fd,
                epsilon = 1e-8
            );
            // ν̇ = 0 along the path: the body's acceleration is its velocity-product term.
            assert_relative_eq!(Vec3::new(bias[0], bias[1], bias[2]), a_fd, epsilon = 1e-4);
            assert_relative_eq!(Vec3::new(bias[0], bias[1], bias[2]), a_lin, epsilon = 1e-8);
            assert_relative_eq!(
                Vec3::new(bias[3], bias[4], bias[5]),
                alpha_fd,
                epsilon = 1e-8
            );
        }
    }
}

#[test]
fn the_assembled_mass_matrix_and_velocity_products_match_the_kinetic_energy() {
    for model in [
        general_struts(&Model::athena()),
        general_struts(&free_base_athena()),
    ] {
        let hexapod = Hexapod::try_new(&model).unwrap();
        let n = hexapod.speeds_len();
        let s = off_equilibrium(&hexapod);
        let a = hexapod.assemble(&s).unwrap();
        // M by finite differences of every body's pose along each unit speed.
        let h = 1e-6;
        let mut m_fd = DMatrix::<f64>::zeros(n, n);
        let columns: Vec<Vec<(Vec3, Vec3)>> = (0..n)
            .map(|j| {
                let mut e = s;
                e.speeds = Speeds::zeros();
                e.speeds[j] = 1.0;
                let p = strut_bodies(&hexapod, &moved(&hexapod, &e, h));
                let q = strut_bodies(&hexapod, &moved(&hexapod, &e, -h));
                p.iter()
                    .zip(q.iter())
                    .map(|((cp, rp, ..), (cm, rm, ..))| {
                        (
                            (cp - cm) / (2.0 * h),
                            rotation::log(&UnitQuaternion::from_matrix(&(rp * rm.transpose())))
                                / (2.0 * h),
                        )
                    })
                    .collect()
            })
            .collect();
        let bodies = strut_bodies(&hexapod, &s);
        for (b, (_, r, _, _, body)) in bodies.iter().enumerate() {
            let inertia = body.world_inertia(r);
            for i in 0..n {
                for j in 0..n {
                    let (vi, wi) = columns[i][b];
                    let (vj, wj) = columns[j][b];
                    m_fd[(i, j)] += body.mass_kg * vi.dot(&vj) + wi.dot(&(inertia * wj));
                }
            }
        }
        // The free bodies, directly.
        let mut free = MassMatrix::zeros();
        let mut dummy = Speeds::zeros();
        let rp = s.poses[0].rotation.to_rotation_matrix().into_inner();
        let platform = hexapod.platform();
        platform.accumulate(
            &platform.free_motion(s.poses[0].position_m, rp, 0, &s.speeds),
            &Vec3::zeros(),
            &mut free,
            &mut dummy,
        );
        let m_lib = DMatrix::from_fn(n, n, |i, j| a.mass[(i, j)]);
        let struts_lib = &m_lib - DMatrix::from_fn(n, n, |i, j| free[(i, j)]);
        let struts_lib = if hexapod.is_free_base() {
            // Remove the base body's block too: compare the struts only.
            let mut base_only = MassMatrix::zeros();
            let zero = Model::athena();
            let _ = zero;
            let rb = s.poses[1].rotation.to_rotation_matrix().into_inner();
            let Base::Free(b) = model.base else {
                unreachable!()
            };
            let base = BodyInertia {
                mass_kg: b.mass_kg,
                inertia_kg_m2: b.inertia_kg_m2,
                center_of_mass_m: b.center_of_mass_m - model.reference_m,
            };
            base.accumulate(
                &base.free_motion(s.poses[1].position_m, rb, 6, &s.speeds),
                &Vec3::zeros(),
                &mut base_only,
                &mut dummy,
            );
            struts_lib - DMatrix::from_fn(n, n, |i, j| base_only[(i, j)])
        } else {
            struts_lib
        };
        let scale = hexaflex::math::max_abs(&m_fd);
        assert!(
            hexaflex::math::max_abs(&(&struts_lib - &m_fd)) < 1e-7 * scale,
            "mass matrix mismatch"
        );
        // Velocity products: with undamped legs, Q(ν) - Q(0) = Q_vp must satisfy the power
        // balance νᵀ Q_vp = -½ νᵀ Ṁ ν (Ṁ along the motion, by central differences).
        let mut rest = s;
        rest.speeds = Speeds::zeros();
        let q_vp = a.forces - hexapod.assemble(&rest).unwrap().forces;
        let hm = 1e-6;
        let m_plus = hexapod.assemble(&moved(&hexapod, &s, hm)).unwrap().mass;
        let m_minus = hexapod.assemble(&moved(&hexapod, &s, -hm)).unwrap().mass;
        let m_dot = (m_plus - m_minus) / (2.0 * hm);
        let lhs = s.speeds.dot(&q_vp);
        let rhs = -0.5 * s.speeds.dot(&(m_dot * s.speeds));
        eprintln!(
            "power balance {lhs:e} vs {rhs:e}; mass fd {:e}",
            hexaflex::math::max_abs(&(&struts_lib - &m_fd)) / scale
        );
        assert_relative_eq!(lhs, rhs, max_relative = 1e-6);
        assert!(
            lhs.abs() > 1e-6,
            "the test needs non-trivial velocity products ({lhs})"
        );
    }
}

/// The strut's exact small-motion mass matrix, independently: points of each slender rod at
/// two-point Gauss nodes (exact for a uniform rod, whose kinetic energy density is quadratic
/// along it), moved by exact inverse kinematics, velocities by central differences.
fn rods_kinetic_energy_matrix(model: &Model, mass_kg: f64) -> DMatrix<f64> {
    let o = model.reference_m;
    let h = 1e-7;
    let mut m = DMatrix::zeros(6, 6);
    let gauss = [0.5 - 0.5 / 3f64.sqrt(), 0.5 + 0.5 / 3f64.sqrt()];
    for leg in model.geometry.legs() {
        let half = 0.5 * leg.length_m;
        // Velocities of the quadrature points per unit platform twist.
        let velocities: Vec<Vec<Vec3>> = (0..6)
            .map(|j| {
                let point = |t: f64| {
                    let mut x = [0.0; 6];
                    x[j] = t;
                    let rot = rotation::exp(&Vec3::new(x[3], x[4], x[5]));
                    let p = o + Vec3::new(x[0], x[1], x[2]) + rot * (leg.platform_point_m - o);
                    let u = (p - leg.base_point_m).normalize();
                    let mut pts = Vec::new();
                    for g in gauss {
                        pts.push(leg.base_point_m + g * half * u); // lower rod, from the base
                        pts.push(p - g * half * u); // upper rod, from the platform
                    }
                    pts
                };
                point(h)
                    .iter()
                    .zip(point(-h).iter())
                    .map(|(a, b)| (a - b) / (2.0 * h))
                    .collect()
            })
            .collect();
        // Each rod has mass m/2; each Gauss node carries half of it.
        let node_mass = 0.25 * mass_kg;
        for i in 0..6 {
            for j in 0..6 {
                for (vi, vj) in velocities[i].iter().zip(&velocities[j]) {
                    m[(i, j)] += node_mass * vi.dot(vj);
                }
            }
        }
    }
    m
}

#[test]
fn the_massive_linearisation_matches_the_struts_kinetic_energy() {
    let base = Model::athena();
    for ratio in [1e-3, 1e-2] {
        let model = with_leg_mass_ratio(&base, ratio).unwrap();
        let hexapod = Hexapod::try_new(&model).unwrap();
        let lin = linearize(&hexapod).unwrap();
        let struts = lin.system().mass() - LinearSystem::of_model(&base).mass();
        let expected = rods_kinetic_energy_matrix(&base, ratio * base.platform.mass_kg);
        let scale = hexaflex::math::max_abs(&expected);
        let err = hexaflex::math::max_abs(&(&struts - &expected)) / scale;
        eprintln!("ratio {ratio}: strut mass matrix relative error {err:e}");
        assert!(err < 1e-7, "strut mass matrix relative error {err:e}");
        // The closed form in strut.rs agrees as well.
        let closed: MassMatrix = hexapod
            .struts()
            .iter()
            .map(|s| s.small_motion_mass_matrix(false))
            .sum();
        let closed = DMatrix::from_fn(6, 6, |i, j| closed[(i, j)]);
        assert!(hexaflex::math::max_abs(&(&closed - &expected)) < 1e-7 * scale);
        // The stiffness does not depend on the struts' mass.
        let k_err = hexaflex::math::max_abs(
            &(lin.system().stiffness() - LinearSystem::of_model(&base).stiffness()),
        ) / hexaflex::math::max_abs(LinearSystem::of_model(&base).stiffness());
        assert!(k_err < 1e-8);
    }
}

/// General strut bodies: the universal joint's orientation from its two gimbal angles (an
/// independent construction of the strut frame), kinetic energy by finite differences.
#[test]
fn general_strut_bodies_match_a_gimbal_angle_kinetic_energy() {
    let base = Model::athena();
    let model = general_struts(&base);
    let hexapod = Hexapod::try_new(&model).unwrap();
    let lin = linearize(&hexapod).unwrap();
    let struts = lin.system().mass() - LinearSystem::of_model(&base).mass();
    let o = model.reference_m;
    let h = 1e-7;
    let mut expected = DMatrix::<f64>::zeros(6, 6);
    for (leg, props) in model.geometry.legs().iter().zip(model.legs.iter()) {
        let StrutMass::Bodies { lower, upper } = props.strut else {
            unreachable!()
        };
        let r0 = leg_frame(&leg.unit);
        let (x0, y0) = (r0 * Vec3::x(), r0 * Vec3::y());
        // Bodies' (centre of mass, rotation) at a platform twist x.
        let bodies = |x: [f64; 6]| {
            let rot = rotation::exp(&Vec3::new(x[3], x[4], x[5]));
            let p = o + Vec3::new(x[0], x[1], x[2]) + rot * (leg.platform_point_m - o);
            let u = (p - leg.base_point_m).normalize();
            let ul = r0.inverse() * u;
            let theta2 = -ul.y.asin();
            let theta1 = ul.x.atan2(ul.z);
            let rs = UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(y0), theta1)
                * UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(x0), theta2)
                * UnitQuaternion::from_rotation_matrix(&r0);
            [
                (leg.base_point_m + rs * lower.center_of_mass_m, rs),
                (p + rs * upper.center_of_mass_m, rs),
            ]
        };
        let rates: Vec<[(Vec3, Vec3); 2]> = (0..6)
            .map(|j| {
                let mut xp = [0.0; 6];
                xp[j] = h;
                let mut xm = [0.0; 6];
                xm[j] = -h;
                let (bp, bm) = (bodies(xp), bodies(xm));
                std::array::from_fn(|k| {
                    (
                        (bp[k].0 - bm[k].0) / (2.0 * h),
                        rotation::log(&(bp[k].1 * bm[k].1.inverse())) / (2.0 * h),
                    )
                })
            })
            .collect();
        for (k, body) in [lower, upper].iter().enumerate() {
            let inertia = r0.matrix() * body.inertia_kg_m2 * r0.matrix().transpose();
            for i in 0..6 {
                for j in 0..6 {
                    let (vi, wi) = rates[i][k];
                    let (vj, wj) = rates[j][k];
                    expected[(i, j)] += body.mass_kg * vi.dot(&vj) + wi.dot(&(inertia * wj));
                }
            }
        }
    }
    let scale = hexaflex::math::max_abs(&expected);
    let err = hexaflex::math::max_abs(&(&struts - &expected)) / scale;
    eprintln!("general bodies: relative error {err:e}");
    assert!(err < 1e-7, "relative error {err:e}");
}

#[test]
fn a_massive_hexapod_conserves_energy_at_large_amplitude() {
    // 1% struts, a large impulse (mm motions): the nonlinear terms matter, energy must hold.
    let model = general_struts(&free_base_athena());
    let (_, t, _) = run_athena(
        &model,
        [20.0, -10.0, 30.0, 5.0, -8.0, 12.0],
        0.02,
        DEFAULT_STEPS_PER_PERIOD,
    );
    eprintln!("large amplitude drift {:e}", t.energy_relative_drift);
    assert!(
        t.energy_relative_drift < 1e-7,
        "drift {:e}",
        t.energy_relative_drift
    );
    let peak = t.displacements.iter().map(|x| x.norm()).fold(0.0, f64::max);
    assert!(peak > 1e-3, "amplitude {peak}");
}

#[test]
fn a_leg_through_zero_length_is_an_error_with_time_and_state() {
    let model = Model::athena();
    let hexapod = Hexapod::try_new(&model).unwrap();
    // 1000 N s down on 10 kg: the platform dives through the base.
    let mut w = Speeds::zeros();
    w[2] = -1e4;
    let initial = hexapod.impulse_state(&w).unwrap();
    let err = simulate(
        &hexapod,
        &initial,
        &SimulationOptions {
            step_s: 1e-6,
            duration_s: 0.01,
            sample_every: 10,
        },
    )
    .unwrap_err();
    let text = err.to_string();
    eprintln!("{text}");
    assert!(text.contains("simulation stopped at t = "), "{text}");
    assert!(
        text.contains("zero length") || text.contains("gimbal"),
        "{text}"
    );
    assert!(text.contains("state: displacement"), "{text}");
}

#[test]
fn an_unstable_step_is_reported_as_divergence() {
    let model = Model::athena();
    let hexapod = Hexapod::try_new(&model).unwrap();
    let mut w = Speeds::zeros();
    w[3] = 0.01;
    let initial = hexapod.impulse_state(&w).unwrap();
    // ω h = 2π 400 Hz 2 ms = 5 > 2√2: RK4 is unstable.
    let err = simulate(
        &hexapod,
        &initial,
        &SimulationOptions {
            step_s: 2e-3,
            duration_s: 1.0,
            sample_every: 1,
        },
    )
    .unwrap_err();
    assert!(err.to_string().contains("diverged"), "{err}");
}

#[test]
fn unbalanced_preloads_and_bad_mass_ratios_are_errors() {
    let mut model = Model::athena();
    model.legs[0].preload_n = 100.0;
    assert!(matches!(
        Hexapod::try_new(&model),
        Err(hexaflex::multibody::MultibodyError::PreloadNotBalanced { .. })
    ));
    for r in [0.0, -0.1, 1.5, f64::NAN] {
        assert!(with_leg_mass_ratio(&Model::athena(), r).is_err());
    }
    assert!(with_leg_mass_ratio(&Model::athena(), 1.0).is_ok());
    let _ = StrutPose::try_new;
}

#[test]
fn the_closed_form_rigid_platform_is_the_generic_assembly() {
    // Massless struts on a fixed base take the closed form; it must be the generic Kane
    // assembly to round-off, off equilibrium, with an off-centre mass, dampers and preloads
    // that balance (the 6-6 mount's symmetric legs all carrying one tension would not).
    let mut model = Model::athena();
    model.platform.center_of_mass_m = Vec3::new(0.03, -0.02, 0.05);
    model.gravity_m_per_s2 = Vec3::new(0.5, -1.0, -9.81);
    for leg in &mut model.legs {
        leg.damping_n_s_per_m = 150.0;
    }
    let hexapod = Hexapod::try_new(&model).unwrap();
    let state = off_equilibrium(&hexapod);
    let fast = hexapod.assemble(&state).unwrap();
    let generic = hexapod.assemble_generic(&state).unwrap();
    let scale = |m: &MassMatrix| m.amax();
    assert!((fast.mass - generic.mass).amax() < 1e-13 * scale(&generic.mass));
    assert!((fast.forces - generic.forces).amax() < 1e-11 * generic.forces.amax());
    assert_relative_eq!(fast.kinetic_j, generic.kinetic_j, max_relative = 1e-13);
    assert_relative_eq!(fast.potential_j, generic.potential_j, max_relative = 1e-11);
    assert_relative_eq!(
        fast.dissipation_w,
        generic.dissipation_w,
        max_relative = 1e-12
    );
    for i in 0..6 {
        assert_relative_eq!(
            fast.lengths_m[i],
            generic.lengths_m[i],
            max_relative = 1e-15
        );
        assert_relative_eq!(
            fast.length_rates_m_per_s[i],
            generic.length_rates_m_per_s[i],
            max_relative = 1e-12
        );
    }
    assert!(fast.dissipation_w > 0.0 && fast.forces.amax() > 0.0);
    // The accelerations, with and without a load, agree with solving the generic terms.
    let load = Speeds::from_fn(|i, _| if i < 6 { 3.0 - i as f64 } else { 0.0 });
    let (a, p) = hexapod.accelerations_under(&state, &load).unwrap();
    let expected = hexapod
        .solve(&generic.mass, &(generic.forces + load))
        .unwrap();
    assert!((a - expected).amax() < 1e-11 * expected.amax());
    assert_relative_eq!(p, generic.dissipation_w, max_relative = 1e-12);
}

/// The heavy-payload rig on soft legs (1e5 N/m: the weight's geometric stiffness is 0.5% of
/// `K`), a tilted field and an off-centre payload; without `[environment]` when `gravity` is
/// false.
fn soft_rig(gravity: bool) -> Model {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/heavy_payload_rig.toml"
    );
    let text = std::fs::read_to_string(path).unwrap();
    let mut text = text
        .replace("stiffness = 6.0e7", "stiffness = 1.0e5")
        .replace(
            "center_of_mass = [0.0, 0.0, 0.35]",
            "center_of_mass = [0.03, -0.02, 0.35]",
        )
        .replace(
            "gravity = [0.0, 0.0, -9.81]",
            "gravity = [1.5, -2.0, -9.81]",
        );
    if !gravity {
        let at = text.find("[environment]").unwrap();
        text.truncate(at);
    }
    Model::from_toml_str(&text).unwrap().0
}

/// Under gravity the multibody model finds the legs' tensions from its own statics, and its
/// linearisation about the loaded pose is the equivalent model's `K` with the geometric terms
/// of `preload.rs` (string terms, the rotation of the lever arms, the weight's own), which an
/// unloaded `K` is not.
#[test]
fn under_gravity_the_linearisation_is_the_loaded_k() {
    let loaded = soft_rig(true);
    let lin = linearize(&Hexapod::try_new(&loaded).unwrap()).unwrap();
    let k = lin.system().stiffness();
    let relative = |m: &Model| {
        let expected = LinearSystem::of_model(m);
        hexaflex::math::max_abs(&(k - expected.stiffness()))
            / hexaflex::math::max_abs(expected.stiffness())
    };
    let (err, unloaded) = (relative(&loaded), relative(&soft_rig(false)));
    eprintln!("loaded K: relative error {err:e}; against the unloaded K {unloaded:e}");
    assert!(err < 1e-8, "K relative error {err:e}");
    assert!(unloaded > 1e-3, "gravity changed K by only {unloaded:e}");
}

/// Left at rest at the nominal pose under gravity, the platform stays there (the weights of the
/// platform and of the strut bodies are carried), and an impulse under gravity keeps the total
/// energy (kinetic, elastic and the weights' potential).
#[test]
fn under_gravity_rest_is_an_equilibrium_and_energy_is_kept() {
    let massless = soft_rig(true);
    for model in [
        massless.clone(),
        with_leg_mass_ratio(&massless, 0.01).unwrap(),
    ] {
        let hexapod = Hexapod::try_new(&model).unwrap();
        let rest = hexapod.assemble(&hexapod.equilibrium()).unwrap();
        let weight = model.platform.mass_kg * 9.81;
        assert!(
            rest.forces.amax() < 1e-10 * weight,
            "net force at rest {:e} N",
            rest.forces.amax()
        );
        let t = simulate(
            &hexapod,
            &hexapod.impulse_state(&Speeds::zeros()).unwrap(),
            &SimulationOptions {
                step_s: 1e-4,
                duration_s: 0.05,
                sample_every: 10,
            },
        )
        .unwrap();
        let drift = t.displacements.iter().map(|x| x.amax()).fold(0.0, f64::max);
        assert!(drift < 1e-12, "the platform moved {drift:e} from rest");
        let (_, t, _) = run_athena(&model, [30.0, 0.0, -50.0, 0.0, 8.0, 0.0], 0.05, 200);
        let peak = t.displacements.iter().map(|x| x.norm()).fold(0.0, f64::max);
        eprintln!(
            "under gravity: drift {:e}, peak {peak:e}",
            t.energy_relative_drift
        );
        assert!(
            t.energy_relative_drift < 1e-7,
            "drift {:e}",
            t.energy_relative_drift
        );
        assert!(peak > 1e-3, "amplitude {peak}");
    }
}
