//! `prefsched-bench latent`: how much of each simple preference's achievable improvement a
//! round's plans hold before the person says it ("capture").
//!
//! For an instance: its simple preferences from its features ([`prefsched_prefs::latent`]:
//! early, late and grouped per value of at most half the tasks, one value before another),
//! plus early/late/grouped for the values held by more than half of the tasks (which the
//! rounds do not aim at: a check that what is not aimed at is not lost). Each one's best
//! alone within the bound is a solve of its own (`--best-dtime`, hinted with the baseline and
//! with every plan of every arm, so that a plan a round found never beats "the best"). The
//! capture of a set of plans for preference d is `(b_d − min λ_d)/(b_d − best_d)` clipped to
//! [0, 1], b_d its value on the preference-free baseline plan (0: no better than the
//! optimal-makespan plan; 1: as good as a solve for d alone); a preference with
//! `b_d = best_d` (the baseline is already its best) is left out.
//!
//! Arms, run in the same process on the same instances: **ours** (the session defaults at
//! the given round budget) and **paper** (`start paper`, `method paper`, raw weights, nothing
//! carried, no aimed solves). Both see the same round 0 (nothing said); on the case study
//! also rounds 1 and 2 of the demo's story (P1 + P2, then P3 stated), where capture is over
//! the preferences not stated.

use std::fmt::Write as _;
use std::time::Instant;

use anyhow::Result;
use prefsched_cp::{Backend, SolveParams};
use prefsched_model::Problem;
use prefsched_plan::{makespan, solve_baseline, solve_preferred, Limit, PreferredOptions};
use prefsched_prefs::latent::{directions, watched, Direction};
use prefsched_prefs::{probe_key, OfflineTranslator, Preference, Preferences, Template};
use prefsched_session::{Round, Settings, Store, CASE_STUDY_SENTENCES};

/// How a `latent` run goes.
#[derive(Clone, Debug)]
pub(crate) struct LatentConfig {
    /// Session seeds (one run of each arm per seed).
    pub seeds: Vec<u64>,
    /// Rounds of Algorithm 1.
    pub k: usize,
    /// Limit of each diverse round.
    pub round_limit: Limit,
    /// Deterministic time of the seed solve.
    pub seed_dtime: f64,
    /// Deterministic time of each preference's best-alone solve.
    pub best_dtime: f64,
    /// Plans shown.
    pub shown: usize,
    /// Deterministic time of each aimed solve in our arm (`None`: the session default).
    pub aim_dtime: Option<f64>,
}

/// The two arms.
const ARMS: [&str; 2] = ["ours", "paper"];

fn arm_settings(arm: &str, c: &LatentConfig, seed: u64) -> Settings {
    let ours = Settings {
        k: c.k,
        round_limit: c.round_limit,
        seed_limit: Limit::Deterministic(c.seed_dtime),
        shown: c.shown,
        seed,
        ..Settings::default()
    };
    let ours = Settings {
        aim_limit: c.aim_dtime.map_or(ours.aim_limit, Limit::Deterministic),
        ..ours
    };
    if arm == "paper" {
        crate::paper_arm(ours)
    } else {
        ours
    }
}

/// The benchmark's preferences of `problem`: the latent directions, then early/late/grouped
/// for each majority value (marked not aimed).
fn bench_preferences(problem: &Problem) -> Vec<(Direction, bool)> {
    let mut out: Vec<(Direction, bool)> =
        directions(problem).into_iter().map(|d| (d, true)).collect();
    out.extend(watched(problem).into_iter().map(|d| (d, false)));
    out
}

/// One preference of the benchmark, measured.
struct Measured {
    pref: Preference,
    aimed: bool,
    compiled: Preferences,
    baseline: i64,
    best: i64,
}

impl Measured {
    fn capture(&self, plans: &[&Vec<i64>]) -> Option<f64> {
        let range = self.baseline - self.best;
        if range <= 0 {
            return None;
        }
        let v = plans.iter().map(|s| self.compiled.values(s)[0]).min()?;
        Some(((self.baseline - v) as f64 / range as f64).clamp(0.0, 1.0))
    }
}

/// One arm's rounds with one seed: (arm index, seed, each round with its wall seconds).
type ArmRun = (usize, u64, Vec<(Round, f64)>);

/// The rounds one arm ran with one seed: round 0, and on the case study rounds 1 and 2.
fn play(
    problem: &Problem,
    backend: &dyn Backend,
    settings: Settings,
    story: bool,
) -> Result<Vec<(Round, f64)>> {
    let store = Store::in_memory()?;
    let mut session = store.create(problem, settings, "latent bench")?;
    let mut out = Vec::new();
    let steps: &[&[&str]] = if story {
        &[&[], &CASE_STUDY_SENTENCES[..2], &CASE_STUDY_SENTENCES[2..]]
    } else {
        &[&[]]
    };
    for sentences in steps {
        for s in *sentences {
            let p = session.say(s, &OfflineTranslator, "offline")?;
            session.confirm(p.utterance, None, None)?;
        }
        let t = Instant::now();
        let round = session.run_round(backend, None, &mut |_| {})?.clone();
        out.push((round, t.elapsed().as_secs_f64()));
    }
    Ok(out)
}

/// Run the benchmark over `instances` and write the report.
pub(crate) fn latent(
    instances: &[(String, Problem)],
    backend: &dyn Backend,
    c: &LatentConfig,
) -> Result<String> {
    let started = Instant::now();
    let mut unsolved: Vec<String> = Vec::new();
    let mut summary = String::new();
    let mut detail = String::new();
    let _ = writeln!(
        summary,
        "| instance | round | arm | pool capture | shown capture | aimed: pool / shown | not aimed: pool / shown | lowest kind (shown) | plans | s per round |\n|---|---|---|---|---|---|---|---|---|---|"
    );
    for (name, problem) in instances {
        eprintln!("latent: {name}");
        let story = name == "case-study";
        let seed_params = SolveParams {
            workers: 1,
            deterministic_limit: Some(c.seed_dtime),
            ..SolveParams::default()
        };
        let baseline = solve_baseline(problem, backend, 1.2, &seed_params)?;
        // Every arm's rounds first: their plans also hint the best-alone solves.
        let mut runs: Vec<ArmRun> = Vec::new();
        for (a, arm) in ARMS.iter().enumerate() {
            for &seed in &c.seeds {
                eprintln!("  {arm} seed {seed}");
                let rounds = play(problem, backend, arm_settings(arm, c, seed), story)?;
                runs.push((a, seed, rounds));
            }
        }
        // Plans within the bench's bound only: a best or a hint past it would not count.
        let bound = baseline.bound.bound;
        let every: Vec<&Vec<i64>> = runs
            .iter()
            .flat_map(|(_, _, r)| r.iter().flat_map(|(r, _)| &r.plans))
            .filter(|s| makespan(problem, s) <= bound)
            .collect();
        let mut measured = Vec::new();
        for (d, aimed) in bench_preferences(problem) {
            let pref = d.preference(1);
            let compiled =
                Preferences::compile(problem, std::slice::from_ref(&pref), baseline.bound.bound)?;
            let b = compiled.values(&baseline.starts)[0];
            let hint = every
                .iter()
                .min_by_key(|s| compiled.values(s)[0])
                .map(|s| (*s).clone());
            let out = solve_preferred(
                problem,
                backend,
                &prefsched_prefs::Uncompiled::raw(std::slice::from_ref(&pref)),
                &baseline,
                &PreferredOptions {
                    params: SolveParams {
                        workers: 1,
                        deterministic_limit: Some(c.best_dtime),
                        ..SolveParams::default()
                    },
                    a: 1,
                    hint,
                    ..PreferredOptions::default()
                },
            )?;
            // A solve cut short before any plan (large instances, short limits): the best
            // over the plans found stands in, an upper bound, said in the report.
            let solved = out.starts.map(|s| compiled.values(&s)[0]);
            if solved.is_none() {
                unsolved.push(format!(
                    "{name}: {}",
                    prefsched_prefs::echo(problem, &pref)?
                ));
            }
            let best = every
                .iter()
                .map(|s| compiled.values(s)[0])
                .chain(solved)
                .chain([b])
                .min()
                .unwrap_or(b);
            measured.push(Measured {
                pref,
                aimed,
                compiled,
                baseline: b,
                best,
            });
        }
        let rounds = runs.first().map_or(0, |r| r.2.len());
        for r in 0..rounds {
            for (a, arm) in ARMS.iter().enumerate() {
                let mine: Vec<&(Round, f64)> =
                    runs.iter().filter(|x| x.0 == a).map(|x| &x.2[r]).collect();
                let mut pool = Vec::new();
                let mut shown = Vec::new();
                let mut aimed = (Vec::new(), Vec::new());
                let mut other = (Vec::new(), Vec::new());
                let mut kinds: std::collections::BTreeMap<&str, Vec<f64>> = Default::default();
                let mut per_pref: Vec<(String, Vec<f64>, Vec<f64>)> = Vec::new();
                for m in &measured {
                    let said =
                        mine[0].0.preferences.iter().any(|p| {
                            probe_key(problem, &p.preference) == probe_key(problem, &m.pref)
                        });
                    if said {
                        continue;
                    }
                    let mut pc = Vec::new();
                    let mut sc = Vec::new();
                    for (round, _) in &mine {
                        let all: Vec<&Vec<i64>> = round.plans.iter().collect();
                        let sh: Vec<&Vec<i64>> =
                            round.shown.iter().map(|s| &round.plans[s.plan]).collect();
                        if let (Some(p), Some(s)) = (m.capture(&all), m.capture(&sh)) {
                            pc.push(p);
                            sc.push(s);
                        }
                    }
                    if pc.is_empty() {
                        continue;
                    }
                    let (p, s) = (mean(&pc), mean(&sc));
                    pool.push(p);
                    shown.push(s);
                    let bucket = if m.aimed { &mut aimed } else { &mut other };
                    bucket.0.push(p);
                    bucket.1.push(s);
                    kinds.entry(kind(&m.pref.template)).or_default().push(s);
                    per_pref.push((prefsched_prefs::echo(problem, &m.pref)?, pc, sc));
                }
                let lowest = kinds
                    .iter()
                    .map(|(k, v)| (k, mean(v)))
                    .min_by(|x, y| x.1.total_cmp(&y.1))
                    .map_or("–".into(), |(k, v)| format!("{k} {v:.2}"));
                let plans = mean(
                    &mine
                        .iter()
                        .map(|x| x.0.plans.len() as f64)
                        .collect::<Vec<_>>(),
                );
                let secs = mean(&mine.iter().map(|x| x.1).collect::<Vec<_>>());
                let _ = writeln!(
                    summary,
                    "| {name} | {r} | {arm} | {:.3} | {:.3} | {:.3} / {:.3} | {} | {lowest} | {plans:.0} | {secs:.1} |",
                    mean(&pool),
                    mean(&shown),
                    mean(&aimed.0),
                    mean(&aimed.1),
                    if other.0.is_empty() {
                        "–".to_string()
                    } else {
                        format!("{:.3} / {:.3}", mean(&other.0), mean(&other.1))
                    },
                );
                if r == 0 {
                    let _ = writeln!(detail, "\n### {name}, round 0, {arm}\n\n| preference | pool capture | shown capture |\n|---|---|---|");
                    for (e, pc, sc) in &per_pref {
                        let _ = writeln!(detail, "| {e} | {:.2} | {:.2} |", mean(pc), mean(sc));
                    }
                }
            }
        }
    }
    let unsolved = if unsolved.is_empty() {
        String::new()
    } else {
        format!(
            "\nBest-alone solves that found no plan in their limit ({}; their best is the best over every arm's plans within the bound, an upper bound that can only raise every arm's capture of them): {}.\n",
            unsolved.len(),
            unsolved.join("; ")
        )
    };
    Ok(format!(
        "{summary}{unsolved}\nCapture: mean over the preferences not stated (and over seeds {:?}); aimed = the latent directions the rounds aim at, not aimed = early/late/grouped of majority values; lowest kind = the kind (early, late, grouped, before) with the lowest mean shown capture. k = {}, {:?} per diverse round, seed solve {} deterministic s, best-alone solves {} deterministic s, {} shown; {:.0} s in all.\n{detail}",
        c.seeds,
        c.k,
        c.round_limit,
        c.seed_dtime,
        c.best_dtime,
        c.shown,
        started.elapsed().as_secs_f64()
    ))
}

fn kind(t: &Template) -> &'static str {
    match t {
        Template::Early(_) => "early",
        Template::Late(_) => "late",
        Template::Group(_) => "grouped",
        Template::Precede { .. } => "before",
        _ => "other",
    }
}

fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.iter().sum::<f64>() / v.len() as f64
}
