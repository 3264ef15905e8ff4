//! Both backends prove the known optimal makespans; every schedule passes the checker.

use std::time::Duration;

use prefsched_cp::{Backend, SolveParams, Status};
use prefsched_model::{check, Problem};
use prefsched_plan::{solve_makespan, MakespanOptions};
use prefsched_testkit::{case_study, instance, per_backend, read_json};

fn known_optima() -> serde_json::Map<String, serde_json::Value> {
    read_json("optimal-makespans.json")
        .as_object()
        .unwrap()
        .clone()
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

per_backend! {
    fn case_study_optimum_is_217(backend) {
        let p = case_study();
        assert_eq!(
            prove(&p, backend, Duration::from_secs(30)),
            (Status::Optimal, Some(217))
        );
    }

    fn benchmark_optima_agree_with_reference(backend) {
        // Instances whose proof takes well under a second on both backends (the benchmark
        // harness covers all 27); the 150-task low-density ones take seconds and are left to it.
        let optima = known_optima();
        let mut checked = 0;
        for (name, opt) in &optima {
            if name.starts_with("t150-low") || name.starts_with("t100-low") {
                continue;
            }
            let p = instance(name);
            let got = prove(&p, backend, Duration::from_secs(20));
            assert_eq!(got, (Status::Optimal, opt.as_i64()), "{name}");
            checked += 1;
        }
        assert!(checked >= 18, "only {checked} instances checked");
    }
}
