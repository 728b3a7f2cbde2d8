"""Bad input to the timing functions: one table of value → AllanError message fragment."""

from __future__ import annotations

import numpy as np
import pytest

import allanrs as ar

T = np.arange(10) * 0.01
Y = np.ones(10)
NAN_T = T.copy()
NAN_T[3] = np.nan
INF_T = T.copy()
INF_T[[2, 5]] = np.inf
DUP_T = T.copy()
DUP_T[4] = DUP_T[3]
BACK_T = T.copy()
BACK_T[4] = 0.0
NAN_Y = Y.copy()
NAN_Y[6] = np.nan


def _check(**options):
    """``ar.timing.check(T, **options)``, to call later."""
    return lambda: ar.timing.check(T, **options)


def _resample(t=T, **options):
    """``ar.resample(t, Y, **options)``, to call later."""
    return lambda: ar.resample(t, Y, **options)


CASES = [
    # timing.check
    ("check NaN t", lambda: ar.timing.check(NAN_T), r"1 non-finite value\(s\).*index 3"),
    ("check inf t", lambda: ar.timing.check(INF_T), r"2 non-finite value\(s\).*index 2"),
    ("check 2 samples", lambda: ar.timing.check(T[:2]), "`t` needs at least 3 timestamps, got 2"),
    ("check empty", lambda: ar.timing.check([]), "`t` needs at least 3 timestamps, got 0"),
    ("check all equal", lambda: ar.timing.check(np.full(5, 7.0)), "all 5 timestamps are equal"),
    ("check decreasing", lambda: ar.timing.check(T[::-1].copy()), "never increases"),
    (
        "check unknown unit",
        lambda: ar.timing.check(T, "min"),
        r"`unit` must be 's', 'ms', 'us' or 'ns', got 'min'",
    ),
    ("check 2-D t", lambda: ar.timing.check(np.zeros((3, 2))), r"`t` must be a 1-D array.*shape \(3, 2\)"),
    ("check text t", lambda: ar.timing.check(["a", "b", "c"]), "`t` must hold real numbers"),
    ("check gap_factor", _check(gap_factor=0.5), r"`gap_factor` must be a finite number > 1.*0.5"),
    ("check burst_factor", _check(burst_factor=2.0), r"`burst_factor` must be in \(0, 1\)"),
    ("check nominal_fs", _check(nominal_fs=-1.0), r"`fs` must be a finite sample rate > 0 Hz"),
    # resample
    ("resample length", lambda: ar.resample(T, Y[:9]), "one row per timestamp: got 10 timestamps and 9 rows"),
    ("resample NaN y", lambda: ar.resample(T, NAN_Y), r"1 non-finite value\(s\).*index 6 of axis 0"),
    ("resample NaN t", lambda: ar.resample(NAN_T, Y), r"timestamps `t` contain 1 non-finite"),
    ("resample 3-D", lambda: ar.resample(T, np.ones((10, 1, 1))), "must be 1-D"),
    ("resample fs", _resample(fs=0.0), r"`fs` must be a finite number > 0, got 0.0"),
    ("resample sampling", _resample(sampling="mean"), r"`sampling` must be 'average', 'point'"),
    ("resample time_base", _resample(time_base="fit"), r"`time_base` must be 'timestamps' or"),
    ("resample duplicates", _resample(duplicates="drop"), r"`duplicates` must be 'merge' or 'error'"),
    ("resample order", _resample(out_of_order="sort"), r"`out_of_order` must be 'split', 'drop'"),
    ("resample dup rejected", _resample(DUP_T, duplicates="error"), "index 4.*repeats the previous"),
    ("resample back rejected", _resample(BACK_T, out_of_order="error"), "index 4.*earlier than"),
    ("resample dt length", _resample(dt=np.ones(3)), "`dt` must have one interval per timestamp"),
    ("resample dt zero", _resample(dt=np.zeros(10)), r"`dt` must be finite intervals > 0 s; dt\[0\]"),
    ("resample split_gap", _resample(split_gap=-1), r"`split_gap` must be a finite number > 0"),
    # adev with gaps / segments / timestamps
    ("adev NaN without gaps", lambda: ar.adev(NAN_Y, 100.0), r"non-finite value\(s\) \(NaN or inf\)"),
    ("adev all NaN", lambda: ar.adev(np.full(10, np.nan), 100.0, gaps="nan"), "no valid samples"),
    ("adev inf is not a gap", lambda: ar.adev(np.r_[Y, np.inf, Y], 100.0, gaps="nan"), "non-finite"),
    (
        "adev gaps option",
        lambda: ar.adev(Y, 100.0, gaps="zero"),
        r"`gaps` must be 'error' or 'nan', got 'zero'",
    ),
    ("adev no fs", lambda: ar.adev(Y), r"`fs` \(sample rate in Hz\) is required unless timestamps"),
    ("adev t with list", lambda: ar.adev([Y, Y], t=T), "`t` needs a single"),
    ("adev t with phase", lambda: ar.adev(Y, t=T, kind="phase"), "`kind` must be 'rate' with timestamps"),
    (
        "adev segment widths",
        lambda: ar.adev([np.ones((8, 2)), np.ones((8, 3))], 1.0),
        "same number of columns",
    ),
    ("adev segments phase", lambda: ar.adev([Y, Y], 1.0, kind="phase"), "must be 'rate' for segmented data"),
    ("adev segments short", lambda: ar.adev([Y[:1], Y[:1]], 1.0), "need at least 2 samples"),
    ("adev correction", lambda: ar.adev(Y, t=T, short_tau_correction="x"), "`short_tau_correction` must be"),
]


@pytest.mark.parametrize(("call", "fragment"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_input(call, fragment):
    with pytest.raises(ar.AllanError, match=fragment):
        call()


# --- properties (hypothesis): check() against a direct numpy computation -------------------

from hypothesis import given  # noqa: E402
from hypothesis import strategies as st  # noqa: E402


@given(
    dts=st.lists(
        st.sampled_from([0.0, -0.3, 0.2, 0.9, 1.0, 1.0, 1.1, 1.0, 2.0, 3.7]), min_size=3, max_size=300
    ),
    scale=st.sampled_from([1e-3, 4e-3, 1.0]),
)
def test_check_counts_match_numpy(dts, scale):
    t = np.concatenate([[0.0], np.cumsum(np.asarray(dts) * scale)])
    dt = np.diff(t)
    pos = dt[dt > 0]
    if pos.size == 0:
        with pytest.raises(ar.AllanError):
            ar.timing.check(t)
        return
    r = ar.timing.check(t)
    med = np.median(pos)
    assert r.median_dt_s == pytest.approx(med, rel=1e-12)
    assert r.n_duplicates == int((dt == 0).sum())
    assert r.n_out_of_order == int((dt < 0).sum())
    gap = dt > 1.5 * med
    assert r.n_gaps == int(gap.sum())
    assert r.missing_samples == int((np.round(dt[gap] / med) - 1).sum())
    assert r.n_burst_intervals == int(((dt > 0) & (dt < 0.5 * med)).sum())
    np.testing.assert_allclose(r.dt_quantiles_s, np.quantile(pos, r.dt_quantile_levels), rtol=1e-12)
    assert r.dt_max_s == dt.max()


def test_reports_are_strict_json_and_readable():
    import json

    rng = np.random.default_rng(2)
    t = np.cumsum(0.004 * (1 + rng.uniform(-0.05, 0.05, 1000)))
    rs = ar.resample(t, rng.standard_normal((1000, 3)))
    d = rs.to_dict()
    json.dumps(d, allow_nan=False)  # NaN drift (no nominal_fs) becomes null
    assert d["timing"]["clock_drift_ppm"] is None
    assert d["segment_lengths"] == [rs.samples.shape[0]]
    text = repr(rs.timing)
    assert "clock drift n/a (no nominal_fs)" in text and "repair" in text
    assert rs.samples.shape[1] == 3 and len(rs.timing.repair.white_psd) == 3
