//! A leg as a chain in series along its axis: base joint, strut, platform joint. Its 6x6
//! stiffness at the platform point, in the leg frame (the paper's Eq. 19 with every term).
//!
//! # Model
//!
//! The base is fixed. Going up the leg (leg frame `{L}`, `z_L` from the base point `A` to the
//! platform point `B`, length `l`, DOF order `[x, y, z, rx, ry, rz]`):
//!
//! 1. the **base joint** at `A` lets the strut rotate by `θ_A` ([`super::joint`]);
//! 2. the **strut** deforms by `d`, the twist of `B` relative to the strut's rigid motion with
//!    `A`: either a *rigid strut* that only stretches (`d = [0, 0, f_z / k, 0, 0, 0]`, the axial
//!    spring `k`) or a *beam* with the cantilever compliance `C_b` ([`super::beam`]);
//! 3. the **platform joint** at `B` lets the platform rotate by `θ_B` relative to the strut.
//!
//! A wrench `w` at `B` passes unchanged through the chain; the twist of `B` is the sum of each
//! element's deformation carried to `B`: the base joint's rotation `θ_A` moves `B` by
//! `T(l e_z) [0; θ_A]` (the rigid transport of [`crate::math::transport`]). So the compliance
//! at `B` is
//!
//! ```text
//! C = C_strut + Σ_{a ∈ x,y,z} g_a g_aᵀ / k_{A,a} + Σ_a e_{ra} e_{ra}ᵀ / k_{B,a}
//! g_x = [0, -l, 0, 1, 0, 0],  g_y = [l, 0, 0, 0, 1, 0],  g_z = e_rz
//! ```
//!
//! A rigid joint rotation adds nothing; a free one (`k = 0`) is a direction `g` in which the
//! chain offers no stiffness. With `F` the free directions and `N` an orthonormal basis of the
//! twists orthogonal to them (a wrench can only act there, `Fᵀ w = 0`):
//!
//! ```text
//! K_L = N (Nᵀ C N)⁻¹ Nᵀ
//! ```
//!
//! which is `C⁻¹` when nothing is free. The computation runs in the scaled twist
//! `[δ / l; θ]` so that tolerances are dimensionless. The chain is *rigid* in some motion when
//! `Nᵀ C N` is singular (a rigid strut clamped at both ends, say); [`LegChain::try_new`] refuses
//! such a chain, so every [`LegChain`] has a finite stiffness for every length.
//!
//! For a rigid strut between two spherical joints this is the paper's `diag(0, 0, k, 0, 0, 0)`;
//! for a clamped-clamped beam the beam's end stiffness; for a rigid strut between flexures it
//! matches the Hessian of the exact joint kinematics (`tests/integration/leg_physics.rs`).

use nalgebra::{DMatrix, SymmetricEigen};

use super::beam::BeamSection;
use super::joint::{Joint, Rotational};
use crate::dof::LEG_DOF_NAMES;
use crate::math::{Mat6, Vec6};

/// Relative size below which an eigenvalue of the scaled problem counts as zero.
const NULL_TOLERANCE: f64 = 1e-10;

/// Why a chain cannot be a leg.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ChainError {
    /// The chain cannot deform in some motion of its platform end: its stiffness would be
    /// infinite.
    #[error(
        "the leg cannot deform in {motion} (a strut that is rigid there between joints that are rigid there): make an end pinned or give it a flexure"
    )]
    Rigid {
        /// The motion, in leg-frame terms.
        motion: String,
    },
}

/// The strut between the two joints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Strut {
    /// Rigid in bending, shear and torsion; stretches with the leg's axial stiffness.
    Rigid,
    /// A uniform beam with its full cantilever compliance.
    Beam(BeamSection),
}

/// Base joint, strut and platform joint in series (see the module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegChain {
    strut: Strut,
    base: Joint,
    platform: Joint,
}

impl LegChain {
    /// A chain, or why it would be infinitely stiff in some motion.
    pub fn try_new(strut: Strut, base: Joint, platform: Joint) -> Result<Self, ChainError> {
        let chain = Self {
            strut,
            base,
            platform,
        };
        // Rigidity depends only on which elements are rigid, free or compliant, not on their
        // values: test with unit compliances and unit length.
        let (c, free) = chain.scaled_parts(1.0, 1.0, true);
        let n = complement(&free);
        let reduced = n.transpose() * &c * &n;
        let eigen = SymmetricEigen::new(reduced.clone());
        let max = eigen
            .eigenvalues
            .iter()
            .fold(0.0_f64, |a, v| a.max(v.abs()));
        if let Some(i) = (0..eigen.eigenvalues.len())
            .find(|&i| eigen.eigenvalues[i] <= NULL_TOLERANCE * max.max(1.0))
        {
            let v = &n * eigen.eigenvectors.column(i);
            return Err(ChainError::Rigid {
                motion: describe(v.as_slice()),
            });
        }
        Ok(chain)
    }

    /// The strut.
    pub fn strut(&self) -> &Strut {
        &self.strut
    }

    /// The joint at the base point.
    pub fn base(&self) -> &Joint {
        &self.base
    }

    /// The joint at the platform point.
    pub fn platform(&self) -> &Joint {
        &self.platform
    }

    /// The same chain with every flexure removed (a spring becomes a free rotation). Always a
    /// valid chain: freeing a rotation never makes a chain rigid.
    pub fn without_flexures(&self) -> Self {
        Self {
            strut: self.strut,
            base: self.base.without_flexure(),
            platform: self.platform.without_flexure(),
        }
    }

    /// The 6x6 stiffness `K_L` at the platform point, leg frame, for a leg of length `l` whose
    /// rigid strut has axial stiffness `k_axial_n_per_m` (a beam strut uses its own `E A / l`).
    pub fn stiffness_at_platform_point(&self, k_axial_n_per_m: f64, length_m: f64) -> Mat6 {
        let (c, free) = self.scaled_parts(k_axial_n_per_m, length_m, false);
        let n = complement(&free);
        let reduced = n.transpose() * &c * &n;
        let reduced = (&reduced + reduced.transpose()) * 0.5;
        let inverse = match reduced.clone().cholesky() {
            Some(ch) => ch.inverse(),
            // A valid chain has a positive definite reduced compliance; keep only its positive
            // part should round-off say otherwise.
            None => {
                let eigen = SymmetricEigen::new(reduced);
                let max = eigen
                    .eigenvalues
                    .iter()
                    .fold(0.0_f64, |a, v| a.max(v.abs()));
                let inv = eigen.eigenvalues.map(|v| {
                    if v > NULL_TOLERANCE * max {
                        1.0 / v
                    } else {
                        0.0
                    }
                });
                &eigen.eigenvectors * DMatrix::from_diagonal(&inv) * eigen.eigenvectors.transpose()
            }
        };
        let k_scaled = &n * inverse * n.transpose();
        // Back from the scaled twist [δ/l; θ]: K = S K̂ S, S = diag(1/l, 1/l, 1/l, 1, 1, 1).
        let s = scale(length_m);
        let k = Mat6::from_fn(|i, j| s[i] * k_scaled[(i, j)] * s[j]);
        (k + k.transpose()) * 0.5
    }

    /// The consistent geometric stiffness of the leg under the axial force `tension_n` (N,
    /// tension positive), at the platform point in the leg frame (module doc of
    /// [`crate::preload`]): `G = T Σ_planes Aᵀ Q A`, the Hessian of `½ T ∫ |w'(s)|² ds` with
    /// `w(s)` the strut's lateral deflection for a twist of the platform end.
    ///
    /// For a twist `x` of the platform end the chain carries the wrench `W = K_L x`; the base
    /// joint rotates by `θ_A` (its spring's `gᵀ W / k`, or, for a free rotation, the
    /// mechanism's share of `x - C W`), and the beam deforms by `d = C_b W` relative to its
    /// rotated base tangent. In each bending plane the strut's deflection is then
    /// `w(s) = a s + δ N₃(s) + φ N₄(s)` (`a` the base rotation, `δ`, `φ` the beam's tip deflection
    /// and slope, `N₃ = 3ξ² - 2ξ³`, `N₄ = l (ξ³ - ξ²)`, `ξ = s / l`: the exact Euler-Bernoulli
    /// shape under end loads), whose `∫ w'² ds` is the quadratic form
    ///
    /// ```text
    /// Q = [ l     1        0     ]
    ///     [ 1     6/(5l)  -1/10  ]      in (a, δ, φ)
    ///     [ 0    -1/10     2l/15 ]
    /// ```
    ///
    /// A rigid strut gives the string stiffness `T/l` on the lateral translations exactly; a
    /// clamped-clamped beam the beam-column terms `6T/5l`, `-T/10`, `2Tl/15` (consistent
    /// geometric stiffness). The platform joint's rotation does not bend the strut. A
    /// Timoshenko beam's shear deformation is counted in `δ` with the same shape (an
    /// approximation of order its shear to bending compliance ratio).
    pub fn geometric_stiffness_at_platform_point(
        &self,
        k_axial_n_per_m: f64,
        length_m: f64,
        tension_n: f64,
    ) -> Mat6 {
        let l = length_m;
        let k_l = self.stiffness_at_platform_point(k_axial_n_per_m, l);
        let cb = match &self.strut {
            Strut::Beam(beam) => beam.cantilever_compliance(l),
            Strut::Rigid => Mat6::zeros(),
        };
        let base_x = Vec6::new(0.0, -l, 0.0, 1.0, 0.0, 0.0);
        let base_y = Vec6::new(l, 0.0, 0.0, 0.0, 1.0, 0.0);
        let e = |i: usize| Vec6::from_fn(|r, _| if r == i { 1.0 } else { 0.0 });
        // (direction, stiffness, which base rotation: 0 x, 1 y, none).
        let elements = [
            (base_x, self.base.bending, Some(0)),
            (base_y, self.base.bending, Some(1)),
            (e(5), self.base.torsion, None),
            (e(3), self.platform.bending, None),
            (e(4), self.platform.bending, None),
            (e(5), self.platform.torsion, None),
        ];
        let free: Vec<usize> = (0..elements.len())
            .filter(|&n| matches!(elements[n].1, Rotational::Spring { n_m_per_rad } if n_m_per_rad == 0.0))
            .collect();
        let f = DMatrix::from_fn(6, free.len(), |r, c| elements[free[c]].0[r]);
        let ftf = f.transpose() * &f;
        let ftf_inv = if free.is_empty() {
            ftf
        } else {
            let tolerance = 1e-12 * ftf.norm();
            ftf.clone().pseudo_inverse(tolerance).unwrap_or(ftf)
        };
        // Rows: plane x (a, δ, φ), plane y (a, δ, φ); columns: unit twists.
        let mut a = nalgebra::SMatrix::<f64, 6, 6>::zeros();
        for j in 0..6 {
            let x = e(j);
            let w = k_l * x;
            let d = cb * w;
            let mut theta = [0.0; 2];
            let mut cw = d;
            for (g, r, which) in &elements {
                if let Rotational::Spring { n_m_per_rad } = r
                    && *n_m_per_rad > 0.0
                {
                    let rot = g.dot(&w) / n_m_per_rad;
                    cw += g * rot;
                    if let Some(k) = which {
                        theta[*k] += rot;
                    }
                }
            }
            if !free.is_empty() {
                let rest = DMatrix::from_fn(6, 1, |r, _| (x - cw)[r]);
                let alpha = &ftf_inv * (f.transpose() * rest);
                for (c, &n) in free.iter().enumerate() {
                    if let Some(k) = elements[n].2 {
                        theta[k] += alpha[(c, 0)];
                    }
                }
            }
            // Plane x: w_x = θ_Ay s + ..., slope φ_y; plane y: w_y = -θ_Ax s + ..., slope -φ_x.
            let column = [theta[1], d[0], d[4], -theta[0], d[1], -d[3]];
            for (r, v) in column.iter().enumerate() {
                a[(r, j)] = *v;
            }
        }
        let q = nalgebra::Matrix3::new(
            l,
            1.0,
            0.0,
            1.0,
            6.0 / (5.0 * l),
            -0.1,
            0.0,
            -0.1,
            2.0 * l / 15.0,
        );
        let mut q6 = nalgebra::SMatrix::<f64, 6, 6>::zeros();
        q6.fixed_view_mut::<3, 3>(0, 0).copy_from(&q);
        q6.fixed_view_mut::<3, 3>(3, 3).copy_from(&q);
        let g = a.transpose() * q6 * a * tension_n;
        (g + g.transpose()) * 0.5
    }

    /// The scaled compliance `Ĉ = S C S` and the scaled free directions `S g`. With `unit`,
    /// every compliant element gets unit compliance (the structure alone).
    fn scaled_parts(
        &self,
        k_axial_n_per_m: f64,
        length_m: f64,
        unit: bool,
    ) -> (DMatrix<f64>, Vec<Vec6>) {
        let l = length_m;
        let s = scale(l);
        let mut c = DMatrix::<f64>::zeros(6, 6);
        let mut free = Vec::new();
        match &self.strut {
            Strut::Rigid => {
                // Axial compliance 1/k on δz, scaled by 1/l².
                c[(2, 2)] = if unit {
                    1.0
                } else {
                    1.0 / (k_axial_n_per_m * l * l)
                };
            }
            Strut::Beam(beam) => {
                let cb = beam.cantilever_compliance(l);
                for i in 0..6 {
                    for j in 0..6 {
                        c[(i, j)] = if unit {
                            if i == j { 1.0 } else { 0.0 }
                        } else {
                            s[i] * cb[(i, j)] * s[j]
                        };
                    }
                }
            }
        }
        // Scaled directions: base bending [0, -1, 0, 1, 0, 0] and [1, 0, 0, 0, 1, 0], base
        // torsion e_rz, platform rotations e_rx, e_ry, e_rz.
        let base_x = Vec6::new(0.0, -1.0, 0.0, 1.0, 0.0, 0.0);
        let base_y = Vec6::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0);
        let e = |i: usize| Vec6::from_fn(|r, _| if r == i { 1.0 } else { 0.0 });
        let elements = [
            (base_x, self.base.bending),
            (base_y, self.base.bending),
            (e(5), self.base.torsion),
            (e(3), self.platform.bending),
            (e(4), self.platform.bending),
            (e(5), self.platform.torsion),
        ];
        for (g, r) in elements {
            match r {
                Rotational::Rigid => {}
                Rotational::Spring { n_m_per_rad: 0.0 } => free.push(g),
                Rotational::Spring { n_m_per_rad } => {
                    let compliance = if unit { 1.0 } else { 1.0 / n_m_per_rad };
                    for i in 0..6 {
                        for j in 0..6 {
                            c[(i, j)] += compliance * g[i] * g[j];
                        }
                    }
                }
            }
        }
        (c, free)
    }
}

/// `S = diag(1/l, 1/l, 1/l, 1, 1, 1)`.
fn scale(length_m: f64) -> Vec6 {
    let inv = 1.0 / length_m;
    Vec6::new(inv, inv, inv, 1.0, 1.0, 1.0)
}

/// An orthonormal basis (as columns) of the vectors orthogonal to every `free` direction.
fn complement(free: &[Vec6]) -> DMatrix<f64> {
    if free.is_empty() {
        return DMatrix::identity(6, 6);
    }
    let f = DMatrix::from_fn(6, free.len(), |r, c| free[c][r]);
    let eigen = SymmetricEigen::new(&f * f.transpose());
    let max = eigen
        .eigenvalues
        .iter()
        .fold(0.0_f64, |a, v| a.max(v.abs()));
    let null: Vec<usize> = (0..6)
        .filter(|&i| eigen.eigenvalues[i] <= NULL_TOLERANCE * max)
        .collect();
    let mut n = DMatrix::from_fn(6, null.len(), |r, c| eigen.eigenvectors[(r, null[c])]);
    // Snap entries that are round-off of exact zeros, so that an axis-aligned complement (the
    // usual case: e_z for two spherical joints) is exact.
    n.iter_mut().for_each(|x| {
        if x.abs() < 1e-14 {
            *x = 0.0;
        }
    });
    for mut col in n.column_iter_mut() {
        let norm = col.norm();
        if norm > 0.0 {
            col /= norm;
        }
    }
    n
}

/// A (scaled) leg-frame motion in words: `translation along x_L`, or a combination.
fn describe(v: &[f64]) -> String {
    let max = v.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
    let parts: Vec<(usize, f64)> = v
        .iter()
        .enumerate()
        .filter(|(_, x)| x.abs() > 1e-6 * max)
        .map(|(i, &x)| (i, x / max))
        .collect();
    if let [(i, _)] = parts.as_slice() {
        return if *i < 3 {
            format!("translation along {}", LEG_DOF_NAMES[*i])
        } else {
            format!("rotation about {}", &LEG_DOF_NAMES[*i][1..])
        };
    }
    parts
        .iter()
        .map(|(i, x)| format!("{x:+.3} {}", LEG_DOF_NAMES[*i]))
        .collect::<Vec<_>>()
        .join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::leg::beam::{BeamTheory, shear_modulus_from_poisson};
    use approx::assert_relative_eq;

    fn beam() -> BeamSection {
        let g = shear_modulus_from_poisson(70e9, 0.33);
        BeamSection::try_solid_circle(70e9, g, 1e-4, BeamTheory::EulerBernoulli).unwrap()
    }

    fn spring(k: f64) -> Rotational {
        Rotational::Spring { n_m_per_rad: k }
    }

    #[test]
    fn a_rigid_strut_between_spherical_joints_is_the_papers_leg() {
        let chain = LegChain::try_new(Strut::Rigid, Joint::SPHERICAL, Joint::SPHERICAL).unwrap();
        let k = chain.stiffness_at_platform_point(1.0219e7, 0.685);
        let expected = Mat6::from_diagonal(&Vec6::new(0.0, 0.0, 1.0219e7, 0.0, 0.0, 0.0));
        assert_relative_eq!(k, expected, epsilon = 1e-9 * 1.0219e7);
    }

    #[test]
    fn a_clamped_clamped_beam_is_the_beam() {
        let chain = LegChain::try_new(Strut::Beam(beam()), Joint::RIGID, Joint::RIGID).unwrap();
        let l = 0.685;
        let k = chain.stiffness_at_platform_point(0.0, l);
        let expected = beam().cantilever_compliance(l).try_inverse().unwrap();
        assert_relative_eq!(k, expected, max_relative = 1e-9, epsilon = 1e-9);
    }

    #[test]
    fn a_beam_clamped_at_the_base_and_pinned_at_the_platform_is_3ei_over_l3() {
        let chain = LegChain::try_new(Strut::Beam(beam()), Joint::RIGID, Joint::SPHERICAL).unwrap();
        let l = 0.685;
        let k = chain.stiffness_at_platform_point(0.0, l);
        let ei = 70e9 * beam().second_moments_m4()[0];
        assert_relative_eq!(k[(0, 0)], 3.0 * ei / l.powi(3), max_relative = 1e-9);
        assert_relative_eq!(k[(1, 1)], 3.0 * ei / l.powi(3), max_relative = 1e-9);
        assert_relative_eq!(k[(2, 2)], 70e9 * 1e-4 / l, max_relative = 1e-12);
        assert!(k.fixed_view::<3, 3>(3, 3).abs().max() < 1e-9 * k[(2, 2)]);
    }

    #[test]
    fn a_root_flexure_in_series_with_a_beam_adds_its_compliance() {
        // Tip force on a cantilever with a rotational spring k at the root (platform pinned):
        // δ = P l³ / (3 E I) + P l² / k.
        let kf = 500.0;
        let chain = LegChain::try_new(
            Strut::Beam(beam()),
            Joint {
                bending: spring(kf),
                torsion: Rotational::Rigid,
            },
            Joint::SPHERICAL,
        )
        .unwrap();
        let l = 0.685;
        let k = chain.stiffness_at_platform_point(0.0, l);
        let ei = 70e9 * beam().second_moments_m4()[0];
        let flexibility = l.powi(3) / (3.0 * ei) + l * l / kf;
        assert_relative_eq!(k[(0, 0)], 1.0 / flexibility, max_relative = 1e-9);
    }

    #[test]
    fn flexures_on_a_rigid_strut_give_the_lever_stiffness() {
        // Tip translation δ with the platform held: the strut turns by δ / l, both joints bend
        // by that angle: K_xx = (k_A + k_B) / l².
        let (ka, kb, l) = (3e4, 5e4, 0.7);
        let chain = LegChain::try_new(
            Strut::Rigid,
            Joint {
                bending: spring(ka),
                torsion: spring(1e3),
            },
            Joint {
                bending: spring(kb),
                torsion: spring(3e3),
            },
        )
        .unwrap();
        let k = chain.stiffness_at_platform_point(1e7, l);
        assert_relative_eq!(k[(0, 0)], (ka + kb) / (l * l), max_relative = 1e-9);
        assert_relative_eq!(k[(4, 4)], kb, max_relative = 1e-9);
        assert_relative_eq!(k[(0, 4)], -kb / l, max_relative = 1e-9);
        // Torsion: the two torsion springs in series.
        assert_relative_eq!(k[(5, 5)], 1e3 * 3e3 / 4e3, max_relative = 1e-9);
        assert_relative_eq!(k[(2, 2)], 1e7, max_relative = 1e-12);
    }

    #[test]
    fn a_rigid_strut_between_clamped_joints_is_refused() {
        let err = LegChain::try_new(Strut::Rigid, Joint::RIGID, Joint::SPHERICAL).unwrap_err();
        let ChainError::Rigid { motion } = err;
        assert!(motion.contains("x_L") || motion.contains("y_L"), "{motion}");
        // Torsion rigid at both ends, bending free: rigid in torsion.
        let joint = Joint {
            bending: Rotational::FREE,
            torsion: Rotational::Rigid,
        };
        let err = LegChain::try_new(Strut::Rigid, joint, joint).unwrap_err();
        assert_eq!(
            err,
            ChainError::Rigid {
                motion: "rotation about z_L".into()
            }
        );
    }
}
