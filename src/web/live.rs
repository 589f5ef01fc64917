//! Live sessions over HTTP: start one, publish to it with the presenter token, follow it as a
//! server-sent event stream, end it. What a state may hold is the core's to check
//! (`api::live`); the sessions are `crate::live`'s.

use axum::Json;
use axum::body::Bytes;
use axum::extract::{Path, State};
use axum::http::{HeaderMap, HeaderValue, StatusCode, header};
use axum::response::sse::{Event, KeepAlive, Sse};
use axum::response::{IntoResponse, Response};
use futures_util::Stream;
use std::convert::Infallible;
use std::sync::Arc;

use super::AppState;
use super::error::{error_response, unavailable};
use super::guard::JsonBody;
use crate::live::{Live, LiveError, RECONNECT, Snapshot, Started, Status};
use stirling_lab::api::live::{
    CheckedState, LiveState, STATE_MAX_BYTES, check, initial, too_large,
};
use stirling_lab::api::{self, ApiError, ErrorBody};

impl IntoResponse for LiveError {
    fn into_response(self) -> Response {
        match self {
            LiveError::NotFound => {
                error_response(StatusCode::NOT_FOUND, "no live session has this code")
            }
            LiveError::Ended(why) => error_response(
                StatusCode::NOT_FOUND,
                format!("this live session has ended ({why})"),
            ),
            LiveError::NoToken => {
                let mut r = error_response(
                    StatusCode::UNAUTHORIZED,
                    "publishing to or ending a live session needs its presenter token (Authorization: Bearer …)",
                );
                r.headers_mut()
                    .insert(header::WWW_AUTHENTICATE, HeaderValue::from_static("Bearer"));
                r
            }
            LiveError::WrongToken => error_response(
                StatusCode::FORBIDDEN,
                "this presenter token is not this live session's",
            ),
            LiveError::Conflict(why) => error_response(StatusCode::CONFLICT, why),
            LiveError::Unknown(what) => error_response(StatusCode::NOT_FOUND, what),
            LiveError::Invalid(e) => super::error::HttpError::from(e).into_response(),
            LiveError::TooFast(secs) => {
                let mut r = error_response(
                    StatusCode::TOO_MANY_REQUESTS,
                    format!(
                        "this follower answers faster than {} answers in 10 s; wait {secs} s",
                        crate::live::ANSWER_RATE
                    ),
                );
                if let Ok(v) = HeaderValue::from_str(&secs.to_string()) {
                    r.headers_mut().insert(header::RETRY_AFTER, v);
                }
                r
            }
            LiveError::Full(what) => unavailable(format!(
                "the server has as many {what} as it takes right now; try again later"
            )),
            LiveError::Store(e) => {
                tracing::error!(error = %e, "live store failure");
                unavailable("live sessions are unavailable right now; try again")
            }
        }
    }
}

/// The body checked by the core as a live state (the size first); parameters left out are the
/// preset's.
fn state_of(body: &Bytes) -> Result<CheckedState, Response> {
    if let Some(p) = too_large(body.len()) {
        let mut r = (
            StatusCode::PAYLOAD_TOO_LARGE,
            Json(ErrorBody {
                error: format!(
                    "the body is larger than the {STATE_MAX_BYTES} bytes a live state may be"
                ),
                fields: vec![p],
            }),
        )
            .into_response();
        r.headers_mut()
            .insert(header::CONNECTION, HeaderValue::from_static("close"));
        return Err(r);
    }
    let value = api::decode::json_object(body)
        .map_err(|e: ApiError| super::error::HttpError::from(e).into_response())?;
    check(value).map_err(|e| super::error::HttpError::from(e).into_response())
}

/// A state naming a lesson's step, refused (422, naming `lesson.id` or `lesson.step`) unless the
/// lesson is stored and has that step.
async fn lesson_ok(state: &AppState, checked: &CheckedState) -> Result<(), Response> {
    let Some(at) = &checked.lesson else {
        return Ok(());
    };
    let steps = super::lessons::find(state, &at.id)
        .await
        .map_err(IntoResponse::into_response)?
        .map(|l| l.lesson.steps.len());
    let problem = match steps {
        None => api::error::Problem::new(
            "lesson.id",
            serde_json::Value::from(at.id.as_str()),
            "no lesson has this id",
        ),
        Some(n) if at.step >= n => api::error::Problem::new(
            "lesson.step",
            serde_json::Value::from(at.step),
            format!("the lesson has {n} steps (from 0)"),
        ),
        Some(_) => return Ok(()),
    };
    Err(super::error::HttpError::from(ApiError::Invalid(vec![problem])).into_response())
}

/// The presenter token, or the 401 that asks for it: who may act is settled before what is sent
/// is read.
pub(super) fn presenter(headers: &HeaderMap) -> Result<&str, Response> {
    bearer(headers).ok_or_else(|| LiveError::NoToken.into_response())
}

/// The presenter token of `Authorization: Bearer …`, if sent.
pub(super) fn bearer(headers: &HeaderMap) -> Option<&str> {
    let v = headers.get(header::AUTHORIZATION)?.to_str().ok()?;
    let (scheme, token) = v.split_once(' ')?;
    scheme
        .eq_ignore_ascii_case("bearer")
        .then(|| token.trim())
        .filter(|t| !t.is_empty())
}

#[utoipa::path(post, path = "/api/live", tag = "live",
    request_body(content = Option<LiveState>, description = "The state to start with (optional: an empty body or `null` starts with the default preset)"),
    responses(
        (status = 201, description = "Started: the code, the presenter token (keep it: only it may publish) and the followers' link", body = Started),
        (status = 400, description = "Malformed JSON", body = ErrorBody),
        (status = 413, description = "A state larger than 16 KiB", body = ErrorBody),
        (status = 422, description = "Unknown or invalid fields, each named", body = ErrorBody),
        (status = 503, description = "Too many sessions now, or the store cannot answer", body = ErrorBody),
    ))]
pub async fn start(State(state): State<AppState>, JsonBody(body): JsonBody) -> Response {
    // No body, or `null` (the document's `Option<LiveState>`): the default state.
    let first = if body.is_empty() || body.trim_ascii() == b"null" {
        initial()
    } else {
        match state_of(&body) {
            Ok(s) => s,
            Err(r) => return r,
        }
    };
    if let Err(r) = lesson_ok(&state, &first).await {
        return r;
    }
    match state.live.create(&first).await {
        Ok(started) => (
            StatusCode::CREATED,
            [(header::LOCATION, started.url.clone())],
            Json(started),
        )
            .into_response(),
        Err(e) => e.into_response(),
    }
}

#[utoipa::path(put, path = "/api/live/{code}", tag = "live",
    params(("code" = String, Path, description = "The session's code, in any case, with or without the hyphen")),
    request_body = LiveState,
    security(("presenter_token" = [])),
    responses(
        (status = 204, description = "Published: every follower gets it"),
        (status = 400, description = "Malformed JSON", body = ErrorBody),
        (status = 401, description = "No presenter token", body = ErrorBody),
        (status = 403, description = "Not this session's presenter token", body = ErrorBody),
        (status = 404, description = "No session has this code, or it has ended", body = ErrorBody),
        (status = 413, description = "A state larger than 16 KiB", body = ErrorBody),
        (status = 422, description = "Unknown or invalid fields, each named", body = ErrorBody),
        (status = 503, description = "The store cannot answer now", body = ErrorBody),
    ))]
pub async fn publish(
    State(state): State<AppState>,
    Path(code): Path<String>,
    headers: HeaderMap,
    JsonBody(body): JsonBody,
) -> Response {
    let token = match presenter(&headers) {
        Ok(t) => Some(t),
        Err(r) => return r,
    };
    let checked = match state_of(&body) {
        Ok(s) => s,
        Err(r) => return r,
    };
    if let Err(r) = lesson_ok(&state, &checked).await {
        return r;
    }
    match state.live.publish(&code, token, &checked).await {
        Ok(()) => StatusCode::NO_CONTENT.into_response(),
        Err(e) => e.into_response(),
    }
}

#[utoipa::path(delete, path = "/api/live/{code}", tag = "live",
    params(("code" = String, Path, description = "The session's code")),
    security(("presenter_token" = [])),
    responses(
        (status = 204, description = "Ended: every follower is told"),
        (status = 401, description = "No presenter token", body = ErrorBody),
        (status = 403, description = "Not this session's presenter token", body = ErrorBody),
        (status = 404, description = "No session has this code, or it has ended", body = ErrorBody),
        (status = 503, description = "The store cannot answer now", body = ErrorBody),
    ))]
pub async fn end(
    State(state): State<AppState>,
    Path(code): Path<String>,
    headers: HeaderMap,
) -> Response {
    match state.live.end(&code, bearer(&headers)).await {
        Ok(()) => StatusCode::NO_CONTENT.into_response(),
        Err(e) => e.into_response(),
    }
}

#[utoipa::path(get, path = "/api/live/{code}", tag = "live",
    params(("code" = String, Path, description = "The session's code")),
    responses(
        (status = 200, description = "The session now: followers, the latest state, whether it ended", body = Status),
        (status = 404, description = "No session has this code", body = ErrorBody),
        (status = 503, description = "The store cannot answer now", body = ErrorBody),
    ))]
pub async fn status(State(state): State<AppState>, Path(code): Path<String>) -> Response {
    match state.live.status(&code).await {
        Ok(s) => Json(s).into_response(),
        Err(e) => e.into_response(),
    }
}

/// The events that bring a follower who has seen `sent` (the state and question it was sent
/// last) up to `s`: the state if it changed, then the question (`question`, or `reveal` once its
/// answer is shown) if it changed; or `end`.
fn events_of(s: &Snapshot, sent: &mut Sent, first: bool) -> Vec<Event> {
    let retry = |e: Event, i: usize| {
        if first && i == 0 {
            e.retry(RECONNECT)
        } else {
            e
        }
    };
    if let Some(why) = &s.ended {
        let e = Event::default()
            .event("end")
            .data(serde_json::json!({ "reason": why }).to_string());
        return vec![retry(e, 0)];
    }
    let mut out = Vec::new();
    if sent.state.as_deref() != Some(&*s.state) {
        sent.state = Some(s.state.clone());
        out.push(
            Event::default()
                .event("state")
                .id(s.seq.to_string())
                .data(&*s.state),
        );
    }
    if let Some((q, revealed)) = &s.question
        && sent.question.as_deref() != Some(&**q)
    {
        sent.question = Some(q.clone());
        out.push(
            Event::default()
                .event(if *revealed { "reveal" } else { "question" })
                .id(s.seq.to_string())
                .data(&**q),
        );
    }
    out.into_iter()
        .enumerate()
        .map(|(i, e)| retry(e, i))
        .collect()
}

/// What a follower's stream has sent of the state and the question.
#[derive(Default)]
struct Sent {
    state: Option<std::sync::Arc<str>>,
    question: Option<std::sync::Arc<str>>,
}

/// A follower's stream: the latest state first (unless `Last-Event-ID` says it has it), then each
/// newer one as it comes — skipping any published while this follower was not reading — and
/// `end` when the session ends. It stops when the server does (the page reconnects).
fn stream(
    live: Arc<Live>,
    rx: tokio::sync::watch::Receiver<Arc<Snapshot>>,
    guard: crate::live::Following,
    last_id: Option<u64>,
) -> impl Stream<Item = Result<Event, Infallible>> {
    struct S {
        rx: tokio::sync::watch::Receiver<Arc<Snapshot>>,
        closing: tokio::sync::watch::Receiver<bool>,
        _guard: crate::live::Following,
        first: Option<Option<u64>>,
        sent: Sent,
        queue: std::collections::VecDeque<Event>,
        done: bool,
    }
    let s = S {
        rx,
        closing: live.closing(),
        _guard: guard,
        first: Some(last_id),
        sent: Sent::default(),
        queue: Default::default(),
        done: false,
    };
    futures_util::stream::unfold(s, |mut s| async move {
        loop {
            if let Some(e) = s.queue.pop_front() {
                return Some((Ok(e), s));
            }
            if s.done || *s.closing.borrow() {
                return None;
            }
            if let Some(last_id) = s.first.take() {
                let snap = s.rx.borrow_and_update().clone();
                if snap.ended.is_some() || last_id != Some(snap.seq) {
                    s.done = snap.ended.is_some();
                    s.queue.extend(events_of(&snap, &mut s.sent, true));
                } else {
                    // Up to date: what it has is what is now.
                    s.sent.state = Some(snap.state.clone());
                    s.sent.question = snap.question.as_ref().map(|(q, _)| q.clone());
                }
                continue;
            }
            tokio::select! {
                changed = s.rx.changed() => {
                    changed.ok()?;
                    let snap = s.rx.borrow_and_update().clone();
                    s.done = snap.ended.is_some();
                    s.queue.extend(events_of(&snap, &mut s.sent, false));
                }
                _ = s.closing.changed() => return None,
            }
        }
    })
}

/// One event of a follower's stream as `text/event-stream` frames it (the stream's wire format:
/// the server writes these with axum's `Event`, nothing parses them into this type).
#[derive(utoipa::ToSchema)]
#[allow(dead_code)]
struct StreamEvent {
    /// `state` (a state published), `question` (a question asked, or closed), `reveal` (its
    /// answer shown) or `end` (the session ended).
    event: StreamEventKind,
    /// The session's number after this change (not on `end`).
    id: Option<String>,
    /// A `state` event: the state as JSON (`CheckedState`); `question` and `reveal`: the question
    /// as JSON (`Asked`: `reveal`'s with its answer); an `end` event: `{"reason": …}`.
    data: String,
    /// Milliseconds a client waits before reconnecting (on the first event).
    #[schema(minimum = 0)]
    retry: Option<u64>,
}

#[derive(utoipa::ToSchema)]
#[allow(dead_code)]
#[schema(rename_all = "snake_case")]
enum StreamEventKind {
    State,
    Question,
    Reveal,
    End,
}

#[utoipa::path(get, path = "/api/live/{code}/events", tag = "live",
    params(
        ("code" = String, Path, description = "The session's code"),
        ("Last-Event-ID" = Option<String>, Header, description = "The `id` of the last state received (a reconnecting client): it is not sent again if still the latest"),
    ),
    responses(
        (status = 200, description = "`text/event-stream`: `state` events (id = the session's number, data = the state as JSON), the latest first and then each newer one (a slow reader skips to the newest); `question` when a question is asked or closed and `reveal` when its answer is shown (data: the question as JSON, the latest first to a late joiner); `end` when the session ends (data: a JSON object `{\"reason\": …}`, why it ended); a comment line as a heartbeat every 15 s", content_type = "text/event-stream", body = StreamEvent),
        (status = 404, description = "No session has this code", body = ErrorBody),
        (status = 503, description = "Too many followers now, or the store cannot answer", body = ErrorBody),
    ))]
pub async fn events(
    State(state): State<AppState>,
    Path(code): Path<String>,
    headers: HeaderMap,
) -> Response {
    let last_id = headers
        .get("last-event-id")
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.trim().parse::<u64>().ok());
    match state.live.follow(&code).await {
        Ok((rx, guard)) => {
            let heartbeat = state.live.options().heartbeat;
            let mut r = Sse::new(stream(state.live.clone(), rx, guard, last_id))
                .keep_alive(KeepAlive::new().interval(heartbeat).text("heartbeat"))
                .into_response();
            // No proxy may hold the stream back to buffer it.
            r.headers_mut()
                .insert("x-accel-buffering", HeaderValue::from_static("no"));
            r.headers_mut()
                .insert(header::CACHE_CONTROL, HeaderValue::from_static("no-store"));
            r
        }
        Err(e) => e.into_response(),
    }
}
