//! `prefsched serve` as a child process on a temporary database, and a small HTTP client.
#![allow(dead_code)]

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use serde_json::Value;

/// Small deterministic limits: a round of the case study takes about a second.
pub const QUICK: [&str; 6] = ["--k", "2", "--round-dtime", "0.03", "--shown", "4"];

/// A running `prefsched serve`; killed (SIGKILL) when dropped.
pub struct Serve {
    child: Child,
    pub base: String,
}

impl Serve {
    /// Start on `db` with `extra` arguments; waits for the "serving http://…" line.
    pub fn start(db: &Path, extra: &[&str]) -> Serve {
        let mut child = Command::new(env!("CARGO_BIN_EXE_prefsched"))
            .args(["serve", "--port", "0", "--db"])
            .arg(db)
            .args(extra)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .spawn()
            .expect("prefsched serve starts");
        let stdout = child.stdout.take().unwrap();
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines().map_while(Result::ok) {
                let _ = tx.send(line);
            }
        });
        let line = rx
            .recv_timeout(Duration::from_secs(60))
            .expect("prefsched serve prints its address");
        let base = line
            .split_whitespace()
            .find(|w| w.starts_with("http://127.0.0.1:"))
            .unwrap_or_else(|| panic!("no address in {line:?}"))
            .to_string();
        Serve { child, base }
    }

    /// kill -9: no chance to clean up.
    pub fn kill9(mut self) {
        self.child.kill().unwrap();
        self.child.wait().unwrap();
    }

    pub fn url(&self, path: &str) -> String {
        format!("{}{path}", self.base)
    }

    pub fn get(&self, path: &str) -> (u16, String) {
        reply(agent().get(&self.url(path)).call().unwrap())
    }

    /// POST a form: status and the redirect location (or the body).
    pub fn post(&self, path: &str, form: &[(&str, &str)]) -> (u16, String) {
        let mut r = agent()
            .post(&self.url(path))
            .send_form(form.iter().copied())
            .unwrap();
        let status = r.status().as_u16();
        let loc = r
            .headers()
            .get("location")
            .and_then(|v| v.to_str().ok())
            .map(str::to_string);
        match loc {
            Some(l) => (status, l),
            None => (status, r.body_mut().read_to_string().unwrap()),
        }
    }

    pub fn status(&self, id: i64) -> Value {
        let (code, body) = self.get(&format!("/sessions/{id}/status"));
        assert_eq!(code, 200, "{body}");
        serde_json::from_str(&body).unwrap()
    }

    /// Wait until session `id` has `rounds` rounds and none running.
    pub fn wait_rounds(&self, id: i64, rounds: u64) -> Value {
        let t = Instant::now();
        loop {
            let s = self.status(id);
            assert!(s["failure"].is_null(), "session {id}: {s}");
            if !s["running"].as_bool().unwrap() && s["rounds"].as_u64() == Some(rounds) {
                return s;
            }
            assert!(t.elapsed() < Duration::from_secs(300), "session {id}: {s}");
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    /// Create a session on the case study; its id.
    pub fn create_case_study(&self) -> i64 {
        let (code, loc) = self.post("/sessions/case-study", &[]);
        assert_eq!(code, 303, "{loc}");
        loc.rsplit('/').next().unwrap().parse().unwrap()
    }
}

impl Drop for Serve {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn agent() -> ureq::Agent {
    ureq::Agent::config_builder()
        .http_status_as_error(false)
        .max_redirects(0)
        .timeout_global(Some(Duration::from_secs(60)))
        .build()
        .new_agent()
}

fn reply(mut r: ureq::http::Response<ureq::Body>) -> (u16, String) {
    (r.status().as_u16(), r.body_mut().read_to_string().unwrap())
}
