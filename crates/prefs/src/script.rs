//! Sandboxed preference scripts: for what the templates cannot say, a small [rhai] program that
//! builds penalty expressions from the paper's primitives (Section VI-B, Fig. 3). A script
//! never sees the solver: it only *produces* [`Expr`]s and hard constraints, which are then
//! lowered and evaluated like every other preference.
//!
//! # The primitives
//!
//! Task sets and task variables:
//! - `initialize(feature)` → a map from each value of the feature (as a string: `"red"`,
//!   `"true"`, `"2"`) to the array of its tasks; `initialize("agent")` maps agent ids to their
//!   tasks. `initialize(feature, value)` → the array of tasks with that value (a string, bool
//!   or integer); a value no task has is an error that lists the feature's values.
//! - `tasks()` → every task; `task(id)` → one task by id.
//! - A task has `t.id`, `t.agent`, `t.duration`, `t.features` (a map), `t.start`, `t.end`;
//!   tasks compare with `==` / `!=`.
//! - `get_task_variables(t)` → `[start, duration, end]` (start and end are expressions, the
//!   duration an integer); `t` may be a task or a task id. `start(t)`, `end(t)`,
//!   `before(i, j)` (1 if i ends no later than j starts, else 0) and `horizon()` (the latest end
//!   a plan may have) too.
//!
//! Expressions (type `Expr`): `+` and `-` of expressions and integers, `*` by an integer,
//! unary `-`, `abs(e)`, `max(a, b)`, `min(a, b)`, `max(array)`, `min(array)`, `sum(array)`.
//! Comparisons `a <= b`, `a < b`, `a >= b`, `a > b`, `a == b` (at least one side an expression)
//! make a `Constraint`.
//!
//! Slack variables, `create_slack_variable(name, lb, ub)`, are named integers in `[lb, ub]`
//! that get their value from what binds them (see below):
//! - `add_equality(d, e)`: d = e; `add_abs_equality(d, e)`: d = |e|;
//!   `add_max_equality(d, [e…])`, `add_min_equality(d, [e…])` (CP-SAT's names);
//! - `apply_constraint(d >= e)` (or `e <= d`) on a slack without an equality: a lower bound;
//!   `apply_constraint(d == e)` on an unbound slack: `add_equality(d, e)`.
//!
//! Recording what the preference costs:
//! - `apply_constraint(e)`, `apply_constraint(e, w)`: a soft penalty term w·e (w ≥ 1,
//!   default 1); `e` may also be an array or a map of expressions (the paper's
//!   `indicator_variables`), meaning their sum;
//! - `apply_constraint(a <= b)` (any comparison): a hard constraint on every plan;
//!   `apply_constraint(a <= b, w)`: soft, w times the violation (`max(0, a − b)`;
//!   `|a − b|` for `==`).
//!
//! The paper's Fig. 3 ("inspection tasks as close together as possible") reads:
//!
//! ```
//! # use prefsched_prefs::script::{run_script, ScriptLimits};
//! # let p = prefsched_model::load_problem(std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/case-study.json"))).unwrap();
//! let source = r#"
//!     let task_sets = initialize("inspection");
//!     let indicator_variables = #{};
//!     for i in task_sets["true"] {
//!         for j in task_sets["true"] {
//!             if i != j {
//!                 let diff_ij = create_slack_variable(`diff_${i.id}_${j.id}`, -100000, 100000);
//!                 let diff_ij_abs = create_slack_variable(`abs_${i.id}_${j.id}`, 0, 100000);
//!                 let task_i_end = get_task_variables(i)[2];
//!                 let task_j_start = get_task_variables(j)[0];
//!                 add_equality(diff_ij, task_j_start - task_i_end);
//!                 add_abs_equality(diff_ij_abs, diff_ij);
//!                 indicator_variables[`${i.id},${j.id}`] = diff_ij_abs;
//!             }
//!         }
//!     }
//!     apply_constraint(indicator_variables);
//! "#;
//! let out = run_script(&p, source, 260, &ScriptLimits::default()).unwrap();
//! assert_eq!(out.soft.len(), 1);
//! assert!(out.hard.is_empty());
//! ```
//!
//! # How a slack variable becomes an expression
//!
//! A slack is never a free solver variable: it is replaced by the exact expression that binds
//! it, so the penalty the solver reports equals the penalty evaluated on the schedule, always.
//! An equality gives that expression directly (d = |s_j − e_i| is `Abs`); lower bounds
//! `d ≥ e₁, …, d ≥ e_k` give `max(lb, e₁, …, e_k)`, the value a minimisation would choose
//! (so "d ≥ a − b and d ≥ b − a, minimise d" is |a − b|). A slack that nothing binds, bound
//! twice by equalities, bound circularly, or bound by an equality after a lower bound, is an
//! error. Where the binding expression can leave `[lb, ub]` on some plan, `lb ≤ d ≤ ub` becomes
//! a hard constraint (as in the CP model); the paper's wide ±100000 bounds never do.
//!
//! # The sandbox
//!
//! [`Engine::new_raw`] with only the arithmetic, logic, string, array, map, iterator and
//! function-pointer packages: no clock (`timestamp`), no `sleep`, no files, no modules
//! (`import`), `eval` disabled, `print`/`debug` dropped. Limits ([`ScriptLimits`]) on
//! operations, wall time, call depth, expression depth, string, array and map sizes, and on
//! the size of the penalty expressions built. Every failure is a [`ScriptError`] with the line
//! and column where it happened.

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::fmt;
use std::rc::Rc;
use std::time::{Duration, Instant};

use prefsched_model::{FeatureValue, Problem};
use rhai::packages::{
    ArithmeticPackage, BasicArrayPackage, BasicFnPackage, BasicIteratorPackage, BasicMapPackage,
    BasicMathPackage, BasicStringPackage, LogicPackage, MoreStringPackage, Package,
};
use rhai::{
    Array, Dynamic, Engine, EvalAltResult, Map, NativeCallContext, ParseErrorType, Position,
};

use crate::expr::Expr;
use crate::HardConstraint;

/// The sandbox's limits; every one, when reached, stops the script with a [`ScriptError`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ScriptLimits {
    /// Operations (rhai's unit of work: about one per expression evaluated).
    pub max_operations: u64,
    /// Wall-clock time.
    pub max_time: Duration,
    /// Nested function calls.
    pub max_call_levels: usize,
    /// Nesting depth of the script's own expressions (top level, inside functions).
    pub max_expr_depth: (usize, usize),
    /// Characters of one string.
    pub max_string_size: usize,
    /// Elements of one array (nested arrays included).
    pub max_array_size: usize,
    /// Entries of one map.
    pub max_map_size: usize,
    /// Entries plus string bytes (map keys included) of one variable's value, checked (with
    /// the map size) every 1024 variable reads: rhai does not check a map that grows by
    /// `m[key] = value`.
    pub max_value_size: usize,
    /// Nodes of all penalty expressions together (slack variables expanded).
    pub max_expr_nodes: u64,
}

impl Default for ScriptLimits {
    fn default() -> Self {
        ScriptLimits {
            max_operations: 2_000_000,
            max_time: Duration::from_secs(3),
            max_call_levels: 32,
            max_expr_depth: (64, 32),
            max_string_size: 10_000,
            max_array_size: 100_000,
            max_map_size: 100_000,
            max_value_size: 2_000_000,
            max_expr_nodes: 1_000_000,
        }
    }
}

/// How a penalty expression that outgrew `max_expr_nodes` is reported.
const NODES_MESSAGE: &str = "a penalty expression";
/// Nesting depth a penalty expression may have (a sum of sums counts once).
const MAX_EXPR_DEPTH: u32 = 64;
/// Largest magnitude any penalty (or part of one) may reach on a plan within the horizon.
const MAX_MAGNITUDE: i128 = 1_000_000_000_000;

/// What went wrong in a script, and where.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{}{kind}", at(*line, *column))]
pub struct ScriptError {
    /// 1-based line, when known.
    pub line: Option<usize>,
    /// 1-based column, when known.
    pub column: Option<usize>,
    /// What is wrong.
    pub kind: ScriptErrorKind,
}

fn at(line: Option<usize>, column: Option<usize>) -> String {
    match (line, column) {
        (Some(l), Some(c)) => format!("line {l}, column {c}: "),
        (Some(l), None) => format!("line {l}: "),
        _ => String::new(),
    }
}

/// The kinds of script failure.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ScriptErrorKind {
    /// The script does not parse.
    #[error("syntax error: {0}")]
    Syntax(String),
    /// Something the sandbox forbids (`eval`, `import`, …).
    #[error("not allowed in a preference script: {0}")]
    NotAllowed(String),
    /// A function that does not exist here (files, clock, network and printing are not
    /// available).
    #[error(
        "no function {0} in the sandbox (no files, clock, network or modules); the primitives \
         are initialize, tasks, task, get_task_variables, start, end, before, horizon, \
         create_slack_variable, add_equality, add_abs_equality, add_max_equality, \
         add_min_equality, abs, max, min, sum, apply_constraint"
    )]
    UnknownFunction(String),
    /// The operations limit was reached.
    #[error("stopped after {0} operations: the script runs too long (an endless loop?)")]
    Operations(u64),
    /// The wall-clock limit was reached.
    #[error("stopped after {0} ms: the script runs too long")]
    Time(u64),
    /// A string, array, map or penalty expression grew past its limit.
    #[error("too large: {0}")]
    Size(String),
    /// Calls or expressions nested too deeply.
    #[error("nested too deeply: {0}")]
    Depth(String),
    /// Any other failure while running, including the primitives' own errors.
    #[error("{0}")]
    Runtime(String),
    /// The script ran but recorded nothing.
    #[error("the script states no preference: call apply_constraint(…) at least once")]
    Empty,
}

impl ScriptError {
    fn new(pos: Position, kind: ScriptErrorKind) -> ScriptError {
        ScriptError {
            line: pos.line(),
            column: pos.position(),
            kind,
        }
    }

    fn at_line(line: usize, kind: ScriptErrorKind) -> ScriptError {
        ScriptError {
            line: (line > 0).then_some(line),
            column: None,
            kind,
        }
    }
}

/// One soft term a script recorded: `weight · expr`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SoftTerm {
    /// The penalty (slack variables expanded).
    pub expr: Expr,
    /// Its weight (≥ 1).
    pub weight: i64,
}

/// What a script produced.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ScriptOutput {
    /// The soft terms, in the order recorded.
    pub soft: Vec<SoftTerm>,
    /// The hard constraints (origins say the script line).
    pub hard: Vec<HardConstraint>,
    /// How many distinct tasks the terms and constraints mention.
    pub tasks: usize,
}

impl ScriptOutput {
    /// The script's penalty λ = Σ weight·expr over its soft terms (0 when it has none), and its
    /// hard constraints.
    pub fn into_parts(self) -> (Expr, Vec<HardConstraint>) {
        let penalty = Expr::Sum(
            self.soft
                .into_iter()
                .map(|t| match t.weight {
                    1 => t.expr,
                    w => Expr::Scale(w, Box::new(t.expr)),
                })
                .collect(),
        );
        (penalty, self.hard)
    }
}

/// Run `source` against `problem` in the sandbox; `horizon` is the latest end a plan may have
/// (`horizon()` in the script, and the range the slack bounds are checked over).
///
/// The script runs on its own thread with a large stack: rhai walks nested values
/// recursively, and a script can nest them deeply before a limit stops it.
pub fn run_script(
    problem: &Problem,
    source: &str,
    horizon: i64,
    limits: &ScriptLimits,
) -> Result<ScriptOutput, ScriptError> {
    let failed = |msg: String| ScriptError {
        line: None,
        column: None,
        kind: ScriptErrorKind::Runtime(msg),
    };
    std::thread::scope(|scope| {
        std::thread::Builder::new()
            .name("prefsched-script".into())
            .stack_size(SCRIPT_STACK)
            .spawn_scoped(scope, || run_here(problem, source, horizon, limits))
            .map_err(|e| failed(format!("could not start the script's thread: {e}")))?
            .join()
            .unwrap_or_else(|_| Err(failed("the script engine failed".into())))
    })
}

/// Stack of the script thread (reserved, touched only as deep as used).
const SCRIPT_STACK: usize = 256 << 20;

fn run_here(
    problem: &Problem,
    source: &str,
    horizon: i64,
    limits: &ScriptLimits,
) -> Result<ScriptOutput, ScriptError> {
    let ctx = Rc::new(Ctx {
        problem: problem.clone(),
        horizon,
        max_nodes: limits.max_expr_nodes,
        state: RefCell::new(State::default()),
    });
    let engine = engine(&ctx, limits);
    let ast = engine.compile(source).map_err(|e| {
        let (kind, pos) = (*e.0, e.1);
        let mut err = ScriptError::new(pos, parse_kind(kind, limits));
        if let ScriptErrorKind::Syntax(msg) = &mut err.kind {
            if after_decimal_point(source, pos) {
                msg.push_str(" (numbers are integers here: no decimal point)");
            }
        }
        err
    })?;
    engine.run_ast(&ast).map_err(|e| eval_error(*e, limits))?;
    drop(engine); // releases the closures' references to `ctx`
    let state = match Rc::try_unwrap(ctx) {
        Ok(ctx) => ctx.state.into_inner(),
        Err(ctx) => ctx.state.replace(State::default()),
    };
    resolve(problem, horizon, state, limits)
}

// ---------------------------------------------------------------------------------------------
// Script-side values.

/// A task handle: index into the problem's tasks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct TaskRef(usize);

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Op {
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
struct Node {
    op: Op,
    children: Vec<Ex>,
    /// Tree size (shared children counted each time), saturating.
    size: u64,
    /// Depth once sums of sums are flattened.
    depth: u32,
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
struct Ex(Rc<Node>);

impl fmt::Debug for Ex {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Expr({:?}, {} nodes)", self.0.op, self.0.size)
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Cmp {
    Le,
    Lt,
    Ge,
    Gt,
    Eq,
}

/// The script's `Constraint` type: `lhs cmp rhs`.
#[derive(Clone, Debug)]
struct Constraint {
    lhs: Ex,
    cmp: Cmp,
    rhs: Ex,
}

#[derive(Clone, Debug)]
enum Binding {
    None,
    Equal(Ex, usize),
    Lower(Vec<(Ex, usize)>),
}

#[derive(Clone, Debug)]
struct Slack {
    name: String,
    lb: i64,
    ub: i64,
    pos: Position,
    binding: Binding,
}

#[derive(Default)]
struct State {
    slacks: Vec<Slack>,
    soft: Vec<(Ex, i64, usize)>,
    hard: Vec<(Constraint, usize)>,
}

struct Ctx {
    problem: Problem,
    horizon: i64,
    max_nodes: u64,
    state: RefCell<State>,
}

type Fallible<T> = Result<T, Box<EvalAltResult>>;

fn fail<T>(msg: impl Into<String>) -> Fallible<T> {
    Err(Box::new(EvalAltResult::ErrorRuntime(
        Dynamic::from(msg.into()),
        Position::NONE,
    )))
}

fn fail_at<T>(ctx: &NativeCallContext, msg: impl Into<String>) -> Fallible<T> {
    Err(Box::new(EvalAltResult::ErrorRuntime(
        Dynamic::from(msg.into()),
        ctx.call_position(),
    )))
}

fn line_of(ctx: &NativeCallContext) -> usize {
    ctx.call_position().line().unwrap_or(0)
}

impl Ctx {
    fn node(&self, op: Op, children: Vec<Ex>) -> Fallible<Ex> {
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

    fn leaf(&self, op: Op) -> Ex {
        Ex(Rc::new(Node {
            op,
            children: Vec::new(),
            size: 1,
            depth: 1,
        }))
    }

    fn task_count(&self) -> usize {
        self.problem.tasks.len()
    }

    fn task_by_id(&self, id: &str) -> Fallible<TaskRef> {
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
    fn task_arg(&self, d: &Dynamic) -> Fallible<TaskRef> {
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
    fn operand(&self, d: &Dynamic) -> Fallible<Ex> {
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

    fn operands(&self, items: &[Dynamic]) -> Fallible<Vec<Ex>> {
        items.iter().map(|d| self.operand(d)).collect()
    }

    fn add(&self, a: Ex, b: Ex) -> Fallible<Ex> {
        self.node(Op::Sum, vec![a, b])
    }

    fn scale(&self, k: i64, a: Ex) -> Fallible<Ex> {
        self.node(Op::Scale(k), vec![a])
    }

    fn sub(&self, a: Ex, b: Ex) -> Fallible<Ex> {
        let nb = self.scale(-1, b)?;
        self.add(a, nb)
    }

    fn extremum(&self, op: Op, items: Vec<Ex>) -> Fallible<Ex> {
        if items.is_empty() {
            let name = if op == Op::Max { "max" } else { "min" };
            return fail(format!("{name} of an empty array"));
        }
        self.node(op, items)
    }

    fn feature_values(&self, feature: &str) -> Fallible<BTreeMap<FeatureValue, Vec<usize>>> {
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

    fn bind_equal(&self, ctx: &NativeCallContext, slack: &Ex, e: Ex, what: &str) -> Fallible<()> {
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

    fn record(&self, ctx: &NativeCallContext, e: Ex, weight: i64) -> Fallible<()> {
        if weight <= 0 {
            return fail_at(
                ctx,
                format!("weight must be a positive integer, got {weight}"),
            );
        }
        self.state.borrow_mut().soft.push((e, weight, line_of(ctx)));
        Ok(())
    }

    fn record_items<'a>(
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

    fn violation(&self, c: &Constraint) -> Fallible<Ex> {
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
    fn constrain(&self, ctx: &NativeCallContext, c: Constraint) -> Fallible<()> {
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

fn feature_key(v: &FeatureValue) -> String {
    v.to_string()
}

fn feature_dynamic(v: &FeatureValue) -> Dynamic {
    match v {
        FeatureValue::Str(s) => Dynamic::from(s.clone()),
        FeatureValue::Bool(b) => Dynamic::from(*b),
        FeatureValue::Int(i) => Dynamic::from(*i),
    }
}

fn tasks_array(set: &[usize]) -> Array {
    set.iter().map(|&i| Dynamic::from(TaskRef(i))).collect()
}

// ---------------------------------------------------------------------------------------------
// The engine.

fn engine(ctx: &Rc<Ctx>, limits: &ScriptLimits) -> Engine {
    let mut engine = Engine::new_raw();
    for module in [
        ArithmeticPackage::new().as_shared_module(),
        LogicPackage::new().as_shared_module(),
        BasicMathPackage::new().as_shared_module(),
        BasicStringPackage::new().as_shared_module(),
        MoreStringPackage::new().as_shared_module(),
        BasicIteratorPackage::new().as_shared_module(),
        BasicArrayPackage::new().as_shared_module(),
        BasicMapPackage::new().as_shared_module(),
        BasicFnPackage::new().as_shared_module(),
    ] {
        engine.register_global_module(module);
    }
    engine
        .disable_symbol("eval")
        .on_print(|_| {})
        .on_debug(|_, _, _| {})
        .set_strict_variables(true)
        .set_fail_on_invalid_map_property(true)
        .set_max_operations(limits.max_operations)
        .set_max_call_levels(limits.max_call_levels)
        .set_max_expr_depths(limits.max_expr_depth.0, limits.max_expr_depth.1)
        .set_max_string_size(limits.max_string_size)
        .set_max_array_size(limits.max_array_size)
        .set_max_map_size(limits.max_map_size);
    let started = Instant::now();
    let max_time = limits.max_time;
    engine.on_progress(move |ops| {
        (ops.is_multiple_of(1024) && started.elapsed() > max_time)
            .then(|| Dynamic::from("time limit"))
    });
    let reads = std::cell::Cell::new(0u32);
    let max_value = limits.max_value_size;
    let max_map = limits.max_map_size;
    // `on_var` is marked volatile, not deprecated (see its documentation).
    #[allow(deprecated)]
    engine.on_var(move |name, _, context| {
        reads.set(reads.get().wrapping_add(1));
        if reads.get().is_multiple_of(1024) {
            if let Some(v) = context.scope().get(name) {
                if v.as_map_ref().is_ok_and(|m| m.len() > max_map) {
                    return Err(Box::new(EvalAltResult::ErrorDataTooLarge(
                        "Size of object map".into(),
                        Position::NONE,
                    )));
                }
                if footprint(v, max_value) > max_value {
                    return Err(Box::new(EvalAltResult::ErrorDataTooLarge(
                        format!("{name:?}: more than {max_value} entries and characters"),
                        Position::NONE,
                    )));
                }
            }
        }
        Ok(None)
    });
    register_tasks(&mut engine, ctx);
    register_exprs(&mut engine, ctx);
    register_slacks(&mut engine, ctx);
    engine
}

/// Entries plus string bytes (keys included) of a value's top level, counted up to `max + 1`.
fn footprint(v: &Dynamic, max: usize) -> usize {
    let string = |d: &Dynamic| d.as_immutable_string_ref().map_or(0, |s| s.len());
    let mut total = string(v);
    if let Ok(a) = v.as_array_ref() {
        for x in a.iter() {
            total += 1 + string(x);
            if total > max {
                break;
            }
        }
    } else if let Ok(m) = v.as_map_ref() {
        for (k, x) in m.iter() {
            total += 1 + k.len() + string(x);
            if total > max {
                break;
            }
        }
    }
    total
}

fn register_tasks(engine: &mut Engine, ctx: &Rc<Ctx>) {
    engine.register_type_with_name::<TaskRef>("Task");
    let c = ctx.clone();
    engine.register_get("id", move |t: &mut TaskRef| c.problem.tasks[t.0].id.clone());
    let c = ctx.clone();
    engine.register_get("agent", move |t: &mut TaskRef| {
        c.problem.agents[c.problem.tasks[t.0].agent].id.clone()
    });
    let c = ctx.clone();
    engine.register_get("duration", move |t: &mut TaskRef| {
        c.problem.tasks[t.0].duration
    });
    let c = ctx.clone();
    engine.register_get("features", move |t: &mut TaskRef| {
        c.problem.tasks[t.0]
            .features
            .iter()
            .map(|(k, v)| (k.as_str().into(), feature_dynamic(v)))
            .collect::<Map>()
    });
    let c = ctx.clone();
    engine.register_get("start", move |t: &mut TaskRef| c.leaf(Op::Start(t.0)));
    let c = ctx.clone();
    engine.register_get("end", move |t: &mut TaskRef| c.leaf(Op::End(t.0)));
    engine.register_fn("==", |a: TaskRef, b: TaskRef| a == b);
    engine.register_fn("!=", |a: TaskRef, b: TaskRef| a != b);
    let c = ctx.clone();
    engine.register_fn("to_string", move |t: &mut TaskRef| {
        c.problem.tasks[t.0].id.clone()
    });
    let c = ctx.clone();
    engine.register_fn("to_debug", move |t: &mut TaskRef| {
        format!("task {:?}", c.problem.tasks[t.0].id)
    });

    let c = ctx.clone();
    engine.register_fn("tasks", move || -> Array {
        (0..c.task_count())
            .map(|i| Dynamic::from(TaskRef(i)))
            .collect()
    });
    let c = ctx.clone();
    engine.register_fn("task", move |id: &str| c.task_by_id(id));
    let c = ctx.clone();
    engine.register_fn("initialize", move |feature: &str| -> Fallible<Map> {
        Ok(c.feature_values(feature)?
            .iter()
            .map(|(v, set)| (feature_key(v).into(), Dynamic::from(tasks_array(set))))
            .collect())
    });
    let c = ctx.clone();
    engine.register_fn(
        "initialize",
        move |feature: &str, value: Dynamic| -> Fallible<Array> {
            let sets = c.feature_values(feature)?;
            let wanted = if let Ok(b) = value.as_bool() {
                b.to_string()
            } else if let Ok(i) = value.as_int() {
                i.to_string()
            } else if value.is_string() {
                value.to_string()
            } else {
                return fail(format!(
                    "initialize({feature:?}, …): the value must be a string, bool or integer, \
                     got {}",
                    value.type_name()
                ));
            };
            match sets.iter().find(|(v, _)| feature_key(v) == wanted) {
                Some((_, set)) => Ok(tasks_array(set)),
                None => fail(format!(
                    "no task has {feature} = {wanted}; its values are: {}",
                    sets.keys().map(feature_key).collect::<Vec<_>>().join(", ")
                )),
            }
        },
    );
    let c = ctx.clone();
    engine.register_fn("get_task_variables", move |t: Dynamic| -> Fallible<Array> {
        let t = c.task_arg(&t)?;
        Ok(vec![
            Dynamic::from(c.leaf(Op::Start(t.0))),
            Dynamic::from(c.problem.tasks[t.0].duration),
            Dynamic::from(c.leaf(Op::End(t.0))),
        ])
    });
    let c = ctx.clone();
    engine.register_fn("start", move |t: Dynamic| -> Fallible<Ex> {
        Ok(c.leaf(Op::Start(c.task_arg(&t)?.0)))
    });
    let c = ctx.clone();
    engine.register_fn("end", move |t: Dynamic| -> Fallible<Ex> {
        Ok(c.leaf(Op::End(c.task_arg(&t)?.0)))
    });
    let c = ctx.clone();
    engine.register_fn("before", move |i: Dynamic, j: Dynamic| -> Fallible<Ex> {
        let (i, j) = (c.task_arg(&i)?, c.task_arg(&j)?);
        Ok(c.leaf(Op::Before(i.0, j.0)))
    });
    let c = ctx.clone();
    engine.register_fn("horizon", move || c.horizon);
}

fn register_exprs(engine: &mut Engine, ctx: &Rc<Ctx>) {
    engine.register_type_with_name::<Ex>("Expr");
    engine.register_type_with_name::<Constraint>("Constraint");
    engine.register_fn("to_string", |e: &mut Ex| format!("{e:?}"));
    engine.register_fn("to_debug", |e: &mut Ex| format!("{e:?}"));

    macro_rules! binary {
        ($name:literal, $f:expr) => {{
            let c = ctx.clone();
            engine.register_fn($name, move |a: Ex, b: Ex| ($f)(&c, a, b));
            let c = ctx.clone();
            engine.register_fn($name, move |a: Ex, b: i64| {
                let b = c.leaf(Op::Const(b));
                ($f)(&c, a, b)
            });
            let c = ctx.clone();
            engine.register_fn($name, move |a: i64, b: Ex| {
                let a = c.leaf(Op::Const(a));
                ($f)(&c, a, b)
            });
        }};
    }
    binary!("+", |c: &Ctx, a, b| c.add(a, b));
    binary!("-", |c: &Ctx, a, b| c.sub(a, b));
    binary!("max", |c: &Ctx, a, b| c.extremum(Op::Max, vec![a, b]));
    binary!("min", |c: &Ctx, a, b| c.extremum(Op::Min, vec![a, b]));
    for (name, cmp) in [
        ("<=", Cmp::Le),
        ("<", Cmp::Lt),
        (">=", Cmp::Ge),
        (">", Cmp::Gt),
        ("==", Cmp::Eq),
    ] {
        let c = ctx.clone();
        engine.register_fn(name, move |lhs: Ex, rhs: Ex| Constraint { lhs, cmp, rhs });
        let c2 = c.clone();
        engine.register_fn(name, move |lhs: Ex, rhs: i64| Constraint {
            lhs,
            cmp,
            rhs: c.leaf(Op::Const(rhs)),
        });
        engine.register_fn(name, move |lhs: i64, rhs: Ex| Constraint {
            lhs: c2.leaf(Op::Const(lhs)),
            cmp,
            rhs,
        });
    }
    let c = ctx.clone();
    engine.register_fn("*", move |a: Ex, k: i64| c.scale(k, a));
    let c = ctx.clone();
    engine.register_fn("*", move |k: i64, a: Ex| c.scale(k, a));
    let c = ctx.clone();
    engine.register_fn("-", move |a: Ex| c.scale(-1, a));
    let c = ctx.clone();
    engine.register_fn("abs", move |a: Ex| c.node(Op::Abs, vec![a]));
    let c = ctx.clone();
    engine.register_fn("sum", move |items: Array| -> Fallible<Ex> {
        let terms = c.operands(&items)?;
        c.node(Op::Sum, terms)
    });
    let c = ctx.clone();
    engine.register_fn("max", move |items: Array| -> Fallible<Ex> {
        let terms = c.operands(&items)?;
        c.extremum(Op::Max, terms)
    });
    let c = ctx.clone();
    engine.register_fn("min", move |items: Array| -> Fallible<Ex> {
        let terms = c.operands(&items)?;
        c.extremum(Op::Min, terms)
    });

    // apply_constraint: soft terms and hard constraints.
    let c = ctx.clone();
    engine.register_fn("apply_constraint", move |nc: NativeCallContext, e: Ex| {
        c.record(&nc, e, 1)
    });
    let c = ctx.clone();
    engine.register_fn(
        "apply_constraint",
        move |nc: NativeCallContext, e: Ex, w: i64| c.record(&nc, e, w),
    );
    let c = ctx.clone();
    engine.register_fn(
        "apply_constraint",
        move |nc: NativeCallContext, k: Constraint| c.constrain(&nc, k),
    );
    let c = ctx.clone();
    engine.register_fn(
        "apply_constraint",
        move |nc: NativeCallContext, k: Constraint, w: i64| {
            let v = c.violation(&k)?;
            c.record(&nc, v, w)
        },
    );
    let c = ctx.clone();
    engine.register_fn(
        "apply_constraint",
        move |nc: NativeCallContext, items: Array| c.record_items(&nc, items.iter(), 1),
    );
    let c = ctx.clone();
    engine.register_fn(
        "apply_constraint",
        move |nc: NativeCallContext, items: Array, w: i64| c.record_items(&nc, items.iter(), w),
    );
    let c = ctx.clone();
    engine.register_fn(
        "apply_constraint",
        move |nc: NativeCallContext, items: Map| c.record_items(&nc, items.values(), 1),
    );
    let c = ctx.clone();
    engine.register_fn(
        "apply_constraint",
        move |nc: NativeCallContext, items: Map, w: i64| c.record_items(&nc, items.values(), w),
    );
    engine.register_fn(
        "apply_constraint",
        |nc: NativeCallContext, _: i64| -> Fallible<()> {
            fail_at(&nc, "apply_constraint of a constant: it depends on no task")
        },
    );
}

fn register_slacks(engine: &mut Engine, ctx: &Rc<Ctx>) {
    let c = ctx.clone();
    engine.register_fn(
        "create_slack_variable",
        move |nc: NativeCallContext, name: &str, lb: i64, ub: i64| -> Fallible<Ex> {
            if lb > ub {
                return fail_at(
                    &nc,
                    format!("slack variable {name:?}: lower bound {lb} is above upper bound {ub}"),
                );
            }
            let mut st = c.state.borrow_mut();
            let id = st.slacks.len();
            st.slacks.push(Slack {
                name: name.to_string(),
                lb,
                ub,
                pos: nc.call_position(),
                binding: Binding::None,
            });
            Ok(c.leaf(Op::Slack(id)))
        },
    );
    let c = ctx.clone();
    engine.register_fn(
        "add_equality",
        move |nc: NativeCallContext, d: Ex, e: Dynamic| -> Fallible<()> {
            let e = c.operand(&e)?;
            c.bind_equal(&nc, &d, e, "add_equality")
        },
    );
    let c = ctx.clone();
    engine.register_fn(
        "add_abs_equality",
        move |nc: NativeCallContext, d: Ex, e: Ex| -> Fallible<()> {
            let e = c.node(Op::Abs, vec![e])?;
            c.bind_equal(&nc, &d, e, "add_abs_equality")
        },
    );
    let c = ctx.clone();
    engine.register_fn(
        "add_max_equality",
        move |nc: NativeCallContext, d: Ex, items: Array| -> Fallible<()> {
            let terms = c.operands(&items)?;
            let e = c.extremum(Op::Max, terms)?;
            c.bind_equal(&nc, &d, e, "add_max_equality")
        },
    );
    let c = ctx.clone();
    engine.register_fn(
        "add_min_equality",
        move |nc: NativeCallContext, d: Ex, items: Array| -> Fallible<()> {
            let terms = c.operands(&items)?;
            let e = c.extremum(Op::Min, terms)?;
            c.bind_equal(&nc, &d, e, "add_min_equality")
        },
    );
}

// ---------------------------------------------------------------------------------------------
// Errors.

fn parse_kind(kind: ParseErrorType, limits: &ScriptLimits) -> ScriptErrorKind {
    match kind {
        ParseErrorType::ExprTooDeep => ScriptErrorKind::Depth(format!(
            "expressions nested more than {} levels",
            limits.max_expr_depth.0
        )),
        ParseErrorType::LiteralTooLarge(what, max) => {
            ScriptErrorKind::Size(format!("{what} longer than {max}"))
        }
        ParseErrorType::Reserved(word) if word == "import" || word == "export" => {
            ScriptErrorKind::NotAllowed(format!("`{word}` (scripts cannot load modules)"))
        }
        ParseErrorType::Reserved(word) if word == "eval" => {
            ScriptErrorKind::NotAllowed("`eval` (scripts cannot run code from strings)".into())
        }
        other => {
            let text = other.to_string();
            if text.contains("'eval'") || text.contains("`eval`") {
                ScriptErrorKind::NotAllowed("`eval` (scripts cannot run code from strings)".into())
            } else if text.contains("'import'") || text.contains("'export'") {
                ScriptErrorKind::NotAllowed("`import` (scripts cannot load modules)".into())
            } else {
                ScriptErrorKind::Syntax(text)
            }
        }
    }
}

/// Whether the parse error at `pos` is just after `digit.` followed by a digit, as in `1.5`.
fn after_decimal_point(source: &str, pos: Position) -> bool {
    let (Some(line), Some(col)) = (pos.line(), pos.position()) else {
        return false;
    };
    let Some(text) = source.lines().nth(line - 1) else {
        return false;
    };
    let chars: Vec<char> = text.chars().collect();
    chars
        .windows(3)
        .skip(col.saturating_sub(4))
        .take(4)
        .any(|w| w[0].is_ascii_digit() && w[1] == '.' && w[2].is_ascii_digit())
}

fn eval_error(mut err: EvalAltResult, limits: &ScriptLimits) -> ScriptError {
    // An error inside a script-defined function: report the inner one, where it happened.
    while let EvalAltResult::ErrorInFunctionCall(_, _, inner, _) = err {
        err = *inner;
    }
    let pos = err.take_position();
    let kind = match err {
        EvalAltResult::ErrorParsing(kind, _) => parse_kind(kind, limits),
        EvalAltResult::ErrorTooManyOperations(_) => {
            ScriptErrorKind::Operations(limits.max_operations)
        }
        EvalAltResult::ErrorTerminated(..) => {
            ScriptErrorKind::Time(limits.max_time.as_millis() as u64)
        }
        EvalAltResult::ErrorDataTooLarge(what, _)
            if what.starts_with(NODES_MESSAGE) || what.contains("entries and characters") =>
        {
            ScriptErrorKind::Size(what)
        }
        EvalAltResult::ErrorDataTooLarge(what, _) => ScriptErrorKind::Size(format!(
            "{what} (limits: strings {} characters, arrays {} elements, maps {} entries)",
            limits.max_string_size, limits.max_array_size, limits.max_map_size
        )),
        EvalAltResult::ErrorStackOverflow(_) => ScriptErrorKind::Depth(format!(
            "more than {} nested function calls",
            limits.max_call_levels
        )),
        EvalAltResult::ErrorFunctionNotFound(sig, _) => {
            if sig.starts_with("eval ") || sig.starts_with("eval(") {
                ScriptErrorKind::NotAllowed("`eval` (scripts cannot run code from strings)".into())
            } else {
                ScriptErrorKind::UnknownFunction(sig)
            }
        }
        EvalAltResult::ErrorRuntime(msg, _) => ScriptErrorKind::Runtime(msg.to_string()),
        other => ScriptErrorKind::Runtime(other.to_string()),
    };
    ScriptError::new(pos, kind)
}

// ---------------------------------------------------------------------------------------------
// From script values to penalty expressions.

/// Counts nodes visited by every walk, so that no expression, however shared, costs more than
/// the node limit to expand.
struct Budget {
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
fn sum_operands(ex: &Ex) -> Vec<Ex> {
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
fn slacks_in(ex: &Ex, budget: &mut Budget, out: &mut Vec<usize>) -> Result<(), ScriptErrorKind> {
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
fn convert(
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

fn expr_depth(e: &Expr) -> u32 {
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
fn range(e: &Expr, durations: &[i64], horizon: i64) -> (i128, i128) {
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
fn clamp(x: i128) -> i128 {
    x.clamp(-(1 << 100), 1 << 100)
}

fn check_magnitude(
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

fn check_depth(e: &Expr, line: usize) -> Result<(), ScriptError> {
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
fn resolve(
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

fn describe_cmp(c: Cmp) -> &'static str {
    match c {
        Cmp::Le => "hard constraint a <= b",
        Cmp::Lt => "hard constraint a < b",
        Cmp::Ge => "hard constraint a >= b",
        Cmp::Gt => "hard constraint a > b",
        Cmp::Eq => "hard constraint a == b",
    }
}
