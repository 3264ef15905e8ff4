//! The 12 sentences of data/prefs/cases.json: solving the case study with each meaning
//! (makespan ≤ ⌊1.2·217⌋ = 260) brings the kind's metric, computed here on the output schedule
//! itself, to within 10% of the gap between "without the preference" and "best within bound".

use prefsched_cp::SolveParams;
use prefsched_model::{check, Problem};
use prefsched_plan::{solve_baseline, solve_preferred, PreferredOptions};
use prefsched_prefs::{preference_from_meaning, Template, Uncompiled};
use prefsched_testkit::{case_study, cpsat, read_json};

/// The metric of cases.json's `about` (lower is better), on start times.
fn metric(p: &Problem, t: &Template, starts: &[i64]) -> f64 {
    let end = |i: usize| starts[i] + p.tasks[i].duration;
    let set = |s: &prefsched_prefs::Selector| s.resolve(p).unwrap();
    match t {
        Template::Early(s) => set(s).into_iter().map(end).max().unwrap() as f64,
        Template::Late(s) => {
            let v = set(s);
            -(v.iter().map(|&i| starts[i]).sum::<i64>() as f64) / v.len() as f64
        }
        Template::Group(s) => {
            let v = set(s);
            let mut total = 0;
            for &i in &v {
                for &j in v.iter().filter(|&&j| j != i) {
                    total += (starts[j] - end(i)).abs();
                }
            }
            total as f64
        }
        Template::Precede { before, after } => {
            let (a, b) = (set(before), set(after));
            let mut n = 0;
            for &i in &a {
                for &j in b.iter().filter(|&&j| j != i) {
                    n += i64::from(end(i) > starts[j]);
                }
            }
            n as f64
        }
        Template::Avoid { tasks, from, to } => set(tasks)
            .into_iter()
            .map(|i| (end(i).min(*to) - starts[i].max(*from)).max(0))
            .sum::<i64>() as f64,
        Template::Deadline { tasks, time } => set(tasks)
            .into_iter()
            .map(|i| (end(i) - time).max(0))
            .sum::<i64>() as f64,
        Template::Release { tasks, time } => set(tasks)
            .into_iter()
            .map(|i| (time - starts[i]).max(0))
            .sum::<i64>() as f64,
        Template::Script { .. } => panic!("cases.json has no scripts"),
    }
}

#[test]
fn every_case_reaches_its_target_on_the_case_study() {
    let doc = read_json("prefs/cases.json");
    let p = case_study();
    let cpsat = cpsat();
    let mut failures = Vec::new();
    let params = SolveParams {
        deterministic_limit: Some(2.0),
        ..SolveParams::default()
    };
    let baseline = solve_baseline(&p, &cpsat, 1.2, &params).unwrap();
    assert_eq!(baseline.bound.bound, 260);
    for case in doc["cases"].as_array().unwrap() {
        let text = case["text"].as_str().unwrap();
        let pref = preference_from_meaning(&p, &case["meaning"], text).unwrap();
        let options = PreferredOptions {
            params: params.clone(),
            ..PreferredOptions::default()
        };
        // One preference alone: its weighting does not matter (raw: no probe).
        let prefs = &Uncompiled::raw(std::slice::from_ref(&pref));
        let out = solve_preferred(&p, &cpsat, prefs, &baseline, &options).unwrap();
        let starts = out.starts.expect("a schedule");
        assert!(check(&p, out.schedule.as_ref().unwrap(), Some(260)).is_empty());
        let got = metric(&p, &pref.template, &starts);
        let without = case["reference"]["metric_without_preference"]
            .as_f64()
            .unwrap();
        let best = case["reference"]["best_within_bound"].as_f64().unwrap();
        let target = best + 0.1 * (without - best);
        eprintln!(
            "{text:60} metric {got:9.2} target ≤ {target:9.2} (best {best}, without {without})"
        );
        if got > target + 1e-9 || (pref.hard && got != 0.0 && best == 0.0) {
            failures.push(format!("{text}: {got} > {target}"));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
