"""Stationarity of the three real ADIS16405 recordings (../shared/data/adis16405_smac: 2.78 h at
100 Hz, gyro deg/s, accel g), and of ``allanrs-cli analyze`` (result.json block, one warning line
per non-stationary axis, stationarity.png) on a simulated record with a bias step.

What the recordings show (measured with this code; the plain-numpy cross-checks below are
independent of it): the first third's long-τ ADEV is above the middle third's on most axes
(warm-up), and imu3's accel_y steps its sample-to-sample noise by about +5 % at t ≈ 2430 s
together with a bias step of about −1.7 mg at the same instant (10-min first-difference standard
deviations 0.95 → 1.00 of the median; 1-min means +0.8 → −1.0 mg).
"""

from __future__ import annotations

import json
import re
from functools import cache
from pathlib import Path

import numpy as np
import pytest

import allanrs as ar
from conftest import cli_run, shared_path
from stationarity_fixtures import G0, mems_axis

AXES = ("gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z")
UNITS = ("rad/s",) * 3 + ("m/s^2",) * 3


@cache
def _unit(unit: int) -> tuple[np.ndarray, ar.Stationarity]:
    path = shared_path("data", "adis16405_smac", f"adis16405_imu{unit}.csv.gz")
    x = np.loadtxt(path, delimiter=",", skiprows=1)
    x[:, :3] *= np.pi / 180.0
    x[:, 3:] *= G0
    return x, ar.stationarity(x, 100.0, axes=AXES, units=UNITS)


@pytest.mark.parametrize(("unit", "n_material"), [(2, 4), (3, 4), (5, 1)])
def test_adis16405_first_third_wanders_more_than_the_middle(unit: int, n_material: int) -> None:
    _, st = _unit(unit)
    # the segments disagree by 20 % or more (at a τ that rejects) on most axes — measured: 5, 4
    # and 1 of 6 on imu2, imu3, imu5; the other axes' disagreements are < 20 % or not significant
    rejected = [a.axis for a in st.axes if not a.homogeneous]
    assert len(rejected) >= n_material, rejected
    assert all(a.segment_ratio >= a.min_segment_ratio for a in st.axes if a.axis in rejected)
    ratios = [a.segments["adev"][0, -1] / a.segments["adev"][1, -1] for a in st.axes]
    # measured medians over the six axes: imu2 1.8, imu3 2.4, imu5 1.9 (longest τ, 328 s)
    assert 1.1 < float(np.median(ratios)) < 3.0, np.round(ratios, 2)


def test_adis16405_imu3_accel_y_noise_step_with_a_bias_step() -> None:
    x, st = _unit(3)
    a = st.axis("accel_y")
    duration = x.shape[0] / 100.0
    (ns,) = [s for s in a.noise_steps if abs(s.time_s - 2430.0) < 0.02 * duration]
    assert 1.03 < ns.ratio < 1.08, ns
    # plain numpy: standard deviation of first differences 20 min before / after
    i = round(ns.time_s * 100)
    y = x[:, 4]
    before, after = np.diff(y[i - 120_000 : i]).std(), np.diff(y[i : i + 120_000]).std()
    assert abs(after / before - ns.ratio) < 3 * ns.ratio_sigma + 0.01, (after / before, ns)
    (bs,) = [s for s in a.bias_steps if abs(s.time_s - ns.time_s) < 0.02 * duration]
    assert bs.size < 0 and abs(bs.size) > 3 * bs.size_sigma, bs
    assert 1.0 < -bs.size / (1e-3 * G0) < 2.5, bs
    # plain numpy: 5-min means either side, a minute left out around the step
    j = round(bs.time_s * 100)
    jump = y[j + 6000 : j + 36_000].mean() - y[j - 36_000 : j - 6000].mean()
    assert -2.5e-3 * G0 < jump < -0.8e-3 * G0, jump / (1e-3 * G0)
    assert "noise-level step +4.9" in a.verdict and "bias step -0.0166" in a.verdict


def test_cli_analyze_reports_a_bias_step_in_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    fs, n = 100.0, 360_000
    acc = np.column_stack([mems_axis(n, fs, 40 + j) for j in range(3)])
    acc[:, 2] += G0
    acc[200_000:, 0] += 1e-3 * G0  # 1 mg on accel_x at t = 2000 s
    gyro = np.column_stack([mems_axis(n, fs, 50 + j, white=1e-3, flick=5e-5, rrw=1e-6) for j in range(3)])
    np.savez(tmp_path / "r.npz", t_s=np.arange(n) / fs, gyro=gyro, accel=acc)
    rc, _, err = cli_run(
        capsys, "analyze", str(tmp_path / "r.npz"), "-q", "--no-psd", "--out", str(tmp_path / "o")
    )
    assert rc == 0, err
    lines = [w for w in err.splitlines() if "is not stationary" in w]
    assert len(lines) == 1 and lines[0].startswith("WARNING: accel_x is not stationary: bias step +0.0"), err
    t_step = float(re.search(r"bias step \S+ ± \S+ m/s\^2 at t = (\d+)", lines[0]).group(1))  # type: ignore[union-attr]
    assert abs(t_step - 2000.0) < 0.02 * n / fs, lines[0]
    assert f"check power/mounting at t = {t_step:.0f} s" in lines[0], lines[0]
    doc = json.loads((tmp_path / "o" / "result.json").read_text())["stationarity"]
    assert doc["axes"]["accel_x"]["stationary"] is False
    assert next(f["effect"] for f in doc["axes"]["accel_x"]["findings"]) == "bias step"
    assert all(doc["axes"][ax]["stationary"] for ax in AXES if ax != "accel_x")
    assert (tmp_path / "o" / "stationarity.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
