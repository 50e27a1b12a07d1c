//! The navigator core on hand-made observations.

mod common;
use srgnav::decision::{Detection, EstimatorParams, RegionEstimator, Smoothing};
use srgnav::navigator::{EstimationScope, Mode, Navigator, NavigatorParams, NearestChooser, Observation, UtilityChooser};
use srgnav::srg::Srg;

fn estimator() -> RegionEstimator {
    let srg = Srg::from_scenes(&[common::scene_a(), common::scene_b()]);
    RegionEstimator::new(&srg, EstimatorParams { max_distance: 2.0, smoothing: Smoothing::Additive(0.5), ..Default::default() }).unwrap()
}

fn navigator(target: &str) -> Navigator {
    Navigator::new(target, Box::new(estimator()), Box::new(NearestChooser), NavigatorParams::default()).unwrap()
}

fn seen(label: &str, x: f64, y: f64) -> Detection {
    Detection { label: label.into(), position: [x, y, 0.0], confidence: None }
}

fn at(position: [f64; 3], detections: &[Detection], steps: u32) -> Observation<'_> {
    // a step a second
    Observation { position, detections, steps, seconds: f64::from(steps), map: None }
}

#[test]
fn goes_to_a_visible_region_and_explores_it_on_arrival() {
    let mut nav = navigator("sink");
    let frame = [seen("bed", 10.0, 0.0), seen("chair", 10.5, 0.5)];
    let d = nav.decide(&at([0.0; 3], &frame, 0));
    assert_eq!(d.mode, Mode::Exploring);
    assert_eq!(d.region.as_deref(), Some("bedroom"));
    assert_eq!(d.goal, Some([10.25, 0.25, 0.0]));
    assert!(!d.look_around);
    // halfway there the goal holds
    assert_eq!(nav.decide(&at([5.0, 0.0, 0.0], &[], 20)).goal, Some([10.25, 0.25, 0.0]));
    // arrived: explored, look around, nothing else left
    let d = nav.decide(&at([10.0, 0.0, 0.0], &[], 40));
    assert!(d.look_around);
    assert_eq!(d.mode, Mode::Searching);
    assert_eq!(nav.explored().len(), 1);
}

#[test]
fn approaches_the_target_once_seen_and_stops_only_on_a_confirmed_sighting_in_reach() {
    let mut nav = navigator("sink");
    let d = nav.decide(&at([0.0; 3], &[seen("bed", 10.0, 0.0), seen("sink", 4.0, 0.0)], 0));
    assert_eq!(d.mode, Mode::Approaching);
    // not the sink's centre, which a planner cannot reach, but a viewpoint on the robot's
    // side within reach of its box: 0.25 m (the priors' sink's footprint radius) + 0.75 m
    // (the stop's reach) - 0.25 m (Nav2's goal tolerance) = 0.75 m short of it, facing it
    let goal = d.goal.unwrap();
    assert!((goal[0] - 3.25).abs() < 1e-12 && goal[1].abs() < 1e-12 && goal[2] == 0.0, "{goal:?}");
    assert!(d.facing.unwrap().abs() < 1e-12, "{:?}", d.facing);
    // the priors' sink is 0.6 m by 0.5 m: its box is at least 0.25 m from its centre, so a stop
    // counts within 0.75 + 0.25 = 1.0 m of the centre; 1.1 m is not yet in reach
    assert_eq!(nav.decide(&at([2.9, 0.0, 0.0], &[], 10)).mode, Mode::Approaching);
    // in reach, but seen once and not again from here: it looks closer
    let d = nav.decide(&at([3.1, 0.0, 0.0], &[], 12));
    assert_eq!(d.mode, Mode::Approaching, "{}", d.explanation);
    assert!(d.explanation.contains("looking closer"), "{}", d.explanation);
    // seen again from within reach: two frames, and a look from close
    let d = nav.decide(&at([3.1, 0.0, 0.0], &[seen("sink", 4.0, 0.0)], 13));
    assert_eq!(d.mode, Mode::Reached, "{}", d.explanation);
    assert!(d.explanation.contains("seen in 2 frames from 2 places"), "{}", d.explanation);
}

#[test]
fn a_sighting_not_seen_again_from_close_is_given_up_and_the_search_goes_on() {
    let mut nav = navigator("sink");
    // a detector's hallucination, seen twice from afar
    let ghost = [seen("sink", 4.0, 0.0), seen("bed", 10.0, 0.0), seen("chair", 10.5, 0.5)];
    nav.decide(&at([0.0; 3], &ghost, 0));
    nav.decide(&at([0.0; 3], &ghost[..1], 1));
    // within reach it is not seen again: three close looks, then it is given up
    for step in 2..4 {
        assert_eq!(nav.decide(&at([3.3, 0.0, 0.0], &[], step)).mode, Mode::Approaching);
    }
    let d = nav.decide(&at([3.3, 0.0, 0.0], &[], 4));
    assert_eq!(d.mode, Mode::Exploring, "the search goes on to the bedroom: {}", d.explanation);
    assert!(d.explanation.contains("gave up a sink: not confirmed: not seen again from close"), "{}", d.explanation);
    assert_eq!(nav.discounted().len(), 1);
    // the given-up instance is not approached again, even when seen from afar once more
    assert_ne!(nav.decide(&at([0.0; 3], &ghost[..1], 5)).mode, Mode::Approaching);
}

#[test]
fn a_stop_beside_a_bed_reaches_its_box_far_from_its_centre() {
    let mut nav = navigator("bed");
    nav.decide(&at([0.0, 4.0, 0.0], &[seen("bed", 0.0, 0.0)], 0));
    // beside its long side, with the robot's radius: 0.98 m from a centre 0.8 m inside the box
    let d = nav.decide(&at([0.0, 0.98, 0.0], &[seen("bed", 0.0, 0.0)], 10));
    assert_eq!(d.mode, Mode::Reached, "{}", d.explanation);
}

#[test]
fn an_instance_the_planner_cannot_reach_is_given_up_with_the_reason() {
    let mut nav = navigator("sink");
    let frame = [seen("sink", 4.0, 0.0), seen("bed", 10.0, 0.0), seen("chair", 10.5, 0.5)];
    let first = nav.decide(&at([0.0; 3], &frame, 0));
    assert_eq!(first.mode, Mode::Approaching);
    // Nav2 fails the viewpoint: the next side of the sink is tried, a quarter turn round it,
    // then the far side and the last one
    let mut goals = vec![first.goal.unwrap()];
    for step in 1..4 {
        nav.goal_unreachable();
        let d = nav.decide(&at([0.0; 3], &[], step));
        assert_eq!(d.mode, Mode::Approaching, "{}", d.explanation);
        goals.push(d.goal.unwrap());
    }
    let expected = [[3.25, 0.0], [4.0, -0.75], [4.75, 0.0], [4.0, 0.75]];
    for (goal, want) in goals.iter().zip(expected) {
        assert!((goal[0] - want[0]).abs() < 1e-9 && (goal[1] - want[1]).abs() < 1e-9, "{goals:?}");
    }
    // none reachable: given up, with the reason
    nav.goal_unreachable();
    let d = nav.decide(&at([0.0; 3], &[], 4));
    assert_eq!(d.mode, Mode::Exploring, "{}", d.explanation);
    assert!(d.explanation.contains("gave up a sink: approach unreachable: the planner reached none of its 4 sides"), "{}", d.explanation);
    // a robot that comes no closer to an instance gives it up after progress_timeout (5 s)
    let mut nav = Navigator::new("sink", Box::new(estimator()), Box::new(NearestChooser), params_with_stall(5.0)).unwrap();
    nav.decide(&at([0.0; 3], &frame, 0));
    let modes: Vec<Mode> = (1..=6).map(|step| nav.decide(&at([0.0; 3], &[], step)).mode).collect();
    assert_eq!(modes[..4], [Mode::Approaching; 4]);
    assert_eq!(modes[4], Mode::Exploring);
    // the planner's path length, once it reports one, is the measure: its first report (longer
    // than the straight line) is no stall, and progress along it keeps the approach going
    let mut nav = Navigator::new("sink", Box::new(estimator()), Box::new(NearestChooser), params_with_stall(5.0)).unwrap();
    nav.decide(&at([0.0; 3], &frame, 0));
    nav.decide(&at([0.0; 3], &[], 1));
    nav.set_path_remaining(Some(9.0));
    for (step, left) in (2..12).zip([8.9, 8.8, 8.7, 8.6, 8.5, 8.4, 8.3, 8.2, 8.1, 8.0]) {
        nav.set_path_remaining(Some(left));
        assert_eq!(nav.decide(&at([0.0; 3], &[], step)).mode, Mode::Approaching, "step {step}: {left} m left");
    }
}

#[test]
fn a_path_length_reported_for_one_goal_is_no_measure_of_the_next() {
    let mut nav = Navigator::new("sink", Box::new(estimator()), Box::new(NearestChooser), params_with_stall(5.0)).unwrap();
    // heading for the bedroom, Nav2 says 1 m of its path is left
    assert_eq!(nav.decide(&at([0.0; 3], &[seen("bed", 10.0, 0.0), seen("chair", 10.5, 0.5)], 0)).mode, Mode::Exploring);
    nav.set_path_remaining(Some(1.0));
    // the sink comes into view: its approach is measured afresh, straight (3 m from its reach,
    // 0.1 m closer a second), not against the bedroom's 1 m, which it never beats
    for step in 1..=10 {
        let d = nav.decide(&at([0.1 * f64::from(step), 0.0, 0.0], &[seen("sink", 4.0, 0.0)][..usize::from(step == 1)], step));
        assert_eq!(d.mode, Mode::Approaching, "second {step}: {}", d.explanation);
    }
}

fn params_with_stall(progress_timeout: f64) -> NavigatorParams {
    NavigatorParams { progress_timeout, ..Default::default() }
}

#[test]
fn a_reach_margin_as_large_as_the_success_distance_is_refused() {
    let params = NavigatorParams { reach_margin: 1.0, ..Default::default() };
    let error = Navigator::new("sink", Box::new(estimator()), Box::new(NearestChooser), params).err().expect("refused");
    assert_eq!(error.name, "reach_margin", "{error}");
}

#[test]
fn gives_up_at_the_step_budget() {
    let mut nav = navigator("sink");
    assert_eq!(nav.decide(&at([0.0; 3], &[seen("sink", 40.0, 0.0)], 350)).mode, Mode::GaveUp);
}

#[test]
fn regions_of_one_class_far_apart_are_separate_candidates() {
    let mut nav = navigator("sink");
    let frame = [seen("bed", 10.0, 0.0), seen("chair", 10.5, 0.0), seen("bed", 30.0, 0.0), seen("chair", 30.5, 0.0)];
    let d = nav.decide(&at([0.0; 3], &frame, 0));
    assert_eq!(d.candidates.len(), 2);
    assert_eq!(d.goal, Some([10.25, 0.0, 0.0]), "the nearer of the two");
    nav.goal_unreachable();
    let d = nav.decide(&at([0.0; 3], &[], 5));
    assert_eq!(d.goal, Some([30.25, 0.0, 0.0]), "an unreachable goal is not chosen again");
}

#[test]
fn repeated_and_broken_detections_do_not_grow_memory() {
    let mut nav = navigator("sink");
    for step in 0..50 {
        let frame = [
            seen("bed", 10.0 + 0.001 * f64::from(step), 0.0),
            Detection { label: "bed".into(), position: [f64::NAN, 0.0, 0.0], confidence: None },
        ];
        nav.decide(&at([0.0; 3], &frame, step));
    }
    assert_eq!(nav.memory().objects().len(), 1);
    assert_eq!(nav.memory().objects()[0].sightings, 50);
}

#[test]
fn memory_stays_within_capacity() {
    let params = NavigatorParams { memory_capacity: 100, ..Default::default() };
    let mut nav = Navigator::new("sink", Box::new(estimator()), Box::new(NearestChooser), params).unwrap();
    let flood: Vec<Detection> = (0..1000).map(|i| seen("chair", f64::from(i), 0.0)).collect();
    nav.decide(&at([0.0; 3], &flood, 0));
    assert!(nav.memory().objects().len() <= 100);
}

#[test]
fn bad_parameters_and_targets_are_refused() {
    let bad = NavigatorParams { explored_radius: -1.0, ..Default::default() };
    let error = Navigator::new("sink", Box::new(estimator()), Box::new(NearestChooser), bad).err().unwrap();
    assert_eq!(error.name, "explored_radius", "{error}");
    assert_eq!(
        Navigator::new(" ", Box::new(estimator()), Box::new(NearestChooser), NavigatorParams::default()).err().unwrap().name,
        "target"
    );
}

/// A 1 m grid from text rows, top row first: `#` occupied, `.` free, `?` unknown.
fn grid(rows: &[&str]) -> srgnav::exploration::OccupancyGrid {
    srgnav::exploration::OccupancyGrid::from_text(rows, 1.0)
}

fn frontier_navigator() -> Navigator {
    let params = NavigatorParams {
        progress_timeout: 3.0,
        frontier: srgnav::exploration::FrontierParams { min_size: 1.0, ..Default::default() },
        ..Default::default()
    };
    Navigator::new("sink", Box::new(estimator()), Box::new(NearestChooser), params).unwrap()
}

/// A corridor from x = 1 to 7 at y = 1, open to unknown space at both ends: the west end is
/// 1.5 m from the robot at x = 2.5, the east end 5.5 m.
fn corridor() -> srgnav::exploration::OccupancyGrid {
    grid(&["#########", "?.......?", "#########"])
}

#[test]
fn with_no_region_in_view_it_goes_to_the_cheapest_frontier() {
    let map = corridor();
    let mut nav = frontier_navigator();
    let d = nav.decide(&Observation { position: [2.5, 1.5, 0.0], detections: &[], steps: 0, seconds: 0.0, map: Some(&map) });
    assert_eq!(d.mode, Mode::Frontier, "{}", d.explanation);
    // the unknown cell at column 0 (centre x 0.5), 2 m from the robot; the east one is 6 m away
    assert_eq!(d.goal, Some([0.5, 1.5, 0.0]));
    assert_eq!(d.frontiers.len(), 2);
    assert_eq!(d.region, None);
    // the same grid without frontiers on the map's edge: nothing left to explore
    let closed = grid(&["#########", "#.......#", "#########"]);
    let d = nav.decide(&Observation { position: [2.5, 1.5, 0.0], detections: &[], steps: 1, seconds: 1.0, map: Some(&closed) });
    assert_eq!(d.mode, Mode::Exhausted, "{}", d.explanation);
}

#[test]
fn a_blacklisted_frontier_is_not_picked_again() {
    let map = corridor();
    let mut nav = frontier_navigator();
    let here = |steps: u32| Observation { position: [2.5, 1.5, 0.0], detections: &[], steps, seconds: f64::from(steps), map: Some(&map) };
    assert_eq!(nav.decide(&here(0)).goal, Some([0.5, 1.5, 0.0]));
    nav.goal_unreachable();
    assert_eq!(nav.blacklist(), &[[0.5, 1.5]]);
    // fewer seconds than progress_timeout, so the east frontier is not given up in turn
    for steps in 1..=2 {
        let d = nav.decide(&here(steps));
        assert_eq!(d.goal, Some([8.5, 1.5, 0.0]), "decision {steps}: {}", d.explanation);
        assert!(d.frontiers.iter().all(|f| f.centroid != [0.5, 1.5]));
    }
}

#[test]
fn a_frontier_it_comes_no_closer_to_is_given_up_after_the_progress_timeout() {
    let map = corridor();
    let mut nav = frontier_navigator();
    let here = |steps: u32| Observation { position: [2.5, 1.5, 0.0], detections: &[], steps, seconds: f64::from(steps), map: Some(&map) };
    // the first decision sets the goal; three seconds without getting closer give it up
    for steps in 0..3 {
        assert_eq!(nav.decide(&here(steps)).goal, Some([0.5, 1.5, 0.0]));
    }
    let d = nav.decide(&here(3));
    assert_eq!(d.goal, Some([8.5, 1.5, 0.0]), "{}", d.explanation);
    assert!(d.explanation.contains("gave up on the last goal"), "{}", d.explanation);
    // getting closer keeps a goal however long it takes
    let mut nav = frontier_navigator();
    for (steps, x) in [2.5, 2.4, 2.3, 2.2, 2.1, 2.0, 1.9].into_iter().enumerate() {
        let d = nav.decide(&Observation {
            position: [x, 1.5, 0.0],
            detections: &[],
            steps: steps as u32,
            seconds: steps as f64,
            map: Some(&map),
        });
        assert_eq!(d.goal, Some([0.5, 1.5, 0.0]), "at x = {x}");
    }
}

#[test]
fn a_visible_region_comes_before_any_frontier() {
    let map = corridor();
    let mut nav = frontier_navigator();
    let frame = [seen("bed", 5.0, 1.5), seen("chair", 5.5, 1.5)];
    let d = nav.decide(&Observation { position: [2.5, 1.5, 0.0], detections: &frame, steps: 0, seconds: 0.0, map: Some(&map) });
    assert_eq!(d.mode, Mode::Exploring);
    assert!(d.frontiers.is_empty());
}

#[test]
fn the_frontier_headed_for_is_kept_and_listed_first_even_when_another_becomes_cheaper() {
    let map = corridor();
    let mut nav = frontier_navigator();
    assert_eq!(
        nav.decide(&Observation { position: [2.5, 1.5, 0.0], detections: &[], steps: 0, seconds: 0.0, map: Some(&map) }).goal,
        Some([0.5, 1.5, 0.0])
    );
    // at x = 6.5 the east end (2 m) is cheaper than the west one (6 m), but the goal holds
    let d = nav.decide(&Observation { position: [6.5, 1.5, 0.0], detections: &[], steps: 1, seconds: 1.0, map: Some(&map) });
    assert_eq!(d.goal, Some([0.5, 1.5, 0.0]), "{}", d.explanation);
    assert_eq!(d.frontiers[0].centroid, [0.5, 1.5], "the one headed for comes first, for RViz");
    assert_eq!(d.frontiers[1].centroid, [8.5, 1.5]);
}

#[test]
fn a_robot_off_the_maps_free_space_is_searching_not_exhausted() {
    let map = corridor();
    let mut nav = frontier_navigator();
    let d = nav.decide(&Observation { position: [40.0, 40.0, 0.0], detections: &[], steps: 0, seconds: 0.0, map: Some(&map) });
    assert_eq!(d.mode, Mode::Searching, "{}", d.explanation);
}

/// A utility navigator for `target` over the test estimator's classes (bedroom, hallway,
/// kitchen), whose embeddings say that kitchens lead to sinks and nothing else does.
fn utility_navigator(target: &str) -> Navigator {
    use srgnav::decision::Ranker;
    use srgnav::model::ChoiceParams;
    let estimator = estimator();
    assert_eq!(estimator.region_labels(), ["bedroom", "hallway", "kitchen"]);
    let ranker = Ranker::new(
        vec![vec![0.0, 1.0], vec![0.0, 1.0], vec![1.0, 0.0]],
        std::collections::HashMap::from([("sink".to_string(), vec![1.0, 0.0])]),
    );
    let chooser = UtilityChooser::new(
        &ranker,
        target,
        5.0,
        &[1.0, 1.0, 1.0],
        false,
        ChoiceParams { sharpness: 8.0, standoff: 1.0, ..ChoiceParams::default() },
    );
    let params =
        NavigatorParams { frontier: srgnav::exploration::FrontierParams { min_size: 1.0, ..Default::default() }, ..Default::default() };
    Navigator::new(target, Box::new(estimator), Box::new(chooser), params).unwrap()
}

#[test]
fn the_prior_sends_the_robot_to_the_far_frontier_by_a_kitchen_and_without_one_the_blind_choice_goes_nearest() {
    let map = corridor();
    // a counter (kitchen) by the east end, 6 m away; a chair and a picture (bedroom) by the west end, 2 m away
    let frame = [seen("counter", 7.5, 1.5), seen("chair", 0.8, 1.5), seen("picture", 1.0, 1.5)];
    let mut nav = utility_navigator("sink");
    let d = nav.decide(&Observation { position: [2.5, 1.5, 0.0], detections: &frame, steps: 0, seconds: 0.0, map: Some(&map) });
    assert_eq!(d.mode, Mode::Frontier, "{}", d.explanation);
    // goals are frontiers' nearest cells
    assert_eq!(d.goal, Some([8.5, 1.5, 0.0]), "{}", d.explanation);
    // a target the embeddings know nothing of: every gain equal, the blind choice, scored by
    // path (not left to explore_lite's order), to the nearer frontier, as nearest-frontier goes
    let mut unknown = utility_navigator("spaceship");
    let d = unknown.decide(&Observation { position: [2.5, 1.5, 0.0], detections: &frame, steps: 0, seconds: 0.0, map: Some(&map) });
    assert_eq!(d.mode, Mode::Frontier, "{}", d.explanation);
    assert_eq!(d.goal, Some([0.5, 1.5, 0.0]), "{}", d.explanation);
    assert!(d.explanation.contains("(score ") && !d.explanation.contains("no goal scored"), "{}", d.explanation);
    let params =
        NavigatorParams { frontier: srgnav::exploration::FrontierParams { min_size: 1.0, ..Default::default() }, ..Default::default() };
    let blind = Box::new(UtilityChooser::blind(1.0));
    let mut nearest_frontier = Navigator::new("spaceship", Box::new(estimator()), blind, params).unwrap();
    let nearest =
        nearest_frontier.decide(&Observation { position: [2.5, 1.5, 0.0], detections: &frame, steps: 0, seconds: 0.0, map: Some(&map) });
    assert_eq!(d.goal, nearest.goal);
    // without a grid srgnav has no goal of its own (its goals are frontiers): it is searching
    let mut no_map = utility_navigator("sink");
    let d = no_map.decide(&Observation { position: [2.5, 1.5, 0.0], detections: &frame, steps: 0, seconds: 0.0, map: None });
    assert_eq!((d.mode, d.goal), (Mode::Searching, None), "{}", d.explanation);
    assert!(!d.candidates.is_empty(), "the regions in view are still listed");
}

/// Region class of a remembered object's belief, by name.
fn believed(o: &srgnav::navigator::Remembered) -> String {
    let labels = estimator().region_labels().to_vec();
    let best = (0..o.region_belief.len()).max_by(|&a, &b| o.region_belief[a].total_cmp(&o.region_belief[b])).expect("a belief");
    labels[best].clone()
}

/// A navigator for sinks whose memory of 10 is full of chairs 10 m apart, seen once each.
fn full_of_chairs() -> Navigator {
    let params = NavigatorParams { memory_capacity: 10, ..Default::default() };
    let mut nav = Navigator::new("sink", Box::new(estimator()), Box::new(NearestChooser), params).unwrap();
    let chairs: Vec<Detection> = (0..10).map(|i| seen("chair", 10.0 * f64::from(i), 0.0)).collect();
    nav.decide(&at([0.0; 3], &chairs, 0));
    nav
}

#[test]
fn a_full_memory_that_forgets_as_many_as_it_learns_still_labels_the_new_objects() {
    let mut nav = full_of_chairs();
    assert_eq!(nav.memory().objects().len(), 10);
    // one bed: one chair is forgotten, the count stays 10, and the bed must be labelled all the same
    nav.decide(&at([0.0; 3], &[seen("bed", 500.0, 0.0)], 1));
    assert_eq!(nav.memory().objects().len(), 10);
    let bed = nav.memory().objects().iter().find(|o| o.label == "bed").expect("the bed is remembered");
    assert_eq!(believed(bed), "bedroom");
}

#[test]
fn per_frame_beliefs_go_to_their_own_objects_when_a_full_memory_renumbers_them() {
    let params = NavigatorParams { memory_capacity: 10, estimation_scope: EstimationScope::Frame, ..Default::default() };
    let mut nav = Navigator::new("sink", Box::new(estimator()), Box::new(NearestChooser), params).unwrap();
    let object = |i: u32| seen(if i.is_multiple_of(2) { "bed" } else { "sink" }, 10.0 * f64::from(i), 0.0);
    nav.decide(&at([0.0; 3], &(0..9).map(object).collect::<Vec<_>>(), 0));
    // the last one seen again becomes the most seen, and forgetting sorts it first; then more
    // new objects than there is room for, in the same frame
    let again: Vec<Detection> = std::iter::once(object(8)).chain((9..16).map(object)).collect();
    nav.decide(&at([0.0; 3], &again, 1));
    // objects 10 m apart are each their own only evidence: an object's belief is its label's
    // log-distribution once per sighting, and any belief given to the wrong object shows
    let single = |label: &str| estimator().estimate(&[seen(label, 0.0, 0.0)]).objects[0].distribution.clone();
    assert_eq!(nav.memory().objects().len(), 10);
    for o in nav.memory().objects() {
        let expected: Vec<f64> = single(&o.label).iter().map(|p| f64::from(o.sightings) * p.max(1e-9).ln()).collect();
        let off = o.region_belief.iter().zip(&expected).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(off < 1e-9, "{} at {:?} seen {} times: {:?} against {expected:?}", o.label, o.position, o.sightings, o.region_belief);
    }
}

#[test]
fn a_full_memory_forgets_the_longest_unseen_of_the_least_seen_not_what_it_just_saw() {
    let mut nav = full_of_chairs();
    // the sink comes into a full memory, then another chair: the sink, seen once like the
    // chairs but last, stays; the chairs seen longest ago go
    nav.decide(&at([0.0; 3], &[seen("sink", 500.0, 0.0)], 1));
    nav.decide(&at([0.0; 3], &[seen("chair", 600.0, 0.0)], 2));
    let labels: Vec<&str> = nav.memory().objects().iter().map(|o| o.label.as_str()).collect();
    assert!(labels.contains(&"sink"), "{labels:?}");
    assert!(nav.memory().objects().iter().all(|o| o.position[0] != 0.0), "the first chair seen was forgotten first");
}
