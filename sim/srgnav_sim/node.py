"""The mock world as an rclpy node: a thin adapter between `srgnav sim-serve` (world.Simulator)
and the topics of srgnav_node. It steps in lockstep with the node: each frame (map, pose and
detections, one stamp) waits for the `~/subgoal` carrying that stamp (the node runs with
publish_every_decision and wait_for_map), whose mode, goal and look_around go back to the
simulator as the next command.

How the target, the pose and the detections reach the node is the interface's (`Topics` here:
a target topic, PoseStamped and srgnav_msgs detections; `stack.Stack` with --stack: a FindObject
goal, tf and vision_msgs, with Nav2's NavigateToPose served); the lockstep loop, the map, the
status and the subgoal are shared."""
from __future__ import annotations

import array
import json
import math
import pathlib
import sys
import time

import rclpy
from geometry_msgs.msg import Point, PoseStamped
from nav_msgs.msg import OccupancyGrid
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String

from srgnav_msgs.msg import DetectedObject, DetectedObjectArray, RegionSubgoal

from . import LOCKSTEP_PARAMETERS, ros_args
from . import world as w

RELIABLE = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
# as slam_toolbox and map_server publish a map: a late subscriber gets the current one
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
# the modes whose goal the simulator walks to; for the others the goal field means nothing
GOAL_MODES = (RegionSubgoal.EXPLORING, RegionSubgoal.APPROACHING, RegionSubgoal.FRONTIER)


# the rest of a latched history comes in one burst after its first sample
HISTORY_SETTLE = 0.5


class NodeSilent(RuntimeError):
    """srgnav_node did not answer in time."""


class Topics:
    """The node's own interface (the default): the target on a topic, the pose as a PoseStamped,
    the detections as srgnav_msgs/DetectedObjectArray in the map or the robot frame."""

    parameters = LOCKSTEP_PARAMETERS

    def __init__(self, world: MockWorld):
        self.world = world
        options = world.options
        self.target_pub = world.create_publisher(String, options.target_topic, RELIABLE)
        self.pose_pub = world.create_publisher(PoseStamped, options.pose_topic, RELIABLE)
        self.detections_pub = world.create_publisher(DetectedObjectArray, options.detections_topic, RELIABLE)
        self.endpoints = f"topics {options.target_topic}, {options.pose_topic}, {options.detections_topic}"

    def matched(self) -> bool:
        return all(p.get_subscription_count() > 0 for p in (self.target_pub, self.pose_pub, self.detections_pub))

    def start_episode(self, target: str):
        """Cancels whatever the node was doing, waits until it says it is idle, then sets the
        target and waits until it says so. The cancel must be seen to land: a world that
        restarted mid-episode may send its first messages before the node has matched its
        writers, and a lost cancel followed by the same target would continue the old episode
        (the node ignores the target of the episode under way). The node counts the episode's
        steps, and decides, from the first pose after the target."""
        self._until_status("", "idle")
        self._until_status(target, f"searching for a {target}")

    def _until_status(self, target: str, wanted: str):
        """Publishes `target` until the node's status says `wanted` (five tries)."""
        world = self.world
        world.statuses.clear()
        for _ in range(5):
            self.target_pub.publish(String(data=target))
            if world.spin_until(lambda: wanted in world.statuses, world.options.reply_timeout):
                return
        raise NodeSilent(f"srgnav_node did not take the target {target!r} (status: {world.statuses[-3:]})")

    def call_off(self):
        """Asks the node to stop its episode (sent until it says it is idle)."""
        self.target_pub.publish(String(data=""))

    def frame_messages(self, frame: w.Frame, grid: OccupancyGrid, sec, nanosec) -> list:
        """The frame's messages, in the order they are published: map, pose, detections."""
        return [(self.world.map_pub, grid), (self.pose_pub, self._pose(frame, sec, nanosec)),
                (self.detections_pub, self._detections(frame, sec, nanosec))]

    def before_frame(self, frame: w.Frame):
        """Nothing: without Nav2 the node hears only what it senses, as through goal_pose."""

    def answered(self, subgoal: RegionSubgoal):
        """Nothing to check here beyond the subgoal itself."""

    def end_episode(self, end: w.End) -> tuple[dict, dict]:
        """Nothing more for the results line or the trace."""
        return {}, {}

    def close(self):
        """Nothing to end: the next world's first target cancels what this one left."""

    def _pose(self, frame: w.Frame, sec, nanosec) -> PoseStamped:
        pose = PoseStamped()
        pose.header.frame_id = "map"
        pose.header.stamp.sec, pose.header.stamp.nanosec = sec, nanosec
        p = frame.position
        pose.pose.position = Point(x=float(p[0]), y=float(p[1]), z=float(p[2]))
        pose.pose.orientation.z, pose.pose.orientation.w = math.sin(frame.heading / 2.0), math.cos(frame.heading / 2.0)
        return pose

    def _detections(self, frame: w.Frame, sec, nanosec) -> DetectedObjectArray:
        options = self.world.options
        msg = DetectedObjectArray()
        msg.header.frame_id = options.detections_frame
        msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nanosec
        robot = frame.position
        cos, sin = math.cos(frame.heading), math.sin(frame.heading)
        for label, p in frame.detections:
            if options.detections_frame != "map":  # into the robot's frame: x ahead, y left
                dx, dy = p[0] - robot[0], p[1] - robot[1]
                p = [cos * dx + sin * dy, -sin * dx + cos * dy, p[2] - robot[2]]
            msg.objects.append(DetectedObject(label=label, confidence=-1.0, position=Point(x=float(p[0]), y=float(p[1]), z=float(p[2]))))
        return msg


class MockWorld(Node):
    """The world's side of the lockstep: the map, the node's status and subgoals, and the
    interface (`Topics`, or `stack.Stack` with --stack) that carries the rest. It spins an
    executor of its own, one thread: the Nav2 goals the stack serves execute as coroutines on
    it, between the frames, and never block the loop."""

    def __init__(self, options):
        super().__init__("srgnav_mock_world")
        self.options = options
        self.spinner = SingleThreadedExecutor()
        self.spinner.add_node(self)
        self.map_pub = self.create_publisher(OccupancyGrid, options.map_topic, LATCHED)
        self.subgoals: dict[tuple[int, int], RegionSubgoal] = {}
        self.statuses: list[str] = []
        self.create_subscription(RegionSubgoal, options.subgoal_topic, self._on_subgoal, RELIABLE)
        self.create_subscription(String, options.status_topic, lambda m: self.statuses.append(m.data), RELIABLE)
        self.last_stamp = 0
        self.episode_base = 0
        self.answered = False
        self.grid: OccupancyGrid | None = None
        if options.stack:
            from .stack import Stack  # its interfaces (vision_msgs, tf2_msgs, nav2_msgs) only when asked for
            self.link = Stack(self)
        else:
            self.link = Topics(self)

    def _on_subgoal(self, msg: RegionSubgoal):
        self.subgoals[(msg.header.stamp.sec, msg.header.stamp.nanosec)] = msg

    def spin_until(self, done, timeout: float) -> bool:
        deadline = time.monotonic() + timeout
        while not done() and time.monotonic() < deadline:
            self.spinner.spin_once(timeout_sec=0.01)
        return done()

    def wait_for_node(self):
        """Discovery: every topic matched with srgnav_node's endpoints."""
        matched = lambda: (self.map_pub.get_subscription_count() > 0 and self.link.matched()
                           and self.count_publishers(self.options.subgoal_topic) > 0)
        if not self.spin_until(matched, self.options.discovery_timeout):
            raise NodeSilent(f"srgnav_node not discovered within {self.options.discovery_timeout} s "
                             f"({self.link.endpoints}, {self.options.map_topic}, {self.options.subgoal_topic}; same ROS_DOMAIN_ID? "
                             f"running with {ros_args(self.link.parameters)}?)")
        # The node's status is latched (it says "idle" from its start), and its DDS delivers
        # earlier statuses to a new subscriber: take them in before any target is sent, so that
        # an old "searching for a ..." cannot pass for the answer to ours.
        if not self.spin_until(lambda: self.statuses, self.options.discovery_timeout):
            raise NodeSilent(f"srgnav_node's {self.options.status_topic} said nothing within {self.options.discovery_timeout} s")
        self.spin_until(lambda: False, HISTORY_SETTLE)

    def wait_for_restart(self, silent: NodeSilent):
        """Waits until a node answers again: a node started anew has nothing of the episode, and
        its matching of our writers starts over, so a cancel is sent until it says "idle"."""
        self.statuses.clear()
        deadline = time.monotonic() + self.options.discovery_timeout
        while time.monotonic() < deadline:
            self.link.call_off()
            if self.spin_until(lambda: "idle" in self.statuses, self.options.reply_timeout):
                self.answered = False  # until it has answered a frame, be as patient as at the start
                return
        raise NodeSilent(f"{silent}; and no node answered within {self.options.discovery_timeout:.0f} s")

    def start_episode(self, target: str):
        """A new episode: nothing of the last one's frames kept, the node set on `target` by the
        interface."""
        self.subgoals.clear()
        self.grid = None
        # the episode's frames are stamped in its simulated time, from a second past the last
        # stamp (or now): the node times progress by stamps, as the navigator does in process
        self.episode_base = max(time.time_ns(), self.last_stamp + 1_000_000_000)
        self.link.start_episode(target)

    def _stamp(self, frame: w.Frame):
        now = max(self.episode_base + round(frame.seconds * 1e9), self.last_stamp + 1000)
        self.last_stamp = now
        return now // 1_000_000_000, now % 1_000_000_000

    def decide(self, frame: w.Frame) -> RegionSubgoal:
        """Publishes the frame (the map and the interface's messages, one stamp) and returns the
        node's answer."""
        sec, nanosec = self._stamp(frame)
        if frame.map is not None:
            self.grid = self._grid(frame.map, sec, nanosec)
        else:  # unchanged: the last grid again, with this frame's stamp
            self.grid.header.stamp.sec, self.grid.header.stamp.nanosec = sec, nanosec
        # what Nav2 says of its goal reaches the node before the frame it is decided with, as
        # it reaches the navigator in process
        self.link.before_frame(frame)
        messages = self.link.frame_messages(frame, self.grid, sec, nanosec)
        # Until the node has answered once, its side of discovery may still be matching our
        # writers (RustDDS learns of a new participant later than it learns of us): keep sending
        # for up to the discovery timeout. After that, three tries.
        patience = 3 * self.options.reply_timeout if self.answered else self.options.discovery_timeout
        deadline = time.monotonic() + patience
        while time.monotonic() < deadline:
            for publisher, msg in messages:
                publisher.publish(msg)
            if self.spin_until(lambda: (sec, nanosec) in self.subgoals, self.options.reply_timeout):
                self.answered = True
                subgoal = self.subgoals.pop((sec, nanosec))
                self.link.answered(subgoal)
                return subgoal
        raise NodeSilent(f"srgnav_node did not answer a frame in {patience:.0f} s "
                         f"(is it running with {ros_args(self.link.parameters)}?)")

    def _grid(self, grid: dict, sec, nanosec) -> OccupancyGrid:
        msg = OccupancyGrid()
        msg.header.frame_id = "map"
        msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nanosec
        msg.info.resolution = float(grid["resolution"])
        msg.info.width, msg.info.height = grid["width"], grid["height"]
        msg.info.origin.position.x, msg.info.origin.position.y = float(grid["origin"][0]), float(grid["origin"][1])
        msg.info.origin.orientation.w = 1.0
        msg.data = array.array("b", grid["data"])
        return msg

    def close(self):
        """The interface's own end, then the executor's and the node's."""
        try:
            self.link.close()
        finally:
            self.spinner.shutdown(timeout_sec=1.0)
            self.destroy_node()


def command_of(subgoal: RegionSubgoal) -> tuple[int, list[float] | None, bool, float | None]:
    """The part of the node's answer the simulator acts on: mode, goal and the heading its pose
    faces (the yaw of its orientation, which Nav2 turns the robot to at the goal) for the modes
    that have a goal, and look_around."""
    pose = subgoal.goal.pose
    if subgoal.mode not in GOAL_MODES:
        return subgoal.mode, None, subgoal.look_around, None
    q = pose.orientation
    facing = math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))
    return subgoal.mode, [pose.position.x, pose.position.y, pose.position.z], subgoal.look_around, facing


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


def run_episode(node: MockWorld, sim: w.Simulator, episode: dict) -> w.End:
    """One episode: the simulator's frames to the node, its answers back, until the simulator
    ends the episode."""
    frame = sim.start(episode)
    node.start_episode(episode["target"])
    while True:
        mode, goal, look_around, facing = command_of(node.decide(frame))
        reply = sim.command(mode, goal, look_around, facing)
        if isinstance(reply, w.End):
            return reply
        frame = reply


def run_episode_again_if_the_node_restarts(node: MockWorld, sim: w.Simulator, episode: dict, retries: int) -> w.End:
    """An episode whose node falls silent (killed, restarted) is run again from its start once
    the node is back: the simulator is seeded, so the run again is the run the episode would
    have had, and its outcome still agrees with the in-process evaluator's."""
    for attempt in range(retries + 1):
        try:
            return run_episode(node, sim, episode)
        except NodeSilent as silent:
            if attempt == retries:
                raise
            print(f"srgnav_sim: {silent}; waiting for the node, then running episode {episode['id']} again from its start",
                  file=sys.stderr, flush=True)
            node.wait_for_restart(silent)
    raise AssertionError("unreachable")


def run(options) -> int:
    scene = w.scene_name(options.scene)
    episodes = w.load_episodes(options.episodes, scene)
    if not episodes:
        raise w.WorldFileError(f"episodes {options.episodes}: none is of scene {scene!r}")
    results = pathlib.Path(options.results)
    results.parent.mkdir(parents=True, exist_ok=True)
    done = done_episodes(results) if options.resume else set()
    if not options.resume:
        results.write_text("")
    sim = w.Simulator([options.scene], srgnav=options.srgnav, max_steps=options.max_steps, position_noise=options.position_noise,
                      miss_rate=options.miss_rate, false_positives=options.false_positives, noise_seed=options.seed,
                      detector=options.detector)
    rclpy.init()
    node = MockWorld(options)
    try:
        node.wait_for_node()
        todo = [e for e in episodes if (e["scene"], e["id"]) not in done]
        successes = 0
        for number, episode in enumerate(todo, 1):
            end = run_episode_again_if_the_node_restarts(node, sim, episode, options.retries)
            # what the interface saw of the episode (with --stack: the FindObject result, the
            # Nav2 goals) goes beside the simulator's outcome and metrics, never into them
            seen, seen_in_detail = node.link.end_episode(end)
            outcome = end.outcome
            record = {"scene": scene, "episode": episode["id"], "target": episode["target"], "policy": "srgnav",
                      "via": "ros", "outcome": outcome, "metrics": end.metrics, **seen}
            with results.open("a") as f:
                f.write(json.dumps(record) + "\n")
            if options.trace_dir:
                trace = {"scene": scene, "episode": episode["id"], "target": episode["target"], "outcome": outcome, "trace": end.trace,
                         **seen_in_detail}
                trace_dir = pathlib.Path(options.trace_dir)
                trace_dir.mkdir(parents=True, exist_ok=True)
                (trace_dir / f"episode_{episode['id']}.json").write_text(json.dumps(trace))
            successes += bool(outcome["success"])
            if not options.quiet:
                verdict = "found" if outcome["success"] else "not found"
                print(f"episode {number}/{len(todo)}: find a {episode['target']}: {verdict} in {outcome['steps']} steps, "
                      f"SPL {end.metrics['spl']:.2f} ({successes}/{number} found so far)", file=sys.stderr, flush=True)
        return 0
    finally:
        node.close()
        rclpy.try_shutdown()
        sim.close()
