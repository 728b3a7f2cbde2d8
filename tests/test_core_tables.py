"""The Rust tables and formulas the Python layers read: the term registry (names, keys, symbols,
unit rules, meanings), the exact χ² quantile and the short-τ correction.

Expected values are written out (the tables as the package has always published them), come from
scipy (χ² quantiles) or from the formula recomputed here with numpy (short-τ correction).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.stats import chi2

import allanrs as ar
from allanrs import AllanError, _core
from allanrs.terms import DEFAULT_TERMS, KEY_TO_TERM, PARAM_KEYS, SYMBOLS, TERM_NAMES, param_unit


def test_the_term_tables_are_the_published_ones() -> None:
    assert TERM_NAMES == (
        "quantization", "white", "flicker", "rrw", "ramp", "sinusoid", "gauss_markov", "resonance",
        "decimated_white",
    )  # fmt: skip
    assert PARAM_KEYS == {
        "quantization": ("quantization",),
        "white": ("white",),
        "flicker": ("flicker",),
        "rrw": ("rrw",),
        "ramp": ("ramp",),
        "sinusoid": ("sinusoid_amplitude", "sinusoid_frequency"),
        "gauss_markov": ("gauss_markov_sigma", "gauss_markov_tau"),
        "resonance": ("resonance_sigma", "resonance_frequency", "resonance_q"),
        "decimated_white": ("decimated_white", "decimated_white_span", "decimated_white_interval"),
    }
    assert SYMBOLS == {
        "quantization": "Q",
        "white": "N",
        "flicker": "B",
        "rrw": "K",
        "ramp": "R",
        "sinusoid_amplitude": "Ω0",
        "sinusoid_frequency": "f0",
        "gauss_markov_sigma": "σ",
        "gauss_markov_tau": "Tc",
        "resonance_sigma": "σ",
        "resonance_frequency": "f0",
        "resonance_q": "Q",
        "decimated_white": "N",
        "decimated_white_span": "W",
        "decimated_white_interval": "τ0",
    }
    assert DEFAULT_TERMS == ("white", "flicker", "rrw")
    assert KEY_TO_TERM["sinusoid_frequency"] == "sinusoid" and len(KEY_TO_TERM) == 15
    # Every term has a dead-reckoning drift law (the resonance's since the issue #15 follow-up;
    # decimated white's is the white law).
    assert list(ar.drift.PARAM_KEYS) == list(KEY_TO_TERM)
    assert ar.drift.TERM_NAMES["white"] == "white noise (random walk)"
    assert ar.drift.TERM_NAMES["resonance"] == "resonance (narrowband noise)"
    assert ar.drift.TERM_NAMES["bias"] == "residual constant bias"
    assert set(ar.drift.TERM_NAMES) == {*TERM_NAMES, "bias"}


def test_registry_rows_describe_each_term() -> None:
    rows = {r["name"]: r for r in _core.term_registry()}
    assert [r["spectrum"] for r in rows.values()] == [
        "density",
        "density",
        "density",
        "density",
        "not_stationary",
        "line",
        "density",
        "density",
        "density",
    ]
    # decimated white drifts as the white noise it is beyond its filter's span
    assert {r["drift_law"] for r in rows.values()} == set(TERM_NAMES) - {"decimated_white"}
    assert rows["decimated_white"]["drift_law"] == "white"
    assert [p["slot"] for p in rows["decimated_white"]["params"]] == ["value", "theta", "theta2"]
    assert [p["slot"] for p in rows["gauss_markov"]["params"]] == ["value", "theta"]
    assert [p["slot"] for p in rows["resonance"]["params"]] == ["value", "theta", "theta2"]
    assert "mechanical resonance" in rows["resonance"]["suggestion"]
    assert rows["white"]["psd"] == "S(f) = 2 N²"


@pytest.mark.parametrize(
    ("unit", "want"),
    [
        (
            "rad/s",
            [
                "rad",
                "rad/s/√Hz",
                "rad/s",
                "rad/s^2/√Hz",
                "rad/s^2",
                "rad/s",
                "Hz",
                "rad/s",
                "s",
                "rad/s",
                "Hz",
                "",
                "rad/s/√Hz",
                "s",
                "s",
            ],
        ),
        (
            "m/s^2",
            [
                "m/s",
                "m/s^2/√Hz",
                "m/s^2",
                "m/s^3/√Hz",
                "m/s^3",
                "m/s^2",
                "Hz",
                "m/s^2",
                "s",
                "m/s^2",
                "Hz",
                "",
                "m/s^2/√Hz",
                "s",
                "s",
            ],
        ),
        (
            "deg/s",
            [
                "deg",
                "deg/s/√Hz",
                "deg/s",
                "deg/s^2/√Hz",
                "deg/s^2",
                "deg/s",
                "Hz",
                "deg/s",
                "s",
                "deg/s",
                "Hz",
                "",
                "deg/s/√Hz",
                "s",
                "s",
            ],
        ),
        ("", ["u·s", "u/√Hz", "u", "u/s/√Hz", "u/s", "u", "Hz", "u", "s", "u", "Hz", "", "u/√Hz", "s", "s"]),
        ("g", ["g·s", "g/√Hz", "g", "g/s/√Hz", "g/s", "g", "Hz", "g", "s", "g", "Hz", "", "g/√Hz", "s", "s"]),
    ],
)
def test_param_units_follow_the_rate_unit(unit: str, want: list[str]) -> None:
    assert [param_unit(k, unit) for k in KEY_TO_TERM] == want


def test_an_unknown_parameter_key_is_named() -> None:
    with pytest.raises(AllanError, match=r"`key` must be 'quantization', .* got \"pink\""):
        param_unit("pink", "rad/s")


def test_term_meaning_takes_model_params_and_reads_missing_sigmas_as_nan() -> None:
    p = {"white": 1e-3, "sinusoid_amplitude": 2e-3, "sinusoid_frequency": 5.0}
    assert _core.term_meaning("sinusoid", p, {}, 100.0) == (
        "periodic disturbance at f0 = 5 ± nan Hz (period 0.2 s, amplitude 0.002): vibration, fan, pump, "
        "heater PWM or thermal cycling"
    )
    with pytest.raises(AllanError, match="must be 'quantization'"):
        _core.term_meaning("pink", p, {}, 100.0)
    with pytest.raises(AllanError, match="must have a gauss_markov term"):
        _core.term_meaning("band_limited_white", p, {}, 100.0)
    with pytest.raises(AllanError, match="'sinusoid_amplitude'"):
        _core.term_meaning("sinusoid", {"sinusoid_frequency": 5.0}, {}, 100.0)


@pytest.mark.parametrize("nu", [0.5, 1.0, 2.0, 3.3, 10.0, 59.5, 1e3, 1e5])
def test_chi2_quantile_is_scipys(nu: float) -> None:
    for p in (1e-4, 0.0015, 0.1585, 0.5, 0.8415, 0.9985, 0.9999):
        assert _core.chi2_quantile(p, nu) == pytest.approx(chi2.ppf(p, nu), rel=1e-10)


@pytest.mark.parametrize(("p", "nu"), [(0.0, 3.0), (1.0, 3.0), (math.nan, 3.0), (0.5, 0.0), (0.5, -2.0)])
def test_chi2_quantile_rejects_bad_arguments(p: float, nu: float) -> None:
    with pytest.raises(AllanError):
        _core.chi2_quantile(p, nu)


def test_drift_measure_intervals_use_exact_quantiles() -> None:
    rng = np.random.default_rng(3)
    fs, n = 100.0, 60_000
    acc = 1e-3 * rng.standard_normal((n, 3)) + [0.0, 0.0, 9.80665]
    m = ar.drift.measure(acc, None, fs, window=20.0, calibration=20.0, mode="accel", confidence=0.9)
    a = 0.1
    for nu, lo, hi, rms in (
        (2 * m.n_eff, m.velocity_low, m.velocity_high, m.velocity),
        (m.n_eff, m.velocity_xyz_low, m.velocity_xyz_high, m.velocity_xyz),
    ):
        np.testing.assert_allclose(lo, rms * math.sqrt(nu / chi2.ppf(1 - a / 2, nu)), rtol=1e-12)
        np.testing.assert_allclose(hi, rms * math.sqrt(nu / chi2.ppf(a / 2, nu)), rtol=1e-12)


def _core_result(tau: np.ndarray, avar: np.ndarray) -> dict:
    return {"tau": tau, "avar": avar, "ci_low": 0.9 * np.sqrt(avar), "ci_high": 1.2 * np.sqrt(avar)}


def test_short_tau_correction_adds_three_n2_vbar_over_tau2_and_keeps_the_interval_ratios() -> None:
    tau = np.array([0.01, 0.02, 0.04, 1.0])
    avar = np.array([1e-4 / tau, 4e-4 / tau])  # (k, n)
    n2, v = [1e-4, 4e-4], 2.5e-3
    c = _core.short_tau_correction(
        tau, avar, 0.9 * np.sqrt(avar), 1.2 * np.sqrt(avar), bridge_var_s=v, white_psd=n2,
        sampling="average", time_base="timestamps",
    )  # fmt: skip
    assert c is not None
    added = 3.0 * np.outer(1.0 / tau**2, n2) * v
    np.testing.assert_allclose(c["added"], added, rtol=1e-15)
    np.testing.assert_allclose(c["avar"], avar + added.T, rtol=1e-15)
    np.testing.assert_allclose(c["ci_low"], 0.9 * np.sqrt(avar + added.T), rtol=1e-14)
    np.testing.assert_allclose(c["ci_high"], 1.2 * np.sqrt(avar + added.T), rtol=1e-14)
    plain = _core.short_tau_correction(
        tau, avar, None, None, bridge_var_s=v, white_psd=n2, sampling="delta", time_base="timestamps"
    )
    assert plain is not None and "ci_low" not in plain
    np.testing.assert_array_equal(plain["avar"], c["avar"])


@pytest.mark.parametrize(
    ("sampling", "time_base", "v"),
    [("point", "timestamps", 1e-3), ("average", "index", 1e-3), ("average", "timestamps", 0.0)],
)
def test_short_tau_correction_does_not_apply(sampling: str, time_base: str, v: float) -> None:
    tau = np.array([0.01, 0.1])
    out = _core_result(tau, np.array([1e-4 / tau]))
    assert (
        _core.short_tau_correction(
            tau,
            out["avar"],
            None,
            None,
            bridge_var_s=v,
            white_psd=[1e-4],
            sampling=sampling,
            time_base=time_base,
        )
        is None
    )


def test_short_tau_correction_checks_shapes_and_names() -> None:
    tau = np.array([0.01, 0.1])
    avar = np.array([1e-4 / tau])
    kw = {"bridge_var_s": 1e-3, "sampling": "average", "time_base": "timestamps"}
    with pytest.raises(AllanError, match=r"`avar` must have shape \(2, 2\)"):
        _core.short_tau_correction(tau, avar, None, None, white_psd=[1e-4, 1e-4], **kw)
    with pytest.raises(AllanError, match="`sampling` must be 'average', 'point' or 'delta'"):
        _core.short_tau_correction(tau, avar, None, None, white_psd=[1e-4], **{**kw, "sampling": "x"})
