"""Stationarity on simulated MEMS records (tests/stationarity_fixtures.py, plain numpy):
a +15 % noise-level step and a 1 mg bias step found at their times with σ-consistent sizes, the
segment ADEV equal to the plain OADEV of each segment, the dynamic ADEV equal to the OADEV of each
window, and bad arguments as one-line errors."""

from __future__ import annotations

import numpy as np
import pytest

import allanrs as ar
from stationarity_fixtures import G0, mems_axis

FS = 100.0
N3H = int(3 * 3600 * FS)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_noise_level_step_of_15_percent_is_found(seed: int) -> None:
    t0 = int(0.62 * N3H)
    y = mems_axis(N3H, FS, seed, noise_step=(t0, 1.15))
    a = ar.stationarity(y, FS, axes=["accel_x"], units=["m/s^2"]).axes[0]
    assert len(a.noise_steps) == 1, a.verdict
    (s,) = a.noise_steps
    assert abs(s.time_s - t0 / FS) < 0.02 * N3H / FS, s
    assert abs(s.time_s - t0 / FS) < 4 * s.time_sigma_s + 1 / FS, s
    # the white part steps by 15 %; flicker and rrw add O(1e-4) of the one-sample variance
    assert abs(s.ratio - 1.15) < 3 * s.ratio_sigma, s
    assert a.bias_steps == (), a.verdict
    assert not a.stationary and a.verdict.startswith(f"non-stationary: {s.text()}")


@pytest.mark.parametrize("seed", [4, 5, 6])
def test_bias_step_of_1_mg_is_found(seed: int) -> None:
    t0, size = int(0.41 * N3H), 1e-3 * G0
    y = mems_axis(N3H, FS, seed, bias_step=(t0, size), offset=G0)
    a = ar.stationarity(y, FS, axes=["accel_z"], units=["m/s^2"]).axes[0]
    assert len(a.bias_steps) == 1, a.verdict
    (b,) = a.bias_steps
    assert abs(b.time_s - t0 / FS) < 0.02 * N3H / FS, b
    assert abs(b.time_s - t0 / FS) < 4 * b.time_sigma_s + 1 / FS, b
    assert abs(b.size - size) < 3 * b.size_sigma, b
    assert a.noise_steps == (), a.verdict
    assert not a.stationary and f"bias step {b.size:+.3g} ± {b.size_sigma:.2g} m/s^2 at t = " in a.verdict


def test_segment_adev_is_the_plain_oadev_of_each_segment() -> None:
    y = mems_axis(90_001, FS, 11)
    a = ar.stationarity(y, FS, n_segments=4).axes[0]
    tau = a.segments["tau"]
    for k, (lo, hi) in enumerate(np.rint(a.segments["bounds_s"] * FS).astype(int)):
        ref = ar.adev(y[lo:hi], FS, taus=tau, confidence=None)
        np.testing.assert_allclose(a.segments["adev"][k], ref.adev, rtol=1e-12)
    assert a.segments["bounds_s"][-1, 1] * FS == pytest.approx(y.size)


def test_dynamic_adev_is_the_oadev_of_each_window() -> None:
    y = mems_axis(30_000, FS, 12, offset=G0)
    a = ar.stationarity(y, FS, window_s=50.0, step_s=7.0).axes[0]
    d = a.dynamic
    w, s = round(d["window_s"] * FS), round(d["step_s"] * FS)
    assert d["adev"].shape == (d["tau"].size, (y.size - w) // s + 1)
    for k in (0, 17, d["adev"].shape[1] - 1):
        ref = ar.adev(y[k * s : k * s + w], FS, taus=d["tau"], confidence=None)
        np.testing.assert_allclose(d["adev"][:, k], ref.adev, rtol=1e-12)
        assert d["center_s"][k] == pytest.approx((k * s + w / 2) / FS)


def test_result_repr_and_dict() -> None:
    y = np.random.default_rng(0).standard_normal((50_000, 2))
    st = ar.stationarity(y, FS, axes=["a", "b"], units=["u", "u"])
    assert repr(st).startswith("Stationarity(")
    d = st.to_dict()
    assert set(d["axes"]) == {"a", "b"}
    assert d["axes"]["a"]["verdict"] == st.axis("a").verdict
    assert len(d["axes"]["a"]["p_value"]) == len(d["axes"]["a"]["tau_s"])


@pytest.mark.parametrize(
    ("kwargs", "msg"),
    [
        ({"fs": 0.0}, "`fs` must be"),
        ({"n_segments": 1}, "`n_segments` must be"),
        ({"alpha": 1.5}, "`alpha` must be"),
        ({"window_s": -1.0}, "`window_s` must be"),
        ({"window_s": 1e6}, "`window` must hold"),
    ],
)
def test_bad_arguments_are_one_line_errors(kwargs: dict, msg: str) -> None:
    y = np.random.default_rng(0).standard_normal(10_000)
    kw = {"fs": FS, **kwargs}
    with pytest.raises(ar.AllanError, match=msg) as e:
        ar.stationarity(y, **kw)
    assert "\n" not in str(e.value)


def test_non_finite_samples_are_an_error() -> None:
    y = np.ones(10_000)
    y[77] = np.nan
    with pytest.raises(ar.AllanError, match="non-finite"):
        ar.stationarity(y, FS)
