"""
Tier 3: three cables, unseen in training
========================================

Tier 3 of :mod:`knotgraph.catalog`: the three-cable braid, and Tier 1 bends with a third cable
woven through.

For each knot we build its configuration from the catalogue's 3D centrelines
(:func:`knotgraph.from_polylines` under the hood), classify its crossings, run IRON-MAN to the
end with :func:`knotgraph.disentangle`, compare with the HULK baseline, and draw every step with
:func:`knotgraph.draw.draw_trace`. Click a figure to open it at full size.
"""

import matplotlib.pyplot as plt

from knotgraph import classify, disentangle, plan_next_move_hulk
from knotgraph.catalog import get
from knotgraph.draw import draw_configuration, draw_trace


def show_layout(name: str) -> None:
    """Draw knot `name` as laid out (its loose variant), crossings classified."""
    fig, ax = plt.subplots(figsize=(6.0, 4.3), dpi=160)
    draw_configuration(get(name).configuration(), ax=ax, labels=False, title=name)
    fig.tight_layout()


def solve(name: str) -> None:
    """Solve knot `name` with IRON-MAN and draw each move; compare with HULK."""
    config = get(name).configuration(variant="loose")
    result = classify(config)
    trace = disentangle(config)
    hulk = disentangle(config, planner=plan_next_move_hulk)
    print(f"{name}: {len(config.cables)} cable(s), {config.crossing_count} crossings")
    print(f"non-trivial crossings: {list(result.nontrivial_crossings)}")
    print(f"IRON-MAN: {trace.move_count} moves, {trace.count('node_deletion')} Node Deletion(s)")
    print(f"HULK: {hulk.move_count} moves")
    strip = draw_trace(trace, ncols=min(2, len(trace.moves)), panel_size=3.2, dpi=160)
    strip.figure.suptitle(f"{name}: {trace.move_count} moves", fontsize=12)
    strip.figure.tight_layout()


# %%
# Three cable braid
# -----------------
# ``three_cable_braid`` as laid out, then solved step by step.
show_layout("three_cable_braid")

# %%
solve("three_cable_braid")

# %%
# Three cable carrick bend
# ------------------------
# ``three_cable_carrick_bend`` as laid out, then solved step by step.
show_layout("three_cable_carrick_bend")

# %%
solve("three_cable_carrick_bend")

# %%
# Three cable sheet bend
# ----------------------
# ``three_cable_sheet_bend`` as laid out, then solved step by step.
show_layout("three_cable_sheet_bend")

# %%
solve("three_cable_sheet_bend")

# %%
# Three cable square knot
# -----------------------
# ``three_cable_square_knot`` as laid out, then solved step by step.
show_layout("three_cable_square_knot")

# %%
solve("three_cable_square_knot")
