//! Promises about the running server: slow clients are cut off, SIGTERM drains without losing an
//! acknowledged save, SQL stays data, and it runs as an unprivileged user.

mod common;

use common::Server;
use serde_json::json;
use std::io::{Read, Write};
use std::net::TcpStream;
use std::sync::{Mutex, MutexGuard};
use std::time::{Duration, Instant};

/// The tests that load the machine or time it run one at a time: each one's figures (a health
/// check's p95, the CPU a server uses) are about its own server, not about a neighbour's load.
static MACHINE: Mutex<()> = Mutex::new(());
fn alone() -> MutexGuard<'static, ()> {
    MACHINE.lock().unwrap_or_else(|e| e.into_inner())
}

#[test]
fn a_stopped_server_closes_its_sqlite_file_cleanly() {
    let db = common::temp_db();
    let mut s = Server::start_with(&db);
    let (status, _) = s.post_json("/api/configs", &json!({"name": "kept", "params": {}}));
    assert_eq!(status, 201);
    let wal = format!("{db}-wal");
    assert!(
        std::path::Path::new(&wal).exists(),
        "a live server has its write-ahead log"
    );
    s.terminate();
    assert!(s.wait_exit(10).is_some_and(|e| e.success()));
    for leftover in [wal, format!("{db}-shm")] {
        assert!(
            !std::path::Path::new(&leftover).exists(),
            "{leftover} left behind"
        );
    }
    let again = Server::start_with(&db);
    assert_eq!(again.get_json("/api/ready").0, 200);
}

#[test]
fn a_client_that_never_finishes_its_headers_is_disconnected() {
    let s = Server::start_flags(&["--header-timeout-secs", "1"]);
    let addr = s.url.trim_start_matches("http://");
    let mut c = TcpStream::connect(addr).unwrap();
    c.write_all(b"GET /api/health HTTP/1.1\r\nHost: x\r\nX-Slow: ")
        .unwrap();
    // Half the timeout in, still open: a read finds no data and no end.
    c.set_read_timeout(Some(Duration::from_millis(500)))
        .unwrap();
    let mut byte = [0u8; 1];
    let early = c.read(&mut byte);
    assert!(
        early.as_ref().is_err_and(|e| matches!(
            e.kind(),
            std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
        )),
        "closed before the header timeout: {early:?}"
    );
    // Then the server ends it (an end of stream, not this side's 8 s read timeout).
    c.set_read_timeout(Some(Duration::from_secs(8))).unwrap();
    let mut buf = Vec::new();
    let end = c.read_to_end(&mut buf);
    assert!(end.is_ok(), "not closed by the server: {end:?}");
    let text = String::from_utf8_lossy(&buf);
    assert!(
        text.is_empty() || text.starts_with("HTTP/1.1 408"),
        "{text}"
    );
    // A normal client is unaffected.
    assert_eq!(s.get_json("/api/health").0, 200);
}

#[test]
fn sigterm_under_load_drains_and_loses_no_acknowledged_save() {
    let _alone = alone();
    let db = common::temp_db();
    let mut s = Server::start_with(&db);
    // 8 clients saving and analysing without pause; SIGTERM after 200 saves.
    let (rx, workers) = common::save_load(
        &s,
        8,
        usize::MAX,
        true,
        |w, i| json!({"name": format!("drain {w}-{i}"), "params": {"b": 1.0 + i as f64}}),
    );
    let mut acked = Vec::new();
    let mut statuses = Vec::new();
    let mut terminated = false;
    while let Ok((status, saved)) = rx.recv() {
        statuses.push(status);
        acked.extend(saved);
        if acked.len() == 200 && !terminated {
            s.terminate();
            terminated = true;
        }
    }
    for w in workers {
        w.join().unwrap();
    }
    assert!(terminated, "the load never reached 200 saves");
    let exit = s.wait_exit(30).expect("the server exits after SIGTERM");
    assert!(exit.success(), "exit status {exit:?}");
    assert!(
        statuses.iter().all(|&st| st == 201),
        "every answered save is a 201, none cut short: {:?}",
        statuses.iter().filter(|&&st| st != 201).collect::<Vec<_>>()
    );
    common::assert_all_stored(&Server::start_with(&db), &acked);
}

#[test]
fn sql_in_a_name_or_note_is_stored_as_text() {
    let s = Server::start();
    let evil = "x'); DROP TABLE configs; --";
    let (status, saved) = s.post_json(
        "/api/configs",
        &json!({"name": evil, "note": "\" OR 1=1 --", "params": {}}),
    );
    assert_eq!(status, 201);
    let (status, c) = s.get_json(&format!("/api/configs/{}", saved["id"].as_str().unwrap()));
    assert_eq!(status, 200);
    assert_eq!(c["name"], evil);
    assert_eq!(c["note"], "\" OR 1=1 --");
    let (status, _) = s.post_json(
        "/api/configs",
        &json!({"name": "still works", "params": {}}),
    );
    assert_eq!(status, 201, "the table is still there");
}

/// Debian's `nobody` user and `nogroup` group.
const NOBODY: u32 = 65534;

#[test]
fn the_server_runs_as_an_unprivileged_user() {
    let root = std::process::Command::new("id").arg("-u").output().unwrap();
    if String::from_utf8_lossy(&root.stdout).trim() != "0" {
        eprintln!("not root: already unprivileged");
        let s = Server::start();
        assert_eq!(s.get_json("/api/health").0, 200);
        return;
    }
    // As root: the same binary as `nobody`, with a data folder only that user may write.
    let tmp = common::TempDir::new();
    let dir = tmp.path();
    std::os::unix::fs::chown(dir, Some(NOBODY), Some(NOBODY)).unwrap();
    use std::os::unix::process::CommandExt;
    let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_stirling-lab"));
    cmd.args(["serve", "--addr", "127.0.0.1:0", "--db"])
        .arg(dir.join("db.sqlite"))
        .uid(NOBODY)
        .gid(NOBODY);
    let s = Server::start_command(cmd);
    assert_eq!(s.get_json("/api/health").0, 200);
    let (status, _) = s.post_json("/api/configs", &json!({"name": "as nobody", "params": {}}));
    assert_eq!(status, 201);
}

/// `n` clients POSTing `body` to `path` at once; each answer's status and Retry-After.
fn burst(s: &Server, n: usize, path: &'static str, body: serde_json::Value) -> Vec<(u16, bool)> {
    let handles: Vec<_> = (0..n)
        .map(|_| {
            let (agent, url, body) = (s.agent(), s.url.clone(), body.to_string());
            std::thread::spawn(move || {
                let mut res = agent
                    .post(&format!("{url}{path}"))
                    .header("content-type", "application/json")
                    .send(body)
                    .expect("an answer");
                let retry = res.headers().contains_key("retry-after");
                let status = res.status().as_u16();
                let text = res.body_mut().read_to_string().unwrap_or_default();
                let v: serde_json::Value = serde_json::from_str(&text).expect("a JSON body");
                if status >= 400 {
                    assert!(v["error"].is_string(), "{status}: {v}");
                }
                (status, retry)
            })
        })
        .collect();
    handles.into_iter().map(|h| h.join().unwrap()).collect()
}

#[test]
fn work_whose_request_timed_out_stops_instead_of_running_on() {
    let _alone = alone();
    let s = Server::start_flags(&["--request-timeout-secs", "1"]);
    // Load sweeps on stiff stops: seconds of work each.
    let heavy = json!({"sweep": {"points": 100}, "sim": {"stop_stiffness_n_per_m": 1e7}});
    let answers = burst(&s, 4, "/api/load-sweep", heavy);
    assert!(answers.iter().all(|(st, _)| *st == 408), "{answers:?}");
    // The work was given up: within half a second the server is idle.
    std::thread::sleep(Duration::from_millis(500));
    let before = s.cpu_time();
    std::thread::sleep(Duration::from_secs(2));
    let used = s.cpu_time() - before;
    assert!(
        used < Duration::from_millis(300),
        "{used:?} of CPU after the answers"
    );
}

#[test]
fn heavy_work_does_not_starve_the_server_and_beyond_its_bound_is_a_503() {
    let _alone = alone();
    // The default request limit, so that the load's threads end soon after they are told to.
    let s = Server::start_flags(&["--request-timeout-secs", "10"]);
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let load: Vec<_> = (0..40)
        .map(|i| {
            let (agent, url, stop) = (s.agent(), s.url.clone(), stop.clone());
            std::thread::spawn(move || {
                let mut seen = Vec::new();
                while !stop.load(std::sync::atomic::Ordering::Relaxed) {
                    let res = if i % 2 == 0 {
                        agent
                            .get(&format!("{url}/api/design-map?x_param=t_h&y_param=b_p&x_points=400&y_points=400"))
                            .call()
                    } else {
                        agent
                            .post(&format!("{url}/api/load-sweep"))
                            .header("content-type", "application/json")
                            .send(r#"{"sweep": {"points": 100}}"#)
                    };
                    let Ok(res) = res else { continue };
                    seen.push((res.status().as_u16(), res.headers().contains_key("retry-after")));
                }
                seen
            })
        })
        .collect();
    std::thread::sleep(Duration::from_millis(500));
    let mut health = Vec::new();
    let t = Instant::now();
    while t.elapsed() < Duration::from_secs(6) {
        let t0 = Instant::now();
        assert_eq!(s.get_json("/api/health").0, 200);
        health.push(t0.elapsed());
        std::thread::sleep(Duration::from_millis(50));
    }
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    let answers: Vec<(u16, bool)> = load.into_iter().flat_map(|h| h.join().unwrap()).collect();
    health.sort();
    let p95 = health[health.len() * 95 / 100];
    assert!(p95 <= Duration::from_millis(50), "health p95 {p95:?}");
    for (status, retry) in &answers {
        assert!(*status < 500 || (*status == 503 && *retry), "{status}");
    }
    // Not everything was refused: some of the work was taken on (done, or stopped at the request
    // limit — in this debug build with twenty sweeps ahead of them every map may reach it).
    assert!(
        answers.iter().any(|a| a.0 == 200 || a.0 == 408),
        "some of the work was taken on: {answers:?}"
    );
}
