//! `Problem`: an instance (agents, tasks with features, the HTN) and what runs on it —
//! `solve`, `diverse`, `select` — each as the CLI's command of the same name does it.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use prefsched_cp::{
    backend_for, solve_backend_for, Backend, BackendChoice, SolveParams, StopToken,
};
use prefsched_model::{
    feature_to_json, load_problem, lower_bound, parse_problem, Problem, Schedule,
};
use prefsched_plan::{diverse, makespan, solve_then_preferred, DiverseConfig, Plan};
use prefsched_prefs::{report, Preference, Preferences, Uncompiled, Weighting};
use prefsched_select::{Method, SelectConfig};
use pyo3::exceptions::{PyKeyboardInterrupt, PyUserWarning};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use serde_json::{json, Value};

use crate::convert::{from_py, to_py};
use crate::errors::{bad, cp, failure, plan};
use crate::interrupt;
use crate::preference::{echoes, gather};
use crate::progress::Progress;
use crate::schedule::{PyPlanSet, PySchedule};

/// A task-allocation problem: agents (the human and the robots), tasks with an agent, a
/// duration and features, and the hierarchical task network that orders them.
///
/// Load one with `Problem.load(path)`, `Problem.from_json(text)` or `Problem.from_dict(d)`
/// (the instance format of docs/formats.md); a bad instance raises `BadInput` naming every
/// problem found, each with its JSON path.
#[pyclass(frozen, name = "Problem", module = "prefsched")]
pub(crate) struct PyProblem {
    pub(crate) problem: Arc<Problem>,
}

/// The backend a call asks for (for one optimisation, `solve`: `auto` is the portfolio), with
/// a warning when `auto` falls back to Pumpkin.
pub(crate) fn backend(py: Python<'_>, name: &str, one_solve: bool) -> PyResult<Box<dyn Backend>> {
    let choice: BackendChoice = name
        .parse()
        .map_err(|e: String| bad(format!("backend: {e}")))?;
    let (backend, note) = if one_solve {
        solve_backend_for(choice)
    } else {
        backend_for(choice)
    }
    .map_err(cp)?;
    if choice == BackendChoice::Auto && backend.name() == "pumpkin" {
        let msg = note.unwrap_or_else(|| "backend: pumpkin".into());
        let msg = std::ffi::CString::new(msg).unwrap_or_default();
        PyErr::warn(py, &py.get_type::<PyUserWarning>(), &msg, 1)?;
    }
    Ok(backend)
}

/// The CP-SAT library this process loads (a path), or `None` when it does not load (then
/// `backend="auto"` runs Pumpkin).
#[pyfunction]
pub(crate) fn cpsat_library() -> Option<String> {
    prefsched_cp::cpsat::CpSat::load()
        .ok()
        .map(|c| c.library_path().display().to_string())
}

fn check_alpha(alpha: f64) -> PyResult<()> {
    prefsched_plan::check_alpha(alpha).map_err(|e| bad(format!("alpha {e}")))
}

fn check_workers(workers: Option<usize>) -> PyResult<()> {
    if workers == Some(0) {
        Err(bad("workers must be at least 1"))
    } else {
        Ok(())
    }
}

/// A time limit argument: positive, finite, at most a day (`check_seconds`, the CLI's rule).
fn positive_seconds(name: &str, s: Option<f64>) -> PyResult<Option<f64>> {
    match s {
        Some(x) => prefsched_plan::check_seconds(x)
            .map(|_| Some(x))
            .map_err(|e| bad(format!("{name}: {e}"))),
        None => Ok(None),
    }
}

/// A plan's `status` among many (`diverse`, a session's round): "optimal" when it is proven to
/// be of optimal makespan and nothing else is weighed (no soft preference in force), else
/// "feasible" (it meets the bound and every rule; the run optimised something else too).
pub(crate) fn plan_status(
    t_opt: i64,
    t_opt_status: &str,
    makespan: i64,
    soft_preferences: bool,
) -> &'static str {
    if !soft_preferences && t_opt_status == "optimal" && makespan == t_opt {
        "optimal"
    } else {
        "feasible"
    }
}

/// The facts every run adds to the schedules it returns.
fn with_preferences(
    doc: &mut Value,
    problem: &Problem,
    prefs: &[Preference],
    terms: &Preferences,
    starts: &[i64],
) {
    if prefs.is_empty() {
        return;
    }
    let echoes = echoes(problem, prefs);
    doc["penalties"] = report::penalties_json(terms, starts);
    doc["preferences"] = report::preferences_json(&echoes, terms, starts);
}

/// Plans given to `select`.
struct PlansGiven {
    /// Each plan's start times.
    starts: Vec<Vec<i64>>,
    /// The bound they were made under, when they say one.
    bound: Option<i64>,
    /// The preference rows they state (the run's scales).
    rows: Option<Value>,
    /// Per plan, `{"status", "round"}` of its document (null where none).
    origin: Vec<Value>,
}

impl PyProblem {
    /// The instance JSON as text (what pickling keeps).
    pub(crate) fn json_text(&self) -> String {
        prefsched_model::problem_to_json(&self.problem).to_string()
    }

    /// A solved schedule as a Python `Schedule`.
    fn schedule(&self, schedule: Schedule, doc: Value) -> PySchedule {
        PySchedule::new(self.problem.clone(), schedule, doc)
    }

    /// Plans given to `select`: a `PlanSet` (its bound), or a list of `Schedule`s / schedule
    /// dicts (the bound their documents say, else their largest makespan); with the
    /// preference rows of the first schedule (the scales of the run the plans came from; see
    /// `prefsched_model::PlanSet::preferences`) and each plan's `status` and `round`.
    fn plans_of(&self, plans: &Bound<'_, PyAny>) -> PyResult<PlansGiven> {
        let facts = |doc: &Value| json!({"status": doc.get("status"), "round": doc.get("round")});
        if let Ok(set) = plans.extract::<PyRef<'_, PyPlanSet>>() {
            let py = plans.py();
            // Start times are in the order of their own problem's tasks: another problem's
            // plans would index past this one's tasks, or mean other tasks.
            let foreign = set.all.iter().any(|s| {
                let p = &s.bind(py).get().problem;
                !Arc::ptr_eq(p, &self.problem) && **p != *self.problem
            });
            if foreign {
                return Err(bad(
                    "these plans are of another problem: select plans of this problem \
                     (Problem.diverse on it, or schedules loaded for it)",
                ));
            }
            let starts = set
                .all
                .iter()
                .map(|s| s.bind(py).get().starts_vec())
                .collect::<PyResult<Vec<_>>>()?;
            let origin = set
                .all
                .iter()
                .map(|s| facts(&s.bind(py).get().doc))
                .collect();
            let rows = set
                .all
                .first()
                .and_then(|s| s.bind(py).get().doc.get("preferences").cloned())
                .filter(Value::is_array);
            return Ok(PlansGiven {
                starts,
                bound: Some(set.bound),
                rows,
                origin,
            });
        }
        let mut out = Vec::new();
        let mut origin = Vec::new();
        let mut seen = std::collections::HashSet::new();
        let mut bounds = Vec::new();
        let mut rows = None;
        let iter = plans
            .try_iter()
            .map_err(|_| bad("plans: a PlanSet or a list of schedules"))?;
        // A `Schedule` goes through the same reading and checking as a schedule dict, by its
        // task ids against this problem (it may be of another problem object).
        for (k, item) in iter.enumerate() {
            let item = item?;
            let doc = match item.extract::<PyRef<'_, PySchedule>>() {
                Ok(s) => s.doc.clone(),
                Err(_) => from_py(&item, &format!("plans[{k}]"))?,
            };
            let text = json!({ "all": [&doc] }).to_string();
            let set = prefsched_model::parse_plans(&self.problem, &text, &format!("plans[{k}]"))
                .map_err(|e| bad(e.to_string()))?;
            // The same plan given twice is one plan (it could otherwise be shown twice).
            for plan in set.plans {
                if seen.insert(plan.clone()) {
                    out.push(plan);
                    origin.push(facts(&doc));
                }
            }
            bounds.push(doc.get("bound").and_then(Value::as_i64));
            if k == 0 {
                rows = doc.get("preferences").cloned().filter(Value::is_array);
            }
        }
        let bound = match bounds.first() {
            Some(Some(b)) if bounds.iter().all(|x| *x == Some(*b)) => Some(*b),
            _ => None,
        };
        Ok(PlansGiven {
            starts: out,
            bound,
            // Scales hold for one bound: only when every plan states the same one.
            rows: rows.filter(|_| bound.is_some()),
            origin,
        })
    }
}

#[pymethods]
impl PyProblem {
    /// Read an instance file (JSON, docs/formats.md).
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<PyProblem> {
        let problem = load_problem(&path).map_err(|e| bad(e.to_string()))?;
        Ok(PyProblem {
            problem: Arc::new(problem),
        })
    }

    /// An instance from its JSON text.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<PyProblem> {
        let problem = parse_problem(text, "<json>").map_err(|e| bad(e.to_string()))?;
        Ok(PyProblem {
            problem: Arc::new(problem),
        })
    }

    /// An instance from a dict (as `json.load` gives it).
    #[staticmethod]
    fn from_dict(d: &Bound<'_, PyAny>) -> PyResult<PyProblem> {
        let value = from_py(d, "instance")?;
        let problem =
            parse_problem(&value.to_string(), "<dict>").map_err(|e| bad(e.to_string()))?;
        Ok(PyProblem {
            problem: Arc::new(problem),
        })
    }

    /// The instance's name.
    #[getter]
    fn name(&self) -> &str {
        &self.problem.name
    }

    /// The tasks, in order: dicts with `id`, `agent` (its id), `duration` and `features`.
    #[getter]
    fn tasks<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let p = &self.problem;
        let list = PyList::empty(py);
        for t in &p.tasks {
            let features: serde_json::Map<String, Value> = t
                .features
                .iter()
                .map(|(k, v)| (k.clone(), feature_to_json(v)))
                .collect();
            let v = json!({
                "id": t.id, "agent": p.agents[t.agent].id, "duration": t.duration,
                "features": features,
            });
            list.append(to_py(py, &v)?)?;
        }
        Ok(list)
    }

    /// The agents: dicts with `id` and `kind` ("human", "robot", …).
    #[getter]
    fn agents<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for a in &self.problem.agents {
            list.append(to_py(py, &json!({"id": a.id, "kind": a.kind.as_str()}))?)?;
        }
        Ok(list)
    }

    /// Each feature's name → its distinct values over the tasks, in first-seen order.
    #[getter]
    fn features<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for name in self.problem.feature_names() {
            let mut values: Vec<Value> = Vec::new();
            for t in &self.problem.tasks {
                if let Some(v) = t.features.get(&name).map(feature_to_json) {
                    if !values.contains(&v) {
                        values.push(v);
                    }
                }
            }
            d.set_item(name, to_py(py, &Value::Array(values))?)?;
        }
        Ok(d)
    }

    /// max(critical path, largest agent load): no schedule is shorter.
    #[getter]
    fn lower_bound(&self) -> i64 {
        lower_bound(&self.problem).value()
    }

    /// The instance as a dict (the instance JSON).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &prefsched_model::problem_to_json(&self.problem))
    }

    /// A schedule of minimum makespan; with `prefer`, the best plan for the preferences
    /// within ⌊alpha·t_opt⌋ (scale-free weights: weight 2 means twice as important).
    ///
    /// `backend`: "auto" (the portfolio: CP-SAT and Pumpkin race, the first proof wins; Pumpkin
    /// alone with a warning when the CP-SAT library does not load), "cpsat", "pumpkin" or
    /// "portfolio". `time_limit` in seconds, per solve (None: until proven): with `prefer`
    /// the run is the makespan solve, a probe per soft preference (each at most
    /// min(time_limit, 2 s)) and the preference solve, each with its own limit, so it can
    /// take several times `time_limit`, as `prefsched solve`. `workers`: threads (None:
    /// every core, as `prefsched solve`). Ctrl-C stops the search and returns the best
    /// schedule so far (`interrupted` is then True).
    #[pyo3(signature = (time_limit=None, backend="auto", workers=None, seed=0, prefer=None, alpha=1.2))]
    #[allow(clippy::too_many_arguments, reason = "the Python signature")]
    fn solve(
        &self,
        py: Python<'_>,
        time_limit: Option<f64>,
        backend: &str,
        workers: Option<usize>,
        seed: u64,
        prefer: Option<&Bound<'_, PyAny>>,
        alpha: f64,
    ) -> PyResult<PySchedule> {
        check_alpha(alpha)?;
        let time_limit = positive_seconds("time_limit", time_limit)?;
        check_workers(workers)?;
        let p = self.problem.clone();
        let preferences = gather(&p, prefer)?;
        let backend = self::backend(py, backend, true)?;
        let stop = StopToken::new();
        let params = SolveParams {
            time_limit: time_limit.map(Duration::from_secs_f64),
            // As `prefsched solve`: every core unless told otherwise.
            workers: workers.unwrap_or_else(prefsched_cp::all_cores),
            seed,
            stop: Some(stop.clone()),
            ..SolveParams::default()
        };
        let b = backend.as_ref();
        let terms = Uncompiled::new(&preferences).weighted(Weighting::ScaleFree);
        let run = interrupt::run(py, &stop, || {
            solve_then_preferred(&p, b, &terms, alpha, &params)
        })?;
        let (out, preferred) = run.value.map_err(|e| plan(e, "solving"))?;
        let interrupted = run.signal.is_some() || out.raw.stopped;
        let signalled = run.signal.is_some();
        // Nothing found before Ctrl-C: the KeyboardInterrupt itself.
        let ctrl_c = run
            .signal
            .filter(|e| e.is_instance_of::<PyKeyboardInterrupt>(py));
        let Some(schedule) = out.schedule.clone() else {
            return Err(
                ctrl_c.unwrap_or_else(|| failure(format!("no schedule found ({})", out.status)))
            );
        };
        let mut doc = out.document(&p, &schedule);
        doc["interrupted"] = json!(interrupted);
        let Some(r) = preferred else {
            return Ok(self.schedule(schedule, doc));
        };
        // Stopped before the preferences' solve found a plan: the best found so far is the
        // preference-free plan (each preference at 0 %, or 100 % on a scale whose best is its
        // own value), when it breaks no hard one.
        let fallback = || -> Option<(Schedule, Vec<i64>)> {
            use prefsched_plan::ObjectiveTerms;
            let starts = schedule.starts(&p)?;
            (signalled && r.terms.violations(&p, &starts).is_empty())
                .then(|| (schedule.clone(), starts))
        };
        let found = match (r.schedule.clone(), r.starts.clone()) {
            (Some(s), Some(starts)) => Some((s, starts)),
            _ => fallback(),
        };
        let Some((s, starts)) = found else {
            if let Some(e) = ctrl_c {
                return Err(e);
            }
            let why = py.detach(|| {
                prefsched_prefs::conflict::why_no_plan(&p, b, &preferences, &r, &params)
            });
            return Err(failure(why));
        };
        with_preferences(&mut doc, &p, &preferences, &r.terms, &starts);
        if r.schedule.is_some() {
            doc["status"] = json!(r.status.as_str());
        } else {
            doc["status"] = json!(prefsched_cp::Status::Feasible.as_str());
        }
        doc["t_opt"] = json!(r.bound.t_opt);
        doc["bound"] = json!(r.bound.bound);
        doc["weighting"] = json!(Weighting::ScaleFree.as_str());
        Ok(self.schedule(s, doc))
    }

    /// Algorithm 1: the optimal makespan t_opt, then `k` rounds of plans as far as possible
    /// from the plans chosen so far, all within ⌊alpha·t_opt⌋; with `prefer`, the preferences
    /// join every round's objective.
    ///
    /// `round_time`: wall seconds per round (default 10); `round_dtime`: deterministic time
    /// per round instead (same seed, same plans; the makespan solve gets 10× as much).
    /// `progress`: a callable given a dict per finished round (`round`, `of`, `status`,
    /// `plans`, `seconds`). Ctrl-C stops and returns the plans found so far (`stopped`).
    #[pyo3(signature = (k=10, alpha=1.2, round_time=None, round_dtime=None, seed=0, prefer=None, backend="auto", workers=None, time_limit=None, progress=None))]
    #[allow(clippy::too_many_arguments, reason = "the Python signature")]
    fn diverse(
        &self,
        py: Python<'_>,
        k: usize,
        alpha: f64,
        round_time: Option<f64>,
        round_dtime: Option<f64>,
        seed: u64,
        prefer: Option<&Bound<'_, PyAny>>,
        backend: &str,
        workers: Option<usize>,
        time_limit: Option<f64>,
        progress: Option<Py<PyAny>>,
    ) -> PyResult<PyPlanSet> {
        check_alpha(alpha)?;
        let round_time = positive_seconds("round_time", round_time)?;
        let round_dtime = positive_seconds("round_dtime", round_dtime)?;
        let time_limit = positive_seconds("time_limit", time_limit)?;
        if round_time.is_some() && round_dtime.is_some() {
            return Err(bad("give round_time or round_dtime, not both"));
        }
        check_workers(workers)?;
        let p = self.problem.clone();
        let preferences = gather(&p, prefer)?;
        let backend = self::backend(py, backend, false)?;
        let stop = StopToken::new();
        // The CLI's limits (`prefsched diverse`): one owner, the same defaults.
        let (round_limit, seed_limit) = DiverseConfig::limits(round_time, round_dtime, time_limit);
        let config = DiverseConfig {
            k,
            alpha,
            round_limit,
            seed_limit,
            workers: workers.unwrap_or(1),
            seed,
            stop: Some(stop.clone()),
            ..DiverseConfig::default()
        };
        let b = backend.as_ref();
        let reporter = Progress::new(py, progress.as_ref(), &stop)?;
        let mut run = interrupt::run(py, &stop, || {
            let mut on_progress = |ev: prefsched_plan::Progress| {
                if let prefsched_plan::Progress::RoundDone(r) = ev {
                    reporter.tell(
                        json!({"round": r.round, "of": k, "status": r.status.as_str(),
                               "plans": r.plans_total, "seconds": r.seconds}),
                    );
                }
            };
            diverse(
                &p,
                b,
                &config,
                &Uncompiled::new(&preferences).weighted(Weighting::ScaleFree),
                &mut on_progress,
            )
        })?;
        reporter.settle(py, &mut run)?;
        // No plan because the hard preferences cannot all hold: say which (as `solve` does).
        if let Err(e) = &run.value {
            let why = py.detach(|| {
                prefsched_prefs::conflict::why_diverse_failed(&p, b, &preferences, &config, e)
            });
            if let Some(why) = why {
                return Err(failure(format!("diverse plan generation: {why}")));
            }
        }
        let out = run.value.map_err(|e| plan(e, "diverse plan generation"))?;
        if out.all.is_empty() {
            return Err(match run.signal {
                Some(e) => e,
                None => failure("no plan found"),
            });
        }
        let status = out.t_opt_status.as_str().to_string();
        let soft = preferences.iter().any(|x| !x.enforced());
        let sched = |x: &Plan| -> PyResult<Py<PySchedule>> {
            let plan_status = plan_status(out.t_opt, &status, x.makespan, soft);
            let mut doc = json!({
                "instance": p.name, "status": plan_status, "backend": b.name(),
                "round": x.round, "t_opt": out.t_opt, "bound": out.bound,
                "penalties": {}, "interrupted": out.stopped,
            });
            with_preferences(&mut doc, &p, &preferences, &out.terms, &x.starts);
            Py::new(py, self.schedule(x.schedule(&p), doc))
        };
        let rounds: Vec<Value> = out
            .rounds
            .iter()
            .map(|r| {
                json!({
                    "round": r.round, "status": r.status.as_str(), "objective": r.objective,
                    "plans_new": r.plans_new, "best_is_new": r.best_is_new, "seconds": r.seconds,
                })
            })
            .collect();
        Ok(PyPlanSet {
            t_opt: out.t_opt,
            t_opt_status: status.clone(),
            bound: out.bound,
            best: out.best.iter().map(&sched).collect::<PyResult<_>>()?,
            all: out.all.iter().map(&sched).collect::<PyResult<_>>()?,
            rounds: Value::Array(rounds),
            stopped: out.stopped,
            backend: b.name().to_string(),
        })
    }

    /// Choose `n` plans to show out of `plans` (a `PlanSet` or a list of `Schedule`s or
    /// schedule dicts): graph2vec embeddings of the schedule graphs over `features` (None:
    /// every feature), clustered; `method` "cluster" (default), "paper" (Ward + medoids),
    /// "topk" (lowest cost) or "random". The same seed gives the same plans. Each chosen
    /// schedule says what sets it apart (`description`) and its preferences' satisfaction.
    #[pyo3(signature = (plans, features=None, n=20, method="cluster", seed=0, prefer=None))]
    #[allow(clippy::too_many_arguments, reason = "the Python signature")]
    fn select(
        &self,
        py: Python<'_>,
        plans: &Bound<'_, PyAny>,
        features: Option<Vec<String>>,
        n: usize,
        method: &str,
        seed: u64,
        prefer: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Vec<PySchedule>> {
        let p = self.problem.clone();
        let PlansGiven {
            starts,
            bound,
            rows,
            origin,
        } = self.plans_of(plans)?;
        if starts.is_empty() {
            return Err(bad("plans: no plans"));
        }
        if n == 0 {
            return Err(bad("n must be at least 1"));
        }
        let method: Method = method
            .parse()
            .map_err(|e: prefsched_select::SelectError| bad(format!("method: {e}")))?;
        let bound =
            bound.unwrap_or_else(|| starts.iter().map(|s| makespan(&p, s)).max().unwrap_or(0));
        let preferences = gather(&p, prefer)?;
        // Only plans that meet every hard preference are candidates (indices kept).
        let index_of = prefsched_session::admissible(&p, &starts, bound, &preferences)
            .map_err(|e| bad(format!("plans: {e}")))?;
        let starts: Vec<Vec<i64>> = index_of.iter().map(|&i| starts[i].clone()).collect();
        let features = features.unwrap_or_else(|| p.feature_names());
        let mut cfg = SelectConfig::new(features);
        cfg.n = n;
        cfg.method = method;
        cfg.seed = seed;
        let showing = py.detach(|| {
            prefsched_session::choose_to_show(
                &p,
                &starts,
                bound,
                &preferences,
                Weighting::ScaleFree,
                rows.as_ref(),
                1,
                &cfg,
            )
        });
        let showing = showing.map_err(|e| bad(e.to_string()))?;
        let echoes = echoes(&p, &preferences);
        showing
            .selection
            .chosen
            .iter()
            .enumerate()
            .map(|(k, c)| {
                let s = &starts[c.plan];
                let given = index_of[c.plan];
                let facts = origin.get(given);
                let mut doc = json!({
                    "instance": p.name, "index": given, "cluster_size": c.cluster_size,
                    "status": facts.and_then(|f| f.get("status")),
                    "round": facts.and_then(|f| f.get("round")),
                    "description": showing.descriptions.get(k), "bound": bound,
                    "cost": showing.costs[c.plan].cost, "method": method.as_str(),
                    "penalties": report::penalties_json(&showing.terms, s),
                });
                if !preferences.is_empty() {
                    doc["preferences"] = report::preferences_json(&echoes, &showing.terms, s);
                }
                Ok(self.schedule(Schedule::from_starts(&p, s), doc))
            })
            .collect()
    }

    /// Pickling (and `copy.deepcopy`, `multiprocessing`) goes through the instance JSON.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let load = py.get_type::<PyProblem>().getattr("from_json")?;
        Ok((load, (self.json_text(),)))
    }

    /// Two problems are equal when their instances are (the same instance JSON).
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .extract::<PyRef<'_, PyProblem>>()
            .is_ok_and(|o| Arc::ptr_eq(&self.problem, &o.problem) || *self.problem == *o.problem)
    }

    fn __hash__(&self) -> u64 {
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        self.json_text().hash(&mut h);
        h.finish()
    }

    fn __repr__(&self) -> String {
        let p = &self.problem;
        format!(
            "<prefsched.Problem {}: {} tasks, {} agents>",
            p.name,
            p.tasks.len(),
            p.agents.len()
        )
    }
}
