//! Zero-duration tasks (milestones): accepted by the model, solved by both backends to the
//! known optimum, judged by the checker, with the semantics documented on
//! `prefsched_model::Task::duration` — a milestone does not occupy its agent.

use std::time::Duration;

use prefsched_cp::{cpsat::CpSat, pumpkin::Pumpkin, Backend, SolveParams, Status};
use prefsched_model::{check, lower_bound, parse_problem, Problem, Schedule, Violation};
use prefsched_plan::{greedy_schedule, solve_makespan, MakespanOptions};
use serde_json::json;

fn backends() -> Vec<Box<dyn Backend>> {
    let cpsat = CpSat::load().unwrap_or_else(|e| panic!("CP-SAT is required: {e}"));
    vec![Box::new(cpsat), Box::new(Pumpkin)]
}

fn parse(doc: serde_json::Value) -> Problem {
    parse_problem(&doc.to_string(), "milestones.json").expect("a valid instance")
}

/// A milestone `m` between two sequential HTN nodes: after a (robot, 2) and b (human, 4),
/// before c (robot, 3) and d (human, 1). Optimum 7: b, then m at 4, then c.
fn htn_milestone() -> Problem {
    parse(json!({
        "name": "htn-milestone",
        "agents": [{"id": "robot", "kind": "robot"}, {"id": "human", "kind": "human"}],
        "tasks": [
            {"id": "a", "agent": "robot", "duration": 2},
            {"id": "b", "agent": "human", "duration": 4},
            {"id": "m", "agent": "human", "duration": 0},
            {"id": "c", "agent": "robot", "duration": 3},
            {"id": "d", "agent": "human", "duration": 1}
        ],
        "htn": {"type": "sequential", "name": "root", "children": [
            {"type": "parallel", "name": "first", "children": ["a", "b"]},
            "m",
            {"type": "parallel", "name": "second", "children": ["c", "d"]}
        ]}
    }))
}

/// A milestone `m` on a busy agent: the robot's long task L runs [0, 10), and m must come after
/// h1 (human, 3) and before h2 (human, 3). PSPLIB-style dummy start and finish milestones
/// frame everything. Optimum 10 with m at 3, inside L; it would be 13 if a milestone occupied
/// its agent (m at 10 at the earliest, then h2).
fn busy_agent() -> Problem {
    parse(json!({
        "name": "busy-agent",
        "agents": [{"id": "robot", "kind": "robot"}, {"id": "human", "kind": "human"}],
        "tasks": [
            {"id": "start", "agent": "robot", "duration": 0},
            {"id": "L", "agent": "robot", "duration": 10},
            {"id": "h1", "agent": "human", "duration": 3},
            {"id": "m", "agent": "robot", "duration": 0},
            {"id": "h2", "agent": "human", "duration": 3},
            {"id": "finish", "agent": "human", "duration": 0}
        ],
        "precedences": [
            ["start", "L"], ["start", "h1"], ["h1", "m"], ["m", "h2"],
            ["L", "finish"], ["h2", "finish"]
        ]
    }))
}

/// Every task a milestone: the makespan is 0.
fn only_milestones() -> Problem {
    parse(json!({
        "agents": [{"id": "r"}],
        "tasks": [
            {"id": "x", "agent": "r", "duration": 0},
            {"id": "y", "agent": "r", "duration": 0},
            {"id": "z", "agent": "r", "duration": 0}
        ],
        "precedences": [["x", "y"]]
    }))
}

fn solve(p: &Problem, b: &dyn Backend) -> Schedule {
    let opts = MakespanOptions {
        params: SolveParams {
            time_limit: Some(Duration::from_secs(20)),
            ..SolveParams::default()
        },
        makespan_bound: None,
    };
    let out = solve_makespan(p, b, &opts).unwrap();
    assert_eq!(out.status, Status::Optimal, "{} on {}", p.name, b.name());
    let s = out.schedule.expect("a schedule");
    assert_eq!(check(p, &s, None), vec![], "{} on {}", p.name, b.name());
    s
}

fn start(s: &Schedule, id: &str) -> i64 {
    s.tasks.iter().find(|t| t.id == id).unwrap().start
}

#[test]
fn both_backends_solve_milestones_to_the_known_optimum() {
    for b in backends() {
        let p = htn_milestone();
        let s = solve(&p, b.as_ref());
        assert_eq!(s.makespan, 7, "{}", b.name());
        let m = start(&s, "m");
        assert_eq!(m, 4, "the milestone sits where b ends ({})", b.name());
        assert!(start(&s, "c") >= m && start(&s, "d") >= m);

        let p = busy_agent();
        let s = solve(&p, b.as_ref());
        assert_eq!(s.makespan, 10, "{}", b.name());
        let (m, l) = (start(&s, "m"), start(&s, "L"));
        assert!(
            l < m && m < l + 10,
            "m at {m} inside L at {l} ({})",
            b.name()
        );
        assert_eq!(start(&s, "finish"), 10);

        let p = only_milestones();
        let s = solve(&p, b.as_ref());
        assert_eq!(s.makespan, 0, "{}", b.name());
    }
}

#[test]
fn lower_bound_and_greedy_count_milestones_as_instants() {
    let cases = [
        (htn_milestone(), 7, 7),
        (busy_agent(), 10, 10),
        (only_milestones(), 0, 0),
    ];
    for (p, lb, greedy) in cases {
        assert_eq!(lower_bound(&p).value(), lb, "{}", p.name);
        let g = greedy_schedule(&p);
        assert_eq!(check(&p, &g, None), vec![], "{}", p.name);
        assert_eq!(g.makespan, greedy, "{}", p.name);
    }
}

#[test]
fn the_checker_accepts_milestones_anywhere_and_rejects_real_violations() {
    let p = busy_agent();
    let ids = ["start", "L", "h1", "m", "h2", "finish"];
    let at = |starts: [i64; 6]| {
        assert_eq!(
            p.tasks.iter().map(|t| t.id.as_str()).collect::<Vec<_>>(),
            ids
        );
        Schedule::from_starts(&p, &starts)
    };
    // m inside L (anywhere after h1), or at L's end: all fine.
    for m in [3, 5, 9] {
        let finish = (m + 3).max(10);
        assert_eq!(
            check(&p, &at([0, 0, 0, m, m, finish]), None),
            vec![],
            "m at {m}"
        );
    }
    assert_eq!(check(&p, &at([0, 0, 0, 10, 10, 13]), None), vec![]);

    // m before h1 ends.
    let v = check(&p, &at([0, 0, 0, 2, 3, 10]), None);
    assert_eq!(
        v,
        vec![Violation::PrecedenceViolated {
            before: "h1".into(),
            after: "m".into(),
            before_end: 3,
            after_start: 2,
        }]
    );
    // A milestone listed with a length.
    let mut s = at([0, 0, 0, 3, 3, 10]);
    s.tasks[3].end = 4;
    assert!(
        check(&p, &s, None).iter().any(
            |v| matches!(v, Violation::WrongDuration { task, duration: 0, .. } if task == "m")
        ),
        "{:?}",
        check(&p, &s, None)
    );
    // A milestone before time 0.
    let v = check(&p, &at([-1, 0, 0, 3, 3, 10]), None);
    assert_eq!(
        v,
        vec![Violation::NegativeStart {
            task: "start".into(),
            start: -1,
        }]
    );
    // The finish milestone before L ends, and a makespan bound.
    let v = check(&p, &at([0, 0, 0, 3, 3, 6]), Some(9));
    assert!(v.contains(&Violation::PrecedenceViolated {
        before: "L".into(),
        after: "finish".into(),
        before_end: 10,
        after_start: 6,
    }));
    assert!(v.contains(&Violation::MakespanExceedsBound {
        makespan: 10,
        bound: 9
    }));

    // Tasks of positive duration still may not overlap next to a milestone.
    let p = htn_milestone();
    let s = Schedule::from_starts(&p, &[1, 0, 4, 2, 4]);
    let v = check(&p, &s, None);
    assert!(
        v.iter()
            .any(|v| matches!(v, Violation::Overlap { first, second, .. }
            if first == "a" && second == "c")),
        "{v:?}"
    );
}
