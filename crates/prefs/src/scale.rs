//! Scale-free weights: each soft preference weighed by its achievable range within the bound.
//!
//! A preference's penalty λ comes in its own units (time units for "early", summed gaps of
//! all pairs for "group", violated pairs for "precede"), so raw weights do not mean
//! importance: one "group" can drown any "early". Here each soft preference is measured
//! first:
//! - **best** `b`: its value when it is minimised *alone* within the run's bound (a probe
//!   solve, hinted with the baseline plan, time-boxed by [`prefsched_plan::probe_params`]);
//! - **baseline** `z`: its value on the run's preference-free plan.
//!
//! Its span is `R = max(z − b, ⌈|b|/20⌉, 1)`: a preference the preference-free plan already
//! meets at its best still has a scale (5 % of its best value, at least one unit), so that a
//! plan 5 % worse than the best reads as "0 % satisfied" rather than dividing by zero. Its
//! **satisfaction** on a plan is `1 − (λ − b)/R`: 100 % at its best within the bound, 0 % as
//! without any preference, below 0 when worse than that, above 100 % only when a probe was
//! cut short and a later plan beat it.
//!
//! The objective weighs preference i by `w_i / R_i`. In integers: `c_i = round(Q·w_i·R_max/R_i)`
//! with `Q` = [`RESOLUTION`] and `R_max` the widest span, so weight 2 means twice as important
//! whatever the units (rounding moves a ratio by at most `0.5/Q`). The solver's penalty
//! Σ c_i·λ_i is what [`crate::Preferences::evaluate`] computes on every plan, so reported and
//! evaluated penalties still agree exactly.
//!
//! When a probe finds no plan at all (it is hinted with the baseline, so this takes a backend
//! that ignores hints and a limit too short for a first solution), the best is *estimated*:
//! 0 for the kinds that can be met fully (precede, avoid, deadline, release), half the
//! baseline's value otherwise ([`ScaleSource::Estimated`], said in every view that shows it).

use std::collections::HashMap;

use prefsched_cp::Status;
use prefsched_model::Problem;
use prefsched_plan::{
    solve_preferred, Baseline, Bound, CompileContext, PlanError, PreferredOptions,
};

use crate::{PrefError, Preference, Selector, Template};

/// Objective units per unit of weight of the widest-ranging preference ([`crate::scale`]).
pub const RESOLUTION: i64 = 100;

/// How preferences are weighed against each other.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Weighting {
    /// By weight over achievable range (the default: weights mean importance).
    #[default]
    ScaleFree,
    /// By the raw weights on the raw penalties (the paper's Σ w·λ).
    Raw,
}

impl Weighting {
    /// `"scale-free"` or `"raw"`, as in settings and JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            Weighting::ScaleFree => "scale-free",
            Weighting::Raw => "raw",
        }
    }
}

impl std::str::FromStr for Weighting {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "scale-free" => Ok(Weighting::ScaleFree),
            "raw" => Ok(Weighting::Raw),
            _ => Err(format!(
                "unknown weighting {s:?}: expected scale-free or raw"
            )),
        }
    }
}

/// Where a scale's best value comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ScaleSource {
    /// A probe proved it optimal within the bound.
    Proven,
    /// The best a probe found in its time (the true best may be lower).
    Probe,
    /// No probe plan: estimated (module docs).
    Estimated,
    /// The best value among a set of plans: measured without a solver (`prefsched select`,
    /// the baseline on the shortest of them, [`over_plans`]), or a round's plan that beat
    /// the probe ([`crate::Preferences::settled`]).
    Plans,
    /// The best of a round's short aimed solve (and the plans of its round) for a preference
    /// not said yet: an upper bound on its best. When the person says it, a probe still runs
    /// and the lower of the two counts, as [`ScaleSource::Probe`].
    Aimed,
}

impl ScaleSource {
    /// `"proven"`, `"probe"` or `"estimated"`.
    pub fn as_str(self) -> &'static str {
        match self {
            ScaleSource::Proven => "proven",
            ScaleSource::Probe => "probe",
            ScaleSource::Estimated => "estimated",
            ScaleSource::Plans => "plans",
            ScaleSource::Aimed => "aimed",
        }
    }

    /// From [`ScaleSource::as_str`].
    pub fn parse(s: &str) -> Option<ScaleSource> {
        match s {
            "proven" => Some(ScaleSource::Proven),
            "probe" => Some(ScaleSource::Probe),
            "estimated" => Some(ScaleSource::Estimated),
            "plans" => Some(ScaleSource::Plans),
            "aimed" => Some(ScaleSource::Aimed),
            _ => None,
        }
    }
}

/// A soft preference's achievable range within a bound.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Scale {
    /// Its best value alone within the bound (100 % satisfied).
    pub best: i64,
    /// Its value on the preference-free plan (0 % satisfied).
    pub baseline: i64,
    /// Where `best` comes from.
    pub source: ScaleSource,
}

impl Scale {
    /// `R = max(baseline − best, ⌈|best|/20⌉, 1)` (module docs).
    pub fn span(&self) -> i64 {
        let floor = (self.best.abs() + 19) / 20;
        (self.baseline - self.best).max(floor).max(1)
    }

    /// Satisfaction of a penalty value: `1 − (value − best)/span` (1.0 = 100 %).
    pub fn satisfaction(&self, value: i64) -> f64 {
        1.0 - (value - self.best) as f64 / self.span() as f64
    }

    /// The scale-free cost of a penalty value: `(value − best)/span` (0 at best, 1 at the
    /// baseline).
    pub fn cost(&self, value: i64) -> f64 {
        (value - self.best) as f64 / self.span() as f64
    }
}

/// A probe's result, kept to be reused by later runs with the same preference and bound (a
/// session keeps them per round).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Probed {
    /// What was probed: [`probe_key`] of the preference.
    pub key: String,
    /// The bound it was probed within.
    pub bound: i64,
    /// Its best value.
    pub best: i64,
    /// Where the value comes from.
    pub source: ScaleSource,
}

/// The identity of a preference for probing: its kind, its parameters and the tasks its
/// selectors pick in `problem` (weight, hardness and wording do not change its best value).
/// Two sentences that name the same tasks differently ("the inspections" and "the human's
/// inspections" where only the human inspects) mean the same preference: one probe serves
/// both, and a round does not aim again at a direction the person has said in other words.
/// A script keeps its source as its identity.
pub fn probe_key(problem: &Problem, p: &Preference) -> String {
    // A selector that does not resolve keeps its own text (compiling it reports the error).
    let set = |s: &Selector| {
        s.resolve(problem)
            .map_or_else(|_| format!("{s:?}"), |tasks| format!("{tasks:?}"))
    };
    match &p.template {
        Template::Precede { before, after } => format!("precede {} {}", set(before), set(after)),
        Template::Early(s) => format!("early {}", set(s)),
        Template::Late(s) => format!("late {}", set(s)),
        Template::Group(s) => format!("group {}", set(s)),
        Template::Avoid { tasks, from, to } => format!("avoid {} {from} {to}", set(tasks)),
        Template::Deadline { tasks, time } => format!("deadline {} {time}", set(tasks)),
        Template::Release { tasks, time } => format!("release {} {time}", set(tasks)),
        Template::Script { source, .. } => format!("script {source:?}"),
    }
}

/// The coefficient of each preference in the objective: `c_i = round(Q·w_i·R_max/R_i)` for
/// the soft ones with a scale, `w_i` without one (raw weighting), 0 for enforced ones.
pub(crate) fn coefficients(prefs: &[Preference], scales: &[Option<Scale>]) -> Vec<i64> {
    let widest = scales.iter().flatten().map(Scale::span).max().unwrap_or(1) as i128;
    prefs
        .iter()
        .zip(scales)
        .map(|(p, s)| match s {
            _ if p.enforced() => 0,
            None => p.weight,
            Some(s) => {
                let num = i128::from(RESOLUTION) * i128::from(p.weight) * widest;
                let den = i128::from(s.span());
                // Round half up, in integers.
                let c = (2 * num + den) / (2 * den);
                i64::try_from(c).unwrap_or(i64::MAX).max(1)
            }
        })
        .collect()
}

/// Measure the scale of every soft preference of `prefs` within `ctx`'s bound: the baseline
/// value on `ctx.baseline`, the best from `known` when it holds the same key and bound, else
/// from a probe solve. Enforced preferences get `None`.
pub(crate) fn measure(
    problem: &Problem,
    prefs: &[Preference],
    baseline_values: &[i64],
    ctx: &CompileContext<'_>,
    known: &[Probed],
) -> Result<Measured, PlanError> {
    let known: HashMap<(&str, i64), &Probed> = known
        .iter()
        .map(|k| ((k.key.as_str(), k.bound), k))
        .collect();
    let mut probed_now: HashMap<String, (i64, ScaleSource)> = HashMap::new();
    let mut out = Vec::with_capacity(prefs.len());
    let mut plans = Vec::new();
    for (p, &baseline) in prefs.iter().zip(baseline_values) {
        if p.enforced() {
            out.push(None);
            continue;
        }
        let key = probe_key(problem, p);
        let known_here = known
            .get(&(key.as_str(), ctx.bound))
            .filter(|k| k.source != ScaleSource::Aimed);
        let (best, source) = if let Some(k) = known_here {
            (k.best, k.source)
        } else if let Some(&r) = probed_now.get(&key) {
            r
        } else {
            let r = probe(problem, p, ctx)?;
            // A value an aimed solve reached is reachable: the lower of the two counts. It
            // is then a probe's result (the best found, probed), not an aimed one any more, so
            // that the next compile with these probes reuses it instead of probing again.
            let aimed = known.get(&(key.as_str(), ctx.bound)).map(|k| k.best);
            let (best, source) = match aimed {
                Some(a) if a < r.best || r.source == ScaleSource::Estimated => {
                    (a, ScaleSource::Probe)
                }
                _ => (r.best, r.source),
            };
            probed_now.insert(key, (best, source));
            plans.extend(r.plan);
            (best, source)
        };
        let (best, source) = match source {
            ScaleSource::Estimated => (estimate(p, baseline), ScaleSource::Estimated),
            // The probe was hinted with the baseline; a plan it cut short can still be worse.
            s => (best.min(baseline), s),
        };
        out.push(Some(Scale {
            best,
            baseline,
            source,
        }));
    }
    Ok(Measured { scales: out, plans })
}

/// What [`measure`] found.
pub(crate) struct Measured {
    /// One scale per preference (`None`: enforced).
    pub(crate) scales: Vec<Option<Scale>>,
    /// The plans the probes found.
    pub(crate) plans: Vec<Vec<i64>>,
}

/// A probe's result.
struct ProbeResult {
    best: i64,
    source: ScaleSource,
    plan: Option<Vec<i64>>,
}

/// Scales measured over `plans` alone, where no solver runs (`prefsched select`): for each
/// soft preference of `compiled`, the best value among the plans and the value on
/// `plans[baseline]` (the shortest plan, standing in for the preference-free one).
pub fn over_plans(
    compiled: &crate::Preferences,
    plans: &[Vec<i64>],
    baseline: usize,
) -> Vec<Option<Scale>> {
    let values: Vec<Vec<i64>> = plans.iter().map(|s| compiled.values(s)).collect();
    compiled
        .items
        .iter()
        .enumerate()
        .map(|(k, c)| {
            if c.preference.enforced() {
                return None;
            }
            let best = values.iter().map(|v| v[k]).min()?;
            Some(Scale {
                best,
                baseline: values.get(baseline)?[k],
                source: ScaleSource::Plans,
            })
        })
        .collect()
}

/// The estimated best of a preference whose probe found no plan (module docs).
fn estimate(p: &Preference, baseline: i64) -> i64 {
    if p.template.can_be_hard() {
        0
    } else {
        baseline / 2
    }
}

/// Minimise one preference alone (weight 1, soft) within the bound, hinted with the baseline:
/// its best value, where that comes from, and the plan that reached it.
fn probe(
    problem: &Problem,
    p: &Preference,
    ctx: &CompileContext<'_>,
) -> Result<ProbeResult, PlanError> {
    let alone = [Preference {
        weight: 1,
        hard: false,
        ..p.clone()
    }];
    let baseline = Baseline {
        bound: Bound {
            t_opt: ctx.bound,
            t_opt_status: Status::Unknown,
            bound: ctx.bound,
        },
        starts: ctx.baseline.to_vec(),
    };
    let options = PreferredOptions {
        params: ctx.probe.clone(),
        a: 1,
        hint: Some(ctx.baseline.to_vec()),
        ..PreferredOptions::default()
    };
    let out = solve_preferred(
        problem,
        ctx.backend,
        &crate::Uncompiled::raw(&alone),
        &baseline,
        &options,
    )?;
    Ok(match (out.starts, out.status) {
        (Some(s), status) => {
            let v = out.terms.values(&s)[0];
            let source = if status == Status::Optimal {
                ScaleSource::Proven
            } else {
                ScaleSource::Probe
            };
            ProbeResult {
                best: v,
                source,
                plan: Some(s),
            }
        }
        (None, _) => ProbeResult {
            best: 0,
            source: ScaleSource::Estimated,
            plan: None,
        },
    })
}

/// Check that a preference list can be weighed (every weight in [1, [`crate::MAX_WEIGHT`]]).
pub(crate) fn check_weights(prefs: &[Preference]) -> Result<(), PrefError> {
    match prefs.iter().find(|p| !crate::weight_ok(p.weight)) {
        Some(p) => Err(PrefError::BadWeight(p.weight)),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use prefsched_model::FeatureValue;

    fn soft(weight: i64) -> Preference {
        Preference {
            template: Template::Early(Selector::Feature {
                name: "f".into(),
                value: FeatureValue::Bool(true),
            }),
            weight,
            hard: false,
            origin: String::new(),
        }
    }

    #[test]
    fn span_and_satisfaction() {
        let s = Scale {
            best: 80,
            baseline: 180,
            source: ScaleSource::Proven,
        };
        assert_eq!(s.span(), 100);
        assert!((s.satisfaction(80) - 1.0).abs() < 1e-12);
        assert!((s.satisfaction(180)).abs() < 1e-12);
        assert!((s.satisfaction(130) - 0.5).abs() < 1e-12);
        assert!(s.satisfaction(200) < 0.0);
        // Already at its best without being said: 5 % of the best is the span.
        let flat = Scale {
            best: 200,
            baseline: 200,
            source: ScaleSource::Proven,
        };
        assert_eq!(flat.span(), 10);
        assert_eq!(
            Scale {
                best: 0,
                baseline: 0,
                source: ScaleSource::Proven
            }
            .span(),
            1
        );
    }

    #[test]
    fn coefficients_are_weight_over_span() {
        let scales = [
            Some(Scale {
                best: 0,
                baseline: 100,
                source: ScaleSource::Proven,
            }),
            Some(Scale {
                best: 1000,
                baseline: 6000,
                source: ScaleSource::Proven,
            }),
        ];
        let c = coefficients(&[soft(1), soft(1)], &scales);
        // R = 100 and 5000: c = 100·5000/100 and 100·5000/5000.
        assert_eq!(c, vec![5000, 100]);
        let c = coefficients(&[soft(2), soft(1)], &scales);
        assert_eq!(c, vec![10_000, 100]);
        // Raw: the weights.
        assert_eq!(coefficients(&[soft(3), soft(1)], &[None, None]), vec![3, 1]);
    }

    fn feature(name: &str, value: FeatureValue) -> Selector {
        Selector::Feature {
            name: name.into(),
            value,
        }
    }

    /// The key names the tasks, not the words: in the case study only the human inspects, so
    /// "the inspections" and "the human's inspections" are one preference; another kind, other
    /// tasks or another parameter is another one; weight and hardness do not count.
    #[test]
    fn probe_key_is_the_kind_and_the_tasks() {
        let problem = prefsched_testkit::case_study();
        let with = |template: Template, weight: i64| Preference {
            template,
            weight,
            hard: false,
            origin: String::new(),
        };
        let inspections = feature("inspection", FeatureValue::Bool(true));
        let human = Selector::All(vec![Selector::Agent("human".into()), inspections.clone()]);
        let key = |t: Template, w: i64| probe_key(&problem, &with(t, w));
        assert_eq!(
            key(Template::Group(inspections.clone()), 1),
            key(Template::Group(human.clone()), 3)
        );
        assert_ne!(
            key(Template::Group(inspections.clone()), 1),
            key(Template::Late(human.clone()), 1)
        );
        assert_ne!(
            key(Template::Group(Selector::Agent("human".into())), 1),
            key(Template::Group(human), 1)
        );
        let red = feature("assembly", FeatureValue::Str("red".into()));
        assert_ne!(
            key(
                Template::Deadline {
                    tasks: red.clone(),
                    time: 80
                },
                1
            ),
            key(
                Template::Deadline {
                    tasks: red.clone(),
                    time: 90
                },
                1
            )
        );
        // A selector that names nothing keeps its words (its compile reports the error).
        let unknown = feature("colour", FeatureValue::Str("red".into()));
        assert!(key(Template::Early(unknown), 1).contains("colour"));
    }
}
