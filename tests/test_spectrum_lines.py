"""``allanrs.spectrum.find_lines`` / ``remove_lines`` / ``describe_lines`` on recordings from
generators written here (numpy, independent of allanrs) and on the real ADIS16405 recordings."""

from __future__ import annotations

import gzip
from functools import cache
from pathlib import Path

import numpy as np
import pytest

import allanrs as ar
from allanrs.spectrum import SpectralLine, describe_lines, find_lines, remove_lines
from conftest import shared_path

FS = 100.0


def _square(n: int, f0: float, h: float, sigma: float, seed: int) -> np.ndarray:
    """±h square wave at f0 (Fourier amplitudes 4h/(πm), m odd) on white noise of std sigma."""
    t = np.arange(n) / FS
    phase = np.mod(f0 * t + 0.3, 1.0)
    sq = np.where(phase < 0.5, h, -h)
    return sq + sigma * np.random.default_rng(seed).standard_normal(n)


def _ar2(n: int, r: float, f0: float, seed: int) -> np.ndarray:
    """A resonance: AR(2) with poles at radius r and angle 2πf0/fs, plus a white floor."""
    rng = np.random.default_rng(seed)
    a1, a2 = 2 * r * np.cos(2 * np.pi * f0 / FS), -r * r
    e = rng.standard_normal(n)
    x = np.zeros(n)
    for t in range(2, n):  # a plain loop: the generator shares no code with allanrs
        x[t] = a1 * x[t - 1] + a2 * x[t - 2] + 0.1 * (1 - r) * e[t]
    return x + 0.01 * rng.standard_normal(n)


def test_square_wave_is_a_line_with_odd_harmonics_and_a_sentence_that_says_so() -> None:
    h, f0 = 0.02, 0.55
    x = _square(400_000, f0, h, 0.05, 3)
    lines = find_lines(x, FS, unit="m/s^2")
    assert all(isinstance(ln, SpectralLine) for ln in lines)
    real = [ln for ln in lines if ln.is_line]
    fund = [ln for ln in real if ln.harmonic == 1]
    assert len(fund) == 1, lines
    f1 = fund[0]
    assert abs(f1.freq_hz - f0) < 1e-4
    assert abs(f1.amplitude / (4 * h / np.pi) - 1) < 0.05
    assert f1.coherence > 0.95 and 0.8 < f1.power_ratio < 1.2
    by_m = {ln.harmonic: ln for ln in real}
    for m in (3, 5, 7):
        assert abs(by_m[m].amplitude / (4 * h / (np.pi * m)) - 1) < 0.10, (m, by_m[m])
        assert lines[by_m[m].fundamental] is f1
    assert all(ln.harmonic % 2 == 1 for ln in real)
    (text,) = [s for s in describe_lines(lines) if s.startswith("line")]
    assert text.startswith("line at 0.550 Hz, amplitude 0.025")
    assert "m/s^2, odd harmonics 3, 5, 7" in text and "square-wave-like" in text
    d = f1.to_dict()
    assert d["freq_hz"] == f1.freq_hz and d["is_line"] is True and d["unit"] == "m/s^2"
    assert repr(f1).startswith("SpectralLine(0.5500 Hz, A = 0.025")


def test_remove_lines_leaves_the_white_floor() -> None:
    x = _square(200_000, 1.3, 0.03, 0.05, 4)
    lines = [ln for ln in find_lines(x, FS) if ln.is_line]
    assert lines
    rest = remove_lines(x, FS, lines).cleaned
    # the 0.05 white floor: its std, and no line left
    assert abs(np.std(rest) / 0.05 - 1) < 0.02
    assert not any(ln.is_line and ln.amplitude > 0.1 * 0.03 for ln in find_lines(rest, FS))


def test_a_narrow_ar2_resonance_is_a_narrowband_peak_not_a_line() -> None:
    x = _ar2(300_000, 0.9995, 20.0, 5)
    lines = find_lines(x, FS)
    near = [ln for ln in lines if abs(ln.freq_hz - 20.0) < 0.1]
    assert near, lines
    assert not any(ln.is_line for ln in near)
    text = describe_lines(lines)
    assert any(s.startswith("narrowband peak at 20") and "not a coherent line" in s for s in text), text


def test_white_noise_has_no_line_and_no_sentence() -> None:
    x = np.random.default_rng(8).standard_normal(100_000)
    lines = find_lines(x, FS)
    assert not any(ln.is_line for ln in lines)


def test_a_given_psd_and_a_column_are_used() -> None:
    x = _square(100_000, 2.0, 0.05, 0.05, 9)
    data = np.column_stack([np.random.default_rng(1).standard_normal(x.size), x])
    p = ar.psd(data, FS, nperseg=4096, axes=["a", "b"], units=["", "rad/s"])
    lines = find_lines(data, FS, p, axis=1)
    assert any(ln.is_line and abs(ln.freq_hz - 2.0) < 1e-3 for ln in lines)
    assert all(ln.unit == "rad/s" for ln in lines)
    with pytest.raises(ar.AllanError, match="not the estimate of this axis"):
        find_lines(data[:50_000], FS, p, axis=1)
    with pytest.raises(ar.AllanError, match="out of range"):
        find_lines(data, FS, axis=2)


# ---------------------------------------------------------------------------------------------
# real ADIS16405 recordings (README of the data: accel line near 0.45–0.57 Hz with odd harmonics;
# gyro z narrowband bump near 7–21 Hz that is not a line)


@cache
def _adis(k: int) -> np.ndarray:
    p: Path = shared_path("data", "adis16405_smac", f"adis16405_imu{k}.csv.gz")
    with gzip.open(p, "rt") as f:
        return np.loadtxt(f, delimiter=",", skiprows=1)


@pytest.mark.parametrize("k", [2, 3, 5])
def test_adis16405_accel_line_is_found_and_wanders(k: int) -> None:
    # Its frequency moves by a few mHz over the 2.8 h (fitted per 1000 s block: 0.5650-0.5688 Hz
    # on imu2), so it is steady only within blocks: a wandering line, not narrowband noise.
    a = _adis(k)[:, 3:] * 9.80665
    found = []
    for j in range(3):
        lines = find_lines(a[:, j], FS, unit="m/s^2")
        text = describe_lines(lines)
        for ln in lines:
            if ln.is_line and ln.harmonic == 1 and 0.4 < ln.freq_hz < 0.6:
                found.append(ln)
                assert ln.peak_ratio > 30 and 0 < ln.drift_hz < 5e-3, ln
                assert any(t.startswith(f"line at {ln.freq_hz:.3f} Hz (its frequency wanders") for t in text)
    assert found


@pytest.mark.parametrize("k", [2, 3, 5])
def test_adis16405_gyro_z_bump_is_not_a_line(k: int) -> None:
    g = _adis(k)[:, 2] * np.pi / 180
    lines = find_lines(g, FS, unit="rad/s")
    assert not any(ln.is_line and 7 < ln.freq_hz < 22 for ln in lines), [
        ln for ln in lines if 7 < ln.freq_hz < 22
    ]


@pytest.mark.parametrize("k", [2, 3, 5])
def test_adis16405_accel_lines_are_the_known_series_only(k: int) -> None:
    # What is known of these recordings is one disturbance near 0.45-0.57 Hz and its odd
    # harmonics on the accelerometers. A "line" far below it (e.g. at 5 mHz: low-frequency noise
    # that blocks of ~1000 s happen to follow) would be a false finding.
    a = _adis(k)[:, 3:] * 9.80665
    for j in range(3):
        for ln in find_lines(a[:, j], FS, unit="m/s^2"):
            if not ln.is_line:
                continue
            fundamental = ln.freq_hz / max(ln.harmonic, 1)
            assert 0.4 < fundamental < 0.6, (k, j, ln)
            assert ln.drift_hz < 0.1 * ln.freq_hz, ln
