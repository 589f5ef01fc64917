//! The simulation, load-sweep and fit endpoints against a real server on a loopback port.

mod common;

use common::{Server, fields};
use serde_json::{Value, json};

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("{v} is not a number"))
}

#[test]
fn simulate_grows_at_the_linear_rate_and_settles_with_power() {
    let s = Server::start();
    let (status, v) = s.post_json(
        "/api/simulate",
        &json!({"load": {"kind": "damper", "b_load": 2.0}, "sim": {"duration_s": 4.0, "samples": 1500}}),
    );
    assert_eq!(status, 200, "{v}");
    let sim = &v["simulation"];
    assert_eq!(sim["t_s"].as_array().unwrap().len(), 1500);
    for k in ["x_m", "y_m", "p_pa", "load_power_w"] {
        assert_eq!(sim[k].as_array().unwrap().len(), 1500, "{k}");
    }
    let st = &sim["startup"];
    assert!(num(&st["growth_error_rel"]) < 0.02, "{st}");
    assert!(num(&st["frequency_error_rel"]) < 0.01, "{st}");
    assert_eq!(sim["outcome"], "limit_cycle");
    let c = &sim["cycle"];
    assert!(
        num(&c["load_power_w"]) > 0.0 && num(&c["indicated_power_w"]) > num(&c["load_power_w"])
    );
    assert!(num(&c["energy_balance_rel"]).abs() < 1e-5);
    assert!(c["pv_volume_m3"].as_array().unwrap().len() > 20);
    assert_eq!(v["preset"]["provenance"], "reconstructed");
    let ll = &v["linear_load"];
    assert_eq!(ll["field"], "load.b_load");
    assert!((num(&ll["critical"]) - 6.604252).abs() < 1e-4, "{ll}");
    assert_eq!(ll["runs_above"], false);
    // The defaults are echoed, resolved.
    assert!(num(&sim["config"]["x_stop_m"]) > 0.0);
}

#[test]
fn a_stalled_preset_decays() {
    let s = Server::start();
    let (status, v) = s.post_json("/api/simulate", &json!({"preset": "b10b-cold"}));
    assert_eq!(status, 200, "{v}");
    assert_eq!(v["simulation"]["linearized"]["running"], false);
    let outcome = v["simulation"]["outcome"].as_str().unwrap();
    assert!(["decaying", "stopped"].contains(&outcome), "{outcome}");
}

#[test]
fn simulate_names_every_bad_field() {
    let s = Server::start();
    let (status, v) = s.post_json(
        "/api/simulate",
        &json!({"params": {"t_h": -1}, "sim": {"v_c": -1, "samples": 1}, "bogus": 1}),
    );
    assert_eq!(status, 422, "{v}");
    let f = fields(&v);
    for want in ["t_h", "sim.v_c", "sim.samples", "bogus"] {
        assert!(f.contains(&want.to_string()), "{want} not in {f:?}");
    }
    // A type error inside a nested part is named by its path.
    let (status, v) = s.post_json(
        "/api/simulate",
        &json!({"sim": {"alternator": {"motor_constant_n_per_a": "two", "resistance_ohm": 1}}}),
    );
    assert_eq!(status, 422, "{v}");
    assert_eq!(fields(&v), ["sim.alternator.motor_constant_n_per_a"]);
    assert_eq!(v["fields"][0]["value"], "two");
    let (status, v) = s.post_json("/api/simulate", &json!({"sim": {"x_stop": 0.01}}));
    assert_eq!(status, 422, "{v}");
    assert_eq!(fields(&v), ["sim.x_stop"]);
    let (status, _) = s.post_raw("/api/simulate", "{not json");
    assert_eq!(status, 400);
    // Stops that let a gas space close: a named 422, not a 500.
    let (status, v) = s.post_json(
        "/api/simulate",
        &json!({"sim": {"stop_stiffness_n_per_m": 1.0, "duration_s": 4}}),
    );
    assert_eq!(status, 422, "{v}");
    assert_eq!(fields(&v), ["sim.stop_stiffness_n_per_m"]);
}

#[test]
fn load_sweep_has_its_maximum_power_inside_the_range() {
    let s = Server::start();
    let (status, v) = s.post_json("/api/load-sweep", &json!({"sweep": {"points": 12}}));
    assert_eq!(status, 200, "{v}");
    let pts = v["points"].as_array().unwrap();
    assert_eq!(pts.len(), 12);
    // Default range: 0 to 1.2 × the linear model's largest load, so the last loads stall.
    assert_eq!(v["field"], "load.b_load");
    assert!((num(&pts[11]["value"]) - 1.2 * 6.604252).abs() < 1e-3);
    assert_eq!(num(&pts[0]["load_power_w"]), 0.0);
    assert_eq!(num(&pts[11]["load_power_w"]), 0.0);
    let best = &v["best"];
    let b = num(&best["value"]);
    assert!(b > 0.0 && b < 6.604252, "{best}");
    for p in pts {
        assert!(num(&p["load_power_w"]) <= num(&best["load_power_w"]) + 1e-12);
    }
    // The README's figure, as it is printed (the default sweep of the default engine): 1.48 W
    // at 5.7 N·s/m. A regression pin: the simulation itself produced it.
    let (status, v) = s.post_json("/api/load-sweep", &json!({}));
    assert_eq!(status, 200, "{v}");
    let best = &v["best"];
    assert_eq!(
        format!(
            "{:.2} W at {:.1}",
            num(&best["load_power_w"]),
            num(&best["value"])
        ),
        "1.48 W at 5.7",
        "{best}"
    );
    assert!(
        (num(&v["linear"]["critical"]) - 6.60).abs() < 0.005,
        "the README's 6.60 N·s/m"
    );
    let (status, v) = s.post_json(
        "/api/load-sweep",
        &json!({"sweep": {"from": 5, "to": 1, "points": 1000}}),
    );
    assert_eq!(status, 422, "{v}");
    let f = fields(&v);
    assert!(
        f.contains(&"sweep.to".to_string()) && f.contains(&"sweep.points".to_string()),
        "{f:?}"
    );
}

#[test]
fn fit_recovers_the_reconstruction_from_a_perturbed_start() {
    let s = Server::start();
    let body = json!({
        "params": {"k_d": 680.0, "k_p": 1050.0, "b_d": 0.3, "v_h0": 1.8e-5},
        "fit": {
            "unknowns": ["k_d", "k_p", "b_d", "v_h0"],
            "targets": {"onset_t_h_k": 360.0, "frequency_hz": 12.87, "gain_margin_db": -15.88, "phase_margin_deg": -17.0}
        }
    });
    let (status, v) = s.post_json("/api/fit", &body);
    assert_eq!(status, 200, "{v}");
    assert_eq!(v["converged"], true, "{v}");
    assert_eq!(v["identifiable"], true);
    assert!((num(&v["params"]["k_d"]) - 618.723).abs() < 0.5, "{v}");
    // The fitted set reproduces the paper through the analysis endpoint.
    let (status, a) = s.post_json("/api/analysis", &json!({"params": v["params"]}));
    assert_eq!(status, 200);
    assert!((num(&a["onset_t_h_k"]) - 360.0).abs() < 1e-3);
    assert!((num(&a["frequency_hz"]) - 12.87).abs() < 1e-5);

    let (status, v) = s.post_json(
        "/api/fit",
        &json!({"fit": {"unknowns": ["k_d", "k_p"], "targets": {"frequency_hz": 12.5}}}),
    );
    assert_eq!(status, 200, "{v}");
    assert_eq!(v["identifiable"], false);
    assert!(v["message"].as_str().unwrap().contains("cannot identify"));

    let (status, v) = s.post_json(
        "/api/fit",
        &json!({"fit": {"unknowns": ["k_d", "k_d", "zz"], "targets": {}}}),
    );
    assert_eq!(status, 422, "{v}");
    assert_eq!(fields(&v), ["fit.unknowns[2]"]);
    let (status, v) = s.post_json(
        "/api/fit",
        &json!({"fit": {"unknowns": ["k_d", "k_d"], "targets": {"frequency_hz": -1}}}),
    );
    assert_eq!(status, 422, "{v}");
    let f = fields(&v);
    assert!(
        f.contains(&"fit.unknowns[1]".to_string())
            && f.contains(&"fit.targets.frequency_hz".to_string()),
        "{f:?}"
    );
    let (status, v) = s.post_json("/api/fit", &json!({}));
    assert_eq!(status, 422);
    assert_eq!(fields(&v), ["fit"]);
}

#[test]
fn the_new_endpoints_are_in_the_openapi_document() {
    let s = Server::start();
    let (_, v) = s.get_json("/api/openapi.json");
    for p in ["/api/simulate", "/api/load-sweep", "/api/fit"] {
        assert!(v["paths"][p]["post"].is_object(), "{p}");
    }
}

#[test]
fn the_linear_power_is_given_at_the_stroke_asked_for() {
    let s = Server::start();
    let (status, v) = s.post_json(
        "/api/simulate",
        &json!({"load": {"kind": "damper", "b_load": 2.0}, "linear": {"y_amplitude_m": 0.004}}),
    );
    assert_eq!(status, 200, "{v}");
    let l = &v["linear_load"];
    assert_eq!(num(&l["y_amplitude_m"]), 0.004);
    // ½ b ω² Y² at the loaded machine's frequency.
    let w = 2.0 * std::f64::consts::PI * num(&l["frequency_hz"]);
    let want = 0.5 * 2.0 * w * w * 0.004f64.powi(2);
    assert!((num(&l["power_at_load_w"]) - want).abs() < 1e-9 * want);
    // A damper's best is the edge where the engine stalls.
    assert!(
        (num(&l["matched"]["value"]) / num(&l["critical"]) - 1.0).abs() < 1e-6,
        "{l}"
    );
    let (status, v) = s.post_json("/api/simulate", &json!({"linear": {"y_amplitude_m": -1}}));
    assert_eq!(status, 422);
    assert_eq!(fields(&v), ["linear.y_amplitude_m"]);
}
