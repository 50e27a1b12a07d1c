"""With `goal_interface: goal_pose`, bt_navigator starts a new NavigateToPose goal for every
PoseStamped on goal_pose, so a keep-alive that re-sent the goal would restart Nav2 every
keepalive_period. Heard through the real `ros2 topic echo`, as bt_navigator hears the topic: the
goal goes out once while ~/subgoal is still kept alive."""
import os
import signal
import subprocess
import time

from geometry_msgs.msg import PoseStamped
from std_msgs.msg import String

from srgnav_msgs.msg import DetectedObjectArray, RegionSubgoal

from test_interop import LATCHED, kitchen, spin_until
from upstream import require_upstream, ros2_executable


def test_the_keep_alive_never_sends_bt_navigator_a_goal_it_has(rclpy_node, paper_node, domain):
    require_upstream()
    node = rclpy_node
    subgoals = []
    node.create_subscription(RegionSubgoal, "/srgnav/subgoal", subgoals.append, LATCHED)
    target = node.create_publisher(String, "/target", 10)
    pose = node.create_publisher(PoseStamped, "/pose", 10)
    detections = node.create_publisher(DetectedObjectArray, "/detections", 10)
    assert spin_until(node, lambda: all(p.get_subscription_count() > 0 for p in (target, pose, detections)), 30)
    # as bt_navigator subscribes: reliable; transient local, so the goal sent before it joined counts too
    echo = subprocess.Popen(
        [ros2_executable(), "topic", "echo", "/goal_pose", "geometry_msgs/msg/PoseStamped", "--no-daemon",
         "--qos-reliability", "reliable", "--qos-durability", "transient_local", "--field", "pose.position.x"],
        env=dict(os.environ, ROS_DOMAIN_ID=str(domain), PYTHONUNBUFFERED="1"), stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT, text=True, start_new_session=True)
    try:
        # the same view, the robot still: one region goal, decided again and again; more than
        # three keep-alive periods (2 s each)
        deadline = time.monotonic() + 8.0
        while time.monotonic() < deadline:
            target.publish(String(data="sink"))
            here = PoseStamped()
            here.header.frame_id = "map"
            pose.publish(here)
            detections.publish(kitchen())
            spin_until(node, lambda: False, 0.25)
    finally:
        os.killpg(echo.pid, signal.SIGINT)
        try:
            out, _ = echo.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            os.killpg(echo.pid, signal.SIGKILL)
            out, _ = echo.communicate()
    exploring = [s for s in subgoals if s.mode == RegionSubgoal.EXPLORING]
    assert exploring, [s.explanation for s in subgoals]
    assert len({(round(s.goal.pose.position.x, 3), round(s.goal.pose.position.y, 3)) for s in exploring}) == 1, \
        "the goal changed: this test needs one goal held"
    sent = [line for line in out.splitlines() if line.strip() and line.strip() != "---"]
    assert len(sent) == 1, f"goal_pose went out {len(sent)} times: {out!r}"
    # the subgoal, which starts no Nav2 goal, is still kept alive
    stamps = {(s.header.stamp.sec, s.header.stamp.nanosec) for s in exploring}
    assert len(stamps) >= 3, f"~/subgoal re-sent {len(stamps)} times in 8 s"
