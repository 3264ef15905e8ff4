//! A server on a temporary database and a loopback port, and a small HTTP client for it.
#![allow(dead_code)]

use std::time::{Duration, Instant};

use prefsched_plan::Limit;
use prefsched_session::Settings;
use prefsched_web::{Server, WebConfig};
use serde_json::Value;

/// Small deterministic settings: a round of the case study takes well under a second.
pub fn quick_settings() -> Settings {
    Settings {
        k: 2,
        round_limit: Limit::Deterministic(0.03),
        seed_limit: Limit::Deterministic(0.15),
        shown: 5,
        ..Settings::default()
    }
}

/// A running server; stops when dropped.
pub struct TestServer {
    pub base: String,
    pub dir: tempfile::TempDir,
    runtime: Option<tokio::runtime::Runtime>,
}

impl Drop for TestServer {
    fn drop(&mut self) {
        if let Some(rt) = self.runtime.take() {
            rt.shutdown_timeout(Duration::from_secs(5));
        }
    }
}

/// Start a server with `settings` for new sessions and `workers` solves at once; `tweak`
/// changes the rest of the configuration.
pub fn start_with(
    settings: Settings,
    workers: usize,
    tweak: impl FnOnce(&mut WebConfig),
) -> TestServer {
    let dir = tempfile::tempdir().unwrap();
    let mut config = WebConfig::new(dir.path().join("sessions.db"), 0);
    config.settings = settings;
    config.workers = workers;
    config.llm = Err("no language model in this test".into());
    tweak(&mut config);
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .unwrap();
    let server = runtime.block_on(Server::bind(config)).unwrap();
    let base = format!("http://{}", server.addr());
    runtime.spawn(server.run());
    TestServer {
        base,
        dir,
        runtime: Some(runtime),
    }
}

pub fn start() -> TestServer {
    start_with(quick_settings(), 2, |_| {})
}

/// A response: status, headers we look at, body.
pub struct Reply {
    pub status: u16,
    pub location: Option<String>,
    pub content_type: String,
    pub disposition: Option<String>,
    pub body: String,
}

impl Reply {
    pub fn json(&self) -> Value {
        serde_json::from_str(&self.body).unwrap_or_else(|e| panic!("not JSON ({e}): {}", self.body))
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

fn reply(mut r: ureq::http::Response<ureq::Body>) -> Reply {
    let header = |k: &str| {
        r.headers()
            .get(k)
            .and_then(|v| v.to_str().ok())
            .map(str::to_string)
    };
    let (location, content_type, disposition) = (
        header("location"),
        header("content-type").unwrap_or_default(),
        header("content-disposition"),
    );
    Reply {
        status: r.status().as_u16(),
        location,
        content_type,
        disposition,
        body: r.body_mut().read_to_string().unwrap(),
    }
}

impl TestServer {
    pub fn url(&self, path: &str) -> String {
        format!("{}{path}", self.base)
    }

    pub fn get(&self, path: &str) -> Reply {
        reply(agent().get(&self.url(path)).call().unwrap())
    }

    pub fn post(&self, path: &str, form: &[(&str, &str)]) -> Reply {
        reply(
            agent()
                .post(&self.url(path))
                .send_form(form.iter().copied())
                .unwrap(),
        )
    }

    /// POST a raw body with a content type.
    pub fn post_raw(&self, path: &str, content_type: &str, body: Vec<u8>) -> Reply {
        reply(
            agent()
                .post(&self.url(path))
                .header("Content-Type", content_type)
                .send(&body[..])
                .unwrap(),
        )
    }

    /// Upload `text` as the instance file `name`.
    pub fn upload(&self, name: &str, text: &str) -> Reply {
        let boundary = "prefsched-test-boundary";
        let body = format!(
            "--{boundary}\r\nContent-Disposition: form-data; name=\"instance\"; filename=\"{name}\"\r\nContent-Type: application/json\r\n\r\n{text}\r\n--{boundary}--\r\n"
        );
        self.post_raw(
            "/sessions/upload",
            &format!("multipart/form-data; boundary={boundary}"),
            body.into_bytes(),
        )
    }

    /// Create a session on the case study; its id.
    pub fn create_case_study(&self) -> i64 {
        let r = self.post("/sessions/case-study", &[]);
        assert_eq!(r.status, 303, "{}", r.body);
        session_of(r.location.as_deref().unwrap())
    }

    pub fn status(&self, id: i64) -> Value {
        let r = self.get(&format!("/sessions/{id}/status"));
        assert_eq!(r.status, 200, "{}", r.body);
        r.json()
    }

    /// Wait until session `id` has `rounds` rounds stored and none running.
    pub fn wait_rounds(&self, id: i64, rounds: u64) -> Value {
        let t = Instant::now();
        loop {
            let s = self.status(id);
            assert!(s["failure"].is_null(), "session {id}: {s}");
            if !s["running"].as_bool().unwrap() && s["rounds"].as_u64() == Some(rounds) {
                return s;
            }
            assert!(
                t.elapsed() < Duration::from_secs(300),
                "session {id}: no round {rounds} after 300 s: {s}"
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    }
}

/// The session id of a `/sessions/N…` location.
pub fn session_of(location: &str) -> i64 {
    let rest = location
        .rsplit_once("/sessions/")
        .map(|(_, r)| r)
        .unwrap_or_else(|| panic!("not a session location: {location}"));
    rest.split(['/', '?'])
        .next()
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("not a session location: {location}"))
}

/// How often `needle` occurs in `hay`.
pub fn count(hay: &str, needle: &str) -> usize {
    hay.matches(needle).count()
}
