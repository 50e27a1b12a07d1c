"""The real upstream ROS 2 clients for tests: the `ros2` command line (ros2cli and its verbs),
launch_ros and bondpy, which launch_scripts/setup_ros_python.sh installs into the test venv from
the vendor folder (../shared/vendor, or $SRGNAV_SHARED/vendor), so that tests check srgnav_node
against clients this project did not write.

    from upstream import require_upstream, ros2

    def test_the_cli_lists_the_node(domain, srgnav_node):
        require_upstream()
        listed = ros2("node", "list", "--no-daemon", domain=domain, timeout=20)
        assert "/srgnav" in listed.stdout.split()

Graph verbs (node, topic, service, param, lifecycle) start a `ros2 daemon` for the domain unless
given `--no-daemon`; pass it, so that no daemon outlives the test and none answers from a stale
graph."""
import functools
import os
import pathlib
import shutil
import signal
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
VENDOR = pathlib.Path(os.environ.get("SRGNAV_SHARED", ROOT.parent / "shared")) / "vendor"


def ros2_executable():
    """The `ros2` of the interpreter running the tests (the venv's, or a sourced ROS's), or None."""
    beside = pathlib.Path(sys.executable).parent / "ros2"
    if beside.exists():
        return str(beside)
    return shutil.which("ros2")


@functools.lru_cache(maxsize=None)
def _missing():
    """What of the upstream clients is missing (empty when all are there)."""
    missing = []
    if ros2_executable() is None:
        missing.append("the ros2 command (ros2cli)")
    for module in ("ros2cli", "ros2lifecycle", "ros2param", "launch_ros", "bondpy"):
        try:
            __import__(module)
        except Exception as error:  # an ImportError, or a dependency of it failing as it loads
            missing.append(f"{module} ({type(error).__name__}: {error})")
    return tuple(missing)


def have_upstream():
    """True when the real ros2 CLI, launch_ros and bondpy can be used."""
    return not _missing()


def require_upstream():
    """Skips the test, with a note, when the upstream clients are missing; in CI (CI=true) that
    fails the test instead, since CI always has the vendor folder."""
    if have_upstream():
        return
    if VENDOR.is_dir():
        why = f"{VENDOR} is there, but launch_scripts/setup_ros_python.sh has not installed from it"
    else:
        why = f"no vendor folder at {VENDOR} (upstream ROS 2 sources, see ../shared/vendor/README.md)"
    message = f"upstream ROS 2 clients missing: {', '.join(_missing())}; {why}"
    if os.environ.get("CI", "").lower() not in ("", "0", "false"):
        pytest.fail(message, pytrace=False)
    pytest.skip(message)


def ros2(*args, timeout=30, env=None, domain=None):
    """Runs the real `ros2` CLI with `args` and returns its subprocess.CompletedProcess (text
    stdout and stderr; the exit code is the caller's to check). The environment is the test's
    (ROS_DOMAIN_ID included), updated with `env`, with ROS_DOMAIN_ID=`domain` if given. A command
    still running after `timeout` seconds is killed, with whatever it started, and fails the test
    with the command and what it printed so far: never an unbounded wait."""
    executable = ros2_executable()
    if executable is None:
        require_upstream()
        pytest.fail("no ros2 command", pytrace=False)
    command = [executable, *map(str, args)]
    full_env = dict(os.environ)
    full_env.update(env or {})
    if domain is not None:
        full_env["ROS_DOMAIN_ID"] = str(domain)
    # its own process group, so that a timeout ends what it spawned too (the daemon detaches
    # into a session of its own and is not touched)
    process = subprocess.Popen(command, cwd=ROOT, env=full_env, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        stdout, stderr = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        _end(process)
        try:
            stdout, stderr = process.communicate(timeout=5)
        except subprocess.TimeoutExpired:  # a descendant that left the group holds the pipes
            stdout, stderr = "(not collected)", "(not collected)"
        domain_note = full_env.get("ROS_DOMAIN_ID", "unset")
        pytest.fail(f"`ros2 {' '.join(command[1:])}` (ROS_DOMAIN_ID={domain_note}) did not finish in {timeout} s;\n"
                    f"its stdout so far:\n{stdout}\nits stderr so far:\n{stderr}", pytrace=False)
    except BaseException:
        _end(process)
        raise
    return subprocess.CompletedProcess(command, process.returncode, stdout, stderr)


def _end(process):
    """Ends the process group: SIGINT first (as Ctrl-C, so that rclpy shuts down), then SIGKILL."""
    for sig, grace in ((signal.SIGINT, 3), (signal.SIGKILL, 5)):
        try:
            os.killpg(process.pid, sig)
        except ProcessLookupError:
            return
        try:
            process.wait(timeout=grace)
            return
        except subprocess.TimeoutExpired:
            continue
