//! Precedence-graph algorithms: topological order, cycles, transitive reduction and closure,
//! and the makespan lower bound.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use crate::problem::Problem;

/// A fixed-size set of small integers.
#[derive(Debug, Clone)]
pub(crate) struct BitSet {
    words: Vec<u64>,
}

impl BitSet {
    pub(crate) fn new(len: usize) -> BitSet {
        BitSet {
            words: vec![0; len.div_ceil(64)],
        }
    }

    pub(crate) fn insert(&mut self, i: usize) {
        self.words[i / 64] |= 1 << (i % 64);
    }

    pub(crate) fn contains(&self, i: usize) -> bool {
        self.words[i / 64] & (1 << (i % 64)) != 0
    }

    pub(crate) fn union_with(&mut self, other: &BitSet) {
        for (w, o) in self.words.iter_mut().zip(&other.words) {
            *w |= o;
        }
    }
}

/// A directed graph over nodes `0..n`, with deduplicated successor and predecessor lists.
struct Digraph {
    succ: Vec<Vec<usize>>,
    pred: Vec<Vec<usize>>,
}

impl Digraph {
    fn new(node_count: usize, edges: &[(usize, usize)]) -> Digraph {
        let mut succ = vec![Vec::new(); node_count];
        let mut pred = vec![Vec::new(); node_count];
        for &(a, b) in edges {
            succ[a].push(b);
            pred[b].push(a);
        }
        for list in succ.iter_mut().chain(pred.iter_mut()) {
            list.sort_unstable();
            list.dedup();
        }
        Digraph { succ, pred }
    }

    fn len(&self) -> usize {
        self.succ.len()
    }

    /// Kahn's algorithm, smallest ready node first. The order is complete iff the graph is acyclic.
    fn kahn(&self) -> Vec<usize> {
        let mut indegree: Vec<usize> = self.pred.iter().map(Vec::len).collect();
        let mut ready: BinaryHeap<Reverse<usize>> = (0..self.len())
            .filter(|&v| indegree[v] == 0)
            .map(Reverse)
            .collect();
        let mut order = Vec::with_capacity(self.len());
        while let Some(Reverse(v)) = ready.pop() {
            order.push(v);
            for &w in &self.succ[v] {
                indegree[w] -= 1;
                if indegree[w] == 0 {
                    ready.push(Reverse(w));
                }
            }
        }
        order
    }

    /// A cycle among the nodes missing from an incomplete Kahn order.
    ///
    /// Every such node has a predecessor that is also missing, so walking predecessors
    /// from one of them must revisit a node.
    fn find_cycle(&self, order: &[usize]) -> Vec<usize> {
        let mut placed = BitSet::new(self.len());
        order.iter().for_each(|&v| placed.insert(v));
        let Some(start) = (0..self.len()).find(|&v| !placed.contains(v)) else {
            return Vec::new();
        };
        let mut position = vec![usize::MAX; self.len()];
        let mut walk = Vec::new();
        let mut v = start;
        while position[v] == usize::MAX {
            position[v] = walk.len();
            walk.push(v);
            v = *self.pred[v]
                .iter()
                .find(|&&p| !placed.contains(p))
                .expect("a node left out by Kahn's algorithm has a left-out predecessor");
        }
        let mut cycle = walk.split_off(position[v]);
        cycle.reverse();
        // Rotate so the cycle starts at its smallest node, for stable messages.
        let min_at = (0..cycle.len()).min_by_key(|&i| cycle[i]).unwrap_or(0);
        cycle.rotate_left(min_at);
        cycle
    }

    fn sort(&self) -> Result<Vec<usize>, Vec<usize>> {
        let order = self.kahn();
        if order.len() == self.len() {
            Ok(order)
        } else {
            Err(self.find_cycle(&order))
        }
    }

    /// For each node, the set of nodes reachable from it by a non-empty path.
    fn descendants(&self, order: &[usize]) -> Vec<BitSet> {
        let mut desc = vec![BitSet::new(self.len()); self.len()];
        for &v in order.iter().rev() {
            let mut set = BitSet::new(self.len());
            for &w in &self.succ[v] {
                set.insert(w);
                set.union_with(&desc[w]);
            }
            desc[v] = set;
        }
        desc
    }
}

/// A topological order of nodes `0..node_count` under `edges` (smallest ready node first).
///
/// Returns `Err(cycle)` if the graph has a cycle: the nodes of one cycle in order, each with an
/// edge to the next and the last with an edge to the first. Edges must be in range.
pub fn topological_sort(
    node_count: usize,
    edges: &[(usize, usize)],
) -> Result<Vec<usize>, Vec<usize>> {
    Digraph::new(node_count, edges).sort()
}

/// The transitive reduction of a DAG: the smallest edge set with the same reachability,
/// sorted and deduplicated. Returns `Err(cycle)` as [`topological_sort`] does.
///
/// Runs in O(n + m·n/64) time with bitset reachability.
pub fn transitive_reduction(
    node_count: usize,
    edges: &[(usize, usize)],
) -> Result<Vec<(usize, usize)>, Vec<usize>> {
    if edges.is_empty() {
        // Nothing to reduce (and no n² bits of reachability to build for it).
        return Ok(Vec::new());
    }
    let graph = Digraph::new(node_count, edges);
    let order = graph.sort()?;
    let desc = graph.descendants(&order);
    let mut rank = vec![0; node_count];
    for (i, &v) in order.iter().enumerate() {
        rank[v] = i;
    }
    let mut reduced = Vec::new();
    for (v, succ) in graph.succ.iter().enumerate() {
        // A successor is redundant iff it is reachable from another successor; such a
        // successor comes earlier in the topological order.
        let mut succ = succ.clone();
        succ.sort_unstable_by_key(|&w| rank[w]);
        let mut covered = BitSet::new(node_count);
        for w in succ {
            if !covered.contains(w) {
                reduced.push((v, w));
                covered.union_with(&desc[w]);
            }
        }
    }
    reduced.sort_unstable();
    Ok(reduced)
}

/// The transitive closure of a DAG: every pair (a, b) with a path from a to b, sorted.
/// Returns `Err(cycle)` as [`topological_sort`] does.
pub fn transitive_closure(
    node_count: usize,
    edges: &[(usize, usize)],
) -> Result<Vec<(usize, usize)>, Vec<usize>> {
    if edges.is_empty() {
        // No pairs (and no n² bits of reachability to build for them).
        return Ok(Vec::new());
    }
    let graph = Digraph::new(node_count, edges);
    let order = graph.sort()?;
    let desc = graph.descendants(&order);
    Ok((0..node_count)
        .flat_map(|a| {
            let set = &desc[a];
            (0..node_count)
                .filter(move |&b| set.contains(b))
                .map(move |b| (a, b))
        })
        .collect())
}

/// A topological order of tasks (exists since validation rejects cycles).
///
/// Among ready tasks the smallest index comes first. If a hand-built problem has a cycle,
/// the tasks on or after it are left out.
pub fn topological_order(problem: &Problem) -> Vec<usize> {
    Digraph::new(problem.tasks.len(), &problem.precedences).kahn()
}

/// The earliest each task can end in any plan: its longest chain of predecessors (with their
/// durations) and its own duration. A deadline before it cannot be kept.
pub fn earliest_finishes(problem: &Problem) -> Vec<i64> {
    let graph = Digraph::new(problem.tasks.len(), &problem.precedences);
    let mut finish = vec![0_i64; problem.tasks.len()];
    for v in graph.kahn() {
        let ready = graph.pred[v].iter().map(|&p| finish[p]).max().unwrap_or(0);
        finish[v] = ready + problem.tasks[v].duration;
    }
    finish
}

/// A lower bound on the makespan: max(critical path length over precedences incl. durations,
/// largest total duration of one agent).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LowerBound {
    /// Longest chain of precedences, summing the durations of its tasks.
    pub critical_path: i64,
    /// Largest total duration of the tasks of one agent.
    pub agent_load: i64,
}

impl LowerBound {
    /// The bound itself: the larger of the two parts.
    pub fn value(&self) -> i64 {
        self.critical_path.max(self.agent_load)
    }
}

/// Computes the [`LowerBound`] of a problem.
pub fn lower_bound(problem: &Problem) -> LowerBound {
    let finish = earliest_finishes(problem);
    let mut load = vec![0_i64; problem.agents.len()];
    for task in &problem.tasks {
        load[task.agent] += task.duration;
    }
    LowerBound {
        critical_path: finish.into_iter().max().unwrap_or(0),
        agent_load: load.into_iter().max().unwrap_or(0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::{Agent, AgentKind, Task};
    use proptest::prelude::*;

    /// Reachability by Floyd–Warshall, independent of the bitset code.
    fn naive_closure(n: usize, edges: &[(usize, usize)]) -> Vec<(usize, usize)> {
        let mut r = vec![vec![false; n]; n];
        for &(a, b) in edges {
            r[a][b] = true;
        }
        for k in 0..n {
            for i in 0..n {
                for j in 0..n {
                    if r[i][k] && r[k][j] {
                        r[i][j] = true;
                    }
                }
            }
        }
        (0..n)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .filter(|&(i, j)| r[i][j])
            .collect()
    }

    #[test]
    fn reduction_removes_implied_edges() {
        let edges = [(0, 1), (1, 2), (0, 2), (2, 3), (0, 3), (0, 1)];
        assert_eq!(
            transitive_reduction(4, &edges),
            Ok(vec![(0, 1), (1, 2), (2, 3)])
        );
        assert_eq!(
            transitive_closure(4, &edges),
            Ok(vec![(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)])
        );
    }

    #[test]
    fn diamond_keeps_both_branches() {
        let edges = [(0, 1), (0, 2), (1, 3), (2, 3), (0, 3)];
        assert_eq!(
            transitive_reduction(4, &edges),
            Ok(vec![(0, 1), (0, 2), (1, 3), (2, 3)])
        );
    }

    #[test]
    fn cycles_are_found() {
        assert_eq!(
            topological_sort(5, &[(0, 1), (3, 2), (2, 4), (4, 3)]),
            Err(vec![2, 4, 3])
        );
        assert_eq!(topological_sort(2, &[(1, 1)]), Err(vec![1]));
        assert_eq!(transitive_reduction(2, &[(0, 1), (1, 0)]), Err(vec![0, 1]));
        assert_eq!(topological_sort(3, &[(2, 0), (1, 0)]), Ok(vec![1, 2, 0]));
    }

    fn problem(durations: &[(usize, i64)], precedences: Vec<(usize, usize)>) -> Problem {
        Problem {
            name: "p".into(),
            agents: (0..2)
                .map(|i| Agent {
                    id: format!("a{i}"),
                    kind: AgentKind::Robot,
                })
                .collect(),
            tasks: durations
                .iter()
                .enumerate()
                .map(|(i, &(agent, duration))| Task {
                    id: format!("t{i}"),
                    agent,
                    duration,
                    features: Default::default(),
                })
                .collect(),
            htn: None,
            precedence_count_full: precedences.len(),
            precedences,
            vocabulary: Default::default(),
        }
    }

    #[test]
    fn lower_bound_parts() {
        // Chain t0 -> t1 -> t3 is 2 + 3 + 4 = 9; agent 1 has 3 + 8 = 11.
        let p = problem(&[(0, 2), (1, 3), (1, 8), (0, 4)], vec![(0, 1), (1, 3)]);
        let lb = lower_bound(&p);
        assert_eq!(
            lb,
            LowerBound {
                critical_path: 9,
                agent_load: 11
            }
        );
        assert_eq!(lb.value(), 11);
        let p = problem(&[(0, 20), (1, 3)], vec![(0, 1)]);
        assert_eq!(lower_bound(&p).value(), 23);
        assert_eq!(lower_bound(&problem(&[], vec![])).value(), 0);
    }

    #[test]
    fn topological_order_respects_precedences() {
        let p = problem(&[(0, 1); 4], vec![(3, 0), (2, 1), (0, 1)]);
        assert_eq!(topological_order(&p), vec![2, 3, 0, 1]);
    }

    #[test]
    fn reduction_scales_to_thousands_of_tasks() {
        // 3000 nodes, 30000 forward edges inside a window, deterministic pseudo-random.
        let n = 3000;
        let mut state = 12345_u64;
        let mut next = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 33) as usize
        };
        let edges: Vec<(usize, usize)> = (0..30_000)
            .map(|_| {
                let a = next() % (n - 1);
                (a, (a + 1 + next() % 60).min(n - 1))
            })
            .collect();
        let started = std::time::Instant::now();
        let reduced = transitive_reduction(n, &edges).unwrap();
        assert!(
            started.elapsed().as_secs_f64() < 5.0,
            "{:?}",
            started.elapsed()
        );
        assert!(!reduced.is_empty() && reduced.len() < edges.len());
    }

    fn dag() -> impl Strategy<Value = (usize, Vec<(usize, usize)>)> {
        (2usize..14).prop_flat_map(|n| {
            // Forward edges a -> b with a < b.
            let edge = (0..n - 1, 0..n).prop_map(move |(a, k)| (a, a + 1 + k % (n - 1 - a)));
            (Just(n), proptest::collection::vec(edge, 0..40))
        })
    }

    proptest! {
        #[test]
        fn reduction_is_minimal_and_preserves_reachability((n, edges) in dag()) {
            let reduced = transitive_reduction(n, &edges).unwrap();
            let full = naive_closure(n, &edges);
            prop_assert_eq!(naive_closure(n, &reduced), full.clone());
            prop_assert_eq!(transitive_closure(n, &edges).unwrap(), full);
            for (i, edge) in reduced.iter().enumerate() {
                prop_assert!(edges.contains(edge));
                let mut without = reduced.clone();
                without.remove(i);
                prop_assert!(!naive_closure(n, &without).contains(edge));
            }
        }

        #[test]
        fn sort_is_topological((n, edges) in dag()) {
            let order = topological_sort(n, &edges).unwrap();
            let mut pos = vec![usize::MAX; n];
            for (i, &v) in order.iter().enumerate() {
                pos[v] = i;
            }
            prop_assert!(pos.iter().all(|&p| p < n));
            prop_assert!(edges.iter().all(|&(a, b)| pos[a] < pos[b]));
        }

        #[test]
        fn reported_cycles_are_cycles((n, mut edges) in dag(), back in (0usize..14, 0usize..14)) {
            let (a, b) = (back.0 % n, back.1 % n);
            edges.push((a.max(b), a.min(b)));
            let cyclic = naive_closure(n, &edges).iter().any(|&(a, b)| a == b);
            match topological_sort(n, &edges) {
                Err(cycle) => {
                    prop_assert!(!cycle.is_empty());
                    for i in 0..cycle.len() {
                        let next = cycle[(i + 1) % cycle.len()];
                        prop_assert!(edges.contains(&(cycle[i], next)));
                    }
                }
                Ok(_) => prop_assert!(!cyclic),
            }
        }
    }
}
