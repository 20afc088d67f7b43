"""Dataset generation and closed-loop episodes through the executors: same results, resume.

The Ray tests use the local Ray instance of conftest's ``local_ray`` (skipped without ray; CI
installs the ``distributed`` extra).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip("pybullet")

from knotgraph.exceptions import ResultsFileError
from knotgraph_sim.learned import _dataset, _loop
from knotgraph_sim.learned.__main__ import main
from knotgraph_sim.learned._dataset import GenerateConfig, generate_dataset

pytestmark = pytest.mark.sim

#: The smallest generate settings: three images, no mid-episode moves, one extra crop.
TINY: dict[str, Any] = {
    "count": 3,
    "seed": 5,
    "move_fraction": 0.0,
    "extra_crops": 1,
    "progress": False,
}
TINY_ARGS = ["--count", "3", "--seed", "5", "--move-fraction", "0", "--extra-crops", "1"]


def _files(root: Path) -> dict[str, bytes]:
    """Every image, crop and label file of a dataset (not meta.json / the card: they time it)."""
    out = {
        str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*.png")) if p.is_file()
    }
    for name in ("labels.jsonl", "skipped.jsonl"):
        out[name] = (root / name).read_bytes()
    return out


def test_generate_on_ray_writes_the_same_files_and_labels_as_locally(
    local_ray: str, tmp_path: Path
) -> None:
    local = tmp_path / "local"
    generate_dataset(GenerateConfig(out=str(local), **TINY))
    remote = tmp_path / "ray"
    args = ["generate", "--out", str(remote), *TINY_ARGS, "--no-progress", "--executor", "ray"]
    assert main(args) == 0
    files = _files(local)
    assert len(files) > 3 * 4  # three sizes and at least one crop per image, and the labels
    assert _files(remote) == files
    meta = json.loads((remote / "meta.json").read_text())
    assert meta["config"]["executor"] == "ray" and meta["complete"] and meta["failed"] == []


def test_a_resumed_generate_makes_only_the_missing_images(
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    caplog: pytest.LogCaptureFixture,
) -> None:
    out = tmp_path / "data"
    generate_dataset(GenerateConfig(out=str(out), **TINY))
    whole = _files(out)
    labels = (out / "labels.jsonl").read_text().splitlines()
    assert [json.loads(x)["id"] for x in labels] == ["000000", "000001", "000002"]
    # Image 1 lost a file; image 2's label line is gone and a line was cut short mid-write.
    (out / "images" / "160x120" / "000001.png").unlink()
    (out / "labels.jsonl").write_text(f"{labels[0]}\n{labels[1]}\n" + labels[2][:40])

    made: list[int] = []
    worker = _dataset._worker

    def counting(args: tuple[int, GenerateConfig]) -> Any:
        made.append(args[0])
        return worker(args)

    monkeypatch.setattr(_dataset, "_worker", counting)  # one worker: runs in this process
    generate_dataset(GenerateConfig(out=str(out), **{**TINY, "progress": True}))
    assert sorted(made) == [1, 2]
    # Reported through logging (knotgraph_sim.learned._dataset), not printed.
    assert "1 images kept, 0 skipped draws, 2 to make" in caplog.text
    assert "images kept" not in capsys.readouterr().err
    assert _files(out) == whole
    assert json.loads((out / "meta.json").read_text())["images"] == 3

    made.clear()  # finished: nothing to make
    generate_dataset(GenerateConfig(out=str(out), **TINY))
    assert made == [] and _files(out) == whole
    with pytest.raises(ResultsFileError, match=r"other settings \(seed\)"):
        generate_dataset(GenerateConfig(out=str(out), **{**TINY, "seed": 6}))
    assert made == []


def _episode_records(path: Path) -> list[dict[str, Any]]:
    rows = [json.loads(x) for x in path.read_text().splitlines() if x.strip()]
    return sorted(
        ({k: v for k, v in r.items() if k != "wall_time"} for r in rows),
        key=lambda r: (r["knot"], r["seed"], r["policy"]),
    )


EPISODES = ["episodes", "--policies", "ground-truth", "--knots", "twist2", "--budget", "1"]


def test_episodes_on_ray_resumed_midway_equal_the_local_run(
    local_ray: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    local = tmp_path / "local.json"
    assert main([*EPISODES, "--seeds", "2", "--out", str(local)]) == 0
    remote = tmp_path / "ray.json"
    ray_args = [*EPISODES, "--out", str(remote), "--executor", "ray"]
    assert main([*ray_args, "--seeds", "1"]) == 0  # a run stopped after one episode ...
    assert main([*ray_args, "--seeds", "2"]) == 0  # ... and resumed
    assert "episodes: resuming: 1 kept, 1 to run" in capsys.readouterr().err
    records = _episode_records(local.with_suffix(".jsonl"))
    assert [(r["seed"], r["policy"], r["budget"]) for r in records] == [
        (0, "ground-truth", 1),
        (1, "ground-truth", 1),
    ]
    assert _episode_records(remote.with_suffix(".jsonl")) == records  # none repeated
    summary = json.loads(local.read_text())["summary"]
    assert json.loads(remote.read_text())["summary"] == summary
    assert summary["ground-truth"]["episodes"] == 2


def _fake_episode(task: _loop.EpisodeTask) -> dict[str, Any]:
    if task.seed == 1:
        raise RuntimeError("lost the worker's GPU")
    return _healed_episode(task)


def _healed_episode(task: _loop.EpisodeTask) -> dict[str, Any]:
    return {**task.key(), "tier": task.tier, "success": True, "failure_mode": None}


def test_an_episode_that_fails_every_attempt_is_recorded_and_run_again_on_resume(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "runs.json"
    args = [*EPISODES, "--seeds", "2", "--out", str(out), "--retries", "1"]
    monkeypatch.setattr(_loop, "run_episode_task", _fake_episode)
    assert main(args) == 0
    err = capsys.readouterr().err
    assert "was tried again after it raised RuntimeError: lost the worker's GPU" in err
    assert "failed: raised RuntimeError: lost the worker's GPU (after 2 attempts)" in err
    lines = [json.loads(x) for x in out.with_suffix(".jsonl").read_text().splitlines()]
    assert [(r["seed"], r["failure_mode"]) for r in lines] == [(0, None), (1, "task-failed")]
    monkeypatch.setattr(_loop, "run_episode_task", _healed_episode)
    assert main(args) == 0
    assert "resuming: 1 kept, 1 to run" in capsys.readouterr().err
    result = json.loads(out.read_text())
    assert [r["seed"] for r in result["episodes"]] == [0, 1]
    assert result["summary"]["ground-truth"]["successes"] == 2
