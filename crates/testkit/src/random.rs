//! Random small instances for property tests (proptest strategies).

use prefsched_model::{parse_problem, Problem};
use proptest::prelude::*;

/// Agents, (duration, agent) of each task, forward precedence pairs.
pub type Spec = (usize, Vec<(i64, usize)>, Vec<(usize, usize)>);

/// Instances of 1–3 agents and 2–7 tasks (small enough for a brute force over agent orders).
pub fn instance() -> impl Strategy<Value = Spec> {
    instances(3, 7)
}

/// Instances of 1–`agents` agents and 2–`tasks` tasks; about one task in seven is a
/// milestone (duration 0); up to one precedence pair per task, forwards.
pub fn instances(agents: usize, tasks: usize) -> impl Strategy<Value = Spec> {
    (1usize..=agents, 2usize..=tasks).prop_flat_map(|(agents, n)| {
        let duration = prop_oneof![1 => Just(0i64), 6 => 1i64..=20];
        let tasks = proptest::collection::vec((duration, 0..agents), n);
        let pairs = proptest::collection::vec((0..n, 0..n), 0..=n);
        (Just(agents), tasks, pairs).prop_map(|(a, t, p)| {
            let p = p.into_iter().filter(|(x, y)| x < y).collect();
            (a, t, p)
        })
    })
}

/// The instance of a [`Spec`]: agents `a0…`, tasks `t0…` with the feature `kind` (`even` or
/// `odd` by index).
pub fn to_problem(agents: usize, tasks: &[(i64, usize)], pairs: &[(usize, usize)]) -> Problem {
    let doc = serde_json::json!({
        "name": "random",
        "agents": (0..agents).map(|a| serde_json::json!({"id": format!("a{a}")})).collect::<Vec<_>>(),
        "tasks": tasks.iter().enumerate().map(|(i, (d, a))| serde_json::json!({
            "id": format!("t{i}"), "agent": format!("a{a}"), "duration": d,
            "features": {"kind": if i % 2 == 0 { "even" } else { "odd" }}
        })).collect::<Vec<_>>(),
        "precedences": pairs.iter().map(|(x, y)| [format!("t{x}"), format!("t{y}")]).collect::<Vec<_>>(),
    });
    parse_problem(&doc.to_string(), "random.json").expect("generated instances are valid")
}
