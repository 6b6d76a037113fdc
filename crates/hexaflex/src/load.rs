//! Loading a model: from a file (the files it refers to read relative to its directory), or the
//! built-in paper case when no path is given. The one loader of the `hexaflex` command and the
//! Python package, so that both read the same files the same way and say the same errors.
//!
//! Every file a user names (the model, the files it refers to, a force history) is read by
//! [`read_text`], with a size cap of [`MAX_INPUT_BYTES`]: a file that never ends (`/dev/zero`)
//! or a huge one is refused with a clear error instead of filling the memory.

use std::io::Read;
use std::path::{Path, PathBuf};

use crate::input::{ATHENA_TOML, ModelFile};
use crate::{Model, ModelError, Warning};

/// The largest input file read: 64 MiB, a thousand times the largest model or modal summary
/// one would write by hand, and a force history of a million samples.
pub const MAX_INPUT_BYTES: u64 = 64 << 20;

/// The origin label of the built-in case.
pub const BUILT_IN_ORIGIN: &str = "built-in (examples/athena.toml)";

/// Why a model could not be loaded: the whole message on one line (no separate cause).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LoadError {
    /// A file could not be read: `cannot read <what> <path>: <why>`.
    #[error("{0}")]
    Read(String),
    /// The model file is invalid: `<label>: line N: <key>: <problem>`.
    #[error("{label}: {error}")]
    Model {
        /// The file's path, or `built-in model`.
        label: String,
        /// The key, line and problem.
        error: ModelError,
    },
}

/// A loaded model with where it came from.
#[derive(Debug, Clone)]
pub struct Loaded {
    /// The validated model.
    pub model: Model,
    /// The file, or `None` for the built-in case or a model given as text.
    pub path: Option<PathBuf>,
    /// The model file's text (the built-in case's when there is no file).
    pub text: String,
    /// The parsed file (its keys, for sweeps, sensitivities and tolerances).
    pub file: ModelFile,
    /// The validation's warnings.
    pub warnings: Vec<Warning>,
    /// The directory the files the model refers to are read from (`None`: the working
    /// directory).
    pub directory: Option<PathBuf>,
    label: String,
    origin: String,
}

impl Loaded {
    /// A label for the model's origin: the path, `built-in (examples/athena.toml)` or
    /// `model text`.
    pub fn origin(&self) -> String {
        self.origin.clone()
    }

    /// The label that prefixes errors and warnings: the path, `built-in model` or `model text`.
    pub fn label(&self) -> String {
        self.label.clone()
    }

    /// The same model file with `file` in place of its values (a sweep's point, a
    /// `with_values` copy): validated again, the files it refers to read from the same
    /// directory; origin and text are kept.
    pub fn with_file(&self, file: ModelFile) -> Result<Self, LoadError> {
        let resolve = resolver_in(self.directory.clone());
        let (model, warnings) =
            Model::try_from_file_with(&file, &resolve).map_err(|error| LoadError::Model {
                label: self.label.clone(),
                error,
            })?;
        Ok(Self {
            model,
            file,
            warnings,
            ..self.clone()
        })
    }
}

/// Reads the UTF-8 text file at `path` (named `what` in errors), at most [`MAX_INPUT_BYTES`].
pub fn read_text(path: &Path, what: &str) -> Result<String, LoadError> {
    let fail = |why: &dyn std::fmt::Display| {
        LoadError::Read(format!("cannot read {what} {}: {why}", path.display()))
    };
    let file = std::fs::File::open(path).map_err(|e| fail(&e))?;
    if file.metadata().map_err(|e| fail(&e))?.is_dir() {
        return Err(fail(&"it is a directory"));
    }
    let mut bytes = Vec::new();
    file.take(MAX_INPUT_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| fail(&e))?;
    if bytes.len() as u64 > MAX_INPUT_BYTES {
        return Err(fail(&format_args!(
            "larger than the {} MiB limit (is it the right file?)",
            MAX_INPUT_BYTES >> 20
        )));
    }
    String::from_utf8(bytes).map_err(|e| {
        fail(&format_args!(
            "not UTF-8 text (invalid byte at offset {})",
            e.utf8_error().valid_up_to()
        ))
    })
}

/// Reads the files a model at `path` refers to (a leg's modal summary): relative to the model's
/// directory.
pub fn resolver(path: Option<&Path>) -> impl Fn(&str) -> Result<String, String> + Sync + use<> {
    resolver_in(path.and_then(Path::parent).map(Path::to_path_buf))
}

/// Reads the files a model refers to relative to `directory` (the working directory when
/// `None`).
pub fn resolver_in(
    directory: Option<PathBuf>,
) -> impl Fn(&str) -> Result<String, String> + Sync + use<> {
    move |referenced: &str| -> Result<String, String> {
        let full = match &directory {
            Some(d) => d.join(referenced),
            None => PathBuf::from(referenced),
        };
        read_text(&full, "file").map_err(|e| e.to_string())
    }
}

/// Reads and validates the model at `path`, or the built-in case when `None`.
pub fn load(path: Option<&Path>) -> Result<Loaded, LoadError> {
    match path {
        Some(p) => validated(
            read_text(p, "model file")?,
            Some(p),
            p.parent().map(Path::to_path_buf),
            p.display().to_string(),
            p.display().to_string(),
        ),
        None => validated(
            ATHENA_TOML.to_string(),
            None,
            None,
            "built-in model".into(),
            BUILT_IN_ORIGIN.into(),
        ),
    }
}

/// Validates the model text `text` (labelled `model text`), reading the files it refers to
/// relative to `directory` (the working directory when `None`).
pub fn load_text(text: String, directory: Option<&Path>) -> Result<Loaded, LoadError> {
    validated(
        text,
        None,
        directory.map(Path::to_path_buf),
        "model text".into(),
        "model text".into(),
    )
}

fn validated(
    text: String,
    path: Option<&Path>,
    directory: Option<PathBuf>,
    label: String,
    origin: String,
) -> Result<Loaded, LoadError> {
    let fail = |error| LoadError::Model {
        label: label.clone(),
        error,
    };
    let resolve = resolver_in(directory.clone());
    let (model, warnings) = Model::from_toml_str_with(&text, &resolve).map_err(fail)?;
    let file = ModelFile::from_toml_str(&text).map_err(fail)?;
    Ok(Loaded {
        model,
        path: path.map(Path::to_path_buf),
        text,
        file,
        warnings,
        directory,
        label,
        origin,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_built_in_case_and_a_missing_file() {
        let l = load(None).unwrap();
        assert_eq!(l.origin(), BUILT_IN_ORIGIN);
        assert_eq!(l.model.name, Model::athena().name);
        let e = load(Some(Path::new("/nonexistent/model.toml"))).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("cannot read model file /nonexistent/model.toml: "),
            "{e}"
        );
        let e = load(Some(Path::new("/"))).unwrap_err();
        assert_eq!(e.to_string(), "cannot read model file /: it is a directory");
    }

    #[test]
    fn an_invalid_model_names_its_line_and_key() {
        let text = ATHENA_TOML.replace("mass = 10.0", "mass = -10.0");
        let s = load_text(text, None).unwrap_err().to_string();
        assert!(s.starts_with("model text: line 19: platform.mass: "), "{s}");
    }
}
