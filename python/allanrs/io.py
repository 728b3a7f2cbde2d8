"""Reading IMU recordings: MCAP (ROS 2, Rust reader), PX4 ULog, CSV, NPY/NPZ.

``read(path)`` returns an :class:`ImuRecording`; ``stream_adev(path)`` computes the six-axis
overlapping ADEV of an MCAP recording in one bounded-memory Rust pass, without the samples ever
reaching Python.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from . import _core
from . import timing as _timing
from ._progress import ProgressCallback
from ._stream import stream_arguments
from ._units import IMU_AXES, IMU_UNITS
from .estimate import _result, short_tau_correction_avar
from .exceptions import AllanError
from .result import AllanResult

TimeSource = Literal["header", "log"]

__all__ = ["ImuRecording", "catalog", "read", "stamp_summary", "stream_adev"]


@dataclass(frozen=True, repr=False, eq=False)
class ImuRecording:
    """Timestamped IMU samples read from a file.

    Attributes
    ----------
    t_ns : (N,) ndarray of int64
        Sample times in nanoseconds on the source's clock (ROS ``header.stamp``, MCAP log time,
        PX4 boot time, ...), sorted ascending.
    gyro : (N, 3) ndarray of float64 or None
        Angular rate x, y, z in rad/s (None when the source has no gyro).
    accel : (N, 3) ndarray of float64 or None
        Specific force x, y, z in m/s² (None when the source has no accelerometer).
    units : dict
        ``{"t_ns": "ns", "gyro": "rad/s", "accel": "m/s^2"}``.
    source : dict
        Provenance: ``path``, ``format``, ``topic``, ``time_source`` and format-specific notes.
    """

    t_ns: npt.NDArray[np.int64]
    gyro: npt.NDArray[np.float64] | None
    accel: npt.NDArray[np.float64] | None
    units: dict[str, str] = field(default_factory=lambda: {"t_ns": "ns", "gyro": "rad/s", "accel": "m/s^2"})
    source: dict[str, Any] = field(default_factory=dict)

    @property
    def n(self) -> int:
        """Number of samples."""
        return int(self.t_ns.size)

    @property
    def t(self) -> npt.NDArray[np.float64]:
        """Times in seconds from the first sample."""
        return (self.t_ns - self.t_ns[0]).astype(np.float64) * 1e-9 if self.n else np.zeros(0)

    @property
    def duration_s(self) -> float:
        """Last minus first time, s."""
        return float(self.t_ns[-1] - self.t_ns[0]) * 1e-9 if self.n >= 2 else 0.0

    @property
    def fs(self) -> float:
        """Mean sample rate (N - 1)/duration, Hz (nan when the times do not advance)."""
        d = self.duration_s
        return (self.n - 1) / d if d > 0 else float("nan")

    @property
    def axes(self) -> tuple[str, ...]:
        """Names of the columns of :attr:`samples`."""
        return tuple(
            a
            for a in IMU_AXES
            if (a[0] == "g" and self.gyro is not None) or (a[0] == "a" and self.accel is not None)
        )

    @property
    def axis_units(self) -> tuple[str, ...]:
        """Rate unit of each column of :attr:`samples`."""
        return tuple(u for a, u in zip(IMU_AXES, IMU_UNITS, strict=True) if a in self.axes)

    @property
    def samples(self) -> npt.NDArray[np.float64]:
        """(N, k) array of the available axes: gyro x, y, z then accel x, y, z."""
        parts = [p for p in (self.gyro, self.accel) if p is not None]
        return np.hstack(parts) if parts else np.zeros((self.n, 0))

    def to_dict(self) -> dict[str, Any]:
        """Metadata (no samples), JSON-serialisable."""
        return {
            "n": self.n,
            "duration_s": self.duration_s,
            "fs_hz": self.fs,
            "axes": list(self.axes),
            "units": dict(self.units),
            "source": dict(self.source),
        }

    def __repr__(self) -> str:
        src = self.source.get("format", "?")
        top = self.source.get("topic")
        return (
            f"ImuRecording({src}{' ' + top if top else ''}: {self.n} samples, {self.duration_s:.3f} s, "
            f"{self.fs:.4g} Hz, axes {', '.join(self.axes)})"
        )


# ---------------------------------------------------------------------------------------------
# MCAP


def catalog(path: str | Path) -> dict[str, Any]:
    """Channels (topic, schema, counts), chunking and truncation of an MCAP file.

    Raises
    ------
    AllanError
        Not an MCAP file, malformed records.
    OSError
        The file cannot be read.
    """
    return _core.mcap_catalog(str(path))


def _read_mcap(
    path: Path, topic: str | None, time: TimeSource, progress: ProgressCallback | None
) -> ImuRecording:
    out = _core.mcap_read(str(path), topic=topic, time=time, progress=progress)
    data = out["data"]
    cat = out["catalog"]
    _warn_truncated(cat)
    return ImuRecording(
        t_ns=out["t_ns"],
        gyro=np.ascontiguousarray(data[:, :3]),
        accel=np.ascontiguousarray(data[:, 3:]),
        source=_mcap_source(path, out, time),
    )


def _mcap_source(path: str | Path, out: dict[str, Any], time: str) -> dict[str, Any]:
    cat = out["catalog"]
    return {
        "path": str(path),
        "format": "mcap",
        "topic": out["topic"],
        "time_source": "header.stamp" if time == "header" else "mcap log_time",
        "indexed": cat["indexed"],
        "truncated": cat["truncated"],
    }


def _warn_truncated(cat: dict[str, Any]) -> None:
    if cat.get("truncated"):
        import warnings

        warnings.warn(
            f"{cat['path']}: {cat['truncated']}; the messages before that point were read",
            RuntimeWarning,
            stacklevel=3,
        )


def stream_adev(
    path: str | Path,
    topic: str | None = None,
    *,
    time: TimeSource = "header",
    taus: Literal["log", "octave", "decade", "all"] = "log",
    n_taus: int = 100,
    stop_ratio: float = 4.0,
    confidence: float | None = 0.683,
    repair: _timing.RepairMode = "auto",
    head: int = 65_536,
    sampling: _timing.SamplingKind = "average",
    short_tau_correction: Literal["white", "none"] = "white",
    progress: ProgressCallback | None = None,
) -> AllanResult:
    """Six-axis overlapping ADEV of an MCAP IMU topic in one streaming pass, timing repaired.

    The samples are decoded in Rust chunk by chunk (in parallel), checked and repaired
    (resampled, split at gaps) and folded into the exact fully overlapping estimator; they never
    reach Python, and memory does not grow with the recording's length.

    Parameters
    ----------
    path : str or Path
        ``.mcap`` file with a ROS 2 ``sensor_msgs/msg/Imu`` topic (CDR).
    topic : str, optional
        Topic to read; default: the only IMU topic of the file.
    time : {"header", "log"}
        Sample times: ``header.stamp`` (driver clock, default) or the MCAP log time.
    taus, n_taus, stop_ratio
        Generated τ grid, as in :func:`allanrs.adev` (explicit τ are not supported here).
    confidence : float or None
        Confidence level of the χ² intervals, as in :func:`allanrs.adev`. The stream keeps no
        phase buffer, so the noise type behind each EDF is read from the local slope of the
        AVAR curve (μ = −α − 1) instead of the lag-1 autocorrelation.
    repair : {"auto", "none", "resample"}
        Timing repair (THEORY.md §5.3; rule: :func:`allanrs.timing.repair_action` applied to the
        check of the first ``head`` stamps). ``"auto"``: a clean periodic clock is used as it is,
        real interval variation is resampled on the timestamps, a uniform clock with noisy stamps,
        gaps or duplicates goes on index time; ``"none"``: check only; ``"resample"``: always
        resample on the timestamps. Gaps longer than 4 periods split the record (no second
        difference spans them), shorter ones are filled with the local mean rate; repeated
        stamps are merged; each chunk is sorted by time and a backward step across chunks starts
        a segment.
    head : int
        Samples held back (about 56 bytes each) whose timing check fixes the grid rate (the
        fitted period), the gap thresholds and the decision before any sample is placed. A
        record shorter than ``head`` is repaired exactly as ``allanrs.adev(samples, t=t_ns,
        unit="ns")`` would.
    sampling : {"average", "point", "delta"}
        What each value is, for the resampler (see :func:`allanrs.resample`).
    short_tau_correction : {"white", "none"}
        As in :func:`allanrs.adev`: after resampling on the timestamps, add back the white-noise
        AVAR that interpolation removes.
    progress : callable, optional
        ``progress(done_bytes, total_bytes)``, called about every 100 ms.

    Returns
    -------
    AllanResult
        Six axes (gyro rad/s, accel m/s²); ``fs`` is the grid rate when the record was
        repaired (the head's fitted rate), else the mean rate of the stamps. ``timing`` is the
        check of every stamp (median and quantiles from the head) with ``timing.repair`` = what
        the resampler did; ``extra`` holds ``source``, ``stamps`` (quick statistics in arrival
        order), ``repair`` (``mode``, ``action``, ``head_samples``, ``head`` = the head's check,
        ``rate_discrepancy_ppm`` = full-record fitted rate against the head's, i.e. the relative
        error of τ, ``sorted_in_chunk``) and ``state_bytes``.

    Raises
    ------
    AllanError
        No (or several) IMU topics, malformed file or payload, too few samples.

    Notes
    -----
    State per axis: a ring buffer of 2·m_max + 65537 phase points (8 bytes each) plus one
    compensated sum per τ, i.e. about 16·fs·τ_max bytes per axis (THEORY.md §1.2, §7.4); the
    repair holds ``head`` samples until it decides, then O(1) per axis (plus 8 bytes per
    segment). τ whose m exceed a quarter of the longest segment are dropped, as in memory.

    Examples
    --------
    >>> import allanrs as ar
    >>> ar.io.stream_adev("missing.mcap")
    Traceback (most recent call last):
    ...
    OSError: missing.mcap: No such file or directory (os error 2)
    """
    if short_tau_correction not in ("white", "none"):
        raise AllanError(f"`short_tau_correction` must be 'white' or 'none', got {short_tau_correction!r}")
    kw = stream_arguments(
        topic,
        time,
        taus,
        n_taus,
        stop_ratio=stop_ratio,
        confidence=confidence,
        repair=repair,
        head=head,
        sampling=sampling,
    )
    out = _core.mcap_stream_oadev(str(path), progress=progress, **kw)
    return stream_result(out, path, kw, short_tau_correction)


def stream_result(
    out: dict[str, Any], path: str | Path, kw: dict[str, Any], short_tau_correction: str = "white"
) -> AllanResult:
    """The :class:`AllanResult` of :func:`stream_adev` from the raw output ``out`` of
    ``_core.mcap_stream_oadev(path, **kw)`` (the CLI starts that call before numpy is loaded)."""
    time, confidence, sampling = kw["time"], kw["confidence"], kw["sampling"]
    cat = out["catalog"]
    _warn_truncated(cat)
    grid = {"kind": "rate", "convention": "nist", "estimator": "overlapping", "confidence": confidence}
    rep = dict(out["repair"])
    rs = rep.pop("resample")
    rs_report = None
    if rs is not None:
        rs["white_psd"] = tuple(rs["white_psd"])
        rs_report = _timing.ResampleReport(**rs)
    rep["head"] = _timing._report(rep["head"])
    report = replace(_timing._report(out["timing"]), repair=rs_report)
    extra: dict[str, Any] = {
        "source": _mcap_source(path, out, time),
        "stamps": out["stamps"],
        "repair": rep,
        "state_bytes": int(out["state_bytes"]),
        "repair_state_bytes": int(out["repair_state_bytes"]),
        "alpha_source": "slope of the AVAR curve (the stream keeps no phase buffer)",
    }
    if short_tau_correction == "white":
        base = "timestamps" if rep["action"] == "resample" else "index"
        add = short_tau_correction_avar(out, rs_report, sampling, base)
        if add is not None:
            extra["short_tau_correction"] = add
    return _result(out, float(out["fs"]), 6, False, grid, IMU_AXES, IMU_UNITS, timing=report, extra=extra)


# ---------------------------------------------------------------------------------------------
# ULog (minimal reader; the lead may swap in python/allanrs/_ulog.py)


def _read_ulog(path: Path, topic: str | None) -> ImuRecording:
    try:
        from pyulog import ULog
    except ImportError as exc:  # pragma: no cover - pyulog is an optional extra
        raise AllanError("reading .ulg files needs pyulog: pip install 'allanrs[ulog]'") from exc
    name, _, inst = (topic or "sensor_combined").partition(":")
    instance = int(inst) if inst.isdigit() else 0
    if name not in ("sensor_combined", "sensor_gyro", "sensor_accel"):
        raise AllanError(
            f"`topic` for ULog must be sensor_combined, sensor_gyro[:i] or sensor_accel[:i], got {topic!r}"
        )
    with open(path, "rb") as f:
        if f.read(7) != b"ULog\x01\x12\x35":
            raise AllanError(
                f"{path}: not a readable ULog file (the magic bytes 'ULog' 01 12 35 are missing)"
            )
        f.seek(0)
        try:
            u = ULog(f, message_name_filter_list=[name])
        except Exception as exc:  # pyulog raises bare exceptions on damaged files
            raise AllanError(f"{path}: not a readable ULog file ({exc})") from exc
    found = [d for d in u.data_list if d.name == name and d.multi_id == instance]
    if not found:
        have = sorted({f"{d.name}:{d.multi_id}" for d in u.data_list})
        raise AllanError(f"{path}: ULog topic {name}:{instance} not found; have {', '.join(have) or 'none'}")
    d = found[0].data
    src: dict[str, Any] = {"path": str(path), "format": "ulog", "topic": f"{name}:{instance}"}
    gyro = accel = None
    if name == "sensor_combined":
        t_us = d["timestamp"].astype(np.int64)
        gyro = np.column_stack([d[f"gyro_rad[{i}]"] for i in range(3)]).astype(np.float64)
        accel = np.column_stack([d[f"accelerometer_m_s2[{i}]"] for i in range(3)]).astype(np.float64)
        src["time_source"] = (
            "timestamp (gyro sample time; accel = timestamp + accelerometer_timestamp_relative)"
        )
    else:
        key = "timestamp_sample" if "timestamp_sample" in d else "timestamp"
        t_us = d[key].astype(np.int64)
        xyz = np.column_stack([d[c] for c in ("x", "y", "z")]).astype(np.float64)
        gyro, accel = (xyz, None) if name == "sensor_gyro" else (None, xyz)
        src["time_source"] = key
    order = np.argsort(t_us, kind="stable")
    return ImuRecording(
        t_ns=t_us[order] * 1000,
        gyro=None if gyro is None else gyro[order],
        accel=None if accel is None else accel[order],
        source=src,
    )


# ---------------------------------------------------------------------------------------------
# CSV

_TIME_NAMES = (
    "t",
    "time",
    "timestamp",
    "stamp",
    "t_s",
    "time_s",
    "t_ns",
    "timestamp_ns",
    "time_ns",
    "t_us",
    "timestamp_us",
    "time_us",
    "t_ms",
    "timestamp_ms",
    "time_ms",
    "header.stamp",
    "field.header.stamp",
)
_XYZ, _012 = ("x", "y", "z"), ("0", "1", "2")
_PATTERNS = {
    "gyro": [
        (f, _XYZ)
        for f in (
            "g{}",
            "gyro_{}",
            "gyr_{}",
            "w{}",
            "omega_{}",
            "w_rs_s_{}",
            "angular_velocity_{}",
            "angular_velocity.{}",
        )
    ]
    + [("gyro_rad{}", _012)],
    "accel": [
        (f, _XYZ)
        for f in (
            "a{}",
            "accel_{}",
            "acc_{}",
            "a_rs_s_{}",
            "linear_acceleration_{}",
            "linear_acceleration.{}",
        )
    ]
    + [("accelerometer_m_s2{}", _012)],
}
_TRIPLES = {kind: tuple(tuple(f.format(c) for c in cs) for f, cs in pats) for kind, pats in _PATTERNS.items()}


def _norm(name: str) -> tuple[str, str]:
    """Normalised column name and the unit in brackets, e.g. ``'#timestamp [ns]'`` → ('timestamp', 'ns')."""
    s = name.strip().lstrip("#").strip().lower()
    unit = ""
    m = re.search(r"\s+\[([^\]]*)\]\s*$", s)
    if m:
        unit = m.group(1).strip()
        s = s[: m.start()].strip()
    s = s.replace("field.", "").replace("[", "").replace("]", "").replace(" ", "_")
    return s, unit


def _time_scale_ns(name: str, unit: str, t: np.ndarray) -> tuple[float, str]:
    for suffix, scale in (("ns", 1.0), ("us", 1e3), ("ms", 1e6), ("s", 1e9)):
        if unit == suffix or name.endswith("_" + suffix):
            return scale, f"{suffix} (from the column name)"
    dt = np.median(np.diff(t)) if t.size > 1 else 0.0
    if dt > 1e5:
        return 1.0, "ns (guessed from the median interval)"
    if dt > 10:
        return 1e3, "us (guessed from the median interval)"
    return 1e9, "s (guessed from the median interval)"


def _read_csv(path: Path, columns: Sequence[str] | None) -> ImuRecording:
    with open(path, encoding="utf-8", errors="replace") as f:
        header = f.readline()
    raw = [h for h in header.rstrip("\r\n").split(",")]
    normed = [_norm(h) for h in raw]
    names = [n for n, _ in normed]
    pick: list[int]
    if columns is not None:
        want = [c.strip() for c in (columns.split(",") if isinstance(columns, str) else columns)]
        if len(want) != 7:
            raise AllanError(
                f"`columns` must name 7 columns (time, gx, gy, gz, ax, ay, az), got {len(want)}: {want}"
            )
        pick = []
        for w in want:
            if w in raw:
                pick.append(raw.index(w))
            elif _norm(w)[0] in names:
                pick.append(names.index(_norm(w)[0]))
            else:
                raise AllanError(f"`columns`: {w!r} is not a column of {path}; columns are {raw}")
    else:
        t_idx = next((i for i, n in enumerate(names) if n in _TIME_NAMES), None)
        found: dict[str, list[int]] = {}
        for kind, triples in _TRIPLES.items():
            for tri in triples:
                if all(c in names for c in tri):
                    found[kind] = [names.index(c) for c in tri]
                    break
        if t_idx is None or len(found) < 2:
            raise AllanError(
                f"{path}: could not identify the time, gyro and accel columns from the header {raw}; "
                "name them with columns='t,gx,gy,gz,ax,ay,az' (CLI: --columns)"
            )
        pick = [t_idx, *found["gyro"], *found["accel"]]
    try:
        arr = np.loadtxt(path, delimiter=",", skiprows=1, usecols=pick, dtype=np.float64, ndmin=2)
    except ValueError as exc:
        raise AllanError(f"{path}: non-numeric data in the selected columns ({exc})") from exc
    if arr.shape[0] < 2:
        raise AllanError(f"{path}: need at least 2 data rows, got {arr.shape[0]}")
    if not np.all(np.isfinite(arr)):
        bad = int(np.argmax(~np.all(np.isfinite(arr), axis=1)))
        raise AllanError(f"{path}: non-finite value in data row {bad + 1}")
    tname, tunit = normed[pick[0]]
    scale, how = _time_scale_ns(tname, tunit, arr[:, 0])
    t_ns = np.rint(arr[:, 0] * scale).astype(np.int64)
    order = np.argsort(t_ns, kind="stable")
    return ImuRecording(
        t_ns=t_ns[order],
        gyro=arr[order, 1:4],
        accel=arr[order, 4:7],
        source={"path": str(path), "format": "csv", "columns": [raw[i] for i in pick], "time_unit": how},
    )


# ---------------------------------------------------------------------------------------------
# NPY / NPZ


def _read_npy(path: Path, fs: float | None) -> ImuRecording:
    try:
        obj = np.load(path, allow_pickle=False)
    except (ValueError, OSError) as exc:
        raise AllanError(f"{path}: not a readable .npy/.npz file ({exc})") from exc
    src: dict[str, Any] = {"path": str(path), "format": path.suffix.lstrip(".")}
    if isinstance(obj, np.lib.npyio.NpzFile):
        with obj:
            keys = set(obj.files)
            if not {"gyro", "accel"} <= keys:
                raise AllanError(
                    f"{path}: an .npz needs arrays 'gyro' and 'accel' (N, 3) and 't_ns' or 't_s'; "
                    f"has {sorted(keys)}"
                )
            gyro = np.asarray(obj["gyro"], dtype=np.float64)
            accel = np.asarray(obj["accel"], dtype=np.float64)
            if "t_ns" in keys:
                t_ns = np.asarray(obj["t_ns"]).astype(np.int64)
            elif "t_s" in keys:
                t_ns = np.rint(np.asarray(obj["t_s"], dtype=np.float64) * 1e9).astype(np.int64)
            elif fs is not None:
                t_ns = np.rint(np.arange(gyro.shape[0]) * (1e9 / fs)).astype(np.int64)
            else:
                raise AllanError(f"{path}: no 't_ns' or 't_s' array; give the sample rate (fs=, CLI --fs)")
    else:
        a = np.asarray(obj, dtype=np.float64)
        if a.ndim != 2 or a.shape[1] not in (6, 7):
            raise AllanError(
                f"{path}: an .npy must be (N, 7) [t_s, gx, gy, gz, ax, ay, az] or (N, 6) with fs=, "
                f"got {a.shape}"
            )
        if a.shape[1] == 7:
            t_ns = np.rint(a[:, 0] * 1e9).astype(np.int64)
            a = a[:, 1:]
        elif fs is not None:
            t_ns = np.rint(np.arange(a.shape[0]) * (1e9 / fs)).astype(np.int64)
        else:
            raise AllanError(f"{path}: an (N, 6) .npy has no times; give the sample rate (fs=, CLI --fs)")
        gyro, accel = a[:, :3], a[:, 3:]
    if gyro.shape != accel.shape or gyro.ndim != 2 or gyro.shape[1] != 3 or t_ns.shape != (gyro.shape[0],):
        raise AllanError(
            f"{path}: shapes do not match: t {t_ns.shape}, gyro {gyro.shape}, accel {accel.shape}"
        )
    order = np.argsort(t_ns, kind="stable")
    return ImuRecording(t_ns=t_ns[order], gyro=gyro[order], accel=accel[order], source=src)


# ---------------------------------------------------------------------------------------------


def read(
    path: str | Path,
    topic: str | None = None,
    *,
    time: TimeSource = "header",
    columns: str | Sequence[str] | None = None,
    fs: float | None = None,
    progress: ProgressCallback | None = None,
) -> ImuRecording:
    """Read an IMU recording (format chosen by the file extension).

    Parameters
    ----------
    path : str or Path
        ``.mcap`` (ROS 2 ``sensor_msgs/msg/Imu`` in CDR), ``.ulg`` (PX4), ``.csv``, ``.npy`` or ``.npz``.
    topic : str, optional
        MCAP: the IMU topic (default: the only one). ULog: ``sensor_combined`` (default),
        ``sensor_gyro[:i]`` or ``sensor_accel[:i]`` (instance ``i``, default 0).
    time : {"header", "log"}
        MCAP sample times: ``header.stamp`` (default) or MCAP log time.
    columns : str or sequence of str, optional
        CSV: the 7 columns ``time, gx, gy, gz, ax, ay, az`` when the header names are not recognised.
    fs : float, optional
        NPY (N, 6) / NPZ without times: the sample rate in Hz.
    progress : callable, optional
        MCAP: ``progress(done_bytes, total_bytes)``.

    Returns
    -------
    ImuRecording
        Sorted by time; gyro in rad/s, accel in m/s², times in ns.

    Raises
    ------
    AllanError
        Unknown extension, unsupported or malformed content, no IMU topic.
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
    """
    p = Path(path)
    ext = p.suffix.lower()
    if time not in ("header", "log"):
        raise AllanError(f"`time` must be 'header' or 'log', got {time!r}")
    if ext not in (".mcap", ".ulg", ".csv", ".npy", ".npz"):
        raise AllanError(f"`path` must end in .mcap, .ulg, .csv, .npy or .npz, got {p.name!r}")
    if ext == ".mcap":
        return _read_mcap(p, topic, time, progress)
    if not p.exists():
        raise FileNotFoundError(f"{p}: No such file or directory")
    if ext == ".ulg":
        return _read_ulog(p, topic)
    if ext == ".csv":
        return _read_csv(p, columns)
    return _read_npy(p, fs)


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
