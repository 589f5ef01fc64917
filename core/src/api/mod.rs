//! The request/response contract both hosts serve. A request is read by serde into its typed
//! form (`decode`), resolved against the engine it names — defaults filled in, every problem
//! named at once — and run; the response is the library's own type, written as JSON. The server
//! answers `/api/{op}` with [`call`] or [`call_query`], the WebAssembly module in the page calls
//! the same functions: the same request gives the same bytes on both.

pub mod analysis;
pub mod configs;
pub mod decode;
pub mod design;
pub mod engine;
pub mod error;
pub mod lesson;
pub mod live;
pub mod meta;
pub mod nonlinear;
pub mod query;
pub mod uncertainty;

use serde::Serialize;
use serde::de::DeserializeOwned;
use serde_json::Value;

pub use analysis::LocusCache;
pub use error::{ApiError, ErrorBody, Problem};
pub use query::{Part, Shape};

use crate::model::{Params, Preset, presets};
pub use crate::numeric::Stop;

/// A request read and checked: its engine and what else it asks for.
pub struct Resolved<T> {
    pub preset: &'static Preset,
    pub params: Params,
    pub part: T,
}

/// What a host lends the work it runs.
#[derive(Default)]
pub struct Context {
    /// Loci computed before (the redraw path asks for the same one again and again).
    pub loci: LocusCache,
}

/// Every operation, by the name it has in `/api/{name}` and in the module's exports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Op {
    Meta,
    Presets,
    Analysis,
    Locus,
    DesignMap,
    Simulate,
    LoadSweep,
    Fit,
    CheckConfig,
    Sensitivity,
    MonteCarlo,
    HarmonicBalance,
    Design,
    StartHere,
}

impl Op {
    pub const ALL: [Op; 14] = [
        Op::Meta,
        Op::Presets,
        Op::Analysis,
        Op::Locus,
        Op::DesignMap,
        Op::Simulate,
        Op::LoadSweep,
        Op::Fit,
        Op::CheckConfig,
        Op::Sensitivity,
        Op::MonteCarlo,
        Op::HarmonicBalance,
        Op::Design,
        Op::StartHere,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Op::Meta => "meta",
            Op::Presets => "presets",
            Op::Analysis => "analysis",
            Op::Locus => "locus",
            Op::DesignMap => "design-map",
            Op::Simulate => "simulate",
            Op::LoadSweep => "load-sweep",
            Op::Fit => "fit",
            Op::CheckConfig => "configs/check",
            Op::Sensitivity => "sensitivity",
            Op::MonteCarlo => "monte-carlo",
            Op::HarmonicBalance => "harmonic-balance",
            Op::Design => "design",
            Op::StartHere => "start-here",
        }
    }

    pub fn from_name(name: &str) -> Option<Op> {
        Op::ALL.into_iter().find(|op| op.name() == name)
    }

    /// Whether it takes a request at all (meta and presets do not).
    pub fn takes_request(self) -> bool {
        !matches!(self, Op::Meta | Op::Presets)
    }

    /// How its GET query string maps onto its body.
    pub fn shape(self) -> &'static Shape {
        const SWEEP: &[&str] = &["param", "from", "to", "points", "spacing"];
        // The load and the stroke of its power: `load_kind=damper&load_b_load=2`.
        const LOAD: Part = Part {
            prefix: "load_",
            key: "load",
            fields: &crate::model::load::KEYS,
        };
        const LINEAR: Part = Part {
            prefix: "linear_",
            key: "linear",
            fields: &["y_amplitude_m"],
        };
        static NONE: Shape = Shape { parts: &[] };
        static ANALYSIS: Shape = Shape {
            parts: &[
                Part {
                    prefix: "locus_",
                    key: "locus",
                    fields: SWEEP,
                },
                LOAD,
                LINEAR,
            ],
        };
        static LOCUS: Shape = Shape {
            parts: &[
                LOAD,
                Part {
                    prefix: "",
                    key: "locus",
                    fields: SWEEP,
                },
            ],
        };
        static MAP: Shape = Shape {
            parts: &[
                LOAD,
                Part {
                    prefix: "x_",
                    key: "x",
                    fields: SWEEP,
                },
                Part {
                    prefix: "y_",
                    key: "y",
                    fields: SWEEP,
                },
            ],
        };
        match self {
            Op::Analysis => &ANALYSIS,
            Op::Locus => &LOCUS,
            Op::DesignMap => &MAP,
            _ => &NONE,
        }
    }
}

/// A set of operations, one bit each (`Op::bit`): what a host serves. The page's main thread
/// loads a module built for the redraw alone, so the rest of the core is left out of it; the
/// workers' module and the server serve every operation.
pub type Ops = u32;

impl Op {
    pub const fn bit(self) -> Ops {
        1 << self as u32
    }
}

/// Every operation.
pub const ALL_OPS: Ops = !0;
/// What the page's main thread asks on every input (the analysis, a locus of its own), and the
/// page's description of the model.
pub const REDRAW_OPS: Ops =
    Op::Meta.bit() | Op::Presets.bit() | Op::Analysis.bit() | Op::Locus.bit();
/// The nonlinear engine's work: the time domain, the load sweep, the harmonic balance, and
/// checking a configuration file (a saved view's simulation options, its stroke controller among
/// them, are resolved as a run resolves them: the linear module need not carry that code).
pub const NONLINEAR_OPS: Ops =
    Op::Simulate.bit() | Op::LoadSweep.bit() | Op::HarmonicBalance.bit() | Op::CheckConfig.bit();
/// The linear model's heavier work: the design map, the fit, the sensitivities, the Monte Carlo.
pub const LINEAR_OPS: Ops =
    Op::DesignMap.bit() | Op::Fit.bit() | Op::Sensitivity.bit() | Op::MonteCarlo.bit();
/// Design to requirements and "Start it here": the solver, and the full analysis every design it
/// returns is checked by (in the linear module they would take it past issue 20's 300 kB).
pub const DESIGN_OPS: Ops = Op::Design.bit() | Op::StartHere.bit();

/// The page's WebAssembly modules, by name, with the operations each serves. The main thread
/// loads `redraw` to start; the workers load the others once the page has drawn. Each stays
/// small (a module holds the code of its own operations only), and every operation is in one.
pub const MODULES: [(&str, Ops); 4] = [
    ("redraw", REDRAW_OPS),
    ("nonlinear", NONLINEAR_OPS),
    ("linear", LINEAR_OPS),
    ("design", DESIGN_OPS),
];

/// The names of the operations in `ops`, in `Op::ALL` order.
pub fn op_names(ops: Ops) -> Vec<&'static str> {
    Op::ALL
        .into_iter()
        .filter(|op| ops & op.bit() != 0)
        .map(Op::name)
        .collect()
}

/// An answer: the HTTP status and the JSON body.
#[derive(Debug, Clone, PartialEq)]
pub struct Reply {
    pub status: u16,
    pub body: Vec<u8>,
}

impl Reply {
    fn of(r: Result<Vec<u8>, ApiError>) -> Reply {
        match r {
            Ok(body) => Reply { status: 200, body },
            Err(e) => Reply {
                status: e.status(),
                body: json(&e.body()),
            },
        }
    }
}

/// Room for the largest common answer (an analysis is about 100 KB), so the buffer is not grown
/// and copied on the way.
const REPLY_CAPACITY: usize = 120 * 1024;

fn json<T: Serialize>(v: &T) -> Vec<u8> {
    let mut out = Vec::with_capacity(REPLY_CAPACITY);
    serde_json::to_writer(&mut out, v).expect("the API's types serialize");
    out
}

/// `op` on a JSON body; long work gives up once `stop` is requested.
pub fn call(op: Op, body: &[u8], cx: &Context, stop: &Stop) -> Reply {
    call_in::<ALL_OPS>(op, body, cx, stop)
}

/// `call` in a host that serves only the operations of `OPS` (404 for the others): the code of
/// the others is not reached, so a module built with it leaves them out.
pub fn call_in<const OPS: Ops>(op: Op, body: &[u8], cx: &Context, stop: &Stop) -> Reply {
    if OPS & op.bit() == 0 {
        return Reply::of(Err(not_here(op)));
    }
    let value = if op.takes_request() {
        match decode::json_object(body) {
            Ok(v) => v,
            Err(e) => return Reply::of(Err(e)),
        }
    } else {
        Value::Null
    };
    Reply::of(run::<OPS>(op, value, Vec::new(), cx, stop))
}

/// The operation named `name` on a JSON body (404 for a name no operation has).
pub fn call_named(name: &str, body: &[u8], cx: &Context, stop: &Stop) -> Reply {
    call_named_in::<ALL_OPS>(name, body, cx, stop)
}

/// `call_named` in a host that serves only the operations of `OPS`.
pub fn call_named_in<const OPS: Ops>(name: &str, body: &[u8], cx: &Context, stop: &Stop) -> Reply {
    match Op::from_name(name) {
        Some(op) => call_in::<OPS>(op, body, cx, stop),
        None => Reply::of(Err(ApiError::NotFound(format!("no operation '{name}'")))),
    }
}

/// `op` on a GET query string; problems are named by the query keys.
pub fn call_query(op: Op, query: &str, cx: &Context, stop: &Stop) -> Reply {
    let shape = op.shape();
    let (value, problems) = query::to_json(query, shape);
    Reply::of(
        run::<ALL_OPS>(op, value, problems, cx, stop).map_err(|e| match e {
            ApiError::Invalid(p) => ApiError::Invalid(query::rename(p, shape)),
            e => e,
        }),
    )
}

/// Reads `value` as `Req`, resolves it and runs it; every problem of reading and of resolving
/// (and `problems` found before) is reported at once.
fn serve<Req: DeserializeOwned, R, Out: Serialize>(
    value: Value,
    mut problems: Vec<Problem>,
    resolve: impl FnOnce(Req, &mut Vec<Problem>) -> Option<R>,
    run: impl FnOnce(R) -> Result<Out, ApiError>,
) -> Result<Vec<u8>, ApiError> {
    let (req, found) = decode::read::<Req>(value);
    problems.extend(found);
    let resolved = req.and_then(|req| resolve(req, &mut problems));
    match resolved {
        Some(r) if problems.is_empty() => Ok(json(&run(r)?)),
        _ => Err(invalid(problems)),
    }
}

/// The problems, sorted by field and without repeats.
fn invalid(mut problems: Vec<Problem>) -> ApiError {
    problems.sort_by(|a, b| a.field.cmp(&b.field));
    problems.dedup_by(|a, b| a.field == b.field && a.reason == b.reason);
    ApiError::Invalid(problems)
}

/// Runs `op`, one of `OPS` (each arm is kept only where its bit is set, so a host serving fewer
/// operations carries none of the others' code).
fn run<const OPS: Ops>(
    op: Op,
    value: Value,
    problems: Vec<Problem>,
    cx: &Context,
    stop: &Stop,
) -> Result<Vec<u8>, ApiError> {
    use self::analysis as a;
    use self::nonlinear as n;
    use self::uncertainty as u;
    let on = |o: Op| OPS & o.bit() != 0;
    match op {
        Op::Meta if on(Op::Meta) => Ok(json(&meta::meta())),
        Op::Presets if on(Op::Presets) => Ok(json(&presets::all())),
        Op::Analysis if on(Op::Analysis) => {
            serve(value, problems, a::resolve_analysis, |r| a::analysis(r, cx))
        }
        Op::Locus if on(Op::Locus) => {
            serve(value, problems, a::resolve_analysis, |r| a::locus(r, cx))
        }
        Op::DesignMap if on(Op::DesignMap) => {
            serve(value, problems, a::resolve_design_map, |r| a::map(r, stop))
        }
        Op::Simulate if on(Op::Simulate) => serve(value, problems, n::resolve_simulate, |r| {
            n::simulate_run(r, stop)
        }),
        Op::LoadSweep if on(Op::LoadSweep) => serve(value, problems, n::resolve_load_sweep, |r| {
            n::load_sweep_run(r, stop)
        }),
        Op::Fit if on(Op::Fit) => serve(value, problems, n::resolve_fit, |r| n::fit_run(r, stop)),
        Op::Sensitivity if on(Op::Sensitivity) => {
            serve(value, problems, u::resolve_sensitivity, u::sensitivity_run)
        }
        Op::MonteCarlo if on(Op::MonteCarlo) => {
            serve(value, problems, u::resolve_monte_carlo, |r| {
                u::monte_carlo_run(r, stop)
            })
        }
        Op::Design if on(Op::Design) => serve(value, problems, design::resolve_design, |r| {
            design::design_run(r, stop)
        }),
        Op::StartHere if on(Op::StartHere) => {
            serve(value, problems, design::resolve_start_here, |r| {
                design::start_here_run(r, stop)
            })
        }
        Op::HarmonicBalance if on(Op::HarmonicBalance) => {
            serve(value, problems, u::resolve_harmonic_balance, |r| {
                u::harmonic_balance_run(r, stop)
            })
        }
        Op::CheckConfig if on(Op::CheckConfig) => {
            configs::check(value)
                .map(|c| json(&c))
                .map_err(|e| match e {
                    ApiError::Invalid(p) => invalid(p),
                    e => e,
                })
        }
        _ => Err(not_here(op)),
    }
}

/// The refusal of an operation a host does not serve.
fn not_here(op: Op) -> ApiError {
    ApiError::NotFound(format!(
        "the operation '{}' is not in this module",
        op.name()
    ))
}

#[cfg(test)]
mod module_tests {
    use super::*;

    #[test]
    fn every_operation_is_in_exactly_one_page_module() {
        for op in Op::ALL {
            let holders: Vec<&str> = MODULES
                .iter()
                .filter(|(_, ops)| ops & op.bit() != 0)
                .map(|(name, _)| *name)
                .collect();
            assert_eq!(holders.len(), 1, "{op:?} is in {holders:?}");
        }
        assert_eq!(
            op_names(REDRAW_OPS),
            ["meta", "presets", "analysis", "locus"]
        );
        assert_eq!(
            op_names(NONLINEAR_OPS),
            [
                "simulate",
                "load-sweep",
                "configs/check",
                "harmonic-balance"
            ]
        );
    }

    #[test]
    fn a_module_refuses_what_it_does_not_serve_and_answers_what_it_does() {
        let cx = Context::default();
        let stop = Stop::never();
        let here = call_named_in::<REDRAW_OPS>("simulate", b"{}", &cx, &stop);
        assert_eq!(here.status, 404);
        let body: Value = serde_json::from_slice(&here.body).unwrap();
        assert_eq!(
            body["error"],
            "the operation 'simulate' is not in this module"
        );
        let everywhere = call_named("analysis", b"{}", &cx, &stop);
        let redraw = call_named_in::<REDRAW_OPS>("analysis", b"{}", &cx, &stop);
        assert_eq!((redraw.status, &redraw.body), (200, &everywhere.body));
        assert_eq!(
            call_named_in::<NONLINEAR_OPS>("nothing", b"{}", &cx, &stop).status,
            404
        );
        // Refused before its body is read: not JSON at all, still a 404.
        assert_eq!(
            call_named_in::<REDRAW_OPS>("simulate", b"not json", &cx, &stop).status,
            404
        );
        // The server's query path serves every operation.
        assert_eq!(
            call_query(Op::DesignMap, "x_points=2&y_points=2", &cx, &stop).status,
            200
        );
    }

    #[test]
    fn every_operation_answers_in_the_full_host_and_only_meta_and_presets_read_no_body() {
        let cx = Context::default();
        let stop = Stop::never();
        for op in Op::ALL {
            let r = call(op, br#"{"no_such_field": 1}"#, &cx, &stop);
            let body: Value = serde_json::from_slice(&r.body).unwrap();
            if matches!(op, Op::Meta | Op::Presets) {
                assert_eq!(r.status, 200, "{op:?}: {body}");
                assert_eq!(call(op, b"", &cx, &stop).status, 200, "{op:?}");
            } else {
                // Read, and refused for the field it does not have: the operation is here.
                assert_eq!(r.status, 422, "{op:?}: {body}");
                assert!(
                    body["fields"]
                        .as_array()
                        .unwrap()
                        .iter()
                        .any(|p| p["field"] == "no_such_field"),
                    "{op:?}: {body}"
                );
                assert_eq!(call(op, b"", &cx, &stop).status, 400, "{op:?}");
            }
        }
    }

    #[test]
    fn a_query_is_read_by_its_operation_s_shape_and_a_key_it_has_not_is_refused() {
        let cx = Context::default();
        let stop = Stop::never();
        let locus = call_query(Op::Locus, "param=t_h&from=500&to=700&points=5", &cx, &stop);
        assert_eq!(
            locus.status,
            200,
            "{}",
            String::from_utf8_lossy(&locus.body)
        );
        // The sweep asked for, not the shown range's: its ends and its spacing.
        let body = br#"{"locus": {"param": "t_h", "from": 550, "to": 650, "points": 5, "spacing": "log"}}"#;
        let r = call(Op::Locus, body, &cx, &stop);
        let v: Value = serde_json::from_slice(&r.body).unwrap();
        let values = v["values"].as_array().unwrap();
        assert_eq!((r.status, &v["spacing"]), (200, &Value::from("log")), "{v}");
        assert_eq!(values[0], 550.0);
        assert_eq!(values[values.len() - 1], 650.0);
        // A problem found in the query refuses the request even where the rest makes one.
        let r = call_query(Op::Analysis, "bogus=1", &cx, &stop);
        assert_eq!(r.status, 422);
        let body: Value = serde_json::from_slice(&r.body).unwrap();
        assert_eq!(body["fields"][0]["field"], "bogus", "{body}");
    }

    #[test]
    fn problems_are_sorted_by_field_and_a_repeat_is_said_once() {
        let p = |field: &str, reason: &str| Problem::new(field, Value::Null, reason);
        let ApiError::Invalid(out) = invalid(vec![
            p("b", "must be positive"),
            p("a", "must be positive"),
            p("a", "must be positive"),
            p("a", "is unknown"),
        ]) else {
            panic!("not a 422");
        };
        let said: Vec<(&str, &str)> = out
            .iter()
            .map(|p| (p.field.as_str(), p.reason.as_str()))
            .collect();
        assert_eq!(
            said,
            [
                ("a", "must be positive"),
                ("a", "is unknown"),
                ("b", "must be positive")
            ]
        );
    }
}
