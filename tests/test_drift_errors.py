"""Bad input to the drift functions: one table, each case an AllanError naming the problem."""

from __future__ import annotations

import numpy as np
import pytest

import allanrs as ar
from allanrs import _core

G = 9.80665
RNG = np.random.default_rng(0)
ACC = 1e-3 * RNG.standard_normal((1000, 3)) + [0, 0, G]
GYR = 1e-4 * RNG.standard_normal((1000, 3))
NAN_ACC = ACC.copy()
NAN_ACC[17, 1] = np.nan
INF_GYR = GYR.copy()
INF_GYR[3, 2] = np.inf
PRED = ar.drift.predict({"white": 1e-3}, t=[1.0])


def _core_windows(gyro=None, accel=ACC, **kw):
    """The raw binding with valid defaults, overridden per case."""
    args = {"n_window": 5, "n_calibration": 2, "stride": 1, "gravity": G, "mode": "accel", "outputs": [1]}
    return _core.strapdown_windows(gyro, accel, 100.0, **{**args, **kw})


def _measure(**kw):
    args = {"accel": ACC, "gyro": GYR, "fs": 100.0, "window": 5.0, "calibration": 2.0}
    args.update(kw)
    return lambda: ar.drift.measure(args.pop("accel"), args.pop("gyro"), args.pop("fs"), **args)


CASES = [
    (
        "window+calibration too long",
        _measure(window=8.0, calibration=3.0),
        r"`window` \+ `calibration` = 11 s",
    ),
    ("mismatched lengths", _measure(gyro=GYR[:999]), "same number of samples, got 999 and 1000"),
    ("non-finite accel", _measure(accel=NAN_ACC), "`accel` contains 1 non-finite value.*sample 17, axis 1"),
    ("non-finite gyro", _measure(gyro=INF_GYR), "`gyro` contains 1 non-finite value.*sample 3, axis 2"),
    ("wrong shape", _measure(accel=ACC[:, :2]), r"`accel` must have shape \(N, 3\)"),
    ("zero rate", _measure(fs=0.0), "`fs` must be a finite sample rate > 0 Hz, got 0.0"),
    ("nan rate", _measure(fs=float("nan")), "`fs` must be a finite sample rate"),
    ("negative window", _measure(window=-1.0), "`window` must be a finite number > 0 s, got -1.0"),
    ("zero calibration", _measure(calibration=0.0), "`calibration` must be a finite number > 0 s, got 0.0"),
    ("bad mode", _measure(mode="ekf"), "`mode` must be 'strapdown' or 'accel', got 'ekf'"),
    ("strapdown without gyro", _measure(gyro=None), "`gyro` is required for mode='strapdown'"),
    ("confidence", _measure(confidence=1.5), r"`confidence` must lie in \(0, 1\), got 1.5"),
    (
        "t <= 0",
        lambda: ar.drift.predict({"white": 1e-3}, t=[1.0, 0.0]),
        "`t` must be finite times > 0 s, got 0.0",
    ),
    (
        "t negative",
        lambda: ar.drift.predict({"white": 1e-3}, t=-3.0),
        "`t` must be finite times > 0 s, got -3.0",
    ),
    (
        "t nan",
        lambda: ar.drift.predict({"white": 1e-3}, t=[np.nan]),
        "`t` must be finite times > 0 s, got nan",
    ),
    ("t empty", lambda: ar.drift.predict({"white": 1e-3}, t=[]), "`t` is empty"),
    (
        "unknown term",
        lambda: ar.drift.predict({"whit": 1e-3}),
        "unknown noise term 'whit'; allowed: quantization",
    ),
    (
        "negative term",
        lambda: ar.drift.predict({"rrw": -1.0}),
        "noise term 'rrw' must be finite and >= 0, got -1.0",
    ),
    ("not a model", lambda: ar.drift.predict(3.0), "must have `.params` or be a mapping"),
    (
        "sinusoid without frequency",
        lambda: ar.drift.predict({"sinusoid_amplitude": 1.0}),
        "'sinusoid_amplitude' needs 'sinusoid_frequency' > 0",
    ),
    ("bad bias", lambda: ar.drift.predict({}, bias="known"), "`bias` must be 'calibrated' or 'uncalibrated'"),
    (
        "calibration <= 0",
        lambda: ar.drift.predict({}, calibration=0.0),
        "`calibration` must be a finite number > 0 s",
    ),
    ("gravity", lambda: ar.drift.predict({}, g=-9.8), "`g` must be a finite number > 0 m/s"),
    (
        "white sigma0",
        lambda: ar.drift.white(-1.0, 100.0, 1.0),
        "`sigma0` must be a finite standard deviation >= 0",
    ),
    ("white t <= 0", lambda: ar.drift.white(1.0, 100.0, [0.0]), "`t` must be finite times > 0 s"),
    ("white fs", lambda: ar.drift.white(1.0, 0.0, 1.0), "`fs` must be a finite sample rate > 0 Hz, got 0.0"),
    (
        "time_to without limit",
        lambda: PRED.time_to(),
        "needs at least one of velocity=, position=, attitude=",
    ),
    ("time_to negative", lambda: PRED.time_to(position=-1.0), "`position` must be a finite number > 0"),
    ("compare types", lambda: ar.drift.compare(PRED, PRED), "`measurement` must be a DriftMeasurement"),
    ("plot nothing", lambda: ar.plot.drift(None, None), "needs a prediction, a measurement or both"),
    (
        "core: output index",
        lambda: _core_windows(GYR, mode="strapdown", outputs=[6]),
        r"`outputs` sample counts must lie in \[1, 5\], got 6",
    ),
    (
        "core: too long",
        lambda: _core_windows(n_window=999),
        "`window` \\+ calibration = 1001 samples must not exceed the recording \\(1000 samples\\)",
    ),
    (
        "core: Fortran order",
        lambda: _core_windows(accel=np.asfortranarray(ACC)),
        "`accel` must be a C-contiguous",
    ),
    (
        "core: mode",
        lambda: _core_windows(mode="x"),
        "`mode` must be 'strapdown' or 'accel'",
    ),
    (
        "core: non-finite",
        lambda: _core_windows(accel=np.ascontiguousarray(NAN_ACC)),
        "1 non-finite value.*sample index 17 of axis 4",
    ),
]


@pytest.mark.parametrize(("case", "call", "match"), CASES, ids=[c[0] for c in CASES])
def test_bad_input_raises_allan_error(case, call, match) -> None:
    with pytest.raises(ar.AllanError, match=match):
        call()
