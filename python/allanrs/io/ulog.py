"""PX4 ULog (``.ulg``): gyro and accelerometer series on top of ``pyulog``.

Topics (PX4 uORB message definitions):

* ``sensor_combined`` — ``timestamp`` [µs] is the gyro time; ``gyro_rad[0..2]`` [rad/s] is the
  AVERAGE rate over ``gyro_integral_dt``; ``accelerometer_m_s2[0..2]`` [m/s²] the average over
  ``accelerometer_integral_dt``, at ``timestamp + accelerometer_timestamp_relative`` [µs].
  ``RELATIVE_TIMESTAMP_INVALID`` = 2**31 - 1 marks rows that carry no new accelerometer sample
  (the accel columns repeat an old one): those rows are left out and counted. Integral dt is a
  float in seconds in old logs, an integer in µs in newer ones; both are returned in seconds.
* ``sensor_gyro`` / ``sensor_accel`` (instance = ``multi_id``) — ``x, y, z`` at
  ``timestamp_sample`` [µs] (``timestamp`` if absent): the latest filtered sample (a point value).
* temperature [°C]: ``sensor_gyro`` / ``sensor_accel`` carry ``temperature`` in each row;
  ``vehicle_imu_status`` has ``temperature_gyro`` / ``temperature_accel`` at ``timestamp``. PX4
  logs these topics at ~1 Hz by default. ``sensor_combined`` has none: its recording takes, of the
  same instance, the first usable of ``sensor_gyro.temperature``,
  ``vehicle_imu_status.temperature_gyro``, ``sensor_accel.temperature``,
  ``vehicle_imu_status.temperature_accel`` (NaN-only or all-zero channels — SITL — are not
  usable), interpolated onto the sample times (:func:`allanrs.io.temperature.attach_temperature`).

:func:`read_ulog_imu` gives both series with their own clocks (:class:`UlogImu`);
:func:`read_ulog` the :class:`ImuRecording` that :func:`allanrs.io.read` returns.
"""

from __future__ import annotations

import mmap
import warnings
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Literal

import numpy as np

from ..exceptions import AllanError
from .mcap import TruncatedFileWarning
from .recording import ImuRecording
from .temperature import attach_temperature, channel_problem

RELATIVE_TIMESTAMP_INVALID = 2**31 - 1
MAGIC = b"ULog\x01\x12\x35"

Topic = Literal["sensor_combined", "sensor_gyro_accel"]


@dataclass(frozen=True)
class UlogImu:
    """Gyro and accel series of one ULog topic (times in integer µs of the PX4 boot clock).

    Attributes
    ----------
    t_gyro_us, t_accel_us : (N,) and (M,) ndarray of int64
        Sample times, µs.
    gyro : (N, 3) ndarray of float64
        rad/s.
    accel : (M, 3) ndarray of float64
        m/s².
    gyro_dt_s, accel_dt_s : ndarray of float64 or None
        Integration interval of each sample, s (``sensor_combined`` only).
    sampling : {"average", "point"}
        What the values are (see :func:`allanrs.resample`).
    topic : str
        ``"sensor_combined"`` or ``"sensor_gyro_accel"``.
    instance : int
        uORB instance (multi_id) read.
    n_accel_invalid : int
        ``sensor_combined`` rows without a valid accel sample, left out of the accel series.
    """

    t_gyro_us: np.ndarray
    gyro: np.ndarray
    t_accel_us: np.ndarray
    accel: np.ndarray
    gyro_dt_s: np.ndarray | None
    accel_dt_s: np.ndarray | None
    sampling: str
    topic: str
    instance: int
    n_accel_invalid: int = 0


def _open(path: Path, names: list[str]) -> Any:
    """The parsed ULog (only the topics ``names``), or an AllanError saying why not."""
    if not path.is_file():
        raise AllanError(f"{path}: no such ULog file")
    try:
        from pyulog import ULog
    except ImportError as exc:  # pragma: no cover - pyulog is a dependency of allanrs
        raise AllanError("reading .ulg files needs pyulog: pip install pyulog") from exc
    with open(path, "rb") as f:
        if f.read(len(MAGIC)) != MAGIC:
            raise AllanError(
                f"{path}: not a readable ULog file (the magic bytes 'ULog' 01 12 35 are missing)"
            )
        f.seek(0)
        try:
            return ULog(f, message_name_filter_list=names)
        except Exception as exc:  # pyulog raises bare exceptions on damaged files
            raise AllanError(f"{path}: not a readable ULog file ({exc})") from exc


def truncation(path: str | Path) -> str | None:
    """Where a cut ULog ends, or None: after the 16-byte header every message is ``uint16 size,
    uint8 type`` and ``size`` payload bytes, so a complete file ends with a complete message; a
    file cut inside one (a log not closed: power lost, a copy stopped) ends before its last
    message does. pyulog then drops that message without saying so. A cut that falls exactly
    on a message boundary cannot be told from a complete file."""
    with open(path, "rb") as f:
        if f.seek(0, 2) <= 16:
            return None
        with mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ) as m:
            n, pos = len(m), 16
            while pos + 3 <= n:
                end = pos + 3 + (m[pos] | (m[pos + 1] << 8))
                if end > n:
                    missing = f"{end - n} of its {end - pos} bytes missing"
                    return f"the file ends inside a message at byte {pos}, {missing}"
                pos = end
    if pos < n:
        return f"the file ends inside a message header at byte {pos}"
    return None


def _find(ulog: Any, name: str, instance: int) -> dict[str, np.ndarray] | None:
    for d in ulog.data_list:
        if d.name == name and d.multi_id == instance:
            return dict(d.data)
    return None


def _dataset(ulog: Any, name: str, instance: int, path: Path) -> dict[str, np.ndarray]:
    d = _find(ulog, name, instance)
    if d is not None:
        return d
    have = sorted({f"{d.name}:{d.multi_id}" for d in ulog.data_list})
    raise AllanError(
        f"{path}: no topic {name!r} instance {instance} in the log ({name}:{instance} not found; "
        f"have {', '.join(have) or 'none'})"
    )


def _seconds(dt: np.ndarray) -> np.ndarray:
    """Integral dt as seconds: float fields already are, integer fields are µs."""
    return dt.astype(np.float64) if dt.dtype.kind == "f" else dt.astype(np.float64) * 1e-6


def _stamp(d: dict[str, np.ndarray]) -> tuple[np.ndarray, str]:
    key = "timestamp_sample" if "timestamp_sample" in d else "timestamp"
    return d[key].astype(np.int64), key


def _xyz(d: dict[str, np.ndarray], fmt: str) -> np.ndarray:
    return np.column_stack([d[fmt.format(c)] for c in range(3)]).astype(np.float64)


def read_ulog_imu(path: str | Path, topic: Topic = "sensor_combined", instance: int = 0) -> UlogImu:
    """Read gyro and accel from a PX4 ULog, each on its own clock.

    Parameters
    ----------
    path : str or Path
        ``.ulg`` file.
    topic : {"sensor_combined", "sensor_gyro_accel"}
        ``sensor_combined`` (averages over each sample's interval) or the raw driver topics
        ``sensor_gyro`` + ``sensor_accel`` (point samples).
    instance : int
        uORB instance (multi_id): which IMU, for multi-IMU boards.

    Returns
    -------
    UlogImu

    Raises
    ------
    AllanError
        Missing or unreadable file, pyulog not installed, topic or instance not in the log.

    Examples
    --------
    >>> from allanrs.io.ulog import read_ulog_imu
    >>> read_ulog_imu("missing.ulg")
    Traceback (most recent call last):
    ...
    allanrs.AllanError: missing.ulg: no such ULog file
    """
    p = Path(path)
    if topic not in ("sensor_combined", "sensor_gyro_accel"):
        raise AllanError(f"`topic` must be 'sensor_combined' or 'sensor_gyro_accel', got {topic!r}")
    if topic == "sensor_combined":
        d = _dataset(_open(p, ["sensor_combined"]), "sensor_combined", instance, p)
        t = d["timestamp"].astype(np.int64)
        rel = d["accelerometer_timestamp_relative"].astype(np.int64)
        valid = rel != RELATIVE_TIMESTAMP_INVALID
        return UlogImu(
            t_gyro_us=t,
            gyro=_xyz(d, "gyro_rad[{}]"),
            t_accel_us=(t + rel)[valid],
            accel=_xyz(d, "accelerometer_m_s2[{}]")[valid],
            gyro_dt_s=_seconds(d["gyro_integral_dt"]),
            accel_dt_s=_seconds(d["accelerometer_integral_dt"])[valid],
            sampling="average",
            topic=topic,
            instance=instance,
            n_accel_invalid=int((~valid).sum()),
        )
    ulog = _open(p, ["sensor_gyro", "sensor_accel"])
    g = _dataset(ulog, "sensor_gyro", instance, p)
    a = _dataset(ulog, "sensor_accel", instance, p)
    return UlogImu(
        t_gyro_us=_stamp(g)[0],
        gyro=np.column_stack([g[c] for c in "xyz"]).astype(np.float64),
        t_accel_us=_stamp(a)[0],
        accel=np.column_stack([a[c] for c in "xyz"]).astype(np.float64),
        gyro_dt_s=None,
        accel_dt_s=None,
        sampling="point",
        topic=topic,
        instance=instance,
    )


#: Temperature channels for ``sensor_combined``, in order of preference: (topic, field).
TEMPERATURE_CHANNELS = (
    ("sensor_gyro", "temperature"),
    ("vehicle_imu_status", "temperature_gyro"),
    ("sensor_accel", "temperature"),
    ("vehicle_imu_status", "temperature_accel"),
)


def _temperature(rec: ImuRecording, ulog: Any, name: str, instance: int) -> ImuRecording:
    """``rec`` with the temperature channel of ``name:instance`` (see the module docs)."""
    own = [(name, "temperature")] if name in ("sensor_gyro", "sensor_accel") else TEMPERATURE_CHANNELS
    first_problem = None
    for topic, key in own:
        d = _find(ulog, topic, instance)
        if d is None or key not in d:
            continue
        label = f"{topic}:{instance}.{key}"
        why = channel_problem(d[key])
        if why is None:
            return attach_temperature(rec, _stamp(d)[0] * 1000, d[key], label)
        first_problem = first_problem or (label, why)
    if first_problem is None:
        return rec
    label, why = first_problem
    return replace(rec, source={**rec.source, "temperature": {"from": label, "absent": why}})


def read_ulog(path: Path, topic: str | None) -> ImuRecording:
    """The :class:`ImuRecording` of one ULog topic (see :func:`allanrs.io.read`).

    ``sensor_combined`` rows whose accelerometer part is marked "no new sample"
    (``accelerometer_timestamp_relative`` = 2**31 - 1) are left out — their accel columns repeat
    an old sample — and counted in ``source["n_rows_without_accel"]``. A file cut inside a
    message (:func:`truncation`) is read up to it, with a :class:`TruncatedFileWarning` and
    ``source["truncated"]`` saying where, as a truncated MCAP file.
    """
    name, _, inst = (topic or "sensor_combined").partition(":")
    instance = int(inst) if inst.isdigit() else 0
    if name not in ("sensor_combined", "sensor_gyro", "sensor_accel"):
        raise AllanError(
            f"`topic` for ULog must be sensor_combined, sensor_gyro[:i] or sensor_accel[:i], got {topic!r}"
        )
    ulog = _open(path, sorted({name, *(t for t, _ in TEMPERATURE_CHANNELS)}))
    d = _dataset(ulog, name, instance, path)
    src: dict[str, Any] = {"path": str(path), "format": "ulog", "topic": f"{name}:{instance}"}
    cut = truncation(path)
    if cut is not None:
        src["truncated"] = cut
        warnings.warn(
            f"{path}: {cut}; the messages before that point were read", TruncatedFileWarning, stacklevel=3
        )
    gyro = accel = None
    if name == "sensor_combined":
        t_us = d["timestamp"].astype(np.int64)
        valid = d["accelerometer_timestamp_relative"].astype(np.int64) != RELATIVE_TIMESTAMP_INVALID
        t_us = t_us[valid]
        gyro = _xyz(d, "gyro_rad[{}]")[valid]
        accel = _xyz(d, "accelerometer_m_s2[{}]")[valid]
        src["time_source"] = (
            "timestamp (gyro sample time; accel = timestamp + accelerometer_timestamp_relative)"
        )
        src["n_rows_without_accel"] = int(np.count_nonzero(~valid))
    else:
        t_us, key = _stamp(d)
        xyz = np.column_stack([d[c] for c in ("x", "y", "z")]).astype(np.float64)
        gyro, accel = (xyz, None) if name == "sensor_gyro" else (None, xyz)
        src["time_source"] = key
    order = np.argsort(t_us, kind="stable")
    rec = ImuRecording(
        t_ns=t_us[order] * 1000,
        gyro=None if gyro is None else gyro[order],
        accel=None if accel is None else accel[order],
        source=src,
    )
    return _temperature(rec, ulog, name, instance)


def read_ulog_px4(path: str | Path) -> dict[str, Any]:
    """The vehicle's parameters and sensor device ids of a PX4 ULog.

    Returns ``{"params": {name: value}, "device_ids": {"sensor_gyro:0": id, ...}}``: the
    parameters as logged at start (``initial_parameters``; changes during the flight are not
    applied), the ``device_id`` of each ``sensor_gyro`` / ``sensor_accel`` instance (PX4 matches
    ``TC_G{j}_ID`` / ``TC_A{j}_ID`` against it).

    Examples
    --------
    >>> from allanrs.io.ulog import read_ulog_px4
    >>> read_ulog_px4("missing.ulg")
    Traceback (most recent call last):
    ...
    allanrs.AllanError: missing.ulg: no such ULog file
    """
    p = Path(path)
    ulog = _open(p, ["sensor_gyro", "sensor_accel"])
    ids = {
        f"{d.name}:{d.multi_id}": int(np.median(d.data["device_id"]))
        for d in ulog.data_list
        if "device_id" in d.data and len(d.data["device_id"])
    }
    return {"params": dict(ulog.initial_parameters), "device_ids": ids}


#: The ULog topics that hold IMU samples, in the order their instances are listed.
IMU_TOPICS = ("sensor_combined", "sensor_gyro", "sensor_accel")


def ulog_imu_instances(path: str | Path) -> list[tuple[str, int, int]]:
    """``(topic, instance, rows)`` of every IMU topic instance with data in a PX4 ULog
    (:data:`IMU_TOPICS` order, instances ascending).

    Examples
    --------
    >>> from allanrs.io.ulog import ulog_imu_instances
    >>> ulog_imu_instances("missing.ulg")
    Traceback (most recent call last):
    ...
    allanrs.AllanError: missing.ulg: no such ULog file
    """
    ulog = _open(Path(path), list(IMU_TOPICS))
    found = [
        (d.name, int(d.multi_id), len(d.data["timestamp"])) for d in ulog.data_list if d.name in IMU_TOPICS
    ]
    return sorted(found, key=lambda f: (IMU_TOPICS.index(f[0]), f[1]))
