//! The web UI over HTTP, as a browser without JavaScript uses it: every form, every page, every
//! kind of bad input (a clear message on the page, never a 500, never a lost session), cancel,
//! and solves that do not block other sessions.

mod support;

use std::time::{Duration, Instant};

use prefsched_plan::Limit;
use prefsched_prefs::LlmConfig;
use support::{count, quick_settings, section, session_of, start, start_with};

const RED: &str = "Finish assembly red as soon as possible.";

#[test]
fn a_session_runs_rounds_with_a_confirmed_preference_and_ends_with_a_pick() {
    let srv = start();
    let index = srv.get("/");
    assert_eq!(index.status, 200);
    assert!(index.body.contains("id=\"start-case-study\""));
    assert!(index.body.contains("enctype=\"multipart/form-data\""));
    let js = srv.get("/app.js");
    assert!(js.content_type.starts_with("text/javascript") && js.body.contains("fetch("));

    let id = srv.create_case_study();
    srv.wait_rounds(id, 1);
    let page = srv.get(&format!("/sessions/{id}"));
    assert_eq!(page.status, 200);
    assert!(page.body.contains(r#"data-round="0""#));
    // Five shown plans, each a Gantt chart with one lane per agent and hover titles.
    assert_eq!(count(&page.body, r#"<div class="plan" data-plan="#), 5);
    assert!(
        count(&page.body, "<title>") >= 5 * 44,
        "hover titles on every task"
    );
    assert!(page.body.contains("red_s0_t0 (robot1): "));
    assert!(page.body.contains("assembly=red"));
    assert!(page.body.contains(r#"id="scatter""#) && page.body.contains("all plans ("));
    for external in [r#"src="http"#, r#"href="http"#, "url(http", "@import"] {
        assert!(
            !page.body.contains(external),
            "no external resources: {external}"
        );
    }

    // Say, see the echo, confirm with weight 3.
    let r = srv.post(
        &format!("/sessions/{id}/say"),
        &[("sentence", RED), ("translator", "offline")],
    );
    assert_eq!(r.status, 303, "{}", r.body);
    let page = srv.get(&format!("/sessions/{id}"));
    assert!(
        page.body.contains("I understood: tasks with assembly = red (11 tasks): finish as early as possible, weight 1, affects 11 tasks"),
        "{}",
        page.body
    );
    let r = srv.post(
        &format!("/sessions/{id}/answer"),
        &[("utterance", "0"), ("action", "confirm"), ("weight", "3")],
    );
    assert_eq!(r.status, 303, "{}", r.body);
    let page = srv.get(&format!("/sessions/{id}"));
    assert!(page.body.contains(r#"<ul id="prefs">"#));
    // No language model is set up in this test: it is offered disabled, saying why.
    assert!(page
        .body
        .contains(r#"<option value="llm" disabled title="the language model is not available: no language model in this test">"#));
    // The weight is said once, in its field (not again in a tag and in the echo).
    let prefs = section(&page.body, r#"<ul id="prefs">"#, "</ul>");
    let field = format!(
        r#"name="weight" min="1" max="{}" value="3">"#,
        prefsched_prefs::MAX_WEIGHT
    );
    assert!(prefs.contains(&field), "{prefs}");
    assert!(!prefs.contains("weight 3"), "{prefs}");
    assert!(!page.body.contains(r#"class="pending""#), "answered");

    // Edit the weight, then say and remove a second preference.
    let r = srv.post(
        &format!("/sessions/{id}/prefs/0"),
        &[("action", "save"), ("weight", "2")],
    );
    assert_eq!(r.status, 303, "{}", r.body);
    srv.post(
        &format!("/sessions/{id}/say"),
        &[("sentence", "Let me do all my inspections in one go")],
    );
    srv.post(
        &format!("/sessions/{id}/answer"),
        &[("utterance", "1"), ("action", "confirm")],
    );
    assert_eq!(srv.status(id)["preferences"], 2);
    let r = srv.post(&format!("/sessions/{id}/prefs/1"), &[("action", "remove")]);
    assert_eq!(r.status, 303, "{}", r.body);
    let page = srv.get(&format!("/sessions/{id}"));
    let prefs = section(&page.body, r#"<ul id="prefs">"#, "</ul>");
    assert!(prefs.contains(r#"value="2">"#), "{prefs}");
    assert_eq!(srv.status(id)["preferences"], 1);

    // The next round: the preference is in every breakdown, the plans moved.
    let r = srv.post(&format!("/sessions/{id}/rounds"), &[]);
    assert_eq!(r.status, 303);
    srv.wait_rounds(id, 2);
    let round1 = srv.get(&format!("/sessions/{id}"));
    assert!(round1.body.contains(r#"data-round="1""#));
    let breakdowns = count(&round1.body, r#"<table class="breakdown">"#);
    assert_eq!(breakdowns, 5);
    assert_eq!(
        count(&round1.body, "<td>P1 · tasks with assembly = red (11 tasks): finish as early as possible, weight 2 (best "),
        breakdowns
    );
    // Under each bar, what it is on that plan's chart.
    assert_eq!(
        count(
            &round1.body,
            r#"<div class="sat-note">tasks with assembly = red: the last ends at "#
        ),
        breakdowns
    );
    // Each card leads with the preference's satisfaction; the arithmetic sits behind details.
    assert_eq!(
        count(&round1.body, r#"<div class="sat-row" data-pref="0">"#),
        breakdowns
    );
    assert_eq!(
        count(
            &round1.body,
            r#"<details class="arithmetic"><summary>details</summary>"#
        ),
        breakdowns
    );
    let round0 = srv.get(&format!("/sessions/{id}?round=0"));
    assert!(round0.body.contains(r#"data-round="0""#));
    assert_ne!(
        charts(&round0.body),
        charts(&round1.body),
        "the Gantt charts changed"
    );

    // Views: colour by another feature, scatter over the preference and a feature.
    let v = srv.get(&format!(
        "/sessions/{id}?round=1&color=inspection&x=pref:0&y=end:assembly%3Dred"
    ));
    assert_eq!(v.status, 200);
    assert!(
        v.body.contains("inspection:</text>"),
        "legend of the colour feature"
    );
    // A soft preference's axis is its satisfaction in percent, not the solver's penalty, and
    // each shown plan's mark carries the number of its card.
    assert!(v.body.contains("P1 met (%): tasks with assembly = red"));
    assert!(!v.body.contains("penalty of P1"));
    // (Marks at one place share a label: "#1, #4".)
    assert!(v.body.contains(r#"class="mark-label""#));
    assert!(v.body.contains(">#1</text>") || v.body.contains(">#1, #"));
    assert!(v.body.contains("last end of assembly = red"));
    // Unknown view values fall back to the defaults.
    let v = srv.get(&format!("/sessions/{id}?round=9&color=nope&x=pref:7&y=%3C"));
    assert_eq!(v.status, 200);

    // Compare two shown plans.
    let plans = shown_plans(&round1.body);
    let c = srv.get(&format!(
        "/sessions/{id}/compare?round=1&a={}&b={}",
        plans[0], plans[1]
    ));
    assert_eq!(c.status, 200, "{}", c.body);
    assert_eq!(count(&c.body, r#"<div class="plan" data-plan="#), 2);
    assert!(c.body.contains("start at different times"));
    // The two are named as their cards are on the round's page.
    assert!(c.body.contains("Round 1: #1 and #2 "), "{}", c.body);

    // Nothing picked yet: the download says so.
    let d = srv.get(&format!("/sessions/{id}/chosen.json"));
    assert_eq!(d.status, 404);
    assert!(d.body.contains("no schedule has been picked"));

    // Pick, then download JSON and SVG.
    let plan = plans[1].to_string();
    let r = srv.post(
        &format!("/sessions/{id}/pick"),
        &[("round", "1"), ("plan", &plan)],
    );
    assert_eq!(r.status, 303, "{}", r.body);
    let page = srv.get(&format!("/sessions/{id}?round=1"));
    assert!(page.body.contains(r#"id="chosen""#) && page.body.contains("Picked ✓"));
    let json = srv.get(&format!("/sessions/{id}/chosen.json"));
    assert_eq!(json.status, 200);
    assert!(json.disposition.as_deref().unwrap().contains("attachment"));
    let doc = json.json();
    assert_eq!(doc["tasks"].as_array().unwrap().len(), 44);
    assert_eq!(doc["round"], 1);
    assert_eq!(doc["plan"].to_string(), plan);
    assert!(doc["makespan"].as_i64().unwrap() <= doc["bound"].as_i64().unwrap());
    assert_eq!(doc["penalties"].as_object().unwrap().len(), 1);
    let svg = srv.get(&format!("/sessions/{id}/chosen.svg"));
    assert_eq!(svg.content_type, "image/svg+xml");
    assert!(svg.body.starts_with("<svg") && svg.body.contains(": #2 of round 1, makespan"));

    // The export has everything.
    let export = srv.get(&format!("/sessions/{id}/export.json")).json();
    assert_eq!(export["rounds"].as_array().unwrap().len(), 2);
    assert_eq!(export["utterances"].as_array().unwrap().len(), 2);
    // The start page lists the session with its pick.
    let index = srv.get("/");
    assert!(index.body.contains(&format!("/sessions/{id}\"")));
    assert!(index.body.contains("<td>in round 1</td>"));
}

/// With two preferences said, the round page shows for each one the shown plan that keeps it
/// (or meets it best), and the numbers of each line are that plan's own bars.
#[test]
fn the_trade_offs_on_show_name_a_shown_plan_and_match_its_bars() {
    let srv = start();
    let id = srv.create_case_study();
    srv.wait_rounds(id, 1);
    for (u, sentence) in [RED, "Let me do all my inspections in one go"]
        .iter()
        .enumerate()
    {
        let r = srv.post(
            &format!("/sessions/{id}/say"),
            &[("sentence", sentence), ("translator", "offline")],
        );
        assert_eq!(r.status, 303, "{}", r.body);
        let r = srv.post(
            &format!("/sessions/{id}/answer"),
            &[("utterance", &u.to_string()), ("action", "confirm")],
        );
        assert_eq!(r.status, 303, "{}", r.body);
    }
    let round0 = srv.get(&format!("/sessions/{id}?round=0"));
    assert!(
        !round0.body.contains(r#"id="tradeoffs""#),
        "nothing said, nothing traded"
    );
    srv.post(&format!("/sessions/{id}/rounds"), &[]);
    srv.wait_rounds(id, 2);
    let page = srv.get(&format!("/sessions/{id}?round=1")).body;
    let panel = page
        .split(r#"id="tradeoffs""#)
        .nth(1)
        .and_then(|p| p.split("</ul>").next())
        .expect("a trade-offs panel");
    let lines: Vec<&str> = panel.split("<li ").skip(1).collect();
    // One line per preference said, or one line when a shown plan keeps both at 80 % or more.
    let all_kept = lines.len() == 1 && lines[0].starts_with(r#"data-pref="all""#);
    assert!(lines.len() == 2 || all_kept, "{panel}");
    // A card's bars: preference index -> its percent text.
    let card = |n: usize| -> Vec<String> {
        let head = format!("\">#{n}</h3>");
        let c = page.split(&head).nth(1).expect("the named plan is shown");
        let c = c.split(r#"<div class="plan"#).next().unwrap();
        (0..2)
            .map(|k| {
                c.split(&format!(r#"<div class="sat-row" data-pref="{k}">"#))
                    .nth(1)
                    .and_then(|r| r.split(r#"<div class="sat-pct">"#).nth(1))
                    .and_then(|r| r.split("</div>").next())
                    .expect("a bar per preference")
                    .to_string()
            })
            .collect()
    };
    for (k, line) in lines.iter().enumerate() {
        let attr = |name: &str| -> usize {
            line.split(&format!(r#"{name}=""#))
                .nth(1)
                .and_then(|r| r.split('"').next())
                .and_then(|v| v.parse().ok())
                .expect("data attributes")
        };
        if !all_kept {
            assert_eq!(attr("data-pref"), k);
        }
        let n = attr("data-shown") + 1;
        let text = line
            .split('>')
            .nth(1)
            .unwrap()
            .split("</li")
            .next()
            .unwrap();
        let lead = if all_kept {
            format!("#{n} keeps every preference at 80 % or more: ")
        } else {
            format!("for P{}, #{n} ", k + 1)
        };
        assert!(text.starts_with(&lead), "{text}");
        let bars = card(n);
        for (m, bar) in bars.iter().enumerate() {
            assert!(
                text.contains(&format!("P{} {bar}", m + 1)),
                "line {text:?} shows plan #{n}'s bar {bar:?} for P{}",
                m + 1
            );
        }
        if text.contains("keeps it at 80 %") {
            let pct: f64 = bars[k].trim_end_matches(" %").parse().unwrap();
            assert!(pct >= 80.0, "{text}: P{} at {pct}", k + 1);
        }
        if all_kept {
            for bar in &bars {
                let pct: f64 = bar.trim_end_matches(" %").parse().unwrap();
                assert!(pct >= 80.0, "{text}: {bar}");
            }
        }
    }
}

/// The Gantt charts of a page, in order.
fn charts(page: &str) -> Vec<&str> {
    page.split(r#"<div class="chart"><svg"#)
        .skip(1)
        .map(|c| c.split("</svg>").next().unwrap())
        .collect()
}

/// The plan indices of the shown plans of a page.
fn shown_plans(page: &str) -> Vec<usize> {
    page.split(r#"<div class="plan" data-plan=""#)
        .skip(1)
        .map(|s| s.split('"').next().unwrap().parse().unwrap())
        .collect()
}

#[test]
fn bad_input_gives_a_clear_message_and_never_costs_the_session() {
    // A language model endpoint that is down: a port nobody listens on.
    let closed = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = closed.local_addr().unwrap().port();
    drop(closed);
    let srv = start_with(quick_settings(), 2, |c| {
        let mut llm = LlmConfig::new(&format!("http://127.0.0.1:{port}/v1"), "test-model", None);
        llm.timeout = Duration::from_secs(5);
        c.llm = Ok(llm);
    });

    // Broken instance files.
    let r = srv.upload(
        "broken.json",
        r#"{"agents": [{"id": "h", "kind": "human"}], "tasks": ["#,
    );
    assert_eq!(r.status, 422);
    assert!(
        r.body.contains("broken.json:1:") && r.body.contains("malformed JSON"),
        "{}",
        r.body
    );
    assert!(
        r.body.contains(r#"id="start-case-study""#),
        "the start page again"
    );
    let r = srv.upload(
        "bad.json",
        r#"{"agents": [{"id": "h", "kind": "human"}], "tasks": [{"id": "a", "agent": "nobody", "duration": -1}]}"#,
    );
    assert_eq!(r.status, 422);
    assert!(
        r.body.contains("tasks[0].agent") && r.body.contains("tasks[0].duration"),
        "{}",
        r.body
    );
    assert_eq!(r.body.matches("invalid instance").count(), 1, "said once");
    let r = srv.upload("empty.json", "");
    assert_eq!(r.status, 422);
    assert!(r.body.contains("choose an instance file"));
    let r = srv.post_raw(
        "/sessions/upload",
        "multipart/form-data; boundary=x",
        b"garbage".to_vec(),
    );
    assert_eq!(r.status, 422);
    assert!(r.body.contains("could not be read"), "{}", r.body);
    let r = srv.post_raw("/sessions/upload", "text/plain", b"hello".to_vec());
    assert_eq!(r.status, 422, "{}", r.body);
    let r = srv.upload("binary.json", "\u{0}\u{1}");
    assert_eq!(r.status, 422);

    // A good upload starts a session named after the instance.
    let r = srv.upload("tiny.json", TINY);
    assert_eq!(r.status, 303, "{}", r.body);
    let tiny = session_of(r.location.as_deref().unwrap());
    srv.wait_rounds(tiny, 1);
    assert!(srv
        .get(&format!("/sessions/{tiny}"))
        .body
        .contains("<h1>tiny "));

    let id = srv.create_case_study();
    srv.wait_rounds(id, 1);
    let say = |sentence: &str, translator: &str| {
        srv.post(
            &format!("/sessions/{id}/say"),
            &[("sentence", sentence), ("translator", translator)],
        )
    };
    let r = say("make it nicer please", "offline");
    assert_eq!(r.status, 422);
    assert!(
        r.body
            .contains("could not understand &quot;make it nicer please&quot;"),
        "{}",
        r.body
    );
    assert!(
        r.body.contains(r#"value="make it nicer please""#),
        "the sentence stays in the box"
    );
    assert!(
        r.body.contains(r#"data-round="0""#),
        "the round is still shown"
    );
    let r = say("Finish the purple assembly first", "offline");
    assert_eq!(r.status, 422);
    assert!(
        r.body.contains("purple") && r.body.contains("red"),
        "{}",
        r.body
    );
    let r = say("   ", "offline");
    assert_eq!(r.status, 422);
    assert!(r.body.contains("empty"));
    let r = say(RED, "bogus");
    assert_eq!(r.status, 422);
    assert!(r.body.contains("choose offline or llm"), "{}", r.body);
    let t = Instant::now();
    let r = say(RED, "llm");
    assert_eq!(r.status, 422);
    assert!(r.body.contains(&format!("127.0.0.1:{port}")), "{}", r.body);
    assert!(t.elapsed() < Duration::from_secs(30));

    // Bad numbers and references.
    say(RED, "offline");
    let pending = srv.get(&format!("/sessions/{id}"));
    // A language model that is set up is offered, and is the default.
    assert!(pending
        .body
        .contains(r#"<option value="llm" selected>language model</option>"#));
    let u = pending
        .body
        .split(r#"class="pending" data-utterance=""#)
        .nth(1)
        .unwrap();
    let u = u.split('"').next().unwrap().to_string();
    for (weight, needle) in [
        ("abc", "whole number"),
        ("0", "from 1 to"),
        ("-4", "from 1 to"),
        ("99999999999", "from 1 to"),
    ] {
        let r = srv.post(
            &format!("/sessions/{id}/answer"),
            &[("utterance", &u), ("action", "confirm"), ("weight", weight)],
        );
        assert_eq!(r.status, 422, "weight {weight}");
        assert!(r.body.contains(needle), "weight {weight}: {}", r.body);
    }
    let r = srv.post(
        &format!("/sessions/{id}/answer"),
        &[("utterance", "77"), ("action", "confirm")],
    );
    assert_eq!(r.status, 422);
    let r = srv.post(&format!("/sessions/{id}/answer"), &[("action", "confirm")]);
    assert_eq!(r.status, 422);
    let r = srv.post(&format!("/sessions/{id}/prefs/5"), &[("action", "remove")]);
    assert_eq!(r.status, 422);
    assert!(r.body.contains("no preference 5"));
    let r = srv.post(&format!("/sessions/{id}/prefs/x"), &[("action", "remove")]);
    assert_eq!(r.status, 422);
    let r = srv.post(
        &format!("/sessions/{id}/pick"),
        &[("round", "0"), ("plan", "100000")],
    );
    assert_eq!(r.status, 422);
    assert!(r.body.contains("has no plan 100000"));
    let r = srv.post(
        &format!("/sessions/{id}/pick"),
        &[("round", "4"), ("plan", "0")],
    );
    assert_eq!(r.status, 422);
    let r = srv.get(&format!("/sessions/{id}/compare?round=0&a=0&b=100000"));
    assert_eq!(r.status, 422);
    assert!(r.body.contains("has no plan 100000"));
    let r = srv.get(&format!("/sessions/{id}/compare?round=0&a=zero&b=1"));
    assert_eq!(r.status, 422);
    let r = srv.post_raw(
        &format!("/sessions/{id}/say"),
        "application/json",
        b"{}".to_vec(),
    );
    assert_eq!(r.status, 422);
    assert!(r.body.contains("form could not be read"));

    // Unknown sessions and pages: a page that says so.
    for path in [
        "/sessions/999",
        "/sessions/abc",
        "/sessions/-1/status",
        "/nothing-here",
        "/sessions/999/chosen.json",
    ] {
        let r = srv.get(path);
        assert_eq!(r.status, 404, "{path}");
        if !path.ends_with("/status") {
            assert!(r.content_type.starts_with("text/html"), "{path}");
            assert!(r.body.contains("role=\"alert\""), "{path}: {}", r.body);
        }
    }
    // The status endpoint answers JSON, also for an id that is not a number.
    for path in [
        "/sessions/abc/status",
        "/sessions/0/status",
        "/sessions/999/status",
    ] {
        let r = srv.get(path);
        assert_eq!(r.status, 404, "{path}");
        assert!(r.content_type.starts_with("application/json"), "{path}");
        assert!(r.body.contains("\"error\""), "{path}: {}", r.body);
    }
    let r = srv.post("/sessions/999/rounds", &[]);
    assert_eq!(r.status, 404);
    // Cancelling an unknown session says so; it does not send the browser to a missing page.
    let r = srv.post("/sessions/999/cancel", &[]);
    assert_eq!(r.status, 404);

    // After all that, the session is intact and continues.
    let s = srv.status(id);
    assert_eq!(s["rounds"], 1);
    assert_eq!(s["preferences"], 0);
    let r = srv.post(
        &format!("/sessions/{id}/answer"),
        &[("utterance", &u), ("action", "confirm"), ("weight", "2")],
    );
    assert_eq!(r.status, 303, "{}", r.body);
    srv.post(&format!("/sessions/{id}/rounds"), &[]);
    // A second start while one runs is refused politely.
    let r = srv.post(&format!("/sessions/{id}/rounds"), &[]);
    assert!(r.status == 422 || r.status == 303, "{}", r.status);
    if r.status == 422 {
        assert!(r.body.contains("already running"));
    }
    srv.wait_rounds(id, 2);
    assert_eq!(srv.status(id)["preferences"], 1);
}

const TINY: &str = r#"{"name": "tiny",
 "agents": [{"id": "human", "kind": "human"}, {"id": "robot1", "kind": "robot"}],
 "tasks": [
  {"id": "a", "agent": "human", "duration": 5, "features": {"colour": "red"}},
  {"id": "b", "agent": "robot1", "duration": 7, "features": {"colour": "blue"}},
  {"id": "c", "agent": "human", "duration": 3, "features": {"colour": "blue"}},
  {"id": "d", "agent": "robot1", "duration": 4, "features": {"colour": "red"}}],
 "precedences": [["a", "b"]]}"#;

#[test]
fn cancel_ends_the_round_and_keeps_the_plans_found_so_far() {
    let mut long = quick_settings();
    long.k = 200;
    long.round_limit = Limit::Deterministic(0.5);
    let srv = start_with(long, 1, |_| {});
    let id = srv.create_case_study();
    let t = Instant::now();
    loop {
        let s = srv.status(id);
        assert!(
            s["running"].as_bool().unwrap(),
            "the long round ended by itself: {s}"
        );
        if s["done"].as_u64().unwrap() >= 2 {
            break;
        }
        assert!(t.elapsed() < Duration::from_secs(120));
        std::thread::sleep(Duration::from_millis(50));
    }
    let page = srv.get(&format!("/sessions/{id}"));
    assert!(page.body.contains(r#"id="progress""#) && page.body.contains(r#"id="cancel""#));
    assert!(page.body.contains(r#"id="next-round" disabled"#));
    assert!(
        page.body.contains("http-equiv=\"refresh\""),
        "works without the script"
    );
    let r = srv.post(&format!("/sessions/{id}/cancel"), &[]);
    assert_eq!(r.status, 303);
    let s = srv.wait_rounds(id, 1);
    assert!(
        t.elapsed() < Duration::from_secs(100),
        "cancel took effect: {s}"
    );
    let page = srv.get(&format!("/sessions/{id}"));
    assert!(page.body.contains("cancelled early"));
    assert!(count(&page.body, r#"<div class="plan" data-plan="#) >= 1);
    let export = srv.get(&format!("/sessions/{id}/export.json")).json();
    assert_eq!(
        export["rounds"][0]["stopped"], true,
        "{}",
        export["rounds"][0]
    );
}

#[test]
fn a_long_solve_does_not_block_other_sessions() {
    let mut long = quick_settings();
    long.k = 200;
    long.round_limit = Limit::Deterministic(0.5);
    // One worker: the second session's round has to wait, its pages do not.
    let srv = start_with(long, 1, |_| {});
    let busy = srv.create_case_study();
    let other = srv.create_case_study();
    let s = srv.status(other);
    assert!(
        s["running"].as_bool().unwrap() && s["queued"].as_bool().unwrap(),
        "{s}"
    );
    assert_eq!(s["message"], "waiting for a free solver");
    assert!(srv.status(busy)["running"].as_bool().unwrap());
    for _ in 0..5 {
        let t = Instant::now();
        let page = srv.get(&format!("/sessions/{other}"));
        assert_eq!(page.status, 200);
        let r = srv.post(&format!("/sessions/{other}/say"), &[("sentence", RED)]);
        assert_eq!(r.status, 303);
        assert!(
            t.elapsed() < Duration::from_secs(2),
            "a page took {:?}",
            t.elapsed()
        );
    }
    assert!(
        srv.status(busy)["running"].as_bool().unwrap(),
        "still solving"
    );
    srv.post(&format!("/sessions/{other}/cancel"), &[]);
    srv.post(&format!("/sessions/{busy}/cancel"), &[]);
    srv.wait_rounds(busy, 1);
    // Cancelled while queued: nothing found, nothing stored, and the page says so once.
    let t = Instant::now();
    while srv.status(other)["running"].as_bool().unwrap() {
        assert!(t.elapsed() < Duration::from_secs(60));
        std::thread::sleep(Duration::from_millis(50));
    }
    let s = srv.status(other);
    assert_eq!(s["rounds"], 0);
    assert!(
        s["failure"]
            .as_str()
            .unwrap()
            .contains("cancelled before it started"),
        "{s}"
    );
    let page = srv.get(&format!("/sessions/{other}"));
    assert!(page.body.contains("cancelled before it started"));
    assert!(srv.status(other)["failure"].is_null(), "shown once");
}

#[test]
fn names_from_instance_files_and_sentences_are_escaped() {
    let srv = start();
    let evil = TINY
        .replace(
            r#""name": "tiny""#,
            r#""name": "<script>alert(1)</script>""#,
        )
        .replace(r#""id": "a""#, r#""id": "<img src=x onerror=alert(2)>""#)
        .replace(r#"["a", "b"]"#, r#"["<img src=x onerror=alert(2)>", "b"]"#);
    let r = srv.upload("evil.json", &evil);
    assert_eq!(r.status, 303, "{}", r.body);
    let id = session_of(r.location.as_deref().unwrap());
    srv.wait_rounds(id, 1);
    srv.post(
        &format!("/sessions/{id}/say"),
        &[("sentence", "<script>alert(3)</script> red first")],
    );
    let page = srv.get(&format!("/sessions/{id}"));
    assert_eq!(page.status, 200);
    assert!(page.body.contains("&lt;script&gt;alert(1)&lt;/script&gt;"));
    assert!(page.body.contains("&lt;img src=x onerror=alert(2)&gt;"));
    assert_eq!(
        count(&page.body, "<script"),
        1,
        "only the page's own script"
    );
    assert!(!page.body.contains("<img"));
}

/// A sentence that says two things, each with its own weight or as a rule: the confirm form
/// offers "as said" (no weight pre-filled, no single "hard" box), and confirming it as the form
/// stands keeps each one as it was said.
#[test]
fn a_sentence_of_several_preferences_is_confirmed_as_said() {
    let srv = start();
    let id = srv.create_case_study();
    let sentence = "Finish the orange assembly early, weight 4, and the blue assembly must come \
                    before the green assembly";
    let r = srv.post(
        &format!("/sessions/{id}/say"),
        &[("sentence", sentence), ("translator", "offline")],
    );
    assert_eq!(r.status, 303, "{}", r.body);
    let page = srv.get(&format!("/sessions/{id}")).body;
    let form = page
        .split(r#"class="pending" data-utterance=""#)
        .nth(1)
        .and_then(|p| p.split("</form>").next())
        .expect("the pending sentence's form");
    assert!(form.contains(r#"name="hardness""#), "{form}");
    assert!(form.contains(r#"value="" placeholder="as said""#), "{form}");
    assert!(!form.contains(r#"name="hard""#), "{form}");
    let r = srv.post(
        &format!("/sessions/{id}/answer"),
        &[
            ("utterance", "0"),
            ("weight", ""),
            ("hardness", "as-said"),
            ("action", "confirm"),
        ],
    );
    assert_eq!(r.status, 303, "{}", r.body);
    let export = srv.get(&format!("/sessions/{id}/export.json")).json();
    let echoes: Vec<&str> = export["preferences"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["echo"].as_str().unwrap())
        .collect();
    assert_eq!(echoes.len(), 2, "{echoes:?}");
    assert!(
        echoes[0].ends_with("finish as early as possible, weight 4"),
        "{echoes:?}"
    );
    assert!(echoes[1].ends_with(", hard"), "{echoes:?}");
    // A hardness the form does not offer is refused, naming the field.
    let r = srv.post(
        &format!("/sessions/{id}/say"),
        &[(
            "sentence",
            "The red assembly must come before the green assembly",
        )],
    );
    assert_eq!(r.status, 303, "{}", r.body);
    let r = srv.post(
        &format!("/sessions/{id}/answer"),
        &[
            ("utterance", "1"),
            ("hardness", "sideways"),
            ("action", "confirm"),
        ],
    );
    assert_eq!(r.status, 422, "{}", r.body);
    assert!(r.body.contains("hardness"), "{}", r.body);
    // A sentence not confirmed is not left out of the next round without a word.
    let r = srv.post(&format!("/sessions/{id}/rounds"), &[]);
    assert_eq!(r.status, 422, "{}", r.body);
    assert!(r.body.contains("is not confirmed yet"), "{}", r.body);
}
