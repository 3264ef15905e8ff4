"""prefsched.Session: the terminal session's loop from Python, stored in SQLite."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import prefsched

ROOT = Path(__file__).resolve().parents[2]
CASE_STUDY = ROOT / "data" / "case-study.json"
RED = "Finish the red assembly as early as possible"
SETTINGS = {
    "k": 2,
    "round_limit": {"deterministic": 0.05},
    "seed_limit": {"deterministic": 0.5},
    "aim": 4,
    "shown": 5,
}


@pytest.fixture(scope="module")
def problem() -> prefsched.Problem:
    return prefsched.Problem.load(CASE_STUDY)


def test_a_whole_loop(tmp_path: Path, problem):
    db = tmp_path / "sessions.db"
    s = prefsched.Session(db, problem, settings=SETTINGS)
    assert s.rounds == 0 and s.shown == []
    events = []
    shown = s.run_round(progress=events.append)
    assert 1 <= len(shown) <= 5 and s.rounds == 1
    assert events and all(e["round"] == 0 for e in events)
    for plan in shown:
        assert plan.description
        assert plan.makespan <= int(1.2 * 217)
    said = s.say(RED)
    assert "assembly = red" in said.echo
    assert s.preferences[0]["origin"] == RED
    shown = s.run_round()
    assert s.rounds == 2
    for plan in shown:
        sat = plan.satisfaction[RED]
        assert sat is not None and sat <= 1.0 + 1e-9
    picked = s.pick(0)
    assert picked.starts == shown[0].starts
    doc = s.export()
    assert doc["chosen"]["schedule"]["makespan"] == picked.makespan
    assert doc["chosen"]["schedule"]["tasks"] == picked.to_dict()["tasks"]
    assert [u["text"] for u in doc["utterances"]] == [RED]
    assert len(doc["rounds"]) == 2
    json.dumps(doc)

    # The same session, opened again by id: what was stored.
    again = prefsched.Session(db, id=s.id)
    assert again.rounds == 2
    assert [p.starts for p in again.shown] == [p.starts for p in shown]
    assert again.export()["chosen"] == doc["chosen"]


def test_a_session_in_memory(problem):
    s = prefsched.Session(":memory:", problem, settings=SETTINGS)
    assert len(s.run_round()) >= 1
    assert s.export()["rounds"]


def test_weight_and_hard_replace_what_the_sentence_says(tmp_path: Path, problem):
    s = prefsched.Session(tmp_path / "s.db", problem, settings=SETTINGS)
    p = s.say(RED, weight=3)
    assert p.weight == 3
    assert s.preferences[0]["weight"] == 3
    d = s.say("The red assembly must be finished by 150", hard=True)
    assert d.hard and s.preferences[1]["hard"]


def test_session_bad_input(tmp_path: Path, problem):
    db = tmp_path / "s.db"
    with pytest.raises(prefsched.BadInput, match="problem= .* or id="):
        prefsched.Session(db)
    with pytest.raises(prefsched.BadInput, match="not both"):
        prefsched.Session(db, problem, id=1)
    with pytest.raises(prefsched.BadInput, match="no session 99"):
        prefsched.Session(db, id=99)
    with pytest.raises(prefsched.BadInput, match="unknown field"):
        prefsched.Session(db, problem, settings={"rounds": 3})
    with pytest.raises(prefsched.BadInput, match="k must be at most"):
        prefsched.Session(db, problem, settings={"k": 5000})
    s = prefsched.Session(db, problem, settings=SETTINGS)
    with pytest.raises(prefsched.BadInput, match="no round"):
        s.pick(0)
    with pytest.raises(prefsched.BadInput):
        s.say(")")
    assert s.preferences == []
    s.run_round()
    with pytest.raises(prefsched.BadInput, match="no shown plan 99"):
        s.pick(99)
    with pytest.raises(prefsched.BadInput, match="no shown plan -99"):
        s.pick(-99)
    assert s.pick(-1) == s.shown[-1]  # negative counts from the end, as a list's index
    not_a_db = tmp_path / "text.db"
    not_a_db.write_text("hello, this is not SQLite" * 100)
    with pytest.raises(prefsched.BadInput):
        prefsched.Session(not_a_db, problem)


def test_progress_events_are_dicts_of_numbers(problem):
    s = prefsched.Session(":memory:", problem, settings=SETTINGS)
    events = []
    s.run_round(progress=events.append)
    assert events[0] == {"event": "Started", "steps": events[0]["steps"], "round": 0}
    assert events[-1]["event"] == "Finished" and events[-1]["seconds"] > 0
    done = [e for e in events if e["event"] == "SolveDone"]
    assert done and all(isinstance(e["plans"], int) and e["plans"] >= 1 for e in done)
    assert {e["event"] for e in events} <= {
        "Started", "SolveStarted", "SolveDone", "Aiming", "Aimed", "Selecting", "Finished"
    }
    # Aimed solves report as each finishes: 1, 2, ... of all of them.
    aimed = [(e["done"], e["of"]) for e in events if e["event"] == "Aimed"]
    assert aimed, "the round aims at the preferences not said yet"
    assert aimed == [(d, aimed[0][1]) for d in range(1, len(aimed) + 1)]
    assert aimed[-1][0] == aimed[-1][1], "every aimed solve is reported"


def test_a_session_used_while_another_thread_runs_a_round_says_it_is_busy():
    import threading
    import time

    big = prefsched.Problem.load(ROOT / "data" / "instances" / "t150-high-s1.json")
    s = prefsched.Session(":memory:", big, settings={
        "k": 2, "round_limit": {"deterministic": 0.2}, "seed_limit": {"deterministic": 0.5}, "aim": 0,
    })
    worker = threading.Thread(target=s.run_round)
    worker.start()
    # Ask until the round has begun: a fixed sleep raced the round on a fast moment (the
    # round can end within it, and then nothing is busy). Before the round takes the
    # session, the answer is 0 rounds; while it runs, "busy"; the round lasts well beyond
    # one polling step.
    busy = None
    try:
        while worker.is_alive() and busy is None:
            try:
                if s.rounds != 0:
                    break
            except prefsched.Error as e:
                busy = e
            time.sleep(0.005)
    finally:
        worker.join(timeout=300)
    assert busy is not None, "the round ended before the session was ever seen busy"
    assert "busy" in str(busy)
    assert not worker.is_alive()
    assert s.rounds == 1


def test_a_database_path_that_cannot_be_one_is_bad_input(tmp_path: Path, problem):
    with pytest.raises(prefsched.BadInput, match="does not exist"):
        prefsched.Session(tmp_path / "no" / "such" / "s.db", problem)
    with pytest.raises(prefsched.BadInput, match="is a folder"):
        prefsched.Session(tmp_path, problem)
    with pytest.raises(prefsched.BadInput, match="at most a day"):
        prefsched.Session(":memory:", problem, settings={"round_limit": {"wall_seconds": 1e300}})


def test_a_round_with_conflicting_hard_preferences_names_them():
    tiny = prefsched.Problem.load(ROOT / "data" / "tiny.json")
    s = prefsched.Session(":memory:", tiny, settings={"k": 2, "round_limit": {"deterministic": 0.05}})
    a = s.say("The colour a tasks must be done by 7")
    b = s.say("The colour b tasks must be done by 7")
    assert a.hard and b.hard
    with pytest.raises(prefsched.Error, match="cannot all hold together") as e:
        s.run_round()
    assert a.sentence in str(e.value) and b.sentence in str(e.value)
    assert s.rounds == 0 and len(s.preferences) == 2  # the session is kept as it was


def test_preferences_can_be_taken_back_edited_and_explained(problem):
    s = prefsched.Session(":memory:", problem, settings=SETTINGS)
    red = s.say(RED)
    assert red.notes == []
    again = s.say("The red tasks first")
    assert any("in force already" in n for n in again.notes), again.notes
    assert s.undo() == 1
    assert [p["index"] for p in s.preferences] == [0]
    late = s.say("Leave the low-stock parts for as late as possible")
    assert late.notes == []
    s.edit(2, weight=3)
    by_index = {p["index"]: p for p in s.preferences}
    assert by_index[2]["weight"] == 3 and by_index[0]["weight"] == 1
    s.remove(0)
    assert [p["index"] for p in s.preferences] == [2]
    with pytest.raises(prefsched.BadInput, match="no preference 0 in force"):
        s.remove(0)
    with pytest.raises(prefsched.BadInput, match="no round"):
        s.why(0)
    s.run_round()
    lines = s.why(0)
    assert len(lines) == 1 and lines[0].startswith("without “Leave the low-stock parts"), lines
    with pytest.raises(prefsched.BadInput, match="no shown plan"):
        s.why(99)


def test_a_rule_said_after_the_pick_is_said_and_the_next_round_says_why(problem):
    s = prefsched.Session(":memory:", problem, settings=SETTINGS)
    shown = s.run_round()

    def red_end(plan) -> int:
        return max(t["end"] for t in plan.to_dict()["tasks"] if t["id"].startswith("red"))

    late = max(range(len(shown)), key=lambda k: red_end(shown[k]))
    end = red_end(shown[late])
    assert end > 100
    s.pick(late)
    assert s.pick_breaks() == [] and s.carried_left_out() is None
    s.say(f"The red assembly must be finished by {end - 1}")
    breaks = s.pick_breaks()
    assert len(breaks) == 1 and f"the last at {end}" in breaks[0], breaks
    s.run_round()
    why = s.carried_left_out()
    assert why is not None and why.startswith("your pick of the last round is not shown"), why
