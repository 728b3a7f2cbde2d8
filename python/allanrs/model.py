"""Noise models: IEEE 952 terms with exact AVAR(τ), a weighted fit, and the classic read-off.

A :class:`NoiseModel` is a list of term names with (once fitted) their parameters. Fitting never
changes a model; it returns a new one, so a model can be extended and refitted::

    model = ar.fit(res, terms=["white", "flicker", "rrw"])
    better = model.add("ramp").fit(res)

Term names and their parameters (SI, for a rate in u/s such as rad/s or m/s²):

============== ================================= ==========================================
term           ``params`` key(s)                  meaning, unit
============== ================================= ==========================================
quantization   ``quantization`` (Q)               white angle noise, u·s (rad, m/s)
white          ``white`` (N)                      angle/velocity random walk, u/√Hz
flicker        ``flicker`` (B)                    bias instability (IEEE B, floor 0.664 B), u
rrw            ``rrw`` (K)                        rate random walk, u/√s (= u·s⁻¹/√Hz)
ramp           ``ramp`` (R)                       rate ramp, u/s
sinusoid       ``sinusoid_amplitude`` (Ω0, peak), periodic disturbance, u and Hz
               ``sinusoid_frequency`` (f0)
gauss_markov   ``gauss_markov_sigma`` (σ),        first-order Markov, u and s
               ``gauss_markov_tau`` (Tc)
============== ================================= ==========================================
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
import numpy.typing as npt

from . import _core
from .exceptions import AllanError
from .result import AllanResult

if TYPE_CHECKING:
    from .diagnose import Comparison

TERM_NAMES: tuple[str, ...] = ("quantization", "white", "flicker", "rrw", "ramp", "sinusoid", "gauss_markov")
PARAM_KEYS: dict[str, tuple[str, ...]] = {
    "quantization": ("quantization",),
    "white": ("white",),
    "flicker": ("flicker",),
    "rrw": ("rrw",),
    "ramp": ("ramp",),
    "sinusoid": ("sinusoid_amplitude", "sinusoid_frequency"),
    "gauss_markov": ("gauss_markov_sigma", "gauss_markov_tau"),
}
SYMBOLS: dict[str, str] = {
    "quantization": "Q",
    "white": "N",
    "flicker": "B",
    "rrw": "K",
    "ramp": "R",
    "sinusoid_amplitude": "Ω0",
    "sinusoid_frequency": "f0",
    "gauss_markov_sigma": "σ",
    "gauss_markov_tau": "Tc",
}
DEFAULT_TERMS: tuple[str, ...] = ("white", "flicker", "rrw")
_KEY_TO_TERM = {k: t for t, keys in PARAM_KEYS.items() for k in keys}


def _check_terms(terms: Sequence[str] | str) -> tuple[str, ...]:
    if isinstance(terms, str):
        terms = [terms]
    out: list[str] = []
    for t in terms:
        if t not in TERM_NAMES:
            allowed = ", ".join(repr(n) for n in TERM_NAMES)
            raise AllanError(f"`terms` must name terms among {allowed}, got {t!r}")
        if t in out:
            raise AllanError(f"`terms` must not repeat a term, got {t!r} twice")
        out.append(t)
    if not out:
        raise AllanError("`terms` must name at least one term, got an empty list")
    return tuple(out)


def param_unit(key: str, unit: str) -> str:
    """Unit of parameter ``key`` for a rate measured in ``unit`` (e.g. "rad/s", "m/s^2").

    Examples
    --------
    >>> from allanrs.model import param_unit
    >>> param_unit("white", "rad/s"), param_unit("rrw", "m/s^2"), param_unit("quantization", "rad/s")
    ('rad/s/√Hz', 'm/s^3/√Hz', 'rad')
    """
    u = unit or "u"
    integrated = {"rad/s": "rad", "m/s^2": "m/s", "deg/s": "deg"}.get(u, f"{u}·s")
    per_s = {"rad/s": "rad/s^2", "m/s^2": "m/s^3", "deg/s": "deg/s^2"}.get(u, f"{u}/s")
    return {
        "quantization": integrated,
        "white": f"{u}/√Hz",
        "flicker": u,
        "rrw": f"{per_s}/√Hz",
        "ramp": per_s,
        "sinusoid_amplitude": u,
        "sinusoid_frequency": "Hz",
        "gauss_markov_sigma": u,
        "gauss_markov_tau": "s",
    }[key]


def _term_tuples(terms: Sequence[str], params: Mapping[str, float]) -> list[tuple[str, float, float]]:
    """(name, value, theta) per term for the Rust core."""
    out = []
    for t in terms:
        keys = PARAM_KEYS[t]
        value = float(params.get(keys[0], 0.0))
        theta = float(params.get(keys[1], 0.0)) if len(keys) == 2 else 0.0
        out.append((t, value, theta))
    return out


@dataclass(frozen=True, repr=False, eq=False)
class NoiseModel:
    """A noise model of one axis: a list of terms and, once fitted, their parameters.

    Parameters
    ----------
    term_names : sequence of str
        Terms among ``quantization, white, flicker, rrw, ramp, sinusoid, gauss_markov``.
    params : mapping of str to float, optional
        Parameter values in SI units (keys in the module table). Empty for an unfitted model.
    sigmas : mapping of str to float, optional
        One-sigma uncertainties of ``params`` (a one-sigma upper bound for a term at zero).
    axis, unit : str
        Axis name and rate unit of the data the model describes.
    fit_info : mapping, optional
        How the fit went: ``chi2``, ``n_used``, ``n_nonfinite`` (NaN/inf points skipped),
        ``n_outside`` (outside ``tau_range``), ``n_params``, ``edf_known``, ``n_eff``
        (octave-equivalent points; χ² has ``n_eff - n_params`` dof), ``inflation``
        (points per octave-equivalent), ``scale`` (residual variance scale, 1 with known EDFs),
        ``tau_range``, ``at_zero`` (terms the data do not support).

    Examples
    --------
    >>> import allanrs as ar
    >>> m = ar.NoiseModel(["white", "rrw"], params={"white": 1e-3, "rrw": 1e-5})
    >>> m.terms, float(m.adev(1.0)) ** 2 == 1e-6 + 1e-10 / 3
    (['white', 'rrw'], True)
    >>> m.add("gauss_markov").terms
    ['white', 'rrw', 'gauss_markov']
    """

    term_names: tuple[str, ...]
    params: dict[str, float] = field(default_factory=dict)
    sigmas: dict[str, float] = field(default_factory=dict)
    axis: str = "x"
    unit: str = ""
    fit_info: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "term_names", _check_terms(self.term_names))
        unknown = [k for k in self.params if _KEY_TO_TERM.get(k) not in self.term_names]
        if unknown:
            raise AllanError(
                f"`params` has key(s) {unknown} that belong to no term of {list(self.term_names)}"
            )
        object.__setattr__(self, "params", {k: float(v) for k, v in self.params.items()})

    # -- construction -------------------------------------------------------------------------
    @classmethod
    def from_params(cls, params: Mapping[str, float], *, axis: str = "x", unit: str = "") -> NoiseModel:
        """A model whose terms are those named by the keys of ``params`` (SI units).

        Examples
        --------
        >>> import allanrs as ar
        >>> params = {"white": 2e-4, "sinusoid_amplitude": 1e-3, "sinusoid_frequency": 5.0}
        >>> ar.NoiseModel.from_params(params).terms
        ['white', 'sinusoid']
        """
        terms: list[str] = []
        for k in params:
            if k not in _KEY_TO_TERM:
                allowed = ", ".join(repr(x) for x in _KEY_TO_TERM)
                raise AllanError(f"`params` keys must be among {allowed}, got {k!r}")
            if _KEY_TO_TERM[k] not in terms:
                terms.append(_KEY_TO_TERM[k])
        for t in terms:
            missing = [k for k in PARAM_KEYS[t] if k not in params]
            if missing:
                raise AllanError(f"`params` for term {t!r} must also give {missing}")
        return cls(tuple(terms), params=dict(params), axis=axis, unit=unit)

    @property
    def terms(self) -> list[str]:
        """Term names, in model order."""
        return list(self.term_names)

    @property
    def is_fitted(self) -> bool:
        """True when every term has its parameters."""
        return all(k in self.params for t in self.term_names for k in PARAM_KEYS[t])

    def add(self, term: str) -> NoiseModel:
        """A new, unfitted model with ``term`` appended (existing values kept as starting points).

        Raises
        ------
        AllanError
            Unknown term, or a term already in the model.
        """
        (name,) = _check_terms([term])
        if name in self.term_names:
            raise AllanError(f"`term` {name!r} is already in the model {self.terms}")
        return NoiseModel(
            (*self.term_names, name),
            params={},
            axis=self.axis,
            unit=self.unit,
            fit_info={"start": dict(self.params)},
        )

    def fit(
        self, result: AllanResult, *, tau_range: tuple[float, float] | None = None, bootstrap: int = 0
    ) -> NoiseModel:
        """Fit this model's terms to a one-axis ``result``; returns a new :class:`NoiseModel`.

        See :func:`allanrs.fit` for the method and ``bootstrap``.
        """
        if result.n_axes != 1:
            raise AllanError(
                f"`result` has {result.n_axes} axes {list(result.axes)}; fit one with result.axis(name) "
                "or use allanrs.fit(result, terms) for every axis"
            )
        start = {**self.fit_info.get("start", {}), **self.params}
        model = _fit_axis(result, 0, self.term_names, tau_range, start)
        return _bootstrap(model, result, tau_range, int(bootstrap)) if bootstrap else model

    def compare(self, result: AllanResult, *, tau_range: tuple[float, float] | None = None) -> Comparison:
        """Compare this fitted model with ``result``: see :func:`allanrs.diagnose.compare`."""
        from .diagnose import compare

        return compare(self, result, tau_range=tau_range)

    # -- evaluation ---------------------------------------------------------------------------
    def _require_fitted(self) -> None:
        if not self.is_fitted:
            raise AllanError(f"the model {self.terms} has no parameters yet; call .fit(result) first")

    def avar(self, tau: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Allan variance of the model at ``tau`` (s), in (unit)²; same shape as ``tau``."""
        self._require_fitted()
        t = np.asarray(tau, dtype=np.float64)
        flat = np.ascontiguousarray(t.ravel())
        return _core.model_avar(_term_tuples(self.term_names, self.params), flat).reshape(t.shape)

    def adev(self, tau: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Allan deviation of the model at ``tau`` (s), in the rate unit."""
        return np.sqrt(self.avar(tau))

    def components(self, tau: npt.ArrayLike) -> dict[str, npt.NDArray[np.float64]]:
        """AVAR of each term alone at ``tau`` (s): ``{term: array}`` (they add up to :meth:`avar`)."""
        self._require_fitted()
        t = np.ascontiguousarray(np.asarray(tau, dtype=np.float64).ravel())
        shape = np.shape(tau)
        return {
            name: _core.model_avar([tup], t).reshape(shape)
            for name, tup in zip(self.term_names, _term_tuples(self.term_names, self.params), strict=True)
        }

    def kalibr(self) -> dict[str, float]:
        """Kalibr ``imu.yaml`` continuous-time values (THEORY.md §3).

        ``*_noise_density`` = N (u/√Hz) and ``*_random_walk`` = K (u·s⁻¹/√Hz), named for a
        gyroscope (rad/s) or accelerometer (m/s²) axis, ``noise_density``/``random_walk``
        otherwise. A term not in the model gives 0. Kalibr has no bias-instability term.

        Examples
        --------
        >>> import allanrs as ar
        >>> ar.NoiseModel.from_params({"white": 1.7e-4, "rrw": 2e-5}, unit="rad/s").kalibr()
        {'gyroscope_noise_density': 0.00017, 'gyroscope_random_walk': 2e-05}
        """
        self._require_fitted()
        prefix = {"rad/s": "gyroscope_", "m/s^2": "accelerometer_"}.get(self.unit, "")
        return {
            f"{prefix}noise_density": float(self.params.get("white", 0.0)),
            f"{prefix}random_walk": float(self.params.get("rrw", 0.0)),
        }

    def kalibr_units(self) -> dict[str, str]:
        """Units of :meth:`kalibr`'s values."""
        prefix = {"rad/s": "gyroscope_", "m/s^2": "accelerometer_"}.get(self.unit, "")
        return {
            f"{prefix}noise_density": param_unit("white", self.unit)
            .replace("√", "sqrt(")
            .replace("Hz", "Hz)"),
            f"{prefix}random_walk": param_unit("rrw", self.unit).replace("√", "sqrt(").replace("Hz", "Hz)"),
        }

    # -- output -------------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """Plain-Python (JSON-serialisable) copy with units."""
        keys = [k for t in self.term_names for k in PARAM_KEYS[t]]
        out: dict[str, Any] = {
            "axis": self.axis,
            "unit": self.unit,
            "terms": self.terms,
            "params": {k: self.params[k] for k in keys if k in self.params},
            "sigmas": {k: self.sigmas[k] for k in keys if k in self.sigmas},
            "param_units": {k: param_unit(k, self.unit) for k in keys},
            "fit_info": {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.fit_info.items()},
        }
        if self.is_fitted:
            out["kalibr"] = self.kalibr()
            out["kalibr_units"] = self.kalibr_units()
        return out

    def __repr__(self) -> str:
        unit = f", unit={self.unit!r}" if self.unit else ""
        if not self.is_fitted:
            return f"NoiseModel(axis={self.axis!r}{unit}, terms={self.terms}, not fitted)"
        info = self.fit_info
        lines = [f"NoiseModel(axis={self.axis!r}{unit}, terms={self.terms})"]
        if "n_used" in info:
            lo, hi = info.get("tau_range", (math.nan, math.nan))
            dof = info.get("n_eff", info["n_used"]) - info["n_params"]
            red = f"{info['chi2'] / dof:.3g}" if dof > 0 else "n/a"
            lines.append(f"  fitted on {info['n_used']} τ in [{lo:.3g}, {hi:.3g}] s, χ²/dof = {red}")
        for t in self.term_names:
            for k in PARAM_KEYS[t]:
                v = self.params[k]
                s = self.sigmas.get(k)
                zero = t in info.get("at_zero", ())
                err = "" if s is None else (f"< {s:.2e} (1σ bound)" if zero else f"± {s:.2e}")
                lines.append(f"  {k:<20} {SYMBOLS[k]:>3} = {v:.4e} {err:<22} {param_unit(k, self.unit)}")
        return "\n".join(lines)


@dataclass(frozen=True, repr=False, eq=False)
class NoiseModelSet:
    """Noise models of several axes (one :class:`NoiseModel` each), as :func:`fit` returns for a
    multi-axis result.

    ``params`` is ``{axis: {key: value}}``; ``axis(name)`` gives one axis's model.
    """

    models: tuple[NoiseModel, ...]

    @property
    def axes(self) -> list[str]:
        """Axis names."""
        return [m.axis for m in self.models]

    @property
    def terms(self) -> list[str]:
        """Term names (the same for every axis)."""
        return self.models[0].terms

    @property
    def params(self) -> dict[str, dict[str, float]]:
        """``{axis: {key: value}}`` in SI units."""
        return {m.axis: dict(m.params) for m in self.models}

    def axis(self, name: str | int) -> NoiseModel:
        """The model of one axis, by name or index."""
        if isinstance(name, int):
            return self.models[name]
        for m in self.models:
            if m.axis == name:
                return m
        raise AllanError(f"`name` must be one of the axes {self.axes}, got {name!r}")

    def __iter__(self) -> Iterator[NoiseModel]:
        return iter(self.models)

    def __len__(self) -> int:
        return len(self.models)

    def add(self, term: str) -> NoiseModelSet:
        """Every axis's model with ``term`` added (unfitted)."""
        return NoiseModelSet(tuple(m.add(term) for m in self.models))

    def fit(
        self, result: AllanResult, *, tau_range: tuple[float, float] | None = None, bootstrap: int = 0
    ) -> NoiseModelSet:
        """Refit every axis on the same-named axis of ``result`` (arguments as :func:`allanrs.fit`)."""
        missing = [a for a in self.axes if a not in result.axes]
        if missing:
            raise AllanError(
                f"`result` lacks the axes {missing} of this model set (it has {list(result.axes)})"
            )
        return NoiseModelSet(
            tuple(m.fit(result.axis(m.axis), tau_range=tau_range, bootstrap=bootstrap) for m in self.models)
        )

    def avar(self, tau: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """AVAR of every axis at ``tau`` (s): shape ``(len(tau), k)``."""
        return np.stack([m.avar(np.ravel(tau)) for m in self.models], axis=1)

    def adev(self, tau: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """ADEV of every axis at ``tau`` (s): shape ``(len(tau), k)``."""
        return np.sqrt(self.avar(tau))

    def kalibr(self, combine: Literal["rms", "max"] = "rms") -> dict[str, float]:
        """Kalibr values per sensor, combining the axes of each sensor (gyro, accelerometer).

        ``combine="rms"`` (default) gives √(mean of the squared per-axis values), i.e. the mean
        noise power of the sensor's axes; it averages out the scatter of single-axis estimates
        (a 3 h curve puts about ±10 % on one axis's K). ``"max"`` takes the worst axis, as
        allan_variance_ros does (conservative).
        """
        if combine not in ("rms", "max"):
            raise AllanError(f"`combine` must be 'rms' or 'max', got {combine!r}")
        groups: dict[str, list[float]] = {}
        for m in self.models:
            for k, v in m.kalibr().items():
                groups.setdefault(k, []).append(v)
        if combine == "max":
            return {k: float(max(v)) for k, v in groups.items()}
        return {k: float(np.sqrt(np.mean(np.square(v)))) for k, v in groups.items()}

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python copy: ``{"axes": {axis: model.to_dict()}, "kalibr": rms, "kalibr_max": max}``."""
        return {
            "axes": {m.axis: m.to_dict() for m in self.models},
            "kalibr": self.kalibr(),
            "kalibr_max": self.kalibr("max"),
        }

    def __repr__(self) -> str:
        return "\n".join(
            [f"NoiseModelSet({len(self.models)} axes, terms={self.terms})"] + [repr(m) for m in self]
        )


def _fit_axis(
    result: AllanResult,
    j: int,
    terms: Sequence[str],
    tau_range: tuple[float, float] | None,
    start: Mapping[str, float],
) -> NoiseModel:
    lo, hi = (0.0, math.inf) if tau_range is None else (float(tau_range[0]), float(tau_range[1]))
    if not (lo < hi) or lo < 0:
        raise AllanError(f"`tau_range` must be (low, high) seconds with 0 <= low < high, got {tau_range!r}")
    known = result.n_samples > 0 and math.isfinite(result.fs)
    out = _core.fit_curve(
        np.ascontiguousarray(result.tau, dtype=np.float64),
        np.ascontiguousarray(result.avar_2d[:, j], dtype=np.float64),
        terms=list(terms),
        n_rate_samples=int(result.n_samples) if known else None,
        fs=float(result.fs) if known else None,
        tau_min=lo,
        tau_max=hi,
        start=[t for t in _term_tuples(terms, start) if t[2] > 0],
    )
    params: dict[str, float] = {}
    sigmas: dict[str, float] = {}
    at_zero = []
    for t in out["terms"]:
        keys = PARAM_KEYS[t["name"]]
        params[keys[0]] = t["value"]
        sigmas[keys[0]] = t["sigma"]
        if len(keys) == 2:
            params[keys[1]] = t["theta"]
            sigmas[keys[1]] = t["theta_sigma"]
        if t["at_zero"]:
            at_zero.append(t["name"])
    used = result.tau[np.isfinite(result.avar_2d[:, j]) & (result.tau >= lo) & (result.tau <= hi)]
    info = {k: out[k] for k in ("chi2", "n_used", "n_nonfinite", "n_outside", "n_params", "edf_known")}
    info.update(
        inflation=out["inflation"],
        n_eff=out["n_eff"],
        scale=out["scale"],
        tau_range=(float(used.min()), float(used.max())),
        at_zero=tuple(at_zero),
    )
    return NoiseModel(
        tuple(terms), params=params, sigmas=sigmas, axis=result.axes[j], unit=result.units[j], fit_info=info
    )


def _bootstrap(
    model: NoiseModel, result: AllanResult, tau_range: tuple[float, float] | None, n: int
) -> NoiseModel:
    """Replace ``model.sigmas`` by the scatter of ``n`` refits to simulations of ``model`` itself."""
    if n < 2:
        raise AllanError(f"`bootstrap` must be 0 (off) or a number of replicates >= 2, got {n}")
    if not (result.n_samples > 0 and math.isfinite(result.fs)):
        raise AllanError(
            "`bootstrap` needs the record length and rate (a result from adev, or n_pairs and fs)"
        )
    from .estimate import adev
    from .simulation import simulate

    draws: dict[str, list[float]] = {k: [] for k in model.params}
    for b in range(n):
        x = simulate(model, result.fs, result.n_samples / result.fs, seed=1_000_003 + b)
        sim = adev(x, result.fs, taus=result.tau, convention=result.convention, confidence=None)  # type: ignore[arg-type]
        refit = _fit_axis(sim, 0, model.term_names, tau_range, model.params)
        for k, v in refit.params.items():
            draws[k].append(v)
    sigmas = {k: float(np.std(v, ddof=1)) for k, v in draws.items()}
    info = {**model.fit_info, "sigma_method": f"parametric bootstrap, {n} replicates"}
    return NoiseModel(model.term_names, model.params, sigmas, model.axis, model.unit, info)


def fit(
    result: AllanResult,
    terms: Sequence[str] = DEFAULT_TERMS,
    *,
    tau_range: tuple[float, float] | None = None,
    bootstrap: int = 0,
) -> NoiseModel | NoiseModelSet:
    """Fit IEEE 952 noise terms to an Allan variance curve, per axis.

    Parameters
    ----------
    result : AllanResult
        From :func:`allanrs.adev` or :meth:`AllanResult.from_arrays`.
    terms : sequence of str
        Terms among ``quantization, white, flicker, rrw, ramp, sinusoid, gauss_markov``
        (default ``white, flicker, rrw``).
    tau_range : (float, float), optional
        Use only τ in [low, high] s (e.g. to leave out a sensor's filter region).
    bootstrap : int
        0 (default): the sandwich covariance of the weighted fit, with the correlation between
        τ points that the fitted model implies (calibrated to about ±20 % on simulations; a
        curve without record length gets the plain covariance scaled by its residuals). n >= 2:
        parametric bootstrap, i.e. simulate the fitted model n times with the same record length
        and τ grid, refit, and report the standard deviation of the refits (slow: n simulations;
        needs a result with known ``n_samples`` and ``fs``).

    Returns
    -------
    NoiseModel or NoiseModelSet
        A :class:`NoiseModel` for a one-axis result, otherwise a :class:`NoiseModelSet`
        (``.axis(name)`` gives each axis's model).

    Raises
    ------
    AllanError
        Unknown or repeated term names, fewer usable τ than parameters, an all-NaN curve,
        zero or negative ADEV, no usable point in ``tau_range``.

    Notes
    -----
    Weighted non-negative least squares on AVAR (THEORY.md §2.6): minimise
    Σ w_i (σ̂²_i - Σ_j c_j φ_j(τ_i))² over c ≥ 0 (c = Q², N², B², K², R², Ω0², σ²) with
    w_i = ν_i / (2 σ²_model(τ_i)²), the inverse χ² variance of each point predicted by the
    model itself (iterated; weights from the noisy estimates would bias the fit low). ν_i is the
    SP 1065 EDF of the term dominating the model at τ_i when the record length is known
    (``n_samples``, ``fs``); otherwise ν ∝ 1/τ and the uncertainty scale comes from the
    residuals. Terms the data do not support come out exactly 0 (with a one-sigma upper bound).
    The sinusoid frequency and Gauss-Markov time are found by a grid + golden-section search.
    Points closer than an octave share one octave's weight (factor min(1, Δ ln τ / ln 2)):
    overlapping-ADEV points that close are strongly correlated, so a dense grid must not count as
    more information, and the fit does not depend on how densely the curve was sampled
    (``fit_info["inflation"]`` = points per octave-equivalent). NaN points are skipped and counted
    (``fit_info["n_nonfinite"]``).

    Examples
    --------
    One hour of a gyro with N = 1e-3 rad/s/√Hz and K = 1e-5 rad/s²/√Hz, and no flicker:

    >>> import allanrs as ar
    >>> x = ar.simulate({"white": 1e-3, "rrw": 1e-5}, fs=100.0, duration=3600.0, seed=1)
    >>> model = ar.fit(ar.adev(x, 100.0, units=["rad/s"]), terms=["white", "flicker", "rrw"])
    >>> round(model.params["white"] / 1e-3, 3), round(model.params["rrw"] / 1e-5, 2), model.params["flicker"]
    (1.0, 0.93, 0.0)
    >>> better = model.add("ramp").fit(ar.adev(x, 100.0, units=["rad/s"]))
    >>> print(better)  # a one-hour record cannot tell a slow ramp from RRW well
    NoiseModel(axis='x', unit='rad/s', terms=['white', 'flicker', 'rrw', 'ramp'])
      fitted on 89 τ in [0.01, 900] s, χ²/dof = 0.962
      white                  N = 9.9982e-04 ± 1.24e-06             rad/s/√Hz
      flicker                B = 0.0000e+00 < 8.91e-05 (1σ bound)  rad/s
      rrw                    K = 6.1762e-06 ± 5.46e-06             rad/s^2/√Hz
      ramp                   R = 3.3925e-07 ± 2.44e-07             rad/s^2
    """
    names = _check_terms(terms)
    models = tuple(
        NoiseModel(names, axis=a, unit=u).fit(result.axis(j), tau_range=tau_range, bootstrap=bootstrap)
        for j, (a, u) in enumerate(zip(result.axes, result.units, strict=True))
    )
    return models[0] if result.n_axes == 1 else NoiseModelSet(models)


# -- classic read-off -------------------------------------------------------------------------
_FLOOR = math.sqrt(2 * math.log(2) / math.pi)


@dataclass(frozen=True, repr=False)
class Readoff:
    """IEEE 952 parameters read off an ADEV curve by the classic graphical rules.

    ``params`` uses the keys of :class:`NoiseModel` (``quantization, white, flicker, rrw, ramp``);
    ``tau_at`` is the τ (s) of the curve point each value was read from; ``slope_at`` the local
    log-log slope found there.
    """

    axis: str
    unit: str
    params: dict[str, float]
    tau_at: dict[str, float]
    slope_at: dict[str, float]
    n_skipped: int = 0

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python copy."""
        return {
            "axis": self.axis,
            "unit": self.unit,
            "params": dict(self.params),
            "param_units": {k: param_unit(k, self.unit) for k in self.params},
            "tau_at": dict(self.tau_at),
            "slope_at": dict(self.slope_at),
            "n_skipped": self.n_skipped,
        }

    def __repr__(self) -> str:
        lines = [f"Readoff(axis={self.axis!r}, unit={self.unit!r})"]
        for k, v in self.params.items():
            lines.append(
                f"  {k:<13} {SYMBOLS[k]:>2} = {v:.4e} {param_unit(k, self.unit):<14}"
                f" read at τ = {self.tau_at[k]:.4g} s (slope {self.slope_at[k]:+.3f})"
            )
        return "\n".join(lines)


# (key, target slope, τ where the line is read, s)
_LINES = (
    ("quantization", -1.0, math.sqrt(3.0)),
    ("white", -0.5, 1.0),
    ("rrw", 0.5, 3.0),
    ("ramp", 1.0, math.sqrt(2.0)),
)


def _readoff_axis(tau: np.ndarray, adev: np.ndarray, axis: str, unit: str, b_rule: str) -> Readoff:
    ok = np.isfinite(adev) & (adev > 0) & np.isfinite(tau) & (tau > 0)
    t, a = tau[ok], adev[ok]
    if t.size < 2:
        raise AllanError(
            f"`result` axis {axis!r} has {t.size} usable point(s); the read-off needs at least 2"
        )
    slope = np.diff(np.log10(a)) / np.diff(np.log10(t))
    params, tau_at, slope_at = {}, {}, {}
    for key, target, t_read in _LINES:
        i = int(np.argmin(np.abs(slope - target)))  # first minimiser, as MathWorks' example
        params[key] = float(a[i] * (t_read / t[i]) ** target)
        tau_at[key], slope_at[key] = float(t[i]), float(slope[i])
    if b_rule == "minimum":
        i = int(np.argmin(a))
        s = float(slope[min(i, slope.size - 1)])
    elif b_rule == "flattest":
        i = int(np.argmin(np.abs(slope)))
        s = float(slope[i])
    else:
        raise AllanError(f"`b_rule` must be 'minimum' or 'flattest', got {b_rule!r}")
    params["flicker"], tau_at["flicker"], slope_at["flicker"] = float(a[i] / _FLOOR), float(t[i]), s
    order = ["quantization", "white", "flicker", "rrw", "ramp"]
    return Readoff(
        axis,
        unit,
        {k: params[k] for k in order},
        {k: tau_at[k] for k in order},
        {k: slope_at[k] for k in order},
        n_skipped=int((~ok).sum()),
    )


def readoff(
    result: AllanResult, *, b_rule: Literal["minimum", "flattest"] = "minimum"
) -> Readoff | dict[str, Readoff]:
    """The classic graphical read-off of IEEE 952 parameters, for comparison with other tools.

    For each target slope the first segment of the curve whose local log-log slope is closest
    to it is taken (MathWorks' example, kalibr_allan and the seed paper do the same), a line of
    that slope is drawn through its first point and read at: N on the -1/2 line at τ = 1 s,
    K on the +1/2 line at τ = 3 s, Q on the -1 line at τ = √3 s, R on the +1 line at τ = √2 s.
    B is the minimum of the curve / 0.664 (``b_rule="minimum"``), or the point of slope closest
    to 0 / 0.664 as in MathWorks' example (``b_rule="flattest"``).

    Parameters
    ----------
    result : AllanResult
    b_rule : {"minimum", "flattest"}

    Returns
    -------
    Readoff or dict of str to Readoff
        One :class:`Readoff` for a one-axis result, else ``{axis: Readoff}``.

    Raises
    ------
    AllanError
        Fewer than 2 usable (finite, > 0) points, an unknown ``b_rule``.

    Notes
    -----
    The rules read the *line*, not the curve (THEORY.md §2.5). They are biased whenever terms
    overlap (e.g. with no flicker at all the minimum of white + RRW gives B = 1.618 √(NK));
    :func:`fit` does not have that problem.

    Examples
    --------
    >>> import allanrs as ar
    >>> x = ar.simulate({"white": 1e-3, "rrw": 1e-5}, fs=100.0, duration=3600.0, seed=1)
    >>> r = ar.readoff(ar.adev(x, 100.0))
    >>> round(r.params["white"] / 1e-3, 3), round(r.params["rrw"] / 1e-5, 2)
    (1.007, 1.18)
    >>> round(r.params["flicker"] / 1e-3, 3)  # no flicker at all: the minimum of white + RRW
    0.147
    """
    adev = result.adev_2d
    out = {
        a: _readoff_axis(result.tau, adev[:, j], a, result.units[j], b_rule)
        for j, a in enumerate(result.axes)
    }
    return out[result.axes[0]] if result.n_axes == 1 else out
