//! Nav2 as the simulated robot obeys it: a goal is planned over the robot's own grid (its
//! obstacles inflated by the robot's radius, unknown space traversable, as Nav2's
//! `allow_unknown: true`), re-planned when what the robot has since mapped blocks the plan,
//! and followed. It succeeds within `xy_goal_tolerance` of the goal, and is aborted when no
//! plan exists or when the robot has not moved `required_movement_radius` in
//! `movement_time_allowance` seconds (Nav2's SimpleProgressChecker). The numbers are Nav2's
//! defaults (nav2_bringup's nav2_params.yaml, Jazzy).

use crate::planning::{Costmap, Plan, plan};
use serde::{Deserialize, Serialize};

/// Nav2's goal checker: `xy_goal_tolerance`, metres.
pub const XY_GOAL_TOLERANCE: f64 = 0.25;
/// Nav2's goal checker: `yaw_goal_tolerance`, radians.
const YAW_GOAL_TOLERANCE: f64 = 0.25;
/// NavFn's `tolerance`: a goal in an obstacle is planned to the nearest open cell this close.
const PLANNER_TOLERANCE: f64 = 0.5;
/// SimpleProgressChecker's `required_movement_radius`, metres.
const PROGRESS_RADIUS: f64 = 0.5;
/// SimpleProgressChecker's `movement_time_allowance`, seconds.
pub const PROGRESS_TIMEOUT: f64 = 10.0;
/// Samples nearer the robot than this do not block its plan, metres: it may stand within its
/// radius of an obstacle it has only just seen, and the plan leads away from it.
const OWN_CELL: f64 = 0.15;
/// A plan is made again when what the robot has mapped blocks it within this far ahead,
/// metres: Nav2 re-plans at 1 Hz, which comes to the same while the block is far (the robot
/// follows the plan towards it either way) and costs a search every second.
const REPLAN_HORIZON: f64 = 2.0;

/// How a goal stands.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NavState {
    Active,
    Succeeded,
    /// No plan to the goal over what the robot knows.
    NoPlan,
    /// No progress for [`PROGRESS_TIMEOUT`] seconds.
    NoProgress,
}

/// What the robot does next for a goal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Move {
    /// A step towards the point.
    Towards([f64; 2]),
    /// A turn on the spot to the heading, radians.
    Turn(f64),
    /// A step's time standing still.
    Wait,
}

/// One NavigateToPose goal being carried out.
#[derive(Clone, Debug)]
pub struct NavGoal {
    pub goal: [f64; 2],
    /// The goal pose's heading, radians; `None` for any.
    pub facing: Option<f64>,
    pub state: NavState,
    plan: Option<Plan>,
    /// Index into the plan's points of the one being moved to.
    next: usize,
    /// The map revision the plan was last checked against.
    checked: u64,
    /// Where and when (seconds) the robot last moved far enough to count as progress.
    checkpoint: ([f64; 2], f64),
}

impl NavGoal {
    pub fn new(goal: [f64; 2], facing: Option<f64>, at: [f64; 2], now: f64) -> Self {
        // to a micrometre and a microradian: a goal that came over ROS (the object it approaches
        // seen through the camera's transforms, its heading sent as a quaternion) is off in its
        // last bits, and the plan, and so the episode, must go the same either way
        let micro = |v: f64| (v * 1e6).round() / 1e6;
        let (goal, facing) = (goal.map(micro), facing.map(micro));
        NavGoal { goal, facing, state: NavState::Active, plan: None, next: 1, checked: 0, checkpoint: (at, now) }
    }

    pub fn active(&self) -> bool {
        self.state == NavState::Active
    }

    /// Whether the robot at `at`, facing `heading`, has arrived: within the goal tolerances, the
    /// goal then succeeded (the goal checker runs with every control cycle, not only before a
    /// move).
    pub fn check_arrival(&mut self, at: [f64; 2], heading: f64) -> bool {
        let facing_ok = self.facing.is_none_or(|f| turn_between(heading, f).abs() <= YAW_GOAL_TOLERANCE);
        if self.active() && distance(at, self.goal) <= XY_GOAL_TOLERANCE && facing_ok {
            self.state = NavState::Succeeded;
        }
        self.state == NavState::Succeeded
    }

    /// The robot stood still for something else (a look around): the progress checker counts
    /// from `now` at `at`.
    pub fn paused(&mut self, at: [f64; 2], now: f64) {
        self.checkpoint = (at, now);
    }

    /// Metres left along the plan from `at`, as Nav2's feedback's `distance_remaining`.
    pub fn distance_remaining(&self, at: [f64; 2]) -> Option<f64> {
        let plan = self.plan.as_ref()?;
        let rest = plan.points.get(self.next..)?;
        let mut from = at;
        let mut metres = 0.0;
        for &p in rest {
            metres += distance(from, p);
            from = p;
        }
        Some(metres)
    }

    /// What to do next from `at`, facing `heading`, at `now` seconds; `None` when the goal has
    /// ended (its state says how). `revision` counts the changes to the robot's map, whose
    /// inflated form `costmap` is.
    pub fn next_move(&mut self, costmap: &Costmap, at: [f64; 2], heading: f64, revision: u64, now: f64) -> Option<Move> {
        if !self.active() {
            return None;
        }
        if distance(at, self.goal) <= XY_GOAL_TOLERANCE {
            if let Some(facing) = self.facing.filter(|f| turn_between(heading, *f).abs() > YAW_GOAL_TOLERANCE) {
                return Some(Move::Turn(facing));
            }
            self.state = NavState::Succeeded;
            return None;
        }
        if distance(at, self.checkpoint.0) >= PROGRESS_RADIUS {
            self.checkpoint = (at, now);
        } else if now - self.checkpoint.1 >= PROGRESS_TIMEOUT - 1e-9 {
            self.state = NavState::NoProgress;
            return None;
        }
        let blocked = self.plan.is_some() && revision != self.checked && !self.still_open(costmap, at);
        if self.plan.is_none() || blocked {
            let Some(fresh) = plan(costmap, at, self.goal, PLANNER_TOLERANCE) else {
                self.state = NavState::NoPlan;
                return None;
            };
            (self.plan, self.next) = (Some(fresh), 1);
        }
        self.checked = revision;
        let points = &self.plan.as_ref()?.points;
        while self.next < points.len() && distance(points[self.next], at) <= 1e-9 {
            self.next += 1;
        }
        // at the plan's end but not within tolerance (a goal in an obstacle): Nav2 keeps
        // trying until its progress checker gives up, so the robot waits there
        Some(points.get(self.next).map_or(Move::Wait, |&p| Move::Towards(p)))
    }

    /// Whether the plan from `at` is still open in `costmap` for the next [`REPLAN_HORIZON`].
    fn still_open(&self, costmap: &Costmap, at: [f64; 2]) -> bool {
        let Some(plan) = &self.plan else { return false };
        let step = costmap.resolution() / 4.0;
        let (mut from, mut ahead) = (at, 0.0);
        for &to in plan.points.get(self.next..).unwrap_or_default() {
            let length = distance(from, to);
            let samples = (length / step).ceil().max(1.0) as usize;
            for s in 0..=samples {
                let t = s as f64 / samples as f64;
                if ahead + t * length > REPLAN_HORIZON {
                    return true;
                }
                let p = [from[0] + t * (to[0] - from[0]), from[1] + t * (to[1] - from[1])];
                if ahead + t * length > OWN_CELL && !costmap.open_at(p) {
                    return false;
                }
            }
            (from, ahead) = (to, ahead + length);
        }
        true
    }
}

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// The turn from heading `from` to `to`, radians in [-π, π).
pub fn turn_between(from: f64, to: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    (to - from + PI).rem_euclid(TAU) - PI
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::exploration::{GridThresholds, OccupancyGrid};

    fn costmap(rows: &[&str]) -> Costmap {
        Costmap::new(&OccupancyGrid::from_text(rows, 1.0), &GridThresholds::default(), 0.0)
    }

    #[test]
    fn a_goal_succeeds_within_tolerance_and_reports_what_is_left() {
        let c = costmap(&["....."]);
        let mut goal = NavGoal::new([4.5, 0.5], Some(std::f64::consts::FRAC_PI_2), [0.5, 0.5], 0.0);
        assert_eq!(goal.next_move(&c, [0.5, 0.5], 0.0, 1, 0.0), Some(Move::Towards([4.5, 0.5])));
        assert_eq!(goal.distance_remaining([1.5, 0.5]), Some(3.0));
        // within the tolerance, it turns to face the goal's heading, then it has succeeded
        // (the heading kept to a microradian)
        let quarter = (std::f64::consts::FRAC_PI_2 * 1e6).round() / 1e6;
        assert_eq!(goal.next_move(&c, [4.3, 0.5], 0.0, 1, 4.0), Some(Move::Turn(quarter)));
        assert_eq!(goal.next_move(&c, [4.3, 0.5], 1.5, 1, 5.0), None);
        assert_eq!(goal.state, NavState::Succeeded);
    }

    #[test]
    fn a_goal_without_a_plan_or_without_progress_is_aborted() {
        let shut = costmap(&["..#.."]);
        let mut goal = NavGoal::new([4.5, 0.5], None, [0.5, 0.5], 0.0);
        assert_eq!(goal.next_move(&shut, [0.5, 0.5], 0.0, 1, 0.0), None);
        assert_eq!(goal.state, NavState::NoPlan);
        let open = costmap(&["....."]);
        let mut goal = NavGoal::new([4.5, 0.5], None, [0.5, 0.5], 0.0);
        assert!(goal.next_move(&open, [0.5, 0.5], 0.0, 1, 0.0).is_some());
        // 0.4 m in 9.9 s is no progress yet; at 10 s it is given up
        assert!(goal.next_move(&open, [0.9, 0.5], 0.0, 1, 9.9).is_some());
        assert_eq!(goal.next_move(&open, [0.9, 0.5], 0.0, 1, 10.0), None);
        assert_eq!(goal.state, NavState::NoProgress);
    }

    #[test]
    fn a_plan_blocked_by_a_newly_mapped_obstacle_is_made_again() {
        let before = costmap(&["...", "...", "..."]);
        let mut goal = NavGoal::new([2.5, 1.5], None, [0.5, 1.5], 0.0);
        assert_eq!(goal.next_move(&before, [0.5, 1.5], 0.0, 1, 0.0), Some(Move::Towards([2.5, 1.5])));
        let after = costmap(&["...", ".#.", "..."]);
        let next = goal.next_move(&after, [0.5, 1.5], 0.0, 2, 1.0).unwrap();
        assert_ne!(next, Move::Towards([2.5, 1.5]), "the straight line is blocked now");
        assert!(goal.distance_remaining([0.5, 1.5]).unwrap() > 2.0);
    }
}
