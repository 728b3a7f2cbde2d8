"""A ULog cut inside a message (a log not closed, a copy stopped): read up to it, said so
(``source["truncated"]``, a TruncatedFileWarning), an error for the command line unless
``--allow-truncated`` — as a truncated MCAP file. The complete logs of the test data are not
flagged."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import allanrs as ar
from allanrs.io.mcap import TruncatedFileWarning
from allanrs.io.ulog import truncation
from conftest import cli_run, shared_dir, shared_path
from ulog_fixtures import write_ulog

N = 2000
MSG = 3 + 2 + 44  # header, msg_id, sensor_combined payload of the fixture writer


def _log(path: Path) -> Path:
    rng = np.random.default_rng(2)
    x = 1e-3 * rng.standard_normal((N, 6))
    x[:, 5] -= 9.80665
    return write_ulog(path, [("sensor_combined", 0, 1_000_000 + np.arange(N, dtype=np.int64) * 5000, x)])


def test_a_cut_fixture_ulog_reads_its_complete_messages_and_says_so(tmp_path: Path) -> None:
    full = _log(tmp_path / "full.ulg")
    data = full.read_bytes()
    rec = ar.io.read(full)
    assert rec.n == N and "truncated" not in rec.source and truncation(full) is None
    cut = tmp_path / "cut.ulg"
    for drop, lost, where in ((1, 1, ""), (MSG - 3, 1, ""), (MSG - 1, 1, " header"), (MSG + 7, 2, "")):
        cut.write_bytes(data[:-drop])
        want = f"the file ends inside a message{where} at byte {len(data) - lost * MSG}"
        with pytest.warns(TruncatedFileWarning, match="the messages before that point were read"):
            r = ar.io.read(cut)
        assert r.source["truncated"].startswith(want), (drop, r.source["truncated"])
        assert r.n == N - lost
        np.testing.assert_array_equal(r.t_ns, rec.t_ns[: r.n])
        np.testing.assert_array_equal(r.samples, rec.samples[: r.n])
    # a cut between two messages cannot be told from a complete log
    cut.write_bytes(data[:-MSG])
    assert truncation(cut) is None and ar.io.read(cut).n == N - 1


def test_the_complete_ulogs_of_the_test_data_are_not_truncated() -> None:
    logs = sorted((shared_dir() / "data").glob("*/*.ulg"))
    if not logs:
        pytest.skip(f"no ULog under {shared_dir() / 'data'}")
    assert {p.name: truncation(p) for p in logs} == {p.name: None for p in logs}


def test_a_cut_real_ulog_is_an_error_unless_allowed(tmp_path: Path, capsys) -> None:
    src = shared_path("data", "pyulog", "sample_log_small.ulg")
    cut = tmp_path / "trunc.ulg"
    cut.write_bytes(src.read_bytes()[:600_000])  # head -c 600000
    rc, _, err = cli_run(capsys, "analyze", str(cut), "--out", str(tmp_path / "o"), "-q", "--no-plot")
    assert rc == 1
    # the 600 000 bytes end 110 bytes into a 289-byte message that starts at byte 599 890
    assert (
        "trunc.ulg: the file is truncated (the file ends inside a message at byte 599890, 179 of its 289 "
        "bytes missing); the 807 samples before that point can be analysed with --allow-truncated"
    ) in err
    assert not (tmp_path / "o").exists()
    rc, out, err = cli_run(
        capsys, "analyze", str(cut), "--allow-truncated", "--out", str(tmp_path / "o"), "-q", "--no-plot"
    )
    assert rc == 0, err
    assert "trunc.ulg sensor_combined:0: 6 axes, 807 samples" in out
    assert "WARNING: file truncated (the file ends inside a message at byte 599890" in err
    doc = json.loads((tmp_path / "o" / "result.json").read_text())
    assert any("file truncated" in w for w in doc["warnings"])


def test_info_names_the_cut_once(tmp_path: Path, capsys) -> None:
    full = _log(tmp_path / "full.ulg")
    cut = tmp_path / "cut.ulg"
    cut.write_bytes(full.read_bytes()[:-5])
    rc, out, _ = cli_run(capsys, "info", str(cut))
    assert rc == 0
    warns = [x for x in out.splitlines() if x.strip().startswith("warning:")]
    assert len(warns) == 1 and "the file ends inside a message at byte" in warns[0], out
    rc, out, _ = cli_run(capsys, "info", str(full))
    assert rc == 0 and "warning" not in out
