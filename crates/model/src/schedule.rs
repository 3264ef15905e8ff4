//! Schedules: a start time, end time and agent for every task.

use std::collections::HashMap;

use crate::problem::Problem;

/// One task of a schedule, named by ids so a schedule stands on its own.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct ScheduledTask {
    /// Task id.
    pub id: String,
    /// Id of the agent doing it.
    pub agent: String,
    /// Start time.
    pub start: i64,
    /// End time (start + duration in a valid schedule).
    pub end: i64,
}

/// A schedule of a problem. Nothing here is trusted: see [`crate::check`].
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Schedule {
    /// Stated makespan (the latest end in a valid schedule).
    pub makespan: i64,
    /// The scheduled tasks.
    pub tasks: Vec<ScheduledTask>,
}

impl Schedule {
    /// Build from start times indexed like `problem.tasks`; end = start + duration;
    /// makespan = max end (0 if no tasks).
    ///
    /// # Panics
    /// If `starts` does not have one entry per task.
    pub fn from_starts(problem: &Problem, starts: &[i64]) -> Schedule {
        assert_eq!(
            starts.len(),
            problem.tasks.len(),
            "one start time per task is needed"
        );
        let tasks: Vec<ScheduledTask> = problem
            .tasks
            .iter()
            .zip(starts)
            .map(|(task, &start)| ScheduledTask {
                id: task.id.clone(),
                agent: problem.agents[task.agent].id.clone(),
                start,
                end: start + task.duration,
            })
            .collect();
        Schedule {
            makespan: tasks.iter().map(|t| t.end).max().unwrap_or(0),
            tasks,
        }
    }

    /// Start times indexed like `problem.tasks`, if every task of the problem appears exactly
    /// once by id and the schedule lists no other tasks.
    pub fn starts(&self, problem: &Problem) -> Option<Vec<i64>> {
        if self.tasks.len() != problem.tasks.len() {
            return None;
        }
        let index: HashMap<&str, usize> = problem
            .tasks
            .iter()
            .enumerate()
            .map(|(i, t)| (t.id.as_str(), i))
            .collect();
        let mut starts = vec![None; problem.tasks.len()];
        for entry in &self.tasks {
            let slot = &mut starts[*index.get(entry.id.as_str())?];
            if slot.is_some() {
                return None;
            }
            *slot = Some(entry.start);
        }
        starts.into_iter().collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::{Agent, AgentKind, Task};

    fn two_task_problem() -> Problem {
        Problem {
            name: "p".into(),
            agents: vec![Agent {
                id: "robot1".into(),
                kind: AgentKind::Robot,
            }],
            tasks: ["a", "b"]
                .iter()
                .zip([3, 5])
                .map(|(id, duration)| Task {
                    id: id.to_string(),
                    agent: 0,
                    duration,
                    features: Default::default(),
                })
                .collect(),
            htn: None,
            precedences: vec![(0, 1)],
            precedence_count_full: 1,
            vocabulary: Default::default(),
        }
    }

    #[test]
    fn from_starts_and_back() {
        let p = two_task_problem();
        let s = Schedule::from_starts(&p, &[0, 3]);
        assert_eq!(s.makespan, 8);
        assert_eq!(
            s.tasks[1],
            ScheduledTask {
                id: "b".into(),
                agent: "robot1".into(),
                start: 3,
                end: 8
            }
        );
        assert_eq!(s.starts(&p), Some(vec![0, 3]));
    }

    #[test]
    fn starts_needs_each_task_once() {
        let p = two_task_problem();
        let mut s = Schedule::from_starts(&p, &[0, 3]);
        s.tasks.reverse();
        assert_eq!(s.starts(&p), Some(vec![0, 3]), "order does not matter");
        s.tasks[0].id = "a".into();
        assert_eq!(s.starts(&p), None, "a twice, b missing");
        s.tasks[0].id = "zzz".into();
        assert_eq!(s.starts(&p), None, "unknown task");
        s.tasks.pop();
        assert_eq!(s.starts(&p), None, "too few");
    }

    #[test]
    fn empty_schedule_has_makespan_zero() {
        let mut p = two_task_problem();
        p.tasks.clear();
        assert_eq!(Schedule::from_starts(&p, &[]).makespan, 0);
    }
}
