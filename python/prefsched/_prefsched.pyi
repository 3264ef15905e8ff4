"""Type stubs of prefsched's native module (crates/python)."""

from __future__ import annotations

from os import PathLike
from typing import Any, Callable, Dict, Iterator, List, Mapping, Optional, Sequence, Union, overload

ORTOOLS_VERSION: str
ORTOOLS_LIB_ENV: str

class Error(Exception):
    """Base class of prefsched's errors."""

class BadInput(Error):
    """What was given is wrong (instance, sentence, plans, arguments); the CLI's message."""

class SolverUnavailable(Error):
    """The solver asked for cannot be used here (the CP-SAT library did not load)."""

PreferenceLike = Union[str, "Preference", Mapping[str, Any]]
"""A sentence (read offline), a `Preference` from `translate`, or a dict in the `meaning`
format (e.g. ``{"kind": "late", "tasks": {"low_stock": True}}``)."""

class Preference:
    """What one sentence was understood as (usually one preference, sometimes several)."""

    @property
    def sentence(self) -> str: ...
    @property
    def echo(self) -> str:
        """What was understood, in plain words."""
    @property
    def echoes(self) -> List[str]: ...
    @property
    def meaning(self) -> Union[Dict[str, Any], List[Dict[str, Any]], None]:
        """The typed template: a dict for one preference, a list when several."""
    @property
    def weight(self) -> int: ...
    @property
    def hard(self) -> bool: ...
    @property
    def notes(self) -> List[str]:
        """From `Session.say`: a repeat of, or an opposite pull to, a preference in force."""

class Schedule:
    """One schedule, checked by prefsched's independent checker."""

    @property
    def makespan(self) -> int: ...
    @property
    def status(self) -> Optional[str]:
        """The solver's status for the run that found it ("optimal", "feasible", …)."""
    @property
    def starts(self) -> Dict[str, int]:
        """Task id → start."""
    @property
    def ends(self) -> Dict[str, int]:
        """Task id → end."""
    @property
    def penalties(self) -> Dict[str, int]:
        """Preference (its sentence; "sentence (2)" for a second one of it) → raw penalty λ."""
    @property
    def satisfaction(self) -> Dict[str, Optional[float]]:
        """Preference → satisfaction (1.0: its best within the bound; 0.0: as without it;
        above 1.0 only where the time-boxed probe for its best was cut short and this plan beat
        it)."""
    @property
    def preferences(self) -> List[Dict[str, Any]]: ...
    @property
    def description(self) -> Optional[str]:
        """What sets it apart from the other plans shown with it (select, sessions)."""
    @property
    def round(self) -> Optional[int]: ...
    @property
    def interrupted(self) -> bool:
        """Whether Ctrl-C stopped the run that found it."""
    def to_dict(self) -> Dict[str, Any]:
        """The schedule JSON of docs/formats.md."""
    def to_json(self) -> str: ...
    def gantt_svg(self, color_by: Optional[str] = None) -> str: ...
    def to_pandas(self) -> Any:
        """One row per task as a pandas DataFrame (needs pandas)."""
    def __eq__(self, other: object) -> bool:
        """The same problem, and every task with the same agent, start and end."""
    def __hash__(self) -> int: ...

class PlanSet:
    """The plans of `Problem.diverse`; iterating goes over `all`."""

    @property
    def t_opt(self) -> int: ...
    @property
    def t_opt_status(self) -> str: ...
    @property
    def bound(self) -> int: ...
    @property
    def best(self) -> List[Schedule]: ...
    @property
    def all(self) -> List[Schedule]: ...
    @property
    def rounds(self) -> List[Dict[str, Any]]: ...
    @property
    def stopped(self) -> bool: ...
    @property
    def backend(self) -> str: ...
    def __len__(self) -> int: ...
    @overload
    def __getitem__(self, i: int) -> Schedule: ...
    @overload
    def __getitem__(self, i: slice) -> List[Schedule]: ...
    def __iter__(self) -> Iterator[Schedule]: ...

class Problem:
    """A task-allocation problem: agents, tasks with features, the HTN."""

    @staticmethod
    def load(path: Union[str, PathLike[str]]) -> Problem: ...
    @staticmethod
    def from_json(text: str) -> Problem: ...
    @staticmethod
    def from_dict(d: Mapping[str, Any]) -> Problem: ...
    def __eq__(self, other: object) -> bool:
        """The same instance (agents, tasks, features, HTN)."""
    def __hash__(self) -> int: ...
    @property
    def name(self) -> str: ...
    @property
    def tasks(self) -> List[Dict[str, Any]]: ...
    @property
    def agents(self) -> List[Dict[str, Any]]: ...
    @property
    def features(self) -> Dict[str, List[Any]]: ...
    @property
    def lower_bound(self) -> int: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def solve(
        self,
        time_limit: Optional[float] = None,
        backend: str = "auto",
        workers: Optional[int] = None,
        seed: int = 0,
        prefer: Optional[Sequence[PreferenceLike]] = None,
        alpha: float = 1.2,
    ) -> Schedule: ...
    def diverse(
        self,
        k: int = 10,
        alpha: float = 1.2,
        round_time: Optional[float] = None,
        round_dtime: Optional[float] = None,
        seed: int = 0,
        prefer: Optional[Sequence[PreferenceLike]] = None,
        backend: str = "auto",
        workers: Optional[int] = None,
        time_limit: Optional[float] = None,
        progress: Optional[Callable[[Dict[str, Any]], Any]] = None,
    ) -> PlanSet: ...
    def select(
        self,
        plans: Union[PlanSet, Sequence[Union[Schedule, Mapping[str, Any]]]],
        features: Optional[Sequence[str]] = None,
        n: int = 20,
        method: str = "cluster",
        seed: int = 0,
        prefer: Optional[Sequence[PreferenceLike]] = None,
    ) -> List[Schedule]: ...

class Session:
    """One person's elicitation loop, stored in a SQLite file."""

    def __init__(
        self,
        db_path: Union[str, PathLike[str]],
        problem: Optional[Problem] = None,
        id: Optional[int] = None,
        name: str = "python",
        settings: Optional[Mapping[str, Any]] = None,
        translator: str = "offline",
    ) -> None: ...
    @property
    def id(self) -> int: ...
    @property
    def problem(self) -> Problem: ...
    @property
    def rounds(self) -> int: ...
    @property
    def shown(self) -> List[Schedule]: ...
    @property
    def preferences(self) -> List[Dict[str, Any]]: ...
    def run_round(
        self, progress: Optional[Callable[[Dict[str, Any]], Any]] = None
    ) -> List[Schedule]: ...
    def say(
        self, sentence: str, weight: Optional[int] = None, hard: Optional[bool] = None
    ) -> Preference: ...
    def pick(self, i: int) -> Schedule: ...
    def remove(self, index: int) -> None: ...
    def undo(self) -> Optional[int]: ...
    def edit(
        self, index: int, weight: Optional[int] = None, hard: Optional[bool] = None
    ) -> None: ...
    def why(self, i: int) -> List[str]: ...
    def pick_breaks(self) -> List[str]: ...
    def carried_left_out(self) -> Optional[str]: ...
    def export(self) -> Dict[str, Any]: ...

def translate(problem: Problem, sentence: str, translator: str = "offline") -> Preference: ...
def cpsat_library() -> Optional[str]:
    """The CP-SAT library this process loads, or None (then "auto" runs Pumpkin)."""
