"""The mock world's client of `srgnav sim-serve` (srgnav_sim.world.Simulator) against the real
release binary, without ROS."""
import json
import math

import pytest

from conftest import SRGNAV
from srgnav_sim import world as w


def episodes(house):
    return w.load_episodes(house.episodes, w.scene_name(house.scene))


def simulator(house, **noise):
    return w.Simulator([house.scene], srgnav=str(SRGNAV), **noise)


def targets(house, category):
    scene = json.loads(house.scene.read_text())
    return [o["position"] for o in scene["objects"] if o["category"] == category]


def test_an_episode_runs_to_its_end_with_the_outcome_metrics_and_trace(test_house):
    # the episode with the longest way to go, so that heading for its target takes several
    # commands; the target's centre as the goal, as no policy would (the planner takes a goal in
    # an obstacle to the nearest open cell within 0.5 m, which may not be in reach)
    episode = max(episodes(test_house), key=lambda e: e["shortest_distance"])
    goal = min(targets(test_house, episode["target"]), key=lambda t: math.dist(t, [0.0, 0.0, 0.0]))
    with simulator(test_house) as sim:
        frame, steps, states = sim.start(episode), [], []
        # head for it until Nav2 is done with the goal: its feedback while it runs, then its end
        for _ in range(400):
            reply = sim.command("approaching", goal, False)
            assert isinstance(reply, w.Frame), "approaching never ends an episode: only a stop does"
            steps.append(reply.steps)
            states.append(reply.nav["state"])
            if states[-1] != "active":
                break
        else:
            pytest.fail("Nav2 never ended the approach")
        # the stop there is scored: a success only within 1 m of a true instance, in sight
        reply = sim.command("reached", None, False)
        assert isinstance(reply, w.End)
    assert frame.steps == 12, "the episode starts with a look around"
    assert steps == sorted(steps) and steps[-1] > 12 and len(steps) > 2
    assert set(states[:-1]) == {"active"} and states[-1] in ("succeeded", "no_plan", "no_progress"), states
    outcome, metrics = reply.outcome, reply.metrics
    assert outcome["shortest"] == episode["shortest_distance"] and outcome["steps"] >= steps[-1]
    assert outcome["ended"] == ("success" if outcome["success"] else "false_stop"), outcome
    if outcome["success"]:
        assert outcome["distance_to_success"] == 0.0 and metrics["success"] == 1.0 and 0.0 < metrics["spl"] <= 1.0
    else:
        assert outcome["distance_to_success"] > 0.0 and metrics["success"] == 0.0 and metrics["spl"] == 0.0
    assert metrics["dts"] == outcome["distance_to_success"]
    assert outcome["goals"]["targets"] == 1
    trace = reply.trace
    assert len(trace["path"]) > 1 and trace["subgoals"] == [[goal, "approaching"]]
    assert len(trace["map"]["data"]) == trace["map"]["width"] * trace["map"]["height"]


def test_the_first_frame_has_the_map_and_an_unchanged_map_is_not_sent_again(test_house):
    with simulator(test_house) as sim:
        frame = sim.start(episodes(test_house)[0])
        grid = frame.map
        assert grid is not None and grid["width"] > 0 and grid["height"] > 0
        assert len(grid["data"]) == grid["width"] * grid["height"]
        assert set(grid["data"]) <= {-1, 0, 100} and {-1, 0} <= set(grid["data"]), "the look-around mapped some free space, not all"
        assert frame.detections and all(isinstance(label, str) and len(p) == 3 for label, p in frame.detections)
        # a region goal where the robot already stands: nothing to walk, looked around already
        again = sim.command(w.MODES[0], frame.position, False)
        assert isinstance(again, w.Frame) and again.map is None and again.position == frame.position
        # a new episode starts with its map again
        assert sim.start(episodes(test_house)[1]).map is not None


def test_a_bad_request_gets_an_error_naming_the_problem_and_the_session_goes_on(test_house, tmp_path):
    episode = episodes(test_house)[0]
    with simulator(test_house) as sim:
        with pytest.raises(w.SimulatorError, match="no episode started"):
            sim.command("searching", None, False)
        with pytest.raises(w.SimulatorError, match="scene `elsewhere`, which is not served"):
            sim.start(dict(episode, scene="elsewhere"))
        with pytest.raises(w.SimulatorError, match="no waypoint `nowhere`"):
            sim.start(dict(episode, start_waypoint="nowhere"))
        with pytest.raises(w.SimulatorError, match="not a srgnav_msgs/RegionSubgoal mode"):
            sim.command(42, None, False)
        assert sim.start(episode).steps == 12, "still serving"


def test_a_missing_scene_file_or_executable_is_a_clear_error(test_house, tmp_path):
    missing = tmp_path / "missing_scene.json"
    with pytest.raises(w.SimulatorError, match=r"missing_scene\.json.*No such file") as e:
        with w.Simulator([missing], srgnav=str(SRGNAV)) as sim:
            sim.start(episodes(test_house)[0])
    assert "exit code 1" in str(e.value)
    with pytest.raises(w.SimulatorError, match="no srgnav executable at"):
        w.Simulator([test_house.scene], srgnav=str(tmp_path / "srgnav"))
    with pytest.raises(w.WorldFileError, match="missing_scene.json"):
        w.scene_name(missing)


def test_the_noise_options_reach_the_simulator_and_are_seeded(test_house):
    episode = episodes(test_house)[0]

    def first(**noise):
        with simulator(test_house, **noise) as sim:
            return sim.start(episode)

    clean = first()
    assert first(miss_rate=1.0).detections == []
    noisy = dict(position_noise=0.3, false_positives=2.0, noise_seed=4)
    assert first(**noisy).detections == first(**noisy).detections != clean.detections
    assert first(**dict(noisy, noise_seed=5)).detections != first(**noisy).detections


def test_closing_ends_the_process(test_house):
    sim = simulator(test_house)
    sim.start(episodes(test_house)[0])
    sim.close()
    assert sim.process.returncode == 0
    with pytest.raises(w.SimulatorError, match="stopped"):
        sim.start(episodes(test_house)[0])


def test_the_node_relays_a_goal_only_for_the_modes_that_walk_to_one():
    from srgnav_msgs.msg import RegionSubgoal
    from srgnav_sim.node import command_of

    msg = RegionSubgoal(mode=RegionSubgoal.FRONTIER, look_around=True)
    msg.goal.pose.position.x, msg.goal.pose.position.y = 1.5, -2.0
    # facing +y: a quarter turn about z
    msg.goal.pose.orientation.z, msg.goal.pose.orientation.w = math.sin(math.pi / 4), math.cos(math.pi / 4)
    mode, goal, look_around, facing = command_of(msg)
    assert (mode, goal, look_around) == (RegionSubgoal.FRONTIER, [1.5, -2.0, 0.0], True) and abs(facing - math.pi / 2) < 1e-12
    msg.mode = RegionSubgoal.EXHAUSTED
    assert command_of(msg) == (RegionSubgoal.EXHAUSTED, None, True, None)
    assert w.MODES[RegionSubgoal.IDLE] == "searching" and w.MODES[RegionSubgoal.GAVE_UP] == "gave_up"


def test_resuming_drops_a_results_line_cut_short_and_refuses_a_damaged_one(tmp_path):
    from srgnav_sim.node import done_episodes

    results = tmp_path / "results.jsonl"
    results.write_text('{"scene": "h", "episode": 0}\n{"scene": "h", "episode": 1}\n{"scene": "h", "epi')
    assert done_episodes(results) == {("h", 0), ("h", 1)}
    assert results.read_text().count("\n") == 2 and "epi\"" not in results.read_text()
    results.write_text('{"scene": "h", "episode": 0}\nnot json\n{"scene": "h", "episode": 2}\n')
    with pytest.raises(w.WorldFileError, match="line 2"):
        done_episodes(results)
