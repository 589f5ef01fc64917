//! Why an analysis could not give a result.

use serde::Serialize;
use std::fmt;

use crate::model::{FieldError, InvalidParams};

#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum AnalysisError {
    /// Some inputs are invalid: every one is named with its value and the reason.
    Invalid { fields: Vec<FieldError> },
    /// The input is valid but beyond what double precision resolves: the model's coefficients
    /// span too many orders of magnitude, or the eigenvalue iteration did not converge.
    IllConditioned { reason: String },
    /// The host asked the work to stop before it finished (`numeric::Stop`).
    Stopped,
}

impl AnalysisError {
    pub fn ill(reason: impl Into<String>) -> Self {
        AnalysisError::IllConditioned {
            reason: reason.into(),
        }
    }

    /// `Ok` when no field is bad, else all of them at once.
    pub fn unless_any(fields: Vec<FieldError>) -> Result<(), Self> {
        if fields.is_empty() {
            Ok(())
        } else {
            Err(AnalysisError::Invalid { fields })
        }
    }

    /// `Err(Stopped)` once the host has asked to stop.
    pub fn unless_stopped(stop: &crate::numeric::Stop) -> Result<(), Self> {
        if stop.requested() {
            Err(AnalysisError::Stopped)
        } else {
            Ok(())
        }
    }

    pub fn invalid(fields: Vec<FieldError>) -> Self {
        AnalysisError::Invalid { fields }
    }

    pub fn field(field: impl Into<String>, value: f64, reason: impl Into<String>) -> Self {
        AnalysisError::Invalid {
            fields: vec![FieldError::new(field, value, reason)],
        }
    }
}

impl From<InvalidParams> for AnalysisError {
    fn from(e: InvalidParams) -> Self {
        AnalysisError::Invalid { fields: e.0 }
    }
}

impl fmt::Display for AnalysisError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AnalysisError::Invalid { fields } => {
                let parts: Vec<String> = fields.iter().map(|e| e.to_string()).collect();
                write!(f, "invalid input: {}", parts.join("; "))
            }
            AnalysisError::IllConditioned { reason } => {
                write!(f, "numerically ill-conditioned: {reason}")
            }
            AnalysisError::Stopped => f.write_str("stopped before it finished"),
        }
    }
}

impl std::error::Error for AnalysisError {}
