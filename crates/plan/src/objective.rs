//! What a solve minimises besides the makespan, and the one decision of how far plans may
//! stretch.
//!
//! **The makespan bound has one owner.** Every plan of a run keeps `t ≤ ⌊α·t_opt⌋`, where
//! `t_opt` is the optimal makespan *without* preferences (stating a preference never loosens
//! the bound). [`Bound`] is that pair, built only by [`Bound::new`] (from a known `t_opt`) or
//! [`solve_bound`] (which solves for it); [`crate::diverse`] and [`crate::solve_preferred`]
//! decide it once per run and hand it to the preferences through [`CompileTerms::compile`].
//!
//! **One rule for "as late as possible".** A preference's horizon H (the `H − s_i` of `late`,
//! a script's `horizon()`) is the run's bound: the latest end any plan of the run may have.
//! So a plan has the same penalties whichever command produced it (`solve`, `diverse`, a
//! session round), and penalties stay non-negative. The penalty scale W ([`penalty_scale`])
//! derives from the same bound.
//!
//! **The baseline.** A run's preference-free plan (the optimal-makespan plan its bound came
//! from) is its [`Baseline`]: "0 % satisfied" of every preference is its value there. The
//! preferences see it when they compile ([`CompileContext`]), so that they can weigh
//! themselves by their achievable range (the prefs crate's scale-free weighting).

use prefsched_cp::{Backend, LinearExpr, SolveParams, Status};
use prefsched_model::{lower_bound, Problem};

use crate::{solve_makespan, MakespanOptions, MakespanOutcome, PlanError, ScheduleModel};

/// Extra objective terms (the preference penalties Σ w·λ) added to every solve, compiled for
/// one bound.
pub trait ObjectiveTerms {
    /// Add the terms' variables and constraints to `sm`; return Σ w·λ as an expression.
    fn add_to(&self, problem: &Problem, sm: &mut ScheduleModel) -> Result<LinearExpr, PlanError>;
    /// Σ w·λ computed directly on start times (must equal the lowered expression's value).
    fn evaluate(&self, problem: &Problem, starts: &[i64]) -> i64;
    /// The hard requirements that start times break, in words (none by default).
    fn violations(&self, _problem: &Problem, _starts: &[i64]) -> Vec<String> {
        Vec::new()
    }
    /// Objective units per unit of the old raw scale: a diversity round multiplies A·t and
    /// B·D by it so that the penalties weigh, against the distance, what a raw penalty of the
    /// widest-ranging preference would (1: the terms are raw Σ w·λ).
    fn resolution(&self) -> i64 {
        1
    }
    /// Plans known to be good for parts of the terms (e.g. each preference's probe plan):
    /// candidates for a solve's warm start.
    fn warm_starts(&self) -> Vec<Vec<i64>> {
        Vec::new()
    }
}

/// The best of `candidates` (each of the problem's length, within `bound`) under
/// `W·Σ w·λ + A·t` of `terms`: the warm start of a preference solve.
pub fn best_start<'a>(
    problem: &Problem,
    terms: &dyn ObjectiveTerms,
    bound: i64,
    a: i64,
    candidates: impl IntoIterator<Item = &'a Vec<i64>>,
) -> Option<&'a Vec<i64>> {
    ranked_starts(problem, terms, bound, a, candidates)
        .into_iter()
        .next()
}

/// `candidates` within `bound` and the hard preferences, best first under [`start_cost`]
/// (ties in the given order): [`best_start`]'s ranking, and the donors' order of
/// [`crate::warm_start`].
pub fn ranked_starts<'a>(
    problem: &Problem,
    terms: &dyn ObjectiveTerms,
    bound: i64,
    a: i64,
    candidates: impl IntoIterator<Item = &'a Vec<i64>>,
) -> Vec<&'a Vec<i64>> {
    let mut ranked: Vec<(i64, &Vec<i64>)> = candidates
        .into_iter()
        .filter_map(|c| start_cost(problem, terms, bound, a, c).map(|k| (k, c)))
        .collect();
    // Stable: equal costs keep the candidates' order.
    ranked.sort_by_key(|&(k, _)| k);
    ranked.into_iter().map(|(_, c)| c).collect()
}

/// `W·Σ w·λ + A·t` of start times under `terms` (`W` = [`penalty_scale`] of the bound), or
/// `None` when the plan breaks the bound or a hard preference: how a preference solve ranks
/// its candidate warm starts.
pub fn start_cost(
    problem: &Problem,
    terms: &dyn ObjectiveTerms,
    bound: i64,
    a: i64,
    starts: &[i64],
) -> Option<i64> {
    if starts.len() != problem.tasks.len() {
        return None;
    }
    let t = crate::makespan(problem, starts);
    if t > bound || !terms.violations(problem, starts).is_empty() {
        return None;
    }
    Some(weighted_cost(
        penalty_scale(problem, bound),
        terms.evaluate(problem, starts),
        a,
        t,
    ))
}

/// A plan's cost in the objective of a preference solve, `W·Σ w·λ + A·t`, saturating (a
/// penalty of a plan read from a file may already be at the 64-bit limit): the one formula of
/// every view that ranks plans by cost.
pub fn weighted_cost(scale: i64, penalty: i64, a: i64, makespan: i64) -> i64 {
    scale
        .saturating_mul(penalty)
        .saturating_add(a.saturating_mul(makespan))
}

/// What terms may use when they compile: the run's bound, its preference-free plan, and a
/// backend with (time-boxed) parameters for probe solves.
#[derive(Clone, Copy)]
pub struct CompileContext<'a> {
    /// `⌊α·t_opt⌋`: every plan's makespan is at most this; H of "as late as possible".
    pub bound: i64,
    /// Start times of the run's preference-free plan (within the bound).
    pub baseline: &'a [i64],
    /// The run's backend.
    pub backend: &'a dyn Backend,
    /// Parameters for probe solves ([`probe_params`] of the run's).
    pub probe: &'a SolveParams,
}

impl std::fmt::Debug for CompileContext<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CompileContext")
            .field("bound", &self.bound)
            .field("backend", &self.backend.name())
            .finish_non_exhaustive()
    }
}

/// Longest wall time of one probe solve.
pub const PROBE_WALL_SECONDS: f64 = 2.0;
/// Largest deterministic time of one probe solve.
pub const PROBE_DETERMINISTIC: f64 = 1.0;

/// The parameters of a probe solve derived from a run's: the same workers, seed and stop
/// token, the limit capped at [`PROBE_WALL_SECONDS`] (wall) or [`PROBE_DETERMINISTIC`]
/// (deterministic; a deterministic run keeps deterministic probes), no solution pool.
pub fn probe_params(params: &SolveParams) -> SolveParams {
    let mut p = params.clone();
    p.pool_size = 0;
    match (p.deterministic_limit, p.time_limit) {
        (Some(d), _) => p.deterministic_limit = Some(d.min(PROBE_DETERMINISTIC)),
        (None, t) => {
            let cap = std::time::Duration::from_secs_f64(PROBE_WALL_SECONDS);
            p.time_limit = Some(t.map_or(cap, |t| t.min(cap)));
        }
    }
    p
}

/// Objective terms before the bound is known: a run decides its [`Bound`], then compiles them
/// once with it.
pub trait CompileTerms {
    /// The terms compiled for one bound.
    type Terms: ObjectiveTerms;
    /// No terms at all: a run then is the paper's (its seed solve minimises A·t alone).
    fn is_empty(&self) -> bool;
    /// The terms for plans with makespan ≤ `ctx.bound`; the bound is also the horizon H of
    /// "as late as possible" (the module's one rule).
    fn compile(
        &self,
        problem: &Problem,
        ctx: &CompileContext<'_>,
    ) -> Result<Self::Terms, PlanError>;
}

/// No extra terms: the paper's objective.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct NoTerms;

impl ObjectiveTerms for NoTerms {
    fn add_to(&self, _: &Problem, _: &mut ScheduleModel) -> Result<LinearExpr, PlanError> {
        Ok(LinearExpr::default())
    }
    fn evaluate(&self, _: &Problem, _: &[i64]) -> i64 {
        0
    }
}

impl CompileTerms for NoTerms {
    type Terms = NoTerms;
    fn is_empty(&self) -> bool {
        true
    }
    fn compile(&self, _: &Problem, _: &CompileContext<'_>) -> Result<NoTerms, PlanError> {
        Ok(NoTerms)
    }
}

/// How far a run's plans may stretch: `t_opt` and `⌊α·t_opt⌋`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Bound {
    /// The makespan the bound is relative to (optimal when `t_opt_status` is).
    pub t_opt: i64,
    /// Status of the solve that found `t_opt`.
    pub t_opt_status: Status,
    /// `⌊α·t_opt⌋`: the largest makespan allowed, and H of "as late as possible".
    pub bound: i64,
}

impl Bound {
    /// The bound for a known `t_opt` (exact decimal arithmetic: [`makespan_bound`]).
    pub fn new(alpha: f64, t_opt: i64, t_opt_status: Status) -> Bound {
        Bound {
            t_opt,
            t_opt_status,
            bound: makespan_bound(alpha, t_opt),
        }
    }

    /// The bound of a makespan solve's best schedule, if it found one.
    pub fn of(outcome: &MakespanOutcome, alpha: f64) -> Option<Bound> {
        let t = outcome.schedule.as_ref()?.makespan;
        Some(Bound::new(alpha, t, outcome.status))
    }

    /// The penalty scale W of this bound ([`penalty_scale`]).
    pub fn scale(&self, problem: &Problem) -> i64 {
        penalty_scale(problem, self.bound)
    }
}

/// A run's bound and its preference-free plan (the plan the bound came from, or one found
/// within a given bound).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Baseline {
    /// The bound.
    pub bound: Bound,
    /// Start times of the preference-free plan (makespan ≤ `bound.bound`).
    pub starts: Vec<i64>,
}

impl Baseline {
    /// The baseline of a makespan solve's best schedule, if it found one.
    pub fn of(outcome: &MakespanOutcome, problem: &Problem, alpha: f64) -> Option<Baseline> {
        let schedule = outcome.schedule.as_ref()?;
        Some(Baseline {
            bound: Bound::of(outcome, alpha)?,
            starts: schedule.starts(problem)?,
        })
    }

    /// A preference-free plan within a bound given by the person (`--bound`): the makespan
    /// solve under `bound`; `t_opt` is then the makespan found.
    pub fn within(
        problem: &Problem,
        backend: &dyn Backend,
        bound: i64,
        params: &SolveParams,
    ) -> Result<Baseline, PlanError> {
        let out = preference_free(problem, backend, params, Some(bound))?;
        let schedule = out
            .schedule
            .as_ref()
            .ok_or(PlanError::NoPlan { status: out.status })?;
        Ok(Baseline {
            bound: Bound {
                t_opt: schedule.makespan,
                t_opt_status: out.status,
                bound,
            },
            starts: schedule
                .starts(problem)
                .ok_or(PlanError::NoPlan { status: out.status })?,
        })
    }

    /// The context to compile terms with for this baseline.
    pub fn context<'a>(
        &'a self,
        backend: &'a dyn Backend,
        probe: &'a SolveParams,
    ) -> CompileContext<'a> {
        CompileContext {
            bound: self.bound.bound,
            baseline: &self.starts,
            backend,
            probe,
        }
    }
}

/// The makespan solve without preferences (within `bound`, if given).
fn preference_free(
    problem: &Problem,
    backend: &dyn Backend,
    params: &SolveParams,
    bound: Option<i64>,
) -> Result<MakespanOutcome, PlanError> {
    solve_makespan(
        problem,
        backend,
        &MakespanOptions {
            params: params.clone(),
            makespan_bound: bound,
        },
    )
}

/// Solve for the optimal makespan without preferences under `params` and derive the bound
/// and the baseline plan; no schedule found is [`PlanError::NoPlan`].
pub fn solve_baseline(
    problem: &Problem,
    backend: &dyn Backend,
    alpha: f64,
    params: &SolveParams,
) -> Result<Baseline, PlanError> {
    let out = preference_free(problem, backend, params, None)?;
    Baseline::of(&out, problem, alpha).ok_or(PlanError::NoPlan { status: out.status })
}

/// [`solve_baseline`]'s bound alone.
pub fn solve_bound(
    problem: &Problem,
    backend: &dyn Backend,
    alpha: f64,
    params: &SolveParams,
) -> Result<Bound, PlanError> {
    solve_baseline(problem, backend, alpha, params).map(|b| b.bound)
}

/// The longest time limit a run accepts, in seconds (a day): what a `Duration` always holds
/// and what no interactive run needs more of. The one rule for the CLI's flags, the sessions'
/// limits and Python's arguments.
pub const MAX_LIMIT_SECONDS: f64 = 86_400.0;

/// Whether `seconds` is a time limit a run accepts (positive, finite, at most
/// [`MAX_LIMIT_SECONDS`]); the error says what is wrong, for the caller to prefix with the flag
/// or argument that gave it.
pub fn check_seconds(seconds: f64) -> Result<std::time::Duration, String> {
    if seconds.is_finite() && seconds > 0.0 && seconds <= MAX_LIMIT_SECONDS {
        Ok(std::time::Duration::from_secs_f64(seconds))
    } else {
        Err(format!(
            "{seconds} is not a positive number of seconds of at most a day ({MAX_LIMIT_SECONDS})"
        ))
    }
}

/// The largest bound factor a run accepts: a plan 100 times the optimal makespan is no
/// longer "near the best", and ⌊α·t_opt⌋ stays far inside 64 bits.
pub const MAX_ALPHA: f64 = 100.0;

/// Whether α is a bound factor a run accepts (a number in [1, [`MAX_ALPHA`]]); the error says
/// what is wrong, for the caller to prefix with the flag or argument that gave it. The one
/// rule for the CLI, the sessions and Python.
pub fn check_alpha(alpha: f64) -> Result<(), String> {
    if alpha.is_finite() && (1.0..=MAX_ALPHA).contains(&alpha) {
        Ok(())
    } else {
        // (1e308 written out is 309 digits.)
        let got = if alpha.abs() < 1e6 {
            alpha.to_string()
        } else {
            format!("{alpha:e}")
        };
        Err(format!("must be in [1, {MAX_ALPHA}], got {got}"))
    }
}

/// The largest weight A of the makespan (and B of the diversity term) in a round's objective:
/// with the penalty scale and the weights at most a million each, the weighted objective stays
/// far inside 64 bits.
pub const MAX_MAKESPAN_WEIGHT: i64 = 1_000_000;

/// Whether A alone is one a run may use (`select` weighs no diversity term B).
pub fn makespan_weight_ok(a: i64) -> bool {
    (1..=MAX_MAKESPAN_WEIGHT).contains(&a)
}

/// Whether A and B are ones a run may use: A in [1, [`MAX_MAKESPAN_WEIGHT`]] (with 0 the
/// makespan solve of a round without preferences proves nothing), B in [0, the same]. The
/// one owner of the rule: the CLI's commands and the sessions check it.
pub fn check_makespan_weights(a: i64, b: i64) -> Result<(), String> {
    if makespan_weight_ok(a) && (0..=MAX_MAKESPAN_WEIGHT).contains(&b) {
        return Ok(());
    }
    Err(format!(
        "A must be in [1, {MAX_MAKESPAN_WEIGHT}] and B in [0, {MAX_MAKESPAN_WEIGHT}], got {a} and {b}"
    ))
}

/// `⌊α·t⌋`, computed in exact decimal steps so that 1.2·217 = 260 (not 260.4 → 260 by luck),
/// and at most [`prefsched_model::MAX_TIME`], the latest end a checked plan may have (an
/// instance's durations sum to no more, so `t` itself is within it).
pub fn makespan_bound(alpha: f64, t: i64) -> i64 {
    // α is given with at most a few decimals; round it to 1e-6 to avoid 1.2 = 1.19999…
    let micro = (alpha * 1e6).round() as i128;
    let bound = (micro * t as i128).div_euclid(1_000_000);
    bound.min(i128::from(prefsched_model::MAX_TIME).max(i128::from(t))) as i64
}

/// W: one unit of weighted penalty outweighs any difference of makespans inside `bound`
/// (`W = bound − lower_bound + 1`), so the makespan only breaks ties between plans of equal
/// penalty and the person's weights keep their meaning relative to each other.
pub fn penalty_scale(problem: &Problem, bound: i64) -> i64 {
    (bound - lower_bound(problem).value()).max(0) + 1
}

/// The model of a preference solve: `t ≤ bound`, minimise `W·Σ w·λ + A·t`. Returns the model,
/// Σ w·λ as an expression of it, and W.
pub(crate) fn preference_model(
    problem: &Problem,
    terms: &dyn ObjectiveTerms,
    bound: i64,
    a: i64,
) -> Result<(ScheduleModel, LinearExpr, i64), PlanError> {
    let scale = penalty_scale(problem, bound);
    let mut sm = ScheduleModel::new(problem, Some(bound));
    let penalty = terms.add_to(problem, &mut sm)?;
    sm.model
        .minimize(penalty.clone() * scale + LinearExpr::from(sm.makespan) * a);
    Ok((sm, penalty, scale))
}

/// A solver-reported objective must equal the one computed on its schedule.
pub(crate) fn verify_objective(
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bound_is_exact() {
        assert_eq!(makespan_bound(1.2, 217), 260);
        assert_eq!(makespan_bound(1.2, 596), 715);
        assert_eq!(makespan_bound(1.0, 17), 17);
        assert_eq!(makespan_bound(1.5, 3), 4);
        assert_eq!(Bound::new(1.2, 217, Status::Optimal).bound, 260);
    }
}
