//! Saved configurations over HTTP: save (immutable, new id each time), read by id, and the
//! dashboard preloaded with one at `/c/{id}`. Nothing lists them: only a link opens one.

use axum::Json;
use axum::body::Bytes;
use axum::extract::{Path, State};
use axum::http::{StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};
use utoipa::ToSchema;

use super::AppState;
use stirling_lab::analysis::fit::Targets;
use stirling_lab::model::{ParamName, ParamValues, Params};
use stirling_lab::nonlinear::SimOptions;

use super::api::{RawRequest, deserialize_part};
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
    /// The page's view: {"locus": "t_h" | "b" | "b_p", "nyquist": "near" | "full", "map_x",
    /// "map_y": parameter names, "map_color": "growth" | "frequency", "lin_y_m": the stroke of
    /// the linear power figure, "sim": simulation options, "fit": {unknowns, targets}}.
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
    let config = read_config(&body)?;
    let saved = state.store.save(config).await.map_err(ApiError::storage)?;
    let url = format!("/c/{}", saved.id);
    Ok((
        StatusCode::CREATED,
        [(header::LOCATION, url.clone())],
        Json(Saved { id: saved.id, url }),
    )
        .into_response())
}

/// A configuration file as the page exports it, checked and normalized (every parameter filled
/// in from the preset).
#[derive(Debug, Serialize, ToSchema)]
pub struct CheckedConfig {
    pub name: String,
    pub note: Option<String>,
    pub preset: String,
    pub params: ParamValues,
    #[schema(value_type = Option<Object>)]
    pub view: Option<Value>,
}

#[utoipa::path(post, path = "/api/configs/check", tag = "configs",
    request_body = SaveRequest,
    responses(
        (status = 200, description = "The configuration is valid; nothing is stored", body = CheckedConfig),
        (status = 400, description = "Malformed JSON", body = super::error::ErrorBody),
        (status = 422, description = "Unknown or invalid fields, each named", body = super::error::ErrorBody),
    ))]
pub async fn check(body: Bytes) -> Result<Json<CheckedConfig>, ApiError> {
    let c = read_config(&body)?;
    let params: ParamValues =
        serde_json::from_value(c.params).expect("read_config stores valid parameters");
    Ok(Json(CheckedConfig {
        name: c.name,
        note: c.note,
        preset: c.preset,
        params,
        view: c.view,
    }))
}

/// The body of a save (or of an exported file), validated field by field.
fn read_config(body: &[u8]) -> Result<NewConfig, ApiError> {
    let obj = super::api::json_object(body)?;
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
    check_view_sim(&view, &resolved.params)?;
    Ok(NewConfig {
        name: name.expect("validated above"),
        note,
        preset: resolved.preset.id.to_string(),
        params: serde_json::to_value(resolved.params.values()).expect("parameters serialize"),
        view,
    })
}

/// The page's view: only the keys and values the page knows.
fn read_view(m: &Map<String, Value>) -> Result<Value, Vec<ApiFieldError>> {
    let mut errors = Vec::new();
    for (k, v) in m {
        let field = format!("view.{k}");
        let choice = |allowed: &[&str]| {
            if v.as_str().is_some_and(|s| allowed.contains(&s)) {
                Ok(())
            } else {
                Err(ApiFieldError::new(
                    &field,
                    v.clone(),
                    format!("must be one of {}", allowed.join(", ")),
                ))
            }
        };
        let checked = match k.as_str() {
            "locus" => choice(&["t_h", "b", "b_p"]),
            "nyquist" => choice(&["near", "full"]),
            "map_x" | "map_y" => deserialize_part::<ParamName>(&field, v).map(drop),
            "map_color" => choice(&["growth", "frequency"]),
            "lin_y_m" => match v.as_f64() {
                Some(y) if y > 0.0 => Ok(()),
                _ => Err(ApiFieldError::new(
                    &field,
                    v.clone(),
                    "must be a positive number of metres",
                )),
            },
            "sim" => deserialize_part::<SimOptions>(&field, v).map(drop),
            "fit" => deserialize_part::<FitView>(&field, v).map(drop),
            _ => Err(ApiFieldError::new(
                &field,
                v.clone(),
                "unknown field (known: locus, nyquist, map_x, map_y, map_color, lin_y_m, sim, fit)",
            )),
        };
        if let Err(e) = checked {
            errors.push(e);
        }
    }
    if errors.is_empty() {
        Ok(Value::Object(m.clone()))
    } else {
        Err(errors)
    }
}

/// The fit form as the page keeps it: the unknowns ticked and the targets typed (either may be
/// empty while the user is still filling it in).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(dead_code)] // read to validate a saved view
struct FitView {
    #[serde(default)]
    unknowns: Vec<ParamName>,
    #[serde(default)]
    targets: Targets,
}

/// A saved view's simulation options, checked against the saved parameters (stops scale with the
/// engine), with every bad field named under `view.sim`.
fn check_view_sim(view: &Option<Value>, params: &Params) -> Result<(), ApiError> {
    let Some(sim) = view.as_ref().and_then(|v| v.get("sim")) else {
        return Ok(());
    };
    let opts: SimOptions =
        deserialize_part("view.sim", sim).map_err(|e| ApiError::Invalid(vec![e]))?;
    opts.resolve(params)
        .map(drop)
        .map_err(|e| match ApiError::from(e) {
            ApiError::Invalid(fields) => ApiError::Invalid(
                fields
                    .into_iter()
                    .map(|mut f| {
                        f.field = format!("view.{}", f.field);
                        f
                    })
                    .collect(),
            ),
            other => other,
        })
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
