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

/// Every error response in the one JSON shape: the framework's own (a body over the limit, a
/// method a route does not take, a path that is not UTF-8, the request timeout, a panic) arrive
/// as plain text or empty, and are rewritten here, once, with a sentence that says what happened.
/// Pages keep their HTML.
pub async fn json_errors(
    axum::extract::State(timeout): axum::extract::State<std::time::Duration>,
    req: axum::extract::Request,
    next: axum::middleware::Next,
) -> Response {
    let method = req.method().clone();
    let res = next.run(req).await;
    let status = res.status();
    let kind = res
        .headers()
        .get(axum::http::header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .unwrap_or("");
    if !(status.is_client_error() || status.is_server_error())
        || kind.starts_with("application/json")
        || kind.starts_with("text/html")
    {
        return res;
    }
    let encoded = res
        .headers()
        .contains_key(axum::http::header::CONTENT_ENCODING);
    let (parts, body) = res.into_parts();
    let text = if encoded {
        String::new()
    } else {
        axum::body::to_bytes(body, 4096)
            .await
            .map(|b| String::from_utf8_lossy(&b).trim().to_string())
            .unwrap_or_default()
    };
    let error = match status {
        StatusCode::PAYLOAD_TOO_LARGE => format!(
            "the body is larger than the {} KiB the server takes",
            super::BODY_LIMIT / 1024
        ),
        StatusCode::REQUEST_TIMEOUT => format!(
            "the request took longer than the server's {} s, and its work was stopped; ask for less (fewer points, a shorter run)",
            timeout.as_secs_f64()
        ),
        StatusCode::METHOD_NOT_ALLOWED => {
            format!("{method} is not taken here (the Allow header lists what is)")
        }
        StatusCode::INTERNAL_SERVER_ERROR => "internal error".to_string(),
        _ if !text.is_empty() => text,
        _ => status
            .canonical_reason()
            .unwrap_or("error")
            .to_ascii_lowercase(),
    };
    let mut out = error_response(status, error);
    for name in [axum::http::header::ALLOW, axum::http::header::RETRY_AFTER] {
        if let Some(v) = parts.headers.get(&name) {
            out.headers_mut().insert(name, v.clone());
        }
    }
    out
}

/// The connection as hyper writes to it, with one change: the answers hyper sends by itself for a
/// request it cannot parse — 400 (a malformed request line or header), 414 (an address over
/// 64 KiB), 431 (headers too large), each with an empty body before it closes the connection —
/// go out with the JSON error shape instead. Everything else passes through untouched.
pub struct JsonParseErrors<T> {
    inner: T,
    /// A rewritten answer still being written, how much of it is out, and the length hyper gave.
    pending: Option<(Vec<u8>, usize, usize)>,
}

impl<T> JsonParseErrors<T> {
    pub fn new(inner: T) -> Self {
        JsonParseErrors {
            inner,
            pending: None,
        }
    }
}

/// hyper's own answer to an unparsable request, as JSON; `None` for anything else.
fn parse_error_as_json(buf: &[u8]) -> Option<Vec<u8>> {
    let head = std::str::from_utf8(buf).ok()?;
    let status = head.strip_prefix("HTTP/1.1 ")?.get(..3)?;
    let error = match status {
        "400" => "the request is not valid HTTP (its method, address, a header or the version)",
        "414" => "the address is longer than the 64 KiB the server reads",
        "431" => "the request's headers are larger than the server reads",
        _ => return None,
    };
    let lower = head.to_ascii_lowercase();
    let automatic = head.ends_with("\r\n\r\n")
        && lower.contains("\r\ncontent-length: 0\r\n")
        && !lower.contains("\r\ncontent-type:");
    if !automatic {
        return None;
    }
    let reason = head.lines().next()?.strip_prefix("HTTP/1.1 ")?;
    let body = serde_json::to_string(&ErrorBody {
        error: error.into(),
        fields: Vec::new(),
    })
    .expect("an error body serializes");
    Some(
        format!(
            "HTTP/1.1 {reason}\r\ncontent-type: application/json\r\nconnection: close\r\ncontent-length: {}\r\n\r\n{body}",
            body.len()
        )
        .into_bytes(),
    )
}

impl<T: tokio::io::AsyncRead + Unpin> tokio::io::AsyncRead for JsonParseErrors<T> {
    fn poll_read(
        mut self: std::pin::Pin<&mut Self>,
        cx: &mut std::task::Context<'_>,
        buf: &mut tokio::io::ReadBuf<'_>,
    ) -> std::task::Poll<std::io::Result<()>> {
        std::pin::Pin::new(&mut self.inner).poll_read(cx, buf)
    }
}

impl<T: tokio::io::AsyncWrite + Unpin> tokio::io::AsyncWrite for JsonParseErrors<T> {
    fn poll_write(
        mut self: std::pin::Pin<&mut Self>,
        cx: &mut std::task::Context<'_>,
        buf: &[u8],
    ) -> std::task::Poll<std::io::Result<usize>> {
        use std::task::Poll;
        let this = &mut *self;
        if this.pending.is_none()
            && let Some(json) = parse_error_as_json(buf)
        {
            this.pending = Some((json, 0, buf.len()));
        }
        let Some((json, done, given)) = this.pending.as_mut() else {
            return std::pin::Pin::new(&mut this.inner).poll_write(cx, buf);
        };
        while *done < json.len() {
            match std::pin::Pin::new(&mut this.inner).poll_write(cx, &json[*done..]) {
                Poll::Ready(Ok(n)) => *done += n,
                other => return other,
            }
        }
        let given = *given;
        this.pending = None;
        Poll::Ready(Ok(given))
    }

    fn poll_flush(
        mut self: std::pin::Pin<&mut Self>,
        cx: &mut std::task::Context<'_>,
    ) -> std::task::Poll<std::io::Result<()>> {
        std::pin::Pin::new(&mut self.inner).poll_flush(cx)
    }

    fn poll_shutdown(
        mut self: std::pin::Pin<&mut Self>,
        cx: &mut std::task::Context<'_>,
    ) -> std::task::Poll<std::io::Result<()>> {
        std::pin::Pin::new(&mut self.inner).poll_shutdown(cx)
    }
}
