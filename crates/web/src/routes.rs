//! Routes and handlers.
//!
//! | route | what |
//! |---|---|
//! | `GET /` | start page: the case study, an upload, the sessions so far |
//! | `POST /sessions/case-study` | new session on the bundled case study; round 0 starts |
//! | `POST /sessions/upload` | new session on an uploaded instance (multipart `instance`) |
//! | `GET /sessions/{id}?round=&color=&x=&y=` | the round view |
//! | `POST /sessions/{id}/say` | `sentence`, `translator` (`offline`/`llm`): echo, pending |
//! | `POST /sessions/{id}/answer` | `utterance`, `action` (`confirm`/`reject`), `weight`, `hard` |
//! | `POST /sessions/{id}/prefs/{n}` | `action` (`save`/`remove`), `weight`, `hard` |
//! | `POST /sessions/{id}/rounds` | start the next round (runs on the worker pool) |
//! | `POST /sessions/{id}/cancel` | stop the running round, keeping its plans |
//! | `GET /sessions/{id}/status` | JSON: the running round's progress, rounds stored |
//! | `GET /sessions/{id}/compare?round=&a=&b=` | two plans side by side |
//! | `POST /sessions/{id}/pick` | `round`, `plan`: the final schedule |
//! | `GET /sessions/{id}/chosen.json`, `chosen.svg` | download the pick |
//! | `GET /sessions/{id}/export.json` | the whole session |
//!
//! Every store access and every page that draws charts runs on the blocking pool; forms
//! answer with a redirect (303) on success and with the page and its message (422) on bad
//! input, so a mistake never costs the session.

use std::collections::HashMap;

use axum::extract::multipart::MultipartRejection;
use axum::extract::rejection::FormRejection;
use axum::extract::{DefaultBodyLimit, Form, Multipart, Path, Query, State};
use axum::http::{header, StatusCode};
use axum::response::{Html, IntoResponse, Redirect, Response};
use axum::routing::{get, post};
use axum::{Json, Router};
use prefsched_cp::{backend_for, Status};
use prefsched_plan::PlanError;
use prefsched_prefs::{LlmTranslator, OfflineTranslator};
use prefsched_session::{RoundEvent, Session, SessionError, SessionId};
use serde_json::json;

use crate::html::{Notice, SCRIPT};
use crate::jobs::WhyAnswer;
use crate::pages::{self, ViewQuery};
use crate::AppState;

/// Largest request body (an uploaded instance).
const MAX_BODY: usize = 8 << 20;

/// The application's routes.
pub(crate) fn router(state: AppState) -> Router {
    Router::new()
        .route("/", get(index))
        .route("/app.js", get(script))
        .route("/sessions/case-study", post(create_case_study))
        .route("/sessions/upload", post(create_upload))
        .route("/sessions/{id}", get(view))
        .route("/sessions/{id}/say", post(say))
        .route("/sessions/{id}/answer", post(answer))
        .route("/sessions/{id}/prefs/{n}", post(edit_preference))
        .route("/sessions/{id}/rounds", post(start_round))
        .route("/sessions/{id}/cancel", post(cancel))
        .route("/sessions/{id}/status", get(status))
        .route("/sessions/{id}/compare", get(compare))
        .route("/sessions/{id}/pick", post(pick))
        .route("/sessions/{id}/why", post(why))
        .route("/sessions/{id}/chosen.json", get(chosen_json))
        .route("/sessions/{id}/chosen.svg", get(chosen_svg))
        .route("/sessions/{id}/export.json", get(export))
        .fallback(not_found)
        .layer(DefaultBodyLimit::max(MAX_BODY))
        .with_state(state)
}

/// Why a request failed.
#[derive(Debug)]
enum Failure {
    /// No such session or resource (404).
    NotFound(String),
    /// The person's input was wrong (422); shown on the page it came from.
    Bad(String),
    /// The server could not do it (the database, the solver library): 500, with the reason.
    Internal(String),
}

impl From<SessionError> for Failure {
    fn from(e: SessionError) -> Failure {
        use SessionError as E;
        match e {
            E::UnknownSession(_) => Failure::NotFound(e.to_string()),
            E::BadInstance(_)
            | E::BadSettings(_)
            | E::BadInput(_)
            | E::NotUnderstood(_)
            | E::Preference(_)
            | E::Conflict { .. }
            | E::StoppedBeforeAnyPlan => Failure::Bad(e.to_string()),
            _ => Failure::Internal(e.to_string()),
        }
    }
}

impl Failure {
    fn message(&self) -> &str {
        match self {
            Failure::NotFound(m) | Failure::Bad(m) | Failure::Internal(m) => m,
        }
    }

    fn status(&self) -> StatusCode {
        match self {
            Failure::NotFound(_) => StatusCode::NOT_FOUND,
            Failure::Bad(_) => StatusCode::UNPROCESSABLE_ENTITY,
            Failure::Internal(_) => StatusCode::INTERNAL_SERVER_ERROR,
        }
    }
}

impl IntoResponse for Failure {
    fn into_response(self) -> Response {
        let title = match self {
            Failure::NotFound(_) => "Not found",
            Failure::Bad(_) => "Cannot do that",
            Failure::Internal(_) => "Server problem",
        };
        (
            self.status(),
            Html(pages::error_page(title, self.message())),
        )
            .into_response()
    }
}

/// Run `f` on the blocking pool.
async fn blocking<T, F>(f: F) -> Result<T, Failure>
where
    T: Send + 'static,
    F: FnOnce() -> Result<T, Failure> + Send + 'static,
{
    tokio::task::spawn_blocking(f)
        .await
        .unwrap_or_else(|e| Err(Failure::Internal(format!("the request failed: {e}"))))
}

fn parse_id(raw: &str) -> Result<SessionId, Failure> {
    raw.parse::<SessionId>()
        .map_err(|_| Failure::NotFound(format!("there is no session {raw:?}")))
}

fn to_session(id: SessionId) -> Response {
    Redirect::to(&format!("/sessions/{id}")).into_response()
}

/// A form's fields; a body that is not a form is bad input.
fn fields(form: FormBody) -> Result<HashMap<String, String>, Failure> {
    form.map(|Form(f)| f)
        .map_err(|e| Failure::Bad(format!("the form could not be read: {e}")))
}

/// A whole number field (`what` names it in the message).
fn number<T: std::str::FromStr>(
    f: &HashMap<String, String>,
    key: &str,
    what: &str,
) -> Result<T, Failure> {
    let raw = f.get(key).map(|s| s.trim()).unwrap_or("");
    raw.parse()
        .map_err(|_| Failure::Bad(format!("{what} must be a whole number, got {raw:?}")))
}

async fn index(State(st): State<AppState>) -> Response {
    index_with(st, None, StatusCode::OK).await
}

async fn index_with(st: AppState, notice: Option<Notice>, code: StatusCode) -> Response {
    let store = st.store.clone();
    match blocking(move || store.list().map_err(Failure::from)).await {
        Ok(list) => (code, Html(pages::index(&list, notice.as_ref()))).into_response(),
        Err(e) => e.into_response(),
    }
}

async fn script() -> Response {
    (
        [(header::CONTENT_TYPE, "text/javascript; charset=utf-8")],
        SCRIPT,
    )
        .into_response()
}

async fn not_found() -> Response {
    Failure::NotFound("there is no such page".into()).into_response()
}

/// Create a session from instance text and start its first round.
async fn create(st: AppState, text: String, label: String) -> Response {
    let store = st.store.clone();
    let settings = st.config.settings.clone();
    let made = blocking(move || {
        store
            .create_from_json(&text, &label, settings, "")
            .map(|s| s.id())
            .map_err(Failure::from)
    })
    .await;
    match made {
        Ok(id) => {
            // The session exists even if the round cannot start; its page says why.
            let _ = launch_round(&st, id).await;
            to_session(id)
        }
        Err(Failure::Bad(m)) => {
            index_with(st, Some(Notice::error(m)), StatusCode::UNPROCESSABLE_ENTITY).await
        }
        Err(e) => e.into_response(),
    }
}

async fn create_case_study(State(st): State<AppState>) -> Response {
    create(
        st,
        prefsched_session::CASE_STUDY_JSON.to_string(),
        "case-study.json".into(),
    )
    .await
}

async fn create_upload(
    State(st): State<AppState>,
    multipart: Result<Multipart, MultipartRejection>,
) -> Response {
    let bad = |m: String| Notice::error(m);
    let mut multipart = match multipart {
        Ok(m) => m,
        Err(e) => {
            return index_with(
                st,
                Some(bad(format!("the upload could not be read: {e}"))),
                StatusCode::UNPROCESSABLE_ENTITY,
            )
            .await
        }
    };
    let mut file: Option<(String, Vec<u8>)> = None;
    loop {
        match multipart.next_field().await {
            Ok(Some(field)) => {
                if field.name() != Some("instance") {
                    continue;
                }
                let name = field.file_name().unwrap_or("instance.json").to_string();
                match field.bytes().await {
                    Ok(b) => file = Some((name, b.to_vec())),
                    Err(e) => {
                        let msg = format!(
                            "the file could not be read (at most {} MiB): {e}",
                            MAX_BODY >> 20
                        );
                        return index_with(st, Some(bad(msg)), StatusCode::UNPROCESSABLE_ENTITY)
                            .await;
                    }
                }
            }
            Ok(None) => break,
            Err(e) => {
                let msg = format!(
                    "the upload could not be read (at most {} MiB): {e}",
                    MAX_BODY >> 20
                );
                return index_with(st, Some(bad(msg)), StatusCode::UNPROCESSABLE_ENTITY).await;
            }
        }
    }
    let Some((name, bytes)) = file.filter(|(_, b)| !b.is_empty()) else {
        return index_with(
            st,
            Some(bad("choose an instance file (JSON) to upload".into())),
            StatusCode::UNPROCESSABLE_ENTITY,
        )
        .await;
    };
    let Ok(text) = String::from_utf8(bytes) else {
        return index_with(
            st,
            Some(bad(format!("{name} is not a text file (UTF-8 JSON)"))),
            StatusCode::UNPROCESSABLE_ENTITY,
        )
        .await;
    };
    create(st, text, name).await
}

/// The round view with an optional message; `sentence` refills the preference box.
async fn render(
    st: &AppState,
    id: SessionId,
    q: ViewQuery,
    notice: Option<Notice>,
    sentence: String,
    code: StatusCode,
) -> Response {
    let store = st.store.clone();
    let progress = st.jobs.progress(id.0);
    let failure = st.jobs.take_failure(id.0);
    let notes = pages::Notes {
        conflict: st.jobs.conflict(id.0),
        why: st.jobs.why(id.0),
    };
    let llm = st.config.llm.as_ref().map(|_| ()).map_err(Clone::clone);
    let page = blocking(move || {
        let session = store.load(id)?;
        let notice = notice.or_else(|| failure.map(Notice::error));
        Ok(pages::session_page(
            &session,
            &q,
            &progress,
            notice.as_ref(),
            &sentence,
            &llm,
            &notes,
        ))
    })
    .await;
    match page {
        Ok(html) => (code, Html(html)).into_response(),
        Err(e) => e.into_response(),
    }
}

/// Answer a form of session `id`: on success redirect to `then` (default: the session page),
/// on bad input show the session page with the message.
async fn answer_form(
    st: &AppState,
    id: SessionId,
    outcome: Result<Option<String>, Failure>,
    sentence: String,
) -> Response {
    match outcome {
        Ok(Some(then)) => Redirect::to(&then).into_response(),
        Ok(None) => to_session(id),
        Err(Failure::Bad(m)) => {
            render(
                st,
                id,
                ViewQuery::default(),
                Some(Notice::error(m)),
                sentence,
                StatusCode::UNPROCESSABLE_ENTITY,
            )
            .await
        }
        Err(e) => e.into_response(),
    }
}

fn view_query(q: &HashMap<String, String>) -> ViewQuery {
    let text = |k: &str| q.get(k).filter(|v| !v.is_empty()).cloned();
    ViewQuery {
        round: q.get("round").and_then(|r| r.trim().parse().ok()),
        color: text("color"),
        x: text("x"),
        y: text("y"),
    }
}

async fn view(
    State(st): State<AppState>,
    Path(id): Path<String>,
    Query(q): Query<HashMap<String, String>>,
) -> Response {
    match parse_id(&id) {
        Ok(id) => render(&st, id, view_query(&q), None, String::new(), StatusCode::OK).await,
        Err(e) => e.into_response(),
    }
}

/// Load session `id`, change it with `f` and return where to go next.
async fn change<F>(st: &AppState, id: SessionId, f: F) -> Result<Option<String>, Failure>
where
    F: FnOnce(&mut Session) -> Result<Option<String>, Failure> + Send + 'static,
{
    let store = st.store.clone();
    blocking(move || {
        let mut s = store.load(id)?;
        f(&mut s)
    })
    .await
}

/// A form's body, as axum hands it over.
type FormBody = Result<Form<HashMap<String, String>>, FormRejection>;

/// Answer a form posted to session `raw`: read its fields, change the session with `f` (given
/// the fields; it returns where to go next, `None`: the session page) and answer as
/// [`answer_form`] does. On bad input the field `refill` (if any) refills the preference box.
async fn change_by_form<F>(
    st: &AppState,
    raw: &str,
    form: FormBody,
    refill: Option<&str>,
    f: F,
) -> Response
where
    F: FnOnce(&mut Session, &HashMap<String, String>) -> Result<Option<String>, Failure>
        + Send
        + 'static,
{
    let id = match parse_id(raw) {
        Ok(id) => id,
        Err(e) => return e.into_response(),
    };
    let fields = match fields(form) {
        Ok(f) => f,
        Err(e) => return answer_form(st, id, Err(e), String::new()).await,
    };
    let sentence = refill
        .and_then(|k| fields.get(k).cloned())
        .unwrap_or_default();
    let outcome = change(st, id, move |s| f(s, &fields)).await;
    answer_form(st, id, outcome, sentence).await
}

async fn say(State(st): State<AppState>, Path(id): Path<String>, form: FormBody) -> Response {
    let config = st.config.llm.clone();
    change_by_form(&st, &id, form, Some("sentence"), move |s, f| {
        let text = f.get("sentence").cloned().unwrap_or_default();
        match f.get("translator").map(String::as_str) {
            Some("llm") => {
                let config = config.map_err(|e| {
                    Failure::Bad(format!("the language model is not available: {e}"))
                })?;
                let t = LlmTranslator::new(config);
                s.say(&text, &t, &t.config().name())?;
            }
            None | Some("offline") => {
                s.say(&text, &OfflineTranslator, "offline")?;
            }
            Some(other) => {
                return Err(Failure::Bad(format!(
                    "translator: {:?} is not one; choose offline or llm",
                    other.chars().take(40).collect::<String>()
                )))
            }
        }
        Ok(None)
    })
    .await
}

/// `weight` (blank: keep) and `hard` (a checkbox: present or not) of a form.
fn weight_and_hard(f: &HashMap<String, String>) -> Result<(Option<i64>, bool), Failure> {
    let weight = match f.get("weight").map(|w| w.trim()) {
        None | Some("") => None,
        Some(_) => Some(number::<i64>(f, "weight", "the weight")?),
    };
    Ok((weight, f.contains_key("hard")))
}

/// The confirm form's hardness: a `hardness` choice (a sentence that says several things:
/// `as-said` keeps each one's own, `hard` / `soft` sets all), else the `hard` checkbox.
fn hardness(f: &HashMap<String, String>) -> Result<Option<bool>, Failure> {
    match f.get("hardness").map(|h| h.trim()) {
        None => Ok(Some(f.contains_key("hard"))),
        Some("as-said" | "") => Ok(None),
        Some("hard") => Ok(Some(true)),
        Some("soft") => Ok(Some(false)),
        Some(other) => Err(Failure::Bad(format!(
            "hardness {other:?}: expected as-said, hard or soft"
        ))),
    }
}

async fn answer(State(st): State<AppState>, Path(id): Path<String>, form: FormBody) -> Response {
    change_by_form(&st, &id, form, None, |s, f| {
        let u: usize = number(f, "utterance", "the utterance")?;
        match f.get("action").map(String::as_str) {
            Some("reject") => s.reject(u)?,
            _ => {
                let (weight, _) = weight_and_hard(f)?;
                s.confirm(u, weight, hardness(f)?)?;
            }
        }
        Ok(None)
    })
    .await
}

async fn edit_preference(
    State(st): State<AppState>,
    Path((id, n)): Path<(String, String)>,
    form: FormBody,
) -> Response {
    // A conflict found by the last round may no longer hold once a preference changes.
    if let Ok(sid) = parse_id(&id) {
        st.jobs.set_conflict(sid.0, None);
    }
    change_by_form(&st, &id, form, None, move |s, f| {
        let n: usize = n
            .trim()
            .parse()
            .map_err(|_| Failure::Bad(format!("no preference {n:?}")))?;
        match f.get("action").map(String::as_str) {
            Some("remove") => s.remove_preference(n)?,
            _ => {
                let (weight, hard) = weight_and_hard(f)?;
                s.edit_preference(n, weight, Some(hard))?;
            }
        }
        Ok(None)
    })
    .await
}

/// Register and start the next round of `id` on the worker pool.
async fn launch_round(st: &AppState, id: SessionId) -> Result<(), Failure> {
    let store = st.store.clone();
    let (settings, pending) = blocking(move || {
        let s = store.load(id)?;
        let pending: Vec<String> = s
            .utterances()
            .iter()
            .filter(|u| u.verdict == prefsched_session::Verdict::Pending)
            .map(|u| u.text.clone())
            .collect();
        Ok((s.settings().clone(), pending))
    })
    .await?;
    // A sentence typed but not confirmed is not in force: starting the round anyway would
    // leave it out without a word.
    if let Some(text) = pending.first() {
        return Err(Failure::Bad(format!(
            "“{text}” is not confirmed yet: confirm it (or “Not what I meant”) before the next \
             round"
        )));
    }
    let steps = settings.k + 2;
    let Some((stop, reporter)) = st.jobs.register(id.0, steps) else {
        return Err(Failure::Bad(
            "a round of this session is already running: wait for it or cancel it".into(),
        ));
    };
    let store = st.store.clone();
    let conflicts = st.jobs.clone();
    st.jobs.spawn(id.0, move || {
        if stop.is_stopped() {
            return Err("the round was cancelled before it started; nothing was stored".into());
        }
        let mut session = store.load(id).map_err(|e| e.to_string())?;
        let (backend, _) = backend_for(settings.backend).map_err(|e| e.to_string())?;
        // The round announces its steps (with one per aimed solve) when it starts.
        let mut steps = steps;
        let k = settings.k;
        let mut on_event = |ev: RoundEvent| match ev {
            RoundEvent::Started { steps: all } => {
                steps = all;
                reporter.report(0, steps, "finding the optimal makespan".into())
            }
            RoundEvent::SolveStarted { solve: 0, .. } => {
                reporter.report(0, steps, "finding the optimal makespan".into())
            }
            RoundEvent::SolveStarted { solve, of } => {
                reporter.report(solve, steps, format!("diverse round {solve} of {of}"))
            }
            RoundEvent::SolveDone { solve, plans, .. } => {
                reporter.report(solve + 1, steps, format!("{plans} plans found so far"))
            }
            RoundEvent::Aiming { directions } => reporter.report(
                k + 1,
                steps,
                format!("aimed solves: 0 of {directions} done"),
            ),
            RoundEvent::Aimed { done, of } => reporter.report(
                k + 1 + done,
                steps,
                format!("aimed solves: {done} of {of} done"),
            ),
            RoundEvent::Selecting { plans } => reporter.report(
                steps.saturating_sub(1),
                steps,
                format!("choosing the plans to show among {plans}"),
            ),
            RoundEvent::Finished { .. } => reporter.report(steps, steps, "done".into()),
        };
        match session.run_round(backend.as_ref(), Some(&stop), &mut on_event) {
            Ok(_) => {
                conflicts.set_conflict(id.0, None);
                Ok(())
            }
            Err(SessionError::Plan(PlanError::NoPlan {
                status: Status::Infeasible,
            })) => {
                let found = prefsched_session::hard_conflict(
                    session.problem(),
                    session.settings(),
                    &session.in_force(),
                    backend.as_ref(),
                )
                .ok()
                .flatten();
                conflicts.set_conflict(id.0, found.clone());
                Err(match found {
                    Some(_) => "no plan meets the hard preferences: see why beside them".into(),
                    None => "no plan meets the preferences within the bound".into(),
                })
            }
            Err(SessionError::StoppedBeforeAnyPlan) => {
                Err("the round was cancelled before any plan was found; nothing was stored".into())
            }
            Err(e) => Err(format!("the round failed: {e}")),
        }
    });
    Ok(())
}

/// `POST /sessions/{id}/why` (round, plan): what each preference in force costs that plan,
/// re-solved without each one on the solver pool (time-boxed), then the session page with the
/// answer.
async fn why(State(st): State<AppState>, Path(id): Path<String>, form: FormBody) -> Response {
    let id = match parse_id(&id) {
        Ok(id) => id,
        Err(e) => return e.into_response(),
    };
    let outcome = async {
        let f = fields(form)?;
        let round: usize = number(&f, "round", "round")?;
        let plan: usize = number(&f, "plan", "plan")?;
        let store = st.store.clone();
        let lines = st
            .jobs
            .run_blocking(move || {
                let session = store.load(id).map_err(|e| e.to_string())?;
                let r = session
                    .rounds()
                    .get(round)
                    .ok_or_else(|| format!("no round {round}"))?;
                let (backend, _) =
                    backend_for(session.settings().backend).map_err(|e| e.to_string())?;
                prefsched_session::why(session.problem(), r, plan, backend.as_ref(), None)
                    .map(|w| w.lines)
                    .map_err(|e| e.to_string())
            })
            .await
            .map_err(Failure::Bad)?;
        st.jobs.set_why(id.0, WhyAnswer { round, plan, lines });
        Ok(Some(format!("/sessions/{id}?round={round}#why")))
    }
    .await;
    answer_form(&st, id, outcome, String::new()).await
}

async fn start_round(State(st): State<AppState>, Path(id): Path<String>) -> Response {
    let id = match parse_id(&id) {
        Ok(id) => id,
        Err(e) => return e.into_response(),
    };
    let outcome = launch_round(&st, id).await.map(|()| None);
    answer_form(&st, id, outcome, String::new()).await
}

async fn cancel(State(st): State<AppState>, Path(id): Path<String>) -> Response {
    let id = match parse_id(&id) {
        Ok(id) => id,
        Err(e) => return e.into_response(),
    };
    // An unknown session is a 404 here, not a redirect to a page that does not exist.
    let store = st.store.clone();
    if let Err(e) = blocking(move || Ok(store.info(id).map(|_| ())?)).await {
        return e.into_response();
    }
    st.jobs.cancel(id.0);
    to_session(id)
}

async fn status(State(st): State<AppState>, Path(id): Path<String>) -> Response {
    // A JSON endpoint: every error is JSON too, a malformed id as much as an unknown one.
    let id = match parse_id(&id) {
        Ok(id) => id,
        Err(e) => return (e.status(), Json(json!({ "error": e.message() }))).into_response(),
    };
    let progress = st.jobs.progress(id.0);
    let failure = st.jobs.peek_failure(id.0);
    let store = st.store.clone();
    let counts = blocking(move || {
        let s = store.info(id)?;
        Ok((s.rounds, s.active_preferences, s.chosen.is_some()))
    })
    .await;
    match counts {
        Ok((rounds, preferences, picked)) => Json(json!({
            "running": progress.running,
            "queued": progress.queued,
            "done": progress.done,
            "steps": progress.steps,
            "message": progress.message,
            "cancelled": progress.cancelled,
            "rounds": rounds,
            "preferences": preferences,
            "picked": picked,
            "failure": failure,
        }))
        .into_response(),
        Err(e) => (e.status(), Json(json!({ "error": e.message() }))).into_response(),
    }
}

async fn compare(
    State(st): State<AppState>,
    Path(id): Path<String>,
    Query(q): Query<HashMap<String, String>>,
) -> Response {
    let id = match parse_id(&id) {
        Ok(id) => id,
        Err(e) => return e.into_response(),
    };
    let store = st.store.clone();
    let q2 = q.clone();
    let page = blocking(move || {
        let s = store.load(id)?;
        let last = s.rounds().len().checked_sub(1);
        let r = match q2.get("round") {
            Some(_) => number::<usize>(&q2, "round", "the round")?,
            None => last.ok_or_else(|| Failure::Bad("no round has run yet".into()))?,
        };
        let round = s
            .rounds()
            .get(r)
            .ok_or_else(|| Failure::Bad(format!("there is no round {r}")))?;
        let a: usize = number(&q2, "a", "plan A")?;
        let b: usize = number(&q2, "b", "plan B")?;
        for p in [a, b] {
            if p >= round.plans.len() {
                return Err(Failure::Bad(format!(
                    "round {r} has no plan {p} (it has {})",
                    round.plans.len()
                )));
            }
        }
        Ok(pages::compare_page(
            &s,
            round,
            a,
            b,
            q2.get("color").map(String::as_str),
        ))
    })
    .await;
    match page {
        Ok(html) => Html(html).into_response(),
        Err(Failure::Bad(m)) => {
            render(
                &st,
                id,
                view_query(&q),
                Some(Notice::error(m)),
                String::new(),
                StatusCode::UNPROCESSABLE_ENTITY,
            )
            .await
        }
        Err(e) => e.into_response(),
    }
}

async fn pick(State(st): State<AppState>, Path(id): Path<String>, form: FormBody) -> Response {
    change_by_form(&st, &id, form, None, |s, f| {
        let round: usize = number(f, "round", "the round")?;
        let plan: usize = number(f, "plan", "the plan")?;
        s.pick(round, plan)?;
        Ok(Some(format!("/sessions/{}?round={round}", s.id())))
    })
    .await
}

/// A download of session `id` made by `f` (`None`: nothing picked yet).
async fn download<F>(
    st: AppState,
    id: String,
    content_type: &'static str,
    file: &'static str,
    f: F,
) -> Response
where
    F: FnOnce(&Session) -> Option<String> + Send + 'static,
{
    let id = match parse_id(&id) {
        Ok(id) => id,
        Err(e) => return e.into_response(),
    };
    let store = st.store.clone();
    let body = blocking(move || {
        let s = store.load(id)?;
        f(&s).ok_or_else(|| {
            Failure::NotFound("no schedule has been picked in this session yet".into())
        })
    })
    .await;
    match body {
        Ok(body) => (
            [
                (header::CONTENT_TYPE, content_type.to_string()),
                (
                    header::CONTENT_DISPOSITION,
                    format!("attachment; filename=\"prefsched-session-{id}-{file}\""),
                ),
            ],
            body,
        )
            .into_response(),
        Err(e) => e.into_response(),
    }
}

async fn chosen_json(State(st): State<AppState>, Path(id): Path<String>) -> Response {
    download(st, id, "application/json", "schedule.json", |s| {
        s.chosen_json()
            .and_then(|v| serde_json::to_string_pretty(&v).ok())
    })
    .await
}

async fn chosen_svg(
    State(st): State<AppState>,
    Path(id): Path<String>,
    Query(q): Query<HashMap<String, String>>,
) -> Response {
    let color = q.get("color").cloned();
    download(st, id, "image/svg+xml", "schedule.svg", move |s| {
        pages::chosen_svg(s, color.as_deref())
    })
    .await
}

async fn export(State(st): State<AppState>, Path(id): Path<String>) -> Response {
    download(st, id, "application/json", "export.json", |s| {
        serde_json::to_string_pretty(&s.export_json()).ok()
    })
    .await
}
