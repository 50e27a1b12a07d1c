"""The mock world's logic, free of ROS: a robot on the navigation graph of a world file written
by `srgnav export-world`, moved and sensing exactly as srgnav's in-process simulator does
(src/evaluation/simulator.rs), so that runs over ROS and in process can be compared.

Every piece of geometry (line of sight, geodesics, distances to success) comes precomputed in the
world file; this module only walks, turns, counts steps and filters what is in view."""
from __future__ import annotations

import json
import math
import random
from dataclasses import dataclass, field

WORLD_FORMAT = "srgnav-world"
WORLD_VERSION = 2
TAU = 2.0 * math.pi


class WorldFileError(ValueError):
    """A world, episodes or trace file that cannot be used: names the file and the problem."""


def planar(a, b) -> float:
    return math.hypot(a[0] - b[0], a[1] - b[1])


def wrap(angle: float) -> float:
    """An angle in [-pi, pi)."""
    return (angle + TAU / 2.0) % TAU - TAU / 2.0


class World:
    """A world file, checked on load."""

    def __init__(self, data: dict, source: str = "world"):
        if data.get("format") != WORLD_FORMAT:
            raise WorldFileError(f"{source}: format is {data.get('format')!r}, expected {WORLD_FORMAT!r} (from `srgnav export-world`)")
        if data.get("version") != WORLD_VERSION:
            raise WorldFileError(f"{source}: version is {data.get('version')!r}, this mock world reads version {WORLD_VERSION}")
        try:
            self.scene = data["scene"]
            self.sim = data["sim"]
            self.waypoints = data["waypoints"]
            self.objects = data["objects"]
            self.visible_from = data["visible_from"]
            self.distance = data["distance"]
            self.next_hop = data["next_hop"]
            self.to_success = data["to_success"]
        except KeyError as missing:
            raise WorldFileError(f"{source}: field {missing} is missing") from None
        wanted = ("forward_step", "turn_step_deg", "sight_range", "field_of_view_deg", "success_distance", "approach_standoff", "max_steps")
        missing = [k for k in wanted if k not in self.sim]
        if missing:
            raise WorldFileError(f"{source}: sim lacks {', '.join(missing)}")
        n = len(self.waypoints)
        if n == 0 or any(len(table) != n for table in (self.visible_from, self.distance, self.next_hop)):
            raise WorldFileError(f"{source}: the waypoint tables do not all have {n} rows")
        self.categories = sorted({o["category"] for o in self.objects})

    @classmethod
    def load(cls, path) -> "World":
        try:
            with open(path) as f:
                data = json.load(f)
        except (OSError, json.JSONDecodeError) as e:
            raise WorldFileError(f"world {path}: {e}") from None
        return cls(data, f"world {path}")

    def waypoint_named(self, name: str) -> int:
        for i, w in enumerate(self.waypoints):
            if w["name"] == name:
                return i
        raise WorldFileError(f"scene {self.scene!r} has no waypoint {name!r}")

    def dist(self, a: int, b: int) -> float:
        d = self.distance[a][b]
        return math.inf if d is None else d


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
class Detector:
    """What the detector gets wrong, seeded: Gaussian position noise (metres, per horizontal
    axis), a chance of missing each object, and a mean number of false detections per frame
    (random classes of this world, at random places in sight range)."""

    position_noise: float = 0.0
    miss_rate: float = 0.0
    false_positives: float = 0.0
    seed: int = 0
    rng: random.Random = field(init=False)

    def __post_init__(self):
        if not (self.position_noise >= 0.0 and 0.0 <= self.miss_rate <= 1.0 and self.false_positives >= 0.0):
            raise ValueError("position noise and false positives must be >= 0, the miss rate in [0, 1]")
        self.rng = random.Random(self.seed)

    def corrupt(self, seen: list[tuple[str, list[float]]], robot, world: World) -> list[tuple[str, list[float]]]:
        out = []
        for label, p in seen:
            if self.miss_rate and self.rng.random() < self.miss_rate:
                continue
            if self.position_noise:
                p = [p[0] + self.rng.gauss(0.0, self.position_noise), p[1] + self.rng.gauss(0.0, self.position_noise), p[2]]
            out.append((label, p))
        for _ in range(self._poisson(self.false_positives)):
            r = world.sim["sight_range"] * math.sqrt(self.rng.random())
            a = self.rng.uniform(0.0, TAU)
            out.append((self.rng.choice(world.categories), [robot[0] + r * math.cos(a), robot[1] + r * math.sin(a), 0.5]))
        return out

    def _poisson(self, mean: float) -> int:
        if mean <= 0.0:
            return 0
        k, p, limit = 0, self.rng.random(), math.exp(-mean)
        while p > limit:
            k += 1
            p *= self.rng.random()
        return k


class Robot:
    """One episode's robot: stands on waypoints, walks the straight edges between them in
    forward steps, turns in turn steps, and leaves the graph only for the last straight leg to
    a seen target, as in the in-process simulator."""

    def __init__(self, world: World, episode: dict, detector: Detector | None = None):
        self.world = world
        self.sim = world.sim
        self.episode = episode
        self.detector = detector or Detector()
        self.at = world.waypoint_named(episode["start_waypoint"])
        self.position = list(world.waypoints[self.at]["position"])
        self.heading = math.radians(episode["start_heading_deg"])
        self.targets = [o["position"] for o in world.objects if o["category"] == episode["target"]]
        if not self.targets:
            raise WorldFileError(f"episode {episode['id']}: scene {world.scene!r} has no {episode['target']!r}")
        n = len(world.waypoints)
        self.steps = 0
        self.travelled = 0.0
        self.on_leg = False
        self.success_step = None
        self.looked = [False] * n
        self.visited = [False] * n
        self.visited[self.at] = True
        self.path = [list(self.position)]
        self.subgoals: list[list[float]] = []
        self._check_success()

    def running(self) -> bool:
        return self.success_step is None and self.steps < self.sim["max_steps"]

    def _check_success(self):
        reach = self.sim["success_distance"] + 1e-6  # walks stop at exactly the success distance
        if self.success_step is None and any(planar(t, self.position) <= reach for t in self.targets):
            self.success_step = self.steps

    def _spend(self, steps: int):
        self.steps = min(self.steps + steps, self.sim["max_steps"])

    def turn_to(self, heading: float):
        delta = wrap(heading - self.heading)
        self._spend(max(0, math.ceil(abs(delta) / math.radians(self.sim["turn_step_deg"]) - 1e-9)))
        self.heading = heading

    def forward_to(self, point, stop_within: float) -> bool:
        """Straight towards `point` in forward steps, until within `stop_within` of it, successful
        or out of steps; whether it got there."""
        dx, dy = point[0] - self.position[0], point[1] - self.position[1]
        if math.hypot(dx, dy) > stop_within:
            self.turn_to(math.atan2(dy, dx))
        while True:
            remaining = planar(point, self.position) - stop_within
            if remaining <= 1e-9:
                return True
            if not self.running():
                return False
            step = min(remaining, self.sim["forward_step"])
            length = planar(point, self.position)
            for axis in range(3):
                self.position[axis] += (point[axis] - self.position[axis]) * step / length
            self.steps += 1
            self.travelled += step
            self.path.append(list(self.position))
            self._check_success()

    def walk_edge(self, to: int):
        point = list(self.world.waypoints[to]["position"])
        if self.forward_to(point, 0.0):
            self.at, self.position = to, point
            self.visited[to] = True

    def look_around(self):
        """A full turn on the spot: everything in sight all round."""
        self._spend(round(360.0 / self.sim["turn_step_deg"]))
        self.looked[self.at] = True
        return self._detect(lambda p: True)

    def view(self):
        """What is in the field of view from here now."""
        half = math.radians(self.sim["field_of_view_deg"]) / 2.0
        x, y = self.position[0], self.position[1]
        return self._detect(lambda p: abs(wrap(math.atan2(p[1] - y, p[0] - x) - self.heading)) <= half)

    def _detect(self, in_view):
        if self.on_leg:
            return []
        objects = self.world.objects
        seen = [(objects[i]["category"], list(objects[i]["position"])) for i in self.world.visible_from[self.at] if in_view(objects[i]["position"])]
        return self.detector.corrupt(seen, self.position, self.world)

    # where to walk for a goal

    def approach_waypoint(self, goal, tolerance: float) -> int:
        """A reachable waypoint that sees the object at `goal`, nearest along the graph plus the
        straight leg; the waypoint nearest the goal when none sees it."""
        world, objects = self.world, self.world.objects
        best, best_cost = None, math.inf
        for w in range(len(world.waypoints)):
            d = world.dist(self.at, w)
            if not math.isfinite(d) or not any(planar(objects[o]["position"], goal) < tolerance for o in world.visible_from[w]):
                continue
            cost = d + planar(world.waypoints[w]["position"], goal)
            if cost < best_cost:
                best, best_cost = w, cost
        return self.nearest_waypoint(goal) if best is None else best

    def nearest_waypoint(self, goal) -> int:
        """The reachable waypoint nearest the goal (nearer along the graph on ties)."""
        world = self.world
        reachable = [w for w in range(len(world.waypoints)) if math.isfinite(world.dist(self.at, w))]
        if not reachable:
            return self.at
        return min(reachable, key=lambda w: (planar(world.waypoints[w]["position"], goal), world.dist(self.at, w)))

    def nearest_unvisited(self):
        world = self.world
        options = [w for w in range(len(world.waypoints)) if not self.visited[w] and math.isfinite(world.dist(self.at, w))]
        return min(options, key=lambda w: world.dist(self.at, w)) if options else None

    def next_hop(self, destination: int):
        return self.world.next_hop[self.at][destination]

    # the outcome

    def outcome(self) -> dict:
        if self.success_step is not None:
            dts = 0.0
        else:
            back = planar(self.position, self.world.waypoints[self.at]["position"])
            from_here = self.world.to_success[self.episode["target"]][self.at]
            via_graph = back + (math.inf if from_here is None else from_here)
            reach = self.sim["success_distance"]
            direct = min(max(0.0, planar(t, self.position) - reach) for t in self.targets)
            dts = min(via_graph, direct) if self.on_leg else via_graph
        return {
            "success": self.success_step is not None,
            "shortest": self.episode["shortest_distance"],
            "travelled": self.travelled,
            "distance_to_success": dts,
            "steps": self.steps,
            "success_step": self.success_step,
        }


def metrics(outcome: dict) -> dict:
    """Success, SPL, SoftSPL and DTS of one episode (as src/evaluation/metrics.rs defines them)."""
    shortest, travelled, dts = outcome["shortest"], outcome["travelled"], outcome["distance_to_success"]
    efficiency = shortest / max(travelled, shortest) if shortest > 0 else 1.0
    success = 1.0 if outcome["success"] else 0.0
    progress = max(0.0, 1.0 - dts / shortest) if shortest > 0 else 1.0
    return {"success": success, "spl": success * efficiency, "soft_spl": progress * efficiency, "dts": dts}


@dataclass
class Subgoal:
    """What the navigator decided on a frame (srgnav_msgs/RegionSubgoal, reduced)."""

    mode: int
    goal: list[float]
    look_around: bool = False


EXPLORING, SEARCHING, APPROACHING, REACHED, GAVE_UP, IDLE = range(6)


def run_episode(robot: Robot, decide, patience: int = 200) -> dict:
    """Runs one episode: `decide(robot, detections)` sends the robot's pose and the frame of
    detections to the navigator and returns its `Subgoal` (None when it did not answer). The
    robot then moves as srgnav's in-process simulator moves it. A robot that stands still for
    `patience` decisions in a row (the navigator gives up on an unreachable goal after its
    `stall_decisions`) ends the episode. Returns the outcome."""
    detections = robot.look_around()
    last_goal, still = None, 0
    tolerance = max(1e-6, 3.0 * robot.detector.position_noise)
    while robot.running():
        before = (robot.at, robot.steps)
        subgoal = decide(robot, detections)
        detections = []
        if subgoal is None:
            break
        if subgoal.mode in (EXPLORING, APPROACHING) and subgoal.goal != last_goal:
            robot.subgoals.append(list(subgoal.goal))
        last_goal = subgoal.goal if subgoal.mode in (EXPLORING, APPROACHING) else None
        if subgoal.look_around and not robot.looked[robot.at]:
            detections = robot.look_around()
            continue
        if subgoal.mode in (REACHED, GAVE_UP):
            break
        if subgoal.mode == APPROACHING:
            destination = robot.approach_waypoint(subgoal.goal, tolerance)
            if destination == robot.at:
                robot.on_leg = True
                robot.forward_to(subgoal.goal, robot.sim["approach_standoff"])
                if robot.success_step is None:
                    break  # the leg ended out of reach of success: nothing more to do
                continue
        elif subgoal.mode == EXPLORING:
            destination = robot.nearest_waypoint(subgoal.goal)
        else:
            if not robot.looked[robot.at]:
                detections = robot.look_around()
                continue
            destination = robot.nearest_unvisited()
            if destination is None:
                break
        hop = robot.next_hop(destination) if destination != robot.at else None
        if hop is None:
            # as close as the graph allows: look, and wait for the navigator to choose again
            if not robot.looked[robot.at]:
                detections = robot.look_around()
        else:
            robot.walk_edge(hop)
            if robot.at == hop:
                detections = robot.view()
        still = still + 1 if (robot.at, robot.steps) == before else 0
        if still >= patience:
            break
    return robot.outcome()
