"""Buffered host-arrival stamps of a uniform clock (docs/theory.md §5.4).

A sensor samples at a fixed rate into a FIFO; the host sleeps 28–48 ms, then reads every sample
taken by then, one every 1.2–3 ms, and stamps each on arrival. The stamps are generated here from
that description alone (nothing of allanrs is used), and the truth is the uniform clock: the
samples at the sensor's rate, every row one sample. The null: the stamps of the other timing
tests (jitter, gaps, the PX4 skew, duplicates, noisy stamps, the real ULogs) keep their classes.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

import allanrs as ar
import mcap_fixtures as mf
from allanrs.examples import px4_like_timing
from allanrs.io.ulog import read_ulog_imu
from conftest import cli_run

FS = 99.3
T0_NS = 1_700_000_000_000_000_000


def fifo_stamps(n: int, fs: float, seed: int) -> np.ndarray:
    """Arrival times (s) of n samples of a clock at fs read through a FIFO in bursts."""
    rng = np.random.default_rng(seed)
    sample_t = np.arange(n) / fs
    out = np.empty(n)
    i, read = 0, 0.0
    while i < n:
        read += rng.uniform(0.028, 0.048)
        j = int(np.searchsorted(sample_t, read, side="right"))
        if j > i:
            out[i:j] = read + np.concatenate([[0.0], np.cumsum(rng.uniform(0.0012, 0.003, j - i - 1))])
            read = out[j - 1]
            i = j
    return out


@pytest.fixture(scope="module")
def burst() -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(7)
    n = 120_000  # 20 minutes
    t = fifo_stamps(n, FS, seed=1)
    # white noise + a rate random walk, six axes, gravity on accel z
    x = 1e-3 * rng.standard_normal((n, 6)) + np.cumsum(1e-6 * rng.standard_normal((n, 6)), axis=0)
    x[:, 5] += 9.80665
    return t, x


def test_generator_has_the_described_shape(burst) -> None:
    t, _ = burst
    dt = np.diff(t)
    short = dt < 0.0035
    assert 0.6 < short.mean() < 0.9  # most intervals are transfers
    assert dt[~short].min() > 0.02 and dt.max() < 0.06
    assert (t - np.arange(t.size) / FS).min() >= 0  # arrival after sampling
    assert (t - np.arange(t.size) / FS).max() < 0.06  # within one read cycle


def test_burst_stamps_are_classified_with_the_right_rate(burst) -> None:
    t, _ = burst
    r = ar.timing.check(t, nominal_fs=FS)
    assert r.time_base == "mean_rate" and r.defects == ("buffered_stamps",)
    assert abs(r.fit_rate_hz / FS - 1) < 1e-3
    assert r.fit_rate_hz == r.mean_rate_hz
    assert abs(r.clock_drift_ppm) < 1e3
    # no sample lost; the waits are counted as such
    dt = np.diff(t)
    assert r.n_waits == int((dt > r.gap_threshold_s).sum()) > 10_000
    assert (r.n_gaps, r.missing_samples, r.missing_time_s) == (0, 0, 0.0)
    # the median view alone (what the check reported before) would say ~430 Hz, 80 % missing
    assert 1 / np.median(dt) > 300
    d = r.to_dict()
    assert d["time_base"] == "mean_rate" and d["n_waits"] == r.n_waits
    json.dumps(d)
    text = repr(r)
    assert "time base: mean_rate; defects: buffered_stamps" in text
    assert re.search(r"rate     mean 99\.3\d* Hz \(every stamp one sample\), clock drift [+-]\d", text)
    print(text)
    # integer nanoseconds near the epoch: the same class and rate
    r_ns = ar.timing.check(T0_NS + np.rint(t * 1e9).astype(np.int64), "ns")
    assert r_ns.time_base == "mean_rate"
    assert r_ns.mean_rate_hz == pytest.approx(r.mean_rate_hz, rel=1e-9)


def test_burst_adev_equals_the_uniform_clock_adev(burst) -> None:
    t, x = burst
    truth = ar.adev(x, FS, taus="octave")
    res = ar.adev(x, t=t, taus="octave")
    assert res.timing.time_base == "mean_rate"
    assert abs(res.fs / FS - 1) < 1e-3
    np.testing.assert_array_equal(res.m, truth.m)
    np.testing.assert_array_equal(res.n_pairs, truth.n_pairs)
    np.testing.assert_allclose(res.adev_2d, truth.adev_2d, rtol=1e-12, atol=0)
    np.testing.assert_allclose(res.tau, truth.tau * FS / res.fs, rtol=1e-15)
    assert res.tau[0] > 0.009  # no τ at the 2–10 ms transfer times
    rep = res.timing.repair
    assert (rep.n_in, rep.n_out, rep.n_segments, rep.gaps_filled, rep.gaps_split) == (t.size, t.size, 1, 0, 0)
    assert "short_tau_correction" not in res.extra
    # increments are divided by the period
    d = ar.resample(t, x / FS, sampling="delta")
    np.testing.assert_allclose(d.samples, x * d.fs / FS, rtol=1e-15)
    # the gap-corrected index time is what goes wrong: phantom samples at every wait
    wrong = ar.resample(t, x, time_base="index")
    assert wrong.timing.repair.gaps_filled + wrong.timing.repair.gaps_split > 10_000


def test_stream_classifies_and_repairs_the_same(burst, tmp_path: Path) -> None:
    t, x = burst
    t_ns = T0_NS + np.rint(t * 1e9).astype(np.int64)
    p = mf.write_raw(tmp_path / "fifo.mcap", {"/imu": (t_ns, x)}, chunk_size=256 * 1024)
    s = ar.io.stream_adev(p, taus="octave")  # head: the first 65 536 of 120 000 stamps
    r = s.extra["repair"]
    assert r["action"] == "mean_rate" and r["head"].time_base == "mean_rate"
    assert s.timing.time_base == "mean_rate" and s.timing.defects == ("buffered_stamps",)
    full = ar.timing.check(t_ns, "ns")
    assert s.fs == pytest.approx(full.mean_rate_hz, rel=1e-12)
    truth = ar.adev(x, FS, taus=s.tau * s.fs / FS)
    np.testing.assert_array_equal(s.m, truth.m)
    np.testing.assert_allclose(s.adev_2d, truth.adev_2d, rtol=1e-9)


def test_cli_timing_line_names_the_class_rate_and_drift(burst, capsys, tmp_path: Path) -> None:
    t, x = burst
    t_ns = T0_NS + np.rint(t * 1e9).astype(np.int64)
    p = tmp_path / "fifo.npz"
    np.savez(p, t_ns=t_ns, gyro=x[:, :3], accel=x[:, 3:])
    rc, out, err = cli_run(capsys, "analyze", str(p), "--out", str(tmp_path), "-q", "--taus", "octave")
    assert rc == 0, err
    line = next(x for x in out.splitlines() if x.startswith("timing:"))
    print(line)
    assert "buffered stamps of a uniform clock" in line
    assert re.search(r"index time at the mean rate 99\.3\d* Hz, clock drift", line)
    assert "none lost" in line
    assert re.search(r"120000 samples at 99\.3\d* Hz", out)
    doc = json.loads((tmp_path / "result.json").read_text())
    assert doc["timing"]["repair"]["action"] == "mean_rate"
    assert "gaps_split" not in err and "filled" not in err


def _null_cases() -> list[tuple[str, np.ndarray, str]]:
    rng = np.random.default_rng(3)
    cases = []
    for fs in (250.0, 1000.0):
        rec = px4_like_timing(100.0, fs, seed=1)
        cases.append((f"px4 skew {fs:g} Hz", rec.t, "s"))
    rec = px4_like_timing(100.0, 250.0, jitter=0.0, drop=0.0, n_duplicates=0, seed=3)
    cases.append(("noisy stamps", rec.t + rng.uniform(-0.05, 0.05, rec.t.size) / rec.fs, "s"))
    cases.append(("jitter", np.cumsum(0.004 * (1 + rng.uniform(-0.05, 0.05, 10_000))), "s"))
    clean = np.arange(20_000) * 0.005
    cases.append(("gaps", np.delete(clean, np.s_[3_000:3_400]), "s"))
    cases.append(("duplicates", np.insert(clean, 500, clean[500]), "s"))
    return cases


def test_null_the_other_timing_cases_keep_their_classes() -> None:
    for name, t, unit in _null_cases():
        r = ar.timing.check(t, unit)
        assert "buffered_stamps" not in r.defects and r.time_base != "mean_rate", name
        assert r.n_waits == 0, name


ULOGS = [
    "pyulog/sample.ulg",
    "pyulog/sample_appended_multiple.ulg",
    "pyulog/sample_log_small.ulg",
    "pyulog/sample_logging_tagged_and_default_params.ulg",
    "pyulog/sample_px4_events.ulg",
    "roboto_px4_test_ulog/test.ulg",
    "foxglove_mcap_ulog2mcap_fixture/test_ulog.ulg",
]


@pytest.mark.parametrize("name", ULOGS)
def test_null_real_ulogs_are_not_buffered(shared, name: str) -> None:
    imu = read_ulog_imu(shared / "data" / name)
    for t in (imu.t_gyro_us, imu.t_accel_us):
        r = ar.timing.check(t, "us")
        assert "buffered_stamps" not in r.defects and r.time_base != "mean_rate" and r.n_waits == 0
        # what keeps them out: the median is about the sample period (rule: <= 0.7 of it)
        assert r.median_dt_s > 0.7 / r.mean_rate_hz
