"""knotgraph: crossing multigraphs with depth labels for planning cable disentangling."""

from knotgraph._builders import from_pass_sequences
from knotgraph._model import (
    Bounds,
    Cable,
    Configuration,
    Geometry,
    HalfEdge,
    Pass,
    PassRef,
)
from knotgraph.exceptions import KnotGraphError

__version__ = "0.1.0"

__all__ = [
    "Bounds",
    "Cable",
    "Configuration",
    "Geometry",
    "HalfEdge",
    "KnotGraphError",
    "Pass",
    "PassRef",
    "from_pass_sequences",
]
