"""Diagnosis: compare, suggest, add — hidden-effect suite, null case, band-limited white, bad input.

Every truth comes from the simulation parameters (exact generators, docs/theory.md §8.1) or from an
independent numpy generator (band-limited white), never from the code under test.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import allanrs as ar
from allanrs import AllanError

FS, DURATION = 100.0, 3600.0
BASE_TRUTH = {"white": 1e-3, "flicker": 5e-5, "rrw": 1e-5}
# Hidden effects, each clearly visible over about an octave or more of τ for 1 h at 100 Hz.
HIDDEN = {
    "quantization": {"quantization": 1e-4},
    "white": {"white": 1e-3},
    "flicker": {"flicker": 2e-4},
    "rrw": {"rrw": 3e-5},
    "ramp": {"ramp": 5e-6},
    "sinusoid": {"sinusoid_amplitude": 2e-3, "sinusoid_frequency": 0.5},
    "gauss_markov": {"gauss_markov_sigma": 5e-4, "gauss_markov_tau": 20.0},
}
SEEDS = range(5)
# ~140 parameter checks over the suite (7 effects x 5 seeds x ~4 parameters): a 1 % family-wise
# bound for Gaussian errors is 3.97 sigma per check (3 sigma alone would fail ~1 check in 3 runs
# even with perfect uncertainties).
COVER_SIGMAS = 4.0


def _case(hidden: str | None, seed: int):
    truth = dict(BASE_TRUTH)
    base_terms = ["white", "flicker", "rrw"]
    if hidden is not None:
        truth.update(HIDDEN[hidden])
        if hidden in base_terms:
            base_terms.remove(hidden)
    x = ar.simulate(truth, fs=FS, duration=DURATION, seed=seed)
    res = ar.adev(x, FS, taus="log", n_taus=40)
    return truth, res, ar.fit(res, terms=base_terms)


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("hidden", list(HIDDEN))
def test_hidden_effect_is_named_first_and_the_refit_covers_truth(hidden: str, seed: int) -> None:
    truth, res, base = _case(hidden, seed)
    # The simulated quantization is white noise on the integrated output (docs/theory.md §8.1):
    # these samples are an integrated output's, the only kind where quantization is a candidate.
    sug = base.compare(res).suggest(increments=hidden == "quantization")
    assert sug.candidates[0].name == hidden, sug
    assert sug.verdict == "missing", sug
    better = base.add(hidden).fit(res)
    after = better.compare(res)
    assert after.consistent, after
    assert after.stats["chi2_eff"] < sug.base.stats["chi2_eff"]
    for key, value in better.params.items():
        z = abs(value - truth[key]) / better.sigmas[key]
        assert z < COVER_SIGMAS, (
            f"{key}: fitted {value:.4g} ± {better.sigmas[key]:.2g}, truth {truth[key]:.4g}"
        )


def test_quantization_is_never_proposed_for_rate_samples() -> None:
    # The same τ⁻² excess on samples declared as a rate output: quantization is not a candidate
    # (a rate output's rounding is white noise on the rate); a phase (angle) result allows it.
    _truth, res, base = _case("quantization", 0)
    names = [c.name for c in base.compare(res).suggest().candidates]
    assert "quantization" not in names and names, names
    assert "quantization" in [c.name for c in base.compare(res).suggest(increments=True).candidates]
    phase = np.cumsum(ar.simulate({"white": 1e-3, "rrw": 1e-5}, fs=FS, duration=600.0, seed=3)) / FS
    pres = ar.adev(phase, FS, kind="phase", taus="log", n_taus=30)
    pnames = [c.name for c in ar.fit(pres, terms=["white", "rrw"]).compare(pres).suggest().candidates]
    assert "quantization" in pnames, pnames


def test_null_case_invents_an_effect_in_at_most_10_percent_of_seeds() -> None:
    seeds = range(100, 120)
    invented = []
    for s in seeds:
        _truth, res, base = _case(None, s)
        if base.compare(res).suggest().verdict != "nothing_missing":
            invented.append(s)
    assert len(invented) <= 0.10 * len(seeds), invented


def test_residuals_under_the_true_model_are_standard() -> None:
    # With the simulation's own parameters (not fitted) each residual is (ln σ̂² − E)/√V of a χ² law:
    # mean 0 and standard deviation 1 at every τ. 40 seeds: the standard error of a per-τ mean is
    # 0.16 (0.6 is ~4 of them); the pooled sd over ~1500 correlated values is within a few %.
    rows = []
    for seed in range(200, 240):
        x = ar.simulate(BASE_TRUTH, fs=FS, duration=DURATION, seed=seed)
        res = ar.adev(x, FS, taus="log", n_taus=40)
        rows.append(ar.NoiseModel.from_params(BASE_TRUTH).compare(res).residual)
    r = np.array(rows)
    used = np.isfinite(r).all(axis=0)
    assert used.sum() >= 35
    assert np.abs(r[:, used].mean(axis=0)).max() < 0.6
    assert 0.9 < r[:, used].std() < 1.1


def test_ramp_example_repr_and_dict() -> None:
    x = ar.simulate({"white": 1e-3, "rrw": 1e-6, "ramp": 3e-6}, fs=FS, duration=DURATION, seed=2)
    res = ar.adev(x, FS, taus="log", n_taus=40)
    model = ar.fit(res, terms=["white", "rrw"])
    cmp = model.compare(res)
    assert not cmp.consistent
    # The model lacks a +1 slope: it lies above the data near the white/rrw minimum and below at long τ.
    assert any(r.sign > 0 and r.tau_hi > 300 for r in cmp.ranges)
    sug = cmp.suggest()
    assert sug.best is not None and sug.best.name == "ramp"
    assert "temperature" in sug.best.meaning and "missing: ramp" in sug.message
    lo, hi = sug.best.explains
    assert lo > 10 and hi > 300
    text = repr(sug)
    assert "rank candidate" in text and "decimated_white" in text  # the refinement of white
    assert "τ from [s]" in repr(cmp)
    d = json.loads(json.dumps(sug.to_dict()))
    assert d["verdict"] == "missing" and d["candidates"][0]["name"] == "ramp"
    assert json.loads(json.dumps(cmp.to_dict()))["consistent"] is False


def test_indistinguishable_candidates_are_named_as_alternatives() -> None:
    # Seed 6 is the one seed of 0-9 where a hidden flicker is outranked: its excess spans about one
    # octave, which a sinusoid and a Gauss-Markov term fit as well. The suggestion must say so.
    _truth, res, base = _case("flicker", 6)
    sug = base.compare(res).suggest()
    assert sug.candidates[0].name != "flicker"
    assert "flicker" in sug.alternatives
    assert any("cannot tell them apart" in h for h in sug.hints)
    assert "flicker" in sug.to_dict()["alternatives"]


def test_nothing_missing_is_said_plainly() -> None:
    _truth, res, base = _case(None, 7)
    sug = base.compare(res).suggest()
    assert sug.verdict == "nothing_missing" and sug.best is None
    assert sug.message.startswith("nothing significant is missing")


def _band_limited_white(n_out: int, fc_hz: float, n_density: float, k_rrw: float, seed: int) -> np.ndarray:
    """White noise low-passed by a first-order IIR at 20x the output rate, then averaged 20:1 to 100 Hz
    (as a MEMS IMU's internal filter and decimator do), plus an independent rate random walk."""
    rng = np.random.default_rng(seed)
    over = 20
    f_in = FS * over
    x = rng.standard_normal(n_out * over) * n_density * math.sqrt(f_in)
    a = math.exp(-2 * math.pi * fc_hz / f_in)
    from scipy.signal import lfilter

    y = lfilter([1 - a], [1, -a], x)
    y = y.reshape(n_out, over).mean(axis=1)
    walk = np.cumsum(rng.standard_normal(n_out)) * k_rrw * math.sqrt(1 / FS)
    return y + walk


@pytest.mark.parametrize("seed", range(5))
def test_band_limited_white_refinement_reports_the_corner(seed: int) -> None:
    fc = 5.0
    x = _band_limited_white(int(FS * DURATION), fc, 1e-3, 1e-5, seed=seed)
    res = ar.adev(x, FS, taus="log", n_taus=40)
    model = ar.fit(res, terms=["white", "rrw"])
    cmp = model.compare(res)
    assert any(r.sign < 0 and r.tau_lo == res.tau[0] for r in cmp.significant_ranges), cmp
    sug = cmp.suggest()
    assert sug.verdict in ("missing", "partly_explained"), sug
    refine = next(c for c in sug if c.name == "band_limited_white")
    assert refine.change == "refine" and refine.significant
    # The best candidate is the refinement, or white + a short-Tc Gauss-Markov (the same filter with a
    # small unfiltered white floor); either way it is described as the sensor's low-pass filter.
    best = sug.candidates[0]
    assert best.name in ("band_limited_white", "gauss_markov") and "low-pass" in best.meaning, sug
    for cand in (refine, best):
        got, sigma = ar.diagnose.corner_frequency(cand.model)
        assert abs(got - fc) < 3 * sigma, (cand.name, got, sigma)
        assert "corner" in cand.meaning


def test_excess_only_at_the_smallest_tau_hints_at_timestamps() -> None:
    x = ar.simulate({**BASE_TRUTH, "quantization": 1e-5}, fs=FS, duration=DURATION, seed=4)
    res = ar.adev(x, FS, taus="log", n_taus=40)
    sug = ar.fit(res, terms=["white", "flicker", "rrw"]).compare(res).suggest()
    assert any("timestamps" in h for h in sug.hints), sug


def test_plot_compare_renders_png(tmp_path) -> None:
    x = ar.simulate({"white": 1e-3, "rrw": 1e-6, "ramp": 3e-6}, fs=FS, duration=600.0, seed=2)
    res = ar.adev(x, FS, taus="log", n_taus=30)
    m = ar.fit(res, terms=["white", "rrw"])
    path = tmp_path / "cmp.png"
    fig = ar.plot.compare(res, [m, m.add("ramp").fit(res)], path=str(path))
    assert len(fig.axes) == 2
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 10_000


def _six_axis():
    x = ar.simulate({"white": 1e-3, "rrw": 1e-5}, fs=FS, duration=600.0, seed=1, axes=6)
    return ar.adev(x, FS, taus="log", n_taus=30)


@pytest.mark.parametrize(
    ("action", "fragment"),
    [
        (lambda m, r: m.add("white"), "already in the model"),
        (lambda m, r: m.add("pink"), "must name terms among"),
        (lambda m, r: m.compare(_six_axis()), "has axes"),
        (
            lambda m, r: ar.NoiseModel.from_params({"white": 1e-3}, axis="x", unit="m/s^2").compare(
                ar.AllanResult.from_arrays(r.tau, r.adev, r.n_pairs, FS, units=["rad/s"])
            ),
            "in 'rad/s' but the model is in 'm/s^2'",
        ),
        (lambda m, r: m.compare(ar.AllanResult.from_arrays(r.tau, r.adev)), "record length"),
        (lambda m, r: ar.NoiseModel(["white"]).compare(r), "no parameters yet"),
        (lambda m, r: m.compare(r, tau_range=(0.01, 0.015)), "too few usable points"),
        (lambda m, r: m.compare(r, tau_range=(0.01, 0.1)).suggest(), "octave(s) of usable τ"),
        (lambda m, r: m.compare(r, tau_range=(1.0, 0.1)), "tau_range"),
        (lambda m, r: ar.plot.compare(r, []), "at least one NoiseModel"),
    ],
)
def test_bad_input_gives_clear_errors(action, fragment: str) -> None:
    x = ar.simulate({"white": 1e-3, "rrw": 1e-5}, fs=FS, duration=600.0, seed=1)
    res = ar.adev(x, FS, taus="log", n_taus=30)
    model = ar.fit(res, terms=["white", "rrw"])
    with pytest.raises(AllanError, match=_escape(fragment)):
        action(model, res)


def _escape(s: str) -> str:
    import re

    return re.escape(s)


def test_each_axis_model_of_a_set_compares_with_its_axis_of_a_multi_axis_result() -> None:
    res = _six_axis()
    models = ar.fit(res, terms=["white", "rrw"])
    comparisons = [m.compare(res) for m in models]
    assert [c.result.axes[0] for c in comparisons] == list(res.axes)
    assert [c.result.units[0] for c in comparisons] == list(res.units)
    assert all(c.consistent for c in comparisons)


def test_filter_region_only_cuts_a_rising_start_at_the_sample_rate():
    """A curve rising at its first τ is cut 4x past its first maximum; nothing else is cut."""
    tau = np.geomspace(0.0025, 100.0, 40)
    rising = np.where(tau < 0.04, 1e-3 * tau / 0.04, 1e-3 * np.sqrt(0.04 / tau))
    falling = 1e-3 / np.sqrt(tau)
    fr = ar.diagnose.filter_region
    assert fr(ar.AllanResult.from_arrays(tau, rising, fs=400.0)) == 4 * tau[tau < 0.04][-1]
    assert fr(ar.AllanResult.from_arrays(tau, falling, fs=400.0)) == tau[0]
    assert fr(ar.AllanResult.from_arrays(tau, rising)) == tau[0]  # rate unknown
    assert fr(ar.AllanResult.from_arrays(tau, rising, fs=4000.0)) == tau[0]  # starts at m = 10
    assert fr(ar.AllanResult.from_arrays(tau, np.sqrt(tau), fs=400.0)) == tau[0]  # never falls


def test_analysis_fits_past_a_filter_and_says_so():
    """White + rrw seen through a rising start: the loop fits from the cut and reports it."""
    fs, n = 400.0, 400 * 7200
    tau = np.geomspace(1 / fs, 1800.0, 60)
    truth = ar.NoiseModel.from_params({"white": 1e-3, "rrw": 1e-5})
    adev = np.where(tau < 0.04, truth.adev(np.array([0.04]))[0] * tau / 0.04, truth.adev(tau))
    m = np.rint(tau * fs)
    res = ar.AllanResult.from_arrays(tau, adev, n_pairs=n - 2 * m + 1, fs=fs, units=["rad/s"])
    from allanrs.analysis import analyze_axes

    (a,) = analyze_axes(res, terms=["white", "rrw"])
    assert a.tau_range is not None and 0.1 < a.tau_range[0] < 0.2
    assert "fitted from τ" in a.summary()
    assert a.final.params["white"] == pytest.approx(1e-3, rel=1e-3)
    assert a.to_dict()["tau_range"][0] == a.tau_range[0]


def test_a_vibration_line_at_the_shortest_tau_is_diagnosed_not_cut():
    """A sinusoid dominating the first τ also makes the ADEV rise there: it is found, not cut away."""
    from allanrs.analysis import analyze_axes

    truth = {"white": 1e-4, "sinusoid": (1e-2, 20.0)}
    x = ar.simulate(truth, fs=100.0, duration=3600.0, seed=3)
    res = ar.adev(x, 100.0, units=["rad/s"])
    assert res.adev[1] > res.adev[0] and ar.diagnose.filter_region(res) > res.tau[0]
    (a,) = analyze_axes(res, terms=["white", "flicker", "rrw"])
    assert a.tau_range is None
    assert "sinusoid" in a.added and a.final_comparison.consistent, a.summary()
    assert a.final.params["sinusoid_frequency"] == pytest.approx(20.0, rel=1e-3)


def test_cli_adds_quantization_only_with_increments(tmp_path, capsys) -> None:
    from conftest import cli_run

    x = ar.simulate({**BASE_TRUTH, **HIDDEN["quantization"]}, fs=FS, duration=DURATION, seed=2, axes=6)
    x[:, 5] += 9.80665  # a still accelerometer reads gravity
    np.save(tmp_path / "q.npy", x)
    added = {}
    for flag in ([], ["--increments"]):
        out = tmp_path / ("incr" if flag else "rate")
        rc, _out, err = cli_run(
            capsys, "analyze", str(tmp_path / "q.npy"), "--fs", "100", "--out", str(out), "-q", *flag
        )
        assert rc == 0, err
        doc = json.loads((out / "result.json").read_text())
        added[bool(flag)] = [a["added"] for a in doc["comparison"]]
    assert all("quantization" not in a for a in added[False]), added
    assert all("quantization" in a for a in added[True]), added


def _resonance_numpy(n_out: int, sigma: float, f0: float, q: float, seed: int) -> np.ndarray:
    """Independent generator of the resonance x'' + (ω0/Q)x' + ω0²x = w: Gaussian noise shaped in the
    frequency domain by √S(f) of the one-sided PSD S(f) = (4σ²ω0³/Q)/((ω0² − ω²)² + (ω0ω/Q)²) (circulant
    synthesis; the record is ≫ the envelope time 2Q/ω0), at 10x the output rate, averaged 10:1 to 100 Hz
    (interval averages, as the IMU outputs them)."""
    rng = np.random.default_rng(seed)
    over = 10
    n = n_out * over
    f_in = FS * over
    f = np.fft.rfftfreq(n, 1.0 / f_in)
    w0, w = 2 * math.pi * f0, 2 * math.pi * f
    s = 4 * sigma**2 * w0**3 / q / ((w0**2 - w**2) ** 2 + (w0 * w / q) ** 2)
    # x_k = 2 Re Σ_j a_j e^{2πi jk/n}: each a_j with real and imaginary parts of variance S(f_j) Δf / 4
    # gives the band [f_j, f_j + Δf] its power S Δf (one-sided S).
    df = f_in / n
    spec = (rng.standard_normal(f.size) + 1j * rng.standard_normal(f.size)) * np.sqrt(s * df / 4)
    spec[0] = 0.0
    x = np.fft.irfft(spec, n) * n
    return x.reshape(n_out, over).mean(axis=1)


# A resonance carrying about a quarter of the variance (the ADIS16405 gyro z bump carries a third).
RESONANCE_TRUTH = {"resonance_sigma": 6e-3, "resonance_frequency": 6.0, "resonance_q": 6.0}


def test_numpy_resonance_generator_has_the_variance_it_is_built_for() -> None:
    # The 10:1 average lowers the variance of σ² = 9e-6 only slightly at f0 = 6 Hz (sinc² of 0.06
    # cycles, ~1 %); 1 h holds ~4000 envelope times 2Q/ω0, so the sample variance is within ~3 %.
    x = _resonance_numpy(360_000, 3e-3, 6.0, 6.0, seed=9)
    assert abs(x.var() / 9e-6 - 1) < 0.05


@pytest.mark.parametrize("seed", SEEDS)
def test_hidden_resonance_is_named_first_and_recovered(seed: int) -> None:
    n = int(FS * DURATION)
    x = ar.simulate(BASE_TRUTH, fs=FS, duration=DURATION, seed=seed)
    x = x + _resonance_numpy(n, 6e-3, 6.0, 6.0, seed=1000 + seed)
    res = ar.adev(x, FS, taus="log", n_taus=40)
    base = ar.fit(res, terms=["white", "flicker", "rrw"])
    assert "resonance" not in [c.name for c in base.compare(res).suggest().candidates]  # no peak given
    bumps = ar.spectrum.find_bumps(ar.psd(x, FS))
    assert len(bumps) == 1 and abs(bumps[0].freq_hz / 6.0 - 1) < 0.05, bumps
    sug = base.compare(res).suggest(peaks_hz=[bumps[0].freq_hz])
    assert sug.candidates[0].name == "resonance", sug
    assert sug.candidates[0].name != "sinusoid"
    assert sug.verdict == "missing", sug
    assert "mechanical resonance" in sug.candidates[0].meaning
    better = base.add("resonance").fit(res)
    after = better.compare(res)
    assert after.consistent, after
    for key, truth in RESONANCE_TRUTH.items():
        got = better.params[key]
        assert abs(got / truth - 1) < 0.10, f"seed {seed} {key}: {got:.4g} vs {truth:.4g}"
        z = abs(got - truth) / better.sigmas[key]
        assert z < COVER_SIGMAS, f"seed {seed} {key}: {got:.4g} ± {better.sigmas[key]:.2g}, truth {truth:.4g}"


@pytest.mark.parametrize("seed", range(3))
def test_a_line_stays_a_sinusoid_not_a_resonance(seed: int) -> None:
    truth, res, base = _case("sinusoid", seed)
    # The spectrum calls it a line, not a bump: no resonance is proposed from it.
    x = ar.simulate(truth, fs=FS, duration=DURATION, seed=seed)
    psd = ar.psd(x, FS)
    lines = ar.spectrum.find_lines(x, FS, psd)
    assert any(ln.is_line for ln in lines) and not ar.spectrum.find_bumps(psd, 0, lines)
    # Even told of a peak there, the diagnosis prefers the sinusoid.
    sug = base.compare(res).suggest(peaks_hz=[truth["sinusoid_frequency"]])
    assert sug.candidates[0].name == "sinusoid", sug
    names = [c.name for c in sug.candidates]
    assert names.index("resonance") > 0
