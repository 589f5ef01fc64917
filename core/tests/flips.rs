//! The change that starts a stalled engine (or stalls a running one), one parameter at a time, as
//! `POST /api/sensitivity` answers it (`flips`), against the state matrix written out in
//! `loaded/mod.rs` and its eigenvalues by nalgebra.

use serde_json::{Value, json};

mod loaded;
use loaded::*;

/// How far either side of a value said to be critical the running state is looked at.
const SIDE_REL: f64 = 1e-6;
/// Points sampled between a value and its flip (none may change state before it), and over a
/// range said never to change it.
const SAMPLES: usize = 400;

fn runs(p: &serde_json::Map<String, Value>, load: TestLoad) -> bool {
    leading(&eigen(p, load)).re > 0.0
}

fn sensitivity(body: Value) -> Value {
    let (status, v) = call("sensitivity", body);
    assert_eq!(status, 200, "{v}");
    v
}

/// The flips by parameter: (value, range) of each.
fn flips(v: &Value) -> Vec<(String, Option<f64>, (f64, f64))> {
    v["flips"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| {
            let r = f["range"].as_array().unwrap();
            (
                f["param"].as_str().unwrap().to_string(),
                f["value"].as_f64(),
                (r[0].as_f64().unwrap(), r[1].as_f64().unwrap()),
            )
        })
        .collect()
}

/// Checks each flip on the machine written out here: the state differs either side of the value,
/// nothing changes it between the parameter's own value and the flip, and a parameter said never
/// to change it does not over its whole range.
fn check(
    p: &serde_json::Map<String, Value>,
    load: TestLoad,
    answer: &Value,
) -> Vec<(String, Option<f64>)> {
    let now = runs(p, load);
    // Every parameter once, in the order of the core's list, each over its own range: said first,
    // before the slower looks at the state around each value.
    let names: Vec<String> = flips(answer).into_iter().map(|(n, _, _)| n).collect();
    assert_eq!(
        names,
        [
            "a", "a_r", "b", "b_d", "b_p", "k_d", "k_p", "m_d", "m_p", "p0", "t_h", "t_k", "v_h0",
            "v_k0"
        ]
    );
    for (name, value, (lo, hi)) in flips(answer) {
        let v0 = p[&name].as_f64().unwrap();
        assert!(
            lo < hi && lo <= v0 && v0 <= hi,
            "{name}: its range {lo}..{hi} holds its value {v0}"
        );
        if value.is_none() {
            let reason = answer["flips"]
                .as_array()
                .unwrap()
                .iter()
                .find(|f| f["param"] == name.as_str())
                .unwrap()["reason"]
                .as_str()
                .unwrap_or("");
            assert!(
                reason.contains(&format!("for every {name} from ")),
                "{name}: {reason}"
            );
        }
    }
    let mut out = Vec::new();
    for (name, value, (lo, hi)) in flips(answer) {
        let v0 = p[&name].as_f64().unwrap();
        let at = |v: f64| runs(&with(p.clone(), &name, v), load);
        match value {
            Some(v) => {
                assert!(v >= lo && v <= hi, "{name} = {v} outside {lo}..{hi}");
                let (below, above) = (at(v * (1.0 - SIDE_REL)), at(v * (1.0 + SIDE_REL)));
                assert_ne!(below, above, "{name}: the state changes at {v}");
                for i in 1..SAMPLES {
                    let x = v0 + (v - v0) * i as f64 / SAMPLES as f64;
                    if (x - v).abs() > 2.0 * SIDE_REL * v.abs() {
                        assert_eq!(at(x), now, "{name}: nothing flips it before {v} (at {x})");
                    }
                }
            }
            None => {
                for i in 0..=SAMPLES {
                    let x = lo + (hi - lo) * i as f64 / SAMPLES as f64;
                    // A value that is no engine (the rod as wide as the displacer) is passed over.
                    let geometric = name == "a" || name == "a_r";
                    if !geometric || valid(p, &name, x).is_ok() {
                        assert_eq!(at(x), now, "{name}: said never to flip it, but at {x}");
                    }
                }
            }
        }
        out.push((name, value));
    }
    out
}

/// Whether the engine with `name` at `x` is one the model takes (the core refuses the rest).
fn valid(p: &serde_json::Map<String, Value>, name: &str, x: f64) -> Result<(), ()> {
    let (status, _) = call("analysis", json!({"params": with(p.clone(), name, x)}));
    if status == 200 { Ok(()) } else { Err(()) }
}

#[test]
fn the_cold_b10b_starts_by_these_changes_and_never_by_the_others() {
    // The B-10B at 340 K, 20 K below its onset (issue 24's numbers, read off the root loci).
    let answer = sensitivity(json!({"preset": "b10b-cold"}));
    let p = answer["params"].as_object().unwrap().clone();
    assert_eq!(p["t_h"], json!(340.0));
    assert!(!runs(&p, TestLoad::None));
    let found = check(&p, TestLoad::None, &answer);
    let pct = |name: &str| {
        let (_, v) = found.iter().find(|(n, _)| n == name).unwrap();
        v.map(|v| 100.0 * (v / p[name].as_f64().unwrap() - 1.0))
    };
    for (name, want) in [
        ("t_k", -5.6),
        ("a", 12.5),
        ("k_d", -32.0),
        ("a_r", -35.0),
        ("m_d", 36.0),
        ("p0", 45.0),
        ("t_h", 5.9),
    ] {
        let got = pct(name).unwrap_or_else(|| panic!("{name} starts it"));
        assert!(
            (got - want).abs() < 0.5,
            "{name}: {got:.2} % against {want} %"
        );
    }
    for name in ["m_p", "b", "b_d", "b_p", "k_p", "v_h0"] {
        assert_eq!(pct(name), None, "{name} never starts it in its range");
    }
    // The reason names the range.
    let bp = &answer["flips"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["param"] == "b_p")
        .unwrap();
    assert!(
        bp["reason"]
            .as_str()
            .unwrap()
            .starts_with("the engine is stalled for every b_p from 0 to 20"),
        "{bp}"
    );
}

#[test]
fn a_running_engine_with_a_load_is_told_what_stalls_it() {
    let mut p = b10b();
    p.insert("t_h".into(), json!(650.0));
    let load = TestLoad::Damper(2.0);
    assert!(runs(&p, load));
    let answer = sensitivity(json!({"params": p, "load": load.json()}));
    let found = check(&p, load, &answer);
    // The onset is the T_h that stalls it, below 650 K; b_p stalls it above its value.
    let value = |name: &str| found.iter().find(|(n, _)| n == name).unwrap().1;
    assert!(value("t_h").unwrap() < 650.0);
    assert!(value("b_p").unwrap() > p["b_p"].as_f64().unwrap());
    assert_eq!(found.len(), 14, "every parameter");
}
