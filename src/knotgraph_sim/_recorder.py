"""The recorder: an episode's frames (GIF and key-frame strip) and its per-action records."""

from __future__ import annotations

import os
from typing import Any

import numpy as np

import knotgraph
from knotgraph import Configuration
from knotgraph_sim._geometry import FloatArray
from knotgraph_sim._primitives import ActionReport
from knotgraph_sim._scene import Scene

__all__ = ["Recorder", "action_record"]


class Recorder:
    """Frames of an episode (when `enabled`): one every few control ticks, three per key frame."""

    def __init__(self, scene: Scene, enabled: bool) -> None:
        self.scene = scene
        self.enabled = enabled
        self.frames: list[FloatArray] = []
        self.keyframes: list[FloatArray] = []

    def tick(self) -> None:
        if self.enabled:
            self.frames.append(self.scene.render(320, 240))

    def key(self) -> None:
        if self.enabled:
            img = self.scene.render(320, 240)
            self.frames.extend([img] * 3)
            self.keyframes.append(img)

    def save(self, directory: str, stem: str) -> tuple[str | None, str | None]:
        if not self.enabled or not self.frames:
            return None, None
        import imageio.v3 as iio

        os.makedirs(directory, exist_ok=True)
        gif = os.path.join(directory, f"{stem}.gif")
        iio.imwrite(gif, np.stack(self.frames), duration=80, loop=0)
        keys = self.keyframes[:12]
        per_row = 6
        rows = []
        for k in range(0, len(keys), per_row):
            row = keys[k : k + per_row]
            row += [np.full_like(keys[0], 255)] * (per_row - len(row))
            rows.append(np.concatenate(row, axis=1))
        strip = os.path.join(directory, f"{stem}.png")
        iio.imwrite(strip, np.concatenate(rows, axis=0))
        return gif, strip


def action_record(
    kind: str, report: ActionReport, config: Configuration | None = None, move: Any = None
) -> dict[str, Any]:
    """One action's record: timing, arm outcomes and, for planner moves, what was perceived
    before it (crossings, crossings the reduction keeps) and what was planned."""
    out: dict[str, Any] = {
        "kind": kind,
        "wall_time": round(report.wall_time, 4),
        "cpu_time": round(report.cpu_time, 4),
        "sim_time": round(report.sim_time, 4),
        "physics_steps": report.physics_steps,
        "timings": {k: round(v, 4) for k, v in report.timings.items()},
        "grasped": {s: a.grasped for s, a in report.arms.items()},
        "tension_stop": {s: a.tension_stop for s, a in report.arms.items()},
        "jaw_collision": report.jaw_collision,
        "guard_stop": report.guard_stop,
        "wedged": {s: a.wedged for s, a in report.arms.items()},
        "slipped": {s: a.slipped for s, a in report.arms.items()},
        "wedge_slipped": {s: a.wedge_slipped for s, a in report.arms.items()},
        "grasped_cable": {s: a.grasped_cable for s, a in report.arms.items()},
        "grasped_link": {s: a.grasped_link for s, a in report.arms.items()},
        "max_tension": {s: round(a.max_tension, 4) for s, a in report.arms.items()},
        "targets": {s: [round(v, 4) for v in a.target] for s, a in report.arms.items()},
    }
    if config is not None:
        out["crossings_before"] = config.crossing_count
        out["reduced_before"] = knotgraph.reduce(config).crossing_count
        out["cables_before"] = len(config.cables)
    if move is not None:
        out["move"] = move.model_dump(mode="json", exclude={"action"})
        planned = getattr(move, "action", None)
        if planned is not None:
            out["action"] = {
                side: [round(float(v), 4) for v in arm[:5]] + [bool(arm[5])]
                for side, arm in zip(("right", "left"), planned, strict=True)
            }
    return out
