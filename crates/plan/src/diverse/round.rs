//! One diversity round: the model `A·t + W·Σw·λ − B·Σ_{π∈Π_b} D(π)` with a no-good per plan of
//! Π_b, its warm start, and the optional tie-break stage (max–min distance).

use prefsched_cp::{IntVar, LinearExpr, SolveResult};
use prefsched_model::metrics::{l1, normalised_l1};

use super::collector::Collector;
use super::hint::{far_hint, FarHint, SplitMix64};
use super::{Limit, Plan, RoundReport, RoundStart, Run, TieBreak};
use crate::objective::verify_objective;
use crate::{PlanError, ScheduleModel};

/// Share of a round's limit given to stage 1 when [`TieBreak::MaxMin`] is on.
const STAGE1_SHARE: f64 = 0.5;

/// A round's model: the schedule model within the bound, the round's objective, and the L1
/// distance to each plan of Π_b as expressions.
struct RoundModel {
    sm: ScheduleModel,
    objective: LinearExpr,
    to_plans: Vec<LinearExpr>,
}

/// Candidate plans of a round, each with whether it is new to Π_all.
type Candidates = Vec<(Vec<i64>, bool)>;

impl Run<'_> {
    /// Build the model of a round against the plans `best` (Π_b).
    fn round_model(&self, best: &[Plan]) -> Result<RoundModel, PlanError> {
        let mut sm = ScheduleModel::new(self.problem, Some(self.bound));
        let pen = self.terms.add_to(self.problem, &mut sm)?;
        let mut distance = LinearExpr::default();
        let mut to_plans: Vec<LinearExpr> = Vec::with_capacity(best.len());
        for plan in best {
            let mut to_plan = LinearExpr::default();
            for (i, &s0) in plan.starts.iter().enumerate() {
                let v = sm.starts[i];
                let info = &sm.model.vars()[v.index()];
                let reach = (s0 - info.lb).max(info.ub - s0).max(0);
                let d: IntVar = sm.model.new_int(0, reach, format!("d_{i}_{}", plan.round));
                sm.model.add_abs(d, LinearExpr::from(v) - s0);
                to_plan.add_term(1, d);
            }
            // A round's plan differs from every plan already in Π_b: the objective alone can
            // prefer an earlier plan (it is far from the others), which would make the round
            // empty.
            sm.model.add_linear(to_plan.clone(), 1, i64::MAX);
            distance = distance + to_plan.clone();
            to_plans.push(to_plan);
        }
        let res = self.terms.resolution();
        let objective = LinearExpr::from(sm.makespan) * (self.config.a * res) + pen * self.scale
            - distance * (self.config.b * res);
        sm.model.minimize(objective.clone());
        Ok(RoundModel {
            sm,
            objective,
            to_plans,
        })
    }

    /// The round's objective computed on a plan (lower is better).
    fn score(&self, best: &[Plan], starts: &[i64], makespan: i64) -> i64 {
        let d: i64 = best.iter().map(|p| l1(starts, &p.starts)).sum();
        let res = self.terms.resolution();
        res * (self.config.a * makespan - self.config.b * d) + self.penalty(starts)
    }

    /// Run round `round`: solve, collect its plans into `col`, and add its plan to `best`.
    pub(super) fn round(
        &self,
        round: usize,
        best: &mut Vec<Plan>,
        col: &mut Collector,
        rng: &mut SplitMix64,
        tails: &[i64],
        t_opt: i64,
    ) -> Result<RoundReport, PlanError> {
        let config = self.config;
        let mut rm = self.round_model(best)?;
        match config.start {
            RoundStart::Paper => {}
            RoundStart::HintLast => {
                let last = best.last().expect("seed plan");
                rm.sm.hint_starts(&last.starts);
            }
            RoundStart::FarHint => {
                let ctx = FarHint {
                    problem: self.problem,
                    best,
                    seen: &col.seen,
                    bound: self.bound,
                    tails,
                    climb_steps: config.climb_steps,
                };
                let score = |s: &[i64], m: i64| self.score(best, s, m);
                if let Some(starts) = far_hint(&ctx, rng, &score) {
                    rm.sm.hint_starts(&starts);
                }
            }
        }
        let staged = config.tie_break == TieBreak::MaxMin;
        let stage1 = if staged {
            config.round_limit.share(STAGE1_SHARE)
        } else {
            config.round_limit
        };
        let raw = self
            .backend
            .solve(&rm.sm.model, &config.params(stage1, round))?;
        let mut report = RoundReport {
            round,
            status: raw.status,
            objective: raw.objective,
            best_is_new: false,
            plans_new: 0,
            seconds: raw.seconds,
            plans_total: 0,
            best_l1: 0.0,
            stopped: raw.stopped,
        };
        if raw.status.has_solution() {
            let starts = rm.sm.starts_of(&raw.values);
            verify_objective(
                self.backend,
                raw.objective,
                self.score(best, &starts, rm.sm.makespan_of(&starts)),
            )?;
            // Candidates for the round's plan, most preferred first: stage 2's best, its pool
            // (all as good as stage 1's best under the round's objective), stage 1's best,
            // its pool. The first that is new is the round's plan.
            let mut stage1_plans = self.collect(&rm.sm, &raw, starts, round, col)?;
            let mut candidates = Vec::new();
            if staged && !raw.stopped && !config.stopped() {
                candidates =
                    self.tie_break(&mut rm, &raw, stage1, best, round, col, &mut report)?;
            }
            candidates.append(&mut stage1_plans);
            report.plans_new += candidates.iter().filter(|c| c.1).count();
            // The model forbids the plans of Π_b, so the round's plan always joins it; when
            // no candidate is new (an earlier pool held them all) the round counts as empty.
            let (starts, fresh) = candidates
                .iter()
                .find(|c| c.1)
                .unwrap_or(&candidates[0])
                .clone();
            report.best_is_new = fresh;
            let makespan = rm.sm.makespan_of(&starts);
            best.push(Plan {
                starts,
                makespan,
                round,
            });
        }
        report.plans_total = col.all.len();
        report.best_l1 = normalised_l1(
            &best.iter().map(|p| p.starts.clone()).collect::<Vec<_>>(),
            t_opt,
        )
        .mean;
        Ok(report)
    }

    /// A solve's plans into Π_all, its pool (latest first) before its best plan `starts`, and
    /// as candidates: the best first, then the pool.
    fn collect(
        &self,
        sm: &ScheduleModel,
        raw: &SolveResult,
        starts: Vec<i64>,
        round: usize,
        col: &mut Collector,
    ) -> Result<Candidates, PlanError> {
        let mut pool = Vec::new();
        for v in raw.pool.iter().rev() {
            let s = sm.starts_of(v);
            let fresh = col.add(&s, round)?;
            pool.push((s, fresh));
        }
        let fresh = col.add(&starts, round)?;
        let mut out = vec![(starts, fresh)];
        out.append(&mut pool);
        Ok(out)
    }

    /// Stage 2: among plans at least as good under the round's objective as stage 1's best,
    /// the one farthest from its nearest plan of Π_b (ties of the sum objective are common:
    /// |s − a| + |s − b| is flat between a and b). Returns its candidates.
    #[allow(clippy::too_many_arguments, reason = "one round's state, used once")]
    fn tie_break(
        &self,
        rm: &mut RoundModel,
        raw: &SolveResult,
        stage1: Limit,
        best: &[Plan],
        round: usize,
        col: &mut Collector,
        report: &mut RoundReport,
    ) -> Result<Candidates, PlanError> {
        let config = self.config;
        let sm = &mut rm.sm;
        let v1 = raw.objective.unwrap_or(i64::MAX);
        sm.model.add_linear(rm.objective.clone(), i64::MIN, v1);
        let reach = rm
            .to_plans
            .iter()
            .map(|e| sm.model.expr_bounds(e).1)
            .min()
            .unwrap_or(0)
            .max(0);
        // Exactly the minimum (not only a lower bound), so that a time-limited solve
        // reports the true distance of its plan.
        let nearest = sm.model.new_int(0, reach, "nearest_plan_distance");
        sm.model.add_min(nearest, rm.to_plans.clone());
        sm.model.minimize(-LinearExpr::from(nearest));
        sm.model.hint_all(&raw.values);
        let rest = config.round_limit.remaining(stage1, raw.seconds);
        let raw2 = self
            .backend
            .solve(&sm.model, &config.params(rest, round + config.k + 1))?;
        report.seconds += raw2.seconds;
        report.stopped |= raw2.stopped;
        if !raw2.status.has_solution() {
            return Ok(Vec::new());
        }
        let s2 = sm.starts_of(&raw2.values);
        let paper = prefsched_cp::eval(&rm.objective, &raw2.values);
        verify_objective(
            self.backend,
            Some(paper),
            self.score(best, &s2, sm.makespan_of(&s2)),
        )?;
        let min_d = best.iter().map(|p| l1(&s2, &p.starts)).min().unwrap_or(0);
        verify_objective(self.backend, raw2.objective, -min_d)?;
        report.objective = Some(paper);
        self.collect(sm, &raw2, s2, round, col)
    }
}
