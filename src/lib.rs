//! srgnav: object-goal navigation with a Spatial Relational Graph and GCN region embeddings
//! (Sasi Kiran et al., "Spatial Relation Graph and Graph Convolutional Network for Object Goal
//! Navigation").
//!
//! - [`scene`]: scenes, the Matterport3D importer, the house generator, geodesic distances.
//! - [`training`]: valid trajectories, training pairs and GCN embeddings.
//! - [`srg`]: the Spatial Relational Graph.
//! - [`decision`]: visible-region estimation (Algorithm 1) and ranking, the online half.
//! - [`model`]: the versioned model file the navigator loads (no burn needed).
//!
//! Only [`ros`], the node's adapter, knows about ROS.

pub mod decision;
pub mod error;
pub mod evaluation;
pub mod exploration;
mod jsonl;
pub mod model;
pub mod navigator;
#[cfg(feature = "ros")]
pub mod ros;
pub mod scene;
pub mod srg;
pub mod training;
pub mod trajectory;
mod versioned;
