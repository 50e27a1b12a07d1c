//! Moving the robot's body through a grid, as Nav2's planner server does: obstacles grown by
//! the robot's radius ([`Costmap`]), and shortest paths over what is left ([`plan`],
//! [`distance_field`]). Pure logic: the simulator drives its robot with it, and the
//! evaluator measures SPL's geodesic with it.

mod costmap;
mod search;

pub use costmap::Costmap;
pub use search::{Plan, descend, distance_field, plan};
