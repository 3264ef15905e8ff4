//! Group moves: a cheap local search that improves a preference solve's warm start.
//!
//! A plan is read as a priority list — its start times, or its end times read backwards — and
//! a move shifts one group of tasks in that list: the tasks of one feature value, or of one
//! agent, to the front, to the back, part of the way, or closer together. List scheduling
//! ([`list_schedule`]) turns the list back into a plan, forwards (every task as early as its
//! predecessors and its agent allow) or backwards (every task as late as the bound allows).
//! Plans are compared by the solve's own objective `W·Σ w·λ + A·t` ([`start_cost`]: within
//! the bound, hard preferences kept); the best move is taken while one improves, at most
//! [`PASSES`] times. The groups come from the instance (its features and agents), never from
//! the preferences, so the search serves any objective, a script's too.
//!
//! It only warm-starts the solve: the backend still searches from it and decides. Why it
//! exists (docs/search.md, "Group moves"): a round's aimed solves get 0.05 deterministic s
//! each, and a plain CP-SAT search that short improves a plan locally but rarely moves a
//! whole group of tasks to the other end of the schedule, which is what one preference (a
//! group early, late, together, or before another) asks for.
//!
//! Deterministic: a pure function of its inputs (ties go to the first move in a fixed order).

use prefsched_model::{FeatureValue, Problem};

use prefsched_cp::{Backend, SolveParams};

use crate::list_schedule;
use crate::lns::{lns_budget, LnsConfig};
use crate::objective::{start_cost, ObjectiveTerms};

/// The most moves taken from one start.
pub const PASSES: usize = 6;

/// Whether group moves improve the warm start of a solve under `params` that searches by
/// `lns` (`None`: one plain solve): only where one plain solve follows. LNS moves a feature
/// value's tasks itself, and measured (docs/search.md, "Group moves"), from a moved start it
/// ends worse as often as better.
pub fn moves_apply(
    problem: &Problem,
    backend: &dyn Backend,
    params: &SolveParams,
    lns: Option<&LnsConfig>,
) -> bool {
    lns.is_none() || lns_budget(problem, backend, params).is_none()
}

/// How many of the next-best candidates lend their groups to the best one's group moves
/// ([`polish`]'s donors). Measured on the simulated people (docs/search.md, "Donors"): with 16
/// donors in the aimed solves the mean regret after two sentences fell from 0.066 to 0.052
/// (0.040 with the round before's aimed plans among the candidates); with 4 a case study
/// person kept 0.230 where 16 reached 0.098.
pub const DONORS: usize = 16;

/// How many of the best candidates [`warm_start`] polishes, each with the others as donors,
/// keeping the best result. The best candidate under the solve's objective is often a plan
/// good for what it already held and far from what the objective adds (a plan with one group
/// packed, for a person who also wants another group before a third); a runner-up can lead
/// somewhere better by group moves. Measured on the simulated people (docs/search.md,
/// "Several starts"): one t50-low-s1 person's regret after two sentences fell from 0.965 to
/// 0.125 with 4; 8 did no better than 4. Over 48 people the regret fell after 0, 1 and all
/// sentences and stayed after two. The moves' work, 1.5 % of a round's CPU with one start,
/// is about four times that: the demo's round-2 aimed stage took 6.9–7.9 s in three runs
/// against 4.8–7.0 s in three with one start.
pub const STARTS: usize = 4;

/// The warm start of a preference solve: the best of `candidates` under [`start_cost`], or,
/// when `moves` is set, the best plan group moves ([`polish`]) reach from one of the
/// [`STARTS`] best distinct candidates, each polished with the next [`DONORS`] others in cost
/// order as donors. Never worse than the best candidate; ties in cost go to the earlier
/// candidate, then to the earlier start.
pub fn warm_start<'a>(
    problem: &Problem,
    terms: &dyn ObjectiveTerms,
    bound: i64,
    a: i64,
    candidates: impl IntoIterator<Item = &'a Vec<i64>>,
    moves: bool,
) -> Option<Vec<i64>> {
    let ranked = crate::ranked_starts(problem, terms, bound, a, candidates);
    let best = *ranked.first()?;
    if !moves {
        return Some(best.clone());
    }
    // Every start is a ranked candidate (within the bound and the hard preferences) and a
    // move keeps it so, so each has a cost; `min_by_key` keeps the first of equal ones.
    distinct(&ranked, None, STARTS)
        .into_iter()
        .filter_map(|start| {
            let donors = distinct(&ranked, Some(start), DONORS);
            let plan =
                polish(problem, terms, bound, a, start, &donors).unwrap_or_else(|| start.to_vec());
            start_cost(problem, terms, bound, a, &plan).map(|c| (c, plan))
        })
        .min_by_key(|(c, _)| *c)
        .map(|(_, plan)| plan)
        .or_else(|| Some(best.clone()))
}

/// The first `limit` distinct plans of `ranked`, `except` left out.
fn distinct<'a>(ranked: &[&'a Vec<i64>], except: Option<&[i64]>, limit: usize) -> Vec<&'a [i64]> {
    let mut out: Vec<&[i64]> = Vec::with_capacity(limit);
    for c in ranked {
        if out.len() == limit {
            break;
        }
        if Some(c.as_slice()) != except && !out.contains(&c.as_slice()) {
            out.push(c);
        }
    }
    out
}

/// The groups moves act on: the tasks of each feature value and of each agent (neither empty
/// nor all tasks), each set once, in a fixed order.
pub fn task_groups(problem: &Problem) -> Vec<Vec<usize>> {
    let n = problem.tasks.len();
    let mut out: Vec<Vec<usize>> = Vec::new();
    let mut push = |g: Vec<usize>| {
        if !g.is_empty() && g.len() < n && !out.contains(&g) {
            out.push(g);
        }
    };
    for name in problem.feature_names() {
        let mut values: Vec<&FeatureValue> = problem
            .tasks
            .iter()
            .filter_map(|t| t.features.get(&name))
            .collect();
        values.sort();
        values.dedup();
        for v in values {
            push(
                (0..n)
                    .filter(|&i| problem.tasks[i].features.get(&name) == Some(v))
                    .collect(),
            );
        }
    }
    for agent in 0..problem.agents.len() {
        push(problem.tasks_of_agent(agent));
    }
    out
}

/// How a move shifts a group's positions in the list.
#[derive(Clone, Copy)]
enum Shift {
    /// To the front, or part of the way (by this many time units).
    Earlier(i64),
    /// To the back, or part of the way.
    Later(i64),
    /// Towards the group's median position, to an eighth of their spread.
    Together,
}

/// The best plan reachable from `start` by group moves, when it is better than `start` under
/// [`start_cost`]; `None` when no move improves it (or `start` itself is out of the bound).
/// Besides the shifts, a move may give one group the places it has in a donor plan (its
/// tasks' starts, or ends read backwards, from `donors`) and keep every other task's: a
/// crossover that joins what one good plan does with one group to what another does with
/// the rest, which no shift of the group reaches (a group packed together on several agents
/// in one plan, the others placed late in another).
pub fn polish(
    problem: &Problem,
    terms: &dyn ObjectiveTerms,
    bound: i64,
    a: i64,
    start: &[i64],
    donors: &[&[i64]],
) -> Option<Vec<i64>> {
    let groups = task_groups(problem);
    let n = problem.tasks.len();
    let donated: Vec<[Vec<i64>; 2]> = donors
        .iter()
        .filter(|d| d.len() == n)
        .map(|d| [false, true].map(|backward| positions(problem, d, backward)))
        .collect();
    let cost = |s: &[i64]| start_cost(problem, terms, bound, a, s);
    let mut best_cost = cost(start)?;
    let mut best: Option<Vec<i64>> = None;
    let far = bound.max(1) * 4;
    let part = (bound / 4).max(1);
    let shifts = [
        Shift::Earlier(far),
        Shift::Later(far),
        Shift::Earlier(part),
        Shift::Later(part),
        Shift::Together,
    ];
    for _ in 0..PASSES {
        let current = best.as_deref().unwrap_or(start);
        let mut step: Option<(i64, Vec<i64>)> = None;
        let mut consider = |s: Vec<i64>| {
            if let Some(c) = cost(&s) {
                if c < step.as_ref().map_or(best_cost, |(b, _)| *b) {
                    step = Some((c, s));
                }
            }
        };
        // The list read forwards and backwards, once per pass.
        let lists = [false, true].map(|backward| (backward, positions(problem, current, backward)));
        // The plan itself, left- and right-justified; then every move of every group.
        for (backward, pos) in &lists {
            consider(schedule(problem, pos, *backward, bound));
        }
        for g in &groups {
            for from in &donated {
                for (backward, pos) in &lists {
                    let mut moved = pos.clone();
                    let place = &from[usize::from(*backward)];
                    g.iter().for_each(|&i| moved[i] = place[i]);
                    consider(schedule(problem, &moved, *backward, bound));
                }
            }
            for &shift in &shifts {
                for (backward, pos) in &lists {
                    let mut moved = pos.clone();
                    shift_group(&mut moved, g, shift);
                    consider(schedule(problem, &moved, *backward, bound));
                }
            }
        }
        match step {
            Some((c, s)) => {
                best_cost = c;
                best = Some(s);
            }
            None => break,
        }
    }
    best
}

/// A task's place in the list: its start (forwards) or its end (backwards), ties by index.
fn positions(problem: &Problem, starts: &[i64], backward: bool) -> Vec<i64> {
    starts
        .iter()
        .zip(&problem.tasks)
        .map(|(&s, t)| if backward { s + t.duration } else { s })
        .collect()
}

fn shift_group(pos: &mut [i64], group: &[usize], shift: Shift) {
    match shift {
        Shift::Earlier(d) => group.iter().for_each(|&i| pos[i] -= d),
        Shift::Later(d) => group.iter().for_each(|&i| pos[i] += d),
        Shift::Together => {
            let mut p: Vec<i64> = group.iter().map(|&i| pos[i]).collect();
            p.sort_unstable();
            let m = p[p.len() / 2];
            group.iter().for_each(|&i| pos[i] = m + (pos[i] - m) / 8);
        }
    }
}

/// List scheduling of positions: forwards the earliest position goes first; backwards the
/// latest, placed as late as `bound` allows.
fn schedule(problem: &Problem, pos: &[i64], backward: bool, bound: i64) -> Vec<i64> {
    let lo = pos.iter().copied().min().unwrap_or(0);
    let hi = pos.iter().copied().max().unwrap_or(0);
    let keys: Vec<u64> = pos
        .iter()
        .map(|&p| if backward { p - lo } else { hi - p } as u64)
        .collect();
    list_schedule(problem, &keys, backward, backward.then_some(bound))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::makespan;
    use crate::objective::NoTerms;

    /// Tasks `late` start as late as possible (λ = Σ (H − s)), the others weigh nothing.
    struct LateSum(Vec<usize>, i64);

    impl ObjectiveTerms for LateSum {
        fn add_to(
            &self,
            _: &Problem,
            _: &mut crate::ScheduleModel,
        ) -> Result<prefsched_cp::LinearExpr, crate::PlanError> {
            unreachable!("not solved")
        }
        fn evaluate(&self, _: &Problem, starts: &[i64]) -> i64 {
            self.0.iter().map(|&i| self.1 - starts[i]).sum()
        }
    }

    #[test]
    fn groups_are_feature_values_and_agents_each_once() {
        let p = prefsched_testkit::case_study();
        let g = task_groups(&p);
        let n = p.tasks.len();
        assert!(g.iter().all(|g| !g.is_empty() && g.len() < n));
        for (i, a) in g.iter().enumerate() {
            assert!(g[i + 1..].iter().all(|b| b != a), "a set twice");
        }
        // Every agent's tasks are a group (the case study has no feature that equals one).
        for agent in 0..p.agents.len() {
            assert!(g.contains(&p.tasks_of_agent(agent)));
        }
    }

    /// From the greedy plan, moves push a group late: the result is within the bound, keeps
    /// the precedences and agents (the checker), and costs less than the start.
    #[test]
    fn a_late_group_moves_late_within_the_bound() {
        let p = prefsched_testkit::case_study();
        let start = crate::greedy_schedule(&p)
            .starts(&p)
            .expect("greedy starts");
        let bound = makespan(&p, &start) + 20;
        let group: Vec<usize> = (0..p.tasks.len())
            .filter(|&i| p.tasks[i].features.get("low_stock") == Some(&FeatureValue::Bool(true)))
            .collect();
        assert!(!group.is_empty());
        let terms = LateSum(group, bound);
        let before = start_cost(&p, &terms, bound, 1, &start).expect("start within bound");
        let out = polish(&p, &terms, bound, 1, &start, &[]).expect("an improving move");
        let after = start_cost(&p, &terms, bound, 1, &out).expect("result within bound");
        assert!(after < before, "{after} ≥ {before}");
        let schedule = prefsched_model::Schedule::from_starts(&p, &out);
        assert!(prefsched_model::check(&p, &schedule, Some(bound)).is_empty());
        // Deterministic.
        assert_eq!(polish(&p, &terms, bound, 1, &start, &[]), Some(out));
    }

    /// Without preferences the cost is A·t: a plan already at the lower bound has no
    /// improving move; a plan out of the bound is not a start.
    #[test]
    fn nothing_to_gain_or_out_of_bound_gives_none() {
        let p = prefsched_testkit::case_study();
        let start = crate::greedy_schedule(&p)
            .starts(&p)
            .expect("greedy starts");
        let t = makespan(&p, &start);
        assert_eq!(polish(&p, &NoTerms, t - 1, 1, &start, &[]), None);
        if t == prefsched_model::lower_bound(&p).value() {
            assert_eq!(polish(&p, &NoTerms, t, 1, &start, &[]), None);
        }
    }
}
