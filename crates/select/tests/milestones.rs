//! Selection graphs of schedules with milestones (tasks of duration 0): well defined,
//! acyclic, independent of the task order.

use prefsched_model::{parse_problem, Problem};
use prefsched_select::{node_labels, schedule_graph, ScheduleGraph};

/// Tasks (id, agent, duration) in this order, no precedences but `extra`.
fn problem(tasks: &[(&str, &str, i64)], extra: &[(&str, &str)]) -> Problem {
    let tasks: Vec<String> = tasks
        .iter()
        .map(|(id, a, d)| {
            format!(
                r#"{{"id": "{id}", "agent": "{a}", "duration": {d}, "features": {{"k": "{id}"}}}}"#
            )
        })
        .collect();
    let prec: Vec<String> = extra
        .iter()
        .map(|(a, b)| format!(r#"["{a}", "{b}"]"#))
        .collect();
    let doc = format!(
        r#"{{"agents": [{{"id": "robot"}}, {{"id": "human", "kind": "human"}}],
             "tasks": [{}], "precedences": [{}]}}"#,
        tasks.join(","),
        prec.join(",")
    );
    parse_problem(&doc, "g.json").unwrap()
}

/// The edges as (from id, to id), sorted.
fn edges(p: &Problem, g: &ScheduleGraph) -> Vec<(String, String)> {
    let mut out: Vec<(String, String)> = g
        .succ
        .iter()
        .enumerate()
        .flat_map(|(i, s)| s.iter().map(move |&j| (i, j)))
        .map(|(i, j)| (p.tasks[i].id.clone(), p.tasks[j].id.clone()))
        .collect();
    out.sort();
    out
}

fn acyclic(g: &ScheduleGraph) -> bool {
    let n = g.succ.len();
    let mut indeg = vec![0; n];
    g.succ.iter().flatten().for_each(|&j| indeg[j] += 1);
    let mut ready: Vec<usize> = (0..n).filter(|&i| indeg[i] == 0).collect();
    let mut seen = 0;
    while let Some(i) = ready.pop() {
        seen += 1;
        for &j in &g.succ[i] {
            indeg[j] -= 1;
            if indeg[j] == 0 {
                ready.push(j);
            }
        }
    }
    seen == n
}

fn pairs(v: &[(&str, &str)]) -> Vec<(String, String)> {
    let mut v: Vec<(String, String)> = v
        .iter()
        .map(|(a, b)| (a.to_string(), b.to_string()))
        .collect();
    v.sort();
    v
}

#[test]
fn milestones_point_to_the_tasks_of_positive_duration_at_their_instant_or_next() {
    // A [0,2); M1, M2, B at 2 (B lasts 3); C [5,6); M3, M4 at 8 alone, D [9,10).
    let tasks = [
        ("A", "robot", 2),
        ("M1", "robot", 0),
        ("M2", "human", 0),
        ("B", "human", 3),
        ("C", "robot", 1),
        ("M3", "robot", 0),
        ("M4", "human", 0),
        ("D", "human", 1),
    ];
    let starts = [0, 2, 2, 2, 5, 8, 8, 9];
    let p = problem(&tasks, &[("M1", "M2")]);
    let labels = node_labels(&p, &["k".to_string()]).unwrap();
    let g = schedule_graph(&p, &labels, &starts);
    let expected = pairs(&[
        ("A", "B"),
        ("A", "M1"),
        ("A", "M2"),
        ("M1", "B"),
        ("M2", "B"),
        ("M1", "M2"), // the precedence
        ("B", "C"),
        ("C", "M3"),
        ("C", "M4"),
        ("M3", "D"),
        ("M4", "D"),
    ]);
    assert_eq!(edges(&p, &g), expected);
    assert!(acyclic(&g));

    // The same schedule with the tasks listed in reverse: the same edges.
    let rev: Vec<(&str, &str, i64)> = tasks.iter().rev().copied().collect();
    let rev_starts: Vec<i64> = starts.iter().rev().copied().collect();
    let q = problem(&rev, &[("M1", "M2")]);
    let labels = node_labels(&q, &["k".to_string()]).unwrap();
    let h = schedule_graph(&q, &labels, &rev_starts);
    assert_eq!(edges(&q, &h), expected);
}

#[test]
fn a_schedule_of_milestones_only_has_no_timeline_edges() {
    let p = problem(
        &[("X", "robot", 0), ("Y", "human", 0), ("Z", "robot", 0)],
        &[],
    );
    let labels = node_labels(&p, &["k".to_string()]).unwrap();
    let g = schedule_graph(&p, &labels, &[0, 0, 0]);
    assert_eq!(g.edge_count(), 0);
    // At different instants they follow each other.
    let g = schedule_graph(&p, &labels, &[0, 1, 1]);
    assert_eq!(edges(&p, &g), pairs(&[("X", "Y"), ("X", "Z")]));
    assert!(acyclic(&g));
}
