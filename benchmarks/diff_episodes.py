"""List the simulated episodes that differ between two runs of the same seeds.

Reads two outputs of ``knotgraph-sim bench`` (``episodes.jsonl`` or ``bench.json``) or of
``python -m knotgraph_sim.learned episodes`` (``--out`` JSON or its ``.jsonl``), pairs the
episodes by knot, seed, policy and colours, and prints each pair whose outcome or execution
differs: success, failure mode, action counts, the kind of each action and its physics steps
(two runs of the same code on the same machine agree on every one of these).

Usage::

    python benchmarks/diff_episodes.py BEFORE AFTER
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

_OUTCOME = ("success", "failure_mode", "reidemeister_actions", "disentangling_actions")
_OUTCOME += ("recovery_actions", "moves", "recoveries")


def read_episodes(path: Path) -> list[dict[str, Any]]:
    """Every episode record in a bench / episodes output file (JSON or JSON lines)."""
    text = path.read_text()
    if path.suffix == ".jsonl":
        return [json.loads(line) for line in text.splitlines() if line.strip()]
    data = json.loads(text)
    if isinstance(data, list):
        return data
    for key in ("episodes", "results"):
        if isinstance(data.get(key), list):
            return list(data[key])
    raise SystemExit(f"{path}: no list of episodes found (keys {sorted(data)})")


def episode_key(record: dict[str, Any]) -> tuple[Any, ...]:
    """What identifies an episode across runs."""
    policy = record.get("planner_name") or record.get("policy") or record.get("planner")
    colours = record.get("colour_setting") or tuple(record.get("colours") or ())
    return (record.get("knot"), record.get("seed"), policy, str(colours))


def fingerprint(record: dict[str, Any]) -> dict[str, Any]:
    """The parts of a record two runs of the same episode must agree on."""
    out = {k: record[k] for k in _OUTCOME if k in record}
    actions = record.get("actions")
    if isinstance(actions, list):
        out["actions"] = [(a.get("kind"), a.get("physics_steps")) for a in actions]
    elif "kinds" in record:
        out["actions"] = list(record["kinds"])
    return out


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    before = {episode_key(r): r for r in read_episodes(Path(argv[0]))}
    after = {episode_key(r): r for r in read_episodes(Path(argv[1]))}
    only = sorted(set(before) ^ set(after), key=str)
    same = differ = 0
    for key in sorted(set(before) & set(after), key=str):
        a, b = fingerprint(before[key]), fingerprint(after[key])
        if a == b:
            same += 1
            continue
        differ += 1
        changed = sorted(k for k in set(a) | set(b) if a.get(k) != b.get(k))
        print(f"DIFFERS {key}: {', '.join(changed)}")
        for k in changed:
            print(f"    {k}: {a.get(k)} -> {b.get(k)}")
    for key in only:
        print(f"ONLY IN {'BEFORE' if key in before else 'AFTER'} {key}")
    print(f"{same} identical, {differ} differ, {len(only)} unpaired")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
