//! A session: one person's elicitation loop, and every change to it (each one transaction of
//! the store, applied here only after it committed).

use std::collections::BTreeSet;

use prefsched_cp::{Backend, StopToken};
use prefsched_model::{Problem, Schedule};
use prefsched_prefs::{echo, meaning_of, Preference, Preferences, Translator, MAX_WEIGHT};
use serde_json::{json, Value};

use crate::records::{Event, Pending, PreferenceEntry, Stated, Utterance, Verdict};
use crate::store::{Choice, PreferenceRow, RoundRow, Tx, UtteranceRow};
use crate::{
    compute_round, Carry, InForce, Round, RoundEvent, SessionError, SessionId, Settings, Store,
};

/// Longest sentence accepted, in characters.
const MAX_SENTENCE: usize = 2000;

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

/// Asking for `hard` where the kind cannot hold as a rule ("as early as possible" has no
/// line to hold) is refused, not stored and silently weighed: only an order, a window to
/// avoid, a deadline or a release time can be hard.
fn check_hard(p: &Preference, hard: Option<bool>) -> Result<(), SessionError> {
    if hard == Some(true) && !p.template.can_be_hard() {
        return Err(SessionError::BadInput(
            prefsched_prefs::CANNOT_BE_HARD.into(),
        ));
    }
    Ok(())
}

/// Why an answer to a sentence that is no longer waiting for one is refused, in words.
fn not_pending(u: &Utterance) -> SessionError {
    let what = match u.verdict {
        Verdict::Accepted => "was added already",
        Verdict::Rejected => "was turned down already",
        Verdict::NotUnderstood => "was not understood, so there is nothing to add",
        Verdict::Pending => "is waiting for an answer",
    };
    SessionError::BadInput(format!(
        "sentence {} (“{}”) {what}; say it again to add it",
        u.index + 1,
        u.text
    ))
}

/// Whether a weight is one a preference may have (a whole number from 1 to 1,000,000): what
/// [`Session::confirm`] and every front end check.
pub fn check_weight(weight: i64) -> Result<(), SessionError> {
    if prefsched_prefs::weight_ok(weight) {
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

    /// The hard preferences in force now that the picked plan breaks (said or made hard after
    /// it was picked), each as its echo with what it is on the plan's chart ("tasks with
    /// assembly = orange (5 tasks): every task ends by 150, hard — tasks with assembly =
    /// orange: 3 of 5 end after 150, the last at 248"); empty when it keeps them all.
    pub fn pick_breaks(&self) -> Vec<String> {
        let Some(c) = self.chosen else {
            return Vec::new();
        };
        let Some((round, starts)) = self
            .rounds
            .get(c.round)
            .and_then(|r| Some((r, r.plans.get(c.plan)?)))
        else {
            return Vec::new();
        };
        let active: Vec<&PreferenceEntry> = self.active().collect();
        let prefs: Vec<Preference> = active.iter().map(|p| p.preference.clone()).collect();
        let Ok(compiled) = Preferences::compile(&self.problem, &prefs, round.bound) else {
            return Vec::new();
        };
        compiled
            .broken(starts)
            .into_iter()
            .map(|k| {
                let p = active[k];
                match prefsched_prefs::report::on_the_chart(&self.problem, &p.preference, starts) {
                    Some(w) => format!("{} — {w}", p.echo),
                    None => p.echo.clone(),
                }
            })
            .collect()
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
        f: impl FnOnce(&Tx) -> Result<T, SessionError>,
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
        crate::load::events(self.store.read_events(self.id)?, |d| {
            Ok(serde_json::from_str(d).unwrap_or(Value::Null))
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
        // Only to count the tasks involved and the penalty's size for the record (no penalty
        // value is kept): the last round's bound, or before any round the sum of durations.
        // The penalties a plan is shown with are compiled by each round with its own bound.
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
            ignored: Vec::new(),
            note: None,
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
            return Err(SessionError::BadInput("the sentence is empty".into()));
        }
        if text.chars().count() > MAX_SENTENCE {
            return Err(SessionError::BadInput(format!(
                "a sentence may have at most {MAX_SENTENCE} characters"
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
                    .iter()
                    .enumerate()
                    .map(|(k, p)| {
                        let mut stated = self.stated(p.clone(), text)?;
                        stated.ignored.clone_from(&t.ignored);
                        stated.note = t.notes.get(k).cloned().flatten();
                        Ok(stated)
                    })
                    .collect::<Result<Vec<_>, _>>()
            });
        let (verdict, items, error) = match outcome {
            Ok(items) => (Verdict::Pending, items, None),
            Err(e) => (Verdict::NotUnderstood, Vec::new(), Some(e)),
        };
        let before_round = self.rounds.len();
        let translation = json!(items.iter().map(Stated::to_json).collect::<Vec<_>>());
        let error_text = error.as_ref().map(ToString::to_string);
        let row = UtteranceRow {
            idx: 0,
            said_at: crate::now(),
            before_round,
            text: text.to_string(),
            translator: translator_name.to_string(),
            verdict: verdict.as_str().to_string(),
            translation: translation.to_string(),
            error: error_text.clone(),
            answered_at: None,
        };
        let index = self.commit(
            |tx| {
                let idx = tx.insert_utterance(&row)?;
                tx.event(
                    "said",
                    &json!({"utterance": idx, "text": text, "verdict": verdict.as_str(),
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
    fn answer(tx: &Tx, index: usize, verdict: Verdict) -> Result<(), SessionError> {
        if !tx.answer_utterance(index, verdict.as_str())? {
            return Err(SessionError::Conflict {
                id: tx.id(),
                what: format!("utterance {index} is not waiting for an answer"),
            });
        }
        Ok(())
    }

    fn insert_preference(
        tx: &Tx,
        before: usize,
        utterance: Option<usize>,
        stated: &Stated,
    ) -> Result<PreferenceEntry, SessionError> {
        let idx = tx.insert_preference(&PreferenceRow {
            idx: 0,
            utterance,
            meaning: stated.meaning.to_string(),
            origin: stated.preference.origin.clone(),
            echo: stated.echo.clone(),
            tasks: stated.tasks,
            active: true,
            added_before_round: before,
            removed_before_round: None,
        })?;
        tx.event(
            "added",
            &json!({"preference": idx, "utterance": utterance, "meaning": stated.meaning,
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
            return Err(not_pending(u));
        }
        if let Some(w) = weight {
            check_weight(w)?;
        }
        let items: Vec<Stated> = u
            .items
            .iter()
            .map(|it| {
                let mut p = it.preference.clone();
                check_hard(&p, hard)?;
                p.weight = weight.unwrap_or(p.weight);
                p.hard = hard.unwrap_or(p.hard);
                let mut stated = self.stated(p, &it.preference.origin)?;
                stated.ignored.clone_from(&it.ignored);
                stated.note.clone_from(&it.note);
                Ok(stated)
            })
            .collect::<Result<_, SessionError>>()?;
        let before = self.rounds.len();
        let entries = self.commit(
            |tx| {
                Session::answer(tx, utterance, Verdict::Accepted)?;
                let out = items
                    .iter()
                    .map(|it| Session::insert_preference(tx, before, Some(utterance), it))
                    .collect::<Result<Vec<_>, _>>()?;
                tx.event(
                    "confirmed",
                    &json!({"utterance": utterance, "weight": weight, "hard": hard}),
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
            return Err(not_pending(u));
        }
        self.commit(
            |tx| {
                Session::answer(tx, utterance, Verdict::Rejected)?;
                tx.event("rejected", &json!({"utterance": utterance}))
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
        let before = self.rounds.len();
        let entry = self.commit(
            |tx| Session::insert_preference(tx, before, None, &stated),
            |s, e| s.preferences.push(e.clone()),
        )?;
        Ok(entry.index)
    }

    fn entry(&self, index: usize) -> Result<&PreferenceEntry, SessionError> {
        // (Indices here count from 0; the terminal session and the web show them from 1.)
        self.preferences
            .get(index)
            .filter(|p| p.active)
            .ok_or_else(|| SessionError::BadInput(format!("no preference {index} in force")))
    }

    /// Remove preference `index` (it stays in the record, no longer in force).
    pub fn remove_preference(&mut self, index: usize) -> Result<(), SessionError> {
        self.entry(index)?;
        let before = self.rounds.len();
        self.commit(
            |tx| {
                if !tx.remove_preference(index, before)? {
                    return Err(SessionError::Conflict {
                        id: tx.id(),
                        what: format!("preference {index} was already removed"),
                    });
                }
                tx.event("removed", &json!({"preference": index}))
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
        check_hard(&p, hard)?;
        if let Some(w) = weight {
            check_weight(w)?;
            p.weight = w;
        }
        if let Some(h) = hard {
            p.hard = h;
        }
        let origin = p.origin.clone();
        let stated = self.stated(p, &origin)?;
        self.commit(
            |tx| {
                if !tx.edit_preference(index, &stated.meaning.to_string(), &stated.echo)? {
                    return Err(SessionError::Conflict {
                        id: tx.id(),
                        what: format!("preference {index} was removed"),
                    });
                }
                tx.event(
                    "edited",
                    &json!({"preference": index, "weight": weight, "hard": hard,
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
        let doc = settings.to_json();
        self.commit(
            |tx| {
                tx.set_settings(&doc.to_string())?;
                tx.event("settings", &doc)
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
            &self.carry(),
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

    /// What the next round takes over: every earlier round's probes; with
    /// [`Settings::carry`], the last round's pick (the person's, else its representative) and
    /// its shown plans.
    pub fn carry(&self) -> Carry {
        let probed = self
            .rounds
            .iter()
            .flat_map(|r| r.probed(&self.problem))
            .collect();
        let Some(last) = self.rounds.last().filter(|_| self.settings.carry) else {
            return Carry {
                probed,
                ..Carry::default()
            };
        };
        let (pick, picked) = match self.chosen {
            Some(c) if c.round == last.index => (Some(c.plan), true),
            _ => (last.representative().map(|k| last.shown[k].plan), false),
        };
        Carry {
            pick: pick.and_then(|p| last.plans.get(p).cloned()),
            picked,
            shown: last
                .shown
                .iter()
                .filter(|s| Some(s.plan) != pick)
                .filter_map(|s| last.plans.get(s.plan).cloned())
                .collect(),
            probed,
            aimed: last
                .aimed
                .iter()
                .filter_map(|a| last.plans.get(a.plan).cloned())
                .collect(),
        }
    }

    /// Store a computed round as the next one.
    fn store_round(&mut self, round: Round) -> Result<(), SessionError> {
        let index = round.index;
        let row = RoundRow {
            idx: index,
            meta: round.meta_json().to_string(),
            plans: round.plans_json().to_string(),
        };
        let summary = json!({
            "round": index, "plans": round.plans.len(), "shown": round.shown.len(),
            "backend": round.backend, "stopped": round.stopped,
            "preferences": round.preferences.iter().map(|p| p.entry).collect::<Vec<_>>(),
        });
        self.commit(
            |tx| {
                if tx.round_count()? != index {
                    return Err(SessionError::Conflict {
                        id: tx.id(),
                        what: format!("round {index} was stored by someone else meanwhile"),
                    });
                }
                tx.insert_round(&row)?;
                tx.event("round", &summary)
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
        let choice = Choice {
            round,
            plan,
            at: crate::now(),
        };
        self.commit(
            |tx| {
                if !tx.round_exists(round)? {
                    return Err(SessionError::Conflict {
                        id: tx.id(),
                        what: format!("round {round} is not stored"),
                    });
                }
                tx.set_chosen(choice)?;
                tx.event(
                    "picked",
                    &json!({"round": round, "plan": plan, "makespan": makespan}),
                )
            },
            |s, _| s.chosen = Some(choice),
        )
    }
}
