//! Offline training: training pairs, the SRG as a graph, and (with the
//! `train` feature) GCN embeddings in burn.

#[cfg(feature = "train")]
mod fit;

#[cfg(feature = "train")]
pub mod gcn;
pub mod graph;
pub mod pairs;
#[cfg(feature = "train")]
pub mod rcn;

pub use crate::model::{EpochRecord, GcnParams};
#[cfg(feature = "train")]
pub use fit::{FitOptions, Fitted, fit, held_out_split};
pub use graph::{NodeSet, normalized_adjacency, pruned_adjacency};
pub use pairs::{Pair, PairSet, pair_similarity, training_pairs};
