//! Preferences on a plan as the person reads them, for every front end (CLI, Python): each
//! one's echo and, as JSON, its satisfaction with the raw numbers behind it.

use prefsched_model::Problem;
use serde_json::{json, Value};

use crate::{echo, Preference, Preferences, Template};

/// The plain-words echo of each preference (the text of the "I understood" lines and of the
/// penalty lines); a preference that cannot be described says why instead.
pub fn echo_lines(problem: &Problem, prefs: &[Preference]) -> Vec<String> {
    prefs
        .iter()
        .map(|p| echo(problem, p).unwrap_or_else(|e| format!("(cannot describe: {e})")))
        .collect()
}

/// One compiled preference on one plan: what every view shows of it.
#[derive(Clone, Copy, Debug)]
pub struct Row<'a> {
    /// The preference.
    pub preference: &'a Preference,
    /// λ on the plan.
    pub value: i64,
    /// Its achievable range (`None`: hard, or raw weighting).
    pub scale: Option<crate::Scale>,
    /// Its coefficient in the objective.
    pub coefficient: i64,
    /// Its echo.
    pub echo: &'a str,
}

/// Each preference of `compiled` on `starts`, with its echo (`echoes` as [`echo_lines`]).
pub fn rows<'a>(echoes: &'a [String], compiled: &'a Preferences, starts: &[i64]) -> Vec<Row<'a>> {
    compiled
        .items
        .iter()
        .zip(compiled.values(starts))
        .zip(&compiled.scales)
        .zip(&compiled.coefficients)
        .zip(echoes)
        .map(|((((c, value), scale), &coefficient), echo)| Row {
            preference: &c.preference,
            value,
            scale: *scale,
            coefficient,
            echo,
        })
        .collect()
}

/// Each compiled preference on `starts` as JSON: its origin and words, penalty λ, weight,
/// hardness, coefficient, and its satisfaction with the best and baseline values it is
/// measured against (`null` where the preference has no scale). `echoes` as [`echo_lines`].
pub fn preferences_json(echoes: &[String], compiled: &Preferences, starts: &[i64]) -> Value {
    rows(echoes, compiled, starts)
        .into_iter()
        .zip(keys(compiled))
        .map(|(r, key)| {
            let (p, scale) = (r.preference, r.scale);
            json!({
                "origin": p.origin, "key": key, "echo": r.echo, "penalty": r.value,
                "weight": p.weight, "hard": p.hard, "coefficient": r.coefficient,
                "satisfaction": scale.map(|s| s.satisfaction(r.value)),
                "best": scale.map(|s| s.best),
                "baseline": scale.map(|s| s.baseline),
                "scale_source": scale.map(|s| s.source.as_str()),
            })
        })
        .collect()
}

/// Each preference's penalty λ on `starts`, keyed by its origin (the `penalties` object of
/// the schedule JSON); see [`keys`] for origins that repeat.
pub fn penalties_json(compiled: &Preferences, starts: &[i64]) -> Value {
    Value::Object(
        keys(compiled)
            .into_iter()
            .zip(compiled.values(starts))
            .map(|(k, v)| (k, json!(v)))
            .collect(),
    )
}

/// One key per compiled preference: its origin (the sentence or file place it came from), with
/// " (2)", " (3)", … after the second and later preferences of the same origin (one sentence
/// can say several things, and a sentence can be said twice), so that no key hides another.
pub fn keys(compiled: &Preferences) -> Vec<String> {
    let mut seen: std::collections::HashMap<&str, usize> = std::collections::HashMap::new();
    compiled
        .items
        .iter()
        .map(|c| {
            let origin = c.preference.origin.as_str();
            let n = seen.entry(origin).or_insert(0);
            *n += 1;
            if *n == 1 {
                origin.to_string()
            } else {
                format!("{origin} ({n})")
            }
        })
        .collect()
}

/// `compiled` with the scales of `rows` (a schedule file's `preferences`) for every scaled
/// preference whose echo they list with a best and a baseline; how many were taken.
pub fn reuse_scales(
    compiled: Preferences,
    echoes: &[String],
    rows: &Value,
) -> (Preferences, usize) {
    let Some(rows) = rows.as_array() else {
        return (compiled, 0);
    };
    let mut reused = 0;
    let scales: Vec<Option<crate::Scale>> = compiled
        .scales
        .iter()
        .zip(echoes)
        .map(|(own, echo)| {
            let Some(own) = own else {
                return None;
            };
            let written = rows.iter().find_map(|r| {
                (r.get("echo")?.as_str()? == echo).then_some(())?;
                let best = r.get("best")?.as_i64()?;
                let baseline = r.get("baseline")?.as_i64()?;
                let source = crate::ScaleSource::parse(r.get("scale_source")?.as_str()?)?;
                (best <= baseline).then_some(crate::Scale {
                    best,
                    baseline,
                    source,
                })
            });
            match written {
                Some(s) => {
                    reused += 1;
                    Some(s)
                }
                None => Some(*own),
            }
        })
        .collect();
    (compiled.with_scales(scales), reused)
}

/// What a satisfaction in percent means, in the words every view uses.
pub const PERCENT_MEANS: &str = "100 % = the best a plan can do for it while ending by the \
     bound, 0 % = as with no preferences, below 0 % = worse than that";

/// What a preference measures on a plan, in numbers the person finds on its Gantt chart:
/// "tasks with assembly = red: the last ends at 79", "tasks with low_stock = true: the first
/// starts at 150, on average at 188", "tasks with inspection = true: from 40 to 190". The
/// satisfaction says how good that is; this says what it is. `None` for a script (its terms
/// are its own), a selector that does not fit, or no such tasks.
pub fn on_the_chart(problem: &Problem, p: &Preference, starts: &[i64]) -> Option<String> {
    // (start, end) of a set's tasks, with its words.
    let set = |s: &crate::Selector| -> Option<(String, Vec<(i64, i64)>)> {
        let tasks: Vec<(i64, i64)> = s
            .resolve(problem)
            .ok()?
            .into_iter()
            .map(|i| {
                let start = *starts.get(i)?;
                Some((start, start + problem.tasks.get(i)?.duration))
            })
            .collect::<Option<_>>()?;
        (!tasks.is_empty()).then(|| (format!("tasks with {s}"), tasks))
    };
    let first = |t: &[(i64, i64)]| t.iter().map(|&(s, _)| s).min().unwrap_or(0);
    let last = |t: &[(i64, i64)]| t.iter().map(|&(_, e)| e).max().unwrap_or(0);
    Some(match &p.template {
        Template::Early(s) => {
            let (name, t) = set(s)?;
            format!("{name}: the last ends at {}", last(&t))
        }
        // The rule-like kinds say whether they are met: 100 % of a deadline that cannot be
        // kept is its least lateness, still a miss.
        Template::Deadline { tasks: s, time } => {
            let (name, t) = set(s)?;
            let late = t.iter().filter(|&&(_, e)| e > *time).count();
            if late == 0 {
                format!("{name}: all end by {time} (the last at {})", last(&t))
            } else {
                format!(
                    "{name}: {late} of {} end after {time}, the last at {}",
                    t.len(),
                    last(&t)
                )
            }
        }
        Template::Late(s) => {
            let (name, t) = set(s)?;
            let mean = t.iter().map(|&(s, _)| s).sum::<i64>() / t.len() as i64;
            if t.len() == 1 {
                format!("{name}: starts at {mean}")
            } else {
                format!(
                    "{name}: the first starts at {}, on average at {mean}",
                    first(&t)
                )
            }
        }
        Template::Release { tasks: s, time } => {
            let (name, t) = set(s)?;
            let early = t.iter().filter(|&&(s, _)| s < *time).count();
            if early == 0 {
                format!(
                    "{name}: none starts before {time} (the first at {})",
                    first(&t)
                )
            } else {
                format!(
                    "{name}: {early} of {} start before {time}, the first at {}",
                    t.len(),
                    first(&t)
                )
            }
        }
        Template::Group(s) => {
            let (name, t) = set(s)?;
            format!("{name}: from {} to {}", first(&t), last(&t))
        }
        // The penalty counts the pairs (one task of each set, not the same) out of order.
        Template::Precede { before, after } => {
            let (bi, ai) = (before.resolve(problem).ok()?, after.resolve(problem).ok()?);
            let ((b, tb), (a, ta)) = (set(before)?, set(after)?);
            let mut pairs = 0usize;
            let mut wrong = 0usize;
            for (&i, &(_, e)) in bi.iter().zip(&tb) {
                for (&j, &(s, _)) in ai.iter().zip(&ta) {
                    if i != j {
                        pairs += 1;
                        wrong += usize::from(e > s);
                    }
                }
            }
            if wrong == 0 {
                format!("{b} all end before {a} start")
            } else {
                format!(
                    "{b} before {a}: {wrong} of {pairs} pairs out of order ({b}: the last ends \
                     at {}; {a}: the first starts at {})",
                    last(&tb),
                    first(&ta)
                )
            }
        }
        Template::Avoid { tasks, from, to } => {
            let (name, t) = set(tasks)?;
            let inside: i64 = t
                .iter()
                .map(|&(s, e)| (e.min(*to) - s.max(*from)).max(0))
                .sum();
            if inside == 0 {
                format!("{name}: none between {from} and {to}")
            } else {
                format!("{name}: {inside} time units between {from} and {to}")
            }
        }
        Template::Script { .. } => return None,
    })
}

/// A satisfaction as a whole percentage for people ("82 %", "-15 %"); never "-0 %". Below
/// −100 % it reads "< -100 %": a plan that much worse than with no preference at all is far
/// off, and a preference whose achievable range is a few time units would otherwise read
/// "-36850 %" for a plan 700 units later (the exact value stays in the JSON).
pub fn percent(x: f64) -> String {
    if x < -1.0 {
        return "< -100 %".to_string();
    }
    let p = (x * 100.0).round();
    format!("{} %", if p == 0.0 { 0.0 } else { p })
}

#[cfg(test)]
mod tests {
    use super::{on_the_chart, percent};
    use crate::{Preference, Selector, Template};
    use prefsched_model::{parse_problem, FeatureValue};

    #[test]
    fn what_a_preference_measures_is_said_in_chart_numbers() {
        // Three tasks of one agent: a (10) and b (5) are red, c (4) is not.
        let p = parse_problem(
            r#"{"agents": [{"id": "h", "kind": "human"}], "tasks": [
                {"id": "a", "agent": "h", "duration": 10, "features": {"c": "red"}},
                {"id": "b", "agent": "h", "duration": 5, "features": {"c": "red"}},
                {"id": "c", "agent": "h", "duration": 4, "features": {"c": "blue"}}]}"#,
            "t.json",
        )
        .unwrap();
        let sel = |v: &str| Selector::Feature {
            name: "c".into(),
            value: FeatureValue::Str(v.into()),
        };
        let pref = |template| Preference {
            template,
            weight: 1,
            hard: false,
            origin: String::new(),
        };
        let starts = [4, 20, 0];
        let say = |t| on_the_chart(&p, &pref(t), &starts);
        assert_eq!(
            say(Template::Early(sel("red"))).as_deref(),
            Some("tasks with c = red: the last ends at 25")
        );
        assert_eq!(
            say(Template::Late(sel("red"))).as_deref(),
            Some("tasks with c = red: the first starts at 4, on average at 12")
        );
        assert_eq!(
            say(Template::Late(sel("blue"))).as_deref(),
            Some("tasks with c = blue: starts at 0")
        );
        assert_eq!(
            say(Template::Group(sel("red"))).as_deref(),
            Some("tasks with c = red: from 4 to 25")
        );
        assert_eq!(
            say(Template::Precede {
                before: sel("blue"),
                after: sel("red")
            })
            .as_deref(),
            Some("tasks with c = blue all end before tasks with c = red start")
        );
        // c starts at 0, before either red task ends: both pairs are out of order.
        assert_eq!(
            say(Template::Precede {
                before: sel("red"),
                after: sel("blue")
            })
            .as_deref(),
            Some(
                "tasks with c = red before tasks with c = blue: 2 of 2 pairs out of order \
                 (tasks with c = red: the last ends at 25; tasks with c = blue: the first starts \
                 at 0)"
            )
        );
        // A rule-like kind says whether it is met.
        let due = |time| Template::Deadline {
            tasks: sel("red"),
            time,
        };
        assert_eq!(
            say(due(25)).as_deref(),
            Some("tasks with c = red: all end by 25 (the last at 25)")
        );
        assert_eq!(
            say(due(20)).as_deref(),
            Some("tasks with c = red: 1 of 2 end after 20, the last at 25")
        );
        let release = |time| Template::Release {
            tasks: sel("red"),
            time,
        };
        assert_eq!(
            say(release(4)).as_deref(),
            Some("tasks with c = red: none starts before 4 (the first at 4)")
        );
        assert_eq!(
            say(release(10)).as_deref(),
            Some("tasks with c = red: 1 of 2 start before 10, the first at 4")
        );
        // a runs over [4, 14) and b over [20, 25): 6 + 2 units inside [8, 22).
        assert_eq!(
            say(Template::Avoid {
                tasks: sel("red"),
                from: 8,
                to: 22
            })
            .as_deref(),
            Some("tasks with c = red: 8 time units between 8 and 22")
        );
        assert_eq!(
            say(Template::Avoid {
                tasks: sel("red"),
                from: 14,
                to: 20
            })
            .as_deref(),
            Some("tasks with c = red: none between 14 and 20")
        );
        // No such tasks, or a selector that does not fit: nothing to say.
        assert_eq!(say(Template::Early(sel("green"))), None);
        let other = Selector::Feature {
            name: "zone".into(),
            value: FeatureValue::Int(1),
        };
        assert_eq!(say(Template::Early(other)), None);
    }

    #[test]
    fn percentages_read_as_people_expect() {
        assert_eq!(percent(0.823), "82 %");
        assert_eq!(percent(1.0), "100 %");
        assert_eq!(percent(-0.004), "0 %");
        assert_eq!(percent(-0.15), "-15 %");
        assert_eq!(percent(-1.0), "-100 %");
        assert_eq!(percent(-368.5), "< -100 %");
    }
}
