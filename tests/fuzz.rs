//! Structure-aware fuzzing on the stable toolchain (#13 item 1): each target starts from a valid
//! input and applies random mutations (bytes flipped, inserted, deleted, duplicated; the input
//! cut short; a length field overwritten), then asserts the contract: no panic, and an error,
//! where there is one, that names the input. proptest shrinks any failure to a minimal input.
//!
//! The budget is `SRGNAV_FUZZ_CASES` executions per target (default 256, as in CI);
//! `bash launch_scripts/fuzz.sh` runs a longer budget in release and prints the figures.

use byteorder::LittleEndian;
use proptest::prelude::*;
use srgnav::evaluation::{SimParams, World, make_episodes, read_episodes, write_episodes};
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
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};
use std::sync::{LazyLock, Mutex};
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

/// [`HOUSE_FILE`] with a second panorama, for its connectivity file.
static TWO_PANORAMAS: LazyLock<String> =
    LazyLock::new(|| HOUSE_FILE.replacen("H - - 0 1 ", "H - - 0 2 ", 1) + "P  pano_b  1 0  0  3.0 2.0 1.5  0 0 0 0 0\n");
/// The Matterport3D Simulator's connectivity of the two panoramas: linked both ways.
const CONNECTIVITY: &str = r#"[{"image_id":"pano_a","pose":[1,0,0,1.0,0,1,0,2.0,0,0,1,1.5,0,0,0,1],"included":true,"visible":[false,true],"unobstructed":[false,true],"height":1.5},
{"image_id":"pano_b","pose":[1,0,0,3.0,0,1,0,2.0,0,0,1,1.5,0,0,0,1],"included":true,"visible":[true,false],"unobstructed":[true,false],"height":1.5}]"#;

/// 20 episodes of the house, as their file holds them.
static EPISODES: LazyLock<Vec<u8>> = LazyLock::new(|| {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("episodes.jsonl");
    write_episodes(&path, &make_episodes(&World::new(&HOUSE, SimParams::default()), 20, 1, None, |_| true)).unwrap();
    std::fs::read(&path).unwrap()
});

/// `srgnav sim-serve` on the house, one session for all executions: a fuzzed request must get
/// one answer line, and the session must go on.
struct SimServe {
    _dir: tempfile::TempDir,
    child: Child,
    input: ChildStdin,
    output: BufReader<ChildStdout>,
}

impl SimServe {
    fn start() -> Self {
        let dir = tempfile::tempdir().unwrap();
        let scene = dir.path().join("house.json");
        std::fs::write(&scene, HOUSE.to_json()).unwrap();
        let mut child = Command::new(env!("CARGO_BIN_EXE_srgnav"))
            .args(["sim-serve", "--scenes"])
            .arg(&scene)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .unwrap();
        let (input, output) = (child.stdin.take().unwrap(), BufReader::new(child.stdout.take().unwrap()));
        SimServe { _dir: dir, child, input, output }
    }

    /// Sends one line and returns its answer, parsed: `None` when the session ended.
    fn ask(&mut self, line: &[u8]) -> Option<serde_json::Value> {
        self.input.write_all(line).ok()?;
        self.input.write_all(b"\n").ok()?;
        self.input.flush().ok()?;
        let mut answer = String::new();
        self.output.read_line(&mut answer).ok().filter(|&n| n > 0)?;
        serde_json::from_str(&answer).ok()
    }
}

impl Drop for SimServe {
    fn drop(&mut self) {
        let _ = self.child.kill();
    }
}

/// The requests a session is fuzzed from: starts of the house's episodes and commands of every mode.
fn sim_requests() -> Vec<String> {
    let episodes = String::from_utf8_lossy(&EPISODES).lines().take(3).map(|e| format!(r#"{{"start":{e}}}"#)).collect::<Vec<_>>();
    let commands = ["exploring", "frontier", "approaching", "searching", "reached", "gave_up", "exhausted"]
        .iter()
        .map(|m| format!(r#"{{"command":{{"mode":"{m}","goal":[2.0,1.0,0.0],"look_around":false}}}}"#));
    episodes.into_iter().chain(commands).collect()
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn fuzz_connectivity_file(m in mutations()) {
        let (_dir, house) = written("two_panoramas.house", TWO_PANORAMAS.as_bytes());
        let (_d, connectivity) = written("fuzzed_connectivity.json", &mutate(CONNECTIVITY.as_bytes(), &m));
        if let Err(e) = import(&house, Some(&connectivity), &ImportOptions::default()) {
            names(&e, &connectivity)?;
        }
    }

    #[test]
    fn fuzz_episodes_file(m in mutations()) {
        let (_d, path) = written("fuzzed_episodes.jsonl", &mutate(&EPISODES, &m));
        if let Err(e) = read_episodes(&path) {
            names(&e, &path)?;
        }
    }

    /// The world's protocol: a fuzzed request line (a start or a command) is answered with a
    /// frame, an end or an error naming the line, and the session goes on. Every fourth case
    /// first sends a valid start, so that commands reach a running episode.
    #[test]
    fn fuzz_world_requests(which in 0..10usize, m in mutations(), restart in prop::bool::weighted(0.25)) {
        static SESSION: LazyLock<Mutex<SimServe>> = LazyLock::new(|| Mutex::new(SimServe::start()));
        let mut session = SESSION.lock().unwrap_or_else(|e| e.into_inner());
        let requests = sim_requests();
        if restart {
            let answer = session.ask(requests[0].as_bytes());
            prop_assert!(answer.as_ref().is_some_and(|a| a.get("frame").is_some()), "a valid start: {:?}", answer);
        }
        // one request a line: a mutation's line breaks would make it several
        let line: Vec<u8> = mutate(requests[which % requests.len()].as_bytes(), &m)
            .into_iter()
            .map(|b| if b == b'\n' || b == b'\r' { b' ' } else { b })
            .collect();
        let line = String::from_utf8_lossy(&line).into_owned();
        if line.trim().is_empty() {
            return Ok(()); // a blank line is skipped, unanswered, by design
        }
        let answer = session.ask(line.as_bytes());
        prop_assert!(answer.is_some(), "sim-serve ended or answered with something other than JSON, on {:?}", line);
        let answer = answer.unwrap();
        let kind = ["frame", "end", "error"].into_iter().find(|k| answer.get(k).is_some());
        prop_assert!(kind.is_some(), "an answer that is no frame, end or error: {}", answer);
        if let Some(error) = answer.get("error") {
            prop_assert!(error.as_str().is_some_and(|e| e.starts_with("line ")), "the error names the line: {}", error);
        }
    }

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
    let (_d, two) = written("two_panoramas.house", TWO_PANORAMAS.as_bytes());
    let (_d, connectivity) = written("seed_connectivity.json", CONNECTIVITY.as_bytes());
    let linked = import(&two, Some(&connectivity), &ImportOptions::default()).expect("the connectivity seed imports");
    assert_eq!(linked.scene.nav.waypoints.len(), 2);
    let (_d, episodes) = written("seed_episodes.jsonl", &EPISODES);
    assert_eq!(read_episodes(&episodes).unwrap().len(), 20);
    let mut session = SimServe::start();
    let requests = sim_requests();
    for request in &requests {
        // each command right after a start, so that it reaches a running episode
        let start = session.ask(requests[0].as_bytes()).expect("answered");
        assert!(start.get("frame").is_some(), "{start}");
        let answer = session.ask(request.as_bytes()).expect("answered");
        assert!(answer.get("frame").is_some() || answer.get("end").is_some(), "{request}: {answer}");
    }
    let (_d, trajectories) = written("seed.jsonl", &TRAJECTORIES);
    assert_eq!(read_jsonl(&trajectories).unwrap().len(), 20);
    let config = Path::new(env!("CARGO_MANIFEST_DIR")).join("config/srgnav.yaml");
    let args = RosArgs { params_files: vec![config], ..RosArgs::default() };
    assert!(resolve_params(&args, "srgnav", "/srgnav").is_ok());
}

/// Found by `fuzz_connectivity_file`: a connectivity file naming a panorama the house lacks was
/// refused naming the house's `P lines`, not the connectivity file and the entry at fault.
#[test]
fn found_by_fuzzing_an_unknown_panorama_is_refused_naming_the_connectivity_file_and_entry() {
    let (_dir, house) = written("two_panoramas.house", TWO_PANORAMAS.as_bytes());
    let (_d, connectivity) = written("renamed.json", CONNECTIVITY.replacen("pano_b", "qano_b", 1).as_bytes());
    let error = import(&house, Some(&connectivity), &ImportOptions::default()).expect_err("refused").to_string();
    assert!(error.contains("renamed.json: [1].image_id: panorama `qano_b` has no P line"), "{error}");
    assert!(error.contains("two_panoramas.house"), "and it names the house: {error}");
}
