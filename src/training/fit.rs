//! From an SRG and valid trajectories to a [`Model`]: pairs, held-out split, GCN training.

use super::gcn::{self, TrainError};
use super::{EpochRecord, GcnParams, NodeSet, normalized_adjacency, training_pairs};
use crate::decision::frames::held_out_scenes;
use crate::model::{InputDigest, Model, TrainingMetadata};
use crate::srg::Srg;
use crate::trajectory::Trajectory;

/// What [`fit`] needs besides the data.
#[derive(Clone, Debug)]
pub struct FitOptions {
    pub params: GcnParams,
    /// Share of scenes (of trajectories, with a single scene) held out to measure separation.
    pub held_out_fraction: f64,
    /// Training inputs with their digests, recorded in the model.
    pub inputs: Vec<InputDigest>,
}

/// The model and its full training curve.
#[derive(Debug)]
pub struct Fitted {
    pub model: Model,
    /// Epoch 0 (before training) then one record per epoch.
    pub history: Vec<EpochRecord>,
}

/// Trains embeddings for every SRG node and packs them into a model.
pub fn fit(srg: &Srg, trajectories: &[Trajectory], options: &FitOptions, on_epoch: impl FnMut(&EpochRecord)) -> Result<Fitted, TrainError> {
    if !(0.0..1.0).contains(&options.held_out_fraction) {
        return Err(TrainError::Parameter("held_out_fraction must be within 0..1".into()));
    }
    let nodes = NodeSet::from_srg(srg);
    let (train, held_out) = held_out_split(trajectories, options.held_out_fraction);
    let params = &options.params;
    let train_pairs = training_pairs(&nodes, train.iter().copied(), params.seed);
    let held_out_pairs = training_pairs(&nodes, held_out.iter().copied(), params.seed ^ 0x5eed);
    let adjacency = normalized_adjacency(srg, &nodes, params.prune_at);
    let trained = gcn::train(&adjacency, nodes.len(), &train_pairs.pairs, &held_out_pairs.pairs, params, on_epoch)?;
    let mut embeddings = trained.embeddings;
    let object_embeddings = embeddings.split_off(nodes.regions.len());
    let mut history = vec![trained.initial.clone()];
    history.extend(trained.history);
    let model = Model {
        region_labels: nodes.regions.clone(),
        object_labels: nodes.objects.clone(),
        srg: srg.clone(),
        embedding_dim: params.embedding_dim,
        region_embeddings: embeddings,
        object_embeddings,
        training: TrainingMetadata {
            created_by: format!("srgnav {}", env!("CARGO_PKG_VERSION")),
            inputs: options.inputs.clone(),
            parameters: params.clone(),
            trajectories: trajectories.len(),
            training_pairs: train_pairs.pairs.len(),
            held_out_pairs: held_out_pairs.pairs.len(),
            first_epoch: trained.initial,
            last_epoch: history.last().cloned().expect("at least one epoch"),
        },
        choice: None,
        baselines: Default::default(),
        verification_fit: None,
    };
    Ok(Fitted { model, history })
}

/// Splits trajectories into (train, held out): the last scenes by name are held out; with
/// one scene, every n-th trajectory.
pub fn held_out_split(trajectories: &[Trajectory], fraction: f64) -> (Vec<&Trajectory>, Vec<&Trajectory>) {
    if fraction <= 0.0 {
        return (trajectories.iter().collect(), Vec::new());
    }
    let held_out = held_out_scenes(trajectories.iter().map(|t| t.scene.as_str()), fraction);
    if !held_out.is_empty() {
        trajectories.iter().partition(|t| !held_out.contains(t.scene.as_str()))
    } else {
        let every = (1.0 / fraction).round().max(2.0) as usize;
        let (train, held): (Vec<_>, Vec<_>) = trajectories.iter().enumerate().partition(|(i, _)| i % every != 0);
        (train.into_iter().map(|(_, t)| t).collect(), held.into_iter().map(|(_, t)| t).collect())
    }
}
