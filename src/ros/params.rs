//! The node's parameters and the standard `--ros-args` command line: `--params-file FILE`,
//! `-p name:=value`, `-r from:=to`, `-r __ns:=/ns`, `-r __node:=name`. Every parameter is
//! declared once, with its default, in [`NodeParams`]; files use the ROS 2 parameter-file
//! shape (`<node name or /**>: ros__parameters: {...}`).

use crate::decision::{EstimatorParams, Smoothing};
use crate::error::ParamError;
use crate::exploration::{FrontierParams, GridThresholds};
use crate::navigator::{NavigatorParams, Verification};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Every parameter of the node, with its default.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NodeParams {
    /// Model file from `srgnav train` (required).
    pub model_path: String,
    /// How goals are chosen: `srgnav` (the frontier most likely to lead to the target per
    /// metre, learned by `srgnav tune`; a target the model does not know is explored for) or
    /// `paper` (the visible region most similar to the target, as in the paper).
    pub policy: String,
    /// Algorithm 1: neighbours used as evidence, and how far they may be (m).
    pub k: i64,
    pub max_distance: f64,
    /// Strength m of the background m-estimate smoothing of p(object | region).
    pub smoothing_strength: f64,
    /// Weight each detection's evidence by its confidence.
    pub confidence_weighting: bool,
    /// Detections below this confidence are dropped (confidence < 0 means "unknown" and is kept).
    pub min_confidence: f64,
    /// Target reached within this distance (m).
    pub success_distance: f64,
    /// Reached is declared within success_distance minus this of the target's estimated
    /// position, to allow for error in the estimate (m).
    pub reach_margin: f64,
    /// Budget in the paper's steps (0.3 m forward or 30 degrees turned each), from the pose track.
    pub max_steps: i64,
    /// Objects of one region class closer than this form one candidate region (m).
    pub cluster_distance: f64,
    /// A region within this distance of an explored goal counts as explored (m).
    pub explored_radius: f64,
    /// Most objects remembered.
    pub memory_capacity: i64,
    /// Objects read from one detection message; the rest are dropped (bounded work per message).
    pub max_detections_per_message: i64,
    /// Detection frames one publisher may send per second (with a burst of 10); beyond it its
    /// frames are dropped before any work of the node's (DDS has decoded them), so that one
    /// publisher flooding the topic costs at most this many decisions a second. Well above a
    /// camera's rate; a lockstep simulator, which waits for each answer, sets 0: no limit.
    pub max_frame_rate: f64,
    /// Frame of goals and remembered objects.
    pub map_frame: String,
    /// Detections in this frame are moved to the map frame with the latest pose.
    pub robot_frame: String,
    /// Where the robot's pose comes from: `pose_stamped` (geometry_msgs/PoseStamped on
    /// `pose_topic`), `odometry` (nav_msgs/Odometry on it) or `tf` (map_frame -> robot_frame).
    pub pose_type: String,
    /// What the detector publishes on `detections_topic`: `srgnav` (srgnav_msgs/DetectedObjectArray,
    /// in map_frame or robot_frame) or `vision_msgs` (vision_msgs/Detection3DArray, in any
    /// frame of the tf tree, with class ids resolved through LabelInfo and `label_map_path`).
    pub detections_type: String,
    /// The detector's vision_msgs/LabelInfo (numeric class ids to names), latched.
    pub label_info_topic: String,
    /// A label map (config/label_maps/*.yaml): the detector's classes to the model's. Empty:
    /// class names are taken as they are.
    pub label_map_path: String,
    /// A transform up to this much older than the time asked for is used (s), as Nav2's
    /// transform_tolerance.
    pub transform_tolerance: f64,
    /// How goals go to Nav2: `navigate_to_pose` (its action, whose answers the navigator
    /// hears) or `goal_pose` (a PoseStamped on `goal_topic`, as RViz sends it).
    pub goal_interface: String,
    /// The NavigateToPose action server, and the behavior tree to ask it for (empty: its default).
    pub navigate_to_pose_action: String,
    pub behavior_tree: String,
    /// The srgnav_msgs/FindObject action this node serves.
    pub find_object_action: String,
    /// Start unconfigured, as a managed (lifecycle) node for Nav2's lifecycle manager;
    /// false starts active.
    pub lifecycle: bool,
    /// ROS time from `/clock` (rosgraph_msgs/Clock), the standard parameter every ROS 2 node
    /// has: outputs are stamped with it and timeouts count in it.
    pub use_sim_time: bool,
    /// `/diagnostics` is published at this period (s).
    pub diagnostics_period: f64,
    /// A pose older than this (s) is stale: robot-frame detections wait for a fresh one.
    pub pose_timeout: f64,
    /// The current subgoal is re-published at this period (s) even when unchanged.
    pub keepalive_period: f64,
    /// Decisions a second when no detection frame comes (explore_lite's `planner_frequency`,
    /// 1 Hz by default): a silent detector must not leave the robot parked. 0: only on frames.
    /// Never with `wait_for_map`, whose lockstep simulator decides on its frames alone.
    pub planner_frequency: f64,
    /// A goal the robot has come no closer to in this many seconds is given up: a region counts
    /// explored, a frontier blacklisted, a target instance discounted (explore_lite's
    /// `progress_timeout`).
    pub progress_timeout: f64,
    /// A target instance is stopped at only once detected in this many frames; 0: as the
    /// model's verification fit says (`srgnav tune --verification`), or 2 without one.
    pub min_sightings: i64,
    /// ... and seen from this many distinct places; 0: the model's, or 1.
    pub min_viewpoints: i64,
    /// ... and its detections' confidences add up to this (1 each when unknown).
    pub min_confidence_sum: f64,
    /// Decisions within reach of an instance not confirmed from there before it is given up;
    /// 0: the model's, or 3.
    pub close_look_decisions: i64,
    /// Explore frontiers of the `map` topic when no unexplored region is in view. False runs
    /// without a map: the node then answers SEARCHING and leaves exploring to its caller.
    pub use_map: bool,
    /// A detection frame waits (up to pose_timeout) for a map stamped no earlier than it, as it
    /// waits for its pose, and is dropped rather than decided on without them: for simulators
    /// stepping in lockstep, which publish a map per frame and re-send an unanswered frame.
    pub wait_for_map: bool,
    /// Frontiers shorter than this are ignored (m; explore_lite's min_frontier_size).
    pub min_frontier_size: f64,
    /// Weights of a frontier's distance and size in its cost (explore_lite's potential_scale
    /// and gain_scale): cost = resolution * (potential_scale * distance - gain_scale * cells).
    pub potential_scale: f64,
    pub gain_scale: f64,
    /// Map values at or below this (percent) are free, at or above `occupied_threshold`
    /// occupied, as map_server's free_thresh and occupied_thresh.
    pub free_threshold: i64,
    pub occupied_threshold: i64,
    /// Publish `~/subgoal` after every detection frame, stamped with the frame's stamp, not only
    /// when it changes: for simulators stepping in lockstep with the node, and for logging.
    pub publish_every_decision: bool,
    pub detections_topic: String,
    pub pose_topic: String,
    pub target_topic: String,
    pub goal_topic: String,
    pub map_topic: String,
}

impl Default for NodeParams {
    fn default() -> Self {
        // the core's settings take the core's defaults: each is written once, in its own type
        let (estimator, navigator) = (EstimatorParams::default(), NavigatorParams::default());
        let (frontier, grid) = (&navigator.frontier, &navigator.grid);
        NodeParams {
            model_path: String::new(),
            policy: "srgnav".into(),
            k: estimator.k as i64,
            max_distance: estimator.max_distance,
            smoothing_strength: estimator.smoothing.strength(),
            confidence_weighting: estimator.confidence_weighting,
            min_confidence: 0.0,
            success_distance: navigator.success_distance,
            reach_margin: navigator.reach_margin,
            max_steps: navigator.max_steps.into(),
            cluster_distance: navigator.cluster_distance,
            explored_radius: navigator.explored_radius,
            memory_capacity: navigator.memory_capacity as i64,
            max_detections_per_message: 500,
            max_frame_rate: 200.0,
            map_frame: "map".into(),
            robot_frame: "base_link".into(),
            pose_type: "pose_stamped".into(),
            detections_type: "srgnav".into(),
            label_info_topic: "label_info".into(),
            label_map_path: String::new(),
            transform_tolerance: 0.1,
            goal_interface: "navigate_to_pose".into(),
            navigate_to_pose_action: "navigate_to_pose".into(),
            behavior_tree: String::new(),
            find_object_action: "find_object".into(),
            lifecycle: false,
            use_sim_time: false,
            diagnostics_period: 1.0,
            pose_timeout: 1.0,
            keepalive_period: 2.0,
            planner_frequency: 1.0,
            progress_timeout: navigator.progress_timeout,
            min_sightings: FROM_MODEL,
            min_viewpoints: FROM_MODEL,
            min_confidence_sum: navigator.verification.min_confidence,
            close_look_decisions: FROM_MODEL,
            use_map: true,
            wait_for_map: false,
            min_frontier_size: frontier.min_size,
            potential_scale: frontier.potential_scale,
            gain_scale: frontier.gain_scale,
            free_threshold: grid.free_max.into(),
            occupied_threshold: grid.occupied_min.into(),
            publish_every_decision: false,
            detections_topic: "detections".into(),
            pose_topic: "pose".into(),
            target_topic: "target".into(),
            goal_topic: "goal_pose".into(),
            map_topic: "map".into(),
        }
    }
}

impl NodeParams {
    /// Checks every value, naming the parameter at fault.
    pub fn validate(&self) -> Result<(), ParamError> {
        if self.model_path.trim().is_empty() {
            return Err(ParamError::new("model_path", "is required (the model file from `srgnav train`)"));
        }
        ParamError::check_positive(&[
            ("max_distance", self.max_distance),
            ("smoothing_strength", self.smoothing_strength),
            ("success_distance", self.success_distance),
            ("cluster_distance", self.cluster_distance),
            ("explored_radius", self.explored_radius),
            ("pose_timeout", self.pose_timeout),
            ("progress_timeout", self.progress_timeout),
            ("keepalive_period", self.keepalive_period),
            ("diagnostics_period", self.diagnostics_period),
        ])?;
        for (name, v, min) in [
            ("k", self.k, 0),
            ("max_steps", self.max_steps, 1),
            ("memory_capacity", self.memory_capacity, 1),
            ("max_detections_per_message", self.max_detections_per_message, 1),
            ("min_sightings", self.min_sightings, 0),
            ("min_viewpoints", self.min_viewpoints, 0),
            ("close_look_decisions", self.close_look_decisions, 0),
            ("free_threshold", self.free_threshold, 0),
            ("occupied_threshold", self.occupied_threshold, 0),
        ] {
            if v < min {
                return Err(ParamError::new(name, format!("must be an integer >= {min}, got {v}")));
            }
        }
        if !(self.reach_margin >= 0.0 && self.reach_margin < self.success_distance) {
            let problem = format!("must be >= 0 and below success_distance ({}), got {}", self.success_distance, self.reach_margin);
            return Err(ParamError::new("reach_margin", problem));
        }
        if self.free_threshold >= self.occupied_threshold || self.occupied_threshold > 100 {
            let problem =
                format!("({}) must be below occupied_threshold ({}), which is at most 100", self.free_threshold, self.occupied_threshold);
            return Err(ParamError::new("free_threshold", problem));
        }
        ParamError::check_non_negative(&[
            ("min_frontier_size", self.min_frontier_size),
            ("max_frame_rate", self.max_frame_rate),
            ("planner_frequency", self.planner_frequency),
            ("min_confidence_sum", self.min_confidence_sum),
            ("transform_tolerance", self.transform_tolerance),
            ("potential_scale", self.potential_scale),
            ("gain_scale", self.gain_scale),
        ])?;
        if !self.min_confidence.is_finite() {
            return Err(ParamError::new("min_confidence", "must be a finite number"));
        }
        // Algorithm 1's own limits (k, max_distance), checked here so that the node refuses
        // them before loading a model, named as the parameters they are
        self.estimator_params().validate()?;
        if self.policy != "srgnav" && self.policy != "paper" {
            return Err(ParamError::new("policy", format!("must be `srgnav` or `paper`, got `{}`", self.policy)));
        }
        for (name, value, allowed) in [
            ("pose_type", &self.pose_type, &["pose_stamped", "odometry", "tf"][..]),
            ("detections_type", &self.detections_type, &["srgnav", "vision_msgs"][..]),
            ("goal_interface", &self.goal_interface, &["navigate_to_pose", "goal_pose"][..]),
        ] {
            if !allowed.contains(&value.as_str()) {
                let allowed = allowed.iter().map(|a| format!("`{a}`")).collect::<Vec<_>>().join(", ");
                return Err(ParamError::new(name, format!("must be one of {allowed}, got `{value}`")));
            }
        }
        for (name, topic) in [
            ("detections_topic", &self.detections_topic),
            ("pose_topic", &self.pose_topic),
            ("target_topic", &self.target_topic),
            ("goal_topic", &self.goal_topic),
            ("map_topic", &self.map_topic),
            ("label_info_topic", &self.label_info_topic),
            ("navigate_to_pose_action", &self.navigate_to_pose_action),
            ("find_object_action", &self.find_object_action),
            ("map_frame", &self.map_frame),
            ("robot_frame", &self.robot_frame),
        ] {
            if topic.trim().is_empty() {
                return Err(ParamError::new(name, "is empty"));
            }
        }
        // what the checks above leave to the navigator's own (they name each parameter first)
        self.navigator_params(&Verification::default()).validate()
    }

    /// Algorithm 1's settings (the node smooths by the background m-estimate); valid once
    /// [`NodeParams::validate`] has passed.
    pub fn estimator_params(&self) -> EstimatorParams {
        EstimatorParams {
            k: usize::try_from(self.k).unwrap_or(0),
            max_distance: self.max_distance,
            smoothing: Smoothing::Background(self.smoothing_strength),
            confidence_weighting: self.confidence_weighting,
        }
    }

    /// The navigator's settings, the verification counts left at 0 taken from `fitted` (the
    /// model's); valid once [`NodeParams::validate`] has passed.
    pub fn navigator_params(&self, fitted: &Verification) -> NavigatorParams {
        NavigatorParams {
            success_distance: self.success_distance,
            reach_margin: self.reach_margin,
            max_steps: u32::try_from(self.max_steps).unwrap_or(u32::MAX),
            cluster_distance: self.cluster_distance,
            explored_radius: self.explored_radius,
            memory_capacity: usize::try_from(self.memory_capacity).unwrap_or(usize::MAX),
            progress_timeout: self.progress_timeout,
            verification: Verification {
                min_sightings: count_or(self.min_sightings, fitted.min_sightings),
                min_viewpoints: count_or(self.min_viewpoints, fitted.min_viewpoints),
                min_confidence: self.min_confidence_sum,
                close_look_decisions: count_or(self.close_look_decisions, fitted.close_look_decisions),
                ..fitted.clone()
            },
            frontier: FrontierParams {
                min_size: self.min_frontier_size,
                potential_scale: self.potential_scale,
                gain_scale: self.gain_scale,
                ..FrontierParams::default()
            },
            grid: GridThresholds {
                free_max: self.free_threshold.clamp(0, 100) as i8,
                occupied_min: self.occupied_threshold.clamp(0, 100) as i8,
            },
            ..NavigatorParams::default()
        }
    }
}

/// What the command line asked for.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RosArgs {
    /// `--params-file FILE` and `-p name:=value`, in command-line order: as rcl reads them, a
    /// later one wins over an earlier one (so launch_ros's SetParameter, which it puts first,
    /// gives way to the node's own parameters).
    pub overrides: Vec<Override>,
    /// `-r [node:]from:=to` remappings, in order (the first that matches wins), `__ns` and
    /// `__node` included.
    pub remaps: Vec<Remap>,
    /// `--enclave NAME` (or `-e`): the SROS2 enclave, when security is on.
    pub enclave: Option<String>,
    pub logging: Logging,
}

/// One parameter source of the command line.
#[derive(Clone, Debug, PartialEq)]
pub enum Override {
    File(PathBuf),
    Value(String, String),
}

impl RosArgs {
    /// Arguments with these parameter files, then these `-p` values.
    pub fn with_params(files: &[PathBuf], values: &[(&str, &str)]) -> Self {
        let files = files.iter().cloned().map(Override::File);
        let values = values.iter().map(|(n, v)| Override::Value(n.to_string(), v.to_string()));
        RosArgs { overrides: files.chain(values).collect(), ..RosArgs::default() }
    }
}

/// One `-r` rule; with `node`, it applies only to the node of that name (`-r srgnav:a:=b`).
#[derive(Clone, Debug, PartialEq)]
pub struct Remap {
    pub node: Option<String>,
    pub from: String,
    pub to: String,
}

/// What rcl's logging arguments asked for.
#[derive(Clone, Debug, PartialEq)]
pub struct Logging {
    /// `--log-level [name:=]level`: the least severe level logged, in rcutils' order (debug,
    /// info, warn, error, fatal), for every logger or for the one named.
    pub levels: Vec<(Option<String>, LogSeverity)>,
    /// `--enable-rosout-logs` / `--disable-rosout-logs`.
    pub rosout: bool,
    /// `--enable-stdout-logs` / `--disable-stdout-logs`.
    pub stdout: bool,
}

impl Default for Logging {
    fn default() -> Self {
        Logging { levels: Vec::new(), rosout: true, stdout: true }
    }
}

impl Logging {
    /// The least severe level logged by the logger `name` (`ns.node`): its own `--log-level`,
    /// else the one for every logger, else info (rcutils' default).
    pub fn threshold(&self, name: &str) -> LogSeverity {
        let own = self.levels.iter().rev().find(|(n, _)| n.as_deref() == Some(name));
        let all = self.levels.iter().rev().find(|(n, _)| n.is_none());
        own.or(all).map_or(LogSeverity::Info, |(_, level)| *level)
    }
}

/// A log severity, as rcutils orders them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum LogSeverity {
    Debug,
    Info,
    Warn,
    Error,
    Fatal,
}

impl LogSeverity {
    fn parse(text: &str) -> Option<Self> {
        match text.to_ascii_lowercase().as_str() {
            "debug" => Some(LogSeverity::Debug),
            "info" => Some(LogSeverity::Info),
            "warn" | "warning" => Some(LogSeverity::Warn),
            "error" => Some(LogSeverity::Error),
            "fatal" => Some(LogSeverity::Fatal),
            _ => None,
        }
    }
}

impl RosArgs {
    /// The node's name: `-r __node:=` (or `__name`) for it, else `default`.
    pub fn node_name(&self, default: &str) -> String {
        self.special("__node", default).or_else(|| self.special("__name", default)).unwrap_or_else(|| default.to_string())
    }

    /// The node's namespace: `-r __ns:=` for it, else `/`.
    pub fn namespace(&self, default: &str) -> String {
        self.special("__ns", default).unwrap_or_else(|| "/".to_string())
    }

    /// A `__ns`/`__node` rule for the node named `node` in code (rcl matches those by it).
    fn special(&self, key: &str, node: &str) -> Option<String> {
        self.remaps.iter().find(|r| r.from == key && r.node.as_deref().is_none_or(|n| n == node)).map(|r| r.to.clone())
    }

    /// The topic remappings that apply to the node named `node`, in order.
    pub fn topic_remaps(&self, node: &str) -> Vec<(String, String)> {
        self.remaps
            .iter()
            .filter(|r| !r.from.starts_with("__") && r.node.as_deref().is_none_or(|n| n == node))
            .map(|r| (r.from.clone(), r.to.clone()))
            .collect()
    }
}

/// Why the node's settings cannot be used: each names the argument, file or parameter at fault.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SettingsError {
    /// A command-line argument.
    #[error("{0}")]
    Argument(String),
    /// A parameter file that cannot be read or is not laid out as ROS lays them out.
    #[error("parameter file {}: {problem}", path.display())]
    File { path: PathBuf, problem: String },
    /// One parameter's value.
    #[error("parameter `{name}` {problem}")]
    Parameter { name: String, problem: String },
}

/// Parses the arguments after the program name, as rcl parses them: everything inside
/// `--ros-args ... [--]`. Arguments outside are refused, so a typo is not silently ignored;
/// a ROS argument rcl does not know is refused, as rclcpp refuses it.
pub fn parse_ros_args(args: &[String]) -> Result<RosArgs, SettingsError> {
    parse_ros_args_text(args).map_err(SettingsError::Argument)
}

/// rcl's flags that take no value, with what each does here.
const LOG_FLAGS: [&str; 6] = [
    "--enable-rosout-logs",
    "--disable-rosout-logs",
    "--enable-stdout-logs",
    "--disable-stdout-logs",
    "--enable-external-lib-logs",
    "--disable-external-lib-logs",
];

fn parse_ros_args_text(args: &[String]) -> Result<RosArgs, String> {
    let mut out = RosArgs::default();
    let mut in_ros = false;
    let mut i = 0;
    let pair = |flag: &str, value: Option<&String>| -> Result<(String, String), String> {
        let value = value.ok_or_else(|| format!("`{flag}` needs `name:=value`"))?;
        let (a, b) = value.split_once(":=").ok_or_else(|| format!("`{flag} {value}`: expected `name:=value`"))?;
        if a.is_empty() {
            return Err(format!("`{flag} {value}`: the name is empty"));
        }
        Ok((a.to_string(), b.to_string()))
    };
    while i < args.len() {
        let arg = args[i].as_str();
        let value = |what: &str| args.get(i + 1).ok_or_else(|| format!("`{arg}` needs {what}"));
        match (in_ros, arg) {
            (_, "--ros-args") => in_ros = true,
            (true, "--") => in_ros = false,
            (true, "--params-file") => {
                out.overrides.push(Override::File(PathBuf::from(value("a file")?)));
                i += 1;
            }
            (true, "-e" | "--enclave") => {
                out.enclave = Some(value("an enclave name")?.clone());
                i += 1;
            }
            (true, "-p" | "--param") => {
                let (name, value) = pair(arg, args.get(i + 1))?;
                out.overrides.push(Override::Value(name, value));
                i += 1;
            }
            (true, "-r" | "--remap") => {
                let (from, to) = pair(arg, args.get(i + 1))?;
                // a node's name cannot hold `:`, nor can a topic's: one before the rule names the
                // node; `rostopic://` and `rosservice://` say what kind of name, and every name
                // here is one the rule may apply to
                let (node, from) = match from.split_once(':').filter(|(_, rest)| !rest.starts_with("//")) {
                    Some((node, rest)) if !node.is_empty() && !rest.is_empty() => (Some(node.to_string()), rest.to_string()),
                    _ => (None, from),
                };
                let from = from.split_once("://").map_or(from.clone(), |(_, name)| name.to_string());
                out.remaps.push(Remap { node, from, to });
                i += 1;
            }
            (true, "--log-level") => {
                let text = value("a level (`info`, or `name:=info`)")?;
                let (name, level) = match text.split_once(":=") {
                    Some((name, level)) => (Some(name.to_string()), level),
                    None => (None, text.as_str()),
                };
                let level = LogSeverity::parse(level)
                    .ok_or_else(|| format!("`--log-level {text}`: `{level}` is not a level (debug, info, warn, error or fatal)"))?;
                out.logging.levels.push((name, level));
                i += 1;
            }
            // logging to files and its configuration are rcl's spdlog's; this node logs to
            // stderr and rosout only
            (true, "--log-config-file" | "--log-file-name") => {
                value("a file")?;
                i += 1;
            }
            (true, flag) if LOG_FLAGS.contains(&flag) => match flag {
                "--enable-rosout-logs" => out.logging.rosout = true,
                "--disable-rosout-logs" => out.logging.rosout = false,
                "--enable-stdout-logs" => out.logging.stdout = true,
                "--disable-stdout-logs" => out.logging.stdout = false,
                _ => {} // external libraries: there are none to log
            },
            (true, other) => {
                return Err(format!(
                    "unknown ROS argument `{other}` (rcl's are: --params-file, -p, -r, -e/--enclave, --log-level, \
                     --log-config-file, --log-file-name, {})",
                    LOG_FLAGS.join(", ")
                ));
            }
            (false, other) => {
                return Err(format!("unexpected argument `{other}`: give settings as `--ros-args -p name:=value` or `--params-file FILE`"));
            }
        }
        i += 1;
    }
    Ok(out)
}

/// A verification count of this value is the model's fit.
const FROM_MODEL: i64 = 0;

/// A count parameter as the navigator takes it: its own value, or `fitted` at [`FROM_MODEL`].
fn count_or(value: i64, fitted: u32) -> u32 {
    if value == FROM_MODEL { fitted } else { u32::try_from(value).unwrap_or(u32::MAX) }
}

/// The node's parameters, and what was said about the ones not taken.
#[derive(Clone, Debug, PartialEq)]
pub struct Resolved {
    pub params: NodeParams,
    /// One line for each parameter given that the node does not have, as rclcpp would leave
    /// it undeclared: never fatal.
    pub warnings: Vec<String>,
}

/// Parameters of rclcpp's own that a file or launch_ros may give every node: taken, and
/// not acted on (the node's QoS is fixed, it serves no type descriptions).
fn is_rclcpp_own(name: &str) -> bool {
    name.starts_with("qos_overrides.") || name == "start_type_description_service"
}

/// Applies parameter files and `-p` values over the defaults, as rcl and rclcpp do. Every
/// source, in command-line order, writes into sections by node name: a file's nested keys join
/// into one (`robot1: srgnav:` is `/robot1/srgnav`), a `-p` goes to `/**` (or, as
/// `-p node:name:=value`, to `/node`); a later value overwrites an earlier one in its section.
/// Then the sections that match `full_name` (`*` one name part, `**` any number) apply in the
/// order each first appeared. Parameters the node does not have are left out with a warning
/// naming the nearest one it has; a bad value of one it has is an error naming it.
pub fn resolve_params(args: &RosArgs, full_name: &str) -> Result<Resolved, SettingsError> {
    let mut sections = Sections::default();
    for source in &args.overrides {
        match source {
            Override::File(file) => read_file(file, &mut sections)?,
            Override::Value(name, value) => {
                let (node, name) = match name.split_once(':') {
                    Some((node, name)) => (format!("/{}", node.trim_start_matches('/')), name),
                    None => ("/**".to_string(), name.as_str()),
                };
                // `-p` values are YAML scalars, as in ROS: `k:=5` is an integer, `frame:=map` a string
                let parsed = serde_yaml_ng::from_str(value).unwrap_or_else(|_| serde_yaml_ng::Value::String(value.clone()));
                sections.of(&node).insert(name.to_string(), parsed);
            }
        }
    }
    let mut values: BTreeMap<String, serde_yaml_ng::Value> = BTreeMap::new();
    for (pattern, section) in sections.0 {
        if node_matches(&pattern, full_name) {
            values.extend(section);
        }
    }
    let known: Vec<String> = match serde_yaml_ng::to_value(NodeParams::default()) {
        Ok(serde_yaml_ng::Value::Mapping(m)) => m.keys().filter_map(|k| k.as_str().map(str::to_owned)).collect(),
        _ => Vec::new(),
    };
    let mut warnings = Vec::new();
    let (ignored, unknown): (Vec<String>, Vec<String>) =
        values.keys().filter(|n| !known.contains(n)).cloned().partition(|n| is_rclcpp_own(n));
    for name in unknown {
        let hint = nearest(&name, &known).map(|n| format!(" (did you mean `{n}`?)")).unwrap_or_default();
        warnings.push(format!("parameter `{name}` is not one of this node's and is ignored{hint}"));
        values.remove(&name);
    }
    if !ignored.is_empty() {
        warnings.push(format!("rclcpp's parameters {} are taken but not acted on: this node's QoS is fixed", ignored.join(", ")));
        values.retain(|n, _| !ignored.contains(n));
    }
    let as_params = |entries: Vec<(String, serde_yaml_ng::Value)>| -> Result<NodeParams, serde_yaml_ng::Error> {
        let mapping: serde_yaml_ng::Mapping = entries.into_iter().map(|(k, v)| (serde_yaml_ng::Value::String(k), v)).collect();
        serde_yaml_ng::from_value(serde_yaml_ng::Value::Mapping(mapping))
    };
    // one at a time first, so an error names the parameter
    for (name, value) in &values {
        as_params(vec![(name.clone(), value.clone())])
            .map_err(|e| SettingsError::Parameter { name: name.clone(), problem: format!("= {}: {e}", yaml_text(value)) })?;
    }
    let params = as_params(values.into_iter().collect()).map_err(|e| SettingsError::Argument(format!("parameters: {e}")))?;
    params.validate().map_err(|e| SettingsError::Parameter { name: e.name, problem: e.problem })?;
    Ok(Resolved { params, warnings })
}

/// The values a parameter file gives the node named `full_name`, over `values`.
/// Parameter values by node name, each section where its name first appeared.
#[derive(Default)]
struct Sections(Vec<(String, BTreeMap<String, serde_yaml_ng::Value>)>);

impl Sections {
    fn of(&mut self, node: &str) -> &mut BTreeMap<String, serde_yaml_ng::Value> {
        let index = match self.0.iter().position(|(n, _)| n == node) {
            Some(i) => i,
            None => {
                self.0.push((node.to_string(), BTreeMap::new()));
                self.0.len() - 1
            }
        };
        &mut self.0[index].1
    }
}

fn read_file(file: &Path, sections: &mut Sections) -> Result<(), SettingsError> {
    let fail = |problem: String| SettingsError::File { path: file.to_path_buf(), problem };
    let text = std::fs::read_to_string(file).map_err(|e| fail(e.to_string()))?;
    let doc: serde_yaml_ng::Value = serde_yaml_ng::from_str(&text).map_err(|e| fail(e.to_string()))?;
    if !doc.is_mapping() {
        return Err(fail("expected `<node>: ros__parameters: ...` at the top".into()));
    }
    let mut found = Vec::new();
    node_sections(&doc, "", &mut found).map_err(fail)?;
    for (pattern, params) in found {
        flatten(params, "", sections.of(&pattern)).map_err(fail)?;
    }
    Ok(())
}

/// Every `ros__parameters` section under `node`, with the node name its keys make
/// (`/robot1/srgnav`), as rcl_yaml_param_parser reads them.
fn node_sections<'a>(
    node: &'a serde_yaml_ng::Value,
    prefix: &str,
    out: &mut Vec<(String, &'a serde_yaml_ng::Value)>,
) -> Result<(), String> {
    let Some(map) = node.as_mapping() else {
        return Err(format!("`{prefix}` is not a mapping: expected `ros__parameters:` under it"));
    };
    for (key, value) in map {
        let key = key.as_str().ok_or_else(|| format!("a key under `{prefix}` is not a string"))?;
        if key == "ros__parameters" {
            if prefix.is_empty() {
                return Err("`ros__parameters` has no node name above it".into());
            }
            if !value.is_mapping() {
                return Err(format!("`{prefix}`: `ros__parameters` is not a mapping"));
            }
            out.push((prefix.to_string(), value));
        } else {
            let name = format!("{}/{}", prefix.trim_end_matches('/'), key.trim_matches('/'));
            node_sections(value, &name, out)?;
        }
    }
    Ok(())
}

/// Whether a section's node name (`/robot1/srgnav`, `/**`, `/*/srgnav`, ...) matches the
/// node's full name: `*` is one name part, `**` any number of them (none included).
pub fn node_matches(pattern: &str, full_name: &str) -> bool {
    fn parts(name: &str) -> Vec<&str> {
        name.split('/').filter(|p| !p.is_empty()).collect()
    }
    fn matches(pattern: &[&str], name: &[&str]) -> bool {
        match pattern.split_first() {
            None => name.is_empty(),
            Some((&"**", rest)) => (0..=name.len()).any(|skip| matches(rest, &name[skip..])),
            Some((&part, rest)) => {
                name.split_first().is_some_and(|(&first, others)| (part == "*" || part == first) && matches(rest, others))
            }
        }
    }
    matches(&parts(pattern), &parts(full_name))
}

/// A section's parameters as dotted names (`a: {b: 1}` is `a.b`), as ROS names nested ones.
fn flatten(value: &serde_yaml_ng::Value, prefix: &str, out: &mut BTreeMap<String, serde_yaml_ng::Value>) -> Result<(), String> {
    let Some(map) = value.as_mapping() else {
        out.insert(prefix.to_string(), value.clone());
        return Ok(());
    };
    for (key, value) in map {
        let key = key.as_str().ok_or_else(|| format!("a parameter name under `{prefix}` is not a string"))?;
        let name = if prefix.is_empty() { key.to_string() } else { format!("{prefix}.{key}") };
        flatten(value, &name, out)?;
    }
    Ok(())
}

/// The known name nearest `name` by edit distance, when near enough to be a typo of it.
fn nearest<'a>(name: &str, known: &'a [String]) -> Option<&'a str> {
    let limit = (name.chars().count() / 3).max(2);
    known.iter().map(|k| (edit_distance(name, k), k)).filter(|(d, _)| *d <= limit).min_by_key(|(d, _)| *d).map(|(_, k)| k.as_str())
}

/// Levenshtein distance, over characters.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let above = row[j + 1];
            row[j + 1] = (above + 1).min(row[j] + 1).min(diagonal + usize::from(ca != *cb));
            diagonal = above;
        }
    }
    row[b.len()]
}

fn yaml_text(value: &serde_yaml_ng::Value) -> String {
    serde_yaml_ng::to_string(value).map(|s| s.trim().to_string()).unwrap_or_default()
}

/// Fully qualified topic name after namespace and remapping rules, as ROS resolves it:
/// `~/x` is private to the node, `x` is relative to the namespace, `/x` is absolute.
pub fn resolve_topic(name: &str, namespace: &str, node_name: &str, remaps: &[(String, String)]) -> String {
    let absolute = |n: &str| -> String {
        let ns = namespace.trim_end_matches('/');
        if let Some(private) = n.strip_prefix("~/") {
            format!("{ns}/{node_name}/{private}")
        } else if n.starts_with('/') {
            n.to_string()
        } else {
            format!("{ns}/{n}")
        }
    };
    let resolved = absolute(name);
    for (from, to) in remaps {
        if absolute(from) == resolved {
            return absolute(to);
        }
    }
    resolved
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_node_defaults_are_the_core_defaults() {
        let defaults = NodeParams::default();
        assert_eq!(defaults.estimator_params(), EstimatorParams::default());
        assert_eq!(defaults.navigator_params(&Verification::default()), NavigatorParams::default());
        // counts at 0 are the model's fit; one set is the user's
        let fitted = Verification { min_sightings: 4, min_viewpoints: 2, close_look_decisions: 5, ..Verification::default() };
        let own = NodeParams { min_viewpoints: 3, ..NodeParams::default() };
        let v = own.navigator_params(&fitted).verification;
        assert_eq!((v.min_sightings, v.min_viewpoints, v.close_look_decisions), (4, 3, 5));
    }

    /// config/srgnav.yaml promises to list every parameter with its default.
    #[test]
    fn the_shipped_parameter_file_lists_every_parameter_at_its_default() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("config/srgnav.yaml");
        let text = std::fs::read_to_string(&path).unwrap();
        let doc: serde_yaml_ng::Value = serde_yaml_ng::from_str(&text).unwrap();
        let listed = doc["/**"]["ros__parameters"].as_mapping().expect("/**: ros__parameters:").clone();
        let from_file: NodeParams = serde_yaml_ng::from_value(serde_yaml_ng::Value::Mapping(listed.clone())).unwrap();
        let expected = NodeParams { model_path: from_file.model_path.clone(), ..NodeParams::default() };
        assert_eq!(from_file, expected, "config/srgnav.yaml differs from NodeParams::default()");
        let all = serde_yaml_ng::to_value(NodeParams::default()).unwrap();
        // use_sim_time, every ROS 2 node's, is left to the launch (SetParameter)
        let missing: Vec<_> =
            all.as_mapping().unwrap().keys().filter(|k| !listed.contains_key(*k) && k.as_str() != Some("use_sim_time")).collect();
        assert!(missing.is_empty(), "config/srgnav.yaml does not list {missing:?}");
    }

    fn args(list: &[&str]) -> Vec<String> {
        list.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn ros_args_are_parsed_in_their_usual_forms() {
        let parsed = parse_ros_args(&args(&[
            "--ros-args",
            "--params-file",
            "a.yaml",
            "-p",
            "k:=5",
            "--param",
            "map_frame:=world",
            "-r",
            "detections:=/camera/objects",
            "-r",
            "__ns:=/robot1",
            "-r",
            "__node:=finder",
            "--",
        ]))
        .unwrap();
        assert_eq!(parsed.overrides, RosArgs::with_params(&[PathBuf::from("a.yaml")], &[("k", "5"), ("map_frame", "world")]).overrides);
        assert_eq!(parsed.topic_remaps("finder"), [("detections".to_string(), "/camera/objects".to_string())]);
        assert_eq!(parsed.namespace("srgnav"), "/robot1");
        assert_eq!(parsed.node_name("srgnav"), "finder");
        assert!(parse_ros_args(&args(&["--ros-args", "-p", "k=5"])).unwrap_err().to_string().contains("name:=value"));
        assert!(parse_ros_args(&args(&["--verbose"])).unwrap_err().to_string().contains("--verbose"));
        assert_eq!(parse_ros_args(&args(&["--ros-args", "--enclave", "/srgnav/n"])).unwrap().enclave.as_deref(), Some("/srgnav/n"));
        assert_eq!(parse_ros_args(&args(&["--ros-args", "-e", "/a"])).unwrap().enclave.as_deref(), Some("/a"));
        assert!(parse_ros_args(&args(&["--ros-args", "--enclave"])).unwrap_err().to_string().contains("enclave name"));
        assert!(parse_ros_args(&args(&["--ros-args", "--no-such-flag"])).unwrap_err().to_string().contains("--no-such-flag"));
    }

    #[test]
    fn rcl_logging_arguments_are_taken() {
        let parsed = parse_ros_args(&args(&[
            "--ros-args",
            "--log-level",
            "warn",
            "--log-level",
            "robot1.srgnav:=debug",
            "--disable-rosout-logs",
            "--disable-stdout-logs",
            "--enable-external-lib-logs",
            "--log-file-name",
            "x",
        ]))
        .unwrap();
        assert_eq!(parsed.logging.threshold("robot1.srgnav"), LogSeverity::Debug);
        assert_eq!(parsed.logging.threshold("other"), LogSeverity::Warn);
        assert!(!parsed.logging.rosout && !parsed.logging.stdout);
        assert_eq!(RosArgs::default().logging.threshold("srgnav"), LogSeverity::Info);
        let bad = parse_ros_args(&args(&["--ros-args", "--log-level", "loud"])).unwrap_err().to_string();
        assert!(bad.contains("loud") && bad.contains("debug"), "{bad}");
    }

    #[test]
    fn node_targeted_remaps_apply_to_that_node_only() {
        let parsed =
            parse_ros_args(&args(&["--ros-args", "-r", "srgnav:map:=/costmap", "-r", "other:pose:=/x", "-r", "other:__ns:=/y"])).unwrap();
        assert_eq!(parsed.topic_remaps("srgnav"), [("map".to_string(), "/costmap".to_string())]);
        assert_eq!(parsed.namespace("srgnav"), "/", "a namespace for another node");
        let url = parse_ros_args(&args(&["--ros-args", "-r", "rostopic://map:=/a", "-r", "srgnav:rostopic://pose:=/b"])).unwrap();
        assert_eq!(url.topic_remaps("srgnav"), [("map".to_string(), "/a".to_string()), ("pose".to_string(), "/b".to_string())]);
        let ns = parse_ros_args(&args(&["--ros-args", "-r", "srgnav:__ns:=/r2", "-r", "srgnav:__node:=finder"])).unwrap();
        assert_eq!((ns.namespace("srgnav").as_str(), ns.node_name("srgnav").as_str()), ("/r2", "finder"));
    }

    #[test]
    fn files_then_command_line_values_override_the_defaults() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("p.yaml");
        std::fs::write(&file, "srgnav:\n  ros__parameters:\n    model_path: m.json\n    k: 7\nother:\n  ros__parameters:\n    k: 99\n/**:\n  ros__parameters:\n    map_frame: odom\n").unwrap();
        let cli = RosArgs::with_params(std::slice::from_ref(&file), &[("max_distance", "7.5")]);
        let p = resolve_params(&cli, "/srgnav").unwrap().params;
        assert_eq!((p.model_path.as_str(), p.k, p.max_distance, p.map_frame.as_str()), ("m.json", 7, 7.5, "odom"));
        assert_eq!(p.robot_frame, "base_link", "untouched parameters keep their defaults");

        let bad = RosArgs::with_params(std::slice::from_ref(&file), &[("max_distance", "-1")]);
        let error = resolve_params(&bad, "/srgnav").unwrap_err();
        assert!(matches!(&error, SettingsError::Parameter { name, .. } if name == "max_distance"), "{error}");
        let many = RosArgs::with_params(std::slice::from_ref(&file), &[("k", "5000")]);
        let error = resolve_params(&many, "/srgnav").unwrap_err();
        assert!(matches!(&error, SettingsError::Parameter { name, problem } if name == "k" && problem.contains("at most")), "{error}");
        let wrong_type = RosArgs::with_params(std::slice::from_ref(&file), &[("k", "many")]);
        let error = resolve_params(&wrong_type, "/srgnav").unwrap_err();
        assert!(matches!(&error, SettingsError::Parameter { name, problem } if name == "k" && problem.contains("many")), "{error}");
        let missing = RosArgs::with_params(&[dir.path().join("none.yaml")], &[]);
        let error = resolve_params(&missing, "/srgnav").unwrap_err();
        assert!(matches!(&error, SettingsError::File { path, .. } if path.ends_with("none.yaml")), "{error}");
        assert!(resolve_params(&RosArgs::default(), "/srgnav").unwrap_err().to_string().contains("model_path"));
    }

    /// rcl reads `--params-file` and `-p` in command-line order, a later one winning: launch_ros
    /// puts SetParameter's values first, so the node's own file gives way only where it is silent.
    #[test]
    fn files_and_values_apply_in_command_line_order() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("p.yaml");
        std::fs::write(&file, "/**:\n  ros__parameters:\n    model_path: m.json\n    k: 7\n").unwrap();
        let args = |list: &[&str]| parse_ros_args(&list.iter().map(|s| s.to_string()).collect::<Vec<_>>()).unwrap();
        let path = file.to_str().unwrap();
        let value_first = resolve_params(&args(&["--ros-args", "-p", "k:=3", "-p", "max_distance:=4.5", "--params-file", path]), "/srgnav");
        let p = value_first.unwrap().params;
        assert_eq!((p.k, p.max_distance), (7, 4.5), "the file, later, wins for k; max_distance it does not set");
        let file_first = resolve_params(&args(&["--ros-args", "--params-file", path, "-p", "k:=3"]), "/srgnav").unwrap().params;
        assert_eq!(file_first.k, 3);
        // sections apply in the order each first appeared: `/**` (the first -p) before `/srgnav`
        let own = dir.path().join("own.yaml");
        std::fs::write(&own, "srgnav:\n  ros__parameters:\n    k: 9\n").unwrap();
        let own = own.to_str().unwrap();
        let p = resolve_params(&args(&["--ros-args", "-p", "k:=5", "--params-file", path, "--params-file", own, "-p", "k:=7"]), "/srgnav");
        assert_eq!(p.unwrap().params.k, 9, "the node's own section, first seen after /**, applies last");
        let prefixed = resolve_params(&args(&["--ros-args", "--params-file", path, "-p", "srgnav:k:=2", "-p", "other:k:=8"]), "/srgnav");
        assert_eq!(prefixed.unwrap().params.k, 2);
    }

    /// As rclcpp leaves an override undeclared: a warning naming the nearest parameter, never
    /// an exit; use_sim_time is a parameter of every node.
    #[test]
    fn unknown_parameters_are_warned_about_with_the_nearest_name() {
        let cli = RosArgs::with_params(
            &[],
            &[
                ("model_path", "m.json"),
                ("max_distanse", "3.0"),
                ("use_sim_time", "true"),
                ("qos_overrides./map.subscription.depth", "2"),
                ("zzz", "1"),
            ],
        );
        let Resolved { params, warnings } = resolve_params(&cli, "/srgnav").unwrap();
        assert!(params.use_sim_time);
        assert_eq!(params.max_distance, NodeParams::default().max_distance);
        assert_eq!(warnings.len(), 3, "{warnings:?}");
        assert!(warnings[0].contains("`max_distanse`") && warnings[0].contains("did you mean `max_distance`"), "{warnings:?}");
        assert!(warnings[1].contains("`zzz`") && !warnings[1].contains("did you mean"), "{warnings:?}");
        assert!(warnings[2].contains("qos_overrides./map.subscription.depth"), "{warnings:?}");
    }

    #[test]
    fn file_sections_match_node_names_as_rcl_matches_them() {
        for (pattern, name, expected) in [
            ("/**", "/robot1/srgnav", true),
            ("/srgnav", "/srgnav", true),
            ("srgnav", "/robot1/srgnav", false),
            ("/robot1/srgnav", "/robot1/srgnav", true),
            ("/*/srgnav", "/robot1/srgnav", true),
            ("/*/srgnav", "/srgnav", false),
            ("/**/srgnav", "/srgnav", true),
            ("/**/srgnav", "/a/b/srgnav", true),
            ("/robot1/*", "/robot1/srgnav", true),
            ("/robot2/*", "/robot1/srgnav", false),
        ] {
            assert_eq!(node_matches(pattern, name), expected, "{pattern} against {name}");
        }
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("nav2.yaml");
        // as nav2_bringup's RewrittenYaml writes it under a namespace, with a nested parameter
        std::fs::write(
            &file,
            "robot1:\n  srgnav:\n    ros__parameters:\n      model_path: m.json\n      k: 3\n      extra:\n        depth: 2\n\
             robot2:\n  srgnav:\n    ros__parameters:\n      k: 9\n/**/srgnav:\n  ros__parameters:\n    map_frame: odom\n",
        )
        .unwrap();
        let cli = RosArgs::with_params(&[file], &[]);
        let Resolved { params, warnings } = resolve_params(&cli, "/robot1/srgnav").unwrap();
        assert_eq!((params.k, params.map_frame.as_str()), (3, "odom"));
        assert!(warnings.iter().any(|w| w.contains("`extra.depth`")), "{warnings:?}");
    }

    #[test]
    fn topics_resolve_against_namespace_node_and_remaps() {
        let remaps = vec![("detections".to_string(), "/camera/objects".to_string())];
        assert_eq!(resolve_topic("detections", "/robot1", "srgnav", &remaps), "/camera/objects");
        assert_eq!(resolve_topic("goal_pose", "/robot1", "srgnav", &remaps), "/robot1/goal_pose");
        assert_eq!(resolve_topic("~/subgoal", "/", "srgnav", &remaps), "/srgnav/subgoal");
        assert_eq!(resolve_topic("/target", "/robot1", "srgnav", &[]), "/target");
    }
}
