"""Graph perception: draw scenes, train the over/under classifier, measure graph quality.

Seeds are fixed in ``models/graph-perception/MODEL_CARD.md`` (training 9001, validation 9002,
development 9050, held-out 9101 trained types / 9102 unseen types)::

    python benchmarks/graph_perception.py scenes --seed 9001 --count 360 --out D/train.npz
    python benchmarks/graph_perception.py scenes --seed 9002 --count 80 --out D/val.npz
    python benchmarks/graph_perception.py scenes --seed 9101 --count 48 --knots trained \
        --colours alternate --out D/held-trained.npz
    python benchmarks/graph_perception.py scenes --seed 9102 --count 72 --knots unseen \
        --colours alternate --out D/held-unseen.npz
    python benchmarks/graph_perception.py train --train D/train.npz --val D/val.npz \
        --out models/graph-perception/graph-perception.pt
    python benchmarks/graph_perception.py evaluate \
        --checkpoint models/graph-perception/graph-perception.pt \
        --scenes D/held-trained.npz D/held-unseen.npz --out R.json
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np


def _knots(which: str) -> tuple[str, ...]:
    from knotgraph.catalog import list_knots
    from knotgraph_sim.learned._dataset import TRAIN_KNOTS

    if which == "trained":
        return TRAIN_KNOTS
    if which == "unseen":
        return tuple(k for k in list_knots() if k not in TRAIN_KNOTS)
    if which == "all":
        return tuple(list_knots())
    return tuple(which.split(","))


def _one(args: tuple[int, int, tuple[str, ...], str]):  # type: ignore[no-untyped-def]
    from knotgraph_sim.learned._graph_data import make_graph_sample

    index, seed, knots, colours = args
    return make_graph_sample(index, seed, knots, colours=colours)  # type: ignore[arg-type]


def scenes(seed: int, count: int, knots: tuple[str, ...], colours: str, workers: int) -> list:  # type: ignore[type-arg]
    jobs = [(i, seed, knots, colours) for i in range(count)]
    if workers <= 1:
        out = [_one(j) for j in jobs]
    else:
        with ProcessPoolExecutor(workers) as pool:
            out = list(pool.map(_one, jobs, chunksize=4))
    return [s for s in out if s is not None]


def _examples(samples: list, seed: int, shift: float = 1.5, turn: float = 8.0):  # type: ignore[no-untyped-def,type-arg]
    from knotgraph_sim.learned._overunder import crossing_examples

    rng = np.random.default_rng(seed)
    xs, ys = [], []
    for s in samples:
        x, y = crossing_examples(s, rng, shift=shift, turn=turn)
        xs.append(x)
        ys.append(y)
    return np.concatenate(xs), np.concatenate(ys)


_PERCEPTION: dict[str, object] = {}


def _loaded(kind: str, checkpoint: str):  # type: ignore[no-untyped-def]
    """The perception of `checkpoint`, loaded once per worker."""
    from knotgraph_sim.learned import GraphPerception, LearnedPerception

    if (kind, checkpoint) not in _PERCEPTION:
        make = GraphPerception if kind == "graph" else LearnedPerception
        _PERCEPTION[kind, checkpoint] = make(checkpoint, threads=1)
    return _PERCEPTION[kind, checkpoint]


def _episode(args: tuple[str, str, str, str, int, str, bool]) -> dict:  # type: ignore[type-arg]
    """One closed-loop episode: graph perception + IRON-MAN, the keypoint policy, or the truth.

    The learned policies run pixels-only (their re-posing trigger from the image too)."""
    from knotgraph_sim import ground_truth_policy
    from knotgraph_sim.learned import graph_policy, learned_policy, run_policy_episode

    policy_name, checkpoint, tracer, knot, seed, colours, pixels = args
    if policy_name == "ground-truth":
        policy = ground_truth_policy
    elif policy_name == "graph":
        policy = graph_policy(_loaded("graph", checkpoint))
    else:
        traced = _loaded("graph", tracer) if tracer else None
        policy = learned_policy(_loaded("keypoint", checkpoint), tracer=traced)
    cols = ("red", "white") if colours == "red-white" else ("white", "white")
    t0 = time.perf_counter()
    result = run_policy_episode(
        knot,
        policy,
        policy_name=policy_name,
        seed=seed,
        colours=cols,
        pixels_only=pixels and policy_name != "ground-truth",
    )
    row = result.summary()
    row.update(knot=knot, seed=seed, colours=colours, seconds=round(time.perf_counter() - t0, 1))
    row.update(pixels_only=pixels and policy_name != "ground-truth")
    return row


def loop(  # type: ignore[type-arg]
    policy: str,
    checkpoint: str,
    tracer: str | None,
    knots: tuple[str, ...],
    seeds: list[int],
    workers: int,
    pixels: bool = True,
) -> list:
    jobs = [
        (policy, checkpoint, tracer or "", k, s, c, pixels)
        for k in knots
        for s in seeds
        for c in ("red-white", "white-white")
    ]
    if workers <= 1:
        return [_episode(j) for j in jobs]
    with ProcessPoolExecutor(workers) as pool:
        return list(pool.map(_episode, jobs))


def summarise(paths: list[str]) -> dict:  # type: ignore[type-arg]
    """Per file: successes, rate, Wilson 95 % interval and failure modes, overall, per colour
    setting and per tier."""
    from collections import Counter, defaultdict

    from knotgraph.catalog import get
    from knotgraph_sim.cli import wilson_interval

    out = {}
    for path in paths:
        groups: dict[str, list[dict]] = defaultdict(list)  # type: ignore[type-arg]
        for row in json.loads(Path(path).read_text(encoding="utf-8")):
            for key in ("all", row["colours"], f"tier {get(row['knot']).tier}"):
                groups[key].append(row)
        table = {}
        for key in sorted(groups):
            rows = groups[key]
            wins = sum(bool(r["success"]) for r in rows)
            lo, hi = wilson_interval(wins, len(rows))
            modes = Counter(r["failure_mode"] for r in rows if not r["success"])
            table[key] = {
                "successes": wins,
                "episodes": len(rows),
                "rate": round(wins / len(rows), 3),
                "wilson95": [round(lo, 3), round(hi, 3)],
                "failures": dict(sorted(modes.items())),
            }
        out[path] = table
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="command", required=True)
    s = sub.add_parser("scenes")
    s.add_argument("--seed", type=int, required=True)
    s.add_argument("--count", type=int, required=True)
    s.add_argument("--knots", default="trained")
    s.add_argument("--colours", choices=("drawn", "alternate"), default="drawn")
    s.add_argument("--workers", type=int, default=2)
    s.add_argument("--out", required=True)
    t = sub.add_parser("train")
    t.add_argument("--train", nargs="+", required=True)
    t.add_argument("--val", nargs="+", required=True)
    t.add_argument("--out", required=True)
    t.add_argument("--ou-epochs", type=int, default=12)
    t.add_argument("--link-epochs", type=int, default=16)
    t.add_argument("--link-val", type=int, default=20)
    t.add_argument("--threads", type=int, default=2)
    t.add_argument("--shift", type=float, default=1.5, help="crossing crops moved up to (px)")
    t.add_argument("--turn", type=float, default=8.0, help="their directions turned up to (deg)")
    t.add_argument("--links-from", default=None, help="keep this checkpoint's link detector")
    e = sub.add_parser("evaluate")
    e.add_argument("--checkpoint", required=True)
    e.add_argument("--scenes", nargs="+", required=True)
    e.add_argument("--out", default=None)
    tm = sub.add_parser("time", help="median GraphPerception.observe time, torch on one thread")
    tm.add_argument("--checkpoint", required=True)
    tm.add_argument("--scenes", nargs="+", required=True)
    tm.add_argument("--count", type=int, default=30)
    lp = sub.add_parser("loop")
    lp.add_argument("--policy", choices=("graph", "keypoint", "ground-truth"), default="graph")
    lp.add_argument("--checkpoint", default="", help="the graph or keypoint checkpoint")
    lp.add_argument(
        "--tracer", default=None, help="keypoint policy: a graph checkpoint for its guard"
    )
    lp.add_argument(
        "--privileged-triggers",
        action="store_true",
        help="the re-posing trigger reads the simulator (before issue #15 item 2)",
    )
    lp.add_argument("--knots", default="all")
    lp.add_argument("--first-seed", type=int, default=900)
    lp.add_argument("--seeds", type=int, default=1)
    lp.add_argument("--workers", type=int, default=2)
    lp.add_argument("--out", required=True)
    sm = sub.add_parser("summary", help="success rates of loop results, Wilson intervals")
    sm.add_argument("results", nargs="+")
    args = ap.parse_args(argv)
    if args.command == "summary":
        print(json.dumps(summarise(args.results), indent=1))
        return 0
    from knotgraph_sim.learned._graph_data import load_samples, save_samples

    if args.command == "scenes":
        t0 = time.perf_counter()
        got = scenes(args.seed, args.count, _knots(args.knots), args.colours, args.workers)
        save_samples(args.out, got)
        print(f"{len(got)} scenes in {time.perf_counter() - t0:.0f} s -> {args.out}")
        return 0
    if args.command == "time":
        from knotgraph_sim.learned import GraphPerception

        perception = GraphPerception(args.checkpoint, threads=1)
        samples = [s for p in args.scenes for s in load_samples(p)][: args.count]
        perception.observe(samples[0].image)  # warm-up
        times = []
        for s in samples:
            t0 = time.perf_counter()
            perception.observe(s.image)
            times.append(time.perf_counter() - t0)
        q = np.percentile(times, [50, 90, 100])
        print(
            f"observe: median {q[0] * 1000:.0f} ms, p90 {q[1] * 1000:.0f} ms, "
            f"max {q[2] * 1000:.0f} ms over {len(times)} images"
        )
        return 0
    if args.command == "loop":
        seeds = list(range(args.first_seed, args.first_seed + args.seeds))
        rows = loop(
            args.policy,
            args.checkpoint,
            args.tracer,
            _knots(args.knots),
            seeds,
            args.workers,
            pixels=not args.privileged_triggers,
        )
        Path(args.out).write_text(json.dumps(rows, indent=1, default=str) + "\n", encoding="utf-8")
        for r in rows:
            print(r["knot"], r["seed"], r["colours"], r["success"], r["failure_mode"], r["seconds"])
        return 0
    if args.command == "train":
        from knotgraph_sim.learned._graph import save_graph_checkpoint
        from knotgraph_sim.learned._linknet import train_links
        from knotgraph_sim.learned._overunder import train_over_under

        train = [s for p in args.train for s in load_samples(p)]
        val = [s for p in args.val for s in load_samples(p)]
        t0 = time.perf_counter()
        tx, ty = _examples(train, 1, args.shift, args.turn)
        vx, vy = _examples(val, 2, args.shift, args.turn)
        ou, ou_rec = train_over_under(
            (tx, ty), (vx, vy), epochs=args.ou_epochs, threads=args.threads
        )
        t1 = time.perf_counter()
        print(f"over/under: {len(tx)} crops, {t1 - t0:.0f} s, {ou_rec}", flush=True)
        jitter = {"shift_px": args.shift, "turn_degrees": args.turn}
        if args.links_from:  # keep that checkpoint's link detector and its record
            from knotgraph_sim.learned._infer import safe_load

            blob = safe_load(args.links_from)
            links = blob["links"]
            link_record = {"from": args.links_from, **json.loads(blob["record"])["links"]}
        else:
            links, link_rec = train_links(
                train, val[: args.link_val], epochs=args.link_epochs, threads=args.threads
            )
            link_record = {
                "seconds": round(time.perf_counter() - t1),
                "val_images": min(len(val), args.link_val),
                **link_rec.__dict__,
            }
        print(f"links: {link_record}", flush=True)
        record = {
            "train": args.train,
            "val": args.val,
            "train_images": len(train),
            "over_under": {
                "crops": len(tx),
                "val_crops": len(vx),
                "seconds": round(t1 - t0),
                **jitter,
                **ou_rec.__dict__,
            },
            "links": link_record,
        }
        save_graph_checkpoint(args.out, links, ou, record)
        print(json.dumps(record))
        return 0
    from knotgraph_sim.learned._graph_eval import evaluate_graphs

    report = evaluate_graphs(args.checkpoint, [s for p in args.scenes for s in load_samples(p)])
    text = json.dumps(report, indent=1)
    if args.out:
        Path(args.out).write_text(text + "\n", encoding="utf-8")
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
