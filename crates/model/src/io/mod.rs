//! The wire formats (docs/formats.md): instance JSON in and out, schedules in and out.
//!
//! Domain types stay plain data; everything that knows about JSON lives here.

mod jobshop;
mod validate;

use std::fmt;
use std::path::{Path, PathBuf};

use serde::de::{Deserialize, Deserializer};
use serde::ser::{Serialize, SerializeStruct, Serializer};
use serde_json::{json, Map, Value};

use crate::graph::transitive_closure;
use crate::htn::{htn_pair_count, HtnPairIndex};
use crate::problem::{FeatureValue, HtnNode, Problem};
use crate::schedule::{Schedule, ScheduledTask};

pub use jobshop::{parse_jobshop, JobShop, JobShopFormat};
pub use validate::{MAX_DURATION, MAX_TASKS};

/// One problem found while validating an instance.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Diagnostic {
    /// Where: a JSON path like `tasks[3].duration` or `htn.children[1].children[0]`,
    /// or `""` for the root.
    pub path: String,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.path, self.message)
    }
}

/// Why an instance could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// The file could not be read.
    #[error("could not read {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The text is not well-formed JSON.
    #[error("{file}:{line}:{column}: malformed JSON: {message}")]
    Json {
        /// The file label.
        file: String,
        /// 1-based line of the error.
        line: usize,
        /// 1-based column of the error.
        column: usize,
        /// serde_json's description, without the position.
        message: String,
    },
    /// The JSON is not a valid instance; every problem found is listed.
    #[error("{file}: invalid instance:{}", list_diagnostics(diagnostics))]
    Invalid {
        /// The file label.
        file: String,
        /// All problems found, in document order.
        diagnostics: Vec<Diagnostic>,
    },
    /// A job-shop text file (OR-Library or Taillard format) that does not read.
    #[error("{file}:{line}: not a job-shop file: {message}")]
    JobShop {
        /// The file label.
        file: String,
        /// 1-based line of the error.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// The JSON is not a valid set of plans of the problem.
    #[error("{file}: invalid plans:{}", list_diagnostics(diagnostics))]
    InvalidPlans {
        /// The file label.
        file: String,
        /// The problems found (at most 20), in document order.
        diagnostics: Vec<Diagnostic>,
    },
}

fn list_diagnostics(diagnostics: &[Diagnostic]) -> String {
    diagnostics.iter().map(|d| format!("\n  {d}")).collect()
}

/// Parses and validates an instance. `file_label` names the source in errors, and its file
/// stem is the default name (`"instance"` if it has none).
pub fn parse_problem(text: &str, file_label: &str) -> Result<Problem, LoadError> {
    // A byte-order mark (what some Windows editors write first) is not part of the JSON.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let value: Value = serde_json::from_str(text).map_err(|e| {
        let mut err = json_error(&e, file_label);
        // A job-shop benchmark file (numbers, no braces) given where an instance belongs.
        if let LoadError::Json {
            message, line: 1, ..
        } = &mut err
        {
            if looks_like_job_shop(text) {
                message.push_str(
                    " (this looks like a job-shop benchmark file: convert it with `prefsched \
                     import jsp FILE` or `prefsched import taillard FILE`)",
                );
            }
        }
        err
    })?;
    let default_name = Path::new(file_label)
        .file_stem()
        .and_then(|s| s.to_str())
        .filter(|s| !s.is_empty())
        .unwrap_or("instance");
    validate::problem_from_value(&value, default_name).map_err(|diagnostics| LoadError::Invalid {
        file: file_label.to_string(),
        diagnostics,
    })
}

/// Reads, parses and validates an instance file.
pub fn load_problem(path: &Path) -> Result<Problem, LoadError> {
    let text = std::fs::read_to_string(path).map_err(|source| LoadError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_problem(&text, &path.display().to_string())
}

/// Parses a file of plans of `problem` and returns each plan's start times (problem task
/// order). Accepted shapes: `{"all": [schedule…]}` (what `prefsched diverse` writes; `best`
/// is used when there is no `all`), `{"schedules": [schedule…]}`, a bare array of schedules, or
/// one schedule. Every schedule must pass the checker; each problem is reported with its path
/// (`all[3]: …`).
pub fn parse_plans(problem: &Problem, text: &str, file_label: &str) -> Result<PlanSet, LoadError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let value: Value = serde_json::from_str(text).map_err(|e| json_error(&e, file_label))?;
    let invalid = |diagnostics| LoadError::InvalidPlans {
        file: file_label.to_string(),
        diagnostics,
    };
    let (key, items): (&str, Vec<Value>) = match &value {
        Value::Array(a) => ("", a.clone()),
        Value::Object(o) => match ["all", "best", "schedules"]
            .iter()
            .find_map(|k| o.get(*k).map(|v| (*k, v)))
        {
            Some((k, Value::Array(a))) => (k, a.clone()),
            Some((k, _)) => {
                return Err(invalid(vec![Diagnostic {
                    path: k.to_string(),
                    message: "must be an array of schedules".into(),
                }]))
            }
            None if o.contains_key("tasks") => ("", vec![value.clone()]),
            None => {
                return Err(invalid(vec![Diagnostic {
                    path: String::new(),
                    message: "no plans: expected \"all\", \"best\" or \"schedules\", or a schedule"
                        .into(),
                }]))
            }
        },
        _ => {
            return Err(invalid(vec![Diagnostic {
                path: String::new(),
                message: "expected an object or an array of schedules".into(),
            }]))
        }
    };
    let first_rows = items.first().and_then(|i| i.get("preferences")).cloned();
    let mut plans = Vec::with_capacity(items.len());
    let mut diagnostics = Vec::new();
    for (i, item) in items.into_iter().enumerate() {
        let path = format!("{key}[{i}]");
        match parse_schedule(item) {
            Err(e) => diagnostics.push(Diagnostic {
                path,
                message: format!("not a schedule: {e}"),
            }),
            Ok(s) => {
                let violations = crate::check(problem, &s, None);
                match (violations.first(), s.starts(problem)) {
                    (None, Some(starts)) => plans.push(starts),
                    (Some(v), _) => diagnostics.push(Diagnostic {
                        path,
                        message: format!("invalid schedule: {v}"),
                    }),
                    (None, None) => diagnostics.push(Diagnostic {
                        path,
                        message: "does not list every task once".into(),
                    }),
                }
            }
        }
        if diagnostics.len() >= 20 {
            break;
        }
    }
    if diagnostics.is_empty() {
        let preferences = value
            .get("preferences")
            .or(first_rows.as_ref())
            .filter(|v| v.is_array())
            .cloned();
        Ok(PlanSet {
            plans,
            bound: value.get("bound").and_then(Value::as_i64),
            preferences,
        })
    } else {
        Err(invalid(diagnostics))
    }
}

/// A schedule from JSON; an error names where in it the problem is ("tasks[3].start: invalid
/// type: string \"0\", expected i64"), not only what.
pub fn parse_schedule(value: Value) -> Result<Schedule, String> {
    serde_path_to_error::deserialize(value).map_err(|e| {
        let at = e.path().to_string();
        if at == "." {
            e.inner().to_string()
        } else {
            format!("{at}: {}", e.inner())
        }
    })
}

/// Plans read from a file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PlanSet {
    /// Each plan's start times, in problem task order.
    pub plans: Vec<Vec<i64>>,
    /// The makespan bound of the run, when the file states it (`"bound"`).
    pub bound: Option<i64>,
    /// The preference rows the file states (`"preferences"` at its top, else on its first
    /// schedule: what `diverse`, `solve` and `select` write), as written. Their `best` and
    /// `baseline` say what each preference's satisfaction was measured against in the run the
    /// plans came from, for a reader that weighs the same preferences again.
    pub preferences: Option<Value>,
}

/// Reads a plans file (see [`parse_plans`]); a name ending in `.gz` is gunzipped first.
pub fn load_plans(problem: &Problem, path: &Path) -> Result<PlanSet, LoadError> {
    let io = |source| LoadError::Io {
        path: path.to_path_buf(),
        source,
    };
    let bytes = std::fs::read(path).map_err(io)?;
    let text = if path.extension().is_some_and(|e| e == "gz") {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut flate2::read::GzDecoder::new(&bytes[..]), &mut s)
            .map_err(io)?;
        s
    } else {
        String::from_utf8(bytes)
            .map_err(|e| io(std::io::Error::new(std::io::ErrorKind::InvalidData, e)))?
    };
    parse_plans(problem, &text, &path.display().to_string())
}

/// Whether `text` starts like a job-shop file: lines of whole numbers (JSPLIB's comment lines
/// start with "#").
fn looks_like_job_shop(text: &str) -> bool {
    let mut lines = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'));
    lines.next().is_some_and(|first| {
        let numbers = first.split_whitespace().count();
        numbers >= 2 && first.split_whitespace().all(|w| w.parse::<u64>().is_ok())
    })
}

fn json_error(error: &serde_json::Error, file: &str) -> LoadError {
    let full = error.to_string();
    let position = format!(" at line {} column {}", error.line(), error.column());
    LoadError::Json {
        file: file.to_string(),
        line: error.line(),
        column: error.column(),
        message: full.strip_suffix(&position).unwrap_or(&full).to_string(),
    }
}

/// Serialise a problem back to the instance JSON format (round-trips through parse_problem).
///
/// The explicit `precedences` written are the reduced pairs that the HTN does not give,
/// padded with further implied pairs so that [`Problem::precedence_count_full`] is kept.
pub fn problem_to_json(problem: &Problem) -> Value {
    let agents: Vec<Value> = problem
        .agents
        .iter()
        .map(|a| json!({"id": a.id, "kind": a.kind.as_str()}))
        .collect();
    let tasks: Vec<Value> = problem
        .tasks
        .iter()
        .map(|t| {
            let features: Map<String, Value> = t
                .features
                .iter()
                .map(|(k, v)| (k.clone(), feature_to_json(v)))
                .collect();
            json!({
                "id": t.id,
                "agent": problem.agents[t.agent].id,
                "duration": t.duration,
                "features": features,
            })
        })
        .collect();
    let precedences: Vec<Value> = explicit_precedences(problem)
        .into_iter()
        .map(|(a, b)| json!([problem.tasks[a].id, problem.tasks[b].id]))
        .collect();
    let mut root = json!({
        "name": problem.name,
        "agents": agents,
        "tasks": tasks,
        "precedences": precedences,
    });
    if let Some(htn) = &problem.htn {
        root["htn"] = htn_to_json(problem, htn);
    }
    if !problem.vocabulary.is_empty() {
        let vocabulary: Map<String, Value> = problem
            .vocabulary
            .entries
            .iter()
            .map(|e| (e.target.to_string(), json!(e.phrases)))
            .collect();
        root["vocabulary"] = Value::Object(vocabulary);
    }
    root
}

/// A feature value as JSON: a string, a boolean or an integer.
pub fn feature_to_json(value: &FeatureValue) -> Value {
    match value {
        FeatureValue::Str(s) => Value::from(s.as_str()),
        FeatureValue::Bool(b) => Value::from(*b),
        FeatureValue::Int(i) => Value::from(*i),
    }
}

fn htn_to_json(problem: &Problem, node: &HtnNode) -> Value {
    let (kind, name, children) = match node {
        HtnNode::Task(t) => return Value::from(problem.tasks[*t].id.as_str()),
        HtnNode::Sequential { name, children } => ("sequential", name, children),
        HtnNode::Parallel { name, children } => ("parallel", name, children),
    };
    let mut object = json!({
        "type": kind,
        "children": children.iter().map(|c| htn_to_json(problem, c)).collect::<Vec<_>>(),
    });
    if let Some(name) = name {
        object["name"] = Value::from(name.as_str());
    }
    object
}

/// Explicit pairs that, with the HTN, give the same reduction and the same full count.
fn explicit_precedences(problem: &Problem) -> Vec<(usize, usize)> {
    let n = problem.tasks.len();
    let index = problem.htn.as_ref().map(|htn| HtnPairIndex::new(htn, n));
    let in_htn = |a, b| index.as_ref().is_some_and(|i| i.contains(a, b));
    let htn_count = problem.htn.as_ref().map_or(0, htn_pair_count);
    let mut pairs: Vec<(usize, usize)> = problem
        .precedences
        .iter()
        .copied()
        .filter(|&(a, b)| !in_htn(a, b))
        .collect();
    let missing = problem
        .precedence_count_full
        .saturating_sub(htn_count + pairs.len());
    if missing > 0 {
        if let Ok(closure) = transitive_closure(n, &problem.precedences) {
            let padding: Vec<(usize, usize)> = closure
                .into_iter()
                .filter(|&(a, b)| !in_htn(a, b) && pairs.binary_search(&(a, b)).is_err())
                .take(missing)
                .collect();
            pairs.extend(padding);
            pairs.sort_unstable();
        }
    }
    pairs
}

impl Serialize for ScheduledTask {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut s = serializer.serialize_struct("ScheduledTask", 4)?;
        s.serialize_field("id", &self.id)?;
        s.serialize_field("agent", &self.agent)?;
        s.serialize_field("start", &self.start)?;
        s.serialize_field("end", &self.end)?;
        s.end()
    }
}

impl Serialize for Schedule {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut s = serializer.serialize_struct("Schedule", 2)?;
        s.serialize_field("makespan", &self.makespan)?;
        s.serialize_field("tasks", &self.tasks)?;
        s.end()
    }
}

/// Wire shape of a scheduled task; unknown fields are ignored.
#[derive(serde::Deserialize)]
struct WireTask {
    id: String,
    agent: String,
    start: i64,
    end: i64,
}

/// Wire shape of a schedule; unknown fields (`status`, `penalties`, ...) are ignored.
#[derive(serde::Deserialize)]
struct WireSchedule {
    makespan: i64,
    tasks: Vec<ScheduledTask>,
}

impl<'de> Deserialize<'de> for ScheduledTask {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let WireTask {
            id,
            agent,
            start,
            end,
        } = WireTask::deserialize(deserializer)?;
        Ok(ScheduledTask {
            id,
            agent,
            start,
            end,
        })
    }
}

impl<'de> Deserialize<'de> for Schedule {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let WireSchedule { makespan, tasks } = WireSchedule::deserialize(deserializer)?;
        Ok(Schedule { makespan, tasks })
    }
}

#[cfg(test)]
mod tests;
