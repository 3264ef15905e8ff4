//! A session as one JSON document, and the chosen schedule in docs/formats.md's format.

use prefsched_prefs::meaning_of;
use serde_json::{json, Map, Value};

use crate::{Round, Session, Stated};

/// `{"makespan", "tasks": [{"id", "agent", "start", "end"}], "penalties": {origin: λ},
/// "preferences": [{origin, echo, penalty, weight, hard, coefficient, satisfaction, best,
/// baseline, scale_source}]}` of a plan of a round (docs/formats.md
/// §4), or `None` for a plan out of range.
pub(crate) fn schedule_doc(session: &Session, round: &Round, plan: usize) -> Option<Value> {
    let problem = session.problem();
    let schedule = round.schedule(problem, plan)?;
    let compiled = round.compiled(problem).ok();
    let starts = &round.plans[plan];
    let mut penalties = Map::new();
    let values = compiled
        .as_ref()
        .map(|c| c.values(starts))
        .unwrap_or_default();
    for (p, v) in round.preferences.iter().zip(&values) {
        let mut key = p.preference.origin.clone();
        let mut n = 2;
        while penalties.contains_key(&key) {
            key = format!("{} ({n})", p.preference.origin);
            n += 1;
        }
        penalties.insert(key, json!(v));
    }
    // The same per-preference rows as `prefsched solve --json` writes (one owner of the
    // format), with the round's scales: `explain` on this file measures as the round did.
    let echoes: Vec<String> = round.preferences.iter().map(|p| p.echo.clone()).collect();
    let listed = compiled.as_ref().map_or(Value::Array(Vec::new()), |c| {
        prefsched_prefs::report::preferences_json(&echoes, c, starts)
    });
    let mut doc = serde_json::to_value(&schedule).ok()?;
    if let Value::Object(m) = &mut doc {
        m.insert("penalties".into(), Value::Object(penalties));
        m.insert("preferences".into(), listed);
        m.insert("instance".into(), json!(problem.name));
        m.insert("bound".into(), json!(round.bound));
        m.insert("round".into(), json!(round.index));
        m.insert("plan".into(), json!(plan));
        m.insert("backend".into(), json!(round.backend));
    }
    Some(doc)
}

impl Session {
    /// A plan of a round as a schedule document (docs/formats.md, with its penalties), or `None`
    /// for a round or plan out of range.
    pub fn schedule_json(&self, round: usize, plan: usize) -> Option<Value> {
        schedule_doc(self, self.rounds().get(round)?, plan)
    }

    /// The picked schedule as a schedule document (docs/formats.md), with the session's id.
    pub fn chosen_json(&self) -> Option<Value> {
        let c = self.chosen()?;
        let mut doc = self.schedule_json(c.round, c.plan)?;
        if let Value::Object(m) = &mut doc {
            m.insert("session".into(), json!(self.id().0));
        }
        Some(doc)
    }

    /// The whole session as JSON: instance, settings, every utterance with its translation and
    /// verdict, every preference, every round (Π_all as start times in `task_order`, Π_b, the
    /// shown plans as schedule documents), the chosen schedule and the history.
    pub fn export_json(&self) -> Value {
        let problem = self.problem();
        let instance: Value = serde_json::from_str(self.instance_json()).unwrap_or(Value::Null);
        let utterances: Vec<Value> = self
            .utterances()
            .iter()
            .map(|u| {
                json!({
                    "index": u.index, "text": u.text, "translator": u.translator,
                    "before_round": u.before_round, "verdict": u.verdict.as_str(),
                    "error": u.error, "said_at": u.said_at, "answered_at": u.answered_at,
                    "translation": u.items.iter().map(Stated::to_json).collect::<Vec<_>>(),
                })
            })
            .collect();
        let preferences: Vec<Value> = self
            .preferences()
            .iter()
            .map(|p| {
                json!({
                    "index": p.index, "utterance": p.utterance, "origin": p.preference.origin,
                    "meaning": meaning_of(&p.preference), "echo": p.echo, "tasks": p.tasks,
                    "active": p.active, "added_before_round": p.added_before_round,
                    "removed_before_round": p.removed_before_round,
                })
            })
            .collect();
        let rounds: Vec<Value> = self
            .rounds()
            .iter()
            .map(|r| {
                let mut doc = r.meta_json();
                if let Value::Object(m) = &mut doc {
                    let shown: Vec<Value> = r
                        .shown
                        .iter()
                        .map(|s| {
                            json!({
                                "plan": s.plan, "cluster_size": s.cluster_size,
                                "description": s.description,
                                "feature_order": s.feature_order, "makespan": s.makespan,
                                "cost": s.cost, "penalties": s.penalties,
                                "satisfaction": s.satisfaction, "kept": s.kept,
                                "schedule": schedule_doc(self, r, s.plan),
                            })
                        })
                        .collect();
                    m.insert("shown".into(), Value::Array(shown));
                    m.insert("plans".into(), json!(r.plans.len()));
                    m.insert("all".into(), r.plans_json());
                    m.insert("representative".into(), json!(r.representative()));
                }
                doc
            })
            .collect();
        let chosen = self.chosen().map(|c| {
            json!({"round": c.round, "plan": c.plan, "at": c.at, "schedule": self.chosen_json()})
        });
        json!({
            "format": "prefsched-session",
            "format_version": 1,
            "id": self.id().0,
            "name": self.name(),
            "created_at": self.created_at(),
            "updated_at": self.updated_at(),
            "instance": instance,
            "task_order": problem.tasks.iter().map(|t| t.id.as_str()).collect::<Vec<_>>(),
            "settings": self.settings().to_json(),
            "utterances": utterances,
            "preferences": preferences,
            "rounds": rounds,
            "chosen": chosen,
            "history": self.history().iter().map(|e| json!({
                "at": e.at, "kind": e.kind, "detail": e.detail,
            })).collect::<Vec<_>>(),
        })
    }
}
