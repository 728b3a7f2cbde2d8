"""``analyze`` computes the PSD and the lines of every axis: result.json's ``psd`` block and the
summary's ``lines`` lines (recordings written here with numpy)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from conftest import cli_run

FS = 100.0


def _csv_with_a_line(path: Path) -> None:
    """Six still axes (white noise, gravity on accel z) and a ±0.03 m/s² square wave at 0.7 Hz on
    accel x."""
    n = 120_000
    rng = np.random.default_rng(2)
    t = np.arange(n) / FS
    gyro = 1e-3 * rng.standard_normal((n, 3))
    acc = 0.02 * rng.standard_normal((n, 3))
    acc[:, 2] += 9.81
    acc[:, 0] += np.where(np.mod(0.7 * t, 1.0) < 0.5, 0.03, -0.03)
    cols = np.column_stack([t, gyro, acc])
    np.savetxt(path, cols, delimiter=",", header="t,gx,gy,gz,ax,ay,az", comments="", fmt="%.9g")


def test_result_json_has_the_psd_block_and_the_summary_names_the_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    f = tmp_path / "rec.csv"
    _csv_with_a_line(f)
    o = tmp_path / "o"
    rc, out, err = cli_run(capsys, "analyze", str(f), "-q", "--no-plot", "--out", str(o))
    assert rc == 0, err
    doc = json.loads((o / "result.json").read_text())
    assert doc["schema_version"] == 1
    p = doc["psd"]
    st = p["settings"]
    assert st["nperseg"] == 8192 and st["resolution_hz"] == pytest.approx(FS / 8192)
    assert st["n_segments"] == 28 and st["enbw_hz"] == pytest.approx(1.5 * FS / 8192)
    # log bands: every bin once, frequencies increasing
    assert sum(p["n_bins"]) == 8192 // 2 and np.all(np.diff(p["freq_hz"]) > 0)
    ax = p["axes"]["accel_y"]
    white = 2 * 0.02**2 / FS  # one-sided density of white noise of std 0.02
    top = np.asarray(ax["density"])[np.asarray(p["freq_hz"]) > 5]
    assert abs(np.median(top) / white - 1) < 0.05
    # (the square wave is sampled without an anti-alias filter: its harmonics above Nyquist fold
    # back as lines of their own, e.g. 100 - 91 x 0.7 = 36.3 Hz)
    (line,) = [
        ln
        for ln in p["axes"]["accel_x"]["lines"]
        if ln["is_line"] and ln["harmonic"] == 1 and ln["freq_hz"] < 1
    ]
    assert abs(line["freq_hz"] - 0.7) < 1e-3
    assert abs(line["amplitude"] / (4 * 0.03 / np.pi) - 1) < 0.05
    assert not any(ln["is_line"] for ln in p["axes"]["gyro_x"]["lines"])
    lines = [s for s in out.splitlines() if s.startswith("lines ")]
    assert all(s.startswith("lines accel_x: ") for s in lines), out
    assert lines[0].startswith("lines accel_x: line at 0.700 Hz"), out
    assert "odd harmonics 3, 5" in lines[0]


def test_no_psd_leaves_it_out(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    f = tmp_path / "rec.csv"
    _csv_with_a_line(f)
    o = tmp_path / "o"
    rc, out, err = cli_run(capsys, "analyze", str(f), "-q", "--no-plot", "--no-psd", "--out", str(o))
    assert rc == 0, err
    assert json.loads((o / "result.json").read_text())["psd"] is None
    assert not any(s.startswith("lines ") for s in out.splitlines())


def test_the_streaming_mcap_pass_gives_the_in_memory_spectrum(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # The same MCAP analysed by the streaming pass (the default) and --in-memory: the same Welch
    # estimate bin by bin; the streamed block says where it comes from and measures no line (the
    # pass keeps no samples); --no-psd leaves the block out on the streaming path too.
    import mcap_fixtures as mf

    t, rows = mf.imu_values(60_000, seed=1, fs=200.0)
    rows = rows.copy()
    rows[:, 0] += 2e-3 * np.sin(2 * np.pi * 7.0 * (t - t[0]) / 1e9)
    bag = mf.write_ros2(tmp_path / "a.mcap", t, rows)
    docs = {}
    for name, extra in (("stream", []), ("memory", ["--in-memory"]), ("none", ["--no-psd"])):
        rc, _out, err = cli_run(
            capsys, "analyze", str(bag), "--out", str(tmp_path / name), "-q", "--still", "off", *extra
        )
        assert rc == 0, err
        docs[name] = json.loads((tmp_path / name / "result.json").read_text())["psd"]
    s, m = docs["stream"], docs["memory"]
    assert s["source"] == "stream" and m["source"] == "samples"
    assert s["settings"] == m["settings"] and s["settings"]["n_segments"] >= 15
    for ax, block in m["axes"].items():
        np.testing.assert_allclose(s["axes"][ax]["density"], block["density"], rtol=1e-9)
        assert s["axes"][ax]["lines"] == []
    f = np.asarray(s["freq_hz"])
    gx = np.asarray(s["axes"]["gyro_x"]["density"])
    assert abs(f[np.argmax(gx)] - 7.0) < 0.5  # the 7 Hz disturbance is the peak
    assert any(abs(ln["freq_hz"] - 7.0) < 1e-3 and ln["is_line"] for ln in m["axes"]["gyro_x"]["lines"])
    assert docs["none"] is None
