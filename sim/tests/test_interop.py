"""srgnav_node and real rclpy (ROS 2 Jazzy, Fast DDS) talking both ways over DDS: our messages
built from msg/ for rclpy, the node's outputs decoded by rclpy. Discovery is awaited."""
import time

from geometry_msgs.msg import Point, PoseStamped
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String
from visualization_msgs.msg import MarkerArray

from srgnav_msgs.msg import DetectedObject, DetectedObjectArray, RegionSubgoal

LATCHED = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL, reliability=ReliabilityPolicy.RELIABLE)


def spin_until(node, done, timeout):
    import rclpy

    deadline = time.monotonic() + timeout
    while not done() and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.05)
    return done()


def kitchen():
    frame = DetectedObjectArray()
    frame.header.frame_id = "map"
    for label, x, y in [("counter", 6.0, 0.0), ("appliances", 6.5, 0.5), ("cabinet", 6.2, -0.4)]:
        frame.objects.append(DetectedObject(label=label, confidence=0.9, position=Point(x=x, y=y, z=0.5)))
    return frame


def test_rclpy_drives_the_node_and_decodes_every_output(rclpy_node, srgnav_node):
    got = {"subgoals": [], "goals": [], "regions": []}
    rclpy_node.create_subscription(RegionSubgoal, "/srgnav/subgoal", got["subgoals"].append, LATCHED)
    rclpy_node.create_subscription(PoseStamped, "/goal_pose", got["goals"].append, LATCHED)
    rclpy_node.create_subscription(MarkerArray, "/srgnav/regions", got["regions"].append, LATCHED)
    target = rclpy_node.create_publisher(String, "/target", 10)
    pose = rclpy_node.create_publisher(PoseStamped, "/pose", 10)
    detections = rclpy_node.create_publisher(DetectedObjectArray, "/detections", 10)
    matched = lambda: all(p.get_subscription_count() > 0 for p in (target, pose, detections))
    assert spin_until(rclpy_node, matched, 30), "the node's subscriptions were not discovered"

    exploring = lambda: any(s.mode == RegionSubgoal.EXPLORING for s in got["subgoals"])
    deadline = time.monotonic() + 30
    while not exploring() and time.monotonic() < deadline:
        # sent every time: the node ignores repeats of its running episode's target
        target.publish(String(data="sink"))
        here = PoseStamped()
        here.header.frame_id = "map"
        pose.publish(here)
        detections.publish(kitchen())
        spin_until(rclpy_node, exploring, 0.2)
    assert exploring(), [s.explanation for s in got["subgoals"]]
    subgoal = next(s for s in got["subgoals"] if s.mode == RegionSubgoal.EXPLORING)
    assert subgoal.target == "sink" and subgoal.candidates
    assert all(c.evidence for c in subgoal.candidates)
    expected_markers = 1 + 2 * len(subgoal.candidates)  # clear-all, then a sphere and a label each
    assert spin_until(rclpy_node, lambda: got["goals"] and any(len(r.markers) == expected_markers for r in got["regions"]), 10)
    goal = got["goals"][-1]
    assert goal.header.frame_id == "map"
    assert abs(goal.pose.position.x - 6.23) < 0.1, goal.pose.position
    markers = next(r.markers for r in got["regions"] if len(r.markers) == expected_markers)
    assert any(m.text.startswith(subgoal.candidates[0].label) for m in markers)
    assert srgnav_node.poll() is None, "the node is still running"
