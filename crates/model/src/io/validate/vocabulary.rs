//! The optional `vocabulary` section: `{"feature": [phrase…], "feature=value": [phrase…]}`.

use std::collections::HashMap;

use serde_json::Value;

use super::{describe, field, index, quoted, Validator};
use crate::problem::{FeatureValue, Task};
use crate::vocabulary::{Vocabulary, VocabularyEntry, VocabularyTarget};

/// A phrase compared with the others: lower case, runs of anything but letters and digits one
/// blank ("Scarce-Parts" = "scarce parts").
fn normalised(phrase: &str) -> String {
    phrase
        .to_lowercase()
        .split(|c: char| !c.is_alphanumeric())
        .filter(|w| !w.is_empty())
        .collect::<Vec<_>>()
        .join(" ")
}

impl Validator {
    /// The `vocabulary` section, checked against the features and values of `tasks`: every
    /// key names a feature or one of its values, every entry lists at least one phrase, every
    /// phrase has a letter or digit and belongs to one key only.
    pub(super) fn vocabulary(&mut self, value: &Value, tasks: &[Task]) -> Vocabulary {
        let Some(object) = self.object(value, "vocabulary") else {
            return Vocabulary::default();
        };
        // Each feature with its values, in order of first appearance.
        let mut features: Vec<(&str, Vec<&FeatureValue>)> = Vec::new();
        for (name, v) in tasks.iter().flat_map(|t| &t.features) {
            match features.iter_mut().find(|(n, _)| n == name) {
                Some((_, values)) if !values.contains(&v) => values.push(v),
                Some(_) => {}
                None => features.push((name, vec![v])),
            }
        }
        let mut first_at: HashMap<String, (String, String)> = HashMap::new();
        let mut entries = Vec::new();
        for (key, phrases) in object {
            let path = field("vocabulary", key);
            let target = self.vocabulary_target(key, &path, &features);
            let phrases = self.phrases(phrases, &path, key, &mut first_at);
            if let (Some(target), Some(phrases)) = (target, phrases) {
                entries.push(VocabularyEntry { target, phrases });
            }
        }
        // In key order, whatever order the JSON map keeps.
        entries.sort_by_cached_key(|e| e.target.to_string());
        Vocabulary { entries }
    }

    /// What a key names: a feature (`"low_stock"`), else a feature and one of its values
    /// (`"assembly=red"`, split at the first `=` after a feature's name).
    fn vocabulary_target(
        &mut self,
        key: &str,
        path: &str,
        features: &[(&str, Vec<&FeatureValue>)],
    ) -> Option<VocabularyTarget> {
        if features.iter().any(|(n, _)| *n == key) {
            return Some(VocabularyTarget::Feature(key.to_string()));
        }
        let split = key
            .match_indices('=')
            .map(|(k, _)| (&key[..k], &key[k + 1..]))
            .find(|(f, _)| features.iter().any(|(n, _)| n == f));
        let Some((feature, written)) = split else {
            let name = key.split('=').next().unwrap_or(key);
            let known: Vec<&str> = features.iter().map(|(n, _)| *n).collect();
            self.error(
                path,
                format!(
                    "unknown feature {}; the features are: {}",
                    quoted(name),
                    if known.is_empty() {
                        "none".to_string()
                    } else {
                        known.join(", ")
                    }
                ),
            );
            return None;
        };
        let values = features
            .iter()
            .find(|(n, _)| *n == feature)
            .map(|(_, v)| v.as_slice())
            .unwrap_or_default();
        let matching: Vec<&FeatureValue> = values
            .iter()
            .copied()
            .filter(|v| v.to_string() == written)
            .collect();
        match matching.as_slice() {
            [one] => Some(VocabularyTarget::Value {
                feature: feature.to_string(),
                value: (*one).clone(),
            }),
            [] => {
                let known: Vec<String> = values.iter().map(ToString::to_string).collect();
                self.error(
                    path,
                    format!(
                        "feature {} has no value {}; its values are: {}",
                        quoted(feature),
                        quoted(written),
                        known.join(", ")
                    ),
                );
                None
            }
            _ => {
                self.error(
                    path,
                    format!(
                        "{} is a value of feature {} of more than one type (a string and a \
                         boolean or integer); give its phrases under the feature instead",
                        quoted(written),
                        quoted(feature)
                    ),
                );
                None
            }
        }
    }

    /// The phrases of one key: a non-empty array of strings, each with a letter or digit and
    /// not already given (under this key or another).
    fn phrases(
        &mut self,
        value: &Value,
        path: &str,
        key: &str,
        first_at: &mut HashMap<String, (String, String)>,
    ) -> Option<Vec<String>> {
        let Some(list) = value.as_array() else {
            self.expected(path, "an array of phrases", value);
            return None;
        };
        if list.is_empty() {
            self.error(path, "must list at least one phrase");
            return None;
        }
        let mut out = Vec::with_capacity(list.len());
        for (i, item) in list.iter().enumerate() {
            let at = index(path, i);
            let Some(phrase) = item.as_str() else {
                self.error(
                    &at,
                    format!("expected a phrase (a string), found {}", describe(item)),
                );
                continue;
            };
            let norm = normalised(phrase);
            if phrase.trim().is_empty() {
                self.error(&at, "a phrase must not be empty");
                continue;
            }
            if norm.is_empty() {
                self.error(
                    &at,
                    format!("the phrase {} has no letters or digits", quoted(phrase)),
                );
                continue;
            }
            if let Some((other, where_)) = first_at.get(&norm) {
                let whose = if other == key {
                    "is repeated".to_string()
                } else {
                    format!("is also given for {}", quoted(other))
                };
                self.error(
                    &at,
                    format!("the phrase {} {whose} (at {where_})", quoted(phrase)),
                );
                continue;
            }
            first_at.insert(norm, (key.to_string(), at));
            out.push(phrase.trim().to_string());
        }
        (out.len() == list.len()).then_some(out)
    }
}
