//! Selection behaviour: order matters to the embedding and small shifts do not; every method
//! picks n distinct valid indices; the same seed picks the same plans with any thread count.

use prefsched_model::{parse_problem, Problem};
use prefsched_select::{
    coverage, distance, embed, node_labels, schedule_graph, select, Cost, Doc2VecConfig,
    EmbedConfig, Method, SelectConfig, SelectError, StageTimes,
};

/// One agent, `k` tasks of group a and `k` of group b, no precedences.
fn two_groups(k: usize) -> Problem {
    let mut tasks = Vec::new();
    for g in ["a", "b"] {
        for i in 0..k {
            tasks.push(format!(
                r#"{{"id": "{g}{i}", "agent": "h", "duration": {}, "features": {{"group": "{g}", "big": {}}}}}"#,
                5 + i,
                i % 2 == 0
            ));
        }
    }
    let text = format!(
        r#"{{"name": "two-groups", "agents": [{{"id": "h", "kind": "human"}}], "tasks": [{}]}}"#,
        tasks.join(",")
    );
    parse_problem(&text, "two-groups.json").unwrap()
}

/// Start times for tasks in `order`, back to back, with `gap(i)` idle time before the i-th.
fn sequence(p: &Problem, order: &[usize], gap: impl Fn(usize) -> i64) -> Vec<i64> {
    let mut starts = vec![0; p.tasks.len()];
    let mut t = 0;
    for (pos, &i) in order.iter().enumerate() {
        t += gap(pos);
        starts[i] = t;
        t += p.tasks[i].duration;
    }
    starts
}

/// A small pseudo-random stream for shuffles and shifts in tests.
fn lcg(state: &mut u64) -> u64 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    *state >> 33
}

/// One agent, `k` tasks in each of the groups `names`, no precedences.
fn groups(names: &[&str], k: usize) -> Problem {
    let mut tasks = Vec::new();
    for g in names {
        for i in 0..k {
            tasks.push(format!(
                r#"{{"id": "{g}{i}", "agent": "h", "duration": {}, "features": {{"group": "{g}"}}}}"#,
                5 + i
            ));
        }
    }
    let text = format!(
        r#"{{"name": "groups", "agents": [{{"id": "h", "kind": "human"}}], "tasks": [{}]}}"#,
        tasks.join(",")
    );
    parse_problem(&text, "groups.json").unwrap()
}

#[test]
fn group_order_embeds_far_apart_and_small_shifts_close() {
    let (names, k) = (["a", "b", "c", "d"], 8);
    let p = groups(&names, k);
    let perms: Vec<[usize; 4]> = {
        let mut v = Vec::new();
        for a in 0..4 {
            for b in 0..4 {
                for c in 0..4 {
                    for d in 0..4 {
                        let x = [a, b, c, d];
                        if (0..4).all(|i| x.contains(&i)) {
                            v.push(x);
                        }
                    }
                }
            }
        }
        v
    };
    // Five plans per order of the four groups, each with its own order inside the groups and
    // its own small idle gaps (a shift that keeps the order).
    let mut rng = 7u64;
    let (mut plans, mut kinds) = (Vec::new(), Vec::new());
    for (kind, perm) in perms.iter().enumerate() {
        for _ in 0..5 {
            let mut order = Vec::new();
            for &g in perm {
                let mut inner: Vec<usize> = (g * k..(g + 1) * k).collect();
                for i in (1..inner.len()).rev() {
                    inner.swap(i, (lcg(&mut rng) as usize) % (i + 1));
                }
                order.extend(inner);
            }
            let gaps: Vec<i64> = order.iter().map(|_| (lcg(&mut rng) % 3) as i64).collect();
            plans.push(sequence(&p, &order, |i| gaps[i]));
            kinds.push(kind);
        }
    }
    // The same plan shifted by small gaps has the same graph.
    let labels = node_labels(&p, &["group".to_string()]).unwrap();
    let all: Vec<usize> = (0..p.tasks.len()).collect();
    assert_eq!(
        schedule_graph(&p, &labels, &sequence(&p, &all, |i| (i % 2) as i64)),
        schedule_graph(&p, &labels, &sequence(&p, &all, |_| 0))
    );
    // A corpus this small and this repetitive needs more training than the defaults give
    // (down-sampling, threshold 1e-4 × 11,520 tokens ≈ 1, would keep about three tokens of a
    // document per epoch; and 10 epochs barely move the vectors from their random start).
    let mut cfg = EmbedConfig::new(vec!["group".to_string()]);
    cfg.doc2vec.sample = 0.0;
    cfg.doc2vec.epochs = 100;
    let e = embed(&p, &plans, &cfg, 42, &mut StageTimes::default()).unwrap();
    let reversed = |x: usize, y: usize| {
        let (a, b) = (perms[kinds[x]], perms[kinds[y]]);
        (0..4).all(|i| a[i] == b[3 - i])
    };
    let (mut same, mut far) = (Vec::new(), Vec::new());
    for i in 0..plans.len() {
        for j in i + 1..plans.len() {
            let d = distance(&e[i], &e[j]);
            if kinds[i] == kinds[j] {
                same.push(d);
            } else if reversed(i, j) {
                far.push(d);
            }
        }
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    assert!(
        mean(&far) > 2.0 * mean(&same),
        "same order {:.4}, reversed order {:.4}",
        mean(&same),
        mean(&far)
    );
    // Nearly every plan's nearest neighbour has its group order.
    let hits = (0..plans.len())
        .filter(|&i| {
            let nn = (0..plans.len())
                .filter(|&j| j != i)
                .min_by(|&x, &y| distance(&e[i], &e[x]).total_cmp(&distance(&e[i], &e[y])))
                .unwrap();
            kinds[nn] == kinds[i]
        })
        .count();
    assert!(hits * 10 >= plans.len() * 9, "{hits} of {}", plans.len());
}

fn random_plans(p: &Problem, count: usize, seed: u64) -> Vec<Vec<i64>> {
    let mut rng = seed;
    (0..count)
        .map(|_| {
            let mut order: Vec<usize> = (0..p.tasks.len()).collect();
            for i in (1..order.len()).rev() {
                order.swap(i, (lcg(&mut rng) as usize) % (i + 1));
            }
            let gaps: Vec<i64> = order.iter().map(|_| (lcg(&mut rng) % 2) as i64).collect();
            sequence(p, &order, |i| gaps[i])
        })
        .collect()
}

fn costs(p: &Problem, plans: &[Vec<i64>]) -> Vec<Cost> {
    plans
        .iter()
        .map(|s| Cost {
            cost: s
                .iter()
                .zip(&p.tasks)
                .map(|(s, t)| s + t.duration)
                .max()
                .unwrap(),
            tie: prefsched_select::end_sum(p, s),
        })
        .collect()
}

#[test]
fn every_method_picks_n_distinct_plans_and_the_same_ones_again() {
    let p = two_groups(5);
    let plans = random_plans(&p, 60, 3);
    let c = costs(&p, &plans);
    for method in [Method::Cluster, Method::Paper, Method::TopK, Method::Random] {
        let mut cfg = SelectConfig::new(vec!["group".into(), "big".into()]);
        cfg.n = 8;
        cfg.method = method;
        let s = select(&p, &plans, &c, &cfg).unwrap();
        let mut idx: Vec<usize> = s.chosen.iter().map(|c| c.plan).collect();
        assert_eq!(idx.len(), 8, "{method:?}");
        let again: Vec<usize> = select(&p, &plans, &c, &cfg)
            .unwrap()
            .chosen
            .iter()
            .map(|c| c.plan)
            .collect();
        assert_eq!(idx, again, "{method:?} is not deterministic");
        if let Some(a) = &s.assignment {
            assert_eq!(a.len(), plans.len());
            let total: usize = s.chosen.iter().map(|c| c.cluster_size).sum();
            assert_eq!(
                total,
                plans.len(),
                "{method:?}: groups cover every plan once"
            );
            for (k, ch) in s.chosen.iter().enumerate() {
                assert_eq!(a[ch.plan], k, "{method:?}: a shown plan stands for itself");
            }
        }
        idx.sort();
        idx.dedup();
        assert_eq!(idx.len(), 8, "{method:?} picked a plan twice");
        assert!(idx.iter().all(|&i| i < plans.len()));
        if method == Method::TopK {
            let worst_shown = s.chosen.iter().map(|x| c[x.plan]).max().unwrap();
            let unshown_best = (0..plans.len())
                .filter(|i| !idx.contains(i))
                .map(|i| c[i])
                .min()
                .unwrap();
            assert!(worst_shown <= unshown_best);
        }
        if method == Method::Cluster {
            let best = prefsched_select::best_plan(&c).unwrap();
            assert_eq!(s.chosen[0].plan, best, "cluster shows the best plan first");
        }
    }
    // Fewer plans than n: all of them.
    let mut cfg = SelectConfig::new(vec!["group".into()]);
    cfg.n = 100;
    let s = select(&p, &plans, &c, &cfg).unwrap();
    assert_eq!(s.chosen.len(), plans.len());
}

#[test]
fn thread_count_never_changes_the_embedding() {
    let p = two_groups(5);
    let plans = random_plans(&p, 40, 11);
    for shards in [1, 4] {
        let run = |threads| {
            let mut cfg = EmbedConfig::new(vec!["group".into()]);
            cfg.doc2vec = Doc2VecConfig {
                threads,
                shards,
                batch_docs: 3,
                ..Doc2VecConfig::default()
            };
            embed(&p, &plans, &cfg, 5, &mut StageTimes::default()).unwrap()
        };
        let one = run(1);
        assert_eq!(one, run(2), "shards {shards}");
        assert_eq!(one, run(3), "shards {shards}");
        assert_ne!(
            one,
            embed(
                &p,
                &plans,
                &EmbedConfig::new(vec!["group".into()]),
                6,
                &mut StageTimes::default()
            )
            .unwrap(),
            "another seed gives another embedding"
        );
    }
}

#[test]
fn unknown_feature_and_bad_plans_are_errors() {
    let p = two_groups(3);
    let plans = random_plans(&p, 5, 1);
    let c = costs(&p, &plans);
    let cfg = SelectConfig::new(vec!["colour".into()]);
    match select(&p, &plans, &c, &cfg) {
        Err(SelectError::UnknownFeature { name, known }) => {
            assert_eq!(name, "colour");
            assert!(known.contains(&"group".to_string()) && known.contains(&"agent".to_string()));
        }
        other => panic!("{other:?}"),
    }
    let cfg = SelectConfig::new(vec!["group".into()]);
    let mut bad = plans.clone();
    bad[2].pop();
    assert!(matches!(
        select(&p, &bad, &c, &cfg),
        Err(SelectError::BadPlan { index: 2, .. })
    ));
    assert!(select(&p, &plans, &c[..2], &cfg).is_err());
    let mut zero = cfg.clone();
    zero.n = 0;
    assert!(select(&p, &plans, &c, &zero).is_err());
}

#[test]
fn coverage_of_a_superset_is_at_least_as_high() {
    let p = two_groups(4);
    let plans = random_plans(&p, 30, 9);
    let values: Vec<Vec<i64>> = vec![
        plans.iter().map(|s| s[0]).collect(),
        plans.iter().map(|s| s[5]).collect(),
    ];
    let small = coverage(&values, &[1, 2, 3]);
    let big = coverage(&values, &[1, 2, 3, 10, 20]);
    assert!(big.mean_span >= small.mean_span);
    assert!(big.best10_share >= small.best10_share);
    assert_eq!(
        coverage(&values, &(0..30).collect::<Vec<_>>()).mean_span,
        1.0
    );
}
