"""`allanrs-cli analyze --example` works with no file and writes its outputs."""

from __future__ import annotations

import csv
import subprocess
import sys

import numpy as np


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
    # white noise of the example: gyro N = 2e-4 rad/sqrt(s) -> ADEV(tau0 = 1 ms) = N*sqrt(1000)
    assert abs(body[0, 3] / (2e-4 * np.sqrt(1000.0)) - 1) < 0.02


def test_usage_errors_exit_2():
    proc = subprocess.run([sys.executable, "-m", "allanrs.cli", "analyze"], capture_output=True, text=True)
    assert proc.returncode == 2
    proc = subprocess.run(
        [sys.executable, "-m", "allanrs.cli", "analyze", "--taus", "weekly"], capture_output=True
    )
    assert proc.returncode == 2
