//! Script-side values: tasks, expression nodes, constraints, slack variables, and the state
//! a script builds.

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::fmt;
use std::rc::Rc;

use prefsched_model::{FeatureValue, Problem};
use rhai::{Dynamic, EvalAltResult, NativeCallContext, Position};

use super::*;

/// A task handle: index into the problem's tasks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct TaskRef(pub(super) usize);

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Op {
    Const(i64),
    Start(usize),
    End(usize),
    Before(usize, usize),
    Slack(usize),
    Sum,
    Scale(i64),
    Abs,
    Max,
    Min,
}

/// An expression node built by a script; children are shared, so copies are cheap.
pub(super) struct Node {
    pub(super) op: Op,
    pub(super) children: Vec<Ex>,
    /// Tree size (shared children counted each time), saturating.
    pub(super) size: u64,
    /// Depth once sums of sums are flattened.
    pub(super) depth: u32,
}

impl Drop for Node {
    // Iterative, so that a long chain `total = total + x` does not overflow the stack.
    fn drop(&mut self) {
        let mut stack = std::mem::take(&mut self.children);
        while let Some(ex) = stack.pop() {
            if let Ok(mut node) = Rc::try_unwrap(ex.0) {
                stack.append(&mut node.children);
            }
        }
    }
}

/// The script's `Expr` type.
#[derive(Clone)]
pub(super) struct Ex(pub(super) Rc<Node>);

impl fmt::Debug for Ex {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Expr({:?}, {} nodes)", self.0.op, self.0.size)
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Cmp {
    Le,
    Lt,
    Ge,
    Gt,
    Eq,
}

/// The script's `Constraint` type: `lhs cmp rhs`.
#[derive(Clone, Debug)]
pub(super) struct Constraint {
    pub(super) lhs: Ex,
    pub(super) cmp: Cmp,
    pub(super) rhs: Ex,
}

#[derive(Clone, Debug)]
pub(super) enum Binding {
    None,
    Equal(Ex, usize),
    Lower(Vec<(Ex, usize)>),
}

#[derive(Clone, Debug)]
pub(super) struct Slack {
    pub(super) name: String,
    pub(super) lb: i64,
    pub(super) ub: i64,
    pub(super) pos: Position,
    pub(super) binding: Binding,
}

#[derive(Default)]
pub(super) struct State {
    pub(super) slacks: Vec<Slack>,
    pub(super) soft: Vec<(Ex, i64, usize)>,
    pub(super) hard: Vec<(Constraint, usize)>,
}

pub(super) struct Ctx {
    pub(super) problem: Problem,
    pub(super) horizon: i64,
    pub(super) max_nodes: u64,
    pub(super) state: RefCell<State>,
}

pub(super) type Fallible<T> = Result<T, Box<EvalAltResult>>;

pub(super) fn fail<T>(msg: impl Into<String>) -> Fallible<T> {
    Err(Box::new(EvalAltResult::ErrorRuntime(
        Dynamic::from(msg.into()),
        Position::NONE,
    )))
}

pub(super) fn fail_at<T>(ctx: &NativeCallContext, msg: impl Into<String>) -> Fallible<T> {
    Err(Box::new(EvalAltResult::ErrorRuntime(
        Dynamic::from(msg.into()),
        ctx.call_position(),
    )))
}

pub(super) fn line_of(ctx: &NativeCallContext) -> usize {
    ctx.call_position().line().unwrap_or(0)
}

impl Ctx {
    pub(super) fn node(&self, op: Op, children: Vec<Ex>) -> Fallible<Ex> {
        let size = children
            .iter()
            .fold(1u64, |acc, c| acc.saturating_add(c.0.size));
        let depth = 1 + children
            .iter()
            .map(|c| {
                if op == Op::Sum && c.0.op == Op::Sum {
                    c.0.depth - 1
                } else {
                    c.0.depth
                }
            })
            .max()
            .unwrap_or(0);
        if size > self.max_nodes {
            return Err(Box::new(EvalAltResult::ErrorDataTooLarge(
                format!("{NODES_MESSAGE} (over {} nodes)", self.max_nodes),
                Position::NONE,
            )));
        }
        if depth > MAX_EXPR_DEPTH {
            return fail(format!(
                "penalty expression nested more than {MAX_EXPR_DEPTH} levels deep"
            ));
        }
        Ok(Ex(Rc::new(Node {
            op,
            children,
            size,
            depth,
        })))
    }

    pub(super) fn leaf(&self, op: Op) -> Ex {
        Ex(Rc::new(Node {
            op,
            children: Vec::new(),
            size: 1,
            depth: 1,
        }))
    }

    pub(super) fn task_count(&self) -> usize {
        self.problem.tasks.len()
    }

    pub(super) fn task_by_id(&self, id: &str) -> Fallible<TaskRef> {
        match self.problem.task_index(id) {
            Some(i) => Ok(TaskRef(i)),
            None => fail(format!(
                "no task {id:?} (the problem has {} tasks, e.g. {})",
                self.task_count(),
                self.problem
                    .tasks
                    .iter()
                    .take(3)
                    .map(|t| format!("{:?}", t.id))
                    .collect::<Vec<_>>()
                    .join(", ")
            )),
        }
    }

    /// A task given as a handle or an id.
    pub(super) fn task_arg(&self, d: &Dynamic) -> Fallible<TaskRef> {
        if let Some(t) = d.clone().try_cast::<TaskRef>() {
            Ok(t)
        } else if d.is_string() {
            self.task_by_id(&d.to_string())
        } else {
            fail(format!(
                "expected a task (or a task id), got {}",
                d.type_name()
            ))
        }
    }

    /// An expression operand: an `Expr` or an integer.
    pub(super) fn operand(&self, d: &Dynamic) -> Fallible<Ex> {
        if let Some(e) = d.clone().try_cast::<Ex>() {
            Ok(e)
        } else if let Ok(i) = d.as_int() {
            Ok(self.leaf(Op::Const(i)))
        } else {
            fail(format!(
                "expected an expression or an integer, got {}",
                d.type_name()
            ))
        }
    }

    pub(super) fn operands(&self, items: &[Dynamic]) -> Fallible<Vec<Ex>> {
        items.iter().map(|d| self.operand(d)).collect()
    }

    pub(super) fn add(&self, a: Ex, b: Ex) -> Fallible<Ex> {
        self.node(Op::Sum, vec![a, b])
    }

    pub(super) fn scale(&self, k: i64, a: Ex) -> Fallible<Ex> {
        self.node(Op::Scale(k), vec![a])
    }

    pub(super) fn sub(&self, a: Ex, b: Ex) -> Fallible<Ex> {
        let nb = self.scale(-1, b)?;
        self.add(a, nb)
    }

    pub(super) fn extremum(&self, op: Op, items: Vec<Ex>) -> Fallible<Ex> {
        if items.is_empty() {
            let name = if op == Op::Max { "max" } else { "min" };
            return fail(format!("{name} of an empty array"));
        }
        self.node(op, items)
    }

    pub(super) fn feature_values(
        &self,
        feature: &str,
    ) -> Fallible<BTreeMap<FeatureValue, Vec<usize>>> {
        let p = &self.problem;
        let mut sets: BTreeMap<FeatureValue, Vec<usize>> = BTreeMap::new();
        if feature == "agent" {
            for (i, t) in p.tasks.iter().enumerate() {
                sets.entry(FeatureValue::Str(p.agents[t.agent].id.clone()))
                    .or_default()
                    .push(i);
            }
            return Ok(sets);
        }
        if !p.feature_names().iter().any(|f| f == feature) {
            return fail(format!(
                "unknown feature {feature:?}; the tasks have: {} (and \"agent\")",
                p.feature_names().join(", ")
            ));
        }
        for (i, t) in p.tasks.iter().enumerate() {
            if let Some(v) = t.features.get(feature) {
                sets.entry(v.clone()).or_default().push(i);
            }
        }
        Ok(sets)
    }

    fn slack_of(&self, e: &Ex) -> Option<usize> {
        match e.0.op {
            Op::Slack(id) => Some(id),
            _ => None,
        }
    }

    pub(super) fn bind_equal(
        &self,
        ctx: &NativeCallContext,
        slack: &Ex,
        e: Ex,
        what: &str,
    ) -> Fallible<()> {
        let Some(id) = self.slack_of(slack) else {
            return fail_at(
                ctx,
                format!(
                    "{what}: the first argument must be a slack variable (create_slack_variable)"
                ),
            );
        };
        let line = line_of(ctx);
        let mut st = self.state.borrow_mut();
        let s = &mut st.slacks[id];
        match &s.binding {
            Binding::None => {
                s.binding = Binding::Equal(e, line);
                Ok(())
            }
            Binding::Equal(_, l) => fail_at(
                ctx,
                format!("slack variable {:?} is already defined (line {l})", s.name),
            ),
            Binding::Lower(b) => fail_at(
                ctx,
                format!(
                    "slack variable {:?} already has lower bounds (line {}); define it either by \
                     one equality or by lower bounds",
                    s.name, b[0].1
                ),
            ),
        }
    }

    pub(super) fn record(&self, ctx: &NativeCallContext, e: Ex, weight: i64) -> Fallible<()> {
        if weight <= 0 {
            return fail_at(
                ctx,
                format!("weight must be a positive integer, got {weight}"),
            );
        }
        self.state.borrow_mut().soft.push((e, weight, line_of(ctx)));
        Ok(())
    }

    pub(super) fn record_items<'a>(
        &self,
        ctx: &NativeCallContext,
        items: impl Iterator<Item = &'a Dynamic>,
        weight: i64,
    ) -> Fallible<()> {
        let items: Vec<Dynamic> = items.cloned().collect();
        let terms = self.operands(&items)?;
        let e = self.node(Op::Sum, terms)?;
        self.record(ctx, e, weight)
    }

    pub(super) fn violation(&self, c: &Constraint) -> Fallible<Ex> {
        let zero = || self.leaf(Op::Const(0));
        let pos = |e: Ex| self.node(Op::Max, vec![e, zero()]);
        let diff = |a: &Ex, b: &Ex, plus: i64| -> Fallible<Ex> {
            let d = self.sub(a.clone(), b.clone())?;
            if plus == 0 {
                Ok(d)
            } else {
                self.add(d, self.leaf(Op::Const(plus)))
            }
        };
        match c.cmp {
            Cmp::Le => pos(diff(&c.lhs, &c.rhs, 0)?),
            Cmp::Lt => pos(diff(&c.lhs, &c.rhs, 1)?),
            Cmp::Ge => pos(diff(&c.rhs, &c.lhs, 0)?),
            Cmp::Gt => pos(diff(&c.rhs, &c.lhs, 1)?),
            Cmp::Eq => self.node(Op::Abs, vec![diff(&c.lhs, &c.rhs, 0)?]),
        }
    }

    /// A hard constraint, or a slack's lower bound (`d >= e` / `e <= d` on a slack variable
    /// without an equality), or a slack's equality (`d == e` on an unbound slack).
    pub(super) fn constrain(&self, ctx: &NativeCallContext, c: Constraint) -> Fallible<()> {
        let line = line_of(ctx);
        let bound = match (c.cmp, self.slack_of(&c.lhs), self.slack_of(&c.rhs)) {
            (Cmp::Ge, Some(id), _) => Some((id, c.rhs.clone())),
            (Cmp::Le, _, Some(id)) => Some((id, c.lhs.clone())),
            (Cmp::Eq, Some(id), _) => {
                let unbound = matches!(self.state.borrow().slacks[id].binding, Binding::None);
                if unbound {
                    return self.bind_equal(ctx, &c.lhs, c.rhs.clone(), "==");
                }
                None
            }
            _ => None,
        };
        if let Some((id, e)) = bound {
            let mut st = self.state.borrow_mut();
            let s = &mut st.slacks[id];
            match &mut s.binding {
                Binding::None => {
                    s.binding = Binding::Lower(vec![(e, line)]);
                    return Ok(());
                }
                Binding::Lower(b) => {
                    b.push((e, line));
                    return Ok(());
                }
                // A slack defined by an equality is just its expression: a hard constraint.
                Binding::Equal(..) => {}
            }
        }
        self.state.borrow_mut().hard.push((c, line));
        Ok(())
    }
}
