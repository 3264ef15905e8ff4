//! Natural-language preferences: translators from an English sentence to [`Preference`]s, the
//! plain-words [`echo`] shown back to the person, and the reading of the `meaning` objects of
//! `data/prefs/cases.json` ([`preference_from_meaning`]).
//!
//! # The offline translator
//!
//! [`OfflineTranslator`] is a small grammar over a lexicon built from the problem; it needs no
//! network and no model, and it never guesses: what it cannot read completely is a
//! [`TranslateError::NotUnderstood`] that says what was missing and what was recognised.
//!
//! 1. **Tokens** (`token`): lower case, contractions expanded ("don't" → "do not", "I'd" →
//!    "I would"), "low-stock" → "low stock", "100-120" → "100 to 120", "[100, 120)" →
//!    "between 100 and 120", "t=150" → "t 150"; numbers as digits or words ("one hundred and
//!    twenty"). Words compare by a light stem ("delayed" = "delay").
//! 2. **Lexicon** (`lexicon`), matched longest phrase first:
//!    - from the problem: feature names and their words ("low stock", "lowstock"), string
//!      values alone and with their feature ("red", "red assembly", "assembly red"; a value
//!      that is a common word only with its feature; a one-letter value such as "A" or "B" also
//!      alone as a capital letter, or as a small one other than "a" and "i" — but "I" opening a
//!      sentence, and "A" opening one before a word outside the fixed table, are the words:
//!      "A delivery arrives at 120"),
//!      boolean features by name ("inspection tasks", "tasks that need low-stock parts") and
//!      negated ("non-inspection", "without low stock"), integer features with a number
//!      ("priority 2"), agent ids ("robot2", "robot 2", "robot two"), agent kinds and the word
//!      of numbered ids ("the robot", "the arm": the agent if there is one, ambiguous if there
//!      are several, part of the name in "robot arm 1"), and for the one human agent "my",
//!      "the person", "the operator", "the worker"; "I", "me", "we" are the speaker, who is the human agent only when the
//!      clause names no other tasks ("I'd like the inspection tasks together" is about the
//!      inspection tasks; "I am not available …" about the human's); and the cell's own
//!      words from the instance's `vocabulary` section, multi-word phrases included
//!      (`"low_stock": ["scarce parts"]` makes "leave the scarce parts for later" read as
//!      "leave the low-stock parts for later", `"assembly=red": ["crimson unit"]` names the
//!      red tasks);
//!    - fixed cue words: early ("as soon as possible", "asap", "early", "quickly",
//!      "prioritise", "first", "before anything else"), late ("as late as possible", "delay",
//!      "postpone", "defer", "later", "for later", "at the end", "last"), group ("together",
//!      "in one go", "back to back", "in a row", "batch", "consecutively", "one after
//!      another"), orderings ("before", "prior to", "ahead of", "precede", "then", "followed
//!      by"; "after", "once", "until", "follow", "as soon as", which put the right side first),
//!      time words ("by", "before", "no later than", "within", "deadline"; "not before", "no
//!      earlier than", "after", "from … on", "starting at", "arrive at"; "between … and",
//!      "from … to"), negations and unavailability ("not", "never", "busy", "away", "on a
//!      break"), strength words.
//! 3. **Grammar** (`grammar`): values and times attach to their words, the sentence splits
//!    into clauses at punctuation and conjunctions (pieces without a kind of their own stay
//!    with their clause), and each clause gives one preference: one kind, one task set (or
//!    two for an ordering), its time or window. A chain "A then B then C" (or "C after B
//!    after A") gives one ordering per link; "delay X until 120" is a release time; "…
//!    arrive at 120, so don't start … before then" reads "then" as the time said before;
//!    "keep … free after 200" blocks the time, while a bare "free" is refused (it can mean
//!    available); a window without a negation ("do red between 100 and 120") is where the
//!    tasks run: no red task starts before 100 and every one ends by 120 (two preferences),
//!    unless the sentence keeps tasks out of a time elsewhere, the clause has a start verb or
//!    an unknown word ("on vacation from 0 to 50" would read as its opposite): then refused.
//!
//! **Hard or soft:** "must", "have to", "has to", "required", "cannot", "never", "strictly",
//! "make sure" make a preference hard, but only for the kinds that can be met fully (precede,
//! avoid, deadline, release); "prefer", "would like", "ideally", "if possible", "try" keep it
//! soft, and a must-word together with "if possible"/"ideally"/"try" is an error; "not a
//! (hard) rule", "not strictly", "no hard constraint" keep a wish soft without negating it.
//! Without either a preference is soft. A clause without strength words takes those of the
//! clause before ("I must have orange by 150 and red by 200": both hard); "should" is a
//! wish of its own clause ("red must be done by 100 and blue should be late": blue weighed).
//!
//! **Weights:** 1 by default; "very important", "really", "strongly", "a lot", "extremely",
//! "crucial", "top priority" → 5; "important" → 3; "slightly", "a little", "a bit", "not
//! important", "barely matters", "least important" → 1 (the largest said wins); "twice as
//! important" → 2, "10 times as important" → 10; "weight 3" or "weight: 3" → 3 (overrides the
//! words).
//!
//! **Not understood** (each an error naming what is missing): no kind ("make it nicer"); no
//! tasks; an unknown value ("the purple assembly" lists the known ones); two kinds in one
//! clause ("together as late as possible"); two values of one feature or sets joined by
//! "and" (a union, which a selector cannot say); every task ("everything"); a latest start (also "never start red after
//! 100", which is not "finish by 100"); a break with one time ("a break after 100": when does
//! it end?); negated early/late/group ("red first is a bad idea"); a number that no rule
//! uses; hours and clock times; an ambiguous word; an unknown word inside a task description
//! ("the final inspection tasks", "the red tasks that are heavy", which would otherwise
//! silently widen the set to all inspection or red tasks); and, anywhere in the sentence, what
//! a preference cannot say and would otherwise read as its opposite: an exception
//! ("everything except red", "apart from", "excluding"), the tasks not named ("red first and
//! the rest later": not red late), indifference and lifted wishes ("it doesn't matter if red
//! comes before blue", "red before blue is no longer needed", "you don't have to finish red
//! by 100": neither the wish nor its opposite), a choice between clauses ("red first or blue
//! first"), a sentence that corrects itself ("red first. No wait, blue first."), a request to
//! be told ("tell me when robot 1 is done") and a question about the plans ending in "?"
//! ("is blue done by 100?"; a request asked as a question, "could we do red first?", "is it
//! possible to …", "how about …", is read), the speaker joined to another agent ("robot 1
//! and I are busy …", a union). A clause without tasks of
//! its own is about those of the clause before, but not when it holds a word not understood
//! ("red first and purple last" is refused, not read as red late). Other unknown words are
//! ignored, but listed in every error.
//!
//! **Ignored words:** a sentence that is read only by skipping most of what it says is
//! suspect, so its [`Translation::ignored`] lists the skipped words and every echo ends with
//! them (`… finish as early as possible, weight 1 (ignored: "banana", "purple",
//! "wobble")`). The rule counts the sentence's content: each recognised unit (a phrase
//! the lexicon matched that means something here — a task set, a kind cue, a time, a
//! strength or must-word; "as soon as possible" is one unit) and each unknown word, leaving
//! out the small words (the table's noun-phrase words, fillers and conjunctions, and a short
//! list of function words and chit-chat such as "about", "hello", "maybe"). When the unknown
//! words are more than half of that content, they are reported; otherwise none are ("Finish
//! red first, cheers": one unknown word beside two units, reports nothing).

mod cues;
mod grammar;
mod items;
mod lexicon;
#[cfg(feature = "llm")]
pub mod llm;
mod token;

use prefsched_model::{FeatureValue, Problem};
use serde_json::Value;

use crate::{PrefError, Preference, Selector, Template};

/// What a translator produced for one sentence.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Translation {
    /// The preferences, in the order the sentence says them (usually one).
    pub preferences: Vec<Preference>,
    /// The [`echo`] of each preference, to show the person what was understood; when words
    /// were ignored, each ends with their [`ignored_note`].
    pub echo: Vec<String>,
    /// The words skipped to read the sentence, when they were most of it (the offline rule:
    /// more unknown words than recognised units, see the [module documentation](self));
    /// empty for a sentence read without skipping much. As written, each once.
    pub ignored: Vec<String>,
    /// Per preference, what the reading adds to its plain echo, e.g. that a must-word was
    /// kept as a weighed wish because that kind cannot be a rule (the offline [`echo`] lines
    /// hold it already); `None` for most.
    pub notes: Vec<Option<String>>,
}

impl Translation {
    /// What preference `k`'s echo adds to the plain [`echo`]: its note, then the
    /// [`ignored_note`] of the sentence; `None` when neither.
    pub fn note(&self, k: usize) -> Option<String> {
        let parts: Vec<String> = [
            self.notes.get(k).cloned().flatten(),
            ignored_note(&self.ignored),
        ]
        .into_iter()
        .flatten()
        .collect();
        (!parts.is_empty()).then(|| parts.join(" "))
    }
}

/// Why a sentence did not become preferences.
#[derive(thiserror::Error, Debug, Clone, PartialEq)]
pub enum TranslateError {
    /// The sentence could not be read completely.
    #[error(
        "could not understand \"{}\": {}; recognised: {}",
        visible(sentence),
        visible(reason),
        list_or_nothing(recognised)
    )]
    NotUnderstood {
        /// The sentence.
        sentence: String,
        /// What is missing or wrong.
        reason: String,
        /// What was recognised, e.g. `feature assembly = red`, `a time ("by 150")`.
        recognised: Vec<String>,
    },
    /// Text with no preference in it: only punctuation, invisible characters or nothing a
    /// preference is made of. Refused rather than read as "no preference".
    #[error("no preference found in {sentence:?}")]
    NoPreference {
        /// The text.
        sentence: String,
    },
    /// A `meaning` object (a typed template in JSON) that is not one: a field missing or of
    /// the wrong type, an unknown kind. The message names the field.
    #[error("{0}")]
    Meaning(String),
    /// The preference does not fit the problem (a task set that is empty, say).
    #[error(transparent)]
    Invalid(#[from] PrefError),
    /// The LLM translator failed: endpoint down, time-out, HTTP error, refusal, or an answer
    /// that stayed invalid after one repair.
    #[cfg(feature = "llm")]
    #[error(transparent)]
    Llm(#[from] llm::LlmError),
}

/// Text as it may go to a terminal: control characters (an escape sequence, a NUL) written
/// as escapes ("\u{1b}"), so a sentence quoted back cannot drive the terminal.
fn visible(text: &str) -> String {
    text.chars()
        .map(|c| {
            if c.is_control() {
                c.escape_debug().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

fn list_or_nothing(items: &[String]) -> String {
    if items.is_empty() {
        "nothing".to_string()
    } else {
        items.join(", ")
    }
}

/// Turns one sentence about a problem into preferences.
pub trait Translator {
    /// The preferences `sentence` states about `problem`, each with its echo. A translation
    /// holds at least one preference: text that states none is an error
    /// ([`TranslateError::NoPreference`] offline; the LLM translator refuses an empty answer),
    /// never an empty success.
    fn translate(&self, problem: &Problem, sentence: &str) -> Result<Translation, TranslateError>;
}

/// The grammar-and-lexicon translator (see the [module documentation](self)); offline and
/// deterministic.
#[derive(Clone, Copy, Debug, Default)]
pub struct OfflineTranslator;

impl Translator for OfflineTranslator {
    fn translate(&self, problem: &Problem, sentence: &str) -> Result<Translation, TranslateError> {
        let lexicon = lexicon::Lexicon::new(problem);
        let grammar::Reading {
            preferences,
            notes,
            ignored,
        } = grammar::translate(&lexicon, sentence)?;
        if preferences.is_empty() {
            return Err(TranslateError::NoPreference {
                sentence: sentence.to_string(),
            });
        }
        // What a stored meaning must be when it is read back (a session reopened): a time
        // the grammar read but JSON would refuse ("by 2000000000000") is refused now, not
        // when the session is opened again.
        for p in &preferences {
            check_meaning(&p.template).map_err(|reason| TranslateError::NotUnderstood {
                sentence: sentence.to_string(),
                reason,
                recognised: Vec::new(),
            })?;
        }
        let mut t = Translation {
            preferences,
            echo: Vec::new(),
            ignored,
            notes,
        };
        t.echo = t
            .preferences
            .iter()
            .enumerate()
            .map(|(k, p)| {
                echo(problem, p).map(|e| match t.note(k) {
                    Some(n) => format!("{e} {n}"),
                    None => e,
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(t)
    }
}

/// What the echo adds for ignored words, e.g. `(ignored: "banana", "purple", "wobble")`;
/// `None` when there are none. Each word is made printable (no control characters, at most
/// 40 characters).
pub fn ignored_note(ignored: &[String]) -> Option<String> {
    if ignored.is_empty() {
        return None;
    }
    let words: Vec<String> = ignored
        .iter()
        .map(|w| format!("{:?}", printable(w, 40)))
        .collect();
    Some(format!("(ignored: {})", words.join(", ")))
}

/// Plain-words echo of one preference, e.g. "tasks with low_stock = true (4 tasks): start as
/// late as possible, weight 1" or "tasks with agent = human (12 tasks): none runs between
/// 100 and 120, hard" (a task may end at 100 or start at 120). Fails when a selector does not
/// fit the problem.
pub fn echo(problem: &Problem, p: &Preference) -> Result<String, PrefError> {
    let what = echo_what(problem, p)?;
    if !crate::weight_ok(p.weight) {
        return Err(PrefError::BadWeight(p.weight));
    }
    let strength = if p.enforced() {
        "hard".to_string()
    } else {
        format!("weight {}", p.weight)
    };
    Ok(format!("{what}, {strength}"))
}

/// [`echo`] without its strength ("weight 1" or "hard"): for views that show the weight
/// beside it in a field of its own (the web's list of preferences in force).
pub fn echo_what(problem: &Problem, p: &Preference) -> Result<String, PrefError> {
    let set = |s: &Selector| -> Result<String, PrefError> {
        let n = s.resolve(problem)?.len();
        Ok(format!(
            "tasks with {s} ({n} task{})",
            if n == 1 { "" } else { "s" }
        ))
    };
    let what = match &p.template {
        Template::Early(s) => format!("{}: finish as early as possible", set(s)?),
        Template::Late(s) => format!("{}: start as late as possible", set(s)?),
        Template::Group(s) => format!("{}: do close together", set(s)?),
        Template::Precede { before, after } => {
            format!("{} end before {} start", set(before)?, set(after)?)
        }
        Template::Avoid { tasks, from, to } => {
            format!("{}: none runs between {from} and {to}", set(tasks)?)
        }
        Template::Deadline { tasks, time } => {
            format!("{}: every task ends by {time}", set(tasks)?)
        }
        Template::Release { tasks, time } => {
            format!("{}: no task starts before {time}", set(tasks)?)
        }
        Template::Script {
            source,
            description,
        } => {
            let out = crate::script::run_script(
                problem,
                source,
                // Before the run's bound is known: no plan without idle time is longer.
                problem.horizon().max(1),
                &crate::ScriptLimits::default(),
            )?;
            let plural = prefsched_model::words::count;
            let description = printable(description, 200);
            format!(
                "script{}: {}, {} over {}",
                if description.is_empty() {
                    String::new()
                } else {
                    format!(" \"{description}\"")
                },
                plural(out.soft.len(), "penalty term"),
                plural(out.hard.len(), "hard constraint"),
                plural(out.tasks, "task")
            )
        }
    };
    Ok(what)
}

/// `text` fit for a terminal line: control characters (escape sequences, newlines) become
/// spaces, runs of spaces one, at most `max` characters.
pub(crate) fn printable(text: &str, max: usize) -> String {
    let cleaned: String = text
        .chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect();
    let words: Vec<&str> = cleaned.split_whitespace().collect();
    let joined = words.join(" ");
    if joined.chars().count() > max {
        let cut: String = joined.chars().take(max).collect();
        format!("{cut}…")
    } else {
        joined
    }
}

/// The canonical form of a selector: nested [`Selector::All`] flattened, parts sorted (agent
/// first, then features by name) and deduplicated, a single part unwrapped. Translators and
/// [`preference_from_meaning`] both return it, so equal meanings compare equal.
pub fn canonical_selector(selector: Selector) -> Selector {
    fn flatten(s: Selector, out: &mut Vec<Selector>) {
        match s {
            Selector::All(parts) => parts.into_iter().for_each(|p| flatten(p, out)),
            other => out.push(other),
        }
    }
    fn key(s: &Selector) -> (u8, &str, Option<&FeatureValue>) {
        match s {
            Selector::Agent(id) => (0, id, None),
            Selector::Feature { name, value } => (1, name, Some(value)),
            Selector::All(_) => (2, "", None),
        }
    }
    let mut parts = Vec::new();
    flatten(selector, &mut parts);
    parts.sort_by(|a, b| key(a).cmp(&key(b)));
    parts.dedup();
    if parts.len() == 1 {
        parts.remove(0)
    } else {
        Selector::All(parts)
    }
}

pub(crate) use canonical_selector as canonical;

/// A selector from a JSON object of cases.json: `{"assembly": "red"}` → a feature,
/// `{"agent": "human"}` → an agent, several keys → [`Selector::All`] (canonical order). A
/// string `"true"`/`"false"` for a boolean feature is a boolean, a numeric string for an
/// integer feature an integer (looked up in the problem's values). Unknown features and
/// agents are [`TranslateError::Invalid`].
pub fn selector_from_json(problem: &Problem, value: &Value) -> Result<Selector, TranslateError> {
    let bad = |reason: String| TranslateError::Meaning(format!("task set {value}: {reason}"));
    let obj = value
        .as_object()
        .ok_or_else(|| bad("a task selector must be a JSON object".into()))?;
    if obj.is_empty() {
        return Err(bad("an empty task selector".into()));
    }
    let mut parts = Vec::new();
    for (key, v) in obj {
        if key == "agent" {
            let id = v
                .as_str()
                .ok_or_else(|| bad(format!("agent must be a string, got {v}")))?;
            if problem.agent_index(id).is_none() {
                return Err(PrefError::UnknownAgent {
                    id: id.to_string(),
                    known: problem.agents.iter().map(|a| a.id.clone()).collect(),
                }
                .into());
            }
            parts.push(Selector::Agent(id.to_string()));
            continue;
        }
        if !problem.feature_names().contains(key) {
            return Err(PrefError::UnknownFeature {
                name: key.clone(),
                known: problem.feature_names(),
            }
            .into());
        }
        let values = || problem.tasks.iter().filter_map(|t| t.features.get(key));
        let value = match v {
            Value::Bool(b) => FeatureValue::Bool(*b),
            Value::Number(n) => FeatureValue::Int(
                n.as_i64()
                    .ok_or_else(|| bad(format!("{key}: {n} is not an integer")))?,
            ),
            Value::String(s) => {
                let is_bool = values().any(|x| matches!(x, FeatureValue::Bool(_)));
                let is_int = values().any(|x| matches!(x, FeatureValue::Int(_)));
                match (s.as_str(), s.parse::<i64>()) {
                    ("true", _) if is_bool => FeatureValue::Bool(true),
                    ("false", _) if is_bool => FeatureValue::Bool(false),
                    (_, Ok(n)) if is_int => FeatureValue::Int(n),
                    _ => FeatureValue::Str(s.clone()),
                }
            }
            other => return Err(bad(format!("{key}: unsupported value {other}"))),
        };
        parts.push(Selector::Feature {
            name: key.clone(),
            value,
        });
    }
    Ok(canonical(Selector::All(parts)))
}

/// The JSON object of a selector, the inverse of [`selector_from_json`]: a feature or an agent
/// is one key, [`Selector::All`] the union of its parts' keys. `None` when two parts name the
/// same key with different values (such a selector matches no task and has no object form).
pub fn selector_to_json(selector: &Selector) -> Option<Value> {
    fn add(s: &Selector, out: &mut serde_json::Map<String, Value>) -> bool {
        let (key, value) = match s {
            Selector::All(parts) => return parts.iter().all(|p| add(p, out)),
            Selector::Agent(id) => ("agent".to_string(), Value::from(id.as_str())),
            Selector::Feature { name, value } => {
                (name.clone(), prefsched_model::feature_to_json(value))
            }
        };
        match out.get(&key) {
            Some(old) => *old == value,
            None => {
                out.insert(key, value);
                true
            }
        }
    }
    let mut out = serde_json::Map::new();
    add(selector, &mut out).then_some(Value::Object(out))
}

/// The `meaning` object of a preference, the inverse of [`preference_from_meaning`] (weight
/// and hard included, the origin left out): `preference_from_meaning(problem, &m, origin)`
/// gives the preference back. `None` for a selector without an object form
/// ([`selector_to_json`]).
pub fn meaning_of(preference: &Preference) -> Option<Value> {
    let sel = selector_to_json;
    let mut m = serde_json::Map::new();
    let mut put = |k: &str, v: Value| {
        m.insert(k.to_string(), v);
    };
    match &preference.template {
        Template::Early(s) => {
            put("kind", "early".into());
            put("tasks", sel(s)?);
        }
        Template::Late(s) => {
            put("kind", "late".into());
            put("tasks", sel(s)?);
        }
        Template::Group(s) => {
            put("kind", "group".into());
            put("tasks", sel(s)?);
        }
        Template::Precede { before, after } => {
            put("kind", "precede".into());
            put("before", sel(before)?);
            put("after", sel(after)?);
        }
        Template::Avoid { tasks, from, to } => {
            put("kind", "avoid".into());
            put("tasks", sel(tasks)?);
            put("start", (*from).into());
            put("end", (*to).into());
        }
        Template::Deadline { tasks, time } => {
            put("kind", "deadline".into());
            put("tasks", sel(tasks)?);
            put("time", (*time).into());
        }
        Template::Release { tasks, time } => {
            put("kind", "release".into());
            put("tasks", sel(tasks)?);
            put("time", (*time).into());
        }
        Template::Script {
            source,
            description,
        } => {
            put("script", source.as_str().into());
            put("description", description.as_str().into());
        }
    }
    put("weight", preference.weight.into());
    if !matches!(preference.template, Template::Script { .. }) {
        put("hard", preference.hard.into());
    }
    Some(Value::Object(m))
}

/// A preference from a `meaning` object of cases.json: `{"kind": "early"|"late"|"group",
/// "tasks": {…}}`, `{"kind": "precede", "before": {…}, "after": {…}}`, `{"kind": "avoid",
/// "tasks": {…}, "start": a, "end": b}`, `{"kind": "deadline"|"release", "tasks": {…},
/// "time": t}`, `{"script": "rhai source", "description": "…"}` (`"kind": "script"` optional; see
/// [`crate::script`]), with optional `"weight"` (default 1) and `"hard"` (default false; not for
/// scripts, which state their own hard constraints); `origin`
/// is kept as the preference's origin. Every selector is resolved against the problem; a
/// malformed object is [`TranslateError::NotUnderstood`] with the object as its sentence.
pub fn preference_from_meaning(
    problem: &Problem,
    meaning: &Value,
    origin: &str,
) -> Result<Preference, TranslateError> {
    preference_and_echo(problem, meaning, origin).map(|(p, _)| p)
}

/// [`preference_from_meaning`] with the preference's [`echo`], made while checking that every
/// selector resolves (for a script, its one run).
pub(crate) fn preference_and_echo(
    problem: &Problem,
    meaning: &Value,
    origin: &str,
) -> Result<(Preference, String), TranslateError> {
    let bad = TranslateError::Meaning;
    let obj = meaning
        .as_object()
        .ok_or_else(|| bad("a meaning must be a JSON object".into()))?;
    let field = |k: &str| obj.get(k).ok_or_else(|| bad(format!("missing \"{k}\"")));
    let sel = |k: &str| selector_from_json(problem, field(k)?);
    let int = |k: &str| {
        field(k)?
            .as_i64()
            .ok_or_else(|| bad(format!("\"{k}\" must be an integer")))
    };
    let is_script = obj.contains_key("script") || obj.get("kind") == Some(&Value::from("script"));
    let kind = if is_script {
        match obj.get("kind") {
            None => "script",
            Some(k) if k == "script" => "script",
            Some(k) => {
                return Err(bad(format!(
                    "a \"script\" entry has kind {k}; leave \"kind\" out or make it \"script\""
                )))
            }
        }
    } else {
        field("kind")?
            .as_str()
            .ok_or_else(|| bad("\"kind\" must be a string".into()))?
    };
    let template = match kind {
        "script" => {
            if obj.get("hard").is_some_and(|h| h != &Value::Bool(false)) {
                return Err(bad(
                    "\"hard\" does not apply to a script: it states its own hard constraints \
                     with apply_constraint(a <= b)"
                        .into(),
                ));
            }
            let text = |k: &str| -> Result<String, TranslateError> {
                match obj.get(k) {
                    None => Ok(String::new()),
                    Some(Value::String(s)) => Ok(s.clone()),
                    Some(_) => Err(bad(format!("\"{k}\" must be a string"))),
                }
            };
            let source = text("script")?;
            if source.trim().is_empty() {
                return Err(bad(
                    "\"script\" must be a non-empty string of rhai source".into()
                ));
            }
            Template::Script {
                source,
                description: text("description")?,
            }
        }
        "early" => Template::Early(sel("tasks")?),
        "late" => Template::Late(sel("tasks")?),
        "group" => Template::Group(sel("tasks")?),
        "precede" => Template::Precede {
            before: sel("before")?,
            after: sel("after")?,
        },
        "avoid" => Template::Avoid {
            tasks: sel("tasks")?,
            from: int("start")?,
            to: int("end")?,
        },
        "deadline" => Template::Deadline {
            tasks: sel("tasks")?,
            time: int("time")?,
        },
        "release" => Template::Release {
            tasks: sel("tasks")?,
            time: int("time")?,
        },
        other => return Err(bad(format!("unknown kind \"{other}\""))),
    };
    let weight = match obj.get("weight") {
        None => 1,
        Some(w) => w
            .as_i64()
            .ok_or_else(|| bad("\"weight\" must be an integer".into()))?,
    };
    if !crate::weight_ok(weight) {
        return Err(PrefError::BadWeight(weight).into());
    }
    let hard = match obj.get("hard") {
        None => false,
        Some(h) => h
            .as_bool()
            .ok_or_else(|| bad("\"hard\" must be true or false".into()))?,
    };
    if let Some(f) = obj
        .keys()
        .find(|f| !allowed_fields(kind).is_some_and(|a| a.contains(&f.as_str())))
    {
        return Err(bad(format!(
            "unknown field \"{f}\" for kind \"{kind}\" (allowed: {})",
            allowed_fields(kind).unwrap_or(&[]).join(", ")
        )));
    }
    check_meaning(&template).map_err(bad)?;
    if hard && !template.can_be_hard() {
        return Err(bad(format!("\"hard\": {}", crate::CANNOT_BE_HARD)));
    }
    let p = Preference {
        template,
        weight,
        hard,
        origin: origin.to_string(),
    };
    let echo = echo(problem, &p)?; // every selector resolves
    Ok((p, echo))
}

/// The latest time a preference may name (a deadline, a release, a window's end): the
/// longest duration an instance may have, [`prefsched_model::MAX_DURATION`].
pub const MAX_PREFERENCE_TIME: i64 = prefsched_model::MAX_DURATION;

/// What a template read from JSON must mean, as the sentences' grammar makes sure of its
/// own: times in [0, [`MAX_PREFERENCE_TIME`]], a window that starts before it ends, and
/// "before" between two different sets.
fn check_meaning(t: &Template) -> Result<(), String> {
    let time = |name: &str, v: i64| {
        if (0..=MAX_PREFERENCE_TIME).contains(&v) {
            Ok(())
        } else {
            Err(format!(
                "\"{name}\" must be a time from 0 to {MAX_PREFERENCE_TIME}, got {v}"
            ))
        }
    };
    match t {
        Template::Avoid { from, to, .. } => {
            time("start", *from)?;
            time("end", *to)?;
            if from >= to {
                return Err(format!(
                    "the window must start before it ends, got start {from} and end {to}"
                ));
            }
            Ok(())
        }
        Template::Deadline { time: v, .. } | Template::Release { time: v, .. } => time("time", *v),
        Template::Precede { before, after } if before == after => Err(
            "\"before\" and \"after\" name the same tasks: a set cannot come before itself".into(),
        ),
        _ => Ok(()),
    }
}

/// The fields each kind of preference may have in JSON (the `meaning` form, `--prefs` files,
/// a language model's answer); `None` for an unknown kind.
pub(crate) fn allowed_fields(kind: &str) -> Option<&'static [&'static str]> {
    Some(match kind {
        "early" | "late" | "group" => &["kind", "tasks", "weight", "hard"],
        "precede" => &["kind", "before", "after", "weight", "hard"],
        "avoid" => &["kind", "tasks", "start", "end", "weight", "hard"],
        "deadline" | "release" => &["kind", "tasks", "time", "weight", "hard"],
        "script" => &["kind", "script", "description", "weight", "hard"],
        _ => return None,
    })
}
