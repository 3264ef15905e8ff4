//! Large-neighbourhood search around the backend: a short solve of the whole model, then
//! repeated short solves of a neighbourhood of the best plan — some tasks free, the others
//! keeping their order on their agent — each warm-started from the best, until the budget
//! is spent.
//!
//! Why: the preference objectives (a group's first start, last end, spread; one group's
//! position before another) are sums of min/max terms whose linear relaxation is weak, so a
//! one-worker search of the whole model stalls early (docs/people-benchmark.md: person 3 of
//! t50-low-s1, hidden cost 1.954 after 1 deterministic s and 1.521 after 5). Fixing the order
//! of most tasks leaves a small model the backend solves or nearly solves in a fraction of
//! the budget, and moving from neighbourhood to neighbourhood reaches far better plans in the
//! same deterministic time (docs/search.md). The multi-worker CP-SAT has its own LNS
//! workers; with one worker and a deterministic limit it has none, which is the case of every
//! solve of a session round.
//!
//! Deterministic: the neighbourhoods come from a [`SplitMix64`] seeded with the solve's
//! seed, each sub-solve has a deterministic limit, and the budget is counted in the
//! deterministic time the backend reports. Every sub-model is the original plus
//! precedences, so a solution of one is a solution of the original model.

use prefsched_cp::{Backend, CpError, LinearExpr, SolveParams, SolveResult, Status};
use prefsched_model::Problem;

use crate::{ScheduleModel, SplitMix64};

/// How the budget is split.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LnsConfig {
    /// Share of the budget for the first solve of the whole model.
    pub first_share: f64,
    /// Deterministic limit of each neighbourhood solve, as a share of the budget (kept
    /// within [`STEP_RANGE`]).
    pub step_share: f64,
    /// Share of the tasks freed at first (adapted: up after a neighbourhood solved to
    /// optimality, down after one that ran out of time).
    pub free_share: f64,
    /// After this many neighbourhoods in a row without a better plan, the rest of the budget
    /// goes to the whole model, hinted with the best (it may prove it optimal).
    pub stall: usize,
}

impl Default for LnsConfig {
    fn default() -> Self {
        LnsConfig {
            first_share: 0.2,
            step_share: 0.04,
            free_share: 0.3,
            stall: 8,
        }
    }
}

/// Budgets below this many deterministic seconds go to one plain solve.
pub const LNS_MIN_BUDGET: f64 = 0.1;

/// The least and the most deterministic seconds of one neighbourhood solve: below, the
/// backend's set-up per solve (not counted in its deterministic time) dominates; above, too
/// few neighbourhoods fit in a session's budgets. Measured with `prefsched-bench search`
/// (docs/search.md).
pub const STEP_RANGE: (f64, f64) = (0.005, 0.02);

/// Problems of more tasks than this get one plain solve: measured, LNS finds better plans
/// than a plain solve of the same budget on the 44- and 50-task instances and worse ones on
/// 100 tasks, at three times the wall time (docs/search.md).
pub const LNS_MAX_TASKS: usize = 64;

/// The budget [`solve_lns`] searches by neighbourhoods with, or `None` where it makes one
/// plain solve: no deterministic limit, a backend without one, more than one worker, a budget
/// below [`LNS_MIN_BUDGET`] or more than [`LNS_MAX_TASKS`] tasks (the one owner of that rule).
pub fn lns_budget(problem: &Problem, backend: &dyn Backend, params: &SolveParams) -> Option<f64> {
    params.deterministic_limit.filter(|&b| {
        backend.capabilities().deterministic_limit
            && params.workers <= 1
            && b >= LNS_MIN_BUDGET
            && problem.tasks.len() <= LNS_MAX_TASKS
    })
}

/// Solve `sm` (its objective set, its hints a warm start) within `params.deterministic_limit`
/// by LNS; with no deterministic limit, a backend without one, more than one worker, a
/// budget below [`LNS_MIN_BUDGET`] or more than [`LNS_MAX_TASKS`] tasks, one plain solve;
/// when the first solve finds no plan, the rest of the budget on the whole model. The
/// result's status is `Optimal` only when a solve of the whole model proved it; its
/// `deterministic_time` is the sum of the solves'; its pool holds the solutions the solves
/// met (each sub-solve's pool and every best replaced), the last [`SolveParams::pool_size`].
pub fn solve_lns(
    problem: &Problem,
    backend: &dyn Backend,
    sm: &ScheduleModel,
    params: &SolveParams,
    config: &LnsConfig,
) -> Result<SolveResult, CpError> {
    let budget = match lns_budget(problem, backend, params) {
        Some(b) if sm.model.objective().is_some() => b,
        _ => return backend.solve(&sm.model, params),
    };
    let first = SolveParams {
        deterministic_limit: Some(budget * config.first_share),
        ..params.clone()
    };
    let mut best = backend.solve(&sm.model, &first)?;
    let mut spent = best
        .deterministic_time
        .unwrap_or(budget * config.first_share);
    let mut seconds = best.seconds;
    if best.status == Status::Optimal || best.status == Status::Infeasible || best.stopped {
        return Ok(best);
    }
    if !best.status.has_solution() {
        // No plan yet (a large model, a short share): the rest of the budget on the whole
        // model, as a plain solve would have spent it.
        let rest = SolveParams {
            deterministic_limit: Some((budget - spent).max(0.0)),
            ..params.clone()
        };
        let mut out = backend.solve(&sm.model, &rest)?;
        out.seconds += seconds;
        out.deterministic_time = out.deterministic_time.map(|d| d + spent);
        return Ok(out);
    }
    let objective = sm.model.objective().cloned().unwrap_or_default();
    let mut value = prefsched_cp::eval(&objective, &best.values);
    let mut pool = std::mem::take(&mut best.pool);
    let mut rng = SplitMix64(params.seed ^ 0x6c6e_735f_7365_6564);
    let n = problem.tasks.len();
    let mut share = config.free_share;
    let mut iteration = 0u64;
    let mut stalled = 0usize;
    let step = (budget * config.step_share).clamp(STEP_RANGE.0, STEP_RANGE.1);
    while budget - spent > step * 0.5 && stalled < config.stall {
        if params.stop.as_ref().is_some_and(|s| s.is_stopped()) {
            best.stopped = true;
            break;
        }
        iteration += 1;
        let starts = sm.starts_of(&best.values);
        let free = neighbourhood(problem, &starts, share, &mut rng);
        let mut sub = sm.clone();
        keep_order(problem, &mut sub, &starts, &free);
        sub.model.hint_all(&best.values);
        let sub_params = SolveParams {
            deterministic_limit: Some(step.min(budget - spent)),
            seed: params.seed.wrapping_add(iteration),
            ..params.clone()
        };
        let out = backend.solve(&sub.model, &sub_params)?;
        spent += out.deterministic_time.unwrap_or(step).max(step * 0.1);
        seconds += out.seconds;
        let mut improved = false;
        if out.status.has_solution() {
            let v = prefsched_cp::eval(&objective, &out.values);
            if params.pool_size > 0 {
                pool.extend(out.pool);
            }
            if v < value {
                improved = true;
                value = v;
                let old = std::mem::replace(&mut best.values, out.values);
                if params.pool_size > 0 {
                    pool.push(old);
                }
                // What the backend reported, for the callers' check against the plan.
                best.objective = out.objective;
            } else if params.pool_size > 0 {
                pool.push(out.values);
            }
        }
        stalled = if improved { 0 } else { stalled + 1 };
        // A neighbourhood solved to the end: the next one may be larger; one that ran out of
        // time: smaller.
        share = if out.status == Status::Optimal {
            (share * 1.2).min(0.9)
        } else {
            (share / 1.2).max(2.0 / n.max(2) as f64)
        };
        if out.stopped {
            best.stopped = true;
            break;
        }
    }
    best.status = Status::Feasible;
    if stalled >= config.stall && budget - spent > step * 0.5 && !best.stopped {
        // The neighbourhoods stopped paying: the rest on the whole model, hinted with the
        // best, which may also prove it optimal (and then ends early).
        let mut whole = sm.clone();
        whole.model.hint_all(&best.values);
        let rest = SolveParams {
            deterministic_limit: Some(budget - spent),
            seed: params.seed.wrapping_add(iteration + 1),
            ..params.clone()
        };
        let out = backend.solve(&whole.model, &rest)?;
        spent += out.deterministic_time.unwrap_or(budget - spent);
        seconds += out.seconds;
        best.stopped |= out.stopped;
        if out.status.has_solution() && prefsched_cp::eval(&objective, &out.values) <= value {
            if params.pool_size > 0 {
                pool.extend(out.pool);
                pool.push(std::mem::take(&mut best.values));
            }
            best.values = out.values;
            best.objective = out.objective;
            best.bound = out.bound;
            if out.status == Status::Optimal {
                best.status = Status::Optimal;
            }
        }
    }
    best.deterministic_time = Some(spent);
    best.seconds = seconds;
    let keep = pool.len().saturating_sub(params.pool_size);
    best.pool = pool.split_off(keep);
    Ok(best)
}

/// The tasks a neighbourhood frees: about `share` of them, drawn one of three ways — at
/// random; a window of consecutive start times; or the tasks of one feature value (what a
/// group preference moves together) topped up at random.
fn neighbourhood(problem: &Problem, starts: &[i64], share: f64, rng: &mut SplitMix64) -> Vec<bool> {
    let n = problem.tasks.len();
    let k = ((n as f64 * share).round() as usize).clamp(1, n);
    let mut free = vec![false; n];
    let mut count = 0;
    match rng.next_u64() % 3 {
        0 => {
            // A window of start times: the k tasks starting nearest to a random task's start.
            let pivot = starts[(rng.next_u64() % n as u64) as usize];
            let mut order: Vec<usize> = (0..n).collect();
            order.sort_by_key(|&i| ((starts[i] - pivot).abs(), i));
            for &i in order.iter().take(k) {
                free[i] = true;
            }
            count = k;
        }
        1 => {
            // One feature value's tasks.
            let mut groups: Vec<Vec<usize>> = Vec::new();
            let mut names: Vec<(String, String)> = Vec::new();
            for (i, t) in problem.tasks.iter().enumerate() {
                for (f, v) in &t.features {
                    let key = (f.clone(), v.to_string());
                    match names.iter().position(|x| *x == key) {
                        Some(g) => groups[g].push(i),
                        None => {
                            names.push(key);
                            groups.push(vec![i]);
                        }
                    }
                }
            }
            groups.retain(|g| g.len() < n);
            if !groups.is_empty() {
                let g = &groups[(rng.next_u64() % groups.len() as u64) as usize];
                for &i in g.iter().take(k) {
                    free[i] = true;
                    count += 1;
                }
            }
        }
        _ => {}
    }
    while count < k {
        let i = (rng.next_u64() % n as u64) as usize;
        if !free[i] {
            free[i] = true;
            count += 1;
        }
    }
    free
}

/// On each agent, the tasks not freed keep the order they have in `starts`.
fn keep_order(problem: &Problem, sm: &mut ScheduleModel, starts: &[i64], free: &[bool]) {
    for agent in 0..problem.agents.len() {
        let mut fixed: Vec<usize> = problem
            .tasks_of_agent(agent)
            .into_iter()
            .filter(|&i| !free[i] && problem.tasks[i].duration > 0)
            .collect();
        fixed.sort_by_key(|&i| (starts[i], i));
        for w in fixed.windows(2) {
            let (a, b) = (w[0], w[1]);
            sm.model.add_linear(
                LinearExpr::from(sm.starts[b]) - sm.starts[a],
                problem.tasks[a].duration,
                i64::MAX,
            );
        }
    }
}
