"""Recorder CPU per message: SingleThreadedExecutor vs EventsExecutor, measured in one run.

    .venv/bin/python bench/bench_recorder.py [--ticks 6000] [--rate 600] [--reps 2]

A publisher subprocess sends the plant's per-tick topics (10 stamped topics with 70-element
JointStates where the plant sends them, plus /clock; reliable, keep-last 1000, /clock 10) at
``rate`` ticks per wall second, as the live graph does at RTF ``rate``/1000. The recorder
(stance_eval.recorder_node.RecorderNode, MCAP, flush every wall second) runs in this process on
each executor in turn; its CPU time is taken from the first to the last message written. The
figure is messages per CPU second (higher = more headroom to keep up on a loaded machine) and
whether every tick was recorded. The last line prints the ratio events/single.
"""
from __future__ import annotations

import argparse
import os
import pathlib
import resource
import subprocess
import sys
import tempfile
import time

PUBLISHER = r'''
import sys, time, rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy, HistoryPolicy
from sensor_msgs.msg import JointState
from geometry_msgs.msg import PointStamped, Vector3Stamped, WrenchStamped
from rosgraph_msgs.msg import Clock
N, rate = int(sys.argv[1]), float(sys.argv[2])
rclpy.init()
n = rclpy.create_node("bench_publisher")
q = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)
qc = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)
topics = [("/stance/muscle_states", JointState, 70), ("/stance/fiber_states", JointState, 70),
          ("/stance/activation", JointState, 70), ("/joint_states", JointState, 10),
          ("/stance/excitation", JointState, 70), ("/stance/com", PointStamped, 0),
          ("/stance/com_velocity", Vector3Stamped, 0), ("/stance/cop", PointStamped, 0),
          ("/stance/grf/right", WrenchStamped, 0), ("/stance/grf/left", WrenchStamped, 0)]
pubs = []
for t, cls, k in topics:
    m = cls()
    if cls is JointState:
        m.name = [f"muscle_{i}" for i in range(k)]; m.position = [0.1] * k; m.velocity = [0.2] * k
    pubs.append((n.create_publisher(cls, t, q), m))
pc, mc = n.create_publisher(Clock, "/clock", qc), Clock()
while n.count_subscribers("/stance/com") == 0:
    rclpy.spin_once(n, timeout_sec=0.1)
time.sleep(1.0)
t0 = time.monotonic()
for k in range(N):
    sec, ns = divmod(k * 1_000_000, 1_000_000_000)
    mc.clock.sec, mc.clock.nanosec = sec, ns
    pc.publish(mc)
    for p, m in pubs:
        m.header.stamp.sec, m.header.stamp.nanosec = sec, ns
        p.publish(m)
    d = t0 + (k + 1) / rate - time.monotonic()
    if d > 0:
        time.sleep(d)
time.sleep(5)
'''


def measure(kind: str, ticks: int, rate: float, folder: pathlib.Path) -> tuple[int, float, float, str]:
    """(messages written, wall s, CPU s, loss report) of one recording on executor ``kind``."""
    import rclpy

    from stance_eval.recorder_node import RecorderNode
    from stance_sim.ros import ros_common as rc
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = RecorderNode(output=str(folder / f"bag_{kind}_{time.monotonic_ns()}"), discover=False, context=ctx)
    ex = rc.make_executor(ctx, kind)
    ex.add_node(node)
    pub = subprocess.Popen([sys.executable, "-c", PUBLISHER, str(ticks), str(rate)])
    expected = ticks * 11
    started = r0 = None
    last, last_change = 0, time.monotonic()
    try:
        while time.monotonic() - last_change < (30.0 if started is None else 2.0):
            ex.spin_once(timeout_sec=0.05)
            total = sum(node.writer.counts.values())
            if total != last:
                if started is None:
                    started, r0 = time.monotonic(), resource.getrusage(resource.RUSAGE_SELF)
                last, last_change = total, time.monotonic()
            if total >= expected:
                break
        r1 = resource.getrusage(resource.RUSAGE_SELF)
        wall = last_change - started
        cpu = (r1.ru_utime + r1.ru_stime) - (r0.ru_utime + r0.ru_stime)
        report = node.loss_report()
    finally:
        pub.terminate()
        pub.wait()
        node.close()
        ex.remove_node(node)
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)
    return last, wall, cpu, report


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ticks", type=int, default=6000)
    ap.add_argument("--rate", type=float, default=600.0, help="ticks per wall second")
    ap.add_argument("--reps", type=int, default=2)
    args = ap.parse_args()
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    best: dict[str, float] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for rep in range(args.reps):
            for kind in ("single", "events"):
                n, wall, cpu, report = measure(kind, args.ticks, args.rate, pathlib.Path(tmp))
                rate = n / cpu if cpu > 0 else float("nan")
                best[kind] = max(best.get(kind, 0.0), rate)
                print(f"rep {rep} {kind:6s}: {n} of {args.ticks * 11} messages in {wall:.2f} s wall, "
                      f"{cpu:.2f} s CPU = {rate:,.0f} messages per CPU s; {report}", flush=True)
    print(f"best messages per CPU s: single {best['single']:,.0f}, events {best['events']:,.0f}; "
          f"events/single = {best['events'] / best['single']:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
