//! The benchmark instances of `data/`: they load, their precedences are reduced
//! correctly, the lower bound is sound, they round-trip, and the reference plans pass the checker.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use prefsched_model::{
    check, htn_precedences, load_problem, lower_bound, parse_problem, problem_to_json,
    topological_order, AgentKind, Problem, Schedule, Violation,
};

const CASE_STUDY_OPTIMUM: i64 = 217;

fn bench_dir() -> PathBuf {
    prefsched_testkit::data_dir()
}

/// Every instance file: the Table I grid and the case study.
fn instance_files() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(bench_dir().join("instances"))
        .expect("data/instances is readable")
        .map(|entry| entry.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    assert_eq!(files.len(), 27, "the 3 × 3 × 3 grid");
    files.push(bench_dir().join("case-study.json"));
    files
}

fn load(path: &Path) -> Problem {
    load_problem(path).unwrap_or_else(|e| panic!("{e}"))
}

fn optimal_makespans() -> BTreeMap<String, i64> {
    let text = std::fs::read_to_string(bench_dir().join("optimal-makespans.json")).unwrap();
    let mut optima: BTreeMap<String, i64> = serde_json::from_str(&text).unwrap();
    optima.insert("case-study".into(), CASE_STUDY_OPTIMUM);
    optima
}

/// The unreduced pairs straight from the file: explicit pairs ∪ the HTN decomposition.
fn full_pairs(path: &Path, problem: &Problem) -> BTreeSet<(usize, usize)> {
    let raw: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let index = |v: &serde_json::Value| problem.task_index(v.as_str().unwrap()).unwrap();
    let mut pairs: BTreeSet<(usize, usize)> = raw["precedences"]
        .as_array()
        .map(|list| list.iter().map(|p| (index(&p[0]), index(&p[1]))).collect())
        .unwrap_or_default();
    if let Some(htn) = &problem.htn {
        pairs.extend(htn_precedences(htn));
    }
    pairs
}

/// Reachability by depth-first search from every task (independent of the crate's bitsets).
fn closure(n: usize, pairs: &BTreeSet<(usize, usize)>) -> BTreeSet<(usize, usize)> {
    let mut succ = vec![Vec::new(); n];
    for &(a, b) in pairs {
        succ[a].push(b);
    }
    let mut out = BTreeSet::new();
    for start in 0..n {
        let mut seen = vec![false; n];
        let mut stack = succ[start].clone();
        while let Some(v) = stack.pop() {
            if !std::mem::replace(&mut seen[v], true) {
                out.insert((start, v));
                stack.extend(&succ[v]);
            }
        }
    }
    out
}

#[test]
fn all_instances_load() {
    for path in instance_files() {
        let p = load(&path);
        let name = path.file_stem().unwrap().to_str().unwrap();
        assert_eq!(p.name, name);
        assert_eq!(p.agents.len(), 5, "{name}");
        let humans = p
            .agents
            .iter()
            .filter(|a| a.kind == AgentKind::Human)
            .count();
        assert_eq!(humans, 1, "{name}");
        assert!(p.tasks.iter().all(|t| (10..=25).contains(&t.duration)));
        if name == "case-study" {
            assert_eq!(p.tasks.len(), 44);
            assert_eq!(p.tasks_of_agent(p.agent_index("human").unwrap()).len(), 12);
            assert_eq!(
                p.feature_names(),
                vec!["assembly", "inspection", "low_stock"]
            );
            assert!(p.htn.is_some());
            // Per assembly: 3 chains × 2 pairs, join -> inspect, 9 subassembly leaves × 2.
            assert_eq!(p.precedence_count_full, 4 * (3 * 2 + 1 + 9 * 2));
        } else {
            let n: usize = name[1..name.find('-').unwrap()].parse().unwrap();
            assert_eq!(p.tasks.len(), n, "{name}");
            assert!(p.htn.is_none());
        }
    }
}

#[test]
fn reduction_preserves_reachability() {
    for path in instance_files() {
        let p = load(&path);
        let n = p.tasks.len();
        let full = full_pairs(&path, &p);
        assert_eq!(p.precedence_count_full, full.len(), "{}", p.name);
        let reduced: BTreeSet<(usize, usize)> = p.precedences.iter().copied().collect();
        assert_eq!(reduced.len(), p.precedences.len(), "deduplicated");
        assert!(p.precedences.is_sorted(), "sorted");
        assert!(
            reduced.is_subset(&full),
            "{}: reduced pairs are given pairs",
            p.name
        );
        let reach = closure(n, &full);
        assert_eq!(closure(n, &reduced), reach, "{}", p.name);
        // Minimal: no kept pair is implied through a third task.
        for &(a, b) in &reduced {
            let implied = (0..n).any(|c| reach.contains(&(a, c)) && reach.contains(&(c, b)));
            assert!(!implied, "{}: ({a}, {b}) is redundant", p.name);
        }
    }
}

#[test]
fn lower_bound_is_at_most_the_optimum() {
    let optima = optimal_makespans();
    for path in instance_files() {
        let p = load(&path);
        let lb = lower_bound(&p);
        let optimum = optima[&p.name];
        assert!(lb.value() <= optimum, "{}: {lb:?} > {optimum}", p.name);
        assert!(lb.value() > 0);
        assert!(p.horizon() >= optimum);
    }
}

#[test]
fn greedy_schedules_pass_the_checker() {
    let optima = optimal_makespans();
    for path in instance_files() {
        let p = load(&path);
        let order = topological_order(&p);
        assert_eq!(order.len(), p.tasks.len());
        let mut starts = vec![0; p.tasks.len()];
        let mut free = vec![0; p.agents.len()];
        for &t in &order {
            let ready = p
                .precedences
                .iter()
                .filter(|&&(_, after)| after == t)
                .map(|&(before, _)| starts[before] + p.tasks[before].duration)
                .max()
                .unwrap_or(0);
            let agent = p.tasks[t].agent;
            starts[t] = ready.max(free[agent]);
            free[agent] = starts[t] + p.tasks[t].duration;
        }
        let schedule = Schedule::from_starts(&p, &starts);
        assert_eq!(check(&p, &schedule, None), vec![], "{}", p.name);
        assert!(schedule.makespan >= optima[&p.name], "{}", p.name);
        assert_eq!(schedule.starts(&p), Some(starts));
    }
}

#[test]
fn instances_round_trip() {
    for path in instance_files() {
        let p = load(&path);
        let text = serde_json::to_string_pretty(&problem_to_json(&p)).unwrap();
        let again = parse_problem(&text, &path.display().to_string()).unwrap();
        assert_eq!(again, p, "{}", p.name);
    }
}

#[test]
fn reference_plans_pass_the_checker() {
    #[derive(serde::Deserialize)]
    struct Plans {
        makespan_bound: i64,
        all: Vec<Schedule>,
    }
    let file = std::fs::File::open(bench_dir().join("plans-t150-low-s1.json.gz")).unwrap();
    let plans: Plans = serde_json::from_reader(flate2::read::GzDecoder::new(file)).unwrap();
    assert_eq!(plans.all.len(), 1000);
    assert_eq!(plans.makespan_bound, 715);
    let p = load(&bench_dir().join("instances/t150-low-s1.json"));
    for plan in &plans.all {
        assert_eq!(check(&p, plan, Some(plans.makespan_bound)), vec![]);
        assert!(plan.makespan >= lower_bound(&p).value());
    }
    // The checker is not vacuous on real plans: moving one task late breaks the bound.
    let mut broken = plans.all[0].clone();
    broken.tasks[0].start += 1000;
    broken.tasks[0].end += 1000;
    let violations = check(&p, &broken, Some(plans.makespan_bound));
    assert!(violations
        .iter()
        .any(|v| matches!(v, Violation::MakespanMismatch { .. })));
    assert!(violations
        .iter()
        .any(|v| matches!(v, Violation::MakespanExceedsBound { .. })));
}
