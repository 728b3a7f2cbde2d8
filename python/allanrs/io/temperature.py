"""Sensor temperature of an IMU recording (docs/theory.md §12.3).

A temperature channel is slow (PX4 logs ``sensor_gyro.temperature`` at ~1 Hz) and has its own
stamps; :func:`attach_temperature` puts it onto the sample times by linear interpolation in Rust
(``allan_core::io::channel``), leaving NaN (and a count) outside the channel's time span.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np
import numpy.typing as npt

from .. import _core
from .recording import ImuRecording

#: Why a channel that exists is not used as a temperature.
ALL_ZERO = "every value is exactly 0 °C (not measured; PX4 SITL logs 0)"
NO_VALUE = "no finite value"


def channel_problem(values: npt.ArrayLike) -> str | None:
    """Why ``values`` cannot serve as a temperature (None when they can)."""
    v = np.asarray(values, dtype=np.float64)
    fin = v[np.isfinite(v)]
    if fin.size == 0:
        return NO_VALUE
    if not fin.any():
        return ALL_ZERO
    return None


def attach_temperature(
    rec: ImuRecording, stamps_ns: npt.ArrayLike, values: npt.ArrayLike, name: str
) -> ImuRecording:
    """``rec`` with :attr:`~ImuRecording.temperature` from the channel ``(stamps_ns, values)``.

    Parameters
    ----------
    rec : ImuRecording
        The samples.
    stamps_ns : (M,) array_like of int
        Times of the channel's readings, ns on the samples' clock.
    values : (M,) array_like of float
        Temperatures, °C (NaN/inf readings are left out and counted).
    name : str
        Where the channel comes from (``"sensor_gyro:0"``, a CSV column name, an MCAP topic).

    Returns
    -------
    ImuRecording
        With ``temperature`` (N,) in °C, NaN outside the channel's span, and
        ``source["temperature"]``: ``from``, ``n_readings``, ``rate_hz``, ``min_c``, ``max_c``,
        ``n_outside_span`` (= ``n_before + n_after``), ``n_skipped``. A channel with no finite
        value, or only exact zeros (not measured), leaves ``temperature`` None and says why in
        ``source["temperature"]["absent"]``.

    Examples
    --------
    >>> import numpy as np, allanrs as ar
    >>> from allanrs.io.temperature import attach_temperature
    >>> rec = ar.io.ImuRecording(np.arange(5) * 500_000_000, np.zeros((5, 3)), None)
    >>> r = attach_temperature(rec, [0, 1_000_000_000], [30.0, 31.0], "demo")
    >>> r.temperature.tolist(), r.source["temperature"]["n_outside_span"]
    ([30.0, 30.5, 31.0, nan, nan], 2)
    """
    s = np.ascontiguousarray(stamps_ns, dtype=np.int64)
    v = np.ascontiguousarray(values, dtype=np.float64)
    info = channel_summary(s, v, name)
    if "absent" in info:
        return replace(rec, temperature=None, source={**rec.source, "temperature": info})
    out = _core.channel_onto_samples(s, v, np.ascontiguousarray(rec.t_ns, dtype=np.int64))
    info.update(
        n_outside_span=int(out["n_before"]) + int(out["n_after"]),
        n_before=int(out["n_before"]),
        n_after=int(out["n_after"]),
    )
    return replace(rec, temperature=out["values"], source={**rec.source, "temperature": info})


def channel_summary(stamps_ns: npt.ArrayLike, values: npt.ArrayLike, name: str) -> dict[str, Any]:
    """``from``, ``unit``, ``n_readings``, ``rate_hz``, ``min_c``, ``max_c``, ``n_skipped`` of a
    temperature channel, or ``from`` and ``absent`` (why it is not usable)."""
    s = np.asarray(stamps_ns, dtype=np.int64)
    v = np.asarray(values, dtype=np.float64)
    why = channel_problem(v)
    if why is not None:
        return {"from": name, "absent": why}
    ok = np.isfinite(v)
    n = int(ok.sum())
    span_s = float(s[ok].max() - s[ok].min()) * 1e-9
    return {
        "from": name,
        "unit": "degC",
        "n_readings": n,
        "rate_hz": (n - 1) / span_s if span_s > 0 else None,
        "min_c": float(v[ok].min()),
        "max_c": float(v[ok].max()),
        "n_skipped": int(v.size - n),
    }


def mcap_temperature(path: str, imu_topic: str, time: str) -> tuple[dict[str, Any] | None, Any]:
    """The Temperature topic matched to ``imu_topic`` (docs/theory.md §12.3): its summary (None
    when the file has no Temperature topic) and the raw readings (``_core.mcap_temperature``)."""
    out = _core.mcap_temperature(str(path), imu_topic=imu_topic, time=time)
    if out is None:
        return None, None
    if out["topic"] is None:
        return {"from": "sensor_msgs/msg/Temperature", "absent": out.get("problem", "?")}, None
    return channel_summary(out["t_ns"], out["celsius"], out["topic"]), out


def temperature_line(source: dict[str, Any]) -> str | None:
    """The read summary's temperature line (``temperature: 31.2–44.8 °C from sensor_gyro:0 ...``)."""
    info = source.get("temperature")
    if not info:
        return None
    if "absent" in info:
        return f"temperature: none ({info['from']}: {info['absent']})"
    rate = info.get("rate_hz")
    parts = [f"{info['n_readings']} readings" + (f" at {rate:.3g} Hz" if rate else "")]
    if info.get("n_outside_span"):
        parts.append(f"{info['n_outside_span']} samples outside its span left NaN")
    return f"temperature: {info['min_c']:.1f}–{info['max_c']:.1f} °C from {info['from']} ({'; '.join(parts)})"
