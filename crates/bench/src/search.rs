//! `prefsched-bench search`: one plain solve, one plain solve from a warm start improved by
//! group moves ([`prefsched_plan::polish`]) and large-neighbourhood search
//! ([`prefsched_plan::solve_lns`]) at the same deterministic budget, on the hidden objectives
//! of the simulated people of `people` (the same draw: same seed, same people).
//!
//! Each person's preferences are compiled once (their scales probed once) and solved within
//! the bound of the instance's preference-free plan, one worker, from that plan, for every
//! budget and every search, one solve at a time (so wall times are not shared). Reported per
//! instance and budget: the mean hidden cost (0 = each preference at its best alone, 1 = as on
//! the preference-free plan, weighted), the mean gap to the best plan any solve of the run
//! found for that person, how often each search is better / equal / worse than the plain
//! one, and the wall seconds.

use std::fmt::Write as _;
use std::time::Instant;

use anyhow::{Context, Result};
use prefsched_cp::{Backend, SolveParams};
use prefsched_model::Problem;
use prefsched_plan::{
    probe_params, solve_baseline, solve_preferred, CompileTerms, LnsConfig, PreferredOptions,
};
use prefsched_prefs::whatif::Fixed;
use prefsched_prefs::{Preferences, Uncompiled};

use crate::people::draw_people;

/// How a `search` run goes.
pub(crate) struct SearchConfig {
    /// People per instance.
    pub people: usize,
    /// Seed of the people (as `people --seed`).
    pub seed: u64,
    /// Deterministic budgets compared.
    pub budgets: Vec<f64>,
    /// Deterministic seconds of the preference-free solve.
    pub seed_dtime: f64,
}

/// One solve's outcome.
#[derive(Clone, Copy)]
struct Solved {
    cost: f64,
    seconds: f64,
}

/// Every search at every budget for one person: `[budget][search]`.
type PersonRuns = Vec<[Option<Solved>; 3]>;

/// The searches compared: one plain solve from the warm start as chosen; the same from that
/// start improved by group moves; LNS (group moves only where LNS does not run, as in
/// `solve_preferred`).
const SEARCHES: [&str; 3] = ["plain", "moves", "lns"];

/// Run every person of every instance and write the table (Markdown).
pub(crate) fn search(
    instances: &[(String, Problem)],
    backend: &dyn Backend,
    c: &SearchConfig,
) -> Result<String> {
    let mut md = String::new();
    let heads = |what: &str| SEARCHES.map(|x| format!("{what} {x}")).join(" | ");
    let versus = SEARCHES[1..]
        .iter()
        .map(|x| format!("{x} better / equal / worse"))
        .collect::<Vec<_>>()
        .join(" | ");
    writeln!(
        md,
        "| instance | budget (det. s) | people | {} | {} | {versus} | {} |",
        heads("mean cost"),
        heads("mean gap"),
        heads("wall s"),
    )?;
    writeln!(
        md,
        "|---|---|---|{}",
        "---|".repeat(3 * SEARCHES.len() + SEARCHES.len() - 1)
    )?;
    for (name, problem) in instances {
        let seed_params = SolveParams {
            workers: 1,
            deterministic_limit: Some(c.seed_dtime),
            ..SolveParams::default()
        };
        let baseline = solve_baseline(problem, backend, crate::people::ALPHA, &seed_params)?;
        let people = draw_people(problem, name, c.seed, c.people)?;
        let mut all: Vec<PersonRuns> = Vec::new();
        for (k, prefs) in people.iter().enumerate() {
            let probe = probe_params(&seed_params);
            let terms: Preferences =
                Uncompiled::new(prefs).compile(problem, &baseline.context(backend, &probe))?;
            let mut runs: PersonRuns = Vec::new();
            for &budget in &c.budgets {
                let mut row = [None; 3];
                for (s, slot) in row.iter_mut().enumerate() {
                    let options = PreferredOptions {
                        params: SolveParams {
                            workers: 1,
                            deterministic_limit: Some(budget),
                            ..SolveParams::default()
                        },
                        hint: Some(baseline.starts.clone()),
                        lns: (s == 2).then(LnsConfig::default),
                        polish: s >= 1,
                        ..PreferredOptions::default()
                    };
                    let started = Instant::now();
                    let out =
                        solve_preferred(problem, backend, &Fixed(&terms), &baseline, &options)
                            .with_context(|| format!("{name} person {k}"))?;
                    let seconds = started.elapsed().as_secs_f64();
                    *slot = out.starts.map(|st| Solved {
                        cost: terms.scale_free_cost(&st),
                        seconds,
                    });
                    eprintln!(
                        "{name} person {k} budget {budget} {}: {}",
                        SEARCHES[s],
                        slot.map_or("no plan".to_string(), |x| format!(
                            "cost {:.4}, {:.2} s",
                            x.cost, x.seconds
                        ))
                    );
                }
                runs.push(row);
            }
            all.push(runs);
        }
        for (b, &budget) in c.budgets.iter().enumerate() {
            let mut cost = [0.0; 3];
            let mut gap = [0.0; 3];
            let mut wall = [0.0; 3];
            let mut count = 0usize;
            let mut versus = [[0usize; 3]; 3];
            for runs in &all {
                let best = runs
                    .iter()
                    .flatten()
                    .flatten()
                    .map(|x| x.cost)
                    .fold(f64::INFINITY, f64::min);
                let [Some(p), Some(m), Some(l)] = runs[b] else {
                    continue;
                };
                count += 1;
                for (s, x) in [p, m, l].iter().enumerate() {
                    cost[s] += x.cost;
                    gap[s] += x.cost - best;
                    wall[s] += x.seconds;
                    let eps = 1e-9 * p.cost.abs().max(1.0);
                    let k = if x.cost < p.cost - eps {
                        0
                    } else if x.cost > p.cost + eps {
                        2
                    } else {
                        1
                    };
                    versus[s][k] += 1;
                }
            }
            let n = count.max(1) as f64;
            let mean =
                |v: &[f64; 3], digits: usize| v.map(|x| format!("{:.digits$}", x / n)).join(" | ");
            let against = versus[1..]
                .iter()
                .map(|[b, e, w]| format!("{b} / {e} / {w}"))
                .collect::<Vec<_>>()
                .join(" | ");
            writeln!(
                md,
                "| {name} | {budget} | {count} | {} | {} | {against} | {} |",
                mean(&cost, 3),
                mean(&gap, 3),
                mean(&wall, 2),
            )?;
        }
    }
    Ok(md)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On the tiny instance both searches find plans and the table has a row per budget.
    #[test]
    fn table_has_a_row_per_budget() {
        let backend = prefsched_testkit::cpsat();
        let c = SearchConfig {
            people: 2,
            seed: 1,
            budgets: vec![0.05, 0.2],
            seed_dtime: 0.5,
        };
        let md = search(
            &[("tiny".to_string(), prefsched_testkit::tiny())],
            &backend,
            &c,
        )
        .unwrap();
        assert_eq!(md.lines().filter(|l| l.starts_with("| tiny |")).count(), 2);
        assert!(md.contains("| tiny | 0.2 | 2 |"), "{md}");
    }
}
