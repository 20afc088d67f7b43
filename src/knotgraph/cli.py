"""The ``knotgraph`` command line (needs the ``cli`` extra, typer).

Commands: ``validate FILE``, ``plan FILE``, ``solve FILE``, ``draw FILE -o OUT.png``,
``catalog list``, ``catalog show NAME`` and ``demo --output DIR``. ``FILE`` is a configuration in
the JSON exchange format (:func:`knotgraph.from_json`; ``-`` reads standard input), UTF-8, at
most 16 MiB (``MAX_INPUT_BYTES``), in a regular file: a FIFO, a device, a directory or a socket
is refused before it is opened (:func:`not_a_regular_file`; so are ``/dev/stdin`` on a pipe and
process substitution ``<(cmd)``: pipe such input to ``-``). ``draw`` writes exactly ``OUT``
(PNG when it has no suffix), at ``--dpi`` 1 to 600 and at most 40 megapixels. ``--version``
prints the version; ``-v`` / ``-vv`` / ``-q`` before the command choose what the library's
:mod:`logging` records show on standard error (INFO / DEBUG / errors only; warnings by
default). :func:`sim_main` is the ``knotgraph-sim`` entry point (one line with the install hint
without the ``sim`` extra).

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

import contextlib
import logging
import os
import stat
import sys
from collections.abc import Iterator, Sequence

__all__ = [
    "VERBOSITY",
    "configure_logging",
    "logging_restored",
    "main",
    "not_a_regular_file",
    "sim_main",
]

#: The packages whose loggers the command lines configure.
LOGGERS = ("knotgraph", "knotgraph_sim")
#: What ``-q`` asked for, for commands that show progress of their own (``knotgraph demo``).
VERBOSITY: dict[str, bool] = {"quiet": False}

SIM_INSTALL_HINT = (
    "knotgraph-sim: error: the simulator needs the optional package 'pybullet'; "
    "install it with: pip install 'knotgraph[sim]'"
)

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


_FILE_KINDS = (
    (stat.S_ISDIR, "a directory"),
    (stat.S_ISFIFO, "a FIFO (named pipe)"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISSOCK, "a socket"),
)


def not_a_regular_file(path: str | os.PathLike[str]) -> str | None:
    """Why the command lines refuse to read `path`, or None when it is a regular file.

    Decided by :func:`os.stat` alone, before any open: opening a FIFO without a writer blocks
    for ever, and a device can stream without end. The link is followed, so ``/dev/stdin``
    redirected from a file (``< k.json``) is that file and is read; ``/dev/stdin`` on a pipe,
    and process substitution (``<(cmd)``, a pipe), are refused: pipe such input to ``-``
    (standard input), which the commands read as they read a file. A missing or inaccessible
    path raises the :class:`OSError` of :func:`os.stat`. (Only the check is atomic: a path
    replaced by a FIFO between this check and the open would still block; that needs someone
    changing the file system under the command.)

    Parameters
    ----------
    path : str or os.PathLike
        The path given on the command line.

    Returns
    -------
    str or None
        A one-line reason naming what `path` is instead, or None.

    Examples
    --------
    >>> import os, tempfile
    >>> from knotgraph.cli import not_a_regular_file
    >>> folder = tempfile.mkdtemp()
    >>> not_a_regular_file(folder)
    'not a regular file but a directory'
    >>> os.rmdir(folder)
    """
    mode = os.stat(path).st_mode
    if stat.S_ISREG(mode):
        return None
    kind = next((name for test, name in _FILE_KINDS if test(mode)), "a special file")
    return f"not a regular file but {kind}"


def configure_logging(prog: str, verbose: int, quiet: bool) -> None:
    """Send knotgraph's log records to stderr: warnings by default, ``-v`` INFO, ``-vv`` DEBUG.

    Each line reads ``PROG: LEVEL: LOGGER: MESSAGE``. Calling it again replaces the handler it
    added before.

    Parameters
    ----------
    prog : str
        The program's name, at the start of every line.
    verbose : int
        How many ``-v`` were given.
    quiet : bool
        ``-q``: errors only (wins over `verbose`).
    """
    level = logging.WARNING
    if quiet:
        level = logging.ERROR
    elif verbose >= 2:
        level = logging.DEBUG
    elif verbose == 1:
        level = logging.INFO
    handler = logging.StreamHandler(sys.stderr)
    handler.setLevel(level)
    handler.setFormatter(logging.Formatter(f"{prog}: %(levelname)s: %(name)s: %(message)s"))
    handler.set_name("knotgraph-cli")
    for name in LOGGERS:
        logger = logging.getLogger(name)
        for old in [h for h in logger.handlers if h.get_name() == "knotgraph-cli"]:
            logger.removeHandler(old)
        logger.addHandler(handler)
        logger.setLevel(level)
        logger.propagate = False
    VERBOSITY["quiet"] = quiet


@contextlib.contextmanager
def logging_restored() -> Iterator[None]:
    """Put knotgraph's loggers back as they were when the block ends (for in-process runs)."""
    loggers = [logging.getLogger(name) for name in LOGGERS]
    saved = [(lg, lg.level, lg.propagate, list(lg.handlers)) for lg in loggers]
    try:
        yield
    finally:
        for logger, level, propagate, handlers in saved:
            logger.setLevel(level)
            logger.propagate = propagate
            logger.handlers[:] = handlers
        VERBOSITY["quiet"] = False


def sim_main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``knotgraph-sim`` console script.

    Runs :func:`knotgraph_sim.cli.main`; without the ``sim`` extra (PyBullet) it prints one line
    with the install hint and returns 2, as :func:`main` does without typer.

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments, without the program name.

    Returns
    -------
    int
        The exit status (see ``knotgraph-sim --help``).
    """
    from knotgraph.exceptions import MissingDependencyError

    try:
        from knotgraph_sim.cli import main as run_sim
    except MissingDependencyError:
        print(SIM_INSTALL_HINT, file=sys.stderr)
        return 2
    except ImportError as err:
        name = err.name or "a dependency"
        print(
            f"knotgraph-sim: error: cannot import {name!r}; "
            "install the simulator with: pip install 'knotgraph[sim]'",
            file=sys.stderr,
        )
        return 2
    return run_sim(list(sys.argv[1:] if argv is None else argv))
