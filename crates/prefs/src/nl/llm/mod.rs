//! The LLM translator: a sentence → preferences through an OpenAI-compatible chat-completions
//! endpoint (OpenAI, Ollama, llama.cpp server, vLLM), as in the paper's Section VI-B.
//!
//! The prompt gives the problem (its features with their values, its agents), the typed
//! templates in the `meaning` JSON format of `data/prefs/cases.json`, the script primitives
//! ([`crate::script`]) for what the templates cannot say, and a few examples built from the
//! problem's own features. The answer is asked for as JSON with a schema made for the problem
//! (`response_format: json_schema`; feature values and agents are enumerated, so a server that
//! enforces schemas cannot name anything else): `{"preferences": [meaning…],
//! "not_understood": null | "why"}`, a script being `{"kind": "script", "script": "…",
//! "description": "…"}`. A fenced ```` ```json ```` or ```` ```rhai ```` block is accepted too.
//!
//! Everything the model says is untrusted input. An answer must be that JSON object and
//! nothing more (unknown fields are errors), each preference must resolve against the problem
//! (no unknown feature, value or agent, no empty task set, weights 1–100, times within
//! ±10⁷), descriptions must be short plain text, and every script must run in the sandbox. An
//! answer that fails is sent back once with the error for repair; a second failure is
//! [`LlmError::BadAnswer`]. Transport failures (endpoint down, time-out, HTTP errors, an
//! answer larger than [`LlmConfig::max_response_bytes`]) and refusals end at once with their
//! own [`LlmError`].
//!
//! Configuration comes from the environment ([`LlmConfig::from_env`]):
//! `PREFSCHED_LLM_BASE_URL` (default `https://api.openai.com/v1`; e.g.
//! `http://localhost:11434/v1` for Ollama, `http://localhost:8080/v1` for llama.cpp),
//! `PREFSCHED_LLM_MODEL` (required), `PREFSCHED_LLM_API_KEY` or else `OPENAI_API_KEY`
//! (required for api.openai.com, optional elsewhere), `PREFSCHED_LLM_TIMEOUT` (seconds,
//! default 60), `PREFSCHED_LLM_TEMPERATURE` (sent only when set) and
//! `PREFSCHED_LLM_STRUCTURED=0` for servers that reject `response_format`.

use std::io::ErrorKind;
use std::sync::Arc;
use std::time::Duration;

use prefsched_model::Problem;
use serde_json::{json, Value};

use super::{printable, TranslateError, Translation, Translator};

mod answer;
mod prompt;

use answer::{error_message, read_answer, Answer};
use prompt::user_prompt;
pub use prompt::{answer_schema, system_prompt};

/// Why the LLM translator could not answer.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LlmError {
    /// The configuration is incomplete or malformed.
    #[error("LLM translator not configured: {0}")]
    Config(String),
    /// Nothing answers at the endpoint (connection refused, unknown host, TLS failure).
    #[error("LLM endpoint {url} is down: {reason}")]
    Down {
        /// The endpoint.
        url: String,
        /// What the connection attempt said.
        reason: String,
    },
    /// No complete answer within the time-out.
    #[error("LLM endpoint {url} did not answer within {seconds} s")]
    Timeout {
        /// The endpoint.
        url: String,
        /// The time-out.
        seconds: f64,
    },
    /// The endpoint answered with an HTTP error.
    #[error("LLM endpoint {url} answered HTTP {status}: {message}{}", hint(*status))]
    Http {
        /// The endpoint.
        url: String,
        /// The HTTP status.
        status: u16,
        /// The error message of the answer (shortened).
        message: String,
    },
    /// The answer was larger than allowed.
    #[error("LLM endpoint {url} sent more than {limit} bytes; answer refused")]
    TooLarge {
        /// The endpoint.
        url: String,
        /// The size limit.
        limit: u64,
    },
    /// The endpoint's reply is not a chat-completions response, or another transport error.
    #[error("LLM endpoint {url}: {reason}")]
    Protocol {
        /// The endpoint.
        url: String,
        /// What is wrong.
        reason: String,
    },
    /// The model refused to answer.
    #[error("the model refused: {0}")]
    Refused(String),
    /// The model's answer was invalid, and so was its repair.
    #[error("the model's answer was invalid twice; last problem: {0}")]
    BadAnswer(String),
}

fn hint(status: u16) -> &'static str {
    match status {
        401 | 403 => " (check PREFSCHED_LLM_API_KEY or OPENAI_API_KEY)",
        404 => " (check PREFSCHED_LLM_BASE_URL and PREFSCHED_LLM_MODEL)",
        429 => " (rate limited: try again later)",
        _ => "",
    }
}

/// Where and how to reach the model.
#[derive(Clone, PartialEq)]
pub struct LlmConfig {
    /// Base URL of the OpenAI-compatible API, without `/chat/completions`.
    pub base_url: String,
    /// Model name, e.g. `gpt-4o`, `llama3.1`.
    pub model: String,
    /// Bearer token, if the server needs one.
    pub api_key: Option<String>,
    /// Time-out for the whole exchange (connecting is limited to 10 s of it).
    pub timeout: Duration,
    /// Largest response body accepted.
    pub max_response_bytes: u64,
    /// Sampling temperature, sent only when set (some models accept only their default).
    pub temperature: Option<f64>,
    /// Ask for `response_format: json_schema`.
    pub structured_output: bool,
}

impl std::fmt::Debug for LlmConfig {
    // Never print the key.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LlmConfig")
            .field("base_url", &self.base_url)
            .field("model", &self.model)
            .field("api_key", &self.api_key.as_ref().map(|_| "…"))
            .field("timeout", &self.timeout)
            .field("max_response_bytes", &self.max_response_bytes)
            .field("temperature", &self.temperature)
            .field("structured_output", &self.structured_output)
            .finish()
    }
}

const OPENAI: &str = "https://api.openai.com/v1";

impl LlmConfig {
    /// The name sessions record a translator with this configuration by: `llm:` and the model.
    pub fn name(&self) -> String {
        format!("llm:{}", self.model)
    }

    /// A configuration with the defaults (60 s, 1 MiB, structured output).
    pub fn new(base_url: &str, model: &str, api_key: Option<String>) -> LlmConfig {
        LlmConfig {
            base_url: base_url.trim_end_matches('/').to_string(),
            model: model.to_string(),
            api_key,
            timeout: Duration::from_secs(60),
            max_response_bytes: 1 << 20,
            temperature: None,
            structured_output: true,
        }
    }

    /// The configuration from the environment (see the [module documentation](self)).
    pub fn from_env() -> Result<LlmConfig, LlmError> {
        LlmConfig::from_lookup(|k| std::env::var(k).ok())
    }

    /// The configuration from `lookup` (an environment), for tests and other front ends.
    pub fn from_lookup(lookup: impl Fn(&str) -> Option<String>) -> Result<LlmConfig, LlmError> {
        let get = |k: &str| {
            lookup(k)
                .map(|v| v.trim().to_string())
                .filter(|v| !v.is_empty())
        };
        let base = get("PREFSCHED_LLM_BASE_URL").unwrap_or_else(|| OPENAI.to_string());
        if !(base.starts_with("http://") || base.starts_with("https://")) {
            return Err(LlmError::Config(format!(
                "PREFSCHED_LLM_BASE_URL must start with http:// or https://, got {base:?}"
            )));
        }
        let model = get("PREFSCHED_LLM_MODEL").ok_or_else(|| {
            LlmError::Config(
                "set PREFSCHED_LLM_MODEL to the model's name (e.g. gpt-4o, or llama3.1 for \
                 Ollama)"
                    .into(),
            )
        })?;
        let api_key = get("PREFSCHED_LLM_API_KEY").or_else(|| get("OPENAI_API_KEY"));
        if api_key.is_none() && base.trim_end_matches('/') == OPENAI {
            return Err(LlmError::Config(
                "the OpenAI API needs a key: set PREFSCHED_LLM_API_KEY or OPENAI_API_KEY (or \
                 PREFSCHED_LLM_BASE_URL for a local server)"
                    .into(),
            ));
        }
        let mut config = LlmConfig::new(&base, &model, api_key);
        if let Some(t) = get("PREFSCHED_LLM_TIMEOUT") {
            match t.parse::<f64>() {
                Ok(s) if s.is_finite() && s > 0.0 && s <= 3600.0 => {
                    config.timeout = Duration::from_secs_f64(s)
                }
                _ => {
                    return Err(LlmError::Config(format!(
                        "PREFSCHED_LLM_TIMEOUT must be a number of seconds (0–3600], got {t:?}"
                    )))
                }
            }
        }
        if let Some(t) = get("PREFSCHED_LLM_TEMPERATURE") {
            match t.parse::<f64>() {
                Ok(x) if (0.0..=2.0).contains(&x) => config.temperature = Some(x),
                _ => {
                    return Err(LlmError::Config(format!(
                        "PREFSCHED_LLM_TEMPERATURE must be a number in [0, 2], got {t:?}"
                    )))
                }
            }
        }
        if let Some(s) = get("PREFSCHED_LLM_STRUCTURED") {
            config.structured_output = !matches!(s.as_str(), "0" | "false" | "no" | "off");
        }
        Ok(config)
    }

    /// The chat-completions URL.
    pub fn endpoint(&self) -> String {
        format!("{}/chat/completions", self.base_url)
    }
}

/// A [`Translator`] that asks a language model (see the [module documentation](self)).
pub struct LlmTranslator {
    config: LlmConfig,
    agent: ureq::Agent,
}

impl std::fmt::Debug for LlmTranslator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LlmTranslator")
            .field("config", &self.config)
            .finish_non_exhaustive()
    }
}

/// Longest sentence sent to the model.
const MAX_SENTENCE: usize = 2000;
/// Most preferences one answer may hold.
const MAX_PREFERENCES: usize = 10;
/// Longest script source accepted.
const MAX_SCRIPT: usize = 20_000;
/// Longest description accepted.
const MAX_DESCRIPTION: usize = 200;
/// Largest weight accepted.
const MAX_WEIGHT: i64 = 100;
/// Largest |time| accepted.
const MAX_TIME: i64 = 10_000_000;

impl LlmTranslator {
    /// A translator for `config`.
    pub fn new(config: LlmConfig) -> LlmTranslator {
        // ring: rustls marks it deprecated for lacking post-quantum key exchange, but it is a
        // small C build; aws-lc-rs, which has it, is a much heavier one.
        #[allow(
            deprecated,
            reason = "the replacement API is not in the pinned version"
        )]
        let tls = ureq::tls::TlsConfig::builder()
            .provider(ureq::tls::TlsProvider::Rustls)
            .unversioned_rustls_crypto_provider(Arc::new(rustls::crypto::ring::default_provider()))
            .build();
        let agent = ureq::Agent::config_builder()
            .http_status_as_error(false)
            .max_redirects(0)
            .timeout_global(Some(config.timeout))
            .timeout_connect(Some(config.timeout.min(Duration::from_secs(10))))
            .tls_config(tls)
            .build()
            .new_agent();
        LlmTranslator { config, agent }
    }

    /// A translator configured from the environment.
    pub fn from_env() -> Result<LlmTranslator, LlmError> {
        Ok(LlmTranslator::new(LlmConfig::from_env()?))
    }

    /// The configuration in use.
    pub fn config(&self) -> &LlmConfig {
        &self.config
    }

    /// One chat-completions exchange: the message content of the first choice, and whether
    /// it was cut off at the length limit.
    fn complete(&self, problem: &Problem, messages: &[Value]) -> Result<(String, bool), LlmError> {
        let url = self.config.endpoint();
        let mut body = json!({"model": self.config.model, "messages": messages});
        if let Some(t) = self.config.temperature {
            body["temperature"] = json!(t);
        }
        if self.config.structured_output {
            body["response_format"] = json!({
                "type": "json_schema",
                "json_schema": {"name": "preferences", "strict": false, "schema": answer_schema(problem)},
            });
        }
        let mut request = self
            .agent
            .post(&url)
            .header("Content-Type", "application/json")
            .header("Accept", "application/json");
        if let Some(key) = &self.config.api_key {
            request = request.header("Authorization", format!("Bearer {key}"));
        }
        let transport = |e: ureq::Error| self.transport_error(&url, e);
        let mut response = request.send(body.to_string()).map_err(transport)?;
        let status = response.status().as_u16();
        let text = response
            .body_mut()
            .with_config()
            .limit(self.config.max_response_bytes)
            .read_to_string()
            .map_err(transport)?;
        if status != 200 {
            return Err(LlmError::Http {
                url,
                status,
                message: error_message(&text),
            });
        }
        let protocol = |reason: String| LlmError::Protocol {
            url: url.clone(),
            reason,
        };
        let doc: Value = serde_json::from_str(&text).map_err(|e| {
            protocol(format!(
                "the reply is not JSON ({e}): {}",
                printable(&text, 200)
            ))
        })?;
        let choice = doc.get("choices").and_then(|c| c.get(0)).ok_or_else(|| {
            protocol("the reply has no choices: not a chat-completions response".into())
        })?;
        let message = choice.get("message").unwrap_or(&Value::Null);
        if let Some(r) = message.get("refusal").and_then(Value::as_str) {
            if !r.trim().is_empty() {
                return Err(LlmError::Refused(printable(r, 300)));
            }
        }
        let finish = choice.get("finish_reason").and_then(Value::as_str);
        if finish == Some("content_filter") {
            return Err(LlmError::Refused(
                "the answer was withheld by a content filter".into(),
            ));
        }
        let content = message
            .get("content")
            .and_then(Value::as_str)
            .unwrap_or_default()
            .to_string();
        Ok((content, finish == Some("length")))
    }

    fn transport_error(&self, url: &str, e: ureq::Error) -> LlmError {
        let url = url.to_string();
        let down = |reason: String| LlmError::Down {
            url: url.clone(),
            reason,
        };
        match e {
            ureq::Error::Timeout(_) => LlmError::Timeout {
                url,
                seconds: self.config.timeout.as_secs_f64(),
            },
            ureq::Error::BodyExceedsLimit(_) => LlmError::TooLarge {
                url,
                limit: self.config.max_response_bytes,
            },
            ureq::Error::Io(io) if io.kind() == ErrorKind::TimedOut => LlmError::Timeout {
                url,
                seconds: self.config.timeout.as_secs_f64(),
            },
            ureq::Error::Io(io)
                if matches!(
                    io.kind(),
                    ErrorKind::ConnectionRefused
                        | ErrorKind::ConnectionReset
                        | ErrorKind::NotConnected
                        | ErrorKind::AddrNotAvailable
                        | ErrorKind::HostUnreachable
                        | ErrorKind::NetworkUnreachable
                ) =>
            {
                down(io.to_string())
            }
            ureq::Error::HostNotFound => down("host not found".into()),
            ureq::Error::ConnectionFailed => down("connection failed".into()),
            e @ (ureq::Error::Tls(_) | ureq::Error::Rustls(_)) => down(format!("TLS: {e}")),
            other => LlmError::Protocol {
                url,
                reason: other.to_string(),
            },
        }
    }
}

impl Translator for LlmTranslator {
    fn translate(&self, problem: &Problem, sentence: &str) -> Result<Translation, TranslateError> {
        let sentence: String = sentence.chars().take(MAX_SENTENCE).collect();
        let mut messages = vec![
            json!({"role": "system", "content": system_prompt(problem)}),
            json!({"role": "user", "content": user_prompt(&sentence)}),
        ];
        let mut last = String::new();
        for attempt in 0..2 {
            let (answer, cut_off) = self.complete(problem, &messages)?;
            let read = if cut_off {
                Err("the answer was cut off at the length limit: answer more briefly".into())
            } else {
                read_answer(problem, &sentence, &answer)
            };
            match read {
                Ok(Answer::Preferences(read)) => {
                    let (preferences, echo): (Vec<_>, Vec<_>) = read.into_iter().unzip();
                    let n = preferences.len();
                    return Ok(Translation {
                        preferences,
                        echo,
                        // The model reads the whole sentence; it reports no skipped words.
                        ignored: Vec::new(),
                        notes: vec![None; n],
                    });
                }
                Ok(Answer::NotUnderstood(reason)) => {
                    return Err(TranslateError::NotUnderstood {
                        sentence,
                        reason: format!("the model says: {reason}"),
                        recognised: vec![],
                    })
                }
                Err(problem_text) => {
                    last = problem_text;
                    if attempt == 0 {
                        let shown: String = answer.chars().take(8000).collect();
                        messages.push(json!({"role": "assistant", "content": shown}));
                        messages.push(json!({"role": "user", "content": format!(
                            "That answer cannot be used: {last}\nReply again with only the \
                             corrected JSON object, in the format described."
                        )}));
                    }
                }
            }
        }
        Err(LlmError::BadAnswer(last).into())
    }
}
