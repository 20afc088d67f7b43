"""``python -m knotgraph_sim.learned``: generate data, train, evaluate, time, run episodes.

``generate`` and ``episodes`` run one task per image / per episode through
:mod:`knotgraph_sim._executors` (``--executor local|ray``, ``--address``, ``--workers``,
``--retries``, ``--task-timeout``, as ``knotgraph-sim bench``); both write each result as it
finishes and resume into the same output, running only what is missing.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from knotgraph.exceptions import InvalidActionError
from knotgraph_sim._executors import add_executor_arguments, argparse_type, positive_int


def _resolution(text: str) -> tuple[int, int]:
    w, _, h = text.lower().partition("x")
    return int(w), int(h)


def _generate_arguments(sub: Any) -> None:
    """The ``generate`` command's arguments."""
    g = sub.add_parser("generate", help="render and label a dataset")
    g.add_argument("--out", required=True)
    g.add_argument("--count", type=argparse_type(positive_int), default=100)
    g.add_argument("--knots", default=None, help="comma-separated catalogue names")
    g.add_argument("--unseen", action="store_true", help="use the held-out knot types")
    g.add_argument("--split", default="train")
    g.add_argument("--seed", type=int, default=0)
    g.add_argument("--dense-fraction", type=float, default=0.3)
    g.add_argument("--move-fraction", type=float, default=0.2)
    g.add_argument("--randomise", type=float, default=1.0)
    g.add_argument("--extra-crops", type=int, default=2)
    g.add_argument(
        "--policy-checkpoint",
        default=None,
        help="mid-episode moves chosen by this checkpoint's learned policy (DAgger)",
    )
    g.add_argument("--no-progress", action="store_true")
    add_executor_arguments(g, "image")


def _train_arguments(sub: Any) -> None:
    """The ``train`` command's arguments."""
    t = sub.add_parser("train", help="train the keypoint, classifier and grasp networks")
    t.add_argument("--data", nargs="+", required=True)
    t.add_argument("--val", nargs="*", default=[])
    t.add_argument("--out", required=True)
    t.add_argument("--resolution", type=_resolution, default=(160, 120))
    t.add_argument(
        "--roi",
        choices=("full", "workspace"),
        default="full",
        help="what the network sees: the full frame or the workspace (+- 1.5 cm)",
    )
    t.add_argument("--epochs", type=int, default=5)
    t.add_argument("--max-steps", type=int, default=None)
    t.add_argument("--batch", type=int, default=8)
    t.add_argument("--lr", type=float, default=1e-3)
    t.add_argument("--backbone", choices=("resnet34", "resnet18"), default="resnet34")
    t.add_argument("--width", type=int, default=64)
    t.add_argument("--crop", type=int, default=64)
    t.add_argument("--threads", type=int, default=1)
    t.add_argument("--device", choices=("cpu", "cuda", "auto"), default="cpu")
    t.add_argument("--seed", type=int, default=0)
    t.add_argument("--fp32", action="store_true", help="store float32 weights")
    t.add_argument("--init", default=None, help="start from this checkpoint's weights")
    t.add_argument("--warmup-steps", type=int, default=0, help="linear lr warm-up steps")
    t.add_argument(
        "--stale",
        nargs="*",
        default=[],
        help="more datasets trained on without their --stale-keys labels (older planner)",
    )
    t.add_argument("--stale-keys", default="pull", help="comma-separated keypoints")
    t.add_argument(
        "--keep-epochs", action="store_true", help="also keep checkpoint-eN.pt after each epoch"
    )
    t.add_argument("--no-progress", action="store_true")


def _evaluate_and_bench_arguments(sub: Any) -> None:
    """The ``evaluate`` and ``bench`` commands' arguments."""
    e = sub.add_parser("evaluate", help="keypoint / classifier / grasp metrics")
    e.add_argument("--checkpoint", required=True)
    e.add_argument("--data", nargs="+", required=True)
    e.add_argument("--out", default=None, help="write the metrics JSON here")
    e.add_argument("--threads", type=int, default=1)

    b = sub.add_parser("bench", help="inference time of all networks on one image")
    b.add_argument("--checkpoint", required=True)
    b.add_argument(
        "--image", default=None, help="a 640 x 480 PNG (default: a render of the overhand scene)"
    )
    b.add_argument("--repeats", type=int, default=20)
    b.add_argument("--threads", type=int, default=1)


def _episodes_arguments(sub: Any) -> None:
    """The ``episodes`` command's arguments."""
    from knotgraph_sim.learned._dataset import TRAIN_KNOTS

    c = sub.add_parser("episodes", help="closed loop: learned vs ground-truth perception")
    c.add_argument("--checkpoint", default=None, help="the learned policy's checkpoint")
    c.add_argument("--knots", default=",".join(TRAIN_KNOTS))
    c.add_argument(
        "--tiers",
        type=int,
        nargs="*",
        default=None,
        help="run every catalogue knot of these tiers instead of --knots",
    )
    c.add_argument("--seeds", type=int, default=3)
    c.add_argument("--seed-start", type=int, default=0, help="first seed (seeds run from it)")
    c.add_argument("--budget", type=int, default=None, help="moves per episode (default by tier)")
    c.add_argument("--policies", default="learned,ground-truth")
    c.add_argument(
        "--out",
        default=None,
        help="write the results JSON here (each episode also to the same name with .jsonl as "
        "it finishes; running again resumes)",
    )
    c.add_argument("--threads", type=int, default=1)
    c.add_argument(
        "--no-guard",
        action="store_true",
        help="learned policy without the pixel check that stops an extraction dragging a cable",
    )
    add_executor_arguments(c, "episode")


def _parser() -> argparse.ArgumentParser:
    from knotgraph_sim.cli import _Parser, add_common_arguments

    ap = _Parser(prog="python -m knotgraph_sim.learned", description=__doc__)
    add_common_arguments(ap)
    sub = ap.add_subparsers(dest="command", required=True)

    _generate_arguments(sub)
    _train_arguments(sub)
    _evaluate_and_bench_arguments(sub)
    _episodes_arguments(sub)
    return ap


def _summary(rows: list[dict[str, Any]], policies: list[str]) -> dict[str, dict[str, Any]]:
    """Per policy: episodes, successes, rate and Wilson 95% interval, overall and per tier."""
    from knotgraph_sim.cli import wilson_interval

    def cell(mine: list[dict[str, Any]]) -> dict[str, Any]:
        wins = sum(bool(r["success"]) for r in mine)
        lo, hi = wilson_interval(wins, len(mine))
        return {
            "episodes": len(mine),
            "successes": wins,
            "success_rate": round(wins / max(len(mine), 1), 3),
            "wilson95": [round(lo, 3), round(hi, 3)],
        }

    out: dict[str, dict[str, Any]] = {}
    for name in policies:
        mine = [r for r in rows if r["policy"] == name]
        out[name] = cell(mine)
        tiers = sorted({int(r["tier"]) for r in mine})
        out[name]["tiers"] = {str(t): cell([r for r in mine if r["tier"] == t]) for t in tiers}
    return out


def _episode_tasks(args: argparse.Namespace, names: list[str]) -> list[Any]:
    from knotgraph.catalog import get, list_knots
    from knotgraph.exceptions import UnknownReferenceError
    from knotgraph_sim.learned._loop import EpisodeTask

    if args.tiers:
        knots = [k for t in args.tiers for k in list_knots(t)]
    else:
        knots = [k.strip() for k in args.knots.split(",") if k.strip()]
    tasks = []
    for knot in knots:
        try:
            tier = get(knot).tier
        except UnknownReferenceError:  # a built-in scene, not a catalogue knot
            tier = -1
        for seed in range(args.seed_start, args.seed_start + args.seeds):
            for name in names:
                tasks.append(
                    EpisodeTask(
                        knot,
                        tier,
                        seed,
                        name,
                        budget=args.budget,
                        checkpoint=args.checkpoint if name == "learned" else None,
                        guard=not args.no_guard,
                        threads=args.threads,
                    )
                )
    return tasks


def _episodes(args: argparse.Namespace) -> int:
    """The ``episodes`` command: one executor task per episode, each written as it finishes.

    With ``--out FILE.json`` every finished episode is appended to ``FILE.jsonl`` at once and
    ``FILE.json`` (all episodes so far, in task order, and the summary) rewritten; running the
    same command again resumes, running only the episodes not in ``FILE.jsonl`` (or recorded
    there as ``task-failed``).
    """
    from knotgraph_sim._executors import TaskFailure, executor_from_arguments
    from knotgraph_sim.learned._loop import TASK_FAILED, episode_key, run_episode_task

    names = [n.strip() for n in args.policies.split(",") if n.strip()]
    unknown = [n for n in names if n not in ("learned", "ground-truth")]
    if unknown:
        raise InvalidActionError(f"unknown policies {unknown}: use learned and/or ground-truth")
    if "learned" in names and args.checkpoint is None:
        raise InvalidActionError("the learned policy needs --checkpoint")
    runner = executor_from_arguments(args)
    tasks = _episode_tasks(args, names)
    finished: dict[tuple[Any, ...], dict[str, Any]] = {}
    journal: Path | None = None
    if args.out:
        out = Path(args.out)
        if out.suffix == ".jsonl":
            raise InvalidActionError(f"--out {out}: give the .json file (the .jsonl is beside it)")
        journal = out.with_suffix(".jsonl")
        from knotgraph_sim.learned._dataset import _end_line, _read_jsonl

        for record in _read_jsonl(journal):  # a task-failed record is run again
            if record.get("failure_mode") != TASK_FAILED:
                finished[episode_key(record)] = record
        _end_line(journal)
    keys = [episode_key(t.key()) for t in tasks]
    todo = [t for t, k in zip(tasks, keys, strict=True) if k not in finished]
    if len(todo) < len(tasks):
        print(
            f"episodes: resuming: {len(tasks) - len(todo)} kept, {len(todo)} to run",
            file=sys.stderr,
        )

    def write(summary: dict[str, Any]) -> None:
        if args.out:
            rows = [finished[k] for k in keys if k in finished]
            Path(args.out).write_text(
                json.dumps({"episodes": rows, "summary": summary}, indent=2) + "\n"
            )

    summary = _summary([finished[k] for k in keys if k in finished], names)
    with open(journal, "a", encoding="utf-8") if journal else contextlib.nullcontext() as fh:
        for task, res in runner.run(run_episode_task, todo):
            if isinstance(res, TaskFailure):
                print(f"episodes: {task.key()} failed: {res.reason}", file=sys.stderr)
                res = {
                    **task.key(),
                    "tier": task.tier,
                    "success": False,
                    "failure_mode": TASK_FAILED,
                    "note": res.reason,
                    "attempts": list(res.reasons),
                }
            finished[episode_key(res)] = res
            if fh is not None:
                fh.write(json.dumps(res) + "\n")
                fh.flush()
            print(json.dumps(res), flush=True)
            summary = _summary([finished[k] for k in keys if k in finished], names)
            write(summary)
    for task, reason in runner.retried:
        print(f"episodes: {task.key()} was tried again after it {reason}", file=sys.stderr)
    write(summary)
    print(json.dumps(summary, indent=2))
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line.

    As ``knotgraph-sim``: every error is one line on stderr (status 2 for a usage error, 1 for
    an error in the input or the run, 3 for an internal error); ``-v`` / ``-vv`` log progress /
    debugging records, ``-q`` only errors and no progress bars; ``--version``.
    """
    from knotgraph_sim.cli import run_guarded

    return run_guarded("python -m knotgraph_sim.learned", lambda: _main(argv))


def _generate(args: argparse.Namespace) -> int:
    """The ``generate`` command."""
    from knotgraph_sim.learned._dataset import (
        TRAIN_KNOTS,
        UNSEEN_KNOTS,
        GenerateConfig,
        generate_dataset,
    )

    knots = UNSEEN_KNOTS if args.unseen else TRAIN_KNOTS
    if args.knots:
        knots = tuple(k.strip() for k in args.knots.split(",") if k.strip())
    path = generate_dataset(
        GenerateConfig(
            out=args.out,
            count=args.count,
            knots=knots,
            split=args.split,
            seed=args.seed,
            workers=args.workers,
            executor=args.executor,
            address=args.address,
            retries=args.retries,
            task_timeout=args.task_timeout,
            dense_fraction=args.dense_fraction,
            move_fraction=args.move_fraction,
            randomise=args.randomise,
            extra_crops=args.extra_crops,
            policy_checkpoint=args.policy_checkpoint,
            progress=not args.no_progress,
        )
    )
    print(path.parent / "DATACARD.md")
    return 0


def _train(args: argparse.Namespace) -> int:
    """The ``train`` command."""
    from knotgraph_sim.learned._image import FULL_ROI, WORKSPACE_ROI
    from knotgraph_sim.learned._train import TrainConfig, train

    record = train(
        TrainConfig(
            data=tuple(args.data),
            val=tuple(args.val),
            out=args.out,
            resolution=args.resolution,
            roi=WORKSPACE_ROI if args.roi == "workspace" else FULL_ROI,
            epochs=args.epochs,
            max_steps=args.max_steps,
            batch=args.batch,
            lr=args.lr,
            backbone=args.backbone,
            width=args.width,
            crop=args.crop,
            threads=args.threads,
            device=args.device,
            seed=args.seed,
            fp16_checkpoint=not args.fp32,
            init=args.init,
            warmup_steps=args.warmup_steps,
            keep_epochs=args.keep_epochs,
            stale=tuple(args.stale),
            stale_keys=tuple(k.strip() for k in args.stale_keys.split(",") if k.strip()),
            progress=not args.no_progress,
        )
    )
    print(json.dumps(record, indent=2))
    return 0


def _main(argv: Sequence[str] | None) -> int:
    from knotgraph.cli import configure_logging

    args = _parser().parse_args(argv)
    configure_logging("knotgraph_sim.learned", args.verbose, args.quiet)
    if args.quiet and hasattr(args, "no_progress"):
        args.no_progress = True
    if args.command == "generate":
        return _generate(args)
    if args.command == "episodes":  # no torch for the ground-truth policy alone
        return _episodes(args)
    from knotgraph_sim.learned import require_torch

    require_torch()
    if args.command == "train":
        return _train(args)
    import torch

    torch.set_num_threads(args.threads)
    if args.command == "evaluate":
        from knotgraph_sim.learned._train import evaluate

        result = evaluate(args.checkpoint, data=tuple(args.data))
        text = json.dumps(result, indent=2)
        if args.out:
            Path(args.out).write_text(text + "\n")
        print(text)
        return 0
    if args.command == "bench":
        import numpy as np
        from PIL import Image

        from knotgraph_sim.learned._train import inference_benchmark

        image = None
        if args.image:
            image = np.asarray(Image.open(args.image).convert("RGB"))
        print(
            json.dumps(
                inference_benchmark(
                    args.checkpoint, image=image, repeats=args.repeats, threads=args.threads
                ),
                indent=2,
            )
        )
        return 0
    return 2


if __name__ == "__main__":
    sys.exit(main())
