//! ObjectNav evaluation in process: episodes, a simulator over the scene model, the paper's
//! metrics, and the policies compared (docs/evaluation.md).

mod detector;
mod episodes;
mod ground_truth;
mod labelling;
mod mapping;
pub mod metrics;
pub mod nav2;
mod perfect;
pub mod report;
mod simulator;
mod stats;
mod tune;
mod world;

pub use detector::{
    ConfidenceModel, Confusion, DEFAULT_DETECTOR_YAML, DetectionRate, DetectorConfig, DetectorConfigError, DetectorModel, DetectorPreset,
    FalsePositives, PositionNoise, episode_noise_seed,
};
pub use episodes::{Episode, OBJECTNAV_CATEGORIES, RecordFileError, make_episodes, read_episodes, write_episodes};
pub use ground_truth::GroundTruthLabeler;
pub use labelling::{HoldsScore, fit_room_params, holds_target_auc, label_quality, proposal_top1};
pub use metrics::{EndReason, EpisodeOutcome, Estimate, GoalCounts, Summary};
pub use perfect::TrueGains;
pub use simulator::{Command, EpisodeRun, EpisodeSim, Frame, SimError, Trace, run_navigator, run_oracle, run_random_actions};
pub use tune::{
    Candidate, TUNING_BUDGET, Tuned, baseline_grid, choice_grid, tune_baseline, tune_choice, tune_verification, verification_grid,
};
pub use world::{DetectorNoise, SimParams, StartProblem, World};

use crate::decision::{EstimatorError, EstimatorParams, Ranker, RcnLabeler, RegionEstimator, RoomEstimator, RoomModel, RoomParams};
use crate::error::ParamError;
use crate::model::{GainSource, Model};
use crate::navigator::{
    EmbeddingChooser, FrontierOnlyChooser, Navigator, NavigatorParams, NearestChooser, RandomChooser, RegionChooser, RegionLabeler,
    UtilityChooser,
};
use crate::scene::Scene;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::sync::Arc;

/// The policies compared on the same episodes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Policy {
    /// srgnav's choice: the frontier with the highest probability that the target is found
    /// through it per metre of path ([`UtilityChooser`]); the context of a frontier is the
    /// room posterior ([`RoomEstimator`]) of the objects near it.
    Srgnav,
    /// srgnav's choice with candidate regions as goals too, weighed the same way.
    SrgnavRegions,
    /// srgnav's explorer with semantics ignored: the nearest frontier by path length, goals at
    /// the frontier's nearest cell. srgnav minus this is what the semantic prior adds.
    NearestFrontier,
    /// The paper's rule: SRG region estimation (Algorithm 1), then the visible region whose
    /// embedding is most similar to the target's; frontiers only when no region is left.
    Paper,

    /// srgnav's choice with each goal's gain the truth: 1 when a target instance lies in the
    /// unknown space reached through a frontier (or in a region), else 0 ([`TrueGains`]): the
    /// ceiling for a prior that knows where the unseen targets are.
    PerfectPrior,
    /// srgnav's choice with the true region class of every seen object in place of the
    /// estimate: the ceiling for estimation alone.
    PerfectLabels,
    /// True region labels, ranked by the embeddings: the ceiling of better estimation.
    GroundTruthRegions,
    /// The nearest unexplored visible region: greedy, frontier-like.
    Nearest,
    /// A random unexplored visible region.
    Random,
    /// The paper's RCN region estimation (a GCN over the objects' nearest-neighbour graph) with
    /// the same embedding ranking.
    Rcn,
    /// Frontier exploration blind to semantics, as explore_lite: the cheapest frontier by
    /// distance and size; approaches the target once seen.
    Frontier,
    /// The paper's Random: uniformly random actions, stop included.
    RandomActions,
    /// The shortest path: defines SPL = 1.
    Oracle,
}

impl Policy {
    pub const ALL: [Policy; 13] = [
        Policy::Srgnav,
        Policy::Paper,
        Policy::SrgnavRegions,
        Policy::NearestFrontier,
        Policy::PerfectPrior,
        Policy::PerfectLabels,
        Policy::Rcn,
        Policy::GroundTruthRegions,
        Policy::Nearest,
        Policy::Random,
        Policy::Frontier,
        Policy::RandomActions,
        Policy::Oracle,
    ];

    /// The headroom's bounds, which read the truth: perfect-prior and perfect-labels.
    pub fn is_bound(self) -> bool {
        matches!(self, Policy::PerfectPrior | Policy::PerfectLabels)
    }

    pub fn name(self) -> &'static str {
        match self {
            Policy::Srgnav => "srgnav",
            Policy::Paper => "paper",
            Policy::SrgnavRegions => "srgnav-regions",
            Policy::NearestFrontier => "nearest-frontier",
            Policy::PerfectPrior => "perfect-prior",
            Policy::PerfectLabels => "perfect-labels",
            Policy::GroundTruthRegions => "ground-truth-regions",
            Policy::Nearest => "nearest",
            Policy::Random => "random",
            Policy::Rcn => "rcn",
            Policy::Frontier => "frontier",
            Policy::RandomActions => "random-actions",
            Policy::Oracle => "oracle",
        }
    }
}

/// Settings for one evaluation run.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EvalConfig {
    pub sim: SimParams,
    pub navigator: NavigatorParams,
    pub estimator: EstimatorParams,
    /// Seeds the random policy (mixed with each episode's id).
    pub seed: u64,
}

/// One episode's result.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpisodeResult {
    pub scene: String,
    pub episode: usize,
    pub target: String,
    pub policy: Policy,
    pub outcome: EpisodeOutcome,
}

/// What the policies know: the model (SRG and embeddings) and, for [`Policy::Rcn`], an RCN.
#[derive(Clone, Copy)]
pub struct Knowledge<'a> {
    pub model: &'a Model,
    pub rcn: Option<&'a Arc<RcnLabeler>>,
}

impl<'a> From<&'a Model> for Knowledge<'a> {
    fn from(model: &'a Model) -> Self {
        Knowledge { model, rcn: None }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    #[error("episode {episode} names scene `{scene}`, which is not among the scenes given")]
    MissingScene { episode: usize, scene: String },
    #[error("episode {episode} of scene `{scene}` targets `{target}`, a category the model does not know")]
    UnknownTarget { episode: usize, scene: String, target: String },
    #[error("scene `{0}` has an empty navigation graph: nothing can move in it")]
    EmptyGraph(String),
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error("invalid parameters: {0}")]
    Parameters(#[from] ParamError),
    #[error(transparent)]
    Estimator(#[from] EstimatorError),
    #[error("the rcn policy needs an RCN (srgnav train-rcn)")]
    NoRcn,
}

/// Builds the navigator a policy uses for one episode.
fn navigator(
    policy: Policy,
    knowledge: Knowledge,
    world: &World,
    estimator: &Arc<RegionEstimator>,
    truth: &Arc<GroundTruthLabeler>,
    episode: &Episode,
    config: &EvalConfig,
) -> Result<Navigator, EvalError> {
    let model = knowledge.model;
    let unknown = || EvalError::UnknownTarget { episode: episode.id, scene: episode.scene.clone(), target: episode.target.clone() };
    let embedding = |labels: &[String]| -> Result<Box<dyn RegionChooser>, EvalError> {
        Ok(Box::new(EmbeddingChooser::new(&Ranker::from_model(model, labels), &episode.target).ok_or_else(unknown)?))
    };
    let (labeler, chooser): (Box<dyn RegionLabeler>, Box<dyn RegionChooser>) = match policy {
        Policy::Paper => (Box::new(estimator.clone()), embedding(estimator.region_labels())?),
        Policy::Srgnav | Policy::SrgnavRegions | Policy::PerfectPrior | Policy::PerfectLabels => {
            let regions = policy == Policy::SrgnavRegions;
            // rooms label the context better than Algorithm 1 (docs/results.md)
            let rooms = RoomEstimator::new(&model.srg, RoomParams::default())?;
            let labels = RoomModel::region_labels(&rooms).to_vec();
            let mut params = model.choice_params();
            // the ceiling for estimation needs a gain that reads the rooms: where the tuned one
            // does not (co-occurrence), room posterior × includes with its sharpness
            if policy == Policy::PerfectLabels && params.gain == GainSource::CoOccurrence {
                params.gain = GainSource::Includes;
            }
            let chooser = UtilityChooser::with_params(model, params, &labels, &episode.target, regions);
            match policy {
                Policy::PerfectPrior => {
                    (Box::new(rooms), Box::new(chooser.with_true_gains(Box::new(TrueGains::new(world, &episode.target)))))
                }
                Policy::PerfectLabels => (Box::new(GroundTruthLabeler::new(world.scene, &labels)), Box::new(chooser)),
                _ => (Box::new(rooms), Box::new(chooser)),
            }
        }
        Policy::GroundTruthRegions => (Box::new(truth.clone()), embedding(truth.region_labels())?),
        Policy::Rcn => {
            let rcn = knowledge.rcn.ok_or(EvalError::NoRcn)?;
            (Box::new(rcn.clone()), embedding(rcn.region_labels())?)
        }
        Policy::Nearest => (Box::new(estimator.clone()), Box::new(NearestChooser)),
        Policy::Random => (Box::new(estimator.clone()), Box::new(RandomChooser::new(episodes::episode_seed(config.seed, episode.id)))),
        Policy::Frontier => (Box::new(estimator.clone()), Box::new(FrontierOnlyChooser)),
        Policy::NearestFrontier => {
            let standoff = model.baselines.get(policy.name()).map_or(model.choice_params().standoff, |fit| fit.params.standoff);
            (Box::new(estimator.clone()), Box::new(UtilityChooser::blind(standoff)))
        }
        Policy::Oracle | Policy::RandomActions => unreachable!("{} needs no navigator", policy.name()),
    };
    let mut params = config.navigator.clone();
    // the stop's verification, once fitted, is every policy's: the stop is the navigator's
    params.verification = model.fitted_verification(&params.verification);
    // a baseline tuned as srgnav's choice was (`srgnav tune --policy`) runs with its own fit
    if let Some(fit) = model.baselines.get(policy.name()) {
        params.frontier.min_size = fit.params.min_frontier_size;
        params.frontier.potential_scale = fit.params.potential_scale;
        params.frontier.gain_scale = fit.params.gain_scale;
    }
    params.success_distance = config.sim.success_distance;
    params.max_steps = config.sim.max_steps;
    Ok(Navigator::new(&episode.target, labeler, chooser, params)?)
}

/// Runs every episode under `policy`, in parallel. Results come back in episode order.
pub fn evaluate<'a>(
    knowledge: impl Into<Knowledge<'a>>,
    scenes: &[Scene],
    episodes: &[Episode],
    policy: Policy,
    config: &EvalConfig,
) -> Result<Vec<EpisodeResult>, EvalError> {
    let knowledge = knowledge.into();
    let model = knowledge.model;
    if policy == Policy::Rcn && knowledge.rcn.is_none() {
        return Err(EvalError::NoRcn);
    }
    config.sim.validate()?;
    let estimator = Arc::new(RegionEstimator::new(&model.srg, config.estimator.clone())?);
    let by_name: HashMap<&str, &Scene> = scenes.iter().map(|s| (s.name.as_str(), s)).collect();
    for e in episodes {
        let scene = by_name.get(e.scene.as_str()).ok_or_else(|| EvalError::MissingScene { episode: e.id, scene: e.scene.clone() })?;
        if scene.nav.waypoints.is_empty() || scene.nav.edges.is_empty() {
            return Err(EvalError::EmptyGraph(scene.name.clone()));
        }
        if !model.object_labels.contains(&e.target) {
            return Err(EvalError::UnknownTarget { episode: e.id, scene: e.scene.clone(), target: e.target.clone() });
        }
    }
    let worlds: HashMap<&str, (World, Arc<GroundTruthLabeler>)> = scenes
        .par_iter()
        .filter(|s| episodes.iter().any(|e| e.scene == s.name))
        .map(|s| (s.name.as_str(), (World::new(s, config.sim.clone()), Arc::new(GroundTruthLabeler::new(s, estimator.region_labels())))))
        .collect();
    episodes
        .par_iter()
        .map(|e| {
            let (world, truth) = &worlds[e.scene.as_str()];
            let run = run_policy(policy, knowledge, world, &estimator, truth, e, config, false)?;
            Ok(EpisodeResult { scene: e.scene.clone(), episode: e.id, target: e.target.clone(), policy, outcome: run.outcome })
        })
        .collect()
}

/// Writes per-episode results as JSON lines.
pub fn write_results(path: &std::path::Path, results: &[EpisodeResult]) -> std::io::Result<()> {
    crate::jsonl::write(path, results)
}

/// Reads per-episode results (ours, or the mock world's over ROS, which adds fields).
pub fn read_results(path: &std::path::Path) -> Result<Vec<EpisodeResult>, RecordFileError> {
    crate::jsonl::read(path, |r: &EpisodeResult| if r.outcome.shortest > 0.0 { Ok(()) } else { Err("outcome.shortest must be > 0".into()) })
        .map_err(RecordFileError::reading("results", path))
}

/// Runs one episode with its trace, for pictures.
pub fn trace_episode<'a>(
    knowledge: impl Into<Knowledge<'a>>,
    scene: &Scene,
    episode: &Episode,
    policy: Policy,
    config: &EvalConfig,
) -> Result<EpisodeRun, EvalError> {
    let knowledge = knowledge.into();
    let model = knowledge.model;
    let estimator = Arc::new(RegionEstimator::new(&model.srg, config.estimator.clone())?);
    let truth = Arc::new(GroundTruthLabeler::new(scene, estimator.region_labels()));
    let world = World::new(scene, config.sim.clone());
    run_policy(policy, knowledge, &world, &estimator, &truth, episode, config, true)
}

/// One episode under one policy.
#[allow(clippy::too_many_arguments)]
fn run_policy(
    policy: Policy,
    knowledge: Knowledge,
    world: &World,
    estimator: &Arc<RegionEstimator>,
    truth: &Arc<GroundTruthLabeler>,
    episode: &Episode,
    config: &EvalConfig,
    trace: bool,
) -> Result<EpisodeRun, EvalError> {
    Ok(match policy {
        Policy::Oracle => run_oracle(world, episode, trace)?,
        Policy::RandomActions => run_random_actions(world, episode, config.seed, trace)?,
        _ => run_navigator(world, episode, &mut navigator(policy, knowledge, world, estimator, truth, episode, config)?, trace)?,
    })
}
