#!/usr/bin/env python3
"""Same-machine baseline for `prefsched-bench selection`: the paper's selection with karateclub's
Graph2Vec pieces + scipy on the same plans, one core, stage by stage (the
reference figure of data/README.md). Not used at run time.

    /tmp/g2v/bin/python scripts/selection_reference.py \
        data/plans-t150-low-s1.json.gz data/instances/t150-low-s1.json

Graphs: each task -> the tasks starting first at or after its end, plus the precedences (the
instance's pairs as given); node labels assembly/low_stock/inspection; WL 2 iterations on the
DiGraph; Doc2Vec(dm=0, 128, 10 epochs, min_count 5, workers=1); Ward linkage cut at 20;
medoids. Prints seconds per stage.
"""
import gzip
import json
import sys
import time

import networkx as nx
import numpy as np
from gensim.models.doc2vec import Doc2Vec, TaggedDocument
from karateclub.utils.treefeatures import WeisfeilerLehmanHashing
from scipy.cluster.hierarchy import fcluster, linkage
from scipy.spatial.distance import pdist, squareform


def main():
    plans = json.load(gzip.open(sys.argv[1]))["all"]
    inst = json.load(open(sys.argv[2]))
    feats = ["assembly", "low_stock", "inspection"]
    index = {t["id"]: i for i, t in enumerate(inst["tasks"])}
    labels = ["/".join(str(t["features"][f]) for f in feats) for t in inst["tasks"]]
    prec = [(index[a], index[b]) for a, b in inst.get("precedences", [])]
    times = {}

    t = time.perf_counter()
    graphs = []
    for p in plans:
        start = {index[x["id"]]: x["start"] for x in p["tasks"]}
        end = {index[x["id"]]: x["end"] for x in p["tasks"]}
        order = sorted(start, key=lambda i: start[i])
        starts = [start[i] for i in order]
        G = nx.DiGraph()
        for i, label in enumerate(labels):
            G.add_node(i, feature=label)
        import bisect
        for i in start:
            k = bisect.bisect_left(starts, end[i])
            if k < len(starts):
                first = starts[k]
                while k < len(starts) and starts[k] == first:
                    G.add_edge(i, order[k])
                    k += 1
        G.add_edges_from(prec)
        graphs.append(G)
    times["graphs"] = time.perf_counter() - t

    t = time.perf_counter()
    docs = [WeisfeilerLehmanHashing(G, 2, True, False).get_graph_features() for G in graphs]
    times["wl"] = time.perf_counter() - t

    t = time.perf_counter()
    tagged = [TaggedDocument(words=d, tags=[str(i)]) for i, d in enumerate(docs)]
    model = Doc2Vec(tagged, vector_size=128, window=0, min_count=5, dm=0, sample=0.0001,
                    workers=1, epochs=10, alpha=0.025, seed=42)
    emb = np.array([model.dv[str(i)] for i in range(len(docs))])
    times["doc2vec"] = time.perf_counter() - t

    t = time.perf_counter()
    Z = linkage(emb, method="ward")
    cl = fcluster(Z, 20, criterion="maxclust")
    times["linkage"] = time.perf_counter() - t

    t = time.perf_counter()
    D = squareform(pdist(emb))
    chosen = []
    for c in sorted(set(cl)):
        m = np.where(cl == c)[0]
        chosen.append(int(m[np.argmin(D[np.ix_(m, m)].sum(1))]))
    times["medoids"] = time.perf_counter() - t

    times["stages"] = sum(times.values())
    print(json.dumps({k: round(v, 3) for k, v in times.items()}))


if __name__ == "__main__":
    main()
