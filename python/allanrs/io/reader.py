"""``read``: an IMU recording from a file, the format chosen by its extension."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from .._utils.progress import ProgressCallback
from .._utils.validate import positive
from ..exceptions import AllanError
from .files import SI_BY_DEFINITION, check_recording_file, file_format
from .mcap import TimeSource, read_mcap
from .recording import ImuRecording
from .still import apply_units, parse_units
from .tabular import read_csv, read_npy
from .ulog import read_ulog


def read(
    path: str | Path,
    topic: str | None = None,
    *,
    time: TimeSource = "header",
    columns: str | Sequence[str] | None = None,
    fs: float | None = None,
    progress: ProgressCallback | None = None,
    units: str | Mapping[str, str] | None = None,
) -> ImuRecording:
    """Read an IMU recording (format chosen by the file extension).

    Parameters
    ----------
    path : str or Path
        ``.mcap`` (ROS 2 ``sensor_msgs/msg/Imu`` in CDR), ``.ulg`` (PX4), ``.csv`` (or ``.csv.gz``),
        ``.npy`` or ``.npz``.
    topic : str, optional
        MCAP: the IMU topic (default: the only one). ULog: ``sensor_combined`` (default),
        ``sensor_gyro[:i]`` or ``sensor_accel[:i]`` (instance ``i``, default 0).
    time : {"header", "log"}
        MCAP sample times: ``header.stamp`` (default) or MCAP log time.
    columns : str or sequence, optional
        CSV: the 7 columns ``time, gx, gy, gz, ax, ay, az`` when the header names are not
        recognised (or the file has no header): each a column name or 0-based index, or ``"none"``
        (None) for one the file does not have — no time column (then give ``fs``), no gyro or
        no accelerometer (then that sensor is left out).
    fs : float, optional
        Files without sample times (CSV without a time column, NPY (N, 6), NPZ without
        ``t_ns``/``t_s``): the sample rate in Hz, sample ``i`` at ``i / fs``. Refused for a
        file that has times.
    progress : callable, optional
        MCAP: ``progress(done_bytes, total_bytes)``.
    units : str or mapping, optional
        Units of the file's samples when not SI, as the command line's ``--units``:
        ``"accel=g,gyro=deg/s"`` or ``{"accel": "g", "gyro": "deg/s"}`` (accel: m/s^2, g, mg;
        gyro: rad/s, deg/s, mrad/s). The samples are converted to SI and the conversion is
        recorded in ``source["unit_conversion"]``. CSV, NPY and NPZ only: refused for MCAP and
        ULog, whose message definitions fix SI units.

    Returns
    -------
    ImuRecording
        Sorted by time (rows out of order are counted in ``source["rows_out_of_order"]``); gyro
        in rad/s, accel in m/s² (either may be None), times in ns.

    Raises
    ------
    AllanError
        Unknown extension, unsupported or malformed content (NaN/inf, non-numeric fields: how
        many and where the first is), a Git LFS pointer or empty file, no IMU topic; ``fs`` or
        ``units`` for a format that fixes them.
    OSError
        The file cannot be opened.

    Notes
    -----
    ULog times: ``sensor_combined.timestamp`` (µs, gyro sample time; the accel sample is
    ``timestamp + accelerometer_timestamp_relative``); ``sensor_gyro``/``sensor_accel`` use
    ``timestamp_sample`` when logged. CSV time units come from the name (``_ns``, ``_us``, ``_ms``,
    ``_s`` or ``[ns]``) or, failing that, are guessed from the median interval (recorded in
    ``source["time_unit"]``).

    Examples
    --------
    >>> import numpy as np, allanrs as ar, tempfile, os
    >>> d = tempfile.mkdtemp(); p = os.path.join(d, "imu.npz")
    >>> rng = np.random.default_rng(0)
    >>> g, a = rng.standard_normal((1000, 3)), rng.standard_normal((1000, 3))
    >>> np.savez(p, t_s=np.arange(1000) / 100.0, gyro=g, accel=a)
    >>> rec = ar.io.read(p)
    >>> rec.n, round(rec.fs, 6), rec.samples.shape
    (1000, 100.0, (1000, 6))
    >>> ar.io.read(p, units="gyro=deg/s").source["unit_conversion"]["gyro"]["from"]
    'deg/s'
    """
    p = Path(path)
    if time not in ("header", "log"):
        raise AllanError(f"`time` must be 'header' or 'log', got {time!r}")
    fmt = file_format(p)
    if fs is not None:
        fs = positive("fs", fs, "a finite sample rate > 0 Hz")
    declared = parse_units(units) if units else {}
    check_recording_file(p)
    if fmt in ("mcap", "ulog") and fs is not None:
        raise AllanError(f"{p}: `fs` is only for files without sample times; an {fmt} file has them")
    if fmt in SI_BY_DEFINITION and declared:
        raise AllanError(
            f"{p}: `units` is for CSV, NPY and NPZ files; an {fmt} file's units are SI by definition "
            f"({SI_BY_DEFINITION[fmt]})"
        )
    if fmt == "mcap":
        rec = read_mcap(p, topic, time, progress)
    elif fmt == "ulog":
        rec = read_ulog(p, topic)
    elif fmt == "csv":
        rec = read_csv(p, columns, fs)
    else:
        rec = read_npy(p, fs)
    return apply_units(rec, declared)


def stamp_summary(t_ns: npt.ArrayLike) -> dict[str, Any]:
    """Timing statistics of sample times (ns), the same fields as the MCAP streaming pass.

    Examples
    --------
    >>> import numpy as np
    >>> s = stamp_summary(np.array([0, 10, 20, 20, 50]) * 1_000_000)
    >>> s["n"], s["n_duplicates"], s["n_gaps"], s["median_dt_ns"]
    (5, 1, 1, 10000000)
    """
    t = np.asarray(t_ns, dtype=np.int64)
    n = int(t.size)
    d = np.diff(t)
    window = d[:65_536]
    med = int(np.sort(window)[window.size // 2]) if window.size else 0
    span = int(t[-1] - t[0]) if n >= 2 else 0
    return {
        "n": n,
        "first_ns": int(t[0]) if n else 0,
        "last_ns": int(t[-1]) if n else 0,
        "duration_s": span * 1e-9,
        "mean_rate_hz": (n - 1) * 1e9 / span if span > 0 else None,
        "median_dt_ns": med,
        "min_dt_ns": int(d.min()) if d.size else None,
        "max_dt_ns": int(d.max()) if d.size else None,
        "n_backwards": int(np.count_nonzero(d < 0)),
        "n_duplicates": int(np.count_nonzero(d == 0)),
        "n_gaps": int(np.count_nonzero(d > med + med // 2)) if med > 0 else 0,
    }
