//! The words a cell uses for its features and values: the optional `vocabulary` section of an
//! instance (docs/formats.md), plain data like the rest of the model.
//!
//! The offline translator of `prefsched-prefs` adds these phrases to the lexicon it builds
//! from the problem, so "leave the scarce parts for later" reads like "leave the low-stock
//! parts for later" when the instance says `"low_stock": ["scarce parts"]`.

use std::fmt;

use crate::problem::FeatureValue;

/// What a vocabulary entry names.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum VocabularyTarget {
    /// A feature (key `"low_stock"`): for a boolean feature its phrases mean the tasks that have
    /// it (and, negated, those that do not); for a string or integer feature they are more
    /// names of the feature ("the crimson module" when `"assembly": ["module"]`).
    Feature(String),
    /// One value of a feature (key `"assembly=red"`, `"low_stock=false"`, `"priority=2"`): its
    /// phrases mean the tasks with that value.
    Value {
        /// The feature.
        feature: String,
        /// The value, of the type the tasks have it with.
        value: FeatureValue,
    },
}

impl VocabularyTarget {
    /// The feature this target is about.
    pub fn feature(&self) -> &str {
        match self {
            VocabularyTarget::Feature(f) | VocabularyTarget::Value { feature: f, .. } => f,
        }
    }
}

impl fmt::Display for VocabularyTarget {
    /// The key of the instance format: `low_stock`, `assembly=red`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            VocabularyTarget::Feature(name) => f.write_str(name),
            VocabularyTarget::Value { feature, value } => write!(f, "{feature}={value}"),
        }
    }
}

/// One entry: a feature or value and the phrases for it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct VocabularyEntry {
    /// What the phrases name.
    pub target: VocabularyTarget,
    /// The phrases, as written in the instance (each with a letter or digit; never empty).
    pub phrases: Vec<String>,
}

/// The cell's own words for its features and values; empty when the instance has no
/// `vocabulary` section.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Vocabulary {
    /// The entries, in the order of their keys (`assembly=red` before `low_stock`); each
    /// target at most once.
    pub entries: Vec<VocabularyEntry>,
}

impl Vocabulary {
    /// Whether there are no entries.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The phrases for `target` (none when it has no entry).
    pub fn phrases(&self, target: &VocabularyTarget) -> &[String] {
        self.entries
            .iter()
            .find(|e| &e.target == target)
            .map_or(&[], |e| e.phrases.as_slice())
    }

    /// The phrases for the feature `name` itself (key `"name"`).
    pub fn feature_phrases(&self, name: &str) -> &[String] {
        self.phrases(&VocabularyTarget::Feature(name.to_string()))
    }

    /// The phrases for one value of a feature (key `"feature=value"`).
    pub fn value_phrases(&self, feature: &str, value: &FeatureValue) -> &[String] {
        self.phrases(&VocabularyTarget::Value {
            feature: feature.to_string(),
            value: value.clone(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_and_lookups() {
        let v = Vocabulary {
            entries: vec![
                VocabularyEntry {
                    target: VocabularyTarget::Feature("low_stock".into()),
                    phrases: vec!["scarce parts".into()],
                },
                VocabularyEntry {
                    target: VocabularyTarget::Value {
                        feature: "assembly".into(),
                        value: FeatureValue::Str("red".into()),
                    },
                    phrases: vec!["crimson unit".into()],
                },
            ],
        };
        assert_eq!(v.entries[0].target.to_string(), "low_stock");
        assert_eq!(v.entries[1].target.to_string(), "assembly=red");
        assert_eq!(v.entries[1].target.feature(), "assembly");
        assert_eq!(v.feature_phrases("low_stock"), ["scarce parts"]);
        assert!(v.feature_phrases("assembly").is_empty());
        assert_eq!(
            v.value_phrases("assembly", &FeatureValue::Str("red".into())),
            ["crimson unit"]
        );
        assert!(v
            .value_phrases("assembly", &FeatureValue::Str("green".into()))
            .is_empty());
        assert!(!v.is_empty() && Vocabulary::default().is_empty());
    }
}
