"""PX4 thermal-compensation parameters: export a fit as ``TC_*`` lines, read them back, and
validate a vehicle's own ``TC_*`` against a recording (docs/theory.md §16.1, §16.6).

The file format is QGroundControl's parameter file, the one PX4's
``Tools/process_sensor_caldata.py`` writes: ``#`` comment lines, then one tab-separated line per
parameter, ``Vehicle-Id  Component-Id  Name  Value  Type`` with the MAVLink type 6 (INT32) for
``TC_*_ID`` and 9 (REAL32) for the rest. QGC loads it with *Parameters → Tools → Load from
file*; PX4 reads the ``TC_*`` parameters at boot only, and uses them when ``TC_G_ENABLE`` /
``TC_A_ENABLE`` is 1.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from .. import _core
from .._utils.plain import attrs
from ..estimate import adev
from ..exceptions import AllanError
from ..io.recording import ImuRecording
from ..io.ulog import read_ulog_px4
from ..result import AllanResult
from .span import covered_span


class _Axis(Protocol):
    @property
    def axis(self) -> str: ...
    @property
    def x(self) -> np.ndarray: ...
    @property
    def degree(self) -> int: ...
    @property
    def significant(self) -> bool: ...


class ThermalFitLike(Protocol):
    """What the export reads of a :class:`allanrs.thermal.ThermalFit`."""

    @property
    def t_ref(self) -> float: ...
    @property
    def t_min(self) -> float: ...
    @property
    def t_max(self) -> float: ...
    @property
    def degree(self) -> int: ...
    @property
    def axes(self) -> Sequence[_Axis]: ...

    def axis(self, name: str) -> _Axis: ...


#: MAVLink parameter types (MAV_PARAM_TYPE) used in the file.
INT32, REAL32 = 6, 9
#: Sensor → PX4 letter.
LETTER = {"gyro": "G", "accel": "A"}
AXES = ("x", "y", "z")

Poly = tuple[float, float, float, list[float]]


def named_sensors(fit: ThermalFitLike) -> list[str]:
    """The PX4 sensors (``gyro``, ``accel``) whose three axes ``fit`` has (named ``gyro_x`` …)."""
    names = {a.axis for a in fit.axes}
    return [s for s in LETTER if all(f"{s}_{c}" in names for c in AXES)]


def significant_sensors(fit: ThermalFitLike) -> list[str]:
    """The PX4 sensors (``gyro``, ``accel``) of ``fit`` with at least one axis whose bias
    depends significantly on temperature: the ones worth a ``TC_*`` block."""
    return [s for s in named_sensors(fit) if any(fit.axis(f"{s}_{c}").significant for c in AXES)]


def px4_params_dict(
    fit: ThermalFitLike,
    instance: int = 0,
    *,
    device_ids: dict[str, int] | None = None,
    sensors: Sequence[str] | None = None,
) -> dict[str, float]:
    """``TC_{G,A}{instance}_*`` name → value of a fit whose axes are named ``gyro_x`` …
    ``accel_z``, in PX4's conventions (docs/theory.md §16.1): the polynomial's ``x_j`` are the
    fitted coefficients, same sign (PX4 subtracts the offset); the gyro keeps its ``x0`` (the
    bias at TREF), the accelerometer's ``x0`` is 0 — the correction is zero at TREF, as PX4's
    onboard calibration writes it, so the reading's static part (gravity on a level axis, the
    offset of the accelerometer calibration) is not subtracted. ``sensors`` restricts the export
    (default every sensor whose three axes the fit has)."""
    have = named_sensors(fit)
    if not have:
        raise AllanError(
            "PX4 TC_* parameters need the axes gyro_x, gyro_y, gyro_z and/or accel_x, accel_y, accel_z; "
            f"the fit has {', '.join(a.axis for a in fit.axes)}"
        )
    sensors = have if sensors is None else [s for s in have if s in sensors]
    if not sensors:
        raise AllanError(f"none of the sensors asked for is in the fit (it has {', '.join(have)})")
    if not 0 <= int(instance) <= 3:
        raise AllanError(f"`instance` must be 0..3 (PX4 has TC_G0..TC_G3), got {instance!r}")
    out: dict[str, float] = {}
    for s in sensors:
        p = f"TC_{LETTER[s]}{int(instance)}_"
        out[p + "ID"] = int((device_ids or {}).get(s, 0))
        out[p + "TMIN"], out[p + "TMAX"], out[p + "TREF"] = fit.t_min, fit.t_max, fit.t_ref
        for i, c in enumerate(AXES):
            x = fit.axis(f"{s}_{c}").x
            for j in range(4):
                out[f"{p}X{j}_{i}"] = 0.0 if (s == "accel" and j == 0) else float(x[j])
    return out


def px4_params_text(
    fit: ThermalFitLike,
    instance: int = 0,
    *,
    device_ids: dict[str, int] | None = None,
    sensors: Sequence[str] | None = None,
    vehicle_id: int = 1,
    component_id: int = 1,
) -> str:
    """The fit as a QGroundControl parameter file (module docs).

    Parameters
    ----------
    fit : ThermalFit
        With axes named ``gyro_x`` … (gyro in rad/s, accel in m/s², as PX4's sensor topics).
    instance : int
        PX4 sensor slot 0..3 (``TC_G0`` …).
    device_ids : dict, optional
        ``{"gyro": id, "accel": id}``: the ``device_id`` of the sensor (``TC_*_ID``; 0 when
        unknown — PX4 then does not match the sensor until it is set).
    sensors : sequence of str, optional
        Which of ``gyro`` / ``accel`` to write (default both, when the fit has them).

    Examples
    --------
    >>> import numpy as np, allanrs as ar
    >>> t = np.arange(40_000) / 10.0
    >>> temp = 40 + 10 * np.sin(t / 300)
    >>> y = np.column_stack([1e-4 * (temp - 40)] * 3)
    >>> f = ar.thermal_fit(y, temp, fs=10.0, axes=["gyro_x", "gyro_y", "gyro_z"], noise_check=False)
    >>> f.px4_params().splitlines()[6].split()
    ['1', '1', 'TC_G0_ID', '0', '6']
    """
    values = px4_params_dict(fit, instance, device_ids=device_ids, sensors=sensors)
    written = [s for s in LETTER if f"TC_{LETTER[s]}{int(instance)}_ID" in values]
    lines = [
        "# Sensor thermal compensation parameters written by allanrs",
        f"# fitted on {fit.t_min:.2f}..{fit.t_max:.2f} degC, TREF {fit.t_ref:.2f} degC, degree per axis "
        + ", ".join(f"{a.axis} {a.degree}" for a in fit.axes if a.axis.split("_")[0] in written),
        "# PX4 subtracts x0 + x1*dT + x2*dT^2 + x3*dT^3, dT = clip(T, TMIN, TMAX) - TREF",
    ]
    if "accel" in written:
        lines.append("# accel x0 = 0: the correction is zero at TREF (gravity and the static offset stay)")
    lines += [
        "# set " + " / ".join(f"TC_{LETTER[s]}_ENABLE" for s in written) + " = 1 and reboot to use them",
        "#",
        "# Vehicle-Id Component-Id Name Value Type",
    ]
    lines += params_lines(values, vehicle_id=vehicle_id, component_id=component_id)
    return "\n".join(lines) + "\n"


def params_lines(values: dict[str, float], *, vehicle_id: int = 1, component_id: int = 1) -> list[str]:
    """One QGroundControl parameter line per name, sorted: ``vehicle component name value type``
    (``*_ID`` as INT32, the rest REAL32; module docs).

    >>> params_lines({"EKF2_GYR_NOISE": 0.015})
    ['1\\t1\\tEKF2_GYR_NOISE\\t0.015\\t9']
    """
    out = []
    for name in sorted(values):
        v = values[name]
        kind = INT32 if name.endswith("_ID") else REAL32
        text = str(int(v)) if kind == INT32 else repr(float(v))
        out.append(f"{int(vehicle_id)}\t{int(component_id)}\t{name}\t{text}\t{kind}")
    return out


def parse_params(text: str) -> dict[str, float]:
    """Name → value of a QGroundControl parameter file (``#`` lines skipped).

    Raises
    ------
    AllanError
        A line that is not ``vehicle component name value type`` (its number is named).
    """
    out: dict[str, float] = {}
    for k, raw in enumerate(text.splitlines(), 1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        f = line.split()
        if len(f) != 5:
            raise AllanError(
                f"parameter file line {k}: expected 5 fields (vehicle component name value type), got {raw!r}"
            )
        try:
            out[f[2]] = int(f[3]) if f[4] == str(INT32) else float(f[3])
        except ValueError as exc:
            raise AllanError(f"parameter file line {k}: bad value {f[3]!r} for {f[2]}") from exc
    return out


def px4_polys(params: dict[str, Any], sensor: str, index: int) -> list[Poly]:
    """The three axis polynomials ``(TREF, TMIN, TMAX, [x0..x3])`` of ``TC_{G|A}{index}``."""
    p = f"TC_{LETTER[sensor]}{int(index)}_"
    need = [p + n for n in ("TREF", "TMIN", "TMAX")] + [f"{p}X{j}_{i}" for i in range(3) for j in range(4)]
    missing = [n for n in need if n not in params]
    if missing:
        raise AllanError(f"the parameters lack {', '.join(missing[:4])}{' …' if len(missing) > 4 else ''}")
    return [
        (
            float(params[p + "TREF"]),
            float(params[p + "TMIN"]),
            float(params[p + "TMAX"]),
            [float(params[f"{p}X{j}_{i}"]) for j in range(4)],
        )
        for i in range(3)
    ]


def tc_index(params: dict[str, Any], sensor: str, device_id: int | None) -> int | None:
    """The slot ``j`` whose ``TC_{G|A}{j}_ID`` is ``device_id`` (PX4's matching), else None."""
    if device_id is None:
        return None
    for j in range(4):
        if params.get(f"TC_{LETTER[sensor]}{j}_ID") == device_id:
            return j
    return None


@dataclass(frozen=True, repr=False, eq=False)
class Px4Validation:
    """A vehicle's ``TC_*`` parameters applied to a recording.

    ``sensors`` maps gyro / accel to what was found (``enabled``, ``index``, ``device_id``,
    ``reason`` when not applied). ``applied_in_log``: the topic is ``sensor_combined``, which PX4
    publishes already compensated, so "without" puts the offsets back; for the raw
    ``sensor_gyro`` / ``sensor_accel`` topics "with" subtracts them. ``ratio_longest`` per axis:
    ADEV with / without at the longest common τ (< 1: the parameters remove drift).
    """

    sensors: dict[str, dict[str, Any]]
    applied_in_log: bool
    adev_without: AllanResult | None = None
    adev_with: AllanResult | None = None
    ratio_longest: dict[str, float] = field(default_factory=dict)

    @property
    def applied(self) -> bool:
        """Some sensor's parameters were applied."""
        return self.adev_with is not None

    def line(self) -> str:
        """One summary line."""
        if not self.applied:
            why = "; ".join(f"{s}: {d.get('reason', '?')}" for s, d in self.sensors.items())
            return f"PX4 TC_* parameters: not applied ({why})"
        r = ", ".join(f"{a} {v:.3g}" for a, v in self.ratio_longest.items())
        return f"PX4 TC_* parameters: ADEV at the longest τ with/without them {r}"

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python copy."""
        return attrs(
            self, "sensors applied_in_log applied ratio_longest", ratio_longest=dict(self.ratio_longest)
        )

    def __repr__(self) -> str:
        return f"Px4Validation({self.line()})"


def validate_px4(
    rec: ImuRecording, params: dict[str, Any] | None = None, *, device_ids: dict[str, int] | None = None
) -> Px4Validation:
    """Apply a vehicle's ``TC_*`` parameters to ``rec`` and compare the ADEV with and without.

    Parameters
    ----------
    rec : ImuRecording
        With a temperature channel; from a ULog, ``params`` and ``device_ids`` default to the
        log's own (:func:`allanrs.io.ulog.read_ulog_px4`).
    params : dict, optional
        Name → value (e.g. :func:`parse_params` of a ``.params`` file).
    device_ids : dict, optional
        ``{"sensor_gyro:0": id, ...}``; a sensor is matched to its ``TC_*{j}_ID`` slot by id.
    """
    if params is None or device_ids is None:
        if rec.source.get("format") != "ulog":
            raise AllanError("`params` and `device_ids` are needed unless the recording is a PX4 ULog")
        log = read_ulog_px4(rec.source["path"])
        params = log["params"] if params is None else params
        device_ids = log["device_ids"] if device_ids is None else device_ids
    if rec.temperature is None:
        raise AllanError("the recording has no temperature channel: TC_* parameters cannot be applied")
    topic = str(rec.source.get("topic") or "sensor_combined:0")
    name, _, inst = topic.partition(":")
    instance = int(inst) if inst.isdigit() else 0
    combined = name == "sensor_combined"
    sensors: dict[str, dict[str, Any]] = {}
    polys: list[Poly] = []
    applied_in_log = False
    for s, part in (("gyro", rec.gyro), ("accel", rec.accel)):
        if part is None:
            continue
        enabled = int(params.get(f"TC_{LETTER[s]}_ENABLE", 0)) == 1
        dev = device_ids.get(f"sensor_{s}:{instance}")
        j = tc_index(params, s, dev)
        info: dict[str, Any] = {"enabled": enabled, "device_id": dev, "index": j}
        use = False
        if f"TC_{LETTER[s]}_ENABLE" not in params:
            info["reason"] = "the log has no TC_* parameters"
        elif not enabled:
            info["reason"] = f"TC_{LETTER[s]}_ENABLE = 0"
        elif j is None:
            info["reason"] = f"no TC_{LETTER[s]}*_ID matches device id {dev}"
        else:
            use = True
            applied_in_log |= combined
        sensors[s] = info
        polys += px4_polys(params, s, j) if use and j is not None else [(0.0, 0.0, 0.0, [0.0] * 4)] * 3
    if not any("reason" not in d for d in sensors.values()):
        return Px4Validation(sensors, applied_in_log)
    span = covered_span(rec.temperature)
    y = np.ascontiguousarray(rec.samples[span])
    c = np.ascontiguousarray(rec.temperature[span])
    other = _core.thermal_compensate(y, c, polys, sign=-1.0 if applied_in_log else 1.0)
    without, with_ = (other, y) if applied_in_log else (y, other)
    t = rec.t[span]
    rate = (t.size - 1) / float(t[-1] - t[0])
    kw: dict[str, Any] = {"axes": rec.axes, "units": rec.axis_units}
    r0, r1 = adev(without, rate, **kw), adev(with_, rate, **kw)
    ratio = {a: float(r1.adev_2d[-1, i] / r0.adev_2d[-1, i]) for i, a in enumerate(rec.axes)}
    ratio = {a: v for a, v in ratio.items() if math.isfinite(v)}
    return Px4Validation(sensors, applied_in_log, r0, r1, ratio)
