"""Timing repair in the streaming MCAP pass and in the CLI (docs/theory.md §5.3).

The MCAP files are written by the official ``mcap`` writer (tests/mcap_fixtures.py). The
streaming result is compared with the in-memory path ``allanrs.adev(samples, t=t)`` — the
resampler on whole arrays and the pooled segmented estimator, a different code path (no
chunking, no ring buffer, per-segment phase) — and the repaired curve with the exact AVAR of
the simulated continuous signal (allanrs.examples.px4_like_timing, as tests/test_timing_sim.py).
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import allanrs as ar
import mcap_fixtures as mf
from allanrs.examples import px4_like_timing
from conftest import cli_run
from test_timing_sim import inside_ci, truth_parts

T0 = 1_700_000_000_000_000_000


def jittered(n: int, seed: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """250 Hz, ±5 % scheduling jitter, 3 duplicates (different payload), a 50-sample gap."""
    rng = np.random.default_rng(seed)
    dt = 0.004 * (1 + rng.uniform(-0.05, 0.05, n))
    t = T0 + np.rint(np.cumsum(dt) * 1e9).astype(np.int64)
    rows = rng.standard_normal((n, 6)) * np.array([1e-3, 2e-3, 1e-2, 0.05, 0.05, 0.05])
    rows[:, 5] += 9.80665
    keep = np.ones(n, bool)
    keep[n // 2 : n // 2 + 50] = False
    t, rows = t[keep], rows[keep]
    for i in (100, n // 5, (4 * n) // 5):
        t = np.insert(t, i, t[i])
        rows = np.insert(rows, i, rows[i] + 1e-3, axis=0)
    return t, rows


@pytest.fixture(scope="module")
def jit_file(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, np.ndarray, np.ndarray]:
    t, rows = jittered(40_000)
    p = mf.write_raw(tmp_path_factory.mktemp("rep") / "jit.mcap", {"/imu": (t, rows)}, chunk_size=64 * 1024)
    return p, t, rows


def assert_same(s: ar.AllanResult, b: ar.AllanResult) -> float:
    np.testing.assert_array_equal(s.m, b.m)
    np.testing.assert_array_equal(s.n_pairs, b.n_pairs)
    np.testing.assert_allclose(s.tau, b.tau, rtol=1e-15)
    rel = float(np.max(np.abs(s.adev_2d / b.adev_2d - 1)))
    assert rel < 1e-12, rel
    return rel


def test_stream_equals_in_memory_when_the_head_holds_the_record(jit_file) -> None:
    p, t, rows = jit_file
    s = ar.io.stream_adev(p)  # head 65536 > 40 003 samples: checked and repaired as a whole
    b = ar.adev(rows, t=t, unit="ns", taus=s.tau)
    assert_same(s, b)
    assert s.fs == b.fs
    r = s.extra["repair"]
    assert (r["mode"], r["action"], r["head_samples"]) == ("auto", "resample", t.size)
    assert r["rate_discrepancy_ppm"] == 0.0
    rep = s.timing.repair
    assert rep == b.timing.repair
    assert (rep.duplicates_merged, rep.gaps_split, rep.n_segments) == (3, 1, 2)
    assert rep.n_in == t.size
    # the timing report is the in-memory check of the same stamps
    assert s.timing.to_dict() == {**ar.timing.check(t, "ns").to_dict(), "repair": rep.to_dict()}
    # the segments' lengths add up to the rows, and no τ spans the gap: 2 pieces of ~20 000
    seg = b.extra.get("segment_lengths")
    assert seg is None or sum(seg) == rep.n_out
    assert s.n_samples == rep.n_out
    assert "short_tau_correction" in s.extra


@pytest.mark.parametrize("head", [5_000, 20_011])
def test_stream_equals_in_memory_with_the_head_rule(jit_file, head: int) -> None:
    p, t, rows = jit_file
    s = ar.io.stream_adev(p, head=head)
    head_check = ar.timing.check(t[:head], "ns")  # the documented rule: rate of the first stamps
    b = ar.adev(rows, t=t, unit="ns", timing=head_check, taus=s.tau)
    assert_same(s, b)
    r = s.extra["repair"]
    assert r["head_samples"] == head
    assert r["head"].fit_rate_hz == s.fs == head_check.fit_rate_hz
    full = ar.timing.check(t, "ns")
    assert r["rate_discrepancy_ppm"] == pytest.approx((full.fit_rate_hz / s.fs - 1) * 1e6, abs=1e-6)
    assert abs(r["rate_discrepancy_ppm"]) < 1000
    assert s.timing.n_samples == t.size and s.timing.n_duplicates == 3 and s.timing.n_gaps == 1


def test_out_of_order_inside_and_across_chunks_is_counted(tmp_path: Path) -> None:
    t, rows = jittered(20_000, seed=8)
    t = t.copy()
    t[[10, 11]] = t[[11, 10]]  # inside the first chunk
    p = mf.write_raw(tmp_path / "o.mcap", {"/imu": (t, rows)}, chunk_size=64 * 1024)
    s = ar.io.stream_adev(p)
    assert s.extra["repair"]["sorted_in_chunk"] == 1
    assert s.extra["stamps"]["n_backwards"] == 1  # arrival order, before the sort
    assert s.timing.repair.out_of_order_splits == 0
    # the readers sort whole records: the in-memory result is the same
    order = np.argsort(t, kind="stable")
    b = ar.adev(rows[order], t=t[order], unit="ns", taus=s.tau)
    assert_same(s, b)


def px4_file(tmp_path: Path, what: str) -> tuple[Path, Any, np.ndarray]:
    rec = px4_like_timing(400.0, 250.0, seed=1)
    t_ns = T0 + np.rint(rec.t * 1e9).astype(np.int64)
    values = getattr(rec, what)
    rows = np.repeat(values[:, None], 6, axis=1)
    path = mf.write_raw(tmp_path / f"px4_{what}.mcap", {"/imu": (t_ns, rows)}, chunk_size=256 * 1024)
    return path, rec, t_ns


def test_repaired_stream_matches_truth_where_the_naive_one_does_not(tmp_path: Path) -> None:
    """Increments logged with ±8 % jitter: paired with the nominal dt they leak the DC (§5.2 (a))."""
    p, rec, t_ns = px4_file(tmp_path, "delta")
    fs = rec.fs
    naive = ar.io.stream_adev(p, taus="octave", repair="none")
    assert naive.extra["repair"]["action"] == "none" and naive.timing.repair is None
    white, rrw = truth_parts(rec, naive.tau)
    # increments × nominal rate: the naive rate (ADEV scales linearly)
    naive_rate = naive.adev_2d[:, 5] * fs
    ratio_naive = naive_rate / np.sqrt(white + rrw)
    assert ratio_naive[0] > 7.0
    fixed = ar.io.stream_adev(p, taus="octave", repair="resample", sampling="delta")
    white, rrw = truth_parts(rec, fixed.tau)
    assert fixed.extra["repair"]["action"] == "resample"
    head = ar.timing.check(t_ns[:65_536], "ns")  # 99 994 samples: the rate of the first 65 536
    res_axis = ar.adev(
        rec.delta, t=t_ns, unit="ns", sampling="delta", time_base="timestamps", timing=head, taus=fixed.tau
    )
    assert np.max(np.abs(fixed.adev_2d[:, 5] / res_axis.adev - 1)) < 1e-12  # = the in-memory repair
    ok = inside_ci(res_axis, white, rrw)
    assert ok.all(), np.round(fixed.adev_2d[:, 5] / np.sqrt(white + rrw), 4)[~ok]
    ratio_fixed = fixed.adev_2d[:, 5] / np.sqrt(white + rrw)
    # where the naive curve is 14× off, the repaired one is within 0.2 % (EDF ~ 6e4 there)
    assert abs(ratio_fixed[0] - 1) < 0.01
    assert fixed.ci_low_2d[0, 5] < np.sqrt(white[0] + rrw[0]) < fixed.ci_high_2d[0, 5] < naive_rate[0] / 5
    print(
        f"px4 delta 250 Hz: naive ADEV/truth at τ0 {ratio_naive[0]:.2f}, "
        f"repaired {ratio_fixed[0]:.4f}; repaired ratio at every τ {np.round(ratio_fixed, 3).tolist()}"
    )


def test_clean_periodic_file_is_not_resampled(tmp_path: Path) -> None:
    t, rows = mf.imu_values(30_000, seed=2, fs=400.0)
    p = mf.write_raw(tmp_path / "clean.mcap", {"/imu": (t, rows)})
    s = ar.io.stream_adev(p, taus="octave")
    r = s.extra["repair"]
    assert r["action"] == "none" and s.timing.repair is None and s.timing.defects == ()
    b = ar.adev(rows, 400.0, taus="octave")
    np.testing.assert_array_equal(s.n_pairs, b.n_pairs)
    np.testing.assert_allclose(s.avar_2d, b.avar_2d, rtol=1e-11, atol=0)
    assert "short_tau_correction" not in s.extra


def test_repair_state_does_not_grow_with_the_record(tmp_path: Path) -> None:
    sizes = []
    for n in (20_000, 80_000):
        t, rows = jittered(n, seed=5)
        p = mf.write_raw(tmp_path / f"m{n}.mcap", {"/imu": (t, rows)}, chunk_size=64 * 1024)
        s = ar.io.stream_adev(p, head=4_096, taus="octave")
        assert s.extra["repair"]["action"] == "resample"
        sizes.append(s.extra.get("repair_state_bytes"))
    assert sizes[0] == sizes[1] is not None


def test_bad_repair_options(jit_file) -> None:
    p, _, _ = jit_file
    with pytest.raises(ar.AllanError, match="`repair` must be 'auto', 'none' or 'resample'"):
        ar.io.stream_adev(p, repair="fix")  # type: ignore[arg-type]
    with pytest.raises(ar.AllanError, match="`head` must be >= 3"):
        ar.io.stream_adev(p, head=2)


def test_cli_repair_line_streaming_and_in_memory_agree(capsys, jit_file, tmp_path: Path) -> None:
    p, _, _ = jit_file
    outs = []
    for extra in ([], ["--in-memory"]):
        rc, out, err = cli_run(capsys, "analyze", str(p), "--out", str(tmp_path), "-q", *extra)
        assert rc == 0, err
        line = next(x for x in out.splitlines() if x.startswith("timing:"))
        assert "intervals really vary" in line and re.search(r"onto a uniform 249\.9\d* Hz grid", line)
        assert "3 duplicates merged" in line and "1 gap split" in line and "2 segments" in line
        outs.append(out.splitlines()[0])
    assert outs[0] == outs[1]  # same samples, rate and duration either way
    rc, out, err = cli_run(capsys, "analyze", str(p), "--out", str(tmp_path), "-q", "--repair", "none")
    assert rc == 0, err
    assert "timing (--repair none): samples used as they are" in out
    assert "timing_unrepaired" in out
    assert re.search(r"^WARNING: timestamps: .* not repaired \(--repair none\)", err, re.M)


def test_cli_clean_file_says_not_resampled(capsys, tmp_path: Path) -> None:
    t, rows = mf.imu_values(20_000, seed=2, fs=200.0)
    p = mf.write_raw(tmp_path / "clean.mcap", {"/imu": (t, rows)})
    rc, out, err = cli_run(capsys, "analyze", str(p), "--out", str(tmp_path), "-q", "--taus", "octave")
    assert rc == 0, err
    assert "timing: clean periodic clock" in out and "not resampled" in out


def test_cli_in_memory_npz_is_repaired(capsys, tmp_path: Path) -> None:
    t, rows = jittered(20_000, seed=9)
    p = tmp_path / "j.npz"
    np.savez(p, t_ns=t, gyro=rows[:, :3], accel=rows[:, 3:])
    rc, out, err = cli_run(capsys, "analyze", str(p), "--out", str(tmp_path), "-q", "--taus", "octave")
    assert rc == 0, err
    assert "intervals really vary" in out
    import json

    doc = json.loads((tmp_path / "result.json").read_text())
    assert doc["timing"]["repair"]["action"] == "resample"
    assert doc["timing"]["check"]["repair"]["duplicates_merged"] == 3


def test_cli_help_documents_repair(capsys) -> None:
    rc, out, _ = cli_run(capsys, "analyze", "--help")
    assert rc == 0
    assert "--repair {auto,none,resample}" in out and "index time" in out
