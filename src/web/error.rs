//! `ApiError`: every way an API call fails, mapped once to a status and the one JSON error shape
//! `{"error": "...", "fields": [{"field", "value", "reason"}]}`.

use axum::Json;
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use serde::Serialize;
use serde_json::Value;
use utoipa::ToSchema;

use stirling_lab::analysis::AnalysisError;
use stirling_lab::model::FieldError;

#[derive(Debug)]
pub enum ApiError {
    /// The body is not JSON, or not a JSON object (400).
    BadRequest(String),
    /// Some fields are unknown or invalid (422).
    Invalid(Vec<ApiFieldError>),
    /// Valid input that double precision cannot resolve (422).
    IllConditioned(String),
    /// No such route or resource (404).
    NotFound(String),
    /// The store cannot answer now (503); the cause is logged, not shown.
    Unavailable,
}

impl ApiError {
    pub fn storage(e: crate::store::StoreError) -> Self {
        tracing::error!(error = %e, "store failure");
        ApiError::Unavailable
    }
}

/// One refused field. `value` is what the client sent, as JSON.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct ApiFieldError {
    pub field: String,
    /// Any JSON value: what was sent.
    #[schema(value_type = Value)]
    pub value: Value,
    pub reason: String,
}

impl ApiFieldError {
    pub fn new(field: impl Into<String>, value: Value, reason: impl Into<String>) -> Self {
        ApiFieldError {
            field: field.into(),
            value,
            reason: reason.into(),
        }
    }
}

impl From<FieldError> for ApiFieldError {
    fn from(e: FieldError) -> Self {
        // JSON has no NaN or infinity: such a value is shown as text.
        let value = serde_json::Number::from_f64(e.value)
            .map(Value::Number)
            .unwrap_or_else(|| Value::String(e.value.to_string()));
        ApiFieldError::new(e.field, value, e.reason)
    }
}

/// The error body of every failing API call.
#[derive(Debug, Serialize, ToSchema)]
pub struct ErrorBody {
    pub error: String,
    pub fields: Vec<ApiFieldError>,
}

impl From<AnalysisError> for ApiError {
    fn from(e: AnalysisError) -> Self {
        match e {
            AnalysisError::Invalid { fields } => {
                ApiError::Invalid(fields.into_iter().map(Into::into).collect())
            }
            AnalysisError::IllConditioned { reason } => ApiError::IllConditioned(reason),
        }
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let (status, error, fields) = match self {
            ApiError::BadRequest(msg) => (StatusCode::BAD_REQUEST, msg, Vec::new()),
            ApiError::Invalid(fields) => {
                let names: Vec<&str> = fields.iter().map(|f| f.field.as_str()).collect();
                let msg = format!("invalid input: {}", names.join(", "));
                (StatusCode::UNPROCESSABLE_ENTITY, msg, fields)
            }
            ApiError::IllConditioned(reason) => (
                StatusCode::UNPROCESSABLE_ENTITY,
                format!("numerically ill-conditioned: {reason}"),
                Vec::new(),
            ),
            ApiError::NotFound(what) => (StatusCode::NOT_FOUND, what, Vec::new()),
            ApiError::Unavailable => (
                StatusCode::SERVICE_UNAVAILABLE,
                "saved configurations are unavailable right now; try again".into(),
                Vec::new(),
            ),
        };
        (status, Json(ErrorBody { error, fields })).into_response()
    }
}
