"""Same input, same plan: also across processes with different string-hash seeds."""

from __future__ import annotations

import _cpu_variants

SCRIPT = """
from hypothesis import given, settings, HealthCheck
from knotgraph import disentangle, plan_next_move_hulk
from knotgraph.strategies import configurations
out = []
@settings(max_examples=60, derandomize=True, database=None, deadline=None,
          suppress_health_check=list(HealthCheck))
@given(configurations(cables=(1, 3), crossings=(0, 8), max_stack=3))
def run(config):
    out.append(disentangle(config).model_dump_json())
    out.append(disentangle(config, planner=plan_next_move_hulk).model_dump_json())
run()
import hashlib
print(len(out), hashlib.sha256("\\n".join(out).encode()).hexdigest())
"""


def run_with_hash_seed(seed: str) -> str:
    return _cpu_variants.run_script(SCRIPT, {"PYTHONHASHSEED": seed})


def test_traces_do_not_depend_on_the_hash_seed() -> None:
    first = run_with_hash_seed("1")
    assert first.split()[0] == "120"
    assert run_with_hash_seed("2") == first
    assert run_with_hash_seed("12345") == first


CATALOGUE_SCRIPT = """
import hashlib
import numpy as np
from knotgraph.catalog import get, list_knots
digest = hashlib.sha256()
for name in list_knots():
    for variant in ("loose", "dense"):
        entry = get(name)
        for curve in entry.curves(variant):
            digest.update(np.ascontiguousarray(curve, dtype=float).tobytes())
        digest.update(entry.configuration(variant).model_dump_json().encode())
print(len(list_knots()), digest.hexdigest())
"""


def test_the_catalogue_is_the_same_bits_on_every_cpu_path() -> None:
    # The layouts' BLAS dot products once drew carrick_bend and overhand differently under
    # OpenBLAS's SkylakeX kernel (tests/_cpu_variants.py).
    found = _cpu_variants.outputs(CATALOGUE_SCRIPT)
    assert int(found["default"].split()[0]) > 10
    assert set(found.values()) == {found["default"]}, found
