"""The quality of a whole-recording analysis: what was repaired, left out, bounded or does not fit.

:func:`assess` collects, in one place, every problem of an ``analyze`` run — from the timing
repair (rows filled across short gaps, gaps that split the record, defects left unrepaired), the
still check (moving intervals cut away, an implausible unit), the per-axis verdict of the final
model, the Kalibr values (a rate random walk the curve does not resolve), the reader (a truncated
file, rows sorted or left out) and the comparison (τ points skipped for a non-finite ADEV) — and
the metrics behind them, which are reported even when nothing is wrong. Each :class:`Problem` has
a code, the axes it concerns and one sentence saying what was done about it; the command line
writes them into every output (``result.json``'s ``quality`` block, ``imu.yaml``'s header, the
summary, one ``WARNING:`` line each on stderr) and fails on any of them with ``--strict``.

>>> p = Problem("k_not_resolved", ("gyro_z",), "K not resolved on gyro_z: its 1σ upper bound is used")
>>> p
Problem(k_not_resolved [gyro_z]: K not resolved on gyro_z: its 1σ upper bound is used)
>>> Quality({}, (p,)).warning_lines()
['WARNING: K not resolved on gyro_z: its 1σ upper bound is used']
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from .._utils.words import percent
from ..diagnose import P_REJECT
from ..result import AllanResult
from .kalibr_rule import k_not_resolved, n_not_resolved
from .pipeline import AxisAnalysis

#: Rows filled across short gaps above this fraction of the grid are a problem. A filled row
#: carries the local mean rate, not measured noise, so a fraction f of filled rows lowers the
#: white-noise AVAR by about f (tests/test_cli_quality.py measures it on a real ULog's stamps):
#: 1 % (0.5 % in ADEV) is well inside the χ² interval of any point, 25 % is not.
FILLED_LIMIT = 0.01

#: Terms whose hump on the Allan curve a periodic line and narrowband noise both make: only the
#: spectrum tells a sinusoid from a resonance (docs/theory.md §13), and its peaks feed the
#: diagnosis' candidates.
NARROWBAND_TERMS = ("sinusoid", "resonance")


@dataclass(frozen=True)
class Problem:
    """One problem of an analysis: a code, the axes it concerns, what was done (one sentence)."""

    code: str
    axes: tuple[str, ...]
    message: str

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python copy (for result.json)."""
        return {"code": self.code, "axes": list(self.axes), "message": self.message}

    def __repr__(self) -> str:
        return f"Problem({self.code} [{', '.join(self.axes)}]: {self.message})"


@dataclass(frozen=True)
class Quality:
    """The metrics of an analysis (always) and its problems (none when all is well)."""

    metrics: dict[str, Any]
    problems: tuple[Problem, ...] = ()

    @property
    def ok(self) -> bool:
        """True when no problem was found."""
        return not self.problems

    def warning_lines(self) -> list[str]:
        """One ``WARNING: ...`` line per problem (the command line's stderr)."""
        return [f"WARNING: {p.message}" for p in self.problems]

    def summary(self) -> str:
        """One line: the main metrics, then the problems' codes and axes."""
        m = self.metrics
        s, g, st = m.get("samples") or {}, m.get("gaps") or {}, m.get("still") or {}
        axes = m.get("axes", {})
        parts = []
        if s:
            parts.append(f"{s['filled']} of {s['rows']} rows filled ({100 * s['filled_fraction']:.3g} %)")
            if s["resampled"]:
                parts.append("all rows resampled")
        if g:
            parts.append(f"{g['count']} gap(s) ({g['split']} split, {g['filled']} filled)")
        parts.append(f"still check: {st.get('verdict', 'not run')}")
        n_ok = sum(1 for v in axes.values() if v["consistent"])
        parts.append(f"final model consistent on {n_ok} of {len(axes)} axes")
        if self.ok:
            tail = "no problem found"
        else:
            n = len(self.problems)
            tail = f"{n} problem{'' if n == 1 else 's'}: " + ", ".join(
                f"{p.code} ({', '.join(p.axes)})" if p.axes else p.code for p in self.problems
            )
        return "quality: " + ", ".join(parts) + "; " + tail

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python copy: ``ok``, ``n_problems``, ``problems``, ``metrics``."""
        return {
            "ok": self.ok,
            "n_problems": len(self.problems),
            "problems": [p.to_dict() for p in self.problems],
            "metrics": self.metrics,
        }

    def __repr__(self) -> str:
        return "\n".join([f"Quality({self.summary()})", *(f"  {p!r}" for p in self.problems)])


def _plural(n: int, word: str) -> str:
    return f"{n} {word}{'' if n == 1 else 's'}"


def _axes_text(axes: Sequence[str]) -> str:
    return ", ".join(axes)


def assess(
    result: AllanResult,
    axes: Sequence[AxisAnalysis],
    kalibr: Mapping[str, Any],
    *,
    timing: Any = None,
    repair: Mapping[str, Any] | None = None,
    still: Mapping[str, Any] | None = None,
    source: Mapping[str, Any] | None = None,
    stamps: Mapping[str, Any] | None = None,
    notes: Sequence[str] = (),
    spectrum_missing: str | None = None,
) -> Quality:
    """The :class:`Quality` of an analysis: its metrics and every problem, in a fixed order
    (timing, still check, reader, per-axis model, Kalibr values, other notes).

    ``timing`` is the :class:`~allanrs.timing.TimingReport` (with its ``repair`` report),
    ``repair`` what the repair decided (``mode``, ``action``, ...), ``still`` the still-check
    block of result.json, ``source`` and ``stamps`` what the reader reported, ``kalibr`` the
    output of :func:`allanrs.analysis.kalibr`, ``notes`` further warnings (one problem each),
    ``spectrum_missing`` why the run has no spectrum (None when it has one).
    """
    src = source or {}
    names = tuple(result.axes)
    metrics: dict[str, Any] = {}
    problems: list[Problem] = []
    problems += _timing(result, timing, repair or {}, names, metrics)
    problems += _still(still, names, metrics)
    problems += _source(src, stamps, result, names, metrics)
    problems += _models(axes, kalibr, result, metrics)
    problems += _spectrum(axes, spectrum_missing)
    problems += [Problem("note", (), n) for n in notes]  # a library warning names no axis
    return Quality(metrics, tuple(problems))


def _timing(
    result: AllanResult, t: Any, r: Mapping[str, Any], names: tuple[str, ...], metrics: dict[str, Any]
) -> list[Problem]:
    """Rows filled or resampled, gaps split or filled, defects left unrepaired, a rate that moved."""
    out: list[Problem] = []
    if t is None:
        return out
    rep = t.repair
    action = r.get("action", "none")
    rows = int(rep.n_out) if rep is not None else int(result.n_samples)
    filled = round(rep.filled_time_s * result.fs) if rep is not None else 0
    frac = filled / rows if rows else 0.0
    metrics["samples"] = {
        "rows": rows,
        "samples_in": int(rep.n_in) if rep is not None else int(t.n_samples),
        "filled": filled,
        "filled_fraction": frac,
        "resampled": action == "resample",
        "resampled_fraction": 1.0 if action == "resample" else 0.0,
        "duplicates_merged": 0 if rep is None else int(rep.duplicates_dropped + rep.duplicates_merged),
        "repair_action": action,
    }
    split = int(rep.gaps_split) if rep is not None else 0
    metrics["gaps"] = {
        "count": int(t.n_gaps),
        "longest_s": float(t.longest_gap_s) if t.n_gaps else 0.0,
        "missing_time_s": float(t.missing_time_s),
        "split": split,
        "filled": int(rep.gaps_filled) if rep is not None else 0,
        "segments": int(rep.n_segments) if rep is not None else 1,
    }
    if frac > FILLED_LIMIT:
        out.append(
            Problem(
                "filled",
                names,
                f"{filled} of {rows} rows ({100 * frac:.3g} %) were filled across "
                f"{_plural(rep.gaps_filled, 'short gap')} (longest {1e3 * t.longest_gap_s:.4g} ms) "
                f"with the local mean rate on every axis ({_axes_text(names)}): they carry no measured "
                f"noise, so the white-noise AVAR (and N²) is low by about {100 * frac:.2g} %",
            )
        )
    if split:
        out.append(
            Problem(
                "gaps_split",
                names,
                f"{_plural(split, 'gap')} longer than 4 sample periods (longest "
                f"{t.longest_gap_s:.4g} s, {rep.split_time_s:.4g} s missing in all) split the record "
                f"into {rep.n_segments} segments on every axis ({_axes_text(names)}): no difference "
                "spans a gap, and the longest τ is that of the longest segment",
            )
        )
    if action == "none" and t.defects:
        why = (
            "--repair none"
            if r.get("mode") == "none"
            else f"the first {r.get('head_samples')} samples looked clean"
        )
        out.append(
            Problem(
                "timing_unrepaired",
                names,
                f"timestamps: {', '.join(t.defects)} ({t.n_gaps} gaps, {t.n_duplicates} duplicates, "
                f"{t.n_out_of_order} backward steps) not repaired ({why}); the estimator assumed uniform "
                "sampling; use --repair resample",
            )
        )
    ppm = r.get("rate_discrepancy_ppm") or 0.0
    if math.isfinite(ppm) and abs(ppm) > 1000:
        out.append(
            Problem(
                "rate_changed",
                names,
                f"the rate fitted on the first {r.get('head_samples')} samples differs from the whole "
                f"record's by {ppm:+.0f} ppm (τ is off by that much): the clock changes rate",
            )
        )
    return out


def _still(still: Mapping[str, Any] | None, names: tuple[str, ...], metrics: dict[str, Any]) -> list[Problem]:
    """Moving intervals cut away, and the unit hints of the still check."""
    if still is None:
        metrics["still"] = {"verdict": "not run"}
        return []
    cut = still.get("analysed") == "longest still interval"
    metrics["still"] = {
        "verdict": "moved" if not still["still"] else "still",
        "moving_fraction": still["moving_fraction"],
        "moving_intervals": len(still["moving"]),
        "moving": list(still["moving"]),
        "analysed": still.get("analysed"),
        "interval_s": still.get("interval_s"),
    }
    out = []
    if cut:
        lo, hi = still["interval_s"]
        out.append(
            Problem(
                "moved",
                names,
                f"the IMU moved during {percent(still['moving_fraction'])} of the record "
                f"({_plural(len(still['moving']), 'moving interval')}): only the longest still "
                f"interval, {hi - lo:.1f} s at {lo:.1f}–{hi:.1f} s, was analysed on every axis",
            )
        )
    for code, w in still.get("unit_warnings") or ():
        sensor = "gyro" if code == "gyro_unit" else "accel"
        these = tuple(a for a in names if a.startswith(sensor)) or names
        unit = "rad/s" if sensor == "gyro" else "m/s^2"
        out.append(Problem(code, these, f"{w}; {_axes_text(these)} analysed as {unit}"))
    return out


def _source(
    src: Mapping[str, Any],
    stamps: Mapping[str, Any] | None,
    result: AllanResult,
    names: tuple[str, ...],
    metrics: dict[str, Any],
) -> list[Problem]:
    """What the reader left out, sorted or could not read."""
    metrics["reader"] = {
        "truncated": src.get("truncated"),
        "rows_out_of_order": int(src.get("rows_out_of_order") or 0),
        "rows_without_accel": int(src.get("n_rows_without_accel") or 0),
    }
    n = stamps["n"] if stamps else result.n_samples
    return [Problem(code, names, msg) for code, msg in source_messages(src, n)]


def source_messages(src: Mapping[str, Any], n_samples: int) -> list[tuple[str, str]]:
    """(code, sentence) of what the reader left out, sorted or could not read (counted in ``src``)."""
    out = []
    if src.get("truncated"):
        out.append(
            (
                "truncated",
                f"file truncated ({src['truncated']}): analysed the {n_samples} samples before that point",
            )
        )
    if src.get("rows_out_of_order"):
        out.append(
            (
                "rows_sorted",
                f"{_plural(src['rows_out_of_order'], 'backward time step')} in the file: "
                "the rows were sorted by time",
            )
        )
    if src.get("n_rows_without_accel"):
        out.append(
            (
                "rows_left_out",
                f"{_plural(src['n_rows_without_accel'], 'sensor_combined row')} without a new accelerometer "
                "sample left out",
            )
        )
    return out


def _models(
    axes: Sequence[AxisAnalysis], kalibr: Mapping[str, Any], result: AllanResult, metrics: dict[str, Any]
) -> list[Problem]:
    """Per axis: the final model's verdict, τ points skipped, K bounded, terms not resolved."""
    per = kalibr.get("axes", {})
    by_axis: dict[str, Any] = {}
    for a in axes:
        s = a.final_comparison.stats
        k = per.get(a.axis, {})
        by_axis[a.axis] = {
            "final_model": list(a.final.terms),
            "added": list(a.added),
            "consistent": bool(a.final_comparison.consistent),
            "p_value": float(a.final_comparison.p_value),
            "K_upper_bound": bool(k.get("K_upper_bound", False)),
            "K_resolved": bool(k.get("K_resolved", True)),
            "flicker": k.get("flicker"),
            "not_resolved": [lo.term for lo in a.left_out],
            "tau_range": None if a.tau_range is None else list(a.tau_range),
            "skipped_points": {
                key[2:]: int(s.get(key, 0)) for key in ("n_nonfinite", "n_outside", "n_low_edf")
            },
        }
    metrics["axes"] = by_axis
    out = []
    bad = [a for a in axes if not a.final_comparison.consistent]
    if bad:
        each = "; ".join(
            f"{a.axis} ({'+'.join(a.final.terms)}: {why_inconsistent(a.final_comparison)})" for a in bad
        )
        out.append(
            Problem(
                "inconsistent",
                tuple(a.axis for a in bad),
                "the final noise model does not describe the measured curve within its uncertainty "
                f"on {each}: its N and K are written as fitted, and the misfit per τ is in result.json",
            )
        )
    nan = [a for a in axes if a.final_comparison.stats.get("n_nonfinite", 0)]
    if nan:
        each = ", ".join(f"{a.axis} ({a.final_comparison.stats['n_nonfinite']})" for a in nan)
        out.append(
            Problem(
                "nan_points",
                tuple(a.axis for a in nan),
                f"τ points with a non-finite ADEV were skipped by the comparison on {each}",
            )
        )
    for unit in dict.fromkeys(v["unit"] for v in per.values()):  # in the axes' order, per sensor
        these = {ax: v for ax, v in per.items() if v["unit"] == unit}
        bad_k = tuple(ax for ax, v in these.items() if not v["K_resolved"])
        if bad_k:
            out.append(Problem("k_not_resolved", bad_k, k_not_resolved(these, result)))
        bad_n = tuple(ax for ax, v in these.items() if not v["N_resolved"])
        if bad_n:
            out.append(Problem("n_not_resolved", bad_n, n_not_resolved(these)))
    return out


def narrowband_named(axes: Sequence[AxisAnalysis]) -> list[str]:
    """Per axis, the narrowband terms (:data:`NARROWBAND_TERMS`) the diagnosis added, with their
    f0: ``"gyro_z sinusoid at 7.57 Hz"``."""
    out = []
    for a in axes:
        for t in a.added:
            if t in NARROWBAND_TERMS:
                f0 = a.final.params.get(f"{t}_frequency", math.nan)
                out.append(f"{a.axis} {t} at {f0:.3g} Hz")
    return out


def no_spectrum_line(missing: str) -> str:
    """The summary line of a run without a spectrum: what the diagnosis cannot do then."""
    return (
        f"spectrum: none ({missing}): the diagnosis reads narrowband terms off the Allan curve alone "
        "and cannot tell a periodic line (sinusoid) from a resonance or narrowband bump"
    )


def _spectrum(axes: Sequence[AxisAnalysis], missing: str | None) -> list[Problem]:
    """Without a spectrum, a sinusoid or resonance the diagnosis added is a guess between the two:
    the PSD's peaks, which tell them apart, did not feed its candidates."""
    named = narrowband_named(axes)
    if missing is None or not named:
        return []
    which = tuple(dict.fromkeys(x.split(" ", 1)[0] for x in named))
    return [
        Problem(
            "no_spectrum",
            which,
            f"no spectrum ({missing}): the diagnosis added {', '.join(named)} from the Allan curve alone, "
            "which cannot tell a periodic line from a resonance or narrowband bump; the models and their "
            "N and K are written as fitted — run with the spectrum to check them",
        )
    ]


def why_inconsistent(c: Any) -> str:
    """Why a :class:`~allanrs.diagnose.Comparison` is inconsistent, in the rule's own terms
    (crates/allan-core/src/model/diagnose/mod.rs: p < :data:`~allanrs.diagnose.P_REJECT`, or a
    misfit τ range beyond the family-wise threshold): the p-value when it rejects, each
    range of largest |residual| beyond the threshold (and how many there are); p is always quoted.

    >>> from types import SimpleNamespace as NS
    >>> r = NS(significant=True, tau_lo=0.05, tau_hi=0.2, max_abs=4.4, side="model too low")
    >>> why_inconsistent(NS(p_value=0.13, significant_ranges=(r,), stats={"range_threshold": 3.4}))
    'misfit at τ = 0.05–0.2 s (model too low: |z| = 4.4 > 3.4, the family-wise 1 % threshold) and p = 0.13'
    """
    parts = []
    sig = c.significant_ranges
    if sig:  # the largest shown, with the count
        r = max(sig, key=lambda r: r.max_abs)
        more = f", {len(sig)} such ranges in all" if len(sig) > 1 else ""
        parts.append(
            f"misfit at τ = {r.tau_lo:.3g}–{r.tau_hi:.3g} s ({r.side}: |z| = {r.max_abs:.2g} > "
            f"{c.stats['range_threshold']:.2g}, the family-wise {100 * P_REJECT:g} % threshold{more})"
        )
    p = float(c.p_value)
    parts.append(f"p = {p:.2g} < {P_REJECT:g}" if p < P_REJECT else f"p = {p:.2g}")
    return " and ".join(parts)
