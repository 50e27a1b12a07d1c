//! The online decision, used unchanged by the evaluator and the ROS node: which regions are
//! visible (Algorithm 1) and which of them leads to the target.

mod estimation;
pub mod frames;
mod live;
pub(crate) mod neighbours;
mod ranking;
pub(crate) mod rcn;
pub(crate) mod rooms;

pub use estimation::{
    Detection, Estimate, EstimatorError, EstimatorParams, IgnoreReason, MAX_DISTANCE, MAX_K, ObjectEstimate, RegionClass, RegionEstimator,
    Smoothing, VisibleRegion,
};
pub use live::{Change, LiveAlgorithm1, LiveLabeler, LiveRooms, ObjectId};
pub(crate) use neighbours::grid_cell;
pub use neighbours::nearest_neighbours;
pub use ranking::{Ranked, Ranker};
pub use rcn::{Rcn, RcnLabeler};
pub use rooms::{NaiveBayes, Room, RoomEstimator, RoomModel, RoomParams, group_rooms, per_detection};
