//! What a request must be before a handler sees it: HTTP/1.1 names its host, and a body sent to
//! the API is JSON (the `JsonBody` extractor, so a method a route does not take is still a 405).
//! A plain cross-site form (text/plain, form-urlencoded, multipart) can then neither save a
//! configuration nor run a computation for a page the visitor happens to open.

use axum::body::Bytes;
use axum::extract::{FromRequest, Request};
use axum::http::{StatusCode, Version, header};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};

use super::error::error_response;

pub async fn check(req: Request, next: Next) -> Response {
    if req.version() == Version::HTTP_11 && !req.headers().contains_key(header::HOST) {
        return error_response(
            StatusCode::BAD_REQUEST,
            "an HTTP/1.1 request must name its host (the Host header)",
        );
    }
    next.run(req).await
}

/// A request body sent as `application/json` (with parameters or without), as bytes for the
/// core to read; any other content type is a 415. No body at all needs no content type (it
/// carries nothing a form could forge): the handler reads it as empty.
pub struct JsonBody(pub Bytes);

impl<S: Send + Sync> FromRequest<S> for JsonBody {
    type Rejection = Response;

    async fn from_request(req: Request, state: &S) -> Result<Self, Response> {
        let given = req
            .headers()
            .get(header::CONTENT_TYPE)
            .and_then(|v| v.to_str().ok())
            .map(str::to_string);
        let json = given.as_deref().is_some_and(|g| {
            g.split(';')
                .next()
                .is_some_and(|t| t.trim().eq_ignore_ascii_case("application/json"))
        });
        let body = Bytes::from_request(req, state)
            .await
            .map_err(IntoResponse::into_response)?;
        if json || (given.is_none() && body.is_empty()) {
            return Ok(JsonBody(body));
        }
        Err(error_response(
            StatusCode::UNSUPPORTED_MEDIA_TYPE,
            format!(
                "the body must be sent as Content-Type: application/json (not {})",
                given.as_deref().unwrap_or("none")
            ),
        ))
    }
}
