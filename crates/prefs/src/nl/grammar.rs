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
//! with tasks on both sides; a time word is read with the clause's negation ("before 150" is a
//! deadline, "not before 120" or "busy until 120" a release time, "not after 150" a deadline),
//! a window needs a negation or an unavailability ("not available between 100 and 120"). Two
//! kinds in one clause, a kind without tasks, tasks without a kind, two values of one feature
//! or several sets joined by "and" are errors that say what was recognised.

use prefsched_model::FeatureValue;

use super::lexicon::{describe_selector, Cue, Dir, FeatureInfo, Item, Kind, Lexicon, Rel, Tag};
use super::token::{stem, tokenise};
use super::{canonical, TranslateError};
use crate::{Preference, Selector, Template};

/// Translate one sentence (selectors are checked against the problem by the caller).
pub(crate) fn translate(
    lexicon: &Lexicon,
    sentence: &str,
) -> Result<Vec<Preference>, TranslateError> {
    let items = lexicon.lex(&tokenise(sentence));
    let items = attach_times(attach_values(items, lexicon));
    let reader = Reader {
        sentence,
        lexicon,
        recognised: items.iter().filter_map(recognised).collect(),
        unknown: unknown_words(&items),
    };
    reader.check_leftovers(&items)?;
    let mut out: Vec<Preference> = Vec::new();
    let mut previous_set: Option<Selector> = None;
    let mut carried = Modality::default();
    for clause in clauses(&items) {
        let own = Modality::of(&clause);
        let modality = if own.any() {
            own.clone()
        } else {
            carried.clone()
        };
        carried.absorb(&own);
        for p in reader.clause(&clause, previous_set.as_ref(), &modality)? {
            previous_set = match &p.template {
                Template::Early(s) | Template::Late(s) | Template::Group(s) => Some(s.clone()),
                Template::Avoid { tasks, .. }
                | Template::Deadline { tasks, .. }
                | Template::Release { tasks, .. } => Some(tasks.clone()),
                Template::Precede { .. } | Template::Script { .. } => None,
            };
            if !out.contains(&p) {
                out.push(p);
            }
        }
    }
    Ok(out)
}

/// The nouns that name tasks, as stems.
const TASK_NOUNS: &[&str] = &[
    "task", "job", "one", "work", "part", "item", "step", "operat", "activity",
];

/// Words that link a feature name to its value ("assembly of red", "priority is 2").
fn is_link(it: &Item) -> bool {
    matches!(
        it.text.to_lowercase().as_str(),
        "of" | "is" | "the" | "equal" | "equals" | "equal to"
    )
}

/// Join the texts of some items.
fn join(items: &[Item]) -> String {
    let v: Vec<&str> = items.iter().map(|i| i.text.as_str()).collect();
    v.join(" ")
}

/// The value pass: integer values and weights with their numbers, feature names absorbed by
/// an adjacent value of theirs, "the red one".
fn attach_values(items: Vec<Item>, lexicon: &Lexicon) -> Vec<Item> {
    let mut out: Vec<Item> = Vec::new();
    let mut i = 0;
    while i < items.len() {
        let it = &items[i];
        let int_feature = match &it.tag {
            Tag::FeatureName(f) if lexicon.feature(f).is_some_and(FeatureInfo::has_int) => {
                Some(f.clone())
            }
            _ => None,
        };
        if int_feature.is_some() || it.cue() == Some(Cue::WeightWord) {
            let mut j = i + 1;
            while j < items.len() && is_link(&items[j]) {
                j += 1;
            }
            if let Some(&Tag::Number(n)) = items.get(j).map(|x| &x.tag) {
                let tag = match int_feature {
                    Some(name) => Tag::Task(Selector::Feature {
                        name,
                        value: FeatureValue::Int(n),
                    }),
                    None => Tag::Weight(n),
                };
                out.push(Item {
                    tag,
                    text: join(&items[i..=j]),
                });
                i = j + 1;
                continue;
            }
        }
        // "the red one": "one" after a task set is a pronoun, not a number.
        let after_task = out.last().is_some_and(|p| matches!(p.tag, Tag::Task(_)));
        if it.tag == Tag::Number(1) && it.text.eq_ignore_ascii_case("one") && after_task {
            out.push(Item {
                tag: Tag::Cue(Cue::Np),
                text: it.text.clone(),
            });
            i += 1;
            continue;
        }
        out.push(it.clone());
        i += 1;
    }
    let snapshot = out.clone();
    for (k, it) in snapshot.iter().enumerate() {
        let prev = (0..k).rev().find(|&j| !is_link(&snapshot[j]));
        let next = (k + 1..snapshot.len()).find(|&j| !is_link(&snapshot[j]));
        if let Tag::KindWord { kind, ids } = &it.tag {
            let is_one = |j: usize| matches!(&snapshot[j].tag, Tag::Task(Selector::Agent(id)) if ids.contains(id));
            out[k].tag = if prev.is_some_and(is_one) || next.is_some_and(is_one) {
                Tag::Cue(Cue::Np)
            } else {
                Tag::Ambiguous(format!(
                    "several agents are of kind {kind} ({}); name one",
                    ids.join(", ")
                ))
            };
            continue;
        }
        let Tag::FeatureName(f) = &it.tag else {
            continue;
        };
        let is_value = |j: usize| matches!(&snapshot[j].tag, Tag::Task(Selector::Feature { name, .. }) if name == f);
        if prev.is_some_and(is_value) || next.is_some_and(is_value) {
            out[k].tag = Tag::Cue(Cue::Np);
        }
    }
    out
}

/// The time pass: windows and time words with their numbers.
fn attach_times(items: Vec<Item>) -> Vec<Item> {
    let n = items.len();
    let filler =
        |it: &Item| it.cue() == Some(Cue::TimeFiller) || it.text.eq_ignore_ascii_case("the");
    // A number at `j`, after time fillers ("time 150", "t=150").
    let number_at = |mut j: usize| -> Option<(i64, usize)> {
        while j < n && filler(&items[j]) {
            j += 1;
        }
        match items.get(j)?.tag {
            Tag::Number(v) => Some((v, j + 1)),
            _ => None,
        }
    };
    let is_to = |j: usize| {
        items.get(j).is_some_and(|it| match it.cue() {
            Some(Cue::To) => true,
            Some(Cue::Conj) => it.text.eq_ignore_ascii_case("and"),
            Some(Cue::Order { time, .. }) => time == Some(Rel::Until),
            _ => false,
        })
    };
    let window_at = |j: usize| -> Option<(i64, i64, usize)> {
        let (a, j) = number_at(j)?;
        if !is_to(j) {
            return None;
        }
        let (b, j) = number_at(j + 1)?;
        Some((a, b, j))
    };
    let marker_at = |j: usize| match items.get(j).and_then(Item::cue) {
        Some(Cue::Marker(m)) => Some(m),
        _ => None,
    };
    let mut out = Vec::new();
    let mut i = 0;
    while i < n {
        let it = &items[i];
        let cue = it.cue();
        let push = |out: &mut Vec<Item>, tag: Tag, end: usize| {
            out.push(Item {
                tag,
                text: join(&items[i..end]),
            });
        };
        // Windows: "between N and M", "from N to M", "N to M".
        let window_start = match (&it.tag, cue) {
            (Tag::Number(_), _) => Some(i),
            (_, Some(Cue::Time(Rel::Between | Rel::From))) => Some(i + 1),
            _ => None,
        };
        if let Some((a, b, end)) = window_start.and_then(window_at) {
            push(&mut out, Tag::Window(a, b), end);
            i = end;
            continue;
        }
        // A time word and its number, maybe with a marker after it ("from 120 on").
        let rel = match cue {
            Some(Cue::Time(r)) => Some(r),
            Some(Cue::Order { time: Some(r), .. }) => Some(r),
            _ => None,
        };
        if let Some((t, end)) = rel.and_then(|_| number_at(i + 1)) {
            let (r, end) = match marker_at(end) {
                Some(m) => (m, end + 1),
                None => (rel.unwrap_or(Rel::At), end),
            };
            push(&mut out, Tag::When(r, t), end);
            i = end;
            continue;
        }
        // "the deadline for the red tasks is 180": the number later in the clause.
        let deadline_word = matches!(it.text.to_lowercase().as_str(), "deadline" | "due");
        if deadline_word {
            let later = (i + 1..n)
                .take_while(|&j| !is_boundary(&items[j]))
                .find(|&j| {
                    matches!(items[j].tag, Tag::Number(_))
                        && matches!(
                            items[j - 1].text.to_lowercase().as_str(),
                            "is" | "at" | "be"
                        )
                });
            if let Some(j) = later {
                let Tag::Number(t) = items[j].tag else {
                    unreachable!("found a number")
                };
                out.push(Item {
                    tag: Tag::When(Rel::Deadline, t),
                    text: format!("{} … {}", it.text, join(&items[j - 1..=j])),
                });
                out.extend(items[i + 1..j - 1].iter().cloned());
                i = j + 1;
                continue;
            }
        }
        if let Tag::Number(t) = it.tag {
            // "120 onwards", "150 at the latest".
            if let Some(m) = marker_at(i + 1) {
                push(&mut out, Tag::When(m, t), i + 2);
                i += 2;
                continue;
            }
            // "150 is the deadline".
            let mut j = i + 1;
            while j < n
                && matches!(
                    items[j].text.to_lowercase().as_str(),
                    "is" | "the" | "will" | "be" | "as"
                )
            {
                j += 1;
            }
            if items
                .get(j)
                .is_some_and(|x| x.text.eq_ignore_ascii_case("deadline"))
            {
                push(&mut out, Tag::When(Rel::Deadline, t), j + 1);
                i = j + 1;
                continue;
            }
        }
        out.push(it.clone());
        i += 1;
    }
    // "the parts come at 120, so don't start before then": "then" is the time said before,
    // and this time word says what it means.
    let mut k = 0;
    while k + 1 < out.len() {
        let anaphor = matches!(out[k + 1].text.to_lowercase().as_str(), "then" | "that");
        if let (
            Some(Cue::Order {
                time: Some(rel), ..
            }),
            true,
        ) = (out[k].cue(), anaphor)
        {
            let earlier = (0..k).rev().find(|&j| matches!(out[j].tag, Tag::When(..)));
            if let Some(j) = earlier {
                let Tag::When(_, t) = out[j].tag else {
                    unreachable!("found a time")
                };
                // "at 120" has no reading of its own; any other time keeps its meaning.
                if matches!(out[j].tag, Tag::When(Rel::At, _)) {
                    out[j].tag = Tag::Cue(Cue::Filler);
                }
                let text = format!("{} {} ({t})", out[k].text, out[k + 1].text);
                out.splice(
                    k..k + 2,
                    [Item {
                        tag: Tag::When(rel, t),
                        text,
                    }],
                );
            }
        }
        k += 1;
    }
    // Time words without a number: "from" may still be part of a noun phrase ("tasks from
    // the red assembly"); the others mean nothing then ("done by robot1").
    for it in &mut out {
        match it.cue() {
            Some(Cue::Time(Rel::From)) => it.tag = Tag::Cue(Cue::Np),
            Some(Cue::Time(_) | Cue::Marker(_) | Cue::To | Cue::TimeFiller) => {
                it.tag = Tag::Cue(Cue::Filler)
            }
            _ => {}
        }
    }
    out
}

/// Clause boundaries: punctuation and conjunctions.
fn is_boundary(it: &Item) -> bool {
    it.tag == Tag::Punct || it.cue() == Some(Cue::Conj)
}

/// Whether a piece of a sentence says a kind: a kind cue, a time, or a complete ordering.
fn has_signal(clause: &[Item]) -> bool {
    clause.iter().any(|it| {
        matches!(
            it.tag,
            Tag::Cue(Cue::Kind(..)) | Tag::When(..) | Tag::Window(..)
        )
    }) || !orderings(clause).is_empty()
}

/// Split into clauses; pieces without a kind signal join their neighbour.
fn clauses(items: &[Item]) -> Vec<Vec<Item>> {
    let mut pieces: Vec<Vec<Item>> = vec![Vec::new()];
    for it in items {
        if is_boundary(it) && pieces.last().is_some_and(|p| !p.is_empty()) {
            pieces.push(Vec::new());
        }
        if let Some(p) = pieces.last_mut() {
            p.push(it.clone());
        }
    }
    let mut merged: Vec<Vec<Item>> = Vec::new();
    let mut pending: Vec<Item> = Vec::new();
    for piece in pieces {
        if has_signal(&piece) {
            let mut clause = std::mem::take(&mut pending);
            clause.extend(piece);
            merged.push(clause);
        } else if let Some(last) = merged.last_mut() {
            last.extend(piece);
        } else {
            pending.extend(piece);
        }
    }
    if !pending.is_empty() {
        merged.push(pending);
    }
    merged
}

/// One complete ordering in a clause: the mentions (indices into the clause) of the tasks
/// that come first and of those that come second.
struct Ordering {
    first: Vec<usize>,
    second: Vec<usize>,
    word: String,
}

/// The complete orderings of a clause: an ordering word with tasks on both sides ("A before
/// B", "B after A"), or opening the clause with its own tasks and the main clause's ("after
/// A, B"). A negation turns them round ("don't do B before A"), except "until", which
/// expects one ("don't start B until A is done").
fn orderings(clause: &[Item]) -> Vec<Ordering> {
    let mentions: Vec<usize> = (0..clause.len())
        .filter(|&k| clause[k].is_mention())
        .collect();
    let neg = clause
        .iter()
        .any(|it| matches!(it.cue(), Some(Cue::Neg | Cue::HardNeg)));
    let mut out = Vec::new();
    for (p, it) in clause.iter().enumerate() {
        let Some(Cue::Order { dir, sub, time }) = it.cue() else {
            continue;
        };
        let before: Vec<usize> = mentions.iter().copied().filter(|&m| m < p).collect();
        let after: Vec<usize> = mentions.iter().copied().filter(|&m| m > p).collect();
        let (left, right) = if before.is_empty() && sub {
            let boundary = (p + 1..clause.len())
                .find(|&k| is_boundary(&clause[k]) && after.iter().any(|&m| m > k));
            let operand: Vec<usize> = match boundary {
                Some(k) => after.iter().copied().filter(|&m| m < k).collect(),
                None => first_run(clause, &after),
            };
            let main: Vec<usize> = after
                .iter()
                .copied()
                .filter(|m| !operand.contains(m))
                .collect();
            (main, operand)
        } else {
            (before, after)
        };
        if left.is_empty() || right.is_empty() {
            continue;
        }
        let forward = (dir == Dir::Forward) != (neg && time != Some(Rel::Until));
        let (first, second) = if forward {
            (left, right)
        } else {
            (right, left)
        };
        out.push(Ordering {
            first,
            second,
            word: it.text.clone(),
        });
    }
    out
}

/// A chain of orderings of one direction, "A then B then C" or "C after B after A": the task
/// mentions between consecutive ordering words, each group before the next.
fn chain(clause: &[Item]) -> Option<Vec<Ordering>> {
    let words: Vec<(usize, Dir, Option<Rel>)> = clause
        .iter()
        .enumerate()
        .filter_map(|(p, it)| match it.cue() {
            Some(Cue::Order { dir, time, .. }) => Some((p, dir, time)),
            _ => None,
        })
        .collect();
    let dir = words.first()?.1;
    if words.len() < 2 || words.iter().any(|w| w.1 != dir) {
        return None;
    }
    let mut bounds: Vec<usize> = vec![0];
    bounds.extend(words.iter().map(|w| w.0));
    bounds.push(clause.len());
    let groups: Vec<Vec<usize>> = bounds
        .windows(2)
        .map(|w| (w[0]..w[1]).filter(|&k| clause[k].is_mention()).collect())
        .collect();
    if groups.iter().any(Vec::is_empty) {
        return None;
    }
    let neg = clause
        .iter()
        .any(|it| matches!(it.cue(), Some(Cue::Neg | Cue::HardNeg)));
    let until = words.iter().any(|w| w.2 == Some(Rel::Until));
    let forward = (dir == Dir::Forward) != (neg && !until);
    Some(
        groups
            .windows(2)
            .zip(&words)
            .map(|(g, w)| {
                let (first, second) = if forward {
                    (g[0].clone(), g[1].clone())
                } else {
                    (g[1].clone(), g[0].clone())
                };
                Ordering {
                    first,
                    second,
                    word: clause[w.0].text.clone(),
                }
            })
            .collect(),
    )
}

/// The first noun phrase among `mentions`: mentions with only noun-phrase words between them.
fn first_run(clause: &[Item], mentions: &[usize]) -> Vec<usize> {
    let mut run: Vec<usize> = Vec::new();
    for &m in mentions {
        if let Some(&last) = run.last() {
            if !clause[last + 1..m]
                .iter()
                .all(|it| it.cue() == Some(Cue::Np))
            {
                break;
            }
        }
        run.push(m);
    }
    run
}

/// How strongly a clause is meant.
#[derive(Clone, Debug, Default)]
struct Modality {
    /// A must-word.
    hard: Option<String>,
    /// A soft word that rules out a hard reading ("if possible").
    soft: Option<String>,
    /// A polite soft word ("would like"): soft unless a must-word says otherwise.
    polite: bool,
    /// An intensity word's weight.
    strength: Option<(i64, String)>,
    /// An explicit weight.
    weight: Option<i64>,
}

impl Modality {
    fn of(clause: &[Item]) -> Modality {
        let mut m = Modality::default();
        for it in clause {
            match (&it.tag, it.cue()) {
                (_, Some(Cue::Hard | Cue::HardNeg)) => {
                    m.hard.get_or_insert_with(|| it.text.clone());
                }
                (_, Some(Cue::Soft(true))) => {
                    m.soft.get_or_insert_with(|| it.text.clone());
                }
                (_, Some(Cue::Soft(false))) => m.polite = true,
                (_, Some(Cue::Strength(w))) if m.strength.as_ref().is_none_or(|(s, _)| w > *s) => {
                    m.strength = Some((w, it.text.clone()));
                }
                (Tag::Weight(w), _) => m.weight = Some(*w),
                _ => {}
            }
        }
        m
    }

    fn any(&self) -> bool {
        self.hard.is_some()
            || self.soft.is_some()
            || self.polite
            || self.strength.is_some()
            || self.weight.is_some()
    }

    /// Later clauses without strength words of their own take the latest ones said.
    fn absorb(&mut self, own: &Modality) {
        if own.any() {
            *self = own.clone();
        }
    }
}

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
        (_, Some(Cue::Unavail)) => format!("unavailable (\"{q}\")"),
        (_, Some(Cue::Hard)) => format!("hard (\"{q}\")"),
        (_, Some(Cue::Soft(_))) => format!("soft (\"{q}\")"),
        (_, Some(Cue::Strength(w))) => format!("weight {w} (\"{q}\")"),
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

/// Reads the clauses of one sentence.
struct Reader<'a> {
    sentence: &'a str,
    lexicon: &'a Lexicon,
    recognised: Vec<String>,
    unknown: Vec<String>,
}

impl Reader<'_> {
    /// The error for this sentence.
    fn fail(&self, reason: impl Into<String>) -> TranslateError {
        TranslateError::NotUnderstood {
            sentence: self.sentence.trim().to_string(),
            reason: reason.into(),
            recognised: self.recognised.clone(),
        }
    }

    /// "; words not understood: …", or nothing.
    fn unknown_suffix(&self) -> String {
        if self.unknown.is_empty() {
            String::new()
        } else {
            format!("; words not understood: {}", self.unknown.join(", "))
        }
    }

    /// Numbers and hours that no rule used are errors, never dropped; so is an unknown word
    /// inside a task description ("the heavy tasks", "the final inspection tasks"), which
    /// would otherwise widen the set silently.
    fn check_leftovers(&self, items: &[Item]) -> Result<(), TranslateError> {
        for (k, it) in items.iter().enumerate() {
            let next = items.get(k + 1);
            let task_noun = next.is_some_and(|n| {
                n.cue() == Some(Cue::Np)
                    && TASK_NOUNS.contains(&stem(&n.text.to_lowercase()).as_str())
            });
            if it.tag == Tag::Unknown
                && (task_noun || next.is_some_and(|n| matches!(n.tag, Tag::Task(_))))
            {
                return Err(self.fail(format!(
                    "unknown word \"{}\" in a task description; the tasks can be named by {}",
                    it.text,
                    self.lexicon.selectable()
                )));
            }
            match (&it.tag, it.cue()) {
                (Tag::BadNumber, _) => {
                    return Err(self.fail(format!(
                        "could not read the number \"{}\" (times are whole numbers in the \
                         instance's time units)",
                        it.text
                    )))
                }
                (_, Some(Cue::Hours)) => {
                    return Err(self.fail(format!(
                        "times are whole numbers in the instance's time units; hours and clock \
                         times (\"{}\") are not converted",
                        it.text
                    )))
                }
                (Tag::Number(n), _) => {
                    return Err(self.fail(format!(
                        "the number {n} is not attached to anything (say \"by {n}\", \"not \
                         before {n}\", \"between {n} and …\" or \"weight {n}\")"
                    )))
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// The preference of one clause (several for a chain of orderings).
    fn clause(
        &self,
        clause: &[Item],
        inherited: Option<&Selector>,
        modality: &Modality,
    ) -> Result<Vec<Preference>, TranslateError> {
        let has = |f: fn(Cue) -> bool| clause.iter().any(|it| it.cue().is_some_and(f));
        let neg = has(|c| matches!(c, Cue::Neg | Cue::HardNeg));
        // "keep my afternoon free after 200" blocks the time; "I'm free after 200" would
        // mean the opposite, so "free" without "keep"/"leave" before it is not read.
        let mut kept_free = false;
        for (k, it) in clause.iter().enumerate() {
            if it.cue() == Some(Cue::Free) {
                if !clause[..k].iter().any(|x| x.cue() == Some(Cue::Keep)) {
                    return Err(self.fail(
                        "\"free\" can mean available or blocked; say \"keep … free\", \"busy\" \
                         or \"not available\" for a blocked time, or \"available from …\"",
                    ));
                }
                kept_free = true;
            }
        }
        let negative = neg || kept_free || has(|c| c == Cue::Unavail);
        let start = has(|c| c == Cue::StartVerb);
        // "delay the low-stock tasks until 120": a late verb with "until" is a release time.
        let delay = clause
            .iter()
            .any(|it| it.cue() == Some(Cue::Kind(Kind::Late, false)));
        let delay_until = delay
            && clause
                .iter()
                .any(|it| matches!(it.tag, Tag::When(Rel::Until, _)));

        let mut orderings = orderings(clause);
        if orderings.len() > 1 {
            // "red, then green, then blue": a chain; anything else is not read.
            orderings = chain(clause).ok_or_else(|| {
                let words: Vec<String> = orderings
                    .iter()
                    .map(|o| format!("\"{}\"", o.word))
                    .collect();
                self.fail(format!(
                    "more than one ordering in one clause ({}) that do not form a chain \
                     (\"A then B then C\"); give one ordering per clause",
                    words.join(", ")
                ))
            })?;
        }
        // (kind, evidence), and the times and window said.
        let mut kinds: Vec<(Kind, String)> = Vec::new();
        let mut times: Vec<i64> = Vec::new();
        let mut window: Option<(i64, i64)> = None;
        for it in clause {
            match (&it.tag, it.cue()) {
                // "first … then": the ordering absorbs "first"
                (_, Some(Cue::Kind(k, absorbed))) if !absorbed || orderings.is_empty() => {
                    kinds.push((k, it.text.clone()));
                }
                (&Tag::When(rel, t), _) => {
                    let negative = negative || (delay_until && rel == Rel::Until);
                    kinds.push((
                        self.time_kind(rel, t, negative, start, &it.text)?,
                        it.text.clone(),
                    ));
                    times.push(t);
                }
                (&Tag::Window(a, b), _) => {
                    if !negative {
                        return Err(self.fail(format!(
                            "a time window [{a}, {b}) but no word saying the tasks should stay \
                             out of it (say \"not between {a} and {b}\", or \"busy\", \"away\", \
                             \"on a break\")"
                        )));
                    }
                    if a >= b {
                        return Err(self.fail(format!(
                            "the window [{a}, {b}) is empty: the first time must be the smaller"
                        )));
                    }
                    if window.is_some_and(|w| w != (a, b)) {
                        return Err(self.fail("two different windows in one clause"));
                    }
                    window = Some((a, b));
                    kinds.push((Kind::Avoid, it.text.clone()));
                }
                _ => {}
            }
        }
        if let Some(o) = orderings.first() {
            kinds.push((Kind::Precede, o.word.clone()));
        }
        let mut distinct: Vec<(Kind, String)> = Vec::new();
        for (k, e) in kinds {
            if !distinct.iter().any(|(d, _)| *d == k) {
                distinct.push((k, e));
            }
        }
        // "postpone the low-stock tasks until 120": the delay is the release time.
        if distinct.len() == 2
            && distinct.iter().any(|(k, _)| *k == Kind::Late)
            && distinct.iter().any(|(k, _)| *k == Kind::Release)
        {
            distinct.retain(|(k, _)| *k == Kind::Release);
        }
        let kind = match distinct.as_slice() {
            [] => return Err(self.fail(self.no_kind_reason(clause))),
            [(k, _)] => *k,
            [(a, ea), (b, eb), ..] => {
                return Err(self.fail(format!(
                    "two kinds of preference in one clause: {a} (\"{ea}\") and {b} (\"{eb}\"); \
                     say each in its own clause, joined by \"and\""
                )))
            }
        };
        if neg && matches!(kind, Kind::Early | Kind::Late | Kind::Group) {
            return Err(self.fail(format!(
                "a negated {kind} preference is not supported; say what should happen instead"
            )));
        }
        times.dedup();
        if times.len() > 1 {
            return Err(self.fail(format!(
                "several times ({}) for one {kind} preference",
                times
                    .iter()
                    .map(ToString::to_string)
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }

        let all: Vec<usize> = (0..clause.len())
            .filter(|&k| clause[k].is_mention())
            .collect();
        let tasks = || -> Result<Selector, TranslateError> {
            match self.task_set(clause, &all)? {
                Some(s) => Ok(s),
                None => inherited.cloned().ok_or_else(|| {
                    self.fail(format!(
                        "no tasks named{}; the tasks can be named by {}",
                        self.unknown_suffix(),
                        self.lexicon.selectable()
                    ))
                }),
            }
        };
        let time = times.first().copied().unwrap_or_default();
        let template = match kind {
            Kind::Precede => None,
            Kind::Early => Some(Template::Early(tasks()?)),
            Kind::Late => Some(Template::Late(tasks()?)),
            Kind::Group => Some(Template::Group(tasks()?)),
            Kind::Deadline => Some(Template::Deadline {
                tasks: tasks()?,
                time,
            }),
            Kind::Release => Some(Template::Release {
                tasks: tasks()?,
                time,
            }),
            Kind::Avoid => {
                let (from, to) = window.unwrap_or_default();
                Some(Template::Avoid {
                    tasks: tasks()?,
                    from,
                    to,
                })
            }
        };
        let templates = match template {
            Some(t) => vec![t],
            None => {
                let mut v = Vec::new();
                for o in &orderings {
                    let side = |m: &[usize]| {
                        self.task_set(clause, m)?.ok_or_else(|| {
                            self.fail(format!("\"{}\" needs tasks on both sides", o.word))
                        })
                    };
                    let (before, after) = (side(&o.first)?, side(&o.second)?);
                    if before == after {
                        return Err(self.fail(format!(
                            "the same tasks ({}) on both sides of \"{}\"",
                            describe_selector(&before),
                            o.word
                        )));
                    }
                    v.push(Template::Precede { before, after });
                }
                v
            }
        };

        if let (Some(h), Some(s)) = (&modality.hard, &modality.soft) {
            return Err(self.fail(format!(
                "both hard (\"{h}\") and soft (\"{s}\"): say one of them"
            )));
        }
        let weight = modality
            .weight
            .or(modality.strength.as_ref().map(|(w, _)| *w))
            .unwrap_or(1);
        if weight <= 0 {
            return Err(crate::PrefError::BadWeight(weight).into());
        }
        Ok(templates
            .into_iter()
            .map(|template| Preference {
                hard: modality.hard.is_some() && template.can_be_hard(),
                template,
                weight,
                origin: self.sentence.trim().to_string(),
            })
            .collect())
    }

    /// The kind a time word gives, read with the clause's negation and start verbs.
    fn time_kind(
        &self,
        rel: Rel,
        t: i64,
        negative: bool,
        start: bool,
        text: &str,
    ) -> Result<Kind, TranslateError> {
        Ok(match rel {
            Rel::Before if negative => Kind::Release,
            Rel::Before if start => {
                return Err(self.fail(format!(
                    "a latest start (\"start … {text}\") is not supported: say \"finish by {t}\" \
                     or \"not before {t}\""
                )))
            }
            Rel::Before | Rel::Deadline => Kind::Deadline,
            Rel::After | Rel::From if negative => Kind::Deadline,
            Rel::After | Rel::From | Rel::NotBefore => Kind::Release,
            Rel::Until if negative => Kind::Release,
            Rel::At if start && !negative => Kind::Release,
            Rel::Until | Rel::At | Rel::Between => {
                return Err(self.fail(format!(
                    "\"{text}\" is neither a deadline nor a release time: say \"by {t}\" or \
                     \"not before {t}\""
                )))
            }
        })
    }

    /// Why a clause has no kind.
    fn no_kind_reason(&self, clause: &[Item]) -> String {
        let suffix = self.unknown_suffix();
        if let Some(o) = clause
            .iter()
            .find(|it| matches!(it.cue(), Some(Cue::Order { .. })))
        {
            return format!(
                "\"{}\" needs tasks on both sides (e.g. \"the green tasks before the blue \
                 tasks\"){suffix}",
                o.text
            );
        }
        if let Some(u) = clause.iter().find(|it| it.cue() == Some(Cue::Unavail)) {
            return format!(
                "\"{}\" needs a time window (e.g. \"between 100 and 120\"){suffix}",
                u.text
            );
        }
        let tasks = if clause.iter().any(Item::is_mention) {
            ""
        } else {
            " and no tasks"
        };
        format!(
            "no kind of preference recognised (such as \"as soon as possible\", \"later\", \
             \"together\", \"<tasks> before <tasks>\", \"not between 100 and 120\", \"by time \
             150\", \"not before 60\"){tasks}{suffix}"
        )
    }

    /// The task set named by the mentions `indices` of a clause; `None` when none is named.
    fn task_set(
        &self,
        clause: &[Item],
        indices: &[usize],
    ) -> Result<Option<Selector>, TranslateError> {
        let mut parts: Vec<(Selector, &str)> = Vec::new();
        let mut speaker: Option<&str> = None;
        let mut everything: Option<&str> = None;
        for &k in indices {
            let it = &clause[k];
            match (&it.tag, it.cue()) {
                (Tag::Task(s), _) => parts.push((s.clone(), &it.text)),
                (_, Some(Cue::Speaker)) => speaker = Some(&it.text),
                (_, Some(Cue::Everything)) => everything = Some(&it.text),
                (Tag::FeatureName(f), _) => {
                    return Err(self.fail(self.feature_without_value(clause, k, f)))
                }
                (Tag::Ambiguous(msg), _) => {
                    return Err(self.fail(format!("\"{}\" is ambiguous: {msg}", it.text)))
                }
                _ => {}
            }
        }
        // "the red and the green tasks": a union, which a selector cannot say.
        let named: Vec<usize> = indices
            .iter()
            .copied()
            .filter(|&k| matches!(clause[k].tag, Tag::Task(_)))
            .collect();
        if let (Some(&lo), Some(&hi)) = (named.first(), named.last()) {
            if let Some(c) = clause[lo..hi].iter().find(|it| it.cue() == Some(Cue::Conj)) {
                return Err(self.fail(format!(
                    "several task sets joined by \"{}\": a preference is about one set (give \
                     one preference per set; a combination such as \"robot2's red tasks\" is \
                     said without \"and\")",
                    c.text
                )));
            }
        }
        if parts.is_empty() {
            if let Some(w) = speaker {
                return self.human(w).map(Some);
            }
            if let Some(w) = everything {
                return Err(self.fail(format!(
                    "\"{w}\": a preference about every task is not supported; tasks are \
                     selected by {}",
                    self.lexicon.selectable()
                )));
            }
            return Ok(None);
        }
        for (k, (a, ta)) in parts.iter().enumerate() {
            for (b, tb) in &parts[k + 1..] {
                let clash = match (a, b) {
                    (
                        Selector::Feature { name: x, value: u },
                        Selector::Feature { name: y, value: v },
                    ) => x == y && u != v,
                    (Selector::Agent(x), Selector::Agent(y)) => x != y,
                    _ => false,
                };
                if clash {
                    return Err(self.fail(format!(
                        "\"{ta}\" ({}) and \"{tb}\" ({}) in one task set: no task has both",
                        describe_selector(a),
                        describe_selector(b)
                    )));
                }
            }
        }
        Ok(Some(canonical(Selector::All(
            parts.into_iter().map(|(s, _)| s).collect(),
        ))))
    }

    /// The speaker's agent: the one human agent.
    fn human(&self, word: &str) -> Result<Selector, TranslateError> {
        match self.lexicon.humans.as_slice() {
            [one] => Ok(Selector::Agent(one.clone())),
            humans => Err(self.fail(format!(
                "\"{word}\" means the human agent, but the problem has {} human agents{}; name \
                 the agent (the agents are {})",
                humans.len(),
                if humans.is_empty() {
                    String::new()
                } else {
                    format!(" ({})", humans.join(", "))
                },
                self.lexicon.agents.join(", ")
            ))),
        }
    }

    /// The message for a feature name said without a value ("the purple assembly").
    fn feature_without_value(&self, clause: &[Item], k: usize, f: &str) -> String {
        let known = self
            .lexicon
            .feature(f)
            .map(FeatureInfo::value_list)
            .unwrap_or_default();
        fn unknown_neighbour(
            clause: &[Item],
            mut range: impl Iterator<Item = usize>,
        ) -> Option<usize> {
            range
                .find(|&j| !is_link(&clause[j]))
                .filter(|&j| clause[j].tag == Tag::Unknown)
        }
        let word = unknown_neighbour(clause, (0..k).rev())
            .or_else(|| unknown_neighbour(clause, k + 1..clause.len()));
        match word {
            Some(j) => format!(
                "unknown {f} \"{}\"; the known {f} values are: {known}",
                clause[j].text
            ),
            None => format!(
                "\"{}\" names the feature {f} but not which value; the known {f} values are: \
                 {known}",
                clause[k].text
            ),
        }
    }
}
