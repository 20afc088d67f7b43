"""The typer application behind :mod:`knotgraph.cli` (imported only when typer is installed)."""

import contextlib
import json
import logging
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Annotated, Any

import typer
from pydantic import ValidationError

from knotgraph._execute import Trace, disentangle
from knotgraph._json import from_json
from knotgraph._model import Bounds, Configuration
from knotgraph._moves import CableExtraction, Done, NodeDeletion, Reidemeister
from knotgraph._planner import PlannerState, plan_next_move, plan_next_move_hulk
from knotgraph._reduce import classify
from knotgraph.cli import VERBOSITY, configure_logging, logging_restored, not_a_regular_file
from knotgraph.exceptions import KnotGraphError

__all__ = [
    "CATALOG_BOUNDS",
    "MAX_DPI",
    "MAX_INPUT_BYTES",
    "MAX_PIXELS",
    "arm_roles",
    "build_app",
    "print_version",
    "run",
    "run_command",
]

AnyMove = Reidemeister | NodeDeletion | CableExtraction | Done

#: The demo's fallback when the catalogue is missing: DESIGN's overhand worked example.
OVERHAND = {"rope": [("c1", 0), ("c2", 1), ("c3", 0), ("c1", 1), ("c2", 0), ("c3", 1)]}
#: The catalogue knot the demo solves by default, when it exists.
DEMO_KNOT = "figure_eight"
#: The workspace bounds (metres) given to catalogue knots by ``catalog show`` and ``demo``: a
#: 20 cm square centred on the origin. The catalogue's knots lie within about 7.5 cm of it, so
#: every side keeps at least 2.5 cm, and Reidemeister and Cable Extraction moves get actions.
CATALOG_BOUNDS = Bounds(-0.10, -0.10, 0.10, 0.10)


#: The largest configuration file (or standard input) the commands read, in bytes (16 MiB).
MAX_INPUT_BYTES = 16 * 1024 * 1024
#: The largest ``--dpi`` that ``draw`` accepts.
MAX_DPI = 600
#: The largest image (width times height, in pixels) that ``draw`` writes: 40 megapixels.
MAX_PIXELS = 40_000_000

#: Exit status: an error in the input (a bad file, an invalid configuration, an I/O failure).
EXIT_INPUT = 1
#: Exit status: a usage error (an unknown command or option, a bad option value).
EXIT_USAGE = 2
#: Exit status: an internal error, a bug in knotgraph; the line names the exception.
EXIT_INTERNAL = 3


class _UserError(Exception):
    """An error already worded for the user."""


def _one_line(text: str) -> str:
    return " ".join(text.split())


@contextlib.contextmanager
def _errors() -> Iterator[None]:
    """Turn every error into one line on stderr: status 1 for the input, 3 for a bug."""
    try:
        yield
    except (KnotGraphError, ValidationError, OSError, _UserError) as err:
        text = _one_line(str(err)) if not isinstance(err, ValidationError) else _pyd(err)
        if isinstance(err, OSError) and err.filename is not None and err.strerror:
            text = f"{err.filename}: {err.strerror}"
        typer.echo(f"knotgraph: error: {text}", err=True)
        raise typer.Exit(EXIT_INPUT) from None
    except MemoryError:
        typer.echo("knotgraph: error: out of memory", err=True)
        raise typer.Exit(EXIT_INPUT) from None
    except typer.Exit:
        raise
    except Exception as err:  # a bug: still one line, and a status of its own
        typer.echo(
            f"knotgraph: internal error: {type(err).__name__}: {_one_line(str(err))}", err=True
        )
        raise typer.Exit(EXIT_INTERNAL) from None


def _pyd(err: ValidationError) -> str:
    first = err.errors()[0]
    where = ".".join(str(p) for p in first.get("loc", ()))
    more = f" (and {err.error_count() - 1} more)" if err.error_count() > 1 else ""
    return f"invalid input at {where or 'top level'}: {first.get('msg', '')}{more}"


def _load(path: Path) -> Configuration:
    """Read at most :data:`MAX_INPUT_BYTES` of UTF-8 JSON from `path` ('-': stdin) and parse it.

    A path that is not a regular file (a FIFO, a device, a directory, a socket) is refused
    before it is opened (:func:`knotgraph.cli.not_a_regular_file`).
    """
    data: str | bytes
    if str(path) == "-":
        name = "<stdin>"
        stream = getattr(sys.stdin, "buffer", None)
        data = (
            stream.read(MAX_INPUT_BYTES + 1)
            if stream is not None
            else sys.stdin.read(MAX_INPUT_BYTES + 1)
        )
    else:
        name = str(path)
        problem = not_a_regular_file(path)  # before any open: a FIFO's would block
        if problem is not None:
            raise _UserError(f"{name}: {problem}; give a file, or '-' to read standard input")
        with path.open("rb") as file:
            data = file.read(MAX_INPUT_BYTES + 1)
    if len(data) > MAX_INPUT_BYTES:
        raise _UserError(f"{name}: larger than the limit of {MAX_INPUT_BYTES} bytes")
    if isinstance(data, bytes):
        try:
            data = data.decode("utf-8")
        except UnicodeDecodeError as err:
            raise _UserError(
                f"{name}: not UTF-8 text (byte {data[err.start]:#04x} at offset {err.start}); "
                f"configuration files are UTF-8 JSON"
            ) from None
    return from_json(data)


def _describe(move: AnyMove) -> str:
    if isinstance(move, Reidemeister):
        return (
            f"Reidemeister: pull {move.right.cable}:{move.right.end} (v_r) right and "
            f"{move.left.cable}:{move.left.end} (v_l) left"
        )
    if isinstance(move, NodeDeletion):
        return (
            f"Node Deletion at {move.crossing}: draw {move.end.cable}:{move.end.end} back through "
            f"it, undoing pass {move.target.index} of {move.cable} (hold {move.hold.cable} pass "
            f"{move.hold.index} on top)"
        )
    if isinstance(move, CableExtraction):
        pin = f", soft-pin {move.pin_end.cable}:{move.pin_end.end}" if move.pin_end else ""
        return (
            f"Cable Extraction of {move.cable}: grasp {move.grasp_end.cable}:{move.grasp_end.end}"
            f"{pin}"
        )
    return "Done: no cable left"


def _end(ref: Any) -> str:
    return f"end {ref.end} of cable {ref.cable}"


def arm_roles(move: AnyMove) -> str:
    """What each arm does in `move`, in words: which arm pulls and which holds or pins.

    Examples
    --------
    >>> from knotgraph._moves import EndRef
    >>> arm_roles(Reidemeister(right=EndRef("a", 1), left=EndRef("a", 0)))
    'right arm pulls end 1 of cable a to the right; left arm pulls end 0 of cable a to the left'
    """
    if isinstance(move, Reidemeister):
        return (
            f"right arm pulls {_end(move.right)} to the right; "
            f"left arm pulls {_end(move.left)} to the left"
        )
    if isinstance(move, NodeDeletion):
        # The planner gives the pull to the arm on its side (the one further right goes to the
        # right arm); the hold is the arm that does not move. Without an action: either arm.
        pull, hold = "one arm", "the other"
        if move.action is not None:
            still = move.action.right.dx == 0 and move.action.right.dy == 0
            pull, hold = ("left arm", "right arm") if still else ("right arm", "left arm")
        return (
            f"{pull} pulls cable {move.cable} (segment {move.pull_segment}) away from "
            f"crossing {move.crossing}, drawing {_end(move.end)} back through it; "
            f"{hold} holds crossing {move.crossing} (cable {move.hold.cable} pass "
            f"{move.hold.index} on top)"
        )
    if isinstance(move, CableExtraction):
        left = (
            f"left arm soft-pins {_end(move.pin_end)}"
            if move.pin_end is not None
            else "left arm stays clear"
        )
        return f"right arm pulls {_end(move.grasp_end)} out of the workspace; {left}"
    return "both arms rest"


def _action_lines(move: AnyMove) -> list[str]:
    action = getattr(move, "action", None)
    if action is None:
        return []
    out = []
    for side, arm in (("right", action.right), ("left", action.left)):
        kind = "grasp" if arm.grasp else "soft pin"
        out.append(
            f"    {side:5} arm: ({arm.x:.4f}, {arm.y:.4f}) theta={arm.theta:+.3f} "
            f"move ({arm.dx:+.4f}, {arm.dy:+.4f}) {kind}"
        )
    return out


def _summary(config: Configuration) -> str:
    result = classify(config)
    return (
        f"{_plural(len(config.cables), 'cable')}, {_plural(config.crossing_count, 'crossing')} "
        f"({len(result.nontrivial_crossings)} non-trivial), {_plural(config.pass_count, 'pass')}"
    )


def _plural(n: int, word: str) -> str:
    return f"{n} {word}" if n == 1 else f"{n} {word}{'es' if word.endswith('s') else 's'}"


def _print_trace(trace: Trace) -> None:
    for step, (before, move) in enumerate(zip(trace.configurations, trace.moves, strict=True)):
        typer.echo(f"step {step + 1}: {_describe(move)}")
        if not isinstance(move, Done):
            typer.echo(f"    arms: {arm_roles(move)}")
        for line in _action_lines(move):
            typer.echo(line)
        if not isinstance(move, Done):
            after = trace.configurations[step + 1]
            typer.echo(f"    now: {_summary(after)}" if after.cables else "    now: scene done")
        del before
    typer.echo(f"{_plural(trace.move_count, 'move')}: {_move_counts(trace)}")


def _move_counts(trace: Trace) -> str:
    """``1 Reidemeister, 2 Node Deletions, 1 Cable Extraction``."""
    return (
        f"{trace.count('reidemeister')} Reidemeister, "
        f"{_plural(trace.count('node_deletion'), 'Node Deletion')}, "
        f"{_plural(trace.count('cable_extraction'), 'Cable Extraction')}"
    )


def _catalog() -> Any:
    try:
        from knotgraph import catalog
    except ImportError:
        return None
    return catalog


FileArg = Annotated[Path, typer.Argument(help="Configuration JSON file ('-' for stdin).")]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print JSON instead of text.")]


def build_app() -> typer.Typer:
    """The typer application with every command."""
    app = typer.Typer(
        name="knotgraph",
        help="Plan and check IRON-MAN disentangling moves for knotted cables.",
        no_args_is_help=True,
        add_completion=False,
        pretty_exceptions_enable=False,
    )
    catalog_app = typer.Typer(help="The built-in knot catalogue.", no_args_is_help=True)
    app.add_typer(catalog_app, name="catalog")

    @app.callback()
    def main(
        version: Annotated[
            bool,
            typer.Option(
                "--version",
                is_eager=True,
                callback=print_version,
                help="Print the version and exit.",
            ),
        ] = False,
        verbose: Annotated[
            int,
            typer.Option(
                "--verbose", "-v", count=True, help="Log more: -v progress, -vv planner decisions."
            ),
        ] = 0,
        quiet: Annotated[
            bool, typer.Option("--quiet", "-q", help="Log errors only; no progress.")
        ] = False,
    ) -> None:
        """Plan and check IRON-MAN disentangling moves for knotted cables."""
        del version
        configure_logging("knotgraph", verbose, quiet)

    @app.command()
    def validate(file: FileArg) -> None:
        """Check FILE against the diagram model; print a summary."""
        with _errors():
            config = _load(file)
            extras = [
                "geometry" if config.geometry is not None else "no geometry",
                "planar map" if config.planar_map is not None else "no planar map",
            ]
            typer.echo(f"{file}: valid: {_summary(config)}; {', '.join(extras)}")

    @app.command()
    def plan(
        file: FileArg,
        reidemeister_done: Annotated[
            bool, typer.Option(help="The opening Reidemeister move was already made.")
        ] = False,
        hulk: Annotated[bool, typer.Option(help="Use the HULK baseline.")] = False,
        as_json: JsonOpt = False,
    ) -> None:
        """Print the next move for FILE."""
        with _errors():
            config = _load(file)
            planner = plan_next_move_hulk if hulk else plan_next_move
            move = planner(config, state=PlannerState(reidemeister_done=reidemeister_done))
            if as_json:
                typer.echo(move.model_dump_json())
                return
            typer.echo(_describe(move))
            if not isinstance(move, Done):
                typer.echo(f"    arms: {arm_roles(move)}")
            for line in _action_lines(move):
                typer.echo(line)

    @app.command()
    def solve(
        file: FileArg,
        hulk: Annotated[bool, typer.Option(help="Use the HULK baseline.")] = False,
        as_json: JsonOpt = False,
        draw_to: Annotated[
            Path | None,
            typer.Option(
                "--draw",
                help="Also draw the whole solution, one panel per move, to this image "
                "(PNG, SVG or PDF by suffix).",
            ),
        ] = None,
        dpi: Annotated[
            int, typer.Option(help=f"With --draw: resolution, 1 to {MAX_DPI}.", min=1, max=MAX_DPI)
        ] = 100,
    ) -> None:
        """Run the planner on FILE until done; print the trace step by step."""
        with _errors():
            config = _load(file)
            trace = disentangle(config, planner=plan_next_move_hulk if hulk else plan_next_move)
            if as_json:
                typer.echo(trace.model_dump_json())
            else:
                typer.echo(f"start: {_summary(config)}")
                _print_trace(trace)
            if draw_to is not None:
                _draw_trace(trace, draw_to, dpi)
                typer.echo(f"wrote {draw_to}", err=as_json)

    @app.command()
    def draw(
        file: FileArg,
        output: Annotated[Path, typer.Option("--output", "-o", help="The image to write.")],
        labels: Annotated[bool, typer.Option(help="Write the X(v, e) labels.")] = False,
        move: Annotated[bool, typer.Option(help="Overlay the next IRON-MAN move.")] = False,
        reidemeister_done: Annotated[
            bool, typer.Option(help="With --move: the Reidemeister move was made.")
        ] = False,
        dpi: Annotated[
            int, typer.Option(help=f"Resolution, 1 to {MAX_DPI}.", min=1, max=MAX_DPI)
        ] = 120,
    ) -> None:
        """Draw FILE's diagram to an image (PNG, SVG or PDF, by OUTPUT's suffix; PNG without).

        The image is written to OUTPUT exactly; it may have at most 40 megapixels.
        """
        with _errors():
            config = _load(file)
            from knotgraph import draw as kd

            if move:
                state = PlannerState(reidemeister_done=reidemeister_done)
                art = kd.draw_move(config, plan_next_move(config, state=state), labels=labels)
                fig = art.ax.get_figure(root=True)
            else:
                fig = kd.draw_configuration(config, labels=labels).ax.get_figure(root=True)
            assert fig is not None
            import matplotlib.pyplot as plt

            try:
                _save(fig, output, dpi)
            finally:
                plt.close("all")
            typer.echo(f"wrote {output}")

    @catalog_app.command("list")
    def catalog_list(as_json: JsonOpt = False) -> None:
        """List the catalogue's knots by tier."""
        with _errors():
            catalog = _require_catalog()
            entries = [catalog.get(name) for name in catalog.list_knots()]
            if as_json:
                rows = [{"name": e.name, "tier": e.tier, "cables": e.n_cables} for e in entries]
                typer.echo(json.dumps(rows))
                return
            for e in entries:
                typer.echo(f"tier {e.tier}  {e.name:24} {_plural(e.n_cables, 'cable')}")

    @catalog_app.command("show")
    def catalog_show(
        name: Annotated[str, typer.Argument(help="The knot's name (see 'catalog list').")],
        variant: Annotated[str, typer.Option(help="'loose' or 'dense'.")] = "loose",
        bounds: Annotated[
            bool,
            typer.Option(
                help="Give the knot the default workspace bounds, a 20 cm square centred on "
                "the origin, so that every move gets arm actions."
            ),
        ] = True,
        as_json: JsonOpt = False,
    ) -> None:
        """Describe one catalogue knot and how IRON-MAN solves it."""
        with _errors():
            catalog = _require_catalog()
            if variant not in ("loose", "dense"):
                raise _UserError(f"variant must be 'loose' or 'dense', not {variant!r}")
            entry = catalog.get(name)
            config = entry.configuration(variant=variant)
            if bounds:
                config = with_bounds(config, CATALOG_BOUNDS)
            if as_json:
                from knotgraph._json import to_json

                typer.echo(to_json(config))
                return
            trace = disentangle(config)
            typer.echo(f"{entry.name} (tier {entry.tier}, {variant})")
            description = getattr(entry, "description", "")
            if description:
                typer.echo(f"  {description}")
            typer.echo(f"  {_summary(config)}")
            hulk_moves = disentangle(config, planner=plan_next_move_hulk).move_count
            typer.echo(
                f"  IRON-MAN: {_plural(trace.move_count, 'move')} "
                f"({_plural(trace.count('node_deletion'), 'Node Deletion')}); "
                f"HULK: {_plural(hulk_moves, 'move')}"
            )

    @app.command()
    def demo(
        output: Annotated[Path, typer.Option("--output", "-o", help="Folder for the images.")] = (
            Path("demo-output")
        ),
        knot: Annotated[str | None, typer.Option(help="A catalogue knot to solve.")] = None,
        sim: Annotated[bool, typer.Option(help="Also run the simulated episode.")] = True,
    ) -> None:
        """Solve a catalogue knot step by step, writing a PNG per step and a strip."""
        with _errors():
            _demo(output, knot, sim)

    return app


def print_version(value: bool) -> None:
    """The ``--version`` callback: print ``knotgraph VERSION`` and exit 0 when `value` is set."""
    if value:
        from knotgraph import __version__

        typer.echo(f"knotgraph {__version__}")
        raise typer.Exit(0)


def with_bounds(config: Configuration, bounds: Bounds) -> Configuration:
    """`config` with workspace `bounds` (a configuration without geometry is returned as is)."""
    if config.geometry is None:
        return config
    from knotgraph._json import to_json

    document = json.loads(to_json(config))
    document["geometry"]["bounds"] = list(bounds)
    return from_json(json.dumps(document))


def _draw_trace(trace: Trace, output: Path, dpi: int) -> None:
    """Write the strip of `trace`'s moves, one panel each, to exactly `output`."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from knotgraph import draw as kd

    try:
        strip = kd.draw_trace(trace, ncols=min(4, len(trace.moves)))
        strip.figure.tight_layout()
        _save(strip.figure, output, dpi)
    finally:
        plt.close("all")


def _save(fig: Any, output: Path, dpi: int) -> None:
    """Write `fig` to exactly `output`, in the format its suffix names (PNG without one)."""
    fmt = output.suffix[1:].lower() or "png"
    supported = fig.canvas.get_supported_filetypes()
    if fmt not in supported:
        raise _UserError(
            f"cannot write {output}: unknown image format {fmt!r}; use one of "
            f"{', '.join(sorted(supported))}"
        )
    box = fig.get_tightbbox(fig.canvas.get_renderer())
    pixels = box.width * dpi * box.height * dpi
    if not pixels <= MAX_PIXELS:
        raise _UserError(
            f"cannot write {output}: the image would have {pixels / 1e6:.0f} megapixels at "
            f"{dpi} dpi, over the limit of {MAX_PIXELS / 1e6:.0f}; use a lower --dpi"
        )
    fig.savefig(output, format=fmt, dpi=dpi, bbox_inches="tight")


def run(args: list[str]) -> int:
    """Run the command line on `args`; every error is one line on stderr. Return the status."""
    command = typer.main.get_command(build_app())
    with logging_restored():
        return run_command(command, args, "knotgraph")


def run_command(command: Any, args: list[str], prog: str) -> int:
    """Run the click `command` (a typer application's) on `args`, without tracebacks.

    Shared by ``knotgraph`` and ``knotgraph-sim``: a usage error is one line
    ``PROG: usage error: ...`` and status 2 (no arguments at all: the help, when the application
    asks for it), any other error one line and status 1 or, for a bug, 3.

    Parameters
    ----------
    command : click.Command
        From :func:`typer.main.get_command`.
    args : list of str
        The arguments, without the program name.
    prog : str
        The program's name, at the start of every error line.

    Returns
    -------
    int
        The exit status.
    """
    try:
        result = command.main(args=args, prog_name=prog, standalone_mode=False)
    except Exception as err:
        names = {cls.__name__ for cls in type(err).__mro__}
        if "NoArgsIsHelpError" in names:  # no arguments: the help, as click prints it
            ctx = getattr(err, "ctx", None)
            typer.echo(ctx.get_help() if ctx is not None else "", err=True)
            return EXIT_USAGE
        if "UsageError" in names:
            typer.echo(f"{prog}: usage error: {_one_line(_message(err))}", err=True)
            return EXIT_USAGE
        if "Abort" in names:
            typer.echo(f"{prog}: aborted", err=True)
            return EXIT_INPUT
        if "ClickException" in names:
            typer.echo(f"{prog}: error: {_one_line(_message(err))}", err=True)
            return int(getattr(err, "exit_code", EXIT_INPUT))
        typer.echo(f"{prog}: internal error: {type(err).__name__}: {_one_line(str(err))}", err=True)
        return EXIT_INTERNAL
    return result if isinstance(result, int) else 0


def _message(err: Exception) -> str:
    format_message = getattr(err, "format_message", None)
    return str(format_message()) if callable(format_message) else str(err)


def _require_catalog() -> Any:
    catalog = _catalog()
    if catalog is None:
        raise _UserError("the knot catalogue (knotgraph.catalog) is not available")
    return catalog


def _demo(output: Path, knot: str | None, sim: bool) -> None:
    from knotgraph._builders import from_pass_sequences

    started = time.monotonic()
    catalog = _catalog()
    if catalog is not None:
        names = catalog.list_knots()
        name = knot or (DEMO_KNOT if DEMO_KNOT in names else names[0])
        config = with_bounds(catalog.get(name).configuration(variant="loose"), CATALOG_BOUNDS)
        title = f"catalogue knot {name!r}"
    elif knot is not None:
        raise _UserError("the knot catalogue (knotgraph.catalog) is not available")
    else:
        name = "overhand"
        config = from_pass_sequences(OVERHAND)
        title = "the overhand worked example (no catalogue installed)"
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from knotgraph import draw as kd

    output.mkdir(parents=True, exist_ok=True)
    typer.echo(f"solving {title}: {_summary(config)}")
    trace = disentangle(config)
    _print_trace(trace)
    for step, (before, move) in enumerate(zip(trace.configurations, trace.moves, strict=True)):
        art = kd.draw_move(before, move, title=f"step {step + 1}. {kd._describe(move)}")
        path = output / f"{name}_step{step + 1:02d}.png"
        art.ax.get_figure(root=True).savefig(path, dpi=110)  # type: ignore[union-attr]
        plt.close("all")
        typer.echo(f"wrote {path}")
    strip = kd.draw_trace(trace, ncols=min(4, len(trace.moves)))
    strip.figure.tight_layout()
    strip_path = output / f"{name}_strip.png"
    strip.figure.savefig(strip_path, dpi=90)
    plt.close("all")
    typer.echo(f"wrote {strip_path}")
    if sim:
        _demo_sim(output, name)
    typer.echo(f"demo finished in {time.monotonic() - started:.1f} s")


class _ProgressHandler(logging.Handler):
    """Echo the simulator's per-action INFO records as the demo's progress lines (stderr)."""

    def emit(self, record: logging.LogRecord) -> None:
        """Print ``  sim: MESSAGE``."""
        typer.echo(f"  sim: {record.getMessage()}", err=True)


def _demo_sim(output: Path, knot: str) -> None:
    """Run the simulated episode of `knot`, showing each action, and print its outcome."""
    try:
        import knotgraph_sim
    except ImportError as err:  # includes MissingDependencyError (no pybullet)
        typer.echo(f"simulation skipped: {' '.join(str(err).split())}")
        return
    episode = getattr(knotgraph_sim, "run_demo_episode", None)
    if episode is None:
        typer.echo("simulation skipped: knotgraph_sim has no run_demo_episode")
        return
    shown = "" if VERBOSITY["quiet"] else " (each action is shown as it ends)"
    typer.echo(f"running the simulated episode of {knot!r}{shown} ...")
    logger = logging.getLogger("knotgraph_sim._episode")
    handler = _ProgressHandler(logging.INFO)
    previous = logger.level
    if not VERBOSITY["quiet"]:
        logger.addHandler(handler)
        if logger.getEffectiveLevel() > logging.INFO:
            logger.setLevel(logging.INFO)
    try:
        result = episode(str(output), knot=knot)
    finally:
        logger.removeHandler(handler)
        logger.setLevel(previous)
    actions = result.total_actions
    if result.success:
        typer.echo(f"simulated episode succeeded: {_plural(actions, 'action')}")
    else:
        note = f" ({' '.join(str(result.note).split())})" if result.note else ""
        typer.echo(
            f"simulated episode failed: failure mode {result.failure_mode}{note} after "
            f"{_plural(actions, 'action')}"
        )
    if result.gif is not None:
        typer.echo(f"wrote {result.gif}")
    if result.strip is not None:
        typer.echo(f"wrote {result.strip}")
