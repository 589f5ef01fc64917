//! `GET /api/openapi.json`: OpenAPI 3.1 for every endpoint, generated from the handlers and the
//! library's result types.

use axum::Json;
use utoipa::OpenApi;

use super::{api, configs, error, nonlinear};

#[derive(OpenApi)]
#[openapi(
    info(
        title = "stirling-lab",
        description = "Control-based analysis of a free-piston Stirling engine (Riofrio et al., ACC 2008). SI units throughout; parameter names a, a_r, b, b_d, b_p, k_d, k_p, m_d, m_p, p0, t_h, t_k, v_h0, v_k0."
    ),
    paths(
        api::health,
        api::list_presets,
        api::get_analysis,
        api::post_analysis,
        api::get_locus,
        api::get_design_map,
        nonlinear::post_simulate,
        nonlinear::post_load_sweep,
        nonlinear::post_fit,
        configs::save,
        configs::check,
        configs::get,
        spec
    ),
    components(schemas(error::ErrorBody, error::ApiFieldError))
)]
pub struct ApiDoc;

#[utoipa::path(get, path = "/api/openapi.json", tag = "service",
    responses((status = 200, description = "This document", content_type = "application/json")))]
pub async fn spec() -> Json<utoipa::openapi::OpenApi> {
    Json(ApiDoc::openapi())
}
