//! The meaning of a clause: its kind, its task sets, and the errors that say what was
//! recognised.

use super::super::lexicon::{describe_selector, Cue, FeatureInfo, Item, Kind, Lexicon, Rel, Tag};
use super::super::token::stem;
use super::super::{canonical, TranslateError};
use super::clauses::*;
use super::phrases::*;
use super::*;
use crate::{Preference, Selector, Template};

/// Reads the clauses of one sentence.
pub(super) struct Reader<'a> {
    pub(super) sentence: &'a str,
    pub(super) lexicon: &'a Lexicon,
    pub(super) recognised: Vec<String>,
    pub(super) unknown: Vec<String>,
    /// Whether the sentence says anywhere that tasks stay out of a time (a negation, "busy",
    /// "a break", "keep … free"): then a window in a clause without such a word of its own
    /// may be that one's elided ("Alice is busy from 0 to 5 and Bob from 10 to 15"), so it
    /// is not read as where tasks run.
    pub(super) keeps_out: bool,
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
    fn refusal(&self, cue: Cue, text: &str) -> String {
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

    /// The preference of one clause (several for a chain of orderings), each with what its
    /// echo should add about how it was read.
    pub(super) fn clause(
        &self,
        clause: &[Item],
        inherited: Option<&Selector>,
        modality: &Modality,
    ) -> Result<Vec<(Preference, Option<String>)>, TranslateError> {
        let has = |f: fn(Cue) -> bool| clause.iter().any(|it| it.cue().is_some_and(f));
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
        // A negation counts where it stands (`negated`); an unavailability for the clause.
        let blocked = kept_free || has(|c| matches!(c, Cue::Unavail | Cue::Pause));
        let pause = clause.iter().find(|it| it.cue() == Some(Cue::Pause));
        let start = has(|c| c == Cue::StartVerb);
        let starts_tasks = clause.iter().any(|it| {
            it.cue() == Some(Cue::StartVerb)
                && it.text.split_whitespace().next().is_some_and(|w| {
                    ["start", "begin", "commenc", "kick"]
                        .contains(&stem(&w.to_lowercase()).as_str())
                })
        });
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
        // (kind, evidence, negated), and the times and window said; and the negated kind cues
        // of pieces without tasks of their own ("…, not later"), which may be a contrast.
        let mut kinds: Vec<(Kind, String, bool)> = Vec::new();
        let mut contrasts: Vec<(Kind, String)> = Vec::new();
        let mut times: Vec<i64> = Vec::new();
        let mut window: Option<(i64, i64)> = None;
        // A window said without a negation: the tasks run inside it ("do the paint tasks
        // between 10 and 15"), i.e. none starts before its start and every one ends by its
        // end: a release and a deadline.
        let mut within: Option<(i64, i64)> = None;
        for (p, it) in clause.iter().enumerate() {
            let negated_here = negated(clause, p);
            let negative = negated_here || blocked;
            match (&it.tag, it.cue()) {
                // "first … then": the ordering absorbs "first"
                (_, Some(Cue::Kind(k, absorbed))) if !absorbed || orderings.is_empty() => {
                    if negated_here && !piece_has_tasks(clause, p) {
                        contrasts.push((k, it.text.clone()));
                    } else {
                        kinds.push((k, it.text.clone(), negated_here));
                    }
                }
                (&Tag::When(rel, t), _) => {
                    if let Some(b) = pause.filter(|_| rel != Rel::Until) {
                        return Err(self.fail(format!(
                            "\"{}\" ends some time: say when it starts and ends (\"between {t} \
                             and …\") or until when (\"until {t}\")",
                            b.text
                        )));
                    }
                    let negative = negative || (delay_until && rel == Rel::Until);
                    kinds.push((
                        self.time_kind(rel, t, negative, start, starts_tasks, &it.text)?,
                        it.text.clone(),
                        false,
                    ));
                    times.push(t);
                }
                (&Tag::Window(a, b), _) if !negative && self.keeps_out => {
                    return Err(self.fail(format!(
                        "a time window from {a} to {b} without a word of its own saying whether \
                         its tasks stay out of it or run in it (say \"busy\" or \"not\" in \
                         that part, or say each wish in a sentence of its own)"
                    )));
                }
                (&Tag::Window(a, b), _) if !negative => {
                    if a >= b {
                        return Err(self.fail(format!(
                            "the window from {a} to {b} is empty: the first time must be the \
                             smaller"
                        )));
                    }
                    if within.is_some_and(|w| w != (a, b)) {
                        return Err(self.fail("two different windows in one clause"));
                    }
                    within = Some((a, b));
                    kinds.push((Kind::Release, it.text.clone(), false));
                }
                (&Tag::Window(a, b), _) => {
                    if a >= b {
                        return Err(self.fail(format!(
                            "the window [{a}, {b}) is empty: the first time must be the smaller"
                        )));
                    }
                    if window.is_some_and(|w| w != (a, b)) {
                        return Err(self.fail("two different windows in one clause"));
                    }
                    window = Some((a, b));
                    kinds.push((Kind::Avoid, it.text.clone(), false));
                }
                _ => {}
            }
        }
        if let Some(o) = orderings.first() {
            kinds.push((Kind::Precede, o.word.clone(), false));
        }
        // "finish red by 100, not later", "red first, not last": a negated cue without tasks
        // that names the opposite of what the clause says only stresses it; any other is a
        // negated preference of its own.
        for (k, e) in contrasts {
            let stressed = kinds.iter().any(|(c, _, n)| !n && opposite(*c, k));
            if !stressed {
                kinds.push((k, e, true));
            }
        }
        let negated_kinds: Vec<Kind> = kinds.iter().filter(|k| k.2).map(|k| k.0).collect();
        let mut distinct: Vec<(Kind, String)> = Vec::new();
        for (k, e, _) in kinds {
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
        if negated_kinds.contains(&kind) && matches!(kind, Kind::Early | Kind::Late | Kind::Group) {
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
                // A clause that names no tasks is about those of the clause before ("…, in one
                // go"), unless it holds words not understood: "red first and purple last" names
                // tasks that do not exist.
                None if clause
                    .iter()
                    .any(|it| matches!(content(it), Some(Content::Unknown))) =>
                {
                    Err(self.fail(format!(
                        "no tasks named{}; the tasks can be named by {}",
                        self.unknown_suffix(),
                        self.lexicon.selectable()
                    )))
                }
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
            Some(Template::Release { tasks, .. }) if within.is_some() => {
                let (from, to) = within.unwrap_or_default();
                vec![
                    Template::Release {
                        tasks: tasks.clone(),
                        time: from,
                    },
                    Template::Deadline { tasks, time: to },
                ]
            }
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
        if !crate::weight_ok(weight) {
            return Err(crate::PrefError::BadWeight(weight).into());
        }
        // A must-word on a kind that cannot be a rule is said back, not dropped in silence.
        let note = match &modality.hard {
            Some(h) if !templates.iter().all(Template::can_be_hard) => Some(format!(
                "(\"{h}\": a preference to be {kind} cannot be a rule, so it is weighed; say \
                 how much it matters, e.g. \"weight 5\")",
                kind = match kind {
                    Kind::Early => "early",
                    Kind::Late => "late",
                    _ => "together",
                }
            )),
            _ => None,
        };
        Ok(templates
            .into_iter()
            .map(|template| {
                (
                    Preference {
                        hard: modality.hard.is_some() && template.can_be_hard(),
                        template,
                        weight,
                        origin: self.sentence.trim().to_string(),
                    },
                    note.clone(),
                )
            })
            .collect())
    }

    /// The kind a time word gives, read with its negation and the clause's start verbs
    /// (`starts_tasks`: a verb of starting work, not of arriving or being available).
    fn time_kind(
        &self,
        rel: Rel,
        t: i64,
        negative: bool,
        start: bool,
        starts_tasks: bool,
        text: &str,
    ) -> Result<Kind, TranslateError> {
        let latest_start = || {
            self.fail(format!(
                "a latest start (\"start … {text}\") is not supported: say \"finish by {t}\" \
                 or \"not before {t}\""
            ))
        };
        Ok(match rel {
            Rel::Before if negative => Kind::Release,
            Rel::Before if start => return Err(latest_start()),
            // "no QC in the first 40", "nothing red within 50": none starts before then.
            Rel::Deadline if negative => Kind::Release,
            Rel::Before | Rel::Deadline => Kind::Deadline,
            // "never start red after 100" asks for a latest start, not "finish by 100".
            Rel::After | Rel::From if negative && starts_tasks => return Err(latest_start()),
            Rel::After | Rel::From if negative => Kind::Deadline,
            Rel::After | Rel::From | Rel::NotBefore => Kind::Release,
            Rel::Until if negative => Kind::Release,
            // "I'm only available until 200": the work ends by then.
            Rel::Until if start && !starts_tasks => Kind::Deadline,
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
        if let Some(u) = clause
            .iter()
            .find(|it| matches!(it.cue(), Some(Cue::Unavail | Cue::Pause)))
        {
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
        // "robot 1 and I": the speaker joined to another agent is a union too.
        if let Some(k) = indices
            .iter()
            .copied()
            .find(|&k| clause[k].cue() == Some(Cue::Speaker))
        {
            for &j in indices {
                if matches!(clause[j].tag, Tag::Task(Selector::Agent(_))) {
                    let (lo, hi) = (k.min(j), k.max(j));
                    if let Some(c) = clause[lo..hi].iter().find(|it| it.cue() == Some(Cue::Conj)) {
                        return Err(self.fail(format!(
                            "\"{}\" and \"{}\" joined by \"{}\": a preference is about one set \
                             (give one preference for each)",
                            clause[lo].text, clause[hi].text, c.text
                        )));
                    }
                }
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

/// Whether a negated kind `negated` only stresses a clause of kind `said`: "by 100, not
/// later", "first, not last", "after 100, not sooner".
fn opposite(said: Kind, negated: Kind) -> bool {
    matches!(
        (said, negated),
        (Kind::Early | Kind::Deadline, Kind::Late) | (Kind::Late | Kind::Release, Kind::Early)
    )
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
