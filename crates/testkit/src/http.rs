//! A small blocking HTTP client for tests of the web UI (in process, `prefsched_web::Server`,
//! or the `prefsched serve` binary): no redirects followed, every status is a reply.

use std::time::{Duration, Instant};

use serde_json::Value;

/// A response: status, the headers the tests look at, body.
#[derive(Debug)]
pub struct Reply {
    /// The HTTP status.
    pub status: u16,
    /// The `Location` header (redirects are not followed).
    pub location: Option<String>,
    /// The `Content-Type` header.
    pub content_type: String,
    /// The `Content-Disposition` header (downloads).
    pub disposition: Option<String>,
    /// The body as text.
    pub body: String,
}

impl Reply {
    /// The body as JSON.
    pub fn json(&self) -> Value {
        serde_json::from_str(&self.body).unwrap_or_else(|e| panic!("not JSON ({e}): {}", self.body))
    }
}

/// A client for the server at `base` (`http://127.0.0.1:PORT`).
#[derive(Clone, Debug)]
pub struct Client {
    /// `http://127.0.0.1:PORT`.
    pub base: String,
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

impl Client {
    /// A client for `base`.
    pub fn new(base: impl Into<String>) -> Client {
        Client { base: base.into() }
    }

    /// The full address of `path`.
    pub fn url(&self, path: &str) -> String {
        format!("{}{path}", self.base)
    }

    /// GET `path`.
    pub fn get(&self, path: &str) -> Reply {
        reply(agent().get(&self.url(path)).call().unwrap())
    }

    /// POST a form.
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

    /// `/sessions/{id}/status` as JSON.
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

/// The part of `hay` from the first `start` to the next `end` after it (both included); empty
/// when `start` is not there. For asserting on one part of a page.
pub fn section<'a>(hay: &'a str, start: &str, end: &str) -> &'a str {
    let Some(from) = hay.find(start) else {
        return "";
    };
    let rest = &hay[from..];
    let to = rest
        .find(end)
        .map_or(rest.len(), |i| (i + end.len()).min(rest.len()));
    &rest[..to]
}
