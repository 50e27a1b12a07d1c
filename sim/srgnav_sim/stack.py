"""--stack: the mock world talking to srgnav_node the way a ROS 2 Jazzy robot stack does, so that
the node's stack-facing side (its FindObject action server, its tf listener, its vision_msgs
detections and its Nav2 client) is run end to end against the very same simulator, and its
outcomes can still be compared with the in-process evaluator's.

- the target is a srgnav_msgs/FindObject goal, one per episode; its feedback is counted and its
  result recorded beside (never in) the simulator's outcome;
- the pose is tf: map -> odom (a fixed offset, as a localiser publishes) and odom -> base_link
  (what makes their composition the simulator's pose) on /tf each frame, and base_link ->
  camera_optical_frame once on /tf_static;
- the detections are vision_msgs/Detection3DArray in camera_optical_frame, moved there from the
  simulator's map frame through the very transforms published; class ids are names, or numbers
  with a latched vision_msgs/LabelInfo;
- Nav2's NavigateToPose is served as bt_navigator serves it (every goal accepted, a new goal
  preempts the running one, which ends aborted), and answered as the simulator's robot carries
  the goal out (`srgnav sim-serve` plans and follows it as Nav2 would): feedback with
  `distance_remaining` and `navigation_time` every frame while it runs, then success, or an
  abort when no plan exists or the robot made no progress. Each answer reaches the node before
  the frame decided with it, as it reaches the navigator in process. The simulator walks to
  the subgoal topic's goal, which the Nav2 goals are compared with.

Only messages are built here; the lockstep loop is node.MockWorld's."""
from __future__ import annotations

import itertools
import sys
import time

from action_msgs.msg import GoalStatus
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import TransformStamped
from nav2_msgs.action import NavigateToPose
from rclpy.action import ActionClient, ActionServer, CancelResponse, GoalResponse
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from srgnav_msgs.action import FindObject
from srgnav_msgs.msg import RegionSubgoal
from std_msgs.msg import Header
from tf2_msgs.msg import TFMessage
from vision_msgs.msg import Detection3D, Detection3DArray, LabelInfo, ObjectHypothesisWithPose, VisionClass

from . import STACK_PARAMETERS
from . import frames as f
from . import world as w
from .node import GOAL_MODES, LATCHED, RELIABLE, NodeSilent

# tf2_ros's broadcasters: DynamicBroadcasterQoS and StaticBroadcasterQoS
TF_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
TF_STATIC_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)

MAP, ODOM, BASE, CAMERA = "map", "odom", "base_link", "camera_optical_frame"
# a localiser's correction of odometry: not the identity, so that a node skipping odom would be
# seen to be wrong; the same every frame
MAP_TO_ODOM = f.Transform((1.0, -2.0, 0.0), f.from_yaw(0.3))
# a camera 0.1 m ahead of base_link and 1.2 m up, in the optical convention
BASE_TO_CAMERA = f.Transform((0.1, 0.0, 1.2), f.OPTICAL)
SCORE = 0.9
BOX = 0.5  # edge of each detection's bounding box, metres
# a Nav2 goal this close to the subgoal's is its goal: the node sends Nav2 no goal within 0.25 m
# of the one Nav2 has (that would restart Nav2's navigation for nothing; srgnav's NEW_NAV2_GOAL)
SAME_GOAL = 0.25
STATUS_NAMES = {GoalStatus.STATUS_SUCCEEDED: "succeeded", GoalStatus.STATUS_ABORTED: "aborted", GoalStatus.STATUS_CANCELED: "canceled",
                GoalStatus.STATUS_UNKNOWN: "unknown"}  # unknown: a server that never had the goal (a node started anew)
MODE_NAMES = {RegionSubgoal.EXPLORING: "exploring", RegionSubgoal.SEARCHING: "searching", RegionSubgoal.APPROACHING: "approaching",
              RegionSubgoal.REACHED: "reached", RegionSubgoal.GAVE_UP: "gave_up", RegionSubgoal.IDLE: "idle",
              RegionSubgoal.FRONTIER: "frontier", RegionSubgoal.EXHAUSTED: "exhausted"}
# NavigateToPose's result codes (Jazzy's .action defines NONE; UNKNOWN came as a constant later)
NAV2_NONE = getattr(NavigateToPose.Result, "NONE", 0)
NAV2_UNKNOWN = getattr(NavigateToPose.Result, "UNKNOWN", 9000)
# the codes bt_navigator passes on from the server that failed: ComputePathToPose's
# NO_VALID_PATH (planner server) and FollowPath's FAILED_TO_MAKE_PROGRESS (controller server)
NAV2_FAILURES = {"no_plan": (208, "no valid path to the goal"), "no_progress": (105, "failed to make progress")}
# after a feedback, the frame waits this long, seconds: the node takes in what came first
FEEDBACK_SETTLE = 0.05


def header(frame_id: str, sec: int, nanosec: int) -> Header:
    msg = Header(frame_id=frame_id)
    msg.stamp.sec, msg.stamp.nanosec = sec, nanosec
    return msg


def transform_stamped(parent: str, child: str, t: f.Transform, sec: int, nanosec: int) -> TransformStamped:
    """`child`'s pose in `parent` as tf carries it."""
    msg = TransformStamped(header=header(parent, sec, nanosec), child_frame_id=child)
    msg.transform.translation.x, msg.transform.translation.y, msg.transform.translation.z = t.translation
    r = msg.transform.rotation
    r.x, r.y, r.z, r.w = t.rotation
    return msg


def odom_to_base(position, heading: float) -> f.Transform:
    """odom -> base_link such that map -> odom -> base_link is the robot's pose."""
    return MAP_TO_ODOM.inverse() * f.planar(position, heading)


def camera_in_map(position, heading: float) -> f.Transform:
    """map -> camera_optical_frame composed from the three transforms published, as a tf
    listener composes them."""
    return MAP_TO_ODOM * odom_to_base(position, heading) * BASE_TO_CAMERA


def tf_message(frame: w.Frame, sec: int, nanosec: int) -> TFMessage:
    """A frame's /tf: map -> odom and odom -> base_link, in one message, with the frame's stamp."""
    return TFMessage(transforms=[transform_stamped(MAP, ODOM, MAP_TO_ODOM, sec, nanosec),
                                 transform_stamped(ODOM, BASE, odom_to_base(frame.position, frame.heading), sec, nanosec)])


def tf_static_message(sec: int, nanosec: int) -> TFMessage:
    return TFMessage(transforms=[transform_stamped(BASE, CAMERA, BASE_TO_CAMERA, sec, nanosec)])


def detection(where: Header, class_id: str, p: f.Vector, id: str) -> Detection3D:
    """One object as a 3D detector reports it: one hypothesis, its pose and its box's centre
    the object's position in the detection's frame."""
    msg = Detection3D(header=where, id=id)
    hypothesis = ObjectHypothesisWithPose()
    hypothesis.hypothesis.class_id, hypothesis.hypothesis.score = class_id, SCORE
    position = hypothesis.pose.pose.position
    position.x, position.y, position.z = p
    hypothesis.pose.pose.orientation.w = 1.0
    msg.results.append(hypothesis)
    msg.bbox.center.position.x, msg.bbox.center.position.y, msg.bbox.center.position.z = p
    msg.bbox.center.orientation.w = 1.0
    msg.bbox.size.x = msg.bbox.size.y = msg.bbox.size.z = BOX
    return msg


def detections_message(frame: w.Frame, class_id, ids, sec: int, nanosec: int) -> Detection3DArray:
    """A frame's detections in camera_optical_frame: the simulator's map positions moved by the
    inverse of the published map -> camera_optical_frame. `class_id(label)` names the class as
    the detector does; `ids` yields each detection's id (unique: the simulator does not track)."""
    to_camera = camera_in_map(frame.position, frame.heading).inverse()
    msg = Detection3DArray(header=header(CAMERA, sec, nanosec))
    for label, p in frame.detections:
        seen = to_camera.apply((float(p[0]), float(p[1]), float(p[2])))
        msg.detections.append(detection(header(CAMERA, sec, nanosec), class_id(label), seen, next(ids)))
    return msg


def label_info_message(labels: list[str], sec: int, nanosec: int) -> LabelInfo:
    """The detector's class table: number i is labels[i]."""
    return LabelInfo(header=header(CAMERA, sec, nanosec), threshold=0.0,
                     class_map=[VisionClass(class_id=i, class_name=name) for i, name in enumerate(labels)])


def now() -> tuple[int, int]:
    t = time.time_ns()
    return t // 1_000_000_000, t % 1_000_000_000


class _NextTurn:
    """Awaited in a coroutine run by an rclpy executor: gives the executor back until its next
    turn (rclpy resumes a pending task on each spin), as awaiting a pending rclpy Future does."""

    def __await__(self):
        yield


class FindObjectGoal:
    """One episode's FindObject goal as the world, its client, sees it: the handle once
    accepted, the feedback counted, the result once it came."""

    def __init__(self, target: str):
        self.target = target
        self.handle = None
        self.feedback = 0
        self.last_mode = None  # the mode of the node's last answer in the episode
        self.result = None  # the GetResult response: .status and .result
        self._requests = []

    def on_feedback(self, _msg):
        self.feedback += 1

    def request_result(self):
        """Asks for the result (again: a request lost on the way is not answered)."""
        self._requests.append(self.handle.get_result_async())

    def ended(self) -> bool:
        if self.result is None:
            self.result = next((r.result() for r in self._requests if r.done() and r.result() is not None), None)
        return self.result is not None

    def record(self) -> tuple[dict, dict]:
        """For the results line, and more for the trace."""
        last_mode = MODE_NAMES.get(self.last_mode, self.last_mode)
        if self.result is None:
            return {"found": None, "status": "none", "feedback": self.feedback, "last_mode": last_mode}, {}
        r = self.result.result
        status = STATUS_NAMES.get(self.result.status, f"status {self.result.status}")
        detail = {"steps": r.steps, "distance_travelled": r.distance_travelled, "explanation": r.explanation}
        summary = {"found": r.found, "status": status, "feedback": self.feedback, "last_mode": last_mode}
        if r.found:
            detail["position"] = [r.position.point.x, r.position.point.y, r.position.point.z]
            # what the stop rests on
            summary.update(sightings=r.sightings, viewpoints=r.viewpoints, confidence_sum=r.confidence_sum)
        return summary, detail


class Navigate:
    """nav2_msgs/NavigateToPose served as Nav2's bt_navigator serves it: every goal accepted
    (but the first `reject_first`, for tests of the node's handling of a refusal), a new goal
    preempting the one running, which ends aborted. A goal's feedback and end are the
    simulator's robot's, which carries out the subgoal topic's goal as Nav2 would (`serve`)."""

    def __init__(self, world, name: str, reject_first: int):
        self.reject_first = reject_first
        self.goals: list[dict] = []  # every goal received in the run (nav2_goals): position, time, accepted
        self.current = None  # the goal executing; an older one still executing sees it is preempted
        self.new_episode()
        self.server = ActionServer(world, NavigateToPose, name, execute_callback=self._execute, goal_callback=self._on_goal,
                                   handle_accepted_callback=self._on_accepted, cancel_callback=self._on_cancel)

    def new_episode(self):
        self.first = len(self.goals)
        self.latest = None  # position of the latest goal accepted in this episode
        self.lagging = 0  # frames whose subgoal's goal was not (yet) the latest Nav2 goal
        self.canceled = 0  # cancels the node asked for
        self.feedback = 0  # feedback messages published
        self.results = {"succeeded": 0, "no_plan": 0, "no_progress": 0}  # goals ended by the simulator's robot
        self.unheard = 0  # results the node's status did not take up in time
        self.unmatched = 0  # answers about another goal than the one running
        self.ended = {}  # id of a goal handle (they are unhashable) -> how the simulator's robot ended it

    def _on_goal(self, goal) -> GoalResponse:
        p = goal.pose.pose.position
        accepted = len(self.goals) >= self.reject_first
        self.goals.append({"position": [p.x, p.y, p.z], "frame": goal.pose.header.frame_id, "time": time.time(), "accepted": accepted})
        return GoalResponse.ACCEPT if accepted else GoalResponse.REJECT

    def _on_accepted(self, handle):
        p = handle.request.pose.pose.position
        self.current, self.latest = handle, (p.x, p.y, p.z)
        handle.execute()

    def _on_cancel(self, _handle) -> CancelResponse:
        self.canceled += 1
        return CancelResponse.ACCEPT

    async def _execute(self, handle):
        """Runs (handing the executor back at each turn, never blocking it) until the
        simulator's robot ends it, or it is canceled or preempted."""
        while handle is self.current and not handle.is_cancel_requested and id(handle) not in self.ended:
            await _NextTurn()
        end = self.ended.pop(id(handle), None)
        if end == "succeeded":
            handle.succeed()
            return NavigateToPose.Result(error_code=NAV2_NONE)
        if end is not None:
            code, why = NAV2_FAILURES[end]
            handle.abort()
            return NavigateToPose.Result(error_code=code, error_msg=why)
        if handle.is_cancel_requested:
            handle.canceled()
            return NavigateToPose.Result(error_code=NAV2_NONE)
        handle.abort()
        return NavigateToPose.Result(error_code=NAV2_UNKNOWN, error_msg="preempted by a newer goal")

    def serve(self, world, frame: w.Frame):
        """Nav2's answer in `frame` (the simulator's report on the goal its robot carries out),
        for the goal running: feedback, then a pause for the node to take it in; or its end,
        then a wait (up to the reply timeout) for the node's status to say what it made of it."""
        report, handle = frame.nav, self.current
        if report is None or handle is None or not handle.is_active or id(handle) in self.ended:
            return
        p = handle.request.pose.pose.position
        if max(abs(p.x - report["goal"][0]), abs(p.y - report["goal"][1])) > SAME_GOAL:
            self.unmatched += 1  # about a goal the node has not sent (or Nav2 not yet taken)
            return
        if report["state"] == "active":
            if report["distance_remaining"] is None:
                return
            feedback = NavigateToPose.Feedback()
            feedback.current_pose.header.frame_id = "map"
            feedback.current_pose.pose.position.x, feedback.current_pose.pose.position.y = frame.position[0], frame.position[1]
            seconds = float(report["navigation_time"])
            feedback.navigation_time.sec, feedback.navigation_time.nanosec = int(seconds), int(round((seconds % 1.0) * 1e9)) % 1_000_000_000
            feedback.distance_remaining = float(report["distance_remaining"])
            handle.publish_feedback(feedback)
            self.feedback += 1
            world.spin_until(lambda: False, FEEDBACK_SETTLE)
            return
        said = len(world.statuses)
        self.ended[id(handle)] = report["state"]
        self.results[report["state"]] += 1
        heard = lambda: any(s.startswith("Nav2 ") for s in world.statuses[said:])
        if not world.spin_until(heard, world.options.reply_timeout):
            self.unheard += 1

    def check(self, world, subgoal: RegionSubgoal):
        """The robot goes where Nav2 takes it: a subgoal with a goal waits (up to the reply
        timeout) for the node's NavigateToPose goal to reach us and run, since the action's goal
        comes on its own topics, after or before the subgoal's, and what the simulator says of the
        goal next is that goal's answer. A goal that does not run in that time is counted as
        lagging, and the lockstep goes on (the simulator walks to the subgoal's goal)."""
        if subgoal.mode not in GOAL_MODES:
            return
        p = subgoal.goal.pose.position
        wanted = (p.x, p.y, p.z)
        running = lambda: (self.latest is not None and self.current is not None and self.current.is_active
                           and max(abs(a - b) for a, b in zip(self.latest, wanted)) <= SAME_GOAL)
        if not world.spin_until(running, world.options.reply_timeout):
            self.lagging += 1

    def record(self) -> tuple[dict, dict]:
        goals = self.goals[self.first:]
        rejected = sum(not g["accepted"] for g in goals)
        return ({"goals": len(goals), "rejected": rejected, "canceled": self.canceled, "lagging": self.lagging,
                 "feedback": self.feedback, "results": dict(self.results), "unheard": self.unheard, "unmatched": self.unmatched},
                {"nav2_goals": goals})


class Stack:
    """The interface of a Jazzy robot stack (see the module's docstring)."""

    parameters = STACK_PARAMETERS

    def __init__(self, world):
        self.world = world
        options = world.options
        self.tf_pub = world.create_publisher(TFMessage, "/tf", TF_QOS)
        self.tf_static_pub = world.create_publisher(TFMessage, "/tf_static", TF_STATIC_QOS)
        self.detections_pub = world.create_publisher(Detection3DArray, options.detections_topic, RELIABLE)  # as the default mode's
        self.tf_static_pub.publish(tf_static_message(*now()))  # once: latched, as static_transform_publisher
        self.pubs = [self.detections_pub, self.tf_pub, self.tf_static_pub]
        if options.class_ids == "numbers":
            labels = w.object_labels(options.scene)
            self.numbers = {name: str(i) for i, name in enumerate(labels)}
            self.label_info_pub = world.create_publisher(LabelInfo, options.label_info_topic, LATCHED)
            self.label_info_pub.publish(label_info_message(labels, *now()))
            self.pubs.append(self.label_info_pub)
        else:
            self.numbers = None
        self.ids = (str(i) for i in itertools.count())
        self.client = ActionClient(world, FindObject, options.find_object_action)
        self.nav = Navigate(world, options.navigate_action, options.nav2_reject_first)
        self.find: FindObjectGoal | None = None
        self.node_inputs: dict[str, str] = {}
        world.create_subscription(DiagnosticArray, "/diagnostics", self._on_diagnostics, RELIABLE)
        self.endpoints = (f"topics {options.detections_topic}, /tf, /tf_static"
                          + (f", {options.label_info_topic}" if self.numbers else "") + f", action {options.find_object_action}"
                          + " (and /diagnostics saying the node has /tf_static" + (" and LabelInfo)" if self.numbers else ")"))

    def matched(self) -> bool:
        """The node's subscriptions (detections, tf, tf_static, label info), its FindObject
        server, and what is published only once in its hands (a frame the node cannot transform
        or label would be answered otherwise than in process)."""
        return all(p.get_subscription_count() > 0 for p in self.pubs) and self.client.server_is_ready() and self.has_latched()

    def _on_diagnostics(self, msg: DiagnosticArray):
        for status in msg.status:
            if status.name.endswith(": inputs"):
                self.node_inputs = {v.key: v.value for v in status.values}

    def has_latched(self) -> bool:
        """Whether the node has the camera's mounting (/tf_static) and, with numbers, the class
        table (LabelInfo), as its /diagnostics says. Both are published once, and reach a node
        that joins after them some seconds after matching: Fast DDS sends a late reader the
        history with its heartbeat, every 3 s."""
        known = lambda key: int(self.node_inputs.get(key, "0") or 0)
        return known("tf_frames") >= 1 and (self.numbers is None or known("label_info_classes") > 0)

    def class_id(self, label: str) -> str:
        if self.numbers is None:
            return label
        if label not in self.numbers:
            raise w.SimulatorError(f"srgnav sim-serve detected a {label!r}, which is no object class of scene {self.world.options.scene}")
        return self.numbers[label]

    def start_episode(self, target: str):
        """Ends the last episode's goal if it still runs, then sends the new one and waits until
        it is accepted and the node says it searches: the node then decides the episode's frames
        from the first. Sent up to five times, as a topic's target is: a world (re)started may
        reach the node before the node has matched it, and the answer would be lost."""
        self._end_previous()
        self.nav.new_episode()
        world = self.world
        world.statuses.clear()
        goal, handle = FindObjectGoal(target), None
        request = FindObject.Goal(target=target, max_steps=0)
        for _ in range(5):
            sent = self.client.send_goal_async(request, feedback_callback=goal.on_feedback)
            if world.spin_until(sent.done, world.options.reply_timeout):
                handle = sent.result()
                if handle.accepted:
                    break
        if handle is None or not handle.accepted:
            raise NodeSilent(f"srgnav_node did not accept the FindObject goal {target!r} "
                             f"({'rejected' if handle else 'no answer'}; status: {world.statuses[-3:]})")
        goal.handle = handle
        goal.request_result()
        self.find = goal
        wanted = f"searching for a {target}"
        if not world.spin_until(lambda: any(wanted in s for s in world.statuses), 3 * world.options.reply_timeout):
            raise NodeSilent(f"srgnav_node accepted the FindObject goal {target!r} but its status does not say {wanted!r} "
                             f"(status: {world.statuses[-3:]})")

    def _end_previous(self):
        """A goal left running (the node fell silent in its episode) is canceled and its result
        waited for; a node that never answers is a node gone, whose goal is forgotten."""
        goal, self.find = self.find, None
        if goal is None or goal.ended():
            return
        goal.handle.cancel_goal_async()
        if not self._wait_result(goal, 3 * self.world.options.reply_timeout):
            print(f"srgnav_sim: the FindObject goal {goal.target!r} of the episode before never ended (its node is gone?)",
                  file=sys.stderr, flush=True)

    def _wait_result(self, goal: FindObjectGoal, timeout: float) -> bool:
        """Waits up to `timeout` for the goal's result, asking for it again every reply timeout."""
        world = self.world
        deadline = time.monotonic() + timeout
        while not goal.ended() and time.monotonic() < deadline:
            if not world.spin_until(goal.ended, min(world.options.reply_timeout, max(0.0, deadline - time.monotonic()))):
                goal.request_result()
        return goal.ended()

    def call_off(self):
        """Cancels the running goal (sent until the node says it is idle)."""
        if self.find is not None and not self.find.ended():
            self.find.handle.cancel_goal_async()

    def close(self):
        """A world stopped in the middle of an episode cancels its goal (and waits a moment for
        the answer), so that it leaves the node idle rather than searching for nobody. Best
        effort: on SIGINT or SIGTERM rclpy has shut its context down already, and the cancel
        is sent, but no answer can be waited for."""
        if self.find is None or self.find.ended():
            return
        try:
            answered = self.find.handle.cancel_goal_async()
            if self.world.context.ok():
                self.world.spin_until(answered.done, self.world.options.reply_timeout)
        except Exception as e:  # noqa: BLE001 - rclpy's RCLError once the context is gone; the world is ending anyway
            print(f"srgnav_sim: the running FindObject goal could not be canceled: {e}", file=sys.stderr, flush=True)

    def frame_messages(self, frame: w.Frame, grid, sec, nanosec) -> list:
        """The frame's messages, in the order they are published: the robot's pose on /tf first
        (a detection frame waits for the transforms of its stamp), the map, the detections."""
        return [(self.tf_pub, tf_message(frame, sec, nanosec)), (self.world.map_pub, grid),
                (self.detections_pub, detections_message(frame, self.class_id, self.ids, sec, nanosec))]

    def before_frame(self, frame: w.Frame):
        """Nav2's answer for the frame, served to the node first."""
        self.nav.serve(self.world, frame)

    def answered(self, subgoal: RegionSubgoal):
        """A node answering IDLE while our goal runs has lost the episode (it was started anew
        between two frames, faster than a frame's patience): as silent as one that answers
        nothing, and the episode is run again from its start."""
        if subgoal.mode == RegionSubgoal.IDLE and not self.find.ended():
            raise NodeSilent(f"srgnav_node answered a frame of the FindObject episode {self.find.target!r} with IDLE (restarted?)")
        self.find.last_mode = subgoal.mode
        self.nav.check(self.world, subgoal)

    def end_episode(self, end: w.End) -> tuple[dict, dict]:
        """The FindObject goal's end. A stop the node answered with REACHED (a success, or the
        simulator's false stop) must come back as a result with found: it is waited for. Any
        other end whose goal still runs is canceled and its result waited for (a node that had
        ended it meanwhile refuses the cancel, and its own result comes): the budget, the node
        giving up, nothing left to explore."""
        goal, timeout = self.find, 3 * self.world.options.reply_timeout
        if goal.last_mode == RegionSubgoal.REACHED:
            self._wait_result(goal, timeout)
        if not goal.ended():
            goal.handle.cancel_goal_async()
            self._wait_result(goal, timeout)
        find_object, find_detail = goal.record()
        nav2, nav2_detail = self.nav.record()
        return {"find_object": find_object, "nav2": nav2}, {"find_object": find_detail, **nav2_detail}
