"""Real-time factor of the live ROS graph vs the direct-mode episode over the same sim time.

    .venv/bin/python bench/bench_transport.py [--duration 1] [--reps 3] [--decimation 1 10]

Measured in one run, on the same machine, with the same preset: (a) direct mode
(`run_episodes`, B = 1, no recording); (b) plant + controller nodes in one process
(EventsExecutor, and SingleThreadedExecutor); (c) plant in this process, controller in a
subprocess. RTF = sim seconds / wall seconds; the graph's wall time runs from the first sensing
(t = 0 published) to the episode end; direct mode is timed from its first to its last tick
(plant construction excluded in both). Episodes stop at the failure event (the plant core stops
integrating a fallen simulation), and graph and direct mode simulate exactly the same ticks.
Two presets: 'delayed' (models/presets/default.yaml, τ_fb = τ_trans = 40 ms; the plant streams 80 ticks ahead) and
'zero_delay' (a round trip per tick). The last line prints the ratios graph/direct.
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


REPO = pathlib.Path(__file__).resolve().parents[1]


def make_presets(folder: pathlib.Path) -> dict[str, pathlib.Path]:
    """'delayed': the shipped models/presets/default.yaml (τ_fb = τ_trans = 40 ms, stands: the
    streaming path over the whole duration); 'zero_delay': the graph tests' zero-delay preset
    (lockstep, one round trip per tick)."""
    sys.path.insert(0, str(REPO / "tests"))
    import ros_util

    paths = ros_util.write_presets(folder, ros_util.model())
    return {"delayed": REPO / "models" / "presets" / "default.yaml", "zero_delay": paths["stands"]}


def run_direct(preset: pathlib.Path, duration: float, reps: int) -> tuple[float, float]:
    """(wall s, sim s) of ``reps`` direct-mode episodes (B = 1, stop at failure, no recording)."""
    sys.path.insert(0, str(REPO / "tests"))
    from ros_util import episode_spec
    from stance_controller.episode import EpisodeConfig, run_episodes
    from stance_sim.physics.model import load_model

    mdl = load_model()
    spec, p = episode_spec(mdl, preset)
    cfg = EpisodeConfig(duration=duration, tau_fb=p.tau_fb, tau_trans=p.tau_trans)
    wall = sim = 0.0
    for _ in range(reps + 1):  # the first episode warms caches up and is not counted
        stamps: list[float] = []
        r = run_episodes(mdl, spec, cfg, nthread=1,
                         on_tick=lambda k, s, u: stamps.append(time.perf_counter()))
        if _ == 0:
            continue
        # plant construction is outside the timed span: from after tick 0 to after the last tick
        wall += stamps[-1] - stamps[0]
        sim += (len(stamps) - 1) * cfg.control_period
    del r
    return wall, sim


def run_graph(preset: pathlib.Path, duration: float, reps: int, domain: int, executor: str,
              two_process: bool, decimation: int) -> tuple[float, float]:
    """(wall s from each t = 0 to its end, summed; sim s) of ``reps`` live-graph episodes
    (the plant's reset between them; start-up of the nodes is not counted)."""
    import rclpy
    from rclpy.parameter import Parameter
    from std_srvs.srv import Trigger

    from stance_controller.controller_node import ControllerNode
    from stance_sim.ros import ros_common as rc
    from stance_sim.ros.plant_node import PlantNode

    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    ex = rc.make_executor(ctx, executor)
    proc = None
    wall = sim = 0.0
    try:
        plant = PlantNode(context=ctx, parameter_overrides=[
            Parameter("preset", value=str(preset)), Parameter("duration", value=duration),
            Parameter("excitation_timeout", value=30.0),
            Parameter("display_decimation", value=decimation)])
        ex.add_node(plant)
        if two_process:
            env = dict(os.environ, ROS_DOMAIN_ID=str(domain), STANCE_EXECUTOR=executor)
            proc = subprocess.Popen([sys.executable, "-m", "stance_controller.controller_node",
                                     "--ros-args", "-p", f"preset:={preset}"], env=env)
        else:
            ex.add_node(ControllerNode(context=ctx, parameter_overrides=[
                Parameter("preset", value=str(preset))]))
        for rep in range(reps):
            if rep:
                plant._srv_reset(None, Trigger.Response())
            deadline = time.monotonic() + 3600
            while plant.state != "ended" and time.monotonic() < deadline:
                ex.spin_once(timeout_sec=0.05)
            if plant.end_reason == "controller_timeout":
                raise RuntimeError("graph episode ended with 'controller_timeout'")
            wall += plant._ended_at - plant._wall0
            sim += float(plant._sensing.t[0])
        return wall, sim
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
    ap.add_argument("--duration", type=float, default=1.0, help="sim s per episode (at most)")
    ap.add_argument("--reps", type=int, default=3, help="episodes per variant")
    ap.add_argument("--decimation", type=int, nargs="+", default=[1, 10],
                    help="display_decimation values to measure")
    ap.add_argument("--cases", nargs="+", default=["delayed", "zero_delay"])
    ap.add_argument("--domain-id", type=int, default=int(os.environ.get("ROS_DOMAIN_ID", "73")))
    args = ap.parse_args(argv)
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    tmp = tempfile.TemporaryDirectory()
    presets = make_presets(pathlib.Path(tmp.name))
    print(f"episodes of ≤ {args.duration} s sim (stop at failure), {args.reps} per variant, "
          f"control period 1 ms, {os.cpu_count()} CPUs")
    ratios = []
    for case in args.cases:
        preset = presets[case]
        w1, s1 = run_direct(preset, args.duration, args.reps)
        print(f"[{case}] direct mode (run_episodes, B=1): sim {s1:6.3f} s wall {w1:7.3f} s "
              f"RTF {s1 / w1:6.3f} ({w1 / s1 * 1e3:6.0f} µs/tick)")
        rows = []
        for dec in args.decimation:
            for label, executor, two in (("1 process, events", "events", False),
                                         ("1 process, single", "single", False),
                                         ("2 processes, events", "events", True)):
                wall, sim = run_graph(preset, args.duration, args.reps, args.domain_id, executor,
                                      two, dec)
                rows.append((f"{case}/{label}/dec{dec}", sim / wall))
                print(f"[{case}] graph {label:20s} dec {dec:3d}: sim {sim:6.3f} s wall {wall:7.3f} s "
                      f"RTF {sim / wall:6.3f} ({wall / sim * 1e3:6.0f} µs/tick)")
        w2, s2 = run_direct(preset, args.duration, args.reps)  # load drift shows up here
        print(f"[{case}] direct mode again:              sim {s2:6.3f} s wall {w2:7.3f} s "
              f"RTF {s2 / w2:6.3f}")
        ref = (s1 + s2) / (w1 + w2)
        ratios += [(name, rtf / ref) for name, rtf in rows]
    tmp.cleanup()
    print("ratio graph RTF / direct RTF: " + "; ".join(f"{n} {r:.2f}" for n, r in ratios))
    return 0


if __name__ == "__main__":
    sys.exit(main())
