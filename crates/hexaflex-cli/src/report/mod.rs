//! The HTML report of a whole study: one self-contained `index.html` with its figures beside it
//! in `figures/` (SVG, each carrying its own font subset; no script, no network resource).
//!
//! # Content
//!
//! Provenance (software version, model source, the model file's SHA-256 and text), a pass/fail
//! summary of every check against its threshold, the model and its units, the derived
//! geometry, `K` and `M`, the modes with their effective mass fractions, the Table A2
//! oscillations, the verification ([`verification`]), the validation against the nonlinear
//! multibody model and the strut-mass study with their Bode diagrams ([`validation`]), and the
//! time responses with both simulations overlaid ([`response`]). Each check compares two
//! independent computations (see [`checks`]).
//!
//! # Writing
//!
//! The report is built in memory, written into a fresh temporary directory beside the target,
//! and renamed into place only when complete ([`write_dir`]): an error at any point leaves no
//! half-written report, and an existing report is replaced only by a complete one.

pub mod checks;
pub mod html;
pub mod response;
pub mod sections;
pub mod validation;
pub mod verification;

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use sha2::Digest;

use crate::plot::Figure;

/// A finished report: the page and the figures it references (under `figures/`).
pub struct Report {
    /// `index.html`.
    pub html: String,
    /// The figures, written as `figures/NAME.svg`.
    pub figures: Vec<Figure>,
    /// The checks and their outcomes.
    pub checks: Vec<checks::Check>,
}

pub use sections::build;

/// The directory (inside the report) that holds the figures.
pub const FIGURES_DIR: &str = "figures";

/// The lower-case hex SHA-256 of `bytes` (FIPS 180-4).
pub fn sha256_hex(bytes: &[u8]) -> String {
    sha2::Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Writes `report` as the directory `out` (`index.html` and `figures/`), atomically: into a
/// temporary directory beside `out`, then renamed. An existing `out` is replaced only if it is
/// empty or a previous report (it holds an `index.html`); anything else is refused.
pub fn write_dir(report: &Report, out: &Path) -> Result<()> {
    let parent = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if out.exists() {
        if !out.is_dir() {
            bail!("--out {}: exists and is not a directory", out.display());
        }
        let empty = std::fs::read_dir(out)
            .with_context(|| format!("--out {}: cannot read the directory", out.display()))?
            .next()
            .is_none();
        if !empty && !out.join("index.html").is_file() {
            bail!(
                "--out {}: refusing to replace a directory that is not a hexaflex report (no index.html)",
                out.display()
            );
        }
    }
    if !parent.is_dir() {
        bail!(
            "--out {}: the parent directory {} does not exist",
            out.display(),
            parent.display()
        );
    }
    let tmp = tempfile::Builder::new()
        .prefix(".hexaflex-report-")
        .tempdir_in(&parent)
        .with_context(|| {
            format!(
                "--out {}: cannot write in {}",
                out.display(),
                parent.display()
            )
        })?;
    let figures = tmp.path().join(FIGURES_DIR);
    std::fs::create_dir(&figures)
        .with_context(|| format!("cannot create {}", figures.display()))?;
    for f in &report.figures {
        let path = figures.join(format!("{}.svg", f.name));
        std::fs::write(&path, &f.svg)
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    let index = tmp.path().join("index.html");
    std::fs::write(&index, &report.html)
        .with_context(|| format!("cannot write {}", index.display()))?;
    // A report is for reading: ordinary directory permissions (tempfile makes it 0700).
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        for dir in [tmp.path(), figures.as_path()] {
            std::fs::set_permissions(dir, std::fs::Permissions::from_mode(0o755))
                .with_context(|| format!("cannot set permissions of {}", dir.display()))?;
        }
    }
    let tmp_path = tmp.keep();
    if out.exists() {
        // Move the old report aside, the new one in, then delete the old one.
        let old = tempfile::Builder::new()
            .prefix(".hexaflex-report-old-")
            .tempdir_in(&parent)
            .with_context(|| format!("cannot write in {}", parent.display()))?
            .keep();
        std::fs::remove_dir(&old).ok();
        std::fs::rename(out, &old).with_context(|| {
            let _ = std::fs::remove_dir_all(&tmp_path);
            format!(
                "--out {}: cannot replace the existing report",
                out.display()
            )
        })?;
        if let Err(e) = std::fs::rename(&tmp_path, out) {
            let _ = std::fs::rename(&old, out);
            let _ = std::fs::remove_dir_all(&tmp_path);
            return Err(e).with_context(|| {
                format!("--out {}: cannot move the report into place", out.display())
            });
        }
        std::fs::remove_dir_all(&old).ok();
    } else if let Err(e) = std::fs::rename(&tmp_path, out) {
        let _ = std::fs::remove_dir_all(&tmp_path);
        return Err(e).with_context(|| {
            format!("--out {}: cannot move the report into place", out.display())
        });
    }
    Ok(())
}

/// Writes each figure of `report` as `dir/NAME.svg` (each file atomically); `dir` must exist.
pub fn write_figures(report: &Report, dir: &Path) -> Result<()> {
    if !dir.is_dir() {
        bail!("--figures {}: not a directory", dir.display());
    }
    for f in &report.figures {
        crate::output::write_atomically(&dir.join(format!("{}.svg", f.name)), f.svg.as_bytes())?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sha256_matches_the_fips_example() {
        // FIPS 180-4 example "abc".
        assert_eq!(
            sha256_hex(b"abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
    }
}
