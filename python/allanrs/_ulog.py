"""Tiny PX4 ULog → (t, gyro, accel) reader on top of ``pyulog`` (the ``ulog`` extra).

Private: ``allanrs.io`` builds the public reader on it. Topics (PX4 uORB message definitions):

* ``sensor_combined`` — ``timestamp`` [µs] is the gyro time; ``gyro_rad[0..2]`` [rad/s] is the
  AVERAGE rate over ``gyro_integral_dt``; ``accelerometer_m_s2[0..2]`` [m/s²] the average over
  ``accelerometer_integral_dt``, at ``timestamp + accelerometer_timestamp_relative`` [µs]
  (``RELATIVE_TIMESTAMP_INVALID`` = 2**31 - 1 marks rows without a new accel sample: those rows
  are left out of the accel series and counted). Integral dt is a float in seconds in old logs,
  an integer in µs in newer ones; both are returned in seconds.
* ``sensor_gyro`` / ``sensor_accel`` (instance = ``multi_id``) — ``x, y, z`` at
  ``timestamp_sample`` [µs] (``timestamp`` if absent): the latest filtered sample (a point value).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np

from .exceptions import AllanError

RELATIVE_TIMESTAMP_INVALID = 2**31 - 1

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


def _dataset(ulog: Any, name: str, instance: int, path: Path) -> dict[str, np.ndarray]:
    for d in ulog.data_list:
        if d.name == name and d.multi_id == instance:
            return dict(d.data)
    have = sorted({(d.name, d.multi_id) for d in ulog.data_list})
    raise AllanError(f"{path}: no topic {name!r} instance {instance} in the log (found {have})")


def _seconds(dt: np.ndarray) -> np.ndarray:
    """Integral dt as seconds: float fields already are, integer fields are µs."""
    return dt.astype(np.float64) if dt.dtype.kind == "f" else dt.astype(np.float64) * 1e-6


def read_ulog_imu(path: str | Path, topic: Topic = "sensor_combined", instance: int = 0) -> UlogImu:
    """Read gyro and accel from a PX4 ULog.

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
        Missing file, pyulog not installed, topic or instance not in the log.

    Examples
    --------
    >>> from allanrs._ulog import read_ulog_imu
    >>> from pathlib import Path
    >>> import os
    >>> p = Path(os.environ.get("ALLANRS_SHARED", "/work/shared")) / "data/roboto_px4_test_ulog/test.ulg"
    >>> imu = read_ulog_imu(p)
    >>> imu.gyro.shape, imu.sampling, int(imu.t_gyro_us[1] - imu.t_gyro_us[0])
    ((1737, 3), 'average', 4451)
    """
    p = Path(path)
    if not p.is_file():
        raise AllanError(f"`path`: no such ULog file: {p}")
    try:
        from pyulog import ULog
    except ImportError as exc:  # pragma: no cover - pyulog is a test dependency
        raise AllanError("reading ULog needs the `pyulog` package: pip install 'allanrs[ulog]'") from exc
    names = ["sensor_combined"] if topic == "sensor_combined" else ["sensor_gyro", "sensor_accel"]
    if topic not in ("sensor_combined", "sensor_gyro_accel"):
        raise AllanError(f"`topic` must be 'sensor_combined' or 'sensor_gyro_accel', got {topic!r}")
    ulog = ULog(str(p), message_name_filter_list=names)
    if topic == "sensor_combined":
        d = _dataset(ulog, "sensor_combined", instance, p)
        t = d["timestamp"].astype(np.int64)
        rel = d["accelerometer_timestamp_relative"].astype(np.int64)
        valid = rel != RELATIVE_TIMESTAMP_INVALID
        gyro = np.column_stack([d[f"gyro_rad[{i}]"] for i in range(3)]).astype(np.float64)
        accel = np.column_stack([d[f"accelerometer_m_s2[{i}]"] for i in range(3)]).astype(np.float64)
        return UlogImu(
            t_gyro_us=t,
            gyro=gyro,
            t_accel_us=(t + rel)[valid],
            accel=accel[valid],
            gyro_dt_s=_seconds(d["gyro_integral_dt"]),
            accel_dt_s=_seconds(d["accelerometer_integral_dt"])[valid],
            sampling="average",
            topic=topic,
            instance=instance,
            n_accel_invalid=int((~valid).sum()),
        )
    g = _dataset(ulog, "sensor_gyro", instance, p)
    a = _dataset(ulog, "sensor_accel", instance, p)

    def stamp(d: dict[str, np.ndarray]) -> np.ndarray:
        return (d["timestamp_sample"] if "timestamp_sample" in d else d["timestamp"]).astype(np.int64)

    return UlogImu(
        t_gyro_us=stamp(g),
        gyro=np.column_stack([g[c] for c in "xyz"]).astype(np.float64),
        t_accel_us=stamp(a),
        accel=np.column_stack([a[c] for c in "xyz"]).astype(np.float64),
        gyro_dt_s=None,
        accel_dt_s=None,
        sampling="point",
        topic=topic,
        instance=instance,
    )
