"""Packing of episode requests/responses into std_msgs/Float64MultiArray (no custom types).

Topics (per worker node ``W``, reliable QoS, depth 64): the optimizer publishes requests on
``/W/request`` and the worker answers on ``/W/response``.

Request::

    layout.data_offset = H                (header length)
    layout.dim[0] = (label=<kernel name>, size=N rows, stride=N*P)
    layout.dim[1] = (label="params",      size=P,      stride=P)
    data[0] = request id (integer-valued), data[1] = WIRE_VERSION, data[2:H] = kernel header,
    data[H:] = rows, row-major (N, P)

Response::

    layout.data_offset = 2
    layout.dim[0] = (label="ok" or "error: <message>", size=N, stride=N*R)
    layout.dim[1] = (label="results" or "results;" + JSON list of N per-row strings, size=R, stride=R)
    data[0] = request id, data[1] = WIRE_VERSION, data[2:] = results, row-major (N, R)

Doubles carry the request id exactly (ids < 2**53).
"""
from __future__ import annotations

import json

import numpy as np
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

WIRE_VERSION = 1.0


def _dims(label0: str, n: int, width: int, label1: str) -> list[MultiArrayDimension]:
    return [MultiArrayDimension(label=label0, size=n, stride=n * width),
            MultiArrayDimension(label=label1, size=width, stride=width)]


def pack_request(request_id: int, kernel: str, header: np.ndarray, rows: np.ndarray) -> Float64MultiArray:
    rows = np.atleast_2d(np.asarray(rows, dtype=float))
    head = np.concatenate([[float(request_id), WIRE_VERSION], np.asarray(header, dtype=float).ravel()])
    msg = Float64MultiArray()
    msg.layout.data_offset = int(head.size)
    msg.layout.dim = _dims(kernel, rows.shape[0], rows.shape[1], "params")
    msg.data = np.concatenate([head, rows.ravel()]).tolist()
    return msg


def unpack_request(msg: Float64MultiArray) -> tuple[int, str, np.ndarray, np.ndarray]:
    """Return (request id, kernel name, header, rows); raises ValueError on a malformed message."""
    data = np.asarray(msg.data, dtype=float)
    h = int(msg.layout.data_offset)
    if len(msg.layout.dim) != 2 or h < 2 or data.size < h:
        raise ValueError("episode request: expected 2 layout dims and data_offset >= 2")
    if data[1] != WIRE_VERSION:
        raise ValueError(f"episode request: wire version {data[1]} != {WIRE_VERSION}")
    n, p = int(msg.layout.dim[0].size), int(msg.layout.dim[1].size)
    if data.size != h + n * p:
        raise ValueError(f"episode request: {data.size} doubles, layout says {h} + {n}x{p}")
    return int(data[0]), msg.layout.dim[0].label, data[2:h].copy(), data[h:].reshape(n, p)


def pack_response(request_id: int, results: np.ndarray | None, error: str = "",
                  strings: list[str] | None = None) -> Float64MultiArray:
    res = np.zeros((0, 0)) if results is None else np.atleast_2d(np.asarray(results, dtype=float))
    msg = Float64MultiArray()
    msg.layout.data_offset = 2
    label1 = "results" if strings is None else "results;" + json.dumps([str(x) for x in strings])
    msg.layout.dim = _dims("ok" if not error else f"error: {error}", res.shape[0], res.shape[1], label1)
    msg.data = np.concatenate([[float(request_id), WIRE_VERSION], res.ravel()]).tolist()
    return msg


def unpack_response(msg: Float64MultiArray) -> tuple[int, np.ndarray | None, list[str] | None, str]:
    """Return (request id, results (N, R) or None, per-row strings or None, error ('' when ok))."""
    data = np.asarray(msg.data, dtype=float)
    rid = int(data[0])
    label = msg.layout.dim[0].label if msg.layout.dim else "error: no layout"
    if label != "ok":
        return rid, None, None, label
    n, r = int(msg.layout.dim[0].size), int(msg.layout.dim[1].size)
    if data.size != 2 + n * r:
        return rid, None, None, f"error: response has {data.size} doubles, layout says 2 + {n}x{r}"
    label1 = msg.layout.dim[1].label
    strings = json.loads(label1.split(";", 1)[1]) if label1.startswith("results;") else None
    return rid, data[2:].reshape(n, r), strings, ""
