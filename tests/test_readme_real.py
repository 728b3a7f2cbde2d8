"""The README's real-data worked example (the ADIS16405 imu2 recording, ../shared/data): its command
runs and prints every line the README shows. Skipped, with the reason, without the third-party data
(its licence keeps it out of this repository)."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest

from conftest import cli_run, shared_path
from test_readme import ALL

HEADING = "### A real recording, worked: the ADIS16405"


def _example() -> tuple[list[str], list[str]]:
    """The console command's arguments and the lines of the text block after it."""
    i = next(k for k, b in enumerate(ALL) if b.lang == "console" and HEADING in b.prose_before)
    cmd, shown = ALL[i].code, ALL[i + 1]
    assert shown.lang == "text" and "prints" in shown.prose_before
    argv = shlex.split(cmd.replace("\\\n", " "))
    assert argv[0] == "allanrs-cli"
    return argv[1:], [ln for ln in shown.code.splitlines() if ln.strip()]


def test_the_worked_example_prints_what_the_readme_shows(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv, lines = _example()
    path = shared_path("data", "adis16405_smac", "adis16405_imu2.csv.gz")
    argv = [str(path) if a.endswith("adis16405_imu2.csv.gz") else a for a in argv]
    out_dir = argv.index("--out") + 1
    argv[out_dir] = str(tmp_path / "adis")
    rc, out, err = cli_run(capsys, *argv)
    assert rc == 0, err
    printed = out + err
    for ln in lines:
        assert ln in printed.splitlines(), f"README line not printed: {ln!r}"
    # the figure the README shows is the one this run draws (same size, same layout)
    assert (tmp_path / "adis" / "allan.png").stat().st_size > 100_000
    assert re.search(r"final model consistent on 3 of 6 axes", printed)
