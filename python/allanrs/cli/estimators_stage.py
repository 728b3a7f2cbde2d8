"""``analyze --estimator``: the statistics of the estimator family on the samples of the final
ADEV (docs/theory.md §18), for allan.csv, result.json and allan.png; and their use by the
diagnosis (HDEV/OHDEV and MDEV check the candidates they tell apart, docs/theory.md §18.11) and
the fit (TheoH or TOTDEV points at the longest τ, docs/theory.md §18.9)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from .. import _core
from ..analysis.outputs import Analysis
from ..estimate import adev
from ..exceptions import AllanError
from ..result import AllanResult

#: Seconds per (sample · cluster size) of the statistics that cost O(L·m) per τ, measured on two
#: cores (docs/theory.md §18.5, §18.6: MTOT/TTOT/HTOT ≈ 0.8 s per unit of m on 10.8 M samples,
#: Theo1 ≈ 0.02 s), halved for an idle machine; and the most an ``analyze`` run may spend on one.
#: MTOT/TTOT/HTOT cost so only below :data:`_LINES_FROM_M`, Theo1 only below :data:`_THEO_FAST_FROM`.
_SECONDS_PER_SAMPLE_M = {
    "mtotdev": 3.7e-8,
    "ttotdev": 3.7e-8,
    "htotdev": 3.7e-8,
    "theo1": 1e-9,
    "theoh": 1e-9,
}
#: From this cluster size on, MTOT/TTOT/HTOT run the O(L)-per-τ line kernel (docs/theory.md
#: §18.13; ``allan_core::adev::totals::LINES_FROM_M``), ≈ 3.5 s per τ on 10.8 M samples measured
#: on two loaded cores, halved for an idle machine as above: seconds per sample per τ.
_LINES_FROM_M = _core.TOTALS_LINES_FROM_M
_LINES_SECONDS_PER_SAMPLE = {"mtotdev": 1.7e-7, "ttotdev": 1.7e-7, "htotdev": 1.7e-7}
_BUDGET_S = 300.0
#: From this m on, Theo1 runs the spectral kernel (docs/theory.md §18.15; read from the core,
#: ``allan_core::adev::theo_fast::FAST_FROM``): per τ ≈ 1.2 s on 10.8 M samples (one FFT of
#: 2²⁴ points, measured on two cores) plus its end terms, ≈ 2e-9 s per m·log₂²m (measured ≈ 1.3e-9
#: on 10⁶ samples, more at m ≈ 7·10⁶ where the FFTs leave the cache).
_THEO_FAST_FROM = _core.THEO_FAST_FROM
_THEO_SECONDS_PER_SAMPLE = 1.2e-7
_THEO_ENDS_SECONDS = 2e-9

#: The statistics the diagnosis uses as checks of its candidates (docs/theory.md §18.11).
CHECKS = ("hdev", "ohdev", "mdev")
#: The statistics whose longest-τ points the fit may use, in order of preference (§18.9).
LONG_TAU = ("theoh", "totdev")


def refuse_if_too_slow(est: str, n: int, taus: tuple[str, int]) -> None:
    """A one-line error when ``est`` on ``n`` samples of the grid ``taus`` would take longer
    than :data:`_BUDGET_S` (the cost laws of docs/theory.md §18.5, §18.6, §18.13, §18.15, on the
    cluster sizes the estimator itself would use: ``_core.family_sizes``)."""
    rate = _SECONDS_PER_SAMPLE_M.get(est)
    if rate is None or n < 10:
        return
    name, n_taus = taus
    try:
        ms = _core.family_sizes(est, n, 1.0, taus_name=name, n_taus=n_taus, stop_ratio=4.0)
    except AllanError:  # too short for it: the computation itself says so
        return
    if est == "theoh":  # OADEV up to T/10 (fast), Theo1 beyond
        ms = [m for m in ms if m > n // 10]
    lines = _LINES_SECONDS_PER_SAMPLE.get(est)
    if est in ("theo1", "theoh"):  # the direct kernel below _THEO_FAST_FROM, the spectral one from it
        seconds = rate * n * sum(m for m in ms if m < _THEO_FAST_FROM)
        big = [m for m in ms if m >= _THEO_FAST_FROM]
        seconds += _THEO_SECONDS_PER_SAMPLE * n * len(big)
        seconds += _THEO_ENDS_SECONDS * sum(m * math.log2(m) ** 2 for m in big)
    elif lines is None:
        seconds = rate * n * sum(ms)
    else:  # the window kernel below _LINES_FROM_M, the line kernel from it
        seconds = rate * n * sum(m for m in ms if m < _LINES_FROM_M)
        seconds += lines * n * sum(1 for m in ms if m >= _LINES_FROM_M)
    if seconds > _BUDGET_S:
        raise AllanError(
            f"--estimator {est} on {n} samples at this τ grid would take about {_duration(seconds)} "
            f"(docs/theory.md §18.5, §18.6, §18.13): give a shorter grid (--taus log:20, decade) "
            f"or compute it from Python on the τ you need (allanrs.adev(..., estimator={est!r}, taus=[...]))"
        )


def _duration(seconds: float) -> str:
    """``12 min`` from a minute on, else ``40 s``."""
    return f"{seconds / 60:.0f} min" if seconds >= 60 else f"{seconds:.0f} s"


def refuse_before_reading(
    path: str, topic: str | None, names: Sequence[str], taus: tuple[str, int], theo_bias: str = "noise"
) -> None:
    """:func:`refuse_if_too_slow` (and, with ``theo_bias="theobr"``, ThêoBR's own cost check,
    ``_core.theobr_check``) on the sample count of the file's header or summary
    (:func:`allanrs.io.count.sample_count`), before the recording is read; nothing when the count
    is not known without reading (it is checked again once read)."""
    if not any(n in _SECONDS_PER_SAMPLE_M for n in names):
        return
    from ..io.count import sample_count

    n = sample_count(path, topic)
    if n is not None:
        refuse(names, n, taus, theo_bias)


def refuse(names: Sequence[str], n: int, taus: tuple[str, int], theo_bias: str) -> None:
    """Every check of a family on ``n`` samples: :func:`refuse_if_too_slow` per statistic, and
    ThêoBR's cost (``--theo-bias theobr``, docs/theory.md §18.16) when Theo1 or TheoH is asked."""
    for est in names:
        refuse_if_too_slow(est, n, taus)
    if theo_bias == "theobr" and {"theo1", "theoh"} & set(names):
        try:
            _core.theobr_check(n)
        except AllanError as e:
            why = str(e).replace("use theo_bias='noise'", "use --theo-bias noise (Howe's factors)")
            raise AllanError(f"--theo-bias theobr on {n} samples: {why}") from None


class Family:
    """The statistics ``names`` of one analysis, each computed once per range of samples
    (the whole record, then the part after a warm-up trim), at the grid ``taus``."""

    def __init__(
        self, a: Analysis, names: Sequence[str], taus: tuple[str, int], theo_bias: str = "noise"
    ) -> None:
        if a.samples is None or a.sample_block != 1:
            raise AllanError("--estimator needs the samples in memory (add --in-memory)")
        self.a, self.names, self.taus, self.theo_bias = a, tuple(names), taus, theo_bias
        self.fs = float(a.samples_fs if a.samples_fs is not None else a.result.fs)
        self._by_start: dict[int, dict[str, AllanResult]] = {}
        #: what the fit and the diagnosis used (result.json ``estimators_source["used"]``)
        self.used: dict[str, Any] = {}
        refuse(self.names, int(a.samples.shape[0]), taus, theo_bias)

    def on(self, start: int) -> dict[str, AllanResult]:
        """Every statistic of the samples from row ``start`` on."""
        if start not in self._by_start:
            x = self.a.samples[start:]
            res, (name, n_taus) = self.a.result, self.taus
            out = {}
            for est in self.names:
                e: Any = "overlapping" if est == "oadev" else est
                bias: Any = self.theo_bias if est in ("theo1", "theoh") else "noise"
                out[est] = adev(
                    x,
                    self.fs,
                    taus=name,
                    n_taus=n_taus,
                    estimator=e,
                    axes=res.axes,
                    units=res.units,
                    theo_bias=bias,
                )
            self._by_start[start] = out
        return self._by_start[start]

    def for_fit(self, r: AllanResult) -> tuple[list[AllanResult], AllanResult | None]:
        """The check curves and the long-τ curve for the fit of ``r`` (the ADEV of the last
        ``r.n_samples`` samples); none when ``r`` is not the ADEV of the samples at hand (a
        record resampled on its timestamps), which :attr:`used` then says."""
        wanted = [n for n in self.names if n in CHECKS or n in LONG_TAU]
        if not wanted:
            return [], None
        n_all = int(self.a.samples.shape[0])
        if r.fs != self.fs or not 0 < r.n_samples <= n_all:
            self.used = {
                "checks": [],
                "long_tau": None,
                "why_not": "the ADEV was computed on the record resampled on its timestamps, the "
                "family on the samples as recorded: they are not curves of the same samples",
            }
            return [], None
        got = self.on(n_all - int(r.n_samples))
        checks = [got[n] for n in self.names if n in CHECKS]
        long = next((got[n] for n in LONG_TAU if n in got), None)
        self.used = {
            "checks": [n for n in self.names if n in CHECKS],
            "long_tau": None if long is None else long.estimator,
        }
        return checks, long


def stage_estimators(a: Analysis, family: Family | None) -> None:
    """Each statistic of ``family`` (``oadev`` is the overlapping estimator) on the samples the
    final ADEV was computed from, after the warm-up trim, at the same grid; ``a.estimators``
    gets the results and ``a.estimators_source`` what they were computed from and what the fit
    and the diagnosis used."""
    if family is None:
        return
    k = a.trim.trimmed_samples if a.trim is not None else 0
    a.estimators.update(family.on(int(k)))
    action = (a.repair or {}).get("action", "none")
    a.estimators_source = {
        "n_samples": int(a.samples.shape[0] - k),
        "fs_hz": family.fs,
        "trimmed_samples": int(k),
        "theo_bias": family.theo_bias,
        "samples": "as recorded, at the fitted mean rate"
        + (
            ""
            if action in ("none", "index", "mean_rate")
            else " (the main ADEV was resampled on the timestamps)"
        ),
        "used": {**family.used, "axes": _used_by_axis(a)},
    }


def _used_by_axis(a: Analysis) -> dict[str, Any]:
    """Per axis: the checks the diagnosis made (candidate, estimator, ΔIC, outcome) and where
    the final fit switched to the long-τ estimator."""
    out = {}
    for x in a.axes:
        checks = [c.to_dict() for s in x.steps for c in s.checks]
        lt = x.final.fit_info.get("long_tau")
        out[x.axis] = {"checks": checks, "long_tau": dict(lt) if lt else None}
    return out


def family_lines(a: Analysis) -> list[str]:
    """The summary lines: what the diagnosis checked with which estimator, and from which τ the
    fit used the long-τ estimator's points (one line per axis that used either)."""
    used = (a.estimators_source or {}).get("used")
    if not used:
        return []
    if used.get("why_not"):
        return [f"estimator family: not used by the fit nor the diagnosis: {used['why_not']}"]
    lines = []
    checks, long = used.get("checks") or [], used.get("long_tau")
    if checks or long:
        what = []
        pairs = {"hdev": "ramp vs rrw", "ohdev": "ramp vs rrw", "mdev": "quantization vs white"}
        if checks:
            what.append("the diagnosis checks " + ", ".join(f"{pairs[c]} with {c}" for c in checks))
        if long:
            what.append(f"the fit uses {long} where its EDF is larger than the OADEV's (the longest τ)")
        lines.append("estimator family: " + "; ".join(what))
    for ax, u in used.get("axes", {}).items():
        parts = [
            f"{c['estimator']} on {c['name']}: {c['outcome']} (ΔIC {c['delta_ic']:+.1f})" for c in u["checks"]
        ]
        lt = u.get("long_tau")
        if lt:
            parts.append(
                f"{lt['estimator']} from τ = {lt['from_tau']:.3g} s ({lt['n_replaced']} points replaced, "
                f"{lt['n_added']} added)"
            )
        if parts:
            lines.append(f"  {ax}: " + "; ".join(parts))
    return lines
