//! Scale-free weights keep their meaning, and conflicting hard preferences are reported as a
//! minimal set with the smallest α.
//!
//! On the case study (bound ⌊1.2·217⌋ = 260), "red early" ranges over ~100 time units and
//! "inspections grouped" over ~1,300 summed gaps: under the paper's raw Σ w·λ the grouping
//! drowns red; scale-free, equal weights balance them and a larger weight shifts the balance.

use prefsched_cp::SolveParams;
use prefsched_model::FeatureValue;
use prefsched_plan::{solve_baseline, solve_preferred, Baseline, PreferredOptions};
use prefsched_prefs::conflict::{check_hard, HardCheck};
use prefsched_prefs::{Preference, Preferences, ScaleSource, Selector, Template, Uncompiled};
use prefsched_testkit::{case_study, cpsat};

fn feature(name: &str, value: FeatureValue) -> Selector {
    Selector::Feature {
        name: name.into(),
        value,
    }
}

fn red_early(weight: i64) -> Preference {
    Preference {
        template: Template::Early(feature("assembly", FeatureValue::Str("red".into()))),
        weight,
        hard: false,
        origin: "red early".into(),
    }
}

fn inspections_grouped(weight: i64) -> Preference {
    Preference {
        template: Template::Group(feature("inspection", FeatureValue::Bool(true))),
        weight,
        hard: false,
        origin: "inspections grouped".into(),
    }
}

fn deadline(value: &str, time: i64) -> Preference {
    Preference {
        template: Template::Deadline {
            tasks: feature("assembly", FeatureValue::Str(value.into())),
            time,
        },
        weight: 1,
        hard: true,
        origin: format!("the {value} assembly must be done by {time}"),
    }
}

fn params(d: f64) -> SolveParams {
    SolveParams {
        deterministic_limit: Some(d),
        ..SolveParams::default()
    }
}

fn baseline() -> Baseline {
    let b = solve_baseline(&case_study(), &cpsat(), 1.2, &params(5.0)).unwrap();
    assert_eq!(b.bound.bound, 260);
    b
}

/// Solve `prefs` (scale-free or raw) and return the compiled terms and the plan.
fn solve(prefs: &[Preference], raw: bool, b: &Baseline) -> (Preferences, Vec<i64>) {
    let p = case_study();
    let terms = if raw {
        Uncompiled::raw(prefs)
    } else {
        Uncompiled::new(prefs)
    };
    let options = PreferredOptions {
        params: params(4.0),
        ..PreferredOptions::default()
    };
    let out = solve_preferred(&p, &cpsat(), &terms, b, &options).unwrap();
    (out.terms, out.starts.expect("a plan"))
}

#[test]
fn scales_are_measured_against_the_bound_and_the_baseline() {
    let b = baseline();
    let (terms, _) = solve(&[red_early(1), inspections_grouped(1)], false, &b);
    let p = case_study();
    let base = Preferences::compile(&p, &[red_early(1), inspections_grouped(1)], 260)
        .unwrap()
        .values(&b.starts);
    for (k, s) in terms.scales.iter().enumerate() {
        let s = s.expect("soft preferences have a scale");
        assert_eq!(s.baseline, base[k], "0 % is the baseline's value");
        assert!(s.best <= s.baseline);
        assert_ne!(s.source, ScaleSource::Estimated);
    }
    // Red's best within 260 is its critical path from time 0 (proven by the probe).
    let red = terms.scales[0].unwrap();
    assert_eq!((red.best, red.source), (79, ScaleSource::Proven));
    // Coefficients are weight over span, in integers: c_red/c_group ≈ R_group/R_red.
    let (cr, cg) = (terms.coefficients[0] as f64, terms.coefficients[1] as f64);
    let (rr, rg) = (
        terms.scales[0].unwrap().span() as f64,
        terms.scales[1].unwrap().span() as f64,
    );
    assert!(
        (cr / cg - rg / rr).abs() / (rg / rr) < 0.01,
        "{cr}/{cg} vs {rg}/{rr}"
    );
}

#[test]
fn equal_weights_balance_where_raw_weights_drown_one() {
    let b = baseline();
    let prefs = [red_early(1), inspections_grouped(1)];
    let (scaled, s) = solve(&prefs, false, &b);
    let sat = scaled.satisfaction(&s);
    let (red, group) = (sat[0].unwrap(), sat[1].unwrap());
    eprintln!("scale-free: red {red:.2}, grouping {group:.2}");
    assert!(
        red >= 0.6 && group >= 0.6,
        "balanced: red {red:.2}, grouping {group:.2}"
    );
    assert!(
        (red - group).abs() <= 0.3,
        "neither drowns: {red:.2} vs {group:.2}"
    );
    // The paper's raw sum on the same pair: the grouping's units drown red.
    let (raw, s_raw) = solve(&prefs, true, &b);
    let on_raw = scaled.satisfaction(&s_raw);
    eprintln!(
        "raw: red {:.2}, grouping {:.2}",
        on_raw[0].unwrap(),
        on_raw[1].unwrap()
    );
    assert!(raw.scales.iter().all(Option::is_none));
    assert!(
        scaled.scale_free_cost(&s) < scaled.scale_free_cost(&s_raw),
        "the scale-free solve is the better balance"
    );
}

#[test]
fn a_larger_weight_shifts_the_balance_towards_it() {
    let b = baseline();
    let (even, s1) = solve(&[red_early(1), inspections_grouped(1)], false, &b);
    let (red_heavy, s3) = solve(&[red_early(3), inspections_grouped(1)], false, &b);
    let r1 = even.satisfaction(&s1)[0].unwrap();
    let r3 = red_heavy.satisfaction(&s3)[0].unwrap();
    eprintln!("red at weight 1: {r1:.2}, at weight 3: {r3:.2}");
    assert!(r3 >= r1, "weight 3 keeps red at least as well met");
    assert!(r3 >= 0.8, "red at weight 3 is mostly met: {r3:.2}");
}

#[test]
fn two_deadlines_that_cannot_both_hold_are_a_minimal_pair() {
    let p = case_study();
    let b = baseline();
    // Each holds alone within 260; together they do not (the same agents are needed early).
    let prefs = [red_early(1), deadline("red", 80), deadline("blue", 120)];
    let compiled = Preferences::compile(&p, &prefs, 260).unwrap();
    let HardCheck::Conflict(c) =
        check_hard(&p, &cpsat(), &compiled, &b.bound, &params(5.0)).unwrap()
    else {
        panic!("a conflict")
    };
    assert_eq!(
        c.members,
        vec![1, 2],
        "the two deadlines, not the soft preference"
    );
    assert!(c.minimal);
    assert!(c.no_alpha, "absolute deadlines: no makespan bound helps");
    let words = c.describe(&prefs, &[], 260);
    assert!(
        words.contains("“the red assembly must be done by 80”"),
        "{words}"
    );
    assert!(
        words.contains("“the blue assembly must be done by 120”"),
        "{words}"
    );
    for alone in [&prefs[1], &prefs[2]] {
        let one = Preferences::compile(&p, std::slice::from_ref(alone), 260).unwrap();
        assert_eq!(
            check_hard(&p, &cpsat(), &one, &b.bound, &params(5.0)).unwrap(),
            HardCheck::Feasible
        );
    }
}

#[test]
fn a_release_that_needs_a_longer_makespan_gets_the_smallest_alpha() {
    let p = case_study();
    let b = baseline();
    let late_red = Preference {
        template: Template::Release {
            tasks: feature("assembly", FeatureValue::Str("red".into())),
            time: 200,
        },
        weight: 1,
        hard: true,
        origin: "no red task before 200".into(),
    };
    let compiled = Preferences::compile(&p, std::slice::from_ref(&late_red), 260).unwrap();
    let HardCheck::Conflict(c) =
        check_hard(&p, &cpsat(), &compiled, &b.bound, &params(5.0)).unwrap()
    else {
        panic!("red's chain is 79 long: it cannot start at 200 and end by 260")
    };
    let need = c.needs_makespan.expect("some makespan allows it");
    assert!(need > 260, "needs {need}");
    let alpha = c.smallest_alpha.unwrap();
    assert!(prefsched_plan::makespan_bound(alpha, 217) >= need);
    assert!(prefsched_plan::makespan_bound(alpha - 0.01, 217) < need);
    assert!(!c.no_alpha);
    assert!(c
        .describe(std::slice::from_ref(&late_red), &[], 260)
        .contains(&format!("{alpha:.2}")));
}

#[test]
fn a_plan_that_beats_a_probe_settles_the_best_so_that_none_reads_above_100() {
    let p = case_study();
    let b = baseline();
    let prefs = [red_early(1), inspections_grouped(1)];
    let (terms, plan) = solve(&prefs, false, &b);
    let values = terms.values(&plan);
    // A best that a plan beats (as a short probe's can be): lowered to that plan's value,
    // counted as found over the plans, and the coefficients follow the new range.
    let mut scales = terms.scales.clone();
    let mut high = scales[1].unwrap();
    high.best = values[1] + 10;
    scales[1] = Some(high);
    let loose = Preferences::compile(&p, &prefs, 260)
        .unwrap()
        .with_scales(scales);
    assert!(loose.satisfaction(&plan)[1].unwrap() > 1.0);
    let settled = loose.settled(&[loose.values(&b.starts), loose.values(&plan)]);
    let s = settled.scales[1].unwrap();
    assert_eq!((s.best, s.source), (values[1], ScaleSource::Plans));
    assert_eq!(settled.satisfaction(&plan)[1], Some(1.0));
    assert_eq!(
        settled.scales[0], loose.scales[0],
        "red's best was not beaten"
    );
    // The weights follow the new range: c_red/c_group = R_group/R_red, with R_group wider by
    // the 10 the best came down.
    let (cr, cg) = (
        settled.coefficients[0] as f64,
        settled.coefficients[1] as f64,
    );
    let (rr, rg) = (
        settled.scales[0].unwrap().span() as f64,
        settled.scales[1].unwrap().span() as f64,
    );
    assert_eq!(rg, loose.scales[1].unwrap().span() as f64 + 10.0);
    assert!(
        (cr / cg - rg / rr).abs() / (rg / rr) < 0.01,
        "{cr}/{cg} vs {rg}/{rr}"
    );
    // Nothing to settle: the same scales.
    assert_eq!(
        settled.settled(&[settled.values(&plan)]).scales,
        settled.scales
    );
}
