//! Preferences on the command line, end to end: `--prefer` sentences (offline and through a
//! local chat-completions server), `--prefs` files and `--script` files on `solve`, `diverse`
//! and `explain`; what each preference costs is reported, and what cannot be read is bad input.

mod common;

use std::process::Output;

use common::{assert_bad_input, bin, run, text};
use prefsched_model::{check, load_problem, Schedule};
use prefsched_testkit::case_study_path as case_study;
use prefsched_testkit::llm::{llm_recording, serve_ok as llm_server};

#[test]
fn solve_with_preferences_reports_their_penalties() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("pref.json");
    let prefs = dir.path().join("prefs.json");
    std::fs::write(
        &prefs,
        r#"[{"kind": "deadline", "tasks": {"assembly": "orange"}, "time": 150, "hard": true}]"#,
    )
    .unwrap();
    let problem = load_problem(&case_study()).unwrap();
    let out = run(&[
        "solve",
        case_study().to_str().unwrap(),
        "--prefer",
        "Finish assembly red as soon as possible.",
        "--prefs",
        prefs.to_str().unwrap(),
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        text(&out.stderr).contains("I understood: tasks with assembly = red (11 tasks)"),
        "{}",
        text(&out.stderr)
    );
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(doc["bound"], 260);
    let schedule: Schedule = serde_json::from_value(doc.clone()).unwrap();
    assert!(check(&problem, &schedule, Some(260)).is_empty());
    // The reported penalties are the metrics of the written schedule.
    let end = |id: &str| schedule.tasks.iter().find(|t| t.id == id).unwrap().end;
    let of_assembly = |a: &str| -> Vec<String> {
        let a = prefsched_model::FeatureValue::Str(a.into());
        problem
            .tasks
            .iter()
            .filter(|t| t.features.get("assembly") == Some(&a))
            .map(|t| t.id.clone())
            .collect()
    };
    let red_max_end = of_assembly("red").iter().map(|id| end(id)).max().unwrap();
    assert_eq!(
        doc["penalties"]["Finish assembly red as soon as possible."],
        red_max_end
    );
    let orange_late: i64 = of_assembly("orange")
        .iter()
        .map(|id| (end(id) - 150).max(0))
        .sum();
    assert_eq!(orange_late, 0, "the hard deadline holds");
    assert_eq!(doc["preferences"].as_array().unwrap().len(), 2);
}

#[test]
fn unintelligible_preferences_are_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("out.json");
    assert_bad_input(
        &[
            "solve",
            case_study().to_str().unwrap(),
            "--prefer",
            "Make it nicer",
            "--json",
            json.to_str().unwrap(),
        ],
        &["could not understand \"Make it nicer\""],
    );
    assert!(!json.exists());
    assert_bad_input(
        &[
            "solve",
            case_study().to_str().unwrap(),
            "--prefer",
            "Finish the purple assembly first.",
        ],
        &["purple"],
    );
    let prefs = dir.path().join("prefs.json");
    std::fs::write(&prefs, r#"[{"kind": "early", "tasks": {"colour": "red"}}]"#).unwrap();
    let out = run(&[
        "solve",
        case_study().to_str().unwrap(),
        "--prefs",
        prefs.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = text(&out.stderr);
    assert!(
        err.contains("prefs.json") && err.contains("preferences[0]") && err.contains("colour"),
        "{err}"
    );
    std::fs::write(&prefs, "[{").unwrap();
    assert_bad_input(
        &[
            "solve",
            case_study().to_str().unwrap(),
            "--prefs",
            prefs.to_str().unwrap(),
        ],
        &["malformed JSON"],
    );
}

#[test]
fn explain_reports_the_penalties_of_a_written_schedule() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("s.json");
    let sentence = "Finish assembly red as soon as possible.";
    let out = run(&[
        "solve",
        case_study().to_str().unwrap(),
        "--prefer",
        sentence,
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let out = run(&[
        "explain",
        case_study().to_str().unwrap(),
        json.to_str().unwrap(),
        "--prefer",
        sentence,
        "--details",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let expected = format!("[λ {}", doc["penalties"][sentence]);
    assert!(
        text(&out.stdout).contains(&expected),
        "{} vs {expected}",
        text(&out.stdout)
    );
    // A schedule that breaks a precedence is refused with the checker's words.
    let mut broken = doc.clone();
    for t in broken["tasks"].as_array_mut().unwrap() {
        t["start"] = 0.into();
    }
    std::fs::write(&json, broken.to_string()).unwrap();
    assert_bad_input(
        &[
            "explain",
            case_study().to_str().unwrap(),
            json.to_str().unwrap(),
            "--prefer",
            sentence,
        ],
        &["not a valid schedule"],
    );
    // A schedule of another instance says so first, and lists a few of its tasks, not all.
    let tiny = dir.path().join("tiny.json");
    let out = run(&[
        "solve",
        prefsched_testkit::data("tiny.json").to_str().unwrap(),
        "--json",
        tiny.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert_bad_input(
        &[
            "explain",
            case_study().to_str().unwrap(),
            tiny.to_str().unwrap(),
        ],
        &["(it is a schedule of instance \"tiny\")", "… and"],
    );
}

#[test]
fn diverse_with_a_preference_keeps_it_in_every_round() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("plans.json");
    let sentence = "Finish assembly red as soon as possible.";
    let problem = load_problem(&case_study()).unwrap();
    let out = run(&[
        "diverse",
        case_study().to_str().unwrap(),
        "--k",
        "2",
        "--round-dtime",
        "0.2",
        "--prefer",
        sentence,
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    // The bound is relative to the optimal makespan without the preference.
    assert_eq!(doc["t_opt"], 217);
    assert_eq!(doc["bound"], 260);
    let best = doc["best"].as_array().unwrap();
    assert_eq!(best.len(), 3);
    for s in best.iter().chain(doc["all"].as_array().unwrap()) {
        let schedule: Schedule = serde_json::from_value(s.clone()).unwrap();
        assert!(check(&problem, &schedule, Some(260)).is_empty());
        let red_end = schedule
            .tasks
            .iter()
            .filter(|t| t.id.starts_with("red_"))
            .map(|t| t.end)
            .max()
            .unwrap();
        assert_eq!(
            s["penalties"][sentence], red_end,
            "penalty = max end of red"
        );
    }
    // The seed plan is the best possible for the preference within the bound (cases.json: 79).
    assert_eq!(best[0]["penalties"][sentence], 79);
}

/// Run with the LLM translator configured for `base` (and nothing from the caller's
/// environment).
fn run_llm(args: &[&str], base: Option<&str>) -> Output {
    let mut cmd = bin();
    cmd.args(args).args(["--translator", "llm"]);
    for k in [
        "PREFSCHED_LLM_BASE_URL",
        "PREFSCHED_LLM_MODEL",
        "PREFSCHED_LLM_API_KEY",
        "OPENAI_API_KEY",
        "PREFSCHED_LLM_TIMEOUT",
    ] {
        cmd.env_remove(k);
    }
    if let Some(base) = base {
        cmd.env("PREFSCHED_LLM_BASE_URL", base)
            .env("PREFSCHED_LLM_MODEL", "test-model")
            .env("PREFSCHED_LLM_TIMEOUT", "5");
    }
    cmd.output().unwrap()
}

#[test]
fn llm_translator_through_a_local_server() {
    let dir = tempfile::tempdir().unwrap();
    let schedule = dir.path().join("s.json");
    let cs = case_study();
    let cs = cs.to_str().unwrap();
    let out = run(&["solve", cs, "--json", schedule.to_str().unwrap()]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let sentence = "Finish assembly red as soon as possible.";
    // A good answer: explain reports the preference's penalty, as with the offline translator.
    let base = llm_server(vec![llm_recording("template_early_red.json")]);
    let explain = [
        "explain",
        cs,
        schedule.to_str().unwrap(),
        "--prefer",
        sentence,
    ];
    let out = run_llm(&explain, Some(&base));
    assert!(out.status.success(), "{}", text(&out.stderr));
    let offline = run(&explain);
    let line = |o: &Output| {
        text(&o.stdout)
            .lines()
            .find(|l| l.contains("finish as early as possible"))
            .map(str::to_string)
    };
    assert!(line(&out).is_some(), "{}", text(&out.stdout));
    assert_eq!(line(&out), line(&offline));
    // An answer that stays malformed, an endpoint that is down, no configuration: exit 2 with
    // the reason, nothing written.
    let json = dir.path().join("out.json");
    let out_path = json.to_str().unwrap();
    let assert_llm_bad = |args: &[&str], base: Option<&str>, needle: &str| {
        let out = run_llm(args, base);
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains(needle), "expected {needle:?} in {err}");
        assert!(!json.exists());
    };
    let base = llm_server(vec![llm_recording("malformed.json"); 2]);
    assert_llm_bad(
        &["solve", cs, "--prefer", sentence, "--json", out_path],
        Some(&base),
        "invalid twice",
    );
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let down = format!("http://127.0.0.1:{port}/v1");
    assert_llm_bad(
        &[
            "diverse", cs, "--k", "1", "--prefer", sentence, "--json", out_path,
        ],
        Some(&down),
        "is down",
    );
    assert_llm_bad(
        &["solve", cs, "--prefer", sentence, "--json", out_path],
        None,
        "PREFSCHED_LLM_MODEL",
    );
}

#[test]
fn script_files_and_script_entries_cost_what_the_template_costs() {
    let dir = tempfile::tempdir().unwrap();
    let schedule = dir.path().join("s.json");
    let cs = case_study();
    let cs = cs.to_str().unwrap();
    let out = run(&["solve", cs, "--json", schedule.to_str().unwrap()]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let script = dir.path().join("close.rhai");
    let source = r#"print("sandbox-leak"); debug("sandbox-leak");
let set = initialize("inspection", true);
for i in set {
    for j in set {
        if i != j { apply_constraint(abs(j.start - i.end)); }
    }
}"#;
    std::fs::write(&script, source).unwrap();
    let prefs = dir.path().join("prefs.json");
    std::fs::write(
        &prefs,
        serde_json::json!([
            {"kind": "group", "tasks": {"inspection": true}},
            {"script": source, "description": "inspection close"},
        ])
        .to_string(),
    )
    .unwrap();
    let out = run(&[
        "explain",
        cs,
        schedule.to_str().unwrap(),
        "--prefs",
        prefs.to_str().unwrap(),
        "--script",
        script.to_str().unwrap(),
        "--details",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    let penalties: Vec<&str> = stdout
        .lines()
        .filter_map(|l| l.split_once("[λ ").and_then(|(_, v)| v.split(';').next()))
        .collect();
    assert_eq!(penalties.len(), 3, "{stdout}");
    assert!(penalties.iter().all(|v| *v == penalties[0]), "{stdout}");
    assert!(
        stdout.contains("script \"close\": 56 penalty terms, 0 hard constraints over 8 tasks"),
        "{stdout}"
    );
    assert!(!(stdout + &text(&out.stderr)).contains("sandbox-leak"));
    // A broken script is bad input that names the file, line and column.
    std::fs::write(
        &script,
        "let set = initialize(\"inspection\", true);\nfor i in set { apply_constraint(i.finish); }",
    )
    .unwrap();
    assert_bad_input(
        &[
            "explain",
            cs,
            schedule.to_str().unwrap(),
            "--script",
            script.to_str().unwrap(),
        ],
        &["close.rhai", "line 2, column"],
    );
}

#[test]
fn text_with_no_preference_is_bad_input_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("out.json");
    for text in [")", "\u{200b}", "..."] {
        assert_bad_input(
            &[
                "solve",
                case_study().to_str().unwrap(),
                "--prefer",
                text,
                "--json",
                json.to_str().unwrap(),
            ],
            &["--prefer"],
        );
        assert!(!json.exists(), "{text:?}: nothing written");
    }
}

#[test]
fn the_understood_line_names_the_ignored_words() {
    let dir = tempfile::tempdir().unwrap();
    let instance = dir.path().join("cell.json");
    // The case study with the cell's word for low-stock parts.
    let mut doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(case_study()).unwrap()).unwrap();
    doc["vocabulary"] = serde_json::json!({"low_stock": ["scarce parts"]});
    std::fs::write(&instance, doc.to_string()).unwrap();
    let out = run(&[
        "solve",
        instance.to_str().unwrap(),
        "--backend",
        "pumpkin",
        "--time-limit",
        "1",
        "--prefer",
        "Banana purple wobble: finish assembly red as soon as possible",
        "--prefer",
        "Leave the scarce parts for later.",
    ]);
    let err = text(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains(
            "I understood: tasks with assembly = red (11 tasks): finish as early as possible, \
             weight 1 (ignored: \"Banana\", \"purple\", \"wobble\")"
        ),
        "{err}"
    );
    assert!(
        err.contains("I understood: tasks with low_stock = true"),
        "{err}"
    );
    assert_eq!(err.matches("ignored").count(), 1, "{err}");
}
