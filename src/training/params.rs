//! Training settings and per-epoch records: plain data, so the model file can carry them
//! without the `train` feature.

use serde::{Deserialize, Serialize};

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
