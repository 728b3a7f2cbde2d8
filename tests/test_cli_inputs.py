"""The input formats users have: CSV without a time column (--fs), .csv.gz, columns by name or
index, headerless CSV, gyro-only and accel-only recordings (three axes, Kalibr fields of that
sensor only), rows out of time order (sorted and counted). Every file is written here from
known samples, so what the reader must return is known by construction."""

from __future__ import annotations

import gzip
import json
import re
from pathlib import Path

import numpy as np
import pytest

import allanrs as ar
from conftest import cli_run

N, FS = 6000, 100.0
GYRO_FIELDS = ("gyroscope_noise_density", "gyroscope_random_walk")
ACCEL_FIELDS = ("accelerometer_noise_density", "accelerometer_random_walk")


@pytest.fixture(scope="module")
def rows() -> np.ndarray:
    rng = np.random.default_rng(7)
    x = rng.standard_normal((N, 6)) * np.array([1e-3, 1e-3, 1e-3, 2e-2, 2e-2, 2e-2])
    x[:, 5] += 9.80665
    return x


def write_csv(path: Path, header: str | None, cols: list[np.ndarray]) -> Path:
    lines = [",".join(repr(float(c[i])) for c in cols) for i in range(cols[0].size)]
    text = (header + "\n" if header else "") + "\n".join(lines) + "\n"
    if path.name.endswith(".gz"):
        path.write_bytes(gzip.compress(text.encode()))
    else:
        path.write_text(text)
    return path


def test_csv_without_time_column_uses_fs(tmp_path: Path, rows: np.ndarray) -> None:
    p = write_csv(tmp_path / "r.csv", "gx,gy,gz,ax,ay,az", [rows[:, j] for j in range(6)])
    rec = ar.io.read(p, fs=FS)
    np.testing.assert_array_equal(rec.samples, rows)
    np.testing.assert_array_equal(rec.t_ns, np.arange(N) * 10_000_000)  # 1e9 / 100 Hz
    assert rec.source["time_unit"] == "none: sample i at i / 100 Hz"


def test_csv_gz_reads_as_the_csv(tmp_path: Path, rows: np.ndarray) -> None:
    t = np.arange(N) * 10_000_000 + 1_600_000_000_000_000_000  # ns since 1970: beyond float64's 53 bits
    cols = [t.astype(np.float64), *(rows[:, j] for j in range(6))]
    plain = write_csv(tmp_path / "r.csv", "t_ns,gx,gy,gz,ax,ay,az", cols)
    text = plain.read_text().splitlines()
    text[1:] = [str(int(ti)) + ln[ln.index(",") :] for ti, ln in zip(t, text[1:], strict=True)]
    plain.write_text("\n".join(text) + "\n")
    gz = tmp_path / "r.csv.gz"
    gz.write_bytes(gzip.compress(plain.read_bytes()))
    a, b = ar.io.read(plain), ar.io.read(gz)
    np.testing.assert_array_equal(a.t_ns, t)  # exact: integer stamps are read as int64
    np.testing.assert_array_equal(b.t_ns, t)
    np.testing.assert_array_equal(b.samples, rows)


@pytest.mark.parametrize(
    "spec",
    ["when,w1,w2,w3,f1,f2,f3", "0,1,2,3,4,5,6", "when,1,2,3,f1,f2,6"],
    ids=["names", "indices", "mixed"],
)
def test_columns_by_name_or_index(tmp_path: Path, rows: np.ndarray, spec: str) -> None:
    t = np.arange(N) / FS
    # the file's order: accel first, then time, then gyro; names the detector does not know
    p = write_csv(
        tmp_path / "odd.csv",
        "f1,f2,f3,when,w1,w2,w3",
        [rows[:, 3], rows[:, 4], rows[:, 5], t, rows[:, 0], rows[:, 1], rows[:, 2]],
    )
    # in file order the columns are f1 f2 f3 when w1 w2 w3 = 0..6; map the spec's indices
    spec = spec.replace("0,1,2,3,4,5,6", "3,4,5,6,0,1,2").replace("when,1,2,3,f1,f2,6", "when,4,5,6,f1,f2,2")
    rec = ar.io.read(p, columns=spec)
    np.testing.assert_array_equal(rec.gyro, rows[:, :3])
    np.testing.assert_array_equal(rec.accel, rows[:, 3:])
    assert rec.fs == pytest.approx(FS, rel=1e-12)


def test_headerless_csv_by_index_with_fs(tmp_path: Path, rows: np.ndarray) -> None:
    p = write_csv(tmp_path / "raw.csv", None, [rows[:, j] for j in range(6)])
    rec = ar.io.read(p, columns="none,0,1,2,3,4,5", fs=200.0)
    np.testing.assert_array_equal(rec.samples, rows)
    assert rec.fs == pytest.approx(200.0, rel=1e-12)
    with pytest.raises(ar.AllanError, match="no header line, so columns must be 0-based indices"):
        ar.io.read(p, columns="t,gx,gy,gz,ax,ay,az")


@pytest.mark.parametrize("sensor", ["gyro", "accel"])
def test_one_sensor_recordings_analyse_three_axes(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, rows: np.ndarray, sensor: str
) -> None:
    t = np.arange(N) / FS
    part = rows[:, :3] if sensor == "gyro" else rows[:, 3:]
    names = "gx,gy,gz" if sensor == "gyro" else "accel_x,accel_y,accel_z"
    p = write_csv(tmp_path / f"{sensor}.csv", "t," + names, [t, *(part[:, j] for j in range(3))])
    rec = ar.io.read(p)
    assert (rec.gyro is None) == (sensor == "accel") and (rec.accel is None) == (sensor == "gyro")
    assert rec.axes == tuple(f"{sensor}_{c}" for c in "xyz")
    out = tmp_path / "out"
    rc, text, err = cli_run(capsys, "analyze", str(p), "--out", str(out), "-q", "--taus", "octave")
    assert rc == 0, err
    assert f"{sensor}.csv: 3 axes, {N} samples at 100 Hz" in text
    mine, other = (GYRO_FIELDS, ACCEL_FIELDS) if sensor == "gyro" else (ACCEL_FIELDS, GYRO_FIELDS)
    yml = (out / "imu.yaml").read_text()
    for f in mine:
        assert re.search(rf"^{f}: \S+", yml, re.M), f
    for f in other:
        assert f not in yml and f not in text
    doc = json.loads((out / "result.json").read_text())
    assert list(doc["adev"]["axes"]) == [f"{sensor}_{c}" for c in "xyz"]
    csv_header = (out / "allan.csv").read_text().splitlines()[0]
    assert f"adev_{sensor}_x" in csv_header and ("accel" if sensor == "gyro" else "gyro") not in csv_header


def test_npz_with_one_sensor(tmp_path: Path, rows: np.ndarray) -> None:
    np.savez(tmp_path / "g.npz", gyro=rows[:, :3])
    rec = ar.io.read(tmp_path / "g.npz", fs=FS)
    assert rec.accel is None and rec.axes == ("gyro_x", "gyro_y", "gyro_z")
    np.testing.assert_array_equal(rec.gyro, rows[:, :3])


def test_rows_out_of_order_are_sorted_and_counted(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, rows: np.ndarray
) -> None:
    t = np.arange(N) / FS
    perm = np.arange(N)
    for i in (100, 2000, 4000):  # three swapped neighbours: three backward steps
        perm[i], perm[i + 1] = perm[i + 1], perm[i]
    p = write_csv(tmp_path / "s.csv", "t,gx,gy,gz,ax,ay,az", [t[perm], *(rows[perm, j] for j in range(6))])
    rec = ar.io.read(p)
    np.testing.assert_array_equal(rec.samples, rows)
    assert rec.source["rows_out_of_order"] == 3
    rc, text, err = cli_run(capsys, "analyze", str(p), "--out", str(tmp_path / "o"), "-q", "--taus", "octave")
    assert rc == 0, err
    assert "WARNING: 3 backward time steps in the file: the rows were sorted by time\n" in err
    assert "rows_sorted" in text


def test_cli_csv_without_time_with_fs(capsys: pytest.CaptureFixture[str], tmp_path: Path, rows) -> None:
    p = write_csv(tmp_path / "nt.csv.gz", "gx,gy,gz,ax,ay,az", [rows[:, j] for j in range(6)])
    rc, text, err = cli_run(capsys, "analyze", str(p), "--fs", "100", "--out", str(tmp_path / "o"), "-q")
    assert rc == 0, err
    assert f"nt.csv.gz: 6 axes, {N} samples at 100 Hz ({N / FS:.1f} s)" in text
    rc, text, _ = cli_run(capsys, "info", str(p), "--fs", "100")
    assert rc == 0 and "axes: gyro_x, gyro_y, gyro_z, accel_x, accel_y, accel_z" in text


def test_truncated_mcap_with_allow_truncated(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    import mcap_fixtures as mf

    t, r = mf.imu_values(4000, seed=3, fs=200.0)
    full = mf.write_raw(tmp_path / "bag.mcap", {"/imu/data": (t, r)})
    cut = mf.truncate(full, tmp_path / "cut.mcap", 0.5)
    n_read = ar.io.catalog(cut)["channels"][0]["message_count"]
    assert 0 < n_read < 4000
    for extra in ([], ["--in-memory"]):
        out = tmp_path / f"o{len(extra)}"
        rc, text, err = cli_run(
            capsys, "analyze", str(cut), "--allow-truncated", "--out", str(out), "-q", *extra
        )
        assert rc == 0, err
        assert f"cut.mcap /imu/data: 6 axes, {n_read} samples" in text
        want = rf"^WARNING: file truncated \(.*\): analysed the {n_read} samples before"
        assert re.search(want, err, re.M)
        assert all(line.startswith("WARNING: ") for line in err.splitlines()), err
        doc = json.loads((out / "result.json").read_text())
        assert any("file truncated" in w for w in doc["warnings"])


def test_adev_nan_count_and_position_over_all_axes() -> None:
    """11 NaNs planted: row 1234 of axis 2 first, then rows 5000..5009 of axis 0 (the Rust core
    once stopped at axis 0 and reported 10 at index 5000)."""
    x = np.zeros((8000, 6)) + 0.5
    x[1234, 2] = np.nan
    x[5000:5010, 0] = np.nan
    want = "data contains 11 non-finite value(s) (NaN or inf); the first is at sample index 1234 of axis 2"
    for arr in (x, np.asfortranarray(x), x.astype(np.float32)):
        with pytest.raises(ar.AllanError) as e:
            ar.adev(arr, 100.0)
        assert str(e.value) == want
    t = np.arange(8000) * 10_000_000
    t[3000:] += 50_000_000  # a gap: the repair path
    with pytest.raises(ar.AllanError) as e:
        ar.adev(x, t=t, unit="ns")
    assert str(e.value) == want


def test_mcap_nan_count_over_the_whole_stream(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    """11 NaNs planted past the streaming head (65 536 samples), in two chunks far apart: the
    stream, the in-memory read and the CLI give the count and the first of the whole topic (the
    stream once reported the one of the chunk it stopped in)."""
    import mcap_fixtures as mf

    t, r = mf.imu_values(100_000, seed=5, fs=200.0)
    r[70_000, 2] = np.nan
    r[95_000:95_010, 0] = np.nan
    p = mf.write_raw(tmp_path / "nan.mcap", {"/imu": (t, r)})
    want = "data contains 11 non-finite value(s) (NaN or inf); the first is at sample index 70000 of axis 2"
    for repair in ("auto", "resample", "none"):
        with pytest.raises(ar.AllanError) as e:
            ar.io.stream_adev(p, repair=repair)  # type: ignore[arg-type]
        assert str(e.value) == want, repair
    for extra in ([], ["--in-memory"]):
        rc, _, err = cli_run(capsys, "analyze", str(p), "-q", "--out", str(tmp_path / "o"), *extra)
        named = want.replace("of axis 2", "of axis 2 (gyro_z)")
        assert rc == 1 and err == f"allanrs-cli: error: {p}: {named}\n", err
        assert not (tmp_path / "o").exists()
