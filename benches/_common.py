"""Helpers shared by the benchmark scripts: timing, peak RSS, machine description."""

from __future__ import annotations

import os
import platform
import resource
import subprocess
import sys
import time
from collections.abc import Callable


def best_of(n: int, fn: Callable[[], object]) -> float:
    """Smallest wall time of ``n`` calls, in seconds."""
    best = float("inf")
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def peak_rss_bytes() -> int:
    """Peak resident set size of this process so far, in bytes.

    Reads ``VmHWM`` from /proc/self/status: unlike ``ru_maxrss`` it is not inherited from the
    parent across fork + exec, so a child started from a big parent reports its own peak.
    """
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def run_child(code: str) -> str:
    """Run ``code`` in a fresh interpreter and return its stdout (for clean peak-RSS figures)."""
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True)
    return out.stdout.strip()


def machine() -> str:
    """CPU model, core count, Python and numpy versions."""
    import numpy as np

    model = platform.processor() or "unknown"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return (
        f"{model}, {os.cpu_count()} logical cores, Python {platform.python_version()}, "
        f"numpy {np.__version__}, RAYON_NUM_THREADS={os.environ.get('RAYON_NUM_THREADS', 'default')}"
    )
