"""Run a script with numpy's optional CPU features switched off and with other BLAS kernels.

numpy chooses SIMD loops by the CPU (``NPY_DISABLE_CPU_FEATURES`` switches the optional ones
off) and OpenBLAS its kernels (``OPENBLAS_CORETYPE`` picks one): another machine may run any of
these. A result that changes between them changes between machines (``knotgraph._numeric``).
Only variants this CPU can run are made: a kernel needs the instructions it is named after.
"""

from __future__ import annotations

import os
import platform
import subprocess
import sys

from numpy._core import _multiarray_umath as _umath

#: OpenBLAS x86-64 kernels and the CPU flag each needs (``/proc/cpuinfo``).
_KERNELS = {"Nehalem": "sse4_2", "Haswell": "avx2", "SkylakeX": "avx512f"}


def _cpu_flags() -> set[str]:
    try:
        with open("/proc/cpuinfo", encoding="ascii", errors="replace") as info:
            return {w for line in info if line.startswith("flags") for w in line.split()}
    except OSError:
        return set()


def variants() -> dict[str, dict[str, str]]:
    """Name -> environment overrides: the default, no optional SIMD, each runnable kernel."""
    out: dict[str, dict[str, str]] = {"default": {}}
    optional = [f for f in _umath.__cpu_dispatch__ if _umath.__cpu_features__.get(f)]
    if optional:
        out["numpy baseline"] = {"NPY_DISABLE_CPU_FEATURES": " ".join(optional)}
    if sys.platform.startswith("linux") and platform.machine() == "x86_64":
        flags = _cpu_flags()
        for kernel, flag in _KERNELS.items():
            if flag in flags:
                out[f"OpenBLAS {kernel}"] = {"OPENBLAS_CORETYPE": kernel}
    return out


def run_script(script: str, overrides: dict[str, str], timeout: float = 600.0) -> str:
    """The stripped standard output of `script` (``python -c``) with `overrides` in its
    environment."""
    done = subprocess.run(
        [sys.executable, "-c", script],
        env={**os.environ, **overrides},
        capture_output=True,
        text=True,
        check=True,
        timeout=timeout,
    )
    return done.stdout.strip()


def outputs(script: str, timeout: float = 600.0) -> dict[str, str]:
    """The stripped standard output of `script` under each variant."""
    return {name: run_script(script, env, timeout) for name, env in variants().items()}
