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

use std::collections::HashMap;

use rayon::prelude::*;

use crate::SelectError;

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

/// A small, fast, splittable random stream (SplitMix64).
#[derive(Clone, Debug)]
pub(crate) struct Rng(u64);

impl Rng {
    pub(crate) fn new(parts: &[u64]) -> Rng {
        let mut r = Rng(0x2545_f491_4f6c_dd1d);
        for &p in parts {
            r.0 ^= p;
            r.next_u64();
        }
        r
    }

    pub(crate) fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub(crate) fn next_f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// The vocabulary: kept tokens, their counts and sampling tables.
struct Vocab {
    /// Documents as token ids (tokens under `min_count` removed).
    docs: Vec<Vec<u32>>,
    /// Keep probability × 2³² per token (down-sampling).
    keep: Vec<u64>,
    /// Walker alias table over count^0.75 (keep threshold × 2³², alias), for negative
    /// sampling in O(1).
    alias: Vec<(u32, u32)>,
    /// σ(x) for x in (−MAX_EXP, MAX_EXP), [`SIGMOID_TABLE`] steps (gensim's EXP_TABLE).
    sigmoid: Vec<f32>,
}

impl Vocab {
    fn new(raw: &[Vec<u32>], cfg: &Doc2VecConfig) -> Vocab {
        let mut counts: Vec<u64> = Vec::new();
        for &t in raw.iter().flatten() {
            let t = t as usize;
            if t >= counts.len() {
                counts.resize(t + 1, 0);
            }
            counts[t] += 1;
        }
        // Renumber the kept tokens by falling count, ties in order of first appearance (as
        // gensim's sorted vocabulary; it also keeps the busiest output rows together in memory).
        let mut first: Vec<u32> = Vec::new();
        let mut seen = vec![false; counts.len()];
        for &t in raw.iter().flatten() {
            if counts[t as usize] >= cfg.min_count as u64 && !seen[t as usize] {
                seen[t as usize] = true;
                first.push(t);
            }
        }
        first.sort_by_key(|&t| std::cmp::Reverse(counts[t as usize]));
        let mut new_id = vec![u32::MAX; counts.len()];
        let kept_counts: Vec<u64> = first.iter().map(|&t| counts[t as usize]).collect();
        for (i, &t) in first.iter().enumerate() {
            new_id[t as usize] = i as u32;
        }
        let docs = raw
            .iter()
            .map(|doc| {
                doc.iter()
                    .map(|&t| new_id[t as usize])
                    .filter(|&t| t != u32::MAX)
                    .collect()
            })
            .collect();
        let total: u64 = kept_counts.iter().sum();
        let threshold = cfg.sample * total as f64;
        let keep = kept_counts
            .iter()
            .map(|&c| {
                let p = if cfg.sample <= 0.0 {
                    1.0
                } else {
                    let c = c as f64;
                    ((c / threshold).sqrt() + 1.0) * (threshold / c)
                };
                (p.min(1.0) * 4_294_967_296.0) as u64
            })
            .collect();
        let weights: Vec<f64> = kept_counts.iter().map(|&c| (c as f64).powf(0.75)).collect();
        Vocab {
            docs,
            keep,
            alias: alias_table(&weights),
            sigmoid: (0..SIGMOID_TABLE)
                .map(|i| {
                    let x = (i as f64 / SIGMOID_TABLE as f64 * 2.0 - 1.0) * f64::from(MAX_EXP);
                    (1.0 / (1.0 + (-x).exp())) as f32
                })
                .collect(),
        }
    }

    fn len(&self) -> usize {
        self.keep.len()
    }

    #[inline(always)]
    fn sigmoid(&self, f: f32) -> f32 {
        let i = ((f + MAX_EXP) * (SIGMOID_TABLE as f32 / MAX_EXP / 2.0)) as usize;
        self.sigmoid[i.min(SIGMOID_TABLE - 1)]
    }

    #[inline(always)]
    fn negative(&self, rng: &mut Rng) -> u32 {
        let r = rng.next_u64();
        let i = ((r >> 32) * self.alias.len() as u64) >> 32;
        let (p, other) = self.alias[i as usize];
        if (r as u32) < p {
            i as u32
        } else {
            other
        }
    }
}

/// Walker's alias table: entry i keeps i with probability p_i, else gives its alias.
fn alias_table(weights: &[f64]) -> Vec<(u32, u32)> {
    let n = weights.len();
    let total: f64 = weights.iter().sum();
    let mut scaled: Vec<f64> = weights.iter().map(|w| w * n as f64 / total).collect();
    let mut table = vec![(1.0f64, 0u32); n];
    let (mut small, mut large): (Vec<usize>, Vec<usize>) = (0..n).partition(|&i| scaled[i] < 1.0);
    while let (Some(s), Some(&l)) = (small.pop(), large.last()) {
        table[s] = (scaled[s], l as u32);
        scaled[l] -= 1.0 - scaled[s];
        if scaled[l] < 1.0 {
            large.pop();
            small.push(l);
        }
    }
    for i in large.into_iter().chain(small) {
        table[i] = (1.0, i as u32);
    }
    // A full entry has itself as alias, so the threshold's last 1/2³² does not matter.
    table
        .into_iter()
        .map(|(p, a)| ((p.clamp(0.0, 1.0) * 4_294_967_295.0) as u32, a))
        .collect()
}

/// Where training reads and writes the output weights.
trait Rows {
    /// The row index of `word` in [`Rows::data`].
    fn slot_of(&mut self, word: u32) -> usize;
    /// The rows.
    fn data(&mut self) -> &mut [f32];
}

/// The output weights themselves (one shard: plain serial SGD, as gensim with one worker).
struct Direct<'a>(&'a mut [f32]);

impl Rows for Direct<'_> {
    #[inline(always)]
    fn slot_of(&mut self, word: u32) -> usize {
        word as usize
    }
    #[inline(always)]
    fn data(&mut self) -> &mut [f32] {
        self.0
    }
}

impl Rows for Overlay<'_> {
    #[inline(always)]
    fn slot_of(&mut self, word: u32) -> usize {
        Overlay::slot_of(self, word)
    }
    #[inline(always)]
    fn data(&mut self) -> &mut [f32] {
        &mut self.rows
    }
}

/// A shard's private view of the output weights: rows copied on first touch.
struct Overlay<'a> {
    base: &'a [f32],
    dim: usize,
    slot: Vec<u32>,
    touched: Vec<u32>,
    rows: Vec<f32>,
}

impl<'a> Overlay<'a> {
    fn new(base: &'a [f32], dim: usize) -> Overlay<'a> {
        Overlay {
            base,
            dim,
            slot: vec![u32::MAX; base.len() / dim],
            touched: Vec::new(),
            rows: Vec::new(),
        }
    }

    /// Where `word`'s row lives in `rows` (copied from the base on first touch).
    #[inline(always)]
    fn slot_of(&mut self, word: u32) -> usize {
        let dim = self.dim;
        let mut s = self.slot[word as usize] as usize;
        if s == u32::MAX as usize {
            s = self.touched.len();
            self.slot[word as usize] = s as u32;
            self.touched.push(word);
            let w = word as usize * dim;
            self.rows.extend_from_slice(&self.base[w..w + dim]);
        }
        s
    }

    /// The changes made: (word, new row − old row), in order of first touch.
    fn into_delta(self) -> (Vec<u32>, Vec<f32>) {
        let dim = self.dim;
        let mut rows = self.rows;
        for (s, &w) in self.touched.iter().enumerate() {
            let orig = &self.base[w as usize * dim..(w as usize + 1) * dim];
            for (r, o) in rows[s * dim..(s + 1) * dim].iter_mut().zip(orig) {
                *r -= o;
            }
        }
        (self.touched, rows)
    }
}

const MAX_EXP: f32 = 6.0;
const SIGMOID_TABLE: usize = 1000;

/// Dot product in 32 independent lanes (four registers of eight), so that the additions do not
/// wait on each other; the lanes are then added pairwise in a fixed tree. [`dot_avx2`] does
/// exactly these operations with AVX2 + FMA, so both give the same bits.
#[inline(always)]
fn dot(a: &[f32], b: &[f32]) -> f32 {
    const L: usize = 32;
    let mut lanes = [0f32; L];
    let (ca, cb) = (a.chunks_exact(L), b.chunks_exact(L));
    let tail = tail_dot(ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..L {
            lanes[k] = x[k].mul_add(y[k], lanes[k]);
        }
    }
    let mut half = L;
    while half > 1 {
        half /= 2;
        for k in 0..half {
            lanes[k] += lanes[k + half];
        }
    }
    lanes[0] + tail
}

#[inline(always)]
fn tail_dot(a: &[f32], b: &[f32]) -> f32 {
    a.iter().zip(b).fold(0.0, |acc, (x, y)| x.mul_add(*y, acc))
}

/// [`dot`] with AVX2 + FMA intrinsics.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
unsafe fn dot_avx2(a: &[f32], b: &[f32]) -> f32 {
    use std::arch::x86_64::*;
    let n = a.len().min(b.len());
    let blocks = n / 32;
    // SAFETY: every load reads 8 floats at offset i + 8 ≤ 32·blocks ≤ n of both slices.
    unsafe {
        let mut acc = [_mm256_setzero_ps(); 4];
        for c in 0..blocks {
            for (r, acc) in acc.iter_mut().enumerate() {
                let i = c * 32 + r * 8;
                *acc = _mm256_fmadd_ps(
                    _mm256_loadu_ps(a.as_ptr().add(i)),
                    _mm256_loadu_ps(b.as_ptr().add(i)),
                    *acc,
                );
            }
        }
        let s = _mm256_add_ps(_mm256_add_ps(acc[0], acc[2]), _mm256_add_ps(acc[1], acc[3]));
        let q = _mm_add_ps(_mm256_castps256_ps128(s), _mm256_extractf128_ps(s, 1));
        let h = _mm_add_ps(q, _mm_movehl_ps(q, q));
        let t = _mm_add_ss(h, _mm_shuffle_ps(h, h, 1));
        _mm_cvtss_f32(t) + tail_dot(&a[blocks * 32..n], &b[blocks * 32..n])
    }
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
    if documents.is_empty() {
        return Ok(Vec::new());
    }
    if cfg.dimensions == 0 || cfg.shards == 0 || cfg.batch_docs == 0 {
        return Err(SelectError::BadSetting(
            "dimensions, shards and batch_docs must be positive".into(),
        ));
    }
    let vocab = Vocab::new(documents, cfg);
    let dim = cfg.dimensions;
    let n = documents.len();
    // Document vectors start uniform in (−1/d, 1/d) (gensim's initialisation).
    let mut docvecs: Vec<f32> = Vec::with_capacity(n * dim);
    for d in 0..n {
        let mut rng = Rng::new(&[cfg.seed, u64::MAX, d as u64]);
        docvecs.extend((0..dim).map(|_| (rng.next_f32() * 2.0 - 1.0) / dim as f32));
    }
    if vocab.len() == 0 {
        return Ok(docvecs.chunks(dim).map(<[f32]>::to_vec).collect());
    }
    let mut syn1 = vec![0f32; vocab.len() * dim];
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(cfg.threads)
        .build()
        .map_err(|e| SelectError::BadSetting(format!("thread pool: {e}")))?;
    let batch = cfg.shards * cfg.batch_docs;
    let trainer = Trainer {
        vocab: &vocab,
        cfg,
        docs: n,
    };
    if cfg.shards == 1 {
        let mut rows = Direct(&mut syn1);
        let mut work = vec![0f32; dim];
        for epoch in 0..cfg.epochs {
            for (d, dv) in docvecs.chunks_mut(dim).enumerate() {
                trainer.train(epoch, d, dv, &mut rows, &mut work);
            }
        }
        return Ok(docvecs.chunks(dim).map(<[f32]>::to_vec).collect());
    }
    pool.install(|| {
        for epoch in 0..cfg.epochs {
            for (b, vecs) in docvecs.chunks_mut(batch * dim).enumerate() {
                let first = b * batch;
                let syn1_ref = &syn1;
                let deltas: Vec<(Vec<u32>, Vec<f32>)> = vecs
                    .par_chunks_mut(cfg.batch_docs * dim)
                    .enumerate()
                    .map(|(s, shard_vecs)| {
                        let mut ov = Overlay::new(syn1_ref, dim);
                        let mut work = vec![0f32; dim];
                        for (k, dv) in shard_vecs.chunks_mut(dim).enumerate() {
                            let d = first + s * cfg.batch_docs + k;
                            trainer.train(epoch, d, dv, &mut ov, &mut work);
                        }
                        ov.into_delta()
                    })
                    .collect();
                for (touched, delta) in &deltas {
                    for (s, &w) in touched.iter().enumerate() {
                        let row = &mut syn1[w as usize * dim..(w as usize + 1) * dim];
                        for (r, d) in row.iter_mut().zip(&delta[s * dim..(s + 1) * dim]) {
                            *r += d;
                        }
                    }
                }
            }
        }
    });
    Ok(docvecs.chunks(dim).map(<[f32]>::to_vec).collect())
}

/// What every document's training step shares: the vocabulary and the settings.
struct Trainer<'a> {
    vocab: &'a Vocab,
    cfg: &'a Doc2VecConfig,
    /// Documents per epoch.
    docs: usize,
}

impl Trainer<'_> {
    /// Train document `d` in `epoch`: the AVX2 + FMA build of [`Trainer::train_with`] where
    /// the CPU has them, else the portable build. Both do the same operations in the same
    /// order with fused multiply-adds (`mul_add`, done in software where the CPU has no FMA),
    /// so they give the same bits.
    fn train(
        &self,
        epoch: usize,
        d: usize,
        dv: &mut [f32],
        rows: &mut impl Rows,
        work: &mut [f32],
    ) {
        #[cfg(target_arch = "x86_64")]
        {
            if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
                // SAFETY: the CPU supports AVX2 and FMA (checked just above).
                unsafe { self.train_avx2(epoch, d, dv, rows, work) };
                return;
            }
        }
        self.train_with(epoch, d, dv, rows, work, dot, |_| {});
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn train_avx2(
        &self,
        epoch: usize,
        d: usize,
        dv: &mut [f32],
        rows: &mut impl Rows,
        work: &mut [f32],
    ) {
        // SAFETY: this function only runs where AVX2 and FMA are available.
        let fast = |a: &[f32], b: &[f32]| unsafe { dot_avx2(a, b) };
        let fetch = |row: &[f32]| {
            use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
            for line in row.chunks(16) {
                // SAFETY: prefetching a valid address has no effect on memory.
                _mm_prefetch::<_MM_HINT_T0>(line.as_ptr().cast());
            }
        };
        self.train_with(epoch, d, dv, rows, work, fast, fetch);
    }

    /// One pass of PV-DBOW over document `d`: its own random stream (seed, epoch, document)
    /// and the learning rate decayed linearly over all epochs.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn train_with(
        &self,
        epoch: usize,
        d: usize,
        dv: &mut [f32],
        ov: &mut impl Rows,
        work: &mut [f32],
        dot: impl Fn(&[f32], &[f32]) -> f32,
        prefetch: impl Fn(&[f32]),
    ) {
        let (vocab, cfg) = (self.vocab, self.cfg);
        let doc = &vocab.docs[d];
        let negative = cfg.negative;
        let mut rng = Rng::new(&[cfg.seed, epoch as u64, d as u64]);
        let rng = &mut rng;
        let progress = (epoch * self.docs + d) as f32 / (cfg.epochs * self.docs).max(1) as f32;
        let alpha = cfg.alpha - (cfg.alpha - cfg.min_alpha) * progress;
        // Draw everything random first (same order as a token-by-token loop: the keep draw, then
        // the negatives), so the rows can be fetched ahead of their use.
        let mut plan: Vec<(usize, f32)> = Vec::with_capacity(doc.len() * (negative + 1));
        let mut ends: Vec<usize> = Vec::with_capacity(doc.len());
        for &word in doc {
            if vocab.keep[word as usize] < (rng.next_u64() >> 32) {
                continue;
            }
            plan.push((ov.slot_of(word), 1.0));
            for _ in 0..negative {
                let t = vocab.negative(rng);
                if t != word {
                    plan.push((ov.slot_of(t), 0.0));
                }
            }
            ends.push(plan.len());
        }
        let dim = work.len();
        let rows = ov.data();
        let mut from = 0;
        for &to in &ends {
            // Fetch the rows of the token after next while this one trains.
            let ahead = (negative + 1) * 2;
            for &(slot, _) in plan
                .get((to + ahead / 2).min(plan.len())..(to + ahead).min(plan.len()))
                .unwrap_or(&[])
            {
                prefetch(&rows[slot * dim..(slot + 1) * dim]);
            }
            work.fill(0.0);
            for &(slot, label) in &plan[from..to] {
                let row = &mut rows[slot * dim..(slot + 1) * dim];
                let f = dot(dv, row);
                if f <= -MAX_EXP || f >= MAX_EXP {
                    continue;
                }
                let g = (label - vocab.sigmoid(f)) * alpha;
                for ((w, r), d) in work.iter_mut().zip(row.iter_mut()).zip(dv.iter()) {
                    *w = g.mul_add(*r, *w);
                    *r = g.mul_add(*d, *r);
                }
            }
            for (d, w) in dv.iter_mut().zip(work.iter()) {
                *d += w;
            }
            from = to;
        }
    }
}
