"""Tasks that go wrong on purpose, for the executor tests (state across processes: marker files).

Each task is ``(marker_dir, n)``; the functions are module level so both executors can ship them.
"""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path


def _first_time(marker_dir: str, name: str) -> bool:
    """``True`` the first time it is called for `name` (in any process), ``False`` after."""
    try:
        fd = os.open(Path(marker_dir) / name, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
    except FileExistsError:
        return False
    os.close(fd)
    return True


def square(task: tuple[str, int]) -> int:
    """``n * n``."""
    return task[1] * task[1]


def raises_once(task: tuple[str, int]) -> int:
    """Raise for n == 1 on its first attempt, else ``n * n``."""
    if task[1] == 1 and _first_time(task[0], "raised"):
        raise ValueError("flaky")
    return square(task)


def always_raises(task: tuple[str, int]) -> int:
    """Raise for n == 1 on every attempt, else ``n * n``."""
    if task[1] == 1:
        raise ValueError(f"broken task {task[1]}")
    return square(task)


def dies_once(task: tuple[str, int]) -> int:
    """Kill its own worker process (SIGKILL) for n == 1 on its first attempt, else ``n * n``."""
    if task[1] == 1 and _first_time(task[0], "died"):
        os.kill(os.getpid(), signal.SIGKILL)
    return square(task)


def hangs(task: tuple[str, int]) -> int:
    """Sleep a minute for n == 1 (every attempt), else ``n * n``."""
    if task[1] == 1:
        time.sleep(60)
    return square(task)
