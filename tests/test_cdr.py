"""CDR templates (stance_sim.ros.cdr) against rclpy's own serialization.

Bytes written from a template must be the bytes `rclpy.serialization.serialize_message` writes for
the same message (every byte but the alignment padding, which rmw leaves unset) and deserialize to
an equal message; reading must give back the same values bit for bit, and any message laid out
differently from the template must be refused (None), never misread.
"""
from __future__ import annotations

import itertools

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message

from stance_sim.ros.cdr import JointStateTemplate, StampedTemplate

from geometry_msgs.msg import PointStamped, Vector3Stamped, WrenchStamped  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from sensor_msgs.msg import Imu, JointState  # noqa: E402

NS = 12 * 1_000_000_000 + 345_678_000   # a stamp: 12.345678 s


def _joint_state(names, frame_id, arrays, ns=NS) -> JointState:
    m = JointState(name=list(names))
    m.header.frame_id = frame_id
    m.header.stamp.sec, m.header.stamp.nanosec = divmod(ns, 1_000_000_000)
    m.position, m.velocity, m.effort = (np.asarray(a, dtype=np.float64) for a in arrays)
    return m


def _same_except_padding(tmpl, ours: bytes, theirs: bytes) -> bool:
    """rmw's bytes equal ours on every byte that is not alignment padding (stamp and values
    included); rmw may append unused bytes after the message."""
    if len(theirs) < len(ours):
        return False
    keep = np.ones(len(ours), dtype=bool)
    keep[2:4] = False                      # encapsulation options
    for a, b in tmpl.padding:
        keep[a:b] = False
    a = np.frombuffer(ours, np.uint8)
    b = np.frombuffer(theirs, np.uint8, len(ours))
    return bool(np.array_equal(a[keep], b[keep]))


@pytest.mark.parametrize("n_names", [0, 1, 3, 70])
@pytest.mark.parametrize("frame_id", ["", "w", "abc", "world"])
def test_joint_state_bytes_are_rclpys(n_names, frame_id):
    rng = np.random.default_rng(n_names)
    names = ["m" * int(rng.integers(0, 7)) + str(i) for i in range(n_names)]   # every alignment
    for sizes in itertools.product([0, 1, 2, n_names], repeat=3):
        arrays = [rng.normal(size=n) for n in sizes]
        tmpl = JointStateTemplate(names, sizes, frame_id)
        ours = tmpl.pack(NS, *arrays)
        msg = _joint_state(names, frame_id, arrays)
        theirs = serialize_message(msg)
        assert len(ours) == tmpl.size
        assert _same_except_padding(tmpl, ours, theirs), (sizes, ours.hex(), theirs.hex())
        assert deserialize_message(ours, JointState) == msg


def test_fixed_layout_bytes_are_rclpys():
    rng = np.random.default_rng(1)
    cases = []
    m = PointStamped()
    m.point.x, m.point.y, m.point.z = v = rng.normal(size=3)
    cases.append((m, StampedTemplate(3, "world"), v))
    m = Vector3Stamped()
    m.vector.x, m.vector.y, m.vector.z = v = rng.normal(size=3)
    cases.append((m, StampedTemplate(3, "world"), v))
    m = WrenchStamped()
    v = rng.normal(size=6)
    m.wrench.force.x, m.wrench.force.y, m.wrench.force.z = v[:3]
    m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z = v[3:]
    cases.append((m, StampedTemplate(6, "world"), v))
    m = Imu()   # orientation, its covariance, angular velocity, covariance, acceleration, covariance
    v = rng.normal(size=37)
    m.orientation.x, m.orientation.y, m.orientation.z, m.orientation.w = v[0:4]
    m.orientation_covariance = v[4:13]
    m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z = v[13:16]
    m.angular_velocity_covariance = v[16:25]
    m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z = v[25:28]
    m.linear_acceleration_covariance = v[28:37]
    cases.append((m, StampedTemplate(37, "imu_link"), v))
    for msg, tmpl, values in cases:
        msg.header.frame_id = tmpl.frame_id
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(NS, 1_000_000_000)
        ours = tmpl.pack(NS, values)
        assert _same_except_padding(tmpl, ours, serialize_message(msg)), type(msg).__name__
        assert deserialize_message(ours, type(msg)) == msg
    clock = Clock()
    clock.clock.sec, clock.clock.nanosec = divmod(NS, 1_000_000_000)
    tmpl = StampedTemplate(0, frame_id=None)
    ours = tmpl.pack(NS)
    assert _same_except_padding(tmpl, ours, serialize_message(clock))
    assert deserialize_message(ours, Clock) == clock


def test_unpack_returns_the_values_bit_for_bit_from_ours_and_from_rmw():
    names = [f"muscle_{i}" for i in range(70)]
    tmpl = JointStateTemplate(names, (70, 70, 70))
    special = np.array([np.nan, -0.0, np.inf, -np.inf, 5e-324, np.finfo(float).max])
    arrays = [np.random.default_rng(s).normal(size=70) for s in range(3)]
    arrays[1][:6] = special
    msg = _joint_state(names, "", arrays, ns=(2**31 - 1) * 1_000_000_000 + 999_999_999)
    for data in (tmpl.pack(msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec, *arrays),
                 serialize_message(msg)):
        ns, got = tmpl.unpack(data)
        assert ns == (2**31 - 1) * 1_000_000_000 + 999_999_999
        for a, b in zip(got, arrays):
            assert a.tobytes() == b.tobytes()   # NaN and −0 included
        got[0][0] = 1.0   # the arrays are the caller's own
        assert tmpl.unpack(data)[1][0][0] == arrays[0][0]


def test_a_message_laid_out_differently_is_refused():
    names = [f"muscle_{i}" for i in range(5)]
    tmpl = JointStateTemplate(names, (5, 0, 0))
    u = np.arange(5.0)
    assert tmpl.unpack(serialize_message(_joint_state(names, "", [u, [], []])))[1][0].tolist() == u.tolist()
    others = {
        "names in another order": _joint_state(names[::-1], "", [u, [], []]),
        "a name changed, same length": _joint_state(names[:-1] + ["muscle_X"], "", [u, [], []]),
        "one name more": _joint_state(names + ["muscle_5"], "", [np.arange(6.0), [], []]),
        "one name less": _joint_state(names[:-1], "", [u[:-1], [], []]),
        "longer name": _joint_state(names[:-1] + ["muscle_44"], "", [u, [], []]),
        "another frame_id": _joint_state(names, "world", [u, [], []]),
        "fewer positions": _joint_state(names, "", [u[:4], [], []]),
        "more positions": _joint_state(names, "", [np.arange(6.0), [], []]),
        "velocities too": _joint_state(names, "", [u, u, []]),
        "efforts too": _joint_state(names, "", [u, [], u]),
        "no positions": _joint_state(names, "", [[], [], []]),
    }
    for what, msg in others.items():
        assert tmpl.unpack(serialize_message(msg)) is None, what
    data = tmpl.pack(NS, u)
    assert tmpl.unpack(data[:-8]) is None, "truncated"
    assert tmpl.unpack(b"\x00\x00" + data[2:]) is None, "big endian"
    assert tmpl.unpack(data + bytes(8))[1][0].tolist() == u.tolist()   # rmw may pad the end


def test_pack_refuses_a_wrong_number_of_values():
    tmpl = JointStateTemplate(["a", "b"], (2, 0, 0))
    with pytest.raises(ValueError, match="values for a field of 2"):
        tmpl.pack(0, np.zeros(1))     # would broadcast silently
    with pytest.raises(ValueError, match="values for a field of 2"):
        tmpl.pack(0, np.zeros(3))
    with pytest.raises(ValueError, match="NUL"):
        JointStateTemplate(["a\x00b"], (1, 0, 0))


@pytest.mark.ros
def test_template_bytes_cross_the_middleware_unchanged(ros_domain):
    """Published as bytes, a template message reaches a raw subscriber byte for byte (so the
    receiving template takes its fast path) and a normal subscriber as the equal message."""
    import rclpy.node

    from ros_util import ros_context, spin_until
    from stance_sim.ros import ros_common as rc

    names = [f"muscle_{i}" for i in range(70)]
    tmpl = JointStateTemplate(names, (70, 70, 70))
    arrays = [np.random.default_rng(s).normal(size=70) for s in range(3)]
    sent = [tmpl.pack(NS + k * 1_000_000, *arrays) for k in range(3)]
    raw, msgs = [], []
    with ros_context(ros_domain) as (ctx, ex):
        node = rclpy.node.Node("cdr_loopback", context=ctx)
        ex.add_node(node)
        node.create_subscription(JointState, "cdr_test", raw.append, rc.QOS_STREAM, raw=True)
        node.create_subscription(JointState, "cdr_test", msgs.append, rc.QOS_STREAM)
        pub = node.create_publisher(JointState, "cdr_test", rc.QOS_STREAM)
        assert spin_until(ex, lambda: pub.get_subscription_count() == 2, 10.0)
        for data in sent:
            pub.publish(data)
        assert spin_until(ex, lambda: len(raw) == 3 and len(msgs) == 3, 10.0)
    assert raw == sent
    expected = [_joint_state(names, "", arrays, ns=NS + k * 1_000_000) for k in range(3)]
    assert [m == e for m, e in zip(msgs, expected)] == [True] * 3
