//! The lexicon: phrases and what they mean, matched longest first.
//!
//! Two tables. The **fixed table** ([`CUES`]) holds the words of the language that do not
//! depend on the instance: kind cues ("as soon as possible", "delay", "together"), ordering
//! words ("before", "then", "after"), time words ("by", "not", "between", "from … on"),
//! strength words ("must", "if possible", "really") and the small words of noun phrases. The
//! **problem table** ([`Lexicon::new`]) is built from the instance: every feature name and
//! its words ("low_stock" → "low stock", "lowstock"), every string value alone and with its
//! feature name ("red", "red assembly", "assembly red"), every boolean feature by name
//! ("inspection tasks") and negated ("non-inspection", "without low stock"), every agent id
//! ("robot2", "robot 2", "robot two"), the words for the agent kinds ("the robot" when there is
//! one robot; "the person", "the operator", "my" for the single human agent), and the cell's
//! own words from the instance's `vocabulary` section (`Problem::vocabulary`): a feature's
//! phrases count as more names of it ("scarce parts" for low_stock, negated as "without
//! scarce parts"), a value's phrases as more words for that value ("crimson unit" for
//! assembly = red, also with the feature's names), multi-word phrases included.
//!
//! A phrase of the problem table wins a tie with the fixed table, so an instance whose values
//! happen to be common words still has them understood as values. A phrase with several
//! meanings in the problem (a value of two features, say) becomes [`Tag::Ambiguous`], never a
//! silent choice.

use prefsched_model::{AgentKind, FeatureValue, Problem};

use super::cues::CUES;
pub(crate) use super::items::{Cue, Dir, Item, Kind, Rel, Tag};
use super::token::{number_words, parse_number, stem, tokenise, Token};
use crate::Selector;

/// One word of a phrase: compared by stem, or exactly when the stem would confuse it with
/// another word ("required" is a must-word, "requires" part of a noun phrase).
#[derive(Clone, Debug, PartialEq, Eq)]
struct Word {
    stem: String,
    exact: Option<String>,
}

/// A phrase and its meaning.
#[derive(Clone, Debug)]
struct Entry {
    words: Vec<Word>,
    tag: Tag,
    /// Matches alone only when written as a capital letter inside the sentence (a value such
    /// as "A", which would otherwise be the article).
    capital: bool,
}

fn phrase(text: &str) -> Vec<Word> {
    text.split_whitespace()
        .map(|w| match w.strip_prefix('=') {
            Some(exact) => Word {
                stem: stem(exact),
                exact: Some(exact.to_string()),
            },
            None => Word {
                stem: stem(w),
                exact: None,
            },
        })
        .collect()
}

impl Entry {
    fn matches(&self, tokens: &[Token], i: usize) -> bool {
        let n = self.words.len();
        if i + n > tokens.len() {
            return false;
        }
        let words_match = self.words.iter().zip(&tokens[i..i + n]).all(|(w, t)| {
            !t.punct
                && match &w.exact {
                    Some(e) => &t.norm == e,
                    None => w.stem == t.stem,
                }
        });
        words_match && (!self.capital || letter_value(tokens, i))
    }

    /// Whether this entry is a time word ending in "at" ("done at", "finish at"): it is one
    /// only before a time ("done at 150"), so that "done at the end" is read as "at the end".
    fn needs_time_after(&self) -> bool {
        matches!(self.tag, Tag::Cue(Cue::Time(_)))
            && self.words.len() > 1
            && self.words.last().is_some_and(|w| w.stem == "at")
    }
}

/// Whether the one-letter word at `tokens[i]` is a value of one letter ("A", "b"), not a word
/// of the sentence. A capital letter is a value, except "A" and "I" opening a sentence
/// before a word outside the fixed table ("A delivery arrives at 120", "I want…"); "A first,
/// then B" and "A and C early" name assembly A. A small letter is a value unless it is "a",
/// "i" or a word of the fixed table ("t 150").
fn letter_value(tokens: &[Token], i: usize) -> bool {
    let raw = &tokens[i].raw;
    let mut chars = raw.chars();
    let (Some(c), None) = (chars.next(), chars.next()) else {
        return false;
    };
    if !c.is_alphabetic() {
        return false;
    }
    let fixed_word = |t: &Token| {
        CUES.iter()
            .any(|(text, _)| phrase(text).first().is_some_and(|w| w.stem == t.stem))
    };
    if c.is_uppercase() {
        let opens = i == 0
            || tokens[i - 1].punct
                && matches!(tokens[i - 1].norm.as_str(), "." | "!" | "?" | ";" | ":");
        if !opens {
            return true;
        }
        match c {
            'I' => false,
            'A' => tokens.get(i + 1).is_none_or(|n| {
                n.punct || n.norm.starts_with(|d: char| d.is_ascii_digit()) || fixed_word(n)
            }),
            _ => true,
        }
    } else {
        !matches!(c, 'a' | 'i') && !fixed_word(&tokens[i])
    }
}

/// Whether `tokens[i]` can be the time after a time word: a number (digits or words) or
/// "time", "t".
fn time_follows(tokens: &[Token], i: usize) -> bool {
    tokens.get(i).is_some_and(|t| {
        !t.punct
            && (t.norm.starts_with(|d: char| d.is_ascii_digit())
                || matches!(t.norm.as_str(), "time" | "t")
                || parse_number(tokens, i).is_some())
    })
}

/// How a feature's values look.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct FeatureInfo {
    /// The feature name.
    pub name: String,
    /// Its distinct values, in order of first appearance over the tasks.
    pub values: Vec<FeatureValue>,
}

impl FeatureInfo {
    /// Whether some value is an integer.
    pub(super) fn has_int(&self) -> bool {
        self.values
            .iter()
            .any(|v| matches!(v, FeatureValue::Int(_)))
    }

    /// Whether some value is a string.
    pub(super) fn has_str(&self) -> bool {
        self.values
            .iter()
            .any(|v| matches!(v, FeatureValue::Str(_)))
    }

    /// The values as a list for messages.
    pub(super) fn value_list(&self) -> String {
        let v: Vec<String> = self.values.iter().map(ToString::to_string).collect();
        v.join(", ")
    }
}

/// The lexicon of one problem: the fixed table and the problem's phrases.
pub(crate) struct Lexicon {
    entries: Vec<Entry>,
    /// The problem's features.
    pub features: Vec<FeatureInfo>,
    /// The agent ids.
    pub agents: Vec<String>,
    /// The ids of the human agents.
    pub humans: Vec<String>,
}

/// Words that are too common to stand alone as a value ("a", "on", "no").
const FUNCTION_WORDS: &[&str] = &[
    "a", "an", "the", "i", "me", "my", "we", "us", "it", "is", "be", "on", "off", "in", "out",
    "at", "by", "to", "of", "or", "and", "no", "not", "yes", "up", "as", "do", "go", "so", "all",
    "any", "for", "with",
];

/// Whether a phrase is too common to stand alone as a value (one letter, a function word, a
/// number): it then matches only as a capital letter inside the sentence.
fn is_weak(phrase: &str) -> bool {
    phrase.chars().count() == 1
        || FUNCTION_WORDS.contains(&phrase)
        || phrase.chars().all(|c| c.is_ascii_digit() || c == ' ')
}

/// The phrases of the instance's `vocabulary` as the lexicon compares them: the words the
/// tokeniser makes of each ("Short-supply" → "short supply"), blank-separated.
fn vocabulary_phrases(phrases: &[String]) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for p in phrases {
        let words: Vec<String> = tokenise(p)
            .into_iter()
            .filter(|t| !t.punct)
            .map(|t| t.norm)
            .collect();
        let text = words.join(" ");
        if !text.is_empty() && !out.contains(&text) {
            out.push(text);
        }
    }
    out
}

/// The words of a name: split at `_`, `-`, blanks and letter/digit boundaries
/// ("low_stock" → ["low", "stock"], "robot1" → ["robot", "1"]).
fn name_words(name: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut prev: Option<char> = None;
    for c in name.to_lowercase().chars() {
        if !c.is_alphanumeric() {
            if !cur.is_empty() {
                out.push(std::mem::take(&mut cur));
            }
            prev = None;
            continue;
        }
        if let Some(p) = prev {
            if p.is_ascii_digit() != c.is_ascii_digit() && !cur.is_empty() {
                out.push(std::mem::take(&mut cur));
            }
        }
        cur.push(c);
        prev = Some(c);
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

/// The ways a name may be written: its words ("low stock"), glued ("lowstock"), and with a
/// trailing number spelt out ("robot two").
fn name_variants(name: &str) -> Vec<String> {
    let words = name_words(name);
    if words.is_empty() {
        return vec![];
    }
    let mut out = vec![words.join(" ")];
    let glued = words.concat();
    if words.len() > 1 {
        out.push(glued);
    }
    if let Some(last) = words.last() {
        if let Ok(n) = last.parse::<u32>() {
            if let Some(spelt) = number_words(n) {
                let mut w = words[..words.len() - 1].to_vec();
                w.push(spelt);
                out.push(w.join(" "));
            }
        }
    }
    out.dedup();
    out
}

/// Describe a selector part for messages: "feature assembly = red", "agent human".
pub(crate) fn describe_selector(s: &Selector) -> String {
    match s {
        Selector::Feature { name, value } => format!("feature {name} = {value}"),
        Selector::Agent(id) => format!("agent {id}"),
        Selector::All(parts) => {
            let v: Vec<String> = parts.iter().map(describe_selector).collect();
            v.join(" and ")
        }
    }
}

impl Lexicon {
    /// The lexicon for `problem`.
    pub(super) fn new(problem: &Problem) -> Lexicon {
        let mut features: Vec<FeatureInfo> = Vec::new();
        for name in problem.feature_names() {
            let mut values = Vec::new();
            for t in &problem.tasks {
                if let Some(v) = t.features.get(&name) {
                    if !values.contains(v) {
                        values.push(v.clone());
                    }
                }
            }
            features.push(FeatureInfo { name, values });
        }
        let agents: Vec<String> = problem.agents.iter().map(|a| a.id.clone()).collect();
        let humans: Vec<String> = problem
            .agents
            .iter()
            .filter(|a| a.kind == AgentKind::Human)
            .map(|a| a.id.clone())
            .collect();

        // (phrase, meaning, capital) before merging phrases with several meanings.
        let mut raw: Vec<(String, Tag, bool)> = Vec::new();
        let vocabulary = &problem.vocabulary;
        for f in &features {
            // The cell's own names for the feature count like its name ("scarce parts" for
            // low_stock: "without scarce parts" is then low_stock = false).
            let mut names = name_variants(&f.name);
            names.extend(vocabulary_phrases(vocabulary.feature_phrases(&f.name)));
            let feature = |v: FeatureValue| {
                Tag::Task(Selector::Feature {
                    name: f.name.clone(),
                    value: v,
                })
            };
            if f.values.iter().any(|v| matches!(v, FeatureValue::Bool(_))) {
                for n in &names {
                    raw.push((n.clone(), feature(FeatureValue::Bool(true)), false));
                    for neg in [
                        "non",
                        "not",
                        "without",
                        "without a",
                        "without an",
                        "without any",
                        "with no",
                        "not need",
                        "do not need",
                        "not requiring",
                        "does not need",
                    ] {
                        raw.push((
                            format!("{neg} {n}"),
                            feature(FeatureValue::Bool(false)),
                            false,
                        ));
                    }
                    // "allergen-free tasks", "low-stock free"
                    raw.push((
                        format!("{n} free"),
                        feature(FeatureValue::Bool(false)),
                        false,
                    ));
                }
            }
            if f.has_str() || f.has_int() {
                for n in &names {
                    raw.push((n.clone(), Tag::FeatureName(f.name.clone()), false));
                }
            }
            for v in &f.values {
                let own = vocabulary_phrases(vocabulary.value_phrases(&f.name, v));
                let FeatureValue::Str(s) = v else {
                    // A boolean or integer value has no words of its own but the cell's.
                    for vv in own {
                        raw.push((vv.clone(), feature(v.clone()), is_weak(&vv)));
                    }
                    continue;
                };
                for vv in name_variants(s).into_iter().chain(own) {
                    let weak = is_weak(&vv);
                    let tag = feature(v.clone());
                    raw.push((vv.clone(), tag.clone(), weak));
                    for n in &names {
                        raw.push((format!("{n} {vv}"), tag.clone(), false));
                        raw.push((format!("{vv} {n}"), tag.clone(), false));
                        raw.push((format!("{n} of {vv}"), tag.clone(), false));
                    }
                }
            }
        }
        for a in &agents {
            for v in name_variants(a) {
                raw.push((v, Tag::Task(Selector::Agent(a.clone())), false));
            }
        }
        // Words for an agent kind: the one agent of that kind, or an ambiguity.
        let mut kinds: Vec<(String, Vec<String>)> = Vec::new();
        for a in &problem.agents {
            match kinds.iter_mut().find(|(k, _)| k == a.kind.as_str()) {
                Some((_, ids)) => ids.push(a.id.clone()),
                None => kinds.push((a.kind.as_str().to_string(), vec![a.id.clone()])),
            }
        }
        // The word of numbered ids ("arm" of arm1, arm2) names them like a kind.
        for a in &problem.agents {
            let words = name_words(&a.id);
            if let [base, n] = words.as_slice() {
                if n.chars().all(|c| c.is_ascii_digit()) && !base.is_empty() {
                    match kinds.iter_mut().find(|(k, _)| k == base) {
                        Some((_, ids)) => {
                            if !ids.contains(&a.id) {
                                ids.push(a.id.clone());
                            }
                        }
                        None => kinds.push((base.clone(), vec![a.id.clone()])),
                    }
                }
            }
        }
        if !kinds.iter().any(|(k, _)| k == "human") {
            kinds.push(("human".into(), vec![]));
        }
        for (kind, ids) in &kinds {
            let mut words = name_variants(kind);
            if kind == "human" {
                words.extend(
                    [
                        "person",
                        "operator",
                        "worker",
                        "technician",
                        "my",
                        // exactly: by stem "mine" would be "min", the minutes of "by 90 min"
                        "=mine",
                        "our",
                        "ours",
                        "my own",
                    ]
                    .map(String::from),
                );
            }
            let tag = match ids.as_slice() {
                [one] => Tag::Task(Selector::Agent(one.clone())),
                [] => Tag::Ambiguous(format!("no agent is of kind {kind}")),
                many => Tag::KindWord {
                    kind: kind.clone(),
                    ids: many.to_vec(),
                },
            };
            for w in words {
                raw.push((w, tag.clone(), false));
            }
        }

        // Merge: one entry per phrase; several different meanings → ambiguous.
        let mut entries: Vec<Entry> = Vec::new();
        let mut meanings: Vec<Vec<Tag>> = Vec::new();
        for (text, tag, capital) in raw {
            let words = phrase(&text);
            match entries
                .iter()
                .position(|e| e.words == words && e.capital == capital)
            {
                Some(k) => {
                    if !meanings[k].contains(&tag) {
                        meanings[k].push(tag);
                    }
                }
                None => {
                    entries.push(Entry {
                        words,
                        tag: tag.clone(),
                        capital,
                    });
                    meanings.push(vec![tag]);
                }
            }
        }
        for (e, m) in entries.iter_mut().zip(meanings) {
            if m.len() > 1 {
                let text: Vec<&str> = e.words.iter().map(|w| w.stem.as_str()).collect();
                let options: Vec<String> = m.iter().map(describe_tag).collect();
                e.tag = Tag::Ambiguous(format!(
                    "\"{}\" could mean {}",
                    text.join(" "),
                    options.join(" or ")
                ));
            }
        }
        // The fixed table after the problem's phrases: the problem wins ties.
        entries.extend(CUES.iter().map(|&(text, cue)| Entry {
            words: phrase(text),
            tag: Tag::Cue(cue),
            capital: false,
        }));
        Lexicon {
            entries,
            features,
            agents,
            humans,
        }
    }

    /// A feature by name.
    pub(super) fn feature(&self, name: &str) -> Option<&FeatureInfo> {
        self.features.iter().find(|f| f.name == name)
    }

    /// What the tasks can be selected by, for messages.
    pub(super) fn selectable(&self) -> String {
        let mut parts: Vec<String> = self
            .features
            .iter()
            .map(|f| {
                if f.has_str() || f.has_int() {
                    format!("{} ({})", f.name, f.value_list())
                } else {
                    f.name.clone()
                }
            })
            .collect();
        parts.push(format!("agent ({})", self.agents.join(", ")));
        parts.join(", ")
    }

    /// Split tokens into items: the longest phrase at each position (problem phrases first on
    /// a tie), else a number, else one unknown word.
    pub(super) fn lex(&self, tokens: &[Token]) -> Vec<Item> {
        let mut items = Vec::new();
        let mut i = 0;
        while i < tokens.len() {
            if tokens[i].punct {
                items.push(Item {
                    tag: Tag::Punct,
                    text: tokens[i].raw.clone(),
                });
                i += 1;
                continue;
            }
            let mut best: Option<&Entry> = None;
            for e in &self.entries {
                if e.matches(tokens, i)
                    && (!e.needs_time_after() || time_follows(tokens, i + e.words.len()))
                    && best.is_none_or(|b| e.words.len() > b.words.len())
                {
                    best = Some(e);
                }
            }
            let (tag, end) = if let Some(e) = best {
                (e.tag.clone(), i + e.words.len())
            } else if let Some((v, end)) = parse_number(tokens, i) {
                (Tag::Number(v), end)
            } else if tokens[i]
                .norm
                .trim_start_matches('-')
                .starts_with(|c: char| c.is_ascii_digit())
            {
                (Tag::BadNumber, i + 1)
            } else {
                (Tag::Unknown, i + 1)
            };
            let text: Vec<&str> = tokens[i..end].iter().map(|t| t.raw.as_str()).collect();
            // "do not check anything before 2": after "do", "not <feature>" is the verb
            // negated ("not" and the check tasks), not the tasks without the feature.
            if let (
                Tag::Task(Selector::Feature {
                    name,
                    value: FeatureValue::Bool(false),
                }),
                true,
            ) = (&tag, i > 0 && end > i + 1)
            {
                let after_do = matches!(tokens[i - 1].norm.as_str(), "do" | "does" | "did");
                if after_do && tokens[i].norm == "not" {
                    items.push(Item {
                        tag: Tag::Cue(Cue::Neg),
                        text: tokens[i].raw.clone(),
                    });
                    items.push(Item {
                        tag: Tag::Task(Selector::Feature {
                            name: name.clone(),
                            value: FeatureValue::Bool(true),
                        }),
                        text: text[1..].join(" "),
                    });
                    i = end;
                    continue;
                }
            }
            items.push(Item {
                tag,
                text: text.join(" "),
            });
            i = end;
        }
        // "my back hurts", "our supplier is late": a possessive before a word that names no
        // tasks is not the human's tasks — except the human's time ("keep my afternoon free").
        const TIME_OF: &[&str] = &[
            "morning",
            "afternoon",
            "evening",
            "day",
            "shift",
            "schedule",
            "time",
            "calendar",
            "hour",
            "week",
        ];
        for k in 1..items.len() {
            let possessive = matches!(items[k - 1].text.to_lowercase().as_str(), "my" | "our");
            if possessive
                && matches!(items[k - 1].tag, Tag::Task(Selector::Agent(_)))
                && items[k].tag == Tag::Unknown
                && !TIME_OF.contains(&stem(&items[k].text.to_lowercase()).as_str())
            {
                items[k - 1].tag = Tag::Cue(Cue::Filler);
            }
        }
        items
    }
}

/// Describe a meaning for messages.
pub(crate) fn describe_tag(t: &Tag) -> String {
    match t {
        Tag::Task(s) => describe_selector(s),
        Tag::FeatureName(f) => format!("the feature {f}"),
        other => format!("{other:?}"),
    }
}

#[cfg(test)]
mod tests {
    use super::super::cues::STOP_WORDS;
    use super::*;

    #[test]
    fn name_variants_cover_spellings() {
        assert_eq!(name_variants("low_stock"), ["low stock", "lowstock"]);
        assert_eq!(name_variants("robot1"), ["robot 1", "robot1", "robot one"]);
        assert_eq!(name_variants("red"), ["red"]);
    }

    #[test]
    fn fixed_table_has_no_duplicate_phrases() {
        let mut dups = Vec::new();
        for (k, (a, _)) in CUES.iter().enumerate() {
            for (b, _) in &CUES[k + 1..] {
                if phrase(a) == phrase(b) {
                    dups.push(format!("{a:?} / {b:?}"));
                }
            }
        }
        assert!(dups.is_empty(), "{dups:?}");
    }

    #[test]
    fn stop_words_are_not_in_the_fixed_table() {
        let clash: Vec<&str> = STOP_WORDS
            .iter()
            .copied()
            .filter(|w| CUES.iter().any(|(c, _)| phrase(c) == phrase(w)))
            .collect();
        assert!(clash.is_empty(), "{clash:?}");
    }
}
