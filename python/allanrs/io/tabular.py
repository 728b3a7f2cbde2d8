"""CSV (``.csv``, ``.csv.gz``) and NumPy (``.npy``, ``.npz``) IMU recordings.

A recording has gyro and/or accelerometer columns (three axes each) and either sample times or
a sample rate ``fs`` (then sample ``i`` is at ``i / fs``). Nothing is dropped or filled: a NaN or
inf, a non-numeric field or a short row is an error naming how many there are and where the
first is; rows out of time order are sorted and counted (``source["rows_out_of_order"]``).

Temperature (°C): a CSV column named ``temperature`` or ``temp`` (``_c``/``_degc`` suffixes or a
``[°C]``/``[degC]``/``[C]`` unit allowed), an NPZ array ``temperature`` (N,): per row, NaN — in a
CSV also an empty cell, as pandas writes one — for a row without a reading (the channel is
interpolated from the rows that have one and the samples outside its span are counted,
:func:`allanrs.io.temperature.attach_temperature`). The IMU columns have no such rows: an empty
cell there is an error like any other missing value.
"""

from __future__ import annotations

import gzip
import re
import warnings
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import IO, Any

import numpy as np

from .._utils.units import IMU_AXES
from ..exceptions import AllanError
from .columns import ROLES, parse_columns, repeated_column
from .recording import ImuRecording
from .temperature import attach_temperature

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
_TEMP_NAMES = ("temperature", "temp", "temperature_c", "temp_c", "temperature_degc", "temp_degc")
_CELSIUS = ("", "c", "°c", "degc", "deg_c", "deg c", "celsius")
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


def _open_text(path: Path) -> IO[str]:
    if path.name.lower().endswith(".gz"):
        return gzip.open(path, "rt", encoding="utf-8", errors="replace", newline="")
    return open(path, encoding="utf-8", errors="replace", newline="")


def _is_number(s: str) -> bool:
    try:
        float(s)
    except ValueError:
        return False
    return True


def _lines(path: Path) -> Iterator[str]:
    try:
        with _open_text(path) as f:
            yield from f
    except (gzip.BadGzipFile, EOFError) as exc:
        raise AllanError(f"{path}: not a readable gzip file ({exc})") from exc


def _header(path: Path) -> tuple[list[str], bool]:
    """The first line's fields and whether it is a header (not all numbers)."""
    first = next(iter(_lines(path)), "")
    fields = [h.strip() for h in first.rstrip("\r\n").split(",")]
    return fields, not all(_is_number(h) for h in fields if h) or not any(fields)


def _detect(path: Path, raw: list[str]) -> list[int | None]:
    names = [_norm(h)[0] for h in raw]
    t_idx = next((i for i, n in enumerate(names) if n in _TIME_NAMES), None)
    found: dict[str, list[int]] = {}
    for kind, triples in _TRIPLES.items():
        for tri in triples:
            if all(c in names for c in tri):
                found[kind] = [names.index(c) for c in tri]
                break
    if not found:
        raise AllanError(
            f"{path}: could not identify the gyro or accel columns from the header {raw}; name them "
            "with `columns` (e.g. 't,gx,gy,gz,ax,ay,az'; none for a column the file does not have)"
        )
    none3: list[int | None] = [None, None, None]
    return [t_idx, *found.get("gyro", none3), *found.get("accel", none3)]


def _temperature_column(path: Path, raw: list[str], has_header: bool, used: list[int]) -> int | None:
    """The index of the temperature column (by header name), or None."""
    if not has_header:
        return None
    for i, h in enumerate(raw):
        name, unit = _norm(h)
        if name in _TEMP_NAMES and i not in used:
            if unit not in _CELSIUS:
                raise AllanError(
                    f"{path}: the temperature column {h.strip()!r} is in {unit!r}; only °C is read "
                    "(rename or convert the column)"
                )
            return i
    return None


def _resolve(path: Path, spec: list[str | int | None], raw: list[str], has_header: bool) -> list[int | None]:
    names = [_norm(h)[0] for h in raw]
    pick: list[int | None] = []
    for role, c in zip(ROLES, spec, strict=True):
        if c is None:
            pick.append(None)
        elif isinstance(c, str) and has_header and c in raw:
            pick.append(raw.index(c))
        elif isinstance(c, str) and has_header and _norm(c)[0] in names:
            pick.append(names.index(_norm(c)[0]))
        elif isinstance(c, int) and c < len(raw):
            pick.append(c)
        elif isinstance(c, int):
            raise AllanError(
                f"{path}: column index {c} ({role}) is out of range; the file has {len(raw)} columns (0 to "
                f"{len(raw) - 1})"
            )
        elif not has_header:
            raise AllanError(
                f"{path}: the file has no header line, so columns must be 0-based indices, got {c!r}"
            )
        else:
            raise AllanError(f"{path}: {c!r} is not a column of the file (for {role}); its columns are {raw}")
    return pick


def _scan_bad_fields(
    path: Path, pick: list[int], skip: int, n_fields: int, optional: int | None = None
) -> str:
    """Where the first malformed row is and how many there are (run only after a failed parse);
    an empty field of the ``optional`` column (the temperature) is a row without a reading."""
    short, bad, empty, first = 0, 0, 0, ""
    for lineno, line in enumerate(_lines(path), start=1):
        if lineno <= skip or not line.strip():
            continue
        fields = line.rstrip("\r\n").split(",")
        if len(fields) <= max(pick):
            short += 1
            if not first:
                first = f"line {lineno} has {len(fields)} fields, the header {n_fields}"
            continue
        for i in pick:
            if not fields[i].strip():
                if i != optional:
                    empty += 1
                    if not first:
                        first = (
                            f"line {lineno}, column {i} is empty (the IMU columns need a value on every row)"
                        )
            elif not _is_number(fields[i]):
                bad += 1
                if not first:
                    first = f"line {lineno}, column {i}: {fields[i].strip()!r} is not a number"
    parts = [f"{short} short row(s)"] if short else []
    if empty:
        parts.append(f"{empty} empty value(s)")
    if bad:
        parts.append(f"{bad} non-numeric value(s)")
    return f"{' and '.join(parts) or 'unreadable data'} in the selected columns; the first: {first or '?'}"


def _reading(s: str) -> float:
    """A temperature field: empty is a row without a reading (NaN, as pandas writes one)."""
    return float(s) if s.strip() else np.nan


def _load(
    path: Path,
    pick: list[int],
    skip: int,
    n_fields: int,
    dtype: Any = np.float64,
    optional: int | None = None,
) -> np.ndarray:
    conv: dict[int | str, Callable[[str], Any]] | None = None if optional is None else {optional: _reading}
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # "input contained no data": checked below
            return np.loadtxt(
                path,
                delimiter=",",
                skiprows=skip,
                usecols=pick,
                dtype=dtype,
                ndmin=2,
                comments=None,
                converters=conv,
            )
    except (gzip.BadGzipFile, EOFError) as exc:
        raise AllanError(f"{path}: not a readable gzip file ({exc})") from exc
    except (ValueError, IndexError) as exc:
        if dtype is not np.float64:
            raise
        raise AllanError(f"{path}: {_scan_bad_fields(path, pick, skip, n_fields, optional)}") from exc


def _line_of_row(path: Path, skip: int, row: int) -> int:
    """The 1-based line number of data row ``row`` (blank lines are not rows)."""
    seen = -1
    for lineno, line in enumerate(_lines(path), start=1):
        if lineno > skip and line.strip():
            seen += 1
            if seen == row:
                return lineno
    return -1  # pragma: no cover - the row was read from this file


def _non_finite(
    path: Path, values: np.ndarray, names: Sequence[str], where: Callable[[int], int], row_word: str
) -> AllanError | None:
    """The error for NaN/inf in ``values`` (rows × named columns): how many, and where the first
    is in sample order (``where`` maps the row index to what the user sees)."""
    bad = ~np.isfinite(values)
    n = int(np.count_nonzero(bad))
    if not n:
        return None
    r, c = np.argwhere(bad)[0]
    return AllanError(
        f"{path}: {n} non-finite value(s) (NaN or inf); the first is in {row_word} {where(int(r))}, "
        f"column {names[int(c)]}"
    )


def _row(r: int) -> int:
    return r


def read_csv(path: Path, columns: str | Sequence[str | int | None] | None, fs: float | None) -> ImuRecording:
    raw, has_header = _header(path)
    if columns is not None:
        pick = _resolve(path, parse_columns(columns), raw, has_header)
    elif not has_header:
        raise AllanError(
            f"{path}: the first line is numbers, not a header; give the columns by 0-based index with "
            "`columns` (e.g. '0,1,2,3,4,5,6'; none for a column the file does not have)"
        )
    else:
        pick = _detect(path, raw)
    skip = 1 if has_header else 0
    used = [i for i in pick if i is not None]
    for i in dict.fromkeys(used):  # a name and an index (or two names) for one column
        roles = [r for r, x in zip(ROLES, pick, strict=True) if x == i]
        if len(roles) > 1:
            shown = ",".join(
                "none" if x is None else (raw[x].strip() if has_header else str(x)) for x in pick
            )
            raise AllanError(f"{path}: " + repeated_column(raw[i].strip() if has_header else i, roles, shown))
    t_col = _temperature_column(path, raw, has_header, used)
    arr = _load(path, used + ([] if t_col is None else [t_col]), skip, len(raw), optional=t_col)
    temp = None if t_col is None else arr[:, -1]
    arr = arr[:, : len(used)]
    if arr.shape[0] < 2:
        what = "no data rows" if arr.shape[0] == 0 else "only 1 data row"
        raise AllanError(f"{path}: {what} after the header; a recording needs at least 2")
    label = [raw[i] if has_header else str(i) for i in used]
    err = _non_finite(path, arr, label, lambda row: _line_of_row(path, skip, row), "line")
    if err is not None:
        raise err
    cols = dict(zip(used, arr.T, strict=True))
    src: dict[str, Any] = {
        "path": str(path),
        "format": "csv",
        "columns": label,
        "column_roles": {r: label[used.index(i)] for r, i in zip(ROLES, pick, strict=True) if i is not None},
    }
    if pick[0] is not None:
        if fs is not None:
            raise _fs_with_times(path, f"the time column {label[0]!r}")
        tname, tunit = _norm(raw[pick[0]]) if has_header else ("", "")
        scale, how = _time_scale_ns(tname, tunit, cols[pick[0]])
        t_ns = _time_column_ns(path, pick[0], skip, scale, cols[pick[0]])
        src["time_unit"] = how
    else:
        t_ns = _times_from_rate(path, arr.shape[0], fs, "has no time column")
        src["time_unit"] = f"none: sample i at i / {fs:g} Hz"
    gyro, accel = (
        np.column_stack([cols[i] for i in part if i is not None]) if part[0] is not None else None
        for part in (pick[1:4], pick[4:7])
    )
    if temp is None or t_col is None:
        return _recording(t_ns, gyro, accel, src)
    return _recording(t_ns, gyro, accel, src, (temp, raw[t_col].strip()))


def _time_column_ns(path: Path, col: int, skip: int, scale: float, t: np.ndarray) -> np.ndarray:
    """Integer time columns are read as int64 (ns since 1970 do not fit a float64's 53 bits)."""
    if scale == 1.0 and np.all(t == np.rint(t)):
        try:
            return _load(path, [col], skip, 0, dtype=np.int64)[:, 0]
        except (ValueError, OverflowError):
            pass
    return np.rint(t * scale).astype(np.int64)


def _fs_with_times(path: Path, what: str) -> AllanError:
    return AllanError(f"{path}: `fs` is only for files without sample times, and this one has {what}")


def _times_from_rate(path: Path, n: int, fs: float | None, why: str) -> np.ndarray:
    if fs is None:
        raise AllanError(f"{path}: {why}; give the sample rate in Hz with `fs`")
    return np.rint(np.arange(n) * (1e9 / fs)).astype(np.int64)


def _recording(
    t_ns: np.ndarray,
    gyro: np.ndarray | None,
    accel: np.ndarray | None,
    src: dict[str, Any],
    temperature: tuple[np.ndarray, str] | None = None,
) -> ImuRecording:
    """Sorted by time; the rows that were out of order are counted. ``temperature``: a per-row
    channel and its name."""
    d = np.diff(t_ns)
    back = int(np.count_nonzero(d < 0))
    temp = None if temperature is None else temperature[0]
    if back:
        order = np.argsort(t_ns, kind="stable")
        src["rows_out_of_order"] = back
        t_ns = t_ns[order]
        gyro = None if gyro is None else gyro[order]
        accel = None if accel is None else accel[order]
        temp = None if temp is None else temp[order]
    rec = ImuRecording(t_ns=t_ns, gyro=gyro, accel=accel, source=src)
    if temperature is None or temp is None:
        return rec
    return attach_temperature(rec, t_ns, temp, temperature[1])


def _npz_times(path: Path, obj: Any, keys: set[str], n: int, fs: float | None) -> np.ndarray:
    for key, scale in (("t_ns", 1.0), ("t_s", 1e9)):
        if key in keys:
            if fs is not None:
                raise _fs_with_times(path, f"the array {key!r}")
            t = np.asarray(obj[key])
            if t.dtype.kind not in "iuf" or t.ndim != 1:
                raise AllanError(f"{path}: {key!r} must be a 1-D numeric array, got {t.dtype} {t.shape}")
            if t.dtype.kind == "f":
                err = _non_finite(path, t[:, None], [key], _row, "row")
                if err is not None:
                    raise err
                return np.rint(t * scale).astype(np.int64)
            return t.astype(np.int64) * int(scale)
    return _times_from_rate(path, n, fs, "has no 't_ns' or 't_s' array")


def _npz_temperature(path: Path, obj: Any, keys: set[str], n: int) -> np.ndarray | None:
    if "temperature" not in keys:
        return None
    a = np.asarray(obj["temperature"])
    if a.dtype.kind not in "iuf" or a.shape != (n,):
        raise AllanError(
            f"{path}: 'temperature' must be a numeric (N,) array of °C, one per sample ({n}), "
            f"got {a.dtype} {a.shape}"
        )
    return a.astype(np.float64)


def _xyz(path: Path, obj: Any, key: str) -> np.ndarray:
    a = np.asarray(obj[key])
    if a.dtype.kind not in "iuf" or a.ndim != 2 or a.shape[1] != 3:
        raise AllanError(f"{path}: {key!r} must be a numeric (N, 3) array, got {a.dtype} {a.shape}")
    return a.astype(np.float64)


def read_npy(path: Path, fs: float | None) -> ImuRecording:
    try:
        obj = np.load(path, allow_pickle=False)
    except (ValueError, OSError, EOFError) as exc:
        raise AllanError(f"{path}: not a readable .npy/.npz file ({exc})") from exc
    src: dict[str, Any] = {"path": str(path), "format": path.suffix.lstrip(".").lower()}
    if isinstance(obj, np.lib.npyio.NpzFile):
        with obj:
            keys = set(obj.files)
            if not keys & {"gyro", "accel"}:
                raise AllanError(
                    f"{path}: an .npz needs an array 'gyro' and/or 'accel' (N, 3) and 't_ns' or 't_s' "
                    f"(or `fs`); has {sorted(keys)}"
                )
            gyro = _xyz(path, obj, "gyro") if "gyro" in keys else None
            accel = _xyz(path, obj, "accel") if "accel" in keys else None
            n = (gyro if gyro is not None else accel).shape[0]  # type: ignore[union-attr]
            if gyro is not None and accel is not None and gyro.shape != accel.shape:
                raise AllanError(f"{path}: 'gyro' {gyro.shape} and 'accel' {accel.shape} differ in length")
            t_ns = _npz_times(path, obj, keys, n, fs)
            temp = _npz_temperature(path, obj, keys, n)
        if t_ns.shape != (n,):
            raise AllanError(f"{path}: {n} samples but {t_ns.shape[0]} times")
        names = [
            a for a in IMU_AXES if (a[0] == "g" and gyro is not None) or (a[0] == "a" and accel is not None)
        ]
        vals = np.hstack([p for p in (gyro, accel) if p is not None])
        err = _non_finite(path, vals, names, _row, "row")
        if err is not None:
            raise err
        return _recording(t_ns, gyro, accel, src, None if temp is None else (temp, "temperature"))
    a = np.asarray(obj)
    if a.dtype.kind not in "iuf" or a.ndim != 2 or a.shape[1] not in (6, 7):
        raise AllanError(
            f"{path}: an .npy must be a numeric (N, 7) [t_s, gx, gy, gz, ax, ay, az] or (N, 6) array with "
            f"`fs`, got {a.dtype} {a.shape} (one sensor only: an .npz with 'gyro' or 'accel')"
        )
    a = a.astype(np.float64)
    if a.shape[1] == 7 and fs is not None:
        raise _fs_with_times(path, "a time column (N, 7)")
    names = (["t_s"] if a.shape[1] == 7 else []) + list(IMU_AXES)
    err = _non_finite(path, a, names, _row, "row")
    if err is not None:
        raise err
    if a.shape[1] == 7:
        t_ns = np.rint(a[:, 0] * 1e9).astype(np.int64)
        a = a[:, 1:]
    else:
        t_ns = _times_from_rate(path, a.shape[0], fs, "is an (N, 6) array without times")
    return _recording(t_ns, a[:, :3], a[:, 3:], src)
