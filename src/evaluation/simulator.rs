//! The simulator: a robot that moves in 0.3 m steps and 30-degree turns, each one step of
//! stated duration, maps what its range sensor sees, and detects the objects in its camera's
//! field of view. It is the only one: in process the navigator drives it directly
//! ([`run_navigator`]); over ROS the mock world relays the same [`EpisodeSim`] between
//! `srgnav sim-serve` and srgnav_node, so both score the same episodes the same way.
//!
//! Modelling choices (docs/evaluation.md): the robot moves as Nav2 would move it
//! ([`super::nav2`]): each goal is planned over the robot's own grid, obstacles inflated by its
//! radius and unknown space traversable, and followed in steps; a step into true occupancy
//! (walls, furniture) goes only as far as the body fits. It starts knowing nothing of the map
//! and with a look-around (12 turns). After every step it senses within its field of view; a
//! look-around senses all round. Success is earned by a stop, as Habitat's STOP action earns
//! it: the episode succeeds when the policy stops within the success distance of the footprint
//! of a true instance of the target, in line of sight of it; a stop anywhere else is a false
//! stop. The paper's rule (success as soon as the robot comes within the success distance of
//! an instance's box) is kept beside it. An episode also ends when the step budget is spent,
//! or when the policy gives up or has nowhere left to go.

use super::detector::{Detector, InSight, episode_noise_seed, gaussian, poisson};
use super::episodes::Episode;
use super::mapping::SeenCell;
use super::metrics::{Activity, Effort, EndReason, EpisodeOutcome, GoalCounts};
use super::nav2::{Move, NavGoal, NavState, turn_between};
use super::world::{DetectorNoise, ROBOT_RADIUS, START_SLACK, StartProblem, World};
use crate::decision::Detection;
use crate::exploration::{GridThresholds, OccupancyGrid};
use crate::navigator::{Decision, Mode, NEW_NAV2_GOAL, Nav2Answer, Navigator, Observation};
use crate::planning::{Costmap, descend};
use crate::scene::{Footprint, Object, objects_in_sight_from, planar_xy as planar};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// Mixed into the seed of the extra noise, so that it draws apart from the preset's detector.
const EXTRA_NOISE_STREAM: u64 = 0x9e37_79b9_7f4a_7c15;

/// Decisions in a row that neither move the robot nor spend a step before the episode is
/// ended as stuck: a guard against a policy that keeps a goal it cannot reach.
const PATIENCE: u32 = 500;

/// A goal of the same mode within this of the last one is the same goal, metres.
const SAME_GOAL: f64 = 1.0;

/// A look-around within this of an earlier one would see little new, metres.
const LOOKED_HERE: f64 = 1.0;

/// Where the robot went, for pictures.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Trace {
    /// Positions after every move.
    pub path: Vec<[f64; 3]>,
    /// Each new goal the policy set, with its mode.
    pub subgoals: Vec<([f64; 3], Mode)>,
    /// The grid as the robot knew it at the end.
    pub map: Option<OccupancyGrid>,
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
    #[error(
        "episode {episode}: in scene `{scene}` the robot does not fit within {START_SLACK} m of waypoint `{waypoint}` (furniture or walls)"
    )]
    StartBlocked { episode: usize, scene: String, waypoint: String },
    #[error(
        "episode {episode}: in scene `{scene}` no `{target}` can be reached from waypoint `{waypoint}` by a robot of radius {ROBOT_RADIUS} m"
    )]
    Unreachable { episode: usize, scene: String, waypoint: String, target: String },
}

/// What the policy asks of the robot: the part of a [`Decision`] the simulator acts on.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Command {
    pub mode: Mode,
    pub goal: Option<[f64; 3]>,
    /// The goal pose's heading, radians counter-clockwise from +x; `None` for any.
    #[serde(default)]
    pub facing: Option<f64>,
    #[serde(default)]
    pub look_around: bool,
}

impl From<&Decision> for Command {
    fn from(d: &Decision) -> Self {
        // a goal pose always has an orientation: none is the identity, facing +x, as the node
        // sends it to Nav2
        let facing = d.goal.map(|_| d.facing.unwrap_or(0.0));
        Command { mode: d.mode, goal: d.goal, facing, look_around: d.look_around }
    }
}

/// What the robot senses after a move: the input of the next decision.
#[derive(Clone, Debug, Serialize)]
pub struct Frame<'s> {
    pub position: [f64; 3],
    /// Radians, counter-clockwise from +x.
    pub heading: f64,
    pub steps: u32,
    pub detections: &'s [Detection],
    pub map: &'s OccupancyGrid,
    /// Goes up whenever a cell of `map` changes, so a relay can send the map only then.
    #[serde(skip)]
    pub map_revision: u64,
    /// Simulated seconds since the episode started: a relay stamps the frame's messages with
    /// them, so that the node times progress as the navigator does in process.
    pub seconds: f64,
    /// What Nav2 says of the goal now: its feedback while it runs, and its result once, in the
    /// frame after it ended.
    pub nav: Option<NavReport>,
}

/// Nav2's answer about its goal: NavigateToPose's feedback and result, as the simulator's
/// robot carries the goal out.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct NavReport {
    /// The goal it is about.
    pub goal: [f64; 2],
    pub state: NavState,
    /// Metres left along the plan (the feedback's `distance_remaining`).
    pub distance_remaining: Option<f64>,
    /// Seconds since the goal was sent (the feedback's `navigation_time`).
    pub navigation_time: f64,
}

impl NavReport {
    /// The report as the navigator takes it: what the node makes of Nav2's messages.
    pub fn answer(&self) -> Option<Nav2Answer> {
        match self.state {
            // a float32 in NavigateToPose's feedback: the navigator gets what the node gets
            NavState::Active => self.distance_remaining.map(|d| Nav2Answer::Feedback(f64::from(d as f32))),
            NavState::Succeeded => Some(Nav2Answer::Succeeded),
            NavState::NoPlan | NavState::NoProgress => Some(Nav2Answer::Failed),
        }
    }
}

impl Frame<'_> {
    pub fn observation(&self) -> Observation<'_> {
        Observation { position: self.position, detections: self.detections, steps: self.steps, seconds: self.seconds, map: Some(self.map) }
    }
}

struct Robot<'w, 'a> {
    world: &'w World<'a>,
    position: [f64; 3],
    /// Radians, counter-clockwise from +x.
    heading: f64,
    steps: u32,
    /// Of `steps`, those spent looking around.
    looking_steps: u32,
    travelled: f64,
    target: String,
    /// The target's instances' footprints, looked up once.
    targets: Vec<Footprint>,
    /// The geodesic distance to success from the start.
    shortest: f64,
    /// When a stop earned success.
    success_step: Option<u32>,
    /// When the paper's rule granted it: within the success distance of a target's box.
    paper_success_step: Option<u32>,
    /// Where it looked around.
    looked: Vec<[f64; 2]>,
    map: OccupancyGrid,
    /// Goes up whenever a cell of `map` changes.
    map_revision: u64,
    /// `map`'s obstacles inflated by the robot's radius: what Nav2 plans over.
    costmap: Costmap,
    /// The preset's detector; `None` when it is exact.
    detector: Option<Detector>,
    noise: Option<Noisy<'a>>,
    trace: Option<Trace>,
}

/// A noisy detector's state for one episode.
struct Noisy<'a> {
    noise: DetectorNoise,
    rng: ChaCha8Rng,
    /// The classes false detections are drawn from: the scene's.
    categories: Vec<&'a str>,
}

impl<'w, 'a> Robot<'w, 'a> {
    fn new(world: &'w World<'a>, episode: &Episode, trace: bool) -> Result<Self, SimError> {
        let scene = world.scene;
        let missing =
            || SimError::UnknownWaypoint { episode: episode.id, scene: scene.name.clone(), waypoint: episode.start_waypoint.clone() };
        let waypoint = scene.nav.waypoints.iter().find(|w| w.name == episode.start_waypoint).ok_or_else(missing)?;
        let targets: Vec<Footprint> = scene.instances_of(&episode.target).map(Object::footprint).collect();
        if targets.is_empty() {
            return Err(SimError::TargetAbsent { episode: episode.id, scene: scene.name.clone(), target: episode.target.clone() });
        }
        let (id, scene_name, waypoint_name) = (episode.id, scene.name.clone(), episode.start_waypoint.clone());
        let start = world.start_at(waypoint, &episode.target).map_err(|problem| match problem {
            StartProblem::Blocked => SimError::StartBlocked { episode: id, scene: scene_name, waypoint: waypoint_name },
            StartProblem::Unreachable => {
                SimError::Unreachable { episode: id, scene: scene_name, waypoint: waypoint_name, target: episode.target.clone() }
            }
        })?;
        let shortest = world.distance_to_success(start, &episode.target);
        let noise = &world.params.noise;
        // seeded per scene and episode: episode ids restart in every scene
        let seed = episode_noise_seed(noise.seed, &scene.name, episode.id);
        let model = world.params.detector.model();
        let detector = (!model.is_exact()).then(|| {
            let mut counts: std::collections::BTreeMap<&str, usize> = Default::default();
            scene.objects.iter().for_each(|o| *counts.entry(o.category.as_str()).or_default() += 1);
            Detector::new(model, seed, &counts.into_iter().collect::<Vec<_>>())
        });
        let noise = (!noise.is_off()).then(|| Noisy {
            noise: noise.clone(),
            rng: ChaCha8Rng::seed_from_u64(seed ^ EXTRA_NOISE_STREAM),
            categories: scene.object_categories().into_iter().collect(),
        });
        let map = world.truth.blank();
        let costmap = Costmap::new(&map, &GridThresholds::default(), ROBOT_RADIUS);
        let mut robot = Robot {
            world,
            position: [start[0], start[1], waypoint.position.z],
            heading: episode.start_heading_deg.to_radians(),
            steps: 0,
            looking_steps: 0,
            travelled: 0.0,
            target: episode.target.clone(),
            targets,
            shortest,
            success_step: None,
            paper_success_step: None,
            looked: Vec::new(),
            map,
            map_revision: 0,
            costmap,
            detector,
            noise,
            trace: trace.then(Trace::default),
        };
        robot.record();
        robot.check_paper_success();
        Ok(robot)
    }

    fn here(&self) -> [f64; 2] {
        [self.position[0], self.position[1]]
    }

    /// Simulated seconds since the start.
    fn seconds(&self) -> f64 {
        f64::from(self.steps) * self.params().step_seconds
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

    /// The paper's rule: success as soon as the robot is within the success distance of a
    /// target's box, stop or not, sight or not.
    fn check_paper_success(&mut self) {
        // a point exactly at the success distance is in reach; allow for rounding
        let reach = self.params().success_distance + 1e-6;
        let here = [self.position[0], self.position[1]];
        if self.paper_success_step.is_none() && self.targets.iter().any(|f| f.distance_to(here) <= reach) {
            self.paper_success_step = Some(self.steps);
        }
    }

    /// The policy stops here: success when a true instance is in reach and in sight.
    fn stop(&mut self) -> EndReason {
        if self.world.stop_succeeds([self.position[0], self.position[1]], &self.target) {
            self.success_step = Some(self.steps);
            EndReason::Success
        } else {
            EndReason::FalseStop
        }
    }

    fn turn_to(&mut self, heading: f64) {
        let delta = turn_between(self.heading, heading);
        let turns = self.params().steps().turns_for(delta);
        self.steps = self.steps.saturating_add(turns).min(self.params().max_steps);
        self.heading = heading;
    }

    /// Turns towards `point` and takes one forward step towards it, no farther than it: as far
    /// as the robot's body fits in the true occupancy, in tenths of a step (a step that fits
    /// none of them is a bump: spent, not moved).
    fn step_towards(&mut self, point: [f64; 2]) {
        let here = self.here();
        let length = (point[0] - here[0]).hypot(point[1] - here[1]);
        if length <= 1e-9 {
            return;
        }
        self.turn_to((point[1] - here[1]).atan2(point[0] - here[0]));
        if !self.running() {
            return;
        }
        let along = |step: f64| [here[0] + (point[0] - here[0]) * step / length, here[1] + (point[1] - here[1]) * step / length];
        let tenth = self.params().forward_step / 10.0;
        let mut step = length.min(self.params().forward_step);
        while step > 1e-9 && !self.world.body.segment_open(here, along(step)) {
            step -= tenth;
        }
        self.steps += 1;
        if step > 1e-9 {
            let [x, y] = along(step);
            (self.position[0], self.position[1]) = (x, y);
            self.travelled += step;
            self.record();
            self.check_paper_success();
        }
    }

    /// Carries out `nav` for up to `steps` steps, sensing after each into `detections`; stops
    /// sooner when the goal ends or the target is detected (the navigator decides then).
    fn drive(&mut self, nav: &mut NavGoal, steps: u32, detections: &mut Vec<Detection>) {
        let until = self.steps.saturating_add(steps);
        while self.running() && self.steps < until {
            let now = self.seconds();
            let Some(next) = nav.next_move(&self.costmap, self.here(), self.heading, self.map_revision, now) else { return };
            match next {
                Move::Towards(point) => self.step_towards(point),
                Move::Turn(heading) => self.turn_to(heading),
                Move::Wait => self.steps += 1,
            }
            let seen = self.view();
            let target_seen = seen.iter().any(|d| d.label == self.target);
            detections.extend(seen);
            if nav.check_arrival(self.here(), self.heading) || target_seen {
                return;
            }
        }
    }

    /// Whether it looked around near here already.
    fn looked_here(&self) -> bool {
        let here = self.here();
        self.looked.iter().any(|p| (p[0] - here[0]).hypot(p[1] - here[1]) <= LOOKED_HERE)
    }

    /// Twelve turns on the spot: everything in sight all round.
    fn look_around(&mut self) -> Vec<Detection> {
        let turns = self.params().steps().turns_all_round();
        let before = self.steps;
        self.steps = self.steps.saturating_add(turns).min(self.params().max_steps);
        self.looking_steps += self.steps - before;
        self.looked.push(self.here());
        self.sense(None)
    }

    /// What the sensors take in from here now, within the field of view.
    fn view(&mut self) -> Vec<Detection> {
        let half = self.params().field_of_view_deg.to_radians() / 2.0;
        self.sense(Some((self.heading, half)))
    }

    /// Maps the cells and detects the objects within `field` (heading and half-width, radians;
    /// `None` all round).
    fn sense(&mut self, field: Option<(f64, f64)>) -> Vec<Detection> {
        let in_view = |bearing: f64| field.is_none_or(|(heading, half)| turn_between(heading, bearing).abs() <= half);
        let world = self.world;
        let range = self.params().sight_range;
        let [x, y] = self.here();
        let mut changed = false;
        for SeenCell { index, occupied } in world.truth.seen_from(x, y, range, field) {
            let value = if occupied { 100 } else { 0 };
            if std::mem::replace(&mut self.map.data[index as usize], value) != value {
                changed = true;
                if occupied {
                    let width = self.map.width;
                    self.costmap.add_obstacle((index % width, index / width));
                }
            }
        }
        self.map_revision += u64::from(changed);
        let in_sight: Vec<InSight> = objects_in_sight_from(world.scene, &world.walls, [x, y], range)
            .into_iter()
            .map(|i| &world.scene.objects[i])
            .filter(|o| in_view((o.position.y - y).atan2(o.position.x - x)))
            .map(|o| InSight { category: &o.category, position: o.position.into(), size: o.size })
            .collect();
        let seen = match &mut self.detector {
            Some(detector) => detector.detect(self.position, self.heading, field.map(|f| f.1), range, &in_sight),
            None => in_sight.iter().map(|o| Detection { label: o.category.to_owned(), position: o.position, confidence: None }).collect(),
        };
        self.corrupt(seen)
    }

    /// The detector's mistakes, when noise is on.
    fn corrupt(&mut self, seen: Vec<Detection>) -> Vec<Detection> {
        let Some(Noisy { noise, rng, categories }) = &mut self.noise else { return seen };
        let mut out = Vec::with_capacity(seen.len());
        for mut d in seen {
            if noise.miss_rate > 0.0 && rng.random::<f64>() < noise.miss_rate {
                continue;
            }
            if noise.position > 0.0 {
                d.position[0] += noise.position * gaussian(rng);
                d.position[1] += noise.position * gaussian(rng);
            }
            out.push(d);
        }
        for _ in 0..poisson(rng, noise.false_positives) {
            let r = self.world.params.sight_range * rng.random::<f64>().sqrt();
            let a = rng.random::<f64>() * TAU;
            let label = categories[rng.random_range(0..categories.len())].to_string();
            out.push(Detection {
                label,
                position: [self.position[0] + r * a.cos(), self.position[1] + r * a.sin(), 0.5],
                confidence: None,
            });
        }
        out
    }

    fn outcome(&self, ended: EndReason, goals: GoalCounts, effort: Effort) -> EpisodeOutcome {
        let distance_to_success = if self.success_step.is_some() { 0.0 } else { self.world.distance_to_success(self.here(), &self.target) };
        let ended = if self.success_step.is_some() {
            EndReason::Success
        } else if self.steps >= self.params().max_steps && ended != EndReason::FalseStop {
            // a stop on the last step is still a stop
            EndReason::Budget
        } else {
            ended
        };
        EpisodeOutcome {
            success: self.success_step.is_some(),
            paper_success: self.paper_success_step.is_some(),
            shortest: self.shortest,
            travelled: self.travelled,
            distance_to_success,
            steps: self.steps,
            success_step: self.success_step,
            ended: Some(ended),
            goals,
            effort,
        }
    }
}

/// One episode in the simulator, stepped by a policy: read [`EpisodeSim::frame`], decide,
/// [`EpisodeSim::apply`] the command, until it is no longer running.
pub struct EpisodeSim<'w, 'a> {
    robot: Robot<'w, 'a>,
    detections: Vec<Detection>,
    ended: Option<EndReason>,
    last_goal: Option<([f64; 3], Mode)>,
    /// The Nav2 goal being carried out, or the last one, with when it was sent (seconds).
    nav: Option<(NavGoal, f64)>,
    /// The last goal's end has been reported.
    nav_reported: bool,
    goals: GoalCounts,
    effort: Effort,
    /// Decisions in a row that changed nothing.
    idle: u32,
}

impl<'w, 'a> EpisodeSim<'w, 'a> {
    /// Puts the robot at the episode's start and looks around once.
    pub fn start(world: &'w World<'a>, episode: &Episode, trace: bool) -> Result<Self, SimError> {
        let mut robot = Robot::new(world, episode, trace)?;
        let detections = robot.look_around();
        let mut effort = Effort::default();
        effort.add(Activity::LookingAround, robot.looking_steps, 0.0);
        Ok(EpisodeSim {
            robot,
            detections,
            ended: None,
            last_goal: None,
            nav: None,
            nav_reported: false,
            goals: GoalCounts::default(),
            effort,
            idle: 0,
        })
    }

    pub fn running(&self) -> bool {
        self.ended.is_none() && self.robot.running()
    }

    /// What the robot senses now.
    pub fn frame(&self) -> Frame<'_> {
        let r = &self.robot;
        Frame {
            position: r.position,
            heading: r.heading,
            steps: r.steps,
            detections: &self.detections,
            map: &r.map,
            map_revision: r.map_revision,
            seconds: r.seconds(),
            nav: self.nav_report(),
        }
    }

    /// Nav2's feedback on the goal under way, or the result of the one that ended, once.
    fn nav_report(&self) -> Option<NavReport> {
        let (nav, sent) = self.nav.as_ref()?;
        if !nav.active() && self.nav_reported {
            return None;
        }
        let here = self.robot.here();
        Some(NavReport {
            goal: nav.goal,
            state: nav.state,
            distance_remaining: nav.distance_remaining(here),
            navigation_time: self.robot.seconds() - sent,
        })
    }

    /// Carries out one decision: look around, drive towards the goal for up to the decision
    /// period, or end the episode.
    pub fn apply(&mut self, command: &Command) {
        if !self.running() {
            return;
        }
        self.count_goal(command);
        let before = (self.robot.position, self.robot.steps);
        let (looked, travelled) = (self.robot.looking_steps, self.robot.travelled);
        self.detections = Vec::new();
        // the end of the last goal went out with the frame this command answers
        self.nav_reported = self.nav.as_ref().is_some_and(|(n, _)| !n.active());
        if let Some(reason) = self.act(command) {
            self.ended = Some(reason);
        }
        let after = (self.robot.position, self.robot.steps);
        self.count_effort(command, after.1 - before.1, self.robot.looking_steps - looked, self.robot.travelled - travelled);
        self.idle = if after == before { self.idle + 1 } else { 0 };
        if self.idle >= PATIENCE && self.ended.is_none() {
            self.ended = Some(EndReason::Stuck);
        }
    }

    /// Counts a goal when it is new: another mode, or farther than [`SAME_GOAL`] from the last
    /// one (a kept goal follows its region's or frontier's centre as more of it is seen).
    fn count_goal(&mut self, command: &Command) {
        let (Some(goal), Mode::Exploring | Mode::Frontier | Mode::Approaching) = (command.goal, command.mode) else { return };
        let kept = self.last_goal.is_some_and(|(g, m)| m == command.mode && planar(&g, &goal) <= SAME_GOAL);
        self.last_goal = Some((goal, command.mode));
        if kept {
            return;
        }
        match command.mode {
            Mode::Exploring => self.goals.regions += 1,
            Mode::Frontier => self.goals.frontiers += 1,
            _ => self.goals.targets += 1,
        }
        if let Some(t) = self.robot.trace.as_mut() {
            t.subgoals.push((goal, command.mode));
        }
    }

    /// Books a decision's steps and metres: looking around as such, the rest to the goal's kind.
    fn count_effort(&mut self, command: &Command, steps: u32, looking: u32, metres: f64) {
        self.effort.add(Activity::LookingAround, looking, 0.0);
        let activity = match command.mode {
            Mode::Exploring => Activity::Regions,
            Mode::Frontier => Activity::Frontiers,
            Mode::Approaching => Activity::Approach,
            // no goal: nothing but looking around moves the robot
            _ => Activity::LookingAround,
        };
        self.effort.add(activity, steps - looking, metres);
    }

    /// Moves or senses as the command asks; the reason when it ends the episode.
    fn act(&mut self, command: &Command) -> Option<EndReason> {
        let robot = &mut self.robot;
        if command.look_around && !robot.looked_here() {
            self.detections = robot.look_around();
            if let Some((nav, _)) = &mut self.nav {
                nav.paused(robot.here(), robot.seconds());
            }
            return None;
        }
        let goal = match (command.mode, command.goal) {
            (Mode::Reached, _) => return Some(robot.stop()),
            (Mode::GaveUp, _) => return Some(EndReason::GaveUp),
            (Mode::Exploring | Mode::Frontier | Mode::Approaching, Some(goal)) => [goal[0], goal[1]],
            _ => {
                // no goal: look around once here, then there is nothing left to do
                if robot.looked_here() {
                    return Some(EndReason::NothingLeft);
                }
                self.detections = robot.look_around();
                return None;
            }
        };
        // a goal that moved is a new Nav2 goal, as the node sends one then; one that did not
        // (ended or not) is what Nav2 has
        let moved = self.nav.as_ref().is_none_or(|(n, _)| planar(&[n.goal[0], n.goal[1], 0.0], &[goal[0], goal[1], 0.0]) > NEW_NAV2_GOAL);
        if moved {
            self.nav = Some((NavGoal::new(goal, command.facing, robot.here(), robot.seconds()), robot.seconds()));
            self.nav_reported = false;
        }
        let (nav, _) = self.nav.as_mut()?;
        let before = robot.steps;
        let period = robot.params().steps_in(robot.params().decision_seconds);
        robot.drive(nav, period, &mut self.detections);
        if robot.steps == before {
            // Nav2 ended the goal where the robot stands: a look around, or a step's time
            // looking ahead (at what it came for, when approaching)
            if command.mode == Mode::Approaching || robot.looked_here() {
                robot.steps += 1;
                self.detections = robot.view();
            } else {
                self.detections = robot.look_around();
            }
        }
        None
    }

    /// The outcome, and the trace when it was asked for.
    pub fn finish(self) -> EpisodeRun {
        let outcome = self.robot.outcome(self.ended.unwrap_or(EndReason::Budget), self.goals, self.effort);
        let Robot { map, mut trace, .. } = self.robot;
        if let Some(t) = trace.as_mut() {
            t.map = Some(map);
        }
        EpisodeRun { outcome, trace }
    }
}

/// Runs one episode with the navigator choosing subgoals. With the world's `nav2_answers`,
/// Nav2's feedback and results reach the navigator before each decision, as they reach the
/// node through NavigateToPose; without, it hears only what it senses, as through `goal_pose`.
pub fn run_navigator(world: &World, episode: &Episode, navigator: &mut Navigator, trace: bool) -> Result<EpisodeRun, SimError> {
    let nav2_answers = world.params.nav2_answers;
    let mut sim = EpisodeSim::start(world, episode, trace)?;
    while sim.running() {
        let frame = sim.frame();
        if let Some(answer) = frame.nav.and_then(|r| r.answer()).filter(|_| nav2_answers) {
            navigator.on_nav2(answer);
        }
        let decision = navigator.decide(&frame.observation());
        sim.apply(&Command::from(&decision));
    }
    Ok(sim.finish())
}

/// Runs one episode along the shortest path to success: the oracle that defines SPL = 1. It
/// walks the geodesic SPL measures, pulled straight where the body fits, and stops.
pub fn run_oracle(world: &World, episode: &Episode, trace: bool) -> Result<EpisodeRun, SimError> {
    let mut robot = Robot::new(world, episode, trace)?;
    let field = world.success_field(&episode.target).unwrap_or_default();
    let path = world.body.cell_at(robot.here()).map(|cell| descend(&world.body, field, cell)).unwrap_or_default();
    for point in path.into_iter().skip(1) {
        while robot.running() && planar(&[point[0], point[1], 0.0], &[robot.position[0], robot.position[1], 0.0]) > 1e-9 {
            let before = robot.here();
            robot.step_towards(point);
            if robot.here() == before {
                break; // a bump: the geodesic's cells fit the body, so only rounding
            }
        }
    }
    let ended = if robot.running() { robot.stop() } else { EndReason::Budget };
    // the oracle only approaches: every step and metre goes to the target
    let mut effort = Effort::default();
    effort.add(Activity::Approach, robot.steps, robot.travelled);
    Ok(EpisodeRun { outcome: robot.outcome(ended, GoalCounts::default(), effort), trace: robot.trace })
}

/// Runs one episode of the paper's Random baseline: each step an action drawn uniformly from
/// Habitat's four (stop, forward 0.3 m, turn left, turn right), moving freely where the robot's
/// body fits (a forward step that does not fit is a bump: spent, not moved). Success needs the
/// stop action within the success distance, as in Habitat's ObjectNav.
pub fn run_random_actions(world: &World, episode: &Episode, seed: u64, trace: bool) -> Result<EpisodeRun, SimError> {
    let mut robot = Robot::new(world, episode, trace)?;
    let mut rng = ChaCha8Rng::seed_from_u64(episode_noise_seed(seed, &episode.scene, episode.id));
    let turn = world.params.turn_step_deg.to_radians();
    let mut ended = EndReason::Budget;
    while robot.steps < world.params.max_steps {
        robot.steps += 1;
        match rng.random_range(0..4u8) {
            0 => {
                ended = robot.stop();
                break;
            }
            1 => {
                let step = world.params.forward_step;
                let here = robot.here();
                let next = [here[0] + step * robot.heading.cos(), here[1] + step * robot.heading.sin()];
                if world.body.segment_open(here, next) {
                    (robot.position[0], robot.position[1]) = (next[0], next[1]);
                    robot.travelled += step;
                    robot.record();
                    robot.check_paper_success();
                }
            }
            2 => robot.heading += turn,
            _ => robot.heading -= turn,
        }
    }
    Ok(EpisodeRun { outcome: robot.outcome(ended, GoalCounts::default(), Effort::default()), trace: robot.trace })
}
