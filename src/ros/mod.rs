//! The ROS 2 adapter: message mirrors, parameters and `--ros-args`, the node's message logic,
//! and the DDS wiring. The navigation itself is [`crate::navigator`], unchanged.

pub mod budget;
pub mod clock;
pub mod core;
pub mod lifecycle;
pub mod msgs;
pub mod param_service;
pub mod params;
pub mod run;
pub mod security;
pub mod tf;
pub mod vision;
