"""Read what a bag holds when it was never closed or was cut short, no rclpy.

A recorder killed with SIGKILL (or a power loss) leaves no metadata.yaml and, for MCAP, no
summary, index or footer; a copy cut at some byte leaves half a chunk. rosbags refuses such
files ("File end magic is invalid"). This module scans the file from the start instead:

* MCAP: records are read in file order (schema, channel, message, chunk); the scan stops at the
  first record that is incomplete or not an MCAP record, so everything up to the last complete
  chunk is recovered. The recorder ends a chunk every wall second (BagWriter.flush), so a
  recorder killed at sim time T leaves everything up to about T − 1 s of wall time readable.
* sqlite3: the committed transactions (one per flush) are read with Python's sqlite3.

Example::

    rec = scan_storage(pathlib.Path("bag/bag.mcap"))
    print(rec.summary())                    # what was recovered, for a warning
    for topic, msgtype, stamp_ns, raw in rec.messages:
        ...

Every failure is a :class:`BagRecoveryError` naming the file and what is wrong with it.
"""
from __future__ import annotations

import dataclasses
import mmap
import pathlib
import sqlite3
import struct
import zlib
from typing import Iterator

from stance_sim.errors import UserInputError

MCAP_MAGIC = b"\x89MCAP0\r\n"
_OP_SCHEMA, _OP_CHANNEL, _OP_MESSAGE, _OP_CHUNK, _OP_DATA_END, _OP_FOOTER = 0x03, 0x04, 0x05, 0x06, 0x0F, 0x02
_KNOWN_OPS = set(range(0x01, 0x10))
_MAX_RECORD = 1 << 34   # a record length beyond 16 GiB is corruption, not data


class BagRecoveryError(UserInputError):
    """A bag file that cannot be read at all (names the file and the reason)."""


@dataclasses.dataclass
class Recovery:
    """What a scan found: topics (topic → 'pkg/msg/Type'), messages in file order
    (topic, msgtype, bag timestamp ns, serialized CDR as a bytes-like view into the mapped file),
    and how complete the file was."""

    path: pathlib.Path
    topics: dict[str, str]
    messages: list[tuple[str, str, int, bytes]]
    complete: bool                 # the file ended properly (MCAP footer / sqlite metadata)
    bytes_total: int
    bytes_read: int                # up to the end of the last complete record
    chunks: int = 0
    stop_reason: str = ""          # why the scan stopped before the end ('' when complete)

    def span_s(self) -> tuple[float, float] | None:
        """First and last bag timestamp (s), or None without messages."""
        if not self.messages:
            return None
        ts = [m[2] for m in self.messages]
        return min(ts) * 1e-9, max(ts) * 1e-9

    def summary(self) -> str:
        """One line for a warning: how much was recovered and why the rest was not."""
        span = self.span_s()
        what = (f"{len(self.messages)} messages on {len(self.topics)} topics"
                + (f", bag time {span[0]:.3f}–{span[1]:.3f} s" if span else ""))
        if self.path.suffix == ".mcap":
            where = (f"{self.chunks} complete chunks, {self.bytes_read} of {self.bytes_total} bytes"
                     f" ({100.0 * self.bytes_read / max(self.bytes_total, 1):.1f} %)")
        else:
            where = f"{self.bytes_total} bytes of committed sqlite3 data"
        tail = f"; {self.stop_reason}" if self.stop_reason else ""
        return f"{self.path}: recovered {what} ({where}){tail}"


def _u16(b: bytes, o: int) -> int:
    return struct.unpack_from("<H", b, o)[0]


def _u32(b: bytes, o: int) -> int:
    return struct.unpack_from("<I", b, o)[0]


def _u64(b: bytes, o: int) -> int:
    return struct.unpack_from("<Q", b, o)[0]


def _string(b: bytes, o: int) -> tuple[str, int]:
    n = _u32(b, o)
    if o + 4 + n > len(b):
        raise ValueError("string runs past its record")
    return bytes(b[o + 4:o + 4 + n]).decode("utf-8"), o + 4 + n


def _decompress(data: bytes, compression: str, size: int) -> bytes:
    if compression == "":
        return data
    if compression == "lz4":
        import lz4.frame
        return lz4.frame.decompress(data)
    if compression == "zstd":
        try:
            from compression import zstd  # Python >= 3.14
            return zstd.decompress(data)
        except ImportError:
            import zstandard
            return zstandard.ZstdDecompressor().decompress(data, max_output_size=size)
    raise ValueError(f"unsupported chunk compression {compression!r}")


def _records(buf: bytes, start: int, end: int) -> Iterator[tuple[int, int, int]]:
    """(opcode, content start, content end) of the complete records in buf[start:end]; stops
    quietly at an incomplete one (the caller compares the last end with ``end``)."""
    o = start
    while o + 9 <= end:
        op = buf[o]
        n = _u64(buf, o + 1)
        if op not in _KNOWN_OPS or n > _MAX_RECORD:
            raise ValueError(f"byte {o}: not an MCAP record (opcode 0x{op:02x}, length {n})")
        if o + 9 + n > end:
            return
        yield op, o + 9, o + 9 + n
        o += 9 + n


class _McapState:
    def __init__(self) -> None:
        self.schemas: dict[int, str] = {}
        self.channels: dict[int, tuple[str, str]] = {}   # id → (topic, msgtype)
        self.topics: dict[str, str] = {}
        self.messages: list[tuple[str, str, int, bytes]] = []

    def record(self, buf: bytes, op: int, s: int, e: int) -> None:
        rec = buf[s:e]
        if op == _OP_SCHEMA:
            sid = _u16(rec, 0)
            name, _ = _string(rec, 2)
            self.schemas[sid] = name
        elif op == _OP_CHANNEL:
            cid, sid = _u16(rec, 0), _u16(rec, 2)
            topic, _ = _string(rec, 4)
            msgtype = self.schemas.get(sid)
            if msgtype is None:
                raise ValueError(f"channel {topic} names schema {sid}, which was not defined before it")
            self.channels[cid] = (topic, msgtype)
            self.topics.setdefault(topic, msgtype)
        elif op == _OP_MESSAGE:
            if len(rec) < 22:
                raise ValueError(f"message record of {len(rec)} bytes (at least 22)")
            cid = _u16(rec, 0)
            if cid not in self.channels:
                raise ValueError(f"message on channel {cid}, which was not defined before it")
            topic, msgtype = self.channels[cid]
            self.messages.append((topic, msgtype, _u64(rec, 6), rec[22:]))


def scan_mcap(path: pathlib.Path) -> Recovery:
    """Every message of the complete records of an MCAP file, indexed or not, cut or not."""
    path = pathlib.Path(path)
    try:
        with open(path, "rb") as f:
            size = path.stat().st_size
            # mapped, not read: the messages are views into the file (no copy of a large bag)
            buf = memoryview(mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ)) if size else memoryview(b"")
    except (OSError, ValueError) as exc:
        raise BagRecoveryError(f"{path}: cannot read: {getattr(exc, 'strerror', None) or exc}") from exc
    if len(buf) < 8 or bytes(buf[:8]) != MCAP_MAGIC:
        raise BagRecoveryError(f"{path}: not an MCAP file (it does not start with the MCAP magic bytes)")
    st = _McapState()
    chunks = 0
    last = 8
    complete = False
    reason = ""
    try:
        for op, s, e in _records(buf, 8, len(buf)):
            if op == _OP_CHUNK:
                t_unc = _u64(buf, s + 16)
                crc = _u32(buf, s + 24)
                compression, o = _string(buf, s + 28)
                n = _u64(buf, o)
                if o + 8 + n > e:
                    raise ValueError(f"byte {s - 9}: chunk data runs past its record")
                data = _decompress(buf[o + 8:o + 8 + n], compression, t_unc)
                if len(data) != t_unc or (crc and zlib.crc32(data) != crc):
                    raise ValueError(f"byte {s - 9}: chunk fails its size/CRC check")
                inner_end = 0
                for iop, a, b in _records(data, 0, len(data)):
                    st.record(data, iop, a, b)
                    inner_end = b
                if inner_end != len(data):
                    raise ValueError(f"byte {s - 9}: chunk ends inside a record")
                chunks += 1
            elif op in (_OP_SCHEMA, _OP_CHANNEL, _OP_MESSAGE):
                st.record(buf, op, s, e)
            elif op in (_OP_DATA_END, _OP_FOOTER):
                last = e
                complete = op == _OP_FOOTER or bytes(buf[-8:]) == MCAP_MAGIC
                break
            last = e
        else:
            if last < len(buf):
                reason = (f"the last {len(buf) - last} bytes are an incomplete record "
                          f"(the file was cut or its writer was stopped mid-chunk)")
            else:
                reason = "the file has no summary or footer (its writer never closed it)"
    except (ValueError, struct.error, RuntimeError, UnicodeDecodeError) as exc:
        reason = f"corrupt data after byte {last}: {exc}"
    if chunks == 0 and not st.messages and not st.topics:
        raise BagRecoveryError(f"{path}: no complete MCAP chunk in {len(buf)} bytes"
                               + (f" ({reason})" if reason else ""))
    return Recovery(path, st.topics, st.messages, complete and not reason, len(buf), last, chunks, reason)


def scan_sqlite3(path: pathlib.Path) -> Recovery:
    """The committed messages of a rosbag2 sqlite3 file (closed or not)."""
    path = pathlib.Path(path)
    if not path.is_file():
        raise BagRecoveryError(f"{path}: no such file")
    try:
        con = sqlite3.connect(f"file:{path}?mode=rw", uri=True)
        try:
            topics = {int(i): (n, t) for i, n, t in con.execute("SELECT id, name, type FROM topics")}
            rows = con.execute("SELECT topic_id, timestamp, data FROM messages ORDER BY timestamp, id").fetchall()
            has_meta = bool(con.execute("SELECT name FROM sqlite_master WHERE name='metadata'").fetchall()) and \
                bool(con.execute("SELECT COUNT(*) FROM metadata").fetchone()[0])
        finally:
            con.close()
    except sqlite3.Error as exc:
        raise BagRecoveryError(f"{path}: not a readable rosbag2 sqlite3 file ({exc})") from exc
    msgs = []
    for tid, ts, data in rows:
        if tid not in topics:
            raise BagRecoveryError(f"{path}: message on topic id {tid}, which the topics table lacks")
        msgs.append((topics[tid][0], topics[tid][1], int(ts), bytes(data)))
    size = path.stat().st_size
    return Recovery(path, {n: t for n, t in topics.values()}, msgs, has_meta, size, size, 0,
                    "" if has_meta else "the file was never closed (no metadata row); committed data only")


def scan_storage(path: pathlib.Path) -> Recovery:
    """:func:`scan_mcap` or :func:`scan_sqlite3` by the file's suffix."""
    path = pathlib.Path(path)
    if path.suffix == ".mcap":
        return scan_mcap(path)
    if path.suffix == ".db3":
        return scan_sqlite3(path)
    raise BagRecoveryError(f"{path}: not a bag storage file (expected .mcap or .db3)")
