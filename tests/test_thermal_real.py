"""The thermal fit on the real PX4 ULogs that carry a temperature channel (skipped without
``ALLANRS_SHARED``): the temperature range, the coefficients, whether the log has TC_* parameters
and what validating them gives. These logs are seconds long and their temperature moves by
< 0.5 °C, so an honest fit finds no significant dependence; what is checked is what is known."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pyulog import ULog

import allanrs as ar
from allanrs.io.ulog import read_ulog_px4

# file, topic, the TC_G_ENABLE the log has (None: no TC_* parameters at all)
CASES = [
    ("pyulog/sample_log_small.ulg", None, 0),
    ("pyulog/sample_log_small.ulg", "sensor_gyro:1", 0),
    ("roboto_px4_test_ulog/test.ulg", None, 0),
    ("roboto_px4_test_ulog/test.ulg", "sensor_gyro:0", 0),
]


@pytest.mark.parametrize(("name", "topic", "enable"), CASES, ids=[f"{c[0]}-{c[1]}" for c in CASES])
def test_real_ulog_thermal_fit_and_tc_parameters(shared, name, topic, enable) -> None:
    path = shared / "data" / name
    rec = ar.io.read(path, topic)
    assert rec.temperature is not None
    f = ar.thermal_fit(rec)
    info = rec.source["temperature"]
    # the range is that of the channel on the sample times (inside the readings' range, within
    # one reading step of it), TREF its midpoint (PX4's choice)
    assert info["min_c"] <= f.t_min <= info["min_c"] + 0.05
    assert info["max_c"] - 0.05 <= f.t_max <= info["max_c"]
    assert f.t_ref == pytest.approx(0.5 * (f.t_min + f.t_max), abs=1e-12)
    assert f.n_used + f.n_no_temperature == rec.n
    for a in f.axes:
        assert np.all(np.isfinite(a.x)) and np.all(np.isfinite(a.sigma[: f.degree + 1]))
        assert 0.0 <= a.ar1 <= 0.98 and a.inflation >= 1.0
    # independent check of the parameters section with pyulog
    params = ULog(str(path), []).initial_parameters
    assert params.get("TC_G_ENABLE") == enable
    v = ar.thermal.validate_px4(rec)
    assert not v.applied and "TC_G_ENABLE = 0" in v.line()
    log = read_ulog_px4(path)
    inst = int((topic or "x:0").split(":")[1])
    assert v.sensors["gyro"]["device_id"] == log["device_ids"][f"sensor_gyro:{inst}"]
    k = [a.k_range for a in f.axes if math.isfinite(a.k_range[0])]
    print(
        f"{name} {topic or 'sensor_combined'}: {f.t_min:.2f}–{f.t_max:.2f} °C over {rec.duration_s:.1f} s, "
        f"{f.blocks['t_s'].size} blocks, monotonic {f.monotonic}; "
        + "; ".join(f"{a.axis} x1 = {a.x[1]:.3g} ± {a.sigma[1]:.2g} (p = {a.p_value:.2g})" for a in f.axes)
        + f"; K ranges {k}; {v.line()}"
    )
    print("\n".join(f.summary_lines()))


@pytest.mark.parametrize(
    ("name", "extra", "blocks", "span"),
    [
        ("pyulog/sample_log_small.ulg", (), 6, "40.03–40.36 °C"),
        ("roboto_px4_test_ulog/test.ulg", ("--still", "off"), 8, "39.20–39.59 °C"),
    ],
)
def test_cli_on_a_real_ulog_writes_the_thermal_block_but_no_params_file(
    shared, tmp_path, capsys, name, extra, blocks, span
) -> None:
    import json

    from conftest import cli_run

    path = shared / "data" / name
    rc, out, _ = cli_run(capsys, "analyze", str(path), "--out", str(tmp_path), "--no-plot", "-q", *extra)
    assert rc == 0, out
    assert sum(x.startswith("thermal ") for x in out.splitlines()) == 2  # gyro, accel
    assert "PX4 TC_* parameters: not applied (gyro: TC_G_ENABLE = 0; accel: TC_A_ENABLE = 0)" in out
    # seconds of data over < 0.5 °C: nothing significant, so no TC_* file (enabling one would
    # subtract noise, and before the accel x0 convention gravity)
    why = f"nothing to compensate: {blocks} temperature blocks over {span}, no thermal claim under 32 blocks"
    assert f"PX4 thermal parameters: px4_thermal.params not written ({why})" in out.splitlines()
    assert not (tmp_path / "px4_thermal.params").exists()
    doc = json.loads((tmp_path / "result.json").read_text())["thermal"]
    assert doc["px4_vehicle"]["applied"] is False
    assert doc["params_file"] is None and doc["params_file_skipped"] == why
    if name.startswith("pyulog"):
        # the device id of sensor_gyro:0, which sensor_combined:0 takes its temperature from
        assert doc["px4_vehicle"]["sensors"]["gyro"]["device_id"] == 2424842
    print([x for x in out.splitlines() if "thermal" in x or "TC_" in x])
