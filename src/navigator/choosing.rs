//! How candidate regions get their labels and scores: the pluggable halves of a policy.

use crate::decision::{Detection, Ranker, RcnLabeler, RegionClass, RegionEstimator};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Gives remembered objects region classes (method step 4, or a stand-in for comparison).
pub trait RegionLabeler: Send {
    /// The region classes labels are indices into.
    fn region_labels(&self) -> &[String];
    /// For each object, a probability distribution over the region classes, or `None`.
    fn distributions(&self, objects: &[Detection]) -> Vec<Option<Vec<f64>>>;
}

/// A shared labeler (one estimator serves every episode of an evaluation).
impl<T: RegionLabeler + Sync> RegionLabeler for std::sync::Arc<T> {
    fn region_labels(&self) -> &[String] {
        (**self).region_labels()
    }
    fn distributions(&self, objects: &[Detection]) -> Vec<Option<Vec<f64>>> {
        (**self).distributions(objects)
    }
}

impl RegionLabeler for RegionEstimator {
    fn region_labels(&self) -> &[String] {
        RegionEstimator::region_labels(self)
    }

    fn distributions(&self, objects: &[Detection]) -> Vec<Option<Vec<f64>>> {
        let mut out = vec![None; objects.len()];
        for o in self.estimate(objects).objects {
            out[o.detection] = Some(o.distribution);
        }
        out
    }
}

/// The paper's RCN variant: a GCN over the detected objects' nearest-neighbour graph.
impl RegionLabeler for RcnLabeler {
    fn region_labels(&self) -> &[String] {
        RcnLabeler::region_labels(self)
    }

    fn distributions(&self, objects: &[Detection]) -> Vec<Option<Vec<f64>>> {
        RcnLabeler::distributions(self, objects)
    }
}

/// A candidate region as the chooser sees it.
#[derive(Clone, Debug, PartialEq)]
pub struct Candidate {
    /// One of the labeler's region classes.
    pub region: RegionClass,
    pub centroid: [f64; 3],
    /// Remembered objects in it.
    pub members: Vec<usize>,
    /// Mean probability the members give the class.
    pub confidence: f64,
}

/// Scores candidates; the navigator goes to the highest score (nearest on ties).
pub trait RegionChooser: Send {
    fn score(&mut self, candidates: &[Candidate], robot: [f64; 3]) -> Vec<f64>;
    /// Short name for explanations and reports.
    fn name(&self) -> &'static str;
    /// Whether candidate regions are goals at all; a chooser that says no leaves every choice
    /// to frontier exploration.
    fn explores_regions(&self) -> bool {
        true
    }
}

/// srgnav's choice (method step 5): cosine of the region class embedding with the target's.
pub struct EmbeddingChooser {
    scores: Vec<f64>,
}

impl EmbeddingChooser {
    /// `ranker` must be aligned with the labeler's region classes; `None` for an unknown target.
    pub fn new(ranker: &Ranker, target: &str) -> Option<Self> {
        Some(EmbeddingChooser { scores: ranker.target_scores(target)? })
    }
}

impl RegionChooser for EmbeddingChooser {
    fn score(&mut self, candidates: &[Candidate], _robot: [f64; 3]) -> Vec<f64> {
        candidates.iter().map(|c| self.scores.get(c.region.0).copied().unwrap_or(f64::NEG_INFINITY)).collect()
    }
    fn name(&self) -> &'static str {
        "srg-embedding"
    }
}

/// A random visible region: the floor any method must beat.
pub struct RandomChooser {
    rng: ChaCha8Rng,
}

impl RandomChooser {
    pub fn new(seed: u64) -> Self {
        RandomChooser { rng: ChaCha8Rng::seed_from_u64(seed) }
    }
}

impl RegionChooser for RandomChooser {
    fn score(&mut self, candidates: &[Candidate], _robot: [f64; 3]) -> Vec<f64> {
        candidates.iter().map(|_| self.rng.random::<f64>()).collect()
    }
    fn name(&self) -> &'static str {
        "random"
    }
}

/// The nearest unexplored visible region: a greedy, frontier-like explorer.
pub struct NearestChooser;

impl RegionChooser for NearestChooser {
    fn score(&mut self, candidates: &[Candidate], robot: [f64; 3]) -> Vec<f64> {
        candidates.iter().map(|c| -super::memory::planar(&c.centroid, &robot)).collect()
    }
    fn name(&self) -> &'static str {
        "nearest"
    }
}

/// No regions: every goal is a frontier, as explore_lite chooses them. The semantics-blind
/// baseline srgnav must beat.
pub struct FrontierOnlyChooser;

impl RegionChooser for FrontierOnlyChooser {
    fn score(&mut self, candidates: &[Candidate], _robot: [f64; 3]) -> Vec<f64> {
        vec![f64::NEG_INFINITY; candidates.len()]
    }
    fn name(&self) -> &'static str {
        "frontier"
    }
    fn explores_regions(&self) -> bool {
        false
    }
}
