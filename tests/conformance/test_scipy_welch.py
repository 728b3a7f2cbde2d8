"""``allanrs.psd`` against ``scipy.signal.welch`` (the same definition, an independent code base).

scipy's ``welch(x, fs, window, nperseg, noverlap, detrend="constant", scaling="density")`` removes
each segment's mean, tapers, averages the one-sided periodograms and drops a trailing partial
segment, as docs/theory.md §13.1 states for allanrs. The intervals are checked against
``scipy.stats.chi2`` with the degrees of freedom allanrs reports, and those against Percival &
Walden's closed form for Hann at 50 % overlap.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal, stats

import allanrs as ar
from conftest import shared_path


@pytest.mark.parametrize(
    ("n", "nperseg", "noverlap", "window"),
    [
        (10_000, 256, None, "hann"),
        (10_007, 255, 100, "hann"),  # odd segment, a trailing partial segment dropped
        (4_096, 64, 0, "boxcar"),  # Bartlett's method
        (5_000, 128, 127, "hann"),
    ],
)
def test_matches_scipy_welch(n: int, nperseg: int, noverlap: int | None, window: str) -> None:
    rng = np.random.default_rng(n)
    x = np.cumsum(rng.standard_normal((n, 3)), axis=0) * 1e-3 + rng.standard_normal((n, 3)) + 9.81
    p = ar.psd(x, fs=250.0, nperseg=nperseg, noverlap=noverlap, window=window)  # type: ignore[arg-type]
    f, s = signal.welch(
        x, fs=250.0, window=window, nperseg=nperseg, noverlap=noverlap, detrend="constant", axis=0
    )
    np.testing.assert_allclose(p.freq, f, rtol=1e-13)
    np.testing.assert_allclose(p.density, s, rtol=1e-9, atol=1e-14 * s.max())
    step = nperseg - (nperseg // 2 if noverlap is None else noverlap)
    assert p.n_segments == (n - (nperseg - step)) // step


def test_float32_and_1d_input() -> None:
    x = np.random.default_rng(1).standard_normal(3_000).astype(np.float32)
    p = ar.psd(x, fs=100.0, nperseg=128)
    _, s = signal.welch(x.astype(np.float64), fs=100.0, nperseg=128)
    assert p.density.shape == s.shape
    np.testing.assert_allclose(p.density, s, rtol=1e-9)


def test_intervals_are_the_chi2_ones_with_the_published_dof() -> None:
    x = np.random.default_rng(2).standard_normal((20_000, 1))
    p = ar.psd(x, fs=1.0, nperseg=512, confidence=0.9)
    nu = p.edf[1:-1]
    k = p.n_segments
    assert np.allclose(nu, 36 * k**2 / (19 * k - 1), rtol=0.01)  # P&W (1993) eq. 292c
    assert np.allclose(p.edf[[0, -1]], nu[0] / 2)
    lo = nu * p.density[1:-1, 0] / stats.chi2.ppf(0.95, nu)
    hi = nu * p.density[1:-1, 0] / stats.chi2.ppf(0.05, nu)
    np.testing.assert_allclose(p.low[1:-1, 0], lo, rtol=1e-9)
    np.testing.assert_allclose(p.high[1:-1, 0], hi, rtol=1e-9)


def test_real_adis16405_gyro_matches_scipy() -> None:
    path = shared_path("data", "adis16405_smac", "adis16405_imu2.csv.gz")
    x = np.loadtxt(path, delimiter=",", skiprows=1, usecols=(0, 1, 2)) * np.pi / 180.0
    p = ar.psd(x, fs=100.0)
    _, s = signal.welch(x, fs=100.0, nperseg=p.nperseg, detrend="constant", axis=0)
    np.testing.assert_allclose(p.density, s, rtol=1e-9, atol=1e-12 * s.max())
    assert p.nperseg == 65_536 and p.n_used <= p.n_samples
