"""srgnav_node and real rclpy (ROS 2 Jazzy, Fast DDS) talking both ways over DDS: our messages
built from msg/srgnav_msgs for rclpy, the node's outputs decoded by rclpy. Discovery is awaited."""
import array
import time

from geometry_msgs.msg import Point, PoseStamped
from nav_msgs.msg import OccupancyGrid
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


def test_rclpy_drives_the_node_and_decodes_every_output(rclpy_node, paper_node):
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
    assert paper_node.poll() is None, "the node is still running"


def room_with_an_open_side():
    """A map of a free 4 m x 4 m room (0.1 m cells, walls on three sides) whose east side, at
    x = 4 m, opens onto 2 m of unknown."""
    resolution, width, height = 0.1, 60, 40
    data = []
    for row in range(height):
        for col in range(width):
            if col >= 40:
                data.append(-1)  # beyond the open side
            elif row in (0, height - 1) or col == 0:
                data.append(100)  # the walls
            else:
                data.append(0)
    grid = OccupancyGrid()
    grid.header.frame_id = "map"
    grid.info.resolution, grid.info.width, grid.info.height = resolution, width, height
    grid.info.origin.orientation.w = 1.0
    grid.data = array.array("b", data)
    return grid


def test_with_only_a_map_and_nothing_in_view_the_node_heads_for_the_frontier(rclpy_node, srgnav_node):
    got = []
    rclpy_node.create_subscription(RegionSubgoal, "/srgnav/subgoal", got.append, LATCHED)
    target = rclpy_node.create_publisher(String, "/target", 10)
    pose = rclpy_node.create_publisher(PoseStamped, "/pose", 10)
    detections = rclpy_node.create_publisher(DetectedObjectArray, "/detections", 10)
    grid = rclpy_node.create_publisher(OccupancyGrid, "/map", LATCHED)
    publishers = (target, pose, detections, grid)
    assert spin_until(rclpy_node, lambda: all(p.get_subscription_count() > 0 for p in publishers), 30), "the node's subscriptions"
    grid.publish(room_with_an_open_side())  # latched: published once

    frontier = lambda: any(s.mode == RegionSubgoal.FRONTIER for s in got)
    deadline = time.monotonic() + 30
    while not frontier() and time.monotonic() < deadline:
        target.publish(String(data="sink"))
        here = PoseStamped()
        here.header.frame_id = "map"
        here.pose.position.x, here.pose.position.y = 1.0, 2.0
        here.pose.orientation.w = 1.0
        pose.publish(here)
        empty = DetectedObjectArray()
        empty.header.frame_id = "map"
        detections.publish(empty)  # nothing in view
        spin_until(rclpy_node, frontier, 0.2)
    assert frontier(), [(s.mode, s.explanation) for s in got]
    subgoal = next(s for s in got if s.mode == RegionSubgoal.FRONTIER)
    assert subgoal.target == "sink" and subgoal.region == "" and not subgoal.candidates
    goal = subgoal.goal.pose.position
    assert 3.7 <= goal.x <= 4.3 and 1.0 <= goal.y <= 3.0, (goal, subgoal.explanation)
    assert srgnav_node.poll() is None
