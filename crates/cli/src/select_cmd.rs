//! `prefsched select`: choose a few plans to show out of many (graph2vec + clustering, or a
//! baseline), with what sets each chosen plan's group apart.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use prefsched_model::{load_plans, Schedule};
use prefsched_plan::makespan;
use prefsched_select::{feature_order, members, Linkage, Method, SelectConfig};
use serde_json::json;

use crate::{bad, load, output, prefs_cmd};

/// Arguments of `prefsched select`.
#[derive(clap::Args)]
pub(crate) struct SelectArgs {
    /// Plans JSON (`prefsched diverse --json` output, or {"all": [...]}, or an array of
    /// schedules; `.gz` is read compressed).
    plans: PathBuf,
    /// The instance the plans belong to.
    #[arg(long)]
    instance: PathBuf,
    /// Features of interest, comma-separated (`agent` names the task's agent).
    #[arg(long, value_delimiter = ',', required = true)]
    features: Vec<String>,
    /// Plans to show.
    #[arg(long, default_value_t = 20)]
    n: usize,
    /// cluster (default), paper (Ward + medoids), topk (lowest cost) or random.
    #[arg(long, default_value = "cluster", value_parser = parse_method)]
    method: Method,
    /// Linkage of `cluster`: ward (default), average, complete or single.
    #[arg(long, default_value = "ward", value_parser = parse_linkage)]
    linkage: Linkage,
    /// Seed of the embedding and of `random`.
    #[arg(long, default_value_t = 42)]
    seed: u64,
    /// Weight A of the makespan in the cost (top-k, and the best plan `cluster` starts from).
    #[arg(long, allow_negative_numbers = true, default_value_t = 1)]
    a: i64,
    // Preferences in force: their weighted penalties join the cost.
    #[command(flatten)]
    prefs: prefs_cmd::PrefArgs,
    /// Write the chosen plans as JSON here.
    #[arg(long, value_name = "OUT")]
    json: Option<PathBuf>,
}

fn parse_method(s: &str) -> Result<Method, String> {
    s.parse()
        .map_err(|e: prefsched_select::SelectError| e.to_string())
}

fn parse_linkage(s: &str) -> Result<Linkage, String> {
    s.parse()
        .map_err(|e: prefsched_select::SelectError| e.to_string())
}

pub(crate) fn run(args: &SelectArgs) -> Result<ExitCode> {
    let p = load(&args.instance)?;
    if let Some(path) = &args.json {
        output::check_writable(path, "--json")?;
    }
    let set = load_plans(&p, &args.plans).map_err(|e| bad(e.to_string()))?;
    let prefsched_model::PlanSet {
        plans,
        bound: written_bound,
        preferences: written,
    } = set;
    if plans.is_empty() {
        return Err(bad(format!("{}: no plans", args.plans.display())));
    }
    if args.n == 0 {
        return Err(bad("--n must be at least 1".to_string()));
    }
    if !prefsched_plan::makespan_weight_ok(args.a) {
        return Err(bad(format!(
            "--a must be in [1, {}], got {}",
            prefsched_plan::MAX_MAKESPAN_WEIGHT,
            args.a
        )));
    }
    if let Some(b) = written_bound {
        if !(0..=prefsched_model::MAX_TIME).contains(&b) {
            return Err(bad(format!(
                "{}: \"bound\" must be a time from 0 to {}, got {b}",
                args.plans.display(),
                prefsched_model::MAX_TIME
            )));
        }
    }
    // The bound of the run the plans came from, when the file says it; else their largest
    // makespan. It is the horizon of `late` preferences and sets the penalty scale.
    let bound =
        written_bound.unwrap_or_else(|| plans.iter().map(|s| makespan(&p, s)).max().unwrap_or(0));
    let gathered = prefs_cmd::gather(&p, &args.prefs)?;
    for line in gathered.understood(&p) {
        eprintln!("{line}");
    }
    let prefs = gathered.preferences;
    // Only plans that meet every hard preference are candidates; the output keeps the plans'
    // indices in the file.
    let given = plans.len();
    let index_of = prefsched_session::admissible(&p, &plans, bound, &prefs)
        .map_err(|e| bad(format!("{}: {e}", args.plans.display())))?;
    if index_of.len() < given {
        eprintln!(
            "({} of {given} plans break a hard preference and are left out)",
            given - index_of.len()
        );
    }
    let plans: Vec<Vec<i64>> = if index_of.len() == given {
        plans
    } else {
        index_of.iter().map(|&i| plans[i].clone()).collect()
    };
    let mut cfg = SelectConfig::new(args.features.clone());
    cfg.n = args.n;
    cfg.method = args.method;
    cfg.linkage = args.linkage;
    cfg.seed = args.seed;
    let prefsched_session::Showing {
        terms,
        costs,
        selection: sel,
        descriptions: words,
        reused,
    } = prefsched_session::choose_to_show(
        &p,
        &plans,
        bound,
        &prefs,
        args.prefs.weighting,
        // The run's own scales, when the file is of the same bound.
        written.as_ref().filter(|_| written_bound.is_some()),
        args.a,
        &cfg,
    )
    .map_err(|e| bad(e.to_string()))?;
    if reused > 0 {
        eprintln!(
            "({reused} of {} preferences measured as in {})",
            prefs.len(),
            args.plans.display()
        );
    }
    let groups = sel.assignment.as_ref().map(|a| members(a));
    let echoes = prefs_cmd::echo_lines(&p, &prefs);
    let mut chosen = Vec::new();
    outln!(
        "{} of {} plans by {}:",
        sel.chosen.len(),
        given,
        args.method.as_str()
    );
    for (k, c) in sel.chosen.iter().enumerate() {
        let group: Vec<usize> = match &groups {
            Some(g) => g.get(k).cloned().unwrap_or_default(),
            None => vec![c.plan],
        };
        let apart = feature_order(&p, &plans, &group, &args.features);
        let schedule = Schedule::from_starts(&p, &plans[c.plan]);
        let met: Vec<String> = terms
            .satisfaction(&plans[c.plan])
            .iter()
            .enumerate()
            .filter_map(|(i, x)| x.map(|x| format!("P{} {}", i + 1, prefs_cmd::percent(x))))
            .collect();
        let said = words.get(k).map_or("", String::as_str);
        outln!(
            "{:>3}. plan {:>4}  makespan {:>5}  stands for {:>4} {}  {}{}",
            k + 1,
            index_of[c.plan],
            schedule.makespan,
            c.cluster_size,
            if c.cluster_size == 1 {
                "plan "
            } else {
                "plans"
            },
            if met.is_empty() {
                String::new()
            } else {
                format!("{}  ", met.join(", "))
            },
            said
        );
        let mut v = serde_json::to_value(&schedule)?;
        v["index"] = json!(index_of[c.plan]);
        v["cluster_size"] = json!(c.cluster_size);
        v["sets_apart"] = json!(apart);
        v["description"] = json!(said);
        v["preferences"] = prefs_cmd::preferences_json(&echoes, &terms, &plans[c.plan]);
        v["cost"] = json!(costs[c.plan].cost);
        v["penalties"] = prefs_cmd::penalties_json(&terms, &plans[c.plan]);
        chosen.push(v);
    }
    outln!("  ({})", prefsched_select::DESCRIBE_MEANS);
    let t = sel.times;
    eprintln!(
        "stages: graphs {:.3} s, WL {:.3} s, embedding {:.3} s, clustering {:.3} s, choice {:.3} s",
        t.graphs.as_secs_f64(),
        t.wl.as_secs_f64(),
        t.embedding.as_secs_f64(),
        t.clustering.as_secs_f64(),
        t.choice.as_secs_f64()
    );
    if let Some(out) = &args.json {
        let doc = json!({
            "instance": p.name,
            "method": args.method.as_str(),
            "seed": args.seed,
            "features": args.features,
            "plans_in": given,
            "bound": bound,
            "chosen": chosen,
            "seconds": t.total().as_secs_f64(),
        });
        output::write_atomic(out, serde_json::to_string_pretty(&doc)?.as_bytes())?;
    }
    Ok(ExitCode::SUCCESS)
}
