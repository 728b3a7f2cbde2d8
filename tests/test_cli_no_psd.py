"""``--no-psd`` weakens the diagnosis: without the spectrum's peaks it cannot tell a periodic line
from a resonance or narrowband bump, and a sinusoid or resonance it adds is a problem of the run
(a summary line and a WARNING), never a silent change. The record is generated here with numpy:
white noise plus a sinusoid on one axis."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from conftest import adis_cli, cli_run


def line_record(path: Path) -> Path:
    """10 min at 100 Hz, white noise N = 1e-3 on six axes plus a 2 Hz sinusoid of amplitude 0.02 on
    gyro_x (its hump on the Allan curve near τ = 0.2 s is many σ above the white noise)."""
    rng = np.random.default_rng(5)
    fs, n = 100.0, 60_000
    x = 1e-3 * np.sqrt(fs) * rng.standard_normal((n, 6))
    x[:, 0] += 0.02 * np.sin(2 * np.pi * 2.0 * np.arange(n) / fs + 0.3)
    x[:, 5] += 9.80665
    np.save(path, x)
    return path


def run(capsys: pytest.CaptureFixture[str], f: Path, out: Path, *extra: str) -> tuple[int, str, str, dict]:
    rc, o, e = cli_run(capsys, "analyze", str(f), "--fs", "100", "-q", "--no-plot", "--out", str(out), *extra)
    return rc, o, e, json.loads((out / "result.json").read_text())


def test_no_psd_makes_a_named_sinusoid_a_problem(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    f = line_record(tmp_path / "line.npy")
    rc, out, err, doc = run(capsys, f, tmp_path / "n", "--no-psd", "--strict")
    gx = next(c for c in doc["comparison"] if c["axis"] == "gyro_x")
    final = gx["final_model"]["terms"]
    assert "sinusoid" in final or "resonance" in final, final
    (p,) = [p for p in doc["quality"]["problems"] if p["code"] == "no_spectrum"]
    assert "gyro_x" in p["axes"]
    assert p["message"].startswith("no spectrum (--no-psd): the diagnosis added gyro_x ")
    assert f"WARNING: {p['message']}" in err.splitlines()
    assert rc == 1
    assert any(ln.startswith("spectrum: none (--no-psd): ") for ln in out.splitlines())
    # with the spectrum the same record has no such problem and no such line
    rc, out, err, doc = run(capsys, f, tmp_path / "y")
    assert not [p for p in doc["quality"]["problems"] if p["code"] == "no_spectrum"]
    assert not any(ln.startswith("spectrum: none") for ln in out.splitlines())


def test_no_psd_help_says_it_weakens_the_diagnosis(capsys: pytest.CaptureFixture[str]) -> None:
    rc, out, _ = cli_run(capsys, "analyze", "--help")
    assert rc == 0
    assert "Weakens the diagnosis" in " ".join(out.split())


def test_adis_imu2_gyro_z_without_the_spectrum_is_warned(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """With the PSD gyro_z is a resonance at 19.7 Hz; without it the diagnosis names a sinusoid
    near 7.6 Hz — which the run now says."""
    rc, out, err = adis_cli(capsys, 2, tmp_path / "o", "--no-psd")
    assert rc == 0
    doc = json.loads((tmp_path / "o" / "result.json").read_text())
    (p,) = [p for p in doc["quality"]["problems"] if p["code"] == "no_spectrum"]
    assert "gyro_z" in p["axes"] and "gyro_z sinusoid at 7.5" in p["message"]
    assert f"WARNING: {p['message']}" in err.splitlines()
    assert any(ln.startswith("spectrum: none (--no-psd): ") for ln in out.splitlines())
