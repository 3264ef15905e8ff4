//! The phrase passes: values (a feature name with its value, "weight 3") and times
//! (windows, time words with their numbers).

use prefsched_model::FeatureValue;

use super::super::lexicon::{Cue, FeatureInfo, Item, Lexicon, Rel, Tag};
use super::clauses::*;
use crate::Selector;

/// Words that link a feature name to its value ("assembly of red", "priority is 2").
pub(super) fn is_link(it: &Item) -> bool {
    matches!(
        it.text.to_lowercase().as_str(),
        "of" | "is" | "the" | "equal" | "equals" | "equal to" | ":"
    )
}

/// Join the texts of some items.
pub(super) fn join(items: &[Item]) -> String {
    let v: Vec<&str> = items.iter().map(|i| i.text.as_str()).collect();
    v.join(" ")
}

/// The value pass: integer values and weights with their numbers, feature names absorbed by
/// an adjacent value of theirs, "the red one".
pub(super) fn attach_values(items: Vec<Item>, lexicon: &Lexicon) -> Vec<Item> {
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
        // "10 times as important", "4 times more important", "3 x as important": a relative
        // importance of that many times, as "three times as important" is (the number was
        // left unattached and the sentence refused, or only "important" was heard).
        if let Tag::Number(n) = it.tag {
            let word = |k: usize| items.get(i + k).map(|x| x.text.to_lowercase());
            let times = matches!(word(1).as_deref(), Some("times" | "x"));
            let compare = matches!(word(2).as_deref(), Some("as" | "more"));
            let what = matches!(word(3).as_deref(), Some("important" | "much"));
            if times && compare && what && n >= 1 {
                out.push(Item {
                    tag: Tag::Cue(Cue::Times(n)),
                    text: join(&items[i..=i + 3]),
                });
                i += 4;
                continue;
            }
        }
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
pub(super) fn attach_times(items: Vec<Item>) -> Vec<Item> {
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
