"""With `goal_interface: goal_pose`, bt_navigator starts a new NavigateToPose goal for every
PoseStamped on goal_pose, so a keep-alive that re-sent the goal would restart Nav2 every
keepalive_period. Heard through the real `ros2 topic echo`, as bt_navigator hears the topic: the
goal goes out once while ~/subgoal is still kept alive, and a subscriber that joins later (a
bt_navigator started late: its subscription is volatile, so it hears no latched goal) gets it."""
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
    def echo():
        # as bt_navigator subscribes (rclcpp's SystemDefaultsQoS): reliable, volatile
        return subprocess.Popen(
            [ros2_executable(), "topic", "echo", "/goal_pose", "geometry_msgs/msg/PoseStamped", "--no-daemon",
             "--qos-reliability", "reliable", "--qos-durability", "volatile", "--field", "header.stamp"],
            env=dict(os.environ, ROS_DOMAIN_ID=str(domain), PYTHONUNBUFFERED="1"), stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT, text=True, start_new_session=True)

    def heard(process):
        os.killpg(process.pid, signal.SIGINT)
        try:
            out, _ = process.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, signal.SIGKILL)
            out, _ = process.communicate()
        return [line for line in out.splitlines() if line.strip() == "---"], out  # one `---` after each message

    first = echo()
    late = None
    try:
        # the same view, the robot still: one region goal, decided again and again; more than
        # three keep-alive periods (2 s each)
        started = time.monotonic()
        while time.monotonic() < started + 8.0:
            if late is None and time.monotonic() > started + 4.0:
                late = echo()
            target.publish(String(data="sink"))
            here = PoseStamped()
            here.header.frame_id = "map"
            pose.publish(here)
            detections.publish(kitchen())
            spin_until(node, lambda: False, 0.25)
        spin_until(node, lambda: False, 3.0)  # the late one's discovery, and a tick after it
    finally:
        sent, out = heard(first)
        late_sent, late_out = heard(late) if late else ([], "")
    exploring = [s for s in subgoals if s.mode == RegionSubgoal.EXPLORING]
    assert exploring, [s.explanation for s in subgoals]
    assert len({(round(s.goal.pose.position.x, 3), round(s.goal.pose.position.y, 3)) for s in exploring}) == 1, \
        "the goal changed: this test needs one goal held"
    # never on the keep-alive's 2 s period (5 or more in these 11 s): the goal, and once more for
    # each of the two subscribers' joins (DDS can report a join just after the joiner heard the
    # goal; the re-sent sample reaches every subscriber)
    assert 1 <= len(sent) <= 3, f"goal_pose went out {len(sent)} times to the first: {out!r}"
    assert 1 <= len(late_sent) <= 3, f"the late subscriber heard {len(late_sent)} goals: {late_out!r}"
    # the subgoal, which starts no Nav2 goal, is still kept alive
    stamps = {(s.header.stamp.sec, s.header.stamp.nanosec) for s in exploring}
    assert len(stamps) >= 3, f"~/subgoal re-sent {len(stamps)} times in 8 s"
