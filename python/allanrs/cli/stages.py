"""The stages of ``allanrs-cli`` (:mod:`allanrs.cli` parses the arguments and calls these).

``analyze`` is a pipeline of small stages, each a function below:
read → timing → adev (+ CIs) → per-axis fit/compare/suggest/refit (:mod:`allanrs.analysis`) → outputs.
"""

from __future__ import annotations

import argparse
import math
import os
import re
import shutil
import sys
import tempfile
import time
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import _core, analysis, timing
from .. import io as aio
from .._utils.progress import progress_bar
from .._utils.units import IMU_AXES
from .._utils.words import percent
from ..analysis import quality, stationarity_block
from ..analysis.outputs import Analysis, write_csv, write_json, write_yaml
from ..analysis.thermal_report import PARAMS_FILE, ThermalReport, thermal_report
from ..analysis.thermal_report import problems as thermal_problems
from ..chain import SamplingChain, sampling_chain
from ..drift import budget, predict
from ..estimate import adev
from ..examples import static_imu_with_drift
from ..exceptions import AllanError
from ..io import still as astill
from ..io.early import EarlyStream
from ..io.files import SI_BY_DEFINITION
from ..io.mcap import TruncatedFileWarning
from ..model.kalibr import FIELDS_GYRO_FIRST
from ..result import AllanResult
from .estimators_stage import Family, family_lines, stage_estimators
from .messages import collected_warnings
from .options import check_file_options
from .report_stage import stage_report
from .timing_lines import plural, repair_line
from .trim_stage import fit_with_trim, trim_line
from .vio_stage import stage_vio, vio_lines

if TYPE_CHECKING:
    from .._core import StreamOut

# ---------------------------------------------------------------------------------------------
# stages


def stage_read_and_adev(args: argparse.Namespace, early: EarlyStream | None = None) -> Analysis:
    """Read the input and compute the ADEV (streaming for MCAP — the pass ``early`` started by
    :mod:`allanrs.cli` — in memory otherwise)."""
    name, n_taus = args.taus
    if args.example:
        ex = static_imu_with_drift()
        res = adev(ex.samples, ex.fs, taus=name, n_taus=n_taus, axes=ex.axes, units=ex.units)
        src = {
            "format": "example",
            "description": ex.description,
            "truth": ex.truth,
            "duration_s": ex.samples.shape[0] / ex.fs,
        }
        a = Analysis(result=res, source=src, samples=ex.samples)
        stage_spectra(a, args, ex.samples, ex.fs)
        if args.remove_lines and a.spectra is not None:
            clean, a.spectra = analysis.spectra.without_lines(ex.samples, ex.fs, a.spectra)
            if a.spectra.removed:
                a.result_with_lines, a.samples = res, clean
                a.result = adev(clean, ex.fs, taus=name, n_taus=n_taus, axes=ex.axes, units=ex.units)
        stage_chain(a, clean if a.result_with_lines is not None else ex.samples, ex.fs)
        stage_stationarity(a, ex.samples, ex.fs)
        return a
    path = Path(args.file)
    mode = getattr(args, "still", "off")
    if early is not None:
        with errors_located(path, IMU_AXES):
            out = early.result()
        res = aio.stream_result(out, path, early.kwargs)
        check_truncated(args, res.extra["source"], res.extra["stamps"]["n"])
        still = None if mode == "off" else still_verdict(stream_check(out), mode, {}, "mcap")
        kw = early.kwargs
        if still is not None and not still["still"]:  # --still auto on a moving record
            res, still, out, kw = stream_still_part(args, out, early.kwargs, still)
        a = Analysis(
            result=res,
            source=res.extra["source"],
            stamps=res.extra["stamps"],
            timing=res.timing,
            repair=res.extra["repair"],
            still=None if still is None else {"analysed": "whole record", **still},
        )
        keep_blocks_for_trim(a, out, path, kw, quiet=args.quiet)
        a.thermal = stream_thermal(a, out, kw)
        a.spectra, a.spectra_missing = analysis.spectra.from_stream(out, res.axes, res.units)
        a.chain = {"missing": "the streaming pass keeps no samples (--in-memory reads them)"}
        if a.samples is None or a.samples_fs is None:
            a.stationarity_missing = "the streaming MCAP pass keeps no samples to test"
        else:  # its block means: the segments and steps at τ of a block and longer (theory §14.6)
            stage_stationarity(a, a.samples, a.samples_fs)
        return a
    with progress_bar(not args.quiet, "reading") as cb:
        rec = aio.read(
            path,
            args.topic,
            time=args.time,
            columns=args.columns,
            fs=args.fs,
            progress=cb,
            units=getattr(args, "units", None),
        )
    check_truncated(args, rec.source, rec.n)
    if not math.isfinite(rec.fs):
        raise AllanError(
            f"{path}: all {rec.n} sample times are equal ({rec.t_ns[0]} ns); cannot determine the sample rate"
        )
    rec, still = stage_still(rec, mode)
    with errors_located(path, rec.axes):
        a = stage_timing(rec)
        a.still = still
        a.result = stage_repair_adev(rec, a, args.repair, name, n_taus)
        analysed = rec
        stage_spectra(a, args, rec.samples, rec.fs)
        if getattr(args, "remove_lines", False) and a.spectra is not None:
            clean, a.spectra = analysis.spectra.without_lines(rec.samples, rec.fs, a.spectra)
            if a.spectra.removed:
                a.result_with_lines = a.result
                analysed = rec.with_samples(clean)
                a.result = stage_repair_adev(analysed, a, args.repair, name, n_taus)
        keep_for_trim(a, analysed)
        stage_chain(a, clean if a.result_with_lines is not None else rec.samples, rec.fs)
        stage_stationarity(a, rec.samples, rec.fs)
        a.thermal = thermal_report(rec)  # None without a temperature channel (docs/theory.md §16)
    return a


def stage_stationarity(a: Analysis, samples: Any, fs: float) -> None:
    """Segment-wise and dynamic ADEV, steps (:func:`allanrs.stationarity`) of the samples the
    ADEV was computed from; result.json's ``stationarity`` says why when it cannot run."""
    res = a.result
    a.stationarity, a.stationarity_missing = stationarity_block.compute(samples, fs, res.axes, res.units)


def stage_spectra(a: Analysis, args: argparse.Namespace, samples: Any, fs: float) -> None:
    """The PSD, its log bands and the lines of every axis, from the array the ADEV was
    computed from (none with ``--no-psd``). A record the spectrum cannot be computed on (shorter
    than a segment) is analysed without it; result.json's ``psd.missing`` says why."""
    if getattr(args, "no_psd", False):
        return
    res = a.result
    try:
        a.spectra = analysis.spectra.spectra(samples, fs, res.axes, res.units)
    except AllanError as exc:
        a.spectra_missing = str(exc)


def stage_chain(a: Analysis, samples: Any, fs: float) -> None:
    """The sampling chain of every axis from its lags (:func:`allanrs.sampling_chain`), on the
    samples the ADEV was computed from; a record too short for it says why."""
    axes = a.result.axes
    try:
        a.chain = {ax: sampling_chain(samples, fs, axis=j) for j, ax in enumerate(axes)}
    except AllanError as exc:
        a.chain = {"missing": str(exc)}


@contextmanager
def errors_located(path: Path, axes: tuple[str, ...]) -> Iterator[None]:
    """An error about the samples of ``path`` names the file and the axis (``of axis 2`` →
    ``of axis 2 (gyro_z)``)."""
    try:
        yield
    except AllanError as exc:
        msg = str(exc)

        def axis_name(m: re.Match[str]) -> str:
            k = int(m.group(1))
            return f"{m.group(0)} ({axes[k]})" if k < len(axes) else m.group(0)

        msg = re.sub(r"\bof axis (\d+)\b", axis_name, msg)
        raise AllanError(msg if msg.startswith(str(path)) else f"{path}: {msg}") from exc


def check_truncated(args: argparse.Namespace, source: dict[str, Any], n: int) -> None:
    """A truncated file is an error unless ``--allow-truncated`` (then a warning says it)."""
    if source.get("truncated") and not args.allow_truncated:
        raise AllanError(
            f"{args.file}: the file is truncated ({source['truncated']}); the {n} samples before that "
            "point can be analysed with --allow-truncated"
        )


def stream_check(out: StreamOut) -> astill.StillCheck:
    """The still check that the streaming MCAP pass computed (an error if it could not run)."""
    d = out["still"]
    if isinstance(d, str):
        raise AllanError(f"the still check failed: {d}")
    return astill.StillCheck.from_core(d)


def still_verdict(
    chk: astill.StillCheck, mode: str, declared: Mapping[str, str], fmt: str | None = None
) -> dict[str, Any]:
    """The verdict of a still check, the same for every read path (docs/theory.md §11): a
    gravity magnitude of about 1 without a declared accel unit is an error, as is a moving
    record under ``check`` (its one-line explanation); an unknown gravity magnitude and a gyro
    that looks like deg/s (undeclared) are ``unit_warnings`` (code, sentence). ``fmt``: the file
    format (one whose units are SI by definition gets no ``--units`` advice). Returns the
    still-check block of result.json."""
    fixed = SI_BY_DEFINITION.get(fmt or "")
    err = astill.accel_unit_error(chk, declared="accel" in declared, fixed=fixed)
    if err:
        raise AllanError(err)
    doc = chk.to_dict()
    warn = []
    if w := astill.accel_unit_warning(chk):
        warn.append(("accel_unit", w))
    if chk.gyro_looks_deg and "gyro" not in declared:
        warn.append(("gyro_unit", astill.gyro_unit_warning(chk, fixed)))
    if warn:
        doc["warning"] = "; ".join(w for _, w in warn)
        doc["unit_warnings"] = [list(x) for x in warn]
    if not chk.still and mode == "check":
        raise AllanError(chk.explain(fixed))
    return doc


def stream_still_part(
    args: argparse.Namespace, out: StreamOut, kwargs: dict[str, Any], still: dict[str, Any]
) -> tuple[AllanResult, dict[str, Any], StreamOut, dict[str, Any]]:
    """The ADEV of the longest still interval of a moving MCAP record, in a second streaming pass
    (and that pass's output, with its spectrum, and its arguments).

    The interval is known only once the first pass has seen the whole record, and that pass
    keeps no samples (its memory does not grow with the record), so its estimator cannot be
    rerun on a part of them: a reread of the file is the only bounded-memory way. The second
    pass keeps only the samples inside the interval (times relative to the first sample, as
    the still check reports them) and repairs and analyses them as a file holding nothing else.
    """
    if still["longest_still"] is None:
        raise AllanError("the IMU never stays still long enough: no still interval to analyse")
    lo, hi = still["longest_still"]
    t0 = int(out["stamps"]["first_ns"])
    rate = out["stamps"].get("mean_rate_hz") or 0.0
    window = (t0 + round(lo * 1e9), t0 + round(hi * 1e9), max(int((hi - lo) * rate), 1))
    kw = {**kwargs, "window": window}
    path = Path(args.file)
    with errors_located(path, IMU_AXES), progress_bar(not args.quiet, "reading the still interval") as cb:
        part = _core.mcap_stream_oadev(str(path), progress=cb, **kw)
    res = aio.stream_result(part, path, kw)
    res.extra["source"]["still_interval"] = [lo, hi]
    return res, {**still, "analysed": "longest still interval", "interval_s": [lo, hi]}, part, kw


def stage_still(rec: aio.ImuRecording, mode: str) -> tuple[aio.ImuRecording, dict[str, Any] | None]:
    """The still check of a recording read with its declared units (docs/theory.md §11,
    :func:`still_verdict`): ``check`` refuses a moving record, ``auto`` keeps its longest still
    interval, ``off`` skips."""
    declared = {k: v["from"] for k, v in rec.source.get("unit_conversion", {}).items()}
    if mode == "off":
        return rec, None
    chk = astill.still_check(rec)
    doc = still_verdict(chk, mode, declared, rec.source.get("format"))
    if chk.still:
        return rec, {**doc, "analysed": "whole record"}
    part = astill.still_part(rec, chk)
    return part, {**doc, "analysed": "longest still interval", "interval_s": list(chk.longest_still or ())}


def still_line(a: Analysis) -> str | None:
    """The summary line of the still check."""
    s = a.still
    if s is None:
        return None
    if s.get("analysed") == "longest still interval":
        lo, hi = s["interval_s"]
        return (
            f"still check: the IMU moved during {percent(s['moving_fraction'])} of the record; "
            f"analysed the longest still interval, {hi - lo:.1f} s at {lo:.1f}–{hi:.1f} s"
        )
    g = s.get("gravity_magnitude")
    if g is None or not math.isfinite(g):  # no accelerometer
        return "still check: still"
    return f"still check: still (|g| = {g:.4g} {s['accel_unit']})"


def stage_timing(rec: aio.ImuRecording) -> Analysis:
    """The timing check of the sample times (computed once; the repair reuses it)."""
    a = Analysis(result=None, source=rec.source)  # type: ignore[arg-type]
    a.timing = timing.check(rec.t_ns, "ns")
    return a


def keep_blocks_for_trim(
    a: Analysis, out: StreamOut, path: Path, kwargs: dict[str, Any], *, quiet: bool
) -> None:
    """Hand the warm-up trim the block means of a streaming pass (it keeps no samples; ``kwargs``
    its arguments) and the rule that computes the ADEV of what the trim keeps: another pass over
    the file from the trimmed time on (the only bounded-memory way, as for the still interval)."""
    blocks = out.get("blocks")
    if blocks is None:
        return
    fs = float(a.result.fs)
    a.sample_block = int(blocks["block"])
    a.samples = np.asarray(blocks["means"]).T
    a.samples_fs = fs / a.sample_block
    lo, hi = (kwargs.get("window") or (int(out["stamps"]["first_ns"]), 2**63 - 1))[:2]

    def adev_from(k: int, taus: Any, n_taus: int) -> AllanResult:
        window = (lo + round(k / fs * 1e9), hi, max(a.result.n_samples - k, 1))
        kw = {**kwargs, "window": window, "psd": None, "block_means": None, "after_half": False}
        with errors_located(path, IMU_AXES), progress_bar(not quiet, "reading after the warm-up") as cb:
            part = _core.mcap_stream_oadev(str(path), progress=cb, **kw)
        return aio.stream_result(part, path, kw)

    a.adev_from = adev_from
    after = out.get("after")
    if after is not None and "error" not in after:  # the second half, from the same pass
        src = a.result.extra.get("source", {})
        temp = (src.get("temperature"), a.result.extra.get("temperature_readings"))
        # the same file and topic as the whole record's: its temperature channel, not read again
        a.settled = aio.stream_result({**out, **after}, path, kwargs, temperature=temp)  # type: ignore[typeddict-item]


def stream_thermal(a: Analysis, out: StreamOut, kwargs: dict[str, Any]) -> Any:
    """The thermal report of a streamed MCAP (docs/theory.md §16): the pass's block means as a
    record at the block rate, the Temperature topic's readings interpolated onto them (None
    without a temperature channel; a report saying why when the pass kept no block means)."""
    readings = a.result.extra.get("temperature_readings")
    if readings is None:
        return None
    blocks = out.get("blocks")
    if blocks is None:
        return ThermalReport(None, missing="the streaming pass kept no block means (--in-memory reads them)")
    b, fs = int(blocks["block"]), float(a.result.fs)
    means = np.asarray(blocks["means"])
    lo = (kwargs.get("window") or (int(out["stamps"]["first_ns"]),))[0]
    t_ns = lo + np.round((np.arange(means.shape[1]) + 0.5) * (b / fs) * 1e9).astype(np.int64)
    src = {**a.source, "block_means": b}
    rec = aio.ImuRecording(t_ns, gyro=means[:3].T.copy(), accel=means[3:].T.copy(), source=src)
    rec = aio.attach_temperature(rec, readings["t_ns"], readings["celsius"], readings["topic"])
    return thermal_report(rec)


def keep_for_trim(a: Analysis, rec: aio.ImuRecording) -> None:
    """Hand the warm-up trim the samples the ADEV was computed from: as they are when used at
    their own rate; else the recorded samples with the rule that repeats the repair on what the
    trim keeps (resampled or split records are trimmed on their timestamps)."""
    a.samples = rec.samples
    action = a.repair["action"] if a.repair is not None else "none"
    if action in ("none", "index", "mean_rate") and a.result.n_samples == rec.n:
        return
    a.samples_fs = rec.fs

    def adev_from(k: int, taus: Any, n_taus: int) -> AllanResult:
        kept = rec.drop_head(k)
        kw: dict[str, Any] = {"taus": taus, "n_taus": n_taus, "axes": rec.axes, "units": rec.axis_units}
        return adev(kept.samples, t=kept.t_ns, unit="ns", time_base=_time_base(action), **kw)

    a.adev_from = adev_from


def _time_base(action: str) -> timing.TimeBaseChoice:
    bases: dict[str, timing.TimeBaseChoice] = {"index": "index", "mean_rate": "mean_rate"}
    return bases.get(action, "timestamps")


def stage_repair_adev(rec: aio.ImuRecording, a: Analysis, mode: str, name: str, n_taus: int) -> AllanResult:
    """ADEV of an in-memory recording with the repair :func:`allanrs.timing.repair_action` picks.

    The rule of the streaming path, applied to the check of the whole record: no repair → the
    samples at their mean rate; otherwise ``adev(samples, t=t_ns)`` on index time or resampled
    on the timestamps, with the check already computed.
    """
    action = timing.repair_action(mode, a.timing)  # type: ignore[arg-type]
    a.repair = {"mode": mode, "action": action, "head_samples": rec.n, "rate_discrepancy_ppm": 0.0}
    kw: dict[str, Any] = {"taus": name, "n_taus": n_taus, "axes": rec.axes, "units": rec.axis_units}
    if action == "none":
        return adev(rec.samples, rec.fs, **kw)
    res = adev(rec.samples, t=rec.t_ns, unit="ns", time_base=_time_base(action), timing=a.timing, **kw)
    a.timing = res.timing
    return res


def chain_filtered(a: Analysis) -> dict[str, bool]:
    """Per axis, whether its samples are point samples of a filter (what the diagnosis takes as
    ``filtered``) — only where the ADEV was computed from those samples as they are: a resampled
    record is interpolated, which correlates it anew."""
    if (a.repair or {}).get("action", "none") not in ("none", "index", "mean_rate"):
        return {}
    return {ax: ch.filtered for ax, ch in a.chain.items() if isinstance(ch, SamplingChain)}


def stage_fit(
    a: Analysis,
    terms: str,
    increments: bool = False,
    trim: str = "none",
    taus: tuple[str, int] = ("log", 100),
    family: Family | None = None,
) -> None:
    """Per axis: fit, compare with the measurement, and (``--terms auto``) add what is missing
    (quantization only for an integrated output's samples, ``--increments``); the warm-up found
    and ``--trim``-med first (:func:`allanrs.cli.trim_stage.fit_with_trim`). With ``--estimator``
    (``family``), HDEV/MDEV check the diagnosis and TheoH/TOTDEV give the fit its longest τ."""
    peaks = a.spectra.peaks_hz() if a.spectra is not None else None
    lines = a.spectra.lines_left() if a.spectra is not None else None
    filtered = chain_filtered(a)
    chosen = [t.strip() for t in terms.split(",") if t.strip()]

    def run(r: AllanResult) -> list[analysis.AxisAnalysis]:
        checks, long = family.for_fit(r) if family is not None else ([], None)
        if terms == "auto":
            return analysis.analyze_axes(
                r,
                increments=increments,
                peaks_hz=peaks,
                filtered=filtered,
                checks=checks,
                long_tau=long,
                lines_hz=lines,
            )
        return analysis.analyze_axes(r, terms=chosen, max_additions=0, long_tau=long)

    try:
        a.axes = fit_with_trim(a, run, trim, taus)
    except AllanError as exc:
        res = a.result
        what = a.source.get("path") or "example"
        raise AllanError(
            f"{what}: cannot fit the noise model ({plural(res.n_samples, 'sample')}, "
            f"{res.n_samples / res.fs:.3g} s, {res.tau.size} τ): {exc}"
        ) from exc
    if a.spectra is not None:  # the final models judged on the spectrum too
        finals = {x.axis: x.final for x in a.axes}
        try:
            a.spectra.misfit.update(analysis.spectra.model_misfit(a.spectra, finals))
        except AllanError as exc:  # the fit stands; result.json says why the PSD misfit is missing
            a.spectra.misfit.update({ax: {"error": str(exc), "ranges": []} for ax in finals})
    res = a.result
    a.axes = analysis.verdict.with_verdicts(a.axes, a.spectra, a.stationarity, res.n_samples / res.fs)


def stage_kalibr(a: Analysis) -> None:
    """Kalibr values from the diagnosed per-axis models (their warnings are problems of
    :func:`stage_quality`)."""
    a.kalibr = analysis.kalibr(a.axes, a.result)
    a.kalibr.pop("warnings", None)


def stage_quality(a: Analysis, notes: list[str]) -> None:
    """The metrics and problems of the run (:func:`allanrs.analysis.quality.assess`); the
    problems' sentences are also result.json's ``warnings``."""
    found = {k: getattr(a, k) for k in ("timing", "repair", "still", "source", "stamps")}
    missing = None if a.spectra is not None else (a.spectra_missing or "--no-psd")
    a.quality = quality.assess(a.result, a.axes, a.kalibr, notes=notes, spectrum_missing=missing, **found)
    cut = float(getattr(a.trim, "trimmed_s", 0.0) or 0.0) if getattr(a.trim, "trimmed_samples", 0) else 0.0
    st = stationarity_block.problems(a.stationarity, has_temperature=a.thermal is not None, trimmed_s=cut)
    extra = (*st, *thermal_problems(a.thermal))
    a.quality = replace(a.quality, problems=a.quality.problems + extra)
    a.warnings = [p.message for p in a.quality.problems]


# ---------------------------------------------------------------------------------------------
# outputs


OUTPUTS = ("allan.csv", "allan.png", "result.json", "imu.yaml")


def write_outputs(a: Analysis, out: Path, *, plot: bool = True, clock: Timings | None = None) -> list[Path]:
    """allan.csv, allan.png (unless ``plot`` is False), result.json, imu.yaml in ``out``; and
    stationarity.png when an axis is not stationary (unless ``plot`` is False).

    All or none: the files are written into a temporary folder inside ``out`` and moved into
    place only when every one is complete; on any failure nothing new is left in ``out`` (a
    folder this call created is removed again).
    """
    clock = clock or Timings()
    if out.exists() and not out.is_dir():
        raise NotADirectoryError(20, "not a directory (--out must be a folder)", str(out))
    created = _make_dirs(out)
    tmp = Path(tempfile.mkdtemp(prefix=".allanrs-", dir=out))
    names = [n for n in OUTPUTS if plot or n != "allan.png"]
    if a.thermal is not None and a.thermal.params_text:
        names.append(PARAMS_FILE)
    names += list(a.configs)
    try:
        with clock.stage("write allan.csv"):
            write_csv(a.result, tmp / "allan.csv", a.estimators)
        if plot:
            with clock.stage("draw allan.png"):
                analysis.save_figure(
                    a.result, a.axes, tmp / "allan.png", a.spectra, a.result_with_lines, a.estimators
                )
        with clock.stage("write result.json, imu.yaml"):
            write_json(a, tmp / "result.json")
            write_yaml(a, tmp / "imu.yaml")
            if PARAMS_FILE in names:
                (tmp / PARAMS_FILE).write_text(a.thermal.params_text)
            for name, text in a.configs.items():
                (tmp / name).write_text(text)
        if plot and a.stationarity is not None and not a.stationarity.stationary:
            with clock.stage("draw stationarity.png"):
                stationarity_block.save_figure(a.stationarity, tmp / "stationarity.png")
            names.append("stationarity.png")
        for n in names:
            os.replace(tmp / n, out / n)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        for d in reversed(created):
            try:
                d.rmdir()
            except OSError:
                break
        raise
    tmp.rmdir()
    return [out / n for n in names]


def _make_dirs(out: Path) -> list[Path]:
    """``out.mkdir(parents=True)``, returning the folders it created (outermost first)."""
    missing = [p for p in (out, *out.parents) if not p.exists()][::-1]
    out.mkdir(parents=True, exist_ok=True)
    return missing


class Timings:
    """Wall time of each named stage of ``analyze`` (``--timings``)."""

    def __init__(self) -> None:
        self.stages: dict[str, float] = {}

    @contextmanager
    def stage(self, name: str) -> Iterator[list[float]]:
        """Time the ``with`` body under ``name`` (added to earlier time of the same name). The
        body may move the start earlier: it gets ``[t0]`` (``time.perf_counter`` seconds)."""
        t0 = [time.perf_counter()]
        try:
            yield t0
        finally:
            self.stages[name] = self.stages.get(name, 0.0) + time.perf_counter() - t0[0]

    def report(self) -> str:
        """One line per stage, then their total (the rest of the wall time is start-up)."""
        lines = [f"  {k:30s} {v:7.3f} s" for k, v in self.stages.items()]
        lines.append(f"  {'total of the stages':30s} {sum(self.stages.values()):7.3f} s")
        return "timings (wall):\n" + "\n".join(lines)


def removed_lines(a: Analysis) -> list[str]:
    """One line per axis whose lines ``--remove-lines`` removed: what, how, and the ADEV at the
    τ where the removal changed it most."""
    before = a.result_with_lines
    if a.spectra is None or before is None:
        return []
    out = []
    for ax, r in a.spectra.removed.items():
        parts = []
        for s in r.series:
            h = "" if s.harmonics == (1,) else f" (harmonics {', '.join(map(str, s.harmonics))})"
            span = f"{s.freq_min_hz:.4g}–{s.freq_max_hz:.4g} Hz"
            how = f"followed in {s.blocks} blocks of {s.block_s:.3g} s, {span}" if s.tracked else "steady"
            parts.append(f"{s.fundamental_hz:.4g} Hz{h}, {how}")
        x0, x1 = before.axis(ax).adev, a.result.axis(ax).adev
        n = min(x0.size, x1.size)
        k = int(np.nanargmax(np.abs(np.log(x0[:n] / x1[:n]))))
        out.append(
            f"lines removed {ax}: {'; '.join(parts)}; power {r.power:.3g} ({r.unit})²"
            f" — ADEV(τ={before.tau[k]:.3g} s) {x0[k]:.3g} → {x1[k]:.3g} {r.unit}"
        )
    return out


def print_summary(a: Analysis, paths: list[Path]) -> None:
    """Concise summary: input, rate, Kalibr values, warnings, files written."""
    res = a.result
    what = a.source.get("path") or "example"
    topic = f" {a.source['topic']}" if a.source.get("topic") else ""
    dur = res.n_samples / res.fs
    print(f"{what}{topic}: {res.n_axes} axes, {res.n_samples} samples at {res.fs:.6g} Hz ({dur:.1f} s)")
    temp = aio.temperature_line(a.source)
    if temp:
        print(temp)
    for line in (still_line(a), repair_line(a), trim_line(a)):
        if line:
            print(line)
    i1 = int(np.argmin(np.abs(res.tau - 1.0)))
    for j, ax in enumerate(res.axes):
        print(f"  {ax:8s} ADEV(τ={res.tau[i1]:.3g} s) = {res.adev_2d[i1, j]:.3e} {res.units[j]}")
    k = a.kalibr
    print(f"Kalibr ({k.get('method', '?')}):")
    for key in FIELDS_GYRO_FIRST:
        if key in k:
            print(f"  {key}: {k[key]:.4e}")
    if a.source.get("description"):
        print(f"  (example: {a.source['description']})")
    print("noise model per axis (fit → compare → what is missing → refit):")
    for x in a.axes:
        print("  " + x.summary().replace("\n", "\n  "))
    for ax, sentences in (a.spectra.line_summary() if a.spectra is not None else {}).items():
        for text in sentences:
            print(f"lines {ax}: {text}")
    for line in removed_lines(a):
        print(line)
    for ax, text in (a.spectra.shared_bump_summary() if a.spectra is not None else {}).items():
        print(f"bump {ax}: {text}")
    for ax, ch in a.chain.items():
        if isinstance(ch, SamplingChain) and ch.filtered:
            print(f"sampling chain {ax}: {ch.describe()}")
    for ax, m in (a.spectra.misfit if a.spectra is not None else {}).items():
        if m["ranges"]:
            print(analysis.spectra.misfit_sentence(ax, m))
    for line in a.thermal.lines() if a.thermal is not None else []:
        print(line)
    if a.spectra is None and quality.narrowband_named(a.axes):
        print(quality.no_spectrum_line(a.spectra_missing or "--no-psd"))
    line = drift_budget(a.axes)
    if line:
        print(line)
    for line in vio_lines(a):
        print(line)
    for line in family_lines(a):
        print(line)
    if a.quality is not None:
        print(a.quality.summary())
    print("wrote " + ", ".join(str(p) for p in paths))


def drift_budget(axes: list[analysis.AxisAnalysis]) -> str | None:
    """The dead-reckoning budget line from the fitted accel x and gyro y models (docs/theory.md §6)."""
    by = {x.axis: x.final for x in axes}
    acc, gyr = by.get("accel_x"), by.get("gyro_y")
    if acc is None:
        return None
    which = "accel_x and gyro_y models" if gyr else "accel_x model"
    return f"{budget(predict(acc, gyr))} (from the fitted {which})"


def analyze(args: argparse.Namespace, early: EarlyStream | None) -> int:
    """``allanrs-cli analyze``: the stages, the outputs, the summary."""
    clock = Timings()
    caught: list[str] = []  # warnings of the libraries, reported in the CLI's words
    with collected_warnings(caught, ignore=(TruncatedFileWarning,)):  # truncation: check_truncated
        with clock.stage("read + adev + CIs") as started:
            a = stage_read_and_adev(args, early)
            if early is not None:  # the pass began before the imports: time it from its start
                started[0] = early.started
        names = getattr(args, "estimator", ())
        family = (
            Family(a, names, args.taus, getattr(args, "theo_bias", "noise")) if names else None
        )  # refuses a too slow one first
        with clock.stage("fit, compare, suggest, kalibr"):
            stage_fit(a, args.terms, args.increments, getattr(args, "trim", "none"), args.taus, family)
            stage_kalibr(a)
        with clock.stage("estimator family"):
            stage_estimators(a, family)
        with clock.stage("overbound, record length, inflation"):
            stage_vio(a, args)
    stage_quality(a, caught)
    late: list[str] = []  # warnings while writing or printing: after the files, so on stderr only
    with collected_warnings(late):
        paths = write_outputs(a, Path(args.out), plot=not args.no_plot, clock=clock)
    # the summary's text, then report.html from the files and those lines (unless --no-report)
    sys.stdout.write(stage_report(a, args, paths, lambda p: print_summary(a, p), late, clock))
    if args.timings:
        print(clock.report())
    return report_problems(a, late, strict=getattr(args, "strict", False))


def report_problems(a: Analysis, late: list[str], *, strict: bool) -> int:
    """One ``WARNING:`` line per problem on stderr, after the summary; the exit code: 0, or 1
    with ``strict`` when there is any problem (the outputs are written and marked), with a last
    line saying how many."""
    sys.stdout.flush()
    lines = [*(a.quality.warning_lines() if a.quality else []), *(f"WARNING: {w}" for w in late)]
    for line in lines:
        print(line, file=sys.stderr)
    if strict and lines:
        n = len(lines)
        print(
            f"allanrs-cli: --strict: {n} problem{'' if n == 1 else 's'} (the WARNING lines above); "
            "the outputs are written and marked, exit code 1",
            file=sys.stderr,
        )
        return 1
    return 0


# ---------------------------------------------------------------------------------------------
# info


def _fmt_stamps(st: Mapping[str, Any]) -> str:
    rate = st.get("mean_rate_hz")
    med = st.get("median_dt_ns") or 0
    parts = [
        f"{st['n']} samples",
        f"{st['duration_s']:.3f} s",
        f"mean rate {rate:.6g} Hz" if rate else "rate unknown",
        f"median dt {med / 1e6:.4g} ms",
    ]
    if st.get("max_dt_ns") is not None:
        parts.append(f"dt {st['min_dt_ns'] / 1e6:.4g}..{st['max_dt_ns'] / 1e6:.4g} ms")
    parts.append(f"gaps {st['n_gaps']}, duplicates {st['n_duplicates']}, backwards {st['n_backwards']}")
    return ", ".join(parts)


def info(args: argparse.Namespace) -> int:
    """``allanrs-cli info``: what a recording holds."""
    path = Path(args.file)
    check_file_options(args)
    notes: list[str] = []
    if aio.file_format(path) != "mcap":
        with collected_warnings(notes, ignore=(TruncatedFileWarning,)):  # said by source_messages
            rec = aio.read(path, args.topic, columns=args.columns, fs=args.fs)
        print(f"{path}: {rec.source.get('format')} {rec.source.get('topic') or ''}".rstrip())
        print(f"  axes: {', '.join(rec.axes)}")
        print(f"  timing: {_fmt_stamps(aio.stamp_summary(rec.t_ns))}")
        temp = aio.temperature_line(rec.source)
        if temp:
            print(f"  {temp}")
        src = [msg for _, msg in quality.source_messages(rec.source, rec.n)]
        for w in [*src, *notes]:
            print(f"  warning: {w}")
        return 0
    cat = aio.catalog(path)
    kind = (
        "indexed (summary, chunk index, statistics)" if cat["indexed"] else "linear scan (no usable summary)"
    )
    comp = ", ".join(f"{k or 'none'} x{v}" for k, v in cat["compressions"].items()) or "no chunks"
    print(f"{path}: MCAP, {cat['file_bytes']} bytes, {cat['n_chunks']} chunk(s) [{comp}], {kind}")
    if cat["summary_note"]:
        print(f"  note: {cat['summary_note']}")
    if cat["truncated"]:
        print(f"  warning: {cat['truncated']}")
    t0, t1 = cat["log_time_range_ns"]
    span = (t1 - t0) * 1e-9
    print(f"  log time span {span:.3f} s")
    if not cat["channels"]:
        print("  no channels")
    for ch in cat["channels"]:
        rate = (
            f", {ch['message_count'] / span:.4g} Hz (log time)"
            if span > 0 and ch["message_count"] > 1
            else ""
        )
        schema = ch["schema_name"] or "no schema"
        print(
            f"  {ch['topic']}  [{schema}, {ch['message_encoding'] or '?'}]  {ch['message_count']} msgs{rate}"
        )
    imu_topics = sorted({c["topic"] for c in cat["channels"] if c["is_imu"]})
    if not imu_topics:
        print("  no sensor_msgs/msg/Imu (CDR) topic")
        return 0
    for t in imu_topics:
        with progress_bar(not args.quiet, t) as cb:
            st = _core.mcap_read(str(path), topic=t, time=args.time, output="stamps", progress=cb)
        print(f"  {t} timing ({args.time}): {_fmt_stamps(st)}")
    return 0
