//! `prefsched-bench balance`: do two preferences of equal weight reach the balanced optimum of
//! their scale-free sum? For pairs of simple preferences drawn from an instance's features
//! (early / late / grouped per feature value), solve the pair scale-free and raw (the paper's
//! Σ w·λ) under the same budget, and a long reference solve of the scale-free objective; report
//! each preference's satisfaction and the gap of the scale-free sum Σ (λ_i − b_i)/R_i to the
//! reference's (the "balanced optimum": the best found, not a proof).

use std::fmt::Write as _;

use anyhow::{Context, Result};
use prefsched_cp::{Backend, SolveParams};
use prefsched_model::{FeatureValue, Problem};
use prefsched_plan::{solve_baseline, solve_preferred, Baseline, PreferredOptions};
use prefsched_prefs::{Preference, Preferences, Selector, Template, Uncompiled};

/// Simple preferences of an instance: every value of every feature early, late and grouped.
pub(crate) fn simple_preferences(problem: &Problem) -> Vec<Preference> {
    let mut out = Vec::new();
    for name in problem.feature_names() {
        let mut values: Vec<FeatureValue> = problem
            .tasks
            .iter()
            .filter_map(|t| t.features.get(&name).cloned())
            .collect();
        values.sort_by_key(|v| v.to_string());
        values.dedup();
        for v in values {
            let sel = Selector::Feature {
                name: name.clone(),
                value: v.clone(),
            };
            let count = sel.resolve(problem).map_or(0, |t| t.len());
            for (kind, template) in [
                ("early", Template::Early(sel.clone())),
                ("late", Template::Late(sel.clone())),
                ("grouped", Template::Group(sel.clone())),
            ] {
                // A group of one task has nothing to group.
                if kind == "grouped" && count < 2 {
                    continue;
                }
                out.push(Preference {
                    template,
                    weight: 1,
                    hard: false,
                    origin: format!("{name}={v} {kind}"),
                });
            }
        }
    }
    out
}

/// Pairs of the simple preferences, spread over the list (deterministic), at most `limit`.
fn pairs(prefs: &[Preference], limit: usize) -> Vec<(usize, usize)> {
    let mut all = Vec::new();
    for i in 0..prefs.len() {
        for j in i + 1..prefs.len() {
            all.push((i, j));
        }
    }
    if all.len() <= limit {
        return all;
    }
    let step = all.len() as f64 / limit as f64;
    (0..limit)
        .map(|k| all[(k as f64 * step) as usize])
        .collect()
}

fn params(d: f64, workers: usize) -> SolveParams {
    SolveParams {
        deterministic_limit: Some(d),
        workers,
        ..SolveParams::default()
    }
}

/// One solve of `pair`: its plan.
fn solve(
    problem: &Problem,
    backend: &dyn Backend,
    pair: &[Preference],
    raw: bool,
    baseline: &Baseline,
    params: SolveParams,
) -> Result<Vec<i64>> {
    let terms = if raw {
        Uncompiled::raw(pair)
    } else {
        Uncompiled::new(pair)
    };
    let options = PreferredOptions {
        params,
        ..PreferredOptions::default()
    };
    let out = solve_preferred(problem, backend, &terms, baseline, &options)?;
    out.starts.context("no plan")
}

/// The table for `problem`: `limit` pairs, each solved scale-free and raw under `dtime`
/// deterministic seconds (one worker) and once under `reference_dtime` with `workers`.
pub(crate) fn balance_table(
    name: &str,
    problem: &Problem,
    backend: &dyn Backend,
    limit: usize,
    dtime: f64,
    reference_dtime: f64,
    workers: usize,
) -> Result<String> {
    let baseline = solve_baseline(problem, backend, 1.2, &params(10.0, 1))?;
    let simple = simple_preferences(problem);
    let mut t = String::new();
    let _ = writeln!(
        t,
        "### {name} (bound {}; {dtime} deterministic s per solve, reference {reference_dtime} s × {workers} workers)\n",
        baseline.bound.bound
    );
    t.push_str("| preference A | preference B | scale-free: A, B | raw: A, B | reference: A, B | gap of the scale-free sum to the reference |\n|---|---|---|---|---|---|\n");
    let mut gaps = Vec::new();
    for (i, j) in pairs(&simple, limit) {
        let pair = [simple[i].clone(), simple[j].clone()];
        eprintln!("{name}: {} + {}", pair[0].origin, pair[1].origin);
        let ours = solve(problem, backend, &pair, false, &baseline, params(dtime, 1))?;
        let raw = solve(problem, backend, &pair, true, &baseline, params(dtime, 1))?;
        let reference = solve(
            problem,
            backend,
            &pair,
            false,
            &baseline,
            params(reference_dtime, workers),
        )?;
        // Everything measured on one set of scales: those of the reference solve's compile.
        let probe = prefsched_plan::probe_params(&params(dtime, 1));
        let compiled: Preferences = prefsched_plan::CompileTerms::compile(
            &Uncompiled::new(&pair),
            problem,
            &baseline.context(backend, &probe),
        )?;
        let sat = |s: &[i64]| {
            let v = compiled.satisfaction(s);
            format!(
                "{:.0} %, {:.0} %",
                100.0 * v[0].unwrap_or(f64::NAN),
                100.0 * v[1].unwrap_or(f64::NAN)
            )
        };
        let best = compiled
            .scale_free_cost(&ours)
            .min(compiled.scale_free_cost(&reference));
        let gap = compiled.scale_free_cost(&ours) - best;
        gaps.push(gap);
        let _ = writeln!(
            t,
            "| {} | {} | {} | {} | {} | {:.3} |",
            pair[0].origin,
            pair[1].origin,
            sat(&ours),
            sat(&raw),
            sat(&reference),
            gap
        );
    }
    let n = gaps.len().max(1) as f64;
    let within = gaps.iter().filter(|g| **g <= 0.05).count();
    let _ = writeln!(
        t,
        "\nmean gap {:.3}, worst {:.3}; {within} of {} pairs within 0.05 of the reference.\n",
        gaps.iter().sum::<f64>() / n,
        gaps.iter().copied().fold(0.0, f64::max),
        gaps.len()
    );
    Ok(t)
}
