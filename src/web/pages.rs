//! askama pages: the dashboard and the not-found page.

use askama::Template;
use axum::http::StatusCode;
use axum::response::{Html, IntoResponse, Response};

use stirling_lab::model::{ParamName, presets};

/// One parameter as the page's "all parameters" panel shows it.
pub struct ParamRow {
    pub name: &'static str,
    pub label: &'static str,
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
        })
        .collect();
    render(
        Index {
            version: env!("CARGO_PKG_VERSION"),
            presets,
            params,
        },
        StatusCode::OK,
    )
}

pub async fn not_found() -> Response {
    render(
        NotFound {
            message: "There is no page at this address.".into(),
        },
        StatusCode::NOT_FOUND,
    )
}
