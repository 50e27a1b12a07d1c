//! Rust mirrors of the ROS messages the node uses: serde structs with fields in `.msg` order,
//! which is what CDR serialisation needs. Ours mirror `msg/srgnav_msgs/msg/*.msg` (a test checks them
//! against the files); the standard ones mirror ROS 2 Jazzy's definitions.

use serde::{Deserialize, Serialize};

/// `builtin_interfaces/Time`
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Time {
    pub sec: i32,
    pub nanosec: u32,
}

impl Time {
    pub fn now() -> Self {
        let since = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap_or_default();
        Time { sec: since.as_secs() as i32, nanosec: since.subsec_nanos() }
    }

    /// Nanoseconds since the epoch of its clock.
    pub fn nanos(self) -> i64 {
        i64::from(self.sec) * 1_000_000_000 + i64::from(self.nanosec)
    }

    /// Seconds since the epoch of its clock (negative `sec` included).
    pub fn as_secs_f64(self) -> f64 {
        f64::from(self.sec) + f64::from(self.nanosec) * 1e-9
    }

    /// Seconds from `earlier` to `self`, from whole nanoseconds: exact for a whole number of
    /// seconds however large the stamps (a difference of two `as_secs_f64` is not), as the
    /// simulator's seconds are.
    pub fn seconds_since(self, earlier: Time) -> f64 {
        let apart = self.nanos() - earlier.nanos();
        // whole seconds, then the rest: a product with 1e-9 is not exact even for whole seconds
        (apart.div_euclid(1_000_000_000) as f64) + (apart.rem_euclid(1_000_000_000) as f64) * 1e-9
    }
}

/// `std_msgs/Header`
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Header {
    pub stamp: Time,
    pub frame_id: String,
}

/// `geometry_msgs/Point`
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Point {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

/// `geometry_msgs/Quaternion`
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub w: f64,
}

impl Default for Quaternion {
    fn default() -> Self {
        Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 1.0 }
    }
}

impl Quaternion {
    /// The rotation it stands for; one of (near) zero length is taken as none, as tf2 warns and
    /// does.
    pub fn rotation(&self) -> nalgebra::UnitQuaternion<f64> {
        let q = nalgebra::Quaternion::new(self.w, self.x, self.y, self.z);
        if q.norm() > 1e-9 { nalgebra::UnitQuaternion::from_quaternion(q) } else { nalgebra::UnitQuaternion::identity() }
    }
}

impl From<nalgebra::UnitQuaternion<f64>> for Quaternion {
    fn from(q: nalgebra::UnitQuaternion<f64>) -> Self {
        Quaternion { x: q.i, y: q.j, z: q.k, w: q.w }
    }
}

/// `geometry_msgs/Pose`
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    pub position: Point,
    pub orientation: Quaternion,
}

/// `geometry_msgs/PoseStamped`
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PoseStamped {
    pub header: Header,
    pub pose: Pose,
}

/// `geometry_msgs/Vector3`
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Vector3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

/// `geometry_msgs/PoseWithCovariance` (the 36 covariance entries as 6 rows: CDR lays both out alike)
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PoseWithCovariance {
    pub pose: Pose,
    pub covariance: [[f64; 6]; 6],
}

/// `geometry_msgs/Twist`
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Twist {
    pub linear: Vector3,
    pub angular: Vector3,
}

/// `geometry_msgs/TwistWithCovariance`
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TwistWithCovariance {
    pub twist: Twist,
    pub covariance: [[f64; 6]; 6],
}

/// `nav_msgs/Odometry`
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Odometry {
    pub header: Header,
    pub child_frame_id: String,
    pub pose: PoseWithCovariance,
    pub twist: TwistWithCovariance,
}

/// `nav_msgs/MapMetaData`
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MapMetaData {
    pub map_load_time: Time,
    pub resolution: f32,
    pub width: u32,
    pub height: u32,
    pub origin: Pose,
}

/// `nav_msgs/OccupancyGrid`
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct OccupancyGridMsg {
    pub header: Header,
    pub info: MapMetaData,
    pub data: Vec<i8>,
}

/// `map_msgs/OccupancyGridUpdate`: new values for a rectangle of the last full grid, as Nav2's
/// costmaps publish them on `<costmap>_updates`
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct OccupancyGridUpdate {
    pub header: Header,
    pub x: i32,
    pub y: i32,
    pub width: u32,
    pub height: u32,
    pub data: Vec<i8>,
}

/// `std_msgs/String`
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StringMsg {
    pub data: String,
}

/// `srgnav_msgs/DetectedObject` (msg/srgnav_msgs/msg/DetectedObject.msg)
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct DetectedObject {
    pub label: String,
    pub confidence: f32,
    pub position: Point,
    pub id: String,
}

/// `srgnav_msgs/DetectedObjectArray` (msg/srgnav_msgs/msg/DetectedObjectArray.msg)
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct DetectedObjectArray {
    pub header: Header,
    pub objects: Vec<DetectedObject>,
}

/// `srgnav_msgs/RegionEstimate` (msg/srgnav_msgs/msg/RegionEstimate.msg)
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RegionEstimate {
    pub label: String,
    pub probability: f32,
    pub centroid: Point,
    pub score: f32,
    pub evidence: Vec<String>,
}

/// `srgnav_msgs/RegionSubgoal` (msg/srgnav_msgs/msg/RegionSubgoal.msg)
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RegionSubgoal {
    pub header: Header,
    pub target: String,
    pub region: String,
    pub goal: PoseStamped,
    pub candidates: Vec<RegionEstimate>,
    pub mode: u8,
    pub look_around: bool,
    pub explanation: String,
}

impl RegionSubgoal {
    pub const EXPLORING: u8 = 0;
    pub const SEARCHING: u8 = 1;
    pub const APPROACHING: u8 = 2;
    pub const REACHED: u8 = 3;
    pub const GAVE_UP: u8 = 4;
    pub const IDLE: u8 = 5;
    pub const FRONTIER: u8 = 6;
    pub const EXHAUSTED: u8 = 7;
}

/// Our package name, for DDS type names (`srgnav_msgs::msg::dds_::RegionSubgoal_`).
pub const PACKAGE: &str = "srgnav_msgs";

/// `builtin_interfaces/Duration`
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct DurationMsg {
    pub sec: i32,
    pub nanosec: u32,
}

/// `std_msgs/ColorRGBA`
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ColorRgba {
    pub r: f32,
    pub g: f32,
    pub b: f32,
    pub a: f32,
}

/// `sensor_msgs/CompressedImage`
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CompressedImage {
    pub header: Header,
    pub format: String,
    pub data: Vec<u8>,
}

/// `visualization_msgs/UVCoordinate`
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct UvCoordinate {
    pub u: f32,
    pub v: f32,
}

/// `visualization_msgs/MeshFile`
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MeshFile {
    pub filename: String,
    pub data: Vec<u8>,
}

/// `visualization_msgs/Marker` (Jazzy, with the texture and mesh-file fields)
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Marker {
    pub header: Header,
    pub ns: String,
    pub id: i32,
    #[serde(rename = "type")]
    pub kind: i32,
    pub action: i32,
    pub pose: Pose,
    pub scale: Vector3,
    pub color: ColorRgba,
    pub lifetime: DurationMsg,
    pub frame_locked: bool,
    pub points: Vec<Point>,
    pub colors: Vec<ColorRgba>,
    pub texture_resource: String,
    pub texture: CompressedImage,
    pub uv_coordinates: Vec<UvCoordinate>,
    pub text: String,
    pub mesh_resource: String,
    pub mesh_file: MeshFile,
    pub mesh_use_embedded_materials: bool,
}

impl Marker {
    pub const CYLINDER: i32 = 3;
    pub const SPHERE: i32 = 2;
    pub const TEXT_VIEW_FACING: i32 = 9;
    pub const ADD: i32 = 0;
    pub const DELETEALL: i32 = 3;
}

/// `visualization_msgs/MarkerArray`
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MarkerArray {
    pub markers: Vec<Marker>,
}

/// `geometry_msgs/PointStamped`
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PointStamped {
    pub header: Header,
    pub point: Point,
}

/// `geometry_msgs/Transform`
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Transform {
    pub translation: Vector3,
    pub rotation: Quaternion,
}

/// `geometry_msgs/TransformStamped`: `child_frame_id`'s pose in `header.frame_id`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TransformStamped {
    pub header: Header,
    pub child_frame_id: String,
    pub transform: Transform,
}

/// `tf2_msgs/TFMessage` (msg/tf2_msgs)
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TfMessage {
    pub transforms: Vec<TransformStamped>,
}

/// `vision_msgs/ObjectHypothesis` (msg/vision_msgs)
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ObjectHypothesis {
    pub class_id: String,
    pub score: f64,
}

/// `vision_msgs/ObjectHypothesisWithPose`
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ObjectHypothesisWithPose {
    pub hypothesis: ObjectHypothesis,
    pub pose: PoseWithCovariance,
}

/// `vision_msgs/BoundingBox3D`
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BoundingBox3D {
    pub center: Pose,
    pub size: Vector3,
}

/// `vision_msgs/Detection3D`
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Detection3D {
    pub header: Header,
    pub results: Vec<ObjectHypothesisWithPose>,
    pub bbox: BoundingBox3D,
    pub id: String,
}

/// `vision_msgs/Detection3DArray`
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Detection3DArray {
    pub header: Header,
    pub detections: Vec<Detection3D>,
}

/// `vision_msgs/VisionClass`
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct VisionClass {
    pub class_id: u16,
    pub class_name: String,
}

/// `vision_msgs/LabelInfo`: a detector's numeric class ids and their names.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LabelInfo {
    pub header: Header,
    pub class_map: Vec<VisionClass>,
    pub threshold: f32,
}

/// `nav2_msgs/action/NavigateToPose` goal (msg/nav2_msgs, Jazzy)
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct NavigateToPoseGoal {
    pub pose: PoseStamped,
    pub behavior_tree: String,
}

/// `nav2_msgs/action/NavigateToPose` result
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct NavigateToPoseResult {
    pub error_code: u16,
    pub error_msg: String,
}

/// `nav2_msgs/action/NavigateToPose` feedback
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct NavigateToPoseFeedback {
    pub current_pose: PoseStamped,
    pub navigation_time: DurationMsg,
    pub estimated_time_remaining: DurationMsg,
    pub number_of_recoveries: i16,
    pub distance_remaining: f32,
}

/// `srgnav_msgs/action/FindObject` goal (msg/srgnav_msgs/action/FindObject.action)
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FindObjectGoal {
    pub target: String,
    pub max_steps: u32,
    pub time_allowance: DurationMsg,
}

/// `srgnav_msgs/action/FindObject` result
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FindObjectResult {
    pub found: bool,
    pub position: PointStamped,
    /// The stop's evidence: what the instance's verification rests on (0 when not found).
    pub sightings: u32,
    pub viewpoints: u32,
    pub confidence_sum: f64,
    pub steps: u32,
    pub distance_travelled: f64,
    pub error_code: u16,
    pub error_msg: String,
    pub explanation: String,
}

impl FindObjectResult {
    pub const NONE: u16 = 0;
    pub const UNKNOWN: u16 = 800;
    pub const STEP_BUDGET_USED: u16 = 801;
    pub const TIME_BUDGET_USED: u16 = 802;
    pub const PREEMPTED: u16 = 803;
    pub const DEACTIVATED: u16 = 804;
}

/// `srgnav_msgs/action/FindObject` feedback
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FindObjectFeedback {
    pub current_pose: PoseStamped,
    pub navigation_time: DurationMsg,
    pub distance_travelled: f64,
    pub steps: u32,
    pub objects_seen: u32,
    pub mode: u8,
    pub goal: PoseStamped,
    pub candidates: Vec<RegionEstimate>,
    pub explanation: String,
}

/// `lifecycle_msgs/State`
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LifecycleState {
    pub id: u8,
    pub label: String,
}

/// `lifecycle_msgs/Transition`
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LifecycleTransition {
    pub id: u8,
    pub label: String,
}

/// `lifecycle_msgs/srv/ChangeState` request
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ChangeStateRequest {
    pub transition: LifecycleTransition,
}

/// `lifecycle_msgs/srv/ChangeState` response
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ChangeStateResponse {
    pub success: bool,
}

/// `lifecycle_msgs/srv/GetState` request (empty: one placeholder byte, as rosidl makes it)
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct GetStateRequest {
    pub structure_needs_at_least_one_member: u8,
}

/// `lifecycle_msgs/srv/GetState` response
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct GetStateResponse {
    pub current_state: LifecycleState,
}

/// `lifecycle_msgs/TransitionDescription`: one edge of the state machine
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TransitionDescription {
    pub transition: LifecycleTransition,
    pub start_state: LifecycleState,
    pub goal_state: LifecycleState,
}

/// `lifecycle_msgs/srv/GetAvailableStates` response (its request is empty, as GetState's)
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct GetAvailableStatesResponse {
    pub available_states: Vec<LifecycleState>,
}

/// `lifecycle_msgs/srv/GetAvailableTransitions` response, also `get_transition_graph`'s
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct GetAvailableTransitionsResponse {
    pub available_transitions: Vec<TransitionDescription>,
}

/// `lifecycle_msgs/msg/TransitionEvent`, on `~/transition_event`
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TransitionEvent {
    pub timestamp: u64,
    pub transition: LifecycleTransition,
    pub start_state: LifecycleState,
    pub goal_state: LifecycleState,
}

/// `diagnostic_msgs/KeyValue`
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct KeyValue {
    pub key: String,
    pub value: String,
}

/// `diagnostic_msgs/DiagnosticStatus`
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct DiagnosticStatus {
    pub level: u8,
    pub name: String,
    pub message: String,
    pub hardware_id: String,
    pub values: Vec<KeyValue>,
}

impl DiagnosticStatus {
    pub const OK: u8 = 0;
    pub const WARN: u8 = 1;
    pub const ERROR: u8 = 2;
    pub const STALE: u8 = 3;
}

/// `diagnostic_msgs/DiagnosticArray`
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct DiagnosticArray {
    pub header: Header,
    pub status: Vec<DiagnosticStatus>,
}

// What ros2-client needs of a service's or an action's types.
macro_rules! ros_messages {
    ($($t:ty),* $(,)?) => { $(impl ros2_client::Message for $t {})* };
}
ros_messages!(
    NavigateToPoseGoal,
    NavigateToPoseResult,
    NavigateToPoseFeedback,
    FindObjectGoal,
    FindObjectResult,
    FindObjectFeedback,
    ChangeStateRequest,
    ChangeStateResponse,
    GetStateRequest,
    GetStateResponse,
    GetAvailableStatesResponse,
    GetAvailableTransitionsResponse,
);

/// `rosgraph_msgs/Clock`: simulated time, on `/clock`
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ClockMsg {
    pub clock: Time,
}

/// `bond/Status` (bond_core's `bond` package): a heartbeat of one side of a bond, as Nav2's
/// lifecycle manager forms one with each node it manages.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BondStatus {
    pub header: Header,
    pub id: String,
    pub instance_id: String,
    pub active: bool,
    pub heartbeat_timeout: f32,
    pub heartbeat_period: f32,
}

#[cfg(test)]
mod tests {
    use super::Time;

    #[test]
    fn seconds_between_stamps_are_exact_for_whole_seconds() {
        let start = Time { sec: 1_766_000_000, nanosec: 123_456_789 };
        for whole in [1, 29, 30, 31, 347] {
            let later = Time { sec: start.sec + whole, nanosec: start.nanosec };
            assert_eq!(later.seconds_since(start), f64::from(whole));
        }
        assert_eq!(Time { sec: 10, nanosec: 500_000_000 }.seconds_since(Time { sec: 9, nanosec: 750_000_000 }), 0.75);
        assert_eq!(Time { sec: 9, nanosec: 0 }.seconds_since(Time { sec: 10, nanosec: 0 }), -1.0);
    }
}
