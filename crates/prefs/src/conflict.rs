//! Hard preferences that cannot all hold: a minimal conflicting subset, in words, and the
//! smallest α that would make them feasible.
//!
//! 1. One assumption literal `a_i` per hard preference (an enforced template, or a script with
//!    hard constraints): `a_i ⇒ λ_i ≤ 0` and `a_i ⇒` each of its hard constraints, within the
//!    bound. CP-SAT returns a core (`sufficient_assumptions_for_infeasibility`), a subset
//!    infeasible on its own; backends without one start from every hard preference.
//! 2. **Shrink by deletion**: drop each member in turn; if the rest is still infeasible it
//!    stays dropped. The result is minimal (dropping any one member makes it feasible) when
//!    every check was decided within its time box ([`Conflict::minimal`]).
//! 3. **Smallest α**: minimise the makespan with the conflicting set enforced and no bound;
//!    with that makespan t*, the smallest α (in steps of 0.01) with `⌊α·t_opt⌋ ≥ t*`. When the
//!    set is infeasible at any makespan, no α helps.

use prefsched_cp::{Backend, LinearExpr, SolveParams, Status};
use prefsched_model::Problem;
use prefsched_plan::{makespan_bound, probe_params, Bound, PlanError, ScheduleModel};

use crate::{Preference, Preferences, Template};

/// Whether the hard preferences can hold together within the bound.
#[derive(Clone, Debug, PartialEq)]
pub enum HardCheck {
    /// They can (a plan meets them all within the bound), or there are none.
    Feasible,
    /// They cannot: a conflicting subset.
    Conflict(Conflict),
    /// Undecided within the time box.
    Unknown,
}

/// A set of hard preferences that cannot all hold within the bound.
#[derive(Clone, Debug, PartialEq)]
pub struct Conflict {
    /// Indices (into the preferences given) of the conflicting ones.
    pub members: Vec<usize>,
    /// Whether every deletion check was decided (then the set is minimal).
    pub minimal: bool,
    /// The makespan they need together (`None`: no makespan is enough, or undecided).
    pub needs_makespan: Option<i64>,
    /// The smallest α (two decimals) whose bound allows them, if any.
    pub smallest_alpha: Option<f64>,
    /// Whether no α at all makes them feasible (proven).
    pub no_alpha: bool,
}

impl Conflict {
    /// The conflict in words, quoting each sentence and what it was read as (`echoes`, when
    /// given): "These cannot all hold within the bound 260: “…” (…); “…” (…). Together they need a makespan of 301: α ≥ 1.39 would allow it."
    pub fn describe(&self, prefs: &[Preference], echoes: &[String], bound: i64) -> String {
        let names = crate::whatif::names(prefs, echoes);
        let quoted: Vec<String> = self
            .members
            .iter()
            .map(|&k| {
                let n = names.get(k).map_or("", |n| n.trim());
                let e = echoes.get(k).map_or("", |e| e.trim());
                // The person's words, then what they were read as (a preference from a file
                // has only its place there for a name: the meaning says which one it is).
                match (n.is_empty(), e.is_empty() || e == n) {
                    (true, true) => "“?”".to_string(),
                    (true, false) => format!("“{e}”"),
                    (false, true) => format!("“{n}”"),
                    (false, false) => format!("“{n}” ({e})"),
                }
            })
            .collect();
        let one = self.members.len() == 1;
        let mut s = format!(
            "{} within the makespan bound {bound}{}: {}.",
            if one {
                "This hard preference cannot hold"
            } else {
                "These hard preferences cannot all hold together"
            },
            if self.minimal || one {
                ""
            } else {
                " (the set may not be minimal: a check ran out of time)"
            },
            quoted.join("; ")
        );
        let (them, one_of) = if one {
            ("it", "it")
        } else {
            ("them", "one of them")
        };
        match (self.needs_makespan, self.smallest_alpha, self.no_alpha) {
            (_, _, true) => s.push_str(&format!(
                " No makespan bound would allow {them}: drop or soften {one_of}."
            )),
            (Some(t), Some(a), _) => s.push_str(&format!(
                " {} a makespan of {t}: α = {a:.2} or more would allow it (α is chosen when a \
                 run or a session starts); or drop or soften {one_of}.",
                if one {
                    "It needs"
                } else {
                    "Together they need"
                }
            )),
            _ => s.push_str(&format!(" Drop or soften {one_of}.")),
        }
        s
    }
}

/// Check the hard preferences of `compiled` within `bound` and, when they conflict, find a
/// minimal conflicting subset and the smallest α (module docs). Each solve is time-boxed by
/// [`probe_params`] of `params`, on one worker.
pub fn check_hard(
    problem: &Problem,
    backend: &dyn Backend,
    compiled: &Preferences,
    bound: &Bound,
    params: &SolveParams,
) -> Result<HardCheck, PlanError> {
    let hard: Vec<usize> = (0..compiled.items.len())
        .filter(|&k| {
            let c = &compiled.items[k];
            c.preference.enforced() || !c.hard.is_empty()
        })
        .collect();
    if hard.is_empty() {
        return Ok(HardCheck::Feasible);
    }
    let mut params = probe_params(params);
    params.workers = 1;
    let (status, core) = solve_with(
        problem,
        backend,
        compiled,
        &hard,
        Some(bound.bound),
        &params,
    )?;
    match status {
        Status::Infeasible => {}
        s if s.has_solution() => return Ok(HardCheck::Feasible),
        _ => return Ok(HardCheck::Unknown),
    }
    let mut members: Vec<usize> = match core {
        Some(c) if !c.is_empty() => c.into_iter().map(|k| hard[k]).collect(),
        _ => hard.clone(),
    };
    members.sort_unstable();
    let mut minimal = true;
    let mut k = 0;
    while k < members.len() && members.len() > 1 {
        let mut rest = members.clone();
        rest.remove(k);
        match solve_with(
            problem,
            backend,
            compiled,
            &rest,
            Some(bound.bound),
            &params,
        )?
        .0
        {
            Status::Infeasible => members = rest,
            s if s.has_solution() => k += 1,
            _ => {
                minimal = false;
                k += 1;
            }
        }
    }
    // The makespan they need together, without the bound.
    let (needs_makespan, no_alpha) =
        needed_makespan(problem, backend, compiled, &members, &params)?;
    let smallest_alpha = needs_makespan.map(|t| smallest_alpha(bound.t_opt, t));
    Ok(HardCheck::Conflict(Conflict {
        members,
        minimal,
        needs_makespan,
        smallest_alpha,
        no_alpha,
    }))
}

/// The smallest α in steps of 0.01 with `⌊α·t_opt⌋ ≥ t`.
pub fn smallest_alpha(t_opt: i64, t: i64) -> f64 {
    if t_opt <= 0 {
        return 1.0;
    }
    let mut hundredths = ((t as f64 / t_opt as f64) * 100.0).floor().max(100.0) as i64;
    while makespan_bound(hundredths as f64 / 100.0, t_opt) < t {
        hundredths += 1;
    }
    hundredths as f64 / 100.0
}

/// The model with the hard parts of `members` enforced under an assumption each (all of them
/// when the backend ignores assumptions), within `bound`; its status and the core, as
/// positions into `members`.
fn solve_with(
    problem: &Problem,
    backend: &dyn Backend,
    compiled: &Preferences,
    members: &[usize],
    bound: Option<i64>,
    params: &SolveParams,
) -> Result<(Status, Option<Vec<usize>>), PlanError> {
    let mut sm = ScheduleModel::new(problem, bound);
    for &k in members {
        let c = &compiled.items[k];
        let a = sm.model.new_bool(format!("holds_{k}"));
        for h in &c.hard {
            let v = h.expr.lower(&mut sm);
            sm.model.add_linear_if(v, h.min, h.max, &[a.into()]);
        }
        if c.preference.enforced() {
            let lambda = c.penalty.lower(&mut sm);
            sm.model.add_linear_if(lambda, i64::MIN, 0, &[a.into()]);
        }
        sm.model.add_assumption(a);
    }
    if bound.is_none() {
        sm.model.minimize(LinearExpr::from(sm.makespan));
    }
    let raw = backend.solve(&sm.model, params)?;
    Ok((raw.status, raw.core))
}

/// The least makespan with `members` enforced and no bound (`None` and whether that is
/// because none exists, proven within a horizon of the sum of durations after the latest time
/// a template names; a script's hard constraints can need more, then "no α" may be wrong).
fn needed_makespan(
    problem: &Problem,
    backend: &dyn Backend,
    compiled: &Preferences,
    members: &[usize],
    params: &SolveParams,
) -> Result<(Option<i64>, bool), PlanError> {
    // A horizon no schedule meeting them needs to exceed: every task after the latest time a
    // template names (ScheduleModel's own greedy horizon would rule out late releases).
    let latest = members
        .iter()
        .map(|&k| match &compiled.items[k].preference.template {
            Template::Release { time, .. } | Template::Deadline { time, .. } => *time,
            Template::Avoid { to, .. } => *to,
            _ => 0,
        })
        .max()
        .unwrap_or(0)
        .max(0);
    let horizon = problem.horizon().saturating_add(latest);
    let mut sm = ScheduleModel::new(problem, Some(horizon));
    for &k in members {
        let c = &compiled.items[k];
        for h in &c.hard {
            let v = h.expr.lower(&mut sm);
            sm.model.add_linear(v, h.min, h.max);
        }
        if c.preference.enforced() {
            let lambda = c.penalty.lower(&mut sm);
            sm.model.add_linear(lambda, i64::MIN, 0);
        }
    }
    sm.model.minimize(LinearExpr::from(sm.makespan));
    let raw = backend.solve(&sm.model, params)?;
    Ok(match raw.status {
        s if s.has_solution() => (Some(sm.makespan_of(&sm.starts_of(&raw.values))), false),
        Status::Infeasible => (None, true),
        _ => (None, false),
    })
}

/// Whether the hard preferences among `prefs` can hold together within ⌊α·t_opt⌋; when they
/// cannot, a minimal conflicting set in words (each member with its `echoes` line) with the
/// smallest α that would allow them. `None`: no hard preference, or no conflict found (feasible,
/// or undecided in the time box). Its own makespan solve decides the bound (a run that found no
/// plan has none to pass on). What a session checks before a round and what `diverse` (CLI and
/// Python) says when a round found no plan.
pub fn hard_conflict(
    problem: &Problem,
    backend: &dyn Backend,
    prefs: &[Preference],
    echoes: &[String],
    alpha: f64,
    params: &SolveParams,
) -> Result<Option<String>, PlanError> {
    let any_hard = prefs
        .iter()
        .any(|p| p.enforced() || matches!(p.template, Template::Script { .. }));
    if !any_hard {
        return Ok(None);
    }
    let bound = prefsched_plan::solve_bound(problem, backend, alpha, params)?;
    let compiled = Preferences::compile(problem, prefs, bound.bound)
        .map_err(|e| PlanError::Terms(Box::new(e)))?;
    Ok(
        match check_hard(problem, backend, &compiled, &bound, params)? {
            HardCheck::Conflict(c) => Some(c.describe(prefs, echoes, bound.bound)),
            HardCheck::Feasible | HardCheck::Unknown => None,
        },
    )
}

/// Why a `diverse` run over `prefs` ended in `err`, in words, when it is their hard ones
/// conflicting ([`hard_conflict`], each member with its echo); `None` for any other error or
/// when no conflict is found. What `prefsched diverse` and Python's `diverse` report.
pub fn why_diverse_failed(
    problem: &Problem,
    backend: &dyn Backend,
    prefs: &[Preference],
    config: &prefsched_plan::DiverseConfig,
    err: &PlanError,
) -> Option<String> {
    if !matches!(
        err,
        PlanError::NoPlan {
            status: Status::Infeasible
        }
    ) {
        return None;
    }
    let echoes = crate::report::echo_lines(problem, prefs);
    hard_conflict(
        problem,
        backend,
        prefs,
        &echoes,
        config.alpha,
        &config.seed_params(),
    )
    .ok()
    .flatten()
}

/// Why a preference solve found no plan, in words: a minimal set of conflicting hard
/// preferences (with the smallest α that would allow it) when the solve proved infeasibility
/// and one is found, else the bound and the solver's status. What `prefsched solve` and
/// Python's `Problem.solve` report.
pub fn why_no_plan(
    problem: &Problem,
    backend: &dyn Backend,
    preferences: &[Preference],
    outcome: &prefsched_plan::PreferredOutcome<Preferences>,
    params: &SolveParams,
) -> String {
    if outcome.status == Status::Infeasible {
        if let Ok(HardCheck::Conflict(c)) =
            check_hard(problem, backend, &outcome.terms, &outcome.bound, params)
        {
            let echoes = crate::report::echo_lines(problem, preferences);
            return c.describe(preferences, &echoes, outcome.bound.bound);
        }
    }
    if outcome.status == Status::ModelInvalid {
        return PlanError::NoPlan {
            status: outcome.status,
        }
        .to_string();
    }
    format!(
        "no schedule meets the preferences within the bound {} ({})",
        outcome.bound.bound, outcome.status
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smallest_alpha_is_the_least_hundredth_that_allows_the_makespan() {
        // ⌊1.2·217⌋ = 260; ⌊1.39·217⌋ = 301.
        assert_eq!(smallest_alpha(217, 260), 1.2);
        assert_eq!(smallest_alpha(217, 301), 1.39);
        assert_eq!(smallest_alpha(217, 200), 1.0);
        for t in 217..600 {
            let a = smallest_alpha(217, t);
            assert!(makespan_bound(a, 217) >= t);
            assert!(a <= 1.0 || makespan_bound(a - 0.01, 217) < t, "{t}: {a}");
        }
    }

    /// Each member is quoted by the person's words and what they were read as; one from a
    /// file (its origin only a place) by its meaning too, never by the place alone.
    #[test]
    fn a_conflict_names_each_member_by_its_words_and_its_meaning() {
        let pref = |origin: &str| Preference {
            template: Template::Deadline {
                tasks: crate::Selector::Agent("human".into()),
                time: 80,
            },
            weight: 1,
            hard: true,
            origin: origin.into(),
        };
        let prefs = [pref("red by 80"), pref("conf.json[1]"), pref("")];
        let echoes = [
            "red: every task ends by 80, hard".to_string(),
            "blue: every task ends by 80, hard".to_string(),
            "green: every task ends by 80, hard".to_string(),
        ];
        let c = Conflict {
            members: vec![0, 1, 2],
            minimal: true,
            needs_makespan: None,
            smallest_alpha: None,
            no_alpha: true,
        };
        let words = c.describe(&prefs, &echoes, 260);
        assert!(
            words.contains("“red by 80” (red: every task ends by 80, hard)"),
            "{words}"
        );
        assert!(
            words.contains("“conf.json[1]” (blue: every task ends by 80, hard)"),
            "{words}"
        );
        assert!(
            words.contains("“green: every task ends by 80, hard”"),
            "{words}"
        );
        assert!(!words.contains('?'), "{words}");
        // Without echoes, the words alone.
        let one = Conflict {
            members: vec![0],
            ..c
        };
        let bare = one.describe(&prefs[..1], &[], 260);
        assert!(bare.contains("“red by 80”."), "{bare}");
    }
}
