"""The warm-up transient (docs/theory.md §14) on simulated records: its detection, time constant
and settling time, the trim's effect on K, the stationary null, the reference implementation.

The records are made here with plain numpy, independently of the core's simulator: white noise of
density N, flicker of bias instability B by shaping a white spectrum to h₋₁/f (h₋₁ = B²/π, one-sided,
so the ADEV floor is 0.664 B), rate random walk K as a cumulative sum, and the transient
A·exp(−t/T). 100 Hz keeps a 3 h record at 1.08 M samples a test: the transient (T = 8 min) and the
rate random walk live at τ ≥ 100 s, so a higher rate would only add white-noise samples that
average out in the window means.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import allanrs as ar
from allanrs.analysis import analyze_axes
from allanrs.diagnose.warmup import warmup
from allanrs.exceptions import AllanError
from conftest import cli_run

FS = 100.0
HOURS3 = 3 * 3600.0
N_WHITE = 0.002  # deg/s/√Hz
B_FLICKER = 2e-4  # deg/s
K_RRW = 5e-5  # deg/s/√s
#: Seeds of the warm-up records: every one must pass (K of one 3 h record scatters by ~±15 % on
#: its own, with or without a transient: few independent long-τ differences).
WARM_SEEDS = (20, 21, 22, 23)
A_WARM = 0.02  # deg/s
T_WARM = 480.0  # s (8 min)


def flicker(n: int, fs: float, b: float, rng: np.random.Generator) -> np.ndarray:
    """1/f rate noise of one-sided PSD (B²/π)/f, by shaping a white spectrum (2n long, first n kept)."""
    m = 2 * n
    spec = np.fft.rfft(rng.standard_normal(m))
    f = np.fft.rfftfreq(m, 1.0 / fs)
    shape = np.zeros_like(f)
    shape[1:] = np.sqrt((b * b / math.pi) / f[1:] * fs / 2.0)  # white unit variance: PSD 2/fs
    return np.fft.irfft(spec * shape, m)[:n]


def record(seed: int, *, duration: float = HOURS3, amp: float = A_WARM, tc: float = T_WARM) -> np.ndarray:
    """One gyro axis (deg/s): bias + white + flicker + rrw + A·exp(−t/T)."""
    rng = np.random.default_rng(seed)
    n = int(duration * FS)
    t = (np.arange(n) + 0.5) / FS
    x = 0.3 + N_WHITE * math.sqrt(FS) * rng.standard_normal(n)
    x += flicker(n, FS, B_FLICKER, rng)
    x += K_RRW * np.cumsum(rng.standard_normal(n)) / math.sqrt(FS)
    if amp:
        x += amp * np.exp(-t / tc)
    return x


def true_floor() -> float:
    """min over τ of the truth's ADEV: √(2NK/√3 + (2 ln2/π)B²) (τ* = √3 N/K inside the record)."""
    return math.sqrt(2 * N_WHITE * K_RRW / math.sqrt(3) + 2 * math.log(2) / math.pi * B_FLICKER**2)


def test_the_generators_have_their_allan_levels() -> None:
    # the test's own generators, checked against the closed forms before they check anything
    x = record(1, duration=3600.0, amp=0.0)
    r = ar.adev(x - x.mean(), FS, taus=np.array([0.01, 1.0]))
    assert r.adev[0] == pytest.approx(N_WHITE * math.sqrt(FS), rel=0.02)
    y = flicker(2_000_000, FS, 1.0, np.random.default_rng(2))
    rf = ar.adev(y, FS, taus=np.array([10.0, 100.0]))
    assert np.all(np.abs(rf.adev / math.sqrt(2 * math.log(2) / math.pi) - 1) < 0.1)


@pytest.fixture(scope="module")
def warm_records() -> list[np.ndarray]:
    return [record(s) for s in WARM_SEEDS]


def test_transient_found_with_its_settling_time(warm_records: list[np.ndarray]) -> None:
    truth = T_WARM * math.log(A_WARM / true_floor())  # ≈ 29 min
    for x in warm_records:
        w = warmup(x, FS, white=N_WHITE, flicker=B_FLICKER, rrw=K_RRW, axis="gyro_x", unit="deg/s")
        assert w.found and w.p_value < 1e-6
        assert w.floor == pytest.approx(true_floor(), rel=1e-9)
        assert abs(w.settle_s / truth - 1) < 0.3, (w.settle_s, truth)
        assert abs(w.time_constant_s - T_WARM) < 3 * w.time_constant_sigma_s
        assert abs(w.amplitude - A_WARM) < 3 * w.amplitude_sigma
        assert "let it warm up" in w.meaning and "heater" in w.meaning


def test_trim_removes_the_bias_of_k(warm_records: list[np.ndarray]) -> None:
    truth = T_WARM * math.log(A_WARM / true_floor())
    for x in warm_records:
        res = ar.adev(x, FS, axes=["gyro_x"], units=["deg/s"])
        (before,) = analyze_axes(res)
        (after,) = analyze_axes(res, trim="auto", samples=x)
        w = after.warmup
        assert w is not None and w.warmup.found
        # the settling time from the fitted (not the true) noise: within 30 % of the truth's
        assert abs(w.trimmed_s / truth - 1) < 0.3, (w.trimmed_s, truth)
        assert w.trimmed_samples == round(w.trimmed_s * FS)
        k_before = before.final.params.get("rrw", 0.0)
        k_after = after.final.params["rrw"]
        assert w.before["K"] == k_before
        assert abs(k_after / K_RRW - 1) < 0.25, (k_before, k_after)
        assert k_before > 1.3 * K_RRW, f"the untrimmed K {k_before:.3g} should carry the warm-up"
        assert "trimmed" in after.summary()
        d = after.to_dict()["warmup"]
        assert d["trimmed_samples"] == w.trimmed_samples and d["after_trim"]["K"] == k_after


def test_stationary_null_no_transient_invented() -> None:
    flagged = []
    for seed in range(40):
        x = record(1000 + seed, amp=0.0)
        w = warmup(x, FS, white=N_WHITE, flicker=B_FLICKER, rrw=K_RRW)
        flagged.append(w.found)
    assert sum(flagged) <= 2, f"{sum(flagged)} of 40 stationary records flagged"  # ≥ 95 % clean


def test_stationary_null_with_the_fitted_noise_trims_nothing() -> None:
    for seed in range(5):
        x = record(2000 + seed, amp=0.0)
        res = ar.adev(x, FS, axes=["gyro_x"], units=["deg/s"])
        (a,) = analyze_axes(res, trim="auto", samples=x)
        assert a.warmup is not None
        assert a.warmup.trimmed_samples == 0 or not a.warmup.warmup.found


def test_reference_equals_fast() -> None:
    x = record(7, duration=1800.0, tc=200.0)
    kw = dict(white=N_WHITE, flicker=B_FLICKER, rrw=K_RRW, n_windows=120)
    fast, ref = warmup(x, FS, **kw), warmup(x, FS, direct=True, **kw)
    assert fast.found == ref.found
    for name in ("amplitude", "time_constant_s", "settled_bias", "amplitude_sigma", "settle_s", "z_max"):
        assert getattr(fast, name) == pytest.approx(getattr(ref, name), rel=1e-6), name
    assert fast.time_constant_sigma_s == pytest.approx(ref.time_constant_sigma_s, rel=1e-4)
    np.testing.assert_allclose(fast.window_mean, ref.window_mean, rtol=1e-12)


def test_trim_seconds_and_none() -> None:
    x = record(3, duration=3600.0, tc=200.0)
    res = ar.adev(x, FS, axes=["gyro_x"], units=["deg/s"])
    (a,) = analyze_axes(res, trim=600.0, samples=x)
    assert a.warmup.trimmed_samples == 60_000 and a.warmup.trimmed_s == 600.0
    (b,) = analyze_axes(res, trim=None)
    assert b.warmup is None
    (c,) = analyze_axes(res, trim="none", samples=x)
    assert c.warmup.trimmed_samples == 0 and c.warmup.warmup.found


def test_bad_trim_is_one_clear_error() -> None:
    x = record(4, duration=600.0, amp=0.0)
    res = ar.adev(x, FS)
    with pytest.raises(AllanError, match="`trim` must be"):
        analyze_axes(res, trim="soon", samples=x)
    with pytest.raises(AllanError, match="needs the `samples`"):
        analyze_axes(res, trim="auto")
    with pytest.raises(AllanError, match="removes the whole record"):
        analyze_axes(res, trim=601.0, samples=x)
    with pytest.raises(AllanError, match="white"):
        warmup(x, FS, white=0.0)
    with pytest.raises(AllanError, match="at least"):
        warmup(x[:100], FS, white=N_WHITE)


def test_cli_trim_option(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "o"
    rc, text, err = cli_run(
        capsys, "analyze", "--example", "-q", "--no-plot", "--trim", "600", "--out", str(out)
    )
    assert rc == 0, err
    assert "trim (seconds): first 600 s removed (60000 of 720000 samples, 660000 kept)" in text
    doc = json.loads((out / "result.json").read_text())
    assert doc["trim"]["trimmed_samples"] == 60000 and doc["adev"]["n_samples"] == 660000
    # the example's hidden thermal ramp is a drift over the whole record, not a warm-up
    rc, text, err = cli_run(capsys, "analyze", "--example", "-q", "--no-plot", "--out", str(out))
    assert rc == 0 and "trim (auto): nothing removed (0 of 720000 samples)" in text, text
    rc, _text, err = cli_run(capsys, "analyze", "--example", "--trim", "soon", "--out", str(out))
    assert rc == 2 and "--trim" in err and "soon" in err


def test_six_axis_null_through_the_pipeline_trims_at_most_one_of_20() -> None:
    # white + rate random walk on six axes, 20 min: the noise the test uses is fitted (K of such a
    # short record scatters by tens of percent), one trim decision per record (family-wise level)
    trimmed = 0
    for seed in range(20):
        rng = np.random.default_rng(500 + seed)
        n = 120_000
        x = 1e-3 * rng.standard_normal((n, 6)) + np.cumsum(1e-6 * rng.standard_normal((n, 6)), axis=0)
        out = analyze_axes(ar.adev(x, FS, taus="octave"), trim="auto", samples=x)
        trimmed += out[0].warmup.trimmed_samples > 0
    assert trimmed <= 1, f"{trimmed} of 20 stationary records trimmed"
