"""Which terms a curve can resolve (the Rust core's ``allan_core::model::resolve``): the term
list adapted to the octaves a recording reaches, whether there are enough of them to judge a
candidate, and the long-τ terms a fitted model never lets show, each with the record length
needed."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import _core
from ..result import AllanResult
from ..terms import PARAM_KEYS, term_tuples
from .curve import NoiseModelLike, core_curve

if TYPE_CHECKING:
    from .._core import LeftOutOut
    from .comparison import Comparison


@dataclass(frozen=True)
class LeftOut:
    """A term the curve cannot resolve.

    ``reason`` is ``too_few_octaves`` (left out before the fit: too few octaves for its
    parameters) or ``not_reached`` (fitted, but it never dominates the model: the curve ends
    before the τ where it shows, ``tau_needed``). ``record_needed`` is the record length, s, that
    would resolve it (a lower bound for a term fitted at zero; NaN when unknown).
    """

    term: str
    reason: str
    record_needed: float
    tau_needed: float

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python copy (NaN as None)."""

        def num(x: float) -> float | None:
            return x if math.isfinite(x) else None

        return {
            "term": self.term,
            "reason": self.reason,
            "record_needed_s": num(self.record_needed),
            "tau_needed_s": num(self.tau_needed),
        }


def _left_out(items: list[LeftOutOut]) -> list[LeftOut]:
    return [
        LeftOut(str(d["term"]), str(d["reason"]), float(d["record_needed_s"]), float(d["tau_needed_s"]))
        for d in items
    ]


def plan_terms(
    one: AllanResult, base: list[str], tau_range: tuple[float, float] | None
) -> tuple[list[str], list[LeftOut], float]:
    """The terms of ``base`` the one-axis ``one`` has the octaves for, those left out, and its
    octave-equivalent point count."""
    d = _core.plan_terms(core_curve(one, tau_range), base=list(base))
    return list(d["fit"]), _left_out(d["left_out"]), float(d["n_eff"])


def record_length(one: AllanResult) -> float:
    """Record length of ``one``, s (NaN when unknown)."""
    known = one.n_samples > 0 and math.isfinite(one.fs) and one.fs > 0
    return one.n_samples / one.fs if known else math.nan


def suggest_needs(comparison: Comparison) -> float | None:
    """Record length (s) needed before :meth:`Comparison.suggest` can judge a candidate against
    this comparison's model, or None when its octaves suffice."""
    stats = comparison.stats
    return _core.suggest_needs(
        float(stats["n_eff"]), int(stats["n_params"]), record_length(comparison.result)
    )


def not_reached(
    model: NoiseModelLike, one: AllanResult, tau_range: tuple[float, float] | None
) -> list[LeftOut]:
    """Long-τ terms (flicker, rrw, ramp) of ``model`` that never dominate it over the fitted τ."""
    lo, hi = (0.0, math.inf) if tau_range is None else tau_range
    tau = np.asarray(one.tau, dtype=np.float64)
    ok = np.isfinite(tau) & np.isfinite(one.avar_2d[:, 0]) & (tau >= lo) & (tau <= hi)
    terms = list(model.term_names)
    at_zero = set(model.fit_info.get("at_zero", ()))
    tuples = term_tuples(terms, model.params)
    sigmas = [float(model.sigmas.get(PARAM_KEYS[t][0], math.nan)) for t in terms]
    out = _core.not_reached_terms(
        [float(x) for x in tau[ok]],
        terms=tuples,
        sigmas=sigmas,
        at_zero=[t in at_zero for t in terms],
        record=record_length(one),
    )
    return _left_out(out)
