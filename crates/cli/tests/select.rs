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

#[test]
fn select_shows_distinct_valid_plans_and_the_same_ones_again() {
    let dir = tempfile::tempdir().unwrap();
    let cs = case_study();
    let cs = cs.to_str().unwrap();
    let plans = dir.path().join("plans.json");
    let out = run(&[
        "diverse",
        cs,
        "--k",
        "3",
        "--round-dtime",
        "0.3",
        "--backend",
        "pumpkin",
        "--json",
        plans.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let problem = load_problem(&case_study()).unwrap();
    let mut picks = Vec::new();
    for (i, method) in ["cluster", "cluster", "paper", "topk", "random"]
        .iter()
        .enumerate()
    {
        let json = dir.path().join(format!("sel{i}.json"));
        let out = run(&[
            "select",
            plans.to_str().unwrap(),
            "--instance",
            cs,
            "--features",
            "assembly,low_stock,inspection",
            "--n",
            "4",
            "--method",
            method,
            "--prefer",
            "finish the red assembly as early as possible",
            "--json",
            json.to_str().unwrap(),
        ]);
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
