//! Preferences from the command line: `--prefer "TEXT"` sentences (offline or LLM
//! translator), `--prefs FILE.json` (typed templates and scripts in the `meaning` format of
//! data/prefs/cases.json) and `--script FILE.rhai` (sandboxed preference scripts).

use std::path::{Path, PathBuf};

use anyhow::Result;
use prefsched_model::Problem;
use prefsched_prefs::{
    echo, preference_from_meaning, LlmConfig, LlmTranslator, OfflineTranslator, Preference,
    Preferences, ScaleSource, Template, Translator, Weighting,
};

use crate::{bad, output};

use prefsched_prefs::report::rows;
pub(crate) use prefsched_prefs::report::{echo_lines, penalties_json, percent, preferences_json};

/// Which translator reads `--prefer` sentences.
#[derive(clap::ValueEnum, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) enum TranslatorChoice {
    /// The grammar-and-lexicon translator: offline, deterministic.
    #[default]
    Offline,
    /// A language model at an OpenAI-compatible endpoint (PREFSCHED_LLM_BASE_URL,
    /// PREFSCHED_LLM_MODEL, PREFSCHED_LLM_API_KEY or OPENAI_API_KEY).
    Llm,
}

impl TranslatorChoice {
    /// The translator; for the language model also its configuration (from the environment).
    pub(crate) fn build(self) -> Result<(Box<dyn Translator>, Option<LlmConfig>)> {
        Ok(match self {
            TranslatorChoice::Offline => (Box::new(OfflineTranslator), None),
            TranslatorChoice::Llm => {
                let t =
                    LlmTranslator::from_env().map_err(|e| bad(format!("--translator llm: {e}")))?;
                let config = t.config().clone();
                (Box::new(t), Some(config))
            }
        })
    }
}

/// The preference arguments shared by `solve`, `diverse` and `explain`.
#[derive(clap::Args, Clone, Debug, Default)]
pub(crate) struct PrefArgs {
    /// A preference in plain words (repeatable), e.g. "Finish assembly red as soon as possible".
    #[arg(long, value_name = "TEXT")]
    pub(crate) prefer: Vec<String>,
    /// Preferences as typed templates or scripts: a JSON list in the `meaning` format of
    /// data/prefs/cases.json, e.g. [{"kind": "late", "tasks": {"low_stock": true}}] or
    /// [{"script": "…", "description": "…"}].
    #[arg(long, value_name = "FILE")]
    pub(crate) prefs: Option<PathBuf>,
    /// A preference script (rhai, sandboxed; repeatable): see `prefsched_prefs::script`.
    #[arg(long, value_name = "FILE.rhai")]
    pub(crate) script: Vec<PathBuf>,
    /// Who reads --prefer sentences.
    #[arg(long, value_enum, default_value_t = TranslatorChoice::Offline)]
    pub(crate) translator: TranslatorChoice,
    /// How preferences weigh against each other: scale-free (weight = importance: each
    /// preference counts by its achievable range within the bound) or raw (the paper's Σ w·λ).
    #[arg(long, default_value = "scale-free", value_parser = parse_weighting)]
    pub(crate) weighting: Weighting,
    /// Also print the solver's arithmetic: each penalty λ, its best and baseline values and
    /// its coefficient in the objective.
    #[arg(long)]
    pub(crate) details: bool,
}

fn parse_weighting(s: &str) -> Result<Weighting, String> {
    s.parse()
}

/// Each preference's line in the person's terms: its satisfaction first ("82 %  finish …"),
/// the solver's arithmetic only with `details`.
pub(crate) fn satisfaction_lines(
    problem: &Problem,
    echoes: &[String],
    compiled: &Preferences,
    starts: &[i64],
    details: bool,
) -> Vec<String> {
    rows(echoes, compiled, starts)
        .into_iter()
        .flat_map(|r| {
            let v = r.value;
            let head = match r.scale {
                _ if r.preference.enforced() => {
                    if v == 0 {
                        "  met".to_string()
                    } else {
                        "MISSED".to_string()
                    }
                }
                Some(s) => percent(s.satisfaction(v)),
                None => format!("λ {v}"),
            };
            let mut line = format!("{head:>6}  {}", r.echo);
            if details {
                line.push_str(&format!("   [λ {v}"));
                if let Some(s) = r.scale {
                    line.push_str(&format!(
                        "; best {} ({}), without preferences {}, span {}",
                        s.best,
                        s.source.as_str(),
                        s.baseline,
                        s.span()
                    ));
                }
                line.push_str(&format!("; coefficient {}]", r.coefficient));
            } else if r.scale.is_some_and(|s| s.source == ScaleSource::Estimated) {
                line.push_str("  (scale estimated: its probe found no plan in time)");
            } else if r.scale.is_some_and(|s| s.span() == 0) && !r.preference.enforced() {
                // 100 % that asking did not buy: say so, or it reads as a preference served.
                line.push_str("  (no plan within the bound does better or worse)");
            }
            // What it is on the chart, which the reader can check: "3 of 5 end after 80" under
            // a deadline at 100 % says the deadline is missed, as well as it can be.
            let chart = prefsched_prefs::report::on_the_chart(problem, r.preference, starts)
                .map(|c| format!("{:>6}  on the chart: {c}", ""));
            std::iter::once(line).chain(chart)
        })
        .collect()
}

/// The preferences given, with what the translation of each one's sentence skipped.
pub(crate) struct Gathered {
    /// Every preference, in order: the file's, the scripts', then the sentences'.
    pub(crate) preferences: Vec<Preference>,
    /// Per preference, the [`ignored_note`] of its sentence: `None` for the file's and the
    /// scripts' preferences and for sentences read without skipping most of their words.
    notes: Vec<Option<String>>,
}

impl Gathered {
    /// "I understood: …" lines for the terminal, each with its sentence's ignored words.
    pub(crate) fn understood(&self, problem: &Problem) -> Vec<String> {
        echo_lines(problem, &self.preferences)
            .into_iter()
            .zip(&self.notes)
            .map(|(line, note)| match note {
                Some(n) => format!("I understood: {line} {n}"),
                None => format!("I understood: {line}"),
            })
            .collect()
    }
}

/// Every preference given, in order: the file's, the scripts', then the sentences'.
pub(crate) fn gather(problem: &Problem, args: &PrefArgs) -> Result<Gathered> {
    let mut out = Vec::new();
    if let Some(path) = &args.prefs {
        let doc = read_json(path)?;
        let items = match &doc {
            serde_json::Value::Array(items) => items.clone(),
            serde_json::Value::Object(o) if o.contains_key("preferences") => {
                match &o["preferences"] {
                    serde_json::Value::Array(items) => items.clone(),
                    other => {
                        return Err(bad(format!(
                            "{}: \"preferences\" must be an array of preferences, got {}",
                            path.display(),
                            match other {
                                serde_json::Value::Object(_) => "an object",
                                serde_json::Value::String(_) => "a string",
                                serde_json::Value::Number(_) => "a number",
                                serde_json::Value::Bool(_) => "a boolean",
                                serde_json::Value::Null => "null",
                                serde_json::Value::Array(_) => "an array",
                            }
                        )))
                    }
                }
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
    for path in &args.script {
        out.push(script_preference(problem, path)?);
    }
    let mut notes = vec![None; out.len()];
    if args.prefer.is_empty() {
        return Ok(Gathered {
            preferences: out,
            notes,
        });
    }
    let (translator, llm) = args.translator.build()?;
    let asking = llm.map(|c| format!("asking {} at {}", c.model, c.base_url));
    for s in &args.prefer {
        let spinner = asking.as_deref().map(output::spinner);
        let t = translator.translate(problem, s);
        if let Some(spinner) = spinner {
            spinner.finish_and_clear();
        }
        let t = t.map_err(|e| bad(format!("--prefer {s:?}: {e}")))?;
        notes.extend((0..t.preferences.len()).map(|k| t.note(k)));
        out.extend(t.preferences);
    }
    Ok(Gathered {
        preferences: out,
        notes,
    })
}

/// A `--script` file as a preference (its origin the path); a script that fails is bad input.
fn script_preference(problem: &Problem, path: &Path) -> Result<Preference> {
    let source = std::fs::read_to_string(path)
        .map_err(|e| bad(format!("could not read {}: {e}", path.display())))?;
    let p = Preference {
        template: Template::Script {
            source,
            description: path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default(),
        },
        weight: 1,
        hard: false,
        origin: path.display().to_string(),
    };
    echo(problem, &p).map_err(|e| bad(format!("{}: {e}", path.display())))?;
    Ok(p)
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
