//! Weisfeiler–Lehman subtree relabelling, token for token as karateclub's
//! `WeisfeilerLehmanHashing` (1.3.3) computes it on a networkx `DiGraph`:
//! a node's next label is the MD5 hex digest of `label_n1_n2_…`, its own label followed by its
//! successors' labels sorted as strings; a graph's document is, node by node, the base label and
//! then the label of every iteration. (karateclub's `neighbors` of a `DiGraph` are the
//! successors; we keep the direction because order is what a schedule graph says.)

use md5::{Digest, Md5};
use rustc_hash::FxHashMap as HashMap;

use crate::graph::ScheduleGraph;

/// The WL document of one graph: for each node in order, `iterations + 1` tokens.
pub fn wl_document(graph: &ScheduleGraph, iterations: usize) -> Vec<String> {
    let mut wl = WlTokens::default();
    let doc = wl.document(graph, iterations);
    doc.into_iter()
        .map(|t| wl.tokens[t as usize].clone())
        .collect()
}

/// WL relabelling of many graphs into token ids, with the token strings kept once: the same
/// tokens as [`wl_document`], but each distinct (label, successor labels) signature is hashed
/// only once over all graphs.
#[derive(Default, Debug)]
pub struct WlTokens {
    /// The token string of each id.
    pub tokens: Vec<String>,
    by_text: HashMap<String, u32>,
    by_signature: HashMap<Vec<u32>, u32>,
}

impl WlTokens {
    fn intern(&mut self, text: &str) -> u32 {
        if let Some(&id) = self.by_text.get(text) {
            return id;
        }
        let id = self.tokens.len() as u32;
        self.tokens.push(text.to_string());
        self.by_text.insert(text.to_string(), id);
        id
    }

    /// The document of `graph` as token ids.
    pub fn document(&mut self, graph: &ScheduleGraph, iterations: usize) -> Vec<u32> {
        let n = graph.labels.len();
        let mut current: Vec<u32> = graph.labels.iter().map(|l| self.intern(l)).collect();
        let mut doc = vec![0u32; n * (iterations + 1)];
        for (i, &t) in current.iter().enumerate() {
            doc[i * (iterations + 1)] = t;
        }
        let mut key: Vec<u32> = Vec::new();
        for it in 1..=iterations {
            let mut next = Vec::with_capacity(n);
            for (node, succ) in graph.succ.iter().enumerate() {
                key.clear();
                key.push(current[node]);
                key.extend(succ.iter().map(|&j| current[j]));
                key[1..].sort_unstable();
                let id = match self.by_signature.get(&key) {
                    Some(&id) => id,
                    None => {
                        let text = self.hash_signature(&key);
                        let id = self.intern(&text);
                        self.by_signature.insert(key.clone(), id);
                        id
                    }
                };
                next.push(id);
                doc[node * (iterations + 1) + it] = id;
            }
            current = next;
        }
        doc
    }

    /// MD5 hex of `own_n1_n2…`, the successor labels sorted as strings (karateclub).
    fn hash_signature(&self, key: &[u32]) -> String {
        let mut neigh: Vec<&str> = key[1..]
            .iter()
            .map(|&t| self.tokens[t as usize].as_str())
            .collect();
        neigh.sort_unstable();
        let mut buf = self.tokens[key[0] as usize].clone();
        for s in neigh {
            buf.push('_');
            buf.push_str(s);
        }
        hex(&Md5::digest(buf.as_bytes()))
    }
}

fn hex(bytes: &[u8]) -> String {
    const DIGITS: &[u8; 16] = b"0123456789abcdef";
    let mut s = String::with_capacity(bytes.len() * 2);
    for &b in bytes {
        s.push(DIGITS[(b >> 4) as usize] as char);
        s.push(DIGITS[(b & 15) as usize] as char);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn md5_hex_matches_the_known_digest() {
        // RFC 1321 test vector.
        assert_eq!(
            hex(&Md5::digest(b"abc")),
            "900150983cd24fb0d6963f7d28e17f72"
        );
    }

    #[test]
    fn tokens_follow_node_order_and_sorted_successors() {
        let g = ScheduleGraph {
            labels: vec!["b".into(), "a".into(), "c".into()],
            succ: vec![vec![1, 2], vec![], vec![]],
        };
        let doc = wl_document(&g, 1);
        assert_eq!(doc.len(), 6);
        assert_eq!(doc[0], "b");
        assert_eq!(doc[1], hex(&Md5::digest(b"b_a_c")));
        assert_eq!(doc[2], "a");
        assert_eq!(doc[3], hex(&Md5::digest(b"a")));
        // Same label and same successor labels give the same token.
        let g2 = ScheduleGraph {
            labels: vec!["b".into(), "c".into(), "a".into()],
            succ: vec![vec![2, 1], vec![], vec![]],
        };
        assert_eq!(wl_document(&g2, 1)[1], doc[1]);
    }
}
