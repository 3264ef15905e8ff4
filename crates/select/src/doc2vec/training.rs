//! Training: the serial and sharded epochs, the output-weight rows (direct or a shard's
//! overlay), and the per-document step shared by every kernel.

use rayon::prelude::*;

use super::kernels::*;
use super::vocab::*;
use super::*;
use crate::SelectError;

/// Where training reads and writes the output weights.
pub(super) trait Rows {
    /// The row index of `word` in [`Rows::data`].
    fn slot_of(&mut self, word: u32) -> usize;
    /// The rows.
    fn data(&mut self) -> &mut [f32];
}

/// The output weights themselves (one shard: plain serial SGD, as gensim with one worker).
pub(super) struct Direct<'a>(pub(super) &'a mut [f32]);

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
pub(super) struct Overlay<'a> {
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

/// Most rows of one token (the word and its negatives) whose dot products are taken together.
pub(super) const MAX_BATCH: usize = 8;

/// Whether no row occurs twice among one token's rows.
#[inline(always)]
pub(super) fn distinct(token: &[(usize, f32)]) -> bool {
    token
        .iter()
        .enumerate()
        .all(|(i, a)| token[..i].iter().all(|b| b.0 != a.0))
}

/// A document step's buffers, reused from document to document.
pub(super) struct Scratch {
    /// The document's gradient of one token.
    work: Aligned,
    /// Kept tokens and the random stream after their keep draw.
    kept: Vec<(u32, Rng)>,
    /// (row, label) of every kept token and its negatives, in training order.
    pub(super) plan: Vec<(usize, f32)>,
    /// Where each kept token's rows end in `plan`.
    pub(super) ends: Vec<usize>,
}

impl Scratch {
    pub(super) fn new(dim: usize) -> Scratch {
        Scratch {
            work: Aligned::zeroed(dim),
            kept: Vec::new(),
            plan: Vec::new(),
            ends: Vec::new(),
        }
    }
}

/// [`pv_dbow_ids`] with a given kernel (available on this CPU).
pub(super) fn train(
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
pub(super) fn train_sharded(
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

/// What every document's training step shares: the vocabulary, the settings and the kernel.
pub(super) struct Trainer<'a> {
    pub(super) vocab: &'a Vocab,
    pub(super) cfg: &'a Doc2VecConfig,
    /// Checked available when the trainer is made.
    pub(super) kernel: Kernel,
}

impl Trainer<'_> {
    /// The dot products of `batch`'s rows with the document `dv`, then their steps
    /// (`work += g·row`, `row += g·dv`), for [`Trainer::train_with`]. Not a closure, so that it
    /// is inlined into the kernels' builds.
    #[inline(always)]
    #[allow(
        clippy::too_many_arguments,
        reason = "the hot loop takes its buffers separately"
    )]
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
    pub(super) fn alpha(&self, epoch: usize, d: usize) -> f32 {
        let cfg = self.cfg;
        let docs = self.vocab.docs.len();
        let progress = (epoch * docs + d) as f32 / (cfg.epochs * docs).max(1) as f32;
        cfg.alpha - (cfg.alpha - cfg.min_alpha) * progress
    }

    /// The step size of a row whose dot product with the document is `f`: none outside σ's
    /// table (as gensim).
    #[inline(always)]
    pub(super) fn gradient(&self, f: f32, label: f32, alpha: f32) -> Option<f32> {
        (f > -MAX_EXP && f < MAX_EXP).then(|| (label - self.vocab.sigmoid(f)) * alpha)
    }

    /// Draw document `d`'s random numbers for `epoch` into `scratch`, in the order of a
    /// token-by-token loop (the keep draw, then the negatives of a kept token): `plan` gets
    /// (row, label) of each kept token and its negatives, `ends` where each token's rows end.
    /// Both passes are free of data-dependent branches (they would
    /// be mispredicted half the time): pass 1 walks the keep draws, jumping over a kept token's
    /// negative draws in the stream; pass 2 draws each kept token's negatives from there.
    #[inline(always)]
    pub(super) fn draw(&self, epoch: usize, d: usize, ov: &mut impl Rows, scratch: &mut Scratch) {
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
    #[allow(
        clippy::too_many_arguments,
        reason = "the hot loop takes its buffers separately"
    )]
    pub(super) fn train_with(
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
