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
//!
//! Files: `config` (settings), `outcome` (results and progress events), `collector` (Π_all),
//! `round` (one diversity round and its tie-break stage), `hint` (warm starts).

mod collector;
mod config;
mod hint;
mod outcome;
mod round;

use std::collections::HashSet;

use prefsched_cp::{Backend, LinearExpr};
use prefsched_model::Problem;

pub use config::{DiverseConfig, Limit, RoundStart, TieBreak, MAX_K};
pub use hint::{justify, SplitMix64};
pub use outcome::{DiverseOutcome, Plan, Progress, RoundReport};

use crate::objective::{
    preference_model, probe_params, solve_baseline, verify_objective, Baseline, Bound,
    CompileTerms, ObjectiveTerms,
};
use crate::{PlanError, ScheduleModel};
use collector::Collector;

/// Run Algorithm 1. `terms` are extra penalties (preferences), compiled here once with the
/// run's bound; `progress` hears each solve.
///
/// Without terms the seed solve is the paper's (minimise A·t; t_opt is its makespan). With
/// terms, the bound comes from the optimal makespan without them (stating a preference never
/// loosens the bound; solved first under the seed limit), and π_b minimises W·Σw·λ + A·t within
/// it, W = [`crate::penalty_scale`]; the rounds keep the same scaled penalty next to −B·D.
pub fn diverse<C: CompileTerms + ?Sized>(
    problem: &Problem,
    backend: &dyn Backend,
    config: &DiverseConfig,
    terms: &C,
    progress: &mut dyn FnMut(Progress),
) -> Result<DiverseOutcome<C::Terms>, PlanError> {
    progress(Progress::RoundStarted {
        round: 0,
        of: config.k,
    });
    let seed_params = config.seed_params();
    // (the baseline and bound, compiled terms, W, the seed solve's model and result).
    let (baseline, compiled, scale, sm, raw) = if terms.is_empty() {
        let mut sm = ScheduleModel::new(problem, None);
        sm.use_start_time_strategy();
        sm.model.minimize(LinearExpr::from(sm.makespan) * config.a);
        let raw = backend.solve(&sm.model, &seed_params)?;
        if !raw.status.has_solution() {
            return Err(PlanError::NoPlan { status: raw.status });
        }
        let t = sm.makespan_of(&sm.starts_of(&raw.values));
        let baseline = Baseline {
            bound: Bound::new(config.alpha, t, raw.status),
            starts: sm.starts_of(&raw.values),
        };
        let probe = probe_params(&seed_params);
        let compiled = terms.compile(problem, &baseline.context(backend, &probe))?;
        (baseline, compiled, 1, sm, raw)
    } else {
        let baseline = solve_baseline(problem, backend, config.alpha, &seed_params)?;
        let probe = probe_params(&seed_params);
        let compiled = terms.compile(problem, &baseline.context(backend, &probe))?;
        let bound = baseline.bound;
        let (mut sm, _, scale) = preference_model(problem, &compiled, bound.bound, config.a)?;
        sm.use_start_time_strategy();
        // Warm start: the best of the carried plans (the person's pick first), the terms'
        // own good plans (probes) and the baseline under the seed's objective.
        let warm = compiled.warm_starts();
        let candidates = config.carried.iter().chain(&warm).chain([&baseline.starts]);
        // The paper's method keeps the paper's one solve; ours searches by neighbourhoods
        // where they apply, else its warm start is improved by group moves (crate::polish).
        let paper = config.start == RoundStart::Paper;
        let lns = config.lns.as_ref().filter(|_| !paper);
        let moves = !paper && crate::moves_apply(problem, backend, &seed_params, lns);
        if let Some(h) =
            crate::warm_start(problem, &compiled, bound.bound, config.a, candidates, moves)
        {
            sm.hint_starts(&h);
        }
        let raw = match lns {
            Some(lns) => crate::solve_lns(problem, backend, &sm, &seed_params, lns)?,
            None => backend.solve(&sm.model, &seed_params)?,
        };
        (baseline, compiled, scale, sm, raw)
    };
    let bound = baseline.bound;
    if !raw.status.has_solution() {
        return Err(PlanError::NoPlan { status: raw.status });
    }
    let run = Run {
        problem,
        backend,
        config,
        terms: &compiled,
        scale,
        bound: bound.bound,
    };
    let mut col = Collector {
        problem,
        terms: &compiled,
        bound: None,
        seen: HashSet::new(),
        all: Vec::new(),
        backend: backend.name(),
    };
    let seed_starts = sm.starts_of(&raw.values);
    let seed_makespan = sm.makespan_of(&seed_starts);
    verify_objective(
        backend,
        raw.objective,
        config.a * seed_makespan + run.penalty(&seed_starts),
    )?;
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
    let mut rounds = vec![report];
    col.bound = Some(bound.bound);
    // Pool plans of the seed solve above the bound are not plans of Π_all.
    col.all.retain(|p| p.makespan <= bound.bound);
    // Plans carried from an earlier round (never worse after speaking: the person's pick
    // stays a candidate when it still meets the bound and the hard preferences).
    for c in &config.carried {
        col.offer(c, 0);
    }

    let mut rng = SplitMix64(config.seed ^ 0x9e37_79b9_7f4a_7c15);
    let tails = crate::schedule_model::heads_and_tails(problem).1;
    for round in 1..=config.k {
        if config.stopped() {
            break;
        }
        progress(Progress::RoundStarted {
            round,
            of: config.k,
        });
        let report = run.round(round, &mut best, &mut col, &mut rng, &tails, bound.t_opt)?;
        progress(Progress::RoundDone(&report));
        rounds.push(report);
    }
    Ok(DiverseOutcome {
        t_opt: bound.t_opt,
        t_opt_status: bound.t_opt_status,
        bound: bound.bound,
        best,
        all: col.all,
        rounds,
        stopped: config.stopped(),
        terms: compiled,
        baseline,
    })
}

/// What every round of a run shares.
struct Run<'a> {
    problem: &'a Problem,
    backend: &'a dyn Backend,
    config: &'a DiverseConfig,
    terms: &'a dyn ObjectiveTerms,
    /// W (1 without preferences).
    scale: i64,
    /// ⌊α·t_opt⌋.
    bound: i64,
}

impl Run<'_> {
    /// W·Σ w·λ of start times.
    fn penalty(&self, starts: &[i64]) -> i64 {
        self.scale
            .saturating_mul(self.terms.evaluate(self.problem, starts))
    }
}
