//! Helpers shared by the prefs integration tests.
#![allow(
    dead_code,
    unused_imports,
    reason = "each test binary uses a part of the helpers"
)]

use std::time::Duration;

use prefsched_cp::{Backend, LinearExpr, SolveParams};
use prefsched_model::{check, parse_problem, FeatureValue, Problem, Schedule};
use prefsched_plan::{ObjectiveTerms, ScheduleModel};
use prefsched_prefs::Preferences;
use prefsched_prefs::{Selector, Template, Translator};
use serde_json::{json, Value};

pub(crate) use prefsched_testkit::case_study;

/// Solve `p` within makespan 260 minimising 10·λ + t, λ the penalties of `compiled`, on
/// `backend` for at most `limit`; the schedule must exist and pass the checker. Returns its
/// start times and the λ the solver reports for it.
pub(crate) fn solve_checked(
    p: &Problem,
    compiled: &Preferences,
    backend: &dyn Backend,
    limit: Duration,
) -> (Vec<i64>, i64) {
    let mut sm = ScheduleModel::new(p, Some(260));
    let lambda = compiled.add_to(p, &mut sm).unwrap();
    sm.model
        .minimize(lambda.clone() * 10 + LinearExpr::from(sm.makespan));
    let params = SolveParams {
        time_limit: Some(limit),
        ..SolveParams::default()
    };
    let r = backend.solve(&sm.model, &params).unwrap();
    assert!(r.status.has_solution(), "{}", backend.name());
    let starts = sm.starts_of(&r.values);
    assert!(check(p, &Schedule::from_starts(p, &starts), Some(260)).is_empty());
    (starts, prefsched_cp::eval(&lambda, &r.values))
}

/// A small instance unlike the case study: stations A/B, a `fragile` flag, an integer
/// `priority`, the human called "operator" and two robot arms.
pub(crate) fn cell() -> Problem {
    let tasks: Vec<Value> = [
        ("a0", "arm1", "A", false, 1),
        ("a1", "arm2", "A", true, 2),
        ("a2", "operator", "A", true, 1),
        ("b0", "arm1", "B", false, 2),
        ("b1", "arm2", "B", false, 1),
        ("b2", "operator", "B", true, 3),
        ("b3", "operator", "B", false, 1),
    ]
    .iter()
    .map(|(id, agent, station, fragile, priority)| {
        json!({"id": id, "agent": agent, "duration": 5,
               "features": {"station": station, "fragile": fragile, "priority": priority}})
    })
    .collect();
    let doc = json!({
        "name": "cell",
        "agents": [{"id": "operator", "kind": "human"}, {"id": "arm1", "kind": "robot"},
                   {"id": "arm2", "kind": "robot"}],
        "tasks": tasks,
    });
    parse_problem(&doc.to_string(), "cell.json").unwrap()
}

pub(crate) fn feature(name: &str, value: FeatureValue) -> Selector {
    Selector::Feature {
        name: name.into(),
        value,
    }
}

pub(crate) fn s(name: &str, v: &str) -> Selector {
    feature(name, FeatureValue::Str(v.into()))
}

pub(crate) fn b(name: &str, v: bool) -> Selector {
    feature(name, FeatureValue::Bool(v))
}

pub(crate) fn agent(id: &str) -> Selector {
    Selector::Agent(id.into())
}

/// Check (sentence, template, hard) triples; all failures are reported together.
pub(crate) fn check_all(p: &Problem, table: &[(&str, Template, bool)]) {
    let mut failures = Vec::new();
    for (sentence, expected, hard) in table {
        match prefsched_prefs::OfflineTranslator.translate(p, sentence) {
            Ok(t) if t.preferences.len() == 1 => {
                let got = &t.preferences[0];
                if &got.template != expected || got.hard != *hard {
                    failures.push(format!(
                        "{sentence:?}: got {:?} hard={}, expected {expected:?} hard={hard}",
                        got.template, got.hard
                    ));
                }
            }
            Ok(t) => failures.push(format!("{sentence:?}: got {:?}", t.preferences)),
            Err(e) => failures.push(format!("{sentence:?}: {e}")),
        }
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}
