"""srgnav_node driven by clients this project did not write: the real `ros2` command line
(ros2cli with its lifecycle, param, topic, node, service and action verbs) and bondpy, as
Nav2's lifecycle manager uses it. Each test checks a behaviour such a client relies on: the
managed-node services and transition events, the bond, simulated time, rcl's command-line
arguments (unknown parameters, logging, node-targeted remaps), parameter-file sections,
the parameter services and /parameter_events, the FindObject action, the endpoints' QoS, the
names rclcpp gives loggers and diagnostic_updater gives statuses, and a costmap as map."""
import contextlib
import os
import subprocess
import threading
import time

import pytest
import yaml

from conftest import MODEL, NODE, ROOT, start_node, stop
from upstream import require_upstream, ros2

RELIABLE_DEPTH = 100


def start(domain, stderr, *ros_args):
    """The real node as conftest's start_node starts it (the shipped parameters and model, goals
    on goal_pose), then `ros_args` as they are (after --ros-args: -p, -r, --log-level, files),
    its stderr into the file `stderr`, so that a test can read what it said while it runs."""
    args = [str(NODE), "--ros-args", "--params-file", str(ROOT / "config" / "srgnav.yaml"), "-p", f"model_path:={MODEL}",
            "-p", "goal_interface:=goal_pose", *map(str, ros_args)]
    return subprocess.Popen(args, cwd=ROOT, env=dict(os.environ, ROS_DOMAIN_ID=str(domain)), stderr=stderr, text=True)


@contextlib.contextmanager
def node_with_stderr(domain, tmp_path, *ros_args):
    """The node of `start`, stopped at the end; yields (process, a function reading its stderr)."""
    path = tmp_path / "node.stderr"
    with open(path, "w") as stderr:
        process = start(domain, stderr, *ros_args)
        try:
            yield process, lambda: path.read_text()
        finally:
            stop(process)


@contextlib.contextmanager
def spinning(node):
    """Spins the rclpy `node` in a thread (an executor of its own) while the test blocks in the
    `ros2` CLI; ends the thread before the node is destroyed."""
    from rclpy.executors import SingleThreadedExecutor

    executor = SingleThreadedExecutor(context=node.context)
    executor.add_node(node)
    thread = threading.Thread(target=executor.spin, daemon=True)
    thread.start()
    try:
        yield
    finally:
        executor.shutdown(timeout_sec=5)
        thread.join(timeout=5)


def wait_for(condition, timeout, step=0.05):
    """Polls `condition` until true or `timeout` seconds pass; returns its last value."""
    deadline = time.monotonic() + timeout
    while not condition() and time.monotonic() < deadline:
        time.sleep(step)
    return condition()


def ok(result):
    """A finished `ros2` command's stdout, failing the test with what it said unless it succeeded."""
    assert result.returncode == 0, f"`{' '.join(result.args[1:])}` exited {result.returncode}:\n{result.stdout}\n{result.stderr}"
    return result.stdout


def wait_for_node(domain, name, timeout=20):
    """Until `ros2 node list` lists `name` (the node is discovered): a negative check after it
    then means something."""
    deadline = time.monotonic() + timeout
    listed = []
    while time.monotonic() < deadline:
        listed = ok(ros2("node", "list", "--no-daemon", domain=domain, timeout=20)).split()
        if name in listed:
            return
        time.sleep(0.5)
    pytest.fail(f"{name} never listed by `ros2 node list`: {listed}")


def lifecycle_set(domain, transition, node="/srgnav"):
    out = ok(ros2("lifecycle", "set", node, transition, "--no-daemon", domain=domain, timeout=20))
    assert "Transitioning successful" in out, out


def lifecycle_state(domain, node="/srgnav"):
    return ok(ros2("lifecycle", "get", node, "--no-daemon", domain=domain, timeout=20)).strip()


# 1. the bond Nav2's lifecycle manager forms after activating a node


def test_bondpy_forms_the_bond_once_active_and_sees_it_broken_when_deactivated(domain, rclpy_node):
    require_upstream()
    from bondpy.bondpy import Bond
    from rclpy.duration import Duration

    process = start_node(domain, "lifecycle:=true")
    try:
        wait_for_node(domain, "/srgnav")
        lifecycle_set(domain, "configure")
        lifecycle_set(domain, "activate")
        assert lifecycle_state(domain) == "active [3]"
        # as nav2_lifecycle_manager: a bond on `bond` named after the node, created after activate
        bond = Bond(rclpy_node, "bond", "srgnav")
        # a heartbeat timeout far beyond the test, so that only the node's own active=false breaks it
        bond.heartbeat_timeout = 60.0
        with spinning(rclpy_node):
            bond.start()
            try:
                assert bond.wait_until_formed(Duration(seconds=10)), f"no bond formed with the active node: {bond}"
                time.sleep(1.0)
                assert not bond.is_broken(), "the bond held while the node is active"
                lifecycle_set(domain, "deactivate")
                assert bond.wait_until_broken(Duration(seconds=10)), f"deactivating did not break the bond: {bond}"
                assert lifecycle_state(domain) == "inactive [2]"
            finally:
                bond.shutdown()
    finally:
        stop(process)


# 2. ros2 lifecycle: nodes, list, set, get and the transition events


def test_ros2_lifecycle_lists_sets_and_gets_the_managed_node_and_each_transition_is_two_events(domain, rclpy_node):
    require_upstream()
    from lifecycle_msgs.msg import TransitionEvent
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    events = []
    rclpy_node.create_subscription(TransitionEvent, "/srgnav/transition_event", events.append,
                                   QoSProfile(depth=RELIABLE_DEPTH, reliability=ReliabilityPolicy.RELIABLE))
    process = start_node(domain, "lifecycle:=true")
    try:
        with spinning(rclpy_node):
            managed = lambda: ok(ros2("lifecycle", "nodes", "--no-daemon", domain=domain, timeout=20)).split()
            assert wait_for(lambda: "/srgnav" in managed(), 20, step=0.5), "`ros2 lifecycle nodes` never listed /srgnav"
            assert lifecycle_state(domain) == "unconfigured [1]"
            listed = ok(ros2("lifecycle", "list", "/srgnav", "--no-daemon", domain=domain, timeout=20))
            transitions = [line.strip("- ").strip() for line in listed.splitlines() if line.startswith("- ")]
            assert transitions == ["configure [1]", "shutdown [5]"], listed
            assert wait_for(lambda: rclpy_node.count_publishers("/srgnav/transition_event") > 0, 10)
            steps = [("configure", "inactive [2]", [("unconfigured", "configuring"), ("configuring", "inactive")]),
                     ("activate", "active [3]", [("inactive", "activating"), ("activating", "active")]),
                     ("deactivate", "inactive [2]", [("active", "deactivating"), ("deactivating", "inactive")]),
                     ("cleanup", "unconfigured [1]", [("inactive", "cleaningup"), ("cleaningup", "unconfigured")]),
                     ("shutdown", "finalized [4]", [("unconfigured", "shuttingdown"), ("shuttingdown", "finalized")])]
            for transition, state, announced in steps:
                before = len(events)
                lifecycle_set(domain, transition)
                assert lifecycle_state(domain) == state, transition
                assert wait_for(lambda: len(events) >= before + 2, 5), f"{transition}: {len(events) - before} events"
                pairs = [(e.start_state.label, e.goal_state.label) for e in events[before:]]
                assert pairs == announced, f"{transition}: {pairs}"
                assert events[-1].transition.label == "transition_success", events[-1]
    finally:
        stop(process)


def test_an_unmanaged_node_is_no_lifecycle_node_and_offers_no_lifecycle_services(domain, srgnav_node):
    require_upstream()
    wait_for_node(domain, "/srgnav")
    services = ok(ros2("service", "list", "--no-daemon", domain=domain, timeout=20)).split()
    assert "/srgnav/get_parameters" in services, services  # its services are discovered ...
    assert "/srgnav/change_state" not in services and "/srgnav/get_state" not in services, services  # ... not these
    assert "/srgnav" not in ok(ros2("lifecycle", "nodes", "--no-daemon", domain=domain, timeout=20)).split()


# 3. use_sim_time, as launch_ros writes it


def test_use_sim_time_as_launch_writes_it_keeps_the_node_running_and_stamps_follow_clock(domain, rclpy_node):
    require_upstream()
    from diagnostic_msgs.msg import DiagnosticArray
    from rosgraph_msgs.msg import Clock
    from builtin_interfaces.msg import Time

    arrays = []
    rclpy_node.create_subscription(DiagnosticArray, "/diagnostics", lambda m: arrays.append((time.monotonic(), m)), 10)
    clock = rclpy_node.create_publisher(Clock, "/clock", 10)
    simulated = {"ns": 5000 * 10**9, "on": False}

    def tick():
        if not simulated["on"]:
            return
        simulated["ns"] += 100_000_000  # 0.1 s of simulated time per 0.1 s
        clock.publish(Clock(clock=Time(sec=simulated["ns"] // 10**9, nanosec=simulated["ns"] % 10**9)))

    rclpy_node.create_timer(0.1, tick)
    process = start_node(domain, "use_sim_time:=True")
    try:
        with spinning(rclpy_node):
            time.sleep(1.0)
            assert process.poll() is None, f"use_sim_time:=True stopped the node (exit {process.returncode}): {process.stderr.read()}"
            wait_for_node(domain, "/srgnav")
            assert "True" in ok(ros2("param", "get", "/srgnav", "use_sim_time", "--no-daemon", domain=domain, timeout=20))
            simulated["on"] = True
            started = time.monotonic()
            assert wait_for(lambda: rclpy_node.count_subscribers("/clock") > 0, 10), "the node does not listen to /clock"
            # diagnostics published a while after /clock began
            late = lambda: [m for at, m in arrays if at > started + 2.0]
            assert wait_for(lambda: len(late()) >= 2, 10), f"{len(arrays)} /diagnostics arrays"
            for array in late():
                stamp = array.header.stamp.sec + array.header.stamp.nanosec * 1e-9
                assert 5000 <= stamp <= simulated["ns"] * 1e-9 + 1, f"stamp {stamp} is not the simulated time (~{simulated['ns'] * 1e-9:.0f} s)"
        assert process.poll() is None
    finally:
        stop(process)


# 4. rcl's command line: unknown parameters, --log-level, node-targeted remaps


def test_an_unknown_parameter_is_warned_about_with_the_nearest_name_and_ignored(domain, tmp_path):
    require_upstream()
    with node_with_stderr(domain, tmp_path, "-p", "max_distanse:=3.0") as (process, stderr):
        wait_for_node(domain, "/srgnav")
        assert process.poll() is None
        assert wait_for(lambda: "max_distanse" in stderr(), 5), stderr()
        line = next(l for l in stderr().splitlines() if "max_distanse" in l)
        assert "ignored" in line and "did you mean `max_distance`" in line, line
        # the misspelt value went nowhere: max_distance keeps its default, and max_distanse is no parameter
        assert "10.0" in ok(ros2("param", "get", "/srgnav", "max_distance", "--no-daemon", domain=domain, timeout=20))
        assert "max_distanse" not in ok(ros2("param", "list", "/srgnav", "--no-daemon", domain=domain, timeout=20)).split()


def test_log_level_and_node_targeted_remaps_are_taken_as_rcl_takes_them(domain, tmp_path):
    require_upstream()
    # a rule for another node comes first: were its node prefix ignored, it would win
    with node_with_stderr(domain, tmp_path, "--log-level", "warn", "-r", "other:target:=/nope", "-r", "srgnav:target:=/find_this",
                          "-p", "max_distanse:=3.0") as (process, stderr):
        wait_for_node(domain, "/srgnav")
        time.sleep(0.5)
        assert process.poll() is None, f"--log-level warn stopped the node: {stderr()}"
        info = ok(ros2("node", "info", "/srgnav", "--no-daemon", domain=domain, timeout=20))
        subscribers = section(info, "Subscribers")
        assert "/find_this" in subscribers, info
        assert "/nope" not in subscribers and "/target" not in subscribers, info
        # warn and above are printed, info is not
        assert wait_for(lambda: "max_distanse" in stderr(), 5), stderr()
        assert "info: ready" not in stderr(), stderr()


def section(info, title):
    """The names listed under `title:` in `ros2 node info`'s output."""
    lines = info.splitlines()
    start = next(i for i, l in enumerate(lines) if l.strip() == f"{title}:")
    names = []
    for line in lines[start + 1:]:
        if not line.startswith("    "):
            break
        names.append(line.strip().split(":")[0])
    return names


# 5. parameter-file sections as rcl matches them


def test_parameter_file_sections_nested_and_wildcard_apply_and_another_namespaces_does_not(domain, tmp_path):
    require_upstream()
    params = tmp_path / "robots.yaml"
    # as nav2_bringup's RewrittenYaml writes a namespaced file, a wildcard section, and another robot's
    params.write_text("robot1:\n  srgnav:\n    ros__parameters:\n      k: 3\n"
                      "/**/srgnav:\n  ros__parameters:\n    max_distance: 7.5\n"
                      "/robot2/srgnav:\n  ros__parameters:\n    cluster_distance: 9.0\n")
    with node_with_stderr(domain, tmp_path, "-r", "__ns:=/robot1", "--params-file", params) as (process, stderr):
        wait_for_node(domain, "/robot1/srgnav")
        get = lambda name: ok(ros2("param", "get", "/robot1/srgnav", name, "--no-daemon", domain=domain, timeout=20)).strip()
        assert get("k") == "Integer value is: 3", stderr()
        assert get("max_distance") == "Double value is: 7.5", stderr()
        assert get("cluster_distance") == "Double value is: 3.0", stderr()
        assert process.poll() is None


# 6. ros2 param and /parameter_events


def test_ros2_param_lists_gets_sets_describes_and_loads_and_sets_are_announced_on_parameter_events(domain, rclpy_node, tmp_path):
    require_upstream()
    from rcl_interfaces.msg import ParameterEvent, ParameterType
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    parameter_events = []
    rclpy_node.create_subscription(ParameterEvent, "/parameter_events", parameter_events.append,
                                   QoSProfile(depth=RELIABLE_DEPTH, reliability=ReliabilityPolicy.RELIABLE))
    process = start_node(domain)
    try:
        with spinning(rclpy_node):
            wait_for_node(domain, "/srgnav")
            listed = ok(ros2("param", "list", "/srgnav", "--no-daemon", domain=domain, timeout=20)).split()
            assert {"model_path", "pose_timeout", "k", "max_distance", "lifecycle", "use_sim_time"} <= set(listed), listed
            assert ok(ros2("param", "get", "/srgnav", "pose_timeout", "--no-daemon", domain=domain, timeout=20)).strip() == "Double value is: 1.0"
            described = ok(ros2("param", "describe", "/srgnav", "pose_timeout", "--no-daemon", domain=domain, timeout=20))
            assert "Type: double" in described and "stale" in described, described
            assert wait_for(lambda: rclpy_node.count_publishers("/parameter_events") > 0, 10)
            time.sleep(0.5)  # the subscription matched both ways
            assert "successful" in ok(ros2("param", "set", "/srgnav", "pose_timeout", "2.5", "--no-daemon", domain=domain, timeout=20))
            assert ok(ros2("param", "get", "/srgnav", "pose_timeout", "--no-daemon", domain=domain, timeout=20)).strip() == "Double value is: 2.5"

            def announced(name, value):
                return [p for e in parameter_events if e.node == "/srgnav" for p in e.changed_parameters
                        if p.name == name and p.value.type == ParameterType.PARAMETER_DOUBLE and p.value.double_value == value]

            assert wait_for(lambda: announced("pose_timeout", 2.5), 5), [(e.node, [p.name for p in e.changed_parameters]) for e in parameter_events]
            # a refused set says why and changes nothing
            refused = ros2("param", "set", "/srgnav", "model_path", "other.json", "--no-daemon", domain=domain, timeout=20)
            assert "successful" not in refused.stdout and "read-only" in refused.stdout + refused.stderr, refused
            # ros2 param load: a file of the node's own section
            loaded = tmp_path / "load.yaml"
            loaded.write_text("/srgnav:\n  ros__parameters:\n    keepalive_period: 3.0\n")
            out = ok(ros2("param", "load", "/srgnav", loaded, "--no-daemon", domain=domain, timeout=20))
            assert "keepalive_period" in out and "successful" in out, out
            assert ok(ros2("param", "get", "/srgnav", "keepalive_period", "--no-daemon", domain=domain, timeout=20)).strip() == "Double value is: 3.0"
            assert wait_for(lambda: announced("keepalive_period", 3.0), 5)
    finally:
        stop(process)


# The reply is ~2.5 KB, so RustDDS sends it as DATA_FRAG: this is the test of the patched
# RustDDS (third_party/rustdds/PATCHES.md), without which Fast DDS dropped the reply.
def test_ros2_param_dump_gives_every_parameter_as_yaml(domain, srgnav_node):
    require_upstream()
    wait_for_node(domain, "/srgnav")
    dumped = yaml.safe_load(ok(ros2("param", "dump", "/srgnav", "--no-daemon", domain=domain, timeout=20)))
    values = dumped["/srgnav"]["ros__parameters"]
    assert values["pose_timeout"] == 1.0 and values["k"] == 4 and values["model_path"] == str(MODEL), values


# 7. the FindObject action through ros2 action send_goal


def test_ros2_action_send_goal_gets_steady_feedback_and_a_time_budget_abort(domain, srgnav_node):
    require_upstream()
    wait_for_node(domain, "/srgnav")
    started = time.monotonic()
    result = ros2("action", "send_goal", "/find_object", "srgnav_msgs/action/FindObject", "{target: sink, time_allowance: {sec: 3}}",
                  "--feedback", domain=domain, timeout=30)
    took = time.monotonic() - started
    out = ok(result)
    assert "Goal accepted" in out, out
    feedback_part, _, result_part = out.partition("Result:")
    feedback = [yaml.safe_load(block.strip()) for block in feedback_part.split("Feedback:")[1:]]
    assert len(feedback) >= 2, f"{len(feedback)} feedback blocks in a 3 s goal:\n{out}"
    assert all("navigation_time" in f and "current_pose" in f for f in feedback), feedback
    times = [f["navigation_time"]["sec"] + f["navigation_time"]["nanosec"] * 1e-9 for f in feedback]
    assert times == sorted(times) and 0 < times[0] and times[-1] <= 3.5, times
    assert all(f["distance_travelled"] == 0.0 and f["steps"] == 0 for f in feedback), "no pose: it does not move"
    end = yaml.safe_load(result_part.split("Goal finished")[0].strip())
    assert end["found"] is False and end["error_code"] == 802, end  # TIME_BUDGET_USED
    assert end["error_msg"], end
    assert "Goal finished with status: ABORTED" in out, out
    assert took < 25, took


# 8. what ros2 topic info and ros2 node info show of the node


def test_ros2_topic_info_and_node_info_show_the_endpoints_and_their_qos(domain, srgnav_node):
    require_upstream()
    wait_for_node(domain, "/srgnav")
    info = ok(ros2("topic", "info", "-v", "/srgnav/subgoal", "--no-daemon", domain=domain, timeout=20))
    endpoints = info.split("Node name:")[1:]
    ours = [e for e in endpoints if e.strip().startswith("srgnav") and "Endpoint type: PUBLISHER" in e]
    assert len(ours) == 1, info
    assert "Reliability: RELIABLE" in ours[0] and "Durability: TRANSIENT_LOCAL" in ours[0], ours[0]
    assert "Topic type: srgnav_msgs/msg/RegionSubgoal" in ours[0], ours[0]
    node = ok(ros2("node", "info", "/srgnav", "--no-daemon", domain=domain, timeout=20))
    assert {"/detections", "/target", "/pose", "/map"} <= set(section(node, "Subscribers")), node
    assert {"/srgnav/subgoal", "/srgnav/status", "/diagnostics", "/rosout"} <= set(section(node, "Publishers")), node
    assert "/find_object" in section(node, "Action Servers"), node
    assert "/srgnav/set_parameters" in section(node, "Service Servers"), node


# 9. names as rclcpp and diagnostic_updater give them, in a namespace


def test_in_a_namespace_rosout_names_the_logger_as_rclcpp_and_diagnostics_as_diagnostic_updater(domain, rclpy_node, tmp_path):
    require_upstream()
    from diagnostic_msgs.msg import DiagnosticArray
    from rcl_interfaces.msg import Log
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

    logs, arrays = [], []
    rclpy_node.create_subscription(Log, "/rosout", logs.append,
                                   QoSProfile(depth=RELIABLE_DEPTH, reliability=ReliabilityPolicy.RELIABLE,
                                              durability=DurabilityPolicy.TRANSIENT_LOCAL))
    rclpy_node.create_subscription(DiagnosticArray, "/diagnostics", arrays.append, 10)
    with node_with_stderr(domain, tmp_path, "-r", "__ns:=/robot1") as (process, stderr), spinning(rclpy_node):
        wait_for_node(domain, "/robot1/srgnav")
        # a line it logs now, on the CLI's set
        assert "successful" in ok(ros2("param", "set", "/robot1/srgnav", "pose_timeout", "2.0", "--no-daemon", domain=domain, timeout=20))
        ours = lambda: [l for l in logs if "parameters set" in l.msg]
        assert wait_for(ours, 5), [(l.name, l.msg) for l in logs]
        assert {l.name for l in ours()} == {"robot1.srgnav"}, [(l.name, l.msg) for l in ours()]
        assert wait_for(lambda: arrays, 10), "no /diagnostics"
        names = {s.name for s in arrays[-1].status}
        assert names == {"srgnav: inputs", "srgnav: navigation", "srgnav: model"}, names
        # the CLI reads the same
        echoed = yaml.safe_load(ok(ros2("topic", "echo", "--once", "--no-daemon", "/diagnostics", "diagnostic_msgs/msg/DiagnosticArray",
                                        domain=domain, timeout=20)).split("---")[0])
        assert {s["name"] for s in echoed["status"]} == names, echoed


# 10. a costmap as map: a map publisher that does not latch, and map_msgs/OccupancyGridUpdate patches


def test_a_volatile_map_is_taken_with_one_warning_and_map_updates_are_applied(domain, rclpy_node, tmp_path):
    require_upstream()
    from diagnostic_msgs.msg import DiagnosticArray
    from nav_msgs.msg import OccupancyGrid
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

    arrays = []
    rclpy_node.create_subscription(DiagnosticArray, "/diagnostics", lambda m: arrays.append((time.monotonic(), m)), 10)
    # as a costmap publishes: reliable, volatile
    maps = rclpy_node.create_publisher(OccupancyGrid, "/map", QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                                                                      durability=DurabilityPolicy.VOLATILE))
    grid = OccupancyGrid()
    grid.header.frame_id = "map"
    grid.info.resolution, grid.info.width, grid.info.height = 0.1, 20, 20
    grid.info.origin.orientation.w = 1.0
    grid.data = [-1] * 400

    def inputs(array):
        (status,) = [s for s in array.status if s.name.endswith(": inputs")]
        return {v.key: v.value for v in status.values}

    def update(*fields, times=1, rate=5, keep_alive=3):
        # a single update is kept alive a while after it is sent, so that a reliable sample sent
        # before the node's reader matched the CLI's writer is sent again (as `ros2 topic pub
        # --once` needs with any peer)
        return ros2("topic", "pub", "-t", times, "-r", rate, "-w", 1, "--max-wait-time-secs", 10, "--keep-alive", keep_alive, "/map_updates",
                    "map_msgs/msg/OccupancyGridUpdate", "{header: {frame_id: map}, " + ", ".join(fields) + "}",
                    domain=domain, timeout=30)

    with node_with_stderr(domain, tmp_path) as (process, stderr), spinning(rclpy_node):
        wait_for_node(domain, "/srgnav")
        # an update before any full map has nothing to patch
        ok(update("x: 0, y: 0, width: 2, height: 2, data: [0, 0, 0, 0]"))
        assert wait_for(lambda: "no full map" in stderr(), 5), stderr()
        assert wait_for(lambda: rclpy_node.count_subscribers("/map") >= 1 and maps.get_subscription_count() >= 1, 10)
        for _ in range(3):
            maps.publish(grid)
            time.sleep(0.3)
        heard = lambda: [inputs(m) for at, m in arrays if inputs(m).get("map_age_s", "never") != "never"]
        assert wait_for(heard, 5), f"the map of a publisher that does not latch was not taken: {[inputs(m) for _, m in arrays[-2:]]}"
        # the map alone, three messages within a second, gives no rate over a 5 s window; with
        # updates flowing for 8 s the node counts them as maps heard
        assert inputs(arrays[-1][1])["map_hz"] == "0.0", inputs(arrays[-1][1])
        sent = time.monotonic()
        ok(update("x: 2, y: 2, width: 3, height: 3, data: [" + ", ".join(["0"] * 9) + "]", times=40, rate=5, keep_alive=0.1))
        after = [inputs(m) for at, m in arrays if at > sent + 5.5]
        assert after and float(after[-1]["map_hz"]) >= 1.0, after
        assert float(after[-1]["map_age_s"]) < 1.0, after
        # an update that does not fit the grid is refused: the updates are patched into it (the
        # warning is throttled with the one above, 5 s apart, which the updates' 8 s cover)
        ok(update("x: 18, y: 18, width: 4, height: 4, data: [" + ", ".join(["0"] * 16) + "]"))
        refused = lambda: [l for l in stderr().splitlines() if "dropped a map update" in l and "no full map" not in l]
        assert wait_for(refused, 5), stderr()
        # and the publisher that does not latch was warned about, once
        assert stderr().count("does not latch") == 1, stderr()
        assert process.poll() is None
