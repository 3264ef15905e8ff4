//! Hand-written validation of instance JSON: walks the value, collects every problem with its
//! JSON path, and builds the [`Problem`] only when there are none.

use std::collections::{BTreeMap, HashMap};

use serde_json::{Map, Value};

use super::Diagnostic;
use crate::graph::transitive_reduction;
use crate::htn::{htn_pair_count, htn_spanning_pairs, HtnPairIndex};
use crate::problem::{Agent, AgentKind, FeatureValue, HtnNode, Problem, Task};

mod vocabulary;

/// The largest accepted task duration, so that sums over millions of tasks fit in an `i64`.
pub const MAX_DURATION: i64 = 1_000_000_000_000;

/// The most tasks an instance may have. Far above what the solvers schedule in a session's
/// time (the largest standard job shops have 2,000 operations), and low enough that what grows
/// with the square of the task count (the precedence closure, n² bits: 12.5 MB here) stays
/// small: a 4 MB file of 100,000 tasks took 1.3 GB to read.
pub const MAX_TASKS: usize = 10_000;

/// Validates an instance, returning every diagnostic (in document order) if it is invalid.
pub(super) fn problem_from_value(
    value: &Value,
    default_name: &str,
) -> Result<Problem, Vec<Diagnostic>> {
    let mut validator = Validator::default();
    match validator.problem(value, default_name) {
        Some(problem) if validator.diagnostics.is_empty() => Ok(problem),
        _ => Err(validator.diagnostics),
    }
}

/// Path of a field below `path`: `a.b`, or `a["odd key"]` for keys that are not identifiers.
fn field(path: &str, key: &str) -> String {
    let identifier = key
        .chars()
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    match (identifier, path.is_empty()) {
        (true, true) => key.to_string(),
        (true, false) => format!("{path}.{key}"),
        (false, _) => format!("{path}[{}]", quoted(key)),
    }
}

fn index(path: &str, i: usize) -> String {
    format!("{path}[{i}]")
}

fn quoted(s: &str) -> String {
    Value::from(s).to_string()
}

/// A short description of a JSON value for messages: `number 2.5`, `an array`, ...
fn describe(value: &Value) -> String {
    match value {
        Value::Null => "null".to_string(),
        Value::Bool(b) => format!("boolean {b}"),
        Value::Number(n) => format!("number {n}"),
        Value::String(s) => format!("string {}", quoted(s)),
        Value::Array(_) => "an array".to_string(),
        Value::Object(_) => "an object".to_string(),
    }
}

/// Task ids seen so far, for precedences and the HTN.
struct TaskIds<'v> {
    index: HashMap<&'v str, usize>,
}

impl TaskIds<'_> {
    fn get(&self, id: &str) -> Option<usize> {
        self.index.get(id).copied()
    }
}

#[derive(Default)]
struct Validator {
    diagnostics: Vec<Diagnostic>,
}

impl Validator {
    fn error(&mut self, path: impl Into<String>, message: impl Into<String>) {
        self.diagnostics.push(Diagnostic {
            path: path.into(),
            message: message.into(),
        });
    }

    fn expected(&mut self, path: &str, what: &str, found: &Value) {
        self.error(path, format!("expected {what}, found {}", describe(found)));
    }

    fn required<'v>(
        &mut self,
        object: &'v Map<String, Value>,
        path: &str,
        key: &str,
    ) -> Option<&'v Value> {
        let value = object.get(key);
        if value.is_none() {
            self.error(field(path, key), "required field is missing");
        }
        value
    }

    fn string<'v>(&mut self, value: &'v Value, path: &str) -> Option<&'v str> {
        let s = value.as_str();
        if s.is_none() {
            self.expected(path, "a string", value);
        }
        s
    }

    fn object<'v>(&mut self, value: &'v Value, path: &str) -> Option<&'v Map<String, Value>> {
        let o = value.as_object();
        if o.is_none() {
            self.expected(path, "an object", value);
        }
        o
    }

    fn array<'v>(&mut self, value: &'v Value, path: &str) -> Option<&'v [Value]> {
        let a = value.as_array().map(Vec::as_slice);
        if a.is_none() {
            self.expected(path, "an array", value);
        }
        a
    }

    /// A required non-empty string field.
    fn id<'v>(
        &mut self,
        object: &'v Map<String, Value>,
        path: &str,
        what: &str,
    ) -> Option<&'v str> {
        let value = self.required(object, path, "id")?;
        let id = self.string(value, &field(path, "id"))?;
        if id.is_empty() {
            self.error(field(path, "id"), format!("{what} id must not be empty"));
            return None;
        }
        Some(id)
    }

    fn problem(&mut self, value: &Value, default_name: &str) -> Option<Problem> {
        let Some(root) = value.as_object() else {
            self.expected("", "an instance object", value);
            return None;
        };
        let name = match root.get("name") {
            None => default_name.to_string(),
            Some(v) => self.string(v, "name").unwrap_or_default().to_string(),
        };
        let agents = self.agents(root);
        let (tasks, ids) = self.tasks(root, &agents);
        let mut explicit = self.precedences(root, &ids);
        let htn = root
            .get("htn")
            .map(|v| self.htn_node(v, "htn", &ids, &mut HashMap::new()));
        let vocabulary = root
            .get("vocabulary")
            .map(|v| self.vocabulary(v, &tasks))
            .unwrap_or_default();

        let mut edges = explicit.clone();
        if let Some(htn) = &htn {
            edges.extend(htn_spanning_pairs(htn));
        }
        let precedences = match transitive_reduction(tasks.len(), &edges) {
            Ok(reduced) => reduced,
            Err(cycle) => {
                // Back to the first task, to show the cycle closing.
                let names: Vec<&str> = cycle
                    .iter()
                    .chain(cycle.first())
                    .map(|&t| tasks[t].id.as_str())
                    .collect();
                self.error(
                    "precedences",
                    format!("precedence cycle: {}", names.join(" -> ")),
                );
                return None;
            }
        };
        if !self.diagnostics.is_empty() {
            return None;
        }
        explicit.sort_unstable();
        explicit.dedup();
        let precedence_count_full = match &htn {
            Some(htn) => {
                let in_htn = HtnPairIndex::new(htn, tasks.len());
                htn_pair_count(htn)
                    + explicit
                        .iter()
                        .filter(|&&(a, b)| !in_htn.contains(a, b))
                        .count()
            }
            None => explicit.len(),
        };
        let problem = Problem {
            name,
            agents,
            tasks,
            htn,
            precedences,
            precedence_count_full,
            vocabulary,
        };
        // Every plan's end is checked against MAX_TIME; the tasks one after another end by
        // the sum of their durations (the horizon: at most MAX_TASKS · MAX_DURATION, within
        // i64), so within it the shortest plan always fits.
        let total = problem.horizon();
        if total > crate::MAX_TIME {
            self.error(
                "tasks",
                format!(
                    "the durations sum to {total}, more than the latest time a plan may end ({})",
                    crate::MAX_TIME
                ),
            );
            return None;
        }
        Some(problem)
    }

    /// The agents, one per array entry (placeholders where an entry is invalid).
    fn agents(&mut self, root: &Map<String, Value>) -> Vec<Agent> {
        let Some(list) = self
            .required(root, "", "agents")
            .and_then(|v| self.array(v, "agents"))
        else {
            return Vec::new();
        };
        if list.is_empty() {
            self.error("agents", "must contain at least one agent");
        }
        let mut first_at: HashMap<&str, String> = HashMap::new();
        let mut agents = Vec::with_capacity(list.len());
        for (i, entry) in list.iter().enumerate() {
            let path = index("agents", i);
            let mut agent = Agent {
                id: String::new(),
                kind: AgentKind::Robot,
            };
            if let Some(object) = self.object(entry, &path) {
                if let Some(id) = self.id(object, &path, "agent") {
                    match first_at.get(id) {
                        Some(first) => self.error(
                            field(&path, "id"),
                            format!("duplicate agent id {} (first at {first})", quoted(id)),
                        ),
                        None => {
                            first_at.insert(id, field(&path, "id"));
                        }
                    }
                    agent.id = id.to_string();
                }
                if let Some(kind) = object.get("kind") {
                    if let Some(kind) = self.string(kind, &field(&path, "kind")) {
                        agent.kind = AgentKind::from_name(kind);
                    }
                }
            }
            agents.push(agent);
        }
        agents
    }

    /// The tasks, one per array entry (placeholders where an entry is invalid), and the map
    /// from id to index (first occurrence).
    fn tasks<'v>(
        &mut self,
        root: &'v Map<String, Value>,
        agents: &[Agent],
    ) -> (Vec<Task>, TaskIds<'v>) {
        let mut ids = TaskIds {
            index: HashMap::new(),
        };
        let Some(list) = self
            .required(root, "", "tasks")
            .and_then(|v| self.array(v, "tasks"))
        else {
            return (Vec::new(), ids);
        };
        // Nothing to schedule: every view would show one empty plan.
        if list.is_empty() {
            self.error("tasks", "must contain at least one task");
        }
        if list.len() > MAX_TASKS {
            self.error(
                "tasks",
                format!("{} tasks are too many (at most {MAX_TASKS})", list.len()),
            );
            return (Vec::new(), ids);
        }
        let mut agent_index: HashMap<&str, usize> = HashMap::new();
        for (i, agent) in agents.iter().enumerate() {
            if !agent.id.is_empty() {
                agent_index.entry(agent.id.as_str()).or_insert(i);
            }
        }
        let mut tasks = Vec::with_capacity(list.len());
        for (i, entry) in list.iter().enumerate() {
            let path = index("tasks", i);
            let mut task = Task {
                id: String::new(),
                agent: 0,
                duration: 0,
                features: BTreeMap::new(),
            };
            if let Some(object) = self.object(entry, &path) {
                if let Some(id) = self.id(object, &path, "task") {
                    match ids.get(id) {
                        Some(first) => self.error(
                            field(&path, "id"),
                            format!(
                                "duplicate task id {} (first at {})",
                                quoted(id),
                                field(&index("tasks", first), "id")
                            ),
                        ),
                        None => {
                            ids.index.insert(id, i);
                        }
                    }
                    task.id = id.to_string();
                }
                if let Some(agent) = self.task_agent(object, &path, agents, &agent_index) {
                    task.agent = agent;
                }
                if let Some(duration) = self.duration(object, &path) {
                    task.duration = duration;
                }
                if let Some(features) = object.get("features") {
                    task.features = self.features(features, &field(&path, "features"));
                }
            }
            tasks.push(task);
        }
        (tasks, ids)
    }

    fn task_agent(
        &mut self,
        task: &Map<String, Value>,
        path: &str,
        agents: &[Agent],
        agent_index: &HashMap<&str, usize>,
    ) -> Option<usize> {
        let path = field(path, "agent");
        let value = task.get("agent");
        let Some(id) = value.and_then(|v| self.string(v, &path)) else {
            if value.is_none() {
                self.error(path, "required field is missing");
            }
            return None;
        };
        let found = agent_index.get(id).copied();
        if found.is_none() {
            let known: Vec<&str> = agents
                .iter()
                .map(|a| a.id.as_str())
                .filter(|id| !id.is_empty())
                .collect();
            let known = if known.is_empty() {
                "none".to_string()
            } else {
                known.join(", ")
            };
            self.error(
                path,
                format!("unknown agent {}; known: {known}", quoted(id)),
            );
        }
        found
    }

    fn duration(&mut self, task: &Map<String, Value>, path: &str) -> Option<i64> {
        let value = self.required(task, path, "duration")?;
        let path = field(path, "duration");
        match value.as_i64() {
            // 0 is a milestone (JSPLIB, PSPLIB's dummy activities): it takes no time and does
            // not occupy its agent (see `Task::duration`).
            Some(d) if (0..=MAX_DURATION).contains(&d) => Some(d),
            Some(d) if d < 0 => {
                self.error(
                    path,
                    format!("duration {d} is negative (a duration is 0 or more)"),
                );
                None
            }
            Some(d) if d > MAX_DURATION => {
                self.error(
                    path,
                    format!("duration {d} is too large (at most {MAX_DURATION})"),
                );
                None
            }
            // A whole number beyond i64 (e.g. 18446744073709551615) is too large, not of the
            // wrong kind.
            None if value.is_u64() => {
                self.error(
                    path,
                    format!("duration {value} is too large (at most {MAX_DURATION})"),
                );
                None
            }
            _ => {
                self.expected(&path, "a non-negative integer duration", value);
                None
            }
        }
    }

    fn features(&mut self, value: &Value, path: &str) -> BTreeMap<String, FeatureValue> {
        let Some(object) = self.object(value, path) else {
            return BTreeMap::new();
        };
        let mut features = BTreeMap::new();
        for (key, value) in object {
            // A task set names its agent with the key "agent" (preferences, sessions, the
            // JSON of a meaning), so a feature of that name could not be told from it.
            if key == "agent" {
                self.error(
                    field(path, key),
                    "a feature may not be named \"agent\": that name selects a task's agent \
                     (rename the feature, e.g. \"station\")"
                        .to_string(),
                );
                continue;
            }
            let feature = match value {
                Value::String(s) => Some(FeatureValue::Str(s.clone())),
                Value::Bool(b) => Some(FeatureValue::Bool(*b)),
                Value::Number(n) => n.as_i64().map(FeatureValue::Int),
                _ => None,
            };
            match feature {
                Some(feature) => {
                    features.insert(key.clone(), feature);
                }
                None => self.error(
                    field(path, key),
                    format!(
                        "unsupported feature value type: {} (expected a string, boolean or integer)",
                        describe(value)
                    ),
                ),
            }
        }
        features
    }

    /// The valid explicit precedence pairs, as task indices.
    fn precedences(&mut self, root: &Map<String, Value>, ids: &TaskIds) -> Vec<(usize, usize)> {
        let Some(list) = root
            .get("precedences")
            .and_then(|v| self.array(v, "precedences"))
        else {
            return Vec::new();
        };
        let mut pairs = Vec::with_capacity(list.len());
        for (i, entry) in list.iter().enumerate() {
            let path = index("precedences", i);
            let ends = match entry.as_array() {
                Some(pair) if pair.len() == 2 => [&pair[0], &pair[1]],
                _ => {
                    self.expected(&path, "a [before, after] pair of task ids", entry);
                    continue;
                }
            };
            let before = self.task_ref(ends[0], &index(&path, 0), ids);
            let after = self.task_ref(ends[1], &index(&path, 1), ids);
            if let (Some(a), Some(b)) = (before, after) {
                if a == b {
                    let id = ends[0].as_str().unwrap_or_default();
                    self.error(path, format!("task {} cannot precede itself", quoted(id)));
                } else {
                    pairs.push((a, b));
                }
            }
        }
        pairs
    }

    /// A task id string that must name a task.
    fn task_ref(&mut self, value: &Value, path: &str, ids: &TaskIds) -> Option<usize> {
        let id = value.as_str();
        let Some(id) = id else {
            self.expected(path, "a task id string", value);
            return None;
        };
        let found = ids.get(id);
        if found.is_none() {
            self.error(path, format!("unknown task {}", quoted(id)));
        }
        found
    }

    /// An HTN node. Invalid parts become empty parallel nodes, which add no precedences, so
    /// a cycle found in a partly invalid HTN is still a real one.
    fn htn_node(
        &mut self,
        value: &Value,
        path: &str,
        ids: &TaskIds,
        seen: &mut HashMap<usize, String>,
    ) -> HtnNode {
        let placeholder = HtnNode::Parallel {
            name: None,
            children: Vec::new(),
        };
        let object = match value {
            Value::String(id) => {
                let Some(task) = self.task_ref(value, path, ids) else {
                    return placeholder;
                };
                if let Some(first) = seen.get(&task) {
                    self.error(
                        path,
                        format!(
                            "task {} appears more than once in the HTN (first at {first})",
                            quoted(id)
                        ),
                    );
                    return placeholder;
                }
                seen.insert(task, path.to_string());
                return HtnNode::Task(task);
            }
            Value::Object(object) => object,
            _ => {
                self.expected(path, "a task id or an HTN node object", value);
                return placeholder;
            }
        };

        let sequential = self.required(object, path, "type").and_then(|kind| {
            let type_path = field(path, "type");
            match kind.as_str() {
                Some("sequential") => Some(true),
                Some("parallel") => Some(false),
                Some(other) => {
                    self.error(
                        type_path,
                        format!(
                            "unknown node type {}; expected \"sequential\" or \"parallel\"",
                            quoted(other)
                        ),
                    );
                    None
                }
                None => {
                    self.expected(&type_path, "\"sequential\" or \"parallel\"", kind);
                    None
                }
            }
        });
        let name = object
            .get("name")
            .and_then(|v| self.string(v, &field(path, "name")))
            .map(str::to_string);
        let children_path = field(path, "children");
        let children: Vec<HtnNode> = match self
            .required(object, path, "children")
            .and_then(|v| self.array(v, &children_path))
        {
            Some([]) => {
                self.error(&children_path, "must contain at least one child");
                Vec::new()
            }
            Some(list) => list
                .iter()
                .enumerate()
                .map(|(i, child)| self.htn_node(child, &index(&children_path, i), ids, seen))
                .collect(),
            None => Vec::new(),
        };
        match sequential {
            Some(true) => HtnNode::Sequential { name, children },
            Some(false) => HtnNode::Parallel { name, children },
            None => HtnNode::Parallel {
                name: None,
                children,
            },
        }
    }
}
