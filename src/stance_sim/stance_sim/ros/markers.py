"""RViz markers of the plant (visualization_msgs/MarkerArray on ``stance/markers``), frame ``world``.

One MarkerArray per display frame, built from one tick's sensing and a :class:`stance_sim.physics.scene.Scene`:

| namespace | ids | marker | what |
|---|---|---|---|
| ``segments`` | 0 | LINE_LIST, white | the skeleton (joint centres, torso and feet) |
| ``muscles`` | 0 … 69 (model order) | LINE_STRIP | muscle path; colour = activation (blue 0 → red 1) |
| ``contact`` | 0 … 7 (model card order) | SPHERE | contact spheres; orange while loaded |
| ``com`` | 0 | SPHERE, green | whole-body centre of mass |
| ``cop`` | 0 | CYLINDER, yellow (DELETE while unloaded) | centre of pressure on the ground |
| ``grf`` | 0 right, 1 left | ARROW, 1 mm per N (DELETE while unloaded) | ground reaction at the foot's own CoP |
| ``clock`` | 0 | TEXT_VIEW_FACING | sim time (s) and the episode state |

Positions in m, world frame (x anterior, y left, z up). Markers carry no lifetime (each frame
replaces the last by namespace and id). ``rviz/stance.rviz`` shows them.
"""
from __future__ import annotations

import numpy as np
from geometry_msgs.msg import Point
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from stance_sim.ros import ros_common as rc
from stance_sim.physics.scene import Scene, activation_colour, foot_cop

NAMESPACES = ("segments", "muscles", "contact", "com", "cop", "grf", "clock")
#: Arrow length per newton of ground reaction, m/N.
GRF_SCALE = 0.001


def _points(xyz: np.ndarray) -> list[Point]:
    return [Point(x=float(p[0]), y=float(p[1]), z=float(p[2])) for p in np.asarray(xyz).reshape(-1, 3)]


class MarkerBuilder:
    """Builds the plant's MarkerArray (see the module docstring for namespaces and ids)."""

    def __init__(self, model) -> None:
        self.scene = Scene(model)
        self.n_muscles = len(model.muscle_names)
        self.n_spheres = len(model.spheres.names)
        self._cache: dict[tuple[str, int], Marker] = {}

    def _marker(self, ns: str, i: int, kind: int, ns_stamp: int, rgba=(1.0, 1.0, 1.0, 1.0)) -> Marker:
        """The (reused) marker ``ns``/``i``, stamped, coloured, action ADD (messages are built once:
        constructing ~85 Markers per frame cost more than filling them)."""
        m = self._cache.get((ns, i))
        if m is None:
            m = self._cache[(ns, i)] = Marker(ns=ns, id=i, type=kind)
            m.header.frame_id = rc.WORLD_FRAME
            m.pose.orientation.w = 1.0
        m.action = Marker.ADD
        rc.set_stamp(m.header.stamp, ns_stamp)
        m.color.r, m.color.g, m.color.b, m.color.a = (float(c) for c in rgba)
        return m

    def build(self, s, ns_stamp: int, state: str = "") -> MarkerArray:
        """MarkerArray of simulation 0 of sensing ``s`` (a ``stance_sim.physics.plant.Sensing``) stamped ``ns_stamp`` ns."""
        sc = self.scene
        sc.set_pose(s.q[0], s.pelvis[0])
        out: list[Marker] = []
        m = self._marker("segments", 0, Marker.LINE_LIST, ns_stamp)
        m.scale.x = 0.02
        m.points = _points(sc.segments())
        out.append(m)
        colours = activation_colour(s.activation[0])
        for i in range(self.n_muscles):
            m = self._marker("muscles", i, Marker.LINE_STRIP, ns_stamp, (*colours[i], 1.0))
            m.scale.x = 0.006
            m.points = _points(sc.muscle_path(i))
            out.append(m)
        centres = sc.sphere_centres()
        loaded = np.asarray(s.sphere_force[0])[:, 2] > 1e-6
        for i in range(self.n_spheres):
            rgba = (1.0, 0.55, 0.0, 0.9) if loaded[i] else (0.6, 0.6, 0.6, 0.6)
            m = self._marker("contact", i, Marker.SPHERE, ns_stamp, rgba)
            m.pose.position = _points(centres[i])[0]
            m.scale.x = m.scale.y = m.scale.z = 2.0 * float(sc.sphere_radius[i])
            out.append(m)
        m = self._marker("com", 0, Marker.SPHERE, ns_stamp, (0.1, 0.9, 0.2, 1.0))
        m.pose.position = _points(s.com[0])[0]
        m.scale.x = m.scale.y = m.scale.z = 0.04
        out.append(m)
        cop = np.asarray(s.cop[0], dtype=float)
        m = self._marker("cop", 0, Marker.CYLINDER, ns_stamp, (1.0, 0.9, 0.1, 1.0))
        if np.isfinite(cop).all():
            m.pose.position = _points(cop)[0]
            m.scale.x = m.scale.y = 0.03
            m.scale.z = 0.004
        else:
            m.action = Marker.DELETE
        out.append(m)
        for foot in (0, 1):
            w = np.asarray(s.grf[0, foot], dtype=float)
            p = foot_cop(w)
            m = self._marker("grf", foot, Marker.ARROW, ns_stamp, (0.9, 0.2, 0.9, 1.0))
            if p is None:
                m.action = Marker.DELETE
            else:
                m.points = _points(np.stack([p, p + GRF_SCALE * w[:3]]))
                m.scale.x, m.scale.y, m.scale.z = 0.01, 0.02, 0.03
            out.append(m)
        m = self._marker("clock", 0, Marker.TEXT_VIEW_FACING, ns_stamp)
        m.pose.position = Point(x=0.0, y=0.0, z=2.0)
        m.scale.z = 0.08
        m.text = f"t = {ns_stamp * 1e-9:.3f} s" + (f"  {state}" if state else "")
        out.append(m)
        return MarkerArray(markers=out)
