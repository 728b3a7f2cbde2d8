"""The thermal part of a whole-recording analysis: when the recording has a temperature channel,
the bias-versus-temperature fit (:func:`allanrs.thermal_fit`), its findings, the PX4 ``TC_*``
lines of the fit and, for a PX4 ULog, the vehicle's own ``TC_*`` validated against the record
(docs/theory.md §16)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..exceptions import AllanError
from ..io.recording import ImuRecording
from ..thermal import Px4Validation, ThermalFit, thermal_fit, validate_px4
from ..thermal.fit import MIN_BLOCKS_FOR_CLAIM, p_bound
from ..thermal.px4 import named_sensors, significant_sensors
from .quality import Problem

#: File written next to result.json when the fit has PX4-named axes.
PARAMS_FILE = "px4_thermal.params"


@dataclass(frozen=True, repr=False, eq=False)
class ThermalReport:
    """``fit`` (None when it could not be made: ``missing`` says why), the vehicle's TC_*
    ``validation`` (PX4 ULogs only) and the parameter file text: None without gyro_/accel_ axes,
    or when no sensor has an axis with a significant temperature dependence (``params_skipped``
    says why); a sensor without one is left out of the file (``params_left_out``)."""

    fit: ThermalFit | None
    missing: str | None = None
    validation: Px4Validation | None = None
    validation_error: str | None = None
    params_text: str | None = None
    #: Why the parameter file was not written (None when written, or without PX4-named axes).
    params_skipped: str | None = None
    #: PX4 sensors left out of the written file: no significant temperature dependence.
    params_left_out: tuple[str, ...] = ()
    #: (N, k) fitted thermal offset of every axis at every sample (the polynomial at the sample
    #: temperatures, that of the next reading where there is none), for the joint ranking.
    offset: np.ndarray | None = None

    def ranked_axis(self, axis: str, n: int) -> tuple[RankedThermal | None, np.ndarray | None]:
        """The thermal entry of ``axis`` for :mod:`allanrs.analysis.ranking` and its signal, or
        ``(None, None)`` (no fit, no such axis, or not ``n`` samples)."""
        if self.fit is None or self.offset is None or self.offset.shape[0] != n:
            return None, None
        names = [a.axis for a in self.fit.axes]
        if axis not in names:
            return None, None
        j = names.index(axis)
        a = self.fit.axes[j]
        found = [f for f in self.fit.findings() if f.startswith(f"temperature-driven bias on {axis}:")]
        return RankedThermal(a.significant, a.degree, found[0] if found else ""), self.offset[:, j]

    def lines(self) -> list[str]:
        """Summary lines: one per sensor, the vehicle's TC_* verdict, the findings."""
        if self.fit is None:
            return [f"thermal: not fitted ({self.missing})"]
        out = self.fit.summary_lines()
        found = self.fit.findings()
        if found:  # the first one in full: cause and fix are the same for every axis
            out.append(found[0] + (f" (and {len(found) - 1} more axes)" if len(found) > 1 else ""))
        if self.params_skipped:
            out.append(f"PX4 thermal parameters: {PARAMS_FILE} not written ({self.params_skipped})")
        elif self.params_text and self.params_left_out:
            out.append(
                f"PX4 thermal parameters: {PARAMS_FILE} without {' and '.join(self.params_left_out)} "
                "(no significant temperature dependence on any of its axes)"
            )
        if self.validation is not None:
            out.append(self.validation.line())
        elif self.validation_error:
            out.append(f"PX4 TC_* parameters: not checked ({self.validation_error})")
        return out

    def to_dict(self) -> dict[str, Any]:
        """result.json's ``thermal`` block."""
        if self.fit is None:
            return {"missing": self.missing}
        d = self.fit.to_dict()
        d["px4_vehicle"] = self.validation.to_dict() if self.validation is not None else None
        if self.validation_error:
            d["px4_vehicle_error"] = self.validation_error
        d["params_file"] = PARAMS_FILE if self.params_text else None
        d["params_file_skipped"] = self.params_skipped
        d["params_file_left_out"] = list(self.params_left_out)
        return d


@dataclass(frozen=True)
class RankedThermal:
    """What the joint ranking needs of one axis' thermal fit."""

    significant: bool
    degree: int
    finding: str


def _offset(f: ThermalFit, temperature: np.ndarray) -> np.ndarray:
    """The fitted offsets at every sample; a sample without a temperature takes the next one's
    (the last one's after the last)."""
    c = np.asarray(temperature, dtype=np.float64)
    ok = np.isfinite(c)
    if not ok.all() and ok.any():
        idx = np.arange(c.size)
        c = c[ok][np.clip(np.searchsorted(idx[ok], idx), 0, ok.sum() - 1)]
    return f.offset(c)


def thermal_report(rec: ImuRecording) -> ThermalReport | None:
    """The thermal report of ``rec`` (None when it has no temperature channel)."""
    if rec.temperature is None:
        return None
    try:
        f = thermal_fit(rec)
    except AllanError as exc:
        return ThermalReport(None, missing=str(exc))
    val, err = None, None
    if rec.source.get("format") == "ulog":
        try:
            val = validate_px4(rec)
        except AllanError as exc:
            err = str(exc)
    text, skipped, left_out = _params(f, val)
    off = _offset(f, rec.temperature)
    return ThermalReport(
        f,
        validation=val,
        validation_error=err,
        params_text=text,
        params_skipped=skipped,
        params_left_out=left_out,
        offset=off,
    )


def _params(f: ThermalFit, val: Px4Validation | None) -> tuple[str | None, str | None, tuple[str, ...]]:
    """(file text, why it is not written, sensors left out) of the PX4 ``TC_*`` export: only
    the sensors with a significant axis are written, and no file when there is none."""
    named = named_sensors(f)
    if not named:  # axes not named gyro_*/accel_*: no PX4 file, nothing to explain
        return None, None, ()
    keep = significant_sensors(f)
    if not keep:
        n = int(f.blocks.get("t_s", np.zeros(0)).size)
        rng = f"{f.t_min:.2f}–{f.t_max:.2f} °C"
        if n < MIN_BLOCKS_FOR_CLAIM:
            why = (
                f"nothing to compensate: {n} temperature blocks over {rng}, "
                f"no thermal claim under {MIN_BLOCKS_FOR_CLAIM} blocks"
            )
        else:
            why = f"nothing to compensate: no axis has a significant temperature dependence over {rng}"
        return None, why, ()
    ids = {}
    if val is not None:
        ids = {s: d["device_id"] for s, d in val.sensors.items() if d.get("device_id") is not None}
    text = f.px4_params(device_ids=ids, sensors=keep)
    return text, None, tuple(s for s in named if s not in keep)


def problems(report: ThermalReport | None) -> list[Problem]:
    """One ``temperature_driven`` problem per sensor with a significant temperature dependence
    (the Wald test of :func:`allanrs.thermal_fit`): its axes, the bias change over the
    temperature span and what was done — the noise analysed as recorded, uncompensated — with
    the compensation the run wrote."""
    if report is None or report.fit is None:
        return []
    f = report.fit
    groups = [sig for axs in f.by_sensor().values() if (sig := [a for a in axs if a.significant])]
    where = (
        f"{PARAMS_FILE} and result.json's thermal block"
        if report.params_text
        else "result.json's thermal block"
    )
    out = []
    for axs in groups:
        change = ", ".join(f"{a.axis} {a.span:+.3g} {a.unit}" for a in axs)
        p = p_bound(max(a.p_value for a in axs))
        both = (
            "; the temperature follows time (monotonic), so a thermal drift and a random walk cannot "
            "be told apart"
            if f.collinear
            else ""
        )
        out.append(
            Problem(
                "temperature_driven",
                tuple(a.axis for a in axs),
                f"temperature-driven bias on {', '.join(a.axis for a in axs)} ({p}) over "
                f"{f.t_min:.1f}–{f.t_max:.1f} °C: the bias changes by {change} over the span; the noise "
                f"was analysed uncompensated (a drift that follows the temperature is read as rate random "
                f"walk or ramp{both}) — the fitted compensation is in {where}",
            )
        )
    return out
