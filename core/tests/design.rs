//! Design to requirements (`POST /api/design`), against the loaded machine written out in the
//! tests (`loaded`): its eigenvalues by nalgebra, its onset by a bisection here, its load power
//! from the alternator's circuit written here; a dense grid search for the objective.

use serde_json::{Value, json};
use stirling_lab::numeric::{C64, tolerance};

mod loaded;
use loaded::*;

stirling_lab::one_libm!();

/// The issue's alternator: K = 2 N/A, R_c = 0.5 Ω, L = 10 mH, R_l = 4 Ω.
const ALTERNATOR: TestLoad = TestLoad::Alternator(2.0, 0.5, 0.01, 4.0, None);

fn design(body: Value) -> Value {
    let (status, v) = call("design", body);
    assert_eq!(status, 200, "{v}");
    v
}

/// The parameters of a design, as the written-out machine takes them.
fn params_of(d: &Value) -> serde_json::Map<String, Value> {
    d["params"].as_object().unwrap().clone()
}

/// The alternator of a design, with its load resistance as the design has it.
fn alternator_of(d: &Value) -> TestLoad {
    let l = &d["load"];
    let g = |k: &str| l[k].as_f64().unwrap();
    TestLoad::Alternator(
        g("motor_constant_n_per_a"),
        g("coil_resistance_ohm"),
        g("inductance_h"),
        g("load_resistance_ohm"),
        None,
    )
}

fn frequency_hz(p: &serde_json::Map<String, Value>, load: TestLoad) -> f64 {
    leading_upper(&eigen(p, load)).im / (2.0 * std::f64::consts::PI)
}

/// The leading pole, its upper member where it is a pair.
fn leading_upper(z: &[C64]) -> C64 {
    let top = leading(z);
    C64::new(top.re, top.im.abs())
}

/// The onset T_h by bisection on the written-out machine's eigenvalues between T_k and 1500 K.
fn onset_k(p: &serde_json::Map<String, Value>, load: TestLoad) -> f64 {
    let t_k = p["t_k"].as_f64().unwrap();
    bisect(
        |t| leading(&eigen(&with(p.clone(), "t_h", t), load)).re > 0.0,
        t_k * 1.001,
        1500.0,
    )
}

/// The alternator's load power at piston amplitude y and the machine's frequency: the current
/// amplitude K·ω·y / |R_c + R_l + jωL| through R_l, ½ R_l i².
fn load_power_w(p: &serde_json::Map<String, Value>, load: TestLoad, y: f64) -> f64 {
    let TestLoad::Alternator(k, rc, l, rl, None) = load else {
        panic!("the tests' power is an alternator's without a capacitor")
    };
    let w = leading_upper(&eigen(p, load)).im;
    let i = k * w * y / C64::new(rc + rl, w * l).norm();
    0.5 * rl * i * i
}

/// The ranges of k_d and R_l the objective and front tests search.
const KD: (f64, f64) = (100.0, 1000.0);
const RL: (f64, f64) = (0.1, 20.0);

/// b10b with the issue's alternator on an n × n log grid of k_d and R_l over `KD` and `RL`.
fn kd_rl_grid(n: usize) -> Vec<(serde_json::Map<String, Value>, TestLoad)> {
    let at = |(lo, hi): (f64, f64), i: usize| lo * (hi / lo).powf(i as f64 / (n - 1) as f64);
    let base = b10b();
    let mut out = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let load = TestLoad::Alternator(2.0, 0.5, 0.01, at(RL, j), None);
            out.push((with(base.clone(), "k_d", at(KD, i)), load));
        }
    }
    out
}

/// Small deterministic factors for the hidden engines (a linear congruential generator).
fn factors(seed: u64, n: usize) -> Vec<f64> {
    let mut s = seed;
    (0..n)
        .map(|_| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let u = (s >> 11) as f64 / (1u64 << 53) as f64;
            0.6 * (1.6f64 / 0.6).powf(u)
        })
        .collect()
}

#[test]
fn requirements_taken_from_hidden_engines_are_met_by_the_designs_found() {
    let base = b10b();
    for seed in 1..=4 {
        // A hidden engine: b10b with its displacer spring, displacer mass and area changed.
        let f = factors(seed, 3);
        let mut hidden = base.clone();
        for (name, x) in ["k_d", "m_d", "a"].iter().zip(&f) {
            let v = base[*name].as_f64().unwrap() * x;
            hidden.insert((*name).into(), json!(v));
        }
        let (freq, onset) = (
            frequency_hz(&hidden, ALTERNATOR),
            onset_k(&hidden, ALTERNATOR),
        );
        let bounds = |name: &str| {
            let v = base[name].as_f64().unwrap();
            json!({"from": v * 0.5, "to": v * 2.0})
        };
        let v = design(json!({
            "load": ALTERNATOR.json(),
            "variables": {"k_d": bounds("k_d"), "m_d": bounds("m_d"), "a": bounds("a")},
            "requirements": {
                "frequency_hz": {"min": freq * 0.99, "max": freq * 1.01},
                "onset_t_h_k": {"max": onset + 2.0},
            },
        }));
        assert_eq!(v["feasible"], true, "hidden {f:?}: {}", v["reason"]);
        // Every design said to meet the requirements does, on the machine written out here.
        let candidates = v["candidates"].as_array().unwrap();
        assert!(!candidates.is_empty());
        assert_eq!(candidates[0], v["best"]);
        for c in candidates {
            let all_met = c["requirements"]
                .as_object()
                .unwrap()
                .values()
                .all(|m| m["met"] == true);
            if !all_met {
                continue;
            }
            let p = params_of(c);
            let (got_f, got_onset) = (frequency_hz(&p, ALTERNATOR), onset_k(&p, ALTERNATOR));
            assert!(
                got_f >= freq * 0.99 && got_f <= freq * 1.01,
                "{got_f} Hz outside {freq} ± 1 %"
            );
            assert!(
                got_onset <= onset + 2.0,
                "onset {got_onset} above {onset} + 2"
            );
            let reported = c["figures"]["onset_t_h_k"].as_f64().unwrap();
            assert!(
                (reported - got_onset).abs() < 1e-6,
                "{reported} vs {got_onset}"
            );
            for name in ["k_d", "m_d", "a"] {
                let (x, lo, hi) = (
                    p[name].as_f64().unwrap(),
                    bounds(name)["from"].as_f64().unwrap(),
                    bounds(name)["to"].as_f64().unwrap(),
                );
                assert!(x >= lo && x <= hi, "{name} = {x} outside [{lo}, {hi}]");
                assert_eq!(c["variables"][name].as_f64().unwrap(), x);
            }
        }
        // Without an objective the best is the feasible design nearest the current one: no
        // feasible candidate is nearer.
        let best_distance = v["best"]["distance"].as_f64().unwrap();
        for c in candidates {
            if c["requirements"]
                .as_object()
                .unwrap()
                .values()
                .all(|m| m["met"] == true)
            {
                assert!(c["distance"].as_f64().unwrap() >= best_distance);
            }
        }
    }
}

#[test]
fn the_most_power_found_is_at_least_a_dense_grid_s_over_two_variables() {
    // Maximise the load power at 4 mm over the displacer spring and the load resistance, with
    // the frequency held between 13.5 and 14.5 Hz.
    let y = 0.004;
    let ((kd_lo, kd_hi), (rl_lo, rl_hi)) = (KD, RL);
    let v = design(json!({
        "load": ALTERNATOR.json(),
        "linear": {"y_amplitude_m": y},
        "variables": {
            "k_d": {"from": kd_lo, "to": kd_hi},
            "load.load_resistance_ohm": {"from": rl_lo, "to": rl_hi},
        },
        "requirements": {"frequency_hz": {"min": 13.5, "max": 14.5}},
        "objective": {"maximize": "load_power_w"},
    }));
    assert_eq!(v["feasible"], true, "{}", v["reason"]);
    let best = &v["best"];
    let (p, load) = (params_of(best), alternator_of(best));
    let power = load_power_w(&p, load, y);
    let reported = best["objective"].as_f64().unwrap();
    assert!(
        (reported / power - 1.0).abs() < 1e-9,
        "{reported} vs {power}"
    );
    assert_eq!(best["figures"]["load_power_w"], best["objective"]);
    let f = frequency_hz(&p, load);
    assert!((13.5..=14.5).contains(&f), "{f}");
    // The grid: 60 × 60, log-spaced, each point's frequency and power written out here.
    let mut grid_best = 0.0_f64;
    for (p, load) in kd_rl_grid(60) {
        if (13.5..=14.5).contains(&frequency_hz(&p, load)) {
            grid_best = grid_best.max(load_power_w(&p, load, y));
        }
    }
    assert!(grid_best > 0.0, "the grid has feasible points");
    assert!(
        power >= grid_best * (1.0 - 1e-6),
        "design {power} W below the grid's {grid_best} W"
    );
}

#[test]
fn requirements_no_design_meets_are_named_with_the_shortfall() {
    // An onset below T_k (288.15 K) cannot be: no engine starts colder than its cold side.
    let v = design(json!({
        "load": ALTERNATOR.json(),
        "variables": {"k_d": {}, "a": {}},
        "requirements": {"onset_t_h_k": {"max": 250.0}},
    }));
    assert_eq!(v["feasible"], false);
    assert_eq!(v["binding"], json!(["onset_t_h_k"]));
    let met = &v["best"]["requirements"]["onset_t_h_k"];
    assert_eq!(met["met"], false);
    let (value, slack) = (
        met["value"].as_f64().unwrap(),
        met["slack"].as_f64().unwrap(),
    );
    assert!(value > 288.15, "{value}");
    assert!((slack - (250.0 - value)).abs() < 1e-9, "{slack} {value}");
    let reason = v["reason"].as_str().unwrap();
    assert!(
        reason.contains("onset_t_h_k") && reason.contains("short"),
        "{reason}"
    );
    // The one requirement is not met even alone; nothing conflicts.
    assert_eq!(v["unmet_alone"], json!(["onset_t_h_k"]));
    assert_eq!(v["conflicts"], json!([]));
    // A frequency the bounds cannot reach: k_d and m_d within a factor of three of b10b's move it
    // by far less than to 200 Hz; the frequency is named, the onset (met everywhere) is not.
    let v = design(json!({
        "variables": {"k_d": {}, "m_d": {}},
        "requirements": {"frequency_hz": {"min": 200.0}, "onset_t_h_k": {"max": 1400.0}},
    }));
    assert_eq!(v["feasible"], false);
    assert_eq!(v["binding"], json!(["frequency_hz"]));
    let short = v["best"]["requirements"]["frequency_hz"]["slack"]
        .as_f64()
        .unwrap();
    let reached = v["best"]["figures"]["frequency_hz"].as_f64().unwrap();
    assert!((short - (reached - 200.0)).abs() < 1e-9);
    let p = params_of(&v["best"]);
    assert!((frequency_hz(&p, TestLoad::None) / reached - 1.0).abs() < 1e-9);
    // The frequency cannot be met even alone; the onset can: no pair conflicts.
    assert_eq!(v["unmet_alone"], json!(["frequency_hz"]));
    assert_eq!(v["conflicts"], json!([]));
    assert!(
        v["reason"]
            .as_str()
            .unwrap()
            .contains("Not met even alone: frequency_hz")
    );
}

/// The issue's problem: start below 330 K, run at 13–14 Hz, at least 50 mW at 4 mm, over k_d,
/// m_d and A with its alternator.
fn the_issue_s_problem(requirements: Value) -> Value {
    json!({
        "load": ALTERNATOR.json(),
        "linear": {"y_amplitude_m": 0.004},
        "variables": {"k_d": {"from": 100.0, "to": 1800.0}, "m_d": {"from": 0.025, "to": 0.225},
                      "a": {"from": 3.4e-4, "to": 3.0e-3}},
        "requirements": requirements,
    })
}

#[test]
fn the_issue_s_problem_names_the_requirements_that_conflict_and_a_grid_agrees() {
    let (v, reports) = with_progress(
        "design",
        the_issue_s_problem(json!({
            "onset_t_h_k": {"max": 330.0},
            "frequency_hz": {"min": 13.0, "max": 14.0},
            "load_power_w": {"min": 0.05},
        })),
    );
    assert_eq!(v["feasible"], false);
    // The search's 16 starts, then the diagnosis's: each of the three alone and each of their
    // three pairs, from four starts each, counted once the search has found no design.
    counted_one_by_one(&reports, 16 + (3 + 3) * 4);
    // Each can be met alone; 13–14 Hz neither with the onset below 330 K nor with 50 mW.
    assert_eq!(v["unmet_alone"], json!([]));
    assert_eq!(
        v["conflicts"],
        json!([
            ["onset_t_h_k", "frequency_hz"],
            ["frequency_hz", "load_power_w"]
        ])
    );
    let reason = v["reason"].as_str().unwrap();
    assert!(
        reason.contains("Met alone but not together: onset_t_h_k with frequency_hz; frequency_hz with load_power_w"),
        "{reason}"
    );
    // A 12³ log grid over the same bounds, by the machine written out here: some designs run at
    // 13–14 Hz, none of them with 50 mW at 4 mm or running at 330 K.
    let n = 12;
    let at = |lo: f64, hi: f64, i: usize| lo * (hi / lo).powf(i as f64 / (n - 1) as f64);
    let mut in_band = 0;
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                let p = with(
                    with(
                        with(b10b(), "k_d", at(100.0, 1800.0, i)),
                        "m_d",
                        at(0.025, 0.225, j),
                    ),
                    "a",
                    at(3.4e-4, 3.0e-3, k),
                );
                let f = frequency_hz(&p, ALTERNATOR);
                if !(13.0..=14.0).contains(&f) {
                    continue;
                }
                in_band += 1;
                let power = load_power_w(&p, ALTERNATOR, 0.004);
                assert!(power < 0.05, "{power} W at {f} Hz");
                // An onset below 330 K: running at 330 K already.
                let at_330 = leading(&eigen(&with(p.clone(), "t_h", 330.0), ALTERNATOR));
                assert!(at_330.re < 0.0, "runs at 330 K at {f} Hz");
            }
        }
    }
    assert!(in_band >= 10, "{in_band} grid designs at 13–14 Hz");
    // The pair that does not conflict: a design meeting both, by the machine written out here.
    let v = design(the_issue_s_problem(json!({
        "onset_t_h_k": {"max": 330.0},
        "load_power_w": {"min": 0.05},
    })));
    assert_eq!(v["feasible"], true);
    // Three variables, three times the budget of one: 60 machines a variable and start (and the
    // end's once more), which these runs need more than a third of (measured: 1,672 for the 16
    // starts).
    let (evaluations, starts) = (
        v["evaluations"].as_u64().unwrap(),
        v["starts"].as_u64().unwrap(),
    );
    let per_variable = tolerance::DESIGN_EVALS_PER_VARIABLE as u64;
    assert!(
        evaluations > starts * (per_variable + 3 + 1)
            && evaluations <= starts * (3 * per_variable + 1),
        "{evaluations} for {starts} starts"
    );
    let p = params_of(&v["best"]);
    assert!(onset_k(&p, ALTERNATOR) <= 330.0 + 1e-6);
    assert!(load_power_w(&p, ALTERNATOR, 0.004) >= 0.05 * (1.0 - 1e-9));
}

#[test]
fn a_stalled_engine_is_started_by_the_nearest_change_that_runs_it() {
    // b10b at 340 K is stalled (its onset is 360 K); over the piston friction and the displacer
    // spring, the nearest design that grows at 0.05/s or more.
    let v = design(json!({
        "params": {"t_h": 340.0},
        "variables": {"b_p": {}, "k_d": {}},
        "requirements": {"growth_rate_per_s": {"min": 0.05}},
    }));
    assert_eq!(v["feasible"], true, "{}", v["reason"]);
    let p = params_of(&v["best"]);
    let growth = leading(&eigen(&p, TestLoad::None)).re;
    assert!(growth >= 0.05, "{growth}");
    // Nearest: the growth requirement binds (more change than needed would be farther).
    assert_eq!(v["binding"], json!(["growth_rate_per_s"]));
    assert!(growth < 0.0501, "{growth}");
    // A design that meets its requirement needs no diagnosis.
    assert_eq!(
        (v["unmet_alone"].clone(), v["conflicts"].clone()),
        (json!([]), json!([]))
    );
}

#[test]
fn a_nearest_design_sits_at_its_bound_and_every_start_finds_it() {
    // b10b's onset is 360 K; the nearest k_d with the onset at 340 K or below, from six starts.
    let v = design(json!({
        "variables": {"k_d": {}},
        "requirements": {"onset_t_h_k": {"max": 340.0}},
        "starts": 6,
    }));
    assert_eq!(v["feasible"], true, "{}", v["reason"]);
    // The onset of the written-out machine, bisected: just inside the bound.
    let onset = onset_k(&params_of(&v["best"]), TestLoad::None);
    assert!(onset <= 340.0 + 1e-6 && onset > 339.9, "{onset}");
    // Every start ends at that design: the six ends are one candidate.
    assert_eq!(v["candidates"].as_array().unwrap().len(), 1, "{v}");
    // It binds: its room (measured: 0.004 K) is within DESIGN_BINDING_REL of the bound's 340 K.
    assert_eq!(v["binding"], json!(["onset_t_h_k"]));
    // Each run stops at its step tolerance, well before its budget of 60 machines a variable
    // (measured: 82 machines for the six runs).
    let evaluations = v["evaluations"].as_u64().unwrap();
    let budget = (6 * tolerance::DESIGN_EVALS_PER_VARIABLE) as u64;
    assert!(evaluations < budget / 2, "{evaluations} of {budget}");
    // A frequency bound binds alike: 12.5 Hz at most, met within 1e-4 Hz (measured 8e-5).
    let v = design(json!({
        "variables": {"k_d": {}},
        "requirements": {"frequency_hz": {"max": 12.5}},
        "starts": 6,
    }));
    let f = frequency_hz(&params_of(&v["best"]), TestLoad::None);
    assert!(f <= 12.5 && f > 12.5 - 1e-3, "{f}");
    assert_eq!(v["binding"], json!(["frequency_hz"]));
    assert_eq!(v["candidates"].as_array().unwrap().len(), 1, "{v}");
}

#[test]
fn a_figure_the_engine_lacks_where_it_starts_counts_as_missed() {
    // b10b-friction stalls with no phase crossover: no gain margin. Over b_p, the nearest design
    // with 10 dB of gain to spare (a gain margin of −10 dB or less: it runs); a missing margin
    // is no design.
    let v = design(json!({
        "preset": "b10b-friction",
        "variables": {"b_p": {}},
        "requirements": {"gain_margin_db": {"max": -10.0}},
    }));
    assert_eq!(v["feasible"], true, "{}", v["reason"]);
    let met = &v["best"]["requirements"]["gain_margin_db"];
    assert!(met["value"].as_f64().unwrap() <= -10.0, "{met}");
    let p = params_of(&v["best"]);
    assert!(leading(&eigen(&p, TestLoad::None)).re > 0.0, "{p:?}");
}

#[test]
fn the_same_seed_gives_the_same_bytes() {
    let body = json!({
        "load": ALTERNATOR.json(),
        "variables": {"k_d": {}, "m_d": {}},
        "requirements": {"frequency_hz": {"min": 12.0, "max": 13.0}},
        "objective": {"minimize": "onset_t_h_k"},
        "seed": 7,
        "starts": 6,
    });
    let once = design(body.clone());
    assert_eq!(once, design(body.clone()));
    // Every start evaluates machines; the count is theirs.
    let evaluations = once["evaluations"].as_u64().unwrap();
    assert!(evaluations >= 6 * 10, "{evaluations}");
    // The candidates are distinct designs.
    let c = once["candidates"].as_array().unwrap();
    for (i, a) in c.iter().enumerate() {
        for b in &c[i + 1..] {
            let differ = ["k_d", "m_d"].iter().any(|n| {
                let (x, y) = (
                    a["variables"][n].as_f64().unwrap(),
                    b["variables"][n].as_f64().unwrap(),
                );
                (x / y - 1.0).abs() > 1e-4
            });
            assert!(differ, "{a} and {b}");
        }
    }
    assert_eq!(
        (once["seed"].clone(), once["starts"].clone()),
        (json!(7), json!(6))
    );
    let mut reseeded = body.clone();
    reseeded["seed"] = json!(8);
    assert_eq!(design(reseeded)["seed"], 8);
}

#[test]
fn a_bad_problem_is_refused_naming_the_field_and_the_reason() {
    let alt = ALTERNATOR.json();
    let one = json!({"k_d": {}});
    let freq = json!({"frequency_hz": {"min": 10.0}});
    let nine: serde_json::Map<String, Value> =
        ["a", "a_r", "b", "b_d", "b_p", "k_d", "k_p", "m_d", "m_p"]
            .iter()
            .map(|n| (n.to_string(), json!({})))
            .collect();
    for (body, field, says) in [
        (json!({"requirements": freq}), "variables", "1 to 8"),
        (
            json!({"variables": nine, "requirements": freq}),
            "variables",
            "not 9",
        ),
        (
            json!({"variables": {"k_x": {}}, "requirements": freq}),
            "variables",
            "",
        ),
        (
            json!({"variables": {"load.load_resistance_ohm": {}}, "requirements": freq}),
            "variables.load.load_resistance_ohm",
            "has no field",
        ),
        (
            json!({"variables": {"k_d": {"from": 500.0, "to": 100.0}}, "requirements": freq}),
            "variables.k_d",
            "below",
        ),
        (
            json!({"variables": {"k_d": {"from": -1.0, "to": 100.0}}, "requirements": freq}),
            "variables.k_d.from",
            "",
        ),
        (
            json!({"variables": one, "requirements": {"speed": {"min": 1}}}),
            "requirements",
            "",
        ),
        (
            json!({"variables": one, "requirements": {"frequency_hz": {}}}),
            "requirements.frequency_hz",
            "min, a max",
        ),
        (
            json!({"variables": one, "requirements": {"frequency_hz": {"min": 14, "max": 13}}}),
            "requirements.frequency_hz",
            "not be above",
        ),
        (
            json!({"variables": one, "requirements": {"load_power_w": {"min": 0.05}}}),
            "requirements.load_power_w",
            "give a load",
        ),
        (
            json!({"variables": one, "objective": {"maximize": "load_power_w"}}),
            "objective",
            "give a load",
        ),
        (json!({"variables": one}), "requirements", "an objective"),
        (
            json!({"variables": one, "objective": {"minimize": "onset_t_h_k"},
                   "pareto": {"x": {"minimize": "onset_t_h_k"}, "y": {"maximize": "frequency_hz"}}}),
            "pareto",
            "not both",
        ),
        (
            json!({"variables": one, "pareto": {"x": {"minimize": "onset_t_h_k"}, "y": {"maximize": "onset_t_h_k"}}}),
            "pareto.y",
            "two different",
        ),
        (
            json!({"variables": one, "pareto": {"x": {"minimize": "onset_t_h_k"}, "y": {"maximize": "frequency_hz"}, "points": 2}}),
            "pareto.points",
            "3 to 50",
        ),
        (
            json!({"variables": one, "pareto": {"x": {"maximize": "load_power_w"}, "y": {"maximize": "frequency_hz"}}}),
            "pareto.x",
            "give a load",
        ),
        (
            json!({"variables": one, "requirements": freq, "starts": 0}),
            "starts",
            "1 to 64",
        ),
        (
            json!({"variables": one, "requirements": freq, "starts": 65}),
            "starts",
            "1 to 64",
        ),
        (
            json!({"load": alt, "variables": one, "requirements": freq, "linear": {"y_amplitude_m": -1.0}}),
            "linear.y_amplitude_m",
            "",
        ),
    ] {
        let (status, v) = call("design", body.clone());
        assert_eq!(status, 422, "{body}: {v}");
        let problems = v["fields"].as_array().unwrap_or_else(|| panic!("{v}"));
        assert!(
            problems
                .iter()
                .any(|p| p["field"].as_str().unwrap().starts_with(field)
                    && p["reason"].as_str().unwrap().contains(says)),
            "{body}: want {field} ({says}), got {v}"
        );
    }
}

#[test]
fn a_pareto_front_of_power_against_onset_is_not_beaten_by_a_grid() {
    // The load resistance trades power for onset: nearer the matched load the piston is damped
    // harder and starts later. Over k_d and R_l, the frequency held between 12 and 15 Hz.
    let y = 0.004;
    let ((kd_lo, kd_hi), (rl_lo, rl_hi)) = (KD, RL);
    let mut body = json!({
        "load": ALTERNATOR.json(),
        "linear": {"y_amplitude_m": y},
        "variables": {
            "k_d": {"from": kd_lo, "to": kd_hi},
            "load.load_resistance_ohm": {"from": rl_lo, "to": rl_hi},
        },
        "requirements": {"frequency_hz": {"min": 12.0, "max": 15.0}},
        "pareto": {"x": {"maximize": "load_power_w"}, "y": {"minimize": "onset_t_h_k"}, "points": 8},
        "starts": 6,
    });
    let v = design(body.clone());
    assert_eq!(v["feasible"], true, "{}", v["reason"]);
    // The machines evaluated: the search's (the same problem without its front), and the front's
    // own runs (2 × 6 for its ends, 6 × 2 for its inner levels) within their budget of 60 a
    // variable each (measured: 1,379 in all, 216 of them the search's).
    let search = {
        let mut alone = body.clone();
        alone.as_object_mut().unwrap().remove("pareto");
        design(alone)["evaluations"].as_u64().unwrap()
    };
    let all = v["evaluations"].as_u64().unwrap();
    let runs = (6 + 2 * 6 + 6 * 2) as u64;
    let budget = runs * (2 * tolerance::DESIGN_EVALS_PER_VARIABLE as u64 + 1);
    assert!(
        all >= search + (runs - 6) && all <= budget,
        "{all}: {search} the search's, {budget} the budget"
    );
    let front = v["front"].as_array().unwrap();
    assert!(front.len() >= 4, "{} designs on the front", front.len());
    let mut figures = Vec::new();
    for d in front {
        let (p, load) = (params_of(d), alternator_of(d));
        let f = frequency_hz(&p, load);
        assert!((12.0..=15.0).contains(&f), "{f}");
        let (power, onset) = (load_power_w(&p, load, y), onset_k(&p, load));
        let reported = (
            d["figures"]["load_power_w"].as_f64().unwrap(),
            d["figures"]["onset_t_h_k"].as_f64().unwrap(),
        );
        assert!(
            (reported.0 / power - 1.0).abs() < 1e-9,
            "{reported:?} {power}"
        );
        assert!((reported.1 - onset).abs() < 1e-6, "{reported:?} {onset}");
        figures.push((power, onset));
    }
    // Best power first; along the front the onset falls as the power does; none dominates another.
    for w in figures.windows(2) {
        assert!(w[0].0 >= w[1].0 && w[0].1 >= w[1].1 - 1e-9, "{figures:?}");
    }
    // The levels between the two ends fill the front: no gap of more than half its onset span.
    let span = figures[0].1 - figures.last().unwrap().1;
    assert!(span > 1.0, "{figures:?}");
    assert!(
        figures.windows(2).all(|w| w[0].1 - w[1].1 <= 0.5 * span),
        "{figures:?}"
    );
    levels_are_met(&v, "onset_t_h_k", 8, 0.05);
    // The same front from its other end, the power held to levels (at least each level, with a
    // requirement of its own on the power that the levels tighten): power against onset again.
    body["pareto"] =
        json!({"x": {"minimize": "onset_t_h_k"}, "y": {"maximize": "load_power_w"}, "points": 5});
    body["requirements"]["load_power_w"] = json!({"min": 1e-4});
    let back = design(body.clone());
    assert_eq!(back["feasible"], true, "{}", back["reason"]);
    levels_are_met(&back, "load_power_w", 5, 1e-4);
    // And the onset's levels within a requirement of its own on the onset (at most 1000 K).
    body["pareto"] =
        json!({"x": {"maximize": "load_power_w"}, "y": {"minimize": "onset_t_h_k"}, "points": 5});
    body["requirements"] =
        json!({"frequency_hz": {"min": 12.0, "max": 15.0}, "onset_t_h_k": {"max": 1000.0}});
    let held = design(body.clone());
    assert_eq!(held["feasible"], true, "{}", held["reason"]);
    levels_are_met(&held, "onset_t_h_k", 5, 0.05);
    // A front whose requirements cannot be met is empty.
    let v = design(json!({
        "load": ALTERNATOR.json(),
        "variables": {"k_d": {}},
        "requirements": {"frequency_hz": {"min": 500.0}},
        "pareto": {"x": {"maximize": "load_power_w"}, "y": {"minimize": "onset_t_h_k"}, "points": 4},
        "starts": 2,
    }));
    assert_eq!(
        (v["feasible"].clone(), v["front"].clone()),
        (json!(false), json!([]))
    );
    // No front is searched for it: its machines are the search's and the diagnosis's alone.
    let without = design(json!({
        "load": ALTERNATOR.json(),
        "variables": {"k_d": {}},
        "requirements": {"frequency_hz": {"min": 500.0}},
        "starts": 2,
    }));
    assert_eq!(v["evaluations"], without["evaluations"]);
    // No point of a 20 × 20 grid (frequency in its band) is clearly better in both.
    for (p, load) in kd_rl_grid(20) {
        let runs_hot = leading(&eigen(&with(p.clone(), "t_h", 1500.0), load)).re > 0.0;
        if !runs_hot || !(12.0..=15.0).contains(&frequency_hz(&p, load)) {
            continue; // stalled at every T_h to 1500 K: no onset to compare
        }
        let (power, onset) = (load_power_w(&p, load, y), onset_k(&p, load));
        for &(fp, fo) in &figures {
            assert!(
                !(power > fp * 1.01 && onset < fo - 0.5),
                "grid {p:?} {}: {power} W, {onset} K beats the front's {fp} W, {fo} K",
                load.json()
            );
        }
    }
}

#[test]
fn start_it_here_finds_the_smallest_changes_that_start_a_stalled_engine() {
    // b10b at 340 K is stalled (onset 360 K).
    let (v, reports) = with_progress("start-here", json!({"params": {"t_h": 340.0}}));
    assert_eq!(v["running"], false);
    assert_eq!(v["target_per_s"], 0.5);
    // Every parameter but T_h alone and each pair of them, from its own starts, counted one by
    // one; each run evaluates machines.
    let n = stirling_lab::model::ParamName::ALL.len() - 1;
    let runs = (n + n * (n - 1) / 2) * tolerance::START_HERE_STARTS;
    counted_one_by_one(&reports, runs);
    assert!(
        v["evaluations"].as_u64().unwrap() >= runs as u64,
        "{}",
        v["evaluations"]
    );
    let base = with(b10b(), "t_h", 340.0);
    let growth = |p: &serde_json::Map<String, Value>| leading(&eigen(p, TestLoad::None)).re;
    assert!((v["growth_rate_per_s"].as_f64().unwrap() - growth(&base)).abs() < 1e-9);
    let single = v["single"].as_array().unwrap();
    assert!(single.len() >= 3, "{v}");
    let mut last = 0.0;
    for c in single {
        let p = params_of(c);
        assert!(growth(&p) >= 0.5, "{c}");
        // One field changed, the rest as they were.
        let to = c["to"].as_object().unwrap();
        assert_eq!(to.len(), 1);
        let (name, value) = to.iter().next().unwrap();
        for (k, x) in &base {
            if k != name {
                assert_eq!(&p[k], x, "{name} changed {k} too");
            }
        }
        assert_eq!(p[name].as_f64().unwrap(), value.as_f64().unwrap());
        // The smallest change of that field: where the growth first reaches the margin, on the
        // way from its value to the one found (a bisection on the written-out machine).
        let (from, found) = (c["from"][name].as_f64().unwrap(), value.as_f64().unwrap());
        let edge = bisect(
            |x| growth(&with(base.clone(), name, x)) >= 0.5,
            from.min(found),
            from.max(found),
        );
        let span = (found - from).abs();
        assert!(
            (found - edge).abs() <= 2e-3 * span.max(edge.abs() * 1e-3),
            "{name}: {found} against the edge {edge}"
        );
        // Ranked by distance.
        let d = c["distance"].as_f64().unwrap();
        assert!(d >= last, "{single:?}");
        last = d;
    }
    let pairs = v["pairs"].as_array().unwrap();
    assert!(!pairs.is_empty());
    for c in pairs {
        assert_eq!(c["to"].as_object().unwrap().len(), 2);
        assert!(growth(&params_of(c)) >= 0.5, "{c}");
    }
    // Two fields can always do at least what one does.
    let best_single = single[0]["distance"].as_f64().unwrap();
    let best_pair = pairs[0]["distance"].as_f64().unwrap();
    assert!(
        best_pair <= best_single * 1.01,
        "{best_pair} > {best_single}"
    );
}

#[test]
fn start_it_here_stalls_a_running_engine_and_refuses_a_bad_margin() {
    let (status, v) = call(
        "start-here",
        json!({"load": ALTERNATOR.json(), "margin_per_s": 1.0}),
    );
    assert_eq!(status, 200, "{v}");
    assert_eq!(v["running"], true);
    assert_eq!(v["target_per_s"], -1.0);
    for c in v["single"]
        .as_array()
        .unwrap()
        .iter()
        .chain(v["pairs"].as_array().unwrap())
    {
        let p = params_of(c);
        let load = alternator_of(c);
        assert!(leading(&eigen(&p, load)).re <= -1.0, "{c}");
    }
    assert!(!v["single"].as_array().unwrap().is_empty());
    for bad in [json!(0.0), json!(-1.0)] {
        let (status, v) = call("start-here", json!({"margin_per_s": bad}));
        assert_eq!(status, 422);
        assert_eq!(v["fields"][0]["field"], "margin_per_s", "{v}");
    }
}

#[test]
fn the_page_learns_the_figures_and_limits_from_meta() {
    let (_, m) = call("meta", json!({}));
    let figures = m["design_figures"].as_array().unwrap();
    let ids: Vec<&str> = figures.iter().map(|f| f["id"].as_str().unwrap()).collect();
    assert_eq!(
        ids,
        [
            "onset_t_h_k",
            "frequency_hz",
            "growth_rate_per_s",
            "gain_margin_db",
            "phase_margin_deg",
            "critical_b_p",
            "load_power_w",
            "power_density_w_per_kg",
            "moving_mass_kg"
        ]
    );
    for f in figures {
        let id = f["id"].as_str().unwrap();
        assert!(
            !f["label"].as_str().unwrap().is_empty() && f["unit"].is_string(),
            "{f}"
        );
        assert_eq!(
            f["needs_load"],
            id.starts_with("load_power") || id.starts_with("power_density"),
            "{id}"
        );
        // Each is a requirement the API takes: a problem refused only for its variables.
        let (status, v) = call(
            "design",
            json!({"load": ALTERNATOR.json(), "variables": {}, "requirements": {id: {"min": 1.0}}}),
        );
        assert_eq!(status, 422);
        let named: Vec<&str> = v["fields"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["field"].as_str().unwrap())
            .collect();
        assert_eq!(named, ["variables"], "{id}: {v}");
    }
    let l = &m["limits"];
    assert_eq!(
        (
            l["design_variables_max"].clone(),
            l["design_starts_max"].clone()
        ),
        (json!(8), json!(64))
    );
    assert_eq!(
        (
            l["design_starts_default"].clone(),
            l["design_front_points_default"].clone()
        ),
        (json!(16), json!(20))
    );
    assert_eq!(l["design_front_points_max"], 50);
}

#[test]
fn each_figure_is_named_as_the_request_names_it_and_found_in_its_table() {
    use stirling_lab::analysis::design::{FIGURES, Figure};
    for (i, info) in FIGURES.iter().enumerate() {
        assert_eq!(info.id as usize, i);
        assert_eq!(
            (info.id.info().id, info.id.info().label),
            (info.id, info.label)
        );
        assert_eq!(serde_json::to_value(info.id).unwrap(), info.id.as_str());
        let back: Figure = serde_json::from_value(json!(info.id.as_str())).unwrap();
        assert_eq!(back, info.id);
        assert!(info.scale > 0.0);
    }
}

#[test]
fn a_variable_s_coordinate_is_logarithmic_above_zero_and_linear_from_it() {
    use stirling_lab::analysis::design::Variable;
    use stirling_lab::model::{Field, ParamName};
    let log = Variable {
        field: Field::Param(ParamName::KD),
        from: 10.0,
        to: 1000.0,
    };
    for (u, v) in [
        (0.0, 10.0),
        (0.5, 100.0),
        (1.0, 1000.0),
        (0.25, 10.0 * 10f64.powf(0.5)),
    ] {
        assert!((log.at(u) / v - 1.0).abs() < 1e-12, "{u}: {}", log.at(u));
        assert!(
            (log.coordinate(v) - u).abs() < 1e-12,
            "{v}: {}",
            log.coordinate(v)
        );
    }
    // Outside the range: clamped to its ends.
    assert_eq!(log.at(-0.5), 10.0);
    assert!((log.at(1.5) / 1000.0 - 1.0).abs() < 1e-12);
    assert_eq!(log.coordinate(1.0), 0.0);
    assert_eq!(log.coordinate(1e6), 1.0);
    let lin = Variable {
        field: Field::Param(ParamName::BP),
        from: 0.0,
        to: 20.0,
    };
    for (u, v) in [(0.0, 0.0), (0.25, 5.0), (1.0, 20.0)] {
        assert_eq!(lin.at(u), v);
        assert_eq!(lin.coordinate(v), u);
    }
    assert_eq!(lin.coordinate(-3.0), 0.0);
    assert_eq!(lin.coordinate(f64::NAN), 0.0);
}

#[test]
fn a_design_s_distance_is_its_log_change_and_its_slack_the_room_inside_its_band() {
    // k_d doubled (log range) and b_p moved by a quarter of its linear range from b10b's.
    let base = b10b();
    let (kd, bp) = (base["k_d"].as_f64().unwrap(), base["b_p"].as_f64().unwrap());
    let v = design(json!({
        "variables": {"k_d": {"from": kd * 2.0, "to": kd * 4.0}, "b_p": {"from": bp + 5.0, "to": bp + 25.0}},
        "requirements": {"frequency_hz": {"max": 1000.0}},
        "starts": 1,
    }));
    let best = &v["best"];
    // The nearest allowed is the lower end of both ranges.
    let (got_kd, got_bp) = (
        best["variables"]["k_d"].as_f64().unwrap(),
        best["variables"]["b_p"].as_f64().unwrap(),
    );
    assert!((got_kd / (2.0 * kd) - 1.0).abs() < 1e-3, "{got_kd}");
    assert!((got_bp - (bp + 5.0)).abs() < 0.02, "{got_bp}");
    // Both ranges start above zero, so both are logarithmic.
    let want = ((got_kd / kd).ln().powi(2) + (got_bp / bp).ln().powi(2)).sqrt();
    assert!(
        (best["distance"].as_f64().unwrap() - want).abs() < 1e-12,
        "{best}"
    );
    let f = best["figures"]["frequency_hz"].as_f64().unwrap();
    let met = &best["requirements"]["frequency_hz"];
    assert_eq!(met["slack"].as_f64().unwrap(), 1000.0 - f);
    assert_eq!(
        (met["min"].clone(), met["max"].clone(), met["met"].clone()),
        (Value::Null, json!(1000.0), json!(true))
    );
    // Far inside its band, the requirement does not bind.
    assert_eq!(v["binding"], json!([]));
    assert_eq!(v["reason"], Value::Null);
    // A range from zero is linear: the change over its width. Half b10b's growth asks more b_p.
    let g0 = leading(&eigen(&base, TestLoad::None)).re;
    let v = design(json!({
        "variables": {"b_p": {"from": 0.0, "to": 20.0}},
        "requirements": {"growth_rate_per_s": {"max": g0 / 2.0}},
        "starts": 1,
    }));
    let got_bp = v["best"]["variables"]["b_p"].as_f64().unwrap();
    assert!(got_bp > bp, "{got_bp}");
    let d = v["best"]["distance"].as_f64().unwrap();
    assert!((d - (got_bp - bp) / 20.0).abs() < 1e-12, "{d} {got_bp}");
    assert_eq!(v["binding"], json!(["growth_rate_per_s"]));
    // A band met on both sides reports the nearer side's room.
    let v = design(json!({
        "variables": {"k_d": {}},
        "requirements": {"frequency_hz": {"min": 1.0, "max": 100.0}},
        "starts": 1,
    }));
    let f = v["best"]["figures"]["frequency_hz"].as_f64().unwrap();
    let slack = v["best"]["requirements"]["frequency_hz"]["slack"]
        .as_f64()
        .unwrap();
    assert_eq!(slack, (f - 1.0).min(100.0 - f));
    // Already feasible: the current design itself, at no distance.
    assert_eq!(v["best"]["distance"], 0.0);
    assert_eq!(v["best"]["params"], json!(base));
}

#[test]
fn the_solver_s_figures_are_those_of_the_full_analysis_and_of_the_machine_written_out() {
    use stirling_lab::analysis::design::{FIGURES, Figure, Figures};
    use stirling_lab::model::{Load, ParamName, presets};
    let all: Vec<Figure> = FIGURES.iter().map(|f| f.id).collect();
    let smd = Load::SpringMassDamper {
        mass_kg: 0.3,
        stiffness_n_per_m: 4000.0,
        damping_n_s_per_m: 3.0,
    };
    let alt = Load::Alternator {
        motor_constant_n_per_a: 2.0,
        coil_resistance_ohm: 0.5,
        inductance_h: 0.01,
        load_resistance_ohm: 4.0,
        capacitance_f: None,
    };
    let base = presets::b10b().params;
    let y = 0.004;
    // Running and stalled (340 K), bare and loaded.
    for t_h in [340.0, 600.0] {
        let p = base.with(ParamName::TH, t_h).unwrap();
        for load in [Load::None, alt, smd] {
            let lean = Figures::of(&p, &load, y, &all).unwrap();
            let full = Figures::checked(&p, &load, y).unwrap();
            assert_eq!(lean, full, "{t_h} K {load:?}");
            // Only what is asked is computed; the mass always is.
            let mass = Figures::of(&p, &load, y, &[Figure::MovingMassKg]).unwrap();
            let extra = if let Load::SpringMassDamper { mass_kg, .. } = load {
                mass_kg
            } else {
                0.0
            };
            assert_eq!(mass.moving_mass_kg, Some(p.m_d + p.m_p + extra));
            assert_eq!(
                (mass.frequency_hz, mass.onset_t_h_k, mass.gain_margin_db),
                (None, None, None)
            );
        }
    }
    // The power density against the power written out here, over the moving mass.
    let p = base;
    let f = Figures::of(&p, &alt, y, &[Figure::PowerDensityWPerKg]).unwrap();
    let power = load_power_w(&b10b(), ALTERNATOR, y);
    assert!((f.load_power_w.unwrap() / power - 1.0).abs() < 1e-9);
    let density = f.power_density_w_per_kg.unwrap();
    assert!(
        (density / (power / (p.m_d + p.m_p)) - 1.0).abs() < 1e-9,
        "{density}"
    );
    // The bare engine has no load power.
    let bare = Figures::of(&p, &Load::None, y, &all).unwrap();
    assert_eq!(
        (bare.load_power_w, bare.power_density_w_per_kg),
        (None, None)
    );
}

#[test]
fn a_log_range_from_a_zero_value_measures_its_change_linearly() {
    // b_p at 0 and a range from 1 to 10: ln(v/0) has no value, so the change over the width.
    let v = design(json!({
        "params": {"b_p": 0.0},
        "variables": {"b_p": {"from": 1.0, "to": 10.0}},
        "requirements": {"frequency_hz": {"max": 1000.0}},
        "starts": 1,
    }));
    let got = v["best"]["variables"]["b_p"].as_f64().unwrap();
    assert!((got - 1.0).abs() < 1e-3, "{got}");
    let d = v["best"]["distance"].as_f64().unwrap();
    assert!((d - got / 9.0).abs() < 1e-12, "{d} for b_p = {got}");
}

#[test]
fn where_no_onset_is_found_the_requirement_is_judged_at_the_searched_range_s_end() {
    // Piston friction of 1000 N·s/m and more stalls b10b at every T_h the onset search tries (to
    // ten times T_h, 6000 K): its onset is past that end, and the requirement misses by as much.
    let v = design(json!({
        "variables": {"b_p": {"from": 1000.0, "to": 2000.0}},
        "requirements": {"onset_t_h_k": {"max": 400.0}},
        "starts": 2,
    }));
    assert_eq!(v["feasible"], false);
    let met = &v["best"]["requirements"]["onset_t_h_k"];
    assert_eq!(met["value"], Value::Null);
    assert_eq!(met["slack"].as_f64().unwrap(), 400.0 - 6000.0);
    assert!(
        v["reason"].as_str().unwrap().contains("no value"),
        "{}",
        v["reason"]
    );
}

#[test]
fn designs_that_miss_are_ranked_by_how_far_they_miss() {
    // No onset below 250 K: every start's end misses; the best misses least.
    let v = design(json!({
        "load": ALTERNATOR.json(),
        "variables": {"k_d": {}, "a": {}, "m_d": {}},
        "requirements": {"onset_t_h_k": {"max": 250.0}},
        "starts": 8,
    }));
    let onsets: Vec<f64> = v["candidates"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["figures"]["onset_t_h_k"].as_f64().unwrap())
        .collect();
    assert!(onsets.len() >= 2, "{onsets:?}");
    assert!(onsets.windows(2).all(|w| w[0] <= w[1] + 1e-9), "{onsets:?}");
}

#[test]
fn a_saved_view_keeps_its_design_problem_and_names_what_is_wrong_in_it() {
    use stirling_lab::api::configs::check;
    let engine = |view: Value| json!({"name": "d", "preset": "b10b", "params": {}, "view": view});
    // As the page saves it: half filled in is not wrong; an old view without one opens as before.
    for view in [
        json!({"locus": "k_d"}),
        json!({"design": {}}),
        json!({"design": {"variables": {"k_d": {}}, "requirements": {}}}),
        json!({"load": {"kind": "alternator", "motor_constant_n_per_a": 2, "coil_resistance_ohm": 0.5,
                        "inductance_h": 0.01, "load_resistance_ohm": 4},
               "design": {"variables": {"k_d": {"from": 20000, "to": 60000}, "load.load_resistance_ohm": {}},
                          "requirements": {"onset_t_h_k": {"max": 330}, "load_power_w": {"min": 0.05}},
                          "objective": {"maximize": "power_density_w_per_kg"}, "seed": 3, "starts": 8}}),
    ] {
        let c = check(engine(view.clone())).unwrap_or_else(|e| panic!("{view}: {e:?}"));
        assert_eq!(c.view, Some(view), "the view is kept as sent");
    }
    let refused = |view: Value| -> Vec<(String, String)> {
        match check(engine(view)) {
            Err(stirling_lab::api::ApiError::Invalid(p)) => {
                p.into_iter().map(|p| (p.field, p.reason)).collect()
            }
            other => panic!("not refused: {other:?}"),
        }
    };
    let named = |view: Value, field: &str, words: &str| {
        let got = refused(view.clone());
        assert!(
            got.iter().any(|(f, r)| f == field && r.contains(words)),
            "{view}: {got:?}"
        );
    };
    named(
        json!({"design": {"requirements": {"frequency_hz": {"min": 14, "max": 13}}}}),
        "view.design.requirements.frequency_hz",
        "min must not be above max",
    );
    named(
        json!({"design": {"requirements": {"load_power_w": {"min": 0.05}}}}),
        "view.design.requirements.load_power_w",
        "drives nothing",
    );
    named(
        json!({"design": {"variables": {"load.load_resistance_ohm": {}}}}),
        "view.design.variables.load.load_resistance_ohm",
        "has no field",
    );
    named(
        json!({"design": {"variables": {"k_d": {"from": -1, "to": 5}}}}),
        "view.design.variables.k_d.from",
        "",
    );
    named(
        json!({"design": {"starts": 0}}),
        "view.design.starts",
        "1 to 64",
    );
    named(
        json!({"design": {"objective": {"minimize": "onset_t_h_k"},
                            "pareto": {"x": {"minimize": "onset_t_h_k"}, "y": {"maximize": "frequency_hz"}}}}),
        "view.design.pareto",
        "not both",
    );
    // An unknown key or figure is refused by the view's own reading, as every view field is.
    assert!(check(engine(json!({"design": {"wishes": 1}}))).is_err());
    assert!(
        check(engine(
            json!({"design": {"requirements": {"speed": {"min": 1}}}})
        ))
        .is_err()
    );
}

#[test]
fn a_long_search_tells_the_host_how_far_it_is() {
    let body = json!({"preset": "b10b", "variables": {"k_d": {}, "m_d": {}},
                      "requirements": {"frequency_hz": {"min": 13.0, "max": 14.0}}, "starts": 5});
    let (_, got) = with_progress("design", body);
    // One report a start's run, counted up to the five starts, and the end said.
    assert_eq!(got, vec![(1, 5), (2, 5), (3, 5), (4, 5), (5, 5), (5, 5)]);
    // A front counts its levels' runs too: 5 starts, 2 × 5 for its two ends, and its 3 inner
    // levels from the last level's design and one seeded start each.
    let front = json!({"preset": "b10b", "variables": {"k_d": {}, "m_d": {}},
                       "requirements": {"frequency_hz": {"min": 13.0, "max": 14.0}}, "starts": 5,
                       "pareto": {"x": {"minimize": "onset_t_h_k"}, "y": {"maximize": "frequency_hz"}, "points": 5}});
    let (_, got) = with_progress("design", front);
    counted_one_by_one(&got, 5 + 2 * 5 + 3 * (1 + 1));
}

#[test]
fn a_design_pinned_as_a_keeps_its_load_in_the_view() {
    use stirling_lab::api::configs::check;
    let alternator = json!({"kind": "alternator", "motor_constant_n_per_a": 2, "coil_resistance_ohm": 0.5,
                            "inductance_h": 0.01, "load_resistance_ohm": 4});
    let view = json!({"compare": {"preset": "b10b", "params": {"k_d": 400}, "load": alternator}});
    let c = check(json!({"name": "d", "params": {}, "view": view.clone()})).unwrap();
    assert_eq!(c.view, Some(view));
    // A's load is checked as any load is, named under view.compare.
    let bad = json!({"compare": {"params": {}, "load": {"kind": "alternator", "motor_constant_n_per_a": -2,
                     "coil_resistance_ohm": 0.5, "inductance_h": 0.01, "load_resistance_ohm": 4}}});
    match check(json!({"name": "d", "params": {}, "view": bad})) {
        Err(stirling_lab::api::ApiError::Invalid(p)) => assert!(
            p.iter().any(|p| p.field.starts_with("view.compare.")
                && p.field.ends_with("motor_constant_n_per_a")),
            "{p:?}"
        ),
        other => panic!("not refused: {other:?}"),
    }
}

#[test]
fn an_infeasible_problem_counts_its_diagnosis_in_its_progress_and_its_evaluations() {
    // Two requirements that conflict (13–14 Hz and 50 mW at 4 mm), each met alone: the search
    // from four starts, then each alone and the pair again from the same four starts.
    let problem = |requirements: Value| {
        let mut b = the_issue_s_problem(requirements);
        b["starts"] = json!(4);
        b
    };
    let both = json!({"frequency_hz": {"min": 13.0, "max": 14.0}, "load_power_w": {"min": 0.05}});
    let (v, got) = with_progress("design", problem(both.clone()));
    assert_eq!(v["feasible"], false);
    assert_eq!(v["conflicts"], json!([["frequency_hz", "load_power_w"]]));
    // 4 runs counted of 4, then the diagnosis's 3 × 4 more: 16 in all, each run once, the end said.
    let mut want: Vec<(usize, usize)> = (1..=4).map(|d| (d, 4)).collect();
    want.extend((5..=16).map(|d| (d, 16)));
    want.push((16, 16));
    assert_eq!(got, want);
    // Its evaluations: the search, each requirement's alone (the same problem and starts as
    // asking for it alone) and the pair's (the same search as the first, again): twice the
    // search's and the two alone.
    let alone = |r: Value| design(problem(r))["evaluations"].as_u64().unwrap();
    let f = alone(json!({"frequency_hz": {"min": 13.0, "max": 14.0}}));
    let p = alone(json!({"load_power_w": {"min": 0.05}}));
    let total = v["evaluations"].as_u64().unwrap();
    assert!(
        f > 0 && p > 0 && total > f + p,
        "{total} after {f} and {p} alone"
    );
    assert_eq!(
        (total - f - p) % 2,
        0,
        "{total} = 2 × the search + {f} + {p}"
    );
}

#[test]
fn eight_variables_are_taken_and_a_refused_band_or_bound_is_shown_as_sent() {
    // The most variables a problem may have, each over its shown range, one start.
    let eight: serde_json::Map<String, Value> =
        ["a", "a_r", "b", "b_d", "b_p", "k_d", "k_p", "m_d"]
            .iter()
            .map(|n| (n.to_string(), json!({})))
            .collect();
    let v = design(
        json!({"variables": eight, "requirements": {"frequency_hz": {"min": 10.0}}, "starts": 1}),
    );
    assert_eq!(v["best"]["variables"].as_object().unwrap().len(), 8);
    // What was refused, as it was sent: a band's ends, a variable's bounds.
    let (status, v) = call(
        "design",
        json!({"variables": {"k_d": {"from": 500.0, "to": 100.0}},
               "requirements": {"frequency_hz": {"min": 14, "max": 13}}}),
    );
    assert_eq!(status, 422);
    let shown = |field: &str| {
        v["fields"]
            .as_array()
            .unwrap()
            .iter()
            .find(|f| f["field"] == field)
            .unwrap_or_else(|| panic!("{field} in {v}"))["value"]
            .clone()
    };
    assert_eq!(
        shown("requirements.frequency_hz"),
        json!({"min": 14.0, "max": 13.0})
    );
    assert_eq!(shown("variables.k_d"), json!({"from": 500.0, "to": 100.0}));
    // A band may be a point (min = max); a variable's range may not.
    let (status, _) = call(
        "design",
        json!({"variables": {"k_d": {}}, "requirements": {"frequency_hz": {"min": 13, "max": 13}}, "starts": 1}),
    );
    assert_eq!(status, 200);
    let (status, v) = call(
        "design",
        json!({"variables": {"k_d": {"from": 500.0, "to": 500.0}}, "requirements": {"frequency_hz": {"min": 13}}}),
    );
    assert_eq!(status, 422);
    assert!(v.to_string().contains("from must be below to"), "{v}");
}

#[test]
fn a_seed_past_the_documents_int64_is_refused_naming_it() {
    // 2^63: a u64, past the int64 every integer of the OpenAPI document is.
    let big = json!(9223372036854775808_u64);
    for (op, body, field) in [
        (
            "design",
            json!({"variables": {"k_d": {}}, "requirements": {"frequency_hz": {"min": 10.0}}, "seed": big}),
            "seed",
        ),
        (
            "monte-carlo",
            json!({"tolerances": {"k_d": 0.05}, "samples": 10, "seed": big}),
            "seed",
        ),
        (
            "configs/check",
            json!({"name": "d", "params": {}, "view": {"design": {"seed": big}}}),
            "view.design.seed",
        ),
    ] {
        let (status, v) = call(op, body);
        assert_eq!(status, 422, "{op}: {v}");
        assert!(
            v["fields"]
                .as_array()
                .unwrap()
                .iter()
                .any(|f| f["field"] == field
                    && f["reason"]
                        .as_str()
                        .unwrap()
                        .contains("9223372036854775807")),
            "{op}: {v}"
        );
    }
    // The largest is taken.
    let (status, _) = call(
        "design",
        json!({"variables": {"k_d": {}}, "requirements": {"frequency_hz": {"min": 10.0}}, "seed": 9223372036854775807_u64, "starts": 1}),
    );
    assert_eq!(status, 200);
}

/// The answer to `op` with `body` and the progress it reported, (runs done, runs in all).
fn with_progress(op: &str, body: Value) -> (Value, Vec<(usize, usize)>) {
    use stirling_lab::api::{Context, Stop, call_named};
    thread_local! {
        static HEARD: std::cell::RefCell<Vec<(usize, usize)>> = const { std::cell::RefCell::new(Vec::new()) };
    }
    fn heard_here(done: usize, total: usize) {
        HEARD.with(|h| h.borrow_mut().push((done, total)));
    }
    HEARD.with(|h| h.borrow_mut().clear());
    let stop = Stop::never().with_progress(heard_here);
    let reply = call_named(op, body.to_string().as_bytes(), &Context::default(), &stop);
    assert_eq!(reply.status, 200);
    let v: Value = serde_json::from_slice(&reply.body).unwrap();
    (v, HEARD.with(|h| h.take()))
}

/// Progress that counts `runs` one by one to the total it ends on, then says the end: the total
/// is the number of runs made, no more and no fewer.
fn counted_one_by_one(reports: &[(usize, usize)], runs: usize) {
    let (&end, ones) = reports.split_last().unwrap();
    assert_eq!(end, (runs, runs), "{reports:?}");
    assert_eq!(ones.len(), runs, "{reports:?}");
    for (i, &(done, _)) in ones.iter().enumerate() {
        assert_eq!(done, i + 1, "{reports:?}");
    }
}

/// A front of `points` designs whose figure `y` is held, level by level, at the `points − 2`
/// even steps between its ends (the ε-constraint method): each inner design at its level, within
/// `within` on its inside. The ends are the front's first and last designs.
fn levels_are_met(v: &Value, y: &str, points: usize, within: f64) {
    let front = v["front"].as_array().unwrap();
    assert_eq!(front.len(), points, "{front:?}");
    let ys: Vec<f64> = front
        .iter()
        .map(|d| d["figures"][y].as_f64().unwrap())
        .collect();
    let (from, to) = (ys[0], ys[points - 1]);
    for (k, &got) in ys.iter().enumerate().take(points - 1).skip(1) {
        let level = from + (to - from) * k as f64 / (points - 1) as f64;
        // Inside the level: below it where y is minimised (to < from), above where maximised.
        let inside = (level - got) * (from - to).signum();
        assert!(
            (-1e-9..=within).contains(&inside),
            "level {k}: {got} against {level} ({ys:?})"
        );
    }
}
