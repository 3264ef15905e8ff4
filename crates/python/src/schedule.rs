//! `Schedule` (one checked plan with its facts) and `PlanSet` (what `Problem.diverse` found).

use std::sync::Arc;

use prefsched_model::{feature_to_json, Problem, Schedule};
use prefsched_render::{svg_gantt, ColorKey};
use pyo3::exceptions::{PyImportError, PyIndexError, PyOverflowError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PySlice};
use serde_json::Value;

use crate::convert::to_py;
use crate::errors::bad;
use crate::problem::PyProblem;

/// One schedule: every task's start on its agent, checked by prefsched's independent checker.
///
/// `to_dict()` is the schedule JSON of the CLI (`prefsched solve --json`): `makespan`, `tasks`
/// (`id`, `agent`, `start`, `end`) and the facts of the run that found it.
#[pyclass(frozen, name = "Schedule", module = "prefsched")]
pub(crate) struct PySchedule {
    pub(crate) problem: Arc<Problem>,
    pub(crate) schedule: Schedule,
    /// The schedule document (schedule JSON plus the run's facts).
    pub(crate) doc: Value,
}

impl PySchedule {
    /// A schedule of `problem` with its document: `doc` gets the schedule's `makespan` and
    /// `tasks` (over anything of the same name in it).
    pub(crate) fn new(problem: Arc<Problem>, schedule: Schedule, mut doc: Value) -> PySchedule {
        let base = serde_json::to_value(&schedule).unwrap_or(Value::Null);
        if let (Value::Object(d), Value::Object(b)) = (&mut doc, base) {
            d.extend(b);
        }
        PySchedule {
            problem,
            schedule,
            doc,
        }
    }

    /// Start times in task order (the problem's).
    pub(crate) fn starts_vec(&self) -> PyResult<Vec<i64>> {
        self.schedule
            .starts(&self.problem)
            .ok_or_else(|| bad("the schedule does not list every task of its problem once"))
    }

    fn field<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, self.doc.get(key).unwrap_or(&Value::Null))
    }
}

#[pymethods]
impl PySchedule {
    /// The makespan (end of the last task).
    #[getter]
    fn makespan(&self) -> i64 {
        self.schedule.makespan
    }

    /// The solver's status for the run that found it ("optimal", "feasible", …).
    #[getter]
    fn status<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.field(py, "status")
    }

    /// Start time of each task: a dict task id → start.
    #[getter]
    fn starts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for t in &self.schedule.tasks {
            d.set_item(&t.id, t.start)?;
        }
        Ok(d)
    }

    /// End time of each task: a dict task id → end.
    #[getter]
    fn ends<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for t in &self.schedule.tasks {
            d.set_item(&t.id, t.end)?;
        }
        Ok(d)
    }

    /// Each preference's raw penalty λ on this schedule, keyed by where the preference came
    /// from (its sentence; " (2)", " (3)", … after a second or later preference of the same
    /// sentence); empty without preferences.
    #[getter]
    fn penalties<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        match self.doc.get("penalties") {
            Some(v) => to_py(py, v),
            None => Ok(PyDict::new(py).into_any()),
        }
    }

    /// Each preference's satisfaction as a fraction (1.0 = its best within the bound, 0.0 = as
    /// with no preference; below 0 is worse than that; above 1.0 only where the time-boxed
    /// probe for its best was cut short and this plan beat it: `preferences` gives the
    /// `scale_source`), keyed like `penalties`; `None` for a preference measured on no scale
    /// (a hard one).
    #[getter]
    fn satisfaction<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        if let Some(Value::Array(prefs)) = self.doc.get("preferences") {
            for p in prefs {
                // `key`: the origin, numbered when it repeats (as `penalties`); documents
                // written before keys existed have only the origin.
                let key = p
                    .get("key")
                    .or_else(|| p.get("origin"))
                    .and_then(Value::as_str)
                    .unwrap_or_default();
                d.set_item(
                    key,
                    to_py(py, p.get("satisfaction").unwrap_or(&Value::Null))?,
                )?;
            }
        }
        Ok(d)
    }

    /// Each preference on this schedule in the person's terms: a list of dicts with `origin`,
    /// `echo`, `satisfaction`, `penalty`, `weight`, `hard`, `best`, `baseline`.
    #[getter]
    fn preferences<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        match self.doc.get("preferences") {
            Some(v) => to_py(py, v),
            None => Ok(PyList::empty(py).into_any()),
        }
    }

    /// What sets this plan apart from the others shown with it, in words (from `select` and
    /// a session's rounds); `None` elsewhere.
    #[getter]
    fn description<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.field(py, "description")
    }

    /// The diverse round that found it (0: the makespan solve); `None` outside a plan set.
    #[getter]
    fn round<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.field(py, "round")
    }

    /// Whether Ctrl-C stopped the run that found it (then it is the best found so far).
    #[getter]
    fn interrupted(&self) -> bool {
        self.doc
            .get("interrupted")
            .and_then(Value::as_bool)
            .unwrap_or(false)
    }

    /// The schedule JSON (docs/formats.md) as a dict.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.doc)
    }

    /// The schedule JSON as text.
    fn to_json(&self) -> String {
        serde_json::to_string_pretty(&self.doc).unwrap_or_default()
    }

    /// A Gantt chart as SVG text: a lane per agent, tasks coloured by `color_by` (a feature
    /// name; default the first feature in name order).
    #[pyo3(signature = (color_by=None))]
    fn gantt_svg(&self, color_by: Option<String>) -> PyResult<String> {
        let p = &self.problem;
        let names = p.feature_names();
        let feature = match color_by {
            Some(f) if names.contains(&f) => Some(f),
            Some(f) => {
                return Err(bad(format!(
                    "color_by: the instance has no feature {f:?}; its features are: {}",
                    if names.is_empty() {
                        "(none)".into()
                    } else {
                        names.join(", ")
                    }
                )))
            }
            None => names.into_iter().next(),
        };
        let key = ColorKey::new(p, feature.as_deref());
        let title = format!("{} — makespan {}", p.name, self.schedule.makespan);
        Ok(svg_gantt(p, &self.schedule, &key, &title))
    }

    /// One row per task (`task`, `agent`, `start`, `end`, `duration` and a column per
    /// feature, named `feature:NAME` when the feature's name is one of those five) as a pandas
    /// DataFrame; needs pandas.
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pandas = py.import("pandas").map_err(|e| {
            PyImportError::new_err(format!("Schedule.to_pandas needs pandas ({e})"))
        })?;
        let p = &self.problem;
        let cols = PyDict::new(py);
        let by_id: std::collections::HashMap<&str, &prefsched_model::Task> =
            p.tasks.iter().map(|t| (t.id.as_str(), t)).collect();
        let rows = &self.schedule.tasks;
        cols.set_item(
            "task",
            rows.iter().map(|t| t.id.clone()).collect::<Vec<_>>(),
        )?;
        cols.set_item(
            "agent",
            rows.iter().map(|t| t.agent.clone()).collect::<Vec<_>>(),
        )?;
        cols.set_item("start", rows.iter().map(|t| t.start).collect::<Vec<_>>())?;
        cols.set_item("end", rows.iter().map(|t| t.end).collect::<Vec<_>>())?;
        cols.set_item(
            "duration",
            rows.iter().map(|t| t.end - t.start).collect::<Vec<_>>(),
        )?;
        for name in p.feature_names() {
            let values = PyList::empty(py);
            for t in rows {
                let v = by_id
                    .get(t.id.as_str())
                    .and_then(|task| task.features.get(&name))
                    .map(feature_to_json)
                    .unwrap_or(Value::Null);
                values.append(to_py(py, &v)?)?;
            }
            // A feature named like a column above keeps those columns: it gets a prefix (again,
            // while the name is taken, so that no feature hides another).
            let mut column = name;
            while CORE_COLUMNS.contains(&column.as_str()) || cols.contains(&column)? {
                column = format!("feature:{column}");
            }
            cols.set_item(column, values)?;
        }
        pandas.call_method1("DataFrame", (cols,))
    }

    /// Pickling (and `copy.deepcopy`, `multiprocessing`) keeps the problem and the schedule
    /// document; unpickling reads and checks the schedule again, as a schedule dict would be.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Reduced<'py>> {
        let load = py.get_type::<PySchedule>().getattr("_from_json")?;
        let problem = Py::new(
            py,
            PyProblem {
                problem: self.problem.clone(),
            },
        )?;
        Ok((load, (problem, self.doc.to_string())))
    }

    /// A schedule of `problem` from its document (what `__reduce__` keeps), read and checked.
    #[staticmethod]
    fn _from_json(problem: PyRef<'_, PyProblem>, text: &str) -> PyResult<PySchedule> {
        let doc: Value =
            serde_json::from_str(text).map_err(|e| bad(format!("schedule: not JSON: {e}")))?;
        let all = serde_json::json!({ "all": [&doc] }).to_string();
        let set = prefsched_model::parse_plans(&problem.problem, &all, "schedule")
            .map_err(|e| bad(e.to_string()))?;
        let starts = set
            .plans
            .first()
            .ok_or_else(|| bad("schedule: no plan in the document"))?;
        let schedule = Schedule::from_starts(&problem.problem, starts);
        Ok(PySchedule::new(problem.problem.clone(), schedule, doc))
    }

    /// Two schedules are equal when they are of equal problems and every task has the same
    /// agent, start and end (the facts of the runs that found them do not count).
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other.extract::<PyRef<'_, PySchedule>>().is_ok_and(|o| {
            self.schedule == o.schedule
                && (Arc::ptr_eq(&self.problem, &o.problem) || *self.problem == *o.problem)
        })
    }

    fn __hash__(&self) -> u64 {
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        self.schedule.hash(&mut h);
        h.finish()
    }

    fn __repr__(&self) -> String {
        let status = self
            .doc
            .get("status")
            .and_then(Value::as_str)
            .unwrap_or("-");
        format!(
            "<prefsched.Schedule of {}: makespan {}, {status}, {} tasks>",
            self.problem.name,
            self.schedule.makespan,
            self.schedule.tasks.len()
        )
    }
}

/// What `Schedule.__reduce__` gives pickle: the loader and its arguments.
type Reduced<'py> = (Bound<'py, PyAny>, (Py<PyProblem>, String));

/// The columns `to_pandas` always has, before the features'.
const CORE_COLUMNS: [&str; 5] = ["task", "agent", "start", "end", "duration"];

/// The plans of `Problem.diverse` (Algorithm 1): `best` the plans of each round (Π_b), `all`
/// every distinct plan found (Π_all), all within `bound` = ⌊α·t_opt⌋. Iterating goes over
/// `all`.
#[pyclass(frozen, name = "PlanSet", module = "prefsched")]
pub(crate) struct PyPlanSet {
    pub(crate) t_opt: i64,
    pub(crate) t_opt_status: String,
    pub(crate) bound: i64,
    pub(crate) best: Vec<Py<PySchedule>>,
    pub(crate) all: Vec<Py<PySchedule>>,
    pub(crate) rounds: Value,
    pub(crate) stopped: bool,
    pub(crate) backend: String,
}

#[pymethods]
impl PyPlanSet {
    /// Makespan of the seed plan (the optimum when `t_opt_status` is "optimal").
    #[getter]
    fn t_opt(&self) -> i64 {
        self.t_opt
    }
    /// Status of the makespan solve.
    #[getter]
    fn t_opt_status(&self) -> &str {
        &self.t_opt_status
    }
    /// ⌊α·t_opt⌋: every plan's makespan is at most this.
    #[getter]
    fn bound(&self) -> i64 {
        self.bound
    }
    /// The plans chosen by each round (Π_b).
    #[getter]
    fn best(&self, py: Python<'_>) -> Vec<Py<PySchedule>> {
        self.best.iter().map(|s| s.clone_ref(py)).collect()
    }
    /// Every distinct plan found (Π_all).
    #[getter]
    fn all(&self, py: Python<'_>) -> Vec<Py<PySchedule>> {
        self.all.iter().map(|s| s.clone_ref(py)).collect()
    }
    /// Per round: `round`, `status`, `objective`, `plans_new`, `best_is_new`, `seconds`.
    #[getter]
    fn rounds<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.rounds)
    }
    /// Whether Ctrl-C stopped the run (the plans are those found until then).
    #[getter]
    fn stopped(&self) -> bool {
        self.stopped
    }
    /// The solver that ran ("cpsat" or "pumpkin").
    #[getter]
    fn backend(&self) -> &str {
        &self.backend
    }
    fn __len__(&self) -> usize {
        self.all.len()
    }
    /// `plans[i]` (negative counts from the end) or `plans[a:b:c]` (a list).
    fn __getitem__(&self, py: Python<'_>, index: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        if let Ok(slice) = index.cast::<PySlice>() {
            let ix = slice.indices(self.all.len() as isize)?;
            let mut picked = Vec::with_capacity(ix.slicelength);
            let mut k = ix.start;
            for _ in 0..ix.slicelength {
                picked.push(self.all[k as usize].clone_ref(py));
                k += ix.step;
            }
            return Ok(PyList::new(py, picked)?.into_any().unbind());
        }
        let i: isize = match index.extract() {
            Ok(i) => i,
            // Beyond any index, as a list says it.
            Err(e) if e.is_instance_of::<PyOverflowError>(py) => {
                return Err(PyIndexError::new_err(format!(
                    "plan {index} out of range ({} plans)",
                    self.all.len()
                )))
            }
            Err(e) => return Err(e),
        };
        let n = self.all.len() as isize;
        let k = if i < 0 { i + n } else { i };
        if k < 0 || k >= n {
            return Err(PyIndexError::new_err(format!(
                "plan {i} out of range ({n} plans)"
            )));
        }
        Ok(self.all[k as usize].clone_ref(py).into_any())
    }
    fn __iter__(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let list = PyList::new(py, self.all.iter().map(|s| s.clone_ref(py)))?;
        Ok(list.try_iter()?.into_any().unbind())
    }
    fn __repr__(&self) -> String {
        format!(
            "<prefsched.PlanSet: t_opt {} ({}), bound {}, {} plans, {} rounds>",
            self.t_opt,
            self.t_opt_status,
            self.bound,
            self.all.len(),
            self.rounds.as_array().map_or(0, Vec::len)
        )
    }
}
