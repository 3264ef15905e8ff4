//! Eqs. 4–7: one fixed-size interval per task, precedences, no overlap per agent, makespan.

use prefsched_cp::{
    Backend, CpError, DecisionStrategy, IntVar, Interval, LinearExpr, Model, SolveParams,
    SolveResult, Status, VarSelection,
};
use prefsched_model::{
    check, lower_bound, topological_order, LowerBound, Problem, Schedule, Violation,
};

/// Why a solve found no plan, in words ([`PlanError::NoPlan`]).
fn no_plan(status: Status) -> String {
    match status {
        // CP-SAT refuses a model whose sums could leave 64 bits: the instance's times (or a
        // preference's) are too large for weighing preferences against the makespan.
        Status::ModelInvalid => "the solver refused the model (model_invalid): its weighted \
             objective could overflow with this instance's times; use smaller time units \
             (e.g. seconds instead of milliseconds)"
            .to_string(),
        s => format!("no plan found: the solver returned {s}"),
    }
}

/// Errors of building or solving a scheduling model.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    /// The backend failed (see [`CpError`]).
    #[error(transparent)]
    Cp(#[from] CpError),
    /// The seed solve found no plan (infeasible, or the limit came first; or the model was
    /// refused as too large for 64-bit sums, said in the person's terms).
    #[error("{}", no_plan(*status))]
    NoPlan {
        /// The solver's status.
        status: Status,
    },
    /// The objective the solver reports differs from the one computed on its schedule.
    #[error("the {backend} backend reports objective {reported}, but its schedule evaluates to {evaluated}")]
    ObjectiveMismatch {
        /// Backend name.
        backend: &'static str,
        /// What the solver said.
        reported: i64,
        /// What the schedule gives.
        evaluated: i64,
    },
    /// A returned schedule breaks a hard preference (a solver or lowering bug).
    #[error("the {backend} backend returned a schedule that breaks hard preferences: {}", .violations.join("; "))]
    HardPreferenceBroken {
        /// Backend name.
        backend: &'static str,
        /// What is broken.
        violations: Vec<String>,
    },
    /// The objective terms (preferences) could not be compiled for the run's bound.
    #[error("{0}")]
    Terms(#[source] Box<dyn std::error::Error + Send + Sync>),
    /// A solver returned a schedule the independent checker rejects (a solver or model bug).
    #[error("the {backend} backend returned an invalid schedule: {}", .violations.iter().map(|v| v.to_string()).collect::<Vec<_>>().join("; "))]
    InvalidSchedule {
        /// Backend name.
        backend: &'static str,
        /// What the checker found.
        violations: Vec<Violation>,
    },
}

/// The CP model of a problem: start variables, the makespan variable and their constraints.
///
/// Later stages (preferences, diversity) add variables, constraints and objective terms to
/// [`ScheduleModel::model`]; the task variables stay where they are.
#[derive(Clone, Debug)]
pub struct ScheduleModel {
    /// The CP model.
    pub model: Model,
    /// Start variable of each task, indexed like `problem.tasks`.
    pub starts: Vec<IntVar>,
    /// The makespan `t = max_i e_i`.
    pub makespan: IntVar,
    /// Largest end time any task may have.
    pub horizon: i64,
    durations: Vec<i64>,
}

impl ScheduleModel {
    /// Build eqs. 4–7 for `problem`. Ends never exceed `horizon` (default: the makespan of a
    /// greedy list schedule, a valid upper bound); `t ≤ makespan_bound` when given.
    ///
    /// Start domains are tightened by precedence heads and tails; `t` is bounded below by
    /// [`lower_bound`]; `t = max e_i` is posted over tasks without successors only (the others
    /// end before a successor does).
    pub fn new(problem: &Problem, makespan_bound: Option<i64>) -> ScheduleModel {
        ScheduleModel::build(problem, makespan_bound, true)
    }

    /// The paper's plain model (what the Python reference builds): start domains [0, H] with
    /// H = Σ durations (or the bound), `t ≥ 0`, `t = max e_i` over every task. For measuring
    /// what the tightening of [`ScheduleModel::new`] buys (docs/makespan-benchmark.md).
    pub fn plain(problem: &Problem, makespan_bound: Option<i64>) -> ScheduleModel {
        ScheduleModel::build(problem, makespan_bound, false)
    }

    fn build(problem: &Problem, makespan_bound: Option<i64>, tightened: bool) -> ScheduleModel {
        let n = problem.tasks.len();
        let durations: Vec<i64> = problem.tasks.iter().map(|t| t.duration).collect();
        let horizon = makespan_bound.unwrap_or_else(|| {
            if tightened {
                greedy_schedule(problem).makespan
            } else {
                durations.iter().sum()
            }
        });
        let (heads, tails) = if tightened {
            heads_and_tails(problem)
        } else {
            (vec![0; n], vec![0; n])
        };
        let mut model = Model::new();
        let starts: Vec<IntVar> = (0..n)
            .map(|i| {
                let hi = (horizon - tails[i]).max(heads[i]);
                model.new_int(heads[i], hi, format!("s_{}", problem.tasks[i].id))
            })
            .collect();
        let lb = if tightened {
            lower_bound(problem).value().min(horizon)
        } else {
            0
        };
        let makespan = model.new_int(lb, horizon, "makespan");
        let mut has_succ = vec![false; n];
        for &(a, b) in &problem.precedences {
            has_succ[a] = true;
            // s_b − s_a ≥ p_a
            model.add_linear(
                LinearExpr::from(starts[b]) - starts[a],
                durations[a],
                i64::MAX,
            );
        }
        let sinks: Vec<usize> = (0..n).filter(|&i| !tightened || !has_succ[i]).collect();
        for &i in &sinks {
            // t − s_i ≥ p_i
            model.add_linear(
                LinearExpr::from(makespan) - starts[i],
                durations[i],
                i64::MAX,
            );
        }
        // t = max_i e_i exactly, so that t is the schedule's makespan in every solution, not
        // only in optimal ones (objectives that reward other terms could otherwise inflate t).
        if !sinks.is_empty() {
            let ends = sinks
                .iter()
                .map(|&i| LinearExpr::from(starts[i]) + durations[i])
                .collect();
            model.add_max(makespan, ends);
        }
        for agent in 0..problem.agents.len() {
            // Milestones (duration 0) do not occupy the agent (the cp model's zero-size
            // intervals overlap nothing either; leaving them out keeps the model small).
            let intervals: Vec<Interval> = problem
                .tasks_of_agent(agent)
                .into_iter()
                .filter(|&i| durations[i] > 0)
                .map(|i| Interval {
                    start: starts[i],
                    size: durations[i],
                })
                .collect();
            if intervals.len() > 1 {
                model.add_no_overlap(intervals);
            }
        }
        ScheduleModel {
            model,
            starts,
            makespan,
            horizon,
            durations,
        }
    }

    /// Search start times first, smallest lower bound first, minimum value: left-justified
    /// schedules come first, which proves makespan optima quickly (Pumpkin especially).
    pub fn use_start_time_strategy(&mut self) {
        self.model.set_strategy(DecisionStrategy {
            vars: self.starts.clone(),
            selection: VarSelection::LowestMin,
        });
    }

    /// Start times of a full assignment, indexed like the problem's tasks.
    pub fn starts_of(&self, values: &[i64]) -> Vec<i64> {
        self.starts.iter().map(|v| values[v.index()]).collect()
    }

    /// Makespan of start times.
    pub fn makespan_of(&self, starts: &[i64]) -> i64 {
        starts
            .iter()
            .zip(&self.durations)
            .map(|(s, d)| s + d)
            .max()
            .unwrap_or(0)
    }

    /// Hint the solver with start times (and their makespan).
    pub fn hint_starts(&mut self, starts: &[i64]) {
        self.model.clear_hints();
        for (v, &s) in self.starts.iter().zip(starts) {
            self.model.add_hint(*v, s);
        }
        let m = self.makespan_of(starts);
        self.model.add_hint(self.makespan, m);
    }

    /// `e_i = s_i + p_i`.
    pub fn end(&self, task: usize) -> LinearExpr {
        LinearExpr::from(self.starts[task]) + self.durations[task]
    }

    /// The schedule of a full assignment of [`ScheduleModel::model`].
    pub fn schedule(&self, problem: &Problem, values: &[i64]) -> Schedule {
        let starts: Vec<i64> = self.starts.iter().map(|v| values[v.index()]).collect();
        Schedule::from_starts(problem, &starts)
    }
}

/// Earliest start of each task (longest path of durations from a source) and its tail
/// (longest path of durations from its start to the end, its own duration included).
pub fn heads_and_tails(problem: &Problem) -> (Vec<i64>, Vec<i64>) {
    let n = problem.tasks.len();
    let order = topological_order(problem);
    let mut succ = vec![Vec::new(); n];
    let mut pred = vec![Vec::new(); n];
    for &(a, b) in &problem.precedences {
        succ[a].push(b);
        pred[b].push(a);
    }
    let d = |i: usize| problem.tasks[i].duration;
    let mut heads = vec![0; n];
    for &i in &order {
        heads[i] = pred[i].iter().map(|&p| heads[p] + d(p)).max().unwrap_or(0);
    }
    let mut tails = vec![0; n];
    for &i in order.iter().rev() {
        tails[i] = d(i) + succ[i].iter().map(|&s| tails[s]).max().unwrap_or(0);
    }
    (heads, tails)
}

/// Makespan of start times indexed like the problem's tasks (0 without tasks).
pub fn makespan(problem: &Problem, starts: &[i64]) -> i64 {
    starts
        .iter()
        .zip(&problem.tasks)
        .map(|(s, t)| s + t.duration)
        .max()
        .unwrap_or(0)
}

/// A feasible schedule by serial list scheduling: repeatedly start, at its earliest feasible
/// time, the ready task with the longest tail (ties: smallest index).
pub fn greedy_schedule(problem: &Problem) -> Schedule {
    let (_, tails) = heads_and_tails(problem);
    let keys: Vec<u64> = tails.iter().map(|&t| t.max(0) as u64).collect();
    Schedule::from_starts(problem, &list_schedule(problem, &keys, false, None))
}

/// Serial list scheduling with priorities `keys` (higher first among ready tasks).
///
/// Forward: each task starts as early as its predecessors and its agent allow. Backward: the
/// same on the reversed precedence graph, read backwards in time, so tasks sit as late as
/// possible; the result is shifted to start at 0, or to end at `right_align` when given.
pub fn list_schedule(
    problem: &Problem,
    keys: &[u64],
    backward: bool,
    right_align: Option<i64>,
) -> Vec<i64> {
    let n = problem.tasks.len();
    let mut preds_left = vec![0usize; n];
    let mut succ = vec![Vec::new(); n];
    for &(a, b) in &problem.precedences {
        let (a, b) = if backward { (b, a) } else { (a, b) };
        preds_left[b] += 1;
        succ[a].push(b);
    }
    let mut ready_at = vec![0i64; n];
    let mut agent_free = vec![0i64; problem.agents.len()];
    let mut starts = vec![0i64; n];
    let mut ready: Vec<usize> = (0..n).filter(|&i| preds_left[i] == 0).collect();
    while !ready.is_empty() {
        let (pos, &i) = ready
            .iter()
            .enumerate()
            .max_by_key(|&(_, &i)| (keys[i], std::cmp::Reverse(i)))
            .expect("non-empty");
        ready.swap_remove(pos);
        let task = &problem.tasks[i];
        // A milestone (duration 0) does not occupy its agent: it neither waits for it nor
        // keeps it busy.
        let s = if task.duration == 0 {
            ready_at[i]
        } else {
            ready_at[i].max(agent_free[task.agent])
        };
        starts[i] = s;
        if task.duration > 0 {
            agent_free[task.agent] = s + task.duration;
        }
        for &j in &succ[i] {
            ready_at[j] = ready_at[j].max(s + task.duration);
            preds_left[j] -= 1;
            if preds_left[j] == 0 {
                ready.push(j);
            }
        }
    }
    if backward {
        let span = makespan(problem, &starts);
        let end = right_align.unwrap_or(span).max(span);
        for (s, t) in starts.iter_mut().zip(&problem.tasks) {
            *s = end - (*s + t.duration);
        }
    }
    starts
}

/// How to solve for the optimal makespan.
#[derive(Clone, Debug, Default)]
pub struct MakespanOptions {
    /// Backend parameters (limits, workers, seed, stop token).
    pub params: SolveParams,
    /// Require `t ≤ bound`.
    pub makespan_bound: Option<i64>,
}

/// The result of a makespan solve; every schedule in it passed the checker.
#[derive(Clone, Debug)]
pub struct MakespanOutcome {
    /// Solver status.
    pub status: Status,
    /// The best schedule found.
    pub schedule: Option<Schedule>,
    /// Other schedules the solver met (see [`SolveParams::pool_size`]).
    pub pool: Vec<Schedule>,
    /// The solver's proven lower bound on the makespan, where it reports one.
    pub best_bound: Option<i64>,
    /// max(critical path, largest agent load), computed without a solver.
    pub lower_bound: LowerBound,
    /// Backend name.
    pub backend: &'static str,
    /// Wall seconds in the solver.
    pub seconds: f64,
    /// The raw solver result.
    pub raw: SolveResult,
}

impl MakespanOutcome {
    /// The schedule document of docs/formats.md (`makespan`, `tasks`) for `schedule` (this
    /// solve's, or one solved from it) with this solve's facts: instance, status, backend (and
    /// `solver`, the one whose result was kept: a portfolio's winner),
    /// lower bound, best bound, seconds and an empty `penalties` object.
    pub fn document(&self, problem: &Problem, schedule: &Schedule) -> serde_json::Value {
        use serde_json::json;
        let mut doc = serde_json::to_value(schedule).unwrap_or(serde_json::Value::Null);
        if let serde_json::Value::Object(map) = &mut doc {
            map.insert("instance".into(), json!(problem.name));
            map.insert("status".into(), json!(self.status.as_str()));
            map.insert("backend".into(), json!(self.backend));
            map.insert("solver".into(), json!(self.raw.solver));
            map.insert("lower_bound".into(), json!(self.lower_bound.value()));
            map.insert("best_bound".into(), json!(self.best_bound));
            map.insert("seconds".into(), json!(self.seconds));
            map.insert("penalties".into(), json!({}));
        }
        doc
    }
}

/// Which makespan model and search a solve uses: ours (tightened domains, greedy horizon,
/// the start-time strategy) or the variants the makespan benchmark measures against it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ModelVariant {
    /// Start domains from precedence heads and tails, the greedy horizon, `t ≥` lower bound.
    pub tightened: bool,
    /// The fixed start-time decision strategy ([`ScheduleModel::use_start_time_strategy`]).
    pub start_strategy: bool,
}

impl ModelVariant {
    /// What [`solve_makespan`] uses.
    pub const OURS: ModelVariant = ModelVariant {
        tightened: true,
        start_strategy: true,
    };
}

/// Minimise the makespan (eq. 8 with A = 1 and no other terms).
pub fn solve_makespan(
    problem: &Problem,
    backend: &dyn Backend,
    options: &MakespanOptions,
) -> Result<MakespanOutcome, PlanError> {
    solve_makespan_variant(problem, backend, options, ModelVariant::OURS)
}

/// [`solve_makespan`] with another model or search ([`ModelVariant`]); every schedule is
/// checked the same way.
pub fn solve_makespan_variant(
    problem: &Problem,
    backend: &dyn Backend,
    options: &MakespanOptions,
    variant: ModelVariant,
) -> Result<MakespanOutcome, PlanError> {
    let mut sm = if variant.tightened {
        ScheduleModel::new(problem, options.makespan_bound)
    } else {
        ScheduleModel::plain(problem, options.makespan_bound)
    };
    if variant.start_strategy {
        sm.use_start_time_strategy();
    }
    sm.model.minimize(sm.makespan);
    let raw = backend.solve(&sm.model, &options.params)?;
    let checked = |values: &[i64]| -> Result<Schedule, PlanError> {
        let s = sm.schedule(problem, values);
        let violations = check(problem, &s, options.makespan_bound);
        if violations.is_empty() {
            Ok(s)
        } else {
            Err(PlanError::InvalidSchedule {
                backend: backend.name(),
                violations,
            })
        }
    };
    let schedule = if raw.status.has_solution() {
        Some(checked(&raw.values)?)
    } else {
        None
    };
    let pool = raw
        .pool
        .iter()
        .map(|v| checked(v))
        .collect::<Result<Vec<_>, _>>()?;
    if let (Some(s), Some(obj)) = (&schedule, raw.objective) {
        if s.makespan != obj {
            return Err(PlanError::ObjectiveMismatch {
                backend: backend.name(),
                reported: obj,
                evaluated: s.makespan,
            });
        }
    }
    Ok(MakespanOutcome {
        status: raw.status,
        schedule,
        pool,
        best_bound: raw.bound,
        lower_bound: lower_bound(problem),
        backend: backend.name(),
        seconds: raw.seconds,
        raw,
    })
}
