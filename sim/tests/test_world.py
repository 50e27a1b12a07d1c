"""The mock world's logic without ROS, on a world file exported by srgnav."""
import json
import math

import pytest

from srgnav_sim import world as w


def load(test_house):
    return w.World.load(test_house.world)


def first_episode(test_house):
    return w.load_episodes(test_house.episodes, load(test_house).scene)[0]


def test_a_world_file_of_another_kind_or_version_is_refused_by_name(test_house, tmp_path):
    data = json.loads(test_house.world.read_text())
    for change, expected in [({"format": "srgnav-scene"}, "format is 'srgnav-scene'"), ({"version": 9}, "version is 9")]:
        bad = tmp_path / "bad.json"
        bad.write_text(json.dumps({**data, **change}))
        with pytest.raises(w.WorldFileError, match=expected) as e:
            w.World.load(bad)
        assert "bad.json" in str(e.value)
    del data["next_hop"]
    with pytest.raises(w.WorldFileError, match="next_hop"):
        w.World(data)
    with pytest.raises(w.WorldFileError, match="missing.json"):
        w.World.load(tmp_path / "missing.json")


def test_walking_an_edge_costs_its_forward_steps_and_the_turn_towards_it(test_house):
    world = load(test_house)
    robot = w.Robot(world, first_episode(test_house))
    start = robot.at
    to = world.next_hop[start][next(b for b in range(len(world.waypoints)) if world.next_hop[start][b] is not None)]
    length = world.dist(start, to)
    a, b = world.waypoints[start]["position"], world.waypoints[to]["position"]
    turn = abs(w.wrap(math.atan2(b[1] - a[1], b[0] - a[0]) - robot.heading))
    robot.walk_edge(to)
    assert robot.at == to and robot.position == b
    assert robot.steps == math.ceil(length / 0.3 - 1e-9) + math.ceil(turn / math.radians(30) - 1e-9)
    assert robot.travelled == pytest.approx(length)
    steps = robot.steps
    robot.look_around()
    assert robot.steps == steps + 12 and robot.looked[to]


def test_the_detector_sees_only_the_field_of_view_and_its_noise_is_seeded(test_house):
    world = load(test_house)
    episode = first_episode(test_house)
    robot = w.Robot(world, episode)
    all_round, ahead = robot.look_around(), robot.view()
    assert len(ahead) <= len(all_round) and set(map(str, ahead)) <= set(map(str, all_round))
    noisy = lambda: w.Robot(world, episode, w.Detector(position_noise=0.2, miss_rate=0.3, false_positives=2.0, seed=4)).look_around()
    assert noisy() == noisy()
    assert w.Robot(world, episode, w.Detector(miss_rate=1.0)).look_around() == []


def test_metrics_as_defined_on_a_hand_computed_episode():
    failed = {"success": False, "shortest": 4.0, "travelled": 10.0, "distance_to_success": 1.0, "steps": 350, "success_step": None}
    assert w.metrics(failed) == {"success": 0.0, "spl": 0.0, "soft_spl": pytest.approx(0.75 * 0.4), "dts": 1.0}
    found = {**failed, "success": True, "distance_to_success": 0.0, "travelled": 5.0}
    assert w.metrics(found) == {"success": 1.0, "spl": pytest.approx(0.8), "soft_spl": pytest.approx(0.8), "dts": 0.0}


def test_an_episode_driven_straight_at_the_target_succeeds(test_house):
    world = load(test_house)
    episode = first_episode(test_house)
    robot = w.Robot(world, episode)
    target = min(robot.targets, key=lambda t: w.planar(t, robot.position))
    outcome = w.run_episode(robot, lambda robot, detections: w.Subgoal(w.APPROACHING, target))
    assert outcome["success"] and outcome["distance_to_success"] == 0.0
    assert 0 < outcome["steps"] < world.sim["max_steps"] and outcome["success_step"] == outcome["steps"]


def test_a_navigator_that_stops_answering_ends_the_episode_unsuccessfully(test_house):
    robot = w.Robot(load(test_house), first_episode(test_house))
    outcome = w.run_episode(robot, lambda robot, detections: None)
    assert not outcome["success"] and outcome["distance_to_success"] > 0


def test_resuming_drops_a_results_line_cut_short_and_refuses_a_damaged_one(tmp_path):
    from srgnav_sim.node import done_episodes

    results = tmp_path / "results.jsonl"
    results.write_text('{"scene": "h", "episode": 0}\n{"scene": "h", "episode": 1}\n{"scene": "h", "epi')
    assert done_episodes(results) == {("h", 0), ("h", 1)}
    assert results.read_text().count("\n") == 2 and "epi\"" not in results.read_text()
    results.write_text('{"scene": "h", "episode": 0}\nnot json\n{"scene": "h", "episode": 2}\n')
    with pytest.raises(w.WorldFileError, match="line 2"):
        done_episodes(results)
