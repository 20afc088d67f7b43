"""Registration of :func:`knotgraph.strategies.configurations` for ``st.from_type``.

Called by ``knotgraph/__init__`` when hypothesis is already imported, and by the entry point
(the top-level module ``_knotgraph_hypothesis``) when knotgraph is already imported, so that
installing knotgraph costs ``import hypothesis`` nothing; see that module.
"""

from __future__ import annotations

__all__ = ["_hypothesis_setup_hook", "register"]


def register() -> None:
    """Register :func:`knotgraph.strategies.configurations` for ``st.from_type(Configuration)``.

    Idempotent. The strategy is deferred: this may run while hypothesis itself is importing
    (from its entry point), before :mod:`knotgraph.strategies` can import it.
    """
    from hypothesis import strategies as st

    from knotgraph._model import Configuration

    def build() -> st.SearchStrategy[Configuration]:
        from knotgraph.strategies import configurations

        return configurations()

    st.register_type_strategy(Configuration, st.deferred(build))


def _hypothesis_setup_hook() -> None:
    """The entry point of knotgraph 0.1.0 installs (``knotgraph._hypothesis_plugin``).

    Kept so that an environment installed before the entry point moved keeps working; loading
    it imports knotgraph, so reinstall to get the cheap ``_knotgraph_hypothesis`` one.
    """
    register()
