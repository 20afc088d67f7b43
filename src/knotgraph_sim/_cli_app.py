"""The typer application behind ``knotgraph-sim`` (:func:`knotgraph_sim.cli.main`).

Built as ``knotgraph``'s (:mod:`knotgraph._cli_app`): the same ``--version``, ``-v`` / ``-q``,
one-line errors and exit statuses (:func:`knotgraph._cli_app.run_command`). The commands'
work is in :mod:`knotgraph_sim.cli` (``bench_command``, ``report_command``, ``demo_command``);
the executor options are built from :data:`knotgraph_sim._executors.EXECUTOR_OPTIONS`, as
``python -m knotgraph_sim.learned`` builds its argparse ones.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Annotated, Any

import typer

from knotgraph._cli_app import print_version, run_command
from knotgraph.cli import VERBOSITY, configure_logging, logging_restored
from knotgraph.exceptions import InvalidActionError
from knotgraph_sim import cli
from knotgraph_sim._executors import (
    EXECUTOR_OPTIONS,
    ExecutorOption,
    non_negative_int,
    positive_int,
)

__all__ = ["PROG", "build_app", "run"]

#: The program's name, at the start of every error line.
PROG = "knotgraph-sim"
PLANNER_CHOICES = ("iron-man", "hulk", "both")


def _checked(check: Callable[[str], Any]) -> Callable[[str], Any]:
    """A typer ``parser`` from an option's `check`: its :class:`ValueError` is a usage error."""

    def read(text: str) -> Any:
        try:
            return check(text)
        except ValueError as err:
            raise typer.BadParameter(str(err)) from None

    return read


def _planner(text: str) -> str:
    if text not in PLANNER_CHOICES:
        raise InvalidActionError(f"must be one of {', '.join(PLANNER_CHOICES)}, not {text!r}")
    return text


def _tiers(values: list[str] | None) -> tuple[int, ...]:
    try:
        return cli.parse_tiers(values)
    except ValueError as err:
        raise typer.BadParameter(str(err), param_hint="'--tiers'") from None


def _option(flag: str) -> ExecutorOption:
    return next(o for o in EXECUTOR_OPTIONS if o.flag == flag)


def _default(flag: str) -> Any:
    return _option(flag).default


def _executor_option(flag: str) -> Any:
    option = _option(flag)
    return typer.Option(
        flag,
        parser=_checked(option.check),
        metavar=option.metavar,
        show_default=False,
        help=_sentence(option.help.format(task="episode")),
    )


def _sentence(text: str) -> str:
    return text[:1].upper() + text[1:] + "."


def _guard(command: Callable[[], int]) -> None:
    """Run `command`: an error is one line on stderr (:func:`knotgraph_sim.cli.guarded`)."""
    code = cli.guarded(PROG, command)
    if code:
        raise typer.Exit(code)


def _main_options(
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
            "--verbose", "-v", count=True, help="Log more: -v progress, -vv debugging records."
        ),
    ] = 0,
    quiet: Annotated[
        bool, typer.Option("--quiet", "-q", help="Log errors only; no progress bar.")
    ] = False,
) -> None:
    """The simulator's command line: benchmarks, their reports, a recorded episode.

    Every error is one line on stderr: status 1 for the input or the run, 2 for a usage
    error, 3 for a bug.
    """
    del version
    configure_logging(PROG, verbose, quiet)


def _bench_command(
    trials: Annotated[
        int,
        typer.Option(parser=_checked(positive_int), metavar="N", help="Trials per row."),
    ] = 12,
    tiers: Annotated[
        list[str] | None,
        typer.Option(
            "--tiers",
            metavar="T,T,...",
            help="The tiers to run, separated by commas (--tiers 1,2,3, the default); "
            "may be repeated (--tiers 1 --tiers 3).",
        ),
    ] = None,
    planner: Annotated[
        str,
        typer.Option(parser=_checked(_planner), metavar="iron-man|hulk|both", help="The planners."),
    ] = "both",
    output: Annotated[str, typer.Option(help="The output folder (resumed into).")] = (
        "bench-output"
    ),
    no_progress: Annotated[bool, typer.Option("--no-progress", help="No progress bar.")] = False,
    workers: Annotated[int, _executor_option("--workers")] = _default("--workers"),
    executor: Annotated[str, _executor_option("--executor")] = _default("--executor"),
    address: Annotated[str | None, _executor_option("--address")] = None,
    retries: Annotated[int, _executor_option("--retries")] = _default("--retries"),
    task_timeout: Annotated[float | None, _executor_option("--task-timeout")] = None,
    budget: Annotated[
        int | None,
        typer.Option(
            parser=_checked(positive_int),
            metavar="N",
            help="Planner moves per episode (default: the tier's).",
        ),
    ] = None,
    first_seed: Annotated[
        int,
        typer.Option(
            parser=_checked(non_negative_int),
            metavar="S",
            help="Row r's trial k runs seed S + k + 1000 r (default 0, the Table I seeds).",
        ),
    ] = 0,
) -> None:
    """Success rates and action counts per tier and colours (bench.json, .md, .png)."""
    chosen = _tiers(tiers)
    how = {"executor": executor, "workers": workers, "address": address, "retries": retries}
    _guard(
        lambda: cli.bench_command(
            trials=trials,
            tiers=chosen,
            planner=planner,
            output=output,
            progress=not (no_progress or VERBOSITY["quiet"]),
            budget=budget,
            executor={**how, "task_timeout": task_timeout},
            first_seed=first_seed,
        )
    )


def _report_command(
    output: Annotated[
        str, typer.Argument(help="A bench output folder (its episodes.jsonl is read).")
    ],
) -> None:
    """bench.json / .md / .png from a bench output's episodes.jsonl."""
    _guard(lambda: cli.report_command(output))


def _demo_command(
    output: Annotated[str, typer.Option(help="Folder for the GIF and strip.")] = ("demo-output"),
    knot: Annotated[str | None, typer.Option(help="A catalogue knot.")] = None,
) -> None:
    """One recorded episode (GIF + PNG strip)."""
    _guard(lambda: cli.demo_command(output, knot))


def build_app() -> typer.Typer:
    """The typer application with every command."""
    app = typer.Typer(
        name=PROG,
        help="The simulator's command line: benchmarks, their reports, a recorded episode.",
        no_args_is_help=False,  # no command is a one-line usage error, as every other one
        add_completion=False,
        pretty_exceptions_enable=False,
    )

    app.callback()(_main_options)
    app.command("bench")(_bench_command)
    app.command("report")(_report_command)
    app.command("demo")(_demo_command)
    return app


def run(args: list[str]) -> int:
    """Run ``knotgraph-sim`` on `args`; every error is one line on stderr. Return the status."""
    command = typer.main.get_command(build_app())
    with logging_restored():
        return run_command(command, args, PROG)
