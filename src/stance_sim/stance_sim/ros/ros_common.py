"""Shared ROS 2 plumbing for the stance nodes: the contract's names and QoS as rclpy objects, sim-time
stamps, executors, and ``run_main``, the body of every console entry point.

Everything here is transport only (no physics). Sim time is carried as integer nanoseconds so
that the stamp of control tick k is exactly ``k * period_ns`` and maps back to k without rounding.
"""
from __future__ import annotations

import array
import os
import signal
import sys
import traceback
from typing import Callable, Iterable, Sequence

import numpy as np

# --- discovery ----------------------------------------------------------------------------------


def ensure_localhost_discovery() -> None:
    """Default the DDS discovery range to this machine (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST).

    A value already set by the user is kept. Called by :func:`run_main` and by every other place
    that initialises rclpy itself (before ``rclpy.init``, which reads it); importing this module
    changes nothing.
    """
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")


import rclpy  # noqa: E402
from rclpy.qos import (  # noqa: E402
    DurabilityPolicy,
    HistoryPolicy,
    QoSProfile,
    ReliabilityPolicy,
)

# --- names (relative: a node in namespace /g1 uses /g1/stance/...; see stance_sim.schema.contract) -----
from stance_sim.schema import contract as C  # noqa: E402
from stance_sim.errors import UserInputError  # noqa: E402
from stance_sim.schema.contract import (  # noqa: E402,F401  (re-exported: the nodes' names)
    PELVIS_NAMES, SRV_RESET, SRV_START, SRV_STOP, STREAM_DEPTH, TOPIC_ACTIVATION, TOPIC_CLOCK,
    TOPIC_COM, TOPIC_COM_VELOCITY, TOPIC_COP, TOPIC_EXCITATION, TOPIC_FIBER_STATES, TOPIC_GRF_LEFT,
    TOPIC_GRF_RIGHT, TOPIC_JOINT_STATES, TOPIC_MARKERS, TOPIC_MUSCLE_STATES, TOPIC_STATUS,
    WORLD_FRAME, QosSpec, absolute,
)

# --- QoS ----------------------------------------------------------------------------------------


def qos_profile(spec: QosSpec) -> QoSProfile:
    """The rclpy QoSProfile of a :class:`stance_sim.schema.contract.QosSpec`."""
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=spec.depth,
        reliability=ReliabilityPolicy.RELIABLE if spec.reliability == "reliable"
        else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if spec.durability == "transient_local"
        else DurabilityPolicy.VOLATILE)


#: Per-tick data the control loop depends on (muscle states, excitation): reliable, deep history,
#: so no sample is ever dropped and results do not depend on scheduling.
QOS_STREAM = qos_profile(C.QOS_STREAM)
#: Display / recording topics (joint states, CoM, CoP, GRF, fibre states, activation).
QOS_DISPLAY = QOS_STREAM
#: /clock (rclpy's time source subscribes to it; a little history so a recorder sees every tick).
QOS_CLOCK = qos_profile(C.QOS_CLOCK)
#: Status: latched (transient local), so a node that joins late sees the last episode state.
QOS_STATUS = qos_profile(C.QOS_STATUS)
#: RViz markers.
QOS_MARKERS = qos_profile(C.QOS_MARKERS)

# --- sim time -----------------------------------------------------------------------------------


def period_ns(period: float) -> int:
    """Control period in integer nanoseconds; raises ValueError if it is not a whole number of ns."""
    return C.period_ns(period)


def set_stamp(stamp, ns: int) -> None:
    """Write integer nanoseconds into a builtin_interfaces/Time (in place)."""
    stamp.sec, stamp.nanosec = divmod(int(ns), 1_000_000_000)


def stamp_ns(stamp) -> int:
    """builtin_interfaces/Time → integer nanoseconds."""
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def tick_of(stamp, per_ns: int) -> int | None:
    """Control tick index for a stamp, or None when the stamp is not on the tick grid."""
    ns = stamp_ns(stamp)
    k, rem = divmod(ns, per_ns)
    return int(k) if rem == 0 else None


# --- message helpers ----------------------------------------------------------------------------


def fill_joint_state(msg, ns: int, names: Sequence[str] | None, position=None, velocity=None,
                     effort=None) -> None:
    """Fill a sensor_msgs/JointState in place (names only if given: reuse across ticks)."""
    set_stamp(msg.header.stamp, ns)
    if names is not None:
        msg.name = list(names)
    # array('d') assignment from a float64 ndarray is the fast path in rclpy's generated setters
    msg.position = _as_f64(position)
    msg.velocity = _as_f64(velocity)
    msg.effort = _as_f64(effort)


def _as_f64(x) -> array.array:
    """float64 array.array from anything array-like (bytes copy: the fast path for rclpy setters)."""
    out = array.array("d")
    if x is not None:
        out.frombytes(np.ascontiguousarray(x, dtype=np.float64).ravel().tobytes())
    return out


def as_numpy(seq) -> np.ndarray:
    """A received float64 sequence (array.array or list) as a new float64 ndarray."""
    if isinstance(seq, array.array) and seq.typecode == "d":
        return np.frombuffer(seq, dtype=np.float64).copy()
    return np.asarray(seq, dtype=np.float64)


def name_index(expected: Sequence[str]) -> dict[str, int]:
    """Map name → position (for accepting arrays in any order by name)."""
    return {n: i for i, n in enumerate(expected)}


def reorder_by_name(names: Iterable[str], values: Sequence[float], index: dict[str, int],
                    field: str) -> np.ndarray:
    """Return ``values`` re-ordered into ``index``'s order; raise ValueError naming the problem.

    Every expected name must appear exactly once; unknown names are rejected.
    """
    names = list(names)
    n = len(index)
    if len(names) != len(values):
        raise ValueError(f"{field}: {len(names)} names but {len(values)} values")
    if len(names) == n and all(index.get(nm, -1) == i for i, nm in enumerate(names)):
        return np.asarray(values, dtype=np.float64)  # already in order (the common case)
    out = np.full(n, np.nan)
    seen = np.zeros(n, dtype=bool)
    unknown = []
    for nm, v in zip(names, values):
        i = index.get(nm)
        if i is None:
            unknown.append(nm)
            continue
        if seen[i]:
            raise ValueError(f"{field}: name {nm!r} given twice")
        seen[i] = True
        out[i] = v
    if unknown:
        raise ValueError(f"{field}: unknown names {unknown[:5]}{' …' if len(unknown) > 5 else ''}")
    if not seen.all():
        missing = [nm for nm, i in index.items() if not seen[i]]
        raise ValueError(f"{field}: missing {len(missing)} names, e.g. {missing[:5]}")
    return out


# --- executors and main -------------------------------------------------------------------------


def make_executor(context=None, kind: str = "events"):
    """Executor for the stance nodes: 'events' (rclpy.experimental.EventsExecutor, the default:
    several-fold lower per-callback cost) or 'single' (SingleThreadedExecutor)."""
    if kind == "events":
        from rclpy.experimental import EventsExecutor
        return EventsExecutor(context=context)
    if kind == "single":
        from rclpy.executors import SingleThreadedExecutor
        return SingleThreadedExecutor(context=context)
    raise ValueError(f"executor: unknown kind {kind!r} (use 'events' or 'single')")


def executor_kind_from_env() -> str:
    """STANCE_EXECUTOR=events|single picks the executor of the console entry points."""
    return os.environ.get("STANCE_EXECUTOR", "events")


def run_main(make_node: Callable[[], object], args: list[str] | None = None,
             until: Callable[[object], bool] | None = None, *, executor: str | None = None,
             body: Callable[[object, object, Callable[[], bool]], int | None] | None = None,
             on_signal: Callable[[object, object, Callable[[], bool]], None] | None = None,
             finish: Callable[[object], None] | None = None,
             after_shutdown: Callable[[object], int | None] | None = None) -> int:
    """The one body of every console entry point: LOCALHOST discovery default, init, build the
    node, spin until SIGINT/SIGTERM or until ``until(node)`` is true, then destroy the node and
    shut down cleanly.

    rclpy's own signal handlers are replaced by ones that only set a flag, checked between
    executor turns (≤ 0.1 s), so a signal never invalidates the context in the middle of a
    callback. Bad parameters or input (:class:`stance_sim.errors.UserInputError`) exit with code 2
    and one line; any other exception keeps its traceback.

    args: rclpy's argv (default ``sys.argv``: ``--ros-args`` remaps, ``-p`` parameters).
    executor: 'events' | 'single' (default ``STANCE_EXECUTOR``, else 'events').
    body(node, executor, stopped): replaces the spin loop (e.g. replaying a bag); its int return
    value is the exit code. on_signal(node, executor, signalled_twice): runs after a signal ended
    the spin (e.g. draining queues). finish(node): runs before the node is destroyed, whatever
    happened. after_shutdown(node): runs last; an int return value replaces the exit code."""
    ensure_localhost_discovery()
    from rclpy.signals import SignalHandlerOptions

    rclpy.init(args=args if args is not None else sys.argv,
               signal_handler_options=SignalHandlerOptions.NO)
    signals = {"count": 0}

    def _on_signal(signum, _frame):
        signals["count"] += 1

    previous = {sig: signal.signal(sig, _on_signal) for sig in (signal.SIGINT, signal.SIGTERM)}
    node = None
    ex = make_executor(kind=executor or executor_kind_from_env())
    code = 0
    try:
        node = make_node()
        ex.add_node(node)
        if body is not None:
            code = body(node, ex, lambda: signals["count"] > 0) or 0
        else:
            while rclpy.ok() and signals["count"] == 0:
                ex.spin_once(timeout_sec=0.1)
                if until is not None and until(node):
                    break
        if signals["count"] and on_signal is not None:
            on_signal(node, ex, lambda: signals["count"] > 1)
    except KeyboardInterrupt:
        pass
    except UserInputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        code = 2
    finally:
        if node is not None and finish is not None:
            finish(node)
        _shutdown_step(lambda: ex.shutdown(timeout_sec=1.0), "executor shutdown")
        if node is not None:
            _shutdown_step(node.destroy_node, "destroying the node")
        rclpy.try_shutdown()
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    if after_shutdown is not None and node is not None:
        override = after_shutdown(node)
        if override is not None:
            code = override
    return code


def _shutdown_step(step: Callable[[], object], what: str) -> None:
    """Run one clean-up step of :func:`run_main`; a failure is reported with its traceback and
    does not replace the run's own exit code or exception."""
    try:
        step()
    except Exception:  # reported, not hidden: clean-up goes on with the next step
        print(f"warning: {what} failed:", file=sys.stderr)
        traceback.print_exc()
