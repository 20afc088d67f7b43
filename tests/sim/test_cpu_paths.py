"""The same episode, to the last bit, whichever SIMD loops and BLAS kernels the CPU gets.

The simulated cables are chaotic: a last-bit difference in one joint spring's torque grows into
another episode. numpy's AVX-512 ``arctan2`` in the springs made the benchmark's HULK
``carrick_bend`` 1008 end in a pass-through on one machine and succeed in 16 actions on another
(``benchmarks/SIM_RESULTS.md``); :mod:`knotgraph._numeric` keeps such paths out of the
simulator. Each variant runs in its own process (``tests/_cpu_variants.py``).
"""

from __future__ import annotations

import pytest

import _cpu_variants

pytest.importorskip("pybullet")
pytest.importorskip("knotgraph.catalog")

pytestmark = pytest.mark.sim

EPISODE_SCRIPT = """
import hashlib
import numpy as np
from knotgraph_sim import Episode
from knotgraph_sim._decision import ground_truth_policy
digest = hashlib.sha256()
for knot, seed in (("figure_eight", 0), ("three_cable_square_knot", 1)):
    episode = Episode(knot, seed=seed, decision_timeout=None)
    try:
        observation = episode.reset()
        for _ in range(2):
            lines = episode.scene.centrelines()
            for name in sorted(lines):
                digest.update(np.ascontiguousarray(lines[name]).tobytes())
            if observation is None:
                break
            observation = episode.step(ground_truth_policy(observation)).observation
        record = episode.result.to_dict()
        clocks = ("wall_time", "cpu_time", "timings", "referee_seconds")
        kept = [{k: v for k, v in a.items() if k not in clocks} for a in record["actions"]]
        digest.update(repr((kept, record["min_clearance"], record["max_stretch"])).encode())
    finally:
        episode.close()
print(digest.hexdigest())
"""


def test_an_episode_is_the_same_bits_on_every_cpu_path() -> None:
    found = _cpu_variants.outputs(EPISODE_SCRIPT)
    assert len(found["default"]) == 64
    assert set(found.values()) == {found["default"]}, found
