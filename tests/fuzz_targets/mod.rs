//! The fuzz targets, shared by the two drivers: `tests/fuzz.rs` (structure-aware mutations with
//! proptest, in every test run) and `examples/afl_fuzz.rs` (coverage-guided, AFL++ through
//! afl.rs, on the stable toolchain). Each target has its seeds (valid inputs) and one check of
//! the contract on any input: no panic, and an error, where there is one, that names the input.
#![allow(dead_code)] // each driver uses its part

use byteorder::LittleEndian;
use srgnav::evaluation::{SimParams, World, make_episodes, read_episodes, write_episodes};
use srgnav::model::Model;
use srgnav::ros::core::NodeCore;
use srgnav::ros::msgs::{
    DetectedObject, DetectedObjectArray, Detection3D, Detection3DArray, DurationMsg, FindObjectGoal, Header, LabelInfo, MapMetaData,
    ObjectHypothesis, ObjectHypothesisWithPose, OccupancyGridMsg, Odometry, Point, PoseStamped, StringMsg, TfMessage, TransformStamped,
    VisionClass,
};
use srgnav::ros::params::{NodeParams, RosArgs, SettingsError, parse_ros_args, resolve_params};
use srgnav::scene::Scene;
use srgnav::scene::generator::{HousePriors, LayoutKind, generate_house};
use srgnav::scene::mp3d::{ImportOptions, import};
use srgnav::trajectory::{TrajectoryOptions, read_jsonl, valid_trajectories, write_jsonl};
use std::path::{Path, PathBuf};
use std::sync::{LazyLock, Mutex};
use std::time::Instant;

/// An input kind and the code that reads it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Target {
    /// A scene file (`Scene::from_json`).
    Scene,
    /// A Matterport3D `.house` file (the importer).
    House,
    /// The Matterport3D Simulator's connectivity JSON, with a two-panorama house.
    Connectivity,
    /// A whole model file, header and checksum included (`Model::load`).
    Model,
    /// A model's body, wrapped with its checksum recomputed, so that it reaches the schema and
    /// consistency checks.
    ModelBody,
    /// Valid trajectories as JSON lines.
    Trajectories,
    /// Episodes as JSON lines (`srgnav episodes`, the world's input).
    Episodes,
    /// The node's parameter file.
    Params,
    /// The node's command line: tokens separated by NUL bytes.
    RosArgs,
    /// One CDR payload of a type the node subscribes to, after a byte choosing which.
    NodeMessage,
}

pub const TARGETS: [Target; 10] = [
    Target::Scene,
    Target::House,
    Target::Connectivity,
    Target::Model,
    Target::ModelBody,
    Target::Trajectories,
    Target::Episodes,
    Target::Params,
    Target::RosArgs,
    Target::NodeMessage,
];

impl Target {
    pub fn name(self) -> &'static str {
        match self {
            Target::Scene => "scene",
            Target::House => "house",
            Target::Connectivity => "connectivity",
            Target::Model => "model",
            Target::ModelBody => "model_body",
            Target::Trajectories => "trajectories",
            Target::Episodes => "episodes",
            Target::Params => "params",
            Target::RosArgs => "ros_args",
            Target::NodeMessage => "node_message",
        }
    }

    pub fn from_name(name: &str) -> Option<Target> {
        TARGETS.into_iter().find(|t| t.name() == name)
    }

    /// Valid inputs to start from.
    pub fn seeds(self) -> Vec<Vec<u8>> {
        match self {
            Target::Scene => vec![HOUSE.to_json().into_bytes()],
            Target::House => vec![HOUSE_FILE.as_bytes().to_vec()],
            Target::Connectivity => vec![CONNECTIVITY.as_bytes().to_vec()],
            Target::Model => vec![MODEL.clone()],
            Target::ModelBody => vec![MODEL_PARTS.2.clone().into_bytes()],
            Target::Trajectories => vec![TRAJECTORIES.clone()],
            Target::Episodes => vec![EPISODES.clone()],
            Target::Params => vec![std::fs::read(manifest("config/srgnav.yaml")).unwrap()],
            Target::RosArgs => {
                let args = ["--ros-args", "-p", "k:=5", "-r", "__ns:=/robot", "--params-file", "x.yaml", "--enclave", "/srgnav/n"];
                vec![args.join("\0").into_bytes()]
            }
            Target::NodeMessage => (0..MESSAGE_KINDS).map(|kind| [vec![kind as u8], message_seed(kind)].concat()).collect(),
        }
    }

    /// Runs the target's code on `data`: an error is a broken contract (a panic is one too).
    pub fn check(self, data: &[u8]) -> Result<(), String> {
        match self {
            Target::Scene => {
                let path = Path::new("fuzzed_scene.json");
                Scene::from_json(&String::from_utf8_lossy(data), path).err().map_or(Ok(()), |e| names(&e, path))
            }
            Target::House => {
                let (_dir, path) = written("fuzzed.house", data);
                import(&path, None, &ImportOptions::default()).err().map_or(Ok(()), |e| names(&e, &path))
            }
            Target::Connectivity => {
                let (_dir, house) = written("two_panoramas.house", TWO_PANORAMAS.as_bytes());
                let (_d, connectivity) = written("fuzzed_connectivity.json", data);
                import(&house, Some(&connectivity), &ImportOptions::default()).err().map_or(Ok(()), |e| names(&e, &connectivity))
            }
            Target::Model => model_check(data),
            Target::ModelBody => model_check(model_file_around(&String::from_utf8_lossy(data)).as_bytes()),
            Target::Trajectories => {
                let (_d, path) = written("fuzzed_trajectories.jsonl", data);
                read_jsonl(&path).err().map_or(Ok(()), |e| names(&e, &path))
            }
            Target::Episodes => {
                let (_d, path) = written("fuzzed_episodes.jsonl", data);
                read_episodes(&path).err().map_or(Ok(()), |e| names(&e, &path))
            }
            Target::Params => params_check(data),
            Target::RosArgs => {
                let args: Vec<String> = String::from_utf8_lossy(data).split('\0').map(str::to_owned).collect();
                match parse_ros_args(&args) {
                    Err(e) if !e.to_string().contains('`') => Err(format!("the error quotes nothing it refuses: {e}")),
                    _ => Ok(()),
                }
            }
            Target::NodeMessage => {
                if let Some((&kind, payload)) = data.split_first() {
                    feed_node(usize::from(kind) % MESSAGE_KINDS, payload);
                }
                Ok(())
            }
        }
    }
}

fn manifest(relative: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(relative)
}

/// Writes `bytes` to a file named `name` in a fresh directory, for the loaders that read paths.
/// As text: the loaders read UTF-8, and raw bytes would mostly be refused before any parser ran.
pub fn written(name: &str, bytes: &[u8]) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    std::fs::write(&path, String::from_utf8_lossy(bytes).as_bytes()).unwrap();
    (dir, path)
}

/// The error names the file it is about.
fn names(error: &impl std::fmt::Display, path: &Path) -> Result<(), String> {
    let text = error.to_string();
    let name = path.file_name().unwrap().to_string_lossy();
    if text.contains(name.as_ref()) { Ok(()) } else { Err(format!("the error does not name {name}: {text}")) }
}

fn model_check(data: &[u8]) -> Result<(), String> {
    let (_dir, path) = written("fuzzed_model.json", data);
    Model::load(&path).err().map_or(Ok(()), |e| names(&e, &path))
}

/// An error names the file, or the parameter at fault.
fn params_check(data: &[u8]) -> Result<(), String> {
    let (_dir, path) = written("fuzzed_params.yaml", data);
    let args = RosArgs::with_params(std::slice::from_ref(&path), &[]);
    match resolve_params(&args, "/srgnav") {
        Err(SettingsError::File { path: named, .. }) if named != path => Err(format!("names another file: {}", named.display())),
        Err(SettingsError::Parameter { name, .. }) if name.is_empty() => Err("names an empty parameter".into()),
        Err(SettingsError::Argument(text)) if !text.starts_with("parameters: ") => Err(format!("an argument error: {text}")),
        _ => Ok(()),
    }
}

/// The shipped model's file split into its header fields and the exact text of its body.
pub static MODEL_PARTS: LazyLock<(String, u32, String)> = LazyLock::new(|| {
    #[derive(serde::Deserialize)]
    struct File {
        format: String,
        version: u32,
        model: Box<serde_json::value::RawValue>,
    }
    let file: File = serde_json::from_slice(&MODEL).unwrap();
    (file.format, file.version, file.model.get().to_owned())
});

/// A model file around `body`, with the checksum recomputed.
pub fn model_file_around(body: &str) -> String {
    use sha2::Digest;
    let (format, version, _) = &*MODEL_PARTS;
    let digest: String = sha2::Sha256::digest(body.as_bytes()).iter().map(|b| format!("{b:02x}")).collect();
    format!(r#"{{"format":"{format}","version":{version},"sha256":"{digest}","model":{body}}}"#)
}

pub static HOUSE: LazyLock<Scene> = LazyLock::new(|| generate_house(&HousePriors::builtin(), 7, (6, 8), LayoutKind::Home).unwrap());
/// 20 valid trajectories of the house, as their file holds them.
pub static TRAJECTORIES: LazyLock<Vec<u8>> = LazyLock::new(|| {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("valid.jsonl");
    write_jsonl(&path, &valid_trajectories(&HOUSE, &TrajectoryOptions::default())[..20]).unwrap();
    std::fs::read(&path).unwrap()
});
pub static MODEL: LazyLock<Vec<u8>> = LazyLock::new(|| std::fs::read(manifest("models/default_model.json")).unwrap());

/// A small Matterport3D `.house` file: a header, a region, a portal, a panorama and an object.
pub const HOUSE_FILE: &str = "ASCII 1.1\n\
H - - 0 1 0 0 0 1 0 1 1 0  0 0 0 0 0  0 0 0 1 1 1  0 0 0 0 0\n\
R  0 0  0 0  k  1 2 3 4 5 6 7 8 9 1 0 0 0 0\n\
P  0  0 0  door  0 0 0  1 1 2  0 0 0 0\n\
P  pano_a  0 0  0  1.0 2.0 1.5  0 0 0 0 0\n\
O  0 0 -1  1 2 3  1 0 0  0 1 0  0.5 0.5 0.5  -1 0 0 0 0 0 0 0\n";

/// [`HOUSE_FILE`] with a second panorama, for its connectivity file.
pub static TWO_PANORAMAS: LazyLock<String> =
    LazyLock::new(|| HOUSE_FILE.replacen("H - - 0 1 ", "H - - 0 2 ", 1) + "P  pano_b  1 0  0  3.0 2.0 1.5  0 0 0 0 0\n");
/// The Matterport3D Simulator's connectivity of the two panoramas: linked both ways.
pub const CONNECTIVITY: &str = r#"[{"image_id":"pano_a","pose":[1,0,0,1.0,0,1,0,2.0,0,0,1,1.5,0,0,0,1],"included":true,"visible":[false,true],"unobstructed":[false,true],"height":1.5},
{"image_id":"pano_b","pose":[1,0,0,3.0,0,1,0,2.0,0,0,1,1.5,0,0,0,1],"included":true,"visible":[true,false],"unobstructed":[true,false],"height":1.5}]"#;

/// 20 episodes of the house, as their file holds them.
pub static EPISODES: LazyLock<Vec<u8>> = LazyLock::new(|| {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("episodes.jsonl");
    write_episodes(&path, &make_episodes(&World::new(&HOUSE, SimParams::default()), 20, 1, None, |_| true)).unwrap();
    std::fs::read(&path).unwrap()
});

/// Detections, pose, odometry, target, map; vision_msgs detections, /tf, /tf_static, LabelInfo,
/// a FindObject goal.
pub const MESSAGE_KINDS: usize = 10;

fn message_seed(kind: usize) -> Vec<u8> {
    let object = |label: &str, x: f64| DetectedObject {
        label: label.into(),
        confidence: 0.9,
        position: Point { x, y: 1.0, z: 0.5 },
        id: "a".into(),
    };
    let header = Header { frame_id: "map".into(), ..Header::default() };
    match kind {
        0 => cdr(&DetectedObjectArray { header, objects: vec![object("bed", 1.0), object("toilet", 4.0)] }),
        1 => cdr(&PoseStamped { header, ..PoseStamped::default() }),
        2 => cdr(&Odometry { header, ..Odometry::default() }),
        3 => cdr(&StringMsg { data: "sink".into() }),
        5 => {
            let hypothesis = |class_id: &str| ObjectHypothesisWithPose {
                hypothesis: ObjectHypothesis { class_id: class_id.into(), score: 0.8 },
                ..ObjectHypothesisWithPose::default()
            };
            let detection =
                Detection3D { header: header.clone(), results: vec![hypothesis("bed"), hypothesis("3")], ..Detection3D::default() };
            cdr(&Detection3DArray { header, detections: vec![detection] })
        }
        6 | 7 => {
            let child = if kind == 6 { "base_link" } else { "camera" };
            cdr(&TfMessage { transforms: vec![TransformStamped { header, child_frame_id: child.into(), ..TransformStamped::default() }] })
        }
        8 => cdr(&LabelInfo { header, class_map: vec![VisionClass { class_id: 3, class_name: "toilet".into() }], threshold: 0.5 }),
        9 => cdr(&FindObjectGoal { target: "sink".into(), max_steps: 10, time_allowance: DurationMsg { sec: 2, nanosec: 0 } }),
        _ => cdr(&OccupancyGridMsg {
            header,
            info: MapMetaData { resolution: 0.1, width: 4, height: 4, ..MapMetaData::default() },
            data: vec![0; 16],
        }),
    }
}

fn cdr<T: serde::Serialize>(message: &T) -> Vec<u8> {
    cdr_encoding::to_vec::<T, LittleEndian>(message).unwrap()
}

/// Decodes `payload` as ros2-client decodes it (CDR, little-endian) and hands what decodes to
/// the node's message logic; one node is kept across all executions, as a running node is.
fn feed_node(kind: usize, payload: &[u8]) {
    static CORE: LazyLock<Mutex<NodeCore>> = LazyLock::new(|| {
        let model = Model::load(&manifest("models/default_model.json")).unwrap();
        // no frame budget: executions come far faster than any publisher may send frames
        // poses from tf too, so that /tf's way to a pose is fuzzed as well as the topics'
        let params = NodeParams { model_path: "shipped".into(), max_frame_rate: 0.0, pose_type: "tf".into(), ..NodeParams::default() };
        let mut core = NodeCore::new(params, model).unwrap();
        core.on_target("sink", Instant::now());
        Mutex::new(core)
    });
    let mut core = CORE.lock().unwrap_or_else(|e| e.into_inner());
    let now = Instant::now();
    match kind {
        0 => {
            if let Ok((msg, _)) = cdr_encoding::from_bytes::<DetectedObjectArray, LittleEndian>(payload) {
                core.on_detections_from([0; 16], &msg, now);
            }
        }
        1 => {
            if let Ok((msg, _)) = cdr_encoding::from_bytes::<PoseStamped, LittleEndian>(payload) {
                core.on_pose(msg.header.stamp, &msg.pose, now);
            }
        }
        2 => {
            if let Ok((msg, _)) = cdr_encoding::from_bytes::<Odometry, LittleEndian>(payload) {
                core.on_pose(msg.header.stamp, &msg.pose.pose, now);
            }
        }
        3 => {
            if let Ok((msg, _)) = cdr_encoding::from_bytes::<StringMsg, LittleEndian>(payload) {
                core.on_target(&msg.data, now);
            }
        }
        5 => {
            if let Ok((msg, _)) = cdr_encoding::from_bytes::<Detection3DArray, LittleEndian>(payload) {
                core.on_vision_detections_from([0; 16], &msg, now);
            }
        }
        6 | 7 => {
            if let Ok((msg, _)) = cdr_encoding::from_bytes::<TfMessage, LittleEndian>(payload) {
                core.on_tf(&msg, kind == 7, now);
            }
        }
        8 => {
            if let Ok((msg, _)) = cdr_encoding::from_bytes::<LabelInfo, LittleEndian>(payload) {
                core.on_label_info(&msg);
            }
        }
        9 => {
            if let Ok((msg, _)) = cdr_encoding::from_bytes::<FindObjectGoal, LittleEndian>(payload) {
                let _ = core.on_find_object(&msg, now);
            }
        }
        _ => {
            if let Ok((msg, _)) = cdr_encoding::from_bytes::<OccupancyGridMsg, LittleEndian>(payload) {
                core.on_map(msg, now);
            }
        }
    }
    core.on_tick(now);
}
