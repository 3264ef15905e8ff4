//! Typed preference templates: task sets by feature value or agent, each kind a penalty.

use std::fmt;

use prefsched_model::{FeatureValue, Problem};

use crate::expr::Expr;
use crate::script::{run_script, ScriptLimits};
use crate::{HardConstraint, PrefError};

/// Which tasks a preference is about.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Selector {
    /// Tasks whose feature `name` has `value`.
    Feature {
        /// Feature name.
        name: String,
        /// Required value.
        value: FeatureValue,
    },
    /// Tasks done by this agent.
    Agent(String),
    /// Tasks matching every selector.
    All(Vec<Selector>),
}

impl Selector {
    /// The matching task indices, in problem order; an unknown feature, value or agent, or an
    /// empty result, is an error that says what the problem has.
    pub fn resolve(&self, problem: &Problem) -> Result<Vec<usize>, PrefError> {
        let tasks = match self {
            Selector::Feature { name, value } => {
                if !problem.feature_names().contains(name) {
                    return Err(PrefError::UnknownFeature {
                        name: name.clone(),
                        known: problem.feature_names(),
                    });
                }
                (0..problem.tasks.len())
                    .filter(|&i| problem.tasks[i].features.get(name) == Some(value))
                    .collect::<Vec<_>>()
            }
            Selector::Agent(id) => {
                let a = problem
                    .agent_index(id)
                    .ok_or_else(|| PrefError::UnknownAgent {
                        id: id.clone(),
                        known: problem.agents.iter().map(|a| a.id.clone()).collect(),
                    })?;
                problem.tasks_of_agent(a)
            }
            Selector::All(parts) => {
                let mut acc: Option<Vec<usize>> = None;
                for p in parts {
                    let s = p.resolve(problem)?;
                    acc = Some(match acc {
                        None => s,
                        Some(a) => a.into_iter().filter(|i| s.contains(i)).collect(),
                    });
                }
                acc.unwrap_or_default()
            }
        };
        if tasks.is_empty() {
            return Err(PrefError::EmptySet(self.to_string()));
        }
        Ok(tasks)
    }
}

impl fmt::Display for Selector {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Selector::Feature { name, value } => write!(f, "{name} = {value}"),
            Selector::Agent(id) => write!(f, "agent = {id}"),
            Selector::All(parts) => {
                let s: Vec<String> = parts.iter().map(ToString::to_string).collect();
                write!(f, "{}", s.join(" and "))
            }
        }
    }
}

/// The kinds of preference of `data/prefs/cases.json`, each with its penalty (lower is
/// better, 0 when fully met for the constraint-like kinds).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Template {
    /// Tasks of `before` end before tasks of `after` start: λ = Σ_{i∈A, j∈B, i≠j} (1 − x_ij).
    Precede {
        /// The tasks that should come first.
        before: Selector,
        /// The tasks that should come after.
        after: Selector,
    },
    /// Finish the tasks as early as possible: λ = max_i e_i.
    Early(Selector),
    /// Start the tasks as late as possible: λ = Σ_i (H − s_i), H the model's horizon (the
    /// mean start, negated and shifted to stay non-negative).
    Late(Selector),
    /// Do the tasks close together: λ = Σ_{i≠j} |s_j − e_i| (the paper's Fig. 3).
    Group(Selector),
    /// No task of the set overlaps `[from, to)`: λ = total overlap.
    Avoid {
        /// The tasks.
        tasks: Selector,
        /// Window start.
        from: i64,
        /// Window end (exclusive).
        to: i64,
    },
    /// Every task ends by `time`: λ = total lateness Σ max(0, e_i − time).
    Deadline {
        /// The tasks.
        tasks: Selector,
        /// Latest end.
        time: i64,
    },
    /// No task starts before `time`: λ = total earliness Σ max(0, time − s_i).
    Release {
        /// The tasks.
        tasks: Selector,
        /// Earliest start.
        time: i64,
    },
    /// Anything else, as a sandboxed script over the paper's primitives ([`crate::script`]):
    /// λ = the sum of its weighted soft terms; its hard constraints join every solve.
    Script {
        /// The rhai source.
        source: String,
        /// What it means, in plain words (shown in the echo).
        description: String,
    },
}

/// Why a preference of a kind that cannot hold as a rule is refused as hard (the one wording,
/// for sentences, JSON preferences and the sessions): see [`Template::can_be_hard`].
pub const CANNOT_BE_HARD: &str = "this kind of preference cannot be hard (only an order, a \
window to avoid, a deadline or a release time can hold as a rule); keep it soft and give it a \
larger weight instead";

impl Template {
    /// Whether the kind can be required to be met fully (λ = 0): precede, avoid, deadline and
    /// release; early, late and group always have some cost, and a script states its own hard
    /// constraints.
    pub fn can_be_hard(&self) -> bool {
        matches!(
            self,
            Template::Precede { .. }
                | Template::Avoid { .. }
                | Template::Deadline { .. }
                | Template::Release { .. }
        )
    }

    /// The penalty expression over `problem`'s tasks and the hard constraints that come with it
    /// (only scripts have any); `horizon` is H of [`Template::Late`] and a script's `horizon()`.
    pub fn compile(
        &self,
        problem: &Problem,
        horizon: i64,
    ) -> Result<(Expr, Vec<HardConstraint>), PrefError> {
        if let Template::Script { source, .. } = self {
            return Ok(
                run_script(problem, source, horizon, &ScriptLimits::default())?.into_parts(),
            );
        }
        Ok((self.penalty(problem, horizon)?, Vec::new()))
    }

    /// The penalty expression of a template other than a script (scripts come with hard
    /// constraints: [`Template::compile`]); `horizon` is H of [`Template::Late`].
    fn penalty(&self, problem: &Problem, horizon: i64) -> Result<Expr, PrefError> {
        Ok(match self {
            Template::Script { .. } => unreachable!("Template::compile runs scripts"),
            Template::Precede { before, after } => {
                let (a, b) = (before.resolve(problem)?, after.resolve(problem)?);
                pairs_ok("an ordering", a.len() as u64 * b.len() as u64)?;
                let mut terms = Vec::new();
                for &i in &a {
                    for &j in b.iter().filter(|&&j| j != i) {
                        terms.push(Expr::minus(Expr::Const(1), Expr::Before(i, j)));
                    }
                }
                Expr::Sum(terms)
            }
            Template::Early(s) => {
                Expr::Max(s.resolve(problem)?.into_iter().map(Expr::End).collect())
            }
            Template::Late(s) => Expr::Sum(
                s.resolve(problem)?
                    .into_iter()
                    .map(|i| Expr::minus(Expr::Const(horizon), Expr::Start(i)))
                    .collect(),
            ),
            Template::Group(s) => {
                let set = s.resolve(problem)?;
                let n = set.len() as u64;
                pairs_ok("a grouping", n * n.saturating_sub(1))?;
                let mut terms = Vec::new();
                for &i in &set {
                    for &j in set.iter().filter(|&&j| j != i) {
                        terms.push(Expr::Abs(Box::new(Expr::minus(
                            Expr::Start(j),
                            Expr::End(i),
                        ))));
                    }
                }
                Expr::Sum(terms)
            }
            Template::Avoid { tasks, from, to } => Expr::Sum(
                tasks
                    .resolve(problem)?
                    .into_iter()
                    .map(|i| {
                        // max(0, min(e_i, to) − max(s_i, from))
                        Expr::positive_part(Expr::minus(
                            Expr::Min(vec![Expr::End(i), Expr::Const(*to)]),
                            Expr::Max(vec![Expr::Start(i), Expr::Const(*from)]),
                        ))
                    })
                    .collect(),
            ),
            Template::Deadline { tasks, time } => Expr::Sum(
                tasks
                    .resolve(problem)?
                    .into_iter()
                    .map(|i| Expr::positive_part(Expr::minus(Expr::End(i), Expr::Const(*time))))
                    .collect(),
            ),
            Template::Release { tasks, time } => Expr::Sum(
                tasks
                    .resolve(problem)?
                    .into_iter()
                    .map(|i| Expr::positive_part(Expr::minus(Expr::Const(*time), Expr::Start(i))))
                    .collect(),
            ),
        })
    }
}

/// [`PrefError::TooManyPairs`] when a grouping or an ordering compares more than
/// [`crate::MAX_PAIRS`] pairs of tasks.
fn pairs_ok(kind: &'static str, pairs: u64) -> Result<(), PrefError> {
    if pairs > crate::MAX_PAIRS {
        return Err(PrefError::TooManyPairs { kind, pairs });
    }
    Ok(())
}
