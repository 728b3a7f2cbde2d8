"""``allanrs.psd`` and the PSD a ``NoiseModel`` predicts, on recordings from generators written
here (numpy, independent of allanrs's simulator)."""

from __future__ import annotations

import numpy as np
import pytest

import allanrs as ar

FS = 100.0


def _gauss_markov(n: int, sigma: float, tc: float, rng: np.random.Generator) -> np.ndarray:
    """Exact discrete Gauss–Markov: AR(1) with φ = exp(−τ0/Tc), stationary variance σ²."""
    phi = np.exp(-1.0 / (FS * tc))
    e = rng.standard_normal(n) * sigma * np.sqrt(1 - phi**2)
    x = np.empty(n)
    x[0] = sigma * rng.standard_normal()
    for i in range(1, n):  # a plain loop: the generator must not share code with allanrs
        x[i] = phi * x[i - 1] + e[i]
    return x


def test_white_plus_gauss_markov_plus_a_line_read_as_the_model_predicts() -> None:
    rng = np.random.default_rng(42)
    n, n_white, sigma, tc, amp, f0 = 400_000, 2e-3, 0.02, 1.0, 0.01, 7.3
    t = np.arange(n) / FS
    x = (
        n_white * np.sqrt(FS) * rng.standard_normal(n)
        + _gauss_markov(n, sigma, tc, rng)
        + amp * np.sin(2 * np.pi * f0 * t + 0.4)
    )
    p = ar.psd(x, fs=FS, nperseg=2048)
    m = ar.NoiseModel(
        ["white", "sinusoid", "gauss_markov"],
        params={
            "white": n_white,
            "sinusoid_amplitude": amp,
            "sinusoid_frequency": f0,
            "gauss_markov_sigma": sigma,
            "gauss_markov_tau": tc,
        },
    )
    want = m.expected_psd(p)
    band = (p.freq > 0.1) & (p.freq < 20.0)
    ratio = p.density[band] / want[band]
    # ~800 bins of ν ≈ 740: the mean ratio is 1 within ~0.2 % if the prediction is right; the
    # discrete AR(1) differs from the Lorentzian by < 1 % below 5 Hz and ~3 % at 20 Hz.
    assert abs(np.mean(ratio) - 1) < 0.02, np.mean(ratio)
    # and each bin inside its χ² interval about as often as the confidence says
    inside = (p.low[band] <= want[band]) & (want[band] <= p.high[band])
    assert 0.6 < inside.mean() < 0.76, inside.mean()
    k = np.argmin(abs(p.freq - f0))
    assert abs(p.density[k] / want[k] - 1) < 0.05
    assert m.lines() == [(f0, amp**2 / 2)]


def test_model_psd_closed_forms() -> None:
    m = ar.NoiseModel(["white", "flicker", "rrw"], params={"white": 1e-3, "flicker": 1e-4, "rrw": 1e-5})
    f = np.array([0.01, 1.0, 10.0])
    want = 2 * 1e-6 + 1e-8 / (np.pi * f) + 1e-10 / (2 * np.pi**2 * f**2)  # docs/theory.md §13.3
    np.testing.assert_allclose(m.psd(f, fs=100.0), want, rtol=1e-13)
    assert np.isnan(m.psd(0.0, fs=100.0))


def test_result_object() -> None:
    x = np.random.default_rng(0).standard_normal((5000, 2))
    p = ar.psd(x, fs=FS, nperseg=256, axes=["gyro_x", "gyro_y"], units=["rad/s"] * 2)
    assert p.density.shape == (129, 2) and p.resolution_hz == FS / 256
    assert p.axis("gyro_y") == 1
    d = p.to_dict()
    assert set(d["axes"]) == {"gyro_x", "gyro_y"} and len(d["freq_hz"]) == 129
    assert "2 axes, 129 bins" in repr(p)
    assert p.n_used == 256 + 128 * (p.n_segments - 1) <= 5000


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"fs": 0.0}, "`fs` must be a finite sample rate > 0 Hz"),
        ({"fs": FS, "nperseg": 4}, "`nperseg` must be at least 8 samples"),
        ({"fs": FS, "nperseg": 64, "noverlap": 64}, "`noverlap` must be smaller than nperseg = 64"),
        ({"fs": FS, "nperseg": 20_000}, "`nperseg` = 20000 samples is longer than the record"),
        ({"fs": FS, "window": "hamming"}, "`window` must be 'hann' or 'boxcar'"),
        ({"fs": FS, "confidence": 1.5}, "confidence"),
        ({"fs": FS, "axes": ["a"]}, "`axes` has 1 names for 2 columns"),
    ],
)
def test_bad_arguments_are_one_line_errors(kwargs: dict, message: str) -> None:
    x = np.zeros((1000, 2))
    with pytest.raises(ar.AllanError, match=message.replace("(", r"\(").replace(")", r"\)")):
        ar.psd(x, **kwargs)


def test_nan_is_reported_with_its_position() -> None:
    x = np.zeros((1000, 3))
    x[123, 2] = np.nan
    with pytest.raises(ar.AllanError, match="first is at sample index 123 of axis 2"):
        ar.psd(x, fs=FS, nperseg=64)


def test_band_means_are_the_bands_without_intervals() -> None:
    # _core.psd_band_means (the model curve of the figure) averages exactly as psd_bands does.
    from allanrs import _core

    x = np.random.default_rng(3).standard_normal((20_000, 2)) * [1.0, 3.0]
    p = ar.psd(x, fs=FS, nperseg=1024)
    d = np.ascontiguousarray(p.density_2d.T)
    full = _core.psd_bands(
        d, p.n_samples, FS, nperseg=1024, noverlap=512, window="hann", per_decade=20, confidence=0.683
    )
    means = _core.psd_band_means(d, FS, nperseg=1024, per_decade=20)
    assert set(means) == {"freq", "density", "n_bins"}
    for k in means:
        np.testing.assert_array_equal(means[k], full[k])
    with pytest.raises(ar.AllanError, match="`density` has 513 bins for 257 frequencies"):
        _core.psd_band_means(d, FS, nperseg=512, per_decade=20)
