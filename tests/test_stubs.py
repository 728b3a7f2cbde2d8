"""The type stubs of the extension module match it (mypy.stubtest)."""

from __future__ import annotations

import subprocess
import sys


def test_core_stub_matches_the_extension():
    proc = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "allanrs._core"], capture_output=True, text=True, check=False
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
