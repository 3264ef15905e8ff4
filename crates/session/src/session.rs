//! A session: what was said, what it became, the rounds, and the pick.

use std::collections::BTreeSet;

use prefsched_cp::{Backend, StopToken};
use prefsched_model::{Problem, Schedule};
use prefsched_prefs::{echo, meaning_of, preference_from_meaning, Preference, Translator};
use rusqlite::{params, OptionalExtension, Transaction};
use serde_json::{json, Value};

use crate::store::{event, read_events};
use crate::{compute_round, InForce, Round, RoundEvent, SessionError, SessionId, Settings, Store};

/// Longest sentence accepted, in characters.
const MAX_SENTENCE: usize = 2000;
/// Largest weight accepted.
const MAX_WEIGHT: i64 = 1_000_000;

/// What became of an utterance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Translated, waiting for the person's yes or no.
    Pending,
    /// Confirmed: its preferences joined the session.
    Accepted,
    /// The person said no.
    Rejected,
    /// The translator could not read it (see [`Utterance::error`]).
    NotUnderstood,
}

impl Verdict {
    /// The stored name.
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Pending => "pending",
            Verdict::Accepted => "accepted",
            Verdict::Rejected => "rejected",
            Verdict::NotUnderstood => "not_understood",
        }
    }

    fn parse(s: &str) -> Option<Verdict> {
        Some(match s {
            "pending" => Verdict::Pending,
            "accepted" => Verdict::Accepted,
            "rejected" => Verdict::Rejected,
            "not_understood" => Verdict::NotUnderstood,
            _ => return None,
        })
    }
}

/// One preference a sentence stated, as understood.
#[derive(Clone, Debug, PartialEq)]
pub struct Stated {
    /// The preference (origin: the sentence).
    pub preference: Preference,
    /// It in the `meaning` format (weight and hard included).
    pub meaning: Value,
    /// Its echo in plain words.
    pub echo: String,
    /// How many tasks its penalty (and hard constraints) involve.
    pub tasks: usize,
    /// Nodes of its compiled penalty expression.
    pub size: usize,
    /// Hard constraints it adds (scripts).
    pub hard_constraints: usize,
}

impl Stated {
    fn to_json(&self) -> Value {
        json!({
            "meaning": self.meaning, "echo": self.echo, "tasks": self.tasks, "size": self.size,
            "hard_constraints": self.hard_constraints,
        })
    }

    /// "I understood: …, affects N tasks".
    pub fn summary(&self) -> String {
        format!(
            "I understood: {}, affects {} task{}",
            self.echo,
            self.tasks,
            if self.tasks == 1 { "" } else { "s" }
        )
    }
}

/// One thing the person said.
#[derive(Clone, Debug, PartialEq)]
pub struct Utterance {
    /// Its number in the session (0, 1, …).
    pub index: usize,
    /// The sentence.
    pub text: String,
    /// Who translated it (e.g. `offline`, `llm:gpt-4o`).
    pub translator: String,
    /// Rounds run before it was said.
    pub before_round: usize,
    /// What became of it.
    pub verdict: Verdict,
    /// The translation: the preferences it stated, as first understood (before any edit of
    /// weight or hardness on confirming).
    pub items: Vec<Stated>,
    /// Why it was not understood.
    pub error: Option<String>,
    /// When it was said (Unix seconds).
    pub said_at: i64,
    /// When it was confirmed or rejected.
    pub answered_at: Option<i64>,
}

impl Utterance {
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn from_stored(
        problem: &Problem,
        index: usize,
        said_at: i64,
        before_round: usize,
        text: String,
        translator: String,
        verdict: &str,
        translation: &Value,
        error: Option<String>,
        answered_at: Option<i64>,
    ) -> Result<Utterance, String> {
        let verdict = Verdict::parse(verdict).ok_or_else(|| format!("verdict {verdict:?}"))?;
        let items = translation
            .as_array()
            .ok_or("translation is not an array")?
            .iter()
            .map(|it| -> Result<Stated, String> {
                let meaning = it.get("meaning").ok_or("missing meaning")?.clone();
                let preference =
                    preference_from_meaning(problem, &meaning, &text).map_err(|e| e.to_string())?;
                let n = |k: &str| it.get(k).and_then(Value::as_u64).unwrap_or(0) as usize;
                Ok(Stated {
                    preference,
                    echo: it
                        .get("echo")
                        .and_then(Value::as_str)
                        .unwrap_or("")
                        .to_string(),
                    tasks: n("tasks"),
                    size: n("size"),
                    hard_constraints: n("hard_constraints"),
                    meaning,
                })
            })
            .collect::<Result<_, _>>()?;
        Ok(Utterance {
            index,
            text,
            translator,
            before_round,
            verdict,
            items,
            error,
            said_at,
            answered_at,
        })
    }
}

/// A translated sentence waiting for the person's answer ([`Session::confirm`] or
/// [`Session::reject`]); nothing is applied yet.
#[derive(Clone, Debug, PartialEq)]
pub struct Pending {
    /// The utterance's index.
    pub utterance: usize,
    /// The sentence.
    pub text: String,
    /// What it states.
    pub items: Vec<Stated>,
}

impl Pending {
    /// One "I understood: …, affects N tasks" line per preference.
    pub fn summary(&self) -> String {
        self.items
            .iter()
            .map(Stated::summary)
            .collect::<Vec<_>>()
            .join("\n")
    }
}

/// A preference of the session (confirmed from an utterance, or added directly).
#[derive(Clone, Debug, PartialEq)]
pub struct PreferenceEntry {
    /// Its number in the session (0, 1, …); stable, also after removals.
    pub index: usize,
    /// The utterance it came from.
    pub utterance: Option<usize>,
    /// The preference as in force now (weight and hardness as last edited).
    pub preference: Preference,
    /// Its echo.
    pub echo: String,
    /// Tasks it involves.
    pub tasks: usize,
    /// In force (false: removed).
    pub active: bool,
    /// Rounds run before it was added.
    pub added_before_round: usize,
    /// Rounds run before it was removed.
    pub removed_before_round: Option<usize>,
}

/// The schedule the person picked: plan `plan` of round `round`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Choice {
    /// The round.
    pub round: usize,
    /// Index into the round's plans.
    pub plan: usize,
    /// When (Unix seconds).
    pub at: i64,
}

/// An entry of a session's history (every change, in order).
#[derive(Clone, Debug, PartialEq)]
pub struct Event {
    /// When (Unix seconds).
    pub at: i64,
    /// What: `created`, `said`, `confirmed`, `rejected`, `added`, `removed`, `edited`,
    /// `settings`, `round`, `picked`.
    pub kind: String,
    /// The details.
    pub detail: Value,
}

/// A session in a listing.
#[derive(Clone, Debug, PartialEq)]
pub struct SessionInfo {
    /// Its id.
    pub id: SessionId,
    /// Its name.
    pub name: String,
    /// Created (Unix seconds).
    pub created_at: i64,
    /// Last changed.
    pub updated_at: i64,
    /// Rounds run.
    pub rounds: usize,
    /// Preferences in force.
    pub active_preferences: usize,
    /// The pick, if made.
    pub chosen: Option<Choice>,
}

/// One person's elicitation loop, loaded from a [`Store`]. Every change is written in one
/// transaction and applied to this object only after it committed. When someone else changed
/// the same session in the meantime, the change still goes through if it does not conflict
/// (and this object is then reloaded); a conflicting one is [`SessionError::Conflict`].
#[derive(Clone, Debug)]
pub struct Session {
    pub(crate) store: Store,
    pub(crate) id: SessionId,
    pub(crate) version: i64,
    pub(crate) name: String,
    pub(crate) created_at: i64,
    pub(crate) updated_at: i64,
    pub(crate) problem: Problem,
    pub(crate) instance: String,
    pub(crate) settings: Settings,
    pub(crate) utterances: Vec<Utterance>,
    pub(crate) preferences: Vec<PreferenceEntry>,
    pub(crate) rounds: Vec<Round>,
    pub(crate) chosen: Option<Choice>,
    pub(crate) history: Vec<Event>,
}

fn next_idx(tx: &Transaction, table: &str, id: SessionId) -> Result<usize, SessionError> {
    let n: i64 = tx.query_row(
        &format!("SELECT COALESCE(MAX(idx) + 1, 0) FROM {table} WHERE session_id = ?1"),
        [id.0],
        |r| r.get(0),
    )?;
    Ok(n as usize)
}

fn check_weight(weight: i64) -> Result<(), SessionError> {
    if (1..=MAX_WEIGHT).contains(&weight) {
        Ok(())
    } else {
        Err(SessionError::BadInput(format!(
            "a weight must be a whole number from 1 to {MAX_WEIGHT}, got {weight}"
        )))
    }
}

impl Session {
    /// Its id.
    pub fn id(&self) -> SessionId {
        self.id
    }
    /// Its name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The problem.
    pub fn problem(&self) -> &Problem {
        &self.problem
    }
    /// The instance JSON as stored.
    pub fn instance_json(&self) -> &str {
        &self.instance
    }
    /// The settings of the next round.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }
    /// Everything said, in order.
    pub fn utterances(&self) -> &[Utterance] {
        &self.utterances
    }
    /// Every preference ever added, removed ones included, in order.
    pub fn preferences(&self) -> &[PreferenceEntry] {
        &self.preferences
    }
    /// The preferences in force.
    pub fn active(&self) -> impl Iterator<Item = &PreferenceEntry> {
        self.preferences.iter().filter(|p| p.active)
    }
    /// The preferences in force, as the next round gets them.
    pub fn in_force(&self) -> Vec<InForce> {
        self.active()
            .map(|p| InForce {
                entry: p.index,
                preference: p.preference.clone(),
                echo: p.echo.clone(),
            })
            .collect()
    }
    /// The rounds run.
    pub fn rounds(&self) -> &[Round] {
        &self.rounds
    }
    /// The pick, if made.
    pub fn chosen(&self) -> Option<Choice> {
        self.chosen
    }
    /// The picked schedule.
    pub fn chosen_schedule(&self) -> Option<Schedule> {
        let c = self.chosen?;
        self.rounds.get(c.round)?.schedule(&self.problem, c.plan)
    }
    /// The history of changes.
    pub fn history(&self) -> &[Event] {
        &self.history
    }
    /// Created (Unix seconds).
    pub fn created_at(&self) -> i64 {
        self.created_at
    }
    /// Last changed (Unix seconds).
    pub fn updated_at(&self) -> i64 {
        self.updated_at
    }
    /// The store it lives in.
    pub fn store(&self) -> &Store {
        &self.store
    }
    /// The latest utterance still waiting for an answer.
    pub fn pending(&self) -> Option<Pending> {
        self.utterances
            .iter()
            .rev()
            .find(|u| u.verdict == Verdict::Pending)
            .map(|u| Pending {
                utterance: u.index,
                text: u.text.clone(),
                items: u.items.clone(),
            })
    }

    /// Read the session again from the store.
    pub fn reload(&mut self) -> Result<(), SessionError> {
        *self = self.store.load(self.id)?;
        Ok(())
    }

    /// Write with `f` in one transaction; then apply the change here with `apply` if nobody
    /// else wrote meanwhile, else reload.
    fn commit<T>(
        &mut self,
        f: impl FnOnce(&Transaction) -> Result<T, SessionError>,
        apply: impl FnOnce(&mut Session, &T),
    ) -> Result<T, SessionError> {
        let store = self.store.clone();
        let (out, version) = store.write(self.id, f)?;
        if version == self.version + 1 {
            apply(self, &out);
            self.version = version;
            self.updated_at = crate::now();
            // The event rows are read back on load; keep the in-memory history short of them
            // only until then: reload the history cheaply here.
            self.history = self.load_history()?;
        } else {
            self.reload()?;
        }
        Ok(out)
    }

    fn load_history(&self) -> Result<Vec<Event>, SessionError> {
        // Lenient, unlike a load (a damaged detail reads as null): this runs after a commit.
        self.store.with(|conn| {
            read_events(conn, self.id, |d| {
                Ok(serde_json::from_str(d).unwrap_or(Value::Null))
            })
        })
    }

    /// What a preference is, for the record: meaning, echo, tasks involved, penalty size.
    fn stated(&self, mut p: Preference, origin: &str) -> Result<Stated, SessionError> {
        p.origin = origin.to_string();
        let meaning = meaning_of(&p).ok_or_else(|| {
            SessionError::BadInput(format!(
                "{:?} names two values of one feature: no task can have both",
                p.template
            ))
        })?;
        let echo = echo(&self.problem, &p)?;
        let horizon = self
            .rounds
            .last()
            .map_or_else(|| self.problem.horizon(), |r| r.bound);
        let (penalty, hard) = p.template.compile(&self.problem, horizon)?;
        let mut tasks = BTreeSet::new();
        penalty.tasks(&mut tasks);
        for h in &hard {
            h.expr.tasks(&mut tasks);
        }
        let size = penalty.size();
        Ok(Stated {
            preference: p,
            meaning,
            echo,
            tasks: tasks.len(),
            size,
            hard_constraints: hard.len(),
        })
    }

    /// Translate a sentence and record it, applying nothing: the [`Pending`] says what was
    /// understood; [`Session::confirm`] or [`Session::reject`] answers it. `translator_name`
    /// is recorded with it. A sentence that is not understood is recorded as such and is
    /// [`SessionError::NotUnderstood`] (or [`SessionError::Preference`] when it names tasks the
    /// problem does not have).
    pub fn say(
        &mut self,
        text: &str,
        translator: &dyn Translator,
        translator_name: &str,
    ) -> Result<Pending, SessionError> {
        let text = text.trim();
        if text.is_empty() {
            return Err(SessionError::BadInput("say: the sentence is empty".into()));
        }
        if text.chars().count() > MAX_SENTENCE {
            return Err(SessionError::BadInput(format!(
                "say: a sentence may have at most {MAX_SENTENCE} characters"
            )));
        }
        let outcome = translator
            .translate(&self.problem, text)
            .map_err(SessionError::from)
            .and_then(|t| {
                if t.preferences.is_empty() {
                    return Err(SessionError::BadInput(format!("no preference in {text:?}")));
                }
                t.preferences
                    .into_iter()
                    .map(|p| self.stated(p, text))
                    .collect::<Result<Vec<_>, _>>()
            });
        let (verdict, items, error) = match outcome {
            Ok(items) => (Verdict::Pending, items, None),
            Err(e) => (Verdict::NotUnderstood, Vec::new(), Some(e)),
        };
        let before_round = self.rounds.len();
        let translation = json!(items.iter().map(Stated::to_json).collect::<Vec<_>>());
        let error_text = error.as_ref().map(ToString::to_string);
        let id = self.id;
        let index = self.commit(
            |tx| {
                let idx = next_idx(tx, "utterances", id)?;
                tx.execute(
                    "INSERT INTO utterances (session_id, idx, said_at, before_round, text,
                         translator, verdict, translation, error)
                     VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)",
                    params![
                        id.0,
                        idx as i64,
                        crate::now(),
                        before_round as i64,
                        text,
                        translator_name,
                        verdict.as_str(),
                        translation.to_string(),
                        error_text
                    ],
                )?;
                event(
                    tx,
                    id,
                    "said",
                    json!({"utterance": idx, "text": text, "verdict": verdict.as_str(),
                           "error": error_text}),
                )?;
                Ok(idx)
            },
            |s, &idx| {
                s.utterances.push(Utterance {
                    index: idx,
                    text: text.to_string(),
                    translator: translator_name.to_string(),
                    before_round,
                    verdict,
                    items: items.clone(),
                    error: error_text.clone(),
                    said_at: crate::now(),
                    answered_at: None,
                })
            },
        )?;
        match error {
            Some(e) => Err(e),
            None => Ok(Pending {
                utterance: index,
                text: text.to_string(),
                items,
            }),
        }
    }

    fn utterance(&self, index: usize) -> Result<&Utterance, SessionError> {
        self.utterances
            .get(index)
            .ok_or_else(|| SessionError::BadInput(format!("no utterance {index}")))
    }

    /// Mark utterance `index` as answered (`verdict`) in the transaction, if it is still
    /// pending there.
    fn answer(
        tx: &Transaction,
        id: SessionId,
        index: usize,
        verdict: Verdict,
    ) -> Result<(), SessionError> {
        let n = tx.execute(
            "UPDATE utterances SET verdict = ?3, answered_at = ?4
             WHERE session_id = ?1 AND idx = ?2 AND verdict = 'pending'",
            params![id.0, index as i64, verdict.as_str(), crate::now()],
        )?;
        if n == 0 {
            return Err(SessionError::Conflict {
                id,
                what: format!("utterance {index} is not waiting for an answer"),
            });
        }
        Ok(())
    }

    fn insert_preference(
        tx: &Transaction,
        id: SessionId,
        before: usize,
        utterance: Option<usize>,
        stated: &Stated,
    ) -> Result<PreferenceEntry, SessionError> {
        let idx = next_idx(tx, "preferences", id)?;
        tx.execute(
            "INSERT INTO preferences (session_id, idx, utterance, meaning, origin, echo, tasks,
                 active, added_before_round)
             VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, 1, ?8)",
            params![
                id.0,
                idx as i64,
                utterance.map(|u| u as i64),
                stated.meaning.to_string(),
                stated.preference.origin,
                stated.echo,
                stated.tasks as i64,
                before as i64
            ],
        )?;
        event(
            tx,
            id,
            "added",
            json!({"preference": idx, "utterance": utterance, "meaning": stated.meaning,
                   "echo": stated.echo}),
        )?;
        Ok(PreferenceEntry {
            index: idx,
            utterance,
            preference: stated.preference.clone(),
            echo: stated.echo.clone(),
            tasks: stated.tasks,
            active: true,
            added_before_round: before,
            removed_before_round: None,
        })
    }

    /// Accept a pending utterance: its preferences join the session, with `weight` and `hard`
    /// replacing what the sentence said when given (for every preference of the sentence).
    /// Returns the new preferences' indices.
    pub fn confirm(
        &mut self,
        utterance: usize,
        weight: Option<i64>,
        hard: Option<bool>,
    ) -> Result<Vec<usize>, SessionError> {
        let u = self.utterance(utterance)?;
        if u.verdict != Verdict::Pending {
            return Err(SessionError::BadInput(format!(
                "utterance {utterance} is {}, not pending",
                u.verdict.as_str()
            )));
        }
        if let Some(w) = weight {
            check_weight(w)?;
        }
        let items: Vec<Stated> = u
            .items
            .iter()
            .map(|it| {
                let mut p = it.preference.clone();
                p.weight = weight.unwrap_or(p.weight);
                p.hard = hard.unwrap_or(p.hard);
                self.stated(p, &it.preference.origin)
            })
            .collect::<Result<_, _>>()?;
        let id = self.id;
        let before = self.rounds.len();
        let entries = self.commit(
            |tx| {
                Session::answer(tx, id, utterance, Verdict::Accepted)?;
                let out = items
                    .iter()
                    .map(|it| Session::insert_preference(tx, id, before, Some(utterance), it))
                    .collect::<Result<Vec<_>, _>>()?;
                event(
                    tx,
                    id,
                    "confirmed",
                    json!({"utterance": utterance, "weight": weight, "hard": hard}),
                )?;
                Ok(out)
            },
            |s, entries| {
                if let Some(u) = s.utterances.get_mut(utterance) {
                    u.verdict = Verdict::Accepted;
                    u.answered_at = Some(crate::now());
                }
                s.preferences.extend(entries.iter().cloned());
            },
        )?;
        Ok(entries.into_iter().map(|e| e.index).collect())
    }

    /// Reject a pending utterance (recorded; nothing applied).
    pub fn reject(&mut self, utterance: usize) -> Result<(), SessionError> {
        let u = self.utterance(utterance)?;
        if u.verdict != Verdict::Pending {
            return Err(SessionError::BadInput(format!(
                "utterance {utterance} is {}, not pending",
                u.verdict.as_str()
            )));
        }
        let id = self.id;
        self.commit(
            |tx| {
                Session::answer(tx, id, utterance, Verdict::Rejected)?;
                event(tx, id, "rejected", json!({"utterance": utterance}))
            },
            |s, _| {
                if let Some(u) = s.utterances.get_mut(utterance) {
                    u.verdict = Verdict::Rejected;
                    u.answered_at = Some(crate::now());
                }
            },
        )
    }

    /// Add a preference directly (a typed template, a script), not from a sentence; `origin`
    /// names where it came from. Returns its index.
    pub fn add_preference(
        &mut self,
        preference: Preference,
        origin: &str,
    ) -> Result<usize, SessionError> {
        check_weight(preference.weight)?;
        let stated = self.stated(preference, origin)?;
        let (id, before) = (self.id, self.rounds.len());
        let entry = self.commit(
            |tx| Session::insert_preference(tx, id, before, None, &stated),
            |s, e| s.preferences.push(e.clone()),
        )?;
        Ok(entry.index)
    }

    fn entry(&self, index: usize) -> Result<&PreferenceEntry, SessionError> {
        self.preferences
            .get(index)
            .filter(|p| p.active)
            .ok_or_else(|| SessionError::BadInput(format!("no preference {index} in force")))
    }

    /// Remove preference `index` (it stays in the record, no longer in force).
    pub fn remove_preference(&mut self, index: usize) -> Result<(), SessionError> {
        self.entry(index)?;
        let id = self.id;
        let before = self.rounds.len();
        self.commit(
            |tx| {
                let n = tx.execute(
                    "UPDATE preferences SET active = 0, removed_before_round = ?3
                     WHERE session_id = ?1 AND idx = ?2 AND active = 1",
                    params![id.0, index as i64, before as i64],
                )?;
                if n == 0 {
                    return Err(SessionError::Conflict {
                        id,
                        what: format!("preference {index} was already removed"),
                    });
                }
                event(tx, id, "removed", json!({"preference": index}))
            },
            |s, _| {
                if let Some(p) = s.preferences.get_mut(index) {
                    p.active = false;
                    p.removed_before_round = Some(before);
                }
            },
        )
    }

    /// Undo: remove the most recently added preference still in force. Returns its index
    /// (`None`: none in force).
    pub fn undo(&mut self) -> Result<Option<usize>, SessionError> {
        let Some(last) = self.active().last().map(|p| p.index) else {
            return Ok(None);
        };
        self.remove_preference(last)?;
        Ok(Some(last))
    }

    /// Change the weight and/or hardness of preference `index` (in force).
    pub fn edit_preference(
        &mut self,
        index: usize,
        weight: Option<i64>,
        hard: Option<bool>,
    ) -> Result<(), SessionError> {
        let e = self.entry(index)?;
        let mut p = e.preference.clone();
        if let Some(w) = weight {
            check_weight(w)?;
            p.weight = w;
        }
        if let Some(h) = hard {
            p.hard = h;
        }
        let origin = p.origin.clone();
        let stated = self.stated(p, &origin)?;
        let id = self.id;
        self.commit(
            |tx| {
                let n = tx.execute(
                    "UPDATE preferences SET meaning = ?3, echo = ?4
                     WHERE session_id = ?1 AND idx = ?2 AND active = 1",
                    params![id.0, index as i64, stated.meaning.to_string(), stated.echo],
                )?;
                if n == 0 {
                    return Err(SessionError::Conflict {
                        id,
                        what: format!("preference {index} was removed"),
                    });
                }
                event(
                    tx,
                    id,
                    "edited",
                    json!({"preference": index, "weight": weight, "hard": hard,
                           "echo": stated.echo}),
                )
            },
            |s, _| {
                if let Some(e) = s.preferences.get_mut(index) {
                    e.preference = stated.preference.clone();
                    e.echo = stated.echo.clone();
                }
            },
        )
    }

    /// Change the settings of the rounds to come (each round records its own).
    pub fn set_settings(&mut self, settings: Settings) -> Result<(), SessionError> {
        let settings = settings.validate(&self.problem)?;
        let id = self.id;
        let doc = settings.to_json();
        self.commit(
            |tx| {
                tx.execute(
                    "UPDATE sessions SET settings = ?2 WHERE id = ?1",
                    params![id.0, doc.to_string()],
                )?;
                event(tx, id, "settings", doc.clone())
            },
            |s, _| s.settings = settings.clone(),
        )
    }

    /// Run the next round with the preferences in force and store it: Algorithm 1, then the
    /// selection ([`compute_round`]). `progress` hears each step; `stop` ends the round early,
    /// keeping what it found. Nothing is held locked while it solves.
    pub fn run_round(
        &mut self,
        backend: &dyn Backend,
        stop: Option<&StopToken>,
        progress: &mut dyn FnMut(RoundEvent),
    ) -> Result<&Round, SessionError> {
        let index = self.rounds.len();
        let round = compute_round(
            &self.problem,
            &self.settings,
            &self.in_force(),
            index,
            backend,
            stop,
            progress,
        )?;
        self.store_round(round)?;
        self.rounds
            .get(index)
            .ok_or_else(|| SessionError::Conflict {
                id: self.id,
                what: format!("round {index} vanished"),
            })
    }

    /// Store a computed round as the next one.
    fn store_round(&mut self, round: Round) -> Result<(), SessionError> {
        let id = self.id;
        let index = round.index;
        let meta = round.meta_json().to_string();
        let plans = round.plans_json().to_string();
        let summary = json!({
            "round": index, "plans": round.plans.len(), "shown": round.shown.len(),
            "backend": round.backend, "stopped": round.stopped,
            "preferences": round.preferences.iter().map(|p| p.entry).collect::<Vec<_>>(),
        });
        self.commit(
            |tx| {
                let n: i64 = tx.query_row(
                    "SELECT COUNT(*) FROM rounds WHERE session_id = ?1",
                    [id.0],
                    |r| r.get(0),
                )?;
                if n as usize != index {
                    return Err(SessionError::Conflict {
                        id,
                        what: format!("round {index} was stored by someone else meanwhile"),
                    });
                }
                tx.execute(
                    "INSERT INTO rounds (session_id, idx, meta, plans) VALUES (?1, ?2, ?3, ?4)",
                    params![id.0, index as i64, meta, plans],
                )?;
                event(tx, id, "round", summary.clone())
            },
            |s, _| s.rounds.push(round),
        )
    }

    /// Pick plan `plan` of round `round` (any plan of Π_all, usually a shown one) as the
    /// final schedule; a later pick replaces it.
    pub fn pick(&mut self, round: usize, plan: usize) -> Result<(), SessionError> {
        let r = self
            .rounds
            .get(round)
            .ok_or_else(|| SessionError::BadInput(format!("no round {round}")))?;
        if plan >= r.plans.len() {
            return Err(SessionError::BadInput(format!(
                "round {round} has no plan {plan} (it has {})",
                r.plans.len()
            )));
        }
        let makespan = prefsched_plan::makespan(&self.problem, &r.plans[plan]);
        let id = self.id;
        let at = crate::now();
        self.commit(
            |tx| {
                let exists: Option<i64> = tx
                    .query_row(
                        "SELECT 1 FROM rounds WHERE session_id = ?1 AND idx = ?2",
                        params![id.0, round as i64],
                        |r| r.get(0),
                    )
                    .optional()?;
                if exists.is_none() {
                    return Err(SessionError::Conflict {
                        id,
                        what: format!("round {round} is not stored"),
                    });
                }
                tx.execute(
                    "UPDATE sessions SET chosen_round = ?2, chosen_plan = ?3, chosen_at = ?4
                     WHERE id = ?1",
                    params![id.0, round as i64, plan as i64, at],
                )?;
                event(
                    tx,
                    id,
                    "picked",
                    json!({"round": round, "plan": plan, "makespan": makespan}),
                )
            },
            |s, _| s.chosen = Some(Choice { round, plan, at }),
        )
    }
}
