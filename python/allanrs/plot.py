"""matplotlib figures (matplotlib is imported lazily, on first use)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from matplotlib.figure import Figure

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
    if path is not None:
        fig.savefig(path, dpi=120)
        plt.close(fig)
    return fig
