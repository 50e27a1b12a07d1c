//! The node's logic between messages and the navigator core, with no DDS in it: each incoming
//! message gives a list of outputs to publish or log. Every malformed input is dropped with a
//! (throttled) warning; nothing here panics on a message.

mod diagnostics;
mod find;
mod markers;
mod nav2;
mod stack;

pub use find::{FEEDBACK_PERIOD, FindEnd, FindStatus};
pub use markers::{frontier_markers, region_markers};
pub use nav2::NavOutcome;

use super::budget::{FrameBudget, PublisherId};
use super::clock::Clock;
use super::msgs::{
    DetectedObjectArray, FindObjectFeedback, FindObjectResult, Header, MarkerArray, OccupancyGridMsg, OccupancyGridUpdate, Point, Pose,
    PoseStamped, Quaternion, RegionEstimate, RegionSubgoal, Time,
};
use super::params::NodeParams;
use super::vision::{LabelMap, LabelMapError, LabelResolver};
use crate::decision::{Detection, EstimatorError, Ranker, RegionEstimator, RoomEstimator, RoomModel, RoomParams};
use crate::error::ParamError;
use crate::exploration::{GridPatch, OccupancyGrid};
use crate::model::Model;
use crate::navigator::{Decision, EmbeddingChooser, Mode, Navigator, RegionChooser, RegionLabeler, StepModel, UtilityChooser};
use nalgebra::{UnitQuaternion, Vector3};
use std::collections::HashMap;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Something the node should do.
#[derive(Clone, Debug, PartialEq)]
pub enum Output {
    /// Publish on `goal_pose` (what Nav2's bt_navigator follows), with `goal_interface: goal_pose`.
    Goal(PoseStamped),
    /// Send this goal to Nav2's NavigateToPose action, preempting the one before; its answers
    /// come back with its number (`on_nav2_*`).
    NavigateTo {
        number: u64,
        goal: PoseStamped,
    },
    /// Cancel the NavigateToPose goal of this number.
    CancelNavigation(u64),
    /// Feedback of the FindObject goal under way.
    FindFeedback(FindObjectFeedback),
    /// The FindObject goal under way ended so.
    FindEnded(FindEnd),
    /// Publish on `~/subgoal`.
    Subgoal(RegionSubgoal),
    /// Publish on `~/status`.
    Status(String),
    /// Publish on `~/regions` (RViz).
    Regions(MarkerArray),
    /// Publish on `~/frontiers` (RViz).
    Frontiers(MarkerArray),
    Warn(String),
    Info(String),
}

struct PoseSample {
    stamp: Time,
    position: [f64; 3],
    orientation: UnitQuaternion<f64>,
    received: Instant,
}

/// The node's state: parameters, model, current episode.
pub struct NodeCore {
    params: NodeParams,
    model: Model,
    estimator: Arc<RegionEstimator>,
    /// srgnav's labeler of the rooms around frontiers.
    rooms: Arc<RoomEstimator>,
    navigator: Option<Navigator>,
    target: Option<String>,
    pose: Option<PoseSample>,
    /// The paper's steps used in this episode, from the pose track.
    steps: f64,
    last: Option<RegionSubgoal>,
    last_sent: Option<Instant>,
    /// When the navigator last decided, for decisions on the timer.
    last_decided: Option<Instant>,
    /// A detection frame stamped after the latest pose (or map), held until that arrives.
    held: Option<(DetectedObjectArray, Instant)>,
    /// The latest map, with its stamp.
    map: Option<(Time, OccupancyGrid)>,
    /// The map's publisher stamped it (an unstamped one gets this node's clock on arrival).
    map_stamped: bool,
    /// The sender's stamp of the last frame decided on (unset when it had none).
    decided_stamp: Time,
    /// The ROS time of the episode's first decision: progress is measured from it.
    episode_time_origin: Option<Time>,
    /// When the episode under way began (its target came).
    episode_started: Option<Instant>,
    /// Whether the episode is paused because poses stopped coming: no goals go out until they
    /// return.
    paused: bool,
    /// The frontiers last drawn, to redraw only on change.
    drawn_frontiers: Vec<[f64; 2]>,
    /// Each publisher's share of the detections topic.
    budget: FrameBudget,
    /// Frames dropped for being over their publisher's budget, since the last warning.
    over_budget: u64,
    warned: HashMap<&'static str, Instant>,
    /// The ROS time to stamp outputs with: the system clock, `/clock`'s, or a test's.
    clock: Clock,
    /// Metres the robot moved in this episode, from the pose track.
    travelled: f64,
    /// The vision_msgs and tf inputs.
    stack: stack::StackInputs,
    /// The NavigateToPose goal last sent and what became of it.
    nav2: nav2::Nav2Goal,
    /// The FindObject goal the episode under way serves, if any.
    find: Option<find::FindTask>,
    /// What has come in, for `/diagnostics`.
    heard: diagnostics::Heard,
}

/// Why the node cannot start with these parameters and this model.
#[derive(Debug, thiserror::Error)]
pub enum SetupError {
    #[error("parameter {0}")]
    Params(#[from] ParamError),
    #[error(transparent)]
    Estimator(#[from] EstimatorError),
    #[error("parameter label_map_path: {0}")]
    LabelMap(#[from] LabelMapError),
}

const WARN_EVERY: Duration = Duration::from_secs(5);

/// A detection frame stamped this many seconds or more before the last one decided on is taken
/// for a clock that jumped back, as simulated time does when a simulator resets, not for a late
/// frame (a detector's frames are not a second late on arrival): ordering starts over from the
/// new time.
const TIME_JUMP_BACK: f64 = 1.0;

impl NodeCore {
    pub fn new(params: NodeParams, model: Model) -> Result<Self, SetupError> {
        params.validate()?;
        let estimator = Arc::new(RegionEstimator::new(&model.srg, params.estimator_params())?);
        let rooms = Arc::new(RoomEstimator::new(&model.srg, RoomParams::default())?);
        let labels = match params.label_map_path.trim() {
            "" => LabelMap::default(),
            path => LabelMap::load(std::path::Path::new(path))?,
        };
        Ok(NodeCore {
            travelled: 0.0,
            stack: stack::StackInputs::new(LabelResolver::new(labels)),
            nav2: nav2::Nav2Goal::default(),
            find: None,
            heard: diagnostics::Heard::default(),
            budget: FrameBudget::new(params.max_frame_rate),
            over_budget: 0,
            params,
            model,
            estimator,
            rooms,
            navigator: None,
            target: None,
            pose: None,
            steps: 0.0,
            last: None,
            last_sent: None,
            last_decided: None,
            held: None,
            map: None,
            map_stamped: false,
            decided_stamp: Time::default(),
            episode_time_origin: None,
            episode_started: None,
            paused: false,
            drawn_frontiers: Vec::new(),
            warned: HashMap::new(),
            clock: Clock::system(),
        })
    }

    /// Stamps outputs with `clock` instead of the system clock (the node's time comes in with
    /// each call as an `Instant`; this is the ROS time it writes in headers).
    pub fn with_clock(mut self, clock: Clock) -> Self {
        self.clock = clock;
        self
    }

    /// The instant that bounds work and throttles warnings: `now`, or, when the node's time is
    /// simulated (and stands still while the simulation is paused, or runs faster than the
    /// wall), the wall clock's, so that max_frame_rate bounds CPU and warnings keep their pace.
    fn wall(&self, now: Instant) -> Instant {
        if self.clock.is_simulated() { Instant::now() } else { now }
    }

    pub fn params(&self) -> &NodeParams {
        &self.params
    }

    /// New parameter values, checked already: used from now on, the navigator's from the next
    /// episode (an episode keeps the settings it started with).
    pub fn set_params(&mut self, params: NodeParams) {
        if params.max_frame_rate != self.params.max_frame_rate {
            self.budget = FrameBudget::new(params.max_frame_rate);
        }
        self.params = params;
    }

    /// Whether a frame stamped `stamp` has what it needs: a pose at least as new; with
    /// `wait_for_map` (lockstep), the pose of exactly its time and a map at least as new.
    fn inputs_ready(&self, stamp: Time) -> bool {
        let Some(pose) = self.pose.as_ref().map(|p| p.stamp) else { return false };
        if !self.params.wait_for_map {
            return !is_after(stamp, pose);
        }
        // lockstep: the pose of exactly the frame's time, and a map at least as new, but not a
        // map from before a clock that jumped back (a world restarted mid-episode): that one
        // is stamped in the old time's future and would pass for the new frame's
        let map = self.map.as_ref().map(|(t, _)| *t).unwrap_or_default();
        let pose_ok = if stamp == Time::default() { true } else { pose == stamp };
        // (an unstamped map, stamped on arrival with this node's clock, says nothing of the time)
        let from_old_time = self.map_stamped && is_after(map, stamp) && map.as_secs_f64() - stamp.as_secs_f64() >= TIME_JUMP_BACK;
        pose_ok && !(self.params.use_map && (map == Time::default() || is_after(stamp, map) || from_old_time))
    }

    /// A map (nav_msgs/OccupancyGrid): checked and kept for the next decision. A held frame
    /// that it was waiting for is decided on now.
    pub fn on_map(&mut self, msg: OccupancyGridMsg, now: Instant) -> Vec<Output> {
        if !self.params.use_map {
            return Vec::new();
        }
        if let Some(out) = self.outside_map_frame(&msg.header.frame_id, "map", now) {
            return out;
        }
        let o = &msg.info.origin;
        let q = o.orientation;
        if !is_finite(o) {
            return self.warn("map", "dropped a map whose origin has a non-finite value".into(), now);
        }
        if (q.z.abs() > 1e-6 || q.x.abs() > 1e-6 || q.y.abs() > 1e-6) && q.w.abs() < 1.0 - 1e-6 {
            return self.warn(
                "map_rotated",
                "dropped a map whose origin is rotated: srgnav reads axis-aligned maps, as SLAM and map_server publish them".into(),
                now,
            );
        }
        let grid = OccupancyGrid {
            resolution: msg.info.resolution,
            origin: [o.position.x, o.position.y],
            width: msg.info.width,
            height: msg.info.height,
            data: msg.data,
        };
        if let Err(e) = grid.validate() {
            return self.warn("map", format!("dropped a map: {e}"), now);
        }
        self.map_stamped = msg.header.stamp != Time::default();
        let stamp = if self.map_stamped { msg.header.stamp } else { self.clock.now() };
        self.heard.maps.tick(now);
        self.map = Some((stamp, grid));
        self.release_held(now)
    }

    /// The warning for a `what` (a map, a map update) in a frame other than map_frame, which
    /// drops it; None when it is in map_frame or unframed.
    fn outside_map_frame(&mut self, frame_id: &str, what: &str, now: Instant) -> Option<Vec<Output>> {
        let frame = frame_id.trim_start_matches('/');
        if frame.is_empty() || frame == self.params.map_frame {
            return None;
        }
        let expected = self.params.map_frame.clone();
        Some(self.warn("map_frame", format!("dropped a {what} in frame `{frame}`: expected `{expected}`"), now))
    }

    /// A patch of the last full map (map_msgs/OccupancyGridUpdate on `<map>_updates`, as
    /// Nav2's costmaps send after their first full grid): written over it, restamped, and a
    /// held frame waiting for it is decided on. One before any full map, in another frame, or
    /// outside the map is dropped with a warning.
    pub fn on_map_update(&mut self, msg: &OccupancyGridUpdate, now: Instant) -> Vec<Output> {
        if !self.params.use_map {
            return Vec::new();
        }
        if let Some(out) = self.outside_map_frame(&msg.header.frame_id, "map update", now) {
            return out;
        }
        let Some((stamp, grid)) = self.map.as_mut() else {
            return self.warn("map_update", "dropped a map update: no full map to apply it to yet".into(), now);
        };
        let patch = GridPatch { x: msg.x, y: msg.y, width: msg.width, height: msg.height, data: msg.data.clone() };
        if let Err(e) = grid.apply(&patch) {
            return self.warn("map_update", format!("dropped a map update: {e}"), now);
        }
        if msg.header.stamp != Time::default() {
            *stamp = msg.header.stamp;
        }
        self.heard.maps.tick(now);
        self.release_held(now)
    }

    /// Decides on the held frame once its inputs are there.
    fn release_held(&mut self, now: Instant) -> Vec<Output> {
        match self.held.take() {
            Some((frame, arrived)) if now.duration_since(arrived).as_secs_f64() > self.params.pose_timeout => {
                self.decide_or_drop(&frame, now)
            }
            Some((frame, _)) if self.inputs_ready(frame.header.stamp) => self.on_detections(&frame, now),
            held => {
                self.held = held;
                Vec::new()
            }
        }
    }

    fn warn(&mut self, kind: &'static str, text: String, now: Instant) -> Vec<Output> {
        let now = self.wall(now);
        match self.warned.get(kind) {
            Some(at) if now.duration_since(*at) < WARN_EVERY => Vec::new(),
            _ => {
                self.warned.insert(kind, now);
                vec![Output::Warn(text)]
            }
        }
    }

    /// A new target starts an episode; an empty one cancels. The target of the episode under
    /// way, sent again (a latched or periodic publisher), changes nothing.
    pub fn on_target(&mut self, target: &str, now: Instant) -> Vec<Output> {
        let target = target.trim();
        if self.navigator.is_some() && self.target.as_deref() == Some(target) {
            return Vec::new();
        }
        let why = if target.is_empty() {
            "cancelled by an empty target on the target topic"
        } else {
            "superseded by a target on the target topic"
        };
        let mut out = self.end_find(FindStatus::Aborted, Err(find::Failure::new(FindObjectResult::PREEMPTED, why)));
        out.extend(self.start_episode(target, None, now));
        out
    }

    /// Starts an episode for `target` (empty: none), with a step budget of its own or the
    /// node's; the Nav2 goal of the one before is cancelled.
    fn start_episode(&mut self, target: &str, max_steps: Option<u32>, now: Instant) -> Vec<Output> {
        let mut out: Vec<Output> = self.cancel_navigation().into_iter().collect();
        self.travelled = 0.0;
        self.steps = 0.0;
        self.last = None;
        self.held = None;
        self.decided_stamp = Time::default();
        self.episode_time_origin = None;
        self.paused = false;
        self.episode_started = None;
        // decisions on the timer only after the episode's first, which waits for a frame
        self.last_decided = None;
        // the episode's steps count from its first pose: a simulator that puts the robot at a
        // new start must not be charged for the jump, nor decided for from the old end
        self.pose = None;
        if target.is_empty() {
            self.navigator = None;
            self.target = None;
            out.extend([Output::Info("target cleared: idle".into()), Output::Status("idle".into())]);
            return out;
        }
        let (labeler, chooser): (Box<dyn RegionLabeler>, Box<dyn RegionChooser>) = match self.params.policy.as_str() {
            // a target the model does not know is sought by frontier exploration
            "srgnav" => {
                let chooser = UtilityChooser::from_model(&self.model, RoomModel::region_labels(&*self.rooms), target, false);
                (Box::new(self.rooms.clone()), Box::new(chooser))
            }
            _ => match EmbeddingChooser::new(&Ranker::from_model(&self.model, self.estimator.region_labels()), target) {
                Some(chooser) => (Box::new(self.estimator.clone()), Box::new(chooser)),
                None => {
                    self.navigator = None;
                    self.target = None;
                    out.extend(self.warn("target", self.unknown_target(target), now));
                    return out;
                }
            },
        };
        let mut params = self.params.navigator_params(&self.model.verification());
        params.max_steps = max_steps.unwrap_or(params.max_steps);
        let v = &params.verification;
        let stop_rule = format!(
            "a stop needs {} sightings from {} places, {} decisions in reach to confirm",
            v.min_sightings, v.min_viewpoints, v.close_look_decisions
        );
        match Navigator::new(target, labeler, chooser, params) {
            Ok(navigator) => {
                self.navigator = Some(navigator);
                self.target = Some(target.to_string());
                self.episode_started = Some(now);
                // the first decision waits for the episode's first pose and frame
                out.extend([
                    Output::Info(format!("new episode: find a {target} ({stop_rule})")),
                    Output::Status(format!("searching for a {target}")),
                ]);
                if !self.model.object_labels.iter().any(|l| l == target) {
                    out.push(Output::Info(format!("the model does not know `{target}`: exploring for it by frontiers")));
                }
            }
            Err(e) => out.extend(self.warn("target", format!("cannot start an episode for `{target}`: {e}"), now)),
        }
        out
    }

    /// Why a target cannot be sought, when the policy needs the model to know it.
    fn unknown_target(&self, target: &str) -> String {
        let known = self.model.object_labels.join(", ");
        format!("unknown target `{target}`: the model knows {known}; staying idle")
    }

    /// Whether an episode for `target` can start: the paper's policy needs a class the model knows.
    fn can_seek(&self, target: &str) -> Result<(), String> {
        let known = self.model.object_labels.iter().any(|l| l == target);
        if self.params.policy == "paper" && !known { Err(self.unknown_target(target)) } else { Ok(()) }
    }

    /// A robot pose in the map frame, stamped when it was measured. A held detection frame
    /// that this pose is not older than is decided on now.
    pub fn on_pose(&mut self, stamp: Time, pose: &Pose, now: Instant) -> Vec<Output> {
        let (p, q) = (pose.position, pose.orientation);
        if !is_finite(pose) {
            return self.warn("pose", "dropped a pose with a non-finite value".into(), now);
        }
        let orientation = q.rotation();
        let position = [p.x, p.y, p.z];
        if let Some(previous) = &self.pose {
            let moved = (position[0] - previous.position[0]).hypot(position[1] - previous.position[1]);
            let turned = previous.orientation.angle_to(&orientation);
            self.steps += StepModel::default().steps_for_motion(moved, turned);
            self.travelled += moved;
        }
        self.heard.poses.tick(now);
        let gap = self.pose.as_ref().map(|p| now.saturating_duration_since(p.received));
        self.pose = Some(PoseSample { stamp, position, orientation, received: now });
        let mut out = self.resume(gap);
        out.extend(self.release_held(now));
        out
    }

    /// Poses are back after a pause: said once. The last goal goes out again with the next
    /// keep-alive (within `keepalive_period`), or sooner with the next decision that changes it.
    fn resume(&mut self, gap: Option<Duration>) -> Vec<Output> {
        if !std::mem::take(&mut self.paused) {
            return Vec::new();
        }
        let after = gap.map_or_else(|| "for the first time".to_string(), |g| format!("after {:.1} s", g.as_secs_f64()));
        let text = format!("poses are back from {} {after}: resuming", self.pose_source());
        vec![Output::Info(text.clone()), Output::Status(text)]
    }

    /// Where poses come from, as said in warnings and status.
    fn pose_source(&self) -> String {
        match self.params.pose_type.as_str() {
            "tf" => format!("tf (`{}` -> `{}`)", self.params.map_frame, self.params.robot_frame),
            _ => format!("`{}`", self.params.pose_topic),
        }
    }

    /// An episode whose poses stopped (none for `pose_timeout`, or none since its target) is
    /// paused: goals stop, keep-alives included, and the status says why, once.
    fn pause_without_poses(&mut self, now: Instant) -> Option<Vec<Output>> {
        let started = self.episode_started.filter(|_| self.navigator.is_some())?;
        let since = self.pose.as_ref().map_or(started, |p| p.received);
        let quiet = now.saturating_duration_since(since).as_secs_f64();
        if quiet <= self.params.pose_timeout {
            return None;
        }
        if std::mem::replace(&mut self.paused, true) {
            return Some(Vec::new());
        }
        let (source, timeout) = (self.pose_source(), self.params.pose_timeout);
        let text = format!("paused: no pose from {source} for {quiet:.1} s (pose_timeout {timeout} s); no goals until poses return");
        let mut out = self.warn("paused", text.clone(), now);
        out.push(Output::Status(text));
        // without a pose the robot must not go on driving to the last goal
        out.extend(self.cancel_navigation());
        Some(out)
    }

    /// A frame of detections from `publisher`: dropped, before any check, memory or decision,
    /// when over the publisher's budget (`max_frame_rate`), else as [`NodeCore::on_detections`].
    /// (DDS has decoded it by then.)
    pub fn on_detections_from(&mut self, publisher: PublisherId, msg: &DetectedObjectArray, now: Instant) -> Vec<Output> {
        match self.admit(publisher, now) {
            Ok(()) => self.on_detections(msg, now),
            Err(out) => out,
        }
    }

    /// Whether a frame from `publisher` is within its budget; the warning when not.
    fn admit(&mut self, publisher: PublisherId, now: Instant) -> Result<(), Vec<Output>> {
        self.heard.detections.tick(now);
        if self.budget.admits(publisher, self.wall(now)) {
            return Ok(());
        }
        self.over_budget += 1;
        let (dropped, rate) = (self.over_budget, self.params.max_frame_rate);
        let out = self.warn(
            "flood",
            format!("dropped {dropped} detection frames from a publisher sending more than max_frame_rate ({rate} Hz)"),
            now,
        );
        if !out.is_empty() {
            self.over_budget = 0;
        }
        Err(out)
    }

    /// A frame of detections: moved to the map frame, checked, and decided on. A frame with no
    /// recent pose, or stamped later than the latest pose (or map, with `wait_for_map`), waits
    /// up to `pose_timeout` for them.
    pub fn on_detections(&mut self, msg: &DetectedObjectArray, now: Instant) -> Vec<Output> {
        let (stamp, last_stamp) = (msg.header.stamp, self.decided_stamp);
        // a frame sent again (its answer was lost, even the one that ended the episode) is
        // answered again, not decided twice: a second decision at the same place would count
        // as a decision without progress
        if stamp != Time::default() && stamp == last_stamp {
            return match &self.last {
                Some(last) if self.params.publish_every_decision => vec![Output::Subgoal(last.clone())],
                _ => Vec::new(),
            };
        }
        if self.navigator.is_none() {
            return Vec::new();
        }
        let jumped_back = match is_after(last_stamp, stamp).then(|| last_stamp.as_secs_f64() - stamp.as_secs_f64()) {
            Some(back) if back < TIME_JUMP_BACK => {
                return self.warn("order", "dropped a detection frame stamped before the last one decided on".into(), now);
            }
            // taken for a new time base: said once the frame is decided on (then later frames follow it)
            jumped => jumped,
        };
        let frame = msg.header.frame_id.trim_start_matches('/');
        let in_robot_frame = frame == self.params.robot_frame;
        if !in_robot_frame && frame != self.params.map_frame && !frame.is_empty() {
            let (map, robot) = (self.params.map_frame.clone(), self.params.robot_frame.clone());
            return self.warn("frame", format!("dropped detections in frame `{frame}`: expected `{map}` or `{robot}`"), now);
        }
        // the pose (and map) of the frame's time may still be on its way (other topics): wait
        if !self.pose_fresh(now) || !self.inputs_ready(msg.header.stamp) {
            return self.hold(msg, now);
        }
        let mut out = self.decide_on(msg, now);
        if let Some(back) = jumped_back.filter(|_| self.decided_stamp == stamp) {
            let text =
                format!("the detections' clock jumped back {back:.1} s (a simulated-time reset?): frames are ordered from the new time on");
            out.extend(self.warn("time_jump", text, now));
        }
        out
    }

    /// Holds a frame until its pose (and map) come. One frame is held at a time: an older one is
    /// decided on with the pose there is; the same frame again keeps its place and its wait.
    fn hold(&mut self, msg: &DetectedObjectArray, now: Instant) -> Vec<Output> {
        match self.held.take() {
            Some((same, since)) if same.header.stamp == msg.header.stamp => {
                self.held = Some((msg.clone(), since));
                Vec::new()
            }
            older => {
                self.held = Some((msg.clone(), now));
                older.map_or_else(Vec::new, |(older, _)| self.decide_or_drop(&older, now))
            }
        }
    }

    /// Whether a pose had come within `pose_timeout` before `at`.
    fn pose_fresh(&self, at: Instant) -> bool {
        self.pose.as_ref().is_some_and(|p| at.saturating_duration_since(p.received).as_secs_f64() <= self.params.pose_timeout)
    }

    /// A frame that waited as long as it may: decided on with the pose there is, or dropped when
    /// there is no recent one.
    fn decide_or_drop(&mut self, msg: &DetectedObjectArray, now: Instant) -> Vec<Output> {
        if self.paused {
            return Vec::new(); // said when the pause began
        }
        // a lockstep simulator re-sends a frame it gets no answer to: deciding it with another
        // time's map or pose would make a decision the simulator never had in view
        if self.params.wait_for_map && !self.inputs_ready(msg.header.stamp) {
            return self.warn("unsynced", "dropped a frame whose pose or map did not come within pose_timeout (wait_for_map)".into(), now);
        }
        // a pose within pose_timeout of now, not only of the frame's arrival: a frame must not be
        // decided on (and a goal sent) from a pose the pause is about to say is gone
        if self.pose_fresh(now) {
            self.decide_on(msg, now)
        } else {
            self.warn("stale", "dropped detections: no pose received recently (see pose_timeout)".into(), now)
        }
    }

    /// Decides on a frame whose pose is known.
    fn decide_on(&mut self, msg: &DetectedObjectArray, now: Instant) -> Vec<Output> {
        let mut out = Vec::new();
        let frame = msg.header.frame_id.trim_start_matches('/');
        let in_robot_frame = frame == self.params.robot_frame;
        let cap = self.params.max_detections_per_message as usize;
        if msg.objects.len() > cap {
            out.extend(self.warn(
                "cap",
                format!("a detection message held {} objects; reading the first {cap} (max_detections_per_message)", msg.objects.len()),
                now,
            ));
        }
        let Some(pose) = self.pose.as_ref() else { return out };
        let (orientation, origin) = (pose.orientation, Vector3::from(pose.position));
        let (mut detections, mut broken, mut unknown) = (Vec::new(), 0usize, 0usize);
        for o in msg.objects.iter().take(cap) {
            let p = Vector3::new(o.position.x, o.position.y, o.position.z);
            if !(p.iter().all(|c| c.is_finite()) && o.confidence.is_finite()) {
                broken += 1;
                continue;
            }
            if !(self.estimator.knows_object(&o.label) || self.target.as_deref() == Some(o.label.as_str())) {
                unknown += 1;
                continue;
            }
            let confidence = (o.confidence >= 0.0).then_some(f64::from(o.confidence).min(1.0));
            if confidence.is_some_and(|c| c < self.params.min_confidence) {
                continue;
            }
            let map = if in_robot_frame { orientation * p + origin } else { p };
            detections.push(Detection { label: o.label.clone(), position: [map.x, map.y, map.z], confidence });
        }
        if unknown > 0 {
            out.extend(self.warn("unknown", format!("ignored {unknown} detected objects of classes the model does not know"), now));
        }
        if broken > 0 {
            out.extend(self.warn("objects", format!("dropped {broken} detected objects with non-finite values"), now));
            if detections.is_empty() {
                return out; // nothing usable and something broken: a bad message, not a frame
            }
        }
        // objects of unknown classes only: a frame like any other, in which nothing useful was seen
        self.decided_stamp = msg.header.stamp;
        let stamp = if msg.header.stamp == Time::default() { self.clock.now() } else { msg.header.stamp };
        out.extend(self.decide(&detections, stamp, now));
        out
    }

    /// Re-publishes the current subgoal when it has not been sent for `keepalive_period`, and
    /// decides on a held frame whose pose has not come within `pose_timeout`.
    pub fn on_tick(&mut self, now: Instant) -> Vec<Output> {
        // a FindObject goal's time runs out whether or not poses come
        if let Some(ended) = self.time_budget_used(now) {
            return ended;
        }
        // a FindObject client hears of the episode at a steady rate, paused or not
        let feedback = self.find_feedback_due(now);
        if let Some(mut out) = self.pause_without_poses(now) {
            // the pose a held frame waits for is not coming: nothing is decided while paused
            self.held = None;
            out.extend(feedback);
            return out;
        }
        let mut out = self.retry_or_drop_untransformed(now);
        out.extend(feedback);
        if let Some((_, since)) = &self.held
            && now.duration_since(*since).as_secs_f64() > self.params.pose_timeout
        {
            let (frame, _) = self.held.take().expect("checked");
            out.extend(self.decide_or_drop(&frame, now));
            return out;
        }
        if self.decision_due(now) {
            // no detection frame for a planner period: decide on what is known, so that a silent
            // detector does not leave the robot parked at a goal it reached
            let stamp = self.clock.now();
            out.extend(self.decide(&[], stamp, now));
        }
        let due = self.last_sent.is_none_or(|t| now.duration_since(t).as_secs_f64() >= self.params.keepalive_period);
        if let (Some(last), true) = (&self.last, due) {
            self.last_sent = Some(now);
            let subgoal = stamped(last.clone(), self.clock.now());
            out.push(Output::Subgoal(subgoal.clone()));
            if [RegionSubgoal::EXPLORING, RegionSubgoal::FRONTIER, RegionSubgoal::APPROACHING].contains(&subgoal.mode) {
                out.extend(self.send_goal(subgoal.goal));
            }
        }
        out
    }

    /// Whether a decision on the timer is due: an episode runs, the pose is fresh, nothing is
    /// paused or held, and the navigator has not decided for a planner period.
    fn decision_due(&self, now: Instant) -> bool {
        let f = self.params.planner_frequency;
        let period_passed = self.last_decided.is_some_and(|t| now.duration_since(t).as_secs_f64() * f >= 1.0);
        f > 0.0
            && !self.params.wait_for_map
            && self.navigator.is_some()
            && !self.paused
            && self.held.is_none()
            && self.pose_fresh(now)
            && period_passed
    }

    /// Decides on the detections of the frame stamped `stamp`; the subgoal carries that stamp.
    fn decide(&mut self, detections: &[Detection], stamp: Time, now: Instant) -> Vec<Output> {
        if self.navigator.is_none() || self.pose.is_none() {
            return Vec::new();
        }
        // ROS time is the frame's stamp (the clock's, for an unstamped frame): in lockstep the
        // simulator's, so that progress is timed as in process
        let time = if stamp == Time::default() { self.clock.now() } else { stamp };
        let seconds = time.seconds_since(*self.episode_time_origin.get_or_insert(time));
        let (Some(navigator), Some(pose)) = (self.navigator.as_mut(), self.pose.as_ref()) else { return Vec::new() };
        self.last_decided = Some(now);
        let map = if self.params.use_map { self.map.as_ref().map(|(_, grid)| grid) } else { None };
        let observation = crate::navigator::Observation { position: pose.position, detections, steps: self.steps as u32, seconds, map };
        let decision = navigator.decide(&observation);
        let header = Header { stamp, frame_id: self.params.map_frame.clone() };
        let subgoal = to_subgoal(&decision, navigator.target(), header, navigator);
        let changed = self.last.as_ref().is_none_or(|last| differs(last, &subgoal));
        let mut out = Vec::new();
        if changed || self.params.publish_every_decision {
            out.push(Output::Subgoal(subgoal.clone()));
        }
        // Nav2 gets every goal that moved from the one it has (send_goal judges); goal_pose only
        // a changed one
        let to_nav2 = self.params.goal_interface == "navigate_to_pose";
        if decision.goal.is_some() && (changed || to_nav2) {
            out.extend(self.send_goal(subgoal.goal.clone()));
        }
        if changed {
            out.push(Output::Status(format!("{}: {}", mode_name(subgoal.mode), subgoal.explanation)));
            out.push(Output::Regions(region_markers(&subgoal)));
            out.extend(self.find_feedback(&subgoal, now));
            self.last_sent = Some(now);
        }
        let drawn: Vec<[f64; 2]> = decision.frontiers.iter().map(|f| f.centroid).collect();
        if drawn != self.drawn_frontiers {
            out.push(Output::Frontiers(frontier_markers(&decision.frontiers, &subgoal.header)));
            self.drawn_frontiers = drawn;
        }
        if matches!(decision.mode, Mode::Reached | Mode::GaveUp) {
            out.push(Output::Info(format!("episode over: {}", decision.explanation)));
            self.navigator = None;
            self.paused = false;
            out.extend(self.cancel_navigation());
            let (status, ending) = match decision.evidence {
                Some(evidence) => (FindStatus::Succeeded, Ok((evidence, decision.explanation.clone()))),
                None => {
                    let code = if decision.mode == Mode::GaveUp { FindObjectResult::STEP_BUDGET_USED } else { FindObjectResult::UNKNOWN };
                    (FindStatus::Aborted, Err(find::Failure::new(code, decision.explanation.clone())))
                }
            };
            out.extend(self.end_find(status, ending));
        }
        self.last = Some(subgoal);
        out
    }
}

/// Whether every number of a pose is finite.
fn is_finite(pose: &Pose) -> bool {
    let (p, q) = (pose.position, pose.orientation);
    [p.x, p.y, p.z, q.x, q.y, q.z, q.w].iter().all(|v| v.is_finite())
}

fn differs(a: &RegionSubgoal, b: &RegionSubgoal) -> bool {
    let (p, q) = (a.goal.pose.position, b.goal.pose.position);
    a.mode != b.mode || a.region != b.region || a.look_around != b.look_around || (p.x - q.x).hypot(p.y - q.y) > 0.25
}

/// Whether `a` is a later time than `b`; an unset (zero) stamp is never later nor earlier.
fn is_after(a: Time, b: Time) -> bool {
    a != Time::default() && b != Time::default() && (a.sec, a.nanosec) > (b.sec, b.nanosec)
}

fn mode_of(mode: Mode) -> u8 {
    match mode {
        Mode::Exploring => RegionSubgoal::EXPLORING,
        Mode::Searching => RegionSubgoal::SEARCHING,
        Mode::Approaching => RegionSubgoal::APPROACHING,
        Mode::Reached => RegionSubgoal::REACHED,
        Mode::GaveUp => RegionSubgoal::GAVE_UP,
        Mode::Frontier => RegionSubgoal::FRONTIER,
        Mode::Exhausted => RegionSubgoal::EXHAUSTED,
    }
}

pub fn mode_name(mode: u8) -> &'static str {
    match mode {
        RegionSubgoal::EXPLORING => "exploring",
        RegionSubgoal::SEARCHING => "searching",
        RegionSubgoal::APPROACHING => "approaching",
        RegionSubgoal::REACHED => "reached",
        RegionSubgoal::GAVE_UP => "gave_up",
        RegionSubgoal::FRONTIER => "frontier",
        RegionSubgoal::EXHAUSTED => "exhausted",
        _ => "idle",
    }
}

fn to_subgoal(decision: &Decision, target: &str, header: Header, navigator: &Navigator) -> RegionSubgoal {
    let goal = decision.goal.unwrap_or_default();
    let memory = navigator.memory().objects();
    RegionSubgoal {
        header: header.clone(),
        target: target.to_string(),
        region: decision.region.clone().unwrap_or_default(),
        goal: PoseStamped {
            header,
            pose: Pose { position: Point { x: goal[0], y: goal[1], z: goal[2] }, orientation: yaw(decision.facing.unwrap_or(0.0)) },
        },
        candidates: decision
            .candidates
            .iter()
            .map(|c| RegionEstimate {
                label: c.label.clone(),
                probability: c.confidence as f32,
                centroid: Point { x: c.centroid[0], y: c.centroid[1], z: c.centroid[2] },
                score: c.score as f32,
                evidence: c.members.iter().filter_map(|&m| memory.get(m).map(|o| o.label.clone())).collect(),
            })
            .collect(),
        mode: mode_of(decision.mode),
        look_around: decision.look_around,
        explanation: decision.explanation.clone(),
    }
}

/// The rotation by `heading` about z: Nav2's goal checker turns the robot to it at the goal.
fn yaw(heading: f64) -> Quaternion {
    let (s, c) = (heading / 2.0).sin_cos();
    Quaternion { x: 0.0, y: 0.0, z: s, w: c }
}

fn stamped(mut subgoal: RegionSubgoal, now: Time) -> RegionSubgoal {
    subgoal.header.stamp = now;
    subgoal.goal.header.stamp = subgoal.header.stamp;
    subgoal
}
