//! Solving with preferences: within `t ≤ ⌊α·t_opt⌋`, minimise `W·Σ w·λ + A·t`.
//!
//! The bound is decided by the caller's [`Bound`] (see [`crate::objective`]: one owner); the
//! preferences are compiled here with it, and `W` ([`crate::penalty_scale`]) derives from it.

use prefsched_cp::{Backend, SolveParams, Status};
use prefsched_model::{check, Schedule};

use crate::lns::{solve_lns, LnsConfig};
use crate::objective::{
    preference_model, probe_params, verify_objective, Baseline, Bound, CompileTerms, ObjectiveTerms,
};
use crate::polish::{moves_apply, warm_start};
use crate::{solve_makespan, MakespanOptions, MakespanOutcome, PlanError};

/// How to solve with preferences.
#[derive(Clone, Debug)]
pub struct PreferredOptions {
    /// Backend parameters of the preference solve.
    pub params: SolveParams,
    /// Weight A of the makespan.
    pub a: i64,
    /// Start times to hint the solve with (a warm start, e.g. the plan the person picked).
    pub hint: Option<Vec<i64>>,
    /// Search by large neighbourhoods ([`solve_lns`]) where it applies (one worker, a
    /// deterministic limit of at least [`crate::LNS_MIN_BUDGET`]); `None`: one plain solve.
    pub lns: Option<LnsConfig>,
    /// Improve the warm start by group moves ([`crate::polish`]) where one plain solve follows
    /// ([`crate::moves_apply`]).
    pub polish: bool,
}

impl Default for PreferredOptions {
    fn default() -> Self {
        PreferredOptions {
            params: SolveParams::default(),
            a: 1,
            hint: None,
            lns: Some(LnsConfig::default()),
            polish: true,
        }
    }
}

/// The result of a preference solve; the schedule passed the checker with the bound.
#[derive(Clone, Debug)]
pub struct PreferredOutcome<T> {
    /// Status of the preference solve.
    pub status: Status,
    /// The schedule found.
    pub schedule: Option<Schedule>,
    /// Start times of the schedule, indexed like the problem's tasks.
    pub starts: Option<Vec<i64>>,
    /// The bound the plan keeps (and the preferences were compiled with).
    pub bound: Bound,
    /// The penalty scale W.
    pub scale: i64,
    /// Σ w·λ of the schedule, as the solver's model computes it (equal to the evaluation).
    pub penalty: Option<i64>,
    /// The preferences compiled with the bound (to evaluate each one on the schedule).
    pub terms: T,
    /// Wall seconds of the solve.
    pub seconds: f64,
    /// The backend whose result this is ("cpsat", "pumpkin"; for a portfolio, the one whose
    /// result it kept).
    pub solver: &'static str,
    /// The plan the solve was warm-started with (within the bound and the hard preferences,
    /// checked): what a caller may keep when the backend found no plan in its limit.
    pub warm_start: Option<Vec<i64>>,
}

/// Compile `terms` with the baseline's bound (probes under [`probe_params`] of the options'),
/// then minimise `W·Σ w·λ + A·t` within it.
pub fn solve_preferred<C: CompileTerms + ?Sized>(
    problem: &prefsched_model::Problem,
    backend: &dyn Backend,
    terms: &C,
    baseline: &Baseline,
    options: &PreferredOptions,
) -> Result<PreferredOutcome<C::Terms>, PlanError> {
    let probe = probe_params(&options.params);
    let compiled = terms.compile(problem, &baseline.context(backend, &probe))?;
    let bound = &baseline.bound;
    let (mut sm, penalty, scale) = preference_model(problem, &compiled, bound.bound, options.a)?;
    // Warm start: the best of the given hint, the terms' own good plans and the baseline.
    let warm = compiled.warm_starts();
    let candidates = options.hint.iter().chain(&warm).chain([&baseline.starts]);
    // … improved by group moves where one plain solve follows (crate::polish).
    let moves =
        options.polish && moves_apply(problem, backend, &options.params, options.lns.as_ref());
    let (b, a) = (bound.bound, options.a);
    let warm_start = warm_start(problem, &compiled, b, a, candidates, moves);
    if let Some(h) = &warm_start {
        let violations = check(problem, &Schedule::from_starts(problem, h), Some(b));
        if !violations.is_empty() {
            return Err(PlanError::InvalidSchedule {
                backend: "warm-start (group moves)",
                violations,
            });
        }
        sm.hint_starts(h);
    }
    let raw = match &options.lns {
        Some(lns) => solve_lns(problem, backend, &sm, &options.params, lns)?,
        None => backend.solve(&sm.model, &options.params)?,
    };
    let mut out = PreferredOutcome {
        status: raw.status,
        schedule: None,
        starts: None,
        bound: *bound,
        scale,
        penalty: None,
        terms: compiled,
        seconds: raw.seconds,
        solver: raw.solver,
        warm_start,
    };
    if raw.status.has_solution() {
        let starts = sm.starts_of(&raw.values);
        let schedule = Schedule::from_starts(problem, &starts);
        let violations = check(problem, &schedule, Some(bound.bound));
        if !violations.is_empty() {
            return Err(PlanError::InvalidSchedule {
                backend: backend.name(),
                violations,
            });
        }
        let broken = out.terms.violations(problem, &starts);
        if !broken.is_empty() {
            return Err(PlanError::HardPreferenceBroken {
                backend: backend.name(),
                violations: broken,
            });
        }
        let reported = prefsched_cp::eval(&penalty, &raw.values);
        let evaluated = out.terms.evaluate(problem, &starts);
        verify_objective(backend, Some(reported), evaluated)?;
        verify_objective(
            backend,
            raw.objective,
            crate::weighted_cost(scale, evaluated, options.a, schedule.makespan),
        )?;
        out.penalty = Some(reported);
        out.schedule = Some(schedule);
        out.starts = Some(starts);
    }
    Ok(out)
}

/// The makespan solve and, with terms, the preference solve after it.
pub type SolvedThenPreferred<T> = (MakespanOutcome, Option<PreferredOutcome<T>>);

/// The makespan solve, then — with terms, when it found a plan — the preference solve within
/// ⌊α·t_opt⌋ of that makespan, warm-started from the makespan plan (the run's baseline): what
/// `prefsched solve --prefer` and Python's `Problem.solve(prefer=…)` run.
pub fn solve_then_preferred<C: CompileTerms + ?Sized>(
    problem: &prefsched_model::Problem,
    backend: &dyn Backend,
    terms: &C,
    alpha: f64,
    params: &SolveParams,
) -> Result<SolvedThenPreferred<C::Terms>, PlanError> {
    let out = solve_makespan(
        problem,
        backend,
        &MakespanOptions {
            params: params.clone(),
            makespan_bound: None,
        },
    )?;
    if terms.is_empty() {
        return Ok((out, None));
    }
    let Some(baseline) = Baseline::of(&out, problem, alpha) else {
        return Ok((out, None));
    };
    let options = PreferredOptions {
        params: params.clone(),
        hint: Some(baseline.starts.clone()),
        ..Default::default()
    };
    let preferred = solve_preferred(problem, backend, terms, &baseline, &options)?;
    Ok((out, Some(preferred)))
}
