//! Property test of the group moves (`prefsched_plan::polish`): on random small instances,
//! from the greedy plan and for a random objective (one group early, late or together, or
//! another's tasks late, plus the makespan), a polished plan keeps the bound, passes the
//! independent checker, costs strictly less than its start, and is the same on every call,
//! with and without a donor plan (its groups' places as moves); the warm start of a solve is
//! never worse than the best candidate it was given.

use prefsched_model::{check, Problem, Schedule};
use prefsched_plan::{
    best_start, greedy_schedule, list_schedule, makespan, polish, ranked_starts, start_cost,
    task_groups, warm_start, ObjectiveTerms, PlanError, ScheduleModel,
};
use prefsched_testkit::random::{instances, to_problem};
use proptest::prelude::*;

/// λ of one group, computed on start times: its last end (early), Σ (H − s) (late), or its
/// span from first start to last end (together).
#[derive(Clone, Copy, Debug)]
enum Kind {
    Early,
    Late,
    Together,
}

struct GroupTerm {
    tasks: Vec<usize>,
    kind: Kind,
    horizon: i64,
    weight: i64,
}

impl ObjectiveTerms for GroupTerm {
    fn add_to(
        &self,
        _: &Problem,
        _: &mut ScheduleModel,
    ) -> Result<prefsched_cp::LinearExpr, PlanError> {
        unreachable!("only evaluated here")
    }
    fn evaluate(&self, p: &Problem, s: &[i64]) -> i64 {
        let end = |i: usize| s[i] + p.tasks[i].duration;
        let v = match self.kind {
            Kind::Early => self.tasks.iter().map(|&i| end(i)).max().unwrap_or(0),
            Kind::Late => self.tasks.iter().map(|&i| self.horizon - s[i]).sum(),
            Kind::Together => {
                let first = self.tasks.iter().map(|&i| s[i]).min().unwrap_or(0);
                let last = self.tasks.iter().map(|&i| end(i)).max().unwrap_or(0);
                last - first
            }
        };
        self.weight * v
    }
}

fn case() -> impl Strategy<Value = (Problem, usize, Kind, i64, i64)> {
    (
        instances(3, 10),
        0usize..8,
        prop_oneof![Just(Kind::Early), Just(Kind::Late), Just(Kind::Together)],
        1i64..=3,
        0i64..=20,
    )
        .prop_map(|((a, t, pairs), g, kind, w, slack)| {
            (to_problem(a, &t, &pairs), g, kind, w, slack)
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn polished_plans_are_valid_better_and_deterministic(
        (p, g, kind, weight, slack) in case()
    ) {
        let groups = task_groups(&p);
        prop_assume!(!groups.is_empty());
        let start = greedy_schedule(&p).starts(&p).expect("greedy plan");
        let bound = makespan(&p, &start) + slack;
        let terms = GroupTerm { tasks: groups[g % groups.len()].clone(), kind, horizon: bound, weight };
        let before = start_cost(&p, &terms, bound, 1, &start).expect("the greedy plan is within its bound");
        // A donor: the tasks in reverse index order, each as late as the bound allows (only
        // its order is lent, so it need not keep the bound itself).
        let n = p.tasks.len() as u64;
        let keys: Vec<u64> = (0..n).map(|i| n - i).collect();
        let donor = list_schedule(&p, &keys, true, Some(bound));
        for donors in [vec![], vec![donor.as_slice()]] {
            let out = polish(&p, &terms, bound, 1, &start, &donors);
            if let Some(s) = &out {
                let after = start_cost(&p, &terms, bound, 1, s);
                prop_assert!(after.is_some_and(|c| c < before), "{after:?} not below {before}");
                prop_assert!(check(&p, &Schedule::from_starts(&p, s), Some(bound)).is_empty());
            }
            prop_assert_eq!(&polish(&p, &terms, bound, 1, &start, &donors), &out);
        }
        // The warm start: the best candidate, or better.
        let candidates = [start.clone(), donor.clone()];
        let best = best_start(&p, &terms, bound, 1, &candidates).expect("a candidate within the bound");
        let warm = warm_start(&p, &terms, bound, 1, &candidates, true).expect("a warm start");
        let plain = warm_start(&p, &terms, bound, 1, &candidates, false).expect("a warm start");
        prop_assert_eq!(&plain, best);
        let warm_cost = start_cost(&p, &terms, bound, 1, &warm);
        prop_assert!(warm_cost <= start_cost(&p, &terms, bound, 1, best));
        // Several starts: never worse than the best candidate polished alone (with the
        // other as its donor), which is the first of the starts.
        let ranked = ranked_starts(&p, &terms, bound, 1, &candidates);
        let other = ranked.iter().find(|c| **c != best).map(|c| c.as_slice());
        let donors: Vec<&[i64]> = other.into_iter().collect();
        let single = polish(&p, &terms, bound, 1, best, &donors).unwrap_or_else(|| best.clone());
        prop_assert!(warm_cost <= start_cost(&p, &terms, bound, 1, &single), "{warm_cost:?} above one start's");
        prop_assert!(check(&p, &Schedule::from_starts(&p, &warm), Some(bound)).is_empty());
        let again = warm_start(&p, &terms, bound, 1, &candidates, true);
        prop_assert_eq!(again.as_ref(), Some(&warm));
    }
}
