"""`allanrs-cli analyze --example` works with no file and writes its outputs."""

from __future__ import annotations

import csv
import json
import re
import subprocess
import sys

import numpy as np

from allanrs.examples import GYRO_TRUTH


def out_path(tmp_path):
    return tmp_path / "out"


def test_analyze_example_writes_png_and_csv(tmp_path):
    out = tmp_path / "out"
    proc = subprocess.run(
        [sys.executable, "-m", "allanrs.cli", "analyze", "--example", "--out", str(out)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    png = (out / "allan.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
    with open(out / "allan.csv") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], np.array(rows[1:], dtype=float)
    assert header[:3] == ["tau_s", "m", "n_pairs"] and len([h for h in header if h.startswith("adev_")]) == 6
    # white noise of the example dominates at tau0 = 10 ms: ADEV = N*sqrt(fs)
    n_gyro = GYRO_TRUTH["white"]
    assert abs(body[0, 3] / (n_gyro * np.sqrt(100.0)) - 1) < 0.02
    # the story: the hidden thermal ramp is found on every gyro axis and nowhere else
    out = proc.stdout
    for ax in ("gyro_x", "gyro_y", "gyro_z"):
        assert re.search(rf"{ax}: white\+flicker\+rrw INCONSISTENT.*\n    missing: ramp", out), out
    for ax in ("accel_x", "accel_y"):
        assert re.search(rf"{ax}: white\+flicker\+rrw consistent", out), out
    doc = json.loads((out_dir := out_path(tmp_path)).joinpath("result.json").read_text())
    gyro_x = next(a for a in doc["comparison"] if a["axis"] == "gyro_x")
    assert gyro_x["added"] == ["ramp"] and gyro_x["final_comparison"]["stats"]["consistent"]
    r = gyro_x["final_model"]["params"]["ramp"]
    assert abs(r / GYRO_TRUTH["ramp"] - 1) < 0.3
    yml = out_dir.joinpath("imu.yaml").read_text()
    n_fit = float(re.search(r"^gyroscope_noise_density: (\S+)", yml, re.M).group(1))
    assert abs(n_fit / n_gyro - 1) < 0.03


def test_usage_errors_exit_2():
    proc = subprocess.run([sys.executable, "-m", "allanrs.cli", "analyze"], capture_output=True, text=True)
    assert proc.returncode == 2
    proc = subprocess.run(
        [sys.executable, "-m", "allanrs.cli", "analyze", "--taus", "weekly"], capture_output=True
    )
    assert proc.returncode == 2
