//! The node's parameters as ROS parameters: each declared with its type, a description, a
//! range where it has one, and when a change takes effect, so that `ros2 param
//! list/get/set/describe/dump` work on them. A set is checked as a parameter file's value is
//! (type, then [`NodeParams::validate`]); one that can only be given at start is refused with
//! the reason. The DDS services are in `run`.

use super::params::NodeParams;
use crate::decision::{MAX_DISTANCE, MAX_K};

/// A parameter's value, in the four ROS types the node's parameters have.
#[derive(Clone, Debug, PartialEq)]
pub enum ParamValue {
    Bool(bool),
    Integer(i64),
    Double(f64),
    Text(String),
}

impl ParamValue {
    /// The ROS type's name, as `ros2 param` says it.
    pub fn type_name(&self) -> &'static str {
        match self {
            ParamValue::Bool(_) => "bool",
            ParamValue::Integer(_) => "integer",
            ParamValue::Double(_) => "double",
            ParamValue::Text(_) => "string",
        }
    }

    fn to_yaml(&self) -> serde_yaml_ng::Value {
        match self {
            ParamValue::Bool(b) => (*b).into(),
            ParamValue::Integer(i) => (*i).into(),
            ParamValue::Double(d) => (*d).into(),
            ParamValue::Text(s) => s.clone().into(),
        }
    }

    fn from_yaml(value: &serde_yaml_ng::Value) -> Option<Self> {
        match value {
            serde_yaml_ng::Value::Bool(b) => Some(ParamValue::Bool(*b)),
            serde_yaml_ng::Value::Number(n) if n.is_f64() => n.as_f64().map(ParamValue::Double),
            serde_yaml_ng::Value::Number(n) => n.as_i64().map(ParamValue::Integer),
            serde_yaml_ng::Value::String(s) => Some(ParamValue::Text(s.clone())),
            _ => None,
        }
    }
}

/// When a new value takes effect.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Takes {
    /// At once.
    Now,
    /// From the next episode (the navigator's settings are fixed for an episode).
    NextEpisode,
    /// Only at start (topics, frames, the model): read-only at run time.
    Start,
}

/// A numeric range, as `rcl_interfaces/ParameterDescriptor` carries one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Range {
    None,
    Integer(i64, i64),
    Double(f64, f64),
}

/// A declared parameter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamSpec {
    pub name: &'static str,
    pub description: &'static str,
    pub range: Range,
    pub takes: Takes,
}

const fn spec(name: &'static str, takes: Takes, range: Range, description: &'static str) -> ParamSpec {
    ParamSpec { name, description, range, takes }
}

/// Greater than 0 (a descriptor's range includes its ends: the least positive double stands for "above 0").
const POSITIVE: Range = Range::Double(f64::MIN_POSITIVE, f64::MAX);
use Range::None as ANY;
use Takes::{NextEpisode as EPISODE, Now as NOW, Start as START};

/// Every parameter of [`NodeParams`], each once (a test checks), as the README's table lists them.
pub const SPECS: &[ParamSpec] = &[
    spec("model_path", START, ANY, "model file from `srgnav train` (and `srgnav tune`)"),
    spec(
        "policy",
        EPISODE,
        ANY,
        "how goals are chosen: srgnav (learned utility over regions and frontiers) or paper (the visible region most similar to the target)",
    ),
    spec("k", START, Range::Integer(0, MAX_K as i64), "Algorithm 1: neighbours used as evidence for an object's region"),
    spec("max_distance", START, Range::Double(0.0, MAX_DISTANCE), "Algorithm 1: how far a neighbour may be (m)"),
    spec("smoothing_strength", START, POSITIVE, "strength of the background m-estimate smoothing of p(object | region)"),
    spec("confidence_weighting", START, ANY, "weight each detection's evidence by its confidence"),
    spec(
        "min_confidence",
        NOW,
        ANY,
        "detections (and vision_msgs hypotheses) scored below this are dropped; a confidence < 0 means unknown and is kept",
    ),
    spec("success_distance", EPISODE, POSITIVE, "the target is reached within this distance (m)"),
    spec(
        "reach_margin",
        EPISODE,
        ANY,
        "a stop is made within success_distance minus this of the target's box, by its class's footprint radius (m), in [0, success_distance)",
    ),
    spec(
        "max_steps",
        EPISODE,
        Range::Integer(1, u32::MAX as i64),
        "step budget of an episode, in the paper's steps (0.3 m or 30 degrees), from the pose track",
    ),
    spec("cluster_distance", EPISODE, POSITIVE, "objects of one region class closer than this form one candidate region (m)"),
    spec("explored_radius", EPISODE, POSITIVE, "a region within this distance of a reached goal counts as explored (m)"),
    spec("memory_capacity", EPISODE, Range::Integer(1, i64::MAX), "objects remembered at most"),
    spec("max_detections_per_message", NOW, Range::Integer(1, i64::MAX), "objects read from one detection message; the rest are dropped"),
    spec("max_frame_rate", NOW, Range::Double(0.0, f64::MAX), "detection frames a second one publisher may send (burst 10); 0: no limit"),
    spec("map_frame", START, ANY, "frame of goals and remembered objects"),
    spec(
        "robot_frame",
        START,
        ANY,
        "the robot's frame: srgnav detections in it are moved with the pose; with pose_type tf, the pose is map_frame -> this",
    ),
    spec("pose_type", START, ANY, "where the pose comes from: pose_stamped or odometry (on pose_topic), or tf"),
    spec("transform_tolerance", NOW, Range::Double(0.0, f64::MAX), "a transform up to this much older than asked for is used (s)"),
    spec(
        "detections_type",
        START,
        ANY,
        "what the detector publishes: srgnav (srgnav_msgs/DetectedObjectArray) or vision_msgs (vision_msgs/Detection3DArray)",
    ),
    spec("label_info_topic", START, ANY, "the detector's vision_msgs/LabelInfo, numeric class ids to names (transient local)"),
    spec(
        "label_map_path",
        START,
        ANY,
        "label map (config/label_maps/*.yaml): the detector's classes to the model's; empty: names as they are",
    ),
    spec(
        "goal_interface",
        START,
        ANY,
        "how goals go to Nav2: navigate_to_pose (the action, whose answers the navigator hears) or goal_pose (a topic)",
    ),
    spec("navigate_to_pose_action", START, ANY, "Nav2's NavigateToPose action server"),
    spec("behavior_tree", NOW, ANY, "behavior tree Nav2 is asked to use for our goals (empty: its default)"),
    spec("find_object_action", START, ANY, "the srgnav_msgs/FindObject action this node serves"),
    spec("lifecycle", START, ANY, "start unconfigured, as a managed node for Nav2's lifecycle manager"),
    spec("use_sim_time", START, ANY, "ROS time from /clock: output stamps and timeouts follow the simulation"),
    spec("diagnostics_period", START, POSITIVE, "/diagnostics is published at this period (s)"),
    spec(
        "pose_timeout",
        NOW,
        POSITIVE,
        "a pose older than this is stale (s): frames wait for a fresh one, and an episode without poses pauses",
    ),
    spec("keepalive_period", NOW, POSITIVE, "the current subgoal is published again at this period (s)"),
    spec(
        "planner_frequency",
        NOW,
        Range::Double(0.0, f64::MAX),
        "decisions a second when no detection frame comes (Hz); 0: only on frames; never with wait_for_map",
    ),
    spec(
        "progress_timeout",
        EPISODE,
        POSITIVE,
        "a goal not come closer to in this many seconds is given up (explore_lite's progress_timeout)",
    ),
    spec(
        "min_sightings",
        EPISODE,
        Range::Integer(0, u32::MAX as i64),
        "a target instance is stopped at only once detected in this many frames (0: the model's fit, else 2)",
    ),
    spec(
        "min_viewpoints",
        EPISODE,
        Range::Integer(0, u32::MAX as i64),
        "... and seen from this many places 0.5 m apart (0: the model's fit, else 1)",
    ),
    spec(
        "min_confidence_sum",
        EPISODE,
        Range::Double(0.0, f64::MAX),
        "... and with its detections' confidences adding up to this (1 each when unknown)",
    ),
    spec(
        "close_look_decisions",
        EPISODE,
        Range::Integer(0, u32::MAX as i64),
        "decisions within reach of a target instance not confirmed from there before it is given up (0: the model's fit, else 3)",
    ),
    spec("use_map", START, ANY, "explore the map topic's frontiers when no unexplored region is in view"),
    spec("wait_for_map", NOW, ANY, "a frame waits for a map as new as it (lockstep simulators)"),
    spec(
        "min_frontier_size",
        EPISODE,
        Range::Double(0.0, f64::MAX),
        "frontiers shorter than this are ignored (m; explore_lite's min_frontier_size)",
    ),
    spec(
        "potential_scale",
        EPISODE,
        Range::Double(0.0, f64::MAX),
        "weight of a frontier's distance in its cost (explore_lite's potential_scale)",
    ),
    spec("gain_scale", EPISODE, Range::Double(0.0, f64::MAX), "weight of a frontier's size in its cost (explore_lite's gain_scale)"),
    spec("free_threshold", EPISODE, Range::Integer(0, 100), "map values at or below this are free (percent; below occupied_threshold)"),
    spec("occupied_threshold", EPISODE, Range::Integer(0, 100), "map values at or above this are occupied (percent)"),
    spec("publish_every_decision", NOW, ANY, "publish ~/subgoal after every frame, not only on change (lockstep simulators, logging)"),
    spec("detections_topic", START, ANY, "detections in"),
    spec("pose_topic", START, ANY, "poses in (pose_type pose_stamped or odometry)"),
    spec("target_topic", START, ANY, "target class in (std_msgs/String; empty cancels)"),
    spec("goal_topic", START, ANY, "goals out with goal_interface goal_pose"),
    spec("map_topic", START, ANY, "the occupancy grid in"),
];

/// The declared parameter `name`.
pub fn find(name: &str) -> Option<&'static ParamSpec> {
    SPECS.iter().find(|s| s.name == name)
}

fn as_mapping(params: &NodeParams) -> serde_yaml_ng::Mapping {
    match serde_yaml_ng::to_value(params) {
        Ok(serde_yaml_ng::Value::Mapping(m)) => m,
        _ => serde_yaml_ng::Mapping::new(),
    }
}

/// The value of parameter `name`.
pub fn get(params: &NodeParams, name: &str) -> Option<ParamValue> {
    find(name)?;
    as_mapping(params).get(name).and_then(ParamValue::from_yaml)
}

/// The parameters after setting `name` to `value`, or why it is refused. An integer is taken
/// for a double parameter (as `ros2 param set x 2` sends one); no other type change is.
pub fn set(params: &NodeParams, name: &str, value: ParamValue) -> Result<NodeParams, String> {
    let spec = find(name).ok_or_else(|| format!("no parameter `{name}`"))?;
    if spec.takes == Takes::Start {
        return Err(format!(
            "`{name}` is read-only: it is set at start (--params-file or -p), and the node must be restarted to change it"
        ));
    }
    let current = get(params, name).ok_or_else(|| format!("`{name}` has no value"))?;
    let value = match (&current, value) {
        (ParamValue::Double(_), ParamValue::Integer(i)) => ParamValue::Double(i as f64),
        (c, v) if c.type_name() == v.type_name() => v,
        (c, v) => return Err(format!("`{name}` is a {}, not a {}", c.type_name(), v.type_name())),
    };
    let mut mapping = as_mapping(params);
    mapping.insert(name.into(), value.to_yaml());
    let changed: NodeParams = serde_yaml_ng::from_value(serde_yaml_ng::Value::Mapping(mapping)).map_err(|e| format!("`{name}`: {e}"))?;
    changed.validate().map_err(|e| format!("parameter `{}` {}", e.name, e.problem))?;
    Ok(changed)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> NodeParams {
        NodeParams { model_path: "m.json".into(), ..NodeParams::default() }
    }

    #[test]
    fn every_parameter_is_declared_once_and_nothing_else() {
        let fields: Vec<String> = as_mapping(&params()).keys().filter_map(|k| k.as_str().map(String::from)).collect();
        let declared: Vec<&str> = SPECS.iter().map(|s| s.name).collect();
        let mut sorted_fields = fields.clone();
        sorted_fields.sort();
        let mut sorted_declared = declared.clone();
        sorted_declared.sort();
        sorted_declared.dedup();
        assert_eq!(sorted_declared.len(), SPECS.len(), "a parameter is declared twice");
        assert_eq!(sorted_fields, sorted_declared);
        assert!(SPECS.iter().all(|s| !s.description.is_empty()));
        for spec in SPECS {
            let value = get(&params(), spec.name).unwrap();
            match (spec.range, &value) {
                (Range::Integer(lo, hi), ParamValue::Integer(v)) => assert!((lo..=hi).contains(v), "{}", spec.name),
                (Range::Double(lo, hi), ParamValue::Double(v)) => assert!(*v >= lo && *v <= hi, "{}", spec.name),
                (Range::None, _) => {}
                (range, value) => panic!("{}: range {range:?} for a {}", spec.name, value.type_name()),
            }
        }
    }

    /// The README's parameter table is this one: every parameter, with when it takes effect.
    #[test]
    fn the_readme_lists_every_parameter_as_declared() {
        let readme = std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap();
        for spec in SPECS {
            let takes = match spec.takes {
                Takes::Now => "at once",
                Takes::NextEpisode => "next episode",
                Takes::Start => "at start",
            };
            let row = readme.lines().find(|l| l.starts_with(&format!("| `{}` |", spec.name)));
            let row = row.unwrap_or_else(|| panic!("README.md's parameter table has no row for `{}`", spec.name));
            assert!(row.contains(&format!("| {takes} |")), "README.md says otherwise of when `{}` takes effect: {row}", spec.name);
        }
    }

    #[test]
    fn a_set_is_checked_as_a_file_value_is() {
        let p = params();
        let changed = set(&p, "pose_timeout", ParamValue::Double(2.5)).unwrap();
        assert_eq!(changed.pose_timeout, 2.5);
        assert_eq!(set(&p, "pose_timeout", ParamValue::Integer(3)).unwrap().pose_timeout, 3.0);
        assert_eq!(set(&p, "max_steps", ParamValue::Integer(500)).unwrap().max_steps, 500);
        let refused = set(&p, "model_path", ParamValue::Text("other.json".into())).unwrap_err();
        assert!(refused.contains("read-only"), "{refused}");
        assert!(set(&p, "pose_timeout", ParamValue::Text("soon".into())).unwrap_err().contains("double"));
        assert!(set(&p, "max_steps", ParamValue::Double(1.5)).unwrap_err().contains("integer"));
        let invalid = set(&p, "pose_timeout", ParamValue::Double(-1.0)).unwrap_err();
        assert!(invalid.contains("pose_timeout"), "{invalid}");
        assert!(set(&p, "policy", ParamValue::Text("greedy".into())).unwrap_err().contains("policy"));
        assert!(set(&p, "no_such", ParamValue::Bool(true)).unwrap_err().contains("no parameter"));
        assert_eq!(get(&p, "policy"), Some(ParamValue::Text("srgnav".into())));
        assert_eq!(get(&p, "no_such"), None);
    }
}
