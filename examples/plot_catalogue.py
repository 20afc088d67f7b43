"""
The catalogue, tier by tier
===========================

Every knot of :mod:`knotgraph.catalog`: tier 0 the single-cable overhand and figure-eight;
tier 1 the paper's two-cable knots seen in training; tier 2 the unseen two-cable knots; tier 3
three cables (the braid, and Tier 1 bends with a third cable woven through), unseen in
training.

For each knot we build its configuration from the catalogue's 3D centrelines
(:func:`knotgraph.from_polylines` under the hood), classify its crossings, run IRON-MAN to the
end with :func:`knotgraph.disentangle`, compare with the HULK baseline, and draw every step with
:func:`knotgraph.draw.draw_trace`.
"""

import matplotlib.pyplot as plt

from knotgraph import classify, disentangle, plan_next_move_hulk
from knotgraph.catalog import get, list_knots
from knotgraph.draw import draw_configuration, draw_trace


def show_tier(tier: int) -> None:
    """Draw a tier's knots as laid out, then solve each one step by step."""
    names = list_knots(tier=tier)
    print(f"tier {tier}: {names}")
    fig, axes = plt.subplots(1, len(names), figsize=(4.5 * len(names), 4.5), squeeze=False)
    for ax, name in zip(axes[0], names, strict=True):
        draw_configuration(get(name).configuration(), ax=ax, labels=True, legend=False, title=name)
    fig.tight_layout()
    for name in names:
        config = get(name).configuration(variant="loose")
        result = classify(config)
        trace = disentangle(config)
        hulk = disentangle(config, planner=plan_next_move_hulk)
        print(
            f"{name}: {len(config.cables)} cables, {config.crossing_count} crossings, "
            f"non-trivial {list(result.nontrivial_crossings)}; IRON-MAN {trace.move_count} "
            f"moves ({trace.count('node_deletion')} Node Deletions), HULK {hulk.move_count} moves"
        )
        strip = draw_trace(trace, ncols=min(3, len(trace.moves)), panel_size=4.0)
        strip.figure.suptitle(f"{name}: {trace.move_count} moves", fontsize=11)
        strip.figure.tight_layout()


# %%
# Tier 0: one cable, with its depth labels X(v, e). The Node Deletions undo exactly the
# crossings a person would.
show_tier(0)

# %%
# Tier 1: two cables (twist, Carrick bend, sheet bend, reef knot).
show_tier(1)

# %%
# Tier 2: two cables, unseen in training (crown, fisherman's, two-cable overhand).
show_tier(2)

# %%
# Tier 3: three cables, unseen in training.
show_tier(3)
