//! The OpenAPI document as strict as the server: every bound, length, item count and
//! requiredness the server enforces, compared field by field with the core's own limits (the
//! constants its checks use, `GET /api/meta`'s `limits`, its parameters' and loads' tables), on
//! the document a real server serves. What no schema can write (a rule across fields) is listed
//! in scripts/fuzz_rules.py, which the fuzzer's positive-data run reads.

mod common;

use common::Server;
use serde_json::{Value, json};
use stirling_lab::api::meta::meta;
use stirling_lab::api::{configs, design, lesson};
use stirling_lab::model::params::Constraint;
use stirling_lab::nonlinear::engine::{MAX_T_H_STEPS, MIN_SAMPLES};

fn doc() -> Value {
    let s = Server::start();
    let (status, v) = s.get_json("/api/openapi.json");
    assert_eq!(status, 200);
    v
}

/// `schema.field`'s schema in the document's components, with a nullable `oneOf [X, null]`
/// (`Option<X>`) read as X's own.
fn prop<'a>(doc: &'a Value, schema: &str, field: &str) -> &'a Value {
    let p = &doc["components"]["schemas"][schema]["properties"][field];
    assert!(!p.is_null(), "{schema}.{field} is not in the document");
    p
}

/// The keyword of `schema.field`, as a number or a bool.
fn kw(doc: &Value, schema: &str, field: &str, keyword: &str) -> Value {
    prop(doc, schema, field)[keyword].clone()
}

fn is_nullable(p: &Value) -> bool {
    p["type"]
        .as_array()
        .is_some_and(|t| t.iter().any(|t| t == "null"))
        || p["oneOf"]
            .as_array()
            .is_some_and(|o| o.iter().any(|s| s["type"] == "null"))
}

#[test]
fn bounds_match_the_cores_limits_field_by_field() {
    let d = doc();
    let l = meta().limits;
    // (schema, field, keyword, the core's value)
    let table: Vec<(&str, &str, &str, Value)> = vec![
        ("SimOptions", "samples", "minimum", json!(MIN_SAMPLES)),
        ("SimOptions", "samples", "maximum", json!(l.sim_samples_max)),
        (
            "SimOptions",
            "duration_s",
            "maximum",
            json!(l.sim_duration_max_s),
        ),
        ("SimOptions", "duration_s", "exclusiveMinimum", json!(0)),
        ("SimOptions", "t_h_steps", "maxItems", json!(MAX_T_H_STEPS)),
        ("SimOptions", "v_c", "minimum", json!(0)),
        ("SimOptions", "v_r", "minimum", json!(0)),
        ("SimOptions", "v_e", "minimum", json!(0)),
        ("SimOptions", "x_stop_m", "exclusiveMinimum", json!(0)),
        ("SimOptions", "y_stop_m", "exclusiveMinimum", json!(0)),
        (
            "SimOptions",
            "stop_stiffness_n_per_m",
            "exclusiveMinimum",
            json!(0),
        ),
        ("FitFields", "unknowns", "minItems", json!(1)),
        (
            "FitFields",
            "unknowns",
            "maxItems",
            json!(l.fit_unknowns_max),
        ),
        ("FitFields", "unknowns", "uniqueItems", json!(true)),
        ("SaveRequest", "name", "minLength", json!(1)),
        ("SaveRequest", "name", "maxLength", json!(l.name_max_chars)),
        (
            "SaveRequest",
            "name",
            "maxLength",
            json!(configs::NAME_MAX_CHARS),
        ),
        ("SaveRequest", "note", "maxLength", json!(l.note_max_chars)),
        ("MonteCarloRequest", "samples", "minimum", json!(1)),
        (
            "MonteCarloRequest",
            "samples",
            "maximum",
            json!(l.monte_carlo_samples_max),
        ),
        (
            "MonteCarloView",
            "samples",
            "maximum",
            json!(l.monte_carlo_samples_max),
        ),
        ("HarmonicBalanceRequest", "harmonics", "minimum", json!(1)),
        (
            "HarmonicBalanceRequest",
            "harmonics",
            "maximum",
            json!(l.harmonics_max),
        ),
        (
            "LocusOptions",
            "points",
            "maximum",
            json!(l.locus_points_max),
        ),
        ("AxisOptions", "points", "maximum", json!(l.map_side_max)),
        ("SweepRange", "points", "maximum", json!(l.sweep_points_max)),
        ("DesignRequest", "variables", "minProperties", json!(1)),
        (
            "DesignRequest",
            "variables",
            "maxProperties",
            json!(l.design_variables_max),
        ),
        (
            "DesignSpec",
            "variables",
            "maxProperties",
            json!(l.design_variables_max),
        ),
        (
            "DesignRequest",
            "starts",
            "maximum",
            json!(l.design_starts_max),
        ),
        ("DesignSpec", "starts", "maximum", json!(design::MAX_STARTS)),
        (
            "ParetoRequest",
            "points",
            "maximum",
            json!(l.design_front_points_max),
        ),
        (
            "LessonRequest",
            "title",
            "maxLength",
            json!(lesson::TITLE_MAX_CHARS),
        ),
        ("LessonRequest", "steps", "minItems", json!(1)),
        (
            "LessonRequest",
            "steps",
            "maxItems",
            json!(lesson::STEPS_MAX),
        ),
        (
            "StepRequest",
            "title",
            "maxLength",
            json!(lesson::TITLE_MAX_CHARS),
        ),
        ("StepRequest", "note", "maxLength", json!(l.note_max_chars)),
        (
            "StepRequest",
            "present",
            "maxItems",
            json!(lesson::PRESENT_MAX),
        ),
        (
            "StepRequest",
            "zoom",
            "maxProperties",
            json!(lesson::ZOOM_MAX),
        ),
        (
            "QuestionRequest",
            "prompt",
            "maxLength",
            json!(lesson::PROMPT_MAX_CHARS),
        ),
        (
            "QuestionRequest",
            "choices",
            "minItems",
            json!(lesson::CHOICES_MIN),
        ),
        (
            "QuestionRequest",
            "choices",
            "maxItems",
            json!(lesson::CHOICES_MAX),
        ),
        (
            "QuestionRequest",
            "unit",
            "maxLength",
            json!(lesson::UNIT_MAX_CHARS),
        ),
        ("LessonAt", "step", "maximum", json!(lesson::STEPS_MAX - 1)),
        (
            "Answer",
            "choice",
            "maximum",
            json!(lesson::CHOICES_MAX - 1),
        ),
    ];
    let mut wrong = Vec::new();
    for (schema, field, keyword, want) in &table {
        let got = kw(&d, schema, field, keyword);
        let same = match (got.as_f64(), want.as_f64()) {
            (Some(g), Some(w)) => g == w,
            _ => got == *want,
        };
        if !same {
            wrong.push(format!(
                "{schema}.{field}.{keyword}: {got} in the document, {want} in the core"
            ));
        }
    }
    // The items of a list of text, and a map's keys.
    let choice = &prop(&d, "QuestionRequest", "choices")["items"];
    if choice["minLength"] != json!(1) || choice["maxLength"] != json!(lesson::CHOICE_MAX_CHARS) {
        wrong.push(format!("QuestionRequest.choices.items: {choice}"));
    }
    let zoom = prop(&d, "StepRequest", "zoom");
    let key = zoom["propertyNames"]["pattern"].as_str().unwrap_or("");
    if key != format!("^[a-z_.]{{1,{}}}$", lesson::ZOOM_KEY_MAX_CHARS) {
        wrong.push(format!("StepRequest.zoom.propertyNames: {key}"));
    }
    let bx = &zoom["additionalProperties"];
    if bx["minItems"] != json!(4) || bx["maxItems"] != json!(4) {
        wrong.push(format!("StepRequest.zoom's box: {bx}"));
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

#[test]
fn every_parameter_and_load_field_has_its_sign() {
    let d = doc();
    let m = meta();
    let schemas = &d["components"]["schemas"];
    for p in &m.params {
        let s = &schemas["Overrides"]["properties"][p.name.as_str()];
        let (kw, other) = match p.constraint {
            Constraint::Positive => ("exclusiveMinimum", "minimum"),
            Constraint::NonNegative => ("minimum", "exclusiveMinimum"),
        };
        assert_eq!(s[kw], json!(0), "{}: {s}", p.name.as_str());
        assert!(s[other].is_null(), "{}: {s}", p.name.as_str());
        let tol = &schemas["ToleranceMap"]["properties"][p.name.as_str()];
        assert_eq!(
            tol["exclusiveMaximum"].as_f64(),
            Some(m.limits.tolerance_below),
            "{tol}"
        );
        assert_eq!(tol["minimum"], json!(0), "{tol}");
    }
    assert_eq!(schemas["Overrides"]["additionalProperties"], json!(false));
    // A load: one object per kind, its fields and no other, each required but an optional one.
    let kinds = schemas["Load"]["oneOf"]
        .as_array()
        .expect("Load is a oneOf");
    assert_eq!(kinds.len(), m.load_kinds.len());
    for (k, s) in m.load_kinds.iter().zip(kinds) {
        assert_eq!(s["properties"]["kind"]["enum"], json!([k.kind]), "{s}");
        assert_eq!(s["additionalProperties"], json!(false), "{}", k.kind);
        let mut required: Vec<&str> = k
            .fields
            .iter()
            .filter(|f| !f.optional)
            .map(|f| f.name)
            .collect();
        required.push("kind");
        let mut got: Vec<&str> = s["required"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_str().unwrap())
            .collect();
        required.sort();
        got.sort();
        assert_eq!(got, required, "{}", k.kind);
        assert_eq!(
            s["properties"].as_object().unwrap().len(),
            k.fields.len() + 1,
            "{}",
            k.kind
        );
        for f in k.fields {
            let p = &s["properties"][f.name];
            let kw = if f.zero_allowed {
                "minimum"
            } else {
                "exclusiveMinimum"
            };
            assert_eq!(p[kw], json!(0), "{}.{}: {p}", k.kind, f.name);
        }
    }
}

#[test]
fn what_is_required_is_not_nullable() {
    // A field the server requires is required in the document and not `null`: the request
    // types keep it an `Option` only to name it when it is missing.
    let d = doc();
    let mut wrong = Vec::new();
    for (name, s) in d["components"]["schemas"].as_object().unwrap() {
        let Some(required) = s["required"].as_array() else {
            continue;
        };
        for field in required {
            let p = &s["properties"][field.as_str().unwrap()];
            if is_nullable(p) {
                wrong.push(format!("{name}.{field}"));
            }
        }
    }
    assert!(wrong.is_empty(), "required but nullable: {wrong:?}");
    for (schema, field) in [
        ("SaveRequest", "name"),
        ("SaveRequest", "params"),
        ("LessonRequest", "title"),
        ("LessonRequest", "steps"),
        ("StepRequest", "title"),
        ("StepRequest", "view"),
        ("QuestionRequest", "prompt"),
        ("QuestionRequest", "kind"),
        ("FitFields", "unknowns"),
        ("FitFields", "targets"),
        ("DesignRequest", "variables"),
    ] {
        let req = &d["components"]["schemas"][schema]["required"];
        assert!(
            req.as_array().unwrap().iter().any(|f| f == field),
            "{schema}.{field} is not required: {req}"
        );
    }
    // A text the server trims must hold more than spaces.
    for (schema, field) in [
        ("SaveRequest", "name"),
        ("LessonRequest", "title"),
        ("StepRequest", "title"),
        ("QuestionRequest", "prompt"),
    ] {
        assert_eq!(
            kw(&d, schema, field, "pattern"),
            json!(configs::NOT_ONLY_SPACES),
            "{schema}.{field}"
        );
    }
}

#[test]
fn a_query_declares_what_its_body_would() {
    // GET /api/analysis: the load's fields and the stroke under their prefixes, each with its
    // bound, not the axis options the sweep takes.
    let d = doc();
    let params = d["paths"]["/api/analysis"]["get"]["parameters"]
        .as_array()
        .unwrap();
    let by = |n: &str| params.iter().find(|p| p["name"] == n).map(|p| &p["schema"]);
    assert!(by("linear_from").is_none() && by("load_from").is_none());
    assert_eq!(
        by("linear_y_amplitude_m").unwrap()["exclusiveMinimum"],
        json!(0)
    );
    let kinds: Vec<&str> = meta().load_kinds.iter().map(|k| k.kind).collect();
    assert_eq!(by("load_kind").unwrap()["enum"], json!(kinds));
    assert_eq!(by("load_b_load").unwrap()["minimum"], json!(0));
    assert_eq!(
        by("load_motor_constant_n_per_a").unwrap()["exclusiveMinimum"],
        json!(0)
    );
}

#[test]
fn a_whole_number_written_with_a_zero_fraction_is_taken() {
    // JSON Schema counts 53.0 as the integer 53: the server reads it so.
    let s = Server::start();
    let (status, v) = s.post_json(
        "/api/monte-carlo",
        &json!({"tolerances": {"k_p": 0.05}, "samples": 20.0, "seed": 3.0}),
    );
    assert_eq!(status, 200, "{v}");
    assert_eq!(v["samples"], json!(20));
    let (status, v) = s.post_json(
        "/api/monte-carlo",
        &json!({"tolerances": {"k_p": 0.05}, "samples": 20.5}),
    );
    assert_eq!(status, 422, "{v}");
    assert_eq!(v["fields"][0]["field"], "samples");
}

/// Whether `value` has the shape `schema` documents: `$ref`s followed, `oneOf` any one branch,
/// an object's required properties present and none undocumented, an array's items, a type. Not
/// a full JSON Schema validator (schemathesis is one): enough to see a response described by
/// another type's schema.
fn conforms(doc: &Value, schema: &Value, value: &Value, at: &str) -> Result<(), String> {
    if let Some(r) = schema["$ref"].as_str() {
        let name = r.trim_start_matches("#/components/schemas/");
        return conforms(doc, &doc["components"]["schemas"][name], value, at);
    }
    if let Some(branches) = schema["oneOf"].as_array() {
        let errs: Vec<String> = branches
            .iter()
            .filter_map(|b| conforms(doc, b, value, at).err())
            .collect();
        return if errs.len() < branches.len() {
            Ok(())
        } else {
            Err(errs.join(" | "))
        };
    }
    let types: Vec<&str> = match &schema["type"] {
        Value::String(t) => vec![t.as_str()],
        Value::Array(ts) => ts.iter().filter_map(Value::as_str).collect(),
        _ => vec![],
    };
    let is = |t: &str| match value {
        Value::Null => t == "null",
        Value::Bool(_) => t == "boolean",
        Value::Number(n) => t == "number" || (t == "integer" && (n.is_i64() || n.is_u64())),
        Value::String(_) => t == "string",
        Value::Array(_) => t == "array",
        Value::Object(_) => t == "object",
    };
    if !types.is_empty() && !types.iter().any(|t| is(t)) {
        return Err(format!("{at}: {value} is not {types:?}"));
    }
    match value {
        Value::Object(o) if schema["properties"].is_object() => {
            let props = schema["properties"].as_object().unwrap();
            for k in schema["required"].as_array().into_iter().flatten() {
                let k = k.as_str().unwrap();
                if !o.contains_key(k) {
                    return Err(format!("{at}: no required {k}"));
                }
            }
            for (k, v) in o {
                let Some(p) = props.get(k) else {
                    return Err(format!("{at}: {k} is not documented"));
                };
                conforms(doc, p, v, &format!("{at}.{k}"))?;
            }
            Ok(())
        }
        Value::Array(items) if schema["items"].is_object() => {
            for (i, v) in items.iter().enumerate() {
                conforms(doc, &schema["items"], v, &format!("{at}[{i}]"))?;
            }
            Ok(())
        }
        _ => Ok(()),
    }
}

#[test]
fn responses_have_the_shape_their_schemas_give() {
    // Each answer with every optional part there (the Monte Carlo's onset histogram, which
    // another type's schema of the same name once replaced), checked against its operation's
    // documented 200 response.
    let s = Server::start();
    let d = doc();
    for (path, body) in [
        (
            "/api/monte-carlo",
            json!({"preset": "b10b", "tolerances": {"k_d": 0.1}, "samples": 300, "seed": 1}),
        ),
        ("/api/analysis", json!({"preset": "b10b"})),
        ("/api/sensitivity", json!({"preset": "b10b"})),
    ] {
        let (status, v) = s.post_json(path, &body);
        assert_eq!(status, 200, "{path}: {v}");
        if path == "/api/monte-carlo" {
            assert!(v["onset_histogram"].is_object(), "{v}");
        }
        let schema =
            &d["paths"][path]["post"]["responses"]["200"]["content"]["application/json"]["schema"];
        assert!(!schema.is_null(), "{path} documents no 200");
        conforms(&d, schema, &v, path).unwrap_or_else(|e| panic!("{path}: {e}"));
    }
    // The two histograms, each under a name of its own (utoipa names a schema by its type's
    // name and keeps the last of two alike).
    assert!(d["components"]["schemas"]["AnswerHistogram"].is_object());
    assert_eq!(
        d["components"]["schemas"]["Histogram"]["properties"]["from_k"]["type"],
        "number"
    );
}
