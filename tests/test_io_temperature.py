"""The temperature channel of a recording (docs/theory.md §12.3): PX4 ULog, MCAP
``sensor_msgs/msg/Temperature``, CSV and NPZ columns, interpolated onto the sample times.

References are computed independently: ``np.interp`` on the channel's readings (read with pyulog
directly for the ULogs), MCAP files written with the official ``mcap`` writer and struct-packed CDR
(tests/mcap_fixtures.py).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import allanrs as ar
import mcap_fixtures as mf
from conftest import cli_run

T0 = 1_700_000_000_000_000_000


def reference(t_ns: np.ndarray, s_ns: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, int]:
    """np.interp inside the readings' span, NaN outside; and the count outside."""
    ok = np.isfinite(v)
    s, v = s_ns[ok], v[ok]
    order = np.argsort(s, kind="stable")
    s, v = s[order], v[order]
    x = (t_ns - s[0]).astype(np.float64)
    out = np.interp(x, (s - s[0]).astype(np.float64), v)
    outside = (t_ns < s[0]) | (t_ns > s[-1])
    out[outside] = np.nan
    return out, int(outside.sum())


def assert_matches(rec: ar.io.ImuRecording, s_ns: np.ndarray, v: np.ndarray) -> None:
    want, n_out = reference(rec.t_ns, s_ns, v)
    assert rec.temperature is not None and rec.temperature.shape == (rec.n,)
    np.testing.assert_array_equal(np.isnan(rec.temperature), np.isnan(want))
    np.testing.assert_allclose(rec.temperature, want, rtol=1e-12, equal_nan=True)
    assert rec.source["temperature"]["n_outside_span"] == n_out


# file, topic, expected channel (None: no temperature at all), °C range (rounded to 0.01) or the
# reason it is absent
ULOG_CASES = [
    ("pyulog/sample.ulg", None, None, None),
    ("pyulog/sample_appended_multiple.ulg", None, None, None),
    ("pyulog/sample_log_small.ulg", None, "sensor_gyro:0.temperature", (40.03, 40.36)),
    ("pyulog/sample_log_small.ulg", "sensor_gyro:1", "sensor_gyro:1.temperature", (28.25, 28.37)),
    ("pyulog/sample_log_small.ulg", "sensor_accel:2", "sensor_accel:2.temperature", (29.43, 29.72)),
    ("pyulog/sample_logging_tagged_and_default_params.ulg", None, "sensor_gyro:0.temperature", "exactly 0"),
    ("pyulog/sample_px4_events.ulg", None, "sensor_gyro:0.temperature", "exactly 0"),
    ("roboto_px4_test_ulog/test.ulg", None, "sensor_gyro:0.temperature", (39.20, 39.59)),
    # sensor_gyro:0 and vehicle_imu_status:0 temperature_gyro are NaN in this log
    ("foxglove_mcap_ulog2mcap_fixture/test_ulog.ulg", None, "sensor_accel:0.temperature", (11.0, 11.0)),
]


@pytest.mark.parametrize(
    ("name", "topic", "channel", "want"), ULOG_CASES, ids=[f"{c[0]}-{c[1]}" for c in ULOG_CASES]
)
def test_real_ulogs_read_their_temperature(shared, name, topic, channel, want) -> None:
    from pyulog import ULog

    path = shared / "data" / name
    rec = ar.io.read(path, topic)
    info = rec.source.get("temperature")
    if channel is None:
        assert rec.temperature is None and info is None
        return
    assert info["from"] == channel
    if isinstance(want, str):
        assert rec.temperature is None and want in info["absent"]
        return
    assert (round(info["min_c"], 2), round(info["max_c"], 2)) == want
    assert 0.8 < info["rate_hz"] < 1.3  # PX4's default logging rate of these topics
    # independent: the channel read with pyulog, interpolated with numpy
    tname, _, rest = channel.partition(":")
    inst, _, key = rest.partition(".")
    d = next(x for x in ULog(str(path), [tname]).data_list if x.multi_id == int(inst)).data
    s = d.get("timestamp_sample", d["timestamp"]).astype(np.int64) * 1000
    assert_matches(rec, s, d[key].astype(np.float64))
    print(f"{name} {topic or 'sensor_combined'}: {ar.io.temperature_line(rec.source)}")


def test_the_temperature_follows_the_still_interval_and_unit_conversion(shared) -> None:
    from allanrs.io.still import apply_units

    # a ULog is SI by definition (a declared unit is refused): the conversion is applied directly
    rec = apply_units(ar.io.read(shared / "data" / "pyulog/sample_log_small.ulg"), {"gyro": "deg/s"})
    assert rec.source["unit_conversion"]["gyro"]["from"] == "deg/s"
    assert rec.temperature is not None and rec.temperature.shape == (rec.n,)


def test_csv_and_npz_columns(tmp_path: Path) -> None:
    n = 1000
    t = np.arange(n) * 0.01
    rng = np.random.default_rng(1)
    g = rng.standard_normal((n, 3))
    temp = np.full(n, np.nan)
    temp[100::100] = 30.0 + np.arange(9) * 0.5  # a reading every 1 s, from row 100
    p = tmp_path / "imu.csv"
    rows = ["t_s,gx,gy,gz,temperature [degC]"]
    rows += [",".join(repr(float(x)) for x in (t[i], *g[i], temp[i])) for i in range(n)]
    p.write_text("\n".join(rows) + "\n")
    rec = ar.io.read(p)
    t_ns = np.rint(t * 1e9).astype(np.int64)
    assert_matches(rec, t_ns, temp)
    assert rec.source["temperature"]["n_outside_span"] == 100 + 99
    assert rec.source["temperature"]["from"] == "temperature [degC]"
    # the same as an NPZ key, rows out of order: sorted together with the samples
    order = rng.permutation(n)
    q = tmp_path / "imu.npz"
    np.savez(q, t_ns=t_ns[order], gyro=g[order], temperature=temp[order])
    r2 = ar.io.read(q)
    np.testing.assert_array_equal(r2.t_ns, t_ns)
    np.testing.assert_array_equal(r2.temperature, rec.temperature)
    # empty cells for the rows without a reading (pandas' to_csv of NaN) read as NaN too
    e = tmp_path / "empty.csv"
    e.write_text(p.read_text().replace(",nan\n", ",\n"))
    assert e.read_text().count(",\n") == n - 9
    assert_matches(ar.io.read(e), t_ns, temp)
    # ... while an empty IMU cell is an error naming it
    lines = e.read_text().splitlines()
    f = lines[500].split(",")
    f[2] = ""
    lines[500] = ",".join(f)
    e.write_text("\n".join(lines) + "\n")
    with pytest.raises(ar.AllanError, match=r"1 empty value\(s\) .* line 501, column 2 is empty"):
        ar.io.read(e)
    # 'temp' is accepted; a unit that is not °C is refused
    p.write_text("t_s,gx,gy,gz,temp\n0,0,0,0,20\n0.01,0,0,0,21\n")
    assert ar.io.read(p).temperature.tolist() == [20.0, 21.0]
    p.write_text("t_s,gx,gy,gz,temperature [K]\n0,0,0,0,290\n0.01,0,0,0,291\n")
    with pytest.raises(ar.AllanError, match=r"temperature column 'temperature \[K\]' is in 'k'; only °C"):
        ar.io.read(p)
    np.savez(q, t_ns=t_ns, gyro=g, temperature=temp[:10])
    with pytest.raises(ar.AllanError, match="'temperature' must be a numeric"):
        ar.io.read(q)
    # no column: None
    np.savez(q, t_ns=t_ns, gyro=g)
    assert ar.io.read(q).temperature is None


def imu_and_temps(n: int = 4000, fs: float = 200.0) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    t, rows = mf.imu_values(n, seed=4, fs=fs, t0_ns=T0)
    # 1 Hz readings starting 0.5 s after the first sample, 31.2 → 44.8 °C
    s = T0 + 500_000_000 + np.arange(19) * 1_000_000_000
    v = np.linspace(31.2, 44.8, s.size)
    return t, rows, s, v


@pytest.mark.parametrize("big_endian", [False, True])
def test_mcap_temperature_topic_is_decoded_and_matched(tmp_path: Path, big_endian: bool) -> None:
    t, rows, s, v = imu_and_temps()
    p = mf.write_with_temperature(
        tmp_path / "t.mcap",
        {"/imu/data": (t, rows)},
        {"/imu/temperature": (s, v), "/battery/temperature": (s, v + 5.0)},
        big_endian=big_endian,
    )
    rec = ar.io.read(p)
    assert rec.source["temperature"]["from"] == "/imu/temperature"
    assert_matches(rec, s, v)
    # 0.5 s at 200 Hz before the first reading, 1.495 s after the last
    assert rec.source["temperature"]["n_outside_span"] == 100 + 299
    # the streaming reader reports the same channel (range and rate; no per-sample values)
    res = ar.io.stream_adev(p, taus="octave")
    info = res.extra["source"]["temperature"]
    assert info["from"] == "/imu/temperature" and info["n_readings"] == 19
    assert (info["min_c"], info["max_c"]) == (31.2, 44.8)
    assert info["rate_hz"] == pytest.approx(1.0)


def test_mcap_temperature_matching_rules(tmp_path: Path) -> None:
    t, rows, s, v = imu_and_temps(400)
    # the only Temperature topic, in another namespace: used
    p = mf.write_with_temperature(tmp_path / "a.mcap", {"/imu/data": (t, rows)}, {"/board/temp": (s, v)})
    assert ar.io.read(p).source["temperature"]["from"] == "/board/temp"
    # two, none in the IMU's namespace: none used, and why
    p = mf.write_with_temperature(
        tmp_path / "b.mcap", {"/imu/data": (t, rows)}, {"/board/temp": (s, v), "/esc/temp": (s, v)}
    )
    rec = ar.io.read(p)
    assert rec.temperature is None
    assert re.search(r"2 Temperature topics .*: /board/temp, /esc/temp", rec.source["temperature"]["absent"])
    # none at all: no key
    p = mf.write_raw(tmp_path / "c.mcap", {"/imu/data": (t, rows)})
    rec = ar.io.read(p)
    assert rec.temperature is None and "temperature" not in rec.source


def test_cli_read_summary_shows_the_temperature(tmp_path: Path, capsys) -> None:
    t, rows, s, v = imu_and_temps(8000)
    p = mf.write_with_temperature(tmp_path / "t.mcap", {"/imu/data": (t, rows)}, {"/imu/temperature": (s, v)})
    for extra in ([], ["--in-memory"]):
        rc, out, err = cli_run(
            capsys, "analyze", str(p), "--out", str(tmp_path), "-q", "--taus", "octave", *extra
        )
        assert rc == 0, err
        line = next(x for x in out.splitlines() if x.startswith("temperature:"))
        assert line.startswith("temperature: 31.2–44.8 °C from /imu/temperature (19 readings at 1 Hz"), line
    assert "4399 samples outside its span left NaN" in line  # in memory: the count is known
    rc, out, err = cli_run(capsys, "info", str(tmp_path / "t.mcap"))
    assert rc == 0, err


def test_cli_ulog_summary_line(shared, tmp_path: Path, capsys) -> None:
    p = shared / "data" / "pyulog/sample_log_small.ulg"
    rc, out, err = cli_run(capsys, "analyze", str(p), "--out", str(tmp_path), "-q", "--taus", "octave")
    assert rc == 0, err
    line = next(x for x in out.splitlines() if x.startswith("temperature:"))
    print(line)
    assert line.startswith("temperature: 40.0–40.4 °C from sensor_gyro:0.temperature (6 readings at 1 Hz")
