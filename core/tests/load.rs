//! The load is part of the loop: every figure of the loaded machine checked against state
//! matrices written out here from the paper's eqs. (5), (6), (12) and each load's own equations,
//! their eigenvalues by nalgebra, and searches (bisection, scans) written here too.

use serde_json::{Value, json};
use stirling_lab::api::{Context, Op, call_named, call_query};
use stirling_lab::numeric::{C64, Stop};

mod loaded;
use loaded::*;

fn poles_of(v: &Value) -> Vec<C64> {
    poles(&v["poles"])
}

/// Each of `want` has a pole of `got` within `POLE_REL`, one for one.
fn same_poles(got: &[C64], want: &[C64], what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: {got:?} against {want:?}");
    let mut left = got.to_vec();
    for w in want {
        let (i, d) = left
            .iter()
            .enumerate()
            .map(|(i, g)| (i, (g - w).norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        assert!(
            d <= POLE_REL * w.norm().max(1.0),
            "{what}: {w} nearest {}",
            left[i]
        );
        left.remove(i);
    }
}

const ALTERNATOR: TestLoad = TestLoad::Alternator(2.0, 0.5, 0.01, 4.0, None);

#[test]
fn every_kind_s_poles_are_the_eigenvalues_of_its_state_matrix_written_out() {
    let p = b10b();
    for (load, states) in [
        (TestLoad::None, 4),
        (TestLoad::Damper(2.0), 4),
        (ALTERNATOR, 5),
        (TestLoad::Alternator(2.0, 0.5, 0.01, 4.0, Some(0.02)), 6),
        (TestLoad::Smd(1.5, 2000.0, 7.0), 6),
    ] {
        let v = analysis(json!({"load": load.json()}));
        let got = poles_of(&v);
        assert_eq!(got.len(), states, "{}", load.json());
        same_poles(&got, &eigen(&p, load), &load.json().to_string());
        // The locus has a branch for each pole.
        assert_eq!(v["locus"]["branches"].as_array().unwrap().len(), states);
    }
}

#[test]
fn a_damper_is_the_piston_s_own_damping_made_larger() {
    let b_p = b10b()["b_p"].as_f64().unwrap();
    let loaded =
        analysis(json!({"params": {"t_h": 400}, "load": {"kind": "damper", "b_load": 0.3}}));
    let bare = analysis(json!({"params": {"t_h": 400, "b_p": b_p + 0.3}}));
    same_poles(&poles_of(&loaded), &poles_of(&bare), "damper");
    let onset = |v: &Value| v["onset_t_h_k"].as_f64().unwrap();
    assert!((onset(&loaded) / onset(&bare) - 1.0).abs() < 1e-9);
}

#[test]
fn the_onset_under_load_is_where_the_written_out_machine_starts_to_run() {
    let runs = |load| move |t: f64| leading(&eigen(&with(b10b(), "t_h", t), load)).re > 0.0;
    let bare = bisect(runs(TestLoad::None), 300.0, 600.0);
    let loaded = bisect(runs(ALTERNATOR), 300.0, 600.0);
    // The issue's figures: 360.0 K bare, 386.8 K with the alternator.
    assert!((bare - 360.0).abs() < 0.05, "{bare}");
    assert!((loaded - 386.8).abs() < 0.05, "{loaded}");
    let v = analysis(json!({"load": ALTERNATOR.json()}));
    let core = v["onset_t_h_k"].as_f64().unwrap();
    assert!(
        (core / loaded - 1.0).abs() < 1e-9,
        "{core} against {loaded}"
    );
    assert_eq!(v["critical"]["t_h"], v["onset_t_h_k"]);
    // Each loaded critical value is where the written-out machine changes, and the side it runs
    // on is the one reported.
    let details = v["critical"]["details"].as_array().unwrap();
    let names: Vec<&str> = details
        .iter()
        .map(|d| d["param"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["t_h", "b", "b_p"]);
    let mut found = 0;
    for d in details {
        let Some(value) = d["value"].as_f64() else {
            continue;
        };
        found += 1;
        let name = d["param"].as_str().unwrap();
        let runs_at = |x: f64| leading(&eigen(&with(b10b(), name, x), ALTERNATOR)).re > 0.0;
        let above = d["runs_above"].as_bool().unwrap();
        assert_eq!(runs_at(value * 1.001), above, "{name} {d}");
        assert_eq!(runs_at(value * 0.999), !above, "{name} {d}");
    }
    assert!(found >= 2, "{details:?}");
}

#[test]
fn a_strong_alternator_stalls_the_engine_below_a_load_resistance() {
    let strong = |rl| TestLoad::Alternator(4.0, 0.5, 0.01, rl, None);
    let edge = bisect(
        |rl| leading(&eigen(&b10b(), strong(rl))).re > 0.0,
        0.01,
        10.0,
    );
    assert!((edge - 1.87).abs() < 0.005, "the issue's 1.87 Ω: {edge}");
    for (rl, running) in [(0.95 * edge, false), (1.05 * edge, true)] {
        let v = analysis(json!({"load": strong(rl).json()}));
        assert_eq!(v["running"], running, "R_l = {rl}");
    }
}

#[test]
fn the_matched_load_is_the_most_power_of_a_scan_at_the_stroke() {
    // P = ½ R_l |I|², |I| = K ω Y / |R_c + R_l + jωL| at the dominant pole's ω, over R_l where
    // the machine runs.
    let (k, rc, l, y) = (2.0, 0.5, 0.01, 0.004);
    let p = b10b();
    let power = |rl: f64| -> Option<f64> {
        let z = leading(&eigen(&p, TestLoad::Alternator(k, rc, l, rl, None)));
        let w = z.im.abs();
        (z.re > 0.0).then(|| 0.5 * rl * (k * w * y).powi(2) / ((rc + rl).powi(2) + (w * l).powi(2)))
    };
    let (mut best, mut best_p) = (0.0, 0.0);
    for i in 0..=4000 {
        let rl = 0.2 + 2.0 * i as f64 / 4000.0;
        if let Some(pw) = power(rl)
            && pw > best_p
        {
            (best, best_p) = (rl, pw);
        }
    }
    let v = analysis(json!({"load": ALTERNATOR.json(), "linear": {"y_amplitude_m": y}}));
    let m = &v["power"]["matched"];
    assert_eq!(m["field"], "load.load_resistance_ohm");
    let value = m["value"].as_f64().unwrap();
    // The power is flat at its top: the value to the scan's step, the power far closer.
    assert!((value - best).abs() <= 2e-3, "{value} against {best}");
    let core_p = m["load_power_w"].as_f64().unwrap();
    assert!(
        core_p >= best_p * (1.0 - 1e-9) && core_p <= best_p * (1.0 + 1e-5),
        "{core_p} {best_p}"
    );
    // The issue's figures: about 1 Ω and 0.073 W.
    assert!(
        (value - 1.0).abs() < 0.1 && (core_p - 0.073).abs() < 0.001,
        "{value} {core_p}"
    );
    assert!(m["reason"].is_null());
    // The power at the configured load, from the same formula.
    let here = v["power"]["load_power_w"].as_f64().unwrap();
    let want = power(4.0).unwrap();
    assert!((here / want - 1.0).abs() < 1e-9, "{here} against {want}");
    // The efficiency: the load's share of what the piston's motion dissipates at s = jω — the
    // load, the coil, the piston's b_p and the rod's b on ẋ − ẏ, the displacer's X/Y from its
    // row of the state matrix written out.
    let load = TestLoad::Alternator(k, rc, l, 4.0, None);
    let a = state_matrix(&p, load);
    let w = leading(&eigen(&p, load)).im.abs();
    let s = C64::new(0.0, w);
    let x_per_y = (s * a[(1, 3)] + a[(1, 2)]) / (s * s - s * a[(1, 1)] - a[(1, 0)]);
    let current = (s * k * y / (s * l + rc + 4.0)).norm();
    let g = |key: &str| p[key].as_f64().unwrap();
    let friction = 0.5 * (w * y).powi(2) * (g("b_p") + g("b") * (x_per_y - 1.0).norm_sqr());
    let (into_load, coil) = (0.5 * 4.0 * current.powi(2), 0.5 * rc * current.powi(2));
    let efficiency = into_load / (into_load + coil + friction);
    let got = v["power"]["efficiency"].as_f64().unwrap();
    assert!(
        (got / efficiency - 1.0).abs() < 1e-9,
        "{got} against {efficiency}"
    );
    let f = v["power"]["frequency_hz"].as_f64().unwrap();
    assert!(
        (f * 2.0 * std::f64::consts::PI / w - 1.0).abs() < 1e-9,
        "{f} {w}"
    );
    assert_eq!(v["power"]["y_amplitude_m"], y);
    // The matched load's frequency is its own machine's.
    let w_best = leading(&eigen(&p, TestLoad::Alternator(k, rc, l, value, None)))
        .im
        .abs();
    let f_best = m["frequency_hz"].as_f64().unwrap();
    assert!((f_best * 2.0 * std::f64::consts::PI / w_best - 1.0).abs() < 1e-9);
}

#[test]
fn the_matched_load_may_lie_at_either_end_of_its_range_or_at_a_lower_edge() {
    let y = 0.004;
    let matched = |params: Value, load: TestLoad| {
        let v = call(
            "analysis",
            json!({"preset": "b10b", "params": params, "load": load.json(), "linear": {"y_amplitude_m": y}}),
        );
        assert_eq!(v.0, 200, "{}", v.1);
        v.1["power"]["matched"].clone()
    };
    // Hot enough to run with the damper's largest b_load (50 N·s/m): its power ½ b ω² Y² is
    // largest at the range's end, which is no stall edge.
    let hot = with(b10b(), "t_h", 4000.0);
    let top = leading(&eigen(&hot, TestLoad::Damper(50.0)));
    assert!(top.re > 0.0);
    let m = matched(json!({"t_h": 4000.0}), TestLoad::Damper(0.1));
    assert_eq!(m["value"], 50.0, "{m}");
    assert!(m["reason"].is_null(), "{m}");
    let want = 0.5 * 50.0 * (top.im * y).powi(2);
    let got = m["load_power_w"].as_f64().unwrap();
    assert!((got / want - 1.0).abs() < 1e-9, "{got} against {want}");
    // A weak alternator without coil resistance and with almost no inductance: its power
    // ½ R_l K²ω²Y² / (R_l² + ω²L²) falls for R_l above ωL ≈ 1e-3 Ω, so the range's first
    // value (0.01 Ω) is best, the engine running there.
    let weak = |rl| TestLoad::Alternator(0.1, 0.0, 1e-5, rl, None);
    assert!(leading(&eigen(&b10b(), weak(0.01))).re > 0.0);
    let m = matched(json!({}), weak(1.0));
    assert_eq!(m["value"], 0.01, "{m}");
    assert!(m["reason"].is_null(), "{m}");
    // A strong alternator (K = 4 N/A) stalls the engine below a load resistance: the power
    // grows toward lower R_l, so the best running value is that edge, found here by bisection.
    let strong = |rl| TestLoad::Alternator(4.0, 0.5, 0.01, rl, None);
    let edge = bisect(
        |rl| leading(&eigen(&b10b(), strong(rl))).re > 0.0,
        0.5,
        10.0,
    );
    let m = matched(json!({}), strong(4.0));
    let value = m["value"].as_f64().unwrap();
    assert!((value / edge - 1.0).abs() < 1e-6, "{value} against {edge}");
    assert!(m["reason"].as_str().unwrap().contains("stalls"), "{m}");
}

#[test]
fn a_damper_s_best_is_at_the_edge_where_the_engine_stalls_and_says_so() {
    // ½ b ω² Y² grows with b until the engine stops: the edge is the critical load.
    let p = b10b();
    let edge = bisect(
        |b| leading(&eigen(&p, TestLoad::Damper(b))).re > 0.0,
        0.0,
        50.0,
    );
    let v = analysis(json!({"load": {"kind": "damper", "b_load": 0.1}}));
    let m = &v["power"]["matched"];
    let value = m["value"].as_f64().unwrap();
    assert!((value / edge - 1.0).abs() < 1e-6, "{value} against {edge}");
    assert!(m["reason"].as_str().unwrap().contains("stalls"), "{m}");
}

#[test]
fn no_load_is_the_bare_engine_byte_for_byte_and_a_query_carries_the_load() {
    let cx = Context::default();
    let stop = Stop::never();
    let bare = call_named("analysis", b"{}", &cx, &stop);
    let none = call_named("analysis", br#"{"load": {"kind": "none"}}"#, &cx, &stop);
    assert_eq!(bare.body, none.body);
    let body: Value = serde_json::from_slice(&bare.body).unwrap();
    assert!(body.get("load").is_none() && body.get("power").is_none());
    let get = call_query(
        Op::Analysis,
        "load_kind=damper&load_b_load=2&linear_y_amplitude_m=0.003",
        &cx,
        &stop,
    );
    let post = call_named(
        "analysis",
        br#"{"load": {"kind": "damper", "b_load": 2}, "linear": {"y_amplitude_m": 0.003}}"#,
        &cx,
        &stop,
    );
    assert_eq!((get.status, &get.body), (200, &post.body));
}

#[test]
fn a_bad_load_is_refused_naming_the_field_and_the_reason() {
    for (load, field, says) in [
        (
            json!({"kind": "damper", "b_load": -1}),
            "load.b_load",
            "zero or positive",
        ),
        (
            json!({"kind": "alternator", "motor_constant_n_per_a": 0, "coil_resistance_ohm": 0.5,
                   "inductance_h": 0.01, "load_resistance_ohm": 4}),
            "load.motor_constant_n_per_a",
            "positive",
        ),
        (json!({"kind": "pump"}), "load", "pump"),
        (json!({"kind": "damper"}), "load", "b_load"),
    ] {
        let (status, v) = call("analysis", json!({"load": load}));
        assert_eq!(status, 422, "{v}");
        let p = &v["fields"][0];
        assert!(p["field"].as_str().unwrap().starts_with(field), "{v}");
        assert!(v.to_string().contains(says), "{v}");
    }
}

#[test]
fn the_root_locus_over_the_load_resistance_crosses_where_the_written_out_machine_starts() {
    let strong = |rl| TestLoad::Alternator(4.0, 0.5, 0.01, rl, None);
    let edge = bisect(
        |rl| leading(&eigen(&b10b(), strong(rl))).re > 0.0,
        0.01,
        10.0,
    );
    let v = analysis(json!({
        "load": strong(4.0).json(),
        "locus": {"param": "load.load_resistance_ohm", "from": 0.1, "to": 10, "points": 120}
    }));
    let l = &v["locus"];
    assert_eq!(l["param"], "load.load_resistance_ohm");
    assert_eq!(v["locus"]["operating"]["value"], 4.0);
    let branches = l["branches"].as_array().unwrap();
    assert_eq!(branches.len(), 5);
    // Every sample's poles are the written-out machine's at that resistance.
    let values = l["values"].as_array().unwrap();
    for i in (0..values.len()).step_by(17) {
        let rl = values[i].as_f64().unwrap();
        let got: Vec<C64> = branches
            .iter()
            .map(|b| C64::new(b["re"][i].as_f64().unwrap(), b["im"][i].as_f64().unwrap()))
            .collect();
        // The plot samples are single precision.
        let want = eigen(&b10b(), strong(rl));
        near_each(&got, &want, 1e-6, &format!("R_l {rl}"));
    }
    let crossings: Vec<&Value> = l["crossings"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["into_rhp"] == true)
        .collect();
    assert_eq!(crossings.len(), 1, "{}", l["crossings"]);
    let at = crossings[0]["value"].as_f64().unwrap();
    assert!((at / edge - 1.0).abs() < 1e-9, "{at} against {edge}");
}

#[test]
fn a_locus_over_a_field_the_load_lacks_or_that_changes_its_order_is_refused() {
    for (body, field, says) in [
        (
            json!({"load": {"kind": "damper", "b_load": 1},
                   "locus": {"param": "load.mass_kg", "from": 1, "to": 2}}),
            "locus.param",
            "not a field of the damper load",
        ),
        (
            json!({"load": ALTERNATOR.json(),
                   "locus": {"param": "load.inductance_h", "from": 0, "to": 0.05}}),
            "locus.from",
            "states",
        ),
        (
            json!({"locus": {"param": "load.b_load", "from": 0, "to": 2}}),
            "locus.param",
            "not a field of the none load",
        ),
    ] {
        let (status, v) = call("analysis", body);
        assert_eq!(status, 422, "{v}");
        assert_eq!(v["fields"][0]["field"], field, "{v}");
        assert!(
            v["fields"][0]["reason"].as_str().unwrap().contains(says),
            "{v}"
        );
    }
}

#[test]
fn the_design_map_is_of_the_loaded_machine_over_any_field() {
    // Each cell's growth rate is the written-out machine's leading eigenvalue there.
    let body = json!({"load": ALTERNATOR.json(),
        "x": {"param": "load.load_resistance_ohm", "from": 0.5, "to": 8.0, "points": 5},
        "y": {"param": "t_h", "from": 380.0, "to": 420.0, "points": 4}});
    let (status, v) = call("design-map", body);
    assert_eq!(status, 200, "{v}");
    assert_eq!(v["x_param"], "load.load_resistance_ohm");
    let xs: Vec<f64> = serde_json::from_value(v["x"].clone()).unwrap();
    let ys: Vec<f64> = serde_json::from_value(v["y"].clone()).unwrap();
    let growth: Vec<f64> = serde_json::from_value(v["growth_rate_per_s"].clone()).unwrap();
    for (j, &t) in ys.iter().enumerate() {
        for (i, &rl) in xs.iter().enumerate() {
            let want = leading(&eigen(
                &with(b10b(), "t_h", t),
                TestLoad::Alternator(2.0, 0.5, 0.01, rl, None),
            ))
            .re;
            let got = growth[j * xs.len() + i];
            // The map's samples are single precision.
            assert!(
                (got - want).abs() <= 1e-6 * want.abs().max(1.0),
                "{t} K, {rl} Ω: {got} against {want}"
            );
        }
    }
    // The onset moves with the load resistance: some cells run, some do not.
    let f = v["running_fraction"].as_f64().unwrap();
    assert!(f > 0.0 && f < 1.0, "{f}");
    // A load field the load does not have is refused, named on its axis.
    let (status, v) = call(
        "design-map",
        json!({"load": {"kind": "damper", "b_load": 1.0}, "x": {"param": "load.mass_kg"}}),
    );
    assert_eq!(status, 422, "{v}");
    assert_eq!(v["fields"][0]["field"], "x.param", "{v}");
}

#[test]
fn the_loaded_sensitivities_are_the_written_out_machine_s_differences() {
    let (status, v) = call("sensitivity", json!({"load": ALTERNATOR.json()}));
    assert_eq!(status, 200, "{v}");
    let p = b10b();
    let alt = |rl: f64| TestLoad::Alternator(2.0, 0.5, 0.01, rl, None);
    // dσ/d ln R_l and the frequency's elasticity, by central differences of the leading
    // eigenvalue of the state matrix written out (step 1e-4: truncation ~1e-8).
    let h = 1e-4;
    let (up, down) = (
        leading(&eigen(&p, alt(4.0 * (1.0 + h)))),
        leading(&eigen(&p, alt(4.0 * (1.0 - h)))),
    );
    let dln = (1.0 + h).ln() - (1.0 - h).ln();
    let here = leading(&eigen(&p, alt(4.0)));
    let load = &v["load"];
    let got = load["growth_per_log_field"]["load.load_resistance_ohm"]
        .as_f64()
        .unwrap();
    let want = (up.re - down.re) / dln;
    assert!(
        (got - want).abs() <= 1e-6 * want.abs(),
        "{got} against {want}"
    );
    let got = load["frequency_hz"]["load.load_resistance_ohm"]
        .as_f64()
        .unwrap();
    let want = (up.im.abs() - down.im.abs()) / dln / here.im.abs();
    assert!(
        (got - want).abs() <= 1e-5 * want.abs(),
        "{got} against {want}"
    );
    // The onset's elasticity in R_l: onsets found by bisection here at R_l (1 ± h).
    let onset = |rl: f64| {
        bisect(
            |t| leading(&eigen(&with(b10b(), "t_h", t), alt(rl))).re > 0.0,
            300.0,
            600.0,
        )
    };
    let want = (onset(4.0 * (1.0 + h)).ln() - onset(4.0 * (1.0 - h)).ln()) / dln;
    let got = load["onset_t_h_k"]["load.load_resistance_ohm"]
        .as_f64()
        .unwrap();
    assert!(
        (got - want).abs() <= 1e-4 * want.abs(),
        "{got} against {want}"
    );
    // And the parameters' too, with the load in the loop: T_h's on the growth rate.
    let th = |t: f64| leading(&eigen(&with(b10b(), "t_h", t), alt(4.0))).re;
    let want = (th(600.0 * (1.0 + h)) - th(600.0 * (1.0 - h))) / dln;
    let got = v["growth_per_log_param"]["t_h"].as_f64().unwrap();
    assert!(
        (got - want).abs() <= 1e-6 * want.abs(),
        "{got} against {want}"
    );
    assert_eq!(v["figures"]["onset_t_h_k"].as_f64().unwrap().round(), 387.0);
    // The bare engine's answer has no load part.
    let (_, bare) = call("sensitivity", json!({}));
    assert!(bare.get("load").is_none());
}

/// Φ(x) by Simpson's rule on the density (2,000 panels from −8: far below 1e-9 off).
fn normal_cdf(x: f64) -> f64 {
    let (a, n) = (-8.0, 2000);
    let h = (x - a) / n as f64;
    let f = |t: f64| (-0.5 * t * t).exp() / (2.0 * std::f64::consts::PI).sqrt();
    let inner: f64 = (1..n)
        .map(|k| f(a + k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 })
        .sum();
    (f(a) + inner + f(x)) * h / 3.0
}

#[test]
fn a_monte_carlo_over_a_load_field_runs_as_often_as_the_field_lands_past_its_edge() {
    // K = 4 stalls the engine below R_l = 1.87 Ω: with R_l = 2 Ω ± 10 %, it runs when R_l lands
    // above the edge — z > (edge/2 − 1)/0.1 of a normal truncated at ±4.
    let strong = |rl| TestLoad::Alternator(4.0, 0.5, 0.01, rl, None);
    let edge = bisect(
        |rl| leading(&eigen(&b10b(), strong(rl))).re > 0.0,
        0.5,
        10.0,
    );
    let z = (edge / 2.0 - 1.0) / 0.1;
    let t = normal_cdf(-4.0);
    let want = (1.0 - t - normal_cdf(z)) / (1.0 - 2.0 * t);
    let n = 1200;
    let (status, v) = call(
        "monte-carlo",
        json!({"load": strong(2.0).json(), "tolerances": {"load.load_resistance_ohm": 0.1}, "samples": n, "seed": 3}),
    );
    assert_eq!(status, 200, "{v}");
    let p = v["p_running"].as_f64().unwrap();
    let se = (want * (1.0 - want) / n as f64).sqrt();
    assert!((p - want).abs() <= 4.0 * se, "{p} against {want} ± {se}");
    assert_eq!(v["load_tolerances"]["load.load_resistance_ohm"], 0.1);
    assert_eq!(v["nominal"]["running"], true);
    // Every sample's onset is the loaded machine's: with only R_l drawn, they straddle the
    // nominal onset.
    let onset = v["nominal"]["onset_t_h_k"].as_f64().unwrap();
    let o = &v["onset_t_h_k"];
    assert!(
        o["p05"].as_f64().unwrap() < onset && o["p95"].as_f64().unwrap() > onset,
        "{o}"
    );
    // A tolerance on a field the load does not have is refused, named.
    let (status, v) = call(
        "monte-carlo",
        json!({"load": {"kind": "damper", "b_load": 1.0}, "tolerances": {"load.mass_kg": 0.1}}),
    );
    assert_eq!(status, 422, "{v}");
    assert_eq!(v["fields"][0]["field"], "tolerances.load.mass_kg", "{v}");
}

#[test]
fn a_fit_with_a_load_meets_the_loaded_machine_s_figures() {
    // The onset under the alternator (386.8 K) as a target: fitting T_k alone from 280 K moves
    // the written-out loaded machine's onset there.
    let (status, v) = call(
        "fit",
        json!({"params": {"t_k": 280.0}, "load": ALTERNATOR.json(),
            "fit": {"unknowns": ["t_k"], "targets": {"onset_t_h_k": 386.8177540660381}}}),
    );
    assert_eq!(status, 200, "{v}");
    assert_eq!(v["converged"], true, "{v}");
    let t_k = v["params"]["t_k"].as_f64().unwrap();
    // b10b's own T_k gives that onset with this load: the fit finds it again.
    assert!((t_k / 288.15 - 1.0).abs() < 1e-6, "{t_k}");
    let onset = bisect(
        |t| {
            leading(&eigen(
                &with(with(b10b(), "t_k", t_k), "t_h", t),
                ALTERNATOR,
            ))
            .re > 0.0
        },
        300.0,
        600.0,
    );
    assert!((onset - 386.8177540660381).abs() < 1e-6 * onset, "{onset}");
}

#[test]
fn a_machine_that_dissipates_nothing_at_the_piston_has_an_efficiency_of_zero() {
    // No rod or piston damping and an undamped coupled mass: nothing is spent, nothing taken.
    let v = call(
        "analysis",
        json!({"preset": "b10b", "params": {"b": 0.0, "b_p": 0.0},
               "load": TestLoad::Smd(1.0, 1000.0, 0.0).json()}),
    );
    assert_eq!(v.0, 200, "{}", v.1);
    assert_eq!(v.1["power"]["load_power_w"], 0.0);
    assert_eq!(v.1["power"]["efficiency"], 0.0);
}
