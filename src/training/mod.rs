//! Offline training: valid trajectories, training pairs, the SRG as a graph, and (with the
//! `train` feature) GCN embeddings in burn.

#[cfg(feature = "train")]
mod fit;
#[cfg(feature = "train")]
pub mod gcn;
#[cfg(feature = "train")]
pub mod rcn;
pub mod frames;
pub mod graph;
pub mod pairs;
mod params;
mod trajectories;

pub use graph::{normalized_adjacency, pruned_adjacency, NodeSet};
pub use params::{EpochRecord, GcnParams};
pub use pairs::{pair_similarity, training_pairs, Pair, PairSet};
pub(crate) use trajectories::fnv1a;
pub use trajectories::{read_jsonl, valid_trajectories, write_jsonl, Trajectory, TrajectoryFileError, TrajectoryOptions};
#[cfg(feature = "train")]
pub use fit::{fit, held_out_split, FitOptions, Fitted};
