//! The `meaning` objects of data/prefs/cases.json: preferences to meanings and back, and
//! meanings read from JSON (split from tests/nl.rs).

use prefsched_prefs::{
    meaning_of, preference_from_meaning, selector_from_json, selector_to_json, PrefError,
    Preference, Selector, Template, TranslateError,
};
mod common;
use common::{agent, b, cell, feature, s};
use prefsched_model::FeatureValue;
use prefsched_testkit::{case_study, read_json};
use serde_json::{json, Value};

#[test]
fn meanings_round_trip() {
    let p = case_study();
    let pref = |template, weight, hard| Preference {
        template,
        weight,
        hard,
        origin: "x".into(),
    };
    let doc: Value = read_json("prefs/cases.json");
    let mut prefs: Vec<Preference> = doc["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| preference_from_meaning(&p, &c["meaning"], "x").unwrap())
        .collect();
    prefs.push(pref(
        Template::Avoid {
            tasks: agent("human"),
            from: 100,
            to: 120,
        },
        3,
        true,
    ));
    prefs.push(pref(
        Template::Script {
            source: "let x = 1;".into(),
            description: "d".into(),
        },
        2,
        false,
    ));
    for mut want in prefs {
        want.origin = "x".into();
        let m = meaning_of(&want).unwrap();
        let back = Preference {
            origin: "x".into(),
            ..want.clone()
        };
        match &want.template {
            // a script is not run here (its source is not a valid preference)
            Template::Script { .. } => {
                assert_eq!(
                    m,
                    json!({"script": "let x = 1;", "description": "d", "weight": 2})
                )
            }
            _ => assert_eq!(preference_from_meaning(&p, &m, "x").unwrap(), back, "{m}"),
        }
    }
    // two values of one feature have no object form
    let clash = Selector::All(vec![s("assembly", "red"), s("assembly", "blue")]);
    assert_eq!(selector_to_json(&clash), None);
    assert_eq!(
        selector_to_json(&Selector::All(vec![agent("robot2"), b("low_stock", true)])),
        Some(json!({"agent": "robot2", "low_stock": true}))
    );
}

#[test]
fn meanings_from_json() {
    let p = case_study();
    // a string "true" for a boolean feature is the boolean
    let m = json!({"kind": "late", "tasks": {"low_stock": "true"}, "weight": 4});
    let pref = preference_from_meaning(&p, &m, "x").unwrap();
    assert_eq!(pref.template, Template::Late(b("low_stock", true)));
    assert_eq!(
        (pref.weight, pref.hard, pref.origin.as_str()),
        (4, false, "x")
    );
    // several keys, in either order, give the same canonical selector
    let a = selector_from_json(&p, &json!({"assembly": "red", "agent": "robot2"})).unwrap();
    let c = selector_from_json(&p, &json!({"agent": "robot2", "assembly": "red"})).unwrap();
    assert_eq!(a, c);
    assert_eq!(
        a,
        Selector::All(vec![agent("robot2"), s("assembly", "red")])
    );
    assert!(matches!(
        selector_from_json(&p, &json!({"colour": "red"})),
        Err(TranslateError::Invalid(PrefError::UnknownFeature { .. }))
    ));
    assert!(matches!(
        selector_from_json(&p, &json!({"agent": "robot9"})),
        Err(TranslateError::Invalid(PrefError::UnknownAgent { .. }))
    ));
    let e = preference_from_meaning(
        &p,
        &json!({"kind": "deadline", "tasks": {"assembly": "red"}}),
        "x",
    )
    .unwrap_err();
    assert!(e.to_string().contains("missing \"time\""), "{e}");
    let e = preference_from_meaning(
        &p,
        &json!({"kind": "soon", "tasks": {"assembly": "red"}}),
        "x",
    )
    .unwrap_err();
    assert!(e.to_string().contains("unknown kind"), "{e}");
    // an instance with integer features
    let q = cell();
    assert_eq!(
        selector_from_json(&q, &json!({"priority": "2"})).unwrap(),
        feature("priority", FeatureValue::Int(2))
    );
}
