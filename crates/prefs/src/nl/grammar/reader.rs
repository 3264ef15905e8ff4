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
    /// Whether a window without a negation in `clause` may be read as where its tasks run
    /// (a release and a deadline). Only when nothing else could change that: no word of the
    /// sentence keeps tasks out of a time (an elided "busy"), no start or arrival verb ("start
    /// red between 100 and 200" is a latest start, which no preference says), and no word of
    /// the clause left unknown ("on vacation from 0 to 50", "recharging between 100 and 120"
    /// say the opposite in words the lexicon lacks).
    fn may_run_within(&self, clause: &[Item], start: bool) -> bool {
        !self.keeps_out
            && !start
            && !clause
                .iter()
                .any(|it| matches!(content(it), Some(Content::Unknown)))
    }

    /// The error for this sentence.
    pub(super) fn fail(&self, reason: impl Into<String>) -> TranslateError {
        TranslateError::NotUnderstood {
            sentence: self.sentence.trim().to_string(),
            reason: reason.into(),
            recognised: self.recognised.clone(),
        }
    }

    /// "; words not understood: …", or nothing.
    pub(super) fn unknown_suffix(&self) -> String {
        if self.unknown.is_empty() {
            String::new()
        } else {
            format!("; words not understood: {}", self.unknown.join(", "))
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
                (&Tag::Window(a, b), _) if !negative && !self.may_run_within(clause, start) => {
                    return Err(self.fail(format!(
                        "a time window from {a} to {b} but no word saying whether the tasks \
                         stay out of it or only run in it (say \"not between {a} and {b}\", \
                         \"busy\", \"away\", \"on a break\", or \"do … between {a} and \
                         {b}\" with nothing else in that part)"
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
            && within.is_none()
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
        let templates = match (template, within) {
            (Some(Template::Release { tasks, .. }), Some((from, to))) => {
                if !times.is_empty() {
                    return Err(self.fail(format!(
                        "a time ({}) beside the window from {from} to {to}: say one of them",
                        times[0]
                    )));
                }
                vec![
                    Template::Release {
                        tasks: tasks.clone(),
                        time: from,
                    },
                    Template::Deadline { tasks, time: to },
                ]
            }
            (Some(t), _) => vec![t],
            (None, _) => {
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
                    "\"{w}\": a preference about every task is not supported (finishing \
                     everything early is the makespan, which every plan already keeps within \
                     the bound: a smaller α makes the bound tighter); tasks are selected by {}",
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
