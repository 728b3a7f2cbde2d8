"""``allanrs-cli``: IMU noise analysis from the command line.

Exit codes: 0 success, 1 data or format error (one-line message), 2 usage error.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .drift import budget, predict
from .estimate import adev
from .examples import white_plus_random_walk
from .exceptions import AllanError
from .result import AllanResult


def _parse_taus(spec: str) -> tuple[str, int]:
    """``log:100`` → ("log", 100); ``octave`` → ("octave", 100)."""
    name, _, n = spec.partition(":")
    if name not in ("log", "octave", "decade", "all"):
        raise argparse.ArgumentTypeError(f"--taus must be log[:N], octave, decade or all, got {spec!r}")
    try:
        return name, int(n) if n else 100
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"--taus log:N needs an integer N, got {n!r}") from exc


def write_csv(result: AllanResult, path: Path) -> None:
    """``tau_s, m, n_pairs`` then one ADEV column per axis (unit in the header)."""
    header = ["tau_s", "m", "n_pairs"] + [
        f"adev_{a}_{u.replace('/', 'per').replace('^', '')}" if u else f"adev_{a}"
        for a, u in zip(result.axes, result.units, strict=True)
    ]
    cols = np.column_stack([result.tau, result.m, result.n_pairs, result.adev_2d])
    fmt = ["%.9g", "%d", "%d"] + ["%.9e"] * result.n_axes
    np.savetxt(path, cols, delimiter=",", header=",".join(header), comments="", fmt=fmt)


def _analyze(args: argparse.Namespace) -> int:
    if not args.example and args.file is None:
        print("allanrs-cli analyze: give a FILE or --example", file=sys.stderr)
        return 2
    if args.file is not None:
        print("allanrs-cli analyze: reading files is not available yet; use --example", file=sys.stderr)
        return 2
    rec = white_plus_random_walk()
    name, n_taus = args.taus
    res = adev(rec.samples, rec.fs, taus=name, n_taus=n_taus, axes=rec.axes, units=rec.units)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    write_csv(res, out / "allan.csv")
    res.plot(path=str(out / "allan.png"))
    n = rec.samples.shape[0]
    print(f"example: {rec.samples.shape[1]} axes, {n} samples at {rec.fs:g} Hz ({n / rec.fs:.0f} s)")
    for j, a in enumerate(res.axes):
        i1 = int(np.argmin(np.abs(res.tau - 1.0)))
        print(f"  {a:8s} ADEV(τ={res.tau[i1]:.3g} s) = {res.adev_2d[i1, j]:.3e} {res.units[j]}")
    acc_p, gyr_p = rec.truth["accel_x"], rec.truth["gyro_y"]  # TODO(lead): use the fitted model
    print(f"{budget(predict(acc_p, gyr_p))} [example's true noise]")
    print(f"wrote {out / 'allan.png'} and {out / 'allan.csv'}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (exposed for tests and docs)."""
    p = argparse.ArgumentParser(prog="allanrs-cli", description="IMU noise analysis with allanrs.")
    p.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    sub = p.add_subparsers(dest="command", required=True)
    a = sub.add_parser("analyze", help="Allan deviation of a recording (or of the built-in example)")
    a.add_argument("file", nargs="?", help="recording to analyse")
    a.add_argument("--example", action="store_true", help="analyse an embedded synthetic six-axis recording")
    a.add_argument("--out", default=".", help="output directory (default: current directory)")
    a.add_argument("--taus", type=_parse_taus, default=("log", 100), help="τ grid: log[:N], octave, decade, all")
    a.set_defaults(func=_analyze)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``allanrs-cli``."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except (AllanError, OSError) as exc:
        if args.debug:
            raise
        print(f"allanrs-cli: error: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
