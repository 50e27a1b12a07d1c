"""launch_scripts/srgnav.launch.py: statically (it compiles, defines generate_launch_description
and declares exactly the arguments README.md documents, each with a description), and run by
the real `ros2 launch` (launch and launch_ros from the vendor folder) against the checkout's
target/release/srgnav_node: `ros2 launch -s` lists the arguments; an including file's
PushRosNamespace, SetRemap and SetParameter reach the node, as the real `ros2 node list`,
`ros2 param get` and `ros2 node info` see it; its own arguments do too."""
import ast
import os
import pathlib
import re
import signal
import subprocess
import textwrap
import time

import pytest

from conftest import NODE, ROOT
from upstream import require_upstream, ros2, ros2_executable

LAUNCH_FILE = ROOT / "launch_scripts" / "srgnav.launch.py"
MODEL = ROOT / "models" / "default_model.json"

ARGUMENTS = {
    "node_executable", "params_file", "namespace", "node_name", "model_path",
    "detections", "pose", "target", "map", "navigate_to_pose", "find_object",
}


# --- static checks (no ROS needed) ---

def tree():
    source = LAUNCH_FILE.read_text()
    compile(source, str(LAUNCH_FILE), "exec")
    return ast.parse(source, filename=str(LAUNCH_FILE))


def declarations():
    """(name, description) of every DeclareLaunchArgument(...) call, as written."""
    found = []
    for node in ast.walk(tree()):
        if not isinstance(node, ast.Call):
            continue
        func = node.func
        called = func.id if isinstance(func, ast.Name) else func.attr if isinstance(func, ast.Attribute) else None
        if called != "DeclareLaunchArgument":
            continue
        keywords = {k.arg: k.value for k in node.keywords}
        name = node.args[0] if node.args else keywords.get("name")
        assert isinstance(name, ast.Constant) and isinstance(name.value, str), \
            f"line {node.lineno}: the argument's name must be a string literal"
        description = keywords.get("description")
        found.append((name.value, description.value if isinstance(description, ast.Constant) else description))
    return found


def readme_arguments():
    """The launch arguments README.md names: "Its arguments are `...` ... (`ros2 launch -s ...`"."""
    text = (ROOT / "README.md").read_text()
    match = re.search(r"Its arguments are (.*?)\(`ros2 launch -s", text, re.S)
    assert match, "README.md no longer lists the launch file's arguments where this test looks"
    return set(re.findall(r"`([a-z_]+)`", match.group(1)))


def test_defines_generate_launch_description():
    functions = {n.name for n in tree().body if isinstance(n, ast.FunctionDef)}
    assert "generate_launch_description" in functions


def test_declares_exactly_the_documented_arguments():
    names = [name for name, _ in declarations()]
    assert len(names) == len(set(names)), f"declared more than once: {sorted(n for n in set(names) if names.count(n) > 1)}"
    assert set(names) == ARGUMENTS
    assert readme_arguments() == ARGUMENTS


def test_every_argument_has_a_description():
    for name, description in declarations():
        assert isinstance(description, str) and description.strip(), f"{name} has no description"


# --- run by the real ros2 launch ---

def start_launch(args, domain, log, env=None, cwd=ROOT):
    """`ros2 launch args...` in a session of its own (so that stop_launch ends the node it
    started too), its output in `log`."""
    full_env = dict(os.environ, **(env or {}))
    full_env["ROS_DOMAIN_ID"] = str(domain)
    full_env["PYTHONUNBUFFERED"] = "1"
    out = open(log, "w")
    try:
        return subprocess.Popen([ros2_executable(), "launch", *map(str, args)], cwd=cwd, env=full_env, stdin=subprocess.DEVNULL,
                                stdout=out, stderr=subprocess.STDOUT, text=True, start_new_session=True)
    finally:
        out.close()


def stop_launch(process, grace=15):
    """SIGINT to the whole group (as Ctrl-C: launch and the node shut down), then, after `grace`
    seconds, SIGKILL to whatever is left of it. Returns launch's exit code."""
    def group_alive():
        process.poll()  # reaps launch itself, which would otherwise stay a zombie in the group
        try:
            os.killpg(process.pid, 0)
            return True
        except ProcessLookupError:
            return False

    for sig in (signal.SIGINT, signal.SIGKILL):
        try:
            os.killpg(process.pid, sig)
        except ProcessLookupError:
            break
        deadline = time.monotonic() + grace
        while group_alive() and time.monotonic() < deadline:
            time.sleep(0.2)
        if not group_alive():
            break
    return process.wait(timeout=10)


def wait_for_node(name, domain, process, log, env=None, timeout=40):
    """Polls the real `ros2 node list --no-daemon` until it lists `name`; fails, with what launch
    printed, when launch ends first or `timeout` seconds pass."""
    deadline = time.monotonic() + timeout
    listed = ""
    while time.monotonic() < deadline:
        if process.poll() is not None:
            pytest.fail(f"ros2 launch ended (exit code {process.returncode}) before {name} appeared:\n"
                        f"{pathlib.Path(log).read_text()}", pytrace=False)
        listed = ros2("node", "list", "--no-daemon", domain=domain, env=env, timeout=20).stdout
        if name in listed.split():
            return listed.split()
        time.sleep(0.5)
    pytest.fail(f"{name} not in `ros2 node list` within {timeout} s (listed: {listed.split()});\n"
                f"ros2 launch printed:\n{pathlib.Path(log).read_text()}", pytrace=False)


def param(node, name, domain, env=None):
    got = ros2("param", "get", node, name, domain=domain, env=env, timeout=20)
    assert got.returncode == 0, f"ros2 param get {node} {name}: {got.stdout}{got.stderr}"
    return got.stdout.strip()


def started_process(log, timeout=10):
    """(executable, argv) of the process launch reports having started ("process started with
    pid [N]"), read from /proc while it runs."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        found = re.search(r"process started with pid \[(\d+)\]", pathlib.Path(log).read_text())
        if found:
            pid = found.group(1)
            argv = pathlib.Path(f"/proc/{pid}/cmdline").read_bytes().decode().split("\0")[:-1]
            return pathlib.Path(os.readlink(f"/proc/{pid}/exe")), argv
        time.sleep(0.2)
    pytest.fail(f"launch did not say it started a process:\n{pathlib.Path(log).read_text()}", pytrace=False)


def node_info(node, domain, env=None):
    """`ros2 node info` as {section: [names]}: Subscribers, Publishers, Action Servers, ..."""
    got = ros2("node", "info", node, "--no-daemon", domain=domain, env=env, timeout=20)
    assert got.returncode == 0, f"ros2 node info {node}: {got.stdout}{got.stderr}"
    sections, current = {}, None
    for line in got.stdout.splitlines():
        if re.match(r"^  \S.*:$", line):
            current = sections.setdefault(line.strip()[:-1], [])
        elif current is not None and line.strip():
            current.append(line.strip().split(":")[0])
    return sections


def include_file(folder, actions, launch_arguments):
    """An including launch file: `actions` (source lines), then the include of srgnav.launch.py
    with `launch_arguments`, in one GroupAction."""
    path = pathlib.Path(folder) / "including.launch.py"
    before = "".join(f"{action}, " for action in actions)
    path.write_text(textwrap.dedent(f"""\
        from launch import LaunchDescription
        from launch.actions import GroupAction, IncludeLaunchDescription
        from launch.launch_description_sources import PythonLaunchDescriptionSource
        from launch_ros.actions import PushRosNamespace, SetParameter, SetRemap


        def generate_launch_description():
            return LaunchDescription([GroupAction([
                {before}
                IncludeLaunchDescription(PythonLaunchDescriptionSource({str(LAUNCH_FILE)!r}),
                                         launch_arguments={dict(launch_arguments)!r}.items()),
            ])])
        """))
    return path


@pytest.fixture
def node_binary():
    assert NODE.exists(), f"{NODE} is missing: cargo build --release (or bash launch_scripts/build_node.sh)"
    return NODE


def test_ros2_launch_lists_the_documented_arguments(domain):
    require_upstream()
    # as README.md says it, from the checkout's root
    shown = ros2("launch", "-s", "launch_scripts/srgnav.launch.py", domain=domain, timeout=60)
    assert shown.returncode == 0, shown.stdout + shown.stderr
    # "    'name':" then its description, then "(default: '...')"
    found = dict(re.findall(r"^    '([a-z_]+)':\n((?:        .*\n)+)", shown.stdout, re.M))
    assert set(found) == ARGUMENTS == readme_arguments(), shown.stdout
    for name, body in found.items():
        lines = [line.strip() for line in body.splitlines()]
        assert lines[-1].startswith("(default: "), f"{name}: {body}"
        description = " ".join(lines[:-1])
        assert description and description != "no description given", f"{name} has no description"
    defaults = {name: re.search(r"\(default: '(.*)'\)", body).group(1) for name, body in found.items()}
    assert defaults["params_file"] == str(ROOT / "config" / "srgnav.yaml")
    assert defaults["node_name"] == "srgnav"
    assert all(defaults[name] == name for name in ("detections", "pose", "target", "map", "navigate_to_pose", "find_object"))


def test_an_including_files_namespace_remap_and_parameter_apply(domain, tmp_path, node_binary):
    require_upstream()
    including = include_file(tmp_path, ["PushRosNamespace('robot1')", "SetRemap(src='target', dst='/find_this')",
                                        "SetParameter(name='use_sim_time', value=True)", "SetParameter(name='k', value=3)"], {})
    log = tmp_path / "launch.log"
    process = start_launch([including], domain, log)
    try:
        listed = wait_for_node("/robot1/srgnav", domain, process, log)
        assert "/srgnav" not in listed
        # as rcl reads them, the node's own file (after SetParameter's) wins where it speaks: the
        # shipped file sets k, and leaves use_sim_time to the launch
        assert param("/robot1/srgnav", "use_sim_time", domain) == "Boolean value is: True"
        assert param("/robot1/srgnav", "k", domain) == "Integer value is: 4"
        # the checkout's shipped parameters and model, by its absolute path
        got = param("/robot1/srgnav", "model_path", domain)
        assert got == f"String value is: {MODEL}", f"model_path: {got!r}, not the checkout's model {MODEL}"
        assert param("/robot1/srgnav", "max_distance", domain) == "Double value is: 10.0"
        info = node_info("/robot1/srgnav", domain)
        assert "/find_this" in info.get("Subscribers", []), info
        assert "/robot1/target" not in info.get("Subscribers", []), info
        # the rest of its relative names under the pushed namespace
        assert "/robot1/detections" in info.get("Subscribers", []), info
        assert "/robot1/srgnav/subgoal" in info.get("Publishers", []), info
        assert "/robot1/find_object" in info.get("Action Servers", []), info
        # with no node_executable, the checkout's target/release/srgnav_node
        assert started_process(log)[0] == node_binary.resolve()
    finally:
        stop_launch(process)


def test_the_launch_arguments_apply_under_an_including_namespace(domain, tmp_path, node_binary):
    require_upstream()
    params = tmp_path / "my_robot.yaml"
    params.write_text("/**:\n  ros__parameters:\n    k: 7\n    policy: paper\n")
    including = include_file(tmp_path, ["PushRosNamespace('robot1')"], {
        "node_executable": "target/release/srgnav_node",  # relative paths: from where ros2 launch runs (ROOT)
        "namespace": "nav",                               # relative: under robot1
        "node_name": "finder",
        "params_file": str(params),
        "model_path": "models/default_model.json",
        "detections": "/camera/objects",
        "pose": "/localization/pose",
        "target": "/find_this",
        "map": "/global_map",
        "navigate_to_pose": "/nav2/navigate_to_pose",
        "find_object": "find_thing",
    })
    log = tmp_path / "launch.log"
    process = start_launch([including], domain, log)
    try:
        wait_for_node("/robot1/nav/finder", domain, process, log)
        assert param("/robot1/nav/finder", "k", domain) == "Integer value is: 7"
        assert param("/robot1/nav/finder", "policy", domain) == "String value is: paper"
        assert param("/robot1/nav/finder", "model_path", domain) == f"String value is: {MODEL}"
        info = node_info("/robot1/nav/finder", domain)
        for topic in ("/camera/objects", "/localization/pose", "/find_this", "/global_map"):
            assert topic in info.get("Subscribers", []), (topic, info)
        assert "/robot1/nav/finder/subgoal" in info.get("Publishers", []), info
        assert "/robot1/nav/find_thing" in info.get("Action Servers", []), info
        assert "/nav2/navigate_to_pose" in info.get("Action Clients", []), info
    finally:
        stop_launch(process)


def test_a_missing_params_file_stops_the_launch_with_its_name(domain, tmp_path):
    require_upstream()
    missing = tmp_path / "no_such.yaml"
    got = ros2("launch", "launch_scripts/srgnav.launch.py", f"params_file:={missing}", domain=domain, timeout=60)
    assert got.returncode != 0
    assert f"params_file {missing} is not a file" in got.stdout + got.stderr
