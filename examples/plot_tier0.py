"""
Tier 0: one cable
=================

Single-cable knots: the overhand and the figure-eight. The catalogue's loose variant lies the knot
flat with long free tails; its Node Deletions undo exactly the crossings a person would.

For each knot we build its configuration from the catalogue's 3D centrelines
(:func:`knotgraph.from_polylines` under the hood), classify its crossings, run IRON-MAN to the
end with :func:`knotgraph.disentangle`, compare with the HULK baseline, and draw every step with
:func:`knotgraph.draw.draw_trace`.
"""

import matplotlib.pyplot as plt

from knotgraph import classify, disentangle, plan_next_move_hulk
from knotgraph.catalog import get, list_knots
from knotgraph.draw import draw_configuration, draw_trace

TIER = 0
names = list_knots(tier=TIER)
print(f"tier {TIER}: {names or 'no knots in this tier yet'}")

# %%
# The knots as laid out, before any move, with their depth labels X(v, e).

if names:
    fig, axes = plt.subplots(1, len(names), figsize=(4.5 * len(names), 4.5), squeeze=False)
    for ax, name in zip(axes[0], names, strict=True):
        config = get(name).configuration(variant="loose")
        draw_configuration(config, ax=ax, labels=True, legend=False, title=name)
    fig.tight_layout()

# %%
# Each knot solved step by step.

for name in names:
    entry = get(name)
    config = entry.configuration(variant="loose")
    result = classify(config)
    trace = disentangle(config)
    hulk = disentangle(config, planner=plan_next_move_hulk)
    print(
        f"{name}: {len(config.cables)} cables, {config.crossing_count} crossings, "
        f"non-trivial {list(result.nontrivial_crossings)}; IRON-MAN {trace.move_count} moves "
        f"({trace.count('node_deletion')} Node Deletions), HULK {hulk.move_count} moves"
    )
    strip = draw_trace(trace, ncols=min(3, len(trace.moves)), panel_size=4.0)
    strip.figure.suptitle(f"{name}: {trace.move_count} moves", fontsize=11)
    strip.figure.tight_layout()
