//! Loading a model: from a file, or the built-in paper case when no path is given. Warnings go
//! to stderr; errors name the file, the line and the key.
//!
//! Every file a user names (the model, the files it refers to, a force history) is read by
//! [`read_text`], with a size cap of [`MAX_INPUT_BYTES`]: a file that never ends (`/dev/zero`)
//! or a huge one is refused with a clear error instead of filling the memory.

use std::io::Read;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, anyhow};
use hexaflex::Model;
use hexaflex::model::{ATHENA_TOML, ModelFile};

/// A loaded model with where it came from.
pub struct Loaded {
    /// The validated model.
    pub model: Model,
    /// The file, or `None` for the built-in case.
    pub path: Option<PathBuf>,
    /// The model file's text (the built-in case's when there is no file).
    pub text: String,
    /// The parsed file (its keys, for sweeps, sensitivities and tolerances).
    pub file: ModelFile,
}

impl Loaded {
    /// A label for the model's origin: the path, or `built-in`.
    pub fn origin(&self) -> String {
        self.path.as_ref().map_or_else(
            || "built-in (examples/athena.toml)".to_string(),
            |p| p.display().to_string(),
        )
    }
}

/// The largest input file read: 64 MiB, a thousand times the largest model or modal summary
/// one would write by hand, and a force history of a million samples.
pub const MAX_INPUT_BYTES: u64 = 64 << 20;

/// Reads the UTF-8 text file at `path` (named `what` in errors), at most [`MAX_INPUT_BYTES`].
pub fn read_text(path: &Path, what: &str) -> Result<String> {
    let context = || format!("cannot read {what} {}", path.display());
    let file = std::fs::File::open(path).with_context(context)?;
    if file.metadata().with_context(context)?.is_dir() {
        anyhow::bail!("cannot read {what} {}: it is a directory", path.display());
    }
    let mut bytes = Vec::new();
    file.take(MAX_INPUT_BYTES + 1)
        .read_to_end(&mut bytes)
        .with_context(context)?;
    if bytes.len() as u64 > MAX_INPUT_BYTES {
        anyhow::bail!(
            "cannot read {what} {}: larger than the {} MiB limit (is it the right file?)",
            path.display(),
            MAX_INPUT_BYTES >> 20
        );
    }
    String::from_utf8(bytes).map_err(|e| {
        anyhow!(
            "cannot read {what} {}: not UTF-8 text (invalid byte at offset {})",
            path.display(),
            e.utf8_error().valid_up_to()
        )
    })
}

/// Reads the files a model at `path` refers to (a leg's modal summary): relative to the model's
/// directory.
pub fn resolver(path: Option<&Path>) -> impl Fn(&str) -> Result<String, String> + Sync + use<> {
    let directory = path.and_then(Path::parent).map(Path::to_path_buf);
    move |referenced: &str| -> Result<String, String> {
        let full = match &directory {
            Some(d) => d.join(referenced),
            None => PathBuf::from(referenced),
        };
        read_text(&full, "file").map_err(|e| format!("{e:#}"))
    }
}

/// Reads and validates the model at `path`, or the built-in case. Prints warnings on stderr
/// unless `quiet`.
pub fn load(path: Option<&Path>, quiet: bool) -> Result<Loaded> {
    let (source_text, label) = match path {
        Some(p) => (read_text(p, "model file")?, p.display().to_string()),
        None => (ATHENA_TOML.to_string(), "built-in model".to_string()),
    };
    let resolve = resolver(path);
    let (model, warnings) =
        Model::from_toml_str_with(&source_text, &resolve).map_err(|e| anyhow!("{label}: {e}"))?;
    let file = ModelFile::from_toml_str(&source_text).map_err(|e| anyhow!("{label}: {e}"))?;
    if !quiet {
        for w in warnings {
            eprintln!(
                "{}",
                crate::output::terminal_safe(&format!("warning: {label}: {w}"))
            );
        }
    }
    Ok(Loaded {
        model,
        path: path.map(Path::to_path_buf),
        text: source_text,
        file,
    })
}
