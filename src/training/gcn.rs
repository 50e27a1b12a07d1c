//! GCN embeddings (method step 3) in burn, on the pure-Rust `flex` CPU backend with autodiff.
//!
//! Three GCNConv layers H' = Â H W (Kipf & Welling) over the pruned, normalised SRG adjacency
//! Â with self-loops, one-hot node features in, a ReLU between layers, 128-d out. Each pair's
//! logit is its cosine similarity times a temperature; the loss is the binary cross-entropy
//! against the pair's target share of positives, weighted by how often the pair was drawn.
//! Ranking uses the same cosine, so training optimises exactly what the navigator reads.

use super::pairs::{Pair, pair_similarity};
use crate::model::{EpochRecord, GcnParams};
use burn::module::Module;
use burn::nn::{Linear, LinearConfig};
use burn::optim::{AdamConfig, GradientsParams};
use burn::tensor::activation::{log_sigmoid, relu};
use burn::tensor::{Device, Int, Tensor, TensorData};

/// What training produces: one embedding per node, and the curve.
#[derive(Clone, Debug)]
pub struct Trained {
    pub embeddings: Vec<Vec<f32>>,
    pub initial: EpochRecord,
    pub history: Vec<EpochRecord>,
}

#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    #[error("the graph has no nodes")]
    EmptyGraph,
    #[error("there are no training pairs (do the trajectories use the SRG's labels?)")]
    NoPairs,
    #[error("adjacency has {got} entries, expected {nodes}x{nodes}")]
    AdjacencyShape { got: usize, nodes: usize },
    #[error("pair ({a}, {b}) names a node outside 0..{nodes}")]
    PairOutOfRange { a: usize, b: usize, nodes: usize },
    #[error("invalid parameter: {0}")]
    Parameter(String),
}

/// Stacked GCNConv layers, Z = Â (H W + b), ReLU between them.
#[derive(Module, Debug)]
pub(crate) struct Gcn {
    pub(crate) layers: Vec<Linear>,
}

impl Gcn {
    /// Layers mapping `dims[0]` features through to `dims[last]` outputs.
    pub(crate) fn new(dims: &[usize], device: &Device) -> Self {
        Gcn { layers: dims.windows(2).map(|w| LinearConfig::new(w[0], w[1]).init(device)).collect() }
    }

    /// Layers whose weights are drawn from `seed`, whatever other threads train meanwhile.
    pub(crate) fn seeded(dims: &[usize], seed: u64, device: &Device) -> Self {
        // The backend's generator is global and weights are drawn lazily, on first use: hold
        // the lock from seeding until every weight is drawn, or a training run in another
        // thread can draw from the generator in between (same seed, different weights).
        static SEEDING: std::sync::Mutex<()> = std::sync::Mutex::new(());
        let _seeding = SEEDING.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        device.seed(seed);
        let gcn = Gcn::new(dims, device);
        for layer in &gcn.layers {
            drop(layer.weight.val());
            if let Some(bias) = &layer.bias {
                drop(bias.val());
            }
        }
        gcn
    }

    pub(crate) fn forward(&self, adjacency: Tensor<2>, features: Tensor<2>) -> Tensor<2> {
        let last = self.layers.len() - 1;
        self.layers.iter().enumerate().fold(features, |h, (i, layer)| {
            let h = adjacency.clone().matmul(layer.forward(h));
            if i < last { relu(h) } else { h }
        })
    }
}

/// Pairs as index and target tensors.
struct PairTensors {
    a: Tensor<1, Int>,
    b: Tensor<1, Int>,
    target: Tensor<1>,
    weight: Tensor<1>,
    total_weight: f64,
}

impl PairTensors {
    fn new(pairs: &[Pair], device: &Device) -> Self {
        let p = pairs.len();
        let ints = |f: fn(&Pair) -> usize| {
            Tensor::<1, Int>::from_data(TensorData::new(pairs.iter().map(|x| f(x) as i64).collect::<Vec<_>>(), [p]), device)
        };
        let floats = |f: fn(&Pair) -> f64| {
            Tensor::<1>::from_data(TensorData::new(pairs.iter().map(|x| f(x) as f32).collect::<Vec<_>>(), [p]), device)
        };
        PairTensors {
            a: ints(|x| x.a.index()),
            b: ints(|x| x.b.index()),
            target: floats(Pair::target),
            weight: floats(Pair::weight),
            total_weight: pairs.iter().map(Pair::weight).sum(),
        }
    }

    /// Weighted binary cross-entropy of `temperature * cosine` against the targets.
    fn loss(&self, embeddings: Tensor<2>, temperature: f64) -> Tensor<1> {
        let norms = embeddings.clone().powf_scalar(2.0).sum_dim(1).sqrt().clamp_min(1e-8);
        let unit = embeddings / norms;
        let a = unit.clone().select(0, self.a.clone());
        let b = unit.select(0, self.b.clone());
        let p = self.target.dims()[0];
        let logits = (a * b).sum_dim(1).reshape([p]).mul_scalar(temperature);
        let positive = self.target.clone() * log_sigmoid(logits.clone());
        let negative = self.target.clone().neg().add_scalar(1.0) * log_sigmoid(logits.neg());
        ((positive + negative).neg() * self.weight.clone()).sum().div_scalar(self.total_weight)
    }
}

/// Trains node embeddings. `adjacency` is the dense row-major n x n propagation matrix from
/// [`super::graph::normalized_adjacency`]; `held_out` pairs are only measured, never trained on.
/// `on_epoch` sees every record as it is made (for a progress bar).
pub fn train(
    adjacency: &[f32],
    nodes: usize,
    train_pairs: &[Pair],
    held_out: &[Pair],
    params: &GcnParams,
    mut on_epoch: impl FnMut(&EpochRecord),
) -> Result<Trained, TrainError> {
    check_inputs(adjacency, nodes, train_pairs, held_out, params)?;
    let device = Device::flex().autodiff();
    let mut model = Gcn::seeded(&[nodes, params.hidden_dim, params.hidden_dim, params.embedding_dim], params.seed, &device);
    let mut optimizer = AdamConfig::new().init();
    let adjacency = Tensor::<2>::from_data(TensorData::new(adjacency.to_vec(), [nodes, nodes]), &device);
    let features = Tensor::<2>::eye(nodes, &device);
    let pairs = PairTensors::new(train_pairs, &device);

    let record = |epoch: usize, loss: f64, embeddings: &[Vec<f32>]| {
        let (held_out_positive, held_out_negative) = pair_similarity(embeddings, held_out);
        EpochRecord { epoch, loss, held_out_positive, held_out_negative }
    };
    let initial_embeddings = rows(model.forward(adjacency.clone(), features.clone()).detach(), nodes);
    let initial_loss = pairs.loss(model.forward(adjacency.clone(), features.clone()).detach(), params.temperature);
    let initial = record(0, scalar(initial_loss), &initial_embeddings);

    let mut history = Vec::with_capacity(params.epochs);
    for epoch in 1..=params.epochs {
        let output = model.forward(adjacency.clone(), features.clone());
        let loss = pairs.loss(output.clone(), params.temperature);
        let loss_value = scalar(loss.clone().detach());
        let gradients = GradientsParams::from_grads(loss.backward(), &model);
        model = optimizer.step(params.learning_rate, model, gradients);
        let entry = record(epoch, loss_value, &rows(output.detach(), nodes));
        on_epoch(&entry);
        history.push(entry);
    }
    // Each record shows the model before that epoch's step; export the model after the last.
    let embeddings = rows(model.forward(adjacency, features).detach(), nodes);
    Ok(Trained { embeddings, initial, history })
}

fn check_inputs(adjacency: &[f32], nodes: usize, train: &[Pair], held_out: &[Pair], params: &GcnParams) -> Result<(), TrainError> {
    if nodes == 0 {
        return Err(TrainError::EmptyGraph);
    }
    if adjacency.len() != nodes * nodes {
        return Err(TrainError::AdjacencyShape { got: adjacency.len(), nodes });
    }
    if train.is_empty() {
        return Err(TrainError::NoPairs);
    }
    if let Some(p) = train.iter().chain(held_out).find(|p| p.a.index() >= nodes || p.b.index() >= nodes) {
        return Err(TrainError::PairOutOfRange { a: p.a.index(), b: p.b.index(), nodes });
    }
    let bad = |what: &str| Err(TrainError::Parameter(what.into()));
    if params.epochs == 0 {
        return bad("epochs must be at least 1");
    }
    if !(params.learning_rate.is_finite() && params.learning_rate > 0.0) {
        return bad("learning_rate must be a positive number");
    }
    if params.hidden_dim == 0 || params.embedding_dim == 0 {
        return bad("hidden_dim and embedding_dim must be at least 1");
    }
    if !(params.temperature.is_finite() && params.temperature > 0.0) {
        return bad("temperature must be a positive number");
    }
    Ok(())
}

pub(crate) fn scalar(t: Tensor<1>) -> f64 {
    f64::from(t.into_data().try_into_vec::<f32>().expect("loss is f32")[0])
}

fn rows(t: Tensor<2>, nodes: usize) -> Vec<Vec<f32>> {
    let flat = t.into_data().try_into_vec::<f32>().expect("embeddings are f32");
    let dim = flat.len() / nodes;
    flat.chunks(dim).map(<[f32]>::to_vec).collect()
}
