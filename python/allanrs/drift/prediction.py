"""``predict``: 1-σ dead-reckoning error vs time from a noise model (closed-form laws per term).

The laws, the channels (gyro terms through tilt, §6.3) and the time to a limit are computed in
Rust (``allan_core::drift``, docs/theory.md §6); this module validates, calls it once and formats.
See :mod:`allanrs.drift` for the whole loop and the units.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal, cast

import numpy as np
import numpy.typing as npt

from .. import _core
from .. import plot as _plot
from .._utils.validate import positive, sample_rate
from ..exceptions import AllanError
from ..terms import DRIFT_LABELS, KEY_TO_TERM

if TYPE_CHECKING:
    from .measurement import DriftMeasurement

FloatArray = npt.NDArray[np.float64]
Bias = Literal["calibrated", "uncalibrated"]
Mode = Literal["strapdown", "accel"]

#: Standard gravity, m/s².
G0 = 9.80665
#: Times of the summary table in ``repr``, s.
TABLE_TIMES = (1.0, 10.0, 30.0, 60.0, 300.0)
#: Parameter keys of a noise model, SI units (every key of :mod:`allanrs.terms`: each term has a
#: drift law).
PARAM_KEYS = tuple(KEY_TO_TERM)
#: Names of the drift terms in tables and figures: the noise terms' (the term registry) and the
#: residual constant bias.
TERM_NAMES = {**DRIFT_LABELS, "bias": "residual constant bias"}
#: The fields of a :class:`DriftPrediction` that define its model (the keys of the dict the drift
#: functions of ``_core`` take).
_MODEL_FIELDS = ("accel_params", "gyro_params", "g", "calibration_s", "accel_bias", "gyro_bias")


def _params(model: Any) -> dict[str, float]:
    """{term: value} in SI from a fitted model (``.params``) or a plain mapping; validated."""
    if model is None:
        return {}
    raw = getattr(model, "params", model)
    if not isinstance(raw, Mapping):
        raise AllanError(
            f"a noise model must have `.params` or be a mapping {{term: value}}, got {type(model)!r}"
        )
    out: dict[str, float] = {}
    for key, value in _decimated_as_white(raw).items():
        if key not in PARAM_KEYS:
            raise AllanError(f"unknown noise term {key!r}; allowed: {', '.join(PARAM_KEYS)}")
        try:
            v = float(value)
        except (TypeError, ValueError) as exc:
            raise AllanError(f"noise term {key!r} must be a number, got {value!r}") from exc
        if not (math.isfinite(v) and v >= 0.0):
            raise AllanError(f"noise term {key!r} must be finite and >= 0, got {v!r}")
        out[key] = v
    for a, b in (
        ("sinusoid_amplitude", "sinusoid_frequency"),
        ("gauss_markov_sigma", "gauss_markov_tau"),
        ("resonance_sigma", "resonance_frequency"),
    ):
        if out.get(a, 0.0) > 0.0 and out.get(b, 0.0) <= 0.0:
            raise AllanError(f"noise term {a!r} needs {b!r} > 0, got {out.get(b)!r}")
    return out


def _decimated_as_white(raw: Mapping[str, Any]) -> dict[str, Any]:
    """``raw`` with decimated white counted as white noise of its density N (in quadrature with
    a white term): its filter (a span of a few samples) shapes the error only over that span,
    far below any dead-reckoning horizon, and its N is the samples' low-frequency density —
    the white law's (docs/theory.md §2.8)."""
    if "decimated_white" not in raw:
        return dict(raw)
    out = {k: v for k, v in raw.items() if KEY_TO_TERM.get(k) != "decimated_white"}
    n = float(raw["decimated_white"])
    out["white"] = math.hypot(float(out.get("white", 0.0)), n)
    return out


def _times(t: npt.ArrayLike) -> FloatArray:
    try:
        a = np.atleast_1d(np.asarray(t, dtype=np.float64)).ravel()
    except (TypeError, ValueError) as exc:
        raise AllanError(f"`t` must be times in seconds, got {t!r}") from exc
    if a.size == 0:
        raise AllanError("`t` is empty; give at least one time in seconds")
    bad = ~(np.isfinite(a) & (a > 0))
    if bad.any():
        raise AllanError(f"`t` must be finite times > 0 s, got {float(a[bad][0])!r}")
    return a


# --------------------------------------------------------------------------------------------
# white: the seed paper's equations


@dataclass(frozen=True, repr=False, eq=False)
class WhiteDrift:
    """Single and double integral of white noise (seed eq. 7 and 8).

    Attributes
    ----------
    t : (n,) ndarray of float
        Times, s.
    velocity : (n,) ndarray of float
        σ1(t) = σ0 √t / √fs (eq. 7), in the rate unit × s (m/s for an accelerometer).
    position : (n,) ndarray of float
        σ2(t) = σ0 t^1.5 / (√3 √fs) (eq. 8), in the rate unit × s² (m).
    """

    t: FloatArray
    velocity: FloatArray
    position: FloatArray

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable copy."""
        return {
            "t_s": self.t.tolist(),
            "velocity": self.velocity.tolist(),
            "position": self.position.tolist(),
        }

    def __repr__(self) -> str:
        rows = [f"{'t [s]':>9} {'sigma_vel':>12} {'sigma_pos':>12}"]
        rows += [
            f"{a:>9.4g} {b:>12.4e} {c:>12.4e}"
            for a, b, c in zip(self.t, self.velocity, self.position, strict=True)
        ]
        return "WhiteDrift (seed eq. 7, 8)\n" + "\n".join(rows)


def white(sigma0: float, fs: float, t: npt.ArrayLike) -> WhiteDrift:
    """Velocity and position drift from integrating white noise: the seed paper's eq. 7 and 8.

    Parameters
    ----------
    sigma0 : float
        Standard deviation of one white-noise sample (m/s² for an accelerometer).
    fs : float
        Sample rate, Hz.
    t : float or array_like of float
        Integration times, s (> 0).

    Returns
    -------
    WhiteDrift
        ``velocity`` = σ0 √t/√fs (eq. 7), ``position`` = σ0 t^1.5/(√3 √fs) (eq. 8).

    Raises
    ------
    AllanError
        ``sigma0`` < 0 or not finite, ``fs`` <= 0, any ``t`` <= 0.

    Notes
    -----
    With N = σ0/√fs these are the N √t and N t^1.5/√3 rows of docs/theory.md §6.2: the error of a
    bias-free integrator, without the calibration error of a bias estimate.

    Examples
    --------
    The seed's MPU-9250 accelerometer (σ0 = 0.0103 m/s² at 1 kHz), eq. 9–11:

    >>> import allanrs as ar
    >>> w = ar.drift.white(0.0103, 1000.0, [7.0, 30.0])
    >>> [round(float(v), 5) for v in w.velocity], round(float(w.position[0]), 4)
    ([0.00086, 0.00178], 0.0035)
    """
    s0 = float(sigma0)
    if not (math.isfinite(s0) and s0 >= 0):
        raise AllanError(f"`sigma0` must be a finite standard deviation >= 0, got {sigma0!r}")
    f = sample_rate(fs)
    tt = _times(t)
    return WhiteDrift(
        t=tt, velocity=s0 * tt**0.5 / math.sqrt(f), position=s0 * tt**1.5 / (math.sqrt(3) * math.sqrt(f))
    )


# --------------------------------------------------------------------------------------------
# predict


@dataclass(frozen=True, repr=False, eq=False)
class DriftPrediction:
    """1-σ dead-reckoning error of one horizontal axis of a still IMU, versus time.

    Independent terms add in variance; the deterministic ramp is added as its square (its
    contribution is the same in every run). The 2-D horizontal RMS error is √2 times the
    per-axis value.

    Attributes
    ----------
    t : (n,) ndarray of float
        Times since the start of dead reckoning, s.
    attitude, velocity, position : (n,) ndarray of float
        Total 1-σ tilt (rad; gyro drift since the start, the levelling error cancels the
        accelerometer-bias estimate), horizontal velocity (m/s) and position (m) error per axis.
    attitude_terms, velocity_terms, position_terms : dict of str to (n,) ndarray
        The contribution of each term (same units), keyed ``accel_<term>`` or ``gyro_<term>``
        (gyro terms act on velocity and position through tilt: v = g ∫ δθ).
    deterministic : frozenset of str
        Terms that are the same in every run (``accel_ramp``, ``gyro_ramp``).
    bias : {"calibrated", "uncalibrated"}
        Whether biases are estimated over ``calibration_s`` before each run.
    calibration_s : float or None
        Calibration period, s.
    g : float
        Gravity, m/s².
    accel_params, gyro_params : dict
        The noise parameters used (SI).
    accel_bias, gyro_bias : float
        Constant bias left in the data (m/s², rad/s).
    """

    t: FloatArray
    attitude: FloatArray
    velocity: FloatArray
    position: FloatArray
    attitude_terms: dict[str, FloatArray]
    velocity_terms: dict[str, FloatArray]
    position_terms: dict[str, FloatArray]
    deterministic: frozenset[str]
    bias: str
    calibration_s: float | None
    g: float
    accel_params: dict[str, float] = field(default_factory=dict)
    gyro_params: dict[str, float] = field(default_factory=dict)
    accel_bias: float = 0.0
    gyro_bias: float = 0.0

    @property
    def has_gyro(self) -> bool:
        """True when gyroscope terms are part of the prediction."""
        return bool(self.attitude_terms)

    def _model_in(self) -> _core.DriftModelIn:
        """The fields that define the model, as the drift functions of ``_core`` take them."""
        return cast("_core.DriftModelIn", {k: getattr(self, k) for k in _MODEL_FIELDS})

    def at(self, t: npt.ArrayLike) -> DriftPrediction:
        """The same prediction evaluated at other times ``t`` (s)."""
        return predict(
            self.accel_params,
            self.gyro_params or None,
            t=t,
            g=self.g,
            bias=self.bias,  # type: ignore[arg-type]
            calibration=self.calibration_s if self.calibration_s is not None else 30.0,
            accel_bias=self.accel_bias,
            gyro_bias=self.gyro_bias,
        )

    def time_to(
        self,
        *,
        velocity: float | None = None,
        position: float | None = None,
        attitude: float | None = None,
        k_sigma: float = 1.0,
    ) -> float:
        """Time (s) until ``k_sigma`` × the 1-σ error first reaches any of the given limits.

        Parameters
        ----------
        velocity, position, attitude : float, optional
            Limits in m/s, m and rad (per horizontal axis). At least one is required.
        k_sigma : float
            Confidence multiplier (1 → 68 %, 2 → 95 % for Gaussian errors).

        Returns
        -------
        float
            Seconds; ``inf`` if no limit is reached within 10⁷ s.

        Examples
        --------
        >>> import allanrs as ar
        >>> p = ar.drift.predict({"white": 0.0103 / 1000**0.5}, t=[1.0], bias="uncalibrated")
        >>> round(p.time_to(velocity=0.00178), 1)  # the seed's eq. 9 backwards
        29.9
        """
        limits = {"velocity": velocity, "position": position, "attitude": attitude}
        given = {
            k: positive(k, v, "a finite number > 0 (m/s, m or rad)")
            for k, v in limits.items()
            if v is not None
        }
        if not given:
            raise AllanError("`time_to` needs at least one of velocity=, position=, attitude=")
        ks = positive("k_sigma", k_sigma, "a finite number > 0 sigma")
        return min(self._first_crossings(given, ks).values())

    def _first_crossings(self, limits: dict[str, float], k_sigma: float) -> dict[str, float]:
        """{channel: first time k_sigma × its 1-σ error reaches the limit} (s, inf after 1e7 s):
        a dense log grid 1e-6..1e7 s, then bisection in ln t (relative precision ~3e-13), in Rust."""
        return _core.drift_time_to(self._model_in(), limits=limits, k_sigma=k_sigma)

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable copy (units in the keys)."""
        return {
            "t_s": self.t.tolist(),
            "bias": self.bias,
            "calibration_s": self.calibration_s,
            "g_m_s2": self.g,
            "attitude_rad": self.attitude.tolist(),
            "velocity_m_s": self.velocity.tolist(),
            "position_m": self.position.tolist(),
            "attitude_terms_rad": {k: np.sqrt(v).tolist() for k, v in self.attitude_terms.items()},
            "velocity_terms_m_s": {k: np.sqrt(v).tolist() for k, v in self.velocity_terms.items()},
            "position_terms_m": {k: np.sqrt(v).tolist() for k, v in self.position_terms.items()},
            "deterministic": sorted(self.deterministic),
            "accel_params": dict(self.accel_params),
            "gyro_params": dict(self.gyro_params),
        }

    def plot(self, measurement: DriftMeasurement | None = None, path: str | None = None) -> Any:
        """Log-log error vs time; see :func:`allanrs.plot.drift`."""
        return _plot.drift(self, measurement, path=path)

    def __repr__(self) -> str:
        cal = f", calibration={self.calibration_s:g} s" if self.calibration_s is not None else ""
        head = f"DriftPrediction(bias={self.bias!r}{cal}, terms: {', '.join(self.velocity_terms) or 'none'})"
        tab = self.at(TABLE_TIMES)
        lines = [
            head,
            f"{'t [s]':>7} {'tilt [rad]':>11} {'vel [m/s]':>11} {'pos [m]':>11}  dominant (velocity)",
        ]
        for i, tt in enumerate(tab.t):
            dom = (
                max(tab.velocity_terms, key=lambda k: tab.velocity_terms[k][i]) if tab.velocity_terms else "-"
            )
            att = f"{tab.attitude[i]:>11.3e}" if self.has_gyro else f"{'-':>11}"
            lines.append(f"{tt:>7g} {att} {tab.velocity[i]:>11.3e} {tab.position[i]:>11.3e}  {dom}")
        return "\n".join(lines)


def predict(
    accel_model: Any,
    gyro_model: Any = None,
    *,
    t: npt.ArrayLike | None = None,
    g: float = G0,
    bias: Bias = "calibrated",
    calibration: float = 30.0,
    accel_bias: float = 0.0,
    gyro_bias: float = 0.0,
) -> DriftPrediction:
    """Predict the 1-σ dead-reckoning error of a still IMU from its noise model.

    Parameters
    ----------
    accel_model : fitted model or mapping of str to float
        Accelerometer noise of one horizontal axis: an object with ``.params`` (the noise-model
        fit) or a mapping ``{term: value}`` with keys ``white`` (N, m/s/√s), ``flicker`` (B,
        m/s²), ``rrw`` (K, m/s²/√s), ``ramp`` (R, m/s³), ``quantization`` (Q, m/s),
        ``sinusoid_amplitude`` (m/s²) and ``sinusoid_frequency`` (Hz), ``gauss_markov_sigma``
        (m/s²) and ``gauss_markov_tau`` (s), ``resonance_sigma`` (m/s²), ``resonance_frequency``
        (Hz) and ``resonance_q`` (> 0.5).
    gyro_model : fitted model or mapping, optional
        Gyroscope noise of one tilt axis, same keys in rad units; it acts through tilt, which
        projects gravity into the horizontal channel (docs/theory.md §6.3).
    t : array_like of float, optional
        Times since the start of dead reckoning, s (> 0). Default: 200 log-spaced from 0.01 s
        to 1000 s.
    g : float
        Gravity, m/s².
    bias : {"calibrated", "uncalibrated"}
        ``"calibrated"``: biases (and the initial tilt, by levelling) are estimated from the mean
        over ``calibration`` seconds just before dead reckoning starts, as :func:`measure` does;
        the estimate's error is included exactly. ``"uncalibrated"``: nothing is removed; noise
        processes start at zero at t = 0 (the textbook laws of docs/theory.md §6.2, §6.3) and
        bias instability acts as a random constant of size B.
    calibration : float
        Calibration period, s (used when ``bias="calibrated"``).
    accel_bias, gyro_bias : float
        1-σ of a constant bias the calibration does not remove (m/s², rad/s), or of the turn-on
        bias when uncalibrated: a random constant in each run. Default 0.

    Returns
    -------
    DriftPrediction
        Totals and per-term contributions of attitude, velocity and position error.

    Raises
    ------
    AllanError
        Unknown term names, negative or non-finite values, a sinusoid, Gauss-Markov term or
        resonance without its frequency or time, a resonance Q <= 0.5, ``t`` <= 0, a bad ``bias``.

    Notes
    -----
    Each channel is a k-fold integral of one sensor's error minus its calibration estimate;
    closed forms per term are in the Rust ``allan_core::drift::laws`` (white N √t and N t^1.5/√3, RRW
    K t^1.5/√3, ramp R t²/2, gyro g N t^1.5/√3 in velocity, ... plus calibration terms). The
    laws neglect the Schuler loop (valid to 5 % for t < 800 s) and Earth rotation.

    Examples
    --------
    The seed's accelerometer white noise alone, then with a gyro acting through tilt:

    >>> import allanrs as ar
    >>> acc = {"white": 0.0103 / 1000**0.5}
    >>> p = ar.drift.predict(acc, t=[30.0], bias="uncalibrated")
    >>> round(float(p.velocity[0]), 5)  # eq. 9
    0.00178
    >>> q = ar.drift.predict(acc, {"white": 2e-4}, t=[30.0], calibration=30.0)
    >>> sorted(q.velocity_terms)
    ['accel_bias', 'accel_white', 'gyro_bias', 'gyro_white']
    >>> round(float(q.velocity[0]), 3)  # gyro noise through tilt dominates
    0.246
    """
    if bias not in ("calibrated", "uncalibrated"):
        raise AllanError(f"`bias` must be 'calibrated' or 'uncalibrated', got {bias!r}")
    tt = np.logspace(-2, 3, 200) if t is None else _times(t)
    gg = positive("g", g, "a finite number > 0 m/s^2")
    tc = positive("calibration", calibration, "a finite number > 0 s") if bias == "calibrated" else None
    ab, gb = (float(accel_bias), float(gyro_bias))
    if not (math.isfinite(ab) and math.isfinite(gb)):
        raise AllanError(f"`accel_bias` and `gyro_bias` must be finite, got {accel_bias!r}, {gyro_bias!r}")
    model: _core.DriftModelIn = {
        "accel_params": _params(accel_model),
        "gyro_params": _params(gyro_model),
        "g": gg,
        "calibration_s": tc,
        "accel_bias": ab,
        "gyro_bias": gb,
    }
    raw = _core.drift_channels(model, np.ascontiguousarray(tt))
    ch = {c: {key: var for key, var, _ in terms} for c, terms in raw.items()}
    det = {key for terms in raw.values() for key, _, is_det in terms if is_det}
    total = {c: np.sqrt(sum(ch[c].values(), np.zeros_like(tt))) for c in ch}
    return DriftPrediction(
        t=tt,
        attitude=total["attitude"],
        velocity=total["velocity"],
        position=total["position"],
        attitude_terms=ch["attitude"],
        velocity_terms=ch["velocity"],
        position_terms=ch["position"],
        deterministic=frozenset(det),
        bias=bias,
        **model,
    )


def budget(
    prediction: DriftPrediction, *, position: float = 1.0, velocity: float = 0.1, k_sigma: float = 1.0
) -> str:
    """One-line dead-reckoning budget: time to ``position`` (m) and ``velocity`` (m/s) error.

    Examples
    --------
    >>> import allanrs as ar
    >>> p = ar.drift.predict({"white": 3.3e-4, "rrw": 1e-4}, {"white": 2e-4}, t=[1.0])
    >>> print(ar.drift.budget(p))
    dead-reckoning budget (1σ per axis, calibrated 30 s): 1 m after 20.6 s, 0.1 m/s after 17.5 s
    """
    ks_ = positive("k_sigma", k_sigma, "a finite number > 0 sigma")
    lim = {
        "position": positive("position", position, "a finite number > 0 (m/s, m or rad)"),
        "velocity": positive("velocity", velocity, "a finite number > 0 (m/s, m or rad)"),
    }
    first = prediction._first_crossings(lim, ks_)
    tp, tv = first["position"], first["velocity"]
    how = (
        f"calibrated {prediction.calibration_s:g} s"
        if prediction.calibration_s is not None
        else "uncalibrated"
    )
    ks = "1σ" if k_sigma == 1 else f"{k_sigma:g}σ"

    def fmt(x: float) -> str:
        return "never (< 1e7 s)" if math.isinf(x) else f"{x:.3g} s"

    return (
        f"dead-reckoning budget ({ks} per axis, {how}): {position:g} m after {fmt(tp)}, "
        f"{velocity:g} m/s after {fmt(tv)}"
    )
