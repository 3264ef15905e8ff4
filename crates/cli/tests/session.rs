//! `prefsched session` (the terminal loop, driven by a piped script) and `prefsched demo`, end
//! to end: what they print, what the database holds afterwards, the files they write.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use prefsched_session::{SessionId, Store, Verdict};

/// A small instance: a human and two robots, colours a/b, a `check` flag on the human's tasks;
/// two chains in parallel (`data/tiny.json`, as in the session crate's tests).
const TINY: &str = prefsched_testkit::TINY_JSON;

/// Fast, reproducible rounds on the tiny instance.
const ROUND: [&str; 10] = [
    "--backend",
    "pumpkin",
    "--k",
    "2",
    "--round-dtime",
    "0.05",
    "--shown",
    "3",
    "--alpha",
    "1.5",
];

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// Run `prefsched ARGS` in `dir` with `input` on standard input.
fn run_in(dir: &Path, args: &[&str], input: impl AsRef<[u8]>) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_prefsched"))
        .args(args)
        .current_dir(dir)
        .env("NO_COLOR", "1")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("runs");
    // A program that stops on bad arguments may exit before it reads its input: a broken pipe
    // here is that, not a failure.
    if let Err(e) = child.stdin.take().unwrap().write_all(input.as_ref()) {
        assert_eq!(e.kind(), std::io::ErrorKind::BrokenPipe, "{e}");
    }
    child.wait_with_output().unwrap()
}

fn setup() -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("tiny.json"), TINY).unwrap();
    let db = dir.path().join("s.db");
    (dir, db)
}

fn session_args<'a>(first: &'a [&'a str]) -> Vec<&'a str> {
    let mut v = vec!["session"];
    v.extend_from_slice(first);
    v.extend_from_slice(&["--db", "s.db"]);
    v.extend_from_slice(&ROUND);
    v
}

#[test]
fn a_piped_session_runs_rounds_takes_preferences_and_picks() {
    let (dir, db) = setup();
    let script = "\
run
Finish colour a as early as possible
maybe
3
Make it nicer
Do the check tasks together
n
list
run
why 1
details
schedules
show 2
show 9
pick 1
save chosen.json
export session.json
quit
";
    let out = run_in(dir.path(), &session_args(&["tiny.json"]), script);
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}\n{}", text(&out.stderr));
    for needle in [
        "session 1 (tiny)",
        "Round 0: ",
        "Schedule 1 of round 0",
        // the echo, and the question until it is answered
        "I understood: tasks with colour = a (3 tasks): finish as early as possible, weight 1, affects 3 tasks",
        "Please answer y, n, a weight, hard or soft.",
        "Added [1] tasks with colour = a (3 tasks): finish as early as possible, weight 3",
        "Sorry: could not understand \"Make it nicer\"",
        "I understood: tasks with check = true (2 tasks): do close together",
        "Not added.",
        "[1] tasks with colour = a (3 tasks): finish as early as possible, weight 3  (from \"Finish colour a as early as possible\")",
        "Round 1: ",
        "P1 = [1] tasks with colour = a",
        // what it is on the best balance shown, in numbers found on its chart
        "*: tasks with colour = a: the last ends at ",
        "100 % = ",
        "Re-solving without each preference",
        "without “Finish colour a as early as possible”: ",
        "The solver's arithmetic is shown",
        "cost = makespan + ",
        "Schedule 2 of round 1",
        "error: round 1 shows schedules 1 to 3",
        "Picked schedule 1 of round 1",
        "wrote chosen.json",
        "continue with: prefsched session --db s.db --resume 1",
    ] {
        assert!(stdout.contains(needle), "expected {needle:?} in\n{stdout}");
    }
    // the charts: one lane per agent
    for agent in ["human", "r1", "r2"] {
        assert!(stdout
            .lines()
            .any(|l| l.trim_start().starts_with(&format!("{agent} ["))
                || l.trim_start().starts_with(&format!("{agent} ·"))));
    }
    // the database holds what was said and done
    let store = Store::open(&db).unwrap();
    let s = store.load(SessionId(1)).unwrap();
    assert_eq!(s.rounds().len(), 2);
    let verdicts: Vec<Verdict> = s.utterances().iter().map(|u| u.verdict).collect();
    assert_eq!(
        verdicts,
        [Verdict::Accepted, Verdict::NotUnderstood, Verdict::Rejected]
    );
    assert_eq!(s.active().count(), 1);
    assert_eq!(s.active().next().unwrap().preference.weight, 3);
    assert_eq!(s.rounds()[1].preferences.len(), 1);
    let chosen = s.chosen().unwrap();
    assert_eq!(
        (chosen.round, chosen.plan),
        (1, s.rounds()[1].shown[0].plan)
    );
    // the files: the picked schedule (format: docs/formats.md), and the whole session
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("chosen.json")).unwrap())
            .unwrap();
    assert_eq!(doc, s.chosen_json().unwrap());
    assert_eq!(doc["tasks"].as_array().unwrap().len(), 7);
    assert!(doc["penalties"]["Finish colour a as early as possible"].is_i64());
    let export: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("session.json")).unwrap())
            .unwrap();
    assert_eq!(export["rounds"].as_array().unwrap().len(), 2);
    assert_eq!(export["utterances"].as_array().unwrap().len(), 3);

    // resume: the session is there, the next round continues from it, undo removes the
    // preference
    let out = run_in(
        dir.path(),
        &["session", "--db", "s.db", "--resume", "1"],
        "undo\nlist\nrun\nquit\n",
    );
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}\n{}", text(&out.stderr));
    assert!(stdout.contains("2 rounds so far"), "{stdout}");
    assert!(stdout.contains("Removed [1]"), "{stdout}");
    assert!(stdout.contains("No preferences in force."), "{stdout}");
    assert!(stdout.contains("Round 2: "), "{stdout}");
    let s = store.load(SessionId(1)).unwrap();
    assert_eq!(s.rounds().len(), 3);
    assert!(s.rounds()[2].preferences.is_empty());
    // and every round replays to the same plans
    let out = run_in(
        dir.path(),
        &["session", "--db", "s.db", "--replay", "1"],
        "",
    );
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}\n{}", text(&out.stderr));
    for r in 0..3 {
        assert!(
            stdout.contains(&format!("round {r}: the same ")),
            "{stdout}"
        );
    }
    assert!(
        stdout.contains("session 1 replays to the same plans"),
        "{stdout}"
    );
    // the settings the session was created with are kept on resume
    assert_eq!(s.rounds()[2].settings, s.rounds()[0].settings);
    assert_eq!(s.rounds()[2].settings.k, 2);
}

#[test]
fn an_unanswered_sentence_is_asked_again_on_resume() {
    let (dir, db) = setup();
    // end of input right after the sentence
    let out = run_in(
        dir.path(),
        &session_args(&["tiny.json"]),
        "Leave colour b for as late as possible\n",
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(text(&out.stdout).contains("left unanswered"));
    let out = run_in(
        dir.path(),
        &["session", "--db", "s.db", "--resume", "1"],
        "hard\ny\nlist\n",
    );
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        stdout.contains(
            "Still waiting for your answer on \"Leave colour b for as late as possible\""
        ),
        "{stdout}"
    );
    assert!(
        stdout.contains("Added [1] tasks with colour = b"),
        "{stdout}"
    );
    // "As late as possible" has no line to hold: asked to be hard, it says so and asks
    // again, instead of storing "hard" and weighing it anyway.
    assert!(stdout.contains("cannot be hard"), "{stdout}");
    let s = Store::open(&db).unwrap().load(SessionId(1)).unwrap();
    assert!(!s.preferences()[0].preference.hard);
    // and --list shows it
    let out = run_in(dir.path(), &["session", "--db", "s.db", "--list"], "");
    assert!(
        text(&out.stdout).contains("session 1: tiny — 0 rounds, 1 preference in force"),
        "{}",
        text(&out.stdout)
    );
}

/// `quit` at the question ends the session and keeps the sentence to be asked again; a
/// command without its argument is its usage; a repeat and an opposite pull are told.
#[test]
fn quit_at_the_question_keeps_the_sentence_and_commands_explain_themselves() {
    let (dir, db) = setup();
    let input = "Leave colour b for as late as possible\ny\nedit 1\nwhy\nexport\n\
                 Finish colour b as early as possible\nn\n\
                 Leave colour b for as late as possible\nquit\nlist\n";
    let out = run_in(dir.path(), &session_args(&["tiny.json"]), input);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    for usage in ["usage: edit N W", "usage: why N", "usage: export FILE"] {
        assert!(stdout.contains(usage), "{usage}: {stdout}");
    }
    assert!(stdout.contains("pulls the opposite way"), "{stdout}");
    assert!(stdout.contains("is in force already"), "{stdout}");
    assert!(stdout.contains("left unanswered"), "{stdout}");
    // `list` after quit was never read: the session ended at the question.
    let after = stdout.split("left unanswered").nth(1).unwrap();
    assert!(!after.contains("[1]"), "{after}");
    assert!(after.contains("--resume 1"), "{after}");
    let s = Store::open(&db).unwrap().load(SessionId(1)).unwrap();
    assert_eq!(s.active().count(), 1);
    assert!(
        s.pending().is_some(),
        "the last sentence waits for its answer"
    );
}

#[test]
fn the_prompt_counts_from_one_and_survives_a_line_that_is_not_text() {
    let (dir, _) = setup();
    let mut input = b"Leave colour b for as late as possible\ny\nremove 5\nedit 2 3\n".to_vec();
    input.extend_from_slice(b"heh \xff\nlist\npick 2.5\npick -1\nquit\n");
    let out = run_in(dir.path(), &session_args(&["tiny.json"]), input);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let (stdout, stderr) = (text(&out.stdout), text(&out.stderr));
    let both = format!("{stdout}{stderr}");
    // The error says which numbers the commands take.
    assert!(
        both.contains("no preference [5] in force: the numbers in brackets are [1]"),
        "{both}"
    );
    assert!(both.contains("no preference [2] in force"), "{both}");
    assert!(stderr.contains("not UTF-8"), "{stderr}");
    // A command word with no number is its usage, not a sentence to translate.
    assert_eq!(stdout.matches("usage: pick N").count(), 2, "{stdout}");
    // The session went on after that line: `list` ran and showed the preference.
    assert!(
        stdout.matches("[1] tasks with colour = b").count() >= 2,
        "{stdout}"
    );
}

#[test]
fn bad_session_input_is_exit_code_2_with_a_clear_message() {
    let (dir, _) = setup();
    // A database with one session in it.
    let out = run_in(dir.path(), &session_args(&["tiny.json"]), "quit\n");
    assert!(out.status.success(), "{}", text(&out.stderr));
    std::fs::write(dir.path().join("empty.db"), "").unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["session", "--db", "missing.db", "--list"],
            "missing.db: no such session database",
        ),
        (
            vec!["session", "--db", "missing.db", "--resume", "1"],
            "no such session database",
        ),
        (
            vec!["session", "--db", "empty.db", "--list"],
            "an empty file, not a prefsched session database",
        ),
        (
            vec!["session", "tiny.json", "--db", "new.db", "--shown", "0"],
            "plans shown must be",
        ),
        (
            vec!["session", "--db", "s.db", "--resume", "99"],
            "no session 99",
        ),
        (
            vec!["session", "--db", "s.db", "--resume", "x"],
            "not a session id",
        ),
        (
            vec!["session", "missing.json", "--db", "s.db"],
            "missing.json",
        ),
        (
            vec!["session", "tiny.json", "--db", "s.db", "--shown", "0"],
            "plans shown must be",
        ),
        (
            vec!["session", "tiny.json", "--db", "s.db", "--features", "size"],
            "unknown feature of interest",
        ),
        (
            vec!["session", "tiny.json", "--db", "tiny.json"],
            "not a prefsched session database",
        ),
        (vec!["session", "--db", "s.db"], "INSTANCE"),
    ];
    for (args, needle) in cases {
        let out = run_in(dir.path(), &args, "quit\n");
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains(needle),
            "{args:?}: expected {needle:?} in {err}"
        );
    }
    // Nothing made by a refused command: no database where there was none, the empty file
    // still empty.
    assert!(!dir.path().join("missing.db").exists());
    assert!(!dir.path().join("new.db").exists());
    assert_eq!(std::fs::read(dir.path().join("empty.db")).unwrap().len(), 0);
    // the instance file given as a database is left as it was
    assert_eq!(
        std::fs::read_to_string(dir.path().join("tiny.json")).unwrap(),
        TINY
    );
}

#[test]
fn the_demo_tells_the_case_study_story_and_writes_a_self_contained_report() {
    let dir = tempfile::tempdir().unwrap();
    // a folder with no instance in sight: the demo uses the case study built into the binary
    let cwd = dir.path().join("a/b");
    std::fs::create_dir_all(&cwd).unwrap();
    let out = run_in(
        &cwd,
        &[
            "demo",
            "--backend",
            "pumpkin",
            "--k",
            "1",
            "--round-dtime",
            "0.05",
            "--shown",
            "5",
            "--out",
            "report.html",
            "--db",
            "demo.db",
        ],
        "",
    );
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}\n{}", text(&out.stderr));
    for needle in [
        "the case study built into prefsched",
        "Round 0 (initial, no preferences):",
        "The person says: \"Finish the red assembly as early as possible\"",
        "I understood: tasks with assembly = red (11 tasks): finish as early as possible, weight 1, affects 11 tasks",
        "I understood: tasks with low_stock = true (4 tasks): start as late as possible",
        "Round 1 (after P1 + P2):",
        "I understood: tasks with agent = human and inspection = true (8 tasks): do close together",
        "Round 2 (after P3):",
        "coverage of the latent preferences by the shown plans: P1 red early",
        "representative (the lowest-cost shown plan): #",
        "time: seed solve",
        "aimed solves",
        "Picked: schedule",
        "Report: report.html",
    ] {
        assert!(stdout.contains(needle), "expected {needle:?} in\n{stdout}");
    }
    // The trade-offs on show (rounds 1 and 2 have two or more preferences said): a line per
    // preference, and a plan said to keep one at 80 % or more does.
    let trade_offs: Vec<&str> = stdout
        .lines()
        .filter(|l| l.starts_with("  for “"))
        .collect();
    assert!(trade_offs.len() >= 5, "{stdout}");
    for line in trade_offs {
        let name = &line["  for “".len()..line.find("”, #").expect("“name”, #N")];
        if line.contains("keeps it at 80 % or more") {
            let (_, rest) = line.split_once(": ").expect("the plan's satisfactions");
            let at = rest
                .find(&format!("“{name}” "))
                .expect("the kept one among them");
            let pct = &rest[at + name.len() + "“” ".len()..];
            let pct: f64 = pct[..pct.find(" %").unwrap()].parse().unwrap();
            assert!(pct >= 80.0, "{line}");
        } else {
            assert!(line.contains("meets it best"), "{line}");
        }
    }
    let html = std::fs::read_to_string(cwd.join("report.html")).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    for r in 0..3 {
        assert!(html.contains(&format!("<h2>Round {r}: ")), "round {r}");
    }
    // per round two scatter plots and three Gantt charts, then the picked one
    assert_eq!(html.matches("<svg").count(), 3 * 5 + 1);
    assert!(html.contains("P1 red early vs P2 low-stock late"));
    // The plots measure what the person said in percent (the story states all three), and
    // each shown plan's mark carries its number in the table below it.
    assert!(
        html.contains("P1 red early met (%)") && html.contains("P3 inspections grouped met (%)")
    );
    assert!(html.contains("(higher is better)") && !html.contains("lower is better)"));
    assert!(html.contains(r#"class="mark-label""#));
    assert!(html.contains("The person says: <q>Let me do all my inspections in one go</q>"));
    assert!(html.contains("The picked schedule"));
    // The person's view leads with satisfaction; the solver's arithmetic (λ, cost) is only
    // behind each round's details.
    assert_eq!(
        html.matches("<summary>Details: the solver's arithmetic</summary>")
            .count(),
        3
    );
    let outside_details: String = html
        .split("<details>")
        .map(|part| {
            part.split_once("</details>")
                .map_or(part, |(_, after)| after)
        })
        .collect();
    assert!(outside_details.contains("P1 met</th>"));
    for arithmetic in ["<th>λ ", "<th>cost</th>", "W·Σ"] {
        assert!(
            !outside_details.contains(arithmetic),
            "{arithmetic} outside details"
        );
    }
    assert!(html.contains("<th>cost</th>"));
    assert_eq!(
        html.matches("<p>Trade-offs on show:</p>").count(),
        2,
        "rounds 1 and 2"
    );
    // self-contained: no scripts, no links to elsewhere
    assert!(!html.contains("<script"));
    let outside: Vec<&str> = html
        .match_indices("http")
        .map(|(i, _)| &html[i..(i + 30).min(html.len())])
        .filter(|s| !s.starts_with("http://www.w3.org/2000/svg"))
        .collect();
    assert!(outside.is_empty(), "{outside:?}");
    // the session is in the database, picked
    let s = Store::open(&cwd.join("demo.db"))
        .unwrap()
        .load(SessionId(1))
        .unwrap();
    assert_eq!(s.rounds().len(), 3);
    assert_eq!(s.rounds()[2].preferences.len(), 3);
    assert_eq!(s.chosen().unwrap().round, 2);
}
