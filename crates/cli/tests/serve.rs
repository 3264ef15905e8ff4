//! `prefsched serve` survives kill -9: every answered step of a session is in the database, a
//! round cut off mid-solve leaves nothing half-stored, and the next round continues from the
//! stored ones.

mod web_support;

use web_support::{Serve, QUICK};

#[test]
fn sessions_survive_kill_9_and_continue() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("sessions.db");

    // Run 1: round 0, a confirmed preference, a pending one; then kill -9.
    let srv = Serve::start(&db, &QUICK);
    let a = srv.create_case_study();
    srv.wait_rounds(a, 1);
    let r = srv.post(
        &format!("/sessions/{a}/say"),
        &[("sentence", "Finish assembly red as soon as possible.")],
    );
    assert_eq!(r.status, 303);
    let r = srv.post(
        &format!("/sessions/{a}/answer"),
        &[("utterance", "0"), ("action", "confirm"), ("weight", "4")],
    );
    assert_eq!(r.status, 303);
    srv.post(
        &format!("/sessions/{a}/say"),
        &[("sentence", "Let me do all my inspections in one go")],
    );
    srv.kill9();

    // Run 2, with long rounds: the session is there; a new session is killed mid-round.
    let srv = Serve::start(&db, &["--k", "100", "--round-dtime", "0.5"]);
    let index = srv.get("/");
    assert_eq!(index.status, 200);
    let index = index.body;
    assert!(index.contains(&format!("/sessions/{a}\"")), "{index}");
    let s = srv.status(a);
    assert_eq!(
        (s["rounds"].as_u64(), s["preferences"].as_u64()),
        (Some(1), Some(1))
    );
    let page = srv.get(&format!("/sessions/{a}")).body;
    let prefs = prefsched_testkit::http::section(&page, r#"<ul id="prefs">"#, "</ul>");
    assert!(
        prefs.contains(r#"value="4">"#),
        "the confirmed preference: {prefs}"
    );
    assert!(
        page.contains("You said: “Let me do all my inspections in one go”"),
        "the pending one"
    );
    let b = srv.create_case_study();
    let t = std::time::Instant::now();
    while srv.status(b)["done"].as_u64().unwrap() < 1 {
        assert!(t.elapsed() < std::time::Duration::from_secs(120));
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    assert!(
        srv.status(b)["running"].as_bool().unwrap(),
        "killed mid-round"
    );
    srv.kill9();

    // Run 3: the cut-off round left nothing; session a continues with its preferences.
    let srv = Serve::start(&db, &QUICK);
    let s = srv.status(b);
    assert_eq!(s["rounds"], 0, "{s}");
    assert_eq!(s["running"], false);
    let page = srv.get(&format!("/sessions/{b}"));
    assert_eq!(page.status, 200);
    assert!(page.body.contains("No round has run yet"));
    let r = srv.post(
        &format!("/sessions/{a}/answer"),
        &[("utterance", "1"), ("action", "confirm")],
    );
    assert_eq!(r.status, 303);
    let r = srv.post(&format!("/sessions/{a}/rounds"), &[]);
    assert_eq!(r.status, 303);
    srv.wait_rounds(a, 2);
    let export = srv.get(&format!("/sessions/{a}/export.json")).json();
    let rounds = export["rounds"].as_array().unwrap();
    assert_eq!(rounds.len(), 2);
    let in_force = rounds[1]["preferences"].as_array().unwrap();
    assert_eq!(in_force.len(), 2, "{}", rounds[1]);
    assert!(in_force[0]["echo"]
        .as_str()
        .unwrap()
        .contains("assembly = red"));
    assert!(in_force[0]["echo"].as_str().unwrap().contains("weight 4"));
    // Round 1 ran with the settings the session was created with (small k), not the server's.
    assert_eq!(rounds[1]["settings"]["k"], 2, "{}", rounds[1]["settings"]);
}

#[test]
fn a_file_that_is_not_a_session_database_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("notes.txt");
    let notes = "these are my notes, not a database\n".repeat(200);
    std::fs::write(&db, &notes).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_prefsched"))
        .args(["serve", "--port", "0", "--db"])
        .arg(&db)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("notes.txt") && err.contains("not a prefsched session database"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_to_string(&db).unwrap(),
        notes,
        "the file is left alone"
    );
}
