//! Sessions: persistence across a reopen, replay determinism on both backends, concurrent
//! sessions and concurrent changes of one session, migrations, and bad input.

use std::path::Path;

use prefsched_cp::{backend_for, Backend, BackendChoice, StopToken};
use prefsched_model::Problem;
use prefsched_plan::Limit;
use prefsched_prefs::{OfflineTranslator, Preference, Selector, Template};
use prefsched_session::{
    case_study, replay, RoundEvent, SessionError, SessionId, Settings, Store, Verdict,
    SCHEMA_VERSION,
};
use prefsched_testkit::tiny;
use serde_json::json;

fn settings() -> Settings {
    Settings {
        k: 3,
        alpha: 1.5,
        round_limit: Limit::Deterministic(0.05),
        seed_limit: Limit::Deterministic(0.5),
        shown: 4,
        ..Settings::default()
    }
}

fn backend(choice: BackendChoice) -> Box<dyn Backend> {
    backend_for(choice).unwrap().0
}

fn pumpkin() -> Box<dyn Backend> {
    backend(BackendChoice::Pumpkin)
}

fn quiet() -> impl FnMut(RoundEvent) {
    |_| {}
}

#[test]
fn a_session_survives_a_reopen_and_continues() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.db");
    let b = pumpkin();
    let (id, first) = {
        let store = Store::open(&path).unwrap();
        let mut s = store.create(&tiny(), settings(), "mine").unwrap();
        let mut events = Vec::new();
        let r = s
            .run_round(b.as_ref(), None, &mut |e| events.push(e))
            .unwrap();
        assert_eq!(r.index, 0);
        assert!(!r.plans.is_empty() && !r.shown.is_empty());
        assert!(r.preferences.is_empty());
        // The steps announced are the events that move a progress bar: each solve, each
        // aimed solve as it finishes (counted 1, 2, … of all), the selection.
        let RoundEvent::Started { steps } = events[0] else {
            panic!("{:?}", events[0])
        };
        let solves = events
            .iter()
            .filter(|e| matches!(e, RoundEvent::SolveDone { .. }))
            .count();
        let aimed: Vec<(usize, usize)> = events
            .iter()
            .filter_map(|e| match *e {
                RoundEvent::Aimed { done, of } => Some((done, of)),
                _ => None,
            })
            .collect();
        assert_eq!(solves, 4, "the seed solve and k = 3 diverse rounds");
        assert!(!aimed.is_empty());
        let of = aimed[0].1;
        assert_eq!(aimed, (1..=of).map(|d| (d, of)).collect::<Vec<_>>());
        assert_eq!(steps, solves + of + 1);
        assert!(matches!(events.last(), Some(RoundEvent::Finished { .. })));
        let p = s
            .say(
                "Finish colour a as early as possible",
                &OfflineTranslator,
                "offline",
            )
            .unwrap();
        assert_eq!(
            p.summary(),
            "I understood: tasks with colour = a (3 tasks): finish as early as possible, \
             weight 1, affects 3 tasks"
        );
        assert_eq!(s.pending().unwrap(), p);
        // nothing applied before the answer
        assert_eq!(s.active().count(), 0);
        s.confirm(p.utterance, Some(3), None).unwrap();
        assert_eq!(s.active().count(), 1);
        assert!(s.pending().is_none());
        (s.id(), s.clone())
    }; // the store and its connections are dropped here
    let store = Store::open(&path).unwrap();
    let mut s = store.load(id).unwrap();
    assert_eq!(s.name(), "mine");
    assert_eq!(s.rounds(), first.rounds());
    assert_eq!(s.utterances(), first.utterances());
    assert_eq!(s.preferences(), first.preferences());
    assert_eq!(s.settings(), first.settings());
    assert_eq!(s.preferences()[0].preference.weight, 3);
    assert_eq!(s.utterances()[0].verdict, Verdict::Accepted);
    let r = s.run_round(b.as_ref(), None, &mut quiet()).unwrap().clone();
    assert_eq!(r.index, 1);
    assert_eq!(r.preferences.len(), 1);
    assert_eq!(r.preferences[0].preference.weight, 3);
    // the shown plans carry the preference's penalty: λ of "a early" is the end of a3
    let end_a3 = |plan: usize| r.plans[plan][2] + 2;
    // one soft preference alone: its coefficient is the resolution times its weight
    let c = r.compiled(s.problem()).unwrap().coefficients[0];
    assert_eq!(c, prefsched_prefs::RESOLUTION * 3);
    for sh in &r.shown {
        assert_eq!(sh.penalties, vec![end_a3(sh.plan)]);
        assert_eq!(sh.cost, sh.makespan + r.scale * c * end_a3(sh.plan));
        let sat = sh.satisfaction[0].expect("a soft preference has a satisfaction");
        let scale = r.scales[0].unwrap();
        assert!((sat - scale.satisfaction(end_a3(sh.plan))).abs() < 1e-12);
    }
    let rep = r.representative().unwrap();
    let plan = r.shown[rep].plan;
    s.pick(1, plan).unwrap();
    drop(s);
    let s = Store::open(&path).unwrap().load(id).unwrap();
    assert_eq!(s.rounds().len(), 2);
    assert_eq!(s.chosen().map(|c| (c.round, c.plan)), Some((1, plan)));
    let kinds: Vec<&str> = s.history().iter().map(|e| e.kind.as_str()).collect();
    assert_eq!(
        kinds,
        [
            "created",
            "round",
            "said",
            "added",
            "confirmed",
            "round",
            "picked"
        ]
    );
    // the export: the chosen schedule (format: docs/formats.md), every round and utterance
    let doc = s.export_json();
    assert_eq!(doc["format"], "prefsched-session");
    assert_eq!(doc["rounds"].as_array().unwrap().len(), 2);
    assert_eq!(doc["utterances"][0]["verdict"], "accepted");
    assert_eq!(
        doc["utterances"][0]["translation"][0]["meaning"],
        json!({"kind": "early", "tasks": {"colour": "a"}, "weight": 1, "hard": false})
    );
    assert_eq!(doc["preferences"][0]["meaning"]["weight"], 3);
    let chosen = &doc["chosen"]["schedule"];
    let schedule: prefsched_model::Schedule = serde_json::from_value(chosen.clone()).unwrap();
    assert!(prefsched_model::check(s.problem(), &schedule, None).is_empty());
    assert_eq!(chosen["makespan"], json!(schedule.makespan));
    assert_eq!(
        chosen["penalties"]["Finish colour a as early as possible"],
        json!(end_a3(plan))
    );
    // What each shown plan of a round is in the person's terms travels with the export: the
    // same satisfaction as the round shows, in the shown plan and in its schedule.
    let r1 = &s.rounds()[1];
    let shown = doc["rounds"][1]["shown"].as_array().unwrap();
    assert_eq!(shown.len(), r1.shown.len());
    for (d, sh) in shown.iter().zip(&r1.shown) {
        assert_eq!(d["satisfaction"], json!(sh.satisfaction));
        assert_eq!(d["kept"], json!(sh.kept));
        assert_eq!(d["feature_order"], json!(sh.feature_order));
        assert_eq!(
            d["schedule"]["preferences"][0]["satisfaction"],
            json!(sh.satisfaction[0])
        );
    }
    assert_eq!(s.chosen_json().unwrap(), {
        let mut c = chosen.clone();
        c["session"] = json!(id.0);
        c
    });
}

/// Two rounds on `backend` with a preference, then a replay on the same backend.
fn replay_is_identical_on(choice: BackendChoice, problem: &Problem, settings: Settings) {
    let b = backend(choice);
    let store = Store::in_memory().unwrap();
    let mut s = store.create(problem, settings, "replay").unwrap();
    s.run_round(b.as_ref(), None, &mut quiet()).unwrap();
    let sentence = if problem.name == "tiny" {
        "Do the check tasks together"
    } else {
        "Leave the low-stock parts for as late as possible"
    };
    let p = s.say(sentence, &OfflineTranslator, "offline").unwrap();
    s.confirm(p.utterance, None, None).unwrap();
    s.run_round(b.as_ref(), None, &mut quiet()).unwrap();
    let report = replay(&store, s.id(), b.as_ref(), &mut |_, _| {}).unwrap();
    assert_eq!(report.rounds.len(), 2);
    assert!(report.identical(), "{report:?}");
    for (r, stored) in report.rounds.iter().zip(s.rounds()) {
        assert_eq!(r.plans, (stored.plans.len(), stored.plans.len()));
    }
    // A round that ran on another backend is not compared.
    let other = if choice == BackendChoice::Pumpkin {
        BackendChoice::CpSat
    } else {
        BackendChoice::Pumpkin
    };
    let report = replay(&store, s.id(), backend(other).as_ref(), &mut |_, _| {}).unwrap();
    assert!(!report.identical());
    assert!(report.rounds.iter().all(|r| r.skipped.is_some()));
}

#[test]
fn replay_gives_the_same_plans_on_pumpkin() {
    replay_is_identical_on(BackendChoice::Pumpkin, &tiny(), settings());
}

#[test]
fn replay_gives_the_same_plans_on_cpsat_on_the_case_study() {
    let s = Settings {
        k: 2,
        round_limit: Limit::Deterministic(0.1),
        seed_limit: Limit::Deterministic(1.0),
        shown: 5,
        ..Settings::default()
    };
    replay_is_identical_on(BackendChoice::CpSat, &case_study(), s);
}

#[test]
fn a_stopped_round_keeps_what_it_found() {
    let b = pumpkin();
    let store = Store::in_memory().unwrap();
    let mut s = store.create(&tiny(), settings(), "").unwrap();
    assert_eq!(s.name(), "tiny");
    // stopped before anything: an error, nothing stored
    let stop = StopToken::new();
    stop.stop();
    let e = s.run_round(b.as_ref(), Some(&stop), &mut quiet());
    assert!(
        matches!(e, Err(SessionError::StoppedBeforeAnyPlan)),
        "{e:?}"
    );
    assert!(s.rounds().is_empty());
    // stopped after the seed solve: the round has the seed plan and says it stopped
    let stop = StopToken::new();
    let token = stop.clone();
    let r = s
        .run_round(b.as_ref(), Some(&stop), &mut |e| {
            if let RoundEvent::SolveDone { solve: 0, .. } = e {
                token.stop();
            }
        })
        .unwrap();
    assert!(r.stopped);
    assert!(!r.plans.is_empty());
    assert_eq!(r.solves.len(), 1);
    let id = s.id();
    assert!(store.load(id).unwrap().rounds()[0].stopped);
    let report = replay(&store, id, b.as_ref(), &mut |_, _| {}).unwrap();
    assert!(report.rounds[0].skipped.is_some());
}

#[test]
fn utterances_are_recorded_whatever_becomes_of_them() {
    let store = Store::in_memory().unwrap();
    let mut s = store.create(&tiny(), settings(), "u").unwrap();
    let e = s
        .say("Make it nicer please", &OfflineTranslator, "offline")
        .unwrap_err();
    assert!(matches!(e, SessionError::NotUnderstood(_)), "{e}");
    let e = s
        .say(
            "Finish the purple ones first",
            &OfflineTranslator,
            "offline",
        )
        .unwrap_err();
    assert!(e.to_string().contains("purple"), "{e}");
    let p = s
        .say("Do the check tasks together", &OfflineTranslator, "offline")
        .unwrap();
    s.reject(p.utterance).unwrap();
    let p2 = s
        .say(
            "Leave colour b for as late as possible",
            &OfflineTranslator,
            "offline",
        )
        .unwrap();
    let entries = s.confirm(p2.utterance, None, Some(false)).unwrap();
    assert_eq!(entries, [0]);
    let verdicts: Vec<Verdict> = s.utterances().iter().map(|u| u.verdict).collect();
    assert_eq!(
        verdicts,
        [
            Verdict::NotUnderstood,
            Verdict::NotUnderstood,
            Verdict::Rejected,
            Verdict::Accepted
        ]
    );
    assert!(s.utterances()[0].error.as_ref().unwrap().contains("nicer"));
    // answering twice, or an unknown utterance, is bad input
    assert!(matches!(
        s.confirm(p.utterance, None, None),
        Err(SessionError::BadInput(_))
    ));
    assert!(matches!(s.reject(99), Err(SessionError::BadInput(_))));
    assert!(matches!(
        s.say("   ", &OfflineTranslator, "offline"),
        Err(SessionError::BadInput(_))
    ));
    // edit, add directly, undo, remove
    s.edit_preference(0, Some(4), None).unwrap();
    assert_eq!(s.preferences()[0].preference.weight, 4);
    assert!(s.preferences()[0].echo.ends_with("weight 4"));
    assert!(matches!(
        s.edit_preference(0, Some(0), None),
        Err(SessionError::BadInput(_))
    ));
    let direct = Preference {
        template: Template::Early(Selector::Agent("human".into())),
        weight: 2,
        hard: false,
        origin: String::new(),
    };
    assert_eq!(s.add_preference(direct, "form").unwrap(), 1);
    assert_eq!(s.undo().unwrap(), Some(1));
    assert_eq!(s.active().count(), 1);
    s.remove_preference(0).unwrap();
    assert!(matches!(
        s.remove_preference(0),
        Err(SessionError::BadInput(_))
    ));
    assert_eq!(s.undo().unwrap(), None);
    // what was said and done is all still there after a reload
    let again = store.load(s.id()).unwrap();
    assert_eq!(again.utterances(), s.utterances());
    assert_eq!(again.preferences(), s.preferences());
    assert_eq!(again.preferences()[1].origin_text(), "form");
    assert!(again.preferences().iter().all(|p| !p.active));
}

trait Origin {
    fn origin_text(&self) -> &str;
}

impl Origin for prefsched_session::PreferenceEntry {
    fn origin_text(&self) -> &str {
        &self.preference.origin
    }
}

#[test]
fn concurrent_sessions_lose_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let store = Store::open(&dir.path().join("many.db")).unwrap();
    let threads: Vec<_> = (0..4)
        .map(|t| {
            let store = store.clone();
            std::thread::spawn(move || {
                let b = pumpkin();
                let settings = Settings { k: 1, ..settings() };
                let mut s = store.create(&tiny(), settings, &format!("t{t}")).unwrap();
                s.run_round(b.as_ref(), None, &mut |_| {}).unwrap();
                for _ in 0..5 {
                    let p = s
                        .say("Do the check tasks together", &OfflineTranslator, "offline")
                        .unwrap();
                    s.confirm(p.utterance, Some(t + 1), None).unwrap();
                }
                s.run_round(b.as_ref(), None, &mut |_| {}).unwrap();
                s.pick(1, 0).unwrap();
                (s.id(), t)
            })
        })
        .collect();
    let ids: Vec<(SessionId, i64)> = threads.into_iter().map(|h| h.join().unwrap()).collect();
    assert_eq!(store.list().unwrap().len(), 4);
    for (id, t) in ids {
        let s = store.load(id).unwrap();
        assert_eq!(s.name(), format!("t{t}"));
        assert_eq!(s.rounds().len(), 2);
        assert_eq!(s.utterances().len(), 5);
        assert_eq!(s.active().count(), 5);
        assert!(s.active().all(|p| p.preference.weight == t + 1));
        assert_eq!(s.rounds()[1].preferences.len(), 5);
        assert!(s.chosen().is_some());
    }
}

#[test]
fn two_handles_on_one_session() {
    let b = pumpkin();
    let store = Store::in_memory().unwrap();
    let mut one = store.create(&tiny(), settings(), "shared").unwrap();
    let mut two = store.load(one.id()).unwrap();
    // changes that do not conflict both go through; each handle catches up
    let p = one
        .say("Do the check tasks together", &OfflineTranslator, "offline")
        .unwrap();
    let q = two
        .say(
            "Finish colour a as early as possible",
            &OfflineTranslator,
            "offline",
        )
        .unwrap();
    assert_eq!((p.utterance, q.utterance), (0, 1));
    assert_eq!(two.utterances().len(), 2);
    one.confirm(0, None, None).unwrap();
    assert_eq!(one.utterances().len(), 2);
    // answering an utterance the other handle answered meanwhile conflicts
    two.reject(1).unwrap();
    assert!(matches!(
        one.confirm(1, None, None),
        Err(SessionError::Conflict { .. })
    ));
    // a round of the same number stored meanwhile conflicts; the other is kept
    let mut three = store.load(one.id()).unwrap();
    one.run_round(b.as_ref(), None, &mut quiet()).unwrap();
    let e = three.run_round(b.as_ref(), None, &mut quiet()).unwrap_err();
    assert!(matches!(e, SessionError::Conflict { .. }), "{e}");
    three.reload().unwrap();
    assert_eq!(three.rounds(), one.rounds());
}

fn sqlite(path: &Path) -> rusqlite::Connection {
    rusqlite::Connection::open(path).unwrap()
}

#[test]
fn migrations_and_foreign_files() {
    let dir = tempfile::tempdir().unwrap();
    // an empty file is a new database: every migration is applied, once
    let empty = dir.path().join("empty.db");
    std::fs::write(&empty, b"").unwrap();
    let store = Store::open(&empty).unwrap();
    assert_eq!(store.schema_version().unwrap(), SCHEMA_VERSION);
    let id = store.create(&tiny(), settings(), "x").unwrap().id();
    drop(store);
    let store = Store::open(&empty).unwrap();
    assert_eq!(store.schema_version().unwrap(), SCHEMA_VERSION);
    assert_eq!(store.list().unwrap()[0].id, id);
    let mode: String = sqlite(&empty)
        .query_row("PRAGMA journal_mode", [], |r| r.get(0))
        .unwrap();
    assert_eq!(mode, "wal");
    drop(store);
    // a newer schema is refused
    sqlite(&empty)
        .pragma_update(None, "user_version", SCHEMA_VERSION + 1)
        .unwrap();
    let e = Store::open(&empty).unwrap_err();
    assert!(matches!(e, SessionError::SchemaTooNew { .. }), "{e}");
    // a text file, a damaged database and someone else's database are refused clearly
    let text = dir.path().join("notes.db");
    std::fs::write(&text, "these are my notes, not a database\n".repeat(200)).unwrap();
    let e = Store::open(&text).unwrap_err();
    assert!(matches!(e, SessionError::Corrupt(_)), "{e}");
    assert!(
        e.to_string().contains("not a prefsched session database"),
        "{e}"
    );
    let other = dir.path().join("other.db");
    sqlite(&other)
        .execute_batch("CREATE TABLE t (x INTEGER)")
        .unwrap();
    let e = Store::open(&other).unwrap_err();
    assert!(e.to_string().contains("other tables"), "{e}");
    // and is left as it was
    let mode: String = sqlite(&other)
        .query_row("PRAGMA journal_mode", [], |r| r.get(0))
        .unwrap();
    assert_eq!(mode, "delete");
    // an unwritable place
    let e = Store::open(&dir.path().join("no/such/dir/x.db")).unwrap_err();
    assert!(matches!(e, SessionError::Database(_)), "{e}");
}

#[test]
fn bad_input_gives_typed_errors() {
    let store = Store::in_memory().unwrap();
    assert!(matches!(
        store.load(SessionId(42)),
        Err(SessionError::UnknownSession(SessionId(42)))
    ));
    assert!(matches!(
        store.delete(SessionId(42)),
        Err(SessionError::UnknownSession(_))
    ));
    assert!("x".parse::<SessionId>().is_err());
    assert_eq!("7".parse::<SessionId>().unwrap(), SessionId(7));
    let e = store
        .create_from_json("{\"agents\": [", "broken.json", settings(), "")
        .unwrap_err();
    assert!(matches!(e, SessionError::BadInstance(_)), "{e}");
    assert!(e.to_string().contains("broken.json:1:"), "{e}");
    let e = store
        .create_from_json(
            r#"{"agents": [], "tasks": [{"id": "t", "agent": "nobody", "duration": 1}]}"#,
            "bad.json",
            settings(),
            "",
        )
        .unwrap_err();
    assert!(e.to_string().contains("nobody"), "{e}");
    for bad in [
        Settings {
            alpha: 0.5,
            ..settings()
        },
        Settings {
            shown: 0,
            ..settings()
        },
        Settings {
            round_limit: Limit::Deterministic(-1.0),
            ..settings()
        },
        Settings {
            features: vec!["colour".into(), "size".into()],
            ..settings()
        },
    ] {
        let e = store.create(&tiny(), bad, "").unwrap_err();
        assert!(matches!(e, SessionError::BadSettings(_)), "{e}");
    }
    assert!(store.list().unwrap().is_empty());
    let mut s = store.create(&tiny(), settings(), "").unwrap();
    assert_eq!(s.settings().features, ["check", "colour"]);
    assert!(matches!(s.pick(0, 0), Err(SessionError::BadInput(_))));
    s.run_round(pumpkin().as_ref(), None, &mut quiet()).unwrap();
    assert!(matches!(s.pick(0, 100_000), Err(SessionError::BadInput(_))));
    assert!(s.schedule_json(0, 100_000).is_none());
    assert!(s.schedule_json(3, 0).is_none());
    // a round shows at most the plans it found, each at most once
    let r = &s.rounds()[0];
    let mut shown: Vec<usize> = r.shown.iter().map(|x| x.plan).collect();
    shown.sort_unstable();
    shown.dedup();
    assert_eq!(shown.len(), r.shown.len());
}

#[test]
fn damaged_rows_are_reported_not_panicked_on() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("d.db");
    let store = Store::open(&path).unwrap();
    let mut s = store.create(&tiny(), settings(), "d").unwrap();
    s.run_round(pumpkin().as_ref(), None, &mut quiet()).unwrap();
    let id = s.id();
    let conn = sqlite(&path);
    let (plans, meta, settings, instance): (String, String, String, String) = conn
        .query_row(
            "SELECT r.plans, r.meta, s.settings, s.instance
             FROM rounds r JOIN sessions s ON s.id = r.session_id",
            [],
            |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?)),
        )
        .unwrap();
    for (sql, what) in [
        ("UPDATE rounds SET plans = '[[1, 2]]'", "start times"),
        ("UPDATE rounds SET plans = 'not json'", "plans"),
        ("UPDATE rounds SET meta = '{\"index\": 0}'", "round"),
        (
            "UPDATE sessions SET settings = '{\"k\": \"ten\"}'",
            "settings",
        ),
        ("UPDATE sessions SET instance = '{}'", "instance"),
    ] {
        conn.execute_batch(sql).unwrap();
        let e = store.load(id).unwrap_err();
        assert!(matches!(e, SessionError::Corrupt(_)), "{what}: {e}");
        assert!(e.to_string().contains(&format!("session {id}")), "{e}");
        conn.execute("UPDATE rounds SET plans = ?1, meta = ?2", [&plans, &meta])
            .unwrap();
        conn.execute(
            "UPDATE sessions SET settings = ?1, instance = ?2",
            [&settings, &instance],
        )
        .unwrap();
        assert_eq!(store.load(id).unwrap().rounds(), s.rounds());
    }
}

#[test]
fn the_bundled_case_study_s_sentences_state_its_latent_preferences() {
    // One copy: the bundled instance is data/case-study.json, the file the other tests read.
    let p = case_study();
    assert_eq!(p.tasks.len(), 44);
    assert_eq!(p, prefsched_testkit::case_study());
    // the story's sentences say the latent preferences
    let latent = prefsched_session::case_study_latent();
    for (sentence, want) in prefsched_session::CASE_STUDY_SENTENCES.iter().zip(&latent) {
        let t = prefsched_prefs::Translator::translate(&OfflineTranslator, &p, sentence).unwrap();
        assert_eq!(t.preferences.len(), 1, "{sentence}");
        let got = &t.preferences[0].template;
        let tasks = |tpl: &Template| match tpl {
            Template::Early(s) | Template::Late(s) | Template::Group(s) => s.resolve(&p).unwrap(),
            _ => panic!("{tpl:?}"),
        };
        assert_eq!(
            std::mem::discriminant(got),
            std::mem::discriminant(&want.template)
        );
        assert_eq!(tasks(got), tasks(&want.template), "{sentence}");
    }
}

/// Say `text` and confirm it as understood.
fn state(s: &mut prefsched_session::Session, text: &str) {
    let p = s.say(text, &OfflineTranslator, "offline").unwrap();
    s.confirm(p.utterance, None, None).unwrap();
}

/// The costs, under round `r`'s objective, of the plans `plans`.
fn costs_under(problem: &Problem, r: &prefsched_session::Round, plans: &[Vec<i64>]) -> Vec<i64> {
    let compiled = r.compiled(problem).unwrap();
    prefsched_session::plan_costs(problem, plans, r.settings.a, &compiled, r.bound)
        .iter()
        .map(|c| c.cost)
        .collect()
}

#[test]
fn speaking_never_makes_the_shown_plans_worse() {
    let problem = case_study();
    let store = Store::in_memory().unwrap();
    let settings = Settings {
        k: 3,
        round_limit: Limit::Deterministic(0.2),
        seed_limit: Limit::Deterministic(2.0),
        shown: 6,
        ..Settings::default()
    };
    let mut s = store.create(&problem, settings, "never worse").unwrap();
    let b = backend(BackendChoice::CpSat);
    s.run_round(b.as_ref(), None, &mut quiet()).unwrap();
    state(&mut s, "Finish the red assembly as early as possible");
    let r1 = s.run_round(b.as_ref(), None, &mut quiet()).unwrap().clone();
    // The person picks a plan that is not the representative.
    let rep1 = r1.representative().unwrap();
    let pick = (0..r1.shown.len()).rev().find(|&k| k != rep1).unwrap();
    let picked = r1.plans[r1.shown[pick].plan].clone();
    s.pick(1, r1.shown[pick].plan).unwrap();
    state(&mut s, "Let me do all my inspections in one go");
    let r2 = s.run_round(b.as_ref(), None, &mut quiet()).unwrap().clone();
    // Their pick is shown again, marked as kept.
    let kept = r2.kept().expect("the pick is carried and shown");
    assert_eq!(r2.plans[r2.shown[kept].plan], picked);
    assert_eq!(r2.carry.pick.as_ref(), Some(&picked));
    assert!(r2.carry.picked && r2.carried_words() == "your pick of the last round");
    assert_eq!(
        r2.carried_left_out(&problem, &|k| format!("P{}", k + 1)),
        None
    );
    // Under the new objective the best shown plan is at least as good as every plan shown
    // before.
    let before: Vec<Vec<i64>> = r1.shown.iter().map(|x| r1.plans[x.plan].clone()).collect();
    let now: Vec<Vec<i64>> = r2.shown.iter().map(|x| r2.plans[x.plan].clone()).collect();
    let best_before = *costs_under(&problem, &r2, &before).iter().min().unwrap();
    let best_now = *costs_under(&problem, &r2, &now).iter().min().unwrap();
    assert!(best_now <= best_before, "{best_now} > {best_before}");
    // The probes of round 1 are reused: red's scale is the same.
    assert_eq!(r2.scales[0], r1.scales[0]);
    // Without a pick the representative is carried.
    state(&mut s, "Leave the low-stock parts for as late as possible");
    let r3 = s.run_round(b.as_ref(), None, &mut quiet()).unwrap().clone();
    let rep2 = &r2.plans[r2.shown[r2.representative().unwrap()].plan];
    assert_eq!(r3.carry.pick.as_ref(), Some(rep2));
    assert!(!r3.carry.picked && r3.carried_words() == "the last round's best balance");
    let k3 = r3.kept().expect("the representative is carried and shown");
    assert_eq!(&r3.plans[r3.shown[k3].plan], rep2);
    let before: Vec<Vec<i64>> = r2.shown.iter().map(|x| r2.plans[x.plan].clone()).collect();
    let now: Vec<Vec<i64>> = r3.shown.iter().map(|x| r3.plans[x.plan].clone()).collect();
    assert!(
        costs_under(&problem, &r3, &now).iter().min()
            <= costs_under(&problem, &r3, &before).iter().min()
    );
    // And the shown plans are told apart in words.
    let words: std::collections::HashSet<&str> =
        r3.shown.iter().map(|x| x.description.as_str()).collect();
    assert_eq!(
        words.len(),
        r3.shown.len(),
        "{:?}",
        r3.shown.iter().map(|x| &x.description).collect::<Vec<_>>()
    );
    // A replay (carry stored in the round) gives the same plans.
    let report = replay(&store, s.id(), b.as_ref(), &mut |_, _| {}).unwrap();
    assert!(report.identical(), "{:?}", report.rounds);
}

#[test]
fn ignored_words_are_shown_and_kept() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.db");
    let store = Store::open(&path).unwrap();
    let mut s = store.create(&tiny(), settings(), "words").unwrap();
    let p = s
        .say(
            "Zorp blarg wibble: do the check tasks together",
            &OfflineTranslator,
            "offline",
        )
        .unwrap();
    assert_eq!(p.items[0].ignored, ["Zorp", "blarg", "wibble"]);
    assert!(
        p.summary()
            .ends_with(", affects 2 tasks (ignored: \"Zorp\", \"blarg\", \"wibble\")"),
        "{}",
        p.summary()
    );
    let id = s.id();
    drop(s);
    let mut s = store.load(id).unwrap();
    assert_eq!(s.pending().unwrap(), p, "kept across a reload");
    s.reject(p.utterance).unwrap();
    // A clean sentence has none.
    let q = s
        .say("Do the check tasks together", &OfflineTranslator, "offline")
        .unwrap();
    assert!(q.items[0].ignored.is_empty());
    assert!(!q.summary().contains("ignored"), "{}", q.summary());
}

/// Before a preference is added, the person hears when it repeats one in force, pulls the
/// opposite way from one, or when one sentence asks for opposite things.
#[test]
fn notes_tell_of_repeats_and_opposite_pulls() {
    let store = Store::in_memory().unwrap();
    let problem = prefsched_testkit::case_study();
    let mut s = store.create(&problem, settings(), "notes").unwrap();
    let say = |s: &mut prefsched_session::Session, text: &str| {
        let p = s.say(text, &OfflineTranslator, "offline").unwrap();
        let notes = s.notes(&p);
        (p, notes)
    };
    let (p, notes) = say(&mut s, "Finish the red assembly as early as possible");
    assert!(notes.is_empty(), "{notes:?}");
    s.confirm(p.utterance, None, None).unwrap();
    let (p, notes) = say(&mut s, "The red tasks first, it is twice as important");
    assert_eq!(notes.len(), 1, "{notes:?}");
    assert!(notes[0].contains("in force already"), "{notes:?}");
    s.reject(p.utterance).unwrap();
    let (p, notes) = say(&mut s, "Leave the red assembly for as late as possible");
    assert_eq!(notes.len(), 1, "{notes:?}");
    assert!(notes[0].contains("opposite way"), "{notes:?}");
    s.reject(p.utterance).unwrap();
    let (_, notes) = say(
        &mut s,
        "Do the blue assembly before the green and the green before the blue",
    );
    assert!(
        notes.iter().any(|n| n.contains("opposite things")),
        "{notes:?}"
    );
    // Two rules the other way round cannot both hold: said so, not "weighed".
    let (_, notes) = say(
        &mut s,
        "The blue assembly must come before the green, and the green must come before the blue",
    );
    let opposite: Vec<&String> = notes.iter().filter(|n| n.contains("opposite")).collect();
    assert!(!opposite.is_empty(), "{notes:?}");
    assert!(
        opposite
            .iter()
            .all(|n| n.contains("no plan can meet them both") && !n.contains("weighed against")),
        "{notes:?}"
    );
    // Unrelated: nothing to say.
    let (_, notes) = say(&mut s, "Do all my inspections in one go");
    assert!(notes.is_empty(), "{notes:?}");
    // A deadline before a task of its set can end, whatever the plan: said, with that task's
    // earliest end; as a rule the round will fail, weighed it is missed as little as can be.
    let finishes = prefsched_model::earliest_finishes(&problem);
    let red_earliest = (0..problem.tasks.len())
        .filter(|&i| problem.tasks[i].features["assembly"].to_string() == "red")
        .map(|i| finishes[i])
        .max()
        .unwrap();
    let too_early = red_earliest - 1;
    let (_, notes) = say(
        &mut s,
        &format!("The red assembly must be done by {too_early}"),
    );
    assert!(
        notes
            .iter()
            .any(|n| n.contains(&format!("cannot end before {red_earliest}"))
                && n.contains("the next round will fail")),
        "{notes:?}"
    );
    let (_, notes) = say(&mut s, &format!("Red done by {too_early} if possible"));
    assert!(
        notes.iter().any(|n| n.contains("every plan misses it")),
        "{notes:?}"
    );
    let (_, notes) = say(&mut s, &format!("Red done by {red_earliest} if possible"));
    assert!(notes.is_empty(), "{notes:?}");
}

#[test]
fn a_rule_said_after_the_pick_that_rules_it_out_is_said_not_silent() {
    let problem = case_study();
    let store = Store::in_memory().unwrap();
    let settings = Settings {
        k: 2,
        round_limit: Limit::Deterministic(0.1),
        seed_limit: Limit::Deterministic(1.0),
        shown: 6,
        ..Settings::default()
    };
    let mut s = store.create(&problem, settings, "rule after pick").unwrap();
    let b = backend(BackendChoice::CpSat);
    let r0 = s.run_round(b.as_ref(), None, &mut quiet()).unwrap().clone();
    // Pick the shown plan that finishes red the latest, then make red due earlier, hard.
    let red: Vec<usize> = (0..problem.tasks.len())
        .filter(|&i| problem.tasks[i].features["assembly"].to_string() == "red")
        .collect();
    let red_end = |starts: &[i64]| {
        red.iter()
            .map(|&i| starts[i] + problem.tasks[i].duration)
            .max()
            .unwrap()
    };
    let late = (0..r0.shown.len())
        .max_by_key(|&k| red_end(&r0.plans[r0.shown[k].plan]))
        .unwrap();
    let plan = r0.shown[late].plan;
    let end = red_end(&r0.plans[plan]);
    assert!(end > 100, "red ends at {end} at the latest shown");
    s.pick(0, plan).unwrap();
    assert!(s.pick_breaks().is_empty());
    let due = end - 1;
    state(
        &mut s,
        &format!("The red assembly must be finished by {due}"),
    );
    let breaks = s.pick_breaks();
    assert_eq!(breaks.len(), 1, "{breaks:?}");
    assert!(
        breaks[0].contains(&format!("every task ends by {due}, hard"))
            && breaks[0].contains(&format!("end after {due}, the last at {end}")),
        "{breaks:?}"
    );
    let r1 = s.run_round(b.as_ref(), None, &mut quiet()).unwrap().clone();
    assert_eq!(r1.kept(), None, "the pick breaks the rule: not shown");
    let why = r1
        .carried_left_out(&problem, &|k| format!("P{}", k + 1))
        .expect("said why");
    assert!(
        why.starts_with("your pick of the last round is not shown: it breaks P1 (tasks with")
            && why.contains(&format!("the last at {end})")),
        "{why}"
    );
}
