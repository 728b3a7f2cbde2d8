"""The resonance's dead-reckoning drift (docs/theory.md §6.4) against a numpy Monte Carlo.

The generator is independent of the law and of ``allanrs.simulate``: the exact discrete recursion
of the oscillator state (x, x') from ``scipy.linalg.expm`` of its drift matrix, its stationary
covariance from the continuous Lyapunov equation.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.linalg import cholesky, expm, solve_continuous_lyapunov

import allanrs as ar
from allanrs.cli.stages import drift_budget
from allanrs.exceptions import AllanError

G = 9.80665
SIGMA, F0, Q = 2e-3, 1.3, 5.0
GYRO = {"resonance_sigma": SIGMA, "resonance_frequency": F0, "resonance_q": Q}


def _resonance_runs(rng: np.random.Generator, runs: int, n: int, dt: float) -> np.ndarray:
    """(n, runs) samples, spacing ``dt``, of stationary x'' + (ω0/Q) x' + ω0² x = w, std SIGMA."""
    w0 = 2 * math.pi * F0
    a = np.array([[0.0, 1.0], [-(w0**2), -w0 / Q]])
    p = solve_continuous_lyapunov(a, -np.diag([0.0, 1.0]))
    p *= SIGMA**2 / p[0, 0]
    phi = expm(a * dt)
    chol = cholesky(p - phi @ p @ phi.T, lower=True)
    z = cholesky(p, lower=True) @ rng.standard_normal((2, runs))
    out = np.empty((n, runs))
    for i in range(n):
        out[i] = z[0]
        z = phi @ z + chol @ rng.standard_normal((2, runs))
    return out


def _weights(k: int, t: float, tc: float, dt: float, n_cal: int, n: int) -> np.ndarray:
    """Exact cell integrals of the calibrated kernel h (docs/theory.md §6.1) on the sample grid:
    n_cal cells of the calibration, then the window; each sample stands for its cell's midpoint."""
    w = np.zeros(n)
    w[:n_cal] = -(t**k) / (math.factorial(k) * tc) * dt
    m = round(t / dt)
    lo = np.arange(m) * dt
    w[n_cal : n_cal + m] = ((t - lo) ** k - np.maximum(t - lo - dt, 0.0) ** k) / math.factorial(k)
    return w


def test_a_resonance_gets_a_budget_entry_in_every_channel() -> None:
    t = [0.1, 1.0, 30.0]
    with_r = ar.drift.predict({"white": 1e-4}, {"white": 2e-5, **GYRO}, t=t)
    without = ar.drift.predict({"white": 1e-4}, {"white": 2e-5}, t=t)
    for ch in ("attitude", "velocity", "position"):
        terms = getattr(with_r, f"{ch}_terms")
        assert "gyro_resonance" in terms and np.all(terms["gyro_resonance"] > 0)
        np.testing.assert_allclose(
            getattr(with_r, ch) ** 2, getattr(without, ch) ** 2 + terms["gyro_resonance"], rtol=1e-12
        )
    # the CLI's budget line counts it and no longer leaves it out
    axes = [
        SimpleNamespace(axis="accel_x", final=SimpleNamespace(params={"white": 1e-4})),
        SimpleNamespace(axis="gyro_y", final=SimpleNamespace(params={"white": 2e-5, **GYRO})),
    ]
    line = drift_budget(axes)  # type: ignore[arg-type]
    assert line is not None and "no drift law" not in line and "left out" not in line
    assert line.startswith(ar.drift.budget(ar.drift.predict({"white": 1e-4}, {"white": 2e-5, **GYRO})))
    plain = [axes[0], SimpleNamespace(axis="gyro_y", final=SimpleNamespace(params={"white": 2e-5}))]
    assert line != drift_budget(plain)  # type: ignore[arg-type]


def test_bad_resonance_parameters_are_errors() -> None:
    with pytest.raises(AllanError, match="needs 'resonance_frequency' > 0"):
        ar.drift.predict({"resonance_sigma": 1e-3, "resonance_q": 3.0})
    with pytest.raises(AllanError, match=r"needs \"resonance_q\" > 0.5"):
        ar.drift.predict({"resonance_sigma": 1e-3, "resonance_frequency": 2.0, "resonance_q": 0.5})


def test_resonance_drift_matches_a_monte_carlo_of_the_integrated_oscillator() -> None:
    # gyro only: tilt = e_1, velocity = g e_2, position = g e_3, calibrated over tc before each run.
    # 4000 runs: the variance estimate has sd law·√(2/runs) = 2.2 %; the midpoint discretisation
    # error is O((ω0 dt)²/24) < 1e-4.
    runs, dt, tc = 4000, 0.005, 4.0
    times = (0.1, 1.0, 3.0)
    n_cal = round(tc / dt)
    n = n_cal + round(max(times) / dt)
    x = _resonance_runs(np.random.default_rng(20240615), runs, n, dt)
    pred = ar.drift.predict({}, GYRO, t=list(times), calibration=tc)
    zs = []
    for ch, k, scale in (("attitude", 1, 1.0), ("velocity", 2, G * G), ("position", 3, G * G)):
        law = getattr(pred, f"{ch}_terms")["gyro_resonance"] / scale
        for i, t in enumerate(times):
            e = _weights(k, t, tc, dt, n_cal, n) @ x
            mc = float(np.mean(e**2))
            z = (mc - law[i]) / (law[i] * math.sqrt(2 / runs))
            zs.append(z)
            assert abs(z) < 4, f"k={k} t={t}: MC {mc:.4e} vs law {law[i]:.4e} (z = {z:.2f})"
    print("resonance drift MC z-scores:", " ".join(f"{z:+.2f}" for z in zs))
