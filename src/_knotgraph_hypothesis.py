"""knotgraph's hypothesis entry point, a top-level module so that loading it imports nothing.

Hypothesis runs the ``hypothesis`` entry points of every installed package whenever it is
first imported, in any project of the environment. An entry point inside the ``knotgraph``
package would import ``knotgraph/__init__`` (and numpy, networkx, pydantic, shapely) on every
``import hypothesis``; this module, like hypothesis's own ``_hypothesis_pytestplugin``, lives
outside the package and imports only :mod:`sys`. Registration of
``st.from_type(Configuration)`` happens once both are imported, in either order:

* knotgraph first: ``import hypothesis`` runs :func:`_hypothesis_setup_hook`, which sees
  knotgraph in :data:`sys.modules` and registers.
* hypothesis first: the hook sees no knotgraph and does nothing; ``import knotgraph`` then
  registers, because hypothesis is in :data:`sys.modules`.
"""

from __future__ import annotations

import sys

__all__ = ["_hypothesis_setup_hook"]


def _hypothesis_setup_hook() -> None:
    """Register knotgraph's strategy if knotgraph is imported; otherwise knotgraph will."""
    if "knotgraph" in sys.modules:
        from knotgraph._hypothesis_plugin import register

        register()
