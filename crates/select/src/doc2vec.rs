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

    /// Jump over `n` draws.
    #[inline(always)]
    pub(crate) fn skip(&mut self, n: u64) {
        self.0 = self.0.wrapping_add(n.wrapping_mul(0x9e37_79b9_7f4a_7c15));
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
        std::hint::select_unpredictable((r as u32) < p, i as u32, other)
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
/// Most rows of one token (the word and its negatives) whose dot products are taken together.
const MAX_BATCH: usize = 8;

/// Whether no row occurs twice among one token's rows.
#[inline(always)]
fn distinct(token: &[(usize, f32)]) -> bool {
    token
        .iter()
        .enumerate()
        .all(|(i, a)| token[..i].iter().all(|b| b.0 != a.0))
}

/// A document step's buffers, reused from document to document.
struct Scratch {
    /// The document's gradient of one token.
    work: Aligned,
    /// Kept tokens and the random stream after their keep draw.
    kept: Vec<(u32, Rng)>,
    /// (row, label) of every kept token and its negatives, in training order.
    plan: Vec<(usize, f32)>,
    /// Where each kept token's rows end in `plan`.
    ends: Vec<usize>,
}

impl Scratch {
    fn new(dim: usize) -> Scratch {
        Scratch {
            work: Aligned::zeroed(dim),
            kept: Vec::new(),
            plan: Vec::new(),
            ends: Vec::new(),
        }
    }
}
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

/// 32 lanes in two AVX-512 registers of sixteen, added in [`dot`]'s tree.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma")]
#[inline]
fn sum_avx512(acc: [std::arch::x86_64::__m512; 2]) -> f32 {
    use std::arch::x86_64::*;
    let z = _mm512_add_ps(acc[0], acc[1]);
    let high = _mm256_castpd_ps(_mm512_extractf64x4_pd::<1>(_mm512_castps_pd(z)));
    let s = _mm256_add_ps(_mm512_castps512_ps256(z), high);
    let q = _mm_add_ps(_mm256_castps256_ps128(s), _mm256_extractf128_ps(s, 1));
    let h = _mm_add_ps(q, _mm_movehl_ps(q, q));
    let t = _mm_add_ss(h, _mm_shuffle_ps(h, h, 1));
    _mm_cvtss_f32(t)
}

/// The steps of a batch of rows whose step sizes `gs` are known: for every element `k` and
/// every row `j` of the batch in order, `work[k] += g_j·row_j[k]`, then `row_j[k] += g_j·doc[k]`
/// (fused multiply-adds) — per element the operations of taking the rows one after another, as
/// no row occurs twice in a batch. Element-major, so `work[k]` is loaded and stored once.
#[inline(always)]
fn steps(
    gs: &[Option<f32>],
    batch: &[(usize, f32)],
    rows: &mut [f32],
    doc: &[f32],
    work: &mut [f32],
) {
    let dim = doc.len();
    for (k, (w, d)) in work.iter_mut().zip(doc).enumerate() {
        for (g, &(slot, _)) in gs.iter().zip(batch) {
            if let Some(g) = *g {
                let r = &mut rows[slot * dim + k];
                *w = g.mul_add(*r, *w);
                *r = g.mul_add(*d, *r);
            }
        }
    }
}

/// [`steps`] with AVX2 + FMA, eight elements at a time.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
unsafe fn steps_avx2(
    gs: &[Option<f32>],
    batch: &[(usize, f32)],
    rows: &mut [f32],
    doc: &[f32],
    work: &mut [f32],
) {
    use std::arch::x86_64::*;
    let dim = doc.len().min(work.len());
    // The rows that step: (step size, first element), each checked to lie in `rows`.
    let mut active = [(_mm256_setzero_ps(), 0usize); MAX_BATCH];
    let mut m = 0;
    for (g, &(slot, _)) in gs.iter().zip(batch) {
        if let Some(g) = *g {
            let _ = &rows[slot * dim..(slot + 1) * dim];
            active[m] = (_mm256_set1_ps(g), slot * dim);
            m += 1;
        }
    }
    let blocks = dim / 8;
    // SAFETY: every access is of 8 floats at i + 8 ≤ dim inside `doc`, `work` or a row (checked
    // above to lie in `rows`).
    unsafe {
        for c in 0..blocks {
            let i = c * 8;
            let d = _mm256_loadu_ps(doc.as_ptr().add(i));
            let mut w = _mm256_loadu_ps(work.as_ptr().add(i));
            for &(g, first) in &active[..m] {
                let p = rows.as_mut_ptr().add(first + i);
                let r = _mm256_loadu_ps(p);
                w = _mm256_fmadd_ps(g, r, w);
                _mm256_storeu_ps(p, _mm256_fmadd_ps(g, d, r));
            }
            _mm256_storeu_ps(work.as_mut_ptr().add(i), w);
        }
    }
    for k in blocks * 8..dim {
        for (g, &(slot, _)) in gs.iter().zip(batch) {
            if let Some(g) = *g {
                let r = &mut rows[slot * dim + k];
                work[k] = g.mul_add(*r, work[k]);
                *r = g.mul_add(doc[k], *r);
            }
        }
    }
}

/// A zeroed `f32` buffer whose first element sits on a 64-byte cache line, so that rows of a
/// multiple of 16 floats never straddle two lines (a split load costs twice).
struct Aligned {
    buf: Vec<f32>,
    offset: usize,
    len: usize,
}

impl Aligned {
    fn zeroed(len: usize) -> Aligned {
        let buf = vec![0f32; len + 16];
        let offset = buf.as_ptr().align_offset(64).min(16);
        Aligned { buf, offset, len }
    }
}

impl std::ops::Deref for Aligned {
    type Target = [f32];
    fn deref(&self) -> &[f32] {
        &self.buf[self.offset..self.offset + self.len]
    }
}

impl std::ops::DerefMut for Aligned {
    fn deref_mut(&mut self) -> &mut [f32] {
        &mut self.buf[self.offset..self.offset + self.len]
    }
}

/// Ask the CPU to bring `row` into the L1 cache ahead of its use.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn prefetch(row: &[f32]) {
    use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
    for line in row.chunks(16) {
        // SAFETY: SSE is part of x86_64; a prefetch of a valid address has no other effect.
        unsafe { _mm_prefetch::<_MM_HINT_T0>(line.as_ptr().cast()) };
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

/// [`pv_dbow_ids`] with a given kernel (available on this CPU).
fn train(
    documents: &[Vec<u32>],
    cfg: &Doc2VecConfig,
    kernel: Kernel,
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
    let mut docvecs = Aligned::zeroed(n * dim);
    for (d, dv) in docvecs.chunks_mut(dim).enumerate() {
        let mut rng = Rng::new(&[cfg.seed, u64::MAX, d as u64]);
        dv.iter_mut()
            .for_each(|x| *x = (rng.next_f32() * 2.0 - 1.0) / dim as f32);
    }
    if vocab.len() > 0 {
        let mut syn1 = Aligned::zeroed(vocab.len() * dim);
        let trainer = Trainer {
            vocab: &vocab,
            cfg,
            kernel,
        };
        if cfg.shards == 1 {
            let mut rows = Direct(&mut syn1);
            let mut scratch = Scratch::new(dim);
            for epoch in 0..cfg.epochs {
                for (d, dv) in docvecs.chunks_mut(dim).enumerate() {
                    trainer.train(epoch, d, dv, &mut rows, &mut scratch);
                }
            }
        } else {
            train_sharded(&trainer, &mut docvecs, &mut syn1)?;
        }
    }
    Ok(docvecs.chunks(dim).map(<[f32]>::to_vec).collect())
}

/// The epochs of `shards > 1`: batches of `shards × batch_docs` documents, the shards of a
/// batch in parallel against the output weights of the batch start, each in an [`Overlay`],
/// their changes added back in shard order.
fn train_sharded(
    trainer: &Trainer,
    docvecs: &mut [f32],
    syn1: &mut [f32],
) -> Result<(), SelectError> {
    let cfg = trainer.cfg;
    let dim = cfg.dimensions;
    let batch = cfg.shards * cfg.batch_docs;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(cfg.threads)
        .build()
        .map_err(|e| SelectError::BadSetting(format!("thread pool: {e}")))?;
    pool.install(|| {
        for epoch in 0..cfg.epochs {
            for (b, vecs) in docvecs.chunks_mut(batch * dim).enumerate() {
                let first = b * batch;
                let syn1_ref = &*syn1;
                let deltas: Vec<(Vec<u32>, Vec<f32>)> = vecs
                    .par_chunks_mut(cfg.batch_docs * dim)
                    .enumerate()
                    .map(|(s, shard_vecs)| {
                        let mut ov = Overlay::new(syn1_ref, dim);
                        let mut scratch = Scratch::new(dim);
                        for (k, dv) in shard_vecs.chunks_mut(dim).enumerate() {
                            let d = first + s * cfg.batch_docs + k;
                            trainer.train(epoch, d, dv, &mut ov, &mut scratch);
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
    Ok(())
}

/// The instruction set the training step is built for. All give the same bits: the same
/// operations in the same order, fused multiply-adds throughout (`mul_add` is done in software
/// where the CPU has no FMA).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kernel {
    Portable,
    #[cfg(target_arch = "x86_64")]
    Avx2,
    #[cfg(target_arch = "x86_64")]
    Avx512,
}

impl Kernel {
    /// The fastest this CPU runs, capped by the environment variable `PREFSCHED_SIMD`
    /// (`portable`, `avx2`; for benchmarks — every kernel gives the same bits).
    fn best() -> Kernel {
        let cap = std::env::var("PREFSCHED_SIMD").unwrap_or_default();
        #[cfg(target_arch = "x86_64")]
        {
            if Kernel::Avx512.available() && !matches!(cap.as_str(), "avx2" | "portable") {
                return Kernel::Avx512;
            }
            if Kernel::Avx2.available() && cap != "portable" {
                return Kernel::Avx2;
            }
        }
        let _ = cap;
        Kernel::Portable
    }

    fn name(self) -> &'static str {
        match self {
            Kernel::Portable => "portable",
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2 => "AVX2 + FMA",
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx512 => "AVX-512",
        }
    }

    fn available(self) -> bool {
        match self {
            Kernel::Portable => true,
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2 => {
                std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma")
            }
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx512 => Kernel::Avx2.available() && std::is_x86_feature_detected!("avx512f"),
        }
    }
}

/// What every document's training step shares: the vocabulary, the settings and the kernel.
struct Trainer<'a> {
    vocab: &'a Vocab,
    cfg: &'a Doc2VecConfig,
    /// Checked available when the trainer is made.
    kernel: Kernel,
}

impl Trainer<'_> {
    /// Train document `d` in `epoch` with the trainer's kernel.
    fn train(
        &self,
        epoch: usize,
        d: usize,
        dv: &mut [f32],
        rows: &mut impl Rows,
        scratch: &mut Scratch,
    ) {
        match self.kernel {
            Kernel::Portable => self.train_with(epoch, d, dv, rows, scratch, dot, steps, |_| {}),
            // SAFETY: the kernel was checked available when the trainer was made.
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2 => unsafe { self.train_avx2(epoch, d, dv, rows, scratch) },
            // SAFETY: as above.
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx512 => unsafe {
                match dv.len() {
                    128 => self.train_avx512_in_registers::<8>(epoch, d, dv, rows, scratch),
                    64 => self.train_avx512_in_registers::<4>(epoch, d, dv, rows, scratch),
                    32 => self.train_avx512_in_registers::<2>(epoch, d, dv, rows, scratch),
                    // Other sizes: the AVX2 build (the CPU has AVX2 too).
                    _ => self.train_avx2(epoch, d, dv, rows, scratch),
                }
            },
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn train_avx2(
        &self,
        epoch: usize,
        d: usize,
        dv: &mut [f32],
        rows: &mut impl Rows,
        scratch: &mut Scratch,
    ) {
        // SAFETY: this function only runs where AVX2 and FMA are available.
        let fast = |a: &[f32], b: &[f32]| unsafe { dot_avx2(a, b) };
        // SAFETY: as above.
        let step = |g: &[Option<f32>],
                    b: &[(usize, f32)],
                    r: &mut [f32],
                    d: &[f32],
                    w: &mut [f32]| unsafe { steps_avx2(g, b, r, d, w) };
        self.train_with(epoch, d, dv, rows, scratch, fast, step, prefetch);
    }

    /// [`Trainer::train_with`] with AVX-512 for `B`·16 dimensions (`B` even, 2 ≤ `B` ≤ 8),
    /// the document vector and the token's gradient held in registers for the whole document
    /// (half the loads and stores of the general build), the rows of the token after next
    /// fetched ahead, and the dot products of a token's rows
    /// taken together where no row occurs twice among them (a row's dot product then does not
    /// depend on the other rows' steps, so nothing waits). The same operations in the same
    /// order as the general build: a row's dot product as [`dot`] (the same 32 lanes in two
    /// registers of sixteen), its step as [`steps`], the document vector updated after each
    /// token.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx2,fma")]
    unsafe fn train_avx512_in_registers<const B: usize>(
        &self,
        epoch: usize,
        d: usize,
        dv: &mut [f32],
        ov: &mut impl Rows,
        scratch: &mut Scratch,
    ) {
        use std::arch::x86_64::*;
        let alpha = self.alpha(epoch, d);
        self.draw(epoch, d, ov, scratch);
        let rows = ov.data();
        assert_eq!(dv.len(), B * 16, "a document vector of B·16 floats");
        // SAFETY: the loads and stores are of 16 floats at 16·i, i < B, inside `dv` (checked
        // just above).
        unsafe {
            let mut doc = [_mm512_setzero_ps(); B];
            for (i, r) in doc.iter_mut().enumerate() {
                *r = _mm512_loadu_ps(dv.as_ptr().add(16 * i));
            }
            let mut from = 0;
            for (t, &to) in scratch.ends.iter().enumerate() {
                // Ask for the rows of the token after next while this one trains.
                if let (Some(&a), Some(&b)) = (scratch.ends.get(t + 1), scratch.ends.get(t + 2)) {
                    for &(slot, _) in &scratch.plan[a..b] {
                        prefetch(&rows[slot * B * 16..(slot + 1) * B * 16]);
                    }
                }
                let mut work = [_mm512_setzero_ps(); B];
                let token = &scratch.plan[from..to];
                if token.len() <= MAX_BATCH && distinct(token) {
                    self.avx512_batch(alpha, token, rows, &doc, &mut work);
                } else {
                    for row in token.chunks(1) {
                        self.avx512_batch(alpha, row, rows, &doc, &mut work);
                    }
                }
                for (d, w) in doc.iter_mut().zip(&work) {
                    *d = _mm512_add_ps(*d, *w);
                }
                from = to;
            }
            for (i, r) in doc.iter().enumerate() {
                _mm512_storeu_ps(dv.as_mut_ptr().add(16 * i), *r);
            }
        }
    }

    /// The dot products of `batch`'s rows with `doc`, then their steps (`work += g·row`,
    /// `row += g·doc`), for [`Trainer::train_avx512_in_registers`] (inlined there, so the
    /// vectors stay in registers).
    ///
    /// # Safety
    /// The CPU has AVX-512F, AVX2 and FMA.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn avx512_batch<const B: usize>(
        &self,
        alpha: f32,
        batch: &[(usize, f32)],
        rows: &mut [f32],
        doc: &[std::arch::x86_64::__m512; B],
        work: &mut [std::arch::x86_64::__m512; B],
    ) {
        use std::arch::x86_64::*;
        let dim = B * 16;
        let mut gs = [None; MAX_BATCH];
        for (g, &(slot, label)) in gs.iter_mut().zip(batch) {
            let row = &rows[slot * dim..(slot + 1) * dim];
            // SAFETY: 16-float loads at 32·c and 32·c + 16 < B·16 = the row's length; the CPU
            // has the features (the caller's contract).
            let f = unsafe {
                let mut acc = [_mm512_setzero_ps(); 2];
                for c in 0..B / 2 {
                    for (k, acc) in acc.iter_mut().enumerate() {
                        let r = _mm512_loadu_ps(row.as_ptr().add(32 * c + 16 * k));
                        *acc = _mm512_fmadd_ps(doc[2 * c + k], r, *acc);
                    }
                }
                // `+ 0.0`: the empty tail of [`dot`].
                sum_avx512(acc) + tail_dot(&[], &[])
            };
            *g = self.gradient(f, label, alpha);
        }
        for (g, &(slot, _)) in gs.iter().zip(batch) {
            let Some(g) = *g else { continue };
            let row = &mut rows[slot * dim..(slot + 1) * dim];
            // SAFETY: the CPU has the features (the caller's contract).
            let g = unsafe { _mm512_set1_ps(g) };
            for (i, w) in work.iter_mut().enumerate() {
                // SAFETY: a 16-float load and store at 16·i < B·16 = the row's length.
                unsafe {
                    let p = row.as_mut_ptr().add(16 * i);
                    let r = _mm512_loadu_ps(p);
                    *w = _mm512_fmadd_ps(g, r, *w);
                    _mm512_storeu_ps(p, _mm512_fmadd_ps(g, doc[i], r));
                }
            }
        }
    }

    /// The dot products of `batch`'s rows with the document `dv`, then their steps
    /// (`work += g·row`, `row += g·dv`), for [`Trainer::train_with`]. Not a closure, so that it
    /// is inlined into the kernels' builds.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn batch(
        &self,
        alpha: f32,
        batch: &[(usize, f32)],
        rows: &mut [f32],
        dv: &[f32],
        work: &mut [f32],
        dot: &impl Fn(&[f32], &[f32]) -> f32,
        steps: &impl Fn(&[Option<f32>], &[(usize, f32)], &mut [f32], &[f32], &mut [f32]),
    ) {
        let dim = dv.len();
        let mut gs = [None; MAX_BATCH];
        for (g, &(slot, label)) in gs.iter_mut().zip(batch) {
            let f = dot(dv, &rows[slot * dim..(slot + 1) * dim]);
            *g = self.gradient(f, label, alpha);
        }
        steps(&gs[..batch.len()], batch, rows, dv, work);
    }

    /// The learning rate for document `d` in `epoch`: linear from `alpha` to `min_alpha`.
    #[inline(always)]
    fn alpha(&self, epoch: usize, d: usize) -> f32 {
        let cfg = self.cfg;
        let docs = self.vocab.docs.len();
        let progress = (epoch * docs + d) as f32 / (cfg.epochs * docs).max(1) as f32;
        cfg.alpha - (cfg.alpha - cfg.min_alpha) * progress
    }

    /// The step size of a row whose dot product with the document is `f`: none outside σ's
    /// table (as gensim).
    #[inline(always)]
    fn gradient(&self, f: f32, label: f32, alpha: f32) -> Option<f32> {
        (f > -MAX_EXP && f < MAX_EXP).then(|| (label - self.vocab.sigmoid(f)) * alpha)
    }

    /// Draw document `d`'s random numbers for `epoch` into `scratch`, in the order of a
    /// token-by-token loop (the keep draw, then the negatives of a kept token): `plan` gets
    /// (row, label) of each kept token and its negatives, `ends` where each token's rows end.
    /// Both passes are free of data-dependent branches (they would
    /// be mispredicted half the time): pass 1 walks the keep draws, jumping over a kept token's
    /// negative draws in the stream; pass 2 draws each kept token's negatives from there.
    #[inline(always)]
    fn draw(&self, epoch: usize, d: usize, ov: &mut impl Rows, scratch: &mut Scratch) {
        let (vocab, cfg) = (self.vocab, self.cfg);
        let doc = &vocab.docs[d];
        let negative = cfg.negative;
        let Scratch {
            kept, plan, ends, ..
        } = scratch;
        kept.clear();
        kept.resize(doc.len(), (0, Rng(0)));
        let mut rng = Rng::new(&[cfg.seed, epoch as u64, d as u64]);
        let mut k = 0;
        for &word in doc {
            let keep = vocab.keep[word as usize] >= (rng.next_u64() >> 32);
            kept[k] = (word, rng.clone());
            k += usize::from(keep);
            rng.skip(negative as u64 * u64::from(keep));
        }
        plan.clear();
        plan.resize(k * (negative + 1), (0, 0.0));
        ends.clear();
        let mut len = 0;
        for (word, rng) in &mut kept[..k] {
            plan[len] = (ov.slot_of(*word), 1.0);
            len += 1;
            for _ in 0..negative {
                // A negative equal to the word is drawn but not trained (as gensim).
                let t = vocab.negative(rng);
                plan[len] = (ov.slot_of(t), 0.0);
                len += usize::from(t != *word);
            }
            ends.push(len);
        }
        plan.truncate(len);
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
        scratch: &mut Scratch,
        dot: impl Fn(&[f32], &[f32]) -> f32,
        steps: impl Fn(&[Option<f32>], &[(usize, f32)], &mut [f32], &[f32], &mut [f32]),
        prefetch: impl Fn(&[f32]),
    ) {
        let alpha = self.alpha(epoch, d);
        self.draw(epoch, d, ov, scratch);
        let Scratch {
            work, plan, ends, ..
        } = scratch;
        let dim = work.len();
        let rows = ov.data();
        let mut from = 0;
        for (t, &to) in ends.iter().enumerate() {
            // Ask for the rows of the token after next while this one trains.
            if let (Some(&a), Some(&b)) = (ends.get(t + 1), ends.get(t + 2)) {
                for &(slot, _) in &plan[a..b] {
                    prefetch(&rows[slot * dim..(slot + 1) * dim]);
                }
            }
            work.fill(0.0);
            let token = &plan[from..to];
            if token.len() <= MAX_BATCH && distinct(token) {
                self.batch(alpha, token, rows, dv, work, &dot, &steps);
            } else {
                for row in token.chunks(1) {
                    self.batch(alpha, row, rows, dv, work, &dot, &steps);
                }
            }
            for (d, w) in dv.iter_mut().zip(work.iter()) {
                *d += w;
            }
            from = to;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Documents over a skewed vocabulary: a few tokens everywhere, many rare ones.
    fn corpus(docs: usize, len: usize) -> Vec<Vec<u32>> {
        let mut rng = Rng::new(&[7]);
        (0..docs)
            .map(|_| {
                (0..len)
                    .map(|_| {
                        let u = rng.next_f32();
                        (u * u * u * 400.0) as u32
                    })
                    .collect()
            })
            .collect()
    }

    fn bits(v: &[Vec<f32>]) -> Vec<u32> {
        v.iter().flatten().map(|x| x.to_bits()).collect()
    }

    /// PV-DBOW the plain way: token by token, row by row, the draws as they come.
    fn reference(docs: &[Vec<u32>], cfg: &Doc2VecConfig) -> Vec<Vec<f32>> {
        let vocab = Vocab::new(docs, cfg);
        let dim = cfg.dimensions;
        let mut vecs: Vec<Vec<f32>> = (0..docs.len())
            .map(|d| {
                let mut rng = Rng::new(&[cfg.seed, u64::MAX, d as u64]);
                (0..dim)
                    .map(|_| (rng.next_f32() * 2.0 - 1.0) / dim as f32)
                    .collect()
            })
            .collect();
        let mut syn1 = vec![0f32; vocab.len() * dim];
        let total = (cfg.epochs * docs.len()) as f32;
        for epoch in 0..cfg.epochs {
            for (d, dv) in vecs.iter_mut().enumerate() {
                let mut rng = Rng::new(&[cfg.seed, epoch as u64, d as u64]);
                let progress = (epoch * docs.len() + d) as f32 / total;
                let alpha = cfg.alpha - (cfg.alpha - cfg.min_alpha) * progress;
                for &word in &vocab.docs[d] {
                    if vocab.keep[word as usize] < (rng.next_u64() >> 32) {
                        continue;
                    }
                    let mut targets = vec![(word, 1.0)];
                    for _ in 0..cfg.negative {
                        let t = vocab.negative(&mut rng);
                        if t != word {
                            targets.push((t, 0.0));
                        }
                    }
                    let mut work = vec![0f32; dim];
                    for (t, label) in targets {
                        let row = &mut syn1[t as usize * dim..(t as usize + 1) * dim];
                        let f = dot(dv, row);
                        if f <= -MAX_EXP || f >= MAX_EXP {
                            continue;
                        }
                        let g = (label - vocab.sigmoid(f)) * alpha;
                        for k in 0..dim {
                            work[k] = g.mul_add(row[k], work[k]);
                            row[k] = g.mul_add(dv[k], row[k]);
                        }
                    }
                    for (x, w) in dv.iter_mut().zip(&work) {
                        *x += w;
                    }
                }
            }
        }
        vecs
    }

    #[test]
    fn every_kernel_gives_the_bits_of_the_plain_algorithm() {
        // Big enough that a rounding difference in one dot product moves a σ-table index
        // somewhere (a smaller corpus let an unfused multiply-add through), and with rows
        // repeated within a token (a skewed vocabulary).
        let docs = corpus(200, 300);
        #[allow(unused_mut)]
        let mut kernels = vec![Kernel::Portable];
        #[cfg(target_arch = "x86_64")]
        kernels.extend([Kernel::Avx2, Kernel::Avx512]);
        // 128 (the default), 64 and 32 have AVX-512 builds of their own; 100 and 7 leave
        // tails after the 32- and 16-float blocks.
        for dimensions in [128, 64, 32, 100, 7] {
            // No down-sampling: every token trains, so rounding differences would show.
            let cfg = Doc2VecConfig {
                dimensions,
                epochs: 2,
                sample: 0.0,
                ..Doc2VecConfig::default()
            };
            let want = bits(&reference(&docs, &cfg));
            assert!(want.iter().any(|&b| b != 0));
            for &k in &kernels {
                if k.available() {
                    assert_eq!(
                        bits(&train(&docs, &cfg, k).unwrap()),
                        want,
                        "{k:?}, {dimensions}"
                    );
                }
            }
        }
    }

    /// Odd shapes — empty documents, one document, every token too rare, tiny dimensions —
    /// give one finite vector per document, the plain algorithm's.
    #[test]
    fn odd_corpora_give_the_plain_algorithms_vectors() {
        let rare: Vec<Vec<u32>> = (0..4).map(|d| vec![d, d + 10]).collect();
        let corpora = [
            vec![vec![]],
            vec![vec![3; 40]],
            rare,
            corpus(5, 0),
            corpus(7, 50),
        ];
        for docs in &corpora {
            for dimensions in [1, 2, 16, 33] {
                let cfg = Doc2VecConfig {
                    dimensions,
                    epochs: 2,
                    ..Doc2VecConfig::default()
                };
                let got = pv_dbow_ids(docs, &cfg).unwrap();
                assert_eq!(got.len(), docs.len());
                assert!(got.iter().all(|v| v.len() == dimensions));
                assert!(got.iter().flatten().all(|x| x.is_finite()));
                assert_eq!(bits(&got), bits(&reference(docs, &cfg)));
            }
        }
    }

    #[test]
    fn skip_jumps_over_draws() {
        let (mut a, mut b) = (Rng::new(&[1, 2]), Rng::new(&[1, 2]));
        for _ in 0..5 {
            a.next_u64();
        }
        b.skip(5);
        assert_eq!(a.next_u64(), b.next_u64());
    }

    /// The branch-free draws equal a plain token-by-token loop over the same stream.
    #[test]
    fn draws_follow_a_token_by_token_loop() {
        let docs = corpus(20, 300);
        let cfg = Doc2VecConfig::default();
        let vocab = Vocab::new(&docs, &cfg);
        let trainer = Trainer {
            vocab: &vocab,
            cfg: &cfg,
            kernel: Kernel::Portable,
        };
        let mut syn1 = vec![0f32; vocab.len()];
        let mut scratch = Scratch::new(1);
        let mut kept_somewhere = 0;
        for epoch in 0..2 {
            for d in 0..docs.len() {
                trainer.draw(epoch, d, &mut Direct(&mut syn1), &mut scratch);
                let mut rng = Rng::new(&[cfg.seed, epoch as u64, d as u64]);
                let (mut plan, mut ends) = (Vec::new(), Vec::new());
                for &word in &vocab.docs[d] {
                    if vocab.keep[word as usize] < (rng.next_u64() >> 32) {
                        continue;
                    }
                    plan.push((word as usize, 1.0));
                    for _ in 0..cfg.negative {
                        let t = vocab.negative(&mut rng);
                        if t != word {
                            plan.push((t as usize, 0.0));
                        }
                    }
                    ends.push(plan.len());
                }
                assert_eq!(scratch.plan, plan);
                assert_eq!(scratch.ends, ends);
                kept_somewhere += ends.len();
            }
        }
        // Down-sampling dropped some tokens and kept others.
        let total: usize = vocab.docs.iter().map(Vec::len).sum::<usize>() * 2;
        assert!(kept_somewhere > 0 && kept_somewhere < total);
    }
}
