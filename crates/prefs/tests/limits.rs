//! A grouping or an ordering over too many tasks is refused with a clear error, not built
//! (its pairs grow with the square of the tasks).

use prefsched_model::{parse_problem, FeatureValue};
use prefsched_prefs::{PrefError, Selector, Template, MAX_PAIRS};

#[test]
fn a_grouping_of_too_many_tasks_is_refused_and_one_within_the_limit_is_built() {
    // n tasks on one agent; all "big" below 600 tasks, every other one from 600 on.
    let problem = |n: usize| {
        let tasks: Vec<String> = (0..n)
            .map(|i| {
                format!(
                    r#"{{"id": "t{i}", "agent": "a", "duration": 1, "features": {{"big": {}}}}}"#,
                    i % 2 == 0 || n < 600
                )
            })
            .collect();
        let text = format!(
            r#"{{"agents": [{{"id": "a"}}], "tasks": [{}]}}"#,
            tasks.join(",")
        );
        parse_problem(&text, &format!("{n}.json")).unwrap()
    };
    let set = Selector::Feature {
        name: "big".into(),
        value: FeatureValue::Bool(true),
    };
    // 501 tasks grouped: 501·500 pairs, over the limit.
    let p = problem(501);
    match Template::Group(set.clone()).compile(&p, 1000) {
        Err(PrefError::TooManyPairs { pairs, .. }) => {
            assert_eq!(pairs, 501 * 500);
            assert!(pairs > MAX_PAIRS);
        }
        other => panic!("expected too many pairs, got {other:?}"),
    }
    let msg = Template::Group(set.clone())
        .compile(&p, 1000)
        .unwrap_err()
        .to_string();
    assert!(msg.contains("name fewer tasks"), "{msg}");
    // 500 tasks: within it.
    let p = problem(500);
    assert!(Template::Group(set.clone()).compile(&p, 1000).is_ok());
    // An ordering counts before × after.
    let p = problem(1200);
    let other = Selector::Feature {
        name: "big".into(),
        value: FeatureValue::Bool(false),
    };
    assert!(matches!(
        Template::Precede {
            before: set,
            after: other
        }
        .compile(&p, 1000),
        Err(PrefError::TooManyPairs { pairs: 360_000, .. })
    ));
}

#[test]
fn a_penalty_past_64_bits_saturates_instead_of_wrapping() {
    use prefsched_prefs::Expr;
    let big = 1_000_000_000_000_000_i64; // MAX_TIME: the latest a plan read from a file may end
    let starts = vec![big; 12];
    let durations = vec![0; 12];
    // Twelve gaps of 1e15 and a scale of 1e6: 1.2e22, far past i64.
    let e = Expr::Scale(
        1_000_000,
        Box::new(Expr::Sum((0..12).map(Expr::Start).collect())),
    );
    assert_eq!(e.evaluate(&durations, &starts), i64::MAX);
    // Within range it is exact.
    let small = Expr::Sum((0..12).map(Expr::Start).collect());
    assert_eq!(small.evaluate(&durations, &[5; 12]), 60);
}
