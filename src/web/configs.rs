//! Saved configurations over HTTP: save (immutable, new id each time), read by id, and the
//! dashboard preloaded with one at `/c/{id}`. Nothing lists them: only a link opens one.

use axum::Json;
use axum::body::Bytes;
use axum::extract::{Path, State};
use axum::http::{StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::Serialize;
use serde_json::{Map, Value};
use utoipa::ToSchema;

use super::AppState;
use super::api::RawRequest;
use super::error::{ApiError, ApiFieldError};
use crate::store::{Config, NewConfig};

pub const NAME_MAX_CHARS: usize = 120;
pub const NOTE_MAX_CHARS: usize = 2000;

/// The body of `POST /api/configs`.
#[derive(ToSchema)]
#[allow(dead_code)] // documents the body for OpenAPI; the handler reads it field by field
pub struct SaveRequest {
    /// 1 to 120 characters.
    name: String,
    /// At most 2,000 characters.
    note: Option<String>,
    /// Preset id the parameters start from (default b10b).
    preset: Option<String>,
    /// Parameters in SI units, validated as `/api/analysis` validates them.
    params: Map<String, Value>,
    /// The page's view: {"locus": "t_h" | "b" | "b_p", "nyquist": "near" | "full"}.
    view: Option<Map<String, Value>>,
}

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
        (status = 400, description = "Malformed JSON", body = super::error::ErrorBody),
        (status = 422, description = "Unknown or invalid fields, each named", body = super::error::ErrorBody),
    ))]
pub async fn save(State(state): State<AppState>, body: Bytes) -> Result<Response, ApiError> {
    let obj = super::api::json_object(&body)?;
    let mut errors = Vec::new();
    let mut raw = RawRequest::default();
    let mut name = None;
    let mut note = None;
    let mut view = None;
    for (k, v) in &obj {
        match (k.as_str(), v) {
            ("name", Value::String(s)) => {
                let n = s.chars().count();
                if s.trim().is_empty() || n > NAME_MAX_CHARS {
                    errors.push(ApiFieldError::new(
                        "name",
                        v.clone(),
                        format!("must be 1 to {NAME_MAX_CHARS} characters, not only spaces"),
                    ));
                } else {
                    name = Some(s.clone());
                }
            }
            ("note", Value::String(s)) => {
                if s.chars().count() > NOTE_MAX_CHARS {
                    errors.push(ApiFieldError::new(
                        "note",
                        Value::from(format!("({} characters)", s.chars().count())),
                        format!("must be at most {NOTE_MAX_CHARS} characters"),
                    ));
                } else if !s.is_empty() {
                    note = Some(s.clone());
                }
            }
            ("note", Value::Null) => {}
            ("preset", _) => raw.preset = Some(v.clone()),
            ("params", Value::Object(m)) => {
                raw.overrides
                    .extend(m.iter().map(|(k, v)| (k.clone(), v.clone())));
            }
            ("view", Value::Object(m)) => match read_view(m) {
                Ok(v) => view = Some(v),
                Err(mut e) => errors.append(&mut e),
            },
            ("view", Value::Null) => {}
            ("name" | "note", _) => errors.push(ApiFieldError::new(
                k.as_str(),
                v.clone(),
                "must be a string",
            )),
            ("params" | "view", _) => errors.push(ApiFieldError::new(
                k.as_str(),
                v.clone(),
                "must be an object",
            )),
            _ => errors.push(ApiFieldError::new(
                k.as_str(),
                v.clone(),
                "unknown field (known: name, note, preset, params, view)",
            )),
        }
    }
    if !obj.contains_key("name") {
        errors.push(ApiFieldError::new("name", Value::Null, "is required"));
    }
    if !obj.contains_key("params") {
        errors.push(ApiFieldError::new("params", Value::Null, "is required"));
    }
    raw.errors = errors;
    let resolved = raw.resolve()?;
    let saved = state
        .store
        .save(NewConfig {
            name: name.expect("validated above"),
            note,
            preset: resolved.preset.id.to_string(),
            params: serde_json::to_value(resolved.params.values()).expect("parameters serialize"),
            view,
        })
        .await
        .map_err(ApiError::storage)?;
    let url = format!("/c/{}", saved.id);
    Ok((
        StatusCode::CREATED,
        [(header::LOCATION, url.clone())],
        Json(Saved { id: saved.id, url }),
    )
        .into_response())
}

/// The page's view: only the keys and values the page knows.
fn read_view(m: &Map<String, Value>) -> Result<Value, Vec<ApiFieldError>> {
    let mut errors = Vec::new();
    for (k, v) in m {
        let ok = match k.as_str() {
            "locus" => matches!(v.as_str(), Some("t_h" | "b" | "b_p")),
            "nyquist" => matches!(v.as_str(), Some("near" | "full")),
            _ => {
                errors.push(ApiFieldError::new(
                    format!("view.{k}"),
                    v.clone(),
                    "unknown field (known: locus, nyquist)",
                ));
                continue;
            }
        };
        if !ok {
            let allowed = if k == "locus" {
                "t_h, b or b_p"
            } else {
                "near or full"
            };
            errors.push(ApiFieldError::new(
                format!("view.{k}"),
                v.clone(),
                format!("must be {allowed}"),
            ));
        }
    }
    if errors.is_empty() {
        Ok(Value::Object(m.clone()))
    } else {
        Err(errors)
    }
}

/// The record with `id`, or `None` (a malformed id is simply not found).
pub async fn find(state: &AppState, id: &str) -> Result<Option<Config>, ApiError> {
    if !crate::store::looks_like_id(id) {
        return Ok(None);
    }
    state.store.get(id).await.map_err(ApiError::storage)
}

#[utoipa::path(get, path = "/api/configs/{id}", tag = "configs",
    params(("id" = String, Path, description = "The id a save returned")),
    responses(
        (status = 200, description = "The saved configuration", body = Config),
        (status = 404, description = "No configuration has this id", body = super::error::ErrorBody),
    ))]
pub async fn get(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Json<Config>, ApiError> {
    find(&state, &id)
        .await?
        .map(Json)
        .ok_or_else(|| ApiError::NotFound("no saved configuration has this id".into()))
}
