"""Jones and Alexander polynomials side by side: knotgraph now, knotgraph before, peers.

Usage (repository root)::

    PYTHONPATH=src .venv/bin/python benchmarks/bench_invariants.py [--regina-path DIR]
        [--skip-old-alexander-above N] [--peer-timeout S]

Rows: Jones at 16, 24, 40, 60 crossings, Alexander at 50, 100, 176 crossings, on catalogue
closures (``closure_pd``), closures of cut-open random knots (``cut_open`` of a random
``spherogram`` knot of n/4 crossings: its closure has about n), random unsimplified knot
diagrams and random unsimplified planar diagrams (spherogram's random 4-valent maps, several
components). Columns:

* ``new``: :func:`knotgraph.jones_polynomial` / :func:`knotgraph.alexander_polynomial` as
  shipped (R1/R2 simplification first; ``after`` is the crossing count it leaves);
  ``new raw``: the same with ``simplify=False``, the algorithm alone on the whole diagram.
* ``old``: the implementations before issue #16 (the ``2**n`` state sum, refused above 16
  crossings; the dense Kronecker determinant), copied in ``tests/_invariants_reference.py``.
* ``regina``: Regina's ``Link.jones()`` / ``Link.alexander()`` (``pip install --target DIR
  regina``; optional, ``--regina-path DIR``). ``hfk``: ``knot_floer_homology.pd_to_hfk``, whose
  graded Euler characteristic is the Alexander polynomial of a knot (knots only). spherogram's
  ``Link.jones_polynomial()`` and ``alexander_polynomial()`` need Sage and are reported as such.

Peers run in a subprocess with a time limit (``--peer-timeout``, default 120 s); ratios are the
peer's time over ``new``'s. Every answer is checked against ``new`` (up to mirror image for the
peers, whose chirality conventions differ).
"""

from __future__ import annotations

import argparse
import json
import os
import random
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

import spherogram  # noqa: E402

import knotgraph  # noqa: E402
from _invariants_reference import alexander_kronecker, jones_state_sum  # noqa: E402
from knotgraph import LaurentPolynomial, closure_pd, contraction_width  # noqa: E402
from knotgraph._simplify import _simplify  # noqa: E402
from knotgraph.catalog import get  # noqa: E402
from knotgraph.interop import cut_open  # noqa: E402

PD = list[tuple[int, int, int, int]]


def _seeded_link(seed: int, **kwargs: Any) -> Any:
    state = random.getstate()
    random.seed(seed)
    try:
        return spherogram.random_link(**kwargs)
    finally:
        random.setstate(state)


def random_knot(crossings: int, seed: int = 0) -> PD:
    """A random unsimplified knot diagram of exactly `crossings` crossings."""
    link = _seeded_link(
        seed,
        crossings=crossings,
        num_components=1,
        initial_map_gives_link=True,
        simplify=None,
        prime_decomposition=False,
        max_tries=1000,
    )
    return [tuple(c) for c in link.PD_code()]  # type: ignore[misc]


def random_diagram(crossings: int, seed: int = 0) -> PD:
    link = _seeded_link(
        seed,
        crossings=crossings,
        num_components="any",
        initial_map_gives_link=True,
        simplify=None,
        prime_decomposition=False,
    )
    return [tuple(c) for c in link.PD_code()]  # type: ignore[misc]


def cut_open_closure(crossings: int, seed: int = 0) -> PD:
    return closure_pd(cut_open(random_knot(crossings // 4, seed)))


def best(function: Callable[[], Any], repeat: int) -> tuple[float, Any]:
    times, value = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        value = function()
        times.append(time.perf_counter() - start)
    return min(times), value


PEER = r"""
import json, sys, time
kind, pd, path = sys.argv[1], json.loads(sys.argv[2]), sys.argv[3]
if path:
    sys.path.insert(0, path)
if kind.startswith("regina"):
    import regina
    low = min(v for c in pd for v in c)  # Regina wants the labels 1 .. 2n
    link = regina.Link.fromPD([tuple(v - low + 1 for v in c) for c in pd])
    start = time.perf_counter()
    value = link.jones() if kind == "regina-jones" else link.alexander()
    elapsed = time.perf_counter() - start
    print(json.dumps([elapsed, str(value)]))
else:
    import knot_floer_homology as hfk
    start = time.perf_counter()
    ranks = hfk.pd_to_hfk([tuple(c) for c in pd])["ranks"]
    elapsed = time.perf_counter() - start
    euler = {}
    for (a, m), r in ranks.items():
        euler[int(a)] = euler.get(int(a), 0) + (-1 if int(m) % 2 else 1) * int(r)
    print(json.dumps([elapsed, sorted(euler.items())]))
"""


def peer(kind: str, pd: PD, path: str, timeout: float) -> tuple[float | None, Any]:
    try:
        out = subprocess.run(
            [sys.executable, "-c", PEER, kind, json.dumps(pd), path],
            capture_output=True,
            text=True,
            timeout=timeout,
            check=True,
        )
    except subprocess.TimeoutExpired:
        return None, f"> {timeout:.0f} s"
    except subprocess.CalledProcessError as err:
        return None, "error: " + (err.stderr.strip().splitlines() or ["?"])[-1][:60]
    elapsed, value = json.loads(out.stdout)
    return float(elapsed), value


def regina_laurent(text: str, half: bool) -> LaurentPolynomial:
    """Regina prints ``-x^8 + x^6 + x^2`` (Jones in x = t^(1/2)) and ``2x^2-3x+2``."""
    return LaurentPolynomial.parse(text.replace(" ", ""), variable="x", half=half)


def fmt(seconds: float | None) -> str:
    return "-" if seconds is None else f"{seconds:.3f}"


def ratio(other: float | None, ours: float) -> str:
    return "-" if other is None else f"{other / ours:.1f}x"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--regina-path", default=os.environ.get("REGINA_PATH", ""))
    parser.add_argument("--peer-timeout", type=float, default=120.0)
    parser.add_argument("--skip-old-alexander-above", type=int, default=10**9)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    have_regina = bool(args.regina_path) and (Path(args.regina_path) / "regina").exists()

    jones_rows: list[tuple[str, PD]] = [
        ("figure_eight closure", closure_pd(get("figure_eight").configuration())),
        ("square_knot closure", closure_pd(get("square_knot").configuration())),
        ("fishermans_knot closure", closure_pd(get("fishermans_knot").configuration())),
        ("cut-open random knot, closed", cut_open_closure(60)),
        ("random diagram", random_diagram(16)),
        ("random diagram", random_diagram(24)),
        ("random diagram", random_diagram(40)),
        ("random diagram", random_diagram(60)),
    ]
    alexander_rows: list[tuple[str, PD]] = [
        ("two_cable_overhand closure", closure_pd(get("two_cable_overhand").configuration())),
        ("cut-open random knot, closed", cut_open_closure(100)),
        ("cut-open random knot, closed", cut_open_closure(176)),
        ("random knot", random_knot(50)),
        ("random knot", random_knot(100)),
        ("random diagram", random_diagram(176)),
    ]

    print(
        f"python {sys.version.split()[0]}, knotgraph {knotgraph.__version__}, "
        f"load average {os.getloadavg()[0]:.1f}; best of {args.repeat}"
    )
    print("\n## Jones polynomial\n")
    print("| diagram | n | after R1/R2 | width | new s | new raw s | old s (x) | regina s (x) |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for label, pd in jones_rows:
        n = len(pd)
        after = len(_simplify(pd, free=True)[0])
        width = contraction_width(pd)
        t_new, v = best(lambda pd=pd: knotgraph.jones_polynomial(pd), args.repeat)
        t_raw, v_raw = best(
            lambda pd=pd: knotgraph.jones_polynomial(pd, simplify=False), args.repeat
        )
        assert v == v_raw, label
        t_old: float | None = None
        if n <= 16:  # the old function refused more (max_crossings=16)
            t_old, v_old = best(lambda pd=pd: jones_state_sum(pd), 1)
            assert LaurentPolynomial(v_old) == v, label
        old = f"{fmt(t_old)} ({ratio(t_old, t_new)})" if t_old else "refused (> 16)"
        reg = "-"
        if have_regina:
            t_reg, text = peer("regina-jones", pd, args.regina_path, args.peer_timeout)
            if t_reg is not None:
                theirs = regina_laurent(text, half=True)
                assert theirs in (v, v.mirror()), (label, theirs, v)
            reg = f"{fmt(t_reg)} ({ratio(t_reg, t_new)})" if t_reg is not None else text
        print(
            f"| {label} | {n} | {after} | {width} | {fmt(t_new)} | {fmt(t_raw)} | {old} | {reg} |",
            flush=True,
        )

    print("\n## Alexander polynomial\n")
    print(
        "| diagram | n | after R1/R2 | new s | new raw s | old s (x) | regina s (x) | hfk s (x) |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for label, pd in alexander_rows:
        n = len(pd)
        after = len(_simplify(pd, free=True)[0])
        t_new, a = best(lambda pd=pd: knotgraph.alexander_polynomial(pd), args.repeat)
        t_raw, a_raw = best(
            lambda pd=pd: knotgraph.alexander_polynomial(pd, simplify=False), args.repeat
        )
        assert a == a_raw, label
        old = "skipped"
        if n <= args.skip_old_alexander_above:
            t_old, a_old = best(lambda pd=pd: alexander_kronecker(pd), 1)
            assert a_old == a.coefficients, label
            old = f"{fmt(t_old)} ({ratio(t_old, t_new)})"
        reg = "-"
        if have_regina:
            t_reg, text = peer("regina-alexander", pd, args.regina_path, args.peer_timeout)
            if t_reg is not None:
                assert regina_laurent(text, half=False).normalised() == a, label
            reg = f"{fmt(t_reg)} ({ratio(t_reg, t_new)})" if t_reg is not None else text
        components = len(spherogram.Link(pd).link_components)
        hf = "- (a link)"
        if components == 1:
            t_hfk, euler = peer("hfk", pd, "", args.peer_timeout)
            if t_hfk is not None:
                assert LaurentPolynomial(dict(euler)).normalised() == a, label
            hf = f"{fmt(t_hfk)} ({ratio(t_hfk, t_new)})" if t_hfk is not None else euler
        print(
            f"| {label} | {n} | {after} | {fmt(t_new)} | {fmt(t_raw)} | {old} | {reg} | {hf} |",
            flush=True,
        )
    print(
        "\nspherogram Link.jones_polynomial() / alexander_polynomial(): need Sage (not installed)"
    )


if __name__ == "__main__":
    main()
