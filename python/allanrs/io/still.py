"""Is the recording still? :func:`still_check`, the declared units (:func:`apply_units`) and the
still interval of a recording (:func:`still_part`).

The rule, its thresholds and why they are safe for MEMS noise are in docs/theory.md §11 (and
the documentation of ``allan_core::still``); the numerics are Rust's, this module only wraps
the report.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from .. import _core
from .._utils.plain import attrs
from .._utils.words import percent
from ..exceptions import AllanError

if TYPE_CHECKING:
    from .._core import StillOut
from .recording import ImuRecording

G0 = 9.80665
#: declarable units → factor to SI
ACCEL_UNITS = {"m/s^2": 1.0, "m/s2": 1.0, "g": G0, "mg": G0 * 1e-3}
GYRO_UNITS = {"rad/s": 1.0, "deg/s": math.pi / 180.0, "mrad/s": 1e-3}


@dataclass(frozen=True)
class MovingInterval:
    """One interval where the IMU moved (times in s from the first sample)."""

    start_s: float
    end_s: float
    motion: str  # "rotation", "acceleration" or "both"
    peak_rotation: float  # rad/s, largest |ω_i − bias_i| of a sample
    peak_accel: float  # m/s², largest |a_i − median_i| of a sample


@dataclass(frozen=True, repr=False, eq=False)
class StillCheck:
    """The still check of a recording (``allan_core::still``; docs/theory.md §11).

    ``still`` is True when no window moved; ``moving`` lists the moving intervals;
    ``longest_still`` is the longest still interval ``(start_s, end_s)`` (None if none);
    ``accel_unit`` is what the gravity magnitude says (``"m/s^2"``, ``"g"``, ``"unknown"``);
    ``gyro_looks_deg`` is the (fallible) hint that the gyro is in deg/s. ``windows`` holds the
    per-window arrays (``start_s``, ``moving``, ``gyro_dev``, ``accel_dev``, ``gyro_std``,
    ``accel_std``, ``gravity``).
    """

    still: bool
    window_s: float
    fs: float
    duration_s: float
    moving: tuple[MovingInterval, ...]
    longest_still: tuple[float, float] | None
    moving_fraction: float
    gravity_magnitude: float
    accel_unit: str
    gyro_bias: tuple[float, float, float]
    gyro_density: float
    gyro_looks_deg: bool
    has_gyro: bool
    has_accel: bool
    options: dict[str, Any]
    windows: dict[str, npt.NDArray[Any]]

    @classmethod
    def from_core(cls, d: StillOut) -> StillCheck:
        """From the dict of ``_core.still_check`` (or the ``still`` entry of the MCAP pass)."""
        ls = d["longest_still"]
        return cls(
            still=bool(d["still"]),
            window_s=float(d["window_s"]),
            fs=float(d["fs"]),
            duration_s=float(d["duration_s"]),
            moving=tuple(MovingInterval(**m) for m in d["moving"]),
            longest_still=None if ls is None else (float(ls[0]), float(ls[1])),
            moving_fraction=float(d["moving_fraction"]),
            gravity_magnitude=float(d["gravity_magnitude"]),
            accel_unit=str(d["accel_unit"]),
            gyro_bias=tuple(float(x) for x in d["gyro_bias"]),  # type: ignore[arg-type]
            gyro_density=float(d["gyro_density"]),
            gyro_looks_deg=bool(d["gyro_looks_deg"]),
            has_gyro=bool(d["has_gyro"]),
            has_accel=bool(d["has_accel"]),
            options=dict(d["options"]),
            windows={
                "start_s": np.asarray(d["window_start_s"]),
                "moving": np.asarray(d["window_moving"]),
                "gyro_dev": np.asarray(d["window_gyro_dev"]),
                "accel_dev": np.asarray(d["window_accel_dev"]),
                "gyro_std": np.asarray(d["window_gyro_std"]),
                "accel_std": np.asarray(d["window_accel_std"]),
                "gravity": np.asarray(d["window_gravity"]),
            },
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable summary (without the per-window arrays)."""
        return {
            **attrs(self, "still window_s duration_s moving_fraction"),
            "moving": [vars(m) for m in self.moving],
            "longest_still": list(self.longest_still) if self.longest_still else None,
            "gravity_magnitude": _finite(self.gravity_magnitude),
            "accel_unit": self.accel_unit,
            "gyro_bias": list(self.gyro_bias) if self.has_gyro else None,
            "gyro_density": _finite(self.gyro_density),
            "gyro_looks_deg": self.gyro_looks_deg,
            "options": dict(self.options),
        }

    def __repr__(self) -> str:
        what = (
            "still"
            if self.still
            else f"moving {percent(self.moving_fraction)} ({len(self.moving)} intervals)"
        )
        return (
            f"StillCheck({what}, {self.duration_s:.1f} s in {self.window_s:.3g} s windows, "
            f"|g| = {self.gravity_magnitude:.4g} ({self.accel_unit}))"
        )

    def explain(self, fixed_units: str | None = None) -> str:
        """One line: what moved, how much, when; and what to do (empty when still).
        ``fixed_units``: the format's own SI definition, when it has one (the unit hint)."""
        if self.still:
            return ""
        rot = [m for m in self.moving if m.motion in ("rotation", "both")]
        acc = [m for m in self.moving if m.motion in ("acceleration", "both")]
        parts = []
        if rot:
            parts.append(f"rotation up to {max(m.peak_rotation for m in rot):.3g} rad/s")
        if acc:
            parts.append(f"acceleration up to {max(m.peak_accel for m in acc):.3g} m/s²")
        first, last = self.moving[0], self.moving[-1]
        span = f"{first.start_s:.1f}–{last.end_s:.1f} s"
        n = len(self.moving)
        where = span if n == 1 else f"{n} intervals in {span}"
        msg = (
            f"the IMU moved: {' and '.join(parts)} during {percent(self.moving_fraction)} of the "
            f"{self.duration_s:.1f} s record ({where}); Allan analysis needs a still recording"
        )
        if self.longest_still is not None:
            a, b = self.longest_still
            msg += (
                " — use --still auto to analyse the longest still interval "
                f"({b - a:.1f} s at {a:.1f}–{b:.1f} s)"
            )
        else:
            msg += " — no still interval is long enough to analyse"
        msg += " (or --still off to skip this check)"
        if self.gyro_looks_deg:
            msg += "; " + gyro_unit_warning(self, fixed_units)
        return msg


def _finite(x: float) -> float | None:
    return x if math.isfinite(x) else None


def still_check(rec: ImuRecording, *, window_s: float = 1.0) -> StillCheck:
    """Still check of a recording: moving intervals, longest still interval, unit verdict.

    Examples
    --------
    >>> import numpy as np, allanrs as ar
    >>> rng = np.random.default_rng(0)
    >>> n, fs = 20_000, 200.0
    >>> acc = np.array([0.0, 0.0, 9.80665]) + 1e-2 * rng.standard_normal((n, 3))
    >>> t_ns = (np.arange(n) * 5_000_000).astype(np.int64)
    >>> rec = ar.io.ImuRecording(t_ns, 1e-2 * rng.standard_normal((n, 3)), acc)
    >>> ar.io.still_check(rec).still
    True
    """
    n = rec.n
    data = np.full((n, 6), np.nan)
    if rec.gyro is not None:
        data[:, :3] = rec.gyro
    if rec.accel is not None:
        data[:, 3:] = rec.accel
    d = _core.still_check(
        np.ascontiguousarray(rec.t_ns, dtype=np.int64),
        data,
        has_gyro=rec.gyro is not None,
        has_accel=rec.accel is not None,
        window_s=window_s,
    )
    return StillCheck.from_core(d)


def _declare(unit: str, fixed: str | None, say: str = "declare") -> str:
    """What to do about a unit: declare it, or — for a format whose units are SI by definition
    (``fixed``, :data:`allanrs.io.files.SI_BY_DEFINITION`) — say the publisher breaks them."""
    if fixed is None:
        return f"{say} --units {unit}"
    return (
        f"its publisher breaks the format's SI units ({fixed}): save the samples as NPZ and "
        f"declare --units {unit} there"
    )


def gyro_unit_warning(chk: StillCheck, fixed: str | None = None) -> str:
    """The deg/s hint as a sentence (a warning: the rule can misfire, docs/theory.md §11.3);
    ``fixed``: the format's own SI definition, when it has one."""
    b = max(abs(x) for x in chk.gyro_bias)
    return (
        f"the gyro may be in deg/s, not rad/s (bias {b:.3g}, white noise {chk.gyro_density:.3g} /√Hz; a MEMS "
        f"gyro in rad/s rarely exceeds 0.2 and 0.03); if so {_declare('gyro=deg/s', fixed)}"
    )


def accel_unit_warning(chk: StillCheck) -> str | None:
    """The warning when the gravity magnitude matches neither m/s² nor g."""
    if chk.has_accel and chk.accel_unit == "unknown":
        return (
            f"the accelerometer reads a gravity magnitude of {chk.gravity_magnitude:.4g}, "
            "neither 9.81 (m/s²) nor 1 (g): gravity removed by the driver, or another unit?"
        )
    return None


def accel_unit_error(chk: StillCheck, declared: bool, fixed: str | None = None) -> str | None:
    """The error when gravity reads about 1 (g, not m/s²), unless the unit was declared;
    ``fixed``: the format's own SI definition, when it has one."""
    if chk.accel_unit == "g" and not declared:
        return (
            f"the accelerometer reads a gravity magnitude of {chk.gravity_magnitude:.4g}: the samples look "
            f"like g, not m/s²; {_declare('accel=g', fixed, 'declare the unit with')}"
        )
    return None


def parse_units(spec: str | Mapping[str, str]) -> dict[str, str]:
    """Declared units, checked: ``"accel=g,gyro=deg/s"`` (the command line's ``--units``) or
    ``{"accel": "g", "gyro": "deg/s"}`` → ``{"accel": "g", "gyro": "deg/s"}``.

    >>> parse_units("accel=g, gyro=deg/s")
    {'accel': 'g', 'gyro': 'deg/s'}
    """
    pairs = (
        [p.partition("=")[::2] for p in filter(None, (p.strip() for p in spec.split(",")))]
        if isinstance(spec, str)
        else list(spec.items())
    )
    out: dict[str, str] = {}
    for key, unit in pairs:
        key, unit = str(key).strip(), str(unit).strip()
        table = {"accel": ACCEL_UNITS, "gyro": GYRO_UNITS}.get(key)
        if table is None or unit not in table:
            raise AllanError(
                f"`units`: expected accel=<{'|'.join(ACCEL_UNITS)}> and/or "
                f"gyro=<{'|'.join(GYRO_UNITS)}>, got {f'{key}={unit}'!r}"
            )
        out[key] = unit
    return out


def apply_units(rec: ImuRecording, units: dict[str, str]) -> ImuRecording:
    """Convert declared non-SI units to rad/s and m/s²; the conversion is recorded in
    ``source["unit_conversion"]``."""
    gyro, accel, conv = rec.gyro, rec.accel, {}
    if "gyro" in units and gyro is not None:
        f = GYRO_UNITS[units["gyro"]]
        gyro = gyro * f
        conv["gyro"] = {"from": units["gyro"], "to": "rad/s", "factor": f}
    if "accel" in units and accel is not None:
        f = ACCEL_UNITS[units["accel"]]
        accel = accel * f
        conv["accel"] = {"from": units["accel"], "to": "m/s^2", "factor": f}
    if not conv:
        return rec
    return replace(rec, gyro=gyro, accel=accel, source={**rec.source, "unit_conversion": conv})


def still_part(rec: ImuRecording, chk: StillCheck) -> ImuRecording:
    """The samples of the longest still interval, ``source["still_interval"]`` = its bounds."""
    if chk.longest_still is None:
        raise AllanError("the IMU never stays still long enough: no still interval to analyse")
    a, b = chk.longest_still
    t = rec.t
    keep = (t >= a) & (t < b)
    return replace(
        rec,
        t_ns=rec.t_ns[keep],
        gyro=None if rec.gyro is None else rec.gyro[keep],
        accel=None if rec.accel is None else rec.accel[keep],
        temperature=None if rec.temperature is None else rec.temperature[keep],
        source={**rec.source, "still_interval": [a, b]},
    )
