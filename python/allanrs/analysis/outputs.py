"""The outputs of a whole-recording analysis: ``allan.csv``, ``result.json`` and ``imu.yaml``.

Their schemas are what users' scripts read: fields are added, never renamed; ``result.json``
carries :data:`SCHEMA_VERSION`.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .._core import __version__
from ..model import kalibr as kalibr_format
from ..result import AllanResult
from . import stationarity_block
from .pipeline import AxisAnalysis
from .quality import Quality

#: Version of the result.json layout (bumped when a field changes meaning; fields are only added).
SCHEMA_VERSION = 1


@dataclass
class Analysis:
    """Everything ``analyze`` learns; written to result.json."""

    result: AllanResult
    source: dict[str, Any]
    stamps: dict[str, Any] | None = None
    timing: Any = None
    repair: dict[str, Any] | None = None
    axes: list[AxisAnalysis] = field(default_factory=list)
    kalibr: dict[str, Any] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)
    still: dict[str, Any] | None = None  # the still check (docs/theory.md §11), None when skipped
    quality: Quality | None = None  # metrics and problems (:func:`allanrs.analysis.quality.assess`)
    spectra: Any = None  # :class:`allanrs.analysis.spectra.Spectra`, None when not computed
    #: Why there is no spectrum when one was asked for (result.json ``psd.missing``).
    spectra_missing: str | None = None
    #: The ADEV before the spectral lines were removed (``--remove-lines``), None otherwise.
    result_with_lines: AllanResult | None = None
    #: Per axis, the sampling chain read from the lags (:func:`allanrs.sampling_chain`), or
    #: ``{"missing": reason}`` when it could not be (the streaming pass keeps no samples).
    chain: dict[str, Any] = field(default_factory=dict)
    #: (N, k) samples the ADEV was computed from, for the warm-up trim (not written); None when
    #: streamed. For a resampled or split record, the recorded samples at ``samples_fs`` and
    #: ``adev_from(k, taus, n_taus)``, the ADEV without the first ``k`` through the same repair.
    samples: Any = None
    samples_fs: float | None = None
    adev_from: Any = None
    #: Each row of ``samples`` is the mean of this many samples (a streaming pass's block means).
    sample_block: int = 1
    #: The ADEV of the record's second half when the streaming pass computed it (the warm-up
    #: test's settled noise; None: the trim computes it from ``samples`` or ``adev_from``).
    settled: AllanResult | None = None
    #: What the warm-up trim removed (:class:`allanrs.analysis.trim.Trim`, result.json ``trim``).
    trim: Any = None
    #: :class:`allanrs.Stationarity` of the analysed samples (None: see ``stationarity_missing``).
    stationarity: Any = None
    stationarity_missing: str | None = None
    #: :class:`allanrs.analysis.thermal_report.ThermalReport`, None without a temperature channel.
    thermal: Any = None
    #: :class:`allanrs.analysis.vio.VioNumbers`: overbound, record length, measured inflation.
    vio: Any = None
    #: File name → text of the tool configs asked for with ``--format``.
    configs: dict[str, str] = field(default_factory=dict)
    #: ``--estimator``: statistic name → its :class:`AllanResult` (docs/theory.md §18).
    estimators: dict[str, AllanResult] = field(default_factory=dict)
    estimators_source: dict[str, Any] | None = None


def write_csv(result: AllanResult, path: Path, estimators: dict[str, AllanResult] | None = None) -> None:
    """``tau_s, m, n_pairs`` then one ADEV column per axis (unit in the header), CI columns if known;
    per statistic of ``estimators`` (``analyze --estimator``) ``tau_s_<name>`` and one
    ``<name>_<axis>_<unit>`` column per axis on its own τ (rows beyond a grid's end are nan)."""

    def unit_tag(u: str) -> str:
        return u.replace("/", "per").replace("^", "")

    header = ["tau_s", "m", "n_pairs"] + [
        f"adev_{a}_{unit_tag(u)}" if u else f"adev_{a}"
        for a, u in zip(result.axes, result.units, strict=True)
    ]
    cols = [result.tau, result.m, result.n_pairs, result.adev_2d]
    fmt = ["%.9g", "%d", "%d"] + ["%.9e"] * result.n_axes
    if result.ci_low_2d is not None and result.ci_high_2d is not None:
        header += [f"ci_low_{a}" for a in result.axes] + [f"ci_high_{a}" for a in result.axes]
        cols += [result.ci_low_2d, result.ci_high_2d]
        fmt += ["%.9e"] * (2 * result.n_axes)
    extra = {k: v for k, v in (estimators or {}).items() if k != "oadev"}
    rows = max([result.tau.size, *(r.tau.size for r in extra.values())])

    def pad(c: Any) -> np.ndarray:
        c = np.asarray(c, dtype=float)
        c = c.reshape(c.shape[0], -1)
        return np.vstack([c, np.full((rows - c.shape[0], c.shape[1]), np.nan)])

    cols = [pad(c) for c in cols]
    if rows > result.tau.size:  # nan in the m and n_pairs columns too
        fmt[1] = fmt[2] = "%.15g"
    for name, r in extra.items():
        header += [f"tau_s_{name}"] + [
            f"{name}_{a}_{unit_tag(u)}{'_s' if name in ('tdev', 'ttotdev') else ''}" if u else f"{name}_{a}"
            for a, u in zip(r.axes, r.units, strict=True)
        ]
        cols += [pad(r.tau), pad(r.adev_2d)]
        fmt += ["%.9g"] + ["%.9e"] * r.n_axes
    np.savetxt(path, np.hstack(cols), delimiter=",", header=",".join(header), comments="", fmt=fmt)


def estimators_block(a: Analysis) -> dict[str, Any] | None:
    """result.json ``estimators``: per statistic, per axis ``tau``, ``dev``, ``lo``, ``hi``, ``edf``
    (and ``theo_kappa``, the ThêoBR factor, for a Theo1/TheoH curve of ``--theo-bias theobr``)."""
    if not a.estimators:
        return None
    out: dict[str, Any] = {}
    for name, r in a.estimators.items():
        per: dict[str, Any] = {}
        kappa = r.extra.get("theo_kappa", {})
        for ax in r.axes:
            one = r.axis(ax)
            per[ax] = {"tau": one.tau, "dev": one.adev, "lo": one.ci_low, "hi": one.ci_high, "edf": one.edf}
            if ax in kappa:
                per[ax]["theo_kappa"] = kappa[ax]
        out[name] = per
    return out


def _jsonable(x: Any) -> Any:
    if hasattr(x, "to_dict"):
        return _jsonable(x.to_dict())
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def write_json(a: Analysis, path: Path) -> None:
    """result.json: source, timing, ADEV (with units), Kalibr values, model, comparison, warnings,
    still check, quality (metrics and problems), PSD (log bands, settings, lines per axis), trim,
    the overbound (Kalibr field names) and the VIO numbers (record length, measured inflation)."""
    doc = {
        "schema_version": SCHEMA_VERSION,
        "allanrs_version": __version__,
        "source": a.source,
        "timing": {"stamps": a.stamps, "check": a.timing, "repair": a.repair},
        "adev": a.result,
        "kalibr": {**a.kalibr, "units": dict(kalibr_format.UNITS)},
        "comparison": a.axes,
        "warnings": a.warnings,
        "still": a.still,
        "quality": a.quality,
        "psd": a.spectra if a.spectra_missing is None else {"missing": a.spectra_missing},
        "adev_with_lines": a.result_with_lines,
        "sampling_chain": a.chain or None,
        "trim": a.trim,
        "stationarity": stationarity_block.block(a.stationarity, a.stationarity_missing),
        "thermal": a.thermal,
        "overbound": _overbound_block(a.vio),
        "vio": a.vio,
        "estimators": estimators_block(a),
        "estimators_source": a.estimators_source,
    }
    path.write_text(json.dumps(_jsonable(doc), indent=2) + "\n")


def _overbound_block(vio: Any) -> Any:
    """result.json ``overbound``: the Kalibr fields of the overbound, or why there is none."""
    if vio is None:
        return None
    if vio.overbound is None:
        return {"missing": vio.overbound_missing}
    return vio.overbound.to_dict()


def write_yaml(a: Analysis, path: Path) -> None:
    """imu.yaml in Kalibr's format (continuous-time noise densities), per-axis values in comments;
    the quality line, then one ``WARNING:`` line per problem, saying what was done on which axes."""
    k = a.kalibr
    res = a.result
    src = a.source.get("path", a.source.get("format", "?"))
    lines = [
        f"Kalibr IMU noise model written by allanrs {__version__} from {src}; model: best fit",
        "Continuous-time units (Kalibr convention): *_noise_density = white-noise density N,",
        "*_random_walk = rate-random-walk density K (docs/theory.md §3).",
    ]
    lines.append(f"METHOD: {k['method']}")
    lines.append(
        "Value used per field: the rms of the sensor's three axes (the largest is in result.json). Per axis:"
    )
    for ax, v in k.get("axes", {}).items():
        note = " (no +1/2 region: 1σ upper bound)" if v["K_upper_bound"] else f" ± {v['K_sigma']:.2g}"
        lines.append(
            f"  {ax:8s} N = {v['N']:.4e} ± {v['N_sigma']:.2g} ({v['N_from']})  K = {v['K']:.4e}{note}"
            f"  B = {v['B']:.3e} (not in Kalibr)  model {'+'.join(v['terms'])}, "
            f"{'consistent' if v['consistent'] else 'INCONSISTENT'} (p = {v['p_value']:.2g})"
            + ("" if v["kalibr_model"] == "final model" else f"; N, K from {v['kalibr_model']}")
        )
    if a.trim is not None:
        lines.append(a.trim.line())
    if a.quality is not None:
        lines.append(a.quality.summary())
        lines.extend(a.quality.warning_lines())
    else:
        lines.extend(f"WARNING: {w}" for w in a.warnings)

    topic = a.source.get("topic")
    text = kalibr_format.yaml_text(
        {key: k[key] for key in kalibr_format.FIELDS if key in k},
        header=lines,
        rostopic=topic if topic else "/imu0",
        update_rate=res.fs,
    )
    path.write_text(text)
