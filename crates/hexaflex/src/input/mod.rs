//! The input edge: the model file (TOML in SI units), parsed and validated once into a
//! [`Model`]. Physics modules take the validated [`Model`] and never import this module.
//!
//! # Pipeline
//!
//! ```text
//! TOML text ──toml──▶ value tree ──finite check──▶ ModelFile (serde, deny_unknown_fields)
//!           ──validate──▶ Model (typed, physically admissible) + warnings
//! ```
//!
//! Every failure is a [`ModelError`] naming the key (`platform.inertia`,
//! `legs.per_leg[2].stiffness`) and, where the source text is known, its line. Nothing a user
//! writes can make this module panic.
//!
//! The key paths of a file's numbers ([`keys`], for sweeps and sensitivities) live here too:
//! they are names in the file, not physics.
//!
//! The paper's case study ships as `examples/athena.toml` and is built in as [`ATHENA_TOML`]
//! (the same file, compiled in), so [`Model::athena`] and the file always agree.

pub mod file;
pub mod keys;
mod leg_physics;
mod locate;
pub mod modal_summary;
mod validate;

use crate::geometry::GeometryError;
use crate::inertia::InertiaError;
use crate::model::Model;
use crate::stiffness::StiffnessError;

pub use file::ModelFile;
pub use locate::line_of_key;

/// The paper's case study (Table A1), as shipped in `examples/athena.toml`.
pub const ATHENA_TOML: &str = include_str!("../../../../examples/athena.toml");

/// A non-fatal remark about a model (data accepted as rounding, say).
#[derive(Debug, Clone, PartialEq)]
pub struct Warning {
    /// The key it concerns.
    pub key: String,
    /// What was noticed.
    pub message: String,
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.key, self.message)
    }
}

/// What is wrong with a value of the model file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Problem {
    /// The text is not TOML.
    #[error("TOML syntax error: {0}")]
    Syntax(String),
    /// A key is unknown, missing, or of the wrong type.
    #[error("{0}")]
    Schema(String),
    /// A number is NaN or infinite.
    #[error("must be a finite number (got {0})")]
    NotFinite(f64),
    /// A quantity that must be positive is not.
    #[error("must be positive (got {0})")]
    NotPositive(f64),
    /// A quantity that must not be negative is.
    #[error("must not be negative (got {0})")]
    Negative(f64),
    /// A required key is absent.
    #[error("missing: {0}")]
    Missing(String),
    /// A key that does not apply here is present.
    #[error("not allowed: {0}")]
    NotAllowed(String),
    /// A number outside its allowed range.
    #[error("must lie in {range} (got {got})")]
    OutOfRange {
        /// The range, e.g. `(0, 1]`.
        range: &'static str,
        /// The value given.
        got: f64,
    },
    /// A list has the wrong number of entries.
    #[error("must have {expected} entries (got {got})")]
    Count {
        /// How many are needed.
        expected: usize,
        /// How many were given.
        got: usize,
    },
    /// The geometry is impossible.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// The inertia is unphysical.
    #[error(transparent)]
    Inertia(#[from] InertiaError),
    /// The legs do not restrain the platform.
    #[error(transparent)]
    Stiffness(#[from] StiffnessError),
    /// A value is out of its physical range (the message says which and why).
    #[error("{0}")]
    Invalid(String),
    /// A leg's joints and strut make it infinitely stiff in some motion.
    #[error(transparent)]
    Chain(#[from] crate::leg::ChainError),
    /// A beam section is not physical.
    #[error(transparent)]
    Beam(#[from] crate::leg::beam::BeamError),
    /// A leg stiffness matrix is not symmetric positive semi-definite.
    #[error(transparent)]
    LegMatrix(#[from] crate::leg::matrix::LegMatrixError),
    /// A file the model refers to (a modal summary) cannot be read or is wrong.
    #[error("{file}: {error}")]
    File {
        /// The path as written in the model file.
        file: String,
        /// What is wrong inside it (its own key and line).
        error: Box<ModelError>,
    },
}

/// A model-file error: the key, its line when known, and the problem.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelError {
    /// Dotted key path, e.g. `platform.mass` or `legs.per_leg[2].stiffness` (empty for a
    /// syntax error).
    pub key: String,
    /// 1-based line in the source text, when known.
    pub line: Option<usize>,
    /// What is wrong.
    pub problem: Problem,
}

impl ModelError {
    pub(crate) fn new(key: impl Into<String>, problem: impl Into<Problem>) -> Self {
        Self {
            key: key.into(),
            line: None,
            problem: problem.into(),
        }
    }
}

impl std::fmt::Display for ModelError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if let Some(line) = self.line {
            write!(f, "line {line}: ")?;
        }
        if self.key.is_empty() {
            write!(f, "{}", self.problem)
        } else {
            write!(f, "{}: {}", self.key, self.problem)
        }
    }
}

impl std::error::Error for ModelError {}

/// Reads a file the model refers to (a leg's `modal_summary`), given the path as written in
/// the model file; returns its text or why it cannot be read.
pub type Resolver<'a> = dyn Fn(&str) -> Result<String, String> + 'a;

/// The resolver of a model given as text alone: it refers to no file.
pub fn no_files(path: &str) -> Result<String, String> {
    Err(format!(
        "cannot read `{path}`: this model was given as text alone; load it with Model::from_toml_str_with and a resolver (the hexaflex command reads it relative to the model file)"
    ))
}

impl Model {
    /// Parses and validates a model from TOML text. Returns the model and any warnings. A
    /// model that refers to files (a leg's `modal_summary`) needs
    /// [`Model::from_toml_str_with`].
    pub fn from_toml_str(source: &str) -> Result<(Self, Vec<Warning>), ModelError> {
        Self::from_toml_str_with(source, &no_files)
    }

    /// Parses and validates a model from TOML text, reading the files it refers to with
    /// `resolve` (the path as written → the file's text).
    pub fn from_toml_str_with(
        source: &str,
        resolve: &Resolver<'_>,
    ) -> Result<(Self, Vec<Warning>), ModelError> {
        let file = ModelFile::from_toml_str(source)?;
        Self::try_from_file_with(&file, resolve).map_err(|mut e| {
            e.line = line_of_key(source, &e.key);
            e
        })
    }

    /// Validates an already-parsed model file (no line numbers in errors).
    pub fn try_from_file(file: &ModelFile) -> Result<(Self, Vec<Warning>), ModelError> {
        validate::validate(file, &no_files)
    }

    /// Validates an already-parsed model file, reading the files it refers to with `resolve`.
    pub fn try_from_file_with(
        file: &ModelFile,
        resolve: &Resolver<'_>,
    ) -> Result<(Self, Vec<Warning>), ModelError> {
        validate::validate(file, resolve)
    }

    /// The paper's case study (Table A1), built in.
    pub fn athena() -> Self {
        match Self::from_toml_str(ATHENA_TOML) {
            Ok((model, _)) => model,
            // The built-in file is validated by the tests; this cannot happen in a release.
            Err(e) => unreachable!("the built-in model is invalid: {e}"),
        }
    }
}

impl ModelFile {
    /// Parses TOML text into the raw schema: syntax, unknown keys, missing keys, types and
    /// non-finite numbers are checked here.
    pub fn from_toml_str(source: &str) -> Result<Self, ModelError> {
        parse_toml(source).map_err(|e| {
            // A leg's modal summary given where a model is expected: say what it is.
            let table = toml::from_str::<toml::Table>(source).ok();
            let is_summary = table.is_some_and(|t| {
                t.contains_key("mass_matrix") && t.contains_key("modes") && !t.contains_key("geometry")
            });
            if is_summary {
                ModelError::new(
                    "",
                    Problem::Schema(
                        "this is a leg's modal summary, not a model: name it in a model's [legs] table (kind = \"modal-summary\", modal_summary = \"<this file>\")".into(),
                    ),
                )
            } else {
                e
            }
        })
    }
}

/// Parses TOML text into a serde schema: syntax, unknown keys, missing keys, types and
/// non-finite numbers are checked, each error naming its key and line.
pub(crate) fn parse_toml<T: serde::de::DeserializeOwned>(source: &str) -> Result<T, ModelError> {
    let table: toml::Table = toml::from_str(source).map_err(|e| ModelError {
        key: String::new(),
        line: e.span().map(|s| line_of_offset(source, s.start)),
        problem: Problem::Syntax(e.message().trim().replace('\n', " ")),
    })?;
    let with_line = |mut e: ModelError| {
        e.line = line_of_key(source, &e.key);
        e
    };
    check_finite(&toml::Value::Table(table.clone()), &mut String::new()).map_err(with_line)?;
    serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(|e| {
        let path = e.path().to_string();
        let message = e.inner().message().trim().replace('\n', " ");
        let mut key = if path == "." { String::new() } else { path };
        // Name the unknown key itself, not only its table.
        if let Some(field) = message
            .strip_prefix("unknown field `")
            .and_then(|m| m.split('`').next())
            && key.rsplit('.').next() != Some(field)
        {
            key = if key.is_empty() {
                field.to_string()
            } else {
                format!("{key}.{field}")
            };
        }
        with_line(ModelError::new(key, Problem::Schema(message)))
    })
}

/// Rejects NaN and infinite numbers anywhere in the tree, naming the first one's key.
fn check_finite(value: &toml::Value, path: &mut String) -> Result<(), ModelError> {
    match value {
        toml::Value::Float(x) if !x.is_finite() => {
            Err(ModelError::new(path.clone(), Problem::NotFinite(*x)))
        }
        toml::Value::Table(t) => t.iter().try_for_each(|(k, v)| {
            let len = path.len();
            if !path.is_empty() {
                path.push('.');
            }
            path.push_str(k);
            let r = check_finite(v, path);
            path.truncate(len);
            r
        }),
        toml::Value::Array(a) => a.iter().enumerate().try_for_each(|(i, v)| {
            let len = path.len();
            path.push_str(&format!("[{i}]"));
            let r = check_finite(v, path);
            path.truncate(len);
            r
        }),
        _ => Ok(()),
    }
}

/// 1-based line of a byte offset.
fn line_of_offset(source: &str, offset: usize) -> usize {
    source.as_bytes()[..offset.min(source.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_built_in_model_is_valid_and_warns_about_its_inertia() {
        let (model, warnings) = Model::from_toml_str(ATHENA_TOML).unwrap();
        assert_eq!(model.name, "ATHENA hexapod case study");
        assert_eq!(warnings.len(), 1);
        assert_eq!(warnings[0].key, "platform.inertia");
    }
}
