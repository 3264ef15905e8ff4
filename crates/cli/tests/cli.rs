//! The `prefsched` binary end to end: solving writes checked schedules; every kind of bad input
//! gives a clear error, exit code 2 and no output file.

mod common;

use common::{assert_bad_input, bin, run, text};
use prefsched_model::{check, load_problem, Schedule};
use prefsched_testkit::{case_study_path as case_study, per_backend};

per_backend! {
    fn solve_writes_a_checked_optimal_schedule(b) {
        let dir = tempfile::tempdir().unwrap();
        let problem = load_problem(&case_study()).unwrap();
        let backend = b.name();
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
    // `solve` with `auto`: the portfolio of CP-SAT and Pumpkin, which names the winner.
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("out.json");
    let out = run(&[
        "solve",
        case_study().to_str().unwrap(),
        "--workers",
        "2",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    assert!(
        text(&out.stderr).contains("backend: portfolio"),
        "{}",
        text(&out.stderr)
    );
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(doc["backend"], "portfolio");
    assert!(
        doc["solver"] == "cpsat" || doc["solver"] == "pumpkin",
        "{doc}"
    );
    assert!(text(&out.stdout).contains("backend portfolio ("));
    assert!(text(&out.stdout).contains("makespan 217"));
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
fn durations_must_be_non_negative_integers() {
    // 0 is a milestone: valid, and solved.
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("milestone.json");
    std::fs::write(&file, with(|v| v["tasks"][0]["duration"] = 0.into())).unwrap();
    let out = run(&["solve", file.to_str().unwrap()]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert_rejected(
        &with(|v| v["tasks"][0]["duration"] = (-4).into()),
        &["tasks[0].duration", "negative"],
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
fn vocabulary_naming_no_feature_or_value() {
    assert_rejected(
        &with(|v| v["vocabulary"] = serde_json::json!({"colour": ["hue"]})),
        &["vocabulary.colour", "unknown feature \"colour\""],
    );
    assert_rejected(
        &with(|v| v["vocabulary"] = serde_json::json!({"assembly=purple": ["violet"]})),
        &["vocabulary[\"assembly=purple\"]", "no value \"purple\""],
    );
    assert_rejected(
        &with(|v| v["vocabulary"] = serde_json::json!({"assembly=red": [" "]})),
        &["vocabulary[\"assembly=red\"][0]", "must not be empty"],
    );
}

#[test]
fn all_problems_are_reported_at_once() {
    let content = with(|v| {
        v["tasks"][0]["duration"] = (-1).into();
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
    // Bad input, found before any solve: the flag, the path and why.
    let out = run(&[
        "solve",
        case_study().to_str().unwrap(),
        "--json",
        json.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    let err = text(&out.stderr);
    assert!(
        err.contains("--json") && err.contains("does not exist"),
        "{err}"
    );
    assert!(!json.exists());
    // Two outputs, one of them bad: neither is written.
    let good = dir.path().join("good.json");
    let svg = dir.path().join("missing-dir/chart.svg");
    let out = run(&[
        "solve",
        case_study().to_str().unwrap(),
        "--json",
        good.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    assert!(!good.exists() && !svg.exists());
    // A folder is no file name; the other commands check their outputs the same way.
    let cs = case_study();
    let cs = cs.to_str().unwrap();
    let folder = dir.path().to_str().unwrap();
    let missing = json.to_str().unwrap();
    for args in [
        vec!["solve", cs, "--json", folder],
        vec!["diverse", cs, "--k", "1", "--json", missing],
        vec!["demo", "--out", missing],
    ] {
        let out = run(&args);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{args:?}: {}",
            text(&out.stderr)
        );
        assert!(
            text(&out.stderr).starts_with("error: --"),
            "{args:?}: {}",
            text(&out.stderr)
        );
    }
    let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert!(left.is_empty(), "nothing written: {left:?}");
}

per_backend! {
    fn diverse_writes_valid_plans_within_the_bound(b) {
        let dir = tempfile::tempdir().unwrap();
        let json = dir.path().join("plans.json");
        let problem = load_problem(&case_study()).unwrap();
        let backend = b.name();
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
            stdout.contains("shortest makespan 217 (optimal, t_opt), every plan ends by 260"),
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
        // Values that used to wrap the bound, prove a wrong optimum or panic.
        vec!["diverse", cs, "--alpha", "1e308"],
        vec!["diverse", cs, "--a", "0"],
        vec!["diverse", cs, "--a", "9223372036854775807"],
        vec!["diverse", cs, "--round-time", "1e300"],
        vec!["solve", cs, "--time-limit", "1e20"],
        vec!["explain", cs, cs, "--time-limit", "1e300"],
    ] {
        let out = run(&args);
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

/// Times so large that the weighted objective could leave 64 bits: the solver refuses the
/// model, and the person reads why and what to do (exit 2, like other bad input), not "no
/// schedule meets the preferences".
#[test]
fn times_too_large_for_preferences_are_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let mut v: serde_json::Value = serde_json::from_str(prefsched_testkit::TINY_JSON).unwrap();
    for t in v["tasks"].as_array_mut().unwrap() {
        let d = t["duration"].as_i64().unwrap();
        t["duration"] = serde_json::json!(d * 100_000_000);
    }
    let path = dir.path().join("big.json");
    std::fs::write(&path, v.to_string()).unwrap();
    let out = run(&[
        "solve",
        path.to_str().unwrap(),
        "--prefer",
        "Finish colour a first",
    ]);
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("smaller time units"), "{err}");
}

/// Durations beyond 32 bits on Pumpkin (a 32-bit solver): bad input that says what to do,
/// not a solver failure.
#[test]
fn times_too_large_for_pumpkin_are_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let mut v: serde_json::Value = serde_json::from_str(prefsched_testkit::TINY_JSON).unwrap();
    v["tasks"][0]["duration"] = serde_json::json!(1_i64 << 31);
    let path = dir.path().join("big.json");
    std::fs::write(&path, v.to_string()).unwrap();
    let out = run(&["solve", path.to_str().unwrap(), "--backend", "pumpkin"]);
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("smaller time units"), "{err}");
}

/// The same plan shows the same percentages in `solve` and in `explain` of the file `solve`
/// wrote: explain measures each preference the file measured against the file's 100 % and
/// 0 % values, not those of its own baseline solve.
#[test]
fn explain_of_a_solved_file_shows_the_same_satisfaction() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("plan.json");
    let cs = case_study();
    let cs = cs.to_str().unwrap();
    let prefer = [
        "--prefer",
        "Finish the red assembly first",
        "--prefer",
        "Leave the low-stock parts for later",
    ];
    let lines = |out: &std::process::Output| -> Vec<String> {
        text(&out.stdout)
            .lines()
            .chain(text(&out.stderr).lines())
            .filter(|l| {
                l.trim_start()
                    .starts_with(|c: char| c.is_ascii_digit() || c == '-')
            })
            .filter(|l| l.contains(" %  tasks with"))
            .map(|l| l.trim().to_string())
            .collect()
    };
    let mut args = vec![
        "solve",
        cs,
        "--time-limit",
        "3",
        "--json",
        json.to_str().unwrap(),
    ];
    args.extend(prefer);
    let solved = run(&args);
    assert!(solved.status.success(), "{}", text(&solved.stderr));
    let mut args = vec!["explain", cs, json.to_str().unwrap(), "--time-limit", "3"];
    args.extend(prefer);
    let explained = run(&args);
    assert!(explained.status.success(), "{}", text(&explained.stderr));
    let (a, b) = (lines(&solved), lines(&explained));
    assert_eq!(a.len(), 2, "{a:?}");
    assert_eq!(a, b);
    assert!(text(&explained.stdout).contains("2 of 2 preferences measured as in"));
}

/// A schedule file with a wrong type says where in the file: the task and the field.
#[test]
fn a_schedule_with_a_wrong_type_names_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.json");
    std::fs::write(
        &path,
        r#"{"makespan": 3, "tasks": [{"id": "a1", "agent": "r1", "start": "0", "end": 3}]}"#,
    )
    .unwrap();
    let tiny = prefsched_testkit::data("tiny.json");
    let out = run(&["explain", tiny.to_str().unwrap(), path.to_str().unwrap()]);
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("tasks[0].start"), "{err}");
}

/// Hard preferences that cannot hold together: `diverse` names them as `solve` does (a minimal
/// conflicting set with each sentence), exit 1, not the solver's bare "infeasible".
#[test]
fn diverse_names_conflicting_hard_preferences() {
    let tiny = prefsched_testkit::data("tiny.json");
    let a = "The colour a tasks must be done by 7";
    let b = "The colour b tasks must be done by 7";
    let out = run(&[
        "diverse",
        tiny.to_str().unwrap(),
        "--k",
        "2",
        "--round-dtime",
        "0.05",
        "--prefer",
        a,
        "--prefer",
        b,
    ]);
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("cannot all hold together"), "{err}");
    assert!(err.contains(a) && err.contains(b), "{err}");
}

#[test]
fn a_reader_that_goes_away_is_not_a_crash() {
    // `prefsched diverse … | head -1`: standard output closes before the command is done. The
    // rest of the output is dropped, the JSON is still written, the exit code is 0.
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("plans.json");
    let mut child = bin()
        .args([
            "diverse",
            case_study().to_str().unwrap(),
            "--k",
            "2",
            "--round-dtime",
            "0.02",
            "--backend",
            "pumpkin",
            "--json",
            json.to_str().unwrap(),
        ])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(json.exists(), "{err}");
}

#[test]
fn the_demo_refuses_an_instance_without_the_case_studys_features_before_it_starts() {
    let dir = tempfile::tempdir().unwrap();
    let out_path = dir.path().join("report.html");
    let tiny = prefsched_testkit::data("tiny.json");
    let out = run(&[
        "demo",
        tiny.to_str().unwrap(),
        "--out",
        out_path.to_str().unwrap(),
    ]);
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("does not fit this instance"), "{err}");
    // Nothing ran: no round was printed, no report written.
    assert!(
        !text(&out.stdout).contains("Round 0"),
        "{}",
        text(&out.stdout)
    );
    assert!(!out_path.exists());
}
