"""``stance-optimizer``: a design stage of ``stance-optimize`` (``gains`` or ``joint``) as a ROS 2 node.

Parameters: ``stage`` and one per ``stance-optimize`` option (the option's name with '_' for '-',
e.g. ``max_iter``, ``stage_generations``, ``seed_preset``), same types and defaults, except
``backend`` (default ``ros``: the ``stance_worker_*`` nodes on the domain). An option whose CLI
default is empty or unset (``--out``, ``--sigma``, ``--channels``, …) is a typed parameter without
a value until it is set. The values are read when ``~/start`` is called.

Services (std_srvs/Trigger): ``~/start`` runs the stage in a worker thread (refused while one
runs, or with the parameter at fault named); ``~/stop`` ends it after the generation in progress,
whose checkpoint is written (set ``resume`` true and start again to continue bit-identically);
``~/status`` answers with the state as JSON. Topic ``~/progress`` (std_msgs/String, latched):
the same JSON at each state change and after every generation (generation, best J, ETA).
The run folder (preset, checkpoints, tables) is exactly what ``stance-optimize`` writes.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import threading
import traceback
from typing import Any

from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.exceptions import ParameterUninitializedException
from rclpy.node import Node
from rclpy.parameter import Parameter
from std_msgs.msg import String
from std_srvs.srv import Trigger

from stance_sim.ros import ros_common as rc
from stance_sim.errors import UserInputError

from . import cli
from .progress import StopRequested

#: the stages the node runs (the ones whose generations report progress and can stop)
STAGES = ("gains", "joint")
#: options that are not settings of these stages: ``--report`` only merges tables; the posture and
#: u_ff-grid stages' own options
NOT_PARAMETERS = ("report", "w_static", "w_omega", "grid", "p_values", "d_values", "uff_duration", "window", "chunk")
#: node defaults that differ from the CLI's
NODE_DEFAULTS = {"backend": "ros"}
#: the state values of ``~/status`` and ``~/progress``
IDLE, RUNNING, STOPPING, STOPPED, COMPLETED, FAILED = "idle", "running", "stopping", "stopped", "completed", "failed"


def _param_type(action: argparse.Action) -> Parameter.Type:
    """The ROS parameter type of a stance-optimize option."""
    if isinstance(action, argparse._StoreTrueAction):
        return Parameter.Type.BOOL
    kind = {int: "INTEGER", float: "DOUBLE"}.get(action.type, "STRING")
    many = action.nargs not in (None, "?")
    return Parameter.Type[kind + ("_ARRAY" if many else "")]


def _plain(value: Any) -> Any:
    """A parameter value as the CLI's parser would give it (arrays as lists)."""
    return list(value) if isinstance(value, (list, tuple)) or hasattr(value, "typecode") else value


def _check_action(action: argparse.Action, value: Any) -> None:
    """UserInputError naming the parameter when ``value`` breaks the option's choices or count."""
    name = action.dest
    values = value if isinstance(value, list) else [value]
    if action.choices is not None and any(v not in action.choices for v in values):
        raise UserInputError(f"{name}: must be among {', '.join(repr(c) for c in action.choices)}, got {value!r}")
    if isinstance(action.nargs, int) and action.nargs > 0 and len(values) != action.nargs:
        raise UserInputError(f"{name}: needs {action.nargs} values, got {len(values)}")
    if action.nargs == "+" and not values:
        raise UserInputError(f"{name}: needs at least one value")


def _finite(v: Any) -> Any:
    """JSON-safe: NaN and ±inf as null."""
    return None if isinstance(v, float) and not math.isfinite(v) else v


class OptimizerNode(Node):
    """The optimizer's design stages behind ``~/start``, ``~/stop``, ``~/status`` and ``~/progress``."""

    def __init__(self, node_name: str = "stance_optimizer", *, context=None, parameter_overrides=None,
                 cli_args=None) -> None:
        super().__init__(node_name, context=context, parameter_overrides=parameter_overrides,
                         cli_args=cli_args)
        self._actions = {a.dest: a for a in cli.option_actions() if a.dest not in NOT_PARAMETERS}
        self.declare_parameter("stage", "joint", ParameterDescriptor(
            description=f"the stance-optimize stage to run: {', '.join(STAGES)}"))
        for dest, action in self._actions.items():
            self._declare_option(dest, action)
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._state: dict[str, Any] = {"state": IDLE}
        self._pub = self.create_publisher(String, "~/progress", rc.QOS_STATUS)
        self.create_service(Trigger, "~/start", self._srv_start)
        self.create_service(Trigger, "~/stop", self._srv_stop)
        self.create_service(Trigger, "~/status", self._srv_status)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.options()  # a bad parameter stops the node at start-up, named
        self._publish()

    def _declare_option(self, dest: str, action: argparse.Action) -> None:
        default = NODE_DEFAULTS.get(dest, action.default)
        desc = ParameterDescriptor(description=f"stance-optimize {action.option_strings[0]}: {action.help or ''}")
        ptype = _param_type(action)
        if default is None or (isinstance(default, (list, tuple)) and not default):
            self.declare_parameter(dest, ptype, desc)  # typed, no value: the CLI's unset default
        else:
            self.declare_parameter(dest, _plain(default), desc)

    # ------------------------------------------------------------------ options
    def options(self) -> argparse.Namespace:
        """The stage's options from the parameters (the CLI's defaults for unset ones)."""
        stage = self.get_parameter("stage").value
        if stage not in STAGES:
            raise UserInputError(f"stage: must be one of {', '.join(repr(s) for s in STAGES)}, got {stage!r}")
        args = cli.stage_defaults(stage)
        for dest, action in self._actions.items():
            try:
                value = _plain(self.get_parameter(dest).value)
            except ParameterUninitializedException:
                continue
            _check_action(action, value)
            setattr(args, dest, value)
        return args

    def _on_set_parameters(self, params: list[Parameter]) -> SetParametersResult:
        """Refuse a value the option would refuse (choices, count); the next start reads the rest."""
        for p in params:
            try:
                if p.name == "stage" and p.value not in STAGES:
                    raise UserInputError(f"stage: must be one of {', '.join(repr(s) for s in STAGES)}, got {p.value!r}")
                if p.name in self._actions and p.type_ != Parameter.Type.NOT_SET:
                    _check_action(self._actions[p.name], _plain(p.value))
            except UserInputError as exc:
                return SetParametersResult(successful=False, reason=str(exc))
        return SetParametersResult(successful=True)

    # ------------------------------------------------------------------ services
    def _srv_start(self, _req, resp):
        with self._lock:
            if self._thread is not None and self._thread.is_alive():
                resp.success, resp.message = False, f"a {self._state.get('stage')} run is in progress; call stop first"
                return resp
            try:
                args = self.options()
            except UserInputError as exc:
                resp.success, resp.message = False, str(exc)
                return resp
            self._stop.clear()
            run = str(cli.run_folder(args))
            self._state = {"state": RUNNING, "stage": args.stage, "out": run, "resume": bool(args.resume)}
            self._thread = threading.Thread(target=self._run, args=(args,), name="stance-optimizer-run", daemon=True)
            self._thread.start()
        self._publish()
        resp.success, resp.message = True, f"{args.stage} started in {run}"
        return resp

    def _srv_stop(self, _req, resp):
        with self._lock:
            running = self._thread is not None and self._thread.is_alive()
            if running:
                self._stop.set()
                self._state["state"] = STOPPING
        if not running:
            resp.success, resp.message = False, "no run in progress"
            return resp
        self._publish()
        resp.success, resp.message = True, "stopping after the generation in progress (its checkpoint is kept)"
        return resp

    def _srv_status(self, _req, resp):
        resp.success, resp.message = True, self.status_json()
        return resp

    # ------------------------------------------------------------------ the run (worker thread)
    def _observe(self, update: dict[str, Any]) -> None:
        """Progress of a generation (its checkpoint is written): publish it; stop if asked."""
        with self._lock:
            self._state.update(label=update["label"], generation=update["unit"], total=update["total"],
                               best_j=update.get("best J"), gen_j=update.get("gen J"),
                               best_t_fail=update.get("best T_fail"), eta_s=update["eta_s"],
                               episodes_per_s=update["episodes_per_s"], elapsed_s=update["elapsed_s"])
        self._publish()
        if self._stop.is_set():
            with self._lock:
                self._state["stopped_after"] = f"{update['label']} {update['unit']}"
            raise StopRequested(f"stop requested after generation {update['unit']}")

    def _run(self, args: argparse.Namespace) -> None:
        final: dict[str, Any]
        try:
            cli.run_stage(args, observer=self._observe)   # the joint design returns when stopped
            final = {"state": STOPPED if "stopped_after" in self.state else COMPLETED}
        except StopRequested:
            final = {"state": STOPPED}
        except (UserInputError, SystemExit) as exc:  # the stage's own checks: one line, as the CLI prints
            final = {"state": FAILED, "error": str(exc)}
            self.get_logger().error(f"{args.stage}: {exc}")
        except Exception as exc:  # a fault: logged with its traceback, reported in the status
            final = {"state": FAILED, "error": f"{type(exc).__name__}: {exc}"}
            self.get_logger().error(f"{args.stage} failed: {exc}\n{traceback.format_exc()}")
        with self._lock:
            self._state.update(final)
        self._publish()

    def wait(self, timeout: float | None = None) -> bool:
        """Wait for the run in progress (if any) to end; True when none is left."""
        t = self._thread
        if t is not None:
            t.join(timeout)
        return t is None or not t.is_alive()

    def shutdown_run(self) -> None:
        """Stop a run in progress after its generation and wait for it (on SIGINT/SIGTERM)."""
        self._stop.set()
        self.wait()

    # ------------------------------------------------------------------ state
    @property
    def state(self) -> dict[str, Any]:
        with self._lock:
            return dict(self._state)

    def status_json(self) -> str:
        return json.dumps({k: _finite(v) for k, v in self.state.items()}, allow_nan=False)

    def _publish(self) -> None:
        self._pub.publish(String(data=self.status_json()))


def main(args: list[str] | None = None) -> int:
    """Console entry point ``stance-optimizer`` / ``ros2 run stance_optimizer optimizer``."""
    return rc.run_main(lambda: OptimizerNode(), args, finish=lambda node: node.shutdown_run())


if __name__ == "__main__":
    sys.exit(main())
