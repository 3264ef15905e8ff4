//! One directed acyclic graph per schedule: tasks labelled by the features of interest, edges
//! the task orderings of that schedule.
//!
//! **Edge set.** Task i → every task j that starts first at or after i ends (the earliest start
//! time ≥ e_i over all tasks, on any agent; all tasks starting at that time), plus the
//! problem's precedences (transitive reduction). Why this set: it says *what comes next* after
//! each task on the whole team's timeline, so it captures order — swapping the order of two
//! feature groups changes many labelled edges — while a small time shift that keeps the order
//! keeps the edges; the precedences keep the HTN's structure in every graph, so the schedules
//! differ only where the schedule decides. Durations and absolute times are left out on
//! purpose: the person compares orders ("red first"), not minutes.
//!
//! **Milestones.** A task of duration 0 ends where it starts, so the tasks starting at or after
//! its end include itself and the other milestones at the same instant: those are left out (a
//! milestone's successors are the tasks of positive duration starting at that instant, else
//! every task starting first after it). Milestones at one instant are thus unordered, whatever
//! their index, and every timeline edge goes from an earlier start to a later one, or at one
//! instant from a milestone to a task of positive duration: the graph is acyclic (precedences
//! are acyclic and never go back in time) and depends on the start times only.

use prefsched_model::Problem;

use crate::SelectError;

/// The pseudo-feature naming a task's agent (used when no task feature has this name).
pub const AGENT_FEATURE: &str = "agent";

/// A schedule as a labelled DAG.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ScheduleGraph {
    /// Node label per task: the values of the features of interest joined by `/`.
    pub labels: Vec<String>,
    /// Successors per task, sorted and without duplicates.
    pub succ: Vec<Vec<usize>>,
}

impl ScheduleGraph {
    /// Number of edges.
    pub fn edge_count(&self) -> usize {
        self.succ.iter().map(Vec::len).sum()
    }
}

/// Each task's value of feature `f` as text: its own feature of that name, else, for
/// [`AGENT_FEATURE`] when no task has a feature of that name, its agent's id; None where the
/// task has neither.
pub(crate) fn feature_values(problem: &Problem, f: &str) -> Vec<Option<String>> {
    let agent = f == AGENT_FEATURE && !problem.feature_names().iter().any(|k| k == f);
    problem
        .tasks
        .iter()
        .map(|t| match t.features.get(f) {
            Some(v) => Some(v.to_string()),
            None if agent => Some(problem.agents[t.agent].id.clone()),
            None => None,
        })
        .collect()
}

/// An error naming the known features (and [`AGENT_FEATURE`]) for the first of `features` that
/// is neither a task feature nor [`AGENT_FEATURE`].
pub(crate) fn check_features(problem: &Problem, features: &[String]) -> Result<(), SelectError> {
    let known = problem.feature_names();
    for f in features {
        if !known.contains(f) && f != AGENT_FEATURE {
            let mut all = known.clone();
            all.push(AGENT_FEATURE.to_string());
            return Err(SelectError::UnknownFeature {
                name: f.clone(),
                known: all,
            });
        }
    }
    Ok(())
}

/// The node labels of `problem`'s tasks for these features of interest; an unknown feature is
/// an error naming the known ones.
pub fn node_labels(problem: &Problem, features: &[String]) -> Result<Vec<String>, SelectError> {
    check_features(problem, features)?;
    let values: Vec<Vec<Option<String>>> = features
        .iter()
        .map(|f| feature_values(problem, f))
        .collect();
    Ok((0..problem.tasks.len())
        .map(|i| {
            values
                .iter()
                .map(|v| v[i].as_deref().unwrap_or("-"))
                .collect::<Vec<_>>()
                .join("/")
        })
        .collect())
}

/// The graph of one schedule given by its start times (one per task, problem order).
pub fn schedule_graph(problem: &Problem, labels: &[String], starts: &[i64]) -> ScheduleGraph {
    let n = problem.tasks.len();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by_key(|&i| (starts[i], i));
    let sorted_starts: Vec<i64> = order.iter().map(|&i| starts[i]).collect();
    let mut succ: Vec<Vec<usize>> = vec![Vec::new(); n];
    let duration = |i: usize| problem.tasks[i].duration;
    for i in 0..n {
        let end = starts[i] + duration(i);
        let mut from = sorted_starts.partition_point(|&s| s < end);
        if duration(i) == 0 {
            // Not itself, nor the other milestones at its instant.
            let to = sorted_starts.partition_point(|&s| s <= end);
            let positive: Vec<usize> = order[from..to]
                .iter()
                .copied()
                .filter(|&j| duration(j) > 0)
                .collect();
            if !positive.is_empty() {
                succ[i].extend(positive);
                continue;
            }
            from = to;
        }
        if let Some(&first) = sorted_starts.get(from) {
            let to = sorted_starts.partition_point(|&s| s <= first);
            succ[i].extend(order[from..to].iter().copied());
        }
    }
    for &(a, b) in &problem.precedences {
        succ[a].push(b);
    }
    for s in &mut succ {
        s.sort_unstable();
        s.dedup();
    }
    ScheduleGraph {
        labels: labels.to_vec(),
        succ,
    }
}
