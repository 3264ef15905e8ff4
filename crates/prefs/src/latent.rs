//! Latent directions: the simple preferences a person may hold about an instance before they
//! say any, drawn from the instance's features alone.
//!
//! For every feature value whose tasks are at least two and at most half of all tasks: its
//! tasks early, late, and grouped; for every ordered pair of values of one non-boolean
//! feature: the first value's tasks before the second's. A value held by more than half of the
//! tasks is left out: "most of the work early" is close to the makespan objective itself, and
//! its complement (the minority value) already names the same split. This is the space the
//! rounds aim at (`prefsched_session`'s aimed solves) and the space the benchmarks draw hidden
//! preferences from; it is built from the instance's own features, never from a list of
//! sentences.

use prefsched_model::{FeatureValue, Problem};

use crate::{Preference, Selector, Template};

/// One latent direction: a template over the instance's own features, with the feature values
/// it names.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Direction {
    /// What it asks for.
    pub template: Template,
    /// The feature values it names (one, or two for "before").
    pub named: Vec<(String, FeatureValue)>,
}

impl Direction {
    /// The direction as a soft preference of `weight`.
    pub fn preference(&self, weight: i64) -> Preference {
        Preference {
            template: self.template.clone(),
            weight,
            hard: false,
            origin: "latent direction".into(),
        }
    }
}

/// Every feature value of the problem's tasks with how many tasks hold it, sorted.
pub fn feature_values(problem: &Problem) -> Vec<((String, FeatureValue), usize)> {
    let mut out: Vec<((String, FeatureValue), usize)> = Vec::new();
    for t in &problem.tasks {
        for (k, v) in &t.features {
            match out.iter_mut().find(|(kv, _)| kv.0 == *k && kv.1 == *v) {
                Some((_, n)) => *n += 1,
                None => out.push(((k.clone(), v.clone()), 1)),
            }
        }
    }
    out.sort();
    out
}

/// The feature values of the directions: every value of every feature whose tasks are at
/// least two and at most half of all, sorted.
fn values(problem: &Problem) -> Vec<(String, FeatureValue)> {
    let n = problem.tasks.len();
    feature_values(problem)
        .into_iter()
        .filter(|(_, size)| *size >= 2 && 2 * size <= n)
        .map(|(kv, _)| kv)
        .collect()
}

fn feature(name: &str, value: &FeatureValue) -> Selector {
    Selector::Feature {
        name: name.to_string(),
        value: value.clone(),
    }
}

/// Every latent direction of `problem` (module docs), in a fixed order: early, late and
/// grouped per value, then the ordered pairs.
pub fn directions(problem: &Problem) -> Vec<Direction> {
    let vals = values(problem);
    let mut out = Vec::new();
    for (k, v) in &vals {
        out.extend(singles(k, v));
    }
    for (k1, v1) in &vals {
        for (k2, v2) in &vals {
            if k1 == k2 && v1 != v2 && !matches!(v1, FeatureValue::Bool(_)) {
                out.push(Direction {
                    template: Template::Precede {
                        before: feature(k1, v1),
                        after: feature(k2, v2),
                    },
                    named: vec![(k1.clone(), v1.clone()), (k2.clone(), v2.clone())],
                });
            }
        }
    }
    out
}

/// The watched directions of `problem`: early, late and grouped for every value held by more
/// than half of the tasks (and not all). No round aims a solve at them (a solve for "most of
/// the work late" is close to the makespan objective itself), but a person may still hold
/// them, so the choice of the shown plans keeps the best plans the round found for them
/// (`prefsched_session`'s cover); the latent benchmark measures them as "not aimed".
pub fn watched(problem: &Problem) -> Vec<Direction> {
    let n = problem.tasks.len();
    let mut out = Vec::new();
    for ((k, v), size) in feature_values(problem) {
        if 2 * size <= n || size >= n {
            continue;
        }
        out.extend(singles(&k, &v));
    }
    out
}

/// Early, late and grouped for the tasks of one feature value.
fn singles(name: &str, value: &FeatureValue) -> [Direction; 3] {
    let s = feature(name, value);
    let named = vec![(name.to_string(), value.clone())];
    [
        Template::Early(s.clone()),
        Template::Late(s.clone()),
        Template::Group(s),
    ]
    .map(|template| Direction {
        template,
        named: named.clone(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The watched directions name only majority values (more than half of the tasks, not
    /// all), early, late and grouped each, and none is a latent direction.
    #[test]
    fn watched_directions_are_the_majority_values() {
        let problem = prefsched_testkit::case_study();
        let n = problem.tasks.len();
        let w = watched(&problem);
        let d = directions(&problem);
        assert!(!w.is_empty());
        for x in &w {
            assert_eq!(x.named.len(), 1);
            let (k, v) = &x.named[0];
            let size = problem
                .tasks
                .iter()
                .filter(|t| t.features.iter().any(|(a, b)| a == k && b == v))
                .count();
            assert!(2 * size > n && size < n, "{k} = {v:?}: {size} of {n}");
            assert!(!d.contains(x));
        }
        assert_eq!(w.len() % 3, 0);
    }

    /// The case study's directions: 4 assemblies and the two boolean minorities, each early,
    /// late and grouped, and the 12 ordered pairs of assemblies; none names a majority value.
    #[test]
    fn case_study_directions() {
        let problem = prefsched_testkit::case_study();
        let d = directions(&problem);
        let singles = d.iter().filter(|d| d.named.len() == 1).count();
        let pairs = d.iter().filter(|d| d.named.len() == 2).count();
        assert_eq!(singles, 3 * 6, "{d:?}");
        assert_eq!(pairs, 4 * 3);
        for x in &d {
            for (k, v) in &x.named {
                let size = problem
                    .tasks
                    .iter()
                    .filter(|t| t.features.get(k) == Some(v))
                    .count();
                assert!(size >= 2 && 2 * size <= problem.tasks.len(), "{k}={v:?}");
            }
        }
        assert_eq!(d, directions(&problem), "a fixed order");
    }
}
