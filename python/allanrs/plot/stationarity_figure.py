"""The stationarity figure: per axis, the dynamic ADEV as a curve family over time and the
segment-wise ADEV with their confidence intervals."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from .base import finish, log_grid, new_figure

if TYPE_CHECKING:
    from matplotlib.figure import Figure


def stationarity(st: Any, path: str | None = None) -> Figure:
    """One row per axis of a :class:`allanrs.Stationarity`: left, the dynamic ADEV of each τ
    against the window's centre time, divided by its median over the windows (a stationary
    record gives flat lines near 1), with the steps found marked (noise level dashed, bias
    dotted); right, the ADEV of each segment with its interval. Saved and closed with ``path``.

    Examples
    --------
    >>> import numpy as np, allanrs as ar
    >>> st = ar.stationarity(np.random.default_rng(0).standard_normal((30_000, 2)), 100.0)
    >>> len(ar.plot.stationarity(st).axes)
    4
    """
    axes = st.axes
    fig = new_figure(path, (11.0, 2.6 * len(axes) + 0.6))
    grid = fig.subplots(len(axes), 2, squeeze=False, gridspec_kw={"width_ratios": [1.6, 1.0]})
    fig.set_layout_engine("constrained")
    for row, a in zip(grid, axes, strict=True):
        left, right = row
        dyn = a.dynamic
        t = dyn["center_s"]
        rel = dyn["adev"] / np.median(dyn["adev"], axis=1, keepdims=True)
        colors = [_shade(i, rel.shape[0]) for i in range(rel.shape[0])]
        for i in range(rel.shape[0]):
            left.plot(t, rel[i], lw=0.9, color=colors[i], label=f"τ = {dyn['tau'][i]:.3g} s")
        for s in a.noise_steps:
            left.axvline(s.time_s, color="k", ls="--", lw=0.8)
        for s in a.bias_steps:
            left.axvline(s.time_s, color="tab:red", ls=":", lw=0.8)
        left.set_yscale("log")
        left.set_xlabel("window centre [s]")
        left.set_ylabel(f"{a.axis}: ADEV / median")
        left.set_title(a.verdict if len(a.verdict) < 90 else a.verdict[:87] + "…", fontsize="small")
        if rel.shape[0] <= 12:
            left.legend(fontsize="x-small", ncol=2)
        seg = a.segments
        for k in range(seg["adev"].shape[0]):
            (line,) = right.loglog(seg["tau"], seg["adev"][k], "o-", ms=2.5, lw=1, label=f"segment {k + 1}")
            right.fill_between(
                seg["tau"], seg["adev_lo"][k], seg["adev_hi"][k], color=line.get_color(), alpha=0.2, lw=0
            )
        right.set_xlabel(r"$\tau$ [s]")
        right.set_ylabel(f"ADEV [{a.unit}]" if a.unit else "ADEV")
        right.legend(fontsize="x-small")
        log_grid(right, True, True)
    return finish(fig, path)


def _shade(i: int, n: int) -> tuple[float, float, float]:
    """Short τ blue to long τ red."""
    f = i / max(n - 1, 1)
    return (f, 0.2, 1.0 - f)
