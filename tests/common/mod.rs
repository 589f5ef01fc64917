//! A real server for the integration tests: the built binary, bound to 127.0.0.1:0, its URL read
//! from the line it prints; killed when the handle drops.

#![allow(dead_code)]

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::time::Duration;

pub struct Server {
    pub url: String,
    child: Child,
}

/// A fresh SQLite file path under the system's temporary folder.
pub fn temp_db() -> String {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static N: AtomicUsize = AtomicUsize::new(0);
    let dir = std::env::temp_dir().join(format!(
        "stirling-lab-test-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::SeqCst)
    ));
    dir.join("test.db").to_string_lossy().into_owned()
}

impl Server {
    /// A server on a fresh SQLite file.
    pub fn start() -> Server {
        Server::start_with(&temp_db())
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
        Server { url, child }
    }

    pub fn agent(&self) -> ureq::Agent {
        ureq::Agent::config_builder()
            .http_status_as_error(false)
            .timeout_global(Some(Duration::from_secs(30)))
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
