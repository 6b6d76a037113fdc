//! Figures: plotters draws them as SVG, [`svg::finish`] makes them self-contained (embedded
//! font subset, real colours and dash patterns, named series), [`svg::png`] renders them to PNG.
//! Plotting is a concern of the command, not of the library: each figure takes the library's
//! results and draws them.
//!
//! One file per figure kind: [`geometry`] (top and side views, optionally a mode shape),
//! [`modes`] (frequencies and modal effective mass fractions), [`response`] (time responses
//! with residuals), [`bode`] (magnitude and phase with a zoomed panel), [`histogram`] (Monte
//! Carlo samples), [`lines`] (one-parameter sweeps) and [`heatmap`] (two-parameter sweeps and
//! workspace maps).
//!
//! Conventions: SI units on every axis label (scaled to mm, µm, ms where that reads better, the
//! label says so); the DOF order and frames are the library's (`[x, y, z, rx, ry, rz]`, platform
//! frame `{P}`); legends name the model and the method behind each series.

pub mod axis;
pub mod bode;
pub mod fine;
pub mod font;
pub mod geometry;
pub mod heatmap;
pub mod histogram;
pub mod legend;
pub mod lines;
pub mod mode3d;
pub mod modes;
pub mod response;
pub mod style;
pub mod svg;
pub mod sweep;
pub mod workspace;

use std::path::Path;

use anyhow::{Result, bail};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// A finished figure.
#[derive(Debug, Clone)]
pub struct Figure {
    /// A file stem for it (`geometry`, `modes`, ...).
    pub name: String,
    /// Its title (also the SVG `<title>`).
    pub title: String,
    /// The self-contained SVG document.
    pub svg: String,
    /// The labels of its data series, in drawing order.
    pub series: Vec<String>,
}

/// An output format, from a file's extension (or `--format`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Format {
    /// SVG (vector, the figure as drawn).
    Svg,
    /// PNG, rendered from the SVG at [`PNG_PIXEL_RATIO`].
    Png,
    /// PDF (vector, text kept as text), converted from the SVG by svg2pdf at 96 SVG pixels
    /// per inch (the CSS pixel), so a 1200 px figure is a 12.5 inch page, to be scaled.
    Pdf,
    /// HTML: the interactive 3D view of the modes ([`mode3d`]; `plot modes` only).
    Html,
}

/// PNG device pixels per SVG pixel: 2, so a 900 px figure is a 1800 px image, sharp on a
/// high-density screen and in print at 6 inches and 300 dpi.
pub const PNG_PIXEL_RATIO: f32 = 2.0;

/// The file names the formats take, for error messages.
const EXTENSIONS: &str = "a .svg, .png, .pdf or .html file name";

impl Format {
    /// The format named by `path`'s extension (`.svg`, `.png`, `.pdf`, `.html`, any case).
    pub fn of_path(path: &Path) -> Result<Self> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("svg") => Ok(Self::Svg),
            Some("png") => Ok(Self::Png),
            Some("pdf") => Ok(Self::Pdf),
            Some("html" | "htm") => Ok(Self::Html),
            Some(other) => bail!(
                "{}: unknown figure format `.{other}` (use {EXTENSIONS})",
                path.display()
            ),
            None => bail!("{}: no file extension (use {EXTENSIONS})", path.display()),
        }
    }

    /// The format of `path` for a static figure: as [`Format::of_path`], HTML refused.
    pub fn of_figure_path(path: &Path) -> Result<Self> {
        match Self::of_path(path)? {
            Self::Html => bail!(
                "{}: HTML is the interactive 3D view of the modes (`hexaflex plot modes --out FILE.html`); use a .svg, .png or .pdf file name for this figure",
                path.display()
            ),
            f => Ok(f),
        }
    }
}

impl Figure {
    /// The figure's bytes in `format` (HTML is not a figure format: see [`mode3d`]).
    pub fn bytes(&self, format: Format) -> Result<Vec<u8>> {
        match format {
            Format::Svg => Ok(self.svg.clone().into_bytes()),
            Format::Png => svg::png(&self.svg, PNG_PIXEL_RATIO),
            Format::Pdf => svg::pdf(&self.svg),
            Format::Html => {
                bail!("a static figure has no HTML form (`plot modes` has the 3D view)")
            }
        }
    }

    /// Writes the figure to `path` in the format its extension names, atomically (a temporary
    /// file beside it, then a rename), so a failure leaves no partial file.
    pub fn save(&self, path: &Path) -> Result<()> {
        self.save_as(path, Format::of_figure_path(path)?)
    }

    /// Writes the figure to `path` in `format`, atomically.
    pub fn save_as(&self, path: &Path, format: Format) -> Result<()> {
        let bytes = self.bytes(format)?;
        crate::output::write_atomically(path, &bytes)
    }
}

/// The smallest and largest finite value of `values`; `None` when there is none.
pub fn finite_extent(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |e, v| match e {
            None => Some((v, v)),
            Some((lo, hi)) => Some((f64::min(lo, v), f64::max(hi, v))),
        })
}

/// Clears `root` to white and writes a figure's title and, under it, its subtitle, top left.
pub fn heading<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    subtitle: &str,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let top_left = Pos::new(HPos::Left, VPos::Top);
    root.fill(&WHITE)?;
    root.draw(&Text::new(
        title.to_string(),
        (24, 16),
        style::text(style::TITLE_PX, style::INK).pos(top_left),
    ))?;
    root.draw(&Text::new(
        subtitle.to_string(),
        (24, 46),
        style::text(style::NOTE_PX, style::MUTED).pos(top_left),
    ))
}

/// At most about `max_points` points of `points` (sorted by x) that draw the same curve at
/// plotting resolution: the points are split into `max_points / 2` runs, and each run keeps its
/// minimum and maximum in their order (the min-max envelope used by oscilloscopes), so no peak
/// is lost. Fewer points are returned unchanged.
pub fn decimate(points: &[(f64, f64)], max_points: usize) -> Vec<(f64, f64)> {
    let buckets = (max_points / 2).max(1);
    if points.len() <= max_points.max(2) {
        return points.to_vec();
    }
    let per = points.len().div_ceil(buckets);
    let mut out = Vec::with_capacity(2 * buckets + 2);
    for chunk in points.chunks(per) {
        let (mut lo, mut hi) = (0, 0);
        for (i, p) in chunk.iter().enumerate() {
            if p.1 < chunk[lo].1 {
                lo = i;
            }
            if p.1 > chunk[hi].1 {
                hi = i;
            }
        }
        let (a, b) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        out.push(chunk[a]);
        if b != a {
            out.push(chunk[b]);
        }
    }
    if let (Some(first), Some(out_first)) = (points.first(), out.first())
        && first != out_first
    {
        out.insert(0, *first);
    }
    if let (Some(last), Some(out_last)) = (points.last(), out.last())
        && last != out_last
    {
        out.push(*last);
    }
    out
}

/// A plotters error as an anyhow error naming the figure.
pub fn draw_err<E: std::fmt::Debug>(figure: &'static str) -> impl Fn(E) -> anyhow::Error {
    move |e| anyhow::anyhow!("drawing the {figure} figure: {e:?}")
}

/// `[lo, hi]` widened by `fraction` of its span on each side (and made non-empty).
pub fn padded(lo: f64, hi: f64, fraction: f64) -> (f64, f64) {
    let span = hi - lo;
    if span > 0.0 && span.is_finite() {
        (lo - fraction * span, hi + fraction * span)
    } else {
        let half = if lo.abs() > 0.0 { 0.1 * lo.abs() } else { 1.0 };
        (lo - half, hi + half)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_format_follows_the_extension() {
        assert_eq!(Format::of_path(Path::new("a/b.SVG")).unwrap(), Format::Svg);
        assert_eq!(Format::of_path(Path::new("b.png")).unwrap(), Format::Png);
        assert_eq!(Format::of_path(Path::new("b.pdf")).unwrap(), Format::Pdf);
        assert_eq!(Format::of_path(Path::new("b.HTML")).unwrap(), Format::Html);
        let e = Format::of_path(Path::new("b.gif")).unwrap_err().to_string();
        assert!(e.contains("unknown figure format `.gif`"), "{e}");
        assert!(Format::of_path(Path::new("b")).is_err());
        assert!(Format::of_figure_path(Path::new("b.html")).is_err());
    }

    #[test]
    fn decimation_keeps_every_peak_and_both_ends() {
        let points: Vec<(f64, f64)> = (0..100_000)
            .map(|i| {
                let t = f64::from(i) * 1e-5;
                (t, (std::f64::consts::TAU * 120.0 * t).sin())
            })
            .collect();
        let d = decimate(&points, 2000);
        assert!(d.len() <= 2002, "{}", d.len());
        assert_eq!(d.first(), points.first());
        assert_eq!(d.last(), points.last());
        let max = d.iter().map(|p| p.1).fold(f64::MIN, f64::max);
        let min = d.iter().map(|p| p.1).fold(f64::MAX, f64::min);
        assert!(max > 0.9999 && min < -0.9999);
        assert!(d.windows(2).all(|w| w[0].0 <= w[1].0));
    }
}
