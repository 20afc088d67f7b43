"""The ``knotgraph`` command line (needs the ``cli`` extra, typer).

Commands: ``validate FILE``, ``plan FILE``, ``solve FILE``, ``draw FILE -o OUT.png``,
``catalog list``, ``catalog show NAME`` and ``demo --output DIR``. ``FILE`` is a configuration in
the JSON exchange format (:func:`knotgraph.from_json`; ``-`` reads standard input), UTF-8, at
most 16 MiB (``MAX_INPUT_BYTES``). ``draw`` writes exactly ``OUT`` (PNG when it has no suffix),
at ``--dpi`` 1 to 600 and at most 40 megapixels.

Every error prints one line on standard error, starting ``knotgraph:``, and exits with:

- ``1``: an error in the input (unreadable, not UTF-8, too large, not a valid configuration, a
  file that cannot be written);
- ``2``: a usage error (unknown command or option, a bad option value, a missing argument), and
  running without typer installed;
- ``3``: an internal error, a bug in knotgraph (the line names the exception; please report it).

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
        0 on success, 1 on an error in the input, 2 on a usage error or without typer, 3 on an
        internal error.
    """
    try:
        from knotgraph._cli_app import run
    except ImportError as err:
        if err.name != "typer":
            raise
        print(INSTALL_HINT, file=sys.stderr)
        return 2
    args = list(sys.argv[1:] if argv is None else argv)
    try:
        return run(args)
    except SystemExit as exit_:
        code = exit_.code
        return code if isinstance(code, int) else (0 if code is None else 1)
