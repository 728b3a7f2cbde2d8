"""The WARNING sentences say what the numbers behind them say.

* An inconsistent final model names its reason in the rule's own terms (p below the level, or a
  misfit τ range beyond the family-wise threshold, with its |z|), not only a p that looks fine.
* A non-stationary axis's advice names the time of the step its line shows, drops "record
  temperature" when the record has a temperature channel, and says which samples the test ran on
  when the fit used a trimmed record.

The records are generated here with numpy; the ADIS16405 imu5 check is skipped without the data.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

import allanrs as ar
from allanrs.analysis import stationarity_block
from allanrs.analysis.quality import why_inconsistent
from allanrs.diagnose import P_REJECT
from conftest import adis_cli


def test_why_inconsistent_names_the_range_and_its_z_of_a_real_comparison() -> None:
    """White noise N = 1e-3 plus a 1 Hz sinusoid the white-only model leaves out: the reason
    quotes the range of largest |residual| and the threshold the comparison used."""
    rng = np.random.default_rng(1)
    fs, n = 100.0, 120_000
    x = 1e-3 * np.sqrt(fs) * rng.standard_normal(n) + 3e-3 * np.sin(2 * np.pi * 1.0 * np.arange(n) / fs)
    res = ar.adev(x, fs)
    m = ar.NoiseModel(["white"]).fit(res)
    c = m.compare(res)
    assert not c.consistent and c.significant_ranges
    text = why_inconsistent(c)
    r = max(c.significant_ranges, key=lambda r: r.max_abs)
    assert f"misfit at τ = {r.tau_lo:.3g}–{r.tau_hi:.3g} s ({r.side}: |z| = {r.max_abs:.2g} > " in text
    assert r.max_abs > c.stats["range_threshold"]
    assert re.search(r"p = [0-9.e+-]+( < 0\.01)?$", text)
    assert (" < 0.01" in text) is (c.p_value < P_REJECT)


def test_adis_imu5_gyro_z_inconsistent_says_it_is_the_misfit_range(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """imu5 gyro_z: p = 0.13 would pass; the verdict is a misfit range of |z| 4.4."""
    rc, _, err = adis_cli(capsys, 5, tmp_path / "o")
    assert rc == 0
    doc = json.loads((tmp_path / "o" / "result.json").read_text())
    (inc,) = [p for p in doc["quality"]["problems"] if p["code"] == "inconsistent"]
    gz = next(c for c in doc["comparison"] if c["axis"] == "gyro_z")["final_comparison"]
    assert "gyro_z" in inc["axes"] and gz["stats"]["p_value"] >= P_REJECT
    part = inc["message"].split("gyro_z (", 1)[1].split(");", 1)[0]
    assert "misfit at τ = " in part and "|z| = " in part and "< 0.01" not in part
    assert f"WARNING: {inc['message']}" in err.splitlines()


def step_record() -> np.ndarray:
    """30 min at 100 Hz of unit white noise with a small bias step at 300 s and a larger one at
    1200 s: the warning shows the larger one."""
    y = np.random.default_rng(4).standard_normal(180_000)
    y[30_000:] += 0.1
    y[120_000:] += 0.4
    return y


def test_the_stationarity_advice_names_the_step_it_shows() -> None:
    st = ar.stationarity(step_record(), 100.0)
    (p,) = stationarity_block.problems(st)
    shown = re.search(r"bias step [+-][0-9.]+ ± [0-9.]+ at t = (\d+) ", p.message)
    assert shown and abs(int(shown.group(1)) - 1200) <= 2
    assert p.message.endswith(f"check power/mounting at t = {shown.group(1)} s (bias step)")


def mismatch_record() -> np.ndarray:
    """30 min at 100 Hz of unit white noise with a weak random walk in the first third only: the
    segments' ADEV differ, with no step."""
    rng = np.random.default_rng(7)
    y = rng.standard_normal(180_000)
    y[:60_000] += np.cumsum(0.02 / 10.0 * rng.standard_normal(60_000))
    return y


def test_the_mismatch_advice_drops_record_temperature_when_there_is_one() -> None:
    st = ar.stationarity(mismatch_record(), 100.0)
    (plain,) = stationarity_block.problems(st)
    assert "step" not in plain.message and plain.message.endswith("; record temperature")
    (warm,) = stationarity_block.problems(st, has_temperature=True)
    assert "record temperature" not in warm.message
    assert warm.message == plain.message.removesuffix("; record temperature")
    (cut,) = stationarity_block.problems(st, trimmed_s=137.7)
    assert cut.message.endswith(
        "; tested on the whole record as read (t from its first sample), the fit on what follows "
        "the first 137.7 s the warm-up trim removed"
    )
