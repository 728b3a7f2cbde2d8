"""Seeded generators of a still MEMS axis for the stationarity tests, in plain numpy (written
apart from the library's own simulator): white + flicker + rate random walk, with an optional
noise-level step and an optional bias step at known times.

* white: ``N √fs`` per sample (N the density, units/√Hz);
* flicker: white noise shaped by ``1/√f`` in the frequency domain (an FFT of twice the length,
  first half kept), scaled so that its sample standard deviation at 1 s averages is ``b``;
* rate random walk: the running sum of ``K / √fs`` white steps.
"""

from __future__ import annotations

import numpy as np

G0 = 9.80665
#: An ADIS16405-like accelerometer axis (m/s²): 0.5 mg/√Hz white, flicker floor ~0.1 mg, small rrw.
MEMS_ACCEL = {"white": 0.5e-3 * G0, "flicker": 0.15e-3 * G0, "rrw": 2e-6 * G0}


def flicker(n: int, rng: np.random.Generator) -> np.ndarray:
    """Unit-scaled 1/f noise of ``n`` samples."""
    m = 1 << int(np.ceil(np.log2(2 * n)))
    f = np.fft.rfftfreq(m)
    spec = (rng.standard_normal(f.size) + 1j * rng.standard_normal(f.size)) / np.sqrt(2.0)
    amp = np.zeros_like(f)
    amp[1:] = f[1:] ** -0.5
    x = np.fft.irfft(spec * amp, m)[:n]
    return x / x.std()


def mems_axis(
    n: int,
    fs: float,
    seed: int,
    *,
    white: float = MEMS_ACCEL["white"],
    flick: float = MEMS_ACCEL["flicker"],
    rrw: float = MEMS_ACCEL["rrw"],
    noise_step: tuple[int, float] | None = None,
    bias_step: tuple[int, float] | None = None,
    offset: float = 0.0,
) -> np.ndarray:
    """``n`` samples at ``fs`` Hz; ``noise_step = (index, factor)`` multiplies the white part from
    ``index`` on; ``bias_step = (index, size)`` adds ``size`` from ``index`` on."""
    rng = np.random.default_rng(seed)
    w = white * np.sqrt(fs) * rng.standard_normal(n)
    if noise_step is not None:
        w[noise_step[0] :] *= noise_step[1]
    y = w + flick * flicker(n, rng) + np.cumsum(rrw / np.sqrt(fs) * rng.standard_normal(n)) + offset
    if bias_step is not None:
        y[bias_step[0] :] += bias_step[1]
    return y
