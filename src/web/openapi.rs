//! `GET /api/openapi.json`: OpenAPI 3.1 for every endpoint, generated from the handlers and the
//! core's request and response types. A GET's query parameters are derived from the same types
//! its POST body parses into (the query shape of each operation says which key goes where), so
//! what the document declares is what the server reads, bounds included.

use axum::Json;
use utoipa::openapi::path::{Parameter, ParameterBuilder, ParameterIn};
use utoipa::openapi::schema::Schema;
use utoipa::openapi::{RefOr, Required};
use utoipa::{Modify, OpenApi, PartialSchema};

use super::{api, configs, lessons, live};
use stirling_lab::api::Op;
use stirling_lab::api::analysis::{AxisOptions, LocusOptions};
use stirling_lab::api::engine::Overrides;
use stirling_lab::api::error::{ErrorBody, Problem};
use stirling_lab::api::nonlinear::LinearOptions;
use stirling_lab::model::{Load, PresetId};

#[derive(OpenApi)]
#[openapi(
    info(
        title = "stirling-lab",
        description = "Control-based analysis of a free-piston Stirling engine (Riofrio et al., ACC 2008). SI units throughout; parameter names a, a_r, b, b_d, b_p, k_d, k_p, m_d, m_p, p0, t_h, t_k, v_h0, v_k0. The WebAssembly module the page loads answers the same requests with the same bytes. Every error is the ErrorBody shape; a method a path does not take is answered 405 with an Allow header (components.responses.MethodNotAllowed)."
    ),
    paths(
        api::health,
        api::ready,
        api::meta,
        api::presets,
        api::get_analysis,
        api::post_analysis,
        api::get_locus,
        api::post_locus,
        api::get_design_map,
        api::post_design_map,
        api::post_simulate,
        api::post_load_sweep,
        api::post_fit,
        api::post_sensitivity,
        api::post_monte_carlo,
        api::post_harmonic_balance,
        api::post_design,
        api::post_start_here,
        configs::save,
        configs::check,
        configs::get,
        live::start,
        live::publish,
        live::end,
        live::status,
        live::events,
        lessons::save,
        lessons::check,
        lessons::get,
        lessons::follower,
        lessons::ask,
        lessons::answer,
        lessons::tally,
        lessons::close,
        lessons::reveal,
        spec
    ),
    components(schemas(ErrorBody, Problem, PresetId)),
    modifiers(&QueryParameters, &CommonAnswers, &PresenterToken, &Counts)
)]
pub struct ApiDoc;

/// Declares each GET's query parameters from its POST body's types.
struct QueryParameters;

impl Modify for QueryParameters {
    fn modify(&self, doc: &mut utoipa::openapi::OpenApi) {
        for (path, op) in [
            ("/api/analysis", Op::Analysis),
            ("/api/locus", Op::Locus),
            ("/api/design-map", Op::DesignMap),
        ] {
            let Some(get) = doc.paths.paths.get_mut(path).and_then(|p| p.get.as_mut()) else {
                continue;
            };
            let mut params = vec![query(
                "preset",
                "Preset to start from (default b10b)",
                PresetId::schema(),
            )];
            for part in op.shape().parts {
                let props = match part.key {
                    "locus" => properties(LocusOptions::schema()),
                    "linear" => properties(LinearOptions::schema()),
                    "load" => load_properties(),
                    _ => properties(AxisOptions::schema()),
                };
                for (field, s) in props {
                    let desc = format!("{} of the body's `{}`", field, part.key);
                    params.push(query(&format!("{}{field}", part.prefix), &desc, s));
                }
            }
            for (name, s) in properties(Overrides::schema()) {
                params.push(query(&name, "Overrides the preset's parameter", s));
            }
            get.parameters = Some(params.into_iter().map(RefOr::T).collect());
        }
    }
}

/// The bounds a derive cannot write (how many entries a map takes, that a list's items are
/// unique, how long each item of a list of text is), from the core's own limits.
struct Counts;

impl Modify for Counts {
    fn modify(&self, doc: &mut utoipa::openapi::OpenApi) {
        use stirling_lab::api::configs::NOT_ONLY_SPACES;
        use stirling_lab::api::design::MAX_VARIABLES;
        use stirling_lab::api::lesson::{
            CHOICE_MAX_CHARS, PRESENT_KEY_MAX_CHARS, ZOOM_KEY_MAX_CHARS, ZOOM_MAX,
        };
        use utoipa::openapi::schema::{AdditionalProperties, ArrayItems, ObjectBuilder, Type};
        let Some(components) = doc.components.as_mut() else {
            return;
        };
        for (schema, least) in [("DesignRequest", Some(1)), ("DesignSpec", None)] {
            if let Some(Schema::Object(o)) = property(components, schema, "variables") {
                o.min_properties = least;
                o.max_properties = Some(MAX_VARIABLES);
            }
        }
        if let Some(Schema::Array(a)) = property(components, "FitFields", "unknowns") {
            a.unique_items = true;
        }
        for (schema, field) in [
            ("SaveRequest", "name"),
            ("LessonRequest", "title"),
            ("StepRequest", "title"),
            ("QuestionRequest", "prompt"),
        ] {
            if let Some(Schema::Object(o)) = property(components, schema, field) {
                o.pattern = Some(NOT_ONLY_SPACES.to_string());
            }
        }
        // Enums serde reads from one object each, every key of it named.
        for name in ["Objective", "ControllerOptions"] {
            if let Some(RefOr::T(Schema::OneOf(one_of))) = components.schemas.get_mut(name) {
                for item in &mut one_of.items {
                    if let RefOr::T(Schema::Object(o)) = item {
                        o.additional_properties =
                            Some(Box::new(AdditionalProperties::FreeForm(false)));
                    }
                }
            }
        }
        if let Some(Schema::Object(o)) = property(components, "StepRequest", "zoom") {
            if let Some(boxed) = o.additional_properties.as_mut()
                && let AdditionalProperties::RefOr(RefOr::T(Schema::Array(b))) = boxed.as_mut()
            {
                b.min_items = Some(4);
                b.max_items = Some(4);
            }
            o.max_properties = Some(ZOOM_MAX);
            o.property_names = Some(Box::new(Schema::Object(
                ObjectBuilder::new()
                    .schema_type(Type::String)
                    .pattern(Some(format!("^[a-z_.]{{1,{ZOOM_KEY_MAX_CHARS}}}$")))
                    .build(),
            )));
        }
        if let Some(Schema::Array(a)) = property(components, "StepRequest", "present")
            && let ArrayItems::RefOrSchema(item) = &mut a.items
            && let RefOr::T(Schema::Object(text)) = item.as_mut()
        {
            text.pattern = Some(format!("^[a-z_]{{1,{PRESENT_KEY_MAX_CHARS}}}$"));
        }
        if let Some(Schema::Array(a)) = property(components, "QuestionRequest", "choices")
            && let ArrayItems::RefOrSchema(item) = &mut a.items
            && let RefOr::T(Schema::Object(text)) = item.as_mut()
        {
            text.min_length = Some(1);
            text.max_length = Some(CHOICE_MAX_CHARS);
            text.pattern = Some(NOT_ONLY_SPACES.to_string());
        }
    }
}

/// A component's property, as written inline.
fn property<'a>(
    components: &'a mut utoipa::openapi::Components,
    schema: &str,
    field: &str,
) -> Option<&'a mut Schema> {
    match components.schemas.get_mut(schema)? {
        RefOr::T(Schema::Object(o)) => match o.properties.get_mut(field)? {
            RefOr::T(s) => Some(s),
            RefOr::Ref(_) => None,
        },
        _ => None,
    }
}

/// The presenter token `POST /api/live` answers with: only its holder may publish to or end the
/// session.
struct PresenterToken;

impl Modify for PresenterToken {
    fn modify(&self, doc: &mut utoipa::openapi::OpenApi) {
        use utoipa::openapi::security::{HttpAuthScheme, HttpBuilder, SecurityScheme};
        let scheme = HttpBuilder::new()
            .scheme(HttpAuthScheme::Bearer)
            .description(Some(
                "The `presenter_token` of the session's `POST /api/live` answer",
            ))
            .build();
        doc.components
            .get_or_insert_with(Default::default)
            .add_security_scheme("presenter_token", SecurityScheme::Http(scheme));
    }
}

/// The answers any operation may give besides its own: those of the server around it (a request
/// it cannot read, over its time, a body over its limit or not JSON, more work than it takes on),
/// each in the one error shape.
struct CommonAnswers;

impl Modify for CommonAnswers {
    fn modify(&self, doc: &mut utoipa::openapi::OpenApi) {
        use utoipa::openapi::{ContentBuilder, Ref, ResponseBuilder};
        let error = |what: &str| {
            ResponseBuilder::new()
                .description(what)
                .content(
                    "application/json",
                    ContentBuilder::new()
                        .schema(Some(Ref::from_schema_name("ErrorBody")))
                        .build(),
                )
                .build()
        };
        for item in doc.paths.paths.values_mut() {
            for (method, op) in [
                ("get", item.get.as_mut()),
                ("post", item.post.as_mut()),
                ("put", item.put.as_mut()),
                ("delete", item.delete.as_mut()),
            ] {
                let Some(op) = op else { continue };
                let mut common = vec![
                    (
                        "400",
                        "A request the server cannot read (not valid HTTP, no Host, a path that is not UTF-8)",
                    ),
                    (
                        "408",
                        "The request took longer than the server's time limit; its work was stopped",
                    ),
                    ("414", "An address longer than 64 KiB"),
                    (
                        "503",
                        "The server cannot do it now (busy with other work, or its store is down): try again after Retry-After",
                    ),
                ];
                if method == "post" || method == "put" {
                    common.push(("413", "A body larger than 64 KiB"));
                    common.push(("415", "A body that is not sent as application/json"));
                }
                for (status, what) in common {
                    op.responses
                        .responses
                        .entry(status.to_string())
                        .or_insert_with(|| RefOr::T(error(what)));
                }
            }
        }
        // A method a path does not take has no operation to hang its answer on: it is a reusable
        // response, which the document's description points to.
        let allow = utoipa::openapi::header::HeaderBuilder::new()
            .schema(Some(utoipa::openapi::schema::Object::with_type(
                utoipa::openapi::schema::Type::String,
            )))
            .description(Some("The methods the path takes, e.g. `GET, POST`"))
            .build();
        let mut not_allowed =
            error("A method the path does not take (any path, any method not listed under it)");
        not_allowed
            .headers
            .insert("Allow".to_string(), RefOr::T(allow));
        doc.components
            .get_or_insert_with(Default::default)
            .responses
            .insert("MethodNotAllowed".to_string(), RefOr::T(not_allowed));
    }
}

fn query(name: &str, description: &str, schema: RefOr<Schema>) -> Parameter {
    ParameterBuilder::new()
        .name(name)
        .parameter_in(ParameterIn::Query)
        .required(Required::False)
        .description(Some(description))
        .schema(Some(schema))
        .build()
}

/// The load's fields as query parameters: `kind` and every field of every kind, each with its
/// bounds (which fields go with which kind is the body's `oneOf`, a rule across parameters).
fn load_properties() -> Vec<(String, RefOr<Schema>)> {
    let mut out: Vec<(String, RefOr<Schema>)> = Vec::new();
    if let RefOr::T(Schema::OneOf(one_of)) = Load::schema() {
        for item in one_of.items {
            for (name, s) in properties(item) {
                match out.iter_mut().find(|(n, _)| *n == name) {
                    Some((_, kinds)) => merge_enum(kinds, s),
                    None => out.push((name, s)),
                }
            }
        }
    }
    out
}

/// `into`'s enumerated values joined by `more`'s (the load's `kind`, one value per kind).
fn merge_enum(into: &mut RefOr<Schema>, more: RefOr<Schema>) {
    if let (RefOr::T(Schema::Object(a)), RefOr::T(Schema::Object(b))) = (into, more)
        && let (Some(values), Some(extra)) = (a.enum_values.as_mut(), b.enum_values)
    {
        values.extend(extra);
    }
}

/// The properties of an object schema, by name.
fn properties(schema: RefOr<Schema>) -> Vec<(String, RefOr<Schema>)> {
    match schema {
        RefOr::T(Schema::Object(o)) => o.properties.into_iter().collect(),
        _ => Vec::new(),
    }
}

#[utoipa::path(get, path = "/api/openapi.json", tag = "service",
    responses((status = 200, description = "This document", content_type = "application/json")))]
pub async fn spec() -> Json<utoipa::openapi::OpenApi> {
    Json(ApiDoc::openapi())
}
