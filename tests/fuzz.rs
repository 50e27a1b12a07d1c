//! Structure-aware fuzzing on the stable toolchain (#13 item 1): each target starts from a valid
//! input and applies random mutations (bytes flipped, inserted, deleted, duplicated; the input
//! cut short; a length field overwritten), then asserts the contract: no panic, and an error,
//! where there is one, that names the input. proptest shrinks any failure to a minimal input.
//!
//! The budget is `SRGNAV_FUZZ_CASES` executions per target (default 256, as in CI);
//! `bash launch_scripts/fuzz.sh` runs a longer budget in release and prints the figures.

use byteorder::LittleEndian;
use proptest::prelude::*;
use srgnav::model::Model;
use srgnav::ros::core::NodeCore;
use srgnav::ros::msgs::{
    DetectedObject, DetectedObjectArray, Header, MapMetaData, OccupancyGridMsg, Odometry, Point, PoseStamped, StringMsg,
};
use srgnav::ros::params::{NodeParams, RosArgs, SettingsError, parse_ros_args, resolve_params};
use srgnav::scene::Scene;
use srgnav::scene::generator::{HousePriors, LayoutKind, generate_house};
use srgnav::scene::mp3d::{ImportOptions, import};
use srgnav::trajectory::{TrajectoryOptions, read_jsonl, valid_trajectories, write_jsonl};
use std::path::{Path, PathBuf};
use std::sync::LazyLock;
use std::time::Instant;

fn cases() -> u32 {
    match std::env::var("SRGNAV_FUZZ_CASES") {
        Ok(v) => v.parse().unwrap_or_else(|_| panic!("SRGNAV_FUZZ_CASES must be a whole number up to {}, got `{v}`", u32::MAX)),
        Err(_) => 256,
    }
}

fn config() -> ProptestConfig {
    ProptestConfig { cases: cases(), failure_persistence: None, ..ProptestConfig::default() }
}

/// One mutation, its positions taken modulo the input's length.
#[derive(Clone, Debug)]
enum Mutation {
    Flip(usize, u8),
    Insert(usize, Vec<u8>),
    Delete(usize, usize),
    Duplicate(usize, usize),
    CutAt(usize),
    /// A 32-bit field set to a large value: CDR sequence lengths, counts in headers.
    Length(usize, u32),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        4 => (any::<usize>(), any::<u8>()).prop_map(|(at, b)| Mutation::Flip(at, b)),
        2 => (any::<usize>(), prop::collection::vec(any::<u8>(), 1..16)).prop_map(|(at, b)| Mutation::Insert(at, b)),
        2 => (any::<usize>(), 1..64usize).prop_map(|(at, n)| Mutation::Delete(at, n)),
        1 => (any::<usize>(), 1..256usize).prop_map(|(at, n)| Mutation::Duplicate(at, n)),
        1 => any::<usize>().prop_map(Mutation::CutAt),
        2 => (any::<usize>(), prop_oneof![Just(u32::MAX), Just(0x7fff_ffff), Just(1 << 20), any::<u32>()])
            .prop_map(|(at, v)| Mutation::Length(at, v)),
    ]
}

fn mutate(seed: &[u8], mutations: &[Mutation]) -> Vec<u8> {
    let mut bytes = seed.to_vec();
    for m in mutations {
        let n = bytes.len().max(1);
        match m {
            Mutation::Flip(at, b) => {
                if let Some(x) = bytes.get_mut(at % n) {
                    *x ^= b | 1;
                }
            }
            Mutation::Insert(at, b) => {
                let at = at % (bytes.len() + 1);
                bytes.splice(at..at, b.iter().copied());
            }
            Mutation::Delete(at, len) => {
                let at = at % n;
                let end = (at + len).min(bytes.len());
                bytes.drain(at.min(end)..end);
            }
            Mutation::Duplicate(at, len) => {
                let at = at % n;
                let end = (at + len).min(bytes.len());
                let chunk: Vec<u8> = bytes.get(at..end).unwrap_or_default().to_vec();
                bytes.splice(end..end, chunk);
            }
            Mutation::CutAt(at) => bytes.truncate(at % n),
            Mutation::Length(at, v) => {
                let at = (at % n) & !3; // CDR aligns 32-bit fields to 4
                if at + 4 <= bytes.len() {
                    bytes[at..at + 4].copy_from_slice(&v.to_le_bytes());
                }
            }
        }
    }
    bytes
}

fn mutations() -> impl Strategy<Value = Vec<Mutation>> {
    prop::collection::vec(mutation(), 1..6)
}

/// Writes `bytes` to a file named `name` in a fresh directory, for the loaders that read paths.
/// As text: the loaders read UTF-8, and raw bytes would mostly be refused before any parser ran.
fn written(name: &str, bytes: &[u8]) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    std::fs::write(&path, String::from_utf8_lossy(bytes).as_bytes()).unwrap();
    (dir, path)
}

/// The shipped model's file split into its header fields and the exact text of its body.
static MODEL_PARTS: LazyLock<(String, u32, String)> = LazyLock::new(|| {
    #[derive(serde::Deserialize)]
    struct File {
        format: String,
        version: u32,
        model: Box<serde_json::value::RawValue>,
    }
    let file: File = serde_json::from_slice(&MODEL).unwrap();
    (file.format, file.version, file.model.get().to_owned())
});

/// A model file around `body`, with the checksum recomputed: so that a mutated body reaches the
/// schema and the consistency checks, not only the checksum.
fn model_file_around(body: &str) -> String {
    use sha2::Digest;
    let (format, version, _) = &*MODEL_PARTS;
    let digest: String = sha2::Sha256::digest(body.as_bytes()).iter().map(|b| format!("{b:02x}")).collect();
    format!(r#"{{"format":"{format}","version":{version},"sha256":"{digest}","model":{body}}}"#)
}

/// The error names the file it is about.
fn names(error: &impl std::fmt::Display, path: &Path) -> Result<(), TestCaseError> {
    let text = error.to_string();
    let name = path.file_name().unwrap().to_string_lossy();
    prop_assert!(text.contains(name.as_ref()), "the error does not name {}: {}", name, text);
    Ok(())
}

static HOUSE: LazyLock<Scene> = LazyLock::new(|| generate_house(&HousePriors::builtin(), 7, (6, 8), LayoutKind::Home).unwrap());
/// 20 valid trajectories of the house, as their file holds them.
static TRAJECTORIES: LazyLock<Vec<u8>> = LazyLock::new(|| {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("valid.jsonl");
    write_jsonl(&path, &valid_trajectories(&HOUSE, &TrajectoryOptions::default())[..20]).unwrap();
    std::fs::read(&path).unwrap()
});
static MODEL: LazyLock<Vec<u8>> =
    LazyLock::new(|| std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("models/default_model.json")).unwrap());

/// A small Matterport3D `.house` file: a header, a region, a portal, a panorama and an object.
const HOUSE_FILE: &str = "ASCII 1.1\n\
H - - 0 1 0 0 0 1 0 1 1 0  0 0 0 0 0  0 0 0 1 1 1  0 0 0 0 0\n\
R  0 0  0 0  k  1 2 3 4 5 6 7 8 9 1 0 0 0 0\n\
P  0  0 0  door  0 0 0  1 1 2  0 0 0 0\n\
P  pano_a  0 0  0  1.0 2.0 1.5  0 0 0 0 0\n\
O  0 0 -1  1 2 3  1 0 0  0 1 0  0.5 0.5 0.5  -1 0 0 0 0 0 0 0\n";

proptest! {
    #![proptest_config(config())]

    #[test]
    fn fuzz_scene_file(m in mutations()) {
        let text = mutate(HOUSE.to_json().as_bytes(), &m);
        let path = Path::new("fuzzed_scene.json");
        if let Err(e) = Scene::from_json(&String::from_utf8_lossy(&text), path) {
            names(&e, path)?;
        }
    }

    #[test]
    fn fuzz_house_file(m in mutations()) {
        let (_dir, path) = written("fuzzed.house", &mutate(HOUSE_FILE.as_bytes(), &m));
        if let Err(e) = import(&path, None, &ImportOptions::default()) {
            names(&e, &path)?;
        }
    }

    /// Half the cases mutate the whole file (header, checksum), half the body only, with the
    /// checksum recomputed.
    #[test]
    fn fuzz_model_file(m in mutations(), body_only in any::<bool>()) {
        let bytes = if body_only {
            model_file_around(&String::from_utf8_lossy(&mutate(MODEL_PARTS.2.as_bytes(), &m))).into_bytes()
        } else {
            mutate(&MODEL, &m)
        };
        let (_dir, path) = written("fuzzed_model.json", &bytes);
        if let Err(e) = Model::load(&path) {
            names(&e, &path)?;
        }
    }

    #[test]
    fn fuzz_trajectories_file(m in mutations()) {
        let (_d, path) = written("fuzzed_trajectories.jsonl", &mutate(&TRAJECTORIES, &m));
        if let Err(e) = read_jsonl(&path) {
            names(&e, &path)?;
        }
    }

    #[test]
    fn fuzz_params_file(m in mutations()) {
        let config = std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("config/srgnav.yaml")).unwrap();
        let (_dir, path) = written("fuzzed_params.yaml", &mutate(&config, &m));
        let args = RosArgs { params_files: vec![path.clone()], ..RosArgs::default() };
        // an error names the file, or the parameter at fault
        match resolve_params(&args, "srgnav", "/srgnav") {
            Err(SettingsError::File { path: named, .. }) => prop_assert_eq!(named, path),
            Err(SettingsError::Parameter { name, .. }) => prop_assert!(!name.is_empty()),
            Err(SettingsError::Argument(text)) => prop_assert!(text.starts_with("parameters: "), "{}", text),
            Ok(_) => {}
        }
    }

    /// Mostly after `--ros-args`, where the interesting parsing is; an error quotes what it refuses.
    #[test]
    fn fuzz_ros_args(ros in prop::bool::weighted(0.9), tokens in prop::collection::vec(prop_oneof![
        Just("--ros-args".to_string()), Just("--".to_string()), Just("-p".to_string()), Just("-r".to_string()),
        Just("--params-file".to_string()), Just("k:=5".to_string()), Just("__ns:=/robot".to_string()),
        Just(":=".to_string()), Just("a:=b:=c".to_string()), "\\PC{0,12}",
    ], 0..10)) {
        let args: Vec<String> = ros.then(|| "--ros-args".to_string()).into_iter().chain(tokens).collect();
        if let Err(e) = parse_ros_args(&args) {
            prop_assert!(e.to_string().contains('`'), "{}", e);
        }
    }

    /// Raw CDR payloads of every type the node subscribes to, decoded as ros2-client decodes
    /// them, and what decodes handed to the node's message logic.
    #[test]
    fn fuzz_node_messages(kind in 0..5usize, m in mutations()) {
        static CORE: LazyLock<std::sync::Mutex<NodeCore>> = LazyLock::new(|| {
            let model = Model::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("models/default_model.json")).unwrap();
            let params = NodeParams { model_path: "shipped".into(), ..NodeParams::default() };
            let mut core = NodeCore::new(params, model).unwrap();
            core.on_target("sink", Instant::now());
            std::sync::Mutex::new(core)
        });
        let mut core = CORE.lock().unwrap_or_else(|e| e.into_inner());
        let now = Instant::now();
        let object = |label: &str, x: f64| DetectedObject { label: label.into(), confidence: 0.9, position: Point { x, y: 1.0, z: 0.5 }, id: "a".into() };
        let header = Header { frame_id: "map".into(), ..Header::default() };
        let seed = match kind {
            0 => cdr(&DetectedObjectArray { header, objects: vec![object("bed", 1.0), object("toilet", 4.0)] }),
            1 => cdr(&PoseStamped { header, ..PoseStamped::default() }),
            2 => cdr(&Odometry { header, ..Odometry::default() }),
            3 => cdr(&StringMsg { data: "sink".into() }),
            _ => cdr(&OccupancyGridMsg { header, info: MapMetaData { resolution: 0.1, width: 4, height: 4, ..MapMetaData::default() }, data: vec![0; 16] }),
        };
        let bytes = mutate(&seed, &m);
        match kind {
            0 => if let Ok((msg, _)) = cdr_encoding::from_bytes::<DetectedObjectArray, LittleEndian>(&bytes) {
                core.on_detections(&msg, now);
            },
            1 => if let Ok((msg, _)) = cdr_encoding::from_bytes::<PoseStamped, LittleEndian>(&bytes) {
                core.on_pose(msg.header.stamp, &msg.pose, now);
            },
            2 => if let Ok((msg, _)) = cdr_encoding::from_bytes::<Odometry, LittleEndian>(&bytes) {
                core.on_pose(msg.header.stamp, &msg.pose.pose, now);
            },
            3 => if let Ok((msg, _)) = cdr_encoding::from_bytes::<StringMsg, LittleEndian>(&bytes) {
                core.on_target(&msg.data, now);
            },
            _ => if let Ok((msg, _)) = cdr_encoding::from_bytes::<OccupancyGridMsg, LittleEndian>(&bytes) {
                core.on_map(msg, now);
            },
        }
        core.on_tick(now);
    }
}

fn cdr<T: serde::Serialize>(message: &T) -> Vec<u8> {
    cdr_encoding::to_vec::<T, LittleEndian>(message).unwrap()
}

/// Every seed is valid, so that the mutations start from inputs the loaders accept.
#[test]
fn every_seed_is_valid() {
    assert!(Scene::from_json(&HOUSE.to_json(), Path::new("seed.json")).is_ok());
    let (_d, house) = written("seed.house", HOUSE_FILE.as_bytes());
    assert!(import(&house, None, &ImportOptions::default()).is_ok());
    let (_d, model) = written("seed_model.json", model_file_around(&MODEL_PARTS.2).as_bytes());
    assert!(Model::load(&model).is_ok(), "the model rebuilt around its own body loads");
    let (_d, trajectories) = written("seed.jsonl", &TRAJECTORIES);
    assert_eq!(read_jsonl(&trajectories).unwrap().len(), 20);
    let config = Path::new(env!("CARGO_MANIFEST_DIR")).join("config/srgnav.yaml");
    let args = RosArgs { params_files: vec![config], ..RosArgs::default() };
    assert!(resolve_params(&args, "srgnav", "/srgnav").is_ok());
}
