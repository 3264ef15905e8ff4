//! The settings of Algorithm 1.

use std::time::Duration;

use prefsched_cp::{SolveParams, StopToken};

/// A limit for one solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Limit {
    /// Wall-clock seconds.
    Wall(Duration),
    /// Deterministic time (reproducible: same seed, same plans).
    Deterministic(f64),
}

impl Limit {
    /// The limit times `f` (a fraction of it, or a multiple).
    pub fn share(self, f: f64) -> Limit {
        match self {
            Limit::Wall(d) => Limit::Wall(d.mul_f64(f)),
            Limit::Deterministic(d) => Limit::Deterministic(d * f),
        }
    }

    /// What is left of `self` after a first solve under `first` that took `seconds`; at least
    /// a tenth of the limit. Deterministic
    /// limits use the planned split, so runs stay reproducible.
    pub(super) fn remaining(self, first: Limit, seconds: f64) -> Limit {
        match (self, first) {
            (Limit::Wall(d), _) => {
                let left = d.as_secs_f64() - seconds;
                Limit::Wall(Duration::from_secs_f64(left.max(d.as_secs_f64() / 10.0)))
            }
            (Limit::Deterministic(d), Limit::Deterministic(f)) => {
                Limit::Deterministic((d - f).max(d / 10.0))
            }
            (Limit::Deterministic(d), _) => Limit::Deterministic(d / 2.0),
        }
    }

    /// Set this limit on `params`.
    pub fn apply(self, params: &mut SolveParams) {
        match self {
            Limit::Wall(d) => params.time_limit = Some(d),
            Limit::Deterministic(d) => params.deterministic_limit = Some(d),
        }
    }
}

/// How a round's search starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RoundStart {
    /// No hint: the paper's method as written.
    Paper,
    /// Hint with the previous round's best plan.
    HintLast,
    /// Hint with the best of the earlier round-best plans and randomised list schedules under
    /// the round's objective.
    FarHint,
}

impl RoundStart {
    /// `"paper"`, `"hint-last"` or `"far-hint"` (what [`std::str::FromStr`] reads).
    pub fn as_str(self) -> &'static str {
        match self {
            RoundStart::Paper => "paper",
            RoundStart::HintLast => "hint-last",
            RoundStart::FarHint => "far-hint",
        }
    }
}

impl std::str::FromStr for RoundStart {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "paper" => Ok(RoundStart::Paper),
            "hint-last" => Ok(RoundStart::HintLast),
            "far-hint" => Ok(RoundStart::FarHint),
            _ => Err(format!(
                "unknown round start {s:?}: expected paper, hint-last or far-hint"
            )),
        }
    }
}

/// How a round chooses among plans equally good under its objective.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TieBreak {
    /// Keep the solver's plan.
    None,
    /// Stage 2: keep the round's objective at least as good, maximise the distance to the
    /// nearest plan of Π_b.
    MaxMin,
}

/// The most diverse rounds (k) a run may ask for: far beyond what a person waits for (a
/// round is a solve), and far from counters that wrap.
pub const MAX_K: usize = 1000;

/// Parameters of Algorithm 1 (defaults: the paper's).
#[derive(Clone, Debug)]
pub struct DiverseConfig {
    /// Rounds after the seed solve.
    pub k: usize,
    /// Makespan bound factor: `t ≤ ⌊α·t_b⌋`.
    pub alpha: f64,
    /// Weight of the makespan.
    pub a: i64,
    /// Weight of the diversity term.
    pub b: i64,
    /// Limit of each round.
    pub round_limit: Limit,
    /// Limit of the seed solve.
    pub seed_limit: Limit,
    /// Solver workers.
    pub workers: usize,
    /// Random seed (solver and list schedules).
    pub seed: u64,
    /// Most plans kept from one solve's solution pool.
    pub pool_size: usize,
    /// How rounds start.
    pub start: RoundStart,
    /// How rounds break ties of their objective.
    pub tie_break: TieBreak,
    /// Hill-climbing steps of [`RoundStart::FarHint`] per round.
    pub climb_steps: usize,
    /// Stop: ends the current round, keeps everything found.
    pub stop: Option<StopToken>,
    /// Plans carried in from earlier rounds, most important first (the person's pick): the
    /// seed solve with preferences is hinted with the first; each that meets the bound and
    /// the hard terms joins Π_all.
    pub carried: Vec<Vec<i64>>,
    /// The seed solve with terms searches by large neighbourhoods ([`crate::solve_lns`])
    /// where it applies, except with [`RoundStart::Paper`] (the paper's method keeps its one
    /// solve); `None`: one plain solve.
    pub lns: Option<crate::LnsConfig>,
}

impl Default for DiverseConfig {
    fn default() -> Self {
        DiverseConfig {
            k: 10,
            alpha: 1.2,
            a: 1,
            b: 1,
            round_limit: Limit::Wall(Duration::from_secs(10)),
            seed_limit: Limit::Wall(Duration::from_secs(60)),
            workers: 1,
            seed: 0,
            pool_size: 1000,
            start: RoundStart::FarHint,
            tie_break: TieBreak::None,
            climb_steps: 0,
            stop: None,
            carried: Vec::new(),
            lns: Some(crate::LnsConfig::default()),
        }
    }
}

impl DiverseConfig {
    /// The round and seed-solve limits of a run (`prefsched diverse`, Python's
    /// `Problem.diverse`): a deterministic time per round gives the seed solve 10× as much;
    /// otherwise wall seconds per round (default 10) and for the seed solve (default 60).
    pub fn limits(
        round_seconds: Option<f64>,
        round_deterministic: Option<f64>,
        seed_seconds: Option<f64>,
    ) -> (Limit, Limit) {
        match round_deterministic {
            Some(d) => (Limit::Deterministic(d), Limit::Deterministic(10.0 * d)),
            None => (
                Limit::Wall(Duration::from_secs_f64(round_seconds.unwrap_or(10.0))),
                Limit::Wall(Duration::from_secs_f64(seed_seconds.unwrap_or(60.0))),
            ),
        }
    }

    /// The backend parameters of solve `round` (0: the seed solve) under `limit`: the run's
    /// workers, pool size and stop token, and a seed of its own per solve.
    pub(super) fn params(&self, limit: Limit, round: usize) -> SolveParams {
        let mut p = SolveParams {
            workers: self.workers,
            seed: self.seed.wrapping_add(round as u64),
            pool_size: self.pool_size,
            stop: self.stop.clone(),
            ..SolveParams::default()
        };
        limit.apply(&mut p);
        p
    }

    /// The parameters of the run's seed solve (its makespan solve): also what a check made
    /// after the run (e.g. of conflicting hard preferences) solves under.
    pub fn seed_params(&self) -> SolveParams {
        self.params(self.seed_limit, 0)
    }

    /// Whether a stop request came.
    pub(super) fn stopped(&self) -> bool {
        self.stop.as_ref().is_some_and(StopToken::is_stopped)
    }
}
