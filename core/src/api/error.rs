//! How a request fails, on every host: a status and one JSON shape,
//! `{"error": "...", "fields": [{"field", "value", "reason"}]}`.

use serde::Serialize;
use serde_json::Value;
#[cfg(feature = "openapi")]
use utoipa::ToSchema;

use crate::analysis::AnalysisError;
use crate::model::{FieldError, InvalidParams};

/// One refused field: its name as the client sent it, what was sent, and why it is refused.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct Problem {
    pub field: String,
    /// Any JSON value: what was sent (null when the field is missing).
    #[cfg_attr(feature = "openapi", schema(value_type = Value))]
    pub value: Value,
    pub reason: String,
}

impl Problem {
    pub fn new(field: impl Into<String>, value: Value, reason: impl Into<String>) -> Self {
        Problem {
            field: field.into(),
            value,
            reason: reason.into(),
        }
    }
}

impl From<FieldError> for Problem {
    fn from(e: FieldError) -> Self {
        // JSON has no NaN or infinity: such a value is shown as text.
        let value = serde_json::Number::from_f64(e.value)
            .map(Value::Number)
            .unwrap_or_else(|| Value::String(e.value.to_string()));
        Problem::new(e.field, value, e.reason)
    }
}

/// The body of every failing call.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(ToSchema))]
pub struct ErrorBody {
    pub error: String,
    pub fields: Vec<Problem>,
}

/// Why a call gives no result.
#[derive(Debug, Clone, PartialEq)]
pub enum ApiError {
    /// The body is not JSON or not a JSON object, or the query string is malformed (400).
    BadRequest(String),
    /// Some fields are unknown or invalid: every one is named (422).
    Invalid(Vec<Problem>),
    /// Valid input that double precision cannot resolve (422).
    IllConditioned(String),
    /// No such operation or resource (404).
    NotFound(String),
    /// The host stopped the work before it finished (its deadline passed) (503).
    Stopped,
}

impl ApiError {
    pub fn status(&self) -> u16 {
        match self {
            ApiError::BadRequest(_) => 400,
            ApiError::Invalid(_) | ApiError::IllConditioned(_) => 422,
            ApiError::NotFound(_) => 404,
            ApiError::Stopped => 503,
        }
    }

    pub fn body(&self) -> ErrorBody {
        let (error, fields) = match self {
            ApiError::BadRequest(msg) | ApiError::NotFound(msg) => (msg.clone(), Vec::new()),
            ApiError::Invalid(fields) => {
                let names: Vec<&str> = fields.iter().map(|f| f.field.as_str()).collect();
                (
                    format!("invalid input: {}", names.join(", ")),
                    fields.clone(),
                )
            }
            ApiError::IllConditioned(reason) => {
                (format!("numerically ill-conditioned: {reason}"), Vec::new())
            }
            ApiError::Stopped => (
                "the computation was stopped before it finished; try again".into(),
                Vec::new(),
            ),
        };
        ErrorBody { error, fields }
    }

    /// `Ok` when there is no problem, else all of them.
    pub fn unless_any(problems: Vec<Problem>) -> Result<(), ApiError> {
        if problems.is_empty() {
            Ok(())
        } else {
            Err(ApiError::Invalid(problems))
        }
    }
}

impl std::fmt::Display for ApiError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let b = self.body();
        f.write_str(&b.error)?;
        for p in &b.fields {
            write!(f, "; {}: {}", p.field, p.reason)?;
        }
        Ok(())
    }
}

impl std::error::Error for ApiError {}

impl From<AnalysisError> for ApiError {
    fn from(e: AnalysisError) -> Self {
        match e {
            AnalysisError::Invalid { fields } => {
                ApiError::Invalid(fields.into_iter().map(Into::into).collect())
            }
            AnalysisError::IllConditioned { reason } => ApiError::IllConditioned(reason),
            AnalysisError::Stopped => ApiError::Stopped,
        }
    }
}

impl From<InvalidParams> for ApiError {
    fn from(e: InvalidParams) -> Self {
        ApiError::Invalid(e.0.into_iter().map(Into::into).collect())
    }
}

/// The problems an analysis error names, for a caller that gathers every problem before failing
/// (an ill-conditioned check is named by `field`).
pub fn problems_of(e: AnalysisError, field: &str) -> Vec<Problem> {
    match e {
        AnalysisError::Invalid { fields } => fields.into_iter().map(Into::into).collect(),
        AnalysisError::IllConditioned { reason } => vec![Problem::new(field, Value::Null, reason)],
        AnalysisError::Stopped => vec![Problem::new(
            field,
            Value::Null,
            "stopped before it finished",
        )],
    }
}
