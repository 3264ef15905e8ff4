//! What each word of a sentence is about: a negation negates only its own piece of the
//! sentence, a weight belongs to its clause, and what a preference cannot say (an exception,
//! "the rest", a choice, indifference) is refused instead of being read as its opposite. Each
//! rule is said in sentences of several shapes, on the case study and on a cell whose values
//! are single letters.

use prefsched_model::Problem;
use prefsched_prefs::{OfflineTranslator, Preference, Selector, Template, Translation, Translator};
mod common;
use common::{agent, b, cell, check_all as check, s};
use prefsched_testkit::case_study;

fn read(p: &Problem, sentence: &str) -> Translation {
    OfflineTranslator
        .translate(p, sentence)
        .unwrap_or_else(|e| panic!("{sentence:?}: {e}"))
}

fn prefs(p: &Problem, sentence: &str) -> Vec<Preference> {
    read(p, sentence).preferences
}

fn precede(before: Selector, after: Selector) -> Template {
    Template::Precede { before, after }
}

fn colour(v: &str) -> Selector {
    s("assembly", v)
}

/// Every sentence is refused with a message that holds `why`.
fn refuse(p: &Problem, table: &[(&str, &str)]) {
    let mut failures = Vec::new();
    for (sentence, why) in table {
        match OfflineTranslator.translate(p, sentence) {
            Ok(t) => failures.push(format!("{sentence:?} read as {:?}", t.preferences)),
            Err(e) if !e.to_string().contains(why) => {
                failures.push(format!("{sentence:?}: {e} (expected {why:?})"))
            }
            Err(_) => {}
        }
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

#[test]
fn a_negation_turns_round_only_what_is_in_its_own_piece() {
    let p = case_study();
    let red_blue = || precede(colour("red"), colour("blue"));
    check(
        &p,
        &[
            // Emphasis, politeness and remarks in a piece of their own leave the order alone.
            ("Red before blue, not after", red_blue(), false),
            (
                "Red before blue, not the other way round",
                red_blue(),
                false,
            ),
            ("Red before blue and not vice versa", red_blue(), false),
            (
                "If it's not too much trouble, do red before blue",
                red_blue(),
                false,
            ),
            (
                "if it is not too much trouble do red before blue",
                red_blue(),
                false,
            ),
            (
                "Not sure if this is possible, but red before blue would be great",
                red_blue(),
                false,
            ),
            (
                "Red before blue, if that's not a problem",
                red_blue(),
                false,
            ),
            ("Don't forget: red before blue", red_blue(), false),
            ("Don't forget to do red before blue", red_blue(), false),
            ("Do red before blue. Don't change that.", red_blue(), false),
            ("I don't want gaps; red before blue", red_blue(), false),
            (
                "Red before blue, otherwise nothing works",
                red_blue(),
                false,
            ),
            ("Red can be done before blue, no problem", red_blue(), false),
            // A negation of the ordering itself still turns it round, before or after it.
            ("Don't do blue before red", red_blue(), false),
            ("Blue should not come before red", red_blue(), false),
            ("Blue before red would be a mistake", red_blue(), false),
            ("Blue before red is not allowed", red_blue(), true),
            ("Do not ever put blue before red", red_blue(), true),
            ("Never do blue before red", red_blue(), true),
            // Time words likewise.
            (
                "Finish red before 100, not after",
                Template::Deadline {
                    tasks: colour("red"),
                    time: 100,
                },
                false,
            ),
            (
                "Finish red by 100, not later",
                Template::Deadline {
                    tasks: colour("red"),
                    time: 100,
                },
                false,
            ),
            (
                "Blue after 100, no exceptions",
                Template::Release {
                    tasks: colour("blue"),
                    time: 100,
                },
                true,
            ),
            (
                "Don't start the blue tasks before 100",
                Template::Release {
                    tasks: colour("blue"),
                    time: 100,
                },
                false,
            ),
            // "not last" only stresses "first".
            ("Red first, not last", Template::Early(colour("red")), false),
        ],
    );
}

#[test]
fn weights_belong_to_their_clause_and_rules_to_their_sentence() {
    let p = case_study();
    let got = |sentence: &str| -> Vec<(Template, i64, bool)> {
        prefs(&p, sentence)
            .into_iter()
            .map(|x| (x.template, x.weight, x.hard))
            .collect()
    };
    assert_eq!(
        got("It's really important that red finishes early, and blue can wait"),
        [
            (Template::Early(colour("red")), 5, false),
            (Template::Late(colour("blue")), 1, false)
        ]
    );
    assert_eq!(
        got("Red first, weight 3, and blue last"),
        [
            (Template::Early(colour("red")), 3, false),
            (Template::Late(colour("blue")), 1, false)
        ]
    );
    // A must-word still reaches the clauses that follow it in its sentence…
    assert_eq!(
        got("I must have orange by 150 and red by 200"),
        [
            (
                Template::Deadline {
                    tasks: colour("orange"),
                    time: 150
                },
                1,
                true
            ),
            (
                Template::Deadline {
                    tasks: colour("red"),
                    time: 200
                },
                1,
                true
            )
        ]
    );
    // …but not the next sentence.
    assert_eq!(
        got("Red must precede blue. Green before orange."),
        [
            (precede(colour("red"), colour("blue")), 1, true),
            (precede(colour("green"), colour("orange")), 1, false)
        ]
    );
    // Saying that it is not important lowers the weight; stressing it raises it.
    assert_eq!(
        got("Red before blue, it's not that important"),
        [(precede(colour("red"), colour("blue")), 1, false)]
    );
    assert_eq!(
        got("Red before blue – I can't stress this enough"),
        [(precede(colour("red"), colour("blue")), 5, false)]
    );
}

#[test]
fn what_a_preference_cannot_say_is_refused_not_reversed() {
    let p = case_study();
    refuse(
        &p,
        &[
            // Exceptions: the excluded tasks must not become the selected ones.
            (
                "Everything except the red assembly should be early",
                "except",
            ),
            ("Everything apart from red first", "apart from"),
            (
                "Do all the inspections, except the red ones, together",
                "except",
            ),
            ("Inspections first, excluding the red ones", "excluding"),
            ("Except for red, do everything early", "Except for"),
            // The tasks not named are not those of the clause before.
            ("Red first, and the rest later", "the tasks not named"),
            ("Do red first and the others later", "the tasks not named"),
            (
                "Red first and the remaining ones last",
                "the tasks not named",
            ),
            (
                "Keep the red tasks together and everything else too",
                "the tasks not named",
            ),
            // A value that does not exist in a later clause is not the earlier clause's.
            ("Red first and purple last", "purple"),
            ("Blue early, magenta late", "magenta"),
            // A choice is not both.
            ("Red first or blue first", "choice"),
            // A question after a wish is not a wish; a sentence that opens with "no" takes
            // back the one before; "or not" leaves it open; "do not do it" takes it back.
            (
                "Finish red first. Why is blue late?",
                "\"Why is blue late?\" is a question",
            ),
            ("Finish red first. No, blue first.", "takes back"),
            ("Red first. Nope - blue first.", "takes back"),
            ("Red first, or not", "not wanted either way"),
            ("Red first, and do not do it", "Red first"),
            (
                "Finish red early weight 3 weight 5",
                "two weights (3 and 5)",
            ),
            // A "when" clause that says how tasks lie is a condition.
            ("When blue is late, do red first", "condition"),
            (
                "Whenever the red tasks come first, keep the inspections together",
                "condition",
            ),
            // Indifference and rejection are not requests.
            (
                "It doesn't matter if red comes before blue",
                "not wanted either way",
            ),
            ("I don't care whether blue is late", "not wanted either way"),
            ("Red first is a bad idea", "negated early"),
            ("I dislike having the inspections last", "negated late"),
            ("Please refrain from doing red first", "negated early"),
            ("Stop doing red first", "negated early"),
            // A break has an end; a latest start is not a deadline.
            ("I need a break after 100", "ends some time"),
            ("red should never start after 100", "latest start"),
            // A restriction after the tasks would widen the set if it were skipped.
            ("Do the red tasks that are heavy first", "heavy"),
            // Lifting a wish is not stating it (nor its opposite).
            ("Red before blue is no longer needed", "lifts a wish"),
            ("Red before blue isn't needed anymore", "lifts a wish"),
            ("You don't have to finish red by 100", "lifts a wish"),
            ("Red by 100 isn't required", "lifts a wish"),
            ("Robot 2 need not be idle between 50 and 60", "lifts a wish"),
            // A sentence that corrects itself, a request to be told, a question.
            ("Red first. No wait, blue first.", "corrects itself"),
            ("Red late. Sorry, I meant red early.", "corrects itself"),
            ("Tell me when robot 1 is done", "asks to be told"),
            ("Is blue done by 100?", "a question"),
            ("Why is red before blue?", "a question"),
            // The speaker joined to another agent is two sets, not the other agent alone.
            ("Robot 1 and I are busy between 0 and 30", "joined by"),
            // A condition holds in some plans only; a part of a set is not a set.
            ("If red is late, do blue first.", "a condition"),
            (
                "Robot 3 must never work between 0 and 20, but if it has to, fine.",
                "a condition",
            ),
            ("half of the inspections first", "a part of a set"),
            ("most of the red tasks first", "a part of a set"),
        ],
    );
}

#[test]
fn a_must_word_on_a_kind_that_cannot_be_a_rule_is_said_back() {
    let p = case_study();
    for sentence in [
        "The blue assembly must be finished as early as possible",
        "Make sure the inspections are done together",
        "You must do the inspections in one go",
    ] {
        let t = read(&p, sentence);
        assert_eq!(t.preferences.len(), 1, "{sentence}");
        assert!(!t.preferences[0].hard, "{sentence}");
        let note = t.note(0).unwrap_or_default();
        assert!(note.contains("cannot be a rule"), "{sentence}: {note:?}");
        assert!(t.echo[0].ends_with(&note), "{sentence}: {:?}", t.echo[0]);
    }
    // A kind that can be a rule is one, with nothing to say.
    let t = read(&p, "Red must precede blue");
    assert!(t.preferences[0].hard);
    assert_eq!(t.note(0), None);
}

#[test]
fn one_letter_values_are_read_at_the_start_and_in_small_letters() {
    let p = cell();
    let station = |v: &str| s("station", v);
    check(
        &p,
        &[
            (
                "A first, then B",
                precede(station("A"), station("B")),
                false,
            ),
            ("B before A", precede(station("B"), station("A")), false),
            ("B after A", precede(station("A"), station("B")), false),
            ("B last", Template::Late(station("B")), false),
            ("do b first", Template::Early(station("B")), false),
            (
                "A should be done first",
                Template::Early(station("A")),
                false,
            ),
            (
                "B by 100",
                Template::Deadline {
                    tasks: station("B"),
                    time: 100,
                },
                false,
            ),
        ],
    );
    // "A" opening a sentence before a word of its own is the article.
    let got = prefs(
        &p,
        "Finish B early. A delivery of fragile parts arrives at 120",
    );
    assert_eq!(
        got.iter().map(|x| x.template.clone()).collect::<Vec<_>>(),
        [
            Template::Early(station("B")),
            Template::Release {
                tasks: b("fragile", true),
                time: 120
            }
        ]
    );
    // Two letters joined by "and" are a union, refused as any other.
    refuse(&p, &[("A and B early", "several task sets")]);
}

#[test]
fn more_ways_of_saying_the_kinds() {
    let p = case_study();
    let red_blue = || precede(colour("red"), colour("blue"));
    check(
        &p,
        &[
            ("Red should take priority over blue", red_blue(), false),
            ("Do red sooner than blue", red_blue(), false),
            ("Blue depends on red", red_blue(), false),
            ("Red before blue (hard)", red_blue(), true),
            ("Red before blue, that's a rule", red_blue(), true),
            (
                "Orange should be done at the end.",
                Template::Late(colour("orange")),
                false,
            ),
            (
                "I want the inspections finished at the end",
                Template::Late(b("inspection", true)),
                false,
            ),
            (
                "Inspections together, no breaks",
                Template::Group(b("inspection", true)),
                false,
            ),
            (
                "Blue no sooner than 100",
                Template::Release {
                    tasks: colour("blue"),
                    time: 100,
                },
                false,
            ),
            (
                "Robot 2 is down for maintenance between 50 and 80",
                Template::Avoid {
                    tasks: agent("robot2"),
                    from: 50,
                    to: 80,
                },
                false,
            ),
            (
                "Robot 2 is on a break from 50 to 80",
                Template::Avoid {
                    tasks: agent("robot2"),
                    from: 50,
                    to: 80,
                },
                false,
            ),
            (
                "I'm only available until 200",
                Template::Deadline {
                    tasks: agent("human"),
                    time: 200,
                },
                false,
            ),
            (
                "I prefer doing orange ahead of blue",
                precede(colour("orange"), colour("blue")),
                false,
            ),
            (
                "Could we do red first?",
                Template::Early(colour("red")),
                false,
            ),
            (
                "Is it possible to do red first?",
                Template::Early(colour("red")),
                false,
            ),
            (
                "How about red first?",
                Template::Early(colour("red")),
                false,
            ),
            (
                "Red by 90 min",
                Template::Deadline {
                    tasks: colour("red"),
                    time: 90,
                },
                false,
            ),
            (
                "Finish red by 1,000",
                Template::Deadline {
                    tasks: colour("red"),
                    time: 1000,
                },
                false,
            ),
            (
                "Tasks without an inspection last",
                Template::Late(b("inspection", false)),
                false,
            ),
            (
                "Don't inspect anything before 50",
                Template::Release {
                    tasks: b("inspection", true),
                    time: 50,
                },
                false,
            ),
            (
                "Put the low stock tasks on hold until 50",
                Template::Release {
                    tasks: b("low_stock", true),
                    time: 50,
                },
                false,
            ),
            (
                "Robot 2 is down between 0 and 15",
                Template::Avoid {
                    tasks: agent("robot2"),
                    from: 0,
                    to: 15,
                },
                false,
            ),
            (
                "Finish red, done at 150",
                Template::Deadline {
                    tasks: colour("red"),
                    time: 150,
                },
                false,
            ),
        ],
    );
}

#[test]
fn how_much_is_said_by_importance_words_not_by_quantities() {
    let p = case_study();
    let weight = |sentence: &str| prefs(&p, sentence)[0].weight;
    assert_eq!(weight("It is of utmost importance that red goes first"), 5);
    assert_eq!(weight("A lot of the red tasks should go early"), 1);
    assert_eq!(weight("Red first, it matters a lot"), 5);
    // "allergen-free" style names the tasks without the feature.
    let t = prefs(&p, "Inspection-free tasks first");
    assert_eq!(t[0].template, Template::Early(b("inspection", false)));
}

#[test]
fn what_tells_of_something_else_does_not_narrow_the_set() {
    let p = case_study();
    let templates = |sentence: &str| -> Vec<Template> {
        prefs(&p, sentence)
            .into_iter()
            .map(|x| x.template)
            .collect()
    };
    let orange_green = || precede(colour("orange"), colour("green"));
    // A sentence of its own that names tasks but asks nothing stays out of the others.
    assert_eq!(
        templates("If robot 2 breaks again I'll be annoyed; anyway, orange before green."),
        [orange_green()]
    );
    assert_eq!(
        templates("Robot 2 is slow today. Orange before green."),
        [orange_green()]
    );
    // What happened is not what is wanted ("last week" is not "last").
    assert_eq!(
        templates("The red parts came in damaged last week, so red at the very end."),
        [Template::Late(colour("red"))]
    );
    // A remark without tasks still counts for the clause before: its weight.
    let got = prefs(&p, "Orange before green. Really important.");
    assert_eq!(got.len(), 1);
    assert_eq!(got[0].weight, 5);
    // "robot1: red then blue" is robot1's red before robot1's blue.
    let r1 = |v: &str| Selector::All(vec![agent("robot1"), colour(v)]);
    let got = templates("robot1: red then blue");
    assert_eq!(got.len(), 1);
    let Template::Precede { before, after } = &got[0] else {
        panic!("{got:?}")
    };
    assert_eq!(
        (
            prefsched_prefs::canonical_selector(before.clone()),
            prefsched_prefs::canonical_selector(after.clone())
        ),
        (
            prefsched_prefs::canonical_selector(r1("red")),
            prefsched_prefs::canonical_selector(r1("blue"))
        )
    );
    // An agent that is the subject does both sides too; an agent in a noun phrase does not.
    let canon = |t: &Template| match t {
        Template::Precede { before, after } => (
            prefsched_prefs::canonical_selector(before.clone()),
            prefsched_prefs::canonical_selector(after.clone()),
        ),
        other => panic!("{other:?}"),
    };
    let scoped = (
        prefsched_prefs::canonical_selector(r1("red")),
        prefsched_prefs::canonical_selector(r1("blue")),
    );
    for sentence in [
        "robot1 should do red before blue",
        "Robot1 works on red before blue",
        "robot1 has to do red then blue",
    ] {
        let got = templates(sentence);
        assert_eq!(got.len(), 1, "{sentence}: {got:?}");
        assert_eq!(canon(&got[0]), scoped, "{sentence}");
    }
    let got = templates("robot1's red tasks before blue");
    assert_eq!(
        canon(&got[0]),
        (
            prefsched_prefs::canonical_selector(r1("red")),
            prefsched_prefs::canonical_selector(colour("blue"))
        )
    );
    // …while "Red, then blue" is red before blue.
    assert_eq!(
        templates("Red, then blue"),
        [precede(colour("red"), colour("blue"))]
    );
    // A negated "in the first N" is a release time, not a deadline.
    assert_eq!(
        templates("no inspections in the first 40"),
        [Template::Release {
            tasks: b("inspection", true),
            time: 40
        }]
    );
    // Hedges that hold an "if" are not conditions.
    assert_eq!(
        templates("If there's time, inspections together."),
        [Template::Group(b("inspection", true))]
    );
    // Shop-floor shorthand.
    assert_eq!(templates("red 1st"), [Template::Early(colour("red"))]);
    assert_eq!(templates("blue l8r"), [Template::Late(colour("blue"))]);
    assert_eq!(
        templates("red b4 blue"),
        [precede(colour("red"), colour("blue"))]
    );
    assert_eq!(
        templates("red -> blue"),
        [precede(colour("red"), colour("blue"))]
    );
}

/// Two preferences from one sentence are named by what each means, not by the shared sentence,
/// in every message that names preferences (counterfactuals, conflicts, tensions); a
/// preference of its own sentence keeps the sentence.
#[test]
fn two_things_said_in_one_sentence_are_told_apart_by_name() {
    let p = case_study();
    let mut both = prefs(&p, "Red first, weight 3, and blue last");
    assert_eq!(both.len(), 2);
    both.extend(prefs(&p, "Let me do all my inspections in one go"));
    let echoes: Vec<String> = both
        .iter()
        .map(|x| prefsched_prefs::echo(&p, x).unwrap())
        .collect();
    let names = prefsched_prefs::whatif::names(&both, &echoes);
    assert_eq!(names[0], echoes[0]);
    assert_eq!(names[1], echoes[1]);
    assert_ne!(names[0], names[1]);
    assert_eq!(names[2], "Let me do all my inspections in one go");
}

/// How strongly and how firmly: "slightly important" is less than "important"; "necessary" is a
/// must-word; "when X is done" stays an ordering.
#[test]
fn degrees_of_importance_and_necessity() {
    let p = case_study();
    let one = |sentence: &str| {
        let got = prefs(&p, sentence);
        assert_eq!(got.len(), 1, "{sentence}: {got:?}");
        got.into_iter().next().unwrap()
    };
    let w = |sentence: &str| one(sentence).weight;
    assert!(w("Red first, slightly important") < w("Red first, important"));
    assert!(w("Red first, slightly important") > w("Red first, not important"));
    assert!(w("Red first, somewhat important") < w("Red first, important"));
    assert!(one("It is absolutely necessary that red is finished by 100").hard);
    assert!(one("It is necessary that red comes before blue").hard);
    assert_eq!(
        one("When the red assembly is done, do the blue one").template,
        precede(colour("red"), colour("blue"))
    );
}

#[test]
fn saying_a_wish_is_no_rule_keeps_it_soft_and_keeps_its_meaning() {
    // "not a hard rule" says how strongly, not what: neither a rule nor a negation of the
    // order or the time (read once as the reverse order, hard, and a deadline as a release).
    let p = case_study();
    let red_blue = || precede(colour("red"), colour("blue"));
    let red_by_100 = || Template::Deadline {
        tasks: colour("red"),
        time: 100,
    };
    check(
        &p,
        &[
            ("Red before blue is not a hard rule", red_blue(), false),
            ("Red before blue, not a hard rule", red_blue(), false),
            ("Red before blue but not strictly", red_blue(), false),
            ("Red before blue, it isn't a strict rule", red_blue(), false),
            (
                "Red before blue, this is no hard constraint",
                red_blue(),
                false,
            ),
            ("Red by 100 is not a hard rule", red_by_100(), false),
            ("Finish red by 100, not strictly", red_by_100(), false),
        ],
    );
    // A must-word and "not a rule" in one sentence contradict each other; "not a must" and
    // "not mandatory" lift a wish (which one, is for the person to say): refused.
    refuse(
        &p,
        &[
            ("Red must be done by 100, but it is not a hard rule", "must"),
            ("Red before blue, not a must", "lifts a wish"),
            ("Finish red by 100, not mandatory", "lifts a wish"),
        ],
    );
}

#[test]
fn words_that_say_it_hardly_matters_give_the_least_weight() {
    let p = case_study();
    let w = |sentence: &str| {
        let got = prefs(&p, sentence);
        assert_eq!(got.len(), 1, "{sentence}: {got:?}");
        got[0].weight
    };
    let least = w("Red first, not important");
    for sentence in [
        "Red first, it barely matters",
        "Red first, it hardly matters",
        "Red first, it scarcely matters",
        "Red first, the least important thing",
        "Red first, not very important",
        "Red first, it doesn't matter much",
        "Red first, unimportant",
    ] {
        assert_eq!(w(sentence), least, "{sentence}");
    }
    assert!(w("Red first, it really matters") > least);
}

#[test]
fn a_time_beyond_what_a_stored_meaning_holds_is_refused_when_said() {
    // A session stores what was said and reads it back as a meaning; a time the reading
    // accepted but the meaning refuses made the session impossible to open again.
    let p = case_study();
    refuse(
        &p,
        &[
            ("Finish red by 2000000000000", "must be a time from 0 to"),
            (
                "Don't start blue before 9223372036854775807",
                "must be a time",
            ),
        ],
    );
}

#[test]
fn a_weight_written_with_a_colon_or_as_a_number_of_times_is_read() {
    let p = case_study();
    let w = |sentence: &str| {
        let got = prefs(&p, sentence);
        assert_eq!(got.len(), 1, "{sentence}: {got:?}");
        got[0].weight
    };
    assert_eq!(w("Leave blue for late (weight: 4)"), 4);
    assert_eq!(w("Leave blue for late, weight=4"), 4);
    assert_eq!(w("Leave blue for late, it is 10 times as important"), 10);
    assert_eq!(w("Leave blue for late, 4 times more important"), 4);
    assert_eq!(
        w("Leave blue for late, three times as important"),
        w("Leave blue for late, 3 times as important")
    );
}

#[test]
fn a_window_said_without_a_negation_is_where_the_tasks_run() {
    let p = case_study();
    let inside = |sentence: &str, hard: bool| {
        let got = prefs(&p, sentence);
        let templates: Vec<&Template> = got.iter().map(|x| &x.template).collect();
        assert_eq!(
            templates,
            [
                &Template::Release {
                    tasks: colour("red"),
                    time: 100
                },
                &Template::Deadline {
                    tasks: colour("red"),
                    time: 200
                }
            ],
            "{sentence}"
        );
        assert!(got.iter().all(|x| x.hard == hard), "{sentence}: {got:?}");
    };
    inside("Do the red tasks between 100 and 200", false);
    inside("The red assembly must run between 100 and 200", true);
    inside("Red from 100 to 200 if possible", false);
    // Beside a window to stay out of, an elided one is not guessed: refused.
    refuse(
        &p,
        &[(
            "The human is busy from 0 to 50 and the red tasks from 100 to 200",
            "no word saying whether the tasks stay out of it",
        )],
    );
    // Nothing else may change the reading: a start or arrival verb, another kind or time, a
    // word the lexicon lacks (which may say the opposite) — refused, never read as inside.
    for sentence in [
        "Start the red tasks between 100 and 200",
        "The red parts arrive between 100 and 120",
        "Do the red tasks as late as possible between 100 and 200",
        "Do red after 50 between 100 and 200",
        "I have a doctor's zorbly from 100 to 120",
        "Do the red tasks in batches of 2 to 3",
    ] {
        match OfflineTranslator.translate(&p, sentence) {
            Err(_) => {}
            Ok(t) => assert!(
                !t.preferences
                    .iter()
                    .any(|x| matches!(x.template, Template::Deadline { .. })),
                "{sentence:?} read as {:?}",
                t.preferences
            ),
        }
    }
    // Words of being away keep the tasks out of the window.
    let away = |sentence: &str, tasks: Selector| {
        let got = prefs(&p, sentence);
        assert!(
            matches!(&got[..], [Preference { template: Template::Avoid { tasks: t, .. }, .. }] if *t == tasks),
            "{sentence:?}: {got:?}"
        );
    };
    away("The human is on vacation from 0 to 50", agent("human"));
    away("robot1 is recharging between 100 and 120", agent("robot1"));
    away("Do the red tasks outside 100 to 200", colour("red"));
    // With a negation it is still a window to stay out of.
    let got = prefs(&p, "Not the red tasks between 100 and 200");
    assert!(
        matches!(
            got[..],
            [Preference {
                template: Template::Avoid {
                    from: 100,
                    to: 200,
                    ..
                },
                ..
            }]
        ),
        "{got:?}"
    );
}

#[test]
fn should_is_a_wish_of_its_own_clause() {
    let p = case_study();
    let got = read(&p, "Red must be done by 100 and blue should be late");
    assert_eq!(got.preferences.len(), 2, "{got:?}");
    assert!(got.preferences[0].hard, "{got:?}");
    assert!(!got.preferences[1].hard, "{got:?}");
    // No note that a must-word cannot make "late" a rule: none was said for it.
    assert!(got.echo[1].ends_with("weight 1"), "{:?}", got.echo);
    assert!(!prefs(&p, "Red should come before blue")[0].hard);
}

#[test]
fn values_with_accents_are_found_typed_without_them() {
    let p = prefsched_model::parse_problem(
        r#"{"agents": [{"id": "Zoë", "kind": "human"}, {"id": "arm"}],
            "tasks": [
              {"id": "a", "agent": "arm", "duration": 3, "features": {"farve": "rød"}},
              {"id": "b", "agent": "arm", "duration": 2, "features": {"farve": "blå"}},
              {"id": "c", "agent": "Zoë", "duration": 2, "features": {"farve": "grün"}},
              {"id": "d", "agent": "Zoë", "duration": 2, "features": {"farve": "rød"}}
            ]}"#,
        "accents.json",
    )
    .unwrap();
    let red = s("farve", "rød");
    check(
        &p,
        &[
            ("rod first", Template::Early(red.clone()), false),
            ("rød first", Template::Early(red.clone()), false),
            (
                "grun before bla",
                precede(s("farve", "grün"), s("farve", "blå")),
                false,
            ),
            (
                "Zoe's tasks late",
                Template::Late(Selector::Agent("Zoë".into())),
                false,
            ),
        ],
    );
}

#[test]
fn a_weight_said_of_both_is_each_ones() {
    let p = case_study();
    for sentence in [
        "Red first and blue last, both really important",
        "Red first and blue last, both are really important",
        "Red first and blue last; each of them matters a lot",
        "Red first and blue last, all of them weight 5",
    ] {
        let got = prefs(&p, sentence);
        assert_eq!(got.len(), 2, "{sentence}: {got:?}");
        assert!(got.iter().all(|x| x.weight == 5), "{sentence}: {got:?}");
    }
    // Without "both" the weight stays with its own clause.
    let got = prefs(&p, "Red first and blue last, really important");
    assert_eq!((got[0].weight, got[1].weight), (1, 5), "{got:?}");
}
