"""Properties of the drift prediction (hypothesis) and the CLI budget line."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

import allanrs as ar
from allanrs.cli import main

amp = st.floats(min_value=1e-7, max_value=1e-2)
TIMES = np.logspace(-2, 3, 60)


@given(n=amp, b=amp, k=amp, r=amp, tc=st.floats(min_value=0.5, max_value=600.0))
def test_every_channel_grows_with_time_and_terms_add_in_variance(n, b, k, r, tc) -> None:
    params = {"white": n, "flicker": b, "rrw": k, "ramp": r}
    p = ar.drift.predict(params, params, t=TIMES, calibration=tc)
    for ch in ("attitude", "velocity", "position"):
        total = getattr(p, ch)
        assert np.all(np.diff(total) > 0)
        parts = sum(getattr(p, f"{ch}_terms").values())
        np.testing.assert_allclose(total**2, parts, rtol=1e-12)


@given(n=amp, k=amp, scale=st.floats(min_value=0.1, max_value=10.0))
def test_prediction_scales_linearly_with_the_noise(n, k, scale) -> None:
    a = ar.drift.predict({"white": n, "rrw": k}, {"white": n}, t=TIMES)
    b = ar.drift.predict({"white": scale * n, "rrw": scale * k}, {"white": scale * n}, t=TIMES)
    np.testing.assert_allclose(b.velocity, scale * a.velocity, rtol=1e-10)


@given(n=amp, t=st.floats(min_value=0.01, max_value=1000.0))
def test_time_to_inverts_the_total(n, t) -> None:
    p = ar.drift.predict({"white": n, "rrw": n / 10}, {"white": n / 100}, t=[t])
    assert math.isclose(p.time_to(position=float(p.position[0])), t, rel_tol=1e-6)


def test_cli_prints_the_dead_reckoning_budget(tmp_path, capsys) -> None:
    assert main(["analyze", "--example", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "dead-reckoning budget (1σ per axis, calibrated 30 s): 1 m after " in out
