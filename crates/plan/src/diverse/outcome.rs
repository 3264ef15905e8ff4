//! What Algorithm 1 returns and reports while it runs.

use prefsched_cp::Status;
use prefsched_model::{Problem, Schedule};

use crate::objective::{Baseline, NoTerms};

/// What one solve (round 0 is the seed solve) produced.
#[derive(Clone, Debug, PartialEq)]
pub struct RoundReport {
    /// 0 for the seed solve, then 1..=k.
    pub round: usize,
    /// Solver status.
    pub status: Status,
    /// Objective of the round's best plan (solver-reported, equal to the evaluated one).
    pub objective: Option<i64>,
    /// Whether the round's best plan is one not seen before (false: the round counts as empty).
    pub best_is_new: bool,
    /// Plans of this round not seen before (best and pool).
    pub plans_new: usize,
    /// Wall seconds of the solve.
    pub seconds: f64,
    /// |Π_all| after the round.
    pub plans_total: usize,
    /// Normalised L1 over Π_b after the round.
    pub best_l1: f64,
    /// Whether a stop request ended this solve early.
    pub stopped: bool,
}

/// A plan: start times indexed like the problem's tasks, and where it was found.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Plan {
    /// Start time of each task.
    pub starts: Vec<i64>,
    /// Makespan.
    pub makespan: i64,
    /// Round that found it (0: seed solve).
    pub round: usize,
}

/// The result of Algorithm 1; `T` the preferences compiled with its bound.
#[derive(Clone, Debug)]
pub struct DiverseOutcome<T = NoTerms> {
    /// Makespan of the seed plan π_b (the optimum when `t_opt_status` is optimal).
    pub t_opt: i64,
    /// Status of the seed solve.
    pub t_opt_status: Status,
    /// `⌊α·t_opt⌋`.
    pub bound: i64,
    /// Π_b: the seed plan, then each round's best new plan.
    pub best: Vec<Plan>,
    /// Π_all: every distinct plan met, in the order found.
    pub all: Vec<Plan>,
    /// One report per solve, the seed solve first.
    pub rounds: Vec<RoundReport>,
    /// Whether a stop request ended the run early.
    pub stopped: bool,
    /// The objective terms compiled with `bound` (what every plan of the run was scored by).
    pub terms: T,
    /// The run's bound and preference-free plan (what the terms were compiled against), for
    /// solves that follow the run with the same bound and scales.
    pub baseline: Baseline,
}

impl Plan {
    /// The plan as a [`Schedule`].
    pub fn schedule(&self, problem: &Problem) -> Schedule {
        Schedule::from_starts(problem, &self.starts)
    }
}

/// Events reported while Algorithm 1 runs.
#[derive(Clone, Debug)]
pub enum Progress<'a> {
    /// A solve starts (round 0 is the seed solve).
    RoundStarted {
        /// Round number.
        round: usize,
        /// Rounds in all after the seed solve.
        of: usize,
    },
    /// A solve finished.
    RoundDone(&'a RoundReport),
}
