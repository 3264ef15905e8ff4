//! Table I of the paper, and Algorithm 1 against the Python reference figures.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};
use prefsched_cp::Backend;
use prefsched_model::metrics::{normalised_l1, stats};
use prefsched_model::Problem;
use prefsched_plan::{DiverseOutcome, RoundStart};

use crate::{run_diverse, Settings};

/// Π_all metrics over the plans found up to and including `round`.
struct Snapshot {
    plans: usize,
    makespan: (f64, f64),
    l1: (f64, f64),
}

fn snapshot(out: &DiverseOutcome, round: usize) -> Snapshot {
    let plans: Vec<Vec<i64>> = out
        .all
        .iter()
        .filter(|p| p.round <= round)
        .map(|p| p.starts.clone())
        .collect();
    let ms = stats(
        out.all
            .iter()
            .filter(|p| p.round <= round)
            .map(|p| p.makespan as f64),
    );
    let l1 = normalised_l1(&plans, out.t_opt);
    Snapshot {
        plans: plans.len(),
        makespan: (ms.mean, ms.sd),
        l1: (l1.mean, l1.sd),
    }
}

fn empty_rounds(out: &DiverseOutcome) -> usize {
    out.rounds.iter().skip(1).filter(|r| !r.best_is_new).count()
}

/// The paper's Table I columns for rounds 1, 5 and 10 (or k), per instance and backend.
pub(crate) fn table1(
    insts: &[(String, Problem)],
    backends: &[Box<dyn Backend>],
    start: RoundStart,
    settings: Settings,
) -> Result<String> {
    let Settings { k, round_time, .. } = settings;
    let checkpoints: Vec<usize> = [1, 5, 10].into_iter().filter(|&r| r <= k).collect();
    let mut t = String::new();
    write!(t, "| instance | backend |")?;
    for r in &checkpoints {
        write!(t, " plans r{r} | makespan r{r} | L1 r{r} |")?;
    }
    writeln!(t, " empty rounds | seconds |")?;
    writeln!(
        t,
        "|---|---|{}---|---|",
        "---|---|---|".repeat(checkpoints.len())
    )?;
    // Per (density, backend): L1 at the last checkpoint, to show the density trend.
    let mut by_density: std::collections::BTreeMap<(String, String), Vec<f64>> = Default::default();
    for (name, p) in insts {
        for b in backends {
            let started = std::time::Instant::now();
            let out = run_diverse(p, b.as_ref(), start, settings)?;
            let secs = started.elapsed().as_secs_f64();
            write!(t, "| {name} | {} |", b.name())?;
            let mut last_l1 = 0.0;
            for &r in &checkpoints {
                let s = snapshot(&out, r);
                last_l1 = s.l1.0;
                write!(
                    t,
                    " {} | {:.1} ± {:.1} | {:.4} ± {:.4} |",
                    s.plans, s.makespan.0, s.makespan.1, s.l1.0, s.l1.1
                )?;
            }
            writeln!(t, " {} | {:.1} |", empty_rounds(&out), secs)?;
            let density = name.split('-').nth(1).unwrap_or("?").to_string();
            by_density
                .entry((density, b.name().to_string()))
                .or_default()
                .push(last_l1);
            eprintln!(
                "{name} {}: {} plans, {} empty rounds, {secs:.1}s",
                b.name(),
                out.all.len(),
                empty_rounds(&out)
            );
        }
    }
    writeln!(t)?;
    writeln!(
        t,
        "Mean normalised L1 of Π_all after round {} by precedence density:",
        checkpoints.last().copied().unwrap_or(k)
    )?;
    for ((density, backend), v) in &by_density {
        writeln!(
            t,
            "- {density}, {backend}: {:.4} over {} instances",
            v.iter().sum::<f64>() / v.len() as f64,
            v.len()
        )?;
    }
    writeln!(
        t,
        "\n{k} rounds of {round_time} s, α = 1.2, A = B = 1, one worker, round start {}, machine with {} cores.",
        start.as_str(),
        std::thread::available_parallelism().map_or(0, |n| n.get())
    )?;
    Ok(t)
}

/// An upper bound on the mean pairwise normalised L1 of `m` plans within `bound`: task `i` can
/// only start in [head_i, bound − tail_i] (precedences alone, resources ignored), and `m`
/// points in an interval of length R have pairwise distances summing to at most
/// ⌊m/2⌋·⌈m/2⌉·R (half at each end).
fn l1_upper_bound(p: &Problem, bound: i64, t_opt: i64, m: usize) -> f64 {
    let (heads, tails) = prefsched_plan::heads_and_tails(p);
    let range: i64 = heads
        .iter()
        .zip(&tails)
        .map(|(h, t)| (bound - t - h).max(0))
        .sum();
    let pairs = (m * (m - 1) / 2) as f64;
    let split = ((m / 2) * m.div_ceil(2)) as f64;
    range as f64 * split / pairs / (p.tasks.len() as f64 * t_opt as f64)
}

/// One row of the reference table.
struct RefRow {
    unique: usize,
    l1_best: Option<f64>,
    best_count: usize,
    empty: usize,
}

fn read_reference(path: &Path) -> Result<std::collections::HashMap<String, RefRow>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mut rows = std::collections::HashMap::new();
    for line in text.lines().filter(|l| l.starts_with("| t")) {
        let c: Vec<&str> = line.split('|').map(str::trim).collect();
        // | instance | opt | secs | unique | mean ms | L1 all | L1 round-best | round-best | empty |
        if c.len() < 10 {
            continue;
        }
        rows.insert(
            c[1].to_string(),
            RefRow {
                unique: c[4].parse().context("unique plans")?,
                l1_best: c[7].parse().ok(),
                best_count: c[8].parse().context("round-best plans")?,
                empty: c[9].parse().context("empty rounds")?,
            },
        );
    }
    Ok(rows)
}

/// Algorithm 1 at the reference's settings against the reference's figures.
pub(crate) fn versus_reference(
    insts: &[(String, Problem)],
    reference: &Path,
    backend: &dyn Backend,
    starts: &[RoundStart],
    settings: Settings,
) -> Result<String> {
    let Settings { k, round_time, .. } = settings;
    let refs = read_reference(reference)?;
    let mut t = String::new();
    writeln!(t, "| instance | start | unique plans (ref) | empty rounds (ref) | round-best L1 over m (ref) | ratio | upper bound | bound/ref |")?;
    writeln!(t, "|---|---|---|---|---|---|---|---|")?;
    struct Sum {
        empty: usize,
        unique: usize,
        ratios: Vec<f64>,
        at_least: usize,
        compared: usize,
    }
    let mut sums: Vec<Sum> = starts
        .iter()
        .map(|_| Sum {
            empty: 0,
            unique: 0,
            ratios: vec![],
            at_least: 0,
            compared: 0,
        })
        .collect();
    let mut ref_unique = 0;
    let mut ref_empty = 0;
    for (name, p) in insts {
        let Some(r) = refs.get(name) else { continue };
        ref_unique += r.unique;
        ref_empty += r.empty;
        for (si, &start) in starts.iter().enumerate() {
            let out = run_diverse(p, backend, start, settings)?;
            let m = r.best_count;
            let bests: Vec<Vec<i64>> = out
                .best
                .iter()
                .skip(1)
                .take(m)
                .map(|p| p.starts.clone())
                .collect();
            let ours = (bests.len() >= 2).then(|| normalised_l1(&bests, out.t_opt).mean);
            let ratio = match (ours, r.l1_best) {
                (Some(o), Some(rl)) => Some(o / rl),
                _ => None,
            };
            let s = &mut sums[si];
            s.empty += empty_rounds(&out);
            s.unique += out.all.len();
            if let Some(x) = ratio {
                s.ratios.push(x);
                s.compared += 1;
                s.at_least += usize::from(x >= 1.0);
            }
            let fmt = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.4}"));
            let ub = (m >= 2).then(|| l1_upper_bound(p, out.bound, out.t_opt, m));
            writeln!(
                t,
                "| {name} | {start:?} | {} ({}) | {} ({}) | {} ({}, m = {m}) | {} | {} | {} |",
                out.all.len(),
                r.unique,
                empty_rounds(&out),
                r.empty,
                fmt(ours),
                fmt(r.l1_best),
                ratio.map_or("-".into(), |x| format!("{x:.2}")),
                fmt(ub),
                match (ub, r.l1_best) {
                    (Some(u), Some(rl)) => format!("{:.2}", u / rl),
                    _ => "-".into(),
                },
            )?;
            eprintln!(
                "{name} {start:?}: {} plans, {} empty, L1 {} vs {}",
                out.all.len(),
                empty_rounds(&out),
                fmt(ours),
                fmt(r.l1_best)
            );
        }
    }
    let n = insts
        .iter()
        .filter(|(name, _)| refs.contains_key(name))
        .count()
        .max(1);
    writeln!(t)?;
    writeln!(
        t,
        "Reference: {ref_empty} empty rounds, {:.1} unique plans on average.",
        ref_unique as f64 / n as f64
    )?;
    for (s, start) in sums.iter().zip(starts) {
        writeln!(
            t,
            "- {} on {}: {} empty rounds of {}; {:.1} unique plans on average; round-best L1 ≥ reference on {}/{} instances, mean ratio {:.2}.",
            start.as_str(),
            backend.name(),
            s.empty,
            n * k,
            s.unique as f64 / n as f64,
            s.at_least,
            s.compared,
            s.ratios.iter().sum::<f64>() / s.ratios.len().max(1) as f64,
        )?;
    }
    writeln!(
        t,
        "\n{k} rounds of {round_time} s, α = 1.2, A = B = 1, one worker, machine with {} cores.",
        std::thread::available_parallelism().map_or(0, |n| n.get())
    )?;
    Ok(t)
}
