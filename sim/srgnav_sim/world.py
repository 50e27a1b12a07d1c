"""The mock world's simulator: a client of `srgnav sim-serve`, srgnav's own simulator in a
subprocess, spoken to in JSON lines (docs/world-format.md). Moving, sensing, mapping, scoring and
ending episodes all happen there; this module only starts the process, sends requests and reads
the answers. It is free of ROS."""
from __future__ import annotations

import json
import os
import pathlib
import subprocess
import tempfile
from dataclasses import dataclass

ROOT = pathlib.Path(__file__).resolve().parents[2]

# srgnav_msgs/RegionSubgoal modes and the simulator's names for them. IDLE (no target) asks
# nothing of the robot: the simulator treats it as searching without a goal.
MODES = {0: "exploring", 1: "searching", 2: "approaching", 3: "reached", 4: "gave_up", 5: "searching", 6: "frontier", 7: "exhausted"}


class SimulatorError(RuntimeError):
    """`srgnav sim-serve` refused a request, could not start, or stopped: says which and why."""


class WorldFileError(ValueError):
    """An episodes, scene or results file that cannot be used: names the file and the problem."""


def default_srgnav() -> str:
    """$SRGNAV_BIN, else the repository's release build."""
    return os.environ.get("SRGNAV_BIN") or str(ROOT / "target" / "release" / "srgnav")


def scene_name(path) -> str:
    """The name of the scene in a scene file (episodes refer to it)."""
    try:
        with open(path) as f:
            name = json.load(f).get("name")
    except (OSError, json.JSONDecodeError, AttributeError) as e:
        raise WorldFileError(f"scene {path}: {e}") from None
    if not isinstance(name, str) or not name:
        raise WorldFileError(f"scene {path}: no `name` (is it a scene file from `srgnav generate` or `srgnav import-mp3d`?)")
    return name


def object_labels(path) -> list[str]:
    """The object classes of a scene file, sorted: every label its frames can carry (the
    simulator's false positives are drawn from these too)."""
    try:
        with open(path) as f:
            objects = json.load(f)["objects"]
        return sorted({o["category"] for o in objects})
    except (OSError, json.JSONDecodeError, KeyError, TypeError) as e:
        raise WorldFileError(f"scene {path}: objects: {e}") from None


def load_episodes(path, scene: str) -> list[dict]:
    """The episodes of `scene` from a JSON-lines episodes file (`srgnav episodes`)."""
    episodes = []
    try:
        with open(path) as f:
            for number, line in enumerate(f, 1):
                if not line.strip():
                    continue
                try:
                    e = json.loads(line)
                    keys = ("scene", "id", "start_waypoint", "start_heading_deg", "target", "shortest_distance")
                    episode = {k: e[k] for k in keys}
                except (json.JSONDecodeError, KeyError, TypeError) as problem:
                    raise WorldFileError(f"episodes {path}: line {number}: {problem}") from None
                if episode["scene"] == scene:
                    episodes.append(episode)
    except OSError as e:
        raise WorldFileError(f"episodes {path}: {e}") from None
    return episodes


@dataclass
class Frame:
    """What the robot senses after a move: `map` is None when unchanged since the last frame.
    `nav` is what Nav2 says of the goal the robot carries out (the simulator's NavReport:
    `state`, `distance_remaining`, `navigation_time`): its feedback while it runs, its result
    once; None before the first goal. `seconds`: simulated time since the episode started."""

    position: list[float]
    heading: float
    steps: int
    detections: list[tuple[str, list[float]]]
    map: dict | None
    nav: dict | None = None
    seconds: float = 0.0


@dataclass
class End:
    """How an episode ended: the simulator's outcome, its metrics and the episode's trace."""

    outcome: dict
    metrics: dict
    trace: dict


class Simulator:
    """One `srgnav sim-serve` process over `scenes`, with the given noise and step budget.
    Use as a context manager, or call `close`."""

    def __init__(self, scenes, srgnav: str | None = None, max_steps: int | None = None, position_noise: float = 0.0,
                 miss_rate: float = 0.0, false_positives: float = 0.0, noise_seed: int = 0, detector: str = "exact"):
        self.binary = srgnav or default_srgnav()
        if not (os.path.isfile(self.binary) and os.access(self.binary, os.X_OK)):
            raise SimulatorError(f"no srgnav executable at {self.binary} (build it with `cargo build --release`, or set --srgnav or $SRGNAV_BIN)")
        args = [self.binary, "sim-serve", "--scenes", *map(str, scenes), "--position-noise", repr(float(position_noise)),
                "--miss-rate", repr(float(miss_rate)), "--false-positives", repr(float(false_positives)), "--noise-seed", str(int(noise_seed)),
                "--detector", str(detector)]
        if max_steps is not None:
            args += ["--max-steps", str(int(max_steps))]
        self._stderr = tempfile.TemporaryFile(mode="w+")  # a file, not a pipe: it can never fill up and block the server
        self.process = subprocess.Popen(args, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self._stderr, text=True, bufsize=1)
        self.closed = False

    def start(self, episode: dict) -> Frame:
        """Puts the robot at the episode's start (it looks around once); the first frame."""
        reply = self._request({"start": episode})
        if "frame" not in reply:
            raise SimulatorError(f"srgnav sim-serve answered a start with {sorted(reply)}, not a frame")
        return self._frame(reply["frame"])

    def command(self, mode, goal, look_around: bool = False, facing: float | None = None) -> Frame | End:
        """Carries out one decision: `mode` a RegionSubgoal mode (int) or its name, `goal`
        [x, y, z] or None, `facing` the goal pose's heading (radians) or None. The next frame
        while the episode runs, its `End` when it is over."""
        name = MODES.get(mode) if isinstance(mode, int) else mode
        if name is None:
            raise SimulatorError(f"mode {mode!r} is not a srgnav_msgs/RegionSubgoal mode")
        command = {"mode": name, "goal": None if goal is None else [float(c) for c in goal], "look_around": bool(look_around),
                   "facing": None if facing is None else float(facing)}
        reply = self._request({"command": command})
        if "frame" in reply:
            return self._frame(reply["frame"])
        if "end" in reply:
            end = reply["end"]
            return End(outcome=end["outcome"], metrics=end["metrics"], trace=end["trace"])
        raise SimulatorError(f"srgnav sim-serve answered with {sorted(reply)}, neither a frame nor an end")

    @staticmethod
    def _frame(f: dict) -> Frame:
        return Frame(position=f["position"], heading=f["heading"], steps=f["steps"],
                     detections=[(d["label"], d["position"]) for d in f["detections"]], map=f["map"], nav=f.get("nav"), seconds=f.get("seconds", 0.0))

    def _request(self, request: dict) -> dict:
        if self.closed:
            raise SimulatorError("srgnav sim-serve stopped: this simulator was closed")
        if self.process.poll() is not None:
            raise self._died()
        try:
            self.process.stdin.write(json.dumps(request) + "\n")
            self.process.stdin.flush()
            line = self.process.stdout.readline()
        except (BrokenPipeError, OSError):
            raise self._died() from None
        if not line:
            raise self._died()
        try:
            reply = json.loads(line)
        except json.JSONDecodeError as e:
            raise SimulatorError(f"srgnav sim-serve answered a line that is not JSON ({e}): {line[:200]!r}") from None
        if "error" in reply:
            raise SimulatorError(f"srgnav sim-serve refused the request: {reply['error']}")
        return reply

    def _died(self) -> SimulatorError:
        try:
            code = self.process.wait(timeout=5)
        except subprocess.TimeoutExpired:
            code = None
        self._stderr.seek(0)
        said = self._stderr.read().strip() or "(nothing on stderr)"
        return SimulatorError(f"srgnav sim-serve ({self.binary}) stopped (exit code {code}): {said}")

    def close(self):
        """Ends the process: its input closed, it exits; killed if it does not within 5 s."""
        if self.closed:
            return
        self.closed = True
        if self.process.poll() is None:
            try:
                self.process.stdin.close()
            except OSError:
                pass
            try:
                self.process.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        for stream in (self.process.stdin, self.process.stdout):
            try:
                stream.close()
            except OSError:
                pass
        self._stderr.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
