//! The model file: one versioned JSON artifact with the label sets, the SRG with its counts,
//! the node embeddings and how they were trained. Loading it needs no burn.
//!
//! The file carries the SHA-256 of its `model` member's exact text, so a damaged file is
//! refused rather than silently navigating with wrong numbers.

use crate::decision::{EstimatorParams, Ranker, RegionEstimator};
use crate::srg::Srg;
use crate::training::{EpochRecord, GcnParams};
use crate::versioned::{check_header, syntax_place};
use serde::{Deserialize, Serialize};
use serde_json::value::RawValue;
use sha2::{Digest, Sha256};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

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

/// The ways loading a model can fail.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModelErrorKind {
    /// The file could not be read.
    Io,
    /// Not JSON, or not the model schema.
    Syntax,
    /// Another kind of file, or another format version.
    Format,
    /// The checksum does not match: the file was damaged or edited.
    Checksum,
    /// Labels, embeddings and SRG do not agree.
    Inconsistent,
}

#[derive(Debug, thiserror::Error)]
#[error("model file {}: {problem}", path.display())]
pub struct ModelError {
    pub path: PathBuf,
    pub kind: ModelErrorKind,
    pub problem: String,
}

impl ModelError {
    pub fn kind(&self) -> ModelErrorKind {
        self.kind
    }
}

#[derive(Serialize, Deserialize)]
struct ModelFile<M> {
    format: String,
    version: u32,
    sha256: String,
    model: M,
}

impl Model {
    /// Writes the model file.
    pub fn save(&self, path: &Path) -> std::io::Result<()> {
        save_checked(path, MODEL_FORMAT, MODEL_FORMAT_VERSION, self)
    }

    /// Reads and checks a model file.
    pub fn load(path: &Path) -> Result<Model, ModelError> {
        let model: Model = load_checked(path, MODEL_FORMAT, MODEL_FORMAT_VERSION)?;
        model.check().map_err(|problem| ModelError { path: path.to_owned(), kind: ModelErrorKind::Inconsistent, problem })?;
        Ok(model)
    }

    /// Labels, embeddings and SRG agree, and every number is finite.
    pub fn check(&self) -> Result<(), String> {
        if self.region_labels != self.srg.region_labels() {
            return Err("region_labels differ from the SRG's region classes".into());
        }
        if self.object_labels != self.srg.object_labels() {
            return Err("object_labels differ from the SRG's object classes".into());
        }
        for (what, labels, rows) in [
            ("region", &self.region_labels, &self.region_embeddings),
            ("object", &self.object_labels, &self.object_embeddings),
        ] {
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

    /// Algorithm 1 over this model's SRG.
    pub fn estimator(&self, params: EstimatorParams) -> Result<RegionEstimator, String> {
        RegionEstimator::new(&self.srg, params)
    }

    /// A ranker aligned with `estimator`'s region classes.
    pub fn ranker(&self, estimator: &RegionEstimator) -> Ranker {
        self.ranker_for(estimator.region_labels())
    }

    /// A ranker whose region class `i` is `labels[i]` (classes the model lacks score as a zero vector).
    pub fn ranker_for(&self, labels: &[String]) -> Ranker {
        let by_label: HashMap<&str, &Vec<f32>> =
            self.region_labels.iter().map(String::as_str).zip(&self.region_embeddings).collect();
        let zero = vec![0.0; self.embedding_dim];
        let regions = labels.iter().map(|l| by_label.get(l.as_str()).copied().unwrap_or(&zero).clone()).collect();
        let objects = self.object_labels.iter().cloned().zip(self.object_embeddings.iter().cloned()).collect();
        Ranker::new(regions, objects)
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

/// Writes `body` as a checked file: `{"format", "version", "sha256", "model": body}`, the
/// digest taken over the exact text of `model`.
pub(crate) fn save_checked<T: Serialize>(path: &Path, format: &str, version: u32, body: &T) -> std::io::Result<()> {
    let body = serde_json::to_string(body).expect("model files always serialise");
    let file = ModelFile {
        format: format.to_owned(),
        version,
        sha256: hex(&Sha256::digest(body.as_bytes())),
        model: RawValue::from_string(body).expect("serde_json wrote valid JSON"),
    };
    std::fs::write(path, serde_json::to_string(&file).expect("model files always serialise"))
}

/// Reads a file written by [`save_checked`], refusing other formats, versions and damage.
pub(crate) fn load_checked<T: serde::de::DeserializeOwned>(path: &Path, format: &str, version: u32) -> Result<T, ModelError> {
    let fail = |kind, problem: String| ModelError { path: path.to_owned(), kind, problem };
    let text = std::fs::read_to_string(path).map_err(|e| fail(ModelErrorKind::Io, e.to_string()))?;
    let syntax = |e: serde_json::Error| fail(ModelErrorKind::Syntax, format!("{}: {e}", syntax_place(&e)));
    check_header(&text, format, version).map_err(|(place, problem)| {
        let kind = if place.starts_with("line") { ModelErrorKind::Syntax } else { ModelErrorKind::Format };
        fail(kind, format!("{place}: {problem}"))
    })?;
    let file: ModelFile<Box<RawValue>> = serde_json::from_str(&text).map_err(syntax)?;
    if hex(&Sha256::digest(file.model.get().as_bytes())) != file.sha256 {
        return Err(fail(ModelErrorKind::Checksum, "checksum mismatch: the file is damaged or was edited by hand".into()));
    }
    serde_json::from_str(file.model.get()).map_err(syntax)
}

/// SHA-256 of a file's bytes, hex, for recording training inputs.
pub fn sha256_file(path: &Path) -> std::io::Result<String> {
    Ok(hex(&Sha256::digest(std::fs::read(path)?)))
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}
