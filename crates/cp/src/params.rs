//! What a solve is asked for and what it returns: limits, stop token, status, result.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

use crate::{BoolVar, IntVar};

/// A flag that stops a running solve from another thread (cheap to clone).
#[derive(Clone, Debug, Default)]
pub struct StopToken(Arc<AtomicBool>);

impl StopToken {
    /// A fresh, unset token.
    pub fn new() -> StopToken {
        StopToken::default()
    }
    /// Ask every solve watching this token to stop and return its best solution so far.
    pub fn stop(&self) {
        self.0.store(true, Ordering::SeqCst);
    }
    /// Whether [`StopToken::stop`] was called.
    pub fn is_stopped(&self) -> bool {
        self.0.load(Ordering::SeqCst)
    }
}

/// Search parameters common to all backends.
#[derive(Clone, Debug)]
pub struct SolveParams {
    /// Wall-clock limit.
    pub time_limit: Option<Duration>,
    /// Deterministic limit (CP-SAT's deterministic time; Pumpkin: see [`pumpkin`](crate::pumpkin)).
    pub deterministic_limit: Option<f64>,
    /// Parallel workers (1: single-threaded, reproducible).
    pub workers: usize,
    /// Random seed.
    pub seed: u64,
    /// Keep up to this many distinct solutions met during search in [`SolveResult::pool`].
    pub pool_size: usize,
    /// Stop from another thread.
    pub stop: Option<StopToken>,
    /// Let the backend print its search log on stderr.
    pub log: bool,
}

impl Default for SolveParams {
    fn default() -> Self {
        SolveParams {
            time_limit: None,
            deterministic_limit: None,
            workers: 1,
            seed: 0,
            pool_size: 0,
            stop: None,
            log: false,
        }
    }
}

/// The outcome of a solve.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// A solution proven optimal (or, without objective, a solution).
    Optimal,
    /// A solution, not proven optimal.
    Feasible,
    /// Proven to have no solution.
    Infeasible,
    /// No solution found and no proof: the limit was reached first.
    Unknown,
    /// The backend rejected the model.
    ModelInvalid,
}

impl Status {
    /// Whether a solution comes with the result.
    pub fn has_solution(self) -> bool {
        matches!(self, Status::Optimal | Status::Feasible)
    }
    /// Lower-case name, as written in outputs.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Optimal => "optimal",
            Status::Feasible => "feasible",
            Status::Infeasible => "infeasible",
            Status::Unknown => "unknown",
            Status::ModelInvalid => "model_invalid",
        }
    }
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Workers for "every core": the machine's available parallelism (1 when unknown). The
/// default of a single optimisation (`prefsched solve`, Python's `Problem.solve`).
pub fn all_cores() -> usize {
    std::thread::available_parallelism().map_or(1, usize::from)
}

/// What a solve returned.
#[derive(Clone, Debug)]
pub struct SolveResult {
    /// Outcome.
    pub status: Status,
    /// Objective value of [`SolveResult::values`], when there is a solution and an objective.
    pub objective: Option<i64>,
    /// Best proven lower bound on the objective, where the backend reports one.
    pub bound: Option<i64>,
    /// Value of every variable (empty without a solution).
    pub values: Vec<i64>,
    /// Other solutions met during search, each a full assignment, best last, without the
    /// returned one; at most [`SolveParams::pool_size`].
    pub pool: Vec<Vec<i64>>,
    /// Wall seconds spent in the backend.
    pub seconds: f64,
    /// Deterministic time spent, where the backend measures it.
    pub deterministic_time: Option<f64>,
    /// Whether the solve ended because a [`StopToken`] was set.
    pub stopped: bool,
    /// For an infeasible model with assumptions: positions (into
    /// [`crate::Model::assumptions`]) of a subset of them that is infeasible on its own, where
    /// the backend finds one (`None`: not reported).
    pub core: Option<Vec<usize>>,
    /// The backend that produced it ("cpsat", "pumpkin"; for a portfolio, the one whose
    /// result it kept).
    pub solver: &'static str,
}

impl SolveResult {
    /// Value of an integer variable in the solution (panics without a solution).
    pub fn value(&self, v: IntVar) -> i64 {
        self.values[v.index()]
    }
    /// Value of a Boolean variable in the solution (panics without a solution).
    pub fn bool_value(&self, b: BoolVar) -> bool {
        self.values[b.as_int().index()] != 0
    }

    pub(crate) fn empty(status: Status, seconds: f64) -> SolveResult {
        SolveResult {
            status,
            objective: None,
            bound: None,
            values: Vec::new(),
            pool: Vec::new(),
            seconds,
            deterministic_time: None,
            stopped: false,
            core: None,
            solver: "",
        }
    }
}
