"""Timestamp check + resample of 10^8 timestamps vs one numpy pass over them.

Run: ``python benches/bench_timing.py [--n 100000000]`` (about 4 GB of RAM at 10^8).
Prints the wall and CPU times and their ratios to ``np.diff(t)`` (one read + one write pass) in the
same process. The check's main pass and the resampler (two chunks from 2^18 samples on) run in
parallel (rayon), so their CPU time sums all threads and can exceed the wall time;
``RAYON_NUM_THREADS=1`` gives the single-threaded cost. On a shared,
loaded machine wall time also counts the time the process waits for a core: note ``uptime``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import allanrs as ar


def best_of(k: int, fn) -> tuple[float, float]:
    """Best wall time and best CPU time (process_time, all threads) over k runs, s."""
    wall = cpu = float("inf")
    for _ in range(k):
        w0, c0 = time.perf_counter(), time.process_time()
        fn()
        wall = min(wall, time.perf_counter() - w0)
        cpu = min(cpu, time.process_time() - c0)
    return wall, cpu


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--n", type=float, default=1e8)
    p.add_argument("--repeat", type=int, default=2)
    args = p.parse_args()
    n = int(args.n)
    rng = np.random.default_rng(0)
    # 1 kHz, ±5 % independent interval jitter, 0.1 % dropped samples
    t = np.cumsum(1e-3 * (1.0 + rng.uniform(-0.05, 0.05, n)))
    t = t[rng.random(n) >= 1e-3]
    y = rng.standard_normal(t.size)
    n = t.size
    base = best_of(args.repeat, lambda: np.diff(t))
    rows = [
        ("numpy np.diff(t)", base),
        ("numpy t.sum()", best_of(args.repeat, lambda: t.sum())),
        ("allanrs timing.check(t)", best_of(args.repeat, lambda: ar.timing.check(t))),
        ("allanrs resample(t, y) [check + resample]", best_of(args.repeat, lambda: ar.resample(t, y))),
    ]
    print(f"N = {n:.3g} timestamps (1 axis of samples); ratios to np.diff(t)")
    for name, (wall, cpu) in rows:
        print(
            f"{name:44s} wall {wall:7.3f} s ({wall / base[0]:5.2f}x)   "
            f"cpu {cpu:7.3f} s ({cpu / base[1]:5.2f}x)"
        )


if __name__ == "__main__":
    main()
