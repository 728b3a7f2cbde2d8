"""MCAP test fixtures written with the official Python writers (``mcap``, ``mcap-ros2-support``).

Payloads are produced independently of allanrs: by mcap-ros2-support's serializer, or packed
here with ``struct`` from the ROS 2 layout (docs/theory.md §12.2), including big-endian and XCDR2
variants. Nothing here calls allanrs.
"""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np
from mcap.writer import CompressionType, IndexType, Writer

MAGIC = b"\x89MCAP0\r\n"
SEP = "=" * 80
HEADER_MSGDEF = f"""{SEP}
MSG: std_msgs/Header
builtin_interfaces/Time stamp
string frame_id
{SEP}
MSG: builtin_interfaces/Time
int32 sec
uint32 nanosec
"""
IMU_MSGDEF = f"""std_msgs/Header header
geometry_msgs/Quaternion orientation
float64[9] orientation_covariance
geometry_msgs/Vector3 angular_velocity
float64[9] angular_velocity_covariance
geometry_msgs/Vector3 linear_acceleration
float64[9] linear_acceleration_covariance
{HEADER_MSGDEF}{SEP}
MSG: geometry_msgs/Quaternion
float64 x 0
float64 y 0
float64 z 0
float64 w 1
{SEP}
MSG: geometry_msgs/Vector3
float64 x
float64 y
float64 z
"""


def imu_values(
    n: int, seed: int = 0, fs: float = 200.0, t0_ns: int = 1_700_000_000_123_456_789
) -> tuple[np.ndarray, np.ndarray]:
    """Times (ns, int64) and (n, 6) rows with awkward values (negative, tiny, large, gravity)."""
    rng = np.random.default_rng(seed)
    t = t0_ns + np.rint(np.arange(n) * (1e9 / fs)).astype(np.int64)
    rows = rng.standard_normal((n, 6)) * np.array([1e-3, 2e-3, 1e-2, 0.05, 0.05, 0.05])
    rows[:, 5] += 9.80665
    rows[::7, 0] = 5e-324 if n else 0.0  # subnormal survives bit for bit
    return t, rows


def cdr_imu(
    t_ns: int,
    row: np.ndarray,
    frame_id: str = "imu_link",
    big_endian: bool = False,
    encap: bytes | None = None,
) -> bytes:
    """Plain-CDR sensor_msgs/msg/Imu packed with struct (alignment relative to the byte after the header)."""
    e = ">" if big_endian else "<"
    head = encap if encap is not None else (b"\x00\x00\x00\x00" if big_endian else b"\x00\x01\x00\x00")
    sec, nsec = divmod(int(t_ns), 1_000_000_000)
    fid = frame_id.encode() + b"\x00"
    body = struct.pack(f"{e}iII", sec, nsec, len(fid)) + fid
    body += b"\x00" * (-len(body) % 8)
    d = [0.0] * 37
    d[3] = 1.0
    d[13:16] = [float(v) for v in row[:3]]
    d[25:28] = [float(v) for v in row[3:]]
    return head + body + struct.pack(f"{e}37d", *d)


TEMPERATURE_MSGDEF = f"""std_msgs/Header header
float64 temperature
float64 variance
{HEADER_MSGDEF}"""


def cdr_temperature(t_ns: int, celsius: float, frame_id: str = "imu_link", big_endian: bool = False) -> bytes:
    """Plain-CDR sensor_msgs/msg/Temperature packed with struct: header, temperature, variance."""
    e = ">" if big_endian else "<"
    head = b"\x00\x00\x00\x00" if big_endian else b"\x00\x01\x00\x00"
    sec, nsec = divmod(int(t_ns), 1_000_000_000)
    fid = frame_id.encode() + b"\x00"
    body = struct.pack(f"{e}iII", sec, nsec, len(fid)) + fid
    body += b"\x00" * (-len(body) % 8)
    return head + body + struct.pack(f"{e}2d", float(celsius), 0.01)


def write_with_temperature(
    path: Path,
    imu: dict[str, tuple[np.ndarray, np.ndarray]],
    temps: dict[str, tuple[np.ndarray, np.ndarray]],
    *,
    chunk_size: int = 64 * 1024,
    big_endian: bool = False,
) -> Path:
    """IMU topics and sensor_msgs/msg/Temperature topics, messages interleaved by time."""
    with open(path, "wb") as f:
        w = Writer(f, chunk_size=chunk_size, compression=CompressionType.ZSTD)
        w.start(profile="ros2", library="allanrs-tests")
        sid = w.register_schema(name="sensor_msgs/msg/Imu", encoding="ros2msg", data=IMU_MSGDEF.encode())
        tid = w.register_schema(
            name="sensor_msgs/msg/Temperature", encoding="ros2msg", data=TEMPERATURE_MSGDEF.encode()
        )
        msgs = []
        for name, (t, rows) in imu.items():
            ch = w.register_channel(topic=name, message_encoding="cdr", schema_id=sid)
            msgs += [
                (int(t[i]), ch, cdr_imu(int(t[i]), rows[i], big_endian=big_endian)) for i in range(t.size)
            ]
        for name, (t, v) in temps.items():
            ch = w.register_channel(topic=name, message_encoding="cdr", schema_id=tid)
            msgs += [
                (int(t[i]), ch, cdr_temperature(int(t[i]), v[i], big_endian=big_endian))
                for i in range(t.size)
            ]
        for seq, (t, ch, data) in enumerate(sorted(msgs, key=lambda m: m[0])):
            w.add_message(channel_id=ch, log_time=t + 500, publish_time=t, data=data, sequence=seq)
        w.finish()
    return path


def write_ros2(
    path: Path,
    t: np.ndarray,
    rows: np.ndarray,
    *,
    compression: CompressionType = CompressionType.ZSTD,
    chunk_size: int = 16 * 1024,
    topic: str = "/imu/data",
) -> Path:
    """Write with mcap-ros2-support's Writer (its own CDR serializer)."""
    from mcap_ros2.writer import Writer as Ros2Writer

    with open(path, "wb") as f:
        w = Ros2Writer(f, chunk_size=chunk_size, compression=compression)
        schema = w.register_msgdef("sensor_msgs/msg/Imu", IMU_MSGDEF)
        for i in range(t.size):
            ti = int(t[i])
            r = rows[i]
            w.write_message(
                topic=topic,
                schema=schema,
                message={
                    "header": {"stamp": {"sec": ti // 10**9, "nanosec": ti % 10**9}, "frame_id": "imu_link"},
                    "angular_velocity": {"x": float(r[0]), "y": float(r[1]), "z": float(r[2])},
                    "linear_acceleration": {"x": float(r[3]), "y": float(r[4]), "z": float(r[5])},
                },
                log_time=ti + 1000 + 17 * (i % 5),
                publish_time=ti,
                sequence=i,
            )
        w.finish()
    return path


def write_raw(
    path: Path,
    topics: dict[str, tuple[np.ndarray, np.ndarray]],
    *,
    compression: CompressionType = CompressionType.ZSTD,
    chunk_size: int = 16 * 1024,
    use_chunking: bool = True,
    index_types: IndexType = IndexType.ALL,
    big_endian: bool = False,
    encap: bytes | None = None,
    other_schema: bool = False,
) -> Path:
    """Raw mcap Writer with struct-packed CDR; optional non-IMU channels (another schema, schemaless)."""
    with open(path, "wb") as f:
        w = Writer(
            f,
            chunk_size=chunk_size,
            compression=compression,
            index_types=index_types,
            use_chunking=use_chunking,
        )
        w.start(profile="ros2", library="allanrs-tests")
        sid = w.register_schema(name="sensor_msgs/msg/Imu", encoding="ros2msg", data=IMU_MSGDEF.encode())
        chans = {
            name: w.register_channel(topic=name, message_encoding="cdr", schema_id=sid) for name in topics
        }
        if other_schema:
            pid = w.register_schema(
                name="geometry_msgs/msg/PoseStamped", encoding="ros2msg", data=b"std_msgs/Header header"
            )
            pose = w.register_channel(topic="/pose", message_encoding="cdr", schema_id=pid)
            blob = w.register_channel(topic="/blob", message_encoding="json", schema_id=0)
        n_max = max((t.size for t, _ in topics.values()), default=0)
        for i in range(n_max):
            for name, (t, rows) in topics.items():
                if i < t.size:
                    data = cdr_imu(int(t[i]), rows[i], big_endian=big_endian, encap=encap)
                    w.add_message(
                        channel_id=chans[name],
                        log_time=int(t[i]) + 500,
                        publish_time=int(t[i]),
                        data=data,
                        sequence=i,
                    )
            if other_schema and i % 10 == 0:
                w.add_message(
                    channel_id=pose,
                    log_time=int(i),
                    publish_time=int(i),
                    data=b"\x00\x01\x00\x00" + bytes(40),
                )
                w.add_message(channel_id=blob, log_time=int(i), publish_time=int(i), data=b'{"a": 1}')
        w.finish()
    return path


def _records(buf: bytes):
    pos = 8
    while pos + 9 <= len(buf):
        op = buf[pos]
        (length,) = struct.unpack_from("<Q", buf, pos + 1)
        yield pos, op, length
        pos += 9 + length


def strip_summary(src: Path, dst: Path) -> Path:
    """Copy the data section and end with a footer that has no summary (summary_start = 0)."""
    buf = src.read_bytes()
    end = next(p + 9 + n for p, op, n in _records(buf) if op == 0x0F)  # DataEnd
    footer = bytes([0x02]) + struct.pack("<Q", 20) + struct.pack("<QQI", 0, 0, 0)
    dst.write_bytes(buf[:end] + footer + MAGIC)
    return dst


def truncate(src: Path, dst: Path, fraction: float) -> Path:
    """The first ``fraction`` of the file (a recording that crashed)."""
    buf = src.read_bytes()
    dst.write_bytes(buf[: int(len(buf) * fraction)])
    return dst
