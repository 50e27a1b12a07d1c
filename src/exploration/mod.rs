//! Exploration without semantics: an occupancy grid with `nav_msgs/OccupancyGrid`'s meaning,
//! and frontier search as explore_lite does it (the explorer ROS users run). Pure logic: the
//! navigator takes the latest grid with each observation and falls back on a frontier when no
//! unexplored candidate region is left.

mod frontier;
mod grid;
mod paths;

pub use frontier::{Frontier, FrontierParams, find_frontiers, frontier_cells};
pub use grid::{Cell, CellState, GridError, GridPatch, GridThresholds, OccupancyGrid};
pub use paths::PathLengths;
