//! A round's stored form: what the session database keeps of it, and reading it back (plans
//! that do not fit the problem, indices out of range and missing fields are refused; parts
//! added in later versions read as empty from rounds stored before them).

use prefsched_model::Problem;
use prefsched_prefs::{meaning_of, preference_from_meaning, Probed, Scale, ScaleSource};
use serde_json::{json, Value};

use super::{Carry, InForce, Round, Shown, SolveSummary};
use crate::aim::Aimed;
use crate::Settings;

impl Round {
    /// The stored form (plans apart: see [`Round::plans_json`]).
    pub(crate) fn meta_json(&self) -> Value {
        json!({
            "index": self.index,
            "settings": self.settings.to_json(),
            "preferences": self.preferences.iter().map(|p| json!({
                "entry": p.entry,
                "meaning": meaning_of(&p.preference),
                "origin": p.preference.origin,
                "echo": p.echo,
            })).collect::<Vec<_>>(),
            "backend": self.backend,
            "t_opt": self.t_opt,
            "t_opt_status": self.t_opt_status,
            "bound": self.bound,
            "scale": self.scale,
            "scales": self.scales.iter().map(|s| s.map(|s| json!({
                "best": s.best, "baseline": s.baseline, "source": s.source.as_str(),
            }))).collect::<Vec<_>>(),
            "found_in": self.found_in,
            "best": self.best,
            "shown": self.shown.iter().map(|s| json!({
                "plan": s.plan, "cluster_size": s.cluster_size, "description": s.description,
                "feature_order": s.feature_order,
                "makespan": s.makespan, "cost": s.cost, "penalties": s.penalties,
                "satisfaction": s.satisfaction, "kept": s.kept,
            })).collect::<Vec<_>>(),
            "coverage": self.coverage,
            "carry": {
                "pick": self.carry.pick,
                "picked": self.carry.picked,
                "shown": self.carry.shown,
                "aimed": self.carry.aimed,
                "probed": self.carry.probed.iter().map(|p| json!({
                    "key": p.key, "bound": p.bound, "best": p.best, "source": p.source.as_str(),
                })).collect::<Vec<_>>(),
            },
            "aimed": self.aimed.iter().map(|a| json!({
                "direction": a.direction, "key": a.key, "plan": a.plan, "best": a.best,
                "source": a.source.as_str(),
            })).collect::<Vec<_>>(),
            "solves": self.solves.iter().map(|s| json!({
                "solve": s.solve, "status": s.status, "objective": s.objective,
                "plans_new": s.plans_new, "seconds": s.seconds, "stopped": s.stopped,
            })).collect::<Vec<_>>(),
            "stopped": self.stopped,
            "solve_seconds": self.solve_seconds,
            "select_seconds": self.select_seconds,
            "aim_seconds": self.aim_seconds,
            "started_at": self.started_at,
        })
    }

    /// Π_all as JSON: an array of start-time arrays (problem task order).
    pub(crate) fn plans_json(&self) -> Value {
        json!(self.plans)
    }

    /// A round from its stored form; every plan must fit the problem.
    pub(crate) fn from_stored(
        problem: &Problem,
        meta: &Value,
        plans: &Value,
    ) -> Result<Round, String> {
        let get = |k: &str| meta.get(k).ok_or_else(|| format!("missing {k:?}"));
        let int = |k: &str| get(k)?.as_i64().ok_or_else(|| format!("bad {k:?}"));
        let float = |v: &Value, k: &str| v.get(k).and_then(Value::as_f64).unwrap_or(0.0);
        let text = |v: &Value, k: &str| -> Result<String, String> {
            v.get(k)
                .and_then(Value::as_str)
                .map(str::to_string)
                .ok_or_else(|| format!("bad {k:?}"))
        };
        let ints = |v: &Value| -> Result<Vec<i64>, String> {
            v.as_array()
                .ok_or("not an array")?
                .iter()
                .map(|x| x.as_i64().ok_or_else(|| "not an integer".to_string()))
                .collect()
        };
        let indices = |v: &Value| -> Result<Vec<usize>, String> {
            ints(v)?
                .into_iter()
                .map(|x| usize::try_from(x).map_err(|_| "negative index".to_string()))
                .collect()
        };
        let plans: Vec<Vec<i64>> = plans
            .as_array()
            .ok_or("plans: not an array")?
            .iter()
            .map(ints)
            .collect::<Result<_, _>>()?;
        let n = problem.tasks.len();
        if plans.iter().any(|p| p.len() != n) {
            return Err(format!("a plan does not have {n} start times"));
        }
        let settings = Settings::from_json(get("settings")?).map_err(|e| e.to_string())?;
        let preferences: Vec<InForce> = get("preferences")?
            .as_array()
            .ok_or("bad \"preferences\"")?
            .iter()
            .map(|p| -> Result<InForce, String> {
                let origin = text(p, "origin")?;
                let meaning = p.get("meaning").ok_or("missing meaning")?;
                let preference = preference_from_meaning(problem, meaning, &origin)
                    .map_err(|e| e.to_string())?;
                Ok(InForce {
                    entry: p
                        .get("entry")
                        .and_then(Value::as_u64)
                        .map_or(usize::MAX, |e| e as usize),
                    preference,
                    echo: text(p, "echo")?,
                })
            })
            .collect::<Result<_, _>>()?;
        let shown = get("shown")?
            .as_array()
            .ok_or("bad \"shown\"")?
            .iter()
            .map(|s| -> Result<Shown, String> {
                let u = |k: &str| {
                    s.get(k)
                        .and_then(Value::as_u64)
                        .map(|x| x as usize)
                        .ok_or_else(|| format!("shown: bad {k:?}"))
                };
                let i = |k: &str| {
                    s.get(k)
                        .and_then(Value::as_i64)
                        .ok_or_else(|| format!("shown: bad {k:?}"))
                };
                Ok(Shown {
                    plan: u("plan")?,
                    cluster_size: u("cluster_size")?,
                    description: text(s, "description")?,
                    feature_order: s
                        .get("feature_order")
                        .and_then(Value::as_str)
                        .unwrap_or_default()
                        .to_string(),
                    makespan: i("makespan")?,
                    cost: i("cost")?,
                    penalties: ints(s.get("penalties").ok_or("shown: missing penalties")?)?,
                    satisfaction: s
                        .get("satisfaction")
                        .and_then(Value::as_array)
                        .map(|a| a.iter().map(Value::as_f64).collect())
                        .unwrap_or_default(),
                    kept: s.get("kept").and_then(Value::as_bool).unwrap_or(false),
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let best = indices(get("best")?)?;
        let found_in = indices(get("found_in")?)?;
        if shown.iter().any(|s| s.plan >= plans.len()) || best.iter().any(|&b| b >= plans.len()) {
            return Err("a plan index out of range".into());
        }
        let solves = get("solves")?
            .as_array()
            .ok_or("bad \"solves\"")?
            .iter()
            .map(|s| SolveSummary {
                solve: s.get("solve").and_then(Value::as_u64).unwrap_or(0) as usize,
                status: s
                    .get("status")
                    .and_then(Value::as_str)
                    .unwrap_or("")
                    .to_string(),
                objective: s.get("objective").and_then(Value::as_i64),
                plans_new: s.get("plans_new").and_then(Value::as_u64).unwrap_or(0) as usize,
                seconds: float(s, "seconds"),
                stopped: s.get("stopped").and_then(Value::as_bool).unwrap_or(false),
            })
            .collect();
        let scales = stored_scales(meta.get("scales"), preferences.len());
        let carry = stored_carry(meta.get("carry"), n);
        let aimed = stored_aimed(meta.get("aimed"), plans.len());
        Ok(Round {
            index: int("index")? as usize,
            settings,
            preferences,
            backend: text(meta, "backend")?,
            t_opt: int("t_opt")?,
            t_opt_status: text(meta, "t_opt_status")?,
            bound: int("bound")?,
            scale: int("scale")?,
            scales,
            plans,
            found_in,
            best,
            shown,
            coverage: get("coverage")?
                .as_array()
                .ok_or("bad \"coverage\"")?
                .iter()
                .map(|x| x.as_f64().unwrap_or(0.0))
                .collect(),
            solves,
            carry,
            aimed,
            stopped: get("stopped")?.as_bool().unwrap_or(false),
            solve_seconds: float(meta, "solve_seconds"),
            select_seconds: float(meta, "select_seconds"),
            aim_seconds: float(meta, "aim_seconds"),
            started_at: int("started_at")?,
        })
    }
}

/// The stored scales of a round (`None` for each preference of a round stored before scales
/// existed, or of a hard preference).
fn stored_scales(v: Option<&Value>, n: usize) -> Vec<Option<Scale>> {
    let Some(a) = v.and_then(Value::as_array) else {
        return vec![None; n];
    };
    let one = |x: &Value| -> Option<Scale> {
        Some(Scale {
            best: x.get("best")?.as_i64()?,
            baseline: x.get("baseline")?.as_i64()?,
            source: ScaleSource::parse(x.get("source")?.as_str()?)?,
        })
    };
    let mut out: Vec<Option<Scale>> = a.iter().map(one).collect();
    out.resize(n, None);
    out
}

/// The stored aimed directions of a round (none for rounds stored before they existed);
/// entries naming a plan out of range are dropped.
fn stored_aimed(v: Option<&Value>, plans: usize) -> Vec<Aimed> {
    let Some(a) = v.and_then(Value::as_array) else {
        return Vec::new();
    };
    a.iter()
        .filter_map(|x| {
            Some(Aimed {
                direction: x.get("direction")?.as_str()?.to_string(),
                key: x.get("key")?.as_str()?.to_string(),
                plan: usize::try_from(x.get("plan")?.as_u64()?)
                    .ok()
                    .filter(|&p| p < plans)?,
                best: x.get("best")?.as_i64()?,
                source: ScaleSource::parse(x.get("source")?.as_str()?)?,
            })
        })
        .collect()
}

/// The stored carry of a round (empty for rounds stored before carries existed); plans that
/// do not fit the problem's `n` tasks are dropped.
fn stored_carry(v: Option<&Value>, n: usize) -> Carry {
    let Some(v) = v else {
        return Carry::default();
    };
    let plan = |x: &Value| -> Option<Vec<i64>> {
        let p: Vec<i64> = x
            .as_array()?
            .iter()
            .map(Value::as_i64)
            .collect::<Option<_>>()?;
        (p.len() == n).then_some(p)
    };
    Carry {
        pick: v.get("pick").and_then(plan),
        picked: v.get("picked").and_then(Value::as_bool).unwrap_or(false),
        shown: v
            .get("shown")
            .and_then(Value::as_array)
            .map(|a| a.iter().filter_map(plan).collect())
            .unwrap_or_default(),
        probed: v
            .get("probed")
            .and_then(Value::as_array)
            .map(|a| {
                a.iter()
                    .filter_map(|x| {
                        Some(Probed {
                            key: x.get("key")?.as_str()?.to_string(),
                            bound: x.get("bound")?.as_i64()?,
                            best: x.get("best")?.as_i64()?,
                            source: ScaleSource::parse(x.get("source")?.as_str()?)?,
                        })
                    })
                    .collect()
            })
            .unwrap_or_default(),
        aimed: v
            .get("aimed")
            .and_then(Value::as_array)
            .map(|a| a.iter().filter_map(plan).collect())
            .unwrap_or_default(),
    }
}
