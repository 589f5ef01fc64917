//! Design under uncertainty over HTTP, against a real server on a loopback port: sensitivities,
//! the Monte Carlo, the harmonic balance and the fit's uncertainty — statuses, every bad field
//! named, and the shape of a valid answer.

mod common;

use common::{Server, fields};
use serde_json::{Value, json};

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("{v} is not a number"))
}

const PARAMS: [&str; 14] = [
    "a", "a_r", "b", "b_d", "b_p", "k_d", "k_p", "m_d", "m_p", "p0", "t_h", "t_k", "v_h0", "v_k0",
];

#[test]
fn sensitivity_gives_an_elasticity_per_parameter_and_figure() {
    let s = Server::start();
    let (status, v) = s.post_json("/api/sensitivity", &json!({"preset": "b10b"}));
    assert_eq!(status, 200, "{v}");
    for fig in ["onset_t_h_k", "frequency_hz", "critical_b_p"] {
        let e = v["elasticities"][fig].as_object().unwrap();
        assert_eq!(e.len(), 14, "{fig}");
        for p in PARAMS {
            num(&e[p]);
        }
    }
    assert_eq!(v["elasticities"]["onset_t_h_k"]["t_h"], 0.0);
    assert!((num(&v["elasticities"]["onset_t_h_k"]["t_k"]) - 1.0).abs() < 1e-9);
    assert_eq!(v["growth_per_log_param"].as_object().unwrap().len(), 14);
    assert!((num(&v["figures"]["onset_t_h_k"]) - 360.0).abs() < 0.01);
    assert!(v["undefined"].as_object().unwrap().is_empty());
    // No onset in range: null with its reason beside it.
    let (status, v) = s.post_json("/api/sensitivity", &json!({"params": {"b_p": 9000}}));
    assert_eq!(status, 200, "{v}");
    assert!(v["elasticities"]["onset_t_h_k"].is_null());
    assert!(v["undefined"]["onset_t_h_k"].is_string());
    let (status, v) = s.post_json(
        "/api/sensitivity",
        &json!({"params": {"t_h": -1}, "bogus": 1}),
    );
    assert_eq!(status, 422, "{v}");
    assert_eq!(fields(&v), ["bogus", "t_h"]);
}

#[test]
fn monte_carlo_answers_the_same_for_a_seed_and_bounds_its_answer() {
    let s = Server::start();
    let body =
        json!({"tolerances": {"k_d": 0.05, "b_p": 0.2, "t_h": 0.1}, "samples": 3000, "seed": 7});
    let (status, v) = s.post_json("/api/monte-carlo", &body);
    assert_eq!(status, 200, "{v}");
    assert_eq!(v["samples"], 3000);
    assert_eq!(v["seed"], 7);
    let p = num(&v["p_running"]);
    let ci = v["p_running_ci95"].as_array().unwrap();
    assert!(num(&ci[0]) <= p && p <= num(&ci[1]));
    for fig in ["onset_t_h_k", "frequency_hz"] {
        let q = &v[fig];
        assert!(
            num(&q["p05"]) <= num(&q["p50"]) && num(&q["p50"]) <= num(&q["p95"]),
            "{q}"
        );
    }
    assert_eq!(v["poles"]["re"].as_array().unwrap().len(), 1000);
    assert_eq!(v["onset_histogram"]["counts"].as_array().unwrap().len(), 40);
    let (_, again) = s.post_json("/api/monte-carlo", &body);
    assert_eq!(v, again);
    // The defaults: seed 1, 2000 samples.
    let (status, v) = s.post_json("/api/monte-carlo", &json!({"tolerances": {"k_d": 0.05}}));
    assert_eq!(status, 200, "{v}");
    assert_eq!(
        (v["samples"].as_u64(), v["seed"].as_u64()),
        (Some(2000), Some(1))
    );
}

#[test]
fn monte_carlo_names_every_bad_field() {
    let s = Server::start();
    let (status, v) = s.post_json(
        "/api/monte-carlo",
        &json!({"tolerances": {"k_d": 1.0, "b": -0.1, "zz": 0.1}, "samples": 30000}),
    );
    assert_eq!(status, 422, "{v}");
    let f = fields(&v);
    for want in ["tolerances.k_d", "tolerances.b", "tolerances.zz", "samples"] {
        assert!(f.contains(&want.to_string()), "{want} not in {f:?}");
    }
    let (status, v) = s.post_json("/api/monte-carlo", &json!({"tolerances": {"k_d": 0.0}}));
    assert_eq!(status, 422, "{v}");
    assert_eq!(fields(&v), ["tolerances"]);
    let (status, v) = s.post_json("/api/monte-carlo", &json!({"samples": 10}));
    assert_eq!(status, 422, "{v}");
    assert_eq!(fields(&v), ["tolerances"]);
    let (status, v) = s.post_json(
        "/api/monte-carlo",
        &json!({"tolerances": {"k_d": 0.1}, "samples": 0, "seed": -1}),
    );
    assert_eq!(status, 422, "{v}");
    assert_eq!(fields(&v), ["samples", "seed"]);
}

#[test]
fn harmonic_balance_predicts_a_limit_cycle_or_says_why_not() {
    let s = Server::start();
    let (status, v) = s.post_json(
        "/api/harmonic-balance",
        &json!({"load": {"kind": "damper", "b_load": 2.0}}),
    );
    assert_eq!(status, 200, "{v}");
    assert_eq!(v["converged"], true, "{v}");
    assert!(v["reason"].is_null());
    for k in [
        "frequency_hz",
        "x_amplitude_m",
        "y_amplitude_m",
        "phase_deg",
        "pv_work_j",
        "load_power_w",
    ] {
        assert!(num(&v[k]) > 0.0, "{k}");
    }
    let d = &v["describing_function"];
    let n = d["y_amplitude_m"].as_array().unwrap().len();
    for k in [
        "feedback_gain",
        "frequency_hz",
        "minus_inverse_n_re",
        "minus_inverse_n_im",
    ] {
        assert_eq!(d[k].as_array().unwrap().len(), n, "{k}");
    }
    assert!(num(&v["intersection"]["re"]) < 0.0);
    assert_eq!(
        v["config"]["load"],
        json!({"kind": "damper", "b_load": 2.0})
    );
    let (status, v) = s.post_json("/api/harmonic-balance", &json!({"preset": "b10b-cold"}));
    assert_eq!(status, 200, "{v}");
    assert_eq!(v["converged"], false);
    assert!(v["reason"].as_str().unwrap().contains("stalls"));
    assert!(v["frequency_hz"].is_null() && v["intersection"].is_null());
    let (status, v) = s.post_json(
        "/api/harmonic-balance",
        &json!({"sim": {"v_c": -1}, "params": {"m_p": 0}}),
    );
    assert_eq!(status, 422, "{v}");
    assert_eq!(fields(&v), ["m_p", "sim.v_c"]);
}

#[test]
fn fit_says_how_sure_it_is_when_given_the_targets_uncertainties() {
    let s = Server::start();
    let fit = json!({
        "unknowns": ["k_d", "k_p"],
        "targets": {"onset_t_h_k": 360.0, "frequency_hz": 12.87},
        "uncertainties": {"onset_t_h_k": 2.0, "frequency_hz": 0.05}
    });
    let (status, v) = s.post_json(
        "/api/fit",
        &json!({"params": {"k_d": 650, "k_p": 1000}, "fit": fit}),
    );
    assert_eq!(status, 200, "{v}");
    let u = &v["uncertainty"];
    for p in ["k_d", "k_p"] {
        let sd = num(&u["sd"][p]);
        let ci = u["ci95"][p].as_array().unwrap();
        assert!(
            sd > 0.0 && num(&ci[0]) < num(&v["params"][p]) && num(&v["params"][p]) < num(&ci[1])
        );
    }
    assert_eq!(u["correlation"].as_array().unwrap().len(), 2);
    assert!(u["figures_ci95"]["onset_t_h_k"].as_array().unwrap().len() == 2);
    // Without them, the answer has no uncertainty at all.
    let (status, v) = s.post_json(
        "/api/fit",
        &json!({"fit": {"unknowns": ["k_d"], "targets": {"onset_t_h_k": 360.0}}}),
    );
    assert_eq!(status, 200, "{v}");
    assert!(v.get("uncertainty").is_none());
    let (status, v) = s.post_json(
        "/api/fit",
        &json!({"fit": {"unknowns": ["k_d"], "targets": {"onset_t_h_k": 360.0}, "uncertainties": {"frequency_hz": 0.1}}}),
    );
    assert_eq!(status, 422, "{v}");
    assert_eq!(
        fields(&v),
        [
            "fit.uncertainties.onset_t_h_k",
            "fit.uncertainties.frequency_hz"
        ]
    );
}

#[test]
fn the_uncertainty_endpoints_are_in_the_openapi_document() {
    let s = Server::start();
    let (_, v) = s.get_json("/api/openapi.json");
    for p in [
        "/api/sensitivity",
        "/api/monte-carlo",
        "/api/harmonic-balance",
    ] {
        assert!(v["paths"][p]["post"].is_object(), "{p}");
    }
}

#[test]
fn meta_gives_the_page_the_figures_limits_and_defaults_the_endpoints_enforce() {
    let s = Server::start();
    let (status, m) = s.get_json("/api/meta");
    assert_eq!(status, 200, "{m}");
    let figures: Vec<&str> = m["sensitivity_figures"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["id"].as_str().unwrap())
        .collect();
    assert_eq!(
        figures,
        ["onset_t_h_k", "frequency_hz", "critical_b_p", "growth"]
    );
    assert_eq!(m["default_view"]["sensitivity"], "onset_t_h_k");
    let l = &m["limits"];
    assert_eq!(l["monte_carlo_samples_max"], 20000);
    assert_eq!(l["monte_carlo_samples_default"], 10000);
    assert_eq!(l["harmonics_max"], 64);
    assert_eq!(l["harmonics_default"], 32);
    // The limits are the endpoints' own: the largest passes, one more is named.
    let tolerances = m["monte_carlo_tolerances"].clone();
    let (status, v) = s.post_json(
        "/api/monte-carlo",
        &json!({"tolerances": tolerances, "samples": 20000}),
    );
    assert_eq!(status, 200, "{v}");
    assert_eq!(v["samples"], 20000);
    let (status, v) = s.post_json(
        "/api/monte-carlo",
        &json!({"tolerances": tolerances, "samples": 20001}),
    );
    assert_eq!(status, 422, "{v}");
    assert_eq!(fields(&v), ["samples"]);
    let (status, v) = s.post_json("/api/harmonic-balance", &json!({"harmonics": 65}));
    assert_eq!(status, 422, "{v}");
    assert_eq!(fields(&v), ["harmonics"]);
}
