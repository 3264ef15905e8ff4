#!/usr/bin/env python3
"""Test oracle for prefsched's graph2vec (crates/select): karateclub's WL hashing and gensim's
PV-DBOW on the same schedule graphs. Used only to (re)generate
data/graph2vec-oracle.json; never at run time.

    python3 -m venv /tmp/g2v && /tmp/g2v/bin/pip install gensim networkx scikit-learn \
        tqdm pandas python-louvain pygsp six && /tmp/g2v/bin/pip install --no-deps karateclub==1.3.3
    cargo run --release -p prefsched-bench -- export-graphs \
        data/plans-t150-low-s1.json.gz --instance data/instances/t150-low-s1.json \
        --limit 200 --out /tmp/graphs.json
    /tmp/g2v/bin/python scripts/graph2vec_oracle.py /tmp/graphs.json data/graph2vec-oracle.json

Graphs are directed (task -> tasks that come next); karateclub's Graph2Vec.fit insists on
undirected graphs, so this calls its WeisfeilerLehmanHashing directly on a networkx DiGraph
(whose neighbors() are the successors) and trains Doc2Vec with Graph2Vec's own arguments.
"""
import hashlib
import json
import sys

import networkx as nx
import numpy as np
from gensim.models.doc2vec import Doc2Vec, TaggedDocument
from karateclub.utils.treefeatures import WeisfeilerLehmanHashing


def documents(graphs):
    docs = []
    for g in graphs:
        G = nx.DiGraph()
        for i, label in enumerate(g["labels"]):
            G.add_node(i, feature=label)
        G.add_edges_from((u, v) for u, v in g["edges"])
        wl = WeisfeilerLehmanHashing(G, 2, True, False)
        docs.append(wl.get_graph_features())
    return docs


def embed(docs, seed):
    tagged = [TaggedDocument(words=d, tags=[str(i)]) for i, d in enumerate(docs)]
    model = Doc2Vec(tagged, vector_size=128, window=0, min_count=5, dm=0, sample=0.0001,
                    workers=1, epochs=10, alpha=0.025, seed=seed)
    return np.array([model.dv[str(i)] for i in range(len(docs))])


def pairwise(e):
    d = np.sqrt(((e[:, None, :] - e[None, :, :]) ** 2).sum(-1))
    return d


def neighbour_agreement(a, b, k=10):
    """Spearman correlation of the pairwise distances, and mean overlap of the k nearest."""
    da, db = pairwise(a), pairwise(b)
    iu = np.triu_indices(len(a), 1)
    ra = np.argsort(np.argsort(da[iu]))
    rb = np.argsort(np.argsort(db[iu]))
    spearman = float(np.corrcoef(ra, rb)[0, 1])
    np.fill_diagonal(da, np.inf)
    np.fill_diagonal(db, np.inf)
    na = np.argsort(da, axis=1)[:, :k]
    nb = np.argsort(db, axis=1)[:, :k]
    overlap = float(np.mean([len(set(x) & set(y)) / k for x, y in zip(na, nb)]))
    return {"spearman": spearman, "knn10_overlap": overlap}


def main():
    graphs = json.load(open(sys.argv[1]))["graphs"]
    docs = documents(graphs)
    e1, e2 = embed(docs, 42), embed(docs, 7)
    out = {
        "about": "karateclub 1.3.3 WeisfeilerLehmanHashing (2 iterations, DiGraph) + gensim "
                 "Doc2Vec(dm=0, 128 dims, 10 epochs, min_count 5, sample 1e-4, alpha 0.025, "
                 "one worker) on the graphs of the first plans of "
                 "data/plans-t150-low-s1.json.gz; made by scripts/graph2vec_oracle.py",
        "graphs": len(graphs),
        "token_digests": [hashlib.md5(" ".join(d).encode()).hexdigest() for d in docs],
        "first_tokens": docs[0][:9],
        "embedding": np.round(e1, 5).tolist(),
        # How alike two gensim runs (seeds 42 and 7) are: the yardstick for prefsched's.
        "gensim_vs_gensim": neighbour_agreement(e1, e2),
    }
    json.dump(out, open(sys.argv[2], "w"))


if __name__ == "__main__":
    main()
