"""How imu.yaml turns three per-axis fits into one Kalibr random walk: error over many seeds.

The truth of ``bench_cli.py`` (white + rate random walk, no flicker, the same on the three axes
of each sensor), simulated in memory for ``--seeds`` seeds of ``--duration`` s at ``--fs`` Hz, run
through the same per-axis analysis as ``allanrs-cli analyze`` (fit white+flicker+rrw → compare →
suggest). Rules compared per sensor:

* ``rms of final K`` — the rule before: K of each axis's final (diagnosed) model, rms over axes;
* ``mean`` / ``median`` / ``max`` of the same per-axis K (``max``: allan_variance_ros);
* ``pooled fit, IC-selected`` — the imu.yaml rule on one fit to the axis-mean AVAR (K² enters
  the AVAR linearly, so this estimates the rms directly; the curve has three times the EDF, but the
  fit and the ΔIC treat it as one axis, so it understates the evidence for flicker ~3×);
* ``rms, IC-selected (imu.yaml)`` — the rule now: :func:`allanrs.analysis.kalibr`, which reads
  N, K from the final model without a flicker term the data do not support;
* ``rms of white+rrw fits`` — reference: the true model forced on every axis.

Prints bias, standard deviation, RMSE and the 90th percentile of the relative error.

    .venv/bin/python benches/bench_kalibr_rule.py [--seeds 10] [--duration 3600] [--fs 1000]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import cast

import numpy as np

import allanrs as ar
from allanrs import analysis

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_cli import TRUTH

AXES = ["gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z"]
UNITS = ["rad/s"] * 3 + ["m/s^2"] * 3
SENSORS = {"gyroscope": slice(0, 3), "accelerometer": slice(3, 6)}


def one_seed(seed: int, duration: float, fs: float) -> dict[str, dict[str, float]]:
    """K per rule and sensor for one simulated six-axis recording."""
    cols = []
    for j, unit in enumerate(UNITS):
        sensor = "gyroscope" if unit == "rad/s" else "accelerometer"
        truth = {"white": TRUTH[f"{sensor}_noise_density"], "rrw": TRUTH[f"{sensor}_random_walk"]}
        cols.append(ar.simulate(truth, fs, duration, seed=1000 * seed + j))
    res = ar.adev(np.column_stack(cols), fs, axes=AXES, units=UNITS)
    axes = analysis.analyze_axes(res)
    kal = analysis.kalibr(axes, res)
    final_k = np.array([a.final.params.get("rrw", 0.0) for a in axes])
    forced = np.array(
        [cast(ar.NoiseModel, ar.fit(res.axis(a), terms=["white", "rrw"])).params["rrw"] for a in AXES]
    )
    out: dict[str, dict[str, float]] = {}
    for sensor, sl in SENSORS.items():
        k = final_k[sl]
        avar = res.avar_2d[:, sl].mean(axis=1)
        pooled_res = ar.AllanResult.from_arrays(
            res.tau, np.sqrt(avar), res.n_pairs, fs, axes=[sensor], units=[UNITS[sl.start]]
        )
        pooled = analysis.kalibr(analysis.analyze_axes(pooled_res), pooled_res)
        out[sensor] = {
            "rms of final K (before)": float(np.sqrt(np.mean(k**2))),
            "mean of final K": float(np.mean(k)),
            "median of final K": float(np.median(k)),
            "max of final K": float(np.max(k)),
            "pooled fit, IC-selected": float(pooled["axes"][sensor]["K"]),
            "rms, IC-selected (imu.yaml)": float(kal[f"{sensor}_random_walk"]),
            "rms of white+rrw fits (ref.)": float(np.sqrt(np.mean(forced[sl] ** 2))),
        }
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--first-seed", type=int, default=0)
    ap.add_argument("--duration", type=float, default=3600.0)
    ap.add_argument("--fs", type=float, default=1000.0)
    args = ap.parse_args()
    runs = [one_seed(s, args.duration, args.fs) for s in range(args.first_seed, args.first_seed + args.seeds)]
    print(
        f"{args.seeds} seeds of {args.duration:g} s at {args.fs:g} Hz, white + rrw (bench_cli truth), "
        "relative error of the Kalibr random walk:"
    )
    for sensor in SENSORS:
        truth = TRUTH[f"{sensor}_random_walk"]
        print(f"\n{sensor}_random_walk (truth {truth:g})")
        print(f"  {'rule':30s} {'bias':>7s} {'sd':>6s} {'rmse':>6s} {'p90 |err|':>9s}")
        for rule in runs[0][sensor]:
            e = 100 * (np.array([r[sensor][rule] for r in runs]) / truth - 1)
            print(
                f"  {rule:30s} {e.mean():+6.1f}% {e.std(ddof=1):5.1f}% {np.sqrt(np.mean(e**2)):5.1f}% "
                f"{np.percentile(np.abs(e), 90):8.1f}%"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
