"""End to end over real DDS: the release srgnav_node and the mock world (rclpy, Fast DDS) as
separate processes, on a generated house and on Matterport3D's 17DRP5sb8fy.

Agreement with the in-process evaluator: both run srgnav's one simulator (the mock world through
`srgnav sim-serve`), and the node decides on the same frames (map, pose and detections of one
stamp) in lockstep, so without noise every episode's outcome must be identical, field for field
(floats to their last bits)."""
import math
import signal
import time

from geometry_msgs.msg import Point
from rclpy.qos import QoSProfile, ReliabilityPolicy

from conftest import MODEL, read_results, srgnav, start_world
from test_interop import spin_until
from srgnav_msgs.msg import DetectedObject, DetectedObjectArray


def finish(process, timeout=600):
    try:
        _, err = process.communicate(timeout=timeout)
    except Exception:
        process.kill()
        raise
    assert process.returncode == 0, err
    return err


def mean(results, metric):
    return sum(r["metrics"][metric] for r in results) / len(results)


def same(a, b):
    """Equal, with floats equal to the last bits: positions that come over ROS through a
    transform (a robot or camera frame) round differently, and a distance walked towards them
    with them."""
    if isinstance(a, float) or isinstance(b, float):
        return isinstance(a, (int, float)) and isinstance(b, (int, float)) and math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-9)
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    return a == b


def assert_identical(over_ros, in_process):
    """The same episodes, each with the same outcome (every field: success, steps, distance
    travelled, distance to success, how it ended, goals counted; floats to the last bits)."""
    assert [(r["scene"], r["episode"]) for r in over_ros] == [(r["scene"], r["episode"]) for r in in_process]
    differing = {a["episode"]: {k: (a["outcome"].get(k), b["outcome"].get(k)) for k in a["outcome"].keys() | b["outcome"].keys()
                                if not same(a["outcome"].get(k), b["outcome"].get(k))}
                 for a, b in zip(over_ros, in_process) if not same(a["outcome"], b["outcome"])}
    assert not differing, f"episodes whose outcome differs (over ROS, in process): {differing}"


def test_the_node_finds_targets_over_ros_exactly_as_the_in_process_evaluator_does(domain, lockstep_node, test_house, tmp_path):
    results = tmp_path / "ros.jsonl"
    err = finish(start_world(domain, test_house, results, "--trace-dir", tmp_path / "traces"))
    over_ros, in_process = read_results(results), read_results(test_house.in_process_topics)
    assert len(over_ros) == 20 and "episode 20/20" in err
    assert mean(over_ros, "success") > 0.5, "the target is found in most episodes"
    assert all(r["via"] == "ros" and r["policy"] == "srgnav" for r in over_ros)
    assert_identical(over_ros, in_process)
    traces = sorted((tmp_path / "traces").glob("episode_*.json"))
    assert len(traces) == 20
    assert lockstep_node.poll() is None


def garbage():
    """NaN positions and confidences, unknown labels, an array of 20,000 objects: every message
    holds a broken (non-finite) object and nothing usable, so none is a frame to decide on (a
    frame of well-formed objects of unknown classes is one, and would change the decisions)."""
    def frame(objects):
        msg = DetectedObjectArray()
        msg.header.frame_id = "map"
        msg.objects = objects
        return msg
    nan = DetectedObject(label="chair", confidence=0.9, position=Point(x=math.nan, y=0.0, z=0.0))
    unknown = DetectedObject(label="spaceship", confidence=0.9, position=Point(x=1.0, y=2.0, z=0.0))
    huge = [DetectedObject(label=f"thing_{i}", confidence=math.nan, position=Point(x=float(i % 100), y=float(i // 100), z=0.0)) for i in range(20_000)]
    return [frame([nan]), frame([unknown, nan]), frame(huge)]


def test_the_node_keeps_working_through_bad_traffic_and_a_restart_of_the_world(domain, lockstep_node, rclpy_node, test_house, tmp_path):
    results = tmp_path / "ros.jsonl"
    injector = rclpy_node.create_publisher(DetectedObjectArray, "/detections", QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
    world = start_world(domain, test_house, results, "--quiet")
    assert spin_until(rclpy_node, lambda: injector.get_subscription_count() > 0, 60), "the node's detections subscription"
    burst = garbage()[1]
    for _ in range(1000):
        injector.publish(burst)
    deadline = time.monotonic() + 300
    while (not results.exists() or len(read_results(results)) < 4) and time.monotonic() < deadline:
        for msg in garbage():
            injector.publish(msg)
        time.sleep(0.005)
    world.send_signal(signal.SIGKILL)  # the world dies mid-episode (its sim-serve ends with its input)
    world.wait()
    for msg in garbage():
        injector.publish(msg)
    assert lockstep_node.poll() is None, "the node survived the bad traffic"
    assert len(read_results(results)) < 20, "the world was killed before it finished"
    finish(start_world(domain, test_house, results, "--resume", "--quiet"))
    over_ros = sorted(read_results(results), key=lambda r: r["episode"])
    assert_identical(over_ros, read_results(test_house.in_process_topics))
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
    assert any(r["outcome"]["success"] for r in noisy) and not all(r["metrics"]["spl"] == 1.0 for r in noisy)
    # measured: noise-free 20 of 20 found; with this noise (seed 7) 16 of 20 (0.80), as in process;
    # seeds 8 and 9 give 15 and 14 (docs/world-format.md)
    assert mean(noisy, "success") >= 0.5, [r["outcome"]["success"] for r in noisy]
    # the same noise in process: the robot-frame round trip changes only the detections' last
    # bits, which moved 1 of 20 outcomes when measured
    in_process = tmp_path / "noisy_in_process.jsonl"
    srgnav("run-episodes", "--model", MODEL, "--scenes", test_house.scene, "--episodes", test_house.episodes,
           "--position-noise", 0.15, "--miss-rate", 0.2, "--false-positives", 0.3, "--noise-seed", 7, "--goal-interface", "goal_pose",
           "-o", in_process)
    agreeing = sum(same(a["outcome"], b["outcome"]) for a, b in zip(noisy, read_results(in_process)))
    assert agreeing >= 17, f"{agreeing} of 20 outcomes as in process"


def test_twenty_episodes_on_matterport3d_17DRP5sb8fy_exactly_as_in_process(domain, lockstep_node, mp3d_house, tmp_path):
    results = tmp_path / "mp3d.jsonl"
    finish(start_world(domain, mp3d_house, results, "--quiet"))
    over_ros = read_results(results)
    assert len(over_ros) == 20 and all(r["scene"] == "17DRP5sb8fy" for r in over_ros)
    assert_identical(over_ros, read_results(mp3d_house.in_process_topics))
