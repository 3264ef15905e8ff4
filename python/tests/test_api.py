"""The Python API of prefsched (python/prefsched, crates/python): every call, on real solvers."""

from __future__ import annotations

import json
import threading
import _thread
from pathlib import Path

import pytest

import prefsched

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "data"
CASE_STUDY = DATA / "case-study.json"
RED = "Finish the red assembly as early as possible"
LOW = "Leave the low-stock parts for as late as possible"
# Short deterministic rounds: same seed, same plans.
QUICK = dict(k=3, round_dtime=0.05, seed=0)


@pytest.fixture(scope="module")
def problem() -> prefsched.Problem:
    return prefsched.Problem.load(CASE_STUDY)


@pytest.fixture(scope="module")
def plans(problem: prefsched.Problem) -> prefsched.PlanSet:
    return problem.diverse(**QUICK)


def assert_valid(problem: prefsched.Problem, s: prefsched.Schedule) -> None:
    """An independent look at a schedule from Python: every task once, its duration, one task
    at a time per agent, the HTN's sequences and precedences kept, the makespan its last end."""
    tasks = {t["id"]: t for t in problem.tasks}
    doc = s.to_dict()
    rows = doc["tasks"]
    assert sorted(r["id"] for r in rows) == sorted(tasks)
    by_agent: dict[str, list[tuple[int, int]]] = {}
    for r in rows:
        t = tasks[r["id"]]
        assert r["agent"] == t["agent"]
        assert r["start"] >= 0 and r["end"] - r["start"] == t["duration"]
        if t["duration"] > 0:
            by_agent.setdefault(r["agent"], []).append((r["start"], r["end"]))
    for lane in by_agent.values():
        lane.sort()
        for (_, end), (start, _) in zip(lane, lane[1:]):
            assert end <= start, f"overlap on a lane: {lane}"
    assert s.makespan == max(r["end"] for r in rows)
    assert s.starts == {r["id"]: r["start"] for r in rows}
    inst = problem.to_dict()
    for a, b in inst.get("precedences", []):
        assert s.ends[a] <= s.starts[b], f"{a} before {b}"

    def leaves(node):
        if isinstance(node, str):
            return [node]
        return [x for c in node["children"] for x in leaves(c)]

    def check(node):
        if isinstance(node, str):
            return
        kids = node["children"]
        if node["type"] == "sequential":
            for x, y in zip(kids, kids[1:]):
                assert max(s.ends[t] for t in leaves(x)) <= min(s.starts[t] for t in leaves(y))
        for c in kids:
            check(c)

    if "htn" in inst:
        check(inst["htn"])


def test_errors_form_one_hierarchy():
    assert issubclass(prefsched.BadInput, prefsched.Error)
    assert issubclass(prefsched.SolverUnavailable, prefsched.Error)
    assert issubclass(prefsched.Error, Exception)


def test_load_and_properties(problem):
    assert problem.name == "case-study"
    assert len(problem.tasks) == 44
    assert {a["kind"] for a in problem.agents} == {"human", "robot"}
    assert set(problem.features) == {"assembly", "inspection", "low_stock"}
    assert "red" in problem.features["assembly"]
    assert sorted(problem.features["low_stock"]) == [False, True]
    assert problem.lower_bound <= 217
    first = problem.tasks[0]
    assert set(first) == {"id", "agent", "duration", "features"}


def test_from_json_and_from_dict_read_the_same_problem(problem):
    text = CASE_STUDY.read_text()
    a = prefsched.Problem.from_json(text)
    b = prefsched.Problem.from_dict(json.loads(text))
    c = prefsched.Problem.from_dict(problem.to_dict())
    for other in (a, b, c):
        assert other.tasks == problem.tasks
        assert other.agents == problem.agents
        assert other.lower_bound == problem.lower_bound


def test_solve_proves_the_optimal_makespan(problem):
    s = problem.solve()
    assert s.makespan == 217
    assert s.status == "optimal"
    assert not s.interrupted
    assert_valid(problem, s)
    doc = s.to_dict()
    assert doc["makespan"] == 217 and doc["status"] == "optimal"
    assert json.loads(s.to_json()) == doc


@pytest.mark.parametrize("backend", ["cpsat", "pumpkin", "portfolio"])
def test_both_backends_prove_the_same_optimum(problem, backend):
    s = problem.solve(backend=backend, time_limit=60, workers=2)
    assert s.makespan == 217 and s.status == "optimal"
    doc = s.to_dict()
    assert doc["backend"] == backend
    assert doc["solver"] in ({"cpsat", "pumpkin"} if backend == "portfolio" else {backend})
    assert_valid(problem, s)


def test_auto_is_the_portfolio_for_one_solve(problem):
    doc = problem.solve().to_dict()
    assert doc["backend"] == "portfolio"
    assert doc["solver"] in {"cpsat", "pumpkin"}


def test_solve_with_preferences_reports_satisfaction(problem):
    red = prefsched.translate(problem, RED)
    s = problem.solve(prefer=[red, LOW], time_limit=20)
    assert_valid(problem, s)
    doc = s.to_dict()
    assert s.makespan <= doc["bound"] == int(1.2 * 217)
    assert set(s.satisfaction) == {RED, LOW}
    assert set(s.penalties) == {RED, LOW}
    for p in s.preferences:
        assert p["penalty"] == s.penalties[p["origin"]]
        sat = p["satisfaction"]
        assert sat is not None and sat <= 1.0 + 1e-9
        # satisfaction = (baseline − λ) / (baseline − best): the numbers behind it.
        if p["baseline"] != p["best"]:
            expect = (p["baseline"] - p["penalty"]) / (p["baseline"] - p["best"])
            assert abs(sat - expect) < 1e-9
    # Red as early as possible alone: its best within the bound.
    alone = problem.solve(prefer=[RED], time_limit=20)
    assert alone.satisfaction[RED] == pytest.approx(1.0)


def test_prefer_accepts_meaning_dicts(problem):
    s = problem.solve(prefer=[{"kind": "late", "tasks": {"low_stock": True}}], time_limit=20)
    assert list(s.satisfaction) == ["prefer[0]"]
    assert s.satisfaction["prefer[0]"] == pytest.approx(1.0)


def test_translate_echoes_and_gives_the_meaning(problem):
    p = prefsched.translate(problem, RED)
    assert "assembly = red" in p.echo and "early" in p.echo
    assert p.meaning["kind"] == "early"
    assert p.meaning["tasks"] == {"assembly": "red"}
    assert p.weight == 1 and not p.hard
    assert p.sentence == RED


@pytest.mark.parametrize("nonsense", [")", "   ", "...!?", "\u200b\u200b", "the and of it"])
def test_nonsense_is_refused(problem, nonsense):
    with pytest.raises(prefsched.BadInput, match="no preference|could not understand|empty"):
        prefsched.translate(problem, nonsense)
    with pytest.raises(prefsched.BadInput):
        problem.solve(prefer=[nonsense])


def test_bad_arguments_are_bad_input(problem, plans):
    with pytest.raises(prefsched.BadInput, match="translator"):
        prefsched.translate(problem, RED, translator="oracle")
    with pytest.raises(prefsched.BadInput, match="alpha"):
        problem.solve(alpha=0.5)
    with pytest.raises(prefsched.BadInput, match="backend"):
        problem.solve(backend="gurobi")
    with pytest.raises(prefsched.BadInput, match="time_limit"):
        problem.solve(time_limit=-1)
    with pytest.raises(prefsched.BadInput, match="not one string"):
        problem.solve(prefer=RED)
    with pytest.raises(prefsched.BadInput, match="round_time or round_dtime"):
        problem.diverse(round_time=1, round_dtime=1)
    with pytest.raises(prefsched.BadInput, match="method"):
        problem.select(plans, method="best")
    with pytest.raises(prefsched.BadInput, match="feature"):
        problem.select(plans, features=["colour"])
    with pytest.raises(prefsched.BadInput, match="color_by"):
        plans.best[0].gantt_svg(color_by="colour")


def test_diverse_returns_checked_plans_within_the_bound(problem, plans):
    assert plans.t_opt == 217 and plans.t_opt_status == "optimal"
    assert plans.bound == int(1.2 * 217)
    assert len(plans.rounds) == QUICK["k"] + 1
    assert len(plans) == len(plans.all) >= len(plans.best) >= 2
    starts = [tuple(sorted(s.starts.items())) for s in plans]
    assert len(set(starts)) == len(starts), "distinct plans"
    for s in plans:
        assert s.makespan <= plans.bound
        assert_valid(problem, s)
    assert plans[0].makespan == plans.all[0].makespan
    assert plans[-1].starts == plans.all[-1].starts
    with pytest.raises(IndexError):
        plans[len(plans)]


def test_diverse_is_deterministic_with_a_deterministic_budget(problem, plans):
    again = problem.diverse(**QUICK)
    assert [s.starts for s in again] == [s.starts for s in plans]


def test_diverse_reports_progress(problem):
    seen = []
    problem.diverse(k=2, round_dtime=0.05, progress=seen.append)
    assert [e["round"] for e in seen] == [0, 1, 2]
    assert all(e["of"] == 2 and e["plans"] >= 1 for e in seen)


def test_select_is_deterministic_and_describes_each_plan(problem):
    many = problem.diverse(k=6, round_dtime=0.05, seed=0)
    assert len(many) >= 20
    a = problem.select(many, n=20, seed=0)
    b = problem.select(many, n=20, seed=0)
    assert len(a) == 20
    assert [s.starts for s in a] == [s.starts for s in b]
    for s in a:
        assert_valid(problem, s)
        assert s.description
        assert s.makespan <= many.bound
    # A plain list of schedules or of schedule dicts selects the same plans.
    c = problem.select(many.all, n=20, seed=0)
    d = problem.select([s.to_dict() for s in many.all], n=20, seed=0)
    assert [s.starts for s in c] == [s.starts for s in a]
    assert [s.starts for s in d] == [s.starts for s in a]


def test_select_with_preferences_leads_with_satisfaction(problem, plans):
    chosen = problem.select(plans, n=3, method="topk", prefer=[RED])
    assert len(chosen) == 3
    for s in chosen:
        assert set(s.satisfaction) == {RED}
    best = max(s.satisfaction[RED] for s in plans_with(problem, plans, RED))
    assert chosen[0].satisfaction[RED] == pytest.approx(best)


def plans_with(problem, plans, sentence):
    return problem.select(plans, n=len(plans), method="topk", prefer=[sentence])


def test_bad_plans_are_bad_input(problem, plans):
    with pytest.raises(prefsched.BadInput, match="no plans"):
        problem.select([])
    broken = plans.best[0].to_dict()
    broken["tasks"] = broken["tasks"][1:]
    with pytest.raises(prefsched.BadInput):
        problem.select([broken])
    with pytest.raises(prefsched.BadInput):
        problem.select([{"tasks": "nope"}])
    with pytest.raises(prefsched.BadInput):
        problem.select(42)


def test_gantt_svg_and_pandas(problem, plans):
    s = plans.best[0]
    svg = s.gantt_svg()
    assert svg.lstrip().startswith("<svg") or "<svg" in svg[:200]
    assert "red" in s.gantt_svg(color_by="assembly")
    pd = pytest.importorskip("pandas")
    df = s.to_pandas()
    assert isinstance(df, pd.DataFrame)
    assert len(df) == len(problem.tasks)
    assert {"task", "agent", "start", "end", "duration", "assembly", "low_stock"} <= set(df.columns)
    assert (df["end"] - df["start"] == df["duration"]).all()
    assert df["end"].max() == s.makespan


def test_ctrl_c_returns_the_plans_found_so_far():
    big = prefsched.Problem.load(DATA / "instances" / "t150-high-s1.json")
    timer = threading.Timer(2.0, _thread.interrupt_main)
    timer.start()
    try:
        out = big.diverse(k=200, round_time=30)
    finally:
        timer.cancel()
    assert out.stopped
    assert len(out) >= 1
    for s in out:
        assert_valid(big, s)
        assert s.interrupted


def test_ctrl_c_stops_a_solve_and_returns_the_best_so_far():
    problem = prefsched.Problem.load(CASE_STUDY)
    three = [RED, LOW, "Let me do all my inspections in one go"]
    timer = threading.Timer(2.0, _thread.interrupt_main)
    timer.start()
    try:
        s = problem.solve(prefer=three, time_limit=300)
    finally:
        timer.cancel()
    assert s.interrupted
    assert s.status == "feasible"
    assert_valid(problem, s)
    assert s.makespan <= s.to_dict()["bound"]
    assert set(s.satisfaction) == set(three)


def test_time_limits_over_a_day_are_bad_input_not_a_panic(problem):
    for call in (
        lambda: problem.solve(time_limit=1e20),
        lambda: problem.diverse(k=1, round_time=1e300),
        lambda: problem.diverse(k=1, round_dtime=1e300),
        lambda: problem.diverse(k=1, time_limit=86_401),
    ):
        with pytest.raises(prefsched.BadInput, match="at most a day"):
            call()


def test_what_a_progress_callable_raises_is_raised(problem):
    calls = []

    def boom(event):
        calls.append(event)
        raise ValueError("boom")

    with pytest.raises(ValueError, match="boom"):
        problem.diverse(k=3, round_dtime=0.05, progress=boom)
    assert len(calls) == 1  # the first exception stops the run: no call after it

    def stop(event):
        raise KeyboardInterrupt

    # KeyboardInterrupt from the callable is Ctrl-C: the plans found so far come back.
    out = problem.diverse(k=3, round_dtime=0.05, progress=stop)
    assert out.stopped and len(out) >= 1
    assert len(out.rounds) < 4
    with pytest.raises(TypeError, match="callable"):
        problem.diverse(k=2, round_dtime=0.05, progress="not callable")


def test_one_sentence_saying_two_things_has_two_keys():
    tiny = prefsched.Problem.load(DATA / "tiny.json")
    both = "colour a before colour b and colour b before colour a"
    s = tiny.solve(prefer=[both])
    rows = s.preferences
    assert len(rows) == 2
    keys = [r["key"] for r in rows]
    assert keys == [both, f"{both} (2)"]
    assert set(s.satisfaction) == set(keys) == set(s.penalties)
    assert [s.satisfaction[k] for k in keys] == [r["satisfaction"] for r in rows]


def test_hard_on_a_kind_that_cannot_hold_as_a_rule_is_bad_input(problem):
    early = {"kind": "early", "tasks": {"assembly": "red"}, "hard": True}
    with pytest.raises(prefsched.BadInput, match="cannot be hard"):
        problem.solve(prefer=[early])
    with pytest.raises(prefsched.BadInput, match="cannot be hard"):
        problem.diverse(k=1, round_dtime=0.05, prefer=[early])


def test_numpy_numbers_are_json_and_nan_names_its_field():
    np = pytest.importorskip("numpy")
    p = prefsched.Problem.load(DATA / "tiny.json")
    d = p.to_dict()
    d["tasks"][0]["duration"] = np.int64(d["tasks"][0]["duration"])
    assert prefsched.Problem.from_dict(d) == p
    d["tasks"][0]["duration"] = float("nan")
    with pytest.raises(prefsched.BadInput, match=r"tasks\[0\]\.duration: nan"):
        prefsched.Problem.from_dict(d)
    sat = p.solve(prefer=[{"kind": "early", "tasks": {"check": np.bool_(True)}}]).satisfaction
    assert list(sat.values()) == [pytest.approx(1.0)]


def test_interrupts_in_argument_conversion_are_not_bad_input():
    class Stop(dict):
        def items(self):
            raise KeyboardInterrupt

    class StopList(list):
        def __iter__(self):
            raise KeyboardInterrupt

    p = prefsched.Problem.load(DATA / "tiny.json")
    with pytest.raises(KeyboardInterrupt):
        prefsched.Problem.from_dict(Stop(p.to_dict()))
    with pytest.raises(KeyboardInterrupt):
        p.solve(prefer=StopList(["Finish colour a first"]))
    with pytest.raises(prefsched.BadInput, match="a list of sentences"):
        p.solve(prefer=3)


def test_problems_and_schedules_compare_by_value_and_pickle(problem):
    import copy
    import pickle

    again = prefsched.Problem.load(CASE_STUDY)
    assert again == problem and hash(again) == hash(problem) and again is not problem
    assert prefsched.Problem.load(DATA / "tiny.json") != problem
    s = problem.solve(time_limit=10, workers=1)
    t = problem.solve(time_limit=10, workers=1)
    assert s == t and hash(s) == hash(t)
    for copied in (pickle.loads(pickle.dumps(s)), copy.deepcopy(s)):
        assert copied == s and copied.to_dict() == s.to_dict()
    assert pickle.loads(pickle.dumps(problem)) == problem
    # An unpickled schedule is checked again: a broken one is refused.
    broken = s.to_dict()
    broken["tasks"][0]["start"] = -5
    with pytest.raises(prefsched.BadInput):
        prefsched.Schedule._from_json(problem, json.dumps(broken))


def test_plan_sets_slice_and_count_their_rounds(problem, plans):
    assert [x.to_dict() for x in plans[1:3]] == [plans[1].to_dict(), plans[2].to_dict()]
    assert len(plans[::-1]) == len(plans) and plans[::-1][0] == plans[-1]
    assert f"{len(plans.rounds)} rounds" in repr(plans)
    with pytest.raises(IndexError):
        plans[2**70]


def red_finish(problem, s):
    red = [t["id"] for t in problem.tasks if t["features"].get("assembly") == "red"]
    return max(s.ends[t] for t in red)


def test_select_shows_only_plans_that_meet_the_hard_preferences(problem, plans):
    finishes = sorted(red_finish(problem, s) for s in plans)
    deadline = finishes[len(finishes) // 2]
    meeting = sum(1 for s in plans if red_finish(problem, s) <= deadline)
    assert meeting >= 1
    rule = f"The red assembly must be finished by {deadline}"
    chosen = problem.select(plans, n=len(plans), method="topk", prefer=[rule])
    assert len(chosen) == meeting
    assert all(red_finish(problem, s) <= deadline for s in chosen)
    # Each chosen plan keeps where it came from.
    for s in chosen:
        assert s.status in ("optimal", "feasible")
        assert s.round is not None
    with pytest.raises(prefsched.BadInput, match="hard preferences"):
        problem.select(plans, prefer=[f"The red assembly must be finished by {finishes[0] - 1}"])


def test_a_plan_among_many_is_optimal_only_when_proven_of_optimal_makespan(problem, plans):
    for s in plans:
        proven = plans.t_opt_status == "optimal" and s.makespan == plans.t_opt
        assert s.status == ("optimal" if proven else "feasible")
    weighed = problem.diverse(**QUICK, prefer=[RED])
    assert all(s.status == "feasible" for s in weighed)


def test_select_counts_a_plan_given_twice_once(problem, plans):
    s = plans[0]
    shown = problem.select([s, s, s], n=2)
    assert len(shown) == 1 and shown[0] == s


def test_features_named_like_columns_keep_the_columns():
    pytest.importorskip("pandas")
    p = prefsched.Problem.load(DATA / "tiny.json")
    d = p.to_dict()
    for t in d["tasks"]:
        t["features"]["start"] = "x"
        t["features"]["feature:start"] = "y"
    q = prefsched.Problem.from_dict(d)
    s = q.solve()
    df = s.to_pandas()
    assert list(df["start"]) == [s.starts[t] for t in df["task"]]
    # Each feature keeps a column of its own, whatever it is named.
    assert {set(df[c]).pop() for c in df.columns if "start" in c and c != "start"} == {"x", "y"}


def test_diverse_names_conflicting_hard_preferences():
    tiny = prefsched.Problem.load(DATA / "tiny.json")
    a = "The colour a tasks must be done by 7"
    b = "The colour b tasks must be done by 7"
    with pytest.raises(prefsched.Error, match="cannot all hold together") as e:
        tiny.diverse(k=2, round_dtime=0.05, prefer=[a, b])
    assert a in str(e.value) and b in str(e.value)


def test_select_refuses_plans_of_another_problem(plans):
    tiny = prefsched.Problem.load(DATA / "tiny.json")
    with pytest.raises(prefsched.BadInput, match="another problem"):
        tiny.select(plans, n=2)
