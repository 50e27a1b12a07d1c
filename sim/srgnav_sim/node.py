"""The mock world as an rclpy node: a thin adapter between `world.run_episode` and the topics of
srgnav_node. It steps in lockstep with the node: each frame (pose and detections, one stamp)
waits for the `~/subgoal` carrying that stamp (the node runs with publish_every_decision)."""
from __future__ import annotations

import json
import math
import pathlib
import sys
import time

import rclpy
from geometry_msgs.msg import Point, PoseStamped
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String

from srgnav_msgs.msg import DetectedObject, DetectedObjectArray, RegionSubgoal

from . import world as w

RELIABLE = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)


class NodeSilent(RuntimeError):
    """srgnav_node did not answer in time."""


class MockWorld(Node):
    def __init__(self, options):
        super().__init__("srgnav_mock_world")
        self.options = options
        self.target_pub = self.create_publisher(String, options.target_topic, RELIABLE)
        self.pose_pub = self.create_publisher(PoseStamped, options.pose_topic, RELIABLE)
        self.detections_pub = self.create_publisher(DetectedObjectArray, options.detections_topic, RELIABLE)
        self.subgoals: dict[tuple[int, int], RegionSubgoal] = {}
        self.statuses: list[str] = []
        self.create_subscription(RegionSubgoal, options.subgoal_topic, self._on_subgoal, RELIABLE)
        self.create_subscription(String, options.status_topic, lambda m: self.statuses.append(m.data), RELIABLE)
        self.last_stamp = 0
        self.answered = False

    def _on_subgoal(self, msg: RegionSubgoal):
        self.subgoals[(msg.header.stamp.sec, msg.header.stamp.nanosec)] = msg

    def spin_until(self, done, timeout: float) -> bool:
        deadline = time.monotonic() + timeout
        while not done() and time.monotonic() < deadline:
            rclpy.spin_once(self, timeout_sec=0.01)
        return done()

    def wait_for_node(self):
        """Discovery: every topic matched with srgnav_node's endpoints."""
        matched = lambda: (all(p.get_subscription_count() > 0 for p in (self.target_pub, self.pose_pub, self.detections_pub))
                           and self.count_publishers(self.options.subgoal_topic) > 0)
        if not self.spin_until(matched, self.options.discovery_timeout):
            raise NodeSilent(f"srgnav_node not discovered within {self.options.discovery_timeout} s "
                             f"(topics {self.options.target_topic}, {self.options.subgoal_topic}; same ROS_DOMAIN_ID?)")

    def start_episode(self, target: str):
        """Cancels whatever the node was doing and sets the target; waits until it says so."""
        self.statuses.clear()
        self.subgoals.clear()
        self.target_pub.publish(String(data=""))
        wanted = f"searching for a {target}"
        for _ in range(5):
            self.target_pub.publish(String(data=target))
            if self.spin_until(lambda: wanted in self.statuses, self.options.reply_timeout):
                return
        raise NodeSilent(f"srgnav_node did not take the target {target!r} (status: {self.statuses[-3:]})")

    def _stamp(self):
        now = max(time.time_ns(), self.last_stamp + 1000)
        self.last_stamp = now
        return now // 1_000_000_000, now % 1_000_000_000

    def decide(self, robot: w.Robot, detections) -> w.Subgoal | None:
        sec, nanosec = self._stamp()
        pose, frame = self._pose(robot, sec, nanosec), self._frame(robot, detections, sec, nanosec)
        # Until the node has answered once, its side of discovery may still be matching our
        # best-effort writers (RustDDS learns of a new participant later than it learns of us):
        # keep sending for up to the discovery timeout. After that, three tries.
        patience = 3 * self.options.reply_timeout if self.answered else self.options.discovery_timeout
        deadline = time.monotonic() + patience
        while time.monotonic() < deadline:
            self.pose_pub.publish(pose)
            self.detections_pub.publish(frame)
            if self.spin_until(lambda: (sec, nanosec) in self.subgoals, self.options.reply_timeout):
                self.answered = True
                msg = self.subgoals.pop((sec, nanosec))
                p = msg.goal.pose.position
                return w.Subgoal(mode=msg.mode, goal=[p.x, p.y, p.z], look_around=msg.look_around)
        raise NodeSilent(f"srgnav_node did not answer a frame in {patience:.0f} s (is it running with publish_every_decision:=true?)")

    def _pose(self, robot, sec, nanosec) -> PoseStamped:
        pose = PoseStamped()
        pose.header.frame_id = "map"
        pose.header.stamp.sec, pose.header.stamp.nanosec = sec, nanosec
        pose.pose.position = Point(x=robot.position[0], y=robot.position[1], z=robot.position[2])
        pose.pose.orientation.z, pose.pose.orientation.w = math.sin(robot.heading / 2.0), math.cos(robot.heading / 2.0)
        return pose

    def _frame(self, robot, detections, sec, nanosec) -> DetectedObjectArray:
        frame = DetectedObjectArray()
        frame.header.frame_id = self.options.detections_frame
        frame.header.stamp.sec, frame.header.stamp.nanosec = sec, nanosec
        cos, sin = math.cos(robot.heading), math.sin(robot.heading)
        for label, p in detections:
            if self.options.detections_frame != "map":  # into the robot's frame: x ahead, y left
                dx, dy = p[0] - robot.position[0], p[1] - robot.position[1]
                p = [cos * dx + sin * dy, -sin * dx + cos * dy, p[2] - robot.position[2]]
            frame.objects.append(DetectedObject(label=label, confidence=-1.0, position=Point(x=p[0], y=p[1], z=p[2])))
        return frame


def done_episodes(results: pathlib.Path) -> set[tuple[str, int]]:
    """The episodes a results file holds. A last line cut short (the world was killed while
    writing it) is dropped from the file, so that episode runs again."""
    if not results.exists():
        return set()
    lines = results.read_text().splitlines(keepends=True)
    done = set()
    for number, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            r = json.loads(line)
            done.add((r["scene"], r["episode"]))
        except (json.JSONDecodeError, KeyError, TypeError) as e:
            if number < len(lines):
                raise w.WorldFileError(f"results {results}: line {number}: {e}") from None
            results.write_text("".join(lines[:-1]))
    return done


def run(options) -> int:
    world = w.World.load(options.world)
    episodes = w.load_episodes(options.episodes, world.scene)
    if not episodes:
        raise w.WorldFileError(f"episodes {options.episodes}: none is of scene {world.scene!r}")
    results = pathlib.Path(options.results)
    results.parent.mkdir(parents=True, exist_ok=True)
    done = done_episodes(results) if options.resume else set()
    if not options.resume:
        results.write_text("")
    detector = w.Detector(options.position_noise, options.miss_rate, options.false_positives, options.seed)
    rclpy.init()
    node = MockWorld(options)
    try:
        node.wait_for_node()
        todo = [e for e in episodes if (e["scene"], e["id"]) not in done]
        successes = 0
        for number, episode in enumerate(todo, 1):
            node.start_episode(episode["target"])
            robot = w.Robot(world, episode, detector)
            outcome = w.run_episode(robot, node.decide, options.patience)
            record = {"scene": world.scene, "episode": episode["id"], "target": episode["target"], "policy": "srgnav",
                      "via": "ros", "outcome": outcome, "metrics": w.metrics(outcome)}
            with results.open("a") as f:
                f.write(json.dumps(record) + "\n")
            if options.trace_dir:
                trace = {"scene": world.scene, "episode": episode["id"], "target": episode["target"],
                         "path": robot.path, "subgoals": robot.subgoals, "outcome": outcome}
                trace_dir = pathlib.Path(options.trace_dir)
                trace_dir.mkdir(parents=True, exist_ok=True)
                (trace_dir / f"episode_{episode['id']}.json").write_text(json.dumps(trace))
            successes += outcome["success"]
            if not options.quiet:
                verdict = "found" if outcome["success"] else "not found"
                print(f"episode {number}/{len(todo)}: find a {episode['target']}: {verdict} in {outcome['steps']} steps, "
                      f"SPL {record['metrics']['spl']:.2f} ({successes}/{number} found so far)", file=sys.stderr, flush=True)
        return 0
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
