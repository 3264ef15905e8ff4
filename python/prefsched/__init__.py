"""prefsched: shape a human-robot team's task schedule with the person's preferences.

The same Rust crates as the ``prefsched`` command line, as a native module::

    import prefsched
    problem = prefsched.Problem.load("data/case-study.json")
    best = problem.solve()                       # optimal makespan (CP-SAT, else Pumpkin)
    plans = problem.diverse(k=5, round_dtime=0.1)  # Algorithm 1: diverse plans within 1.2 t_opt
    shown = problem.select(plans, n=5, seed=0)   # a few representative plans to show
    red = prefsched.translate(problem, "Finish the red assembly as early as possible")
    print(red.echo)                              # what was understood
    mine = problem.solve(prefer=[red])

Errors: ``prefsched.BadInput`` (bad instance, sentence with no preference in it, bad plans or
arguments; the CLI's message), ``prefsched.SolverUnavailable`` (CP-SAT asked for but its library
does not load), both subclasses of ``prefsched.Error``. Long calls release the GIL; Ctrl-C stops
them and the best found so far is returned.

The OR-Tools CP-SAT library is the one of the ``ortools==9.15.6755`` wheel (a dependency), or the
file named by ``PREFSCHED_ORTOOLS_LIB``, or ``third_party/ortools`` of the clone it was built in
(``scripts/fetch-ortools``); without any, ``backend="auto"`` runs Pumpkin with a warning.
"""

from __future__ import annotations

import importlib.util
import os
from pathlib import Path


def _find_ortools() -> None:
    """Point the native module at the ortools wheel's CP-SAT library, unless told otherwise.

    Looks the package up without importing it (its Python part is not needed)."""
    if os.environ.get("PREFSCHED_ORTOOLS_LIB"):
        return
    try:
        spec = importlib.util.find_spec("ortools")
    except (ImportError, ValueError):
        return
    for folder in (spec.submodule_search_locations or []) if spec else []:
        lib = Path(folder) / ".libs" / "libortools.so.9"
        if lib.is_file():
            os.environ["PREFSCHED_ORTOOLS_LIB"] = str(lib)
            return


_find_ortools()

from ._prefsched import (  # noqa: E402
    ORTOOLS_LIB_ENV,
    ORTOOLS_VERSION,
    BadInput,
    Error,
    PlanSet,
    Preference,
    Problem,
    Schedule,
    Session,
    SolverUnavailable,
    cpsat_library,
    translate,
)

__all__ = [
    "BadInput",
    "Error",
    "ORTOOLS_LIB_ENV",
    "ORTOOLS_VERSION",
    "PlanSet",
    "Preference",
    "Problem",
    "Schedule",
    "Session",
    "SolverUnavailable",
    "cpsat_library",
    "translate",
]
