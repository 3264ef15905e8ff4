//! The independent schedule checker.

use std::collections::HashMap;
use std::fmt;

use crate::problem::Problem;
use crate::schedule::{Schedule, ScheduledTask};

/// One way in which a schedule breaks the problem's rules.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Violation {
    /// A task of the problem is not in the schedule.
    MissingTask {
        /// Task id.
        task: String,
    },
    /// A task is listed more than once.
    DuplicateTask {
        /// Task id.
        task: String,
        /// How many times it is listed.
        count: usize,
    },
    /// The schedule lists a task the problem does not have.
    UnknownTask {
        /// The unknown task id.
        task: String,
    },
    /// A task is assigned to another agent than the problem's.
    WrongAgent {
        /// Task id.
        task: String,
        /// The problem's agent id.
        expected: String,
        /// The schedule's agent id.
        got: String,
    },
    /// end − start differs from the task's duration.
    WrongDuration {
        /// Task id.
        task: String,
        /// Listed start.
        start: i64,
        /// Listed end.
        end: i64,
        /// The problem's duration.
        duration: i64,
    },
    /// A task starts before time 0.
    NegativeStart {
        /// Task id.
        task: String,
        /// Listed start.
        start: i64,
    },
    /// A task ends after [`MAX_TIME`].
    TooLate {
        /// Task id.
        task: String,
        /// Listed end.
        end: i64,
    },
    /// A task starts before a predecessor ends.
    PrecedenceViolated {
        /// Id of the task that must come first.
        before: String,
        /// Id of the task that must come second.
        after: String,
        /// When `before` ends.
        before_end: i64,
        /// When `after` starts.
        after_start: i64,
    },
    /// Two tasks of one agent overlap in time.
    Overlap {
        /// Agent id.
        agent: String,
        /// Id of the task starting first.
        first: String,
        /// Its interval [start, end).
        first_interval: (i64, i64),
        /// Id of the other task.
        second: String,
        /// Its interval [start, end).
        second_interval: (i64, i64),
    },
    /// The stated makespan is not the latest end.
    MakespanMismatch {
        /// The schedule's `makespan` field.
        stated: i64,
        /// The latest end of a listed task (0 if none).
        actual: i64,
    },
    /// The makespan is above the required bound.
    MakespanExceedsBound {
        /// The latest end of a listed task.
        makespan: i64,
        /// The bound.
        bound: i64,
    },
}

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Violation::MissingTask { task } => {
                write!(f, "task {task} is missing from the schedule")
            }
            Violation::DuplicateTask { task, count } => {
                write!(f, "task {task} is listed {count} times in the schedule")
            }
            Violation::UnknownTask { task } => {
                write!(
                    f,
                    "the schedule lists task {task}, which is not in the problem"
                )
            }
            Violation::WrongAgent {
                task,
                expected,
                got,
            } => write!(
                f,
                "task {task} is assigned to {got} but must be done by {expected}"
            ),
            Violation::WrongDuration {
                task,
                start,
                end,
                duration,
            } => write!(
                f,
                "task {task} runs from {start} to {end} but its duration is {duration}"
            ),
            Violation::NegativeStart { task, start } => {
                write!(f, "task {task} starts at {start}, before time 0")
            }
            Violation::TooLate { task, end } => write!(
                f,
                "task {task} ends at {end}, after the latest time a plan may use ({MAX_TIME})"
            ),
            Violation::PrecedenceViolated {
                before,
                after,
                before_end,
                after_start,
            } => write!(
                f,
                "task {before} must finish before task {after} starts, \
                 but {before} ends at {before_end} and {after} starts at {after_start}"
            ),
            Violation::Overlap {
                agent,
                first,
                first_interval: (s1, e1),
                second,
                second_interval: (s2, e2),
            } => write!(
                f,
                "tasks {first} [{s1}, {e1}) and {second} [{s2}, {e2}) overlap on agent {agent}"
            ),
            Violation::MakespanMismatch { stated, actual } => write!(
                f,
                "the schedule states makespan {stated} but its last task ends at {actual}"
            ),
            Violation::MakespanExceedsBound { makespan, bound } => {
                write!(f, "the makespan {makespan} exceeds the bound {bound}")
            }
        }
    }
}

/// The latest time a plan may use: a thousand tasks of the longest duration
/// ([`crate::MAX_DURATION`]) one after another fit, and every penalty of a plan within it
/// fits in 64 bits (later times would make satisfactions meaningless).
pub const MAX_TIME: i64 = 1_000_000_000_000_000;

/// Independent checker: every violation, not the first. bound: optional upper limit on makespan.
///
/// Assumes nothing about the schedule. A task listed more than once is reported as
/// [`Violation::DuplicateTask`] and only its first entry is checked further; entries of
/// unknown tasks are only reported, but count for the makespan. Intervals are taken as
/// listed, [start, end), and precedences as [`Problem::precedences`] (their transitive
/// reduction, which suffices when durations are right, 0 included).
///
/// An empty interval (a task of duration 0, a milestone) never overlaps: it does not occupy
/// its agent and may sit anywhere, even inside another task of that agent — the semantics the
/// scheduling model gives both backends (see [`crate::Task::duration`]).
pub fn check(problem: &Problem, schedule: &Schedule, bound: Option<i64>) -> Vec<Violation> {
    let mut violations = Vec::new();

    let task_index: HashMap<&str, usize> = problem
        .tasks
        .iter()
        .enumerate()
        .map(|(i, t)| (t.id.as_str(), i))
        .collect();
    let mut entries: Vec<Vec<&ScheduledTask>> = vec![Vec::new(); problem.tasks.len()];
    for entry in &schedule.tasks {
        match task_index.get(entry.id.as_str()) {
            Some(&i) => entries[i].push(entry),
            None => violations.push(Violation::UnknownTask {
                task: entry.id.clone(),
            }),
        }
    }

    for (task, listed) in problem.tasks.iter().zip(&entries) {
        match listed.len() {
            0 => violations.push(Violation::MissingTask {
                task: task.id.clone(),
            }),
            1 => {}
            count => violations.push(Violation::DuplicateTask {
                task: task.id.clone(),
                count,
            }),
        }
    }
    let placed: Vec<Option<&ScheduledTask>> = entries.iter().map(|e| e.first().copied()).collect();

    for (task, entry) in problem.tasks.iter().zip(&placed) {
        let Some(entry) = entry else { continue };
        let expected = &problem.agents[task.agent].id;
        if entry.agent != *expected {
            violations.push(Violation::WrongAgent {
                task: task.id.clone(),
                expected: expected.clone(),
                got: entry.agent.clone(),
            });
        }
        if i128::from(entry.end) - i128::from(entry.start) != i128::from(task.duration) {
            violations.push(Violation::WrongDuration {
                task: task.id.clone(),
                start: entry.start,
                end: entry.end,
                duration: task.duration,
            });
        }
        if entry.start < 0 {
            violations.push(Violation::NegativeStart {
                task: task.id.clone(),
                start: entry.start,
            });
        }
        if entry.start > MAX_TIME || entry.end > MAX_TIME {
            violations.push(Violation::TooLate {
                task: task.id.clone(),
                end: entry.end,
            });
        }
    }

    for &(before, after) in &problem.precedences {
        if let (Some(b), Some(a)) = (placed[before], placed[after]) {
            if a.start < b.end {
                violations.push(Violation::PrecedenceViolated {
                    before: b.id.clone(),
                    after: a.id.clone(),
                    before_end: b.end,
                    after_start: a.start,
                });
            }
        }
    }

    for (agent_index, agent) in problem.agents.iter().enumerate() {
        let mut intervals: Vec<&ScheduledTask> = problem
            .tasks
            .iter()
            .zip(&placed)
            .filter(|(task, _)| task.agent == agent_index)
            .filter_map(|(_, entry)| *entry)
            .filter(|entry| entry.start < entry.end)
            .collect();
        intervals.sort_by_key(|e| (e.start, e.end));
        for (i, first) in intervals.iter().enumerate() {
            // Sorted by start: once one starts at or after `first` ends, all later ones do.
            for second in intervals[i + 1..]
                .iter()
                .take_while(|s| s.start < first.end)
            {
                violations.push(Violation::Overlap {
                    agent: agent.id.clone(),
                    first: first.id.clone(),
                    first_interval: (first.start, first.end),
                    second: second.id.clone(),
                    second_interval: (second.start, second.end),
                });
            }
        }
    }

    let actual = schedule.tasks.iter().map(|t| t.end).max().unwrap_or(0);
    if schedule.makespan != actual {
        violations.push(Violation::MakespanMismatch {
            stated: schedule.makespan,
            actual,
        });
    }
    if let Some(bound) = bound.filter(|&b| actual > b) {
        violations.push(Violation::MakespanExceedsBound {
            makespan: actual,
            bound,
        });
    }
    violations
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{parse_problem, topological_order};
    use proptest::prelude::*;
    use serde_json::json;

    /// robot1 does a (3) and b (2), the human c (4); a precedes c.
    fn problem() -> Problem {
        let v = json!({
            "agents": [{"id": "human", "kind": "human"}, {"id": "robot1", "kind": "robot"}],
            "tasks": [
                {"id": "a", "agent": "robot1", "duration": 3},
                {"id": "b", "agent": "robot1", "duration": 2},
                {"id": "c", "agent": "human", "duration": 4}
            ],
            "precedences": [["a", "c"]]
        });
        parse_problem(&v.to_string(), "p").unwrap()
    }

    /// a [0, 3), b [3, 5), c [3, 7).
    fn valid() -> Schedule {
        Schedule::from_starts(&problem(), &[0, 3, 3])
    }

    fn entry(id: &str, agent: &str, start: i64, end: i64) -> ScheduledTask {
        ScheduledTask {
            id: id.into(),
            agent: agent.into(),
            start,
            end,
        }
    }

    fn violations(edit: impl FnOnce(&mut Schedule)) -> Vec<Violation> {
        let mut s = valid();
        edit(&mut s);
        check(&problem(), &s, None)
    }

    #[test]
    fn valid_schedule_passes() {
        let s = valid();
        assert_eq!(s.makespan, 7);
        assert_eq!(check(&problem(), &s, None), vec![]);
        assert_eq!(check(&problem(), &s, Some(7)), vec![]);
        let mut shuffled = s.clone();
        shuffled.tasks.reverse();
        assert_eq!(check(&problem(), &shuffled, None), vec![]);
    }

    #[test]
    fn missing_task() {
        assert_eq!(
            violations(|s| {
                s.tasks.remove(1);
            }),
            vec![Violation::MissingTask { task: "b".into() }]
        );
    }

    #[test]
    fn duplicate_task() {
        assert_eq!(
            violations(|s| s.tasks.push(entry("b", "robot1", 0, 2))),
            vec![Violation::DuplicateTask {
                task: "b".into(),
                count: 2
            }]
        );
    }

    #[test]
    fn unknown_task() {
        assert_eq!(
            violations(|s| s.tasks.push(entry("zz", "robot1", 0, 1))),
            vec![Violation::UnknownTask { task: "zz".into() }]
        );
    }

    #[test]
    fn wrong_agent() {
        assert_eq!(
            violations(|s| s.tasks[2].agent = "robot1".into()),
            vec![Violation::WrongAgent {
                task: "c".into(),
                expected: "human".into(),
                got: "robot1".into()
            }]
        );
    }

    #[test]
    fn wrong_duration() {
        assert_eq!(
            violations(|s| {
                s.tasks[2].end = 8;
                s.makespan = 8;
            }),
            vec![Violation::WrongDuration {
                task: "c".into(),
                start: 3,
                end: 8,
                duration: 4
            }]
        );
    }

    #[test]
    fn negative_start() {
        assert_eq!(
            violations(|s| s.tasks[0] = entry("a", "robot1", -1, 2)),
            vec![Violation::NegativeStart {
                task: "a".into(),
                start: -1
            }]
        );
    }

    #[test]
    fn too_late() {
        let at = 1i64 << 62;
        assert_eq!(
            violations(|s| {
                s.tasks[2] = entry("c", "human", at, at + 4);
                s.makespan = at + 4;
            }),
            vec![Violation::TooLate {
                task: "c".into(),
                end: at + 4
            }]
        );
        // At the latest time exactly: fine.
        assert_eq!(
            violations(|s| {
                s.tasks[2] = entry("c", "human", MAX_TIME - 4, MAX_TIME);
                s.makespan = MAX_TIME;
            }),
            vec![]
        );
    }

    #[test]
    fn precedence_violated() {
        assert_eq!(
            violations(|s| {
                s.tasks[2] = entry("c", "human", 2, 6);
                s.makespan = 6;
            }),
            vec![Violation::PrecedenceViolated {
                before: "a".into(),
                after: "c".into(),
                before_end: 3,
                after_start: 2
            }]
        );
    }

    #[test]
    fn overlap_on_an_agent() {
        assert_eq!(
            violations(|s| s.tasks[1] = entry("b", "robot1", 2, 4)),
            vec![Violation::Overlap {
                agent: "robot1".into(),
                first: "a".into(),
                first_interval: (0, 3),
                second: "b".into(),
                second_interval: (2, 4)
            }]
        );
        // Touching intervals do not overlap; identical ones do.
        assert_eq!(
            violations(|s| s.tasks[1] = entry("b", "robot1", 3, 5)),
            vec![]
        );
        let same_start = violations(|s| s.tasks[1] = entry("b", "robot1", 0, 2));
        assert_eq!(same_start.len(), 1);
        assert!(matches!(same_start[0], Violation::Overlap { .. }));
    }

    #[test]
    fn makespan_mismatch() {
        assert_eq!(
            violations(|s| s.makespan = 10),
            vec![Violation::MakespanMismatch {
                stated: 10,
                actual: 7
            }]
        );
    }

    #[test]
    fn makespan_exceeds_bound() {
        assert_eq!(
            check(&problem(), &valid(), Some(6)),
            vec![Violation::MakespanExceedsBound {
                makespan: 7,
                bound: 6
            }]
        );
    }

    #[test]
    fn garbage_schedule_reports_everything() {
        let s = Schedule {
            makespan: -5,
            tasks: vec![
                entry("a", "human", 10, 0),
                entry("a", "robot1", 0, 3),
                entry("zz", "nobody", i64::MIN, i64::MAX),
            ],
        };
        let v = check(&problem(), &s, Some(0));
        assert_eq!(
            v,
            vec![
                Violation::UnknownTask { task: "zz".into() },
                Violation::DuplicateTask {
                    task: "a".into(),
                    count: 2
                },
                Violation::MissingTask { task: "b".into() },
                Violation::MissingTask { task: "c".into() },
                Violation::WrongAgent {
                    task: "a".into(),
                    expected: "robot1".into(),
                    got: "human".into()
                },
                Violation::WrongDuration {
                    task: "a".into(),
                    start: 10,
                    end: 0,
                    duration: 3
                },
                Violation::MakespanMismatch {
                    stated: -5,
                    actual: i64::MAX
                },
                Violation::MakespanExceedsBound {
                    makespan: i64::MAX,
                    bound: 0
                },
            ]
        );
        assert_eq!(
            check(
                &problem(),
                &Schedule {
                    makespan: 0,
                    tasks: vec![]
                },
                None
            )
            .len(),
            3
        );
    }

    #[test]
    fn messages_name_the_tasks() {
        let cases = [
            (
                Violation::PrecedenceViolated {
                    before: "a".into(),
                    after: "c".into(),
                    before_end: 3,
                    after_start: 2,
                },
                "task a must finish before task c starts, but a ends at 3 and c starts at 2",
            ),
            (
                Violation::Overlap {
                    agent: "robot1".into(),
                    first: "a".into(),
                    first_interval: (0, 3),
                    second: "b".into(),
                    second_interval: (2, 4),
                },
                "tasks a [0, 3) and b [2, 4) overlap on agent robot1",
            ),
            (
                Violation::WrongAgent {
                    task: "c".into(),
                    expected: "human".into(),
                    got: "robot1".into(),
                },
                "task c is assigned to robot1 but must be done by human",
            ),
            (
                Violation::MissingTask { task: "b".into() },
                "task b is missing from the schedule",
            ),
            (
                Violation::MakespanExceedsBound {
                    makespan: 7,
                    bound: 6,
                },
                "the makespan 7 exceeds the bound 6",
            ),
        ];
        for (violation, message) in cases {
            assert_eq!(violation.to_string(), message);
        }
    }

    /// A random instance: `agents` agents, tasks with (agent, duration), and forward edges
    /// (a < b) between tasks.
    #[derive(Debug, Clone)]
    struct Instance {
        agents: usize,
        tasks: Vec<(usize, i64)>,
        edges: Vec<(usize, usize)>,
    }

    fn instance() -> impl Strategy<Value = Instance> {
        (1usize..4, 1usize..10).prop_flat_map(|(agents, n)| {
            // Duration 0 (a milestone) about one task in seven.
            let tasks = prop::collection::vec((0..agents, 0i64..7), n);
            let edges = prop::collection::vec((0..n, 0..n), 0..2 * n)
                .prop_map(|pairs| pairs.into_iter().filter(|(a, b)| a < b).collect::<Vec<_>>());
            (Just(agents), tasks, edges).prop_map(|(agents, tasks, edges)| Instance {
                agents,
                tasks,
                edges,
            })
        })
    }

    fn to_problem(instance: &Instance) -> Problem {
        let v = json!({
            "agents": (0..instance.agents).map(|i| json!({"id": format!("r{i}")})).collect::<Vec<_>>(),
            "tasks": instance.tasks.iter().enumerate().map(|(i, (agent, duration))| json!({
                "id": format!("t{i}"), "agent": format!("r{agent}"), "duration": duration
            })).collect::<Vec<_>>(),
            "precedences": instance.edges.iter()
                .map(|(a, b)| json!([format!("t{a}"), format!("t{b}")])).collect::<Vec<_>>(),
        });
        parse_problem(&v.to_string(), "random").unwrap()
    }

    /// Serial schedule generation: in topological order, each task at the earliest time
    /// after its predecessors end and its agent is free.
    fn greedy_starts(problem: &Problem) -> Vec<i64> {
        let mut starts = vec![0; problem.tasks.len()];
        let mut free = vec![0; problem.agents.len()];
        for t in topological_order(problem) {
            let ready = problem
                .precedences
                .iter()
                .filter(|&&(_, after)| after == t)
                .map(|&(before, _)| starts[before] + problem.tasks[before].duration)
                .max()
                .unwrap_or(0);
            let agent = problem.tasks[t].agent;
            starts[t] = ready.max(free[agent]);
            free[agent] = starts[t] + problem.tasks[t].duration;
        }
        starts
    }

    /// Validity straight from the definition, on the unreduced edges and all task pairs.
    fn brute_force_valid(instance: &Instance, starts: &[i64]) -> bool {
        let end = |i: usize| starts[i] + instance.tasks[i].1;
        let n = instance.tasks.len();
        starts.iter().all(|&s| s >= 0)
            && instance.edges.iter().all(|&(a, b)| starts[b] >= end(a))
            && (0..n).all(|i| {
                (i + 1..n).all(|j| {
                    instance.tasks[i].0 != instance.tasks[j].0
                        // a milestone does not occupy its agent
                        || instance.tasks[i].1 == 0
                        || instance.tasks[j].1 == 0
                        || end(i) <= starts[j]
                        || end(j) <= starts[i]
                })
            })
    }

    proptest! {
        #[test]
        fn greedy_schedules_pass_and_perturbations_are_judged_right(
            instance in instance(),
            which in any::<prop::sample::Index>(),
            delta in -8i64..8,
        ) {
            let problem = to_problem(&instance);
            let mut starts = greedy_starts(&problem);
            prop_assert!(brute_force_valid(&instance, &starts));
            prop_assert_eq!(check(&problem, &Schedule::from_starts(&problem, &starts), None), vec![]);

            let moved = which.index(starts.len());
            starts[moved] += delta;
            let schedule = Schedule::from_starts(&problem, &starts);
            let violations = check(&problem, &schedule, None);
            prop_assert_eq!(violations.is_empty(), brute_force_valid(&instance, &starts));
            let moved_id = &problem.tasks[moved].id;
            for v in &violations {
                let names_moved = match v {
                    Violation::NegativeStart { task, .. } => task == moved_id,
                    Violation::PrecedenceViolated { before, after, .. } => {
                        before == moved_id || after == moved_id
                    }
                    Violation::Overlap { first, second, .. } => {
                        first == moved_id || second == moved_id
                    }
                    _ => false,
                };
                prop_assert!(names_moved, "unexpected {:?} after moving {}", v, moved_id);
            }
        }
    }
}
