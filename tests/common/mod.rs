//! A real server for the integration tests: the built binary, bound to 127.0.0.1:0, its URL read
//! from the line it prints; killed when the handle drops.

#![allow(dead_code)]

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::Duration;

pub struct Server {
    pub url: String,
    child: Child,
    /// The folder of the server's own SQLite file, removed after the server is killed.
    _dir: Option<TempDb>,
}

/// A fresh folder under the system's temporary folder, removed with all it holds when dropped —
/// also when the test fails, as unwinding drops it. Named `stirling-lab-test-<pid>-<n>`.
pub struct TempDir(PathBuf);

impl TempDir {
    pub fn new() -> TempDir {
        use std::sync::atomic::{AtomicUsize, Ordering};
        static N: AtomicUsize = AtomicUsize::new(0);
        let dir = std::env::temp_dir().join(format!(
            "stirling-lab-test-{}-{}",
            std::process::id(),
            N.fetch_add(1, Ordering::SeqCst)
        ));
        std::fs::create_dir_all(&dir).expect("the temporary folder is writable");
        TempDir(dir)
    }

    pub fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A SQLite file path in a fresh temporary folder, which goes when this is dropped: keep it for
/// as long as a server uses the file.
pub struct TempDb {
    dir: TempDir,
    path: String,
}

impl TempDb {
    pub fn dir(&self) -> &Path {
        self.dir.path()
    }
}

impl std::ops::Deref for TempDb {
    type Target = str;
    fn deref(&self) -> &str {
        &self.path
    }
}

impl std::fmt::Display for TempDb {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.path)
    }
}

/// A fresh SQLite file path under the system's temporary folder.
pub fn temp_db() -> TempDb {
    let dir = TempDir::new();
    let path = dir.path().join("test.db").to_string_lossy().into_owned();
    TempDb { dir, path }
}

impl Server {
    /// A server on a fresh SQLite file, removed with the server. Its request limit is three
    /// times the default: a debug build computes some thirty times slower than the release one,
    /// and a test's heavy request (a default load sweep, 8 s here) must not meet the limit when
    /// other tests share the two cores. The limit itself is tested with its own flag.
    pub fn start() -> Server {
        Server::start_flags(&["--request-timeout-secs", "30"])
    }

    /// A server on a fresh SQLite file (removed with the server) with extra `serve` flags.
    pub fn start_flags(extra: &[&str]) -> Server {
        let db = temp_db();
        let mut s = Server::start_args(&db, extra);
        s._dir = Some(db);
        s
    }

    /// A server on the given store (a SQLite path or a postgres:// URL).
    pub fn start_with(db: &str) -> Server {
        Server::start_args(db, &[])
    }

    /// A server on the given store with extra `serve` flags.
    pub fn start_args(db: &str, extra: &[&str]) -> Server {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_stirling-lab"));
        cmd.args(["serve", "--addr", "127.0.0.1:0", "--db", db])
            .args(extra);
        Server::start_command(cmd)
    }

    /// Starts `cmd` (a `serve` command line, perhaps run as another user) and reads its URL.
    pub fn start_command(mut cmd: Command) -> Server {
        let mut child = cmd
            .env("RUST_LOG", "warn")
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("the server binary starts");
        let stdout = child.stdout.take().expect("stdout is piped");
        let mut line = String::new();
        BufReader::new(stdout)
            .read_line(&mut line)
            .expect("the server prints its URL");
        let url = line
            .trim()
            .rsplit(' ')
            .next()
            .expect("a URL at the end of the line")
            .to_string();
        assert!(
            url.starts_with("http://127.0.0.1:"),
            "unexpected line {line:?}"
        );
        Server {
            url,
            child,
            _dir: None,
        }
    }

    pub fn agent(&self) -> ureq::Agent {
        ureq::Agent::config_builder()
            .http_status_as_error(false)
            .timeout_global(Some(Duration::from_secs(60)))
            .build()
            .into()
    }

    pub fn get(&self, path: &str) -> (u16, String, ureq::http::HeaderMap) {
        let mut res = self
            .agent()
            .get(&format!("{}{path}", self.url))
            .call()
            .expect("the request completes");
        let status = res.status().as_u16();
        let headers = res.headers().clone();
        let body = res.body_mut().read_to_string().expect("a text body");
        (status, body, headers)
    }

    pub fn get_json(&self, path: &str) -> (u16, serde_json::Value) {
        let (status, body, _) = self.get(path);
        (status, serde_json::from_str(&body).expect("a JSON body"))
    }

    pub fn post_raw(&self, path: &str, body: &str) -> (u16, serde_json::Value) {
        let mut res = self
            .agent()
            .post(&format!("{}{path}", self.url))
            .header("content-type", "application/json")
            .send(body)
            .expect("the request completes");
        let status = res.status().as_u16();
        let text = res.body_mut().read_to_string().expect("a text body");
        (status, serde_json::from_str(&text).expect("a JSON body"))
    }

    pub fn post_json(&self, path: &str, body: &serde_json::Value) -> (u16, serde_json::Value) {
        self.post_raw(path, &body.to_string())
    }
}

impl Server {
    /// kill -9: no shutdown, no flush, nothing.
    pub fn kill_hard(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }

    /// The server's process id.
    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// CPU time the server has used so far (user and system), from /proc.
    pub fn cpu_time(&self) -> Duration {
        let stat = std::fs::read_to_string(format!("/proc/{}/stat", self.pid())).expect("/proc");
        // Fields after the command name (which is in parentheses): utime and stime are 12 and 13.
        let rest = &stat[stat.rfind(')').expect("a stat line") + 2..];
        let f: Vec<u64> = rest
            .split_whitespace()
            .map(|x| x.parse().unwrap_or(0))
            .collect();
        let ticks = f[11] + f[12];
        Duration::from_millis(ticks * 10) // USER_HZ = 100 on Linux
    }

    /// SIGTERM, as an orchestrator stops a container.
    pub fn terminate(&self) {
        let status = Command::new("kill")
            .args(["-TERM", &self.child.id().to_string()])
            .status()
            .expect("kill runs");
        assert!(status.success());
    }

    /// Waits for the process to exit, at most `secs` seconds; its exit status.
    pub fn wait_exit(&mut self, secs: u64) -> Option<std::process::ExitStatus> {
        let deadline = std::time::Instant::now() + Duration::from_secs(secs);
        while std::time::Instant::now() < deadline {
            if let Ok(Some(status)) = self.child.try_wait() {
                return Some(status);
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        None
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// One answered save: its status, and (id, body) when it was a 201.
pub type Answer = (u16, Option<(String, serde_json::Value)>);

/// `workers` threads saving configurations as fast as the server answers, `per_worker` each (or
/// until the server stops answering); with `analyse`, each save is followed by a full analysis.
/// Every answer arrives on the channel; the threads end when the server is gone.
pub fn save_load(
    server: &Server,
    workers: usize,
    per_worker: usize,
    analyse: bool,
    body: fn(usize, usize) -> serde_json::Value,
) -> (
    std::sync::mpsc::Receiver<Answer>,
    Vec<std::thread::JoinHandle<()>>,
) {
    let (tx, rx) = std::sync::mpsc::channel::<Answer>();
    let handles = (0..workers)
        .map(|w| {
            let (agent, url, tx) = (server.agent(), server.url.clone(), tx.clone());
            std::thread::spawn(move || {
                for i in 0..per_worker {
                    let sent = body(w, i);
                    let Ok(mut res) = agent
                        .post(&format!("{url}/api/configs"))
                        .header("content-type", "application/json")
                        .send(sent.to_string())
                    else {
                        return; // refused or reset: the server is gone
                    };
                    let status = res.status().as_u16();
                    let saved = (status == 201).then(|| {
                        let text = res.body_mut().read_to_string().unwrap_or_default();
                        let v: serde_json::Value = serde_json::from_str(&text).unwrap_or_default();
                        (v["id"].as_str().unwrap_or_default().to_string(), sent)
                    });
                    if tx.send((status, saved)).is_err() {
                        return;
                    }
                    if analyse {
                        let _ = agent
                            .get(&format!("{url}/api/analysis?b_p={}", 0.1 + i as f64 * 1e-3))
                            .call();
                    }
                }
            })
        })
        .collect();
    (rx, handles)
}

/// Every acknowledged save reads back from `server` with the name it was saved under.
pub fn assert_all_stored(server: &Server, acked: &[(String, serde_json::Value)]) {
    for (id, body) in acked {
        let (status, c) = server.get_json(&format!("/api/configs/{id}"));
        assert_eq!(status, 200, "acknowledged save {id} lost");
        assert_eq!(c["name"], body["name"]);
        assert_eq!(c["note"], body.get("note").cloned().unwrap_or_default());
        assert_eq!(c["params"]["b"], body["params"]["b"]);
    }
}

/// The field names of an API error body, in the order given.
pub fn fields(v: &serde_json::Value) -> Vec<String> {
    v["fields"]
        .as_array()
        .expect("fields is a list")
        .iter()
        .map(|f| f["field"].as_str().expect("a field name").to_string())
        .collect()
}

/// The throw-away PostgreSQL's URL (`scripts/with-postgres`), or `None` outside it — where CI is
/// set, its absence fails the test instead.
#[allow(dead_code)]
pub fn pg_url() -> Option<String> {
    let url = std::env::var("STIRLING_TEST_PG_URL").ok();
    if url.is_none() {
        assert!(
            std::env::var("CI").is_err(),
            "CI must set STIRLING_TEST_PG_URL"
        );
        eprintln!("STIRLING_TEST_PG_URL not set: PostgreSQL not tested in this run");
    }
    url
}
