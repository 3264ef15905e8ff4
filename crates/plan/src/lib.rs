//! The scheduling model of the paper (DESIGN.md §1, eqs. 3–8) built on [`prefsched_cp`].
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

mod diverse;
mod preferred;
mod schedule_model;

pub use preferred::{penalty_scale, solve_preferred, PreferredOptions, PreferredOutcome};

pub use diverse::{
    diverse, justify, makespan_bound, DiverseConfig, DiverseOutcome, Limit, ObjectiveTerms, Plan,
    Progress, RoundReport, RoundStart, SplitMix64, TieBreak,
};

pub use schedule_model::{
    greedy_schedule, heads_and_tails, list_schedule, makespan, solve_makespan, MakespanOptions,
    MakespanOutcome, PlanError, ScheduleModel,
};
