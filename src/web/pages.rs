//! askama pages: the dashboard and the not-found page.

use askama::Template;
use axum::extract::{Path, State};
use axum::http::StatusCode;
use axum::response::{Html, IntoResponse, Response};

use stirling_lab::model::{ParamName, presets};

use super::AppState;

/// One parameter as the page's "all parameters" panel shows it.
pub struct ParamRow {
    pub name: &'static str,
    pub label: &'static str,
    /// The SI unit, as the model's parameter table has it.
    pub unit: &'static str,
}

pub struct PresetOption {
    pub id: &'static str,
    pub name: String,
    pub description: String,
}

#[derive(Template)]
#[template(path = "index.html")]
pub struct Index {
    pub version: &'static str,
    pub presets: Vec<PresetOption>,
    pub params: Vec<ParamRow>,
    /// A saved configuration to open with, as JSON (escaped by the template into an attribute).
    pub saved: Option<SavedView>,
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
            (StatusCode::INTERNAL_SERVER_ERROR, "template error").into_response()
        }
    }
}

pub async fn index() -> Response {
    render(dashboard(None), StatusCode::OK)
}

/// `/c/{id}`: the dashboard with a saved configuration, or a friendly 404.
pub async fn saved(State(state): State<AppState>, Path(id): Path<String>) -> Response {
    match super::configs::find(&state, &id).await {
        Ok(Some(c)) => {
            let json = serde_json::to_string(&c).expect("a config serializes");
            render(
                dashboard(Some(SavedView { name: c.name, json })),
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
        Err(e) => e.into_response(),
    }
}

fn dashboard(saved: Option<SavedView>) -> Index {
    let presets = presets::all()
        .iter()
        .map(|p| PresetOption {
            id: p.id,
            name: p.name.clone(),
            description: p.description.clone(),
        })
        .collect();
    let params = ParamName::ALL
        .iter()
        .map(|p| ParamRow {
            name: p.as_str(),
            label: p.label(),
            unit: p.unit(),
        })
        .collect();
    Index {
        version: env!("CARGO_PKG_VERSION"),
        presets,
        params,
        saved,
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
