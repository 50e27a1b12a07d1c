//! ObjectNav metrics as pure functions over an episode record (so they can be unit-tested
//! against hand-computed episodes, unlike simulators that compute them in place).
//!
//! - Success: the policy stopped within the success distance (1.0 m) of the footprint of an
//!   instance of the target, with the instance in line of sight (Habitat's ObjectNav: a STOP
//!   near a real instance). A stop anywhere else is a false stop.
//! - Paper success: the paper's rule, kept beside ours: the robot came within the success
//!   distance of an instance's box at any time, stop or not, in sight or not.
//! - SPL (Anderson et al. 2018, "On Evaluation of Embodied Navigation Agents"):
//!   S · l / max(p, l), l the shortest path length to success, p the path length travelled.
//! - SoftSPL (Datta et al. 2020, "Integrating Egocentric Localization for More Realistic
//!   Point-Goal Navigation Agents"): max(0, 1 − d_T / d_0) · l / max(p, l), d_0 and d_T the
//!   geodesic distances to success at the start and at the end.
//! - DTS (distance to success): d_T, the geodesic distance from where the robot stopped to the
//!   success boundary (0 on success).

use serde::{Deserialize, Serialize};

/// What one episode produced, the input of every metric.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EpisodeOutcome {
    /// A stop in reach of a true instance.
    pub success: bool,
    /// The paper's rule: within the success distance of an instance's box at any time.
    #[serde(default)]
    pub paper_success: bool,
    /// l: shortest path length from the start to success, metres (> 0).
    pub shortest: f64,
    /// p: path length travelled, metres.
    pub travelled: f64,
    /// d_T: geodesic distance to success where the robot stopped, metres (0 on success).
    pub distance_to_success: f64,
    pub steps: u32,
    /// Step at which success came, if it did.
    pub success_step: Option<u32>,
    /// Why the episode ended (absent in results written before it was recorded).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ended: Option<EndReason>,
    /// The goals the policy set, by kind.
    #[serde(default)]
    pub goals: GoalCounts,
    /// Where the steps and the path went.
    #[serde(default)]
    pub effort: Effort,
}

/// Why an episode ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EndReason {
    /// Stopped within the success distance of a true target instance, in sight of it.
    Success,
    /// The step budget was spent.
    Budget,
    /// The policy had nowhere left to go: no region, no reachable frontier.
    NothingLeft,
    /// The policy stopped (declared the target reached) out of reach or out of sight of
    /// every true instance.
    #[serde(alias = "false_reach")]
    FalseStop,
    /// The policy gave up (its own step count said the budget was spent).
    GaveUp,
    /// The robot stood still for too many decisions in a row.
    Stuck,
}

impl EndReason {
    pub const ALL: [EndReason; 6] =
        [EndReason::Success, EndReason::Budget, EndReason::NothingLeft, EndReason::FalseStop, EndReason::GaveUp, EndReason::Stuck];

    pub fn name(self) -> &'static str {
        match self {
            EndReason::Success => "success",
            EndReason::Budget => "budget spent",
            EndReason::NothingLeft => "nothing left to explore",
            EndReason::FalseStop => "false stop",
            EndReason::GaveUp => "gave up",
            EndReason::Stuck => "stuck",
        }
    }
}

/// How many distinct goals of each kind a policy set in an episode.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default)]
pub struct GoalCounts {
    pub regions: u32,
    pub frontiers: u32,
    pub targets: u32,
}

/// What the robot was doing with its steps and its path.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Activity {
    /// Going to a candidate region.
    Regions,
    /// Going to a frontier of the grid.
    Frontiers,
    /// Approaching a seen target.
    Approach,
    /// Turning on the spot to see all round.
    LookingAround,
}

impl Activity {
    pub const ALL: [Activity; 4] = [Activity::Regions, Activity::Frontiers, Activity::Approach, Activity::LookingAround];

    pub fn name(self) -> &'static str {
        match self {
            Activity::Regions => "to regions",
            Activity::Frontiers => "to frontiers",
            Activity::Approach => "approaching",
            Activity::LookingAround => "looking around",
        }
    }
}

/// An episode's steps and metres, by activity (indexed as [`Activity::ALL`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Effort {
    pub steps: [u32; 4],
    pub metres: [f64; 4],
}

impl Effort {
    pub fn add(&mut self, activity: Activity, steps: u32, metres: f64) {
        let i = activity as usize;
        self.steps[i] += steps;
        self.metres[i] += metres;
    }
}

pub fn success(o: &EpisodeOutcome) -> f64 {
    f64::from(u8::from(o.success))
}

/// The paper's success: [`EpisodeOutcome::paper_success`].
pub fn paper_success(o: &EpisodeOutcome) -> f64 {
    f64::from(u8::from(o.paper_success))
}

/// Shortest over actual path length, capped at 1.
fn efficiency(o: &EpisodeOutcome) -> f64 {
    if o.shortest <= 0.0 { 1.0 } else { o.shortest / o.travelled.max(o.shortest) }
}

pub fn spl(o: &EpisodeOutcome) -> f64 {
    success(o) * efficiency(o)
}

pub fn soft_spl(o: &EpisodeOutcome) -> f64 {
    let progress = if o.shortest <= 0.0 { 1.0 } else { (1.0 - o.distance_to_success / o.shortest).max(0.0) };
    progress * efficiency(o)
}

pub fn dts(o: &EpisodeOutcome) -> f64 {
    o.distance_to_success
}

/// A mean with its 95% confidence half-width (normal approximation, 1.96 · s / √n).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    pub mean: f64,
    pub ci95: f64,
}

impl Estimate {
    pub fn of(values: impl IntoIterator<Item = f64>) -> Estimate {
        let values: Vec<f64> = values.into_iter().collect();
        let n = values.len() as f64;
        if values.is_empty() {
            return Estimate { mean: f64::NAN, ci95: f64::NAN };
        }
        let mean = values.iter().sum::<f64>() / n;
        if values.len() < 2 {
            return Estimate { mean, ci95: f64::NAN };
        }
        let variance = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
        Estimate { mean, ci95: 1.96 * (variance / n).sqrt() }
    }
}

/// The four metrics over a set of episodes.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub episodes: usize,
    pub success: Estimate,
    /// The paper's rule, for figures beside the paper's.
    pub paper_success: Estimate,
    pub spl: Estimate,
    pub soft_spl: Estimate,
    pub dts: Estimate,
    /// Share of episodes ended by a stop away from every true instance.
    #[serde(default)]
    pub false_stops: Estimate,
}

impl Summary {
    pub fn of<'a>(outcomes: impl IntoIterator<Item = &'a EpisodeOutcome> + Clone) -> Summary {
        let metric = |f: fn(&EpisodeOutcome) -> f64| Estimate::of(outcomes.clone().into_iter().map(f));
        Summary {
            episodes: outcomes.clone().into_iter().count(),
            success: metric(success),
            paper_success: metric(paper_success),
            spl: metric(spl),
            soft_spl: metric(soft_spl),
            dts: metric(dts),
            false_stops: metric(|o| f64::from(u8::from(o.ended == Some(EndReason::FalseStop)))),
        }
    }
}

/// Share of episodes that succeeded within `budget` steps.
pub fn success_within<'a>(outcomes: impl IntoIterator<Item = &'a EpisodeOutcome>, budget: u32) -> f64 {
    let (mut hits, mut n) = (0usize, 0usize);
    for o in outcomes {
        n += 1;
        hits += usize::from(o.success_step.is_some_and(|s| s <= budget));
    }
    if n == 0 { f64::NAN } else { hits as f64 / n as f64 }
}
