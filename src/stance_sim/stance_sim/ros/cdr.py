"""Per-topic CDR templates: send and read fixed-layout ROS 2 messages as serialized bytes.

rclpy's ``Publisher.publish`` accepts already-serialized ``bytes``, and a subscription created with
``raw=True`` hands its callback the serialized ``bytes``. When a topic's layout is fixed (the
same names, frame_id and array lengths every tick) its CDR bytes differ from tick to tick only
in the stamp and the float64 values, so a template is laid out once and each tick writes just
those, through numpy views at their CDR offsets. That replaces rclpy's per-message Python → C
conversion (and, on the receiving side, building the message object)::

    from stance_sim.ros.cdr import JointStateTemplate
    tmpl = JointStateTemplate(names, sizes=(70, 70, 70))     # position, velocity, effort lengths
    pub.publish(tmpl.pack(ns, position, velocity, effort))    # ns: stamp, integer nanoseconds

    def on_states(data: bytes) -> None:                       # create_subscription(..., raw=True)
        got = tmpl.unpack(data)                               # (ns, (position, velocity, effort))
        if got is None:                                       # another layout: the normal message
            msg = rclpy.serialization.deserialize_message(data, JointState)

``StampedTemplate(n, frame_id)`` does the same for a std_msgs/Header followed by ``n`` float64
(PointStamped 3, Vector3Stamped 3, WrenchStamped 6, Imu 37 = orientation, covariances, rates,
accelerations in declaration order); ``frame_id=None`` drops the frame_id (rosgraph_msgs/Clock, n 0).

Layout (plain CDR, little endian, as rmw_fastrtps writes it): the encapsulation header
``00 01 00 00``, then the fields in declaration order, each aligned to its own size counted from
the end of that header; a string is a uint32 length (NUL included), its bytes and a NUL; a
sequence is a uint32 count and its elements (a float64 sequence aligns to 8 only when not
empty); fixed arrays have no count. Padding is written as zeros here; rmw leaves it unset, so
``unpack`` compares a received message with the template on the meaningful bytes only (a fast
whole-slice comparison first, a masked one when padding differs) and returns None for any
other layout, so that a message laid out differently is never misread.
"""
from __future__ import annotations

import struct
from typing import Iterable, Sequence

import numpy as np

__all__ = ["JointStateTemplate", "StampedTemplate", "CdrTemplate"]

_ENCAPSULATION = b"\x00\x01\x00\x00"   # CDR, little endian, no options
_STAMP = struct.Struct("<iI")          # builtin_interfaces/Time: int32 sec, uint32 nanosec
_NS = 1_000_000_000
_F8 = np.dtype("<f8")                  # dtype objects: np.frombuffer parses a string each call
_U8 = np.dtype(np.uint8)


class _Layout:
    """Builds template bytes field by field; records which bytes change per message."""

    def __init__(self) -> None:
        self.buf = bytearray(_ENCAPSULATION)
        self.variable: list[tuple[int, int]] = [(2, 4)]   # encapsulation options: not compared
        self.padding: list[tuple[int, int]] = []
        self.stamp_at = -1
        self.arrays: list[tuple[int, int]] = []            # (byte offset, number of float64)

    def align(self, n: int) -> None:
        pad = -(len(self.buf) - len(_ENCAPSULATION)) % n
        if pad:
            self.padding.append((len(self.buf), len(self.buf) + pad))
            self.buf += bytes(pad)

    def u32(self, value: int) -> None:
        self.align(4)
        self.buf += struct.pack("<I", value)

    def string(self, text: str) -> None:
        raw = text.encode("utf-8")
        if b"\x00" in raw:
            raise ValueError(f"CDR template: string {text!r} contains NUL")
        self.u32(len(raw) + 1)
        self.buf += raw + b"\x00"

    def stamp(self) -> None:
        self.align(4)
        self.stamp_at = len(self.buf)
        self.variable.append((self.stamp_at, self.stamp_at + _STAMP.size))
        self.buf += bytes(_STAMP.size)

    def float64s(self, n: int) -> None:
        if n:
            self.align(8)
        at = len(self.buf)
        self.arrays.append((at, n))
        self.variable.append((at, at + 8 * n))
        self.buf += bytes(8 * n)


class CdrTemplate:
    """The serialized bytes of one message layout, with writable float64 views (see module doc).

    ``arrays``: the float64 fields (numpy views into the template, in declaration order); write
    into them and call ``pack(ns)``, or pass the values to ``pack``. ``size``: bytes per message.
    ``padding``: the (start, end) byte spans of alignment padding (zeros here).
    """

    def __init__(self, layout: _Layout, what: str) -> None:
        self.what = what
        self._buf = layout.buf
        self.size = len(self._buf)
        self.padding = tuple(layout.padding)
        self._stamp_at = layout.stamp_at
        self._arrays = tuple((at, n) for at, n in layout.arrays)
        self.arrays = tuple(np.frombuffer(self._buf, _F8, n, at)
                            for at, n in layout.arrays)
        # the fixed bytes, as whole slices between the variable spans (padding included) ...
        spans = sorted(layout.variable)
        regions, pos = [], 0
        for a, b in spans + [(self.size, self.size)]:
            if a > pos:
                regions.append((pos, a, bytes(self._buf[pos:a])))
            pos = max(pos, b)
        self._fixed = tuple(regions)
        # ... and as a mask of the meaningful fixed bytes (padding and variable spans cleared)
        mask = np.ones(self.size, dtype=np.uint8) * 0xFF
        for a, b in spans + layout.padding:
            mask[a:b] = 0
        self._mask = mask
        self._ref = np.frombuffer(bytes(self._buf), _U8) & mask

    def pack(self, ns: int, *values) -> bytes:
        """The message stamped ``ns`` (integer nanoseconds) as bytes; ``values`` fill the float64
        fields in order (None, or left out, keeps what the view holds)."""
        if self._stamp_at >= 0:
            _STAMP.pack_into(self._buf, self._stamp_at, *divmod(ns, _NS))
        for view, v in zip(self.arrays, values):
            if v is not None:
                if np.shape(v) != view.shape:
                    raise ValueError(f"{self.what}: {np.shape(v)} values for a field of {view.shape[0]}")
                view[:] = v
        return bytes(self._buf)

    def matches(self, data: bytes) -> bool:
        """True when ``data`` has this template's layout (every meaningful fixed byte equal)."""
        if len(data) < self.size:
            return False
        for a, b, ref in self._fixed:
            if data[a:b] != ref:
                break
        else:
            return True
        got = np.frombuffer(data, _U8, self.size)   # rmw's padding is unset
        return bool(np.array_equal(got & self._mask, self._ref))

    def unpack(self, data: bytes) -> tuple[int, tuple[np.ndarray, ...]] | None:
        """(stamp ns, float64 fields as new arrays) of a message with this layout, else None."""
        if not self.matches(data):
            return None
        ns = 0
        if self._stamp_at >= 0:
            sec, nsec = _STAMP.unpack_from(data, self._stamp_at)
            ns = sec * _NS + nsec
        return ns, tuple(np.frombuffer(data, _F8, n, at).copy()
                         for at, n in self._arrays)


class JointStateTemplate(CdrTemplate):
    """sensor_msgs/JointState with constant ``names`` and ``frame_id`` and fixed array lengths
    ``sizes`` = (position, velocity, effort); a length 0 is an empty sequence. Works for any
    message laid out as Header, string[], then float64[] sequences (one size per sequence)."""

    def __init__(self, names: Iterable[str], sizes: Sequence[int], frame_id: str = "") -> None:
        names = list(names)
        lay = _Layout()
        lay.stamp()
        lay.string(frame_id)
        lay.u32(len(names))
        for n in names:
            lay.string(n)
        for n in sizes:
            lay.u32(int(n))
            lay.float64s(int(n))
        super().__init__(lay, f"JointState template ({len(names)} names)")
        self.names = names


class StampedTemplate(CdrTemplate):
    """A std_msgs/Header (stamp, ``frame_id``) followed by ``n`` float64 (one field of n values),
    e.g. PointStamped / Vector3Stamped (3), WrenchStamped (6: force, torque), Imu (37);
    ``frame_id=None``: a bare builtin_interfaces/Time first (rosgraph_msgs/Clock with n = 0)."""

    def __init__(self, n: int, frame_id: str | None = "") -> None:
        lay = _Layout()
        lay.stamp()
        if frame_id is not None:
            lay.string(frame_id)
        if n:
            lay.float64s(int(n))
        super().__init__(lay, f"stamped template ({n} float64)")
        self.frame_id = frame_id
