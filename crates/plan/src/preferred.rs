//! Solving with preferences: within `t ≤ ⌊α·t_opt⌋`, minimise `W·Σ w·λ + A·t`.
//!
//! **Scaling.** `W = bound − lower_bound + 1` is larger than any difference of makespans inside
//! the bound, so one unit of weighted penalty always matters more than the whole makespan range:
//! the makespan only breaks ties between plans of equal penalty. The person's weights `w` keep
//! their meaning relative to each other.

use prefsched_cp::{Backend, LinearExpr, SolveParams, Status};
use prefsched_model::{check, lower_bound, Problem, Schedule};

use crate::diverse::{makespan_bound, ObjectiveTerms};
use crate::{solve_makespan, MakespanOptions, PlanError, ScheduleModel};

/// How to solve with preferences.
#[derive(Clone, Debug)]
pub struct PreferredOptions {
    /// Backend parameters of the preference solve.
    pub params: SolveParams,
    /// Parameters of the makespan solve that fixes `t_opt` (when not given).
    pub makespan_params: SolveParams,
    /// Bound factor α.
    pub alpha: f64,
    /// Weight A of the makespan.
    pub a: i64,
    /// A known optimal makespan (skips the makespan solve).
    pub t_opt: Option<i64>,
}

impl Default for PreferredOptions {
    fn default() -> Self {
        PreferredOptions {
            params: SolveParams::default(),
            makespan_params: SolveParams::default(),
            alpha: 1.2,
            a: 1,
            t_opt: None,
        }
    }
}

/// The result of a preference solve; the schedule passed the checker with the bound.
#[derive(Clone, Debug)]
pub struct PreferredOutcome {
    /// Status of the preference solve.
    pub status: Status,
    /// The schedule found.
    pub schedule: Option<Schedule>,
    /// Start times of the schedule, indexed like the problem's tasks.
    pub starts: Option<Vec<i64>>,
    /// The makespan the bound is relative to.
    pub t_opt: i64,
    /// `⌊α·t_opt⌋`.
    pub bound: i64,
    /// The penalty scale W.
    pub scale: i64,
    /// Σ w·λ of the schedule, as the solver's model computes it (equal to the evaluation).
    pub penalty: Option<i64>,
    /// Wall seconds of both solves.
    pub seconds: f64,
}

/// W: one unit of weighted penalty outweighs any difference of makespans inside `bound`.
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

/// Solve for `t_opt` (unless given), then minimise `W·Σ w·λ + A·t` within the bound.
pub fn solve_preferred(
    problem: &Problem,
    backend: &dyn Backend,
    terms: &dyn ObjectiveTerms,
    options: &PreferredOptions,
) -> Result<PreferredOutcome, PlanError> {
    let mut seconds = 0.0;
    let t_opt = match options.t_opt {
        Some(t) => t,
        None => {
            let out = solve_makespan(
                problem,
                backend,
                &MakespanOptions {
                    params: options.makespan_params.clone(),
                    makespan_bound: None,
                },
            )?;
            seconds += out.seconds;
            out.schedule
                .map(|s| s.makespan)
                .ok_or(PlanError::NoPlan { status: out.status })?
        }
    };
    let bound = makespan_bound(options.alpha, t_opt);
    let (sm, penalty, scale) = preference_model(problem, terms, bound, options.a)?;
    let raw = backend.solve(&sm.model, &options.params)?;
    seconds += raw.seconds;
    let mut out = PreferredOutcome {
        status: raw.status,
        schedule: None,
        starts: None,
        t_opt,
        bound,
        scale,
        penalty: None,
        seconds,
    };
    if raw.status.has_solution() {
        let starts = sm.starts_of(&raw.values);
        let schedule = Schedule::from_starts(problem, &starts);
        let violations = check(problem, &schedule, Some(bound));
        if !violations.is_empty() {
            return Err(PlanError::InvalidSchedule {
                backend: backend.name(),
                violations,
            });
        }
        let broken = terms.violations(problem, &starts);
        if !broken.is_empty() {
            return Err(PlanError::HardPreferenceBroken {
                backend: backend.name(),
                violations: broken,
            });
        }
        let reported = prefsched_cp::eval(&penalty, &raw.values);
        let evaluated = terms.evaluate(problem, &starts);
        if reported != evaluated {
            return Err(PlanError::ObjectiveMismatch {
                backend: backend.name(),
                reported,
                evaluated,
            });
        }
        out.penalty = Some(reported);
        out.schedule = Some(schedule);
        out.starts = Some(starts);
    }
    Ok(out)
}
