"""``psd``: the power spectral density of IMU samples (Welch), beside the Allan deviation.

The Allan curve integrates the spectrum through a broad filter, so effects with the same ADEV
slope (a spectral line and a narrow noise bump, a white floor and a filtered one) look alike on
it and apart on the spectrum. :func:`psd` estimates the one-sided PSD of every axis with χ²
error bars (docs/theory.md §13); a noise model predicts its own with
:meth:`allanrs.NoiseModel.psd` and :meth:`allanrs.NoiseModel.expected_psd`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from . import _core
from ._utils.arrays import Squeezed, samples_array
from ._utils.units import default_axes, default_units
from ._utils.validate import positive, sample_rate
from .exceptions import AllanError

FloatArray = npt.NDArray[np.float64]
Window = Literal["hann", "boxcar"]


@dataclass(frozen=True, repr=False, eq=False)
class PsdResult:
    """Welch PSD of ``k`` axes at ``n_f`` frequencies.

    Attributes
    ----------
    freq : (n_f,) ndarray of float
        Bin frequencies ``k fs / nperseg``, Hz, from 0 to Nyquist.
    density_2d : (n_f, k) ndarray of float
        One-sided PSD per bin and axis, in (input unit)²/Hz (white noise of variance σ² reads
        2σ²/fs).
    low_2d, high_2d : (n_f, k) ndarray of float
        χ² interval of each estimate at ``confidence``, (input unit)²/Hz.
    edf : (n_f,) ndarray of float
        Equivalent degrees of freedom of each bin (Percival & Walden eq. 292b; half at 0 Hz
        and at Nyquist).
    fs : float
        Sample rate, Hz.
    nperseg, noverlap : int
        Samples per segment and shared by consecutive segments.
    window : {"hann", "boxcar"}
        Segment taper.
    n_segments : int
        Segments averaged.
    n_used, n_samples : int
        Samples per axis the segments cover, and received (the trailing ``n_samples - n_used``
        do not fill a segment and are not used).
    enbw_hz : float
        Equivalent noise bandwidth of one bin, Hz: a sinusoid of amplitude A on a bin centre
        reads (A²/2)/enbw_hz.
    confidence : float
        Confidence level of ``low``/``high``.
    axes, units : tuple of str
        Axis names and rate units ("" when unknown).
    squeeze : bool
        True when the input was 1-D: ``density``/``low``/``high`` are then 1-D.

    Examples
    --------
    >>> import numpy as np, allanrs as ar
    >>> x = 0.01 * np.random.default_rng(0).standard_normal(100_000)
    >>> p = ar.psd(x, fs=100.0, nperseg=1024)
    >>> p
    PsdResult(1 axis, 513 bins 0–50 Hz, nperseg 1024 (hann, 194 segments, ν≈368), 100000 samples at 100 Hz)
    >>> float(np.median(p.density[1:-1]) / (2 * 0.01**2 / 100))  # white: 2σ²/fs
    0.9...
    """

    freq: FloatArray
    density_2d: FloatArray
    low_2d: FloatArray
    high_2d: FloatArray
    edf: FloatArray
    fs: float
    nperseg: int
    noverlap: int
    window: str
    n_segments: int
    n_used: int
    n_samples: int
    enbw_hz: float
    confidence: float
    axes: tuple[str, ...]
    units: tuple[str, ...]
    squeeze: bool = False

    density = Squeezed[FloatArray](
        "density_2d", "PSD, (n_f,) for 1-D input or (n_f, k), in (input unit)²/Hz."
    )
    low = Squeezed[FloatArray]("low_2d", "Lower χ² bound of the PSD at ``confidence``, like :attr:`density`.")
    high = Squeezed[FloatArray](
        "high_2d", "Upper χ² bound of the PSD at ``confidence``, like :attr:`density`."
    )

    @property
    def asd(self) -> FloatArray:
        """Amplitude spectral density √PSD, in input unit/√Hz (a datasheet's noise density
        is the two-sided √(PSD/2))."""
        return np.sqrt(self.density)

    @property
    def resolution_hz(self) -> float:
        """Bin spacing fs/nperseg, Hz."""
        return self.fs / self.nperseg

    def axis(self, name: str | int) -> int:
        """Column index of axis ``name`` (or an index, checked)."""
        if isinstance(name, int) and not isinstance(name, bool):
            if not 0 <= name < len(self.axes):
                raise AllanError(f"axis index {name} is out of range for {len(self.axes)} axes")
            return name
        if name not in self.axes:
            raise AllanError(f"no axis {name!r}; the axes are {', '.join(self.axes)}")
        return self.axes.index(name)

    def to_dict(self) -> dict[str, Any]:
        """Plain lists and numbers (JSON-ready), axis by axis."""
        return {
            "freq_hz": self.freq.tolist(),
            "axes": {
                a: {
                    "unit": u,
                    "density": self.density_2d[:, j].tolist(),
                    "low": self.low_2d[:, j].tolist(),
                    "high": self.high_2d[:, j].tolist(),
                }
                for j, (a, u) in enumerate(zip(self.axes, self.units, strict=True))
            },
            "edf": self.edf.tolist(),
            "fs_hz": self.fs,
            "nperseg": self.nperseg,
            "noverlap": self.noverlap,
            "window": self.window,
            "n_segments": self.n_segments,
            "n_used": self.n_used,
            "n_samples": self.n_samples,
            "enbw_hz": self.enbw_hz,
            "confidence": self.confidence,
        }

    def __repr__(self) -> str:
        k = len(self.axes)
        nu = float(self.edf[1]) if len(self.edf) > 2 else float(self.edf[0])
        return (
            f"PsdResult({k} {'axis' if k == 1 else 'axes'}, {len(self.freq)} bins "
            f"0–{self.freq[-1]:.4g} Hz, nperseg {self.nperseg} ({self.window}, "
            f"{self.n_segments} segments, ν≈{nu:.0f}), {self.n_samples} samples at {self.fs:.4g} Hz)"
        )


def psd(
    data: npt.ArrayLike,
    fs: float,
    *,
    nperseg: int | None = None,
    noverlap: int | None = None,
    window: Window = "hann",
    confidence: float = 0.683,
    axes: Sequence[str] | None = None,
    units: Sequence[str] | None = None,
) -> PsdResult:
    """One-sided power spectral density of each axis (Welch), with χ² error bars.

    Each segment of ``nperseg`` samples has its mean removed, is tapered and transformed; the
    periodograms are averaged (docs/theory.md §13.1). The conventions are those of
    ``scipy.signal.welch(x, fs, window, nperseg, noverlap, detrend="constant",
    scaling="density")``; the axes run in parallel in Rust, without the GIL.

    Parameters
    ----------
    data : array_like, shape (N,) or (N, k)
        Rate samples (e.g. rad/s, m/s²), uniformly spaced.
    fs : float
        Sample rate, Hz.
    nperseg : int, optional
        Samples per segment (≥ 8); the resolution is fs/nperseg. Default: the largest power of
        two ≤ N/8 (at least 15 half-overlapping segments), between 16 and 65 536.
    noverlap : int, optional
        Samples shared by consecutive segments (< nperseg); default nperseg // 2.
    window : {"hann", "boxcar"}
        Segment taper.
    confidence : float
        Confidence level of the χ² interval of each estimate, in (0, 1).
    axes, units : sequence of str, optional
        Axis names and rate units, one per column.

    Returns
    -------
    PsdResult

    Raises
    ------
    AllanError
        Bad arguments, non-finite samples, or a record shorter than one segment.

    Examples
    --------
    A 2 Hz sinusoid of amplitude 0.5 on a bin centre reads (A²/2)/ENBW:

    >>> import numpy as np, allanrs as ar
    >>> t = np.arange(20_000) / 100.0
    >>> p = ar.psd(0.5 * np.sin(2 * np.pi * 2.0 * t), fs=100.0, nperseg=1000)
    >>> k = int(np.argmax(p.density))
    >>> float(p.freq[k]), round(float(p.density[k] * p.enbw_hz), 6)
    (2.0, 0.125)
    """
    f = sample_rate(fs)
    a, squeeze = samples_array(data)
    c = positive("confidence", confidence, "a probability in (0, 1)")
    for name, v in (("nperseg", nperseg), ("noverlap", noverlap)):
        if v is not None and (isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 0):
            raise AllanError(f"`{name}` must be a whole number of samples, got {v!r}")
    if window not in ("hann", "boxcar"):
        raise AllanError(f"`window` must be 'hann' or 'boxcar', got {window!r}")
    out = _core.welch_psd(
        a,
        f,
        nperseg=None if nperseg is None else int(nperseg),
        noverlap=None if noverlap is None else int(noverlap),
        window=window,
        confidence=c,
    )
    k = a.shape[1]
    axes_t = tuple(axes) if axes is not None else default_axes(k)
    units_t = tuple(units) if units is not None else default_units(k)
    for what, names in (("axes", axes_t), ("units", units_t)):
        if len(names) != k:
            raise AllanError(f"`{what}` has {len(names)} names for {k} columns")
    return PsdResult(
        freq=np.asarray(out["freq"]),
        density_2d=np.ascontiguousarray(np.asarray(out["density"]).T),
        low_2d=np.ascontiguousarray(np.asarray(out["low"]).T),
        high_2d=np.ascontiguousarray(np.asarray(out["high"]).T),
        edf=np.asarray(out["edf"]),
        fs=float(out["fs"]),
        nperseg=int(out["nperseg"]),
        noverlap=int(out["noverlap"]),
        window=str(out["window"]),
        n_segments=int(out["n_segments"]),
        n_used=int(out["n_used"]),
        n_samples=int(out["n_samples"]),
        enbw_hz=float(out["enbw_hz"]),
        confidence=float(out["confidence"]),
        axes=axes_t,
        units=units_t,
        squeeze=squeeze,
    )
