//! The in-process evaluator: step accounting, budgets, policies on generated houses, episodes,
//! and bad inputs.

mod common;
use srgnav::decision::{EstimatorParams, RegionEstimator};
use srgnav::evaluation::nav2::NavState;
use srgnav::evaluation::{
    Episode, EvalConfig, EvalError, OBJECTNAV_CATEGORIES, Policy, SimParams, Summary, World, evaluate, make_episodes, read_episodes,
    run_navigator, run_oracle, write_episodes,
};
use srgnav::navigator::{Mode, Navigator, NavigatorParams, NearestChooser};
use srgnav::scene::generator::{HousePriors, LayoutKind, generate_corpus};
use srgnav::scene::{NavGraph, Point, Scene, Waypoint};
use srgnav::srg::Srg;

/// A corridor: w0 (0,0) and w1 (3,0) in the hallway, w2 (6,0) in the kitchen; a sink at
/// (6, 1.5) and a counter at (5, 0.5) in the kitchen, a picture in the hallway.
fn corridor() -> Scene {
    let mut scene = common::scene("corridor", &["hallway", "kitchen"], &[("sink", 1, 0.0), ("counter", 1, 0.0), ("picture", 0, 0.0)]);
    scene.objects[0].position = Point::new(6.0, 1.5, 0.5);
    scene.objects[1].position = Point::new(5.0, 0.5, 0.5);
    scene.objects[2].position = Point::new(1.0, 0.5, 0.5);
    let w = |name: &str, x: f64, region| Waypoint { name: name.into(), position: Point::new(x, 0.0, 0.0), region };
    scene.nav =
        NavGraph { waypoints: vec![w("w0", 0.0, 0), w("w1", 3.0, 0), w("w2", 6.0, 1)], edges: vec![[0, 1], [1, 2]], visible: vec![] };
    scene.validate().unwrap();
    scene
}

fn episode(scene: &Scene, target: &str, heading: f64, shortest: f64) -> Episode {
    Episode {
        scene: scene.name.clone(),
        id: 0,
        start_waypoint: "w0".into(),
        start_heading_deg: heading,
        target: target.into(),
        shortest_distance: shortest,
    }
}

/// One walled room, 8 m by 3 m, its corner at the origin, with one waypoint w0 at (1.02, 1.52):
/// the robot starts at the centre of its cell, (1.05, 1.55). A 0.5 m sink stands at (6.32,
/// 1.55) on the robot's row, a 0.5 m counter at (4.0, 2.6) near the far wall.
fn room() -> Scene {
    let mut scene = common::scene("room", &["kitchen"], &[("sink", 0, 0.0), ("counter", 0, 0.0)]);
    scene.regions[0].bbox = srgnav::scene::Aabb { min: Point::new(0.0, 0.0, 0.0), max: Point::new(8.0, 3.0, 2.5) };
    scene.objects[0].position = Point::new(6.32, 1.55, 0.25);
    scene.objects[1].position = Point::new(4.0, 2.6, 0.25);
    let corners = [[0.0, 0.0], [8.0, 0.0], [8.0, 3.0], [0.0, 3.0]];
    scene.walls = (0..4).map(|i| srgnav::scene::Wall { from: corners[i], to: corners[(i + 1) % 4] }).collect();
    scene.nav = NavGraph {
        waypoints: vec![Waypoint { name: "w0".into(), position: Point::new(1.02, 1.52, 0.0), region: 0 }],
        edges: vec![],
        visible: vec![],
    };
    scene.validate().unwrap();
    scene
}

#[test]
fn the_oracle_walks_the_geodesic_and_counts_every_step() {
    let scene = room();
    let world = World::new(&scene, SimParams::default());
    // along the robot's row to the first cell centre within 1 m of the sink's box (its edge at
    // x = 6.07): 5.15, 0.92 m from it (5.05 is 1.02 m away); 4.1 m from 1.05
    let shortest = world.distance_to_success([1.05, 1.55], "sink");
    assert!((shortest - 4.1).abs() < 1e-5, "{shortest}");
    let run = run_oracle(&world, &episode(&scene, "sink", 0.0, shortest), true).unwrap();
    let o = &run.outcome;
    assert!(o.success && o.paper_success, "{o:?}");
    assert!((o.shortest - 4.1).abs() < 1e-5);
    // facing the sink already: 13 steps of 0.3 m and one of 0.2 m, then the stop
    assert_eq!(o.steps, 14);
    assert_eq!(o.success_step, Some(14));
    assert!((o.travelled - 4.1).abs() < 1e-5, "{}", o.travelled);
    assert!((srgnav::evaluation::metrics::spl(o) - 1.0).abs() < 1e-5);
    let trace = run.trace.unwrap();
    let start = trace.path[0];
    assert!((start[0] - 1.05).abs() < 1e-6 && (start[1] - 1.55).abs() < 1e-6, "starts at its cell's centre: {start:?}");
}

#[test]
fn the_step_budget_ends_an_episode_and_leaves_a_distance_to_success() {
    let scene = room();
    let world = World::new(&scene, SimParams { max_steps: 8, ..SimParams::default() });
    let run = run_oracle(&world, &episode(&scene, "sink", 0.0, 4.1), false).unwrap();
    assert!(!run.outcome.success);
    assert_eq!(run.outcome.ended, Some(srgnav::evaluation::EndReason::Budget));
    assert_eq!(run.outcome.steps, 8);
    // 8 forward steps: 2.4 m walked, 1.7 m left along the geodesic
    assert!((run.outcome.travelled - 2.4).abs() < 1e-9);
    assert!((run.outcome.distance_to_success - 1.7).abs() < 1e-5, "{}", run.outcome.distance_to_success);
}

#[test]
fn the_navigator_finds_a_target_out_of_sight_at_the_start() {
    let mut scene = room();
    // 6.45 m ahead: beyond the 6 m sight range; the counter is in range
    scene.objects[0].position = Point::new(7.5, 1.55, 0.25);
    let world = World::new(&scene, SimParams::default());
    let srg = Srg::from_scenes(&[scene.clone(), common::scene_a()]);
    let estimator = RegionEstimator::new(&srg, EstimatorParams::default()).unwrap();
    let mut nav = Navigator::new("sink", Box::new(estimator), Box::new(NearestChooser), NavigatorParams::default()).unwrap();
    let run = run_navigator(&world, &episode(&scene, "sink", 0.0, 5.2), &mut nav, true).unwrap();
    assert!(run.outcome.success, "{:?}", run.outcome);
    assert!(run.outcome.travelled >= run.outcome.shortest - 1e-9);
    assert!(run.outcome.steps >= 12 + 18, "a look-around and 5.2 m at least");
    assert!(!run.trace.unwrap().subgoals.is_empty());
}

#[test]
fn policies_on_generated_houses_behave_as_their_definitions_say() {
    let priors = HousePriors::builtin();
    let model = common::trained_model(1, 15, 60);
    let test = generate_corpus(&priors, 7_000, 3, (6, 12), LayoutKind::Hub).unwrap();
    let config = EvalConfig::default();
    let episodes: Vec<Episode> = test
        .iter()
        .flat_map(|s| make_episodes(&World::new(s, config.sim.clone()), 20, 3, None, |c| model.object_labels.iter().any(|l| l == c)))
        .collect();
    assert_eq!(episodes.len(), 60);
    let summary = |policy| {
        let results = evaluate(&model, &test, &episodes, policy, &config).unwrap();
        assert_eq!(results.len(), episodes.len());
        Summary::of(results.iter().map(|r| &r.outcome))
    };
    let oracle = summary(Policy::Oracle);
    assert!((oracle.success.mean - 1.0).abs() < 1e-12 && (oracle.spl.mean - 1.0).abs() < 1e-9, "{oracle:?}");
    let random_actions = summary(Policy::RandomActions);
    for policy in [Policy::Srgnav, Policy::Paper, Policy::GroundTruthRegions, Policy::Nearest, Policy::Random, Policy::Frontier] {
        let results = evaluate(&model, &test, &episodes, policy, &config).unwrap();
        let s = Summary::of(results.iter().map(|r| &r.outcome));
        assert!(s.success.mean > 0.5, "{policy:?}: {s:?}");
        assert!(s.spl.mean > random_actions.spl.mean + 0.3, "{policy:?} explores far better than random actions: {s:?}");
        assert_eq!(s, summary(policy), "{policy:?} is deterministic");
        // with exact detections every stop rests on a true instance: the navigator stops only
        // within reach of a box it has seen from close, and each success is such a stop
        for o in results.iter().map(|r| &r.outcome) {
            assert_ne!(o.ended, Some(srgnav::evaluation::EndReason::FalseStop), "{policy:?}: {o:?}");
            assert_eq!(o.success, o.ended == Some(srgnav::evaluation::EndReason::Success), "{policy:?}: {o:?}");
        }
        // what each policy goes to is its definition: regions for the region rules, frontiers
        // alone for frontier exploration and srgnav
        let region_goals: u32 = results.iter().map(|r| r.outcome.goals.regions).sum();
        let chooses_regions = matches!(policy, Policy::Paper | Policy::GroundTruthRegions | Policy::Nearest | Policy::Random);
        assert_eq!(region_goals > 0, chooses_regions, "{policy:?}: {region_goals} region goals");
    }
    // the paper's Random: uniform actions with stop among them ends almost at once, far away
    assert!(random_actions.success.mean < 0.1, "{random_actions:?}");
    assert_eq!(random_actions, summary(Policy::RandomActions), "seeded");
}

#[test]
fn the_models_fitted_verification_is_every_policys_stop_rule() {
    use srgnav::model::{Verification, VerificationFit};
    let priors = HousePriors::builtin();
    let mut model = common::trained_model(1, 4, 60);
    let test = generate_corpus(&priors, 7_000, 1, (6, 8), LayoutKind::Hub).unwrap();
    let config = EvalConfig::default();
    let episodes = make_episodes(&World::new(&test[0], config.sim.clone()), 10, 3, None, |c| model.object_labels.iter().any(|l| l == c));
    let found = |model: &srgnav::model::Model, policy| {
        evaluate(model, &test, &episodes, policy, &config).unwrap().iter().filter(|r| r.outcome.success).count()
    };
    assert!(found(&model, Policy::Frontier) > 0 && found(&model, Policy::Srgnav) > 0);
    // a fit that asks more sightings than an episode can give: no stop anywhere, by any policy
    let never = Verification { min_sightings: 100_000, ..Verification::default() };
    let fit =
        VerificationFit { params: never, candidates: 1, scenes: 1, episodes: 1, detector: "exact".into(), spl: 0.0, false_stops: 0.0 };
    model.verification_fit = Some(fit);
    assert_eq!((found(&model, Policy::Frontier), found(&model, Policy::Srgnav)), (0, 0));
}

#[test]
fn every_navigator_episode_says_why_it_ended_and_which_goals_it_set() {
    use srgnav::evaluation::EndReason;
    let (model, test, config) = (
        common::trained_model(1, 8, 30),
        generate_corpus(&HousePriors::builtin(), 300, 2, (6, 10), LayoutKind::Hub).unwrap(),
        EvalConfig::default(),
    );
    let episodes: Vec<_> = test
        .iter()
        .flat_map(|s| make_episodes(&World::new(s, config.sim.clone()), 10, 3, None, |c| model.object_labels.iter().any(|l| l == c)))
        .collect();
    let frontier = evaluate(&model, &test, &episodes, Policy::Frontier, &config).unwrap();
    for r in &frontier {
        let o = &r.outcome;
        assert_eq!(o.goals.regions, 0, "frontier sets no region goal");
        assert_eq!(o.ended == Some(EndReason::Success), o.success, "{o:?}");
        assert!(o.ended.is_some());
    }
    assert!(frontier.iter().map(|r| r.outcome.goals.frontiers).sum::<u32>() > 0, "frontier explores");
    // every step and metre is booked to exactly one activity
    let paper = evaluate(&model, &test, &episodes, Policy::Paper, &config).unwrap();
    let srgnav = evaluate(&model, &test, &episodes, Policy::Srgnav, &config).unwrap();
    for o in frontier.iter().chain(&paper).chain(&srgnav).map(|r| &r.outcome) {
        assert_eq!(o.effort.steps.iter().sum::<u32>(), o.steps, "{o:?}");
        assert!((o.effort.metres.iter().sum::<f64>() - o.travelled).abs() < 1e-6, "{o:?}");
        assert_eq!(o.effort.metres[3], 0.0, "looking around walks nowhere");
        assert!(o.effort.steps[3] >= 12, "every episode starts with a look-around");
    }
    assert_eq!(frontier.iter().map(|r| r.outcome.effort.steps[0]).sum::<u32>(), 0, "frontier walks to no region");
    assert!(paper.iter().map(|r| r.outcome.effort.steps[0]).sum::<u32>() > 0, "the paper's rule walks to regions");
    assert_eq!(srgnav.iter().map(|r| r.outcome.effort.steps[0]).sum::<u32>(), 0, "srgnav's goals are frontiers");
    assert!(srgnav.iter().map(|r| r.outcome.effort.steps[1]).sum::<u32>() > 0);
}

#[test]
fn episodes_are_seeded_valid_and_round_trip() {
    let scene = &generate_corpus(&HousePriors::builtin(), 11, 1, (8, 8), LayoutKind::Hub).unwrap()[0];
    let world = World::new(scene, SimParams::default());
    let a = make_episodes(&world, 30, 5, None, |_| true);
    assert_eq!(a, make_episodes(&world, 30, 5, None, |_| true));
    assert_ne!(a, make_episodes(&world, 30, 6, None, |_| true));
    for e in &a {
        assert!(OBJECTNAV_CATEGORIES.contains(&e.target.as_str()));
        assert!(scene.instances_of(&e.target).next().is_some());
        assert!(e.shortest_distance > 0.0 && e.shortest_distance.is_finite());
    }
    let only_beds = make_episodes(&world, 5, 5, None, |c| c == "bed");
    assert!(only_beds.iter().all(|e| e.target == "bed"));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("e.jsonl");
    write_episodes(&path, &a).unwrap();
    assert_eq!(read_episodes(&path).unwrap(), a);
}

#[test]
fn bad_inputs_are_refused_with_what_is_wrong() {
    let priors = HousePriors::builtin();
    let houses = generate_corpus(&priors, 1, 4, (6, 8), LayoutKind::Hub).unwrap();
    let model = common::trained_model(1, 4, 60);
    let config = EvalConfig::default();
    let mut e = make_episodes(&World::new(&houses[0], config.sim.clone()), 1, 1, None, |_| true).remove(0);

    let missing = evaluate(&model, &houses[1..], std::slice::from_ref(&e), Policy::Srgnav, &config).unwrap_err();
    assert!(matches!(missing, EvalError::MissingScene { .. }), "{missing}");
    assert!(missing.to_string().contains(&houses[0].name));

    e.target = "unicorn".into();
    let unknown = evaluate(&model, &houses, std::slice::from_ref(&e), Policy::Srgnav, &config).unwrap_err();
    assert!(unknown.to_string().contains("unicorn") && unknown.to_string().contains("does not know"), "{unknown}");

    let mut empty = houses[0].clone();
    empty.nav = NavGraph::default();
    e.target = "bed".into();
    let error = evaluate(&model, &[empty], &[e], Policy::Srgnav, &config).unwrap_err();
    assert!(error.to_string().contains("empty navigation graph"), "{error}");
}

/// The room with w0 shut in a square of walls from `low` to `high`, with a door in its right
/// wall from y `door[0]` to `door[1]` (none when they are equal).
fn room_with_w0_shut_in(low: [f64; 2], high: [f64; 2], door: [f64; 2]) -> Scene {
    let mut scene = room();
    let wall = |from: [f64; 2], to: [f64; 2]| srgnav::scene::Wall { from, to };
    scene.walls.extend([wall(low, [high[0], low[1]]), wall(high, [low[0], high[1]]), wall([low[0], high[1]], low)]);
    scene.walls.extend([wall([high[0], low[1]], [high[0], door[0]]), wall([high[0], door[1]], high)]);
    scene
}

#[test]
fn an_episode_starts_at_the_nearest_place_from_which_the_target_can_be_reached() {
    // a 0.9 m closet around w0 with a door 0.25 m wide, narrower than the robot (0.36 m): it
    // fits inside, but nothing leaves; the nearest cell outside in sight, through the door
    // (0.25 m past the wall at x = 1.5, where the body fits), is within the 1 m a start may move
    let scene = room_with_w0_shut_in([0.6, 1.1], [1.5, 2.0], [1.4, 1.65]);
    let world = World::new(&scene, SimParams::default());
    assert!(world.body.open(world.body.cell_at([1.05, 1.55]).unwrap()), "the robot fits in the closet");
    let waypoint = &scene.nav.waypoints[0];
    let start = world.start_at(waypoint, "sink").expect("a start outside the closet");
    assert!(start[0] > 1.5 && (start[0] - 1.02).hypot(start[1] - 1.52) <= 1.0, "{start:?}");
    assert!(world.distance_to_success(start, "sink").is_finite());
    // without the door, the places outside are out of sight: none may be the start
    let scene = room_with_w0_shut_in([0.6, 1.1], [1.5, 2.0], [1.6, 1.6]);
    let world = World::new(&scene, SimParams::default());
    assert_eq!(world.start_at(&scene.nav.waypoints[0], "sink"), Err(srgnav::evaluation::StartProblem::Unreachable));
    // a 2.4 m closet leaves no reachable place within 1 m: the episode cannot be, and says why
    let scene = room_with_w0_shut_in([0.1, 0.3], [2.5, 2.7], [1.6, 1.6]);
    let world = World::new(&scene, SimParams::default());
    assert_eq!(world.start_at(&scene.nav.waypoints[0], "sink"), Err(srgnav::evaluation::StartProblem::Unreachable));
    let error = srgnav::evaluation::EpisodeSim::start(&world, &episode(&scene, "sink", 0.0, 5.0), false).err().expect("no episode");
    assert!(error.to_string().contains("no `sink` can be reached from waypoint `w0`"), "{error}");
}

/// The corridor with its sink made a 2 m by 1.6 m bed at (6, 2): its box spans y 1.2 to 2.8.
fn corridor_with_a_bed() -> Scene {
    let mut scene = corridor();
    scene.objects[0].category = "bed".into();
    scene.objects[0].position = Point::new(6.0, 2.0, 0.3);
    scene.objects[0].size = [2.0, 1.6, 0.6];
    scene
}

#[test]
fn a_stop_succeeds_within_the_success_distance_of_a_box_edge_and_in_sight() {
    let scene = corridor_with_a_bed();
    let world = World::new(&scene, SimParams::default());
    // 0.9 m and 1.1 m below the box's near edge (y = 1.2), far from its centre
    assert!(world.stop_succeeds([6.0, 0.3], "bed"));
    assert!(!world.stop_succeeds([6.0, 0.1], "bed"));
    // beyond a corner, the distance is to the corner: (7.6, 0.6) is 0.6 m right of x = 7 and
    // 0.6 m below, 0.85 m away
    assert!(world.stop_succeeds([7.6, 0.6], "bed"));
    assert!(!world.stop_succeeds([6.0, 0.3], "sink"), "no sink in the scene any more");
}

fn stop_at_start(scene: &Scene, target: &str) -> srgnav::evaluation::EpisodeOutcome {
    let world = World::new(scene, SimParams::default());
    let mut sim = srgnav::evaluation::EpisodeSim::start(&world, &episode(scene, target, 0.0, 6.25), false).unwrap();
    sim.apply(&srgnav::evaluation::Command { mode: Mode::Reached, goal: None, facing: None, look_around: false });
    assert!(!sim.running());
    sim.finish().outcome
}

#[test]
fn a_stop_far_from_every_true_instance_is_a_false_stop() {
    // a false "sink" the policy believed in: it stops at w0, 6 m from the real one
    let o = stop_at_start(&corridor(), "sink");
    assert!(!o.success && !o.paper_success);
    assert_eq!(o.ended, Some(srgnav::evaluation::EndReason::FalseStop));
    assert_eq!(srgnav::evaluation::metrics::spl(&o), 0.0);
}

#[test]
fn a_target_behind_a_wall_half_a_metre_away_is_no_success_without_a_stop_in_sight() {
    // the sink at (3, 1.0), its box 0.75 m from (3, 0), behind a wall at y = 0.5
    let mut scene = corridor();
    scene.objects[0].position = Point::new(3.0, 1.0, 0.5);
    scene.walls = vec![srgnav::scene::Wall { from: [2.0, 0.5], to: [4.0, 0.5] }];
    let world = World::new(&scene, SimParams::default());
    let mut sim = srgnav::evaluation::EpisodeSim::start(&world, &episode(&scene, "sink", 0.0, 6.25), false).unwrap();
    // walk to (3, 0), past the sink, and stop there
    let to_w1 = srgnav::evaluation::Command { mode: Mode::Frontier, goal: Some([3.0, 0.0, 0.0]), facing: None, look_around: false };
    while sim.frame().nav.is_none_or(|n| n.state == NavState::Active) {
        sim.apply(&to_w1);
        assert!(sim.running(), "passing near it is no success");
    }
    let at = sim.frame().position;
    assert_eq!(sim.frame().nav.map(|n| n.state), Some(NavState::Succeeded));
    assert!((at[0] - 3.0).hypot(at[1]) <= 0.25 + 1e-9, "Nav2's goal tolerance: {at:?}");
    sim.apply(&srgnav::evaluation::Command { mode: Mode::Reached, goal: None, facing: None, look_around: false });
    let o = sim.finish().outcome;
    assert!(o.paper_success, "the paper's rule grants it: within 1 m, through the wall");
    assert!(!o.success, "a stop out of sight of it is false");
    assert_eq!(o.ended, Some(srgnav::evaluation::EndReason::FalseStop));
}

#[test]
fn the_approach_to_a_bed_ends_at_a_viewpoint_within_reach_and_the_stop_there_succeeds() {
    // the room's sink made a 2 m by 1.6 m bed across the middle of the room, at (5, 1.5): its
    // box spans x 4 to 6, y 0.7 to 2.3, leaving 0.7 m on either side
    let mut scene = room();
    scene.objects[0].category = "bed".into();
    scene.objects[0].position = Point::new(5.0, 1.5, 0.3);
    scene.objects[0].size = [2.0, 1.6, 0.6];
    let world = World::new(&scene, SimParams::default());
    let srg = Srg::from_scenes(&[scene.clone(), common::scene_a()]);
    let estimator = RegionEstimator::new(&srg, EstimatorParams::default()).unwrap();
    let mut nav = Navigator::new("bed", Box::new(estimator), Box::new(NearestChooser), NavigatorParams::default()).unwrap();
    let run = run_navigator(&world, &episode(&scene, "bed", 0.0, 2.0), &mut nav, true).unwrap();
    let o = &run.outcome;
    assert!(o.success, "{o:?}");
    assert_eq!(o.ended, Some(srgnav::evaluation::EndReason::Success));
    let trace = run.trace.unwrap();
    // the approach goal: on the robot's side, 0.8 m (the bed's footprint radius) + 0.75 m
    // (the stop's reach) - 0.25 m (Nav2's tolerance) = 1.3 m from the centre, not the centre
    let (goal, _) = trace.subgoals.iter().rev().find(|(_, m)| *m == Mode::Approaching).expect("an approach");
    let from_centre = (goal[0] - 5.0).hypot(goal[1] - 1.5);
    assert!((from_centre - 1.3).abs() < 0.3, "the viewpoint is {from_centre:.2} m from the centre: {goal:?}");
    // it stopped beside the box, outside it by at least the robot's radius and within 1 m
    let end = *trace.path.last().unwrap();
    let edge = scene.objects[0].footprint().distance_to([end[0], end[1]]);
    assert!((0.18..=1.0).contains(&edge), "stopped {edge:.2} m from the box, at {end:?}");
}

#[test]
fn the_shipped_evaluation_plans_parse_and_name_only_known_models() {
    use srgnav::evaluation::report::Plan;
    for file in ["config/evaluation.yaml", "config/evaluation_generated.yaml"] {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(file);
        let plan: Plan = serde_yaml_ng::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap_or_else(|e| panic!("{file}: {e}"));
        let named = plan.splits.iter().flat_map(|s| &s.models).chain(plan.home_regions.iter().flat_map(|h| &h.models));
        for model in named {
            assert!(plan.models.contains_key(model), "{file} names model `{model}` it does not list");
        }
    }
}
