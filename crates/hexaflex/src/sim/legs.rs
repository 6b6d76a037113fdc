//! Each leg's length and axial force along a response of the linear model: the outputs a
//! simulation reports beside the DOFs.
//!
//! # Model (first order about equilibrium, the linear model's own order)
//!
//! With `x` the platform's twist at the reference point `o` in `{P}` axes (on a free base, the
//! platform's twist less the base's, `x_P - x_B`: the legs see only the relative motion,
//! [`crate::system`]) and `ẋ` its rate, leg `i` (base point `b_i`, platform point `p_i`,
//! `r_i = p_i - o`, leg frame `R_i` with `z = u_i`) has
//!
//! ```text
//! L_i = L_i,eq + J_i x,                          J_i = [u_iᵀ, (r_i × u_i)ᵀ]
//! f_i = T_i + k_Lᵢ,₃ diag(R_iᵀ, R_iᵀ) T(r_i) x + c_i J_i ẋ     (N, tension positive)
//! ```
//!
//! `T_i` is the axial force at equilibrium (preload plus its share of the weight,
//! [`crate::model::Model::leg_tensions_n`]), `k_Lᵢ,₃` the axial (third) row of the leg's
//! leg-frame stiffness `K_L` at its platform point (Eq. 19 with every term the leg has,
//! [`crate::leg::LegProperties::leg_frame_stiffness`]), `T(r)` the transport of a twist from `o`
//! to the platform point ([`crate::math::transport`]) and `c_i` the leg's axial damper. For the
//! paper's axial leg `k_Lᵢ,₃ … x = k_i J_i x`. Damping that belongs to no leg (modal damping
//! ratios, loss factors turned into modal damping) is not in `f_i`:
//! [`LegMaps::damping_is_complete`] says whether the model has any.
//!
//! Units: m, N, s.

use crate::geometry::LEG_COUNT;
use crate::leg::jacobian_row;
use crate::math::{Vec6, rotation6, transport};
use crate::model::Model;

/// The linear maps from the platform's relative twist to each leg's length and axial force
/// (module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct LegMaps {
    equilibrium_lengths_m: [f64; LEG_COUNT],
    length_rows: [Vec6; LEG_COUNT],
    force_rows: [Vec6; LEG_COUNT],
    tensions_n: [f64; LEG_COUNT],
    dampers_n_s_per_m: [f64; LEG_COUNT],
    complete: bool,
}

impl LegMaps {
    /// The maps of a model at its equilibrium.
    pub fn of_model(model: &Model) -> Self {
        let o = model.reference_m;
        let legs = model.geometry.legs();
        let force_row = |i: usize| -> Vec6 {
            let leg = &legs[i];
            let k_l = model.legs[i].leg_frame_stiffness(leg.length_m);
            let map = rotation6(&leg.frame()).transpose() * transport(&(leg.platform_point_m - o));
            (k_l.row(2) * map).transpose()
        };
        Self {
            equilibrium_lengths_m: std::array::from_fn(|i| legs[i].length_m),
            length_rows: std::array::from_fn(|i| jacobian_row(&legs[i], &o)),
            force_rows: std::array::from_fn(force_row),
            tensions_n: model.leg_tensions_n(),
            dampers_n_s_per_m: std::array::from_fn(|i| model.legs[i].damping_n_s_per_m),
            complete: model.modal_damping.is_none()
                && model.legs.iter().all(|l| l.loss_factor == 0.0),
        }
    }

    /// Each leg's length (m) at the relative twist `x` (m, rad).
    pub fn lengths_m(&self, x: &Vec6) -> [f64; LEG_COUNT] {
        std::array::from_fn(|i| self.equilibrium_lengths_m[i] + self.length_rows[i].dot(x))
    }

    /// Each leg's axial force (N, tension positive) at the relative twist `x` and its rate
    /// `x_rate`.
    pub fn forces_n(&self, x: &Vec6, x_rate: &Vec6) -> [f64; LEG_COUNT] {
        std::array::from_fn(|i| {
            self.tensions_n[i]
                + self.force_rows[i].dot(x)
                + self.dampers_n_s_per_m[i] * self.length_rows[i].dot(x_rate)
        })
    }

    /// Whether every damping term of the model is a leg damper, so that the forces carry all
    /// of it (false with modal damping ratios or loss factors).
    pub fn damping_is_complete(&self) -> bool {
        self.complete
    }
}

/// The platform's twist relative to the base from a state vector of the linear system: the
/// first six entries, less the next six on a free base (`free_base`).
pub fn relative_twist(state: impl Fn(usize) -> f64, free_base: bool) -> Vec6 {
    Vec6::from_fn(|i, _| {
        if free_base {
            state(i) - state(i + 6)
        } else {
            state(i)
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::leg::LegElastic;

    #[test]
    fn an_axial_legs_force_is_its_stiffness_times_its_stretch() {
        let model = Model::athena();
        assert!(
            model
                .legs
                .iter()
                .all(|l| l.elastic == LegElastic::AxialOnly)
        );
        let maps = LegMaps::of_model(&model);
        let x = Vec6::new(1e-7, -2e-7, 3e-7, 1e-6, -4e-7, 2e-7);
        let lengths = maps.lengths_m(&x);
        let forces = maps.forces_n(&x, &Vec6::zeros());
        for (i, leg) in model.geometry.legs().iter().enumerate() {
            // The exact stretch of the displaced platform point: equal to second order.
            let p = leg.platform_point_m - model.reference_m;
            let theta = x.fixed_rows::<3>(3).into_owned();
            let moved = leg.platform_point_m + x.fixed_rows::<3>(0) + theta.cross(&p);
            let stretch = (moved - leg.base_point_m).norm() - leg.length_m;
            assert!((lengths[i] - leg.length_m - stretch).abs() < 1e-11);
            let k = model.legs[i].axial.stiffness_n_per_m(leg.length_m);
            assert!((forces[i] - k * stretch).abs() < 1e-11 * k);
            assert!(stretch.abs() > 1e-8);
        }
    }
}
