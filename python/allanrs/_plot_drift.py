"""The drift figure behind :func:`allanrs.plot.drift` (matplotlib imported lazily)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from .plot import _pyplot

if TYPE_CHECKING:
    from matplotlib.figure import Figure


def drift_figure(prediction: Any, measurement: Any, path: str | None) -> Figure:
    """See :func:`allanrs.plot.drift`."""
    plt = _pyplot()
    if prediction is None and measurement is None:
        from .exceptions import AllanError

        raise AllanError("`plot.drift` needs a prediction, a measurement or both, got neither")
    chans = [("velocity", "velocity [m/s]"), ("position", "position [m]")]
    with_tilt = (prediction is not None and prediction.has_gyro) or (
        measurement is not None and measurement.mode == "strapdown"
    )
    if with_tilt:
        chans.insert(0, ("attitude", "tilt [rad]"))
    size = (5.2 * len(chans), 4.4)
    fig, axs = plt.subplots(1, len(chans), figsize=size, layout="constrained", squeeze=False)
    for ax, (ch, label) in zip(axs[0], chans, strict=True):
        ax.grid(True, which="both", ls=":", lw=0.5)
        ax.set_xlabel("time since start of dead reckoning [s]")
        ax.set_ylabel(label)
        if measurement is not None:
            mt = measurement.t
            ax.fill_between(
                mt,
                getattr(measurement, f"{ch}_low"),
                getattr(measurement, f"{ch}_high"),
                color="0.8",
                label=f"measured ({measurement.confidence:.0%} CI)",
            )
            n_w = measurement.n_windows
            ax.loglog(mt, getattr(measurement, ch), "k:", lw=1.5, label=f"measured, {n_w} windows")
        if prediction is not None:
            p = prediction.at(measurement.t) if measurement is not None else prediction
            for name, var in getattr(p, f"{ch}_terms").items():
                if np.any(var > 0):
                    ax.loglog(p.t, np.sqrt(var), "--", lw=0.9, label=name)
            if np.any(getattr(p, ch) > 0):
                ax.loglog(p.t, getattr(p, ch), "C3-", lw=2, label="predicted total")
        ax.legend(fontsize="x-small")
    if path is None:
        return fig
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return fig
