//! Live sessions against a real server: every status of the API, the event stream (the latest
//! state first, coalescing, Last-Event-ID, heartbeats, the end), a follower that never reads, the
//! idle end, and two instances relaying through PostgreSQL (`STIRLING_TEST_PG_URL`).

mod common;

use common::{Server, fields};
use serde_json::{Value, json};
use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// One server-sent event (or a heartbeat comment, `event` = ":").
#[derive(Debug, Clone)]
struct Ev {
    event: String,
    id: Option<String>,
    data: String,
    retry: Option<String>,
}

/// A follower reading the event stream on its own thread; events arrive on `rx`.
struct Follower {
    rx: mpsc::Receiver<Ev>,
    status: u16,
    content_type: String,
}

impl Follower {
    fn connect(s: &Server, code: &str, last_id: Option<&str>) -> Follower {
        let agent: ureq::Agent = ureq::Agent::config_builder()
            .http_status_as_error(false)
            .build()
            .into();
        let mut req = agent.get(&format!("{}/api/live/{code}/events", s.url));
        if let Some(id) = last_id {
            req = req.header("last-event-id", id);
        }
        let res = req.call().expect("the stream opens");
        let status = res.status().as_u16();
        let content_type = res
            .headers()
            .get("content-type")
            .and_then(|v| v.to_str().ok())
            .unwrap_or("")
            .to_string();
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            let reader = BufReader::new(res.into_body().into_reader());
            let mut ev = Ev {
                event: "message".into(),
                id: None,
                data: String::new(),
                retry: None,
            };
            for line in reader.lines() {
                let Ok(line) = line else { return };
                if line.is_empty() {
                    // As EventSource does: a blank line after no data dispatches nothing.
                    if ev.data.is_empty() && ev.id.is_none() {
                        continue;
                    }
                    let done = std::mem::replace(
                        &mut ev,
                        Ev {
                            event: "message".into(),
                            id: None,
                            data: String::new(),
                            retry: None,
                        },
                    );
                    if tx.send(done).is_err() {
                        return;
                    }
                } else if let Some(comment) = line.strip_prefix(':') {
                    let beat = Ev {
                        event: ":".into(),
                        id: None,
                        data: comment.trim().into(),
                        retry: None,
                    };
                    if tx.send(beat).is_err() {
                        return;
                    }
                } else if let Some((k, v)) = line.split_once(':') {
                    let v = v.strip_prefix(' ').unwrap_or(v).to_string();
                    match k {
                        "event" => ev.event = v,
                        "id" => ev.id = Some(v),
                        "data" => ev.data.push_str(&v),
                        "retry" => ev.retry = Some(v),
                        _ => {}
                    }
                }
            }
        });
        Follower {
            rx,
            status,
            content_type,
        }
    }

    /// The next event that is not a heartbeat, within `secs`.
    fn next(&self, secs: f64) -> Option<Ev> {
        let end = Instant::now() + Duration::from_secs_f64(secs);
        loop {
            let left = end.checked_duration_since(Instant::now())?;
            match self.rx.recv_timeout(left) {
                Ok(e) if e.event == ":" => continue,
                Ok(e) => return Some(e),
                Err(_) => return None,
            }
        }
    }

    /// Every event until `secs` pass with nothing new.
    fn drain(&self, secs: f64) -> Vec<Ev> {
        let mut out = Vec::new();
        while let Some(e) = self.next(secs) {
            out.push(e);
        }
        out
    }
}

fn state(e: &Ev) -> Value {
    assert_eq!(e.event, "state", "{e:?}");
    serde_json::from_str(&e.data).expect("a state is JSON")
}

/// A request with an optional presenter token; the status and the JSON body (null when empty).
fn send(
    s: &Server,
    method: &str,
    path: &str,
    token: Option<&str>,
    body: Option<&str>,
) -> (u16, Value, ureq::http::HeaderMap) {
    let url = format!("{}{path}", s.url);
    let mut req = ureq::http::Request::builder().method(method).uri(&url);
    if let Some(t) = token {
        req = req.header("authorization", format!("Bearer {t}"));
    }
    if body.is_some() {
        req = req.header("content-type", "application/json");
    }
    let req = req.body(body.unwrap_or("").to_string()).expect("a request");
    let mut res = s.agent().run(req).expect("the request completes");
    let status = res.status().as_u16();
    let headers = res.headers().clone();
    let text = res.body_mut().read_to_string().unwrap_or_default();
    let value = if text.is_empty() {
        Value::Null
    } else {
        serde_json::from_str(&text).expect("a JSON body")
    };
    (status, value, headers)
}

/// A new session: (code as shown, the canonical code of its URL, token).
fn start(s: &Server, body: &str) -> (String, String, String) {
    let (status, v, headers) = send(s, "POST", "/api/live", None, Some(body));
    assert_eq!(status, 201, "{v}");
    let url = v["url"].as_str().unwrap().to_string();
    assert_eq!(headers.get("location").unwrap().to_str().unwrap(), url);
    let canonical = url.strip_prefix("/live/").unwrap().to_string();
    (
        v["code"].as_str().unwrap().into(),
        canonical,
        v["presenter_token"].as_str().unwrap().into(),
    )
}

fn publish(s: &Server, code: &str, token: &str, params: Value) -> u16 {
    send(
        s,
        "PUT",
        &format!("/api/live/{code}"),
        Some(token),
        Some(&json!({"params": params}).to_string()),
    )
    .0
}

#[test]
fn a_session_starts_publishes_to_its_followers_and_ends() {
    let s = Server::start();
    let (code, canonical, token) = start(
        &s,
        r#"{"preset": "b10b", "params": {"t_h": 500}, "view": {"locus": "b_p"}}"#,
    );
    // Ten characters that cannot be misread, shown in two groups; the URL has the canonical form.
    assert_eq!(code.len(), 11, "{code}");
    assert_eq!(&code[5..6], "-");
    assert!(
        code.replace('-', "")
            .bytes()
            .all(|b| b"23456789ABCDEFGHJKMNPQRSTVWXYZ".contains(&b)),
        "{code}"
    );
    assert_eq!(canonical, code.replace('-', ""));
    assert!(token.len() >= 43);

    // The follower gets the current state first, with the reconnection delay.
    let f = Follower::connect(&s, &code.to_lowercase(), None);
    assert_eq!(f.status, 200);
    assert!(
        f.content_type.starts_with("text/event-stream"),
        "{}",
        f.content_type
    );
    let first = f.next(5.0).expect("the current state");
    assert_eq!(first.id.as_deref(), Some("0"));
    assert_eq!(first.retry.as_deref(), Some("1000"));
    let st = state(&first);
    assert_eq!(st["params"]["t_h"], 500.0);
    assert_eq!(
        st["params"]["m_d"], 0.075,
        "every parameter, filled in from the preset"
    );
    assert_eq!(st["view"], json!({"locus": "b_p"}));

    assert_eq!(publish(&s, &canonical, &token, json!({"t_h": 340})), 204);
    let next = f.next(5.0).expect("the published state");
    assert_eq!(next.id.as_deref(), Some("1"));
    assert_eq!(state(&next)["params"]["t_h"], 340.0);

    let (status, st, _) = send(&s, "GET", &format!("/api/live/{code}"), None, None);
    assert_eq!(status, 200);
    assert_eq!(st["code"], code);
    assert_eq!(st["followers"], 1);
    assert_eq!(st["seq"], 1);
    assert_eq!(st["ended"], Value::Null);
    assert_eq!(st["state"]["params"]["t_h"], 340.0);
    assert_eq!(st["idle_timeout_s"], 7200);

    // The presenter ends it: the follower is told, and the stream closes.
    assert_eq!(
        send(
            &s,
            "DELETE",
            &format!("/api/live/{canonical}"),
            Some(&token),
            None
        )
        .0,
        204
    );
    let end = f.next(5.0).expect("the end");
    assert_eq!(end.event, "end");
    assert_eq!(
        serde_json::from_str::<Value>(&end.data).unwrap()["reason"],
        "ended by the presenter"
    );
    assert!(f.next(1.0).is_none(), "nothing after the end");

    // Afterwards: no more states, no second end; the status and a new follower say it ended.
    let (status, v, _) = send(
        &s,
        "PUT",
        &format!("/api/live/{code}"),
        Some(&token),
        Some(r#"{"params": {}}"#),
    );
    assert_eq!(status, 404);
    assert!(v["error"].as_str().unwrap().contains("ended"), "{v}");
    assert_eq!(
        send(
            &s,
            "DELETE",
            &format!("/api/live/{code}"),
            Some(&token),
            None
        )
        .0,
        404
    );
    let (_, st, _) = send(&s, "GET", &format!("/api/live/{code}"), None, None);
    assert_eq!(st["ended"], "ended by the presenter");
    let late = Follower::connect(&s, &code, None);
    assert_eq!(late.status, 200);
    assert_eq!(late.next(5.0).expect("the end").event, "end");
    // The followers' page says so too.
    let (status, page, _) = s.get(&format!("/live/{canonical}"));
    assert_eq!(status, 200);
    assert!(
        page.contains("data-ended=\"ended by the presenter\""),
        "the page knows it ended"
    );
}

#[test]
fn every_refusal_has_its_status_and_names_what_is_wrong() {
    let s = Server::start();
    let (code, _, token) = start(&s, "{}");
    let path = format!("/api/live/{code}");
    // Who may publish: no token 401 (with the scheme to use), another's token 403.
    let (status, v, headers) = send(&s, "PUT", &path, None, Some(r#"{"params": {}}"#));
    assert_eq!(status, 401, "{v}");
    assert_eq!(headers.get("www-authenticate").unwrap(), "Bearer");
    let (_, _, other) = start(&s, "{}");
    assert_eq!(
        send(&s, "PUT", &path, Some(&other), Some(r#"{"params": {}}"#)).0,
        403
    );
    assert_eq!(send(&s, "DELETE", &path, None, None).0, 401);
    assert_eq!(send(&s, "DELETE", &path, Some("not-a-token"), None).0, 403);
    // What is published: checked like a saved configuration, every bad field named.
    let (status, v, _) = send(
        &s,
        "PUT",
        &path,
        Some(&token),
        Some(r#"{"params": {"t_h": -1, "zz": 1}, "view": {"map_x": "zz"}, "name": "x"}"#),
    );
    assert_eq!(status, 422, "{v}");
    let mut named = fields(&v);
    named.sort();
    assert_eq!(named, ["name", "t_h", "view.map_x", "zz"]);
    let (status, v, _) = send(&s, "PUT", &path, Some(&token), Some(r#"{"params": []}"#));
    assert_eq!(status, 422);
    assert_eq!(fields(&v), ["params"]);
    assert_eq!(
        send(&s, "PUT", &path, Some(&token), Some("{not json")).0,
        400
    );
    // The size is bounded (16 KiB): the body is named.
    let big = json!({"params": {}, "view": {"fit": {"unknowns": [], "targets": {}}, "locus": "t_h"}, "pad": "x".repeat(20_000)}).to_string();
    let (status, v, _) = send(&s, "PUT", &path, Some(&token), Some(&big));
    assert_eq!(status, 413, "{v}");
    assert_eq!(fields(&v), ["body"]);
    // A body that is not JSON.
    let res = s
        .agent()
        .put(&format!("{}{path}", s.url))
        .header("authorization", format!("Bearer {token}"))
        .header("content-type", "text/plain")
        .send("params")
        .unwrap();
    assert_eq!(res.status().as_u16(), 415);
    // Unknown and malformed codes are not found, for every method.
    for bad in ["ABCDE-FGHJK", "nothing", "ABCDE-FGHJ0", "%2e%2e"] {
        let p = format!("/api/live/{bad}");
        assert_eq!(
            send(&s, "PUT", &p, Some(&token), Some(r#"{"params": {}}"#)).0,
            404,
            "{bad}"
        );
        assert_eq!(send(&s, "DELETE", &p, Some(&token), None).0, 404, "{bad}");
        assert_eq!(send(&s, "GET", &p, None, None).0, 404, "{bad}");
        assert_eq!(
            send(&s, "GET", &format!("{p}/events"), None, None).0,
            404,
            "{bad}"
        );
        assert_eq!(s.get(&format!("/live/{bad}")).0, 404, "{bad}");
    }
    // Starting with a bad state is refused the same way.
    let (status, v, _) = send(
        &s,
        "POST",
        "/api/live",
        None,
        Some(r#"{"params": {"m_d": 0}}"#),
    );
    assert_eq!(status, 422);
    assert_eq!(fields(&v), ["m_d"]);
    // The session was not changed by any of it.
    let (_, st, _) = send(&s, "GET", &path, None, None);
    assert_eq!(st["seq"], 0);
}

#[test]
fn a_reconnecting_follower_gets_the_latest_state_and_nothing_it_has() {
    let s = Server::start_flags(&["--live-heartbeat-secs", "0.3"]);
    let (code, _, token) = start(&s, "{}");
    let f = Follower::connect(&s, &code, None);
    assert_eq!(f.next(5.0).unwrap().id.as_deref(), Some("0"));
    drop(f);
    // Two states published while it was away: it gets the newer one, numbered.
    assert_eq!(publish(&s, &code, &token, json!({"t_h": 410})), 204);
    assert_eq!(publish(&s, &code, &token, json!({"t_h": 420})), 204);
    let f = Follower::connect(&s, &code, Some("0"));
    let e = f.next(5.0).unwrap();
    assert_eq!(e.id.as_deref(), Some("2"));
    assert_eq!(state(&e)["params"]["t_h"], 420.0);
    drop(f);
    // Up to date already: no state is sent again, only heartbeats, until the next publish.
    let f = Follower::connect(&s, &code, Some("2"));
    let beat =
        f.rx.recv_timeout(Duration::from_secs(3))
            .expect("a heartbeat");
    assert_eq!(beat.event, ":", "{beat:?}");
    assert!(f.next(0.8).is_none(), "the state it has is not sent again");
    assert_eq!(publish(&s, &code, &token, json!({"t_h": 430})), 204);
    assert_eq!(f.next(5.0).unwrap().id.as_deref(), Some("3"));
}

#[test]
fn a_follower_that_does_not_read_slows_no_one_and_a_slow_one_skips_to_the_newest() {
    let s = Server::start();
    let (code, _, token) = start(&s, "{}");
    // One follower that never reads a byte.
    // A small receive window, so that what the server cannot send piles up on its side, not in
    // this socket's buffers.
    let addr: std::net::SocketAddr = s.url.trim_start_matches("http://").parse().unwrap();
    let socket = socket2::Socket::new(socket2::Domain::IPV4, socket2::Type::STREAM, None).unwrap();
    socket.set_recv_buffer_size(4096).unwrap();
    socket.connect(&addr.into()).unwrap();
    let mut stalled: TcpStream = socket.into();
    write!(
        stalled,
        "GET /api/live/{code}/events HTTP/1.1\r\nHost: x\r\n\r\n"
    )
    .unwrap();
    // One that reads.
    let reader = Follower::connect(&s, &code, None);
    let agent = s.agent();
    // More than the server's and the kernel's buffers hold for it (about 1.7 MB: without the server's limit on unsent bytes,
    // the kernel alone would hold all of it).
    let n = 4000;
    for i in 0..n {
        // A view as large as the page sends, so that the stalled follower's buffers fill.
        let body = json!({"params": {"t_h": 400 + i}, "view": {"locus": "b_p", "map_x": "k_d", "map_y": "b", "sim": {"b_load": 2.5},
            "compare": {"preset": "b10b", "params": {"t_h": 600, "b": 10, "b_p": 0.1, "k_d": 618, "k_p": 1158, "m_d": 0.075, "m_p": 0.465}}}});
        let res = agent
            .put(&format!("{}/api/live/{code}", s.url))
            .header("authorization", format!("Bearer {token}"))
            .header("content-type", "application/json")
            .send(body.to_string())
            .unwrap();
        assert_eq!(res.status().as_u16(), 204, "publish {i}");
    }
    // The reader ends on the final state.
    let last = reader
        .drain(2.0)
        .into_iter()
        .rfind(|e| e.event == "state")
        .unwrap();
    assert_eq!(state(&last)["params"]["t_h"], f64::from(400 + n - 1));
    // The stalled follower is still counted, and the server answers as ever.
    let (_, st, _) = send(&s, "GET", &format!("/api/live/{code}"), None, None);
    assert_eq!(st["followers"], 2);
    assert_eq!(st["seq"], n);
    // When it finally reads, what it gets is bounded and ends with a recent state.
    stalled
        .set_read_timeout(Some(Duration::from_secs(2)))
        .unwrap();
    let mut got = Vec::new();
    let mut buf = [0u8; 65536];
    while let Ok(k) = stalled.read(&mut buf) {
        if k == 0 || got.len() > 8 << 20 {
            break;
        }
        got.extend_from_slice(&buf[..k]);
    }
    assert!(
        got.len() < 1 << 20,
        "{} bytes queued for a stalled follower",
        got.len()
    );
    // Fewer states than were published reached it: it skipped those it was too slow for, and
    // the last it got (once its socket drained) is the newest.
    let text = String::from_utf8_lossy(&got);
    let ids: Vec<u32> = text
        .lines()
        .filter_map(|l| l.strip_prefix("id: ")?.parse().ok())
        .collect();
    assert!(
        !ids.is_empty() && ids.len() < n as usize,
        "{} states ({} bytes) reached the stalled follower",
        ids.len(),
        got.len()
    );
    assert_eq!(*ids.last().unwrap(), n, "the newest state reaches it last");
}

#[test]
fn a_session_nobody_publishes_to_ends_after_its_idle_time() {
    let s = Server::start_flags(&["--live-idle-secs", "1"]);
    let (code, _, token) = start(&s, "{}");
    let f = Follower::connect(&s, &code, None);
    assert_eq!(f.next(5.0).unwrap().event, "state");
    let (_, started, _) = send(&s, "POST", "/api/live", None, Some("{}"));
    assert_eq!(started["idle_timeout_s"], 1);
    let end = f.next(10.0).expect("an end event");
    assert_eq!(end.event, "end");
    assert_eq!(
        serde_json::from_str::<Value>(&end.data).unwrap()["reason"],
        "idle"
    );
    assert_eq!(publish(&s, &code, &token, json!({})), 404);
}

#[test]
fn two_instances_relay_a_session_through_postgres() {
    let Some(url) = common::pg_url() else { return };
    let a = Server::start_with(&url);
    let b = Server::start_with(&url);
    // The teacher on A, a student on each.
    let (code, _, token) = start(&a, r#"{"params": {"t_h": 450}}"#);
    let on_b = Follower::connect(&b, &code, None);
    let on_a = Follower::connect(&a, &code, None);
    assert_eq!(state(&on_b.next(5.0).unwrap())["params"]["t_h"], 450.0);
    assert_eq!(state(&on_a.next(5.0).unwrap())["params"]["t_h"], 450.0);
    for t in [340, 345, 350] {
        assert_eq!(publish(&a, &code, &token, json!({"t_h": t})), 204);
    }
    let last = |f: &Follower| {
        f.drain(1.5)
            .into_iter()
            .rfind(|e| e.event == "state")
            .unwrap()
    };
    assert_eq!(state(&last(&on_b))["params"]["t_h"], 350.0);
    assert_eq!(state(&last(&on_a))["params"]["t_h"], 350.0);
    // Publishing through B (a load balancer may send the teacher there) reaches A's follower.
    assert_eq!(publish(&b, &code, &token, json!({"t_h": 355})), 204);
    assert_eq!(state(&on_a.next(5.0).unwrap())["params"]["t_h"], 355.0);
    assert_eq!(state(&on_b.next(5.0).unwrap())["params"]["t_h"], 355.0);
    // The presenter's count includes the other instance's follower within a few seconds.
    let t = Instant::now();
    loop {
        let (_, st, _) = send(&a, "GET", &format!("/api/live/{code}"), None, None);
        if st["followers"] == 2 {
            break;
        }
        assert!(
            t.elapsed() < Duration::from_secs(10),
            "followers {}",
            st["followers"]
        );
        std::thread::sleep(Duration::from_millis(200));
    }
    // Ended on A: B's follower is told.
    assert_eq!(
        send(
            &a,
            "DELETE",
            &format!("/api/live/{code}"),
            Some(&token),
            None
        )
        .0,
        204
    );
    assert_eq!(on_b.next(5.0).unwrap().event, "end");
    assert_eq!(on_a.next(5.0).unwrap().event, "end");
}

// ---------------------------------------------------------------- lessons and questions

/// A two-step lesson: the cold engine, then the onset with a question on it.
fn lesson_body() -> Value {
    json!({
        "title": "Warming up",
        "steps": [
            {"title": "Cold", "note": "It stalls at 340 K.", "view": {"params": {"t_h": 340}}},
            {"title": "The onset", "view": {"params": {"t_h": 360}, "view": {"locus": "t_h"}},
             "present": ["locus", "nyquist"],
             "question": {"prompt": "At what T_h does it start?", "kind": "number", "unit": "K",
                          "answer": {"computed": "onset_t_h_k"}}}
        ]
    })
}

fn save_lesson(s: &Server, body: &Value) -> String {
    let (status, v, headers) = send(s, "POST", "/api/lessons", None, Some(&body.to_string()));
    assert_eq!(status, 201, "{v}");
    let url = v["url"].as_str().unwrap();
    assert_eq!(headers.get("location").unwrap().to_str().unwrap(), url);
    assert_eq!(url, format!("/l/{}", v["id"].as_str().unwrap()));
    v["id"].as_str().unwrap().to_string()
}

#[test]
fn a_lesson_is_saved_read_checked_and_opened_and_each_refusal_named() {
    let s = Server::start();
    let id = save_lesson(&s, &lesson_body());
    // Saved again: a new id (immutable records), the same content.
    assert_ne!(save_lesson(&s, &lesson_body()), id);
    let (status, l) = s.get_json(&format!("/api/lessons/{id}"));
    assert_eq!(status, 200, "{l}");
    assert_eq!(l["id"], id.as_str());
    assert_eq!(l["title"], "Warming up");
    assert_eq!(l["steps"][0]["note"], "It stalls at 340 K.");
    // Each step's engine is filled in from its preset, its view kept as sent.
    assert_eq!(l["steps"][0]["view"]["params"]["t_h"], 340.0);
    assert_eq!(l["steps"][0]["view"]["params"]["m_p"], 0.465);
    assert_eq!(l["steps"][1]["view"]["view"], json!({"locus": "t_h"}));
    assert_eq!(l["steps"][1]["present"], json!(["locus", "nyquist"]));
    assert_eq!(
        l["steps"][1]["question"]["answer"],
        json!({"computed": "onset_t_h_k"})
    );
    assert!(l["created_at"].as_str().unwrap().ends_with('Z'));
    // The page presenting it.
    let (status, html, _) = s.get(&format!("/l/{id}"));
    assert_eq!(status, 200);
    assert!(html.contains("Warming up (lesson)"), "the title");
    assert!(html.contains("id=\"lesson-data\""));
    // Checking stores nothing and answers the checked lesson.
    let (status, checked) = s.post_json("/api/lessons/check", &lesson_body());
    assert_eq!(status, 200, "{checked}");
    assert_eq!(checked["steps"][1]["view"]["params"]["t_h"], 360.0);
    assert!(checked.get("id").is_none());
    // Not found: an unknown id, a malformed one.
    for path in ["/api/lessons/AAAAAAAAAAAA", "/api/lessons/x"] {
        let (status, v) = s.get_json(path);
        assert_eq!(status, 404, "{path}");
        assert_eq!(v["error"], "no lesson has this id");
    }
    assert_eq!(s.get("/l/AAAAAAAAAAAA").0, 404);
    // Every problem of every step named at once.
    let (status, v) = s.post_json(
        "/api/lessons",
        &json!({"title": "", "zz": 1, "steps": [
            {"title": "a", "view": {"params": {"t_h": -1}, "view": {"map_x": "zz"}}},
            {"title": "b".repeat(121), "note": "n".repeat(2001), "view": [],
             "present": ["locus", "x y", "bode"],
             "question": {"prompt": "?", "kind": "choice", "choices": ["only"], "unit": "K",
                          "answer": {"choice": 4}}},
            {"view": {"params": {}}, "question": {"prompt": "n", "kind": "number",
             "choices": ["a", "b"], "answer": {"value": 1, "computed": "frequency_hz"}}},
        ]}),
    );
    assert_eq!(status, 422, "{v}");
    let mut named = fields(&v);
    named.sort();
    assert_eq!(
        named,
        [
            "steps[0].view.t_h",
            "steps[0].view.view.map_x",
            "steps[1].note",
            "steps[1].present",
            "steps[1].present[1]",
            "steps[1].question.answer",
            "steps[1].question.choices",
            "steps[1].question.unit",
            "steps[1].title",
            "steps[1].view",
            "steps[2].question.answer",
            "steps[2].question.choices",
            "steps[2].title",
            "title",
            "zz",
        ]
    );
    // A lesson has 1 to 40 steps.
    for steps in [
        json!([]),
        json!(vec![json!({"title": "s", "view": {"params": {}}}); 41]),
    ] {
        let (status, v) = s.post_json("/api/lessons", &json!({"title": "t", "steps": steps}));
        assert_eq!(status, 422);
        assert_eq!(fields(&v), ["steps"]);
    }
    let (status, v) = s.post_json(
        "/api/lessons",
        &json!({"steps": [{"title": "s", "view": {"params": {}}}]}),
    );
    assert_eq!(status, 422);
    assert_eq!(fields(&v), ["title"]);
    assert_eq!(s.post_raw("/api/lessons", "{not json").0, 400);
    assert_eq!(s.post_raw("/api/lessons/check", "[1]").0, 400);
}

#[test]
fn a_live_state_names_a_lesson_step_the_lesson_has() {
    let s = Server::start();
    let id = save_lesson(&s, &lesson_body());
    let (code, _, token) = start(
        &s,
        &json!({"params": {"t_h": 340}, "lesson": {"id": id, "step": 0}}).to_string(),
    );
    let f = Follower::connect(&s, &code, None);
    assert_eq!(
        state(&f.next(5.0).unwrap())["lesson"],
        json!({"id": id, "step": 0})
    );
    let path = format!("/api/live/{code}");
    let put = |body: Value| send(&s, "PUT", &path, Some(&token), Some(&body.to_string()));
    assert_eq!(
        put(json!({"params": {"t_h": 360}, "lesson": {"id": id, "step": 1}})).0,
        204
    );
    assert_eq!(state(&f.next(5.0).unwrap())["lesson"]["step"], 1);
    for (lesson, field, reason) in [
        (
            json!({"id": "AAAAAAAAAAAA", "step": 0}),
            "lesson.id",
            "no lesson has this id",
        ),
        (
            json!({"id": id, "step": 2}),
            "lesson.step",
            "the lesson has 2 steps (from 0)",
        ),
        (
            json!({"id": id, "step": 40}),
            "lesson.step",
            "a lesson has at most 40 steps (from 0)",
        ),
    ] {
        let (status, v, _) = put(json!({"params": {}, "lesson": lesson}));
        assert_eq!(status, 422, "{v}");
        assert_eq!(v["fields"][0]["field"], field);
        assert_eq!(v["fields"][0]["reason"], reason);
    }
    let (status, v, _) = put(json!({"params": {}, "lesson": {"id": id}}));
    assert_eq!(status, 422);
    assert_eq!(fields(&v), ["lesson.step"]);
}

/// A follower's identity to answer with.
fn answerer(s: &Server, code: &str) -> String {
    let (status, v, _) = send(
        s,
        "POST",
        &format!("/api/live/{code}/followers"),
        None,
        None,
    );
    assert_eq!(status, 201, "{v}");
    v["follower_id"].as_str().unwrap().to_string()
}

fn answer(s: &Server, code: &str, qid: &str, who: &str, body: Value) -> (u16, Value) {
    let (status, v, _) = send(
        s,
        "PUT",
        &format!("/api/live/{code}/questions/{qid}/answers/{who}"),
        None,
        Some(&body.to_string()),
    );
    (status, v)
}

fn ask(s: &Server, code: &str, token: &str, q: Value) -> String {
    let (status, v, _) = send(
        s,
        "POST",
        &format!("/api/live/{code}/questions"),
        Some(token),
        Some(&q.to_string()),
    );
    assert_eq!(status, 201, "{v}");
    v["question_id"].as_str().unwrap().to_string()
}

#[test]
fn a_question_is_asked_answered_counted_closed_and_revealed() {
    let db = common::temp_db();
    let s = Server::start_with(&db);
    let (code, _, token) = start(&s, r#"{"params": {"t_h": 340}}"#);
    let qs = format!("/api/live/{code}/questions");
    let early = Follower::connect(&s, &code, None);
    assert_eq!(state(&early.next(5.0).unwrap())["params"]["t_h"], 340.0);
    // Who may ask: the presenter.
    let q = json!({"prompt": "At what T_h does it start?", "kind": "number", "unit": "K",
                   "answer": {"computed": "onset_t_h_k"}});
    assert_eq!(send(&s, "POST", &qs, None, Some(&q.to_string())).0, 401);
    assert_eq!(
        send(&s, "POST", &qs, Some("nope"), Some(&q.to_string())).0,
        403
    );
    assert_eq!(
        send(
            &s,
            "POST",
            "/api/live/AAAAA-AAAAA/questions",
            Some(&token),
            Some(&q.to_string())
        )
        .0,
        404
    );
    // What may be asked: every problem named; a figure the engine shown has not.
    let (status, v, _) = send(
        &s,
        "POST",
        &qs,
        Some(&token),
        Some(r#"{"prompt": " ", "kind": "poll"}"#),
    );
    assert_eq!(status, 422);
    let mut named = fields(&v);
    named.sort();
    assert_eq!(named, ["kind", "prompt"]);
    let (status, v, _) = send(
        &s,
        "POST",
        &qs,
        Some(&token),
        Some(r#"{"prompt": "Power?", "kind": "number", "answer": {"computed": "load_power_w"}}"#),
    );
    assert_eq!(status, 422, "{v}");
    assert_eq!(fields(&v), ["answer.computed"]);
    let qid = ask(&s, &code, &token, q);
    // Followers get it without its answer; a late joiner gets the state and then the question.
    let e = early.next(5.0).unwrap();
    assert_eq!(e.event, "question");
    let asked: Value = serde_json::from_str(&e.data).unwrap();
    assert_eq!(asked["question_id"], qid.as_str());
    assert_eq!(asked["open"], true);
    assert!(asked.get("answer").is_none(), "{asked}");
    // Which figure the answer is (not its value): the pages hide what shows it until the reveal.
    assert_eq!(asked["conceals"], "onset_t_h_k");
    let late = Follower::connect(&s, &code, None);
    assert_eq!(late.next(5.0).unwrap().event, "state");
    assert_eq!(late.next(5.0).unwrap().event, "question");
    // Answers: a follower needs its identity; again replaces; the wrong shape is named.
    let ids: Vec<String> = (0..5).map(|_| answerer(&s, &code)).collect();
    let values = [345.0, 352.0, 359.0, 366.0, 373.0];
    for (who, v) in ids.iter().zip(values) {
        assert_eq!(
            answer(&s, &code, &qid, who, json!({"value": v - 10.0})).0,
            204
        );
        assert_eq!(answer(&s, &code, &qid, who, json!({"value": v})).0, 204);
    }
    let (status, v) = answer(&s, &code, &qid, "stranger", json!({"value": 1}));
    assert_eq!(
        (status, v["error"].as_str().unwrap()),
        (
            404,
            "no follower of this session has this id (POST /api/live/{code}/followers gives one)"
        )
    );
    assert_eq!(
        answer(&s, &code, "AAAAAAAAAAAA", &ids[0], json!({"value": 1})).0,
        404
    );
    let (status, v) = answer(&s, &code, &qid, &ids[0], json!({"choice": 1}));
    assert_eq!(status, 422);
    assert_eq!(fields(&v), ["value"]);
    let (status, v) = answer(&s, &code, &qid, &ids[0], json!({"value": 1, "x": 2}));
    assert_eq!(status, 422);
    assert_eq!(fields(&v), ["x"]);
    assert_eq!(answer(&s, &code, &qid, &ids[0], json!("a")).0, 400);
    // The count, for the presenter only: the histogram of the five answers, the answer computed
    // for the engine shown (b10b at 340 K: its onset, ~360 K). By hand: 5 answers, ⌈√5⌉ = 3 bins
    // over 345–373 K → a width of 28/3 ≈ 9.3, rounded to 10 K from 340 K: 340–350 (345),
    // 350–360 (352, 359), 360–370 (366), 370–380 (373); no answer beyond 3 IQRs; median 359.
    let tally_path = format!("{qs}/{qid}");
    assert_eq!(send(&s, "GET", &tally_path, None, None).0, 401);
    assert_eq!(send(&s, "GET", &tally_path, Some("nope"), None).0, 403);
    assert_eq!(
        send(&s, "GET", &format!("{qs}/AAAAAAAAAAAA"), Some(&token), None).0,
        404
    );
    let (status, t, _) = send(&s, "GET", &tally_path, Some(&token), None);
    assert_eq!(status, 200, "{t}");
    assert_eq!(t["count"], 5);
    assert_eq!(t["open"], true);
    assert_eq!(t["histogram"]["from"], 340.0);
    assert_eq!(t["histogram"]["width"], 10.0);
    assert_eq!(t["histogram"]["counts"], json!([1, 2, 1, 1]));
    assert_eq!(t["histogram"]["median"], 359.0);
    let onset = t["answer"]["value"].as_f64().unwrap();
    assert!((onset - 360.0).abs() < 0.01, "{onset}");
    assert_eq!(t["answer"]["computed"], "onset_t_h_k");
    // A follower answering too fast is told to wait (10 answers in 10 s).
    let quick = answerer(&s, &code);
    let mut statuses = Vec::new();
    for i in 0..12 {
        let (status, _) = answer(&s, &code, &qid, &quick, json!({"value": 300 + i}));
        statuses.push(status);
    }
    assert_eq!(statuses[..10], [204; 10]);
    let (status, v, headers) = send(
        &s,
        "PUT",
        &format!("{qs}/{qid}/answers/{quick}"),
        None,
        Some(r#"{"value": 1}"#),
    );
    assert_eq!(status, 429, "{v}");
    assert!(headers.get("retry-after").is_some());
    // Closed: no more answers; followers are told; revealed: the answer reaches them.
    assert_eq!(
        send(&s, "POST", &format!("{tally_path}/close"), None, None).0,
        401
    );
    assert_eq!(
        send(
            &s,
            "POST",
            &format!("{tally_path}/close"),
            Some(&token),
            None
        )
        .0,
        204
    );
    let e = early.drain(1.0);
    assert_eq!(e.last().unwrap().event, "question");
    assert_eq!(
        serde_json::from_str::<Value>(&e.last().unwrap().data).unwrap()["open"],
        false
    );
    let (status, v) = answer(&s, &code, &qid, &ids[1], json!({"value": 400}));
    assert_eq!(
        (status, v["error"].as_str().unwrap()),
        (409, "this question is closed: it takes no more answers")
    );
    assert_eq!(
        send(
            &s,
            "POST",
            &format!("{tally_path}/reveal"),
            Some(&token),
            None
        )
        .0,
        204
    );
    let e = early.next(5.0).unwrap();
    assert_eq!(e.event, "reveal");
    let revealed: Value = serde_json::from_str(&e.data).unwrap();
    assert_eq!(revealed["answer"]["value"].as_f64().unwrap(), onset);
    // A question asked without an answer has none to reveal; a choice question's tally.
    let poll = ask(
        &s,
        &code,
        &token,
        json!({"prompt": "Will it run?", "kind": "choice", "choices": ["yes", "no", "not sure"]}),
    );
    for (who, c) in ids.iter().zip([0, 1, 1, 2, 1]) {
        assert_eq!(answer(&s, &code, &poll, who, json!({"choice": c})).0, 204);
    }
    let (status, v) = answer(&s, &code, &poll, &ids[0], json!({"choice": 3}));
    assert_eq!(status, 422);
    assert_eq!(fields(&v), ["choice"]);
    assert_eq!(
        send(
            &s,
            "POST",
            &format!("{qs}/{poll}/reveal"),
            Some(&token),
            None
        )
        .0,
        409
    );
    let (_, t, _) = send(&s, "GET", &format!("{qs}/{poll}"), Some(&token), None);
    assert_eq!(t["tally"], json!([1, 3, 1]));
    assert_eq!(t["count"], 5);
    // The counts survive the server (the teacher's page reloads against another process).
    drop(s);
    let s = Server::start_with(&db);
    let (_, t, _) = send(&s, "GET", &tally_path, Some(&token), None);
    assert_eq!(
        (t["count"].clone(), t["revealed"].clone()),
        (json!(6), json!(true))
    );
    // Ended: nothing more is taken.
    assert_eq!(
        send(
            &s,
            "DELETE",
            &format!("/api/live/{code}"),
            Some(&token),
            None
        )
        .0,
        204
    );
    assert_eq!(
        send(
            &s,
            "POST",
            &format!("/api/live/{code}/followers"),
            None,
            None
        )
        .0,
        404
    );
    assert_eq!(
        answer(&s, &code, &poll, &ids[0], json!({"choice": 0})).0,
        404
    );
}

#[test]
fn two_instances_count_one_question_through_postgres() {
    let Some(url) = common::pg_url() else { return };
    let a = Server::start_with(&url);
    let b = Server::start_with(&url);
    let (code, _, token) = start(&a, r#"{"params": {"t_h": 340}}"#);
    let on_b = Follower::connect(&b, &code, None);
    assert_eq!(on_b.next(5.0).unwrap().event, "state");
    let qid = ask(
        &a,
        &code,
        &token,
        json!({"prompt": "Runs?", "kind": "choice", "choices": ["yes", "no"], "answer": {"choice": 1}}),
    );
    assert_eq!(on_b.next(5.0).unwrap().event, "question");
    // Answers through either instance, counted on either.
    for (i, s) in [&a, &b, &b, &a, &b].into_iter().enumerate() {
        let who = answerer(s, &code);
        assert_eq!(
            answer(s, &code, &qid, &who, json!({"choice": i % 2})).0,
            204
        );
    }
    for s in [&a, &b] {
        let (_, t, _) = send(
            s,
            "GET",
            &format!("/api/live/{code}/questions/{qid}"),
            Some(&token),
            None,
        );
        assert_eq!(t["tally"], json!([3, 2]), "{t}");
    }
    // Revealed through B: A's follower gets it.
    let on_a = Follower::connect(&a, &code, None);
    assert_eq!(on_a.next(5.0).unwrap().event, "state");
    assert_eq!(on_a.next(5.0).unwrap().event, "question");
    assert_eq!(
        send(
            &b,
            "POST",
            &format!("/api/live/{code}/questions/{qid}/reveal"),
            Some(&token),
            None
        )
        .0,
        204
    );
    let e = on_a.next(5.0).unwrap();
    assert_eq!(e.event, "reveal");
    assert_eq!(
        serde_json::from_str::<Value>(&e.data).unwrap()["answer"]["choice"],
        1
    );
    assert_eq!(on_b.next(5.0).unwrap().event, "reveal");
}
