"""Issue #15's hidden-effect cases on one axis, with generators independent of the fit: a
point-sampled Bartlett-decimated sensor (numpy, tests/test_decimated.py), a resonance (numpy,
frequency-domain synthesis, tests/test_diagnose.py) and a square-wave disturbance with its odd
harmonics — all three together; and the null case: plain sensor noise shows no phantom line, bump or
resonance.

The workflow is the one the issue asks for: find the lines on the spectrum and measure them by least
squares, remove them before the ADEV, find the narrowband bumps, and let the diagnosis add what is
missing, located by the spectrum.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import allanrs as ar
from test_decimated import _adis_like, _welch_level
from test_diagnose import _resonance_numpy

FS = 100.0
N = 360_000  # 1 h
SQUARE = (0.55, 0.004)  # f0 Hz, ±h
RESONANCE = {"resonance_sigma": 6e-3, "resonance_frequency": 6.0, "resonance_q": 6.0}


def _square(n: int, f0: float, h: float) -> np.ndarray:
    phase = np.mod(f0 * np.arange(n) / FS + 0.3, 1.0)
    return np.where(phase < 0.5, h, -h)


def _lines_and_bumps(x: np.ndarray) -> tuple[tuple[ar.spectrum.SpectralLine, ...], list[float]]:
    psd = ar.psd(x, FS)
    lines = ar.spectrum.find_lines(x, FS, psd)
    return lines, [b.freq_hz for b in ar.spectrum.find_bumps(psd, 0, lines)]


@pytest.mark.parametrize("seed", range(3))
def test_a_decimated_sensor_with_a_resonance_and_a_square_wave(seed: int) -> None:
    chain = _adis_like(N, 0.01, seed)
    x = chain + _resonance_numpy(N, 6e-3, 6.0, 6.0, seed=100 + seed) + _square(N, *SQUARE)
    lines, _ = _lines_and_bumps(x)
    steady = [ln for ln in lines if ln.is_line]
    f1 = next(ln for ln in steady if ln.harmonic == 1)
    # the square wave: a line at f0 of amplitude 4h/π, with odd harmonics
    assert abs(f1.freq_hz / SQUARE[0] - 1) < 1e-3 and abs(f1.amplitude / (4 * SQUARE[1] / math.pi) - 1) < 0.10
    assert {3, 5} <= {ln.harmonic for ln in steady}
    clean = ar.spectrum.remove_lines(x, FS, steady).cleaned
    _, bumps = _lines_and_bumps(clean)
    assert len(bumps) == 1 and abs(bumps[0] / 6.0 - 1) < 0.1, bumps
    res = ar.adev(clean, FS)
    # the loop by hand: fit, compare, suggest (located by the spectrum's bump), add, twice
    model = ar.fit(res, terms=["white", "flicker", "rrw"])
    added = []
    for _ in range(2):
        best = model.compare(res).suggest(peaks_hz=bumps).best
        assert best is not None and best.significant
        added.append(best.name)
        model = best.model
    assert added == ["resonance", "decimated_white"], added
    after = model.compare(res)
    # 1 h resolves the ADEV at τ = 2 samples to ~0.3 %: the continuous kernel's O(1/L²) difference
    # from the generator's 8-sample stages read at a non-integer rate ratio shows there (+4σ at
    # τ = 0.02 s), so the check is the misfit's size, not strict consistency
    assert after.rms_residual < 1.5, after
    m = model
    for key, truth in RESONANCE.items():
        assert abs(m.params[key] / truth - 1) < 0.10, (key, m.params[key])
    # the span: within 10 % beside a resonance (within 5 % alone, tests/test_decimated.py)
    assert abs(m.params["decimated_white_span"] / (16 / 819.2) - 1) < 0.10, m
    # decimated white's N against the chain's own level: within 10 % (7–8 % low on these seeds: the
    # resonance's low-frequency plateau, 2σ²/(Qω0), shares the floor below 6 Hz and the fit gives
    # it part of it; alone, the chain's N is within 3 %, tests/test_decimated.py)
    assert abs(m.params["decimated_white"] / _welch_level(chain) - 1) < 0.10, m


def test_plain_sensor_noise_has_no_phantom_line_bump_or_resonance() -> None:
    # white + flicker + rate random walk, 1 h at 100 Hz, 20 seeds: at most one seed (5 %) may
    # show a line or a bump (the line search's family-wise false-alarm rate is 1 %, the bumps' 1 %)
    found = []
    for seed in range(20):
        x = ar.simulate({"white": 1e-3, "flicker": 5e-5, "rrw": 1e-5}, fs=FS, duration=N / FS, seed=seed)
        lines, bumps = _lines_and_bumps(x)
        if any(ln.is_line for ln in lines) or bumps:
            found.append((seed, [ln.freq_hz for ln in lines if ln.is_line], bumps))
    assert len(found) <= 1, found
    # and the diagnosis, given no bump, never names a resonance
    x = ar.simulate({"white": 1e-3, "flicker": 5e-5, "rrw": 1e-5}, fs=FS, duration=N / FS, seed=3)
    _, bumps = _lines_and_bumps(x)
    res = ar.adev(x, FS)
    (a,) = ar.analysis.analyze_axes(res, peaks_hz={res.axes[0]: bumps})
    assert "resonance" not in a.added and "sinusoid" not in a.added, a.summary()
