"""The numbers a VIO/INS filter is given, side by side (docs/theory.md §17): the best fit (Kalibr),
the overbound, the measured inflation and the rules of thumb; how long to record; the config
files of the tools (:mod:`allanrs.analysis.vio_configs`).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._utils.units import human_duration
from ..drift import Inflation, inflation
from ..drift.inflation import RULES_OF_THUMB
from ..exceptions import AllanError
from ..model import OverboundSet, RecordLength, overbound, record_length
from ..model import kalibr as kalibr_format
from ..model.overbound import MIN_EDF
from ..result import AllanResult
from . import vio_configs
from .kalibr_rule import kalibr_model
from .pipeline import AxisAnalysis

SENSORS = tuple(kalibr_format.SENSORS.values())  # gyroscope, accelerometer


@dataclass
class VioNumbers:
    """Everything of §17 one run computes (result.json ``overbound``, ``vio``)."""

    overbound: OverboundSet | None = None
    overbound_missing: str | None = None
    records: list[RecordLength] = field(default_factory=list)
    inflation: Inflation | None = None
    inflation_missing: str | None = None
    horizon: tuple[float, float] = (1.0, 30.0)
    target: float = 0.1

    def nk(self, source: dict[str, Any], which: str) -> dict[str, tuple[float, float]]:
        """Per sensor (N, K) of ``which``: ``best`` (the Kalibr values in ``source``),
        ``overbound`` or ``inflated``."""
        if which == "best":
            return {
                s: (source[f"{s}_noise_density"], source[f"{s}_random_walk"])
                for s in SENSORS
                if f"{s}_noise_density" in source
            }
        if which == "overbound" and self.overbound is not None:
            k = self.overbound.kalibr()
            return {
                s: (k[f"{s}_noise_density"], k[f"{s}_random_walk"])
                for s in SENSORS
                if f"{s}_noise_density" in k
            }
        if which == "inflated" and self.inflation is not None:
            return dict(self.inflation.nk_inflated)
        return {}

    def to_dict(self) -> dict[str, Any]:
        """result.json's ``vio`` block (the overbound has its own block)."""
        return {
            "record_length": {
                "target": self.target,
                "terms": [r.to_dict() for r in self.records],
            },
            "inflation": self.inflation
            if self.inflation is not None
            else {"missing": self.inflation_missing},
            "rules_of_thumb": {k: list(v) for k, v in RULES_OF_THUMB.items()},
        }


def vio_numbers(
    analyses: Sequence[AxisAnalysis],
    result: AllanResult,
    kalibr: dict[str, Any],
    samples: Any,
    *,
    horizon: tuple[float, float] = (1.0, 30.0),
    target: float = 0.1,
) -> VioNumbers:
    """The overbound against the Kalibr models, the record length of K and B per axis from the
    final models, and the measured inflation when the samples of all six axes are at hand."""
    out = VioNumbers(horizon=horizon, target=target)
    models = {a.axis: kalibr_model(a, result)[0] for a in analyses}
    try:
        ob = overbound(result, models=models)
        out.overbound = ob if isinstance(ob, OverboundSet) else OverboundSet((ob,), ob.confidence, MIN_EDF)
    except AllanError as exc:
        out.overbound_missing = str(exc)
    duration = result.n_samples / result.fs

    def plan(a: AxisAnalysis) -> list[RecordLength]:
        try:
            return record_length(a.final, fs=result.fs, duration=duration, target=target)
        except AllanError:
            return []  # a model the planner cannot evaluate: no promise for that axis

    # the axes' searches run in Rust without the GIL: side by side, in the axes' order
    with ThreadPoolExecutor(max_workers=max(1, min(len(analyses), os.cpu_count() or 1))) as pool:
        for records in pool.map(plan, analyses):
            out.records += records
    out.inflation, out.inflation_missing = _inflation(result, kalibr, samples, horizon)
    return out


def _inflation(
    result: AllanResult, kalibr: dict[str, Any], samples: Any, horizon: tuple[float, float]
) -> tuple[Inflation | None, str | None]:
    axes = list(result.axes)
    need = [f"{s}_{c}" for s in ("gyro", "accel") for c in "xyz"]
    if samples is None:
        return None, "the samples are not at hand (streamed, resampled or split record)"
    if any(n not in axes for n in need):
        return None, "the strapdown drift needs the three gyro and three accel axes"
    x = np.asarray(samples)
    gyro = x[:, [axes.index(f"gyro_{c}") for c in "xyz"]]
    accel = x[:, [axes.index(f"accel_{c}") for c in "xyz"]]
    nk = VioNumbers().nk(kalibr, "best")
    try:
        return inflation(accel, gyro, result.fs, nk, horizon=horizon), None
    except AllanError as exc:
        return None, str(exc)


def _pair(nk: dict[str, tuple[float, float]], sensor: str) -> str:
    if sensor not in nk:
        return "-"
    n, k = nk[sensor]
    return f"{n:.3e} / {k:.3e}"


def summary_lines(v: VioNumbers, kalibr: dict[str, Any]) -> list[str]:
    """The table of the four answers (best fit, overbound, measured inflation, rules of thumb),
    then one line per axis whose record is too short for K or B."""
    best = v.nk(kalibr, "best")
    rows = [("best fit (Kalibr)", best, "")]
    if v.overbound is not None:
        worst = max(v.overbound, key=lambda o: max(o.N_factor, o.K_factor))
        note = f"{100 * v.overbound.confidence:g} % bound; largest factors on {worst.axis}: " + (
            f"N ×{worst.N_factor:.3g}, K ×{worst.K_factor:.3g}, binding at {worst.binding()}"
        )
        floor = [f"{o.axis} {o.at_fit()}" for o in v.overbound if o.at_fit()]
        if floor:
            note += "; at the best fit, not forced by any τ: " + ", ".join(floor)
        rows.append(("overbound", v.nk(kalibr, "overbound"), note))
    if v.inflation is not None:
        f = v.inflation
        short = {"gyroscope": "gyro", "accelerometer": "accel"}
        note = "; ".join(
            f"{short[s]} N ×{w:.3g}, K ×{k:.3g} (forced by {f.forced_by[s]})"
            for s, (w, k) in f.factors.items()
        )
        rows.append(
            (f"measured inflation {f.horizon[0]:g}–{f.horizon[1]:g} s", v.nk(kalibr, "inflated"), note)
        )
    for name, (fw, fk) in RULES_OF_THUMB.items():
        scaled = {s: (n * fw, k * fk) for s, (n, k) in best.items()}
        note = ""
        if v.inflation is not None:
            r = v.inflation.rules[name][2]
            note = f"{'covers' if r >= 1 else 'does not cover'} the measured drift (min ratio {r:.3g})"
        rows.append((f"rule of thumb {name.split(' (')[0]} ×{fw:g}/×{fk:g}", scaled, note))
    lines = ["VIO noise values, gyro N / K (rad/s/√Hz, rad/s²/√Hz) | accel N / K (m/s²/√Hz, m/s³/√Hz):"]
    for label, nk, note in rows:
        lines.append(
            f"  {label:32s} {_pair(nk, 'gyroscope'):>23s} | {_pair(nk, 'accelerometer'):>23s}"
            + (f"  ({note})" if note else "")
        )
    if v.inflation is None and v.inflation_missing:
        lines.append(f"  measured inflation: not computed ({v.inflation_missing})")
    return lines + record_lines(v.records)


def record_lines(records: Sequence[RecordLength]) -> list[str]:
    """One line per term (K, B) whose record is too short on some axis: the longest need first,
    then the other axes (``*`` where the term was fitted at zero and planned at its 1σ bound)."""
    lines = []
    for term in dict.fromkeys(r.term for r in records):
        short = sorted((r for r in records if r.term == term and r.too_short), key=lambda r: -r.needed_s)
        if not short:
            continue
        top, star = short[0], (lambda r: "*" if r.assumed else "")
        rest = ", ".join(f"{r.axis} {human_duration(r.needed_s)}{star(r)}" for r in short[1:])
        line = (
            f"record length: {top.symbol} ({term}) to {100 * top.target:.3g} % (1σ) needs "
            f"{human_duration(top.needed_s)} on {top.axis}{star(top)} (this {human_duration(top.duration_s)} "
            f"record: {100 * top.current:.3g} %)" + (f"; {rest}" if rest else "")
        )
        if any(r.assumed for r in short):
            line += f" (* planned at the 1σ bound of a {top.symbol} fitted at zero)"
        lines.append(line)
    return lines


def config_texts(
    v: VioNumbers,
    kalibr: dict[str, Any],
    formats: Sequence[str],
    fs: float,
    *,
    model: str = "overbound",
    rostopic: str = "/imu0",
) -> dict[str, str]:
    """File name → text of each format but ``kalibr`` (imu.yaml is written by the outputs);
    ``kalibr-overbound`` always carries the overbound, the other tools ``model``."""
    out = {}
    for fmt in formats:
        if fmt == "kalibr":
            continue
        which = "overbound" if fmt == "kalibr-overbound" else model
        nk = v.nk(kalibr, which)
        if not nk:
            raise AllanError(f"--format {fmt}: no {which} values in this run ({_why(v, which)})")
        label = {
            "best": "best fit (Kalibr values of the diagnosed model)",
            "overbound": f"overbound (ADEV above the {_confidence(v)} upper confidence bound at every tau)",
            "inflated": "inflated (best fit scaled to cover the measured strapdown drift)",
        }[which]
        best = v.nk(kalibr, "best")
        header = [f"best fit for comparison: {s} N = {n:.4e}, K = {k:.4e}" for s, (n, k) in best.items()]
        out[vio_configs.FILES[fmt]] = vio_configs.config_text(
            fmt, nk, fs, model=f"model: {label}", header=header, rostopic=rostopic
        )
    return out


def _confidence(v: VioNumbers) -> str:
    return f"{100 * v.overbound.confidence:g} %" if v.overbound is not None else "?"


def _why(v: VioNumbers, which: str) -> str:
    if which == "overbound":
        return v.overbound_missing or "no overbound"
    if which == "inflated":
        return v.inflation_missing or "no measured inflation"
    return "no Kalibr values"
