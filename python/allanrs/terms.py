"""The noise terms: their names, parameters, symbols and units (one table, used by every layer).

The table is the Rust registry (``allan_core::model::registry``, through ``_core.term_registry()``):
the names below are derived from it, and :func:`param_unit` applies its unit rules.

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
resonance      ``resonance_sigma`` (σ, rms),      narrowband noise (second-order Markov,
               ``resonance_frequency`` (f0),      a damped oscillator driven by white
               ``resonance_q`` (Q)                noise), u, Hz and dimensionless
============== ================================= ==========================================
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from . import _core
from .exceptions import AllanError

#: The registry rows (name, parameters with key, symbol, unit rule; spectrum, drift law, meaning).
REGISTRY = tuple(_core.term_registry())
#: Term names, in canonical order.
TERM_NAMES: tuple[str, ...] = tuple(t["name"] for t in REGISTRY)
#: Parameter keys of each term: the value first, then f0 or Tc (then Q for the resonance).
PARAM_KEYS: dict[str, tuple[str, ...]] = {t["name"]: tuple(p["key"] for p in t["params"]) for t in REGISTRY}
#: Symbol of each parameter key (Q, N, B, K, R, Ω0, f0, σ, Tc; the resonance's σ, f0, Q).
SYMBOLS: dict[str, str] = {p["key"]: p["symbol"] for t in REGISTRY for p in t["params"]}
#: The default model (white, flicker, rrw).
DEFAULT_TERMS: tuple[str, ...] = tuple(t["name"] for t in REGISTRY if t["default"])
#: The term owning each parameter key.
KEY_TO_TERM = {k: t for t, keys in PARAM_KEYS.items() for k in keys}
#: Label of each term in a dead-reckoning drift budget.
DRIFT_LABELS: dict[str, str] = {t["name"]: t["drift_label"] for t in REGISTRY}


def check_terms(terms: Sequence[str] | str) -> tuple[str, ...]:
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
    >>> from allanrs.terms import param_unit
    >>> param_unit("white", "rad/s"), param_unit("rrw", "m/s^2"), param_unit("quantization", "rad/s")
    ('rad/s/√Hz', 'm/s^3/√Hz', 'rad')

    Raises
    ------
    AllanError
        ``key`` is no parameter key.
    """
    return _core.param_unit(key, unit)


def term_tuples(terms: Sequence[str], params: Mapping[str, float]) -> list[tuple[str, float, float, float]]:
    """(name, value, theta, theta2) per term for the Rust core (0 where a term has no such slot)."""
    out = []
    for t in terms:
        keys = PARAM_KEYS[t]
        value, theta, theta2 = (float(params.get(keys[i], 0.0)) if i < len(keys) else 0.0 for i in range(3))
        out.append((t, value, theta, theta2))
    return out
