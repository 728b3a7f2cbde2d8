"""A significant temperature dependence is a problem of the run: one ``temperature_driven``
WARNING per sensor naming its axes and the bias change over the temperature span, pointing to the
compensation written, and ``--strict`` fails. The records are generated here with numpy: white
noise plus a bias k·(T − T0) on gyro_x, T a ramp from 25 to 45 °C."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from conftest import cli_run

G0 = 9.80665


def thermal_csv(path: Path, slope: float) -> Path:
    """20 min at 100 Hz on exact 10 ms stamps: white noise N = 1e-3 on six axes, gravity on z, a
    temperature ramp 25 → 45 °C and a gyro_x bias ``slope`` · (T − 25) rad/s."""
    rng = np.random.default_rng(21)
    fs, n = 100.0, 120_000
    x = 1e-3 * np.sqrt(fs) * rng.standard_normal((n, 6))
    temp = np.linspace(25.0, 45.0, n)
    x[:, 0] += slope * (temp - 25.0)
    x[:, 5] += G0
    t = np.arange(n) * 10_000_000
    np.savetxt(
        path,
        np.column_stack([t, x, temp]),
        delimiter=",",
        header="t_ns,gx,gy,gz,ax,ay,az,temperature",
        comments="",
        fmt=["%d"] + ["%.9g"] * 7,
    )
    return path


def run(capsys: pytest.CaptureFixture[str], f: Path, out: Path) -> tuple[int, str, str, dict]:
    rc, o, e = cli_run(capsys, "analyze", str(f), "-q", "--no-plot", "--strict", "--out", str(out))
    return rc, o, e, json.loads((out / "result.json").read_text())


def test_a_thermal_slope_is_a_problem_naming_the_axis_and_its_change(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    f = thermal_csv(tmp_path / "hot.csv", 1e-4)
    rc, out, err, doc = run(capsys, f, tmp_path / "o")
    assert rc == 1
    (p,) = [p for p in doc["quality"]["problems"] if p["code"] == "temperature_driven"]
    assert p["axes"] == ["gyro_x"]
    # the change over the span is the generator's: 1e-4 rad/s/°C × 20 °C = 2e-3 rad/s
    span = doc["thermal"]["axes"]["gyro_x"]["span"]
    assert abs(span) == pytest.approx(2e-3, rel=0.05)
    assert f"gyro_x {span:+.3g} rad/s over the span" in p["message"]
    assert "over 25.0–45.0 °C" in p["message"]
    assert "px4_thermal.params" in p["message"]
    assert f"WARNING: {p['message']}" in err.splitlines()
    assert "thermal gyro: 25.0–45.0 °C, temperature-driven bias on 1/3 axes" in out


def test_no_thermal_slope_no_thermal_problem(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    f = thermal_csv(tmp_path / "flat.csv", 0.0)
    _, _, _, doc = run(capsys, f, tmp_path / "o")
    assert not [p for p in doc["quality"]["problems"] if p["code"] == "temperature_driven"]
