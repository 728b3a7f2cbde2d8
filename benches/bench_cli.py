"""allanrs-cli analyze vs dedrunk noise on a 1 h, 1 kHz six-axis MCAP with known noise.

Generates (once, cached in benches/out/) a ROS 2 MCAP of 3.6 M ``sensor_msgs/msg/Imu``
messages in zstd chunks: white noise plus rate random walk with known N and K per axis, then
times both tools on the same file in this script (best of ``--repeat``, warm page cache), with
peak RSS from ``/usr/bin/time -v``, and compares both tools' Kalibr values with the truth.

    .venv/bin/pip install -e ".[bench]"        # dedrunk-cli
    .venv/bin/python benches/bench_cli.py [--duration 3600] [--fs 1000] [--repeat 3]

Also times ``allanrs-cli analyze --no-plot`` (dedrunk draws no figure) and prints the
``--timings`` breakdown of allanrs (Rust streaming pass vs the rest).
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

OUT = Path(__file__).resolve().parent / "out"
TRUTH = {
    "gyroscope_noise_density": 2.0e-4,  # rad/s/sqrt(Hz)
    "gyroscope_random_walk": 2.0e-5,  # rad/s^2/sqrt(Hz)
    "accelerometer_noise_density": 1.5e-3,  # m/s^2/sqrt(Hz)
    "accelerometer_random_walk": 1.0e-4,  # m/s^3/sqrt(Hz)
}


def generate(path: Path, duration_s: float, fs: float, seed: int = 42) -> None:
    """White + RRW six-axis samples, packed as plain CDR Imu payloads (324 B) with numpy."""
    from mcap.writer import CompressionType, Writer

    n = round(duration_s * fs)
    rng = np.random.default_rng(seed)
    n_white = np.array([TRUTH["gyroscope_noise_density"]] * 3 + [TRUTH["accelerometer_noise_density"]] * 3)
    k_rrw = np.array([TRUTH["gyroscope_random_walk"]] * 3 + [TRUTH["accelerometer_random_walk"]] * 3)
    t_ns = 1_700_000_000_000_000_000 + np.rint(np.arange(n) * (1e9 / fs)).astype(np.int64)
    buf = np.zeros((n, 324), dtype=np.uint8)
    buf[:, 1] = 1  # CDR_LE
    buf[:, 4:8] = (t_ns // 10**9).astype("<i4").view(np.uint8).reshape(n, 4)
    buf[:, 8:12] = (t_ns % 10**9).astype("<u4").view(np.uint8).reshape(n, 4)
    buf[:, 12:16] = np.array([9], "<u4").view(np.uint8)
    buf[:, 16:25] = np.frombuffer(b"imu_link\x00", np.uint8)
    step = 200_000
    for i0 in range(0, n, step):
        i1 = min(n, i0 + step)
        m = i1 - i0
        white = rng.standard_normal((m, 6)) * (n_white * np.sqrt(fs))
        d = np.zeros((m, 37))
        d[:, 3] = 1.0
        d[:, 13:16] = white[:, :3]
        d[:, 25:28] = white[:, 3:]
        buf[i0:i1, 28:] = d.astype("<f8").view(np.uint8).reshape(m, 296)
    # rate random walk, added in a second pass so the white draws above stay chunk independent
    walk = np.zeros(6)
    for i0 in range(0, n, step):
        i1 = min(n, i0 + step)
        m = i1 - i0
        inc = rng.standard_normal((m, 6)) * (k_rrw / np.sqrt(fs))
        w = walk + np.cumsum(inc, axis=0)
        walk = w[-1]
        d = buf[i0:i1, 28:].copy().view("<f8").reshape(m, 37)
        d[:, 13:16] += w[:, :3]
        d[:, 25:28] += w[:, 3:]
        d[:, 27] += 9.80665
        buf[i0:i1, 28:] = d.view(np.uint8).reshape(m, 296)
    tmp = path.with_suffix(".tmp")
    with open(tmp, "wb") as f:
        w = Writer(f, compression=CompressionType.ZSTD, chunk_size=1 << 20)
        w.start(profile="ros2", library="allanrs bench")
        sid = w.register_schema(name="sensor_msgs/msg/Imu", encoding="ros2msg", data=b"")
        ch = w.register_channel(topic="/imu/data", message_encoding="cdr", schema_id=sid)
        for i in range(n):
            ti = int(t_ns[i])
            w.add_message(channel_id=ch, log_time=ti, publish_time=ti, data=buf[i].tobytes(), sequence=i)
        w.finish()
    tmp.rename(path)


def timed(cmd: list[str], cwd: Path) -> tuple[float, float, float, str]:
    """Wall time (s), peak RSS (MB) and CPU time (user + sys, s) via /usr/bin/time -v, stdout+stderr."""
    t0 = time.perf_counter()
    p = subprocess.run(["/usr/bin/time", "-v", *cmd], cwd=cwd, capture_output=True, text=True, check=False)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        raise SystemExit(f"{cmd[0]} failed ({p.returncode}):\n{p.stdout}\n{p.stderr}")

    def field(name: str) -> float:
        m = re.search(rf"{re.escape(name)}: ([0-9.]+)", p.stderr)
        return float(m.group(1)) if m else float("nan")

    cpu = field("User time (seconds)") + field("System time (seconds)")
    return wall, field("Maximum resident set size (kbytes)") / 1024, cpu, p.stdout + p.stderr


def stages(log: str) -> dict[str, float]:
    """The ``--timings`` lines of allanrs-cli: ``{stage: seconds}``."""
    out = {}
    for m in re.finditer(r"^  (\S.*?)\s+([0-9.]+) s$", log.split("timings (wall):")[-1], re.M):
        out[m.group(1)] = float(m.group(2))
    return out


def kalibr_values(path: Path) -> dict[str, float]:
    vals = {}
    for line in path.read_text().splitlines():
        m = re.match(r"^\s*(\w+)\s*:\s*([-+0-9.eE]+)", line)
        if m and m.group(1) in TRUTH:
            vals[m.group(1)] = float(m.group(2))
    return vals


def measure(duration: float = 3600.0, fs: float = 1000.0, repeat: int = 2) -> dict:
    """Generate (or reuse) the MCAP, time both tools (best of ``repeat``), read their Kalibr values.

    Tools: ``allanrs`` (the default command, the headline), ``allanrs --no-plot`` (like for like:
    dedrunk draws no figure) and ``dedrunk``. Returns ``{"file", "n", "mb", "wall": {tool: s},
    "rss_mb": {tool: MB}, "cpu_s": {tool: s}, "stages": {tool: {stage: s}}, "kalibr": {tool: {...}}}``
    (``stages``: the allanrs ``--timings`` breakdown of the fastest run).
    """
    OUT.mkdir(parents=True, exist_ok=True)
    bag = OUT / f"imu_{int(duration)}s_{int(fs)}hz.mcap"
    if not bag.exists():
        t0 = time.perf_counter()
        generate(bag, duration, fs)
        print(f"generated {bag.name} ({bag.stat().st_size / 1e6:.0f} MB) in {time.perf_counter() - t0:.0f} s")
    bindir = Path(sys.executable).parent
    allanrs_cli = str(bindir / "allanrs-cli")
    dedrunk = shutil.which("dedrunk", path=str(bindir)) or shutil.which("dedrunk")
    if dedrunk is None:
        raise SystemExit("dedrunk not found: pip install -e '.[bench]'")

    def allanrs(out: str, *extra: str) -> tuple[list[str], Path]:
        return [
            allanrs_cli,
            "analyze",
            str(bag),
            "--out",
            str(OUT / out),
            "-q",
            "--timings",
            *extra,
        ], OUT / out / "imu.yaml"

    runs = {
        "allanrs": allanrs("allanrs"),
        "allanrs --no-plot": allanrs("allanrs-noplot", "--no-plot"),
        # the baseline of the spectrum's cost: the same run without the Welch PSD in the pass
        "allanrs --no-psd": allanrs("allanrs-nopsd", "--no-psd"),
        "dedrunk": (
            [
                dedrunk,
                "noise",
                str(bag),
                "-y",
                "-O",
                str(OUT / "dedrunk.yaml"),
                "--csv",
                str(OUT / "dedrunk.csv"),
            ],
            OUT / "dedrunk.yaml",
        ),
    }
    res: dict[str, tuple[float, float, float, str]] = {}
    for _ in range(repeat):  # interleaved, so a burst of load elsewhere hits every tool alike
        for name, (cmd, _) in runs.items():
            r = timed(cmd, OUT)
            if name not in res or r[0] < res[name][0]:
                res[name] = r
    return {
        "file": bag.name,
        "n": round(duration * fs),
        "mb": bag.stat().st_size / 1e6,
        "wall": {k: v[0] for k, v in res.items()},
        "rss_mb": {k: v[1] for k, v in res.items()},
        "cpu_s": {k: v[2] for k, v in res.items()},
        "stages": {k: stages(v[3]) for k, v in res.items() if k.startswith("allanrs")},
        "kalibr": {k: kalibr_values(p) for k, (_, p) in runs.items()},
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--duration", type=float, default=3600.0)
    ap.add_argument("--fs", type=float, default=1000.0)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    r = measure(args.duration, args.fs, args.repeat)
    n = r["n"]
    print(f"file: {r['file']}, {n} Imu messages, {r['mb']:.0f} MB (zstd chunks); best of {args.repeat}")
    for name in r["wall"]:
        print(
            f"  {name:18s} wall {r['wall'][name]:6.2f} s   cpu {r['cpu_s'][name]:6.2f} s   "
            f"peak RSS {r['rss_mb'][name]:7.1f} MB"
        )
    for name in ("allanrs", "allanrs --no-plot"):
        print(f"  speedup {name} vs dedrunk: {r['wall']['dedrunk'] / r['wall'][name]:.2f}x (wall)")
    psd_cost = r["wall"]["allanrs"] / r["wall"]["allanrs --no-psd"] - 1.0
    ok = "OK" if psd_cost <= 0.20 else "EXCEEDED"
    print(
        f"  the PSD (Welch, in the same streaming pass) adds {100 * psd_cost:+.1f} % to the wall time: "
        f"target <= 20 %: {ok}"
    )
    for name, st in r["stages"].items():
        total = st.pop("total of the stages", sum(st.values()))
        print(f"  time breakdown of {name} (wall {r['wall'][name]:.2f} s):")
        for k, v in st.items():
            print(f"    {k:32s} {v:6.3f} s")
        print(f"    {'start-up, imports, exit (rest)':32s} {r['wall'][name] - total:6.3f} s")
    tau_max = n / 4 / args.fs
    budget = (16 * args.fs * tau_max * 6) / 2**20 + 64
    for name in ("allanrs", "allanrs --no-plot"):
        ok = "OK" if r["rss_mb"][name] <= budget else "EXCEEDED"
        print(
            f"  {name}: RSS budget 16 B x fs x tau_max x 6 axes + 64 MB = {budget:.0f} MB "
            f"(tau_max = {tau_max:.0f} s): {ok}"
        )
    vals = r["kalibr"]
    print(f"  {'field':30s} {'truth':>10s} " + " ".join(f"{k:>18s}" for k in vals))
    for f, truth in TRUTH.items():
        cells = []
        for k in vals:
            v = vals[k].get(f)
            cells.append(f"{v:10.4e} ({100 * (v / truth - 1):+5.1f}%)" if v else f"{'-':>18s}")
        print(f"  {f:30s} {truth:10.3e} " + " ".join(cells))
    return 0


if __name__ == "__main__":
    sys.exit(main())
