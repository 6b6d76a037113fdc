//! Loading a model: from a file, or the built-in paper case when no path is given. Warnings go
//! to stderr; errors name the file, the line and the key.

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

/// Reads the files a model at `path` refers to (a leg's modal summary): relative to the model's
/// directory.
pub fn resolver(path: Option<&Path>) -> impl Fn(&str) -> Result<String, String> + Sync + use<> {
    let directory = path.and_then(Path::parent).map(Path::to_path_buf);
    move |referenced: &str| -> Result<String, String> {
        let full = match &directory {
            Some(d) => d.join(referenced),
            None => PathBuf::from(referenced),
        };
        std::fs::read_to_string(&full).map_err(|e| format!("cannot read {}: {e}", full.display()))
    }
}

/// Reads and validates the model at `path`, or the built-in case. Prints warnings on stderr
/// unless `quiet`.
pub fn load(path: Option<&Path>, quiet: bool) -> Result<Loaded> {
    let (source_text, label) = match path {
        Some(p) => (
            std::fs::read_to_string(p)
                .with_context(|| format!("cannot read model file {}", p.display()))?,
            p.display().to_string(),
        ),
        None => (ATHENA_TOML.to_string(), "built-in model".to_string()),
    };
    let resolve = resolver(path);
    let (model, warnings) =
        Model::from_toml_str_with(&source_text, &resolve).map_err(|e| anyhow!("{label}: {e}"))?;
    let file = ModelFile::from_toml_str(&source_text).map_err(|e| anyhow!("{label}: {e}"))?;
    if !quiet {
        for w in warnings {
            eprintln!("warning: {label}: {w}");
        }
    }
    Ok(Loaded {
        model,
        path: path.map(Path::to_path_buf),
        text: source_text,
        file,
    })
}
