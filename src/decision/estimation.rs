//! Visible-region estimation, the paper's Algorithm 1.
//!
//! For each detected object, the evidence is the object itself and its `k` nearest detected
//! objects within `max_distance`. With a uniform prior over region classes,
//! p(R | evidence) ∝ Π p(o | R), computed in log space. The raw `includes` weights are often
//! zero (the product would be zero), so p(o | R) is smoothed ([`Smoothing`]); by default
//! towards the share of all regions that hold o, so that a rarely seen region class is not
//! made a plausible home for every object. Objects sharing the argmax label form one visible
//! region.

use super::neighbours::nearest_neighbours;
use crate::error::ParamError;
use crate::srg::Srg;
use rustc_hash::FxHashMap;
use serde::{Deserialize, Serialize};

/// A detected object in the map frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Detection {
    /// Object class, an mpcat40 name.
    pub label: String,
    /// Metres, map frame.
    pub position: [f64; 3],
    /// Detector confidence in 0..1, used as an evidence weight when enabled.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub confidence: Option<f64>,
}

/// A region class: an index into the region classes of whoever labelled the objects (the
/// estimator's [`RegionEstimator::region_labels`], an RCN's, the ground truth's). Not a region
/// of a scene (those are `usize` ids into `Scene::regions`) and not a GCN node.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(transparent)]
pub struct RegionClass(pub usize);

impl RegionClass {
    pub fn index(self) -> usize {
        self.0
    }

    /// This class's name in `labels`, the label set it indexes.
    pub fn label(self, labels: &[String]) -> &str {
        labels.get(self.0).map_or("", String::as_str)
    }
}

/// Algorithm 1's settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EstimatorParams {
    /// Neighbours taken as evidence besides the object itself (the paper: 4).
    pub k: usize,
    /// Neighbours farther than this are not evidence, metres (the paper: 10).
    pub max_distance: f64,
    /// How p(o | R) is smoothed.
    pub smoothing: Smoothing,
    /// Weight each object's log-likelihood by its detection confidence.
    pub confidence_weighting: bool,
}

impl Default for EstimatorParams {
    fn default() -> Self {
        EstimatorParams { k: 4, max_distance: 10.0, smoothing: Smoothing::default(), confidence_weighting: false }
    }
}

/// Smoothing of p(o | R) = c / n, where n regions of class R were seen and c of them held o.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind", content = "strength")]
pub enum Smoothing {
    /// (c + m·b) / (n + m), where b is the share of all regions (any class) holding o: the
    /// m-estimate, which shrinks a rarely seen class towards the average region.
    Background(f64),
    /// (c + α) / (n + 2α): Laplace-Lidstone, the mean under a Beta(α, α) prior.
    Additive(f64),
}

impl Default for Smoothing {
    fn default() -> Self {
        Smoothing::Background(1.0)
    }
}

impl Smoothing {
    pub fn strength(self) -> f64 {
        match self {
            Smoothing::Background(s) | Smoothing::Additive(s) => s,
        }
    }

    /// Smoothed p(o | R) from c, n and the background share b.
    fn apply(self, containing: f64, regions: f64, background: f64) -> f64 {
        match self {
            Smoothing::Background(m) => (containing + m * background) / (regions + m),
            Smoothing::Additive(a) => (containing + a) / (regions + 2.0 * a),
        }
    }
}

impl EstimatorParams {
    /// Checks ranges, naming the parameter at fault.
    pub fn validate(&self) -> Result<(), ParamError> {
        ParamError::check_non_negative(&[("max_distance", self.max_distance)])?;
        ParamError::check_at_most(&[("max_distance", self.max_distance)], MAX_DISTANCE)?;
        ParamError::check_at_most(&[("k", self.k as f64)], MAX_K as f64)?;
        ParamError::check_positive(&[("smoothing.strength", self.smoothing.strength())])
    }
}

/// The farthest a neighbour or a link may be, metres: beyond any building, and small enough
/// that every squared distance within it is finite.
pub const MAX_DISTANCE: f64 = 1e6;

/// The most neighbours Algorithm 1 may take as evidence: more would be "all of them", and
/// each object's evidence list is sized for k.
pub const MAX_K: usize = 1000;

/// Why a detection was not used.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum IgnoreReason {
    UnknownLabel,
    NonFinitePosition,
    InvalidConfidence,
}

/// One detection's estimate.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectEstimate {
    /// Index of the detection in the input.
    pub detection: usize,
    /// Most probable region class.
    pub region: RegionClass,
    /// p(R | evidence) over [`RegionEstimator::region_labels`], summing to 1.
    pub distribution: Vec<f64>,
    /// Detections used as evidence: this one first, then its neighbours, nearest first.
    pub evidence: Vec<usize>,
}

/// Detections that share a most probable region class.
#[derive(Clone, Debug, PartialEq)]
pub struct VisibleRegion {
    pub region: RegionClass,
    /// Detection indices.
    pub members: Vec<usize>,
    /// Mean position of the members.
    pub centroid: [f64; 3],
    /// Mean probability the members give this class.
    pub confidence: f64,
}

/// Algorithm 1's output for one frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Estimate {
    pub objects: Vec<ObjectEstimate>,
    /// Sorted by region class index.
    pub regions: Vec<VisibleRegion>,
    pub ignored: Vec<(usize, IgnoreReason)>,
}

/// Why an estimator cannot be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EstimatorError {
    #[error(transparent)]
    Params(#[from] ParamError),
    #[error("the SRG has no region classes seen in a scene")]
    NoRegionClasses,
}

/// Algorithm 1 over a fixed SRG: the smoothed log-likelihood table is built once.
#[derive(Clone, Debug)]
pub struct RegionEstimator {
    region_labels: Vec<String>,
    object_index: FxHashMap<String, usize>,
    /// log p(o | R), one row of `region_labels.len()` per object class.
    log_likelihood: Vec<f64>,
    params: EstimatorParams,
}

impl RegionEstimator {
    /// Region classes are those the SRG saw in scenes (classes known only from paths have no
    /// `includes` evidence and are never estimated).
    pub fn new(srg: &Srg, params: EstimatorParams) -> Result<Self, EstimatorError> {
        params.validate()?;
        let region_labels: Vec<String> = srg.region_instances.iter().filter(|(_, n)| **n > 0).map(|(r, _)| r.clone()).collect();
        if region_labels.is_empty() {
            return Err(EstimatorError::NoRegionClasses);
        }
        let objects = srg.object_labels();
        let containing =
            |region: &str, object: &str| srg.regions_containing.get(region).and_then(|m| m.get(object)).copied().unwrap_or(0) as f64;
        let all_regions: f64 = region_labels.iter().map(|r| srg.region_instances[r] as f64).sum();
        let mut log_likelihood = Vec::with_capacity(objects.len() * region_labels.len());
        for object in &objects {
            let background = region_labels.iter().map(|r| containing(r, object)).sum::<f64>() / all_regions;
            for region in &region_labels {
                let regions = srg.region_instances[region] as f64;
                log_likelihood.push(params.smoothing.apply(containing(region, object), regions, background).ln());
            }
        }
        let object_index = objects.into_iter().enumerate().map(|(i, o)| (o, i)).collect();
        Ok(RegionEstimator { region_labels, object_index, log_likelihood, params })
    }

    pub fn region_labels(&self) -> &[String] {
        &self.region_labels
    }

    pub fn params(&self) -> &EstimatorParams {
        &self.params
    }

    /// Whether `label` is an object class the SRG knows.
    pub fn knows_object(&self, label: &str) -> bool {
        self.object_index.contains_key(label)
    }

    /// Runs Algorithm 1 on one frame of detections.
    pub fn estimate(&self, detections: &[Detection]) -> Estimate {
        let mut estimate = Estimate::default();
        // (detection index, object class row, evidence weight) of the usable detections
        let mut usable: Vec<(usize, usize, f64)> = Vec::with_capacity(detections.len());
        for (i, d) in detections.iter().enumerate() {
            match self.admit(d) {
                Ok((row, weight)) => usable.push((i, row, weight)),
                Err(reason) => estimate.ignored.push((i, reason)),
            }
        }
        if usable.is_empty() {
            return estimate;
        }
        let points: Vec<[f64; 3]> = usable.iter().map(|&(i, _, _)| detections[i].position).collect();
        let neighbours = nearest_neighbours(&points, self.params.k, self.params.max_distance);
        let mut log_posterior = vec![0.0; self.region_labels.len()];
        for (u, mut evidence) in neighbours.into_iter().enumerate() {
            evidence.insert(0, u);
            let (region, distribution) = self.posterior(evidence.iter().map(|&v| (usable[v].1, usable[v].2)), &mut log_posterior);
            evidence.iter_mut().for_each(|v| *v = usable[*v].0);
            estimate.objects.push(ObjectEstimate { detection: usable[u].0, region, distribution, evidence });
        }
        estimate.regions = group_by_region(&estimate.objects, detections);
        estimate
    }

    /// p(R | evidence) from the evidence's (class row, weight), the object first and then its
    /// neighbours nearest first: the one place the posterior is summed, so that an estimate
    /// kept up to date ([`super::live`]) is bit-equal to one made from scratch.
    /// `log_posterior` is scratch space of one entry per region class.
    pub(crate) fn posterior(&self, evidence: impl Iterator<Item = (usize, f64)>, log_posterior: &mut [f64]) -> (RegionClass, Vec<f64>) {
        let regions = self.region_labels.len();
        log_posterior.fill(0.0);
        for (row, weight) in evidence {
            let likelihood = &self.log_likelihood[row * regions..(row + 1) * regions];
            for (lp, ll) in log_posterior.iter_mut().zip(likelihood) {
                *lp += weight * ll;
            }
        }
        normalise(log_posterior)
    }

    /// The class row and evidence weight of a usable detection, or why it is not usable.
    pub(crate) fn admit(&self, d: &Detection) -> Result<(usize, f64), IgnoreReason> {
        if d.position.iter().any(|c| !c.is_finite()) {
            return Err(IgnoreReason::NonFinitePosition);
        }
        let weight = match (self.params.confidence_weighting, d.confidence) {
            (_, Some(c)) if !(0.0..=1.0).contains(&c) => return Err(IgnoreReason::InvalidConfidence),
            (true, Some(c)) => c,
            _ => 1.0,
        };
        let row = *self.object_index.get(&d.label).ok_or(IgnoreReason::UnknownLabel)?;
        Ok((row, weight))
    }
}

/// Softmax of log-probabilities; returns the argmax (lowest index on ties) and the distribution.
fn normalise(log_posterior: &[f64]) -> (RegionClass, Vec<f64>) {
    let (best, max) =
        log_posterior.iter().enumerate().fold((0, f64::NEG_INFINITY), |(bi, bv), (i, &v)| if v > bv { (i, v) } else { (bi, bv) });
    let mut distribution: Vec<f64> = log_posterior.iter().map(|lp| (lp - max).exp()).collect();
    let total: f64 = distribution.iter().sum();
    distribution.iter_mut().for_each(|p| *p /= total);
    (RegionClass(best), distribution)
}

fn group_by_region(objects: &[ObjectEstimate], detections: &[Detection]) -> Vec<VisibleRegion> {
    let mut by_region: std::collections::BTreeMap<RegionClass, Vec<&ObjectEstimate>> = Default::default();
    for o in objects {
        by_region.entry(o.region).or_default().push(o);
    }
    by_region
        .into_iter()
        .map(|(region, members)| {
            let n = members.len() as f64;
            let mut centroid = [0.0; 3];
            for m in &members {
                for (c, p) in centroid.iter_mut().zip(detections[m.detection].position) {
                    *c += p / n;
                }
            }
            VisibleRegion {
                region,
                confidence: members.iter().map(|m| m.distribution[region.0]).sum::<f64>() / n,
                members: members.iter().map(|m| m.detection).collect(),
                centroid,
            }
        })
        .collect()
}
