//! askama pages: the dashboard and the not-found page, and the core's WebAssembly module.

use askama::Template;
use axum::extract::{Path, State};
use axum::http::{HeaderMap, StatusCode, header};
use axum::response::{Html, IntoResponse, Response};

use stirling_lab::api;
use stirling_lab::api::meta::{Choice, MAIN_PARAMS, meta};
use stirling_lab::model::{ParamName, presets};

use super::AppState;

/// The core's modules built for wasm32 by build.rs (none when they could not be built here): each
/// its name (one of `api::MODULES`), a tag that changes with its bytes, the bytes, and gzipped.
type Built = (&'static str, &'static str, &'static [u8], &'static [u8]);
static BUILT: &[Built] = include!(concat!(env!("OUT_DIR"), "/modules.rs"));

/// The module called `name`, if it was built.
fn built(name: &str) -> Option<&'static Built> {
    BUILT.iter().find(|m| m.0 == name)
}

/// Where the page loads a module from: a name that changes with its bytes, so it is cached for
/// good.
fn module_url(m: &Built) -> String {
    format!("/core/{}-{}.wasm", m.0, m.1)
}

/// The page's modules as the boot data gives them — `{name: {"url", "ops": [names]}}` for each of
/// `api::MODULES` — or `None` when this server was built without them.
pub fn modules_json() -> Option<String> {
    let modules: Option<serde_json::Map<String, serde_json::Value>> = api::MODULES
        .iter()
        .map(|&(name, ops)| {
            let m = built(name)?;
            let entry = serde_json::json!({"url": module_url(m), "ops": api::op_names(ops)});
            Some((name.to_string(), entry))
        })
        .collect();
    modules.map(|m| serde_json::Value::Object(m).to_string())
}

pub struct PresetOption {
    pub id: &'static str,
    pub short_name: String,
    pub summary: String,
}

/// A parameter in a selector.
pub struct ParamOption {
    pub name: &'static str,
    pub symbol: &'static str,
}

#[derive(Template)]
#[template(path = "index.html")]
pub struct Index {
    pub version: &'static str,
    pub presets: Vec<PresetOption>,
    /// Every parameter, the three with sliders first (the root locus offers them first).
    pub locus_params: Vec<ParamOption>,
    pub params: Vec<ParamOption>,
    /// The frequency units, the Nyquist plot's framings and the design map's colourings, as
    /// buttons.
    pub freq_units: Vec<ChoiceButton>,
    pub nyquist_views: Vec<ChoiceButton>,
    pub map_colors: Vec<ChoiceButton>,
    /// The figures the tornado chart ranks by.
    pub sensitivity_figures: Vec<ChoiceButton>,
    /// What the page needs to know, as the core says it: `/api/meta` and `/api/presets`.
    pub meta_json: String,
    pub presets_json: String,
    /// The core's WebAssembly modules (`modules_json`), empty without them.
    pub core_modules: String,
    /// A saved configuration to open with, as JSON (escaped by the template into an attribute).
    pub saved: Option<SavedView>,
    /// A live session this page follows.
    pub live: Option<LiveView>,
    /// A lesson to present (`/l/{id}`), as JSON: its title and the stored lesson.
    pub lesson: Option<SavedView>,
}

/// The live session a follower's page is for.
pub struct LiveView {
    /// As shown: `ABCDE-FGHJK`.
    pub code: String,
    /// Why it ended, if it has ("" while it runs).
    pub ended: String,
}

/// One value of a choice as a button: the id the page and the URL use, its label and meaning.
pub struct ChoiceButton {
    pub id: String,
    pub label: &'static str,
    pub description: &'static str,
}

impl<T: serde::Serialize> From<&Choice<T>> for ChoiceButton {
    fn from(c: &Choice<T>) -> Self {
        let id = serde_json::to_value(&c.id).expect("a choice's id serializes");
        ChoiceButton {
            id: id.as_str().unwrap_or_default().to_string(),
            label: c.label,
            description: c.description,
        }
    }
}

pub struct SavedView {
    pub name: String,
    pub json: String,
}

#[derive(Template)]
#[template(path = "not_found.html")]
pub struct NotFound {
    pub message: String,
}

fn render(t: impl Template, status: StatusCode) -> Response {
    match t.render() {
        Ok(html) => (status, Html(html)).into_response(),
        Err(e) => {
            tracing::error!(error = %e, "template failed");
            super::error::error_response(StatusCode::INTERNAL_SERVER_ERROR, "template error")
        }
    }
}

pub async fn index() -> Response {
    render(dashboard(None, None, None), StatusCode::OK)
}

/// `/live/{code}`: the dashboard following a live session (or saying it has ended), or a 404.
pub async fn live(State(state): State<AppState>, Path(code): Path<String>) -> Response {
    match state.live.lookup(&code).await {
        Ok(Some(ended)) => {
            let code = crate::live::display(&crate::live::parse(&code).unwrap_or_default());
            let view = LiveView {
                code,
                ended: ended.unwrap_or_default(),
            };
            render(dashboard(None, Some(view), None), StatusCode::OK)
        }
        Ok(None) => render(
            NotFound {
                message: "No live session has this code. Check it with your teacher: ten letters \
                          and digits, like ABCDE-FGHJK."
                    .into(),
            },
            StatusCode::NOT_FOUND,
        ),
        Err(_) => render(
            NotFound {
                message: "Live sessions cannot be reached right now. Try the link again in a \
                          moment; the dashboard itself works at /."
                    .into(),
            },
            StatusCode::SERVICE_UNAVAILABLE,
        ),
    }
}

/// `/c/{id}`: the dashboard with a saved configuration, or a friendly 404.
pub async fn saved(State(state): State<AppState>, Path(id): Path<String>) -> Response {
    match super::configs::find(&state, &id).await {
        Ok(Some(c)) => {
            let json = serde_json::to_string(&c).expect("a config serializes");
            render(
                dashboard(Some(SavedView { name: c.name, json }), None, None),
                StatusCode::OK,
            )
        }
        Ok(None) => render(
            NotFound {
                message: "No saved configuration has this link. Check that it was copied whole."
                    .into(),
            },
            StatusCode::NOT_FOUND,
        ),
        Err(_) => render(
            NotFound {
                message: "Saved configurations cannot be read right now. Try the link again in a \
                          moment; the dashboard itself works at /."
                    .into(),
            },
            StatusCode::SERVICE_UNAVAILABLE,
        ),
    }
}

/// `/l/{id}`: the dashboard with a lesson to present, at its first step, or a friendly 404.
pub async fn lesson(State(state): State<AppState>, Path(id): Path<String>) -> Response {
    match super::lessons::find(&state, &id).await {
        Ok(Some(l)) => {
            let json = serde_json::to_string(&l).expect("a lesson serializes");
            let view = SavedView {
                name: l.lesson.title.clone(),
                json,
            };
            render(dashboard(None, None, Some(view)), StatusCode::OK)
        }
        Ok(None) => render(
            NotFound {
                message: "No lesson has this link. Check that it was copied whole.".into(),
            },
            StatusCode::NOT_FOUND,
        ),
        Err(_) => render(
            NotFound {
                message: "Lessons cannot be read right now. Try the link again in a moment; the \
                          dashboard itself works at /."
                    .into(),
            },
            StatusCode::SERVICE_UNAVAILABLE,
        ),
    }
}

fn option(p: ParamName) -> ParamOption {
    ParamOption {
        name: p.as_str(),
        symbol: p.symbol(),
    }
}

fn dashboard(saved: Option<SavedView>, live: Option<LiveView>, lesson: Option<SavedView>) -> Index {
    let presets = presets::all()
        .iter()
        .map(|p| PresetOption {
            id: p.id.as_str(),
            short_name: p.short_name.clone(),
            summary: p.summary.clone(),
        })
        .collect();
    let rest = ParamName::ALL
        .into_iter()
        .filter(|p| !MAIN_PARAMS.contains(p));
    let m = meta();
    Index {
        version: env!("CARGO_PKG_VERSION"),
        presets,
        locus_params: MAIN_PARAMS.into_iter().chain(rest).map(option).collect(),
        params: ParamName::ALL.into_iter().map(option).collect(),
        freq_units: m.freq_units.iter().map(ChoiceButton::from).collect(),
        nyquist_views: m.nyquist_views.iter().map(ChoiceButton::from).collect(),
        map_colors: m.map_colors.iter().map(ChoiceButton::from).collect(),
        sensitivity_figures: m
            .sensitivity_figures
            .iter()
            .map(ChoiceButton::from)
            .collect(),
        meta_json: serde_json::to_string(&m).expect("meta serializes"),
        presets_json: serde_json::to_string(presets::all()).expect("presets serialize"),
        core_modules: modules_json().unwrap_or_default(),
        saved,
        live,
        lesson,
    }
}

/// One of the core's modules, under the name `module_url` gives it (any other name is not found):
/// gzipped when the client takes gzip, cached for good.
pub async fn core_module(Path(file): Path<String>, headers: HeaderMap) -> Response {
    match BUILT
        .iter()
        .find(|m| module_url(m).ends_with(&format!("/{file}")))
    {
        Some(&(_, _, wasm, gz)) => {
            let gzip = headers
                .get_all(header::ACCEPT_ENCODING)
                .iter()
                .filter_map(|v| v.to_str().ok())
                .any(|v| v.split(',').any(|e| e.trim().starts_with("gzip")));
            let common = [
                (header::CONTENT_TYPE, "application/wasm"),
                (header::CACHE_CONTROL, "public, max-age=31536000, immutable"),
                (header::VARY, "accept-encoding"),
            ];
            if gzip {
                (common, [(header::CONTENT_ENCODING, "gzip")], gz).into_response()
            } else {
                (common, wasm).into_response()
            }
        }
        None => not_found().await,
    }
}

pub async fn not_found() -> Response {
    render(
        NotFound {
            message: "There is no page at this address.".into(),
        },
        StatusCode::NOT_FOUND,
    )
}
