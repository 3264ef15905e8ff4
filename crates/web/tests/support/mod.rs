//! A server on a temporary database and a loopback port; the HTTP client for it is
//! `prefsched_testkit::http`'s (a `TestServer` derefs to it).
#![allow(dead_code, reason = "each test binary uses a part of the helpers")]

use std::time::Duration;

use prefsched_plan::Limit;
use prefsched_session::Settings;
#[allow(unused_imports, reason = "each test binary uses a part of the helpers")]
pub(crate) use prefsched_testkit::http::{count, section, session_of, Client, Reply};
use prefsched_web::{Server, WebConfig};

/// Small deterministic settings: a round of the case study takes well under a second.
pub(crate) fn quick_settings() -> Settings {
    Settings {
        k: 2,
        round_limit: Limit::Deterministic(0.03),
        seed_limit: Limit::Deterministic(0.15),
        shown: 5,
        ..Settings::default()
    }
}

/// A running server; stops when dropped.
pub(crate) struct TestServer {
    pub http: Client,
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
pub(crate) fn start_with(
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
        http: Client::new(base),
        dir,
        runtime: Some(runtime),
    }
}

pub(crate) fn start() -> TestServer {
    start_with(quick_settings(), 2, |_| {})
}

impl std::ops::Deref for TestServer {
    type Target = Client;

    fn deref(&self) -> &Client {
        &self.http
    }
}
