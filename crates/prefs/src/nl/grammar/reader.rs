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
            if it.tag == Tag::Unknown
                && (task_noun || next.is_some_and(|n| matches!(n.tag, Tag::Task(_))))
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

    /// The preference of one clause (several for a chain of orderings).
    pub(super) fn clause(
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
        if !crate::weight_ok(weight) {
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
