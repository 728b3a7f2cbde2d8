"""What the spectrum costs ``allanrs-cli analyze``: the same run with and without ``--no-psd``.

Recordings (generated once, cached in benches/out/ by :func:`bench_cli.generate`): six-axis
white + rate-random-walk ROS 2 MCAPs — 1 h at 1 kHz (the issue's case: 3.6 M messages), and
10 min at 1 kHz. On each, ``allanrs-cli analyze`` runs as users run it (the streaming MCAP pass,
where the Welch PSD is accumulated beside the ADEV; the figure then draws the PSD row) and
with ``--no-psd`` (the baseline, the same pass without the PSD, the two-row figure), interleaved,
best of ``--repeat``. Prints the wall times, the ratio and the target check (the PSD adds at
most 20 %), the CPU time the PSD adds, and the ``--timings`` stages of both.

    .venv/bin/python benches/bench_psd.py [--repeat 2]
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import machine
from bench_cli import OUT, generate, stages, timed

TARGET = 0.20
CASES = [(3600.0, 1000.0), (600.0, 1000.0)]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=2)
    args = ap.parse_args()
    print(f"machine: {machine()}; load average {os.getloadavg()[0]:.2f}")
    cli = str(Path(sys.executable).parent / "allanrs-cli")
    OUT.mkdir(parents=True, exist_ok=True)
    for duration, fs in CASES:
        bag = OUT / f"imu_{int(duration)}s_{int(fs)}hz.mcap"
        if not bag.exists():
            t0 = time.perf_counter()
            generate(bag, duration, fs)
            print(
                f"generated {bag.name} ({bag.stat().st_size / 1e6:.0f} MB) "
                f"in {time.perf_counter() - t0:.0f} s"
            )
        runs = {
            "analyze": [cli, "analyze", str(bag), "--out", str(OUT / "psd-on"), "-q", "--timings"],
            "analyze --no-psd": [
                cli,
                "analyze",
                str(bag),
                "--out",
                str(OUT / "psd-off"),
                "-q",
                "--timings",
                "--no-psd",
            ],
        }
        best: dict[str, tuple[float, float, float, str]] = {}
        for _ in range(args.repeat):
            for name, cmd in runs.items():
                r = timed(cmd, OUT)
                if name not in best or r[0] < best[name][0]:
                    best[name] = r
        on, off = best["analyze"][0], best["analyze --no-psd"][0]
        cost = on / off - 1.0
        print(f"{bag.name} ({bag.stat().st_size / 1e6:.0f} MB, best of {args.repeat}):")
        for name, (wall, rss, cpu, _log) in best.items():
            print(f"  {name:18s} wall {wall:6.2f} s   cpu {cpu:6.2f} s   peak RSS {rss:7.1f} MB")
        ok = "OK" if cost <= TARGET else "EXCEEDED"
        print(f"  the PSD adds {100 * cost:+.1f} % to the wall time (target <= {100 * TARGET:.0f} %): {ok}")
        # the CPU time moves less than the wall time when other processes share the cores
        c_on, c_off = best["analyze"][2], best["analyze --no-psd"][2]
        print(f"  and {c_on - c_off:+.2f} s ({100 * (c_on / c_off - 1):+.1f} %) of CPU time (those two runs)")
        for name, (_w, _r, _c, log) in best.items():
            st = stages(log)
            st.pop("total of the stages", None)
            print(f"  stages of {name}: " + ", ".join(f"{k} {v:.2f} s" for k, v in st.items()))
    print(f"load average after: {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
