//! The navigator core (method step 6): the online method, shared by the evaluator and the ROS
//! node. It takes observations (pose, detections, steps used) and returns the next subgoal with
//! its reasons; moving the robot is the caller's job.
//!
//! Each decision: fuse the detections into the object memory; give up at the step budget;
//! if the target has been seen, approach its nearest instance not given up on, and stop once
//! within reach of its box and it is verified ([`Verification`]); otherwise label the remembered objects with region classes, split each class
//! into spatial clusters (the candidate regions), drop those already explored, and go to the
//! best-scored one. A chosen region stays the goal until the robot gets there (it is then
//! explored) or the caller reports it unreachable, so the robot does not oscillate. When no
//! unexplored candidate is left and the caller gives an occupancy grid, it goes to the
//! cheapest reachable frontier (explore_lite's rule, [`crate::exploration`]); it says
//! "nothing left to explore" only when no reachable frontier remains. A goal the robot comes
//! no closer to in `progress_timeout` seconds ([`progress`]) is given up: a region counts
//! explored, a frontier is blacklisted, an instance is discounted. Nav2's answers, where the
//! caller has them ([`Navigator::on_nav2`]), say sooner.

mod approach;
mod choosing;
mod memory;
mod progress;
mod selector;
mod steps;

pub use approach::{Evidence, Verification, default_footprint_radii};
pub use choosing::{
    Candidate, Context, EmbeddingChooser, FrontierOnlyChooser, GainOracle, GoalKind, NearestChooser, RandomChooser, RegionChooser,
    RegionLabeler, UtilityChooser,
};
pub use memory::{ObjectMemory, Remembered};
pub use selector::{FrontierContext, Offer};
pub use steps::StepModel;

use crate::decision::{Detection, LiveLabeler, ObjectId, RegionClass};
use crate::error::ParamError;
use crate::exploration::{Frontier, FrontierParams, GridThresholds, OccupancyGrid, PathLengths, find_frontiers};
use approach::{Approach, VIEWPOINTS, beyond_reach};
use memory::planar;
use progress::{GoalKey, ProgressMonitor};
use selector::{Basis, Chosen, Goal};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Navigator settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NavigatorParams {
    /// The target counts as reached within this distance, metres (the paper: 1.0).
    pub success_distance: f64,
    /// Reached is declared only within `success_distance - reach_margin` of the target's
    /// estimated position, so that an estimate off by up to the margin still ends in success.
    #[serde(default = "default_reach_margin")]
    pub reach_margin: f64,
    /// Steps after which the navigator gives up (the paper: 350).
    pub max_steps: u32,
    /// Objects of one region class closer than this are one candidate region, metres.
    pub cluster_distance: f64,
    /// A candidate whose centre is this close to an explored goal is explored too, metres.
    pub explored_radius: f64,
    /// Detections of one label this close are one remembered object, metres.
    pub merge_distance: f64,
    /// Most objects remembered.
    pub memory_capacity: usize,
    /// What Algorithm 1 runs on.
    pub estimation_scope: EstimationScope,
    /// Seconds in which the robot comes no closer to its goal before the goal is given up (a
    /// region counts explored, a frontier is blacklisted, an instance discounted):
    /// explore_lite's `progress_timeout` (30 s).
    #[serde(default = "default_progress_timeout")]
    pub progress_timeout: f64,
    /// How frontiers are found and ranked when the caller gives a grid.
    #[serde(default)]
    pub frontier: FrontierParams,
    /// Which grid values are free and which occupied.
    #[serde(default)]
    pub grid: GridThresholds,
    /// When a seen instance of the target is believed enough to stop at.
    #[serde(default)]
    pub verification: Verification,
    /// Per class, how far inside its box's edge an object's centre lies at least, metres: a
    /// stop is in reach of a bed's box from beside it, far from its centre.
    #[serde(default = "default_footprint_radii")]
    pub footprint_radii: BTreeMap<String, f64>,
}

/// What Algorithm 1 runs on at each decision. `Memory` is the default: on held-out generated
/// houses it gives the higher SPL (docs/results.md compares the two).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EstimationScope {
    /// The detections of the current observation, as in the paper; each remembered object
    /// accumulates the estimates of every frame it was seen in.
    Frame,
    /// All remembered objects together. Algorithm 1 and the room posterior are kept up to date
    /// from every change to memory (an object added, fused and so moved, or forgotten), each
    /// re-estimating only what it concerns; a labeler without a live form (the RCN, the ground
    /// truth) labels the whole memory again when objects are added or forgotten, not when a
    /// fused detection moves one.
    Memory,
}

fn default_reach_margin() -> f64 {
    0.25
}

fn default_progress_timeout() -> f64 {
    30.0
}

impl Default for NavigatorParams {
    fn default() -> Self {
        NavigatorParams {
            success_distance: 1.0,
            reach_margin: default_reach_margin(),
            max_steps: 350,
            cluster_distance: 3.0,
            explored_radius: 2.0,
            merge_distance: 0.5,
            memory_capacity: 2000,
            estimation_scope: EstimationScope::Memory,
            progress_timeout: default_progress_timeout(),
            frontier: FrontierParams::default(),
            grid: GridThresholds::default(),
            verification: Verification::default(),
            footprint_radii: default_footprint_radii(),
        }
    }
}

impl NavigatorParams {
    /// Checks ranges, naming the parameter at fault.
    pub fn validate(&self) -> Result<(), ParamError> {
        ParamError::check_positive(&[
            ("success_distance", self.success_distance),
            ("cluster_distance", self.cluster_distance),
            ("explored_radius", self.explored_radius),
            ("merge_distance", self.merge_distance),
        ])?;
        if self.memory_capacity == 0 {
            return Err(ParamError::new("memory_capacity", "must be at least 1"));
        }
        if !(self.reach_margin >= 0.0 && self.reach_margin < self.success_distance) {
            let problem = format!("must be >= 0 and below success_distance ({}), got {}", self.success_distance, self.reach_margin);
            return Err(ParamError::new("reach_margin", problem));
        }
        ParamError::check_positive(&[("progress_timeout", self.progress_timeout)])?;
        if let Some((class, r)) = self.footprint_radii.iter().find(|(_, r)| !(r.is_finite() && **r >= 0.0)) {
            return Err(ParamError::new("footprint_radii", format!("`{class}` has {r}: a radius must be finite and >= 0")));
        }
        self.verification.validate()?;
        self.frontier.validate()?;
        self.grid.validate().map_err(|e| ParamError::new("grid", e.to_string()))
    }
}

/// What the robot knows now.
#[derive(Clone, Copy, Debug)]
pub struct Observation<'a> {
    /// Map frame, metres.
    pub position: [f64; 3],
    /// Objects detected since the last observation, map frame.
    pub detections: &'a [Detection],
    /// Steps (or their equivalent) used so far in the episode.
    pub steps: u32,
    /// The episode's clock, seconds (ROS time on the node, counted from its first decision;
    /// simulated time in the evaluator, from the start): progress is measured in it, by
    /// differences only.
    pub seconds: f64,
    /// The latest occupancy grid (map frame), if the caller has one: frontiers come from it.
    pub map: Option<&'a OccupancyGrid>,
}

/// What the navigator is doing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Going to the chosen region.
    Exploring,
    /// No unexplored candidate region and no grid: the caller should look around or explore
    /// on its own.
    Searching,
    /// No unexplored candidate region: going to the cheapest reachable frontier of the grid.
    Frontier,
    /// No unexplored candidate region and no reachable frontier: nothing left to explore.
    Exhausted,
    /// The target is seen: going to its nearest instance.
    Approaching,
    /// Within the success distance of a verified instance of the target: the stop.
    Reached,
    /// Step budget used up.
    GaveUp,
}

/// A candidate region with its score, for explanations and displays.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ScoredCandidate {
    pub label: String,
    pub centroid: [f64; 3],
    pub score: f64,
    /// Mean probability the member objects give the class.
    pub confidence: f64,
    /// Remembered objects (indices into the memory) in the region.
    pub members: Vec<usize>,
}

/// The navigator's answer to an observation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Decision {
    pub mode: Mode,
    /// Where to go, map frame (absent when searching, reached or given up).
    pub goal: Option<[f64; 3]>,
    /// Region class of the goal (the target's class when approaching).
    pub region: Option<String>,
    /// Unexplored candidates, best first.
    pub candidates: Vec<ScoredCandidate>,
    /// Reachable frontiers not given up on: the one headed for first, then the cheapest (empty
    /// unless the goal is a frontier).
    pub frontiers: Vec<Frontier>,
    /// The robot has just reached the region it was heading for: scan all round before moving
    /// on (the evaluator turns on the spot; a ROS stack may spin).
    pub look_around: bool,
    /// One line saying why.
    pub explanation: String,
    /// The heading the robot should have at the goal, radians counter-clockwise from the map's
    /// +x: the way it travels there, so that it faces the unknown beyond a frontier and the
    /// object it approaches (`None` without a goal, or at it).
    pub facing: Option<f64>,
    /// On a stop ([`Mode::Reached`]): the instance stopped at and what its verification rests on.
    pub evidence: Option<Evidence>,
}

/// The online method for one episode (one target).
pub struct Navigator {
    params: NavigatorParams,
    target: String,
    memory: ObjectMemory,
    labeler: Box<dyn RegionLabeler>,
    chooser: Box<dyn RegionChooser>,
    /// Region goals reached or given up on.
    explored: Vec<[f64; 3]>,
    /// Frontier goals given up on.
    blacklist: Vec<[f64; 2]>,
    goal: Option<Goal>,
    /// How the goal headed for (region, frontier or instance) is coming along.
    progress: ProgressMonitor,
    /// Memory generation when it was last estimated as a whole ([`EstimationScope::Memory`]).
    estimated_generation: u64,
    /// The labeling of the whole memory kept up to date ([`EstimationScope::Memory`]), where
    /// the labeler has one.
    live: Option<Box<dyn LiveLabeler>>,
    /// The caller's planner said the robot reached the region goal: it counts as arrived at.
    arrived: bool,
    /// The caller's planner's path length, with the goal it was reported for (the last
    /// decision's): progress to that goal is counted by it instead of the straight line.
    path_remaining: Option<(f64, [f64; 3])>,
    /// The last decision's goal.
    last_goal: Option<[f64; 3]>,
    /// The instance of the target being approached.
    approach: Option<Approach>,
    /// Instances of the target given up on: not confirmed from close, or not reachable.
    discounted: Vec<ObjectId>,
    /// Why an instance was last given up, for the next decision's explanation.
    given_up: Option<String>,
    /// The mode of the last decision: what a Nav2 answer is about.
    last_mode: Option<Mode>,
}

/// What Nav2 said about the goal last sent for the navigator ([`Navigator::on_nav2`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Nav2Answer {
    /// `distance_remaining` of its feedback, metres.
    Feedback(f64),
    Succeeded,
    /// Aborted or rejected.
    Failed,
}

/// A distribution as the log-probabilities an object's region belief holds (floored, so that
/// one frame's zero cannot rule a class out for good).
fn log_belief(p: &[f64]) -> Vec<f64> {
    p.iter().map(|q| q.max(1e-9).ln()).collect()
}

/// A goal that moved farther than this from the one Nav2 has is a new Nav2 goal, metres: one
/// that drifts less (a region's centre or a frontier's nearest cell as more of it is seen, an
/// approach re-aimed) does not restart Nav2's navigation and recoveries. The node and the
/// simulator's Nav2 both go by it, and a path length Nav2 reported counts for the goals within
/// it.
pub const NEW_NAV2_GOAL: f64 = 0.25;
/// When no frontier of the minimum size is left, frontiers of this many cells are taken.
const SMALLEST_FRONTIER_CELLS: f64 = 2.0;
/// Frontiers listed in a decision, at most.
const FRONTIERS_LISTED: usize = 20;
/// Remembered objects this close to a frontier tell what room it opens from, metres.
const CONTEXT_RADIUS: f64 = 3.0;
/// A region's path length is taken to the free cell nearest its centre within this, metres.
const REGION_REACH: f64 = 1.0;
/// A frontier's path length is taken to the free cell nearest its nearest cell within this.
const FRONTIER_REACH: f64 = 0.5;
/// What a decision says when no goal is left.
const NOTHING_LEFT: &str = "nothing left to explore: no unexplored region in view and no reachable frontier";
/// A goal with no known free path to it costs its straight-line distance times this.
const UNMAPPED_DETOUR: f64 = 1.5;

impl Navigator {
    pub fn new(
        target: &str,
        labeler: Box<dyn RegionLabeler>,
        chooser: Box<dyn RegionChooser>,
        params: NavigatorParams,
    ) -> Result<Self, ParamError> {
        params.validate()?;
        if target.trim().is_empty() {
            return Err(ParamError::new("target", "is empty"));
        }
        let live = if params.estimation_scope == EstimationScope::Memory { labeler.live() } else { None };
        Ok(Navigator {
            live,
            memory: ObjectMemory::new(params.merge_distance, params.memory_capacity),
            params,
            target: target.to_owned(),
            labeler,
            chooser,
            explored: Vec::new(),
            blacklist: Vec::new(),
            goal: None,
            progress: ProgressMonitor::default(),
            estimated_generation: 0,
            arrived: false,
            path_remaining: None,
            last_goal: None,
            approach: None,
            discounted: Vec::new(),
            given_up: None,
            last_mode: None,
        })
    }

    pub fn target(&self) -> &str {
        &self.target
    }

    pub fn params(&self) -> &NavigatorParams {
        &self.params
    }

    pub fn memory(&self) -> &ObjectMemory {
        &self.memory
    }

    /// Region goals explored so far.
    pub fn explored(&self) -> &[[f64; 3]] {
        &self.explored
    }

    /// Frontier goals given up on so far.
    pub fn blacklist(&self) -> &[[f64; 2]] {
        &self.blacklist
    }

    /// The caller could not reach the current goal: a region counts explored, a frontier is
    /// blacklisted; the next decision chooses again.
    pub fn goal_unreachable(&mut self) {
        self.progress.restart();
        self.path_remaining = None;
        if let Some(a) = &mut self.approach {
            // the next side is another path: its count starts afresh
            self.progress.clear();
            if !a.viewpoint_failed() {
                let id = a.id;
                self.give_up(id, &format!("approach unreachable: the planner reached none of its {VIEWPOINTS} sides"));
            }
            return;
        }
        match self.goal.take() {
            Some(Goal::Region(point, _)) => self.explored.push(point),
            Some(Goal::Frontier { centre, .. }) => self.blacklist.push([centre[0], centre[1]]),
            None => {}
        }
    }

    /// The caller's planner (Nav2) reports the robot at the current goal: a region counts as
    /// arrived at, as within `explored_radius`; a frontier that standing at did not uncover is
    /// given up. The next decision chooses again.
    pub fn goal_reached(&mut self) {
        match self.goal {
            Some(Goal::Region(..)) => self.arrived = true,
            Some(Goal::Frontier { .. }) => self.goal_unreachable(),
            None => {}
        }
    }

    /// The caller's planner's path length to the last decision's goal (None: unknown). Progress
    /// to that goal is then counted along the path, which a detour around a wall does not
    /// stall; another goal's progress is not.
    pub fn set_path_remaining(&mut self, metres: Option<f64>) {
        let metres = metres.filter(|m| m.is_finite() && *m >= 0.0);
        let (Some(metres), Some(goal)) = (metres, self.last_goal) else {
            self.path_remaining = None;
            return;
        };
        // progress so far was measured in straight lines: the path's count starts afresh
        if self.path_to(goal).is_none() {
            self.progress.restart();
        }
        self.path_remaining = Some((metres, goal));
    }

    /// The planner's path length to `goal`, if it reported one for it.
    fn path_to(&self, goal: [f64; 3]) -> Option<f64> {
        self.path_remaining.filter(|(_, reported)| planar(reported, &goal) <= NEW_NAV2_GOAL).map(|(metres, _)| metres)
    }

    /// Decides what to do next.
    pub fn decide(&mut self, observation: &Observation) -> Decision {
        let mut decision = self.choose(observation);
        if decision.mode != Mode::Approaching {
            decision.facing = decision.goal.and_then(|goal| facing(observation.position, goal));
        }
        self.last_mode = Some(decision.mode);
        self.last_goal = decision.goal;
        decision
    }

    /// Takes in what Nav2 said about the last decision's goal: its feedback measures progress;
    /// a region or frontier it reached counts as arrived at ([`Navigator::goal_reached`]), and
    /// an approach's viewpoint reached is aimed again if the robot is not yet in reach; a goal
    /// it failed counts as unreachable, and an approach's failed viewpoint gives way to the
    /// next side of the object, the last one to giving it up ([`Navigator::goal_unreachable`]).
    /// Returns whether the answer changed a goal: one about a decision without a goal is
    /// nothing to the navigator.
    pub fn on_nav2(&mut self, answer: Nav2Answer) -> bool {
        let mode = self.last_mode;
        let heading = matches!(mode, Some(Mode::Exploring | Mode::Frontier));
        match answer {
            Nav2Answer::Feedback(metres) => self.set_path_remaining(Some(metres)),
            Nav2Answer::Succeeded if heading => self.goal_reached(),
            Nav2Answer::Succeeded if mode == Some(Mode::Approaching) => {
                if let Some(a) = &mut self.approach {
                    a.aim_again();
                }
            }
            Nav2Answer::Failed if heading || mode == Some(Mode::Approaching) => self.goal_unreachable(),
            _ => return false,
        }
        !matches!(answer, Nav2Answer::Feedback(_))
    }

    fn choose(&mut self, observation: &Observation) -> Decision {
        let robot = observation.position;
        let seen_now = self.remember(observation.detections, robot);
        if observation.steps >= self.params.max_steps {
            return self.decision(Mode::GaveUp, None, None, Vec::new(), format!("gave up: {} steps used", observation.steps));
        }
        if let Some(decision) = self.approach(robot, &seen_now, observation.seconds) {
            return decision;
        }
        let mut decision = self.explore(robot, observation.map);
        if let Some(why) = self.given_up.take() {
            decision.explanation = format!("{} ({why})", decision.explanation);
        }
        if !self.stalled(&decision, robot, observation.seconds) {
            return decision;
        }
        let given_up = decision.explanation;
        self.goal_unreachable();
        self.progress.clear();
        let mut decision = self.explore(robot, observation.map);
        decision.explanation = format!(
            "{} (gave up on the last goal after {} s without getting closer: {given_up})",
            decision.explanation, self.params.progress_timeout
        );
        decision
    }

    /// Whether the robot has come no closer to the region or frontier headed for in
    /// `progress_timeout` seconds, by the one progress rule ([`ProgressMonitor`]).
    fn stalled(&mut self, decision: &Decision, robot: [f64; 3], now: f64) -> bool {
        let (Mode::Exploring | Mode::Frontier, Some(goal)) = (decision.mode, decision.goal) else {
            self.progress.clear();
            return false;
        };
        let distance = self.path_to(goal).unwrap_or_else(|| planar(&goal, &robot));
        // the goal's identity is the point it was chosen by (a frontier headed for is sent as
        // its nearest cell, which moves as the map grows)
        let anchor = self.goal.map_or(goal, |g| g.anchor());
        self.progress.stalled(GoalKey::Place(anchor), distance, now, self.params.progress_timeout)
    }

    /// Fuses the detections into memory and updates what each object says about its region.
    fn remember(&mut self, detections: &[Detection], robot: [f64; 3]) -> Vec<ObjectId> {
        let mut seen = Vec::new();
        let frame: Vec<Detection> = detections.iter().filter(|d| d.position.iter().all(|c| c.is_finite())).cloned().collect();
        let labelled = self.chooser.reads_regions();
        match self.params.estimation_scope {
            EstimationScope::Frame if labelled && !frame.is_empty() => {
                let distributions = self.labeler.distributions(&frame);
                // each belief goes to its object as soon as it is added: a later addition to a
                // full memory forgets and re-numbers objects, so indices do not outlive one add
                for (k, detection) in frame.iter().enumerate() {
                    let i = self.fuse(detection, robot, &mut seen);
                    let (Some(o), Some(Some(p))) = (self.memory.objects_mut().get_mut(i), distributions.get(k)) else { continue };
                    if o.region_belief.len() != p.len() {
                        o.region_belief = vec![0.0; p.len()];
                    }
                    for (belief, q) in o.region_belief.iter_mut().zip(log_belief(p)) {
                        *belief += q;
                    }
                }
            }
            EstimationScope::Memory if labelled => {
                for d in &frame {
                    self.fuse(d, robot, &mut seen);
                }
                if let Some(live) = &mut self.live {
                    for (id, p) in live.apply(&self.memory.take_changes()) {
                        if let Some(i) = self.memory.index_of(id) {
                            self.memory.objects_mut()[i].region_belief = p.map(|p| log_belief(&p)).unwrap_or_default();
                        }
                    }
                    return seen;
                }
                // the generation, not the count: a full memory forgets as many as it adds
                if self.memory.generation() == self.estimated_generation {
                    return seen;
                }
                let distributions = self.labeler.distributions(&self.memory.as_detections());
                for (o, p) in self.memory.objects_mut().iter_mut().zip(distributions) {
                    o.region_belief = p.map(|p| log_belief(&p)).unwrap_or_default();
                }
                self.estimated_generation = self.memory.generation();
            }
            _ => {
                for d in &frame {
                    self.fuse(d, robot, &mut seen);
                }
            }
        }
        self.memory.take_changes(); // only a live labeling reads them
        seen
    }

    /// Fuses `d` into memory and returns its object's index; for the target, notes where the
    /// robot stood (verification counts the places an instance was seen from) and adds the
    /// object to `seen`.
    fn fuse(&mut self, d: &Detection, robot: [f64; 3], seen: &mut Vec<ObjectId>) -> usize {
        let i = self.memory.add(d);
        if d.label == self.target {
            let spacing = self.params.verification.viewpoint_spacing;
            let o = &mut self.memory.objects_mut()[i];
            o.seen_from([robot[0], robot[1]], spacing);
            seen.push(o.id);
        }
        i
    }

    /// Approaching the nearest instance of the target not given up on, or stopping at it:
    /// only within reach of its box, once it is verified and detected again from within reach
    /// (`seen_now`: this frame's), which a hallucination seen from afar is not. One not
    /// confirmed so in `close_look_decisions` decisions within reach, or that the robot comes
    /// no closer to in `progress_timeout` seconds, is given up, and the search goes on.
    fn approach(&mut self, robot: [f64; 3], seen_now: &[ObjectId], now: f64) -> Option<Decision> {
        let reach = self.params.success_distance - self.params.reach_margin;
        let radii = &self.params.footprint_radii;
        let Some((i, beyond)) = self
            .memory
            .objects()
            .iter()
            .enumerate()
            .filter(|(_, o)| o.label == self.target && !self.discounted.contains(&o.id))
            .map(|(i, o)| (i, beyond_reach(o, robot, reach, radii)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
        else {
            self.approach = None;
            return None;
        };
        let o = &self.memory.objects()[i];
        let (id, position, verified) = (o.id, o.position, self.params.verification.verified(o));
        let evidence = Evidence::of(o);
        let mut approach = match self.approach {
            Some(a) if a.id == id => a,
            _ => Approach::new(id),
        };
        let reach_of_centre = self.params.footprint_radii.get(&self.target).copied().unwrap_or(0.0) + reach;
        let goal = if beyond <= 0.0 { robot } else { approach.goal(position, robot, reach_of_centre) };
        // progress along the planner's path to this goal where it says, as for any other goal
        let remaining = self.path_to(goal).unwrap_or(beyond);
        let region = Some(self.target.clone());
        let distance = planar(&position, &robot);
        if beyond <= 0.0 {
            approach.seen_close |= seen_now.contains(&id);
            if approach.seen_close && verified {
                self.approach = None;
                let why = format!("reached: a {} is {distance:.2} m away, {evidence}", self.target);
                let mut stop = self.decision(Mode::Reached, None, region, Vec::new(), why);
                stop.evidence = Some(evidence);
                return Some(stop);
            }
            approach.close_looks += 1;
            if approach.close_looks >= self.params.verification.close_look_decisions {
                let seen = if approach.seen_close { "seen from close" } else { "not seen again from close" };
                self.give_up(id, &format!("not confirmed: {seen}, {evidence}"));
                return None;
            }
        } else if self.progress.stalled(GoalKey::Instance(id), remaining, now, self.params.progress_timeout) {
            self.progress.clear();
            self.give_up(id, &format!("approach unreachable: no closer in {} s", self.params.progress_timeout));
            return None;
        }
        let why = if beyond <= 0.0 {
            format!("looking closer at the {} {distance:.1} m away: {evidence}", self.target)
        } else {
            format!("approaching the {} seen {distance:.1} m away: {evidence}", self.target)
        };
        self.approach = Some(approach);
        let mut decision = self.decision(Mode::Approaching, Some(goal), region, Vec::new(), why);
        // at the goal the robot faces the object, for the look that confirms it
        decision.facing = facing(goal, position);
        Some(decision)
    }

    /// Gives up the instance `id` of the target, saying why in the next decision.
    fn give_up(&mut self, id: ObjectId, why: &str) {
        self.approach = None;
        self.discounted.push(id);
        self.given_up = Some(format!("gave up a {}: {why}", self.target));
    }

    /// Instances of the target given up on so far.
    pub fn discounted(&self) -> &[ObjectId] {
        &self.discounted
    }

    /// The next region or frontier to head for, by the one goal selector ([`selector`]).
    fn explore(&mut self, robot: [f64; 3], map: Option<&OccupancyGrid>) -> Decision {
        let mut arrived = false;
        let reported = std::mem::take(&mut self.arrived);
        if let Some(Goal::Region(goal, _)) = self.goal
            && (reported || planar(&goal, &robot) <= self.params.explored_radius)
        {
            self.explored.push(goal);
            self.goal = None;
            arrived = true;
        }
        let candidates = self.unexplored_candidates();
        // `None`: no grid, or the robot is off its known free space; regions alone are offered
        let reachable = map.and_then(|m| self.reachable_frontiers(robot, m));
        let on_free_space = reachable.is_some();
        let frontiers = reachable.unwrap_or_default();
        let (params, memory) = (&self.params, &self.memory);
        let costs = || path_costs(map, params, robot, &candidates, &frontiers);
        let contexts = || frontiers.iter().map(|f| context_near(memory, f.centroid)).collect();
        let mut offer = Offer::new(robot, &candidates, &frontiers, costs, contexts);
        if let Some(map) = map {
            offer = offer.on_grid(map, &params.grid);
        }
        let selection = selector::select(&mut *self.chooser, &offer, self.goal, self.params.explored_radius);
        let region_scores = &selection.scores[..candidates.len()];
        let scored = self.scored(&candidates, &best_first(&candidates, region_scores, robot), region_scores);
        let (mut decision, goal) = match selection.chosen {
            Some(chosen) => self.selected(&offer, chosen, selection.scores[chosen.option], scored),
            None => (self.nothing_selected(map.is_some(), on_free_space, scored), None),
        };
        self.goal = goal;
        decision.look_around = arrived;
        decision
    }

    /// The decision for the selector's choice, and the goal it heads for.
    fn selected(&self, offer: &Offer, chosen: Chosen, score: f64, scored: Vec<ScoredCandidate>) -> (Decision, Option<Goal>) {
        let Chosen { option, basis, kept } = chosen;
        let (candidates, frontiers, robot) = (offer.candidates, offer.frontiers, offer.robot);
        let by = |what: String| match kept {
            true => format!("still heading for {what} (score {score:.3} by {})", self.chooser.name()),
            false => format!("going to {what} (score {score:.3} by {}, best of {})", self.chooser.name(), offer.options.len()),
        };
        match offer.options[option] {
            GoalKind::Region(i) => {
                let c = &candidates[i];
                let label = c.region.label(self.labeler.region_labels()).to_owned();
                let why = by(format!("the {label} of {} objects", c.members.len()));
                (self.decision(Mode::Exploring, Some(c.centroid), Some(label), scored, why), Some(Goal::Region(c.centroid, c.region)))
            }
            GoalKind::Frontier(i) => {
                let f = &frontiers[i];
                let what = format!("the frontier of {} cells {:.1} m away", f.size, f.distance);
                // a chosen frontier's goal is its nearest cell, not its centre: the unknown
                // beyond it comes into view from there, and the walk on into a dead end is
                // saved; explore_lite's order goes to the centre, as explore_lite does
                let (point, why) = match basis {
                    Basis::Scored => (f.nearest, by(what)),
                    Basis::ExploreLite if kept => (f.centroid, format!("still heading for {what} (explore_lite's order)")),
                    Basis::ExploreLite => {
                        let n = frontiers.len();
                        (f.centroid, format!("no goal scored by {}: going to the cheapest of {n} frontiers, {what}", self.chooser.name()))
                    }
                };
                let mut listed = frontiers.to_vec();
                let chosen = listed.remove(i);
                listed.insert(0, chosen);
                listed.truncate(FRONTIERS_LISTED);
                let mut decision = self.decision(Mode::Frontier, Some([point[0], point[1], robot[2]]), None, scored, why);
                decision.frontiers = listed;
                let centre = [f.centroid[0], f.centroid[1], robot[2]];
                let anchor = match (kept, self.goal) {
                    (true, Some(Goal::Frontier { anchor, .. })) => anchor,
                    _ => centre,
                };
                (decision, Some(Goal::Frontier { anchor, centre }))
            }
        }
    }

    /// The decision when nothing offered is a goal: with a grid the robot is on, nothing is
    /// left to explore; otherwise the caller should search on its own.
    fn nothing_selected(&self, has_map: bool, on_free_space: bool, scored: Vec<ScoredCandidate>) -> Decision {
        let why = match (has_map, on_free_space) {
            (true, true) => return self.decision(Mode::Exhausted, None, None, scored, NOTHING_LEFT.into()),
            (true, false) => "searching: the robot is not on the map's known free space".to_string(),
            (false, _) => format!("searching: no unexplored region {} goes to in view", self.chooser.name()),
        };
        self.decision(Mode::Searching, None, None, scored, why)
    }

    /// The frontiers reachable from the robot over known free space that were not given up on,
    /// cheapest first; `None` when the robot is not on the known free space.
    fn reachable_frontiers(&self, robot: [f64; 3], map: &OccupancyGrid) -> Option<Vec<Frontier>> {
        let tolerance = self.params.frontier.blacklist_cells * map.resolution();
        let blacklisted = |f: &Frontier| self.blacklist.iter().any(|b| (b[0] - f.centroid[0]).hypot(b[1] - f.centroid[1]) <= tolerance);
        let search = |params: &FrontierParams| -> Option<Vec<Frontier>> {
            let found = find_frontiers(map, &self.params.grid, params, [robot[0], robot[1]])?;
            Some(found.into_iter().filter(|f| !blacklisted(f)).collect())
        };
        let frontiers = search(&self.params.frontier)?;
        // furniture breaks a frontier into short pieces where the sensor's rays graze it:
        // before saying nothing is left, the pieces too (explore_lite would stop here)
        let last_resort = SMALLEST_FRONTIER_CELLS * map.resolution();
        if frontiers.is_empty() && self.params.frontier.min_size > last_resort {
            return search(&FrontierParams { min_size: last_resort, ..self.params.frontier.clone() });
        }
        Some(frontiers)
    }

    /// Candidates with their scores, in `order`, for the decision.
    fn scored(&self, candidates: &[Candidate], order: &[usize], scores: &[f64]) -> Vec<ScoredCandidate> {
        let labels = self.labeler.region_labels();
        order
            .iter()
            .map(|&i| ScoredCandidate {
                label: candidates[i].region.label(labels).to_owned(),
                centroid: candidates[i].centroid,
                score: scores[i],
                confidence: candidates[i].confidence,
                members: candidates[i].members.clone(),
            })
            .collect()
    }

    /// Remembered objects grouped by region class, each class split into clusters by single
    /// linkage at `cluster_distance`; clusters near an explored point are left out.
    fn unexplored_candidates(&mut self) -> Vec<Candidate> {
        let objects = self.memory.objects();
        let labels: Vec<Option<(usize, f64)>> = objects.iter().map(|o| most_likely(&o.region_belief)).collect();
        let mut by_class: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
        for (i, label) in labels.iter().enumerate() {
            if let Some((class, _)) = label {
                by_class.entry(*class).or_default().push(i);
            }
        }
        let mut candidates = Vec::new();
        for (class, members) in by_class {
            for cluster in single_linkage(&members, |i| objects[i].position, self.params.cluster_distance) {
                let n = cluster.len() as f64;
                let mut centroid = [0.0; 3];
                for &m in &cluster {
                    for (c, p) in centroid.iter_mut().zip(objects[m].position) {
                        *c += p / n;
                    }
                }
                if self.explored.iter().any(|e| planar(e, &centroid) <= self.params.explored_radius) {
                    continue;
                }
                let confidence = cluster.iter().map(|&m| labels[m].map_or(0.0, |(_, p)| p)).sum::<f64>() / n;
                let mut distribution: Vec<f64> = Vec::new();
                for &m in &cluster {
                    let q = normalised(&objects[m].region_belief);
                    distribution.resize(q.len(), 0.0);
                    distribution.iter_mut().zip(q).for_each(|(d, p)| *d += p / n);
                }
                let classes = cluster.iter().map(|&m| objects[m].label.clone()).collect();
                candidates.push(Candidate { region: RegionClass(class), centroid, members: cluster, confidence, distribution, classes });
            }
        }
        candidates
    }

    fn decision(
        &self,
        mode: Mode,
        goal: Option<[f64; 3]>,
        region: Option<String>,
        candidates: Vec<ScoredCandidate>,
        explanation: String,
    ) -> Decision {
        Decision { mode, goal, region, candidates, frontiers: Vec::new(), look_around: false, explanation, facing: None, evidence: None }
    }
}

/// Path lengths over the known map to every option of an offer (the candidates, then the
/// frontiers); straight lines times [`UNMAPPED_DETOUR`] where no free path is known.
fn path_costs(
    map: Option<&OccupancyGrid>,
    params: &NavigatorParams,
    robot: [f64; 3],
    candidates: &[Candidate],
    frontiers: &[Frontier],
) -> Vec<f64> {
    let paths = map.and_then(|map| PathLengths::from(map, &params.grid, [robot[0], robot[1]], params.frontier.start_search_radius));
    let cost =
        |point: [f64; 2], reach: f64, straight: f64| paths.as_ref().and_then(|p| p.to(point, reach)).unwrap_or(UNMAPPED_DETOUR * straight);
    let frontier_reach = FRONTIER_REACH.max(1.5 * map.map_or(0.0, |m| m.resolution()));
    let regions = candidates.iter().map(|c| cost([c.centroid[0], c.centroid[1]], REGION_REACH, planar(&c.centroid, &robot)));
    regions.chain(frontiers.iter().map(|f| cost(f.nearest, frontier_reach, f.distance))).collect()
}

/// What is known near `point`: the classes of the remembered objects within
/// [`CONTEXT_RADIUS`], and the mean region-class distribution of those with a belief.
fn context_near(memory: &ObjectMemory, point: [f64; 2]) -> FrontierContext {
    let mut sum: Vec<f64> = Vec::new();
    let mut count = 0usize;
    let mut classes = Vec::new();
    for o in memory.objects() {
        if (o.position[0] - point[0]).hypot(o.position[1] - point[1]) > CONTEXT_RADIUS {
            continue;
        }
        classes.push(o.label.clone());
        if o.region_belief.is_empty() {
            continue;
        }
        let q = normalised(&o.region_belief);
        if sum.is_empty() {
            sum = vec![0.0; q.len()];
        }
        if q.len() == sum.len() {
            sum.iter_mut().zip(&q).for_each(|(s, p)| *s += p);
            count += 1;
        }
    }
    let rooms = (count > 0).then(|| sum.into_iter().map(|s| s / count as f64).collect());
    FrontierContext { rooms, classes }
}

/// The heading from `robot` to `goal`, when they are apart.
fn facing(robot: [f64; 3], goal: [f64; 3]) -> Option<f64> {
    let (dx, dy) = (goal[0] - robot[0], goal[1] - robot[1]);
    (dx.hypot(dy) > 1e-6).then(|| dy.atan2(dx))
}

/// Candidate indices by score, highest first, the nearest first on ties.
fn best_first(candidates: &[Candidate], scores: &[f64], robot: [f64; 3]) -> Vec<usize> {
    let distances: Vec<f64> = candidates.iter().map(|c| planar(&c.centroid, &robot)).collect();
    let mut order: Vec<usize> = (0..candidates.len()).collect();
    order.sort_by(|&a, &b| scores[b].total_cmp(&scores[a]).then(distances[a].total_cmp(&distances[b])));
    order
}

/// A log-belief as probabilities.
fn normalised(belief: &[f64]) -> Vec<f64> {
    let max = belief.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let weights: Vec<f64> = belief.iter().map(|v| (v - max).exp()).collect();
    let total: f64 = weights.iter().sum();
    weights.into_iter().map(|w| w / total).collect()
}

/// The most likely class of a log-belief and its normalised probability.
fn most_likely(belief: &[f64]) -> Option<(usize, f64)> {
    let (best, max) = belief.iter().copied().enumerate().fold(None, |acc: Option<(usize, f64)>, (i, v)| match acc {
        Some((_, m)) if m >= v => acc,
        _ => Some((i, v)),
    })?;
    let total: f64 = belief.iter().map(|v| (v - max).exp()).sum();
    Some((best, 1.0 / total))
}

/// Connected components of `items` where two are linked when closer than `distance`
/// (horizontally), each sorted, in order of their first item.
fn single_linkage(items: &[usize], position: impl Fn(usize) -> [f64; 3], distance: f64) -> Vec<Vec<usize>> {
    let points: Vec<[f64; 2]> = items.iter().map(|&i| position(i)).map(|p| [p[0], p[1]]).collect();
    let mut clusters: Vec<Vec<usize>> = crate::decision::rooms::single_linkage(&points, distance, |_, _| false)
        .into_iter()
        .map(|c| {
            let mut c: Vec<usize> = c.into_iter().map(|local| items[local]).collect();
            c.sort_unstable();
            c
        })
        .collect();
    clusters.sort();
    clusters
}
