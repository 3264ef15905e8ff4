//! A session's settings: Algorithm 1's parameters, the solver, and how plans are shown.

use std::time::Duration;

use prefsched_cp::BackendChoice;
use prefsched_model::Problem;
use prefsched_plan::{DiverseConfig, Limit, RoundStart};
use prefsched_prefs::Weighting;
use prefsched_select::{Method, SelectConfig, AGENT_FEATURE};
use serde_json::{json, Value};

use crate::SessionError;

/// How a session's rounds run. The defaults are the paper's (k = 10, α = 1.2, A = B = 1, 20
/// plans shown) with deterministic limits, so that a replay gives the same plans.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// Rounds of Algorithm 1 per elicitation round.
    pub k: usize,
    /// Makespan bound factor α: plans keep t ≤ ⌊α·t_opt⌋.
    pub alpha: f64,
    /// Weight A of the makespan.
    pub a: i64,
    /// Weight B of the diversity term.
    pub b: i64,
    /// Limit of each diverse round (deterministic by default: reproducible).
    pub round_limit: Limit,
    /// Limit of the seed (makespan) solve.
    pub seed_limit: Limit,
    /// Solver workers (1: reproducible).
    pub workers: usize,
    /// Solver seed.
    pub seed: u64,
    /// Which backend the front ends should use ([`prefsched_cp::backend_for`]); each round
    /// records the backend that actually ran it.
    pub backend: BackendChoice,
    /// Plans shown per round.
    pub shown: usize,
    /// How the shown plans are chosen.
    pub method: Method,
    /// Seed of the embedding (and of the random baseline).
    pub select_seed: u64,
    /// Features of interest (node labels of the schedule graphs; `agent` is the task's
    /// agent). Empty: every feature of the problem, filled in by [`Settings::validate`].
    pub features: Vec<String>,
    /// How the preferences are weighed against each other (scale-free by default: weight
    /// means importance; raw: the paper's Σ w·λ).
    pub weighting: Weighting,
    /// How each diverse round starts (the paper's method: [`RoundStart::Paper`]).
    pub start: RoundStart,
    /// Carry the last round's pick (or representative) and shown plans into the next round,
    /// so that the shown plans never get worse after the person speaks (on by default).
    pub carry: bool,
    /// Latent directions aimed at per round after Algorithm 1 (`crate::aim`): one short
    /// solve each for the stated preferences plus that direction, and shown plans chosen to
    /// keep what they found. 0: off (the paper's method; sessions stored before aimed solves
    /// existed read as 0, so that they replay as they ran).
    pub aim: usize,
    /// Limit of each aimed solve.
    pub aim_limit: Limit,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            k: 10,
            alpha: 1.2,
            a: 1,
            b: 1,
            round_limit: Limit::Deterministic(1.0),
            seed_limit: Limit::Deterministic(5.0),
            workers: 1,
            seed: 0,
            backend: BackendChoice::Auto,
            shown: 20,
            method: Method::Cluster,
            select_seed: 42,
            features: Vec::new(),
            weighting: Weighting::ScaleFree,
            start: RoundStart::FarHint,
            carry: true,
            aim: 40,
            aim_limit: Limit::Deterministic(0.05),
        }
    }
}

fn limit_json(l: Limit) -> Value {
    match l {
        Limit::Deterministic(d) => json!({ "deterministic": d }),
        Limit::Wall(d) => json!({ "wall_seconds": d.as_secs_f64() }),
    }
}

fn limit_from(v: &Value) -> Option<Limit> {
    if let Some(d) = v.get("deterministic").and_then(Value::as_f64) {
        return Some(Limit::Deterministic(d));
    }
    let s = v.get("wall_seconds").and_then(Value::as_f64)?;
    // Any positive number is read; `validate` then refuses what `check_seconds` does not
    // accept (a number too large for a `Duration` reads as the largest one).
    (s.is_finite() && s > 0.0)
        .then(|| Limit::Wall(Duration::try_from_secs_f64(s).unwrap_or(Duration::MAX)))
}

fn limit_ok(l: Limit) -> bool {
    match l {
        Limit::Deterministic(d) => d.is_finite() && d > 0.0 && d <= 1e6,
        Limit::Wall(d) => prefsched_plan::check_seconds(d.as_secs_f64()).is_ok(),
    }
}

impl Settings {
    /// Whether every limit is deterministic (then a replay must give the same plans).
    pub fn is_deterministic(&self) -> bool {
        matches!(self.round_limit, Limit::Deterministic(_))
            && matches!(self.seed_limit, Limit::Deterministic(_))
            && (self.aim == 0 || matches!(self.aim_limit, Limit::Deterministic(_)))
            && self.workers == 1
    }

    /// Check the ranges and the features of interest against `problem`; an empty feature
    /// list becomes every feature of the problem.
    pub fn validate(mut self, problem: &Problem) -> Result<Settings, SessionError> {
        let bad = |m: String| Err(SessionError::BadSettings(m));
        if self.k > prefsched_plan::MAX_K {
            return bad(format!(
                "k must be at most {}, got {}",
                prefsched_plan::MAX_K,
                self.k
            ));
        }
        if let Err(e) = prefsched_plan::check_alpha(self.alpha) {
            return bad(format!("alpha {e}"));
        }
        if let Err(e) = prefsched_plan::check_makespan_weights(self.a, self.b) {
            return bad(e);
        }
        if self.aim > 10_000 {
            return bad(format!(
                "aimed directions must be at most 10000, got {}",
                self.aim
            ));
        }
        if !limit_ok(self.round_limit) || !limit_ok(self.seed_limit) || !limit_ok(self.aim_limit) {
            return bad("limits must be positive (and at most a day)".into());
        }
        if !(1..=256).contains(&self.workers) {
            return bad(format!("workers must be in [1, 256], got {}", self.workers));
        }
        if !(1..=1000).contains(&self.shown) {
            return bad(format!(
                "plans shown must be in [1, 1000], got {}",
                self.shown
            ));
        }
        let known = problem.feature_names();
        if self.features.is_empty() {
            self.features = known.clone();
        }
        for f in &self.features {
            if f != AGENT_FEATURE && !known.contains(f) {
                return bad(format!(
                    "unknown feature of interest {f:?}; the tasks have: {}",
                    known.join(", ")
                ));
            }
        }
        Ok(self)
    }

    /// Algorithm 1's configuration for these settings.
    pub fn diverse_config(&self) -> DiverseConfig {
        DiverseConfig {
            k: self.k,
            alpha: self.alpha,
            a: self.a,
            b: self.b,
            round_limit: self.round_limit,
            seed_limit: self.seed_limit,
            workers: self.workers,
            seed: self.seed,
            start: self.start,
            ..DiverseConfig::default()
        }
    }

    /// Backend parameters of one solve under the seed limit (the bound, probes, what-if
    /// re-solves and conflict checks derive theirs from these).
    pub fn seed_params(&self, stop: Option<&prefsched_cp::StopToken>) -> prefsched_cp::SolveParams {
        let mut params = prefsched_cp::SolveParams {
            workers: self.workers,
            seed: self.seed,
            stop: stop.cloned(),
            ..prefsched_cp::SolveParams::default()
        };
        self.seed_limit.apply(&mut params);
        params
    }

    /// The selection's configuration for these settings.
    pub fn select_config(&self) -> SelectConfig {
        let mut c = SelectConfig::new(self.features.clone());
        c.n = self.shown;
        c.method = self.method;
        c.seed = self.select_seed;
        c
    }

    /// The settings as JSON (how they are stored and exported).
    pub fn to_json(&self) -> Value {
        json!({
            "k": self.k,
            "alpha": self.alpha,
            "a": self.a,
            "b": self.b,
            "round_limit": limit_json(self.round_limit),
            "seed_limit": limit_json(self.seed_limit),
            "workers": self.workers,
            "seed": self.seed,
            "backend": self.backend.as_str(),
            "shown": self.shown,
            "method": self.method.as_str(),
            "select_seed": self.select_seed,
            "features": self.features,
            "weighting": self.weighting.as_str(),
            "start": self.start.as_str(),
            "carry": self.carry,
            "aim": self.aim,
            "aim_limit": limit_json(self.aim_limit),
        })
    }

    /// Settings from [`Settings::to_json`]'s form; missing fields take their defaults, except
    /// `aim`, which reads as 0 (settings stored before aimed solves existed ran without them).
    pub fn from_json(v: &Value) -> Result<Settings, SessionError> {
        let bad = |f: &str| SessionError::BadSettings(format!("settings: bad or missing {f:?}"));
        let d = Settings::default();
        let obj = v.as_object().ok_or_else(|| bad("settings"))?;
        let uint = |k: &str, def: u64| -> Result<u64, SessionError> {
            obj.get(k)
                .map_or(Ok(def), |x| x.as_u64().ok_or_else(|| bad(k)))
        };
        let int = |k: &str, def: i64| -> Result<i64, SessionError> {
            obj.get(k)
                .map_or(Ok(def), |x| x.as_i64().ok_or_else(|| bad(k)))
        };
        let limit = |k: &str, def: Limit| -> Result<Limit, SessionError> {
            obj.get(k)
                .map_or(Ok(def), |x| limit_from(x).ok_or_else(|| bad(k)))
        };
        let text = |k: &str, def: &str| -> Result<String, SessionError> {
            obj.get(k).map_or(Ok(def.to_string()), |x| {
                x.as_str().map(str::to_string).ok_or_else(|| bad(k))
            })
        };
        Ok(Settings {
            k: uint("k", d.k as u64)? as usize,
            alpha: obj
                .get("alpha")
                .map_or(Ok(d.alpha), |x| x.as_f64().ok_or_else(|| bad("alpha")))?,
            a: int("a", d.a)?,
            b: int("b", d.b)?,
            round_limit: limit("round_limit", d.round_limit)?,
            seed_limit: limit("seed_limit", d.seed_limit)?,
            workers: uint("workers", 1)? as usize,
            seed: uint("seed", d.seed)?,
            backend: text("backend", "auto")?
                .parse()
                .map_err(SessionError::BadSettings)?,
            shown: uint("shown", d.shown as u64)? as usize,
            method: text("method", "cluster")?.parse().map_err(
                |e: prefsched_select::SelectError| SessionError::BadSettings(e.to_string()),
            )?,
            select_seed: uint("select_seed", d.select_seed)?,
            features: match obj.get("features") {
                None => Vec::new(),
                Some(Value::Array(a)) => a
                    .iter()
                    .map(|x| {
                        x.as_str()
                            .map(str::to_string)
                            .ok_or_else(|| bad("features"))
                    })
                    .collect::<Result<_, _>>()?,
                Some(_) => return Err(bad("features")),
            },
            weighting: text("weighting", d.weighting.as_str())?
                .parse()
                .map_err(SessionError::BadSettings)?,
            start: text("start", d.start.as_str())?
                .parse()
                .map_err(SessionError::BadSettings)?,
            carry: obj
                .get("carry")
                .map_or(Ok(d.carry), |x| x.as_bool().ok_or_else(|| bad("carry")))?,
            aim: uint("aim", 0)? as usize,
            aim_limit: limit("aim_limit", d.aim_limit)?,
        })
    }
}
