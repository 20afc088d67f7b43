"""The local executor: retries, time limits and dead workers; bench's task-failed records."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from knotgraph.exceptions import InvalidActionError
from knotgraph_sim import cli
from knotgraph_sim._executors import LocalExecutor, TaskFailure, make_executor

from . import _faults


def _outcomes(executor: LocalExecutor[Any], fn: Any, tmp_path: Path) -> dict[int, Any]:
    tasks = [(str(tmp_path), n) for n in range(4)]
    return {task[1]: value for task, value in executor.run(fn, tasks)}


@pytest.mark.parametrize("workers", [1, 2])
def test_a_task_that_raises_once_is_retried_and_succeeds(tmp_path: Path, workers: int) -> None:
    ex: LocalExecutor[Any] = LocalExecutor(workers=workers)
    assert _outcomes(ex, _faults.raises_once, tmp_path) == {0: 0, 1: 1, 2: 4, 3: 9}
    assert [(task[1], reason) for task, reason in ex.retried] == [(1, "raised ValueError: flaky")]


@pytest.mark.parametrize("workers", [1, 2])
def test_a_task_that_always_raises_is_given_up_after_the_retries(
    tmp_path: Path, workers: int
) -> None:
    ex: LocalExecutor[Any] = LocalExecutor(workers=workers, retries=2)
    out = _outcomes(ex, _faults.always_raises, tmp_path)
    assert {n: v for n, v in out.items() if n != 1} == {0: 0, 2: 4, 3: 9}
    assert out[1] == TaskFailure(("raised ValueError: broken task 1",) * 3)
    assert out[1].reason == "raised ValueError: broken task 1 (after 3 attempts)"


def test_a_killed_worker_is_replaced_and_its_task_retried(tmp_path: Path) -> None:
    ex: LocalExecutor[Any] = LocalExecutor(workers=2)
    assert _outcomes(ex, _faults.dies_once, tmp_path) == {0: 0, 1: 1, 2: 4, 3: 9}
    assert [(task[1], reason) for task, reason in ex.retried] == [
        (1, "worker process died (exit code -9)")
    ]


def test_a_task_over_its_time_limit_is_killed_and_recorded_failed(tmp_path: Path) -> None:
    ex: LocalExecutor[Any] = LocalExecutor(workers=1, retries=1, timeout=0.5)
    out = _outcomes(ex, _faults.hangs, tmp_path)
    assert {n: v for n, v in out.items() if n != 1} == {0: 0, 2: 4, 3: 9}
    assert out[1] == TaskFailure(("exceeded its time limit of 0.5 s",) * 2)


def test_bad_executor_settings_are_refused() -> None:
    with pytest.raises(InvalidActionError, match="unknown executor"):
        make_executor("dask")
    with pytest.raises(InvalidActionError, match="needs the ray executor"):
        make_executor("local", address="auto")
    with pytest.raises(InvalidActionError, match="retries"):
        make_executor("local", retries=-1)
    with pytest.raises(InvalidActionError, match="timeout"):
        make_executor("local", timeout=0)


def test_ray_executor_without_ray_is_one_line_with_the_install_hint() -> None:
    code = (
        "import sys; sys.modules['ray'] = None\n"
        "from knotgraph_sim.cli import main\n"
        "raise SystemExit(main(['bench', '--executor', 'ray', '--output', sys.argv[1]]))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code, "unused-output"], capture_output=True, text=True
    )
    assert out.returncode == 1 and out.stdout == ""
    # (pybullet's own import banner aside)
    lines = [x for x in out.stderr.splitlines() if not x.startswith("pybullet build time")]
    assert lines == [
        "knotgraph-sim: error: the ray executor needs the optional package 'ray'; "
        "install it with: pip install 'knotgraph[distributed]'"
    ]


def _fake_trial(job: tuple[str, int, str, str, int]) -> dict[str, object]:
    if job[1] == 1:
        raise RuntimeError("lost the worker's GPU")
    return _healed_trial(job)


def _healed_trial(job: tuple[str, int, str, str, int]) -> dict[str, object]:
    knot, seed, colours, planner, tier = job
    return {
        "knot": knot,
        "seed": seed,
        "success": True,
        "failure_mode": None,
        "disentangling_actions": 1,
        "recovery_actions": 0,
        "total_actions": 2,
        "wall_time": 1.0,
        "tier": tier,
        "colour_setting": colours,
        "planner_name": planner,
    }


def test_bench_records_a_failed_task_reports_it_and_retries_it_on_resume(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(cli, "_trial", _fake_trial)
    out = tmp_path / "run"
    rows = cli.bench(
        trials=2, tiers=(1,), planners=("hulk",), output=str(out), progress=False, retries=1
    )
    assert [r["failure_modes"] for r in rows] == [{"task-failed": 1}, {}]
    err = capsys.readouterr().err
    assert "was tried again after it raised RuntimeError: lost the worker's GPU" in err
    assert "failed: raised RuntimeError: lost the worker's GPU (after 2 attempts)" in err
    assert "1 episodes failed on every attempt" in err
    lines = [json.loads(x) for x in (out / "episodes.jsonl").read_text().splitlines()]
    assert [r["failure_mode"] for r in lines if r["seed"] == 1] == ["task-failed"]
    # Resumed with the fault gone: only the failed episode runs again, and it now counts.
    monkeypatch.setattr(cli, "_trial", _healed_trial)
    rows = cli.bench(trials=2, tiers=(1,), planners=("hulk",), output=str(out), progress=False)
    assert [r["successes"] for r in rows] == [2, 2]
    lines = [json.loads(x) for x in (out / "episodes.jsonl").read_text().splitlines()]
    assert len(lines) == 5
    assert cli.main(["report", str(out)]) == 0
    assert "| hulk | 1 | red-white | 2/2 |" in capsys.readouterr().out
