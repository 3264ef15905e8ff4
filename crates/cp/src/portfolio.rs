//! A portfolio of the two backends: CP-SAT and Pumpkin race on the cores given, the first proof
//! (optimal, or infeasible) stops the other, and the best solution found by either is kept.
//!
//! - With `workers` = W ≥ 2 and a wall-clock limit (or none), by default
//!   ([`Split::DEFAULT`] = [`Split::Overlap`] of [`OVERLAP`]): CP-SAT with all W workers for the
//!   whole solve and Pumpkin on one more thread for its first quarter second. Pumpkin proves
//!   the small and medium instances in that time (often in milliseconds); where it does not,
//!   CP-SAT has the cores to itself, never restarted, with its second worker's large
//!   neighbourhoods — which a CP-SAT on W − 1 workers lacks at W = 2 (it found worse makespans
//!   at the limit on the largest job shop, and proved the low-density grid up to 5× slower
//!   than the Python reference). Measured in docs/makespan-benchmark.md against the other
//!   splits: [`Split::Shared`] (CP-SAT on W − 1 workers and Pumpkin for the whole solve, the
//!   default until 2026-12-25), [`Split::Oversubscribed`] (Pumpkin beside W workers for the
//!   whole solve), [`Split::HeadStart`] (a race, then CP-SAT restarted alone, hinted).
//!   A stop request from the caller stops both.
//! - Solutions pass between the solvers only at a head start's switch: the CP-SAT C API has
//!   no callback through which a solution could be handed in or out mid-search. The result is
//!   the proven one, else the better objective (CP-SAT's on a tie), with the larger of the
//!   best bounds.
//! - In the race CP-SAT searches with its own strategy (the model's fixed decision strategy is
//!   dropped for it), Pumpkin with the model's: each with what serves it (measured in
//!   docs/makespan-benchmark.md).
//! - **Deterministic limits, one worker, or assumptions: CP-SAT alone** (with its own search,
//!   as in the race): a race's winner depends on timing, so a deterministic solve (same seed,
//!   same plans) never races; one worker means one thread; only CP-SAT returns an infeasible
//!   core of assumptions.

use std::time::{Duration, Instant};

use crate::cpsat::CpSat;
use crate::pumpkin::Pumpkin;
use crate::{Backend, Capabilities, CpError, Model, SolveParams, SolveResult, Status, StopToken};

/// How often the race looks at its two solvers and the caller's stop token.
const POLL: Duration = Duration::from_millis(2);

/// How long Pumpkin races beside CP-SAT in the default split: on the grid and the job shops
/// the proofs Pumpkin wins take under 0.2 s on one core (docs/makespan-benchmark.md); after
/// that a third thread on two cores only slows CP-SAT down (with a one-second overlap
/// t150-low-s1 and t150-low-s2 took 2.6–2.9× as long as CP-SAT alone in the same run).
pub const OVERLAP: Duration = Duration::from_millis(250);

/// How the race shares W workers (the default is [`Split::DEFAULT`]; docs/makespan-benchmark.md
/// has the measurements that chose it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Split {
    /// CP-SAT with W − 1 workers and Pumpkin on one thread for the whole solve.
    Shared,
    /// CP-SAT with W workers and Pumpkin on one more thread (W + 1 threads on W cores).
    Oversubscribed,
    /// CP-SAT with W − 1 workers and Pumpkin race for this long; without a proof by then
    /// Pumpkin stops and CP-SAT goes on with all W workers, hinted with the best solution
    /// either found (the one place a solution passes from one solver to the other).
    HeadStart(Duration),
    /// CP-SAT with W workers for the whole solve and Pumpkin on one more thread for at most
    /// this long: CP-SAT never restarts, and after the overlap it has the cores to itself.
    Overlap(Duration),
}

impl Split {
    /// A head start of one second.
    pub const HEAD: Split = Split::HeadStart(Duration::from_secs(1));
    /// The default: [`Split::Overlap`] of [`OVERLAP`].
    pub const DEFAULT: Split = Split::Overlap(OVERLAP);
}

/// CP-SAT and Pumpkin racing (see the [module documentation](self)).
#[derive(Clone, Debug)]
pub struct Portfolio {
    cpsat: CpSat,
    pumpkin: Pumpkin,
    split: Split,
}

impl Portfolio {
    /// A portfolio over a loaded CP-SAT, with the default split.
    pub fn new(cpsat: CpSat) -> Portfolio {
        Portfolio::with_split(cpsat, Split::DEFAULT)
    }

    /// A portfolio with this split of the workers.
    pub fn with_split(cpsat: CpSat, split: Split) -> Portfolio {
        Portfolio {
            cpsat,
            pumpkin: Pumpkin,
            split,
        }
    }

    /// The model CP-SAT races on: without the model's fixed search strategy (measured: with
    /// its own search CP-SAT proves job shops and the grid faster, docs/makespan-benchmark.md;
    /// Pumpkin keeps the strategy, which serves it); `None`: the model as it is.
    fn for_cpsat(&self, model: &Model) -> Option<Model> {
        model.strategy().map(|_| {
            let mut m = model.clone();
            m.clear_strategy();
            m
        })
    }

    /// Whether a solve with these parameters races (else CP-SAT runs alone).
    pub fn races(model: &Model, params: &SolveParams) -> bool {
        params.deterministic_limit.is_none()
            && params.workers >= 2
            && model.assumptions().is_empty()
    }
}

fn proven(r: &SolveResult) -> bool {
    matches!(r.status, Status::Optimal | Status::Infeasible)
}

/// The result kept of two finished solves (`first` finished first).
fn keep(first: SolveResult, second: SolveResult) -> SolveResult {
    let bound = match (first.bound, second.bound) {
        (Some(a), Some(b)) => Some(a.max(b)),
        (a, b) => a.or(b),
    };
    let mut kept = if proven(&first) {
        first
    } else if proven(&second) {
        second
    } else {
        let (cp, other) = if first.solver == "cpsat" {
            (first, second)
        } else {
            (second, first)
        };
        match (cp.objective, other.objective) {
            (Some(a), Some(b)) if b < a => other,
            (None, Some(_)) => other,
            _ => cp,
        }
    };
    if kept.status == Status::Optimal {
        kept.bound = kept.objective;
    } else if kept.status != Status::Infeasible {
        kept.bound = bound;
    }
    kept
}

impl Backend for Portfolio {
    fn name(&self) -> &'static str {
        "portfolio"
    }

    fn capabilities(&self) -> Capabilities {
        self.cpsat.capabilities()
    }

    fn solve(&self, model: &Model, params: &SolveParams) -> Result<SolveResult, CpError> {
        if !Portfolio::races(model, params) {
            let m = self.for_cpsat(model);
            return self.cpsat.solve(m.as_ref().unwrap_or(model), params);
        }
        let started = Instant::now();
        let w = params.workers;
        let mut kept = match self.split {
            Split::Shared => self.race(model, params, w - 1, params.time_limit, None)?,
            Split::Oversubscribed => self.race(model, params, w, params.time_limit, None)?,
            Split::Overlap(head) => self.race(model, params, w, params.time_limit, Some(head))?,
            Split::HeadStart(head) => {
                let first_limit = params.time_limit.map_or(head, |t| t.min(head));
                let first = self.race(model, params, w - 1, Some(first_limit), None)?;
                let left = params
                    .time_limit
                    .map(|t| t.saturating_sub(started.elapsed()));
                let stopped = params.stop.as_ref().is_some_and(StopToken::is_stopped);
                if proven(&first) || stopped || left.is_some_and(|l| l.is_zero()) {
                    first
                } else {
                    let mut m = self.for_cpsat(model).unwrap_or_else(|| model.clone());
                    if !first.values.is_empty() {
                        m.hint_all(&first.values);
                    }
                    let m = &m;
                    let rest = SolveParams {
                        time_limit: left,
                        ..params.clone()
                    };
                    let second = self.cpsat.solve(m, &rest)?;
                    keep(second, first)
                }
            }
        };
        kept.seconds = started.elapsed().as_secs_f64();
        kept.stopped = params.stop.as_ref().is_some_and(StopToken::is_stopped);
        Ok(kept)
    }
}

impl Portfolio {
    /// CP-SAT with `cp_workers` workers and Pumpkin on one thread, both within `limit`
    /// (Pumpkin within `pumpkin_for` too, where given); the first proof (or the caller's stop)
    /// stops both.
    fn race(
        &self,
        model: &Model,
        params: &SolveParams,
        cp_workers: usize,
        limit: Option<Duration>,
        pumpkin_for: Option<Duration>,
    ) -> Result<SolveResult, CpError> {
        let race = StopToken::new();
        let cp_model = self.for_cpsat(model);
        let cp_model = cp_model.as_ref().unwrap_or(model);
        let cp_params = SolveParams {
            workers: cp_workers.max(1),
            time_limit: limit,
            stop: Some(race.clone()),
            ..params.clone()
        };
        let pk_params = SolveParams {
            workers: 1,
            time_limit: limit.into_iter().chain(pumpkin_for).min(),
            stop: Some(race.clone()),
            ..params.clone()
        };
        let outer = params.stop.clone();
        type Joined = std::thread::Result<Result<SolveResult, CpError>>;
        let done: Vec<Joined> = std::thread::scope(|s| {
            let cp = s.spawn(|| self.cpsat.solve(cp_model, &cp_params));
            let pk = std::thread::Builder::new()
                .stack_size(64 << 20)
                .spawn_scoped(s, || self.pumpkin.solve(model, &pk_params));
            let mut handles = match pk {
                Ok(pk) => vec![Some(cp), Some(pk)],
                // No second thread: CP-SAT alone.
                Err(_) => vec![Some(cp)],
            };
            let mut done = Vec::new();
            while handles.iter().any(Option::is_some) {
                if outer.as_ref().is_some_and(StopToken::is_stopped) {
                    race.stop();
                }
                for h in handles.iter_mut() {
                    if h.as_ref().is_some_and(|h| h.is_finished()) {
                        if let Some(r) = h.take().map(|h| h.join()) {
                            if matches!(&r, Ok(Ok(x)) if proven(x)) {
                                race.stop();
                            }
                            done.push(r);
                        }
                    }
                }
                if handles.iter().any(Option::is_some) {
                    std::thread::sleep(POLL);
                }
            }
            done
        });
        let mut results = done.into_iter().map(|r| {
            r.unwrap_or_else(|_| Err(CpError::InvalidModel("a portfolio solver panicked".into())))
        });
        let first = results
            .next()
            .unwrap_or_else(|| Err(CpError::InvalidModel("the portfolio ran no solver".into())));
        Ok(match (first, results.next()) {
            (first, None) => first?,
            (Ok(a), Some(Ok(b))) => keep(a, b),
            // One backend cannot take the model (Pumpkin's i32 range, say): the other's.
            (Ok(a), Some(Err(_))) | (Err(_), Some(Ok(a))) => a,
            (Err(e), Some(Err(_))) => return Err(e),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn result(
        solver: &'static str,
        status: Status,
        objective: Option<i64>,
        bound: Option<i64>,
    ) -> SolveResult {
        let mut r = SolveResult::empty(status, 0.0);
        r.solver = solver;
        r.objective = objective;
        r.bound = bound;
        r
    }

    #[test]
    fn the_proof_wins_then_the_better_objective_then_cpsat() {
        let cp = result("cpsat", Status::Feasible, Some(10), Some(7));
        let pk = result("pumpkin", Status::Optimal, Some(9), None);
        let k = keep(pk.clone(), cp.clone());
        assert_eq!(
            (k.solver, k.objective, k.bound),
            ("pumpkin", Some(9), Some(9))
        );
        let k = keep(
            cp.clone(),
            result("pumpkin", Status::Feasible, Some(9), None),
        );
        assert_eq!(
            (k.solver, k.objective, k.bound),
            ("pumpkin", Some(9), Some(7))
        );
        let k = keep(
            result("pumpkin", Status::Feasible, Some(10), None),
            cp.clone(),
        );
        assert_eq!((k.solver, k.objective), ("cpsat", Some(10)));
        let k = keep(result("pumpkin", Status::Unknown, None, None), cp);
        assert_eq!(k.solver, "cpsat");
    }
}
