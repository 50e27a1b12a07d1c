"""Faults over DDS, with real processes (#13 item 4): the node killed and restarted in the middle
of an episode, the pose stream stopping and coming back, a second publisher on `target`, and
subscribers that join late on every output, Nav2's action server going away and coming back.
(The mock world killed and restarted mid-episode is in test_episodes.py.)"""
import os
import pathlib
import re
import signal
import subprocess
import sys
import threading
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import Point, PoseStamped
from nav_msgs.msg import OccupancyGrid
from rcl_interfaces.msg import Log
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String
from visualization_msgs.msg import MarkerArray

from conftest import read_results, start_node, start_world, stop
from test_episodes import assert_identical, finish
from test_interop import LATCHED, kitchen, room_with_an_open_side, spin_until
from srgnav_msgs.msg import DetectedObject, DetectedObjectArray, RegionSubgoal

LOCKSTEP = ("publish_every_decision:=true", "wait_for_map:=true", "max_frame_rate:=0")
# deep enough that statuses published one right after the other are all kept
HISTORY = QoSProfile(depth=100, durability=DurabilityPolicy.TRANSIENT_LOCAL, reliability=ReliabilityPolicy.RELIABLE)


def test_a_node_killed_mid_episode_and_started_again_takes_the_episode_again(domain, rclpy_node, test_house, tmp_path):
    # the kill lands in the first long episode, once the node has answered a few of its frames
    in_process = read_results(test_house.in_process_topics)
    long = next(i for i, r in enumerate(in_process) if r["outcome"]["steps"] >= 60)
    target = in_process[long]["target"]
    answers = []
    rclpy_node.create_subscription(RegionSubgoal, "/srgnav/subgoal", lambda m: answers.append(m.target), LATCHED)
    results = tmp_path / "ros.jsonl"
    node = start_node(domain, *LOCKSTEP)
    world = start_world(domain, test_house, results)
    try:
        deadline = time.monotonic() + 300
        while (not results.exists() or len(read_results(results)) < long) and time.monotonic() < deadline:
            spin_until(rclpy_node, lambda: False, 0.02)
        answers.clear()
        assert spin_until(rclpy_node, lambda: answers.count(target) >= 5, 30), "the long episode's frames are answered"
        node.send_signal(signal.SIGKILL)
        node.wait()
        assert world.poll() is None, "the world waits for the node"
        node = start_node(domain, *LOCKSTEP)
        err = finish(world)
    finally:
        stop(node)
        if world.poll() is None:
            world.kill()
    # the kill lands in an episode with that target (the first long one, or a later one when the
    # answers came in late): that episode runs again
    rerun = re.search(r"running episode (\d+) again from its start", err)
    assert rerun, err
    assert in_process[int(rerun.group(1))]["target"] == target, (rerun.group(0), target)
    # every episode, the one cut short included, as in process
    assert_identical(read_results(results), in_process)


class Driver:
    """An rclpy node publishing the node's inputs and keeping what it says."""

    def __init__(self, node):
        self.node = node
        self.statuses, self.goals, self.subgoals = [], [], []
        self.position = (0.0, 0.0)
        node.create_subscription(String, "/srgnav/status", lambda m: self.statuses.append((time.monotonic(), m.data)), HISTORY)
        node.create_subscription(PoseStamped, "/goal_pose", lambda m: self.goals.append(time.monotonic()), HISTORY)
        node.create_subscription(RegionSubgoal, "/srgnav/subgoal", self.subgoals.append, HISTORY)
        self.target = node.create_publisher(String, "/target", 10)
        self.pose = node.create_publisher(PoseStamped, "/pose", 10)
        self.detections = node.create_publisher(DetectedObjectArray, "/detections", 10)

    def discovered(self):
        return spin_until(self.node, lambda: all(p.get_subscription_count() > 0 for p in (self.target, self.pose, self.detections)), 30)

    def send(self, target="sink", pose=True, detections=kitchen):
        if target:
            self.target.publish(String(data=target))
        if pose:
            here = PoseStamped()
            here.header.frame_id = "map"
            here.pose.position.x, here.pose.position.y = self.position
            here.pose.orientation.w = 1.0
            self.pose.publish(here)
        if detections:
            self.detections.publish(detections())

    def said(self, text, since=0.0):
        return any(t >= since and text in s for t, s in self.statuses)

    def drive(self, until, seconds, **sending):
        """Sends every 0.1 s until `until()` holds; whether it came."""
        deadline = time.monotonic() + seconds
        while not until() and time.monotonic() < deadline:
            self.send(**sending)
            spin_until(self.node, until, 0.1)
        return until()


def test_when_poses_stop_the_node_sends_no_goals_says_why_and_resumes_when_they_return(rclpy_node, paper_node):
    driver = Driver(rclpy_node)
    diagnostics = []
    rclpy_node.create_subscription(DiagnosticArray, "/diagnostics", lambda m: diagnostics.append((time.monotonic(), m)), 10)
    assert driver.discovered(), "the node's subscriptions"
    exploring = lambda: any(s.mode == RegionSubgoal.EXPLORING for s in driver.subgoals)
    assert driver.drive(exploring, 30), driver.statuses[-3:]
    # detections go on, poses stop: within pose_timeout (1 s) and a tick the node pauses
    stopped = time.monotonic()
    assert driver.drive(lambda: driver.said("paused: no pose from `pose`", stopped), 5, target=None, pose=False), driver.statuses[-3:]
    paused = next(t for t, s in driver.statuses if t >= stopped and s.startswith("paused"))
    assert paused - stopped < 3.0
    # /diagnostics says it too (published every second)
    inputs = lambda m: next(s for s in m.status if s.name.endswith(": inputs"))
    warned = lambda: any(t > paused and inputs(m).level == DiagnosticStatus.WARN and "paused" in inputs(m).message for t, m in diagnostics)
    assert driver.drive(warned, 3, target=None, pose=False), [inputs(m).message for _, m in diagnostics[-3:]]
    # no goal while paused: the keep-alive (every 2 s) would have re-sent it twice in 5 s
    driver.drive(lambda: False, 5, target=None, pose=False)
    assert not [t for t in driver.goals if t > paused + 0.2], "goals sent while paused"
    # poses return: it says so, and the goal goes out again
    back = time.monotonic()
    resumed = lambda: driver.said("poses are back", back) and any(t > back for t in driver.goals)
    assert driver.drive(resumed, 10, target=None), ([s for t, s in driver.statuses if t > back], len([t for t in driver.goals if t > back]))
    assert paper_node.poll() is None


def test_a_second_publisher_on_target_is_followed_and_its_repeats_restart_nothing(domain, rclpy_node, paper_node):
    first = Driver(rclpy_node)
    second = rclpy_node.create_publisher(String, "/target", 10)
    assert first.discovered() and spin_until(rclpy_node, lambda: second.get_subscription_count() > 0, 30)
    assert first.drive(lambda: first.said("searching for a sink"), 30, pose=False, detections=None)
    # another target from the second publisher is followed: the latest wins, whoever sends it
    # (and so the second publisher's samples are seen to arrive)
    deadline = time.monotonic() + 10
    while not first.said("searching for a bed") and time.monotonic() < deadline:
        second.publish(String(data="bed"))
        spin_until(rclpy_node, lambda: first.said("searching for a bed"), 0.2)
    assert first.said("searching for a bed"), "the latest target wins, whoever sends it"
    since = time.monotonic()
    for _ in range(20):  # the same target from both publishers, over and over
        second.publish(String(data="bed"))
        first.target.publish(String(data="bed"))
        spin_until(rclpy_node, lambda: False, 0.05)
    assert not first.said("searching for a", since), "the running episode's target again restarts nothing"
    paper_node.terminate()
    _, log = paper_node.communicate(timeout=10)
    assert log.count("new episode: find a sink") == 1 and log.count("new episode: find a bed") == 1, log


def test_a_latched_map_from_before_the_node_and_late_subscribers_on_every_output(domain, rclpy_node):
    grid = rclpy_node.create_publisher(OccupancyGrid, "/map", LATCHED)
    grid.publish(room_with_an_open_side())  # once, before the node exists: SLAM started first
    node = start_node(domain)
    try:
        driver = Driver(rclpy_node)
        assert driver.discovered()
        frontier = lambda: any(s.mode == RegionSubgoal.FRONTIER for s in driver.subgoals)
        empty = lambda: DetectedObjectArray(header=kitchen().header)
        assert driver.drive(frontier, 30, detections=empty), "the map published before the node started reached it"
        # subscribers that join now, after everything was published, get the current value of each output
        outputs = {"/goal_pose": PoseStamped, "/srgnav/subgoal": RegionSubgoal, "/srgnav/status": String,
                   "/srgnav/frontiers": MarkerArray}
        late = {}
        for topic, kind in outputs.items():
            rclpy_node.create_subscription(kind, topic, lambda m, t=topic: late.setdefault(t, m), LATCHED)
        assert spin_until(rclpy_node, lambda: len(late) == len(outputs), 10), f"late joiners got only {sorted(late)}"
        assert late["/srgnav/subgoal"].mode == RegionSubgoal.FRONTIER
        assert late["/srgnav/status"].data.startswith("frontier")
        assert abs(late["/goal_pose"].pose.position.x - late["/srgnav/subgoal"].goal.pose.position.x) < 1e-9
        assert len(late["/srgnav/frontiers"].markers) >= 2
    finally:
        stop(node)


def test_a_late_subscriber_gets_the_current_candidate_regions(rclpy_node, paper_node):
    """The regions output, with the paper's rule, whose goals are the regions in view."""
    driver = Driver(rclpy_node)
    assert driver.discovered()
    assert driver.drive(lambda: any(s.mode == RegionSubgoal.EXPLORING for s in driver.subgoals), 30)
    late = []
    rclpy_node.create_subscription(MarkerArray, "/srgnav/regions", late.append, LATCHED)
    assert spin_until(rclpy_node, lambda: late, 10), "a late RViz gets the regions"
    assert any(m.text for m in late[-1].markers)


def two_rooms():
    """A kitchen ahead and a bedroom behind: two candidate regions."""
    frame = kitchen()
    for label, x, y in [("bed", -6.0, 0.0), ("cushion", -6.4, 0.3), ("chest_of_drawers", -6.2, -0.5)]:
        frame.objects.append(DetectedObject(label=label, confidence=0.9, position=Point(x=x, y=y, z=0.5)))
    return frame


class Nav2Stub:
    """tests/nav2_stub.py as a process answering as `answer` says, the goals it printed and the
    ends it gave them (`succeeded` or `aborted`, with the goal)."""

    def __init__(self, domain, answer="run"):
        stub = pathlib.Path(__file__).with_name("nav2_stub.py")
        self.process = subprocess.Popen([sys.executable, str(stub), answer], env=dict(os.environ, ROS_DOMAIN_ID=str(domain)),
                                        stdout=subprocess.PIPE, text=True)
        self.goals, self.ends = [], []
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self):
        for line in self.process.stdout:
            word, *rest = line.split()
            if word == "goal":
                self.goals.append(tuple(map(float, rest)))
            elif word in ("succeeded", "aborted"):
                self.ends.append((word, tuple(map(float, rest))))

    def kill(self):
        self.process.send_signal(signal.SIGKILL)
        self.process.wait()


def test_when_nav2s_action_server_goes_away_the_node_warns_and_its_goals_reach_nav2_when_it_returns(domain, rclpy_node):
    # the robot stands still here: no stall may give its goal up while Nav2 is away
    node = start_node(domain, "policy:=paper", "use_map:=false", "goal_interface:=navigate_to_pose", "keepalive_period:=1.0",
                      "progress_timeout:=100000.0")
    nav2 = Nav2Stub(domain)
    warnings = []
    rclpy_node.create_subscription(Log, "/rosout", lambda m: warnings.append(m.msg) if m.level >= Log.WARN else None,
                                   QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
    try:
        driver = Driver(rclpy_node)
        assert driver.discovered(), "the node's subscriptions"
        # a goal lost while discovery is under way goes again after 5 s and the keep-alive
        assert driver.drive(lambda: nav2.goals, 40, detections=two_rooms), (driver.statuses[-3:], warnings[-3:])
        first = nav2.goals[0]
        nav2.kill()
        # the robot reaches the first region: the next goal finds no server, and the node says so
        driver.position = first
        warnings.clear()  # a goal lost to discovery above may have been warned of
        lost = lambda: any("did not take the goal" in w for w in warnings)
        assert driver.drive(lost, 20, detections=two_rooms, target=None), (driver.statuses[-3:], warnings[-3:])
        assert node.poll() is None, "the node runs on"
        # Nav2 is back: the goal reaches it (the keep-alive sends it again)
        nav2 = Nav2Stub(domain)
        back = lambda: any(abs(g[0] - first[0]) > 5.0 for g in nav2.goals)
        assert driver.drive(back, 30, detections=two_rooms, target=None), (nav2.goals, warnings[-3:])
    finally:
        stop(node)
        if nav2.process.poll() is None:
            nav2.kill()
