"""`stance-graph`: bring up plant + controller (+ recorder) as processes, run one episode, take it down.

    stance-graph --preset models/presets/NAME.yaml [--duration 5] [--controller neural|pd]
                 [--record] [--record-arg ARG ...] [--real-time-factor 0] [--domain-id N]

The plant runs with ``exit_on_end`` and prints one ``STANCE_RESULT {json}`` line when the episode
ends; the graph relays it, then stops the other processes with SIGINT, and SIGTERM (then SIGKILL)
after a grace period. Exit code: 0 when the episode ran to its end (standing or fallen — that is a
result), 1 when it ended with 'controller_timeout', a process failed, or the wall-time limit passed.
"""
from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import threading
import time


def _ros_args(params: dict) -> list[str]:
    out = ["--ros-args"]
    for k, v in params.items():
        if isinstance(v, bool):
            v = "true" if v else "false"
        elif isinstance(v, (list, tuple)):
            v = "[" + ",".join(repr(float(x)) for x in v) + "]"
        out += ["-p", f"{k}:={v}"]
    return out


def plant_command(params: dict) -> list[str]:
    """Command line of a plant process with the given ROS parameters."""
    return [sys.executable, "-m", "stance_sim.plant_node"] + _ros_args(params)


def controller_command(params: dict, kind: str = "neural") -> list[str]:
    """Command line of a controller process ('neural' or 'pd')."""
    module = {"neural": "stance_controller.controller_node", "pd": "stance_controller.pd_node"}
    if kind not in module:
        raise ValueError(f"controller: unknown kind {kind!r} (use 'neural' or 'pd')")
    return [sys.executable, "-m", module[kind]] + _ros_args(params)


def stop_processes(procs: list[subprocess.Popen], grace: float = 5.0) -> None:
    """SIGINT every live process, SIGTERM those alive after ``grace`` s, SIGKILL after another."""
    for sig, wait in ((signal.SIGINT, grace), (signal.SIGTERM, grace), (signal.SIGKILL, 2.0)):
        live = [p for p in procs if p.poll() is None]
        if not live:
            return
        for p in live:
            try:
                p.send_signal(sig)
            except ProcessLookupError:
                pass
        end = time.monotonic() + wait
        for p in live:
            try:
                p.wait(timeout=max(0.0, end - time.monotonic()))
            except subprocess.TimeoutExpired:
                pass


def _parse(argv):
    p = argparse.ArgumentParser(prog="stance-graph", description=__doc__.splitlines()[0])
    p.add_argument("--preset", default="", help="preset YAML (initial state and controller values)")
    p.add_argument("--duration", type=float, default=5.0, help="episode length, s of sim time")
    p.add_argument("--controller", default="neural", choices=("neural", "pd"))
    p.add_argument("--real-time-factor", type=float, default=0.0, help="0 = as fast as possible")
    p.add_argument("--excitation-timeout", type=float, default=10.0, help="wall s")
    p.add_argument("--display-decimation", type=int, default=1)
    p.add_argument("--record", action="store_true", help="also run stance-record")
    p.add_argument("--record-arg", action="append", default=[],
                   help="extra argument for stance-record (repeatable)")
    p.add_argument("--plant-param", action="append", default=[], metavar="NAME:=VALUE",
                   help="extra plant parameter (repeatable)")
    p.add_argument("--controller-param", action="append", default=[], metavar="NAME:=VALUE",
                   help="extra controller parameter (repeatable)")
    p.add_argument("--domain-id", type=int, default=None, help="ROS_DOMAIN_ID for all processes")
    p.add_argument("--wall-limit", type=float, default=3600.0, help="give up after this many wall s")
    p.add_argument("--grace", type=float, default=5.0, help="s between SIGINT and SIGTERM")
    return p.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    args = _parse(sys.argv[1:] if argv is None else argv)
    env = dict(os.environ)
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    if args.domain_id is not None:
        env["ROS_DOMAIN_ID"] = str(args.domain_id)
    if args.preset and not os.path.isfile(args.preset):
        print(f"error: preset: file {args.preset!r} not found", file=sys.stderr)
        return 2
    plant_p = {"duration": args.duration, "real_time_factor": args.real_time_factor,
               "excitation_timeout": args.excitation_timeout, "exit_on_end": True,
               "display_decimation": args.display_decimation}
    ctrl_p: dict = {}
    if args.preset:
        plant_p["preset"] = os.path.abspath(args.preset)
        if args.controller == "neural":
            ctrl_p["preset"] = os.path.abspath(args.preset)
    plant_cmd = plant_command(plant_p) + [x for kv in args.plant_param for x in ("-p", kv)]
    ctrl_cmd = controller_command(ctrl_p, args.controller)
    if args.controller_param:
        if "--ros-args" not in ctrl_cmd:
            ctrl_cmd.append("--ros-args")
        ctrl_cmd += [x for kv in args.controller_param for x in ("-p", kv)]
    procs: list[subprocess.Popen] = []
    result: dict = {}
    try:
        if args.record:
            procs.append(subprocess.Popen([sys.executable, "-m", "stance_eval.recorder_node"]
                                          + args.record_arg, env=env))
        procs.append(subprocess.Popen(ctrl_cmd, env=env))
        plant = subprocess.Popen(plant_cmd, env=env, stdout=subprocess.PIPE, text=True)
        procs.append(plant)

        def relay():
            for line in plant.stdout:
                if line.startswith("STANCE_RESULT "):
                    result.update(json.loads(line[len("STANCE_RESULT "):]))
                sys.stdout.write(line)
                sys.stdout.flush()

        t = threading.Thread(target=relay, daemon=True)
        t.start()
        deadline = time.monotonic() + args.wall_limit
        while plant.poll() is None:
            if any(p.poll() not in (None, 0) for p in procs if p is not plant):
                print("error: a graph process exited early", file=sys.stderr)
                break
            if time.monotonic() > deadline:
                print("error: wall-time limit reached", file=sys.stderr)
                break
            time.sleep(0.1)
        t.join(timeout=2.0)
    except KeyboardInterrupt:
        pass
    finally:
        stop_processes(procs, args.grace)
    if not result:
        return 1
    return 1 if result.get("reason") == "controller_timeout" else 0


if __name__ == "__main__":
    sys.exit(main())
