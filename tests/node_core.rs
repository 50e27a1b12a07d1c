//! The node's message logic without DDS: episodes, frames, bad messages.
#![cfg(feature = "ros")]

mod common;
use srgnav::ros::core::{NodeCore, Output};
use srgnav::ros::msgs::{DetectedObject, DetectedObjectArray, Header, Point, Pose, Quaternion, RegionSubgoal};
use srgnav::ros::params::NodeParams;
use std::time::{Duration, Instant};

fn core() -> NodeCore {
    NodeCore::new(NodeParams { model_path: "unused.json".into(), ..NodeParams::default() }, common::trained_model(1, 8, 30)).unwrap()
}

fn pose(x: f64, y: f64, yaw: f64) -> Pose {
    Pose { position: Point { x, y, z: 0.0 }, orientation: Quaternion { x: 0.0, y: 0.0, z: (yaw / 2.0).sin(), w: (yaw / 2.0).cos() } }
}

fn frame(frame_id: &str, objects: &[(&str, f64, f64)]) -> DetectedObjectArray {
    DetectedObjectArray {
        header: Header { frame_id: frame_id.into(), ..Header::default() },
        objects: objects.iter().map(|&(l, x, y)| DetectedObject { label: l.into(), confidence: -1.0, position: Point { x, y, z: 0.5 }, id: String::new() }).collect(),
    }
}

fn goal(outputs: &[Output]) -> Option<[f64; 2]> {
    outputs.iter().find_map(|o| match o {
        Output::Goal(g) => Some([g.pose.position.x, g.pose.position.y]),
        _ => None,
    })
}

fn subgoal(outputs: &[Output]) -> Option<&RegionSubgoal> {
    outputs.iter().find_map(|o| match o {
        Output::Subgoal(s) => Some(s),
        _ => None,
    })
}

#[test]
fn a_target_and_detections_give_a_goal_then_reached() {
    let mut core = core();
    let now = Instant::now();
    assert!(core.on_target("sink", now).iter().any(|o| matches!(o, Output::Status(s) if s.contains("sink"))));
    core.on_pose(&pose(0.0, 0.0, 0.0), now);
    let out = core.on_detections(&frame("map", &[("counter", 8.0, 0.0), ("appliances", 8.5, 0.5), ("bed", -8.0, 0.0)]), now);
    let s = subgoal(&out).expect("a subgoal");
    assert_eq!(s.mode, RegionSubgoal::EXPLORING);
    assert!(!s.candidates.is_empty() && s.candidates.iter().all(|c| !c.evidence.is_empty()));
    assert!(goal(&out).is_some());
    let markers = out.iter().find_map(|o| if let Output::Regions(m) = o { Some(m) } else { None }).expect("region markers for RViz");
    assert_eq!(markers.markers.len(), 1 + 2 * s.candidates.len(), "a clear-all, then a sphere and a label per candidate");
    // the same target again does not restart the episode (its memory stays)
    assert!(core.on_target("sink", now).is_empty());
    // an unchanged decision is not re-sent, until the keep-alive period passes
    assert!(subgoal(&core.on_detections(&frame("map", &[]), now)).is_none());
    assert!(core.on_tick(now + Duration::from_millis(500)).is_empty());
    assert!(subgoal(&core.on_tick(now + Duration::from_secs(3))).is_some());
    // the sink seen within reach ends the episode
    let out = core.on_detections(&frame("map", &[("sink", 0.5, 0.2)]), now);
    assert_eq!(subgoal(&out).map(|s| s.mode), Some(RegionSubgoal::REACHED));
    assert!(core.on_detections(&frame("map", &[("sink", 0.5, 0.2)]), now).is_empty(), "no episode until a new target");
}

#[test]
fn robot_frame_detections_are_moved_to_the_map_with_the_latest_pose() {
    let mut core = core();
    let now = Instant::now();
    core.on_target("sink", now);
    // robot at (10, 5) facing +y: 4 m ahead in the robot frame is (10, 9) in the map
    core.on_pose(&pose(10.0, 5.0, std::f64::consts::FRAC_PI_2), now);
    let out = core.on_detections(&frame("base_link", &[("sink", 4.0, 0.0)]), now);
    let s = subgoal(&out).unwrap();
    assert_eq!(s.mode, RegionSubgoal::APPROACHING);
    let g = goal(&out).unwrap();
    assert!((g[0] - 10.0).abs() < 1e-9 && (g[1] - 9.0).abs() < 1e-9, "{g:?}");
}

#[test]
fn bad_messages_are_dropped_with_warnings_and_work_stays_bounded() {
    let mut core = core();
    let now = Instant::now();
    let warned = |out: &[Output]| out.iter().any(|o| matches!(o, Output::Warn(_)));
    assert!(warned(&core.on_target("unicorn", now)), "unknown target");
    assert!(core.on_detections(&frame("map", &[("sink", 0.0, 0.0)]), now).is_empty(), "idle after an unknown target");
    core.on_target("sink", now);
    assert!(warned(&core.on_detections(&frame("map", &[("counter", 1.0, 1.0)]), now)), "no pose yet");
    assert!(warned(&core.on_pose(&pose(f64::NAN, 0.0, 0.0), now + Duration::from_secs(10))));
    core.on_pose(&pose(0.0, 0.0, 0.0), now + Duration::from_secs(10));
    let later = now + Duration::from_secs(10);
    assert!(warned(&core.on_detections(&frame("camera_optical", &[("counter", 1.0, 1.0)]), later)), "unknown frame");
    let out = core.on_detections(&frame("map", &[("spaceship", 1.0, 1.0), ("counter", f64::INFINITY, 0.0)]), later + Duration::from_secs(6));
    assert!(warned(&out));
    let flood: Vec<(&str, f64, f64)> = (0..20_000).map(|i| ("chair", f64::from(i % 100), f64::from(i / 100))).collect();
    let started = Instant::now();
    let out = core.on_detections(&frame("map", &flood), later + Duration::from_secs(12));
    assert!(warned(&out), "capped at max_detections_per_message");
    assert!(started.elapsed() < Duration::from_secs(2));
    // stale pose: robot-frame detections wait
    assert!(warned(&core.on_detections(&frame("base_link", &[("sink", 1.0, 0.0)]), later + Duration::from_secs(60))));
    // an empty target cancels
    assert!(core.on_target("", now).iter().any(|o| matches!(o, Output::Status(s) if s == "idle")));
}
