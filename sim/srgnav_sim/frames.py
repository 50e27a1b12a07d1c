"""Rigid transforms for the mock world's tf tree (map -> odom -> base_link -> camera_optical_frame),
in plain Python: the world publishes poses as tf does and moves detections into the camera's
frame, and both must use exactly the same arithmetic as what it publishes, so that the node,
composing the published transforms back, lands on the simulator's numbers (to rounding). Pure:
no ROS, no numpy, so that it is tested on its own (sim/tests/test_frames.py).

Quaternions are (x, y, z, w), the field order of geometry_msgs/Quaternion. A Transform is the
pose of a child frame in its parent, as a geometry_msgs/TransformStamped with header.frame_id the
parent and child_frame_id the child: `apply` takes a point in the child frame to the parent."""
from __future__ import annotations

import math
from dataclasses import dataclass

Vector = tuple[float, float, float]
Quaternion = tuple[float, float, float, float]

IDENTITY: Quaternion = (0.0, 0.0, 0.0, 1.0)
# REP 103's optical frame in its body's frame: z forward, x right, y down, from the body's x
# forward, y left, z up (the rotation tf2's static_transform_publisher gets from
# `--roll -pi/2 --yaw -pi/2`)
OPTICAL: Quaternion = (-0.5, 0.5, -0.5, 0.5)


def multiply(a: Quaternion, b: Quaternion) -> Quaternion:
    """The Hamilton product a * b: the rotation b, then a."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz)


def conjugate(q: Quaternion) -> Quaternion:
    """The inverse of a unit quaternion."""
    return (-q[0], -q[1], -q[2], q[3])


def rotate(q: Quaternion, v: Vector) -> Vector:
    """v rotated by the unit quaternion q (q v q*, in the usual shortened form)."""
    x, y, z, w = q
    # t = 2 (q_xyz x v); v' = v + w t + q_xyz x t
    tx, ty, tz = 2.0 * (y * v[2] - z * v[1]), 2.0 * (z * v[0] - x * v[2]), 2.0 * (x * v[1] - y * v[0])
    return (v[0] + w * tx + (y * tz - z * ty),
            v[1] + w * ty + (z * tx - x * tz),
            v[2] + w * tz + (x * ty - y * tx))


def from_yaw(yaw: float) -> Quaternion:
    """A rotation about z by `yaw` radians (a heading on the floor)."""
    return (0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0))


def yaw_of(q: Quaternion) -> float:
    """The heading of a rotation: the angle of its x axis on the floor."""
    x, y, z, w = q
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


@dataclass(frozen=True)
class Transform:
    """The child frame's pose in the parent: points in the child go to the parent by
    p_parent = rotation * p_child + translation."""

    translation: Vector = (0.0, 0.0, 0.0)
    rotation: Quaternion = IDENTITY

    def apply(self, p: Vector) -> Vector:
        r = rotate(self.rotation, p)
        t = self.translation
        return (r[0] + t[0], r[1] + t[1], r[2] + t[2])

    def __mul__(self, other: Transform) -> Transform:
        """Composition as tf chains frames: (a->b) * (b->c) is a->c, `other` applied first."""
        return Transform(self.apply(other.translation), multiply(self.rotation, other.rotation))

    def inverse(self) -> Transform:
        """The parent's pose in the child."""
        back = conjugate(self.rotation)
        t = rotate(back, self.translation)
        return Transform((-t[0], -t[1], -t[2]), back)


def planar(position, heading: float) -> Transform:
    """A robot's pose on the floor: its position and its heading about z."""
    return Transform((float(position[0]), float(position[1]), float(position[2])), from_yaw(heading))
