"""srgnav_node as a Jazzy tool sees it, over DDS with real rclpy: its parameters through the
rcl_interfaces services (`ros2 param`), its lifecycle services (Nav2's lifecycle manager),
/diagnostics, and a detection frame whose transform is missing."""
import time

import pytest
from bond.msg import Status as BondStatus
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import TransformStamped
from lifecycle_msgs.msg import Transition, TransitionEvent
from lifecycle_msgs.srv import ChangeState, GetState
from rcl_interfaces.msg import Log, Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import DescribeParameters, GetParameters, ListParameters, SetParameters, SetParametersAtomically
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import String
from tf2_msgs.msg import TFMessage
from vision_msgs.msg import Detection3D, Detection3DArray, ObjectHypothesisWithPose

from srgnav_msgs.msg import RegionSubgoal

from conftest import start_node, stop
from test_interop import LATCHED, spin_until

TF_STATIC = LATCHED  # as tf2_ros's static broadcaster publishes: reliable, transient local, depth 1


def call(node, client, request, timeout=20):
    """Calls a service once it is there, and returns its answer."""
    assert client.wait_for_service(timeout_sec=timeout), f"{client.srv_name} not offered"
    future = client.call_async(request)
    assert spin_until(node, future.done, timeout), f"{client.srv_name} did not answer"
    return future.result()


def double(name, value):
    return Parameter(name=name, value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=value))


def text(name, value):
    return Parameter(name=name, value=ParameterValue(type=ParameterType.PARAMETER_STRING, string_value=value))


def test_parameters_are_listed_described_got_set_and_refused_as_ros2_param_does(rclpy_node, srgnav_node):
    node = rclpy_node
    service = lambda kind, name: node.create_client(kind, f"/srgnav/{name}")
    listed = call(node, service(ListParameters, "list_parameters"), ListParameters.Request()).result.names
    assert {"model_path", "pose_timeout", "policy", "goal_interface", "detections_type"} <= set(listed)
    get = service(GetParameters, "get_parameters")
    (timeout,) = call(node, get, GetParameters.Request(names=["pose_timeout"])).values
    assert (timeout.type, timeout.double_value) == (ParameterType.PARAMETER_DOUBLE, 1.0)
    (k,) = call(node, service(DescribeParameters, "describe_parameters"), DescribeParameters.Request(names=["k"])).descriptors
    assert k.type == ParameterType.PARAMETER_INTEGER and k.description and k.read_only and k.integer_range[0].to_value >= 4

    setter = service(SetParameters, "set_parameters")
    results = call(node, setter, SetParameters.Request(parameters=[double("pose_timeout", 2.5), text("model_path", "other.json"),
                                                                  text("pose_timeout", "soon"), double("no_such", 1.0)])).results
    assert [r.successful for r in results] == [True, False, False, False], [r.reason for r in results]
    assert "read-only" in results[1].reason and "double" in results[2].reason and "no parameter" in results[3].reason
    (timeout,) = call(node, get, GetParameters.Request(names=["pose_timeout"])).values
    assert timeout.double_value == 2.5, "the set took effect"
    # all or nothing: one invalid value leaves the other unset
    atomic = service(SetParametersAtomically, "set_parameters_atomically")
    result = call(node, atomic, SetParametersAtomically.Request(parameters=[double("pose_timeout", 4.0), double("keepalive_period", -1.0)])).result
    assert not result.successful and "keepalive_period" in result.reason
    (timeout,) = call(node, get, GetParameters.Request(names=["pose_timeout"])).values
    assert timeout.double_value == 2.5


@pytest.fixture
def managed_node(domain):
    process = start_node(domain, "lifecycle:=true")
    yield process
    stop(process)


def test_a_managed_node_goes_through_the_lifecycle_as_nav2s_manager_drives_it(rclpy_node, managed_node):
    node = rclpy_node
    statuses, events, bond = [], [], []
    node.create_subscription(String, "/srgnav/status", lambda m: statuses.append(m.data), LATCHED)
    node.create_subscription(TransitionEvent, "/srgnav/transition_event", events.append, 10)
    node.create_subscription(BondStatus, "/bond", bond.append, 10)
    target = node.create_publisher(String, "/target", 10)
    change = node.create_client(ChangeState, "/srgnav/change_state")
    get = node.create_client(GetState, "/srgnav/get_state")
    state = lambda: call(node, get, GetState.Request()).current_state.label
    transition = lambda t: call(node, change, ChangeState.Request(transition=Transition(id=t))).success
    assert state() == "unconfigured"
    assert not transition(Transition.TRANSITION_ACTIVATE), "activate is not a transition from unconfigured"
    assert transition(Transition.TRANSITION_CONFIGURE) and state() == "inactive"
    # inactive: a target is not taken
    assert spin_until(node, lambda: target.get_subscription_count() > 0, 20)
    target.publish(String(data="sink"))
    assert not spin_until(node, lambda: any("searching" in s for s in statuses), 2), statuses
    assert not bond, "no heartbeat before it is active"
    assert transition(Transition.TRANSITION_ACTIVATE) and state() == "active"
    assert spin_until(node, lambda: statuses and statuses[-1] == "idle", 5), statuses
    # active: heartbeats on /bond, as Nav2's lifecycle manager waits for (bond named after the node)
    assert spin_until(node, lambda: len(bond) >= 3, 5), len(bond)
    assert all(b.id == "srgnav" and b.active and b.instance_id for b in bond), bond[-1]
    deadline = time.monotonic() + 10
    while not any("searching for a sink" in s for s in statuses) and time.monotonic() < deadline:
        target.publish(String(data="sink"))
        spin_until(node, lambda: False, 0.3)
    assert any("searching for a sink" in s for s in statuses), statuses
    assert transition(Transition.TRANSITION_DEACTIVATE) and state() == "inactive"
    assert spin_until(node, lambda: statuses and statuses[-1] == "lifecycle: inactive", 5), statuses[-3:]
    # deactivated: the bond is broken once, and the heartbeats stop
    assert spin_until(node, lambda: not bond[-1].active, 2), bond[-1]
    broken = len(bond)
    spin_until(node, lambda: False, 1)
    assert len(bond) == broken, "no heartbeat while inactive"
    assert transition(Transition.TRANSITION_CLEANUP) and state() == "unconfigured"
    assert transition(Transition.TRANSITION_UNCONFIGURED_SHUTDOWN) and state() == "finalized"
    # each transition made is announced as rcl_lifecycle does: into its transition state, then
    # out of it (the refused activate is not announced)
    assert spin_until(node, lambda: len(events) >= 10, 5), len(events)
    assert [(e.start_state.label, e.goal_state.label) for e in events[-10:]] == [
        ("unconfigured", "configuring"), ("configuring", "inactive"), ("inactive", "activating"), ("activating", "active"),
        ("active", "deactivating"), ("deactivating", "inactive"), ("inactive", "cleaningup"), ("cleaningup", "unconfigured"),
        ("unconfigured", "shuttingdown"), ("shuttingdown", "finalized")]
    assert [e.transition.label for e in events[-10:]][1::2] == ["transition_success"] * 5


@pytest.fixture
def managed_vision_node(domain):
    process = start_node(domain, "lifecycle:=true", "detections_type:=vision_msgs", "pose_type:=tf", "publish_every_decision:=true",
                         "use_map:=false", "policy:=paper")
    yield process
    stop(process)


def test_a_managed_node_keeps_what_was_published_once_before_it_was_active(rclpy_node, managed_vision_node):
    """The camera's mounting, on /tf_static, comes once, while the node is still unconfigured:
    once activated, the node moves camera frames with it."""
    node = rclpy_node
    subgoals = []
    node.create_subscription(RegionSubgoal, "/srgnav/subgoal", subgoals.append, LATCHED)
    tf_static = node.create_publisher(TFMessage, "/tf_static", TF_STATIC)
    tf_static.publish(TFMessage(transforms=[transform("base_link", "camera_link", Time(), z=1.0)]))
    target = node.create_publisher(String, "/target", 10)
    tf = node.create_publisher(TFMessage, "/tf", 100)
    detections = node.create_publisher(Detection3DArray, "/detections", 10)
    assert spin_until(node, lambda: tf_static.get_subscription_count() > 0, 30)
    spin_until(node, lambda: False, 4)  # the latched sample reaches the node with the publisher's next heartbeat
    change = node.create_client(ChangeState, "/srgnav/change_state")
    for t in (Transition.TRANSITION_CONFIGURE, Transition.TRANSITION_ACTIVATE):
        assert call(node, change, ChangeState.Request(transition=Transition(id=t))).success
    for sec in range(1, 30):
        stamp = Time(sec=sec)
        target.publish(String(data="sink"))
        tf.publish(TFMessage(transforms=[transform("map", "base_link", stamp)]))
        detections.publish(kitchen(stamp))
        if spin_until(node, lambda: subgoals, 0.3):
            break
    assert subgoals and subgoals[-1].mode == RegionSubgoal.EXPLORING, [s.explanation for s in subgoals]


@pytest.fixture
def vision_node(domain):
    process = start_node(domain, "detections_type:=vision_msgs", "pose_type:=tf", "publish_every_decision:=true", "use_map:=false",
                         "policy:=paper")
    yield process
    stop(process)


def transform(parent, child, stamp, x=0.0, z=0.0):
    t = TransformStamped()
    t.header.frame_id, t.child_frame_id, t.header.stamp = parent, child, stamp
    t.transform.translation.x, t.transform.translation.z = x, z
    t.transform.rotation.w = 1.0
    return t


def kitchen(stamp):
    msg = Detection3DArray()
    msg.header.frame_id, msg.header.stamp = "camera_link", stamp
    for label, x, y in [("counter", 8.0, 0.0), ("appliances", 8.5, 0.5), ("cabinet", 8.2, -0.4)]:
        d = Detection3D()
        hypothesis = ObjectHypothesisWithPose()
        hypothesis.hypothesis.class_id, hypothesis.hypothesis.score = label, 0.9
        d.results.append(hypothesis)
        d.bbox.center.position.x, d.bbox.center.position.y = x, y
        msg.detections.append(d)
    return msg


def test_a_missing_transform_gives_a_warning_naming_the_frame_and_no_decision(rclpy_node, vision_node):
    node = rclpy_node
    warnings, subgoals = [], []
    node.create_subscription(Log, "/rosout", lambda m: warnings.append(m.msg) if m.level >= Log.WARN else None,
                             QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
    node.create_subscription(RegionSubgoal, "/srgnav/subgoal", subgoals.append, LATCHED)
    target = node.create_publisher(String, "/target", 10)
    tf = node.create_publisher(TFMessage, "/tf", 100)
    tf_static = node.create_publisher(TFMessage, "/tf_static", TF_STATIC)
    detections = node.create_publisher(Detection3DArray, "/detections", 10)
    statuses = []
    node.create_subscription(String, "/srgnav/status", lambda m: statuses.append(m.data), LATCHED)
    assert spin_until(node, lambda: all(p.get_subscription_count() > 0 for p in (target, tf, detections)), 30)
    deadline = time.monotonic() + 10
    while not any("searching for a sink" in s for s in statuses) and time.monotonic() < deadline:
        target.publish(String(data="sink"))
        spin_until(node, lambda: False, 0.3)
    # the robot's pose comes with /tf, the camera's mounting (base_link -> camera_link) does not
    for sec in range(1, 9):
        stamp = Time(sec=sec)
        tf.publish(TFMessage(transforms=[transform("map", "base_link", stamp)]))
        detections.publish(kitchen(stamp))
        spin_until(node, lambda: False, 0.3)
    missing = lambda: any("camera_link" in w and "dropped a detection frame" in w for w in warnings)
    assert spin_until(node, missing, 5), warnings[-5:]
    assert not subgoals, [s.explanation for s in subgoals]
    # once the camera's transform is there, the same frames are decided on
    tf_static.publish(TFMessage(transforms=[transform("base_link", "camera_link", Time(), z=1.0)]))
    for sec in range(9, 20):
        stamp = Time(sec=sec)
        tf.publish(TFMessage(transforms=[transform("map", "base_link", stamp)]))
        detections.publish(kitchen(stamp))
        if spin_until(node, lambda: subgoals, 0.5):
            break
    assert subgoals and subgoals[-1].mode == RegionSubgoal.EXPLORING, [s.explanation for s in subgoals]


def test_diagnostics_say_what_the_node_hears_and_which_model_it_runs(rclpy_node, srgnav_node):
    arrays = []
    rclpy_node.create_subscription(DiagnosticArray, "/diagnostics", arrays.append, 10)
    assert spin_until(rclpy_node, lambda: arrays, 20), "no /diagnostics"
    statuses = {s.name: s for s in arrays[-1].status}
    assert {"srgnav: inputs", "srgnav: navigation", "srgnav: model"} <= set(statuses), list(statuses)
    model = {v.key: v.value for v in statuses["srgnav: model"].values}
    assert len(model["model_sha256"]) == 64 and model["model_path"].endswith("default_model.json"), model
