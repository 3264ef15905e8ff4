//! Zero-size intervals in a no-overlap: empty, they overlap nothing, on both backends and in
//! the model's own check (`Model::violation`), even strictly inside another interval.

use prefsched_cp::{
    cpsat::CpSat, pumpkin::Pumpkin, Backend, Interval, LinearExpr, Model, SolveParams, Status,
};

fn backends() -> Vec<Box<dyn Backend>> {
    let cpsat = CpSat::load().unwrap_or_else(|e| panic!("CP-SAT is required: {e}"));
    vec![Box::new(cpsat), Box::new(Pumpkin)]
}

/// A bar [x, x + 10) with x fixed at 0, and zero-size intervals forced to `at`, inside it.
fn inside(at: &[i64]) -> (Model, Vec<prefsched_cp::IntVar>) {
    let mut m = Model::new();
    let bar = m.new_int(0, 0, "bar");
    let mut vars = vec![bar];
    let mut intervals = vec![Interval {
        start: bar,
        size: 10,
    }];
    for (k, &t) in at.iter().enumerate() {
        let v = m.new_int(t, t, format!("m{k}"));
        vars.push(v);
        intervals.push(Interval { start: v, size: 0 });
    }
    m.add_no_overlap(intervals);
    (m, vars)
}

#[test]
fn a_zero_size_interval_inside_another_is_feasible_on_both_backends() {
    // Two milestones at one instant inside the bar, one at its start, one at its end.
    let (m, vars) = inside(&[5, 5, 0, 10]);
    assert_eq!(m.violation(&[0, 5, 5, 0, 10]), None);
    for b in backends() {
        let r = b.solve(&m, &SolveParams::default()).unwrap();
        assert_eq!(r.status, Status::Optimal, "{}", b.name());
        let got: Vec<i64> = vars.iter().map(|&v| r.value(v)).collect();
        assert_eq!(got, [0, 5, 5, 0, 10], "{}", b.name());
    }
}

#[test]
fn positive_intervals_still_may_not_overlap_next_to_zero_size_ones() {
    // bar [0, 10) fixed, a second bar of 4 and a milestone: the second bar goes after the
    // first (minimising its start), the milestone is free at 3.
    let mut m = Model::new();
    let bar = m.new_int(0, 0, "bar");
    let other = m.new_int(0, 20, "other");
    let milestone = m.new_int(3, 3, "milestone");
    m.add_no_overlap(vec![
        Interval {
            start: bar,
            size: 10,
        },
        Interval {
            start: milestone,
            size: 0,
        },
        Interval {
            start: other,
            size: 4,
        },
    ]);
    m.minimize(LinearExpr::from(other));
    assert!(m.violation(&[0, 5, 3]).is_some(), "bars overlapping");
    assert_eq!(m.violation(&[0, 10, 3]), None);
    for b in backends() {
        let r = b.solve(&m, &SolveParams::default()).unwrap();
        assert_eq!(r.status, Status::Optimal, "{}", b.name());
        assert_eq!(
            (r.value(bar), r.value(other), r.value(milestone)),
            (0, 10, 3),
            "{}",
            b.name()
        );
    }
}

#[test]
fn a_no_overlap_of_zero_size_intervals_only_constrains_nothing() {
    let (m, _) = inside(&[]);
    assert_eq!(m.violation(&[0]), None);
    let mut m = Model::new();
    let a = m.new_int(2, 2, "a");
    let b = m.new_int(2, 2, "b");
    m.add_no_overlap(vec![
        Interval { start: a, size: 0 },
        Interval { start: b, size: 0 },
    ]);
    assert_eq!(m.violation(&[2, 2]), None);
    for backend in backends() {
        let r = backend.solve(&m, &SolveParams::default()).unwrap();
        assert_eq!(r.status, Status::Optimal, "{}", backend.name());
        assert_eq!((r.value(a), r.value(b)), (2, 2));
    }
}

#[test]
fn a_negative_size_is_still_malformed() {
    let mut m = Model::new();
    let a = m.new_int(0, 5, "a");
    let b = m.new_int(0, 5, "b");
    m.add_no_overlap(vec![
        Interval { start: a, size: -1 },
        Interval { start: b, size: 2 },
    ]);
    for backend in backends() {
        assert!(
            backend.solve(&m, &SolveParams::default()).is_err(),
            "{} accepted a negative size",
            backend.name()
        );
    }
}
