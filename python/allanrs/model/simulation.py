"""``simulate``: seeded IMU-like recordings with exactly known Allan variance (Rust generators)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any, Protocol, TypeAlias, TypeGuard, cast

import numpy as np

from .. import _core
from ..exceptions import AllanError
from ..terms import KEY_TO_TERM, PARAM_KEYS


class ModelLike(Protocol):
    """What :func:`simulate` reads of a one-axis model (a :class:`~allanrs.NoiseModel`)."""

    @property
    def term_names(self) -> Sequence[str]: ...
    @property
    def params(self) -> Mapping[str, float]: ...


class ModelSetLike(Protocol):
    """What :func:`simulate` reads of models of several axes (a :class:`~allanrs.NoiseModelSet`)."""

    @property
    def models(self) -> Sequence[ModelLike]: ...


TermSpec: TypeAlias = "Mapping[str, Any] | ModelLike"


def _is_model(x: Any) -> TypeGuard[ModelLike]:
    """A one-axis noise model (anything with ``term_names`` and ``params``, like NoiseModel)."""
    return hasattr(x, "term_names") and hasattr(x, "params")


def _is_model_set(x: Any) -> TypeGuard[ModelSetLike]:
    """Models of several axes (anything with ``models``, like NoiseModelSet)."""
    return hasattr(x, "models") and not isinstance(x, Mapping)


def _axis_spec(spec: TermSpec) -> tuple[list[tuple[str, float, float, float]], float]:
    """(terms, bias) of one axis from a params mapping or a fitted model."""
    if _is_model(spec):
        spec = spec.params
    if not isinstance(spec, Mapping):
        raise AllanError(
            f"`terms` must be a mapping of parameters or a NoiseModel, got {type(spec).__name__}"
        )
    flat: dict[str, float] = {}
    bias = 0.0
    for key, value in spec.items():
        if key == "bias":
            bias = float(value)
        elif key in ("sinusoid", "gauss_markov", "resonance"):
            keys = PARAM_KEYS[key]
            try:
                vals = tuple(value)
                if len(vals) != len(keys):
                    raise ValueError
            except (TypeError, ValueError) as exc:
                what = "a pair" if len(keys) == 2 else f"a {len(keys)}-tuple"
                raise AllanError(f"`terms[{key!r}]` must be {what} {keys}, got {value!r}") from exc
            for k, v in zip(keys, vals, strict=True):
                flat[k] = float(v)
        elif key in KEY_TO_TERM:
            flat[key] = float(value)
        else:
            allowed = ", ".join(
                repr(k) for k in (*KEY_TO_TERM, "sinusoid", "gauss_markov", "resonance", "bias")
            )
            raise AllanError(f"`terms` keys must be among {allowed}, got {key!r}")
    out = []
    for term, keys in PARAM_KEYS.items():
        if not any(k in flat for k in keys):
            continue
        # decimated white's sample interval is the output's (0: the simulator takes 1/fs)
        missing = [k for k in keys if k not in flat and k != "decimated_white_interval"]
        if missing:
            raise AllanError(f"`terms` for {term!r} must also give {missing}")
        if term == "decimated_white":
            flat.setdefault("decimated_white_interval", 0.0)
        slots = [flat[k] for k in keys] + [0.0] * (3 - len(keys))
        out.append((term, slots[0], slots[1], slots[2]))
    return out, bias


def simulate(
    terms: TermSpec | ModelSetLike | Sequence[TermSpec],
    fs: float,
    duration: float,
    *,
    seed: int = 0,
    axes: int | Sequence[str] | None = None,
) -> np.ndarray:
    """Simulate static IMU rate samples with exactly known noise terms.

    Parameters
    ----------
    terms : mapping, NoiseModel, NoiseModelSet or sequence of them
        Parameters in SI units with the keys of :attr:`NoiseModel.params` (``quantization``,
        ``white``, ``flicker``, ``rrw``, ``ramp``, ``sinusoid_amplitude``,
        ``sinusoid_frequency``, ``gauss_markov_sigma``, ``gauss_markov_tau``), the pair forms
        ``sinusoid=(amplitude, Hz)`` and ``gauss_markov=(sigma, s)``, and ``bias`` (a constant
        rate offset). A fitted model can be passed as is. A sequence gives one spec per axis.
    fs : float
        Sample rate, Hz.
    duration : float
        Length, s (``round(duration * fs)`` samples).
    seed : int
        Seed; every (axis, term) pair has its own random stream, so adding a term leaves the
        others unchanged.
    axes : int or sequence of str, optional
        Number of axes (or their names) when one spec is to be repeated on several
        independent axes.

    Returns
    -------
    (N,) or (N, k) ndarray of float
        Interval-averaged rate samples: 1-D for one spec without ``axes``, otherwise one
        column per axis.

    Raises
    ------
    AllanError
        Unknown keys, incomplete sinusoid/Gauss-Markov pairs, negative values, ``fs`` or
        ``duration`` not positive, fewer than 2 samples.

    Notes
    -----
    Exact generators (docs/theory.md §8.1): each sample is the average over its interval, so the
    AVAR of every term equals its continuous formula at every τ (flicker: Kasdin-Walter
    filter, whose discrete AVAR is 1.44x the floor at m = 1 and within 1 % from m = 16).

    Examples
    --------
    >>> import allanrs as ar
    >>> x = ar.simulate({"white": 1e-3, "bias": 0.01}, fs=100.0, duration=60.0, seed=0)
    >>> x.shape, round(float(x.mean()), 2)
    ((6000,), 0.01)
    >>> ar.simulate({"white": 1e-3}, fs=100.0, duration=60.0, seed=0, axes=3).shape
    (6000, 3)
    """
    f = float(fs)
    if not (math.isfinite(f) and f > 0):
        raise AllanError(f"`fs` must be a finite sample rate > 0 Hz, got {fs!r}")
    d = float(duration)
    if not (math.isfinite(d) and d > 0):
        raise AllanError(f"`duration` must be a finite length > 0 s, got {duration!r}")
    n = round(d * f)
    if _is_model_set(terms):
        specs: list[TermSpec] = list(terms.models)
    elif isinstance(terms, Mapping) or _is_model(terms):
        k = 1 if axes is None else (int(axes) if isinstance(axes, int) else len(axes))
        specs = [terms] * k
    else:
        specs = list(cast("Sequence[TermSpec]", terms))
    if axes is not None and not (isinstance(terms, Mapping) or _is_model(terms)):
        k = int(axes) if isinstance(axes, int) else len(axes)
        if k != len(specs):
            raise AllanError(f"`axes` asks for {k} axes but `terms` gives {len(specs)} specs")
    if not specs:
        raise AllanError("`terms` gives no axis to simulate")
    if int(seed) < 0:
        raise AllanError(f"`seed` must be an integer >= 0, got {seed!r}")
    out = _core.simulate([_axis_spec(s) for s in specs], f, n, int(seed))
    single = (isinstance(terms, Mapping) or _is_model(terms)) and axes is None
    return out[:, 0].copy() if single else out
