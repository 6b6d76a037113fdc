//! Statistics of the sampled frequencies, reproducible bit for bit.
//!
//! # Moments
//!
//! Mean and variance by Welford's update within a block of samples, blocks merged by Chan,
//! Golub and LeVeque's formula (*Am. Stat.* 37, 1983):
//!
//! ```text
//! n = n_a + n_b,  δ = x̄_b - x̄_a,  x̄ = x̄_a + δ n_b / n,  M₂ = M₂a + M₂b + δ² n_a n_b / n
//! ```
//!
//! The caller merges blocks of a fixed size in index order, so the result does not depend on
//! how many threads computed the blocks. The standard deviation is the sample one,
//! `sqrt(M₂ / (n - 1))` (0 for a single sample).
//!
//! # Percentiles
//!
//! Exact, with linear interpolation between order statistics (numpy's default, Hyndman and
//! Fan's definition 7): the `p`-th percentile of `n` values is
//! `x₍ₖ₎ + f (x₍ₖ₊₁₎ - x₍ₖ₎)`, `k + f = (n - 1) p / 100`. The order statistics are found
//! without sorting everything: one pass counts the values into [`BUCKETS`] equal buckets
//! between the minimum and the maximum, a second collects the (few) values of the buckets that
//! hold the wanted ranks, which are then sorted ([`RankSearch`]).
//!
//! # Histograms
//!
//! [`Histogram`]: Scott's bins from the moments, so that it is counted in the percentile
//! search's first pass.

/// Buckets of the percentile search: enough that a bucket holds a few thousand of 1e7 values.
pub const BUCKETS: usize = 4096;

/// Running moments and extremes of one quantity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Moments {
    /// Number of values.
    pub count: u64,
    /// Mean.
    pub mean: f64,
    /// Sum of squared deviations from the mean.
    pub m2: f64,
    /// Smallest value (`+∞` when empty).
    pub min: f64,
    /// Largest value (`-∞` when empty).
    pub max: f64,
}

impl Default for Moments {
    fn default() -> Self {
        Self {
            count: 0,
            mean: 0.0,
            m2: 0.0,
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
        }
    }
}

impl Moments {
    /// Adds one value (Welford).
    pub fn push(&mut self, x: f64) {
        self.count += 1;
        let delta = x - self.mean;
        self.mean += delta / self.count as f64;
        self.m2 += delta * (x - self.mean);
        if x < self.min {
            self.min = x;
        }
        if x > self.max {
            self.max = x;
        }
    }

    /// Merges the moments of values that come after these (Chan et al.).
    pub fn merge(&mut self, other: &Self) {
        if other.count == 0 {
            return;
        }
        if self.count == 0 {
            *self = *other;
            return;
        }
        let n = (self.count + other.count) as f64;
        let (na, nb) = (self.count as f64, other.count as f64);
        let delta = other.mean - self.mean;
        self.mean += delta * nb / n;
        self.m2 += other.m2 + delta * delta * na * nb / n;
        self.count += other.count;
        self.min = self.min.min(other.min);
        self.max = self.max.max(other.max);
    }

    /// The sample standard deviation (0 for fewer than two values).
    pub fn std(&self) -> f64 {
        if self.count < 2 {
            0.0
        } else {
            (self.m2 / (self.count - 1) as f64).sqrt()
        }
    }
}

/// The percentiles `percents` (each in `[0, 100]`) of `values`, exactly (see the module doc).
/// `None` when `values` is empty. `values` must be finite.
pub fn percentiles(values: &[f64], percents: &[f64]) -> Option<Vec<f64>> {
    let (mut min, mut max) = (f64::INFINITY, f64::NEG_INFINITY);
    for &v in values {
        min = min.min(v);
        max = max.max(v);
    }
    percentiles_of(|| values.iter().copied(), values.len(), min, max, percents)
}

/// The percentiles of the `count` values that `values()` yields (each time in the same order),
/// whose extremes are `min` and `max`. `None` when `count` is 0.
pub fn percentiles_of<I: Iterator<Item = f64>>(
    values: impl Fn() -> I,
    count: usize,
    min: f64,
    max: f64,
    percents: &[f64],
) -> Option<Vec<f64>> {
    let mut search = RankSearch::new(count, min, max, percents, BUCKETS)?;
    values().for_each(|v| search.count(v));
    search.locate();
    values().for_each(|v| search.collect(v));
    Some(search.percentiles())
}

/// The search for the order statistics of some percentiles of `count` values in two passes
/// over them (module doc): [`count`](Self::count) every value, [`locate`](Self::locate),
/// [`collect`](Self::collect) every value, then [`percentiles`](Self::percentiles). The values
/// are never held, only the few in the buckets of the wanted ranks: so the passes can be
/// computed again instead of stored (the Monte Carlo beyond its table, see
/// [`super::RunOptions::max_table_samples`]).
#[derive(Debug, Clone)]
pub struct RankSearch {
    min: f64,
    scale: f64,
    /// `(k, f)` of each percentile: `x₍ₖ₎ + f (x₍ₖ₊₁₎ - x₍ₖ₎)`.
    positions: Vec<(usize, f64)>,
    /// The sorted, distinct ranks needed.
    ranks: Vec<usize>,
    counts: Vec<usize>,
    /// The first rank in each bucket.
    start: Vec<usize>,
    /// The bucket of each rank.
    wanted: Vec<usize>,
    needed: Vec<bool>,
    members: Vec<Vec<f64>>,
}

impl RankSearch {
    /// A search over `count` values between `min` and `max` with `buckets` buckets; `None`
    /// when `count` is 0.
    pub fn new(count: usize, min: f64, max: f64, percents: &[f64], buckets: usize) -> Option<Self> {
        let n = count;
        if n == 0 {
            return None;
        }
        let positions: Vec<(usize, f64)> = percents
            .iter()
            .map(|p| {
                let h = (n - 1) as f64 * p / 100.0;
                let k = (h.floor() as usize).min(n - 1);
                (k, h - k as f64)
            })
            .collect();
        let mut ranks: Vec<usize> = positions
            .iter()
            .flat_map(|&(k, _)| [k, (k + 1).min(n - 1)])
            .collect();
        ranks.sort_unstable();
        ranks.dedup();
        // All values equal: one bucket holds them.
        let buckets = if max > min { buckets } else { 1 };
        Some(Self {
            min,
            scale: if max > min {
                buckets as f64 / (max - min)
            } else {
                0.0
            },
            positions,
            ranks,
            counts: vec![0; buckets],
            start: Vec::new(),
            wanted: Vec::new(),
            needed: Vec::new(),
            members: Vec::new(),
        })
    }

    /// Monotone in `x`: subtraction and multiplication by a positive number are.
    #[inline]
    fn bucket(&self, x: f64) -> usize {
        (((x - self.min) * self.scale) as usize).min(self.counts.len() - 1)
    }

    /// The first pass: one value.
    #[inline]
    pub fn count(&mut self, x: f64) {
        let b = self.bucket(x);
        self.counts[b] += 1;
    }

    /// Between the passes: the buckets that hold the wanted ranks.
    pub fn locate(&mut self) {
        let buckets = self.counts.len();
        self.start = vec![0; buckets + 1];
        for b in 0..buckets {
            self.start[b + 1] = self.start[b] + self.counts[b];
        }
        self.wanted = self
            .ranks
            .iter()
            .map(|&r| self.start.partition_point(|&s| s <= r) - 1)
            .collect();
        self.needed = vec![false; buckets];
        for &b in &self.wanted {
            self.needed[b] = true;
        }
        self.members = vec![Vec::new(); buckets];
    }

    /// The second pass: one value (the same values as the first pass, in any order).
    #[inline]
    pub fn collect(&mut self, x: f64) {
        let b = self.bucket(x);
        if self.needed[b] {
            self.members[b].push(x);
        }
    }

    /// The percentiles, in the order asked for.
    pub fn percentiles(mut self) -> Vec<f64> {
        for &b in &self.wanted {
            self.members[b].sort_unstable_by(f64::total_cmp);
        }
        let order: Vec<f64> = self
            .ranks
            .iter()
            .zip(&self.wanted)
            .map(|(&r, &b)| self.members[b][r - self.start[b]])
            .collect();
        let value_at = |r: usize| order[self.ranks.binary_search(&r).unwrap_or(0)];
        let last = *self.ranks.last().unwrap_or(&0);
        self.positions
            .iter()
            .map(|&(k, f)| {
                let lo = value_at(k);
                let hi = value_at((k + 1).min(last));
                if f == 0.0 { lo } else { lo + f * (hi - lo) }
            })
            .collect()
    }
}

/// A histogram of one quantity: equal bins between its minimum and maximum, their number by
/// Scott's rule (bin width `3.49 σ n^(-1/3)`; Scott, *Biometrika* 66, 1979) between 1 and
/// [`MAX_BINS`]. Its bins need only the moments, so it is counted in the same pass as the
/// percentile search, with or without the run's table.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Histogram {
    /// The bin edges (`bins + 1`, ascending).
    pub edges: Vec<f64>,
    /// Values per bin (the last bin closed).
    pub counts: Vec<u64>,
}

/// Most bins of a [`Histogram`]: beyond this a panel of a few hundred pixels shows no more.
pub const MAX_BINS: usize = 60;

impl Histogram {
    /// Empty bins for the values that `moments` describes.
    pub fn for_moments(moments: &Moments) -> Self {
        let (lo, hi) = (moments.min, moments.max);
        if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
            let h = if lo == 0.0 || !lo.is_finite() {
                0.5
            } else {
                1e-6 * lo.abs()
            };
            let lo = if lo.is_finite() { lo } else { 0.0 };
            return Self {
                edges: vec![lo - h, lo + h],
                counts: vec![0],
            };
        }
        let width = 3.49 * moments.std() * (moments.count as f64).powf(-1.0 / 3.0);
        let bins = if width > 0.0 {
            (((hi - lo) / width).ceil() as usize).clamp(1, MAX_BINS)
        } else {
            MAX_BINS
        };
        Self {
            edges: (0..=bins)
                .map(|k| lo + (hi - lo) * k as f64 / bins as f64)
                .collect(),
            counts: vec![0; bins],
        }
    }

    /// Counts one value (values outside the edges are not counted).
    #[inline]
    pub fn push(&mut self, x: f64) {
        let bins = self.counts.len();
        let (lo, hi) = (self.edges[0], self.edges[bins]);
        if x >= lo && x <= hi {
            // `as` truncates, which is the floor of a value that is not negative.
            let k = (((x - lo) / (hi - lo)) * bins as f64) as usize;
            self.counts[k.min(bins - 1)] += 1;
        }
    }
}

/// Sums of one quantity over a block, shifted by a reference value close to the mean (so that
/// `Σd² - (Σd)²/n` loses no precision): a cheaper per-value update than Welford's (no division),
/// turned into [`Moments`] once per block.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShiftedSums {
    /// The shift.
    pub shift: f64,
    /// Number of values.
    pub count: u64,
    /// `Σ (x - shift)`.
    pub sum: f64,
    /// `Σ (x - shift)²`.
    pub sum2: f64,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
}

impl ShiftedSums {
    /// Empty sums about `shift`.
    pub fn new(shift: f64) -> Self {
        Self {
            shift,
            count: 0,
            sum: 0.0,
            sum2: 0.0,
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
        }
    }

    /// Adds one value.
    #[inline]
    pub fn push(&mut self, x: f64) {
        let d = x - self.shift;
        self.count += 1;
        self.sum += d;
        self.sum2 += d * d;
        self.min = if x < self.min { x } else { self.min };
        self.max = if x > self.max { x } else { self.max };
    }

    /// The block's moments.
    pub fn moments(&self) -> Moments {
        if self.count == 0 {
            return Moments::default();
        }
        let n = self.count as f64;
        let mean_d = self.sum / n;
        Moments {
            count: self.count,
            mean: self.shift + mean_d,
            m2: (self.sum2 - self.sum * mean_d).max(0.0),
            min: self.min,
            max: self.max,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// numpy's linear percentile by full sorting.
    fn sorted_percentile(values: &[f64], p: f64) -> f64 {
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        let h = (v.len() - 1) as f64 * p / 100.0;
        let k = h.floor() as usize;
        let f = h - k as f64;
        if k + 1 < v.len() {
            v[k] + f * (v[k + 1] - v[k])
        } else {
            v[k]
        }
    }

    #[test]
    fn percentiles_equal_those_of_the_sorted_values() {
        // A skewed, tied set (squares of a sawtooth) and a tiny one.
        let values: Vec<f64> = (0..10_001)
            .map(|i| (((i * 7919) % 1000) as f64).powi(2))
            .collect();
        let ps = [0.0, 1.0, 5.0, 33.3, 50.0, 95.0, 99.0, 100.0];
        let got = percentiles(&values, &ps).unwrap();
        for (p, g) in ps.iter().zip(&got) {
            assert_eq!(*g, sorted_percentile(&values, *p), "p{p}");
        }
        assert_eq!(percentiles(&[2.0, 1.0], &[50.0]).unwrap(), vec![1.5]);
        assert_eq!(percentiles(&[3.0; 5], &[10.0]).unwrap(), vec![3.0]);
        assert_eq!(percentiles(&[], &[10.0]), None);
    }

    #[test]
    fn shifted_sums_give_the_moments() {
        let values: Vec<f64> = (0..1000)
            .map(|i| 100.0 + ((i * 37) % 101) as f64 / 7.0)
            .collect();
        let mut welford = Moments::default();
        let mut sums = ShiftedSums::new(106.0);
        for &v in &values {
            welford.push(v);
            sums.push(v);
        }
        let m = sums.moments();
        assert_eq!(m.count, welford.count);
        assert!((m.mean - welford.mean).abs() < 1e-12 * m.mean);
        assert!((m.std() - welford.std()).abs() < 1e-10 * m.std());
        assert_eq!((m.min, m.max), (welford.min, welford.max));
    }

    #[test]
    fn merged_moments_equal_those_of_the_whole() {
        let values: Vec<f64> = (0..1000)
            .map(|i| 100.0 + ((i * 37) % 101) as f64 / 7.0)
            .collect();
        let mut whole = Moments::default();
        values.iter().for_each(|&v| whole.push(v));
        let mut merged = Moments::default();
        for chunk in values.chunks(64) {
            let mut m = Moments::default();
            chunk.iter().for_each(|&v| m.push(v));
            merged.merge(&m);
        }
        let n = values.len() as f64;
        let mean = values.iter().sum::<f64>() / n;
        let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
        for m in [whole, merged] {
            assert!((m.mean - mean).abs() < 1e-12 * mean);
            assert!((m.std() - var.sqrt()).abs() < 1e-10 * var.sqrt());
            assert_eq!(m.count, 1000);
        }
        assert_eq!(merged.min, 100.0);
    }
}
