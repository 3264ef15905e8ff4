//! The warm start of a preference solve (`PreferredOutcome::warm_start`): the best candidate
//! improved by group moves where one plain solve follows, checked, within the bound, never
//! worse than the candidates it came from — and kept by the caller when the backend finds no
//! plan in a short limit.

use prefsched_cp::SolveParams;
use prefsched_model::{check, FeatureValue, Schedule};
use prefsched_plan::{
    best_start, solve_baseline, solve_preferred, start_cost, Baseline, ObjectiveTerms,
    PreferredOptions,
};
use prefsched_prefs::{Preference, Preferences, Selector, Template, Uncompiled};
use prefsched_testkit::{cpsat, instance};

fn low_stock_late() -> Preference {
    Preference {
        template: Template::Late(Selector::Feature {
            name: "low_stock".into(),
            value: FeatureValue::Bool(true),
        }),
        weight: 1,
        hard: false,
        origin: "low-stock tasks late".into(),
    }
}

fn params(d: f64) -> SolveParams {
    SolveParams {
        workers: 1,
        deterministic_limit: Some(d),
        ..SolveParams::default()
    }
}

#[test]
fn the_warm_start_is_checked_and_at_least_as_good_as_its_candidates() {
    let p = instance("t100-med-s1");
    let backend = cpsat();
    let b: Baseline = solve_baseline(&p, &backend, 1.2, &params(2.0)).unwrap();
    let prefs = [low_stock_late()];
    let bound = b.bound.bound;
    for polish in [false, true] {
        // A limit this short leaves CP-SAT on 100 tasks little or no search: the warm start
        // is what the solve had before it started.
        let options = PreferredOptions {
            params: params(0.001),
            hint: Some(b.starts.clone()),
            polish,
            ..PreferredOptions::default()
        };
        let out = solve_preferred(&p, &backend, &Uncompiled::new(&prefs), &b, &options).unwrap();
        let warm = out.warm_start.clone().expect("the baseline is a candidate");
        assert!(check(&p, &Schedule::from_starts(&p, &warm), Some(bound)).is_empty());
        let terms: &Preferences = &out.terms;
        let cost = |s: &[i64]| start_cost(&p, terms, bound, 1, s).expect("within the bound");
        let probes = terms.warm_starts();
        let candidates = std::iter::once(&b.starts).chain(&probes);
        let best = best_start(&p, terms, bound, 1, candidates).expect("a candidate");
        if polish {
            assert!(cost(&warm) <= cost(best));
            // Moving the low-stock tasks later is possible on this instance: the moves find it.
            assert!(
                cost(&warm) < cost(&b.starts),
                "no move improved the baseline"
            );
        } else {
            assert_eq!(&warm, best);
        }
    }
}
