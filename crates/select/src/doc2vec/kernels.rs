//! The kernels: the dot products and steps in portable, AVX2 + FMA and AVX-512 builds that give
//! the same bits, and the choice among them. All of doc2vec's `unsafe` is here.

use super::training::*;

/// Dot product in 32 independent lanes (four registers of eight), so that the additions do not
/// wait on each other; the lanes are then added pairwise in a fixed tree. [`dot_avx2`] does
/// exactly these operations with AVX2 + FMA, so both give the same bits.
#[inline(always)]
pub(super) fn dot(a: &[f32], b: &[f32]) -> f32 {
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
pub(super) fn tail_dot(a: &[f32], b: &[f32]) -> f32 {
    a.iter().zip(b).fold(0.0, |acc, (x, y)| x.mul_add(*y, acc))
}

/// [`dot`] with AVX2 + FMA intrinsics.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
pub(super) unsafe fn dot_avx2(a: &[f32], b: &[f32]) -> f32 {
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
pub(super) fn sum_avx512(acc: [std::arch::x86_64::__m512; 2]) -> f32 {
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
pub(super) fn steps(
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
pub(super) unsafe fn steps_avx2(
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
pub(super) struct Aligned {
    buf: Vec<f32>,
    offset: usize,
    len: usize,
}

impl Aligned {
    pub(super) fn zeroed(len: usize) -> Aligned {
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
pub(super) fn prefetch(row: &[f32]) {
    use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
    for line in row.chunks(16) {
        // SAFETY: SSE is part of x86_64; a prefetch of a valid address has no other effect.
        unsafe { _mm_prefetch::<_MM_HINT_T0>(line.as_ptr().cast()) };
    }
}

/// The instruction set the training step is built for. All give the same bits: the same
/// operations in the same order, fused multiply-adds throughout (`mul_add` is done in software
/// where the CPU has no FMA).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Kernel {
    Portable,
    #[cfg(target_arch = "x86_64")]
    Avx2,
    #[cfg(target_arch = "x86_64")]
    Avx512,
}

impl Kernel {
    /// The fastest this CPU runs, capped by the environment variable `PREFSCHED_SIMD`
    /// (`portable`, `avx2`; for benchmarks — every kernel gives the same bits).
    pub(super) fn best() -> Kernel {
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

    pub(super) fn name(self) -> &'static str {
        match self {
            Kernel::Portable => "portable",
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2 => "AVX2 + FMA",
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx512 => "AVX-512",
        }
    }

    pub(super) fn available(self) -> bool {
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

impl Trainer<'_> {
    /// Train document `d` in `epoch` with the trainer's kernel.
    pub(super) fn train(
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
}
