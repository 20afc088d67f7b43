"""knotgraph: crossing multigraphs with depth labels for planning cable disentangling."""

from knotgraph._builders import from_pass_sequences
from knotgraph._canonical import canonical_form, canonical_key
from knotgraph._graph import (
    CrossingNode,
    EndpointNode,
    SegmentKey,
    depth_label,
    edge_labels,
    to_multigraph,
    walk_cable,
)
from knotgraph._json import configuration_json_schema, from_json, to_json
from knotgraph._model import (
    Bounds,
    Cable,
    Configuration,
    Geometry,
    HalfEdge,
    Pass,
    PassRef,
)
from knotgraph._pd import OpenPD, from_pd, to_pd
from knotgraph.exceptions import KnotGraphError

__version__ = "0.1.0"

__all__ = [
    "Bounds",
    "Cable",
    "Configuration",
    "CrossingNode",
    "EndpointNode",
    "Geometry",
    "HalfEdge",
    "KnotGraphError",
    "OpenPD",
    "Pass",
    "PassRef",
    "SegmentKey",
    "canonical_form",
    "canonical_key",
    "configuration_json_schema",
    "depth_label",
    "edge_labels",
    "from_json",
    "from_pass_sequences",
    "from_pd",
    "to_json",
    "to_multigraph",
    "to_pd",
    "walk_cable",
]
