//! For every template, the lowered penalty equals the directly evaluated one: on arbitrary
//! fixed schedules, and on the schedules the solvers return when they optimise it.

mod common;
use common::case_study;

use std::time::Duration;

use prefsched_cp::{Backend, LinearExpr, SolveParams};
use prefsched_model::FeatureValue;
use prefsched_plan::{list_schedule, ObjectiveTerms, ScheduleModel, SplitMix64};
use prefsched_prefs::{Preference, Preferences, Selector, Template};
use prefsched_testkit::{cpsat, per_backend};

fn feature(name: &str, value: FeatureValue) -> Selector {
    Selector::Feature {
        name: name.into(),
        value,
    }
}

fn templates() -> Vec<Template> {
    let red = || feature("assembly", FeatureValue::Str("red".into()));
    vec![
        Template::Early(red()),
        Template::Late(feature("low_stock", FeatureValue::Bool(true))),
        Template::Group(feature("inspection", FeatureValue::Bool(true))),
        Template::Precede {
            before: feature("assembly", FeatureValue::Str("green".into())),
            after: feature("assembly", FeatureValue::Str("blue".into())),
        },
        Template::Avoid {
            tasks: Selector::Agent("human".into()),
            from: 100,
            to: 120,
        },
        Template::Deadline {
            tasks: feature("assembly", FeatureValue::Str("orange".into())),
            time: 150,
        },
        Template::Release {
            tasks: feature("low_stock", FeatureValue::Bool(true)),
            time: 60,
        },
    ]
}

fn soft(t: Template) -> Preference {
    Preference {
        template: t,
        weight: 1,
        hard: false,
        origin: "test".into(),
    }
}

per_backend! {
    fn lowering_equals_evaluation_on_fixed_schedules(b) {
        let p = case_study();
        let mut rng = SplitMix64(11);
        let prefs: Vec<Preference> = templates().into_iter().map(soft).collect();
        for round in 0..6 {
            let keys: Vec<u64> = (0..p.tasks.len()).map(|_| rng.next_u64()).collect();
            let starts = list_schedule(&p, &keys, round % 2 == 1, None);
            let bound = starts
                .iter()
                .zip(&p.tasks)
                .map(|(s, t)| s + t.duration)
                .max()
                .unwrap();
            for pref in &prefs {
                let compiled = Preferences::compile(&p, std::slice::from_ref(pref), bound).unwrap();
                let mut sm = ScheduleModel::new(&p, Some(bound));
                let lambda: LinearExpr = compiled.add_to(&p, &mut sm).unwrap();
                for (v, s) in sm.starts.clone().into_iter().zip(&starts) {
                    sm.model.add_linear(v, *s, *s);
                }
                let r = b.solve(&sm.model, &SolveParams::default()).unwrap();
                assert!(r.status.has_solution(), "{:?} {}", pref.template, b.name());
                assert_eq!(
                    prefsched_cp::eval(&lambda, &r.values),
                    compiled.evaluate(&p, &starts),
                    "{:?} on {}",
                    pref.template,
                    b.name()
                );
            }
        }
    }

    fn solver_reported_penalty_equals_evaluated_when_optimising(b) {
        let p = case_study();
        for t in templates() {
            let compiled = Preferences::compile(&p, &[soft(t.clone())], 260).unwrap();
            let (starts, reported) =
                common::solve_checked(&p, &compiled, b, Duration::from_secs(2));
            assert_eq!(
                reported,
                compiled.evaluate(&p, &starts),
                "{t:?} {}",
                b.name()
            );
        }
    }
}

#[test]
fn hard_preferences_are_met() {
    let p = case_study();
    let cpsat = cpsat();
    let deadline = Template::Deadline {
        tasks: feature("assembly", FeatureValue::Str("orange".into())),
        time: 150,
    };
    let hard = Preference {
        hard: true,
        ..soft(deadline)
    };
    let compiled = Preferences::compile(&p, &[hard], 260).unwrap();
    let mut sm = ScheduleModel::new(&p, Some(260));
    let _ = compiled.add_to(&p, &mut sm).unwrap();
    sm.model.minimize(sm.makespan);
    let r = cpsat.solve(&sm.model, &SolveParams::default()).unwrap();
    let starts = sm.starts_of(&r.values);
    assert_eq!(
        compiled.values(&starts),
        vec![0],
        "no orange task ends after 150"
    );
}

#[test]
fn bad_selectors_say_what_the_problem_has() {
    let p = case_study();
    let err = Preferences::compile(
        &p,
        &[soft(Template::Early(feature(
            "colour",
            FeatureValue::Str("red".into()),
        )))],
        260,
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("colour") && err.contains("assembly"), "{err}");
    let err = Preferences::compile(
        &p,
        &[soft(Template::Early(feature(
            "assembly",
            FeatureValue::Str("purple".into()),
        )))],
        260,
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("no task has assembly = purple"), "{err}");
    let err = Preferences::compile(
        &p,
        &[soft(Template::Early(Selector::Agent("robot9".into())))],
        260,
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("robot9") && err.contains("human"), "{err}");
}

#[test]
fn hard_violations_are_reported_on_schedules_that_break_them() {
    let p = case_study();
    let deadline = Template::Deadline {
        tasks: feature("assembly", FeatureValue::Str("orange".into())),
        time: 150,
    };
    let hard = Preference {
        hard: true,
        ..soft(deadline.clone())
    };
    let compiled = Preferences::compile(&p, &[hard], 260).unwrap();
    // Every task as late as a backward list schedule puts it: orange ends far after 150.
    let keys: Vec<u64> = (0..p.tasks.len() as u64).collect();
    let late = list_schedule(&p, &keys, true, Some(260));
    assert!(compiled.values(&late)[0] > 0);
    let v = compiled.violations(&p, &late);
    assert_eq!(v.len(), 1, "{v:?}");
    assert!(v[0].contains("must be 0"));
    // A soft preference is never a violation.
    let soft_only = Preferences::compile(&p, &[soft(deadline)], 260).unwrap();
    assert!(soft_only.violations(&p, &late).is_empty());
}
