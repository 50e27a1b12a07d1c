//! Training the paper's RCN variant in burn: a GCN over each frame's k-nearest-object graph,
//! one-hot object classes in, region classes out, cross-entropy against the true regions.
//! Frames are batched as one block-diagonal graph. The weights are exported to
//! [`crate::decision::Rcn`], which runs without burn.

use super::gcn::{Gcn, TrainError, scalar};
use crate::decision::EstimatorParams;
use crate::decision::frames::{Frame, frames, held_out_scenes};
use crate::decision::neighbours::nearest_neighbours;
use crate::decision::rcn::{NormalisedGraph, Rcn, RcnLayer, RcnTraining};
use crate::scene::Scene;
use burn::optim::{AdamConfig, GradientsParams};
use burn::tensor::activation::log_softmax;
use burn::tensor::{Device, Tensor, TensorData};
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeSet, HashMap};
use std::time::Instant;

/// RCN training settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RcnParams {
    pub epochs: usize,
    pub learning_rate: f64,
    pub hidden_dim: usize,
    /// Graph edges: k nearest objects within `max_distance` (as Algorithm 1's evidence).
    pub k: usize,
    pub max_distance: f64,
    /// Frames per gradient step.
    pub batch_frames: usize,
    /// Objects within this distance of a waypoint, in line of sight, make its frame.
    pub sight_range: f64,
    pub held_out_fraction: f64,
    pub seed: u64,
}

impl Default for RcnParams {
    fn default() -> Self {
        RcnParams {
            epochs: 40,
            learning_rate: 0.01,
            hidden_dim: 64,
            k: 4,
            max_distance: 10.0,
            batch_frames: 64,
            sight_range: 6.0,
            held_out_fraction: 0.2,
            seed: 7,
        }
    }
}

/// Trains an RCN on the frames of `scenes`; `on_epoch(epoch, loss)` sees the progress.
pub fn train_rcn(scenes: &[Scene], params: &RcnParams, mut on_epoch: impl FnMut(usize, f64)) -> Result<Rcn, TrainError> {
    if params.epochs == 0 || params.batch_frames == 0 || params.hidden_dim == 0 {
        return Err(TrainError::Parameter("epochs, batch_frames and hidden_dim must be at least 1".into()));
    }
    if !(params.learning_rate.is_finite() && params.learning_rate > 0.0) {
        return Err(TrainError::Parameter("learning_rate must be a positive number".into()));
    }
    // the graph's neighbours are found as Algorithm 1's evidence is, within its limits
    EstimatorParams { k: params.k, max_distance: params.max_distance, ..EstimatorParams::default() }
        .validate()
        .map_err(|e| TrainError::Parameter(e.to_string()))?;
    let started = Instant::now();
    let object_labels: Vec<String> =
        scenes.iter().flat_map(|s| s.objects.iter().map(|o| o.category.clone())).collect::<BTreeSet<_>>().into_iter().collect();
    let region_labels: Vec<String> =
        scenes.iter().flat_map(|s| s.regions.iter().map(|r| r.label.clone())).collect::<BTreeSet<_>>().into_iter().collect();
    if object_labels.is_empty() {
        return Err(TrainError::EmptyGraph);
    }
    let held_out = held_out_scenes(scenes.iter().map(|s| s.name.as_str()), params.held_out_fraction);
    let (mut train, test): (Vec<Frame>, Vec<Frame>) =
        scenes.iter().flat_map(|s| frames(s, params.sight_range)).partition(|f| !held_out.contains(f.scene.as_str()));
    if train.is_empty() {
        return Err(TrainError::NoPairs);
    }
    let index = |labels: &[String]| labels.iter().enumerate().map(|(i, l)| (l.clone(), i)).collect::<HashMap<_, _>>();
    let (objects, regions) = (index(&object_labels), index(&region_labels));

    let device = Device::flex().autodiff();
    let mut model = Gcn::seeded(&[object_labels.len(), params.hidden_dim, params.hidden_dim, region_labels.len()], params.seed, &device);
    let mut optimizer = AdamConfig::new().init();
    let mut rng = ChaCha8Rng::seed_from_u64(params.seed);
    let mut final_loss = f64::NAN;
    for epoch in 1..=params.epochs {
        train.shuffle(&mut rng);
        let (mut total, mut batches) = (0.0, 0usize);
        for batch in train.chunks(params.batch_frames) {
            let (adjacency, features, targets) = batch_tensors(batch, &objects, &regions, params, &device);
            let logits = model.forward(adjacency, features);
            let nodes = targets.dims()[0] as f64;
            let loss = (log_softmax(logits, 1) * targets).sum().neg().div_scalar(nodes);
            total += scalar(loss.clone().detach());
            batches += 1;
            let gradients = GradientsParams::from_grads(loss.backward(), &model);
            model = optimizer.step(params.learning_rate, model, gradients);
        }
        final_loss = total / batches as f64;
        on_epoch(epoch, final_loss);
    }
    let layers = model
        .layers
        .iter()
        .map(|layer| {
            let [inputs, outputs] = layer.weight.val().dims();
            let weight = layer.weight.val().into_data().try_into_vec::<f32>().expect("weights are f32");
            let bias = layer
                .bias
                .as_ref()
                .map(|b| b.val().into_data().try_into_vec::<f32>().expect("bias is f32"))
                .unwrap_or_else(|| vec![0.0; outputs]);
            RcnLayer { inputs, outputs, weight, bias }
        })
        .collect();
    let mut rcn = Rcn {
        object_labels,
        region_labels,
        k: params.k,
        max_distance: params.max_distance,
        layers,
        training: RcnTraining {
            frames: train.len(),
            held_out_frames: test.len(),
            epochs: params.epochs,
            seconds: started.elapsed().as_secs_f64(),
            final_loss,
            held_out_accuracy: None,
            seed: params.seed,
        },
    };
    if !test.is_empty() {
        // measured with burn's own forward pass, so that the exported network, which runs
        // without burn, can be checked against it
        rcn.training.held_out_accuracy = Some(burn_accuracy(&model, &test, &objects, &regions, params, &device));
    }
    Ok(rcn)
}

/// Share of the frames' objects whose most probable region class under the trained network,
/// run in burn, is their true one (the last of equal maxima, as `decision::frames::accuracy`
/// takes it).
fn burn_accuracy(
    model: &Gcn,
    frames: &[Frame],
    objects: &HashMap<String, usize>,
    regions: &HashMap<String, usize>,
    params: &RcnParams,
    device: &Device,
) -> f64 {
    let outputs = regions.len();
    let (mut right, mut total) = (0usize, 0usize);
    for batch in frames.chunks(params.batch_frames) {
        let (adjacency, features, _) = batch_tensors(batch, objects, regions, params, device);
        let logits = model.forward(adjacency, features).detach().into_data().try_into_vec::<f32>().expect("logits are f32");
        for (row, region) in logits.chunks(outputs).zip(batch.iter().flat_map(|f| &f.regions)) {
            let best = (0..outputs).max_by(|&a, &b| row[a].total_cmp(&row[b]));
            right += usize::from(best == regions.get(region).copied());
            total += 1;
        }
    }
    if total == 0 { f64::NAN } else { right as f64 / total as f64 }
}

/// A batch of frames as one graph: the block-diagonal propagation matrix, one-hot classes, and
/// one-hot true regions.
fn batch_tensors(
    batch: &[Frame],
    objects: &HashMap<String, usize>,
    regions: &HashMap<String, usize>,
    params: &RcnParams,
    device: &Device,
) -> (Tensor<2>, Tensor<2>, Tensor<2>) {
    let n: usize = batch.iter().map(|f| f.detections.len()).sum();
    let (classes, outputs) = (objects.len(), regions.len());
    let mut adjacency = vec![0.0f32; n * n];
    let mut features = vec![0.0f32; n * classes];
    let mut targets = vec![0.0f32; n * outputs];
    let mut offset = 0;
    for frame in batch {
        let points: Vec<[f64; 3]> = frame.detections.iter().map(|d| d.position).collect();
        let graph = NormalisedGraph::new(&nearest_neighbours(&points, params.k, params.max_distance));
        for (i, row) in graph.rows.iter().enumerate() {
            for &(j, a) in row {
                adjacency[(offset + i) * n + offset + j] = a;
            }
        }
        for (i, (d, region)) in frame.detections.iter().zip(&frame.regions).enumerate() {
            features[(offset + i) * classes + objects[&d.label]] = 1.0;
            targets[(offset + i) * outputs + regions[region]] = 1.0;
        }
        offset += frame.detections.len();
    }
    let tensor = |data: Vec<f32>, cols: usize| Tensor::<2>::from_data(TensorData::new(data, [n, cols]), device);
    (tensor(adjacency, n), tensor(features, classes), tensor(targets, outputs))
}
