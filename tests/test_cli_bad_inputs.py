"""allanrs-cli on bad input: one line in the CLI's words, the right exit code, nothing written.

Every case builds its input here with the fault planted at a known place, so the counts and
positions the message must give are known by construction. For each case the run must:

* exit with the expected code (1 data or format error, 2 usage error);
* print exactly one line on stderr, starting ``allanrs-cli``, matching the expected text, with no
  traceback, no Python warning and no API spelling (backticked names, ``fs=``);
* leave nothing in ``--out`` (none of allan.csv, allan.png, result.json, imu.yaml, no temporary
  folder; an ``--out`` folder that did not exist is not created).
"""

from __future__ import annotations

import gzip
import re
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

import mcap_fixtures as mf
from conftest import cli_run
from ulog_fixtures import write_ulog

N, FS = 3000, 100.0
HEADER = "t,gx,gy,gz,ax,ay,az"


def _rows(n: int = N, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    x = 1e-3 * rng.standard_normal((n, 6))
    x[:, 5] += 9.80665
    return x


def _csv(path: Path, header: str | None, t: np.ndarray | None, rows: np.ndarray) -> Path:
    cols = ([t] if t is not None else []) + [rows[:, j] for j in range(rows.shape[1])]
    lines = [",".join(repr(float(c[i])) for c in cols) for i in range(rows.shape[0])]
    text = ((header + "\n") if header is not None else "") + "\n".join(lines) + "\n"
    path.write_text(text)
    return path


def _t(n: int = N) -> np.ndarray:
    return np.arange(n) / FS


def _nan_npy(d: Path, cols: int) -> Path:
    """11 NaNs: the first at row 1234 of gyro_z, then ten on gyro_x from row 2000 on."""
    x = _rows()
    x[1234, 2] = np.nan
    x[2000:2010, 0] = np.nan
    a = np.column_stack([_t(), x]) if cols == 7 else x
    np.save(d / f"nan{cols}.npy", a)
    return d / f"nan{cols}.npy"


def _bag(d: Path, name: str = "bag.mcap", n: int = 4000, other: bool = False) -> Path:
    t, rows = mf.imu_values(n, seed=3, fs=200.0)
    return mf.write_raw(d / name, {"/imu/data": (t, rows)}, other_schema=other)


def _ulog(d: Path, name: str = "log.ulg", n: int = 2000) -> Path:
    t_us = 1_000_000 + np.arange(n, dtype=np.int64) * 5000
    return write_ulog(d / name, [("sensor_combined", 0, t_us, _rows(n))])


def _cut(path: Path, drop: int) -> Path:
    """``path`` without its last ``drop`` bytes, as ``cut_<name>``."""
    out = path.with_name("cut_" + path.name)
    out.write_bytes(path.read_bytes()[:-drop])
    return out


def _lfs(path: Path) -> Path:
    path.write_text(
        "version https://git-lfs.github.com/spec/v1\n"
        "oid sha256:4d7a214614ab2935c943f9e0ff69d22eadbb8f32b1258daaa5e2ca24d17e2393\n"
        "size 123456\n"
    )
    return path


def _write(path: Path, data: bytes | str) -> Path:
    if isinstance(data, str):
        path.write_text(data)
    else:
        path.write_bytes(data)
    return path


def _csv_with(d: Path, name: str, edit: Callable[[list[str]], None], header: str = HEADER) -> Path:
    p = _csv(d / name, header, _t(), _rows())
    lines = p.read_text().splitlines()
    edit(lines)
    p.write_text("\n".join(lines) + "\n")
    return p


def _set(lines: list[str], lineno: int, col: int, value: str) -> None:
    """Field ``col`` of 1-based line ``lineno``."""
    f = lines[lineno - 1].split(",")
    f[col] = value
    lines[lineno - 1] = ",".join(f)


def _npz(d: Path, name: str, **arrays: np.ndarray) -> Path:
    np.savez(d / name, **arrays)  # type: ignore[arg-type]
    return d / name


# argv: the command line split on spaces, or a function of the case's folder that builds the
# input file(s) and returns the argv.
Case = tuple[str, str | Callable[[Path], list[str]], int, str]

CASES: list[Case] = [
    # --- the sample rate: checked when the options are parsed -----------------------------
    (
        "fs-negative",
        lambda d: ["analyze", str(_nan_npy(d, 6)), "--fs", "-5"],
        2,
        r"--fs: must be a finite sample rate > 0 Hz, got '-5'",
    ),
    ("fs-zero", "analyze x.npy --fs 0", 2, r"--fs: must be a finite sample rate > 0 Hz, got '0'"),
    ("fs-nan", "analyze x.npy --fs nan", 2, r"--fs: must be .* got 'nan'"),
    ("fs-inf", "analyze x.npy --fs inf", 2, r"--fs: must be .* got 'inf'"),
    ("fs-minus-inf", "analyze x.npy --fs=-inf", 2, r"--fs: must be .* got '-inf'"),
    ("fs-text", "analyze x.npy --fs fast", 2, r"--fs: must be .* got 'fast'"),
    ("fs-on-info", "info x.npy --fs -1", 2, r"--fs: must be .* got '-1'"),
    # --- other options ---------------------------------------------------------------------
    ("taus-zero", "analyze --example --taus log:0", 2, r"--taus log:N needs N >= 1"),
    ("taus-unknown", "analyze --example --taus weekly", 2, r"--taus must be log\[:N\]"),
    ("time-choice", "analyze --example --time wall", 2, r"argument --time: invalid choice: 'wall'"),
    ("repair-choice", "analyze --example --repair magic", 2, r"invalid choice: 'magic'"),
    (
        "terms-unknown",
        "analyze --example --terms white,pink",
        2,
        r"--terms: must name terms among .*got 'pink'",
    ),
    (
        "terms-repeated",
        "analyze --example --terms white,white",
        2,
        r"must not repeat a term, got 'white' twice",
    ),
    (
        "columns-count",
        "analyze x.csv --columns t,gx,gy",
        2,
        r"--columns: must name 7 columns .* got 3: t,gx,gy",
    ),
    (
        "columns-half-sensor",
        "analyze x.csv --columns t,gx,none,gz,ax,ay,az",
        2,
        r"the gyro needs all three axes or none",
    ),
    (
        "columns-no-sensor",
        "analyze x.csv --columns t,none,none,none,-,-,-",
        2,
        r"name the gyro or the accel columns",
    ),
    ("no-file", "analyze", 2, r"give either a FILE or --example"),
    ("file-and-example", "analyze x.npy --example", 2, r"give either a FILE or --example"),
    ("fs-with-example", "analyze --example --fs 100", 2, r"--fs, --columns and --topic are for a FILE"),
    ("unknown-command", "frobnicate", 2, r"invalid choice: 'frobnicate'"),
    ("unknown-option", "analyze --example --colour", 2, r"unrecognized arguments: --colour"),
    (
        "fs-with-mcap",
        lambda d: ["analyze", str(_bag(d)), "--fs", "200"],
        2,
        r"--fs is for files without sample times .*bag\.mcap has them",
    ),
    (
        "units-with-mcap",
        lambda d: ["analyze", str(_bag(d)), "--units", "gyro=deg/s"],
        2,
        r"--units is for CSV, NPY and NPZ files; .*bag\.mcap is mcap, whose units are SI by definition "
        r"\(ROS 2 sensor_msgs/msg/Imu is rad/s and m/s\^2\)",
    ),
    (
        "units-with-ulog",
        lambda d: ["analyze", str(_ulog(d)), "--units", "accel=g"],
        2,
        r"--units is for CSV, NPY and NPZ files; .*log\.ulg is ulog, whose units are SI by definition "
        r"\(PX4's sensor_combined, sensor_gyro and sensor_accel are rad/s and m/s\^2\)",
    ),
    (
        "columns-with-npy",
        lambda d: ["analyze", str(_nan_npy(d, 7)), "--columns", "0,1,2,3,4,5,6"],
        2,
        r"--columns is for CSV files; .*nan7\.npy is npy",
    ),
    # --- files that are not recordings -------------------------------------------------------
    ("missing-file", lambda d: ["analyze", str(d / "nope.csv")], 1, r"nope\.csv: No such file or directory"),
    (
        "directory",
        lambda d: ["analyze", str(_mkdir(d / "rec.mcap"))],
        1,
        r"rec\.mcap: is a directory, not a recording file",
    ),
    (
        "unknown-type",
        lambda d: ["analyze", str(_write(d / "imu.txt", "1,2\n"))],
        1,
        r"imu\.txt: unknown file type; the name must end in \.mcap, \.ulg, \.csv, \.npy, \.npz or \.csv\.gz",
    ),
    (
        "empty-mcap",
        lambda d: ["analyze", str(_write(d / "e.mcap", b""))],
        1,
        r"e\.mcap: the file is empty \(0 bytes\)",
    ),
    (
        "empty-csv",
        lambda d: ["analyze", str(_write(d / "e.csv", b""))],
        1,
        r"e\.csv: the file is empty \(0 bytes\)",
    ),
    (
        "lfs-mcap",
        lambda d: ["analyze", str(_lfs(d / "bag.mcap"))],
        1,
        r"bag\.mcap: a Git LFS pointer file \(\d+ bytes\) standing for 123456 bytes of data, "
        r"not the recording itself; fetch the data with: git lfs pull",
    ),
    (
        "lfs-mcap-in-memory",
        lambda d: ["analyze", str(_lfs(d / "bag.mcap")), "--in-memory"],
        1,
        r"a Git LFS pointer file",
    ),
    ("lfs-mcap-info", lambda d: ["info", str(_lfs(d / "bag.mcap"))], 1, r"a Git LFS pointer file"),
    ("lfs-ulog", lambda d: ["analyze", str(_lfs(d / "log.ulg"))], 1, r"log\.ulg: a Git LFS pointer file"),
    ("lfs-csv", lambda d: ["analyze", str(_lfs(d / "imu.csv"))], 1, r"imu\.csv: a Git LFS pointer file"),
    (
        "garbage-mcap",
        lambda d: ["analyze", str(_write(d / "g.mcap", b"hello, not an mcap file at all"))],
        1,
        r"g\.mcap: .*not an MCAP file",
    ),
    (
        "garbage-ulog",
        lambda d: ["analyze", str(_write(d / "g.ulg", b"not a ulog"))],
        1,
        r"g\.ulg: not a readable ULog file",
    ),
    (
        "garbage-npy",
        lambda d: ["analyze", str(_write(d / "g.npy", b"\x93NUMPY garbage")), "--fs", "100"],
        1,
        r"g\.npy: not a readable \.npy/\.npz file",
    ),
    (
        "garbage-gz",
        lambda d: ["analyze", str(_write(d / "g.csv.gz", b"not gzip data"))],
        1,
        r"g\.csv\.gz: not a readable gzip file",
    ),
    # --- MCAP contents -----------------------------------------------------------------------
    (
        "mcap-truncated",
        lambda d: ["analyze", str(mf.truncate(_bag(d), d / "cut.mcap", 0.5))],
        1,
        r"cut\.mcap: the file is truncated \(.*the file ends first\); "
        r"the \d+ samples before that point can be analysed with --allow-truncated",
    ),
    (
        "mcap-truncated-in-memory",
        lambda d: ["analyze", str(mf.truncate(_bag(d), d / "cut.mcap", 0.5)), "--in-memory"],
        1,
        r"the file is truncated .* --allow-truncated",
    ),
    (
        "ulog-truncated",
        lambda d: ["analyze", str(_cut(_ulog(d), 20))],
        1,
        # the fixture's messages are 49 bytes (3 of header, a 2-byte id, 44 of sensor_combined)
        r"cut_log\.ulg: the file is truncated \(the file ends inside a message at byte \d+, 20 of its 49 "
        r"bytes missing\); the 1999 samples before that point can be analysed with --allow-truncated$",
    ),
    (
        "mcap-no-imu-topic",
        lambda d: ["analyze", str(_bag(d, other=True)), "--topic", "/pose"],
        1,
        r"not sensor_msgs/msg/Imu",
    ),
    (
        "mcap-missing-topic",
        lambda d: ["analyze", str(_bag(d)), "--topic", "/nope"],
        1,
        r'topic "/nope" not found',
    ),
    # --- NaN and inf: how many and where the first is ---------------------------------------
    (
        "npy6-nan",
        lambda d: ["analyze", str(_nan_npy(d, 6)), "--fs", "100"],
        1,
        r"nan6\.npy: 11 non-finite value\(s\) \(NaN or inf\); the first is in row 1234, column gyro_z$",
    ),
    (
        "npy7-nan",
        lambda d: ["analyze", str(_nan_npy(d, 7))],
        1,
        r"nan7\.npy: 11 non-finite value\(s\) \(NaN or inf\); the first is in row 1234, column gyro_z$",
    ),
    (
        "csv-nan",
        lambda d: ["analyze", str(_csv_with(d, "n.csv", _plant_csv_nans))],
        1,
        r"n\.csv: 4 non-finite value\(s\) \(NaN or inf\); the first is in line 101, column az$",
    ),
    (
        "csv-nan-time",
        lambda d: ["analyze", str(_csv_with(d, "nt.csv", lambda ls: _set(ls, 51, 0, "nan")))],
        1,
        r"nt\.csv: 1 non-finite value\(s\) .* line 51, column t$",
    ),
    (
        "npz-nan-time",
        lambda d: [
            "analyze",
            str(_npz(d, "nt.npz", t_s=_nan_at(_t(), 77), gyro=_rows()[:, :3], accel=_rows()[:, 3:])),
        ],
        1,
        r"nt\.npz: 1 non-finite value\(s\) .* row 77, column t_s$",
    ),
    (
        "npz-inf-accel",
        lambda d: ["analyze", str(_npz(d, "ia.npz", t_s=_t(), accel=_inf_at(_rows()[:, 3:], 5, 1)))],
        1,
        r"ia\.npz: 1 non-finite value\(s\) .* row 5, column accel_y$",
    ),
    # --- CSV structure -----------------------------------------------------------------------
    (
        "csv-header-only",
        lambda d: ["analyze", str(_write(d / "h.csv", HEADER + "\n"))],
        1,
        r"h\.csv: no data rows after the header; a recording needs at least 2$",
    ),
    (
        "csv-one-row",
        lambda d: ["analyze", str(_write(d / "one.csv", HEADER + "\n0,1,2,3,4,5,6\n"))],
        1,
        r"one\.csv: only 1 data row after the header",
    ),
    (
        "csv-unknown-header",
        lambda d: ["analyze", str(_csv(d / "u.csv", "when,p,q,r,s,u,v", _t(), _rows()))],
        1,
        r"u\.csv: could not identify the gyro or accel columns from the header .*; name them with --columns",
    ),
    (
        "csv-no-header",
        lambda d: ["analyze", str(_csv(d / "nh.csv", None, _t(), _rows()))],
        1,
        r"nh\.csv: the first line is numbers, not a header; give the columns by 0-based index with --columns",
    ),
    (
        "csv-non-numeric",
        lambda d: ["analyze", str(_csv_with(d, "nn.csv", _plant_text))],
        1,
        r"nn\.csv: 2 non-numeric value\(s\) in the selected columns; "
        r"the first: line 8, column 3: 'abc' is not a number$",
    ),
    (
        "csv-short-row",
        lambda d: ["analyze", str(_csv_with(d, "sr.csv", _cut_row))],
        1,
        r"sr\.csv: 1 short row\(s\) in the selected columns; the first: line 12 has 5 fields, the header 7$",
    ),
    (
        "csv-empty-field",
        lambda d: ["analyze", str(_csv_with(d, "ef.csv", lambda ls: _set(ls, 30, 4, "")))],
        1,
        r"ef\.csv: 1 empty value\(s\) in the selected columns; the first: line 30, column 4 is empty "
        r"\(the IMU columns need a value on every row\)$",
    ),
    (
        "columns-repeated",
        "analyze x.csv --fs 100 --columns none,0,0,0,3,4,5",
        2,
        r"--columns: column 0 is given for gyro_x, gyro_y, gyro_z; each of time, gx … az needs its own "
        r"column, got none,0,0,0,3,4,5",
    ),
    (
        "columns-repeated-by-name-and-index",
        lambda d: [
            "analyze",
            str(_csv(d / "c.csv", HEADER, _t(), _rows())),
            "--columns",
            "t,gx,1,gz,ax,ay,az",
        ],
        1,
        r"c\.csv: --columns: column gx is given for gyro_x, gyro_y; each of time, gx … az needs its own "
        r"column, got t,gx,gx,gz,ax,ay,az$",
    ),
    (
        "csv-column-missing",
        lambda d: [
            "analyze",
            str(_csv(d / "c.csv", HEADER, _t(), _rows())),
            "--columns",
            "t,gx,gy,gz,ax,ay,zz",
        ],
        1,
        r"c\.csv: 'zz' is not a column of the file \(for accel_z\); its columns are",
    ),
    (
        "csv-column-index-range",
        lambda d: ["analyze", str(_csv(d / "c.csv", HEADER, _t(), _rows())), "--columns", "0,1,2,3,4,5,9"],
        1,
        r"column index 9 \(accel_z\) is out of range; the file has 7 columns \(0 to 6\)",
    ),
    (
        "csv-no-time-no-fs",
        lambda d: ["analyze", str(_csv(d / "nt.csv", "gx,gy,gz,ax,ay,az", None, _rows()))],
        1,
        r"nt\.csv: has no time column; give the sample rate in Hz with --fs$",
    ),
    (
        "csv-time-and-fs",
        lambda d: ["analyze", str(_csv(d / "c.csv", HEADER, _t(), _rows())), "--fs", "100"],
        1,
        r"c\.csv: --fs is only for files without sample times, and this one has the time column 't'",
    ),
    (
        "csv-times-equal",
        lambda d: ["analyze", str(_csv(d / "eq.csv", HEADER, np.zeros(N), _rows()))],
        1,
        r"eq\.csv: .*(equal|do not advance)",
    ),
    (
        "csv-too-short",
        lambda d: ["analyze", str(_csv(d / "s.csv", HEADER, _t(3), _rows(3)))],
        1,
        r"need at least \d+ samples|too short|at least",
    ),
    (
        "three-samples",
        lambda d: ["analyze", str(_save(d / "s3.npy", _rows(3))), "--fs", "100"],
        1,
        r"s3\.npy: cannot fit the noise model \(3 samples, 0\.03 s, 1 τ\): the curve has too few usable "
        r"points to compare: 0 used of 1 \(0 NaN/inf, 0 outside the τ range, 1 with edf < 3, 0 where the "
        r"model is 0\); need at least 3",
    ),
    (
        "constant-samples",
        lambda d: ["analyze", str(_save(d / "c.npy", np.ones((N, 6)))), "--fs", "100"],
        1,
        r"c\.npy: cannot fit the noise model \(3000 samples, 30 s, \d+ τ\): the curve ADEV must be > 0 at "
        r"every τ, got AVAR = 0 at tau\[0\] = 0\.01 s",
    ),
    # --- NPY / NPZ structure -----------------------------------------------------------------
    (
        "npy6-no-fs",
        lambda d: ["analyze", str(_save(d / "x6.npy", _rows()))],
        1,
        r"x6\.npy: is an \(N, 6\) array without times; give the sample rate in Hz with --fs$",
    ),
    (
        "npy-shape",
        lambda d: ["analyze", str(_save(d / "x5.npy", _rows()[:, :5])), "--fs", "100"],
        1,
        r"x5\.npy: an \.npy must be a numeric \(N, 7\) .* or \(N, 6\) array with --fs, "
        r"got float64 \(3000, 5\)",
    ),
    (
        "npy-3d",
        lambda d: ["analyze", str(_save(d / "x3.npy", np.zeros((10, 6, 2)))), "--fs", "100"],
        1,
        r"x3\.npy: an \.npy must be .* got float64 \(10, 6, 2\)",
    ),
    (
        "npy-strings",
        lambda d: ["analyze", str(_save(d / "xs.npy", np.array([["a"] * 6] * 10))), "--fs", "100"],
        1,
        r"xs\.npy: an \.npy must be a numeric",
    ),
    (
        "npy7-and-fs",
        lambda d: ["analyze", str(_nan_npy(d, 7)), "--fs", "100"],
        1,
        r"nan7\.npy: --fs is only for files without sample times, and this one has a time column",
    ),
    (
        "npz-no-sensor",
        lambda d: ["analyze", str(_npz(d, "k.npz", g=_rows()))],
        1,
        r"k\.npz: an \.npz needs an array 'gyro' and/or 'accel' \(N, 3\) .*has \['g'\]",
    ),
    (
        "npz-lengths",
        lambda d: ["analyze", str(_npz(d, "l.npz", t_s=_t(), gyro=_rows()[:, :3], accel=_rows()[:-1, 3:]))],
        1,
        r"l\.npz: 'gyro' \(3000, 3\) and 'accel' \(2999, 3\) differ in length",
    ),
    (
        "npz-times-length",
        lambda d: ["analyze", str(_npz(d, "tl.npz", t_s=_t()[:-5], gyro=_rows()[:, :3]))],
        1,
        r"tl\.npz: 3000 samples but 2995 times",
    ),
    (
        "npz-gyro-shape",
        lambda d: ["analyze", str(_npz(d, "gs.npz", t_s=_t(), gyro=_rows()[:, :2]))],
        1,
        r"gs\.npz: 'gyro' must be a numeric \(N, 3\) array, got float64 \(3000, 2\)",
    ),
    (
        "npz-no-times",
        lambda d: ["analyze", str(_npz(d, "nt.npz", gyro=_rows()[:, :3]))],
        1,
        r"nt\.npz: has no 't_ns' or 't_s' array; give the sample rate in Hz with --fs$",
    ),
    # --- where the outputs go ----------------------------------------------------------------
    (
        "out-is-a-file",
        lambda d: ["analyze", "--example", "--taus", "octave", "--out", str(_write(d / "f.txt", "x"))],
        1,
        r"f\.txt: not a directory \(--out must be a folder\)",
    ),
]


def _mkdir(p: Path) -> Path:
    p.mkdir()
    return p


def _save(p: Path, a: np.ndarray) -> Path:
    np.save(p, a)
    return p


def _nan_at(t: np.ndarray, i: int) -> np.ndarray:
    t = t.copy()
    t[i] = np.nan
    return t


def _inf_at(x: np.ndarray, i: int, j: int) -> np.ndarray:
    x = x.copy()
    x[i, j] = np.inf
    return x


def _plant_csv_nans(lines: list[str]) -> None:
    """Line 1 is the header: data row r is line r + 2. Four: az at line 101 first, then later rows."""
    _set(lines, 101, 6, "nan")
    _set(lines, 101 + 1, 1, "inf")
    _set(lines, 900, 2, "-inf")
    _set(lines, 2500, 6, "NaN")


def _plant_text(lines: list[str]) -> None:
    _set(lines, 8, 3, "abc")
    _set(lines, 20, 5, "1.0.0")


def _cut_row(lines: list[str]) -> None:
    lines[11] = ",".join(lines[11].split(",")[:5])


OUTPUTS = ("allan.csv", "allan.png", "result.json", "imu.yaml")


@pytest.mark.parametrize(("name", "build", "code", "pattern"), CASES, ids=[c[0] for c in CASES])
def test_bad_input(
    capsys: pytest.CaptureFixture[str],
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    name: str,
    build: str | Callable[[Path], list[str]],
    code: int,
    pattern: str,
) -> None:
    monkeypatch.chdir(tmp_path)  # relative names (x.npy) resolve here; nothing else is read
    argv = build.split() if isinstance(build, str) else build(tmp_path)
    out_dir = tmp_path / "out"
    if argv[0] == "analyze" and "--out" not in argv:
        argv += ["--out", str(out_dir)]
    if argv[0] in ("analyze", "info"):
        argv.append("-q")  # no progress bar on stderr
    before = set(tmp_path.iterdir())
    rc, out, err = cli_run(capsys, *argv)
    assert rc == code, (rc, err)
    assert err.count("\n") == 1 and err.endswith("\n"), err
    line = err.rstrip("\n")
    assert line.startswith("allanrs-cli"), line
    assert re.search(pattern, line), line
    assert "Traceback" not in err and "Warning" not in err and "`" not in line and "fs=" not in line, line
    assert "wrote" not in out
    assert not out_dir.exists(), sorted(p.name for p in out_dir.iterdir())
    assert not any((tmp_path / n).exists() for n in OUTPUTS)
    assert set(tmp_path.iterdir()) == before  # no stray temporary folder


def test_there_are_at_least_40_cases() -> None:
    assert len(CASES) >= 40
    assert len({c[0] for c in CASES}) == len(CASES)


def test_a_failure_while_writing_leaves_no_output(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """allan.csv is complete before the figure is drawn; the figure fails: no file is left."""
    from allanrs import analysis

    def boom(*args: object, **kw: object) -> None:
        raise OSError(28, "No space left on device", "allan.png")

    monkeypatch.setattr(analysis, "save_figure", boom)
    out = tmp_path / "deep" / "out"
    rc, _, err = cli_run(capsys, "analyze", "--example", "--taus", "octave", "-q", "--out", str(out))
    assert rc == 1 and err == "allanrs-cli: error: allan.png: No space left on device\n"
    assert not (tmp_path / "deep").exists()
    existing = tmp_path / "kept"
    existing.mkdir()
    (existing / "notes.txt").write_text("mine")
    rc, _, _ = cli_run(capsys, "analyze", "--example", "--taus", "octave", "-q", "--out", str(existing))
    assert rc == 1
    assert [p.name for p in existing.iterdir()] == ["notes.txt"]


def test_gz_of_a_bad_csv_says_the_same(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    p = _csv_with(tmp_path, "n.csv", _plant_csv_nans)
    gz = tmp_path / "n.csv.gz"
    gz.write_bytes(gzip.compress(p.read_bytes()))
    rc, _, err = cli_run(capsys, "analyze", str(gz), "--out", str(tmp_path / "o"))
    assert rc == 1
    assert err.endswith("n.csv.gz: 4 non-finite value(s) (NaN or inf); the first is in line 101, column az\n")
