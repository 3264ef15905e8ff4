//! Large-neighbourhood search ([`solve_lns`]): every plan it returns solves the original
//! model and passes the independent checker, its objective is the one evaluated on the plan,
//! it is never worse than the solve of the whole model it starts with, it keeps to its budget,
//! the same seed gives the same plan, and outside its conditions it is one plain solve.

use prefsched_cp::{eval, Backend, LinearExpr, SolveParams, Status};
use prefsched_model::{check, Problem, Schedule};
use prefsched_plan::{greedy_schedule, solve_lns, LnsConfig, ScheduleModel, STEP_RANGE};

/// A non-regular objective: every third task as late as possible (weight 2), the others as
/// early as possible, plus the makespan, within the greedy schedule's makespan.
fn model(problem: &Problem) -> ScheduleModel {
    let bound = greedy_schedule(problem).makespan;
    let mut sm = ScheduleModel::new(problem, Some(bound));
    let mut objective = LinearExpr::from(sm.makespan);
    for (i, &s) in sm.starts.iter().enumerate() {
        let c = if i % 3 == 0 { -2 } else { 1 };
        objective = objective + LinearExpr::from(s) * c;
    }
    sm.model.minimize(objective);
    let starts: Vec<i64> = greedy_schedule(problem)
        .tasks
        .iter()
        .map(|t| t.start)
        .collect();
    sm.hint_starts(&starts);
    sm
}

fn params(budget: f64, seed: u64) -> SolveParams {
    SolveParams {
        workers: 1,
        seed,
        deterministic_limit: Some(budget),
        ..SolveParams::default()
    }
}

fn objective_of(sm: &ScheduleModel, values: &[i64]) -> i64 {
    eval(sm.model.objective().expect("an objective"), values)
}

#[test]
fn lns_plans_are_valid_never_worse_than_its_first_solve_and_deterministic() {
    let backend = prefsched_testkit::cpsat();
    let problem = prefsched_testkit::instance("t50-low-s1");
    let sm = model(&problem);
    let config = LnsConfig::default();
    let budget = 0.3;
    let out = solve_lns(&problem, &backend, &sm, &params(budget, 4), &config).unwrap();
    assert!(out.status.has_solution(), "{:?}", out.status);
    assert_eq!(sm.model.violation(&out.values), None);
    let starts = sm.starts_of(&out.values);
    let schedule = Schedule::from_starts(&problem, &starts);
    let bound = greedy_schedule(&problem).makespan;
    assert!(check(&problem, &schedule, Some(bound)).is_empty());
    assert_eq!(out.objective, Some(objective_of(&sm, &out.values)));
    // Its first step is this solve of the whole model; LNS only ever accepts improvements.
    let first = backend
        .solve(&sm.model, &params(budget * config.first_share, 4))
        .unwrap();
    assert!(
        out.objective <= first.objective,
        "{:?} > {:?}",
        out.objective,
        first.objective
    );
    // The budget is kept (a step may overrun its limit by a little).
    let spent = out.deterministic_time.unwrap();
    assert!(spent <= budget + STEP_RANGE.1, "{spent} > {budget}");
    // Same seed, same plan.
    let again = solve_lns(&problem, &backend, &sm, &params(budget, 4), &config).unwrap();
    assert_eq!(again.values, out.values);
}

#[test]
fn lns_pool_holds_valid_plans_within_its_size() {
    let backend = prefsched_testkit::cpsat();
    let problem = prefsched_testkit::instance("t50-low-s1");
    let sm = model(&problem);
    let p = SolveParams {
        pool_size: 5,
        ..params(0.2, 1)
    };
    let out = solve_lns(&problem, &backend, &sm, &p, &LnsConfig::default()).unwrap();
    assert!(out.pool.len() <= 5);
    assert!(!out.pool.is_empty(), "the solves met more than one plan");
    sm.model.verify("cpsat", &out).unwrap();
    // None of the pool beats the returned plan.
    let best = objective_of(&sm, &out.values);
    assert!(out.pool.iter().all(|v| objective_of(&sm, v) >= best));
}

#[test]
fn outside_its_conditions_lns_is_one_plain_solve() {
    let backend = prefsched_testkit::cpsat();
    let problem = prefsched_testkit::case_study();
    let sm = model(&problem);
    let config = LnsConfig::default();
    // A budget below the least for LNS, and no deterministic limit: the plain solve's result.
    let small = params(prefsched_plan::LNS_MIN_BUDGET / 2.0, 0);
    let lns = solve_lns(&problem, &backend, &sm, &small, &config).unwrap();
    let plain = backend.solve(&sm.model, &small).unwrap();
    assert_eq!(lns.values, plain.values);
    assert_eq!(lns.deterministic_time, plain.deterministic_time);
    // More tasks than LNS pays for: the plain solve's result.
    let large = prefsched_testkit::instance("t100-med-s1");
    assert!(large.tasks.len() > prefsched_plan::LNS_MAX_TASKS);
    let sm_large = model(&large);
    let lns = solve_lns(&large, &backend, &sm_large, &params(0.2, 0), &config).unwrap();
    let plain = backend.solve(&sm_large.model, &params(0.2, 0)).unwrap();
    assert_eq!(lns.values, plain.values);
    // A solve of the whole model that proves its plan optimal ends the search.
    let tiny = prefsched_testkit::tiny();
    let sm = model(&tiny);
    let out = solve_lns(&tiny, &backend, &sm, &params(0.5, 0), &config).unwrap();
    assert_eq!(out.status, Status::Optimal);
}
