//! Sessions from and into the store: [`Store::create`] and [`Store::load`] turn a problem into
//! a session row and a session's rows back into a [`Session`], checking everything read
//! (damaged rows are [`SessionError::Corrupt`], never a panic).

use prefsched_model::{parse_problem, problem_to_json, Problem};
use serde_json::Value;

use crate::records::{Event, PreferenceEntry, Utterance};
use crate::store::{EventRow, StoredRows};
use crate::{Round, Session, SessionError, SessionId, Settings, Store};

fn corrupt(id: SessionId, what: impl std::fmt::Display) -> SessionError {
    SessionError::Corrupt(format!("session {id}: stored data is damaged: {what}"))
}

fn json_col(id: SessionId, what: &str, text: &str) -> Result<Value, SessionError> {
    serde_json::from_str(text).map_err(|e| corrupt(id, format!("{what}: {e}")))
}

/// Events from their rows; `detail` decodes each event's detail.
pub(crate) fn events(
    rows: Vec<EventRow>,
    detail: impl Fn(&str) -> Result<Value, SessionError>,
) -> Result<Vec<Event>, SessionError> {
    rows.into_iter()
        .map(|r| {
            Ok(Event {
                at: r.at,
                kind: r.kind,
                detail: detail(&r.detail)?,
            })
        })
        .collect()
}

impl Store {
    /// Start a session on `problem` (its settings validated against it).
    pub fn create(
        &self,
        problem: &Problem,
        settings: Settings,
        name: &str,
    ) -> Result<Session, SessionError> {
        let settings = settings.validate(problem)?;
        let instance = problem_to_json(problem);
        // What is stored must read back as the same problem, task order included.
        let back = parse_problem(&instance.to_string(), "instance")?;
        let ids: Vec<&str> = problem.tasks.iter().map(|t| t.id.as_str()).collect();
        if back
            .tasks
            .iter()
            .map(|t| t.id.as_str())
            .ne(ids.iter().copied())
        {
            return Err(SessionError::BadInput(
                "the instance does not read back with the same task order".into(),
            ));
        }
        let name = if name.trim().is_empty() {
            problem.name.as_str()
        } else {
            name.trim()
        };
        let id = self.insert_session(
            name,
            &instance.to_string(),
            &serde_json::json!(ids).to_string(),
            &settings.to_json().to_string(),
            &serde_json::json!({"name": name, "tasks": ids.len()}),
        )?;
        self.load(id)
    }

    /// Start a session on an instance given as JSON text (`label` names it in errors); a
    /// broken instance is [`SessionError::BadInstance`] with every problem found.
    pub fn create_from_json(
        &self,
        text: &str,
        label: &str,
        settings: Settings,
        name: &str,
    ) -> Result<Session, SessionError> {
        let problem = parse_problem(text, label)?;
        self.create(&problem, settings, name)
    }

    /// Load a session with everything in it (one read transaction: a consistent snapshot).
    pub fn load(&self, id: SessionId) -> Result<Session, SessionError> {
        let StoredRows {
            session: row,
            utterances,
            preferences,
            rounds,
            events: event_rows,
        } = self.read(id)?;
        let problem = parse_problem(&row.instance, &format!("session {id} instance"))
            .map_err(|e| corrupt(id, e))?;
        let ids = json_col(id, "task ids", &row.task_ids)?;
        let same = ids.as_array().is_some_and(|a| {
            a.len() == problem.tasks.len()
                && a.iter()
                    .zip(&problem.tasks)
                    .all(|(x, t)| x.as_str() == Some(t.id.as_str()))
        });
        if !same {
            return Err(corrupt(id, "the task order does not match the instance"));
        }
        let settings = Settings::from_json(&json_col(id, "settings", &row.settings)?)
            .map_err(|e| corrupt(id, e))?;
        let utterances = utterances
            .into_iter()
            .map(|u| {
                let idx = u.idx;
                Utterance::from_row(&problem, u)
                    .map_err(|e| corrupt(id, format!("utterance {idx}: {e}")))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let preferences = preferences
            .into_iter()
            .map(|r| {
                let meaning = json_col(id, "meaning", &r.meaning)?;
                let preference =
                    prefsched_prefs::preference_from_meaning(&problem, &meaning, &r.origin)
                        .map_err(|e| corrupt(id, format!("preference {}: {e}", r.idx)))?;
                Ok(PreferenceEntry {
                    index: r.idx,
                    utterance: r.utterance,
                    preference,
                    echo: r.echo,
                    tasks: r.tasks,
                    active: r.active,
                    added_before_round: r.added_before_round,
                    removed_before_round: r.removed_before_round,
                })
            })
            .collect::<Result<Vec<_>, SessionError>>()?;
        let mut loaded: Vec<Round> = Vec::new();
        for r in rounds {
            let meta = json_col(id, "round", &r.meta)?;
            let plans = json_col(id, "plans", &r.plans)?;
            let round = Round::from_stored(&problem, &meta, &plans)
                .map_err(|e| corrupt(id, format!("round {}: {e}", r.idx)))?;
            if round.index != loaded.len() || r.idx != loaded.len() {
                return Err(corrupt(id, format!("round {} is out of order", r.idx)));
            }
            loaded.push(round);
        }
        if let Some(c) = &row.chosen {
            let ok = loaded.get(c.round).is_some_and(|r| c.plan < r.plans.len());
            if !ok {
                return Err(corrupt(id, "the chosen plan does not exist"));
            }
        }
        let history = events(event_rows, |d| json_col(id, "event", d))?;
        Ok(Session {
            store: self.clone(),
            id,
            version: row.version,
            name: row.name,
            created_at: row.created_at,
            updated_at: row.updated_at,
            problem,
            instance: row.instance,
            settings,
            utterances,
            preferences,
            rounds: loaded,
            chosen: row.chosen,
            history,
        })
    }
}
