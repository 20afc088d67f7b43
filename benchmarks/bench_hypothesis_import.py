"""What installing knotgraph costs ``import hypothesis``: median of repeated fresh processes.

Three environments, each a fresh ``python -c "import hypothesis"``:

* ``no plugins``: ``HYPOTHESIS_NO_PLUGINS=1`` (hypothesis does not even look for entry points);
* ``without knotgraph's``: entry points looked up, knotgraph's absent (the baseline: what
  ``import hypothesis`` costs in the environment without knotgraph installed);
* ``entry point now``: knotgraph's entry point as ``pyproject.toml`` declares it (what a wheel
  install gets), through a dist-info first on the path;
* ``entry point before``: the entry point knotgraph 0.1.0 declared before this change,
  ``knotgraph._hypothesis_plugin:_hypothesis_setup_hook`` (imports the package).

Run: ``PYTHONPATH=src python benchmarks/bench_hypothesis_import.py [--runs 15]``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
import tomllib
from pathlib import Path

ROOT = Path(__file__).parents[1]
BEFORE = "knotgraph._hypothesis_plugin:_hypothesis_setup_hook"


def _env(site: Path | None, entry: str | None) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k != "HYPOTHESIS_NO_PLUGINS"}
    paths = [str(ROOT / "src")]
    if entry is None:
        env["HYPOTHESIS_NO_PLUGINS"] = "1"
    else:
        assert site is not None
        info = site / "knotgraph-0.1.0.dist-info"
        info.mkdir(parents=True)
        (info / "METADATA").write_text("Metadata-Version: 2.1\nName: knotgraph\nVersion: 0.1.0\n")
        group = f"[hypothesis]\nknotgraph = {entry}\n" if entry else ""
        (info / "entry_points.txt").write_text(group)
        paths.insert(0, str(site))
    env["PYTHONPATH"] = os.pathsep.join(paths)
    return env


def _time(env: dict[str, str], runs: int) -> float:
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        subprocess.run([sys.executable, "-c", "import hypothesis"], env=env, check=True)
        times.append(time.perf_counter() - start)
    return statistics.median(times) * 1000


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=15)
    args = parser.parse_args()
    now = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["entry-points"]
    with tempfile.TemporaryDirectory() as tmp:
        cases = {
            "no plugins": _env(None, None),
            "without knotgraph's": _env(Path(tmp) / "without", ""),
            "entry point now": _env(Path(tmp) / "now", now["hypothesis"]["knotgraph"]),
            "entry point before": _env(Path(tmp) / "before", BEFORE),
        }
        _time(cases["no plugins"], 2)  # warm the file cache
        # Interleaved rounds, so that load drifting over the run hits every case alike.
        results: dict[str, list[float]] = {k: [] for k in cases}
        for _ in range(args.runs):
            for name, env in cases.items():
                results[name].append(_time(env, 1))
    base = statistics.median(results["without knotgraph's"])
    print(
        f"import hypothesis, median of {args.runs} fresh processes"
        f" (python {sys.version.split()[0]})"
    )
    for name, values in results.items():
        med = statistics.median(values)
        print(f"  {name:<20} {med:7.1f} ms   ({med - base:+7.1f} ms vs without knotgraph's)")


if __name__ == "__main__":
    main()
