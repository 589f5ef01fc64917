//! Saved configurations over HTTP: save (immutable, new id each time), read by id, and the
//! dashboard preloaded with one at `/c/{id}`. Nothing lists them: only a link opens one. What a
//! configuration may hold is the core's to check (`api::configs`).

use axum::Json;
use axum::extract::{Path, State};
use axum::http::{StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::Serialize;
use utoipa::ToSchema;

use super::AppState;
use super::error::HttpError;
use super::guard::JsonBody;
use crate::store::{Config, NewConfig};
use stirling_lab::api::configs::{CheckedConfig, SaveRequest};
use stirling_lab::api::{self, ErrorBody, Op};

#[derive(Serialize, ToSchema)]
pub struct Saved {
    pub id: String,
    /// The share link's path: the dashboard with this configuration.
    pub url: String,
}

#[utoipa::path(post, path = "/api/configs", tag = "configs",
    request_body = SaveRequest,
    responses(
        (status = 201, description = "Saved under a new id", body = Saved),
        (status = 400, description = "Malformed JSON", body = ErrorBody),
        (status = 422, description = "Unknown or invalid fields, each named", body = ErrorBody),
        (status = 503, description = "The store cannot answer now", body = ErrorBody),
    ))]
pub async fn save(
    State(state): State<AppState>,
    JsonBody(body): JsonBody,
) -> Result<Response, HttpError> {
    let c = api::configs::check(api::decode::json_object(&body)?)?;
    let config = NewConfig {
        name: c.name,
        note: c.note,
        preset: c.preset.to_string(),
        params: serde_json::to_value(c.params).expect("parameters serialize"),
        view: c.view,
    };
    let saved = state.store.save(config).await.map_err(HttpError::storage)?;
    let url = format!("/c/{}", saved.id);
    Ok((
        StatusCode::CREATED,
        [(header::LOCATION, url.clone())],
        Json(Saved { id: saved.id, url }),
    )
        .into_response())
}

#[utoipa::path(post, path = "/api/configs/check", tag = "configs",
    request_body = SaveRequest,
    responses(
        (status = 200, description = "The configuration is valid; nothing is stored", body = CheckedConfig),
        (status = 400, description = "Malformed JSON", body = ErrorBody),
        (status = 422, description = "Unknown or invalid fields, each named", body = ErrorBody),
    ))]
pub async fn check(State(state): State<AppState>, JsonBody(body): JsonBody) -> Response {
    let r = api::call(Op::CheckConfig, &body, &state.core, &api::Stop::never());
    let status = StatusCode::from_u16(r.status).unwrap_or(StatusCode::INTERNAL_SERVER_ERROR);
    (status, [(header::CONTENT_TYPE, "application/json")], r.body).into_response()
}

/// The record with `id`, or `None` (a malformed id is simply not found).
pub async fn find(state: &AppState, id: &str) -> Result<Option<Config>, HttpError> {
    if !crate::store::looks_like_id(id) {
        return Ok(None);
    }
    state.store.get(id).await.map_err(HttpError::storage)
}

#[utoipa::path(get, path = "/api/configs/{id}", tag = "configs",
    params(("id" = String, Path, description = "The id a save returned")),
    responses(
        (status = 200, description = "The saved configuration", body = Config),
        (status = 404, description = "No configuration has this id", body = ErrorBody),
        (status = 503, description = "The store cannot answer now", body = ErrorBody),
    ))]
pub async fn get(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Json<Config>, HttpError> {
    find(&state, &id)
        .await?
        .map(Json)
        .ok_or_else(|| HttpError::NotFound("no saved configuration has this id".into()))
}
