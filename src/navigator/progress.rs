//! The one rule for noticing a goal the robot gets no closer to, for regions, frontiers and
//! approaches alike: the distance left (along the planner's path where it reports one, else
//! straight) must fall by more than [`PROGRESS_EPSILON`] within `progress_timeout` seconds of
//! ROS time, as explore_lite's `progress_timeout` measures it. The baseline belongs to the goal
//! it measures: another goal starts its own count.

use crate::decision::ObjectId;

/// Progress within this much of the closest distance so far is no progress, metres.
const PROGRESS_EPSILON: f64 = 0.05;
/// A place goal that moved less than this is the same goal, metres.
const SAME_PLACE: f64 = 0.25;

/// What a goal is, for telling one goal from the next.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum GoalKey {
    /// A region or frontier, by the point it was chosen by.
    Place([f64; 3]),
    /// An instance of the target being approached, whichever viewpoint it is approached from.
    Instance(ObjectId),
}

impl GoalKey {
    fn same(&self, other: &GoalKey) -> bool {
        match (self, other) {
            (GoalKey::Place(a), GoalKey::Place(b)) => (a[0] - b[0]).hypot(a[1] - b[1]) <= SAME_PLACE,
            (GoalKey::Instance(a), GoalKey::Instance(b)) => a == b,
            _ => false,
        }
    }
}

/// How close the robot has come to the goal it watches, and since when.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct ProgressMonitor {
    watched: Option<Watched>,
}

#[derive(Clone, Copy, Debug)]
struct Watched {
    goal: GoalKey,
    closest: f64,
    /// When `closest` last fell, seconds.
    since: f64,
}

impl ProgressMonitor {
    /// Takes in the distance left to `goal` at `now` (seconds); true once it has not fallen by
    /// more than [`PROGRESS_EPSILON`] for `timeout` seconds. A goal other than the one watched
    /// starts the count afresh (a place that moved a little, its region seen better or its
    /// frontier grown, is the same).
    pub(crate) fn stalled(&mut self, goal: GoalKey, distance: f64, now: f64, timeout: f64) -> bool {
        match &mut self.watched {
            Some(w) if w.goal.same(&goal) => {
                w.goal = goal;
                if distance < w.closest - PROGRESS_EPSILON {
                    (w.closest, w.since) = (distance, now);
                }
                now - w.since >= timeout
            }
            _ => {
                self.watched = Some(Watched { goal, closest: distance, since: now });
                false
            }
        }
    }

    /// The distance's measure changed (the planner's path length came, or a new viewpoint):
    /// the next distance is the new baseline, and the count starts from it.
    pub(crate) fn restart(&mut self) {
        if let Some(w) = &mut self.watched {
            w.closest = f64::INFINITY;
        }
    }

    /// Watches nothing: the next goal starts its count.
    pub(crate) fn clear(&mut self) {
        self.watched = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_goal_is_stalled_after_the_timeout_without_coming_closer() {
        let mut m = ProgressMonitor::default();
        let here = GoalKey::Place([5.0, 0.0, 0.0]);
        assert!(!m.stalled(here, 5.0, 0.0, 30.0));
        // 4 cm closer is no progress; 29 s on, not yet; 30 s on, stalled
        assert!(!m.stalled(here, 4.96, 29.0, 30.0));
        assert!(m.stalled(here, 4.96, 30.0, 30.0));
        // coming closer starts the clock again
        assert!(!m.stalled(here, 4.0, 31.0, 30.0));
        assert!(!m.stalled(here, 4.0, 60.9, 30.0));
        assert!(m.stalled(here, 4.0, 61.0, 30.0));
    }

    #[test]
    fn each_goal_has_its_own_baseline() {
        let mut m = ProgressMonitor::default();
        assert!(!m.stalled(GoalKey::Place([5.0, 0.0, 0.0]), 5.0, 0.0, 10.0));
        // a goal that moved 0.2 m is the same; one 3 m away is another, with a fresh count
        assert!(!m.stalled(GoalKey::Place([5.2, 0.0, 0.0]), 5.0, 9.0, 10.0));
        assert!(!m.stalled(GoalKey::Place([8.0, 0.0, 0.0]), 8.0, 10.0, 10.0));
        assert!(!m.stalled(GoalKey::Place([8.0, 0.0, 0.0]), 8.0, 19.0, 10.0));
        assert!(m.stalled(GoalKey::Place([8.0, 0.0, 0.0]), 8.0, 20.0, 10.0));
        // an instance is one goal whatever its distance's measure; a new measure is a new baseline
        assert!(!m.stalled(GoalKey::Instance(ObjectId(3)), 4.0, 20.0, 10.0));
        m.restart();
        assert!(!m.stalled(GoalKey::Instance(ObjectId(3)), 9.0, 25.0, 10.0), "the path is longer than the line: no stall");
        assert!(!m.stalled(GoalKey::Instance(ObjectId(3)), 8.0, 29.0, 10.0));
        assert!(!m.stalled(GoalKey::Instance(ObjectId(3)), 8.0, 38.9, 10.0));
        assert!(m.stalled(GoalKey::Instance(ObjectId(3)), 8.0, 39.0, 10.0));
    }
}
