"""Timestamp check + resample of 10^8 timestamps vs one numpy pass over them.

Run: ``python benches/bench_timing.py [--n 100000000]`` (about 4 GB of RAM at 10^8).
Prints the times and the ratios to ``np.diff(t)`` (one read + one write pass) in the same process.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import allanrs as ar


def best_of(k: int, fn) -> float:
    best = float("inf")
    for _ in range(k):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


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
    t_diff = best_of(args.repeat, lambda: np.diff(t))
    t_sum = best_of(args.repeat, lambda: t.sum())
    t_check = best_of(args.repeat, lambda: ar.timing.check(t))
    t_resample = best_of(args.repeat, lambda: ar.resample(t, y))  # includes its own check
    print(f"N = {n:.3g} timestamps (1 axis of samples)")
    print(f"numpy np.diff(t)          {t_diff:8.3f} s")
    print(f"numpy t.sum()             {t_sum:8.3f} s")
    print(f"allanrs timing.check(t)   {t_check:8.3f} s   ratio to np.diff {t_check / t_diff:5.2f}x")
    print(
        f"allanrs resample(t, y)    {t_resample:8.3f} s   ratio to np.diff {t_resample / t_diff:5.2f}x"
        "   (check + resample)"
    )


if __name__ == "__main__":
    main()
