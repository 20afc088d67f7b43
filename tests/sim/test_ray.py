"""The Ray executor on a local Ray instance (2 CPUs): same episodes as the local pool, faults.

Skipped only when ray is not importable; CI installs it (the ``distributed`` extra).
"""

from __future__ import annotations

import json
import os
import signal
import threading
import time
from pathlib import Path
from typing import Any

import pytest

from knotgraph_sim import cli
from knotgraph_sim._executors import RayExecutor, TaskFailure

from . import _faults

pytest.importorskip("ray")  # the local_ray fixture is in conftest.py

#: Fields that time an episode: the only ones allowed to differ between runs.
TIMING = {"wall_time", "cpu_time", "timings", "referee_seconds"}


def _ours_running_a_task(token: str) -> list[int]:
    """Our Ray instance's workers that are running a task now (by title and token)."""
    found = []
    for name in os.listdir("/proc"):
        if not name.isdigit():
            continue
        try:
            cmdline = Path(f"/proc/{name}/cmdline").read_bytes()
            if cmdline.startswith(b"ray::_run_task") and (
                f"KNOTGRAPH_RAY_TEST={token}".encode() in Path(f"/proc/{name}/environ").read_bytes()
            ):
                found.append(int(name))
        except OSError:
            continue
    return found


def _kill_one_worker_mid_task(token: str, killed: list[int], stop: threading.Event) -> None:
    while not stop.is_set():
        pids = _ours_running_a_task(token)
        if pids:
            time.sleep(0.5)  # well into the episode
            os.kill(pids[0], signal.SIGKILL)
            killed.append(pids[0])
            return
        time.sleep(0.05)


def _episodes(path: Path) -> list[dict[str, Any]]:
    def strip(value: Any) -> Any:
        if isinstance(value, dict):
            return {k: strip(v) for k, v in value.items() if k not in TIMING}
        if isinstance(value, list):
            return [strip(v) for v in value]
        return value

    data = json.loads((path / "bench.json").read_text())
    return [strip(e) for e in data["episodes"]]


def test_ray_run_resumed_with_a_killed_worker_equals_the_local_pool(
    local_ray: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    settings: dict[str, Any] = {
        "tiers": (1,),
        "planners": ("hulk",),
        "budget": 1,
        "progress": False,
        "workers": 2,
    }
    local = tmp_path / "local"
    cli.bench(trials=2, output=str(local), **settings)
    remote = tmp_path / "ray"
    # A run stopped after half its episodes, then resumed; one worker is killed mid-episode.
    cli.bench(trials=1, output=str(remote), executor="ray", **settings)
    killed: list[int] = []
    stop = threading.Event()
    killer = threading.Thread(target=_kill_one_worker_mid_task, args=(local_ray, killed, stop))
    killer.start()
    try:
        rows = cli.bench(trials=2, output=str(remote), executor="ray", **settings)
    finally:
        stop.set()
        killer.join()
    err = capsys.readouterr().err
    assert len(killed) == 1
    assert "was tried again after it worker process died" in err
    assert len((remote / "episodes.jsonl").read_text().splitlines()) == 4  # none repeated
    assert _episodes(remote) == _episodes(local)
    wall = {"median_wall_s", "median_wall_per_action_s"}
    local_rows = json.loads((local / "bench.json").read_text())["rows"]
    assert [r["trials"] for r in rows] == [2, 2]
    assert [{k: v for k, v in r.items() if k not in wall} for r in rows] == [
        {k: v for k, v in r.items() if k not in wall} for r in local_rows
    ]


def test_ray_retries_a_raising_task_then_records_it_failed(local_ray: str, tmp_path: Path) -> None:
    tasks = [(str(tmp_path), n) for n in range(3)]
    ex: RayExecutor[Any] = RayExecutor(retries=1)
    out = {task[1]: value for task, value in ex.run(_faults.always_raises, tasks)}
    assert out == {0: 0, 1: TaskFailure(("raised ValueError: broken task 1",) * 2), 2: 4}
    ex = RayExecutor(retries=1)
    out = {task[1]: value for task, value in ex.run(_faults.raises_once, tasks)}
    assert out == {0: 0, 1: 1, 2: 4}
    assert [reason for _, reason in ex.retried] == ["raised ValueError: flaky"]


def test_ray_kills_a_task_over_its_time_limit(local_ray: str, tmp_path: Path) -> None:
    tasks = [(str(tmp_path), n) for n in range(3)]
    ex: RayExecutor[Any] = RayExecutor(retries=1, timeout=3.0)
    out = {task[1]: value for task, value in ex.run(_faults.hangs, tasks)}
    assert out == {0: 0, 1: TaskFailure(("exceeded its time limit of 3 s",) * 2), 2: 4}
