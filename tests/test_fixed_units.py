"""Declared units are for the formats without a unit of their own (CSV, NPY, NPZ): MCAP
(sensor_msgs/msg/Imu) and ULog (PX4's sensor topics) are rad/s and m/s² by definition, so a
declared unit is refused, and the unit hints of the still check do not advise one for them."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import allanrs as ar
import mcap_fixtures as mf
from conftest import cli_run
from ulog_fixtures import write_ulog


def _ulog(path: Path, accel_z: float = -9.80665, n: int = 4000) -> Path:
    rng = np.random.default_rng(5)
    x = 1e-3 * rng.standard_normal((n, 6))
    x[:, 5] += accel_z
    t_us = 1_000_000 + np.arange(n, dtype=np.int64) * 5000
    return write_ulog(path, [("sensor_combined", 0, t_us, x)])


def test_the_api_refuses_units_for_mcap_and_ulog(tmp_path: Path) -> None:
    t, rows = mf.imu_values(2000, seed=1, fs=200.0)
    bag = mf.write_raw(tmp_path / "bag.mcap", {"/imu/data": (t, rows)})
    log = _ulog(tmp_path / "log.ulg")
    for path, fmt in ((bag, "mcap"), (log, "ulog")):
        rec = ar.io.read(path)  # read without units: fine, in SI
        assert rec.source["format"] == fmt and "unit_conversion" not in rec.source
        want = rf"`units` is for CSV, NPY and NPZ files; an {fmt} file's units are SI by definition"
        with pytest.raises(ar.AllanError, match=want):
            ar.io.read(path, units="gyro=deg/s")


def test_a_ulog_reading_g_is_not_told_to_declare_units(tmp_path: Path, capsys) -> None:
    # an out-of-spec publisher: accel in g inside sensor_combined
    log = _ulog(tmp_path / "g.ulg", accel_z=-1.0)
    rc, _, err = cli_run(capsys, "analyze", str(log), "--out", str(tmp_path / "o"), "--no-plot", "-q")
    assert rc == 1
    assert "the samples look like g, not m/s²; its publisher breaks the format's SI units" in err
    assert "save the samples as NPZ and declare --units accel=g there" in err
    # the same samples in an NPZ are told to declare the unit, and then analysed
    rec = ar.io.read(log)
    p = tmp_path / "g.npz"
    np.savez(p, t_ns=rec.t_ns, gyro=rec.gyro, accel=rec.accel)
    rc, _, err = cli_run(capsys, "analyze", str(p), "--out", str(tmp_path / "o2"), "--no-plot", "-q")
    assert rc == 1 and "; declare the unit with --units accel=g" in err
    rc, _, err = cli_run(
        capsys, "analyze", str(p), "--units", "accel=g", "--out", str(tmp_path / "o3"), "--no-plot", "-q"
    )
    assert rc == 0, err
