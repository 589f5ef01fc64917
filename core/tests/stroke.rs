//! The load in the nonlinear engine and the stroke controller: the simulated machine linearizes
//! to each load's state matrix written out in `loaded`, old requests' loads keep opening, the
//! controller holds the stroke through a T_h step, and its steady state is where the
//! written-out loaded machine neither grows nor decays.

mod loaded;
use loaded::*;
use serde_json::{Value, json};

fn simulate(body: Value) -> Value {
    let (status, v) = call("simulate", body);
    assert_eq!(status, 200, "{v}");
    v
}

/// The Jacobian of the nonlinear model by central differences: exact for the linear parts, to
/// the step squared for the pressure.
const JACOBIAN_REL: f64 = 1e-6;

const ALTERNATOR: TestLoad = TestLoad::Alternator(2.0, 0.5, 0.01, 4.0, None);

#[test]
fn the_simulated_machine_linearizes_to_each_kind_s_written_out_state_matrix() {
    let p = b10b();
    for load in [
        TestLoad::None,
        TestLoad::Damper(2.0),
        ALTERNATOR,
        TestLoad::Alternator(2.0, 0.5, 0.01, 4.0, Some(0.02)),
        TestLoad::Smd(1.5, 2000.0, 7.0),
    ] {
        let v = simulate(json!({"load": load.json(), "sim": {"duration_s": 0.2, "samples": 50}}));
        let got = poles(&v["simulation"]["linearized"]["poles"]);
        let want = eigen(&p, load);
        assert_eq!(got.len(), want.len(), "{}", load.json());
        near_each(&got, &want, JACOBIAN_REL, &load.json().to_string());
        assert_eq!(v["simulation"]["config"]["load"], load.json());
    }
}

#[test]
fn a_capacitor_and_a_coupled_mass_keep_the_cycle_s_energy_balance() {
    for load in [
        TestLoad::Alternator(2.0, 0.5, 0.01, 4.0, Some(0.02)),
        TestLoad::Smd(1.5, 2000.0, 7.0),
    ] {
        let v = simulate(json!({"load": load.json(), "sim": {"duration_s": 4.0}}));
        let c = &v["simulation"]["cycle"];
        let balance = c["energy_balance_rel"].as_f64().unwrap();
        assert!(
            balance.abs() < stirling_lab::numeric::tolerance::ENERGY_BALANCE_REL,
            "{}: {balance}",
            load.json()
        );
        assert!(c["load_power_w"].as_f64().unwrap() > 0.0, "{}", load.json());
    }
}

#[test]
fn an_old_request_s_load_opens_as_the_same_machine() {
    let run = |body: Value| {
        let mut v = simulate(body);
        v["simulation"]["config"] = Value::Null;
        v
    };
    // sim.b_load is a damper.
    assert_eq!(
        run(json!({"sim": {"b_load": 2.0, "duration_s": 1.0}})),
        run(json!({"load": {"kind": "damper", "b_load": 2.0}, "sim": {"duration_s": 1.0}}))
    );
    // sim.alternator's resistance is all load: R_c = 0, R_l = R.
    let old = json!({"motor_constant_n_per_a": 2.0, "resistance_ohm": 4.5, "inductance_h": 0.01});
    let new = TestLoad::Alternator(2.0, 0.0, 0.01, 4.5, None).json();
    assert_eq!(
        run(json!({"sim": {"alternator": old, "duration_s": 1.0}})),
        run(json!({"load": new, "sim": {"duration_s": 1.0}}))
    );
    // Both: the alternator is the load and the damper is the piston's own damping.
    let both = simulate(json!({"sim": {"alternator": old, "b_load": 0.5, "duration_s": 0.2}}));
    let b_p = b10b()["b_p"].as_f64().unwrap();
    assert_eq!(both["params"]["b_p"].as_f64().unwrap(), b_p + 0.5);
    assert_eq!(both["simulation"]["config"]["load"], new);
    // An old field beside a load: refused, naming the old field.
    let (status, v) = call("simulate", json!({"load": new, "sim": {"b_load": 1.0}}));
    assert_eq!(status, 422);
    assert_eq!(v["fields"][0]["field"], "sim.b_load", "{v}");
}

/// The run: b10b with the alternator, the stroke held at 3 mm by the motor constant (the
/// load resistance cannot: with K = 2 the engine runs for every R_l), T_h stepped 600 → 700 K
/// at 8 s of 20 s.
fn held(controlled: bool) -> Value {
    let mut sim = json!({"duration_s": 20.0, "t_h_steps": [{"at_s": 8.0, "t_h": 700.0}]});
    if controlled {
        sim["controller"] = json!({"kind": "stroke", "y_amplitude_m": 0.003,
            "acts_on": "load.motor_constant_n_per_a"});
    }
    simulate(json!({"load": ALTERNATOR.json(), "sim": sim}))
}

/// The piston's amplitude of each cycle after `from` s: half the rise from a minimum to the next
/// maximum, read off the samples.
fn strokes(v: &Value, from: f64) -> Vec<(f64, f64)> {
    let t: Vec<f64> = serde_json::from_value(v["simulation"]["t_s"].clone()).unwrap();
    let y: Vec<f64> = serde_json::from_value(v["simulation"]["y_m"].clone()).unwrap();
    let mut out = vec![];
    let mut low = f64::INFINITY;
    for k in 1..y.len() - 1 {
        if y[k] < y[k - 1] && y[k] <= y[k + 1] {
            low = y[k];
        }
        if y[k] > y[k - 1] && y[k] >= y[k + 1] && low.is_finite() && t[k] >= from {
            out.push((t[k], 0.5 * (y[k] - low)));
        }
    }
    out
}

#[test]
fn the_controller_holds_the_stroke_through_a_t_h_step_and_without_it_the_stroke_moves() {
    let on = held(true);
    let c = &on["simulation"]["controller"];
    let last = strokes(&on, 19.0);
    let set = 0.003;
    let (lo, hi) = last.iter().fold((f64::INFINITY, 0.0_f64), |(lo, hi), s| {
        (lo.min(s.1), hi.max(s.1))
    });
    // The aim: the last cycle within 2 % of the set point, varying ≤ 1 % over the last
    // second (read off the samples here, so to their resolution: 64 a cycle).
    let end = last.last().unwrap().1;
    assert!((end / set - 1.0).abs() <= 0.02, "{end} {c}");
    assert!((hi - lo) / set <= 0.01, "{lo} {hi}");
    assert_eq!(c["settled"], true, "{c}");
    assert!(c["error_rel"].as_f64().unwrap().abs() <= 0.02);
    assert!(c["settling_time_s"].as_f64().unwrap() < 12.0, "{c}");
    assert_eq!(c["actuator"]["field"], "load.motor_constant_n_per_a");
    let actuator: Vec<f64> = serde_json::from_value(on["simulation"]["actuator"].clone()).unwrap();
    assert_eq!(actuator.len(), 2000);
    // Without it the end stops hold the stroke: near them (8.3 mm against their 8.85), and the
    // same step moves it by 7.7 % (the issue expected more than 10 %; the stops are stiff).
    let off = held(false);
    let before = strokes(&off, 7.0)[0].1;
    let after = strokes(&off, 19.0).last().unwrap().1;
    assert!(before > 2.5 * set, "{before}");
    assert!((after / before - 1.0).abs() > 0.07, "{before} -> {after}");
    assert!(off["simulation"].get("controller").is_none());
}

#[test]
fn the_controller_settles_where_the_written_out_machine_neither_grows_nor_decays() {
    let on = held(true);
    let k_final = on["simulation"]["controller"]["actuator"]["final"]
        .as_f64()
        .unwrap();
    // At 700 K, the motor constant where the leading eigenvalue of the loaded state matrix is on
    // the axis: the linear machine's amplitude then neither grows nor decays.
    let hot = with(b10b(), "t_h", 700.0);
    let k_edge = bisect(
        |k| leading(&eigen(&hot, TestLoad::Alternator(k, 0.5, 0.01, 4.0, None))).re > 0.0,
        2.0,
        20.0,
    );
    // At a 3 mm stroke the gas law is slightly nonlinear (about an eighth of the travel): the
    // cycle's balance lies within 1 % of the linear one's.
    assert!(
        (k_final / k_edge - 1.0).abs() < 0.01,
        "{k_final} against {k_edge}"
    );
    // And the reference it started from is the linear edge at 600 K.
    let k_600 = bisect(
        |k| {
            leading(&eigen(
                &b10b(),
                TestLoad::Alternator(k, 0.5, 0.01, 4.0, None),
            ))
            .re > 0.0
        },
        2.0,
        20.0,
    );
    let reference = on["simulation"]["config"]["controller"]["reference"]
        .as_f64()
        .unwrap();
    assert!(
        (reference / k_600 - 1.0).abs() < 1e-6,
        "{reference} against {k_600}"
    );
}

/// The amplitude loop's roots, from its companion matrix: τs³ + s² + a s + b.
fn loop_roots(tau: f64, a: f64, b: f64) -> Vec<stirling_lab::numeric::C64> {
    let m = nalgebra::DMatrix::from_row_slice(
        3,
        3,
        &[0.0, 1.0, 0.0, 0.0, 0.0, 1.0, -b / tau, -a / tau, -1.0 / tau],
    );
    m.complex_eigenvalues().iter().copied().collect()
}

#[test]
fn proposed_gains_make_a_stable_amplitude_loop_and_requested_ones_are_judged() {
    let config = |gains: Value| {
        let mut ctl = json!({"kind": "stroke", "y_amplitude_m": 0.003,
            "acts_on": "load.motor_constant_n_per_a"});
        for (k, v) in gains.as_object().unwrap() {
            ctl[k] = v.clone();
        }
        let v = simulate(json!({"load": ALTERNATOR.json(),
            "sim": {"duration_s": 0.2, "samples": 20, "controller": ctl}}));
        v["simulation"]["config"]["controller"].clone()
    };
    let c = config(json!({}));
    let f = |k: &str| c[k].as_f64().unwrap();
    let (tau, g) = (f("filter_s"), f("growth_slope_per_s"));
    // g = dσ/d ln K at the reference, by a central difference on the written-out matrix.
    let sigma = |k: f64| {
        leading(&eigen(
            &b10b(),
            TestLoad::Alternator(k, 0.5, 0.01, 4.0, None),
        ))
        .re
    };
    let r = f("reference");
    let want_g = (sigma(r * 1.001) - sigma(r * 0.999)) / (1.001f64.ln() - 0.999f64.ln());
    assert!((g / want_g - 1.0).abs() < 1e-3, "{g} against {want_g}");
    // The frequency the estimate uses: the leading pole's at the reference.
    let w = leading(&eigen(
        &b10b(),
        TestLoad::Alternator(r, 0.5, 0.01, 4.0, None),
    ))
    .im
    .abs();
    let hz = f("frequency_hz");
    assert!(
        (hz * 2.0 * std::f64::consts::PI / w - 1.0).abs() < 1e-6,
        "{hz} {w}"
    );
    assert_eq!(c["gains_proposed"], true);
    // The actuator's limits: K's own range, 0.1 to 20 N/A.
    assert_eq!(c["range"], json!([0.1, 20.0]));
    assert!(
        loop_roots(tau, g * f("kp"), g * f("ki"))
            .iter()
            .all(|z| z.re < 0.0)
    );
    assert_eq!(c["loop_stable"], true);
    // Requested gains: the core's verdict is the roots' verdict.
    for (kp, ki) in [
        (f("kp"), 0.0),
        (f("kp"), f("ki") * 3.0),
        (-f("kp"), f("ki")),
        (f("kp") * 0.1, f("ki") * 40.0),
    ] {
        let c = config(json!({"kp": kp, "ki": ki}));
        let stable = if ki == 0.0 {
            g * kp > 0.0
        } else {
            loop_roots(tau, g * kp, g * ki).iter().all(|z| z.re < 0.0)
        };
        assert_eq!(c["loop_stable"], stable, "kp {kp} ki {ki}: {c}");
        assert_eq!(c["loop_note"].is_string(), !stable, "{c}");
        assert_eq!(c["gains_proposed"], false);
    }
}

#[test]
fn a_controller_or_a_step_that_cannot_be_is_refused_naming_its_field() {
    let refused = |load: Value, sim: Value| {
        let (status, v) = call("simulate", json!({"load": load, "sim": sim}));
        assert_eq!(status, 422, "{v}");
        (
            v["fields"][0]["field"].as_str().unwrap().to_string(),
            v["fields"][0]["reason"].as_str().unwrap().to_string(),
        )
    };
    let stroke = |acts_on: Option<&str>, y: f64| {
        let mut c = json!({"kind": "stroke", "y_amplitude_m": y});
        if let Some(a) = acts_on {
            c["acts_on"] = json!(a);
        }
        json!({"controller": c})
    };
    let (f, why) = refused(json!({"kind": "none"}), stroke(None, 0.003));
    assert_eq!(f, "sim.controller.acts_on");
    assert!(why.contains("none"), "{why}");
    // With K = 2 the engine runs for every load resistance: R_l cannot hold the stroke.
    let (f, why) = refused(ALTERNATOR.json(), stroke(None, 0.003));
    assert_eq!(f, "sim.controller.acts_on");
    assert!(why.contains("runs for every load_resistance_ohm"), "{why}");
    let (f, _) = refused(ALTERNATOR.json(), stroke(Some("load.mass_kg"), 0.003));
    assert_eq!(f, "sim.controller.acts_on");
    let (f, _) = refused(ALTERNATOR.json(), stroke(None, 0.5));
    assert_eq!(f, "sim.controller.y_amplitude_m");
    // Exactly at the piston's stop, or zero: refused too.
    let plain = simulate(json!({"sim": {"duration_s": 0.1, "samples": 5}}));
    let stop = plain["simulation"]["config"]["y_stop_m"].as_f64().unwrap();
    for y in [stop, 0.0] {
        let (f, _) = refused(ALTERNATOR.json(), stroke(None, y));
        assert_eq!(f, "sim.controller.y_amplitude_m", "{y}");
    }
    let (f, _) = refused(
        ALTERNATOR.json(),
        json!({"duration_s": 5.0, "t_h_steps": [{"at_s": 6.0, "t_h": 700.0}]}),
    );
    assert_eq!(f, "sim.t_h_steps[0].at_s");
    let (f, _) = refused(
        ALTERNATOR.json(),
        json!({"t_h_steps": [{"at_s": 1.0, "t_h": 100.0}]}),
    );
    assert_eq!(f, "sim.t_h_steps[0].t_h");
    // A strong alternator's load resistance does hold it (it stalls the engine below 1.87 Ω).
    let v = simulate(
        json!({"load": TestLoad::Alternator(4.0, 0.5, 0.01, 4.0, None).json(),
        "sim": {"duration_s": 0.2, "samples": 20, "controller": {"kind": "stroke", "y_amplitude_m": 0.003}}}),
    );
    let r = v["simulation"]["config"]["controller"]["reference"]
        .as_f64()
        .unwrap();
    assert!((r - 1.87).abs() < 0.005, "{r}");
}

#[test]
fn a_damper_s_controller_starts_at_the_critical_load_with_a_floor_below_its_range() {
    // b_load's range starts at zero (0 to 50 N·s/m): the actuator's floor is a ten-thousandth
    // of its top, and it starts where the written-out machine neither grows nor decays.
    let v = simulate(json!({"load": {"kind": "damper", "b_load": 1.0},
        "sim": {"duration_s": 0.2, "samples": 20,
                "controller": {"kind": "stroke", "y_amplitude_m": 0.003}}}));
    let c = &v["simulation"]["config"]["controller"];
    assert_eq!(c["acts_on"], "load.b_load");
    assert_eq!(c["range"], json!([50.0 * 1e-4, 50.0]));
    let edge = bisect(
        |b| leading(&eigen(&b10b(), TestLoad::Damper(b))).re > 0.0,
        0.0,
        50.0,
    );
    let r = c["reference"].as_f64().unwrap();
    assert!((r / edge - 1.0).abs() < 1e-6, "{r} against {edge}");
}
