//! Saved configurations and share links against a real server, on SQLite and, when the test
//! command has started one, on PostgreSQL (`STIRLING_TEST_PG_URL`).

mod common;

use common::Server;
use serde_json::{Value, json};
use std::collections::HashSet;

/// A store to prove: a SQLite file in its own temporary folder, or a PostgreSQL URL.
enum Db {
    Sqlite(common::TempDb),
    Postgres(String),
}

impl std::fmt::Display for Db {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self)
    }
}

impl std::ops::Deref for Db {
    type Target = str;
    fn deref(&self) -> &str {
        match self {
            Db::Sqlite(db) => db,
            Db::Postgres(url) => url,
        }
    }
}

/// The stores to prove: a fresh SQLite file always, PostgreSQL when the test command gave one.
fn stores() -> Vec<Db> {
    let mut out = vec![Db::Sqlite(common::temp_db())];
    match std::env::var("STIRLING_TEST_PG_URL") {
        Ok(url) => out.push(Db::Postgres(url)),
        Err(_) if std::env::var("CI").is_ok() => {
            panic!("CI must prove PostgreSQL too: STIRLING_TEST_PG_URL is not set")
        }
        Err(_) => eprintln!("STIRLING_TEST_PG_URL not set: PostgreSQL not tested in this run"),
    }
    out
}

/// The named fields, sorted.
fn fields(v: &Value) -> Vec<String> {
    let mut f = common::fields(v);
    f.sort();
    f
}

#[test]
fn a_saved_configuration_reads_back_unchanged_and_opens_at_its_link() {
    for db in stores() {
        let s = Server::start_with(&db);
        let body = json!({"name": "B-10B, too much friction", "note": "for the lab",
                          "preset": "b10b", "params": {"b_p": 8.0, "t_h": 640},
                          "view": {"locus": "b_p", "nyquist": "full"}});
        let (status, saved) = s.post_json("/api/configs", &body);
        assert_eq!(status, 201, "{db}: {saved}");
        let id = saved["id"].as_str().unwrap();
        assert_eq!(id.len(), 12);
        assert_eq!(saved["url"], format!("/c/{id}"));
        let (status, c) = s.get_json(&format!("/api/configs/{id}"));
        assert_eq!(status, 200);
        assert_eq!(c["name"], "B-10B, too much friction");
        assert_eq!(c["note"], "for the lab");
        assert_eq!(c["preset"], "b10b");
        assert_eq!(c["params"]["b_p"], 8.0);
        assert_eq!(c["params"]["t_h"], 640.0);
        assert_eq!(
            c["params"]["m_p"], 0.465,
            "the full parameter set is stored"
        );
        assert_eq!(c["view"], json!({"locus": "b_p", "nyquist": "full"}));
        assert!(c["created_at"].as_str().unwrap().ends_with('Z'));
        let (status, page, _) = s.get(&format!("/c/{id}"));
        assert_eq!(status, 200);
        assert!(page.contains("<title>B-10B, too much friction — stirling-lab</title>"));
        assert!(page.contains("id=\"saved-config\""));
    }
}

#[test]
fn saving_again_makes_a_new_id_and_never_changes_the_first() {
    for db in stores() {
        let s = Server::start_with(&db);
        let body = json!({"name": "same", "params": {}});
        let ids: HashSet<String> = (0..20)
            .map(|_| {
                let (status, v) = s.post_json("/api/configs", &body);
                assert_eq!(status, 201);
                v["id"].as_str().unwrap().to_string()
            })
            .collect();
        assert_eq!(ids.len(), 20);
        for id in &ids {
            // URL-safe and unguessable: 12 characters of a 64-letter alphabet (72 bits).
            assert!(
                id.bytes()
                    .all(|b| b.is_ascii_alphanumeric() || b == b'-' || b == b'_')
            );
        }
    }
}

#[test]
fn unknown_ids_are_a_json_404_on_the_api_and_a_friendly_page_on_c() {
    let s = Server::start();
    for id in ["AAAAAAAAAAAA", "short", "..%2F..%2Fetc"] {
        let (status, v) = s.get_json(&format!("/api/configs/{id}"));
        assert_eq!(status, 404, "{id}");
        assert!(
            v["error"]
                .as_str()
                .unwrap()
                .contains("no saved configuration")
        );
        let (status, page, h) = s.get(&format!("/c/{id}"));
        assert_eq!(status, 404);
        assert!(h["content-type"].to_str().unwrap().starts_with("text/html"));
        assert!(page.contains("No saved configuration has this link"));
    }
}

#[test]
fn nothing_lists_saved_configurations() {
    let s = Server::start();
    s.post_json("/api/configs", &json!({"name": "secret", "params": {}}));
    for path in ["/api/configs", "/api/configs/", "/c/", "/c"] {
        let (status, body, _) = s.get(path);
        assert!(status == 404 || status == 405, "{path}: {status}");
        assert!(!body.contains("secret"));
    }
}

#[test]
fn bad_saves_name_every_field() {
    let s = Server::start();
    let (status, v) = s.post_json(
        "/api/configs",
        &json!({"name": "", "note": "x".repeat(2001), "params": {"t_h": -3, "zz": 1},
                "view": {"locus": "zz", "zoom": 2}, "extra": 1}),
    );
    assert_eq!(status, 422, "{v}");
    assert_eq!(
        fields(&v),
        [
            "extra",
            "name",
            "note",
            "t_h",
            "view.locus",
            "view.zoom",
            "zz"
        ]
    );
    let (status, v) = s.post_json(
        "/api/configs",
        &json!({"name": "x".repeat(121), "params": {}}),
    );
    assert_eq!(status, 422);
    assert_eq!(fields(&v), ["name"]);
    let (status, v) = s.post_json("/api/configs", &json!({"note": 5}));
    assert_eq!(status, 422);
    assert_eq!(fields(&v), ["name", "note", "params"]);
    let (status, _) = s.post_raw("/api/configs", "{not json");
    assert_eq!(status, 400);
    // 120 characters of a multi-byte script are fine: the limit counts characters.
    let (status, _) = s.post_json(
        "/api/configs",
        &json!({"name": "é".repeat(120), "params": {}}),
    );
    assert_eq!(status, 201);
}

#[test]
fn markup_in_a_name_is_text_on_the_page() {
    let s = Server::start();
    let (_, saved) = s.post_json(
        "/api/configs",
        &json!({"name": "<script>alert(1)</script>", "note": "<img src=x onerror=alert(2)>", "params": {}}),
    );
    let (_, page, _) = s.get(saved["url"].as_str().unwrap());
    assert!(!page.contains("<script>alert(1)</script>"));
    assert!(!page.contains("<img src=x"));
    assert!(
        page.contains("&#60;script&#62;alert(1)&#60;/script&#62;")
            || page.contains("&lt;script&gt;alert(1)&lt;/script&gt;")
    );
}

/// At least 500 concurrent saves, the server killed with SIGKILL part-way, restarted on the same
/// file: every save that was answered 201 is there, unchanged.
#[test]
fn every_acknowledged_save_survives_kill_9() {
    let db = common::temp_db();
    let mut s = Server::start_with(&db);
    // 16 clients × 50 saves = 800, killed after 300 are acknowledged.
    let (rx, workers) = common::save_load(&s, 16, 50, false, |w, i| {
        json!({"name": format!("save {w}-{i}"), "note": format!("worker {w}"),
               "params": {"b": 1.0 + (w * 50 + i) as f64}})
    });
    let mut acked = Vec::new();
    while let Ok((_, saved)) = rx.recv() {
        acked.extend(saved);
        if acked.len() == 300 {
            s.kill_hard();
        }
    }
    for w in workers {
        w.join().unwrap();
    }
    assert!(acked.len() >= 300, "only {} saves answered", acked.len());
    common::assert_all_stored(&Server::start_with(&db), &acked);
}

#[test]
fn two_instances_share_one_postgres_store() {
    let Some(url) = common::pg_url() else { return };
    let a = Server::start_with(&url);
    let b = Server::start_with(&url);
    let (status, saved) = a.post_json(
        "/api/configs",
        &json!({"name": "from A", "params": {"b": 20}}),
    );
    assert_eq!(status, 201);
    let (status, c) = b.get_json(&format!("/api/configs/{}", saved["id"].as_str().unwrap()));
    assert_eq!(status, 200);
    assert_eq!(c["name"], "from A");
    assert_eq!(c["params"]["b"], 20.0);
}

#[test]
fn every_view_of_the_page_is_saved_and_checked() {
    let s = Server::start();
    let view = json!({
        "locus": "b", "nyquist": "near", "map_x": "k_d", "map_y": "b", "map_color": "frequency",
        "sim": {"b_load": 2.5, "duration_s": 3.0, "alternator": {"motor_constant_n_per_a": 2.0, "resistance_ohm": 3.0}},
        "fit": {"unknowns": ["k_d", "k_p"], "targets": {"onset_t_h_k": 355.0}, "uncertainties": {"onset_t_h_k": 2.0}},
        "sensitivity": "critical_b_p",
        "monte_carlo": {"tolerances": {"b_p": 0.2, "k_d": 0.05}, "samples": 5000}
    });
    let (status, v) = s.post_json(
        "/api/configs",
        &json!({"name": "all views", "params": {}, "view": view}),
    );
    assert_eq!(status, 201, "{v}");
    let (_, c) = s.get_json(&format!("/api/configs/{}", v["id"].as_str().unwrap()));
    assert_eq!(c["view"], view);

    let bad = json!({"name": "x", "params": {},
        "view": {"map_x": "zz", "sim": {"b_load": "lots"}, "fit": {"unknowns": ["k_d"], "bogus": 1},
            "sensitivity": "torque", "monte_carlo": {"tolerances": {"k_d": 0.05}, "sigma": 1}}});
    let (status, v) = s.post_json("/api/configs", &bad);
    assert_eq!(status, 422, "{v}");
    assert_eq!(
        fields(&v),
        [
            "view.fit.bogus",
            "view.map_x",
            "view.monte_carlo.sigma",
            "view.sensitivity",
            "view.sim.b_load"
        ]
    );
    // The Monte Carlo form's values, checked as the endpoint checks them.
    let (status, v) = s.post_json(
        "/api/configs",
        &json!({"name": "x", "params": {}, "view": {"monte_carlo": {"tolerances": {"k_d": 1.5}, "samples": 30000}}}),
    );
    assert_eq!(status, 422, "{v}");
    assert_eq!(
        fields(&v),
        [
            "view.monte_carlo.samples",
            "view.monte_carlo.tolerances.k_d"
        ]
    );
    // Values checked against the saved engine: a stop beyond the hot space.
    let (status, v) = s.post_json(
        "/api/configs",
        &json!({"name": "x", "params": {}, "view": {"sim": {"x_stop_m": 1.0}}}),
    );
    assert_eq!(status, 422, "{v}");
    assert_eq!(fields(&v), ["view.sim.x_stop_m", "view.sim.y_stop_m"]);
}

#[test]
fn a_view_keeps_its_load_controller_and_t_h_steps_and_names_their_problems() {
    let s = Server::start();
    let view = json!({
        "load": {"kind": "alternator", "motor_constant_n_per_a": 2.0, "coil_resistance_ohm": 0.5,
            "inductance_h": 0.01, "load_resistance_ohm": 4.0, "capacitance_f": 0.02},
        "sim": {"duration_s": 20.0, "t_h_steps": [{"at_s": 8.0, "t_h": 700.0}],
            "controller": {"kind": "stroke", "y_amplitude_m": 0.003, "acts_on": "load.motor_constant_n_per_a"}}
    });
    let (status, v) = s.post_json(
        "/api/configs",
        &json!({"name": "held", "params": {}, "view": view}),
    );
    assert_eq!(status, 201, "{v}");
    let (_, c) = s.get_json(&format!("/api/configs/{}", v["id"].as_str().unwrap()));
    assert_eq!(c["view"], view);
    let bad = json!({"name": "x", "params": {}, "view": {
        "load": {"kind": "damper", "b_load": -1.0},
        "sim": {"t_h_steps": [{"at_s": 1.0, "t_h": 700.0}]}}});
    let (status, v) = s.post_json("/api/configs", &bad);
    assert_eq!(status, 422, "{v}");
    assert_eq!(fields(&v), ["view.load.b_load"]);
    let bad = json!({"name": "x", "params": {}, "view": {"load": {"kind": "pump"}}});
    let (status, v) = s.post_json("/api/configs", &bad);
    assert_eq!(status, 422, "{v}");
    assert_eq!(fields(&v), ["view.load.kind"]);
}

#[test]
fn an_exported_file_is_checked_without_being_stored() {
    let s = Server::start();
    let file = json!({"name": "exported", "note": null, "preset": "b10b", "params": {"t_h": 650.0},
                      "view": {"locus": "t_h", "sim": {"b_load": 1.0}}});
    let (status, v) = s.post_json("/api/configs/check", &file);
    assert_eq!(status, 200, "{v}");
    assert_eq!(v["params"]["t_h"], 650.0);
    assert_eq!(v["params"]["k_d"], 618.723, "filled in from the preset");
    assert_eq!(v["view"]["sim"]["b_load"], 1.0);
    let (status, v) = s.post_json(
        "/api/configs/check",
        &json!({"name": "", "params": {"m_d": -1}}),
    );
    assert_eq!(status, 422);
    assert_eq!(fields(&v), ["m_d", "name"]);
}
