//! The navigator core on hand-made observations.

mod common;
use srgnav::decision::{Detection, EstimatorParams, RegionEstimator, Smoothing};
use srgnav::navigator::{Mode, NearestChooser, Navigator, NavigatorParams, Observation};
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
    Observation { position, detections, steps, map: None }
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
fn approaches_the_target_once_seen_and_reports_reaching_it() {
    let mut nav = navigator("sink");
    let d = nav.decide(&at([0.0; 3], &[seen("bed", 10.0, 0.0), seen("sink", 4.0, 0.0)], 0));
    assert_eq!(d.mode, Mode::Approaching);
    assert_eq!(d.goal, Some([4.0, 0.0, 0.0]));
    // within the success distance but not within its margin: still approaching
    assert_eq!(nav.decide(&at([3.1, 0.0, 0.0], &[], 10)).mode, Mode::Approaching);
    let d = nav.decide(&at([3.3, 0.0, 0.0], &[], 12));
    assert_eq!(d.mode, Mode::Reached, "{}", d.explanation);
}

#[test]
fn a_reach_margin_as_large_as_the_success_distance_is_refused() {
    let params = NavigatorParams { reach_margin: 1.0, ..Default::default() };
    let error = Navigator::new("sink", Box::new(estimator()), Box::new(NearestChooser), params).err().expect("refused");
    assert!(error.contains("reach_margin"), "{error}");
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
        let frame = [seen("bed", 10.0 + 0.001 * f64::from(step), 0.0), Detection { label: "bed".into(), position: [f64::NAN, 0.0, 0.0], confidence: None }];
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
    assert!(error.contains("explored_radius"), "{error}");
    assert!(Navigator::new(" ", Box::new(estimator()), Box::new(NearestChooser), NavigatorParams::default()).is_err());
}
