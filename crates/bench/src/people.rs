//! `prefsched-bench people`: simulated people run real sessions and say what they want.
//!
//! Each person has 2–3 hidden preferences (weights 1–3), drawn with a seeded generator from
//! the instance's features alone (`hidden`): for every value of every feature "early", "late"
//! and "grouped", and for every ordered pair of values of a categorical (string or integer)
//! feature "before"; a value counts when its tasks are at least two and at most half of all
//! (a boolean's majority value, "the non-inspection tasks", is nearly every task, and a
//! preference about nearly every task is one about the schedule as a whole); no two of one
//! person's preferences name the same feature value.
//!
//! **Hidden cost** of a plan: Σ w_i·(λ_i − best_i)/span_i, each preference scaled as the
//! scale-free weighting scales it ([`prefsched_prefs::Scale`]): 0 = its best alone within the
//! bound (a probe solve), 1 = its value on the preference-free baseline plan. The **optimum**
//! is the least hidden cost found: a CP-SAT solve of the weighted hidden objective within the
//! bound (`solve_preferred`, scale-free, time-boxed by a deterministic limit), or any plan a
//! round of either arm found that beats it (reported).
//!
//! **A person's session:** each round the person looks at the shown plans, picks the one of
//! least hidden cost ([`Session::pick`]), and says the costliest hidden preference not said yet
//! (largest w_i·cost_i on the picked plan) as a sentence from templates, through the offline
//! translator; the sentence is confirmed with its weight only when its translation means the
//! hidden preference, else it is a translation miss (rejected) and the next template is tried.
//! Rounds: 0 (nothing said), then one after each sentence. **Regret** of a round = hidden cost
//! of the best shown plan − the optimum. People run in parallel (`--jobs`); each session is
//! deterministic (one worker, deterministic limits), so the regrets do not depend on it.

mod hidden;
mod report;

use std::time::Instant;

use anyhow::{bail, Context, Result};
use prefsched_cp::{Backend, SolveParams};
use prefsched_model::Problem;
use prefsched_plan::{
    parallel_map, solve_baseline, solve_preferred, Baseline, Limit, PreferredOptions, SplitMix64,
};
use prefsched_prefs::{OfflineTranslator, Preference, Preferences, Uncompiled};
use prefsched_session::{Session, SessionError, Settings, Store};

use hidden::sentences;
use hidden::{candidates, draw_person, instance_seed};
use report::report;

/// How a `people` run goes.
#[derive(Clone, Debug)]
pub(crate) struct PeopleConfig {
    /// People per instance.
    pub people: usize,
    /// Seed of the people's hidden preferences.
    pub seed: u64,
    /// Rounds of Algorithm 1 per session round.
    pub k: usize,
    /// Deterministic time of each diverse round.
    pub round_dtime: f64,
    /// Deterministic time of the seed solves (the session's, and the hidden baseline's).
    pub seed_dtime: f64,
    /// Plans shown per round.
    pub shown: usize,
    /// Deterministic time of the solve of each person's hidden optimum.
    pub optimum_dtime: f64,
    /// People run at once.
    pub jobs: usize,
    /// Latent directions per round in our arm (`None`: the session default).
    pub aim: Option<usize>,
    /// Deterministic time of each aimed solve in our arm (`None`: the session default).
    pub aim_dtime: Option<f64>,
    /// Only these people of each instance (empty: all `people`).
    pub persons: Vec<usize>,
}

impl PeopleConfig {
    /// The indices of the people run per instance, in order.
    pub(crate) fn chosen(&self) -> Vec<usize> {
        (0..self.people)
            .filter(|k| self.persons.is_empty() || self.persons.contains(k))
            .collect()
    }
}

/// Relative tolerance of cost comparisons.
const EPS: f64 = 1e-9;

/// The makespan bound factor α of every session (the default).
pub(crate) const ALPHA: f64 = 1.2;

/// The two arms compared: ours (the defaults) and the paper's method.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Arm {
    /// Scale-free weights, far-hint rounds, `cluster` selection, the pick carried.
    Ours,
    /// Raw weights, unhinted rounds, Ward medoids, nothing carried.
    Paper,
}

impl Arm {
    const ALL: [Arm; 2] = [Arm::Ours, Arm::Paper];

    fn name(self) -> &'static str {
        match self {
            Arm::Ours => "ours",
            Arm::Paper => "paper",
        }
    }

    fn settings(self, c: &PeopleConfig) -> Settings {
        let ours = Settings {
            k: c.k,
            round_limit: Limit::Deterministic(c.round_dtime),
            seed_limit: Limit::Deterministic(c.seed_dtime),
            shown: c.shown,
            ..Settings::default()
        };
        let ours = Settings {
            aim: c.aim.unwrap_or(ours.aim),
            aim_limit: c.aim_dtime.map_or(ours.aim_limit, Limit::Deterministic),
            ..ours
        };
        match self {
            Arm::Ours => ours,
            Arm::Paper => crate::paper_arm(ours),
        }
    }
}

/// One person's hidden preferences, scaled, and the solve of their optimum.
pub(crate) struct Person {
    /// The hidden preferences.
    pub prefs: Vec<Preference>,
    /// Them compiled with the bound, with their scales.
    pub terms: Preferences,
    /// Hidden cost of the optimum solve's plan.
    pub solve_cost: f64,
    /// Whether that solve proved its plan optimal (for the integer objective).
    pub solve_proven: bool,
}

impl Person {
    /// Hidden cost of a plan.
    pub(crate) fn cost(&self, starts: &[i64]) -> f64 {
        self.terms.scale_free_cost(starts)
    }

    /// w_i·cost_i of each hidden preference on a plan.
    fn weighted_costs(&self, starts: &[i64]) -> Vec<f64> {
        self.terms
            .values(starts)
            .into_iter()
            .zip(&self.terms.scales)
            .zip(&self.prefs)
            .map(|((v, s), p)| s.map_or(0.0, |s| p.weight as f64 * s.cost(v)))
            .collect()
    }

    /// A short label of hidden preference `i`: its first sentence and weight.
    fn label(&self, i: usize) -> String {
        let p = &self.prefs[i];
        let s = sentences(&p.template)
            .into_iter()
            .next()
            .unwrap_or_default();
        format!("{s} (w {})", p.weight)
    }
}

/// Scale the hidden preferences against `baseline` and solve their optimum.
fn person(
    problem: &Problem,
    backend: &dyn Backend,
    baseline: &Baseline,
    prefs: Vec<Preference>,
    params: &SolveParams,
) -> Result<Person> {
    let out = solve_preferred(
        problem,
        backend,
        &Uncompiled::new(&prefs),
        baseline,
        &PreferredOptions {
            params: params.clone(),
            a: 1,
            hint: None,
            ..PreferredOptions::default()
        },
    )?;
    let starts = out
        .starts
        .context("the hidden optimum's solve found no plan")?;
    let mut p = Person {
        prefs,
        terms: out.terms,
        solve_cost: 0.0,
        solve_proven: out.status == prefsched_cp::Status::Optimal,
    };
    p.solve_cost = p.cost(&starts);
    Ok(p)
}

/// What one person did in one arm.
#[derive(Clone, Debug, Default)]
pub(crate) struct ArmRun {
    /// Hidden cost of the best shown plan of each round (round j: after j sentences).
    pub best_shown: Vec<f64>,
    /// The hidden preferences said, in order.
    pub said: Vec<usize>,
    /// Hidden preferences no template could say.
    pub unsayable: Vec<usize>,
    /// Sentences whose translation did not mean the hidden preference (or was not understood).
    pub misses: usize,
    /// Least hidden cost over every plan of every round.
    pub min_seen: f64,
    /// Seconds of the rounds.
    pub seconds: f64,
    /// Each round's makespan bound.
    pub bounds: Vec<i64>,
    /// Whether each round showed the plan carried from the round before.
    pub kept: Vec<bool>,
}

/// Say hidden preference `i` of `who`: templates in order until one translates to it.
/// Returns whether it was said, and the misses.
fn say(session: &mut Session, who: &Person, i: usize) -> Result<(bool, usize)> {
    let hidden = &who.prefs[i];
    let mut misses = 0;
    for sentence in sentences(&hidden.template) {
        match session.say(&sentence, &OfflineTranslator, "offline") {
            Ok(pending) => {
                let same = pending.items.len() == 1
                    && pending.items[0].preference.template == hidden.template
                    && !pending.items[0].preference.enforced();
                if same {
                    session.confirm(pending.utterance, Some(hidden.weight), Some(false))?;
                    return Ok((true, misses));
                }
                session.reject(pending.utterance)?;
                misses += 1;
            }
            Err(SessionError::NotUnderstood(_) | SessionError::Preference(_)) => misses += 1,
            Err(e) => return Err(e.into()),
        }
    }
    Ok((false, misses))
}

/// One person's session in one arm (module docs).
fn play(
    problem: &Problem,
    backend: &dyn Backend,
    settings: &Settings,
    who: &Person,
    label: &str,
) -> Result<ArmRun> {
    let store = Store::in_memory()?;
    let mut session = store.create(problem, settings.clone(), label)?;
    let mut run = ArmRun {
        min_seen: f64::INFINITY,
        ..ArmRun::default()
    };
    let mut unsaid: Vec<usize> = (0..who.prefs.len()).collect();
    loop {
        let t = Instant::now();
        let round = session.run_round(backend, None, &mut |_| {})?;
        run.seconds += t.elapsed().as_secs_f64();
        let index = round.index;
        run.bounds.push(round.bound);
        let pool_best = round
            .plans
            .iter()
            .map(|p| who.cost(p))
            .fold(f64::INFINITY, f64::min);
        run.min_seen = run.min_seen.min(pool_best);
        let (plan, cost) = round
            .shown
            .iter()
            .map(|s| (s.plan, who.cost(&round.plans[s.plan])))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .context("a round showed no plan")?;
        let picked = round.plans[plan].clone();
        eprintln!(
            "  {label} round {index}: {} plans, best shown cost {cost:.4}, best of all {pool_best:.4} ({:.1} s)",
            round.plans.len(),
            round.solve_seconds + round.select_seconds,
        );
        run.kept.push(round.kept().is_some());
        run.best_shown.push(cost);
        session.pick(index, plan)?;
        if unsaid.is_empty() {
            break;
        }
        let w = who.weighted_costs(&picked);
        unsaid.sort_by(|&a, &b| w[b].total_cmp(&w[a]).then(a.cmp(&b)));
        let mut said = false;
        while !unsaid.is_empty() && !said {
            let i = unsaid.remove(0);
            let (ok, misses) = say(&mut session, who, i)?;
            run.misses += misses;
            if ok {
                run.said.push(i);
                said = true;
            } else {
                run.unsayable.push(i);
            }
        }
        if !said {
            break;
        }
    }
    Ok(run)
}

/// One person of one instance, both arms.
struct Outcome {
    /// The person's index in the instance's draw.
    index: usize,
    person: Person,
    runs: Vec<ArmRun>,
    /// The least hidden cost found (the solve's, or a round plan's that beat it).
    optimum: f64,
}

impl Outcome {
    fn regrets(&self, arm: usize) -> Vec<f64> {
        self.runs[arm]
            .best_shown
            .iter()
            .map(|c| c - self.optimum)
            .collect()
    }

    /// Rounds right after a sentence whose regret is above the round before's.
    fn rises(&self, arm: usize) -> Vec<usize> {
        let r = &self.runs[arm].best_shown;
        (1..r.len())
            .filter(|&j| r[j] > r[j - 1] + EPS * r[j - 1].abs().max(1.0))
            .collect()
    }
}

/// One instance's setting: its bound and preference-free plan, and its people.
struct Setup<'a> {
    name: &'a str,
    problem: &'a Problem,
    baseline: Baseline,
    people: Vec<Vec<Preference>>,
}

/// The baseline solve's parameters: the sessions' seed solve (one worker, solver seed 0, the
/// seed limit), so the hidden scales use the plan a session's rounds get as their baseline.
fn seed_params(c: &PeopleConfig) -> SolveParams {
    SolveParams {
        workers: 1,
        seed: 0,
        pool_size: 1000,
        deterministic_limit: Some(c.seed_dtime),
        ..SolveParams::default()
    }
}

/// Person `k` of `setup`: the optimum solve, then both arms.
fn run_person(
    setup: &Setup<'_>,
    k: usize,
    backend: &dyn Backend,
    c: &PeopleConfig,
) -> Result<Outcome> {
    let name = setup.name;
    let params = SolveParams {
        deterministic_limit: Some(c.optimum_dtime),
        pool_size: 0,
        ..seed_params(c)
    };
    let who = person(
        setup.problem,
        backend,
        &setup.baseline,
        setup.people[k].clone(),
        &params,
    )?;
    eprintln!(
        "{name} person {k}: {}; optimum solve {:.4}{}",
        (0..who.prefs.len())
            .map(|i| who.label(i))
            .collect::<Vec<_>>()
            .join("; "),
        who.solve_cost,
        if who.solve_proven { " (proven)" } else { "" }
    );
    let runs = Arm::ALL
        .iter()
        .map(|arm| {
            let label = format!("{name} person {k} {}", arm.name());
            play(setup.problem, backend, &arm.settings(c), &who, &label)
        })
        .collect::<Result<Vec<_>>>()?;
    let bound = setup.baseline.bound.bound;
    for (arm, r) in Arm::ALL.iter().zip(&runs) {
        if let Some(b) = r.bounds.iter().find(|&&b| b != bound) {
            eprintln!(
                "warning: {name} person {k} {}: a round's bound {b} differs from the hidden scales' {bound}",
                arm.name(),
            );
        }
    }
    let optimum = runs
        .iter()
        .map(|r| r.min_seen)
        .fold(who.solve_cost, f64::min);
    Ok(Outcome {
        index: k,
        person: who,
        runs,
        optimum,
    })
}

/// The people of one instance.
struct InstanceResult {
    name: String,
    tasks: usize,
    candidates: usize,
    baseline: Baseline,
    outcomes: Vec<Outcome>,
}

/// The `count` people of instance `name`, from its own seeded stream (so person k is the same
/// whatever `count`): what `people` and `search` both solve for.
pub(crate) fn draw_people(
    problem: &Problem,
    name: &str,
    seed: u64,
    count: usize,
) -> Result<Vec<Vec<Preference>>> {
    let cands = candidates(problem);
    if cands.is_empty() {
        bail!("{name}: no feature value selects two or more tasks, at most half of them");
    }
    let mut rng = SplitMix64(instance_seed(seed, name));
    Ok((0..count).map(|_| draw_person(&cands, &mut rng)).collect())
}

/// Draw the people of every instance (each from its own seeded stream, so person k is the
/// same whatever `--people`), then run them all.
fn run_instances(
    instances: &[(String, Problem)],
    backend: &dyn Backend,
    c: &PeopleConfig,
) -> Result<Vec<InstanceResult>> {
    let mut setups = Vec::new();
    for (name, problem) in instances {
        let baseline = solve_baseline(problem, backend, ALPHA, &seed_params(c))?;
        let people = draw_people(problem, name, c.seed, c.people)?;
        setups.push(Setup {
            name,
            problem,
            baseline,
            people,
        });
    }
    let chosen = c.chosen();
    let jobs: Vec<(usize, usize)> = (0..setups.len())
        .flat_map(|i| chosen.iter().map(move |&k| (i, k)))
        .collect();
    let mut outcomes = parallel_map(&jobs, c.jobs, |_, &(i, k)| {
        run_person(&setups[i], k, backend, c)
    })
    .into_iter()
    .collect::<Result<Vec<_>>>()?
    .into_iter();
    Ok(setups
        .into_iter()
        .map(|s| InstanceResult {
            name: s.name.to_string(),
            tasks: s.problem.tasks.len(),
            candidates: candidates(s.problem).len(),
            baseline: s.baseline,
            outcomes: outcomes.by_ref().take(chosen.len()).collect(),
        })
        .collect())
}

/// Run the people of every instance and write the report (Markdown).
pub(crate) fn people(
    instances: &[(String, Problem)],
    backend: &dyn Backend,
    c: &PeopleConfig,
) -> Result<String> {
    let started = Instant::now();
    let all = run_instances(instances, backend, c)?;
    report(&all, c, started.elapsed().as_secs_f64())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The harness runs on the tiny instance; regret is never below the optimum found and
    /// ours never shows a regret rise after speaking.
    #[test]
    fn harness_runs_on_tiny() {
        let backend = prefsched_testkit::cpsat();
        let c = PeopleConfig {
            people: 2,
            seed: 3,
            k: 2,
            round_dtime: 0.2,
            seed_dtime: 1.0,
            shown: 4,
            optimum_dtime: 2.0,
            jobs: 2,
            aim: None,
            aim_dtime: None,
            persons: Vec::new(),
        };
        let instances = [("tiny".to_string(), prefsched_testkit::tiny())];
        let all = run_instances(&instances, &backend, &c).unwrap();
        assert_eq!(all.len(), 1);
        assert_eq!(all[0].outcomes.len(), 2);
        for o in &all[0].outcomes {
            assert!((2..=3).contains(&o.person.prefs.len()));
            assert!(o.optimum <= o.person.solve_cost);
            for arm in 0..Arm::ALL.len() {
                let r = o.regrets(arm);
                assert_eq!(r.len(), o.runs[arm].said.len() + 1);
                assert!(r.iter().all(|&x| x >= -1e-9), "{r:?}");
            }
            assert!(o.rises(0).is_empty(), "ours: {:?}", o.regrets(0));
        }
        let md = report(&all, &c, 0.0).unwrap();
        assert!(md.contains("| tiny | ours |"), "{md}");
        assert!(md.contains("| tiny | paper |"), "{md}");
    }
}
