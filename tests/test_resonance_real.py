"""The narrowband bump of the ADIS16405 gyro z (issue #15) on the three real recordings
(../shared/data/adis16405_smac: 2.78 h at 100 Hz, gyro in deg/s): the diagnosis names a resonance,
not a sinusoid.

The spectrum (scipy's Welch, independent of allanrs) has no line but a bump centred at 17-20 Hz,
1-2 Hz wide, carrying about a third of the variance. allanrs finds the bump on its own spectrum
(`find_bumps`), and the diagnosis, given it, adds `resonance` first on every unit, centred where
scipy's spectrum has the bump. (Searched over the whole range the ADEV alone allows, the fit put it
at ~10 Hz with Q ~ 2.3: the filter region makes the short-τ AVAR ambiguous; the spectrum locates.)
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

import allanrs as ar
from conftest import shared_path

UNITS = [2, 3, 5]


def _gyro_z(unit: int) -> np.ndarray:
    path = shared_path("data", "adis16405_smac", f"adis16405_imu{unit}.csv.gz")
    x = np.loadtxt(path, delimiter=",", skiprows=1, usecols=2)
    return x * np.pi / 180.0


def _analysis(unit: int):
    from allanrs.analysis import analyze_axes

    z = _gyro_z(unit)
    res = ar.adev(z, 100.0, units=["rad/s"])
    psd = ar.psd(z, 100.0)
    bumps = ar.spectrum.find_bumps(psd, 0, ar.spectrum.find_lines(z, 100.0, psd))
    (a,) = analyze_axes(res, peaks_hz={res.axes[0]: [b.freq_hz for b in bumps]})
    return a


def _scipy_peak_hz(unit: int) -> float:
    f, s = signal.welch(_gyro_z(unit), fs=100.0, nperseg=4096)
    return float(f[int(np.argmax(np.where(f > 5, s, 0)))])


@pytest.mark.parametrize("unit", UNITS)
def test_the_spectrum_has_a_narrowband_bump_near_20_hz(unit: int) -> None:
    z = _gyro_z(unit)
    f, s = signal.welch(z, fs=100.0, nperseg=4096)
    floor = np.median(s[(f > 2) & (f < 8)])
    i = int(np.argmax(np.where(f > 5, s, 0)))
    assert 15 < f[i] < 23 and s[i] > 10 * floor
    half = f[(f > 5) & (s > floor + (s[i] - floor) / 2)]
    assert half.max() - half.min() < 3.0  # narrowband: Q = f0/width > 5


@pytest.mark.parametrize("unit", UNITS)
def test_the_diagnosis_adds_a_resonance_not_a_sinusoid(unit: int) -> None:
    a = _analysis(unit)
    assert a.added and a.added[0] == "resonance", a.summary()
    # the bump is not called a periodic disturbance (it was: a "sinusoid" at 7.4-7.7 or 19.4 Hz)
    f_sin = a.final.params.get("sinusoid_frequency", 0.0)
    assert not 7 < f_sin < 23, a.summary()
    assert a.final.params["resonance_sigma"] > 0


@pytest.mark.parametrize("unit", UNITS)
def test_the_fitted_resonance_sits_where_the_spectrum_has_it(unit: int) -> None:
    a = _analysis(unit)
    f0 = a.final.params["resonance_frequency"]
    assert abs(f0 / _scipy_peak_hz(unit) - 1) < 0.05, (f0, _scipy_peak_hz(unit))
    # and the fit is no longer far off: χ² within a few times its dof (it was 100-300x)
    assert a.final_comparison.stats["chi2_eff"] < 4 * a.final_comparison.stats["dof_eff"], a.summary()
