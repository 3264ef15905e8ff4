//! The records of a session: what was said and what became of it, the preferences, the
//! history. Plain data; `session` changes them, `load` reads them from the store's rows.

use prefsched_model::Problem;
use prefsched_prefs::{ignored_note, preference_from_meaning, Preference};
use serde_json::{json, Value};

use crate::store::UtteranceRow;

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

    pub(crate) fn parse(s: &str) -> Option<Verdict> {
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
    /// The words its sentence's translation skipped, when they were most of the sentence
    /// ([`prefsched_prefs::Translation::ignored`]); empty otherwise and for preferences not
    /// read from a sentence.
    pub ignored: Vec<String>,
    /// What the translation said about how it read this preference
    /// ([`prefsched_prefs::Translation::notes`]), e.g. that a must-word was kept as a wish.
    pub note: Option<String>,
}

impl Stated {
    pub(crate) fn to_json(&self) -> Value {
        let mut v = json!({
            "meaning": self.meaning, "echo": self.echo, "tasks": self.tasks, "size": self.size,
            "hard_constraints": self.hard_constraints,
        });
        if !self.ignored.is_empty() {
            v["ignored"] = json!(self.ignored);
        }
        if let Some(n) = &self.note {
            v["note"] = json!(n);
        }
        v
    }

    /// "I understood: …, affects N tasks", followed by the ignored words when there are any
    /// (`… (ignored: "banana", "purple")`).
    pub fn summary(&self) -> String {
        let mut line = format!(
            "I understood: {}, affects {} task{}",
            self.echo,
            self.tasks,
            if self.tasks == 1 { "" } else { "s" }
        );
        for note in self.note.iter().cloned().chain(ignored_note(&self.ignored)) {
            line.push(' ');
            line.push_str(&note);
        }
        line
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
    /// The utterance of a stored row (its translation re-read against `problem`).
    pub(crate) fn from_row(problem: &Problem, row: UtteranceRow) -> Result<Utterance, String> {
        let verdict =
            Verdict::parse(&row.verdict).ok_or_else(|| format!("verdict {:?}", row.verdict))?;
        let translation: Value =
            serde_json::from_str(&row.translation).map_err(|e| format!("translation: {e}"))?;
        let items = translation
            .as_array()
            .ok_or("translation is not an array")?
            .iter()
            .map(|it| -> Result<Stated, String> {
                let meaning = it.get("meaning").ok_or("missing meaning")?.clone();
                let preference = preference_from_meaning(problem, &meaning, &row.text)
                    .map_err(|e| e.to_string())?;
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
                    ignored: match it.get("ignored") {
                        None => Vec::new(),
                        Some(v) => serde_json::from_value(v.clone())
                            .map_err(|e| format!("ignored: {e}"))?,
                    },
                    note: it.get("note").and_then(Value::as_str).map(str::to_string),
                    meaning,
                })
            })
            .collect::<Result<_, _>>()?;
        Ok(Utterance {
            index: row.idx,
            text: row.text,
            translator: row.translator,
            before_round: row.before_round,
            verdict,
            items,
            error: row.error,
            said_at: row.said_at,
            answered_at: row.answered_at,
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
