//! Loading a model: [`hexaflex::load`] (a file, the files it refers to relative to it, or the
//! built-in paper case), its warnings on stderr, its errors as one `anyhow` line.

use std::path::Path;

use anyhow::Result;
pub use hexaflex::load::Loaded;

/// Reads the UTF-8 text file at `path` (named `what` in errors), at most
/// [`hexaflex::load::MAX_INPUT_BYTES`].
pub fn read_text(path: &Path, what: &str) -> Result<String> {
    Ok(hexaflex::load::read_text(path, what)?)
}

pub use hexaflex::load::resolver;

/// Reads and validates the model at `path`, or the built-in case. Prints warnings on stderr
/// unless `quiet`.
pub fn load(path: Option<&Path>, quiet: bool) -> Result<Loaded> {
    let loaded = hexaflex::load::load(path)?;
    if !quiet {
        let label = loaded.label();
        for w in &loaded.warnings {
            eprintln!(
                "{}",
                crate::output::terminal_safe(&format!("warning: {label}: {w}"))
            );
        }
    }
    Ok(loaded)
}
