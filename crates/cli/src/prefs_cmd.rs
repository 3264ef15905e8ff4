//! Preferences from the command line: `--prefer "TEXT"` sentences (offline translator) and
//! `--prefs FILE.json` (a list of typed templates in the `meaning` format of
//! shared/prefs/cases.json).

use std::path::Path;

use anyhow::Result;
use prefsched_model::Problem;
use prefsched_prefs::{echo, preference_from_meaning, OfflineTranslator, Preference, Translator};

use crate::bad;

/// Every preference given, in order: the file's first, then the sentences.
pub(crate) fn gather(
    problem: &Problem,
    sentences: &[String],
    file: Option<&Path>,
) -> Result<Vec<Preference>> {
    let mut out = Vec::new();
    if let Some(path) = file {
        let doc = read_json(path)?;
        let items = match &doc {
            serde_json::Value::Array(items) => items.clone(),
            serde_json::Value::Object(o) if o.contains_key("preferences") => {
                o["preferences"].as_array().cloned().unwrap_or_default()
            }
            other => vec![other.clone()],
        };
        for (k, item) in items.iter().enumerate() {
            let origin = format!("{}[{k}]", path.display());
            let p = preference_from_meaning(problem, item, &origin)
                .map_err(|e| bad(format!("{}: preferences[{k}]: {e}", path.display())))?;
            out.push(p);
        }
    }
    for s in sentences {
        let t = OfflineTranslator
            .translate(problem, s)
            .map_err(|e| bad(format!("--prefer: {e}")))?;
        out.extend(t.preferences);
    }
    Ok(out)
}

/// "I understood: …" lines for the terminal.
pub(crate) fn echo_lines(problem: &Problem, prefs: &[Preference]) -> Vec<String> {
    prefs
        .iter()
        .map(|p| echo(problem, p).unwrap_or_else(|e| format!("(cannot describe: {e})")))
        .collect()
}

/// A JSON file given by the user; unreadable or malformed (with line and column) is bad input.
pub(crate) fn read_json(path: &Path) -> Result<serde_json::Value> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| bad(format!("could not read {}: {e}", path.display())))?;
    serde_json::from_str(&text).map_err(|e| {
        bad(format!(
            "{}:{}:{}: malformed JSON: {e}",
            path.display(),
            e.line(),
            e.column()
        ))
    })
}
