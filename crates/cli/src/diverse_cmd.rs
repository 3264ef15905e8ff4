//! `prefsched diverse`: Algorithm 1 with a progress bar, a summary and a JSON file.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use anyhow::Result;
use indicatif::{ProgressBar, ProgressStyle};
use prefsched_cp::backend_for;
use prefsched_model::metrics::{normalised_l1, stats};
use prefsched_model::Problem;
use prefsched_plan::{diverse, DiverseConfig, DiverseOutcome, Plan, Progress, RoundStart};
use prefsched_prefs::Preferences;
use serde_json::{json, Value};

use crate::{bad, ctrl_c_token, describe, load, output, parse_seconds, SolverArgs};

/// Arguments of `prefsched diverse`.
#[derive(clap::Args)]
pub(crate) struct DiverseArgs {
    /// Instance JSON file.
    instance: PathBuf,
    /// Rounds after the makespan solve.
    #[arg(long, default_value_t = 10)]
    k: usize,
    /// Makespan bound factor: plans keep t ≤ ⌊α·t_opt⌋.
    #[arg(long, allow_negative_numbers = true, default_value_t = 1.2)]
    alpha: f64,
    /// Weight A of the makespan in each round's objective.
    #[arg(long, allow_negative_numbers = true, default_value_t = 1)]
    a: i64,
    /// Weight B of the diversity (L1 to the plans chosen so far).
    #[arg(long, allow_negative_numbers = true, default_value_t = 1)]
    b: i64,
    /// Wall seconds per round.
    #[arg(long, allow_negative_numbers = true, value_name = "S", value_parser = parse_seconds, conflicts_with = "round_dtime")]
    round_time: Option<f64>,
    /// Deterministic time per round (reproducible: same seed, same plans); the makespan solve
    /// then gets 10× as much.
    #[arg(long, allow_negative_numbers = true, value_name = "D", value_parser = parse_seconds)]
    round_dtime: Option<f64>,
    /// How each round's search starts: far-hint (default), hint-last, or paper (no hint).
    #[arg(long, default_value = "far-hint")]
    start: RoundStart,
    // Preferences: their weighted penalties join every round.
    #[command(flatten)]
    prefs: crate::prefs_cmd::PrefArgs,
    #[command(flatten)]
    solver: SolverArgs,
    /// Write the plans as JSON here.
    #[arg(long, value_name = "OUT")]
    json: Option<PathBuf>,
}

pub(crate) fn run(args: &DiverseArgs) -> Result<ExitCode> {
    let p = load(&args.instance)?;
    crate::check_alpha(args.alpha)?;
    prefsched_plan::check_makespan_weights(args.a, args.b)
        .map_err(|e| bad(format!("--a and --b: {e}")))?;
    if args.k > prefsched_plan::MAX_K {
        return Err(bad(format!(
            "--k must be at most {}, got {}",
            prefsched_plan::MAX_K,
            args.k
        )));
    }
    if let Some(path) = &args.json {
        output::check_writable(path, "--json")?;
    }
    let gathered = crate::prefs_cmd::gather(&p, &args.prefs)?;
    for line in gathered.understood(&p) {
        eprintln!("{line}");
    }
    let preferences = gathered.preferences;
    let (backend, note) = backend_for(args.solver.backend)?;
    if let Some(note) = note {
        eprintln!("{note}");
    }
    let stop = ctrl_c_token();
    let (round_limit, seed_limit) =
        DiverseConfig::limits(args.round_time, args.round_dtime, args.solver.time_limit);
    let config = DiverseConfig {
        k: args.k,
        alpha: args.alpha,
        a: args.a,
        b: args.b,
        round_limit,
        seed_limit,
        workers: args.solver.workers(),
        seed: args.solver.seed,
        start: args.start,
        stop: Some(stop),
        ..DiverseConfig::default()
    };
    outln!("{}", describe(&p));
    outln!(
        "Round 0 finds the shortest makespan; each later round asks for a plan within the bound \
         that differs most from the plans found so far (objective: the solver's value; spread: \
         the mean distance between the rounds' best plans so far, in start times over the \
         shortest makespan)."
    );
    let bar = progress_bar(args.k as u64 + 1);
    let mut on_progress = |ev: Progress| match ev {
        Progress::RoundStarted { round, of } => {
            bar.set_message(if round == 0 {
                "solving for the optimal makespan".to_string()
            } else {
                format!("round {round}/{of}")
            });
        }
        Progress::RoundDone(r) => {
            bar.inc(1);
            let line = format!(
                "round {:>2}: {:<8} objective {:>8}  new plans {:>4}  plans {:>5}  spread {:.4}  {:.1} s{}",
                r.round,
                r.status.as_str(),
                r.objective.map_or("-".into(), |o| o.to_string()),
                r.plans_new,
                r.plans_total,
                r.best_l1,
                r.seconds,
                if r.round > 0 && !r.best_is_new { "  (best plan seen before)" } else { "" }
            );
            bar.suspend(|| outln!("{line}"));
        }
    };
    // `diverse` decides the bound and compiles the preferences with it (the horizon of "as
    // late as possible" is the bound: the same penalties as a session's round).
    let out = diverse(
        &p,
        backend.as_ref(),
        &config,
        &prefsched_prefs::Uncompiled::new(&preferences).weighted(args.prefs.weighting),
        &mut on_progress,
    );
    bar.finish_and_clear();
    // No plan because the hard preferences cannot all hold: say which (as `solve` does).
    if let Err(e) = &out {
        let spinner = output::spinner("looking for the conflicting preferences");
        let why = prefsched_prefs::conflict::why_diverse_failed(
            &p,
            backend.as_ref(),
            &preferences,
            &config,
            e,
        );
        spinner.finish_and_clear();
        if let Some(why) = why {
            anyhow::bail!("diverse plan generation: {why}");
        }
    }
    let out = crate::planned(out, "diverse plan generation")?;
    print_summary(&p, &out);
    if !preferences.is_empty() {
        // The plan of lowest cost found, in the person's terms.
        let scale = prefsched_plan::penalty_scale(&p, out.bound);
        if let Some(best) = out.all.iter().min_by_key(|x| {
            use prefsched_plan::ObjectiveTerms;
            (
                prefsched_plan::weighted_cost(
                    scale,
                    out.terms.evaluate(&p, &x.starts),
                    args.a,
                    x.makespan,
                ),
                x.makespan,
            )
        }) {
            let echoes = crate::prefs_cmd::echo_lines(&p, &preferences);
            outln!(
                "best balance found: makespan {}; satisfaction ({}):",
                best.makespan,
                prefsched_prefs::report::PERCENT_MEANS
            );
            for line in crate::prefs_cmd::satisfaction_lines(
                &p,
                &echoes,
                &out.terms,
                &best.starts,
                args.prefs.details,
            ) {
                outln!("  {line}");
            }
        }
    }
    if let Some(path) = &args.json {
        let doc = outcome_json(&p, &out, backend.name(), args);
        output::write_atomic(path, serde_json::to_string(&doc)?.as_bytes())?;
        eprintln!("wrote {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}

fn progress_bar(len: u64) -> ProgressBar {
    if !std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::new(len);
    pb.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} {msg} {elapsed_precise}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    pb.enable_steady_tick(Duration::from_millis(200));
    pb
}

fn print_summary<T>(p: &Problem, out: &DiverseOutcome<T>) {
    let starts = |plans: &[Plan]| plans.iter().map(|x| x.starts.clone()).collect::<Vec<_>>();
    let ms = stats(out.all.iter().map(|x| x.makespan as f64));
    let (lo, hi) = out.all.iter().fold((i64::MAX, i64::MIN), |(a, b), x| {
        (a.min(x.makespan), b.max(x.makespan))
    });
    // In words first; the paper's names (t_opt, Π_all, Π_b, normalised L1) in brackets, for
    // those who compare with it.
    outln!(
        "shortest makespan {} ({}, t_opt), every plan ends by {}; {} plans found (Π_all), {} of \
         them the best of their round (Π_b){}",
        out.t_opt,
        out.t_opt_status,
        out.bound,
        out.all.len(),
        out.best.len(),
        if out.stopped { " (interrupted)" } else { "" }
    );
    if !out.all.is_empty() {
        outln!(
            "makespans {lo} to {hi} (mean {:.1}, sd {:.1}); spread of all plans {:.4}, of the \
             rounds' best {:.4} (normalised L1 of Π_all and Π_b); {} tasks",
            ms.mean,
            ms.sd,
            normalised_l1(&starts(&out.all), out.t_opt).mean,
            normalised_l1(&starts(&out.best), out.t_opt).mean,
            p.tasks.len()
        );
    }
}

fn outcome_json(
    p: &Problem,
    out: &DiverseOutcome<Preferences>,
    backend: &str,
    args: &DiverseArgs,
) -> Value {
    let prefs = &out.terms;
    let sched = |plan: &Plan| {
        let mut v = serde_json::to_value(plan.schedule(p)).unwrap_or(Value::Null);
        if let Value::Object(m) = &mut v {
            m.insert("round".into(), json!(plan.round));
            m.insert(
                "penalties".into(),
                crate::prefs_cmd::penalties_json(prefs, &plan.starts),
            );
            if prefs.scales.iter().any(Option::is_some) {
                m.insert(
                    "satisfaction".into(),
                    json!(prefs.satisfaction(&plan.starts)),
                );
            }
        }
        v
    };
    // The preference rows of the run (as a schedule's, on its first plan): their `best` and
    // `baseline` are the scales every plan's satisfaction was measured against, which
    // `select` and `explain` reuse.
    let preferences: Vec<prefsched_prefs::Preference> =
        prefs.items.iter().map(|c| c.preference.clone()).collect();
    let rows = match out.all.first() {
        Some(first) if !preferences.is_empty() => crate::prefs_cmd::preferences_json(
            &crate::prefs_cmd::echo_lines(p, &preferences),
            prefs,
            &first.starts,
        ),
        _ => Value::Null,
    };
    json!({
        "instance": p.name,
        "backend": backend,
        "preferences": rows,
        "settings": {
            "k": args.k, "alpha": args.alpha, "a": args.a, "b": args.b,
            "round_time": args.round_time, "round_dtime": args.round_dtime,
            "start": format!("{:?}", args.start), "workers": args.solver.workers(), "seed": args.solver.seed,
        },
        "t_opt": out.t_opt,
        "t_opt_status": out.t_opt_status.as_str(),
        "bound": out.bound,
        "stopped": out.stopped,
        "best": out.best.iter().map(sched).collect::<Vec<_>>(),
        "all": out.all.iter().map(sched).collect::<Vec<_>>(),
        "rounds": out.rounds.iter().map(|r| json!({
            "round": r.round, "status": r.status.as_str(), "objective": r.objective,
            "plans_new": r.plans_new, "best_is_new": r.best_is_new, "seconds": r.seconds,
        })).collect::<Vec<_>>(),
    })
}
