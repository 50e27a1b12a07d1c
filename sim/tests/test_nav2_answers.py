"""What Nav2 answers reaches the node over DDS, for each of its answer paths: a frontier goal
reached, an approach's viewpoint aborted (the next side of the object is tried, and the object
given up after the last), and a goal whose feedback shows no progress (given up as stalled).
Nav2 is tests/nav2_stub.py, answering as each test tells it; the node is the real one."""
import math
import time

from nav_msgs.msg import OccupancyGrid
from geometry_msgs.msg import Point

from conftest import start_node, stop
from test_faults import Driver, Nav2Stub, two_rooms
from test_interop import LATCHED, kitchen, room_with_an_open_side, spin_until
from srgnav_msgs.msg import DetectedObject, DetectedObjectArray

NAV2 = ("goal_interface:=navigate_to_pose", "keepalive_period:=1.0")


def nothing_in_view():
    frame = DetectedObjectArray()
    frame.header.frame_id = "map"
    return frame


def a_sink_by_a_kitchen():
    """A sink 4 m ahead of the robot at the origin, in a kitchen."""
    frame = kitchen()
    frame.objects.append(DetectedObject(label="sink", confidence=0.9, position=Point(x=4.0, y=0.0, z=0.5)))
    return frame


def test_a_frontier_nav2_reached_is_done_with_and_not_sent_again(domain, rclpy_node):
    node = start_node(domain, *NAV2)
    nav2 = Nav2Stub(domain, "succeed")
    try:
        driver = Driver(rclpy_node)
        grid = rclpy_node.create_publisher(OccupancyGrid, "/map", LATCHED)
        assert driver.discovered() and spin_until(rclpy_node, lambda: grid.get_subscription_count() > 0, 30)
        grid.publish(room_with_an_open_side())
        driver.position = (1.0, 2.0)
        # the one frontier, the room's open east side, goes to Nav2, which reaches it
        assert driver.drive(lambda: nav2.ends, 40, detections=nothing_in_view), (nav2.goals, driver.statuses[-3:])
        [(how, at)] = nav2.ends
        assert how == "succeeded" and 3.5 <= at[0] <= 4.3, nav2.ends
        # the node heard it: the frontier is done with (standing there uncovered nothing), and
        # with no other frontier there is nothing left to explore
        reached = lambda: driver.said("Nav2 reached the goal")
        assert driver.drive(reached, 10, detections=nothing_in_view, target=None), driver.statuses[-3:]
        exhausted = lambda: driver.said("nothing left to explore")
        assert driver.drive(exhausted, 10, detections=nothing_in_view, target=None), driver.statuses[-3:]
        driver.drive(lambda: False, 2.5, detections=nothing_in_view, target=None)  # past two keep-alives
        assert len(nav2.goals) == 1, f"the frontier reached was sent again: {nav2.goals}"
        assert node.poll() is None
    finally:
        stop(node)
        nav2.kill()


def test_an_approach_nav2_aborts_tries_each_side_of_the_object_then_gives_it_up(domain, rclpy_node):
    node = start_node(domain, *NAV2, "use_map:=false")
    nav2 = Nav2Stub(domain, "abort")
    try:
        driver = Driver(rclpy_node)
        assert driver.discovered()
        four = lambda: len(nav2.ends) >= 4
        assert driver.drive(four, 60, detections=a_sink_by_a_kitchen), (nav2.goals, driver.statuses[-3:])
        # 0.75 m from the sink (its footprint radius, 0.25 m, and the stop's reach, 0.75 m, less
        # Nav2's tolerance, 0.25 m): first on the robot's side, then a quarter turn round it each
        for k, goal in enumerate(nav2.goals[:4]):
            bearing = math.pi + k * math.pi / 2
            want = (4.0 + 0.75 * math.cos(bearing), 0.75 * math.sin(bearing))
            assert math.dist(goal, want) < 0.02, (k, nav2.goals)
        # none reached: the sink is given up, with the reason, and the search goes on
        gave_up = lambda: driver.said("gave up a sink: approach unreachable: the planner reached none of its 4 sides")
        assert driver.drive(gave_up, 10, detections=a_sink_by_a_kitchen, target=None), driver.statuses[-3:]
        assert node.poll() is None
    finally:
        stop(node)
        nav2.kill()


def test_a_goal_whose_feedback_shows_no_progress_is_given_up_though_the_robot_moves(domain, rclpy_node):
    # the robot heads straight for the region, but Nav2's path stays 5 m long (a detour):
    # progress is measured along the path its feedback gives, not the straight line
    node = start_node(domain, *NAV2, "use_map:=false", "policy:=paper", "progress_timeout:=0.5")
    nav2 = Nav2Stub(domain, "stall")
    try:
        driver = Driver(rclpy_node)
        assert driver.discovered()
        assert driver.drive(lambda: nav2.goals, 40, detections=two_rooms), driver.statuses[-3:]
        first = nav2.goals[0]
        deadline = time.monotonic() + 20
        stalled = lambda: driver.said("without getting closer")
        x = 0.0
        while not stalled() and time.monotonic() < deadline:
            x += 0.05 * math.copysign(1.0, first[0])  # 0.5 m/s towards it, in straight line
            driver.position = (x, 0.0)
            driver.send(target=None, detections=two_rooms)
            spin_until(rclpy_node, stalled, 0.1)
        assert stalled(), driver.statuses[-3:]
        assert abs(x) < abs(first[0]) - 1.0, "given up on the way, not on arrival"
        other = lambda: any(abs(g[0] - first[0]) > 5.0 for g in nav2.goals)
        assert driver.drive(other, 10, detections=two_rooms, target=None), nav2.goals
        assert node.poll() is None
    finally:
        stop(node)
        nav2.kill()
