"""``adev``: the overlapping Allan deviation of IMU samples."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Literal

import numpy as np
import numpy.typing as npt

from . import _core
from ._units import default_axes, default_units
from .exceptions import AllanError
from .result import AllanResult

Kind = Literal["rate", "phase"]
Convention = Literal["nist", "matlab"]
GridName = Literal["octave", "decade", "log", "all"]


def _as_samples(data: npt.ArrayLike) -> tuple[np.ndarray, bool]:
    """(N, k) float32/float64 C- or F-contiguous view of ``data``; copies only when it must."""
    try:
        a = np.asarray(data)
    except (TypeError, ValueError) as exc:
        raise AllanError(f"`data` must be a real numeric array, could not convert it: {exc}") from exc
    if a.dtype.kind not in "fiub":
        raise AllanError(f"`data` must hold real numbers, got dtype {a.dtype}")
    if a.dtype not in (np.float64, np.float32):
        a = a.astype(np.float64)
    if a.ndim not in (1, 2):
        raise AllanError(f"`data` must be 1-D (N,) or 2-D (N, k), got shape {a.shape}")
    squeeze = a.ndim == 1
    if squeeze:
        a = a[:, None]
    if a.shape[0] == 0 or a.shape[1] == 0:
        raise AllanError(f"`data` is empty (shape {a.shape}); need at least 2 samples per axis")
    if not (a.flags.c_contiguous or a.flags.f_contiguous):
        a = np.ascontiguousarray(a)
    return a, squeeze


def _as_rate(fs: float) -> float:
    try:
        f = float(fs)
    except (TypeError, ValueError) as exc:
        raise AllanError(f"`fs` must be a sample rate in Hz (a number > 0), got {fs!r}") from exc
    if not (math.isfinite(f) and f > 0):
        raise AllanError(f"`fs` must be a finite sample rate > 0 Hz, got {fs!r}")
    return f


def adev(
    data: npt.ArrayLike,
    fs: float,
    *,
    kind: Kind = "rate",
    taus: GridName | npt.ArrayLike = "log",
    n_taus: int = 100,
    stop_ratio: float = 4.0,
    convention: Convention = "nist",
    axes: Sequence[str] | None = None,
    units: Sequence[str] | None = None,
    confidence: float | None = 0.683,
) -> AllanResult:
    """Fully overlapping Allan deviation of one or more axes.

    Parameters
    ----------
    data : (N,) or (N, k) array_like of real numbers
        Samples, one column per axis (e.g. gyro x, y, z in rad/s and accel x, y, z in m/s²).
        float64 and float32 arrays in C or Fortran order are read without a copy; other real
        dtypes are converted to float64; other memory layouts are copied once.
    fs : float
        Sample rate in Hz (τ0 = 1/fs).
    kind : {"rate", "phase"}
        ``"rate"``: rate samples (rad/s, m/s²; "frequency" data). ``"phase"``: integrated
        samples (rad, m/s), N points spanning N - 1 intervals.
    taus : {"log", "octave", "decade", "all"} or array_like of float
        τ grid. ``"log"``: ``n_taus`` log-spaced cluster sizes m (rounded, de-duplicated);
        ``"octave"``: m = 1, 2, 4, …; ``"decade"``: 1, 2, 4, 10, 20, 40, …; ``"all"``: every m.
        An array gives τ in seconds, each rounded to the nearest m and de-duplicated; every τ must
        lie in [1/fs, ⌊L/2⌋/fs] (the stop rule does not apply to explicit τ).
    n_taus : int
        Number of points of the ``"log"`` grid before de-duplication.
    stop_ratio : float
        Stop rule of generated grids: keep m ≤ L / stop_ratio (default 4, Stable32's rule for
        OADEV, so every τ sums at least about L/2 terms). 2 keeps every valid m.
    convention : {"nist", "matlab"}
        ``"nist"``: L - 2m + 1 terms (NIST SP 1065, Stable32, allantools). ``"matlab"``: the
        MathWorks estimator (L - 2m terms, m < (L - 1)/2), for comparisons.
    axes, units : sequence of str, optional
        Axis names and rate units. Defaults: the six-axis IMU layout ``gyro_x..accel_z`` in
        rad/s and m/s² for k = 6, ``x, y, z`` for k = 3, units unknown otherwise.
    confidence : float or None
        Confidence level of the χ² intervals ``ci_low``/``ci_high`` (default 0.683, "1σ").
        Each τ also gets its identified noise type ``alpha`` (lag-1 autocorrelation) and the
        EDF of that type (NIST SP 1065 Table 5). ``None`` skips all three.

    Returns
    -------
    AllanResult
        ``tau`` (s), ``m``, ``avar``, ``adev``, ``n_pairs``, ``fs``, ``kind``, ``axes``, and
        with ``confidence``: ``edf``, ``ci_low``, ``ci_high`` (ADEV bounds) and ``alpha``.

    Raises
    ------
    AllanError
        NaN/inf in the data (with count and first index), empty or too short input, 3-D
        arrays, ``fs`` not finite and positive, an explicit τ outside the valid range, an
        unknown grid, kind or convention.

    Notes
    -----
    With the phase θ_0 = 0, θ_j = Σ_{k≤j} (y_k - ȳ)/fs,

        AVAR(mτ0) = Σ_{j} (θ_{j+2m} - 2θ_{j+m} + θ_j)² / (2 τ² (L - 2m + 1))

    (NIST SP 1065 eq. 11). The mean is removed and the sums are compensated, so an offset
    such as gravity on accel z costs no precision. The Rust kernel computes all τ in one
    cache-blocked pass per axis, in parallel, without the GIL; memory beyond the input is one
    (L + 1)-value buffer.

    Noise identification (Riley & Greenhall 2004) reads the non-overlapping m-averages from the
    same buffer, at octave m (each τ takes the nearest octave's α); τ whose octave has fewer
    than 100 averages take the α of the largest identifiable octave (their count is
    ``extra["alpha_carried"]``). The interval is
    ``[ν σ̂²/χ²_{1-p/2}(ν), ν σ̂²/χ²_{p/2}(ν)]`` with p = 1 - confidence (SP 1065 eq. 45).

    Examples
    --------
    White noise of density N = 0.01/√100 = 0.001 (rad/s)/√Hz gives ADEV(τ) = N/√τ:

    >>> import numpy as np, allanrs as ar
    >>> rng = np.random.default_rng(0)
    >>> res = ar.adev(0.01 * rng.standard_normal(100_000), fs=100.0)
    >>> round(float(res.adev[0] * np.sqrt(res.tau[0])), 4)
    0.001
    >>> int(res.alpha[0]), round(float(res.edf[0]))  # white noise, ~2/3 of the 99 999 terms
    (0, 66666)
    >>> ar.adev(np.ones(10), 1.0, taus=[100.0])
    Traceback (most recent call last):
    ...
    allanrs.AllanError: tau = 100 s is outside the valid range [1 s, 5 s] (m from 1 to 5 samples at fs = 1 Hz)
    """
    a, squeeze = _as_samples(data)
    f = _as_rate(fs)
    if isinstance(taus, str):
        taus_name: str | None = taus
        tau_list = None
    else:
        taus_name = None
        try:
            t = np.asarray(taus, dtype=np.float64).ravel()
        except (TypeError, ValueError) as exc:
            raise AllanError(f"`taus` must be a grid name or an array of seconds, got {taus!r}") from exc
        if t.size == 0:
            raise AllanError("`taus` is an empty array; give at least one τ in seconds")
        tau_list = t.tolist()
    if int(n_taus) < 1:
        raise AllanError(f"`n_taus` must be >= 1, got {n_taus!r}")
    out = _core.oadev(
        a,
        f,
        kind=kind,
        convention=convention,
        taus_name=taus_name,
        n_taus=int(n_taus),
        taus=tau_list,
        stop_ratio=float(stop_ratio),
        confidence=None if confidence is None else float(confidence),
    )
    k = a.shape[1]
    axes_t = tuple(axes) if axes is not None else default_axes(k)
    units_t = tuple(units) if units is not None else default_units(k)
    if len(axes_t) != k or len(units_t) != k:
        raise AllanError(
            f"`axes` and `units` need {k} names (one per column), got {len(axes_t)} and {len(units_t)}"
        )
    return AllanResult(
        tau=out["tau"],
        m=out["m"].astype(np.int64),
        avar_2d=np.ascontiguousarray(out["avar"].T),
        n_pairs=out["n_pairs"].astype(np.int64),
        fs=f,
        kind=kind,
        axes=axes_t,
        units=units_t,
        n_samples=int(out["n_rate_samples"]),
        convention=convention,
        squeeze=squeeze,
        edf_2d=_axes_last(out.get("edf")),
        ci_low_2d=_axes_last(out.get("ci_low")),
        ci_high_2d=_axes_last(out.get("ci_high")),
        alpha_2d=None if "alpha" not in out else np.ascontiguousarray(out["alpha"].T).astype(np.int64),
        confidence=None if confidence is None else float(confidence),
        extra={}
        if "alpha_carried" not in out
        else {"alpha_carried": dict(zip(axes_t, out["alpha_carried"], strict=True))},
    )


def _axes_last(a: np.ndarray | None) -> np.ndarray | None:
    """(k, n) from the core -> (n, k)."""
    return None if a is None else np.ascontiguousarray(a.T)
