//! The `srgnav_msgs/FindObject` action's side of an episode: a goal starts one (with its own
//! step and time budgets), feedback follows each new decision and comes at least every
//! [`FEEDBACK_PERIOD`], and the result says how it ended, with a Nav2-style error code. The
//! action's DDS side is in `run`.

use super::{NodeCore, Output};
use crate::navigator::Evidence;
use crate::ros::msgs::{
    DurationMsg, FindObjectFeedback, FindObjectGoal, FindObjectResult, Header, Point, PointStamped, Pose, PoseStamped, RegionSubgoal,
};
use std::time::{Duration, Instant};

/// Feedback comes at least this often while a goal runs (s): a client sees the robot's
/// progress between decisions, as Nav2's navigators send theirs on every tick.
pub const FEEDBACK_PERIOD: f64 = 1.0;

/// Why a FindObject goal ended without the target, as the result's error code and message.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Failure {
    pub code: u16,
    pub message: String,
}

impl Failure {
    pub(super) fn new(code: u16, message: impl Into<String>) -> Self {
        Failure { code, message: message.into() }
    }
}

/// How a FindObject goal ended, as its action status.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FindStatus {
    Succeeded,
    Aborted,
    Canceled,
}

/// A FindObject goal's end: its status and its result.
#[derive(Clone, Debug, PartialEq)]
pub struct FindEnd {
    pub status: FindStatus,
    pub result: FindObjectResult,
}

/// The FindObject goal the episode under way serves.
#[derive(Clone, Debug)]
pub(super) struct FindTask {
    started: Instant,
    max_seconds: Option<f64>,
    /// When feedback last went out.
    fed_back: Instant,
}

impl NodeCore {
    /// A FindObject goal: its episode starts at once (ending any before it, a FindObject goal
    /// under way included, which is aborted), or it is refused with the reason.
    pub fn on_find_object(&mut self, goal: &FindObjectGoal, now: Instant) -> Result<Vec<Output>, String> {
        let target = goal.target.trim();
        if target.is_empty() {
            return Err("the goal's target is empty".into());
        }
        let allowance = goal.time_allowance;
        if allowance.sec < 0 || allowance.nanosec >= 1_000_000_000 {
            return Err(format!("time_allowance must be a duration >= 0, got {} s {} ns", allowance.sec, allowance.nanosec));
        }
        self.can_seek(target)?;
        let preempted = Failure::new(FindObjectResult::PREEMPTED, "preempted by a new FindObject goal");
        let mut out = self.end_find(FindStatus::Aborted, Err(preempted));
        // a goal for the target of the episode under way starts it anew, with the goal's budgets
        self.navigator = None;
        out.extend(self.start_episode(target, (goal.max_steps > 0).then_some(goal.max_steps), now));
        if self.navigator.is_none() {
            return Err(format!("cannot start an episode for `{target}`"));
        }
        let seconds = f64::from(allowance.sec) + f64::from(allowance.nanosec) * 1e-9;
        let max_seconds = (seconds > 0.0).then_some(seconds);
        self.find = Some(FindTask { started: now, max_seconds, fed_back: now });
        Ok(out)
    }

    /// The FindObject goal under way is cancelled: the episode and its Nav2 goal stop.
    pub fn on_find_object_cancel(&mut self, now: Instant) -> Vec<Output> {
        if self.find.is_none() {
            return Vec::new();
        }
        let mut out = self.end_find(FindStatus::Canceled, Err(Failure::new(FindObjectResult::NONE, "canceled")));
        out.extend(self.start_episode("", None, now));
        out
    }

    /// The node is deactivated (lifecycle): the episode under way, a FindObject goal's
    /// included (aborted: no client asked), and its Nav2 goal stop.
    pub fn on_deactivate(&mut self, now: Instant) -> Vec<Output> {
        let deactivated = Failure::new(FindObjectResult::DEACTIVATED, "the node was deactivated");
        let mut out = self.end_find(FindStatus::Aborted, Err(deactivated));
        out.extend(self.start_episode("", None, now));
        out
    }

    /// Whether a FindObject goal is under way.
    pub fn finding(&self) -> bool {
        self.find.is_some()
    }

    /// Ends the FindObject goal under way, if any, with this status and result: the instance
    /// stopped at, with the evidence the stop rests on and how it was reached, or why it failed.
    pub(super) fn end_find(&mut self, status: FindStatus, ending: Result<(Evidence, String), Failure>) -> Vec<Output> {
        if self.find.take().is_none() {
            return Vec::new();
        }
        let mut result = FindObjectResult { steps: self.steps as u32, distance_travelled: self.travelled, ..FindObjectResult::default() };
        match ending {
            Ok((e, explanation)) => {
                let [x, y, z] = e.position;
                result.found = true;
                result.position = PointStamped {
                    header: Header { stamp: self.clock.now(), frame_id: self.params.map_frame.clone() },
                    point: Point { x, y, z },
                };
                (result.sightings, result.viewpoints, result.confidence_sum) = (e.sightings, e.viewpoints, e.confidence);
                result.explanation = explanation;
            }
            Err(failure) => {
                result.error_code = failure.code;
                result.explanation.clone_from(&failure.message);
                if failure.code != FindObjectResult::NONE {
                    result.error_msg = failure.message;
                }
            }
        }
        vec![Output::FindEnded(FindEnd { status, result })]
    }

    /// The episode of a FindObject goal whose time is up gives up.
    pub(super) fn time_budget_used(&mut self, now: Instant) -> Option<Vec<Output>> {
        let task = self.find.as_ref()?;
        let (elapsed, limit) = (now.saturating_duration_since(task.started).as_secs_f64(), task.max_seconds?);
        if elapsed <= limit {
            return None;
        }
        let text = format!("gave up: the goal's time allowance of {limit} s is used");
        let mut out = self.end_find(FindStatus::Aborted, Err(Failure::new(FindObjectResult::TIME_BUDGET_USED, text.clone())));
        out.extend(self.start_episode("", None, now));
        out.push(Output::Status(text));
        Some(out)
    }

    /// Feedback for a new decision, when a FindObject goal is under way.
    pub(super) fn find_feedback(&mut self, subgoal: &RegionSubgoal, now: Instant) -> Option<Output> {
        let task = self.find.as_mut()?;
        task.fed_back = now;
        let navigation_time = duration_msg(now.saturating_duration_since(task.started));
        let current_pose = match &self.pose {
            Some(p) => {
                let [x, y, z] = p.position;
                PoseStamped {
                    header: Header { stamp: p.stamp, frame_id: self.params.map_frame.clone() },
                    pose: Pose { position: Point { x, y, z }, orientation: p.orientation.into() },
                }
            }
            None => PoseStamped::default(),
        };
        Some(Output::FindFeedback(FindObjectFeedback {
            current_pose,
            navigation_time,
            distance_travelled: self.travelled,
            steps: self.steps as u32,
            objects_seen: self.navigator.as_ref().map_or(0, |n| n.memory().objects().len() as u32),
            mode: subgoal.mode,
            goal: subgoal.goal.clone(),
            candidates: subgoal.candidates.clone(),
            explanation: subgoal.explanation.clone(),
        }))
    }

    /// Feedback on the timer, when none went out for [`FEEDBACK_PERIOD`].
    pub(super) fn find_feedback_due(&mut self, now: Instant) -> Option<Output> {
        let due = self.find.as_ref()?.fed_back + Duration::from_secs_f64(FEEDBACK_PERIOD) <= now;
        // before the first decision: idle, and said so
        let subgoal = self.last.clone().unwrap_or_else(|| RegionSubgoal {
            mode: RegionSubgoal::IDLE,
            explanation: "no decision yet: waiting for a pose and detections".into(),
            ..RegionSubgoal::default()
        });
        if due { self.find_feedback(&subgoal, now) } else { None }
    }
}

fn duration_msg(d: Duration) -> DurationMsg {
    DurationMsg { sec: i32::try_from(d.as_secs()).unwrap_or(i32::MAX), nanosec: d.subsec_nanos() }
}
