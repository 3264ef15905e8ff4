//! The offline natural-language translator: the 12 sentences of data/prefs/cases.json,
//! paraphrases of every kind, a different instance with other features and agents, the
//! sentences it must refuse, and the echo.

use prefsched_model::{FeatureValue, Problem};
use prefsched_prefs::{
    canonical_selector, echo, preference_from_meaning, OfflineTranslator, PrefError, Preference,
    Selector, Template, TranslateError, Translator,
};
mod common;
use common::{agent, b, cell, check_all, feature, s};
use prefsched_testkit::{case_study, read_json};
use serde_json::Value;

fn all(parts: Vec<Selector>) -> Selector {
    canonical_selector(Selector::All(parts))
}

fn translate(p: &Problem, sentence: &str) -> Vec<Preference> {
    match OfflineTranslator.translate(p, sentence) {
        Ok(t) => {
            assert_eq!(t.echo.len(), t.preferences.len());
            t.preferences
        }
        Err(e) => panic!("{sentence:?}: {e}"),
    }
}

/// The one preference of a sentence.
fn one(p: &Problem, sentence: &str) -> Preference {
    let mut v = translate(p, sentence);
    assert_eq!(v.len(), 1, "{sentence:?} gave {v:#?}");
    v.remove(0)
}

fn refused(p: &Problem, sentence: &str) -> TranslateError {
    match OfflineTranslator.translate(p, sentence) {
        Ok(t) => panic!("{sentence:?} should be refused, gave {:#?}", t.preferences),
        Err(e) => e,
    }
}

#[test]
fn the_twelve_sentences_of_cases_json_translate_to_their_meaning() {
    let p = case_study();
    let doc: Value = read_json("prefs/cases.json");
    let cases = doc["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 12);
    for case in cases {
        let text = case["text"].as_str().unwrap();
        let expected = preference_from_meaning(&p, &case["meaning"], text).unwrap();
        let got = one(&p, text);
        assert_eq!(got.template, expected.template, "{text}");
        assert_eq!(got.hard, expected.hard, "{text}");
        assert_eq!(got.weight, expected.weight, "{text}");
        assert_eq!(got.origin, text);
    }
}

#[test]
fn paraphrases_of_early() {
    let p = case_study();
    check_all(
        &p,
        &[
            (
                "Please get the green tasks out of the way quickly.",
                Template::Early(s("assembly", "green")),
                false,
            ),
            (
                "Prioritise the orange assembly.",
                Template::Early(s("assembly", "orange")),
                false,
            ),
            (
                "I want the red ones done asap",
                Template::Early(s("assembly", "red")),
                false,
            ),
            (
                "Robot 3 should finish its blue tasks first.",
                Template::Early(all(vec![agent("robot3"), s("assembly", "blue")])),
                false,
            ),
            (
                "Do the inspection tasks before anything else.",
                Template::Early(b("inspection", true)),
                false,
            ),
        ],
    );
}

#[test]
fn paraphrases_of_late() {
    let p = case_study();
    check_all(
        &p,
        &[
            (
                "Postpone the inspection tasks as much as possible.",
                Template::Late(b("inspection", true)),
                false,
            ),
            (
                "Leave the low stock tasks for later.",
                Template::Late(b("low_stock", true)),
                false,
            ),
            (
                "The blue assembly can wait until the end.",
                Template::Late(s("assembly", "blue")),
                false,
            ),
            (
                "Push back my tasks, please.",
                Template::Late(agent("human")),
                false,
            ),
            (
                "Defer the tasks without low-stock parts.",
                Template::Late(b("low_stock", false)),
                false,
            ),
        ],
    );
}

#[test]
fn paraphrases_of_group() {
    let p = case_study();
    check_all(
        &p,
        &[
            (
                "Batch the low-stock tasks.",
                Template::Group(b("low_stock", true)),
                false,
            ),
            (
                "Do the red tasks back to back.",
                Template::Group(s("assembly", "red")),
                false,
            ),
            (
                "Could the inspections happen one after another?",
                Template::Group(b("inspection", true)),
                false,
            ),
            (
                "I'd like my tasks in a row",
                Template::Group(agent("human")),
                false,
            ),
            (
                "Keep the blue assembly tasks close to each other",
                Template::Group(s("assembly", "blue")),
                false,
            ),
        ],
    );
}

#[test]
fn paraphrases_of_precede() {
    let p = case_study();
    let order = |a: Selector, b: Selector| Template::Precede {
        before: a,
        after: b,
    };
    let (red, green, blue, orange) = (
        s("assembly", "red"),
        s("assembly", "green"),
        s("assembly", "blue"),
        s("assembly", "orange"),
    );
    check_all(
        &p,
        &[
            (
                "Do the blue tasks after the green ones.",
                order(green.clone(), blue.clone()),
                false,
            ),
            (
                "Finish the inspection tasks prior to the low stock ones.",
                order(b("inspection", true), b("low_stock", true)),
                false,
            ),
            (
                "First the orange assembly, then the red one.",
                order(orange.clone(), red.clone()),
                false,
            ),
            (
                "Don't start the blue tasks until the green tasks are done.",
                order(green.clone(), blue.clone()),
                false,
            ),
            (
                "After the red tasks, do the green ones.",
                order(red.clone(), green.clone()),
                false,
            ),
            (
                "The blue assembly must come after the green assembly.",
                order(green.clone(), blue.clone()),
                true,
            ),
            (
                "I don't want blue before orange.",
                order(orange, blue),
                false,
            ),
        ],
    );
}

#[test]
fn paraphrases_of_avoid() {
    let p = case_study();
    let avoid = |t: Selector, from, to| Template::Avoid { tasks: t, from, to };
    check_all(
        &p,
        &[
            (
                "I'm on a break from 100 to 120.",
                avoid(agent("human"), 100, 120),
                false,
            ),
            (
                "Nothing for me between 60 and 80, please.",
                avoid(agent("human"), 60, 80),
                false,
            ),
            (
                "Keep the robot 1 tasks out of the window 100-120.",
                avoid(agent("robot1"), 100, 120),
                false,
            ),
            (
                "I cannot work between one hundred and one hundred and twenty.",
                avoid(agent("human"), 100, 120),
                true,
            ),
            (
                "The operator is busy during [30, 45).",
                avoid(agent("human"), 30, 45),
                false,
            ),
        ],
    );
}

#[test]
fn paraphrases_of_deadline() {
    let p = case_study();
    let by = |t: Selector, time| Template::Deadline { tasks: t, time };
    check_all(
        &p,
        &[
            (
                "The orange tasks have to be finished no later than 150.",
                by(s("assembly", "orange"), 150),
                true,
            ),
            (
                "Get red done by t=150",
                by(s("assembly", "red"), 150),
                false,
            ),
            (
                "All blue tasks should end before 200.",
                by(s("assembly", "blue"), 200),
                false,
            ),
            (
                "The deadline for the green assembly is 180.",
                by(s("assembly", "green"), 180),
                false,
            ),
            (
                "Orange within 150 minutes, strictly.",
                by(s("assembly", "orange"), 150),
                true,
            ),
            (
                "I'm not available after two hundred.",
                by(agent("human"), 200),
                false,
            ),
            (
                "Keep my afternoon free after 200.",
                by(agent("human"), 200),
                false,
            ),
            ("I have to leave at 200.", by(agent("human"), 200), true),
            ("I go home at 200.", by(agent("human"), 200), false),
            (
                "The person goes home at 200",
                by(agent("human"), 200),
                false,
            ),
            ("I clock out at 200", by(agent("human"), 200), false),
        ],
    );
}

#[test]
fn paraphrases_of_release() {
    let p = case_study();
    let from = |t: Selector, time| Template::Release { tasks: t, time };
    let low = || b("low_stock", true);
    check_all(
        &p,
        &[
            (
                "The low stock tasks can't begin before 120.",
                from(low(), 120),
                true,
            ),
            (
                "Start the inspection tasks no earlier than 60.",
                from(b("inspection", true), 60),
                false,
            ),
            ("Low-stock work only from 120 on.", from(low(), 120), false),
            (
                "Wait until ninety before starting the green tasks.",
                from(s("assembly", "green"), 90),
                false,
            ),
            (
                "The parts for the low stock tasks arrive at 120.",
                from(low(), 120),
                false,
            ),
            (
                "I'm not available before 50.",
                from(agent("human"), 50),
                false,
            ),
            // a delay "until" a time is a release time
            (
                "Hold off on the low stock tasks until 120.",
                from(low(), 120),
                false,
            ),
            (
                "Postpone the low stock tasks until after 120.",
                from(low(), 120),
                false,
            ),
            // "then" is the time said before
            (
                "Low-stock parts come in at 120, so don't start those tasks before then.",
                from(low(), 120),
                false,
            ),
        ],
    );
}

#[test]
fn several_preferences_in_one_sentence() {
    let p = case_study();
    let v = translate(&p, "Finish red first and delay the low-stock tasks.");
    let t: Vec<&Template> = v.iter().map(|p| &p.template).collect();
    assert_eq!(
        t,
        [
            &Template::Early(s("assembly", "red")),
            &Template::Late(b("low_stock", true))
        ]
    );
    // A clause without tasks is about the tasks of the clause before.
    let v = translate(&p, "Do the green tasks early, but not after 150.");
    assert_eq!(v[0].template, Template::Early(s("assembly", "green")));
    assert_eq!(
        v[1].template,
        Template::Deadline {
            tasks: s("assembly", "green"),
            time: 150
        }
    );
    // Strength words carry to the clauses after them.
    let v = translate(&p, "I must have orange done by 150 and blue by 200.");
    assert_eq!(v.len(), 2);
    assert!(v.iter().all(|p| p.hard));
    assert_eq!(
        v[1].template,
        Template::Deadline {
            tasks: s("assembly", "blue"),
            time: 200
        }
    );
    let v = translate(&p, "Delay red; make sure the blue tasks are done by 180.");
    assert!(!v[0].hard && v[1].hard);
    // chains of orderings
    let order = |a: &str, b: &str| Template::Precede {
        before: s("assembly", a),
        after: s("assembly", b),
    };
    for sentence in [
        "Do red, then green, then blue.",
        "red before green before blue",
        "Blue after green after red.",
    ] {
        let mut t: Vec<Template> = translate(&p, sentence)
            .into_iter()
            .map(|p| p.template)
            .collect();
        t.sort_by_key(|t| format!("{t:?}"));
        let mut expected = vec![order("red", "green"), order("green", "blue")];
        expected.sort_by_key(|t| format!("{t:?}"));
        assert_eq!(t, expected, "{sentence}");
    }
    // "before that" keeps the earlier time and applies it to the later clause
    let v = translate(&p, "Finish red by 100, and before that do green.");
    assert_eq!(
        v.iter().map(|p| &p.template).collect::<Vec<_>>(),
        [
            &Template::Deadline {
                tasks: s("assembly", "red"),
                time: 100
            },
            &Template::Deadline {
                tasks: s("assembly", "green"),
                time: 100
            }
        ]
    );
}

#[test]
fn weights_and_hardness() {
    let p = case_study();
    let w = |sentence: &str| one(&p, sentence).weight;
    assert_eq!(
        w("It is very important that the red tasks finish early."),
        5
    );
    assert_eq!(w("I'd really like the inspection tasks together."), 5);
    assert_eq!(w("Delay the blue tasks, it's important."), 3);
    assert_eq!(w("Slightly delay the blue tasks."), 1);
    assert_eq!(w("Delay the green tasks, weight 3."), 3);
    assert_eq!(w("Delay the green tasks."), 1);
    // hard only for the kinds that can be met fully
    assert!(!one(&p, "If possible, finish the orange tasks by 150.").hard);
    assert!(one(&p, "The orange tasks must be done by 150.").hard);
    assert!(!one(&p, "Red must be finished as soon as possible.").hard);
    assert!(one(&p, "Never schedule my tasks between 100 and 120.").hard);
    let e = refused(&p, "Ideally the orange tasks must be done by 150.");
    assert!(e.to_string().contains("both hard"), "{e}");
    assert!(matches!(
        refused(&p, "Delay the green tasks, weight 0."),
        TranslateError::Invalid(PrefError::BadWeight(0))
    ));
    // One limit for every weight, also one said in the sentence.
    let e = refused(&p, "Delay the green tasks, weight 99999999999.");
    assert!(
        matches!(
            e,
            TranslateError::Invalid(PrefError::BadWeight(99_999_999_999))
        ),
        "{e:?}"
    );
    assert!(e.to_string().contains("from 1 to 1000000"), "{e}");
    // A weight that is no whole number is said to be one, not read as a time.
    for bad in ["weight -3", "weight 99999999999999999999999", "weight 2.5"] {
        let e = refused(&p, &format!("Delay the green tasks, {bad}."));
        let msg = e.to_string();
        assert!(
            msg.contains("a weight must be a whole number"),
            "{bad}: {msg}"
        );
        assert!(!msg.contains("time"), "{bad}: {msg}");
    }
    // Relative importance says how much, and wins over an intensity word beside it.
    assert_eq!(w("Delay the blue tasks, it matters twice as much."), 2);
    assert_eq!(
        w("Delay the blue tasks, it is three times as important."),
        3
    );
    assert_eq!(w("Delay the blue tasks, ten times as important."), 10);
    assert_eq!(w("Delay the blue tasks, it is less important."), 1);
    assert_eq!(w("Delay the blue tasks, half as important."), 1);
}

#[test]
fn another_instance_with_other_features_and_agents() {
    let p = cell();
    let order = |a: Selector, b: Selector| Template::Precede {
        before: a,
        after: b,
    };
    check_all(
        &p,
        &[
            (
                "Do the fragile tasks as early as possible.",
                Template::Early(b("fragile", true)),
                false,
            ),
            (
                "Station B tasks should come after station A tasks.",
                order(s("station", "A"), s("station", "B")),
                false,
            ),
            (
                "I'm away between 30 and 50.",
                Template::Avoid {
                    tasks: agent("operator"),
                    from: 30,
                    to: 50,
                },
                false,
            ),
            (
                "The person is unavailable from 10 to 20.",
                Template::Avoid {
                    tasks: agent("operator"),
                    from: 10,
                    to: 20,
                },
                false,
            ),
            (
                "Arm one should do its tasks back to back.",
                Template::Group(agent("arm1")),
                false,
            ),
            (
                "Non-fragile tasks can wait until the end.",
                Template::Late(b("fragile", false)),
                false,
            ),
            (
                "The operator must finish the fragile tasks by 40.",
                Template::Deadline {
                    tasks: all(vec![agent("operator"), b("fragile", true)]),
                    time: 40,
                },
                true,
            ),
            (
                "Delay the A tasks.",
                Template::Late(s("station", "A")),
                false,
            ),
            (
                "Priority 3 tasks first, please.",
                Template::Early(feature("priority", FeatureValue::Int(3))),
                false,
            ),
            (
                "arm2's station-B jobs must not start before 25.",
                Template::Release {
                    tasks: all(vec![agent("arm2"), s("station", "B")]),
                    time: 25,
                },
                true,
            ),
        ],
    );
    // The case study's words mean nothing here.
    let e = refused(&p, "Finish the red assembly first.").to_string();
    assert!(e.contains("red") && e.contains("station (A, B)"), "{e}");
    let e = refused(&p, "Finish robot1's tasks first.").to_string();
    assert!(
        e.contains("robot1") && e.contains("operator, arm1, arm2"),
        "{e}"
    );
    let e = refused(&p, "Do station C first.").to_string();
    assert!(
        e.contains("unknown station \"C\"") && e.contains("A, B"),
        "{e}"
    );
    // two robots: "the robot", "the arms" do not pick one; next to an id they are its name
    let e = refused(&p, "The robot should do its tasks early.").to_string();
    assert!(e.contains("arm1, arm2"), "{e}");
    let e = refused(&p, "The arms should do station A early.").to_string();
    assert!(
        e.contains("\"arms\" is ambiguous") && e.contains("arm1, arm2"),
        "{e}"
    );
    assert_eq!(
        one(&p, "Robot arm 1 should start late.").template,
        Template::Late(agent("arm1"))
    );
    let e = refused(&p, "Do the heavy tasks first.").to_string();
    assert!(
        e.contains("unknown word \"heavy\" in a task description"),
        "{e}"
    );
}

#[test]
fn unknown_and_unsupported_sentences_are_refused_with_what_was_recognised() {
    let p = case_study();
    let not_understood = |sentence: &str| match refused(&p, sentence) {
        e @ TranslateError::NotUnderstood { .. } => e,
        e => panic!("{sentence:?}: expected NotUnderstood, got {e:?}"),
    };
    let e = not_understood("Make it nicer");
    let msg = e.to_string();
    assert!(
        msg.starts_with("could not understand \"Make it nicer\""),
        "{msg}"
    );
    assert!(msg.contains("no kind") && msg.contains("no tasks"), "{msg}");
    assert!(
        msg.contains("nicer") && msg.ends_with("recognised: nothing"),
        "{msg}"
    );

    let msg = not_understood("Finish the purple assembly first").to_string();
    assert!(msg.contains("unknown assembly \"purple\""), "{msg}");
    assert!(msg.contains("red, green, orange, blue"), "{msg}");
    assert!(
        msg.contains("recognised: ") && msg.contains("early (\"first\")"),
        "{msg}"
    );

    let msg = not_understood("Finish purple first").to_string();
    assert!(
        msg.contains("no tasks named") && msg.contains("purple"),
        "{msg}"
    );
    assert!(msg.contains("assembly (red, green, orange, blue)"), "{msg}");

    let e = not_understood("Do the red tasks together as late as possible.");
    let TranslateError::NotUnderstood {
        reason, recognised, ..
    } = &e
    else {
        unreachable!()
    };
    assert!(
        reason.contains("two kinds") && reason.contains("group"),
        "{e}"
    );
    assert!(
        recognised.contains(&"feature assembly = red".to_string()),
        "{recognised:?}"
    );
    let e = not_understood("Delay the red tasks by 150.").to_string();
    assert!(
        e.contains("two kinds")
            && e.ends_with(
                "recognised: late (\"Delay\"), feature assembly = red, a deadline 150 (\"by 150\")"
            ),
        "{e}"
    );

    for (sentence, needle) in [
        ("Finish the red and green tasks first.", "several task sets"),
        ("Finish the red blue tasks first.", "no task has both"),
        ("Finish everything early.", "every task"),
        ("I'm busy.", "needs a time window"),
        ("Do blue before.", "needs tasks on both sides"),
        ("Start red before 100.", "latest start"),
        ("Finish red by 10:30.", "10:30"),
        ("Finish the red tasks by 2 pm.", "not converted"),
        ("Do the red tasks 3 times first.", "number 3"),
        ("Don't delay the red tasks.", "negated late"),
        ("Orange by time 150 before 200.", "several times"),
        ("Green before blue after red.", "more than one ordering"),
        (
            "I'm free after 200.",
            "\"free\" can mean available or blocked",
        ),
        (
            "Do the final inspection tasks last.",
            "unknown word \"final\"",
        ),
    ] {
        let msg = not_understood(sentence).to_string();
        assert!(msg.contains(sentence), "{msg}");
        assert!(msg.contains(needle), "{sentence:?}: {msg}");
    }

    // A task set that fits the grammar but not the problem: robot1 does no inspection.
    match refused(&p, "robot1's inspection tasks early") {
        TranslateError::Invalid(PrefError::EmptySet(what)) => {
            assert!(
                what.contains("robot1") && what.contains("inspection"),
                "{what}"
            )
        }
        e => panic!("expected an empty set, got {e:?}"),
    }
}

#[test]
fn echo_names_the_set_its_size_and_the_strength() {
    let p = case_study();
    let pref = |template, weight, hard| Preference {
        template,
        weight,
        hard,
        origin: "test".into(),
    };
    assert_eq!(
        echo(&p, &pref(Template::Late(b("low_stock", true)), 1, false)).unwrap(),
        "tasks with low_stock = true (4 tasks): start as late as possible, weight 1"
    );
    let avoid = Template::Avoid {
        tasks: agent("human"),
        from: 100,
        to: 120,
    };
    assert_eq!(
        echo(&p, &pref(avoid, 1, true)).unwrap(),
        "tasks with agent = human (12 tasks): none runs between 100 and 120, hard"
    );
    let red2 = all(vec![s("assembly", "red"), agent("robot2")]);
    let n = red2.resolve(&p).unwrap().len();
    assert_eq!(
        echo(&p, &pref(Template::Early(red2), 5, false)).unwrap(),
        format!("tasks with agent = robot2 and assembly = red ({n} tasks): finish as early as possible, weight 5")
    );
    let order = Template::Precede {
        before: s("assembly", "green"),
        after: s("assembly", "blue"),
    };
    assert_eq!(
        echo(&p, &pref(order, 2, false)).unwrap(),
        "tasks with assembly = green (11 tasks) end before tasks with assembly = blue (11 tasks) start, weight 2"
    );
    // early cannot be hard: the echo shows its weight
    assert!(echo(&p, &pref(Template::Group(agent("robot1")), 3, true))
        .unwrap()
        .ends_with("do close together, weight 3"));
    assert!(matches!(
        echo(
            &p,
            &pref(Template::Early(s("assembly", "purple")), 1, false)
        ),
        Err(PrefError::EmptySet(_))
    ));
    // The translator's echo is the same function's.
    let t = OfflineTranslator
        .translate(&p, "All orange tasks must be done by time 150.")
        .unwrap();
    assert_eq!(
        t.echo,
        ["tasks with assembly = orange (11 tasks): every task ends by 150, hard"]
    );
}

#[test]
fn text_with_no_preference_in_it_is_refused() {
    let p = case_study();
    // Punctuation only, invisible format characters, whitespace around them, only fillers
    // and small words: nothing stated, which is not "not understood".
    for text in [
        ")",
        "(",
        "?!",
        "!!!...???",
        "\u{200b}",
        "\u{feff}\u{200d}",
        " ) \u{2060} ",
        "please and thank you",
        "Thank you, please!",
    ] {
        let e = refused(&p, text);
        assert!(
            matches!(e, TranslateError::NoPreference { .. }),
            "{text:?}: {e:?}"
        );
        assert!(
            e.to_string().contains("no preference found"),
            "{text:?}: {e}"
        );
    }
    // A time before 0 is refused, not read without its sign.
    for text in [
        "Finish the red tasks by time -5",
        "The red assembly must be done by \u{2212}5",
    ] {
        let e = refused(&p, text);
        assert!(e.to_string().contains("before time 0"), "{text:?}: {e}");
    }
    // A word it does not know is not "nothing": that stays "could not understand".
    assert!(matches!(
        refused(&p, "make it nicer please"),
        TranslateError::NotUnderstood { .. }
    ));
    let e = refused(&p, ")");
    assert_eq!(e.to_string(), "no preference found in \")\"");
    // Control characters quoted back are escaped: a sentence cannot drive the terminal.
    let e = refused(&p, "\u{0}\u{1b}[31mred early").to_string();
    assert!(!e.chars().any(char::is_control), "{e:?}");
    assert!(e.contains("\\u{1b}"), "{e}");
    // A real sentence around punctuation still reads.
    assert_eq!(
        translate(&p, "(Finish assembly red as soon as possible.)").len(),
        1
    );
}

/// A preference written as JSON (`--prefs`, a stored session, a model's answer) must mean
/// what a sentence could: a window that starts before it ends, times from 0, "before"
/// between two different sets, and only the fields its kind has.
#[test]
fn json_preferences_that_mean_nothing_are_refused() {
    let p = case_study();
    let red = serde_json::json!({"assembly": "red"});
    for (meaning, says) in [
        (
            serde_json::json!({"kind": "avoid", "tasks": red, "start": 120, "end": 100}),
            "must start before it ends",
        ),
        (
            serde_json::json!({"kind": "avoid", "tasks": red, "start": 100, "end": 100}),
            "must start before it ends",
        ),
        (
            serde_json::json!({"kind": "precede", "before": red, "after": red}),
            "cannot come before itself",
        ),
        (
            serde_json::json!({"kind": "deadline", "tasks": red, "time": -5}),
            "\"time\" must be a time from 0",
        ),
        (
            serde_json::json!({"kind": "release", "tasks": red, "time": 99_999_999_999_999i64}),
            "\"time\" must be a time from 0",
        ),
        (
            serde_json::json!({"kind": "early", "tasks": red, "bogus": 1}),
            "unknown field \"bogus\" for kind \"early\"",
        ),
        // Hard only where the kind can hold as a rule, as for sentences and sessions.
        (
            serde_json::json!({"kind": "early", "tasks": red, "hard": true}),
            "cannot be hard",
        ),
        (
            serde_json::json!({"kind": "group", "tasks": red, "hard": true}),
            "cannot be hard",
        ),
    ] {
        let e = preference_from_meaning(&p, &meaning, "test").unwrap_err();
        assert!(e.to_string().contains(says), "{meaning}: {e}");
    }
    // The same kinds with sensible values read.
    for meaning in [
        serde_json::json!({"kind": "avoid", "tasks": red, "start": 100, "end": 120}),
        serde_json::json!({"kind": "precede", "before": red, "after": {"assembly": "blue"}}),
        serde_json::json!({"kind": "deadline", "tasks": red, "time": 0, "hard": true}),
    ] {
        assert!(
            preference_from_meaning(&p, &meaning, "test").is_ok(),
            "{meaning}"
        );
    }
}
