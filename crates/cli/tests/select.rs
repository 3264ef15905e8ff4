//! `prefsched select` end to end: plans from `prefsched diverse`, chosen plans valid, distinct,
//! the same for the same seed; bad input is exit code 2 with nothing written.

use std::process::{Command, Output};

use prefsched_model::{check, load_problem, Schedule};
use prefsched_testkit::case_study_path as case_study;

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_prefsched"))
        .args(args)
        .output()
        .expect("runs")
}

/// `prefsched diverse` on the case study with `args`, written to `dir`/plans.json: its path
/// and its JSON.
fn diverse(dir: &std::path::Path, args: &[&str]) -> (std::path::PathBuf, serde_json::Value) {
    let plans = dir.join("plans.json");
    let cs = case_study();
    let mut all = vec!["diverse", cs.to_str().unwrap()];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--json", plans.to_str().unwrap()]);
    let out = run(&all);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc = serde_json::from_str(&std::fs::read_to_string(&plans).unwrap()).unwrap();
    (plans, doc)
}

/// `prefsched select` of 4 plans of `plans` on the case study's features with `args`, written to
/// `json`.
fn select(plans: &std::path::Path, json: &std::path::Path, args: &[&str]) -> Output {
    let cs = case_study();
    let mut all = vec![
        "select",
        plans.to_str().unwrap(),
        "--instance",
        cs.to_str().unwrap(),
        "--features",
        "assembly,low_stock,inspection",
        "--n",
        "4",
    ];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--json", json.to_str().unwrap()]);
    run(&all)
}

#[test]
fn select_shows_distinct_valid_plans_and_the_same_ones_again() {
    let dir = tempfile::tempdir().unwrap();
    let (plans, _) = diverse(
        dir.path(),
        &["--k", "3", "--round-dtime", "0.3", "--backend", "pumpkin"],
    );
    let problem = load_problem(&case_study()).unwrap();
    let mut picks = Vec::new();
    for (i, method) in ["cluster", "cluster", "paper", "topk", "random"]
        .iter()
        .enumerate()
    {
        let json = dir.path().join(format!("sel{i}.json"));
        let out = select(
            &plans,
            &json,
            &[
                "--method",
                method,
                "--prefer",
                "finish the red assembly as early as possible",
            ],
        );
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(stdout.contains(&format!("by {method}")), "{stdout}");
        let doc: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        let chosen = doc["chosen"].as_array().unwrap();
        assert_eq!(chosen.len(), 4);
        let mut idx: Vec<u64> = chosen
            .iter()
            .map(|c| c["index"].as_u64().unwrap())
            .collect();
        for c in chosen {
            let s: Schedule = serde_json::from_value(c.clone()).unwrap();
            assert!(check(&problem, &s, doc["bound"].as_i64()).is_empty());
            assert!(c["penalties"].as_object().unwrap().len() == 1);
            if *method == "cluster" {
                assert!(c["sets_apart"].as_str().unwrap().starts_with("assembly: "));
                assert!(c["cluster_size"].as_u64().unwrap() >= 1);
            }
        }
        picks.push(idx.clone());
        idx.sort();
        idx.dedup();
        assert_eq!(idx.len(), 4, "{method} picked a plan twice");
    }
    assert_eq!(picks[0], picks[1], "same seed, same plans");
}

/// Plans made with a preference in force: `select` weighs it by the scale the run measured
/// (its best within the bound, its value without preferences), which `diverse --json` states,
/// so each chosen plan has the satisfaction `diverse` gave it — not one measured over plans
/// that were all made for it, whose shortest is no preference-free plan.
#[test]
fn select_measures_preferences_as_the_run_the_plans_came_from() {
    let dir = tempfile::tempdir().unwrap();
    let red = "Finish the red assembly as early as possible";
    let (plans, made) = diverse(
        dir.path(),
        &["--k", "2", "--round-dtime", "0.1", "--prefer", red],
    );
    let row = &made["preferences"][0];
    assert!(
        row["best"].as_i64().unwrap() < row["baseline"].as_i64().unwrap(),
        "{row}"
    );
    let json = dir.path().join("sel.json");
    let out = select(&plans, &json, &["--prefer", red]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("(1 of 1 preferences measured as in "),
        "{stderr}"
    );
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let all = made["all"].as_array().unwrap();
    for c in doc["chosen"].as_array().unwrap() {
        let plan = &all[c["index"].as_u64().unwrap() as usize];
        let sat = c["preferences"][0]["satisfaction"].as_f64().unwrap();
        let written = plan["satisfaction"][0].as_f64().unwrap();
        assert!(
            (sat - written).abs() < 1e-9,
            "select {sat}, diverse {written}"
        );
        assert_eq!(c["preferences"][0]["best"], row["best"]);
        assert_eq!(c["preferences"][0]["baseline"], row["baseline"]);
    }
}

#[test]
fn select_rejects_bad_input_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let cs = case_study();
    let cs = cs.to_str().unwrap();
    let out_json = dir.path().join("out.json");
    let broken = dir.path().join("broken.json");
    std::fs::write(&broken, "{\"all\": [{\"makespan\": 3, \"tasks\": []}]").unwrap();
    let wrong = dir.path().join("wrong.json");
    std::fs::write(&wrong, "{\"all\": [{\"makespan\": 3, \"tasks\": []}]}").unwrap();
    for (plans, features, needle) in [
        (broken.to_str().unwrap(), "assembly", "malformed JSON"),
        (wrong.to_str().unwrap(), "assembly", "all[0]"),
        ("/nonexistent/plans.json", "assembly", "could not read"),
    ] {
        let out = run(&[
            "select",
            plans,
            "--instance",
            cs,
            "--features",
            features,
            "--json",
            out_json.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains(needle), "expected {needle:?} in {err}");
        assert!(!out_json.exists());
    }
}
