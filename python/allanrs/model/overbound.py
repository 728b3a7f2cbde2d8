"""``overbound``: the white + random-walk model whose ADEV lies above the measurement's upper
confidence bound at every usable τ — the noise values a Kalibr-style estimator can trust
(Lethander & Taylor, NAVIGATION 70(3), 2023; docs/theory.md §17.1).

A best fit of N and K sits inside the scatter of the measured curve and *below* it wherever an
effect the two-term model cannot represent (flicker, Gauss–Markov, a resonance, a line, a ramp)
adds variance; an estimator given those values is over-confident there. The overbound is the
smallest pair (in the sum of the two variance inflations against the best fit) that covers the
upper end of the χ² interval of every point; it says by how much each value had to grow and
which τ — and which effect of the best-fit model — forced it.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import _core
from .._utils.validate import axis_named
from ..exceptions import AllanError
from ..result import AllanResult
from ..terms import term_tuples
from . import kalibr as _kalibr
from .noise_model import NoiseModel, NoiseModelSet

#: Points with fewer χ² degrees of freedom are not bounded (their upper bound measures how
#: little they know: at ν = 3 and 95 % it is 14× the estimate in AVAR).
MIN_EDF = 15.0


@dataclass(frozen=True)
class Overbound:
    """The overbounding white + random-walk model of one axis (:func:`overbound`).

    Attributes
    ----------
    axis, unit : str
        The axis and its rate unit.
    N, K : float
        White-noise density (unit/√Hz) and rate-random-walk density (unit/√s) of the overbound.
    N_fit, K_fit : float
        The best fit's values they are compared with and the lower bounds of N and K (K_fit is
        K's 1σ bound where the fit put K at zero).
    confidence : float
        Two-sided confidence of the interval whose upper end is covered.
    binding_tau : tuple of float
        The τ (s) where the overbound meets the upper bound.
    binding_effect : tuple of str
        At each binding τ, the term of the best-fit model with the largest AVAR there.
    n_tau : int
        Points bounded (finite, EDF ≥ ``min_edf``, inside ``tau_range``).
    best_fit : str
        The terms of the best-fit model, joined by ``+``.
    N_at_fit, K_at_fit : bool
        The value sits at its lower bound, the best fit's: no τ forces it higher (the data do
        not call for more of it, and the overbound does not go below the best fit).
    """

    axis: str
    unit: str
    N: float
    K: float
    N_fit: float
    K_fit: float
    confidence: float
    binding_tau: tuple[float, ...]
    binding_effect: tuple[str, ...]
    n_tau: int
    best_fit: str
    N_at_fit: bool = False
    K_at_fit: bool = False

    @property
    def N_factor(self) -> float:
        """``N / N_fit``."""
        return self.N / self.N_fit if self.N_fit > 0 else math.inf

    @property
    def K_factor(self) -> float:
        """``K / K_fit`` (inf when the best fit has no K at all)."""
        return self.K / self.K_fit if self.K_fit > 0 else math.inf

    def kalibr(self) -> dict[str, float]:
        """The overbound under Kalibr's field names (``gyroscope_noise_density``, ...)."""
        return _kalibr.values(self.unit, self.N, self.K)

    def at_fit(self) -> str:
        """The values at the best fit (not forced by any τ): ``"N"``, ``"K"``, ``"N+K"`` or ``""``."""
        return "+".join(n for n, at in (("N", self.N_at_fit), ("K", self.K_at_fit)) if at)

    def binding(self) -> str:
        """Where the bound binds, e.g. ``τ = 0.01 s (white), 410 s (flicker)``."""
        parts = [f"{t:.3g} s ({e})" for t, e in zip(self.binding_tau, self.binding_effect, strict=True)]
        return "τ = " + ", ".join(parts) if parts else "nowhere"

    def describe(self) -> str:
        """One line: the two values, their factors against the best fit, where they bind."""
        return (
            f"{self.axis}: N = {self.N:.4e} (×{self.N_factor:.3g} the best fit), "
            f"K = {self.K:.4e} (×{self.K_factor:.3g}); binds at {self.binding()}"
            + (f"; {self.at_fit()} at the best fit (not forced by any τ)" if self.at_fit() else "")
        )

    def to_dict(self) -> dict[str, Any]:
        """Plain numbers, lists and the Kalibr fields."""
        return {
            **self.__dict__,
            "binding_tau": list(self.binding_tau),
            "binding_effect": list(self.binding_effect),
            "at_fit": self.at_fit(),
            "N_factor": self.N_factor,
            "K_factor": self.K_factor,
            "kalibr": self.kalibr(),
        }


@dataclass(frozen=True)
class OverboundSet:
    """The overbounds of several axes; :meth:`kalibr` gives per sensor the largest of its axes
    (a bound must hold on every axis)."""

    items: tuple[Overbound, ...]
    confidence: float
    min_edf: float

    def __iter__(self) -> Iterator[Overbound]:
        return iter(self.items)

    def __len__(self) -> int:
        return len(self.items)

    def axis(self, name: str) -> Overbound:
        """The overbound of axis ``name``."""
        return axis_named(self.items, name)

    def kalibr(self) -> dict[str, float]:
        """Kalibr's four fields: per sensor the largest N and K over its axes."""
        out: dict[str, float] = {}
        for o in self.items:
            for key, v in o.kalibr().items():
                out[key] = max(out.get(key, 0.0), v)
        return {k: out[k] for k in _kalibr.FIELDS if k in out} | {
            k: v for k, v in out.items() if k not in _kalibr.FIELDS
        }

    def to_dict(self) -> dict[str, Any]:
        """result.json's ``overbound`` block: the Kalibr fields, their units, the axes."""
        return {
            **self.kalibr(),
            "units": dict(_kalibr.UNITS),
            "confidence": self.confidence,
            "min_edf": self.min_edf,
            "method": "smallest white + random-walk model above the upper end of the two-sided "
            f"{100 * self.confidence:g} % χ² interval at every τ with EDF >= {self.min_edf:g} "
            "and at or above the best fit in N and K (docs/theory.md §17.1); per sensor the "
            "largest over its axes",
            "axes": {o.axis: o.to_dict() for o in self.items},
        }


def _best_fit(result: AllanResult, j: int, models: Any) -> NoiseModel:
    """The best-fit model of axis ``j``: from ``models`` (a model, a set, or a mapping by axis
    name), or a white + rrw fit of the curve."""
    ax = result.axes[j]
    if models is None:
        return NoiseModel(("white", "rrw"), axis=ax, unit=result.units[j]).fit(result.axis(j))
    if isinstance(models, NoiseModel):
        return models
    if isinstance(models, NoiseModelSet):
        return models.axis(ax)
    if isinstance(models, Mapping) and ax in models:
        return models[ax]
    raise AllanError(f"`models` has no model for axis {ax!r}")


def _reference_k(m: NoiseModel) -> float:
    k = float(m.params.get("rrw", 0.0))
    if k > 0:
        return k
    bound = float(m.sigmas.get("rrw", math.nan))
    return bound if math.isfinite(bound) and bound > 0 else math.nan


def overbound(
    result: AllanResult,
    confidence: float = 0.95,
    *,
    models: NoiseModel | NoiseModelSet | Mapping[str, NoiseModel] | None = None,
    min_edf: float = MIN_EDF,
    tau_range: tuple[float, float] | None = None,
) -> Overbound | OverboundSet:
    """The smallest white + random-walk model above the measured upper confidence bound.

    Parameters
    ----------
    result : AllanResult
        An ADEV with its EDF per point (:func:`allanrs.adev` computes it by default).
    confidence : float
        Two-sided confidence of the χ² interval whose upper end must be covered (default 0.95).
    models : NoiseModel, NoiseModelSet or mapping of axis name to NoiseModel, optional
        The best fit the factors are measured against and whose dominant term names the effect
        at each binding τ (the diagnosed model of ``allanrs-cli analyze``). Default: a white +
        rrw fit of each axis.
    min_edf : float
        Points with fewer χ² degrees of freedom are not bounded (default 15).
    tau_range : (float, float), optional
        Bound only τ in [low, high] s.

    Returns
    -------
    Overbound or OverboundSet
        One :class:`Overbound` for a one-axis result, else an :class:`OverboundSet`.

    Raises
    ------
    AllanError
        A result without EDFs, a confidence outside (0, 1), no usable point, no model for an axis.

    Notes
    -----
    With ``u_i = σ̂²(τ_i) ν_i / χ²_ν((1−c)/2)`` the upper end of the interval, the overbound
    minimises ``N²/N_fit² + K²/K_fit²`` subject to ``N²/τ_i + K²τ_i/3 ≥ u_i`` at every usable
    point and ``N ≥ N_fit``, ``K ≥ K_fit``: a linear programme in (N², K²), solved exactly at a
    vertex (docs/theory.md §17.1). A value no τ forces stays at the best fit's (``N_at_fit``,
    ``K_at_fit``) rather than dropping to 0.

    Examples
    --------
    >>> import allanrs as ar
    >>> x = ar.simulate({"white": 1e-3, "rrw": 1e-5}, fs=100.0, duration=3600.0, seed=1)
    >>> ob = ar.model.overbound(ar.adev(x, 100.0, units=["rad/s"]))
    >>> 1.0 < ob.N_factor < 1.5, 1.0 < ob.K_factor < 2.0
    (True, True)
    """
    if result.edf_2d is None:
        raise AllanError("`result` has no EDF per point: compute it with allanrs.adev(..., confidence=0.683)")
    lo, hi = tau_range if tau_range is not None else (0.0, math.inf)
    items = []
    for j in range(result.n_axes):
        m = _best_fit(result, j, models)
        n_fit, k_fit = m.white_level().density, _reference_k(m)
        out = _core.overbound_curve(
            np.ascontiguousarray(result.tau, dtype=np.float64),
            np.ascontiguousarray(result.avar_2d[:, j], dtype=np.float64),
            np.ascontiguousarray(result.edf_2d[:, j], dtype=np.float64),
            reference=term_tuples(m.term_names, m.params),
            reference_nk=(n_fit, k_fit),
            confidence=float(confidence),
            min_edf=float(min_edf),
            tau_min=float(lo),
            tau_max=float(hi),
        )
        items.append(
            Overbound(
                axis=result.axes[j],
                unit=result.units[j],
                N=out["white"],
                K=out["rrw"],
                N_fit=n_fit,
                K_fit=k_fit,
                confidence=float(confidence),
                binding_tau=tuple(float(result.tau[i]) for i in out["binding"]),
                binding_effect=tuple(t or "?" for t in out["binding_terms"]),
                n_tau=out["n_used"],
                best_fit="+".join(m.term_names),
                N_at_fit=bool(out["white_at_floor"]),
                K_at_fit=bool(out["rrw_at_floor"]),
            )
        )
    if result.n_axes == 1:
        return items[0]
    return OverboundSet(tuple(items), float(confidence), float(min_edf))
