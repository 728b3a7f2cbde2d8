"""Quality gates of ``allanrs-cli analyze``: the problems of a run in every output and ``--strict``.

Each problem is one ``WARNING:`` line on stderr (after the summary), one ``# WARNING:`` line of
imu.yaml's header and an entry of result.json's ``quality.problems``; with ``--strict`` any
problem makes the exit code 1 and the outputs are still written. Real files come from ../shared
(skipped with the reason when absent); the clean record is generated here with numpy.
"""

from __future__ import annotations

import gzip
import json
import re
from pathlib import Path

import numpy as np
import pytest

import allanrs as ar
from conftest import cli_run, shared_path

G0 = 9.80665
OUTPUTS = ("allan.csv", "result.json", "imu.yaml", "report.html")


def outputs(d: Path) -> tuple[dict, str]:
    assert sorted(p.name for p in d.iterdir()) == sorted(OUTPUTS)
    return json.loads((d / "result.json").read_text()), (d / "imu.yaml").read_text()


def yaml_warnings(yaml: str) -> list[str]:
    return [ln[2:] for ln in yaml.splitlines() if ln.startswith("# WARNING: ")]


def check_marked(doc: dict, yaml: str, err: str, n: int) -> None:
    """The same n problems in result.json, imu.yaml's header and the stderr WARNING lines."""
    q = doc["quality"]
    assert q["n_problems"] == len(q["problems"]) == n and q["ok"] is (n == 0)
    msgs = [f"WARNING: {p['message']}" for p in q["problems"]]
    assert [ln for ln in err.splitlines() if ln.startswith("WARNING")] == msgs
    assert yaml_warnings(yaml) == msgs
    assert doc["warnings"] == [p["message"] for p in q["problems"]]
    assert doc["schema_version"] == 1


# ---------------------------------------------------------------------------------------------
# a clean synthetic record: no problem


def clean_csv(path: Path) -> Path:
    """10 min at 100 Hz on exact 10 ms stamps: white noise (N = 2e-3 per axis) plus a rate
    random walk strong enough (K = 1e-3) that its +1/2 region shows from about 3.5 s on, a
    gyro bias and gravity on z."""
    rng = np.random.default_rng(2)
    fs, n = 100.0, 60_000
    x = 2e-3 * np.sqrt(fs) * rng.standard_normal((n, 6))
    x += np.cumsum(1e-3 / np.sqrt(fs) * rng.standard_normal((n, 6)), axis=0)
    x += [0.003, -0.002, 0.001, 0.1, -0.2, G0]
    t = np.arange(n) * 10_000_000
    cols = np.column_stack([t, x])
    np.savetxt(
        path, cols, delimiter=",", header="t_ns,gx,gy,gz,ax,ay,az", comments="", fmt=["%d"] + ["%.9g"] * 6
    )
    return path


def test_a_clean_record_has_no_problem_and_passes_strict(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    f = clean_csv(tmp_path / "clean.csv")
    rc, out, err = cli_run(
        capsys, "analyze", str(f), "-q", "--no-plot", "--strict", "--out", str(tmp_path / "o")
    )
    assert rc == 0, err
    assert err == ""
    doc, yaml = outputs(tmp_path / "o")
    check_marked(doc, yaml, err, 0)
    assert set(doc["quality"]) == {"ok", "n_problems", "problems", "metrics"}
    m = doc["quality"]["metrics"]
    assert set(m) == {"samples", "gaps", "still", "reader", "axes"}
    # metrics are written when all is well: 60000 exact stamps, nothing filled, no gap, still
    assert m["samples"]["rows"] == 60_000 and m["samples"]["filled"] == 0
    assert m["samples"]["filled_fraction"] == 0.0 and m["samples"]["resampled"] is False
    assert m["gaps"] == {
        "count": 0,
        "longest_s": 0.0,
        "missing_time_s": 0.0,
        "split": 0,
        "filled": 0,
        "segments": 1,
    }
    assert m["still"]["verdict"] == "still" and m["still"]["moving_intervals"] == 0
    assert set(m["axes"]) == {"gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z"}
    assert all(v["consistent"] and not v["K_upper_bound"] for v in m["axes"].values())
    line = next(ln for ln in out.splitlines() if ln.startswith("quality: "))
    assert line.endswith("; no problem found")
    assert f"# {line}" in yaml.splitlines()


# ---------------------------------------------------------------------------------------------
# a real PX4 SITL ULog: a quarter of its grid rows filled


def test_sitl_ulog_with_a_quarter_of_its_rows_filled(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    p = shared_path("data", "pyulog", "sample_logging_tagged_and_default_params.ulg")
    pyulog = pytest.importorskip("pyulog")
    ts = pyulog.ULog(str(p), ["sensor_combined"]).get_dataset("sensor_combined").data["timestamp"]
    # pyulog's count: 2028 messages on a 4 ms (250 Hz) grid spanning 2692 periods
    assert ts.size == 2028 and round((ts[-1] - ts[0]) / 4000) + 1 == 2693
    o = tmp_path / "o"
    rc, out, err = cli_run(capsys, "analyze", str(p), "-q", "--no-plot", "--out", str(o))
    assert rc == 0, err
    doc, yaml = outputs(o)
    q = doc["quality"]
    s = q["metrics"]["samples"]
    assert (s["rows"], s["samples_in"], s["filled"]) == (2693, 2028, 2693 - 2028)
    assert s["filled_fraction"] == pytest.approx(665 / 2693)
    filled = [pr for pr in q["problems"] if pr["code"] == "filled"]
    assert len(filled) == 1
    assert filled[0]["axes"] == ["gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z"]
    assert filled[0]["message"].startswith("665 of 2693 rows (24.7 %) were filled across 665 short gaps")
    check_marked(doc, yaml, err, len(q["problems"]))
    assert "665 of 2693 rows filled (24.7 %)" in out
    # --strict: the same outputs, exit 1 and a last line with the count
    rc, _, err2 = cli_run(
        capsys, "analyze", str(p), "-q", "--no-plot", "--strict", "--out", str(tmp_path / "s")
    )
    assert rc == 1
    n = len(q["problems"])
    assert err2.splitlines()[-1].startswith(f"allanrs-cli: --strict: {n} problems")
    assert err2.splitlines()[:-1] == err.splitlines()
    assert (tmp_path / "s" / "imu.yaml").read_text() == yaml


def test_filled_rows_lower_the_white_noise_avar_by_their_fraction() -> None:
    """What the ``filled`` sentence says, measured: unit white noise on the SITL log's own
    stamps (665 of 2693 grid rows filled), repaired on index time as the CLI does."""
    p = shared_path("data", "pyulog", "sample_logging_tagged_and_default_params.ulg")
    pyulog = pytest.importorskip("pyulog")
    ts = pyulog.ULog(str(p), ["sensor_combined"]).get_dataset("sensor_combined").data["timestamp"]
    rng = np.random.default_rng(0)
    taus = np.array([0.004, 0.008, 0.04])
    avar = []
    for _ in range(40):
        x = rng.standard_normal((ts.size, 1))
        res = ar.adev(x, t=ts.astype(np.int64), unit="us", time_base="index", taus=taus)
        avar.append(res.adev_2d[:, 0] ** 2 * res.m)  # unit white noise: AVAR(m) = 1/m without filling
    assert res.timing.repair.gaps_filled == 665 and res.n_samples == 2693
    # 40 seeds x ~2700 terms: the mean is known to about 1 %
    np.testing.assert_allclose(np.mean(avar, axis=0), 1 - 665 / 2693, rtol=0.04)


# ---------------------------------------------------------------------------------------------
# real ADIS16405 recordings: final models inconsistent on some axes


def test_adis16405_inconsistent_axes_are_marked_everywhere(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    p = shared_path("data", "adis16405_smac", "adis16405_imu2.csv.gz")
    # README: gyro x, y, z in deg/s then accel x, y, z in g, 100 Hz, no timestamps
    argv = [
        "analyze",
        str(p),
        "--fs",
        "100",
        "--columns",
        "none,0,1,2,3,4,5",
        "--units",
        "accel=g,gyro=deg/s",
    ]
    o = tmp_path / "o"
    rc, out, err = cli_run(capsys, *argv, "-q", "--no-plot", "--strict", "--out", str(o))
    assert rc == 1
    doc, yaml = outputs(o)
    q = doc["quality"]
    check_marked(doc, yaml, err, len(q["problems"]))
    assert err.splitlines()[-1].startswith(f"allanrs-cli: --strict: {len(q['problems'])} problem")
    (inc,) = [pr for pr in q["problems"] if pr["code"] == "inconsistent"]
    # the per-axis verdicts of result.json's comparison and of imu.yaml's per-axis lines
    bad = [c["axis"] for c in doc["comparison"] if not c["final_comparison"]["consistent"]]
    marked = re.findall(r"^#   (\w+) .*INCONSISTENT \(p = ", yaml, re.M)
    assert inc["axes"] == bad == marked == ["accel_x", "accel_y", "accel_z"]
    for ax in bad:
        assert re.search(rf"{ax} \([\w+]+: [^;]*p = [0-9.e-]+( < 0.01)?\)", inc["message"])
    assert "final model consistent on 3 of 6 axes" in out
    # the METHOD line says per axis what became of flicker, as the per-axis lines do
    method = next(ln for ln in yaml.splitlines() if ln.startswith("# METHOD: "))
    dropped = re.findall(r"^#   (\w+) .*\(flicker not supported, ", yaml, re.M)
    said = re.search(
        r"dropped as not supported by the data \(N, K from the refit without it\) on ([\w, ]+)", method
    )
    assert (said.group(1).split(", ") if said else []) == dropped
    assert "without a flicker term the data do not support" not in yaml
    kept = [ax for ax, v in doc["kalibr"]["axes"].items() if v["flicker"] == "kept"]
    if kept:
        assert f"kept as supported by the data on {', '.join(kept)}" in method


# ---------------------------------------------------------------------------------------------
# MCAP: the streaming and the in-memory path say the same, in the same order


def push_bag(tmp_path: Path, *, gravity: bool = True) -> Path:
    import mcap_fixtures as mf

    rng = np.random.default_rng(8)
    fs, n = 100.0, 9000
    x = 3e-3 * np.sqrt(fs) * rng.standard_normal((n, 6))
    if gravity:
        x[:, 5] += G0
    t = 1_700_000_000_000_000_000 + np.arange(n) * 10_000_000
    x[3000:3500, 1] += 1.0  # a push along y, 30–35 s
    return mf.write_raw(tmp_path / f"push{int(gravity)}.mcap", {"/imu": (t, x)})


def test_still_auto_streams_the_still_interval_as_the_in_memory_path_cuts_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    f = push_bag(tmp_path)
    runs = {}
    for mode in ([], ["--in-memory"]):
        o = tmp_path / f"o{len(mode)}"
        rc, out, err = cli_run(
            capsys, "analyze", str(f), "-q", "--no-plot", "--still", "auto", "--out", str(o), *mode
        )
        assert rc == 0, err
        runs[len(mode)] = (outputs(o)[0], out, err)
    (s, s_out, s_err), (m, m_out, m_err) = runs[0], runs[1]
    assert s["still"]["interval_s"] == m["still"]["interval_s"] == [pytest.approx(36.0), pytest.approx(89.99)]
    assert s["adev"]["n_samples"] == m["adev"]["n_samples"] == 5399
    assert s["adev"]["m"] == m["adev"]["m"]
    np.testing.assert_allclose(s["adev"]["tau"], m["adev"]["tau"], rtol=1e-12)
    for ax in s["adev"]["axes"]:
        np.testing.assert_allclose(s["adev"]["adev"][ax], m["adev"]["adev"][ax], rtol=1e-9)
    assert s_err == m_err and s_err.startswith("WARNING: the IMU moved during 6 % of the record")
    assert [ln for ln in s_out.splitlines() if ln.startswith("still check")] == [
        ln for ln in m_out.splitlines() if ln.startswith("still check")
    ]


def test_unit_warning_and_truncation_come_the_same_way_on_both_paths(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import mcap_fixtures as mf

    f = push_bag(tmp_path, gravity=False)  # gravity removed by the driver: |g| ≈ 0
    errs = []
    for mode in ([], ["--in-memory"]):
        rc, _, err = cli_run(
            capsys,
            "analyze",
            str(f),
            "-q",
            "--no-plot",
            "--still",
            "auto",
            "--out",
            str(tmp_path / f"u{len(mode)}"),
            *mode,
        )
        assert rc == 0, err
        errs.append(err)
    assert errs[0] == errs[1]
    assert "WARNING: the accelerometer reads a gravity magnitude of " in errs[0]
    assert "accel_x, accel_y, accel_z analysed as m/s^2" in errs[0]
    cut = mf.truncate(push_bag(tmp_path), tmp_path / "cut.mcap", 0.6)
    msgs = []
    for mode in ([], ["--in-memory"]):
        rc, _, err = cli_run(
            capsys, "analyze", str(cut), "-q", "--no-plot", "--out", str(tmp_path / f"t{len(mode)}"), *mode
        )
        assert rc == 1
        msgs.append(err)
    # the truncation is found before the motion (the still check would refuse the record too)
    assert msgs[0] == msgs[1] and "the file is truncated" in msgs[0] and "moved" not in msgs[0]


# ---------------------------------------------------------------------------------------------
# library: io.read(units=...)


def test_read_declares_units_as_the_cli_does(tmp_path: Path) -> None:
    rng = np.random.default_rng(3)
    x = rng.standard_normal((2000, 6)) * 0.01 + [0, 0, 0, 0, 0, 1.0]
    p = tmp_path / "g.csv.gz"
    with gzip.open(p, "wt") as fh:
        np.savetxt(fh, x, delimiter=",", header="gx,gy,gz,ax,ay,az", comments="", fmt="%.12g")
    raw = ar.io.read(p, fs=100.0)
    for units in ("accel=g,gyro=deg/s", {"accel": "g", "gyro": "deg/s"}):
        rec = ar.io.read(p, fs=100.0, units=units)
        np.testing.assert_allclose(rec.gyro, raw.gyro * (np.pi / 180.0), rtol=1e-15)
        np.testing.assert_allclose(rec.accel, raw.accel * G0, rtol=1e-15)
        assert rec.source["unit_conversion"]["accel"] == {"from": "g", "to": "m/s^2", "factor": G0}
    with pytest.raises(ar.AllanError, match=r"`units`: expected accel=<.*got 'accel=furlong'"):
        ar.io.read(p, fs=100.0, units="accel=furlong")
