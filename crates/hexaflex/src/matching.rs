//! Matching the oscillations identified in a simulated signal to the analytic terms they should
//! reproduce: the one term matcher of the verification ([`crate::verification`]) and the
//! validation ([`crate::validation`]).
//!
//! # What is checked: the noise floor of the case
//!
//! A term is checked when its size `√(A² + B²)` reaches the case's **floor**: a fraction of the
//! largest oscillation of the whole case (every output of one impulse, sizes weighted by
//! [`dof_weights`] so that rotations and translations compare), never of the output it belongs
//! to, so that an output that should stay still (a term of 1e-16 m next to micrometres
//! elsewhere) does not have its round-off checked. [`case_floor`] also lifts the floor to the
//! analytic model's own round-off, [`ANALYTIC_ROUNDOFF`] `· κ` of the case's largest term, `κ`
//! the spread `λ_max / λ_min` of the flexible eigenvalues. Terms below the floor are kept as
//! targets (so that the identifier's find of them is not called unexpected), listed, counted
//! ([`OutputMatch::below_floor`]) and not checked.
//!
//! # Near-degenerate frequencies: clusters
//!
//! Two terms of one output closer than [`RESOLUTION_FACTOR`]` / T` (`T` the record length)
//! cannot be told apart by the record: their individual amplitudes depend on how round-off
//! splits a repeated frequency, while their sum is physical. Such terms form a **cluster**, and
//! the check compares what the record can identify: the analytic signal of the output, sampled
//! at the record's own times, is identified by the same identifier with the same options (a
//! reference identification, [`analytic_signal`]), and each reference component that falls in
//! the cluster becomes one target ([`TermKind::Cluster`]) compared with the simulated signal's
//! component by its complex amplitude `a + ib` (sine and cosine coefficients), frequency and
//! decay rate. Identification bias on an unresolved pair is the same for both signals, so what
//! remains is the simulation's error. A reference component nearest to a cluster, within three
//! cluster widths `3 · RESOLUTION_FACTOR / T` of its span, is one of its targets: an unresolved
//! beat is fitted with sidebands as far out, in both signals alike. [`required_record_s`] gives the record length that would
//! resolve every checked pair instead (the caller caps it and says so).
//!
//! # Matching
//!
//! Targets are matched from the largest down, each to the unused identified component of nearest
//! frequency within [`MATCH_WINDOW`]; components left over are unexpected. The largest target of
//! an output is its primary term.

use crate::identify::Component;

/// An identified component matches a target when their frequencies differ by less than this
/// fraction (1%: far above any integrator error verified here, far below the separation of
/// distinct modes, which are in any case [`RESOLUTION_FACTOR`] record resolutions apart).
pub const MATCH_WINDOW: f64 = 0.01;

/// Terms closer than this many record resolutions `1/T` form a cluster. 3: the identifier seeds
/// components at least one resolution apart, and the least-squares fit of two components
/// becomes ill-conditioned (error amplification above 1e2) below about two.
pub const RESOLUTION_FACTOR: f64 = 3.0;

/// The record length asked for a pair is this margin over [`RESOLUTION_FACTOR`]` / Δf`, so
/// that the pair is clearly resolved and not at the edge of the cluster criterion.
pub const RESOLVE_MARGIN: f64 = 1.25;

/// The relative round-off of an analytic term, per unit of the eigenvalue spread: `1e3 ε`
/// (modes by a symmetric eigensolver lose about `n ε κ` relative).
pub const ANALYTIC_ROUNDOFF: f64 = 1e3 * f64::EPSILON;

/// Terms below this fraction of the floor take no part in clusters or matching (round-off of
/// terms that are zero by symmetry).
pub const NEGLIGIBLE_FRACTION: f64 = 1e-3;

/// One expected oscillation (or drift) of one output:
/// `e^{-σt} (A sin(2π f t) + B cos(2π f t))`, or the drift `A t` when `f = 0`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ExpectedTerm {
    /// Frequency (Hz), damped when the system is; 0 for a drift.
    pub frequency_hz: f64,
    /// Signed amplitude `A` of `sin(ωt)` (m, rad), or the drift rate (m/s, rad/s).
    pub amplitude: f64,
    /// Amplitude `B` of `cos(ωt)` (m, rad): non-zero only with non-classical damping, or for a
    /// cluster's combined component.
    pub cos_amplitude: f64,
    /// Decay rate `σ` (1/s) of `e^{-σt}`; 0 when undamped.
    pub decay_rate_per_s: f64,
}

impl ExpectedTerm {
    /// The size of the oscillation, `√(A² + B²)` (m, rad; `|A|` for a drift).
    pub fn magnitude(&self) -> f64 {
        self.amplitude.hypot(self.cos_amplitude)
    }

    /// Its value at `t` (s).
    pub fn value(&self, t_s: f64) -> f64 {
        if self.frequency_hz == 0.0 {
            return self.amplitude * t_s;
        }
        let (s, c) = (std::f64::consts::TAU * self.frequency_hz * t_s).sin_cos();
        let e = if self.decay_rate_per_s == 0.0 {
            1.0
        } else {
            (-self.decay_rate_per_s * t_s).exp()
        };
        e * (self.amplitude * s + self.cos_amplitude * c)
    }

    /// The term an identified component stands for (its sine and cosine coefficients).
    pub fn of_component(c: &Component) -> Self {
        Self {
            frequency_hz: c.frequency_hz,
            amplitude: c.sine_coefficient(),
            cos_amplitude: c.cosine_coefficient(),
            decay_rate_per_s: c.decay_rate_per_s,
        }
    }
}

/// An identified component against the term it was matched to: the numbers the verification
/// and the validation check.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Comparison {
    /// `|f_id - f| / f`.
    pub frequency_rel_error: f64,
    /// The identified amplitude of `sin(ωt)`: the sine coefficient when `complex`, else the
    /// signed amplitude ([`Component::signed_amplitude`]).
    pub amplitude: f64,
    /// The identified cosine coefficient, when `complex`.
    pub cos_amplitude: Option<f64>,
    /// `complex`: `|(A_id - A, B_id - B)| / |(A, B)|` (the complex amplitude's error); else
    /// `|A_id - A| / |A|`.
    pub amplitude_rel_error: f64,
}

impl Comparison {
    /// `c` against `expected`; `complex` for a damped model's terms and for clusters, whose
    /// phase is part of the amplitude.
    pub fn new(expected: &ExpectedTerm, c: &Component, complex: bool) -> Self {
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        let frequency_rel_error = rel(c.frequency_hz, expected.frequency_hz);
        if complex {
            Self {
                frequency_rel_error,
                amplitude: c.sine_coefficient(),
                cos_amplitude: Some(c.cosine_coefficient()),
                amplitude_rel_error: (c.sine_coefficient() - expected.amplitude)
                    .hypot(c.cosine_coefficient() - expected.cos_amplitude)
                    / expected.magnitude(),
            }
        } else {
            Self {
                frequency_rel_error,
                amplitude: c.signed_amplitude(),
                cos_amplitude: None,
                amplitude_rel_error: rel(c.signed_amplitude(), expected.amplitude),
            }
        }
    }
}

/// The role of a target in its output.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum TermKind {
    /// The largest oscillation of the output.
    Primary,
    /// Any other oscillation.
    Secondary,
    /// The combined response of near-degenerate terms, as a reference identification of the
    /// analytic signal finds it (module doc).
    Cluster,
    /// A rigid-body drift (free base).
    Drift,
}

/// One target and what was found for it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MatchedTerm {
    /// Its role. A cluster target is never primary: it keeps [`TermKind::Cluster`].
    pub kind: TermKind,
    /// The analytic term (for a cluster, the reference component).
    pub expected: ExpectedTerm,
    /// The matched component (`None` for a drift or when nothing matched).
    pub identified: Option<Component>,
    /// Whether its size reaches the floor (drifts always are checked).
    pub checked: bool,
    /// The analytic terms it stands for (1, or a cluster's count).
    pub members: usize,
    /// Whether it is the output's largest target.
    pub largest: bool,
}

/// The targets of one output against its identified components.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputMatch {
    /// Every target, by ascending frequency (drifts first).
    pub terms: Vec<MatchedTerm>,
    /// Identified components that match no target.
    pub unexpected: Vec<Component>,
    /// Oscillation targets below the floor (listed, not checked).
    pub below_floor: usize,
    /// Clusters of near-degenerate terms in this output.
    pub clusters: usize,
}

/// Each DOF's weight for comparing sizes across outputs of different units: `√(M_ii / M_00)`,
/// so that `w_i |A_i|` has the unit of a platform translation (m) for every DOF: 1 for a
/// translation, the radius of gyration (m) for a rotation, likewise for a modal coordinate. It
/// keeps the case's floor from depending on whether the largest term is a translation or a
/// rotation (module doc).
pub fn dof_weights(mass: &nalgebra::DMatrix<f64>) -> Vec<f64> {
    let m0 = mass[(0, 0)];
    (0..mass.nrows())
        .map(|i| {
            let w = (mass[(i, i)] / m0).sqrt();
            if w.is_finite() && w > 0.0 { w } else { 1.0 }
        })
        .collect()
}

/// The largest weighted oscillation `w_i √(A² + B²)` (not drift) of a whole case (m).
pub fn case_largest(outputs: &[Vec<ExpectedTerm>], weights: &[f64]) -> f64 {
    outputs
        .iter()
        .zip(weights)
        .flat_map(|(terms, w)| terms.iter().map(move |t| (t, w)))
        .filter(|(t, _)| t.frequency_hz > 0.0)
        .fold(0.0_f64, |a, (t, w)| a.max(w * t.magnitude()))
}

/// The case's weighted floor (module doc, m): `max(ratio, ANALYTIC_ROUNDOFF κ)` times the
/// case's largest weighted oscillation; `spread` is `κ = λ_max / λ_min` of the flexible
/// eigenvalues (1 if unknown). Output `i`'s floor in its own unit is this over `weights[i]`.
pub fn case_floor(outputs: &[Vec<ExpectedTerm>], weights: &[f64], ratio: f64, spread: f64) -> f64 {
    let spread = if spread.is_finite() && spread >= 1.0 {
        spread
    } else {
        1.0
    };
    ratio.max(ANALYTIC_ROUNDOFF * spread) * case_largest(outputs, weights)
}

/// The floor of each output in its own unit (the weighted floor over its weight).
pub fn output_floors(floor: f64, weights: &[f64]) -> Vec<f64> {
    weights.iter().map(|w| floor / w).collect()
}

/// The eigenvalue spread `λ_max / λ_min` of the positive frequencies given (Hz).
pub fn spread(frequencies_hz: &[f64]) -> f64 {
    let (lo, hi) = frequencies_hz
        .iter()
        .filter(|f| **f > 0.0)
        .fold((f64::INFINITY, 0.0_f64), |(a, b), &f| (a.min(f), b.max(f)));
    if hi > 0.0 { (hi / lo).powi(2) } else { 1.0 }
}

/// The sum of the terms at each of `times_s`: the analytic signal the record should show.
pub fn analytic_signal(terms: &[ExpectedTerm], times_s: &[f64]) -> Vec<f64> {
    times_s
        .iter()
        .map(|&t| terms.iter().map(|e| e.value(t)).sum())
        .collect()
}

/// Indices of the oscillation terms that take part (at least [`NEGLIGIBLE_FRACTION`] of the
/// floor), grouped into clusters of near-degenerate frequencies (module doc), by frequency.
pub fn clusters(terms: &[ExpectedTerm], floor: f64, record_s: f64) -> Vec<Vec<usize>> {
    let mut idx: Vec<usize> = (0..terms.len())
        .filter(|&i| {
            terms[i].frequency_hz > 0.0 && terms[i].magnitude() >= NEGLIGIBLE_FRACTION * floor
        })
        .collect();
    idx.sort_by(|&a, &b| terms[a].frequency_hz.total_cmp(&terms[b].frequency_hz));
    let gap = RESOLUTION_FACTOR / record_s;
    let mut out: Vec<Vec<usize>> = Vec::new();
    for i in idx {
        match out.last_mut() {
            Some(c)
                if terms[i].frequency_hz - terms[*c.last().unwrap_or(&i)].frequency_hz < gap =>
            {
                c.push(i)
            }
            _ => out.push(vec![i]),
        }
    }
    out
}

/// The record length (s) that resolves two frequencies `df` apart (Hz):
/// [`RESOLVE_MARGIN`]` · `[`RESOLUTION_FACTOR`]` / df`.
pub fn resolving_record_s(df: f64) -> f64 {
    RESOLVE_MARGIN * RESOLUTION_FACTOR / df
}

/// The record length (s) that resolves every pair of adjacent checked terms of the outputs
/// (both at least their output's floor, `floors[i]`): [`RESOLVE_MARGIN`]` · `[`RESOLUTION_FACTOR`]`
/// / Δf` for the closest pair, with the pair `(f₁, f₂)`; `None` when no output has two distinct
/// checked frequencies.
pub fn required_record_s(outputs: &[Vec<ExpectedTerm>], floors: &[f64]) -> Option<(f64, f64, f64)> {
    let mut best: Option<(f64, f64, f64)> = None;
    for (terms, &floor) in outputs.iter().zip(floors) {
        let mut f: Vec<f64> = terms
            .iter()
            .filter(|t| t.frequency_hz > 0.0 && t.magnitude() >= floor)
            .map(|t| t.frequency_hz)
            .collect();
        f.sort_by(f64::total_cmp);
        for w in f.windows(2) {
            let df = w[1] - w[0];
            if df > 0.0 {
                let t = resolving_record_s(df);
                if best.is_none_or(|b| t > b.0) {
                    best = Some((t, w[0], w[1]));
                }
            }
        }
    }
    best
}

/// Matches the identified components of one output to its targets (module doc).
/// `reference` identifies the output's analytic signal; it is called only when the output has
/// a cluster, at most once.
pub fn match_output<E>(
    terms: &[ExpectedTerm],
    identified: &[Component],
    floor: f64,
    record_s: f64,
    reference: impl FnOnce() -> Result<Vec<Component>, E>,
) -> Result<OutputMatch, E> {
    let groups = clusters(terms, floor, record_s);
    let mut targets: Vec<(TermKind, ExpectedTerm, usize)> = terms
        .iter()
        .filter(|t| t.frequency_hz == 0.0)
        .map(|t| (TermKind::Drift, *t, 1))
        .collect();
    let multi: Vec<&Vec<usize>> = groups.iter().filter(|g| g.len() > 1).collect();
    if !multi.is_empty() {
        let reference = reference()?;
        let span = |g: &Vec<usize>| {
            let f: Vec<f64> = g.iter().map(|&i| terms[i].frequency_hz).collect();
            (f[0], f[f.len() - 1])
        };
        let distance = |f: f64, (lo, hi): (f64, f64)| {
            if f < lo {
                lo - f
            } else if f > hi {
                f - hi
            } else {
                0.0
            }
        };
        for c in &reference {
            let nearest = groups
                .iter()
                .map(|g| (g, distance(c.frequency_hz, span(g))))
                .min_by(|a, b| a.1.total_cmp(&b.1));
            if let Some((g, d)) = nearest
                && g.len() > 1
                && d <= 3.0 * RESOLUTION_FACTOR / record_s + MATCH_WINDOW * span(g).1
            {
                targets.push((TermKind::Cluster, ExpectedTerm::of_component(c), g.len()));
            }
        }
    }
    for g in groups.iter().filter(|g| g.len() == 1) {
        targets.push((TermKind::Secondary, terms[g[0]], 1));
    }
    targets.sort_by(|a, b| {
        (a.1.frequency_hz, a.0 != TermKind::Drift)
            .partial_cmp(&(b.1.frequency_hz, b.0 != TermKind::Drift))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let largest = targets
        .iter()
        .filter(|t| t.0 != TermKind::Drift)
        .fold(0.0_f64, |a, t| a.max(t.1.magnitude()));
    let mut order: Vec<usize> = (0..targets.len()).collect();
    order.sort_by(|&a, &b| {
        targets[b]
            .1
            .magnitude()
            .total_cmp(&targets[a].1.magnitude())
    });
    let mut used = vec![false; identified.len()];
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    let mut found: Vec<Option<Component>> = vec![None; targets.len()];
    for &i in &order {
        let (kind, e, _) = targets[i];
        if kind == TermKind::Drift {
            continue;
        }
        let best = identified
            .iter()
            .enumerate()
            .filter(|(j, c)| !used[*j] && rel(c.frequency_hz, e.frequency_hz) <= MATCH_WINDOW)
            .min_by(|a, b| {
                rel(a.1.frequency_hz, e.frequency_hz)
                    .total_cmp(&rel(b.1.frequency_hz, e.frequency_hz))
            })
            .map(|(j, c)| (j, *c));
        if let Some((j, c)) = best {
            used[j] = true;
            found[i] = Some(c);
        }
    }
    let mut below_floor = 0;
    let terms: Vec<MatchedTerm> = targets
        .iter()
        .zip(found)
        .map(|(&(kind, expected, members), identified)| {
            let is_largest = kind != TermKind::Drift && expected.magnitude() == largest;
            let checked = kind == TermKind::Drift || expected.magnitude() >= floor;
            if !checked {
                below_floor += 1;
            }
            MatchedTerm {
                kind: match kind {
                    TermKind::Secondary if is_largest => TermKind::Primary,
                    k => k,
                },
                expected,
                identified,
                checked,
                members,
                largest: is_largest,
            }
        })
        .collect();
    let unexpected = identified
        .iter()
        .zip(&used)
        .filter(|(_, u)| !**u)
        .map(|(c, _)| *c)
        .collect();
    Ok(OutputMatch {
        terms,
        unexpected,
        below_floor,
        clusters: multi.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn term(f: f64, a: f64) -> ExpectedTerm {
        ExpectedTerm {
            frequency_hz: f,
            amplitude: a,
            cos_amplitude: 0.0,
            decay_rate_per_s: 0.0,
        }
    }

    #[test]
    fn the_floor_is_the_case_s_not_the_output_s() {
        let outputs = vec![vec![term(100.0, 1e-6)], vec![term(100.0, 1e-16)]];
        let floor = case_floor(&outputs, &[1.0, 1.0], 1e-4, 1.0);
        assert!((floor - 1e-10).abs() < 1e-24);
        // The still output's term is below it, whatever its own scale.
        assert!(outputs[1][0].magnitude() < floor);
    }

    #[test]
    fn close_terms_cluster_and_the_record_that_resolves_them_is_given() {
        let terms = vec![term(205.0, 1e-6), term(205.013, -1e-6), term(300.0, 1e-7)];
        let g = clusters(&terms, 1e-10, 1.0);
        assert_eq!(g, vec![vec![0, 1], vec![2]]);
        let (t, f1, f2) = required_record_s(&[terms], &[1e-10]).unwrap();
        assert_eq!((f1, f2), (205.0, 205.013));
        assert!((t - RESOLVE_MARGIN * RESOLUTION_FACTOR / 0.013).abs() < 1e-6 * t);
        // With that record the pair is resolved.
        let g = clusters(&[term(205.0, 1.0), term(205.013, 1.0)], 1e-10, t);
        assert_eq!(g.len(), 2);
    }
}
