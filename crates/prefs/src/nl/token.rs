//! Tokens: lower-cased words and numbers, and the punctuation that separates clauses.
//!
//! Contractions are expanded ("don't" → "do not", "can't"/"cannot" → "can not", "I'd" →
//! "I would", "robot2's" → "robot2 's"), hyphens, underscores and other symbols split words
//! ("low-stock" → "low stock"), a dash between two numbers reads "to" ("100-120"), a bracketed
//! pair "[100, 120)" reads "between 100 and 120", and a number glued to a unit is split
//! ("150min" → "150 min"). Words are compared by [`stem`], so inflections match.

/// One token of a sentence.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Token {
    /// As written (kept for messages and for capital-letter values such as "A").
    pub raw: String,
    /// Lower case; a punctuation token is its character.
    pub norm: String,
    /// [`stem`] of `norm`: what the lexicon compares.
    pub stem: String,
    /// Clause punctuation (`, ; . ? ! :` and dashes between words).
    pub punct: bool,
}

impl Token {
    fn word(raw: &str, norm: &str) -> Token {
        Token {
            raw: raw.to_string(),
            norm: norm.to_string(),
            stem: stem(norm),
            punct: false,
        }
    }

    fn punct(c: char) -> Token {
        Token {
            raw: c.to_string(),
            norm: c.to_string(),
            stem: c.to_string(),
            punct: true,
        }
    }
}

/// Split a sentence into tokens.
pub(crate) fn tokenise(sentence: &str) -> Vec<Token> {
    let text = rewrite_brackets(&sentence.replace(['\u{2019}', '\u{2018}', '`'], "'"));
    let chars: Vec<char> = text.chars().collect();
    // The nearest non-blank characters either side of position k are digits.
    let digits_around = |k: usize| {
        let before = chars[..k].iter().rev().find(|c| !c.is_whitespace());
        let after = chars[k + 1..].iter().find(|c| !c.is_whitespace());
        before.is_some_and(char::is_ascii_digit) && after.is_some_and(char::is_ascii_digit)
    };
    let mut out = Vec::new();
    let mut word = String::new();
    for (k, &c) in chars.iter().enumerate() {
        let glued_digits = k > 0
            && chars[k - 1].is_ascii_digit()
            && chars.get(k + 1).is_some_and(char::is_ascii_digit);
        if c.is_alphanumeric() || c == '\'' {
            word.push(c);
            continue;
        }
        // A minus sign before a number ("by -5", not "100-120"): kept with it, so that the
        // grammar refuses a time before 0 instead of reading "5".
        let minus = matches!(c, '-' | '\u{2212}')
            && word.is_empty()
            && chars.get(k + 1).is_some_and(char::is_ascii_digit)
            && !digits_around(k);
        if minus {
            word.push('-');
            continue;
        }
        // "1,000": a thousands separator (a digit run before it, exactly three digits after).
        let thousands = c == ','
            && glued_digits
            && chars[k + 1..]
                .iter()
                .take_while(|d| d.is_ascii_digit())
                .count()
                == 3
            && word.chars().all(|d| d.is_ascii_digit());
        if thousands {
            continue;
        }
        if (c == '.' || c == ':') && glued_digits {
            // "1.5", "10:30": kept whole; the grammar reports them as unreadable numbers.
            word.push(c);
            continue;
        }
        push_word(&mut out, &std::mem::take(&mut word));
        // "insp -> end", "red => blue": an arrow is "then".
        if matches!(c, '-' | '=') && chars.get(k + 1) == Some(&'>') {
            out.push(Token::word("->", "then"));
            continue;
        }
        match c {
            '-' | '\u{2013}' | '\u{2014}' if digits_around(k) => out.push(Token::word("-", "to")),
            '\u{2013}' | '\u{2014}' => out.push(Token::punct(',')),
            ',' | ';' | '.' | '?' | '!' | ':' => out.push(Token::punct(c)),
            '&' => out.push(Token::word("&", "and")),
            _ => {}
        }
    }
    push_word(&mut out, &word);
    out
}

/// Append the tokens of one written word (contractions expanded).
fn push_word(out: &mut Vec<Token>, raw: &str) {
    let lower = raw.to_lowercase();
    let w = lower.trim_matches('\'');
    if w.is_empty() {
        return;
    }
    let raw_trimmed = raw.trim_matches('\'');
    if w == "cannot" {
        out.push(Token::word(raw_trimmed, "can"));
        out.push(Token::word("not", "not"));
        return;
    }
    if let Some(base) = w.strip_suffix("n't") {
        let base = match base {
            "ca" => "can",
            "wo" => "will",
            "sha" => "shall",
            b => b,
        };
        out.push(Token::word(base, base));
        out.push(Token::word("not", "not"));
        return;
    }
    for (suffix, expansion) in [
        ("'d", "would"),
        ("'m", "am"),
        ("'ll", "will"),
        ("'re", "are"),
        ("'ve", "have"),
        ("'s", "'s"),
    ] {
        if let Some(base) = w.strip_suffix(suffix) {
            push_word(out, raw_trimmed.get(..base.len()).unwrap_or(base));
            out.push(Token::word(suffix, expansion));
            return;
        }
    }
    let w: String = w.chars().filter(|&c| c != '\'').collect();
    let raw_clean: String = raw_trimmed.chars().filter(|&c| c != '\'').collect();
    // "150min" → "150" "min"; "t150" → "t" "150".
    let digits_end = w.find(|c: char| !c.is_ascii_digit()).unwrap_or(w.len());
    if digits_end > 0
        && digits_end < w.len()
        && w[digits_end..].chars().all(char::is_alphabetic)
        && UNITS.contains(&&w[digits_end..])
    {
        let (digits, rest) = w.split_at(digits_end);
        // "10am": a clock time, which the grammar refuses rather than misreads.
        let rest = if rest == "am" || rest == "pm" {
            "oclock"
        } else {
            rest
        };
        out.push(Token::word(digits, digits));
        out.push(Token::word(rest, rest));
        return;
    }
    if let Some(n) = w.strip_prefix('t') {
        if !n.is_empty() && n.chars().all(|c| c.is_ascii_digit()) {
            out.push(Token::word("t", "t"));
            out.push(Token::word(n, n));
            return;
        }
    }
    out.push(Token::word(&raw_clean, &w));
}

/// Units that may be glued to a number.
const UNITS: &[&str] = &[
    "min", "mins", "minute", "minutes", "m", "s", "sec", "secs", "h", "hr", "hrs", "hour", "hours",
    "pm", "am", "t",
];

/// "[100, 120)" / "(100,120)" → " between 100 and 120 ".
fn rewrite_brackets(text: &str) -> String {
    let chars: Vec<char> = text.chars().collect();
    let mut out = String::new();
    let mut k = 0;
    while k < chars.len() {
        if chars[k] == '[' || chars[k] == '(' {
            if let Some((a, b, end)) = bracket_pair(&chars, k + 1) {
                out.push_str(&format!(" between {a} and {b} "));
                k = end;
                continue;
            }
        }
        out.push(chars[k]);
        k += 1;
    }
    out
}

/// Digits, comma, digits, closing bracket from position `k` (blanks allowed between).
fn bracket_pair(chars: &[char], mut k: usize) -> Option<(String, String, usize)> {
    let skip = |k: &mut usize| {
        while *k < chars.len() && chars[*k].is_whitespace() {
            *k += 1;
        }
    };
    let digits = |k: &mut usize| {
        let start = *k;
        while *k < chars.len() && chars[*k].is_ascii_digit() {
            *k += 1;
        }
        (*k > start).then(|| chars[start..*k].iter().collect::<String>())
    };
    skip(&mut k);
    let a = digits(&mut k)?;
    skip(&mut k);
    (chars.get(k) == Some(&',')).then_some(())?;
    k += 1;
    skip(&mut k);
    let b = digits(&mut k)?;
    skip(&mut k);
    matches!(chars.get(k), Some(')' | ']')).then_some((a, b, k + 1))
}

/// A light stem, so that inflections of a word compare equal ("delayed", "delays" → "delay";
/// "inspections" → "inspect"; "assemblies" → "assembly"). Words with digits or other symbols
/// are kept as they are.
pub(crate) fn stem(word: &str) -> String {
    if !word.is_ascii() {
        // Accents fold ("rød" → "rod", "Zoë" → "zoe", "grün" → "grun"; deunicode), on both
        // sides of a match, so a value typed without them is found. Cyrillic and Greek words
        // fold to Latin letters too (two values that fold alike are ambiguous, and refused as
        // such); a word whose folding is not one Latin word (机器人 → "Ji Qi Ren") keeps its
        // letters.
        let folded = deunicode::deunicode(word);
        if !folded.is_empty() && folded.chars().all(|c| c.is_ascii_alphabetic()) {
            return stem(&folded.to_lowercase());
        }
    }
    if word.is_empty() || !word.chars().all(|c| c.is_ascii_alphabetic()) {
        return word.to_string();
    }
    if let Some(base) = word.strip_suffix("ies") {
        if base.len() >= 2 {
            return format!("{base}y");
        }
    }
    let mut s = word;
    for suffix in ["ings", "ing", "ions", "ion", "ed", "es", "s"] {
        if let Some(base) = s.strip_suffix(suffix) {
            if base.len() >= 3 && !(suffix == "s" && base.ends_with('s')) {
                s = base;
                break;
            }
        }
    }
    if s.len() >= 4 {
        s = s.strip_suffix('e').unwrap_or(s);
    }
    s.to_string()
}

/// Read a number at `tokens[i..]`: digits, or number words ("one hundred and twenty",
/// "a hundred", "twenty-five"). Returns the value and the index after it.
pub(crate) fn parse_number(tokens: &[Token], i: usize) -> Option<(i64, usize)> {
    let first = tokens.get(i)?;
    if !first.punct && !first.norm.is_empty() && first.norm.chars().all(|c| c.is_ascii_digit()) {
        return first.norm.parse().ok().map(|v| (v, i + 1));
    }
    #[derive(Clone, Copy, PartialEq)]
    enum Last {
        Start,
        A,
        Unit,
        Teen,
        Tens,
        Hundred,
        Thousand,
        And,
    }
    let word = |j: usize| tokens.get(j).filter(|t| !t.punct).map(|t| t.norm.as_str());
    let (mut total, mut current, mut last, mut j) = (0i64, 0i64, Last::Start, i);
    while let Some(w) = word(j) {
        let after_group = matches!(
            last,
            Last::Start | Last::Hundred | Last::Thousand | Last::And
        );
        if let Some(u) = small_number(w) {
            let ok = if u < 10 && u > 0 {
                after_group || last == Last::Tens
            } else {
                after_group
            };
            if !ok {
                break;
            }
            current += u;
            last = if u < 10 && u > 0 {
                Last::Unit
            } else {
                Last::Teen
            };
        } else if let Some(t) = tens(w) {
            if !after_group {
                break;
            }
            current += t;
            last = Last::Tens;
        } else if w == "hundred" {
            if !matches!(last, Last::Start | Last::A | Last::Unit | Last::Teen) || current >= 100 {
                break;
            }
            current = current.max(1) * 100;
            last = Last::Hundred;
        } else if w == "thousand" {
            if matches!(last, Last::Thousand | Last::And) {
                break;
            }
            total += current.max(1) * 1000;
            current = 0;
            last = Last::Thousand;
        } else if w == "a" && last == Last::Start {
            if !matches!(word(j + 1), Some("hundred" | "thousand")) {
                break;
            }
            last = Last::A;
        } else if w == "and" && matches!(last, Last::Hundred | Last::Thousand) {
            // "one hundred and twenty", but not the "and" of "between one hundred and two
            // hundred": the words after it must not start a new hundred.
            let mut k = j + 1;
            while word(k).is_some_and(|w| small_number(w).is_some() || tens(w).is_some()) {
                k += 1;
            }
            if k == j + 1 || matches!(word(k), Some("hundred" | "thousand")) {
                break;
            }
            last = Last::And;
        } else {
            break;
        }
        j += 1;
    }
    if matches!(last, Last::Start | Last::A | Last::And) {
        return None;
    }
    Some((total + current, j))
}

/// Number words zero … nineteen.
const NUMBER_WORDS: [&str; 20] = [
    "zero",
    "one",
    "two",
    "three",
    "four",
    "five",
    "six",
    "seven",
    "eight",
    "nine",
    "ten",
    "eleven",
    "twelve",
    "thirteen",
    "fourteen",
    "fifteen",
    "sixteen",
    "seventeen",
    "eighteen",
    "nineteen",
];
/// Number words twenty … ninety.
const TENS: [&str; 8] = [
    "twenty", "thirty", "forty", "fifty", "sixty", "seventy", "eighty", "ninety",
];

/// zero … nineteen.
fn small_number(w: &str) -> Option<i64> {
    NUMBER_WORDS.iter().position(|&x| x == w).map(|p| p as i64)
}

/// twenty … ninety.
fn tens(w: &str) -> Option<i64> {
    TENS.iter()
        .position(|&x| x == w)
        .map(|p| (p as i64 + 2) * 10)
}

/// The number words of `n` (0 ≤ n < 100), for agent ids such as "robot two".
pub(crate) fn number_words(n: u32) -> Option<String> {
    match n {
        0..=19 => Some(NUMBER_WORDS[n as usize].to_string()),
        20..=99 if n.is_multiple_of(10) => Some(TENS[(n / 10 - 2) as usize].to_string()),
        20..=99 => Some(format!(
            "{} {}",
            TENS[(n / 10 - 2) as usize],
            NUMBER_WORDS[(n % 10) as usize]
        )),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn norms(s: &str) -> Vec<String> {
        tokenise(s).into_iter().map(|t| t.norm).collect()
    }

    #[test]
    fn contractions_and_symbols() {
        assert_eq!(
            norms("Don't start low-stock tasks before t=120, I'd say."),
            [
                "do", "not", "start", "low", "stock", "tasks", "before", "t", "120", ",", "i",
                "would", "say", "."
            ]
        );
        assert_eq!(norms("robot2's jobs"), ["robot2", "'s", "jobs"]);
        assert_eq!(
            norms("I can't, 100-120"),
            ["i", "can", "not", ",", "100", "to", "120"]
        );
        assert_eq!(norms("[100, 120)"), ["between", "100", "and", "120"]);
        assert_eq!(norms("by 150min"), ["by", "150", "min"]);
        assert_eq!(norms("at 10:30"), ["at", "10:30"]);
    }

    #[test]
    fn stems() {
        for (a, b) in [
            ("delayed", "delay"),
            ("postponed", "postpone"),
            ("inspections", "inspection"),
            ("assemblies", "assembly"),
            ("tasks", "task"),
            ("minutes", "minute"),
            ("batched", "batches"),
        ] {
            assert_eq!(stem(a), stem(b), "{a} / {b}");
        }
        assert_ne!(stem("red"), stem("r"));
        assert_eq!(stem("robot2"), "robot2");
    }

    #[test]
    fn numbers() {
        let read = |s: &str| parse_number(&tokenise(s), 0).map(|(v, _)| v);
        assert_eq!(read("150"), Some(150));
        assert_eq!(read("one hundred and twenty"), Some(120));
        assert_eq!(read("a hundred fifty"), Some(150));
        assert_eq!(read("twenty-five"), Some(25));
        assert_eq!(read("two thousand"), Some(2000));
        assert_eq!(read("one two"), Some(1));
        assert_eq!(read("a task"), None);
        // the "and" of a window is not part of the first number
        let toks = tokenise("one hundred and one hundred and twenty");
        assert_eq!(parse_number(&toks, 0), Some((100, 2)));
        assert_eq!(parse_number(&toks, 3), Some((120, 7)));
        assert_eq!(number_words(2).as_deref(), Some("two"));
        assert_eq!(number_words(42).as_deref(), Some("forty two"));
    }
}
