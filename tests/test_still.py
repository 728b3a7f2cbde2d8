"""The still check (allanrs.io.still_check, ``analyze --still``; docs/theory.md §11).

Generators are written here with numpy (white noise + rate random walk, gravity, bias), not
allanrs.simulate; the real files come from ../shared (skipped with a reason when absent).
"""

from __future__ import annotations

import gzip
import json
from pathlib import Path

import numpy as np
import pytest

import allanrs as ar
from allanrs.cli import main
from allanrs.io import still as astill

G0 = 9.80665


def still_record(
    seed: int, *, fs: float = 200.0, dur: float = 300.0, n_w: float = 3e-3, k_rrw: float = 1e-4
) -> ar.io.ImuRecording:
    """White noise of density n_w (per-sample σ = n_w·√fs, rate averages over 1/fs) plus
    a rate random walk of density k_rrw on every axis, a gyro bias and gravity on a tilted z."""
    rng = np.random.default_rng(seed)
    n = int(fs * dur)
    white = n_w * np.sqrt(fs) * rng.standard_normal((n, 6))
    rrw = np.cumsum(k_rrw / np.sqrt(fs) * rng.standard_normal((n, 6)), axis=0)
    bias = np.array([0.004, -0.007, 0.002, 0.12, -0.25, 0.0])
    grav = np.array([0.0, 0.0, 0.0, 0.3, -0.5, np.sqrt(G0**2 - 0.34)])
    x = white + rrw + bias + grav
    t = np.round(np.arange(n) / fs * 1e9).astype(np.int64)
    return ar.io.ImuRecording(t, x[:, :3].copy(), x[:, 3:].copy(), source={"format": "test"})


@pytest.mark.parametrize(("n_w", "fs"), [(1e-4, 100.0), (2e-3, 200.0), (1e-2, 400.0)])
def test_no_false_alarm_over_50_seeds(n_w: float, fs: float) -> None:
    alarms = [s for s in range(50) if not ar.io.still_check(still_record(s, fs=fs, n_w=n_w, dur=120.0)).still]
    assert alarms == [], f"false alarms at N = {n_w}: seeds {alarms}"


def test_rotation_segment_is_found_within_one_window() -> None:
    rec = still_record(1)
    t = rec.t
    gyro = rec.gyro.copy()  # type: ignore[union-attr]
    seg = (t >= 100.0) & (t < 130.0)
    gyro[seg, 1] += 0.8 * np.sin(2 * np.pi * 0.2 * (t[seg] - 100.0))  # back-and-forth about y
    chk = ar.io.still_check(ar.io.ImuRecording(rec.t_ns, gyro, rec.accel))
    assert not chk.still
    assert len(chk.moving) == 1
    m = chk.moving[0]
    assert m.motion == "rotation"
    assert abs(m.start_s - 100.0) <= 1.0 and abs(m.end_s - 130.0) <= 1.0, m
    assert 0.7 < m.peak_rotation < 1.0
    a, b = chk.longest_still  # type: ignore[misc]
    assert 130.0 <= a <= 132.0 and b == pytest.approx(chk.duration_s)
    assert "rotation up to" in chk.explain() and "--still auto" in chk.explain()


def test_translation_segment_is_found_as_acceleration() -> None:
    rec = still_record(2)
    t = rec.t
    acc = rec.accel.copy()  # type: ignore[union-attr]
    seg = (t >= 200.0) & (t < 204.0)
    # a slide along x: +0.6 m/s² for 2 s then −0.6 m/s² for 2 s (no rotation)
    acc[seg, 0] += np.where(t[seg] < 202.0, 0.6, -0.6)
    chk = ar.io.still_check(ar.io.ImuRecording(rec.t_ns, rec.gyro, acc))
    assert [m.motion for m in chk.moving] == ["acceleration"]
    m = chk.moving[0]
    assert abs(m.start_s - 200.0) <= 1.0 and abs(m.end_s - 204.0) <= 1.0, m
    assert chk.longest_still == (0.0, pytest.approx(199.0))


def test_g_and_deg_per_s_inputs_are_detected_and_declarable() -> None:
    rec = still_record(3)
    raw = ar.io.ImuRecording(rec.t_ns, np.degrees(rec.gyro), rec.accel / G0)  # type: ignore[arg-type,operator]
    chk = ar.io.still_check(raw)
    assert chk.accel_unit == "g" and chk.gravity_magnitude == pytest.approx(1.0, abs=0.01)
    assert chk.gyro_looks_deg
    assert "--units accel=g" in (astill.accel_unit_error(chk, declared=False) or "")
    fixed = astill.apply_units(raw, astill.parse_units("accel=g,gyro=deg/s"))
    assert fixed.source["unit_conversion"]["accel"]["factor"] == G0
    ok = ar.io.still_check(fixed)
    assert ok.still and ok.accel_unit == "m/s^2" and not ok.gyro_looks_deg
    np.testing.assert_allclose(fixed.gyro, rec.gyro, rtol=1e-12)
    with pytest.raises(ar.AllanError, match="`units`: expected accel=<"):
        astill.parse_units("accel=furlong")


def test_repr_and_to_dict() -> None:
    chk = ar.io.still_check(still_record(4, dur=30.0))
    assert repr(chk).startswith("StillCheck(still, 30.0 s")
    d = chk.to_dict()
    json.dumps(d)
    assert d["still"] is True and d["moving"] == [] and d["accel_unit"] == "m/s^2"
    assert isinstance(chk.windows["gyro_std"], np.ndarray) and chk.windows["gyro_std"].size == 30


def _write_csv(rec: ar.io.ImuRecording, path: Path, scale_g: float = 1.0, scale_a: float = 1.0) -> None:
    x = np.column_stack([rec.t, rec.gyro * scale_g, rec.accel * scale_a])  # type: ignore[operator]
    np.savetxt(path, x, delimiter=",", header="time_s,gx,gy,gz,ax,ay,az", comments="", fmt="%.9g")


def test_cli_refuses_moving_and_auto_takes_the_still_part(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    rec = still_record(5, dur=120.0)
    gyro = rec.gyro.copy()  # type: ignore[union-attr]
    gyro[rec.t >= 80.0, 2] += 1.5
    f = tmp_path / "moving.csv"
    _write_csv(ar.io.ImuRecording(rec.t_ns, gyro, rec.accel), f)
    assert main(["analyze", str(f), "-q", "--no-plot", "--out", str(tmp_path / "o")]) == 1
    err = capsys.readouterr().err.strip()
    assert err.startswith("allanrs-cli: error: the IMU moved: rotation up to") and "\n" not in err
    assert main(["analyze", str(f), "-q", "--no-plot", "--still", "auto", "--out", str(tmp_path / "a")]) == 0
    out = capsys.readouterr().out
    assert "analysed the longest still interval, 79.0 s at 0.0–79.0 s" in out
    doc = json.loads((tmp_path / "a" / "result.json").read_text())
    assert doc["still"]["analysed"] == "longest still interval" and doc["still"]["interval_s"] == [0.0, 79.0]
    assert main(["analyze", str(f), "-q", "--no-plot", "--still", "off", "--out", str(tmp_path / "f")]) == 0
    assert json.loads((tmp_path / "f" / "result.json").read_text())["still"] is None


def test_cli_g_input_needs_units(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    rec = still_record(6, dur=60.0)
    f = tmp_path / "g.csv"
    _write_csv(rec, f, scale_g=180 / np.pi, scale_a=1 / G0)
    assert main(["analyze", str(f), "-q", "--no-plot", "--out", str(tmp_path / "o")]) == 1
    assert "look like g, not m/s²; declare the unit with --units accel=g" in capsys.readouterr().err
    o = tmp_path / "ok"
    assert main(["analyze", str(f), "-q", "--no-plot", "--units", "accel=g,gyro=deg/s", "--out", str(o)]) == 0
    doc = json.loads((o / "result.json").read_text())
    assert doc["source"]["unit_conversion"]["gyro"]["from"] == "deg/s"
    assert doc["still"]["still"] is True


# ---------------------------------------------------------------------------------------------
# real files


def _need(shared: Path, rel: str) -> Path:
    p = shared / "data" / rel
    if not p.exists():
        pytest.skip(f"{rel} not in ../shared")
    return p


@pytest.mark.parametrize(
    "rel",
    ["roboto_px4_test_ulog/test.ulg", "foxglove_mcap_ulog2mcap_fixture/test_ulog.ulg", "pyulog/sample.ulg"],
)
def test_real_flight_logs_are_refused(
    shared: Path, rel: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    p = _need(shared, rel)
    chk = ar.io.still_check(ar.io.read(p))
    assert not chk.still
    assert main(["analyze", str(p), "-q", "--no-plot", "--out", str(tmp_path)]) == 1
    assert "the IMU moved" in capsys.readouterr().err


@pytest.mark.parametrize(
    "rel",
    [
        "pyulog/sample_log_small.ulg",
        "pyulog/sample_appended_multiple.ulg",
        "pyulog/sample_logging_tagged_and_default_params.ulg",
    ],
)
def test_real_static_ulogs_pass(shared: Path, rel: str) -> None:
    chk = ar.io.still_check(ar.io.read(_need(shared, rel)))
    assert chk.still, chk.explain()
    assert chk.accel_unit == "m/s^2" and not chk.gyro_looks_deg


@pytest.mark.parametrize("k", [2, 3, 5])
def test_adis16405_is_still_once_its_units_are_declared(shared: Path, k: int) -> None:
    p = _need(shared, f"adis16405_smac/adis16405_imu{k}.csv.gz")
    # README: gyro x, y, z in deg/s then accel x, y, z in g, 100 Hz, no timestamps
    with gzip.open(p, "rt") as fh:
        d = np.loadtxt(fh, delimiter=",", skiprows=1, max_rows=360_000)
    raw = ar.io.ImuRecording((np.arange(len(d)) * 10_000_000).astype(np.int64), d[:, :3], d[:, 3:])
    chk = ar.io.still_check(raw)
    assert chk.accel_unit == "g" and chk.gyro_looks_deg
    si = ar.io.still_check(astill.apply_units(raw, {"gyro": "deg/s", "accel": "g"}))
    assert si.still, si.explain()
    assert si.accel_unit == "m/s^2" and not si.gyro_looks_deg


# ---------------------------------------------------------------------------------------------
# MCAP: the check runs in the streaming pass


def test_mcap_stream_check_equals_in_memory_and_cli_uses_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import mcap_fixtures as mf

    rec = still_record(7, fs=100.0, dur=90.0)
    acc = rec.accel.copy()  # type: ignore[union-attr]
    acc[(rec.t >= 30.0) & (rec.t < 35.0), 1] += 1.0  # a push along y
    rows = np.column_stack([rec.gyro, acc])
    f = mf.write_raw(tmp_path / "push.mcap", {"/imu": (rec.t_ns, rows)})
    out = ar._core.mcap_stream_oadev(
        str(f), topic=None, time="header", taus_name="octave", n_taus=10, stop_ratio=4.0
    )
    streamed = astill.StillCheck.from_core(out["still"])
    memory = ar.io.still_check(ar.io.read(f))
    assert streamed.moving == memory.moving and streamed.longest_still == memory.longest_still
    assert [m.motion for m in streamed.moving] == ["acceleration"]
    assert abs(streamed.moving[0].start_s - 30.0) <= 1.0 and abs(streamed.moving[0].end_s - 35.0) <= 1.0
    assert main(["analyze", str(f), "-q", "--no-plot", "--out", str(tmp_path / "o")]) == 1
    assert "the IMU moved: acceleration up to" in capsys.readouterr().err
    assert main(["analyze", str(f), "-q", "--no-plot", "--still", "auto", "--out", str(tmp_path / "a")]) == 0
    doc = json.loads((tmp_path / "a" / "result.json").read_text())
    assert doc["still"]["interval_s"] == [pytest.approx(36.0), pytest.approx(rec.duration_s)]


def test_a_brief_motion_reads_below_one_percent_not_zero(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    rec = still_record(7, fs=100.0, dur=600.0)
    gyro = rec.gyro.copy()  # type: ignore[union-attr]
    seg = (rec.t >= 300.0) & (rec.t < 301.0)
    gyro[seg, 0] += 1.0  # one second of rotation about x
    moving = ar.io.ImuRecording(rec.t_ns, gyro, rec.accel)
    chk = ar.io.still_check(moving)
    assert not chk.still and 0.0 < chk.moving_fraction < 0.005, chk
    assert "during < 1 % of the 600.0 s record" in chk.explain()
    f = tmp_path / "brief.csv"
    _write_csv(moving, f)
    assert (
        main(
            [
                "analyze",
                str(f),
                "-q",
                "--no-plot",
                "--no-psd",
                "--still",
                "auto",
                "--out",
                str(tmp_path / "a"),
            ]
        )
        == 0
    )
    out = capsys.readouterr().out
    assert "still check: the IMU moved during < 1 % of the record; analysed the longest still interval" in out
