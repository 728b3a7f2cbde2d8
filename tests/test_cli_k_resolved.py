"""A K (or N) the curve does not resolve is a problem of the run, per sensor, with its reason.

A record too short for its rate random walk writes a K that is not a measurement (fitted at
zero, never dominant over the fitted τ, or with a 1σ above half its value): one
``k_not_resolved`` WARNING per sensor listing the axes, and ``--strict`` fails. The synthetic
record is generated here with numpy (white noise plus a random walk); the real one is the
10.8 s PX4 SITL ULog (skipped without the third-party data).
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from conftest import cli_run, shared_path

G0 = 9.80665


def short_record(path: Path) -> Path:
    """30 s at 100 Hz: white noise N = 2e-3 per axis plus a rate random walk K = 1e-5, whose
    +1/2 region would show only from τ ≈ 3(N/K)² s ≫ the longest τ (7.5 s), gravity on z."""
    rng = np.random.default_rng(11)
    fs, n = 100.0, 3000
    x = 2e-3 * np.sqrt(fs) * rng.standard_normal((n, 6))
    x += np.cumsum(1e-5 / np.sqrt(fs) * rng.standard_normal((n, 6)), axis=0)
    x[:, 5] += G0
    np.save(path, x)
    return path


def k_problems(doc: dict) -> list[dict]:
    return [p for p in doc["quality"]["problems"] if p["code"] == "k_not_resolved"]


def test_a_record_too_short_for_its_k_warns_per_sensor_and_fails_strict(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    f = short_record(tmp_path / "short.npy")
    o = tmp_path / "o"
    rc, out, err = cli_run(
        capsys, "analyze", str(f), "--fs", "100", "-q", "--no-plot", "--strict", "--out", str(o)
    )
    assert rc == 1
    doc = json.loads((o / "result.json").read_text())
    per = doc["kalibr"]["axes"]
    probs = k_problems(doc)
    # one problem per sensor, listing exactly the axes whose K is flagged
    flagged = {ax for ax, v in per.items() if not v["K_resolved"]}
    assert flagged == set(per), per
    assert [p["axes"] for p in probs] == [["gyro_x", "gyro_y", "gyro_z"], ["accel_x", "accel_y", "accel_z"]]
    # what is written is no measurement of the generator's K = 1e-5: more than 10x above it
    assert all(v["K"] > 10 * 1e-5 for v in per.values())
    for ax in flagged:
        v = per[ax]
        assert v["K_not_resolved"], v
        # each reason is what the numbers say
        for why in v["K_not_resolved"]:
            if why.startswith("1σ"):
                assert v["K_sigma"] / v["K"] > 0.5
            if why.startswith("fitted at zero"):
                assert v["K_upper_bound"]
    for p in probs:
        assert f"WARNING: {p['message']}" in err.splitlines()
        assert p["message"].startswith("K (rate random walk) not resolved on ")
        for ax in p["axes"]:
            assert re.search(rf"{ax} K = [0-9.e+-]+: ", p["message"])
    # the summary's "not resolved: rrw" lines and the problems agree
    said = {m.group(1) for m in re.finditer(r"^  (\w+): .*(?:\n    .*)*?\n    not resolved: rrw", out, re.M)}
    assert said <= flagged


def test_sitl_ulog_flags_k_on_every_axis(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """10.8 s of a PX4 SITL log: the summary says rrw is not resolved on every axis (the curve
    ends at τ = 2.69 s), so no axis's K is a measurement."""
    p = shared_path("data", "pyulog", "sample_logging_tagged_and_default_params.ulg")
    o = tmp_path / "o"
    rc, out, err = cli_run(capsys, "analyze", str(p), "-q", "--no-plot", "--strict", "--out", str(o))
    assert rc == 1
    assert out.count("not resolved: rrw") == 6
    doc = json.loads((o / "result.json").read_text())
    probs = k_problems(doc)
    assert [p["axes"] for p in probs] == [["gyro_x", "gyro_y", "gyro_z"], ["accel_x", "accel_y", "accel_z"]]
    # gyro_x was written as 8.66e-4 ± 3.5e-4 with no warning; now it is named with its reason
    gx = doc["kalibr"]["axes"]["gyro_x"]
    assert gx["K_resolved"] is False and not gx["K_upper_bound"]
    assert "the curve ends before the τ where rrw dominates" in " ".join(gx["K_not_resolved"])
    assert "gyro_x K = 0.000866: the curve ends before" in probs[0]["message"]
    assert re.search(r"record at least \d+ s to measure it \(1σ under 50 %\)", probs[0]["message"])
    assert f"WARNING: {probs[0]['message']}" in err.splitlines()
