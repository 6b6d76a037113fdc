//! Batched forward kinematics: where a hexapod built from toleranced parts settles.
//!
//! # Model
//!
//! The as-built platform points `p_i` are fixed in the platform frame `{P}`; the as-built base
//! points `b_i` are fixed in the base body; each leg has its as-built length `l_i`. The
//! platform settles where every leg spans its two points. Expressed in `{P}`, the base body is
//! displaced by a small rigid motion `x = [s; φ]` (translation `s`, rotation parameter `φ`):
//!
//! ```text
//! b_i(x) = R(φ) b_i + s,     residual  ρ_i(x) = |p_i - b_i(x)| - l_i
//! ```
//!
//! with `R(φ)` the rotation of the unit quaternion `(1, φ/2) / sqrt(1 + |φ/2|²)` (a proper
//! rotation for every `φ`, equal to `I + [φ]×` to first order). At `x = 0` and nominal parts,
//! `ρ = 0`.
//!
//! # Method
//!
//! Chord (simplified Newton) iteration with the nominal Jacobian, computed once per model:
//! `dρ_i/dx = -J_i` at the nominal geometry, `J_i = [u_iᵀ, (p_i × u_i)ᵀ]` (the leg's Jacobian
//! row at the platform-frame origin, [`crate::leg::jacobian_row`]), so
//!
//! ```text
//! x ← x + J₀⁻¹ ρ(x)
//! ```
//!
//! (Kelley, *Iterative Methods for Linear and Nonlinear Equations*, SIAM 1995, §5.4). It
//! contracts by a factor of the order of the parts' deviations over the mechanism's size
//! (about 1e-4 for tenth-of-a-millimetre tolerances on a metre-sized hexapod), so four or five
//! iterations reach round-off.
//!
//! # Guarantees
//!
//! * A lane is converged when `max_i |ρ_i| ≤ tol` ([`FK_TOLERANCE`] times the model's length
//!   scale); it is then frozen, so its result does not depend on the other lanes.
//! * A lane fails (the legs cannot reach their points: no assembled pose nearby) when its
//!   residual is not finite or stops contracting (after the second iteration, a step that does
//!   not halve it), or after [`FK_MAX_ITERATIONS`].

use super::lanes::{LANES, Lanes, madd};

/// Residual tolerance relative to the model's length scale: 1e-13, a few hundred units of
/// round-off on the attachment points' coordinates.
pub const FK_TOLERANCE: f64 = 1e-13;

/// Most chord iterations: far more than the four or five a converging lane needs.
pub const FK_MAX_ITERATIONS: usize = 50;

/// Per-lane points and lengths of one batch (SoA, `[leg][coordinate][lane]`).
#[derive(Debug, Clone, Copy)]
pub struct KinematicsInput<'a> {
    /// As-built platform points `p_i` (m, `{P}`).
    pub platform_points: &'a [[Lanes; 3]; 6],
    /// As-built base points `b_i` (m, base body, equal to `{P}` at the nominal assembly).
    pub base_points: &'a [[Lanes; 3]; 6],
    /// As-built leg lengths `l_i` (m).
    pub lengths: &'a [Lanes; 6],
}

/// Per-lane outcome of the assembly.
#[derive(Debug, Clone, Copy)]
pub struct Assembly {
    /// Leg vectors `p_i - b_i(x)` at the assembled pose (m, `{P}`).
    pub legs: [[Lanes; 3]; 6],
    /// Whether each lane converged.
    pub converged: [bool; LANES],
    /// Each lane's final `max_i |ρ_i|` (m).
    pub residual_m: Lanes,
    /// Iterations run (the batch's, not a lane's).
    pub iterations: usize,
}

/// Assembles each lane's hexapod (see the module doc). `j0_inv` is `J₀⁻¹` (row-major), `tol_m`
/// the absolute residual tolerance (m).
#[inline(always)]
pub fn assemble<const FMA: bool>(
    input: KinematicsInput<'_>,
    j0_inv: &[[f64; 6]; 6],
    tol_m: f64,
) -> Assembly {
    let mut x = [[0.0; LANES]; 6];
    let mut legs = [[[0.0; LANES]; 3]; 6];
    let mut converged = [false; LANES];
    let mut done = [false; LANES];
    let mut previous = [f64::INFINITY; LANES];
    let mut residual_m = [0.0; LANES];
    let mut iterations = 0;
    loop {
        // Evaluate the residual at x.
        let mut rho = [[0.0; LANES]; 6];
        let mut w = [0.0; LANES];
        let mut v = [[0.0; LANES]; 3];
        for l in 0..LANES {
            let (f0, f1, f2) = (x[3][l], x[4][l], x[5][l]);
            let n2 = madd::<FMA>(0.25, madd::<FMA>(f0, f0, madd::<FMA>(f1, f1, f2 * f2)), 1.0);
            let inv = 1.0 / n2.sqrt();
            w[l] = inv;
            let half = 0.5 * inv;
            v[0][l] = f0 * half;
            v[1][l] = f1 * half;
            v[2][l] = f2 * half;
        }
        for i in 0..6 {
            let b = &input.base_points[i];
            let p = &input.platform_points[i];
            for l in 0..LANES {
                let (bx, by, bz) = (b[0][l], b[1][l], b[2][l]);
                let (vx, vy, vz) = (v[0][l], v[1][l], v[2][l]);
                // R b = b + 2 w (v × b) + 2 v × (v × b).
                let cx = madd::<FMA>(vy, bz, -(vz * by));
                let cy = madd::<FMA>(vz, bx, -(vx * bz));
                let cz = madd::<FMA>(vx, by, -(vy * bx));
                let dx = madd::<FMA>(vy, cz, -(vz * cy));
                let dy = madd::<FMA>(vz, cx, -(vx * cz));
                let dz = madd::<FMA>(vx, cy, -(vy * cx));
                let tw = 2.0 * w[l];
                let rbx = madd::<FMA>(2.0, dx, madd::<FMA>(tw, cx, bx)) + x[0][l];
                let rby = madd::<FMA>(2.0, dy, madd::<FMA>(tw, cy, by)) + x[1][l];
                let rbz = madd::<FMA>(2.0, dz, madd::<FMA>(tw, cz, bz)) + x[2][l];
                let lx = p[0][l] - rbx;
                let ly = p[1][l] - rby;
                let lz = p[2][l] - rbz;
                legs[i][0][l] = lx;
                legs[i][1][l] = ly;
                legs[i][2][l] = lz;
                let len = madd::<FMA>(lx, lx, madd::<FMA>(ly, ly, lz * lz)).sqrt();
                rho[i][l] = len - input.lengths[i][l];
            }
        }
        let mut all_done = true;
        for l in 0..LANES {
            let mut m = 0.0_f64;
            for r in &rho {
                // Written as a select (NaN propagates); see `lanes` on `f64::max`.
                let a = r[l].abs();
                m = if a <= m { m } else { a };
            }
            // NaN compares false: a non-finite residual neither converges nor contracts.
            let ok = m <= tol_m;
            let contracting = m.is_finite() && (iterations < 2 || m <= 0.5 * previous[l]);
            let was_done = done[l];
            residual_m[l] = if was_done {
                residual_m[l]
            } else if m.is_nan() {
                f64::INFINITY
            } else {
                m
            };
            converged[l] = if was_done { converged[l] } else { ok };
            done[l] = was_done || ok || !contracting;
            previous[l] = if done[l] { previous[l] } else { m };
            all_done &= done[l];
        }
        if all_done || iterations >= FK_MAX_ITERATIONS {
            break;
        }
        iterations += 1;
        for (a, row) in j0_inv.iter().enumerate() {
            for l in 0..LANES {
                let mut dx = 0.0;
                for (j, &g) in row.iter().enumerate() {
                    dx = madd::<FMA>(g, rho[j][l], dx);
                }
                x[a][l] = if done[l] { x[a][l] } else { x[a][l] + dx };
            }
        }
    }
    Assembly {
        legs,
        converged,
        residual_m,
        iterations,
    }
}
