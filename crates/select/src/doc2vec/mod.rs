//! PV-DBOW document embedding with negative sampling (Le & Mikolov's distributed bag of
//! words, as gensim's `Doc2Vec(dm=0)` trains it): each document vector is trained to predict
//! the document's tokens against `negative` tokens drawn from the unigram distribution raised
//! to 0.75; frequent tokens are down-sampled (gensim's `sample` formula); the learning rate
//! decays linearly from `alpha` to `min_alpha` over all epochs.
//!
//! **Deterministic with threads.** gensim trains Hogwild-style, so two runs with several workers
//! differ. Here every document draws its random numbers from its own stream (seed, epoch,
//! document), and the default (`shards = 1`) is plain serial SGD — the same algorithm as gensim
//! with one worker, and its embeddings agree with gensim's as closely as two gensim runs agree
//! with each other (tests/oracle.rs). With `shards > 1` an epoch walks the documents in batches
//! of `shards × batch_docs`; the shards of a batch train in parallel against the output weights
//! as they were at the start of the batch, each in a private overlay, and their changes are
//! added back in shard order. Either way the result depends on the seed and the settings, never
//! on the number of threads or their timing. Sharding trades quality for speed (stale output
//! weights; measured in docs/selection.md), so it is opt-in.
//!
//! **Speed without changing the numbers.** The training step has a portable build and AVX2 +
//! FMA and AVX-512 builds that do the same operations in the same order and give the same bits
//! (a test checks): random draws without data-dependent branches, output rows on cache-line
//! boundaries, and for 32, 64 and 128 dimensions the document vector kept in registers with a
//! token's dot products taken together (docs/selection-bench.md). `PREFSCHED_SIMD=avx2` or
//! `=portable` caps the instruction set, for benchmarks.
//!
//! Modules: `vocab` (counts, down-sampling, negatives, random streams), `training` (epochs and
//! the per-document step), `kernels` (the SIMD builds; all of the crate's `unsafe` code).

use std::collections::HashMap;

use crate::SelectError;

#[allow(
    unsafe_code,
    reason = "the SIMD kernels: every unsafe block of the crate is in this module"
)]
mod kernels;
#[cfg(test)]
mod tests;
mod training;
mod vocab;

use kernels::Kernel;
use training::train;
pub(crate) use vocab::Rng;

/// Settings of [`pv_dbow`]; the defaults are karateclub's Graph2Vec defaults.
#[derive(Clone, Debug, PartialEq)]
pub struct Doc2VecConfig {
    /// Embedding dimensions.
    pub dimensions: usize,
    /// Passes over the documents.
    pub epochs: usize,
    /// Tokens seen fewer times over all documents are dropped.
    pub min_count: usize,
    /// Initial learning rate.
    pub alpha: f32,
    /// Final learning rate.
    pub min_alpha: f32,
    /// Negative samples per token.
    pub negative: usize,
    /// Down-sampling threshold of frequent tokens (0 = off).
    pub sample: f64,
    /// Random seed.
    pub seed: u64,
    /// Worker threads for `shards > 1` (0 = all cores); never changes the result.
    pub threads: usize,
    /// Documents trained in parallel per batch; 1 = serial SGD (changes the result, unlike
    /// `threads`).
    pub shards: usize,
    /// Documents per shard and batch.
    pub batch_docs: usize,
}

impl Default for Doc2VecConfig {
    fn default() -> Self {
        Doc2VecConfig {
            dimensions: 128,
            epochs: 10,
            min_count: 5,
            alpha: 0.025,
            min_alpha: 0.0001,
            negative: 5,
            sample: 0.0001,
            seed: 42,
            threads: 1,
            shards: 1,
            batch_docs: 64,
        }
    }
}

/// The instruction set [`pv_dbow`] trains with on this machine: the best the CPU has, capped
/// by the environment variable `PREFSCHED_SIMD` (`portable` or `avx2`).
pub fn simd_kernel() -> &'static str {
    Kernel::best().name()
}

/// Embed each document of tokens; one vector of `cfg.dimensions` per document, in order.
pub fn pv_dbow(
    documents: &[Vec<String>],
    cfg: &Doc2VecConfig,
) -> Result<Vec<Vec<f32>>, SelectError> {
    let mut ids: HashMap<&str, u32> = HashMap::new();
    let docs: Vec<Vec<u32>> = documents
        .iter()
        .map(|d| {
            d.iter()
                .map(|t| {
                    let next = ids.len() as u32;
                    *ids.entry(t.as_str()).or_insert(next)
                })
                .collect()
        })
        .collect();
    pv_dbow_ids(&docs, cfg)
}

/// [`pv_dbow`] over documents of token ids (any `u32` per distinct token).
pub fn pv_dbow_ids(
    documents: &[Vec<u32>],
    cfg: &Doc2VecConfig,
) -> Result<Vec<Vec<f32>>, SelectError> {
    train(documents, cfg, Kernel::best())
}
