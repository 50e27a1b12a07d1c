//! Offline training: training pairs, the SRG as a graph, and (with the
//! `train` feature) GCN embeddings in burn.

#[cfg(feature = "train")]
mod fit;

#[cfg(feature = "train")]
mod gcn;
mod graph;
mod pairs;
#[cfg(feature = "train")]
mod rcn;

pub use crate::model::{EpochRecord, GcnParams};
#[cfg(feature = "train")]
pub use fit::{FitOptions, Fitted, fit, held_out_split};
#[cfg(feature = "train")]
pub use gcn::{TrainError, Trained, train};
pub use graph::{GcnNode, NodeSet, normalized_adjacency, pruned_adjacency};
pub use pairs::{Pair, PairSet, cosine, pair_similarity, training_pairs};
#[cfg(feature = "train")]
pub use rcn::{RcnParams, train_rcn};
