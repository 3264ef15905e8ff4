//! The checks of a whole sentence before its clauses are read: what a preference cannot say
//! anywhere in it (an exception, "the rest", a choice, indifference, a correction, a question),
//! and numbers or words that no rule used.

use super::super::lexicon::{Cue, Item, Tag};
use super::super::token::stem;
use super::super::TranslateError;
use super::clauses::*;
use super::phrases::*;
use super::reader::Reader;
use super::*;

impl Reader<'_> {
    /// Numbers and hours that no rule used are errors, never dropped; so is an unknown word
    /// inside a task description ("the heavy tasks", "the final inspection tasks"), which
    /// would otherwise widen the set silently.
    pub(super) fn check_leftovers(&self, items: &[Item]) -> Result<(), TranslateError> {
        for (k, it) in items.iter().enumerate() {
            let next = items.get(k + 1);
            let task_noun = next.is_some_and(|n| {
                n.cue() == Some(Cue::Np)
                    && TASK_NOUNS.contains(&stem(&n.text.to_lowercase()).as_str())
            });
            // "the red tasks that are heavy": a restriction said after the tasks.
            let word = |j: usize| items.get(j).map(|x| x.text.to_lowercase());
            let relative = k >= 3
                && matches!(word(k - 1).as_deref(), Some("are" | "is"))
                && matches!(word(k - 2).as_deref(), Some("that" | "which"))
                && (items[k - 3].is_mention()
                    || TASK_NOUNS.contains(&stem(&items[k - 3].text.to_lowercase()).as_str()));
            if it.tag == Tag::Unknown
                && (task_noun
                    || next.is_some_and(|n| matches!(n.tag, Tag::Task(_)))
                    || (relative && matches!(content(it), Some(Content::Unknown))))
            {
                return Err(self.fail(format!(
                    "unknown word \"{}\" in a task description; the tasks can be named by {}",
                    it.text,
                    self.lexicon.selectable()
                )));
            }
            // The word "weight" (past any linking words) before it: a number meant as a weight.
            let after_weight = items[..k]
                .iter()
                .rev()
                .find(|p| !is_link(p))
                .is_some_and(|p| p.cue() == Some(Cue::WeightWord));
            match (&it.tag, it.cue()) {
                (Tag::BadNumber, _) if after_weight => {
                    return Err(self.fail(format!(
                        "a weight must be a whole number from 1 to {}, got \"{}\"",
                        crate::MAX_WEIGHT,
                        it.text
                    )))
                }
                (Tag::BadNumber, _) if it.text.starts_with('-') => {
                    return Err(self.fail(format!(
                        "\"{}\" is before time 0, where every plan starts",
                        it.text
                    )))
                }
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

    /// What no clause can say, wherever it stands in the sentence: an exception ("everything
    /// except red"), the tasks not named ("red first and the rest later"), indifference ("it
    /// doesn't matter if …") and a choice between clauses ("red first or blue first"). Each
    /// would otherwise be read as its opposite, as the tasks of another clause, or as both.
    pub(super) fn check_sentence(
        &self,
        items: &[Item],
        clauses: &[Vec<Item>],
    ) -> Result<(), TranslateError> {
        let first_of = |cues: &[Cue]| {
            cues.iter().find_map(|&c| {
                items
                    .iter()
                    .find(|it| it.cue() == Some(c))
                    .map(|it| (c, it.text.as_str()))
            })
        };
        if let Some((cue, text)) =
            first_of(&[Cue::Except, Cue::Rest, Cue::Indifferent, Cue::Correction])
        {
            return Err(self.fail(self.refusal(cue, text)));
        }
        // "if red is late, do blue first", "…, but if it has to, fine": a condition on the
        // plan, not a preference (hedges such as "if possible", "if that's OK" are words of
        // their own).
        for clause in clauses {
            // "weight 3 weight 5": which one? Not the last silently.
            let mut weights: Vec<i64> = clause
                .iter()
                .filter_map(|it| match it.tag {
                    Tag::Weight(w) => Some(w),
                    _ => None,
                })
                .collect();
            weights.dedup();
            if let [a, b, ..] = weights[..] {
                return Err(self.fail(format!(
                    "two weights ({a} and {b}) for one preference; say one"
                )));
            }
            if let Some(w) = conditional_when(clause) {
                return Err(self.fail(format!(
                    "\"{} …\" is a condition on how the plan turns out, which a preference \
                     cannot hold (it holds in every plan); say what should happen",
                    w.text
                )));
            }
            let condition = clause.iter().find(|it| it.cue() == Some(Cue::Condition));
            let says = clause.iter().any(|it| {
                matches!(
                    it.tag,
                    Tag::Cue(Cue::Kind(..) | Cue::Order { .. }) | Tag::When(..) | Tag::Window(..)
                )
            });
            if let (Some(c), true) = (condition, says) {
                return Err(self.fail(format!(
                    "\"{}\": a condition is not supported (a preference holds in every plan); \
                     say what should happen",
                    c.text
                )));
            }
        }
        if let Some((cue, text)) = first_of(&[Cue::Quantity, Cue::Query]) {
            return Err(self.fail(self.refusal(cue, text)));
        }
        // Each sentence on its own: "Finish red first. Why is blue late?" holds a question,
        // which is not a wish ("blue late").
        if let Some(q) = sentences(self.sentence).find(|s| is_question(s)) {
            return Err(self.fail(format!(
                "{}a question about the plans, not a preference; say what should happen (\"do \
                 red before blue\"), or ask for it (\"could we do red first?\")",
                if q.trim() == self.sentence.trim() {
                    String::new()
                } else {
                    format!("\"{}\" is ", q.trim())
                }
            )));
        }
        // "Red first. No, blue first.": a later sentence that opens with "no" takes back
        // what came before.
        if let Some(no) = sentences(self.sentence).skip(1).find(|s| opens_with_no(s)) {
            return Err(self.fail(format!(
                "\"{}\" takes back what was said before it; say only what you want",
                no.trim()
            )));
        }
        for clause in clauses.iter().skip(1) {
            let first = clause.iter().find(|it| it.tag != Tag::Punct);
            if let Some(or) =
                first.filter(|it| it.cue() == Some(Cue::Conj) && it.text.eq_ignore_ascii_case("or"))
            {
                return Err(self.fail(format!(
                    "\"{}\" between two preferences is a choice, which a preference cannot \
                     say; say the one you want (or both, joined by \"and\")",
                    or.text
                )));
            }
        }
        Ok(())
    }

    /// Why a sentence holding `cue` (said as `text`) is refused ([`Reader::check_sentence`]).
    pub(super) fn refusal(&self, cue: Cue, text: &str) -> String {
        let named_by = self.lexicon.selectable();
        match cue {
            Cue::Except => format!(
                "\"{text}\": a set of tasks minus some is not supported; name the tasks the \
                 preference is about (they can be named by {named_by})"
            ),
            Cue::Rest => format!(
                "\"{text}\" means the tasks not named, which a preference cannot select; name \
                 them (the tasks can be named by {named_by})"
            ),
            Cue::Indifferent => format!(
                "\"{text}\": this says what is not wanted either way, or lifts a wish, so there \
                 is no preference to add; to drop one in force, remove it; otherwise say what \
                 should happen"
            ),
            Cue::Correction => {
                format!("\"{text}\": the sentence corrects itself; say only what you want")
            }
            Cue::Quantity => format!(
                "\"{text}\": a part of a set of tasks is not supported; name the tasks (they \
                 can be named by {named_by})"
            ),
            _ => format!(
                "\"{text}\" asks to be told something, which is not a preference; the plans \
                 shown and their charts say it"
            ),
        }
    }
}

/// Whether `sentence` is a question about the plans ("Is red before blue?", "Why is A
/// first?"), not a request ("Could we do red first?", "Is it possible to do red first?"): it
/// ends with "?" and opens with a question word or a verb asking about a state of affairs.
/// The sentences of a text, each with its end mark ("Red first." "Why is blue late?").
fn sentences(text: &str) -> impl Iterator<Item = &str> {
    text.split_inclusive(['.', '!', '?', '\n'])
        .filter(|s| s.chars().any(char::is_alphanumeric))
}

/// "No, blue first.", "Nope - …": a sentence that opens with a bare "no".
fn opens_with_no(sentence: &str) -> bool {
    let s = sentence.trim_start().to_lowercase();
    ["no", "nope", "nah"].iter().any(|w| {
        s.strip_prefix(w).is_some_and(|rest| {
            rest.trim_start()
                .starts_with([',', '!', ';', ':', '-', '–', '—'])
        })
    })
}

fn is_question(sentence: &str) -> bool {
    let s = sentence.trim();
    if !s.ends_with('?') {
        return false;
    }
    let words: Vec<String> = s
        .split(|c: char| !c.is_alphanumeric() && c != '\'')
        .filter(|w| !w.is_empty())
        .map(str::to_lowercase)
        .collect();
    let first = words.first().map_or("", String::as_str);
    let second = words.get(1).map_or("", String::as_str);
    match first {
        // "how about red first?", "what about …" suggest.
        "how" | "what" => second != "about",
        "why" | "which" | "where" | "who" | "whose" | "when" => true,
        "is" | "are" | "was" | "were" | "does" | "did" | "has" | "have" | "am" => {
            !matches!(second, "it" | "there")
        }
        _ => false,
    }
}
