//! Promises about the running server: slow clients are cut off, SIGTERM drains without losing an
//! acknowledged save, SQL stays data, and it runs as an unprivileged user.

mod common;

use common::Server;
use serde_json::{Value, json};
use std::io::{Read, Write};
use std::net::TcpStream;
use std::time::{Duration, Instant};

#[test]
fn a_client_that_never_finishes_its_headers_is_disconnected() {
    let s = Server::start_args(&common::temp_db(), &["--header-timeout-secs", "1"]);
    let addr = s.url.trim_start_matches("http://");
    let mut c = TcpStream::connect(addr).unwrap();
    c.write_all(b"GET /api/health HTTP/1.1\r\nHost: x\r\nX-Slow: ")
        .unwrap();
    c.set_read_timeout(Some(Duration::from_secs(8))).unwrap();
    let t0 = Instant::now();
    let mut buf = Vec::new();
    let _ = c.read_to_end(&mut buf); // ends when the server closes the connection
    let waited = t0.elapsed();
    assert!(
        waited < Duration::from_secs(6),
        "still open after {waited:?}"
    );
    assert!(
        waited >= Duration::from_millis(800),
        "closed too early: {waited:?}"
    );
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
    let db = common::temp_db();
    let mut s = Server::start_with(&db);
    let url = s.url.clone();
    let agent = s.agent();
    let (tx, rx) = std::sync::mpsc::channel::<(u16, Option<(String, Value)>)>();
    let workers: Vec<_> = (0..8)
        .map(|w| {
            let (agent, url, tx) = (agent.clone(), url.clone(), tx.clone());
            std::thread::spawn(move || {
                for i in 0.. {
                    let body =
                        json!({"name": format!("drain {w}-{i}"), "params": {"b": 1.0 + i as f64}});
                    let Ok(mut res) = agent
                        .post(&format!("{url}/api/configs"))
                        .header("content-type", "application/json")
                        .send(body.to_string())
                    else {
                        return; // refused: the server has stopped accepting
                    };
                    let status = res.status().as_u16();
                    let saved = (status == 201).then(|| {
                        let v: Value =
                            serde_json::from_str(&res.body_mut().read_to_string().unwrap())
                                .unwrap();
                        (v["id"].as_str().unwrap().to_string(), body)
                    });
                    if tx.send((status, saved)).is_err() {
                        return;
                    }
                    // Mix in the heavy redraw request too.
                    let _ = agent
                        .get(&format!("{url}/api/analysis?b_p={}", 0.1 + i as f64 * 1e-3))
                        .call();
                }
            })
        })
        .collect();
    drop(tx);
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
    let s2 = Server::start_with(&db);
    for (id, body) in &acked {
        let (status, c) = s2.get_json(&format!("/api/configs/{id}"));
        assert_eq!(status, 200, "acknowledged save {id} lost");
        assert_eq!(c["name"], body["name"]);
    }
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
    let dir = std::env::temp_dir().join(format!("stirling-nobody-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::os::unix::fs::chown(&dir, Some(NOBODY), Some(NOBODY)).unwrap();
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
