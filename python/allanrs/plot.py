"""matplotlib figures (matplotlib is imported lazily, on first use)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from collections.abc import Sequence

    from matplotlib.figure import Figure

    from .model import NoiseModel
    from .result import AllanResult


def _pyplot() -> Any:
    import matplotlib

    if matplotlib.get_backend().lower() not in ("agg", "module://matplotlib_inline.backend_inline"):
        try:
            import matplotlib.pyplot as plt
        except ImportError:  # pragma: no cover - headless without a GUI toolkit
            matplotlib.use("Agg")
            import matplotlib.pyplot as plt
        return plt
    import matplotlib.pyplot as plt

    return plt


def drift(prediction: Any = None, measurement: Any = None, path: str | None = None) -> Figure:
    """Log-log dead-reckoning error vs time: predicted terms and total, measured RMS and band.

    One panel per channel (tilt when a gyro is involved, horizontal velocity, position). The
    prediction's total is a solid line and each term a thin dashed line; the measurement is a
    dotted line with its confidence band shaded. Either argument may be ``None``. With
    ``path`` the figure is saved and closed.

    Examples
    --------
    >>> import allanrs as ar
    >>> p = ar.drift.predict({"white": 3.3e-4, "rrw": 3e-5}, {"white": 3e-5}, t=[0.1, 1.0, 10.0])
    >>> fig = ar.plot.drift(p)
    >>> [a.get_ylabel() for a in fig.axes]
    ['tilt [rad]', 'velocity [m/s]', 'position [m]']
    """
    from ._plot_drift import drift_figure

    return drift_figure(prediction, measurement, path)


def _finish(fig: Figure, path: str | None) -> Figure:
    """Save ``fig`` to ``path`` (format by extension) and close it, when a path is given."""
    if path is not None:
        if str(path).lower().endswith(".png"):  # zlib level 1: ~1.3x larger, encoded ~5x faster
            fig.savefig(path, dpi=120, pil_kwargs={"compress_level": 1})
        else:
            fig.savefig(path, dpi=120)
        if fig.canvas.manager is not None:  # a pyplot figure: release it
            _pyplot().close(fig)
    return fig


def _new_figure(path: str | None, figsize: tuple[float, float]) -> Figure:
    """A pyplot figure for interactive use (``path`` None), else a bare Agg figure: no pyplot
    import, no backend resolution, nothing registered that would need closing."""
    if path is None:
        return _pyplot().figure(figsize=figsize)
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure as _Figure

    fig = _Figure(figsize=figsize)
    FigureCanvasAgg(fig)
    return fig


_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def _pow10_label(v: float, _pos: object = None) -> str:
    """``1e-3`` → ``10⁻³``, ``2e-4`` → ``2×10⁻⁴`` (plain Unicode: no mathtext parser)."""
    if not (v > 0 and np.isfinite(v)):
        return ""
    e = int(np.floor(np.log10(v) + 1e-9))
    mant = v / 10.0**e
    power = "10" + str(e).translate(_SUPERSCRIPT)
    return power if abs(mant - 1) < 1e-6 else f"{mant:.2g}×{power}"


def _log_grid(ax: Any, x: bool, y: bool) -> None:
    """Grid for a panel with log ``x`` and/or ``y``: major ticks at decades (1, 2, 5 within a
    range under two decades) labelled in Unicode, the minor grid (2…9 × 10^k) drawn as one line
    collection instead of one tick artist per line. Freezes the panel's current limits."""
    from matplotlib import ticker
    from matplotlib.collections import LineCollection

    ax.grid(True, which="major", ls=":", lw=0.5)
    for on, axis, lim, transform in (
        (x, ax.xaxis, ax.get_xlim, ax.get_xaxis_transform),
        (y, ax.yaxis, ax.get_ylim, ax.get_yaxis_transform),
    ):
        if not on:
            continue
        lo, hi = sorted(lim())
        if not (lo > 0 and np.isfinite(hi)):
            continue
        (ax.set_xlim if axis is ax.xaxis else ax.set_ylim)(lim())
        k0, k1 = int(np.floor(np.log10(lo))), int(np.ceil(np.log10(hi)))
        subs = (1.0,) if k1 - k0 > 2 else (1.0, 2.0, 5.0)
        axis.set_major_locator(ticker.LogLocator(base=10.0, subs=subs))
        axis.set_major_formatter(ticker.FuncFormatter(_pow10_label))
        axis.set_minor_locator(ticker.NullLocator())
        v = np.outer(10.0 ** np.arange(k0, k1 + 1), np.arange(2.0, 10.0)).ravel()
        v = v[(v > lo) & (v < hi)]
        seg = np.zeros((v.size, 2, 2))
        seg[:, :, 0 if axis is ax.xaxis else 1] = v[:, None]
        seg[:, 1, 1 if axis is ax.xaxis else 0] = 1.0
        lines = LineCollection(
            list(seg), transform=transform(), colors="#b0b0b0", linestyles=":", linewidths=0.5, zorder=0.5
        )
        ax.add_collection(lines, autolim=False)


def adev(result: AllanResult, ax: Any = None, path: str | None = None) -> Figure:
    """Log-log Allan deviation of every axis of ``result``, one panel per unit.

    Axes sharing a unit (gyro rad/s, accel m/s²) share a panel. When the result carries
    confidence intervals (``adev(..., confidence=0.683)``, the default) they are drawn as a
    shaded band. With ``path`` the figure is saved (PNG, SVG, PDF by extension) and closed.

    Examples
    --------
    >>> import numpy as np, allanrs as ar
    >>> res = ar.adev(np.random.default_rng(0).standard_normal((20_000, 6)), 100.0)
    >>> fig = ar.plot.adev(res)
    >>> len(fig.axes)
    2
    """
    plt = _pyplot()
    groups: dict[str, list[int]] = {}
    for j, u in enumerate(result.units):
        groups.setdefault(u, []).append(j)
    if ax is None:
        fig, axs = plt.subplots(
            1, len(groups), figsize=(6.4 * len(groups), 4.8), layout="constrained", squeeze=False
        )
        panels = list(axs[0])
    else:
        fig, panels = ax.figure, [ax] * len(groups)
    adev2 = result.adev_2d
    for panel, (unit, cols) in zip(panels, groups.items(), strict=True):
        for j in cols:
            (line,) = panel.loglog(result.tau, adev2[:, j], "o-", ms=2.5, lw=1, label=result.axes[j])
            if result.ci_low_2d is not None and result.ci_high_2d is not None:
                panel.fill_between(
                    result.tau,
                    result.ci_low_2d[:, j],
                    result.ci_high_2d[:, j],
                    color=line.get_color(),
                    alpha=0.2,
                    lw=0,
                )
        panel.set_xlabel(r"$\tau$ [s]")
        panel.set_ylabel(rf"$\sigma(\tau)$ [{unit}]" if unit else r"$\sigma(\tau)$")
        panel.grid(True, which="both", ls=":", lw=0.5)
        panel.legend(fontsize="small")
    return _finish(fig, path)


def compare(
    result: AllanResult,
    models: NoiseModel | Sequence[NoiseModel],
    *,
    tau_range: tuple[float, float] | None = None,
    path: str | None = None,
) -> Figure:
    """ADEV with its CI band, model curves with per-term lines, and a residual panel.

    The top panel shows the measured ADEV of the models' axis with its confidence band, each
    model's total ADEV (solid) and its terms (thin dotted, same colour). The bottom panel shows
    each model's residual per τ in units of its uncertainty (see :class:`allanrs.Comparison`)
    with the ±2 band; the τ ranges where a model fails are shaded in its colour (strong for
    significant ranges, faint for ranges within chance). With ``path`` the figure is saved.

    Examples
    --------
    >>> import allanrs as ar
    >>> x = ar.simulate({"white": 1e-3, "rrw": 1e-6, "ramp": 3e-6}, fs=100.0, duration=3600.0, seed=2)
    >>> res = ar.adev(x, 100.0, taus="log", n_taus=40)
    >>> m = ar.fit(res, terms=["white", "rrw"])
    >>> fig = ar.plot.compare(res, [m, m.add("ramp").fit(res)])
    >>> len(fig.axes)
    2
    """
    from .diagnose import RESIDUAL_LIMIT
    from .model import NoiseModel as _NoiseModel

    plt = _pyplot()
    ms = [models] if isinstance(models, _NoiseModel) else list(models)
    if not ms:
        from .exceptions import AllanError

        raise AllanError("`models` must hold at least one NoiseModel, got an empty list")
    comparisons = [m.compare(result, tau_range=tau_range) for m in ms]
    one = comparisons[0].result
    fig, (top, bottom) = plt.subplots(
        2, 1, figsize=(7.2, 6.4), sharex=True, layout="constrained", gridspec_kw={"height_ratios": [2.2, 1]}
    )
    tau = one.tau
    top.loglog(tau, one.adev, "o", ms=3, color="k", label=f"measured {one.axes[0]}")
    if one.ci_low is not None and one.ci_high is not None:
        top.fill_between(
            tau,
            one.ci_low,
            one.ci_high,
            color="k",
            alpha=0.15,
            lw=0,
            label=f"{100 * (one.confidence or 0):.0f} % CI",
        )
    dense = np.geomspace(tau[0], tau[-1], 300)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, (m, c) in enumerate(zip(ms, comparisons, strict=True)):
        col = colors[i % len(colors)]
        state = "consistent" if c.consistent else f"fails, p = {c.p_value:.1g}"
        top.loglog(dense, m.adev(dense), "-", color=col, lw=1.6, label=f"{'+'.join(m.terms)} ({state})")
        for name, comp in m.components(dense).items():
            ok = comp > 0
            if ok.any():
                top.loglog(dense[ok], np.sqrt(comp[ok]), ":", color=col, lw=0.9)
                j = int(np.flatnonzero(ok)[np.argmax(comp[ok])])
                top.annotate(name, (dense[j], np.sqrt(comp[j])), fontsize=6, color=col)
        r = c.residual
        bottom.semilogx(tau, r, "o-", ms=3, lw=0.8, color=col)
        for rng in c.ranges:
            for panel in (top, bottom):
                panel.axvspan(
                    rng.tau_lo, rng.tau_hi, color=col, alpha=0.25 if rng.significant else 0.08, lw=0
                )
    lo = np.nanmin(one.adev) / 3
    top.set_ylim(bottom=lo)
    bottom.axhspan(-RESIDUAL_LIMIT, RESIDUAL_LIMIT, color="0.85", zorder=0)
    bottom.axhline(0, color="0.5", lw=0.6)
    unit = one.units[0]
    top.set_ylabel(rf"$\sigma(\tau)$ [{unit}]" if unit else r"$\sigma(\tau)$")
    bottom.set_ylabel("residual [σ]")
    bottom.set_xlabel(r"$\tau$ [s]")
    for panel in (top, bottom):
        panel.grid(True, which="both", ls=":", lw=0.5)
    top.legend(fontsize="small")
    return _finish(fig, path)
