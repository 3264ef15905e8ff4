//! The grammar: phrase rules over the lexical items, clauses, and the meaning of a clause.
//!
//! After the lexicon, three passes turn items into larger ones:
//! - **values**: an integer feature's name with a number ("priority 2"), "weight 3", and a
//!   string feature's name next to one of its values ("the green assembly") is part of it;
//! - **times**: "between N and M", "from N to M", "N-M" are windows; a time word with a number
//!   ("by time 150", "no later than 150", "not before 120", "from 120 on") is a time; every
//!   number left over is an error, never dropped;
//! - **clauses**: the sentence is split at punctuation and conjunctions ("and", "also",
//!   "but"); a piece without a kind signal (no kind cue, no time, no complete ordering) joins
//!   the clause before it (or the next, at the start), so "…; more parts arrive later" or
//!   "…, the parts come then" stay with their clause while "finish red first and delay the
//!   low-stock tasks" gives two preferences. A clause with a kind but no tasks of its own
//!   ("…, in one go") is about the tasks of the clause before.
//!
//! The meaning of a clause: its kind comes from its cues, its time words, or an ordering word
//! with tasks on both sides; an ordering or time word is read with the negation of its own
//! piece (`clauses::negated`: "before 150" is a deadline, "not before 120" or "busy until 120"
//! a release time, "not after 150" a deadline, while "before 150, not after" stays a
//! deadline); a window with a negation or an unavailability ("not available between 100
//! and 120", "outside 100 to 200") is one to stay out of, one said alone in its part ("do red
//! between 100 and 200") is where its tasks run: a release and a deadline (`Reader::
//! may_run_within` says when nothing else could change that; otherwise refused). Two
//! kinds in one clause, a kind without tasks, tasks without a kind, two values of one feature
//! or several sets joined by "and" are errors that say what was recognised.

use super::cues::STOP_WORDS;
use super::lexicon::{describe_selector, Cue, Item, Lexicon, Rel, Tag};
use super::token::{stem, tokenise};
use super::TranslateError;
use crate::{Preference, Selector, Template};

mod checks;
mod clauses;
mod phrases;
mod reader;

use clauses::{clauses, opens_sentence, Modality};
use phrases::{attach_times, attach_values};
use reader::Reader;

/// What one sentence says.
pub(crate) struct Reading {
    /// Its preferences, in order.
    pub(crate) preferences: Vec<Preference>,
    /// Per preference, what its echo should add about how it was read (a must-word that
    /// this kind cannot keep), or `None`.
    pub(crate) notes: Vec<Option<String>>,
    /// The words skipped to read it, when they were most of it ([`ignored_words`]).
    pub(crate) ignored: Vec<String>,
}

/// Translate one sentence (selectors are checked against the problem by the caller).
pub(crate) fn translate(lexicon: &Lexicon, sentence: &str) -> Result<Reading, TranslateError> {
    let items = lexicon.lex(&tokenise(sentence));
    let items = attach_times(attach_values(items, lexicon));
    // Only punctuation, fillers and small words ("!!!...???", "please and thank you"): there
    // is no preference in it, which is not the same as a preference not understood.
    if items.iter().all(|it| content(it).is_none()) {
        return Ok(Reading {
            preferences: Vec::new(),
            notes: Vec::new(),
            ignored: Vec::new(),
        });
    }
    let ignored = ignored_words(&items);
    let reader = Reader {
        sentence,
        lexicon,
        recognised: items.iter().filter_map(recognised).collect(),
        unknown: unknown_words(&items),
        keeps_out: items.iter().any(|it| {
            matches!(
                it.cue(),
                Some(Cue::Neg | Cue::HardNeg | Cue::Unavail | Cue::Pause | Cue::Free | Cue::Keep)
            )
        }),
    };
    let clauses = clauses(&items);
    reader.check_sentence(&items, &clauses)?;
    reader.check_leftovers(&items)?;
    let mut out: Vec<Preference> = Vec::new();
    let mut notes: Vec<Option<String>> = Vec::new();
    let mut previous_set: Option<Selector> = None;
    let mut carried = Modality::default();
    // Where the preferences of the sentence being read start in `out`, and a weight said of
    // all of them ("red first and blue last, both really important").
    let mut sentence_from = 0;
    let mut collective: Option<i64> = None;
    for clause in clauses {
        if opens_sentence(&clause) {
            carried = Modality::default();
            apply_collective(&mut out[sentence_from..], collective.take());
            sentence_from = out.len();
        }
        let own = Modality::of(&clause);
        if refers_to_all(&clause) {
            collective = own
                .weight
                .or(own.strength.as_ref().map(|(w, _)| *w))
                .or(collective);
        }
        let modality = own.with_carried(&carried);
        carried.absorb(&own);
        for (p, note) in reader.clause(&clause, previous_set.as_ref(), &modality)? {
            previous_set = match &p.template {
                Template::Early(s) | Template::Late(s) | Template::Group(s) => Some(s.clone()),
                Template::Avoid { tasks, .. }
                | Template::Deadline { tasks, .. }
                | Template::Release { tasks, .. } => Some(tasks.clone()),
                Template::Precede { .. } | Template::Script { .. } => None,
            };
            if !out.contains(&p) {
                out.push(p);
                notes.push(note);
            }
        }
    }
    apply_collective(&mut out[sentence_from..], collective);
    Ok(Reading {
        preferences: out,
        notes,
        ignored,
    })
}

/// Whether a clause speaks of all the preferences of its sentence: "both", "each of them",
/// "all of them" (a union, "both red and blue", is refused elsewhere).
fn refers_to_all(clause: &[Item]) -> bool {
    let words: Vec<String> = clause.iter().map(|it| it.text.to_lowercase()).collect();
    words.iter().any(|w| w == "both")
        || words
            .windows(3)
            .any(|w| matches!(w[0].as_str(), "all" | "each") && w[1] == "of" && w[2] == "them")
}

/// A weight said of all of a sentence's preferences is each one's (with one preference it is
/// its own weight already).
fn apply_collective(prefs: &mut [Preference], weight: Option<i64>) {
    if let (Some(w), true) = (weight, prefs.len() > 1) {
        for p in prefs {
            p.weight = w;
        }
    }
}

/// The nouns that name tasks, as stems.
const TASK_NOUNS: &[&str] = &[
    "task", "job", "one", "work", "part", "item", "step", "operat", "activity",
];

/// What a recognised item contributes to an error message.
fn recognised(it: &Item) -> Option<String> {
    let q = &it.text;
    Some(match (&it.tag, it.cue()) {
        (Tag::Task(s), _) => describe_selector(s),
        (Tag::FeatureName(f), _) => format!("feature name {f} (\"{q}\")"),
        (Tag::Ambiguous(_), _) => format!("ambiguous \"{q}\""),
        (Tag::Number(n), _) => format!("number {n}"),
        (Tag::When(Rel::Deadline, t), _) => format!("a deadline {t} (\"{q}\")"),
        (Tag::When(Rel::NotBefore, t), _) => format!("a release time {t} (\"{q}\")"),
        (Tag::When(_, t), _) => format!("time {t} (\"{q}\")"),
        (Tag::Window(a, b), _) => format!("a window [{a}, {b})"),
        (Tag::Weight(w), _) => format!("weight {w}"),
        (_, Some(Cue::Kind(k, _))) => format!("{k} (\"{q}\")"),
        (_, Some(Cue::Order { .. })) => format!("ordering \"{q}\""),
        (_, Some(Cue::Neg)) => format!("negation \"{q}\""),
        (_, Some(Cue::HardNeg)) => format!("hard negation \"{q}\""),
        (_, Some(Cue::Unavail | Cue::Pause)) => format!("unavailable (\"{q}\")"),
        (_, Some(Cue::Except)) => format!("an exception (\"{q}\")"),
        (_, Some(Cue::Rest)) => format!("the tasks not named (\"{q}\")"),
        (_, Some(Cue::Indifferent)) => format!("indifference (\"{q}\")"),
        (_, Some(Cue::Hard)) => format!("hard (\"{q}\")"),
        (_, Some(Cue::Soft(_))) => format!("soft (\"{q}\")"),
        (_, Some(Cue::Strength(w) | Cue::Times(w))) => format!("weight {w} (\"{q}\")"),
        (_, Some(Cue::Speaker)) => format!("the speaker (\"{q}\")"),
        (_, Some(Cue::Everything)) => format!("every task (\"{q}\")"),
        (_, Some(Cue::Hours)) => format!("hours (\"{q}\")"),
        _ => return None,
    })
}

/// The words of the sentence that are in no table.
fn unknown_words(items: &[Item]) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for it in items.iter().filter(|it| it.tag == Tag::Unknown) {
        if !out.contains(&it.text) {
            out.push(it.text.clone());
        }
    }
    out
}

/// What an item is to the sentence's content ([`ignored_words`]).
enum Content {
    /// A recognised unit.
    Understood,
    /// A word the lexicon does not know (and not a stop word).
    Unknown,
}

/// Whether `it` is content, and which: `None` for punctuation, the small words (the table's
/// noun-phrase words, fillers, conjunctions) and stop words.
fn content(it: &Item) -> Option<Content> {
    match (&it.tag, it.cue()) {
        (Tag::Punct | Tag::BadNumber, _) | (_, Some(Cue::Np | Cue::Filler | Cue::Conj)) => None,
        (Tag::Unknown, _) => {
            let word = it.text.to_lowercase();
            let stop =
                STOP_WORDS.contains(&word.as_str()) || STOP_WORDS.contains(&stem(&word).as_str());
            (!stop).then_some(Content::Unknown)
        }
        _ => Some(Content::Understood),
    }
}

/// The words skipped to read a sentence, when they were most of it; else none.
///
/// The rule: the sentence's *content* is its recognised units — each phrase the lexicon
/// matched that means something here (a task set, a kind, a time, a strength word…; "as soon
/// as possible" is one unit) — and its unknown words, leaving out the small words of the
/// fixed table (noun-phrase words, fillers, conjunctions) and of [`STOP_WORDS`] (function
/// words and chit-chat such as "about", "hello", "maybe"). When the unknown words are more
/// than half of that content, they are the ignored words, each once, as written; otherwise
/// none are reported (a stray word next to a clear preference is no warning sign). A word
/// said several times counts each time and is listed once.
pub(super) fn ignored_words(items: &[Item]) -> Vec<String> {
    let (mut understood, mut skipped) = (0usize, 0usize);
    let mut unknown: Vec<String> = Vec::new();
    for it in items {
        match content(it) {
            None => {}
            Some(Content::Unknown) => {
                skipped += 1;
                let word = it.text.to_lowercase();
                if !unknown.iter().any(|u| u.to_lowercase() == word) {
                    unknown.push(it.text.clone());
                }
            }
            Some(Content::Understood) => understood += 1,
        }
    }
    if skipped > understood {
        unknown
    } else {
        Vec::new()
    }
}
