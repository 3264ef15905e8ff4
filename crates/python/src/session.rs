//! `Session`: the elicitation loop of the terminal session (`prefsched session`) over the same
//! SQLite file — run a round, say a sentence (confirmed at once, as `y` at the prompt), pick a
//! plan, export — so a session started in Python can be continued in the terminal or the web.

use std::path::PathBuf;
use std::sync::{Arc, Mutex, MutexGuard, TryLockError};

use prefsched_cp::{backend_for, Status, StopToken};
use prefsched_plan::PlanError;
use prefsched_session::{Session, SessionError, SessionId, Settings, Store};
use pyo3::prelude::*;
use serde_json::{json, Value};

use crate::convert::{from_py, to_py};
use crate::errors::{bad, failure, session};
use crate::interrupt;
use crate::preference::{translator_named, PyPreference};
use crate::problem::PyProblem;
use crate::progress::Progress;
use crate::schedule::PySchedule;

/// One person's loop, stored in a SQLite file: `Session(db_path, problem)` starts a new one,
/// `Session(db_path, id=N)` opens a stored one; `db_path=":memory:"` keeps it in memory only.
///
/// `settings`: a dict of the session settings (docs/formats.md: `k`, `alpha`, `round_limit`,
/// `shown`, `features`, `backend`, `aim`, …; the rest keep their defaults).
#[pyclass(frozen, name = "Session", module = "prefsched")]
pub(crate) struct PySession {
    inner: Mutex<Session>,
    problem: Arc<prefsched_model::Problem>,
    translator: String,
}

impl PySession {
    /// The session, or an error at once when another thread holds it (a round running there):
    /// waiting here with the GIL held would stop that round from calling back into Python,
    /// and waiting without it would leave Ctrl-C unheard.
    fn lock(&self) -> PyResult<MutexGuard<'_, Session>> {
        match self.inner.try_lock() {
            Ok(guard) => Ok(guard),
            Err(TryLockError::WouldBlock) => Err(failure(
                "the session is busy: a call of it is running (a round, in another thread or \
                 the one whose progress callable this is); call it again when that call has \
                 returned",
            )),
            Err(TryLockError::Poisoned(_)) => {
                Err(failure("the session is unusable after an earlier failure"))
            }
        }
    }

    /// The shown plans of round `r` as `Schedule`s (with description and satisfaction).
    fn shown_of(&self, s: &Session, r: usize) -> PyResult<Vec<PySchedule>> {
        let round = s
            .rounds()
            .get(r)
            .ok_or_else(|| bad(format!("no round {r}")))?;
        round
            .shown
            .iter()
            .map(|sh| {
                let mut doc = s
                    .schedule_json(r, sh.plan)
                    .ok_or_else(|| failure(format!("round {r} has no plan {}", sh.plan)))?;
                doc["description"] = json!(sh.description);
                doc["cluster_size"] = json!(sh.cluster_size);
                doc["kept"] = json!(sh.kept);
                doc["cost"] = json!(sh.cost);
                let soft = round.preferences.iter().any(|x| !x.preference.enforced());
                doc["status"] = json!(crate::problem::plan_status(
                    round.t_opt,
                    &round.t_opt_status,
                    sh.makespan,
                    soft
                ));
                if let Some(Value::Array(prefs)) = doc.get_mut("preferences") {
                    for (p, sat) in prefs.iter_mut().zip(&sh.satisfaction) {
                        p["satisfaction"] = json!(sat);
                    }
                }
                let schedule = round
                    .schedule(&self.problem, sh.plan)
                    .ok_or_else(|| failure(format!("round {r} has no plan {}", sh.plan)))?;
                Ok(PySchedule::new(self.problem.clone(), schedule, doc))
            })
            .collect()
    }
}

/// A database path that cannot be one is bad input, as the terminal session's `--db`: a folder,
/// or a file in a folder that does not exist.
fn check_db_path(path: &std::path::Path) -> PyResult<()> {
    if path.is_dir() {
        return Err(bad(format!(
            "db_path {}: is a folder; give the path of a session database file",
            path.display()
        )));
    }
    let parent = path.parent().filter(|p| !p.as_os_str().is_empty());
    if let Some(dir) = parent.filter(|d| !d.is_dir()) {
        return Err(bad(format!(
            "db_path {}: the folder {} does not exist",
            path.display(),
            dir.display()
        )));
    }
    Ok(())
}

/// The settings of a new session: the defaults, with the fields given replacing theirs
/// (an unknown field is bad input, so a typo is not silently ignored).
fn settings_from(given: Option<&Bound<'_, PyAny>>) -> PyResult<Settings> {
    let mut v = Settings::default().to_json();
    if let Some(given) = given.filter(|g| !g.is_none()) {
        let given = from_py(given, "settings")?;
        let Value::Object(fields) = given else {
            return Err(bad("settings: a dict of session settings"));
        };
        let known: Vec<String> = v
            .as_object()
            .map(|o| o.keys().cloned().collect())
            .unwrap_or_default();
        for (k, x) in fields {
            if !known.contains(&k) {
                return Err(bad(format!(
                    "settings: unknown field {k:?}; the fields are: {}",
                    known.join(", ")
                )));
            }
            v[k] = x;
        }
    }
    Settings::from_json(&v).map_err(session)
}

#[pymethods]
impl PySession {
    #[new]
    #[pyo3(signature = (db_path, problem=None, id=None, name="python", settings=None, translator="offline"))]
    fn new(
        db_path: PathBuf,
        problem: Option<&PyProblem>,
        id: Option<i64>,
        name: &str,
        settings: Option<&Bound<'_, PyAny>>,
        translator: &str,
    ) -> PyResult<PySession> {
        translator_named(translator)?;
        if db_path.as_os_str() != ":memory:" {
            check_db_path(&db_path)?;
        }
        let store = if db_path.as_os_str() == ":memory:" {
            Store::in_memory()
        } else {
            Store::open(&db_path)
        }
        .map_err(session)?;
        let s = match (problem, id) {
            (Some(p), None) => store
                .create(&p.problem, settings_from(settings)?, name)
                .map_err(session)?,
            (None, Some(id)) => {
                if settings.is_some_and(|s| !s.is_none()) {
                    return Err(bad(
                        "settings: a stored session keeps its own settings; give them only with problem=",
                    ));
                }
                store.load(SessionId(id)).map_err(session)?
            }
            (Some(_), Some(_)) => {
                return Err(bad(
                    "give problem= to start a new session or id= to open a stored one, not both",
                ))
            }
            (None, None) => {
                return Err(bad(
                    "give problem= to start a new session or id= to open a stored one",
                ))
            }
        };
        let problem = Arc::new(s.problem().clone());
        Ok(PySession {
            inner: Mutex::new(s),
            problem,
            translator: translator.to_string(),
        })
    }

    /// The session's id in its database (open it again with `Session(db_path, id=…)`).
    #[getter]
    fn id(&self) -> PyResult<i64> {
        Ok(self.lock()?.id().0)
    }

    /// The session's problem.
    #[getter]
    fn problem(&self) -> PyProblem {
        PyProblem {
            problem: self.problem.clone(),
        }
    }

    /// How many rounds have run.
    #[getter]
    fn rounds(&self) -> PyResult<usize> {
        Ok(self.lock()?.rounds().len())
    }

    /// The plans shown by the last round (empty before the first).
    #[getter]
    fn shown(&self) -> PyResult<Vec<PySchedule>> {
        let s = self.lock()?;
        match s.rounds().len() {
            0 => Ok(Vec::new()),
            n => self.shown_of(&s, n - 1),
        }
    }

    /// The preferences in force: dicts with `origin` (the sentence), `echo`, `weight`, `hard`.
    #[getter]
    fn preferences<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let s = self.lock()?;
        let list: Vec<Value> = s
            .active()
            .map(|e| {
                json!({"index": e.index, "origin": e.preference.origin, "echo": e.echo,
                       "weight": e.preference.weight, "hard": e.preference.hard})
            })
            .collect();
        to_py(py, &Value::Array(list))
    }

    /// Run the next round with the preferences in force (Algorithm 1, aimed solves, then the
    /// selection) and store it; returns the plans shown. Ctrl-C ends the round early, keeping
    /// what it found. `progress`: a callable given a dict per step (`round`, `event`); an
    /// exception it raises stops the round like Ctrl-C (a round that had found plans is kept,
    /// as `shown` then tells) and is raised.
    #[pyo3(signature = (progress=None))]
    fn run_round(&self, py: Python<'_>, progress: Option<Py<PyAny>>) -> PyResult<Vec<PySchedule>> {
        let mut s = self.lock()?;
        let (backend, note) = backend_for(s.settings().backend).map_err(crate::errors::cp)?;
        // As `solve` and `diverse` do: say so when "auto" falls back to Pumpkin.
        if s.settings().backend == prefsched_cp::BackendChoice::Auto && backend.name() == "pumpkin"
        {
            let msg = note.unwrap_or_else(|| "backend: pumpkin".into());
            let msg = std::ffi::CString::new(msg).unwrap_or_default();
            PyErr::warn(
                py,
                &py.get_type::<pyo3::exceptions::PyUserWarning>(),
                &msg,
                1,
            )?;
        }
        let stop = StopToken::new();
        let index = s.rounds().len();
        let b = backend.as_ref();
        let reporter = Progress::new(py, progress.as_ref(), &stop)?;
        let session_ref: &mut Session = &mut s;
        let mut run = interrupt::run(py, &stop, || {
            let mut on_event = |ev: prefsched_session::RoundEvent| {
                let mut doc = ev.to_json();
                doc["round"] = json!(index);
                reporter.tell(doc);
            };
            session_ref
                .run_round(b, Some(&stop), &mut on_event)
                .map(|_| ())
        })?;
        reporter.settle(py, &mut run)?;
        match (run.value, run.signal) {
            (Err(SessionError::StoppedBeforeAnyPlan), Some(sig)) => return Err(sig),
            // No plan because the hard preferences cannot all hold: say which, as the
            // terminal session does; the session is kept as it was.
            (
                Err(SessionError::Plan(PlanError::NoPlan {
                    status: Status::Infeasible,
                })),
                _,
            ) => {
                let session_ref: &Session = &s;
                let found = py.detach(|| {
                    prefsched_session::hard_conflict(
                        session_ref.problem(),
                        session_ref.settings(),
                        &session_ref.in_force(),
                        b,
                    )
                });
                let why = match found {
                    Ok(Some(msg)) => format!("no plan meets the preferences in force: {msg}"),
                    _ => "no plan meets the preferences in force within the bound".into(),
                };
                return Err(failure(format!(
                    "{why} (the terminal session on this database, `prefsched session --resume \
                     {}`, can remove one or make it soft)",
                    s.id()
                )));
            }
            (r, _) => r.map_err(session)?,
        }
        self.shown_of(&s, index)
    }

    /// Say what you want, in plain words: the sentence is translated, echoed and added to the
    /// preferences in force for the next round (the terminal's "sentence, then y"). `weight`
    /// and `hard` replace what the sentence says when given (None: as the sentence says —
    /// weight 1 and soft unless it says otherwise). Returns what was understood; a sentence
    /// with no preference in it raises `BadInput` and changes nothing in force.
    #[pyo3(signature = (sentence, weight=None, hard=None))]
    fn say(
        &self,
        py: Python<'_>,
        sentence: &str,
        weight: Option<i64>,
        hard: Option<bool>,
    ) -> PyResult<PyPreference> {
        if let Some(w) = weight {
            prefsched_session::check_weight(w).map_err(session)?;
        }
        let translator = translator_named(&self.translator)?;
        let mut s = self.lock()?;
        let name = self.translator.clone();
        let session_ref: &mut Session = &mut s;
        let pending = py
            .detach(|| session_ref.say(sentence, translator.as_ref(), &name))
            .map_err(session)?;
        let notes = s.notes(&pending);
        let added = s
            .confirm(pending.utterance, weight, hard)
            .map_err(session)?;
        // What is now in force, as the session stored it (weight and hard applied).
        let entries: Vec<_> = s
            .preferences()
            .iter()
            .filter(|e| added.contains(&e.index))
            .collect();
        Ok(PyPreference {
            sentence: sentence.to_string(),
            items: entries.iter().map(|e| e.preference.clone()).collect(),
            echoes: entries.iter().map(|e| e.echo.clone()).collect(),
            notes,
        })
    }

    /// Remove preference `index` (its `index` in `preferences`) from those in force for the
    /// next round (the terminal's `remove N`, which counts from 1; it stays in the record).
    fn remove(&self, index: usize) -> PyResult<()> {
        self.lock()?.remove_preference(index).map_err(session)
    }

    /// Remove the preference added last that is still in force (the terminal's `undo`);
    /// returns its index, or None when none is in force.
    fn undo(&self) -> PyResult<Option<usize>> {
        self.lock()?.undo().map_err(session)
    }

    /// Give preference `index` a new weight and/or make it hard or soft (the terminal's
    /// `edit N W [hard|soft]`); None keeps what it has.
    #[pyo3(signature = (index, weight=None, hard=None))]
    fn edit(&self, index: usize, weight: Option<i64>, hard: Option<bool>) -> PyResult<()> {
        self.lock()?
            .edit_preference(index, weight, hard)
            .map_err(session)
    }

    /// What each preference in force costs shown plan `i` of the last round (the terminal's
    /// `why N`, which counts from 1): per preference, the best plan found without it, in
    /// words ("without “…”: “…” 100 % instead of 62 %, makespan 231 instead of 260").
    /// Re-solves, time-boxed by the session's seed limit; Ctrl-C stops them.
    fn why(&self, py: Python<'_>, i: i64) -> PyResult<Vec<String>> {
        let s = self.lock()?;
        let Some(r) = s.rounds().len().checked_sub(1) else {
            return Err(bad("why: no round has run yet"));
        };
        let round = &s.rounds()[r];
        let n = round.shown.len() as i64;
        let at = if i < 0 { i + n } else { i };
        let Some(shown) = usize::try_from(at).ok().and_then(|k| round.shown.get(k)) else {
            return Err(bad(format!(
                "why: no shown plan {i} (round {r} shows {n}, numbered from 0)"
            )));
        };
        let (backend, _) = backend_for(s.settings().backend).map_err(crate::errors::cp)?;
        let stop = StopToken::new();
        let problem = s.problem();
        let b = backend.as_ref();
        let run = interrupt::run(py, &stop, || {
            prefsched_session::why(problem, round, shown.plan, b, Some(&stop))
        })?;
        if let Some(sig) = run.signal {
            return Err(sig);
        }
        Ok(run.value.map_err(session)?.lines)
    }

    /// Pick plan `i` of the last round's shown plans (0-based, as the list `run_round`
    /// returned, negative from the end; the terminal's `pick N` counts from 1) as the final
    /// schedule; returns it.
    fn pick(&self, i: i64) -> PyResult<PySchedule> {
        let mut s = self.lock()?;
        let Some(r) = s.rounds().len().checked_sub(1) else {
            return Err(bad("pick: no round has run yet"));
        };
        let shown = &s.rounds()[r].shown;
        // Negative counts from the end, as a list's index.
        let n = shown.len() as i64;
        let at = if i < 0 { i + n } else { i };
        let found = usize::try_from(at)
            .ok()
            .and_then(|k| shown.get(k).map(|sh| (k, sh.plan)));
        let Some((i, plan)) = found else {
            return Err(bad(format!(
                "pick: no shown plan {i} (round {r} shows {}, numbered from 0)",
                shown.len()
            )));
        };
        s.pick(r, plan).map_err(session)?;
        let mut picked = self.shown_of(&s, r)?;
        Ok(picked.swap_remove(i))
    }

    /// The rules in force that the picked schedule breaks (said or made hard after it was
    /// picked), each as its echo with what it is on the schedule ("… — tasks with assembly =
    /// red: 3 of 11 end after 150, the last at 180"); empty when it keeps them all or nothing
    /// is picked. The terminal says these at once.
    fn pick_breaks(&self) -> PyResult<Vec<String>> {
        Ok(self.lock()?.pick_breaks())
    }

    /// Why the last round does not show the plan it carried from the round before (the pick,
    /// or that round's best balance), in words, or None when it shows it or none was carried.
    fn carried_left_out(&self) -> PyResult<Option<String>> {
        let s = self.lock()?;
        Ok(s.rounds().last().and_then(|r| {
            let names = r.names();
            r.carried_left_out(s.problem(), &|k| {
                names
                    .get(k)
                    .map_or_else(|| format!("P{}", k + 1), |n| format!("P{} “{n}”", k + 1))
            })
        }))
    }

    /// The whole session as a dict (the terminal's `export FILE` document): instance,
    /// settings, utterances, preferences, rounds, the chosen schedule and the history.
    fn export<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let s = self.lock()?;
        to_py(py, &s.export_json())
    }

    fn __repr__(&self) -> PyResult<String> {
        let s = self.lock()?;
        Ok(format!(
            "<prefsched.Session {} of {}: {} rounds, {} preferences>",
            s.id(),
            self.problem.name,
            s.rounds().len(),
            s.active().count()
        ))
    }
}
