"""Where the tasks of a run execute: a local process pool (the default) or a Ray cluster.

Both executors take a module-level function and a list of tasks and yield every task's outcome
as it finishes (in completion order): either the function's value or a :class:`TaskFailure`.
Both give a task the same treatment when it goes wrong: a task that raises, whose worker process
dies under it, or that runs past `timeout` seconds is tried again, up to `retries` more times,
and then yielded as a :class:`TaskFailure` with every attempt's reason; the run goes on. A task
that is tried again is named in :attr:`Executor.retried` with the reason.

Nothing else in knotgraph imports ray: :class:`RayExecutor` imports it when it starts, and
raises :class:`~knotgraph.exceptions.MissingDependencyError` (with the install hint) when it is
not installed.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import multiprocessing
import time
from collections import deque
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from multiprocessing.connection import Connection, wait
from typing import Any, Generic, TypeVar

from knotgraph.exceptions import InvalidActionError, MissingDependencyError

__all__ = [
    "EXECUTOR_OPTIONS",
    "Executor",
    "ExecutorOption",
    "LocalExecutor",
    "RayExecutor",
    "TaskFailure",
    "add_executor_arguments",
    "argparse_type",
    "executor_from_arguments",
    "executor_from_options",
    "make_executor",
    "non_negative_int",
    "positive_int",
    "positive_seconds",
]

T = TypeVar("T")
R = TypeVar("R")


@dataclass(frozen=True)
class TaskFailure:
    """A task given up on after its last attempt.

    Attributes
    ----------
    reasons : tuple of str
        Why each attempt failed, in order (``"raised ValueError: ..."``, ``"worker process
        died ..."``, ``"exceeded its time limit of 5 s"``).
    """

    reasons: tuple[str, ...]

    @property
    def reason(self) -> str:
        """The last attempt's reason, with the number of attempts."""
        return f"{self.reasons[-1]} (after {len(self.reasons)} attempts)"


@dataclass
class Executor(Generic[T]):
    """What both executors share: the retry and time-limit policy, and the log of retries.

    Parameters
    ----------
    retries : int
        How many more times a failed task is tried (0: once only).
    timeout : float, optional
        Seconds one attempt may run; ``None``: no limit.
    """

    retries: int = 2
    timeout: float | None = None
    retried: list[tuple[T, str]] = field(default_factory=list, init=False)

    def __post_init__(self) -> None:
        """Check the policy."""
        if isinstance(self.retries, bool) or not isinstance(self.retries, int) or self.retries < 0:
            raise InvalidActionError(f"retries must be a whole number >= 0, not {self.retries!r}")
        if self.timeout is not None and not self.timeout > 0:
            raise InvalidActionError(
                f"timeout must be a positive number of seconds, not {self.timeout!r}"
            )

    def run(self, fn: Callable[[T], R], tasks: Sequence[T]) -> Iterator[tuple[T, R | TaskFailure]]:
        """Run ``fn(task)`` for every task; yield ``(task, value or TaskFailure)`` as each ends.

        Parameters
        ----------
        fn : callable
            A module-level (importable, picklable) function of one task.
        tasks : sequence
            Picklable tasks.

        Yields
        ------
        (task, value or TaskFailure)
            In completion order.
        """
        raise NotImplementedError

    def _failed(self, task: T, reasons: list[str], reason: str) -> bool:
        """Note a failed attempt; ``True`` if the task is to be tried again."""
        reasons.append(reason)
        if len(reasons) <= self.retries:
            self.retried.append((task, reason))
            return True
        return False


def _raised(err: BaseException) -> str:
    return f"raised {type(err).__name__}: {err}"[:300]


def _serve(conn: Connection, fn: Callable[[Any], Any]) -> None:  # pragma: no cover - a child
    """A local worker: say it is ready, then run ``fn`` on each ``(index, task)`` until ``None``."""
    conn.send("ready")  # started and `fn` unpickled: time limits count from here
    while True:
        message = conn.recv()
        if message is None:
            return
        index, task = message
        try:
            reply: tuple[int, bool, Any] = (index, True, fn(task))
        except Exception as err:
            reply = (index, False, _raised(err))
        try:
            conn.send(reply)
        except Exception as err:  # an unpicklable value
            conn.send((index, False, _raised(err)))


@dataclass
class _Slot:
    process: Any
    conn: Connection
    index: int | None = None
    deadline: float = float("inf")


@dataclass
class LocalExecutor(Executor[T]):
    """Run tasks in `workers` local processes (in this process when one worker and no timeout).

    A worker that dies or overruns the time limit is killed and replaced, and its task tried
    again (see the module docs). In this process (``workers=1``, no timeout) a task that raises
    is retried the same way; a time limit needs a worker process, so with a timeout even one
    worker is a process.
    """

    workers: int = 1

    def __post_init__(self) -> None:
        """Check the policy and the number of workers."""
        super().__post_init__()
        if self.workers < 1:
            raise InvalidActionError(f"workers must be at least 1, not {self.workers}")

    def run(self, fn: Callable[[T], R], tasks: Sequence[T]) -> Iterator[tuple[T, R | TaskFailure]]:
        """Run ``fn`` over `tasks` (see :meth:`Executor.run`)."""
        if self.workers == 1 and self.timeout is None:
            yield from self._run_here(fn, tasks)
        else:
            yield from self._run_pool(fn, tasks)

    def _run_here(
        self, fn: Callable[[T], R], tasks: Sequence[T]
    ) -> Iterator[tuple[T, R | TaskFailure]]:
        for task in tasks:
            reasons: list[str] = []
            while True:
                try:
                    value = fn(task)
                except Exception as err:
                    if self._failed(task, reasons, _raised(err)):
                        continue
                    yield task, TaskFailure(tuple(reasons))
                else:
                    yield task, value
                break

    def _run_pool(
        self, fn: Callable[[T], R], tasks: Sequence[T]
    ) -> Iterator[tuple[T, R | TaskFailure]]:
        # Not fork: forking a process with threads (a Ray driver's, for one) can crash the child.
        methods = multiprocessing.get_all_start_methods()
        ctx: Any = multiprocessing.get_context("forkserver" if "forkserver" in methods else "spawn")
        queue = deque(range(len(tasks)))
        reasons: list[list[str]] = [[] for _ in tasks]

        def start() -> _Slot:
            parent, child = ctx.Pipe()
            process = ctx.Process(target=_serve, args=(child, fn), daemon=True)
            process.start()
            child.close()
            parent.recv()  # ready (an EOFError here is a worker that cannot start at all)
            return _Slot(process, parent)

        def retire(slot: _Slot) -> None:
            slot.conn.close()
            if slot.process.is_alive():
                slot.process.kill()
            slot.process.join()

        slots = [start() for _ in range(min(self.workers, len(tasks)))]
        try:
            while queue or any(s.index is not None for s in slots):
                for slot in slots:
                    if slot.index is None and queue:
                        slot.index = queue.popleft()
                        slot.deadline = (
                            time.monotonic() + self.timeout if self.timeout else float("inf")
                        )
                        slot.conn.send((slot.index, tasks[slot.index]))
                busy = [s for s in slots if s.index is not None]
                nearest = min(s.deadline for s in busy)
                wait_s = None if nearest == float("inf") else max(0.0, nearest - time.monotonic())
                wait([x for s in busy for x in (s.conn, s.process.sentinel)], wait_s)
                now = time.monotonic()
                for number, slot in enumerate(slots):
                    index = slot.index
                    if index is None:
                        continue
                    reason: str | None = None
                    if slot.conn.poll():
                        try:
                            _, ok, value = slot.conn.recv()
                        except (EOFError, OSError):
                            reason = self._died(slot)
                        else:
                            slot.index = None
                            if ok:
                                yield tasks[index], value
                                continue
                            reason = value
                    elif not slot.process.is_alive():
                        reason = self._died(slot)
                    elif now >= slot.deadline:
                        reason = f"exceeded its time limit of {self.timeout:g} s"
                    else:
                        continue
                    if slot.index is not None:  # the worker is gone or stuck: replace it
                        retire(slot)
                        slots[number] = start()
                    if self._failed(tasks[index], reasons[index], reason):
                        queue.appendleft(index)
                    else:
                        yield tasks[index], TaskFailure(tuple(reasons[index]))
        finally:
            for slot in slots:
                with contextlib.suppress(OSError):
                    slot.conn.send(None)
            for slot in slots:
                slot.process.join(timeout=5)
                retire(slot)

    @staticmethod
    def _died(slot: _Slot) -> str:
        slot.process.join(timeout=5)
        return f"worker process died (exit code {slot.process.exitcode})"


def _run_task(fn: Callable[[Any], Any], task: Any) -> Any:  # pragma: no cover - on a Ray worker
    """What a Ray worker runs: one task (the process title is ``ray::_run_task``)."""
    return fn(task)


def _import_ray() -> Any:
    try:
        import ray
    except ImportError as err:
        raise MissingDependencyError("the ray executor", "distributed", "ray") from err
    return ray


@dataclass
class RayExecutor(Executor[T]):
    """Run each task as a Ray task on a cluster.

    Joins the cluster at `address` (``"auto"``, ``"ray://host:10001"`` or ``"host:6379"``) or,
    without one, starts a local Ray instance with `num_cpus` (``ray.init(address="local")``, never
    a cluster that ``ray.init()`` would find on its own) and shuts it
    down at the end; when Ray is already initialised in this process, uses that and leaves
    it running.
    At most one task per CPU of the cluster is in flight, so a task's time limit counts from
    about when it starts. Ray's own retries are off: the executor retries (see the module docs),
    so a worker that dies, a task that raises and one that overruns (its worker is killed with
    ``ray.cancel(force=True)``) are treated as by :class:`LocalExecutor`.
    """

    address: str | None = None
    num_cpus: int | None = None

    def run(self, fn: Callable[[T], R], tasks: Sequence[T]) -> Iterator[tuple[T, R | TaskFailure]]:
        """Run ``fn`` over `tasks` on Ray (see :meth:`Executor.run`)."""
        ray = _import_ray()
        owned = not ray.is_initialized()
        if owned:
            kwargs: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False}
            if self.address is None:  # "local": never a cluster found through RAY_ADDRESS
                kwargs["num_cpus"] = self.num_cpus
            ray.init(address=self.address or "local", **kwargs)
        try:
            yield from self._run(ray, fn, tasks)
        finally:
            if owned:
                ray.shutdown()

    def _run(
        self, ray: Any, fn: Callable[[T], R], tasks: Sequence[T]
    ) -> Iterator[tuple[T, R | TaskFailure]]:
        remote = ray.remote(num_cpus=1, max_retries=0, retry_exceptions=False)(_run_task)
        fn_ref = ray.put(fn)
        width = max(1, int(ray.cluster_resources().get("CPU", 1)))
        queue = deque(range(len(tasks)))
        reasons: list[list[str]] = [[] for _ in tasks]
        pending: dict[Any, tuple[int, float]] = {}
        try:
            while queue or pending:
                while queue and len(pending) < width:
                    index = queue.popleft()
                    deadline = time.monotonic() + self.timeout if self.timeout else float("inf")
                    pending[remote.remote(fn_ref, tasks[index])] = (index, deadline)
                nearest = min(d for _, d in pending.values())
                wait_s = None if nearest == float("inf") else max(0.0, nearest - time.monotonic())
                ready, _ = ray.wait(list(pending), num_returns=1, timeout=wait_s)
                now = time.monotonic()
                done: list[tuple[Any, str | None]] = [(ref, None) for ref in ready]
                if not ready:
                    overdue = [ref for ref, (_, d) in pending.items() if now >= d]
                    limit = f"exceeded its time limit of {self.timeout:g} s"
                    for ref in overdue:
                        ray.cancel(ref, force=True)
                    done = [(ref, limit) for ref in overdue]
                for ref, reason in done:
                    index, _ = pending.pop(ref)
                    if reason is None:
                        try:
                            value = ray.get(ref)
                        except ray.exceptions.RayTaskError as err:
                            reason = _raised(err.cause if err.cause is not None else err)
                        except ray.exceptions.RayError as err:
                            reason = f"worker process died ({type(err).__name__})"
                        else:
                            yield tasks[index], value
                            continue
                    if self._failed(tasks[index], reasons[index], reason):
                        queue.appendleft(index)
                    else:
                        yield tasks[index], TaskFailure(tuple(reasons[index]))
        finally:
            for ref in pending:
                ray.cancel(ref, force=True)


def make_executor(
    name: str,
    *,
    workers: int = 1,
    address: str | None = None,
    retries: int = 2,
    timeout: float | None = None,
) -> Executor[Any]:
    """The executor called `name` (``"local"`` or ``"ray"``).

    Parameters
    ----------
    name : {"local", "ray"}
        Which executor.
    workers : int
        Local processes; for Ray without `address`, the CPUs of the local instance.
    address : str, optional
        A Ray cluster to join (``"ray"`` only).
    retries, timeout
        The retry and time-limit policy (see :class:`Executor`).

    Returns
    -------
    Executor

    Raises
    ------
    knotgraph.exceptions.InvalidActionError
        An unknown `name`, `address` with the local executor, or a bad policy.
    knotgraph.exceptions.MissingDependencyError
        ``"ray"`` without ray installed (the install hint is in the message).
    """
    if name == "local":
        if address is not None:
            raise InvalidActionError("an address needs the ray executor (--executor ray)")
        return LocalExecutor(retries=retries, timeout=timeout, workers=workers)
    if name == "ray":
        _import_ray()
        return RayExecutor(retries=retries, timeout=timeout, address=address, num_cpus=workers)
    raise InvalidActionError(f"unknown executor {name!r}: use 'local' or 'ray'")


def _parsed(
    text: object, convert: Callable[[Any], Any], ok: Callable[[Any], bool], what: str
) -> Any:
    """`text` converted, when that works and the value is `ok`; else InvalidActionError."""
    try:
        value = convert(text)
    except (TypeError, ValueError):
        value = None
    if value is None or not ok(value):
        raise InvalidActionError(f"must be {what}, not {text!r}")
    return value


def positive_int(text: str | int) -> int:
    """A whole number of at least 1, read from an option's `text`.

    Raises
    ------
    ValueError
        Anything else; the message says what was wanted (as the command line's usage error).
    """
    return int(_parsed(text, int, lambda v: v >= 1, "a whole number of at least 1"))


def non_negative_int(text: str | int) -> int:
    """A whole number of at least 0 (see :func:`positive_int`)."""
    return int(_parsed(text, int, lambda v: v >= 0, "a whole number of at least 0"))


def positive_seconds(text: str | float) -> float:
    """A finite number of seconds above 0 (see :func:`positive_int`)."""

    def ok(v: float) -> bool:
        return v > 0 and math.isfinite(v)

    return float(_parsed(text, float, ok, "a positive number of seconds"))


def executor_name(text: str) -> str:
    """``"local"`` or ``"ray"`` (see :func:`positive_int`)."""
    if text not in ("local", "ray"):
        raise InvalidActionError(f"must be 'local' or 'ray', not {text!r}")
    return text


@dataclass(frozen=True)
class ExecutorOption:
    """One of the options that choose the executor, for any command-line framework.

    Attributes
    ----------
    flag : str
        The option (``"--workers"``).
    dest : str
        The keyword of :func:`make_executor` it gives (``timeout`` for ``--task-timeout``).
    default : int, float, str or None
        Its value when not given.
    check : callable
        Turns the option's text into its value; raises :class:`ValueError` with the reason.
    help : str
        The help text; ``{task}`` stands for what one task is.
    metavar : str
        The value's name in the help.
    """

    flag: str
    dest: str
    default: int | float | str | None
    check: Callable[[Any], Any]
    help: str
    metavar: str


#: ``--workers``, ``--executor``, ``--address``, ``--retries`` and ``--task-timeout``: the options
#: every command that runs tasks through :func:`make_executor` shares (``knotgraph-sim bench``,
#: ``python -m knotgraph_sim.learned generate`` and ``episodes``). Both command-line frameworks
#: build their options from this table and their executor with :func:`executor_from_options`.
EXECUTOR_OPTIONS: tuple[ExecutorOption, ...] = (
    ExecutorOption("--workers", "workers", 1, positive_int, "parallel processes (default 1)", "N"),
    ExecutorOption(
        "--executor",
        "name",
        "local",
        executor_name,
        "where each {task} runs: 'local', a local process pool (default), or 'ray', a Ray task",
        "local|ray",
    ),
    ExecutorOption(
        "--address", "address", None, str, "a Ray cluster to join (--executor ray)", "ADDRESS"
    ),
    ExecutorOption(
        "--retries", "retries", 2, non_negative_int, "retries of a failed {task} (default 2)", "N"
    ),
    ExecutorOption(
        "--task-timeout", "timeout", None, positive_seconds, "seconds one {task} may run", "S"
    ),
)


def executor_from_options(
    name: str = "local",
    *,
    workers: int | str = 1,
    address: str | None = None,
    retries: int | str = 2,
    timeout: float | str | None = None,
) -> Executor[Any]:
    """The executor that the :data:`EXECUTOR_OPTIONS` values ask for, each checked by its option.

    Parameters
    ----------
    name, workers, address, retries, timeout
        The options' values (as text or already read): see :func:`make_executor`.

    Returns
    -------
    Executor

    Raises
    ------
    knotgraph.exceptions.InvalidActionError
        A value its option's check refuses (the message names the option), or as
        :func:`make_executor`.
    knotgraph.exceptions.MissingDependencyError
        As :func:`make_executor`.
    """
    given: dict[str, Any] = {"name": name, "workers": workers, "address": address}
    given.update(retries=retries, timeout=timeout)
    values: dict[str, Any] = {}
    for option in EXECUTOR_OPTIONS:
        value = given[option.dest]
        try:
            values[option.dest] = None if value is None else option.check(value)
        except ValueError as err:
            raise InvalidActionError(f"{option.flag}: {err}") from None
    return make_executor(values.pop("name"), **values)


def argparse_type(check: Callable[[str], Any]) -> Callable[[str], Any]:
    """An argparse ``type`` from an option's `check`: its :class:`ValueError` is the message.

    Parameters
    ----------
    check : callable
        Such as :func:`positive_int`.

    Returns
    -------
    callable
        `check`, raising :class:`argparse.ArgumentTypeError` instead.
    """

    def read(text: str) -> Any:
        try:
            return check(text)
        except ValueError as err:
            raise argparse.ArgumentTypeError(str(err)) from None

    read.__name__ = check.__name__
    return read


def add_executor_arguments(parser: argparse.ArgumentParser, task: str) -> None:
    """Add the :data:`EXECUTOR_OPTIONS` to an argparse `parser`.

    Read them back with :func:`executor_from_arguments`. (``knotgraph-sim``, a typer
    application, builds its options from the same table.)

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The (sub)command's parser.
    task : str
        What one task is, for the help texts (``"episode"``, ``"image"``).
    """
    for option in EXECUTOR_OPTIONS:
        parser.add_argument(
            option.flag,
            dest=_dest(option),
            type=argparse_type(option.check),
            default=option.default,
            metavar=option.metavar,
            help=option.help.format(task=task),
        )


def _dest(option: ExecutorOption) -> str:
    return option.flag.removeprefix("--").replace("-", "_")


def executor_from_arguments(args: argparse.Namespace) -> Executor[Any]:
    """The executor that the options of :func:`add_executor_arguments` ask for.

    Raises
    ------
    knotgraph.exceptions.InvalidActionError, knotgraph.exceptions.MissingDependencyError
        As :func:`make_executor`.
    """
    values = {option.dest: getattr(args, _dest(option)) for option in EXECUTOR_OPTIONS}
    return executor_from_options(values.pop("name"), **values)
