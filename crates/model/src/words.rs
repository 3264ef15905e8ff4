//! Small pieces of English shared by every view.

/// `n` and the noun, singular for one ("1 task", "2 tasks", "0 plans"). The noun is its
/// singular; a noun whose plural is not the singular with "s" is given as "singular|plural"
/// ("activity|activities").
pub fn count(n: usize, noun: &str) -> String {
    let (one, many) = match noun.split_once('|') {
        Some((one, many)) => (one.to_string(), many.to_string()),
        None => (noun.to_string(), format!("{noun}s")),
    };
    format!("{n} {}", if n == 1 { one } else { many })
}

/// The text with its first letter in capitals, to open a sentence ("your pick …" → "Your
/// pick …").
pub fn sentence_case(text: &str) -> String {
    let mut chars = text.chars();
    match chars.next() {
        Some(c) => c.to_uppercase().chain(chars).collect(),
        None => String::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::{count, sentence_case};

    #[test]
    fn a_sentence_opens_with_a_capital() {
        assert_eq!(sentence_case("your pick"), "Your pick");
        assert_eq!(sentence_case("élan"), "Élan");
        assert_eq!(sentence_case(""), "");
    }

    #[test]
    fn one_is_singular_every_other_number_plural() {
        assert_eq!(count(1, "task"), "1 task");
        assert_eq!(count(0, "plan"), "0 plans");
        assert_eq!(count(2, "penalty term"), "2 penalty terms");
        assert_eq!(count(1, "activity|activities"), "1 activity");
        assert_eq!(count(3, "activity|activities"), "3 activities");
    }
}
