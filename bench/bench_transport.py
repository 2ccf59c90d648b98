"""Real-time factor of the live ROS graph vs the direct-mode episode over the same sim time.

    .venv/bin/python bench/bench_transport.py [--duration 2] [--preset PATH] [--decimation 1 10]

Measured in one run, on the same machine, with the same preset: (a) direct mode
(`run_episodes`, B = 1, no recording); (b) plant + controller nodes in one process
(EventsExecutor, and SingleThreadedExecutor); (c) plant in this process, controller in a
subprocess. RTF = sim seconds / wall seconds; the graph's wall time runs from the first sensing
(t = 0 published) to the episode end. Episodes run with stop_on_failure off, so every variant
simulates the full duration. The last line prints the ratios graph/direct.
"""
from __future__ import annotations

import argparse
import os
import pathlib
import signal
import subprocess
import sys
import tempfile
import time

import numpy as np
import yaml

REPO = pathlib.Path(__file__).resolve().parents[1]


def make_preset(folder: pathlib.Path, P: float = 50.0, D: float = 5.0, u: float = 0.1) -> pathlib.Path:
    """A full preset: the paper preset's posture and delays, Eq 12–14 gains (P, D), uniform u_ff."""
    from stance_controller.gains import pd_pattern
    from stance_sim.model import load_model

    doc = yaml.safe_load((REPO / "models" / "presets" / "paper_table2.yaml").read_text())
    doc.update(name="bench_transport", kind="full")
    doc["u_ff"] = {p: float(u) for p in load_model().pair_names}
    doc["gains"] = {k: float(v) for k, v in pd_pattern(P, D).items()}
    doc["provenance"] = {"purpose": "transport benchmark"}
    path = folder / "bench.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


def run_direct(preset: pathlib.Path, duration: float) -> float:
    """Wall seconds of one direct-mode episode."""
    sys.path.insert(0, str(REPO / "tests"))
    from ros_util import episode_spec
    from stance_controller.episode import EpisodeConfig, run_episodes
    from stance_sim.model import load_model

    mdl = load_model()
    spec, p = episode_spec(mdl, preset)
    cfg = EpisodeConfig(duration=duration, tau_fb=p.tau_fb, tau_trans=p.tau_trans,
                        stop_on_failure=False)
    t0 = time.perf_counter()
    run_episodes(mdl, spec, cfg, nthread=1)
    return time.perf_counter() - t0


def run_graph(preset: pathlib.Path, duration: float, domain: int, executor: str,
              two_process: bool, decimation: int) -> tuple[float, int]:
    """(wall seconds from t = 0 to the end, ticks) of one live-graph episode."""
    import rclpy
    from rclpy.parameter import Parameter

    from stance_controller.controller_node import ControllerNode
    from stance_sim import ros_common as rc
    from stance_sim.plant_node import PlantNode

    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    ex = rc.make_executor(ctx, executor)
    proc = None
    try:
        plant = PlantNode(context=ctx, parameter_overrides=[
            Parameter("preset", value=str(preset)), Parameter("duration", value=duration),
            Parameter("stop_on_failure", value=False), Parameter("excitation_timeout", value=30.0),
            Parameter("display_decimation", value=decimation)])
        ex.add_node(plant)
        if two_process:
            env = dict(os.environ, ROS_DOMAIN_ID=str(domain), STANCE_EXECUTOR=executor)
            proc = subprocess.Popen([sys.executable, "-m", "stance_controller.controller_node",
                                     "--ros-args", "-p", f"preset:={preset}"], env=env)
        else:
            ex.add_node(ControllerNode(context=ctx, parameter_overrides=[
                Parameter("preset", value=str(preset))]))
        deadline = time.monotonic() + 3600
        while plant.state != "ended" and time.monotonic() < deadline:
            ex.spin_once(timeout_sec=0.05)
        if plant.end_reason:
            raise RuntimeError(f"graph episode ended with {plant.end_reason!r}")
        return plant._ended_at - plant._wall0, plant._k
    finally:
        if proc is not None:
            proc.send_signal(signal.SIGINT)
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
        for n in list(ex.get_nodes()):
            ex.remove_node(n)
            n.destroy_node()
        ex.shutdown(timeout_sec=1.0)
        rclpy.try_shutdown(context=ctx)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=2.0, help="sim s per episode")
    ap.add_argument("--preset", default="", help="full preset YAML (default: a generated one)")
    ap.add_argument("--decimation", type=int, nargs="+", default=[1, 10],
                    help="display_decimation values to measure")
    ap.add_argument("--domain-id", type=int, default=int(os.environ.get("ROS_DOMAIN_ID", "73")))
    args = ap.parse_args(argv)
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    tmp = tempfile.TemporaryDirectory()
    preset = pathlib.Path(args.preset) if args.preset else make_preset(pathlib.Path(tmp.name))
    D = args.duration
    print(f"sim duration {D} s per episode, control period 1 ms, CPU count {os.cpu_count()}")
    wall_direct = run_direct(preset, D)
    rtf_direct = D / wall_direct
    print(f"direct mode (run_episodes, B=1):           wall {wall_direct:7.3f} s  RTF {rtf_direct:6.3f}")
    rows = []
    for dec in args.decimation:
        for label, executor, two in (("1 process, EventsExecutor", "events", False),
                                     ("1 process, SingleThreaded", "single", False),
                                     ("2 processes, EventsExecutor", "events", True)):
            wall, k = run_graph(preset, D, args.domain_id, executor, two, dec)
            rtf = D / wall
            rows.append((f"{label}, decimation {dec}", rtf))
            print(f"graph: {label:28s} dec {dec:3d}: wall {wall:7.3f} s  RTF {rtf:6.3f} "
                  f"({wall / k * 1e6:6.0f} µs/tick)")
    # a second direct run, so drift in machine load shows up as a changed direct figure
    wall_direct2 = run_direct(preset, D)
    print(f"direct mode again:                          wall {wall_direct2:7.3f} s  RTF {D / wall_direct2:6.3f}")
    ref = D / (0.5 * (wall_direct + wall_direct2))
    print("ratio graph/direct RTF: " + "; ".join(f"{name}: {rtf / ref:.3f}" for name, rtf in rows))
    tmp.cleanup()
    return 0


if __name__ == "__main__":
    sys.exit(main())
