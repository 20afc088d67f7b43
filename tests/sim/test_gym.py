"""The gymnasium environment: API conformance, one ground-truth episode, invalid actions, seeds."""

from __future__ import annotations

import subprocess
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pybullet")
pytest.importorskip(
    "gymnasium", reason="the gym extra is not installed (pip install 'knotgraph[gym]')"
)

import gymnasium
import pybullet as p
from gymnasium.utils.env_checker import check_env

from knotgraph import CableExtraction, EndRef, plan_next_move
from knotgraph.exceptions import InvalidActionError, UnknownReferenceError
from knotgraph_sim import Decision, Episode, FailureMode, run_episode
from knotgraph_sim.gym import ENV_ID, KnotgraphEnv

pytestmark = pytest.mark.sim


def _run(code: str) -> str:
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return out.stdout


def test_importing_the_simulator_does_not_import_gymnasium() -> None:
    code = (
        "import sys, knotgraph_sim\n"
        "print('gymnasium' in sys.modules)\n"
        "import knotgraph_sim.gym\n"
        "print('gymnasium' in sys.modules)\n"
    )
    assert _run(code).split() == ["False", "True"]


def test_without_gymnasium_the_module_names_the_extra() -> None:
    code = (
        "import sys\n"
        "sys.modules['gymnasium'] = None\n"
        "from knotgraph.exceptions import MissingDependencyError\n"
        "try:\n"
        "    import knotgraph_sim.gym\n"
        "except MissingDependencyError as err:\n"
        "    print(err.extra, err)\n"
    )
    out = _run(code)
    assert out.startswith("gym ") and "knotgraph[gym]" in out


def test_the_environment_passes_gymnasiums_checker() -> None:
    env = gymnasium.make(ENV_ID, knot="straight", render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # every complaint of the checker is a warning
        check_env(env.unwrapped)
    env.close()


def test_a_ground_truth_episode_through_the_environment_succeeds() -> None:
    env = KnotgraphEnv("straight", privileged=True)
    image, info = env.reset(seed=0)
    assert image.shape == env.observation_space.shape and image in env.observation_space
    assert info["moves"] == 0 and info["failure_mode"] is None
    rewards, kinds = [], []
    terminated = truncated = False
    while not (terminated or truncated):
        move = plan_next_move(info["configuration"], state=info["planner_state"])
        kinds.append(move.kind)
        action = move.model_dump_json()
        assert action in env.action_space
        image, reward, terminated, truncated, info = env.step(action)
        rewards.append(reward)
    assert kinds == ["reidemeister", "cable_extraction", "done"]
    assert rewards == [0.0, 0.0, 1.0] and terminated and not truncated
    assert info["success"] and info["failure_mode"] is None and info["moves"] == 2
    assert info["configuration"].cables == () and info["robot"] is None
    # The environment executes the moves as the simulator's own ground-truth episode does.
    direct = run_episode("straight", seed=0)
    assert [a["executed"] for a in env.result.actions] == [a["executed"] for a in direct.actions]
    env.close()


@pytest.mark.parametrize(
    ("action", "reason"),
    [
        ("{not a move", "not a knotgraph move's JSON"),
        (CableExtraction(cable="a", grasp_end=EndRef("a", 0)), "has no action tuples"),
        (42, "is not a knotgraph move"),
        (Decision("teleport"), "unknown kind"),
    ],
    ids=["text", "no-action", "object", "decision"],
)
def test_an_invalid_action_ends_the_episode_with_policy(action: object, reason: str) -> None:
    env = KnotgraphEnv("straight")
    env.reset(seed=0)
    _, reward, terminated, truncated, info = env.step(action)  # type: ignore[arg-type]
    assert (reward, terminated, truncated) == (0.0, True, False)
    assert info["failure_mode"] is FailureMode.POLICY and reason in info["note"]
    assert info["moves"] == 0 and info["timings"].physics_steps == 0
    with pytest.raises(InvalidActionError, match="reset"):
        env.step("{}")
    env.close()


def test_a_move_past_the_budget_truncates() -> None:
    env = KnotgraphEnv("straight", budget=0, privileged=True)
    _, info = env.reset(seed=0)
    move = plan_next_move(info["configuration"], state=info["planner_state"])
    _, reward, terminated, truncated, info = env.step(move)
    assert (reward, terminated, truncated) == (0.0, False, True)
    assert info["failure_mode"] is FailureMode.BUDGET and info["moves"] == 0
    env.close()


def test_reset_with_a_seed_runs_that_seeds_episode() -> None:
    env = KnotgraphEnv("straight", render_mode="rgb_array")
    first, info = env.reset(seed=3)
    assert info["seed"] == 3
    again, _ = env.reset(seed=3)
    other, _ = env.reset(seed=4)
    assert np.array_equal(first, again) and not np.array_equal(first, other)
    episode = Episode("straight", seed=3)
    observation = episode.reset()
    assert observation is not None and np.array_equal(first, observation.image)
    episode.close()
    # Unseeded resets draw their seeds from np_random: the same after the same seeded reset.
    env.reset(seed=5)
    drawn = [env.reset()[1]["seed"] for _ in range(2)]
    env.reset(seed=5)
    assert [env.reset()[1]["seed"] for _ in range(2)] == drawn
    env.close()


def test_render_and_close(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    env = KnotgraphEnv("straight", render_mode="rgb_array")
    with pytest.raises(InvalidActionError, match="reset"):
        env.render()
    image, _ = env.reset(seed=0)
    frame = env.render()
    assert frame is not None and np.array_equal(frame, image) and frame is not image
    scene = env.episode.scene
    assert scene is not None and p.isConnected(scene.client)
    env.close()
    assert not p.isConnected(scene.client)
    assert list(tmp_path.iterdir()) == []  # no temporary folder left behind
    env.close()  # twice is allowed
    assert KnotgraphEnv("straight").render() is None  # no render mode


def test_bad_arguments_raise_before_any_episode() -> None:
    with pytest.raises(InvalidActionError, match="render_mode"):
        KnotgraphEnv("straight", render_mode="human")
    with pytest.raises(InvalidActionError, match="privileged"):
        KnotgraphEnv("straight", privileged="yes")  # type: ignore[arg-type]
    with pytest.raises(UnknownReferenceError):
        KnotgraphEnv("no-such-knot")
    with pytest.raises(InvalidActionError, match="options"):
        KnotgraphEnv("straight").reset(options={"knot": "twist2"})
