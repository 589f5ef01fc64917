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
