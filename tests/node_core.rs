//! The node's message logic without DDS: episodes, frames, bad messages.
#![cfg(feature = "ros")]

mod common;
use common::frames::{frame, kitchen_and_bedroom, pose};
use srgnav::ros::clock::Clock;
use srgnav::ros::core::{NodeCore, Output};
use srgnav::ros::msgs::{DetectedObject, DetectedObjectArray, Header, Point, Pose, RegionSubgoal, Time};
use srgnav::ros::params::NodeParams;
use std::time::{Duration, Instant};

/// Parameters whose goals go out on `goal_pose`: most tests here check the goals as that topic
/// carries them (NavigateToPose's are tested with the action's answers, below).
fn topic_goals() -> NodeParams {
    NodeParams { goal_interface: "goal_pose".into(), ..NodeParams::default() }
}

/// The node with the paper's rule, whose goals are regions: most tests here are of the adapter's
/// handling of region goals without a map (srgnav's own goals are frontiers of a map).
fn core() -> NodeCore {
    NodeCore::new(core_params(), common::trained_model(1, 8, 30)).unwrap()
}

fn core_params() -> NodeParams {
    NodeParams { model_path: "unused.json".into(), policy: "paper".into(), ..topic_goals() }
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
    core.on_pose(Time::default(), &pose(0.0, 0.0, 0.0), now);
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
    core.on_pose(Time::default(), &pose(0.0, 0.0, 0.0), now + Duration::from_millis(2900));
    assert!(subgoal(&core.on_tick(now + Duration::from_secs(3))).is_some());
    // the sink seen within reach is looked at again, and seen in a second frame ends the episode
    let mut sink = frame("map", &[("sink", 0.5, 0.2)]);
    assert_eq!(subgoal(&core.on_detections(&sink, now)).map(|s| s.mode), Some(RegionSubgoal::APPROACHING));
    sink.header.stamp.nanosec = 1_000_000;
    let out = core.on_detections(&sink, now);
    assert_eq!(subgoal(&out).map(|s| s.mode), Some(RegionSubgoal::REACHED));
    assert!(core.on_detections(&frame("map", &[("sink", 0.5, 0.2)]), now).is_empty(), "no episode until a new target");
}

#[test]
fn robot_frame_detections_are_moved_to_the_map_with_the_latest_pose() {
    let mut core = core();
    let now = Instant::now();
    core.on_target("sink", now);
    // robot at (10, 5) facing +y: 4 m ahead in the robot frame is (10, 9) in the map, and the
    // approach's viewpoint 0.75 m short of it (the sink's reach less Nav2's tolerance)
    core.on_pose(Time::default(), &pose(10.0, 5.0, std::f64::consts::FRAC_PI_2), now);
    let out = core.on_detections(&frame("base_link", &[("sink", 4.0, 0.0)]), now);
    let s = subgoal(&out).unwrap();
    assert_eq!(s.mode, RegionSubgoal::APPROACHING);
    let g = goal(&out).unwrap();
    assert!((g[0] - 10.0).abs() < 1e-9 && (g[1] - 8.25).abs() < 1e-9, "{g:?}");
}

#[test]
fn bad_messages_are_dropped_with_warnings_and_work_stays_bounded() {
    let now = Instant::now();
    let warned = |out: &[Output]| out.iter().any(|o| matches!(o, Output::Warn(_)));
    let params = NodeParams { model_path: "unused.json".into(), policy: "paper".into(), ..topic_goals() };
    let mut paper = NodeCore::new(params, common::trained_model(1, 8, 30)).unwrap();
    assert!(warned(&paper.on_target("unicorn", now)), "the paper's rule needs a target the model knows");
    assert!(paper.on_detections(&frame("map", &[("sink", 0.0, 0.0)]), now).is_empty(), "idle after an unknown target");
    // srgnav explores for a target the model does not know, by frontiers
    let mut core = core_with(topic_goals());
    let out = core.on_target("unicorn", now);
    assert!(!warned(&out) && out.iter().any(|o| matches!(o, Output::Info(s) if s.contains("does not know"))), "{out:?}");
    core.on_target("sink", now);
    assert!(core.on_detections(&frame("map", &[("counter", 1.0, 1.0)]), now).is_empty(), "no pose yet: the frame waits for one");
    assert!(warned(&core.on_tick(now + Duration::from_secs(2))), "none came within pose_timeout: dropped");
    assert!(warned(&core.on_pose(Time::default(), &pose(f64::NAN, 0.0, 0.0), now + Duration::from_secs(10))));
    core.on_pose(Time::default(), &pose(0.0, 0.0, 0.0), now + Duration::from_secs(10));
    let later = now + Duration::from_secs(10);
    assert!(warned(&core.on_detections(&frame("camera_optical", &[("counter", 1.0, 1.0)]), later)), "unknown frame");
    core.on_pose(Time::default(), &pose(0.0, 0.0, 0.0), later + Duration::from_secs(6));
    let out =
        core.on_detections(&frame("map", &[("spaceship", 1.0, 1.0), ("counter", f64::INFINITY, 0.0)]), later + Duration::from_secs(6));
    assert!(warned(&out));
    let flood: Vec<(&str, f64, f64)> = (0..20_000).map(|i| ("chair", f64::from(i % 100), f64::from(i / 100))).collect();
    core.on_pose(Time::default(), &pose(0.0, 0.0, 0.0), later + Duration::from_secs(12));
    let started = Instant::now();
    let out = core.on_detections(&frame("map", &flood), later + Duration::from_secs(12));
    assert!(warned(&out), "capped at max_detections_per_message");
    assert!(started.elapsed() < Duration::from_secs(2));
    // stale pose: detections wait for a fresh one, and are dropped with a warning when none comes
    let stale = later + Duration::from_secs(60);
    assert!(core.on_detections(&frame("base_link", &[("sink", 1.0, 0.0)]), stale).is_empty());
    assert!(warned(&core.on_tick(stale + Duration::from_secs(2))));
    // an empty target cancels
    assert!(core.on_target("", now).iter().any(|o| matches!(o, Output::Status(s) if s == "idle")));
}

fn stamped(mut msg: DetectedObjectArray, sec: i32) -> DetectedObjectArray {
    msg.header.stamp = Time { sec, nanosec: 0 };
    msg
}

#[test]
fn a_frame_newer_than_the_pose_waits_for_the_pose_of_its_time() {
    let mut core = core();
    let now = Instant::now();
    core.on_target("sink", now);
    core.on_pose(Time { sec: 1, nanosec: 0 }, &pose(0.0, 0.0, 0.0), now);
    assert!(core.on_detections(&stamped(frame("base_link", &[("sink", 4.0, 0.0)]), 2), now).is_empty(), "held");
    // the pose of the frame's time: robot at (10, 5) facing +y, so the sink is at (10, 9) and
    // its viewpoint at (10, 8.25)
    let out = core.on_pose(Time { sec: 2, nanosec: 0 }, &pose(10.0, 5.0, std::f64::consts::FRAC_PI_2), now);
    let g = goal(&out).expect("decided once its pose came");
    assert!((g[0] - 10.0).abs() < 1e-9 && (g[1] - 8.25).abs() < 1e-9, "{g:?}");
    assert_eq!(subgoal(&out).unwrap().header.stamp, Time { sec: 2, nanosec: 0 }, "the decision carries the frame's stamp");
}

#[test]
fn a_held_frame_whose_pose_never_comes_is_decided_on_after_pose_timeout() {
    let mut core = core();
    let now = Instant::now();
    core.on_target("sink", now);
    core.on_pose(Time { sec: 1, nanosec: 0 }, &pose(0.0, 0.0, 0.0), now);
    assert!(core.on_detections(&stamped(frame("map", &[("sink", 4.0, 0.0)]), 5), now).is_empty());
    assert!(goal(&core.on_tick(now + Duration::from_millis(100))).is_none(), "still waiting within pose_timeout");
    // poses go on coming, none of the frame's time
    core.on_pose(Time { sec: 1, nanosec: 0 }, &pose(0.0, 0.0, 0.0), now + Duration::from_millis(1000));
    let out = core.on_tick(now + Duration::from_millis(1500));
    assert_eq!(subgoal(&out).map(|s| s.mode), Some(RegionSubgoal::APPROACHING));
}

#[test]
fn every_decision_is_published_when_asked_for_lockstep_simulators() {
    let params = NodeParams { model_path: "unused.json".into(), policy: "paper".into(), publish_every_decision: true, ..topic_goals() };
    let mut core = NodeCore::new(params, common::trained_model(1, 8, 30)).unwrap();
    let now = Instant::now();
    core.on_target("sink", now);
    for sec in 1..4 {
        core.on_pose(Time { sec, nanosec: 0 }, &pose(0.0, 0.0, 0.0), now);
        let out = core.on_detections(&stamped(kitchen_and_bedroom(), sec), now);
        assert_eq!(subgoal(&out).map(|s| s.header.stamp.sec), Some(sec), "a subgoal for frame {sec}, changed or not");
        assert_eq!(goal(&out).is_some(), sec == 1, "goal_pose only when the goal changes");
    }
}

#[test]
fn a_goal_the_robot_cannot_get_closer_to_is_given_up_for_the_next_region() {
    let params = NodeParams { model_path: "unused.json".into(), policy: "paper".into(), progress_timeout: 3.0, ..topic_goals() };
    let mut core = NodeCore::new(params, common::trained_model(1, 8, 30)).unwrap();
    let now = Instant::now();
    core.on_target("sink", now);
    core.on_pose(Time::default(), &pose(0.0, 0.0, 0.0), now);
    let mut first_frame = kitchen_and_bedroom();
    first_frame.header.stamp = Time { sec: 100, nanosec: 0 };
    let first = goal(&core.on_detections(&first_frame, now)).expect("a first goal");
    // frames a second apart in ROS time (their stamps), the robot standing still
    let mut goals = Vec::new();
    for sec in 101..=103 {
        let mut f = frame("map", &[]);
        f.header.stamp = Time { sec, nanosec: 0 };
        goals.extend(goal(&core.on_detections(&f, now)));
    }
    assert_eq!(goals.len(), 1, "the goal changes once, 3 s on without progress: {goals:?}");
    assert!((goals[0][0] - first[0]).abs() > 5.0, "the other region: {first:?} then {goals:?}");
}

#[test]
fn arriving_at_an_explored_region_asks_for_a_look_around() {
    let mut core = core();
    let now = Instant::now();
    core.on_target("sink", now);
    core.on_pose(Time::default(), &pose(0.0, 0.0, 0.0), now);
    let first = goal(&core.on_detections(&kitchen_and_bedroom(), now)).expect("a first goal");
    assert!(!subgoal(&core.on_detections(&kitchen_and_bedroom(), now)).is_some_and(|s| s.look_around));
    core.on_pose(Time::default(), &pose(first[0], first[1], 0.0), now);
    let out = core.on_detections(&frame("map", &[]), now);
    assert!(subgoal(&out).expect("a new decision on arrival").look_around);
}

#[test]
fn a_message_of_nothing_but_bad_objects_is_not_a_frame_to_decide_on() {
    let params = NodeParams { model_path: "unused.json".into(), publish_every_decision: true, ..topic_goals() };
    let mut core = NodeCore::new(params, common::trained_model(1, 8, 30)).unwrap();
    let now = Instant::now();
    core.on_target("sink", now);
    core.on_pose(Time::default(), &pose(0.0, 0.0, 0.0), now);
    let out = core.on_detections(&frame("map", &[("spaceship", 1.0, 1.0), ("counter", f64::NAN, 0.0)]), now);
    assert!(subgoal(&out).is_none(), "no decision on garbage");
    assert!(subgoal(&core.on_detections(&frame("map", &[]), now)).is_some(), "an empty frame is a frame");
}

/// A 1 m map, 6 x 3 cells from the origin: a free corridor along y = 1.5 with unknown space
/// beyond its east end (column 5) and walls above and below.
fn corridor_map(stamp: Time) -> srgnav::ros::msgs::OccupancyGridMsg {
    let (w, h) = (6u32, 3u32);
    let mut data = vec![100i8; (w * h) as usize];
    for col in 0..5 {
        data[(w + col) as usize] = 0;
    }
    data[(w + 5) as usize] = -1;
    srgnav::ros::msgs::OccupancyGridMsg {
        header: Header { stamp, frame_id: "map".into() },
        info: srgnav::ros::msgs::MapMetaData { resolution: 1.0, width: w, height: h, ..Default::default() },
        data,
    }
}

fn core_with(params: NodeParams) -> NodeCore {
    NodeCore::new(NodeParams { model_path: "unused.json".into(), min_frontier_size: 1.0, ..params }, common::trained_model(1, 8, 30))
        .unwrap()
}

#[test]
fn with_no_region_in_view_the_node_sends_the_robot_to_a_frontier_of_the_map() {
    let mut core = core_with(topic_goals());
    let now = Instant::now();
    core.on_target("sink", now);
    assert!(core.on_map(corridor_map(Time::default()), now).is_empty());
    core.on_pose(Time::default(), &pose(0.5, 1.5, 0.0), now);
    let out = core.on_detections(&frame("map", &[]), now);
    let s = subgoal(&out).expect("a subgoal");
    assert_eq!(s.mode, RegionSubgoal::FRONTIER, "{}", s.explanation);
    assert_eq!(goal(&out), Some([5.5, 1.5]), "the unknown cell at the corridor's end");
    let markers = out.iter().find_map(|o| if let Output::Frontiers(m) = o { Some(m) } else { None }).expect("frontier markers");
    assert_eq!(markers.markers.len(), 2, "a clear-all and the one frontier");
    // the same node without a map leaves exploring to its caller
    let mut blind = core_with(NodeParams { use_map: false, ..topic_goals() });
    blind.on_target("sink", now);
    blind.on_map(corridor_map(Time::default()), now);
    blind.on_pose(Time::default(), &pose(0.5, 1.5, 0.0), now);
    assert_eq!(subgoal(&blind.on_detections(&frame("map", &[]), now)).map(|s| s.mode), Some(RegionSubgoal::SEARCHING));
}

#[test]
fn a_bad_map_is_dropped_with_a_warning_naming_the_problem() {
    let mut core = core_with(topic_goals());
    let now = Instant::now();
    let mut short = corridor_map(Time::default());
    short.data.pop();
    let out = core.on_map(short, now);
    assert!(out.iter().any(|o| matches!(o, Output::Warn(w) if w.contains("18 values") && w.contains("17"))), "{out:?}");
    let mut elsewhere = corridor_map(Time::default());
    elsewhere.header.frame_id = "odom".into();
    assert!(core.on_map(elsewhere, now + Duration::from_secs(10)).iter().any(|o| matches!(o, Output::Warn(w) if w.contains("odom"))));
    // neither was kept: a frame still finds no frontier
    core.on_target("sink", now);
    core.on_pose(Time::default(), &pose(0.5, 1.5, 0.0), now);
    assert_eq!(subgoal(&core.on_detections(&frame("map", &[]), now)).map(|s| s.mode), Some(RegionSubgoal::SEARCHING));
}

/// A lockstep node with the map of time 10 s and the pose of 11 s, and a frame of 11 s that
/// must wait for the map of its time.
fn waiting_for_the_map() -> (NodeCore, DetectedObjectArray, Instant, Time) {
    let mut core = core_with(NodeParams { wait_for_map: true, publish_every_decision: true, ..topic_goals() });
    let now = Instant::now();
    let (old, new) = (Time { sec: 10, nanosec: 0 }, Time { sec: 11, nanosec: 0 });
    core.on_target("sink", now);
    core.on_map(corridor_map(old), now);
    core.on_pose(new, &pose(0.5, 1.5, 0.0), now);
    let mut waiting = frame("map", &[]);
    waiting.header.stamp = new;
    (core, waiting, now, new)
}

#[test]
fn with_wait_for_map_a_frame_waits_for_a_map_as_new_as_it() {
    let (mut core, waiting, now, new) = waiting_for_the_map();
    assert!(subgoal(&core.on_detections(&waiting, now)).is_none(), "the map of the frame's time is not there yet");
    let out = core.on_map(corridor_map(new), now);
    let s = subgoal(&out).expect("decided once the map came");
    assert_eq!((s.mode, s.header.stamp), (RegionSubgoal::FRONTIER, new));
}

#[test]
fn with_wait_for_map_a_map_from_before_the_clock_jumped_back_is_not_taken_for_the_frames() {
    // a world restarted mid-episode stamps from an earlier time than its last map's: the frame
    // of 11 s waits for its own map instead of being decided on the old one of 500 s
    let (mut core, waiting, now, new) = waiting_for_the_map();
    core.on_map(corridor_map(Time { sec: 500, nanosec: 0 }), now);
    assert!(subgoal(&core.on_detections(&waiting, now)).is_none(), "not decided on the map of the old time");
    let out = core.on_map(corridor_map(new), now);
    assert_eq!(subgoal(&out).expect("decided once its own map came").header.stamp, new);
    // a map stamped a little after the frame still serves it, as a lockstep world's maps do
    let mut later = frame("map", &[]);
    later.header.stamp = Time { sec: 12, nanosec: 0 };
    core.on_pose(later.header.stamp, &pose(0.5, 1.5, 0.0), now);
    core.on_map(corridor_map(Time { sec: 12, nanosec: 500_000_000 }), now);
    assert!(subgoal(&core.on_detections(&later, now)).is_some(), "a map 0.5 s newer is the frame's");
    // an unstamped map gets the node's clock on arrival, far after the frames' simulated time:
    // that says nothing of a clock that jumped, and the frame is decided on it
    let mut unstamped = frame("map", &[]);
    unstamped.header.stamp = Time { sec: 13, nanosec: 0 };
    core.on_pose(unstamped.header.stamp, &pose(0.5, 1.5, 0.0), now);
    core.on_map(corridor_map(Time::default()), now);
    assert!(subgoal(&core.on_detections(&unstamped, now)).is_some(), "decided on the unstamped map");
}

#[test]
fn with_wait_for_map_a_frame_whose_map_never_comes_is_dropped_not_decided() {
    let (mut core, waiting, now, new) = waiting_for_the_map();
    assert!(core.on_detections(&waiting, now).is_empty());
    core.on_pose(new, &pose(0.5, 1.5, 0.0), now + Duration::from_millis(1000)); // poses go on
    let out = core.on_tick(now + Duration::from_millis(1500));
    assert!(subgoal(&out).is_none(), "not decided with the old map");
    assert!(out.iter().any(|o| matches!(o, Output::Warn(w) if w.contains("wait_for_map"))), "{out:?}");
}

#[test]
fn a_frame_sent_again_is_answered_again_not_decided_twice() {
    let mut core = core_with(NodeParams { publish_every_decision: true, ..topic_goals() });
    let now = Instant::now();
    core.on_target("sink", now);
    core.on_map(corridor_map(Time::default()), now);
    let stamp = Time { sec: 5, nanosec: 0 };
    core.on_pose(stamp, &pose(0.5, 1.5, 0.0), now);
    // a sink in reach, seen once: one more frame decided on it would be the second sighting
    // the stop needs
    let mut f = frame("map", &[("sink", 1.2, 1.5)]);
    f.header.stamp = stamp;
    let first = subgoal(&core.on_detections(&f, now)).cloned().expect("decided");
    assert_eq!(first.mode, RegionSubgoal::APPROACHING, "{}", first.explanation);
    for _ in 0..3 {
        assert_eq!(subgoal(&core.on_detections(&f, now)), Some(&first));
    }
}

#[test]
fn a_frame_of_classes_the_model_does_not_know_is_still_decided_on() {
    let mut core = core_with(NodeParams { publish_every_decision: true, ..topic_goals() });
    let now = Instant::now();
    core.on_target("sink", now);
    core.on_pose(Time::default(), &pose(0.0, 0.0, 0.0), now);
    let out = core.on_detections(&frame("map", &[("blinds", 1.0, 1.0)]), now);
    assert!(subgoal(&out).is_some(), "a lockstep simulator waits for this answer");
    assert!(
        out.iter().any(|o| matches!(o, Output::Warn(w) if w.contains("1 detected objects of classes the model does not know"))),
        "{out:?}"
    );
}

#[test]
fn the_frame_that_ended_an_episode_sent_again_is_answered_again_and_older_frames_are_dropped() {
    let mut core = core_with(NodeParams { policy: "paper".into(), publish_every_decision: true, ..topic_goals() });
    let now = Instant::now();
    core.on_target("sink", now);
    let stamped_frame = |sec, objects: &[(&str, f64, f64)]| {
        let mut f = frame("map", objects);
        f.header.stamp = Time { sec, nanosec: 0 };
        f
    };
    core.on_pose(Time { sec: 5, nanosec: 0 }, &pose(0.0, 0.0, 0.0), now);
    assert_eq!(subgoal(&core.on_detections(&stamped_frame(5, &[("bed", 6.0, 0.0)]), now)).map(|s| s.mode), Some(RegionSubgoal::EXPLORING));
    // a frame from before the one decided on, by less than a clock jump: late
    let mut late = stamped_frame(4, &[("sink", 0.3, 0.0)]);
    late.header.stamp.nanosec = 500_000_000;
    let out = core.on_detections(&late, now);
    assert!(subgoal(&out).is_none() && out.iter().any(|o| matches!(o, Output::Warn(w) if w.contains("before the last"))), "{out:?}");
    core.on_pose(Time { sec: 6, nanosec: 0 }, &pose(0.0, 0.0, 0.0), now);
    core.on_detections(&stamped_frame(6, &[("sink", 0.3, 0.0)]), now);
    let mut again = stamped_frame(6, &[("sink", 0.3, 0.0)]);
    again.header.stamp.nanosec = 1_000_000;
    core.on_pose(again.header.stamp, &pose(0.0, 0.0, 0.0), now);
    let reached = subgoal(&core.on_detections(&again, now)).cloned().expect("decided");
    assert_eq!(reached.mode, RegionSubgoal::REACHED);
    assert_eq!(subgoal(&core.on_detections(&again, now)), Some(&reached), "answered again after the episode ended");
}

#[test]
fn with_wait_for_map_a_frame_needs_the_pose_of_exactly_its_time() {
    let (mut core, _, now, _) = waiting_for_the_map();
    let later = Time { sec: 13, nanosec: 0 };
    core.on_map(corridor_map(later), now);
    // a frame of 12 s whose own pose never comes (a simulator restarted mid-episode)
    let mut other = frame("map", &[]);
    other.header.stamp = Time { sec: 12, nanosec: 0 };
    assert!(subgoal(&core.on_detections(&other, now)).is_none(), "the pose of 11 s is older");
    assert!(subgoal(&core.on_pose(later, &pose(0.5, 1.5, 0.0), now)).is_none(), "the pose of 13 s is not its own either");
    assert!(subgoal(&core.on_tick(now + Duration::from_millis(1500))).is_none(), "dropped once pose_timeout passed");
}

#[test]
fn outputs_are_stamped_by_the_injected_clock() {
    fn at_noon() -> Time {
        Time { sec: 43_200, nanosec: 5 }
    }
    let mut core = core().with_clock(Clock::from_fn(at_noon));
    let now = Instant::now();
    core.on_target("sink", now);
    let six = Time { sec: 6, nanosec: 0 };
    core.on_pose(six, &pose(0.0, 0.0, 0.0), now);
    // a frame is answered with its own stamp
    let out = core.on_detections(&stamped(frame("map", &[("counter", 8.0, 0.0), ("appliances", 8.5, 0.5)]), 6), now);
    assert_eq!(subgoal(&out).expect("a subgoal").header.stamp, six);
    // an unstamped frame is decided at the clock's time
    let out = core.on_detections(&frame("map", &[("bed", -8.0, 0.0), ("chair", -8.5, 0.5)]), now);
    assert!(subgoal(&out).is_none_or(|s| s.header.stamp == at_noon()));
    // the keep-alive re-sends the subgoal stamped now; not its goal_pose, which bt_navigator
    // would take for a new goal and restart (it has it: the topic is latched)
    core.on_pose(six, &pose(0.0, 0.0, 0.0), now + Duration::from_millis(2900));
    let out = core.on_tick(now + Duration::from_secs(3));
    assert_eq!(subgoal(&out).expect("kept alive").header.stamp, at_noon());
    assert!(goal(&out).is_none(), "{out:?}");
}

fn status(outputs: &[Output]) -> Option<&str> {
    outputs.iter().find_map(|o| match o {
        Output::Status(s) => Some(s.as_str()),
        _ => None,
    })
}

#[test]
fn an_episode_whose_poses_stop_sends_no_goals_and_says_why_until_they_return() {
    // every decision published: a frame decided while paused would show as a subgoal; no
    // decisions on the timer, so that all that is said comes from frames and the pause
    let mut core = core_with(NodeParams { policy: "paper".into(), publish_every_decision: true, planner_frequency: 0.0, ..topic_goals() });
    let t0 = Instant::now();
    let at = |ms: u64| t0 + Duration::from_millis(ms);
    core.on_target("sink", t0);
    core.on_pose(Time::default(), &pose(0.0, 0.0, 0.0), t0);
    assert!(goal(&core.on_detections(&kitchen_and_bedroom(), t0)).is_some());
    core.on_pose(Time::default(), &pose(0.0, 0.0, 0.0), at(900));
    assert!(core.on_tick(at(1500)).is_empty(), "poses within pose_timeout: nothing to say yet");
    // no pose since 900 ms: paused, said once, and the keep-alive stops re-sending the goal
    let out = core.on_tick(at(2000));
    assert!(status(&out).is_some_and(|s| s.starts_with("paused: no pose from `pose`")), "{out:?}");
    assert!(out.iter().any(|o| matches!(o, Output::Warn(w) if w.contains("no goals until poses return"))));
    for ms in [2500, 4000, 6000, 9000] {
        assert!(core.on_tick(at(ms)).is_empty(), "nothing at {ms} ms while paused");
    }
    assert!(subgoal(&core.on_detections(&kitchen_and_bedroom(), at(9000))).is_none(), "a frame without a fresh pose is held");
    assert!(core.on_tick(at(10_200)).is_empty(), "and dropped, not decided, when its wait is over while paused");
    // poses return: resumed; the frame that came while paused was dropped, and the goal goes out
    // again with the next keep-alive
    let out = core.on_pose(Time::default(), &pose(0.0, 0.0, 0.0), at(10_500));
    assert!(status(&out).is_some_and(|s| s.contains("poses are back from `pose` after 9.6 s")), "{out:?}");
    assert!(subgoal(&out).is_none(), "the dropped frame is not decided on now either: {out:?}");
    assert!(goal(&core.on_tick(at(10_600))).is_some(), "the keep-alive is due");
    // an episode that never got a pose is paused too, from its target's arrival
    let mut fresh = self::core();
    fresh.on_target("sink", t0);
    assert!(fresh.on_tick(at(800)).is_empty());
    assert!(status(&fresh.on_tick(at(1200))).is_some_and(|s| s.starts_with("paused")));
    assert!(status(&fresh.on_pose(Time::default(), &pose(0.0, 0.0, 0.0), at(1300))).is_some_and(|s| s.contains("for the first time")));
    // no episode, no pause
    let mut idle = self::core();
    assert!(idle.on_tick(at(5000)).is_empty());
}

#[test]
fn a_clock_that_jumps_back_starts_ordering_over_and_a_frame_far_ahead_blocks_nothing() {
    let mut core = core_with(NodeParams { policy: "paper".into(), publish_every_decision: true, ..topic_goals() });
    let now = Instant::now();
    let warned = |out: &[Output], what: &str| out.iter().any(|o| matches!(o, Output::Warn(w) if w.contains(what)));
    core.on_target("sink", now);
    let decide_at = |core: &mut NodeCore, sec: i32| {
        core.on_pose(Time { sec, nanosec: 0 }, &pose(0.0, 0.0, 0.0), now);
        core.on_detections(&stamped(kitchen_and_bedroom(), sec), now)
    };
    assert!(subgoal(&decide_at(&mut core, 1_000)).is_some());
    // half a second back is a frame out of order: dropped
    let mut late = stamped(kitchen_and_bedroom(), 999);
    late.header.stamp.nanosec = 600_000_000;
    assert!(warned(&core.on_detections(&late, now), "before the last one decided on"));
    // a simulator reset: time starts again from 3 s; decided, with a warning naming the jump
    let out = decide_at(&mut core, 3);
    assert!(warned(&out, "jumped back 997.0 s") && subgoal(&out).is_some(), "{out:?}");
    assert!(subgoal(&decide_at(&mut core, 4)).is_some(), "and the new time's frames go on being decided");
    // a frame (and pose) stamped at the last second a ROS stamp holds (2038) is decided once;
    // it does not hold the next frames of the present back as out of order
    assert!(subgoal(&decide_at(&mut core, i32::MAX)).is_some());
    let out = decide_at(&mut core, 5);
    assert!(subgoal(&out).is_some(), "{out:?}");
}

/// Every float field of every message the node reads, set to NaN, +inf or -inf in an otherwise
/// good message: dropped with a warning, no decision from it, and the next good message works.
#[test]
fn nan_and_inf_in_every_float_field_are_dropped_with_a_warning() {
    type Break = fn(&mut Inputs, f64);
    struct Inputs {
        object: srgnav::ros::msgs::DetectedObject,
        pose: Pose,
        map: srgnav::ros::msgs::OccupancyGridMsg,
    }
    let fields: [(&str, Break); 19] = [
        ("object.position.x", |m, v| m.object.position.x = v),
        ("object.position.y", |m, v| m.object.position.y = v),
        ("object.position.z", |m, v| m.object.position.z = v),
        ("object.confidence", |m, v| m.object.confidence = v as f32),
        ("pose.position.x", |m, v| m.pose.position.x = v),
        ("pose.position.y", |m, v| m.pose.position.y = v),
        ("pose.position.z", |m, v| m.pose.position.z = v),
        ("pose.orientation.x", |m, v| m.pose.orientation.x = v),
        ("pose.orientation.y", |m, v| m.pose.orientation.y = v),
        ("pose.orientation.z", |m, v| m.pose.orientation.z = v),
        ("pose.orientation.w", |m, v| m.pose.orientation.w = v),
        ("map.info.resolution", |m, v| m.map.info.resolution = v as f32),
        ("map.info.origin.position.x", |m, v| m.map.info.origin.position.x = v),
        ("map.info.origin.position.y", |m, v| m.map.info.origin.position.y = v),
        ("map.info.origin.position.z", |m, v| m.map.info.origin.position.z = v),
        ("map.info.origin.orientation.x", |m, v| m.map.info.origin.orientation.x = v),
        ("map.info.origin.orientation.y", |m, v| m.map.info.origin.orientation.y = v),
        ("map.info.origin.orientation.z", |m, v| m.map.info.origin.orientation.z = v),
        ("map.info.origin.orientation.w", |m, v| m.map.info.origin.orientation.w = v),
    ];
    let now = Instant::now();
    let warned = |out: &[Output]| out.iter().any(|o| matches!(o, Output::Warn(_)));
    for (field, break_it) in fields {
        for value in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let good = Inputs {
                object: DetectedObject {
                    label: "sink".into(),
                    confidence: 0.9,
                    position: Point { x: 2.5, y: 1.5, z: 0.5 },
                    id: String::new(),
                },
                pose: pose(0.5, 1.5, 0.0),
                map: corridor_map(Time::default()),
            };
            let mut bad = Inputs { object: good.object.clone(), pose: good.pose, map: good.map.clone() };
            break_it(&mut bad, value);
            let mut core = core_with(NodeParams { publish_every_decision: true, ..topic_goals() });
            core.on_target("sink", now);
            let context = format!("{field} = {value}");
            let part = field.split('.').next().unwrap();
            let map = if part == "map" { &bad.map } else { &good.map };
            let out = core.on_map(map.clone(), now);
            assert_eq!(warned(&out), part == "map", "{context}: {out:?}");
            let out = core.on_pose(Time::default(), if part == "pose" { &bad.pose } else { &good.pose }, now);
            assert_eq!(warned(&out), part == "pose", "{context}: {out:?}");
            let objects = vec![if part == "object" { bad.object.clone() } else { good.object.clone() }];
            let message = DetectedObjectArray { header: Header { frame_id: "map".into(), ..Header::default() }, objects };
            let out = core.on_detections(&message, now);
            match part {
                "object" => assert!(warned(&out) && subgoal(&out).is_none(), "{context}: {out:?}"),
                // without a pose the frame waits; with a good one it is decided on
                "pose" => assert!(subgoal(&out).is_none(), "{context}: {out:?}"),
                _ => assert!(subgoal(&out).is_some(), "{context}: decided without the map: {out:?}"),
            }
            // the good message after it works: the node was not poisoned
            core.on_map(good.map.clone(), now);
            core.on_pose(Time::default(), &good.pose, now);
            let mut again = message.clone();
            again.objects = vec![good.object.clone()];
            let out = core.on_detections(&again, now);
            assert_eq!(subgoal(&out).map(|s| s.mode), Some(RegionSubgoal::APPROACHING), "{context}: {out:?}");
        }
    }
}

#[test]
fn a_flooding_publisher_is_cut_to_max_frame_rate_and_another_keeps_every_frame() {
    let mut core = core_with(NodeParams { policy: "paper".into(), publish_every_decision: true, ..topic_goals() });
    let t0 = Instant::now();
    core.on_target("sink", t0);
    let (flood, camera) = ([7u8; 16], [9u8; 16]);
    let (mut decided, mut warnings) = ([0usize; 2], Vec::new());
    for i in 0..10_000u32 {
        // one second: 10 kHz from the flood, 100 Hz from the camera, each frame stamped anew
        let now = t0 + Duration::from_micros(100 * u64::from(i));
        let stamp = Time { sec: 100, nanosec: i * 100_000 };
        core.on_pose(stamp, &pose(0.0, 0.0, 0.0), now);
        let out = core.on_detections_from(flood, &stamped_at(kitchen_and_bedroom(), stamp), now);
        decided[0] += usize::from(subgoal(&out).is_some());
        warnings.extend(out.into_iter().filter_map(|o| if let Output::Warn(w) = o { Some(w) } else { None }));
        if i % 100 == 50 {
            // unstamped: decided on with the latest pose, whatever the flood's stamps
            let out = core.on_detections_from(camera, &kitchen_and_bedroom(), now);
            decided[1] += usize::from(subgoal(&out).is_some());
        }
    }
    assert_eq!(decided[1], 100, "every frame of the camera is decided on");
    assert!((200..=211).contains(&decided[0]), "the flood is cut to max_frame_rate (200 Hz) and a burst: {}", decided[0]);
    assert!(warnings.iter().any(|w| w.contains("more than max_frame_rate (200 Hz)")), "{warnings:?}");
    assert!(warnings.len() <= 2, "the warning is throttled: {}", warnings.len());
}

fn stamped_at(mut msg: DetectedObjectArray, stamp: Time) -> DetectedObjectArray {
    msg.header.stamp = stamp;
    msg
}

/// The frame whose answer was lost is answered again when sent again, also after a pause (a
/// lockstep simulator re-sends after its reply timeout, longer than pose_timeout).
#[test]
fn a_frame_sent_again_after_a_pause_is_answered_again() {
    let mut core = core_with(NodeParams { policy: "paper".into(), publish_every_decision: true, ..topic_goals() });
    let t0 = Instant::now();
    core.on_target("sink", t0);
    let stamp = Time { sec: 7, nanosec: 0 };
    core.on_pose(stamp, &pose(0.0, 0.0, 0.0), t0);
    let first = subgoal(&core.on_detections(&stamped_at(kitchen_and_bedroom(), stamp), t0)).cloned().expect("decided");
    assert!(status(&core.on_tick(t0 + Duration::from_millis(2500))).is_some_and(|s| s.starts_with("paused")));
    core.on_pose(stamp, &pose(0.0, 0.0, 0.0), t0 + Duration::from_secs(3));
    let again = core.on_detections(&stamped_at(kitchen_and_bedroom(), stamp), t0 + Duration::from_secs(3));
    assert_eq!(subgoal(&again), Some(&first), "{again:?}");
}

/// A frame that moves the clock back (a simulator reset) but is refused for another reason does
/// not wipe the ordering: a late frame after it is still late.
#[test]
fn a_refused_frame_from_before_does_not_reset_the_ordering() {
    let mut core = core_with(NodeParams { policy: "paper".into(), publish_every_decision: true, ..topic_goals() });
    let now = Instant::now();
    core.on_target("sink", now);
    let at = |sec| Time { sec, nanosec: 0 };
    core.on_pose(at(100), &pose(0.0, 0.0, 0.0), now);
    assert!(subgoal(&core.on_detections(&stamped_at(kitchen_and_bedroom(), at(100)), now)).is_some());
    let mut elsewhere = stamped_at(kitchen_and_bedroom(), at(5));
    elsewhere.header.frame_id = "camera".into();
    assert!(subgoal(&core.on_detections(&elsewhere, now)).is_none(), "refused: unknown frame");
    let mut late = stamped_at(kitchen_and_bedroom(), at(99));
    late.header.stamp.nanosec = 500_000_000;
    let out = core.on_detections(&late, now);
    assert!(subgoal(&out).is_none(), "still late after the refused frame: {out:?}");
}

#[test]
fn a_detection_frame_that_never_comes_does_not_park_the_robot() {
    let mut core = core();
    let now = Instant::now();
    core.on_target("sink", now);
    core.on_pose(Time::default(), &pose(0.0, 0.0, 0.0), now);
    let out = core.on_detections(&frame("map", &[("counter", 8.0, 0.0), ("appliances", 8.5, 0.5), ("bed", -8.0, 0.0)]), now);
    let first = goal(&out).expect("a region goal");
    assert!(first[0] > 0.0, "the kitchen first: {first:?}");
    // the robot gets there, and the detector says nothing more
    let later = now + Duration::from_millis(1500);
    core.on_pose(Time::default(), &pose(first[0], first[1], 0.0), later);
    // explore_lite's planner_frequency, 1 Hz: a decision on the timer moves on
    let out = core.on_tick(later);
    let next = goal(&out).expect("a decision on the timer, with a new goal");
    assert!(next[0] < 0.0, "the kitchen explored, the bedroom next: {next:?}");
    // the goal faces the way there (-x: a half turn about z), not the map's +x
    let q = out.iter().find_map(|o| if let Output::Goal(g) = o { Some(g.pose.orientation) } else { None }).unwrap();
    assert!(q.z.abs() > 0.99 && q.w.abs() < 0.15 && q.x == 0.0 && q.y == 0.0, "{q:?}");
    // with no timer, the robot stays parked at the region it reached
    let mut parked = NodeCore::new(NodeParams { planner_frequency: 0.0, ..core_params() }, common::trained_model(1, 8, 30)).unwrap();
    parked.on_target("sink", now);
    parked.on_pose(Time::default(), &pose(0.0, 0.0, 0.0), now);
    parked.on_detections(&frame("map", &[("counter", 8.0, 0.0), ("appliances", 8.5, 0.5), ("bed", -8.0, 0.0)]), now);
    parked.on_pose(Time::default(), &pose(first[0], first[1], 0.0), later);
    assert!(goal(&parked.on_tick(later)).is_none());
}

#[test]
fn the_stop_rests_on_as_many_sightings_as_min_sightings_asks_for() {
    let sink_in_reach = frame("map", &[("sink", 0.5, 0.2)]);
    let now = Instant::now();
    let stop_after = |min_sightings: i64| {
        let mut core = NodeCore::new(NodeParams { min_sightings, ..core_params() }, common::trained_model(1, 8, 30)).unwrap();
        core.on_target("sink", now);
        core.on_pose(Time::default(), &pose(0.0, 0.0, 0.0), now);
        (1..=4u32)
            .find(|&i| {
                let mut f = sink_in_reach.clone();
                f.header.stamp.nanosec = i * 1_000_000;
                subgoal(&core.on_detections(&f, now)).is_some_and(|s| s.mode == RegionSubgoal::REACHED)
            })
            .expect("a stop within four frames")
    };
    assert_eq!(stop_after(1), 1, "one frame, seen from within reach");
    assert_eq!(stop_after(2), 2);
    assert_eq!(stop_after(3), 3);
}
