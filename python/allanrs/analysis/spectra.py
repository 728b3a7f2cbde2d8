"""The spectrum of each axis beside its Allan curve: Welch PSD, log-binned for result.json and
the figure, and the spectral lines (docs/theory.md §13).

``analyze`` computes it from the array the ADEV was computed from (the in-memory path), or the
streaming MCAP pass accumulates it beside the ADEV (:func:`from_stream`): the same estimate, but
no lines — measuring a line needs the samples, which that pass does not keep.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from .. import _core
from ..exceptions import AllanError
from ..spectrum import (
    LineRemoval,
    NarrowbandBump,
    PsdResult,
    SpectralLine,
    bumps_in_bands,
    describe_lines,
    find_lines,
    psd,
    psd_result,
    remove_lines,
)

if TYPE_CHECKING:
    from ..model import NoiseModel

#: Bands per decade of the stored, log-binned PSD.
BANDS_PER_DECADE = 20

#: Smallest peak-to-background ratio of a narrowband bump the diagnosis is told of
#: (:meth:`Spectra.peaks_hz`; docs/theory.md §13.11).
BUMP_MIN_RATIO = 1.3

#: Smallest peak-to-background ratio of a bump looked for where another accelerometer axis of the
#: record holds one (:meth:`Spectra.bumps`; docs/theory.md §13.12).
SHARED_MIN_RATIO = 1.1

#: The axes that share a mount's vibration: the accelerometers (a linear acceleration of the
#: mount reaches each accelerometer axis in the proportion set by its direction; a gyro's bump is
#: its own sensing element's, as the ADIS16405's gyro z at 17-21 Hz).
SHARED_PREFIX = "accel"

#: One log band (20 per decade): how far another axis's bump is widened when looked for.
BAND = 10.0**0.05


def _hz(b: NarrowbandBump) -> str:
    """Where a bump is: its bands' span, or its one band."""
    return f"{b.low_hz:.3g}–{b.high_hz:.3g} Hz" if b.high_hz > b.low_hz else f"{b.freq_hz:.3g} Hz"


def _overlaps(run: NarrowbandBump, other: NarrowbandBump) -> bool:
    """Whether ``run`` reaches into ``other`` widened by one band on either side."""
    return run.low_hz <= other.high_hz * BAND and other.low_hz / BAND <= run.high_hz


@dataclass(frozen=True, repr=False, eq=False)
class Spectra:
    """Welch PSD of every axis, its log-band average, and the lines per axis."""

    psd: PsdResult
    bands: dict[str, Any]
    lines: dict[str, tuple[SpectralLine, ...]] = field(default_factory=dict)
    #: Where the densities come from: "samples" (in memory) or "stream" (the MCAP pass).
    source: str = "samples"
    #: Per axis, the final model's misfit on the spectrum (:func:`model_misfit`), once fitted.
    misfit: dict[str, dict[str, Any]] = field(default_factory=dict)
    #: Per axis whose lines were removed (:func:`without_lines`), what was removed; the PSD is
    #: then that of the samples without them, and ``lines`` those found before.
    removed: dict[str, LineRemoval] = field(default_factory=dict)

    def line_summary(self) -> dict[str, tuple[str, ...]]:
        """The sentences of :func:`allanrs.spectrum.describe_lines` per axis that has any line."""
        out = {}
        for ax, ls in self.lines.items():
            if any(ln.is_line for ln in ls):
                out[ax] = tuple(s for s in describe_lines(ls) if s.startswith("line"))
        return out

    def lines_left(self) -> dict[str, tuple[float, ...]] | None:
        """Per axis, the frequencies (Hz) of the lines still in the samples the fit sees: none
        on an axis whose lines were removed (:func:`without_lines`), else those found — what
        :meth:`allanrs.Comparison.suggest` takes as ``lines_hz`` (a sinusoid only near a line).
        None when the lines were not searched (the streaming pass keeps no samples)."""
        if self.source != "samples":
            return None
        return {
            ax: () if ax in self.removed else tuple(ln.freq_hz for ln in self.lines.get(ax, ()) if ln.is_line)
            for ax in self.psd.axes
        }

    def bumps(self) -> dict[str, tuple[tuple[NarrowbandBump, tuple[str, ...]], ...]]:
        """Per axis, its narrowband bumps (noise, not lines: a resonance's signature;
        :func:`allanrs.spectrum.find_bumps`), each with the other axes it was looked for from:
        first those beyond ``BUMP_MIN_RATIO`` (strongest first, ``()``), then, on an
        accelerometer axis, those at least ``SHARED_MIN_RATIO`` times their background within a
        band of a bump another accelerometer axis holds (``(that axis, ...)``; docs/theory.md
        §13.12)."""
        p, b = self.psd, self.bands
        dens = np.asarray(b["density"])

        def find(j: int, ax: str, **kw: Any) -> tuple[NarrowbandBump, ...]:
            return bumps_in_bands(
                b["freq"], dens[j], b["edf"], p.fs, p.resolution_hz, self.lines.get(ax, ()), **kw
            )

        own = {ax: find(j, ax, min_ratio=BUMP_MIN_RATIO) for j, ax in enumerate(p.axes)}
        out: dict[str, tuple[tuple[NarrowbandBump, tuple[str, ...]], ...]] = {
            ax: tuple((bump, ()) for bump in found) for ax, found in own.items()
        }
        band = BAND
        shared = [ax for ax in p.axes if ax.startswith(SHARED_PREFIX)]
        for j, ax in enumerate(p.axes):
            if ax not in shared:
                continue

            def held(f: float, ax: str = ax) -> bool:  # within a band of a bump of its own
                return any(mine.low_hz <= f * band and f <= mine.high_hz * band for mine in own[ax])

            near = [
                (other, bump)
                for other in shared
                if other != ax
                for bump in own[other]
                if not held(bump.freq_hz)
            ]
            if not near:
                continue
            ranges = [(b.low_hz / band, b.high_hz * band) for _, b in near]
            found = find(j, ax, min_ratio=SHARED_MIN_RATIO, near_hz=ranges)
            # the core keeps a run whose highest band lies in a range, and that band lies in the
            # run: the axes whose widened bump overlaps the run include the one it was found at
            extra = tuple(
                (bump, tuple(dict.fromkeys(o for o, b in near if _overlaps(bump, b)))) for bump in found
            )
            out[ax] = out[ax] + extra
        return out

    def peaks_hz(self) -> dict[str, tuple[float, ...]]:
        """Per axis, the centres (Hz) of the narrowband bumps of :meth:`bumps` — what
        :meth:`allanrs.Comparison.suggest` takes as ``peaks_hz``."""
        return {ax: tuple(bump.freq_hz for bump, _ in found) for ax, found in self.bumps().items()}

    def shared_bump_summary(self) -> dict[str, str]:
        """Per accelerometer axis holding a bump found where another axis has one (:meth:`bumps`),
        a sentence naming it and the other axes' bumps it reaches (their span, widened by one band
        when looked for): ``"narrowband noise at 24 Hz (20.5–28.8 Hz, 1.3× its background), where
        accel_x (20.5 Hz) holds a bump: one vibration of the mount, on more than one
        accelerometer axis"`` (pyulog's sample.ulg; the span is given for a bump over several
        bands); within half
        the fundamental of a line of the axis, a sideband of that line's disturbance (its
        modulation) instead."""
        out = {}
        every = self.bumps()
        for ax, found in every.items():
            lines = [ln.freq_hz for ln in self.lines.get(ax, ()) if ln.is_line]
            half = 0.5 * min(lines) if lines else 0.0
            parts = []
            for bump, seen in found:
                if not seen:
                    continue
                where = [
                    f"{o} ({', '.join(_hz(b) for b, s in every[o] if not s and _overlaps(bump, b))})"
                    for o in seen
                ]
                span = f"{_hz(bump)}, " if bump.high_hz > bump.low_hz else ""
                ratio = f"{bump.peak_ratio:.3g}× its background"
                head = (
                    f"narrowband noise at {bump.freq_hz:.3g} Hz ({span}{ratio}), "
                    f"where {', '.join(where)} {'holds' if len(seen) == 1 else 'hold'} a bump"
                )
                beside = [f for f in lines if abs(bump.freq_hz - f) <= half]
                if beside:
                    near = min(beside, key=lambda f: abs(bump.freq_hz - f))
                    parts.append(f"{head}: beside the line at {near:.3g} Hz, a sideband of its disturbance")
                else:
                    parts.append(f"{head}: one vibration of the mount, on more than one accelerometer axis")
            if parts:
                out[ax] = "; ".join(parts)
        return out

    def to_dict(self) -> dict[str, Any]:
        """The ``psd`` block of result.json: settings, log bands per axis, lines per axis."""
        p, b = self.psd, self.bands
        bumps = self.bumps()
        return {
            "source": self.source,
            "settings": {
                "nperseg": p.nperseg,
                "noverlap": p.noverlap,
                "window": p.window,
                "resolution_hz": p.resolution_hz,
                "n_segments": p.n_segments,
                "n_used": p.n_used,
                "n_samples": p.n_samples,
                "fs_hz": p.fs,
                "enbw_hz": p.enbw_hz,
                "confidence": p.confidence,
                "bands_per_decade": BANDS_PER_DECADE,
            },
            "freq_hz": np.asarray(b["freq"]).tolist(),
            "edf": np.asarray(b["edf"]).tolist(),
            "n_bins": np.asarray(b["n_bins"]).tolist(),
            "axes": {
                ax: {
                    "unit": p.units[j],
                    "density": np.asarray(b["density"][j]).tolist(),
                    "low": np.asarray(b["low"][j]).tolist(),
                    "high": np.asarray(b["high"][j]).tolist(),
                    "lines": [ln.to_dict() for ln in self.lines.get(ax, ())],
                    "line_summary": list(describe_lines(self.lines.get(ax, ()))),
                    "model_misfit": self.misfit.get(ax),
                    "lines_removed": self.removed[ax].to_dict() if ax in self.removed else None,
                    "bumps": [dict(bump.to_dict(), seen_on=list(seen)) for bump, seen in bumps.get(ax, ())],
                }
                for j, ax in enumerate(p.axes)
            },
        }


def bands_of(p: PsdResult, per_decade: int = BANDS_PER_DECADE) -> dict[str, Any]:
    """``p`` averaged over log bands (Rust ``spectrum::bands``): freq, density/low/high
    ``(k, n_bands)``, edf, n_bins."""
    return _bands(p, p.density_2d.T, per_decade)


def _bands(p: PsdResult, rows: npt.ArrayLike, per_decade: int = BANDS_PER_DECADE) -> dict[str, Any]:
    """Densities ``rows`` (one per axis, on the bins of ``p``) averaged over ``p``'s log bands."""
    return dict(
        _core.psd_bands(
            np.ascontiguousarray(rows, dtype=np.float64),
            p.n_samples,
            p.fs,
            nperseg=p.nperseg,
            noverlap=p.noverlap,
            window=p.window,
            per_decade=per_decade,
            confidence=p.confidence,
        )
    )


def model_bands(sp: Spectra, models: Mapping[str, NoiseModel]) -> dict[str, npt.NDArray[np.float64]]:
    """What the log bands of ``sp`` would read, per axis of ``models`` (axis → model), if the
    data followed the model: its expected Welch estimate (:meth:`NoiseModel.expected_psd`, the
    continuous PSD plus its lines seen through the window) averaged over the same bands as the
    measured one (:func:`bands_of`; Rust ``spectrum::bands::band_means``, the same means without
    the intervals, which a model's curve does not draw). Axes of ``models`` that ``sp`` does not
    hold are left out.
    """
    p = sp.psd
    names = [ax for ax in models if ax in p.axes]
    if not names:
        return {}
    expected = np.stack([np.asarray(models[ax].expected_psd(p), dtype=np.float64) for ax in names])
    b = _core.psd_band_means(expected, p.fs, nperseg=p.nperseg, per_decade=BANDS_PER_DECADE)
    return {ax: np.asarray(b["density"][j], dtype=np.float64) for j, ax in enumerate(names)}


def model_misfit(sp: Spectra, models: Mapping[str, NoiseModel]) -> dict[str, dict[str, Any]]:
    """Per axis of ``models``, how far the model's expected bands (:func:`model_bands`) are from
    the measured ones (Rust ``spectrum::misfit``, docs/theory.md §13.8): ``chi2`` over ``n``
    bands (≈ ``n`` for a right model) from ten bins up (below, a random walk's few correlated
    segment values), and the ``ranges`` of bands beyond the family-wise ``threshold`` —
    ``low_hz``, ``high_hz``, ``ratio`` (data / model) and ``z`` of the worst band of each.
    """
    expected = model_bands(sp, models)
    b = sp.bands
    out = {}
    for ax, e in expected.items():
        j = sp.psd.axes.index(ax)
        m = _core.psd_misfit(
            np.ascontiguousarray(b["freq"], dtype=np.float64),
            np.ascontiguousarray(np.asarray(b["density"])[j], dtype=np.float64),
            np.ascontiguousarray(e, dtype=np.float64),
            np.ascontiguousarray(b["edf"], dtype=np.float64),
            min_hz=10.0 * sp.psd.resolution_hz,
        )
        out[ax] = {
            "chi2": float(m["chi2"]),
            "n": int(m["n"]),
            "threshold": float(m["threshold"]),
            "ranges": [dict(r) for r in m["ranges"]],
        }
    return out


def misfit_sentence(axis: str, m: Mapping[str, Any], max_listed: int = 2) -> str:
    """One line on an axis's spectrum misfit: χ² over its bands and the worst ranges."""
    worst = sorted(m["ranges"], key=lambda r: -abs(r["z"]))[:max_listed]
    head = f"psd misfit {axis}: χ² = {m['chi2']:.3g} on {m['n']} bands"
    if not worst:
        return head + ", no band beyond 3σ"
    parts = [
        f"{r['low_hz']:.3g}–{r['high_hz']:.3g} Hz (data {r['ratio']:.2g}× the model, z = {r['z']:+.1f})"
        for r in sorted(worst, key=lambda r: r["low_hz"])
    ]
    return f"{head}; the model misses " + ", ".join(parts)


def spectra(
    samples: npt.ArrayLike, fs: float, axes: Sequence[str], units: Sequence[str], *, lines: bool = True
) -> Spectra:
    """PSD, log bands and (``lines``) the spectral lines of every column of ``samples``."""
    a = np.asarray(samples)
    p = psd(a, fs, axes=axes, units=units)
    found = {}
    if lines:
        found = {ax: find_lines(a, fs, p, axis=j) for j, ax in enumerate(p.axes)}
    return Spectra(psd=p, bands=bands_of(p), lines=found)


def without_lines(
    samples: npt.ArrayLike, fs: float, sp: Spectra, *, block_s: float | None = None
) -> tuple[npt.NDArray[np.float64], Spectra]:
    """``samples`` (``(n, k)``, the array ``sp`` was computed from) with every axis's lines
    removed (:func:`allanrs.spectrum.remove_lines`: steady lines subtracted, wandering series
    followed block by block), and the spectra of the result: its PSD and bands, the lines found
    before, and per axis what was removed (``Spectra.removed``). Axes without a line are left
    as they are.

    >>> import numpy as np, allanrs as ar
    >>> rng = np.random.default_rng(0)
    >>> t = np.arange(200_000) / 100.0
    >>> x = np.column_stack([0.01 * rng.standard_normal(t.size) + 0.02 * np.sin(2 * np.pi * 1.3 * t)])
    >>> sp = ar.analysis.spectra.spectra(x, 100.0, ["accel_x"], ["m/s^2"])
    >>> clean, after = ar.analysis.spectra.without_lines(x, 100.0, sp)
    >>> after.removed["accel_x"].series[0].fundamental_hz.__round__(3), round(float(clean.std()), 4)
    (1.3, 0.01)
    """
    a = np.array(samples, dtype=np.float64, copy=True)
    if a.ndim == 1:
        a = a[:, None]
    p0 = sp.psd
    if a.shape[1] != len(p0.axes):
        raise AllanError(f"`samples` has {a.shape[1]} columns, the spectra {len(p0.axes)} axes")
    removed: dict[str, LineRemoval] = {}
    for j, ax in enumerate(p0.axes):
        found = [ln for ln in sp.lines.get(ax, ()) if ln.is_line]
        if found:
            r = remove_lines(a, fs, found, axis=j, block_s=block_s)
            a[:, j] = r.cleaned
            removed[ax] = r
    if not removed:
        return a, sp
    p = psd(a, fs, axes=p0.axes, units=p0.units)
    return a, Spectra(psd=p, bands=bands_of(p), lines=dict(sp.lines), source=sp.source, removed=removed)


def from_stream(out: Any, axes: Sequence[str], units: Sequence[str]) -> tuple[Spectra | None, str | None]:
    """The spectra of the streaming MCAP pass's ``psd`` entry, and why there are none: ``(None,
    None)`` when no spectrum was asked for, ``(None, reason)`` when the pass could not compute it
    (e.g. fewer samples than one segment). The lines are not measured (the pass keeps no
    samples)."""
    d = out.get("psd")
    if d is None:
        return None, None
    if isinstance(d, str):
        return None, d
    p = psd_result(d, len(axes), axes, units)
    return Spectra(psd=p, bands=bands_of(p), lines={}, source="stream"), None
