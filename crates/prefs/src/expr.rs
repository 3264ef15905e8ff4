//! Penalty expressions: one definition, lowered into the CP model and evaluated on schedules.

use prefsched_cp::{LinearExpr, Model};
use prefsched_plan::ScheduleModel;

/// A quantity of a schedule, built from start/end times and "i ends before j starts" indicators.
///
/// The same expression is lowered into the CP model ([`Expr::lower`]) and evaluated directly on
/// start times ([`Expr::evaluate`]); for every solution of the model, the lowered expression's
/// value equals the evaluation on the solution's start times.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Expr {
    /// A constant.
    Const(i64),
    /// Start time of a task (index into the problem's tasks).
    Start(usize),
    /// End time of a task.
    End(usize),
    /// 1 if task `.0` ends no later than task `.1` starts, else 0.
    Before(usize, usize),
    /// Sum of the terms.
    Sum(Vec<Expr>),
    /// `.0 · .1`.
    Scale(i64, Box<Expr>),
    /// `|e|`.
    Abs(Box<Expr>),
    /// Largest of the terms (at least one).
    Max(Vec<Expr>),
    /// Smallest of the terms (at least one).
    Min(Vec<Expr>),
}

impl Expr {
    /// `a − b`.
    pub fn minus(a: Expr, b: Expr) -> Expr {
        Expr::Sum(vec![a, Expr::Scale(-1, Box::new(b))])
    }

    /// Nodes in the expression tree (a leaf counts 1).
    pub fn size(&self) -> usize {
        match self {
            Expr::Const(_) | Expr::Start(_) | Expr::End(_) | Expr::Before(..) => 1,
            Expr::Scale(_, e) | Expr::Abs(e) => 1 + e.size(),
            Expr::Sum(es) | Expr::Max(es) | Expr::Min(es) => {
                1 + es.iter().map(Expr::size).sum::<usize>()
            }
        }
    }

    /// Add the tasks the expression mentions to `out`.
    pub fn tasks(&self, out: &mut std::collections::BTreeSet<usize>) {
        match self {
            Expr::Const(_) => {}
            Expr::Start(i) | Expr::End(i) => {
                out.insert(*i);
            }
            Expr::Before(i, j) => {
                out.insert(*i);
                out.insert(*j);
            }
            Expr::Scale(_, e) | Expr::Abs(e) => e.tasks(out),
            Expr::Sum(es) | Expr::Max(es) | Expr::Min(es) => es.iter().for_each(|e| e.tasks(out)),
        }
    }

    /// `max(e, 0)`.
    pub fn positive_part(e: Expr) -> Expr {
        Expr::Max(vec![e, Expr::Const(0)])
    }

    /// The value on start times indexed like the problem's tasks. Saturating: on plans read
    /// from a file with times near the largest allowed, a grouping's sum of gaps can pass the
    /// 64 bits; it then reads as the largest value instead of wrapping round to a negative one
    /// (which read as a satisfaction of −141333569271173 %). Exact when no partial sum leaves
    /// the 64 bits (every plan a solver returns within the instance limits).
    pub fn evaluate(&self, durations: &[i64], starts: &[i64]) -> i64 {
        match self {
            Expr::Const(c) => *c,
            Expr::Start(i) => starts[*i],
            Expr::End(i) => starts[*i].saturating_add(durations[*i]),
            Expr::Before(i, j) => i64::from(starts[*i].saturating_add(durations[*i]) <= starts[*j]),
            Expr::Sum(es) => es.iter().fold(0_i64, |acc, e| {
                acc.saturating_add(e.evaluate(durations, starts))
            }),
            Expr::Scale(k, e) => k.saturating_mul(e.evaluate(durations, starts)),
            Expr::Abs(e) => e.evaluate(durations, starts).saturating_abs(),
            Expr::Max(es) => es
                .iter()
                .map(|e| e.evaluate(durations, starts))
                .max()
                .unwrap_or(0),
            Expr::Min(es) => es
                .iter()
                .map(|e| e.evaluate(durations, starts))
                .min()
                .unwrap_or(0),
        }
    }

    /// A linear expression over `sm`'s variables equal to `self` in every solution: abs, max and
    /// min become exactly-constrained auxiliary variables, indicators reified Booleans.
    pub fn lower(&self, sm: &mut ScheduleModel) -> LinearExpr {
        match self {
            Expr::Const(c) => LinearExpr::constant(*c),
            Expr::Start(i) => LinearExpr::from(sm.starts[*i]),
            Expr::End(i) => sm.end(*i),
            Expr::Before(i, j) => {
                let b = sm.model.new_bool(format!("before_{i}_{j}"));
                // b ⇔ s_j − e_i ≥ 0
                let gap = LinearExpr::from(sm.starts[*j]) - sm.end(*i);
                sm.model.add_reified_linear(b, gap, 0, i64::MAX);
                LinearExpr::from(b)
            }
            Expr::Sum(es) => es
                .iter()
                .fold(LinearExpr::default(), |acc, e| acc + e.lower(sm)),
            Expr::Scale(k, e) => e.lower(sm) * *k,
            Expr::Abs(e) => {
                let inner = e.lower(sm);
                let (lo, hi) = sm.model.expr_bounds(&inner);
                let t = sm.model.new_int(0, lo.abs().max(hi.abs()), "abs");
                sm.model.add_abs(t, inner);
                LinearExpr::from(t)
            }
            Expr::Max(es) | Expr::Min(es) => {
                let parts: Vec<LinearExpr> = es.iter().map(|e| e.lower(sm)).collect();
                let (lo, hi) = hull(&sm.model, &parts);
                let is_max = matches!(self, Expr::Max(_));
                let t = sm.model.new_int(lo, hi, if is_max { "max" } else { "min" });
                if is_max {
                    sm.model.add_max(t, parts);
                } else {
                    sm.model.add_min(t, parts);
                }
                LinearExpr::from(t)
            }
        }
    }
}

/// Smallest lower and largest upper bound of some expressions.
fn hull(model: &Model, parts: &[LinearExpr]) -> (i64, i64) {
    parts
        .iter()
        .map(|p| model.expr_bounds(p))
        .fold((i64::MAX, i64::MIN), |(a, b), (lo, hi)| {
            (a.min(lo), b.max(hi))
        })
}
