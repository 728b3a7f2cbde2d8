"""The fit stage of ``allanrs-cli analyze`` (fit → compare → suggest → add, every axis:
:func:`allanrs.analysis.analyze_axes`, as ``stage_fit`` runs it) on short recordings.

Recordings: the real PX4 logs of ../shared/data (pyulog ``sample.ulg``, ``sample_log_small.ulg``,
``sample_appended_multiple.ulg``, roboto ``test.ulg``; skipped with a note when absent), read and
reduced to an ADEV the way ``analyze`` does; and six-axis synthetic ones of 10 s, 1 min and
10 min at 100 and 1000 Hz with white + flicker + rrw, plus cases with a sinusoid and a
Gauss-Markov term (so the nonlinear search of f0 / Tc runs).

Baseline, measured in the same run on the same data: one ``allanrs.adev`` pass (the stage
before). Prints the fit-stage seconds (wall, best of ``--repeat``; and the mean CPU seconds of
this process per run, all threads — on the 2 shared cores of the dev machine other jobs' load
inflates the wall time but not this), the ratio to the baseline and the target check (≤ 0.5 s
wall for a recording under 10 min, on the whole fit stage).

    .venv/bin/python benches/bench_fit_short.py [--repeat 1] [--only NAME]
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import allanrs as ar
from allanrs import analysis, cli
from allanrs.cli import stages

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import best_of, machine

TARGET_S = 0.5
SHARED = Path(os.environ.get("ALLANRS_SHARED", Path(__file__).resolve().parents[2] / "shared")) / "data"
LOGS = [
    "pyulog/sample_log_small.ulg",
    "pyulog/sample.ulg",
    "pyulog/sample_appended_multiple.ulg",
    "roboto_px4_test_ulog/test.ulg",
]
AXES = ["gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z"]
UNITS = ["rad/s"] * 3 + ["m/s^2"] * 3
LINEAR = {"white": 1e-3, "flicker": 2e-5, "rrw": 2e-6}
EXTRA = {
    "sinusoid": {**LINEAR, "sinusoid": (3e-3, 2.0)},
    "gauss_markov": {**LINEAR, "gauss_markov": (5e-4, 3.0)},
}


def recordings() -> Iterator[tuple[str, Callable[[], tuple[ar.AllanResult, Any]] | None, str]]:
    """(name, builder of its ADEV or None, note)."""
    for rel in LOGS:
        path = SHARED / rel
        if not path.is_file():
            yield rel, None, f"absent ({path})"
            continue

        def real(path: Path = path) -> tuple[ar.AllanResult, Any]:
            # The whole record, as the fit stage sees it with the still check off (some of these
            # logs move at their start; the fit's cost does not depend on that).
            args = cli.build_parser().parse_args(["analyze", str(path), "-q", "--still", "off"])
            a = stages.stage_read_and_adev(args)
            return a.result, a.spectra

        yield rel, real, ""
    for duration in (10.0, 60.0, 600.0):
        for fs in (100.0, 1000.0):
            for kind, truth in [("white+flicker+rrw", LINEAR), *EXTRA.items()]:
                if kind != "white+flicker+rrw" and fs != 100.0:
                    continue

                def synth(
                    truth: dict = truth, fs: float = fs, duration: float = duration
                ) -> tuple[ar.AllanResult, Any]:
                    x = ar.simulate(truth, fs=fs, duration=duration, seed=1, axes=AXES)
                    try:
                        sp = analysis.spectra.spectra(x, fs, AXES, UNITS)
                    except ar.AllanError:  # too short for a spectrum: analysed without one
                        sp = None
                    return ar.adev(x, fs, axes=AXES, units=UNITS), sp

                yield f"synthetic {duration:.0f} s @ {fs:.0f} Hz, {kind}", synth, ""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=1, help="best of this many runs")
    ap.add_argument("--only", default="", help="only recordings whose name contains this")
    args = ap.parse_args()
    print(f"machine: {machine()}; load average {os.getloadavg()[0]:.2f}")
    print(
        f"{'recording':52s} {'adev s':>8s} {'fit s':>8s} {'cpu s':>7s} {'fit/adev':>9s}  "
        f"target ≤ {TARGET_S} s"
    )
    for name, build, note in recordings():
        if args.only and args.only not in name:
            continue
        if build is None:
            print(f"{name:52s} skipped: {note}")
            continue
        t0 = time.perf_counter()
        res, sp = build()
        t_build = time.perf_counter() - t0
        samples_note = ""
        t_adev = t_build if name.endswith(".ulg") else None
        if t_adev is None:  # synthetic: time the adev pass alone on the same samples
            fs = res.fs
            x = ar.simulate(LINEAR, fs=fs, duration=res.n_samples / fs, seed=1, axes=AXES)
            t_adev = best_of(args.repeat, lambda x=x, fs=fs: ar.adev(x, fs, axes=AXES, units=UNITS))
        else:
            samples_note = " (read + adev)"
        try:
            c0 = time.process_time()
            # as stage_fit runs it: the spectrum's narrowband bumps found, then the diagnosis
            t_fit = best_of(
                args.repeat,
                lambda res=res, sp=sp: analysis.analyze_axes(
                    res, peaks_hz=sp.peaks_hz() if sp is not None else None
                ),
            )
            cpu = (time.process_time() - c0) / args.repeat
        except ar.AllanError as e:  # the behaviour before short records were handled
            print(f"{name:52s} {t_adev:8.3f}  aborted: {e}")
            continue
        ok = "ok" if t_fit <= TARGET_S else "MISSED"
        print(f"{name:52s} {t_adev:8.3f} {t_fit:8.3f} {cpu:7.3f} {t_fit / t_adev:9.1f}  {ok}{samples_note}")
    print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
