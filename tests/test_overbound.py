"""The overbound (docs/theory.md §17.1): the white + random-walk model above the measured upper
confidence bound at every usable τ, on recordings with effects the two-term model cannot
represent, and close to the best fit where it can.

The recordings come from the generators below (numpy only, not allanrs.simulate); the upper
bounds the tests check against are computed here with scipy's χ² quantile.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.stats import chi2

import allanrs as ar
from allanrs.model.overbound import MIN_EDF
from conftest import adis_path, cli_run, shared_path

FS = 50.0
N_WHITE, K_RRW = 2e-3, 2e-5  # rad/s/√Hz, rad/s²/√Hz


def white_rrw(n: int, rng: np.random.Generator, k: float = K_RRW) -> np.ndarray:
    """White noise of density N_WHITE plus a random walk of density k, sampled at FS."""
    w = N_WHITE * math.sqrt(FS) * rng.standard_normal(n)
    walk = np.cumsum(k / math.sqrt(FS) * rng.standard_normal(n))
    return w + walk


def flicker(n: int, b: float, rng: np.random.Generator) -> np.ndarray:
    """Flicker noise S(f) = b²/(2πf): white filtered by Kasdin & Walter's (1 − z⁻¹)^(−1/2)."""
    m = 1 << (2 * n - 1).bit_length()
    h = np.r_[1.0, np.cumprod((np.arange(1, n) - 0.5) / np.arange(1, n))]
    w = b * rng.standard_normal(n)
    return np.fft.irfft(np.fft.rfft(w, m) * np.fft.rfft(h, m), m)[:n]


def gauss_markov(n: int, sigma: float, tc: float, rng: np.random.Generator) -> np.ndarray:
    """First-order Markov process of stationary σ and correlation time tc (exact AR(1))."""
    a = math.exp(-1.0 / (FS * tc))
    e = sigma * math.sqrt(1 - a * a) * rng.standard_normal(n)
    x = np.empty(n)
    x[0] = sigma * rng.standard_normal()
    for i in range(1, n):  # n ≤ 4e5: a plain loop is fast enough
        x[i] = a * x[i - 1] + e[i]
    return x


HIDDEN = {
    "flicker": lambda n, rng: flicker(n, 3e-4, rng),
    "gauss_markov": lambda n, rng: gauss_markov(n, 4e-4, 30.0, rng),
    "sinusoid": lambda n, rng: 5e-4 * np.sin(2 * np.pi * 0.02 * np.arange(n) / FS + 0.3),
    "ramp": lambda n, rng: 1.5e-6 * np.arange(n) / FS,
}


def upper_bound(res: ar.AllanResult, confidence: float) -> tuple[np.ndarray, np.ndarray]:
    """(τ, upper AVAR) of the usable points: avar·ν/χ²_ν((1−c)/2) where ν ≥ MIN_EDF."""
    edf = np.asarray(res.edf)
    ok = np.isfinite(edf) & (edf >= MIN_EDF)
    return res.tau[ok], res.avar[ok] * edf[ok] / chi2.ppf((1 - confidence) / 2, edf[ok])


def recording(effect: str, seed: int, hours: float = 2.0) -> ar.AllanResult:
    rng = np.random.default_rng(seed)
    n = int(hours * 3600 * FS)
    x = white_rrw(n, rng) + HIDDEN[effect](n, rng)
    return ar.adev(x, FS, taus="log", n_taus=60, units=["rad/s"], axes=["gyro_x"])


@pytest.mark.parametrize("effect", sorted(HIDDEN))
def test_the_overbound_covers_the_upper_bound_with_a_hidden_effect(effect):
    res = recording(effect, seed=7)
    best = ar.fit(res, terms=["white", "rrw"])  # the two-term model that misses the effect
    ob = ar.model.overbound(res, 0.95, models=best)
    tau, upper = upper_bound(res, 0.95)
    model = ob.N**2 / tau + ob.K**2 * tau / 3
    assert np.all(model >= upper * (1 - 1e-9)), (effect, float(np.min(model / upper)))
    assert ob.n_tau == tau.size
    # it is the smallest: it meets the bound where it binds, and shrinking it fails
    ratio = model / upper
    assert float(np.min(ratio)) == pytest.approx(1.0, abs=1e-7)
    for tb in ob.binding_tau:
        assert ratio[np.argmin(np.abs(tau - tb))] == pytest.approx(1.0, abs=1e-7)
    for n, k in ((0.99 * ob.N, ob.K), (ob.N, 0.99 * ob.K)):
        if n > 0 and k > 0:
            assert np.any(n**2 / tau + k**2 * tau / 3 < upper)
    # the best fit itself lies below the bound somewhere: the effect needed the inflation
    fit_model = best.avar(tau)
    assert np.any(fit_model < upper), effect


def test_the_binding_effect_is_named_from_the_diagnosed_model():
    res = recording("flicker", seed=3)
    model = ar.fit(res, terms=["white", "flicker", "rrw"])
    ob = ar.model.overbound(res, models=model)
    assert "flicker" in ob.binding_effect, ob.describe()
    assert ob.best_fit == "white+flicker+rrw"
    # a ramp binds at the longest usable τ
    res = recording("ramp", seed=4)
    model = ar.fit(res, terms=["white", "rrw", "ramp"])
    ob = ar.model.overbound(res, models=model)
    tau, _ = upper_bound(res, 0.95)
    assert max(ob.binding_tau) == pytest.approx(tau[-1])
    assert ob.binding_effect[int(np.argmax(ob.binding_tau))] == "ramp", ob.describe()


def test_the_vertex_is_optimal_against_a_brute_force_grid():
    res = recording("gauss_markov", seed=11, hours=1.0)
    ob = ar.model.overbound(res)  # default best fit: white + rrw
    tau, upper = upper_bound(res, 0.95)
    a0, b0 = ob.N_fit**2, ob.K_fit**2
    best = ob.N**2 / a0 + ob.K**2 / b0
    grid = np.geomspace(0.05, 20.0, 500)
    a = ob.N**2 * grid[:, None]
    b = ob.K**2 * grid[None, :]
    # feasible: above every upper bound and at or above the best fit in each value
    feasible = np.all(a[..., None] / tau + b[..., None] * tau / 3 >= upper, axis=-1) & (a >= a0) & (b >= b0)
    assert feasible.any()
    assert ob.N >= ob.N_fit and ob.K >= ob.K_fit, ob.describe()
    assert float(np.min((a / a0 + b / b0)[feasible])) >= best * (1 - 1e-9)


@pytest.mark.parametrize("seed", [1, 2, 3, 4, 5])
def test_within_twice_the_best_fit_when_white_and_rrw_are_the_truth(seed):
    rng = np.random.default_rng(100 + seed)
    x = white_rrw(int(4 * 3600 * FS), rng)
    res = ar.adev(x, FS, taus="log", n_taus=60, units=["rad/s"])
    ob = ar.model.overbound(res, 0.95)
    assert 1.0 <= ob.N_factor <= 2.0, ob.describe()
    assert 1.0 <= ob.K_factor <= 2.0, ob.describe()


def test_multi_axis_set_and_kalibr_fields():
    rng = np.random.default_rng(5)
    n = int(3600 * FS)
    gyro = np.column_stack([white_rrw(n, rng) for _ in range(3)])
    accel = 10 * np.column_stack([white_rrw(n, rng) for _ in range(3)])
    res = ar.adev(np.column_stack([gyro, accel]), FS, n_taus=40)
    obs = ar.model.overbound(res)
    assert isinstance(obs, ar.model.OverboundSet) and len(obs) == 6
    k = obs.kalibr()
    assert list(k) == list(ar.model.kalibr.FIELDS)
    assert k["gyroscope_noise_density"] == max(obs.axis(f"gyro_{c}").N for c in "xyz")
    assert k["accelerometer_random_walk"] == max(obs.axis(f"accel_{c}").K for c in "xyz")
    d = obs.to_dict()
    assert d["units"]["gyroscope_random_walk"] == "rad/s^2/sqrt(Hz)"
    assert set(d["axes"]) == set(res.axes)


def test_bad_inputs_are_one_line_errors():
    res = recording("sinusoid", seed=1, hours=0.5)
    with pytest.raises(ar.AllanError, match="confidence"):
        ar.model.overbound(res, 1.5)
    with pytest.raises(ar.AllanError, match="no usable point"):
        ar.model.overbound(res, min_edf=1e12)
    bare = ar.AllanResult.from_arrays(res.tau, res.adev, fs=FS)
    with pytest.raises(ar.AllanError, match="EDF"):
        ar.model.overbound(bare)


def test_a_random_walk_no_tau_forces_stays_at_the_best_fit():
    # 2 min of white + random walk: the random-walk slope starts at 3N²/K² = 3e4 s, far beyond
    # the record, so no τ forces K; the overbound keeps the best fit's K instead of 0.
    rng = np.random.default_rng(11)
    res = ar.adev(white_rrw(int(120 * FS), rng), FS, taus="log", n_taus=40, units=["rad/s"])
    ob = ar.model.overbound(res, 0.95)
    assert ob.K_fit > 0 and ob.K == pytest.approx(ob.K_fit, rel=1e-12), ob.describe()
    assert ob.K_at_fit and not ob.N_at_fit and ob.N > ob.N_fit, ob.describe()
    assert "K at the best fit" in ob.describe()
    # N alone (with K_fit's share) still covers every usable upper bound
    tau, u = upper_bound(res, 0.95)
    assert np.all(ob.N**2 / tau + ob.K**2 * tau / 3 >= u * (1 - 1e-9))


def _assert_no_zero_random_walk(out, capsys_out: str) -> None:
    """result.json's overbound has K ≥ K_fit > 0 and N ≥ N_fit on every axis, and the filter
    files carry no random walk of 0."""
    import json

    yaml = pytest.importorskip("yaml", reason="PyYAML (the test extra) reads the Kalibr files")
    doc = json.loads((out / "result.json").read_text())
    axes = doc["overbound"]["axes"]
    assert len(axes) == 6
    for name, o in axes.items():
        assert o["K_fit"] > 0 and o["K"] >= o["K_fit"] * (1 - 1e-12), (name, o)
        assert o["N"] >= o["N_fit"] * (1 - 1e-12), (name, o)
    for f in ("imu_overbound.yaml", "kalibr_imu_chain.yaml"):
        text = (out / f).read_text()
        y = yaml.safe_load(text.replace("%YAML:1.0", ""))
        node = y.get("imu0", y)
        for key in ("gyroscope_random_walk", "accelerometer_random_walk"):
            assert node[key] > 0, (f, key, node)
    # PX4's parameter lines: vehicle, component, name, value, type
    walks = {
        f[2]: float(f[3])
        for f in (ln.split() for ln in (out / "px4_ekf2.params").read_text().splitlines())
        if len(f) == 5 and f[2].endswith("_B_NOISE")
    }
    assert set(walks) == {"EKF2_GYR_B_NOISE", "EKF2_ACC_B_NOISE"} and min(walks.values()) > 0, walks
    vins = dict(
        ln.split(":")[:2]
        for ln in (out / "vins_imu.yaml").read_text().splitlines()
        if ln[:6] in ("gyr_w:", "acc_w:")
    )
    assert len(vins) == 2 and min(float(v) for v in vins.values()) > 0, vins
    assert "overbound" in capsys_out


def test_the_ulog_sample_carries_no_zero_random_walk(tmp_path, capsys):
    path = shared_path("data", "pyulog", "sample_log_small.ulg")
    rc, out, err = cli_run(
        capsys, "analyze", str(path), "--format", "all", "--no-plot", "--out", str(tmp_path)
    )
    assert rc == 0, err
    _assert_no_zero_random_walk(tmp_path, out)


def test_a_five_minute_adis_segment_carries_no_zero_random_walk(tmp_path, capsys):
    # rows 600000–630000 of ADIS16405 imu2 (gyro deg/s, accel g) in SI units, 5 min at 100 Hz
    x = np.loadtxt(adis_path(2), delimiter=",", skiprows=1 + 600000, max_rows=30000)
    x[:, :3] *= math.pi / 180.0
    x[:, 3:] *= 9.80665
    np.save(tmp_path / "seg.npy", x)
    rc, out, err = cli_run(
        capsys,
        "analyze",
        str(tmp_path / "seg.npy"),
        "--fs",
        "100",
        "--format",
        "all",
        "--no-plot",
        "--out",
        str(tmp_path / "out"),
    )
    assert rc == 0, err
    _assert_no_zero_random_walk(tmp_path / "out", out)
