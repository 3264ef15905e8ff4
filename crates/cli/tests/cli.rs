//! The `prefsched` binary end to end: solving writes checked schedules; every kind of bad input
//! gives a clear error, exit code 2 and no output file.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use prefsched_model::{check, load_problem, Schedule};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_prefsched"))
}

fn case_study() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/bench/case-study.json")
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("runs")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// Run and expect exit code 2 (bad input) with every `needle` on stderr.
fn assert_bad_input(args: &[&str], needles: &[&str]) {
    let out = run(args);
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: expected {n:?} in {err}");
    }
}

#[test]
fn solve_writes_a_checked_optimal_schedule_on_each_backend() {
    let dir = tempfile::tempdir().unwrap();
    let problem = load_problem(&case_study()).unwrap();
    for backend in ["cpsat", "pumpkin"] {
        let json = dir.path().join(format!("{backend}.json"));
        let svg = dir.path().join(format!("{backend}.svg"));
        let out = run(&[
            "solve",
            case_study().to_str().unwrap(),
            "--backend",
            backend,
            "--json",
            json.to_str().unwrap(),
            "--svg",
            svg.to_str().unwrap(),
        ]);
        assert!(out.status.success(), "{}", text(&out.stderr));
        let stdout = text(&out.stdout);
        assert!(stdout.contains("status optimal"), "{stdout}");
        assert!(stdout.contains("makespan 217"), "{stdout}");
        // One Gantt row per agent.
        for agent in ["human", "robot1", "robot2", "robot3", "robot4"] {
            assert!(
                stdout.lines().any(|l| l.trim_start().starts_with(agent)),
                "{agent}: {stdout}"
            );
        }
        let doc: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        assert_eq!(doc["status"], "optimal");
        assert_eq!(doc["backend"], backend);
        let schedule: Schedule = serde_json::from_value(doc).unwrap();
        assert_eq!(schedule.makespan, 217);
        assert!(check(&problem, &schedule, None).is_empty());
        let svg = std::fs::read_to_string(&svg).unwrap();
        assert!(svg.starts_with("<svg"));
        assert_eq!(
            svg.matches("<title>").count(),
            44,
            "one hover title per task"
        );
        for colour in ["red", "green", "orange", "blue"] {
            assert!(
                svg.contains(&format!(">{colour}</text>")),
                "legend has {colour}"
            );
        }
    }
}

#[test]
fn auto_backend_says_which_it_uses_and_falls_back_to_pumpkin() {
    let out = run(&["solve", case_study().to_str().unwrap()]);
    assert!(out.status.success());
    assert!(
        text(&out.stderr).contains("backend: cpsat"),
        "{}",
        text(&out.stderr)
    );
    let out = bin()
        .args(["solve", case_study().to_str().unwrap()])
        .env("PREFSCHED_ORTOOLS_LIB", "/nonexistent/libortools.so.9")
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    let err = text(&out.stderr);
    assert!(
        err.contains("backend: pumpkin") && err.contains("not found"),
        "{err}"
    );
    assert!(text(&out.stdout).contains("makespan 217"));
}

#[test]
fn missing_cpsat_library_names_the_fix() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("out.json");
    let out = bin()
        .args([
            "solve",
            case_study().to_str().unwrap(),
            "--backend",
            "cpsat",
            "--json",
            json.to_str().unwrap(),
        ])
        .env("PREFSCHED_ORTOOLS_LIB", "/nonexistent/libortools.so.9")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(err.contains("/nonexistent/libortools.so.9"), "{err}");
    assert!(err.contains("scripts/fetch-ortools"), "{err}");
    assert!(!json.exists());
    // A file that is there but is not a library.
    let fake = dir.path().join("libortools.so.9");
    std::fs::write(&fake, b"not a library").unwrap();
    let out = bin()
        .args([
            "solve",
            case_study().to_str().unwrap(),
            "--backend",
            "cpsat",
        ])
        .env("PREFSCHED_ORTOOLS_LIB", &fake)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("failed to load"),
        "{}",
        text(&out.stderr)
    );
}

fn base_instance() -> serde_json::Value {
    serde_json::json!({
        "name": "tiny",
        "agents": [{"id": "human", "kind": "human"}, {"id": "robot1", "kind": "robot"}],
        "tasks": [
            {"id": "a", "agent": "human", "duration": 3, "features": {"assembly": "red"}},
            {"id": "b", "agent": "robot1", "duration": 2, "features": {"assembly": "blue"}},
            {"id": "c", "agent": "human", "duration": 4, "features": {"assembly": "red"}}
        ],
        "precedences": [["a", "b"]],
        "htn": {"type": "sequential", "name": "root", "children": ["b", "c"]}
    })
}

/// Run `solve` and `validate` on a bad instance: exit 2, every expected phrase on stderr, no
/// output file.
fn assert_rejected(content: &str, expected: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("bad.json");
    std::fs::write(&file, content).unwrap();
    let json = dir.path().join("out.json");
    let svg = dir.path().join("out.svg");
    for args in [
        vec![
            "solve",
            file.to_str().unwrap(),
            "--json",
            json.to_str().unwrap(),
            "--svg",
            svg.to_str().unwrap(),
        ],
        vec!["validate", file.to_str().unwrap()],
    ] {
        let out = run(&args);
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("bad.json"), "names the file: {err}");
        for e in expected {
            assert!(err.contains(e), "expected {e:?} in: {err}");
        }
        assert!(!err.contains("panicked"), "{err}");
        assert!(!json.exists() && !svg.exists());
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            1,
            "nothing else written"
        );
    }
}

fn with(f: impl FnOnce(&mut serde_json::Value)) -> String {
    let mut v = base_instance();
    f(&mut v);
    v.to_string()
}

#[test]
fn the_base_instance_is_valid() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("ok.json");
    std::fs::write(&file, base_instance().to_string()).unwrap();
    let out = run(&["validate", file.to_str().unwrap()]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(text(&out.stdout).contains("3 tasks, 2 agents"));
    let out = run(&["solve", file.to_str().unwrap(), "--backend", "pumpkin"]);
    assert!(
        text(&out.stdout).contains("makespan 9"),
        "{}",
        text(&out.stdout)
    );
}

#[test]
fn malformed_json_gives_line_and_column() {
    assert_rejected("{\n  \"agents\": [,\n}", &["bad.json:2:", "malformed JSON"]);
}

#[test]
fn unknown_agent() {
    assert_rejected(
        &with(|v| v["tasks"][1]["agent"] = "robot9".into()),
        &["tasks[1].agent", "robot9"],
    );
}

#[test]
fn duplicate_task_and_agent_ids() {
    assert_rejected(
        &with(|v| v["tasks"][2]["id"] = "a".into()),
        &["tasks[2].id", "duplicate"],
    );
    assert_rejected(
        &with(|v| v["agents"][1]["id"] = "human".into()),
        &["agents[1].id", "duplicate"],
    );
}

#[test]
fn durations_must_be_positive_integers() {
    assert_rejected(
        &with(|v| v["tasks"][0]["duration"] = 0.into()),
        &["tasks[0].duration"],
    );
    assert_rejected(
        &with(|v| v["tasks"][0]["duration"] = (-4).into()),
        &["tasks[0].duration"],
    );
    assert_rejected(
        &with(|v| v["tasks"][0]["duration"] = 2.5.into()),
        &["tasks[0].duration"],
    );
    assert_rejected(
        &with(|v| v["tasks"][0]["duration"] = "3".into()),
        &["tasks[0].duration"],
    );
}

#[test]
fn unknown_task_in_precedence_and_htn() {
    assert_rejected(
        &with(|v| v["precedences"][0][1] = "zz".into()),
        &["precedences[0][1]", "zz"],
    );
    assert_rejected(
        &with(|v| v["htn"]["children"][1] = "zz".into()),
        &["htn.children[1]", "zz"],
    );
}

#[test]
fn task_twice_in_htn_and_empty_node() {
    assert_rejected(
        &with(|v| v["htn"]["children"][1] = "b".into()),
        &["htn.children[1]", "b"],
    );
    assert_rejected(
        &with(|v| {
            v["htn"]["children"][1] = serde_json::json!({"type": "parallel", "children": []})
        }),
        &["htn.children[1]", "at least one child"],
    );
}

#[test]
fn precedence_cycle_is_printed() {
    assert_rejected(
        &with(|v| v["precedences"] = serde_json::json!([["a", "b"], ["c", "a"]])),
        &["cycle", "a -> b -> c -> a"],
    );
}

#[test]
fn unsupported_feature_value() {
    assert_rejected(
        &with(|v| v["tasks"][0]["features"]["weight"] = 1.5.into()),
        &["tasks[0].features.weight"],
    );
    assert_rejected(
        &with(|v| v["tasks"][0]["features"]["x"] = serde_json::json!([1])),
        &["tasks[0].features.x"],
    );
}

#[test]
fn all_problems_are_reported_at_once() {
    let content = with(|v| {
        v["tasks"][0]["duration"] = 0.into();
        v["tasks"][1]["agent"] = "nobody".into();
        v["precedences"][0][0] = "ghost".into();
    });
    assert_rejected(
        &content,
        &["tasks[0].duration", "tasks[1].agent", "precedences[0][0]"],
    );
}

#[test]
fn missing_file_and_bad_arguments() {
    assert_bad_input(
        &["solve", "/nonexistent/instance.json"],
        &["/nonexistent/instance.json"],
    );
    assert_bad_input(
        &[
            "solve",
            case_study().to_str().unwrap(),
            "--color-by",
            "colour",
        ],
        &["assembly, inspection, low_stock"],
    );
    assert_bad_input(
        &[
            "solve",
            case_study().to_str().unwrap(),
            "--time-limit",
            "-1",
        ],
        &[],
    );
    let out = run(&[
        "solve",
        case_study().to_str().unwrap(),
        "--backend",
        "gurobi",
    ]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn unwritable_output_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("missing-dir/out.json");
    let out = run(&[
        "solve",
        case_study().to_str().unwrap(),
        "--json",
        json.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("cannot write"));
    assert!(!json.exists());
}

#[test]
fn diverse_writes_valid_plans_within_the_bound() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("plans.json");
    let problem = load_problem(&case_study()).unwrap();
    for backend in ["cpsat", "pumpkin"] {
        let out = run(&[
            "diverse",
            case_study().to_str().unwrap(),
            "--k",
            "2",
            "--round-dtime",
            "0.1",
            "--backend",
            backend,
            "--json",
            json.to_str().unwrap(),
        ]);
        assert!(out.status.success(), "{}", text(&out.stderr));
        let stdout = text(&out.stdout);
        assert!(
            stdout.contains("t_opt 217 (optimal), bound 260"),
            "{stdout}"
        );
        assert!(stdout.contains("round  2:"), "a line per round: {stdout}");
        let doc: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        assert_eq!(doc["t_opt"], 217);
        assert_eq!(doc["bound"], 260);
        assert_eq!(doc["best"].as_array().unwrap().len(), 3);
        let rounds = doc["rounds"].as_array().unwrap();
        assert_eq!(rounds.len(), 3);
        for r in rounds {
            for field in ["round", "status", "objective", "plans_new", "seconds"] {
                assert!(r.get(field).is_some(), "{field} in {r}");
            }
        }
        let all = doc["all"].as_array().unwrap();
        assert!(all.len() >= 3);
        for s in all.iter().chain(doc["best"].as_array().unwrap()) {
            let schedule: Schedule = serde_json::from_value(s.clone()).unwrap();
            assert!(check(&problem, &schedule, Some(260)).is_empty());
        }
    }
}

#[test]
fn diverse_rejects_bad_settings() {
    let cs = case_study();
    let cs = cs.to_str().unwrap();
    for args in [
        vec!["diverse", cs, "--alpha", "0.5"],
        vec!["diverse", cs, "--round-time", "1", "--round-dtime", "1"],
        vec!["diverse", cs, "--b", "-1"],
        vec!["diverse", cs, "--start", "sideways"],
    ] {
        let out = run(&args);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{args:?}: {}",
            text(&out.stderr)
        );
    }
}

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
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let expected = format!("penalty {}", doc["penalties"][sentence]);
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

/// A server on 127.0.0.1 that answers one connection per body, in order, with HTTP 200 (a
/// chat-completions endpoint for `--translator llm`); its base URL.
fn llm_server(bodies: Vec<String>) -> String {
    use std::io::{BufRead, BufReader, Read, Write};
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let base = format!("http://{}/v1", listener.local_addr().unwrap());
    std::thread::spawn(move || {
        for body in bodies {
            let Ok((stream, _)) = listener.accept() else {
                return;
            };
            let mut reader = BufReader::new(stream.try_clone().unwrap());
            let mut length = 0;
            loop {
                let mut line = String::new();
                reader.read_line(&mut line).unwrap();
                if line.trim().is_empty() {
                    break;
                }
                if let Some(v) = line.to_ascii_lowercase().strip_prefix("content-length:") {
                    length = v.trim().parse().unwrap();
                }
            }
            let mut request = vec![0; length];
            reader.read_exact(&mut request).unwrap();
            let mut stream = stream;
            let _ = write!(
                stream,
                "HTTP/1.1 200 OK\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}",
                body.len()
            );
        }
    });
    base
}

fn llm_recording(name: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../prefs/tests/llm_recordings")
        .join(name);
    std::fs::read_to_string(path).unwrap()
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
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    let penalties: Vec<&str> = stdout
        .lines()
        .filter_map(|l| l.rsplit_once("penalty ").map(|(_, v)| v))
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
