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
//! [`Engine::new_raw`](rhai::Engine::new_raw) with only the arithmetic, logic, string, array,
//! map, iterator and function-pointer packages: no clock (`timestamp`), no `sleep`, no files,
//! no modules (`import`), `eval` disabled, `print`/`debug` dropped. Limits ([`ScriptLimits`]) on
//! operations, wall time, call depth, expression depth, string, array and map sizes, and on
//! the size of the penalty expressions built. Every failure is a [`ScriptError`] with the line
//! and column where it happened.

mod errors;
mod primitives;
mod sandbox;
mod slack;
mod values;

pub use errors::{ScriptError, ScriptErrorKind};
pub use sandbox::ScriptLimits;

use prefsched_model::Problem;

use crate::expr::Expr;
use crate::HardConstraint;
use sandbox::{run_here, SCRIPT_STACK};

/// How a penalty expression that outgrew `max_expr_nodes` is reported.
const NODES_MESSAGE: &str = "a penalty expression";
/// Nesting depth a penalty expression may have (a sum of sums counts once).
const MAX_EXPR_DEPTH: u32 = 64;
/// Largest magnitude any penalty (or part of one) may reach on a plan within the horizon.
const MAX_MAGNITUDE: i128 = 1_000_000_000_000;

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
