//! Π_all: every distinct plan met, each checked once.

use std::collections::HashSet;

use prefsched_model::{check, Problem, Schedule};

use super::Plan;
use crate::objective::ObjectiveTerms;
use crate::PlanError;

/// Collects the plans of a run: checks each new one (the checker with the bound, the hard
/// preferences) and keeps it in the order found.
pub(super) struct Collector<'p> {
    pub(super) problem: &'p Problem,
    pub(super) terms: &'p dyn ObjectiveTerms,
    pub(super) bound: Option<i64>,
    pub(super) seen: HashSet<Vec<i64>>,
    pub(super) all: Vec<Plan>,
    pub(super) backend: &'static str,
}

impl Collector<'_> {
    /// Check a plan; add it to Π_all if new. Returns whether it was new.
    pub(super) fn add(&mut self, starts: &[i64], round: usize) -> Result<bool, PlanError> {
        if self.seen.contains(starts) {
            return Ok(false);
        }
        let schedule = Schedule::from_starts(self.problem, starts);
        let violations = check(self.problem, &schedule, self.bound);
        if !violations.is_empty() {
            return Err(PlanError::InvalidSchedule {
                backend: self.backend,
                violations,
            });
        }
        let broken = self.terms.violations(self.problem, starts);
        if !broken.is_empty() {
            return Err(PlanError::HardPreferenceBroken {
                backend: self.backend,
                violations: broken,
            });
        }
        self.seen.insert(starts.to_vec());
        self.all.push(Plan {
            starts: starts.to_vec(),
            makespan: schedule.makespan,
            round,
        });
        Ok(true)
    }
}
