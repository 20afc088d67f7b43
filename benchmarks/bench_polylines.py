"""Benchmark of :func:`knotgraph.from_polylines` against shapely, pyknotid and brute force.

Run from the repository root::

    .venv/bin/python benchmarks/bench_polylines.py [--pyknotid-python /tmp/pyknotid-env/bin/python]

For 1e3, 1e4 and 1e5 points in total (three cables) on two families of inputs -- smooth random
walks (persistent direction, folded into a 1 m box) and three interleaved open torus-knot-like
curves -- it times, in the same run:

* ``from_polylines(..., merge_radius=0)``: the full builder (crossings, stacks, planar map,
  geometry, validated :class:`~knotgraph.Configuration`), so its pairwise crossings compare 1:1;
* a bare shapely ``STRtree`` segment-intersection query (``STRtree(segments).query(segments,
  predicate="intersects")`` minus each segment's own neighbours): crossing *pairs* only, no
  heights, no graph;
* pyknotid's ``Link(...).raw_crossings(only_with_other_lines=False, include_closures=False)``, run
  in a separate interpreter (pyknotid is not a project dependency), timed inside it (imports
  excluded); skipped if that interpreter is missing;
* a brute-force O(N^2) numpy crossing count, up to 1e4 points, as the ground truth.

``--suite crowding`` times dense and crowded input against a bare STRtree; ``--suite
degenerate`` times ``degenerate="perturb"`` on pixel-quantised walks (1 and 0.1 mm pixels)
beside the default on the unquantised walks.

It prints a markdown table: seconds (best of `--repeat`), points per second, the other tools'
time as a multiple of knotgraph's, and the number of crossings each finds.

Setting up pyknotid
-------------------
pyknotid 0.5.3 (the current release) installs on Python 3.11 with numpy 2 but does not run
there unpatched: it uses the removed numpy aliases ``np.float`` / ``np.int`` / ``np.complex``
/ ``np.bool`` and ``fractions.gcd`` (removed in Python 3.9). Pinning ``numpy<1.24`` is not an
option on Python 3.11 wheels-only installs, so the worker script below restores those aliases
(``np.float = float`` ..., ``fractions.gcd = math.gcd``) before importing pyknotid. Also, the
PyPI sdist does not compile pyknotid's Cython helper (``chelpers``), and pyknotid then silently
falls back to pure Python (much slower). For a fair comparison compile it::

    python3 -m venv /tmp/pyknotid-env
    /tmp/pyknotid-env/bin/pip install pyknotid cython setuptools
    SITE=/tmp/pyknotid-env/lib/python3.11/site-packages/pyknotid/spacecurves
    cd "$(mktemp -d)" && cp "$SITE/chelpers.pyx" .
    printf '%s\\n' 'from setuptools import setup, Extension' 'from Cython.Build import cythonize' \\
      'import numpy' 'setup(ext_modules=cythonize([Extension("chelpers", ["chelpers.pyx"],' \\
      '    include_dirs=[numpy.get_include()])], language_level=3))' > setup.py
    /tmp/pyknotid-env/bin/python setup.py build_ext --inplace
    cp chelpers*.so "$SITE/"

The table says which pyknotid helper ran (``cython`` or ``python``).
"""

from __future__ import annotations

import argparse
import functools
import json
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from knotgraph import from_polylines
from knotgraph.exceptions import GeometryError

PYKNOTID_WORKER = r"""
import fractions, json, math, sys, time
import numpy as np
for name, value in (("float", float), ("int", int), ("complex", complex), ("bool", bool)):
    if name not in np.__dict__:
        setattr(np, name, value)
if not hasattr(fractions, "gcd"):
    fractions.gcd = math.gcd
import io, contextlib
buf = io.StringIO()
with contextlib.redirect_stdout(buf):
    from pyknotid.spacecurves import Link, chelpers, helpers
compiled = chelpers is not helpers
data = np.load(sys.argv[1])
lines = [data[k] for k in sorted(data.files, key=int)]
result = {"mode": "cython" if compiled else "python"}
for use_cython in ([True, False] if compiled and sys.argv[3] == "both" else [compiled]):
    best = math.inf
    for _ in range(int(sys.argv[2])):
        with contextlib.redirect_stdout(buf):
            link = Link([line.copy() for line in lines], verbose=False)
            t = time.perf_counter()
            raw = link.raw_crossings(
                only_with_other_lines=False, include_closures=False, try_cython=use_cython
            )
            best = min(best, time.perf_counter() - t)
    # one list per line; every crossing is listed once for each of its two passes
    key = "cython" if use_cython else "python"
    result[key] = {"seconds": best, "crossings": sum(len(r) for r in raw) // 2}
print(json.dumps(result))
"""


# -- inputs ------------------------------------------------------------------------------------


def random_walks(total: int, seed: int = 0, cables: int = 3) -> list[np.ndarray]:
    """Smooth random walks: persistent direction, 3 m per cable, folded into a 1 m box."""
    rng = np.random.default_rng(seed)
    result = []
    n = total // cables
    # the curve is the same at every resolution: draw the turning at 1000 knots, interpolate
    knots = np.linspace(0, 1, 1000)
    for _ in range(cables):
        turning = np.cumsum(rng.normal(0, 0.35, len(knots))) + rng.uniform(0, 2 * np.pi)
        lift = np.cumsum(rng.normal(0, 0.01, len(knots))) + rng.uniform(0, 0.05)
        u = np.linspace(0, 1, n)
        angle = np.interp(u, knots, turning)
        step = 3.0 / (n - 1)
        xy = np.cumsum(np.c_[np.cos(angle), np.sin(angle)] * step, axis=0)
        xy += rng.uniform(0.2, 0.8, 2)
        xy = np.abs(((xy + 1.0) % 2.0) - 1.0)  # reflect into [0, 1]
        result.append(np.c_[xy, np.interp(u, knots, lift)])
    return result


def torus_curves(total: int, cables: int = 3) -> list[np.ndarray]:
    """Three interleaved open (3, 7) torus-knot-like curves, each rotated and resized a little."""
    n = total // cables
    phi = np.linspace(0, 2 * np.pi * 0.97, n)
    p, q = 3, 7
    result = []
    for i in range(cables):
        big, small = 0.2 + 0.01 * i, 0.08 - 0.005 * i
        turn = 2 * np.pi * i / (cables * p) + 0.1
        r = big + small * np.cos(q * phi)
        result.append(
            np.c_[
                0.5 + r * np.cos(p * phi + turn),
                0.5 + r * np.sin(p * phi + turn),
                small * np.sin(q * phi) + 0.001 * i,
            ]
        )
    return result


def dense_random(total: int, seed: int = 1, cables: int = 10) -> list[np.ndarray]:
    """Dense smooth random walks in a 1 m box: about 1.75 crossings per point.

    Each cable rises steadily (cable ``k`` from height ``k`` to ``k + 1``), so no two passes of
    a crossing have equal heights. Seed 1 has no near-touch at 1e5 points (seed 0 has one).
    """
    rng = np.random.default_rng(seed)
    n = total // cables
    # N segments of length s in the unit box cross about (N s)^2 / pi times: aim at 1.75 N
    step = float(np.sqrt(3.5 * total * np.pi / 2) / total)
    result = []
    for k in range(cables):
        turn = np.cumsum(rng.normal(0, 0.3, n)) + rng.uniform(0, 2 * np.pi)
        xy = np.cumsum(np.c_[np.cos(turn), np.sin(turn)] * step, axis=0) + rng.uniform(0.2, 0.8, 2)
        xy = np.abs(((xy + 1.0) % 2.0) - 1.0)
        result.append(np.c_[xy, k + np.linspace(0.0, 1.0, n)])
    return result


def spread_walks(total: int, seed: int = 0, cables: int = 4) -> list[np.ndarray]:
    """Smooth random walks over a 1 m box, 3 m per cable; few crossings (about 60)."""
    rng = np.random.default_rng(seed)
    n = total // cables
    knots = np.linspace(0, 1, 200)
    result = []
    for k in range(cables):
        turning = np.cumsum(rng.normal(0, 0.5, len(knots))) + rng.uniform(0, 2 * np.pi)
        u = np.linspace(0, 1, n)
        angle = np.interp(u, knots, turning)
        xy = np.cumsum(np.c_[np.cos(angle), np.sin(angle)] * (3.0 / (n - 1)), axis=0)
        xy += rng.uniform(0.2, 0.8, 2)
        xy = np.abs(((xy + 1.0) % 2.0) - 1.0)
        result.append(np.c_[xy, 0.01 * k + 0.001 * np.sin(7 * u)])
    return result


def crowded_walks(total: int, disc: float = 0.02, lines: int = 20) -> list[np.ndarray]:
    """:func:`spread_walks` squeezed into one `disc` (m) wide spot, beside `lines` long straight
    cables across the table (which keep the mean segment extent far above the spot's). At
    1e5 points a 1 cm spot has a vertex within 1e-9 m of a segment (``vertex-on-segment``).
    """
    result = []
    for c in spread_walks(total - 2 * lines):
        c = c.copy()
        c[:, :2] = 0.5 + (c[:, :2] - 0.5) * disc
        result.append(c)
    for k in range(lines):
        y = 0.1 + 0.3 * k / lines
        result.append(np.array([(0.0, y, 0.1 + k), (1.0, y + 0.05, 0.1 + k)]))
    return result


# -- competitors -------------------------------------------------------------------------------


def segments_of(cables: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    a = np.concatenate([c[:-1, :2] for c in cables])
    b = np.concatenate([c[1:, :2] for c in cables])
    cable = np.concatenate([np.full(len(c) - 1, k) for k, c in enumerate(cables)])
    local = np.concatenate([np.arange(len(c) - 1) for c in cables])
    return a, b, cable, local


def shapely_count(cables: list[np.ndarray]) -> int:
    import shapely

    a, b, cable, local = segments_of(cables)
    lines = shapely.linestrings(np.stack([a, b], axis=1))
    tree = shapely.STRtree(lines)
    i, j = tree.query(lines, predicate="intersects")
    keep = (i < j) & ~((cable[i] == cable[j]) & (np.abs(local[i] - local[j]) == 1))
    return int(keep.sum())


def brute_force_count(cables: list[np.ndarray], chunk: int = 256) -> int:
    a, b, cable, local = segments_of(cables)
    d = b - a
    total = 0
    for lo in range(0, len(a), chunk):
        i = np.arange(lo, min(lo + chunk, len(a)))[:, None]
        j = np.arange(len(a))[None, :]
        o1 = d[i, 0] * (a[j, 1] - a[i, 1]) - d[i, 1] * (a[j, 0] - a[i, 0])
        o2 = d[i, 0] * (b[j, 1] - a[i, 1]) - d[i, 1] * (b[j, 0] - a[i, 0])
        o3 = d[j, 0] * (a[i, 1] - a[j, 1]) - d[j, 1] * (a[i, 0] - a[j, 0])
        o4 = d[j, 0] * (b[i, 1] - a[j, 1]) - d[j, 1] * (b[i, 0] - a[j, 0])
        hit = (o1 * o2 < 0) & (o3 * o4 < 0) & (j > i)
        hit &= ~((cable[i] == cable[j]) & (local[j] - local[i] == 1))
        total += int(hit.sum())
    return total


def pyknotid_run(
    python: Path, cables: list[np.ndarray], repeat: int, both: bool
) -> dict[str, Any] | str:
    """Run pyknotid on `cables` in its own interpreter; its helper(s) and their results.

    pyknotid treats two segments as parallel when the cross product of their (x, y) vectors is
    below an absolute 1e-5, which on metre-scale cables with millimetre steps is every pair; the
    curves are therefore scaled uniformly (which keeps every crossing and its over/under) so
    that the median step is 1, as in pyknotid's own examples.
    """
    if not python.exists():
        return "skipped"
    steps = np.concatenate([np.hypot(*np.diff(c[:, :2], axis=0).T) for c in cables])
    scale = 1.0 / float(np.median(steps))
    with tempfile.TemporaryDirectory() as tmp:
        data = Path(tmp) / "lines.npz"
        np.savez(data, **{str(k): c * scale for k, c in enumerate(cables)})
        worker = Path(tmp) / "worker.py"
        worker.write_text(PYKNOTID_WORKER)
        try:
            out = subprocess.run(
                [str(python), str(worker), str(data), str(repeat), "both" if both else "one"],
                capture_output=True,
                text=True,
                timeout=900,
                check=True,
            )
        except subprocess.TimeoutExpired:
            return "timeout"
        except subprocess.CalledProcessError as err:
            return "failed: " + err.stderr.strip().splitlines()[-1]
    result: dict[str, Any] = json.loads(out.stdout.strip().splitlines()[-1])
    return result


def merged_count(cables: list[np.ndarray]) -> str:
    try:
        return str(from_polylines(cables).crossing_count)
    except GeometryError as err:  # e.g. a twist tighter than the merge radius
        return f"refused: {err.rule}"


def best_of(repeat: int, run: Callable[[], Any]) -> tuple[float, Any]:
    best, value = float("inf"), None
    for _ in range(repeat):
        t = time.perf_counter()
        value = run()
        best = min(best, time.perf_counter() - t)
    return best, value


def detection_only(cables: list[np.ndarray]) -> int:
    """The crossing search and merge of from_polylines alone (no stacks, no Configuration)."""
    from knotgraph._polylines import _detect, _segments

    names = [str(k) for k in range(len(cables))]
    det = _detect(_segments(names, [np.ascontiguousarray(c[:, :2]) for c in cables]), 0.0)
    return len(det.events.i)


def crowding(repeat: int, sizes: list[int]) -> None:
    """Dense input against a bare STRtree, and crowded against spread input (issue #19)."""
    print("| input | points | crossings | shapely STRtree s | knotgraph detection s (x) "
          "| from_polylines s (x) |")  # fmt: skip
    print("|---|---:|---:|---:|---:|---:|")
    rows: list[tuple[str, Callable[[int], list[np.ndarray]], int]] = [
        ("dense random", dense_random, max(sizes))
    ]
    for size in sizes:
        rows += [("spread", spread_walks, size), ("crowded in 2 cm", crowded_walks, size)]
    for family, make, size in rows:
        cables = make(size)
        points = sum(len(c) for c in cables)
        sh_s, sh_count = best_of(repeat, functools.partial(shapely_count, cables))
        det_s, det_count = best_of(repeat, functools.partial(detection_only, cables))
        kg_s, config = best_of(repeat, functools.partial(from_polylines, cables, merge_radius=0))
        assert config.pairwise_crossing_count == det_count == sh_count, family
        print(
            f"| {family} | {points:,} | {det_count:,} | {sh_s:.3f} | {det_s:.3f} "
            f"({det_s / sh_s:.1f}x) | {kg_s:.3f} ({kg_s / sh_s:.1f}x) |",
            flush=True,
        )


def pixelated(cables: list[np.ndarray], pixel: float) -> list[np.ndarray]:
    """`cables` with x, y rounded to whole pixels (z kept) and repeated pixels dropped."""
    result = []
    for c in cables:
        q = c.copy()
        q[:, :2] = np.round(c[:, :2] / pixel) * pixel
        result.append(q[np.r_[True, np.any(q[1:, :2] != q[:-1, :2], axis=1)]])
    return result


def degenerate_suite(repeat: int, sizes: list[int]) -> None:
    """degenerate="perturb" on pixel-quantised input, beside "raise" on the unquantised input.

    Quantising a finely sampled cable to pixels makes staircases that fold back on themselves and
    runs shared with other cables; "perturb" reads each as an infinitesimally moved copy does,
    which can add pairs of tiny crossings (the knot is unchanged), so the crossing counts differ.
    """
    print('| input | points | "raise" s | "perturb" s (x) | crossings | pixel points | '
          '"raise" on pixels | "perturb" on pixels s (x) | crossings |')  # fmt: skip
    print("|---|---:|---:|---:|---:|---:|---|---:|---:|")
    for size in sizes:
        for pixel in (1e-3, 1e-4):
            # each cable rising steadily, so that a staircase of pixels crossing itself has
            # distinct heights (the walks' own gentle heights would give [equal-heights])
            cables = [np.c_[c[:, :2], k + np.linspace(0, 1, len(c))]
                      for k, c in enumerate(spread_walks(size))]  # fmt: skip
            points = sum(len(c) for c in cables)
            raw_s, raw = best_of(repeat, functools.partial(from_polylines, cables))
            per_s, per = best_of(
                repeat, functools.partial(from_polylines, cables, degenerate="perturb")
            )
            assert per.model_dump() == raw.model_dump()  # no touch: "perturb" changes nothing
            pixels = pixelated(cables, pixel)
            try:
                from_polylines(pixels)
                refused = "builds"
            except GeometryError as err:
                refused = f"[{err.rule}]"
            pix_s, pix = best_of(
                repeat, functools.partial(from_polylines, pixels, degenerate="perturb")
            )
            print(
                f"| spread walks, {pixel * 1e3:g} mm pixels | {points:,} | {raw_s:.3f} "
                f"| {per_s:.3f} ({per_s / raw_s:.2f}x) | {raw.crossing_count} "
                f"| {sum(len(c) for c in pixels):,} | {refused} "
                f"| {pix_s:.3f} ({pix_s / raw_s:.2f}x) | {pix.crossing_count} |",
                flush=True,
            )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--pyknotid-python", type=Path, default=Path("/tmp/pyknotid-env/bin/python")
    )
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--sizes", type=int, nargs="*", default=[1_000, 10_000, 100_000])
    parser.add_argument("--brute-force-max", type=int, default=10_000)
    parser.add_argument(
        "--suite",
        choices=["tools", "crowding", "degenerate"],
        default="tools",
        help="tools: against shapely, pyknotid and brute force (default); crowding: dense "
        "random input against a bare STRtree, and crowded beside spread input; degenerate: "
        'degenerate="perturb" on pixel-quantised input',
    )
    args = parser.parse_args()
    if args.suite == "crowding":
        crowding(args.repeat, args.sizes)
        return
    if args.suite == "degenerate":
        degenerate_suite(args.repeat, args.sizes)
        return

    rows = []
    for family, make in (("random walk", random_walks), ("torus (3,7) x3", torus_curves)):
        for size in args.sizes:
            cables = make(size)
            points = sum(len(c) for c in cables)
            kg_s, config = best_of(args.repeat, lambda c=cables: from_polylines(c, merge_radius=0))
            kg_merged_s, merged = best_of(args.repeat, lambda c=cables: merged_count(c))
            sh_s, sh_count = best_of(args.repeat, lambda c=cables: shapely_count(c))
            pk = pyknotid_run(
                args.pyknotid_python,
                cables,
                1 if size > 10_000 else args.repeat,
                both=size <= args.brute_force_max,
            )
            brute = brute_force_count(cables) if points <= args.brute_force_max else None
            rows.append(
                {
                    "family": family,
                    "points": points,
                    "kg_s": kg_s,
                    "kg_count": config.pairwise_crossing_count,
                    "kg_merged_s": kg_merged_s,
                    "kg_merged": merged,
                    "sh_s": sh_s,
                    "sh_count": sh_count,
                    "pk": pk,
                    "brute": brute,
                }
            )
            print(f"done: {family} {points}", file=sys.stderr, flush=True)

    print(
        "| input | points | knotgraph s | points/s | crossings (merged at 5 mm; s) "
        "| shapely STRtree s (x) | shapely pairs | pyknotid cython s (x) | pyknotid python s (x) "
        "| pyknotid crossings | brute force |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        pk = r["pk"]
        cells = []
        counts = set()
        for key in ("cython", "python"):
            if isinstance(pk, dict) and key in pk:
                seconds = pk[key]["seconds"]
                cells.append(f"{seconds:.3f} ({seconds / r['kg_s']:.0f}x)")
                counts.add(str(pk[key]["crossings"]))
            else:
                cells.append(pk if isinstance(pk, str) else "-")
        pk_time = " | ".join(cells)
        pk_count = " / ".join(sorted(counts)) or "-"
        brute = "-" if r["brute"] is None else str(r["brute"])
        if r["brute"] is not None and r["brute"] != r["kg_count"]:
            brute += " (MISMATCH)"
        print(
            f"| {r['family']} | {r['points']:,} | {r['kg_s']:.3f} | {r['points'] / r['kg_s']:,.0f} "
            f"| {r['kg_count']} ({r['kg_merged']}; {r['kg_merged_s']:.3f} s) "
            f"| {r['sh_s']:.3f} ({r['sh_s'] / r['kg_s']:.1f}x) | {r['sh_count']} "
            f"| {pk_time} | {pk_count} | {brute} |"
        )


if __name__ == "__main__":
    main()
