"""The mock world's --stack over real DDS: srgnav_node driven the way a ROS 2 Jazzy robot stack
drives it (a FindObject goal per episode, the pose as tf, vision_msgs detections in the camera's
optical frame, Nav2's NavigateToPose served by the world), still in lockstep with srgnav's one
simulator, so that without noise the outcomes are the in-process evaluator's, field for field:
what the stack adds (transforms, class ids, an action instead of a topic) must change nothing of
the decisions but the last bits of the positions."""
import json

import pytest

from conftest import MODEL, House, read_results, srgnav, start_stack_node, start_world, stop
from test_episodes import assert_identical, finish


@pytest.fixture
def stack_node(domain):
    process = start_stack_node(domain)
    yield process
    stop(process)


def some_episodes(house, folder, keep):
    """A house of the same scene with only the episodes `keep(in-process result)` selects, and
    their in-process results: a run over the stack that stays short."""
    folder.mkdir()
    trimmed = House(folder, house.scene)
    chosen = [r for r in read_results(house.in_process) if keep(r)]
    ids = {r["episode"] for r in chosen}
    episodes = [line for line in house.episodes.read_text().splitlines() if line.strip() and json.loads(line)["id"] in ids]
    trimmed.episodes.write_text("".join(line + "\n" for line in episodes))
    trimmed.in_process.write_text("".join(json.dumps(r) + "\n" for r in chosen))
    return trimmed


def first_episodes(house, folder, count):
    return some_episodes(house, folder, lambda r: r["episode"] < count)


def test_an_episode_runs_over_the_jazzy_stack_and_agrees_with_in_process(domain, stack_node, test_house, tmp_path):
    house = first_episodes(test_house, tmp_path / "house", 3)
    results = tmp_path / "stack.jsonl"
    err = finish(start_world(domain, house, results, "--stack"))
    over_ros = read_results(results)
    assert len(over_ros) == 3 and "episode 3/3" in err
    assert_identical(over_ros, read_results(house.in_process))
    # the model's fitted verification, or the navigator's defaults without one
    fit = json.loads(MODEL.read_text())["model"].get("verification")
    rule = fit["params"] if fit else {"min_sightings": 2, "min_viewpoints": 1}
    for r in over_ros:
        find, success = r["find_object"], r["outcome"]["success"]
        # The goal answered "found" exactly when the node declared REACHED (its stop); a
        # success is a stop at a true instance, so every success was declared, and a declared
        # stop elsewhere is the simulator's false stop. Any other end leaves the goal running,
        # and the world cancels it.
        declared = find["last_mode"] == "reached"
        assert (find["status"] == "succeeded" and find["found"] is True) == declared, (success, find)
        assert declared or not success, (success, find)
        if declared:  # the stop rests on the model's verification (the node's counts are at 0)
            assert find["sightings"] >= rule["min_sightings"] and find["viewpoints"] >= rule["min_viewpoints"], (rule, find)
            assert find["confidence_sum"] > 0, find
        else:
            assert find["status"] in ("canceled", "aborted") and find["found"] is False, (success, find)
        assert r["nav2"]["goals"] > 0, f"episode {r['episode']}: no NavigateToPose goal reached the world"
        assert r["nav2"]["lagging"] == 0, f"episode {r['episode']}: frames whose goal never reached Nav2: {r['nav2']}"
        # every answer of the simulator's Nav2 went to the goal it was about, and the node took it up
        assert r["nav2"]["unmatched"] == 0 and r["nav2"]["unheard"] == 0, r["nav2"]
    assert stack_node.poll() is None


def test_with_a_detector_that_errs_the_stack_still_agrees_with_in_process(domain, stack_node, test_house, tmp_path):
    # the typical detector: misses, noise growing with range, confusions and hallucinations,
    # all drawn by the one simulator, so that over the stack the episodes are the same ones
    house = first_episodes(test_house, tmp_path / "house", 3)
    in_process = tmp_path / "typical_in_process.jsonl"
    srgnav("run-episodes", "--model", MODEL, "--scenes", house.scene, "--episodes", house.episodes, "--detector", "typical",
           "-o", in_process)
    results = tmp_path / "typical.jsonl"
    finish(start_world(domain, house, results, "--stack", "--detector", "typical"))
    over_ros = read_results(results)
    assert len(over_ros) == 3
    assert_identical(over_ros, read_results(in_process))


def test_label_info_resolves_numeric_class_ids(domain, stack_node, test_house, tmp_path):
    house = first_episodes(test_house, tmp_path / "house", 2)
    results = tmp_path / "numbers.jsonl"
    finish(start_world(domain, house, results, "--stack", "--class-ids", "numbers", "--quiet"))
    assert_identical(read_results(results), read_results(house.in_process))
    assert stack_node.poll() is None


def test_nav2_rejecting_a_goal_leads_to_the_next_goal(domain, stack_node, test_house, tmp_path):
    # an episode that goes to frontiers in process: after the refusal there are other goals to go to
    first = next(r for r in read_results(test_house.in_process) if r["outcome"]["goals"]["frontiers"] >= 2)
    house = some_episodes(test_house, tmp_path / "house", lambda r: r["episode"] == first["episode"])
    results, traces = tmp_path / "rejected.jsonl", tmp_path / "traces"
    finish(start_world(domain, house, results, "--stack", "--nav2-reject-first", 1, "--trace-dir", traces, "--quiet"))
    [r] = read_results(results)  # the episode completed, whatever its outcome
    assert r["nav2"]["rejected"] == 1 and r["nav2"]["goals"] >= 2, r["nav2"]
    goals = json.loads((traces / f"episode_{first['episode']}.json").read_text())["nav2_goals"]
    assert not goals[0]["accepted"] and all(g["accepted"] for g in goals[1:])
    assert any(g["position"] != goals[0]["position"] for g in goals[1:]), f"only the refused goal was sent again: {goals}"
    assert stack_node.poll() is None


def test_an_episode_cut_short_by_the_budget_cancels_its_find_object_goal(domain, stack_node, test_house, tmp_path):
    # the world's budget (30 steps) ends an episode that takes longer in process, while the
    # node's (350) still runs: the world cancels the goal and records how it ended
    long = next(r for r in read_results(test_house.in_process) if r["outcome"]["steps"] >= 50)
    house = some_episodes(test_house, tmp_path / "house", lambda r: r["episode"] == long["episode"])
    results = tmp_path / "budget.jsonl"
    finish(start_world(domain, house, results, "--stack", "--max-steps", 30, "--quiet"))
    [r] = read_results(results)
    assert not r["outcome"]["success"]
    assert r["find_object"]["status"] == "canceled" and r["find_object"]["found"] is False, r["find_object"]
    assert stack_node.poll() is None
