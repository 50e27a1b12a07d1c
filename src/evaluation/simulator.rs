//! The in-process simulator: a robot on the navigation graph that moves in 0.3 m steps and
//! 30-degree turns, each one step, and detects the objects in its field of view.
//!
//! Modelling choices (docs/evaluation.md): the robot stands on waypoints and walks the straight
//! edges between them; the only move off the graph is the final straight leg towards a seen
//! target. It detects, with no noise, the objects in sight of its waypoint (range, line of
//! sight) within its field of view; a look-around (12 turns) sees all round. It starts with a
//! look-around. Success comes, and the episode ends, as soon as it is within the success
//! distance of any instance of the target; it ends unsuccessfully when the step budget is spent,
//! or when the policy gives up or has nowhere left to go.

use super::episodes::Episode;
use super::metrics::EpisodeOutcome;
use super::world::World;
use crate::decision::Detection;
use crate::navigator::{Mode, Navigator, Observation};
use crate::scene::planar_xy as planar;
use std::f64::consts::TAU;

/// Where the robot went, for pictures.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trace {
    /// Positions after every move.
    pub path: Vec<[f64; 3]>,
    /// Each new goal the policy set, with its mode.
    pub subgoals: Vec<([f64; 3], Mode)>,
}

/// An episode's outcome and, when asked for, its trace.
#[derive(Clone, Debug)]
pub struct EpisodeRun {
    pub outcome: EpisodeOutcome,
    pub trace: Option<Trace>,
}

#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error("episode {episode}: scene `{scene}` has no waypoint `{waypoint}`")]
    UnknownWaypoint { episode: usize, scene: String, waypoint: String },
    #[error("episode {episode}: scene `{scene}` has no `{target}`")]
    TargetAbsent { episode: usize, scene: String, target: String },
}

struct Robot<'w, 'a> {
    world: &'w World<'a>,
    /// Last waypoint reached.
    at: usize,
    position: [f64; 3],
    /// Radians, counter-clockwise from +x.
    heading: f64,
    steps: u32,
    travelled: f64,
    /// Off the graph, on the straight leg to a target.
    on_leg: bool,
    targets: Vec<[f64; 3]>,
    success_step: Option<u32>,
    looked: Vec<bool>,
    visited: Vec<bool>,
    trace: Option<Trace>,
}

impl<'w, 'a> Robot<'w, 'a> {
    fn new(world: &'w World<'a>, episode: &Episode, trace: bool) -> Result<Self, SimError> {
        let scene = world.scene;
        let start = scene.nav.waypoints.iter().position(|w| w.name == episode.start_waypoint).ok_or_else(|| SimError::UnknownWaypoint {
            episode: episode.id,
            scene: scene.name.clone(),
            waypoint: episode.start_waypoint.clone(),
        })?;
        let targets: Vec<[f64; 3]> = scene.instances_of(&episode.target).map(|o| o.position.into()).collect();
        if targets.is_empty() {
            return Err(SimError::TargetAbsent { episode: episode.id, scene: scene.name.clone(), target: episode.target.clone() });
        }
        let n = scene.nav.waypoints.len();
        let mut robot = Robot {
            world,
            at: start,
            position: scene.nav.waypoints[start].position.into(),
            heading: episode.start_heading_deg.to_radians(),
            steps: 0,
            travelled: 0.0,
            on_leg: false,
            targets,
            success_step: None,
            looked: vec![false; n],
            visited: vec![false; n],
            trace: trace.then(Trace::default),
        };
        robot.visited[start] = true;
        robot.record();
        robot.check_success();
        Ok(robot)
    }

    fn params(&self) -> &super::world::SimParams {
        &self.world.params
    }

    fn running(&self) -> bool {
        self.success_step.is_none() && self.steps < self.params().max_steps
    }

    fn record(&mut self) {
        let p = self.position;
        if let Some(t) = &mut self.trace {
            t.path.push(p);
        }
    }

    fn check_success(&mut self) {
        // walks stop at exactly the success distance; allow for rounding
        let reach = self.params().success_distance + 1e-6;
        if self.success_step.is_none() && self.targets.iter().any(|t| planar(t, &self.position) <= reach) {
            self.success_step = Some(self.steps);
        }
    }

    fn turn_to(&mut self, heading: f64) {
        let delta = (heading - self.heading + TAU / 2.0).rem_euclid(TAU) - TAU / 2.0;
        let turns = (delta.abs() / self.params().turn_step_deg.to_radians() - 1e-9).ceil().max(0.0) as u32;
        self.steps = (self.steps + turns).min(self.params().max_steps);
        self.heading = heading;
    }

    /// Walks straight towards `point` in forward steps until there, within `stop_within` of it,
    /// successful or out of steps. Returns whether it got there.
    fn forward_to(&mut self, point: [f64; 3], stop_within: f64) -> bool {
        let (dx, dy) = (point[0] - self.position[0], point[1] - self.position[1]);
        if dx.hypot(dy) > stop_within {
            self.turn_to(dy.atan2(dx));
        }
        loop {
            let remaining = planar(&point, &self.position) - stop_within;
            if remaining <= 1e-9 {
                return true;
            }
            if !self.running() {
                return false;
            }
            let step = remaining.min(self.params().forward_step);
            let length = planar(&point, &self.position);
            for axis in 0..3 {
                self.position[axis] += (point[axis] - self.position[axis]) * step / length;
            }
            self.steps += 1;
            self.travelled += step;
            self.record();
            self.check_success();
        }
    }

    fn walk_edge(&mut self, to: usize) {
        let point = self.world.scene.nav.waypoints[to].position.into();
        if self.forward_to(point, 0.0) {
            self.at = to;
            self.position = point;
            self.visited[to] = true;
        }
    }

    /// Twelve turns on the spot: everything in sight all round.
    fn look_around(&mut self) -> Vec<Detection> {
        let turns = (360.0 / self.params().turn_step_deg).round() as u32;
        self.steps = (self.steps + turns).min(self.params().max_steps);
        self.looked[self.at] = true;
        self.detect(|_| true)
    }

    /// What the detector sees from here now, within the field of view.
    fn view(&self) -> Vec<Detection> {
        let half = self.params().field_of_view_deg.to_radians() / 2.0;
        let (x, y, heading) = (self.position[0], self.position[1], self.heading);
        self.detect(|p| {
            let bearing = (p[1] - y).atan2(p[0] - x);
            ((bearing - heading + TAU / 2.0).rem_euclid(TAU) - TAU / 2.0).abs() <= half
        })
    }

    fn detect(&self, in_view: impl Fn(&[f64; 3]) -> bool) -> Vec<Detection> {
        if self.on_leg {
            return Vec::new();
        }
        let objects = &self.world.scene.objects;
        self.world.visible_from[self.at]
            .iter()
            .map(|&i| &objects[i])
            .filter(|o| in_view(&o.position.into()))
            .map(|o| Detection { label: o.category.clone(), position: o.position.into(), confidence: None })
            .collect()
    }

    fn outcome(&self, target: &str) -> EpisodeOutcome {
        let world = self.world;
        let shortest_from = |w: usize| world.distance_to_success(world.paths_from(w), target);
        let distance_to_success = if self.success_step.is_some() {
            0.0
        } else {
            let back = planar(&self.position, &world.scene.nav.waypoints[self.at].position.into());
            let via_graph = back + shortest_from(self.at);
            let reach = self.params().success_distance;
            let direct = self.targets.iter().map(|t| (planar(t, &self.position) - reach).max(0.0)).fold(f64::INFINITY, f64::min);
            if self.on_leg { via_graph.min(direct) } else { via_graph }
        };
        EpisodeOutcome {
            success: self.success_step.is_some(),
            shortest: 0.0,
            travelled: self.travelled,
            distance_to_success,
            steps: self.steps,
            success_step: self.success_step,
        }
    }
}


/// Runs one episode with the navigator choosing subgoals.
pub fn run_navigator(world: &World, episode: &Episode, navigator: &mut Navigator, trace: bool) -> Result<EpisodeRun, SimError> {
    let mut robot = Robot::new(world, episode, trace)?;
    let mut detections = robot.look_around();
    let mut last_goal: Option<[f64; 3]> = None;
    while robot.running() {
        let decision = navigator.decide(&Observation { position: robot.position, detections: &detections, steps: robot.steps });
        detections.clear();
        if let (Some(goal), Some(t)) = (decision.goal, robot.trace.as_mut()) {
            if last_goal != Some(goal) {
                t.subgoals.push((goal, decision.mode));
            }
        }
        last_goal = decision.goal;
        if decision.look_around && !robot.looked[robot.at] {
            detections = robot.look_around();
            continue;
        }
        let destination = match (decision.mode, decision.goal) {
            (Mode::Reached | Mode::GaveUp, _) => break,
            (Mode::Approaching, Some(goal)) => {
                let dest = approach_waypoint(world, robot.at, &goal);
                if dest == robot.at {
                    robot.on_leg = true;
                    robot.forward_to(goal, world.params.approach_standoff);
                    if robot.success_step.is_none() {
                        break; // the leg ended out of reach of success: nothing more to do
                    }
                    continue;
                }
                dest
            }
            (Mode::Exploring, Some(goal)) => {
                let dest = nearest_waypoint(world, robot.at, &goal);
                if dest == robot.at {
                    // as close as the graph allows: look, then let the navigator choose again
                    if !robot.looked[robot.at] {
                        detections = robot.look_around();
                    }
                    navigator.goal_unreachable();
                    continue;
                }
                dest
            }
            _ => {
                if !robot.looked[robot.at] {
                    detections = robot.look_around();
                    continue;
                }
                match nearest_unvisited(world, robot.at, &robot.visited) {
                    Some(dest) => dest,
                    None => break,
                }
            }
        };
        let Some(next) = world.next_hop(robot.at, destination) else {
            navigator.goal_unreachable();
            continue;
        };
        robot.walk_edge(next);
        if robot.at == next {
            detections = robot.view();
        }
    }
    let mut outcome = robot.outcome(&episode.target);
    outcome.shortest = episode.shortest_distance;
    Ok(EpisodeRun { outcome, trace: robot.trace })
}

/// Runs one episode along the shortest path to success: the oracle that defines SPL = 1.
pub fn run_oracle(world: &World, episode: &Episode, trace: bool) -> Result<EpisodeRun, SimError> {
    let mut robot = Robot::new(world, episode, trace)?;
    let paths = world.paths_from(robot.at);
    let reach = world.params.success_distance;
    if let Some(best) = world.best_end(paths, &episode.target) {
        for hop in paths.walk_to(best.waypoint).into_iter().skip(1) {
            if !robot.running() {
                break;
            }
            robot.walk_edge(hop);
        }
        if robot.running() {
            robot.on_leg = true;
            robot.forward_to(best.object.position.into(), reach);
        }
    }
    let mut outcome = robot.outcome(&episode.target);
    outcome.shortest = episode.shortest_distance;
    Ok(EpisodeRun { outcome, trace: robot.trace })
}

/// The waypoint to approach a seen object from: one that sees it, nearest along the graph plus
/// the straight leg; the nearest waypoint to it when none sees it.
fn approach_waypoint(world: &World, from: usize, goal: &[f64; 3]) -> usize {
    let paths = world.paths_from(from);
    let waypoints = &world.scene.nav.waypoints;
    let sees = |w: usize| world.visible_from[w].iter().any(|&o| planar(&world.scene.objects[o].position.into(), goal) < 1e-6);
    (0..waypoints.len())
        .filter(|&w| paths.distance[w].is_finite() && sees(w))
        .min_by(|&a, &b| {
            let cost = |w: usize| paths.distance[w] + planar(&waypoints[w].position.into(), goal);
            cost(a).total_cmp(&cost(b))
        })
        .unwrap_or_else(|| nearest_waypoint(world, from, goal))
}

/// The reachable waypoint nearest to `goal` (nearer along the graph on ties).
fn nearest_waypoint(world: &World, from: usize, goal: &[f64; 3]) -> usize {
    let paths = world.paths_from(from);
    let waypoints = &world.scene.nav.waypoints;
    (0..waypoints.len())
        .filter(|&w| paths.distance[w].is_finite())
        .min_by(|&a, &b| {
            let d = |w: usize| planar(&waypoints[w].position.into(), goal);
            d(a).total_cmp(&d(b)).then(paths.distance[a].total_cmp(&paths.distance[b]))
        })
        .unwrap_or(from)
}

/// The nearest reachable waypoint not yet visited: the fallback exploration when nothing is in view.
fn nearest_unvisited(world: &World, from: usize, visited: &[bool]) -> Option<usize> {
    let paths = world.paths_from(from);
    (0..visited.len()).filter(|&w| !visited[w] && paths.distance[w].is_finite()).min_by(|&a, &b| paths.distance[a].total_cmp(&paths.distance[b]))
}
