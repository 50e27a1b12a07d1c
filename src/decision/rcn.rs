//! The paper's RCN variant of region estimation, at run time: a GCN over the graph of each
//! detected object and its k nearest detected objects within d, one-hot object classes in, a
//! distribution over region classes out. Trained in burn (`training::rcn`), run here in plain
//! Rust from the exported weights, so the navigator needs no burn for it either.

use super::Detection;
use super::estimation::{MAX_DISTANCE, MAX_K};
use super::neighbours::nearest_neighbours;
use crate::versioned::{Inconsistency, ModelError, ModelErrorKind, load_checked, save_checked};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::Path;

pub(crate) const RCN_FORMAT: &str = "srgnav-rcn";
pub(crate) const RCN_FORMAT_VERSION: u32 = 1;

/// One GCN layer: Z = Â (H W + b).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RcnLayer {
    pub inputs: usize,
    pub outputs: usize,
    /// Row-major `inputs x outputs`.
    pub weight: Vec<f32>,
    pub bias: Vec<f32>,
}

/// How an RCN was trained, for the cost comparison with the SRG (the paper's H2).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RcnTraining {
    pub frames: usize,
    pub held_out_frames: usize,
    pub epochs: usize,
    pub seconds: f64,
    pub final_loss: f64,
    /// Share of held-out objects labelled with their true region class.
    pub held_out_accuracy: Option<f64>,
    pub seed: u64,
}

/// A trained RCN.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Rcn {
    pub object_labels: Vec<String>,
    pub region_labels: Vec<String>,
    /// Graph edges: each object to its `k` nearest within `max_distance` (both directions).
    pub k: usize,
    pub max_distance: f64,
    pub layers: Vec<RcnLayer>,
    pub training: RcnTraining,
}

impl Rcn {
    pub fn save(&self, path: &Path) -> std::io::Result<()> {
        save_checked(path, RCN_FORMAT, RCN_FORMAT_VERSION, self)
    }

    pub fn load(path: &Path) -> Result<Rcn, ModelError> {
        let rcn: Rcn = load_checked(path, RCN_FORMAT, RCN_FORMAT_VERSION)?;
        rcn.check().map_err(|Inconsistency(problem)| ModelError { path: path.to_owned(), kind: ModelErrorKind::Inconsistent, problem })?;
        Ok(rcn)
    }

    /// Layer shapes chain from the object classes to the region classes; numbers are finite.
    pub fn check(&self) -> Result<(), Inconsistency> {
        self.first_problem().map_err(Inconsistency)
    }

    fn first_problem(&self) -> Result<(), String> {
        let mut width = self.object_labels.len();
        for (i, layer) in self.layers.iter().enumerate() {
            if layer.inputs != width || layer.weight.len() != layer.inputs * layer.outputs || layer.bias.len() != layer.outputs {
                return Err(format!(
                    "layer {i} does not fit: {} inputs expected, weight {}, bias {}",
                    width,
                    layer.weight.len(),
                    layer.bias.len()
                ));
            }
            if layer.weight.iter().chain(&layer.bias).any(|x| !x.is_finite()) {
                return Err(format!("layer {i} has a non-finite weight"));
            }
            width = layer.outputs;
        }
        if self.layers.is_empty() || width != self.region_labels.len() {
            return Err(format!("the last layer has {width} outputs for {} region classes", self.region_labels.len()));
        }
        if !(self.max_distance.is_finite() && (0.0..=MAX_DISTANCE).contains(&self.max_distance)) {
            return Err(format!("max_distance must be finite, >= 0 and at most {MAX_DISTANCE}"));
        }
        if self.k > MAX_K {
            return Err(format!("k must be at most {MAX_K}, got {}", self.k));
        }
        Ok(())
    }

    /// Ready to run: the class lookup built once.
    pub fn labeler(self) -> RcnLabeler {
        let object_index = self.object_labels.iter().enumerate().map(|(i, o)| (o.clone(), i)).collect();
        RcnLabeler { rcn: self, object_index }
    }
}

/// An RCN ready to label frames.
#[derive(Clone, Debug)]
pub struct RcnLabeler {
    rcn: Rcn,
    object_index: HashMap<String, usize>,
}

impl RcnLabeler {
    pub fn rcn(&self) -> &Rcn {
        &self.rcn
    }

    pub fn region_labels(&self) -> &[String] {
        &self.rcn.region_labels
    }

    /// A distribution over region classes per detection; `None` for unknown classes or
    /// non-finite positions.
    pub fn distributions(&self, detections: &[Detection]) -> Vec<Option<Vec<f64>>> {
        let usable: Vec<(usize, usize)> = detections
            .iter()
            .enumerate()
            .filter(|(_, d)| d.position.iter().all(|c| c.is_finite()))
            .filter_map(|(i, d)| Some((i, *self.object_index.get(&d.label)?)))
            .collect();
        let mut out = vec![None; detections.len()];
        if usable.is_empty() {
            return out;
        }
        let points: Vec<[f64; 3]> = usable.iter().map(|&(i, _)| detections[i].position).collect();
        let graph = NormalisedGraph::new(&nearest_neighbours(&points, self.rcn.k, self.rcn.max_distance));
        let classes: Vec<usize> = usable.iter().map(|&(_, c)| c).collect();
        let logits = forward(&self.rcn.layers, &classes, &graph);
        let outputs = self.rcn.region_labels.len();
        for (row, &(i, _)) in usable.iter().enumerate() {
            out[i] = Some(softmax(&logits[row * outputs..(row + 1) * outputs]));
        }
        out
    }
}

/// Â = D^-1/2 (A + I) D^-1/2 of an undirected k-nearest-neighbour graph, as neighbour lists.
pub(crate) struct NormalisedGraph {
    /// (neighbour, weight) per node, itself included.
    pub rows: Vec<Vec<(usize, f32)>>,
}

impl NormalisedGraph {
    /// `neighbours[i]` are i's nearest neighbours; edges are made symmetric.
    pub(crate) fn new(neighbours: &[Vec<usize>]) -> Self {
        let n = neighbours.len();
        let mut adjacent: Vec<Vec<usize>> = (0..n).map(|i| vec![i]).collect();
        for (i, near) in neighbours.iter().enumerate() {
            for &j in near {
                adjacent[i].push(j);
                adjacent[j].push(i);
            }
        }
        for list in &mut adjacent {
            list.sort_unstable();
            list.dedup();
        }
        let degree: Vec<f32> = adjacent.iter().map(|l| l.len() as f32).collect();
        let rows =
            adjacent.iter().enumerate().map(|(i, l)| l.iter().map(|&j| (j, 1.0 / (degree[i] * degree[j]).sqrt())).collect()).collect();
        NormalisedGraph { rows }
    }
}

/// The GCN forward pass: one-hot input, Z = Â (H W + b), ReLU between layers; logits row-major.
pub(crate) fn forward(layers: &[RcnLayer], classes: &[usize], graph: &NormalisedGraph) -> Vec<f32> {
    let n = classes.len();
    let mut h: Vec<f32> = Vec::new();
    for (l, layer) in layers.iter().enumerate() {
        let out = layer.outputs;
        // Y = H W + b (the first layer's H is one-hot: Y is a row of W)
        let mut y = vec![0.0f32; n * out];
        for i in 0..n {
            let row = &mut y[i * out..(i + 1) * out];
            row.copy_from_slice(&layer.bias);
            if l == 0 {
                let w = &layer.weight[classes[i] * out..(classes[i] + 1) * out];
                row.iter_mut().zip(w).for_each(|(r, w)| *r += w);
            } else {
                for (k, &x) in h[i * layer.inputs..(i + 1) * layer.inputs].iter().enumerate() {
                    if x != 0.0 {
                        let w = &layer.weight[k * out..(k + 1) * out];
                        row.iter_mut().zip(w).for_each(|(r, w)| *r += x * w);
                    }
                }
            }
        }
        let mut z = vec![0.0f32; n * out];
        for (i, neighbours) in graph.rows.iter().enumerate() {
            for &(j, a) in neighbours {
                let (zi, yj) = (i * out, j * out);
                for k in 0..out {
                    z[zi + k] += a * y[yj + k];
                }
            }
        }
        if l + 1 < layers.len() {
            z.iter_mut().for_each(|v| *v = v.max(0.0));
        }
        h = z;
    }
    h
}

fn softmax(logits: &[f32]) -> Vec<f64> {
    let max = logits.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    let exp: Vec<f64> = logits.iter().map(|&v| f64::from(v - max).exp()).collect();
    let total: f64 = exp.iter().sum();
    exp.into_iter().map(|e| e / total).collect()
}
