"""Sphinx configuration of the knotgraph documentation (built offline: no intersphinx, no CDN)."""

from __future__ import annotations

import os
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
    "numpydoc",
    "matplotlib.sphinxext.plot_directive",
    "sphinx_gallery.gen_gallery",
]

exclude_patterns = ["_build", "gen_modules/backreferences", "sg_execution_times.rst"]
templates_path = ["_templates"]
html_theme = "alabaster"
html_static_path: list[str] = []
html_theme_options = {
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
numpydoc_xref_param_type = False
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
