//! Aimed solves: after Algorithm 1, one short solve per latent direction
//! ([`prefsched_prefs::latent`]) — what the person has said plus that one direction, weighed
//! scale-free — so that whatever simple preference the person holds but has not said yet, the
//! round holds a plan near the best for it that keeps what they said. Then the shown plans
//! are chosen to keep those captures ([`cover`]).
//!
//! Why (docs/diverse.md, "Aimed rounds"): the start-time L1 distance of Algorithm 1 rewards
//! moving many tasks, so a plan that changes where 4 low-stock tasks go counts for little,
//! and small groups were missed. A direction's solve targets exactly one group statistic
//! (its first start, its last end, its spread, one group's position relative to another), so
//! small groups count as much as large ones.
//!
//! Each direction's best value alone within the bound is measured once per session (the
//! first round that aims at it: its "alone" solve is also its probe, [`Probed`]) and reused:
//! later rounds weigh it against the stated preferences by its range, like a stated one.
//! Solves are deterministic under [`Settings::aim_limit`] (deterministic time), each on one
//! worker; two run at once on a machine with two cores, which does not change their results.

use std::collections::HashMap;

use prefsched_cp::{Backend, SolveParams, Status, StopToken};
use prefsched_model::Problem;
use prefsched_plan::{
    best_start, parallel_map_reporting, solve_preferred, warm_start, Baseline, Limit,
    PreferredOptions,
};
use prefsched_prefs::latent::Direction;
use prefsched_prefs::whatif::{is_kept, Fixed, KEPT};
use prefsched_prefs::{
    probe_key, HardConstraint, Preference, Preferences, Probed, Scale, ScaleSource, Uncompiled,
};

use crate::{SessionError, Settings};

/// A direction a round aimed at, as stored with the round.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Aimed {
    /// The direction in words (its echo).
    pub direction: String,
    /// Its [`probe_key`] (empty for an emphasised stated preference).
    pub key: String,
    /// The round's plan for it (index into [`crate::Round::plans`]): the best found for
    /// the stated preferences plus this direction.
    pub plan: usize,
    /// Its best value alone within the bound, and where that comes from.
    pub best: i64,
    /// Where `best` comes from.
    pub source: ScaleSource,
}

/// What one aimed solve targets.
#[derive(Clone, Debug)]
pub(crate) enum Target {
    /// The stated preferences plus a latent direction.
    Latent(Direction),
    /// The stated preferences with stated preference `i` kept at [`KEPT`] or more (a hard
    /// floor on its penalty), the most for the others: the trade-off a person sees when that
    /// one matters more than they said. "Keeps “red early” at 80 % or more" is a promise the
    /// plan keeps, which a larger weight does not make (the weight 3× this replaced: measured
    /// in docs/diverse.md, "Kept preferences").
    Keep(usize),
}

/// How many times the aimed limit a kept preference's solve gets. With a hard floor a short
/// solve mostly stays near its warm start: measured on the demo's round 2 (three preferences
/// said), "red early" kept at 91 % left the inspections at −44 % with the aimed limit (0.05
/// deterministic s); with 4 times it (large-neighbourhood search runs from 0.1) 80 % and 37 %,
/// the point a 0.25 s solve of every target finds. Kept targets are few (one per soft stated
/// preference), so this costs about 1.5 s of a round's aimed stage on 2 cores.
pub(crate) const KEEP_BUDGET: f64 = 4.0;

/// One target's result.
pub(crate) struct Found {
    /// The target.
    pub(crate) target: Target,
    /// Its echo.
    pub(crate) echo: String,
    /// A latent direction's best alone (`None` for a stated preference's target).
    pub(crate) probed: Option<Probed>,
    /// A latent direction's value on the run's preference-free plan (0 for a stated
    /// preference's target).
    pub(crate) baseline: i64,
    /// Plans found: the aimed plan first, then the alone plan when it differs.
    pub(crate) plans: Vec<Vec<i64>>,
}

/// What the aimed solves of a round share.
pub(crate) struct AimContext<'a> {
    pub(crate) problem: &'a Problem,
    pub(crate) backend: &'a dyn Backend,
    pub(crate) settings: &'a Settings,
    /// The preferences in force.
    pub(crate) stated: &'a [Preference],
    /// The run's baseline (bound and preference-free plan).
    pub(crate) baseline: &'a Baseline,
    /// Plans already found (warm-start candidates).
    pub(crate) pool: &'a [Vec<i64>],
    /// Probe results known (the session's and this round's).
    pub(crate) known: &'a [Probed],
    pub(crate) stop: Option<&'a StopToken>,
}

/// The targets of a round's aimed solves: with two or more soft stated preferences, each one
/// kept at [`KEPT`]; then every latent direction of the problem except those the person has stated
/// (same kind and tasks), at most `settings.aim`; when there are more, a window that moves
/// with the round index, so that successive rounds cover them all.
pub(crate) fn chosen(
    problem: &Problem,
    settings: &Settings,
    stated: &[Preference],
    round: usize,
) -> Vec<Target> {
    let soft: Vec<usize> = (0..stated.len())
        .filter(|&i| !stated[i].enforced())
        .collect();
    let mut out: Vec<Target> = if soft.len() >= 2 {
        soft.into_iter().map(Target::Keep).collect()
    } else {
        Vec::new()
    };
    out.extend(
        latent(problem, settings, stated, round)
            .into_iter()
            .map(Target::Latent),
    );
    out
}

/// The latent directions of [`chosen`].
fn latent(
    problem: &Problem,
    settings: &Settings,
    stated: &[Preference],
    round: usize,
) -> Vec<Direction> {
    let said: Vec<String> = stated.iter().map(|p| probe_key(problem, p)).collect();
    let all: Vec<Direction> = prefsched_prefs::latent::directions(problem)
        .into_iter()
        .filter(|d| !said.contains(&probe_key(problem, &d.preference(1))))
        .collect();
    if all.len() <= settings.aim {
        return all;
    }
    let start = round.wrapping_mul(settings.aim) % all.len();
    (0..settings.aim)
        .map(|i| all[(start + i) % all.len()].clone())
        .collect()
}

/// The weight a direction gets next to the stated preferences: their mean weight (1 without
/// any), so that it counts like one more preference of the same importance.
pub(crate) fn direction_weight(stated: &[Preference]) -> i64 {
    let soft: Vec<i64> = stated
        .iter()
        .filter(|p| !p.enforced())
        .map(|p| p.weight)
        .collect();
    if soft.is_empty() {
        return 1;
    }
    let sum: i64 = soft.iter().sum();
    ((sum + soft.len() as i64 / 2) / soft.len() as i64).max(1)
}

/// Run the aimed solves of `directions` (two at a time where two cores are free); results
/// in direction order. A stop request skips the directions not started.
pub(crate) fn aim(
    ctx: &AimContext<'_>,
    directions: &[Target],
    done: &mut dyn FnMut(usize),
) -> Result<Vec<Found>, SessionError> {
    let threads = std::thread::available_parallelism()
        .map_or(1, std::num::NonZeroUsize::get)
        .min(2);
    let results = parallel_map_reporting(
        directions,
        threads,
        |i, target| match target {
            Target::Latent(d) => one(ctx, d, i),
            Target::Keep(k) => kept(ctx, *k, i),
        },
        done,
    );
    let mut out = Vec::new();
    for r in results {
        if let Some(f) = r? {
            out.push(f);
        }
    }
    Ok(out)
}

/// One direction: its best alone (unless known), then, with stated preferences, the stated
/// ones plus it. `None` when stopped or when no plan was found in the limit.
fn one(ctx: &AimContext<'_>, d: &Direction, i: usize) -> Result<Option<Found>, SessionError> {
    if ctx.stop.is_some_and(StopToken::is_stopped) {
        return Ok(None);
    }
    let problem = ctx.problem;
    let bound = ctx.baseline.bound.bound;
    let params = params(ctx, i, ctx.settings.aim_limit);
    let options = |hint: Option<&Vec<i64>>| PreferredOptions {
        params: params.clone(),
        a: ctx.settings.a,
        hint: hint.cloned(),
        ..PreferredOptions::default()
    };
    let pref = d.preference(direction_weight(ctx.stated));
    let key = probe_key(problem, &pref);
    let echo = prefsched_prefs::echo(problem, &pref)?;
    let alone = Preferences::compile(problem, std::slice::from_ref(&pref), bound)?;
    let known = ctx.known.iter().find(|k| k.key == key && k.bound == bound);
    let mut plans = Vec::new();
    let probed = match known {
        Some(k) if !ctx.stated.is_empty() => k.clone(),
        _ => {
            let hint = best_start(problem, &alone, bound, ctx.settings.a, ctx.pool);
            let out = solve_preferred(
                problem,
                ctx.backend,
                &Uncompiled::raw(std::slice::from_ref(&pref)),
                ctx.baseline,
                &options(hint),
            )?;
            // No plan in the limit (large problems): the solve's warm start is the best
            // plan known for the direction (an upper bound on its best, like any aimed one).
            let Some(s) = out.starts.or(out.warm_start) else {
                return Ok(None);
            };
            let v = alone.values(&s)[0];
            plans.push(s);
            let source = if out.status == Status::Optimal {
                ScaleSource::Proven
            } else {
                ScaleSource::Aimed
            };
            // `settle` then lowers it to the best any plan of the round reaches.
            let (best, source) = match known {
                Some(k) if k.best <= v => (k.best, k.source),
                _ => (v, source),
            };
            Probed {
                key,
                bound,
                best,
                source,
            }
        }
    };
    if !ctx.stated.is_empty() {
        let mut prefs = ctx.stated.to_vec();
        prefs.push(pref);
        let mut known = ctx.known.to_vec();
        known.push(probed.clone());
        let extra = plans.clone();
        if let Some(s) = solve_with(ctx, &prefs, &known, params, &extra, None)? {
            plans.insert(0, s);
        }
    }
    if plans.is_empty() {
        return Ok(None);
    }
    Ok(Some(Found {
        target: Target::Latent(d.clone()),
        echo,
        probed: Some(probed),
        baseline: alone.values(&ctx.baseline.starts)[0],
        plans,
    }))
}

/// The parameters of aimed solve `i`, under `limit`.
fn params(ctx: &AimContext<'_>, i: usize, limit: Limit) -> SolveParams {
    let mut params = SolveParams {
        workers: 1,
        seed: ctx.settings.seed.wrapping_add(i as u64),
        stop: ctx.stop.cloned(),
        ..SolveParams::default()
    };
    limit.apply(&mut params);
    params
}

/// Solve `prefs` (scale-free, reusing `known` probes) within the run's bound under `params`,
/// hinted with the best of the pool and `extra` under their objective; with `keep`, that
/// preference kept at [`KEPT`] or more ([`keep_floor`]). The plan, if any.
fn solve_with(
    ctx: &AimContext<'_>,
    prefs: &[Preference],
    known: &[Probed],
    params: SolveParams,
    extra: &[Vec<i64>],
    keep: Option<usize>,
) -> Result<Option<Vec<i64>>, SessionError> {
    let terms = Uncompiled::new(prefs).known(known);
    let probe = prefsched_plan::probe_params(&params);
    let mut combined = prefsched_plan::CompileTerms::compile(
        &terms,
        ctx.problem,
        &ctx.baseline.context(ctx.backend, &probe),
    )?;
    if let Some(k) = keep {
        if !keep_floor(&mut combined, k) {
            return Ok(None);
        }
    }
    let bound = ctx.baseline.bound.bound;
    // The warm start: the best of the pool and `extra` under this objective, improved by
    // group moves with the next best as donors (also before a kept target's neighbourhood
    // search, which the solve itself would not polish: measured with, docs/search.md,
    // "Donors"). A plain solve polishes its own candidates once more (this hint first, the
    // terms' plans and the baseline as donors): the measured configuration.
    let candidates = ctx.pool.iter().chain(extra);
    let hint = warm_start(
        ctx.problem,
        &combined,
        bound,
        ctx.settings.a,
        candidates,
        true,
    );
    let out = solve_preferred(
        ctx.problem,
        ctx.backend,
        &Fixed(&combined),
        ctx.baseline,
        &PreferredOptions {
            params,
            a: ctx.settings.a,
            hint,
            ..PreferredOptions::default()
        },
    )?;
    // No plan in the limit: the warm start (within the bound and the hard preferences,
    // checked) is the best known for this objective.
    Ok(out.starts.or(out.warm_start))
}

/// Add to preference `k` of `compiled` the hard floor of [`Target::Keep`]: its penalty at
/// most `best + ⌊(1 − KEPT)·span⌋`, i.e. its satisfaction at least [`KEPT`]. `false` when it
/// has no scale (raw weighting, or enforced), so no satisfaction to keep.
fn keep_floor(compiled: &mut Preferences, k: usize) -> bool {
    let Some(scale) = compiled.scales.get(k).copied().flatten() else {
        return false;
    };
    let item = &mut compiled.items[k];
    // The largest penalty with satisfaction ≥ KEPT (the epsilon: (1 − 0.8)·span is a hair
    // below a whole number in floating point when it should be one).
    let slack = ((1.0 - KEPT) * scale.span() as f64 + 1e-9).floor() as i64;
    item.hard.push(HardConstraint {
        expr: item.penalty.clone(),
        min: i64::MIN,
        max: scale.best.saturating_add(slack),
        origin: format!("kept at {:.0} % or more", KEPT * 100.0),
    });
    true
}

/// The stated preferences with stated preference `k` kept at [`KEPT`] or more.
fn kept(ctx: &AimContext<'_>, k: usize, i: usize) -> Result<Option<Found>, SessionError> {
    if ctx.stop.is_some_and(StopToken::is_stopped) {
        return Ok(None);
    }
    let params = params(ctx, i, ctx.settings.aim_limit.share(KEEP_BUDGET));
    let Some(s) = solve_with(ctx, ctx.stated, ctx.known, params, &[], Some(k))? else {
        return Ok(None);
    };
    let echo = ctx.stated[k].origin.clone();
    Ok(Some(Found {
        target: Target::Keep(k),
        echo: format!("“{echo}” kept at {:.0} % or more", KEPT * 100.0),
        probed: None,
        baseline: 0,
        plans: vec![s],
    }))
}

/// The shown plans that keep the aimed captures: starting from the plans already kept
/// (`keep`), greedily add the plan that most lowers Σ_d min over the chosen plans of κ_d,
/// κ_d = the scale-free cost of the stated preferences plus direction d (what d's solve
/// minimised), while a plan lowers it by at least [`COVER_GAIN`] and fewer than `slots` are
/// added. `costs[d][p]` is κ_d of plan p. Ties go to the lower plan index.
pub(crate) fn cover(costs: &[Vec<f64>], keep: &[usize], slots: usize) -> Vec<usize> {
    let n = costs.first().map_or(0, Vec::len);
    let mut best: Vec<f64> = costs
        .iter()
        .map(|c| {
            keep.iter()
                .filter_map(|&p| c.get(p).copied())
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    let mut out = Vec::new();
    while out.len() < slots {
        let gain = |p: usize| -> f64 {
            costs
                .iter()
                .zip(&best)
                .map(|(c, &b)| {
                    let v = c[p];
                    if b.is_infinite() {
                        // Nothing chosen covers d yet: any plan is worth its distance from
                        // the baseline (κ = weight there), at least COVER_GAIN.
                        (1.0 - v).max(COVER_GAIN)
                    } else {
                        (b - v).max(0.0)
                    }
                })
                .sum()
        };
        let Some((p, g)) = (0..n)
            .filter(|p| !keep.contains(p) && !out.contains(p))
            .map(|p| (p, gain(p)))
            .fold(None, |acc: Option<(usize, f64)>, (p, g)| match acc {
                Some((_, bg)) if bg >= g => acc,
                _ => Some((p, g)),
            })
        else {
            break;
        };
        if g < COVER_GAIN {
            break;
        }
        for (c, b) in costs.iter().zip(best.iter_mut()) {
            *b = b.min(c[p]);
        }
        out.push(p);
    }
    out
}

/// The least total gain (in the units of the scale-free cost: a preference left at its
/// preference-free value costs its weight) for which a plan takes a shown slot from the
/// clustering.
pub(crate) const COVER_GAIN: f64 = 0.02;

/// κ_d of every plan for every found direction (rows in `found` order): the scale-free cost
/// of the stated preferences plus the direction, with the scales measured this round.
pub(crate) fn direction_costs(
    problem: &Problem,
    stated: &Preferences,
    found: &[Found],
    plans: &[Vec<i64>],
    weight: i64,
) -> Result<Vec<Vec<f64>>, SessionError> {
    let stated_cost: Vec<f64> = plans.iter().map(|s| stated.scale_free_cost(s)).collect();
    let mut out = Vec::with_capacity(found.len());
    for f in found {
        let row = match &f.target {
            Target::Latent(d) => {
                let pref = d.preference(weight);
                let alone =
                    Preferences::compile(problem, std::slice::from_ref(&pref), stated.bound)?;
                let scale = f.scale();
                plans
                    .iter()
                    .zip(&stated_cost)
                    .map(|(s, &c)| {
                        c + scale.map_or(0.0, |sc| weight as f64 * sc.cost(alone.values(s)[0]))
                    })
                    .collect()
            }
            Target::Keep(k) => {
                // A plan below the floor is worth nothing to this target: as if every
                // stated preference stayed at its preference-free value.
                let missed: f64 = stated
                    .items
                    .iter()
                    .zip(&stated.scales)
                    .filter(|(_, sc)| sc.is_some())
                    .map(|(c, _)| c.preference.weight as f64)
                    .sum();
                plans
                    .iter()
                    .zip(&stated_cost)
                    .map(|(s, &c)| {
                        let v = stated.values(s)[*k];
                        let kept = stated.scales[*k].is_some_and(|sc| is_kept(sc.satisfaction(v)));
                        if kept {
                            c
                        } else {
                            c + missed
                        }
                    })
                    .collect()
            }
        };
        out.push(row);
    }
    Ok(out)
}

/// κ of every plan for every watched direction ([`prefsched_prefs::latent::watched`]) in a
/// round where nothing is said yet (the only rounds whose cover watches them): the direction
/// scaled between the best of `plans` for it (0) and its value on the preference-free plan
/// `baseline` (its `weight`), so that the cover keeps on show the round's best plan for it as
/// it does for an aimed one. No solve aims at these; directions no plan improves on the
/// baseline add no row.
pub(crate) fn watched_costs(
    problem: &Problem,
    plans: &[Vec<i64>],
    baseline: &[i64],
    bound: i64,
    weight: i64,
) -> Result<Vec<Vec<f64>>, SessionError> {
    let mut out = Vec::new();
    for d in prefsched_prefs::latent::watched(problem) {
        let alone = Preferences::compile(problem, &[d.preference(weight)], bound)?;
        let values: Vec<i64> = plans.iter().map(|s| alone.values(s)[0]).collect();
        let base = alone.values(baseline)[0];
        let Some(best) = values.iter().copied().min().filter(|&b| b < base) else {
            continue;
        };
        let span = (base - best) as f64;
        out.push(
            values
                .iter()
                .map(|&v| weight as f64 * (v - best) as f64 / span)
                .collect(),
        );
    }
    Ok(out)
}

/// Lower each latent direction's best alone to the best that any of `plans` or of the found
/// plans reaches (an aimed plan for one direction can beat another's short solve), so that no
/// plan of the round is "better than the best".
pub(crate) fn settle(
    problem: &Problem,
    found: &mut [Found],
    plans: &[Vec<i64>],
    bound: i64,
) -> Result<(), SessionError> {
    let extra: Vec<Vec<i64>> = found.iter().flat_map(|f| f.plans.clone()).collect();
    for f in found.iter_mut() {
        let (Target::Latent(d), Some(p)) = (&f.target, f.probed.as_mut()) else {
            continue;
        };
        let alone = Preferences::compile(problem, &[d.preference(1)], bound)?;
        let least = plans.iter().chain(&extra).map(|s| alone.values(s)[0]).min();
        if let Some(v) = least.filter(|&v| v < p.best) {
            p.best = v;
            p.source = ScaleSource::Aimed;
        }
    }
    Ok(())
}

impl Found {
    /// A latent direction's range: its best alone and its value on the preference-free plan
    /// (`None` for a stated preference's target, whose preferences carry their own scales).
    fn scale(&self) -> Option<Scale> {
        self.probed.as_ref().map(|p| Scale {
            best: p.best.min(self.baseline),
            baseline: self.baseline,
            source: p.source,
        })
    }
}

/// What a round stores of its aimed solves: each target in words, with its plan's index in
/// `at` (a latent direction also with its best alone, reused by later rounds).
pub(crate) fn stored(found: &[Found], at: &HashMap<&[i64], usize>) -> Vec<Aimed> {
    found
        .iter()
        .filter_map(|f| {
            let plan = *at.get(f.plans.first()?.as_slice())?;
            Some(Aimed {
                direction: f.echo.clone(),
                key: f
                    .probed
                    .as_ref()
                    .map_or_else(String::new, |p| p.key.clone()),
                plan,
                best: f.probed.as_ref().map_or(0, |p| p.best),
                source: f.probed.as_ref().map_or(ScaleSource::Plans, |p| p.source),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use prefsched_plan::ObjectiveTerms;

    /// The floor of a kept preference is its best + ⌊0.2·span⌋ (KEPT = 80 %): a plan at the floor
    /// keeps it (no violation), one unit above breaks it; without a scale there is no floor.
    #[test]
    fn the_keep_floor_is_kept_satisfaction_as_a_hard_bound() {
        let problem = prefsched_testkit::case_study();
        let plan = prefsched_plan::greedy_schedule(&problem)
            .starts(&problem)
            .expect("greedy starts");
        let bound = prefsched_plan::makespan(&problem, &plan);
        let pref = prefsched_prefs::latent::directions(&problem)[0].preference(1);
        let raw = Preferences::compile(&problem, std::slice::from_ref(&pref), bound).unwrap();
        let v = raw.values(&plan)[0];
        assert!(
            !keep_floor(&mut raw.clone(), 0),
            "raw weighting: nothing to keep"
        );
        // Scales whose span (wide enough to be the range itself, a multiple of 10 so that
        // 20 % of it is a whole number) put the plan exactly at the floor, then one unit past.
        assert!((KEPT - 0.8).abs() < 1e-12, "written for 80 %");
        let span = 10 * (v.abs() + 100);
        let slack = span / 5;
        for (best, met) in [(v - slack, true), (v - slack - 1, false)] {
            let scale = Scale {
                best,
                baseline: best + span,
                source: ScaleSource::Proven,
            };
            assert_eq!(scale.span(), span);
            let mut c = raw.clone().with_scales(vec![Some(scale)]);
            assert!(keep_floor(&mut c, 0));
            let sat = c.satisfaction(&plan)[0].unwrap();
            assert_eq!(is_kept(sat), met, "satisfaction {sat}");
            assert_eq!(c.violations(&problem, &plan).is_empty(), met);
        }
    }

    /// A watched direction gets a row only where some plan beats the baseline for it: 0 at
    /// the best plan, its weight at the baseline.
    #[test]
    fn watched_rows_scale_between_the_rounds_best_and_the_baseline() {
        let problem = prefsched_testkit::case_study();
        let base = prefsched_plan::greedy_schedule(&problem)
            .starts(&problem)
            .expect("greedy starts");
        // Everything 10 later: the same order, so a valid plan, better for every "late".
        let later: Vec<i64> = base.iter().map(|t| t + 10).collect();
        let bound = prefsched_plan::makespan(&problem, &later);
        let plans = vec![base.clone(), later];
        let watched = prefsched_prefs::latent::watched(&problem);
        let late: Vec<_> = watched
            .iter()
            .filter(|d| matches!(d.template, prefsched_prefs::Template::Late(_)))
            .collect();
        assert_eq!(watched.len(), 6, "inspection = false, low_stock = false");
        assert_eq!(late.len(), 2);
        let rows = watched_costs(&problem, &plans, &base, bound, 2).unwrap();
        assert_eq!(
            rows,
            vec![vec![2.0, 0.0]; 2],
            "only the two late ones improve"
        );
    }

    /// The cover starts from the kept plans, takes the plan that lowers Σ_d min κ_d most, and
    /// stops at the slots or when no plan gains `COVER_GAIN`.
    #[test]
    fn cover_picks_greedily_from_the_kept_plans() {
        // Three directions, four plans; plan 0 is kept.
        let costs = vec![
            vec![1.0, 0.0, 1.0, 0.5],
            vec![1.0, 1.0, 0.0, 0.5],
            vec![0.0, 1.0, 1.0, 0.99],
        ];
        // Plans 1, 2 and 3 each gain 1.0 (plan 3: 0.5 + 0.5): the lowest index wins; then
        // plan 2 gains 1.0 and plan 3 0.5; then plan 3 gains nothing.
        assert_eq!(cover(&costs, &[0], 3), vec![1, 2]);
        assert_eq!(cover(&costs, &[0], 1), vec![1]);
        assert_eq!(cover(&costs, &[0, 1, 2], 3), Vec::<usize>::new());
        // With nothing kept, every plan counts 1 − κ (at least COVER_GAIN) per direction:
        // plans 0–2 tie at 1.04, ahead of plan 3 (1.02); ties go to the lower index.
        assert_eq!(cover(&costs, &[], 1), vec![0]);
    }
}
