//! Algorithm 1 on small instances: every plan is valid within the bound, runs are reproducible
//! with deterministic limits, and a stop request keeps what was found.

use std::time::Duration;

use prefsched_cp::{Backend, StopToken};
use prefsched_model::{check, Problem, Schedule};
use prefsched_plan::{
    diverse, makespan_bound, DiverseConfig, DiverseOutcome, Limit, NoTerms, Progress, RoundStart,
};
use prefsched_testkit::{instance as problem, per_backend};

fn config(k: usize, start: RoundStart) -> DiverseConfig {
    DiverseConfig {
        k,
        round_limit: Limit::Deterministic(0.1),
        seed_limit: Limit::Deterministic(20.0),
        start,
        ..DiverseConfig::default()
    }
}

fn run(p: &Problem, b: &dyn Backend, c: &DiverseConfig) -> DiverseOutcome {
    diverse(p, b, c, &NoTerms, &mut |_| {}).unwrap()
}

/// Every plan valid and within the bound, Π_all without duplicates, Π_b ⊆ Π_all distinct;
/// with `every_round`, each round added a plan to Π_b.
fn assert_valid(p: &Problem, out: &DiverseOutcome, k: usize, every_round: bool, who: &str) {
    assert_eq!(out.bound, makespan_bound(1.2, out.t_opt));
    assert_eq!(out.rounds.len(), k + 1, "{who}");
    let mut seen = std::collections::HashSet::new();
    for plan in out.all.iter().chain(&out.best) {
        let s: Schedule = plan.schedule(p);
        let v = check(p, &s, Some(out.bound));
        assert!(v.is_empty(), "{who}: {v:?}");
        assert_eq!(s.makespan, plan.makespan);
    }
    for plan in &out.all {
        assert!(
            seen.insert(plan.starts.clone()),
            "{who}: Π_all has a duplicate"
        );
    }
    // Π_b: distinct, and every round added its best plan.
    let distinct: std::collections::HashSet<_> =
        out.best.iter().map(|p| p.starts.clone()).collect();
    assert_eq!(distinct.len(), out.best.len(), "{who}");
    if every_round {
        assert_eq!(out.best.len(), k + 1, "{who}: a round without a plan");
    }
    for b in &out.best {
        assert!(seen.contains(&b.starts), "{who}: Π_b ⊆ Π_all");
    }
}

per_backend! {
    fn every_plan_is_valid_within_the_bound(b) {
        for (name, starts) in [
            (
                "case-study",
                &[RoundStart::FarHint, RoundStart::HintLast, RoundStart::Paper][..],
            ),
            ("t50-low-s1", &[RoundStart::FarHint][..]),
            ("t50-high-s2", &[RoundStart::FarHint][..]),
        ] {
            let p = problem(name);
            for &start in starts {
                let t = std::time::Instant::now();
                let out = run(&p, b, &config(3, start));
                eprintln!(
                    "{name} {} {start:?}: {:.1}s",
                    b.name(),
                    t.elapsed().as_secs_f64()
                );
                // The paper's rounds may come back empty; the warm-started ones may not.
                let every_round = start != RoundStart::Paper;
                assert_valid(
                    &p,
                    &out,
                    3,
                    every_round,
                    &format!("{name} {} {start:?}", b.name()),
                );
                if name == "case-study" {
                    assert_eq!(out.t_opt, 217);
                }
                // Rounds make the plan set more diverse than the seed plan alone.
                assert!(out.rounds.last().unwrap().best_l1 > 0.0);
            }
        }
    }

    fn same_seed_and_deterministic_limits_give_the_same_plans(b) {
        let p = problem("t50-low-s2");
        let c = config(3, RoundStart::FarHint);
        let first = run(&p, b, &c);
        let second = run(&p, b, &c);
        assert_eq!(first.best, second.best, "{}", b.name());
        assert_eq!(first.all, second.all, "{}", b.name());
        let other_seed = run(&p, b, &DiverseConfig { seed: 7, ..c.clone() });
        assert_valid(&p, &other_seed, 3, true, b.name());
        // With two workers too (CP-SAT interleaves its workers under a deterministic limit).
        let two = DiverseConfig { workers: 2, ..c };
        let first = run(&p, b, &two);
        assert_eq!(first.all, run(&p, b, &two).all, "{}, 2 workers", b.name());
    }

    fn a_stop_request_ends_the_round_and_keeps_the_plans(b) {
        let p = problem("t100-low-s1");
        // Stop during round 1, whose wall limit (60 s) would otherwise hold the test.
        let stop = StopToken::new();
        let c = DiverseConfig {
            k: 10,
            round_limit: Limit::Wall(Duration::from_secs(60)),
            stop: Some(stop.clone()),
            ..DiverseConfig::default()
        };
        let mut stopper: Option<std::thread::JoinHandle<()>> = None;
        let mut on_progress = |ev: Progress| {
            if let Progress::RoundStarted { round: 1, .. } = ev {
                let s = stop.clone();
                stopper = Some(std::thread::spawn(move || {
                    // Long enough for the round's warm start even on a loaded machine.
                    std::thread::sleep(Duration::from_millis(1500));
                    s.stop();
                }));
            }
        };
        let out = diverse(&p, b, &c, &NoTerms, &mut on_progress).unwrap();
        stopper.unwrap().join().unwrap();
        assert!(out.stopped, "{}", b.name());
        // The seed solve and round 1 ran; round 1 was interrupted and its plan kept.
        assert_eq!(out.rounds.len(), 2, "{}", b.name());
        assert!(out.rounds[1].stopped, "{}", b.name());
        assert_eq!(out.best.len(), 2, "{}", b.name());
        for plan in &out.all {
            assert!(check(&p, &plan.schedule(&p), Some(out.bound)).is_empty());
        }
    }
}
