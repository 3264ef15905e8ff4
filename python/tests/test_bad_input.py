"""Every kind of bad instance raises prefsched.BadInput with the CLI's message (naming the file
and the field), from a file, from JSON text and from a dict; nothing else is raised."""

from __future__ import annotations

import copy
import json
import os
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

import prefsched

BASE = {
    "name": "tiny",
    "agents": [{"id": "human", "kind": "human"}, {"id": "robot1", "kind": "robot"}],
    "tasks": [
        {"id": "a", "agent": "human", "duration": 3, "features": {"assembly": "red"}},
        {"id": "b", "agent": "robot1", "duration": 2, "features": {"assembly": "blue"}},
        {"id": "c", "agent": "human", "duration": 4, "features": {"assembly": "red"}},
    ],
    "precedences": [["a", "b"]],
    "htn": {"type": "sequential", "name": "root", "children": ["b", "c"]},
}


def with_(**paths):
    """BASE with each `path=value` set (path: dotted, list indices as numbers)."""
    v = copy.deepcopy(BASE)
    for path, value in paths.items():
        keys = [int(k) if k.isdigit() else k for k in path.split("__")]
        node = v
        for k in keys[:-1]:
            node = node[k]
        node[keys[-1]] = value
    return v


# (instance, phrases the message must hold)
BAD = {
    "unknown agent": (with_(tasks__1__agent="robot9"), ["tasks[1].agent", "robot9"]),
    "duplicate task id": (with_(tasks__2__id="a"), ["tasks[2].id", "duplicate"]),
    "duplicate agent id": (with_(agents__1__id="human"), ["agents[1].id", "duplicate"]),
    "negative duration": (with_(tasks__0__duration=-4), ["tasks[0].duration", "negative"]),
    "fractional duration": (with_(tasks__0__duration=2.5), ["tasks[0].duration"]),
    "duration as text": (with_(tasks__0__duration="3"), ["tasks[0].duration"]),
    "unknown task in precedence": (with_(precedences__0__1="zz"), ["precedences[0][1]", "zz"]),
    "unknown task in htn": (with_(htn__children__1="zz"), ["htn.children[1]", "zz"]),
    "task twice in htn": (with_(htn__children__1="b"), ["htn.children[1]", "b"]),
    "empty htn node": (
        with_(htn__children__1={"type": "parallel", "children": []}),
        ["htn.children[1]", "at least one child"],
    ),
    "precedence cycle": (with_(precedences=[["a", "b"], ["c", "a"]]), ["cycle", "a -> b -> c -> a"]),
    "float feature": (with_(tasks__0__features__weight=1.5), ["tasks[0].features.weight"]),
    "list feature": (with_(tasks__0__features__x=[1]), ["tasks[0].features.x"]),
    "vocabulary of no feature": (
        with_(vocabulary={"colour": ["hue"]}),
        ["vocabulary.colour", 'unknown feature "colour"'],
    ),
    "missing fields": ({"name": "x"}, ["agents", "tasks", "missing"]),
    "not an object": ([1, 2, 3], []),
}


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_instance_file_raises_bad_input(tmp_path: Path, name: str):
    instance, phrases = BAD[name]
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(instance))
    with pytest.raises(prefsched.BadInput) as e:
        prefsched.Problem.load(path)
    msg = str(e.value)
    assert "bad.json" in msg, msg
    for phrase in phrases:
        assert phrase in msg, f"{phrase!r} in {msg}"
    for make in (lambda: prefsched.Problem.from_json(json.dumps(instance)),
                 lambda: prefsched.Problem.from_dict(instance)):
        with pytest.raises(prefsched.BadInput) as e:
            make()
        for phrase in phrases:
            assert phrase in str(e.value)


def test_every_problem_is_reported_at_once():
    bad = with_(tasks__0__duration=-1, tasks__1__agent="nobody", precedences__0__0="ghost")
    with pytest.raises(prefsched.BadInput) as e:
        prefsched.Problem.from_dict(bad)
    for phrase in ["tasks[0].duration", "tasks[1].agent", "precedences[0][0]"]:
        assert phrase in str(e.value)


def test_malformed_json_gives_line_and_column(tmp_path: Path):
    path = tmp_path / "bad.json"
    path.write_text('{\n  "agents": [,\n}')
    with pytest.raises(prefsched.BadInput, match=r"bad\.json:2:.*malformed JSON"):
        prefsched.Problem.load(path)
    with pytest.raises(prefsched.BadInput, match="malformed JSON"):
        prefsched.Problem.from_json("{")


def test_missing_file_and_non_json_dict(tmp_path: Path):
    with pytest.raises(prefsched.BadInput, match="nonexistent"):
        prefsched.Problem.load("/nonexistent/instance.json")
    with pytest.raises(prefsched.BadInput, match="not JSON data"):
        prefsched.Problem.from_dict({"name": object()})


def test_the_base_instance_is_valid_and_solves_on_both_backends():
    p = prefsched.Problem.from_dict(BASE)
    for backend in ("cpsat", "pumpkin"):
        assert p.solve(backend=backend).makespan == 9


def run_without_cpsat(code: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, PREFSCHED_ORTOOLS_LIB="/nonexistent/libortools.so.9")
    return subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)


def test_without_the_cpsat_library():
    code = f"""
import json, warnings, prefsched
p = prefsched.Problem.from_dict(json.loads({json.dumps(BASE)!r}))
assert prefsched.cpsat_library() is None
try:
    p.solve(backend="cpsat")
    raise SystemExit("cpsat ran without its library")
except prefsched.SolverUnavailable as e:
    assert "libortools" in str(e) and "fetch-ortools" in str(e), e
with warnings.catch_warnings(record=True) as w:
    warnings.simplefilter("always")
    s = p.solve()
assert s.makespan == 9 and s.to_dict()["backend"] == "pumpkin"
assert any("pumpkin" in str(x.message) for x in w), [str(x.message) for x in w]
print("ok")
"""
    out = run_without_cpsat(code)
    assert out.returncode == 0 and "ok" in out.stdout, out.stderr


def test_cpsat_library_is_the_pinned_one():
    lib = prefsched.cpsat_library()
    assert lib is not None and lib.endswith("libortools.so.9")
    assert prefsched.ORTOOLS_VERSION == "9.15.6755"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        prefsched.Problem.from_dict(BASE).solve()  # no fallback warning with CP-SAT
