//! Load test (loopback only, bounded): 20 people at once, each doing two rounds of the case
//! study through the HTTP forms with small deterministic limits; afterwards every round, every
//! utterance, every preference and every pick is in the database.

mod support;

use std::time::{Duration, Instant};

use support::{count, quick_settings, start_with, TestServer};

const SESSIONS: usize = 20;

/// One person's session; returns its id and the page load times seen meanwhile.
fn person(srv: &TestServer, n: usize) -> (i64, Vec<Duration>) {
    let mut pages = Vec::new();
    let mut page = |path: &str| {
        let t = Instant::now();
        let r = srv.get(path);
        pages.push(t.elapsed());
        assert_eq!(r.status, 200, "{path}: {}", r.body);
        r.body
    };
    let id = srv.create_case_study();
    page(&format!("/sessions/{id}"));
    srv.wait_rounds(id, 1);
    page(&format!("/sessions/{id}"));
    // Each person gives the first preference its own weight, so mix-ups would show.
    let weight = (n % 5 + 1).to_string();
    let r = srv.post(
        &format!("/sessions/{id}/say"),
        &[("sentence", "Finish assembly red as soon as possible.")],
    );
    assert_eq!(r.status, 303, "{}", r.body);
    let r = srv.post(
        &format!("/sessions/{id}/answer"),
        &[
            ("utterance", "0"),
            ("action", "confirm"),
            ("weight", &weight),
        ],
    );
    assert_eq!(r.status, 303, "{}", r.body);
    let r = srv.post(&format!("/sessions/{id}/rounds"), &[]);
    assert_eq!(r.status, 303, "{}", r.body);
    page(&format!("/sessions/{id}"));
    srv.wait_rounds(id, 2);
    let body = page(&format!("/sessions/{id}"));
    assert!(body.contains(r#"data-round="1""#));
    let plan = body
        .split(r#"<div class="plan" data-plan=""#)
        .nth(1)
        .and_then(|s| s.split('"').next())
        .unwrap()
        .to_string();
    let r = srv.post(
        &format!("/sessions/{id}/say"),
        &[("sentence", "Let me do all my inspections in one go")],
    );
    assert_eq!(r.status, 303, "{}", r.body);
    let r = srv.post(
        &format!("/sessions/{id}/answer"),
        &[("utterance", "1"), ("action", "confirm")],
    );
    assert_eq!(r.status, 303, "{}", r.body);
    let r = srv.post(
        &format!("/sessions/{id}/pick"),
        &[("round", "1"), ("plan", &plan)],
    );
    assert_eq!(r.status, 303, "{}", r.body);
    (id, pages)
}

#[test]
fn twenty_concurrent_sessions_lose_no_data() {
    // A few aimed solves per round: they run too, concurrently, without making the test long.
    let settings = prefsched_session::Settings {
        aim: 4,
        ..quick_settings()
    };
    let srv = start_with(settings, 2, |_| {});
    let t = Instant::now();
    let results: Vec<(usize, i64, Vec<Duration>)> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..SESSIONS)
            .map(|n| {
                let srv = &srv;
                scope.spawn(move || {
                    let (id, pages) = person(srv, n);
                    (n, id, pages)
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let wall = t.elapsed();

    let mut ids: Vec<i64> = results.iter().map(|r| r.1).collect();
    ids.sort_unstable();
    ids.dedup();
    assert_eq!(
        ids.len(),
        SESSIONS,
        "every person got a session of their own"
    );
    for (n, id, _) in &results {
        let export = srv.get(&format!("/sessions/{id}/export.json")).json();
        let rounds = export["rounds"].as_array().unwrap();
        assert_eq!(rounds.len(), 2, "session {id}: rounds");
        assert_eq!(rounds[0]["preferences"].as_array().unwrap().len(), 0);
        let in_force = rounds[1]["preferences"].as_array().unwrap();
        assert_eq!(in_force.len(), 1, "session {id}: round 1 in force");
        let weight = n % 5 + 1;
        assert!(
            in_force[0]["echo"]
                .as_str()
                .unwrap()
                .contains(&format!("weight {weight}")),
            "session {id}: {}",
            in_force[0]
        );
        for r in rounds {
            assert!(
                !r["shown"].as_array().unwrap().is_empty(),
                "session {id}: shown plans"
            );
            assert!(r["all"].as_array().unwrap().len() >= r["shown"].as_array().unwrap().len());
        }
        let utterances = export["utterances"].as_array().unwrap();
        assert_eq!(utterances.len(), 2, "session {id}: utterances");
        assert!(
            utterances.iter().all(|u| u["verdict"] == "accepted"),
            "session {id}"
        );
        let prefs = export["preferences"].as_array().unwrap();
        assert_eq!(prefs.len(), 2, "session {id}: preferences");
        assert!(prefs.iter().all(|p| p["active"] == true));
        assert_eq!(export["chosen"]["round"], 1, "session {id}: the pick");
        let s = srv.status(*id);
        assert!(s["failure"].is_null() && s["running"] == false, "{s}");
    }
    let index = srv.get("/");
    assert_eq!(count(&index.body, r#"<td><a href="/sessions/"#), SESSIONS);

    let mut pages: Vec<Duration> = results.iter().flat_map(|r| r.2.iter().copied()).collect();
    pages.sort_unstable();
    let p50 = pages[pages.len() / 2];
    let p95 = pages[pages.len() * 95 / 100];
    let max = pages[pages.len() - 1];
    println!(
        "load: {SESSIONS} sessions × 2 rounds in {:.1} s ({:.2} rounds/s); {} page loads during the load: p50 {:.0} ms, p95 {:.0} ms, max {:.0} ms",
        wall.as_secs_f64(),
        (2 * SESSIONS) as f64 / wall.as_secs_f64(),
        pages.len(),
        p50.as_secs_f64() * 1e3,
        p95.as_secs_f64() * 1e3,
        max.as_secs_f64() * 1e3,
    );
    // The wall time is reported above, not asserted (timings belong in benchmarks).
}
