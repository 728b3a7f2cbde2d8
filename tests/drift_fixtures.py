"""Seeded synthetic static IMU recordings for the drift tests (test fixtures, numpy only).

Generators follow THEORY.md §8.1: white noise of density N has per-sample std N·√fs; flicker
(bias instability B, two-sided PSD B²/(2πf)) by Kasdin & Walter's fractional filter with
qd = B²; rate random walk as a cumulative sum of K·√τ0 steps; a ramp R·t. Kept independent of
``allanrs.simulate`` (built in parallel); the lead may switch them after the merge.
"""

from __future__ import annotations

import numpy as np

G = 9.80665


def white(rng: np.random.Generator, n: int, fs: float, density: float, k: int = 3) -> np.ndarray:
    """(n, k) white noise of density ``density`` (unit/√Hz, two-sided)."""
    return density * np.sqrt(fs) * rng.standard_normal((n, k))


def flicker(rng: np.random.Generator, n: int, b: float, k: int = 3) -> np.ndarray:
    """(n, k) flicker noise with S(f) = b²/(2πf) (Kasdin & Walter 1992, alpha = 1, qd = b²)."""
    m = 1
    while m < 2 * n:
        m *= 2
    h = np.empty(n)
    h[0] = 1.0
    j = np.arange(1, n)
    h[1:] = np.cumprod((j - 1 + 0.5) / j)
    hf = np.fft.rfft(h, m)
    out = np.empty((n, k))
    for a in range(k):
        w = b * rng.standard_normal(n)
        out[:, a] = np.fft.irfft(np.fft.rfft(w, m) * hf, m)[:n]
    return out


def rrw(rng: np.random.Generator, n: int, fs: float, kk: float, k: int = 3) -> np.ndarray:
    """(n, k) rate random walk K (unit/s/√s... i.e. unit·√Hz/s): cumulative sum of K/√fs steps."""
    return np.cumsum(kk / np.sqrt(fs) * rng.standard_normal((n, k)), axis=0)


def ramp(n: int, fs: float, r: float, k: int = 3) -> np.ndarray:
    """(n, k) bias ramp r·t (unit/s), the same on every axis."""
    return np.repeat((r * np.arange(n) / fs)[:, None], k, axis=1)


def recording(
    seed: int,
    hours: float,
    fs: float,
    accel: dict[str, float],
    gyro: dict[str, float] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """(accel, gyro) (N, 3) of a still level IMU with the given true noise terms (SI units).

    Keys: ``white``, ``flicker``, ``rrw``, ``ramp``. Accel z carries +g.
    """
    rng = np.random.default_rng(seed)
    n = round(hours * 3600 * fs)

    def build(p: dict[str, float]) -> np.ndarray:
        x = np.zeros((n, 3))
        if p.get("white"):
            x += white(rng, n, fs, p["white"])
        if p.get("flicker"):
            x += flicker(rng, n, p["flicker"])
        if p.get("rrw"):
            x += rrw(rng, n, fs, p["rrw"])
        if p.get("ramp"):
            x += ramp(n, fs, p["ramp"])
        return x

    a = build(accel)
    a[:, 2] += G
    g = build(gyro or {})
    return a, g
