//! Both backends prove the known optimal makespans; every schedule passes the checker.

use std::time::Duration;

use prefsched_cp::{cpsat::CpSat, pumpkin::Pumpkin, Backend, SolveParams, Status};
use prefsched_model::{check, load_problem, Problem};
use prefsched_plan::{solve_makespan, MakespanOptions};

fn bench_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/bench")
}

fn known_optima() -> serde_json::Map<String, serde_json::Value> {
    let text = std::fs::read_to_string(bench_dir().join("optimal-makespans.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// CP-SAT must be available in tests: a missing library fails the run, never skips it.
fn cpsat() -> CpSat {
    CpSat::load().unwrap_or_else(|e| panic!("{e}"))
}

fn backends() -> Vec<Box<dyn Backend>> {
    vec![Box::new(cpsat()), Box::new(Pumpkin)]
}

fn prove(problem: &Problem, backend: &dyn Backend, limit: Duration) -> (Status, Option<i64>) {
    let opts = MakespanOptions {
        params: SolveParams {
            time_limit: Some(limit),
            ..SolveParams::default()
        },
        makespan_bound: None,
    };
    let out = solve_makespan(problem, backend, &opts).unwrap();
    if let Some(s) = &out.schedule {
        assert!(check(problem, s, None).is_empty());
        assert!(s.makespan >= out.lower_bound.value());
    }
    (out.status, out.schedule.map(|s| s.makespan))
}

#[test]
fn case_study_optimum_is_217_on_both_backends() {
    let p = load_problem(&bench_dir().join("case-study.json")).unwrap();
    for b in backends() {
        assert_eq!(
            prove(&p, b.as_ref(), Duration::from_secs(30)),
            (Status::Optimal, Some(217)),
            "{}",
            b.name()
        );
    }
}

#[test]
fn benchmark_optima_agree_with_reference() {
    // Instances whose proof takes well under a second on both backends (the benchmark
    // harness covers all 27); the 150-task low-density ones take seconds and are left to it.
    let optima = known_optima();
    let mut checked = 0;
    for (name, opt) in &optima {
        if name.starts_with("t150-low") || name.starts_with("t100-low") {
            continue;
        }
        let p = load_problem(&bench_dir().join(format!("instances/{name}.json"))).unwrap();
        for b in backends() {
            let got = prove(&p, b.as_ref(), Duration::from_secs(20));
            assert_eq!(
                got,
                (Status::Optimal, opt.as_i64()),
                "{name} on {}",
                b.name()
            );
        }
        checked += 1;
    }
    assert!(checked >= 18, "only {checked} instances checked");
}
