"""End to end over real DDS: the release srgnav_node and the mock world (rclpy, Fast DDS) as
separate processes, on a generated house and on Matterport3D's 17DRP5sb8fy.

Agreement with the in-process evaluator: the mock world moves and senses as it does, and the
node decides on the same frames in lockstep, so the only differences come from message
timing (a frame sent again after a lost answer). Stated tolerance: mean Success and SPL within
0.05 of the in-process values, and at least 90% of episodes with the same success."""
import math
import signal
import time

from geometry_msgs.msg import Point
from rclpy.qos import QoSProfile, ReliabilityPolicy

from conftest import read_results, start_world
from test_interop import spin_until
from srgnav_msgs.msg import DetectedObject, DetectedObjectArray
from srgnav_sim.world import metrics

TOLERANCE = 0.05


def finish(process, timeout=600):
    try:
        _, err = process.communicate(timeout=timeout)
    except Exception:
        process.kill()
        raise
    assert process.returncode == 0, err
    return err


def mean(results, metric):
    """Over ROS or in process alike, from each episode's outcome."""
    return sum(metrics(r["outcome"])[metric] for r in results) / len(results)


def assert_agrees(over_ros, in_process):
    assert [(r["scene"], r["episode"]) for r in over_ros] == [(r["scene"], r["episode"]) for r in in_process]
    for metric in ("success", "spl"):
        assert abs(mean(over_ros, metric) - mean(in_process, metric)) <= TOLERANCE, metric
    same = sum(a["outcome"]["success"] == b["outcome"]["success"] for a, b in zip(over_ros, in_process))
    assert same >= 0.9 * len(in_process), f"{same} of {len(in_process)} episodes agree"


def test_the_node_finds_targets_over_ros_as_the_in_process_evaluator_does(domain, lockstep_node, test_house, tmp_path):
    results = tmp_path / "ros.jsonl"
    err = finish(start_world(domain, test_house, results, "--trace-dir", tmp_path / "traces"))
    over_ros, in_process = read_results(results), read_results(test_house.in_process)
    assert len(over_ros) == 20 and "episode 20/20" in err
    assert mean(over_ros, "success") > 0.5, "the target is found in most episodes"
    assert_agrees(over_ros, in_process)
    assert len(list((tmp_path / "traces").glob("episode_*.json"))) == 20
    assert lockstep_node.poll() is None


def garbage():
    """NaN positions, unknown labels, an array of 20,000 objects: every object in it is bad."""
    def frame(objects):
        msg = DetectedObjectArray()
        msg.header.frame_id = "map"
        msg.objects = objects
        return msg
    nan = DetectedObject(label="chair", confidence=0.9, position=Point(x=math.nan, y=0.0, z=0.0))
    unknown = DetectedObject(label="spaceship", confidence=0.9, position=Point(x=1.0, y=2.0, z=0.0))
    huge = [DetectedObject(label=f"thing_{i}", confidence=0.5, position=Point(x=float(i % 100), y=float(i // 100), z=0.0)) for i in range(20_000)]
    return [frame([nan]), frame([unknown, nan]), frame(huge)]


def test_the_node_keeps_working_through_bad_traffic_and_a_restart_of_the_world(domain, lockstep_node, rclpy_node, test_house, tmp_path):
    results = tmp_path / "ros.jsonl"
    injector = rclpy_node.create_publisher(DetectedObjectArray, "/detections", QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
    world = start_world(domain, test_house, results, "--quiet")
    assert spin_until(rclpy_node, lambda: injector.get_subscription_count() > 0, 60), "the node's detections subscription"
    deadline = time.monotonic() + 300
    while (not results.exists() or len(read_results(results)) < 4) and time.monotonic() < deadline:
        for msg in garbage():
            injector.publish(msg)
        time.sleep(0.05)
    burst = garbage()[1]
    for _ in range(1000):
        injector.publish(burst)
    world.send_signal(signal.SIGKILL)  # the world dies mid-episode
    world.wait()
    for msg in garbage():
        injector.publish(msg)
    assert lockstep_node.poll() is None, "the node survived the bad traffic"
    finish(start_world(domain, test_house, results, "--resume", "--quiet"))
    over_ros = sorted(read_results(results), key=lambda r: r["episode"])
    assert_agrees(over_ros, read_results(test_house.in_process))
    assert lockstep_node.poll() is None
    lockstep_node.terminate()
    _, log = lockstep_node.communicate(timeout=10)
    assert "dropped" in log and "max_detections_per_message" in log, "the bad traffic was seen and warned about"


def test_noisy_detections_in_the_robot_frame(domain, lockstep_node, test_house, tmp_path):
    results = tmp_path / "noisy.jsonl"
    finish(start_world(domain, test_house, results, "--position-noise", 0.15, "--miss-rate", 0.2, "--false-positives", 0.3,
                       "--seed", 7, "--detections-frame", "base_link", "--quiet"))
    noisy = read_results(results)
    assert len(noisy) == 20 and lockstep_node.poll() is None
    # noise-free, 17 of 20 are found; with this noise 17, 14 and 13 (seeds 7-9; docs/world-format.md)
    assert mean(noisy, "success") >= 0.5, [r["outcome"]["success"] for r in noisy]


def test_a_few_episodes_on_matterport3d_17DRP5sb8fy(domain, lockstep_node, mp3d_house, tmp_path):
    results = tmp_path / "mp3d.jsonl"
    finish(start_world(domain, mp3d_house, results, "--quiet"))
    over_ros = read_results(results)
    assert len(over_ros) == 5 and all(r["scene"] == "17DRP5sb8fy" for r in over_ros)
    assert_agrees(over_ros, read_results(mp3d_house.in_process))
