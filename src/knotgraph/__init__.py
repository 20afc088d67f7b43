"""knotgraph: crossing multigraphs with depth labels for planning cable disentangling."""

import sys as _sys

from knotgraph import actions as actions  # the public module knotgraph.actions
from knotgraph._builders import from_pass_sequences
from knotgraph._canonical import canonical_form, canonical_key
from knotgraph._closure import (
    ClosureDiagram,
    NoPlanarMapError,
    PDCode,
    cable_closures,
    closure_diagram,
    closure_pd,
    linking_matrix,
)
from knotgraph._execute import Trace, apply_move, disentangle
from knotgraph._graph import (
    CrossingNode,
    EndpointNode,
    SegmentKey,
    depth_label,
    edge_labels,
    to_multigraph,
    walk_cable,
)
from knotgraph._invariants import (
    alexander_polynomial,
    contraction_width,
    jones_polynomial,
    writhe,
)
from knotgraph._json import configuration_json_schema, from_json, to_json
from knotgraph._laurent import LaurentPolynomial
from knotgraph._model import (
    Bounds,
    Cable,
    Configuration,
    Geometry,
    HalfEdge,
    Pass,
    PassRef,
)
from knotgraph._moves import (
    ArmAction,
    BimanualAction,
    CableExtraction,
    Done,
    EndRef,
    Move,
    NodeDeletion,
    Reidemeister,
    move_from_json,
)
from knotgraph._pd import OpenPD, from_pd, from_zero_based_pd, to_pd
from knotgraph._planner import (
    Planner,
    PlannerState,
    leftmost_endpoint,
    plan_next_move,
    plan_next_move_hulk,
    rightmost_endpoint,
)
from knotgraph._polylines import from_polylines, from_stacked_polylines
from knotgraph._reduce import (
    Classification,
    ReductionStep,
    classify,
    is_disentangled,
    is_semi_disentangled,
    reduce,
)
from knotgraph._simplify import simplify_pd
from knotgraph.exceptions import KnotGraphError

__version__ = "0.1.0"

# ``st.from_type(Configuration)``: hypothesis's entry point registers the strategy only when
# knotgraph is already imported (so that ``import hypothesis`` stays cheap); when hypothesis
# came first, knotgraph registers it here (see knotgraph._hypothesis_plugin).
if "hypothesis.strategies" in _sys.modules:
    from knotgraph._hypothesis_plugin import register as _register_hypothesis_strategy

    _register_hypothesis_strategy()

__all__ = [
    "ArmAction",
    "BimanualAction",
    "Bounds",
    "Cable",
    "CableExtraction",
    "Classification",
    "ClosureDiagram",
    "Configuration",
    "CrossingNode",
    "Done",
    "EndRef",
    "EndpointNode",
    "Geometry",
    "HalfEdge",
    "KnotGraphError",
    "LaurentPolynomial",
    "Move",
    "NoPlanarMapError",
    "NodeDeletion",
    "OpenPD",
    "PDCode",
    "Pass",
    "PassRef",
    "Planner",
    "PlannerState",
    "ReductionStep",
    "Reidemeister",
    "SegmentKey",
    "Trace",
    "alexander_polynomial",
    "apply_move",
    "cable_closures",
    "canonical_form",
    "canonical_key",
    "classify",
    "closure_diagram",
    "closure_pd",
    "configuration_json_schema",
    "contraction_width",
    "depth_label",
    "disentangle",
    "edge_labels",
    "from_json",
    "from_pass_sequences",
    "from_pd",
    "from_polylines",
    "from_stacked_polylines",
    "from_zero_based_pd",
    "is_disentangled",
    "is_semi_disentangled",
    "jones_polynomial",
    "leftmost_endpoint",
    "linking_matrix",
    "move_from_json",
    "plan_next_move",
    "plan_next_move_hulk",
    "reduce",
    "rightmost_endpoint",
    "simplify_pd",
    "to_json",
    "to_multigraph",
    "to_pd",
    "walk_cable",
    "writhe",
]
