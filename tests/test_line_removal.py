"""Removing spectral lines before the Allan deviation (``allanrs.spectrum.remove_lines``,
``analysis.spectra.without_lines``, ``allanrs-cli analyze --remove-lines``; docs/theory.md §13.9).

The generators are plain numpy, independent of the code under test: a square wave whose
frequency wanders (its phase the integral of the frequency), on white noise and a rate random
walk. The reference for the cleaned record is the ADEV of the same noise without the wave.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import allanrs as ar
from allanrs.spectrum import find_lines, remove_lines
from conftest import cli_run, shared_path

FS = 100.0


def _wandering_square(n: int, f0: float, wander_hz: float, period_s: float, h: float) -> np.ndarray:
    """±h square wave whose frequency is f0 + wander_hz·sin(2πt/period_s)."""
    t = np.arange(n) / FS
    phase = f0 * t + wander_hz * period_s / (2 * np.pi) * (1 - np.cos(2 * np.pi * t / period_s))
    return np.where(np.mod(phase + 0.2, 1.0) < 0.5, h, -h)


def _noise(n: int, seed: int, white: float = 0.01, rrw: float = 1e-5) -> np.ndarray:
    rng = np.random.default_rng(seed)
    walk = np.cumsum(rrw / math.sqrt(FS) * rng.standard_normal(n))
    return white * math.sqrt(FS) * rng.standard_normal(n) + walk


N = 600_000  # 100 min at 100 Hz
SQUARE = (0.55, 2e-3, 1500.0, 0.02)  # f0, wander ±2 mHz over a 25 min cycle, h
WHITE = 0.003  # white density of the noise, unit/√Hz


@pytest.fixture(scope="module")
def record() -> tuple[np.ndarray, np.ndarray]:
    noise = _noise(N, 4, white=WHITE)
    return noise + _wandering_square(N, *SQUARE), noise


def test_a_wandering_square_wave_is_found_with_its_harmonics_and_followed(record: tuple) -> None:
    x, _ = record
    lines = [ln for ln in find_lines(x, FS) if ln.is_line]
    fund = [ln for ln in lines if ln.harmonic == 1]
    assert len(fund) == 1 and abs(fund[0].freq_hz / SQUARE[0] - 1) < 0.01 and fund[0].drift_hz > 0
    # the odd harmonics of the wandering fundamental are followed too
    assert {3, 5} <= {ln.harmonic for ln in lines}, lines
    assert all(ln.harmonic % 2 == 1 for ln in lines)
    out = remove_lines(x, FS, lines)
    (s,) = out.series
    assert s.tracked and s.blocks > 100
    # each block's frequency: the wander (±2 mHz) plus the estimate's own scatter, the Cramér–Rao
    # σ_f = √3/(π ρ T_b) of a tone of amplitude SNR ρ = (4h/π)/√(S/T_b) in white noise of
    # one-sided density S (Rife & Boorstyn 1974); 4σ_f covers the extremes of ~200 blocks
    s_white = 2 * WHITE**2
    rho = 4 * SQUARE[3] / math.pi / math.sqrt(s_white / s.block_s)
    sig_f = math.sqrt(3) / (math.pi * rho * s.block_s)
    lo, hi = SQUARE[0] - SQUARE[1] - 4 * sig_f, SQUARE[0] + SQUARE[1] + 4 * sig_f
    assert lo < s.freq_min_hz < s.freq_max_hz < hi, (s, lo, hi)
    # subtracted: the harmonics' share 8h²/π² Σ 1/m² of the wave's power h², within 5 %
    share = 8 / math.pi**2 * sum(1 / m**2 for m in s.harmonics)
    assert abs(s.power / (share * SQUARE[3] ** 2) - 1) < 0.05, (s.power, share)
    d = out.to_dict()
    assert d["n_samples"] == N and d["series"][0]["tracked"] is True
    assert "tracked in" in repr(out)


def test_the_cleaned_adev_is_the_noise_adev_where_the_wave_dominated(record: tuple) -> None:
    x, noise = record
    lines = [ln for ln in find_lines(x, FS) if ln.is_line]
    clean = remove_lines(x, FS, lines).cleaned
    taus = [0.3, 0.5, 0.8, 1.5, 3.0]
    ref, raw, got = (ar.adev(a, FS, taus=taus) for a in (noise, x, clean))
    # with the wave the ADEV is far above the noise's; without, inside the noise's 68 % interval
    # widened by 3 % for the harmonics left in (7, 9, …: 7 % of the wave's power, spread over many τ)
    assert np.all(raw.adev[:3] > 2 * ref.adev[:3]), (raw.adev, ref.adev)
    inside = (got.adev >= 0.97 * ref.ci_low) & (got.adev <= 1.03 * ref.ci_high)
    assert np.all(inside), (got.adev, ref.adev)
    # whole-record subtraction of the same lines removes almost nothing of a wandering wave
    steady = [ln.__class__(**{**ln.to_dict(), "drift_hz": 0.0}) for ln in lines]
    stuck = ar.adev(remove_lines(x, FS, steady).cleaned, FS, taus=taus)
    assert np.all(stuck.adev[:3] > 2 * ref.adev[:3]), stuck.adev


def test_narrowband_noise_is_refused_and_bad_arguments_named() -> None:
    x = _noise(50_000, 1)
    fake = ar.spectrum.SpectralLine(1.0, 0.1, 0.01, 0.0, 0.3, 0.1, 5.0, 1e-4, float("nan"), False, 1, 0)
    with pytest.raises(ar.AllanError, match="narrowband noise, not a line"):
        remove_lines(x, FS, [fake])
    line = ar.spectrum.SpectralLine(1.0, 0.1, 0.01, 0.0, 1.0, 1.0, 5.0, 1e-4, 0.01, True, 1, 0)
    with pytest.raises(ar.AllanError, match="block_s"):
        remove_lines(x, FS, [line], block_s=0.5)
    with pytest.raises(ar.AllanError, match="block_s"):
        remove_lines(x, FS, [line], block_s=-1.0)
    with pytest.raises(ar.AllanError, match="SpectralLine"):
        remove_lines(x, FS, [(1.0, 0.1, 0.0)])  # type: ignore[list-item]


def test_the_cli_removes_the_lines_and_shows_the_adev_before(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], record: tuple
) -> None:
    x, _ = record
    n = 360_000
    rng = np.random.default_rng(7)
    gyro = 1e-3 * math.sqrt(FS) * rng.standard_normal((n, 3))
    other = 0.01 * math.sqrt(FS) * rng.standard_normal((n, 2))
    accel = np.column_stack([x[:n], other[:, 0], 9.80665 + other[:, 1]])
    path = tmp_path / "rec.npz"
    np.savez(path, t_s=np.arange(n) / FS, gyro=gyro, accel=accel)
    rc, out, err = cli_run(capsys, "analyze", str(path), "--remove-lines", "--out", str(tmp_path / "o"), "-q")
    assert rc == 0, err
    printed = [ln for ln in out.splitlines() if ln.startswith("lines removed")]
    assert len(printed) == 1 and printed[0].startswith("lines removed accel_x: 0.55"), out
    assert "followed in" in printed[0]
    doc = json.loads((tmp_path / "o" / "result.json").read_text())
    rem = doc["psd"]["axes"]["accel_x"]["lines_removed"]
    assert rem["series"][0]["tracked"] is True and rem["n_samples"] == n
    assert doc["psd"]["axes"]["accel_y"]["lines_removed"] is None
    assert doc["adev_with_lines"] is not None
    # the ADEV written is the cleaned one; the one before is kept beside it
    before = np.array(doc["adev_with_lines"]["adev"]["accel_x"], dtype=float)
    after = np.array(doc["adev"]["adev"]["accel_x"], dtype=float)
    assert before.shape == after.shape and np.nanmax(before / after) > 1.5
    assert (tmp_path / "o" / "allan.png").stat().st_size > 50_000
    # without the option nothing is removed and the record says so
    rc, out, err = cli_run(capsys, "analyze", str(path), "--out", str(tmp_path / "p"), "-q")
    doc = json.loads((tmp_path / "p" / "result.json").read_text())
    assert rc == 0 and "lines removed" not in out and doc["adev_with_lines"] is None


def test_the_cli_refuses_remove_lines_without_the_spectrum(capsys: pytest.CaptureFixture[str]) -> None:
    rc, _, err = cli_run(capsys, "analyze", "--example", "--remove-lines", "--no-psd")
    assert rc == 2 and "--remove-lines needs the spectrum" in err and "Traceback" not in err


def test_adis16405_accelerometers_lines_removed_and_the_misfit_falls() -> None:
    """Real: the 0.565 Hz square-wave-like line of the ADIS16405 accelerometers wanders by a few
    mHz; followed and removed, the final model's χ² falls (measured on imu2: accel_x 1.1e3 → 71,
    accel_y 536 → 66, accel_z 79 → 43)."""
    path = shared_path("data", "adis16405_smac", "adis16405_imu2.csv.gz")
    raw = np.loadtxt(path, delimiter=",", skiprows=1)[:, 3:5] * 9.80665
    axes, units = ["accel_x", "accel_y"], ["m/s^2"] * 2
    sp = ar.analysis.spectra.spectra(raw, FS, axes, units)
    clean, after = ar.analysis.spectra.without_lines(raw, FS, sp)
    assert set(after.removed) == {"accel_x", "accel_y"}
    for ax in axes:
        (s,) = after.removed[ax].series
        assert s.tracked and 0.55 < s.fundamental_hz < 0.58
    chi2 = {}
    for name, data in (("raw", raw), ("clean", clean)):
        res = ar.adev(data, FS, axes=axes, units=units)
        chi2[name] = [a.final_comparison.stats["chi2_eff"] for a in ar.analysis.analyze_axes(res)]
    for j, ax in enumerate(axes):
        assert chi2["clean"][j] < chi2["raw"][j] / 5, (ax, chi2)
