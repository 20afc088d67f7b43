"""The ``knotgraph`` command line (needs the ``cli`` extra, typer).

Commands: ``validate FILE``, ``plan FILE``, ``solve FILE``, ``draw FILE -o OUT.png``,
``catalog list``, ``catalog show NAME`` and ``demo --output DIR``. ``FILE`` is a configuration in
the JSON exchange format (:func:`knotgraph.from_json`; ``-`` reads standard input). Errors print
one line on standard error and exit with status 1; a usage error exits with 2, and so does
running without typer installed.

Examples
--------
>>> from knotgraph.cli import main
>>> main(["catalog", "--help"])  # doctest: +SKIP
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

__all__ = ["main"]

INSTALL_HINT = (
    "knotgraph: the command line needs the optional package 'typer'; "
    "install it with: pip install 'knotgraph[cli]'"
)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line with `argv` (``sys.argv[1:]`` by default); return the exit status.

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments, without the program name.

    Returns
    -------
    int
        0 on success, 1 on an error in the input, 2 on a usage error or without typer.
    """
    try:
        from knotgraph._cli_app import build_app
    except ImportError as err:
        if err.name != "typer":
            raise
        print(INSTALL_HINT, file=sys.stderr)
        return 2
    app = build_app()
    args = list(sys.argv[1:] if argv is None else argv)
    try:
        app(args=args, prog_name="knotgraph")
    except SystemExit as exit_:
        code = exit_.code
        return code if isinstance(code, int) else (0 if code is None else 1)
    return 0
