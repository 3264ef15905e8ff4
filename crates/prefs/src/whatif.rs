//! What each stated preference costs: counterfactual re-solves without it.
//!
//! For every stated preference i, the best plan within the same bound with every preference
//! *but* i (same weights, same scales, so no new probes), time-boxed by
//! [`prefsched_plan::probe_params`]: its makespan and every preference's satisfaction there
//! (i's own too: what the plan without it would give it). Comparing that with the plan at
//! hand says what i buys and what it costs ("without 'inspections in one go': red early
//! 100 % instead of 62 %, makespan 231 instead of 260").

use std::fmt::Write as _;

use prefsched_cp::{Backend, SolveParams, Status};
use prefsched_model::Problem;
use prefsched_plan::{
    probe_params, solve_preferred, Baseline, Bound, CompileContext, CompileTerms, PlanError,
    PreferredOptions,
};

use crate::{Preference, Preferences};

/// The best plan found without one preference.
#[derive(Clone, Debug, PartialEq)]
pub struct WithoutOne {
    /// Index of the dropped preference.
    pub dropped: usize,
    /// Status of the re-solve.
    pub status: Status,
    /// Its plan's start times (`None`: no plan in time, or none exists).
    pub starts: Option<Vec<i64>>,
    /// Its plan's makespan.
    pub makespan: Option<i64>,
    /// Every preference's satisfaction on that plan, indexed like the preferences (the
    /// dropped one included; `None` for hard and raw-weighted ones).
    pub satisfaction: Vec<Option<f64>>,
    /// Every preference's penalty λ on that plan.
    pub penalties: Vec<i64>,
}

/// Re-solve without each preference in turn (see the module docs). `compiled` is the run's
/// compilation (its scales are kept, so the remaining preferences weigh against each other as
/// they did); `hint` warm-starts every re-solve (the plan being explained).
pub fn without_each(
    problem: &Problem,
    backend: &dyn Backend,
    compiled: &Preferences,
    bound: &Bound,
    params: &SolveParams,
    hint: Option<&[i64]>,
) -> Result<Vec<WithoutOne>, PlanError> {
    let options = PreferredOptions {
        params: probe_params(params),
        a: 1,
        hint: hint.map(<[i64]>::to_vec),
        ..PreferredOptions::default()
    };
    // The context's baseline is not read: the terms come compiled.
    let baseline = Baseline {
        bound: *bound,
        starts: Vec::new(),
    };
    let n = compiled.items.len();
    let mut out = Vec::with_capacity(n);
    for dropped in 0..n {
        let keep = |k: &usize| *k != dropped;
        let rest: Vec<Preference> = (0..n)
            .filter(keep)
            .map(|k| compiled.items[k].preference.clone())
            .collect();
        let scales = (0..n).filter(keep).map(|k| compiled.scales[k]).collect();
        let terms = Preferences::compile(problem, &rest, bound.bound)
            .map_err(|e| PlanError::Terms(Box::new(e)))?
            .with_scales(scales);
        let r = solve_preferred(problem, backend, &Fixed(&terms), &baseline, &options)?;
        let makespan = r.schedule.as_ref().map(|s| s.makespan);
        let (satisfaction, penalties) = match &r.starts {
            Some(s) => (compiled.satisfaction(s), compiled.values(s)),
            None => (vec![None; n], Vec::new()),
        };
        out.push(WithoutOne {
            dropped,
            status: r.status,
            starts: r.starts,
            makespan,
            satisfaction,
            penalties,
        });
    }
    Ok(out)
}

/// Preferences already compiled (for the bound they were compiled with) as the terms of a
/// solve.
#[derive(Clone, Copy, Debug)]
pub struct Fixed<'a>(pub &'a Preferences);

impl CompileTerms for Fixed<'_> {
    type Terms = Preferences;
    fn is_empty(&self) -> bool {
        self.0.items.is_empty()
    }
    fn compile(&self, _: &Problem, ctx: &CompileContext<'_>) -> Result<Preferences, PlanError> {
        if ctx.bound != self.0.bound {
            return Err(PlanError::Terms(
                format!(
                    "preferences compiled for bound {} used with bound {}",
                    self.0.bound, ctx.bound
                )
                .into(),
            ));
        }
        Ok(self.0.clone())
    }
}

/// One counterfactual in words: "without “…”: red early 100 % instead of 62 %, makespan 231
/// instead of 260". `names` are the preferences' short names (echoes), `now` the plan at
/// hand's satisfactions and `now_makespan` its makespan.
pub fn describe_without(
    w: &WithoutOne,
    names: &[String],
    now: &[Option<f64>],
    now_makespan: i64,
) -> String {
    let name = |k: usize| names.get(k).map_or("?", String::as_str);
    let Some(m) = w.makespan else {
        return format!(
            "without “{}”: no plan found in time ({})",
            name(w.dropped),
            w.status.as_str()
        );
    };
    let pct = crate::report::percent;
    let mut parts = Vec::new();
    for (k, (after, before)) in w.satisfaction.iter().zip(now).enumerate() {
        if k == w.dropped {
            continue;
        }
        if let (Some(a), Some(b)) = (after, before) {
            parts.push(if pct(*a) == pct(*b) {
                format!("“{}” stays at {}", name(k), pct(*a))
            } else {
                format!("“{}” {} instead of {}", name(k), pct(*a), pct(*b))
            });
        }
    }
    parts.push(if m == now_makespan {
        format!("makespan {m} as now")
    } else {
        format!("makespan {m} instead of {now_makespan}")
    });
    let mut line = format!("without “{}”: {}", name(w.dropped), parts.join(", "));
    if let (Some(Some(a)), Some(Some(b))) = (w.satisfaction.get(w.dropped), now.get(w.dropped)) {
        let _ = if pct(*a) == pct(*b) {
            write!(line, " (“{}” itself stays at {})", name(w.dropped), pct(*a))
        } else {
            write!(
                line,
                " (“{}” itself {} instead of {})",
                name(w.dropped),
                pct(*a),
                pct(*b)
            )
        };
    }
    line
}

/// The satisfaction at which a preference counts as kept: the trade-offs on show keep each
/// said preference at this or more (the session's aimed solves, the demo's lines "keeps it at
/// 80 % or more").
pub const KEPT: f64 = 0.8;

/// Whether a satisfaction keeps its preference ([`KEPT`] or more, up to rounding: a penalty
/// exactly at the 80 % point may read 79.999… %).
pub fn is_kept(satisfaction: f64) -> bool {
    satisfaction >= KEPT - 1e-9
}

/// Below this satisfaction on the best balance found, two soft preferences are said to pull
/// against each other (each alone reaches 100 % by definition): where neither is kept.
pub const TENSION_BELOW: f64 = KEPT;

/// Soft preferences that pull against each other on `starts`, the best balance found for
/// them: when two or more stay below [`TENSION_BELOW`] there, "“A” and “B” pull against each
/// other: together 75 % and 76 % in the best balance found (each alone: 100 %)". `names` are
/// the preferences' words.
pub fn tension(compiled: &Preferences, starts: &[i64], names: &[String]) -> Option<String> {
    let sat = compiled.satisfaction(starts);
    let low: Vec<(usize, f64)> = sat
        .iter()
        .enumerate()
        .filter_map(|(k, x)| x.filter(|x| *x < TENSION_BELOW).map(|x| (k, x)))
        .collect();
    if low.len() < 2 {
        return None;
    }
    let quoted: Vec<String> = low
        .iter()
        .map(|(k, _)| format!("“{}”", names.get(*k).map_or("?", String::as_str)))
        .collect();
    let pcts: Vec<String> = low
        .iter()
        .map(|(_, x)| crate::report::percent(*x))
        .collect();
    let join = |v: &[String]| match v {
        [a, b] => format!("{a} and {b}"),
        _ => {
            let (last, rest) = v.split_last().expect("at least two");
            format!("{} and {last}", rest.join(", "))
        }
    };
    Some(format!(
        "{} pull against each other: together {} in the best balance found (each alone: 100 %)",
        join(&quoted),
        join(&pcts)
    ))
}

/// The words of each preference for messages: its sentence (origin) when it has one and no
/// other preference came from the same sentence, else `fallback` (its echo). One sentence can
/// say two things ("Red first, weight 3, and blue last"); naming both by it would read
/// "without “Red first, …”: “Red first, …” 100 % instead of 62 %".
pub fn names(prefs: &[Preference], fallback: &[String]) -> Vec<String> {
    let origin = |p: &Preference| p.origin.trim().to_string();
    prefs
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let o = origin(p);
            let shared = prefs.iter().filter(|q| origin(q) == o).count() > 1;
            if o.is_empty() || shared {
                fallback.get(k).cloned().unwrap_or_else(|| p.origin.clone())
            } else {
                p.origin.clone()
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn without(dropped: usize, satisfaction: Vec<Option<f64>>, makespan: i64) -> WithoutOne {
        WithoutOne {
            dropped,
            status: Status::Optimal,
            starts: Some(Vec::new()),
            makespan: Some(makespan),
            penalties: vec![0; satisfaction.len()],
            satisfaction,
        }
    }

    #[test]
    fn a_counterfactual_says_what_changes_and_what_stays() {
        let names = ["red early".to_string(), "blue late".to_string()];
        let now = [Some(1.0), Some(0.62)];
        // Dropping "red early" buys nothing for "blue late", and loses "red early" itself.
        let w = without(0, vec![Some(0.4), Some(0.62)], 260);
        assert_eq!(
            describe_without(&w, &names, &now, 260),
            "without “red early”: “blue late” stays at 62 %, makespan 260 as now \
             (“red early” itself 40 % instead of 100 %)"
        );
        let w = without(1, vec![Some(1.0), Some(-0.2)], 231);
        assert_eq!(
            describe_without(&w, &names, &now, 260),
            "without “blue late”: “red early” stays at 100 %, makespan 231 instead of 260 \
             (“blue late” itself -20 % instead of 62 %)"
        );
        let w = without(1, vec![Some(0.9), Some(0.62)], 260);
        assert!(describe_without(&w, &names, &now, 260)
            .starts_with("without “blue late”: “red early” 90 % instead of 100 %"));
    }
}
