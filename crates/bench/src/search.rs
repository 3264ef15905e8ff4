//! `prefsched-bench search`: one plain solve against large-neighbourhood search
//! ([`prefsched_plan::solve_lns`]) at the same deterministic budget, on the hidden objectives
//! of the simulated people of `people` (the same draw: same seed, same people).
//!
//! Each person's preferences are compiled once (their scales probed once) and solved within
//! the bound of the instance's preference-free plan, one worker, from that plan, for every
//! budget and both searches, one solve at a time (so wall times are not shared). Reported per
//! instance and budget: the mean hidden cost (0 = each preference at its best alone, 1 = as on
//! the preference-free plan, weighted), the mean gap to the best plan any solve of the run
//! found for that person, how often LNS is better / equal / worse, and the wall seconds.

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

/// Both searches at every budget for one person: `[budget][search]`.
type PersonRuns = Vec<[Option<Solved>; 2]>;

const SEARCHES: [&str; 2] = ["plain", "lns"];

/// Run every person of every instance and write the table (Markdown).
pub(crate) fn search(
    instances: &[(String, Problem)],
    backend: &dyn Backend,
    c: &SearchConfig,
) -> Result<String> {
    let mut md = String::new();
    writeln!(
        md,
        "| instance | budget (det. s) | people | mean cost plain | mean cost LNS | mean gap plain | mean gap LNS | LNS better / equal / worse | wall s plain | wall s LNS |"
    )?;
    writeln!(md, "|---|---|---|---|---|---|---|---|---|---|")?;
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
                let mut row = [None, None];
                for (s, slot) in row.iter_mut().enumerate() {
                    let options = PreferredOptions {
                        params: SolveParams {
                            workers: 1,
                            deterministic_limit: Some(budget),
                            ..SolveParams::default()
                        },
                        hint: Some(baseline.starts.clone()),
                        lns: (s == 1).then(LnsConfig::default),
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
            let mut cost = [0.0; 2];
            let mut gap = [0.0; 2];
            let mut wall = [0.0; 2];
            let mut count = 0usize;
            let (mut better, mut equal, mut worse) = (0, 0, 0);
            for runs in &all {
                let best = runs
                    .iter()
                    .flatten()
                    .flatten()
                    .map(|x| x.cost)
                    .fold(f64::INFINITY, f64::min);
                let [Some(p), Some(l)] = runs[b] else {
                    continue;
                };
                count += 1;
                for (s, x) in [p, l].iter().enumerate() {
                    cost[s] += x.cost;
                    gap[s] += x.cost - best;
                    wall[s] += x.seconds;
                }
                let eps = 1e-9 * p.cost.abs().max(1.0);
                if l.cost < p.cost - eps {
                    better += 1;
                } else if l.cost > p.cost + eps {
                    worse += 1;
                } else {
                    equal += 1;
                }
            }
            let n = count.max(1) as f64;
            writeln!(
                md,
                "| {name} | {budget} | {count} | {:.3} | {:.3} | {:.3} | {:.3} | {better} / {equal} / {worse} | {:.2} | {:.2} |",
                cost[0] / n,
                cost[1] / n,
                gap[0] / n,
                gap[1] / n,
                wall[0] / n,
                wall[1] / n,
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
