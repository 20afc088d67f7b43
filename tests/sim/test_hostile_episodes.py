"""Hostile policies, perceptions and physics: every fault ends an episode as a reported failure.

The reproducers of issue 19 (item 7) as plain tests, then a bounded hypothesis fuzz of
:func:`knotgraph_sim.run_episode` with policies that raise, return garbage, NaN, huge
coordinates or unknown names, and the ``knotgraph-sim`` command line's error paths.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

pytest.importorskip("pybullet")

import pybullet

import knotgraph
from knotgraph import ArmAction, BimanualAction, Configuration, PlannerState
from knotgraph.exceptions import (
    InvalidActionError,
    KnotGraphError,
    ResultsFileError,
    UnknownReferenceError,
)
from knotgraph_sim import (
    Decision,
    EpisodeResult,
    ExecutionPlan,
    Executor,
    FailureMode,
    Observation,
    Robot,
    Scene,
    builtin_knot,
    run_episode,
)
from knotgraph_sim._primitives import check_action

pytestmark = pytest.mark.sim

#: What a hostile episode may end with: success, the paper's modes, or a reported fault.
REPORTED = {None, *(str(m) for m in FailureMode)} - {"task-failed", "error"}


def _pin(x: float, y: float = 0.0) -> ArmAction:
    return ArmAction(x, y, 0.0, 0.0, 0.0, False)


#: A harmless action: both arms press (no motion) on the straight cable.
SAFE = BimanualAction(_pin(0.03), _pin(-0.03))


def _policy(*steps: Callable[[Scene, PlannerState], Any]) -> Callable[..., Any]:
    """A policy that plays `steps` in order, then says ``"done"``."""
    queue = list(steps)

    def policy(observation: Observation) -> Any:
        step = queue.pop(0) if queue else None
        return step(observation.scene, observation.state) if step else Decision("done")

    return policy


def _safe(scene: Scene, state: PlannerState) -> Decision:
    return Decision("node_deletion", SAFE, refine=False)


@contextmanager
def _fresh_temp(root: Path) -> Iterator[Path]:
    """Point the temporary folder at an empty `root` (and chdir there) for the duration."""
    root.mkdir(parents=True, exist_ok=True)
    saved, cwd = tempfile.tempdir, os.getcwd()
    tempfile.tempdir = str(root)
    os.chdir(root)
    try:
        yield root
    finally:
        tempfile.tempdir = saved
        os.chdir(cwd)


def _check(result: EpisodeResult, mode: str | None = "policy") -> None:
    assert isinstance(result, EpisodeResult)
    assert result.failure_mode == mode, (result.failure_mode, result.note)
    assert not result.success


# -- the reproducers ----------------------------------------------------------------------


@pytest.mark.parametrize(
    "exc",
    [ZeroDivisionError("boom"), RuntimeError("x"), KeyError("k"), pybullet.error("pb"), OSError()],
)
def test_a_raising_policy_is_a_reported_failure_with_the_record_kept(exc: Exception) -> None:
    def boom(scene: Scene, state: PlannerState) -> Decision:
        raise exc

    result = run_episode("straight", budget=3, policy=_policy(_safe, boom))
    _check(result)
    assert type(exc).__name__ in result.note
    assert [a["kind"] for a in result.actions] == ["node_deletion"]  # the first step is kept


@pytest.mark.parametrize("value", [None, 3, "reidemeister", {"kind": "done"}])
def test_a_policy_returning_something_else_than_a_decision_is_a_reported_failure(
    value: object,
) -> None:
    result = run_episode("straight", budget=3, policy=_policy(lambda s, t: value))
    _check(result)
    assert "not a Decision" in result.note


def test_unknown_cable_names_are_a_reported_failure() -> None:
    result = run_episode(
        "straight",
        budget=3,
        policy=_policy(lambda s, t: Decision("node_deletion", SAFE, cables=("zz", None))),
    )
    _check(result)
    assert "'zz'" in result.note and "not in the scene" in result.note


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
@pytest.mark.parametrize("field", ["x", "y", "theta", "dx", "dy"])
def test_a_non_finite_action_is_a_reported_failure(field: str, bad: float) -> None:
    arm = _pin(0.03)._replace(**{field: bad})  # type: ignore[arg-type]
    result = run_episode(
        "straight",
        budget=3,
        policy=_policy(lambda s, t: Decision("node_deletion", BimanualAction(arm, _pin(-0.03)))),
    )
    _check(result)
    assert f"right arm's {field}" in result.note and "not a finite number" in result.note


class _FarPerception:
    """Reads the scene exactly, but places every cable `offset` metres away."""

    def __init__(self, offset: float) -> None:
        self.offset = offset

    def observe(self, scene: Scene) -> Configuration:
        lines = scene.centrelines()
        d = self.offset
        b = scene.workspace.bounds
        return knotgraph.from_polylines(
            [line + np.array([d, d, 0.0]) for line in lines.values()],
            names=list(lines),
            bounds=(b.xmin + d, b.ymin + d, b.xmax + d, b.ymax + d),
        )


def test_a_perception_placing_the_cable_100_m_away_is_refused_before_the_arms_move() -> None:
    result = run_episode("straight", budget=3, perception=_FarPerception(100.0))
    _check(result)
    assert "outside the arms' reach" in result.note
    assert result.actions == []
    # Nothing ran after laying the cable (its settle is at most 1.5 s of simulated time).
    assert result.sim_time <= 1.5 + 1e-9


def test_a_huge_pull_is_refused_not_simulated() -> None:
    far = ArmAction(0.03, 0.0, 0.0, 100.0, 0.0, True)
    result = run_episode(
        "straight",
        budget=3,
        policy=_policy(lambda s, t: Decision("node_deletion", BimanualAction(far, _pin(-0.03)))),
    )
    _check(result)
    assert "right arm's motion's end (100.03, 0)" in result.note
    assert result.sim_time <= 1.5 + 1e-9


class _RaisingPerception:
    def observe(self, scene: Scene) -> Configuration:
        raise MemoryError("perception ran out")


class _NonePerception:
    def observe(self, scene: Scene) -> Configuration:
        return None  # type: ignore[return-value]


@pytest.mark.parametrize("perception", [_RaisingPerception(), _NonePerception()])
def test_a_broken_perception_is_a_reported_failure(perception: Any) -> None:
    result = run_episode("straight", budget=3, perception=perception)
    _check(result)


def test_a_physics_error_mid_episode_is_a_reported_failure_with_the_record_kept() -> None:
    def disconnect(scene: Scene, state: PlannerState) -> Decision:
        pybullet.disconnect(scene.client)  # the physics server goes away
        return _safe(scene, state)

    result = run_episode("straight", budget=4, policy=_policy(_safe, disconnect))
    _check(result, "sim")
    assert "error" in result.note  # pybullet.error's name
    assert len(result.actions) == 1


def test_a_raising_pull_guard_is_the_policys_failure() -> None:
    def guarded(scene: Scene, state: PlannerState) -> Decision:
        def guard(image: Any) -> bool:
            raise ValueError("guard broke")

        pull = ArmAction(0.03, 0.0, 0.0, -0.05, 0.0, True)
        return Decision("node_deletion", BimanualAction(pull, _pin(-0.03)), pull_guard=guard)

    result = run_episode("straight", budget=3, policy=_policy(guarded))
    _check(result)
    assert "pull guard" in result.note and "guard broke" in result.note


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"seed": -1}, "seed must be a non-negative integer"),
        ({"seed": 1.5}, "seed must be"),
        ({"seed": True}, "seed must be"),
        ({"budget": -1}, "budget must be"),
        ({"max_recoveries": -2}, "max_recoveries must be"),
        ({"colours": []}, "colours must be"),
        ({"colours": "blue"}, "unknown colour setting"),
        ({"colours": ["red", "green"]}, "colours must be"),
    ],
)
def test_invalid_episode_arguments_raise_before_the_episode_starts(
    kwargs: dict[str, Any], match: str
) -> None:
    with pytest.raises(InvalidActionError, match=match):
        run_episode("straight", **kwargs)


def test_an_unknown_knot_or_malformed_spec_raises_before_the_episode_starts() -> None:
    with pytest.raises(UnknownReferenceError, match="no-such-knot"):
        run_episode("no-such-knot")
    spec = builtin_knot("straight")
    bad = type(spec)("bad", (np.full((4, 3), np.nan),))
    with pytest.raises(InvalidActionError, match="non-finite"):
        run_episode(bad)
    many = type(spec)("many", spec.curves * 9)
    with pytest.raises(InvalidActionError, match="1 to 8"):
        run_episode(many)


def test_an_episode_leaves_no_temporary_folder_behind(tmp_path: Path) -> None:
    with _fresh_temp(tmp_path / "tmp") as root:
        result = run_episode("straight", budget=4)
        assert result.success, result
        assert list(root.iterdir()) == []


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"pull_speed": 0.0}, "pull speed"),
        ({"pull_speed": 1e-9}, "pull speed"),
        ({"pull_speed": math.nan}, "pull speed"),
        ({"idle": frozenset({"middle"})}, "idle must be"),
        ({"hold_arm": "middle"}, "hold_arm must be"),
        ({"cables": ("a",)}, "cables must be a pair"),
        ({"cables": ("a", "q")}, "left arm is meant for cable 'q'"),
    ],
)
def test_the_executor_refuses_actions_it_cannot_run_before_moving(
    kwargs: dict[str, Any], match: str
) -> None:
    scene = Scene()
    try:
        scene.lay_curves(list(builtin_knot("straight").curves), ["red"])
        executor = Executor(scene, Robot(scene))
        steps = scene.steps
        with pytest.raises(InvalidActionError, match=match):
            executor.execute(ExecutionPlan(SAFE, refiner=None, **kwargs))
        assert scene.steps == steps
    finally:
        scene.close()


def test_check_action_names_the_arm_and_field() -> None:
    reach = knotgraph.Bounds(-0.1, -0.1, 0.1, 0.1)
    check_action(SAFE, reach)
    with pytest.raises(InvalidActionError, match="left arm's target"):
        check_action(BimanualAction(_pin(0.0), _pin(0.5)), reach)
    check_action(BimanualAction(_pin(0.0), _pin(0.5)), reach, idle=frozenset({"left"}))
    with pytest.raises(InvalidActionError, match="right arm's grasp"):
        check_action(BimanualAction(ArmAction(0.0, 0.0, 0.0, 0.0, 0.0, 1), _pin(0.0)), reach)  # type: ignore[arg-type]
    with pytest.raises(InvalidActionError, match="BimanualAction"):
        check_action(None, reach)


# -- the fuzz -------------------------------------------------------------------------------

_EXCEPTIONS = [
    ValueError,
    TypeError,
    KeyError,
    IndexError,
    ZeroDivisionError,
    AttributeError,
    RuntimeError,
    OSError,
    MemoryError,
    RecursionError,
    AssertionError,
    NotImplementedError,
    pybullet.error,
    KnotGraphError,
]
_NUMBERS = st.one_of(
    st.sampled_from([math.nan, math.inf, -math.inf, 1e308, -1e9, 100.0, 0.0, 0.03, -0.03]),
    st.floats(-0.2, 0.3),
)
_ARMS = st.builds(ArmAction, _NUMBERS, _NUMBERS, _NUMBERS, _NUMBERS, _NUMBERS, st.booleans())
_NAMES = st.sampled_from([None, "a", "b", "zz", "", 3])


@st.composite
def _step(draw: st.DrawFn) -> Callable[[Scene, PlannerState], Any]:
    """One hostile answer of a policy."""
    what = draw(st.sampled_from(["raise", "garbage", "decision", "safe", "done"]))
    if what == "raise":
        exc = draw(st.sampled_from(_EXCEPTIONS))

        def raising(scene: Scene, state: PlannerState) -> Any:
            raise exc("hostile")

        return raising
    if what == "garbage":
        value = draw(st.sampled_from([None, 0, "done", [], {}, SAFE, object()]))
        return lambda scene, state: value
    if what == "safe":
        return _safe
    if what == "done":
        return lambda scene, state: Decision("done")
    decision = Decision(
        draw(st.sampled_from(["reidemeister", "node_deletion", "cable_extraction", "spin"])),
        draw(st.one_of(st.none(), st.builds(BimanualAction, _ARMS, _ARMS))),
        refine=draw(st.booleans()),
        idle=draw(st.sampled_from([frozenset(), frozenset({"left"}), frozenset({"x"})])),
        cables=(draw(_NAMES), draw(_NAMES)),  # type: ignore[arg-type]
        pull_speed=draw(st.sampled_from([0.09, 0.0, -1.0, math.nan, 1e-9, 10.0])),
    )
    return lambda scene, state: decision


@settings(max_examples=25, deadline=None)
@given(steps=st.lists(_step(), max_size=3), knot=st.sampled_from(["straight", "twist2"]))
def test_hostile_policies_end_in_a_reported_failure_and_leave_nothing_behind(
    tmp_path_factory: pytest.TempPathFactory,
    steps: list[Callable[[Scene, PlannerState], Any]],
    knot: str,
) -> None:
    root = tmp_path_factory.mktemp("hostile")
    out = root / "out"
    with _fresh_temp(root / "tmp") as tmp:
        result = run_episode(knot, budget=3, max_recoveries=2, policy=_policy(*steps), record=None)
        assert tmp.exists() and list(tmp.iterdir()) == []  # no temp file, nothing in the cwd
    assert result.failure_mode in REPORTED, result
    assert result.success == (result.failure_mode is None)
    json.dumps(result.to_dict(), default=str)  # the record is kept and serialisable
    assert not out.exists()


@settings(max_examples=8, deadline=None)
@given(offset=st.sampled_from([100.0, -5.0, 1e6, 0.5]), seed=st.integers(0, 3))
def test_misplacing_perceptions_end_in_a_reported_failure(offset: float, seed: int) -> None:
    result = run_episode("straight", seed=seed, budget=3, perception=_FarPerception(offset))
    assert result.failure_mode in REPORTED - {None}, result
    assert result.actions == []


# -- the command line -----------------------------------------------------------------------


def _run_cli(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    from knotgraph_sim import cli

    try:
        code = cli.main(argv)
    except SystemExit as stop:  # argparse
        code = int(stop.code or 0)
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize(
    "argv",
    [
        [],
        ["nonsense"],
        ["bench", "--trials", "x"],
        ["bench", "--trials", "0"],
        ["bench", "--first-seed", "-1"],
        ["bench", "--workers", "-3"],
        ["report"],
    ],
)
def test_cli_usage_errors_are_one_line(argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = _run_cli(argv, capsys)
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and err.startswith("knotgraph-sim"), err
    assert "error:" in err


def test_cli_errors_are_one_line_not_a_traceback(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, _, err = _run_cli(["report", str(tmp_path / "missing")], capsys)
    assert code == 1 and len(err.strip().splitlines()) == 1 and "episodes.jsonl" in err, err
    code, _, err = _run_cli(["demo", "--knot", "no-such-knot", "--output", str(tmp_path)], capsys)
    assert code == 1 and len(err.strip().splitlines()) == 1 and "no-such-knot" in err, err
    assert "Traceback" not in err


def _record(seed: int, planner: str = "hulk", colours: str = "red-white") -> dict[str, Any]:
    return {
        "knot": "twist2" if seed < 0 else _knot(),
        "seed": seed,
        "success": seed % 2 == 0,
        "failure_mode": None if seed % 2 == 0 else "C",
        "disentangling_actions": 3,
        "recovery_actions": 1,
        "total_actions": 5,
        "wall_time": 10.0,
        "tier": 1,
        "colour_setting": colours,
        "planner_name": planner,
    }


def _knot() -> str:
    from knotgraph_sim.cli import _jobs

    return _jobs(1, (1,), ("hulk",))[0][0]


def test_report_survives_a_results_file_cut_short_mid_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    lines = [json.dumps(_record(0)), json.dumps(_record(1))]
    text = "\n".join(lines) + "\n" + json.dumps(_record(2))[:37]  # the run stopped mid-write
    (tmp_path / "episodes.jsonl").write_text(text, encoding="utf-8")
    code, _, err = _run_cli(["report", str(tmp_path)], capsys)
    assert code == 0, err
    assert "line 3 is cut short" in err and len(err.strip().splitlines()) == 1
    rows = json.loads((tmp_path / "bench.json").read_text())["rows"]
    assert [(r["successes"], r["trials"]) for r in rows] == [(1, 2)]


def test_report_names_a_corrupt_line_that_is_not_the_last(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    text = json.dumps(_record(0)) + "\n{oops\n" + json.dumps(_record(1)) + "\n"
    (tmp_path / "episodes.jsonl").write_text(text, encoding="utf-8")
    code, _, err = _run_cli(["report", str(tmp_path)], capsys)
    assert code == 1 and "line 2 is not a JSON record" in err
    assert len(err.strip().splitlines()) == 1
    (tmp_path / "episodes.jsonl").write_text('{"knot": "x"}\n', encoding="utf-8")
    from knotgraph_sim.cli import read_episodes

    with pytest.raises(ResultsFileError, match="line 1 is not an episode record"):
        read_episodes(str(tmp_path / "episodes.jsonl"))


def test_bench_resumes_into_an_existing_folder_keeping_finished_episodes(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from knotgraph_sim import cli

    ran: list[tuple[str, int, str, str, int]] = []

    def fake_trial(job: tuple[str, int, str, str, int]) -> dict[str, Any]:
        ran.append(job)
        knot, seed, colours, planner, tier = job
        rec = _record(seed, planner, colours)
        rec.update({"knot": knot, "tier": tier})
        return rec

    monkeypatch.setattr(cli, "_trial", fake_trial)
    out = tmp_path / "run"
    first = cli.bench(trials=2, tiers=(1,), planners=("hulk",), output=str(out), progress=False)
    assert len(ran) == 4
    path = out / "episodes.jsonl"
    # Cut the run short: keep two whole episodes and half of the third.
    lines = path.read_text().splitlines()
    path.write_text(lines[0] + "\n" + lines[1] + "\n" + lines[2][:20])
    ran.clear()
    again = cli.bench(trials=2, tiers=(1,), planners=("hulk",), output=str(out), progress=False)
    assert [job[1] for job in ran] == [1000, 1001]  # only the missing episodes ran
    assert again == first
    kept = path.read_text().splitlines()
    assert kept[:2] == lines[:2] and len(kept) == 4
    assert [json.loads(line)["seed"] for line in kept] == [0, 1, 1000, 1001]
    ran.clear()
    cli.bench(trials=2, tiers=(1,), planners=("hulk",), output=str(out), progress=False)
    assert ran == [] and path.read_text().splitlines() == kept


# -- the watchdog ---------------------------------------------------------------------------


_STOP_SPINNING = threading.Event()


def _spins(observation: Observation) -> Decision:
    # Never returns on its own; a policy's own `except Exception` must not stop the watchdog.
    # The tests set _STOP_SPINNING afterwards, so that a policy thread the watchdog abandoned
    # does not spin (and hold the GIL) for the rest of the test session.
    while not _STOP_SPINNING.is_set():
        try:
            observation.state.model_dump()
        except Exception:
            continue
    raise RuntimeError("stopped by the test")


def test_a_policy_that_never_returns_ends_the_episode_with_policy() -> None:
    _STOP_SPINNING.clear()
    result = run_episode("straight", budget=3, policy=_spins, decision_timeout=0.3)
    _check(result)
    assert "did not decide within 0.3 s" in result.note
    assert result.actions == []


def test_the_watchdog_also_ends_a_hanging_policy_outside_the_main_thread() -> None:
    results: list[EpisodeResult] = []

    def run() -> None:
        results.append(run_episode("straight", budget=3, policy=_spins, decision_timeout=0.3))

    _STOP_SPINNING.clear()
    worker = threading.Thread(target=run)
    worker.start()
    worker.join(120)
    try:
        assert not worker.is_alive() and len(results) == 1
        _check(results[0])
        assert "did not decide" in results[0].note
    finally:
        _STOP_SPINNING.set()  # end the abandoned policy thread
        for thread in threading.enumerate():
            if thread.name == "knotgraph-sim-policy":
                thread.join(10)
        assert not any(t.name == "knotgraph-sim-policy" for t in threading.enumerate())


def test_the_watchdog_restores_the_alarm_handler_and_lets_quick_policies_through() -> None:
    import signal

    before = signal.getsignal(signal.SIGALRM)
    result = run_episode("straight", budget=4, decision_timeout=30.0)
    assert result.success, result
    assert signal.getsignal(signal.SIGALRM) is before
    assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)
    with pytest.raises(InvalidActionError, match="decision_timeout"):
        run_episode("straight", decision_timeout=0.0)
