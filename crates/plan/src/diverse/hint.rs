//! Warm starts of the rounds ([`super::RoundStart::FarHint`]): earlier plans justified right
//! and left, randomised list schedules and hill climbing on their priorities.

use std::collections::HashSet;

use prefsched_model::Problem;

use super::Plan;
use crate::schedule_model::{list_schedule, makespan};

/// What [`far_hint`] needs to know of the run.
pub(super) struct FarHint<'a> {
    pub(super) problem: &'a Problem,
    pub(super) best: &'a [Plan],
    pub(super) seen: &'a HashSet<Vec<i64>>,
    pub(super) bound: i64,
    pub(super) tails: &'a [i64],
    pub(super) climb_steps: usize,
}

/// How a priority vector becomes a schedule.
#[derive(Clone, Copy)]
enum Decode {
    Forward,
    BackwardLeft,
    BackwardRight,
}

/// A new feasible plan that scores well under the round's objective `score` (lower is better):
/// the best of the earlier round-best plans justified right and left, and randomised list
/// schedules, then improved by hill climbing on list-scheduling priorities. Deterministic for
/// the generator's state.
pub(super) fn far_hint(
    ctx: &FarHint,
    rng: &mut SplitMix64,
    score: &dyn Fn(&[i64], i64) -> i64,
) -> Option<Vec<i64>> {
    let p = ctx.problem;
    let n = p.tasks.len();
    let eval = |starts: &[i64]| -> Option<i64> {
        let m = makespan(p, starts);
        (m <= ctx.bound && !ctx.seen.contains(starts)).then(|| score(starts, m))
    };
    let decode = |keys: &[u64], mode: Decode| match mode {
        Decode::Forward => list_schedule(p, keys, false, None),
        Decode::BackwardLeft => list_schedule(p, keys, true, None),
        Decode::BackwardRight => list_schedule(p, keys, true, Some(ctx.bound)),
    };
    let mut best: Option<(i64, Vec<i64>)> = None;
    let offer = |starts: Vec<i64>, best: &mut Option<(i64, Vec<i64>)>| {
        if let Some(sc) = eval(&starts) {
            if best.as_ref().is_none_or(|(b, _)| sc < *b) {
                *best = Some((sc, starts));
            }
        }
    };
    // Earlier round-best plans shifted right to the bound and back left, keeping each agent's
    // order: always feasible, usually new.
    for plan in ctx.best {
        let right = justify(p, &plan.starts, ctx.bound, true);
        offer(justify(p, &right, ctx.bound, false), &mut best);
        offer(right, &mut best);
    }
    // Random priorities: the task's tail (critical-path rule, so schedules stay near the bound
    // on dense instances) times a random factor whose spread cycles from small to large.
    let mut keyed: Option<(i64, Vec<u64>, Decode)> = None;
    for k in 0..LIST_SCHEDULES {
        let spread = NOISE[(k / 3) % NOISE.len()];
        let keys: Vec<u64> = ctx
            .tails
            .iter()
            .map(|&t| {
                let u = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
                ((t as f64 + 1.0) * (1.0 + spread * u) * 1e6) as u64
            })
            .collect();
        let mode = [Decode::Forward, Decode::BackwardLeft, Decode::BackwardRight][k % 3];
        let starts = decode(&keys, mode);
        if let Some(sc) = eval(&starts) {
            if keyed.as_ref().is_none_or(|(b, _, _)| sc < *b) {
                keyed = Some((sc, keys, mode));
            }
        }
        offer(starts, &mut best);
    }
    // Hill climbing on the best priorities: swap two tasks' priorities or redraw one; keep
    // changes that do not make the score worse.
    if let Some((mut cur, mut keys, mode)) = keyed {
        for _ in 0..ctx.climb_steps {
            let i = (rng.next_u64() % n as u64) as usize;
            let j = (rng.next_u64() % n as u64) as usize;
            let old = (keys[i], keys[j]);
            if rng.next_u64().is_multiple_of(2) {
                keys.swap(i, j);
            } else {
                keys[i] = rng.next_u64() >> 8;
            }
            match eval(&decode(&keys, mode)) {
                Some(sc) if sc <= cur => cur = sc,
                _ => (keys[i], keys[j]) = old,
            }
        }
        let starts = decode(&keys, mode);
        let right = justify(p, &starts, ctx.bound, true);
        offer(justify(p, &right, ctx.bound, false), &mut best);
        offer(right, &mut best);
        offer(starts, &mut best);
    }
    best.map(|(_, s)| s)
}

/// Randomised list schedules tried per round by [`RoundStart::FarHint`].
const LIST_SCHEDULES: usize = 256;
/// Spreads of the random factor on list-scheduling priorities.
const NOISE: [f64; 6] = [0.05, 0.2, 0.5, 1.0, 3.0, 30.0];

/// The same agent orders and precedences as `starts`, every task as early as possible
/// (`right = false`) or as late as possible with all ends ≤ `bound` (`right = true`).
pub fn justify(problem: &Problem, starts: &[i64], bound: i64, right: bool) -> Vec<i64> {
    let n = problem.tasks.len();
    let mut edges: Vec<(usize, usize)> = problem.precedences.clone();
    for agent in 0..problem.agents.len() {
        let mut mine = problem.tasks_of_agent(agent);
        mine.sort_by_key(|&i| (starts[i], i));
        edges.extend(mine.windows(2).map(|w| (w[0], w[1])));
    }
    let mut succ = vec![Vec::new(); n];
    let mut pred = vec![Vec::new(); n];
    let mut indeg = vec![0usize; n];
    for &(a, b) in &edges {
        succ[a].push(b);
        pred[b].push(a);
        indeg[b] += 1;
    }
    let mut order = Vec::with_capacity(n);
    let mut stack: Vec<usize> = (0..n).filter(|&i| indeg[i] == 0).collect();
    while let Some(i) = stack.pop() {
        order.push(i);
        for &j in &succ[i] {
            indeg[j] -= 1;
            if indeg[j] == 0 {
                stack.push(j);
            }
        }
    }
    if order.len() < n {
        return starts.to_vec(); // not a valid schedule; leave it as it is
    }
    let d = |i: usize| problem.tasks[i].duration;
    let mut out = vec![0i64; n];
    if right {
        for &i in order.iter().rev() {
            let end = succ[i]
                .iter()
                .map(|&j| out[j])
                .min()
                .unwrap_or(bound)
                .min(bound);
            out[i] = end - d(i);
        }
    } else {
        for &i in &order {
            out[i] = pred[i].iter().map(|&p| out[p] + d(p)).max().unwrap_or(0);
        }
    }
    out
}

/// A tiny, stable pseudo-random generator (SplitMix64): same seed, same numbers, on every
/// platform and crate version.
#[derive(Clone, Debug)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    /// The next number.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix_is_stable() {
        let mut r = SplitMix64(0);
        assert_eq!(r.next_u64(), 0xe220_a839_7b1d_cdaf);
    }
}
