"""Timestamps of real IMU logs: check, classify and repair (docs/theory.md §5).

:func:`check` measures the nominal rate, clock drift, interval jitter, gaps, bursts, duplicates
and out-of-order samples and classifies the defect; :func:`resample` integrates the samples,
interpolates the integral at uniform times and differences it, repairing duplicates and gaps by
documented rules. ``allanrs.adev(samples, t=t)`` runs both and attaches the report.

The three kinds of input (``sampling``):

* ``"average"`` — each value is the mean rate over its own interval ``[t[k-1], t[k]]``. PX4
  ``sensor_combined`` (``gyro_rad``, ``accelerometer_m_s2``) and most IMU FIFOs with
  decimation filters deliver this.
* ``"delta"`` — each value is the increment over ``[t[k-1], t[k]]`` (PX4 ``vehicle_imu``
  ``delta_angle`` in rad, ``delta_velocity`` in m/s).
* ``"point"`` — each value is the rate at the instant ``t[k]`` (trapezoidal integration).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from . import _core
from ._utils.records import from_core
from ._utils.validate import positive
from ._utils.words import lag1_clause
from .exceptions import AllanError

Unit = Literal["s", "ms", "us", "ns"]
SamplingKind = Literal["average", "point", "delta"]
TimeBaseChoice = Literal["auto", "timestamps", "index", "mean_rate"]

_UNITS = ("s", "ms", "us", "ns")


def _as_times(t: npt.ArrayLike, unit: str) -> np.ndarray:
    """1-D contiguous float64 or int64 view of the timestamps ``t``."""
    if unit not in _UNITS:
        raise AllanError(f"`unit` must be 's', 'ms', 'us' or 'ns', got {unit!r}")
    try:
        a = np.asarray(t)
    except (TypeError, ValueError) as exc:
        raise AllanError(f"`t` must be a 1-D array of timestamps, could not convert it: {exc}") from exc
    if a.ndim != 1:
        raise AllanError(f"`t` must be a 1-D array of timestamps, got shape {a.shape}")
    if a.dtype.kind in "iu":
        if a.dtype.kind == "u" and a.size and int(a.max()) > np.iinfo(np.int64).max:
            raise AllanError("`t` holds unsigned timestamps beyond the int64 range; subtract the first one")
        return np.ascontiguousarray(a, dtype=np.int64)
    if a.dtype.kind == "f":
        return np.ascontiguousarray(a, dtype=np.float64)
    raise AllanError(
        f"`t` must hold real numbers (float seconds or integer ns/us counts), got dtype {a.dtype}"
    )


def _json_float(v: float) -> float | None:
    """NaN/inf → None (strict JSON)."""
    return v if math.isfinite(v) else None


def _fmt_s(v: float) -> str:
    """A time with an SI prefix: 4.000 ms, 12.5 us."""
    if not math.isfinite(v):
        return str(v)
    a = abs(v)
    for scale, suffix in ((1.0, "s"), (1e-3, "ms"), (1e-6, "us"), (1e-9, "ns")):
        if a >= scale or scale == 1e-9:
            return f"{v / scale:.4g} {suffix}"
    return f"{v:.4g} s"


@dataclass(frozen=True, repr=False)
class ResampleReport:
    """What :func:`resample` did; nothing is dropped without being counted here.

    Attributes
    ----------
    n_in, n_out : int
        Input samples consumed and uniform samples produced.
    n_segments : int
        Segments with at least one output sample (a long gap or a backward timestamp starts one).
    duplicates_dropped, duplicates_merged : int
        Repeated timestamps with identical payload (the repeat is dropped) and with a different
        payload (merged: mean for averages and points, sum for increments).
    out_of_order_dropped, out_of_order_splits : int
        Backward timestamps dropped (``out_of_order="drop"``) or that started a new segment
        (``"split"``).
    gaps_filled, filled_time_s : int, float
        Short gaps filled with the local mean rate, and their total duration (s).
    gaps_split, split_time_s : int, float
        Gaps longer than ``split_gap`` that ended a segment, and the missing time (s).
    discarded_time_s : float
        Input time not on any output sample: the partial last grid cell of each segment (s).
    increments_replaced : int
        ``sampling="delta"`` only: increments not used as such — the first of each segment (it
        anchors the time line) and each one ending a filled gap (its own interval is unknown, so
        the whole gap interval gets the local mean rate).
    repeated_payloads : int
        Consecutive samples at different times with identical values (a hint of oversampling).
    bridge_var_s : float
        Mean Brownian-bridge variance per output grid point per unit N², in s (0 when the grid
        points coincide with the sample times).
    white_psd : tuple of float
        White-noise level N² per axis estimated from first differences of the rates, in
        (rate unit)²·s (NaN for point samples).
    """

    n_in: int
    n_out: int
    n_segments: int
    duplicates_dropped: int
    duplicates_merged: int
    out_of_order_dropped: int
    out_of_order_splits: int
    gaps_filled: int
    filled_time_s: float
    gaps_split: int
    split_time_s: float
    discarded_time_s: float
    increments_replaced: int
    repeated_payloads: int
    bridge_var_s: float
    white_psd: tuple[float, ...]

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python (JSON-serialisable) copy."""
        d = {f.name: getattr(self, f.name) for f in fields(self)}
        d["white_psd"] = [_json_float(v) for v in self.white_psd]
        return {k: _json_float(v) if isinstance(v, float) else v for k, v in d.items()}

    def __repr__(self) -> str:
        return (
            f"ResampleReport({self.n_in} in -> {self.n_out} out in {self.n_segments} segment(s); "
            f"duplicates dropped {self.duplicates_dropped}, merged {self.duplicates_merged}; "
            f"out-of-order dropped {self.out_of_order_dropped}, splits {self.out_of_order_splits}; "
            f"gaps filled {self.gaps_filled} ({_fmt_s(self.filled_time_s)}), "
            f"split {self.gaps_split} ({_fmt_s(self.split_time_s)}); "
            f"discarded {_fmt_s(self.discarded_time_s)})"
        )


@dataclass(frozen=True, repr=False)
class TimingReport:
    """Timing of a timestamped record (docs/theory.md §5.3 steps 2–3, 7).

    Attributes
    ----------
    n_samples : int
        Number of timestamps.
    duration_s : float
        ``t[-1] - t[0]`` in seconds.
    median_dt_s, nominal_rate_hz : float
        Median positive interval (s) and its inverse (Hz): the robust nominal rate.
    fit_period_s, fit_rate_hz : float
        Mean sampling period from a least-squares line of t against the gap-corrected sample
        index (each positive interval advances the index by max(1, round(dt/median))), and its
        inverse; for buffered stamps the plain-index line (``1 / mean_rate_hz``).
    clock_drift_ppm : float
        ``(1/nominal_fs) / fit_period - 1`` in ppm against the declared ``nominal_fs`` (positive:
        the samples come faster than declared); NaN when ``nominal_fs`` is not given (the median
        interval is no reference: it is quantized by integer stamps and noisy under jitter).
    fit_residual_rms_s : float
        RMS of the timestamps about that line, s (grows like a random walk when the intervals
        really vary; stays near the stamp noise for a hardware clock with noisy stamps).
    mean_rate_hz, mean_rate_residual_rms_s : float
        Inverse slope of the least-squares line of t against the plain sample index (every stamp
        one sample, no gap correction), and the RMS of the stamps about it (s).
    dt_mean_s, dt_std_s, rel_jitter : float
        Mean and standard deviation (ddof=1) of the regular intervals 0 < dt <= gap threshold,
        and ``dt_std_s / median_dt_s``.
    dt_lag1_autocorr : float
        Lag-1 autocorrelation of consecutive regular intervals: about -1/2 for white stamp noise
        on a uniform clock, about 0 for independent interval variation.
    dt_min_s, dt_max_s : float
        Smallest positive and largest interval, s.
    dt_quantile_levels, dt_quantiles_s : tuple of float
        Quantiles of the positive intervals (numpy's linear method), s; exact when
        ``quantiles_exact`` (up to 2^20 intervals), else from a uniform-stride subsample.
    gap_threshold_s, n_gaps, longest_gap_s, missing_time_s, missing_samples
        Intervals longer than ``gap_factor · median`` are gaps; their number, the longest, the
        total missing time ``Σ(dt - median)`` and missing samples ``Σ(round(dt/median) - 1)``
        (all 0 for buffered stamps: their waits lose no sample).
    dt_grid_s : float
        Mean of the regular intervals (all up to 2^20, else of the quantile subsample), s: the grid
        the long intervals are measured against.
    long_dt_mean_s, long_dt_offgrid : float
        Over the intervals above the gap threshold (gaps or waits): their mean (s) and their mean
        distance ``|dt/dt_grid - round(dt/dt_grid)|`` from whole multiples of the grid (near 0 for
        samples lost from a hardware clock, about 1/4 for waits unrelated to it); NaN without any.
    n_waits : int
        Buffered stamps only: the waits between buffer reads (intervals above the gap threshold).
    n_burst_intervals, n_bursts, longest_burst_samples : int
        Intervals shorter than ``burst_factor · median``, runs of them, and the samples in the
        longest run.
    n_duplicates, n_out_of_order : int
        Zero and negative intervals.
    largest_backstep_s : float
        Largest backward step, s.
    defects : tuple of str
        Found, most severe first: ``out_of_order``, ``duplicates``, ``gaps``, ``bursts``, and one
        of ``timestamp_jitter`` / ``interval_variation`` unless the intervals are uniform
        (relative jitter <= 1e-3); or ``buffered_stamps`` alone (see ``time_base``).
    time_base : {"uniform", "index", "resample", "mean_rate"}
        Recommended time base (docs/theory.md §5.3 step 4): ``uniform`` — use the samples as they
        are; ``index`` — hardware-uniform samples with noisy stamps (lag-1 autocorrelation
        < -0.25): index time at ``fit_rate_hz``, do not resample; ``resample`` — the intervals
        really vary: integrate and resample; ``mean_rate`` — host-arrival stamps of a uniform
        clock read in bursts (docs/theory.md §5.4: median dt <= 0.7 of the mean period,
        >= 20 waits, ``mean_rate_residual_rms_s`` <= half the mean wait, waits off the median's
        grid by >= 0.15 on average, no duplicate or backward stamp): the samples as they are at
        ``mean_rate_hz``.
    repair : ResampleReport or None
        What :func:`resample` did, when the report comes from it.
    """

    n_samples: int
    duration_s: float
    median_dt_s: float
    nominal_rate_hz: float
    fit_period_s: float
    fit_rate_hz: float
    clock_drift_ppm: float
    fit_residual_rms_s: float
    mean_rate_hz: float
    mean_rate_residual_rms_s: float
    dt_mean_s: float
    dt_std_s: float
    rel_jitter: float
    dt_lag1_autocorr: float
    dt_min_s: float
    dt_max_s: float
    dt_quantile_levels: tuple[float, ...]
    dt_quantiles_s: tuple[float, ...]
    quantiles_exact: bool
    gap_threshold_s: float
    dt_grid_s: float
    long_dt_mean_s: float
    long_dt_offgrid: float
    n_waits: int
    n_gaps: int
    longest_gap_s: float
    missing_time_s: float
    missing_samples: int
    n_burst_intervals: int
    n_bursts: int
    longest_burst_samples: int
    n_duplicates: int
    n_out_of_order: int
    largest_backstep_s: float
    defects: tuple[str, ...]
    time_base: str
    repair: ResampleReport | None = None

    @classmethod
    def from_core(cls, d: Mapping[str, Any]) -> TimingReport:
        """The report of a timing-check dict of the Rust core (lists become tuples)."""
        return from_core(cls, d)

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python (JSON-serialisable) copy; times in seconds, rates in Hz.

        Examples
        --------
        >>> import json, numpy as np, allanrs as ar
        >>> d = ar.timing.check(np.arange(100) * 0.004).to_dict()
        >>> round(d["nominal_rate_hz"], 9), d["defects"]
        (250.0, [])
        >>> _ = json.dumps(d)
        """
        d: dict[str, Any] = {}
        for f in fields(self):
            v = getattr(self, f.name)
            if isinstance(v, tuple):
                v = list(v)
            elif isinstance(v, ResampleReport):
                v = v.to_dict()
            elif isinstance(v, float):
                v = _json_float(v)
            d[f.name] = v
        return d

    def __repr__(self) -> str:
        q = dict(zip(self.dt_quantile_levels, self.dt_quantiles_s, strict=True))
        drift = self.clock_drift_ppm
        drift_s = f"{drift:+.1f} ppm" if math.isfinite(drift) else "n/a (no nominal_fs)"
        if self.time_base == "mean_rate":
            rate = (
                f"  rate     mean {self.mean_rate_hz:.6g} Hz (every stamp one sample), clock drift "
                f"{drift_s}, residual rms {_fmt_s(self.mean_rate_residual_rms_s)}; buffered: "
                f"median dt {_fmt_s(self.median_dt_s)} in bursts, {self.n_waits} waits of "
                f"{_fmt_s(self.long_dt_mean_s)} mean (no sample lost)"
            )
        else:
            rate = (
                f"  rate     nominal {self.nominal_rate_hz:.6g} Hz (median dt {_fmt_s(self.median_dt_s)}), "
                f"fitted {self.fit_rate_hz:.6g} Hz, clock drift {drift_s}, "
                f"residual rms {_fmt_s(self.fit_residual_rms_s)}"
            )
        lines = [
            f"TimingReport({self.n_samples} samples over {self.duration_s:.6g} s; "
            f"time base: {self.time_base}; defects: {', '.join(self.defects) or 'none'})",
            rate,
            f"  jitter   std {_fmt_s(self.dt_std_s)} ({100 * self.rel_jitter:.3g} %)"
            f"{lag1_clause(self.dt_lag1_autocorr)}, dt min {_fmt_s(self.dt_min_s)} / 1 % {_fmt_s(q[0.01])} / "
            f"99 % {_fmt_s(q[0.99])} / max {_fmt_s(self.dt_max_s)}",
            f"  gaps     {self.n_gaps} (> {_fmt_s(self.gap_threshold_s)}), "
            f"longest {_fmt_s(self.longest_gap_s)}, "
            f"missing {self.missing_samples} samples / {_fmt_s(self.missing_time_s)}",
            f"  other    bursts {self.n_bursts} (longest {self.longest_burst_samples} samples), "
            f"duplicates {self.n_duplicates}, out-of-order {self.n_out_of_order} "
            f"(largest backstep {_fmt_s(self.largest_backstep_s)})",
        ]
        if self.repair is not None:
            lines.append(f"  repair   {self.repair!r}")
        return "\n".join(lines)


def check(
    t: npt.ArrayLike,
    unit: Unit = "s",
    *,
    nominal_fs: float | None = None,
    gap_factor: float = 1.5,
    burst_factor: float = 0.5,
) -> TimingReport:
    """Check timestamps: rate, clock drift, jitter, gaps, bursts, duplicates, order, defect class.

    Parameters
    ----------
    t : (N,) array_like of float or int
        Timestamps: float in ``unit`` (seconds by default), or integer counts of ``unit``
        (``"us"`` for PX4 ULog, ``"ns"`` for ROS 2 / MCAP). N >= 3. Keep epoch times as integers:
        float seconds near 1.7e9 s resolve only 0.24 µs; integers are exact (all arithmetic is
        relative to ``t[0]``).
    unit : {"s", "ms", "us", "ns"}
        Unit of ``t``.
    nominal_fs : float, optional
        Declared sample rate in Hz; the clock drift is measured against it (without it the drift
        is NaN).
    gap_factor : float
        An interval longer than ``gap_factor`` times the median is a gap (default 1.5, > 1).
    burst_factor : float
        An interval shorter than ``burst_factor`` times the median is a burst interval
        (default 0.5, in (0, 1)).

    Returns
    -------
    TimingReport

    Raises
    ------
    AllanError
        Fewer than 3 timestamps, NaN or inf in ``t``, all timestamps equal or never increasing,
        an unknown ``unit``, a bad ``nominal_fs``, ``gap_factor`` or ``burst_factor``.

    Notes
    -----
    One strided pass collects up to 2^20 positive intervals (median and quantiles, by selection),
    one streaming pass in parallel chunks does the rest, in Rust without the GIL. The defect
    classes and their repairs follow docs/theory.md §5.3: independent interval variation (lag-1
    autocorrelation of the intervals near 0) needs resampling; white noise on the stamps of a
    uniform clock (autocorrelation near -1/2) needs index time instead.

    Examples
    --------
    A 250 Hz log with ±5 % independent interval variation, one lost sample and one repeated stamp:

    >>> import numpy as np, allanrs as ar
    >>> rng = np.random.default_rng(0)
    >>> t = np.cumsum(0.004 * (1 + rng.uniform(-0.05, 0.05, 10_000)))
    >>> t = np.insert(np.delete(t, 500), 2000, t[2000])
    >>> r = ar.timing.check(t)
    >>> r.defects, r.time_base, r.n_gaps, r.missing_samples, r.n_duplicates
    (('duplicates', 'gaps', 'interval_variation'), 'resample', 1, 1, 1)
    >>> round(r.fit_rate_hz, 1), round(100 * r.rel_jitter, 2)
    (250.1, 2.89)
    """
    a = _as_times(t, unit)
    if nominal_fs is not None:
        nominal_fs = float(nominal_fs)
    d = _core.check_timing(
        a, unit=unit, nominal_fs=nominal_fs, gap_factor=float(gap_factor), burst_factor=float(burst_factor)
    )
    return TimingReport.from_core(d)


@dataclass(frozen=True, repr=False, eq=False)
class Resampled:
    """Uniform samples made from timestamped ones by :func:`resample`.

    Attributes
    ----------
    samples : (M,) or (M, k) ndarray of float
        Mean rate over each grid cell, in the input's rate unit (for ``sampling="delta"``:
        increment unit per second). Segments follow each other; see ``segment_starts``.
    fs : float
        Rate of the uniform grid, Hz.
    segment_starts : (n_segments,) ndarray of int
        Row where each segment starts (the first is 0). Rows of different segments are not
        contiguous in time: never difference across a start.
    sampling : str
        What the input samples were (``"average"``, ``"point"`` or ``"delta"``).
    time_base : {"timestamps", "index", "mean_rate"}
        Which times placed the samples (``mean_rate``: none — every row one sample at ``fs``).
    timing : TimingReport
        The check of the input timestamps, with ``repair`` = what was done.
    """

    samples: np.ndarray
    fs: float
    segment_starts: np.ndarray
    sampling: str
    time_base: str
    timing: TimingReport

    def segments(self) -> list[np.ndarray]:
        """The uniform samples of each segment (views, no copy)."""
        ends = [*self.segment_starts[1:].tolist(), self.samples.shape[0]]
        return [self.samples[s:e] for s, e in zip(self.segment_starts.tolist(), ends, strict=True)]

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python (JSON-serialisable) summary: rate, segment lengths and the reports."""
        return {
            "fs_hz": float(self.fs),
            "n_samples": int(self.samples.shape[0]),
            "segment_lengths": [int(s.shape[0]) for s in self.segments()],
            "sampling": self.sampling,
            "time_base": self.time_base,
            "timing": self.timing.to_dict(),
        }

    def __repr__(self) -> str:
        return (
            f"Resampled({self.samples.shape[0]} samples at {self.fs:.6g} Hz in {self.segment_starts.size} "
            f"segment(s), sampling={self.sampling!r}, time_base={self.time_base!r})\n{self.timing!r}"
        )


def resample(
    t: npt.ArrayLike,
    samples: npt.ArrayLike,
    fs: float | None = None,
    *,
    unit: Unit = "s",
    sampling: SamplingKind = "average",
    dt: npt.ArrayLike | None = None,
    time_base: TimeBaseChoice = "auto",
    split_gap: float | None = None,
    gap_factor: float = 1.5,
    duplicates: Literal["merge", "error"] = "merge",
    out_of_order: Literal["split", "drop", "error"] = "split",
    nominal_fs: float | None = None,
    timing: TimingReport | None = None,
) -> Resampled:
    """Uniform samples from timestamped ones: integrate, interpolate the integral, difference.

    Parameters
    ----------
    t : (N,) array_like of float or int
        Timestamps in ``unit`` (see :func:`check`); ``t[k]`` is the END of sample k's interval.
    samples : (N,) or (N, k) array_like of float
        Rate samples (rad/s, m/s²) or increments (rad, m/s) for ``sampling="delta"``.
    fs : float, optional
        Rate of the output grid in Hz (default: the fitted input rate ``timing.fit_rate_hz``).
    unit : {"s", "ms", "us", "ns"}
        Unit of ``t``.
    sampling : {"average", "point", "delta"}
        What each sample is: the mean rate over its own interval ``[t[k-1], t[k]]`` (PX4
        ``sensor_combined`` — the default), the rate at the instant ``t[k]``, or the increment over
        the interval (PX4 ``vehicle_imu`` delta angle / velocity).
    dt : (N,) array_like of float, optional
        Integration interval of each sample in seconds (PX4 ``gyro_integral_dt``,
        ``accelerometer_integral_dt``, ``delta_angle_dt``): sample k then covers
        ``[t[k] - dt[k], t[k]]``. A long interval that the sample itself integrated over is then
        not a gap, and increments keep their own interval after a gap. Ignored for points.
    time_base : {"auto", "timestamps", "index", "mean_rate"}
        ``"timestamps"``: place samples at their stamps (real interval variation);
        ``"index"``: at ``t[0] + k_i / fit_rate`` with the gap-corrected index ``k_i`` (hardware
        clock, noisy stamps); ``"mean_rate"``: every row is one sample at ``fs`` (default the
        plain-index rate ``timing.mean_rate_hz``), nothing interpolated, filled or merged
        (buffered stamps of a uniform clock; increments are divided by the period).
        ``"auto"`` follows ``check(t).time_base`` (``"resample"`` → timestamps, ``"mean_rate"``
        → mean_rate, ``"index"`` or ``"uniform"`` → index).
    split_gap : float, optional
        Missing stretches longer than this (s) split the record into segments; shorter ones are
        filled with the local mean rate (an exponential average over ~16 samples). Default: 4
        input periods (gaps of up to 4 missing samples are filled).
    gap_factor : float
        An interval longer than ``gap_factor`` input periods lost samples (default 1.5).
    duplicates : {"merge", "error"}
        Repeated timestamps: ``"merge"`` drops an identical repeat and merges a different payload
        into one sample (mean; sum for ``"delta"``); ``"error"`` rejects them.
    out_of_order : {"split", "drop", "error"}
        A stamp earlier than the previous one: start a new segment there, drop that sample, or
        reject the input.
    nominal_fs : float, optional
        Declared input rate, for the clock-drift figure of the report only.
    timing : TimingReport, optional
        ``check(t, unit, gap_factor=gap_factor)`` already computed: it is used instead of checking
        again (its ``fit_period_s`` is the input interval, ``fit_rate_hz`` the default grid rate
        and ``time_base`` the ``"auto"`` choice). A check of the first stamps only reproduces
        the rule of the streaming reader (``allanrs.io.stream_adev``).

    Returns
    -------
    Resampled
        ``samples``, ``fs``, ``segment_starts``, ``segments()`` and ``timing`` (with
        ``timing.repair`` counting every sample dropped, merged or filled).

    Raises
    ------
    AllanError
        Bad timestamps (see :func:`check`), ``samples`` not 1-D/2-D or not one row per stamp,
        NaN/inf in ``samples``, ``fs`` not positive, unknown option strings, rejected
        duplicates or backward stamps.

    Notes
    -----
    Each output sample is ``(θ(g[j+1]) - θ(g[j])) · fs`` with ``θ`` the piecewise-linear
    integral through the exact values at the stamps, computed as a sum of overlaps so the
    precision does not depend on record length or DC level. The first sample of a segment (and
    the sample after a gap) covers one input period. Linear interpolation of θ smooths white
    noise at short τ: the AVAR is low by ``3 N² v̄ / τ²`` (docs/theory.md §5.2 (d)); ``repair``
    reports ``v̄`` (``bridge_var_s``) and ``N²`` per axis (``white_psd``), and
    ``allanrs.adev(samples, t=t)`` adds the correction back.

    Examples
    --------
    A constant rate survives jitter, a dropped sample and a repeated stamp exactly:

    >>> import numpy as np, allanrs as ar
    >>> rng = np.random.default_rng(1)
    >>> t = np.cumsum(0.001 * (1 + rng.uniform(-0.05, 0.05, 5000)))
    >>> y = np.full(t.size, 0.25)
    >>> t, y = np.delete(t, 100), np.delete(y, 100)
    >>> t, y = np.insert(t, 300, t[300]), np.insert(y, 300, y[300])
    >>> r = ar.resample(t, y)
    >>> round(r.fs, 1), r.segment_starts.tolist(), bool(np.allclose(r.samples, 0.25))
    (1000.3, [0], True)
    >>> rep = r.timing.repair
    >>> rep.duplicates_dropped, rep.gaps_filled, rep.n_out
    (1, 1, 5000)
    """
    a = _as_times(t, unit)
    y = np.asarray(samples, dtype=np.float64) if not isinstance(samples, np.ndarray) else samples
    if y.dtype.kind not in "fiu":
        raise AllanError(f"`samples` must hold real numbers, got dtype {y.dtype}")
    if y.ndim not in (1, 2):
        raise AllanError(f"`samples` must be 1-D (N,) or 2-D (N, k), got shape {y.shape}")
    squeeze = y.ndim == 1
    y2 = np.ascontiguousarray(y.reshape(y.shape[0], -1), dtype=np.float64)
    if y2.shape[0] != a.shape[0]:
        raise AllanError(
            f"`samples` must have one row per timestamp: got {a.shape[0]} timestamps and {y2.shape[0]} rows"
        )
    dt_arr = None
    if dt is not None:
        dt_arr = np.ascontiguousarray(np.asarray(dt, dtype=np.float64)).ravel()
        if dt_arr.shape[0] != a.shape[0]:
            raise AllanError(
                f"`dt` must have one interval per timestamp: got {a.shape[0]} timestamps "
                f"and {dt_arr.shape[0]} intervals"
            )
    if timing is not None and not isinstance(timing, TimingReport):
        raise AllanError(f"`timing` must be a TimingReport from allanrs.timing.check, got {type(timing)!r}")
    report = check(a, unit, nominal_fs=nominal_fs, gap_factor=gap_factor) if timing is None else timing
    input_dt = report.fit_period_s
    if time_base == "auto":
        base = {"resample": "timestamps", "mean_rate": "mean_rate"}.get(report.time_base, "index")
    else:
        base = time_base
    if base == "mean_rate":
        out_fs = report.mean_rate_hz if fs is None else positive("fs", fs)
        return _at_mean_rate(y2, squeeze, out_fs, sampling, report)
    out_fs = report.fit_rate_hz if fs is None else positive("fs", fs)
    gap = 4.0 * input_dt if split_gap is None else positive("split_gap", split_gap)
    d = _core.resample(
        a,
        y2,
        dt=dt_arr,
        unit=unit,
        fs=out_fs,
        input_dt=input_dt,
        sampling=sampling,
        time_base=base,
        gap_threshold=float(gap_factor) * input_dt,
        split_gap=gap,
        duplicates=duplicates,
        out_of_order=out_of_order,
    )
    rep: dict[str, Any] = {**d["report"], "white_psd": tuple(d["report"]["white_psd"])}
    values = d["values"]
    return Resampled(
        samples=values[:, 0] if squeeze else values,
        fs=out_fs,
        segment_starts=d["segment_starts"].astype(np.int64),
        sampling=sampling,
        time_base=base,
        timing=replace(report, repair=ResampleReport(**rep)),
    )


def _at_mean_rate(y2: np.ndarray, squeeze: bool, fs: float, sampling: str, report: TimingReport) -> Resampled:
    """Every row one sample at ``fs`` (the ``"mean_rate"`` time base of :func:`resample`)."""
    if sampling not in ("average", "point", "delta"):
        raise AllanError(f"`sampling` must be 'average', 'point' or 'delta', got {sampling!r}")
    bad = np.flatnonzero(~np.isfinite(y2).all(axis=1))
    if bad.size:
        raise AllanError(f"`samples` holds NaN or inf in {bad.size} rows (first at row {bad[0]})")
    values = y2 * fs if sampling == "delta" else y2
    n, k = y2.shape
    repeated = int(np.count_nonzero((y2[1:] == y2[:-1]).all(axis=1)))
    rep = ResampleReport(
        n_in=n,
        n_out=n,
        n_segments=1,
        duplicates_dropped=0,
        duplicates_merged=0,
        out_of_order_dropped=0,
        out_of_order_splits=0,
        gaps_filled=0,
        filled_time_s=0.0,
        gaps_split=0,
        split_time_s=0.0,
        discarded_time_s=0.0,
        increments_replaced=0,
        repeated_payloads=repeated,
        bridge_var_s=0.0,
        white_psd=(math.nan,) * k,
    )
    return Resampled(
        samples=values[:, 0] if squeeze else values,
        fs=fs,
        segment_starts=np.zeros(1, dtype=np.int64),
        sampling=sampling,
        time_base="mean_rate",
        timing=replace(report, repair=rep),
    )


RepairMode = Literal["auto", "none", "resample"]


def repair_action(mode: RepairMode, report: TimingReport) -> str:
    """What a timing repair does with a record, from its check (docs/theory.md §5.3 step 4).

    The rule of the CLI and of ``allanrs.io.stream_adev``, computed by the same Rust function
    (``timing::repair::decide``):
    ``"none"`` for ``mode="none"`` or a clean periodic clock (no defect): the samples are used
    as they are; ``"resample"`` for ``mode="resample"`` or real interval variation
    (``time_base == "resample"``): integrate, interpolate at uniform times, difference;
    ``"mean_rate"`` for buffered stamps (``time_base == "mean_rate"``): every row one sample at
    the mean rate of the plain-index line; ``"index"`` otherwise (timestamp jitter on a uniform
    clock, or a uniform clock with gaps, duplicates or bursts): each sample in its own cell at
    the fitted period, gaps filled or split, duplicates merged.

    Examples
    --------
    >>> import numpy as np, allanrs as ar
    >>> ar.timing.repair_action("auto", ar.timing.check(np.arange(1000) * 0.004))
    'none'
    >>> rng = np.random.default_rng(0)
    >>> t = np.cumsum(0.004 * (1 + rng.uniform(-0.05, 0.05, 1000)))
    >>> ar.timing.repair_action("auto", ar.timing.check(t))
    'resample'
    """
    if mode not in ("auto", "none", "resample"):
        raise AllanError(f"`repair` must be 'auto', 'none' or 'resample', got {mode!r}")
    return _core.repair_action(mode, bool(report.defects), report.time_base)
