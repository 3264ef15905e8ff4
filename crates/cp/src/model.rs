//! The model: variables, literals, constraints, the objective, hints and the search strategy.

use crate::expr::LinearExpr;
use crate::{CpError, SolveResult};

/// An integer decision variable of a [`Model`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct IntVar(pub(crate) u32);

impl IntVar {
    /// Position of the variable in the model (and in [`SolveResult::values`]).
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// A 0/1 variable of a [`Model`]; usable as an integer in linear expressions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct BoolVar(pub(crate) u32);

impl BoolVar {
    /// The same variable seen as an integer in [0, 1].
    pub fn as_int(self) -> IntVar {
        IntVar(self.0)
    }
}

impl std::ops::Not for BoolVar {
    type Output = Lit;
    /// The literal "this variable is false".
    fn not(self) -> Lit {
        Lit {
            var: self,
            negated: true,
        }
    }
}

/// A Boolean literal: a [`BoolVar`] or its negation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Lit {
    /// The variable.
    pub var: BoolVar,
    /// Whether the literal is the negation of the variable.
    pub negated: bool,
}

impl std::ops::Not for Lit {
    type Output = Lit;
    /// The opposite literal.
    fn not(self) -> Lit {
        Lit {
            var: self.var,
            negated: !self.negated,
        }
    }
}

impl From<BoolVar> for Lit {
    fn from(var: BoolVar) -> Lit {
        Lit {
            var,
            negated: false,
        }
    }
}

/// Domain and name of one variable.
#[derive(Clone, Debug, PartialEq)]
pub struct VarInfo {
    /// Smallest value.
    pub lb: i64,
    /// Largest value.
    pub ub: i64,
    /// Whether the variable was created as a Boolean.
    pub is_bool: bool,
    /// A name for logs and error messages.
    pub name: String,
}

/// A fixed-size interval `[start, start + size)` for [`Constraint::NoOverlap`].
///
/// A zero-size interval is empty: it overlaps nothing, so [`Constraint::NoOverlap`] does not
/// constrain it (it may sit anywhere, even inside another interval). Both backends lower it
/// that way by leaving it out: CP-SAT's own `NoOverlap` and Pumpkin's `disjunctive_strict`
/// would both keep it out of other intervals' interiors ("intervals of size zero do matter",
/// cp_model.proto; MiniZinc's `disjunctive_strict`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Interval {
    /// Start variable.
    pub start: IntVar,
    /// Fixed length, ≥ 0 (0: empty, unconstrained by no-overlap).
    pub size: i64,
}

/// A constraint of the model.
#[derive(Clone, Debug, PartialEq)]
pub enum Constraint {
    /// `lb ≤ expr ≤ ub`, required only when every literal of `enforce` is true.
    Linear {
        /// The linear expression.
        expr: LinearExpr,
        /// Lower bound (`i64::MIN` for none).
        lb: i64,
        /// Upper bound (`i64::MAX` for none).
        ub: i64,
        /// Enforcement literals (empty: always enforced).
        enforce: Vec<Lit>,
    },
    /// At least one literal is true.
    BoolOr(Vec<Lit>),
    /// `target = max(exprs)`.
    Max {
        /// The variable equal to the maximum.
        target: IntVar,
        /// The expressions (at least one).
        exprs: Vec<LinearExpr>,
    },
    /// `target = min(exprs)`.
    Min {
        /// The variable equal to the minimum.
        target: IntVar,
        /// The expressions (at least one).
        exprs: Vec<LinearExpr>,
    },
    /// `target = |expr|`.
    Abs {
        /// The variable equal to the absolute value.
        target: IntVar,
        /// The expression.
        expr: LinearExpr,
    },
    /// No two intervals overlap (zero-size intervals are empty and overlap nothing).
    NoOverlap(Vec<Interval>),
}

/// How a [`DecisionStrategy`] picks the next variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VarSelection {
    /// The unfixed variable with the smallest lower bound (ties: first in order).
    LowestMin,
    /// The first unfixed variable in order.
    InOrder,
}

/// A search strategy over some variables: pick a variable, try its minimum value first.
#[derive(Clone, Debug, PartialEq)]
pub struct DecisionStrategy {
    /// The variables to branch on.
    pub vars: Vec<IntVar>,
    /// How to pick the next one.
    pub selection: VarSelection,
}

/// A solver-neutral CP model: variables, constraints, an optional objective to minimise,
/// optional solution hints and search strategy.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Model {
    vars: Vec<VarInfo>,
    constraints: Vec<Constraint>,
    objective: Option<LinearExpr>,
    hints: Vec<(IntVar, i64)>,
    strategy: Option<DecisionStrategy>,
    assumptions: Vec<BoolVar>,
}

impl Model {
    /// An empty model.
    pub fn new() -> Model {
        Model::default()
    }

    /// A new integer variable with domain `[lb, ub]`.
    pub fn new_int(&mut self, lb: i64, ub: i64, name: impl Into<String>) -> IntVar {
        self.vars.push(VarInfo {
            lb,
            ub,
            is_bool: false,
            name: name.into(),
        });
        IntVar((self.vars.len() - 1) as u32)
    }

    /// A new Boolean variable.
    pub fn new_bool(&mut self, name: impl Into<String>) -> BoolVar {
        self.vars.push(VarInfo {
            lb: 0,
            ub: 1,
            is_bool: true,
            name: name.into(),
        });
        BoolVar((self.vars.len() - 1) as u32)
    }

    /// `lb ≤ expr ≤ ub`.
    pub fn add_linear(&mut self, expr: impl Into<LinearExpr>, lb: i64, ub: i64) {
        self.add_linear_if(expr, lb, ub, &[]);
    }

    /// `lb ≤ expr ≤ ub` whenever all of `enforce` hold (half reification).
    pub fn add_linear_if(
        &mut self,
        expr: impl Into<LinearExpr>,
        lb: i64,
        ub: i64,
        enforce: &[Lit],
    ) {
        self.constraints.push(Constraint::Linear {
            expr: expr.into(),
            lb,
            ub,
            enforce: enforce.to_vec(),
        });
    }

    /// `b ⇔ (lb ≤ expr ≤ ub)` for a one-sided range (`lb = i64::MIN` or `ub = i64::MAX`):
    /// the constraint when `b`, its negation when `¬b`.
    pub fn add_reified_linear(
        &mut self,
        b: BoolVar,
        expr: impl Into<LinearExpr>,
        lb: i64,
        ub: i64,
    ) {
        let expr = expr.into();
        self.add_linear_if(expr.clone(), lb, ub, &[b.into()]);
        if ub == i64::MAX {
            self.add_linear_if(expr, i64::MIN, lb.saturating_sub(1), &[!b]);
        } else {
            assert!(lb == i64::MIN, "reified ranges are one-sided");
            self.add_linear_if(expr, ub.saturating_add(1), i64::MAX, &[!b]);
        }
    }

    /// At least one of `lits` is true.
    pub fn add_bool_or(&mut self, lits: &[Lit]) {
        self.constraints.push(Constraint::BoolOr(lits.to_vec()));
    }

    /// `target = max(exprs)`.
    pub fn add_max(&mut self, target: IntVar, exprs: Vec<LinearExpr>) {
        self.constraints.push(Constraint::Max { target, exprs });
    }

    /// `target = min(exprs)`.
    pub fn add_min(&mut self, target: IntVar, exprs: Vec<LinearExpr>) {
        self.constraints.push(Constraint::Min { target, exprs });
    }

    /// `target = |expr|`.
    pub fn add_abs(&mut self, target: IntVar, expr: impl Into<LinearExpr>) {
        self.constraints.push(Constraint::Abs {
            target,
            expr: expr.into(),
        });
    }

    /// No two of `intervals` overlap (a zero-size interval overlaps nothing: see [`Interval`]).
    pub fn add_no_overlap(&mut self, intervals: Vec<Interval>) {
        self.constraints.push(Constraint::NoOverlap(intervals));
    }

    /// Minimise `expr` (replaces an earlier objective).
    pub fn minimize(&mut self, expr: impl Into<LinearExpr>) {
        self.objective = Some(expr.into());
    }

    /// Suggest a value for a variable (a warm start; need not be feasible).
    pub fn add_hint(&mut self, var: IntVar, value: i64) {
        self.hints.push((var, value));
    }

    /// Hint every variable with a full assignment (e.g. a solution of an earlier solve of a
    /// model this one extends; variables added since keep no hint).
    pub fn hint_all(&mut self, values: &[i64]) {
        self.hints.clear();
        for (i, &x) in values.iter().enumerate().take(self.vars.len()) {
            self.hints.push((IntVar(i as u32), x));
        }
    }

    /// Remove all hints.
    pub fn clear_hints(&mut self) {
        self.hints.clear();
    }

    /// Assume `b` true for this solve. An infeasible result then comes with
    /// [`crate::SolveResult::core`] where the backend finds one (CP-SAT: a subset of the
    /// assumptions that is infeasible on its own); a backend without assumptions treats them as
    /// constraints `b = 1` ([`Model::assumptions_fixed`]).
    pub fn add_assumption(&mut self, b: BoolVar) {
        self.assumptions.push(b);
    }

    /// The assumptions, in the order added.
    pub fn assumptions(&self) -> &[BoolVar] {
        &self.assumptions
    }

    /// The model with every assumption turned into the constraint `b = 1`.
    pub fn assumptions_fixed(&self) -> Model {
        let mut m = self.clone();
        for b in std::mem::take(&mut m.assumptions) {
            m.add_linear(b, 1, 1);
        }
        m
    }

    /// Set the search strategy.
    pub fn set_strategy(&mut self, strategy: DecisionStrategy) {
        self.strategy = Some(strategy);
    }

    /// Remove the search strategy (the backend's own search decides).
    pub fn clear_strategy(&mut self) {
        self.strategy = None;
    }

    /// The variables, indexed by [`IntVar::index`].
    pub fn vars(&self) -> &[VarInfo] {
        &self.vars
    }

    /// The constraints in the order they were added.
    pub fn constraints(&self) -> &[Constraint] {
        &self.constraints
    }

    /// The objective, if any.
    pub fn objective(&self) -> Option<&LinearExpr> {
        self.objective.as_ref()
    }

    /// The hints.
    pub fn hints(&self) -> &[(IntVar, i64)] {
        &self.hints
    }

    /// The search strategy, if any.
    pub fn strategy(&self) -> Option<&DecisionStrategy> {
        self.strategy.as_ref()
    }

    /// Smallest and largest value `expr` can take given the variable domains (saturating).
    pub fn expr_bounds(&self, expr: &LinearExpr) -> (i64, i64) {
        let (mut lo, mut hi) = (expr.offset, expr.offset);
        for &(c, v) in &expr.terms {
            let info = &self.vars[v.index()];
            let (a, b) = (c.saturating_mul(info.lb), c.saturating_mul(info.ub));
            lo = lo.saturating_add(a.min(b));
            hi = hi.saturating_add(a.max(b));
        }
        (lo, hi)
    }

    /// The first constraint (or domain) that a full assignment violates, in words.
    ///
    /// Backends call this on every solution they return, so a solver bug or a lowering bug
    /// surfaces as [`CpError::WrongSolution`] instead of a wrong answer.
    pub fn violation(&self, values: &[i64]) -> Option<String> {
        if values.len() != self.vars.len() {
            return Some(format!(
                "{} values for {} variables",
                values.len(),
                self.vars.len()
            ));
        }
        for (v, &x) in self.vars.iter().zip(values) {
            if x < v.lb || x > v.ub {
                return Some(format!("{} = {x} outside [{}, {}]", v.name, v.lb, v.ub));
            }
        }
        let lit = |l: &Lit| (values[l.var.as_int().index()] != 0) != l.negated;
        if let Some(b) = self
            .assumptions
            .iter()
            .find(|b| values[b.as_int().index()] == 0)
        {
            return Some(format!(
                "assumption {} is false",
                self.vars[b.as_int().index()].name
            ));
        }
        for (k, c) in self.constraints.iter().enumerate() {
            let ok = match c {
                Constraint::Linear {
                    expr,
                    lb,
                    ub,
                    enforce,
                } => !enforce.iter().all(lit) || (*lb..=*ub).contains(&eval(expr, values)),
                Constraint::BoolOr(lits) => lits.iter().any(lit),
                Constraint::Max { target, exprs } => {
                    exprs.iter().map(|e| eval(e, values)).max() == Some(values[target.index()])
                }
                Constraint::Min { target, exprs } => {
                    exprs.iter().map(|e| eval(e, values)).min() == Some(values[target.index()])
                }
                Constraint::Abs { target, expr } => {
                    eval(expr, values).abs() == values[target.index()]
                }
                Constraint::NoOverlap(ivs) => {
                    let mut spans: Vec<(i64, i64)> = ivs
                        .iter()
                        .filter(|i| i.size > 0)
                        .map(|i| (values[i.start.index()], i.size))
                        .collect();
                    spans.sort_unstable();
                    spans.windows(2).all(|w| w[0].0 + w[0].1 <= w[1].0)
                }
            };
            if !ok {
                let named = |e: &LinearExpr| {
                    e.terms
                        .iter()
                        .map(|&(c, v)| {
                            format!("{c}·{}={}", self.vars[v.index()].name, values[v.index()])
                        })
                        .collect::<Vec<_>>()
                        .join(" + ")
                };
                let detail = match c {
                    Constraint::Abs { target, expr } => format!(
                        "{} = {} but |{} + {}| = {}",
                        self.vars[target.index()].name,
                        values[target.index()],
                        named(expr),
                        expr.offset,
                        eval(expr, values).abs()
                    ),
                    other => format!("{other:?}"),
                };
                return Some(format!("constraint {k} violated: {detail}"));
            }
        }
        None
    }

    /// [`CpError::WrongSolution`] if the result's solution or a pool entry violates the model.
    pub fn verify(&self, backend: &'static str, result: &SolveResult) -> Result<(), CpError> {
        let solution = Some(&result.values).filter(|v| !v.is_empty());
        for values in solution.into_iter().chain(&result.pool) {
            if let Some(detail) = self.violation(values) {
                return Err(CpError::WrongSolution { backend, detail });
            }
        }
        Ok(())
    }

    /// Structural checks that every backend relies on: domains non-empty, variables in range,
    /// interval sizes positive, max/min with at least one expression, literals on Booleans.
    pub fn validate(&self) -> Result<(), CpError> {
        let invalid = |msg: String| Err(CpError::InvalidModel(msg));
        for v in &self.vars {
            if v.lb > v.ub {
                return invalid(format!(
                    "variable {} has empty domain [{}, {}]",
                    v.name, v.lb, v.ub
                ));
            }
        }
        let n = self.vars.len();
        let var_ok = |v: IntVar| v.index() < n;
        let lit_ok =
            |l: &Lit| l.var.as_int().index() < n && self.vars[l.var.as_int().index()].is_bool;
        let expr_ok = |e: &LinearExpr| e.terms.iter().all(|&(_, v)| var_ok(v));
        for c in &self.constraints {
            let ok = match c {
                Constraint::Linear { expr, enforce, .. } => {
                    expr_ok(expr) && enforce.iter().all(lit_ok)
                }
                Constraint::BoolOr(lits) => lits.iter().all(lit_ok),
                Constraint::Max { target, exprs } | Constraint::Min { target, exprs } => {
                    !exprs.is_empty() && var_ok(*target) && exprs.iter().all(expr_ok)
                }
                Constraint::Abs { target, expr } => var_ok(*target) && expr_ok(expr),
                Constraint::NoOverlap(ivs) => ivs.iter().all(|i| var_ok(i.start) && i.size >= 0),
            };
            if !ok {
                return invalid(format!("malformed constraint {c:?}"));
            }
        }
        if let Some(obj) = &self.objective {
            if !expr_ok(obj) {
                return invalid("objective uses an unknown variable".into());
            }
        }
        if self.hints.iter().any(|&(v, _)| !var_ok(v)) {
            return invalid("hint on an unknown variable".into());
        }
        if let Some(s) = &self.strategy {
            if !s.vars.iter().all(|&v| var_ok(v)) {
                return invalid("search strategy uses an unknown variable".into());
            }
        }
        Ok(())
    }
}

/// Evaluate a linear expression on a full assignment.
pub fn eval(expr: &LinearExpr, values: &[i64]) -> i64 {
    expr.terms
        .iter()
        .fold(expr.offset, |acc, &(c, v)| acc + c * values[v.index()])
}
