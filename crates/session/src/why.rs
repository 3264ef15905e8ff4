//! Why a shown plan is what it is: what each preference in force costs it (counterfactual
//! re-solves without each one, [`prefsched_prefs::whatif`]).

use prefsched_cp::{Backend, Status, StopToken};
use prefsched_model::Problem;
use prefsched_plan::Bound;
use prefsched_prefs::whatif::{describe_without, without_each, WithoutOne};

use crate::{Round, SessionError};

/// What dropping each preference in force would give instead of plan `plan` of `round`.
#[derive(Clone, Debug, PartialEq)]
pub struct Why {
    /// The plan explained (index into [`Round::plans`]).
    pub plan: usize,
    /// Its makespan.
    pub makespan: i64,
    /// Each preference's satisfaction on it.
    pub satisfaction: Vec<Option<f64>>,
    /// One re-solve per preference in force, in order.
    pub without: Vec<WithoutOne>,
    /// Each re-solve in words ([`describe_without`]).
    pub lines: Vec<String>,
}

/// Re-solve `round` without each of its preferences in turn (same bound and scales; each
/// re-solve time-boxed by [`prefsched_plan::probe_params`] of the round's seed limit, warm
/// started from the plan).
pub fn why(
    problem: &Problem,
    round: &Round,
    plan: usize,
    backend: &dyn Backend,
    stop: Option<&StopToken>,
) -> Result<Why, SessionError> {
    let starts = round.plans.get(plan).ok_or_else(|| {
        SessionError::BadInput(format!("round {} has no plan {plan}", round.index))
    })?;
    let compiled = round.compiled(problem)?;
    let bound = Bound {
        t_opt: round.t_opt,
        t_opt_status: if round.t_opt_status == "optimal" {
            Status::Optimal
        } else {
            Status::Feasible
        },
        bound: round.bound,
    };
    let params = round.settings.seed_params(stop);
    let without = without_each(problem, backend, &compiled, &bound, &params, Some(starts))?;
    let makespan = prefsched_plan::makespan(problem, starts);
    let satisfaction = compiled.satisfaction(starts);
    let names = round.names();
    let lines = without
        .iter()
        .map(|w| describe_without(w, &names, &satisfaction, makespan))
        .collect();
    Ok(Why {
        plan,
        makespan,
        satisfaction,
        without,
        lines,
    })
}

/// Whether the hard preferences in force can hold together within the bound of `settings`;
/// when they cannot, a minimal conflicting set in words with the smallest α that would allow
/// them ([`prefsched_prefs::conflict`]). `None`: no conflict found (feasible, or undecided in
/// the time box).
pub fn hard_conflict(
    problem: &Problem,
    settings: &crate::Settings,
    in_force: &[crate::InForce],
    backend: &dyn Backend,
) -> Result<Option<String>, SessionError> {
    let prefs: Vec<prefsched_prefs::Preference> =
        in_force.iter().map(|p| p.preference.clone()).collect();
    let echoes: Vec<String> = in_force.iter().map(|p| p.echo.clone()).collect();
    let params = settings.seed_params(None);
    Ok(prefsched_prefs::conflict::hard_conflict(
        problem,
        backend,
        &prefs,
        &echoes,
        settings.alpha,
        &params,
    )?)
}
