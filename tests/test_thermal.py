"""Temperature-driven bias (docs/theory.md §16): the fit on a simulated heating run, the ADEV after
compensation against the thermal-free truth, hysteresis, collinearity, PX4 TC_* export/import and
validation. The generators below are plain numpy, independent of the fitting code."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import allanrs as ar
from allanrs.io.temperature import attach_temperature
from allanrs.thermal import parse_params, px4_polys, validate_px4
from conftest import cli_run

FS = 50.0
#: per gyro axis (c1 rad/s/°C, c2 rad/s/°C²) about 25 °C; z has no thermal term
COEF = ((1e-3, -1e-5), (-8e-4, 8e-6), (0.0, 0.0))
N_WHITE, K_RRW = 2e-4, 3e-7  # rad/s/√Hz, rad/s/√s: the random walk small against the thermal term


def ou(n: int, sigma: float, tau: float, rng: np.random.Generator) -> np.ndarray:
    """Gauss-Markov wander at 1 Hz: std ``sigma``, correlation time ``tau`` s."""
    a = math.exp(-1.0 / tau)
    out = np.zeros(n)
    e = rng.standard_normal(n) * sigma * math.sqrt(1 - a * a)
    for i in range(1, n):
        out[i] = a * out[i - 1] + e[i]
    return out


def heating_run(seed: int, hours: float = 1.0, thermal: bool = True, k_rrw: float = K_RRW):
    """The seed paper's heater run: 25 → 55 °C with a 5 min time constant, then ±0.1 °C of
    wander; a 1 Hz temperature channel; gyro = white + rrw + c1·ΔT + c2·ΔT²."""
    rng = np.random.default_rng(seed)
    n = int(hours * 3600 * FS)
    t = np.arange(n) / FS
    t1 = np.arange(0.0, t[-1] + 1.0, 1.0)
    temp1 = 55.0 - 30.0 * np.exp(-t1 / 300.0) + ou(t1.size, 0.1, 60.0, rng)
    temp = np.interp(t, t1, temp1)
    noise = N_WHITE * math.sqrt(FS) * rng.standard_normal((n, 3))
    noise += k_rrw / math.sqrt(FS) * np.cumsum(rng.standard_normal((n, 3)), axis=0)
    d = temp - 25.0
    bias = np.column_stack([c1 * d + c2 * d * d for c1, c2 in COEF]) if thermal else 0.0
    return t, t1, temp1, noise + bias, noise


def recording(t, gyro, t1=None, temp1=None, topic="sensor_gyro:0") -> ar.io.ImuRecording:
    t_ns = np.rint(t * 1e9).astype(np.int64)
    rec = ar.io.ImuRecording(t_ns, gyro, None, source={"format": "synthetic", "topic": topic})
    if t1 is None:
        return rec
    return attach_temperature(rec, np.rint(t1 * 1e9).astype(np.int64), temp1, "synthetic")


@pytest.fixture(scope="module")
def run():
    t, t1, temp1, gyro, noise = heating_run(3)
    rec = recording(t, gyro, t1, temp1)
    return rec, noise, ar.thermal_fit(rec, t_ref=25.0)


def test_heating_run_coefficients_within_10_percent(run) -> None:
    rec, _, f = run
    assert f.t_ref == 25.0
    assert f.t_min == pytest.approx(rec.temperature.min()) and f.t_max == pytest.approx(rec.temperature.max())
    for (c1, c2), name in zip(COEF[:2], ("gyro_x", "gyro_y"), strict=True):
        a = f.axis(name)
        print(name, a)
        assert a.significant and a.p_value < 1e-12
        assert abs(a.x[1] / c1 - 1) < 0.10, (a.x, a.sigma)
        assert abs(a.x[2] / c2 - 1) < 0.10, (a.x, a.sigma)
        # and the stated σ covers the error
        assert abs(a.x[1] - c1) < 4 * a.sigma[1] and abs(a.x[2] - c2) < 4 * a.sigma[2]
    assert not f.axis("gyro_z").significant
    assert f.temperature_driven
    found = f.findings()
    assert len(found) == 2 and found[0].startswith("temperature-driven bias on gyro_x")
    assert "a heater" in found[0] and "thermal calibration" in found[0]


def test_warm_up_is_flagged_collinear_with_the_k_range(run) -> None:
    _, _, f = run
    assert f.monotonic and f.collinear and f.direction == 1
    gx = f.axis("gyro_x")
    assert gx.hysteresis.verdict() == "not testable"
    # the uncompensated fit reads the thermal drift as random walk: K much larger
    assert gx.k_raw > 3 * gx.k_compensated
    assert gx.k_range == (gx.k_compensated, gx.k_raw)
    assert "monotonic warm-up: K between" in f.summary_lines()[0]
    assert "random walk" in f.findings()[0]


def test_adev_after_compensation_inside_the_thermal_free_truth(run) -> None:
    rec, noise, f = run
    truth = ar.adev(noise, FS, axes=rec.axes, units=rec.axis_units)
    comp, raw = f.adev_compensated, f.adev_raw
    assert comp is not None and raw is not None
    np.testing.assert_allclose(comp.tau, truth.tau)
    for j in range(3):
        lo, hi = truth.ci_low_2d[:, j], truth.ci_high_2d[:, j]
        inside = (comp.adev_2d[:, j] >= lo) & (comp.adev_2d[:, j] <= hi)
        assert inside.all(), (j, comp.tau[~inside])
    # the thermal term is far outside the truth's CI at long τ before compensation
    assert raw.adev_2d[-1, 0] > 3 * truth.ci_high_2d[-1, 0]


def test_a_random_walk_during_a_warm_up_passes_for_thermal_but_not_during_a_cycle() -> None:
    # ten times the random walk, no thermal term on gyro_z: during a monotonic warm-up the walk
    # is a smooth function of the temperature too (the collinearity the flag warns about) ...
    t, t1, temp1, gyro, _ = heating_run(6, hours=2.0, k_rrw=3e-6)
    f = ar.thermal_fit(recording(t, gyro, t1, temp1), noise_check=False)
    z = f.axis("gyro_z")
    print("warm-up", z)
    assert f.collinear and z.significant
    # ... while a temperature cycle (up and down five times) separates it from the walk
    rng = np.random.default_rng(6)
    c1 = 40.0 + 10.0 * np.sin(2 * np.pi * t1 / 1440.0)
    walk = 3e-6 / math.sqrt(FS) * np.cumsum(rng.standard_normal(t.size))
    y = N_WHITE * math.sqrt(FS) * rng.standard_normal(t.size) + walk
    g = ar.thermal_fit(y, np.interp(t, t1, c1), t=t, noise_check=False)
    print("cycle", g.axes[0])
    assert not g.collinear and not g.axes[0].significant


def test_without_the_channel_nothing_thermal_is_claimed(tmp_path: Path, capsys) -> None:
    t, _, _, gyro, _ = heating_run(4, hours=0.5)
    rec = recording(t, gyro)
    with pytest.raises(ar.AllanError, match="no temperature channel"):
        ar.thermal_fit(rec)
    p = tmp_path / "imu.npz"
    np.savez(p, t_ns=rec.t_ns, gyro=gyro)
    rc, out, _ = cli_run(capsys, "analyze", str(p), "--out", str(tmp_path / "o"), "--no-plot", "-q")
    assert rc == 0 and "temperature-driven" not in out and "temperature:" not in out
    assert not any(x.startswith("thermal ") for x in out.splitlines())
    assert json.loads((tmp_path / "o" / "result.json").read_text())["thermal"] is None
    assert not (tmp_path / "o" / "px4_thermal.params").exists()


def test_cli_picks_the_temperature_up(tmp_path: Path, capsys) -> None:
    t, _, temp1, gyro, _ = heating_run(5, hours=1.0)
    temp = np.full(t.size, np.nan)
    temp[:: int(FS)] = temp1[: temp[:: int(FS)].size]  # a reading every second, in the rows
    p = tmp_path / "imu.npz"
    np.savez(p, t_ns=np.rint(t * 1e9).astype(np.int64), gyro=gyro, temperature=temp)
    rc, out, _ = cli_run(capsys, "analyze", str(p), "--out", str(tmp_path / "o"), "--no-plot", "-q")
    assert rc == 0
    lines = [x for x in out.splitlines() if x.startswith("thermal gyro:")]
    assert len(lines) == 1 and "temperature-driven bias on 2/3 axes" in lines[0], out
    assert "temperature-driven bias on gyro_x" in out
    doc = json.loads((tmp_path / "o" / "result.json").read_text())["thermal"]
    assert doc["temperature_driven"] and doc["collinear"] and doc["params_file"] == "px4_thermal.params"
    assert doc["axes"]["gyro_x"]["significant"] and not doc["axes"]["gyro_z"]["significant"]
    params = parse_params((tmp_path / "o" / "px4_thermal.params").read_text())
    assert params["TC_G0_X1_0"] == doc["axes"]["gyro_x"]["x"][1]


def loop_run(seed: int, lag_s: float):
    """Case temperature 30 ± 10 °C, period 20 min, 3 h at 20 Hz; the bias follows the die, which
    lags the case by a first-order ``lag_s`` (0: no lag)."""
    rng = np.random.default_rng(seed)
    fs = 20.0
    t = np.arange(int(3 * 3600 * fs)) / fs
    t1 = np.arange(0.0, t[-1] + 1.0, 1.0)
    case = 30.0 + 10.0 * np.sin(2 * np.pi * t1 / 1200.0)
    die = case.copy()
    if lag_s > 0:
        a = math.exp(-1.0 / lag_s)
        for i in range(1, t1.size):
            die[i] = a * die[i - 1] + (1 - a) * case[i - 1]
    y = 1e-3 * (np.interp(t, t1, die) - 30.0) + 2e-3 * rng.standard_normal(t.size)
    y = y + 1e-6 * np.cumsum(rng.standard_normal(t.size)) / math.sqrt(fs)
    return t, t1, case, y


@pytest.mark.parametrize(("lag_s", "detected"), [(60.0, True), (0.0, False)])
def test_hysteresis_of_a_lagging_die(lag_s: float, detected: bool) -> None:
    t, t1, case, y = loop_run(8, lag_s)
    f = ar.thermal_fit(
        y, np.interp(t, t1, case), t=t, axes=["gyro_x"], units=["rad/s"], degree=1, noise_check=False
    )
    h = f.axes[0].hysteresis
    print(lag_s, h)
    assert h.testable and h.detected is detected
    assert not f.collinear and f.direction == 0
    if detected:
        # first-order lag of a sine (A = 10 °C, ω = 2π/1200 s): die − case at the same case
        # temperature differs between the branches by 2A·ωτ/(1 + ω²τ²)·|cos θ|, whose time
        # average is 2/π; heating below cooling
        w, k, amp = 2 * np.pi / 1200.0, 1e-3, 10.0
        want = -2 * k * amp * w * lag_s / (1 + (w * lag_s) ** 2) * 2 / np.pi
        assert abs(h.width / want - 1) < 0.1, (h.width, want)
    # the in-phase part of the die's response: slope k/(1 + ω²τ²) against the case temperature
    w = 2 * np.pi / 1200.0
    assert abs(f.axes[0].x[1] / (1e-3 / (1 + (w * lag_s) ** 2)) - 1) < 0.03


def test_tc_export_parses_back_and_follows_px4_formula(run) -> None:
    rec, noise, f = run
    text = f.px4_params(instance=1, device_ids={"gyro": 2424842})
    assert text.splitlines()[5] == "# Vehicle-Id Component-Id Name Value Type"
    assert "1\t1\tTC_G1_ID\t2424842\t6" in text.splitlines()
    params = parse_params(text)
    assert len(params) == 4 + 12 and params["TC_G1_TREF"] == 25.0
    polys = px4_polys(params, "gyro", 1)
    for (tref, tmin, tmax, x), a in zip(polys, f.axes, strict=True):
        assert (tref, tmin, tmax) == (f.t_ref, f.t_min, f.t_max)
        assert x == a.x.tolist()  # exact: the values are written with repr
    # PX4: corrected = raw - (x0 + x1 dT + x2 dT^2 + x3 dT^3), dT = clip(T, TMIN, TMAX) - TREF
    temp = rec.temperature
    px4 = np.empty_like(rec.gyro)
    for i, (tref, tmin, tmax, x) in enumerate(polys):
        d = np.clip(temp, tmin, tmax) - tref
        px4[:, i] = rec.gyro[:, i] - (x[0] + x[1] * d + x[2] * d**2 + x[3] * d**3)
    np.testing.assert_allclose(f.compensate(rec).gyro, px4, rtol=0, atol=1e-15)
    # the sign removes the thermal term (the other sign would double it)
    thermal_std = np.std(rec.gyro[:, 0] - noise[:, 0])
    assert np.std(px4[:, 0] - noise[:, 0]) < 0.05 * thermal_std
    with pytest.raises(ar.AllanError, match="line 2: expected 5 fields"):
        parse_params("# c\nTC_G0_X0_0 1.0\n")
    with pytest.raises(ar.AllanError, match="need the axes gyro_x"):
        ar.thermal_fit(rec.gyro, rec.temperature, fs=FS, noise_check=False).px4_params()


def test_vehicle_tc_parameters_are_validated(run) -> None:
    rec, _, f = run
    params = {**parse_params(f.px4_params(device_ids={"gyro": 77})), "TC_G_ENABLE": 1}
    ids = {"sensor_gyro:0": 77}
    v = validate_px4(rec, params, device_ids=ids)  # the raw driver topic: "with" subtracts them
    print(v)
    assert v.applied and not v.applied_in_log and v.sensors["gyro"]["index"] == 0
    assert v.ratio_longest["gyro_x"] < 0.5 and v.ratio_longest["gyro_y"] < 0.5
    # sensor_combined is published compensated: "without" puts the offsets back
    comp = recording(rec.t, f.compensate(rec).gyro, topic="sensor_combined:0")
    comp = attach_temperature(comp, rec.t_ns, rec.temperature, "synthetic")
    v2 = validate_px4(comp, params, device_ids=ids)
    assert v2.applied_in_log
    np.testing.assert_allclose(v2.ratio_longest["gyro_x"], v.ratio_longest["gyro_x"], rtol=1e-6)
    off = validate_px4(rec, {**params, "TC_G_ENABLE": 0}, device_ids=ids)
    assert not off.applied and "TC_G_ENABLE = 0" in off.line()
    other = validate_px4(rec, params, device_ids={"sensor_gyro:0": 5})
    assert "no TC_G*_ID matches device id 5" in other.line()


def test_bad_inputs_are_one_line_errors() -> None:
    y = np.zeros(100)
    with pytest.raises(ar.AllanError, match=r"`temperature` .* is required"):
        ar.thermal_fit(y, fs=10.0)
    with pytest.raises(ar.AllanError, match="is constant"):
        ar.thermal_fit(y, np.full(100, 30.0), fs=10.0)
    with pytest.raises(ar.AllanError, match="one value per sample"):
        ar.thermal_fit(y, np.arange(99.0), fs=10.0)
    with pytest.raises(ar.AllanError, match="`degree` must be 1, 2 or 3"):
        ar.thermal_fit(y, np.arange(100.0), fs=10.0, degree=5)
    f = ar.thermal_fit(np.arange(1000.0) * 0, np.linspace(20, 30, 1000), fs=10.0, noise_check=False)
    with pytest.raises(ar.AllanError, match="NaN/inf value"):
        f.compensate(np.zeros(3), [20.0, math.nan, 21.0])


def test_a_streamed_mcap_gets_the_thermal_fit_of_the_record_read_in_memory(tmp_path: Path, capsys) -> None:
    import mcap_fixtures as mf

    # 40 min of the heating run as a ROS 2 bag with a 1 Hz Temperature topic: the streaming pass
    # fits the polynomial on its block means, the in-memory read on the samples
    t, t1, temp1, gyro, _ = heating_run(6, hours=40 / 60)
    n = t.size
    rows = np.column_stack([gyro, 1e-3 * np.random.default_rng(1).standard_normal((n, 3))])
    rows[:, 5] += 9.81
    t0 = 1_700_000_000_000_000_000
    imu = {"/imu/data": (t0 + np.rint(t * 1e9).astype(np.int64), rows)}
    temps = {"/imu/temperature": (t0 + np.rint(t1 * 1e9).astype(np.int64), temp1)}
    p = mf.write_with_temperature(tmp_path / "h.mcap", imu, temps, chunk_size=512 * 1024)
    docs = {}
    for mode, extra in (("stream", ()), ("memory", ("--in-memory",))):
        out = tmp_path / mode
        rc, text, err = cli_run(capsys, "analyze", str(p), "--out", str(out), "--no-plot", "-q", *extra)
        assert rc == 0, err
        assert "temperature-driven bias on gyro_x" in text, text
        docs[mode] = json.loads((out / "result.json").read_text())["thermal"]
    s, m = docs["stream"], docs["memory"]
    assert s["temperature_driven"] and m["temperature_driven"]
    for ax, (c1, c2) in zip(("gyro_x", "gyro_y"), COEF[:2], strict=True):
        assert s["axes"][ax]["significant"]
        # the slope at PX4's reference (the midpoint), within 10 % of the truth's, from block means
        # as from the samples
        slope = c1 + 2 * c2 * (s["t_ref_c"] - 25.0)
        assert abs(s["axes"][ax]["x"][1] / slope - 1) < 0.10, (s["t_ref_c"], s["axes"][ax]["x"])
        assert s["axes"][ax]["x"][1] == pytest.approx(m["axes"][ax]["x"][1], rel=0.02)
    assert not s["axes"]["gyro_z"]["significant"]


def test_accel_export_leaves_gravity_in_the_reading(tmp_path: Path, capsys) -> None:
    # a level board at rest: accel z reads -g (PX4's FRD frame) plus a thermal slope; the gyro
    # has no thermal term. PX4's onboard calibration writes the accel x0 as 0 (the correction is
    # zero at TREF), so subtracting the polynomial must leave gravity where it is.
    rng = np.random.default_rng(11)
    g, c1 = -9.80665, 4e-3  # m/s^2, m/s^2/°C
    t, t1, temp1, _, _ = heating_run(12, hours=0.5, thermal=False)
    temp = np.interp(t, t1, temp1)
    accel_noise = 2e-3 * math.sqrt(FS) * rng.standard_normal((t.size, 3))
    accel = accel_noise + np.array([0.05, -0.03, g])
    accel[:, 2] += c1 * (temp - 25.0)
    gyro = N_WHITE * math.sqrt(FS) * rng.standard_normal((t.size, 3))
    t_rows = np.full(t.size, np.nan)
    t_rows[:: int(FS)] = temp1[: t_rows[:: int(FS)].size]  # a reading every second, in the rows
    p = tmp_path / "imu.npz"
    np.savez(p, t_ns=np.rint(t * 1e9).astype(np.int64), gyro=gyro, accel=accel, temperature=t_rows)
    rc, out, _ = cli_run(capsys, "analyze", str(p), "--out", str(tmp_path / "o"), "--no-plot", "-q")
    assert rc == 0, out
    assert "px4_thermal.params without gyro (no significant temperature dependence" in out
    doc = json.loads((tmp_path / "o" / "result.json").read_text())["thermal"]
    assert doc["axes"]["accel_z"]["significant"] and doc["params_file_left_out"] == ["gyro"]
    text = (tmp_path / "o" / "px4_thermal.params").read_text()
    params = parse_params(text)
    assert not any(k.startswith("TC_G") for k in params)
    assert params["TC_A0_X0_0"] == params["TC_A0_X0_1"] == params["TC_A0_X0_2"] == 0.0
    assert abs(params["TC_A0_X1_2"] / c1 - 1) < 0.05
    # PX4: corrected = raw - (x0 + x1 dT + x2 dT^2 + x3 dT^3), dT = clip(T, TMIN, TMAX) - TREF
    tref, tmin, tmax, x = px4_polys(params, "accel", 0)[2]
    d = np.clip(temp, tmin, tmax) - tref
    z = accel[:, 2] - (x[0] + x[1] * d + x[2] * d**2 + x[3] * d**3)
    # gravity stays (the thermal part is zero at TREF: z = g + c1·(TREF − 25) + noise) ...
    assert abs(np.mean(z) - (g + c1 * (tref - 25.0))) < 5e-3
    # ... and the thermal slope is gone
    assert np.std(z - accel_noise[:, 2] - np.mean(z - accel_noise[:, 2])) < 0.05 * c1 * np.std(temp)
