//! The round view's charts: Gantt charts of shown plans (drawn by `prefsched-render`) and the
//! scatter of every plan against the shown ones over two chosen axes (the paper's Fig. 4).

use std::collections::BTreeSet;

use prefsched_model::{Problem, Schedule};
use prefsched_render::{scatter_svg, svg_gantt_to, ColorKey, ScatterSeries};

/// A quantity of a plan that the scatter can put on an axis.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum Axis {
    /// The makespan.
    Makespan,
    /// The penalty λ of the active preference with this index (0-based).
    Pref(usize),
    /// The latest end of the tasks with `feature = value`.
    LastEnd(String, String),
    /// The mean start of the tasks with `feature = value` (rounded down).
    MeanStart(String, String),
}

impl Axis {
    /// The form value: `makespan`, `pref:N`, `end:FEATURE=VALUE`, `start:FEATURE=VALUE`.
    pub(crate) fn key(&self) -> String {
        match self {
            Axis::Makespan => "makespan".into(),
            Axis::Pref(i) => format!("pref:{i}"),
            Axis::LastEnd(f, v) => format!("end:{f}={v}"),
            Axis::MeanStart(f, v) => format!("start:{f}={v}"),
        }
    }

    /// Parse a form value; `None` for anything else (the caller falls back to a default).
    pub(crate) fn parse(s: &str) -> Option<Axis> {
        if s == "makespan" {
            return Some(Axis::Makespan);
        }
        if let Some(n) = s.strip_prefix("pref:") {
            return n.parse().ok().map(Axis::Pref);
        }
        let (kind, rest) = s.split_once(':')?;
        let (f, v) = rest.split_once('=')?;
        match kind {
            "end" => Some(Axis::LastEnd(f.into(), v.into())),
            "start" => Some(Axis::MeanStart(f.into(), v.into())),
            _ => None,
        }
    }

    /// The axis label, with preference labels from `prefs`.
    pub(crate) fn label(&self, prefs: &[String]) -> String {
        match self {
            Axis::Makespan => "makespan".into(),
            Axis::Pref(i) => match prefs.get(*i) {
                Some(p) => format!("penalty of P{}: {p}", i + 1),
                None => format!("penalty of P{}", i + 1),
            },
            Axis::LastEnd(f, v) => format!("last end of {f} = {v}"),
            Axis::MeanStart(f, v) => format!("mean start of {f} = {v}"),
        }
    }

    /// Every axis this problem and `n_prefs` preferences offer.
    pub(crate) fn all(problem: &Problem, n_prefs: usize) -> Vec<Axis> {
        let mut out = vec![Axis::Makespan];
        out.extend((0..n_prefs).map(Axis::Pref));
        let mut pairs = BTreeSet::new();
        for t in &problem.tasks {
            for (f, v) in &t.features {
                pairs.insert((f.clone(), v.to_string()));
            }
        }
        for (f, v) in &pairs {
            out.push(Axis::LastEnd(f.clone(), v.clone()));
        }
        for (f, v) in pairs {
            out.push(Axis::MeanStart(f, v));
        }
        out
    }

    /// The value on a plan (`starts` in task order, `penalties` one per preference); `None`
    /// when the axis does not apply (no such preference, no such tasks).
    pub(crate) fn value(
        &self,
        problem: &Problem,
        starts: &[i64],
        penalties: &[i64],
    ) -> Option<f64> {
        // (start, end) of the tasks with feature f = v.
        let tasks = |f: &str, v: &str| -> Vec<(i64, i64)> {
            problem
                .tasks
                .iter()
                .zip(starts)
                .filter(|(t, _)| t.features.get(f).is_some_and(|x| x.to_string() == v))
                .map(|(t, &s)| (s, s + t.duration))
                .collect()
        };
        match self {
            Axis::Makespan => problem
                .tasks
                .iter()
                .zip(starts)
                .map(|(t, s)| s + t.duration)
                .max()
                .map(|m| m as f64),
            Axis::Pref(i) => penalties.get(*i).map(|&p| p as f64),
            Axis::LastEnd(f, v) => tasks(f, v).iter().map(|&(_, e)| e).max().map(|m| m as f64),
            Axis::MeanStart(f, v) => {
                let ts = tasks(f, v);
                let sum: i64 = ts.iter().map(|&(s, _)| s).sum();
                (!ts.is_empty()).then(|| sum.div_euclid(ts.len() as i64) as f64)
            }
        }
    }
}

/// The default axes: the first two preferences, or makespan against the first preference, or
/// makespan against the latest end of the first feature value.
pub(crate) fn default_axes(problem: &Problem, n_prefs: usize) -> (Axis, Axis) {
    match n_prefs {
        0 => {
            let all = Axis::all(problem, 0);
            let y = all.get(1).cloned().unwrap_or(Axis::Makespan);
            (Axis::Makespan, y)
        }
        1 => (Axis::Makespan, Axis::Pref(0)),
        _ => (Axis::Pref(0), Axis::Pref(1)),
    }
}

/// An inline SVG Gantt chart of one plan; its time axis runs to `span` (at least the makespan),
/// so that the charts of one round share a scale.
pub(crate) fn gantt(
    problem: &Problem,
    starts: &[i64],
    key: &ColorKey,
    title: &str,
    span: i64,
) -> String {
    svg_gantt_to(
        problem,
        &Schedule::from_starts(problem, starts),
        key,
        title,
        span,
    )
}

/// One plan for the scatter: its start times and penalties.
pub(crate) struct Point<'a> {
    pub(crate) starts: &'a [i64],
    pub(crate) penalties: &'a [i64],
}

/// The scatter of every plan (grey) and the shown plans (marked), and the picked one if any.
pub(crate) fn scatter(
    problem: &Problem,
    prefs: &[String],
    all: &[Point<'_>],
    shown: &[Point<'_>],
    chosen: Option<&Point<'_>>,
    x: &Axis,
    y: &Axis,
) -> String {
    let points = |plans: &[&Point<'_>]| -> Vec<(f64, f64)> {
        plans
            .iter()
            .filter_map(|p| {
                Some((
                    x.value(problem, p.starts, p.penalties)?,
                    y.value(problem, p.starts, p.penalties)?,
                ))
            })
            .collect()
    };
    let mut series = vec![
        ScatterSeries::new("all plans", points(&all.iter().collect::<Vec<_>>())),
        ScatterSeries::new("shown", points(&shown.iter().collect::<Vec<_>>())),
    ];
    if let Some(c) = chosen {
        series.push(ScatterSeries::new("picked", points(&[c])));
    }
    scatter_svg(
        "Plans of this round",
        &x.label(prefs),
        &y.label(prefs),
        &series,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use prefsched_model::parse_problem;

    fn problem() -> Problem {
        parse_problem(prefsched_session::CASE_STUDY_JSON, "case-study.json").unwrap()
    }

    #[test]
    fn axis_keys_round_trip() {
        let p = problem();
        let all = Axis::all(&p, 2);
        assert!(all.contains(&Axis::Pref(1)));
        assert!(all.contains(&Axis::LastEnd("assembly".into(), "red".into())));
        assert!(all.contains(&Axis::MeanStart("low_stock".into(), "true".into())));
        for a in all {
            assert_eq!(Axis::parse(&a.key()), Some(a));
        }
        for bad in ["", "pref:x", "end:assembly", "size:a=b", "makespan2"] {
            assert_eq!(Axis::parse(bad), None, "{bad}");
        }
    }

    #[test]
    fn axis_values_on_a_plan() {
        let p = Problem {
            name: "t".into(),
            agents: vec![],
            tasks: vec![],
            htn: None,
            precedences: vec![],
            precedence_count_full: 0,
            vocabulary: Default::default(),
        };
        assert_eq!(Axis::Makespan.value(&p, &[], &[]), None);
        let p = problem();
        let starts: Vec<i64> = (0..p.tasks.len() as i64).map(|i| i * 10).collect();
        let makespan = p
            .tasks
            .iter()
            .zip(&starts)
            .map(|(t, s)| s + t.duration)
            .max()
            .unwrap();
        assert_eq!(
            Axis::Makespan.value(&p, &starts, &[]),
            Some(makespan as f64)
        );
        assert_eq!(Axis::Pref(1).value(&p, &starts, &[4, 9]), Some(9.0));
        assert_eq!(Axis::Pref(2).value(&p, &starts, &[4, 9]), None);
        let red: Vec<usize> = (0..p.tasks.len())
            .filter(|&i| p.tasks[i].features["assembly"].to_string() == "red")
            .collect();
        let last = red.iter().map(|&i| starts[i] + p.tasks[i].duration).max();
        let end = Axis::LastEnd("assembly".into(), "red".into());
        assert_eq!(end.value(&p, &starts, &[]), last.map(|v| v as f64));
        let mean = red.iter().map(|&i| starts[i]).sum::<i64>() / red.len() as i64;
        let start = Axis::MeanStart("assembly".into(), "red".into());
        assert_eq!(start.value(&p, &starts, &[]), Some(mean as f64));
        let none = Axis::MeanStart("assembly".into(), "purple".into());
        assert_eq!(none.value(&p, &starts, &[]), None);
    }

    #[test]
    fn scatter_marks_shown_and_picked_plans() {
        let p = problem();
        let a: Vec<i64> = vec![0; p.tasks.len()];
        let b: Vec<i64> = vec![5; p.tasks.len()];
        let all = [
            Point {
                starts: &a,
                penalties: &[1],
            },
            Point {
                starts: &b,
                penalties: &[2],
            },
        ];
        let shown = [Point {
            starts: &b,
            penalties: &[2],
        }];
        let svg = scatter(
            &p,
            &["red early".into()],
            &all,
            &shown,
            Some(&shown[0]),
            &Axis::Makespan,
            &Axis::Pref(0),
        );
        assert!(svg.contains("all plans (2)"), "{svg}");
        assert!(svg.contains("shown (1)"));
        assert!(svg.contains("picked (1)"));
        assert!(svg.contains("penalty of P1: red early"));
    }
}
