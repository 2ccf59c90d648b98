"""The main job end to end on a short episode: `stance-graph --record` (plant + controller +
recorder as processes), then `stance-eval report` on the bag it wrote."""
from __future__ import annotations

import json
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest
from rosbags.highlevel import AnyReader

from stance_eval import bagio, cli
from stance_eval.bagwriter import typestore
from stance_eval.topics import CONTRACT_TOPICS

pytestmark = pytest.mark.ros

REPO = pathlib.Path(__file__).resolve().parents[1]
PRESET = REPO / "models" / "presets" / "default.yaml"
DURATION = 0.5   # s of sim time
#: Topics the plant publishes at every control tick (display_decimation 1).
PER_TICK = [t for t in CONTRACT_TOPICS if t not in ("/stance/status", "/stance/excitation")]
#: per-tick topics the plant sends again with s_0 while it waits for the first excitations
REPEATS_S0 = ("/stance/muscle_states", "/stance/imu", "/stance/head_position", "/stance/head_velocity")


def _graph(tmp_path: pathlib.Path, domain: int) -> tuple[subprocess.CompletedProcess, dict, pathlib.Path]:
    bag = tmp_path / "run" / "bag"
    cmd = [sys.executable, "-m", "stance_controller.graph", "--preset", str(PRESET),
           "--duration", str(DURATION), "--record", str(bag), "--domain-id", str(domain),
           "--progress", "0.5", "--wall-limit", "120"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=150, env=dict(os.environ))
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("STANCE_RESULT ")]
    assert proc.returncode == 0 and len(lines) == 1, (proc.returncode, proc.stdout[-3000:], proc.stderr[-3000:])
    return proc, json.loads(lines[0][len("STANCE_RESULT "):]), bag


def test_graph_record_then_report(tmp_path, ros_domain):
    if not PRESET.exists():
        pytest.skip(f"{PRESET} not present")
    proc, result, bag = _graph(tmp_path, ros_domain)
    ticks = int(result["tick"])
    if result["reason"] == "":
        assert ticks == round(DURATION / 1e-3), result
    assert "recorder subscribed" in proc.stdout and "stance-graph: sim " in proc.stdout, proc.stdout[-2000:]

    # the bag: closed (metadata written), every contract topic, counts = ticks of the episode
    meta = bagio.read_metadata(bag)
    assert meta, "metadata.yaml missing: the bag was not closed"
    with AnyReader([bag], default_typestore=typestore()) as reader:
        counts: dict[str, int] = {}
        for c in reader.connections:
            counts[c.topic] = counts.get(c.topic, 0) + c.msgcount
        assert set(CONTRACT_TOPICS) <= set(counts), sorted(set(CONTRACT_TOPICS) - set(counts))
        for t in PER_TICK:
            if t in REPEATS_S0:
                continue   # checked by stamp below: the plant repeats s_0 until tick 0 is served
            assert counts[t] == ticks + 1, (t, counts[t], ticks)   # t_0 … t_end, none lost
        # the controller answers s_k with u_(k+n) and s_0 with u_0 … u_(n-1): at least every tick
        assert counts["/stance/excitation"] >= ticks + 1, counts["/stance/excitation"]
        # status: the start, periodic ones (every 0.1 s of sim time) and the end
        assert counts["/stance/status"] >= 2 + int(ticks * 1e-3 / 0.1) - 1, counts["/stance/status"]
        conns = [c for c in reader.connections if c.topic == "/stance/com"]
        stamps = [reader.deserialize(raw, c.msgtype).header.stamp for c, _ts, raw in reader.messages(connections=conns)]
        repeated = {}
        for topic in REPEATS_S0:
            mconn = [c for c in reader.connections if c.topic == topic]
            repeated[topic] = [reader.deserialize(raw, c.msgtype).header.stamp
                               for c, _ts, raw in reader.messages(connections=mconn)]
    ns = np.array([s.sec * 10**9 + s.nanosec for s in stamps])
    np.testing.assert_array_equal(ns, np.arange(ticks + 1) * 1_000_000)   # from t = 0, every tick
    # muscle states (and the Imu and head messages of the same tick): every tick exactly once,
    # except s_0, which the plant may repeat while it waits for the controller's first
    # excitations (DDS matching is asymmetric)
    for topic, mstamps in repeated.items():
        mns = np.array([s.sec * 10**9 + s.nanosec for s in mstamps])
        np.testing.assert_array_equal(np.unique(mns), np.arange(ticks + 1) * 1_000_000, err_msg=topic)
        assert (mns[1:][np.diff(mns) == 0] == 0).all() and (np.diff(mns) >= 0).all(), (topic, mns[:10])

    # the report: 0.5 s holds no 30–60 s window → whole recording, said so
    out = tmp_path / "run" / "report"
    assert cli.main(["report", str(bag), "--out", str(out)]) == 0
    for name in ("report.md", "metrics.json", "sway.png", "phase_portrait.png", "cop_spectrum.png",
                 "activations.png"):
        assert (out / name).stat().st_size > 0, name
    m = json.loads((out / "metrics.json").read_text())
    assert m["window_fallback"]["requested_s"] == [30.0, 60.0]
    assert m["sway"]["window"]["used"] == [0.0, pytest.approx(ticks * 1e-3)]
    assert m["n_samples"] == ticks + 1
    assert "whole recording is analysed instead" in (out / "report.md").read_text()
