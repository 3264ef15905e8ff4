//! graph2vec against its reference: karateclub's WL tokens and gensim's PV-DBOW embedding of
//! the same schedule graphs (data/graph2vec-oracle.json, made by
//! scripts/graph2vec_oracle.py).

use std::io::Read;

use md5::{Digest, Md5};
use prefsched_model::{parse_plans, Problem};
use prefsched_select::{
    distance, node_labels, pv_dbow, pv_dbow_ids, schedule_graph, wl_document, Doc2VecConfig,
    WlTokens,
};
use prefsched_testkit::{data, instance, read_json};
use serde_json::Value;

fn setup(limit: usize) -> (Problem, Vec<Vec<i64>>, Value) {
    let p = instance("t150-low-s1");
    let bytes = std::fs::read(data("plans-t150-low-s1.json.gz")).unwrap();
    let mut text = String::new();
    flate2::read::GzDecoder::new(&bytes[..])
        .read_to_string(&mut text)
        .unwrap();
    let mut plans = parse_plans(&p, &text, "plans").unwrap().plans;
    plans.truncate(limit);
    let oracle = read_json("graph2vec-oracle.json");
    (p, plans, oracle)
}

fn features() -> Vec<String> {
    ["assembly", "low_stock", "inspection"]
        .map(String::from)
        .to_vec()
}

#[test]
fn wl_tokens_equal_karateclubs() {
    let (p, plans, oracle) = setup(200);
    let labels = node_labels(&p, &features()).unwrap();
    let digests = oracle["token_digests"].as_array().unwrap();
    assert_eq!(digests.len(), plans.len());
    let mut wl = WlTokens::default();
    for (i, s) in plans.iter().enumerate() {
        let g = schedule_graph(&p, &labels, s);
        let doc = wl_document(&g, 2);
        let hex: String = Md5::digest(doc.join(" ").as_bytes())
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect();
        assert_eq!(hex, digests[i].as_str().unwrap(), "graph {i}");
        // The interned fast path gives the same tokens.
        let ids = wl.document(&g, 2);
        let again: Vec<&str> = ids
            .iter()
            .map(|&t| wl.tokens[t as usize].as_str())
            .collect();
        assert_eq!(again, doc, "graph {i}");
        if i == 0 {
            let first: Vec<&str> = oracle["first_tokens"]
                .as_array()
                .unwrap()
                .iter()
                .map(|t| t.as_str().unwrap())
                .collect();
            assert_eq!(&doc[..first.len()], &first[..]);
        }
    }
}

/// Spearman correlation of pairwise distances and mean 10-NN overlap of two embeddings.
fn agreement(a: &[Vec<f32>], b: &[Vec<f32>]) -> (f64, f64) {
    let n = a.len();
    let dists = |e: &[Vec<f32>]| -> Vec<f64> {
        let mut d = Vec::new();
        for i in 0..n {
            for j in i + 1..n {
                d.push(distance(&e[i], &e[j]));
            }
        }
        d
    };
    let ranks = |d: &[f64]| -> Vec<f64> {
        let mut idx: Vec<usize> = (0..d.len()).collect();
        idx.sort_by(|&x, &y| d[x].total_cmp(&d[y]));
        let mut r = vec![0.0; d.len()];
        for (rank, &i) in idx.iter().enumerate() {
            r[i] = rank as f64;
        }
        r
    };
    let (ra, rb) = (ranks(&dists(a)), ranks(&dists(b)));
    let m = (ra.len() as f64 - 1.0) / 2.0;
    let cov: f64 = ra.iter().zip(&rb).map(|(x, y)| (x - m) * (y - m)).sum();
    let var: f64 = ra.iter().map(|x| (x - m) * (x - m)).sum();
    let knn = |e: &[Vec<f32>], i: usize| -> Vec<usize> {
        let mut o: Vec<usize> = (0..n).filter(|&j| j != i).collect();
        o.sort_by(|&x, &y| distance(&e[i], &e[x]).total_cmp(&distance(&e[i], &e[y])));
        o.truncate(10);
        o
    };
    let overlap: f64 = (0..n)
        .map(|i| {
            let (x, y) = (knn(a, i), knn(b, i));
            x.iter().filter(|j| y.contains(j)).count() as f64 / 10.0
        })
        .sum::<f64>()
        / n as f64;
    (cov / var, overlap)
}

#[test]
fn embedding_has_gensims_neighbour_structure() {
    let (p, plans, oracle) = setup(200);
    let labels = node_labels(&p, &features()).unwrap();
    let mut wl = WlTokens::default();
    let docs: Vec<Vec<u32>> = plans
        .iter()
        .map(|s| wl.document(&schedule_graph(&p, &labels, s), 2))
        .collect();
    let ours = pv_dbow_ids(&docs, &Doc2VecConfig::default()).unwrap();
    // The same documents as strings give the same embedding (the ids are only names).
    let text: Vec<Vec<String>> = plans
        .iter()
        .take(50)
        .map(|s| wl_document(&schedule_graph(&p, &labels, s), 2))
        .collect();
    let mut wl50 = WlTokens::default();
    let ids50: Vec<Vec<u32>> = plans
        .iter()
        .take(50)
        .map(|s| wl50.document(&schedule_graph(&p, &labels, s), 2))
        .collect();
    assert_eq!(
        pv_dbow(&text, &Doc2VecConfig::default()).unwrap(),
        pv_dbow_ids(&ids50, &Doc2VecConfig::default()).unwrap()
    );
    let gensim: Vec<Vec<f32>> = oracle["embedding"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| {
            v.as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap() as f32)
                .collect()
        })
        .collect();
    let (rho, knn) = agreement(&ours, &gensim);
    let yard = &oracle["gensim_vs_gensim"];
    let (g_rho, g_knn) = (
        yard["spearman"].as_f64().unwrap(),
        yard["knn10_overlap"].as_f64().unwrap(),
    );
    eprintln!("ours vs gensim: spearman {rho:.3}, 10-NN overlap {knn:.3}; gensim vs gensim: {g_rho:.3}, {g_knn:.3}");
    assert!(rho >= 0.9 * g_rho, "spearman {rho} vs gensim's own {g_rho}");
    assert!(
        knn >= 0.9 * g_knn,
        "10-NN overlap {knn} vs gensim's own {g_knn}"
    );
}
