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

    /// Offer a plan carried in from outside the run (an earlier round's pick): it joins Π_all
    /// when new, within the bound and meeting the hard terms; otherwise it is left out
    /// (`false`), never an error.
    pub(super) fn offer(&mut self, starts: &[i64], round: usize) -> bool {
        if starts.len() != self.problem.tasks.len() || self.seen.contains(starts) {
            return false;
        }
        let schedule = Schedule::from_starts(self.problem, starts);
        if !check(self.problem, &schedule, self.bound).is_empty()
            || !self.terms.violations(self.problem, starts).is_empty()
        {
            return false;
        }
        self.seen.insert(starts.to_vec());
        self.all.push(Plan {
            starts: starts.to_vec(),
            makespan: schedule.makespan,
            round,
        });
        true
    }
}
