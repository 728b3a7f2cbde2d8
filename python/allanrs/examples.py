"""Embedded synthetic recordings, so every workflow runs without a file."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._units import IMU_AXES, IMU_UNITS


@dataclass(frozen=True)
class ExampleRecording:
    """A synthetic six-axis static IMU recording with known noise parameters.

    ``samples`` is (N, 6): gyro x, y, z in rad/s then accel x, y, z in m/s² (accel z carries
    gravity). ``truth`` maps each axis to its white-noise density N and rate-random-walk K.
    """

    samples: np.ndarray
    fs: float
    truth: dict[str, dict[str, float]]
    axes: tuple[str, ...] = IMU_AXES
    units: tuple[str, ...] = IMU_UNITS


def white_plus_random_walk(duration_s: float = 300.0, fs: float = 1000.0, seed: int = 7) -> ExampleRecording:
    """White noise plus rate random walk on six axes (a MEMS-grade IMU, still, z up).

    Gyro: N = 2.0e-4 rad/√s (0.69 °/√h), K = 2.0e-5 rad/s/√s. Accel: N = 1.5e-3 m/s/√s,
    K = 1.0e-4 m/s²/√s; accel z has +9.80665 m/s².

    Examples
    --------
    >>> from allanrs.examples import white_plus_random_walk
    >>> rec = white_plus_random_walk(duration_s=10.0)
    >>> rec.samples.shape
    (10000, 6)
    """
    n = round(duration_s * fs)
    rng = np.random.default_rng(seed)
    n_white = np.array([2.0e-4] * 3 + [1.5e-3] * 3)
    k_rrw = np.array([2.0e-5] * 3 + [1.0e-4] * 3)
    white = rng.standard_normal((n, 6)) * (n_white * np.sqrt(fs))
    walk = np.cumsum(rng.standard_normal((n, 6)) * (k_rrw / np.sqrt(fs)), axis=0)
    samples = white + walk
    samples[:, 5] += 9.80665
    truth = {a: {"white": float(n_white[j]), "rrw": float(k_rrw[j])} for j, a in enumerate(IMU_AXES)}
    return ExampleRecording(samples=samples, fs=fs, truth=truth)
