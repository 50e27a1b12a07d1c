//! What the simulator knows about a scene, precomputed once: the true occupancy, where the
//! robot's body fits, and (per target class, on first use) the geodesic distance to success.

use super::detector::DetectorPreset;
use super::mapping::TruthMap;
use crate::error::ParamError;
use crate::exploration::{Cell, GridThresholds};
use crate::navigator::StepModel;
use crate::planning::{Costmap, distance_field};
use crate::scene::{Scene, WallMap};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::sync::OnceLock;

/// The simulated robot and its sensor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimParams {
    /// Metres per forward step (the paper: 0.3).
    pub forward_step: f64,
    /// Degrees per turn step (the paper: 30).
    pub turn_step_deg: f64,
    /// Objects farther than this are not detected, metres.
    pub sight_range: f64,
    /// Horizontal field of view of the detector, degrees.
    pub field_of_view_deg: f64,
    /// Success within this distance of a target instance, metres (the paper: 1.0).
    pub success_distance: f64,
    /// Simulated seconds one step takes, turn or forward: at Nav2's default controller speeds
    /// (DWB's `max_vel_x` 0.26 m/s, `max_vel_theta` 1.0 rad/s) a 0.3 m step takes 1.15 s and a
    /// 30-degree turn 0.52 s; we take one second for either. Every timeout below is in seconds.
    #[serde(default = "default_step_seconds")]
    pub step_seconds: f64,
    /// The navigator decides at least this often while the robot moves, seconds; sooner when a
    /// Nav2 goal ends or the target comes into view. Our choice, between explore_lite's
    /// `planner_frequency` defaults (1 Hz in code, 0.33 Hz in its shipped parameters).
    #[serde(default = "default_decision_seconds")]
    pub decision_seconds: f64,
    /// Whether Nav2's feedback and results reach the navigator, as through NavigateToPose
    /// (the default); without, as through `goal_pose`, it hears only what it senses.
    #[serde(default = "default_nav2_answers")]
    pub nav2_answers: bool,
    /// Episode length limit (the paper: 350).
    pub max_steps: u32,
    /// Cell size of the grid the robot maps into, metres; `f32` as in `nav_msgs/OccupancyGrid`.
    #[serde(default = "default_map_resolution")]
    pub map_resolution: f32,
    /// The detector's error model (config/detector.yaml): `exact` (the default), `typical`
    /// or `harsh`.
    #[serde(default)]
    pub detector: DetectorPreset,
    /// Extra noise on top of the preset's (the mock world's `--position-noise` and
    /// `--miss-rate`; nothing by default), and the seed of both.
    #[serde(default)]
    pub noise: DetectorNoise,
}

/// Seeded detector noise: Gaussian position noise (per horizontal axis), a chance of missing
/// each object in view, and a mean number of false detections per frame (random classes of
/// the scene, at random places in sight range). Each episode draws from its own seed.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DetectorNoise {
    /// Standard deviation of each detection's x and y, metres.
    pub position: f64,
    /// Chance that an object in view is not detected.
    pub miss_rate: f64,
    /// Mean number of false detections per frame.
    pub false_positives: f64,
    pub seed: u64,
}

impl DetectorNoise {
    pub fn validate(&self) -> Result<(), ParamError> {
        if !(self.position >= 0.0
            && self.position.is_finite()
            && (0.0..=1.0).contains(&self.miss_rate)
            && self.false_positives >= 0.0
            && self.false_positives.is_finite())
        {
            let problem = format!("position and false_positives must be finite and >= 0, miss_rate in [0, 1]; got {self:?}");
            return Err(ParamError::new("noise", problem));
        }
        Ok(())
    }

    pub fn is_off(&self) -> bool {
        self.position == 0.0 && self.miss_rate == 0.0 && self.false_positives == 0.0
    }
}

fn default_step_seconds() -> f64 {
    1.0
}

fn default_decision_seconds() -> f64 {
    3.0
}

fn default_nav2_answers() -> bool {
    true
}

fn default_map_resolution() -> f32 {
    0.1
}

impl Default for SimParams {
    fn default() -> Self {
        let steps = StepModel::default();
        SimParams {
            forward_step: steps.forward_step,
            turn_step_deg: steps.turn_step_deg,
            sight_range: 6.0,
            field_of_view_deg: 90.0,
            success_distance: 1.0,
            step_seconds: default_step_seconds(),
            decision_seconds: default_decision_seconds(),
            nav2_answers: default_nav2_answers(),
            max_steps: 350,
            map_resolution: default_map_resolution(),
            detector: DetectorPreset::default(),
            noise: DetectorNoise::default(),
        }
    }
}

impl SimParams {
    /// The robot's action space.
    pub fn steps(&self) -> StepModel {
        StepModel { forward_step: self.forward_step, turn_step_deg: self.turn_step_deg }
    }

    /// Whole steps in `seconds`, at least one.
    pub fn steps_in(&self, seconds: f64) -> u32 {
        ((seconds / self.step_seconds).round() as u32).max(1)
    }

    /// Checks ranges, naming the parameter at fault.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.check().map_err(|e| e.within("sim"))
    }

    fn check(&self) -> Result<(), ParamError> {
        ParamError::check_positive(&[
            ("forward_step", self.forward_step),
            ("turn_step_deg", self.turn_step_deg),
            ("sight_range", self.sight_range),
            ("field_of_view_deg", self.field_of_view_deg),
            ("success_distance", self.success_distance),
            ("map_resolution", f64::from(self.map_resolution)),
            ("step_seconds", self.step_seconds),
            ("decision_seconds", self.decision_seconds),
        ])?;
        if self.field_of_view_deg > 360.0 {
            return Err(ParamError::new("field_of_view_deg", format!("must be at most 360, got {}", self.field_of_view_deg)));
        }
        self.noise.validate()
    }
}

/// A scene prepared for simulation.
pub struct World<'a> {
    pub scene: &'a Scene,
    pub params: SimParams,
    /// The true occupancy, furniture included, on the grid the robot maps into.
    pub truth: TruthMap,
    /// Where the robot's body fits in the true occupancy: what a move may not leave.
    pub body: Costmap,
    /// The walls, for line of sight from anywhere.
    pub walls: WallMap,
    /// Per target class, the geodesic distance from every cell to success, computed on first
    /// use and shared by all episodes.
    success: BTreeMap<String, OnceLock<Vec<f32>>>,
}

/// The robot's radius, metres: Habitat's ObjectNav agent (0.18 m, its challenge
/// configurations), which Nav2's costmaps inflate obstacles by.
pub(crate) const ROBOT_RADIUS: f64 = 0.18;

/// A start waypoint under furniture or too near a wall moves to the nearest cell the robot
/// fits in within this, metres.
pub(crate) const START_SLACK: f64 = 1.0;

/// Why an episode cannot start from a waypoint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StartProblem {
    /// The robot's body fits nowhere within [`START_SLACK`] of it.
    Blocked,
    /// It fits, but success cannot be reached from anywhere it fits.
    Unreachable,
}

impl<'a> World<'a> {
    pub fn new(scene: &'a Scene, params: SimParams) -> Self {
        let walls = WallMap::new(&scene.walls);
        let truth = TruthMap::new(scene, params.map_resolution);
        let body = Costmap::new(&truth.grid, &GridThresholds::default(), ROBOT_RADIUS);
        let success = scene.object_categories().into_iter().map(|c| (c.to_owned(), OnceLock::new())).collect();
        World { scene, params, truth, body, walls, success }
    }

    /// Where the robot stands at the start of an episode for `target` from `waypoint`: the
    /// centre of the nearest cell within [`START_SLACK`], in sight of it (not past a wall),
    /// that its body fits in and from which success can be reached. The nearest cell the body
    /// fits in may be a pocket, open only diagonally, that no move leaves; a start there could
    /// never be an episode.
    pub fn start_at(&self, waypoint: &crate::scene::Waypoint, target: &str) -> Result<[f64; 2], StartProblem> {
        let p = [waypoint.position.x, waypoint.position.y];
        self.body.nearest_open(p, START_SLACK).ok_or(StartProblem::Blocked)?;
        let field = self.success_field(target).ok_or(StartProblem::Unreachable)?;
        let reaches = |c: Cell| field[self.body.index(c)].is_finite() && self.walls.clear(p, self.body.center(c));
        self.body.nearest_where(p, START_SLACK, reaches).map(|c| self.body.center(c)).ok_or(StartProblem::Unreachable)
    }

    /// Whether a stop at `at` succeeds: an instance of `category` whose footprint is within the
    /// success distance, with the nearest point of it in line of sight.
    pub fn stop_succeeds(&self, at: [f64; 2], category: &str) -> bool {
        // a point exactly at the success distance is in reach; allow for rounding
        let reach = self.params.success_distance + 1e-6;
        self.scene.instances_of(category).any(|o| {
            let footprint = o.footprint();
            footprint.distance_to(at) <= reach && self.walls.clear_short_of(at, footprint.nearest_point(at), SURFACE_SLACK)
        })
    }

    /// Metres from every cell to the nearest cell a stop at whose centre succeeds for
    /// `category`, moving as the robot's body can, 8-connected (at most 8% longer than the
    /// straight line between two points in the open); `None` for a class the scene lacks.
    pub fn success_field(&self, category: &str) -> Option<&[f32]> {
        let field = self.success.get(category)?.get_or_init(|| {
            let sources = self.success_cells(category);
            distance_field(&self.body, sources)
        });
        Some(field)
    }

    /// The geodesic distance from `at` to success for `category` (the shortest path SPL is
    /// measured by, and the distance DTS reports): infinite when none can be reached.
    pub fn distance_to_success(&self, at: [f64; 2], category: &str) -> f64 {
        let (Some(field), Some(cell)) = (self.success_field(category), self.body.cell_at(at)) else { return f64::INFINITY };
        // a straight move may cut a corner the field's moves do not: then from a neighbour
        let through = |c: Cell| {
            let p = self.body.center(c);
            f64::from(field[self.body.index(c)]) + (p[0] - at[0]).hypot(p[1] - at[1])
        };
        let own = f64::from(field[self.body.index(cell)]);
        if own.is_finite() { own } else { self.truth.grid.neighbours(cell, true).map(through).fold(f64::INFINITY, f64::min) }
    }

    /// The open cells from whose centre a stop succeeds for `category`.
    fn success_cells(&self, category: &str) -> Vec<Cell> {
        let reach = self.params.success_distance;
        let mut cells: Vec<Cell> = self
            .scene
            .instances_of(category)
            .flat_map(|o| {
                let f = o.footprint();
                let extent = f.half[0].hypot(f.half[1]) + reach;
                self.truth.grid.cells_within(f.centre.map(|c| c - extent), f.centre.map(|c| c + extent))
            })
            .filter(|&cell| self.body.open(cell) && self.stop_succeeds(self.body.center(cell), category))
            .collect();
        cells.sort_unstable();
        cells.dedup();
        cells
    }
}

/// A footprint's nearest point may lie this far into a wall and still be seen, metres: an
/// object against a wall touches it.
const SURFACE_SLACK: f64 = 0.05;
