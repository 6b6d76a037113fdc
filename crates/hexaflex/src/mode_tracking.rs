//! Mode tracking along a sweep: which mode at the next grid point continues each mode of the
//! previous one, judged by the modes' shapes rather than by the order of their frequencies
//! (sorted order jumps between mode families wherever two frequencies cross).
//!
//! # Criterion
//!
//! The modal assurance criterion (Allemang and Brown, "A correlation coefficient for modal
//! vector analysis", IMAC 1982), weighted by the mass matrix `M` of the later point:
//!
//! ```text
//! MAC(a, b) = (aᵀ M b)² / ((aᵀ M a) (bᵀ M b))      in [0, 1], 1 for parallel shapes
//! ```
//!
//! The weighting makes it independent of units (translations in m and rotations in rad weigh
//! by the inertia they move) and, for mass-normalised shapes of one model, equal to 1 between a
//! mode and itself and 0 between two different modes.
//!
//! # Assignment
//!
//! The modes of the later point are assigned one to one to those of the earlier point so that
//! the sum of the pairs' MAC is largest: the linear assignment problem, solved exactly by the
//! Hungarian method with potentials (Kuhn, *Naval Res. Logist. Q.* 2, 1955; Munkres, *J. SIAM*
//! 5, 1957), `O(n³)`. It is written here rather than taken from a crate: the library takes no
//! dependency for the forty lines a 6- or 12-mode problem needs.
//!
//! # Ambiguity
//!
//! A pair is flagged ambiguous where its MAC is below [`MIN_MAC`] (the shape changed more
//! than a step of the grid should change it) or where another mode of the later point also
//! resembles it with a MAC above [`RIVAL_MAC`] (two shapes mixing, as near a veering or a
//! repeated frequency): there the continuation is a guess, and a finer grid decides it.

use nalgebra::DMatrix;

/// Below this MAC a pairing is ambiguous: 0.8, the value under which modal correlation
/// practice stops calling two shapes the same mode (Allemang, *Sound and Vibration* 37, 2003).
pub const MIN_MAC: f64 = 0.8;

/// Above this MAC a second candidate makes a pairing ambiguous: 0.5, where the rival shares at
/// least half its mass-weighted direction with the mode.
pub const RIVAL_MAC: f64 = 0.5;

/// The modes at one grid point: shapes (columns) and the mass matrix that weighs them.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeShapes {
    /// Mode shapes, one per column, in ascending frequency.
    pub shapes: DMatrix<f64>,
    /// The mass matrix of the point's model.
    pub mass: DMatrix<f64>,
}

/// How the modes of a later point continue those of an earlier one.
#[derive(Debug, Clone, PartialEq)]
pub struct Tracking {
    /// `order[i]`: the mode (column) of the later point that continues mode `i` of the
    /// earlier one.
    pub order: Vec<usize>,
    /// The MAC of each pairing `(i, order[i])`.
    pub mac: Vec<f64>,
    /// Whether each pairing is ambiguous (see the module doc).
    pub ambiguous: Vec<bool>,
}

impl Tracking {
    /// Whether any pairing is ambiguous.
    pub fn is_ambiguous(&self) -> bool {
        self.ambiguous.iter().any(|&a| a)
    }
}

/// `MAC(a_i, b_j)` for every column `a_i` of `a` and `b_j` of `b`, weighted by `mass`.
pub fn mac_matrix(a: &DMatrix<f64>, b: &DMatrix<f64>, mass: &DMatrix<f64>) -> DMatrix<f64> {
    let (ma, mb) = (mass * a, mass * b);
    let cross = a.transpose() * &mb;
    let na: Vec<f64> = (0..a.ncols())
        .map(|i| a.column(i).dot(&ma.column(i)))
        .collect();
    let nb: Vec<f64> = (0..b.ncols())
        .map(|j| b.column(j).dot(&mb.column(j)))
        .collect();
    DMatrix::from_fn(a.ncols(), b.ncols(), |i, j| {
        let d = na[i] * nb[j];
        if d > 0.0 {
            cross[(i, j)].powi(2) / d
        } else {
            0.0
        }
    })
}

/// The assignment of the columns of `cost` (square) to its rows with the least total cost:
/// `result[row] = column` (the Hungarian method with potentials).
fn assignment(cost: &DMatrix<f64>) -> Vec<usize> {
    let n = cost.nrows();
    // 1-based arrays of the classic formulation; index 0 is the virtual start.
    let (mut u, mut v) = (vec![0.0; n + 1], vec![0.0; n + 1]);
    let mut row_of = vec![0usize; n + 1];
    let mut way = vec![0usize; n + 1];
    for i in 1..=n {
        row_of[0] = i;
        let mut j0 = 0;
        let mut min_to = vec![f64::INFINITY; n + 1];
        let mut used = vec![false; n + 1];
        loop {
            used[j0] = true;
            let i0 = row_of[j0];
            let (mut delta, mut j1) = (f64::INFINITY, 0);
            for j in 1..=n {
                if !used[j] {
                    let reduced = cost[(i0 - 1, j - 1)] - u[i0] - v[j];
                    if reduced < min_to[j] {
                        min_to[j] = reduced;
                        way[j] = j0;
                    }
                    if min_to[j] < delta {
                        delta = min_to[j];
                        j1 = j;
                    }
                }
            }
            for j in 0..=n {
                if used[j] {
                    u[row_of[j]] += delta;
                    v[j] -= delta;
                } else {
                    min_to[j] -= delta;
                }
            }
            j0 = j1;
            if row_of[j0] == 0 {
                break;
            }
        }
        loop {
            let j1 = way[j0];
            row_of[j0] = row_of[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
    }
    let mut result = vec![0; n];
    for j in 1..=n {
        if row_of[j] > 0 {
            result[row_of[j] - 1] = j - 1;
        }
    }
    result
}

/// How the modes of `next` continue those of `prev` (both with the same number of modes);
/// `None` when the counts differ or there are none.
pub fn track(prev: &ModeShapes, next: &ModeShapes) -> Option<Tracking> {
    let n = prev.shapes.ncols();
    if n == 0 || next.shapes.ncols() != n || prev.shapes.nrows() != next.mass.nrows() {
        return None;
    }
    let mac = mac_matrix(&prev.shapes, &next.shapes, &next.mass);
    let order = assignment(&mac.map(|m| 1.0 - m));
    let pair_mac: Vec<f64> = order
        .iter()
        .enumerate()
        .map(|(i, &j)| mac[(i, j)])
        .collect();
    let ambiguous = order
        .iter()
        .enumerate()
        .map(|(i, &j)| {
            let rival = (0..n)
                .filter(|&k| k != j)
                .map(|k| mac[(i, k)])
                .fold(0.0, f64::max);
            mac[(i, j)] < MIN_MAC || rival > RIVAL_MAC
        })
        .collect();
    Some(Tracking {
        order,
        mac: pair_mac,
        ambiguous,
    })
}

/// Tracks the modes along a sequence of grid points (`None` where the model failed: the
/// tracking continues from the last valid point). Returns, for each point, which of its modes
/// each track is (`tracks[t]` = the mode of the point continuing track `t`) and whether that
/// step was ambiguous; tracks are numbered by the order of the modes at the first valid point.
pub fn follow(points: &[Option<&ModeShapes>]) -> Vec<Option<(Vec<usize>, Vec<bool>)>> {
    let mut out = Vec::with_capacity(points.len());
    // The last valid point's shapes and which of its modes each track is.
    let mut last: Option<(&ModeShapes, Vec<usize>)> = None;
    for point in points {
        let step = match (point, &last) {
            (None, _) => None,
            (Some(p), None) => {
                let n = p.shapes.ncols();
                last = Some((p, (0..n).collect()));
                Some(((0..n).collect(), vec![false; n]))
            }
            (Some(p), Some((prev, tracks))) => match track(prev, p) {
                Some(t) => {
                    let now: Vec<usize> = tracks.iter().map(|&m| t.order[m]).collect();
                    let flags = tracks.iter().map(|&m| t.ambiguous[m]).collect();
                    last = Some((p, now.clone()));
                    Some((now, flags))
                }
                None => None,
            },
        };
        out.push(step);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two modes of a 2-DOF system whose shapes are `[cos a, sin a]` and `[−sin a, cos a]`
    /// (unit mass), in the order of frequencies given.
    fn rotated(angle: f64, swapped: bool) -> ModeShapes {
        let (c, s) = (angle.cos(), angle.sin());
        let (a, b) = ([c, s], [-s, c]);
        let (first, second) = if swapped { (b, a) } else { (a, b) };
        ModeShapes {
            shapes: DMatrix::from_column_slice(2, 2, &[first[0], first[1], second[0], second[1]]),
            mass: DMatrix::identity(2, 2),
        }
    }

    #[test]
    fn the_assignment_is_the_best_of_every_permutation() {
        // A 5x5 cost matrix: compare with brute force over all 120 permutations.
        let cost = DMatrix::from_fn(5, 5, |i, j| (((i * 7 + j * 13) % 11) as f64).sqrt());
        let best = assignment(&cost);
        let total = |p: &[usize]| {
            p.iter()
                .enumerate()
                .map(|(i, &j)| cost[(i, j)])
                .sum::<f64>()
        };
        let mut brute = f64::INFINITY;
        let mut perm: Vec<usize> = (0..5).collect();
        // Heap's algorithm.
        fn heap(k: usize, p: &mut Vec<usize>, f: &mut dyn FnMut(&[usize])) {
            if k == 1 {
                f(p);
                return;
            }
            for i in 0..k {
                heap(k - 1, p, f);
                let j = if k.is_multiple_of(2) { i } else { 0 };
                p.swap(j, k - 1);
            }
        }
        heap(5, &mut perm, &mut |p| brute = brute.min(total(p)));
        assert!((total(&best) - brute).abs() < 1e-12, "{best:?}");
        let mut sorted = best.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, [0, 1, 2, 3, 4]);
    }

    #[test]
    fn crossing_modes_are_followed_by_shape() {
        // The shapes turn slowly; at the third point the frequencies cross (order swapped).
        let points = [
            rotated(0.0, false),
            rotated(0.05, false),
            rotated(0.1, true),
            rotated(0.15, true),
        ];
        let refs: Vec<Option<&ModeShapes>> = points.iter().map(Some).collect();
        let steps = follow(&refs);
        let tracks: Vec<Vec<usize>> = steps.iter().map(|s| s.clone().unwrap().0).collect();
        assert_eq!(tracks, [vec![0, 1], vec![0, 1], vec![1, 0], vec![1, 0]]);
        assert!(
            steps
                .iter()
                .all(|s| !s.as_ref().unwrap().1.iter().any(|&a| a))
        );
        // The MAC of a small turn is cos²: 0.05 rad gives 0.9975.
        let t = track(&points[0], &points[1]).unwrap();
        assert!((t.mac[0] - 0.05f64.cos().powi(2)).abs() < 1e-12);
    }

    #[test]
    fn a_large_turn_between_points_is_ambiguous() {
        // 45°: each new shape resembles both old ones equally (MAC 0.5 each).
        let t = track(
            &rotated(0.0, false),
            &rotated(std::f64::consts::FRAC_PI_4, false),
        )
        .unwrap();
        assert!(t.is_ambiguous(), "{t:?}");
        // 30°: MAC cos² 30° = 0.75 < 0.8.
        let t = track(
            &rotated(0.0, false),
            &rotated(std::f64::consts::FRAC_PI_6, false),
        )
        .unwrap();
        assert!(t.ambiguous.iter().all(|&a| a), "{t:?}");
        assert!(
            !track(&rotated(0.0, false), &rotated(0.2, false))
                .unwrap()
                .is_ambiguous()
        );
    }

    #[test]
    fn the_mass_weighting_makes_mass_normalised_modes_orthogonal() {
        // K = diag(1, 4), M = [[2, 1], [1, 2]]: the generalised eigenvectors are M-orthogonal
        // but not orthogonal; their weighted MAC is 0, their plain one is not.
        let k = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, 4.0]));
        let m = DMatrix::from_row_slice(2, 2, &[2.0, 1.0, 1.0, 2.0]);
        let modes = crate::modes::Modes::try_new(&k, &m).unwrap();
        let phi = modes.shapes().clone();
        let weighted = mac_matrix(&phi, &phi, &m);
        assert!(weighted[(0, 1)].abs() < 1e-12 && (weighted[(0, 0)] - 1.0).abs() < 1e-12);
        let plain = mac_matrix(&phi, &phi, &DMatrix::identity(2, 2));
        assert!(plain[(0, 1)] > 1e-3, "{plain}");
    }

    #[test]
    fn the_torsion_mode_is_followed_through_two_crossings() {
        // The paper's case with I_zz swept down from 11.25 to 2.25 kg m²: the torsion about z
        // is uncoupled (f = √(K_rzrz / I_zz) / 2π, closed form) and rises from 193 Hz, the
        // third mode, through the 351.7 Hz mode and the 399.7 Hz pair to 432 Hz, the sixth.
        use crate::input::file::ModelFile;
        use crate::sweep::{self, Axis};
        let file = ModelFile::from_toml_str(crate::input::ATHENA_TOML).unwrap();
        let axis = Axis::parse("platform.inertia[2][2]=11.25:2.25:61").unwrap();
        let points = sweep::run(&file, std::slice::from_ref(&axis)).unwrap();
        let shapes: Vec<Option<&ModeShapes>> = points
            .iter()
            .map(|p| p.result.as_ref().ok().and_then(|r| r.mode_shapes.as_ref()))
            .collect();
        let steps = follow(&shapes);
        let mut sorted_misses = 0;
        for ((p, step), izz) in points.iter().zip(&steps).zip(axis.values()) {
            let r = p.result.as_ref().unwrap();
            let closed = (r.stiffness_diagonal[5] / izz).sqrt() / std::f64::consts::TAU;
            let (tracks, flags) = step.as_ref().unwrap();
            let tracked = r.frequencies_hz[tracks[2]];
            assert!(
                (tracked / closed - 1.0).abs() < 1e-9,
                "{izz}: {tracked} vs {closed}"
            );
            assert!(!flags[2], "{izz}: the torsion's step is ambiguous");
            if (r.frequencies_hz[2] / closed - 1.0).abs() > 1e-6 {
                sorted_misses += 1;
            }
        }
        // Sorted order loses it past the first crossing, below I_zz = 11.25 (193.0 / 351.7)²
        // = 3.39 kg m²: the last 8 of the 61 points (I_zz = 3.30 .. 2.25).
        assert_eq!(sorted_misses, 8);
    }
}
