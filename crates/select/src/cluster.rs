//! Agglomerative clustering of embeddings (kodama) and the choice of one plan per cluster.

use std::str::FromStr;

use crate::SelectError;

/// The linkage of the agglomerative clustering.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Linkage {
    /// Ward's minimum variance (the paper's default).
    Ward,
    /// Average distance between members (UPGMA).
    Average,
    /// Largest distance between members.
    Complete,
    /// Smallest distance between members.
    Single,
}

impl Linkage {
    fn method(self) -> kodama::Method {
        match self {
            Linkage::Ward => kodama::Method::Ward,
            Linkage::Average => kodama::Method::Average,
            Linkage::Complete => kodama::Method::Complete,
            Linkage::Single => kodama::Method::Single,
        }
    }
}

impl FromStr for Linkage {
    type Err = SelectError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Ok(match s {
            "ward" => Linkage::Ward,
            "average" => Linkage::Average,
            "complete" => Linkage::Complete,
            "single" => Linkage::Single,
            _ => {
                return Err(SelectError::BadSetting(format!(
                    "unknown linkage {s:?}; use ward, average, complete or single"
                )))
            }
        })
    }
}

/// Euclidean distance (squares summed in 16 f32 lanes in a fixed order, so that it vectorises
/// and gives the same bits everywhere; the lanes are added in f64).
pub fn distance(a: &[f32], b: &[f32]) -> f64 {
    const L: usize = 16;
    let mut lanes = [0f32; L];
    let (ca, cb) = (a.chunks_exact(L), b.chunks_exact(L));
    let mut tail = 0.0f64;
    for (x, y) in ca.remainder().iter().zip(cb.remainder()) {
        let d = f64::from(*x) - f64::from(*y);
        tail += d * d;
    }
    for (x, y) in ca.zip(cb) {
        for k in 0..L {
            let d = x[k] - y[k];
            lanes[k] += d * d;
        }
    }
    (lanes.iter().map(|&l| f64::from(l)).sum::<f64>() + tail).sqrt()
}

/// Cluster `points` into at most `k` clusters; returns each point's cluster, clusters numbered
/// 0.. in order of their first member.
pub fn clusters(points: &[Vec<f32>], k: usize, linkage: Linkage) -> Vec<usize> {
    let n = points.len();
    if n == 0 {
        return Vec::new();
    }
    let k = k.clamp(1, n);
    let mut condensed = Vec::with_capacity(n * (n - 1) / 2);
    for i in 0..n {
        for j in i + 1..n {
            condensed.push(distance(&points[i], &points[j]));
        }
    }
    let dendrogram = kodama::linkage(&mut condensed, n, linkage.method());
    // Union-find over the first n − k merges (the steps are in order of dissimilarity).
    let mut parent: Vec<usize> = (0..2 * n).collect();
    fn find(parent: &mut [usize], mut x: usize) -> usize {
        while parent[x] != x {
            parent[x] = parent[parent[x]];
            x = parent[x];
        }
        x
    }
    for (i, step) in dendrogram.steps().iter().take(n - k).enumerate() {
        let a = find(&mut parent, step.cluster1);
        let b = find(&mut parent, step.cluster2);
        parent[a] = n + i;
        parent[b] = n + i;
    }
    let mut ids: Vec<Option<usize>> = vec![None; 2 * n];
    let mut next = 0;
    (0..n)
        .map(|i| {
            let r = find(&mut parent, i);
            *ids[r].get_or_insert_with(|| {
                next += 1;
                next - 1
            })
        })
        .collect()
}

/// Members of each cluster, in point order.
pub fn members(assignment: &[usize]) -> Vec<Vec<usize>> {
    let k = assignment.iter().max().map_or(0, |m| m + 1);
    let mut out = vec![Vec::new(); k];
    for (i, &c) in assignment.iter().enumerate() {
        out[c].push(i);
    }
    out
}

/// The medoid of each cluster: the member with the least total distance to the others (the
/// paper's representative); ties to the earlier plan.
pub fn medoids(points: &[Vec<f32>], groups: &[Vec<usize>]) -> Vec<usize> {
    groups
        .iter()
        .map(|g| {
            let cost = |i: usize| {
                g.iter()
                    .map(|&j| distance(&points[i], &points[j]))
                    .sum::<f64>()
            };
            let mut best = (f64::INFINITY, g[0]);
            for &i in g {
                let c = cost(i);
                if c < best.0 {
                    best = (c, i);
                }
            }
            best.1
        })
        .collect()
}

/// One representative per cluster, each chosen for what it adds to the set: start from `first`
/// (e.g. the best plan under the preferences in force) or, without one, from the plan farthest
/// from the mean of all plans; then, repeatedly, among the clusters without a representative,
/// take the member farthest from every representative chosen so far (max-min distance), until
/// every cluster has one. Returned in order of choice, as (plan, cluster).
pub fn spread(
    points: &[Vec<f32>],
    groups: &[Vec<usize>],
    first: Option<usize>,
) -> Vec<(usize, usize)> {
    let n = points.len();
    if n == 0 || groups.is_empty() {
        return Vec::new();
    }
    let dim = points[0].len();
    let mut mean = vec![0f32; dim];
    for p in points {
        for (m, x) in mean.iter_mut().zip(p) {
            *m += x / n as f32;
        }
    }
    let mut cluster_of = vec![0; n];
    for (c, g) in groups.iter().enumerate() {
        for &i in g {
            cluster_of[i] = c;
        }
    }
    // Distance of every plan to its nearest representative (to the mean before the first).
    let mut near: Vec<f64> = points.iter().map(|p| distance(p, &mean)).collect();
    let mut done = vec![false; groups.len()];
    let mut chosen = Vec::with_capacity(groups.len());
    for step in 0..groups.len() {
        let mut best: Option<(f64, usize)> = None;
        for i in 0..n {
            if !done[cluster_of[i]] && best.is_none_or(|(d, _)| near[i] > d) {
                best = Some((near[i], i));
            }
        }
        let pick = match (step, first) {
            (0, Some(f)) if f < n => f,
            _ => match best {
                Some((_, p)) => p,
                None => break,
            },
        };
        done[cluster_of[pick]] = true;
        chosen.push((pick, cluster_of[pick]));
        for i in 0..n {
            near[i] = near[i].min(distance(&points[i], &points[pick]));
        }
    }
    chosen
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pts(xs: &[(f32, f32)]) -> Vec<Vec<f32>> {
        xs.iter().map(|&(x, y)| vec![x, y]).collect()
    }

    #[test]
    fn ward_separates_well_apart_groups() {
        let p = pts(&[
            (0., 0.),
            (10., 10.),
            (0.1, 0.),
            (10., 10.2),
            (0., 0.2),
            (-20., 5.),
        ]);
        let a = clusters(&p, 3, Linkage::Ward);
        assert_eq!(a, vec![0, 1, 0, 1, 0, 2]);
        assert_eq!(members(&a), vec![vec![0, 2, 4], vec![1, 3], vec![5]]);
        let one = clusters(&p, 1, Linkage::Average);
        assert!(one.iter().all(|&c| c == 0));
        let all = clusters(&p, 99, Linkage::Single);
        assert_eq!(all, vec![0, 1, 2, 3, 4, 5]);
    }

    #[test]
    fn medoid_is_central_and_spread_is_extreme() {
        let p = pts(&[
            (0., 0.),
            (1., 0.),
            (2., 0.),
            (10., 0.),
            (11., 0.),
            (12., 0.),
        ]);
        let g = vec![vec![0, 1, 2], vec![3, 4, 5]];
        assert_eq!(medoids(&p, &g), vec![1, 4]);
        let s = spread(&p, &g, None);
        assert_eq!(s.len(), 2);
        // The two picks are the two ends of the line.
        let mut picks: Vec<usize> = s.iter().map(|x| x.0).collect();
        picks.sort();
        assert_eq!(picks, vec![0, 5]);
    }
}
