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
//! The report is built in memory, then written by [`write_dir`]: a new directory appears only
//! when complete (written into a temporary directory beside it, then renamed); an existing
//! directory must be empty, or `--force` given, and then only the report's own files in it are
//! replaced, all together. Nothing the user had there is deleted, and no file name comes from
//! the model's text.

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

/// What a written report holds, for a program (`hexaflex.Model.report` returns it as a dict)
/// and the command's closing line: where its page is, its figures, and every check's outcome.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Summary {
    /// The page, `DIR/index.html`.
    pub index: String,
    /// The figures' file names, under `DIR/figures/`.
    pub figures: Vec<String>,
    /// Checks that passed.
    pub passed: usize,
    /// Checks that failed.
    pub failed: usize,
    /// Checks that do not apply to this model (neither passed nor failed).
    pub not_applicable: usize,
    /// Every check, in the page's order.
    pub checks: Vec<CheckOutcome>,
}

/// One check of a [`Summary`].
#[derive(Debug, Clone, serde::Serialize)]
pub struct CheckOutcome {
    /// The report section.
    pub section: &'static str,
    /// What is checked.
    pub name: String,
    /// `pass`, `fail` or `not applicable`.
    pub outcome: &'static str,
    /// The measured discrepancy or quantity (`None` where the check does not apply, or where
    /// the computation gave no finite number, which fails).
    pub value: Option<f64>,
    /// `<=` or `>`.
    pub relation: &'static str,
    /// The threshold (`None` where the check does not apply).
    pub threshold: Option<f64>,
    /// Why the check does not apply.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
}

impl Report {
    /// The summary of this report written as `out`.
    pub fn summary(&self, out: &Path) -> Summary {
        let checks: Vec<CheckOutcome> = self
            .checks
            .iter()
            .map(|c| {
                let applies = c.not_applicable.is_none();
                CheckOutcome {
                    section: c.section,
                    name: c.name.clone(),
                    outcome: if !applies {
                        "not applicable"
                    } else if c.passed() {
                        "pass"
                    } else {
                        "fail"
                    },
                    value: Some(c.value).filter(|v| applies && v.is_finite()),
                    relation: match c.relation {
                        checks::Relation::AtMost => "<=",
                        checks::Relation::Above => ">",
                    },
                    threshold: Some(c.threshold).filter(|_| applies),
                    reason: c.not_applicable.clone(),
                }
            })
            .collect();
        let count = |o: &str| checks.iter().filter(|c| c.outcome == o).count();
        Summary {
            index: out.join("index.html").display().to_string(),
            figures: self
                .figures
                .iter()
                .map(|f| format!("{}.svg", f.name))
                .collect(),
            passed: count("pass"),
            failed: count("fail"),
            not_applicable: count("not applicable"),
            checks,
        }
    }
}

/// The directory (inside the report) that holds the figures.
pub const FIGURES_DIR: &str = "figures";

/// The lower-case hex SHA-256 of `bytes` (FIPS 180-4).
pub fn sha256_hex(bytes: &[u8]) -> String {
    sha2::Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Whether `name` may be a figure's file name: ASCII letters, digits, `-` and `_` only, so
/// that no figure is written outside `figures/` or hidden (the names are the code's own,
/// never a model's text; this is the guard that keeps it so).
fn safe_file_stem(name: &str) -> bool {
    !name.is_empty()
        && name.len() <= 100
        && name
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b == b'-' || b == b'_')
}

/// The figures' file names, refusing an unsafe or repeated one.
fn figure_files(report: &Report) -> Result<Vec<String>> {
    let mut names: Vec<String> = Vec::with_capacity(report.figures.len());
    for f in &report.figures {
        if !safe_file_stem(&f.name) {
            bail!(
                "internal error: figure name `{}` is not a safe file name",
                f.name.escape_debug()
            );
        }
        let file = format!("{}.svg", f.name);
        if names.contains(&file) {
            bail!("internal error: two figures are named `{}`", f.name);
        }
        names.push(file);
    }
    Ok(names)
}

/// Writes `report` as the directory `out` (`index.html` and `figures/`).
///
/// * `out` does not exist: the report is written into a fresh temporary directory beside it,
///   which is renamed to `out` when complete.
/// * `out` is an empty directory, or `force` is given and it is a directory: the report's own
///   files (`index.html`, `figures/NAME.svg`) are written into it, all of them staged first and
///   renamed into place together ([`crate::output::FileSet`]); nothing else there is touched.
/// * Anything else (a non-empty directory without `force`, a file, a link) is refused, so that
///   nothing the user had there is ever deleted.
pub fn write_dir(report: &Report, out: &Path, force: bool) -> Result<()> {
    let files = figure_files(report)?;
    let parent = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    match std::fs::symlink_metadata(out) {
        Ok(meta) if meta.is_dir() => {
            let entries = std::fs::read_dir(out)
                .with_context(|| format!("--out {}: cannot read the directory", out.display()))?
                .count();
            if entries > 0 && !force {
                bail!(
                    "--out {}: the directory is not empty ({entries} entries); pass --force to write the report's files into it (index.html and {FIGURES_DIR}/*.svg; nothing else is touched)",
                    out.display()
                );
            }
            return write_into(report, &files, out);
        }
        Ok(meta) if meta.file_type().is_symlink() => bail!(
            "--out {}: is a symbolic link; name the directory itself",
            out.display()
        ),
        Ok(_) => bail!("--out {}: exists and is not a directory", out.display()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => return Err(e).with_context(|| format!("--out {}", out.display())),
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
    let _registered = crate::interrupt::register(tmp.path());
    let figures = tmp.path().join(FIGURES_DIR);
    std::fs::create_dir(&figures)
        .with_context(|| format!("cannot create {}", figures.display()))?;
    for (f, file) in report.figures.iter().zip(&files) {
        let path = figures.join(file);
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
    // `rename` does not replace an existing non-empty directory: one that appeared meanwhile
    // is left alone (and the temporary directory is removed when `tmp` drops).
    std::fs::rename(tmp.path(), out)
        .with_context(|| format!("--out {}: cannot move the report into place", out.display()))?;
    // The directory is now `out`; nothing is left to remove.
    let _ = tmp.keep();
    Ok(())
}

/// Writes the report's own files into the existing directory `out`, all or none.
fn write_into(report: &Report, files: &[String], out: &Path) -> Result<()> {
    let figures = out.join(FIGURES_DIR);
    let created = match std::fs::symlink_metadata(&figures) {
        Ok(m) if m.is_dir() => false,
        Ok(_) => bail!(
            "--out {}: {} exists and is not a directory",
            out.display(),
            figures.display()
        ),
        Err(_) => {
            std::fs::create_dir(&figures)
                .with_context(|| format!("cannot create {}", figures.display()))?;
            true
        }
    };
    let written = (|| {
        let mut set = crate::output::FileSet::default();
        for (f, file) in report.figures.iter().zip(files) {
            set.add(&figures.join(file), f.svg.as_bytes())?;
        }
        set.add(&out.join("index.html"), report.html.as_bytes())?;
        set.commit()
    })();
    // All or none: a directory this run created goes again with the files that failed
    // (`remove_dir` removes it only if it is still empty).
    if written.is_err() && created {
        let _ = std::fs::remove_dir(&figures);
    }
    written
}

/// Writes each figure of `report` as `dir/NAME.svg`, all or none; `dir` must exist.
pub fn write_figures(report: &Report, dir: &Path) -> Result<()> {
    if !dir.is_dir() {
        bail!("--figures {}: not a directory", dir.display());
    }
    let mut set = crate::output::FileSet::default();
    for (f, file) in report.figures.iter().zip(figure_files(report)?) {
        set.add(&dir.join(file), f.svg.as_bytes())?;
    }
    set.commit()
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

    #[test]
    fn figure_names_cannot_leave_the_figures_directory() {
        assert!(safe_file_stem("response-fx-x"));
        for bad in ["", "../x", "a/b", ".hidden", "a b", "x\u{1b}", "é"] {
            assert!(!safe_file_stem(bad), "{bad}");
        }
    }

    #[test]
    fn a_failed_write_into_a_directory_leaves_it_as_it_was() {
        // `index.html` there is a directory: the report's files cannot replace it, and the
        // `figures/` directory this run created goes again.
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir(dir.path().join("index.html")).unwrap();
        let report = Report {
            html: "<!DOCTYPE html>".into(),
            figures: Vec::new(),
            checks: Vec::new(),
        };
        assert!(write_dir(&report, dir.path(), true).is_err());
        let mut left: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        left.sort();
        assert_eq!(left, ["index.html"]);
        assert!(dir.path().join("index.html").is_dir());
    }
}
