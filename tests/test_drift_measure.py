"""Measured drift: the Rust strapdown windows against a numpy reference and the closed forms."""

from __future__ import annotations

import functools
import json
import math

import numpy as np
import pytest

import allanrs as ar
from drift_fixtures import G, recording, reference_accel_only

FS = 100.0


def test_accel_only_mode_equals_numpy_reference() -> None:
    rng = np.random.default_rng(11)
    acc = 0.01 * rng.standard_normal((5000, 3)) + [0.3, -0.2, G]
    m = ar.drift.measure(acc, None, FS, window=7.0, calibration=3.0, stride=2.5, mode="accel", n_times=50)
    vel, pos = reference_accel_only(acc, FS, 700, 300, 250)
    idx = np.round(m.t * FS).astype(int) - 1
    assert m.n_windows == vel.shape[0] == len(range(300, 5000 - 700 + 1, 250))
    np.testing.assert_allclose(m.runs["velocity"], vel[:, idx, :], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(m.runs["position"], pos[:, idx, :], rtol=1e-9, atol=1e-12)


def test_white_accel_matches_calibrated_law_and_exceeds_the_seed_formula() -> None:
    n_white = 3.3e-4
    acc, _ = recording(21, 2.0, FS, {"white": n_white})
    m = ar.drift.measure(acc, None, FS, window=30.0, calibration=30.0, mode="accel")
    t = m.t
    # closed form with the calibration error: N^2 (t + t^2/Tc) (docs/theory.md §6.4: doubles at t = Tc)
    law = n_white * np.sqrt(t + t**2 / 30.0)
    sel = t >= 0.1
    ratio = m.velocity[sel] / law[sel]
    assert np.all(np.abs(ratio - 1) < 5 / math.sqrt(2 * 2 * m.n_eff)), ratio.min()
    seed = ar.drift.white(n_white * math.sqrt(FS), FS, t).velocity
    assert m.velocity[-1] / seed[-1] == pytest.approx(math.sqrt(2), rel=0.1)
    # vertical channel sees the same accel law (no tilt coupling at first order)
    assert m.velocity_xyz[-1, 2] / law[-1] == pytest.approx(1.0, rel=0.15)


def test_gyro_white_through_tilt_matches_theory() -> None:
    n_g = 3e-5
    acc, gyr = recording(22, 2.0, FS, {"white": 1e-5}, {"white": n_g})
    m = ar.drift.measure(acc, gyr, FS, window=30.0, calibration=30.0)
    t = m.t
    tilt = n_g * np.sqrt(t + t**2 / 30.0)  # k = 1 calibrated
    vel = G * n_g * np.sqrt(t**3 / 3 + t**4 / (4 * 30.0))  # docs/theory.md §6.3 + calibration term
    sel = t >= 1.0
    band = 5 / math.sqrt(2 * 2 * m.n_eff)
    assert np.all(np.abs(m.attitude[sel] / tilt[sel] - 1) < band)
    assert np.all(np.abs(m.velocity[sel] / vel[sel] - 1) < band)
    assert m.attitude_xyz[-1, 2] / tilt[-1] == pytest.approx(1.0, rel=0.15)  # heading drifts too


FULL_ACCEL = {"white": 3.3e-4, "flicker": 1e-4, "rrw": 2e-5, "ramp": 2e-7}
FULL_GYRO = {"white": 5e-5, "flicker": 1e-5, "rrw": 1e-6}


def _predicts_within_20_percent(acc, gyr, accel_model, gyro_model):
    """Measure 30 s windows (30 s calibration) of ``acc``, ``gyr`` and predict them from the
    models: every channel's spread agrees within 20 % from 1 s on. Returns (measurement, prediction)."""
    m = ar.drift.measure(acc, gyr, FS, window=30.0, calibration=30.0)
    p = ar.drift.predict(accel_model, gyro_model, t=m.t)
    sel = m.t >= 1.0
    for ch in ("attitude", "velocity", "position"):
        r = getattr(m, ch)[sel] / getattr(p, ch)[sel]
        assert np.all(np.abs(r - 1) < 0.2), (ch, r.min(), r.max())
    return m, p


@pytest.mark.parametrize("seed", [1, 2])
def test_true_parameters_predict_the_measured_spread_within_20_percent(seed: int) -> None:
    # The TRUE parameters of the synthetic recording stand in for a fitted model.
    acc, gyr = recording(seed, 3.0, FS, FULL_ACCEL, FULL_GYRO)
    m, p = _predicts_within_20_percent(acc, gyr, FULL_ACCEL, FULL_GYRO)
    assert ar.drift.compare(p, m).verdict == "prediction agrees with the measurement"


def test_measurement_result_object() -> None:
    acc, gyr = recording(23, 0.2, FS, {"white": 3e-4}, {"white": 1e-5})
    m = ar.drift.measure(acc, gyr, FS, window=10.0, calibration=5.0, stride=5.0)
    assert m.n_windows == len(range(500, acc.shape[0] - 1000 + 1, 500))
    assert m.n_eff == pytest.approx(m.n_windows * 5 / 15)
    assert np.all(m.velocity_low < m.velocity) and np.all(m.velocity < m.velocity_high)
    assert m.t[0] == pytest.approx(0.01) and m.t[-1] == pytest.approx(10.0)
    assert m.runs["position"].shape == (m.n_windows, m.t.size, 3)
    assert "DriftMeasurement(mode='strapdown'" in repr(m)
    json.dumps(m.to_dict())
    again = ar.drift.measure(acc, gyr, FS, window=10.0, calibration=5.0, stride=5.0)
    np.testing.assert_array_equal(again.runs["position"], m.runs["position"])  # thread-count independent


@functools.cache
def _mixed_accel() -> np.ndarray:
    return recording(31, 3.0, FS, {"white": 3.3e-4, "flicker": 1e-4, "rrw": 2e-5})[0]


@pytest.mark.parametrize("tau", [0.5, 2.0, 10.0, 30.0])
def test_measured_drift_equals_sqrt2_tau_adev_when_calibration_equals_window(tau: float) -> None:
    # docs/theory.md §6.4, model-free: v(tau) = tau (mean of the window - mean of the calibration), so
    # RMS(tau) = sqrt(2) tau ADEV(tau) for any noise mix; ADEV from the foundation kernel.
    acc = _mixed_accel()
    m = ar.drift.measure(acc, None, FS, window=tau, calibration=tau, mode="accel", n_times=5)
    avar = ar.adev(acc[:, :2], FS, taus=[tau]).avar.mean()
    ratio = m.velocity[-1] / (math.sqrt(2) * tau * math.sqrt(avar))
    assert abs(ratio - 1) < 4 / math.sqrt(2 * m.n_windows), ratio


def test_per_axis_intervals_are_wider_than_the_pooled_ones() -> None:
    acc, gyr = recording(24, 0.5, FS, {"white": 3e-4}, {"white": 1e-5})
    m = ar.drift.measure(acc, gyr, FS, window=10.0, calibration=10.0)
    for ch in ("attitude", "velocity", "position"):
        xyz, lo, hi = (getattr(m, f"{ch}_xyz{s}") for s in ("", "_low", "_high"))
        assert np.all(lo < xyz) and np.all(xyz < hi)
        assert np.all((hi / xyz)[:, 0] > getattr(m, f"{ch}_high") / getattr(m, ch))


def test_fitted_model_predicts_the_measured_spread_within_20_percent() -> None:
    # The same target with models fitted by allanrs.fit (model.params in SI).
    fit = ar.fit
    acc, gyr = recording(1, 3.0, FS, FULL_ACCEL, FULL_GYRO)
    terms = ["white", "flicker", "rrw", "ramp"]
    acc_model = fit(ar.adev(acc[:, 0], FS), terms=terms)
    gyr_model = fit(ar.adev(gyr[:, 1], FS), terms=terms)
    _predicts_within_20_percent(acc, gyr, acc_model, gyr_model)
