//! One owner for the makespan bound: `diverse --json`, `explain` and a session round compile
//! the preferences with the same bound ⌊α·t_opt⌋ (also the horizon of "as late as possible"),
//! so the same plan has the same penalties wherever it is shown.

use std::process::Command;

use prefsched_cp::{backend_for, BackendChoice};
use prefsched_model::FeatureValue;
use prefsched_plan::Limit;
use prefsched_prefs::OfflineTranslator;
use prefsched_session::{Settings, Store, CASE_STUDY_JSON};

const LATE: &str = "Leave the low-stock parts for as late as possible.";
const EARLY: &str = "Finish the red assembly as early as possible.";

fn run(args: &[&str]) -> std::process::Output {
    let out = Command::new(env!("CARGO_BIN_EXE_prefsched"))
        .args(args)
        .output()
        .expect("runs");
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

#[test]
fn diverse_explain_and_a_session_round_give_a_plan_the_same_penalties() {
    let dir = tempfile::tempdir().unwrap();
    let instance = dir.path().join("case-study.json");
    std::fs::write(&instance, CASE_STUDY_JSON).unwrap();
    let instance = instance.to_str().unwrap();
    let plans = dir.path().join("plans.json");
    run(&[
        "diverse",
        instance,
        "--prefer",
        LATE,
        "--prefer",
        EARLY,
        "--k",
        "2",
        "--round-dtime",
        "0.2",
        "--json",
        plans.to_str().unwrap(),
    ]);
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&plans).unwrap()).unwrap();
    assert_eq!(doc["t_opt"], 217, "the case study's optimal makespan");
    assert_eq!(doc["bound"], 260, "⌊1.2·217⌋");

    // A session round with the same preferences.
    let problem = prefsched_session::case_study();
    let store = Store::in_memory().unwrap();
    let settings = Settings {
        k: 1,
        round_limit: Limit::Deterministic(0.2),
        seed_limit: Limit::Deterministic(2.0),
        shown: 5,
        ..Settings::default()
    };
    let mut session = store.create(&problem, settings, "bound").unwrap();
    for sentence in [LATE, EARLY] {
        let pending = session
            .say(sentence, &OfflineTranslator, "offline")
            .unwrap();
        session.confirm(pending.utterance, None, None).unwrap();
    }
    let (backend, _) = backend_for(BackendChoice::Auto).unwrap();
    let round = session
        .run_round(backend.as_ref(), None, &mut |_| {})
        .unwrap()
        .clone();
    assert_eq!(round.bound, 260);
    let compiled = round.compiled(&problem).unwrap();

    // Every plan `diverse` wrote has, under the session's compiled preferences, the penalties
    // `diverse` reported; the late preference's penalty is Σ (bound − start) over its tasks.
    let all = doc["all"].as_array().unwrap();
    assert!(all.len() > 3, "{} plans", all.len());
    let mut late_values = Vec::new();
    for plan in all {
        let schedule: prefsched_model::Schedule = serde_json::from_value(plan.clone()).unwrap();
        let starts = schedule.starts(&problem).unwrap();
        let values = compiled.values(&starts);
        for (item, v) in compiled.items.iter().zip(&values) {
            let sentence = &item.preference.origin;
            assert_eq!(
                plan["penalties"][sentence.as_str()],
                serde_json::json!(v),
                "{sentence}"
            );
        }
        let low_stock: i64 = problem
            .tasks
            .iter()
            .zip(&starts)
            .filter(|(t, _)| t.features.get("low_stock") == Some(&FeatureValue::Bool(true)))
            .map(|(_, s)| 260 - s)
            .sum();
        late_values.push((values[0], low_stock));
    }
    for (v, expected) in &late_values {
        assert_eq!(v, expected, "late's horizon is the bound");
    }

    // `explain` on one of them (no bound in the file: it solves for it) says the same.
    let one = dir.path().join("one.json");
    std::fs::write(&one, all[1].to_string()).unwrap();
    let out = run(&[
        "explain",
        instance,
        one.to_str().unwrap(),
        "--prefer",
        LATE,
        "--prefer",
        EARLY,
        "--details",
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("bound 260"), "{stdout}");
    for sentence in [LATE, EARLY] {
        let expected = format!("[λ {}", all[1]["penalties"][sentence]);
        assert!(
            stdout.contains(&expected),
            "{sentence}: {expected} in {stdout}"
        );
    }
}
