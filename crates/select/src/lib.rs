//! Selection: out of hundreds of plans, a few to show that span what matters to the person.
//!
//! Pipeline ([`select`]): each plan becomes a [`ScheduleGraph`] (tasks labelled by the features
//! of interest, edges = task orderings), WL relabelling turns each graph into a document of
//! tokens ([`wl_document`]), PV-DBOW embeds the documents ([`pv_dbow`]), agglomerative
//! clustering groups the embeddings ([`clusters`], kodama), and one plan per cluster is shown.
//! Baselines: [`Method::TopK`] and [`Method::Random`]. [`coverage`] measures how well a shown
//! set spans preferences the system did not optimise. [`distinguish`] says in words what sets
//! each shown plan apart from the other shown plans. Everything is deterministic for a seed,
//! with any number of threads.
#![deny(missing_docs)]
// All unsafe code is in `doc2vec::kernels` (SIMD), which allows it.
#![deny(unsafe_code)]

mod cluster;
mod coverage;
pub mod describe;
mod doc2vec;
mod graph;
mod wl;

use std::collections::BTreeMap;
use std::str::FromStr;
use std::time::{Duration, Instant};

pub use cluster::{clusters, distance, medoids, members, spread, Linkage};
pub use coverage::{coverage, Coverage, PrefCoverage};
pub use describe::{
    describe_line, describe_plans, distinguish, feature_groups, profiles, Direction, Fact, Group,
    Standing, Stat, DESCRIBE_MEANS,
};
pub use doc2vec::{pv_dbow, pv_dbow_ids, simd_kernel, Doc2VecConfig};
pub use graph::{node_labels, schedule_graph, ScheduleGraph, AGENT_FEATURE};
pub use wl::{wl_document, WlTokens};

use prefsched_model::Problem;

/// Errors of selection.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SelectError {
    /// A feature of interest the tasks do not have.
    #[error("unknown feature of interest {name:?}; the tasks have: {}", known.join(", "))]
    UnknownFeature {
        /// The name asked for.
        name: String,
        /// The features that can be used.
        known: Vec<String>,
    },
    /// A plan that does not fit the problem.
    #[error("plan {index}: {reason}")]
    BadPlan {
        /// Index of the plan.
        index: usize,
        /// What is wrong.
        reason: String,
    },
    /// A setting out of range.
    #[error("{0}")]
    BadSetting(String),
}

/// How to pick the plans to show.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Clusters of the embeddings; representatives chosen farthest-first ([`spread`]) from the
    /// best plan, by distance in the embedding and the [`timing_profile`] side by side; the
    /// default (docs/selection.md says why).
    Cluster,
    /// The paper's recipe: Ward clusters, the medoid of each.
    Paper,
    /// The n lowest-cost plans.
    TopK,
    /// n plans drawn at random (seeded).
    Random,
}

impl Method {
    /// The name [`Method::from_str`] reads.
    pub fn as_str(self) -> &'static str {
        match self {
            Method::Cluster => "cluster",
            Method::Paper => "paper",
            Method::TopK => "topk",
            Method::Random => "random",
        }
    }
}

impl FromStr for Method {
    type Err = SelectError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Ok(match s {
            "cluster" => Method::Cluster,
            "paper" => Method::Paper,
            "topk" => Method::TopK,
            "random" => Method::Random,
            _ => {
                return Err(SelectError::BadSetting(format!(
                    "unknown selection method {s:?}; use cluster, paper, topk or random"
                )))
            }
        })
    }
}

/// Settings of the embedding.
#[derive(Clone, Debug, PartialEq)]
pub struct EmbedConfig {
    /// Features of interest: node labels (`agent` names the task's agent).
    pub features: Vec<String>,
    /// WL iterations.
    pub wl_iterations: usize,
    /// PV-DBOW settings (its seed is the selection's seed).
    pub doc2vec: Doc2VecConfig,
}

impl EmbedConfig {
    /// karateclub's defaults for these features of interest.
    pub fn new(features: Vec<String>) -> EmbedConfig {
        EmbedConfig {
            features,
            wl_iterations: 2,
            doc2vec: Doc2VecConfig::default(),
        }
    }
}

/// Settings of [`select`].
#[derive(Clone, Debug, PartialEq)]
pub struct SelectConfig {
    /// Plans to show.
    pub n: usize,
    /// How to choose them.
    pub method: Method,
    /// Linkage of [`Method::Cluster`] ([`Method::Paper`] always uses Ward).
    pub linkage: Linkage,
    /// [`Method::Cluster`] cuts the tree at `clusters_per_shown × n` clusters and shows the
    /// first n representatives chosen ([`spread`]); [`Method::Paper`] cuts at n.
    pub clusters_per_shown: usize,
    /// Seed of the embedding and of [`Method::Random`].
    pub seed: u64,
    /// The embedding.
    pub embed: EmbedConfig,
}

impl SelectConfig {
    /// The defaults: 20 plans, [`Method::Cluster`] with Ward linkage cut at 40 clusters,
    /// seed 42 (docs/selection.md says why).
    pub fn new(features: Vec<String>) -> SelectConfig {
        SelectConfig {
            n: 20,
            method: Method::Cluster,
            linkage: Linkage::Ward,
            clusters_per_shown: 2,
            seed: 42,
            embed: EmbedConfig::new(features),
        }
    }
}

/// The cost [`Method::TopK`] ranks by, lowest first.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct Cost {
    /// A·t + Σ w·λ of the preferences in force (no diversity term).
    pub cost: i64,
    /// Tie-break: the sum of end times.
    pub tie: i64,
}

/// Seconds spent per stage.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StageTimes {
    /// Building the schedule graphs.
    pub graphs: Duration,
    /// WL relabelling.
    pub wl: Duration,
    /// PV-DBOW training.
    pub embedding: Duration,
    /// Distances and linkage.
    pub clustering: Duration,
    /// Picking the representatives.
    pub choice: Duration,
}

impl StageTimes {
    /// All stages together.
    pub fn total(&self) -> Duration {
        self.graphs + self.wl + self.embedding + self.clustering + self.choice
    }
}

/// One plan chosen to show.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Chosen {
    /// Index into the plans.
    pub plan: usize,
    /// Its group: the index of this plan in [`Selection::chosen`] (None for top-k and random).
    pub cluster: Option<usize>,
    /// Plans it stands for: its cluster, plus the clusters without a shown plan nearest to it
    /// (1 for top-k and random).
    pub cluster_size: usize,
}

/// The result of [`select`].
#[derive(Clone, Debug, PartialEq)]
pub struct Selection {
    /// The plans to show, in order of choice.
    pub chosen: Vec<Chosen>,
    /// For each plan, the index in `chosen` of the shown plan that stands for it, when the
    /// method clusters.
    pub assignment: Option<Vec<usize>>,
    /// Stage timings.
    pub times: StageTimes,
}

/// The graph2vec embedding of each plan (start times per task, problem order).
pub fn embed(
    problem: &Problem,
    plans: &[Vec<i64>],
    cfg: &EmbedConfig,
    seed: u64,
    times: &mut StageTimes,
) -> Result<Vec<Vec<f32>>, SelectError> {
    for (index, p) in plans.iter().enumerate() {
        if p.len() != problem.tasks.len() {
            return Err(SelectError::BadPlan {
                index,
                reason: format!("{} start times for {} tasks", p.len(), problem.tasks.len()),
            });
        }
    }
    let t = Instant::now();
    let labels = node_labels(problem, &cfg.features)?;
    let graphs: Vec<ScheduleGraph> = plans
        .iter()
        .map(|s| schedule_graph(problem, &labels, s))
        .collect();
    times.graphs = t.elapsed();
    let t = Instant::now();
    let mut wl = WlTokens::default();
    let docs: Vec<Vec<u32>> = graphs
        .iter()
        .map(|g| wl.document(g, cfg.wl_iterations))
        .collect();
    times.wl = t.elapsed();
    let t = Instant::now();
    let d2v = Doc2VecConfig {
        seed,
        ..cfg.doc2vec.clone()
    };
    let vectors = pv_dbow_ids(&docs, &d2v)?;
    times.embedding = t.elapsed();
    Ok(vectors)
}

/// Choose `cfg.n` of `plans` to show. `costs[i]` ranks plan i for [`Method::TopK`].
pub fn select(
    problem: &Problem,
    plans: &[Vec<i64>],
    costs: &[Cost],
    cfg: &SelectConfig,
) -> Result<Selection, SelectError> {
    if cfg.n == 0 {
        return Err(SelectError::BadSetting("n must be at least 1".into()));
    }
    if costs.len() != plans.len() {
        return Err(SelectError::BadSetting(format!(
            "{} costs for {} plans",
            costs.len(),
            plans.len()
        )));
    }
    let mut times = StageTimes::default();
    let single = |plan| Chosen {
        plan,
        cluster: None,
        cluster_size: 1,
    };
    match cfg.method {
        Method::TopK => {
            let t = Instant::now();
            let mut order: Vec<usize> = (0..plans.len()).collect();
            order.sort_by_key(|&i| (costs[i], i));
            times.choice = t.elapsed();
            Ok(Selection {
                chosen: order.into_iter().take(cfg.n).map(single).collect(),
                assignment: None,
                times,
            })
        }
        Method::Random => {
            let t = Instant::now();
            let chosen = random_subset(plans.len(), cfg.n, cfg.seed);
            times.choice = t.elapsed();
            Ok(Selection {
                chosen: chosen.into_iter().map(single).collect(),
                assignment: None,
                times,
            })
        }
        Method::Cluster | Method::Paper => {
            let points = embed(problem, plans, &cfg.embed, cfg.seed, &mut times)?;
            let t = Instant::now();
            let (linkage, cut) = match cfg.method {
                Method::Paper => (Linkage::Ward, cfg.n),
                _ => (
                    cfg.linkage,
                    cfg.n.saturating_mul(cfg.clusters_per_shown.max(1)),
                ),
            };
            let fine = clusters(&points, cut, linkage);
            times.clustering = t.elapsed();
            let t = Instant::now();
            let groups = members(&fine);
            let picks: Vec<usize> = match cfg.method {
                Method::Paper => medoids(&points, &groups),
                _ => {
                    let profile = timing_profile(problem, plans, &cfg.embed.features);
                    spread(&side_by_side(&points, &profile), &groups, best_plan(costs))
                        .into_iter()
                        .take(cfg.n)
                        .map(|(plan, _)| plan)
                        .collect()
                }
            };
            let assignment = attach(&points, &groups, &fine, &picks);
            times.choice = t.elapsed();
            let sizes = members(&assignment);
            Ok(Selection {
                chosen: picks
                    .iter()
                    .enumerate()
                    .map(|(k, &plan)| Chosen {
                        plan,
                        cluster: Some(k),
                        cluster_size: sizes.get(k).map_or(0, Vec::len),
                    })
                    .collect(),
                assignment: Some(assignment),
                times,
            })
        }
    }
}

/// Which shown plan stands for each plan: a cluster holding a shown plan goes to it; a cluster
/// without one goes, whole, to the shown plan nearest to its medoid.
fn attach(
    points: &[Vec<f32>],
    groups: &[Vec<usize>],
    fine: &[usize],
    picks: &[usize],
) -> Vec<usize> {
    let mut owner: Vec<Option<usize>> = vec![None; groups.len()];
    for (k, &p) in picks.iter().enumerate() {
        owner[fine[p]].get_or_insert(k);
    }
    let med = medoids(points, groups);
    for (c, o) in owner.iter_mut().enumerate() {
        if o.is_none() {
            *o = (0..picks.len()).min_by(|&a, &b| {
                distance(&points[med[c]], &points[picks[a]])
                    .total_cmp(&distance(&points[med[c]], &points[picks[b]]))
            });
        }
    }
    fine.iter().map(|&c| owner[c].unwrap_or(0)).collect()
}

/// The lowest-cost plan (ties: lower [`Cost::tie`], then the earlier plan).
pub fn best_plan(costs: &[Cost]) -> Option<usize> {
    (0..costs.len()).min_by_key(|&i| (costs[i], i))
}

/// `n` distinct indices of `0..len` drawn uniformly for `seed` (all of them when `len ≤ n`),
/// in order of drawing.
pub fn random_subset(len: usize, n: usize, seed: u64) -> Vec<usize> {
    let mut rng = doc2vec::Rng::new(&[seed, 0x5e1ec7]);
    let mut idx: Vec<usize> = (0..len).collect();
    let take = n.min(len);
    for i in 0..take {
        let j = i + (rng.next_u64() % (len - i) as u64) as usize;
        idx.swap(i, j);
    }
    idx.truncate(take);
    idx
}

/// What sets a group of plans apart, in feature order: for each feature of interest, its
/// values ordered by their mean start time over the group's plans, e.g.
/// `assembly: red < green < blue < orange; low_stock: false < true`. Plans of one round often
/// share it; [`distinguish`] tells shown plans apart.
pub fn feature_order(
    problem: &Problem,
    plans: &[Vec<i64>],
    group: &[usize],
    features: &[String],
) -> String {
    let mut parts = Vec::new();
    for f in features {
        let mut sums: BTreeMap<&str, (i64, i64)> = BTreeMap::new();
        let values = graph::feature_values(problem, f);
        for &p in group {
            for (i, v) in values.iter().enumerate() {
                if let Some(v) = v {
                    let e = sums.entry(v.as_str()).or_default();
                    e.0 += plans[p][i];
                    e.1 += 1;
                }
            }
        }
        let mut vals: Vec<(f64, &str)> = sums
            .into_iter()
            .map(|(v, (s, c))| (s as f64 / c as f64, v))
            .collect();
        vals.sort_by(|a, b| a.0.total_cmp(&b.0).then_with(|| a.1.cmp(b.1)));
        let names: Vec<&str> = vals.into_iter().map(|(_, v)| v).collect();
        parts.push(format!("{f}: {}", names.join(" < ")));
    }
    parts.join("; ")
}

/// Two descriptions of the same plans side by side, each scaled to a root-mean-square norm of
/// 1 so that neither dominates the distances.
pub fn side_by_side(a: &[Vec<f32>], b: &[Vec<f32>]) -> Vec<Vec<f32>> {
    let rms = |v: &[Vec<f32>]| -> f32 {
        let total: f32 = v.iter().map(|x| x.iter().map(|y| y * y).sum::<f32>()).sum();
        (total / v.len().max(1) as f32).sqrt().max(1e-12)
    };
    let (ra, rb) = (rms(a), rms(b));
    a.iter()
        .zip(b)
        .map(|(x, y)| {
            x.iter()
                .map(|v| v / ra)
                .chain(y.iter().map(|v| v / rb))
                .collect()
        })
        .collect()
}

/// When each feature group happens in each plan: for every value of every feature of interest,
/// the group's first start, mean start and last end; each dimension standardised over the plans
/// (mean 0, standard deviation 1; constant dimensions become 0). Distances in this space say
/// how differently two plans place the groups the person cares about.
pub fn timing_profile(problem: &Problem, plans: &[Vec<i64>], features: &[String]) -> Vec<Vec<f32>> {
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for f in features {
        let mut by_value: BTreeMap<String, Vec<usize>> = BTreeMap::new();
        for (i, v) in graph::feature_values(problem, f).into_iter().enumerate() {
            if let Some(v) = v {
                by_value.entry(v).or_default().push(i);
            }
        }
        groups.extend(by_value.into_values());
    }
    let raw: Vec<Vec<f64>> = plans
        .iter()
        .map(|s| {
            groups
                .iter()
                .flat_map(|g| {
                    let first = g.iter().map(|&i| s[i]).min().unwrap_or(0) as f64;
                    let mean = g.iter().map(|&i| s[i]).sum::<i64>() as f64 / g.len().max(1) as f64;
                    let last = g
                        .iter()
                        .map(|&i| s[i] + problem.tasks[i].duration)
                        .max()
                        .unwrap_or(0) as f64;
                    [first, mean, last]
                })
                .collect()
        })
        .collect();
    let dims = groups.len() * 3;
    let n = raw.len().max(1) as f64;
    let mut out = vec![vec![0f32; dims]; raw.len()];
    for d in 0..dims {
        let mean = raw.iter().map(|r| r[d]).sum::<f64>() / n;
        let sd = (raw.iter().map(|r| (r[d] - mean).powi(2)).sum::<f64>() / n).sqrt();
        if sd > 0.0 {
            for (o, r) in out.iter_mut().zip(&raw) {
                o[d] = ((r[d] - mean) / sd) as f32;
            }
        }
    }
    out
}

/// Sum of end times of a plan: [`Cost::tie`].
pub fn end_sum(problem: &Problem, starts: &[i64]) -> i64 {
    starts
        .iter()
        .zip(&problem.tasks)
        .map(|(s, t)| s + t.duration)
        .sum()
}
