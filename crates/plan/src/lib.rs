//! The scheduling model of the paper (docs/method.md, eqs. 3–8) built on [`prefsched_cp`].
//!
//! ```no_run
//! use prefsched_plan::{solve_makespan, MakespanOptions};
//! use prefsched_cp::{backend_for, BackendChoice};
//! let problem = prefsched_model::load_problem("case-study.json".as_ref()).unwrap();
//! let (backend, _) = backend_for(BackendChoice::Pumpkin).unwrap();
//! let out = solve_makespan(&problem, backend.as_ref(), &MakespanOptions::default()).unwrap();
//! println!("{} {:?}", out.status, out.schedule.map(|s| s.makespan));
//! ```
#![deny(missing_docs)]
#![forbid(unsafe_code)]

mod diverse;
mod lns;
mod objective;
mod parallel;
mod polish;
mod preferred;
mod schedule_model;

pub use lns::{lns_budget, solve_lns, LnsConfig, LNS_MAX_TASKS, LNS_MIN_BUDGET, STEP_RANGE};
pub use objective::{
    best_start, check_alpha, check_makespan_weights, check_seconds, makespan_bound,
    makespan_weight_ok, penalty_scale, probe_params, ranked_starts, solve_baseline, solve_bound,
    start_cost, weighted_cost, Baseline, Bound, CompileContext, CompileTerms, NoTerms,
    ObjectiveTerms, MAX_ALPHA, MAX_LIMIT_SECONDS, MAX_MAKESPAN_WEIGHT, PROBE_DETERMINISTIC,
    PROBE_WALL_SECONDS,
};
pub use parallel::{parallel_map, parallel_map_reporting};
pub use polish::{moves_apply, polish, task_groups, warm_start, DONORS, PASSES, STARTS};
pub use preferred::{
    solve_preferred, solve_then_preferred, PreferredOptions, PreferredOutcome, SolvedThenPreferred,
};

pub use diverse::{
    diverse, justify, DiverseConfig, DiverseOutcome, Limit, Plan, Progress, RoundReport,
    RoundStart, SplitMix64, TieBreak, MAX_K,
};

pub use schedule_model::{
    greedy_schedule, heads_and_tails, list_schedule, makespan, solve_makespan,
    solve_makespan_variant, MakespanOptions, MakespanOutcome, ModelVariant, PlanError,
    ScheduleModel,
};
