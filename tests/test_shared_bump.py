"""A vibration of the mount seen on every accelerometer axis (docs/theory.md §13.12): one
narrowband bump, strong on two axes and weak on the third — as the ADIS16405's ~9-10 Hz bump,
1.6-2.3x its background on accel x and y, 1.16-1.21x on z (1 Hz bands). On z alone the bump is
below the 1.3 rule the whole-spectrum search uses (§13.11); looked for where x and y hold it, it is
found (``Spectra.bumps``), the diagnosis is told of it and adds the resonance there. The null
case: the same record with no vibration on z shows no bump on z in 19 of 20 seeds.

Generators independent of the fit code: one realization of the frequency-domain resonance of
tests/test_diagnose.py, scaled per axis (a linear vibration projects on each axis by its
direction cosine), on the point-sampled Bartlett chain of tests/test_decimated.py, a new seed per
axis.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

import allanrs as ar
from allanrs.analysis.spectra import BUMP_MIN_RATIO, SHARED_MIN_RATIO, Spectra, spectra
from test_decimated import _adis_like
from test_diagnose import _resonance_numpy

FS = 100.0
N = 1_000_000  # 2.78 h, as the ADIS16405 records
F0, Q = 9.6, 8.0
AXES = ["accel_x", "accel_y", "accel_z"]
#: Half a log band (20 per decade): how well a band's centre locates a bump one or two bands wide.
HALF_BAND = 10.0**0.025 - 1
#: The vibration's rms on each axis (the chain's own rms is 0.01).
GAIN = {"accel_x": 7e-4, "accel_y": 6e-4, "accel_z": 3.0e-4}


def _triad(seed: int, z_gain: float) -> np.ndarray:
    bump = _resonance_numpy(N, 1.0, F0, Q, seed=900 + seed)
    gains = dict(GAIN, accel_z=z_gain)
    cols = [_adis_like(N, 0.01, 10 * seed + k) + gains[ax] * bump for k, ax in enumerate(AXES)]
    return np.column_stack(cols)


@pytest.mark.parametrize("seed", range(3))
def test_a_bump_on_x_and_y_is_found_on_z_where_z_alone_is_below_the_rule(seed: int) -> None:
    x = _triad(seed, GAIN["accel_z"])
    sp = spectra(x, FS, AXES, ["m/s^2"] * 3)
    got = sp.bumps()
    for ax in ("accel_x", "accel_y"):  # the whole-spectrum rule finds it on x and y
        (own,) = [b for b, seen in got[ax] if not seen]
        assert abs(own.freq_hz / F0 - 1) < HALF_BAND, got[ax]
    # z alone: nothing beyond the 1.3 rule; looked for at x's and y's bump: there
    assert not ar.spectrum.find_bumps(ar.psd(x[:, 2], FS), min_ratio=BUMP_MIN_RATIO)
    ((bump, seen),) = got["accel_z"]
    assert set(seen) == {"accel_x", "accel_y"}, got["accel_z"]
    assert abs(bump.freq_hz / F0 - 1) < HALF_BAND, bump
    assert SHARED_MIN_RATIO <= bump.peak_ratio < BUMP_MIN_RATIO, bump
    assert sp.peaks_hz()["accel_z"] == (bump.freq_hz,)
    assert "one vibration of the mount" in sp.shared_bump_summary()["accel_z"]


@pytest.mark.parametrize("seed", range(2))
def test_the_loop_adds_the_resonance_on_z_at_the_shared_bump(seed: int) -> None:
    x = _triad(seed, GAIN["accel_z"])
    sp = spectra(x, FS, AXES, ["m/s^2"] * 3)
    res = ar.adev(x[:, 2], FS, axes=["accel_z"], units=["m/s^2"])
    (a,) = ar.analysis.analyze_axes(res, peaks_hz=sp.peaks_hz(), lines_hz=sp.lines_left())
    assert "resonance" in a.added, a.summary()
    assert a.final_comparison.consistent, a.summary()
    m = a.final
    assert abs(m.params["resonance_frequency"] / F0 - 1) < 0.10, m
    # the vibration's rms on z: the curve locates a bump this weak only with its Q, which it
    # does not constrain (Q 10-200 over seeds 0-5; rms 0.77-1.11 of the truth, f0 within 8 %);
    # one f0 and Q for the three axes is not fitted (docs/theory.md §13.12)
    assert abs(m.params["resonance_sigma"] / GAIN["accel_z"] - 1) < 0.25, m
    # without the shared bump the loop is not told of any, and adds no resonance
    (b,) = ar.analysis.analyze_axes(res, peaks_hz={"accel_z": ()}, lines_hz=sp.lines_left())
    assert "resonance" not in b.added, b.summary()


def test_no_bump_on_z_without_a_vibration_there_in_19_of_20_seeds() -> None:
    phantoms = []
    for seed in range(20):
        sp = spectra(_triad(100 + seed, 0.0), FS, AXES, ["m/s^2"] * 3)
        got = sp.bumps()
        assert any(not seen for _, seen in got["accel_x"]), got  # the search did run on z
        if got["accel_z"]:
            found = [(round(b.freq_hz, 2), round(b.peak_ratio, 3)) for b, _ in got["accel_z"]]
            phantoms.append((seed, found))
    assert len(phantoms) <= 1, phantoms


def test_the_gyros_are_not_searched_from_each_other() -> None:
    # a gyro's bump is its own sensing element's: a bump on gyro x is not looked for on gyro y,
    # which holds the weak one the accelerometer test finds on accel z
    x = _triad(0, GAIN["accel_z"])
    sp = spectra(x[:, [0, 2]], FS, ["gyro_x", "gyro_y"], ["rad/s"] * 2)
    got = sp.bumps()
    assert got["gyro_x"] and not got["gyro_y"], got
    named = spectra(x[:, [0, 2]], FS, ["accel_x", "accel_z"], ["m/s^2"] * 2).bumps()
    assert named["accel_z"], named


def _flat_bands(fs: float, bumps: dict[str, dict[int, float]]) -> tuple[Spectra, np.ndarray]:
    """Log bands (20 per decade) of a flat spectrum with the ratios ``bumps[axis][band]``
    planted, as the Spectra of a record at ``fs`` (its density is what the bump search reads)."""
    freq = 0.01 * 10 ** (np.arange(200) / 20)
    freq = freq[freq < 0.95 * fs / 2]
    dens = np.ones((len(bumps), freq.size))
    for j, planted in enumerate(bumps.values()):
        for k, r in planted.items():
            dens[j, k] = r
    bands = {"freq": freq, "density": dens, "edf": np.full(freq.size, 1e5)}
    psd = SimpleNamespace(axes=tuple(bumps), fs=fs, resolution_hz=0.01)
    return Spectra(psd, bands), freq  # type: ignore[arg-type]


def test_a_shared_bump_names_the_axis_it_was_found_at_and_no_other() -> None:
    # accel_x: one band at 2× (a bump of its own); accel_y: 1.27× on that band and 1.2× on the
    # three above it, so its power-weighted centre lies above x's bump widened by a band (the
    # core keeps the run because its highest band is there); accel_z: a bump of its own at
    # ~5 Hz, far from both
    k = 66  # 0.01 · 10**(66/20) = 20 Hz
    sp, freq = _flat_bands(
        200.0,
        {
            "accel_x": {k: 2.0},
            "accel_y": {k: 1.27, k + 1: 1.2, k + 2: 1.2, k + 3: 1.2},
            "accel_z": {54: 2.0},
        },
    )
    got = sp.bumps()
    ((bump, seen),) = got["accel_y"]
    assert bump.freq_hz > freq[k] * 10**0.05, bump  # the centre is outside x's widened bump
    assert seen == ("accel_x",), got["accel_y"]
    assert got["accel_z"] and all(not s for _, s in got["accel_z"])  # z's own, not shared
    text = sp.shared_bump_summary()["accel_y"]
    want = f"where accel_x ({freq[k]:.3g} Hz) holds a bump: one vibration of the mount"
    assert want in text and "?" not in text and "accel_z" not in text, text
    assert f"({freq[k]:.3g}–{freq[k + 3]:.3g} Hz, 1.27× its background)" in text, text


def test_the_shared_bumps_of_a_real_ulog_name_the_axes_holding_them(capsys, tmp_path) -> None:
    from conftest import cli_run, shared_path

    path = shared_path("data", "pyulog", "sample.ulg")
    rc, out, _ = cli_run(
        capsys, "analyze", str(path), "--still", "auto", "--out", str(tmp_path), "--no-plot", "-q"
    )
    assert rc == 0, out
    bumps = [x for x in out.splitlines() if x.startswith("bump ")]
    assert bumps and not any("?" in x for x in bumps), bumps
    # accel_y and accel_z at 24 Hz, reaching down to accel_x's bump at 20.5 Hz
    assert any(
        x.startswith("bump accel_y:") and "where accel_x (20.5 Hz) holds a bump" in x for x in bumps
    ), bumps
    print(bumps)
