//! What the lexicon's phrases mean: the kinds, directions and time relations of preferences,
//! the cues of the fixed table, and the tagged items the grammar reads.

use std::fmt;

use crate::Selector;

/// The kinds of preference (the templates).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kind {
    /// Finish as early as possible.
    Early,
    /// Start as late as possible.
    Late,
    /// Close together.
    Group,
    /// One set before another.
    Precede,
    /// Out of a window.
    Avoid,
    /// End by a time.
    Deadline,
    /// Start no earlier than a time.
    Release,
}

impl fmt::Display for Kind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Kind::Early => "early",
            Kind::Late => "late",
            Kind::Group => "group",
            Kind::Precede => "precede",
            Kind::Avoid => "avoid",
            Kind::Deadline => "deadline",
            Kind::Release => "release",
        })
    }
}

/// Which way an ordering word points.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Dir {
    /// "A before B", "A then B": the left side comes first.
    Forward,
    /// "A after B", "A once B": the right side comes first.
    Backward,
}

/// What a time word says about the number after it (resolved with the clause's negation by
/// the grammar: "before 150" is a deadline, "not before 120" a release time).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Rel {
    /// "before N", "earlier than N".
    Before,
    /// "after N", "later than N", "from N on".
    After,
    /// "until N", "till N".
    Until,
    /// "by N", "deadline N", "within N", "N at the latest".
    Deadline,
    /// "wait until N", "N at the earliest".
    NotBefore,
    /// "from N" (without "to M").
    From,
    /// "at N".
    At,
    /// "between N and M".
    Between,
}

/// The meaning of a phrase of the fixed table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Cue {
    /// A kind cue; `true` for words that an ordering absorbs ("first … then").
    Kind(Kind, bool),
    /// An ordering word; `sub` when it can open a clause ("after A, B"); `time` when a number
    /// after it makes it a time word instead.
    Order {
        /// Which side comes first.
        dir: Dir,
        /// Can open a subordinate clause.
        sub: bool,
        /// Its meaning before a number.
        time: Option<Rel>,
    },
    /// A time word, meaningful before a number.
    Time(Rel),
    /// A time word after a number ("from 120 on", "150 at the latest").
    Marker(Rel),
    /// "to", "through": the middle of a window.
    To,
    /// "time", "t", "minute": may sit next to a number.
    TimeFiller,
    /// Hours or clock words, which are not converted.
    Hours,
    /// A negation.
    Neg,
    /// A negation that also makes the preference hard ("never", "cannot").
    HardNeg,
    /// An unavailability ("busy", "away", "unavailable").
    Unavail,
    /// An unavailability that has an end ("a break", "lunch", "a meeting"): with a window it
    /// is one, with a single time it is refused (when does it end?).
    Pause,
    /// "except", "apart from", "excluding": a set minus another, which a selector cannot say.
    Except,
    /// "the rest", "the others", "everything else": the tasks not named, which a selector
    /// cannot say.
    Rest,
    /// "does not matter", "do not care", "no longer needed", "you don't have to": the sentence
    /// says a thing is *not* wanted either way, or lifts a wish instead of stating one.
    Indifferent,
    /// "no wait", "scratch that", "I meant": the sentence corrects itself.
    Correction,
    /// "tell me", "let me know": a request to be told, not a preference.
    Query,
    /// "last week", "yesterday", "ago": the piece tells what happened, not what is wanted.
    Past,
    /// "half of", "most of", "some of": a part of a set, which a selector cannot say.
    Quantity,
    /// "if", "unless", "in case": a condition, which a preference cannot hold.
    Condition,
    /// "free": unavailable in "keep/leave … free", otherwise ambiguous (available?).
    Free,
    /// "keep", "leave": turns a later "free" into an unavailability.
    Keep,
    /// A start or arrival verb ("start", "begin", "arrive").
    StartVerb,
    /// A must-word.
    Hard,
    /// A soft word; `true` when it rules out a hard reading ("if possible", "ideally").
    Soft(bool),
    /// An intensity word and its weight ("really" → 5, "slightly" → 1).
    Strength(i64),
    /// A relative importance and its weight ("twice as important" → 2): it says how much, so
    /// it wins over an intensity word in the same clause ("it matters twice as much").
    Times(i64),
    /// "weight", before a number.
    WeightWord,
    /// A conjunction between clauses ("and", "also", "but").
    Conj,
    /// "I", "me", "we": the speaker.
    Speaker,
    /// Every task.
    Everything,
    /// A small word inside a noun phrase ("the", "tasks", "of", "that need").
    Np,
    /// A known word with no meaning here ("please", "should").
    Filler,
}

/// What one lexical item means.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum Tag {
    /// A phrase of the fixed table.
    Cue(Cue),
    /// Part of a task set.
    Task(Selector),
    /// A string or integer feature's name, without a value next to it.
    FeatureName(String),
    /// A phrase with several meanings in this problem (the message says which).
    Ambiguous(String),
    /// A word for an agent kind that several agents have ("robot" with robot1…robot4): part of
    /// an agent's name next to one of them ("robot arm 1"), else ambiguous.
    KindWord {
        /// The kind.
        kind: String,
        /// The agents of that kind.
        ids: Vec<String>,
    },
    /// A number.
    Number(i64),
    /// A time word with its number ("by time 150").
    When(Rel, i64),
    /// A window `[from, to)` ("between 100 and 120").
    Window(i64, i64),
    /// An explicit weight ("weight 3").
    Weight(i64),
    /// Clause punctuation.
    Punct,
    /// A word starting with a digit that is not a number ("10:30", "1.5").
    BadNumber,
    /// A word not in the lexicon.
    Unknown,
}

/// One lexical item: a matched phrase, a number, or a single word.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Item {
    /// Its meaning.
    pub tag: Tag,
    /// The words as written.
    pub text: String,
}

impl Item {
    /// The fixed-table meaning, if any.
    pub(super) fn cue(&self) -> Option<Cue> {
        match self.tag {
            Tag::Cue(c) => Some(c),
            _ => None,
        }
    }

    /// Whether this item names tasks (or tries to).
    pub(super) fn is_mention(&self) -> bool {
        matches!(
            self.tag,
            Tag::Task(_)
                | Tag::FeatureName(_)
                | Tag::Ambiguous(_)
                | Tag::KindWord { .. }
                | Tag::Cue(Cue::Speaker | Cue::Everything | Cue::Rest)
        )
    }
}
