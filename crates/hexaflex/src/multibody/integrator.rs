//! The Lie-group integrator: the classical fourth-order Runge-Kutta method in its
//! Runge-Kutta-Munthe-Kaas form (RKMK4) on `(R³ × SO(3))ⁿ × Rᵐ`.
//!
//! # Method (Munthe-Kaas 1999; Hairer, Lubich and Wanner, *Geometric Numerical Integration*,
//! §IV.8.2)
//!
//! Each free body's rotation is advanced as `R = exp(Θ) R_n`, where `Θ` solves
//! `Θ̇ = J(Θ)⁻¹ ω` in the Lie algebra ([`super::rotation::dexp_inv`]); positions, speeds and the
//! dampers' dissipated energy are ordinary vectors. With the classical tableau
//! (`c = 0, ½, ½, 1`, `b = 1/6, 1/3, 1/3, 1/6`):
//!
//! ```text
//! stage i:  x = x_n + c_i h ẋ_{i-1},  Θ = c_i h Θ̇_{i-1},  R = exp(Θ) R_n,  ν = ν_n + c_i h ν̇_{i-1}
//!           ẋ_i = v(ν),  Θ̇_i = J(Θ)⁻¹ ω(ν),  ν̇_i = M⁻¹ Q
//! step:     Θ_{n+1} = h Σ b_i Θ̇_i,  R_{n+1} = exp(Θ_{n+1}) R_n  (renormalised),  likewise x, ν
//! ```
//!
//! The rotation stays on SO(3) to round-off (a quaternion renormalised each step), and the
//! method keeps order 4 on the group (the exact `J⁻¹` is used, more than the order needs).
//!
//! # Why this method and step
//!
//! The validation needs frequencies to 1e-5 and better, and RK4's phase error is
//! `(ωh)⁴/120` per radian: at the default 200 steps per period of the highest mode, `8e-9`.
//! Its energy error is dissipative: for an oscillation, `|R(iωh)|² = 1 - (ωh)⁶/72 + ...` per
//! step, a relative energy drift of `(T ω / 72) (ωh)⁵` over a time `T` (order 4 in the global
//! sense, 5 per unit time for nearly linear motion). At 200 steps per period of a 400 Hz mode
//! that is `5e-7` over 0.5 s even if all the energy sat in that mode, within the required 1e-6;
//! halving the step divides it by 32. A symplectic second-order method (Störmer-Verlet,
//! RATTLE) would bound the energy error but miss the frequencies by `(ωh)²/24 = 4e-5` at the
//! same step.

use super::body::Speeds;
use super::dynamics::{DynamicsError, Hexapod, Pose, State};
use super::rotation;
use crate::math::Vec3;

/// A system the integrator can step: `ν̇` and the dissipated power at a state.
pub trait LieDynamics {
    /// Number of free bodies (poses) that move: 1 or 2.
    fn free_bodies(&self) -> usize;
    /// `(ν̇, dissipated power in W)` at `state`.
    fn rates(&self, state: &State) -> Result<(Speeds, f64), DynamicsError>;
}

impl LieDynamics for Hexapod {
    fn free_bodies(&self) -> usize {
        self.speeds_len() / 6
    }

    fn rates(&self, state: &State) -> Result<(Speeds, f64), DynamicsError> {
        self.accelerations(state)
    }
}

/// Fixed-step RKMK4 (module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rkmk4 {
    /// Step `h` (s).
    pub step_s: f64,
}

/// One stage's derivatives.
struct Stage {
    velocity: [Vec3; 2],
    theta_rate: [Vec3; 2],
    acceleration: Speeds,
    power_w: f64,
}

impl Rkmk4 {
    /// Advances `state` by one step.
    pub fn step<D: LieDynamics>(
        &self,
        dynamics: &D,
        state: &State,
    ) -> Result<State, DynamicsError> {
        let h = self.step_s;
        let bodies = dynamics.free_bodies();
        let zero = [Vec3::zeros(); 2];
        let evaluate = |theta: &[Vec3; 2], s: &State| -> Result<Stage, DynamicsError> {
            let (acceleration, power_w) = dynamics.rates(s)?;
            let mut velocity = zero;
            let mut theta_rate = zero;
            for k in 0..bodies {
                velocity[k] = s.speeds.fixed_rows::<3>(6 * k).into_owned();
                let omega = s.speeds.fixed_rows::<3>(6 * k + 3).into_owned();
                theta_rate[k] = rotation::dexp_inv(&theta[k], &omega);
            }
            Ok(Stage {
                velocity,
                theta_rate,
                acceleration,
                power_w,
            })
        };
        // The state at x_n + c h K, Θ = c h K.
        let advance = |c: f64, k: &Stage| -> ([Vec3; 2], State) {
            let mut s = *state;
            let mut theta = zero;
            for (b, t) in theta.iter_mut().enumerate().take(bodies) {
                *t = c * h * k.theta_rate[b];
                s.poses[b] = Pose {
                    position_m: state.poses[b].position_m + c * h * k.velocity[b],
                    rotation: rotation::exp(t) * state.poses[b].rotation,
                };
            }
            s.speeds = state.speeds + c * h * k.acceleration;
            s.dissipated_j = state.dissipated_j + c * h * k.power_w;
            s.time_s = state.time_s + c * h;
            (theta, s)
        };
        let k1 = evaluate(&zero, state)?;
        let (t2, s2) = advance(0.5, &k1);
        let k2 = evaluate(&t2, &s2)?;
        let (t3, s3) = advance(0.5, &k2);
        let k3 = evaluate(&t3, &s3)?;
        let (t4, s4) = advance(1.0, &k3);
        let k4 = evaluate(&t4, &s4)?;
        let w = h / 6.0;
        let mut next = *state;
        for b in 0..bodies {
            let theta = w
                * (k1.theta_rate[b]
                    + 2.0 * k2.theta_rate[b]
                    + 2.0 * k3.theta_rate[b]
                    + k4.theta_rate[b]);
            next.poses[b] = Pose {
                position_m: state.poses[b].position_m
                    + w * (k1.velocity[b]
                        + 2.0 * k2.velocity[b]
                        + 2.0 * k3.velocity[b]
                        + k4.velocity[b]),
                rotation: rotation::renormalized(rotation::exp(&theta) * state.poses[b].rotation),
            };
        }
        next.speeds = state.speeds
            + w * (k1.acceleration
                + 2.0 * k2.acceleration
                + 2.0 * k3.acceleration
                + k4.acceleration);
        next.dissipated_j = state.dissipated_j
            + w * (k1.power_w + 2.0 * k2.power_w + 2.0 * k3.power_w + k4.power_w);
        next.time_s = state.time_s + h;
        Ok(next)
    }
}
