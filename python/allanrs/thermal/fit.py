"""``thermal_fit``: the bias-versus-temperature polynomial per axis (docs/theory.md §16).

The numbers come from the Rust core (``allan_core::thermal``): block means, the weighted fit in
PX4's form with AR(1)-inflated uncertainties, the hysteresis test, the monotonic (collinear)
flag and the compensation. This module checks the arguments, computes the ADEV and the fitted
K before and after the compensation (with :func:`allanrs.adev` and :func:`allanrs.fit`), and
wraps everything in :class:`ThermalFit`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any, cast

import numpy as np
import numpy.typing as npt

from .. import _core
from .._utils.plain import attrs
from .._utils.records import from_core
from .._utils.units import default_axes, default_units
from .._utils.validate import axis_named, positive
from ..diagnose.explain import temperature_finding
from ..estimate import adev
from ..exceptions import AllanError
from ..io.recording import ImuRecording
from ..model import NoiseModel, NoiseModelSet, fit
from ..result import AllanResult
from .px4 import px4_params_text
from .span import covered_span

K_TERMS = ("white", "flicker", "rrw")
#: Fewest blocks for a thermal or hysteresis claim (``allan_core::thermal::MIN_BLOCKS_FOR_CLAIM``,
#: docs/theory.md §16.2), for the summary's wording only: the core applies it.
MIN_BLOCKS_FOR_CLAIM = 32


@dataclass(frozen=True)
class Hysteresis:
    """Heating versus cooling on one axis (docs/theory.md §16.3).

    ``width`` is the heating-minus-cooling bias at the same temperature (axis unit), with its
    one-sigma ``width_sigma``, ``z`` and two-sided ``p_value``; ``detected`` when
    ``p_value < alpha``. ``testable`` is False (and ``reason`` says why) when the record has no
    heating or no cooling branch, or the two share too little temperature.
    """

    testable: bool
    reason: str
    width: float
    width_sigma: float
    z: float
    p_value: float
    detected: bool

    def verdict(self) -> str:
        """``"detected"``, ``"not detected"`` or ``"not testable"``."""
        if not self.testable:
            return "not testable"
        return "detected" if self.detected else "not detected"

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python copy."""
        return {**self.__dict__, "verdict": self.verdict()}


@dataclass(frozen=True, repr=False, eq=False)
class AxisThermal:
    """The thermal polynomial of one axis in PX4's form (docs/theory.md §16.1).

    ``x[j]`` is the coefficient of ``(T - t_ref)^j`` (unit of the axis per °C^j), ``sigma[j]``
    its one-sigma uncertainty, ``cov`` the 4 × 4 covariance; ``degree`` is the degree kept (the
    coefficients above it are 0). ``inflation`` is the factor the covariance was inflated by for
    correlated noise (batch means of the residuals). ``significant``: the Wald test of
    ``x1..x_degree`` against zero gives ``p_value < alpha``. ``span`` is the change of the bias
    over ``[t_min, t_max]``. ``k_raw`` and ``k_compensated`` are the rate-random-walk K fitted
    (white + flicker + rrw) before and after subtracting the polynomial, with one-sigma
    ``k_raw_sigma`` / ``k_compensated_sigma``; NaN when not computed.
    """

    axis: str
    unit: str
    x: npt.NDArray[np.float64]
    sigma: npt.NDArray[np.float64]
    cov: npt.NDArray[np.float64]
    degree: int
    noise_sigma: float
    ar1: float
    inflation: float
    wald_chi2: float
    p_value: float
    significant: bool
    span: float
    r2: float
    hysteresis: Hysteresis
    k_raw: float = math.nan
    k_raw_sigma: float = math.nan
    k_compensated: float = math.nan
    k_compensated_sigma: float = math.nan

    @property
    def k_range(self) -> tuple[float, float]:
        """(smallest, largest) of the K fitted with and without the compensation."""
        ks = [k for k in (self.k_raw, self.k_compensated) if math.isfinite(k)]
        return (min(ks), max(ks)) if ks else (math.nan, math.nan)

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python copy (for result.json)."""
        d = {k: v for k, v in self.__dict__.items() if k != "hysteresis"}
        d.update(x=self.x.tolist(), sigma=self.sigma.tolist(), cov=self.cov.tolist())
        d["hysteresis"] = self.hysteresis.to_dict()
        d["k_range"] = list(self.k_range)
        return d

    def __repr__(self) -> str:
        coef = ", ".join(
            f"x{j} = {v:.3e} ± {s:.2g}" for j, (v, s) in enumerate(zip(self.x, self.sigma, strict=True))
        )
        return (
            f"AxisThermal({self.axis}: {coef} {self.unit}/°C^j; span {self.span:.3g} {self.unit}, "
            f"p = {self.p_value:.2g}, hysteresis {self.hysteresis.verdict()})"
        )


@dataclass(frozen=True, repr=False, eq=False)
class ThermalFit:
    """Bias versus temperature of every axis of a recording (:func:`thermal_fit`).

    Attributes
    ----------
    axes : tuple of AxisThermal
        One per axis, in the input's order.
    t_ref, t_min, t_max : float
        ``TREF`` (PX4: the midpoint), ``TMIN``, ``TMAX`` in °C.
    degree : int
        Largest polynomial degree (PX4: 3); each axis's own is ``AxisThermal.degree``.
    block_s : float
        Length of the averaged blocks the polynomial was fitted to, s.
    n_used, n_no_temperature : int
        Samples with a temperature, and without (left out; outside the channel's span).
    monotonic, collinear : bool
        The temperature only rises (``direction`` +1) or only falls (−1) over the record; then
        the thermal polynomial is collinear with time and cannot be told apart from a slow drift
        or random walk (``k_range`` is what that leaves).
    blocks : dict
        ``t_s``, ``temperature``, ``count``, ``means`` (B, k) of the blocks, and ``branch``
        (+1 heating, −1 cooling, 0 neither).
    adev_raw, adev_compensated : AllanResult or None
        ADEV of the covered span before and after the compensation (None when not computed).
    source : dict
        Where the temperature came from (``ImuRecording.source["temperature"]``) and the topic.
    """

    axes: tuple[AxisThermal, ...]
    t_ref: float
    t_min: float
    t_max: float
    degree: int
    block_s: float
    alpha: float
    n_used: int
    n_no_temperature: int
    monotonic: bool
    direction: int
    collinear: bool
    segment_temperature: tuple[float, ...]
    blocks: dict[str, np.ndarray] = field(default_factory=dict)
    adev_raw: AllanResult | None = None
    adev_compensated: AllanResult | None = None
    source: dict[str, Any] = field(default_factory=dict)

    @property
    def temperature_driven(self) -> bool:
        """Any axis's bias depends significantly on temperature."""
        return any(a.significant for a in self.axes)

    def axis(self, name: str) -> AxisThermal:
        """The fit of axis ``name``."""
        return axis_named(self.axes, name)

    def polys(self) -> list[tuple[float, float, float, list[float]]]:
        """``(TREF, TMIN, TMAX, [x0..x3])`` per axis (the core's form)."""
        return [(self.t_ref, self.t_min, self.t_max, a.x.tolist()) for a in self.axes]

    def offset(self, temperature: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """(N, k) thermal offset of every axis at ``temperature`` (°C; clipped to
        ``[t_min, t_max]`` as PX4 does)."""
        c = np.ascontiguousarray(temperature, dtype=np.float64).reshape(-1)
        zeros = np.zeros((c.size, len(self.axes)))
        return _core.thermal_compensate(zeros, c, self.polys(), sign=-1.0)

    def compensate(self, data: ImuRecording | npt.ArrayLike, temperature: npt.ArrayLike | None = None) -> Any:
        """Subtract the fitted polynomial: an :class:`ImuRecording` (its own temperature; axes
        matched by name) or an (N, k) array with ``temperature`` (N,) in °C.

        Raises
        ------
        AllanError
            A NaN temperature (those samples cannot be compensated), mismatched axes or lengths.
        """
        if isinstance(data, ImuRecording):
            if data.temperature is None:
                raise AllanError("the recording has no temperature channel to compensate with")
            if tuple(data.axes) != tuple(a.axis for a in self.axes):
                raise AllanError(
                    f"the recording's axes {data.axes} differ from the fit's "
                    f"{tuple(a.axis for a in self.axes)}"
                )
            out = self.compensate(data.samples, data.temperature)
            k = 3 if data.gyro is not None else 0
            return replace(
                data,
                gyro=out[:, :3] if data.gyro is not None else None,
                accel=out[:, k : k + 3] if data.accel is not None else None,
                source={**data.source, "thermal_compensation": {"t_ref": self.t_ref, "degree": self.degree}},
            )
        if temperature is None:
            raise AllanError("`temperature` (°C per sample) is required to compensate an array")
        y = np.asarray(data, dtype=np.float64)
        one = y.ndim == 1
        y2 = np.ascontiguousarray(y.reshape(-1, 1) if one else y)
        c = np.ascontiguousarray(temperature, dtype=np.float64).reshape(-1)
        out = _core.thermal_compensate(y2, c, self.polys())
        return out[:, 0] if one else out

    def px4_params(self, instance: int = 0, **kwargs: Any) -> str:
        """The fit as a PX4 parameter file (QGroundControl's ``.params`` format); see
        :func:`allanrs.thermal.px4_params_text`."""
        return px4_params_text(self, instance, **kwargs)

    def findings(self) -> list[str]:
        """The "temperature-driven bias" finding of every significant axis (cause and fix)."""
        return [
            temperature_finding(a.axis, a.span, a.unit, self.t_min, self.t_max, a.p_value, self.collinear)
            for a in self.axes
            if a.significant
        ]

    def by_sensor(self) -> dict[str, list[AxisThermal]]:
        """The axes per sensor, in their order: ``gyro``, ``accel`` (the name before ``_``), or
        ``axes`` for unnamed ones."""
        groups: dict[str, list[AxisThermal]] = {}
        for a in self.axes:
            groups.setdefault(a.axis.split("_")[0] if "_" in a.axis else "axes", []).append(a)
        return groups

    def summary_lines(self) -> list[str]:
        """One line per sensor (gyro, accel, or the axes when unnamed)."""
        out = []
        rng = f"{self.t_min:.1f}–{self.t_max:.1f} °C"
        for name, axs in self.by_sensor().items():
            sig = [a for a in axs if a.significant]
            if sig:
                spans = ", ".join(f"{a.axis.split('_')[-1]} {a.span:.2g}" for a in sig)
                head = (
                    f"thermal {name}: {rng}, temperature-driven bias on {len(sig)}/{len(axs)} axes "
                    f"({p_bound(max(a.p_value for a in sig))}), change over the range {spans} {axs[0].unit}"
                )
            else:
                p_min = min(a.p_value for a in axs)
                n_blocks = int(self.blocks.get("t_s", np.zeros(0)).size)
                head = (
                    f"thermal {name}: {rng}, no significant temperature dependence "
                    f"(smallest p = {p_min:.2g} on {n_blocks} blocks"
                    + (
                        f"; no claim under {MIN_BLOCKS_FOR_CLAIM} blocks)"
                        if n_blocks < MIN_BLOCKS_FOR_CLAIM
                        else ")"
                    )
                )
            hys = {a.hysteresis.verdict() for a in axs}
            head += "; hysteresis " + "/".join(sorted(hys))
            if self.collinear:
                ks = [a.k_range for a in axs if math.isfinite(a.k_range[0])]
                hi = max((k[1] for k in ks), default=0.0)
                if hi > 0:
                    lo = min(k[0] for k in ks)
                    way = "warm-up" if self.direction > 0 else "cool-down"
                    head += (
                        f"; monotonic {way}: K between {lo:.2g} and {hi:.2g} "
                        "(thermal vs random walk not separable)"
                    )
                else:
                    head += "; monotonic: thermal drift and random walk not separable"
            out.append(head)
        return out

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python copy (for result.json): no block arrays, no ADEV curves."""
        names = (
            "t_ref_c t_min_c t_max_c degree block_s alpha n_used n_no_temperature monotonic direction "
            "collinear temperature_driven segment_temperature_c axes findings source"
        )
        return attrs(
            self,
            names,
            t_ref_c=self.t_ref,
            t_min_c=self.t_min,
            t_max_c=self.t_max,
            segment_temperature_c=list(self.segment_temperature),
            axes={a.axis: a.to_dict() for a in self.axes},
            findings=self.findings(),
            source=dict(self.source),
        )

    def __repr__(self) -> str:
        head = (
            f"ThermalFit({len(self.axes)} axes, {self.t_min:.2f}–{self.t_max:.2f} °C, "
            f"TREF {self.t_ref:.2f} °C, "
            f"degree {self.degree}, {self.blocks.get('t_s', np.zeros(0)).size} blocks of {self.block_s:.3g} s"
            + (", monotonic: collinear with time" if self.collinear else "")
            + ")"
        )
        return "\n".join([head, *("  " + repr(a) for a in self.axes)])


def p_bound(p: float) -> str:
    """``p ≤ 0.0003``, or ``p < 1e-15`` where double precision cannot resolve it."""
    return "p < 1e-15" if p < 1e-15 else f"p ≤ {p:.1g}"


def _inputs(
    data: ImuRecording | npt.ArrayLike,
    temperature: npt.ArrayLike | None,
    t: npt.ArrayLike | None,
    fs: float | None,
    axes: Sequence[str] | None,
    units: Sequence[str] | None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, tuple[str, ...], tuple[str, ...], dict[str, Any]]:
    """(t_s, temperature, samples (N, k), axes, units, source) from a recording or arrays."""
    if isinstance(data, ImuRecording):
        if temperature is None and data.temperature is None:
            why = (data.source.get("temperature") or {}).get("absent", "the source has none")
            raise AllanError(f"the recording has no temperature channel ({why}): nothing thermal to fit")
        c = data.temperature if temperature is None else temperature
        src = {"temperature": data.source.get("temperature"), "topic": data.source.get("topic")}
        return data.t, np.asarray(c, dtype=np.float64), data.samples, data.axes, data.axis_units, src
    if temperature is None:
        raise AllanError("`temperature` (°C per sample) is required with array data")
    y = np.asarray(data, dtype=np.float64)
    if y.ndim == 1:
        y = y.reshape(-1, 1)
    if y.ndim != 2:
        raise AllanError(f"`data` must be (N,) or (N, k), got shape {y.shape}")
    n, k = y.shape
    if t is None:
        if fs is None:
            raise AllanError("give the sample times `t` (s) or the sample rate `fs` (Hz)")
        ts = np.arange(n) / positive("fs", fs, "a finite sample rate > 0 Hz")
    else:
        ts = np.asarray(t, dtype=np.float64).reshape(-1)
        ts = ts - ts[0] if ts.size else ts
    ax = tuple(axes) if axes is not None else default_axes(k)
    un = tuple(units) if units is not None else default_units(k)
    if len(ax) != k or len(un) != k:
        raise AllanError(f"`axes` and `units` need {k} names each, got {len(ax)} and {len(un)}")
    return ts, np.asarray(temperature, dtype=np.float64).reshape(-1), y, ax, un, {}


def _k(model: NoiseModel | NoiseModelSet, axis: str) -> tuple[float, float]:
    m = model.axis(axis) if isinstance(model, NoiseModelSet) else model
    return float(m.params.get("rrw", math.nan)), float(m.sigmas.get("rrw", math.nan))


def thermal_fit(
    data: ImuRecording | npt.ArrayLike,
    temperature: npt.ArrayLike | None = None,
    *,
    t: npt.ArrayLike | None = None,
    fs: float | None = None,
    axes: Sequence[str] | None = None,
    units: Sequence[str] | None = None,
    degree: int = 3,
    auto_degree: bool = True,
    block_s: float | None = None,
    t_ref: float | None = None,
    slope_window_s: float = 30.0,
    alpha: float = 1e-3,
    noise_check: bool = True,
) -> ThermalFit:
    """Fit the bias of every axis against temperature, in PX4's thermal-calibration form.

    Parameters
    ----------
    data : ImuRecording or (N,) / (N, k) array_like
        A recording with a temperature channel (:attr:`ImuRecording.temperature`), or samples.
    temperature : (N,) array_like, optional
        °C per sample (required with arrays; NaN where unknown: left out and counted).
    t, fs : optional
        Sample times in s, or the sample rate in Hz (arrays only).
    axes, units : sequence of str, optional
        Names and units of the columns (arrays only).
    degree : {1, 2, 3}
        Largest polynomial degree (PX4: 3).
    auto_degree : bool
        Lower the degree per axis while its highest coefficient is not significant at ``alpha``
        (the PX4 form then carries zeros above it); False keeps ``degree``.
    block_s : float, optional
        Length of the averaged blocks, s (default ``max(1 s, duration / 2000)``).
    t_ref : float, optional
        Reference temperature, °C (default the midpoint of the range, as PX4).
    slope_window_s : float
        Window of the temperature slope that marks heating and cooling, s.
    alpha : float
        Significance level of the thermal and hysteresis tests.
    noise_check : bool
        Also compute the ADEV before/after the compensation and K fitted on each (the range of
        K that the collinearity of a warm-up leaves).

    Returns
    -------
    ThermalFit

    Raises
    ------
    AllanError
        No temperature, a constant temperature, too few blocks, NaN data, bad options.

    Examples
    --------
    >>> import numpy as np, allanrs as ar
    >>> rng = np.random.default_rng(0)
    >>> t = np.arange(72_000) / 20.0
    >>> temp = 40 + 10 * np.sin(2 * np.pi * t / 1200)
    >>> y = 1e-3 * (temp - 40) + 1e-3 * rng.standard_normal(t.size)
    >>> f = ar.thermal_fit(y, temp, fs=20.0, degree=1, noise_check=False)
    >>> round(float(f.axes[0].x[1]) / 1e-3, 2), f.axes[0].significant, f.collinear
    (1.0, True, False)
    """
    ts, c, y, ax, un, src = _inputs(data, temperature, t, fs, axes, units)
    if c.shape != (y.shape[0],) or ts.shape != (y.shape[0],):
        raise AllanError(
            f"`temperature` and `t` need one value per sample: {y.shape[0]} samples, "
            f"{c.size} temperatures, {ts.size} times"
        )
    out = _core.thermal_fit(
        np.ascontiguousarray(ts),
        np.ascontiguousarray(c),
        np.ascontiguousarray(y),
        degree=int(degree),
        auto_degree=bool(auto_degree),
        block_s=0.0 if block_s is None else positive("block_s", block_s, "a block length > 0 s"),
        t_ref=math.nan if t_ref is None else float(t_ref),
        slope_window_s=float(slope_window_s),
        alpha=float(alpha),
    )
    b = out["blocks"]
    blocks = {**b, "branch": out["branch"]}
    axs = []
    for name, unit, d in zip(ax, un, out["axes"], strict=True):
        h = from_core(Hysteresis, d["hysteresis"])
        axs.append(from_core(AxisThermal, d, axis=name, unit=unit, hysteresis=h))
    res = from_core(
        ThermalFit,
        out,
        axes=tuple(axs),
        degree=int(degree),
        alpha=float(alpha),
        blocks=cast(dict[str, np.ndarray], blocks),
        source=src,
    )
    return _with_noise_check(res, ts, c, y, ax, un) if noise_check else res


def _with_noise_check(
    f: ThermalFit, ts: np.ndarray, c: np.ndarray, y: np.ndarray, ax: tuple[str, ...], un: tuple[str, ...]
) -> ThermalFit:
    """ADEV and K of the covered span before and after the compensation (at the span's mean
    rate: the timing repair is the analysis's business, not this check's)."""
    span = covered_span(c)
    ys, cs, tt = y[span], c[span], ts[span]
    dur = float(tt[-1] - tt[0]) if tt.size >= 2 else 0.0
    if dur <= 0:
        return f
    rate = (tt.size - 1) / dur
    comp = f.compensate(ys, cs)
    kw: dict[str, Any] = {"axes": ax, "units": un}
    raw_res, comp_res = adev(ys, rate, **kw), adev(comp, rate, **kw)
    axs = list(f.axes)
    try:
        m_raw, m_comp = fit(raw_res, terms=K_TERMS), fit(comp_res, terms=K_TERMS)
    except AllanError:  # too short a record for three terms: the ADEV alone is reported
        return replace(f, adev_raw=raw_res, adev_compensated=comp_res)
    for i, a in enumerate(axs):
        (kr, kr_s), (kc, kc_s) = _k(m_raw, a.axis), _k(m_comp, a.axis)
        axs[i] = replace(a, k_raw=kr, k_raw_sigma=kr_s, k_compensated=kc, k_compensated_sigma=kc_s)
    return replace(f, axes=tuple(axs), adev_raw=raw_res, adev_compensated=comp_res)
