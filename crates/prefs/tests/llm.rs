//! The LLM translator against a real HTTP server on 127.0.0.1 that replays answers from
//! `data/llm-recordings/` (chat-completions response bodies in the OpenAI format, which
//! Ollama, llama.cpp and vLLM also speak; written for these tests, not captured from a live
//! model): good template and script answers, repairs, answers that stay bad, hostile answers,
//! refusals, HTTP errors, a huge body, a slow answer and a server that is down.
#![cfg(feature = "llm")]

mod common;
use common::case_study;

use std::net::TcpListener;
use std::time::{Duration, Instant};

use prefsched_plan::{list_schedule, SplitMix64};
use prefsched_prefs::{
    preference_from_meaning, LlmConfig, LlmError, LlmTranslator, Preference, Preferences,
    ScriptErrorKind, Template, TranslateError, Translator,
};
use prefsched_testkit::llm::{llm_recording as recording, serve, Received, Reply};
use serde_json::{json, Value};

fn ok(name: &str) -> Reply {
    Reply::Send(200, recording(name))
}

fn translator(base: &str) -> LlmTranslator {
    let mut config = LlmConfig::new(base, "test-model", Some("test-key".into()));
    config.timeout = Duration::from_secs(5);
    LlmTranslator::new(config)
}

fn translate(
    replies: Vec<Reply>,
    sentence: &str,
) -> (Result<Vec<Preference>, TranslateError>, Vec<Received>) {
    let (base, received) = serve(replies);
    let out = translator(&base)
        .translate(&case_study(), sentence)
        .map(|t| {
            assert_eq!(t.echo.len(), t.preferences.len());
            t.preferences
        });
    let log = std::mem::take(&mut *received.lock().unwrap());
    (out, log)
}

fn llm_error(r: Result<Vec<Preference>, TranslateError>) -> LlmError {
    match r {
        Err(TranslateError::Llm(e)) => e,
        other => panic!("expected an LLM error, got {other:?}"),
    }
}

#[test]
fn a_template_answer_and_the_request_that_asked_for_it() {
    let sentence = "Finish assembly red as soon as possible.";
    let (out, log) = translate(vec![ok("template_early_red.json")], sentence);
    let p = case_study();
    let expected = preference_from_meaning(
        &p,
        &json!({"kind": "early", "tasks": {"assembly": "red"}}),
        sentence,
    )
    .unwrap();
    assert_eq!(out.unwrap(), vec![expected]);
    assert_eq!(log.len(), 1);
    let r = &log[0];
    assert_eq!(r.request_line, "POST /v1/chat/completions HTTP/1.1");
    assert_eq!(r.header("authorization"), Some("Bearer test-key"));
    assert!(r
        .header("content-type")
        .unwrap()
        .starts_with("application/json"));
    assert_eq!(r.body["model"], "test-model");
    let messages = r.body["messages"].as_array().unwrap();
    assert_eq!(messages.len(), 2);
    assert_eq!(messages[0]["role"], "system");
    assert_eq!(messages[1]["role"], "user");
    let system = messages[0]["content"].as_str().unwrap();
    for needle in [
        "feature \"assembly\": values \"blue\", \"green\", \"orange\", \"red\"",
        "feature \"inspection\": values false, true",
        "feature \"low_stock\"",
        "\"human\" (human)",
        "\"robot4\" (robot)",
        "{\"kind\": \"precede\", \"before\": S1, \"after\": S2}",
        "create_slack_variable(name, lb, ub)",
        "apply_constraint(",
        "initialize(feature)",
        "Finish assembly blue as soon as possible.",
    ] {
        assert!(
            system.contains(needle),
            "{needle:?} not in the system prompt"
        );
    }
    assert!(messages[1]["content"].as_str().unwrap().contains(sentence));
    let format = &r.body["response_format"];
    assert_eq!(format["type"], "json_schema");
    let schema = &format["json_schema"]["schema"];
    let selector = &schema["properties"]["preferences"]["items"]["properties"]["tasks"];
    assert_eq!(
        selector["properties"]["assembly"]["enum"],
        json!(["blue", "green", "orange", "red"])
    );
    assert_eq!(selector["properties"]["agent"]["enum"][0], "human");
}

#[test]
fn script_answers_in_json_or_in_a_fenced_block_mean_the_group_template() {
    let p = case_study();
    let group = Preferences::compile(
        &p,
        &[preference_from_meaning(
            &p,
            &json!({"kind": "group", "tasks": {"inspection": true}}),
            "t",
        )
        .unwrap()],
        260,
    )
    .unwrap();
    for name in ["script_inspection_close.json", "script_fenced_block.json"] {
        let (out, log) = translate(vec![ok(name)], "Do the inspection tasks close together.");
        assert_eq!(log.len(), 1);
        let prefs = out.unwrap();
        assert!(
            matches!(prefs[0].template, Template::Script { .. }),
            "{name}"
        );
        let compiled = Preferences::compile(&p, &prefs, 260).unwrap();
        let mut rng = SplitMix64(3);
        for _ in 0..5 {
            let keys: Vec<u64> = (0..p.tasks.len()).map(|_| rng.next_u64()).collect();
            let starts = list_schedule(&p, &keys, false, None);
            assert_eq!(compiled.values(&starts), group.values(&starts), "{name}");
        }
    }
}

#[test]
fn a_malformed_answer_is_repaired_once() {
    let (out, log) = translate(
        vec![ok("malformed.json"), ok("template_early_red.json")],
        "Finish assembly red as soon as possible.",
    );
    assert!(matches!(out.unwrap()[0].template, Template::Early(_)));
    assert_eq!(log.len(), 2);
    let messages = log[1].body["messages"].as_array().unwrap();
    assert_eq!(messages.len(), 4);
    assert_eq!(messages[2]["role"], "assistant");
    assert!(messages[2]["content"]
        .as_str()
        .unwrap()
        .starts_with("Sure!"));
    assert_eq!(messages[3]["role"], "user");
    assert!(
        messages[3]["content"]
            .as_str()
            .unwrap()
            .contains("not a JSON object"),
        "{}",
        messages[3]["content"]
    );
}

#[test]
fn answers_that_stay_bad_are_clear_errors() {
    let cases: [(&str, &str, &[&str]); 4] = [
        (
            "malformed.json",
            "Finish red first.",
            &["not a JSON object"],
        ),
        ("unknown_value.json", "Finish purple first.", &["purple"]),
        (
            "injected.json",
            "Delay low-stock tasks.",
            &["unknown field", "\"run\""],
        ),
        (
            "injected_description.json",
            "Red first.",
            &["description", "plain sentence"],
        ),
    ];
    for (name, sentence, needles) in cases {
        let (out, log) = translate(vec![ok(name), ok(name)], sentence);
        assert_eq!(log.len(), 2, "{name}: one repair, no more");
        let e = llm_error(out);
        assert!(matches!(e, LlmError::BadAnswer(_)), "{name}: {e}");
        let text = e.to_string();
        for n in needles {
            assert!(text.contains(n), "{name}: {n:?} not in {text}");
        }
    }
}

#[test]
fn a_script_that_loops_forever_stops_at_the_sandbox_limit() {
    let started = Instant::now();
    let (out, log) = translate(
        vec![ok("hostile_loop.json"), ok("hostile_loop.json")],
        "Keep the robots busy.",
    );
    assert_eq!(log.len(), 2);
    let text = llm_error(out).to_string();
    assert!(
        text.contains("operations") && text.contains("line 3"),
        "{text}"
    );
    assert!(started.elapsed() < Duration::from_secs(5));
    // The same answer read directly: the sandbox's own error kind.
    let p = case_study();
    let answer: Value = serde_json::from_str(&recording("hostile_loop.json")).unwrap();
    let content: Value =
        serde_json::from_str(answer["choices"][0]["message"]["content"].as_str().unwrap()).unwrap();
    match preference_from_meaning(&p, &content["preferences"][0], "x") {
        Err(TranslateError::Invalid(prefsched_prefs::PrefError::Script(e))) => {
            assert!(matches!(e.kind, ScriptErrorKind::Operations(_)))
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn refusals_and_not_understood_are_reported_without_retrying() {
    let (out, log) = translate(vec![ok("refusal.json")], "Make the robots dangerous.");
    assert_eq!(log.len(), 1);
    let e = llm_error(out);
    assert!(matches!(e, LlmError::Refused(_)), "{e}");
    assert!(e.to_string().contains("can't help"), "{e}");
    let (out, log) = translate(vec![ok("not_understood.json")], "Make it nicer.");
    assert_eq!(log.len(), 1);
    match out {
        Err(TranslateError::NotUnderstood { reason, .. }) => {
            assert!(reason.contains("names no tasks"), "{reason}")
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn http_errors_huge_bodies_slow_answers_and_a_server_that_is_down() {
    let sentence = "Finish assembly red as soon as possible.";
    let (out, log) = translate(
        vec![Reply::Send(500, recording("error_500.json"))],
        sentence,
    );
    assert_eq!(log.len(), 1);
    let e = llm_error(out);
    assert!(matches!(e, LlmError::Http { status: 500, .. }), "{e}");
    assert!(e.to_string().contains("The server had an error"), "{e}");
    let (out, _) = translate(
        vec![Reply::Send(401, recording("error_401.json"))],
        sentence,
    );
    let text = llm_error(out).to_string();
    assert!(
        text.contains("HTTP 401") && text.contains("Incorrect API key"),
        "{text}"
    );
    assert!(text.contains("PREFSCHED_LLM_API_KEY"), "{text}");
    // 2 MiB of answer, 1 MiB allowed.
    let huge = format!(
        "{{\"choices\": [{{\"message\": {{\"content\": \"{}\"}}}}]}}",
        "x".repeat(2 << 20)
    );
    let (out, _) = translate(vec![Reply::Send(200, huge)], sentence);
    let e = llm_error(out);
    assert!(
        matches!(e, LlmError::TooLarge { limit: 1048576, .. }),
        "{e}"
    );
    // An answer after 2 s, with a 300 ms time-out.
    let (base, _) = serve(vec![Reply::Slow(
        Duration::from_secs(2),
        recording("template_early_red.json"),
    )]);
    let mut config = LlmConfig::new(&base, "test-model", None);
    config.timeout = Duration::from_millis(300);
    let started = Instant::now();
    let e = LlmTranslator::new(config)
        .translate(&case_study(), sentence)
        .unwrap_err();
    assert!(started.elapsed() < Duration::from_millis(1500));
    assert!(
        matches!(e, TranslateError::Llm(LlmError::Timeout { .. })),
        "{e}"
    );
    assert!(e.to_string().contains("did not answer within 0.3 s"), "{e}");
    // Nothing listens on the port.
    let port = TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let base = format!("http://127.0.0.1:{port}/v1");
    let e = translator(&base)
        .translate(&case_study(), sentence)
        .unwrap_err();
    assert!(
        matches!(e, TranslateError::Llm(LlmError::Down { .. })),
        "{e}"
    );
    assert!(
        e.to_string()
            .contains(&format!("LLM endpoint {base}/chat/completions is down")),
        "{e}"
    );
    // Not a chat-completions reply at all.
    let (out, _) = translate(vec![Reply::Send(200, "{\"hello\": 1}".into())], sentence);
    assert!(matches!(llm_error(out), LlmError::Protocol { .. }));
}

#[test]
fn configuration_from_the_environment() {
    let env = |pairs: &'static [(&'static str, &'static str)]| {
        move |k: &str| {
            pairs
                .iter()
                .find(|(n, _)| *n == k)
                .map(|(_, v)| v.to_string())
        }
    };
    let e = LlmConfig::from_lookup(env(&[])).unwrap_err();
    assert!(e.to_string().contains("PREFSCHED_LLM_MODEL"), "{e}");
    let e = LlmConfig::from_lookup(env(&[("PREFSCHED_LLM_MODEL", "gpt-4o")])).unwrap_err();
    assert!(e.to_string().contains("OPENAI_API_KEY"), "{e}");
    let c = LlmConfig::from_lookup(env(&[
        ("PREFSCHED_LLM_MODEL", "gpt-4o"),
        ("OPENAI_API_KEY", "sk-x"),
    ]))
    .unwrap();
    assert_eq!(c.endpoint(), "https://api.openai.com/v1/chat/completions");
    assert_eq!(c.api_key.as_deref(), Some("sk-x"));
    assert!(
        !format!("{c:?}").contains("sk-x"),
        "the key is never printed"
    );
    let c = LlmConfig::from_lookup(env(&[
        ("PREFSCHED_LLM_MODEL", "llama3.1"),
        ("PREFSCHED_LLM_BASE_URL", "http://localhost:11434/v1/"),
        ("PREFSCHED_LLM_TIMEOUT", "2.5"),
        ("PREFSCHED_LLM_STRUCTURED", "0"),
    ]))
    .unwrap();
    assert_eq!(c.endpoint(), "http://localhost:11434/v1/chat/completions");
    assert_eq!(
        (c.api_key, c.timeout, c.structured_output),
        (None, Duration::from_millis(2500), false)
    );
    let e = LlmConfig::from_lookup(env(&[
        ("PREFSCHED_LLM_MODEL", "m"),
        ("PREFSCHED_LLM_BASE_URL", "ftp://x"),
    ]))
    .unwrap_err();
    assert!(e.to_string().contains("http://"), "{e}");
    let e = LlmConfig::from_lookup(env(&[
        ("PREFSCHED_LLM_MODEL", "m"),
        ("PREFSCHED_LLM_BASE_URL", "http://x"),
        ("PREFSCHED_LLM_TIMEOUT", "soon"),
    ]))
    .unwrap_err();
    assert!(e.to_string().contains("PREFSCHED_LLM_TIMEOUT"), "{e}");
}
