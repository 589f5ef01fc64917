//! The store goes away under a running server: PostgreSQL stopped with `pg_ctl stop -m immediate`
//! (the throw-away cluster of `scripts/with-postgres`). Saves and reads answer a JSON 503 with
//! Retry-After within three seconds, everything else keeps working, readiness says which part is
//! down, and the server recovers by itself when PostgreSQL is back. Its own test binary: no other
//! test uses the cluster while it is down.

mod common;

use common::Server;
use serde_json::{Value, json};
use std::process::Command;
use std::time::{Duration, Instant};

/// Starts PostgreSQL again when dropped, so a failing assertion does not leave it down.
struct Restart<'a>(&'a str);

impl Drop for Restart<'_> {
    fn drop(&mut self) {
        pg_ctl(self.0, &["start"]);
    }
}

fn pg_ctl(ctl: &str, args: &[&str]) {
    let out = Command::new(ctl).args(args).output().expect("pg_ctl runs");
    assert!(
        out.status.success() || args[0] == "start",
        "pg_ctl {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Status, Retry-After, body and how long the answer took.
fn ask(
    s: &Server,
    method: &str,
    path: &str,
    body: Option<&Value>,
) -> (u16, Option<String>, Value, Duration) {
    let t = Instant::now();
    let url = format!("{}{path}", s.url);
    let agent = s.agent();
    let mut res = match body {
        Some(b) => agent
            .post(&url)
            .header("content-type", "application/json")
            .send(b.to_string()),
        None if method == "GET" => agent.get(&url).call(),
        None => unreachable!(),
    }
    .expect("the request completes");
    let took = t.elapsed();
    let retry = res
        .headers()
        .get("retry-after")
        .map(|v| v.to_str().unwrap().to_string());
    let status = res.status().as_u16();
    let text = res.body_mut().read_to_string().expect("a body");
    let v = serde_json::from_str(&text).unwrap_or(Value::String(text));
    (status, retry, v, took)
}

fn is_unavailable(what: &str, (status, retry, v, took): (u16, Option<String>, Value, Duration)) {
    assert_eq!(status, 503, "{what}: {v}");
    assert!(retry.is_some(), "{what}: a Retry-After");
    assert!(
        v["error"].as_str().is_some_and(|e| !e.is_empty()),
        "{what}: {v}"
    );
    assert_eq!(v["fields"], json!([]), "{what}");
    assert!(took < Duration::from_secs(3), "{what} took {took:?}");
}

#[test]
fn a_postgresql_outage_is_a_quick_json_503_and_the_server_recovers_without_restart() {
    let (Ok(url), Ok(ctl)) = (
        std::env::var("STIRLING_TEST_PG_URL"),
        std::env::var("STIRLING_TEST_PG_CTL"),
    ) else {
        eprintln!(
            "skipped: no STIRLING_TEST_PG_URL and STIRLING_TEST_PG_CTL (run under scripts/with-postgres)"
        );
        return;
    };
    let s = Server::start_with(&url);
    let config = json!({"name": "before the outage", "params": {"t_h": 650}});
    let (status, _, v, _) = ask(&s, "POST", "/api/configs", Some(&config));
    assert_eq!(status, 201, "{v}");
    let id = v["id"].as_str().unwrap().to_string();
    assert_eq!(ask(&s, "GET", "/api/ready", None).0, 200);

    let restart = Restart(&ctl);
    pg_ctl(&ctl, &["stop", "-m", "immediate"]);
    is_unavailable("a save", ask(&s, "POST", "/api/configs", Some(&config)));
    is_unavailable(
        "a read",
        ask(&s, "GET", &format!("/api/configs/{id}"), None),
    );
    let (status, _, v, _) = ask(&s, "GET", "/api/ready", None);
    assert_eq!(status, 503);
    assert!(v["error"].as_str().unwrap().contains("postgres"), "{v}");
    // Everything that does not need the store is untouched.
    assert_eq!(ask(&s, "GET", "/api/health", None).0, 200);
    let (status, _, v, _) = ask(&s, "GET", "/api/analysis?t_h=650", None);
    assert_eq!(status, 200);
    assert_eq!(v["running"], true);
    let (status, page, _) = s.get(&format!("/c/{id}"));
    assert_eq!(status, 503);
    assert!(page.contains("cannot be read right now"), "{page}");

    drop(restart);
    // Back without a restart of the server: the pool reconnects.
    let t = Instant::now();
    while ask(&s, "GET", "/api/ready", None).0 != 200 {
        assert!(t.elapsed() < Duration::from_secs(20), "ready again");
        std::thread::sleep(Duration::from_millis(200));
    }
    let (status, _, v, _) = ask(&s, "GET", &format!("/api/configs/{id}"), None);
    assert_eq!(status, 200, "{v}");
    assert_eq!(v["params"]["t_h"], 650.0);
    assert_eq!(ask(&s, "POST", "/api/configs", Some(&config)).0, 201);
}

/// A tmpfs of `size` mounted at a fresh folder, unmounted when dropped (and the folder then
/// removed, with the temporary folder it is in); `None` where this test may not mount (not
/// root, or no tmpfs).
struct SmallDisk(std::path::PathBuf, #[allow(dead_code)] common::TempDir);

impl SmallDisk {
    fn mount(size: &str) -> Option<SmallDisk> {
        let tmp = common::TempDir::new();
        let dir = tmp.path().join("small-disk");
        std::fs::create_dir_all(&dir).ok()?;
        let ok = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(&dir)
            .status()
            .ok()?
            .success();
        ok.then_some(SmallDisk(dir, tmp))
    }
}

impl Drop for SmallDisk {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

/// Writes zeros into `path` until the disk refuses.
fn fill(path: &std::path::Path) {
    use std::io::Write;
    let mut f = std::fs::File::create(path).unwrap();
    let chunk = vec![0u8; 64 * 1024];
    while f.write_all(&chunk).is_ok() {}
    let _ = f.sync_all();
}

#[test]
fn a_full_disk_makes_the_server_not_ready_and_saves_a_json_503_until_there_is_room() {
    let Some(disk) = SmallDisk::mount("2m") else {
        eprintln!("skipped: cannot mount a tmpfs here (the test needs root)");
        return;
    };
    let s = Server::start_with(&disk.0.join("store.db").to_string_lossy());
    let config = json!({"name": "a full disk", "params": {}});
    assert_eq!(ask(&s, "POST", "/api/configs", Some(&config)).0, 201);
    assert_eq!(ask(&s, "GET", "/api/ready", None).0, 200);
    let filler = disk.0.join("filler");
    fill(&filler);
    let (status, retry, v, _) = ask(&s, "GET", "/api/ready", None);
    assert_eq!(status, 503, "{v}");
    assert!(retry.is_some());
    let error = v["error"].as_str().unwrap();
    assert!(
        error.contains("sqlite") && error.contains("full"),
        "{error}"
    );
    is_unavailable(
        "a save on a full disk",
        ask(&s, "POST", "/api/configs", Some(&config)),
    );
    // Liveness does not ask the store; the analysis does not need it.
    assert_eq!(ask(&s, "GET", "/api/health", None).0, 200);
    assert_eq!(ask(&s, "GET", "/api/analysis", None).0, 200);
    std::fs::remove_file(&filler).unwrap();
    assert_eq!(ask(&s, "GET", "/api/ready", None).0, 200);
    assert_eq!(ask(&s, "POST", "/api/configs", Some(&config)).0, 201);
    drop(s);
}
