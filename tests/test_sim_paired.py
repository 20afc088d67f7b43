"""``benchmarks/sim_paired.py``: the paired difference of two bench runs, on made-up runs."""

from __future__ import annotations

import json
import pathlib
from types import ModuleType
from typing import Any

import pytest

from _scripts import load_benchmark


def _module() -> ModuleType:
    return load_benchmark("sim_paired")


def _episodes(actions: list[int], solved: list[bool], planner: str) -> list[dict[str, Any]]:
    return [
        {
            "planner_name": planner,
            "knot": "overhand",
            "seed": k,
            "colour_setting": "red-white",
            "tier": k % 2,
            "success": ok,
            "disentangling_actions": n,
        }
        for k, (n, ok) in enumerate(zip(actions, solved, strict=True))
    ]


def _run(path: pathlib.Path, actions: list[int], solved: list[bool], planner: str = "p") -> str:
    episodes = _episodes(actions, solved, planner)
    path.write_text(json.dumps({"rows": [], "episodes": episodes}))
    return str(path)


def test_pairs_only_episodes_both_solved_and_brackets_the_mean(tmp_path: pathlib.Path) -> None:
    sim_paired = _module()
    first = _run(tmp_path / "a.json", [5, 4, 6, 3, 9], [True, True, True, True, False])
    second = _run(tmp_path / "b.json", [3, 4, 2, 3, 1], [True, True, True, True, True])
    rows = {r["tier"]: r for r in sim_paired.paired(first, second)}
    assert rows["all"]["pairs"] == 4  # seed 4 failed in the first run
    assert rows["all"]["mean"] == (2 + 0 + 4 + 0) / 4
    assert (rows["all"]["more"], rows["all"]["same"], rows["all"]["fewer"]) == (2, 2, 0)
    assert rows["all"]["low"] <= rows["all"]["mean"] <= rows["all"]["high"]
    assert rows["0"]["pairs"] == 2 and rows["0"]["mean"] == 3.0  # seeds 0 and 2
    assert sim_paired.bootstrap_mean([1, 1, 1]) == (1.0, 1.0, 1.0)


def test_one_run_of_both_planners_is_split_by_planner_name(tmp_path: pathlib.Path) -> None:
    sim_paired = _module()
    both = tmp_path / "both.json"
    episodes = _episodes([5, 4], [True, True], "hulk") + _episodes([3, 4], [True, True], "iron-man")
    both.write_text(json.dumps({"rows": [], "episodes": episodes}))
    rows = {r["tier"]: r for r in sim_paired.paired(f"{both}#hulk", f"{both}#iron-man")}
    assert rows["all"]["pairs"] == 2 and rows["all"]["mean"] == (2 + 0) / 2
    with pytest.raises(SystemExit, match="name one as"):
        sim_paired.paired(str(both), f"{both}#iron-man")
    with pytest.raises(SystemExit, match="no episodes of planner 'plan'"):
        sim_paired.paired(f"{both}#plan", f"{both}#iron-man")
