"""Learned perception for the simulator: dataset generation, networks, training, inference.

Generating data needs only the ``sim`` extra; the networks need the ``perception`` extra
(``pip install 'knotgraph[sim,perception]'``: torch and torchvision). torch is imported lazily,
on first use of a name that needs it; without it that raises
:class:`knotgraph.exceptions.MissingDependencyError`.

Command line: ``python -m knotgraph_sim.learned {generate,train,evaluate,bench,episodes}``.

Examples
--------
>>> from knotgraph_sim.learned import KEYPOINTS, TRAIN_KNOTS
>>> KEYPOINTS
('hold', 'pull', 'right', 'left')
>>> TRAIN_KNOTS
('carrick_bend', 'sheet_bend', 'square_knot', 'two_cable_twist')
"""

from __future__ import annotations

import importlib
from typing import Any

from knotgraph_sim.learned._dataset import (
    LABEL_FIELDS,
    TRAIN_KNOTS,
    UNSEEN_KNOTS,
    GenerateConfig,
    generate_dataset,
    label_scene,
    load_labels,
    make_sample,
)
from knotgraph_sim.learned._graph import GraphPerception, graph_policy
from knotgraph_sim.learned._graph_data import (
    GRAPH_CAMERA,
    GraphSample,
    TrueCrossing,
    make_graph_sample,
    true_crossings,
    visible_links,
)
from knotgraph_sim.learned._image import CROP_SIZE, KEYPOINTS, RESOLUTIONS
from knotgraph_sim.learned._loop import (
    ground_truth_policy,
    learned_policy,
    run_policy_episode,
)
from knotgraph_sim.learned._ood import (
    ImageCheck,
    ImageStats,
    OutOfDistributionError,
    check_image,
    image_stats,
)
from knotgraph_sim.learned._render import (
    EXTRACTED_DEPTH,
    RenderStyle,
    cable_colour_masks,
    cable_mask,
    connected_to,
    dragged_fraction,
    in_play_mask,
    random_style,
    render_styled,
    tool_mask,
)
from knotgraph_sim.learned._sensing import DragGuard, ImageSensing, drag_share
from knotgraph_sim.learned._trace import Traced, TraceSettings, cable_pixels, chain_links

__all__ = [
    "CROP_SIZE",
    "EXTRACTED_DEPTH",
    "GRAPH_CAMERA",
    "KEYPOINTS",
    "LABEL_FIELDS",
    "RESOLUTIONS",
    "TRAIN_KNOTS",
    "UNSEEN_KNOTS",
    "DragGuard",
    "GenerateConfig",
    "GraphPerception",
    "GraphSample",
    "GraspNet",
    "ImageCheck",
    "ImageSensing",
    "ImageStats",
    "KeypointNet",
    "LearnedPerception",
    "OutOfDistributionError",
    "Prediction",
    "Proposal",
    "RenderStyle",
    "TraceSettings",
    "Traced",
    "TrainConfig",
    "TrueCrossing",
    "cable_colour_masks",
    "cable_mask",
    "cable_pixels",
    "chain_links",
    "check_image",
    "connected_to",
    "drag_share",
    "dragged_fraction",
    "evaluate",
    "generate_dataset",
    "graph_policy",
    "ground_truth_policy",
    "image_stats",
    "in_play_mask",
    "inference_benchmark",
    "label_scene",
    "learned_policy",
    "load_checkpoint",
    "load_labels",
    "make_graph_sample",
    "make_sample",
    "random_style",
    "render_styled",
    "require_torch",
    "run_policy_episode",
    "tool_mask",
    "train",
    "true_crossings",
    "visible_links",
]

_TORCH_NAMES = {
    "GraspNet": "_models",
    "KeypointNet": "_models",
    "LearnedPerception": "_infer",
    "Prediction": "_infer",
    "Proposal": "_infer",
    "load_checkpoint": "_infer",
    "TrainConfig": "_train",
    "evaluate": "_train",
    "inference_benchmark": "_train",
    "train": "_train",
}


def require_torch() -> None:
    """Raise :class:`~knotgraph.exceptions.MissingDependencyError` unless torch and torchvision
    import."""
    from knotgraph.exceptions import MissingDependencyError

    try:
        import torch  # noqa: F401
        import torchvision  # noqa: F401
    except ImportError as err:
        raise MissingDependencyError(
            "knotgraph_sim.learned (learned perception)", "perception", "torch"
        ) from err


def __getattr__(name: str) -> Any:
    module = _TORCH_NAMES.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    require_torch()
    value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    globals()[name] = value
    return value
