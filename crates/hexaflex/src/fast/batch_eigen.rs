//! Batched symmetric 6x6 eigen-solver: cyclic Jacobi on [`LANES`] matrices in lockstep.
//!
//! # Why hand-written
//!
//! The Monte Carlo path solves millions of 6x6 symmetric eigenproblems per second. nalgebra's
//! `SymmetricEigen` on a `Matrix6` (Householder tridiagonalisation and implicit QR) takes about
//! 1.3 µs per matrix on the reference machine (see the README), more than the whole budget of
//! one sample, and no crate solves many small eigenproblems side by side in SIMD lanes. Jacobi's
//! method vectorises across matrices without any data-dependent branch (a rotation that is not
//! needed is a select of `c = 1, s = 0`), is accurate to high relative precision, and converges
//! quadratically, which the caller exploits by handing it matrices that are already nearly
//! diagonal (the fast path rotates each sample into the nominal model's modal basis first).
//!
//! # Method
//!
//! Cyclic Jacobi (Golub and Van Loan, *Matrix Computations*, 4th ed., §8.5.2-8.5.4;
//! Rutishauser's update) in the round-robin order of [`ROUNDS`]. For the pair `(p, q)`, with
//! `d = a_qq - a_pp`, `e = 2 a_pq`:
//!
//! ```text
//! r = sqrt(d² + e²),  w = r + |d|,  ρ = 1 / sqrt(2 r w)
//! c = w ρ,  s = sgn(d) e ρ,  t = s / c = sgn(d) e 2 r ρ²         (sgn(0) = +1)
//! a_pp ← a_pp - t a_pq,  a_qq ← a_qq + t a_pq,  a_pq ← 0
//! a_rp ← c a_rp - s a_rq,  a_rq ← s a_rp + c a_rq               (r ≠ p, q)
//! v_rp ← c v_rp - s v_rq,  v_rq ← s v_rp + c v_rq
//! ```
//!
//! which is `t = sgn(τ) / (|τ| + sqrt(1 + τ²))`, `τ = d / e`, `c = 1 / sqrt(1 + t²)`, written
//! with two square roots and one division and no division by `a_pq`.
//!
//! # Guarantees
//!
//! * A rotation is applied in a lane only where `a_pq² > ε² |a_pp a_qq| + φ²` (`ε` =
//!   [`JACOBI_TOLERANCE`], `φ = ε · 1e-4 · max_i |a_ii|`): the relative criterion of
//!   Demmel and Veselić (*SIAM J. Matrix Anal. Appl.* 13, 1992), which gives eigenvalues to
//!   high relative accuracy, with a tiny absolute floor for (near-)singular matrices.
//! * A lane is converged when a whole sweep applies no rotation to it; the batch stops when
//!   every lane is, or after [`MAX_SWEEPS`] sweeps (then the lanes still rotating are reported
//!   as not converged).
//! * A lane's result depends on its own matrix only: once converged, every later rotation is
//!   the identity select, which leaves its numbers unchanged bit for bit.
//! * [`sort_and_fix_signs`] orders the eigenvalues ascending (a fixed sorting network, so
//!   equal eigenvalues keep their order) and makes each eigenvector's largest-magnitude
//!   component positive (the first one within `1e-9` of the largest), as `modes.rs` does.
//!   Within an exactly repeated eigenvalue the basis is the one the rotations produced; it is
//!   not re-aligned with the coordinate axes as in `modes.rs`.

use super::lanes::{LANES, Lanes, madd};

/// Relative off-diagonal tolerance `ε` of the rotation criterion: 1e-14, a few hundred units
/// of round-off, far below the 1e-12 relative accuracy promised for the frequencies.
pub const JACOBI_TOLERANCE: f64 = 1e-14;

/// Most sweeps before giving up. A dense 6x6 matrix needs about 6 to 8 from scratch (Golub and
/// Van Loan §8.5.3); a nearly diagonal one about 3.
pub const MAX_SWEEPS: usize = 20;

/// A symmetric 6x6 matrix per lane, stored in full: `a[i][j][lane]`.
pub type SymLanes = [[Lanes; 6]; 6];

/// The 15 pairs of a sweep in the round-robin ("parallel") order: five rounds of three
/// disjoint pairs (Brent and Luk, *SIAM J. Sci. Stat. Comput.* 6, 1985; Golub and Van Loan
/// §8.5.4). The three rotations of a round touch disjoint rows and columns of their 2x2
/// diagonal blocks, so their angles are computed side by side (three independent chains of
/// square roots and divisions in flight instead of one) and the rotations commute.
pub const ROUNDS: [[(usize, usize); 3]; 5] = [
    [(0, 1), (2, 3), (4, 5)],
    [(0, 2), (1, 4), (3, 5)],
    [(0, 3), (1, 5), (2, 4)],
    [(0, 4), (1, 3), (2, 5)],
    [(0, 5), (1, 2), (3, 4)],
];

/// Diagonalises each lane's symmetric matrix `a` in place (`a ← Vᵀ a V`), accumulating the
/// rotations into `v` (`v ← v V`; pass the identity for the eigenvectors themselves). Returns,
/// per lane, whether it converged, and the number of sweeps run.
#[inline(always)]
pub fn jacobi<const FMA: bool>(a: &mut SymLanes, v: &mut SymLanes) -> ([bool; LANES], usize) {
    let eps2 = JACOBI_TOLERANCE * JACOBI_TOLERANCE;
    let mut floor2 = [0.0; LANES];
    for (i, row) in a.iter().enumerate() {
        for l in 0..LANES {
            let f = JACOBI_TOLERANCE * 1e-4 * row[i][l].abs();
            floor2[l] = if f * f > floor2[l] { f * f } else { floor2[l] };
        }
    }
    // 1.0 where the lane rotated in the current sweep.
    let mut rotated = [0.0; LANES];
    let mut sweeps = 0;
    while sweeps < MAX_SWEEPS {
        sweeps += 1;
        rotated = [0.0; LANES];
        let mut any_in_sweep = false;
        for round in ROUNDS {
            // Which lanes rotate which pair: cheap, so that a converged batch skips the rest.
            let mut mask = [[0.0; LANES]; 3];
            let mut any = false;
            for (k, &(p, q)) in round.iter().enumerate() {
                for l in 0..LANES {
                    let apq = a[p][q][l];
                    let rotate =
                        apq * apq > madd::<FMA>(eps2, (a[p][p][l] * a[q][q][l]).abs(), floor2[l]);
                    mask[k][l] = if rotate { 1.0 } else { 0.0 };
                    rotated[l] = if rotate { 1.0 } else { rotated[l] };
                    any |= rotate;
                }
            }
            if !any {
                continue;
            }
            any_in_sweep = true;
            // The three angles, and the new 2x2 diagonal blocks. (Every step below loads whole
            // lane arrays, computes, then stores, so that the compiler sees no aliasing.)
            let mut c = [[1.0; LANES]; 3];
            let mut s = [[0.0; LANES]; 3];
            for (k, &(p, q)) in round.iter().enumerate() {
                let (app, aqq, apq) = (a[p][p], a[q][q], a[p][q]);
                let (mut npp, mut nqq, mut off) = ([0.0; LANES], [0.0; LANES], [0.0; LANES]);
                for l in 0..LANES {
                    let rotate = mask[k][l] != 0.0;
                    let d = aqq[l] - app[l];
                    let e = apq[l] + apq[l];
                    let r = madd::<FMA>(d, d, e * e).sqrt();
                    let w = r + d.abs();
                    let rho = 1.0 / (2.0 * r * w).sqrt();
                    let se = if d < 0.0 { -e } else { e };
                    let ta = se * (2.0 * r) * (rho * rho) * apq[l];
                    c[k][l] = if rotate { w * rho } else { 1.0 };
                    s[k][l] = if rotate { se * rho } else { 0.0 };
                    npp[l] = if rotate { app[l] - ta } else { app[l] };
                    nqq[l] = if rotate { aqq[l] + ta } else { aqq[l] };
                    off[l] = if rotate { 0.0 } else { apq[l] };
                }
                a[p][p] = npp;
                a[q][q] = nqq;
                a[p][q] = off;
                a[q][p] = off;
            }
            // The rotations commute: apply them one after the other.
            for (k, &(p, q)) in round.iter().enumerate() {
                let (c, s) = (&c[k], &s[k]);
                for r in 0..6 {
                    if r == p || r == q {
                        continue;
                    }
                    let (arp, arq) = (a[r][p], a[r][q]);
                    let (mut nrp, mut nrq) = ([0.0; LANES], [0.0; LANES]);
                    for l in 0..LANES {
                        nrp[l] = madd::<FMA>(c[l], arp[l], -(s[l] * arq[l]));
                        nrq[l] = madd::<FMA>(s[l], arp[l], c[l] * arq[l]);
                    }
                    a[r][p] = nrp;
                    a[p][r] = nrp;
                    a[r][q] = nrq;
                    a[q][r] = nrq;
                }
                for row in v.iter_mut() {
                    let (vp, vq) = (row[p], row[q]);
                    let (mut np, mut nq) = ([0.0; LANES], [0.0; LANES]);
                    for l in 0..LANES {
                        np[l] = madd::<FMA>(c[l], vp[l], -(s[l] * vq[l]));
                        nq[l] = madd::<FMA>(s[l], vp[l], c[l] * vq[l]);
                    }
                    row[p] = np;
                    row[q] = nq;
                }
            }
        }
        if !any_in_sweep {
            break;
        }
    }
    // After an early stop no lane rotated in the last sweep; after the cap, the lanes that did
    // are not known to have converged.
    (rotated.map(|r| r == 0.0), sweeps)
}

/// The comparators of an optimal sorting network for six elements (12 compare-exchanges,
/// Knuth, *TAOCP* vol. 3, §5.3.4).
pub const SORT6: [(usize, usize); 12] = [
    (0, 5),
    (1, 3),
    (2, 4),
    (1, 2),
    (3, 4),
    (0, 3),
    (2, 5),
    (0, 1),
    (2, 3),
    (4, 5),
    (1, 2),
    (3, 4),
];

/// Sorts each lane's eigenvalues `lambda[j]` ascending, moving the eigenvector columns
/// `vectors[dof][j]` with them, and makes each column's largest-magnitude component positive.
#[inline(always)]
pub fn sort_and_fix_signs(lambda: &mut [Lanes; 6], vectors: &mut SymLanes) {
    for (i, j) in SORT6 {
        let (li, lj) = (lambda[i], lambda[j]);
        let mut swap = [false; LANES];
        let (mut lo, mut hi) = ([0.0; LANES], [0.0; LANES]);
        for l in 0..LANES {
            swap[l] = li[l] > lj[l];
            lo[l] = if swap[l] { lj[l] } else { li[l] };
            hi[l] = if swap[l] { li[l] } else { lj[l] };
        }
        lambda[i] = lo;
        lambda[j] = hi;
        for row in vectors.iter_mut() {
            let (vi, vj) = (row[i], row[j]);
            let (mut ni, mut nj) = ([0.0; LANES], [0.0; LANES]);
            for l in 0..LANES {
                ni[l] = if swap[l] { vj[l] } else { vi[l] };
                nj[l] = if swap[l] { vi[l] } else { vj[l] };
            }
            row[i] = ni;
            row[j] = nj;
        }
    }
    for col in 0..6 {
        let mut max = [0.0_f64; LANES];
        for row in vectors.iter() {
            for l in 0..LANES {
                let a = row[col][l].abs();
                max[l] = if a > max[l] { a } else { max[l] };
            }
        }
        // The first component (in DOF order) within 1e-9 of the largest decides the sign.
        let mut pick = [0.0; LANES];
        for row in vectors.iter().rev() {
            for l in 0..LANES {
                let x = row[col][l];
                pick[l] = if x.abs() >= max[l] * (1.0 - 1e-9) { x } else { pick[l] };
            }
        }
        for row in vectors.iter_mut() {
            let mut n = row[col];
            for l in 0..LANES {
                n[l] = if pick[l] < 0.0 { -n[l] } else { n[l] };
            }
            row[col] = n;
        }
    }
}

/// The eigen-decomposition of up to [`LANES`] symmetric matrices by the batched solver:
/// per matrix, the eigenvalues ascending and the eigenvectors as columns (orthonormal, signs
/// as in [`sort_and_fix_signs`]), and whether it converged. Matrices are symmetrised first.
/// Unused lanes are filled with the identity. This is the solver's public face for tests and
/// benchmarks; the Monte Carlo path calls the kernel directly.
pub fn symmetric_eigen_batch(
    backend: super::lanes::Backend,
    matrices: &[crate::math::Mat6],
) -> Vec<(crate::math::Vec6, crate::math::Mat6, bool)> {
    let mut out = Vec::with_capacity(matrices.len());
    for chunk in matrices.chunks(LANES) {
        let mut a = [[[0.0; LANES]; 6]; 6];
        let mut v = [[[0.0; LANES]; 6]; 6];
        for l in 0..LANES {
            for i in 0..6 {
                v[i][i][l] = 1.0;
                for j in 0..6 {
                    a[i][j][l] = match chunk.get(l) {
                        Some(m) => 0.5 * (m[(i, j)] + m[(j, i)]),
                        None => f64::from(u8::from(i == j)),
                    };
                }
            }
        }
        let mut converged = [false; LANES];
        eigen_kernel_dispatch(backend, &mut a, &mut v, &mut converged);
        for l in 0..chunk.len() {
            let values = crate::math::Vec6::from_fn(|j, _| a[j][j][l]);
            let vectors = crate::math::Mat6::from_fn(|i, j| v[i][j][l]);
            out.push((values, vectors, converged[l]));
        }
    }
    out
}

#[inline(always)]
fn eigen_kernel<const FMA: bool>(
    a: &mut SymLanes,
    v: &mut SymLanes,
    converged: &mut [bool; LANES],
) {
    let (c, _) = jacobi::<FMA>(a, v);
    *converged = c;
    let mut lambda = [[0.0; LANES]; 6];
    for (j, row) in lambda.iter_mut().enumerate() {
        *row = a[j][j];
    }
    sort_and_fix_signs(&mut lambda, v);
    for (j, row) in lambda.iter().enumerate() {
        a[j][j] = *row;
    }
}

super::lanes::dispatch!(
    fn eigen_kernel_dispatch => eigen_kernel(
        a: &mut SymLanes,
        v: &mut SymLanes,
        converged: &mut [bool; LANES],
    )
);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fast::lanes::Backend;
    use crate::math::Mat6;

    #[test]
    fn the_sorting_network_sorts_every_permutation() {
        // Every permutation of six distinct keys, in one lane at a time.
        let mut perm = [0usize, 1, 2, 3, 4, 5];
        let mut count = 0;
        loop {
            let mut lambda = [[0.0; LANES]; 6];
            let mut vectors = [[[0.0; LANES]; 6]; 6];
            for j in 0..6 {
                lambda[j][0] = perm[j] as f64;
                vectors[j][j][0] = 1.0;
            }
            sort_and_fix_signs(&mut lambda, &mut vectors);
            for j in 0..6 {
                assert_eq!(lambda[j][0], j as f64);
                // Column j is the unit vector of the position that held key j.
                let from = perm.iter().position(|&k| k == j).unwrap();
                assert_eq!(vectors[from][j][0], 1.0);
            }
            count += 1;
            // Next permutation in lexicographic order.
            let Some(i) = (0..5).rev().find(|&i| perm[i] < perm[i + 1]) else {
                break;
            };
            let k = (i + 1..6).rev().find(|&k| perm[k] > perm[i]).unwrap();
            perm.swap(i, k);
            perm[i + 1..].reverse();
        }
        assert_eq!(count, 720);
    }

    #[test]
    fn a_diagonal_matrix_needs_one_sweep_and_no_rotation() {
        let m = Mat6::from_diagonal(&crate::math::Vec6::new(3.0, 1.0, 2.0, 6.0, 5.0, 4.0));
        let out = symmetric_eigen_batch(Backend::detect(), &[m]);
        let (values, vectors, converged) = &out[0];
        assert!(converged);
        assert_eq!(values.as_slice(), &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        assert_eq!(vectors[(1, 0)], 1.0);
        assert_eq!(vectors[(0, 2)], 1.0);
    }
}
