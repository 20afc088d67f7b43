"""``knotgraph-sim``: the simulator's command line (``bench``, ``report``, ``demo``).

The typer application is :mod:`knotgraph_sim._cli_app`; this module holds the commands' work.
``bench --tiers`` takes tiers separated by commas (``--tiers 1,2,3``, the default) and may be
repeated (``--tiers 1 --tiers 3``); ``--tiers 1 2`` is a usage error (see :func:`parse_tiers`).

``knotgraph-sim bench`` runs N trials per (tier, colour setting, planner) row with ground-truth
perception and writes ``bench.json``, ``bench.md`` (a table in the paper's layout) and
``bench.png`` (success rates with Wilson 95% intervals); every finished episode is also appended
to ``episodes.jsonl`` at once, and ``knotgraph-sim report DIR`` rebuilds the outputs from it (for
a run cut short; a last line cut short mid-write is reported on stderr and left out). Running
``bench`` again into the same folder resumes: the episodes already in ``episodes.jsonl`` are
kept and only the missing ones run (a cut-short last line is dropped from the file and its
episode runs again); records there that this run does not ask for stay in the file but not in
its table. Every error is one line on stderr with a non-zero exit status (2 for a usage error,
also for no command at all).

``--executor ray`` runs each episode as a Ray task (``--address`` joins an existing cluster;
without it a local Ray instance is started); the local process pool is the default. Both
executors retry an episode whose worker dies, that raises or that overruns ``--task-timeout``
up to ``--retries`` times, then record it as failed (failure mode ``task-failed``, the reason in
its ``note``); such records are not finished episodes, so a resumed run tries them again.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import sys
from collections import Counter
from collections.abc import Callable
from functools import partial
from typing import Any, NoReturn

from knotgraph import plan_next_move, plan_next_move_hulk
from knotgraph.cli import logging_restored, not_a_regular_file
from knotgraph.exceptions import InvalidActionError, KnotGraphError, ResultsFileError
from knotgraph_sim._episode import budget_for
from knotgraph_sim._executors import TaskFailure, executor_from_options
from knotgraph_sim._referee import FailureMode

__all__ = [
    "add_common_arguments",
    "bench",
    "bench_command",
    "demo_command",
    "guarded",
    "main",
    "parse_tiers",
    "read_episodes",
    "report_command",
    "run_guarded",
    "summarise",
    "wilson_interval",
    "write_outputs",
]

PLANNERS = {"iron-man": plan_next_move, "hulk": plan_next_move_hulk}
COLOURS = ("red-white", "white-white")
#: Seed offset between colour rows (row r, trial k runs seed k + r * SEED_STRIDE).
SEED_STRIDE = 1000
#: The fields that name an episode of a benchmark (a job): resuming skips jobs already there.
JOB_KEYS = ("knot", "seed", "colour_setting", "planner_name", "tier")
#: The failure mode of an episode whose task failed on every attempt (not a finished episode).
TASK_FAILED = "task-failed"
#: The fields every record of ``episodes.jsonl`` needs (the table is built from them).
RECORD_KEYS = (
    *JOB_KEYS,
    "success",
    "failure_mode",
    "disentangling_actions",
    "recovery_actions",
    "total_actions",
    "wall_time",
)


def wilson_interval(successes: int, trials: int, z: float = 1.96) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion (95% by default).

    Examples
    --------
    >>> lo, hi = wilson_interval(12, 12)
    >>> round(lo, 3), hi
    (0.757, 1.0)
    """
    if trials == 0:
        return (0.0, 1.0)
    phat = successes / trials
    denom = 1 + z * z / trials
    centre = (phat + z * z / (2 * trials)) / denom
    half = z * math.sqrt(phat * (1 - phat) / trials + z * z / (4 * trials * trials)) / denom
    return (max(0.0, centre - half), min(1.0, centre + half))


def _tier_knots(tier: int) -> list[str]:
    try:
        from knotgraph import catalog  # type: ignore[attr-defined,unused-ignore]
    except ImportError:
        return ["twist2"] if tier == 1 else []
    return [k for k in catalog.list_knots() if catalog.get(k).tier == tier]


def _trial(job: tuple[str, int, str, str, int], budget: int | None = None) -> dict[str, Any]:
    from knotgraph_sim._episode import run_episode

    knot, seed, colours, planner, tier = job
    try:
        result = run_episode(
            knot, seed=seed, colours=colours, planner=PLANNERS[planner], budget=budget
        )
        out = result.to_dict()
        # Keep a compact per-action trace: kind, wall time and where it went.
        out["actions"] = [
            {
                k: a[k]
                for k in (
                    "kind",
                    "wall_time",
                    "cpu_time",
                    "physics_steps",
                    "timings",
                    "crossings_before",
                )
                if k in a
            }
            for a in out.get("actions", [])
        ]
    except Exception as err:  # a crash is a failed trial, reported, not a dead benchmark
        out = {
            "knot": knot,
            "seed": seed,
            "success": False,
            "failure_mode": str(FailureMode.ERROR),
            "note": repr(err)[:300],
            "disentangling_actions": 0,
            "recovery_actions": 0,
            "total_actions": 0,
            "wall_time": 0.0,
        }
    out.update({"tier": tier, "colour_setting": colours, "planner_name": planner})
    if budget is not None:
        out["budget"] = budget
    return out


def _failed_record(
    job: tuple[str, int, str, str, int], failure: TaskFailure, budget: int | None
) -> dict[str, Any]:
    """The record of an episode whose task failed on every attempt."""
    return {
        **_job_record(job, budget),
        "success": False,
        "failure_mode": TASK_FAILED,
        "note": failure.reason,
        "attempts": list(failure.reasons),
        "disentangling_actions": 0,
        "recovery_actions": 0,
        "total_actions": 0,
        "wall_time": 0.0,
    }


def _median(values: list[int]) -> float | None:
    return float(statistics.median(values)) if values else None


def _median_float(values: list[float]) -> float | None:
    return round(float(statistics.median(values)), 2) if values else None


def _jobs(
    trials: int, tiers: tuple[int, ...], planners: tuple[str, ...], first_seed: int = 0
) -> list[tuple[str, int, str, str, int]]:
    """The benchmark's episodes: (knot, seed, colours, planner, tier), in run order.

    Row r's trial k runs seed ``first_seed + k + r * SEED_STRIDE``.
    """
    jobs: list[tuple[str, int, str, str, int]] = []
    for planner in planners:
        for tier in tiers:
            knots = _tier_knots(tier)
            for row, colours in enumerate(COLOURS):
                for k in range(trials if knots else 0):
                    # Each colour row gets its own seeds: ground-truth perception ignores
                    # colour, so shared seeds would replay the same episodes.
                    seed = first_seed + k + SEED_STRIDE * row
                    jobs.append((knots[k % len(knots)], seed, colours, planner, tier))
    return jobs


def read_episodes(path: str) -> tuple[list[dict[str, Any]], tuple[int, int] | None]:
    """The episode records of an ``episodes.jsonl``, and where a cut-short last line starts.

    A last line without its newline that is not a whole JSON record is an episode still being
    written when the run stopped: it is not returned, and its (line number, byte offset) is.

    Parameters
    ----------
    path : str
        The file.

    Returns
    -------
    (list of dict, (int, int) or None)
        The records in file order; the cut-short line's 1-based number and byte offset.

    Raises
    ------
    knotgraph.exceptions.ResultsFileError
        A line (other than a cut-short last one) that is not JSON, not UTF-8, or not an episode
        record (a JSON object with every field of :data:`RECORD_KEYS`); or `path` is not a
        regular file (a FIFO, a device, a directory), refused before it is opened.
    OSError
        The file cannot be read.
    """
    problem = not_a_regular_file(path)  # before any open: a FIFO's would block
    if problem is not None:
        raise ResultsFileError(f"{path}: {problem}")
    with open(path, "rb") as fh:
        data = fh.read()
    records: list[dict[str, Any]] = []
    raw = data.split(b"\n")
    offset = 0
    for number, line in enumerate(raw, 1):
        start, offset = offset, offset + len(line) + 1
        if not line.strip():
            continue
        cut_short = number == len(raw)  # no newline after it
        try:
            record = json.loads(line.decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError) as err:
            if cut_short:
                return records, (number, start)
            raise ResultsFileError(
                f"{path}: line {number} is not a JSON record ({err})"[:400]
            ) from err
        missing = [k for k in RECORD_KEYS if k not in record] if isinstance(record, dict) else None
        if missing is None or missing:
            what = f"lacks {missing}" if missing else f"is a JSON {type(record).__name__}"
            raise ResultsFileError(f"{path}: line {number} is not an episode record (it {what})")
        records.append(record)
    return records, None


def _job_key(record: dict[str, Any]) -> tuple[Any, ...]:
    """What names an episode record: :data:`JOB_KEYS` and the budget it ran with (a record
    without one ran with its tier's, :func:`~knotgraph_sim.budget_for`)."""
    budget = record.get("budget")
    return (
        *(record[k] for k in JOB_KEYS),
        budget_for(record["tier"]) if budget is None else budget,
    )


def _latest(records: list[dict[str, Any]]) -> dict[tuple[Any, ...], dict[str, Any]]:
    """One record per job: its first finished episode, else its last ``task-failed`` record."""
    chosen: dict[tuple[Any, ...], dict[str, Any]] = {}
    for record in records:
        key = _job_key(record)
        if key not in chosen or chosen[key]["failure_mode"] == TASK_FAILED:
            chosen[key] = record
    return chosen


def _warn(message: str) -> None:
    print(f"knotgraph-sim: warning: {message}", file=sys.stderr)


def _resume(path: str) -> dict[tuple[Any, ...], dict[str, Any]]:
    """The finished episodes of a bench's ``episodes.jsonl`` (none when it does not exist), by
    key, ``task-failed`` ones left out; a cut-short last line is removed (and reported) and the
    file made to end with a newline."""
    finished: dict[tuple[Any, ...], dict[str, Any]] = {}
    if not os.path.exists(path):
        return finished
    records, cut = read_episodes(path)
    for key, record in _latest(records).items():
        if record["failure_mode"] != TASK_FAILED:
            finished[key] = record
    with open(path, "r+b") as fh:
        if cut is not None:
            _warn(f"{path} line {cut[0]} was cut short; removed, its episode runs again")
            fh.truncate(cut[1])
        fh.seek(0, os.SEEK_END)
        if fh.tell() > 0:
            fh.seek(-1, os.SEEK_END)
            if fh.read(1) != b"\n":
                fh.write(b"\n")
    return finished


def _check_bench(trials: int, workers: int, budget: int | None, first_seed: int) -> None:
    """:func:`bench`'s argument checks (:class:`InvalidActionError` naming the argument)."""
    if trials < 1 or workers < 1:
        raise InvalidActionError(
            f"bench: trials and workers must be at least 1, not {trials}, {workers}"
        )
    if budget is not None and budget < 1:
        raise InvalidActionError(f"bench: budget must be at least 1, not {budget}")
    if not 0 <= first_seed <= SEED_STRIDE - trials:
        raise InvalidActionError(
            f"bench: first_seed must lie in [0, {SEED_STRIDE - trials}] (the colour rows' seeds"
            f" are {SEED_STRIDE} apart), not {first_seed}"
        )


def bench(
    *,
    trials: int = 12,
    tiers: tuple[int, ...] = (1, 2, 3),
    planners: tuple[str, ...] = ("iron-man", "hulk"),
    workers: int = 1,
    output: str = "bench-output",
    progress: bool = True,
    executor: str = "local",
    address: str | None = None,
    retries: int = 2,
    task_timeout: float | None = None,
    budget: int | None = None,
    first_seed: int = 0,
) -> list[dict[str, Any]]:
    """Run the benchmark and write JSON, markdown and a plot into `output`; return the rows.

    Resumes into an existing `output`: episodes already in its ``episodes.jsonl`` (matched by
    :data:`JOB_KEYS` and the budget) are kept and not run again; a cut-short last line is
    reported on stderr, removed from the file and its episode run again, and so is an episode
    recorded as ``task-failed``. Raises :class:`~knotgraph.exceptions.ResultsFileError` (before
    running anything) when another line of the file is not an episode record.

    `executor` (``"local"`` or ``"ray"``), `address`, `retries` and `task_timeout` choose where
    the episodes run and how a failed one is retried (see
    :func:`knotgraph_sim._executors.make_executor`); every retry and every episode given up on
    is reported on stderr. `budget` caps each episode's planner moves (default: the tier's);
    it is part of the episode's record and of its key. `first_seed` shifts every row's seeds
    (row r's trial k runs seed ``first_seed + k + r * SEED_STRIDE``): the Table I seeds start
    at 0; a run on seeds no rule was developed on starts elsewhere (``benchmarks/SIM_RESULTS.md``
    says which).
    """
    _check_bench(trials, workers, budget, first_seed)
    runner = executor_from_options(
        executor, workers=workers, address=address, retries=retries, timeout=task_timeout
    )
    jobs = _jobs(trials, tiers, planners, first_seed)
    os.makedirs(output, exist_ok=True)
    path = os.path.join(output, "episodes.jsonl")
    finished = _resume(path)
    wanted = {_job_key(_job_record(job, budget)) for job in jobs}
    kept = sum(1 for key in finished if key in wanted)
    todo = [job for job in jobs if _job_key(_job_record(job, budget)) not in finished]
    if kept and progress:
        _warn(f"resuming into {output}: {kept} episodes kept, {len(todo)} to run")
    bar: Any = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(todo), desc="episodes")
    # Every finished episode is appended here at once, so a run cut short keeps what it did.
    partial_file = open(path, "a", encoding="utf-8")  # noqa: SIM115

    def done(res: dict[str, Any]) -> None:
        finished[_job_key(res)] = res
        partial_file.write(json.dumps(res) + "\n")
        partial_file.flush()
        if bar is not None:
            bar.update(1)

    fn: Any = _trial if budget is None else partial(_trial, budget=budget)
    lost = 0
    with partial_file:
        for job, res in runner.run(fn, todo):
            if isinstance(res, TaskFailure):
                lost += 1
                _warn(f"episode {job} failed: {res.reason}")
                res = _failed_record(job, res, budget)
            done(res)
    if bar is not None:
        bar.close()
    for job, reason in runner.retried:
        _warn(f"episode {job} was tried again after it {reason}")
    if lost:
        _warn(f"{lost} episodes failed on every attempt (failure mode {TASK_FAILED!r})")
    results = [finished[_job_key(_job_record(job, budget))] for job in jobs]
    return write_outputs(results, output, tiers=tiers, planners=planners)


def _job_record(job: tuple[str, int, str, str, int], budget: int | None = None) -> dict[str, Any]:
    """The :data:`JOB_KEYS` fields (and the budget, if any) of the record that `job` writes."""
    knot, seed, colours, planner, tier = job
    record: dict[str, Any] = {
        "knot": knot,
        "seed": seed,
        "colour_setting": colours,
        "planner_name": planner,
        "tier": tier,
    }
    if budget is not None:
        record["budget"] = budget
    return record


def summarise(
    results: list[dict[str, Any]], tiers: tuple[int, ...], planners: tuple[str, ...]
) -> list[dict[str, Any]]:
    """The table's rows (one per planner, tier and colour setting) from episode results."""
    rows: list[dict[str, Any]] = []
    for planner in planners:
        for tier in tiers:
            for colours in COLOURS:
                group = [
                    r
                    for r in results
                    if r["planner_name"] == planner
                    and r["tier"] == tier
                    and r["colour_setting"] == colours
                ]
                if not group:
                    continue
                wins = [r for r in group if r["success"]]
                lo, hi = wilson_interval(len(wins), len(group))
                rows.append(
                    {
                        "planner": planner,
                        "tier": tier,
                        "colours": colours,
                        "trials": len(group),
                        "successes": len(wins),
                        "success_rate": len(wins) / len(group),
                        "wilson_95": [lo, hi],
                        "median_disentangling": _median([r["disentangling_actions"] for r in wins]),
                        "median_recovery": _median([r["recovery_actions"] for r in wins]),
                        "median_total": _median([r["total_actions"] for r in wins]),
                        "failure_modes": dict(
                            Counter(r["failure_mode"] for r in group if not r["success"])
                        ),
                        **_physics_columns(group),
                        "median_wall_s": _median([int(r["wall_time"]) for r in group]),
                        "median_wall_per_action_s": _median_float(
                            [
                                r["wall_time"] / r["total_actions"]
                                for r in group
                                if r["total_actions"]
                            ]
                        ),
                    }
                )
    return rows


def _physics_columns(group: list[dict[str, Any]]) -> dict[str, Any]:
    """The topology referee's columns of a row: pass-through events (summed), the smallest
    clearance (diameters) and the largest stretch (length over rest length) over its episodes;
    ``None`` where no episode recorded them (records written before the referee)."""
    clearances = [r["min_clearance"] for r in group if r.get("min_clearance") is not None]
    stretches = [v for r in group for v in (r.get("max_stretch") or {}).values()]
    counted = [r["pass_throughs"] for r in group if r.get("pass_throughs") is not None]
    return {
        "pass_throughs": sum(counted) if counted else None,
        "min_clearance": round(min(clearances), 3) if clearances else None,
        "max_stretch": round(max(stretches), 3) if stretches else None,
    }


def write_outputs(
    results: list[dict[str, Any]],
    output: str,
    *,
    tiers: tuple[int, ...] = (1, 2, 3),
    planners: tuple[str, ...] = ("iron-man", "hulk"),
) -> list[dict[str, Any]]:
    """Write ``bench.json``, ``bench.md`` and ``bench.png`` for `results` into `output`.

    Also serves a run cut short: ``knotgraph-sim report DIR`` reads ``DIR/episodes.jsonl``.
    """
    rows = summarise(results, tiers, planners)
    os.makedirs(output, exist_ok=True)
    with open(os.path.join(output, "bench.json"), "w", encoding="utf-8") as fh:
        json.dump({"rows": rows, "episodes": results}, fh, indent=1)
    lines = [
        "| planner | tier | colours | success | Wilson 95% | disentangling | recovery | total "
        "| s/action | failure modes | pass-throughs | min clearance | max stretch |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lo, hi = r["wilson_95"]
        modes = ", ".join(f"{k}: {v}" for k, v in sorted(r["failure_modes"].items())) or "-"
        lines.append(
            f"| {r['planner']} | {r['tier']} | {r['colours']} | {r['successes']}/{r['trials']} "
            f"| {lo:.2f}-{hi:.2f} | {r['median_disentangling']} | {r['median_recovery']} "
            f"| {r['median_total']} | {r['median_wall_per_action_s']} | {modes} "
            f"| {_cell(r['pass_throughs'])} | {_cell(r['min_clearance'])} "
            f"| {_cell(r['max_stretch'])} |"
        )
    with open(os.path.join(output, "bench.md"), "w", encoding="utf-8") as fh:
        fh.write("\n".join(lines) + "\n")
    _plot(rows, os.path.join(output, "bench.png"))
    return rows


def _cell(value: object) -> str:
    """A table cell: ``-`` for a value no episode recorded."""
    return "-" if value is None else str(value)


def _plot(rows: list[dict[str, Any]], path: str) -> None:
    if not rows:
        return
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(max(4, len(rows) * 0.9), 3.2))
    labels = [f"{r['planner']}\nT{r['tier']} {r['colours']}" for r in rows]
    rates = [r["success_rate"] for r in rows]
    err = [
        [r["success_rate"] - r["wilson_95"][0] for r in rows],
        [r["wilson_95"][1] - r["success_rate"] for r in rows],
    ]
    ax.bar(range(len(rows)), rates, yerr=err, capsize=3, color="#4c72b0")
    ax.set_xticks(range(len(rows)), labels, fontsize=6)
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("success (Wilson 95%)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line on stderr (exit status 2).

    For ``python -m knotgraph_sim.learned``, which is built with argparse.
    """

    def error(self, message: str) -> NoReturn:
        """Print ``PROG: error: MESSAGE`` on one line and exit with status 2."""
        self.exit(2, f"{self.prog}: error: {' '.join(message.split())}\n")


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``knotgraph-sim`` console script (a typer application).

    Every error is one line on stderr, with the exit statuses of ``knotgraph``: 2 for a usage
    error (``knotgraph-sim: usage error: ...``: an unknown command or option, a bad option value,
    no command at all), 1 for an error in the input or the run (an unreadable or malformed
    results file, an unknown knot, a missing optional package, a failed simulation), 3 for an
    internal error (a bug; the line names the exception). ``-v`` / ``-vv`` log progress /
    debugging records on stderr, ``-q`` only errors (and no progress bar); ``--version`` prints
    the version.

    Parameters
    ----------
    argv : list of str, optional
        The arguments, without the program name (``sys.argv[1:]`` by default).

    Returns
    -------
    int
        The exit status.
    """
    try:
        from knotgraph_sim._cli_app import run
    except ImportError as err:
        if err.name != "typer":
            raise
        print(
            "knotgraph-sim: error: the command line needs the optional package 'typer'; "
            "install it with: pip install 'knotgraph[sim]'",
            file=sys.stderr,
        )
        return 2
    return run(list(sys.argv[1:] if argv is None else argv))


def run_guarded(prog: str, command: Callable[[], int]) -> int:
    """Run `command`, turning every error into one line on stderr and an exit status.

    Shared by ``knotgraph-sim`` and ``python -m knotgraph_sim.learned``; the loggers are put
    back as they were afterwards.

    Parameters
    ----------
    prog : str
        The program's name, at the start of the line.
    command : callable
        Runs the command line and returns its status.

    Returns
    -------
    int
        The command's status; 1 for an error in the input or the run, 3 for an internal error,
        130 when interrupted.
    """
    with logging_restored():
        return guarded(prog, command)


def guarded(prog: str, command: Callable[[], int]) -> int:
    """Run `command` as :func:`run_guarded` does, leaving the loggers as they are.

    Parameters
    ----------
    prog : str
        The program's name, at the start of the line.
    command : callable
        Runs (part of) the command line and returns its status.

    Returns
    -------
    int
        As :func:`run_guarded`.
    """
    try:
        return command()
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr)
        return 130
    except (KnotGraphError, OSError, ValueError) as err:  # one line, not a traceback
        text = " ".join(str(err).split()) or type(err).__name__
        if isinstance(err, OSError) and err.filename is not None and err.strerror:
            text = f"{err.filename}: {err.strerror}"
        print(f"{prog}: error: {text}"[:1000], file=sys.stderr)
        return 1
    except MemoryError:
        print(f"{prog}: error: out of memory", file=sys.stderr)
        return 1
    except Exception as err:  # a bug: still one line, and a status of its own
        text = " ".join(str(err).split())
        print(f"{prog}: internal error: {type(err).__name__}: {text}"[:1000], file=sys.stderr)
        return 3


def add_common_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--version``, ``-v/--verbose`` and ``-q/--quiet`` (as ``knotgraph`` has them).

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The top-level parser.
    """
    from knotgraph import __version__

    parser.add_argument(
        "--version", action="version", version=f"knotgraph {__version__}", help="print the version"
    )
    parser.add_argument(
        "-v",
        "--verbose",
        action="count",
        default=0,
        help="log more: -v progress, -vv debugging records",
    )
    parser.add_argument(
        "-q", "--quiet", action="store_true", help="log errors only; no progress bar"
    )


def parse_tiers(values: list[str] | tuple[str, ...] | None) -> tuple[int, ...]:
    """The tiers of ``--tiers 1,2,3`` (repeatable: ``--tiers 1 --tiers 2``); default 1, 2, 3.

    Parameters
    ----------
    values : list of str, optional
        Each ``--tiers`` value: whole numbers separated by commas.

    Returns
    -------
    tuple of int
        The tiers in the order given, each once.

    Raises
    ------
    ValueError
        A value that is not whole numbers separated by commas.

    Examples
    --------
    >>> parse_tiers(["1,3", "2", "3"])
    (1, 3, 2)
    """
    if not values:
        return (1, 2, 3)
    tiers: list[int] = []
    for value in values:
        parts = [p.strip() for p in value.split(",")]
        try:
            numbers = [int(p) for p in parts]
        except ValueError:
            raise InvalidActionError(
                f"must be whole numbers separated by commas (--tiers 1,2,3), not {value!r}"
            ) from None
        tiers.extend(numbers)
    return tuple(dict.fromkeys(tiers))


def bench_command(
    *,
    trials: int,
    tiers: tuple[int, ...],
    planner: str,
    output: str,
    progress: bool,
    budget: int | None,
    executor: dict[str, Any],
    first_seed: int = 0,
) -> int:
    """``knotgraph-sim bench``: run :func:`bench` and print its ``bench.md``.

    Parameters
    ----------
    trials, tiers, output, progress, budget, first_seed
        As :func:`bench`.
    planner : {"iron-man", "hulk", "both"}
        The planners to run.
    executor : dict
        :func:`bench`'s ``executor``, ``workers``, ``address``, ``retries`` and
        ``task_timeout``.

    Returns
    -------
    int
        The exit status: 0, or 1 when the table has no row (no knot in the tiers).
    """
    planners = ("iron-man", "hulk") if planner == "both" else (planner,)
    rows = bench(
        trials=trials,
        tiers=tiers,
        planners=planners,
        output=output,
        progress=progress,
        budget=budget,
        first_seed=first_seed,
        **executor,
    )
    with open(os.path.join(output, "bench.md"), encoding="utf-8") as fh:
        print(fh.read())
    return 0 if rows else 1


def report_command(output: str) -> int:
    """``knotgraph-sim report DIR``: the outputs rebuilt from ``DIR/episodes.jsonl``.

    Parameters
    ----------
    output : str
        The bench output folder.

    Returns
    -------
    int
        The exit status: 0, or 1 when the file holds no finished episode.
    """
    path = os.path.join(output, "episodes.jsonl")
    records, cut = read_episodes(path)
    if cut is not None:
        _warn(f"{path} line {cut[0]} is cut short (an episode still being written); left out")
    results = list(_latest(records).values())
    if not results:
        print(f"knotgraph-sim: error: {path} holds no finished episode", file=sys.stderr)
        return 1
    found = {(r["planner_name"], r["tier"]) for r in results}
    rows = write_outputs(
        results,
        output,
        tiers=tuple(sorted({t for _, t in found})),
        planners=tuple(p for p in PLANNERS if any(p == q for q, _ in found)),
    )
    with open(os.path.join(output, "bench.md"), encoding="utf-8") as fh:
        print(fh.read())
    return 0 if rows else 1


def demo_command(output: str, knot: str | None) -> int:
    """``knotgraph-sim demo``: one recorded episode; print its outcome and the GIF's path.

    Parameters
    ----------
    output : str
        The folder for the GIF and the strip.
    knot : str, optional
        A catalogue knot (the demo's default without one).

    Returns
    -------
    int
        The exit status, 0 (a failed episode is reported, not an error).
    """
    from knotgraph_sim._episode import run_demo_episode

    result = run_demo_episode(output, knot=knot)
    outcome = "succeeded" if result.success else f"failed (failure mode {result.failure_mode})"
    print(f"episode of {result.knot!r} {outcome} after {result.total_actions} actions")
    print(result.gif)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
