"""``allanrs.sampling_chain``: the internal filter read from the lag-1 and lag-2 autocorrelation
(docs/theory.md §2.9).

Generators (plain numpy/scipy, no allanrs code): white noise at an internal rate through each
filter family, read as point samples at the output rate; and interval averages (no correlation).
The expected lags are the filters' exact discrete ones, computed here from their taps.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

import allanrs as ar
from conftest import shared_path

RNG = np.random.default_rng(11)


def _point_sampled(taps: np.ndarray, up: int, n: int) -> np.ndarray:
    e = RNG.standard_normal(n * up + taps.size)
    return np.convolve(e, taps, mode="valid")[::up][:n]


def _exact_lag(taps: np.ndarray, lag_ticks: int) -> float:
    r0 = float(np.dot(taps, taps))
    return float(np.dot(taps[:-lag_ticks], taps[lag_ticks:])) / r0 if lag_ticks < taps.size else 0.0


def test_a_moving_average_and_a_bartlett_leave_lag_two_at_zero() -> None:
    # 12 internal ticks of 1 ms, read every 10: a moving average of 12 ms (lag 1 = 2/12)
    box = np.ones(12) / 12
    ch = ar.sampling_chain(_point_sampled(box, 10, 400_000), 100.0)
    assert abs(ch.rho[1] - _exact_lag(box, 10)) < 4 * ch.sigma
    assert ch.filtered and {f.family for f in ch.consistent} == {"moving_average", "bartlett"}
    ma = next(f for f in ch.fits if f.family == "moving_average")
    assert abs(ma.param_s / 0.012 - 1) < 0.03, ma
    assert "cannot tell them apart" in ch.describe() and "not a first-order low-pass" in ch.describe()


@pytest.mark.parametrize(("order", "family"), [(1, "first_order"), (2, "second_order")])
def test_a_low_pass_is_named_with_its_time_constant(order: int, family: str) -> None:
    # one or two cascaded first-order sections y_t = α y_{t-1} + (1-α) x_t at 1 kHz, read at 100 Hz
    alpha, up, n = 0.9, 10, 300_000  # T = 9.5 ms, read every 10 ms
    x = RNG.standard_normal(n * up)
    for _ in range(order):
        x = signal.lfilter([1 - alpha], [1, -alpha], x)
    ch = ar.sampling_chain(x[up - 1 :: up][:n], 100.0)
    t_true = -1e-3 / np.log(alpha)
    (fit,) = ch.consistent
    assert fit.family == family and abs(fit.param_s / t_true - 1) < 0.05, (fit, t_true)


def test_interval_averages_are_not_filtered() -> None:
    # what IEEE 952 assumes: each sample the mean of its own interval (no overlap)
    x = RNG.standard_normal((400_000, 10)).mean(axis=1)
    ch = ar.sampling_chain(x, 100.0)
    assert not ch.filtered and "no internal filter seen" in ch.describe()
    d = ch.to_dict()
    assert d["filtered"] is False and len(d["rho"]) == 4 and d["text"] == ch.describe()


def test_bad_arguments_are_named() -> None:
    x = RNG.standard_normal(50_000)
    with pytest.raises(ar.AllanError, match="max_lag"):
        ar.sampling_chain(x, 100.0, max_lag=1)
    with pytest.raises(ar.AllanError, match="two blocks"):
        ar.sampling_chain(x[:5000], 100.0)
    with pytest.raises(ar.AllanError, match="axis"):
        ar.sampling_chain(x, 100.0, axis=1)
    with pytest.raises(ar.AllanError):
        ar.sampling_chain(x, -1.0)


def test_adis16405_gyros_are_point_samples_of_an_internal_average() -> None:
    """Real: the ADIS16405 averages at 819.2 Hz with a Bartlett window (the datasheet's two 8-tap
    stages, span 19.5 ms) and these files read it every 10 ms. On gyro x, y of the three units lag
    1 is +0.17…+0.30 and lag 2 is within 0.006 of 0; the Bartlett span from lag 1 is 17–22 ms.
    Measured: the four families' lag-2 prediction fits within 3σ on 4 of the 6 axes (imu3 gyro x
    and imu5 gyro x carry lag 2 = +0.004…+0.005, 4–5σ: a tail the idealised families lack)."""
    fits = []
    for unit in (2, 3, 5):
        path = shared_path("data", "adis16405_smac", f"adis16405_imu{unit}.csv.gz")
        x = np.loadtxt(path, delimiter=",", skiprows=1)
        for j in (0, 1):
            ch = ar.sampling_chain(x[:, j], 100.0)
            assert ch.filtered and 0.15 < ch.rho[1] < 0.31 and abs(ch.rho[2]) < 0.006, (unit, j, ch.rho)
            bart = next(f for f in ch.fits if f.family == "bartlett")
            assert 0.017 < bart.param_s < 0.022, (unit, j, bart)
            # never a low-pass: its lag 2 would be ρ₁² or more, ≥ 0.025
            assert all(f.family in ("moving_average", "bartlett") for f in ch.consistent)
            fits.append(bool(ch.consistent))
    assert sum(fits) >= 4, fits


def test_the_diagnosis_adds_decimated_white_only_to_correlated_samples() -> None:
    # point samples of a two-stage average (the ADIS16405's chain) with a rate random walk
    tri = np.convolve(np.ones(8), np.ones(8)) / 64
    n = 360_000
    x = _point_sampled(tri, 8, n) * 0.05 + np.cumsum(1e-5 * RNG.standard_normal(n))
    fs = 102.4
    ch = ar.sampling_chain(x, fs)
    assert ch.filtered
    res = ar.adev(x, fs)
    cmp = ar.fit(res, terms=["white", "rrw"]).compare(res)
    names = {c.name for c in cmp.suggest(filtered=ch.filtered).candidates}
    assert "decimated_white" in names and cmp.suggest(filtered=True).best.name == "decimated_white"
    # told the samples are uncorrelated, the diagnosis does not propose a sampling chain
    assert "decimated_white" not in {c.name for c in cmp.suggest(filtered=False).candidates}
