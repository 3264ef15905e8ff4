//! Plans told apart in words (`distinguish`): exact facts on a hand-made problem, every number
//! recomputed from its plan on random problems, and distinct lines for the plans a selection
//! shows on the case study and on the frozen t150 plans.

use std::collections::BTreeSet;
use std::io::Read;

use prefsched_model::{check, parse_plans, parse_problem, FeatureValue, Problem, Schedule};
use prefsched_select::{
    describe_line, describe_plans, distinguish, end_sum, feature_order, select, Cost, Direction,
    Fact, Method, SelectConfig, SelectError, Standing, Stat,
};
use prefsched_testkit::{case_study, data, instance};
use proptest::prelude::*;

/// A robot and a human; assembly red/blue, inspection on the human's tasks; `m` is a
/// milestone (duration 0).
fn hand_made() -> Problem {
    let doc = r#"{"name": "hand-made",
      "agents": [{"id": "robot"}, {"id": "human", "kind": "human"}],
      "tasks": [
        {"id": "r1", "agent": "robot", "duration": 4, "features": {"assembly": "red", "inspection": false}},
        {"id": "r2", "agent": "robot", "duration": 3, "features": {"assembly": "red", "inspection": false}},
        {"id": "b1", "agent": "robot", "duration": 2, "features": {"assembly": "blue", "inspection": false}},
        {"id": "b2", "agent": "human", "duration": 5, "features": {"assembly": "blue", "inspection": true}},
        {"id": "m", "agent": "human", "duration": 0, "features": {"assembly": "red", "inspection": true}}
      ]}"#;
    parse_problem(doc, "hand-made.json").unwrap()
}

/// Start times of r1, r2, b1, b2, m.
fn hand_made_plans() -> Vec<Vec<i64>> {
    vec![
        // robot r1 r2 b1, human b2 then m.
        vec![0, 4, 7, 0, 5],
        // robot b1 r1 r2, m at 0, human b2 from 2.
        vec![2, 6, 0, 2, 0],
        // robot r1 b1 r2 (red in 2 blocks), human b2 from 6, m at 9.
        vec![0, 6, 4, 6, 9],
        // Plan 0 with m at 3 instead of 5: the same group statistics.
        vec![0, 4, 7, 0, 3],
    ]
}

fn lines(facts: &[Vec<Fact>]) -> Vec<String> {
    facts.iter().map(|f| describe_line(f)).collect()
}

#[test]
fn extremes_with_exact_numbers_on_a_hand_made_problem() {
    let (p, plans) = (hand_made(), hand_made_plans());
    let facts = distinguish(&p, &plans, &[0, 1, 2], &[], 3).unwrap();
    assert_eq!(
        lines(&facts),
        [
            "red assembly finished at 7, the earliest shown; \
             inspection tasks finished at 5, the earliest shown",
            "blue assembly finished at 7, the earliest shown",
            "inspection tasks started at 6, the latest shown; \
             red assembly in 2 blocks, the most shown; \
             blue assembly started at 4, the latest shown",
        ]
    );
    // Plan 2's makespan (11) and its inspection tasks' finish (11, the same edge) are the
    // latest shown too, but score lower than the three facts said.
    let first = &facts[0][0];
    assert_eq!(first.stat, Stat::Finish);
    assert_eq!(first.value, 7);
    let group = first.group.as_ref().unwrap();
    assert_eq!(
        (group.feature.as_str(), &group.value, group.name.as_str()),
        ("assembly", &FeatureValue::Str("red".into()), "red assembly")
    );
    assert_eq!(group.tasks, [0, 1, 4]);
    assert_eq!(
        first.standing,
        Some(Standing {
            direction: Direction::Low,
            rank: 1,
            ties: 0,
            shown: 3
        })
    );
    // At most two facts: the two best.
    let two = distinguish(&p, &plans, &[0, 1, 2], &[], 2).unwrap();
    assert_eq!(
        describe_line(&two[2]),
        "inspection tasks started at 6, the latest shown; red assembly in 2 blocks, the most shown"
    );
    // Only the features asked for.
    let by_inspection =
        describe_plans(&p, &plans, &[0, 1, 2], &["inspection".to_string()], 1).unwrap();
    assert_eq!(
        by_inspection,
        [
            "inspection tasks finished at 5, the earliest shown",
            "inspection tasks finished at 7, the 2nd earliest shown",
            "inspection tasks started at 6, the latest shown",
        ]
    );
}

#[test]
fn plans_without_an_extreme_are_told_apart_by_rank_then_by_a_task() {
    let (p, plans) = (hand_made(), hand_made_plans());
    // Plans 0 and 3 differ only in the milestone m: no group statistic tells them apart.
    let got = describe_plans(&p, &plans, &[0, 1, 2, 3], &[], 3).unwrap();
    assert_eq!(
        got,
        [
            "red assembly finished at 7, tied with 1 other for the earliest shown; \
             task m started at 5, the 2nd latest shown",
            "blue assembly finished at 7, the earliest shown",
            "inspection tasks started at 6, the latest shown; \
             red assembly in 2 blocks, the most shown; \
             blue assembly started at 4, the latest shown",
            "red assembly finished at 7, tied with 1 other for the earliest shown; \
             task m started at 3, the 2nd earliest shown",
        ]
    );
    // The same plan shown twice: nothing tells them apart, and the line says so.
    let same = describe_plans(&p, &plans, &[1, 1], &[], 3).unwrap();
    assert_eq!(
        same,
        ["makespan 9, tied with 1 other for the shortest shown"; 2]
    );
}

#[test]
fn one_shown_plan_is_described_by_its_own_numbers_and_none_by_nothing() {
    let (p, plans) = (hand_made(), hand_made_plans());
    let one = distinguish(&p, &plans, &[2], &[], 3).unwrap();
    // Its finishes other than the makespan's instant (11: blue and inspection tasks).
    assert_eq!(lines(&one), ["makespan 11; red assembly finished at 9"]);
    assert!(one[0].iter().all(|f| f.standing.is_none()));
    assert!(distinguish(&p, &plans, &[], &[], 3).unwrap().is_empty());
    assert_eq!(
        distinguish(&p, &plans, &[0, 1], &[], 0).unwrap(),
        [vec![], vec![]]
    );
    assert_eq!(describe_line(&[]), "");
}

#[test]
fn bad_input_is_an_error() {
    let (p, plans) = (hand_made(), hand_made_plans());
    assert!(matches!(
        distinguish(&p, &plans, &[0, 9], &[], 2),
        Err(SelectError::BadSetting(_))
    ));
    let short = vec![vec![0, 1]];
    assert!(matches!(
        distinguish(&p, &short, &[0], &[], 2),
        Err(SelectError::BadPlan { index: 0, .. })
    ));
    let err = distinguish(&p, &plans, &[0], &["colour".into()], 2).unwrap_err();
    assert!(matches!(err, SelectError::UnknownFeature { .. }), "{err}");
}

#[test]
fn the_agent_pseudo_feature_groups_tasks_by_agent() {
    let (p, plans) = (hand_made(), hand_made_plans());
    let got = describe_plans(&p, &plans, &[0, 2], &["agent".into()], 1).unwrap();
    assert_eq!(
        got,
        [
            "tasks of human finished at 5, the earliest shown",
            "tasks of human finished at 11, the latest shown",
        ]
    );
}

// ---------------------------------------------------------------------------------------------
// Every number recomputed, on random problems and plans.

/// (agent, duration, assembly value or none, low-stock flag or none) per task.
type TaskSpec = (usize, i64, Option<usize>, Option<bool>);

const COLOURS: [&str; 3] = ["red", "blue", "green"];

fn random_problem(agents: usize, tasks: &[TaskSpec]) -> Problem {
    let doc = serde_json::json!({
        "name": "random",
        "agents": (0..agents).map(|a| serde_json::json!({"id": format!("a{a}")})).collect::<Vec<_>>(),
        "tasks": tasks.iter().enumerate().map(|(i, &(a, d, colour, flag))| {
            let mut f = serde_json::Map::new();
            if let Some(c) = colour {
                f.insert("assembly".into(), COLOURS[c].into());
            }
            if let Some(b) = flag {
                f.insert("low_stock".into(), b.into());
            }
            serde_json::json!({"id": format!("t{i}"), "agent": format!("a{a}"), "duration": d, "features": f})
        }).collect::<Vec<_>>(),
    });
    parse_problem(&doc.to_string(), "random.json").unwrap()
}

/// Valid start times: each agent's tasks of positive duration back to back in `order` with
/// gaps, each milestone at its own instant.
fn random_plan(p: &Problem, keys: &[(u8, i64)]) -> Vec<i64> {
    let mut starts = vec![0; p.tasks.len()];
    for a in 0..p.agents.len() {
        let mut lane: Vec<usize> = p.tasks_of_agent(a);
        lane.sort_by_key(|&i| (keys[i].0, i));
        let mut t = 0;
        for i in lane {
            if p.tasks[i].duration == 0 {
                starts[i] = keys[i].1 * 2;
            } else {
                t += keys[i].1;
                starts[i] = t;
                t += p.tasks[i].duration;
            }
        }
    }
    starts
}

/// The statistic of a fact, recomputed here from its definition.
fn recomputed(p: &Problem, s: &[i64], f: &Fact) -> i64 {
    let end = |i: usize| s[i] + p.tasks[i].duration;
    let members: Vec<usize> = match &f.group {
        None => Vec::new(),
        Some(g) => (0..p.tasks.len())
            .filter(|&i| p.tasks[i].features.get(&g.feature) == Some(&g.value))
            .collect(),
    };
    if let Some(g) = &f.group {
        assert_eq!(g.tasks, members, "the group's tasks");
    }
    match f.stat {
        Stat::Makespan => (0..p.tasks.len()).map(end).max().unwrap_or(0),
        Stat::Finish => members.iter().map(|&i| end(i)).max().unwrap(),
        Stat::FirstStart => members.iter().map(|&i| s[i]).min().unwrap(),
        Stat::TaskStart => s[f.task.unwrap()],
        Stat::Blocks => {
            // A member starts a block when the task just before it on its agent's lane (the
            // one of positive duration with the latest (start, index) before its own) is not
            // a member, or there is none.
            let lane_before = |i: usize| {
                (0..p.tasks.len())
                    .filter(|&j| {
                        p.tasks[j].agent == p.tasks[i].agent
                            && p.tasks[j].duration > 0
                            && (s[j], j) < (s[i], i)
                    })
                    .max_by_key(|&j| (s[j], j))
            };
            members
                .iter()
                .filter(|&&i| p.tasks[i].duration > 0)
                .filter(|&&i| lane_before(i).is_none_or(|j| !members.contains(&j)))
                .count() as i64
        }
    }
}

/// `text` has the number `v` as a word of its own.
fn says(text: &str, v: i64) -> bool {
    let word = v.to_string();
    text.match_indices(&word).any(|(at, _)| {
        let before = text[..at].chars().next_back();
        let after = text[at + word.len()..].chars().next();
        before == Some(' ') && after.is_none_or(|c| c == ' ' || c == ',')
    })
}

/// Per plan and task: the place in its agent's order and the gap before it (a milestone's
/// instant: twice the gap).
type PlanKeys = Vec<(u8, i64)>;

/// Agents, tasks, plans, facts per plan.
type Spec = (usize, Vec<TaskSpec>, Vec<PlanKeys>, usize);

fn spec() -> impl Strategy<Value = Spec> {
    (1usize..=3, 1usize..=8, 1usize..=6).prop_flat_map(|(agents, n, plans)| {
        let duration = prop_oneof![1 => Just(0i64), 4 => 1i64..=6];
        let task = (
            0..agents,
            duration,
            proptest::option::weighted(0.9, 0..COLOURS.len()),
            proptest::option::weighted(0.8, any::<bool>()),
        );
        let key = (any::<u8>(), 0i64..=3);
        (
            Just(agents),
            proptest::collection::vec(task, n),
            proptest::collection::vec(proptest::collection::vec(key, n), plans),
            0usize..=4,
        )
    })
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 300,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn every_number_is_the_statistic_recomputed_from_its_plan(
        (agents, tasks, keys, max_facts) in spec()
    ) {
        let p = random_problem(agents, &tasks);
        let plans: Vec<Vec<i64>> = keys.iter().map(|k| random_plan(&p, k)).collect();
        for s in &plans {
            prop_assert!(check(&p, &Schedule::from_starts(&p, s), None).is_empty());
        }
        let shown: Vec<usize> = (0..plans.len()).collect();
        let facts = distinguish(&p, &plans, &shown, &[], max_facts).unwrap();
        prop_assert_eq!(facts.len(), shown.len());
        for (a, plan_facts) in facts.iter().enumerate() {
            prop_assert!(plan_facts.len() <= max_facts);
            prop_assert!(max_facts == 0 || !plan_facts.is_empty());
            for f in plan_facts {
                let v = recomputed(&p, &plans[shown[a]], f);
                prop_assert_eq!(f.value, v, "{}", f.text);
                prop_assert!(says(&f.text, v), "{} does not say {}", f.text, v);
                let Some(st) = f.standing else {
                    prop_assert_eq!(shown.len(), 1);
                    continue;
                };
                // Its standing, recomputed over the shown plans.
                let all: Vec<i64> = shown.iter().map(|&q| recomputed(&p, &plans[q], f)).collect();
                let below = all.iter().filter(|&&x| x < v).count();
                let above = all.iter().filter(|&&x| x > v).count();
                let beyond = match st.direction {
                    Direction::Low => below,
                    Direction::High => above,
                };
                prop_assert_eq!(st.rank, beyond + 1, "{}", f.text);
                prop_assert_eq!(st.ties, all.len() - 1 - below - above, "{}", f.text);
                prop_assert_eq!(st.shown, shown.len());
                prop_assert!(
                    below.min(above) == beyond,
                    "{} is not counted from the nearer end", f.text
                );
            }
        }
        // Permuting the shown plans permutes the descriptions.
        let reversed: Vec<usize> = shown.iter().rev().copied().collect();
        let mut again = distinguish(&p, &plans, &reversed, &[], max_facts).unwrap();
        again.reverse();
        prop_assert_eq!(&again, &facts);
    }

    #[test]
    fn enough_facts_tell_every_shown_plan_apart_from_the_others(
        (agents, tasks, keys, _max) in spec()
    ) {
        let p = random_problem(agents, &tasks);
        let plans: Vec<Vec<i64>> = keys.iter().map(|k| random_plan(&p, k)).collect();
        let shown: Vec<usize> = (0..plans.len()).collect();
        let facts = distinguish(&p, &plans, &shown, &[], usize::MAX).unwrap();
        for a in 0..shown.len() {
            for b in 0..shown.len() {
                if plans[a] == plans[b] {
                    continue;
                }
                // Some fact of plan a is false of plan b.
                let told = facts[a].iter().any(|f| recomputed(&p, &plans[b], f) != f.value);
                prop_assert!(told, "plan {a} ({}) is not told apart from plan {b}", describe_line(&facts[a]));
                prop_assert_ne!(describe_line(&facts[a]), describe_line(&facts[b]));
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The plans a selection shows.

/// Near-optimal plans as a round has them: serial list schedules — among the tasks whose
/// predecessors are scheduled, the one of highest priority, at the earliest time its
/// predecessors and (for a task of positive duration) its agent allow — with priority the
/// task's tail (the longest path from its start to the end) plus noise up to `noise`, kept
/// when their makespan is within `bound`; distinct and checked.
fn list_schedules(p: &Problem, count: usize, seed: u64, noise: u64, bound: i64) -> Vec<Vec<i64>> {
    let mut state = seed;
    let mut next = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        state >> 33
    };
    let n = p.tasks.len();
    let mut tail: Vec<i64> = p.tasks.iter().map(|t| t.duration).collect();
    for _ in 0..n {
        for &(a, b) in &p.precedences {
            tail[a] = tail[a].max(p.tasks[a].duration + tail[b]);
        }
    }
    let mut out: Vec<Vec<i64>> = Vec::new();
    let mut tries = 0;
    while out.len() < count {
        tries += 1;
        assert!(
            tries < 100 * count,
            "{} plans within {bound} after {tries} tries",
            out.len()
        );
        let key: Vec<i64> = (0..n)
            .map(|i| -(tail[i] + (next() % (noise + 1)) as i64))
            .collect();
        let mut starts = vec![0i64; n];
        let mut done = vec![false; n];
        let mut free = vec![0i64; p.agents.len()];
        for _ in 0..n {
            let ready = (0..n)
                .filter(|&i| !done[i])
                .filter(|&i| p.precedences.iter().all(|&(a, b)| b != i || done[a]))
                .min_by_key(|&i| (key[i], i))
                .unwrap();
            let t = &p.tasks[ready];
            let after = p
                .precedences
                .iter()
                .filter(|&&(_, b)| b == ready)
                .map(|&(a, _)| starts[a] + p.tasks[a].duration)
                .max()
                .unwrap_or(0);
            let s = if t.duration > 0 {
                after.max(free[t.agent])
            } else {
                after
            };
            if t.duration > 0 {
                free[t.agent] = s + t.duration;
            }
            starts[ready] = s;
            done[ready] = true;
        }
        let schedule = Schedule::from_starts(p, &starts);
        assert!(check(p, &schedule, None).is_empty());
        if schedule.makespan <= bound && !out.contains(&starts) {
            out.push(starts);
        }
    }
    out
}

fn shown_by_selection(p: &Problem, plans: &[Vec<i64>], features: &[String]) -> Vec<usize> {
    let costs: Vec<Cost> = plans
        .iter()
        .map(|s| Cost {
            cost: Schedule::from_starts(p, s).makespan,
            tie: end_sum(p, s),
        })
        .collect();
    let mut cfg = SelectConfig::new(features.to_vec());
    cfg.method = Method::Cluster;
    cfg.n = 20;
    select(p, plans, &costs, &cfg)
        .unwrap()
        .chosen
        .iter()
        .map(|c| c.plan)
        .collect()
}

fn features() -> Vec<String> {
    ["assembly", "low_stock", "inspection"]
        .map(String::from)
        .to_vec()
}

/// Distinct lines among 20 shown plans, and each line's facts true of its plan.
fn distinct_lines(p: &Problem, plans: &[Vec<i64>], shown: &[usize]) -> usize {
    let facts = distinguish(p, plans, shown, &features(), 2).unwrap();
    let lines = lines(&facts);
    for (k, (f, line)) in facts.iter().zip(&lines).enumerate() {
        assert!(!f.is_empty() && f.len() <= 2, "shown plan {k}: {line}");
        for fact in f {
            assert_eq!(fact.value, recomputed(p, &plans[shown[k]], fact), "{line}");
        }
    }
    let before: BTreeSet<String> = shown
        .iter()
        .map(|&q| feature_order(p, plans, &[q], &features()))
        .collect();
    let after: BTreeSet<&String> = lines.iter().collect();
    eprintln!(
        "{} distinct feature orders, {} distinct lines:\n{}",
        before.len(),
        after.len(),
        lines.join("\n")
    );
    assert!(after.len() > before.len(), "no better than feature_order");
    after.len()
}

#[test]
fn twenty_shown_plans_of_the_case_study_get_distinct_lines() {
    let p = case_study();
    let plans = list_schedules(&p, 300, 7, 60, 260);
    let shown = shown_by_selection(&p, &plans, &features());
    assert_eq!(shown.len(), 20);
    assert!(distinct_lines(&p, &plans, &shown) >= 18);
    // The same lines again: deterministic.
    assert_eq!(
        describe_plans(&p, &plans, &shown, &features(), 2).unwrap(),
        describe_plans(&p, &plans, &shown, &features(), 2).unwrap()
    );
}

#[test]
fn twenty_shown_plans_of_the_frozen_t150_plans_get_distinct_lines() {
    let p = instance("t150-low-s1");
    let bytes = std::fs::read(data("plans-t150-low-s1.json.gz")).unwrap();
    let mut text = String::new();
    flate2::read::GzDecoder::new(&bytes[..])
        .read_to_string(&mut text)
        .unwrap();
    let plans = parse_plans(&p, &text, "plans").unwrap().plans;
    let shown = shown_by_selection(&p, &plans, &features());
    assert_eq!(shown.len(), 20);
    assert!(distinct_lines(&p, &plans, &shown) >= 18);
}
