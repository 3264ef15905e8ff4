//! Algorithm 1: diverse plan generation.
//!
//! Solve once for the seed plan π_b (A·t; with preferences, the bound comes from the optimal
//! makespan without them and π_b minimises W·Σw·λ + A·t within it); Π_b = {π_b}; add
//! `t ≤ ⌊α·t_b⌋`; then `k` rounds, each minimising `A·t + Σ w·λ − B·Σ_{π∈Π_b} Σ_i |s_i − s_iπ|`
//! under a per-round limit. Each round's best plan joins Π_b; every plan the solver met (its
//! solution pool) joins Π_all. Plans are deduplicated by start times and every one passes the
//! checker with the bound.
//!
//! **Warm start (why every round returns a plan).** With the paper's method as written, a
//! round on a 150-task instance often ends before the solver's first solution (the model has
//! |Π_b|·n abs terms). [`RoundStart::FarHint`] (the default) hints each round with a good
//! feasible plan: the best, under the round's own objective, of the earlier round-best plans
//! and a few hundred randomised list schedules (forward ASAP and backward ALAP, random
//! priorities) that meet the bound. The solver then starts from a plan that already scores well
//! and improves it; the objective and constraints are the paper's. `docs/diverse.md` measures
//! the alternatives ([`RoundStart::Paper`], [`RoundStart::HintLast`]).

use std::collections::HashSet;
use std::time::Duration;

use prefsched_cp::{Backend, IntVar, LinearExpr, SolveParams, Status, StopToken};
use prefsched_model::metrics::{l1, normalised_l1};
use prefsched_model::{check, Problem, Schedule};

use crate::schedule_model::{list_schedule, makespan};
use crate::{PlanError, ScheduleModel};

/// Extra objective terms (the preference penalties Σ w·λ) added to every solve.
pub trait ObjectiveTerms {
    /// Add the terms' variables and constraints to `sm`; return Σ w·λ as an expression.
    fn add_to(&self, problem: &Problem, sm: &mut ScheduleModel) -> Result<LinearExpr, PlanError>;
    /// Σ w·λ computed directly on start times (must equal the lowered expression's value).
    fn evaluate(&self, problem: &Problem, starts: &[i64]) -> i64;
    /// The hard requirements that start times break, in words (none by default).
    fn violations(&self, _problem: &Problem, _starts: &[i64]) -> Vec<String> {
        Vec::new()
    }
}

/// A limit for one solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Limit {
    /// Wall-clock seconds.
    Wall(Duration),
    /// Deterministic time (reproducible: same seed, same plans).
    Deterministic(f64),
}

impl Limit {
    /// A fraction of the limit.
    fn share(self, f: f64) -> Limit {
        match self {
            Limit::Wall(d) => Limit::Wall(d.mul_f64(f)),
            Limit::Deterministic(d) => Limit::Deterministic(d * f),
        }
    }

    /// What is left of `self` after a first solve under `first` that took `seconds`; at least
    /// a tenth of the limit. Deterministic
    /// limits use the planned split, so runs stay reproducible.
    fn remaining(self, first: Limit, seconds: f64) -> Limit {
        match (self, first) {
            (Limit::Wall(d), _) => {
                let left = d.as_secs_f64() - seconds;
                Limit::Wall(Duration::from_secs_f64(left.max(d.as_secs_f64() / 10.0)))
            }
            (Limit::Deterministic(d), Limit::Deterministic(f)) => {
                Limit::Deterministic((d - f).max(d / 10.0))
            }
            (Limit::Deterministic(d), _) => Limit::Deterministic(d / 2.0),
        }
    }

    /// Set this limit on `params`.
    pub fn apply(self, params: &mut SolveParams) {
        match self {
            Limit::Wall(d) => params.time_limit = Some(d),
            Limit::Deterministic(d) => params.deterministic_limit = Some(d),
        }
    }
}

/// How a round's search starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RoundStart {
    /// No hint: the paper's method as written.
    Paper,
    /// Hint with the previous round's best plan.
    HintLast,
    /// Hint with the best of the earlier round-best plans and randomised list schedules under
    /// the round's objective.
    FarHint,
}

impl std::str::FromStr for RoundStart {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "paper" => Ok(RoundStart::Paper),
            "hint-last" => Ok(RoundStart::HintLast),
            "far-hint" => Ok(RoundStart::FarHint),
            _ => Err(format!(
                "unknown round start {s:?}: expected paper, hint-last or far-hint"
            )),
        }
    }
}

/// How a round chooses among plans equally good under its objective.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TieBreak {
    /// Keep the solver's plan.
    None,
    /// Stage 2: keep the round's objective at least as good, maximise the distance to the
    /// nearest plan of Π_b.
    MaxMin,
}

/// Share of a round's limit given to stage 1 when [`TieBreak::MaxMin`] is on.
const STAGE1_SHARE: f64 = 0.5;

/// Parameters of Algorithm 1 (defaults: the paper's).
#[derive(Clone, Debug)]
pub struct DiverseConfig {
    /// Rounds after the seed solve.
    pub k: usize,
    /// Makespan bound factor: `t ≤ ⌊α·t_b⌋`.
    pub alpha: f64,
    /// Weight of the makespan.
    pub a: i64,
    /// Weight of the diversity term.
    pub b: i64,
    /// Limit of each round.
    pub round_limit: Limit,
    /// Limit of the seed solve.
    pub seed_limit: Limit,
    /// Solver workers.
    pub workers: usize,
    /// Random seed (solver and list schedules).
    pub seed: u64,
    /// Most plans kept from one solve's solution pool.
    pub pool_size: usize,
    /// How rounds start.
    pub start: RoundStart,
    /// How rounds break ties of their objective.
    pub tie_break: TieBreak,
    /// Hill-climbing steps of [`RoundStart::FarHint`] per round.
    pub climb_steps: usize,
    /// Stop: ends the current round, keeps everything found.
    pub stop: Option<StopToken>,
    /// With preferences: the optimal makespan without them, when the caller has already
    /// solved it (with the seed limit); the run then does not solve it again.
    pub t_opt: Option<i64>,
}

impl Default for DiverseConfig {
    fn default() -> Self {
        DiverseConfig {
            k: 10,
            alpha: 1.2,
            a: 1,
            b: 1,
            round_limit: Limit::Wall(Duration::from_secs(10)),
            seed_limit: Limit::Wall(Duration::from_secs(60)),
            workers: 1,
            seed: 0,
            pool_size: 1000,
            start: RoundStart::FarHint,
            tie_break: TieBreak::None,
            climb_steps: 0,
            stop: None,
            t_opt: None,
        }
    }
}

/// What one solve (round 0 is the seed solve) produced.
#[derive(Clone, Debug, PartialEq)]
pub struct RoundReport {
    /// 0 for the seed solve, then 1..=k.
    pub round: usize,
    /// Solver status.
    pub status: Status,
    /// Objective of the round's best plan (solver-reported, equal to the evaluated one).
    pub objective: Option<i64>,
    /// Whether the round's best plan is one not seen before (false: the round counts as empty).
    pub best_is_new: bool,
    /// Plans of this round not seen before (best and pool).
    pub plans_new: usize,
    /// Wall seconds of the solve.
    pub seconds: f64,
    /// |Π_all| after the round.
    pub plans_total: usize,
    /// Normalised L1 over Π_b after the round.
    pub best_l1: f64,
    /// Whether a stop request ended this solve early.
    pub stopped: bool,
}

/// A plan: start times indexed like the problem's tasks, and where it was found.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Plan {
    /// Start time of each task.
    pub starts: Vec<i64>,
    /// Makespan.
    pub makespan: i64,
    /// Round that found it (0: seed solve).
    pub round: usize,
}

/// The result of Algorithm 1.
#[derive(Clone, Debug)]
pub struct DiverseOutcome {
    /// Makespan of the seed plan π_b (the optimum when `t_opt_status` is optimal).
    pub t_opt: i64,
    /// Status of the seed solve.
    pub t_opt_status: Status,
    /// `⌊α·t_opt⌋`.
    pub bound: i64,
    /// Π_b: the seed plan, then each round's best new plan.
    pub best: Vec<Plan>,
    /// Π_all: every distinct plan met, in the order found.
    pub all: Vec<Plan>,
    /// One report per solve, the seed solve first.
    pub rounds: Vec<RoundReport>,
    /// Whether a stop request ended the run early.
    pub stopped: bool,
}

impl DiverseOutcome {
    /// A plan as a [`Schedule`].
    pub fn schedule(problem: &Problem, plan: &Plan) -> Schedule {
        Schedule::from_starts(problem, &plan.starts)
    }
}

/// Events reported while Algorithm 1 runs.
#[derive(Clone, Debug)]
pub enum Progress<'a> {
    /// A solve starts (round 0 is the seed solve).
    RoundStarted {
        /// Round number.
        round: usize,
        /// Rounds in all after the seed solve.
        of: usize,
    },
    /// A solve finished.
    RoundDone(&'a RoundReport),
}

/// `⌊α·t⌋`, computed in exact decimal steps so that 1.2·217 = 260 (not 260.4 → 260 by luck).
pub fn makespan_bound(alpha: f64, t: i64) -> i64 {
    // α is given with at most a few decimals; round it to 1e-6 to avoid 1.2 = 1.19999…
    let micro = (alpha * 1e6).round() as i128;
    ((micro * t as i128).div_euclid(1_000_000)) as i64
}

struct Collector<'p> {
    problem: &'p Problem,
    terms: Option<&'p dyn ObjectiveTerms>,
    bound: Option<i64>,
    seen: HashSet<Vec<i64>>,
    all: Vec<Plan>,
    backend: &'static str,
}

impl Collector<'_> {
    /// Check a plan; add it to Π_all if new. Returns whether it was new.
    fn add(&mut self, starts: &[i64], round: usize) -> Result<bool, PlanError> {
        if self.seen.contains(starts) {
            return Ok(false);
        }
        let schedule = Schedule::from_starts(self.problem, starts);
        let violations = check(self.problem, &schedule, self.bound);
        if !violations.is_empty() {
            return Err(PlanError::InvalidSchedule {
                backend: self.backend,
                violations,
            });
        }
        let broken = self
            .terms
            .map(|t| t.violations(self.problem, starts))
            .unwrap_or_default();
        if !broken.is_empty() {
            return Err(PlanError::HardPreferenceBroken {
                backend: self.backend,
                violations: broken,
            });
        }
        self.seen.insert(starts.to_vec());
        self.all.push(Plan {
            starts: starts.to_vec(),
            makespan: schedule.makespan,
            round,
        });
        Ok(true)
    }
}

/// Run Algorithm 1. `terms` are extra penalties (preferences); `progress` hears each solve.
pub fn diverse(
    problem: &Problem,
    backend: &dyn Backend,
    config: &DiverseConfig,
    terms: Option<&dyn ObjectiveTerms>,
    progress: &mut dyn FnMut(Progress),
) -> Result<DiverseOutcome, PlanError> {
    let stopped = || config.stop.as_ref().is_some_and(StopToken::is_stopped);
    let params = |limit: Limit, round: usize| {
        let mut p = SolveParams {
            workers: config.workers,
            seed: config.seed.wrapping_add(round as u64),
            pool_size: config.pool_size,
            stop: config.stop.clone(),
            ..SolveParams::default()
        };
        limit.apply(&mut p);
        p
    };
    let mut col = Collector {
        problem,
        terms,
        bound: None,
        seen: HashSet::new(),
        all: Vec::new(),
        backend: backend.name(),
    };
    let mut rounds = Vec::new();

    // Seed solve. Without preferences: minimise A·t, the paper's π_b. With preferences, the
    // bound comes from the optimal makespan without them (stating a preference never loosens
    // the makespan bound) and π_b minimises W·Σw·λ + A·t within it, W = bound − LB + 1 as in
    // `solve_preferred`; the rounds keep the same scaled penalty next to −B·D.
    progress(Progress::RoundStarted {
        round: 0,
        of: config.k,
    });
    let (t_opt, scale, sm, raw) = match terms {
        None => {
            let mut sm = ScheduleModel::new(problem, None);
            sm.use_start_time_strategy();
            sm.model.minimize(LinearExpr::from(sm.makespan) * config.a);
            let raw = backend.solve(&sm.model, &params(config.seed_limit, 0))?;
            let t = raw
                .status
                .has_solution()
                .then(|| sm.makespan_of(&sm.starts_of(&raw.values)));
            (t, 1, sm, raw)
        }
        Some(t) => {
            let t_opt = match config.t_opt {
                Some(known) => Some(known),
                None => crate::solve_makespan(
                    problem,
                    backend,
                    &crate::MakespanOptions {
                        params: params(config.seed_limit, 0),
                        makespan_bound: None,
                    },
                )?
                .schedule
                .map(|s| s.makespan),
            };
            let bound = t_opt.map_or(0, |t| makespan_bound(config.alpha, t));
            let (mut sm, _, scale) =
                crate::preferred::preference_model(problem, t, bound, config.a)?;
            sm.use_start_time_strategy();
            let raw = backend.solve(&sm.model, &params(config.seed_limit, 0))?;
            (t_opt, scale, sm, raw)
        }
    };
    let penalty = |starts: &[i64]| scale * terms.map_or(0, |t| t.evaluate(problem, starts));
    let Some(t_opt) = t_opt.filter(|_| raw.status.has_solution()) else {
        return Err(PlanError::NoPlan { status: raw.status });
    };
    let seed_starts = sm.starts_of(&raw.values);
    let seed_makespan = sm.makespan_of(&seed_starts);
    verify_objective(
        backend,
        raw.objective,
        config.a * seed_makespan + penalty(&seed_starts),
    )?;
    let bound = makespan_bound(config.alpha, t_opt);
    let mut plans_new = usize::from(col.add(&seed_starts, 0)?);
    for v in &raw.pool {
        plans_new += usize::from(col.add(&sm.starts_of(v), 0)?);
    }
    let mut best = vec![col.all[0].clone()];
    let report = RoundReport {
        round: 0,
        status: raw.status,
        objective: raw.objective,
        best_is_new: true,
        plans_new,
        seconds: raw.seconds,
        plans_total: col.all.len(),
        best_l1: 0.0,
        stopped: raw.stopped,
    };
    progress(Progress::RoundDone(&report));
    rounds.push(report);
    col.bound = Some(bound);
    // Pool plans of the seed solve above the bound are not plans of Π_all.
    col.all.retain(|p| p.makespan <= bound);

    let mut rng = SplitMix64(config.seed ^ 0x9e37_79b9_7f4a_7c15);
    let tails = crate::schedule_model::heads_and_tails(problem).1;
    for round in 1..=config.k {
        if stopped() {
            break;
        }
        progress(Progress::RoundStarted {
            round,
            of: config.k,
        });
        let mut sm = ScheduleModel::new(problem, Some(bound));
        let pen = match terms {
            Some(t) => t.add_to(problem, &mut sm)?,
            None => LinearExpr::default(),
        };
        let mut distance = LinearExpr::default();
        let mut to_plans: Vec<LinearExpr> = Vec::with_capacity(best.len());
        for plan in &best {
            let mut to_plan = LinearExpr::default();
            for (i, &s0) in plan.starts.iter().enumerate() {
                let v = sm.starts[i];
                let info = &sm.model.vars()[v.index()];
                let reach = (s0 - info.lb).max(info.ub - s0).max(0);
                let d: IntVar = sm.model.new_int(0, reach, format!("d_{i}_{}", plan.round));
                sm.model.add_abs(d, LinearExpr::from(v) - s0);
                to_plan.add_term(1, d);
            }
            // A round's plan differs from every plan already in Π_b: the objective alone can
            // prefer an earlier plan (it is far from the others), which would make the round
            // empty.
            sm.model.add_linear(to_plan.clone(), 1, i64::MAX);
            distance = distance + to_plan.clone();
            to_plans.push(to_plan);
        }
        let objective =
            LinearExpr::from(sm.makespan) * config.a + pen * scale - distance * config.b;
        sm.model.minimize(objective.clone());
        let score = |starts: &[i64], makespan: i64| -> i64 {
            let d: i64 = best.iter().map(|p| l1(starts, &p.starts)).sum();
            config.a * makespan + penalty(starts) - config.b * d
        };
        match config.start {
            RoundStart::Paper => {}
            RoundStart::HintLast => {
                let last = best.last().expect("seed plan");
                sm.hint_starts(&last.starts);
            }
            RoundStart::FarHint => {
                let hint = far_hint(
                    &FarHint {
                        problem,
                        best: &best,
                        seen: &col.seen,
                        bound,
                        tails: &tails,
                        climb_steps: config.climb_steps,
                    },
                    &mut rng,
                    &score,
                );
                if let Some(starts) = hint {
                    sm.hint_starts(&starts);
                }
            }
        }
        let staged = config.tie_break == TieBreak::MaxMin;
        let stage1 = if staged {
            config.round_limit.share(STAGE1_SHARE)
        } else {
            config.round_limit
        };
        let raw = backend.solve(&sm.model, &params(stage1, round))?;
        let mut report = RoundReport {
            round,
            status: raw.status,
            objective: raw.objective,
            best_is_new: false,
            plans_new: 0,
            seconds: raw.seconds,
            plans_total: 0,
            best_l1: 0.0,
            stopped: raw.stopped,
        };
        if raw.status.has_solution() {
            let starts = sm.starts_of(&raw.values);
            verify_objective(
                backend,
                raw.objective,
                score(&starts, sm.makespan_of(&starts)),
            )?;
            // Candidates for the round's plan, most preferred first: stage 2's best, its pool
            // (all as good as stage 1's best under the round's objective), stage 1's best,
            // its pool. The first that is new is the round's plan.
            let mut candidates: Vec<(Vec<i64>, bool)> = Vec::new();
            let mut stage1_pool = Vec::new();
            for v in raw.pool.iter().rev() {
                let s = sm.starts_of(v);
                let fresh = col.add(&s, round)?;
                stage1_pool.push((s, fresh));
            }
            let s1_new = col.add(&starts, round)?;
            let mut stage1_plans = vec![(starts, s1_new)];
            stage1_plans.append(&mut stage1_pool);
            if staged && !raw.stopped && !stopped() {
                // Stage 2: among plans at least as good under the round's objective, the one
                // farthest from its nearest plan of Π_b (ties of the sum objective are common:
                // |s − a| + |s − b| is flat between a and b).
                let v1 = raw.objective.unwrap_or(i64::MAX);
                sm.model.add_linear(objective.clone(), i64::MIN, v1);
                let reach = to_plans
                    .iter()
                    .map(|e| sm.model.expr_bounds(e).1)
                    .min()
                    .unwrap_or(0)
                    .max(0);
                // Exactly the minimum (not only a lower bound), so that a time-limited solve
                // reports the true distance of its plan.
                let nearest = sm.model.new_int(0, reach, "nearest_plan_distance");
                sm.model.add_min(nearest, to_plans.clone());
                sm.model.minimize(-LinearExpr::from(nearest));
                sm.model.hint_all(&raw.values);
                let rest = config.round_limit.remaining(stage1, raw.seconds);
                let raw2 = backend.solve(&sm.model, &params(rest, round + config.k + 1))?;
                report.seconds += raw2.seconds;
                report.stopped |= raw2.stopped;
                if raw2.status.has_solution() {
                    let s2 = sm.starts_of(&raw2.values);
                    let paper = prefsched_cp::eval(&objective, &raw2.values);
                    verify_objective(backend, Some(paper), score(&s2, sm.makespan_of(&s2)))?;
                    let min_d = best.iter().map(|p| l1(&s2, &p.starts)).min().unwrap_or(0);
                    verify_objective(backend, raw2.objective, -min_d)?;
                    report.objective = Some(paper);
                    let mut pool2 = Vec::new();
                    for v in raw2.pool.iter().rev() {
                        let s = sm.starts_of(v);
                        let fresh = col.add(&s, round)?;
                        pool2.push((s, fresh));
                    }
                    let s2_new = col.add(&s2, round)?;
                    candidates.push((s2, s2_new));
                    candidates.append(&mut pool2);
                }
            }
            candidates.append(&mut stage1_plans);
            report.plans_new += candidates.iter().filter(|c| c.1).count();
            // The model forbids the plans of Π_b, so the round's plan always joins it; when
            // no candidate is new (an earlier pool held them all) the round counts as empty.
            let (starts, fresh) = candidates
                .iter()
                .find(|c| c.1)
                .unwrap_or(&candidates[0])
                .clone();
            report.best_is_new = fresh;
            let makespan = sm.makespan_of(&starts);
            best.push(Plan {
                starts,
                makespan,
                round,
            });
        }
        report.plans_total = col.all.len();
        report.best_l1 = normalised_l1(
            &best.iter().map(|p| p.starts.clone()).collect::<Vec<_>>(),
            t_opt,
        )
        .mean;
        progress(Progress::RoundDone(&report));
        rounds.push(report);
    }
    Ok(DiverseOutcome {
        t_opt,
        t_opt_status: rounds[0].status,
        bound,
        best,
        all: col.all,
        rounds,
        stopped: stopped(),
    })
}

/// What [`far_hint`] needs to know of the run.
struct FarHint<'a> {
    problem: &'a Problem,
    best: &'a [Plan],
    seen: &'a HashSet<Vec<i64>>,
    bound: i64,
    tails: &'a [i64],
    climb_steps: usize,
}

/// How a priority vector becomes a schedule.
#[derive(Clone, Copy)]
enum Decode {
    Forward,
    BackwardLeft,
    BackwardRight,
}

/// A new feasible plan that scores well under the round's objective `score` (lower is better):
/// the best of the earlier round-best plans justified right and left, and randomised list
/// schedules, then improved by hill climbing on list-scheduling priorities. Deterministic for
/// the generator's state.
fn far_hint(
    ctx: &FarHint,
    rng: &mut SplitMix64,
    score: &dyn Fn(&[i64], i64) -> i64,
) -> Option<Vec<i64>> {
    let p = ctx.problem;
    let n = p.tasks.len();
    let eval = |starts: &[i64]| -> Option<i64> {
        let m = makespan(p, starts);
        (m <= ctx.bound && !ctx.seen.contains(starts)).then(|| score(starts, m))
    };
    let decode = |keys: &[u64], mode: Decode| match mode {
        Decode::Forward => list_schedule(p, keys, false, None),
        Decode::BackwardLeft => list_schedule(p, keys, true, None),
        Decode::BackwardRight => list_schedule(p, keys, true, Some(ctx.bound)),
    };
    let mut best: Option<(i64, Vec<i64>)> = None;
    let offer = |starts: Vec<i64>, best: &mut Option<(i64, Vec<i64>)>| {
        if let Some(sc) = eval(&starts) {
            if best.as_ref().is_none_or(|(b, _)| sc < *b) {
                *best = Some((sc, starts));
            }
        }
    };
    // Earlier round-best plans shifted right to the bound and back left, keeping each agent's
    // order: always feasible, usually new.
    for plan in ctx.best {
        let right = justify(p, &plan.starts, ctx.bound, true);
        offer(justify(p, &right, ctx.bound, false), &mut best);
        offer(right, &mut best);
    }
    // Random priorities: the task's tail (critical-path rule, so schedules stay near the bound
    // on dense instances) times a random factor whose spread cycles from small to large.
    let mut keyed: Option<(i64, Vec<u64>, Decode)> = None;
    for k in 0..LIST_SCHEDULES {
        let spread = NOISE[(k / 3) % NOISE.len()];
        let keys: Vec<u64> = ctx
            .tails
            .iter()
            .map(|&t| {
                let u = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
                ((t as f64 + 1.0) * (1.0 + spread * u) * 1e6) as u64
            })
            .collect();
        let mode = [Decode::Forward, Decode::BackwardLeft, Decode::BackwardRight][k % 3];
        let starts = decode(&keys, mode);
        if let Some(sc) = eval(&starts) {
            if keyed.as_ref().is_none_or(|(b, _, _)| sc < *b) {
                keyed = Some((sc, keys, mode));
            }
        }
        offer(starts, &mut best);
    }
    // Hill climbing on the best priorities: swap two tasks' priorities or redraw one; keep
    // changes that do not make the score worse.
    if let Some((mut cur, mut keys, mode)) = keyed {
        for _ in 0..ctx.climb_steps {
            let i = (rng.next_u64() % n as u64) as usize;
            let j = (rng.next_u64() % n as u64) as usize;
            let old = (keys[i], keys[j]);
            if rng.next_u64().is_multiple_of(2) {
                keys.swap(i, j);
            } else {
                keys[i] = rng.next_u64() >> 8;
            }
            match eval(&decode(&keys, mode)) {
                Some(sc) if sc <= cur => cur = sc,
                _ => (keys[i], keys[j]) = old,
            }
        }
        let starts = decode(&keys, mode);
        let right = justify(p, &starts, ctx.bound, true);
        offer(justify(p, &right, ctx.bound, false), &mut best);
        offer(right, &mut best);
        offer(starts, &mut best);
    }
    best.map(|(_, s)| s)
}

/// Randomised list schedules tried per round by [`RoundStart::FarHint`].
const LIST_SCHEDULES: usize = 256;
/// Spreads of the random factor on list-scheduling priorities.
const NOISE: [f64; 6] = [0.05, 0.2, 0.5, 1.0, 3.0, 30.0];

fn verify_objective(
    backend: &dyn Backend,
    reported: Option<i64>,
    evaluated: i64,
) -> Result<(), PlanError> {
    match reported {
        Some(r) if r != evaluated => Err(PlanError::ObjectiveMismatch {
            backend: backend.name(),
            reported: r,
            evaluated,
        }),
        _ => Ok(()),
    }
}

/// The same agent orders and precedences as `starts`, every task as early as possible
/// (`right = false`) or as late as possible with all ends ≤ `bound` (`right = true`).
pub fn justify(problem: &Problem, starts: &[i64], bound: i64, right: bool) -> Vec<i64> {
    let n = problem.tasks.len();
    let mut edges: Vec<(usize, usize)> = problem.precedences.clone();
    for agent in 0..problem.agents.len() {
        let mut mine = problem.tasks_of_agent(agent);
        mine.sort_by_key(|&i| (starts[i], i));
        edges.extend(mine.windows(2).map(|w| (w[0], w[1])));
    }
    let mut succ = vec![Vec::new(); n];
    let mut pred = vec![Vec::new(); n];
    let mut indeg = vec![0usize; n];
    for &(a, b) in &edges {
        succ[a].push(b);
        pred[b].push(a);
        indeg[b] += 1;
    }
    let mut order = Vec::with_capacity(n);
    let mut stack: Vec<usize> = (0..n).filter(|&i| indeg[i] == 0).collect();
    while let Some(i) = stack.pop() {
        order.push(i);
        for &j in &succ[i] {
            indeg[j] -= 1;
            if indeg[j] == 0 {
                stack.push(j);
            }
        }
    }
    if order.len() < n {
        return starts.to_vec(); // not a valid schedule; leave it as it is
    }
    let d = |i: usize| problem.tasks[i].duration;
    let mut out = vec![0i64; n];
    if right {
        for &i in order.iter().rev() {
            let end = succ[i]
                .iter()
                .map(|&j| out[j])
                .min()
                .unwrap_or(bound)
                .min(bound);
            out[i] = end - d(i);
        }
    } else {
        for &i in &order {
            out[i] = pred[i].iter().map(|&p| out[p] + d(p)).max().unwrap_or(0);
        }
    }
    out
}

/// A tiny, stable pseudo-random generator (SplitMix64): same seed, same numbers, on every
/// platform and crate version.
#[derive(Clone, Debug)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    /// The next number.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bound_is_exact() {
        assert_eq!(makespan_bound(1.2, 217), 260);
        assert_eq!(makespan_bound(1.2, 596), 715);
        assert_eq!(makespan_bound(1.0, 17), 17);
        assert_eq!(makespan_bound(1.5, 3), 4);
    }

    #[test]
    fn splitmix_is_stable() {
        let mut r = SplitMix64(0);
        assert_eq!(r.next_u64(), 0xe220_a839_7b1d_cdaf);
    }
}
