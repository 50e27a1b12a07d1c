//! `srgnav_node`: the ROS 2 node. Usage:
//!
//!     srgnav_node --ros-args --params-file config/srgnav.yaml [-p name:=value] [-r from:=to]

fn main() -> std::process::ExitCode {
    srgnav::ros::run::main(std::env::args().skip(1).collect())
}
