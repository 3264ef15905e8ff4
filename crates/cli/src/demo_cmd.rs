//! `prefsched demo`: the paper's case-study story end to end, without input. Round 0 with no
//! preferences; then P1 and P2 said as sentences (offline translator, with their echo), round
//! 1; then P3, round 2; the lowest-cost shown plan of the last round is picked. Prints each
//! round's summary and writes a self-contained HTML report (inline SVG, no scripts, no CDN).

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, Result};
use prefsched_cp::backend_for;
use prefsched_model::Problem;
use prefsched_plan::Limit;
use prefsched_prefs::{probe_key, OfflineTranslator, Preference, Scale, Translator};
use prefsched_render::{scatter_svg, svg_gantt, xml_escape as esc, ColorKey, ScatterSeries};
use prefsched_select::{coverage, Coverage};
use prefsched_session::{
    case_study, case_study_latent, Round, Session, Settings, Store, CASE_STUDY_SENTENCES,
};

use crate::session_cmd::{progress, progress_bar, session_error, RoundArgs};
use crate::{bad, describe, load, output};

/// Arguments of `prefsched demo`.
#[derive(clap::Args)]
pub(crate) struct DemoArgs {
    /// The case-study instance [default: the copy built into prefsched, the same file as
    /// data/case-study.json].
    instance: Option<PathBuf>,
    /// Write the HTML report here.
    #[arg(long, value_name = "FILE", default_value = "report.html")]
    out: PathBuf,
    /// Keep the session in this database (default: in memory only).
    #[arg(long, value_name = "FILE")]
    db: Option<PathBuf>,
    #[command(flatten)]
    round: RoundArgs,
}

/// The sentences said before each round, and the round's title.
const STORY: [(&[&str], &str); 3] = [
    (&[], "initial, no preferences"),
    (
        &[CASE_STUDY_SENTENCES[0], CASE_STUDY_SENTENCES[1]],
        "after P1 + P2",
    ),
    (&[CASE_STUDY_SENTENCES[2]], "after P3"),
];

/// What the report needs of a round besides the round.
struct Facts {
    title: &'static str,
    /// `latent[k][plan]`: P1–P3 on every plan.
    latent: Vec<Vec<i64>>,
    coverage: Coverage,
    seconds: f64,
}

fn instance(args: &DemoArgs) -> Result<(Problem, String)> {
    if let Some(p) = &args.instance {
        return Ok((load(p)?, p.display().to_string()));
    }
    Ok((
        case_study(),
        "the case study built into prefsched".to_string(),
    ))
}

pub(crate) fn run(args: &DemoArgs) -> Result<ExitCode> {
    let started = Instant::now();
    output::check_writable(&args.out, "--out")?;
    let (problem, source) = instance(args)?;
    // The story's sentences and latent preferences name the case study's features: an
    // instance without them is refused before anything runs, not in the middle of the story.
    for text in STORY.iter().flat_map(|(said, _)| said.iter()) {
        OfflineTranslator.translate(&problem, text).map_err(|e| {
            bad(format!(
                "{source}: the demo tells the case study's story, and its sentence {text:?} does \
                 not fit this instance ({e}); run it on data/case-study.json or an instance with \
                 the same features"
            ))
        })?;
    }
    for p in case_study_latent() {
        prefsched_prefs::echo(&problem, &p).map_err(|e| {
            bad(format!(
                "{source}: the demo measures the case study's preference {:?}, which does not \
                 fit this instance ({e})",
                p.origin
            ))
        })?;
    }
    let names = problem.feature_names();
    let features: Vec<String> = ["assembly", "low_stock", "inspection"]
        .iter()
        .filter(|f| names.iter().any(|n| n == *f))
        .map(|f| f.to_string())
        .collect();
    let base = Settings {
        k: 5,
        round_limit: Limit::Deterministic(0.05),
        seed_limit: Limit::Deterministic(0.25),
        features,
        ..Settings::default()
    };
    let settings = args.round.apply(base);
    let store = match &args.db {
        Some(p) => Store::open(p),
        None => Store::in_memory(),
    }
    .map_err(session_error)?;
    let mut session = store
        .create(&problem, settings, "demo: the case study")
        .map_err(session_error)?;
    let (backend, note) = backend_for(session.settings().backend)?;
    outln!("prefsched demo: the paper's case study, end to end ({source})");
    outln!("{}", describe(&problem));
    if let Some(note) = note {
        outln!("{note}");
    }
    let s = session.settings().clone();
    outln!(
        "Each round: Algorithm 1 (k = {}, {} per diverse round, α = {}), then {} plans shown, chosen by {} over the features {}.",
        s.k,
        match s.round_limit {
            Limit::Deterministic(d) => format!("{d} deterministic s"),
            Limit::Wall(w) => format!("{:.1} s", w.as_secs_f64()),
        },
        s.alpha,
        s.shown,
        format!("{:?}", s.method).to_lowercase(),
        s.features.join(", ")
    );
    outln!(
        "Latent preferences (the person's, unknown to the system until said): {}.",
        case_study_latent()
            .iter()
            .map(|p| p.origin.clone())
            .collect::<Vec<_>>()
            .join(", ")
    );
    let latent = case_study_latent();
    let mut facts = Vec::new();
    for (r, (sentences, title)) in STORY.iter().enumerate() {
        outln!();
        for text in *sentences {
            outln!("The person says: \"{text}\"");
            let p = session
                .say(text, &OfflineTranslator, "offline")
                .map_err(session_error)?;
            for line in p.summary().lines() {
                outln!("  {line}");
            }
            session
                .confirm(p.utterance, None, None)
                .map_err(session_error)?;
        }
        outln!("Round {r} ({title}):");
        let t = Instant::now();
        let bar = progress_bar();
        let result = session.run_round(backend.as_ref(), None, &mut |ev| progress(&bar, r, &ev));
        bar.finish_and_clear();
        let round = result.map_err(session_error)?.clone();
        let f = summarise(&problem, &round, &latent, title, t.elapsed().as_secs_f64())?;
        facts.push(f);
    }
    let last = session.rounds().len() - 1;
    let round = &session.rounds()[last];
    let rep = round
        .representative()
        .context("the last round shows no plan")?;
    let plan = round.shown[rep].plan;
    session.pick(last, plan).map_err(session_error)?;
    outln!(
        "\nPicked: schedule {} of round {last} (makespan {}).",
        rep + 1,
        session.rounds()[last].shown[rep].makespan
    );
    let html = report(
        &session,
        &facts,
        &latent,
        &source,
        started.elapsed().as_secs_f64(),
    );
    output::write_atomic(&args.out, html.as_bytes())?;
    outln!(
        "Report: {} ({} rounds, Gantt charts and scatter plots); {:.1} s in all.",
        args.out.display(),
        facts.len(),
        started.elapsed().as_secs_f64()
    );
    if let Some(db) = &args.db {
        outln!(
            "The session is saved in {}: prefsched session --db {} --resume {}",
            db.display(),
            db.display(),
            session.id()
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// Print a round's summary; returns what the report needs.
/// Where a round's time went, per stage (wall seconds).
fn stages(round: &Round, seconds: f64) -> String {
    let seed = round.solves.first().map_or(0.0, |s| s.seconds);
    let diverse: f64 = round.solves.iter().skip(1).map(|s| s.seconds).sum();
    let mut out = format!(
        "seed solve {seed:.1} s, {} diverse rounds {diverse:.1} s",
        round.solves.len().saturating_sub(1)
    );
    if !round.aimed.is_empty() {
        let _ = write!(
            out,
            ", {} aimed solves {:.1} s",
            round.aimed.len(),
            round.aim_seconds
        );
    }
    let other = (round.solve_seconds - seed - diverse - round.aim_seconds).max(0.0);
    let _ = write!(
        out,
        ", probes and the bound {other:.1} s, choosing the {} shown {:.1} s ({seconds:.1} s in all)",
        round.shown.len(),
        round.select_seconds
    );
    out
}

fn summarise(
    problem: &Problem,
    round: &Round,
    latent: &[Preference],
    title: &'static str,
    seconds: f64,
) -> Result<Facts> {
    let values = round
        .values(problem, latent)
        .map_err(|e| bad(e.to_string()))?;
    let shown: Vec<usize> = round.shown.iter().map(|s| s.plan).collect();
    let cov = coverage(&values, &shown);
    let ms = round.makespans(problem);
    outln!(
        "  {} plans found (makespan {}–{}, bound {}), {} shown, {:.1} s",
        round.plans.len(),
        ms.iter().min().unwrap_or(&0),
        ms.iter().max().unwrap_or(&0),
        round.bound,
        round.shown.len(),
        seconds
    );
    outln!("  time: {}", stages(round, seconds));
    let spans: Vec<String> = latent
        .iter()
        .zip(&cov.per_pref)
        .map(|(p, c)| format!("{} {:.2}", p.origin, c.span))
        .collect();
    outln!(
        "  coverage of the latent preferences by the shown plans: {} (mean {:.2})",
        spans.join(", "),
        cov.mean_span
    );
    if let Some(i) = round.representative() {
        let plan = round.shown[i].plan;
        // P1–P3 on it in numbers the person finds on its chart (their penalties are in the
        // report's details).
        let vals: Vec<String> = latent
            .iter()
            .zip(&values)
            .map(|(p, v)| {
                let words = prefsched_prefs::report::on_the_chart(problem, p, &round.plans[plan]);
                format!(
                    "{} ({})",
                    short(&p.origin),
                    words.unwrap_or_else(|| format!("penalty {}", v[plan]))
                )
            })
            .collect();
        outln!(
            "  representative (the lowest-cost shown plan): #{} of {}, makespan {}; {}",
            i + 1,
            round.shown.len(),
            round.shown[i].makespan,
            vals.join("; ")
        );
        let names = round.names();
        let label = |k: usize| {
            names
                .get(k)
                .map_or_else(|| format!("P{}", k + 1), |n| format!("“{n}”"))
        };
        let met = round.satisfaction_words(i, &label);
        if !met.is_empty() {
            outln!("  how well it meets what was said: {met}");
        }
        // The trade-offs on show: for each preference said, the shown plan that keeps it at
        // 80 % or more with the most for the others (else the one that meets it best).
        for t in round.trade_off_words(&label) {
            outln!("  {}", t.words);
        }
        if let Some(t) = round.tension(problem) {
            outln!("  {t}");
        }
    }
    Ok(Facts {
        title,
        latent: values,
        coverage: cov,
        seconds,
    })
}

/// "P1" of "P1 red early".
fn short(origin: &str) -> &str {
    origin.split_whitespace().next().unwrap_or(origin)
}

const STYLE: &str = "body{font-family:sans-serif;max-width:1250px;margin:2em auto;padding:0 1em;color:#222}
h1{font-size:1.6em}h2{margin-top:2em;border-bottom:1px solid #ccc}
table{border-collapse:collapse;margin:.6em 0}td,th{border:1px solid #ddd;padding:3px 8px;text-align:right}
td.l,th.l{text-align:left}.said{background:#f4f7fb;border-left:4px solid #4e79a7;padding:.4em .8em;margin:.5em 0}
.echo{color:#555}.charts{display:flex;flex-wrap:wrap;gap:12px}.charts svg{border:1px solid #eee;max-width:100%;height:auto}
.rep{font-weight:bold}small{color:#666}";

/// The HTML report: per round what was said and understood, the preferences in force, the
/// coverage of P1–P3, scatter plots of all vs shown plans in latent-cost space, and the Gantt
/// charts of a few shown plans; then the picked schedule.
fn report(
    session: &Session,
    facts: &[Facts],
    latent: &[Preference],
    source: &str,
    seconds: f64,
) -> String {
    let problem = session.problem();
    let feature = problem
        .feature_names()
        .into_iter()
        .find(|f| f == "assembly")
        .or_else(|| problem.feature_names().into_iter().next());
    let key = ColorKey::new(problem, feature.as_deref());
    let s = session.settings();
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>prefsched demo: the case study</title><style>{STYLE}</style></head><body>\n"
    );
    let _ = writeln!(
        h,
        "<h1>prefsched demo: preference elicitation on the case study</h1><p>{}</p><p>Instance: {}. Backend: {}. Each round runs Algorithm 1 (k = {}, α = {}, deterministic limits, seed {}) and shows {} plans chosen by clustering schedule embeddings over the features {}. The person's latent preferences: {}. Total time {:.1} s.</p>",
        esc(&describe(problem)),
        esc(source),
        esc(session.rounds().first().map_or("", |r| r.backend.as_str())),
        s.k,
        s.alpha,
        s.seed,
        s.shown,
        esc(&s.features.join(", ")),
        esc(&latent.iter().map(|p| p.origin.clone()).collect::<Vec<_>>().join("; ")),
        seconds
    );
    // Summary table.
    let _ = writeln!(
        h,
        "<h2>Summary</h2><table><tr><th>round</th><th class=\"l\">preferences in force</th><th>plans</th><th>makespan</th><th>{}</th><th>mean coverage</th><th>representative: makespan; what was said, met</th><th>time (s)</th></tr>",
        latent.iter().map(|p| format!("coverage {}", esc(short(&p.origin)))).collect::<Vec<_>>().join("</th><th>"),
    );
    for (r, f) in session.rounds().iter().zip(facts) {
        let ms = r.makespans(problem);
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td class=\"l\">{}</td><td>{}</td><td>{}–{}</td><td>{}</td><td>{:.2}</td><td>{}</td><td>{:.1}</td></tr>",
            r.index,
            esc(f.title),
            r.plans.len(),
            ms.iter().min().unwrap_or(&0),
            ms.iter().max().unwrap_or(&0),
            f.coverage.per_pref.iter().map(|c| format!("{:.2}", c.span)).collect::<Vec<_>>().join("</td><td>"),
            f.coverage.mean_span,
            r.representative().map_or("–".into(), |i| representative_words(r, i)),
            f.seconds
        );
    }
    let _ = writeln!(
        h,
        "</table>\n<p><small>Coverage of a latent preference = the share of its range over all plans found that the shown plans span (each round's own range, so a round's coverage is not comparable with another's). Percent met: {}. The representative is the shown plan that best balances the preferences in force (P1 = the first said, …; the arithmetic is under each round's details). In the tables: {}.</small></p>",
        esc(prefsched_prefs::report::PERCENT_MEANS),
        esc(prefsched_select::DESCRIBE_MEANS)
    );
    for (r, f) in session.rounds().iter().zip(facts) {
        let scales = latent_scales(session, latent, r.bound);
        round_section(&mut h, session, r, f, latent, &scales, &key);
    }
    if let (Some(c), Some(schedule)) = (session.chosen(), session.chosen_schedule()) {
        let _ = writeln!(
            h,
            "<h2>The picked schedule</h2><p>Schedule {} of round {} (makespan {}).</p><div class=\"charts\">{}</div>",
            session
                .rounds()
                .get(c.round)
                .and_then(|r| r.shown_position(c.plan))
                .map_or_else(|| format!("plan {}", c.plan), |k| format!("#{}", k + 1)),
            c.round,
            schedule.makespan,
            svg_gantt(
                problem,
                &schedule,
                &key,
                &format!("Picked: round {}, makespan {}", c.round, schedule.makespan)
            )
        );
        if let Some(doc) = session.chosen_json() {
            let _ = writeln!(
                h,
                "<details><summary>As JSON</summary><pre>{}</pre></details>",
                esc(&serde_json::to_string_pretty(&doc).unwrap_or_default())
            );
        }
    }
    h.push_str("</body></html>\n");
    h
}

/// "260; P1 100 %, P2 68 %": the representative's makespan and how well it meets each
/// preference in force ("met" for a hard one).
fn representative_words(r: &Round, i: usize) -> String {
    let s = &r.shown[i];
    let met: Vec<String> = s
        .satisfaction
        .iter()
        .enumerate()
        .map(|(k, x)| match x {
            Some(x) => format!("P{} {}", k + 1, crate::prefs_cmd::percent(*x)),
            None => format!("P{} met", k + 1),
        })
        .collect();
    if met.is_empty() {
        s.makespan.to_string()
    } else {
        format!("{}; {}", s.makespan, met.join(", "))
    }
}

/// Each latent preference's scale within `bound` (100 % = its best within it, 0 % = as with
/// no preference), from the latest round with that bound that states it (the story states all
/// three by its last round; matched by what it asks of which tasks, [`probe_key`]); `None`
/// where no round does, e.g. on an instance whose sentences read otherwise; its plots then
/// show the penalty λ.
fn latent_scales(session: &Session, latent: &[Preference], bound: i64) -> Vec<Option<Scale>> {
    let problem = session.problem();
    latent
        .iter()
        .map(|p| {
            let key = probe_key(problem, p);
            session
                .rounds()
                .iter()
                .rev()
                .filter(|r| r.bound == bound)
                .find_map(|r| {
                    r.preferences
                        .iter()
                        .zip(&r.scales)
                        .find(|(q, _)| probe_key(problem, &q.preference) == key)
                        .and_then(|(_, s)| *s)
                })
        })
        .collect()
}

fn round_section(
    h: &mut String,
    session: &Session,
    r: &Round,
    f: &Facts,
    latent: &[Preference],
    scales: &[Option<Scale>],
    key: &ColorKey,
) {
    let problem = session.problem();
    let _ = writeln!(h, "<h2>Round {}: {}</h2>", r.index, esc(f.title));
    for u in session
        .utterances()
        .iter()
        .filter(|u| u.before_round == r.index)
    {
        let _ = writeln!(
            h,
            "<div class=\"said\">The person says: <q>{}</q><br>{}</div>",
            esc(&u.text),
            u.items
                .iter()
                .map(|it| format!("<span class=\"echo\">{}</span>", esc(&it.summary())))
                .collect::<Vec<_>>()
                .join("<br>")
        );
    }
    if r.preferences.is_empty() {
        h.push_str(
            "<p>No preferences in force: the plans differ only by makespan and diversity.</p>\n",
        );
    } else {
        let _ = writeln!(
            h,
            "<p>Preferences in force:</p><ul>{}</ul>",
            r.preferences
                .iter()
                .enumerate()
                .map(|(k, p)| format!("<li>P{}: {}</li>", k + 1, esc(&p.echo)))
                .collect::<String>()
        );
    }
    let ms = r.makespans(problem);
    let _ = writeln!(
        h,
        "<p>{} plans found (makespan {}–{}, bound {}); {} shown.</p>",
        r.plans.len(),
        ms.iter().min().unwrap_or(&0),
        ms.iter().max().unwrap_or(&0),
        r.bound,
        r.shown.len()
    );
    let shown: Vec<usize> = r.shown.iter().map(|s| s.plan).collect();
    let rep = r.representative();
    h.push_str("<div class=\"charts\">");
    for (a, b) in [(0usize, 1usize), (1, 2)] {
        if b >= latent.len() {
            continue;
        }
        // In percent of each one's achievable improvement where the story states it (higher
        // is better); the penalty λ otherwise (lower is better).
        let measure = |k: usize, plan: usize| {
            let v = f.latent[k][plan];
            scales[k].map_or(v as f64, |s| 100.0 * s.satisfaction(v))
        };
        let axis = |k: usize| match scales[k] {
            Some(_) => format!("{} met (%)", latent[k].origin),
            None => format!("{} (penalty)", latent[k].origin),
        };
        let pts = |idx: &[usize]| -> Vec<(f64, f64)> {
            idx.iter()
                .map(|&i| (measure(a, i), measure(b, i)))
                .collect()
        };
        let all: Vec<usize> = (0..r.plans.len()).collect();
        let mut series = vec![
            ScatterSeries::new("all plans", pts(&all)),
            ScatterSeries::labelled(
                "shown",
                pts(&shown),
                (1..=shown.len()).map(|k| format!("#{k}")).collect(),
            ),
        ];
        if let Some(i) = rep {
            series.push(ScatterSeries::new("representative", pts(&[shown[i]])));
        }
        let better = match (scales[a], scales[b]) {
            (Some(_), Some(_)) => "higher is better",
            (None, None) => "lower is better",
            _ => "percent: higher is better, penalty: lower",
        };
        h.push_str(&scatter_svg(
            &format!(
                "Round {}: {} vs {} ({better})",
                r.index, latent[a].origin, latent[b].origin
            ),
            &axis(a),
            &axis(b),
            &series,
        ));
    }
    h.push_str("</div>\n<div class=\"charts\">");
    let mut order: Vec<usize> = rep.into_iter().collect();
    order.extend((0..r.shown.len()).filter(|&i| Some(i) != rep));
    for &i in order.iter().take(3) {
        let s = &r.shown[i];
        if let Some(schedule) = r.schedule(problem, s.plan) {
            h.push_str(&svg_gantt(
                problem,
                &schedule,
                key,
                &format!(
                    "Round {}, shown #{}{} — makespan {}",
                    r.index,
                    i + 1,
                    if Some(i) == rep {
                        " (representative)"
                    } else {
                        ""
                    },
                    s.makespan
                ),
            ));
        }
    }
    h.push_str("</div>\n");
    // What the person reads: makespan, how well each preference said is met, what sets the
    // plan apart. The solver's arithmetic (λ of the latent preferences, the cost) is behind
    // "details", as in the web UI.
    let _ = write!(
        h,
        "<table><tr><th>#</th><th>makespan</th>{}<th>stands for</th><th class=\"l\">what sets it apart</th></tr>",
        r.preferences
            .iter()
            .enumerate()
            .map(|(k, p)| format!("<th title=\"{}\">P{} met</th>", esc(&p.echo), k + 1))
            .collect::<String>(),
    );
    for (i, s) in r.shown.iter().enumerate() {
        let _ = writeln!(
            h,
            "<tr{}><td>{}</td><td>{}</td>{}<td>{}</td><td class=\"l\">{}</td></tr>",
            if Some(i) == rep { " class=\"rep\"" } else { "" },
            i + 1,
            s.makespan,
            s.satisfaction
                .iter()
                .map(|x| format!(
                    "<td>{}</td>",
                    x.map_or("–".to_string(), crate::prefs_cmd::percent)
                ))
                .collect::<String>(),
            s.cluster_size,
            esc(&if s.kept {
                format!("(kept: {}) {}", r.carried_words(), s.description)
            } else {
                s.description.clone()
            })
        );
    }
    h.push_str("</table>\n");
    // The trade-offs on show and any tension, as the terminal prints them.
    let trade: Vec<String> = r
        .trade_off_words(&|k| format!("P{}", k + 1))
        .into_iter()
        .map(|t| format!("<li>{}</li>", esc(&t.words)))
        .chain(r.tension(problem).map(|t| format!("<li>{}</li>", esc(&t))))
        .collect();
    if !trade.is_empty() {
        let _ = writeln!(h, "<p>Trade-offs on show:</p><ul>{}</ul>", trade.concat());
    }
    let _ = write!(
        h,
        "<details><summary>Details: the solver's arithmetic</summary><table><tr><th>#</th>{}<th>cost</th></tr>",
        latent
            .iter()
            .map(|p| format!("<th>λ {}</th>", esc(short(&p.origin))))
            .collect::<String>()
    );
    for (i, s) in r.shown.iter().enumerate() {
        let _ = writeln!(
            h,
            "<tr><td>{}</td>{}<td>{}</td></tr>",
            i + 1,
            f.latent
                .iter()
                .map(|v| format!("<td>{}</td>", v[s.plan]))
                .collect::<String>(),
            s.cost,
        );
    }
    h.push_str("</table><p><small>λ = a latent preference's penalty (lower is better; the scatter plots show it in percent met: 100 % = its best alone within the bound, 0 % = as with no preferences); cost = makespan + W·Σ w·λ/range of the preferences in force, which the representative minimises.</small></p></details>\n");
}
