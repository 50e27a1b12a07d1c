//! Poses and detection frames for the node's message logic (tests/node_core.rs, node_stack.rs).

use srgnav::ros::msgs::{DetectedObject, DetectedObjectArray, Header, Point, Pose, Quaternion};

/// A pose at (x, y) on the floor, turned `yaw` radians left.
pub fn pose(x: f64, y: f64, yaw: f64) -> Pose {
    Pose { position: Point { x, y, z: 0.0 }, orientation: Quaternion { x: 0.0, y: 0.0, z: (yaw / 2.0).sin(), w: (yaw / 2.0).cos() } }
}

/// A frame of objects (label, x, y) at 0.5 m up in `frame_id`, of unknown confidence.
pub fn frame(frame_id: &str, objects: &[(&str, f64, f64)]) -> DetectedObjectArray {
    DetectedObjectArray {
        header: Header { frame_id: frame_id.into(), ..Header::default() },
        objects: objects
            .iter()
            .map(|&(l, x, y)| DetectedObject { label: l.into(), confidence: -1.0, position: Point { x, y, z: 0.5 }, id: String::new() })
            .collect(),
    }
}

/// A kitchen 8 m ahead and a bedroom 8 m behind, in the map frame: two candidate regions.
pub fn kitchen_and_bedroom() -> DetectedObjectArray {
    frame("map", &[("counter", 8.0, 0.0), ("appliances", 8.5, 0.5), ("cabinet", 8.2, -0.4), ("bed", -8.0, 0.0), ("cushion", -8.4, 0.3)])
}
