//! The pages: the start page, a session's round view, the side-by-side comparison, and the
//! downloads of the picked schedule. Everything here is a pure function of stored data (and
//! the running round's progress), so each page is testable without a server.

use std::fmt::Write as _;

use prefsched_model::{words::count, Problem};
use prefsched_render::ColorKey;
use prefsched_session::{Round, Session, SessionInfo, Verdict};

use crate::charts::{self, Axis, Point, PrefName};
use crate::html::{esc, options, page, Notice};
use crate::jobs::{RoundProgress, WhyAnswer};

/// What the round view shows: the round, the colour feature, the scatter's axes.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub(crate) struct ViewQuery {
    /// Round index (default: the latest).
    pub(crate) round: Option<usize>,
    /// Colour feature (`none`: one colour; default: the first feature in name order).
    pub(crate) color: Option<String>,
    /// Scatter x axis ([`Axis::key`]).
    pub(crate) x: Option<String>,
    /// Scatter y axis.
    pub(crate) y: Option<String>,
}

/// The start page: start from the case study or an uploaded file; the sessions so far.
pub(crate) fn index(sessions: &[SessionInfo], notice: Option<&Notice>) -> String {
    let mut body = String::from(
        r#"<h1>Shape a team schedule with your preferences</h1>
<p class="muted">Each round shows a few diverse schedules of the same tasks. Say in plain words what you would like; the next round takes it into account. Pick the schedule you want when you are happy.</p>
<div class="row">
<div class="panel"><h2>The paper's case study</h2>
<p>4 robots and 1 person build four assemblies (red, green, orange, blue): 44 tasks.</p>
<form method="post" action="/sessions/case-study"><button type="submit" id="start-case-study">Start with the case study</button></form></div>
<div class="panel"><h2>Your own instance</h2>
<p>An instance JSON file (agents, tasks with features, precedences or an HTN).</p>
<form method="post" action="/sessions/upload" enctype="multipart/form-data" id="upload">
<input type="file" name="instance" accept=".json,application/json" required>
<button type="submit">Upload and start</button></form></div>
</div>"#,
    );
    if !sessions.is_empty() {
        body.push_str(
            r#"<h2>Sessions</h2><table id="sessions"><tr><th>session</th><th>name</th><th class="num">rounds</th><th class="num">preferences</th><th>picked</th></tr>"#,
        );
        for s in sessions {
            let _ = write!(
                body,
                r#"<tr><td><a href="/sessions/{id}">#{id}</a></td><td>{}</td><td class="num">{}</td><td class="num">{}</td><td>{}</td></tr>"#,
                esc(&s.name),
                s.rounds,
                s.active_preferences,
                s.chosen
                    .map_or_else(String::new, |c| format!("in round {}", c.round)),
                id = s.id
            );
        }
        body.push_str("</table>");
    }
    page("Start", notice, &body)
}

/// The colour key for a query (an unknown feature falls back to the first one).
fn color_key(problem: &Problem, asked: Option<&str>) -> ColorKey {
    let names = problem.feature_names();
    match asked {
        Some("none") => ColorKey::new(problem, None),
        Some(f) if names.iter().any(|n| n == f) => ColorKey::new(problem, Some(f)),
        _ => ColorKey::new(problem, names.first().map(String::as_str)),
    }
}

/// Label of preference `k` in force in a round: "P1 · echo".
fn pref_label(k: usize, echo: &str) -> String {
    format!("P{} · {echo}", k + 1)
}

/// Every plan's penalties under the round's preferences (empty vectors when it had none or
/// they no longer compile).
fn all_penalties(problem: &Problem, round: &Round) -> Vec<Vec<i64>> {
    match round.compiled(problem) {
        Ok(c) if !round.preferences.is_empty() => round.plans.iter().map(|s| c.values(s)).collect(),
        _ => vec![Vec::new(); round.plans.len()],
    }
}

/// Each plan's satisfaction of each preference in force from its penalties (`None` without
/// a scale).
fn all_satisfaction(round: &Round, penalties: &[Vec<i64>]) -> Vec<Vec<Option<f64>>> {
    penalties
        .iter()
        .map(|p| {
            p.iter()
                .zip(round.scales.iter().chain(std::iter::repeat(&None)))
                .map(|(&v, s)| s.map(|s| s.satisfaction(v)))
                .collect()
        })
        .collect()
}

/// How the person knows a plan: "#2" when it is shown (its card's number), else "plan 64"
/// (its number among all the round's plans, as in the session's JSON).
fn plan_name(round: &Round, plan: usize) -> String {
    round
        .shown_position(plan)
        .map_or_else(|| format!("plan {plan}"), |k| format!("#{}", k + 1))
}

/// How a plan's card is labelled.
struct CardLabel<'a> {
    /// Its heading ("#3", "A", "Picked").
    heading: &'a str,
    /// Whether it is the picked plan.
    chosen: bool,
    /// Whether it has a "pick" button.
    with_pick: bool,
}

/// A plan's card: title, makespan, the Gantt chart and its cost breakdown.
fn plan_card(
    session: &Session,
    round: &Round,
    plan: usize,
    penalties: &[i64],
    key: &ColorKey,
    label: CardLabel<'_>,
) -> String {
    let CardLabel {
        heading,
        chosen,
        with_pick,
    } = label;
    let problem = session.problem();
    let Some(starts) = round.plans.get(plan) else {
        return String::new();
    };
    let makespan = prefsched_plan::makespan(problem, starts);
    let shown = round.shown.iter().find(|s| s.plan == plan);
    let mut s = String::new();
    let _ = write!(
        s,
        r#"<div class="plan{}" data-plan="{plan}"><div class="head"><h3 title="plan {plan} of round {r}: its number in the session's JSON">{}</h3><span>makespan <b>{makespan}</b>{}</span></div>"#,
        if chosen { " chosen" } else { "" },
        esc(heading),
        shown.map_or_else(String::new, |sh| format!(
            " · stands for {} plan{}",
            sh.cluster_size,
            if sh.cluster_size == 1 { "" } else { "s" }
        )),
        r = round.index,
    );
    if shown.is_some_and(|sh| sh.kept) {
        let _ = write!(
            s,
            r#"<div class="kept">kept: {}</div>"#,
            round.carried_words()
        );
    }
    if let Some(sh) = shown.filter(|sh| !sh.description.is_empty()) {
        let _ = write!(
            s,
            r#"<div class="muted description">{}</div>"#,
            esc(&sh.description)
        );
    }
    let _ = write!(
        s,
        r#"<div class="body"><div class="chart">{}</div><div class="side">"#,
        charts::gantt(
            problem,
            starts,
            key,
            &format!("{heading} · makespan {makespan}"),
            round.bound,
        )
    );
    // How well each preference is met, as bars (100 % = its best within the bound, 0 % = as
    // without preferences); the solver's arithmetic behind a "details" toggle.
    let compiled = round.compiled(problem).ok();
    let sat = compiled
        .as_ref()
        .map(|c| c.satisfaction(starts))
        .unwrap_or_default();
    if !round.preferences.is_empty() {
        s.push_str(r#"<div class="satisfaction">"#);
        for (k, p) in round.preferences.iter().enumerate() {
            let lambda = penalties.get(k).copied().unwrap_or(0);
            let (width, text, class) = if p.preference.enforced() {
                if lambda == 0 {
                    (100.0, "met".to_string(), "met")
                } else {
                    (0.0, "missed".to_string(), "missed")
                }
            } else {
                match sat.get(k).copied().flatten() {
                    Some(x) => (
                        (x * 100.0).clamp(0.0, 100.0),
                        prefsched_prefs::report::percent(x),
                        if x < 0.0 { "missed" } else { "" },
                    ),
                    None => (0.0, format!("λ {lambda}"), ""),
                }
            };
            let _ = write!(
                s,
                r#"<div class="sat-row" data-pref="{k}"><div class="sat-label">{}</div><div class="sat-bar {class}"><span style="width:{width:.0}%"></span></div><div class="sat-pct">{}</div></div>"#,
                esc(&pref_label(k, &p.echo)),
                esc(&text)
            );
            // What that is on this plan's chart ("tasks with assembly = red: the last ends
            // at 79").
            if let Some(words) =
                prefsched_prefs::report::on_the_chart(problem, &p.preference, starts)
            {
                let _ = write!(s, r#"<div class="sat-note">{}</div>"#, esc(&words));
            }
        }
        s.push_str("</div>");
    }
    s.push_str(r#"<details class="arithmetic"><summary>details</summary>"#);
    s.push_str(r#"<table class="breakdown"><tr><th>cost of</th><th class="num">weight</th><th class="num">λ</th><th class="num">c·λ</th></tr>"#);
    let _ = write!(
        s,
        r#"<tr><td>makespan</td><td></td><td class="num">{makespan}</td><td></td></tr>"#
    );
    let mut weighted = 0i64;
    for (k, p) in round.preferences.iter().enumerate() {
        let lambda = penalties.get(k).copied().unwrap_or(0);
        let hard = p.preference.enforced();
        let w = p.preference.weight;
        // c: the weight over the preference's range (scale-free) or the weight (raw).
        let c = compiled
            .as_ref()
            .and_then(|c| c.coefficients.get(k).copied())
            .unwrap_or(w);
        if !hard {
            weighted = weighted.saturating_add(c.saturating_mul(lambda));
        }
        let scale = round
            .scales
            .get(k)
            .copied()
            .flatten()
            .map_or_else(String::new, |sc| {
                format!(" (best {}, without preferences {})", sc.best, sc.baseline)
            });
        let _ = write!(
            s,
            r#"<tr><td>{}{}</td><td class="num">{}</td><td class="num">{lambda}</td><td class="num">{}</td></tr>"#,
            esc(&pref_label(k, &p.echo)),
            esc(&scale),
            if hard {
                "hard".to_string()
            } else {
                w.to_string()
            },
            if hard {
                "–".to_string()
            } else {
                c.saturating_mul(lambda).to_string()
            },
        );
    }
    if !round.preferences.is_empty() {
        let _ = write!(
            s,
            r#"<tr><td>cost = makespan + W·Σ c·λ (W = {}; c = weight over the preference's range)</td><td></td><td></td><td class="num">{}</td></tr>"#,
            round.scale,
            makespan.saturating_add(round.scale.saturating_mul(weighted))
        );
    }
    s.push_str("</table></details>");
    if with_pick && !round.preferences.is_empty() {
        let _ = write!(
            s,
            r#"<form method="post" action="/sessions/{id}/why" class="why"><input type="hidden" name="round" value="{r}"><input type="hidden" name="plan" value="{plan}"><button type="submit" class="secondary">What does each preference cost?</button></form>"#,
            id = session.id(),
            r = round.index,
        );
    }
    if with_pick {
        let _ = write!(
            s,
            r#"<form method="post" action="/sessions/{id}/pick" class="pick"><input type="hidden" name="round" value="{r}"><input type="hidden" name="plan" value="{plan}"><button type="submit" class="secondary">{}</button></form>"#,
            if chosen {
                "Picked ✓"
            } else {
                "Pick this schedule"
            },
            id = session.id(),
            r = round.index,
        );
    }
    s.push_str("</div></div></div>");
    s
}

/// The progress box of a running round (polled by the script; refreshed without it).
fn progress_box(session: &Session, p: &RoundProgress) -> String {
    let id = session.id();
    format!(
        r#"<noscript><meta http-equiv="refresh" content="2"></noscript>
<div class="panel" id="progress" data-status="/sessions/{id}/status"><h2>Round {n} is running</h2>
<progress max="{max}" value="{done}"></progress> <span class="progress-text">{msg}</span>
<form method="post" action="/sessions/{id}/cancel" class="inline"><button type="submit" class="danger" id="cancel"{dis}>Cancel round</button></form>
<p class="muted">Cancelling keeps the plans found so far. Preferences said or changed now count from the next round.</p></div>"#,
        n = session.rounds().len(),
        max = p.steps,
        done = p.done,
        msg = esc(&p.message),
        dis = if p.cancelled { " disabled" } else { "" },
    )
}

/// The translator choice: the language model when it is set up (then the default), else
/// offered disabled, its tooltip saying what is missing, so that nobody picks it to be told so.
fn translator_options(llm: &Result<(), String>) -> String {
    match llm {
        Ok(()) => options(
            [("offline", "offline grammar"), ("llm", "language model")],
            "llm",
        ),
        Err(why) => format!(
            r#"{}<option value="llm" disabled title="{}">language model (not set up)</option>"#,
            options([("offline", "offline grammar")], "offline"),
            esc(&format!("the language model is not available: {why}"))
        ),
    }
}

/// The preference box: say a sentence, answer what is pending, edit what is in force.
fn preference_box(
    session: &Session,
    sentence: &str,
    running: bool,
    llm: &Result<(), String>,
    conflict: Option<&str>,
) -> String {
    let id = session.id();
    let problem = session.problem();
    let mut s = String::new();
    let _ = write!(
        s,
        r#"<div class="panel" id="preferences"><h2>Your preferences</h2>
<form method="post" action="/sessions/{id}/say" id="say">
<input type="text" name="sentence" id="sentence" class="sentence" maxlength="2000" placeholder="e.g. Finish the red assembly as early as possible" value="{}" required>
<select name="translator" aria-label="translator">{}</select>
<button type="submit">Check</button></form>"#,
        esc(sentence),
        translator_options(llm),
    );
    for u in session
        .utterances()
        .iter()
        .filter(|u| u.verdict == Verdict::Pending)
    {
        // One sentence can say several things, each with its own weight and hardness
        // ("Finish orange early, weight 4, and blue late, weight 2"): then the form keeps
        // each as said unless the person sets one for all. With one thing said, its weight
        // and hardness are pre-filled; "hard" is offered only for a kind that can be a rule.
        let several = u.items.len() > 1;
        let weight = if several {
            String::new()
        } else {
            u.items
                .first()
                .map_or(1, |i| i.preference.weight)
                .to_string()
        };
        let hard = u.items.iter().any(|i| i.preference.hard);
        let can_be_hard = u.items.iter().any(|i| i.preference.template.can_be_hard());
        let hardness = if several {
            format!(
                r#"<label>rules <select name="hardness"><option value="as-said" selected>as said{}</option><option value="hard">all hard (must hold)</option><option value="soft">all weighed</option></select></label>"#,
                if hard { " (some must hold)" } else { "" }
            )
        } else if can_be_hard {
            format!(
                r#"<label><input type="checkbox" name="hard" value="on"{}> hard (must hold)</label>"#,
                if hard { " checked" } else { "" }
            )
        } else {
            String::new()
        };
        let _ = write!(
            s,
            r#"<div class="pending" data-utterance="{n}"><div class="muted">You said: “{}”</div>"#,
            esc(&u.text),
            n = u.index
        );
        for it in &u.items {
            let _ = write!(s, r#"<div class="echo">{}</div>"#, esc(&it.summary()));
        }
        let pending = prefsched_session::Pending {
            utterance: u.index,
            text: u.text.clone(),
            items: u.items.clone(),
        };
        for note in session.notes(&pending) {
            let _ = write!(s, r#"<div class="note">{}</div>"#, esc(&note));
        }
        let _ = write!(
            s,
            r#"<form method="post" action="/sessions/{id}/answer" class="inline">
<input type="hidden" name="utterance" value="{n}">
<label>weight <input type="number" name="weight" min="1" max="{max}" value="{weight}"{placeholder}></label>
{hardness}
<button type="submit" name="action" value="confirm" class="confirm">Confirm</button>
<button type="submit" name="action" value="reject" class="secondary reject">Not what I meant</button></form></div>"#,
            placeholder = if several {
                r#" placeholder="as said""#
            } else {
                ""
            },
            n = u.index,
            max = prefsched_prefs::MAX_WEIGHT,
        );
    }
    let active: Vec<_> = session.active().collect();
    if active.is_empty() {
        s.push_str(r#"<p class="muted" id="no-prefs">No preferences in force yet.</p>"#);
    } else {
        s.push_str(r#"<h3>In force for the next round</h3><ul id="prefs">"#);
        for e in active {
            let can_be_hard = e.preference.template.can_be_hard();
            let _ = write!(
                s,
                r#"<li data-pref="{n}">{}{} <span class="muted">— “{}”</span>
<form method="post" action="/sessions/{id}/prefs/{n}" class="inline">
<label>weight <input type="number" name="weight" min="1" max="{max}" value="{}"></label>{}
<button type="submit" name="action" value="save" class="secondary">Save</button>
<button type="submit" name="action" value="remove" class="danger">Remove</button></form></li>"#,
                // The weight is in its field, so the tag and the echo say only a rule's "hard".
                if e.preference.hard {
                    r#"<span class="tag hard">hard</span> "#
                } else {
                    ""
                },
                esc(&prefsched_prefs::echo_what(problem, &e.preference)
                    .unwrap_or_else(|_| e.echo.clone())),
                esc(&e.preference.origin),
                e.preference.weight,
                if can_be_hard {
                    format!(
                        r#"<label><input type="checkbox" name="hard" value="on"{}> hard</label>"#,
                        if e.preference.hard { " checked" } else { "" }
                    )
                } else {
                    String::new()
                },
                n = e.index,
                max = prefsched_prefs::MAX_WEIGHT,
            );
        }
        s.push_str("</ul>");
    }
    if let Some(c) = conflict {
        let _ = write!(
            s,
            r#"<div class="conflict" id="conflict"><b>These cannot all hold.</b> {}</div>"#,
            esc(c)
        );
    }
    let n = session.rounds().len();
    let _ = write!(
        s,
        r#"<form method="post" action="/sessions/{id}/rounds"><button type="submit" id="next-round"{}>{}</button></form></div>"#,
        if running { " disabled" } else { "" },
        if running {
            format!("Round {n} is running…")
        } else {
            format!("Start round {n}")
        },
    );
    s
}

/// What the page shows besides the session: answers computed on the solver pool.
#[derive(Clone, Debug, Default)]
pub(crate) struct Notes {
    /// Why the hard preferences cannot hold (from the last round that found no plan).
    pub(crate) conflict: Option<String>,
    /// The last "what each preference costs" answer.
    pub(crate) why: Option<WhyAnswer>,
}

/// The round view of a session.
pub(crate) fn session_page(
    session: &Session,
    q: &ViewQuery,
    progress: &RoundProgress,
    notice: Option<&Notice>,
    sentence: &str,
    llm: &Result<(), String>,
    notes: &Notes,
) -> String {
    let problem = session.problem();
    let id = session.id();
    let mut body = String::new();
    let _ = write!(
        body,
        r#"<h1>{} <span class="muted">· session #{id}</span></h1>
<p class="muted">{}, {} · <a href="/sessions/{id}/export.json" download>export the session (JSON)</a></p>"#,
        esc(session.name()),
        count(problem.tasks.len(), "task"),
        count(problem.agents.len(), "agent"),
    );
    if progress.running {
        body.push_str(&progress_box(session, progress));
    }
    if let Some(c) = session.chosen() {
        if let Some(r) = session.rounds().get(c.round) {
            let key = color_key(problem, q.color.as_deref());
            let pen = r
                .penalties(problem, c.plan)
                .ok()
                .flatten()
                .unwrap_or_default();
            // A rule said since the pick can rule it out: say so beside it.
            let breaks: String = session
                .pick_breaks()
                .iter()
                .map(|b| format!("<li>{}</li>", esc(b)))
                .collect();
            let warning = if breaks.is_empty() {
                String::new()
            } else {
                format!(
                    r#"<div class="notice error" id="pick-breaks">This pick breaks a rule said since it was picked; run a round and pick again:<ul>{breaks}</ul></div>"#
                )
            };
            let _ = write!(
                body,
                r#"<div class="panel" id="chosen"><h2>Your pick: {} of round {}</h2>{warning}
<p><a href="/sessions/{id}/chosen.json" id="download-json" download>Download JSON</a> · <a href="/sessions/{id}/chosen.svg" id="download-svg" download>Download SVG</a></p>{}</div>"#,
                esc(&plan_name(r, c.plan)),
                c.round,
                plan_card(
                    session,
                    r,
                    c.plan,
                    &pen,
                    &key,
                    CardLabel {
                        heading: "Picked",
                        chosen: true,
                        with_pick: false
                    }
                ),
            );
        }
    }
    body.push_str(&preference_box(
        session,
        sentence,
        progress.running,
        llm,
        notes.conflict.as_deref(),
    ));
    let rounds = session.rounds();
    let Some(current) = q
        .round
        .and_then(|r| rounds.get(r))
        .or_else(|| rounds.last())
    else {
        if !progress.running {
            body.push_str(r#"<p class="muted">No round has run yet: start one above.</p>"#);
        }
        return page(session.name(), notice, &body);
    };
    // Round navigation and view controls.
    let _ = write!(
        body,
        r#"<h2><span class="round-number" data-round="{}">Round {}</span> <span class="muted">· {} found, {} shown · {} {}, every plan ends by {} ({} × that){}</span></h2><p class="muted" id="rounds-nav">Rounds: "#,
        current.index,
        current.index,
        count(current.plans.len(), "plan"),
        current.shown.len(),
        if current.t_opt_status == prefsched_cp::Status::Optimal.as_str() {
            "shortest possible makespan"
        } else {
            "shortest makespan found"
        },
        current.t_opt,
        current.bound,
        current.settings.alpha,
        if current.stopped {
            " · cancelled early"
        } else {
            ""
        },
    );
    for r in rounds {
        if r.index == current.index {
            let _ = write!(body, "<b>round {}</b> ", r.index);
        } else {
            let _ = write!(
                body,
                r#"<a href="/sessions/{id}?round={0}">round {0}</a> "#,
                r.index
            );
        }
    }
    body.push_str("</p>");
    // The plan carried from the last round is not on show when a rule said since rules it out.
    if let Some(why) =
        current.carried_left_out(problem, &|k| pref_label(k, &current.preferences[k].echo))
    {
        let _ = write!(
            body,
            r#"<div class="notice" id="carried-left-out">{}</div>"#,
            esc(&prefsched_model::words::sentence_case(&why))
        );
    }
    let prefs: Vec<PrefName> = current
        .preferences
        .iter()
        .zip(current.scales.iter().chain(std::iter::repeat(&None)))
        .map(|(p, scale)| PrefName {
            echo: p.echo.clone(),
            scaled: scale.is_some(),
        })
        .collect();
    let axes = Axis::all(problem, prefs.len());
    let (dx, dy) = charts::default_axes(problem, prefs.len());
    let pick_axis = |asked: &Option<String>, default: Axis| {
        asked
            .as_deref()
            .and_then(Axis::parse)
            .filter(|a| axes.contains(a))
            .unwrap_or(default)
    };
    let (x, y) = (pick_axis(&q.x, dx), pick_axis(&q.y, dy));
    let key = color_key(problem, q.color.as_deref());
    let color_value = key.feature.clone().unwrap_or_else(|| "none".into());
    let mut color_opts: Vec<(String, String)> = problem
        .feature_names()
        .into_iter()
        .map(|f| (f.clone(), f))
        .collect();
    color_opts.push(("none".into(), "(one colour)".into()));
    let axis_opts: Vec<(String, String)> =
        axes.iter().map(|a| (a.key(), a.label(&prefs))).collect();
    let opt = |v: &[(String, String)], sel: &str| {
        options(v.iter().map(|(a, b)| (a.as_str(), b.as_str())), sel)
    };
    let _ = write!(
        body,
        r#"<form method="get" action="/sessions/{id}" class="panel" id="view"><input type="hidden" name="round" value="{}">
<label>colour by <select name="color">{}</select></label>
<label>scatter x <select name="x">{}</select></label>
<label>y <select name="y">{}</select></label>
<button type="submit" class="secondary">Show</button></form>"#,
        current.index,
        opt(&color_opts, &color_value),
        opt(&axis_opts, &x.key()),
        opt(&axis_opts, &y.key()),
    );
    // The scatter of every plan against the shown ones.
    let penalties = all_penalties(problem, current);
    let satisfaction = all_satisfaction(current, &penalties);
    let point = |plan: usize| {
        Some(Point {
            starts: current.plans.get(plan)?,
            penalties: penalties.get(plan)?,
            satisfaction: satisfaction.get(plan)?,
        })
    };
    let points: Vec<Point<'_>> = (0..current.plans.len()).filter_map(point).collect();
    let shown_points: Vec<Point<'_>> = current.shown.iter().filter_map(|s| point(s.plan)).collect();
    let chosen = session.chosen().filter(|c| c.round == current.index);
    let chosen_point = chosen.and_then(|c| point(c.plan));
    let shown_options: Vec<(String, String)> = current
        .shown
        .iter()
        .enumerate()
        .map(|(k, s)| {
            (
                s.plan.to_string(),
                format!("#{} (makespan {})", k + 1, s.makespan),
            )
        })
        .collect();
    let second = shown_options
        .get(1)
        .map_or("", |o| o.0.as_str())
        .to_string();
    let _ = write!(
        body,
        r#"<div class="row"><div class="panel wide" id="scatter"><h2>All plans and the shown ones</h2><div class="chart">{}</div></div>
<div class="panel"><h2>Compare two plans</h2><form method="get" action="/sessions/{id}/compare" id="compare">
<input type="hidden" name="round" value="{}"><input type="hidden" name="color" value="{}">
<label>A <select name="a">{}</select></label> <label>B <select name="b">{}</select></label>
<button type="submit" class="secondary">Side by side</button></form>
<p class="muted">How much of what all plans found the shown ones span, per preference: {}</p></div></div>"#,
        charts::scatter(
            problem,
            &prefs,
            &points,
            &shown_points,
            chosen_point.as_ref(),
            &x,
            &y
        ),
        current.index,
        esc(&color_value),
        opt(
            &shown_options,
            shown_options.first().map_or("", |o| o.0.as_str())
        ),
        opt(&shown_options, &second),
        if current.coverage.is_empty() {
            "no preferences in this round".to_string()
        } else {
            current
                .coverage
                .iter()
                .enumerate()
                .map(|(k, c)| format!("P{} {:.0} %", k + 1, 100.0 * c))
                .collect::<Vec<_>>()
                .join(", ")
        },
    );
    // The trade-offs on show, in the words of the terminal session and the demo.
    let trade = current.trade_off_words(&|k| format!("P{}", k + 1));
    if !trade.is_empty() {
        let _ = write!(
            body,
            r#"<div class="panel" id="tradeoffs"><h2>Trade-offs on show</h2><ul>{lines}</ul><p class="muted">For each preference said: the shown plan that keeps it at {kept:.0} % or more with the most for the others, else the one that meets it best (one line when a shown plan keeps them all); the numbers are that plan's bars below.</p></div>"#,
            kept = prefsched_prefs::whatif::KEPT * 100.0,
            lines = trade
                .iter()
                .map(|t| format!(
                    r#"<li data-pref="{}" data-shown="{}">{}</li>"#,
                    t.preference
                        .map_or_else(|| "all".to_string(), |k| k.to_string()),
                    t.shown,
                    esc(&t.words)
                ))
                .collect::<String>()
        );
    }
    if let Some(t) = current.tension(problem) {
        let _ = write!(body, r#"<p class="tension" id="tension">{}</p>"#, esc(&t));
    }
    if let Some(w) = notes.why.as_ref().filter(|w| w.round == current.index) {
        let which = plan_name(current, w.plan);
        let _ = write!(
            body,
            r#"<div class="panel" id="why"><h2>What each preference costs {}</h2><ul>{}</ul><p class="muted">Each line: the best plan found without that preference (same bound, a few seconds each).</p></div>"#,
            esc(&which),
            w.lines
                .iter()
                .map(|l| format!("<li>{}</li>", esc(l)))
                .collect::<String>()
        );
    }
    body.push_str(r#"<h2>Shown plans</h2>"#);
    let _ = write!(
        body,
        r#"<p class="muted" id="describe-legend">{}.</p>"#,
        esc(&prefsched_model::words::sentence_case(
            prefsched_select::DESCRIBE_MEANS
        ))
    );
    if !current.preferences.is_empty() {
        let _ = write!(
            body,
            r#"<p class="muted" id="percent-legend">Each bar: how well the plan meets a preference ({}).</p>"#,
            esc(prefsched_prefs::report::PERCENT_MEANS)
        );
    }
    body.push_str(r#"<div class="plans">"#);
    for (k, sh) in current.shown.iter().enumerate() {
        let pen = penalties.get(sh.plan).map_or(&[][..], Vec::as_slice);
        body.push_str(&plan_card(
            session,
            current,
            sh.plan,
            pen,
            &key,
            CardLabel {
                heading: &format!("#{}", k + 1),
                chosen: chosen.is_some_and(|c| c.plan == sh.plan),
                with_pick: true,
            },
        ));
    }
    body.push_str("</div>");
    page(session.name(), notice, &body)
}

/// Two plans of a round side by side, with what differs between them.
pub(crate) fn compare_page(
    session: &Session,
    round: &Round,
    a: usize,
    b: usize,
    color: Option<&str>,
) -> String {
    let problem = session.problem();
    let key = color_key(problem, color);
    let penalties = all_penalties(problem, round);
    let none: Vec<i64> = Vec::new();
    let pen = |p: usize| penalties.get(p).unwrap_or(&none);
    let (sa, sb) = (&round.plans[a], &round.plans[b]);
    let moved: Vec<usize> = (0..problem.tasks.len())
        .filter(|&i| sa[i] != sb[i])
        .collect();
    let most: i64 = sa
        .iter()
        .zip(sb)
        .map(|(x, y)| (x - y).abs())
        .max()
        .unwrap_or(0);
    let mut body = format!(
        r#"<h1>Round {r}: {} and {} <span class="muted">· session #{id}</span></h1>
<p><a href="/sessions/{id}?round={r}">back to the round</a> · {} of {} tasks start at different times, by up to {most}</p>
<div class="compare">{}{}</div>"#,
        esc(&plan_name(round, a)),
        esc(&plan_name(round, b)),
        moved.len(),
        problem.tasks.len(),
        plan_card(
            session,
            round,
            a,
            pen(a),
            &key,
            CardLabel {
                heading: &format!("A: {}", plan_name(round, a)),
                chosen: false,
                with_pick: true
            }
        ),
        plan_card(
            session,
            round,
            b,
            pen(b),
            &key,
            CardLabel {
                heading: &format!("B: {}", plan_name(round, b)),
                chosen: false,
                with_pick: true
            }
        ),
        r = round.index,
        id = session.id(),
    );
    if !moved.is_empty() {
        body.push_str(r#"<h2>Tasks that move</h2><table><tr><th>task</th><th>agent</th><th class="num">start in A</th><th class="num">start in B</th><th class="num">B − A</th></tr>"#);
        for i in moved {
            let _ = write!(
                body,
                r#"<tr><td>{}</td><td>{}</td><td class="num">{}</td><td class="num">{}</td><td class="num">{:+}</td></tr>"#,
                esc(&problem.tasks[i].id),
                esc(&problem.agents[problem.tasks[i].agent].id),
                sa[i],
                sb[i],
                sb[i] - sa[i]
            );
        }
        body.push_str("</table>");
    }
    page("Compare", None, &body)
}

/// The picked schedule as an SVG Gantt chart.
pub(crate) fn chosen_svg(session: &Session, color: Option<&str>) -> Option<String> {
    let c = session.chosen()?;
    let round = session.rounds().get(c.round)?;
    let starts = round.plans.get(c.plan)?;
    let problem = session.problem();
    Some(charts::gantt(
        problem,
        starts,
        &color_key(problem, color),
        &format!(
            "{}: {} of round {}, makespan {}",
            session.name(),
            plan_name(round, c.plan),
            c.round,
            prefsched_plan::makespan(problem, starts)
        ),
        0,
    ))
}

/// A page for an error that has no page of its own (an unknown session, a broken request).
pub(crate) fn error_page(title: &str, message: &str) -> String {
    page(
        title,
        Some(&Notice::error(message)),
        r#"<p><a href="/">Back to the start page</a></p>"#,
    )
}
