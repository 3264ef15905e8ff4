use super::*;
use crate::{AgentKind, FeatureValue};
use proptest::prelude::*;

/// A small valid instance: t0 -> t1 explicit, HTN sequential [t1, t2].
fn base() -> Value {
    json!({
        "name": "tiny",
        "agents": [{"id": "human", "kind": "human"}, {"id": "robot1", "kind": "robot"}],
        "tasks": [
            {"id": "t0", "agent": "robot1", "duration": 5,
             "features": {"color": "red", "heavy": true, "weight": 3}},
            {"id": "t1", "agent": "human", "duration": 3},
            {"id": "t2", "agent": "robot1", "duration": 4, "comment": "unknown fields are fine"}
        ],
        "precedences": [["t0", "t1"]],
        "htn": {"type": "sequential", "name": "root", "children": ["t1", "t2"]}
    })
}

fn parse(value: &Value) -> Result<Problem, LoadError> {
    parse_problem(&value.to_string(), "test.json")
}

fn diagnostics(value: &Value) -> Vec<Diagnostic> {
    match parse(value) {
        Err(LoadError::Invalid { file, diagnostics }) => {
            assert_eq!(file, "test.json");
            assert!(!diagnostics.is_empty());
            diagnostics
        }
        other => panic!("expected validation errors, got {other:?}"),
    }
}

/// The only diagnostic of an instance, as (path, message).
fn single(value: &Value) -> (String, String) {
    let d = diagnostics(value);
    assert_eq!(d.len(), 1, "expected one diagnostic, got {d:#?}");
    (d[0].path.clone(), d[0].message.clone())
}

/// Asserts the instance has exactly one diagnostic, at `path`, with `message`.
#[track_caller]
fn assert_single(value: &Value, path: &str, message: &str) {
    assert_eq!(single(value), (path.to_string(), message.to_string()));
}

/// `value` is refused with (among others) `message` at `path`.
fn assert_has(value: &Value, path: &str, message: &str) {
    let d = diagnostics(value);
    assert!(
        d.iter().any(|x| x.path == path && x.message == message),
        "{d:?}"
    );
}

fn with(edit: impl FnOnce(&mut Value)) -> Value {
    let mut v = base();
    edit(&mut v);
    v
}

#[test]
fn valid_instance_loads() {
    let p = parse(&base()).unwrap();
    assert_eq!(p.name, "tiny");
    assert_eq!(p.agents.len(), 2);
    assert_eq!(p.agents[0].kind, AgentKind::Human);
    assert_eq!(p.agents[1].kind, AgentKind::Robot);
    assert_eq!(p.tasks[0].agent, 1);
    assert_eq!(p.tasks[1].duration, 3);
    assert_eq!(
        p.tasks[0].features.get("color"),
        Some(&FeatureValue::Str("red".into()))
    );
    assert_eq!(
        p.tasks[0].features.get("heavy"),
        Some(&FeatureValue::Bool(true))
    );
    assert_eq!(
        p.tasks[0].features.get("weight"),
        Some(&FeatureValue::Int(3))
    );
    assert!(p.tasks[1].features.is_empty());
    assert_eq!(
        p.htn,
        Some(HtnNode::Sequential {
            name: Some("root".into()),
            children: vec![HtnNode::Task(1), HtnNode::Task(2)]
        })
    );
    assert_eq!(p.precedences, vec![(0, 1), (1, 2)]);
    assert_eq!(p.precedence_count_full, 2);
}

#[test]
fn optional_parts_have_defaults() {
    let v = json!({
        "agents": [{"id": "a"}, {"id": "d", "kind": "drone"}],
        "tasks": [{"id": "x", "agent": "a", "duration": 1}]
    });
    let p = parse_problem(&v.to_string(), "some/dir/my-case.json").unwrap();
    assert_eq!(p.name, "my-case");
    assert_eq!(p.agents[0].kind, AgentKind::Robot);
    assert_eq!(p.agents[1].kind, AgentKind::Other("drone".into()));
    assert_eq!(p.htn, None);
    assert!(p.precedences.is_empty());
    assert_eq!(parse_problem(&v.to_string(), "").unwrap().name, "instance");
}

#[test]
fn full_count_is_the_union_of_explicit_and_htn_pairs() {
    // HTN: sequential [parallel [t0, t1], t2] gives (t0,t2), (t1,t2).
    // Explicit: (t0,t2) again, (t0,t1) new, (t0,t1) duplicated.
    let v = with(|v| {
        v["htn"] = json!({"type": "sequential", "children": [
            {"type": "parallel", "children": ["t0", "t1"]}, "t2"]});
        v["precedences"] = json!([["t0", "t2"], ["t0", "t1"], ["t0", "t1"]]);
    });
    let p = parse(&v).unwrap();
    assert_eq!(p.precedence_count_full, 3);
    assert_eq!(p.precedences, vec![(0, 1), (1, 2)]);
}

#[test]
fn a_byte_order_mark_is_not_part_of_the_json_and_a_job_shop_file_is_named() {
    let text = format!("\u{feff}{}", base());
    assert!(parse_problem(&text, "bom.json").is_ok());
    let err = parse_problem("# ft06\n6 6\n2 1 0 3 1 6 3 7 5 3 4 6\n", "ft06.txt").unwrap_err();
    assert!(
        err.to_string().contains("prefsched import jsp FILE"),
        "{err}"
    );
    let err = parse_problem("hello", "x.json").unwrap_err();
    assert!(!err.to_string().contains("job-shop"), "{err}");
}

#[test]
fn malformed_json_reports_line_and_column() {
    let err = parse_problem("{\n  \"name\": \"x\",\n}", "bad.json").unwrap_err();
    match &err {
        LoadError::Json {
            file,
            line,
            column,
            message,
        } => {
            assert_eq!((file.as_str(), *line, *column), ("bad.json", 3, 1));
            assert_eq!(message, "trailing comma");
        }
        other => panic!("expected a JSON error, got {other:?}"),
    }
    assert_eq!(
        err.to_string(),
        "bad.json:3:1: malformed JSON: trailing comma"
    );
}

#[test]
fn missing_file_is_an_io_error() {
    let err = load_problem(Path::new("/nonexistent/dir/x.json")).unwrap_err();
    assert!(matches!(err, LoadError::Io { .. }));
    assert!(err
        .to_string()
        .starts_with("could not read /nonexistent/dir/x.json: "));
}

#[test]
fn root_must_be_an_object() {
    assert_single(
        &json!([1, 2]),
        "",
        "expected an instance object, found an array",
    );
}

#[test]
fn name_must_be_a_string() {
    let v = with(|v| v["name"] = json!(7));
    assert_single(&v, "name", "expected a string, found number 7");
}

#[test]
fn agents_are_required_and_non_empty() {
    let v = json!({"tasks": []});
    assert_has(&v, "agents", "required field is missing");
    let v = json!({"agents": [], "tasks": []});
    assert_has(&v, "agents", "must contain at least one agent");
    let v = json!({"agents": {}, "tasks": []});
    assert_has(&v, "agents", "expected an array, found an object");
}

#[test]
fn an_instance_without_tasks_is_refused() {
    let v = with(|v| v["tasks"] = json!([]));
    assert_has(&v, "tasks", "must contain at least one task");
}

#[test]
fn agent_entries_are_checked() {
    let v = with(|v| v["agents"][1] = json!("robot1"));
    let d = diagnostics(&v);
    assert_eq!(d[0].path, "agents[1]");
    assert_eq!(d[0].message, "expected an object, found string \"robot1\"");

    let v = with(|v| {
        v["agents"]
            .as_array_mut()
            .unwrap()
            .push(json!({"kind": "robot"}))
    });
    assert_single(&v, "agents[2].id", "required field is missing");
    let v = with(|v| v["agents"].as_array_mut().unwrap().push(json!({"id": 3})));
    assert_single(&v, "agents[2].id", "expected a string, found number 3");
    let v = with(|v| v["agents"].as_array_mut().unwrap().push(json!({"id": ""})));
    assert_single(&v, "agents[2].id", "agent id must not be empty");
    let v = with(|v| v["agents"][0]["kind"] = json!(true));
    assert_single(
        &v,
        "agents[0].kind",
        "expected a string, found boolean true",
    );
}

#[test]
fn duplicate_agent_id() {
    let v = with(|v| {
        v["agents"]
            .as_array_mut()
            .unwrap()
            .push(json!({"id": "human"}))
    });
    assert_single(
        &v,
        "agents[2].id",
        "duplicate agent id \"human\" (first at agents[0].id)",
    );
}

#[test]
fn tasks_are_required() {
    let v = with(|v| {
        v.as_object_mut().unwrap().remove("tasks");
        v.as_object_mut().unwrap().remove("precedences");
        v.as_object_mut().unwrap().remove("htn");
    });
    assert_single(&v, "tasks", "required field is missing");
    let v = with(|v| v["tasks"][1] = json!(null));
    let d = diagnostics(&v);
    assert_eq!(d[0].path, "tasks[1]");
    assert_eq!(d[0].message, "expected an object, found null");
}

#[test]
fn task_id_must_be_a_non_empty_string() {
    let v = with(|v| {
        v["tasks"]
            .as_array_mut()
            .unwrap()
            .push(json!({"id": "", "agent": "human", "duration": 1}))
    });
    assert_single(&v, "tasks[3].id", "task id must not be empty");
    let v = with(|v| {
        v["tasks"]
            .as_array_mut()
            .unwrap()
            .push(json!({"agent": "human", "duration": 1}))
    });
    assert_single(&v, "tasks[3].id", "required field is missing");
}

#[test]
fn duplicate_task_id() {
    let v = with(|v| v["tasks"][2]["id"] = json!("t0"));
    // The HTN and precedences now miss t2 as well; the duplicate is the first diagnostic.
    let d = diagnostics(&v);
    assert_eq!(d[0].path, "tasks[2].id");
    assert_eq!(
        d[0].message,
        "duplicate task id \"t0\" (first at tasks[0].id)"
    );
}

#[test]
fn unknown_agent_lists_known_agents() {
    let v = with(|v| v["tasks"][1]["agent"] = json!("robot9"));
    assert_single(
        &v,
        "tasks[1].agent",
        "unknown agent \"robot9\"; known: human, robot1",
    );
    let v = with(|v| {
        v["tasks"][1].as_object_mut().unwrap().remove("agent");
    });
    assert_single(&v, "tasks[1].agent", "required field is missing");
}

#[test]
fn duration_must_be_a_non_negative_integer() {
    let cases = [
        (json!(2.5), "number 2.5"),
        (json!(2.0), "number 2.0"),
        (json!("5"), "string \"5\""),
        (json!(null), "null"),
    ];
    for (duration, found) in cases {
        let v = with(|v| v["tasks"][0]["duration"] = duration);
        assert_single(
            &v,
            "tasks[0].duration",
            &format!("expected a non-negative integer duration, found {found}"),
        );
    }
    let v = with(|v| {
        v["tasks"][0].as_object_mut().unwrap().remove("duration");
    });
    assert_single(&v, "tasks[0].duration", "required field is missing");
    let v = with(|v| v["tasks"][0]["duration"] = json!(u64::MAX));
    assert_single(
        &v,
        "tasks[0].duration",
        "duration 18446744073709551615 is too large (at most 1000000000000)",
    );
    let v = with(|v| v["tasks"][0]["duration"] = json!(MAX_DURATION + 1));
    assert_single(
        &v,
        "tasks[0].duration",
        "duration 1000000000001 is too large (at most 1000000000000)",
    );
}

#[test]
fn feature_values_must_be_string_bool_or_integer() {
    for (value, found) in [
        (json!(1.5), "number 1.5"),
        (json!(null), "null"),
        (json!([1]), "an array"),
        (json!({"a": 1}), "an object"),
    ] {
        let v = with(|v| v["tasks"][1]["features"] = json!({"ok": 1, "bad": value}));
        assert_single(
            &v,
            "tasks[1].features.bad",
            &format!(
                "unsupported feature value type: {found} (expected a string, boolean or integer)"
            ),
        );
    }
    let v = with(|v| v["tasks"][1]["features"] = json!({"agent": "welder"}));
    assert_single(
        &v,
        "tasks[1].features.agent",
        "a feature may not be named \"agent\": that name selects a task's agent (rename the \
         feature, e.g. \"station\")",
    );
    let v = with(|v| v["tasks"][1]["features"] = json!({"odd key": null}));
    assert_eq!(single(&v).0, "tasks[1].features[\"odd key\"]");
    let v = with(|v| v["tasks"][1]["features"] = json!(["a"]));
    assert_single(
        &v,
        "tasks[1].features",
        "expected an object, found an array",
    );
}

#[test]
fn precedence_entries_are_checked() {
    let v = with(|v| v["precedences"] = json!({"t0": "t1"}));
    assert_single(&v, "precedences", "expected an array, found an object");
    let v = with(|v| v["precedences"] = json!([["t0", "t1"], ["t0"]]));
    assert_single(
        &v,
        "precedences[1]",
        "expected a [before, after] pair of task ids, found an array",
    );
    let v = with(|v| v["precedences"] = json!([["t0", 1]]));
    assert_single(
        &v,
        "precedences[0][1]",
        "expected a task id string, found number 1",
    );
}

#[test]
fn precedence_with_unknown_task() {
    let v = with(|v| v["precedences"] = json!([["t0", "t1"], ["t1", "t9"]]));
    assert_single(&v, "precedences[1][1]", "unknown task \"t9\"");
}

#[test]
fn precedence_self_loop() {
    let v = with(|v| v["precedences"] = json!([["t2", "t2"]]));
    assert_single(&v, "precedences[0]", "task \"t2\" cannot precede itself");
}

#[test]
fn htn_with_unknown_task() {
    let v = with(|v| v["htn"]["children"][1] = json!("t7"));
    assert_single(&v, "htn.children[1]", "unknown task \"t7\"");
}

#[test]
fn htn_task_twice_names_both_paths() {
    let v = with(|v| {
        v["htn"]["children"] = json!([
            "t0",
            {"type": "parallel", "children": ["t1", "t0"]}
        ])
    });
    assert_single(
        &v,
        "htn.children[1].children[1]",
        "task \"t0\" appears more than once in the HTN (first at htn.children[0])",
    );
}

#[test]
fn htn_with_empty_children() {
    let v = with(|v| {
        v["htn"]["children"][1] = json!({"type": "parallel", "children": []});
    });
    assert_single(
        &v,
        "htn.children[1].children",
        "must contain at least one child",
    );
    let v = with(|v| {
        v["htn"].as_object_mut().unwrap().remove("children");
    });
    assert_single(&v, "htn.children", "required field is missing");
}

#[test]
fn htn_with_bad_type() {
    let v = with(|v| v["htn"]["type"] = json!("serial"));
    assert_single(
        &v,
        "htn.type",
        "unknown node type \"serial\"; expected \"sequential\" or \"parallel\"",
    );
    let v = with(|v| {
        v["htn"].as_object_mut().unwrap().remove("type");
    });
    assert_single(&v, "htn.type", "required field is missing");
    let v = with(|v| v["htn"]["children"][0] = json!(5));
    assert_single(
        &v,
        "htn.children[0]",
        "expected a task id or an HTN node object, found number 5",
    );
}

#[test]
fn zero_duration_is_a_milestone_and_negative_durations_are_refused() {
    let v = with(|v| v["tasks"][0]["duration"] = json!(0));
    let p = parse(&v).expect("duration 0 is accepted");
    assert_eq!(p.tasks[0].duration, 0);
    for d in [-1, -3, i64::MIN] {
        let v = with(|v| v["tasks"][0]["duration"] = json!(d));
        assert_single(
            &v,
            "tasks[0].duration",
            &format!("duration {d} is negative (a duration is 0 or more)"),
        );
    }
}

#[test]
fn all_errors_are_reported_at_once() {
    let v = with(|v| {
        v["agents"][1]["kind"] = json!(1);
        v["tasks"][0]["duration"] = json!(-1);
        v["tasks"][1]["agent"] = json!("robot9");
        v["tasks"][2]["features"] = json!({"x": 0.5});
        v["precedences"] = json!([["t0", "t9"], ["t1", "t1"]]);
        v["htn"]["children"] = json!(["t2", "t2", "nope"]);
    });
    let paths: Vec<String> = diagnostics(&v).into_iter().map(|d| d.path).collect();
    assert_eq!(
        paths,
        vec![
            "agents[1].kind",
            "tasks[0].duration",
            "tasks[1].agent",
            "tasks[2].features.x",
            "precedences[0][1]",
            "precedences[1]",
            "htn.children[1]",
            "htn.children[2]",
        ]
    );
}

#[test]
fn invalid_error_display_lists_every_diagnostic() {
    let v = with(|v| {
        v["tasks"][0]["duration"] = json!(-2);
        v["tasks"][1]["duration"] = json!(-1);
    });
    let err = parse(&v).unwrap_err();
    assert_eq!(
        err.to_string(),
        "test.json: invalid instance:\n  \
         tasks[0].duration: duration -2 is negative (a duration is 0 or more)\n  \
         tasks[1].duration: duration -1 is negative (a duration is 0 or more)"
    );
}

#[test]
fn explicit_cycle_is_printed() {
    let v = with(|v| {
        v.as_object_mut().unwrap().remove("htn");
        v["precedences"] = json!([["t1", "t2"], ["t0", "t1"], ["t2", "t0"]]);
    });
    assert_single(&v, "precedences", "precedence cycle: t0 -> t1 -> t2 -> t0");
}

#[test]
fn cycle_through_the_htn_is_printed() {
    // The HTN gives t1 -> t2; the explicit pairs add t2 -> t0 and t0 -> t1.
    let v = with(|v| {
        v["precedences"] = json!([["t2", "t0"], ["t0", "t1"]]);
    });
    assert_single(&v, "precedences", "precedence cycle: t0 -> t1 -> t2 -> t0");
}

#[test]
fn cycle_is_reported_with_other_errors() {
    let v = with(|v| {
        v["tasks"][2]["duration"] = json!("long");
        v["precedences"] = json!([["t2", "t1"]]);
    });
    let d = diagnostics(&v);
    assert_eq!(d.len(), 2);
    assert_eq!(d[0].path, "tasks[2].duration");
    assert_eq!(
        d[1].to_string(),
        "precedences: precedence cycle: t1 -> t2 -> t1"
    );
}

#[test]
fn invalid_htn_parts_do_not_invent_cycles() {
    // Without the unknown middle child there would be t2 -> t0 from the HTN, closing a
    // cycle with t0 -> t1 -> t2; the unknown leaf must not bridge its neighbours.
    let v = with(|v| {
        v["htn"] = json!({"type": "sequential", "children": ["t2", "zz", "t0"]});
        v["precedences"] = json!([["t0", "t1"], ["t1", "t2"]]);
    });
    assert_single(&v, "htn.children[1]", "unknown task \"zz\"");
}

#[test]
fn round_trip_keeps_the_problem() {
    // Redundant explicit pairs (t0 -> t2 is implied) must survive as the full count.
    let v = with(|v| {
        v["precedences"] = json!([["t0", "t1"], ["t0", "t2"], ["t1", "t2"]]);
    });
    let p = parse(&v).unwrap();
    assert_eq!(p.precedence_count_full, 3);
    let again = parse_problem(&problem_to_json(&p).to_string(), "x.json").unwrap();
    assert_eq!(again, p);
    let p = parse(&base()).unwrap();
    assert_eq!(
        parse_problem(&problem_to_json(&p).to_string(), "x.json").unwrap(),
        p
    );
}

#[test]
fn schedule_serde_format() {
    let schedule = Schedule {
        makespan: 9,
        tasks: vec![ScheduledTask {
            id: "t0".into(),
            agent: "robot1".into(),
            start: 4,
            end: 9,
        }],
    };
    let value = serde_json::to_value(&schedule).unwrap();
    assert_eq!(
        value,
        json!({"makespan": 9, "tasks": [{"id": "t0", "agent": "robot1", "start": 4, "end": 9}]})
    );
    let with_extras = json!({
        "makespan": 9,
        "status": "optimal",
        "penalties": {"p1": 3},
        "tasks": [{"id": "t0", "agent": "robot1", "start": 4, "end": 9, "note": "x"}]
    });
    assert_eq!(
        serde_json::from_value::<Schedule>(with_extras).unwrap(),
        schedule
    );
    assert!(serde_json::from_value::<Schedule>(json!({"tasks": []})).is_err());
}

/// Arbitrary JSON values, shallow and small.
fn any_json() -> impl Strategy<Value = Value> {
    let leaf = prop_oneof![
        Just(Value::Null),
        any::<bool>().prop_map(Value::from),
        (-3i64..30).prop_map(Value::from),
        (-1e3f64..1e3).prop_map(Value::from),
        prop::sample::select(vec![
            "t0",
            "t1",
            "t2",
            "human",
            "robot1",
            "sequential",
            "parallel",
            ""
        ])
        .prop_map(Value::from),
    ];
    leaf.prop_recursive(3, 24, 4, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..4).prop_map(Value::from),
            prop::collection::btree_map(
                prop::sample::select(vec!["id", "agent", "duration", "type", "children", "kind"])
                    .prop_map(str::to_string),
                inner,
                0..4
            )
            .prop_map(|m| Value::Object(m.into_iter().collect())),
        ]
    })
}

/// Replaces the value at a random place of `value` by `replacement`.
fn replace_somewhere(value: &mut Value, mut choice: usize, replacement: Value) {
    let mut node = value;
    loop {
        let len = match node {
            Value::Array(a) => a.len(),
            Value::Object(o) => o.len(),
            _ => 0,
        };
        if len == 0 || choice.is_multiple_of(3) {
            *node = replacement;
            return;
        }
        let i = (choice / 3) % len;
        choice /= 7;
        node = match node {
            Value::Array(a) => &mut a[i],
            Value::Object(o) => o.values_mut().nth(i).unwrap(),
            _ => unreachable!(),
        };
    }
}

proptest! {
    #[test]
    fn validation_never_panics_and_explains_failures(choice in any::<usize>(), junk in any_json()) {
        let mut v = base();
        replace_somewhere(&mut v, choice, junk);
        match parse(&v) {
            Ok(p) => prop_assert_eq!(parse_problem(&problem_to_json(&p).to_string(), "x").unwrap(), p),
            Err(LoadError::Invalid { diagnostics, .. }) => prop_assert!(!diagnostics.is_empty()),
            Err(other) => prop_assert!(false, "unexpected error {other:?}"),
        }
    }

    #[test]
    fn arbitrary_json_never_panics(v in any_json()) {
        let _ = parse(&v);
    }
}

#[test]
fn the_known_agent_kinds_are_read_whatever_their_case() {
    for (written, kind) in [
        ("Human", AgentKind::Human),
        (" HUMAN ", AgentKind::Human),
        ("Robot", AgentKind::Robot),
        ("cobot", AgentKind::Other("cobot".into())),
    ] {
        assert_eq!(AgentKind::from_name(written), kind, "{written:?}");
    }
}

#[test]
fn too_many_tasks_or_too_much_work_is_refused() {
    let many: Vec<Value> = (0..=MAX_TASKS)
        .map(|i| json!({"id": format!("t{i}"), "agent": "a", "duration": 1}))
        .collect();
    let v = json!({"agents": [{"id": "a"}], "tasks": many});
    assert_single(&v, "tasks", "10001 tasks are too many (at most 10000)");
    let long: Vec<Value> = (0..1001)
        .map(|i| json!({"id": format!("t{i}"), "agent": "a", "duration": MAX_DURATION}))
        .collect();
    let v = json!({"agents": [{"id": "a"}], "tasks": long});
    assert_single(
        &v,
        "tasks",
        "the durations sum to 1001000000000000, more than the latest time a plan may end \
         (1000000000000000)",
    );
}
