//! JSON handlers: read the request into a preset, parameter overrides and a locus request, call
//! the library, serialize. No maths here.

use axum::Json;
use axum::body::Bytes;
use axum::extract::{Query, RawQuery, State};
use serde::Serialize;
use serde::de::DeserializeOwned;
use serde_json::{Map, Value};
use utoipa::ToSchema;

use stirling_lab::analysis::AnalysisError;
use stirling_lab::analysis::design_map::{Axis, DesignMap, default_axes, default_axis, design_map};
use stirling_lab::analysis::locus::{Locus, LocusRequest, Spacing, locus};
use stirling_lab::analysis::summary::default_loci;
use stirling_lab::analysis::{Bode, Pole, Summary, summarize, tolerance};
use stirling_lab::model::{ParamName, ParamValues, Params, Preset, presets};

use super::AppState;
use super::error::{ApiError, ApiFieldError};

/// `GET /api/health`
#[derive(Serialize, ToSchema)]
pub struct Health {
    status: &'static str,
    version: &'static str,
}

#[utoipa::path(get, path = "/api/health", tag = "service",
    responses((status = 200, description = "The server is up", body = Health)))]
pub async fn health() -> Json<Health> {
    Json(Health {
        status: "ok",
        version: env!("CARGO_PKG_VERSION"),
    })
}

#[utoipa::path(get, path = "/api/presets", tag = "model",
    responses((status = 200, description = "Every preset with its parameters and provenance", body = [Preset])))]
pub async fn list_presets() -> Json<&'static [Preset]> {
    Json(presets::all())
}

/// Where the swept parameter's current value sits on the locus, and the poles there.
#[derive(Debug, Serialize, ToSchema)]
pub struct Operating {
    pub value: f64,
    pub poles: Vec<Pole>,
}

/// A root locus with the operating point marked.
#[derive(Debug, Serialize, ToSchema)]
pub struct LocusResponse {
    #[serde(flatten)]
    pub locus: Locus,
    pub operating: Operating,
}

/// The preset a request started from.
#[derive(Debug, Serialize, ToSchema)]
pub struct PresetRef {
    pub id: String,
    pub name: String,
    pub provenance: String,
    /// Measured on the real engine, where known (12.82 Hz for the B-10B).
    pub measured_frequency_hz: Option<f64>,
}

/// Everything one redraw of the dashboard needs.
#[derive(Debug, Serialize, ToSchema)]
pub struct AnalysisResponse {
    #[serde(flatten)]
    pub summary: Summary,
    pub params: ParamValues,
    pub preset: PresetRef,
    pub bode: Bode,
    pub locus: LocusResponse,
}

/// What a request asks for, once read and validated.
pub struct Resolved {
    pub preset: &'static Preset,
    pub params: Params,
    pub locus: LocusRequest,
}

/// Keys of a locus request in a query string (`locus_param=b_p&locus_from=0...` on
/// `/api/analysis`, `param=b_p&from=0...` on `/api/locus`).
struct LocusKeys {
    prefix: &'static str,
}

impl LocusKeys {
    fn strip<'a>(&self, key: &'a str) -> Option<&'a str> {
        key.strip_prefix(self.prefix)
            .filter(|k| ["param", "from", "to", "points", "spacing"].contains(k))
    }
}

/// The preset a request names (default b10b) with its parameter overrides applied and validated;
/// every problem goes to `errors`.
pub fn read_params(
    preset: Option<&Value>,
    overrides: &[(String, Value)],
    errors: &mut Vec<ApiFieldError>,
) -> (&'static Preset, Option<Params>) {
    let preset = match preset {
        None => presets::b10b(),
        Some(Value::String(id)) => match presets::find(id) {
            Some(p) => p,
            None => {
                let ids: Vec<&str> = presets::all().iter().map(|p| p.id).collect();
                errors.push(ApiFieldError::new(
                    "preset",
                    Value::String(id.clone()),
                    format!("unknown preset (known: {})", ids.join(", ")),
                ));
                presets::b10b()
            }
        },
        Some(other) => {
            errors.push(ApiFieldError::new(
                "preset",
                other.clone(),
                "must be a string",
            ));
            presets::b10b()
        }
    };

    let mut values = preset.params.values();
    for (key, raw) in overrides {
        let name = match key.parse::<ParamName>() {
            Ok(n) => n,
            Err(e) => {
                errors.push(ApiFieldError::new(key.as_str(), raw.clone(), e.to_string()));
                continue;
            }
        };
        match number(raw) {
            Some(v) => values.set(name, v),
            None => errors.push(ApiFieldError::new(
                key.as_str(),
                raw.clone(),
                "must be a number",
            )),
        }
    }
    let params = match Params::new(values) {
        Ok(p) => Some(p),
        Err(e) => {
            errors.extend(e.0.into_iter().map(ApiFieldError::from));
            None
        }
    };
    (preset, params)
}

/// Reads a preset id, parameter overrides and locus fields into a validated request, collecting
/// every problem before answering.
fn resolve(
    preset: Option<&Value>,
    overrides: &[(String, Value)],
    locus_fields: &[(String, Value)],
    mut errors: Vec<ApiFieldError>,
) -> Result<Resolved, ApiError> {
    let (preset, params) = read_params(preset, overrides, &mut errors);
    let locus = read_locus(locus_fields, params.as_ref(), &mut errors);
    match (params, locus) {
        (Some(params), Some(locus)) if errors.is_empty() => Ok(Resolved {
            preset,
            params,
            locus,
        }),
        _ => Err(ApiError::Invalid(errors)),
    }
}

/// A JSON number, or a string holding one (query strings carry only text).
fn number(v: &Value) -> Option<f64> {
    match v {
        Value::Number(n) => n.as_f64(),
        Value::String(s) => s.trim().parse().ok(),
        _ => None,
    }
}

fn read_locus(
    fields: &[(String, Value)],
    params: Option<&Params>,
    errors: &mut Vec<ApiFieldError>,
) -> Option<LocusRequest> {
    let get = |k: &str| fields.iter().find(|(key, _)| key == k).map(|(_, v)| v);
    let mut bad = |field: &str, v: &Value, reason: &str| {
        errors.push(ApiFieldError::new(
            format!("locus.{field}"),
            v.clone(),
            reason,
        ))
    };
    let param = match get("param") {
        None => ParamName::TH,
        Some(v) => match v.as_str().map(str::parse::<ParamName>) {
            Some(Ok(p)) => p,
            Some(Err(e)) => {
                bad("param", v, &e.to_string());
                return None;
            }
            None => {
                bad("param", v, "must be a parameter name");
                return None;
            }
        },
    };
    let mut num = |field: &str| -> Result<Option<f64>, ()> {
        match get(field) {
            None => Ok(None),
            Some(v) => number(v).map(Some).ok_or_else(|| {
                bad(field, v, "must be a number");
            }),
        }
    };
    let (from, to, points) = (num("from"), num("to"), num("points"));
    let spacing = match get("spacing") {
        None => Some(Spacing::Linear),
        Some(v) => match v.as_str() {
            Some("linear") => Some(Spacing::Linear),
            Some("log") => Some(Spacing::Log),
            _ => {
                bad("spacing", v, "must be \"linear\" or \"log\"");
                None
            }
        },
    };
    let points = match points {
        Ok(Some(p)) if p.fract() != 0.0 || !(2.0..=5000.0).contains(&p) => {
            bad(
                "points",
                &Value::from(p),
                "must be a whole number from 2 to 5000",
            );
            return None;
        }
        Ok(p) => p.unwrap_or(400.0),
        Err(()) => return None,
    };
    let (Ok(from), Ok(to), Some(spacing)) = (from, to, spacing) else {
        return None;
    };
    let params = params?;
    // The range the dashboard draws for this parameter when none is given.
    let (dflt_from, dflt_to) = default_loci(params, 2)
        .into_iter()
        .find(|r| r.param == param)
        .map(|r| (r.from, r.to))
        .unwrap_or_else(|| {
            let v = params.get(param);
            if param.may_be_zero() {
                (0.0, (2.0 * v).max(1.0))
            } else {
                (v / 2.0, 2.0 * v)
            }
        });
    let (from, to) = (from.unwrap_or(dflt_from), to.unwrap_or(dflt_to));
    let req = LocusRequest {
        param,
        from,
        to,
        points: points as usize,
        spacing,
    };
    if let Err(e) = req.check(params) {
        let ApiError::Invalid(fields) = ApiError::from(e) else {
            return None;
        };
        errors.extend(fields);
        return None;
    }
    Some(req)
}

fn analysis(state: &AppState, r: Resolved) -> Result<AnalysisResponse, ApiError> {
    let (summary, bode) = summarize(&r.params, tolerance::BODE_POINTS)?;
    let locus = state.loci.locus(&r.params, &r.locus)?;
    let operating = Operating {
        value: r.params.get(r.locus.param),
        poles: summary.poles.clone(),
    };
    Ok(AnalysisResponse {
        summary,
        params: r.params.values(),
        preset: preset_ref(r.preset),
        bode,
        locus: LocusResponse { locus, operating },
    })
}

pub fn preset_ref(p: &Preset) -> PresetRef {
    PresetRef {
        id: p.id.to_string(),
        name: p.name.clone(),
        provenance: p.provenance.to_string(),
        measured_frequency_hz: p.measured_frequency_hz,
    }
}

/// The body of `POST /api/analysis`.
#[derive(ToSchema)]
#[allow(dead_code)] // documents the body for OpenAPI; the handler reads it field by field
pub struct AnalysisRequest {
    /// Preset id to start from (default `b10b`).
    preset: Option<String>,
    /// Parameter overrides in SI units; any parameter left out comes from the preset.
    params: Option<Map<String, Value>>,
    locus: Option<LocusFields>,
}

/// The locus of a request: every field may be left out (t_h over the dashboard's range, 400
/// points, linear).
#[derive(ToSchema)]
#[allow(dead_code)] // documents the body for OpenAPI; the handler reads it field by field
pub struct LocusFields {
    param: Option<ParamName>,
    from: Option<f64>,
    to: Option<f64>,
    /// 2 to 5000.
    points: Option<u32>,
    spacing: Option<Spacing>,
}

#[utoipa::path(post, path = "/api/analysis", tag = "analysis",
    request_body = AnalysisRequest,
    responses(
        (status = 200, description = "The redraw bundle", body = AnalysisResponse),
        (status = 400, description = "Malformed JSON", body = super::error::ErrorBody),
        (status = 422, description = "Unknown or invalid fields, each named", body = super::error::ErrorBody),
    ))]
pub async fn post_analysis(
    State(state): State<AppState>,
    body: Bytes,
) -> Result<Json<AnalysisResponse>, ApiError> {
    let mut b = Body::read(&body, &["locus"])?;
    let mut fields = Vec::new();
    match b.parts.remove("locus") {
        None => {}
        Some(Value::Object(m)) => {
            for (k, v) in m {
                if (LocusKeys { prefix: "" }).strip(&k).is_some() {
                    fields.push((k, v));
                } else {
                    b.errors.push(ApiFieldError::new(
                        format!("locus.{k}"),
                        v,
                        "unknown field (known: param, from, to, points, spacing)",
                    ));
                }
            }
        }
        Some(v) => b
            .errors
            .push(ApiFieldError::new("locus", v, "must be an object")),
    }
    let locus = read_locus(&fields, b.params.as_ref(), &mut b.errors);
    let (preset, params) = b.finish()?;
    let locus = locus.ok_or(ApiError::Invalid(Vec::new()))?;
    let r = Resolved {
        preset,
        params,
        locus,
    };
    Ok(Json(analysis(&state, r)?))
}

/// The body as a JSON object, or 400.
pub fn json_object(body: &[u8]) -> Result<Map<String, Value>, ApiError> {
    let value: Value = serde_json::from_slice(body)
        .map_err(|e| ApiError::BadRequest(format!("the body is not valid JSON: {e}")))?;
    match value {
        Value::Object(obj) => Ok(obj),
        _ => Err(ApiError::BadRequest(
            "the body must be a JSON object".into(),
        )),
    }
}

/// A JSON body read as `{preset?, params?, <parts>}`: the preset, the validated parameters, the
/// named parts still as JSON, and every problem found so far. Unknown keys are named.
pub struct Body {
    pub preset: &'static Preset,
    pub params: Option<Params>,
    /// Whether the body had a `params` key at all.
    pub params_given: bool,
    pub parts: Map<String, Value>,
    pub errors: Vec<ApiFieldError>,
}

impl Body {
    pub fn read(bytes: &[u8], parts: &[&str]) -> Result<Body, ApiError> {
        let obj = json_object(bytes)?;
        let mut errors = Vec::new();
        let mut preset = None;
        let mut overrides = Vec::new();
        let mut named = Map::new();
        let params_given = obj.contains_key("params");
        for (k, v) in obj {
            match (k.as_str(), v) {
                ("preset", v) => preset = Some(v),
                ("params", Value::Object(m)) => overrides.extend(m),
                ("params", v) => errors.push(ApiFieldError::new(k, v, "must be an object")),
                (name, v) if parts.contains(&name) => {
                    named.insert(k, v);
                }
                (_, v) => errors.push(ApiFieldError::new(
                    k,
                    v,
                    format!(
                        "unknown field (known: preset, params, {})",
                        parts.join(", ")
                    ),
                )),
            }
        }
        let (preset, params) = read_params(preset.as_ref(), &overrides, &mut errors);
        Ok(Body {
            preset,
            params,
            params_given,
            parts: named,
            errors,
        })
    }

    /// A part by serde, its default when left out; a bad field is named by its path.
    pub fn part<T: DeserializeOwned + Default>(&mut self, name: &str) -> Option<T> {
        let Some(v) = self.parts.get(name) else {
            return Some(T::default());
        };
        match deserialize_part(name, v) {
            Ok(t) => Some(t),
            Err(e) => {
                self.errors.push(e);
                None
            }
        }
    }

    /// Checks what depends on the parameters (defaults scale with the engine) even when the
    /// parameters themselves are bad, against the preset's, so every problem is named at once.
    pub fn check<T>(&mut self, f: impl FnOnce(&Params) -> Result<T, AnalysisError>) -> Option<T> {
        let p = self.params.unwrap_or(self.preset.params);
        match f(&p) {
            Ok(t) => Some(t),
            Err(AnalysisError::Invalid { fields }) => {
                self.errors
                    .extend(fields.into_iter().map(ApiFieldError::from));
                None
            }
            Err(e) => {
                self.errors
                    .push(ApiFieldError::new("params", Value::Null, e.to_string()));
                None
            }
        }
    }

    /// The parameters, or every problem found so far.
    pub fn finish(self) -> Result<(&'static Preset, Params), ApiError> {
        match self.params {
            Some(p) if self.errors.is_empty() => Ok((self.preset, p)),
            _ => Err(ApiError::Invalid(self.errors)),
        }
    }
}

/// A part of a body read by serde; a bad field is named `<prefix>.<path>` with the value found
/// there.
pub fn deserialize_part<T: serde::de::DeserializeOwned>(
    prefix: &str,
    v: &Value,
) -> Result<T, ApiFieldError> {
    serde_path_to_error::deserialize::<_, T>(v).map_err(|e| {
        let path = e.path().to_string();
        let field = if path == "." {
            prefix.to_string()
        } else {
            format!("{prefix}.{path}")
        };
        let pointer: String = path
            .split('.')
            .filter(|s| !s.is_empty())
            .map(|s| format!("/{}", s.trim_matches(|c| c == '[' || c == ']')))
            .collect();
        let value = v.pointer(&pointer).cloned().unwrap_or_else(|| v.clone());
        ApiFieldError::new(field, value, e.into_inner().to_string())
    })
}

/// A query-string request as sent, before validation.
#[derive(Default)]
struct RawRequest {
    preset: Option<Value>,
    overrides: Vec<(String, Value)>,
    locus: Vec<(String, Value)>,
    /// Problems found while reading it, reported with the validation's.
    errors: Vec<ApiFieldError>,
}

impl RawRequest {
    fn resolve(self) -> Result<Resolved, ApiError> {
        resolve(
            self.preset.as_ref(),
            &self.overrides,
            &self.locus,
            self.errors,
        )
    }
}

/// Splits a query string into preset, overrides and locus fields (keys as `LocusKeys` strips).
fn split_query(q: &[(String, String)], keys: &LocusKeys) -> RawRequest {
    let mut raw = RawRequest::default();
    let RawRequest {
        preset,
        overrides,
        locus,
        errors,
    } = &mut raw;
    let mut seen = std::collections::HashSet::new();
    for (k, v) in q {
        if !seen.insert(k.as_str()) {
            errors.push(ApiFieldError::new(
                k.as_str(),
                Value::String(v.clone()),
                "given more than once",
            ));
            continue;
        }
        let value = Value::String(v.clone());
        if k == "preset" {
            *preset = Some(value);
        } else if let Some(lk) = keys.strip(k) {
            locus.push((lk.to_string(), value));
        } else {
            overrides.push((k.clone(), value));
        }
    }
    raw
}

fn query_pairs(raw: Option<String>) -> Result<Vec<(String, String)>, ApiError> {
    let raw = raw.unwrap_or_default();
    let Query(pairs) = Query::<Vec<(String, String)>>::try_from_uri(
        &format!("/?{raw}")
            .parse()
            .map_err(|_| ApiError::BadRequest("the query string is malformed".into()))?,
    )
    .map_err(|e| ApiError::BadRequest(format!("the query string is malformed: {e}")))?;
    Ok(pairs)
}

#[utoipa::path(get, path = "/api/analysis", tag = "analysis",
    params(
        ("preset" = Option<String>, Query, description = "Preset id (default b10b)"),
        ("locus_param" = Option<String>, Query, description = "Parameter the locus sweeps (default t_h)"),
        ("locus_from" = Option<f64>, Query, description = "Start of the sweep"),
        ("locus_to" = Option<f64>, Query, description = "End of the sweep"),
        ("locus_points" = Option<u32>, Query, description = "Points of the sweep (2-5000, default 400)"),
        ("locus_spacing" = Option<String>, Query, description = "linear or log"),
        ("t_h" = Option<f64>, Query, description = "Any parameter by its name overrides the preset: a, a_r, b, b_d, b_p, k_d, k_p, m_d, m_p, p0, t_h, t_k, v_h0, v_k0"),
    ),
    responses(
        (status = 200, description = "The redraw bundle, as POST gives it", body = AnalysisResponse),
        (status = 422, description = "Unknown or invalid fields, each named", body = super::error::ErrorBody),
    ))]
pub async fn get_analysis(
    State(state): State<AppState>,
    RawQuery(raw): RawQuery,
) -> Result<Json<AnalysisResponse>, ApiError> {
    let pairs = query_pairs(raw)?;
    let r = split_query(&pairs, &LocusKeys { prefix: "locus_" }).resolve()?;
    Ok(Json(analysis(&state, r)?))
}

#[utoipa::path(get, path = "/api/locus", tag = "analysis",
    params(
        ("param" = Option<String>, Query, description = "Parameter to sweep (default t_h)"),
        ("from" = Option<f64>, Query, description = "Start of the sweep"),
        ("to" = Option<f64>, Query, description = "End of the sweep"),
        ("points" = Option<u32>, Query, description = "Points (2-5000, default 400)"),
        ("spacing" = Option<String>, Query, description = "linear or log"),
        ("preset" = Option<String>, Query, description = "Preset id (default b10b)"),
        ("t_h" = Option<f64>, Query, description = "Any parameter by its name overrides the preset"),
    ),
    responses(
        (status = 200, description = "The root locus with its axis crossings and operating point", body = LocusResponse),
        (status = 422, description = "Unknown or invalid fields, each named", body = super::error::ErrorBody),
    ))]
pub async fn get_locus(RawQuery(raw): RawQuery) -> Result<Json<LocusResponse>, ApiError> {
    let pairs = query_pairs(raw)?;
    let r = split_query(&pairs, &LocusKeys { prefix: "" }).resolve()?;
    let l = locus(&r.params, &r.locus)?;
    let summary_poles = stirling_lab::analysis::poles::closed_loop(
        &stirling_lab::analysis::poles::linear(&r.params)?,
    )?;
    Ok(Json(LocusResponse {
        locus: l,
        operating: Operating {
            value: r.params.get(r.locus.param),
            poles: summary_poles.iter().map(|&z| Pole::new(z)).collect(),
        },
    }))
}

#[utoipa::path(get, path = "/api/design-map", tag = "analysis",
    params(
        ("x_param" = Option<String>, Query, description = "Parameter along x (default t_h)"),
        ("x_from" = Option<f64>, Query, description = "Start of x"),
        ("x_to" = Option<f64>, Query, description = "End of x"),
        ("x_points" = Option<u32>, Query, description = "Cells along x (2-400, default 200)"),
        ("x_spacing" = Option<String>, Query, description = "linear or log"),
        ("y_param" = Option<String>, Query, description = "Parameter along y (default b_p)"),
        ("y_from" = Option<f64>, Query, description = "Start of y"),
        ("y_to" = Option<f64>, Query, description = "End of y"),
        ("y_points" = Option<u32>, Query, description = "Cells along y (2-400, default 200)"),
        ("y_spacing" = Option<String>, Query, description = "linear or log"),
        ("preset" = Option<String>, Query, description = "Preset id (default b10b)"),
        ("t_h" = Option<f64>, Query, description = "Any parameter by its name overrides the preset"),
    ),
    responses(
        (status = 200, description = "Growth rate and frequency of the dominant pole over the grid", body = DesignMap),
        (status = 422, description = "Unknown or invalid fields, each named", body = super::error::ErrorBody),
    ))]
pub async fn get_design_map(RawQuery(raw): RawQuery) -> Result<Json<DesignMap>, ApiError> {
    let pairs = query_pairs(raw)?;
    let mut raw = RawRequest::default();
    let mut axes: [Vec<(String, String)>; 2] = Default::default();
    for (k, v) in pairs {
        let axis = ["x_", "y_"]
            .iter()
            .position(|p| k.starts_with(p) && (LocusKeys { prefix: p }).strip(&k).is_some());
        match (k.as_str(), axis) {
            (_, Some(i)) => axes[i].push((k[2..].to_string(), v)),
            ("preset", _) => raw.preset = Some(Value::String(v)),
            _ => raw.overrides.push((k, Value::String(v))),
        }
    }
    let r = raw.resolve()?;
    let (mut dx, mut dy) = default_axes(&r.params, 200);
    // A chosen parameter brings its own default range.
    for (fields, axis) in axes.iter().zip([&mut dx, &mut dy]) {
        if let Some(name) = fields
            .iter()
            .find(|(k, _)| k == "param")
            .and_then(|(_, v)| v.parse::<ParamName>().ok())
        {
            *axis = default_axis(&r.params, name, 200);
        }
    }
    let mut errors = Vec::new();
    let x = read_axis("x", &axes[0], dx, &mut errors);
    let y = read_axis("y", &axes[1], dy, &mut errors);
    match (x, y) {
        (Some(x), Some(y)) if errors.is_empty() => Ok(Json(design_map(&r.params, &x, &y)?)),
        _ => Err(ApiError::Invalid(errors)),
    }
}

/// One axis of a design map from its query fields over the default axis.
fn read_axis(
    name: &str,
    fields: &[(String, String)],
    mut axis: Axis,
    errors: &mut Vec<ApiFieldError>,
) -> Option<Axis> {
    let mut ok = true;
    for (k, v) in fields {
        let mut bad = |reason: &str| {
            errors.push(ApiFieldError::new(
                format!("{name}.{k}"),
                Value::String(v.clone()),
                reason,
            ));
            ok = false;
        };
        let num = v.trim().parse::<f64>();
        match (k.as_str(), num) {
            ("param", _) => match v.parse::<ParamName>() {
                Ok(p) => axis.param = p,
                Err(e) => bad(&e.to_string()),
            },
            ("from", Ok(n)) => axis.from = n,
            ("to", Ok(n)) => axis.to = n,
            ("points", Ok(n)) if n.fract() == 0.0 && (2.0..=400.0).contains(&n) => {
                axis.points = n as usize
            }
            ("points", _) => bad("must be a whole number from 2 to 400"),
            ("spacing", _) => match v.as_str() {
                "linear" => axis.spacing = Spacing::Linear,
                "log" => axis.spacing = Spacing::Log,
                _ => bad("must be \"linear\" or \"log\""),
            },
            _ => bad("must be a number"),
        }
    }
    ok.then_some(axis)
}
