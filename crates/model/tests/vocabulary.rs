//! The optional `vocabulary` section of an instance: what it holds once parsed, every error it
//! can have (with its JSON path), and that writing an instance keeps it.

use prefsched_model::{
    parse_problem, problem_to_json, Diagnostic, FeatureValue, LoadError, Problem, VocabularyTarget,
};
use serde_json::{json, Value};

/// Two tasks with a string, a boolean and an integer feature, and `vocabulary` as given.
fn instance(vocabulary: Value) -> Value {
    json!({
        "name": "cell",
        "agents": [{"id": "human", "kind": "human"}, {"id": "robot1", "kind": "robot"}],
        "tasks": [
            {"id": "t0", "agent": "robot1", "duration": 5,
             "features": {"assembly": "red", "low_stock": true, "priority": 2}},
            {"id": "t1", "agent": "human", "duration": 3,
             "features": {"assembly": "green", "low_stock": false, "priority": 1}}
        ],
        "vocabulary": vocabulary
    })
}

fn parse(value: &Value) -> Result<Problem, LoadError> {
    parse_problem(&value.to_string(), "cell.json")
}

/// The diagnostics of an invalid instance, as (path, message).
fn errors(vocabulary: Value) -> Vec<(String, String)> {
    match parse(&instance(vocabulary)) {
        Err(LoadError::Invalid { diagnostics, .. }) => diagnostics
            .into_iter()
            .map(|Diagnostic { path, message }| (path, message))
            .collect(),
        other => panic!("expected validation errors, got {other:?}"),
    }
}

#[track_caller]
fn single(vocabulary: Value) -> (String, String) {
    let e = errors(vocabulary);
    assert_eq!(e.len(), 1, "{e:#?}");
    e.into_iter().next().unwrap()
}

#[test]
fn features_and_values_get_their_phrases() {
    let p = parse(&instance(json!({
        "low_stock": ["scarce parts", "short supply"],
        "assembly=red": ["crimson unit"],
        "low_stock=false": ["plentiful parts"],
        "priority=2": ["rush jobs"],
        "assembly": ["module"]
    })))
    .unwrap();
    let v = &p.vocabulary;
    assert_eq!(v.entries.len(), 5);
    assert_eq!(
        v.feature_phrases("low_stock"),
        ["scarce parts", "short supply"]
    );
    assert_eq!(v.feature_phrases("assembly"), ["module"]);
    assert_eq!(
        v.value_phrases("assembly", &FeatureValue::Str("red".into())),
        ["crimson unit"]
    );
    // The value is typed as the tasks have it: a boolean, an integer.
    assert_eq!(
        v.value_phrases("low_stock", &FeatureValue::Bool(false)),
        ["plentiful parts"]
    );
    assert_eq!(
        v.value_phrases("priority", &FeatureValue::Int(2)),
        ["rush jobs"]
    );
    assert!(v
        .entries
        .iter()
        .any(|e| e.target == VocabularyTarget::Feature("low_stock".into())));
}

#[test]
fn without_the_section_the_vocabulary_is_empty() {
    let mut doc = instance(json!({}));
    assert!(parse(&doc).unwrap().vocabulary.is_empty());
    doc.as_object_mut().unwrap().remove("vocabulary");
    let p = parse(&doc).unwrap();
    assert!(p.vocabulary.is_empty());
    assert!(problem_to_json(&p).get("vocabulary").is_none());
}

#[test]
fn unknown_features_and_values_are_named_with_their_path() {
    assert_eq!(
        single(json!({"colour": ["hue"]})),
        (
            "vocabulary.colour".into(),
            "unknown feature \"colour\"; the features are: assembly, low_stock, priority".into()
        )
    );
    assert_eq!(
        single(json!({"colour=red": ["crimson"]})),
        (
            "vocabulary[\"colour=red\"]".into(),
            "unknown feature \"colour\"; the features are: assembly, low_stock, priority".into()
        )
    );
    assert_eq!(
        single(json!({"assembly=purple": ["violet unit"]})),
        (
            "vocabulary[\"assembly=purple\"]".into(),
            "feature \"assembly\" has no value \"purple\"; its values are: red, green".into()
        )
    );
    assert_eq!(
        single(json!({"low_stock=maybe": ["perhaps"]})).1,
        "feature \"low_stock\" has no value \"maybe\"; its values are: true, false"
    );
    assert_eq!(
        single(json!({"priority=7": ["someday"]})).1,
        "feature \"priority\" has no value \"7\"; its values are: 2, 1"
    );
}

#[test]
fn empty_and_malformed_phrases_are_refused() {
    assert_eq!(
        single(json!({"low_stock": []})),
        (
            "vocabulary.low_stock".into(),
            "must list at least one phrase".into()
        )
    );
    assert_eq!(
        single(json!({"low_stock": ["scarce", "  "]})),
        (
            "vocabulary.low_stock[1]".into(),
            "a phrase must not be empty".into()
        )
    );
    assert_eq!(
        single(json!({"low_stock": [""]})).1,
        "a phrase must not be empty"
    );
    assert_eq!(
        single(json!({"low_stock": ["--!"]})).1,
        "the phrase \"--!\" has no letters or digits"
    );
    assert_eq!(
        single(json!({"low_stock": [3]})),
        (
            "vocabulary.low_stock[0]".into(),
            "expected a phrase (a string), found number 3".into()
        )
    );
    assert_eq!(
        single(json!({"low_stock": "scarce"})),
        (
            "vocabulary.low_stock".into(),
            "expected an array of phrases, found string \"scarce\"".into()
        )
    );
    assert_eq!(
        single(json!(["scarce"])),
        (
            "vocabulary".into(),
            "expected an object, found an array".into()
        )
    );
}

#[test]
fn a_phrase_belongs_to_one_key() {
    assert_eq!(
        single(json!({"assembly=red": ["crimson unit"], "low_stock": ["Crimson-Unit"]})),
        (
            "vocabulary.low_stock[0]".into(),
            "the phrase \"Crimson-Unit\" is also given for \"assembly=red\" (at \
             vocabulary[\"assembly=red\"][0])"
                .into()
        )
    );
    assert_eq!(
        single(json!({"low_stock": ["scarce", "scarce"]})).1,
        "the phrase \"scarce\" is repeated (at vocabulary.low_stock[0])"
    );
}

#[test]
fn every_vocabulary_error_is_reported_at_once() {
    let e = errors(json!({
        "colour": ["hue"], "assembly=purple": ["violet"], "low_stock": []
    }));
    assert_eq!(e.len(), 3, "{e:#?}");
}

#[test]
fn writing_an_instance_keeps_its_vocabulary() {
    let p = parse(&instance(json!({
        "low_stock": ["scarce parts", "short supply"],
        "assembly=red": ["crimson unit"],
        "priority=2": ["rush jobs"]
    })))
    .unwrap();
    let written = problem_to_json(&p);
    assert_eq!(
        written["vocabulary"],
        json!({
            "low_stock": ["scarce parts", "short supply"],
            "assembly=red": ["crimson unit"],
            "priority=2": ["rush jobs"]
        })
    );
    let again = parse_problem(&written.to_string(), "again.json").unwrap();
    assert_eq!(again, p);
}
