//! The online decision, used unchanged by the evaluator and the ROS node: which regions are
//! visible (Algorithm 1) and which of them leads to the target.

pub mod estimation;
pub mod frames;
pub mod live;
pub mod neighbours;
pub mod ranking;
pub mod rcn;
pub mod rooms;

pub use estimation::{
    Detection, Estimate, EstimatorError, EstimatorParams, IgnoreReason, ObjectEstimate, RegionClass, RegionEstimator, Smoothing,
    VisibleRegion,
};
pub use live::{Change, LiveAlgorithm1, LiveLabeler, LiveRooms, ObjectId};
pub use ranking::{Ranked, Ranker};
pub use rcn::{Rcn, RcnLabeler};
pub use rooms::{NaiveBayes, Room, RoomEstimator, RoomModel, RoomParams};
