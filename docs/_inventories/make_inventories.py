"""Write the small intersphinx inventories for numpy, networkx and matplotlib.

Their own ``objects.inv`` files are not installable from the registries this project reaches, so
these list, by hand, only the objects knotgraph's docs name, each with the page of the project's
stable documentation that describes it (the URL schemes of those sites). Run from this folder
after adding an object: ``python make_inventories.py``.
"""

from __future__ import annotations

import pathlib
import zlib

#: project -> (version, [(object, role, page relative to the project's base URL)])
OBJECTS = {
    "numpy": (
        "stable",
        [
            ("numpy.ndarray", "class", "reference/generated/numpy.ndarray.html#numpy.ndarray"),
            ("numpy.random.Generator", "class",
             "reference/random/generator.html#numpy.random.Generator"),
        ],
    ),
    "networkx": (
        "stable",
        [
            ("networkx.MultiGraph", "class",
             "reference/classes/multigraph.html#networkx.MultiGraph"),
            ("networkx.Graph", "class", "reference/classes/graph.html#networkx.Graph"),
        ],
    ),
    "matplotlib": (
        "stable",
        [
            ("matplotlib.axes.Axes", "class",
             "api/_as_gen/matplotlib.axes.Axes.html#matplotlib.axes.Axes"),
            ("matplotlib.figure.Figure", "class",
             "api/_as_gen/matplotlib.figure.Figure.html#matplotlib.figure.Figure"),
            ("matplotlib.artist.Artist", "class",
             "api/_as_gen/matplotlib.artist.Artist.html#matplotlib.artist.Artist"),
        ],
    ),
}  # fmt: skip


def write(project: str, version: str, objects: list[tuple[str, str, str]]) -> bytes:
    """An inventory in Sphinx's version 2 format."""
    header = (
        "# Sphinx inventory version 2\n"
        f"# Project: {project}\n# Version: {version}\n"
        "# The remainder of this file is compressed using zlib.\n"
    ).encode()
    body = "".join(f"{name} py:{role} 1 {uri} -\n" for name, role, uri in objects).encode()
    return header + zlib.compress(body)


if __name__ == "__main__":
    here = pathlib.Path(__file__).parent
    for project, (version, objects) in OBJECTS.items():
        (here / f"{project}.inv").write_bytes(write(project, version, objects))
        print(f"wrote {project}.inv ({len(objects)} objects)")
