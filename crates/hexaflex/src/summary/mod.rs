//! What the commands print as JSON, built once here: the `hexaflex` command serialises these
//! objects, the Python package turns the same objects into dicts, so that both say the same
//! numbers under the same keys. Each module owns one command's shape.

pub mod analyze;
pub mod check;
pub mod montecarlo;
pub mod pose;
pub mod sensitivity;
pub mod sweep;
pub mod validate;
pub mod verify;

use crate::Model;

/// Why a summary could not be built: the step that failed and why, on one line.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct SummaryError(pub String);

impl SummaryError {
    /// `what: error: its cause: ...` (the error's chain of sources).
    pub fn context(what: &str, error: &dyn std::error::Error) -> Self {
        Self(format!("{what}: {}", Self::of(error).0))
    }

    /// `error: its cause: ...`.
    pub fn of(error: &dyn std::error::Error) -> Self {
        let mut s = error.to_string();
        let mut source = error.source();
        while let Some(e) = source {
            s.push_str(&format!(": {e}"));
            source = e.source();
        }
        Self(s)
    }
}

/// The physics names of a model, for every command's JSON (`"physics"`).
pub fn physics_names(model: &Model) -> Vec<&'static str> {
    model.physics().iter().map(|p| p.name()).collect()
}
