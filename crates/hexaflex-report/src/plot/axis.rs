//! Axes with ticks a person would choose, and their labels.
//!
//! plotters chooses tick positions itself and prints them with `{:?}` ("200.0"); so every
//! figure builds its charts on [`Axis`], a coordinate type (plotters' `Ranged`) whose bold key
//! points are the ticks chosen here, and prints them with [`Axis::label`].
//!
//! # Ticks
//!
//! * Linear axes: the smallest step of `{1, 2, 2.5, 5} × 10^k` that gives at most the
//!   requested number of ticks (Heckbert, "Nice numbers for graph labels", *Graphics Gems*,
//!   1990), ticks at the step's multiples inside the range.
//! * Phase axes ([`Axis::phase_deg`]): multiples of 90° (45° on spans of 180° or less).
//! * Logarithmic axes ([`Axis::log`]): every decade, and 2 and 5 times each decade while the
//!   range spans at most three decades.
//!
//! # Labels
//!
//! The shortest decimal that the step resolves, trailing zeros dropped ("0", "0.25", "200",
//! never "200.0"), a real minus sign (U+2212), and engineering notation where plain digits read
//! worse: axes whose largest tick reaches 10 000 use the SI multipliers k, M, G ("10k", "1.5M";
//! log decades read 10, 100, 1k, 10k), axes whose largest tick is below 0.01 use a mantissa and
//! a power of ten in steps of three ("2.5×10⁻³").

use std::ops::Range;

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};

/// An axis: its range, whether it is logarithmic, and its ticks.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    lo: f64,
    hi: f64,
    log: bool,
    ticks: Vec<f64>,
    /// The spacing the labels must resolve (linear axes: the tick step).
    step: f64,
    /// The largest tick's magnitude, which picks the notation.
    magnitude: f64,
}

/// Ticks asked for on an axis by default: about one per 90 px of a 900 px axis.
pub const DEFAULT_TICKS: usize = 8;

/// The smallest "nice" step (`{1, 2, 2.5, 5} × 10^k`) that cuts `span` into at most
/// `max_ticks` intervals.
pub fn nice_step(span: f64, max_ticks: usize) -> f64 {
    let raw = span.abs() / max_ticks.max(1) as f64;
    if !(raw.is_finite() && raw > 0.0) {
        return 1.0;
    }
    let magnitude = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * magnitude)
        .find(|s| *s >= raw * (1.0 - 1e-12))
        .unwrap_or(10.0 * magnitude)
}

/// The multiples of `step` in `[lo, hi]` (within a part in 10⁹ of the step at the ends).
fn multiples(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    if last < first || last - first > 10_000 {
        return Vec::new();
    }
    (first..=last).map(|k| k as f64 * step).collect()
}

impl Axis {
    fn with_ticks(lo: f64, hi: f64, log: bool, ticks: Vec<f64>, step: f64) -> Self {
        let magnitude = ticks.iter().fold(0.0, |m: f64, t| m.max(t.abs()));
        Self {
            lo,
            hi,
            log,
            ticks,
            step,
            magnitude,
        }
    }

    /// A linear axis over `[lo, hi]` with at most about `max_ticks` nice ticks.
    pub fn linear(lo: f64, hi: f64, max_ticks: usize) -> Self {
        let step = nice_step(hi - lo, max_ticks);
        Self::stepped(lo, hi, step)
    }

    /// A linear axis over `[lo, hi]` with ticks at the multiples of `step`.
    pub fn stepped(lo: f64, hi: f64, step: f64) -> Self {
        let ticks = multiples(lo.min(hi), lo.max(hi), step);
        Self::with_ticks(lo, hi, false, ticks, step)
    }

    /// A phase axis (degrees) over `[lo, hi]`: ticks at multiples of 90°, or of 45° when the
    /// span is 180° or less.
    pub fn phase_deg(lo: f64, hi: f64) -> Self {
        let step = if (hi - lo).abs() <= 180.0 { 45.0 } else { 90.0 };
        Self::stepped(lo, hi, step)
    }

    /// A logarithmic axis over `[lo, hi]` (both positive): ticks at every decade, and at 2
    /// and 5 times each decade while the range spans at most three decades.
    pub fn log(lo: f64, hi: f64) -> Self {
        let (a, b) = (lo.min(hi), lo.max(hi));
        let decades = (b / a).log10();
        let mantissas: &[f64] = if decades <= 3.0 {
            &[1.0, 2.0, 5.0]
        } else {
            &[1.0]
        };
        let mut ticks = Vec::new();
        let (k0, k1) = (a.log10().floor() as i32, b.log10().ceil() as i32);
        for k in k0..=k1 {
            for m in mantissas {
                let t = m * 10f64.powi(k);
                if t >= a * (1.0 - 1e-9) && t <= b * (1.0 + 1e-9) {
                    ticks.push(t);
                }
            }
        }
        let step = ticks.first().copied().unwrap_or(a);
        Self::with_ticks(lo, hi, true, ticks, step)
    }

    /// Where `v` falls along the axis: 0 at `lo`, 1 at `hi` (linear in `ln v` on a log axis).
    pub fn fraction(&self, v: f64) -> f64 {
        if self.log {
            (v.ln() - self.lo.ln()) / (self.hi.ln() - self.lo.ln())
        } else {
            (v - self.lo) / (self.hi - self.lo)
        }
    }

    /// The label of the tick at `v` (see the module doc).
    pub fn label(&self, v: f64) -> String {
        if self.log {
            // Each log tick is resolved by its own decade; 1000 and up take a multiplier.
            let decade = 10f64.powf(v.abs().log10().floor());
            return written(v, decade, v.abs(), 1e3);
        }
        number(v, self.step, self.magnitude)
    }
}

/// SI multipliers for large numbers.
const MULTIPLIERS: [(f64, &str); 3] = [(1e9, "G"), (1e6, "M"), (1e3, "k")];

/// `v` written to the resolution `step`, in the notation the axis's `magnitude` calls for.
pub fn number(v: f64, step: f64, magnitude: f64) -> String {
    written(v, step, magnitude, 1e4)
}

/// [`number`], with SI multipliers from `large_from` up (1e4 on linear axes, 1e3 for log
/// decades).
fn written(v: f64, step: f64, magnitude: f64, large_from: f64) -> String {
    if !v.is_finite() {
        return String::new();
    }
    if v.abs() <= 1e-9 * step.abs() {
        return "0".to_string();
    }
    let (scale, suffix) = if magnitude >= large_from {
        MULTIPLIERS
            .iter()
            .find(|(f, _)| magnitude >= *f)
            .map_or((1.0, String::new()), |&(f, s)| (f, s.to_string()))
    } else if magnitude > 0.0 && magnitude < 1e-2 {
        let e = 3 * ((magnitude.log10() / 3.0).floor() as i32);
        (10f64.powi(e), format!("×10{}", superscript(e)))
    } else {
        (1.0, String::new())
    };
    let resolution = step.abs() / scale;
    // The fewest decimals that write the step exactly (0.25: two, 50: none).
    let decimals = (0..12)
        .find(|&d| {
            let x = resolution * 10f64.powi(d);
            (x - x.round()).abs() <= 1e-6 * x.max(1.0)
        })
        .unwrap_or(12) as usize;
    let mut s = format!("{:.*}", decimals, v / scale);
    if s.contains('.') {
        s = s.trim_end_matches('0').trim_end_matches('.').to_string();
    }
    if s == "-0" {
        s = "0".to_string();
    }
    format!("{}{suffix}", s.replace('-', "−"))
}

/// An integer in Unicode superscript digits (with a superscript minus).
fn superscript(e: i32) -> String {
    e.to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            _ => '⁹',
        })
        .collect()
}

impl Ranged for Axis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        let t = self.fraction(*value);
        let length = f64::from(limit.1 - limit.0);
        // plotters' own rounding (RangedCoordf64::map), so meshes and data agree.
        if !t.is_finite() {
            return if t > 0.0 { limit.1 } else { limit.0 };
        }
        if length >= 0.0 {
            limit.0 + (length * t + 1e-3).floor() as i32
        } else {
            limit.0 + (length * t - 1e-3).ceil() as i32
        }
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        // Only bold points (the ticks): no light grid lines.
        if hint.weight().allow_light_points() {
            return Vec::new();
        }
        self.ticks.clone()
    }

    fn range(&self) -> Range<f64> {
        self.lo..self.hi
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn labels(a: &Axis) -> Vec<String> {
        a.ticks.iter().map(|&t| a.label(t)).collect()
    }

    #[test]
    fn ticks_are_nice_numbers_without_trailing_zeros() {
        assert_eq!(
            labels(&Axis::linear(0.0, 1000.0, 5)),
            ["0", "200", "400", "600", "800", "1000"]
        );
        assert_eq!(
            labels(&Axis::linear(-0.5, 0.5, 4)),
            ["−0.5", "−0.25", "0", "0.25", "0.5"]
        );
        assert_eq!(
            labels(&Axis::linear(118.2, 121.9, 8)),
            ["118.5", "119", "119.5", "120", "120.5", "121", "121.5"]
        );
    }

    #[test]
    fn large_and_small_numbers_use_engineering_notation() {
        assert_eq!(
            labels(&Axis::linear(0.0, 20_000.0, 4)),
            ["0", "5k", "10k", "15k", "20k"]
        );
        assert_eq!(
            labels(&Axis::linear(0.0, 0.003, 3)),
            ["0", "1×10⁻³", "2×10⁻³", "3×10⁻³"]
        );
        assert_eq!(number(1.5e6, 1e5, 2e6), "1.5M");
    }

    #[test]
    fn phase_ticks_step_by_45_or_90_degrees() {
        assert_eq!(
            labels(&Axis::phase_deg(-190.0, 190.0)),
            ["−180", "−90", "0", "90", "180"]
        );
        assert_eq!(
            labels(&Axis::phase_deg(-180.0, 0.0)),
            ["−180", "−135", "−90", "−45", "0"]
        );
    }

    #[test]
    fn log_decades_read_as_a_person_writes_them() {
        assert_eq!(
            labels(&Axis::log(10.0, 1000.0)),
            ["10", "20", "50", "100", "200", "500", "1k"]
        );
        assert_eq!(
            labels(&Axis::log(1.0, 1e5)),
            ["1", "10", "100", "1k", "10k", "100k"]
        );
        assert_eq!(labels(&Axis::log(0.1, 1.0)), ["0.1", "0.2", "0.5", "1"]);
    }

    #[test]
    fn the_map_agrees_with_plotters_own() {
        use plotters::coord::types::RangedCoordf64;
        let ours = Axis::linear(-3.0, 7.0, 5);
        let theirs = RangedCoordf64::from(-3.0..7.0);
        for v in [-3.0, -1.234, 0.0, 2.5, 6.999, 7.0] {
            assert_eq!(ours.map(&v, (80, 900)), theirs.map(&v, (80, 900)), "{v}");
            assert_eq!(ours.map(&v, (700, 30)), theirs.map(&v, (700, 30)), "{v}");
        }
    }
}
