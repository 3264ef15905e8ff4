//! Preferences: penalty expressions, typed templates, sandboxed scripts, translators from
//! sentences, and the weighted sum of penalties as extra objective terms of every solve.
//!
//! A preference compiles to one [`Expr`] (its penalty λ, lower is better) and, for a script,
//! hard constraints ([`HardConstraint`]). The same expressions are lowered into the CP model
//! and evaluated on schedules, so the solver's value and the directly computed one can be
//! compared on every solve ([`Preferences::evaluate`]).
//!
//! Preferences come from
//! - typed [`Template`]s, written directly or read from the `meaning` JSON of
//!   `data/prefs/cases.json` ([`preference_from_meaning`]);
//! - [`script`]s ([`Template::Script`]): rhai programs over the paper's primitives
//!   (`initialize`, `get_task_variables`, `create_slack_variable`, `apply_constraint`) that
//!   build penalty expressions in a sandbox, for what the templates cannot say;
//! - sentences, through a [`Translator`]: [`OfflineTranslator`], a grammar/lexicon translator
//!   built from the problem's own feature names, values and agents (see [`nl`]), or
//!   [`LlmTranslator`], a language model behind an OpenAI-compatible chat-completions endpoint
//!   (see [`nl::llm`]), whose answers are checked like any untrusted input.
#![deny(missing_docs)]
#![forbid(unsafe_code)]

pub mod conflict;
mod expr;
pub mod latent;
pub mod nl;
pub mod relation;
pub mod report;
pub mod scale;
pub mod script;
mod template;
pub mod whatif;

pub use expr::Expr;
#[cfg(feature = "llm")]
pub use nl::llm::{LlmConfig, LlmError, LlmTranslator};
pub use nl::{
    canonical_selector, echo, echo_what, ignored_note, meaning_of, preference_from_meaning,
    selector_from_json, selector_to_json, OfflineTranslator, TranslateError, Translation,
    Translator,
};
pub use scale::{probe_key, Probed, Scale, ScaleSource, Weighting, RESOLUTION};
pub use script::{ScriptError, ScriptErrorKind, ScriptLimits};
pub use template::{Selector, Template, CANNOT_BE_HARD};

use prefsched_cp::LinearExpr;
use prefsched_model::Problem;
use prefsched_plan::{CompileContext, CompileTerms, ObjectiveTerms, PlanError, ScheduleModel};

/// Errors of resolving and compiling preferences.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PrefError {
    /// A feature the problem's tasks do not have.
    #[error("unknown feature {name:?}; the tasks have: {}", known.join(", "))]
    UnknownFeature {
        /// The name asked for.
        name: String,
        /// The problem's features.
        known: Vec<String>,
    },
    /// An agent the problem does not have.
    #[error("unknown agent {id:?}; the agents are: {}", known.join(", "))]
    UnknownAgent {
        /// The id asked for.
        id: String,
        /// The problem's agents.
        known: Vec<String>,
    },
    /// A selector that matches no task.
    #[error("no task has {0}")]
    EmptySet(String),
    /// A weight outside [1, [`MAX_WEIGHT`]].
    #[error("a weight must be a whole number from 1 to {MAX_WEIGHT}, got {0}")]
    BadWeight(i64),
    /// A preference script failed (syntax, a sandbox limit, a primitive's error).
    #[error("script error: {0}")]
    Script(#[from] ScriptError),
    /// A grouping or an ordering over so many tasks that its pairs of tasks (its penalty's
    /// terms) pass [`MAX_PAIRS`].
    #[error(
        "{kind} over these tasks compares {pairs} pairs of tasks, more than the {MAX_PAIRS} a \
         preference may: name fewer tasks"
    )]
    TooManyPairs {
        /// "grouping" or "ordering".
        kind: &'static str,
        /// Pairs it would compare.
        pairs: u64,
    },
}

/// The most pairs of tasks a grouping or an ordering may compare (each a term of its penalty
/// and of the solver's model): a group of 500 tasks. Without a limit one sentence on a large
/// instance built gigabytes (10,000 tasks grouped: about 20 GB).
pub const MAX_PAIRS: u64 = 250_000;

/// The largest weight a preference may have: weights are importance ratios (scale-free
/// weighting), and the objective's coefficients must stay far from 64-bit overflow. The one
/// owner of the rule: sentences, JSON meanings, the sessions and every front end check it.
pub const MAX_WEIGHT: i64 = 1_000_000;

/// Whether `weight` is one a preference may have: a whole number from 1 to [`MAX_WEIGHT`].
pub fn weight_ok(weight: i64) -> bool {
    (1..=MAX_WEIGHT).contains(&weight)
}

/// A hard constraint `min ≤ expr ≤ max` on every plan (from a script).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct HardConstraint {
    /// The constrained quantity.
    pub expr: Expr,
    /// Least allowed value (`i64::MIN`: none).
    pub min: i64,
    /// Largest allowed value (`i64::MAX`: none).
    pub max: i64,
    /// Where it came from (the script line).
    pub origin: String,
}

impl HardConstraint {
    /// How far the value on `starts` is outside `[min, max]` (0 when met).
    pub fn excess(&self, durations: &[i64], starts: &[i64]) -> i64 {
        let v = self.expr.evaluate(durations, starts);
        if v < self.min {
            self.min.saturating_sub(v)
        } else if v > self.max {
            v.saturating_sub(self.max)
        } else {
            0
        }
    }
}

/// One preference: what it is about, how much it matters, and where it came from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Preference {
    /// The kind and its task sets.
    pub template: Template,
    /// Weight w in Σ w·λ (ignored for hard preferences).
    pub weight: i64,
    /// A hard preference must be met fully (λ = 0 for the constraint kinds; for `early`,
    /// `late` and `group`, which cannot be met "fully", hard means nothing extra).
    pub hard: bool,
    /// Where it came from (the sentence, the template call, the script line).
    pub origin: String,
}

impl Preference {
    /// Whether it is a hard constraint (λ = 0 required): hard, and of a kind that can be met
    /// fully ([`Template::can_be_hard`]); otherwise its w·λ counts in the objective.
    pub fn enforced(&self) -> bool {
        self.hard && self.template.can_be_hard()
    }
}

/// A compiled preference: its penalty over the problem's tasks.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Compiled {
    /// The preference.
    pub preference: Preference,
    /// Its penalty λ.
    pub penalty: Expr,
    /// Hard constraints it adds besides (a script's `apply_constraint(a <= b)`).
    pub hard: Vec<HardConstraint>,
}

/// Preferences compiled for one problem; usable as [`ObjectiveTerms`] of any solve: the
/// penalty is Σ c_i·λ_i over the soft ones, `c_i` = w_i (raw weighting) or the scale-free
/// coefficient of [`scale`].
#[derive(Clone, Debug, Default)]
pub struct Preferences {
    /// The compiled preferences, in order.
    pub items: Vec<Compiled>,
    /// Each preference's scale (`None`: raw weighting, or enforced).
    pub scales: Vec<Option<Scale>>,
    /// Each preference's coefficient c_i in the objective (0 for enforced ones).
    pub coefficients: Vec<i64>,
    /// The bound they were compiled with.
    pub bound: i64,
    /// The plans the probes found (warm starts of the solves that follow).
    pub probe_plans: Vec<Vec<i64>>,
    durations: Vec<i64>,
}

impl Preferences {
    /// Compile `prefs` for `problem` and plans of makespan ≤ `bound`, the run's makespan bound
    /// (`prefsched_plan::Bound`, decided once per run): it is the horizon H of
    /// [`Template::Late`] and a script's `horizon()`. A run compiles through
    /// [`CompileTerms`] ([`Uncompiled`]); call this directly only with a bound a run decided.
    pub fn compile(
        problem: &Problem,
        prefs: &[Preference],
        bound: i64,
    ) -> Result<Preferences, PrefError> {
        scale::check_weights(prefs)?;
        let mut items = Vec::new();
        for p in prefs {
            let (penalty, hard) = p.template.compile(problem, bound)?;
            items.push(Compiled {
                preference: p.clone(),
                penalty,
                hard,
            });
        }
        let scales = vec![None; prefs.len()];
        Ok(Preferences {
            coefficients: scale::coefficients(prefs, &scales),
            scales,
            items,
            bound,
            probe_plans: Vec::new(),
            durations: problem.tasks.iter().map(|t| t.duration).collect(),
        })
    }

    /// The same preferences weighed by `scales` (one per preference; `None` keeps the raw
    /// weight): the coefficients of [`scale`].
    pub fn with_scales(mut self, scales: Vec<Option<Scale>>) -> Preferences {
        let prefs: Vec<Preference> = self.items.iter().map(|c| c.preference.clone()).collect();
        self.coefficients = scale::coefficients(&prefs, &scales);
        self.scales = scales;
        self
    }

    /// The same preferences with each scale's best lowered to the least value a set of plans
    /// reaches (then [`ScaleSource::Plans`]): a probe is a short solve, and a plan found after
    /// it can beat it; 100 % stays the best known, so that no plan reads above 100 %. `values`
    /// holds each plan's [`Preferences::values`].
    pub fn settled(&self, values: &[Vec<i64>]) -> Preferences {
        let scales = self
            .scales
            .iter()
            .enumerate()
            .map(|(k, scale)| {
                scale.map(|mut sc| {
                    if let Some(least) = values.iter().map(|v| v[k]).min().filter(|&v| v < sc.best)
                    {
                        sc.best = least;
                        sc.source = ScaleSource::Plans;
                    }
                    sc
                })
            })
            .collect();
        self.clone().with_scales(scales)
    }

    /// The preferences that start times break: a rule (enforced) with a penalty above 0, or
    /// one whose script's own hard constraints are missed. Indices into `items`, in order.
    pub fn broken(&self, starts: &[i64]) -> Vec<usize> {
        self.items
            .iter()
            .zip(self.values(starts))
            .enumerate()
            .filter(|(_, (c, v))| {
                (*v > 0 && c.preference.enforced())
                    || c.hard.iter().any(|h| h.excess(&self.durations, starts) > 0)
            })
            .map(|(k, _)| k)
            .collect()
    }

    /// Each preference's penalty λ on start times.
    pub fn values(&self, starts: &[i64]) -> Vec<i64> {
        self.items
            .iter()
            .map(|c| c.penalty.evaluate(&self.durations, starts))
            .collect()
    }

    /// Each preference's satisfaction on start times (1.0 = 100 %; `None` without a scale).
    pub fn satisfaction(&self, starts: &[i64]) -> Vec<Option<f64>> {
        self.values(starts)
            .into_iter()
            .zip(&self.scales)
            .map(|(v, s)| s.map(|s| s.satisfaction(v)))
            .collect()
    }

    /// Σ w_i·(λ_i − best_i)/R_i over the scaled soft preferences: the scale-free cost (0 when
    /// each is at its best, Σ w_i at the baseline).
    pub fn scale_free_cost(&self, starts: &[i64]) -> f64 {
        self.values(starts)
            .into_iter()
            .zip(&self.scales)
            .zip(&self.items)
            .filter_map(|((v, s), c)| s.map(|s| c.preference.weight as f64 * s.cost(v)))
            .sum()
    }

    /// Every scaled preference's best value, to reuse in a later run with the same bound.
    pub fn probed(&self, problem: &Problem) -> Vec<Probed> {
        self.items
            .iter()
            .zip(&self.scales)
            .filter_map(|(c, s)| {
                s.map(|s| Probed {
                    key: probe_key(problem, &c.preference),
                    bound: self.bound,
                    best: s.best,
                    source: s.source,
                })
            })
            .collect()
    }
}

/// Preferences before the run's bound is known: what `prefsched_plan::diverse` and
/// `solve_preferred` take, to compile them once with the bound they decide and (scale-free
/// weighting) to measure each soft one's range against the run's baseline ([`scale`]).
#[derive(Clone, Copy, Debug)]
pub struct Uncompiled<'a> {
    /// The preferences.
    pub prefs: &'a [Preference],
    /// How they are weighed.
    pub weighting: Weighting,
    /// Probe results of earlier runs to reuse (same key and bound).
    pub known: &'a [Probed],
}

impl<'a> Uncompiled<'a> {
    /// Scale-free weighting (the default), probing every soft preference.
    pub fn new(prefs: &'a [Preference]) -> Uncompiled<'a> {
        Uncompiled {
            prefs,
            weighting: Weighting::ScaleFree,
            known: &[],
        }
    }

    /// The paper's raw weights (Σ w·λ), no probes.
    pub fn raw(prefs: &'a [Preference]) -> Uncompiled<'a> {
        Uncompiled {
            weighting: Weighting::Raw,
            ..Uncompiled::new(prefs)
        }
    }

    /// With a weighting.
    pub fn weighted(self, weighting: Weighting) -> Uncompiled<'a> {
        Uncompiled { weighting, ..self }
    }

    /// Reusing earlier probe results.
    pub fn known(self, known: &'a [Probed]) -> Uncompiled<'a> {
        Uncompiled { known, ..self }
    }
}

impl CompileTerms for Uncompiled<'_> {
    type Terms = Preferences;
    fn is_empty(&self) -> bool {
        self.prefs.is_empty()
    }
    fn compile(
        &self,
        problem: &Problem,
        ctx: &CompileContext<'_>,
    ) -> Result<Preferences, PlanError> {
        let raw = Preferences::compile(problem, self.prefs, ctx.bound)
            .map_err(|e| PlanError::Terms(Box::new(e)))?;
        if self.weighting == Weighting::Raw || self.prefs.iter().all(Preference::enforced) {
            return Ok(raw);
        }
        let baseline_values = raw.values(ctx.baseline);
        let m = scale::measure(problem, self.prefs, &baseline_values, ctx, self.known)?;
        let mut out = raw.with_scales(m.scales);
        out.probe_plans = m.plans;
        Ok(out)
    }
}

impl ObjectiveTerms for Preferences {
    fn add_to(&self, _problem: &Problem, sm: &mut ScheduleModel) -> Result<LinearExpr, PlanError> {
        let mut total = LinearExpr::default();
        for (c, &coef) in self.items.iter().zip(&self.coefficients) {
            for h in &c.hard {
                let v = h.expr.lower(sm);
                sm.model.add_linear(v, h.min, h.max);
            }
            let lambda = c.penalty.lower(sm);
            if c.preference.enforced() {
                sm.model.add_linear(lambda, i64::MIN, 0);
            } else {
                total = total + lambda * coef;
            }
        }
        Ok(total)
    }

    fn violations(&self, _problem: &Problem, starts: &[i64]) -> Vec<String> {
        let mut out: Vec<String> = self
            .items
            .iter()
            .zip(self.values(starts))
            .filter(|(c, v)| *v > 0 && c.preference.enforced())
            .map(|(c, v)| {
                format!(
                    "{:?} (from {:?}) has penalty {v}, must be 0",
                    c.preference.template, c.preference.origin
                )
            })
            .collect();
        for c in &self.items {
            for h in &c.hard {
                let excess = h.excess(&self.durations, starts);
                if excess > 0 {
                    out.push(format!(
                        "{} (from {:?}) is missed by {excess}",
                        h.origin, c.preference.origin
                    ));
                }
            }
        }
        out
    }

    fn evaluate(&self, _problem: &Problem, starts: &[i64]) -> i64 {
        self.values(starts)
            .iter()
            .zip(&self.coefficients)
            .map(|(v, c)| c * v)
            .sum()
    }

    fn warm_starts(&self) -> Vec<Vec<i64>> {
        self.probe_plans.clone()
    }

    fn resolution(&self) -> i64 {
        if self.scales.iter().any(Option::is_some) {
            RESOLUTION
        } else {
            1
        }
    }
}
