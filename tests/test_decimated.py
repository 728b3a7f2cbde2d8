"""Decimated white (issue #15, the sensor's sampling chain): white noise averaged by a decimation
filter inside the sensor and read as point samples, as the ADIS16405 does (819.2 Hz, two cascaded
8-sample averages, registers read at 100 Hz).

The generator here is numpy only, independent of allanrs's simulator and of the term's closed form:
white noise at 819.2 Hz, ``np.convolve`` with two 8-tap boxcars, the latest filtered value taken at
every 10 ms read (the internal clock does not divide the output one: 8.192 samples per read).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

import allanrs as ar

FS_IN, FS_OUT = 819.2, 100.0


def _adis_like(n_out: int, sd: float, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    ratio = FS_IN / FS_OUT
    w = rng.standard_normal(int(n_out * ratio) + 64)
    h = np.convolve(np.ones(8) / 8, np.ones(8) / 8)
    y = np.convolve(w, h)[: w.size]
    idx = np.floor(np.arange(n_out) * ratio).astype(int) + 20
    return sd * y[idx]


def _welch_level(x: np.ndarray) -> float:
    """√(S/2) of scipy's Welch estimate, mean over 0.5–5 Hz (flat there: the filter's response at
    5 Hz is 0.996 in power)."""
    f, s = signal.welch(x, fs=FS_OUT, nperseg=8192)
    return float(np.sqrt(np.mean(s[(f > 0.5) & (f < 5)]) / 2))


@pytest.mark.parametrize("seed", range(4))
def test_a_point_sampled_bartlett_sensor_is_named_and_its_density_is_right(seed: int) -> None:
    x = _adis_like(360_000, 0.01, seed)  # 1 h
    # the data show what the issue measured: lag-1 autocorrelation about +0.2
    r1 = np.corrcoef(x[:-1], x[1:])[0, 1]
    assert 0.15 < r1 < 0.3, r1
    res = ar.adev(x, FS_OUT)
    (a,) = ar.analysis.analyze_axes(res)
    assert a.added[:1] == ["decimated_white"], a.summary()
    assert a.final_comparison.consistent, a.summary()
    m = a.final
    # the filter: two 8-sample averages at 819.2 Hz span 16/819.2 = 19.5 ms
    assert abs(m.params["decimated_white_span"] / (16 / FS_IN) - 1) < 0.05, m
    assert m.params["decimated_white_interval"] == pytest.approx(1 / FS_OUT)
    level = _welch_level(x)
    n = m.white_level().density
    assert abs(n / level - 1) < 0.03, (n, level)
    assert "decimation filter" in a.steps[0].best.meaning
    assert m.kalibr()["noise_density"] == pytest.approx(n)


def test_plain_white_noise_gets_no_decimation_filter() -> None:
    x = np.random.default_rng(5).standard_normal(360_000) * 0.01
    (a,) = ar.analysis.analyze_axes(ar.adev(x, FS_OUT))
    assert "decimated_white" not in a.added and a.final_comparison.consistent, a.summary()


def test_the_simulator_makes_what_the_term_describes() -> None:
    # allanrs's own simulator (Rust) against the independent numpy generator's level and lag-1
    x = ar.simulate(
        {"decimated_white": 3.5e-4, "decimated_white_span": 16 / FS_IN}, fs=FS_OUT, duration=3600.0, seed=3
    )
    assert abs(_welch_level(x) / 3.5e-4 - 1) < 0.03
    y = _adis_like(360_000, 0.01, 3)
    r = [np.corrcoef(v[:-1], v[1:])[0, 1] for v in (x, y)]
    assert abs(r[0] - r[1]) < 0.02, r
