//! `prefsched serve` as a child process on a temporary database; the HTTP client for it is
//! `prefsched_testkit::http`'s (a `Serve` derefs to it).
#![allow(dead_code, reason = "each test binary uses a part of the helpers")]

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::Duration;

pub(crate) use prefsched_testkit::http::Client;

/// Small deterministic limits: a round of the case study takes about a second.
pub(crate) const QUICK: [&str; 6] = ["--k", "2", "--round-dtime", "0.03", "--shown", "4"];

/// A running `prefsched serve`; killed (SIGKILL) when dropped.
pub(crate) struct Serve {
    child: Child,
    pub http: Client,
}

impl Serve {
    /// Start on `db` with `extra` arguments; waits for the "serving http://…" line.
    pub(crate) fn start(db: &Path, extra: &[&str]) -> Serve {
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
        Serve {
            child,
            http: Client::new(base),
        }
    }

    /// kill -9: no chance to clean up.
    pub(crate) fn kill9(mut self) {
        self.child.kill().unwrap();
        self.child.wait().unwrap();
    }
}

impl std::ops::Deref for Serve {
    type Target = Client;

    fn deref(&self) -> &Client {
        &self.http
    }
}

impl Drop for Serve {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}
