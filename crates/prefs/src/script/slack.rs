//! From script values to penalty expressions: slack variables replaced by the expressions
//! that bind them, sizes, depths and magnitudes checked.

use prefsched_model::Problem;
use rhai::Position;

use super::errors::*;
use super::sandbox::*;
use super::values::*;
use super::*;
use crate::expr::Expr;
use crate::HardConstraint;

/// Counts nodes visited by every walk, so that no expression, however shared, costs more than
/// the node limit to expand.
pub(super) struct Budget {
    left: u64,
    max: u64,
}

impl Budget {
    fn take(&mut self, n: u64) -> Result<(), ScriptErrorKind> {
        if n > self.left {
            return Err(ScriptErrorKind::Size(format!(
                "the penalty expressions have more than {} nodes (slack variables expanded)",
                self.max
            )));
        }
        self.left -= n;
        Ok(())
    }
}

/// The non-sum operands of a (nested) sum, left to right, without recursion.
pub(super) fn sum_operands(ex: &Ex) -> Vec<Ex> {
    let mut out = Vec::new();
    let mut stack = vec![ex.clone()];
    while let Some(e) = stack.pop() {
        if e.0.op == Op::Sum {
            stack.extend(e.0.children.iter().rev().cloned());
        } else {
            out.push(e);
        }
    }
    out
}

/// The slack variables an expression mentions.
pub(super) fn slacks_in(
    ex: &Ex,
    budget: &mut Budget,
    out: &mut Vec<usize>,
) -> Result<(), ScriptErrorKind> {
    let mut stack = vec![ex.clone()];
    while let Some(e) = stack.pop() {
        budget.take(1)?;
        if let Op::Slack(id) = e.0.op {
            out.push(id);
        }
        stack.extend(e.0.children.iter().cloned());
    }
    Ok(())
}

/// `ex` as an [`Expr`], slack variables replaced by their resolved expressions.
pub(super) fn convert(
    ex: &Ex,
    resolved: &[Option<Expr>],
    budget: &mut Budget,
) -> Result<Expr, ScriptErrorKind> {
    budget.take(1)?;
    let n = &ex.0;
    let child = |k: usize, budget: &mut Budget| convert(&n.children[k], resolved, budget);
    let all = |budget: &mut Budget| -> Result<Vec<Expr>, ScriptErrorKind> {
        n.children
            .iter()
            .map(|c| convert(c, resolved, budget))
            .collect()
    };
    Ok(match n.op {
        Op::Const(c) => Expr::Const(c),
        Op::Start(i) => Expr::Start(i),
        Op::End(i) => Expr::End(i),
        Op::Before(i, j) => Expr::Before(i, j),
        Op::Slack(id) => {
            // Slacks are resolved in dependency order, so this is always there.
            let e = resolved.get(id).cloned().flatten().ok_or_else(|| {
                ScriptErrorKind::Runtime("a slack variable is used before it is bound".into())
            })?;
            budget.take(e.size() as u64)?;
            e
        }
        Op::Sum => Expr::Sum(
            sum_operands(ex)
                .iter()
                .map(|c| convert(c, resolved, budget))
                .collect::<Result<_, _>>()?,
        ),
        Op::Scale(k) => Expr::Scale(k, Box::new(child(0, budget)?)),
        Op::Abs => Expr::Abs(Box::new(child(0, budget)?)),
        Op::Max => Expr::Max(all(budget)?),
        Op::Min => Expr::Min(all(budget)?),
    })
}

pub(super) fn expr_depth(e: &Expr) -> u32 {
    match e {
        Expr::Const(_) | Expr::Start(_) | Expr::End(_) | Expr::Before(..) => 1,
        Expr::Scale(_, e) | Expr::Abs(e) => 1 + expr_depth(e),
        Expr::Sum(es) | Expr::Max(es) | Expr::Min(es) => {
            1 + es.iter().map(expr_depth).max().unwrap_or(0)
        }
    }
}

/// The range of `e` over every plan that ends by `horizon`, in i128 (no overflow possible for
/// expressions of bounded size and i64 leaves... checked against [`MAX_MAGNITUDE`] by callers).
pub(super) fn range(e: &Expr, durations: &[i64], horizon: i64) -> (i128, i128) {
    let h = i128::from(horizon);
    match e {
        Expr::Const(c) => (i128::from(*c), i128::from(*c)),
        Expr::Start(i) => (0, (h - i128::from(durations[*i])).max(0)),
        Expr::End(i) => (i128::from(durations[*i]), h.max(i128::from(durations[*i]))),
        Expr::Before(..) => (0, 1),
        Expr::Sum(es) => es.iter().fold((0, 0), |(lo, hi), e| {
            let (a, b) = range(e, durations, horizon);
            (clamp(lo + a), clamp(hi + b))
        }),
        Expr::Scale(k, e) => {
            let (a, b) = range(e, durations, horizon);
            let k = i128::from(*k);
            (clamp((k * a).min(k * b)), clamp((k * a).max(k * b)))
        }
        Expr::Abs(e) => {
            let (a, b) = range(e, durations, horizon);
            if a >= 0 {
                (a, b)
            } else if b <= 0 {
                (-b, -a)
            } else {
                (0, (-a).max(b))
            }
        }
        Expr::Max(es) | Expr::Min(es) => {
            let rs: Vec<(i128, i128)> = es.iter().map(|e| range(e, durations, horizon)).collect();
            let pick = |v: &mut dyn Iterator<Item = i128>| {
                if matches!(e, Expr::Max(_)) {
                    v.max().unwrap_or(0)
                } else {
                    v.min().unwrap_or(0)
                }
            };
            (
                pick(&mut rs.iter().map(|r| r.0)),
                pick(&mut rs.iter().map(|r| r.1)),
            )
        }
    }
}

/// Keeps interval arithmetic finite; anything this large is rejected anyway.
pub(super) fn clamp(x: i128) -> i128 {
    x.clamp(-(1 << 100), 1 << 100)
}

pub(super) fn check_magnitude(
    e: &Expr,
    durations: &[i64],
    horizon: i64,
    line: usize,
) -> Result<(i128, i128), ScriptError> {
    let r = range(e, durations, horizon);
    if r.0.abs() > MAX_MAGNITUDE || r.1.abs() > MAX_MAGNITUDE {
        return Err(ScriptError::at_line(
            line,
            ScriptErrorKind::Size(format!(
                "this penalty can reach {}, beyond ±{MAX_MAGNITUDE}",
                if r.1.abs() > r.0.abs() { r.1 } else { r.0 }
            )),
        ));
    }
    Ok(r)
}

pub(super) fn check_depth(e: &Expr, line: usize) -> Result<(), ScriptError> {
    if expr_depth(e) > 2 * MAX_EXPR_DEPTH {
        return Err(ScriptError::at_line(
            line,
            ScriptErrorKind::Depth(format!(
                "with slack variables expanded, a penalty is nested more than {} levels",
                2 * MAX_EXPR_DEPTH
            )),
        ));
    }
    Ok(())
}

/// Slack variables replaced by their bindings (in dependency order), then every term and
/// constraint converted and checked.
pub(super) fn resolve(
    problem: &Problem,
    horizon: i64,
    state: State,
    limits: &ScriptLimits,
) -> Result<ScriptOutput, ScriptError> {
    if state.soft.is_empty() && state.hard.is_empty() {
        return Err(ScriptError {
            line: None,
            column: None,
            kind: ScriptErrorKind::Empty,
        });
    }
    let durations: Vec<i64> = problem.tasks.iter().map(|t| t.duration).collect();
    let mut budget = Budget {
        left: limits.max_expr_nodes.saturating_mul(4),
        max: limits.max_expr_nodes,
    };
    let n = state.slacks.len();
    let err = |line: usize| move |kind: ScriptErrorKind| ScriptError::at_line(line, kind);
    // Dependencies: slack → the slacks its binding mentions.
    let mut deps: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (id, s) in state.slacks.iter().enumerate() {
        match &s.binding {
            Binding::None => {
                return Err(ScriptError::new(
                    s.pos,
                    ScriptErrorKind::Runtime(format!(
                        "slack variable {:?} has no value: bind it with add_equality, \
                         add_abs_equality, add_max_equality, add_min_equality or \
                         apply_constraint({} >= …)",
                        s.name, s.name
                    )),
                ))
            }
            Binding::Equal(e, line) => {
                slacks_in(e, &mut budget, &mut deps[id]).map_err(err(*line))?
            }
            Binding::Lower(bs) => {
                for (e, line) in bs {
                    slacks_in(e, &mut budget, &mut deps[id]).map_err(err(*line))?;
                }
            }
        }
    }
    // Kahn's algorithm: a slack is resolved once all it depends on are.
    let mut users: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut waiting: Vec<usize> = vec![0; n];
    for (id, ds) in deps.iter().enumerate() {
        for &d in ds {
            users[d].push(id);
            waiting[id] += 1;
        }
    }
    let mut ready: Vec<usize> = (0..n).filter(|&i| waiting[i] == 0).collect();
    let mut resolved: Vec<Option<Expr>> = vec![None; n];
    let mut hard = Vec::new();
    let mut done = 0;
    while let Some(id) = ready.pop() {
        done += 1;
        let s = &state.slacks[id];
        let (e, line) = match &s.binding {
            Binding::Equal(e, line) => (
                convert(e, &resolved, &mut budget).map_err(err(*line))?,
                *line,
            ),
            Binding::Lower(bs) => {
                let mut parts = vec![Expr::Const(s.lb)];
                for (e, line) in bs {
                    parts.push(convert(e, &resolved, &mut budget).map_err(err(*line))?);
                }
                (Expr::Max(parts), bs[0].1)
            }
            Binding::None => continue, // rejected above
        };
        check_depth(&e, line)?;
        let (lo, hi) = check_magnitude(&e, &durations, horizon, line)?;
        if lo < i128::from(s.lb) || hi > i128::from(s.ub) {
            hard.push(HardConstraint {
                expr: e.clone(),
                min: s.lb,
                max: s.ub,
                origin: format!(
                    "line {}: slack variable {:?} within [{}, {}]",
                    s.pos.line().unwrap_or(0),
                    s.name,
                    s.lb,
                    s.ub
                ),
            });
        }
        resolved[id] = Some(e);
        for &u in &users[id] {
            waiting[u] -= 1;
            if waiting[u] == 0 {
                ready.push(u);
            }
        }
    }
    if done < n {
        let (pos, name) = (0..n)
            .find(|&i| resolved[i].is_none())
            .map_or((Position::NONE, String::new()), |i| {
                (state.slacks[i].pos, state.slacks[i].name.clone())
            });
        return Err(ScriptError::new(
            pos,
            ScriptErrorKind::Runtime(format!(
                "slack variable {name:?} is defined in terms of itself (a cycle of bindings)"
            )),
        ));
    }
    let mut soft = Vec::new();
    // The most all soft terms together can reach.
    let mut sum: i128 = 0;
    for (e, weight, line) in &state.soft {
        let expr = convert(e, &resolved, &mut budget).map_err(err(*line))?;
        check_depth(&expr, *line)?;
        let (lo, hi) = check_magnitude(&expr, &durations, horizon, *line)?;
        let w = i128::from(*weight);
        if (w * lo).abs() > MAX_MAGNITUDE || (w * hi).abs() > MAX_MAGNITUDE {
            return Err(ScriptError::at_line(
                *line,
                ScriptErrorKind::Size(format!(
                    "weight {weight} makes this penalty exceed ±{MAX_MAGNITUDE}"
                )),
            ));
        }
        sum += w * lo.abs().max(hi.abs());
        soft.push(SoftTerm {
            expr,
            weight: *weight,
        });
    }
    for (c, line) in &state.hard {
        let lhs = convert(&c.lhs, &resolved, &mut budget).map_err(err(*line))?;
        let rhs = convert(&c.rhs, &resolved, &mut budget).map_err(err(*line))?;
        let expr = Expr::minus(lhs, rhs);
        check_depth(&expr, *line)?;
        check_magnitude(&expr, &durations, horizon, *line)?;
        let (min, max) = match c.cmp {
            Cmp::Le => (i64::MIN, 0),
            Cmp::Lt => (i64::MIN, -1),
            Cmp::Ge => (0, i64::MAX),
            Cmp::Gt => (1, i64::MAX),
            Cmp::Eq => (0, 0),
        };
        hard.push(HardConstraint {
            expr,
            min,
            max,
            origin: format!("line {line}: {}", describe_cmp(c.cmp)),
        });
    }
    if sum > MAX_MAGNITUDE {
        return Err(ScriptError {
            line: None,
            column: None,
            kind: ScriptErrorKind::Size(format!(
                "the penalty terms together can reach {sum}, beyond ±{MAX_MAGNITUDE}"
            )),
        });
    }
    let mut tasks = std::collections::BTreeSet::new();
    soft.iter().for_each(|t| t.expr.tasks(&mut tasks));
    hard.iter().for_each(|h| h.expr.tasks(&mut tasks));
    Ok(ScriptOutput {
        soft,
        hard,
        tasks: tasks.len(),
    })
}

pub(super) fn describe_cmp(c: Cmp) -> &'static str {
    match c {
        Cmp::Le => "hard constraint a <= b",
        Cmp::Lt => "hard constraint a < b",
        Cmp::Ge => "hard constraint a >= b",
        Cmp::Gt => "hard constraint a > b",
        Cmp::Eq => "hard constraint a == b",
    }
}
