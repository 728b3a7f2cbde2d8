"""allanrs-cli info / analyze on files: outputs, exit codes, clean one-line errors."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import mcap_fixtures as mf
from allanrs import cli
from conftest import cli_run, shared_dir

DATA = shared_dir() / "data"


@pytest.fixture(scope="module")
def bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    # white noise N = 0.01/sqrt(200) per axis (rad/s/sqrt(Hz)), 100 s at 200 Hz
    t, rows = mf.imu_values(20_000, seed=11, fs=200.0)
    rng = np.random.default_rng(4)
    rows = 0.01 * rng.standard_normal((20_000, 6))
    rows[:, 5] += 9.80665
    return mf.write_raw(
        tmp_path_factory.mktemp("cli") / "static.mcap", {"/imu/data": (t, rows)}, other_schema=True
    )


def test_info_mcap(capsys, bag: Path) -> None:
    rc, out, err = cli_run(capsys, "info", str(bag), "-q")
    assert rc == 0, err
    assert "/imu/data  [sensor_msgs/msg/Imu, cdr]  20000 msgs" in out
    assert "/pose  [geometry_msgs/msg/PoseStamped, cdr]  2000 msgs" in out
    assert re.search(r"/imu/data timing \(header\): 20000 samples, 99\.995 s, mean rate 200 Hz", out)


def test_analyze_mcap_writes_all_outputs(capsys, bag: Path, tmp_path: Path) -> None:
    rc, _out, err = cli_run(capsys, "analyze", str(bag), "--out", str(tmp_path), "-q", "--taus", "octave")
    assert rc == 0, err
    for name in ("allan.png", "allan.csv", "result.json", "imu.yaml"):
        assert (tmp_path / name).stat().st_size > 0
    doc = json.loads((tmp_path / "result.json").read_text())
    assert doc["adev"]["units"]["gyro_x"] == "rad/s" and doc["adev"]["tau_unit"] == "s"
    assert doc["kalibr"]["units"]["gyroscope_random_walk"] == "rad/s^2/sqrt(Hz)"
    assert doc["timing"]["stamps"]["n"] == 20_000
    yml = (tmp_path / "imu.yaml").read_text()
    assert "METHOD: weighted fit" in yml and "rostopic: /imu/data" in yml and "update_rate: 200" in yml
    n_true = 0.01 / np.sqrt(200.0)
    val = float(re.search(r"^gyroscope_noise_density: (\S+)", yml, re.M).group(1))
    assert val == pytest.approx(n_true, rel=0.03)
    csv = np.loadtxt(tmp_path / "allan.csv", delimiter=",", skiprows=1)
    assert csv.shape[1] == 3 + 6 + 2 * 6  # τ, m, n_pairs, ADEV and the CI bounds of six axes


def test_analyze_in_memory_matches_streaming(capsys, bag: Path, tmp_path: Path) -> None:
    cli_run(capsys, "analyze", str(bag), "--out", str(tmp_path / "s"), "-q")
    cli_run(capsys, "analyze", str(bag), "--out", str(tmp_path / "m"), "-q", "--in-memory")
    a = np.loadtxt(tmp_path / "s" / "allan.csv", delimiter=",", skiprows=1)
    b = np.loadtxt(tmp_path / "m" / "allan.csv", delimiter=",", skiprows=1)
    # τ, m, n_pairs and the six ADEV columns are the same estimator; the CI columns differ by
    # design: the stream keeps no phase buffer and identifies the noise type from the curve's slope.
    np.testing.assert_allclose(a[:, :9], b[:, :9], rtol=1e-8)
    assert a.shape == b.shape


def test_the_streaming_pass_and_in_memory_both_draw_the_psd_row_no_psd_does_not(
    capsys, bag: Path, tmp_path: Path
) -> None:
    # The streaming pass accumulates the same PSD as the in-memory path (its lines are not
    # measured there); --no-psd draws the two-row figure and writes no psd block.
    from PIL import Image

    runs = (("s", (), (1536, 1312)), ("m", ("--in-memory",), (1536, 1312)), ("n", ("--no-psd",), (1536, 840)))
    for name, extra, size in runs:
        rc, _, err = cli_run(capsys, "analyze", str(bag), "--out", str(tmp_path / name), "-q", *extra)
        assert rc == 0, err
        with Image.open(tmp_path / name / "allan.png") as im:
            assert im.size == size, name
        psd = json.loads((tmp_path / name / "result.json").read_text())["psd"]
        assert (psd is None) == (name == "n")
        if psd is not None:
            assert psd["source"] == {"s": "stream", "m": "samples"}[name]


def test_analyze_npz_and_csv(capsys, tmp_path: Path) -> None:
    rng = np.random.default_rng(0)
    x = rng.standard_normal((5000, 6)) * 0.01
    np.savez(tmp_path / "r.npz", t_s=np.arange(5000) / 100.0, gyro=x[:, :3], accel=x[:, 3:])
    rc, out, err = cli_run(capsys, "analyze", str(tmp_path / "r.npz"), "--out", str(tmp_path / "o"))
    assert rc == 0, err
    assert "5000 samples at 100 Hz" in out


@pytest.mark.parametrize(
    ("argv", "code", "msg"),
    [
        (["analyze"], 2, "give either a FILE or --example"),
        (["analyze", "x.mcap", "--example"], 2, "give either a FILE or --example"),
        (["analyze", "--taus", "log:0", "--example"], 2, "N >= 1"),
        (["analyze", "--time", "wall", "--example"], 2, "invalid choice"),
        (["frobnicate"], 2, "invalid choice"),
        (["info", "/nonexistent/file.mcap"], 1, "No such file"),
        (["info", "file.xyz"], 1, "must end in"),
    ],
)
def test_exit_codes_and_one_line_errors(capsys, argv, code, msg) -> None:
    rc, _out, err = cli_run(capsys, *argv)
    assert rc == code
    assert msg in err
    assert "Traceback" not in err


def test_missing_topic_and_no_imu(capsys, bag: Path, tmp_path: Path) -> None:
    rc, _, err = cli_run(capsys, "analyze", str(bag), "--topic", "/nope", "--out", str(tmp_path))
    assert rc == 1 and 'topic "/nope" not found' in err and err.count("\n") == 1
    rc, _, err = cli_run(capsys, "analyze", str(bag), "--topic", "/pose", "--out", str(tmp_path))
    assert rc == 1 and "not sensor_msgs/msg/Imu" in err


def test_debug_shows_traceback(capsys) -> None:
    with pytest.raises(OSError):
        cli.main(["info", "/nonexistent/file.mcap", "--debug"])


@pytest.mark.parametrize("cmd", [[], ["info"], ["analyze"]])
def test_help_everywhere(capsys, cmd) -> None:
    rc, out, _ = cli_run(capsys, *cmd, "--help")
    assert rc == 0 and "usage: allanrs-cli" in out


def test_console_script_exit_code() -> None:
    p = subprocess.run(
        [sys.executable, "-m", "allanrs.cli", "info", "/nonexistent.mcap"], capture_output=True, text=True
    )
    assert p.returncode == 1
    assert p.stderr.strip().startswith("allanrs-cli: error:") and "Traceback" not in p.stderr


CONF = DATA / "foxglove_mcap_conformance"


@pytest.mark.skipif(not CONF.is_dir(), reason="conformance data not present")
def test_info_on_every_conformance_file_is_clean(capsys) -> None:
    files = sorted(CONF.rglob("*.mcap"))
    assert files
    for f in files:
        rc, _out, err = cli_run(capsys, "info", str(f), "-q")
        assert rc in (0, 1), f
        assert "Traceback" not in err
        if rc == 1:
            assert err.startswith("allanrs-cli: error:") and err.count("\n") == 1, (f, err)


CUBS = DATA / "cubs2_real_ros2_mcap_no_imu" / "cub_stabilize_2025_11_13.mcap"


@pytest.mark.skipif(not CUBS.exists(), reason="not present")
def test_info_and_analyze_on_real_rosbag2_without_imu(capsys, tmp_path: Path) -> None:
    rc, out, _ = cli_run(capsys, "info", str(CUBS), "-q")
    assert rc == 0
    assert "/cub1/pose  [geometry_msgs/msg/PoseStamped, cdr]  19703 msgs" in out
    assert "no sensor_msgs/msg/Imu (CDR) topic" in out
    rc, _, err = cli_run(capsys, "analyze", str(CUBS), "--out", str(tmp_path))
    assert rc == 1 and "no sensor_msgs/msg/Imu" in err and err.count("\n") == 1


@pytest.mark.skipif(not (DATA / "pyulog" / "sample_log_small.ulg").exists(), reason="not present")
def test_info_ulog(capsys) -> None:
    rc, out, _ = cli_run(capsys, "info", str(DATA / "pyulog" / "sample_log_small.ulg"))
    assert rc == 0 and "1298 samples" in out and re.search(r"median dt 4\.8[89]\d* ms", out)
