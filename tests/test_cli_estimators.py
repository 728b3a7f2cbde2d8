"""``allanrs-cli analyze --estimator``: the family's curves in allan.csv, result.json and allan.png
equal ``allanrs.adev(estimator=...)`` on the same samples, and allantools; bad names are usage errors."""

from __future__ import annotations

import json
import re
from pathlib import Path

import allantools
import numpy as np
import pytest
from numpy.testing import assert_allclose

import allanrs as ar
import mcap_fixtures as mf
from conftest import cli_run

FS = 100.0
NAMES = ("oadev", "hdev", "mdev", "totdev", "htotdev", "theo1")


@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, np.ndarray]:
    rng = np.random.default_rng(12)
    x = 0.01 * rng.standard_normal((3000, 6))
    x[:, 5] += 9.80665
    path = tmp_path_factory.mktemp("est") / "still.npy"
    np.save(path, x)
    return path, x


@pytest.fixture(scope="module")
def analysed(recording, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, np.ndarray, dict]:
    path, x = recording
    out = tmp_path_factory.mktemp("out")
    from allanrs import cli

    rc = cli.main(
        [
            "analyze",
            str(path),
            "--fs",
            str(FS),
            "--out",
            str(out),
            "-q",
            "--taus",
            "octave",
            "--trim",
            "none",
            "--estimator",
            ",".join(NAMES),
        ]
    )
    assert rc in (0, 1)
    return out, x, json.loads((out / "result.json").read_text())


def test_result_json_equals_the_library(analysed) -> None:
    _out, x, doc = analysed
    assert list(doc["estimators"]) == list(NAMES)
    assert doc["estimators_source"]["n_samples"] == x.shape[0]
    for name in NAMES:
        est = "overlapping" if name == "oadev" else name
        res = ar.adev(x, FS, taus="octave", estimator=est)
        for j, axis in enumerate(res.axes):
            block = doc["estimators"][name][axis]
            assert_allclose(block["tau"], res.tau, rtol=1e-15)
            assert_allclose(block["dev"], res.adev_2d[:, j], rtol=1e-12)
            assert_allclose(block["lo"], res.ci_low_2d[:, j], rtol=1e-12)
            assert_allclose(block["hi"], res.ci_high_2d[:, j], rtol=1e-12)
            assert_allclose(block["edf"], res.edf_2d[:, j], rtol=1e-12)
    # the main curve is the OADEV
    assert_allclose(doc["estimators"]["oadev"]["gyro_x"]["dev"], doc["adev"]["adev"]["gyro_x"], rtol=1e-12)


@pytest.mark.parametrize("name", ["hdev", "mdev", "totdev", "htotdev", "theo1"])
def test_result_json_equals_allantools(analysed, name) -> None:
    _out, x, doc = analysed
    block = doc["estimators"][name]["gyro_y"]
    tau = np.asarray(block["tau"])
    at_tau = tau / 0.75 if name == "theo1" else tau  # allantools' theo1 is indexed by m τ0
    fn = getattr(allantools, name)
    t, d, _, _ = fn(x[:, 1], rate=FS, data_type="freq", taus=at_tau)
    assert_allclose(t, at_tau, rtol=1e-12)
    # theo1: white noise, identified white FM, Howe's factor 1
    assert_allclose(block["dev"], d, rtol=1e-10)


def test_csv_has_a_column_block_per_estimator(analysed) -> None:
    out, _x, doc = analysed
    lines = (out / "allan.csv").read_text().splitlines()
    header = lines[0].split(",")
    assert (
        "tau_s_hdev" in header and "theo1_gyro_x_radpers" in header and "oadev_gyro_x_radpers" not in header
    )
    table = np.genfromtxt(out / "allan.csv", delimiter=",", skip_header=1)
    col = header.index("mdev_accel_z_mpers2")
    dev = np.asarray(doc["estimators"]["mdev"]["accel_z"]["dev"])
    assert_allclose(table[: dev.size, col], dev, rtol=1e-8)  # written with 10 digits
    assert np.all(np.isnan(table[dev.size :, col]))


def test_bad_estimator_is_a_one_line_usage_error(capsys, recording, tmp_path: Path) -> None:
    path, _ = recording
    rc, _out, err = cli_run(
        capsys, "analyze", str(path), "--fs", "100", "--out", str(tmp_path), "-q", "--estimator", "hdev,xdev"
    )
    assert rc == 2
    last = err.strip().splitlines()[-1]
    assert "unknown estimator xdev" in last and "Traceback" not in err


def test_streamed_mcap_is_read_in_memory(capsys, tmp_path: Path) -> None:
    t, rows = mf.imu_values(4000, seed=3, fs=200.0)
    rows = 0.01 * np.random.default_rng(5).standard_normal((4000, 6))
    rows[:, 5] += 9.80665
    bag = mf.write_raw(tmp_path / "s.mcap", {"/imu/data": (t, rows)})
    rc, out, err = cli_run(
        capsys,
        "analyze",
        str(bag),
        "--out",
        str(tmp_path / "o"),
        "-q",
        "--taus",
        "octave",
        "--estimator",
        "hdev",
    )
    assert rc in (0, 1), err
    assert "reading the MCAP file in memory" in out
    doc = json.loads((tmp_path / "o" / "result.json").read_text())
    assert doc["estimators"]["hdev"]["gyro_x"]["dev"]


def test_a_statistic_that_would_take_too_long_is_refused_in_one_line(
    capsys, monkeypatch, tmp_path: Path
) -> None:
    # 4·10⁵ samples on the default Theo1 grid: 68 τ by the spectral kernel at ≈ 1.2·10⁻⁷ s per
    # sample each (docs/theory.md §18.15), ≈ 5 s, against a budget lowered to 1 s here; the run
    # stops with one line instead of running
    from allanrs.cli import estimators_stage as st

    monkeypatch.setattr(st, "_BUDGET_S", 1.0)
    x = 0.01 * np.random.default_rng(3).standard_normal((400_000, 6))
    x[:, 5] += 9.80665
    path = tmp_path / "long.npy"
    np.save(path, x)
    rc, _out, err = cli_run(
        capsys, "analyze", str(path), "--fs", "100", "--out", str(tmp_path / "o"), "-q", "--no-plot",
        "--estimator", "theo1",
    )  # fmt: skip
    assert rc == 1
    last = err.strip().splitlines()[-1]
    assert "--estimator theo1 on 400000 samples" in last and re.search(r"would take about \d s ", last), err
    assert "Traceback" not in err


def test_the_totals_on_3_h_at_1_khz_are_not_refused_since_the_line_kernel() -> None:
    # MTOT/HTOT on 10.8 M samples, default grid: 81 of the 93 τ from m = 16 at ≈ 1.7·10⁻⁷ s per
    # sample (≈ 150 s) plus Σ m = 84 below at 3.7·10⁻⁸ s per sample and m (≈ 34 s): under the
    # 5-min budget (it was ≈ 90 days by the O(N·m) law, docs/theory.md §18.13)
    from allanrs.cli import estimators_stage as st

    for est in ("mtotdev", "ttotdev", "htotdev"):
        st.refuse_if_too_slow(est, 10_800_000, ("log", 100))
    with pytest.raises(ar.AllanError, match="--estimator mtotdev on 100000000 samples"):
        st.refuse_if_too_slow("mtotdev", 100_000_000, ("log", 100))


def _refused_before_reading(
    capsys, monkeypatch, path: Path, out: Path, *extra: str
) -> tuple[int, str, float]:
    """Run ``analyze path --estimator theo1`` with the readers replaced by a failure: the
    refusal must come before any of them runs."""
    import time

    import allanrs.io as aio

    def never(*_a: object, **_k: object) -> None:
        raise AssertionError("the recording was read before the refusal")

    monkeypatch.setattr(aio, "read", never)
    t0 = time.perf_counter()
    rc, _out, err = cli_run(
        capsys, "analyze", str(path), *extra, "--out", str(out), "-q", "--no-plot", "--estimator", "theo1"
    )
    return rc, err, time.perf_counter() - t0


def test_a_big_npy_is_refused_before_it_is_read(capsys, monkeypatch, tmp_path: Path) -> None:
    # 28 h at 1 kHz, six axes (4.8 GB, a sparse file: only its header is written): Theo1 on
    # the default grid would take ≈ 20 min (≈ 12 s per τ, docs/theory.md §18.15); the header
    # alone says so
    n = 100_000_000
    path = tmp_path / "big.npy"
    np.lib.format.open_memmap(path, mode="w+", dtype=np.float64, shape=(n, 6)).flush()
    rc, err, seconds = _refused_before_reading(capsys, monkeypatch, path, tmp_path / "o", "--fs", "1000")
    assert rc == 1, err
    last = err.strip().splitlines()[-1]
    assert f"--estimator theo1 on {n} samples" in last and "min" in last and "Traceback" not in err
    assert seconds < 3.0  # reading 4.8 GB and the ADEV alone take longer


def test_a_big_csv_is_refused_before_it_is_parsed(capsys, monkeypatch, tmp_path: Path) -> None:
    # 4·10⁵ rows (≈ 5 s of Theo1, the budget lowered to 1 s): its lines are counted (a byte
    # scan), not parsed
    from allanrs.cli import estimators_stage as st

    monkeypatch.setattr(st, "_BUDGET_S", 1.0)
    rows = 0.01 * np.random.default_rng(8).standard_normal((400_000, 6))
    path = tmp_path / "long.csv"
    np.savetxt(path, rows, delimiter=",", fmt="%.5f", header="gx,gy,gz,ax,ay,az", comments="")
    rc, err, _ = _refused_before_reading(capsys, monkeypatch, path, tmp_path / "o", "--fs", "100")
    assert rc == 1, err
    assert "--estimator theo1 on 400000 samples" in err.strip().splitlines()[-1]


def test_sample_count_without_reading(tmp_path: Path) -> None:
    from allanrs.io.count import sample_count

    np.savez(tmp_path / "r.npz", gyro=np.zeros((321, 3)), accel=np.zeros((321, 3)), t_s=np.arange(321.0))
    (tmp_path / "r.csv").write_text("t,gx,gy,gz,ax,ay,az\n" + "0,1,2,3,4,5,6\n" * 4 + "0,1,2,3,4,5,6")
    t, rows = mf.imu_values(77, seed=1, fs=200.0)
    bag = mf.write_raw(tmp_path / "r.mcap", {"/imu/data": (t, rows)})
    assert sample_count(tmp_path / "r.npz") == 321
    assert sample_count(tmp_path / "r.csv") == 5  # the last line without its newline counted
    assert sample_count(bag) == 77
    assert sample_count(tmp_path / "missing.npy") is None


@pytest.fixture(scope="module")
def ramp_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[np.ndarray, dict, str]:
    # 30 min at 50 Hz, white noise on every axis and a rate ramp R = 3e-5 rad/s² on gyro x: the
    # diagnosis adds the ramp, which HDEV (blind to a linear rate drift) checks
    rng = np.random.default_rng(4)
    fs, n = 50.0, 90_000
    x = 1e-3 * np.sqrt(fs) * rng.standard_normal((n, 6))
    x[:, 0] += 3e-5 * (np.arange(n) + 0.5) / fs
    x[:, 5] += 9.80665
    d = tmp_path_factory.mktemp("ramp")
    np.save(d / "ramp.npy", x)
    import contextlib
    import io

    from allanrs import cli

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        rc = cli.main(
            ["analyze", str(d / "ramp.npy"), "--fs", "50", "--out", str(d / "o"), "-q", "--no-plot",
             "--no-report", "--trim", "none", "--estimator", "hdev,mdev"]
        )  # fmt: skip
    assert rc in (0, 1)
    return x, json.loads((d / "o" / "result.json").read_text()), buf.getvalue()


def test_hdev_checks_the_diagnosis_as_the_library_does(ramp_run) -> None:
    x, doc, printed = ramp_run
    used = doc["estimators_source"]["used"]
    assert used["checks"] == ["hdev", "mdev"] and used["long_tau"] is None
    gx = next(a for a in doc["comparison"] if a["axis"] == "gyro_x")
    assert gx["added"] == ["ramp"]
    (check,) = used["axes"]["gyro_x"]["checks"]
    assert check["estimator"] == "hdev" and check["name"] == "ramp" and check["outcome"] == "confirmed"
    # the same check as the library's Comparison.suggest(checks=...) on the same curves
    res = ar.adev(x[:, :1], 50.0, axes=["gyro_x"], units=["rad/s"])
    hdev = ar.adev(x[:, :1], 50.0, estimator="hdev", axes=["gyro_x"], units=["rad/s"])
    mdev = ar.adev(x[:, :1], 50.0, estimator="mdev", axes=["gyro_x"], units=["rad/s"])
    model = ar.fit(res, terms=gx["first_model"]["terms"])
    sug = model.compare(res).suggest(checks=[hdev, mdev], increments=False, filtered=True)
    lib = {c.name: c for c in sug.checks}
    assert lib["ramp"].outcome == "confirmed"
    assert check["delta_ic"] == pytest.approx(lib["ramp"].delta_ic, rel=1e-9)
    assert (
        "the diagnosis checks ramp vs rrw with hdev" in printed
        and "gyro_x: hdev on ramp: confirmed" in printed
    )
    assert gx["suggestions"][0]["checks"][0]["estimator"] == "hdev"


def test_totdev_gives_the_fit_its_long_tau_points(tmp_path: Path, recording) -> None:
    path, x = recording
    from allanrs import cli

    rc = cli.main(
        ["analyze", str(path), "--fs", str(FS), "--out", str(tmp_path), "-q", "--no-plot", "--no-report",
         "--trim", "none", "--terms", "white,rrw", "--estimator", "totdev"]
    )  # fmt: skip
    assert rc in (0, 1)
    doc = json.loads((tmp_path / "result.json").read_text())
    assert doc["estimators_source"]["used"]["long_tau"] == "totdev"
    for j, axis in enumerate(("gyro_x", "accel_y")):
        k = ("gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z").index(axis)
        final = next(a for a in doc["comparison"] if a["axis"] == axis)["final_model"]
        lt = final["fit_info"]["long_tau"]
        assert (
            lt["estimator"] == "totdev" and lt == doc["estimators_source"]["used"]["axes"][axis]["long_tau"]
        )
        res = ar.adev(x[:, k : k + 1], FS, axes=[axis])
        tot = ar.adev(x[:, k : k + 1], FS, estimator="totdev", axes=[axis])
        lib = ar.fit(res, terms=["white", "rrw"], long_tau=tot)
        assert lib.fit_info["long_tau"]["from_tau"] == lt["from_tau"]
        assert final["params"]["white"] == pytest.approx(lib.params["white"], rel=1e-12), j
        plain = ar.fit(res, terms=["white", "rrw"])
        assert final["params"]["white"] != plain.params["white"]  # the long-τ points changed the fit


def test_theo_bias_theobr_gives_the_record_s_own_factor(capsys, recording, tmp_path: Path) -> None:
    # --theo-bias theobr: the theo1 curve is κ̂ · Theo1 with κ̂ the record's mean AVAR/Theo1
    # ratio (docs/theory.md §18.16), κ̂ checked against test_theobr's literal numpy sums
    from test_theobr import kappa

    path, x = recording
    out = tmp_path / "o"
    rc, _out, err = cli_run(
        capsys, "analyze", str(path), "--fs", str(FS), "--out", str(out), "-q", "--no-plot",
        "--taus", "octave", "--trim", "none", "--estimator", "theo1,oadev", "--theo-bias", "theobr",
    )  # fmt: skip
    assert rc in (0, 1), err
    doc = json.loads((out / "result.json").read_text())
    assert doc["estimators_source"]["theo_bias"] == "theobr"
    br = ar.adev(x, FS, taus="octave", estimator="theo1", theo_bias="theobr")
    noise = ar.adev(x, FS, taus="octave", estimator="theo1")
    for j, axis in enumerate(br.axes):
        block = doc["estimators"]["theo1"][axis]
        phase = np.concatenate([[0.0], np.cumsum(x[:, j])]) / FS
        assert block["theo_kappa"] == pytest.approx(kappa(phase), rel=1e-10)
        assert_allclose(block["dev"], br.adev_2d[:, j], rtol=1e-12)
        # white FM: Howe's factor is 1, so ThêoBR is the plain Theo1 times κ̂
        assert_allclose(np.square(block["dev"]), block["theo_kappa"] * noise.avar_2d[:, j], rtol=1e-10)
    assert "theo_kappa" not in doc["estimators"]["oadev"]["gyro_x"]


def test_theo_bias_without_theo1_is_a_usage_error(capsys, recording, tmp_path: Path) -> None:
    path, _ = recording
    rc, _out, err = cli_run(
        capsys, "analyze", str(path), "--fs", "100", "--out", str(tmp_path), "-q", "--estimator", "hdev",
        "--theo-bias", "theobr",
    )  # fmt: skip
    assert rc == 2
    assert "--theo-bias is the bias removal of Theo1/TheoH" in err.strip().splitlines()[-1]
    assert "Traceback" not in err


def test_theo_bias_theobr_on_a_long_record_is_refused_before_it_is_read(
    capsys, monkeypatch, tmp_path: Path
) -> None:
    # 10⁶ samples: ThêoBR needs Theo1 at ≈ 33 000 factors, hours (docs/theory.md §18.16); the
    # .npy header says so before any sample is read (the Theo1 budget itself is met at this size)
    n = 1_000_000
    path = tmp_path / "long.npy"
    np.lib.format.open_memmap(path, mode="w+", dtype=np.float64, shape=(n, 6)).flush()
    rc, err, seconds = _refused_before_reading(
        capsys, monkeypatch, path, tmp_path / "o", "--fs", "1000", "--taus", "octave", "--theo-bias", "theobr"
    )
    assert rc == 1, err
    last = err.strip().splitlines()[-1]
    assert last.endswith("use --theo-bias noise (Howe's factors)") and "min" in last, err
    assert f"--theo-bias theobr on {n} samples: " in last
    assert "Traceback" not in err and seconds < 3.0
