"""The Ray executor against the local pool on the same benchmark, side by side in one run.

Runs ``knotgraph-sim bench`` (through :func:`knotgraph_sim.cli.bench`) three times on the same
episodes, each into a fresh folder:

1. the local process pool with 2 processes;
2. a local Ray instance with 2 CPUs (``ray.init(num_cpus=2)``, started outside the timing);
3. a simulated two-node cluster: ``ray start --head --num-cpus=1`` plus a second
   ``ray start --address=... --num-cpus=1``, joined with ``--address`` (optional: ``--no-cluster``).

The local pool runs again at the end; the baseline is the mean of its two runs. It prints
wall times, the Ray/local ratio and the per-task overhead
((ray wall - local wall) * workers / episodes), and checks that every run's episodes equal the
local pool's (timing fields aside). Usage::

    python benchmarks/bench_ray.py [--trials 6] [--budget 1] [--tiers 1]

``--trials T`` gives 2 planners x 2 colour rows x T episodes per tier (T=6, one tier: 24).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
import uuid
from pathlib import Path
from typing import Any

from knotgraph_sim import cli

TIMING = {"wall_time", "cpu_time", "timings"}


def _strip(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _strip(v) for k, v in value.items() if k not in TIMING}
    if isinstance(value, list):
        return [_strip(v) for v in value]
    return value


def _episodes(folder: Path) -> list[Any]:
    return [_strip(e) for e in json.loads((folder / "bench.json").read_text())["episodes"]]


def _run(folder: Path, settings: dict[str, Any], **how: Any) -> float:
    start = time.perf_counter()
    cli.bench(output=str(folder), progress=False, **settings, **how)
    return time.perf_counter() - start


def _stop_marked(token: str) -> None:
    """SIGTERM, then SIGKILL, the processes whose environment carries `token` (ours only)."""
    mark = f"KNOTGRAPH_BENCH_RAY={token}".encode()

    def marked() -> list[int]:
        pids = []
        for name in os.listdir("/proc"):
            if name.isdigit() and int(name) != os.getpid():
                try:
                    if mark in Path(f"/proc/{name}/environ").read_bytes():
                        pids.append(int(name))
                except OSError:
                    continue
        return pids

    for sig in (signal.SIGTERM, signal.SIGKILL):
        for pid in marked():
            with contextlib.suppress(OSError):
                os.kill(pid, sig)
        time.sleep(3)


def main() -> None:
    """Run the comparison and print a markdown table."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--trials", type=int, default=6)
    parser.add_argument("--budget", type=int, default=1)
    parser.add_argument("--tiers", type=int, nargs="+", default=[1])
    parser.add_argument("--no-cluster", action="store_true")
    args = parser.parse_args()
    import ray

    settings: dict[str, Any] = {
        "trials": args.trials,
        "tiers": tuple(args.tiers),
        "planners": ("iron-man", "hulk"),
        "budget": args.budget,
        "workers": 2,
    }
    n = len(cli._jobs(args.trials, tuple(args.tiers), ("iron-man", "hulk")))
    work = Path(tempfile.mkdtemp(prefix="bench-ray-"))
    print(f"{n} episodes (tiers {args.tiers}, budget {args.budget}); load {os.getloadavg()}")
    walls: dict[str, float] = {}
    walls["local pool, 2 processes"] = _run(work / "local", settings)
    ray.init(address="local", num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        walls["ray, local instance, 2 CPUs"] = _run(work / "ray", settings, executor="ray")
    finally:
        ray.shutdown()
    same = {"ray, local instance, 2 CPUs": _episodes(work / "ray") == _episodes(work / "local")}
    if not args.no_cluster:
        ray_cli = str(Path(sys.executable).with_name("ray"))
        with socket.socket() as sock:  # a free port for the head node
            sock.bind(("127.0.0.1", 0))
            port = str(sock.getsockname()[1])
        token = uuid.uuid4().hex  # marks this cluster's processes, to stop only them
        env = {**os.environ, "RAY_DISABLE_USAGE_STATS": "1", "KNOTGRAPH_BENCH_RAY": token}
        subprocess.run(
            [ray_cli, "start", "--head", f"--port={port}", "--num-cpus=1",
             "--include-dashboard=false", "--disable-usage-stats"],
            check=True, env=env, capture_output=True,
        )  # fmt: skip
        try:
            subprocess.run(
                [ray_cli, "start", f"--address=127.0.0.1:{port}", "--num-cpus=1",
                 "--disable-usage-stats"],
                check=True, env=env, capture_output=True,
            )  # fmt: skip
            name = "ray, two nodes x 1 CPU (ray start)"
            walls[name] = _run(
                work / "cluster", settings, executor="ray", address=f"127.0.0.1:{port}"
            )
            same[name] = _episodes(work / "cluster") == _episodes(work / "local")
        finally:
            _stop_marked(token)
            current = Path(tempfile.gettempdir()) / "ray" / "ray_current_cluster"
            if current.exists() and current.read_text().strip().endswith(f":{port}"):
                current.unlink()  # our head node's address, which `ray stop` would remove
    # The local pool again, last: the machine's load drifts, so the baseline brackets the rest.
    walls["local pool, 2 processes (again, last)"] = _run(work / "local-again", settings)
    same["local pool, 2 processes (again, last)"] = _episodes(work / "local-again") == _episodes(
        work / "local"
    )
    base = (walls["local pool, 2 processes"] + walls["local pool, 2 processes (again, last)"]) / 2
    print(f"baseline: the mean of the two local-pool runs, {base:.1f} s")
    print("| executor | wall s | ratio to local | per-task overhead s | episodes equal local |")
    print("|---|---:|---:|---:|---|")
    for name, wall in walls.items():
        overhead = (wall - base) * 2 / n
        equal = "-" if name not in same else ("yes" if same[name] else "**no**")
        print(f"| {name} | {wall:.1f} | {wall / base:.2f} | {overhead:+.2f} | {equal} |")
    print(f"load after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
