//! The model file: one versioned JSON artifact with the label sets, the SRG with its counts,
//! the node embeddings and how they were trained. Loading it needs no burn.
//!
//! The file carries the SHA-256 of its `model` member's exact text, so a damaged file is
//! refused rather than silently navigating with wrong numbers.

use crate::error::ParamError;
use crate::srg::Srg;
pub use crate::versioned::{Inconsistency, ModelError, ModelErrorKind, sha256_file};
use crate::versioned::{load_checked, save_checked};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

pub const MODEL_FORMAT: &str = "srgnav-model";
pub const MODEL_FORMAT_VERSION: u32 = 1;

/// Trained knowledge for the navigator.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Model {
    /// Region classes in GCN node order (the SRG's region labels).
    pub region_labels: Vec<String>,
    /// Object classes in GCN node order, after the regions.
    pub object_labels: Vec<String>,
    pub srg: Srg,
    pub embedding_dim: usize,
    /// One row per entry of `region_labels`.
    pub region_embeddings: Vec<Vec<f32>>,
    /// One row per entry of `object_labels`.
    pub object_embeddings: Vec<Vec<f32>>,
    pub training: TrainingMetadata,
    /// How srgnav's choice reads the embeddings, learned on training scenes by `srgnav tune`
    /// (absent until tuned: the choice then uses [`ChoiceParams::default`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub choice: Option<ChoiceFit>,
    /// The semantics-blind baselines' parameters, by policy name (`frontier`,
    /// `nearest-frontier`), tuned by `srgnav tune --policy` on the same training scenes with
    /// the same budget as srgnav's choice, so that the comparison is fair.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub baselines: BTreeMap<String, BaselineFit>,
    /// When a seen target is believed enough to stop at, fitted by `srgnav tune
    /// --verification` on the same training scenes (absent until fitted: the defaults).
    #[serde(default, rename = "verification", skip_serializing_if = "Option::is_none")]
    pub verification_fit: Option<VerificationFit>,
}

/// A semantics-blind baseline's parameters as `srgnav tune --policy` found them.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BaselineParams {
    /// explore_lite's `min_frontier_size`, metres.
    pub min_frontier_size: f64,
    /// explore_lite's `potential_scale`.
    pub potential_scale: f64,
    /// explore_lite's `gain_scale`.
    pub gain_scale: f64,
    /// nearest-frontier's standoff, metres (as srgnav's choice's).
    pub standoff: f64,
}

impl Default for BaselineParams {
    /// explore_lite's (its ROS 2 port's parameters) and srgnav's untuned standoff.
    fn default() -> Self {
        BaselineParams { min_frontier_size: 0.75, potential_scale: 3.0, gain_scale: 1.0, standoff: 1.0 }
    }
}

/// [`BaselineParams`] as tuned, and on what.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BaselineFit {
    pub params: BaselineParams,
    /// Candidates compared: the tuning budget.
    pub candidates: usize,
    pub scenes: usize,
    pub episodes: usize,
    /// The SPL the chosen parameters reached on them.
    pub spl: f64,
}

/// How srgnav weighs goals (the navigator's `UtilityChooser` reads these).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ChoiceParams {
    /// Each gain (for the GCN, its probability that a region class leads to the target,
    /// sigmoid(temperature * cosine)) is raised to this power: how far apart the gains of
    /// goals are.
    pub sharpness: f64,
    /// Metres added to every goal's path length, so that the nearest goal does not win on
    /// distance alone.
    pub standoff: f64,
    /// Where a goal's gain comes from (absent in model files tuned before it was a choice:
    /// the GCN's, as then).
    #[serde(default)]
    pub gain: GainSource,
}

impl Default for ChoiceParams {
    /// Untuned: the GCN's probabilities as they are, and a metre of standoff.
    fn default() -> Self {
        ChoiceParams { sharpness: 1.0, standoff: 1.0, gain: GainSource::Gcn }
    }
}

/// What tells how likely a goal is to lead to the target; `srgnav tune` chooses by the SPL on
/// training scenes (docs/method.md, "Choosing a goal").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GainSource {
    /// The GCN's similarity of the room's class to the target's, over the room posterior.
    #[default]
    Gcn,
    /// The room posterior times the SRG's `includes`: the chance a room of each class holds one.
    Includes,
    /// The same-region co-occurrence of the objects seen near the goal with the target: no room
    /// label involved.
    CoOccurrence,
}

impl GainSource {
    pub const ALL: [GainSource; 3] = [GainSource::Gcn, GainSource::Includes, GainSource::CoOccurrence];

    pub fn name(self) -> &'static str {
        match self {
            GainSource::Gcn => "gcn",
            GainSource::Includes => "includes",
            GainSource::CoOccurrence => "co-occurrence",
        }
    }
}

/// [`ChoiceParams`] as `srgnav tune` found them, and where.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ChoiceFit {
    pub params: ChoiceParams,
    /// Training scenes and episodes the candidates were compared on.
    pub scenes: usize,
    pub episodes: usize,
    /// The SPL the chosen parameters reached on them.
    pub spl: f64,
    /// Candidates compared (0 in files tuned before it was recorded).
    #[serde(default)]
    pub candidates: usize,
}

/// When a remembered instance of the target is believed enough to stop at; the navigator
/// also asks that it be detected again from within reach. `srgnav tune --verification` fits
/// the counts on training houses and records them in the model ([`Model::verification`]),
/// which the evaluator and srgnav_node use. The defaults, for a model without a fit, are our
/// choice: two frames tell a one-off false detection from an object, and the look from close
/// tells a hallucination that recurs from one far viewpoint; one place suffices, so that a
/// target first seen from close is not given up.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Verification {
    /// Frames it must have been detected in.
    pub min_sightings: u32,
    /// Distinct places it must have been seen from.
    pub min_viewpoints: u32,
    /// Its detections' confidences added up (1 each when the detector gives none).
    pub min_confidence: f64,
    /// Viewpoints closer together than this are one place, metres.
    pub viewpoint_spacing: f64,
    /// Decisions within reach of an instance not yet verified before it is discounted.
    pub close_look_decisions: u32,
}

impl Default for Verification {
    fn default() -> Self {
        Verification { min_sightings: 2, min_viewpoints: 1, min_confidence: 1.0, viewpoint_spacing: 0.5, close_look_decisions: 3 }
    }
}

impl Verification {
    /// Checks ranges, naming the parameter at fault.
    pub fn validate(&self) -> Result<(), ParamError> {
        ParamError::check_non_negative(&[("verification.min_confidence", self.min_confidence)])?;
        ParamError::check_positive(&[("verification.viewpoint_spacing", self.viewpoint_spacing)])?;
        if self.close_look_decisions == 0 {
            return Err(ParamError::new("verification.close_look_decisions", "must be at least 1"));
        }
        Ok(())
    }
}

/// [`Verification`] as `srgnav tune --verification` found it, and where: shared by every
/// policy, as the stop is the navigator's, not a policy's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct VerificationFit {
    pub params: Verification,
    /// Candidates compared.
    pub candidates: usize,
    pub scenes: usize,
    pub episodes: usize,
    /// The detector preset the candidates were compared under.
    pub detector: String,
    /// The SPL the chosen parameters reached on them, and the share of false stops.
    pub spl: f64,
    pub false_stops: f64,
}

impl Model {
    /// The choice's parameters: as tuned, or the defaults.
    pub fn choice_params(&self) -> ChoiceParams {
        self.choice.as_ref().map(|c| c.params).unwrap_or_default()
    }

    /// The stop's verification: as fitted, or the defaults.
    pub fn verification(&self) -> Verification {
        self.verification_fit.as_ref().map(|v| v.params.clone()).unwrap_or_default()
    }

    /// `own` with the counts the fit chose (frames, places, decisions in reach), where there is
    /// a fit; the rest (confidence, spacing) stays `own`'s.
    pub fn fitted_verification(&self, own: &Verification) -> Verification {
        match &self.verification_fit {
            Some(fit) => Verification {
                min_sightings: fit.params.min_sightings,
                min_viewpoints: fit.params.min_viewpoints,
                close_look_decisions: fit.params.close_look_decisions,
                ..own.clone()
            },
            None => own.clone(),
        }
    }
}

/// Where a model came from, enough to reproduce it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainingMetadata {
    /// `srgnav <version>`.
    pub created_by: String,
    pub inputs: Vec<InputDigest>,
    pub parameters: GcnParams,
    pub trajectories: usize,
    pub training_pairs: usize,
    pub held_out_pairs: usize,
    /// Epoch 0 (before training) and the last epoch.
    pub first_epoch: EpochRecord,
    pub last_epoch: EpochRecord,
}

/// A training input and its SHA-256.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct InputDigest {
    /// `srg`, `trajectories`, ...
    pub role: String,
    pub path: String,
    pub sha256: String,
}

impl Model {
    /// Writes the model file.
    pub fn save(&self, path: &Path) -> std::io::Result<()> {
        save_checked(path, MODEL_FORMAT, MODEL_FORMAT_VERSION, self)
    }

    /// Reads and checks a model file.
    pub fn load(path: &Path) -> Result<Model, ModelError> {
        let model: Model = load_checked(path, MODEL_FORMAT, MODEL_FORMAT_VERSION)?;
        model.check().map_err(|Inconsistency(problem)| ModelError {
            path: path.to_owned(),
            kind: ModelErrorKind::Inconsistent,
            problem,
        })?;
        Ok(model)
    }

    /// Labels, embeddings and SRG agree, and every number is finite.
    pub fn check(&self) -> Result<(), Inconsistency> {
        self.first_problem().map_err(Inconsistency)
    }

    fn first_problem(&self) -> Result<(), String> {
        self.srg.check().map_err(|(place, problem)| format!("srg.{place}: {problem}"))?;
        if self.region_labels != self.srg.region_labels() {
            return Err("region_labels differ from the SRG's region classes".into());
        }
        if self.object_labels != self.srg.object_labels() {
            return Err("object_labels differ from the SRG's object classes".into());
        }
        let temperature = self.training.parameters.temperature;
        if !(temperature.is_finite() && temperature > 0.0) {
            return Err(format!("training.parameters.temperature must be a finite number > 0, got {temperature}"));
        }
        if let Some(fit) = &self.choice {
            let ChoiceParams { sharpness, standoff, .. } = fit.params;
            if !(sharpness.is_finite() && sharpness >= 0.0 && standoff.is_finite() && standoff > 0.0) {
                return Err(format!("choice: sharpness must be >= 0 and standoff > 0, got {sharpness} and {standoff}"));
            }
        }
        if let Some(fit) = &self.verification_fit {
            fit.params.validate().map_err(|e| format!("verification.{}", e.to_string().trim_start_matches("verification.")))?;
        }
        for (policy, fit) in &self.baselines {
            let p = fit.params;
            let values = [p.min_frontier_size, p.potential_scale, p.gain_scale];
            if !(values.iter().all(|v| v.is_finite() && *v >= 0.0) && p.standoff.is_finite() && p.standoff > 0.0) {
                return Err(format!("baselines.{policy}: frontier parameters must be finite and >= 0, the standoff > 0, got {p:?}"));
            }
        }
        for (what, labels, rows) in
            [("region", &self.region_labels, &self.region_embeddings), ("object", &self.object_labels, &self.object_embeddings)]
        {
            if labels.len() != rows.len() {
                return Err(format!("{} {what} labels but {} {what} embeddings", labels.len(), rows.len()));
            }
            for (label, row) in labels.iter().zip(rows) {
                if row.len() != self.embedding_dim {
                    return Err(format!("{what} `{label}` has a {}-d embedding, expected {}", row.len(), self.embedding_dim));
                }
                if row.iter().any(|x| !x.is_finite()) {
                    return Err(format!("{what} `{label}` has a non-finite embedding value"));
                }
            }
        }
        Ok(())
    }

    /// Embedding of a region class.
    pub fn region_embedding(&self, label: &str) -> Option<&[f32]> {
        self.region_labels.iter().position(|l| l == label).map(|i| self.region_embeddings[i].as_slice())
    }

    /// Embedding of an object class.
    pub fn object_embedding(&self, label: &str) -> Option<&[f32]> {
        self.object_labels.iter().position(|l| l == label).map(|i| self.object_embeddings[i].as_slice())
    }
}

/// GCN training settings, recorded in the model file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GcnParams {
    pub epochs: usize,
    pub learning_rate: f64,
    pub hidden_dim: usize,
    pub embedding_dim: usize,
    /// Scales cosine similarity into a logit.
    pub temperature: f64,
    /// SRG edges of this weight or less are pruned (the paper: 0.5).
    pub prune_at: f64,
    pub seed: u64,
}

impl Default for GcnParams {
    fn default() -> Self {
        GcnParams { epochs: 300, learning_rate: 0.005, hidden_dim: 128, embedding_dim: 128, temperature: 5.0, prune_at: 0.5, seed: 7 }
    }
}

/// Loss and held-out separation at one epoch (epoch 0: before training).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpochRecord {
    pub epoch: usize,
    pub loss: f64,
    /// Mean cosine of held-out mostly-positive pairs (`None` without such pairs).
    pub held_out_positive: Option<f64>,
    /// Mean cosine of held-out mostly-negative pairs.
    pub held_out_negative: Option<f64>,
}
