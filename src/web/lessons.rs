//! Lessons over HTTP — save (immutable, a new id each time), read by id, check an exported file,
//! and the dashboard presenting one at `/l/{id}`; nothing lists them — and a live session's
//! questions: a follower's identity to answer with, asking, answering, the count, closing and
//! revealing. What a lesson, a question and an answer may hold is the core's (`api::lesson`);
//! the sessions are `crate::live`'s.

use axum::Json;
use axum::extract::{Path, State};
use axum::http::{HeaderMap, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::Serialize;
use utoipa::ToSchema;

use super::AppState;
use super::error::HttpError;
use super::guard::JsonBody;
use super::live::{bearer, presenter};
use crate::live::Tally;
use stirling_lab::api::lesson::{self, Lesson, LessonRequest, QuestionRequest};
use stirling_lab::api::{self, ErrorBody};

#[derive(Serialize, ToSchema)]
pub struct SavedLesson {
    pub id: String,
    /// The lesson's link: the dashboard at its first step.
    pub url: String,
}

/// A lesson as stored, with its id.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct StoredLesson {
    pub id: String,
    #[serde(flatten)]
    pub lesson: Lesson,
    /// RFC 3339, UTC.
    pub created_at: String,
}

#[utoipa::path(post, path = "/api/lessons", tag = "lessons",
    request_body = LessonRequest,
    responses(
        (status = 201, description = "Saved under a new id", body = SavedLesson),
        (status = 400, description = "Malformed JSON", body = ErrorBody),
        (status = 422, description = "Unknown or invalid fields, each named (a step's as `steps[i].…`)", body = ErrorBody),
        (status = 503, description = "The store cannot answer now", body = ErrorBody),
    ))]
pub async fn save(
    State(state): State<AppState>,
    JsonBody(body): JsonBody,
) -> Result<Response, HttpError> {
    let l = lesson::check(api::decode::json_object(&body)?)?;
    let json = serde_json::to_string(&l).expect("a lesson serializes");
    let row = state
        .store
        .lesson_save(&l.title, &json)
        .await
        .map_err(HttpError::storage)?;
    let url = format!("/l/{}", row.id);
    Ok((
        StatusCode::CREATED,
        [(header::LOCATION, url.clone())],
        Json(SavedLesson { id: row.id, url }),
    )
        .into_response())
}

#[utoipa::path(post, path = "/api/lessons/check", tag = "lessons",
    request_body = LessonRequest,
    responses(
        (status = 200, description = "The lesson is valid; nothing is stored", body = Lesson),
        (status = 400, description = "Malformed JSON", body = ErrorBody),
        (status = 422, description = "Unknown or invalid fields, each named", body = ErrorBody),
    ))]
pub async fn check(JsonBody(body): JsonBody) -> Result<Json<Lesson>, HttpError> {
    Ok(Json(lesson::check(api::decode::json_object(&body)?)?))
}

/// The lesson with `id`, or `None` (a malformed id is simply not found).
pub async fn find(state: &AppState, id: &str) -> Result<Option<StoredLesson>, HttpError> {
    if !crate::store::looks_like_id(id) {
        return Ok(None);
    }
    let Some(row) = state
        .store
        .lesson_get(id)
        .await
        .map_err(HttpError::storage)?
    else {
        return Ok(None);
    };
    let lesson = serde_json::from_str(&row.body).map_err(|e| {
        HttpError::storage(crate::store::StoreError::Corrupt(format!(
            "lesson {id}: {e}"
        )))
    })?;
    Ok(Some(StoredLesson {
        id: row.id,
        lesson,
        created_at: row.created_at,
    }))
}

#[utoipa::path(get, path = "/api/lessons/{id}", tag = "lessons",
    params(("id" = String, Path, description = "The id a save returned")),
    responses(
        (status = 200, description = "The lesson", body = StoredLesson),
        (status = 404, description = "No lesson has this id", body = ErrorBody),
        (status = 503, description = "The store cannot answer now", body = ErrorBody),
    ))]
pub async fn get(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Json<StoredLesson>, HttpError> {
    find(&state, &id)
        .await?
        .map(Json)
        .ok_or_else(|| HttpError::NotFound("no lesson has this id".into()))
}

#[derive(Serialize, ToSchema)]
pub struct Answerer {
    /// Keep it (a phone keeps it in its storage): answers are sent under it, and a second answer
    /// replaces the first.
    pub follower_id: String,
}

#[utoipa::path(post, path = "/api/live/{code}/followers", tag = "live",
    params(("code" = String, Path, description = "The session's code")),
    responses(
        (status = 201, description = "A follower's identity, to answer questions with", body = Answerer),
        (status = 404, description = "No session has this code, or it has ended", body = ErrorBody),
        (status = 409, description = "The session has as many answering followers as it takes (5,000)", body = ErrorBody),
        (status = 503, description = "The store cannot answer now", body = ErrorBody),
    ))]
pub async fn follower(State(state): State<AppState>, Path(code): Path<String>) -> Response {
    match state.live.answerer(&code).await {
        Ok(follower_id) => (StatusCode::CREATED, Json(Answerer { follower_id })).into_response(),
        Err(e) => e.into_response(),
    }
}

#[derive(Serialize, ToSchema)]
pub struct AskedId {
    pub question_id: String,
}

#[utoipa::path(post, path = "/api/live/{code}/questions", tag = "live",
    params(("code" = String, Path, description = "The session's code")),
    request_body = QuestionRequest,
    security(("presenter_token" = [])),
    responses(
        (status = 201, description = "Asked: every follower gets a `question` event", body = AskedId),
        (status = 400, description = "Malformed JSON", body = ErrorBody),
        (status = 401, description = "No presenter token", body = ErrorBody),
        (status = 403, description = "Not this session's presenter token", body = ErrorBody),
        (status = 404, description = "No session has this code, or it has ended", body = ErrorBody),
        (status = 409, description = "The session has asked its 200 questions", body = ErrorBody),
        (status = 422, description = "Unknown or invalid fields, each named (a computed answer the engine shown has not: `answer.computed`)", body = ErrorBody),
        (status = 503, description = "The store cannot answer now", body = ErrorBody),
    ))]
pub async fn ask(
    State(state): State<AppState>,
    Path(code): Path<String>,
    headers: HeaderMap,
    JsonBody(body): JsonBody,
) -> Response {
    let token = match presenter(&headers) {
        Ok(t) => Some(t),
        Err(r) => return r,
    };
    let q = match api::decode::json_object(&body).and_then(lesson::check_question) {
        Ok(q) => q,
        Err(e) => return HttpError::from(e).into_response(),
    };
    match state.live.ask(&code, token, q).await {
        Ok(question_id) => (StatusCode::CREATED, Json(AskedId { question_id })).into_response(),
        Err(e) => e.into_response(),
    }
}

#[utoipa::path(put, path = "/api/live/{code}/questions/{qid}/answers/{follower_id}", tag = "live",
    params(
        ("code" = String, Path, description = "The session's code"),
        ("qid" = String, Path, description = "The question's id"),
        ("follower_id" = String, Path, description = "The id `POST /api/live/{code}/followers` gave this follower"),
    ),
    request_body = lesson::Answer,
    responses(
        (status = 204, description = "Recorded (a second answer replaces the first)"),
        (status = 400, description = "Malformed JSON", body = ErrorBody),
        (status = 404, description = "No session has this code (or it ended), no question or follower of it has this id", body = ErrorBody),
        (status = 409, description = "The question is closed", body = ErrorBody),
        (status = 422, description = "Not an answer to this question: the field named", body = ErrorBody),
        (status = 429, description = "This follower sent more than 10 answers in 10 s (Retry-After says when to try again)", body = ErrorBody),
        (status = 503, description = "The store cannot answer now", body = ErrorBody),
    ))]
pub async fn answer(
    State(state): State<AppState>,
    Path((code, qid, follower_id)): Path<(String, String, String)>,
    JsonBody(body): JsonBody,
) -> Response {
    let value = match api::decode::json_object(&body) {
        Ok(v) => v,
        Err(e) => return HttpError::from(e).into_response(),
    };
    match state.live.answer(&code, &qid, &follower_id, value).await {
        Ok(()) => StatusCode::NO_CONTENT.into_response(),
        Err(e) => e.into_response(),
    }
}

#[utoipa::path(get, path = "/api/live/{code}/questions/{qid}", tag = "live",
    params(
        ("code" = String, Path, description = "The session's code"),
        ("qid" = String, Path, description = "The question's id"),
    ),
    security(("presenter_token" = [])),
    responses(
        (status = 200, description = "How the class answered: the count, the tally (choices) or the histogram (numbers), the answer", body = Tally),
        (status = 401, description = "No presenter token", body = ErrorBody),
        (status = 403, description = "Not this session's presenter token", body = ErrorBody),
        (status = 404, description = "No session has this code, or no question of it this id", body = ErrorBody),
        (status = 503, description = "The store cannot answer now", body = ErrorBody),
    ))]
pub async fn tally(
    State(state): State<AppState>,
    Path((code, qid)): Path<(String, String)>,
    headers: HeaderMap,
) -> Response {
    match state.live.tally(&code, bearer(&headers), &qid).await {
        Ok(t) => {
            let mut r = Json(t).into_response();
            r.headers_mut().insert(
                header::CACHE_CONTROL,
                axum::http::HeaderValue::from_static("no-store"),
            );
            r
        }
        Err(e) => e.into_response(),
    }
}

async fn settle(
    state: AppState,
    code: String,
    qid: String,
    headers: HeaderMap,
    reveal: bool,
) -> Response {
    match state
        .live
        .settle(&code, bearer(&headers), &qid, reveal)
        .await
    {
        Ok(()) => StatusCode::NO_CONTENT.into_response(),
        Err(e) => e.into_response(),
    }
}

#[utoipa::path(post, path = "/api/live/{code}/questions/{qid}/close", tag = "live",
    params(
        ("code" = String, Path, description = "The session's code"),
        ("qid" = String, Path, description = "The question's id"),
    ),
    security(("presenter_token" = [])),
    responses(
        (status = 204, description = "Closed: it takes no more answers; followers get a `question` event with `open: false`"),
        (status = 401, description = "No presenter token", body = ErrorBody),
        (status = 403, description = "Not this session's presenter token", body = ErrorBody),
        (status = 404, description = "No session has this code (or it ended), or no question of it this id", body = ErrorBody),
        (status = 503, description = "The store cannot answer now", body = ErrorBody),
    ))]
pub async fn close(
    State(state): State<AppState>,
    Path((code, qid)): Path<(String, String)>,
    headers: HeaderMap,
) -> Response {
    settle(state, code, qid, headers, false).await
}

#[utoipa::path(post, path = "/api/live/{code}/questions/{qid}/reveal", tag = "live",
    params(
        ("code" = String, Path, description = "The session's code"),
        ("qid" = String, Path, description = "The question's id"),
    ),
    security(("presenter_token" = [])),
    responses(
        (status = 204, description = "Revealed (and closed): followers get a `reveal` event with the answer"),
        (status = 401, description = "No presenter token", body = ErrorBody),
        (status = 403, description = "Not this session's presenter token", body = ErrorBody),
        (status = 404, description = "No session has this code (or it ended), or no question of it this id", body = ErrorBody),
        (status = 409, description = "The question was asked without an answer", body = ErrorBody),
        (status = 503, description = "The store cannot answer now", body = ErrorBody),
    ))]
pub async fn reveal(
    State(state): State<AppState>,
    Path((code, qid)): Path<(String, String)>,
    headers: HeaderMap,
) -> Response {
    settle(state, code, qid, headers, true).await
}
