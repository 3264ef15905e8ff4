//! One elicitation round: Algorithm 1 with the preferences in force, then the selection of the
//! plans to show. No storage here: [`compute_round`] is what a round *is*.

use std::collections::HashMap;
use std::time::Instant;

use prefsched_cp::{Backend, StopToken};
use prefsched_model::{Problem, Schedule};
use prefsched_plan::{diverse, makespan, penalty_scale, ObjectiveTerms, PlanError, Progress};
use prefsched_prefs::{probe_key, Preference, Preferences, Probed, Scale, Uncompiled};
use prefsched_select::{coverage, end_sum, feature_order, members, select, Cost, Stat};
use serde_json::{json, Value};

use crate::aim::{self, AimContext, Aimed};
use crate::{SessionError, Settings};

mod stored;

/// What a round reports while it runs (for a progress bar or server-sent events).
#[derive(Clone, Debug, PartialEq)]
pub enum RoundEvent {
    /// The round starts: `steps` = the seed solve, the k diverse rounds, one per aimed
    /// direction (none without aimed solves) and the selection.
    Started {
        /// Steps in all.
        steps: usize,
    },
    /// A solve starts (0: the seed solve; then 1..=of).
    SolveStarted {
        /// Solve number.
        solve: usize,
        /// Diverse rounds in all.
        of: usize,
    },
    /// A solve finished.
    SolveDone {
        /// Solve number.
        solve: usize,
        /// Diverse rounds in all.
        of: usize,
        /// Solver status.
        status: &'static str,
        /// Plans found so far (|Π_all|).
        plans: usize,
        /// Seconds of the solve.
        seconds: f64,
    },
    /// The aimed solves start: one per latent direction (`crate::aim`).
    Aiming {
        /// Directions aimed at.
        directions: usize,
    },
    /// An aimed solve finished (they run in parallel, so `done` counts, it does not name one).
    Aimed {
        /// Aimed solves finished so far.
        done: usize,
        /// Directions aimed at.
        of: usize,
    },
    /// The plans to show are being chosen among `plans`.
    Selecting {
        /// |Π_all|.
        plans: usize,
    },
    /// The round is complete.
    Finished {
        /// Seconds of the whole round.
        seconds: f64,
    },
}

impl RoundEvent {
    /// The event as a JSON object for scripts: `event` is the variant's name (`"SolveDone"`),
    /// the fields beside it under their own names.
    pub fn to_json(&self) -> Value {
        match *self {
            RoundEvent::Started { steps } => json!({"event": "Started", "steps": steps}),
            RoundEvent::SolveStarted { solve, of } => {
                json!({"event": "SolveStarted", "solve": solve, "of": of})
            }
            RoundEvent::SolveDone {
                solve,
                of,
                status,
                plans,
                seconds,
            } => json!({"event": "SolveDone", "solve": solve, "of": of, "status": status,
                        "plans": plans, "seconds": seconds}),
            RoundEvent::Aiming { directions } => {
                json!({"event": "Aiming", "directions": directions})
            }
            RoundEvent::Aimed { done, of } => json!({"event": "Aimed", "done": done, "of": of}),
            RoundEvent::Selecting { plans } => json!({"event": "Selecting", "plans": plans}),
            RoundEvent::Finished { seconds } => json!({"event": "Finished", "seconds": seconds}),
        }
    }
}

/// A preference in force in a round.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InForce {
    /// Index of its [`crate::PreferenceEntry`] in the session (`usize::MAX` when it came from
    /// elsewhere, e.g. the bench).
    pub entry: usize,
    /// The preference, with the weight and hardness it had in this round.
    pub preference: Preference,
    /// Its echo.
    pub echo: String,
}

/// A plan shown to the person.
#[derive(Clone, Debug, PartialEq)]
pub struct Shown {
    /// Index into [`Round::plans`].
    pub plan: usize,
    /// Plans it stands for (its cluster; 1 for top-k and random).
    pub cluster_size: usize,
    /// What sets it apart from the other shown plans, in words and numbers a person checks
    /// on the chart ([`prefsched_select::describe_plans`]).
    pub description: String,
    /// The mean order of its cluster's feature values ([`prefsched_select::feature_order`]).
    pub feature_order: String,
    /// Its makespan.
    pub makespan: i64,
    /// Its cost: makespan + W·Σ w·λ of the preferences in force.
    pub cost: i64,
    /// Each preference in force's penalty λ on it, in order.
    pub penalties: Vec<i64>,
    /// Each preference in force's satisfaction on it (1.0 = 100 %: its best within the
    /// bound; 0: as without preferences; `None`: hard, or raw weighting).
    pub satisfaction: Vec<Option<f64>>,
    /// Whether it is the plan carried from the previous round (the person's pick, or that
    /// round's representative).
    pub kept: bool,
}

impl Shown {
    /// What a replay compares: the plan, its cost and penalties (satisfactions are derived
    /// from them, and floats do not survive JSON bit for bit).
    pub fn key(&self) -> (usize, i64, &[i64], bool) {
        (self.plan, self.cost, &self.penalties, self.kept)
    }
}

/// One solve of Algorithm 1 (0: the seed solve).
#[derive(Clone, Debug, PartialEq)]
pub struct SolveSummary {
    /// Solve number.
    pub solve: usize,
    /// Solver status.
    pub status: String,
    /// The objective of its best plan.
    pub objective: Option<i64>,
    /// Plans it added to Π_all.
    pub plans_new: usize,
    /// Wall seconds.
    pub seconds: f64,
    /// Whether a stop request cut it short.
    pub stopped: bool,
}

/// A completed round: what was solved, found and shown.
#[derive(Clone, Debug, PartialEq)]
pub struct Round {
    /// 0 for the first round.
    pub index: usize,
    /// The settings it ran with.
    pub settings: Settings,
    /// The preferences in force.
    pub preferences: Vec<InForce>,
    /// The backend that ran it.
    pub backend: String,
    /// Makespan of the seed plan (the optimum when the seed solve proved it).
    pub t_opt: i64,
    /// Status of the seed solve.
    pub t_opt_status: String,
    /// ⌊α·t_opt⌋: every plan's makespan is at most this; H of `late`.
    pub bound: i64,
    /// W: the penalty scale ([`prefsched_plan::penalty_scale`]).
    pub scale: i64,
    /// Each preference in force's achievable range within the bound (`None`: hard, or raw
    /// weighting): what its satisfaction and its weight in the objective are measured by.
    pub scales: Vec<Option<Scale>>,
    /// Π_all: start times of every distinct plan found, in the order found.
    pub plans: Vec<Vec<i64>>,
    /// For each plan, the solve that found it (0: the seed solve, 1..=k: a diverse round,
    /// k + 1: an aimed solve).
    pub found_in: Vec<usize>,
    /// Π_b: indices into `plans`.
    pub best: Vec<usize>,
    /// The plans shown, in order of choice.
    pub shown: Vec<Shown>,
    /// Coverage of each preference in force by the shown plans: the share of Π_all's range
    /// of its penalty that they span.
    pub coverage: Vec<f64>,
    /// One entry per solve.
    pub solves: Vec<SolveSummary>,
    /// What it took over from earlier rounds (stored, so that a replay does the same).
    pub carry: Carry,
    /// The latent directions its aimed solves targeted, each with its plan (`crate::aim`).
    pub aimed: Vec<Aimed>,
    /// Whether a stop request ended it early (it keeps what it found).
    pub stopped: bool,
    /// Seconds of the solves.
    pub solve_seconds: f64,
    /// Seconds of the selection.
    pub select_seconds: f64,
    /// Seconds of the aimed solves (part of `solve_seconds`).
    pub aim_seconds: f64,
    /// When it ran (Unix seconds).
    pub started_at: i64,
}

impl Round {
    /// A plan as a schedule (docs/formats.md), or `None` for an index out of range.
    pub fn schedule(&self, problem: &Problem, plan: usize) -> Option<Schedule> {
        let s = self.plans.get(plan)?;
        (s.len() == problem.tasks.len()).then(|| Schedule::from_starts(problem, s))
    }

    /// Index into [`Round::shown`] of the representative: the shown plan of lowest cost
    /// (ties: the earlier shown).
    pub fn representative(&self) -> Option<usize> {
        (0..self.shown.len()).min_by_key(|&i| (self.shown[i].cost, i))
    }

    /// Makespans of every plan.
    pub fn makespans(&self, problem: &Problem) -> Vec<i64> {
        self.plans.iter().map(|s| makespan(problem, s)).collect()
    }

    /// The preferences in force, compiled with this round's bound and weighed by its scales
    /// (so `evaluate` is the round's penalty).
    pub fn compiled(&self, problem: &Problem) -> Result<Preferences, SessionError> {
        let prefs: Vec<Preference> = self
            .preferences
            .iter()
            .map(|p| p.preference.clone())
            .collect();
        Ok(Preferences::compile(problem, &prefs, self.bound)?.with_scales(self.scales.clone()))
    }

    /// The probe results of this round (its preferences' and its aimed directions'), to
    /// reuse in a later one with the same bound.
    pub fn probed(&self, problem: &Problem) -> Vec<Probed> {
        let stated = self
            .preferences
            .iter()
            .zip(&self.scales)
            .filter_map(|(p, s)| {
                s.map(|s| Probed {
                    key: probe_key(problem, &p.preference),
                    bound: self.bound,
                    best: s.best,
                    source: s.source,
                })
            });
        let aimed = self
            .aimed
            .iter()
            .filter(|a| !a.key.is_empty())
            .map(|a| Probed {
                key: a.key.clone(),
                bound: self.bound,
                best: a.best,
                source: a.source,
            });
        stated.chain(aimed).collect()
    }

    /// The preferences' words for messages: each one's sentence, else its echo.
    pub fn names(&self) -> Vec<String> {
        let prefs: Vec<Preference> = self
            .preferences
            .iter()
            .map(|p| p.preference.clone())
            .collect();
        let echoes: Vec<String> = self.preferences.iter().map(|p| p.echo.clone()).collect();
        prefsched_prefs::whatif::names(&prefs, &echoes)
    }

    /// Soft preferences that pull against each other on the representative plan, in words
    /// ([`prefsched_prefs::whatif::tension`]).
    pub fn tension(&self, problem: &Problem) -> Option<String> {
        let rep = self.representative()?;
        let compiled = self.compiled(problem).ok()?;
        prefsched_prefs::whatif::tension(
            &compiled,
            &self.plans[self.shown[rep].plan],
            &self.names(),
        )
    }

    /// The shown plan carried from the previous round, if any.
    pub fn kept(&self) -> Option<usize> {
        self.shown.iter().position(|s| s.kept)
    }

    /// What the carried plan is, in words: "your pick of the last round" or "the last round's
    /// best balance".
    pub fn carried_words(&self) -> &'static str {
        if self.carry.picked {
            "your pick of the last round"
        } else {
            "the last round's best balance"
        }
    }

    /// Why the plan carried from the previous round is not shown, in words (each broken rule
    /// named by `label`, with what it is on that plan's chart), or `None` when it is shown,
    /// none was carried, or it keeps every rule (then only a full set of shown plans that must
    /// stay left it out). A plan is carried only while it keeps the bound and every hard
    /// preference: a rule said since can rule it out, and the person should hear so.
    pub fn carried_left_out(
        &self,
        problem: &Problem,
        label: &dyn Fn(usize) -> String,
    ) -> Option<String> {
        let pick = self.carry.pick.as_ref()?;
        if self.kept().is_some() || pick.len() != problem.tasks.len() {
            return None;
        }
        let lead = format!("{} is not shown", self.carried_words());
        let span = makespan(problem, pick);
        if span > self.bound {
            return Some(format!(
                "{lead}: it ends at {span}, after every plan of this round ends ({})",
                self.bound
            ));
        }
        let broken: Vec<String> = self
            .compiled(problem)
            .ok()?
            .broken(pick)
            .into_iter()
            .map(|k| {
                let p = &self.preferences[k].preference;
                match prefsched_prefs::report::on_the_chart(problem, p, pick) {
                    Some(w) => format!("{} ({w})", label(k)),
                    None => label(k),
                }
            })
            .collect();
        (!broken.is_empty()).then(|| format!("{lead}: it breaks {}", broken.join(" and ")))
    }

    /// The position among the shown plans of plan `plan` (index into [`Round::plans`]), if
    /// it is shown: its number for people is this plus one.
    pub fn shown_position(&self, plan: usize) -> Option<usize> {
        self.shown.iter().position(|s| s.plan == plan)
    }

    /// `values[k][plan]`: preference k of `prefs` (compiled with this round's bound) on every
    /// plan, e.g. for latent preferences the system never saw.
    pub fn values(
        &self,
        problem: &Problem,
        prefs: &[Preference],
    ) -> Result<Vec<Vec<i64>>, SessionError> {
        let c = Preferences::compile(problem, prefs, self.bound)?;
        let per_plan: Vec<Vec<i64>> = self.plans.iter().map(|s| c.values(s)).collect();
        Ok((0..prefs.len())
            .map(|k| per_plan.iter().map(|v| v[k]).collect())
            .collect())
    }

    /// Each in-force preference's penalty on a plan (`None`: no such plan).
    pub fn penalties(
        &self,
        problem: &Problem,
        plan: usize,
    ) -> Result<Option<Vec<i64>>, SessionError> {
        let Some(s) = self.plans.get(plan) else {
            return Ok(None);
        };
        Ok(Some(self.compiled(problem)?.values(s)))
    }
}

/// The cost of each plan, for ranking (top-k, the representative): A·makespan + W·Σ w·λ of
/// `compiled` (the objective of Algorithm 1 without its diversity term), W = [`penalty_scale`]
/// for `bound`; ties broken by the sum of end times.
pub fn plan_costs(
    problem: &Problem,
    plans: &[Vec<i64>],
    a: i64,
    compiled: &Preferences,
    bound: i64,
) -> Vec<Cost> {
    let scale = penalty_scale(problem, bound);
    plans
        .iter()
        .map(|s| Cost {
            cost: prefsched_plan::weighted_cost(
                scale,
                compiled.evaluate(problem, s),
                a,
                makespan(problem, s),
            ),
            tie: end_sum(problem, s),
        })
        .collect()
}

/// Facts per shown plan's description.
const DESCRIPTION_FACTS: usize = 2;

/// What a round takes over from the rounds before it.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Carry {
    /// The plan the person picked in the previous round, or its representative: a warm
    /// start, a candidate, and always shown when it still meets the bound and the hard
    /// preferences.
    pub pick: Option<Vec<i64>>,
    /// Whether `pick` is the person's pick (else the previous round's representative; rounds
    /// stored before this was kept read false).
    pub picked: bool,
    /// The previous round's other shown plans: candidates, so that the best shown plan under
    /// the new objective is never worse than the best of them.
    pub shown: Vec<Vec<i64>>,
    /// Probe results of earlier rounds (reused for the same preference and bound).
    pub probed: Vec<Probed>,
    /// The previous round's aimed plans: warm-start candidates of this round's aimed solves
    /// only (each direction's plan with one preference fewer said is a near start for it).
    pub aimed: Vec<Vec<i64>>,
}

/// Make sure `plan` is among the shown ones: it takes the place of the shown plan whose
/// cluster it belongs to (so the cluster keeps its members), or of the last shown plan, never
/// of one in `keep`. Returns its position.
fn ensure_shown(
    chosen: &mut [prefsched_select::Chosen],
    assignment: Option<&[usize]>,
    plan: usize,
    keep: &[usize],
) -> Option<usize> {
    if let Some(k) = chosen.iter().position(|c| c.plan == plan) {
        return Some(k);
    }
    let free = |k: usize| !keep.contains(&chosen[k].plan);
    let slot = assignment
        .and_then(|a| a.get(plan).copied())
        .filter(|&k| k < chosen.len() && free(k))
        .or_else(|| (0..chosen.len()).rev().find(|&k| free(k)))?;
    chosen[slot].plan = plan;
    Some(slot)
}

/// Shown plans that a person cannot tell apart waste a slot: *alike* are two plans with the
/// same makespan, the same penalty for every preference in force, the same block counts and
/// every group's finish and first start within ⌈bound/100⌉ of each other
/// ([`prefsched_select::profiles`]; "red started at 37" beside "at 38" is no choice). Each
/// repeat gives its place to the lowest-cost plan of its own cluster that is alike no shown
/// plan, when its cluster has one. Of two alike, the one in `keep` (the best, the carried pick,
/// an aimed capture) or else the earlier shown stays.
#[allow(
    clippy::too_many_arguments,
    reason = "the plans, what they are measured by, and the selection to mend"
)]
fn tell_apart(
    problem: &Problem,
    plans: &[Vec<i64>],
    penalties: &[Vec<i64>],
    costs: &[Cost],
    features: &[String],
    bound: i64,
    selection: &mut prefsched_select::Selection,
    keep: &[usize],
) -> Result<(), SessionError> {
    let Some(assignment) = selection.assignment.as_deref() else {
        return Ok(());
    };
    let profile = prefsched_select::profiles(problem, plans, features)?;
    let near = (bound + 99) / 100;
    let alike = |p: usize, q: usize| {
        penalties[p] == penalties[q]
            && profile[p]
                .iter()
                .zip(&profile[q])
                .all(|(&(stat, a), &(_, b))| match stat {
                    Stat::Finish | Stat::FirstStart => (a - b).abs() <= near,
                    _ => a == b,
                })
    };
    let chosen = &mut selection.chosen;
    for k in 0..chosen.len() {
        let plan = chosen[k].plan;
        let repeat = !keep.contains(&plan)
            && (0..chosen.len()).any(|j| {
                j != k && alike(chosen[j].plan, plan) && (j < k || keep.contains(&chosen[j].plan))
            });
        if !repeat {
            continue;
        }
        let other = (0..plans.len())
            .filter(|&p| assignment.get(p) == Some(&k))
            .filter(|&p| chosen.iter().all(|c| !alike(c.plan, p)))
            .min_by_key(|&p| (costs[p], p));
        if let Some(p) = other {
            chosen[k].plan = p;
        }
    }
    Ok(())
}

/// Run round `index`: Algorithm 1 under `settings` with the preferences `in_force` (weighed
/// as `settings.weighting` says, reusing `carry`'s probes), then the selection of
/// `settings.shown` plans; the carried pick and the lowest-cost plan are always shown. A stop request ends the current solve and the run,
/// and the round keeps every plan found (`stopped`); stopped before the first plan, it is
/// [`SessionError::StoppedBeforeAnyPlan`].
#[allow(
    clippy::too_many_arguments,
    reason = "a round's inputs: the problem, its settings and preferences, its place, backend, stop, carry and listener"
)]
pub fn compute_round(
    problem: &Problem,
    settings: &Settings,
    in_force: &[InForce],
    index: usize,
    backend: &dyn Backend,
    stop: Option<&StopToken>,
    carry: &Carry,
    progress: &mut dyn FnMut(RoundEvent),
) -> Result<Round, SessionError> {
    let started = Instant::now();
    let started_at = crate::now();
    let settings = settings.clone().validate(problem)?;
    let mut config = settings.diverse_config();
    config.stop = stop.cloned();
    config.carried = carry.pick.iter().chain(&carry.shown).cloned().collect();
    let prefs: Vec<Preference> = in_force.iter().map(|p| p.preference.clone()).collect();
    let directions = if settings.aim > 0 {
        aim::chosen(problem, &settings, &prefs, index)
    } else {
        Vec::new()
    };
    progress(RoundEvent::Started {
        steps: settings.k + 2 + directions.len(),
    });
    let mut on_progress = |ev: Progress| match ev {
        Progress::RoundStarted { round, of } => {
            progress(RoundEvent::SolveStarted { solve: round, of })
        }
        Progress::RoundDone(r) => progress(RoundEvent::SolveDone {
            solve: r.round,
            of: settings.k,
            status: r.status.as_str(),
            plans: r.plans_total,
            seconds: r.seconds,
        }),
    };
    // `diverse` decides the bound once and compiles the preferences with it (`out.terms`).
    let run = diverse(
        problem,
        backend,
        &config,
        &Uncompiled::new(&prefs)
            .weighted(settings.weighting)
            .known(&carry.probed),
        &mut on_progress,
    )
    .map_err(SessionError::from);
    let out = match run {
        Err(SessionError::Plan(PlanError::NoPlan { .. }))
            if stop.is_some_and(StopToken::is_stopped) =>
        {
            return Err(SessionError::StoppedBeforeAnyPlan)
        }
        other => other?,
    };
    let compiled = &out.terms;
    // Plans by their start times (Π_all is distinct and holds Π_b; the index keeps it so).
    let mut plans: Vec<Vec<i64>> = Vec::with_capacity(out.all.len());
    let mut found_in = Vec::with_capacity(out.all.len());
    let mut at: HashMap<&[i64], usize> = HashMap::new();
    let mut best = Vec::with_capacity(out.best.len());
    let all = out.all.iter().map(|p| (p, false));
    for (p, in_best) in all.chain(out.best.iter().map(|p| (p, true))) {
        let i = *at.entry(p.starts.as_slice()).or_insert_with(|| {
            plans.push(p.starts.clone());
            found_in.push(p.round);
            plans.len() - 1
        });
        if in_best {
            best.push(i);
        }
    }
    let aim_started = Instant::now();
    // Aimed solves: the stated preferences plus each latent direction (crate::aim). Their
    // plans join Π_all when they keep the bound and the hard preferences.
    let mut found = if directions.is_empty() || out.stopped {
        Vec::new()
    } else {
        progress(RoundEvent::Aiming {
            directions: directions.len(),
        });
        let mut known = carry.probed.clone();
        known.extend(compiled.probed(problem));
        // Warm-start candidates: Π_all, this round's probe plans (each stated preference's
        // best alone: a plan that keeps it, for the kept targets) and the round before's
        // aimed plans.
        let pool: Vec<Vec<i64>> = plans
            .iter()
            .chain(&compiled.probe_plans)
            .chain(&carry.aimed)
            .cloned()
            .collect();
        let ctx = AimContext {
            problem,
            backend,
            settings: &settings,
            stated: &prefs,
            baseline: &out.baseline,
            pool: &pool,
            known: &known,
            stop,
        };
        let of = directions.len();
        aim::aim(&ctx, &directions, &mut |done| {
            progress(RoundEvent::Aimed { done, of })
        })?
    };
    aim::settle(problem, &mut found, &plans, out.bound)?;
    for s in found.iter().flat_map(|f| &f.plans) {
        let fits = makespan(problem, s) <= out.bound && compiled.violations(problem, s).is_empty();
        if fits && !at.contains_key(s.as_slice()) {
            at.insert(s.as_slice(), plans.len());
            plans.push(s.clone());
            found_in.push(settings.k + 1);
        }
    }
    let aimed = aim::stored(&found, &at);
    let aim_seconds = aim_started.elapsed().as_secs_f64();
    // 100 % is the best known: a plan of the round that beats a stated preference's probe
    // lowers its best (else it would read above 100 %), before the costs are computed.
    // Each plan's penalties, once: the plans are final here.
    let values: Vec<Vec<i64>> = plans.iter().map(|s| compiled.values(s)).collect();
    let settled = compiled.settled(&values);
    let compiled = &settled;
    let solve_seconds = started.elapsed().as_secs_f64();
    let stopped = out.stopped || stop.is_some_and(StopToken::is_stopped);
    progress(RoundEvent::Selecting { plans: plans.len() });
    let t = Instant::now();
    let costs = plan_costs(problem, &plans, settings.a, compiled, out.bound);
    let mut selection = select(problem, &plans, &costs, &settings.select_config())?;
    // Never worse after speaking: the lowest-cost plan and the carried pick are shown.
    let mut keep = Vec::new();
    if let Some(b) = prefsched_select::best_plan(&costs) {
        ensure_shown(
            &mut selection.chosen,
            selection.assignment.as_deref(),
            b,
            &keep,
        );
        keep.push(b);
    }
    let kept = carry
        .pick
        .as_ref()
        .and_then(|p| at.get(p.as_slice()).copied())
        .filter(|&p| {
            ensure_shown(
                &mut selection.chosen,
                selection.assignment.as_deref(),
                p,
                &keep,
            )
            .is_some()
        });
    keep.extend(kept);
    // Keep the aimed captures: each plan the cover adds takes its own cluster's place.
    if !aimed.is_empty() {
        let weight = aim::direction_weight(&prefs);
        let mut kappa = aim::direction_costs(problem, compiled, &found, &plans, weight)?;
        // Before anything is said, also the directions no solve aims at (majority values):
        // the round's best plan for each stays on show too. Once the person speaks, the slots
        // go to what they said and its trade-offs (measured: docs/diverse.md, "Watched
        // directions").
        if prefs.is_empty() {
            kappa.extend(aim::watched_costs(
                problem,
                &plans,
                &out.baseline.starts,
                out.bound,
                weight,
            )?);
        }
        let slots = selection.chosen.len().saturating_sub(keep.len());
        for p in aim::cover(&kappa, &keep, slots) {
            let placed = ensure_shown(
                &mut selection.chosen,
                selection.assignment.as_deref(),
                p,
                &keep,
            );
            if placed.is_some() {
                keep.push(p);
            }
        }
    }
    tell_apart(
        problem,
        &plans,
        &values,
        &costs,
        &settings.features,
        out.bound,
        &mut selection,
        &keep,
    )?;
    let groups = selection.assignment.as_deref().map(members);
    // What sets each shown plan apart from the other shown ones, in checkable numbers.
    let shown_plans: Vec<usize> = selection.chosen.iter().map(|c| c.plan).collect();
    let words = prefsched_select::describe_plans(
        problem,
        &plans,
        &shown_plans,
        &settings.features,
        DESCRIPTION_FACTS,
    )?;
    let shown: Vec<Shown> = selection
        .chosen
        .iter()
        .enumerate()
        .map(|(k, c)| {
            let single = [c.plan];
            let group = groups
                .as_ref()
                .and_then(|g| g.get(k))
                .map_or(&single[..], |g| &g[..]);
            Shown {
                plan: c.plan,
                cluster_size: c.cluster_size,
                description: words.get(k).cloned().unwrap_or_default(),
                feature_order: feature_order(problem, &plans, group, &settings.features),
                makespan: makespan(problem, &plans[c.plan]),
                cost: costs[c.plan].cost,
                penalties: values[c.plan].clone(),
                satisfaction: compiled.satisfaction(&plans[c.plan]),
                kept: kept == Some(c.plan),
            }
        })
        .collect();
    let per_pref: Vec<Vec<i64>> = (0..prefs.len())
        .map(|k| values.iter().map(|v| v[k]).collect())
        .collect();
    let shown_idx: Vec<usize> = shown.iter().map(|s| s.plan).collect();
    let cov = coverage(&per_pref, &shown_idx);
    let select_seconds = t.elapsed().as_secs_f64();
    let round = Round {
        index,
        preferences: in_force.to_vec(),
        backend: backend.name().to_string(),
        t_opt: out.t_opt,
        t_opt_status: out.t_opt_status.as_str().to_string(),
        bound: out.bound,
        scale: penalty_scale(problem, out.bound),
        scales: compiled.scales.clone(),
        plans,
        found_in,
        best,
        shown,
        coverage: cov.per_pref.iter().map(|c| c.span).collect(),
        solves: out
            .rounds
            .iter()
            .map(|r| SolveSummary {
                solve: r.round,
                status: r.status.as_str().to_string(),
                objective: r.objective,
                plans_new: r.plans_new,
                seconds: r.seconds,
                stopped: r.stopped,
            })
            .collect(),
        carry: carry.clone(),
        aimed,
        stopped,
        solve_seconds,
        select_seconds,
        aim_seconds,
        started_at,
        settings,
    };
    progress(RoundEvent::Finished {
        seconds: started.elapsed().as_secs_f64(),
    });
    Ok(round)
}

#[cfg(test)]
mod tests {
    use super::tell_apart;
    use prefsched_select::{Chosen, Cost, Selection, StageTimes};

    #[test]
    fn a_shown_plan_alike_another_gives_its_place_to_one_of_its_cluster() {
        let problem = prefsched_testkit::tiny();
        let n = problem.tasks.len();
        // Starts far apart, so that a small shift keeps every lane's order.
        let a: Vec<i64> = (0..n as i64).map(|i| i * 100).collect();
        // The same makespan (the first task does not end last); b alike a (its statistics
        // within ⌈100/100⌉ = 1), c not (its groups start 50 later).
        let mut b = a.clone();
        b[0] += 1;
        let mut c = a.clone();
        c[0] += 50;
        let plans = vec![a, b, c];
        let penalties = vec![Vec::new(); 3];
        let costs = vec![Cost { cost: 0, tie: 0 }; 3];
        let selection = |shown: [usize; 2]| Selection {
            chosen: shown
                .iter()
                .enumerate()
                .map(|(k, &plan)| Chosen {
                    plan,
                    cluster: Some(k),
                    cluster_size: 1,
                })
                .collect(),
            // Plan 2 is in the cluster of the second shown plan.
            assignment: Some(vec![0, 1, 1]),
            times: StageTimes::default(),
        };
        let shown = |s: &Selection| s.chosen.iter().map(|c| c.plan).collect::<Vec<_>>();
        let mend = |s: &mut Selection, keep: &[usize]| {
            tell_apart(&problem, &plans, &penalties, &costs, &[], 100, s, keep).unwrap()
        };
        // The later of two alike gives way to its cluster's other plan.
        let mut s = selection([0, 1]);
        mend(&mut s, &[]);
        assert_eq!(shown(&s), [0, 2]);
        // One that must stay shown stays; the other has nobody in its cluster to give way to.
        let mut s = selection([0, 1]);
        mend(&mut s, &[1]);
        assert_eq!(shown(&s), [0, 1]);
        // Plans told apart stay as they are.
        let mut s = selection([0, 2]);
        mend(&mut s, &[]);
        assert_eq!(shown(&s), [0, 2]);
    }
}
