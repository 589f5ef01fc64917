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
use stirling_lab::model::{ParamName, ParamValues};
use stirling_lab::nonlinear::SimOptions;

use super::api::{Body, deserialize_part};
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
    let c = read_config(&body)?;
    let config = NewConfig {
        name: c.name,
        note: c.note,
        preset: c.preset,
        params: serde_json::to_value(c.params).expect("parameters serialize"),
        view: c.view,
    };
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
    Ok(Json(read_config(&body)?))
}

/// The body of a save (or of an exported file), validated field by field.
fn read_config(body: &[u8]) -> Result<CheckedConfig, ApiError> {
    let mut b = Body::read(body, &["name", "note", "view"])?;
    let name = match b.parts.remove("name") {
        Some(Value::String(s)) if !s.trim().is_empty() && s.chars().count() <= NAME_MAX_CHARS => {
            Some(s)
        }
        Some(v @ Value::String(_)) => {
            b.errors.push(ApiFieldError::new(
                "name",
                v,
                format!("must be 1 to {NAME_MAX_CHARS} characters, not only spaces"),
            ));
            None
        }
        Some(v) => {
            b.errors
                .push(ApiFieldError::new("name", v, "must be a string"));
            None
        }
        None => {
            b.errors
                .push(ApiFieldError::new("name", Value::Null, "is required"));
            None
        }
    };
    let note = match b.parts.remove("note") {
        None | Some(Value::Null) => None,
        Some(Value::String(s)) if s.chars().count() > NOTE_MAX_CHARS => {
            b.errors.push(ApiFieldError::new(
                "note",
                Value::from(format!("({} characters)", s.chars().count())),
                format!("must be at most {NOTE_MAX_CHARS} characters"),
            ));
            None
        }
        Some(Value::String(s)) => (!s.is_empty()).then_some(s),
        Some(v) => {
            b.errors
                .push(ApiFieldError::new("note", v, "must be a string"));
            None
        }
    };
    let view = match b.parts.remove("view") {
        None | Some(Value::Null) => None,
        Some(Value::Object(m)) => match read_view(&m) {
            Ok(v) => Some(v),
            Err(e) => {
                b.errors.extend(e);
                None
            }
        },
        Some(v) => {
            b.errors
                .push(ApiFieldError::new("view", v, "must be an object"));
            None
        }
    };
    if !b.params_given {
        b.errors
            .push(ApiFieldError::new("params", Value::Null, "is required"));
    }
    // The view's simulation options against the engine saved with it (stops scale with it).
    if let Some(sim) = view.as_ref().and_then(|v| v.get("sim")) {
        let opts: Option<SimOptions> = deserialize_part("view.sim", sim).ok();
        if let Some(opts) = opts {
            let before = b.errors.len();
            b.check(|p| opts.resolve(p));
            for f in &mut b.errors[before..] {
                f.field = format!("view.{}", f.field);
            }
        }
    }
    let (preset, params) = b.finish()?;
    Ok(CheckedConfig {
        name: name.expect("a missing or bad name is an error above"),
        note,
        preset: preset.id.to_string(),
        params: params.values(),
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
