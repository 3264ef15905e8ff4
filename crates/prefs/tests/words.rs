//! The words a sentence may use: the words the offline translator skipped (reported when they
//! were most of the sentence), general synonyms of the cue words, and the cell's own words
//! from the instance's `vocabulary` section.

use prefsched_model::{parse_problem, FeatureValue, Problem};
use prefsched_prefs::{
    ignored_note, preference_from_meaning, OfflineTranslator, Template, TranslateError,
    Translation, Translator,
};
mod common;
use common::{b, case_study, feature, s};
use prefsched_testkit::read_json;
use serde_json::{json, Value};

fn translation(p: &Problem, sentence: &str) -> Translation {
    OfflineTranslator
        .translate(p, sentence)
        .unwrap_or_else(|e| panic!("{sentence:?}: {e}"))
}

/// The template of a sentence's one preference.
fn template(p: &Problem, sentence: &str) -> Template {
    let t = translation(p, sentence);
    assert_eq!(t.preferences.len(), 1, "{sentence:?}: {:#?}", t.preferences);
    t.preferences[0].template.clone()
}

/// Check (sentence, template) pairs; all failures are reported together.
fn check_all(p: &Problem, table: &[(&str, Template)]) {
    let mut failures = Vec::new();
    for (sentence, expected) in table {
        match OfflineTranslator.translate(p, sentence) {
            Ok(t) if t.preferences.len() == 1 && &t.preferences[0].template == expected => {
                if !t.ignored.is_empty() {
                    failures.push(format!("{sentence:?}: ignored {:?}", t.ignored));
                }
            }
            Ok(t) => failures.push(format!(
                "{sentence:?}: got {:?}, expected {expected:?}",
                t.preferences
            )),
            Err(e) => failures.push(format!("{sentence:?}: {e}")),
        }
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

// --- ignored words

#[test]
fn a_sentence_read_by_skipping_most_of_its_words_says_which() {
    let p = case_study();
    let t = translation(
        &p,
        "Banana purple wobble: finish the red assembly tasks as early as possible",
    );
    assert_eq!(
        t.preferences[0].template,
        Template::Early(s("assembly", "red"))
    );
    assert_eq!(t.ignored, ["Banana", "purple", "wobble"]);
    assert_eq!(
        t.echo,
        [
            "tasks with assembly = red (11 tasks): finish as early as possible, weight 1 \
          (ignored: \"Banana\", \"purple\", \"wobble\")"
        ]
    );
    // Another kind, words spread through the sentence, each listed once as written.
    let t = translation(
        &p,
        "Zorp the inspection tasks, blarg wibble zorp, together quux",
    );
    assert_eq!(
        t.preferences[0].template,
        Template::Group(b("inspection", true))
    );
    assert_eq!(t.ignored, ["Zorp", "blarg", "wibble", "quux"]);
    assert!(t.echo[0].ends_with("(ignored: \"Zorp\", \"blarg\", \"wibble\", \"quux\")"));
    // A word said again and again counts each time.
    let t = translation(&p, "Blah blah blah, red first");
    assert_eq!(t.ignored, ["Blah"]);
    // Every preference of the sentence carries the note.
    let t = translation(
        &p,
        "Foo bar baz qux quux: red first and delay the low-stock tasks",
    );
    assert_eq!(t.preferences.len(), 2);
    assert!(
        t.echo
            .iter()
            .all(|e| e.ends_with("(ignored: \"Foo\", \"bar\", \"baz\", \"qux\", \"quux\")")),
        "{:?}",
        t.echo
    );
}

#[test]
fn a_clean_sentence_reports_no_ignored_words() {
    let p = case_study();
    // The sentences of cases.json keep their meaning and skip nothing worth saying.
    let doc: Value = read_json("prefs/cases.json");
    for case in doc["cases"].as_array().unwrap() {
        let text = case["text"].as_str().unwrap();
        let t = translation(&p, text);
        let expected = preference_from_meaning(&p, &case["meaning"], text).unwrap();
        assert_eq!(t.preferences.len(), 1, "{text}");
        assert_eq!(t.preferences[0].template, expected.template, "{text}");
        assert!(t.ignored.is_empty(), "{text}: {:?}", t.ignored);
        assert!(!t.echo[0].contains("ignored"), "{text}: {}", t.echo[0]);
    }
    // A stray word beside a clear preference is no warning sign; neither is chit-chat.
    for sentence in [
        "Finish red first, cheers",
        "Hello! Well, maybe do the blue assembly as late as possible, thanks",
        "Honestly, I guess the inspections could happen together, yeah",
    ] {
        let t = translation(&p, sentence);
        assert!(t.ignored.is_empty(), "{sentence}: {:?}", t.ignored);
        assert!(!t.echo[0].contains("ignored"), "{sentence}: {}", t.echo[0]);
    }
}

#[test]
fn the_ignored_note_is_printable() {
    assert_eq!(ignored_note(&[]), None);
    assert_eq!(
        ignored_note(&["banana".into(), "purple".into()]).as_deref(),
        Some("(ignored: \"banana\", \"purple\")")
    );
    let note = ignored_note(&["a\u{1b}[31mb".into()]).unwrap();
    assert!(!note.contains('\u{1b}'), "{note:?}");
}

// --- general synonyms of the cue words

#[test]
fn general_synonyms_of_the_cue_words() {
    let p = case_study();
    let red = || s("assembly", "red");
    let blue = || s("assembly", "blue");
    check_all(
        &p,
        &[
            // early
            (
                "Get the green tasks done shortly.",
                Template::Early(s("assembly", "green")),
            ),
            (
                "Do the orange assembly swiftly, please.",
                Template::Early(s("assembly", "orange")),
            ),
            (
                "Handle the inspection tasks in advance.",
                Template::Early(b("inspection", true)),
            ),
            ("Start on the red ones at once.", Template::Early(red())),
            ("Fast-track the blue assembly.", Template::Early(blue())),
            ("I want the red tasks over with.", Template::Early(red())),
            (
                "Do the blue tasks at the earliest opportunity.",
                Template::Early(blue()),
            ),
            // late
            (
                "Shelve the low-stock tasks.",
                Template::Late(b("low_stock", true)),
            ),
            ("Keep the blue ones toward the end.", Template::Late(blue())),
            ("Put the red tasks at the very end.", Template::Late(red())),
            (
                "The inspections should wait until the end.",
                Template::Late(b("inspection", true)),
            ),
            // group
            (
                "Do all the green tasks at the same time.",
                Template::Group(s("assembly", "green")),
            ),
            (
                "Run the inspections in succession.",
                Template::Group(b("inspection", true)),
            ),
            (
                "I'd like the red tasks done continuously.",
                Template::Group(red()),
            ),
            (
                "Do the orange assembly all at once.",
                Template::Group(s("assembly", "orange")),
            ),
            (
                "Handle the blue tasks one right after the other.",
                Template::Group(blue()),
            ),
            (
                "Do the low-stock tasks without stopping.",
                Template::Group(b("low_stock", true)),
            ),
        ],
    );
}

// --- the instance's vocabulary

/// The case study with a `vocabulary` section.
fn with_vocabulary(vocabulary: Value) -> Problem {
    let mut doc: Value = read_json("case-study.json");
    doc["vocabulary"] = vocabulary;
    parse_problem(&doc.to_string(), "case-study.json").unwrap_or_else(|e| panic!("{e}"))
}

fn cell_words() -> Problem {
    with_vocabulary(json!({
        "low_stock": ["scarce parts", "short supply"],
        "low_stock=false": ["plentiful parts"],
        "assembly=red": ["crimson unit"],
        "assembly": ["module"],
        "inspection": ["quality check"]
    }))
}

#[test]
fn a_vocabulary_phrase_means_what_the_canonical_word_means() {
    let p = cell_words();
    let plain = case_study();
    for (said, canonical) in [
        (
            "Leave the scarce parts for later.",
            "Leave the low-stock parts for later.",
        ),
        (
            "Delay the tasks in short supply.",
            "Delay the low-stock tasks.",
        ),
        (
            "Do the tasks without scarce parts last.",
            "Do the tasks without low-stock parts last.",
        ),
        (
            "Postpone the plentiful parts.",
            "Postpone the tasks without low-stock parts.",
        ),
        (
            "Finish the crimson units first.",
            "Finish the red assembly first.",
        ),
        (
            "Do the red module tasks together.",
            "Do the red assembly tasks together.",
        ),
        (
            "Quality checks must come before the crimson unit tasks.",
            "Inspection tasks must come before the red tasks.",
        ),
    ] {
        let got = translation(&p, said);
        let want = translation(&plain, canonical);
        let templates = |t: &Translation| -> Vec<Template> {
            t.preferences.iter().map(|p| p.template.clone()).collect()
        };
        assert_eq!(
            templates(&got),
            templates(&want),
            "{said:?} / {canonical:?}"
        );
        assert_eq!(
            got.preferences[0].hard, want.preferences[0].hard,
            "{said:?}"
        );
        assert!(got.ignored.is_empty(), "{said:?}: {:?}", got.ignored);
    }
    assert_eq!(
        template(&p, "Leave the scarce parts for later."),
        Template::Late(b("low_stock", true))
    );
    // The module is a name of the feature: without a value it names no tasks.
    let e = OfflineTranslator
        .translate(&p, "Finish the module first.")
        .unwrap_err();
    assert!(e.to_string().contains("names the feature assembly"), "{e}");
}

#[test]
fn without_the_section_the_phrases_mean_nothing() {
    let plain = case_study();
    for sentence in [
        "Leave the scarce parts for later.",
        "Finish the crimson units first.",
        "Postpone the plentiful parts.",
    ] {
        match OfflineTranslator.translate(&plain, sentence) {
            Err(TranslateError::NotUnderstood { .. }) => {}
            other => panic!("{sentence:?} should not be understood, got {other:?}"),
        }
    }
}

#[test]
fn a_vocabulary_phrase_that_is_also_another_word_is_ambiguous() {
    // "green" is also a value of assembly: the translator says so rather than choose.
    let p = with_vocabulary(json!({"assembly=red": ["green"]}));
    let e = OfflineTranslator
        .translate(&p, "Finish green first.")
        .unwrap_err()
        .to_string();
    assert!(e.contains("ambiguous"), "{e}");
    // Integer values get phrases too.
    let p = {
        let mut doc: Value = read_json("case-study.json");
        for (k, t) in doc["tasks"].as_array_mut().unwrap().iter_mut().enumerate() {
            t["features"]["priority"] = json!(k as i64 % 2);
        }
        doc["vocabulary"] = json!({"priority=1": ["rush jobs"]});
        parse_problem(&doc.to_string(), "case-study.json").unwrap()
    };
    assert_eq!(
        template(&p, "Do the rush jobs first."),
        Template::Early(feature("priority", FeatureValue::Int(1)))
    );
}

#[cfg(feature = "llm")]
#[test]
fn the_llm_prompt_lists_the_vocabulary() {
    let prompt = prefsched_prefs::nl::llm::system_prompt(&cell_words());
    assert!(
        prompt.contains("\"scarce parts\", \"short supply\" mean low_stock"),
        "{prompt}"
    );
    assert!(
        prompt.contains("\"crimson unit\" mean assembly=red"),
        "{prompt}"
    );
    assert!(!prefsched_prefs::nl::llm::system_prompt(&case_study()).contains("own words"));
}
