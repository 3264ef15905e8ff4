//! Helpers shared by the prefs integration tests.
#![allow(dead_code, reason = "each test binary uses a part of the helpers")]

use std::time::Duration;

use prefsched_cp::{Backend, LinearExpr, SolveParams};
use prefsched_model::{check, Problem, Schedule};
use prefsched_plan::{ObjectiveTerms, ScheduleModel};
use prefsched_prefs::Preferences;

pub(crate) use prefsched_testkit::case_study;

/// Solve `p` within makespan 260 minimising 10·λ + t, λ the penalties of `compiled`, on
/// `backend` for at most `limit`; the schedule must exist and pass the checker. Returns its
/// start times and the λ the solver reports for it.
pub(crate) fn solve_checked(
    p: &Problem,
    compiled: &Preferences,
    backend: &dyn Backend,
    limit: Duration,
) -> (Vec<i64>, i64) {
    let mut sm = ScheduleModel::new(p, Some(260));
    let lambda = compiled.add_to(p, &mut sm).unwrap();
    sm.model
        .minimize(lambda.clone() * 10 + LinearExpr::from(sm.makespan));
    let params = SolveParams {
        time_limit: Some(limit),
        ..SolveParams::default()
    };
    let r = backend.solve(&sm.model, &params).unwrap();
    assert!(r.status.has_solution(), "{}", backend.name());
    let starts = sm.starts_of(&r.values);
    assert!(check(p, &Schedule::from_starts(p, &starts), Some(260)).is_empty());
    (starts, prefsched_cp::eval(&lambda, &r.values))
}
