"""Bounded decoders of the CDR samples the live node receives (no dependency).

The node takes each ``cmd_vel`` and ``joint_states`` sample as its serialized bytes (XCDR1,
the 4-byte encapsulation header ``00 01 00 00`` little-endian or ``00 00 00 00`` big-endian,
as ROS 2 sends them), refuses one larger than its ``max_sample_size`` before reading it, and
decodes the rest here: every count and length is checked against the bytes that remain, so a
sample costs time in proportion to its size, and a malformed one raises :class:`CdrError`
naming what is wrong (never an IndexError, MemoryError or a partial result).
"""

from __future__ import annotations

import struct

__all__ = [
    "CdrError", "decode_clock", "decode_joint_state", "decode_twist", "decode_twist_stamped",
    "float64_multi_array_encoder", "joint_state_encoder", "odometry_encoder", "tf_encoder", "Writer",
]

_ENCODINGS = {b"\x00\x00": ">", b"\x00\x01": "<"}  # CDR_BE, CDR_LE (XCDR1 plain)


class CdrError(ValueError):
    """A sample that is not the message it claims to be; ``kind`` is a short category."""

    def __init__(self, kind: str, detail: str) -> None:
        super().__init__(f"{kind}: {detail}")
        self.kind = kind


class _Reader:
    """A cursor over a CDR payload: alignment is relative to the byte after the 4-byte
    encapsulation header."""

    __slots__ = ("buf", "pos", "end", "order")

    def __init__(self, data: bytes | bytearray | memoryview) -> None:
        buf = bytes(data) if not isinstance(data, bytes) else data
        if len(buf) < 4:
            raise CdrError("truncated", f"{len(buf)} bytes: shorter than the 4-byte CDR header")
        order = _ENCODINGS.get(buf[:2])
        if order is None:
            raise CdrError("encoding", f"representation 0x{buf[0]:02x}{buf[1]:02x}: expected XCDR1 "
                           "(0x0000 or 0x0001, as ROS 2 sends)")
        self.buf, self.pos, self.end, self.order = buf, 4, len(buf), order

    def _align(self, n: int) -> None:
        self.pos += (-(self.pos - 4)) % n

    def _need(self, n: int, what: str) -> None:
        if self.pos + n > self.end:
            raise CdrError("truncated", f"{what}: {n} bytes needed at offset {self.pos - 4}, "
                           f"{max(self.end - self.pos, 0)} left")

    def u32(self, what: str) -> int:
        self._align(4)
        self._need(4, what)
        (v,) = struct.unpack_from(self.order + "I", self.buf, self.pos)
        self.pos += 4
        return v

    def i32(self, what: str) -> int:
        self._align(4)
        self._need(4, what)
        (v,) = struct.unpack_from(self.order + "i", self.buf, self.pos)
        self.pos += 4
        return v

    def string(self, what: str) -> str:
        n = self.u32(what)
        if n == 0:
            raise CdrError("string", f"{what}: length 0 (a CDR string carries its NUL)")
        self._need(n, what)
        raw = self.buf[self.pos:self.pos + n - 1]
        self.pos += n
        try:
            return raw.decode("utf-8")
        except UnicodeDecodeError:
            raise CdrError("string", f"{what}: not UTF-8") from None

    def strings(self, what: str) -> list[str]:
        count = self.u32(what)
        if count * 5 > self.end - self.pos:  # each string takes at least 5 bytes
            raise CdrError("truncated", f"{what}: {count} strings declared, {self.end - self.pos} bytes left")
        # One loop with local names (this runs once per joint of every joint_states).
        buf, pos, end, out = self.buf, self.pos, self.end, []
        unpack = struct.Struct(self.order + "I").unpack_from
        try:
            for _ in range(count):
                pos += (-(pos - 4)) % 4
                if pos + 4 > end:
                    raise CdrError("truncated", f"{what}: a string length at offset {pos - 4}, past the end")
                (n,) = unpack(buf, pos)
                pos += 4
                if n == 0 or pos + n > end:
                    raise CdrError("string" if n == 0 else "truncated",
                                   f"{what}: a string of {n} bytes at offset {pos - 4} "
                                   + ("(a CDR string carries its NUL)" if n == 0 else f"({end - pos} left)"))
                out.append(buf[pos:pos + n - 1].decode("utf-8"))
                pos += n
        except UnicodeDecodeError:
            raise CdrError("string", f"{what}: not UTF-8") from None
        self.pos = pos
        return out

    def doubles(self, what: str, count: int | None = None) -> tuple[float, ...]:
        if count is None:
            count = self.u32(what)
        if count == 0:
            return ()
        self._align(8)
        self._need(8 * count, f"{what} ({count} float64)")
        v = struct.unpack_from(f"{self.order}{count}d", self.buf, self.pos)
        self.pos += 8 * count
        return v

    def header(self) -> tuple[int, str]:
        """A ``std_msgs/Header``: (stamp [ns since the epoch], frame_id)."""
        sec = self.i32("header.stamp.sec")
        nanosec = self.u32("header.stamp.nanosec")
        if nanosec >= 1_000_000_000:
            raise CdrError("stamp", f"header.stamp.nanosec = {nanosec}: expected < 1e9")
        return sec * 1_000_000_000 + nanosec, self.string("header.frame_id")


def decode_twist(data) -> tuple[float, float, float]:
    """``geometry_msgs/Twist`` -> (linear.x [m/s], linear.y [m/s], angular.z [rad/s])."""
    r = _Reader(data)
    lx, ly, _, _, _, az = r.doubles("twist", 6)
    return lx, ly, az


def decode_twist_stamped(data) -> tuple[int, str, tuple[float, float, float]]:
    """``geometry_msgs/TwistStamped`` -> (stamp [ns], frame_id, (v_x, v_y, omega_z))."""
    r = _Reader(data)
    stamp, frame = r.header()
    lx, ly, _, _, _, az = r.doubles("twist", 6)
    return stamp, frame, (lx, ly, az)


def decode_clock(data) -> int:
    """``rosgraph_msgs/Clock`` -> its time [ns]."""
    r = _Reader(data)
    sec = r.i32("clock.sec")
    nanosec = r.u32("clock.nanosec")
    if nanosec >= 1_000_000_000:
        raise CdrError("stamp", f"clock.nanosec = {nanosec}: expected < 1e9")
    return sec * 1_000_000_000 + nanosec


def decode_joint_state(data) -> tuple[list[str], tuple[float, ...], tuple[float, ...]]:
    """``sensor_msgs/JointState`` -> (names, positions, velocities) (header and effort read
    and checked, not returned)."""
    r = _Reader(data)
    r.header()
    names = r.strings("name")
    position = r.doubles("position")
    velocity = r.doubles("velocity")
    r.doubles("effort")
    return names, position, velocity


# -- encoders of the messages the node publishes every period ---------------------------------
class Writer:
    """Builds an XCDR1 little-endian payload (header ``00 01 00 00``); alignment relative to the
    byte after the header, as :class:`_Reader` reads it. Cyclone DDS's Python serializer takes
    some 30 us per message; this a few."""

    __slots__ = ("parts", "size")

    def __init__(self) -> None:
        self.parts, self.size = [b"\x00\x01\x00\x00"], 0

    def _pad(self, n: int) -> None:
        pad = (-self.size) % n
        if pad:
            self.parts.append(b"\x00" * pad)
            self.size += pad

    def raw(self, data: bytes, align: int = 1) -> None:
        self._pad(align)
        self.parts.append(data)
        self.size += len(data)

    def u32(self, v: int) -> None:
        self.raw(struct.pack("<I", v), 4)

    def string(self, text: str) -> None:
        b = text.encode("utf-8") + b"\x00"
        self.raw(struct.pack("<I", len(b)) + b, 4)

    def strings(self, texts) -> None:
        self.u32(len(texts))
        for t in texts:
            self.string(t)

    def doubles(self, values, *, count: bool = True) -> None:
        if count:
            self.u32(len(values))
        if values:
            self.raw(struct.pack(f"<{len(values)}d", *values), 8)

    def stamp(self, ns: int) -> None:
        self.raw(struct.pack("<iI", ns // 1_000_000_000, ns % 1_000_000_000), 4)

    def bytes(self) -> bytes:
        return b"".join(self.parts)


# The node's messages change only in their numbers from one period to the next: each encoder
# below is made once for its strings and sizes (the constant bytes laid out by Writer), then
# packs the numbers of each period into it.
_HEAD = b"\x00\x01\x00\x00"


def _stamp(ns: int) -> bytes:
    return struct.pack("<iI", ns // 1_000_000_000, ns % 1_000_000_000)


def float64_multi_array_encoder(label: str, n: int):
    """``values -> bytes`` of ``std_msgs/Float64MultiArray`` with one dimension ``label`` of
    ``n`` (size = stride = n, data_offset 0)."""
    w = Writer()
    w.u32(1)
    w.string(label)
    w.u32(n)
    w.u32(n)
    w.u32(0)
    w.u32(n)
    if n:
        w._pad(8)
    prefix, fmt = w.bytes(), struct.Struct(f"<{n}d")
    return lambda values: prefix + fmt.pack(*values)


def joint_state_encoder(frame: str, names):
    """``(stamp [ns], positions, velocities) -> bytes`` of ``sensor_msgs/JointState`` with
    these names (each array as long as the names; no effort)."""
    n = len(names)
    w = Writer()
    w.stamp(0)
    w.string(frame)
    w.strings(list(names))
    w.u32(n)
    if n:
        w._pad(8)
    middle = w.bytes()[4 + 8:]
    second = struct.pack("<I", n) + (b"\x00" * 4 if n else b"")  # after n float64: 8-aligned
    fmt = struct.Struct(f"<{n}d")
    return lambda stamp, position, velocity: b"".join(
        (_HEAD, _stamp(stamp), middle, fmt.pack(*position), second, fmt.pack(*velocity), b"\x00" * 4))


def odometry_encoder(frame: str, child: str):
    """``(stamp [ns], 85 float64) -> bytes`` of ``nav_msgs/Odometry``: position (x, y, z),
    orientation (x, y, z, w), pose covariance (36), linear, angular, twist covariance (36)."""
    w = Writer()
    w.stamp(0)
    w.string(frame)
    w.string(child)
    w._pad(8)
    middle, fmt = w.bytes()[4 + 8:], struct.Struct("<85d")
    return lambda stamp, values: b"".join((_HEAD, _stamp(stamp), middle, fmt.pack(*values)))


def tf_encoder(frame: str, child: str):
    """``(stamp [ns], translation (3), rotation (4)) -> bytes`` of ``tf2_msgs/TFMessage`` of
    one transform ``frame -> child``."""
    w = Writer()
    w.u32(1)
    w.stamp(0)
    w.string(frame)
    w.string(child)
    w._pad(8)
    raw = w.bytes()
    head, middle, fmt = raw[:4 + 4], raw[4 + 12:], struct.Struct("<7d")
    return lambda stamp, translation, rotation: b"".join(
        (head, _stamp(stamp), middle, fmt.pack(*translation, *rotation)))
