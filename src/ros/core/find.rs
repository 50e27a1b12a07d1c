//! The `srgnav_msgs/FindObject` action's side of an episode: a goal starts one (with its own
//! step and time budgets), feedback follows each new decision, and the result says how it
//! ended. The action's DDS side is in `run`.

use super::{NodeCore, Output};
use crate::navigator::Evidence;
use crate::ros::msgs::{FindObjectFeedback, FindObjectGoal, FindObjectResult, Header, Point, PointStamped, RegionSubgoal};
use std::time::Instant;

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
}

impl NodeCore {
    /// A FindObject goal: its episode starts at once (ending any before it, a FindObject goal
    /// under way included, which is aborted), or it is refused with the reason.
    pub fn on_find_object(&mut self, goal: &FindObjectGoal, now: Instant) -> Result<Vec<Output>, String> {
        let target = goal.target.trim();
        if target.is_empty() {
            return Err("the goal's target is empty".into());
        }
        if !(goal.max_seconds.is_finite() && goal.max_seconds >= 0.0) {
            return Err(format!("max_seconds must be a number >= 0, got {}", goal.max_seconds));
        }
        self.can_seek(target)?;
        let mut out = self.end_find(FindStatus::Aborted, None, "preempted by a new FindObject goal".into());
        // a goal for the target of the episode under way starts it anew, with the goal's budgets
        self.navigator = None;
        out.extend(self.start_episode(target, (goal.max_steps > 0).then_some(goal.max_steps), now));
        if self.navigator.is_none() {
            return Err(format!("cannot start an episode for `{target}`"));
        }
        let max_seconds = (goal.max_seconds > 0.0).then_some(f64::from(goal.max_seconds));
        self.find = Some(FindTask { started: now, max_seconds });
        Ok(out)
    }

    /// The FindObject goal under way is cancelled: the episode and its Nav2 goal stop.
    pub fn on_find_object_cancel(&mut self, now: Instant) -> Vec<Output> {
        if self.find.is_none() {
            return Vec::new();
        }
        let mut out = self.end_find(FindStatus::Canceled, None, "canceled".into());
        out.extend(self.start_episode("", None, now));
        out
    }

    /// The node is deactivated (lifecycle): the episode under way, a FindObject goal's
    /// included (aborted: no client asked), and its Nav2 goal stop.
    pub fn on_deactivate(&mut self, now: Instant) -> Vec<Output> {
        let mut out = self.end_find(FindStatus::Aborted, None, "the node was deactivated".into());
        out.extend(self.start_episode("", None, now));
        out
    }

    /// Whether a FindObject goal is under way.
    pub fn finding(&self) -> bool {
        self.find.is_some()
    }

    /// Ends the FindObject goal under way, if any, with this status and result; `found`: the
    /// instance stopped at, with the evidence the stop rests on.
    pub(super) fn end_find(&mut self, status: FindStatus, found: Option<Evidence>, explanation: String) -> Vec<Output> {
        if self.find.take().is_none() {
            return Vec::new();
        }
        let mut result = FindObjectResult {
            found: found.is_some(),
            steps: self.steps as u32,
            distance_travelled: self.travelled,
            explanation,
            ..FindObjectResult::default()
        };
        if let Some(e) = found {
            let [x, y, z] = e.position;
            result.position = PointStamped {
                header: Header { stamp: (self.clock)(), frame_id: self.params.map_frame.clone() },
                point: Point { x, y, z },
            };
            (result.sightings, result.viewpoints, result.confidence_sum) = (e.sightings, e.viewpoints, e.confidence);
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
        let text = format!("gave up: the goal's time budget of {limit} s is used");
        let mut out = self.end_find(FindStatus::Aborted, None, text.clone());
        out.extend(self.start_episode("", None, now));
        out.push(Output::Status(text));
        Some(out)
    }

    /// Feedback for a new decision, when a FindObject goal is under way.
    pub(super) fn find_feedback(&self, subgoal: &RegionSubgoal) -> Option<Output> {
        self.find.as_ref()?;
        Some(Output::FindFeedback(FindObjectFeedback {
            mode: subgoal.mode,
            goal: subgoal.goal.clone(),
            candidates: subgoal.candidates.clone(),
            steps: self.steps as u32,
            explanation: subgoal.explanation.clone(),
        }))
    }
}
