use super::kernels::*;
use super::training::*;
use super::vocab::*;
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
    #[allow(unused_mut, reason = "mutated only on CPUs with AVX2")]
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
