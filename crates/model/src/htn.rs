//! Decomposition of an HTN into precedence pairs.
//!
//! For a sequential node, every leaf of child k precedes every leaf of child k+1; parallel nodes
//! add no pairs. Transitivity gives the pairs between non-consecutive children.

use crate::problem::HtnNode;

/// All precedence pairs of the HTN decomposition, (before, after) task indices, sorted:
/// for each sequential node and consecutive children k, k+1, leaves(k) × leaves(k+1).
///
/// This is the set counted by [`crate::Problem::precedence_count_full`] (together with the
/// explicit pairs). It can be quadratic in the number of leaves.
pub fn htn_precedences(root: &HtnNode) -> Vec<(usize, usize)> {
    let mut pairs = Vec::new();
    visit_sequential(root, &mut |children| {
        for window in children.windows(2) {
            let after = window[1].leaves();
            for a in window[0].leaves() {
                pairs.extend(after.iter().map(|&b| (a, b)));
            }
        }
    });
    pairs.sort_unstable();
    pairs.dedup();
    pairs
}

/// The number of pairs [`htn_precedences`] returns (for an HTN where each task occurs once),
/// computed without listing them.
pub(crate) fn htn_pair_count(root: &HtnNode) -> usize {
    let mut count = 0;
    visit_sequential(root, &mut |children| {
        for window in children.windows(2) {
            count += leaf_count(&window[0]) * leaf_count(&window[1]);
        }
    });
    count
}

/// A subset of the HTN pairs with the same transitive closure: for consecutive children k, k+1
/// of a sequential node, only the last leaves of k times the first leaves of k+1.
///
/// Every leaf of a subtree reaches one of its last leaves and is reached from one of its first
/// leaves through the subtree's own pairs, so nothing is lost.
pub(crate) fn htn_spanning_pairs(root: &HtnNode) -> Vec<(usize, usize)> {
    let mut pairs = Vec::new();
    visit_sequential(root, &mut |children| {
        for window in children.windows(2) {
            let after = boundary(&window[1], Side::First);
            for a in boundary(&window[0], Side::Last) {
                pairs.extend(after.iter().map(|&b| (a, b)));
            }
        }
    });
    pairs
}

/// Calls `f` with the children of every sequential node.
fn visit_sequential(node: &HtnNode, f: &mut impl FnMut(&[HtnNode])) {
    if let HtnNode::Sequential { children, .. } = node {
        f(children);
    }
    for child in node.children() {
        visit_sequential(child, f);
    }
}

fn leaf_count(node: &HtnNode) -> usize {
    match node {
        HtnNode::Task(_) => 1,
        _ => node.children().iter().map(leaf_count).sum(),
    }
}

#[derive(Clone, Copy)]
enum Side {
    First,
    Last,
}

/// The leaves that can start first (or finish last) in a subtree.
fn boundary(node: &HtnNode, side: Side) -> Vec<usize> {
    match node {
        HtnNode::Task(t) => vec![*t],
        HtnNode::Sequential { children, .. } => {
            let end = match side {
                Side::First => children.first(),
                Side::Last => children.last(),
            };
            end.map(|c| boundary(c, side)).unwrap_or_default()
        }
        HtnNode::Parallel { children, .. } => {
            children.iter().flat_map(|c| boundary(c, side)).collect()
        }
    }
}

/// Answers "is (a, b) an HTN pair?" without listing the pairs.
pub(crate) struct HtnPairIndex<'a> {
    root: &'a HtnNode,
    /// For each task, the child indices from the root down to its leaf.
    paths: Vec<Option<Vec<usize>>>,
}

impl<'a> HtnPairIndex<'a> {
    pub(crate) fn new(root: &'a HtnNode, task_count: usize) -> HtnPairIndex<'a> {
        fn walk(node: &HtnNode, path: &mut Vec<usize>, paths: &mut [Option<Vec<usize>>]) {
            match node {
                HtnNode::Task(t) => {
                    if let Some(slot) = paths.get_mut(*t) {
                        slot.get_or_insert_with(|| path.clone());
                    }
                }
                _ => {
                    for (i, child) in node.children().iter().enumerate() {
                        path.push(i);
                        walk(child, path, paths);
                        path.pop();
                    }
                }
            }
        }
        let mut paths = vec![None; task_count];
        walk(root, &mut Vec::new(), &mut paths);
        HtnPairIndex { root, paths }
    }

    /// Whether (a, b) is a pair of the decomposition: their lowest common ancestor is
    /// sequential and b lies in the child right after a's.
    pub(crate) fn contains(&self, a: usize, b: usize) -> bool {
        let (Some(Some(pa)), Some(Some(pb))) = (self.paths.get(a), self.paths.get(b)) else {
            return false;
        };
        let common = pa.iter().zip(pb).take_while(|(x, y)| x == y).count();
        if common == pa.len() || common == pb.len() {
            return false;
        }
        let mut lca = self.root;
        for &i in &pa[..common] {
            lca = &lca.children()[i];
        }
        matches!(lca, HtnNode::Sequential { .. }) && pb[common] == pa[common] + 1
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::graph::transitive_closure;
    use proptest::prelude::*;

    fn seq(children: Vec<HtnNode>) -> HtnNode {
        HtnNode::Sequential {
            name: None,
            children,
        }
    }

    fn par(children: Vec<HtnNode>) -> HtnNode {
        HtnNode::Parallel {
            name: None,
            children,
        }
    }

    fn leaf(t: usize) -> HtnNode {
        HtnNode::Task(t)
    }

    #[test]
    fn sequential_of_parallels() {
        // (0 | 1) ; 2 ; (3 | (4 ; 5))
        let htn = seq(vec![
            par(vec![leaf(0), leaf(1)]),
            leaf(2),
            par(vec![leaf(3), seq(vec![leaf(4), leaf(5)])]),
        ]);
        assert_eq!(
            htn_precedences(&htn),
            vec![(0, 2), (1, 2), (2, 3), (2, 4), (2, 5), (4, 5)]
        );
        assert_eq!(htn_pair_count(&htn), 6);
        let mut spanning = htn_spanning_pairs(&htn);
        spanning.sort_unstable();
        assert_eq!(spanning, vec![(0, 2), (1, 2), (2, 3), (2, 4), (4, 5)]);
        let index = HtnPairIndex::new(&htn, 6);
        assert!(index.contains(0, 2));
        assert!(index.contains(2, 5));
        assert!(!index.contains(0, 3), "non-consecutive children");
        assert!(!index.contains(2, 0), "wrong direction");
        assert!(!index.contains(3, 4), "parallel siblings");
        assert!(!index.contains(0, 6), "out of range");
    }

    #[test]
    fn parallel_root_has_no_pairs() {
        let htn = par(vec![leaf(0), leaf(1), leaf(2)]);
        assert!(htn_precedences(&htn).is_empty());
        assert_eq!(htn_pair_count(&htn), 0);
    }

    /// A random HTN over the tasks 0..n, each used once.
    fn htn_strategy() -> impl Strategy<Value = HtnNode> {
        let tree = (0..1usize)
            .prop_map(HtnNode::Task)
            .prop_recursive(4, 24, 4, |inner| {
                (any::<bool>(), proptest::collection::vec(inner, 1..4)).prop_map(
                    |(sequential, children)| {
                        if sequential {
                            seq(children)
                        } else {
                            par(children)
                        }
                    },
                )
            });
        tree.prop_map(|mut t| {
            fn renumber(node: &mut HtnNode, next: &mut usize) {
                match node {
                    HtnNode::Task(t) => {
                        *t = *next;
                        *next += 1;
                    }
                    HtnNode::Sequential { children, .. } | HtnNode::Parallel { children, .. } => {
                        children.iter_mut().for_each(|c| renumber(c, next))
                    }
                }
            }
            renumber(&mut t, &mut 0);
            t
        })
    }

    proptest! {
        #[test]
        fn counting_membership_and_spanning_agree(htn in htn_strategy()) {
            let n = htn.leaves().len();
            let full = htn_precedences(&htn);
            prop_assert_eq!(htn_pair_count(&htn), full.len());
            let index = HtnPairIndex::new(&htn, n);
            for a in 0..n {
                for b in 0..n {
                    prop_assert_eq!(index.contains(a, b), full.binary_search(&(a, b)).is_ok());
                }
            }
            let spanning = htn_spanning_pairs(&htn);
            prop_assert_eq!(transitive_closure(n, &spanning), transitive_closure(n, &full));
        }
    }
}
