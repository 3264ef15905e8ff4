//! The vocabulary: token counts, down-sampling, the unigram^0.75 alias table for negatives,
//! σ's table, and the per-document random streams.

use super::*;

/// A small, fast, splittable random stream (SplitMix64).
#[derive(Clone, Debug)]
pub(crate) struct Rng(pub(super) u64);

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
pub(super) struct Vocab {
    /// Documents as token ids (tokens under `min_count` removed).
    pub(super) docs: Vec<Vec<u32>>,
    /// Keep probability × 2³² per token (down-sampling).
    pub(super) keep: Vec<u64>,
    /// Walker alias table over count^0.75 (keep threshold × 2³², alias), for negative
    /// sampling in O(1).
    alias: Vec<(u32, u32)>,
    /// σ(x) for x in (−MAX_EXP, MAX_EXP), [`SIGMOID_TABLE`] steps (gensim's EXP_TABLE).
    sigmoid: Vec<f32>,
}

impl Vocab {
    pub(super) fn new(raw: &[Vec<u32>], cfg: &Doc2VecConfig) -> Vocab {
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

    pub(super) fn len(&self) -> usize {
        self.keep.len()
    }

    #[inline(always)]
    pub(super) fn sigmoid(&self, f: f32) -> f32 {
        let i = ((f + MAX_EXP) * (SIGMOID_TABLE as f32 / MAX_EXP / 2.0)) as usize;
        self.sigmoid[i.min(SIGMOID_TABLE - 1)]
    }

    #[inline(always)]
    pub(super) fn negative(&self, rng: &mut Rng) -> u32 {
        let r = rng.next_u64();
        let i = ((r >> 32) * self.alias.len() as u64) >> 32;
        let (p, other) = self.alias[i as usize];
        std::hint::select_unpredictable((r as u32) < p, i as u32, other)
    }
}

/// Walker's alias table: entry i keeps i with probability p_i, else gives its alias.
pub(super) fn alias_table(weights: &[f64]) -> Vec<(u32, u32)> {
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

pub(super) const MAX_EXP: f32 = 6.0;

pub(super) const SIGMOID_TABLE: usize = 1000;
