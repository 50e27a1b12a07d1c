"""The colcon packages as a robot's workspace builds them: the committed checkout (HEAD, `git
clone`) in a new workspace's src/, `colcon build` in the test venv's sourced environment, cargo
sharing this checkout's target dir (CARGO_TARGET_DIR, so only the srgnav crate compiles). It
must build srgnav_msgs and srgnav and nothing else (msg/'s fallback subsets carry COLCON_IGNORE),
not shadow the real tf2_msgs, and install what `ros2 run srgnav srgnav_node` and `ros2 launch
srgnav srgnav.launch.py` start, as the real ros2 CLI sees it.

Only committed files are built: commit ros2_package/ and the launch file before running this."""
import os
import pathlib
import shutil
import subprocess
import sys
import time
import warnings

import pytest

from conftest import ROOT
from test_launch_file import node_info, param, start_launch, started_process, stop_launch, wait_for_node
from upstream import require_upstream, ros2, ros2_executable

BUILD_TIMEOUT = 45 * 60  # a cold cargo build of the node's dependencies takes about 10 minutes on 2 cores
CARGO_WAIT = 30 * 60     # how long to wait for another cargo (in the shared target dir) to finish


def cargo_running():
    got = subprocess.run(["pgrep", "-a", "cargo"], capture_output=True, text=True)
    return got.stdout.strip()


def wait_for_no_cargo():
    """Another cargo in the shared target dir would block on its lock, or replace
    release/srgnav_node under this build: wait (bounded) until none runs."""
    deadline = time.monotonic() + CARGO_WAIT
    while (running := cargo_running()) and time.monotonic() < deadline:
        time.sleep(5)
    if running:
        pytest.fail(f"another cargo still runs after {CARGO_WAIT} s, not building beside it:\n{running}", pytrace=False)


def run_group(command, cwd, env, timeout, log):
    """`command` in a session of its own, its output in `log`; on timeout the whole group (cargo
    included) is killed and the test fails with the log's tail."""
    with open(log, "w") as out:
        process = subprocess.Popen(command, cwd=cwd, env=env, stdin=subprocess.DEVNULL, stdout=out, stderr=subprocess.STDOUT,
                                   text=True, start_new_session=True)
        try:
            return process.wait(timeout=timeout)
        except BaseException:
            stop_launch(process, grace=10)
            if not isinstance(sys.exc_info()[1], subprocess.TimeoutExpired):
                raise
            tail = "\n".join(pathlib.Path(log).read_text().splitlines()[-40:])
            pytest.fail(f"`{' '.join(command)}` did not finish in {timeout} s:\n{tail}", pytrace=False)


def sourced(setup, env):
    """The environment after `. setup` in bash, from `env`."""
    got = subprocess.run(["bash", "-c", 'set +u; . "$1" && env -0', "_", str(setup)], env=env, capture_output=True,
                         timeout=60, check=True)
    return dict(line.split("=", 1) for line in got.stdout.decode().split("\0") if "=" in line)


class Workspace:
    def __init__(self, path, env, build_seconds, log):
        self.path, self.env, self.build_seconds, self.log = path, env, build_seconds, log
        self.install = path / "install"
        self.share = self.install / "srgnav" / "share" / "srgnav"
        self.node = self.install / "srgnav" / "lib" / "srgnav" / "srgnav_node"


class KeepUplifted:
    """cargo leaves each build's srgnav_node in <target>/release, and the other tests run the one
    there: this build's (of HEAD, in the clone) is swapped back for the one that was there before,
    unless something else replaced it meanwhile."""

    def __init__(self, target):
        self.files = [target / "release" / "srgnav_node", target / "release" / "srgnav_node.d"]
        self.kept = {}

    def __enter__(self):
        for file in self.files:
            if file.exists():
                keep = file.with_name(f".{file.name}.before-colcon-{os.getpid()}")
                keep.unlink(missing_ok=True)
                if file.name == "srgnav_node":
                    os.link(file, keep)  # cargo replaces the name with a link to its new build, never writes into it
                else:
                    shutil.copy2(file, keep)  # the dep-info file it rewrites in place
                self.kept[file] = keep
        return self

    def restore(self, built):
        """`built`: the node this build installed; the files are restored only while
        release/srgnav_node is that one."""
        node = self.files[0]
        if node not in self.kept or not (node.exists() and same_bytes(node, built)):
            return  # none before, or replaced by another build since: leave it
        for file, keep in self.kept.items():
            if not (file.exists() and os.path.samestat(file.stat(), keep.stat())):
                os.replace(keep, file)

    def __exit__(self, *exc):
        for keep in self.kept.values():
            keep.unlink(missing_ok=True)


def same_bytes(a, b):
    if a.stat().st_size != b.stat().st_size:
        return False
    with open(a, "rb") as fa, open(b, "rb") as fb:
        while True:
            x, y = fa.read(1 << 20), fb.read(1 << 20)
            if x != y:
                return False
            if not x:
                return True


@pytest.fixture(scope="module")
def workspace(tmp_path_factory):
    require_upstream()
    for tool in ("colcon", "cargo", "git"):
        if shutil.which(tool) is None and not (tool == "cargo" and (pathlib.Path.home() / ".cargo" / "bin" / "cargo").exists()):
            pytest.fail(f"{tool} not found: source build/ros_ws/env.sh (colcon) or install rustup (cargo)", pytrace=False)
    uncommitted = subprocess.run(["git", "status", "--porcelain", "--", "ros2_package", "msg", "launch_scripts/srgnav.launch.py",
                                  "config", "models/default_model.json", "src", "Cargo.toml", "Cargo.lock"],
                                 cwd=ROOT, capture_output=True, text=True).stdout.rstrip()
    if uncommitted:
        warnings.warn(f"this test builds the committed HEAD, not these uncommitted changes:\n{uncommitted}")
    ws = tmp_path_factory.mktemp("colcon_ws")
    subprocess.run(["git", "clone", "-q", str(ROOT), str(ws / "src" / "srgnav")], check=True, timeout=120)
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR") or ROOT / "target")
    # The checkout's own `--no-default-features --features ros` build (build_node.sh) would share
    # this one's artifacts and fingerprint in the shared target dir (cargo hashes a member's path
    # relative to its workspace, the same in the clone): the checkout's next build would then take
    # the clone's (HEAD's) build for its own whenever its sources are older. rustc's default
    # codegen-units made explicit gives srgnav alone a hash of its own, the same code, and no
    # dependency compiled again. (cargo reads it from its working directory's parents: colcon's
    # build/srgnav is under the workspace.)
    (ws / ".cargo").mkdir()
    (ws / ".cargo" / "config.toml").write_text("[profile.release.package.srgnav]\ncodegen-units = 16\n")
    env = dict(os.environ, CARGO_TARGET_DIR=str(target))
    log = ws / "colcon_build.log"
    wait_for_no_cargo()
    with KeepUplifted(target) as uplifted:
        started = time.monotonic()
        try:
            rc = run_group(["colcon", "build", "--base-paths", "src", "--cmake-args", "-DBUILD_TESTING=OFF",
                            "--event-handlers", "console_direct-"], ws, env, BUILD_TIMEOUT, log)
        finally:
            seconds = time.monotonic() - started
            built = ws / "install" / "srgnav" / "lib" / "srgnav" / "srgnav_node"
            if built.exists():
                uplifted.restore(built)
    print(f"\ncolcon build took {seconds:.1f} s", file=sys.stderr)
    tail = "\n".join(log.read_text().splitlines()[-60:])
    assert rc == 0, f"colcon build failed (exit code {rc}):\n{tail}"
    return Workspace(ws, sourced(ws / "install" / "setup.bash", env), seconds, log)


def test_builds_srgnav_msgs_and_srgnav_and_nothing_else(workspace, record_property):
    require_upstream()
    record_property("colcon_build_seconds", round(workspace.build_seconds, 1))
    listed = subprocess.run(["colcon", "list", "--names-only", "--base-paths", "src"], cwd=workspace.path, capture_output=True,
                            text=True, timeout=60, check=True).stdout.split()
    assert sorted(listed) == ["srgnav", "srgnav_msgs"]
    installed = sorted(p.name for p in workspace.install.iterdir() if p.is_dir())
    assert installed == ["srgnav", "srgnav_msgs"]
    assert sorted(p.name for p in (workspace.path / "build").iterdir() if p.is_dir()) == ["srgnav", "srgnav_msgs"]
    assert "Summary: 2 packages finished" in workspace.log.read_text()
    # what the package installs, where ros2 run, ros2 launch and the launch file look
    assert os.access(workspace.node, os.X_OK)
    for relative in ("launch/srgnav.launch.py", "config/srgnav.yaml", "models/default_model.json", "package.xml"):
        assert (workspace.share / relative).is_file(), relative
    for label_map in (ROOT / "config" / "label_maps").glob("*.yaml"):
        assert (workspace.share / "config" / "label_maps" / label_map.name).is_file()
    assert (workspace.install / "srgnav" / "share" / "ament_index" / "resource_index" / "packages" / "srgnav").is_file()
    prefix = ros2("pkg", "prefix", "srgnav", env=workspace.env, timeout=30)
    assert prefix.stdout.strip() == str(workspace.install / "srgnav"), prefix.stdout + prefix.stderr


def test_the_real_tf2_msgs_is_not_shadowed(workspace):
    require_upstream()
    got = subprocess.run([sys.executable, "-c", "from tf2_msgs.srv import FrameGraph; import tf2_msgs; print(tf2_msgs.__file__)"],
                         env=workspace.env, capture_output=True, text=True, timeout=60)
    assert got.returncode == 0, got.stderr
    assert not got.stdout.strip().startswith(str(workspace.path)), got.stdout
    for shadow in ("vision_msgs", "tf2_msgs", "nav2_msgs", "bond"):
        assert str(workspace.install / shadow) not in workspace.env.get("AMENT_PREFIX_PATH", "")


def test_ros2_run_starts_the_installed_node(workspace, domain, tmp_path):
    require_upstream()
    log = tmp_path / "run.log"
    env = dict(workspace.env, ROS_DOMAIN_ID=str(domain), PYTHONUNBUFFERED="1")
    with open(log, "w") as out:
        # bare, as a newcomer types it: the installed node takes the package's shipped model
        process = subprocess.Popen([ros2_executable(), "run", "srgnav", "srgnav_node"],
                                   cwd=tmp_path, env=env, stdin=subprocess.DEVNULL, stdout=out, stderr=subprocess.STDOUT,
                                   text=True, start_new_session=True)
    try:
        wait_for_node("/srgnav", domain, process, log, env=workspace.env)
        running = subprocess.run(["pgrep", "-g", str(process.pid), "-a", "srgnav_node"], capture_output=True, text=True).stdout
        pid = running.split()[0]
        assert pathlib.Path(os.readlink(f"/proc/{pid}/exe")) == workspace.node, running
        got = ros2("param", "get", "/srgnav", "model_path", "--no-daemon", env=workspace.env, domain=domain, timeout=30).stdout
        assert str(workspace.share / "models" / "default_model.json") in got, got
    finally:
        stop_launch(process)


def test_ros2_launch_starts_it_with_the_installed_config_and_model(workspace, domain, tmp_path):
    require_upstream()
    shown = ros2("launch", "-s", "srgnav", "srgnav.launch.py", env=workspace.env, domain=domain, timeout=60)
    assert shown.returncode == 0, shown.stdout + shown.stderr
    assert f"(default: '{workspace.share / 'config' / 'srgnav.yaml'}')" in shown.stdout, shown.stdout
    log = tmp_path / "launch.log"
    process = start_launch(["srgnav", "srgnav.launch.py"], domain, log, env=workspace.env, cwd=tmp_path)
    try:
        wait_for_node("/srgnav", domain, process, log, env=workspace.env)
        model = workspace.share / "models" / "default_model.json"
        got = param("/srgnav", "model_path", domain, env=workspace.env)
        assert got == f"String value is: {model}", f"model_path: {got!r}, not the installed model {model}"
        assert param("/srgnav", "k", domain, env=workspace.env) == "Integer value is: 4"
        executable, argv = started_process(log)
        assert executable == workspace.node
        assert argv[argv.index("--params-file") + 1] == str(workspace.share / "config" / "srgnav.yaml"), argv
        info = node_info("/srgnav", domain, env=workspace.env)
        assert "/target" in info.get("Subscribers", []), info
        assert "/find_object" in info.get("Action Servers", []), info
    finally:
        stop_launch(process)
