"""Scaling of the array API: one axis of 10^6, 10^7, 10^8 samples, 100 log-spaced τ.

Run: ``python benches/bench_scaling.py``. For each size, in this one run: time of ``allanrs.adev``,
time of one ``np.sum`` over the same array, their ratio, the cost per sample per τ, and the peak RSS
of a fresh child process doing only the allanrs call (input array + one (L+1) phase buffer expected).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _common import best_of, machine, run_child

CHILD = """
import json, sys
import numpy as np
sys.path.insert(0, {bench!r})
from _common import peak_rss_bytes
import allanrs as ar
x = np.random.default_rng(0).standard_normal({n}) + 9.81
before = peak_rss_bytes()
ar.adev(x, 1000.0, n_taus=100)
print(json.dumps({{"input": x.nbytes, "before": before, "peak": peak_rss_bytes()}}))
"""


def measure(sizes: tuple[int, ...] = (10**6, 10**7, 10**8)) -> list[dict]:
    """One row per size: allanrs and np.sum times (s), n_tau, ns per sample per τ, RSS/input."""
    import allanrs as ar

    rows = []
    for n in sizes:
        x = np.random.default_rng(0).standard_normal(n) + 9.81
        res = ar.adev(x, 1000.0, n_taus=100)
        reps = 3 if n < 10**8 else 1
        t = best_of(reps, lambda x=x: ar.adev(x, 1000.0, n_taus=100))
        t_np = best_of(5, lambda x=x: np.sum(x))
        del x
        rss = json.loads(run_child(CHILD.format(bench=str(Path(__file__).parent), n=n)))
        rows.append(
            {
                "n": n,
                "n_tau": int(res.tau.size),
                "t_allanrs_s": t,
                "t_numpy_s": t_np,
                "ns_per_sample_tau": t * 1e9 / (n * res.tau.size),
                "rss_input_ratio": rss["peak"] / rss["input"],
                "peak_rss_mb": rss["peak"] / 1e6,
            }
        )
    return rows


def main() -> None:
    print(f"machine: {machine()}")
    cols = f"{'N':>11} {'n_tau':>6} {'allanrs':>10} {'np.sum':>9} {'ratio':>7}"
    print(cols + f" {'ns/(sample*tau)':>16} {'peak RSS':>10}")
    for r in measure():
        print(
            f"{r['n']:>11} {r['n_tau']:>6} {r['t_allanrs_s'] * 1e3:>8.1f}ms {r['t_numpy_s'] * 1e3:>7.2f}ms "
            f"{r['t_allanrs_s'] / r['t_numpy_s']:>7.1f} {r['ns_per_sample_tau']:>16.3f} "
            f"{r['rss_input_ratio']:>9.2f}x"
        )


if __name__ == "__main__":
    main()
