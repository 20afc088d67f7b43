"""
One simulated episode
=====================

The same plans, executed by a simulated two-armed surgical robot (PyBullet, the ``sim`` extra:
``pip install 'knotgraph[sim]'``). :func:`knotgraph_sim.run_episode` runs the closed loop on the
two-cable twist of :mod:`knotgraph.catalog`: every step it perceives the cables (ground truth
here, :class:`knotgraph_sim.GroundTruthPerception`), plans the next IRON-MAN move and executes
it with both arms, until no cable is left in play. With ``record=`` it saves the episode as a
GIF and a strip of key frames (the scene before the first move, then after each action), which
we split into frames and annotate with what the robot did.

It takes about ten seconds; ``knotgraph-sim demo`` on the command line does the same.
"""

import tempfile

import matplotlib.pyplot as plt
import numpy as np

try:
    from knotgraph_sim import run_episode
except ImportError as err:  # knotgraph's MissingDependencyError is an ImportError
    print(f"This example needs the simulator: pip install 'knotgraph[sim]' ({err})")
    raise SystemExit(0) from err

# %%
# Run the episode
# ---------------
# The smallest catalogue knot of two cables, a small move budget, recorded into a temporary
# folder.
out = tempfile.mkdtemp(prefix="knotgraph-episode-")
result = run_episode("two_cable_twist", seed=0, budget=8, record=out)
outcome = "success" if result.success else f"failure {result.failure_mode}"
print(f"{result.knot}: {outcome} after {result.total_actions} actions")
print(
    f"{result.reidemeister_actions} Reidemeister, {result.disentangling_actions} disentangling, "
    f"{result.recovery_actions} recovery; {result.sim_time:.1f} s simulated"
)
for k, action in enumerate(result.actions, start=1):
    grasped = ", ".join(
        f"{side} arm {'holds' if g else 'misses'}" for side, g in action["grasped"].items()
    )
    print(f"  {k}. {action['kind']}: {grasped}")

# %%
# The annotated strip
# -------------------
# The PNG strip holds 320 x 240 key frames, six to a row, padded with white; the first is the
# scene before any move, each next one the scene after an action.
strip = plt.imread(result.strip)
height, width = 240, 320
frames = [
    strip[r : r + height, c : c + width]
    for r in range(0, strip.shape[0], height)
    for c in range(0, strip.shape[1], width)
]
captions = ["start"] + [f"{k}. after {a['kind']}" for k, a in enumerate(result.actions, start=1)]
frames = frames[: len(captions)]

ncols = 2
nrows = int(np.ceil(len(frames) / ncols))
fig, axes = plt.subplots(nrows, ncols, figsize=(10, 3.9 * nrows), squeeze=False)
for ax in axes.flat:
    ax.set_axis_off()
for ax, frame, caption in zip(axes.flat, frames, captions, strict=False):
    ax.imshow(frame)
    ax.set_title(caption, fontsize=12)
fig.suptitle(
    f"{result.knot}: {'disentangled' if result.success else result.failure_mode} "
    f"in {result.total_actions} actions",
    fontsize=13,
)
fig.tight_layout()

# %%
# Every action's record
# ---------------------
# :attr:`knotgraph_sim.EpisodeResult.actions` keeps, for each action, its timing, what each arm
# grasped, whether a tension or guard stop fired and, for planner moves, what was perceived
# before it and the move planned. The first one:
first = result.actions[0]
for key in ("kind", "crossings_before", "reduced_before", "cables_before", "grasped", "targets"):
    print(f"{key}: {first.get(key)}")
