//! The end of a search: which remembered instance of the target to approach, when it is close
//! enough to stop at, and when it is believed enough. A stop is the navigator's claim that the
//! target is found (Habitat's STOP; a FindObject result), so it rests on verified evidence:
//! one false detection must not end a search, and an instance that cannot be reached, or is
//! not confirmed from close, is given up with the reason and the search goes on.

use super::memory::{Remembered, planar};
use crate::decision::ObjectId;
pub use crate::model::Verification;
use crate::scene::HousePriors;
use serde::Serialize;
use std::collections::BTreeMap;
use std::sync::OnceLock;

/// The verification rule's reading of a remembered instance (its parameters live with the
/// model, which records them fitted).
impl Verification {
    /// Whether `o` is believed enough to stop at.
    pub fn verified(&self, o: &Remembered) -> bool {
        o.sightings >= self.min_sightings
            && o.viewpoints.len() as u32 >= self.min_viewpoints
            && o.confidence_sum >= self.min_confidence - 1e-9
    }
}

/// What a remembered instance's verification rests on: a stop's evidence.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Evidence {
    /// Where the instance is, map frame.
    pub position: [f64; 3],
    /// Frames it was detected in.
    pub sightings: u32,
    /// Distinct places it was seen from.
    pub viewpoints: u32,
    /// Its detections' confidences added up.
    pub confidence: f64,
}

impl Evidence {
    pub(crate) fn of(o: &Remembered) -> Self {
        Evidence { position: o.position, sightings: o.sightings, viewpoints: o.viewpoints.len() as u32, confidence: o.confidence_sum }
    }
}

impl std::fmt::Display for Evidence {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "seen in {} frames from {} places, confidence {:.2}", self.sightings, self.viewpoints, self.confidence)
    }
}

/// How far inside its box's edge an object's centre lies at least, per class, metres: half the
/// smaller side of the class's footprint in the shipped house priors (config/house_priors.yaml
/// gives each size's source). A robot this much farther from a centre than the stop distance
/// is still within it of the box, which is how a stop beside a bed reaches it.
pub fn default_footprint_radii() -> BTreeMap<String, f64> {
    static RADII: OnceLock<BTreeMap<String, f64>> = OnceLock::new();
    RADII
        .get_or_init(|| {
            HousePriors::builtin().object_sizes.iter().map(|(class, size)| (class.clone(), size[0].min(size[1]) / 2.0)).collect()
        })
        .clone()
}

/// The approach under way: the instance, and how it has gone.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Approach {
    pub(crate) id: ObjectId,
    /// Decisions spent within reach of it while it was not verified.
    pub(crate) close_looks: u32,
    /// It was detected while the robot was within reach of it.
    pub(crate) seen_close: bool,
    /// The viewpoint headed for: kept while it stays within reach of the object's estimate
    /// (up to half Nav2's goal tolerance farther than it was chosen), so that Nav2 keeps one
    /// goal while the estimate moves by a detection's noise.
    viewpoint: Option<[f64; 3]>,
    /// Viewpoints Nav2 could not reach; each next one is a quarter turn round the object.
    pub(crate) failed_viewpoints: u32,
    /// The bearing from the object to the first side tried (the robot's, when first chosen):
    /// the sides after it are counted from it, wherever the robot has gone since.
    first_side: Option<f64>,
}

/// Sides of an object tried before it is given up as unreachable: the robot's, the two beside
/// it and the far one.
pub(crate) const VIEWPOINTS: u32 = 4;

impl Approach {
    pub(crate) fn new(id: ObjectId) -> Self {
        Approach { id, close_looks: 0, seen_close: false, viewpoint: None, failed_viewpoints: 0, first_side: None }
    }

    /// Nav2 reached the viewpoint but the robot is not yet within reach of the estimate, which
    /// moved: the next goal is aimed again from where the robot stands.
    pub(crate) fn aim_again(&mut self) {
        self.viewpoint = None;
    }

    /// Nav2 could not reach the viewpoint: the next side is tried. False once every side was.
    pub(crate) fn viewpoint_failed(&mut self) -> bool {
        self.failed_viewpoints += 1;
        self.viewpoint = None;
        self.failed_viewpoints < VIEWPOINTS
    }

    /// The goal for an object at `centre` seen from `robot`, `reach` the footprint radius plus
    /// the stop distance: the viewpoint kept, or a new one: on the robot's side until a side
    /// has failed, then the side the count of failed ones says, from the first.
    pub(crate) fn goal(&mut self, centre: [f64; 3], robot: [f64; 3], reach: f64) -> [f64; 3] {
        if let Some(goal) = self.viewpoint
            && planar(&centre, &goal) <= reach - GOAL_TOLERANCE / 2.0
        {
            return goal;
        }
        let (dx, dy) = (robot[0] - centre[0], robot[1] - centre[1]);
        let robots_side = if dx.hypot(dy) > 1e-9 { dy.atan2(dx) } else { 0.0 };
        let first = match self.first_side {
            Some(first) if self.failed_viewpoints > 0 => first,
            _ => robots_side,
        };
        self.first_side = Some(first);
        let bearing = first + f64::from(self.failed_viewpoints) * std::f64::consts::FRAC_PI_2;
        let goal = viewpoint(centre, bearing, robot[2], reach);
        self.viewpoint = Some(goal);
        goal
    }
}

/// The distance from `robot` to within stopping reach of `o`'s box, by its class's footprint
/// radius: 0 or less once a stop there would be within the box's reach.
pub(crate) fn beyond_reach(o: &Remembered, robot: [f64; 3], reach: f64, radii: &BTreeMap<String, f64>) -> f64 {
    planar(&o.position, &robot) - radii.get(&o.label).copied().unwrap_or(0.0) - reach
}

/// How much nearer than stopping reach an approach goal lies, metres: Nav2's default
/// `xy_goal_tolerance`, so that a goal Nav2 calls reached is within reach.
const GOAL_TOLERANCE: f64 = 0.25;

/// Where to approach an object at `centre` from: [`GOAL_TOLERANCE`] inside `reach` (the
/// footprint radius plus the stop distance) of the centre, at `bearing` (radians) from it, at
/// height `z`. Towards the robot, that is the side it has seen the object from, so the goal is
/// on free floor beside it rather than in its box, which a planner cannot reach.
pub(crate) fn viewpoint(centre: [f64; 3], bearing: f64, z: f64, reach: f64) -> [f64; 3] {
    let standoff = (reach - GOAL_TOLERANCE).max(0.0);
    [centre[0] + standoff * bearing.cos(), centre[1] + standoff * bearing.sin(), z]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn remembered(sightings: u32, viewpoints: usize, confidence_sum: f64) -> Remembered {
        Remembered {
            id: ObjectId(0),
            label: "bed".into(),
            position: [0.0, 0.0, 0.3],
            confidence: 1.0,
            sightings,
            confidence_sum,
            viewpoints: (0..viewpoints).map(|i| [i as f64, 0.0]).collect(),
            last_seen: 0,
            region_belief: Vec::new(),
        }
    }

    #[test]
    fn verification_needs_frames_places_and_confidence() {
        let v = Verification { min_viewpoints: 2, ..Verification::default() };
        assert!(v.verified(&remembered(2, 2, 2.0)));
        assert!(!v.verified(&remembered(1, 2, 2.0)), "one frame");
        assert!(!v.verified(&remembered(5, 1, 5.0)), "one place");
        assert!(!v.verified(&remembered(2, 2, 0.6)), "too little confidence");
    }

    #[test]
    fn a_stop_beside_a_bed_is_in_reach_of_its_box() {
        let radii = default_footprint_radii();
        // the priors' bed is 2.0 m by 1.6 m: its centre lies 0.8 m inside its long side
        assert_eq!(radii["bed"], 0.8);
        let bed = remembered(2, 2, 2.0);
        // beside the long side, with the robot's radius: 0.98 m from the centre
        assert!(beyond_reach(&bed, [0.0, 0.98, 0.0], 0.75, &radii) <= 0.0);
        // 1.6 m away from the long side is out of reach of the box
        assert!(beyond_reach(&bed, [0.0, 2.4, 0.0], 0.75, &radii) > 0.0);
    }

    #[test]
    fn the_approach_to_a_bed_ends_beside_it_within_reach() {
        // a 2 m by 1.6 m bed at the origin, the robot 4 m off its long side: the goal is 0.8 +
        // 0.75 - 0.25 = 1.3 m from the centre, 0.5 m from the box, towards the robot
        let goal = viewpoint([0.0, 0.0, 0.3], std::f64::consts::FRAC_PI_2, 0.0, 0.8 + 0.75);
        assert!((goal[0]).abs() < 1e-12 && (goal[1] - 1.3).abs() < 1e-12 && goal[2] == 0.0, "{goal:?}");
        let bed = remembered(2, 2, 2.0);
        // anywhere Nav2 calls that goal reached is within stopping reach
        assert!(beyond_reach(&bed, [0.25, 1.3, 0.0], 0.75, &default_footprint_radii()) <= 0.0);
        assert!(beyond_reach(&bed, [0.0, 1.55, 0.0], 0.75, &default_footprint_radii()) <= 1e-12);
        // the next side: a quarter turn round the bed, at its end
        let beside = viewpoint([0.0, 0.0, 0.3], std::f64::consts::PI, 0.0, 0.8 + 0.75);
        assert!((beside[0] + 1.3).abs() < 1e-12 && beside[1].abs() < 1e-12, "{beside:?}");
    }

    #[test]
    fn an_approach_keeps_its_viewpoint_and_tries_each_side_once() {
        let mut a = Approach::new(ObjectId(0));
        let first = a.goal([0.0, 0.0, 0.0], [0.0, 4.0, 0.0], 1.55);
        // the robot moved and the estimate too, but the goal (1.3 m out) stays within 1.55 -
        // 0.125 of it: the same goal
        assert_eq!(a.goal([0.3, 0.0, 0.0], [2.0, 3.0, 0.0], 1.55), first);
        // an estimate that moved more: chosen again, from where the robot is now
        let moved = a.goal([1.0, 0.0, 0.0], [1.0, 4.0, 0.0], 1.55);
        assert!((moved[0] - 1.0).abs() < 1e-12 && (moved[1] - 1.3).abs() < 1e-12, "{moved:?}");
        // reached, out of reach still: aimed again from where the robot stands
        a.aim_again();
        let again = a.goal([1.0, 0.0, 0.0], [1.0, 1.6, 0.0], 1.55);
        assert!((again[1] - 1.3).abs() < 1e-12, "{again:?}");
        // a side fails: the next is a quarter turn from the first (the robot's side, north),
        // wherever the robot has gone meanwhile
        assert!(a.viewpoint_failed());
        let west = a.goal([1.0, 0.0, 0.0], [5.0, -3.0, 0.0], 1.55);
        assert!((west[0] + 0.3).abs() < 1e-12 && west[1].abs() < 1e-12, "{west:?}");
        assert!(a.viewpoint_failed() && a.viewpoint_failed());
        assert!(!a.viewpoint_failed(), "four sides failed");
    }

    #[test]
    fn viewpoints_closer_than_the_spacing_are_one_place() {
        let mut o = remembered(1, 0, 1.0);
        o.seen_from([0.0, 0.0], 0.5);
        o.seen_from([0.3, 0.0], 0.5);
        o.seen_from([0.6, 0.0], 0.5);
        assert_eq!(o.viewpoints, vec![[0.0, 0.0], [0.6, 0.0]]);
    }
}
