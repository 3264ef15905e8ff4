//! The web UI in a real headless Chromium, driven by playwright-core
//! (`crates/web/browser/session.mjs`): start from the case study, type a preference, run the
//! next round, check that the charts changed and the preference is in every breakdown, compare,
//! pick, download. Screenshots go to `target/browser-screenshots/`.
//!
//! Needs Debian's `chromium` and `npm ci --prefix crates/web/browser` (`.ci/run` does both).
//! Outside CI, a machine without them skips with a message; in CI (`CI` set) it fails.

mod web_support;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use web_support::{Serve, QUICK};

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn chromium() -> Option<PathBuf> {
    match std::env::var_os("PREFSCHED_CHROMIUM") {
        Some(p) => Some(PathBuf::from(p)),
        None => ["/usr/bin/chromium", "/usr/bin/chromium-browser"]
            .into_iter()
            .map(PathBuf::from)
            .find(|p| p.exists()),
    }
    .filter(|p| p.exists())
}

/// What is missing to run the test, in words.
fn missing(browser_dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    if chromium().is_none() {
        out.push("Chromium (apt-get install chromium)".to_string());
    }
    let node = Command::new("node").arg("--version").output();
    if !node.is_ok_and(|o| o.status.success()) {
        out.push("Node.js (node)".to_string());
    }
    if !browser_dir.join("node_modules/playwright-core").is_dir() {
        out.push("playwright-core (npm ci --prefix crates/web/browser)".to_string());
    }
    out
}

#[test]
fn a_person_shapes_a_schedule_in_headless_chromium() {
    let browser_dir = workspace().join("crates/web/browser");
    let missing = missing(&browser_dir);
    let in_ci = std::env::var_os("CI").is_some_and(|v| !v.is_empty());
    if !missing.is_empty() {
        assert!(
            !in_ci,
            "the browser test must run in CI, but these are missing: {}",
            missing.join(", ")
        );
        eprintln!(
            "skipping the browser test: missing {} (.ci/run installs them)",
            missing.join(", ")
        );
        return;
    }
    let shots = workspace().join("target/browser-screenshots");
    let _ = std::fs::remove_dir_all(&shots);
    std::fs::create_dir_all(&shots).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let srv = Serve::start(&dir.path().join("sessions.db"), &QUICK);

    let mut child = Command::new("node")
        .arg(browser_dir.join("session.mjs"))
        .current_dir(&browser_dir)
        .env("PREFSCHED_URL", &srv.base)
        .env("CHROMIUM", chromium().unwrap())
        .env("OUT", &shots)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("node starts");
    // A watchdog: the script has its own time-outs, this catches a hung browser.
    let t = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if t.elapsed() > Duration::from_secs(400) {
            let _ = child.kill();
            break;
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    let out = child.wait_with_output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    println!("{stdout}");
    assert!(
        out.status.success(),
        "the browser session failed ({:?}):\n{stdout}\n{stderr}",
        out.status
    );
    for step in [
        "ok: broken upload explained",
        "ok: one lane per agent",
        "ok: unintelligible sentence explained",
        "ok: the Gantt charts changed",
        "ok: the preference shows in every cost breakdown",
        "ok: two plans side by side",
        "ok: downloaded schedule: 44 tasks",
        "ok: downloaded SVG chart",
    ] {
        assert!(stdout.contains(step), "missing {step:?}:\n{stdout}");
    }
    for shot in [
        "03-round-0.png",
        "06-round-1.png",
        "07-scatter.png",
        "09-picked.png",
    ] {
        let len = std::fs::metadata(shots.join(shot)).map_or(0, |m| m.len());
        assert!(len > 10_000, "{shot}: {len} bytes");
    }
}
