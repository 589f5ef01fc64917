//! The JSON API against a real server on a loopback port.

mod common;

use common::{Server, fields};
use serde_json::{Value, json};

#[test]
fn health_says_ok_with_the_version() {
    let s = Server::start();
    let (status, v) = s.get_json("/api/health");
    assert_eq!(status, 200);
    assert_eq!(v["status"], "ok");
    assert_eq!(v["version"], env!("CARGO_PKG_VERSION"));
}

#[test]
fn presets_list_the_reconstructed_b10b_and_the_teaching_variants() {
    let s = Server::start();
    let (status, v) = s.get_json("/api/presets");
    assert_eq!(status, 200);
    let ids: Vec<&str> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["id"].as_str().unwrap())
        .collect();
    assert_eq!(ids, ["b10b", "b10b-cold", "b10b-friction"]);
    assert_eq!(v[0]["provenance"], "reconstructed");
    assert_eq!(v[0]["params"]["t_h"], 600.0);
    for key in ["name", "description", "params"] {
        assert!(v[1].get(key).is_some(), "{key}");
    }
}

#[test]
fn the_papers_figures_come_through_the_api() {
    let s = Server::start();
    let (status, v) = s.get_json("/api/analysis");
    assert_eq!(status, 200);
    assert_eq!(v["running"], true);
    assert_eq!(v["rhp_poles"], 2);
    assert!((v["frequency_hz"].as_f64().unwrap() - 12.870).abs() < 0.001);
    assert!((v["onset_t_h_k"].as_f64().unwrap() - 360.0).abs() < 0.01);
    assert!((v["margins"]["gain_margin_db"].as_f64().unwrap() + 15.88).abs() < 0.005);
    assert!((v["margins"]["phase_margin_deg"].as_f64().unwrap() + 17.0).abs() < 0.01);
    // Published figures above; below, regression pins of what this parameter set gives (9.15 dB,
    // 6.704 N·s/m), checked against Routh counts written in core/tests/paper.rs.
    let iv = &v["margins"]["running_gain_interval_db"];
    assert!((iv["upper_db"].as_f64().unwrap() - 9.15).abs() < 0.005);
    assert_eq!(v["nyquist"]["encirclements_cw"], 2);
    assert_eq!(v["nyquist"]["open_loop_rhp_poles"], 0);
    assert!((v["critical"]["b_p"].as_f64().unwrap() - 6.704).abs() < 0.001);
    assert_eq!(v["preset"]["measured_frequency_hz"], 12.82);
    // The plot data is all there.
    assert_eq!(v["bode"]["w_rad_s"].as_array().unwrap().len(), 1000);
    let n = &v["nyquist"];
    assert_eq!(
        n["re"].as_array().unwrap().len(),
        n["im"].as_array().unwrap().len()
    );
    assert_eq!(v["locus"]["param"], "t_h");
    assert_eq!(v["locus"]["branches"].as_array().unwrap().len(), 4);
    assert_eq!(v["locus"]["operating"]["value"], 600.0);
    assert_eq!(v["locus"]["crossings"].as_array().unwrap().len(), 1);
}

#[test]
fn get_and_post_give_the_same_analysis() {
    let s = Server::start();
    let (s1, get) = s.get_json(
        "/api/analysis?preset=b10b&t_h=650&b_p=0.2&locus_param=b_p&locus_from=0&locus_to=20&locus_points=300",
    );
    let (s2, post) = s.post_json(
        "/api/analysis",
        &json!({"preset": "b10b", "params": {"t_h": 650, "b_p": 0.2},
                "locus": {"param": "b_p", "from": 0, "to": 20, "points": 300}}),
    );
    assert_eq!((s1, s2), (200, 200));
    assert_eq!(get, post);
    assert_eq!(get["params"]["t_h"], 650.0);
    assert_eq!(get["locus"]["param"], "b_p");
}

#[test]
fn the_cold_preset_is_stalled() {
    let s = Server::start();
    let (status, v) = s.get_json("/api/analysis?preset=b10b-cold");
    assert_eq!(status, 200);
    assert_eq!(v["running"], false);
    assert_eq!(v["margins"]["running_gain_interval_db"], Value::Null);
}

#[test]
fn the_locus_endpoint_sweeps_any_parameter() {
    let s = Server::start();
    let (status, v) = s.get_json("/api/locus?param=k_d&from=100&to=2000&points=200&t_h=650");
    assert_eq!(status, 200, "{v}");
    assert_eq!(v["param"], "k_d");
    assert!(v["values"].as_array().unwrap().len() >= 200);
    assert_eq!(v["operating"]["value"], 618.723);
    let (status, v) = s.get_json("/api/locus?param=b_p&from=0&to=20&points=400");
    assert_eq!(status, 200);
    let c = &v["crossings"][0];
    assert!((c["value"].as_f64().unwrap() - 6.704).abs() < 0.001);
}

#[test]
fn malformed_json_is_400() {
    let s = Server::start();
    for body in ["{bad", "[1,2]", "", "\"text\""] {
        let (status, v) = s.post_raw("/api/analysis", body);
        assert_eq!(status, 400, "{body}");
        assert!(v["error"].as_str().unwrap().len() > 5);
        assert_eq!(v["fields"], json!([]));
    }
}

#[test]
fn every_bad_field_is_named_with_422() {
    let s = Server::start();
    let (status, v) = s.post_json(
        "/api/analysis",
        &json!({"params": {"t_h": "hot", "zz": 1, "m_d": -1, "a_r": 0.5}, "extra": true,
                "locus": {"points": 1, "spacing": "cubic", "what": 2}}),
    );
    assert_eq!(status, 422);
    let mut f = fields(&v);
    f.sort();
    assert_eq!(
        f,
        [
            "a_r",
            "extra",
            "locus.points",
            "locus.spacing",
            "locus.what",
            "m_d",
            "t_h",
            "zz"
        ]
    );
    for e in v["fields"].as_array().unwrap() {
        assert!(!e["reason"].as_str().unwrap().is_empty());
        assert!(e.get("value").is_some());
    }
}

#[test]
fn bad_query_values_are_named_with_422() {
    let s = Server::start();
    for (query, field) in [
        ("t_h=abc", "t_h"),
        ("t_h=NaN", "t_h"),
        ("b=-1", "b"),
        ("nope=1", "nope"),
        ("preset=xyz", "preset"),
        ("locus_param=zz", "locus_param"),
        ("locus_from=5&locus_to=5", "locus_to"),
        ("locus_param=m_d&locus_from=-1&locus_to=1", "locus_from"),
        ("locus_points=100000", "locus_points"),
        ("t_h=1&t_h=2", "t_h"),
    ] {
        let (status, v) = s.get_json(&format!("/api/analysis?{query}"));
        assert_eq!(status, 422, "{query}: {v}");
        assert!(fields(&v).contains(&field.to_string()), "{query}: {v}");
    }
    // A GET names each bad field by the query key the client sent.
    let (status, v) = s.get_json("/api/locus?param=b_p&from=x");
    assert_eq!(status, 422);
    assert_eq!(fields(&v), ["from"]);
}

#[test]
fn ill_conditioned_input_is_a_clear_422_not_a_500() {
    let s = Server::start();
    let (status, v) = s.get_json("/api/analysis?k_d=1e300");
    assert_eq!(status, 422);
    assert!(v["error"].as_str().unwrap().contains("ill-conditioned"));
}

#[test]
fn unknown_api_routes_are_json_404_and_pages_html_404() {
    let s = Server::start();
    let (status, v) = s.get_json("/api/nothing/here");
    assert_eq!(status, 404);
    assert!(v["error"].as_str().unwrap().contains("/api/nothing/here"));
    let (status, body, headers) = s.get("/no-such-page");
    assert_eq!(status, 404);
    assert!(
        headers["content-type"]
            .to_str()
            .unwrap()
            .starts_with("text/html")
    );
    assert!(body.contains("Not found"));
}

#[test]
fn the_page_and_its_static_files_are_served_with_security_headers() {
    let s = Server::start();
    let (status, body, h) = s.get("/");
    assert_eq!(status, 200);
    assert!(body.contains("<script type=\"module\" src=\"/static/app.js\"></script>"));
    assert!(!body.contains("<script>"), "no inline scripts");
    let csp = h["content-security-policy"].to_str().unwrap();
    assert!(csp.contains("script-src 'self'") && csp.contains("frame-ancestors 'none'"));
    assert_eq!(h["x-content-type-options"], "nosniff");
    assert_eq!(h["referrer-policy"], "no-referrer");
    for path in [
        "/static/app.js",
        "/static/style.css",
        "/static/vendor/uplot/uPlot.esm.js",
        "/static/vendor/uplot/LICENSE",
    ] {
        let (status, _, _) = s.get(path);
        assert_eq!(status, 200, "{path}");
    }
}

#[test]
fn large_responses_are_compressed_and_small_ones_are_not() {
    let s = Server::start();
    let get = |path: &str| {
        s.agent()
            .get(&format!("{}{path}", s.url))
            .header("accept-encoding", "gzip")
            .call()
            .unwrap()
    };
    let big = get("/api/analysis");
    assert_eq!(big.headers()["content-encoding"], "gzip");
    let small = get("/api/health");
    assert!(small.headers().get("content-encoding").is_none());
}

#[test]
fn bodies_over_64_kib_are_refused() {
    let s = Server::start();
    let pad = "x".repeat(70 * 1024);
    let res = s
        .agent()
        .post(&format!("{}/api/analysis", s.url))
        .header("content-type", "application/json")
        .send(format!("{{\"preset\":\"b10b\",\"pad\":\"{pad}\"}}"))
        .unwrap();
    assert_eq!(res.status().as_u16(), 413);
}

#[test]
fn openapi_describes_every_endpoint() {
    let s = Server::start();
    let (status, v) = s.get_json("/api/openapi.json");
    assert_eq!(status, 200);
    assert!(v["openapi"].as_str().unwrap().starts_with("3.1"));
    for path in [
        "/api/health",
        "/api/presets",
        "/api/analysis",
        "/api/locus",
        "/api/openapi.json",
    ] {
        assert!(v["paths"].get(path).is_some(), "{path}");
    }
    assert!(v["paths"]["/api/analysis"].get("post").is_some());
    assert!(v["components"]["schemas"].get("AnalysisResponse").is_some());
    // The 405 any path gives for a method it does not take: the error shape and Allow.
    let r = &v["components"]["responses"]["MethodNotAllowed"];
    assert!(r["headers"].get("Allow").is_some(), "{r}");
    assert_eq!(
        r["content"]["application/json"]["schema"]["$ref"],
        "#/components/schemas/ErrorBody"
    );
    assert!(v["info"]["description"].as_str().unwrap().contains("405"));
}

#[test]
fn the_healthcheck_command_answers_for_a_running_server_and_not_for_a_missing_one() {
    let s = Server::start();
    let addr = s.url.trim_start_matches("http://");
    let check = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_stirling-lab"))
            .arg("healthcheck")
            .args(args)
            .output()
            .unwrap()
    };
    // Readiness by default (the store takes a write), liveness with --live.
    assert!(check(&["--addr", addr]).status.success());
    assert!(check(&["--addr", addr, "--live"]).status.success());
    let none = check(&["--addr", "127.0.0.1:9"]);
    assert!(!none.status.success());
    let said = String::from_utf8_lossy(&none.stderr);
    assert!(said.starts_with("unhealthy: "), "{said}");
}

#[test]
fn liveness_and_readiness_are_two_answers() {
    let s = Server::start();
    let (status, v) = s.get_json("/api/ready");
    assert_eq!(status, 200);
    assert_eq!(v, json!({"status": "ready", "store": "sqlite"}));
    assert_eq!(s.get_json("/api/health").1["status"], "ok");
}

#[test]
fn the_design_map_shows_where_the_engine_runs() {
    let s = Server::start();
    let (status, v) = s.get_json("/api/design-map?x_points=40&y_points=30");
    assert_eq!(status, 200, "{v}");
    assert_eq!(v["x_param"], "t_h");
    assert_eq!(v["y_param"], "b_p");
    assert_eq!(v["growth_rate_per_s"].as_array().unwrap().len(), 1200);
    let f = v["running_fraction"].as_f64().unwrap();
    assert!(f > 0.05 && f < 0.95, "{f}");
    let (status, v) = s.get_json("/api/design-map?x_param=k_d&x_from=100&x_to=2000&y_param=b&y_from=0&y_to=300&x_points=20&y_points=20&t_h=700");
    assert_eq!(status, 200, "{v}");
    let (status, v) =
        s.get_json("/api/design-map?x_points=1000&y_param=t_h&x_spacing=cubic&y_from=abc");
    assert_eq!(status, 422);
    let mut f = fields(&v);
    f.sort();
    assert_eq!(f, ["x_points", "x_spacing", "y_from"]);
}

/// A raw HTTP exchange on a fresh connection: status, headers (lower case) and the body as JSON.
fn raw(s: &Server, request: &[u8]) -> (u16, String, serde_json::Value) {
    use std::io::{Read, Write};
    let mut c = std::net::TcpStream::connect(s.url.trim_start_matches("http://")).unwrap();
    c.set_read_timeout(Some(std::time::Duration::from_secs(10)))
        .unwrap();
    c.write_all(request).unwrap();
    let mut out = Vec::new();
    let _ = c.read_to_end(&mut out);
    let text = String::from_utf8_lossy(&out).to_string();
    let (head, body) = text.split_once("\r\n\r\n").expect("a whole answer");
    let status = head[9..12].parse().unwrap();
    let body = serde_json::from_str(body).unwrap_or_else(|_| panic!("not JSON: {text:.300}"));
    (status, head.to_ascii_lowercase(), body)
}

#[test]
fn every_error_the_server_sends_has_the_json_error_shape() {
    let s = Server::start();
    let long = format!(
        "GET /api/analysis?t_h={} HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n",
        "1".repeat(100_000)
    );
    let big = format!("{{\"preset\":\"{}\"}}", "x".repeat(70_000));
    let too_big = format!(
        "POST /api/analysis HTTP/1.1\r\nHost: x\r\nConnection: close\r\nContent-Type: application/json\r\nContent-Length: {}\r\n\r\n{big}",
        big.len()
    );
    let cases: [(&str, Vec<u8>, u16); 5] = [
        ("an address over 64 KiB", long.into_bytes(), 414),
        ("a body over 64 KiB", too_big.into_bytes(), 413),
        (
            "a method the route does not take",
            b"PUT /api/analysis HTTP/1.1\r\nHost: x\r\nConnection: close\r\nContent-Type: application/json\r\nContent-Length: 2\r\n\r\n{}".to_vec(),
            405,
        ),
        (
            "an id that is not UTF-8",
            b"GET /api/configs/%FF HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n".to_vec(),
            400,
        ),
        (
            "a request that is not HTTP",
            b"NOT A REQUEST\r\n\r\n".to_vec(),
            400,
        ),
    ];
    for (what, request, want) in cases {
        let (status, head, body) = raw(&s, &request);
        assert_eq!(status, want, "{what}: {body}");
        assert!(
            head.contains("content-type: application/json"),
            "{what}: {head}"
        );
        assert!(
            body["error"].as_str().is_some_and(|e| e.len() > 10),
            "{what}: {body}"
        );
        assert_eq!(body["fields"], json!([]), "{what}");
        if want == 405 {
            assert!(head.contains("\r\nallow: "), "{what}: {head}");
        }
    }
}

#[test]
fn http_1_1_without_a_host_is_refused() {
    let s = Server::start();
    let (status, _, body) = raw(&s, b"GET /api/health HTTP/1.1\r\nConnection: close\r\n\r\n");
    assert_eq!(status, 400);
    assert!(body["error"].as_str().unwrap().contains("Host"));
    // HTTP/1.0 has no Host to require.
    let (status, _, _) = raw(&s, b"GET /api/health HTTP/1.0\r\n\r\n");
    assert_eq!(status, 200);
}

#[test]
fn json_endpoints_refuse_other_content_types_so_no_cross_site_form_can_save() {
    let s = Server::start();
    let body = r#"{"name": "from a form on another site", "params": {}}"#;
    for kind in [
        "text/plain",
        "application/x-www-form-urlencoded",
        "multipart/form-data; boundary=x",
    ] {
        for path in ["/api/configs", "/api/analysis", "/api/simulate"] {
            let mut res = s
                .agent()
                .post(&format!("{}{path}", s.url))
                .header("content-type", kind)
                .header("origin", "https://elsewhere.example")
                .send(body)
                .unwrap();
            assert_eq!(res.status().as_u16(), 415, "{path} as {kind}");
            let v: Value = serde_json::from_str(&res.body_mut().read_to_string().unwrap()).unwrap();
            assert!(
                v["error"].as_str().unwrap().contains("application/json"),
                "{v}"
            );
        }
    }
    // With a charset it is still JSON.
    let mut res = s
        .agent()
        .post(&format!("{}/api/configs", s.url))
        .header("content-type", "application/json; charset=utf-8")
        .send(body)
        .unwrap();
    assert_eq!(res.status().as_u16(), 201);
    let _ = res.body_mut().read_to_string();
}

/// The reason a refused field was given, by its name.
fn reason<'a>(v: &'a Value, field: &str) -> &'a str {
    v["fields"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["field"] == field)
        .and_then(|f| f["reason"].as_str())
        .unwrap_or_else(|| panic!("{field} not named in {v}"))
}

#[test]
fn the_hot_side_must_be_hotter_than_the_cold_side_wherever_parameters_enter() {
    let s = Server::start();
    let hotter = "the hot side must be hotter than the cold side T_k = 288.15 K";
    for t_h in ["250", "1", "288.15"] {
        let (status, v) = s.get_json(&format!("/api/analysis?t_h={t_h}"));
        assert_eq!((status, fields(&v)), (422, vec!["t_h".to_string()]), "{v}");
        assert_eq!(reason(&v, "t_h"), hotter);
    }
    // A cold side set above the preset's hot side is named as the field that was set.
    let (status, v) = s.get_json("/api/analysis?t_k=700");
    assert_eq!((status, fields(&v)), (422, vec!["t_k".to_string()]), "{v}");
    assert_eq!(
        reason(&v, "t_k"),
        "the cold side must be colder than the hot side T_h = 600 K"
    );
    let (status, v) = s.get_json("/api/analysis?t_k=700&t_h=650");
    assert_eq!((status, fields(&v)), (422, vec!["t_h".to_string()]));
    // Every request that takes an engine refuses it the same way, saved views and live states too.
    let cold = json!({"params": {"t_h": 250}});
    let sampled = json!({"params": {"t_h": 250}, "tolerances": {"k_d": 0.05}});
    let designed = json!({"params": {"t_h": 250}, "variables": {"k_d": {}},
                          "requirements": {"frequency_hz": {"min": 10}}});
    for (path, body) in [
        ("/api/analysis", &cold),
        ("/api/locus", &cold),
        ("/api/design-map", &cold),
        ("/api/simulate", &cold),
        ("/api/harmonic-balance", &cold),
        ("/api/sensitivity", &cold),
        ("/api/monte-carlo", &sampled),
        ("/api/design", &designed),
        ("/api/load-sweep", &cold),
        ("/api/live", &cold),
    ] {
        let (status, v) = s.post_json(path, body);
        assert_eq!(status, 422, "{path}: {v}");
        assert_eq!(reason(&v, "t_h"), hotter, "{path}");
    }
    let (status, v) = s.post_json(
        "/api/configs",
        &json!({"name": "cold", "params": {"t_h": 250}}),
    );
    assert_eq!(status, 422, "{v}");
    assert_eq!(reason(&v, "t_h"), hotter);
    // Just above T_k is an engine (a stalled one).
    let (status, v) = s.get_json("/api/analysis?t_h=288.2");
    assert_eq!(status, 200);
    assert_eq!(v["running"], false);
}

#[test]
fn a_sweep_over_t_h_that_crosses_t_k_is_clipped_and_says_so() {
    let s = Server::start();
    let floor = 288.15 * (1.0 + 1e-9);
    let (status, v) = s.get_json("/api/locus?param=t_h&from=200&to=700&points=50");
    assert_eq!(status, 200, "{v}");
    assert_eq!(
        v["clipped"],
        json!([{"field": "locus.from", "asked": 200.0, "used": floor,
                "reason": "T_h must stay above T_k = 288.15 K"}])
    );
    let values = v["values"].as_array().unwrap();
    // (Plotted values are sent to single precision.)
    assert!((values[0].as_f64().unwrap() - floor).abs() < 1e-4 * floor);
    assert_eq!(values.last().unwrap().as_f64().unwrap(), 700.0);
    // The analysis's own locus, swept downwards, is clipped at its end.
    let (status, v) = s.get_json("/api/analysis?locus_param=t_h&locus_from=700&locus_to=100");
    assert_eq!(status, 200);
    assert_eq!(v["locus"]["clipped"][0]["field"], "locus.to");
    // A sweep of T_k past T_h is clipped below it.
    let (status, v) = s.get_json("/api/locus?param=t_k&from=100&to=900&points=20");
    assert_eq!(status, 200);
    assert_eq!(v["clipped"][0]["field"], "locus.to");
    assert_eq!(v["clipped"][0]["used"], 600.0 * (1.0 - 1e-9));
    // Inside the domain nothing is said.
    let (_, v) = s.get_json("/api/locus?param=t_h&from=300&to=700&points=20");
    assert!(v.get("clipped").is_none(), "{v}");
    // A range wholly on the wrong side is refused, both ends named.
    let (status, v) = s.get_json("/api/locus?param=t_h&from=100&to=200");
    assert_eq!(status, 422);
    let mut f = fields(&v);
    f.sort();
    assert_eq!(f, ["from", "to"]);
    // A map's axis is clipped the same way.
    let (status, v) = s.get_json(
        "/api/design-map?x_param=t_h&x_from=100&x_to=900&x_points=5&y_param=b_p&y_points=3",
    );
    assert_eq!(status, 200, "{v}");
    assert_eq!(v["clipped"][0]["field"], "x.from");
    assert_eq!(v["x"][0], floor);
}

#[test]
fn a_map_over_both_temperatures_has_no_engine_where_t_h_is_not_above_t_k() {
    let s = Server::start();
    let (status, v) = s.get_json(
        "/api/design-map?x_param=t_h&x_from=300&x_to=900&x_points=7&y_param=t_k&y_from=250&y_to=850&y_points=7",
    );
    assert_eq!(status, 200, "{v}");
    let (xs, ys) = (v["x"].as_array().unwrap(), v["y"].as_array().unwrap());
    let growth = v["growth_rate_per_s"].as_array().unwrap();
    let (mut engines, mut running) = (0, 0);
    for (j, y) in ys.iter().enumerate() {
        for (i, x) in xs.iter().enumerate() {
            let g = &growth[j * xs.len() + i];
            let engine = x.as_f64().unwrap() > y.as_f64().unwrap();
            assert_eq!(!g.is_null(), engine, "T_h {x}, T_k {y}: {g}");
            engines += usize::from(engine);
            running += usize::from(g.as_f64().is_some_and(|g| g > 0.0));
        }
    }
    let share = v["running_fraction"].as_f64().unwrap();
    assert!(
        (share - running as f64 / engines as f64).abs() < 1e-12,
        "{share}"
    );
    // No cell an engine at all: refused, not an empty map.
    let (status, v) = s.get_json(
        "/api/design-map?x_param=t_h&x_from=300&x_to=400&x_points=3&y_param=t_k&y_from=500&y_to=550&y_points=3",
    );
    assert_eq!(status, 422, "{v}");
}

#[test]
fn a_post_with_no_body_at_all_needs_no_content_type() {
    let s = Server::start();
    let url = format!("{}/api/live", s.url);
    let mut res = s.agent().post(&url).send_empty().unwrap();
    assert_eq!(res.status().as_u16(), 201);
    let v: Value = serde_json::from_str(&res.body_mut().read_to_string().unwrap()).unwrap();
    assert!(v["presenter_token"].as_str().is_some(), "{v}");
    // A body is still JSON or refused; an empty body saves nothing.
    let res = s
        .agent()
        .post(&url)
        .header("content-type", "text/plain")
        .send("{}");
    assert_eq!(res.unwrap().status().as_u16(), 415);
    let res = s
        .agent()
        .post(&format!("{}/api/configs", s.url))
        .send_empty();
    assert_eq!(res.unwrap().status().as_u16(), 400);
}

#[test]
fn the_log_written_to_a_file_is_plain_text() {
    let dir = common::TempDir::new();
    let log = dir.path().join("server.log");
    let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_stirling-lab"));
    cmd.args(["serve", "--addr", "127.0.0.1:0", "--db"])
        .arg(dir.path().join("db.sqlite"))
        .stdout(std::process::Stdio::piped())
        .stderr(std::fs::File::create(&log).unwrap())
        .env("RUST_LOG", "info")
        .env_remove("NO_COLOR");
    let mut child = cmd.spawn().unwrap();
    let mut line = String::new();
    std::io::BufRead::read_line(
        &mut std::io::BufReader::new(child.stdout.take().unwrap()),
        &mut line,
    )
    .unwrap();
    let url = line.trim().rsplit(' ').next().unwrap().to_string();
    assert!(ureq::get(&format!("{url}/api/health")).call().is_ok());
    let _ = child.kill();
    let _ = child.wait();
    let text = std::fs::read_to_string(&log).unwrap();
    assert!(text.contains("INFO"), "the log says something: {text:?}");
    assert!(!text.contains('\u{1b}'), "no colour codes: {text:?}");
}
