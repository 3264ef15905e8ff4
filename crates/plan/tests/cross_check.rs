//! Property test: on random small instances each backend proves the optimal makespan that a
//! brute force over all agent sequences finds (so both agree), and every schedule passes the
//! independent checker.

use std::time::Duration;

use prefsched_cp::{SolveParams, Status};
use prefsched_model::{check, Problem};
use prefsched_plan::{greedy_schedule, solve_makespan, MakespanOptions};
use prefsched_testkit::per_backend;
use prefsched_testkit::random::{instance, to_problem};
use proptest::prelude::*;

/// Optimal makespan by enumerating every order of tasks on every agent (semi-active schedules
/// contain an optimal one).
fn brute_force(p: &Problem) -> i64 {
    // Milestones (duration 0) do not occupy their agent: only the other tasks are ordered.
    let per_agent: Vec<Vec<usize>> = (0..p.agents.len())
        .map(|a| {
            p.tasks_of_agent(a)
                .into_iter()
                .filter(|&i| p.tasks[i].duration > 0)
                .collect()
        })
        .collect();
    let mut best = i64::MAX;
    let mut orders: Vec<Vec<usize>> = per_agent.clone();
    fn permutations(v: &[usize]) -> Vec<Vec<usize>> {
        if v.len() <= 1 {
            return vec![v.to_vec()];
        }
        let mut out = Vec::new();
        for i in 0..v.len() {
            let mut rest = v.to_vec();
            let x = rest.remove(i);
            for mut tail in permutations(&rest) {
                tail.insert(0, x);
                out.push(tail);
            }
        }
        out
    }
    let all: Vec<Vec<Vec<usize>>> = per_agent.iter().map(|v| permutations(v)).collect();
    let mut idx = vec![0usize; all.len()];
    loop {
        for (a, i) in idx.iter().enumerate() {
            orders[a] = all[a][*i].clone();
        }
        if let Some(m) = semi_active(p, &orders) {
            best = best.min(m);
        }
        // next combination
        let mut k = 0;
        loop {
            if k == idx.len() {
                return best;
            }
            idx[k] += 1;
            if idx[k] < all[k].len() {
                break;
            }
            idx[k] = 0;
            k += 1;
        }
    }
}

/// Makespan of the earliest-start schedule for fixed agent orders (None if they contradict the
/// precedences).
fn semi_active(p: &Problem, orders: &[Vec<usize>]) -> Option<i64> {
    let n = p.tasks.len();
    let mut edges: Vec<(usize, usize)> = p.precedences.clone();
    for o in orders {
        edges.extend(o.windows(2).map(|w| (w[0], w[1])));
    }
    let mut indeg = vec![0; n];
    for &(_, b) in &edges {
        indeg[b] += 1;
    }
    let mut start = vec![0i64; n];
    let mut queue: Vec<usize> = (0..n).filter(|&i| indeg[i] == 0).collect();
    let mut seen = 0;
    while let Some(i) = queue.pop() {
        seen += 1;
        for &(a, b) in &edges {
            if a == i {
                start[b] = start[b].max(start[i] + p.tasks[i].duration);
                indeg[b] -= 1;
                if indeg[b] == 0 {
                    queue.push(b);
                }
            }
        }
    }
    (seen == n).then(|| {
        (0..n)
            .map(|i| start[i] + p.tasks[i].duration)
            .max()
            .unwrap_or(0)
    })
}

/// 96 random instances per test and backend.
fn config() -> ProptestConfig {
    ProptestConfig {
        cases: 96,
        ..ProptestConfig::default()
    }
}

per_backend! {
    fn optimum_equals_brute_force(b) {
        proptest!(config(), |((agents, tasks, pairs) in instance())| {
            let p = to_problem(agents, &tasks, &pairs);
            let expected = brute_force(&p);
            let greedy = greedy_schedule(&p);
            prop_assert!(check(&p, &greedy, None).is_empty());
            prop_assert!(greedy.makespan >= expected);
            let opts = MakespanOptions {
                params: SolveParams { time_limit: Some(Duration::from_secs(10)), ..SolveParams::default() },
                makespan_bound: None,
            };
            let out = solve_makespan(&p, b, &opts).unwrap();
            prop_assert_eq!(out.status, Status::Optimal, "{}", b.name());
            let s = out.schedule.unwrap();
            prop_assert!(check(&p, &s, None).is_empty());
            prop_assert_eq!(s.makespan, expected, "{}", b.name());
            prop_assert!(out.lower_bound.value() <= expected);
        });
    }

    fn a_bound_below_the_optimum_is_infeasible(b) {
        proptest!(config(), |((agents, tasks, pairs) in instance())| {
            let p = to_problem(agents, &tasks, &pairs);
            let expected = brute_force(&p);
            let at = MakespanOptions { params: SolveParams::default(), makespan_bound: Some(expected) };
            let below = MakespanOptions { params: SolveParams::default(), makespan_bound: Some(expected - 1) };
            let ok = solve_makespan(&p, b, &at).unwrap();
            prop_assert_eq!(ok.schedule.map(|s| s.makespan), Some(expected));
            let none = solve_makespan(&p, b, &below).unwrap();
            prop_assert_eq!(none.status, Status::Infeasible, "{}", b.name());
        });
    }
}

/// The portfolio (CP-SAT and Pumpkin racing on two workers, each split of the workers, the
/// head start and the overlap cut to 1 ms so that the phase after them runs too) proves the
/// same optimum as each backend alone and the brute force.
#[test]
fn the_portfolio_returns_the_optimum_of_each_backend_alone() {
    use prefsched_cp::portfolio::{Portfolio, Split};
    let cpsat = prefsched_testkit::cpsat();
    let portfolios: Vec<Portfolio> = [
        Split::HEAD,
        Split::HeadStart(Duration::from_millis(1)),
        Split::Shared,
        Split::Oversubscribed,
        Split::DEFAULT,
        // Pumpkin stopped after 1 ms: CP-SAT alone proves it on both workers.
        Split::Overlap(Duration::from_millis(1)),
    ]
    .into_iter()
    .map(|s| Portfolio::with_split(cpsat.clone(), s))
    .collect();
    let params = SolveParams {
        time_limit: Some(Duration::from_secs(10)),
        workers: 2,
        ..SolveParams::default()
    };
    let opts = MakespanOptions {
        params,
        makespan_bound: None,
    };
    proptest!(ProptestConfig { cases: 48, ..ProptestConfig::default() }, |((agents, tasks, pairs) in instance())| {
        let p = to_problem(agents, &tasks, &pairs);
        let expected = brute_force(&p);
        let alone: Vec<i64> = [&cpsat as &dyn prefsched_cp::Backend, &prefsched_testkit::pumpkin()]
            .iter()
            .map(|b| solve_makespan(&p, *b, &opts).unwrap().schedule.unwrap().makespan)
            .collect();
        prop_assert_eq!(&alone, &vec![expected, expected]);
        for portfolio in &portfolios {
            let out = solve_makespan(&p, portfolio, &opts).unwrap();
            prop_assert_eq!(out.status, Status::Optimal);
            prop_assert!(out.raw.solver == "cpsat" || out.raw.solver == "pumpkin");
            let s = out.schedule.unwrap();
            prop_assert!(check(&p, &s, None).is_empty());
            prop_assert_eq!(s.makespan, expected);
        }
    });
}
