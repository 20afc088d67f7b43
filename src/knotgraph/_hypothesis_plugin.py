"""Hypothesis entry point, kept apart from `knotgraph.strategies` to avoid an import cycle.

Hypothesis loads its entry points while it is first imported; importing the strategies module
(which imports hypothesis) from here only when the hook runs keeps that safe.
"""

from __future__ import annotations

__all__ = ["_hypothesis_setup_hook"]


def _hypothesis_setup_hook() -> None:
    """Register :func:`knotgraph.strategies.configurations` for ``st.from_type(Configuration)``."""
    from hypothesis import strategies as st

    from knotgraph._model import Configuration

    def build() -> st.SearchStrategy[Configuration]:
        from knotgraph.strategies import configurations

        return configurations()

    # Deferred: the hook may run while knotgraph.strategies is itself importing hypothesis.
    st.register_type_strategy(Configuration, st.deferred(build))
