"""``AllanResult``: the Allan deviation of one or more axes on one τ grid."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

if TYPE_CHECKING:
    from matplotlib.figure import Figure

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]


@dataclass(frozen=True, repr=False, eq=False)
class AllanResult:
    """Overlapping Allan variance of ``k`` axes at ``n`` averaging times.

    Attributes
    ----------
    tau : (n,) ndarray of float
        Averaging times τ = m/fs, in seconds.
    m : (n,) ndarray of int
        Cluster sizes (averaging factors).
    avar_2d : (n, k) ndarray of float
        Allan variance per τ and axis, in (input unit)², e.g. (rad/s)².
    n_pairs : (n,) ndarray of int
        Number of second differences summed at each τ (``L - 2m + 1``, or ``L - 2m`` for
        ``convention="matlab"``).
    fs : float
        Sample rate, Hz.
    kind : {"rate", "phase"}
        What the input samples were.
    axes : tuple of str
        Axis names, one per column.
    units : tuple of str
        Rate unit of each axis ("" when unknown); ADEV carries this unit.
    n_samples : int
        Rate samples per axis that the estimate used (L).
    convention : {"nist", "matlab"}
        Estimator normalisation.
    estimator : {"overlapping", "non-overlapping"}
        Which differences were summed.
    squeeze : bool
        True when the input was 1-D: ``avar``/``adev`` are then 1-D.
    edf_2d, ci_low_2d, ci_high_2d, alpha_2d : (n, k) ndarray, optional
        Equivalent degrees of freedom, ADEV confidence bounds (input unit) at ``confidence``,
        and identified power-law noise exponent α per τ and axis (see the noise-model docs).
    confidence : float, optional
        Confidence level of ``ci_low``/``ci_high`` (e.g. 0.683).
    timing : TimingReport, optional
        Timestamp report when the result came from timestamped samples.
    extra : dict
        Free-form provenance (source file, topic, ...).
    """

    tau: FloatArray
    m: IntArray
    avar_2d: FloatArray
    n_pairs: IntArray
    fs: float
    kind: str
    axes: tuple[str, ...]
    units: tuple[str, ...]
    n_samples: int
    convention: str = "nist"
    estimator: str = "overlapping"
    squeeze: bool = False
    edf_2d: FloatArray | None = None
    ci_low_2d: FloatArray | None = None
    ci_high_2d: FloatArray | None = None
    alpha_2d: IntArray | None = None
    confidence: float | None = None
    timing: Any = None
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def avar(self) -> FloatArray:
        """Allan variance, shape (n,) for 1-D input or (n, k), in (input unit)²."""
        return self.avar_2d[:, 0] if self.squeeze else self.avar_2d

    @property
    def adev(self) -> FloatArray:
        """Allan deviation √AVAR, shape (n,) for 1-D input or (n, k), in the input unit."""
        return np.sqrt(self.avar)

    @property
    def adev_2d(self) -> FloatArray:
        """Allan deviation, always (n, k)."""
        return np.sqrt(self.avar_2d)

    @property
    def n_axes(self) -> int:
        """Number of axes k."""
        return len(self.axes)

    def axis(self, name: str | int) -> AllanResult:
        """The result of one axis (by name or column index), as a 1-D result.

        Examples
        --------
        >>> import numpy as np, allanrs as ar
        >>> x = np.random.default_rng(1).standard_normal((10_000, 6))
        >>> ar.adev(x, 100.0).axis("accel_z").units
        ('m/s^2',)
        """
        j = self.axes.index(name) if isinstance(name, str) else int(name)
        return AllanResult(
            tau=self.tau,
            m=self.m,
            avar_2d=self.avar_2d[:, j : j + 1],
            n_pairs=self.n_pairs,
            fs=self.fs,
            kind=self.kind,
            axes=(self.axes[j],),
            units=(self.units[j],),
            n_samples=self.n_samples,
            convention=self.convention,
            estimator=self.estimator,
            squeeze=True,
            extra=self.extra,
        )

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python (JSON-serialisable) copy, with units.

        Examples
        --------
        >>> import json, numpy as np, allanrs as ar
        >>> d = ar.adev(np.random.default_rng(0).standard_normal(1000), 10.0, taus="octave").to_dict()
        >>> d["tau_unit"], len(d["tau"]) == len(d["adev"]["x"])
        ('s', True)
        >>> _ = json.dumps(d)
        """
        return {
            "kind": self.kind,
            "convention": self.convention,
            "estimator": self.estimator,
            "fs_hz": float(self.fs),
            "n_samples": int(self.n_samples),
            "tau_unit": "s",
            "tau": self.tau.tolist(),
            "m": self.m.tolist(),
            "n_pairs": self.n_pairs.tolist(),
            "axes": list(self.axes),
            "units": dict(zip(self.axes, self.units, strict=True)),
            "adev": {a: self.adev_2d[:, j].tolist() for j, a in enumerate(self.axes)},
        }

    def plot(self, ax: Any = None, path: str | None = None) -> Figure:
        """Log-log ADEV of every axis; saved to ``path`` when given. See :mod:`allanrs.plot`."""
        from . import plot

        return plot.adev(self, ax=ax, path=path)

    def __repr__(self) -> str:
        head = (
            f"AllanResult(kind={self.kind!r}, estimator={self.estimator!r}, "
            f"convention={self.convention!r}, fs={self.fs:g} Hz, "
            f"N={self.n_samples}, {self.n_axes} {'axis' if self.n_axes == 1 else 'axes'}, {self.tau.size} τ "
            f"from {self.tau[0]:.4g} s to {self.tau[-1]:.4g} s)"
        )
        rows = np.unique(np.linspace(0, self.tau.size - 1, min(8, self.tau.size)).round().astype(int))
        names = [f"{a} [{u}]" if u else a for a, u in zip(self.axes, self.units, strict=True)]
        width = max(12, *(len(n) for n in names))
        lines = [head, f"{'tau [s]':>11} {'n_pairs':>10} " + " ".join(f"{n:>{width}}" for n in names)]
        for i in rows:
            vals = " ".join(f"{v:>{width}.4e}" for v in self.adev_2d[i])
            lines.append(f"{self.tau[i]:>11.4g} {self.n_pairs[i]:>10d} {vals}")
        return "\n".join(lines)
