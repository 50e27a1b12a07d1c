r"""Starts srgnav_node beside a full ROS 2 Jazzy install:

    ros2 launch launch_scripts/srgnav.launch.py [params_file:=...] [namespace:=/robot1] \
        [detections:=/camera/objects] [navigate_to_pose:=/robot1/navigate_to_pose] ...

srgnav_node is built by cargo (launch_scripts/build_node.sh), not installed as an ament package, so
it is started as a process: `node_executable` is looked up on PATH unless it is a path. Relative
paths given for `params_file` and `model_path` are taken from where `ros2 launch` runs; the node
itself runs in the repository root, so the shipped parameters' relative model_path resolves.
"""
import os

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, ExecuteProcess, OpaqueFunction
from launch.substitutions import LaunchConfiguration

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# the node's own names for what can be remapped, in the order they go on the command line
REMAPS = ("detections", "pose", "target", "map", "navigate_to_pose", "find_object")


def _node(context):
    def value(name):
        return LaunchConfiguration(name).perform(context).strip()

    executable = value("node_executable")
    if os.sep in executable:
        executable = os.path.abspath(executable)
    cmd = [executable, "--ros-args"]
    params_file = value("params_file")
    if params_file:
        cmd += ["--params-file", os.path.abspath(params_file)]
    model_path = value("model_path")
    if model_path:
        cmd += ["-p", "model_path:=" + os.path.abspath(model_path)]
    namespace = value("namespace")
    if namespace:
        cmd += ["-r", "__ns:=" + ("" if namespace.startswith("/") else "/") + namespace]
    node_name = value("node_name")
    if node_name:
        cmd += ["-r", "__node:=" + node_name]
    for name in REMAPS:
        target = value(name)
        if target and target != name:
            cmd += ["-r", name + ":=" + target]
    return [ExecuteProcess(cmd=cmd, cwd=ROOT, name=node_name or "srgnav", output="screen")]


def generate_launch_description():
    return LaunchDescription([
        DeclareLaunchArgument(
            "node_executable", default_value="srgnav_node",
            description="srgnav_node to run: a name looked up on PATH, or a path (e.g. target/release/srgnav_node)"),
        DeclareLaunchArgument(
            "params_file", default_value=os.path.join(ROOT, "config", "srgnav.yaml"),
            description="ROS 2 parameter file; its top-level key must match node_name"),
        DeclareLaunchArgument(
            "namespace", default_value="/",
            description="namespace of the node and of its relative topic and action names; empty: none given"),
        DeclareLaunchArgument(
            "node_name", default_value="srgnav",
            description="name of the node (its private topics are ~/subgoal, ~/status, ...)"),
        DeclareLaunchArgument(
            "model_path", default_value="",
            description="model file to use instead of the params file's model_path; empty: the params file's"),
        DeclareLaunchArgument(
            "detections", default_value="detections",
            description="topic of the object detections in"),
        DeclareLaunchArgument(
            "pose", default_value="pose",
            description="topic of the robot's pose (with pose_type pose_stamped or odometry; pose_type tf reads /tf)"),
        DeclareLaunchArgument(
            "target", default_value="target",
            description="topic of the object class to find (std_msgs/String)"),
        DeclareLaunchArgument(
            "map", default_value="map",
            description="topic of the occupancy grid (nav_msgs/OccupancyGrid)"),
        DeclareLaunchArgument(
            "navigate_to_pose", default_value="navigate_to_pose",
            description="Nav2's NavigateToPose action (nav2_msgs/action/NavigateToPose)"),
        DeclareLaunchArgument(
            "find_object", default_value="find_object",
            description="the node's FindObject action (srgnav_msgs/action/FindObject)"),
        OpaqueFunction(function=_node),
    ])
