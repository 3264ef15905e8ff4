//! Reading the model's answer: the JSON object (or a fenced block), every field and number
//! checked, every preference resolved against the problem.

use prefsched_model::Problem;
use serde_json::{json, Map, Value};

use super::super::{allowed_fields, preference_and_echo, printable};
use super::*;
use crate::Preference;

/// A valid answer.
pub(super) enum Answer {
    /// Each preference with its echo.
    Preferences(Vec<(Preference, String)>),
    NotUnderstood(String),
}

/// The error message of an HTTP error body (OpenAI's `{"error": {"message"}}` or the text).
pub(super) fn error_message(text: &str) -> String {
    let from_json = serde_json::from_str::<Value>(text).ok().and_then(|v| {
        let e = v.get("error")?;
        e.get("message")
            .and_then(Value::as_str)
            .or_else(|| e.as_str())
            .map(str::to_string)
    });
    let m = printable(&from_json.unwrap_or_else(|| text.to_string()), 300);
    if m.is_empty() {
        "(no message)".into()
    } else {
        m
    }
}

/// The answer's JSON object: the whole content, else a ```json block; a lone ```rhai block
/// (or an unlabelled one that records a penalty) is one script preference.
pub(super) fn answer_json(sentence: &str, content: &str) -> Result<Value, String> {
    let text = content.trim();
    if let Ok(v) = serde_json::from_str::<Value>(text) {
        return Ok(v);
    }
    let blocks = fenced_blocks(text);
    if let Some((_, body)) = blocks.iter().find(|(lang, _)| lang == "json") {
        return serde_json::from_str(body)
            .map_err(|e| format!("the ```json block is not valid JSON: {e}"));
    }
    if let Some((_, body)) = blocks.iter().find(|(lang, body)| {
        lang == "rhai" || (lang.is_empty() && body.contains("apply_constraint"))
    }) {
        return Ok(
            json!({"preferences": [{"kind": "script", "script": body, "description": sentence}]}),
        );
    }
    Err(match serde_json::from_str::<Value>(text) {
        Err(e) => format!(
            "the answer is not a JSON object ({e}); it begins: {}",
            printable(text, 80)
        ),
        Ok(_) => "the answer is not a JSON object".into(),
    })
}

/// The fenced code blocks of `text`: (language, body).
pub(super) fn fenced_blocks(text: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(start) = rest.find("```") {
        let after = &rest[start + 3..];
        let (lang, body_start) = match after.find('\n') {
            Some(n) => (after[..n].trim().to_lowercase(), &after[n + 1..]),
            None => break,
        };
        let Some(end) = body_start.find("```") else {
            break;
        };
        out.push((lang, body_start[..end].to_string()));
        rest = &body_start[end + 3..];
    }
    out
}

/// Check an answer completely; the error says what to fix (it goes back to the model).
pub(super) fn read_answer(
    problem: &Problem,
    sentence: &str,
    content: &str,
) -> Result<Answer, String> {
    let doc = answer_json(sentence, content)?;
    let obj = doc.as_object().ok_or(
        "the answer must be a JSON object {\"preferences\": [...], \"not_understood\": null}",
    )?;
    if let Some(k) = obj
        .keys()
        .find(|k| !["preferences", "not_understood"].contains(&k.as_str()))
    {
        return Err(format!(
            "unknown field {k:?} at the top level (only \"preferences\" and \"not_understood\")"
        ));
    }
    let items = match obj.get("preferences") {
        Some(Value::Array(items)) => items,
        Some(_) => return Err("\"preferences\" must be an array".into()),
        None => return Err("missing \"preferences\"".into()),
    };
    let not_understood = match obj.get("not_understood") {
        None | Some(Value::Null) => None,
        Some(Value::String(s)) if s.trim().is_empty() => None,
        Some(Value::String(s)) => Some(printable(s, 300)),
        Some(_) => return Err("\"not_understood\" must be a string or null".into()),
    };
    if items.is_empty() {
        return match not_understood {
            Some(reason) => Ok(Answer::NotUnderstood(reason)),
            None => {
                Err("no preferences and no \"not_understood\" reason: give one or the other".into())
            }
        };
    }
    if items.len() > MAX_PREFERENCES {
        return Err(format!(
            "{} preferences in one answer (at most {MAX_PREFERENCES})",
            items.len()
        ));
    }
    let mut out = Vec::new();
    for (k, item) in items.iter().enumerate() {
        let at = |msg: String| format!("preferences[{k}]: {msg}");
        let mut item = item
            .as_object()
            .ok_or_else(|| at("must be a JSON object".into()))?
            .clone();
        // Optional fields given as null (as strict schemas make models do) are absent.
        item.retain(|_, v| !v.is_null());
        let kind = if item.contains_key("script") {
            "script".to_string()
        } else {
            item.get("kind")
                .and_then(Value::as_str)
                .ok_or_else(|| at("missing \"kind\"".into()))?
                .to_string()
        };
        let allowed = allowed_fields(&kind).ok_or_else(|| {
            at(format!(
                "unknown kind {kind:?} (early, late, group, precede, avoid, deadline, release, \
                 script)"
            ))
        })?;
        if let Some(f) = item.keys().find(|f| !allowed.contains(&f.as_str())) {
            return Err(at(format!(
                "unknown field {f:?} for kind {kind:?} (allowed: {})",
                allowed.join(", ")
            )));
        }
        check_numbers(&item).map_err(at)?;
        if let Some(d) = item.get("description").and_then(Value::as_str) {
            if d.chars().count() > MAX_DESCRIPTION || d.chars().any(char::is_control) {
                return Err(at(format!(
                    "\"description\" must be one plain sentence of at most {MAX_DESCRIPTION} \
                     characters"
                )));
            }
        }
        if let Some(s) = item.get("script").and_then(Value::as_str) {
            if s.len() > MAX_SCRIPT {
                return Err(at(format!("the script is longer than {MAX_SCRIPT} bytes")));
            }
        }
        let p = preference_and_echo(problem, &Value::Object(item), sentence)
            .map_err(|e| at(e.to_string()))?;
        out.push(p);
    }
    Ok(Answer::Preferences(out))
}

pub(super) fn check_numbers(item: &Map<String, Value>) -> Result<(), String> {
    if let Some(w) = item.get("weight") {
        match w.as_i64() {
            Some(w) if (1..=MAX_WEIGHT).contains(&w) => {}
            _ => {
                return Err(format!(
                    "\"weight\" must be an integer from 1 to {MAX_WEIGHT}, got {w}"
                ))
            }
        }
    }
    for f in ["start", "end", "time"] {
        if let Some(t) = item.get(f) {
            match t.as_i64() {
                Some(t) if t.unsigned_abs() <= MAX_TIME.unsigned_abs() => {}
                _ => {
                    return Err(format!(
                        "\"{f}\" must be an integer within ±{MAX_TIME}, got {t}"
                    ))
                }
            }
        }
    }
    Ok(())
}
