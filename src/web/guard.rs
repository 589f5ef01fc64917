//! What a request must be before any handler sees it: HTTP/1.1 names its host, and a body sent to
//! the API is JSON. A plain cross-site form (text/plain, form-urlencoded, multipart) can then
//! neither save a configuration nor run a computation for a page the visitor happens to open.

use axum::extract::Request;
use axum::http::{Method, StatusCode, Version, header};
use axum::middleware::Next;
use axum::response::Response;

use super::error::error_response;

pub async fn check(req: Request, next: Next) -> Response {
    if req.version() == Version::HTTP_11 && !req.headers().contains_key(header::HOST) {
        return error_response(
            StatusCode::BAD_REQUEST,
            "an HTTP/1.1 request must name its host (the Host header)",
        );
    }
    let sends_body = matches!(*req.method(), Method::POST | Method::PUT | Method::PATCH);
    if sends_body && req.uri().path().starts_with("/api/") && !is_json(&req) {
        let given = req
            .headers()
            .get(header::CONTENT_TYPE)
            .and_then(|v| v.to_str().ok())
            .unwrap_or("none");
        return error_response(
            StatusCode::UNSUPPORTED_MEDIA_TYPE,
            format!("the body must be sent as Content-Type: application/json (not {given})"),
        );
    }
    next.run(req).await
}

/// `application/json`, with parameters (`; charset=utf-8`) or without.
fn is_json(req: &Request) -> bool {
    req.headers()
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.split(';').next())
        .is_some_and(|t| t.trim().eq_ignore_ascii_case("application/json"))
}
