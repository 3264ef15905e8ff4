//! The prefsched domain model: agents, tasks, features, the HTN and its decomposition into
//! precedences, instance validation, schedules and the independent schedule checker.
//!
//! Instances are read with [`load_problem`] / [`parse_problem`] (format: `docs/formats.md`),
//! which report every problem found as a [`Diagnostic`]. Schedules are checked with [`check`].
#![deny(missing_docs)]
#![forbid(unsafe_code)]

mod check;
pub mod graph;
mod htn;
pub mod io;
pub mod metrics;
mod problem;
mod schedule;
mod vocabulary;
pub mod words;

pub use check::{check, Violation, MAX_TIME};
pub use graph::{earliest_finishes, lower_bound, topological_order, LowerBound};
pub use htn::htn_precedences;
pub use io::{
    feature_to_json, load_plans, load_problem, parse_jobshop, parse_plans, parse_problem,
    parse_schedule, problem_to_json, Diagnostic, JobShop, JobShopFormat, LoadError, PlanSet,
    MAX_DURATION, MAX_TASKS,
};
pub use problem::{Agent, AgentKind, FeatureValue, HtnNode, Problem, Task};
pub use schedule::{Schedule, ScheduledTask};
pub use vocabulary::{Vocabulary, VocabularyEntry, VocabularyTarget};
