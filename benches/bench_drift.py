"""Speed of ``allanrs.drift.measure`` against a numpy baseline run in the same process.

Baseline: the seed's simple integrator (accelerometer only) in numpy, per window (levelling,
mean removal, cumulative sums), the same work as ``mode="accel"``. The strapdown mode has no
vectorised numpy equivalent (the attitude recursion is sequential); its time is printed relative
to the accel-only numpy baseline.

Run: ``python benches/bench_drift.py``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

import allanrs as ar

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import best_of
from drift_fixtures import reference_accel_only

G = 9.80665


def main() -> None:
    rng = np.random.default_rng(0)
    fs = 200.0
    nw = nc = int(30 * fs)
    for hours in (1.0, 4.0):
        n = int(hours * 3600 * fs)
        acc = 1e-3 * rng.standard_normal((n, 3)) + [0, 0, G]
        gyr = 1e-4 * rng.standard_normal((n, 3))
        t0 = best_of(3, lambda acc=acc: reference_accel_only(acc, fs, nw, nc, nw))
        t1 = best_of(5, lambda acc=acc: ar.drift.measure(acc, None, fs, mode="accel"))
        t2 = best_of(3, lambda acc=acc, gyr=gyr: ar.drift.measure(acc, gyr, fs))
        print(
            f"N={n} ({hours:g} h at {fs:g} Hz) accel-only speedup={t0 / t1:.1f}x "
            f"strapdown/numpy-accel-only={t2 / t0:.2f} (numpy {t0 * 1e3:.0f} ms, rust {t1 * 1e3:.0f} ms, "
            f"strapdown {t2 * 1e3:.0f} ms)"
        )


if __name__ == "__main__":
    main()
