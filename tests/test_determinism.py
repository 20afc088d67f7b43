"""Same input, same plan: also across processes with different string-hash seeds."""

from __future__ import annotations

import os
import subprocess
import sys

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
    env = {**os.environ, "PYTHONHASHSEED": seed}
    done = subprocess.run(
        [sys.executable, "-c", SCRIPT], env=env, capture_output=True, text=True, check=True
    )
    return done.stdout.strip()


def test_traces_do_not_depend_on_the_hash_seed() -> None:
    first = run_with_hash_seed("1")
    assert first.split()[0] == "120"
    assert run_with_hash_seed("2") == first
    assert run_with_hash_seed("12345") == first
