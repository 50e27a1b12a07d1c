"""Shared fixtures: the release binaries, a DDS domain of the test's own, an rclpy node, the real
node and the mock world as processes, and a generated test house with its episodes."""
import json
import os
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
NODE = ROOT / "target" / "release" / "srgnav_node"
SRGNAV = ROOT / "target" / "release" / "srgnav"
MODEL = ROOT / "models" / "default_model.json"
sys.path.insert(0, str(ROOT / "sim"))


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


def start_node(domain, *params):
    """The real node with the shipped parameters and model, plus `name:=value` overrides. Its
    goals go out on goal_pose (the tests without a Nav2 read them there) unless overridden."""
    args = [str(NODE), "--ros-args", "--params-file", str(ROOT / "config" / "srgnav.yaml"), "-p", f"model_path:={MODEL}",
            "-p", "goal_interface:=goal_pose"]
    for p in params:
        args += ["-p", p]
    return subprocess.Popen(args, cwd=ROOT, env=dict(os.environ, ROS_DOMAIN_ID=str(domain)), stderr=subprocess.PIPE, text=True)


def stop(process):
    process.terminate()
    try:
        process.wait(timeout=10)
    except subprocess.TimeoutExpired:
        process.kill()
        raise


@pytest.fixture
def srgnav_node(domain):
    process = start_node(domain)
    yield process
    stop(process)


@pytest.fixture
def paper_node(domain):
    """The node with the paper's rule, whose goals are the regions in view, with no map needed."""
    process = start_node(domain, "policy:=paper")
    yield process
    stop(process)


@pytest.fixture
def lockstep_node(domain):
    """The node as the mock world drives it: a subgoal for every frame, decided on the map of
    the frame's time."""
    process = start_node(domain, "publish_every_decision:=true", "wait_for_map:=true", "max_frame_rate:=0")
    yield process
    stop(process)


def start_world(domain, house, results, *extra):
    """The mock world on `house`'s scene and episodes, as its own process."""
    args = [sys.executable, "-m", "srgnav_sim", "--scene", str(house.scene), "--episodes", str(house.episodes), "--srgnav", str(SRGNAV),
            "--results", str(results), *map(str, extra)]
    return subprocess.Popen(args, cwd=ROOT / "sim", env=dict(os.environ, ROS_DOMAIN_ID=str(domain)), stderr=subprocess.PIPE, text=True)


def srgnav(*args):
    return subprocess.run([str(SRGNAV), *map(str, args)], check=True, capture_output=True, text=True).stdout


def read_results(path):
    return [json.loads(line) for line in pathlib.Path(path).read_text().splitlines() if line.strip()]


class House:
    """A scene's files: the scene, its episodes and the in-process results on them: `in_process`
    as the node hears Nav2 (the world's --stack), `in_process_topics` as it hears nothing of it
    (the world's own topics, goals on goal_pose)."""

    def __init__(self, folder, scene):
        self.folder, self.scene = folder, scene
        self.episodes = folder / "episodes.jsonl"
        self.in_process = folder / "in_process.jsonl"
        self.in_process_topics = folder / "in_process_topics.jsonl"

    def prepare(self, episodes, seed):
        srgnav("episodes", "--scenes", self.scene, "--model", MODEL, "--count", episodes, "--seed", seed, "-o", self.episodes)
        srgnav("run-episodes", "--model", MODEL, "--scenes", self.scene, "--episodes", self.episodes, "-o", self.in_process)
        srgnav("run-episodes", "--model", MODEL, "--scenes", self.scene, "--episodes", self.episodes, "--goal-interface", "goal_pose",
               "-o", self.in_process_topics)
        return self


@pytest.fixture(scope="session")
def test_house(tmp_path_factory):
    """A generated house the shipped model never saw (it was trained on seeds 1-40), 20 episodes."""
    folder = tmp_path_factory.mktemp("house")
    srgnav("generate", "--seed", 900, "--count", 1, "--out-dir", folder / "scenes")
    return House(folder, next((folder / "scenes").glob("*.json"))).prepare(episodes=20, seed=3)


@pytest.fixture(scope="session")
def mp3d_house(tmp_path_factory):
    """Matterport3D's 17DRP5sb8fy (read from ../shared, never copied into the product), 20 episodes."""
    data = pathlib.Path(os.environ.get("SRGNAV_MP3D_DIR", ROOT.parent / "shared" / "data" / "mp3d"))
    if not (data / "17DRP5sb8fy.house").exists():
        assert "CI" not in os.environ, f"Matterport3D test data missing at {data}"
        pytest.skip(f"no Matterport3D test data at {data}")
    folder = tmp_path_factory.mktemp("mp3d")
    scene = folder / "17DRP5sb8fy.json"
    srgnav("import-mp3d", "--house", data / "17DRP5sb8fy.house", "--connectivity", data / "17DRP5sb8fy_connectivity.json", "-o", scene)
    return House(folder, scene).prepare(episodes=20, seed=5)


def start_stack_node(domain, *params):
    """The real node as the mock world's --stack drives it: a FindObject goal per episode, the
    pose from tf, vision_msgs detections, goals to Nav2's NavigateToPose, in lockstep (the
    parameters --help names: srgnav_sim.STACK_PARAMETERS), plus `name:=value` overrides."""
    from srgnav_sim import STACK_PARAMETERS

    return start_node(domain, *STACK_PARAMETERS, *params)
