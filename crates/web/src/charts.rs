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
    /// The active preference with this index (0-based): its satisfaction in percent (100 =
    /// its best within the bound, 0 = as with no preference), or its penalty λ where it has no
    /// scale (a hard preference, raw weighting).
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

    /// The axis label, with the preferences' names from `prefs`.
    pub(crate) fn label(&self, prefs: &[PrefName]) -> String {
        match self {
            Axis::Makespan => "makespan".into(),
            Axis::Pref(i) => match prefs.get(*i) {
                Some(p) if p.scaled => format!("P{} met (%): {}", i + 1, p.echo),
                Some(p) => format!("penalty of P{}: {}", i + 1, p.echo),
                None => format!("P{}", i + 1),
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

    /// The value on a plan; `None` when the axis does not apply (no such preference, no such
    /// tasks).
    pub(crate) fn value(&self, problem: &Problem, plan: &Point<'_>) -> Option<f64> {
        let starts = plan.starts;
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
            Axis::Pref(i) => match plan.satisfaction.get(*i) {
                Some(Some(x)) => Some(100.0 * x),
                _ => plan.penalties.get(*i).map(|&p| p as f64),
            },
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

/// A preference in force as the scatter names it.
pub(crate) struct PrefName {
    /// What it says (its echo).
    pub(crate) echo: String,
    /// Whether it has a scale, so that its axis is its satisfaction in percent.
    pub(crate) scaled: bool,
}

/// One plan for the scatter: its start times, penalties and satisfactions (one per preference
/// in force; `None` where a preference has no scale).
pub(crate) struct Point<'a> {
    pub(crate) starts: &'a [i64],
    pub(crate) penalties: &'a [i64],
    pub(crate) satisfaction: &'a [Option<f64>],
}

/// The scatter of every plan (grey) and the shown plans (marked with their card numbers
/// "#1", "#2", …), and the picked one if any.
pub(crate) fn scatter(
    problem: &Problem,
    prefs: &[PrefName],
    all: &[Point<'_>],
    shown: &[Point<'_>],
    chosen: Option<&Point<'_>>,
    x: &Axis,
    y: &Axis,
) -> String {
    let at = |p: &Point<'_>| Some((x.value(problem, p)?, y.value(problem, p)?));
    let (shown_points, shown_labels): (Vec<(f64, f64)>, Vec<String>) = shown
        .iter()
        .enumerate()
        .filter_map(|(k, p)| Some((at(p)?, format!("#{}", k + 1))))
        .unzip();
    let mut series = vec![
        ScatterSeries::new("all plans", all.iter().filter_map(at).collect()),
        ScatterSeries::labelled("shown", shown_points, shown_labels),
    ];
    if let Some(c) = chosen {
        series.push(ScatterSeries::new("picked", at(c).into_iter().collect()));
    }
    scatter_svg(
        "Plans of this round",
        &fit(&x.label(prefs), 90),
        &fit(&y.label(prefs), 60),
        &series,
    )
}

/// A label cut to `max` characters ("…" at the end) so that it fits along its axis; the
/// whole of it is in the axis choice above the chart.
fn fit(label: &str, max: usize) -> String {
    if label.chars().count() <= max {
        return label.to_string();
    }
    let mut cut: String = label.chars().take(max.saturating_sub(1)).collect();
    cut.push('…');
    cut
}

#[cfg(test)]
mod tests {
    use super::*;
    use prefsched_model::parse_problem;

    fn problem() -> Problem {
        parse_problem(prefsched_session::CASE_STUDY_JSON, "case-study.json").unwrap()
    }

    #[test]
    fn long_axis_labels_are_cut_to_fit() {
        assert_eq!(fit("makespan", 60), "makespan");
        let long = format!("P1 met (%): {}", "x".repeat(100));
        let cut = fit(&long, 60);
        assert_eq!(cut.chars().count(), 60);
        assert!(cut.starts_with("P1 met (%): ") && cut.ends_with('…'));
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

    /// A plan for the axes: start times, penalties, satisfactions.
    fn at<'a>(
        starts: &'a [i64],
        penalties: &'a [i64],
        satisfaction: &'a [Option<f64>],
    ) -> Point<'a> {
        Point {
            starts,
            penalties,
            satisfaction,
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
        assert_eq!(Axis::Makespan.value(&p, &at(&[], &[], &[])), None);
        let p = problem();
        let starts: Vec<i64> = (0..p.tasks.len() as i64).map(|i| i * 10).collect();
        let makespan = p
            .tasks
            .iter()
            .zip(&starts)
            .map(|(t, s)| s + t.duration)
            .max()
            .unwrap();
        let plain = at(&starts, &[], &[]);
        assert_eq!(Axis::Makespan.value(&p, &plain), Some(makespan as f64));
        // A preference with a scale is on its axis in percent; one without (hard) by λ.
        let two = at(&starts, &[4, 9], &[Some(0.25), None]);
        assert_eq!(Axis::Pref(0).value(&p, &two), Some(25.0));
        assert_eq!(Axis::Pref(1).value(&p, &two), Some(9.0));
        assert_eq!(Axis::Pref(2).value(&p, &two), None);
        let red: Vec<usize> = (0..p.tasks.len())
            .filter(|&i| p.tasks[i].features["assembly"].to_string() == "red")
            .collect();
        let last = red.iter().map(|&i| starts[i] + p.tasks[i].duration).max();
        let end = Axis::LastEnd("assembly".into(), "red".into());
        assert_eq!(end.value(&p, &plain), last.map(|v| v as f64));
        let mean = red.iter().map(|&i| starts[i]).sum::<i64>() / red.len() as i64;
        let start = Axis::MeanStart("assembly".into(), "red".into());
        assert_eq!(start.value(&p, &plain), Some(mean as f64));
        let none = Axis::MeanStart("assembly".into(), "purple".into());
        assert_eq!(none.value(&p, &plain), None);
    }

    #[test]
    fn scatter_marks_shown_and_picked_plans() {
        let p = problem();
        let a: Vec<i64> = vec![0; p.tasks.len()];
        let b: Vec<i64> = vec![5; p.tasks.len()];
        let all = [at(&a, &[1], &[Some(1.0)]), at(&b, &[2], &[Some(0.5)])];
        let shown = [at(&b, &[2], &[Some(0.5)])];
        let prefs = [PrefName {
            echo: "red early".into(),
            scaled: true,
        }];
        let svg = scatter(
            &p,
            &prefs,
            &all,
            &shown,
            Some(&shown[0]),
            &Axis::Makespan,
            &Axis::Pref(0),
        );
        assert!(svg.contains("all plans (2)"), "{svg}");
        assert!(svg.contains("shown (1)"));
        assert!(svg.contains("picked (1)"));
        // The axis is the person's measure, and each shown mark carries its card's number.
        assert!(svg.contains("P1 met (%): red early"), "{svg}");
        assert!(svg.contains(">#1</text>"), "{svg}");
        assert!(
            svg.contains("<title>#1: ") && svg.contains(", 50</title>"),
            "{svg}"
        );
        let hard = [PrefName {
            echo: "red by 100".into(),
            scaled: false,
        }];
        assert_eq!(Axis::Pref(0).label(&hard), "penalty of P1: red by 100");
    }
}
