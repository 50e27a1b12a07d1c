//! Goals through Nav2's `navigate_to_pose` action, and what Nav2's answers tell the navigator:
//! a rejected or aborted goal is unreachable, a succeeded one is reached, and the feedback's
//! `distance_remaining` measures progress for stall detection. The action's DDS side is in
//! `run`; here each goal is known by its number.

use super::{NodeCore, Output};
use crate::navigator::{NEW_NAV2_GOAL, Nav2Answer};
use crate::ros::msgs::{PoseStamped, RegionSubgoal};
use std::time::Instant;

/// What Nav2 did with a goal.
#[derive(Clone, Debug, PartialEq)]
pub enum NavOutcome {
    /// Refused by Nav2.
    Rejected(String),
    Succeeded,
    Aborted {
        error_code: u16,
        error_msg: String,
    },
    /// Cancelled, by us or another client.
    Canceled,
    /// No server answered, or its answer was lost: not the goal's fault.
    Unavailable(String),
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum State {
    Sent,
    Accepted,
    Reached,
    Failed,
}

/// The NavigateToPose goal last sent.
#[derive(Clone, Debug, Default)]
pub(super) struct Nav2Goal {
    sent: u64,
    current: Option<(u64, [f64; 2], State)>,
    /// The goal last published on `goal_pose`: bt_navigator starts a new NavigateToPose goal
    /// for every message, so the same goal is not published twice, but to a subscriber that
    /// joined since (bt_navigator's subscription is volatile: it hears no latched goal).
    published: Option<PoseStamped>,
}

impl NodeCore {
    /// A goal in the configured way: on `goal_pose`, or as a NavigateToPose goal unless Nav2
    /// has this goal already (sent, under way, reached, or refused: the navigator chooses
    /// another).
    pub(super) fn send_goal(&mut self, goal: PoseStamped) -> Option<Output> {
        let at = [goal.pose.position.x, goal.pose.position.y];
        let same = |previous: [f64; 2]| (previous[0] - at[0]).hypot(previous[1] - at[1]) <= NEW_NAV2_GOAL;
        if self.params.goal_interface != "navigate_to_pose" {
            if self.nav2.published.as_ref().is_some_and(|p| same([p.pose.position.x, p.pose.position.y])) {
                return None;
            }
            self.nav2.published = Some(goal.clone());
            return Some(Output::Goal(goal));
        }
        if let Some((_, current, _)) = self.nav2.current
            && same(current)
        {
            return None;
        }
        self.nav2.sent += 1;
        self.nav2.current = Some((self.nav2.sent, at, State::Sent));
        if let Some(navigator) = self.navigator.as_mut() {
            navigator.set_path_remaining(None);
        }
        Some(Output::NavigateTo { number: self.nav2.sent, goal })
    }

    /// The goal on `goal_pose` again, stamped now, for a subscriber that joined since it went
    /// out (a bt_navigator started or restarted late); none when there is no goal.
    pub fn goal_pose_for_new_subscriber(&self) -> Option<Output> {
        let mut goal = self.nav2.published.clone()?;
        goal.header.stamp = self.clock.now();
        Some(Output::Goal(goal))
    }

    /// Cancels the NavigateToPose goal under way, if any; the next goal is sent even if the same.
    pub(super) fn cancel_navigation(&mut self) -> Option<Output> {
        self.nav2.published = None;
        match self.nav2.current.take() {
            Some((number, _, State::Sent | State::Accepted)) => Some(Output::CancelNavigation(number)),
            _ => None,
        }
    }

    /// Nav2 took goal `number` on.
    pub fn on_nav2_accepted(&mut self, number: u64) {
        if let Some((n, _, state @ State::Sent)) = &mut self.nav2.current
            && *n == number
        {
            *state = State::Accepted;
        }
    }

    /// Goal `number` ended (or was refused). Only the current goal's end means anything: one
    /// preempted by a newer goal ends aborted, which says nothing about it.
    pub fn on_nav2_result(&mut self, number: u64, outcome: NavOutcome, now: Instant) -> Vec<Output> {
        let Some((n, at, state)) = self.nav2.current.as_mut() else { return Vec::new() };
        if *n != number || matches!(state, State::Reached | State::Failed) {
            return Vec::new();
        }
        let at = *at;
        let why = match outcome {
            NavOutcome::Succeeded => {
                *state = State::Reached;
                if let Some(navigator) = self.navigator.as_mut() {
                    navigator.on_nav2(Nav2Answer::Succeeded);
                }
                let text = format!("Nav2 reached the goal ({:.2}, {:.2})", at[0], at[1]);
                return vec![Output::Info(text.clone()), Output::Status(text)];
            }
            // not ours to judge: the goal goes again with the next keep-alive
            NavOutcome::Canceled => {
                self.nav2.current = None;
                return Vec::new();
            }
            NavOutcome::Unavailable(why) => {
                self.nav2.current = None;
                let action = self.params.navigate_to_pose_action.clone();
                return self.warn(
                    "nav2_unavailable",
                    format!("Nav2's `{action}` did not take the goal: {why}; sent again after keepalive_period"),
                    now,
                );
            }
            NavOutcome::Rejected(why) => format!("rejected it ({why})"),
            NavOutcome::Aborted { error_code, error_msg } => format!("aborted it (error {error_code}: {error_msg})"),
        };
        *state = State::Failed;
        let approaching = self.last.as_ref().is_some_and(|l| l.mode == RegionSubgoal::APPROACHING);
        let taken = self.navigator.as_mut().is_some_and(|n| n.on_nav2(Nav2Answer::Failed));
        let text = if !taken {
            self.nav2.current = None;
            format!("Nav2 {why} for the goal ({:.2}, {:.2}); sending it again", at[0], at[1])
        } else if approaching {
            // the navigator tries the object from another side, and gives it up after the last
            format!(
                "Nav2 {why} for the approach viewpoint ({:.2}, {:.2}): another side of the object is tried, or it is given up",
                at[0], at[1]
            )
        } else {
            format!("Nav2 {why} for the goal ({:.2}, {:.2}): it counts as unreachable; choosing another", at[0], at[1])
        };
        let mut out = self.warn("nav2", text.clone(), now);
        out.push(Output::Status(text));
        out
    }

    /// Feedback on goal `number`: its path length left measures progress.
    pub fn on_nav2_feedback(&mut self, number: u64, distance_remaining: f32) {
        if let (Some((n, _, State::Sent | State::Accepted)), Some(navigator)) = (self.nav2.current, self.navigator.as_mut())
            && n == number
        {
            navigator.on_nav2(Nav2Answer::Feedback(f64::from(distance_remaining)));
        }
    }

    /// The number of the NavigateToPose goal under way, if any.
    pub fn navigation(&self) -> Option<u64> {
        self.nav2.current.and_then(|(n, _, s)| matches!(s, State::Sent | State::Accepted).then_some(n))
    }
}
