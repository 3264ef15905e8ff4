//! The primitives registered in the engine: task sets and variables, expression arithmetic,
//! slack variables and their bindings.

use std::rc::Rc;

use prefsched_model::FeatureValue;
use rhai::{Array, Dynamic, Engine, Map, NativeCallContext};

use super::values::*;

pub(super) fn feature_key(v: &FeatureValue) -> String {
    v.to_string()
}

pub(super) fn feature_dynamic(v: &FeatureValue) -> Dynamic {
    match v {
        FeatureValue::Str(s) => Dynamic::from(s.clone()),
        FeatureValue::Bool(b) => Dynamic::from(*b),
        FeatureValue::Int(i) => Dynamic::from(*i),
    }
}

pub(super) fn tasks_array(set: &[usize]) -> Array {
    set.iter().map(|&i| Dynamic::from(TaskRef(i))).collect()
}

pub(super) fn register_tasks(engine: &mut Engine, ctx: &Rc<Ctx>) {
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

pub(super) fn register_exprs(engine: &mut Engine, ctx: &Rc<Ctx>) {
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

pub(super) fn register_slacks(engine: &mut Engine, ctx: &Rc<Ctx>) {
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
