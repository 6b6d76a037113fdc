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
//! r = sqrt(d² + e²),  w = r + |d|,  ρ = 1 / sqrt(2 r w)       (lanes::rsqrt)
//! c = w ρ,  s = sgn(d) e ρ,  t = s / c = sgn(d) e 2 r ρ²         (sgn(0) = +1)
//! a_pp ← a_pp - t a_pq,  a_qq ← a_qq + t a_pq,  a_pq ← 0
//! a_rp ← c a_rp - s a_rq,  a_rq ← s a_rp + c a_rq               (r ≠ p, q)
//! v_rp ← c v_rp - s v_rq,  v_rq ← s v_rp + c v_rq
//! ```
//!
//! which is `t = sgn(τ) / (|τ| + sqrt(1 + τ²))`, `τ = d / e`, `c = 1 / sqrt(1 + t²)`, written
//! with two square roots and one division, none by `a_pq` (which may vanish).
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
//! * [`order_and_signs`] orders the eigenvalues ascending (a fixed sorting network, so
//!   equal eigenvalues keep their order) and makes each eigenvector's largest-magnitude
//!   component positive (the first one within `1e-9` of the largest), as `modes.rs` does.
//!   Within an exactly repeated eigenvalue the basis is the one the rotations produced; it is
//!   not re-aligned with the coordinate axes as in `modes.rs`.

use super::lanes::{LANES, Lanes, loop6, madd, rsqrt, unroll6};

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
/// rotations into `v` (`v ← v V`; pass the identity for the eigenvectors themselves) when
/// `vectors` is set (else `v` is left as it is: the eigenvalues do not depend on it, so they
/// are the same bit for bit). Returns, per lane, whether it converged, and the number of
/// sweeps run.
#[inline(always)]
pub fn jacobi<const FMA: bool>(
    a: &mut SymLanes,
    v: &mut SymLanes,
    vectors: bool,
) -> ([bool; LANES], usize) {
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
        // The five rounds of ROUNDS, with their indices as constants (so that the compiler
        // keeps the lane arrays in registers and sees no aliasing).
        let t = (eps2, &floor2);
        let mut any = round::<FMA, 0, 1, 2, 3, 4, 5>(a, v, vectors, t, &mut rotated);
        any |= round::<FMA, 0, 2, 1, 4, 3, 5>(a, v, vectors, t, &mut rotated);
        any |= round::<FMA, 0, 3, 1, 5, 2, 4>(a, v, vectors, t, &mut rotated);
        any |= round::<FMA, 0, 4, 1, 3, 2, 5>(a, v, vectors, t, &mut rotated);
        any |= round::<FMA, 0, 5, 1, 2, 3, 4>(a, v, vectors, t, &mut rotated);
        if !any {
            break;
        }
    }
    // After an early stop no lane rotated in the last sweep; after the cap, the lanes that did
    // are not known to have converged.
    (rotated.map(|r| r == 0.0), sweeps)
}

/// Whether each lane rotates the pair `(p, q)`: `a_pq² > ε² |a_pp a_qq| + φ²`.
#[inline(always)]
fn needs_rotation<const FMA: bool>(
    a: &SymLanes,
    p: usize,
    q: usize,
    (eps2, floor2): (f64, &Lanes),
) -> Lanes {
    let mut m = [0.0; LANES];
    for l in 0..LANES {
        let apq = a[p][q][l];
        let rotate = apq * apq > madd::<FMA>(eps2, (a[p][p][l] * a[q][q][l]).abs(), floor2[l]);
        m[l] = if rotate { 1.0 } else { 0.0 };
    }
    m
}

/// The rotation `(c, s)` of the pair `(p, q)` where `mask` is set (`(1, 0)` elsewhere), and the
/// pair's new 2x2 diagonal block written into `a`.
#[inline(always)]
fn angle<const FMA: bool>(a: &mut SymLanes, p: usize, q: usize, mask: &Lanes) -> (Lanes, Lanes) {
    let (mut c, mut s) = ([1.0; LANES], [0.0; LANES]);
    for l in 0..LANES {
        let rotate = mask[l] != 0.0;
        let (app, aqq, apq) = (a[p][p][l], a[q][q][l], a[p][q][l]);
        let d = aqq - app;
        let e = apq + apq;
        let r2 = madd::<FMA>(d, d, e * e);
        let r = r2.sqrt();
        let w = r + d.abs();
        let rho = rsqrt(2.0 * r * w);
        let se = if d < 0.0 { -e } else { e };
        let ta = se * (2.0 * r) * (rho * rho) * apq;
        c[l] = if rotate { w * rho } else { 1.0 };
        s[l] = if rotate { se * rho } else { 0.0 };
        a[p][p][l] = if rotate { app - ta } else { app };
        a[q][q][l] = if rotate { aqq + ta } else { aqq };
        let off = if rotate { 0.0 } else { apq };
        a[p][q][l] = off;
        a[q][p][l] = off;
    }
    (c, s)
}

/// The off-diagonal 2x2 block of rows `(pk, qk)` and columns `(pm, qm)`: `B ← L_k B L_mᵀ`,
/// `L = [[c, -s], [s, c]]`, mirrored.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn rotate_block<const FMA: bool>(
    a: &mut SymLanes,
    (pk, qk): (usize, usize),
    (pm, qm): (usize, usize),
    (ck, sk): (&Lanes, &Lanes),
    (cm, sm): (&Lanes, &Lanes),
) {
    for l in 0..LANES {
        let (b00, b01, b10, b11) = (a[pk][pm][l], a[pk][qm][l], a[qk][pm][l], a[qk][qm][l]);
        let t00 = madd::<FMA>(cm[l], b00, -(sm[l] * b01));
        let t01 = madd::<FMA>(sm[l], b00, cm[l] * b01);
        let t10 = madd::<FMA>(cm[l], b10, -(sm[l] * b11));
        let t11 = madd::<FMA>(sm[l], b10, cm[l] * b11);
        let n00 = madd::<FMA>(ck[l], t00, -(sk[l] * t10));
        let n01 = madd::<FMA>(ck[l], t01, -(sk[l] * t11));
        let n10 = madd::<FMA>(sk[l], t00, ck[l] * t10);
        let n11 = madd::<FMA>(sk[l], t01, ck[l] * t11);
        a[pk][pm][l] = n00;
        a[pm][pk][l] = n00;
        a[pk][qm][l] = n01;
        a[qm][pk][l] = n01;
        a[qk][pm][l] = n10;
        a[pm][qk][l] = n10;
        a[qk][qm][l] = n11;
        a[qm][qk][l] = n11;
    }
}

/// One round of three disjoint rotations `(P0, Q0)`, `(P1, Q1)`, `(P2, Q2)` (a partition of
/// 0..6), accumulated into `v` when `vectors`. Returns whether any lane rotated.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn round<
    const FMA: bool,
    const P0: usize,
    const Q0: usize,
    const P1: usize,
    const Q1: usize,
    const P2: usize,
    const Q2: usize,
>(
    a: &mut SymLanes,
    v: &mut SymLanes,
    vectors: bool,
    tolerance: (f64, &Lanes),
    rotated: &mut Lanes,
) -> bool {
    let m0 = needs_rotation::<FMA>(a, P0, Q0, tolerance);
    let m1 = needs_rotation::<FMA>(a, P1, Q1, tolerance);
    let m2 = needs_rotation::<FMA>(a, P2, Q2, tolerance);
    let mut any = false;
    for l in 0..LANES {
        let m = m0[l] + m1[l] + m2[l];
        rotated[l] = if m != 0.0 { 1.0 } else { rotated[l] };
        any |= m != 0.0;
    }
    if !any {
        return false;
    }
    let (c0, s0) = angle::<FMA>(a, P0, Q0, &m0);
    let (c1, s1) = angle::<FMA>(a, P1, Q1, &m1);
    let (c2, s2) = angle::<FMA>(a, P2, Q2, &m2);
    // The rotations commute; the rest of `a` is three off-diagonal 2x2 blocks.
    rotate_block::<FMA>(a, (P0, Q0), (P1, Q1), (&c0, &s0), (&c1, &s1));
    rotate_block::<FMA>(a, (P0, Q0), (P2, Q2), (&c0, &s0), (&c2, &s2));
    rotate_block::<FMA>(a, (P1, Q1), (P2, Q2), (&c1, &s1), (&c2, &s2));
    if !vectors {
        return true;
    }
    unroll6!(r => {
        let row = &mut v[r];
        for l in 0..LANES {
            let (a0, b0) = (row[P0][l], row[Q0][l]);
            let (a1, b1) = (row[P1][l], row[Q1][l]);
            let (a2, b2) = (row[P2][l], row[Q2][l]);
            row[P0][l] = madd::<FMA>(c0[l], a0, -(s0[l] * b0));
            row[Q0][l] = madd::<FMA>(s0[l], a0, c0[l] * b0);
            row[P1][l] = madd::<FMA>(c1[l], a1, -(s1[l] * b1));
            row[Q1][l] = madd::<FMA>(s1[l], a1, c1[l] * b1);
            row[P2][l] = madd::<FMA>(c2[l], a2, -(s2[l] * b2));
            row[Q2][l] = madd::<FMA>(s2[l], a2, c2[l] * b2);
        }
    });
    true
}

/// The comparators of an optimal sorting network for six elements (12 compare-exchanges,
/// Knuth, *TAOCP* vol. 3, §5.3.4).
/// (Applied with constant indices in [`order_and_signs`].)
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

/// One compare-exchange of the network: lanes where `λ_i > λ_j` swap `(λ, index)`. The swap
/// mask is computed in a loop of its own, before anything is swapped: written as one loop
/// (compare, then the four selects), the AVX2 build with 16 lanes gave duplicated indices
/// (the same eigenvector twice, in 684 of the 720 orders of six distinct eigenvalues), while
/// the portable build was right; this form is right in both.
#[inline(always)]
fn compare_exchange<const I: usize, const J: usize>(
    lambda: &mut [Lanes; 6],
    index: &mut [Lanes; 6],
) {
    let mut swap = [false; LANES];
    for l in 0..LANES {
        swap[l] = lambda[I][l] > lambda[J][l];
    }
    for l in 0..LANES {
        let (li, lj) = (lambda[I][l], lambda[J][l]);
        lambda[I][l] = if swap[l] { lj } else { li };
        lambda[J][l] = if swap[l] { li } else { lj };
    }
    for l in 0..LANES {
        let (xi, xj) = (index[I][l], index[J][l]);
        index[I][l] = if swap[l] { xj } else { xi };
        index[J][l] = if swap[l] { xi } else { xj };
    }
}

/// The order and signs of each lane's eigenpairs, applied when the lanes are unpacked: sorts
/// `lambda` ascending and returns `order` ([`ascending`]) and `sign` ([`signs`]).
#[inline(always)]
pub fn order_and_signs(lambda: &mut [Lanes; 6], vectors: &SymLanes) -> ([Lanes; 6], [Lanes; 6]) {
    (ascending(lambda), signs(vectors))
}

/// Sorts each lane's `lambda` ascending and returns `order` (`order[j]`: the column, as a
/// number, of the `j`-th smallest eigenvalue; equal eigenvalues keep their order).
#[inline(always)]
pub fn ascending(lambda: &mut [Lanes; 6]) -> [Lanes; 6] {
    let mut order = [[0.0; LANES]; 6];
    unroll6!(j => {
        order[j] = [j as f64; LANES];
    });
    // SORT6, with its indices as constants.
    compare_exchange::<0, 5>(lambda, &mut order);
    compare_exchange::<1, 3>(lambda, &mut order);
    compare_exchange::<2, 4>(lambda, &mut order);
    compare_exchange::<1, 2>(lambda, &mut order);
    compare_exchange::<3, 4>(lambda, &mut order);
    compare_exchange::<0, 3>(lambda, &mut order);
    compare_exchange::<2, 5>(lambda, &mut order);
    compare_exchange::<0, 1>(lambda, &mut order);
    compare_exchange::<2, 3>(lambda, &mut order);
    compare_exchange::<4, 5>(lambda, &mut order);
    compare_exchange::<1, 2>(lambda, &mut order);
    compare_exchange::<3, 4>(lambda, &mut order);
    order
}

/// `±1` per column of `vectors`, making its largest-magnitude component positive (the first
/// one within `1e-9` of the largest deciding).
#[inline(always)]
pub fn signs(vectors: &SymLanes) -> [Lanes; 6] {
    let mut sign = [[1.0; LANES]; 6];
    loop6!(col => {
        let mut max = [0.0_f64; LANES];
        unroll6!(row => {
            for l in 0..LANES {
                let a = vectors[row][col][l].abs();
                max[l] = if a > max[l] { a } else { max[l] };
            }
        });
        // From the last row to the first, so that the first qualifying row decides.
        let mut pick = [0.0; LANES];
        unroll6!(k => {
            let row = 5 - k;
            for l in 0..LANES {
                let x = vectors[row][col][l];
                pick[l] = if x.abs() >= max[l] * (1.0 - 1e-9) { x } else { pick[l] };
            }
        });
        for l in 0..LANES {
            sign[col][l] = if pick[l] < 0.0 { -1.0 } else { 1.0 };
        }
    });
    sign
}

/// Lane `l`'s eigenvectors as `out[j][dof]`, in the order and with the signs of
/// [`order_and_signs`].
#[inline]
pub fn unpack_vectors(
    vectors: &SymLanes,
    order: &[Lanes; 6],
    sign: &[Lanes; 6],
    l: usize,
) -> [[f64; 6]; 6] {
    std::array::from_fn(|j| {
        // An index in 0..6 stored exactly as a float.
        let col = (order[j][l] as usize).min(5);
        std::array::from_fn(|dof| sign[col][l] * vectors[dof][col][l])
    })
}

/// The eigen-decomposition of up to [`LANES`] symmetric matrices by the batched solver:
/// per matrix, the eigenvalues ascending and the eigenvectors as columns (orthonormal, signs
/// as in [`order_and_signs`]), and whether it converged. Matrices are symmetrised first.
/// Unused lanes are filled with the identity. This is the solver's public face for tests and
/// benchmarks; the Monte Carlo path calls the kernel directly.
pub fn symmetric_eigen_batch(
    backend: super::lanes::Backend,
    matrices: &[crate::math::Mat6],
) -> Vec<(crate::math::Vec6, crate::math::Mat6, bool)> {
    let mut out = Vec::with_capacity(matrices.len());
    for chunk in matrices.chunks(LANES) {
        let mut work = EigenWork::default();
        for l in 0..LANES {
            for i in 0..6 {
                work.v[i][i][l] = 1.0;
                for j in 0..6 {
                    work.a[i][j][l] = match chunk.get(l) {
                        Some(m) => 0.5 * (m[(i, j)] + m[(j, i)]),
                        None => f64::from(u8::from(i == j)),
                    };
                }
            }
        }
        eigen_kernel_dispatch(backend, &mut work);
        for l in 0..chunk.len() {
            let values = crate::math::Vec6::from_fn(|j, _| work.lambda[j][l]);
            let v = unpack_vectors(&work.v, &work.order, &work.sign, l);
            let vectors = crate::math::Mat6::from_fn(|dof, j| v[j][dof]);
            out.push((values, vectors, work.converged[l]));
        }
    }
    out
}

/// The buffers of [`symmetric_eigen_batch`].
#[derive(Debug, Clone, Copy)]
struct EigenWork {
    a: SymLanes,
    v: SymLanes,
    lambda: [Lanes; 6],
    order: [Lanes; 6],
    sign: [Lanes; 6],
    converged: [bool; LANES],
}

impl Default for EigenWork {
    fn default() -> Self {
        Self {
            a: [[[0.0; LANES]; 6]; 6],
            v: [[[0.0; LANES]; 6]; 6],
            lambda: [[0.0; LANES]; 6],
            order: [[0.0; LANES]; 6],
            sign: [[0.0; LANES]; 6],
            converged: [false; LANES],
        }
    }
}

#[inline(always)]
fn eigen_kernel<const FMA: bool>(w: &mut EigenWork) {
    let (c, _) = jacobi::<FMA>(&mut w.a, &mut w.v, true);
    w.converged = c;
    unroll6!(j => {
        w.lambda[j] = w.a[j][j];
    });
    let (order, sign) = order_and_signs(&mut w.lambda, &w.v);
    w.order = order;
    w.sign = sign;
}

super::lanes::dispatch!(fn eigen_kernel_dispatch => eigen_kernel(w: &mut EigenWork));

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
                // Column j is -e_j: its sign must be flipped.
                vectors[j][j][0] = -1.0;
            }
            let (order, sign) = order_and_signs(&mut lambda, &vectors);
            let out = unpack_vectors(&vectors, &order, &sign, 0);
            for j in 0..6 {
                assert_eq!(lambda[j][0], j as f64);
                // The j-th vector is the unit vector of the position that held key j.
                let from = perm.iter().position(|&k| k == j).unwrap();
                assert_eq!(out[j][from], 1.0);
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
