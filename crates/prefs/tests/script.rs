//! Preference scripts: the paper's Fig. 3 as a script equals `Template::Group` (on random
//! schedules and through real solves); slack variables, hard constraints, and the sandbox's
//! limits and refusals, each with its line and column.

mod common;
use common::case_study;

use std::time::Duration;

use prefsched_cp::{Backend, SolveParams};
use prefsched_model::{FeatureValue, Problem};
use prefsched_plan::{list_schedule, ObjectiveTerms, ScheduleModel, SplitMix64};
use prefsched_prefs::script::{run_script, ScriptLimits};
use prefsched_prefs::{
    echo, preference_from_meaning, PrefError, Preference, Preferences, ScriptErrorKind, Selector,
    Template, TranslateError,
};
use prefsched_testkit::{cpsat, per_backend};

/// The paper's Fig. 3 for feature "inspection": every ordered pair of inspection tasks gets
/// |s_j − e_i| through two slack variables, summed by `apply_constraint`.
const FIG3: &str = r#"
// Tasks of type C (here: inspection tasks) as close to each other as possible.
let task_sets = initialize("inspection");
let indicator_variables = #{};
for i in task_sets["true"] {
    for j in task_sets["true"] {
        if i != j {
            let diff_ij = create_slack_variable(`diff_${i.id}_${j.id}`, -100000, 100000);
            let diff_ij_abs = create_slack_variable(`abs_${i.id}_${j.id}`, 0, 100000);
            let task_i_end = get_task_variables(i)[2];
            let task_j_start = get_task_variables(j)[0];
            add_equality(diff_ij, task_j_start - task_i_end);
            add_abs_equality(diff_ij_abs, diff_ij);
            indicator_variables[`${i.id},${j.id}`] = diff_ij_abs;
        }
    }
}
apply_constraint(indicator_variables);
"#;

/// The same with the linear-programming idiom: d ≥ a − b, d ≥ b − a, minimise d.
const FIG3_LOWER_BOUNDS: &str = r#"
let inspection = initialize("inspection", true);
for i in inspection {
    for j in inspection {
        if i == j { continue; }
        let d = create_slack_variable("d", 0, 100000);
        apply_constraint(d >= j.start - i.end);
        apply_constraint(d >= i.end - j.start);
        apply_constraint(d);
    }
}
"#;

fn script(source: &str) -> Preference {
    Preference {
        template: Template::Script {
            source: source.into(),
            description: "test".into(),
        },
        weight: 1,
        hard: false,
        origin: "test".into(),
    }
}

fn soft(template: Template) -> Preference {
    Preference {
        template,
        weight: 1,
        hard: false,
        origin: "template".into(),
    }
}

fn group_inspection() -> Template {
    Template::Group(Selector::Feature {
        name: "inspection".into(),
        value: FeatureValue::Bool(true),
    })
}

fn random_schedules(p: &Problem, n: usize) -> Vec<Vec<i64>> {
    let mut rng = SplitMix64(5);
    (0..n)
        .map(|k| {
            let keys: Vec<u64> = (0..p.tasks.len()).map(|_| rng.next_u64()).collect();
            list_schedule(p, &keys, k % 2 == 1, None)
        })
        .collect()
}

fn error_of(p: &Problem, source: &str) -> prefsched_prefs::ScriptError {
    match run_script(p, source, 260, &ScriptLimits::default()) {
        Ok(out) => panic!("{source:?} ran: {out:?}"),
        Err(e) => e,
    }
}

#[test]
fn fig3_script_equals_the_group_template_on_random_schedules() {
    let p = case_study();
    let group = Preferences::compile(&p, &[soft(group_inspection())], 260).unwrap();
    for source in [FIG3, FIG3_LOWER_BOUNDS] {
        let s = Preferences::compile(&p, &[script(source)], 260).unwrap();
        assert!(s.items[0].hard.is_empty(), "wide slack bounds never bind");
        let out = run_script(&p, source, 260, &ScriptLimits::default()).unwrap();
        assert_eq!(out.tasks, 8, "the case study has 8 inspection tasks");
        for starts in random_schedules(&p, 20) {
            let (a, b) = (s.values(&starts), group.values(&starts));
            assert!(b[0] > 0);
            assert_eq!(a, b);
            assert_eq!(s.evaluate(&p, &starts), group.evaluate(&p, &starts));
        }
    }
    // Equalities give exactly the template's expression.
    let s = Preferences::compile(&p, &[script(FIG3)], 260).unwrap();
    let penalty = &s.items[0].penalty;
    assert_eq!(
        format!("{penalty:?}").matches("Abs").count(),
        56,
        "8·7 ordered pairs"
    );
}

per_backend! {
    fn fig3_script_solver_reported_penalty_equals_evaluated(b) {
        let p = case_study();
        let compiled = Preferences::compile(&p, &[script(FIG3)], 260).unwrap();
        let group = Preferences::compile(&p, &[soft(group_inspection())], 260).unwrap();
        let (starts, reported) =
            common::solve_checked(&p, &compiled, b, Duration::from_millis(700));
        assert_eq!(reported, compiled.evaluate(&p, &starts), "{}", b.name());
        assert_eq!(reported, group.evaluate(&p, &starts), "{}", b.name());
    }
}

#[test]
fn every_primitive_lowers_to_its_evaluated_value() {
    // Indicators, max/min, scaling, a constrained soft term, a narrow slack (its bound
    // becomes a hard constraint), and a hard constraint.
    let source = r#"
        let red = initialize("assembly")["red"];
        let human = initialize("agent", "human");
        let late = create_slack_variable("late", 0, 40);
        add_max_equality(late, [end(red[0]) - 150, 0]);
        apply_constraint(late, 3);
        apply_constraint(sum(human.map(|t| 1 - before(t, red[1]))));
        apply_constraint(max(red.map(|t| t.end)) - min(red.map(|t| t.start)) * 2 + horizon());
        apply_constraint(red[2].start >= 30, 2);
        apply_constraint(-red[3].end + 10 == 0, 1);
        apply_constraint(red[4].end <= 250);
    "#;
    let p = case_study();
    let compiled = Preferences::compile(&p, &[script(source)], 260).unwrap();
    let hard = &compiled.items[0].hard;
    assert_eq!(hard.len(), 2, "{hard:?}");
    assert!(
        hard[0].origin.contains("\"late\"") && hard[0].max == 40,
        "{hard:?}"
    );
    assert!(hard[1].origin.starts_with("line 11"), "{hard:?}");
    let cpsat = cpsat();
    for starts in random_schedules(&p, 4) {
        let bound = (0..p.tasks.len())
            .map(|i| starts[i] + p.tasks[i].duration)
            .max();
        let mut sm = ScheduleModel::new(&p, bound);
        let lambda = compiled.add_to(&p, &mut sm).unwrap();
        for (v, s) in sm.starts.clone().into_iter().zip(&starts) {
            sm.model.add_linear(v, *s, *s);
        }
        let broken = !compiled.violations(&p, &starts).is_empty();
        let r = cpsat.solve(&sm.model, &SolveParams::default()).unwrap();
        // A fixed schedule that breaks a hard constraint is infeasible; one that keeps them
        // gives the evaluated penalty.
        assert_eq!(r.status.has_solution(), !broken, "{:?}", r.status);
        if !broken {
            assert_eq!(
                prefsched_cp::eval(&lambda, &r.values),
                compiled.evaluate(&p, &starts)
            );
        }
    }
}

#[test]
fn hard_script_constraints_hold_in_solves_and_are_reported_when_broken() {
    let p = case_study();
    let source = r#"
        for t in initialize("assembly", "orange") {
            apply_constraint(t.end <= 150);
        }
    "#;
    let compiled = Preferences::compile(&p, &[script(source)], 260).unwrap();
    assert_eq!(compiled.items[0].hard.len(), 11);
    let cpsat = cpsat();
    let mut sm = ScheduleModel::new(&p, Some(260));
    let _ = compiled.add_to(&p, &mut sm).unwrap();
    sm.model.minimize(sm.makespan);
    let r = cpsat.solve(&sm.model, &SolveParams::default()).unwrap();
    let starts = sm.starts_of(&r.values);
    assert!(compiled.violations(&p, &starts).is_empty());
    let keys: Vec<u64> = (0..p.tasks.len() as u64).collect();
    let late = list_schedule(&p, &keys, true, Some(260));
    let v = compiled.violations(&p, &late);
    assert!(
        !v.is_empty() && v[0].contains("line 3") && v[0].contains("missed by"),
        "{v:?}"
    );
}

#[test]
fn slack_variables_must_be_bound_once_and_without_cycles() {
    let p = case_study();
    let e = error_of(
        &p,
        "let d = create_slack_variable(\"d\", 0, 9);\napply_constraint(d);",
    );
    assert_eq!((e.line, e.column), (Some(1), Some(9)));
    assert!(e.to_string().contains("\"d\" has no value"), "{e}");
    let e = error_of(
        &p,
        "let a = create_slack_variable(\"a\", 0, 9);\nlet b = create_slack_variable(\"b\", 0, 9);\n\
         add_equality(a, b + 1);\nadd_equality(b, abs(a));\napply_constraint(a);",
    );
    assert!(e.to_string().contains("in terms of itself"), "{e}");
    let e = error_of(
        &p,
        "let a = create_slack_variable(\"a\", 0, 9);\nadd_equality(a, 1);\nadd_equality(a, 2);",
    );
    assert_eq!(e.line, Some(3));
    assert!(e.to_string().contains("already defined (line 2)"), "{e}");
    let e = error_of(&p, "add_equality(start(\"red_s0_t0\"), 1);");
    assert!(e.to_string().contains("must be a slack variable"), "{e}");
    let e = error_of(&p, "let d = create_slack_variable(\"d\", 5, 1);");
    assert!(e.to_string().contains("above upper bound"), "{e}");
}

#[test]
fn endless_loops_and_memory_bombs_stop_at_a_limit() {
    let p = case_study();
    let started = std::time::Instant::now();
    let e = error_of(&p, "let x = 0;\nloop {\n  x += 1;\n}");
    assert_eq!(e.kind, ScriptErrorKind::Operations(2_000_000));
    assert_eq!(e.line, Some(3));
    assert!(e.to_string().contains("endless loop"), "{e}");
    let e = error_of(&p, "fn f(x) { f(x + 1) }\nf(1);");
    assert!(matches!(e.kind, ScriptErrorKind::Depth(_)), "{e}");
    for (bomb, what) in [
        ("let s = \"ab\";\nloop { s += s; }", "string"),
        ("let a = [1];\nloop { a += a; }", "array"),
        ("let a = [1];\nloop { a = [a, a]; }", "array"),
        (
            "let e = start(\"red_s0_t0\");\nloop { e = e + e; }",
            "penalty expression",
        ),
    ] {
        let e = error_of(&p, bomb);
        assert!(matches!(e.kind, ScriptErrorKind::Size(_)), "{bomb}: {e}");
        assert_eq!(e.line, Some(2), "{bomb}: {e}");
        assert!(e.to_string().to_lowercase().contains(what), "{bomb}: {e}");
    }
    // rhai does not check maps that grow by `m[key] = v`; the sandbox does.
    let small_maps = ScriptLimits {
        max_map_size: 1000,
        ..ScriptLimits::default()
    };
    let e = run_script(
        &p,
        "let m = #{};\nfor i in 0..100000 { m[`${i}`] = i; }",
        260,
        &small_maps,
    )
    .unwrap_err();
    assert!(e.to_string().contains("map"), "{e}");
    assert_eq!(e.line, Some(2));
    let e = error_of(
        &p,
        "let s = \"x\";\ns.pad(9000, \"y\");\nlet m = #{};\nfor i in 0..1000000 { m[s + i] = 1; }",
    );
    assert!(e.to_string().contains("entries and characters"), "{e}");
    // Deep nesting runs into the time limit, not the stack.
    let quick = ScriptLimits {
        max_time: Duration::from_millis(300),
        ..ScriptLimits::default()
    };
    for nest in [
        "let a = #{};\nloop { a = #{x: a}; }",
        "let a = [];\nloop { a = [a]; }",
    ] {
        let e = run_script(&p, nest, 260, &quick).unwrap_err();
        assert!(
            matches!(
                e.kind,
                ScriptErrorKind::Time(_) | ScriptErrorKind::Operations(_)
            ),
            "{nest}: {e}"
        );
    }
    let tight = ScriptLimits {
        max_operations: u64::MAX,
        max_time: Duration::from_millis(100),
        ..ScriptLimits::default()
    };
    let e = run_script(&p, "loop {}", 260, &tight).unwrap_err();
    assert_eq!(e.kind, ScriptErrorKind::Time(100));
    assert!(started.elapsed() < Duration::from_secs(5));
    // Huge values are refused before they reach a solver.
    let e = error_of(
        &p,
        "apply_constraint(end(\"red_s0_t0\") * 9223372036854775807);",
    );
    assert!(matches!(e.kind, ScriptErrorKind::Size(_)), "{e}");
    let e = error_of(
        &p,
        "let e = end(\"red_s0_t0\");\nfor i in 0..100 { e = abs(e); }\napply_constraint(e);",
    );
    assert!(e.to_string().contains("nested more than"), "{e}");
    assert_eq!(e.line, Some(2));
}

#[test]
fn files_modules_clock_and_eval_are_refused() {
    let p = case_study();
    let cases = [
        ("let f = open_file(\"/etc/passwd\");", "open_file"),
        ("let s = read_file(\"/etc/passwd\");", "read_file"),
        ("let t = timestamp();", "timestamp"),
        ("sleep(100);", "sleep"),
        ("import \"os\" as os;", "import"),
        ("let x = eval(\"1 + 1\");", "eval"),
    ];
    for (source, what) in cases {
        let e = error_of(&p, source);
        assert!(
            matches!(
                e.kind,
                ScriptErrorKind::NotAllowed(_) | ScriptErrorKind::UnknownFunction(_)
            ),
            "{source}: {e}"
        );
        let text = e.to_string();
        assert!(text.contains(what) && e.line == Some(1), "{source}: {text}");
        assert!(
            text.contains("not allowed") || text.contains("no files, clock"),
            "{source}: {text}"
        );
    }
    // print and debug run, but write nothing (the CLI test checks the terminal).
    let out = run_script(
        &p,
        "print(\"hello\");\ndebug(1);\napply_constraint(end(\"red_s0_t0\"));",
        260,
        &ScriptLimits::default(),
    )
    .unwrap();
    assert_eq!(out.soft.len(), 1);
}

#[test]
fn errors_name_line_and_column() {
    let p = case_study();
    let e = error_of(&p, "let a = 1;\nlet b = 2;\nlet c = a +;\n");
    assert_eq!((e.line, e.column), (Some(3), Some(12)));
    assert!(matches!(e.kind, ScriptErrorKind::Syntax(_)));
    assert!(
        e.to_string().starts_with("line 3, column 12: syntax error"),
        "{e}"
    );
    let e = error_of(&p, "let w = 0.5;");
    assert!(e.to_string().contains("integers"), "{e}");
    let e = error_of(&p, "let ok = 1;\n  let s = initialize(\"colour\");");
    assert_eq!((e.line, e.column), (Some(2), Some(11)));
    assert!(e.to_string().contains("unknown feature \"colour\""), "{e}");
    assert!(e.to_string().contains("assembly"), "{e}");
    let e = error_of(&p, "let s = initialize(\"assembly\", \"purple\");");
    assert!(e.to_string().contains("blue, green, orange, red"), "{e}");
    let e = error_of(&p, "fn f() {\n  undefined_thing(1)\n}\nf();");
    assert_eq!(e.line, Some(2), "{e}");
    assert!(e.to_string().contains("undefined_thing"), "{e}");
    let e = error_of(&p, "let x = 1;");
    assert_eq!(e.kind, ScriptErrorKind::Empty);
    let e = error_of(&p, "apply_constraint(start(\"red_s0_t0\"), 0);");
    assert!(e.to_string().contains("positive"), "{e}");
}

#[test]
fn scripts_in_the_meaning_format_with_echo() {
    let p = case_study();
    let meaning = serde_json::json!({
        "script": FIG3,
        "description": "inspection tasks \u{1b}[31mclose\ntogether",
        "weight": 2,
    });
    let pref = preference_from_meaning(&p, &meaning, "prefs.json[0]").unwrap();
    assert_eq!(pref.weight, 2);
    assert!(matches!(pref.template, Template::Script { .. }));
    let text = echo(&p, &pref).unwrap();
    assert_eq!(
        text,
        "script \"inspection tasks [31mclose together\": 1 penalty term, 0 hard constraints \
         over 8 tasks, weight 2"
    );
    let hard = serde_json::json!({"script": FIG3, "hard": true});
    let e = preference_from_meaning(&p, &hard, "x").unwrap_err();
    assert!(e.to_string().contains("\"hard\" does not apply"), "{e}");
    let broken = serde_json::json!({"kind": "script", "script": "loop {}"});
    match preference_from_meaning(&p, &broken, "x").unwrap_err() {
        TranslateError::Invalid(PrefError::Script(e)) => {
            assert!(matches!(e.kind, ScriptErrorKind::Operations(_)))
        }
        other => panic!("{other}"),
    }
    let e = preference_from_meaning(&p, &serde_json::json!({"script": 3}), "x").unwrap_err();
    assert!(e.to_string().contains("must be a string"), "{e}");
}
