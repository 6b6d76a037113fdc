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
//! b_i(x) = R(φ) b_i + s,     residual  ρ_i(x) = (|p_i - b_i(x)|² - l_i²) / (2 l_i)
//! ```
//!
//! (`ρ_i = (|L_i| - l_i)(|L_i| + l_i) / (2 l_i)`: zero exactly where the leg has its length,
//! equal to `|L_i| - l_i` to first order, and free of square roots and cancellation.)
//!
//! The rotation is kept as a matrix and updated multiplicatively, `R ← Q(Δφ) R`, with `Q` the
//! rotation of the unit quaternion `(1, Δφ/2) / sqrt(1 + |Δφ/2|²)` (a proper rotation for every
//! `Δφ`, `I + [Δφ]×` to first order). At `R = I`, `s = 0` and nominal parts, `ρ = 0`.
//!
//! # Method
//!
//! Newton's method, `J(x) Δx = ρ(x)`, `x ← x + Δx`, with `-J(x)` the residual's Jacobian
//! for the increment `Δx = [Δs; Δφ]`, rows `[L_iᵀ, ((R b_i) × L_i)ᵀ] / l_i`
//! (`L_i = p_i - b_i(x)`). The 6x6 system is not factorised per sample: it is solved approximately
//! from the inverse `J₀⁻¹` of the nominal Jacobian `J₀` (rows `[u_iᵀ, (p_i × u_i)ᵀ]`,
//! [`crate::leg::jacobian_row`] at the platform-frame origin), computed once per model, with
//! one step of iterative refinement:
//!
//! ```text
//! z = J₀⁻¹ ρ,   Δx = z - J₀⁻¹ (J(x) z - ρ)
//! ```
//!
//! (an inexact Newton method, Kelley, *Iterative Methods for Linear and Nonlinear Equations*,
//! SIAM 1995, §6.1). The solve's relative error is the square of `‖I - J₀⁻¹ J‖`, of the order
//! of the parts' deviations over the mechanism's size (about 1e-4 for tenth-of-a-millimetre
//! tolerances on a metre-sized hexapod), so two or three iterations reach round-off.
//!
//! # Guarantees
//!
//! * A lane is converged when `max_i |ρ_i| ≤ tol` ([`FK_TOLERANCE`] times the model's length
//!   scale); it is then frozen, so its result does not depend on the other lanes.
//! * A lane fails (the legs cannot reach their points: no assembled pose nearby) when its
//!   residual is not finite or stops contracting (after the second iteration, a step that does
//!   not halve it), or after [`FK_MAX_ITERATIONS`].

use super::lanes::{LANES, Lanes, loop6, madd, rsqrt, unroll6};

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
    /// The base's placement at the assembled pose: rotation `R` (`[row][column][lane]`) ...
    pub rotation: [[Lanes; 3]; 3],
    /// ... and translation `s` (m, `{P}`).
    pub translation: [Lanes; 3],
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
    // The base's placement: rotation R (row-major, per lane) and translation s.
    let mut rot = [[[0.0; LANES]; 3]; 3];
    for (k, row) in rot.iter_mut().enumerate() {
        row[k] = [1.0; LANES];
    }
    let mut s = [[0.0; LANES]; 3];
    let mut legs = [[[0.0; LANES]; 3]; 6];
    // R b_i, for the Jacobian.
    let mut turned = [[[0.0; LANES]; 3]; 6];
    let mut converged = [false; LANES];
    let mut done = [false; LANES];
    let mut previous = [f64::INFINITY; LANES];
    let mut residual_m = [0.0; LANES];
    let mut iterations = 0;
    let mut inv_2l = [[0.0; LANES]; 6];
    unroll6!(i => {
        for l in 0..LANES {
            let len = input.lengths[i][l];
            inv_2l[i][l] = 0.5 * rsqrt(len * len);
        }
    });
    loop {
        // Evaluate the residual at (R, s).
        let mut rho = [[0.0; LANES]; 6];
        loop6!(i => {
            let b = &input.base_points[i];
            let p = &input.platform_points[i];
            for l in 0..LANES {
                let (bx, by, bz) = (b[0][l], b[1][l], b[2][l]);
                let mut t = [0.0; 3];
                for (k, tk) in t.iter_mut().enumerate() {
                    *tk = madd::<FMA>(
                        rot[k][0][l],
                        bx,
                        madd::<FMA>(rot[k][1][l], by, rot[k][2][l] * bz),
                    );
                    turned[i][k][l] = *tk;
                }
                let lx = p[0][l] - (t[0] + s[0][l]);
                let ly = p[1][l] - (t[1] + s[1][l]);
                let lz = p[2][l] - (t[2] + s[2][l]);
                legs[i][0][l] = lx;
                legs[i][1][l] = ly;
                legs[i][2][l] = lz;
                let len2 = madd::<FMA>(lx, lx, madd::<FMA>(ly, ly, lz * lz));
                let target = input.lengths[i][l];
                rho[i][l] = madd::<FMA>(-target, target, len2) * inv_2l[i][l];
            }
        });
        let mut all_done = true;
        for l in 0..LANES {
            let mut m = 0.0_f64;
            unroll6!(i => {
                // Written as a select (NaN propagates); see `lanes` on `f64::max`.
                let a = rho[i][l].abs();
                m = if a <= m { m } else { a };
            });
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
        // z = J₀⁻¹ ρ, then one refinement towards J(x)⁻¹ ρ: w = J(x) z - ρ, Δx = z - J₀⁻¹ w,
        // with J(x) rows [L_iᵀ, ((R b_i) × L_i)ᵀ] / l_i.
        let z = apply::<FMA>(j0_inv, &rho);
        let mut w = [[0.0; LANES]; 6];
        loop6!(i => {
            let (leg, b) = (&legs[i], &turned[i]);
            for l in 0..LANES {
                let (lx, ly, lz) = (leg[0][l], leg[1][l], leg[2][l]);
                let (bx, by, bz) = (b[0][l], b[1][l], b[2][l]);
                let mx = madd::<FMA>(by, lz, -(bz * ly));
                let my = madd::<FMA>(bz, lx, -(bx * lz));
                let mz = madd::<FMA>(bx, ly, -(by * lx));
                let t = madd::<FMA>(lx, z[0][l], madd::<FMA>(ly, z[1][l], lz * z[2][l]));
                let r = madd::<FMA>(mx, z[3][l], madd::<FMA>(my, z[4][l], mz * z[5][l]));
                w[i][l] = madd::<FMA>(t + r, 2.0 * inv_2l[i][l], -rho[i][l]);
            }
        });
        let correction = apply::<FMA>(j0_inv, &w);
        // s ← s + Δs; R ← Q(Δφ) R, Q the rotation of the unit quaternion (1, Δφ/2) / n.
        for l in 0..LANES {
            let d: [f64; 6] = std::array::from_fn(|a| z[a][l] - correction[a][l]);
            let keep = done[l];
            for k in 0..3 {
                s[k][l] = if keep { s[k][l] } else { s[k][l] + d[k] };
            }
            let (f0, f1, f2) = (0.5 * d[3], 0.5 * d[4], 0.5 * d[5]);
            let n2 = madd::<FMA>(f0, f0, madd::<FMA>(f1, f1, madd::<FMA>(f2, f2, 1.0)));
            let inv_n2 = {
                let r = rsqrt(n2);
                r * r
            };
            // Q = I + 2 w [v]× + 2 [v]×², with w = 1/n, v = Δφ / (2 n).
            let (xx, yy, zz) = (f0 * f0, f1 * f1, f2 * f2);
            let (xy, xz, yz) = (f0 * f1, f0 * f2, f1 * f2);
            let q = [
                [
                    1.0 - 2.0 * (yy + zz) * inv_n2,
                    2.0 * (xy - f2) * inv_n2,
                    2.0 * (xz + f1) * inv_n2,
                ],
                [
                    2.0 * (xy + f2) * inv_n2,
                    1.0 - 2.0 * (xx + zz) * inv_n2,
                    2.0 * (yz - f0) * inv_n2,
                ],
                [
                    2.0 * (xz - f1) * inv_n2,
                    2.0 * (yz + f0) * inv_n2,
                    1.0 - 2.0 * (xx + yy) * inv_n2,
                ],
            ];
            let old: [[f64; 3]; 3] = std::array::from_fn(|r| std::array::from_fn(|c| rot[r][c][l]));
            for r in 0..3 {
                for c in 0..3 {
                    let new = madd::<FMA>(
                        q[r][0],
                        old[0][c],
                        madd::<FMA>(q[r][1], old[1][c], q[r][2] * old[2][c]),
                    );
                    rot[r][c][l] = if keep { old[r][c] } else { new };
                }
            }
        }
    }
    Assembly {
        legs,
        rotation: rot,
        translation: s,
        converged,
        residual_m,
        iterations,
    }
}

/// `m v` per lane, for a constant 6x6 `m`.
#[inline(always)]
fn apply<const FMA: bool>(m: &[[f64; 6]; 6], v: &[Lanes; 6]) -> [Lanes; 6] {
    let mut out = [[0.0; LANES]; 6];
    unroll6!(a => {
        for l in 0..LANES {
            let mut s = 0.0;
            unroll6!(j => {
                s = madd::<FMA>(m[a][j], v[j][l], s);
            });
            out[a][l] = s;
        }
    });
    out
}
