//! Clauses: the sentence split at boundaries, orderings within a clause, and how strongly a
//! clause is meant.

use super::super::lexicon::{Cue, Dir, Item, Rel, Tag};
use crate::Selector;

/// Clause boundaries: punctuation and conjunctions.
pub(super) fn is_boundary(it: &Item) -> bool {
    it.tag == Tag::Punct || it.cue() == Some(Cue::Conj)
}

/// The piece of `clause` that holds item `p`: from the boundary before it (or the start) to
/// the next boundary (or the end), as a range of indices.
fn piece_of(clause: &[Item], p: usize) -> std::ops::Range<usize> {
    let start = (0..=p.min(clause.len().saturating_sub(1)))
        .rev()
        .find(|&k| is_boundary(&clause[k]))
        .unwrap_or(0);
    let end = (p + 1..clause.len())
        .find(|&k| is_boundary(&clause[k]))
        .unwrap_or(clause.len());
    start..end
}

/// Whether the word at `p` is negated: a negation in its own piece of the sentence (no
/// punctuation or conjunction between them), before or after it ("don't do B before A", "B
/// before A is not allowed"). A negation elsewhere negates something else: in "red before
/// blue, not after" or "if it's not too much trouble, red before blue" the "not" is not about
/// "before".
pub(super) fn negated(clause: &[Item], p: usize) -> bool {
    clause[piece_of(clause, p)]
        .iter()
        .any(|it| matches!(it.cue(), Some(Cue::Neg | Cue::HardNeg)))
}

/// "When blue is late, do red first": a clause opened by "when" (or "once", "as soon as")
/// whose own piece says how tasks lie ("is late", "comes first") is a condition on the plan,
/// not an ordering ("when red is done, do blue" is one: "done" says no kind). The word that
/// opens it, if so.
pub(super) fn conditional_when(clause: &[Item]) -> Option<&Item> {
    let p = clause.iter().position(|it| it.tag != Tag::Punct)?;
    let opener = &clause[p];
    let word = |w: &str| opener.text.eq_ignore_ascii_case(w);
    let opens = word("whenever")
        || (matches!(opener.cue(), Some(Cue::Order { sub: true, .. }))
            && ["when", "once", "as soon as"].iter().any(|w| word(w)));
    let piece = piece_of(clause, p);
    let says_how = clause[p + 1..piece.end]
        .iter()
        .any(|it| matches!(it.cue(), Some(Cue::Kind(..))));
    (opens && says_how).then_some(opener)
}

/// Whether the piece holding item `p` names tasks of its own.
pub(super) fn piece_has_tasks(clause: &[Item], p: usize) -> bool {
    clause[piece_of(clause, p)].iter().any(Item::is_mention)
}

/// Whether a piece of a sentence says a kind: a kind cue, a time, or a complete ordering. A
/// negated kind cue in a piece without tasks ("…, not later", "…, not last") is a contrast
/// with the clause before, not a clause of its own.
pub(super) fn has_signal(clause: &[Item]) -> bool {
    let mentions = clause.iter().any(Item::is_mention);
    clause.iter().enumerate().any(|(p, it)| match it.tag {
        Tag::Cue(Cue::Kind(..)) => mentions || !negated(clause, p),
        Tag::When(..) | Tag::Window(..) => true,
        _ => false,
    }) || !orderings(clause).is_empty()
}

/// Whether an item ends a sentence: nothing said before it carries past it.
fn ends_sentence(it: &Item) -> bool {
    it.tag == Tag::Punct && matches!(it.text.as_str(), "." | "!" | "?" | ";")
}

/// Split into clauses. Within a sentence, pieces without a kind signal join their neighbour
/// (the clause before, or the next at the start). A sentence without any signal joins the
/// clause before only when it names no tasks ("… Really important."): one that names tasks
/// ("Robot 2 is slow.", "If robot 2 breaks again I'll be annoyed;") says no preference and
/// would narrow another's set, so it is left out. A piece that tells what happened ("… was
/// damaged last week") is left out too. With no signal anywhere, everything is one clause,
/// whose reader says what is missing.
pub(super) fn clauses(items: &[Item]) -> Vec<Vec<Item>> {
    let mut pieces: Vec<Vec<Item>> = vec![Vec::new()];
    for it in items {
        if is_boundary(it) && pieces.last().is_some_and(|p| !p.is_empty()) {
            pieces.push(Vec::new());
        }
        if let Some(p) = pieces.last_mut() {
            p.push(it.clone());
        }
    }
    let narrative = |p: &[Item]| p.iter().any(|it| it.cue() == Some(Cue::Past));
    // Sentences: runs of pieces, a new one at each sentence end.
    let mut sentences: Vec<Vec<Vec<Item>>> = Vec::new();
    for piece in pieces {
        let opens = piece.first().is_some_and(ends_sentence) || sentences.is_empty();
        if opens {
            sentences.push(Vec::new());
        }
        if let Some(s) = sentences.last_mut() {
            s.push(piece);
        }
    }
    if !sentences
        .iter()
        .flatten()
        .any(|p| has_signal(p) && !narrative(p))
    {
        return vec![items.to_vec()];
    }
    let mut merged: Vec<Vec<Item>> = Vec::new();
    for sentence in sentences {
        let pieces: Vec<Vec<Item>> = sentence.into_iter().filter(|p| !narrative(p)).collect();
        if !pieces.iter().any(|p| has_signal(p)) {
            let names_tasks = pieces.iter().flatten().any(Item::is_mention);
            if let (false, Some(last)) = (names_tasks, merged.last_mut()) {
                last.extend(pieces.into_iter().flatten());
            }
            continue;
        }
        let mut pending: Vec<Item> = Vec::new();
        let first = merged.len();
        for piece in pieces {
            if has_signal(&piece) {
                let mut clause = std::mem::take(&mut pending);
                clause.extend(piece);
                merged.push(clause);
            } else if merged.len() > first {
                if let Some(last) = merged.last_mut() {
                    last.extend(piece);
                }
            } else {
                pending.extend(piece);
            }
        }
    }
    merged
}

/// One complete ordering in a clause: the mentions (indices into the clause) of the tasks
/// that come first and of those that come second.
pub(super) struct Ordering {
    pub(super) first: Vec<usize>,
    pub(super) second: Vec<usize>,
    pub(super) word: String,
}

/// The complete orderings of a clause: an ordering word with tasks on both sides ("A before
/// B", "B after A"), or opening the clause with its own tasks and the main clause's ("after
/// A, B"). A negation of the ordering word ([`negated`]) turns them round ("don't do B
/// before A"), except "until", which expects one ("don't start B until A is done").
pub(super) fn orderings(clause: &[Item]) -> Vec<Ordering> {
    let mentions: Vec<usize> = (0..clause.len())
        .filter(|&k| clause[k].is_mention())
        .collect();
    let mut out = Vec::new();
    for (p, it) in clause.iter().enumerate() {
        let Some(Cue::Order { dir, sub, time }) = it.cue() else {
            continue;
        };
        let before: Vec<usize> = mentions.iter().copied().filter(|&m| m < p).collect();
        let after: Vec<usize> = mentions.iter().copied().filter(|&m| m > p).collect();
        // "robot1: red then blue": when the ordering's own piece has tasks on both sides, the
        // tasks named in the pieces before it are a scope of both sides (robot1's red before
        // robot1's blue), not part of the first side only.
        let own = piece_of(clause, p);
        let mut scope: Vec<usize> = before.iter().copied().filter(|&m| m < own.start).collect();
        let mut left_here: Vec<usize> =
            before.iter().copied().filter(|&m| m >= own.start).collect();
        let right_here: Vec<usize> = after.iter().copied().filter(|&m| m < own.end).collect();
        // "robot1 should do red before blue", "Robot3 works on red before orange": an agent
        // that is the subject of the clause (it opens the piece and a word that is no task
        // follows it) does both sides, as with "robot1: red then blue". "robot1's red tasks
        // before blue" keeps it on the first side (the agent is part of a noun phrase).
        if scope.is_empty() {
            if let Some(&subject) = left_here.first() {
                let opens = (own.start..subject).all(|k| is_small(&clause[k]));
                let verb_follows = clause.get(subject + 1).is_some_and(|next| {
                    let modal = matches!(
                        next.tag,
                        Tag::Cue(Cue::Hard | Cue::Soft(_) | Cue::Strength(_))
                    );
                    (modal || is_small(next)) && next.text != "'s" && next.text != "'"
                });
                let others_after = right_here.iter().all(|&m| !is_agent(&clause[m]));
                if is_agent(&clause[subject])
                    && opens
                    && verb_follows
                    && left_here.len() > 1
                    && others_after
                {
                    scope = vec![subject];
                    left_here.remove(0);
                }
            }
        }
        if !scope.is_empty() && !left_here.is_empty() && !right_here.is_empty() {
            let neg = negated(clause, p);
            let forward = (dir == Dir::Forward) != (neg && time != Some(Rel::Until));
            let with_scope = |side: &[usize]| -> Vec<usize> {
                let mut v = scope.clone();
                v.extend_from_slice(side);
                v
            };
            let (first, second) = if forward {
                (with_scope(&left_here), with_scope(&right_here))
            } else {
                (with_scope(&right_here), with_scope(&left_here))
            };
            out.push(Ordering {
                first,
                second,
                word: it.text.clone(),
            });
            continue;
        }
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
        let neg = negated(clause, p);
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

/// Whether an item names an agent's tasks ("robot1", "the human"; not "I": the speaker's
/// "I do red before blue" stays as read).
fn is_agent(it: &Item) -> bool {
    matches!(&it.tag, Tag::Task(Selector::Agent(_)))
}

/// A word that carries no task, kind or time: a filler or a small noun-phrase word ("should",
/// "works", "on", "the").
fn is_small(it: &Item) -> bool {
    matches!(it.tag, Tag::Cue(Cue::Filler | Cue::Np) | Tag::Unknown)
}

/// A chain of orderings of one direction, "A then B then C" or "C after B after A": the task
/// mentions between consecutive ordering words, each group before the next.
pub(super) fn chain(clause: &[Item]) -> Option<Vec<Ordering>> {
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
    let neg = words.iter().any(|w| negated(clause, w.0));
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
pub(super) fn first_run(clause: &[Item], mentions: &[usize]) -> Vec<usize> {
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
pub(super) struct Modality {
    /// A must-word.
    pub(super) hard: Option<String>,
    /// A soft word that rules out a hard reading ("if possible").
    pub(super) soft: Option<String>,
    /// A polite soft word ("would like"): soft unless a must-word says otherwise.
    polite: bool,
    /// An intensity word's weight.
    pub(super) strength: Option<(i64, String)>,
    /// Whether `strength` is a relative importance ("twice as important"), which an
    /// intensity word in the same clause does not override.
    pub(super) relative: bool,
    /// An explicit weight.
    pub(super) weight: Option<i64>,
}

impl Modality {
    pub(super) fn of(clause: &[Item]) -> Modality {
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
                (_, Some(Cue::Strength(w)))
                    if !m.relative && m.strength.as_ref().is_none_or(|(s, _)| w > *s) =>
                {
                    m.strength = Some((w, it.text.clone()));
                }
                (_, Some(Cue::Times(w))) if !m.relative => {
                    m.strength = Some((w, it.text.clone()));
                    m.relative = true;
                }
                (Tag::Weight(w), _) => m.weight = Some(*w),
                _ => {}
            }
        }
        m
    }

    /// Whether the clause says hard or soft (a must-word, a soft or a polite word).
    fn says_hardness(&self) -> bool {
        self.hard.is_some() || self.soft.is_some() || self.polite
    }

    /// The modality a clause is read with: its own, and hard or soft as `carried` says when
    /// it says neither ("I must have orange by 150 and red by 200": both hard). Weights do not
    /// carry: "really" or "weight 3" is about the clause it is in ("it's really important that
    /// red finishes early, and blue can wait": blue keeps weight 1).
    pub(super) fn with_carried(&self, carried: &Modality) -> Modality {
        let mut m = self.clone();
        if !self.says_hardness() {
            m.hard.clone_from(&carried.hard);
            m.soft.clone_from(&carried.soft);
            m.polite = carried.polite;
        }
        m
    }

    /// What later clauses of the same sentence take over: the latest hard or soft said.
    pub(super) fn absorb(&mut self, own: &Modality) {
        if own.says_hardness() {
            *self = Modality {
                hard: own.hard.clone(),
                soft: own.soft.clone(),
                polite: own.polite,
                ..Modality::default()
            };
        }
    }
}

/// Whether a clause opens a new sentence (it starts after ".", "!", "?" or ";"): nothing said
/// before it carries into it.
pub(super) fn opens_sentence(clause: &[Item]) -> bool {
    clause.first().is_some_and(ends_sentence)
}
