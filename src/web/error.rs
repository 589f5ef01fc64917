//! `HttpError`: every way a call to the server fails, mapped once to a status and the core's one
//! JSON error shape `{"error": "...", "fields": [{"field", "value", "reason"}]}`.

use axum::Json;
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};

use stirling_lab::api::{ApiError, ErrorBody};

#[derive(Debug)]
pub enum HttpError {
    /// What the core says of the request.
    Api(ApiError),
    /// No such route or resource (404).
    NotFound(String),
    /// The store cannot answer now (503); the cause is logged, not shown.
    Unavailable,
}

impl HttpError {
    pub fn storage(e: crate::store::StoreError) -> Self {
        tracing::error!(error = %e, "store failure");
        HttpError::Unavailable
    }
}

impl From<ApiError> for HttpError {
    fn from(e: ApiError) -> Self {
        HttpError::Api(e)
    }
}

/// A status and the error body, as every error response of the server is written.
pub fn error_response(status: StatusCode, error: impl Into<String>) -> Response {
    (
        status,
        Json(ErrorBody {
            error: error.into(),
            fields: Vec::new(),
        }),
    )
        .into_response()
}

/// A JSON 503 with `Retry-After`: the server cannot do it now, but may in a moment.
pub fn unavailable(error: impl Into<String>) -> Response {
    let mut r = error_response(StatusCode::SERVICE_UNAVAILABLE, error);
    r.headers_mut().insert(
        axum::http::header::RETRY_AFTER,
        axum::http::HeaderValue::from_static(RETRY_AFTER_SECS),
    );
    r
}

/// What a 503 asks the client to wait, seconds.
pub const RETRY_AFTER_SECS: &str = "1";

impl IntoResponse for HttpError {
    fn into_response(self) -> Response {
        match self {
            HttpError::Api(e) => {
                let status = StatusCode::from_u16(e.status()).unwrap_or(StatusCode::BAD_REQUEST);
                (status, Json(e.body())).into_response()
            }
            HttpError::NotFound(what) => error_response(StatusCode::NOT_FOUND, what),
            HttpError::Unavailable => {
                unavailable("saved configurations are unavailable right now; try again")
            }
        }
    }
}
