"""The mock world's transform arithmetic (srgnav_sim.frames), pure: no ROS. The stack mode
publishes its poses and moves its detections with it, so a mistake here would be a world whose
tf tree disagrees with its own detections."""
import math
import random

import pytest

from srgnav_sim import frames as f


def close(a, b, tolerance=1e-12):
    return all(abs(x - y) <= tolerance for x, y in zip(a, b, strict=True))


def random_transform(rng):
    axis = [rng.gauss(0, 1) for _ in range(3)]
    norm = math.sqrt(sum(c * c for c in axis))
    angle = rng.uniform(-math.pi, math.pi)
    s = math.sin(angle / 2) / norm
    rotation = (axis[0] * s, axis[1] * s, axis[2] * s, math.cos(angle / 2))
    return f.Transform(tuple(rng.uniform(-10, 10) for _ in range(3)), rotation)


def test_a_point_two_metres_ahead_at_the_cameras_height_is_on_the_optical_axis():
    camera = f.Transform((0.1, 0.0, 1.2), f.OPTICAL)  # base_link -> camera_optical_frame
    assert close(camera.inverse().apply((2.0, 0.0, 1.2)), (0.0, 0.0, 1.9))
    # the optical axes: z forward, x right (the robot's -y), y down (the robot's -z)
    assert close(f.rotate(f.OPTICAL, (0.0, 0.0, 1.0)), (1.0, 0.0, 0.0))
    assert close(f.rotate(f.OPTICAL, (1.0, 0.0, 0.0)), (0.0, -1.0, 0.0))
    assert close(f.rotate(f.OPTICAL, (0.0, 1.0, 0.0)), (0.0, 0.0, -1.0))
    # to the robot's left and above the camera: camera x negative, y negative
    x, y, z = camera.inverse().apply((2.0, 0.5, 1.5))
    assert x == pytest.approx(-0.5) and y == pytest.approx(-0.3) and z == pytest.approx(1.9)


def test_yaw_rotates_on_the_floor_and_is_read_back():
    q = f.from_yaw(math.pi / 2)
    assert close(f.rotate(q, (1.0, 0.0, 0.0)), (0.0, 1.0, 0.0))
    for yaw in (-3.0, -0.3, 0.0, 0.3, 1.0, 3.1):
        assert f.yaw_of(f.from_yaw(yaw)) == pytest.approx(yaw, abs=1e-12)


def test_multiply_is_rotation_after_rotation_and_conjugate_undoes_it():
    rng = random.Random(1)
    for _ in range(100):
        a, b = random_transform(rng).rotation, random_transform(rng).rotation
        v = tuple(rng.uniform(-5, 5) for _ in range(3))
        assert close(f.rotate(f.multiply(a, b), v), f.rotate(a, f.rotate(b, v)), 1e-9)
        assert close(f.rotate(f.conjugate(a), f.rotate(a, v)), v, 1e-9)
        assert close(f.multiply(a, f.conjugate(a)), f.IDENTITY, 1e-12)


def test_transforms_compose_as_tf_chains_and_inverses_round_trip():
    rng = random.Random(2)
    for _ in range(100):
        a, b = random_transform(rng), random_transform(rng)
        p = tuple(rng.uniform(-5, 5) for _ in range(3))
        assert close((a * b).apply(p), a.apply(b.apply(p)), 1e-9)
        assert close(a.inverse().apply(a.apply(p)), p, 1e-9)
        identity = a * a.inverse()
        assert close(identity.translation, (0.0, 0.0, 0.0), 1e-9) and close(identity.rotation, f.IDENTITY, 1e-12)


def test_odom_to_base_link_from_a_fixed_map_to_odom_gives_back_the_robots_pose():
    """As the world publishes a frame: map -> odom fixed, odom -> base_link whatever makes
    their composition the simulator's pose."""
    map_odom = f.Transform((1.0, -2.0, 0.0), f.from_yaw(0.3))
    robot = f.planar([4.7343879337425046, -0.5, 0.0], 2.0943951023931953)
    odom_base = map_odom.inverse() * robot
    back = map_odom * odom_base
    assert close(back.translation, robot.translation, 1e-12)
    assert f.yaw_of(back.rotation) == pytest.approx(2.0943951023931953, abs=1e-12)
    # and an object seen from the camera comes back to its map position
    camera = robot * f.Transform((0.1, 0.0, 1.2), f.OPTICAL)
    seen = camera.inverse().apply((6.0, 0.5, 0.4))
    assert close((map_odom * odom_base * f.Transform((0.1, 0.0, 1.2), f.OPTICAL)).apply(seen), (6.0, 0.5, 0.4), 1e-12)
