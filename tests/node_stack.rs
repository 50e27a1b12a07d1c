//! The node's logic for a Jazzy stack, without DDS: goals through NavigateToPose and what its
//! answers do, episodes as FindObject goals, detections as vision_msgs in a camera frame with
//! the pose from tf, parameters set at run time, and diagnostics.
#![cfg(feature = "ros")]

mod common;
use common::frames::{frame, kitchen_and_bedroom, pose};
use srgnav::ros::core::{FindStatus, NavOutcome, NodeCore, Output};
use srgnav::ros::msgs::{
    BoundingBox3D, Detection3D, Detection3DArray, DiagnosticStatus, DurationMsg, FindObjectFeedback, FindObjectGoal, FindObjectResult,
    Header, LabelInfo, ObjectHypothesis, ObjectHypothesisWithPose, Point, RegionSubgoal, TfMessage, Time, TransformStamped, VisionClass,
};
use srgnav::ros::params::NodeParams;
use srgnav::ros::tf::transform;
use std::time::{Duration, Instant};

/// The paper's rule (region goals, no map needed), goals through NavigateToPose (the default).
fn core_with(params: NodeParams) -> NodeCore {
    let params = NodeParams { model_path: "unused.json".into(), policy: "paper".into(), use_map: false, ..params };
    NodeCore::new(params, common::trained_model(1, 8, 30)).unwrap()
}

/// A core reading vision_msgs detections, its pose from tf.
fn stack_core() -> NodeCore {
    core_with(NodeParams { pose_type: "tf".into(), detections_type: "vision_msgs".into(), ..NodeParams::default() })
}

/// The NavigateToPose goals among the outputs: (number, x, y).
fn nav_goals(out: &[Output]) -> Vec<(u64, f64, f64)> {
    out.iter()
        .filter_map(|o| match o {
            Output::NavigateTo { number, goal } => Some((*number, goal.pose.position.x, goal.pose.position.y)),
            _ => None,
        })
        .collect()
}

fn ms(now: Instant, ms: u64) -> Instant {
    now + Duration::from_millis(ms)
}

#[test]
fn goals_go_to_nav2_once_and_a_refused_one_gives_way_to_the_next_region() {
    let mut core = core_with(NodeParams::default());
    let now = Instant::now();
    core.on_target("sink", now);
    core.on_pose(Time::default(), &pose(0.0, 0.0, 0.0), now);
    let out = core.on_detections(&kitchen_and_bedroom(), now);
    assert!(!out.iter().any(|o| matches!(o, Output::Goal(_))), "no goal_pose with the action");
    let [(first, x, _)] = nav_goals(&out)[..] else { panic!("one NavigateToPose goal: {out:?}") };
    core.on_nav2_accepted(first);
    // the keep-alive does not send Nav2 the goal it is working on (that would restart it)
    core.on_pose(Time::default(), &pose(0.0, 0.0, 0.0), ms(now, 2900));
    assert!(nav_goals(&core.on_tick(ms(now, 3000))).is_empty());
    // a result of a goal that is not the current one says nothing
    assert!(core.on_nav2_result(first + 7, NavOutcome::Aborted { error_code: 1, error_msg: "x".into() }, now).is_empty());
    // Nav2 aborts the current goal: unreachable, said, and the next decision goes elsewhere
    let out = core.on_nav2_result(first, NavOutcome::Aborted { error_code: 9000, error_msg: "no path".into() }, ms(now, 3000));
    assert!(out.iter().any(|o| matches!(o, Output::Warn(w) if w.contains("9000") && w.contains("unreachable"))), "{out:?}");
    let next = nav_goals(&core.on_detections(&frame("map", &[]), ms(now, 3100)));
    let [(second, x2, _)] = next[..] else { panic!("the next goal: {next:?}") };
    assert!(second > first && (x - x2).abs() > 5.0, "the other region: {x} then {x2}");
    // rejected at once likewise
    let out = core.on_nav2_result(second, NavOutcome::Rejected("busy".into()), ms(now, 3200));
    assert!(out.iter().any(|o| matches!(o, Output::Status(s) if s.contains("rejected"))), "{out:?}");
    // no server: not the goal's fault; it goes again with the keep-alive
    let mut core = core_with(NodeParams::default());
    core.on_target("sink", now);
    core.on_pose(Time::default(), &pose(0.0, 0.0, 0.0), now);
    let [(n, x, _)] = nav_goals(&core.on_detections(&kitchen_and_bedroom(), now))[..] else { panic!() };
    core.on_nav2_result(n, NavOutcome::Unavailable("no server".into()), now);
    core.on_pose(Time::default(), &pose(0.0, 0.0, 0.0), ms(now, 2900));
    let again = nav_goals(&core.on_tick(ms(now, 3000)));
    assert!(matches!(again[..], [(m, x2, _)] if m > n && x2 == x), "{again:?}");
}

/// Where the navigator approaches a sink at `target` from, for a robot at `robot`: 0.75 m
/// from it towards the robot (the priors' sink's footprint radius, 0.25 m, plus the stop's
/// reach, 0.75 m, less Nav2's goal tolerance, 0.25 m).
fn sink_viewpoint(target: [f64; 2], robot: [f64; 2]) -> [f64; 2] {
    let (dx, dy) = (robot[0] - target[0], robot[1] - target[1]);
    let d = dx.hypot(dy);
    [target[0] + 0.75 * dx / d, target[1] + 0.75 * dy / d]
}

#[test]
fn nav2_aborting_each_side_of_an_approach_gives_that_instance_up_and_the_search_goes_on() {
    let mut core = core_with(NodeParams::default());
    let now = Instant::now();
    core.on_target("sink", now);
    core.on_pose(Time::default(), &pose(0.0, 0.0, 0.0), now);
    // a sink seen 4 m away, by a counter (one kitchen), and a bedroom
    let out = core.on_detections(&frame("map", &[("sink", 4.0, 0.0), ("counter", 6.0, 0.0), ("bed", -8.0, 0.0)]), now);
    let [(mut approach, x, y)] = nav_goals(&out)[..] else { panic!("the approach goal: {out:?}") };
    assert!((x - 3.25).abs() < 1e-9 && y.abs() < 1e-9, "the viewpoint on the robot's side: {x}, {y}");
    // Nav2 aborts it: the next side of the sink is tried, then the others
    for (k, (wx, wy)) in [(4.0, -0.75), (4.75, 0.0), (4.0, 0.75)].into_iter().enumerate() {
        let t = 500 + 200 * k as u64;
        core.on_pose(Time::default(), &pose(0.0, 0.0, 0.0), ms(now, t));
        let out = core.on_nav2_result(approach, NavOutcome::Aborted { error_code: 208, error_msg: "no valid path".into() }, ms(now, t));
        assert!(out.iter().any(|o| matches!(o, Output::Status(s) if s.contains("another side"))), "{out:?}");
        let out = core.on_detections(&frame("map", &[]), ms(now, t + 100));
        let [(next, x, y)] = nav_goals(&out)[..] else { panic!("the next side: {out:?}") };
        assert!(next > approach && (x - wx).abs() < 1e-9 && (y - wy).abs() < 1e-9, "side {k}: {x}, {y}");
        approach = next;
    }
    // the last side aborted too: the next decision explores instead
    core.on_nav2_result(approach, NavOutcome::Aborted { error_code: 208, error_msg: "no valid path".into() }, ms(now, 1200));
    core.on_pose(Time::default(), &pose(0.0, 0.0, 0.0), ms(now, 1200));
    let out = core.on_detections(&frame("map", &[]), ms(now, 1300));
    let [(next, _, _)] = nav_goals(&out)[..] else { panic!("a new goal: {out:?}") };
    let mode = out.iter().find_map(|o| if let Output::Subgoal(s) = o { Some(s.mode) } else { None });
    assert!(next > approach && mode == Some(RegionSubgoal::EXPLORING), "the kitchen explored, not the sink approached: {out:?}");
    let status = out.iter().find_map(|o| if let Output::Status(s) = o { Some(s.clone()) } else { None }).unwrap();
    assert!(status.contains("gave up a sink: approach unreachable: the planner reached none of its 4 sides"), "{status}");
}

#[test]
fn nav2_reaching_a_region_goal_counts_as_arriving_and_its_path_length_measures_progress() {
    let mut core = core_with(NodeParams { progress_timeout: 3.0, ..NodeParams::default() });
    let now = Instant::now();
    core.on_target("sink", now);
    core.on_pose(Time::default(), &pose(0.0, 0.0, 0.0), now);
    let [(n, ..)] = nav_goals(&core.on_detections(&kitchen_and_bedroom(), now))[..] else { panic!() };
    // the robot does not move, but Nav2's path grows shorter: no stall
    for (i, left) in [12.0, 11.0, 10.0, 9.0, 8.0].into_iter().enumerate() {
        core.on_nav2_feedback(n, left);
        assert!(nav_goals(&core.on_detections(&frame("map", &[]), ms(now, 10 * i as u64))).is_empty(), "still the same goal");
    }
    // Nav2 says it arrived, 8 m short by our own reckoning: the next decision looks around
    core.on_nav2_result(n, NavOutcome::Succeeded, now);
    let out = core.on_detections(&frame("map", &[]), ms(now, 100));
    let s = out.iter().find_map(|o| if let Output::Subgoal(s) = o { Some(s) } else { None }).expect("a new decision");
    assert!(s.look_around, "{}", s.explanation);
}

fn find(target: &str) -> FindObjectGoal {
    FindObjectGoal { target: target.into(), max_steps: 0, time_allowance: DurationMsg::default() }
}

fn allowance(seconds: f64) -> DurationMsg {
    DurationMsg { sec: seconds.trunc() as i32, nanosec: (seconds.fract() * 1e9) as u32 }
}

fn feedback(out: &[Output]) -> Option<&FindObjectFeedback> {
    out.iter().find_map(|o| if let Output::FindFeedback(f) = o { Some(f) } else { None })
}

fn ended(out: &[Output]) -> Option<&srgnav::ros::core::FindEnd> {
    out.iter().find_map(|o| if let Output::FindEnded(e) = o { Some(e) } else { None })
}

#[test]
fn a_find_object_goal_runs_an_episode_with_feedback_and_its_result() {
    let mut core = core_with(NodeParams::default());
    let now = Instant::now();
    assert!(core.on_find_object(&find(" "), now).unwrap_err().contains("empty"));
    assert!(core.on_find_object(&find("unicorn"), now).unwrap_err().contains("unknown target"));
    core.on_find_object(&find("sink"), now).unwrap();
    assert!(core.finding());
    core.on_pose(Time::default(), &pose(0.0, 0.0, 0.0), now);
    let out = core.on_detections(&kitchen_and_bedroom(), now);
    let first = feedback(&out).expect("feedback").clone();
    assert_eq!(first.mode, RegionSubgoal::EXPLORING);
    assert!(!first.candidates.is_empty() && first.candidates.iter().all(|c| !c.evidence.is_empty()));
    assert!(first.objects_seen > 0 && first.current_pose.header.frame_id == "map", "{first:?}");
    // between decisions, feedback at a steady rate, with where the robot is and how long it took
    core.on_pose(Time::default(), &pose(0.5, 0.0, 0.0), ms(now, 900));
    assert!(feedback(&core.on_tick(ms(now, 950))).is_none(), "within a feedback period of the last");
    core.on_pose(Time::default(), &pose(1.0, 0.0, 0.0), ms(now, 1000));
    let steady = feedback(&core.on_tick(ms(now, 1000))).expect("a second's feedback").clone();
    assert_eq!((steady.navigation_time.sec, steady.current_pose.pose.position.x), (1, 1.0));
    assert!((steady.distance_travelled - 1.0).abs() < 1e-9 && steady.mode == first.mode, "{steady:?}");
    let mut sink = frame("map", &[("sink", 1.5, 0.2)]);
    assert!(ended(&core.on_detections(&sink, ms(now, 1100))).is_none(), "one sighting is not enough to stop");
    sink.header.stamp.nanosec = 1_000_000;
    let out = core.on_detections(&sink, ms(now, 1130));
    let end = ended(&out).expect("the result");
    assert_eq!(end.status, FindStatus::Succeeded);
    let r = &end.result;
    assert!(r.found && (r.position.point.x - 1.5).abs() < 1e-9 && r.position.header.frame_id == "map", "{r:?}");
    assert_eq!((r.error_code, r.error_msg.as_str()), (FindObjectResult::NONE, ""), "{r:?}");
    assert!((r.distance_travelled - 1.0).abs() < 1e-9 && r.steps > 0, "{r:?}");
    // the stop rests on the two sightings from the one place the robot stood in
    assert_eq!((r.sightings, r.viewpoints, r.confidence_sum), (2, 1, 2.0), "{r:?}");
    assert!(out.iter().any(|o| matches!(o, Output::CancelNavigation(_))), "the robot stops: {out:?}");
    assert!(!core.finding());
}

#[test]
fn a_find_object_goal_ends_when_cancelled_preempted_or_out_of_time() {
    let mut core = core_with(NodeParams::default());
    let now = Instant::now();
    core.on_find_object(&find("sink"), now).unwrap();
    core.on_pose(Time::default(), &pose(0.0, 0.0, 0.0), now);
    let [(n, ..)] = nav_goals(&core.on_detections(&kitchen_and_bedroom(), now))[..] else { panic!() };
    core.on_nav2_accepted(n);
    let out = core.on_find_object_cancel(now);
    assert_eq!(ended(&out).map(|e| (e.status, e.result.error_code)), Some((FindStatus::Canceled, FindObjectResult::NONE)));
    assert!(out.contains(&Output::CancelNavigation(n)), "its Nav2 goal is cancelled: {out:?}");
    assert!(core.on_detections(&kitchen_and_bedroom(), now).is_empty(), "idle");
    // a new goal preempts the one under way, which ends aborted
    core.on_find_object(&find("sink"), now).unwrap();
    let out = core.on_find_object(&FindObjectGoal { time_allowance: allowance(1.5), ..find("bed") }, now).unwrap();
    let preempted = |e: &srgnav::ros::core::FindEnd| {
        e.status == FindStatus::Aborted && e.result.error_code == FindObjectResult::PREEMPTED && e.result.error_msg.contains("preempted")
    };
    assert!(ended(&out).is_some_and(preempted), "{out:?}");
    // and so does a target on the topic
    let out = core.on_target("toilet", now);
    assert!(ended(&out).is_some_and(|e| e.status == FindStatus::Aborted && e.result.error_code == FindObjectResult::PREEMPTED));
    // the time allowance
    let bad = FindObjectGoal { time_allowance: DurationMsg { sec: -1, nanosec: 0 }, ..find("bed") };
    assert!(core.on_find_object(&bad, now).unwrap_err().contains("time_allowance"));
    core.on_find_object(&FindObjectGoal { time_allowance: allowance(1.5), ..find("bed") }, now).unwrap();
    core.on_pose(Time::default(), &pose(0.0, 0.0, 0.0), ms(now, 1400));
    assert!(ended(&core.on_tick(ms(now, 1450))).is_none());
    core.on_pose(Time::default(), &pose(0.0, 0.0, 0.0), ms(now, 1550));
    let out = core.on_tick(ms(now, 1600));
    let out_of_time =
        |e: &srgnav::ros::core::FindEnd| e.status == FindStatus::Aborted && e.result.error_code == FindObjectResult::TIME_BUDGET_USED;
    assert!(ended(&out).is_some_and(out_of_time), "{out:?}");
    // the step budget of the goal
    core.on_find_object(&FindObjectGoal { max_steps: 2, ..find("bed") }, now).unwrap();
    for (i, x) in [0.0, 0.3, 0.6, 0.9].into_iter().enumerate() {
        core.on_pose(Time::default(), &pose(x, 0.0, 0.0), ms(now, 2000 + i as u64));
        let out = core.on_detections(&frame("map", &[]), ms(now, 2000 + i as u64));
        if let Some(end) = ended(&out) {
            assert!(end.status == FindStatus::Aborted && end.result.steps >= 2, "{end:?}");
            assert_eq!(end.result.error_code, FindObjectResult::STEP_BUDGET_USED, "{end:?}");
            return;
        }
    }
    panic!("the goal's step budget of 2 did not end the episode");
}

/// The camera as optical frames are: z ahead, x right, y down, 1.2 m above base_link.
fn camera_in_base() -> nalgebra::Isometry3<f64> {
    let rotation = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(0.5, -0.5, 0.5, -0.5));
    nalgebra::Isometry3::from_parts(nalgebra::Translation3::new(0.0, 0.0, 1.2), rotation)
}

fn tf(parent: &str, child: &str, sec: i32, pose: nalgebra::Isometry3<f64>) -> TfMessage {
    TfMessage {
        transforms: vec![TransformStamped {
            header: Header { stamp: Time { sec, nanosec: 0 }, frame_id: parent.into() },
            child_frame_id: child.into(),
            transform: transform(&pose),
        }],
    }
}

/// A vision_msgs frame in the camera, each object (class id, map x, map y), the robot at (x0, 0)
/// facing +x.
fn vision_frame(sec: i32, x0: f64, objects: &[(&str, f64, f64)]) -> Detection3DArray {
    let map_to_camera = (nalgebra::Isometry3::translation(x0, 0.0, 0.0) * camera_in_base()).inverse();
    let detections = objects
        .iter()
        .map(|&(class_id, x, y)| {
            let p = map_to_camera * nalgebra::Point3::new(x, y, 0.5);
            let mut d = Detection3D {
                results: vec![ObjectHypothesisWithPose {
                    hypothesis: ObjectHypothesis { class_id: class_id.into(), score: 0.9 },
                    ..Default::default()
                }],
                bbox: BoundingBox3D::default(),
                ..Default::default()
            };
            d.bbox.center.position = Point { x: p.x, y: p.y, z: p.z };
            d
        })
        .collect();
    Detection3DArray { header: Header { stamp: Time { sec, nanosec: 0 }, frame_id: "camera_optical_frame".into() }, detections }
}

#[test]
fn vision_detections_in_a_camera_frame_with_the_pose_from_tf_decide_as_map_frame_ones_do() {
    let mut core = stack_core();
    let now = Instant::now();
    core.on_target("sink", now);
    core.on_tf(&tf("base_link", "camera_optical_frame", 0, camera_in_base()), true, now);
    let info = LabelInfo {
        class_map: ["counter", "appliances", "cabinet", "bed", "cushion", "sink"]
            .iter()
            .enumerate()
            .map(|(i, name)| VisionClass { class_id: i as u16, class_name: name.to_string() })
            .collect(),
        ..Default::default()
    };
    core.on_label_info(&info);
    // the frame comes before its transform: it waits for it, then is decided on
    let objects = [("0", 8.0, 0.0), ("1", 8.5, 0.5), ("2", 8.2, -0.4), ("3", -8.0, 0.0), ("4", -8.4, 0.3), ("7", 1.0, 1.0)];
    assert!(core.on_vision_detections_from([1; 16], &vision_frame(5, 0.0, &objects), now).is_empty());
    let out = core.on_tf(&tf("map", "base_link", 5, nalgebra::Isometry3::identity()), false, now);
    let s = out.iter().find_map(|o| if let Output::Subgoal(s) = o { Some(s) } else { None }).expect("decided once tf came");
    assert_eq!(s.header.stamp, Time { sec: 5, nanosec: 0 });
    // the same as the map-frame frame gives
    let mut reference = core_with(NodeParams::default());
    reference.on_target("sink", now);
    reference.on_pose(Time::default(), &pose(0.0, 0.0, 0.0), now);
    let expected = reference.on_detections(&kitchen_and_bedroom(), now);
    let e = expected.iter().find_map(|o| if let Output::Subgoal(s) = o { Some(s) } else { None }).unwrap();
    assert_eq!((s.region.as_str(), s.mode), (e.region.as_str(), e.mode));
    assert!(
        (s.goal.pose.position.x - e.goal.pose.position.x).abs() < 1e-6 && (s.goal.pose.position.y - e.goal.pose.position.y).abs() < 1e-6
    );
    // the class id LabelInfo does not know is counted and ignored, with a warning
    assert!(out.iter().any(|o| matches!(o, Output::Warn(w) if w.contains("ignored 1 detections"))), "{out:?}");
    // the robot moved (tf at 6 s): the target in view is approached at its map position
    core.on_tf(&tf("map", "base_link", 6, nalgebra::Isometry3::translation(2.0, 0.0, 0.0)), false, now);
    let out = core.on_vision_detections_from([1; 16], &vision_frame(6, 2.0, &[("5", 4.0, 1.0)]), now);
    let g = nav_goals(&out);
    let [wx, wy] = sink_viewpoint([4.0, 1.0], [2.0, 0.0]);
    assert!(matches!(g[..], [(_, x, y)] if (x - wx).abs() < 1e-6 && (y - wy).abs() < 1e-6), "{out:?}");
}

#[test]
fn a_missing_transform_drops_the_frame_with_a_warning_naming_the_frames_and_no_decision() {
    let mut core = stack_core();
    let now = Instant::now();
    core.on_target("sink", now);
    // the robot's pose is there, the camera's mounting is not
    core.on_tf(&tf("map", "base_link", 5, nalgebra::Isometry3::identity()), false, now);
    let out = core.on_vision_detections_from([1; 16], &vision_frame(5, 0.0, &[("sink", 3.0, 0.0)]), now);
    assert!(out.is_empty(), "held for its transform: {out:?}");
    core.on_tf(&tf("map", "base_link", 6, nalgebra::Isometry3::identity()), false, ms(now, 500));
    let out = core.on_tick(ms(now, 1100));
    let warning = out.iter().find_map(|o| if let Output::Warn(w) = o { Some(w.clone()) } else { None }).expect("a warning");
    assert!(warning.contains("camera_optical_frame") && warning.contains("dropped a detection frame"), "{warning}");
    assert!(!out.iter().any(|o| matches!(o, Output::Subgoal(_) | Output::NavigateTo { .. })), "{out:?}");
}

#[test]
fn parameters_set_at_run_time_take_effect_and_diagnostics_say_what_the_node_hears() {
    let mut core = core_with(NodeParams::default());
    let now = Instant::now();
    core.on_target("sink", now);
    core.on_pose(Time::default(), &pose(0.0, 0.0, 0.0), now);
    let model = [("model_sha256".to_string(), "abc".to_string())];
    let d = core.diagnostics("/srgnav", &model, ms(now, 100));
    assert_eq!(d.status.len(), 3);
    let inputs = &d.status[0];
    assert_eq!(inputs.level, DiagnosticStatus::WARN, "in an episode, no detections yet: {inputs:?}");
    assert!(d.status[2].values.iter().any(|v| v.key == "model_sha256" && v.value == "abc"));
    // pose_timeout raised at run time: a pose 1.5 s old is no longer stale
    let mut longer = core.params().clone();
    longer.pose_timeout = 3.0;
    core.set_params(longer);
    core.on_detections_from([1; 16], &kitchen_and_bedroom(), ms(now, 1500));
    let d = core.diagnostics("/srgnav", &model, ms(now, 1500));
    assert_eq!(d.status[0].level, DiagnosticStatus::OK, "{:?}", d.status[0]);
    assert!(d.status[1].values.iter().any(|v| v.key == "mode" && v.value == "exploring"), "{:?}", d.status[1]);
    // no pose for longer than pose_timeout: paused, and the diagnostics say so
    core.on_tick(ms(now, 3500));
    let d = core.diagnostics("/srgnav", &model, ms(now, 3500));
    assert!(d.status[0].level == DiagnosticStatus::WARN && d.status[0].message.contains("paused"), "{:?}", d.status[0]);
}

#[test]
fn a_frame_that_comes_before_its_own_transform_waits_for_it_rather_than_take_an_older_one() {
    let mut core = stack_core();
    let now = Instant::now();
    core.on_target("sink", now);
    core.on_tf(&tf("base_link", "camera_optical_frame", 0, camera_in_base()), true, now);
    core.on_tf(&tf("map", "base_link", 5, nalgebra::Isometry3::identity()), false, now);
    // the robot moved 2 m in 50 ms (within transform_tolerance): the frame of 5.05 s comes first
    let at = |nanosec| Time { sec: 5, nanosec };
    let mut frame = vision_frame(5, 2.0, &[("sink", 4.0, 1.0)]);
    frame.header.stamp = at(50_000_000);
    assert!(nav_goals(&core.on_vision_detections_from([1; 16], &frame, now)).is_empty(), "not decided with the older transform");
    let mut moved = tf("map", "base_link", 5, nalgebra::Isometry3::translation(2.0, 0.0, 0.0));
    moved.transforms[0].header.stamp = at(50_000_000);
    let out = core.on_tf(&moved, false, ms(now, 20));
    let g = nav_goals(&out);
    let [wx, wy] = sink_viewpoint([4.0, 1.0], [2.0, 0.0]);
    assert!(matches!(g[..], [(_, x, y)] if (x - wx).abs() < 1e-6 && (y - wy).abs() < 1e-6), "the target where it is: {out:?}");
    // the same transform again (a lockstep simulator sending its frame again) keeps poses fresh
    core.on_tf(&moved, false, ms(now, 900));
    assert!(!core.on_tick(ms(now, 1500)).iter().any(|o| matches!(o, Output::Status(s) if s.starts_with("paused"))));
}
