//! `Preference` (what a sentence was understood as), `translate`, and the `prefer=[…]` lists
//! of `solve`, `diverse` and `select`.

use prefsched_model::Problem;
use prefsched_prefs::{
    meaning_of, preference_from_meaning, report::echo_lines, LlmTranslator, OfflineTranslator,
    Preference, Translator,
};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use serde_json::Value;

use crate::convert::{from_py, to_py};
use crate::errors::bad;
use crate::problem::PyProblem;

/// What one sentence (or one typed template) was understood as: usually one preference,
/// sometimes several ("red first and blue last"). Check `echo` before using it.
#[pyclass(frozen, name = "Preference", module = "prefsched")]
pub(crate) struct PyPreference {
    pub(crate) sentence: String,
    pub(crate) items: Vec<Preference>,
    pub(crate) echoes: Vec<String>,
    /// What the person should know about it next to the preferences in force (a session's
    /// `say`: it repeats one, pulls against one); empty elsewhere.
    pub(crate) notes: Vec<String>,
}

impl PyPreference {
    fn meanings(&self) -> Vec<Value> {
        self.items
            .iter()
            .map(|p| meaning_of(p).unwrap_or(Value::Null))
            .collect()
    }
}

#[pymethods]
impl PyPreference {
    /// The sentence (or, for a typed template, its JSON).
    #[getter]
    fn sentence(&self) -> &str {
        &self.sentence
    }
    /// What was understood, in plain words, e.g. "tasks with assembly = red (9 tasks): finish
    /// as early as possible, weight 1"; several preferences are joined with "; ". It ends with
    /// the words skipped when most of the sentence was.
    #[getter]
    fn echo(&self) -> String {
        self.echoes.join("; ")
    }
    /// The echo of each preference the sentence holds.
    #[getter]
    fn echoes(&self) -> Vec<String> {
        self.echoes.clone()
    }
    /// The typed template (the `meaning` format of docs/formats.md, e.g. `{"kind": "early",
    /// "tasks": {"assembly": "red"}, "weight": 1}`): a dict for one preference, a list of
    /// dicts when the sentence holds several; a script's meaning is `None`.
    #[getter]
    fn meaning<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let m = self.meanings();
        match m.as_slice() {
            [one] => to_py(py, one),
            _ => to_py(py, &Value::Array(m)),
        }
    }
    /// Weight of the (first) preference: how much it matters against the others.
    #[getter]
    fn weight(&self) -> i64 {
        self.items.first().map_or(1, |p| p.weight)
    }
    /// Whether the (first) preference is hard (must hold).
    #[getter]
    fn hard(&self) -> bool {
        self.items.first().is_some_and(|p| p.hard)
    }
    /// What to know about it beside the preferences in force (`Session.say`): that it says
    /// again what one in force says (it counts twice), or pulls the opposite way from one.
    #[getter]
    fn notes(&self) -> Vec<String> {
        self.notes.clone()
    }
    fn __repr__(&self) -> String {
        format!("<prefsched.Preference: {}>", self.echo())
    }
}

/// Read `sentence` about `problem` with `translator` ("offline": the grammar-and-lexicon
/// reader; "llm": a language model at the OpenAI-compatible endpoint named by
/// PREFSCHED_LLM_BASE_URL, PREFSCHED_LLM_MODEL and PREFSCHED_LLM_API_KEY or OPENAI_API_KEY).
/// Text with no preference in it, or one the translator cannot read, raises `BadInput`.
#[pyfunction]
#[pyo3(signature = (problem, sentence, translator="offline"))]
pub(crate) fn translate(
    py: Python<'_>,
    problem: &PyProblem,
    sentence: &str,
    translator: &str,
) -> PyResult<PyPreference> {
    let reader = translator_named(translator)?;
    let p = problem.problem.clone();
    let sentence = sentence.to_string();
    let t = py.detach(|| reader.translate(&p, &sentence));
    let t = t.map_err(|e| bad(format!("{sentence:?}: {e}")))?;
    Ok(PyPreference {
        sentence,
        items: t.preferences,
        echoes: t.echo,
        notes: Vec::new(),
    })
}

/// The translator of that name.
pub(crate) fn translator_named(name: &str) -> PyResult<Box<dyn Translator + Send + Sync>> {
    match name {
        "offline" => Ok(Box::new(OfflineTranslator)),
        "llm" => LlmTranslator::from_env()
            .map(|t| Box::new(t) as Box<dyn Translator + Send + Sync>)
            .map_err(|e| bad(format!("translator=\"llm\": {e}"))),
        other => Err(bad(format!(
            "translator: {other:?} is not a translator; use \"offline\" or \"llm\""
        ))),
    }
}

/// The preferences of a `prefer=[…]` list, in order: each item a sentence (read offline), a
/// `Preference` from `translate`, or a dict in the `meaning` format.
pub(crate) fn gather(
    problem: &Problem,
    prefer: Option<&Bound<'_, PyAny>>,
) -> PyResult<Vec<Preference>> {
    let Some(prefer) = prefer else {
        return Ok(Vec::new());
    };
    if prefer.is_none() {
        return Ok(Vec::new());
    }
    if prefer.extract::<String>().is_ok() {
        return Err(bad(
            "prefer: a list of sentences, Preference objects or dicts, not one string",
        ));
    }
    let mut out = Vec::new();
    // Not iterable is bad input; anything else raised while iterating (KeyboardInterrupt,
    // MemoryError, the object's own error) is raised as it is.
    let iter = prefer.try_iter().map_err(|e| {
        if e.is_instance_of::<PyTypeError>(prefer.py()) {
            bad("prefer: a list of sentences, Preference objects or dicts")
        } else {
            e
        }
    })?;
    for (k, item) in iter.enumerate() {
        let item = item?;
        if let Ok(s) = item.extract::<String>() {
            let t = OfflineTranslator
                .translate(problem, &s)
                .map_err(|e| bad(format!("prefer[{k}] {s:?}: {e}")))?;
            out.extend(t.preferences);
        } else if let Ok(p) = item.extract::<PyRef<'_, PyPreference>>() {
            out.extend(p.items.iter().cloned());
        } else {
            let meaning = from_py(&item, &format!("prefer[{k}]"))?;
            let origin = format!("prefer[{k}]");
            let p = preference_from_meaning(problem, &meaning, &origin)
                .map_err(|e| bad(format!("prefer[{k}]: {e}")))?;
            out.push(p);
        }
    }
    Ok(out)
}

/// The echoes of `prefs` (for the preferences JSON of a schedule).
pub(crate) fn echoes(problem: &Problem, prefs: &[Preference]) -> Vec<String> {
    echo_lines(problem, prefs)
}
