"""Shared fixtures: the release node binary, a DDS domain of the test's own, an rclpy node."""
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
NODE = ROOT / "target" / "release" / "srgnav_node"


@pytest.fixture
def domain(request):
    """A ROS domain per test, so tests never hear each other."""
    return 100 + (os.getpid() + hash(request.node.name)) % 100


@pytest.fixture
def rclpy_node(domain):
    os.environ["ROS_DOMAIN_ID"] = str(domain)
    import rclpy
    from rclpy.node import Node

    rclpy.init(domain_id=domain)
    node = Node("srgnav_pytest")
    yield node
    node.destroy_node()
    rclpy.shutdown()


@pytest.fixture
def srgnav_node(domain):
    """The real node with the shipped parameters and model."""
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain))
    process = subprocess.Popen(
        [str(NODE), "--ros-args", "--params-file", str(ROOT / "config" / "srgnav.yaml"),
         "-p", f"model_path:={ROOT / 'models' / 'default_model.json'}"],
        cwd=ROOT, env=env, stderr=subprocess.PIPE, text=True)
    yield process
    process.terminate()
    try:
        process.wait(timeout=10)
    except subprocess.TimeoutExpired:
        process.kill()
        raise
