"""Fixtures of the simulator tests: a local Ray instance (for the Ray executor's tests)."""

from __future__ import annotations

import os
import uuid
from collections.abc import Iterator

import pytest

from . import _faults


@pytest.fixture(scope="module")
def local_ray() -> Iterator[str]:
    """A local Ray instance (2 CPUs) whose worker processes carry a token in their environment.

    Skips the test when ray is not installed; shut down at the end of the module.
    """
    ray = pytest.importorskip("ray")
    token = uuid.uuid4().hex
    os.environ["KNOTGRAPH_RAY_TEST"] = token  # inherited by the raylet and its workers
    ray.init(address="local", num_cpus=2, include_dashboard=False, log_to_driver=False)
    ray.cloudpickle.register_pickle_by_value(_faults)  # the workers cannot import tests/
    try:
        yield token
    finally:
        ray.shutdown()
        del os.environ["KNOTGRAPH_RAY_TEST"]
