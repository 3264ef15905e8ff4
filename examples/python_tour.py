"""A tour of prefsched from Python: load, solve, diverse plans, select a few, say a preference,
plot. Run it from the repository root after `pip install .`:

    python examples/python_tour.py [INSTANCE.json] [--out DIR]

It writes a Gantt chart of the chosen plan (SVG) and, when matplotlib is installed, a scatter
plot of every plan found against the ones shown (PNG) into DIR (default: the current folder).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import prefsched

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("instance", nargs="?", default=str(ROOT / "data" / "case-study.json"))
    ap.add_argument("--out", default=".", help="folder for the charts")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    problem = prefsched.Problem.load(args.instance)
    print(f"{problem.name}: {len(problem.tasks)} tasks, {len(problem.agents)} agents, "
          f"features {', '.join(problem.features)}; no schedule shorter than {problem.lower_bound}")
    print(f"CP-SAT library: {prefsched.cpsat_library() or 'not found (Pumpkin runs)'}")

    best = problem.solve(time_limit=30)
    print(f"optimal makespan: {best.makespan} ({best.status})")

    # Algorithm 1 with a deterministic budget: the same seed gives the same plans.
    plans = problem.diverse(k=5, round_dtime=0.1, seed=0,
                            progress=lambda e: print(f"  round {e['round']}/{e['of']}: {e['plans']} plans"))
    print(f"{len(plans)} plans within {plans.bound} = floor(1.2 x {plans.t_opt})")

    shown = problem.select(plans, n=5, seed=0)
    print("five plans to show:")
    for i, s in enumerate(shown):
        print(f"  {i}. makespan {s.makespan}: {s.description}")

    # What the person says, checked before use: about the first value of a feature with
    # named values ("the assembly red tasks"), else about a yes/no feature ("the check tasks").
    named = [(f, v) for f, vs in problem.features.items() for v in vs if isinstance(v, str)]
    if named:
        first, value = named[0]
        sentence = f"Finish the {first} {value} tasks as early as possible"
    else:
        first = next(f for f, vs in problem.features.items() if True in vs)
        sentence = f"Finish the {first} tasks as early as possible"
    pref = prefsched.translate(problem, sentence)
    print(f"you said: {sentence!r}\nI understood: {pref.echo}")
    mine = problem.solve(prefer=[pref], time_limit=10)
    for origin, sat in mine.satisfaction.items():
        print(f"  {sat:.0%}  {origin}  (makespan {mine.makespan})")

    svg = out / "tour-gantt.svg"
    svg.write_text(mine.gantt_svg(color_by=first))
    print(f"wrote {svg}")

    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib not installed: no scatter plot (pip install matplotlib)")
        return
    # One scale for every point: satisfactions measured over the plans found plus the
    # preference's own best plan (select measures them over the plans it is given).
    pool = plans.all + [mine]
    ranked = problem.select(pool, n=len(pool), method="topk", prefer=[pref])
    own = [s for s in ranked if s.starts == mine.starts]
    others = [s for s in ranked if s.starts != mine.starts]
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.scatter([s.makespan for s in others],
               [s.satisfaction[sentence] * 100 for s in others], s=12, label="plans found")
    ax.scatter([s.makespan for s in own], [s.satisfaction[sentence] * 100 for s in own],
               marker="*", s=160, label="best for the preference")
    ax.set_title(f"'{sentence}'", fontsize=9)
    ax.set_xlabel("makespan")
    ax.set_ylabel("satisfaction (%)")
    ax.legend()
    png = out / "tour-plans.png"
    fig.tight_layout()
    fig.savefig(png, dpi=100)
    print(f"wrote {png}")


if __name__ == "__main__":
    main()
