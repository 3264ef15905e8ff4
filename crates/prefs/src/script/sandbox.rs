//! The sandbox: the rhai engine with only the safe packages, its limits, and the script thread.

use std::cell::RefCell;
use std::rc::Rc;
use std::time::{Duration, Instant};

use prefsched_model::Problem;
use rhai::packages::{
    ArithmeticPackage, BasicArrayPackage, BasicFnPackage, BasicIteratorPackage, BasicMapPackage,
    BasicMathPackage, BasicStringPackage, LogicPackage, MoreStringPackage, Package,
};
use rhai::{Dynamic, Engine, EvalAltResult, Position};

use super::errors::*;
use super::primitives::*;
use super::slack::*;
use super::values::*;
use super::*;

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

/// Stack of the script thread (reserved, touched only as deep as used).
pub(super) const SCRIPT_STACK: usize = 256 << 20;

pub(super) fn run_here(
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

pub(super) fn engine(ctx: &Rc<Ctx>, limits: &ScriptLimits) -> Engine {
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
    #[allow(
        deprecated,
        reason = "the replacement API is not in the pinned version"
    )]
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
pub(super) fn footprint(v: &Dynamic, max: usize) -> usize {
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
