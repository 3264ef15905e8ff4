#!/usr/bin/env python3
"""Baseline for `prefsched-bench makespan`: the paper's makespan model in CP-SAT's Python API.

Run it on the same machine, right after the Rust benchmark, to get a same-machine ratio:

    python3 -m venv /tmp/venv && /tmp/venv/bin/pip install ortools==9.15.6755
    /tmp/venv/bin/python scripts/reference_makespan.py data/instances

or let the benchmark run it after each of its own solves (`prefsched-bench makespan … --python
/tmp/venv/bin/python`), which calls `--one FILE` (`-`: the instance JSON on standard input) and
reads the JSON line it prints: {"status", "makespan", "seconds"}.

Model (as the reference figures describe it): an interval per task, s_j >= e_i for every
precedence pair (explicit and HTN-derived), NoOverlap per agent, t = max e_i, minimise t; one
worker unless --workers; horizon = sum of durations. Prints one line per instance and the geometric mean of the
solve wall time (median of --repeat runs).
"""
import argparse
import json
import math
import pathlib
import statistics
import sys

from ortools.sat.python import cp_model


def htn_pairs(node, out):
    """Leaves of `node`; appends sequential-node pairs to `out`."""
    if isinstance(node, str):
        return [node]
    kids = [htn_pairs(c, out) for c in node["children"]]
    if node["type"] == "sequential":
        for a, b in zip(kids, kids[1:]):
            out.extend((x, y) for x in a for y in b)
    return [leaf for k in kids for leaf in k]


def solve(inst, seed=0, workers=1, time_limit=None):
    m = cp_model.CpModel()
    tasks = {t["id"]: t for t in inst["tasks"]}
    horizon = sum(t["duration"] for t in inst["tasks"])
    start, end, iv = {}, {}, {}
    for tid, t in tasks.items():
        start[tid] = m.NewIntVar(0, horizon, f"s_{tid}")
        end[tid] = m.NewIntVar(0, horizon, f"e_{tid}")
        iv[tid] = m.NewIntervalVar(start[tid], t["duration"], end[tid], f"o_{tid}")
    pairs = [tuple(p) for p in inst.get("precedences", [])]
    if "htn" in inst:
        htn_pairs(inst["htn"], pairs)
    for a, b in set(pairs):
        m.Add(start[b] >= end[a])
    for agent in {t["agent"] for t in tasks.values()}:
        m.AddNoOverlap([iv[i] for i, t in tasks.items() if t["agent"] == agent])
    mk = m.NewIntVar(0, horizon, "t")
    m.AddMaxEquality(mk, list(end.values()))
    m.Minimize(mk)
    s = cp_model.CpSolver()
    s.parameters.num_workers = workers
    s.parameters.random_seed = seed
    if time_limit is not None:
        s.parameters.max_time_in_seconds = time_limit
    status = s.Solve(m)
    found = status in (cp_model.OPTIMAL, cp_model.FEASIBLE)
    return s.StatusName(status), (int(s.ObjectiveValue()) if found else None), s.WallTime()


def natural(p):
    """t50 before t100 before t150, then by name (other names: by name)."""
    head = p.stem.split("-")[0]
    return (int(head[1:]) if head[:1] == "t" and head[1:].isdigit() else 0, p.stem)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir", nargs="?")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--time-limit", type=float, default=None)
    ap.add_argument("--one", help="solve this instance file (- for standard input) once, print JSON")
    args = ap.parse_args()
    if args.one:
        text = sys.stdin.read() if args.one == "-" else pathlib.Path(args.one).read_text()
        status, makespan, seconds = solve(json.loads(text), workers=args.workers,
                                          time_limit=args.time_limit)
        print(json.dumps({"status": status, "makespan": makespan, "seconds": seconds}))
        return 0
    if not args.dir:
        ap.error("give a folder of instances, or --one FILE")
    files = sorted(pathlib.Path(args.dir).glob("*.json"), key=natural)
    times = []
    for f in files:
        inst = json.loads(f.read_text())
        runs = [solve(inst, workers=args.workers, time_limit=args.time_limit)
                for _ in range(args.repeat)]
        t = statistics.median(r[2] for r in runs)
        times.append(t)
        print(f"| {f.stem} | {runs[0][0]} | {runs[0][1]} | {t:.3f} |", flush=True)
    gm = math.exp(sum(math.log(max(t, 1e-6)) for t in times) / len(times))
    print(f"\ngeometric-mean seconds to proof (Python CP-SAT, {args.workers} worker(s)): {gm:.4f}")


if __name__ == "__main__":
    sys.exit(main())
