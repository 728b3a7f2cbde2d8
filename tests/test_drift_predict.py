"""Drift prediction against the seed paper's numbers and independent closed forms (docs/theory.md §6)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.special import sici

import allanrs as ar

G = 9.80665
T = np.array([0.5, 1.0, 7.0, 30.0, 120.0])


def test_seed_equations_9_10_11() -> None:
    # Seed paper: sigma0 = 0.0103 m/s^2 at 1 kHz; eq. 9: 0.00178 m/s at 30 s; eq. 10-11: 7 s.
    w = ar.drift.white(0.0103, 1000.0, [7.0, 30.0])
    assert round(float(w.velocity[1]), 5) == 0.00178
    assert round(float(w.velocity[0]), 5) == 0.00086
    assert round(float(w.position[0]), 4) == 0.0035
    # the same numbers through the noise-model route (N = sigma0/sqrt(fs)), no calibration
    p = ar.drift.predict({"white": 0.0103 / math.sqrt(1000.0)}, t=[7.0, 30.0], bias="uncalibrated")
    np.testing.assert_allclose(p.velocity, w.velocity, rtol=1e-12)
    np.testing.assert_allclose(p.position, w.position, rtol=1e-12)
    assert "WhiteDrift" in repr(w) and json.dumps(w.to_dict())


def test_seed_measured_excess_factors() -> None:
    # Table 5 of the seed: sigma_vel(7 s) = 0.012 m/s is "about 14 times" eq. 10.
    # Table 5: sigma_pos = 0.091 (x), 0.053 (y) m, "about 15 to 26 times" eq. 11.
    w = ar.drift.white(0.0103, 1000.0, 7.0)
    assert 13.5 < 0.012 / float(w.velocity[0]) < 14.5
    assert 14.5 < 0.053 / float(w.position[0]) < 16
    assert 25 < 0.091 / float(w.position[0]) < 27


@pytest.mark.parametrize(
    ("params", "vel", "pos"),
    [
        # docs/theory.md §6.2 (one axis, no calibration)
        ({"white": 2e-3}, lambda t: 2e-3 * t**0.5, lambda t: 2e-3 * t**1.5 / math.sqrt(3)),
        ({"rrw": 3e-5}, lambda t: 3e-5 * t**1.5 / math.sqrt(3), lambda t: 3e-5 * t**2.5 / math.sqrt(20)),
        ({"ramp": 1e-6}, lambda t: 1e-6 * t**2 / 2, lambda t: 1e-6 * t**3 / 6),
    ],
)
def test_accelerometer_rows_uncalibrated(params, vel, pos) -> None:
    p = ar.drift.predict(params, t=T, bias="uncalibrated")
    np.testing.assert_allclose(p.velocity, vel(T), rtol=1e-12)
    np.testing.assert_allclose(p.position, pos(T), rtol=1e-12)


def test_constant_bias_and_gauss_markov_rows_uncalibrated() -> None:
    b = 0.01
    p = ar.drift.predict({}, t=T, bias="uncalibrated", accel_bias=b)
    np.testing.assert_allclose(p.velocity, b * T, rtol=1e-12)
    np.testing.assert_allclose(p.position, b * T**2 / 2, rtol=1e-12)
    s, tc = 2e-3, 40.0  # docs/theory.md §6.2 GM rows, typed from the table
    v2 = 2 * s**2 * tc * (T - tc * (1 - np.exp(-T / tc)))
    p2 = (s**2 * tc / 3) * (2 * T**3 - 3 * tc * T**2 + 6 * tc**3 - 6 * tc**2 * (tc + T) * np.exp(-T / tc))
    q = ar.drift.predict({"gauss_markov_sigma": s, "gauss_markov_tau": tc}, t=T, bias="uncalibrated")
    np.testing.assert_allclose(q.velocity**2, v2, rtol=1e-9)
    np.testing.assert_allclose(q.position**2, p2, rtol=1e-7)


@pytest.mark.parametrize(
    ("params", "tilt", "vel", "pos"),
    [
        # docs/theory.md §6.3 (gyro through tilt, no calibration)
        (
            {"white": 2e-4},
            lambda t: 2e-4 * t**0.5,
            lambda t: G * 2e-4 * t**1.5 / math.sqrt(3),
            lambda t: G * 2e-4 * t**2.5 / math.sqrt(20),
        ),
        (
            {"rrw": 1e-5},
            lambda t: 1e-5 * t**1.5 / math.sqrt(3),
            lambda t: G * 1e-5 * t**2.5 / math.sqrt(20),
            lambda t: G * 1e-5 * t**3.5 / math.sqrt(252),
        ),
    ],
)
def test_gyro_rows_uncalibrated(params, tilt, vel, pos) -> None:
    p = ar.drift.predict({}, params, t=T, bias="uncalibrated")
    np.testing.assert_allclose(p.attitude, tilt(T), rtol=1e-12)
    np.testing.assert_allclose(p.velocity, vel(T), rtol=1e-12)
    np.testing.assert_allclose(p.position, pos(T), rtol=1e-12)
    b = ar.drift.predict({}, {}, t=T, bias="uncalibrated", gyro_bias=1e-4)
    np.testing.assert_allclose(b.velocity, G * 1e-4 * T**2 / 2, rtol=1e-12)
    np.testing.assert_allclose(b.position, G * 1e-4 * T**3 / 6, rtol=1e-12)


def _avar_bi(b: float, tau: float, f0: float) -> float:
    # docs/theory.md §2.3, bias instability with cut-off f0
    x = math.pi * f0 * tau
    ci2, ci4 = sici(2 * x)[1], sici(4 * x)[1]
    return (2 * b**2 / math.pi) * (
        math.log(2) - math.sin(x) ** 3 / (2 * x**2) * (math.sin(x) + 4 * x * math.cos(x)) + ci2 - ci4
    )


def _avar_gm(q: float, tc: float, tau: float) -> float:
    # docs/theory.md §2.3, Gauss-Markov with driving intensity q (sigma^2 = q^2 Tc/2)
    return (
        (q * tc) ** 2 / tau * (1 - tc / (2 * tau) * (3 - 4 * math.exp(-tau / tc) + math.exp(-2 * tau / tc)))
    )


def _avar_resonance(sigma: float, f0: float, q: float, tau: float) -> float:
    # AVAR = (4 V(tau) - V(2 tau)) / (2 tau^2), V(t) = 2 int_0^t (t - u) R(u) du, by quadrature of
    # the autocovariance written out (docs/theory.md §2.3)
    w0 = 2 * math.pi * f0
    a = w0 / (2 * q)
    b = math.sqrt(w0 * w0 - a * a)

    def v(t: float) -> float:
        def f(u: float) -> float:
            return (t - u) * math.exp(-a * u) * (math.cos(b * u) + a / b * math.sin(b * u))

        return 2 * sigma**2 * quad(f, 0.0, t, limit=2000, epsabs=0.0, epsrel=1e-12)[0]

    return (4 * v(tau) - v(2 * tau)) / (2 * tau**2)


@pytest.mark.parametrize(
    ("params", "avar"),
    [
        ({"white": 1e-3}, lambda t: 1e-6 / t),
        ({"rrw": 2e-5}, lambda t: 4e-10 * t / 3),
        ({"ramp": 1e-5}, lambda t: 1e-10 * t**2 / 2),
        ({"quantization": 1e-4}, lambda t: 3e-8 / t**2),
        ({"flicker": 1e-4}, lambda t: _avar_bi(1e-4, t, 1e9)),
        (
            {"gauss_markov_sigma": 1e-3, "gauss_markov_tau": 20.0},
            lambda t: _avar_gm(1e-3 * math.sqrt(2 / 20.0), 20.0, t),
        ),
        (
            {"sinusoid_amplitude": 1e-3, "sinusoid_frequency": 0.037},
            lambda t: 1e-6 * math.sin(math.pi * 0.037 * t) ** 4 / (math.pi * 0.037 * t) ** 2,
        ),
        (
            {"resonance_sigma": 1e-3, "resonance_frequency": 0.37, "resonance_q": 4.0},
            lambda t: _avar_resonance(1e-3, 0.37, 4.0, t),
        ),
    ],
)
def test_calibrated_equals_sqrt2_t_adev_when_calibration_equals_horizon(params, avar) -> None:
    # docs/theory.md §6.4: bias from the mean of the preceding t, then t of integration:
    # sigma(t) = sqrt(2) t ADEV(t) for any noise with stationary increments (AVAR definition).
    for t in (0.3, 3.0, 30.0, 300.0):
        expect = math.sqrt(2 * avar(t)) * t
        accel = ar.drift.predict(params, t=[t], calibration=t)
        assert float(accel.velocity[0]) == pytest.approx(expect, rel=2e-3)
        gyro = ar.drift.predict({}, params, t=[t], calibration=t)
        assert float(gyro.attitude[0]) == pytest.approx(expect, rel=2e-3)


def test_calibration_doubles_white_variance_at_the_calibration_length() -> None:
    p = ar.drift.predict({"white": 1e-3}, t=[30.0], calibration=30.0)
    assert float(p.velocity[0]) == pytest.approx(math.sqrt(2) * 1e-3 * math.sqrt(30.0), rel=1e-12)
    # calibrated constant bias disappears, uncalibrated one grows as b t
    assert "accel_bias" in p.velocity_terms  # = calibration error of the white noise
    assert not ar.drift.predict({}, t=[1.0]).velocity_terms


def test_time_to_inverts_the_prediction() -> None:
    p = ar.drift.predict({"white": 0.0103 / math.sqrt(1000.0)}, t=[1.0], bias="uncalibrated")
    assert p.time_to(velocity=0.0017840) == pytest.approx(30.0, rel=1e-3)
    assert p.time_to(position=0.0034828) == pytest.approx(7.0, rel=1e-3)
    assert p.time_to(velocity=0.0017840, k_sigma=2) == pytest.approx(7.5, rel=1e-3)
    assert p.time_to(velocity=1e9) == math.inf
    assert p.time_to(velocity=1e-9, position=0.0034828) < 1e-6 * 2


def test_budget_repr_and_to_dict() -> None:
    p = ar.drift.predict({"white": 3.3e-4, "rrw": 1e-4}, {"white": 2e-4})
    line = ar.drift.budget(p)
    assert line.startswith("dead-reckoning budget (1σ per axis, calibrated 30 s): 1 m after ")
    t1 = p.time_to(position=1.0)
    assert f"{t1:.3g} s" in line
    r = repr(p)
    for tt in ("1 ", "10 ", "30 ", "60 ", "300 "):
        assert f"\n{tt.rstrip():>7} " in r
    assert "gyro_white" in r
    d = json.loads(json.dumps(p.to_dict()))
    assert d["velocity_terms_m_s"]["gyro_white"][0] > 0


class _FittedModel:
    """Stand-in for a fitted model: ``.terms`` and ``.params`` (SI)."""

    def __init__(self) -> None:
        self.terms = ["white", "rrw"]
        self.params = {"white": 1e-3, "rrw": 2e-5}


def test_model_object_and_mapping_are_equivalent() -> None:
    a = ar.drift.predict(_FittedModel(), _FittedModel(), t=T)
    b = ar.drift.predict(dict(_FittedModel().params), dict(_FittedModel().params), t=T)
    np.testing.assert_array_equal(a.velocity, b.velocity)
    np.testing.assert_array_equal(a.at(T).position, b.position)
