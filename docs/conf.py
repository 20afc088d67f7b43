"""Sphinx configuration of the knotgraph documentation.

Built offline: no CDN, and intersphinx reads the inventories shipped in ``docs/_inventories``
(see its README), never the network.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
os.environ.setdefault("MPLBACKEND", "Agg")

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

import knotgraph

# autosummary regenerates its stubs on every build; drop stale ones (renamed or removed names).
for _stub in (Path(__file__).parent / "gen_modules").glob("*.rst"):
    _stub.unlink()

project = "knotgraph"
author = "knotgraph developers"
copyright = "knotgraph developers"
version = release = knotgraph.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.intersphinx",
    "numpydoc",
    "matplotlib.sphinxext.plot_directive",
    "sphinx_gallery.gen_gallery",
]

exclude_patterns = ["_build", "gen_modules/backreferences", "sg_execution_times.rst"]
templates_path = ["_templates"]
html_theme = "alabaster"
html_static_path = ["_static"]
html_css_files = ["custom.css"]
html_js_files = ["fullsize.js"]
html_theme_options = {
    "page_width": "1240px",
    "body_max_width": "none",
    "description": "Crossing multigraphs for planning how robots untangle cables",
    "fixed_sidebar": False,
    "font_family": "DejaVu Sans, Arial, sans-serif",
    "head_font_family": "DejaVu Sans, Arial, sans-serif",
    "code_font_family": "DejaVu Sans Mono, monospace",
}
html_sidebars = {"**": ["about.html", "navigation.html", "searchbox.html"]}
html_copy_source = False

# Autodoc / autosummary / numpydoc.
autosummary_generate = True
autosummary_imported_members = True
autodoc_typehints = "none"
autodoc_member_order = "bysource"
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = True
# Words of the numpydoc type lines that are prose, not types (left as text, not links).
numpydoc_xref_ignore = {
    "optional",
    "default",
    "of",
    "or",
    "and",
    "the",
    "a",
    "an",
    "to",
    "from",
    "with",
    "by",
    "each",
    "one",
    "per",
    "any",
    "same",
    "shape",
    "length",
    "none",
    "None",
    "True",
    "False",
    "etc",
    "kwargs",
    "args",
    "n",
    "N",
    "k",
    "x",
    "y",
    "z",
    "if",
    "as",
    "in",
    "for",
    "is",
}
# Short names of the type lines, to their documented objects.
numpydoc_xref_aliases = {
    "Axes": "matplotlib.axes.Axes",
    "Artist": "matplotlib.artist.Artist",
    "Figure": "matplotlib.figure.Figure",
    "ndarray": "numpy.ndarray",
    "Configuration": "knotgraph.Configuration",
    "Trace": "knotgraph.Trace",
    "Move": "knotgraph.Move",
    "PlannerState": "knotgraph.PlannerState",
    "Geometry": "knotgraph.Geometry",
    "Bounds": "knotgraph.Bounds",
    "Cable": "knotgraph.Cable",
    "Classification": "knotgraph.Classification",
    "BimanualAction": "knotgraph.BimanualAction",
    "Grip": "knotgraph.actions.Grip",
    "NodeDeletionAction": "knotgraph.actions.NodeDeletionAction",
    "Scene": "knotgraph_sim.Scene",
    "Robot": "knotgraph_sim.Robot",
    "Perception": "knotgraph_sim.Perception",
    "KnotSpec": "knotgraph_sim.KnotSpec",
    "EpisodeResult": "knotgraph_sim.EpisodeResult",
    "Workspace": "knotgraph_sim.Workspace",
    "Camera": "knotgraph_sim.Camera",
    "PhysicsParams": "knotgraph_sim.PhysicsParams",
    # Python's glossary (intersphinx); numpy's glossary terms stay text.
    "path-like": ":term:`python:path-like object`",
    "callable": ":term:`python:callable`",
    "mapping": ":term:`python:mapping`",
    "array_like": "array_like",
    "array-like": "array-like",
}
numpydoc_validation_checks: set[str] = set()

# Pictures in the text (``.. plot::``).
plot_include_source = True
plot_html_show_source_link = False
plot_html_show_formats = False
plot_formats = [("png", 90)]
plot_rcparams = {"figure.max_open_warning": 0}

# The gallery of worked examples.
sphinx_gallery_conf = {
    "examples_dirs": str(ROOT / "examples"),
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"/plot_",
    "backreferences_dir": "gen_modules/backreferences",
    "doc_module": ("knotgraph",),
    "download_all_examples": False,
    "remove_config_comments": True,
    "within_subsection_order": "sphinx_gallery.sorting.FileNameSortKey",
    "matplotlib_animations": False,
    "image_scrapers": ("matplotlib",),
    "reset_modules": ("matplotlib",),
    "show_memory": False,
    "plot_gallery": "True",
}

# numpydoc turns a "References" section into citations; an unreferenced one is not an error.
suppress_warnings = ["ref.citation"]

# Intersphinx, offline: each project's ``objects.inv`` is shipped in ``docs/_inventories`` (the
# target URL is only written into the links; nothing is fetched at build time). Only projects
# whose inventory could be had without the network are listed: see _inventories/README.md.
_INV = Path(__file__).parent / "_inventories"
intersphinx_mapping = {
    "python": ("https://docs.python.org/3.11", str(_INV / "python.inv")),
    # hand-made inventories of the few objects the docs name: _inventories/make_inventories.py
    "numpy": ("https://numpy.org/doc/stable", str(_INV / "numpy.inv")),
    "networkx": ("https://networkx.org/documentation/stable", str(_INV / "networkx.inv")),
    "matplotlib": ("https://matplotlib.org/stable", str(_INV / "matplotlib.inv")),
}
intersphinx_timeout = 1
intersphinx_disabled_reftypes = ["std:doc"]


def _cli_help(target: str, name: str, out: Path) -> None:
    """Write ``NAME --help`` and ``NAME COMMAND --help`` of `target` (a ``main(argv)``) to `out`.

    The commands are read from the top-level usage line (argparse's ``{a,b,c}``) or from typer's
    Commands box; finding none is an error, not a page without them. Run in a subprocess so a
    parser that exits, or a CLI framework that prints to the terminal, cannot end the build.
    """
    code = (
        "import sys\n"
        f"sys.argv = [{name!r}, *sys.argv[1:]]\n"
        f"from {target} import main\n"
        "raise SystemExit(main(sys.argv[1:]))\n"
    )
    env = {**os.environ, "COLUMNS": "96", "NO_COLOR": "1", "TERM": "dumb"}
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT / "src"), env.get("PYTHONPATH", "")])

    def run(*args: str) -> str:
        proc = subprocess.run(
            [sys.executable, "-c", code, *args, "--help"],
            capture_output=True,
            text=True,
            env=env,
            check=False,
            timeout=120,
        )
        lines = proc.stdout.splitlines()
        return "\n".join(ln.rstrip() for ln in lines if not ln.startswith("pybullet build time"))

    import re

    top = run()
    found = re.search(r"\{([\w,-]+)\}", top)  # argparse: usage: prog {a,b,c}
    if found:
        commands = found.group(1).split(",")
    else:  # typer: the first word of each row of the Commands box
        box = top[top.index("Commands") :] if "Commands" in top else ""
        commands = re.findall(r"^│ ([a-z][\w-]*)\s{2,}", box, flags=re.MULTILINE)
    if not commands:
        raise RuntimeError(f"no commands found in the help of {name}")
    parts = [f"$ {name} --help", top]
    for command in commands:
        parts += ["", f"$ {name} {command} --help", run(command)]
    out.parent.mkdir(parents=True, exist_ok=True)
    text = "\n".join(parts).rstrip() + "\n"
    if not out.exists() or out.read_text() != text:
        out.write_text(text)


# The simulator's command-line help, included by sim.rst (regenerated on every build; like the
# simulator's API pages it needs the ``sim`` extra).
_GEN = Path(__file__).parent / "_generated"
_cli_help("knotgraph_sim.cli", "knotgraph-sim", _GEN / "knotgraph-sim.txt")
_cli_help(
    "knotgraph_sim.learned.__main__",
    "python -m knotgraph_sim.learned",
    _GEN / "knotgraph-sim-learned.txt",
)
