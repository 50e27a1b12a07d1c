r"""Starts srgnav_node through launch_ros's Node, so that an including launch file's
PushRosNamespace, SetRemap and SetParameter apply to it:

    ros2 launch srgnav srgnav.launch.py [params_file:=...] [namespace:=robot1] \
        [detections:=/camera/objects] [navigate_to_pose:=navigate_to_pose] ...

That is the launch file `colcon build` installed (the node is then the package's own,
`ros2 run srgnav srgnav_node`, and the parameters and model the package's share directory's).
From a checkout, `ros2 launch launch_scripts/srgnav.launch.py` runs the checkout's
target/release/srgnav_node with its config/srgnav.yaml and models/default_model.json.
Relative paths given for `params_file`, `model_path` and `node_executable` are taken from where
`ros2 launch` runs; the node runs in the share directory (or the checkout), so a relative
model_path in a parameter file resolves against it. With the shipped parameter file and no
`model_path`, the node is given the shipped model's absolute path (so `ros2 param get` and
/diagnostics name the file it loaded).

An including file's PushRosNamespace prefixes the node's namespace (a relative `namespace`
goes under it), its SetRemap rules are passed before this file's remaps (the first rule that
matches a name applies), and its SetParameter values are passed first, as a parameter file:
as rcl reads them, this file's parameters, after them, win where they say something. The
shipped parameter file leaves use_sim_time (SetParameter's usual one) unset for that reason;
it sets every other parameter.
"""
import os

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

# the folder holding config/ and models/: the package's share directory when installed
# (share/srgnav/launch/..), which holds its package.xml, else the checkout's root
HOME = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
INSTALLED = os.path.isfile(os.path.join(HOME, "package.xml"))
PARAMS_FILE = os.path.join(HOME, "config", "srgnav.yaml")
MODEL = os.path.join(HOME, "models", "default_model.json")

# the node's own names for what can be remapped
REMAPS = ("detections", "pose", "target", "map", "navigate_to_pose", "find_object")


def _node(context):
    def value(name):
        return LaunchConfiguration(name).perform(context).strip()

    executable = value("node_executable")
    if executable:
        where = {"executable": os.path.abspath(executable) if os.sep in executable else executable}
    elif INSTALLED:
        where = {"package": "srgnav", "executable": "srgnav_node"}
    else:
        where = {"executable": os.path.join(HOME, "target", "release", "srgnav_node")}
    params_file = os.path.abspath(value("params_file"))
    if not os.path.isfile(params_file):
        # launch_ros would only warn and start the node without it
        raise RuntimeError(f"params_file {params_file} is not a file")
    parameters = [params_file]
    model_path = value("model_path")
    if model_path:
        parameters.append({"model_path": os.path.abspath(model_path)})
    elif os.path.isfile(PARAMS_FILE) and os.path.samefile(params_file, PARAMS_FILE):
        parameters.append({"model_path": MODEL})  # for the shipped file's relative models/default_model.json
    remappings = [(name, value(name)) for name in REMAPS if value(name) and value(name) != name]
    return [Node(
        **where,
        name=value("node_name") or None,
        # a relative namespace goes under an including file's PushRosNamespace
        namespace=value("namespace") or None,
        parameters=parameters,
        remappings=remappings,
        cwd=HOME,
        output="screen",
    )]


def generate_launch_description():
    return LaunchDescription([
        DeclareLaunchArgument(
            "node_executable", default_value="",
            description="srgnav_node to run, a name on PATH or a path; empty: the package's (installed) "
                        "or the checkout's target/release/srgnav_node"),
        DeclareLaunchArgument(
            "params_file", default_value=PARAMS_FILE,
            description="ROS 2 parameter file (its `/**` section matches the node under any name)"),
        DeclareLaunchArgument(
            "namespace", default_value="",
            description="namespace of the node and of its relative names; relative ones go under an including "
                        "file's PushRosNamespace; empty: none of its own"),
        DeclareLaunchArgument(
            "node_name", default_value="srgnav",
            description="name of the node (its private topics are ~/subgoal, ~/status, ...)"),
        DeclareLaunchArgument(
            "model_path", default_value="",
            description="model file (from srgnav train and tune) instead of the params file's model_path; "
                        "empty: the params file's (with the shipped params file, the shipped model)"),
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
            description="topic of the occupancy grid (nav_msgs/OccupancyGrid; its patches on <map>_updates)"),
        DeclareLaunchArgument(
            "navigate_to_pose", default_value="navigate_to_pose",
            description="Nav2's NavigateToPose action (nav2_msgs/action/NavigateToPose)"),
        DeclareLaunchArgument(
            "find_object", default_value="find_object",
            description="the node's FindObject action (srgnav_msgs/action/FindObject)"),
        OpaqueFunction(function=_node),
    ])
