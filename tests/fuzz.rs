//! Structure-aware fuzzing on the stable toolchain (#13 item 1): each target starts from a valid
//! input and applies random mutations (bytes flipped, inserted, deleted, duplicated; the input
//! cut short; a length field overwritten), then checks the contract of `fuzz_targets`: no panic,
//! and an error, where there is one, that names the input. proptest shrinks any failure to a
//! minimal input. The same targets run coverage-guided under AFL++ (`examples/afl_fuzz.rs`).
//!
//! The budget is `SRGNAV_FUZZ_CASES` executions per target (default 256, as in CI);
//! `bash launch_scripts/fuzz.sh` runs a longer budget and prints the figures.

mod fuzz_targets;

use fuzz_targets::{CONNECTIVITY, EPISODES, HOUSE, MESSAGE_KINDS, TWO_PANORAMAS, Target, model_file_around, written};
use proptest::prelude::*;
use srgnav::evaluation::read_episodes;
use srgnav::model::Model;
use srgnav::ros::params::{RosArgs, parse_ros_args, resolve_params};
use srgnav::scene::Scene;
use srgnav::scene::mp3d::{ImportOptions, import};
use srgnav::trajectory::read_jsonl;
use std::io::{BufRead, BufReader, Write};
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};
use std::sync::{LazyLock, Mutex};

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

/// Mutates the target's seed (the `which`th, for targets with several) and checks the result.
fn fuzz(target: Target, which: usize, m: &[Mutation]) -> Result<(), TestCaseError> {
    let seeds = target.seeds();
    let seed = &seeds[which % seeds.len()];
    let outcome = target.check(&mutate(seed, m));
    prop_assert!(outcome.is_ok(), "{}: {}", target.name(), outcome.unwrap_err());
    Ok(())
}

/// `srgnav sim-serve` on the house, one session for all executions: a fuzzed request must get
/// one answer line, and the session must go on. Answers are read on a thread of their own, so
/// that a session that hangs fails the test instead of hanging it.
struct SimServe {
    _dir: tempfile::TempDir,
    child: Child,
    input: ChildStdin,
    answers: std::sync::mpsc::Receiver<String>,
}

/// Longer than any one request takes (a start plans an episode in a small house).
const ANSWER_WITHIN: std::time::Duration = std::time::Duration::from_secs(20);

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
        let (input, output): (ChildStdin, ChildStdout) = (child.stdin.take().unwrap(), child.stdout.take().unwrap());
        let (send, answers) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(output).lines().map_while(Result::ok) {
                if send.send(line).is_err() {
                    break;
                }
            }
        });
        SimServe { _dir: dir, child, input, answers }
    }

    /// Sends one line and returns its answer, parsed: `None` when the session ended, hung or
    /// answered with something other than JSON.
    fn ask(&mut self, line: &[u8]) -> Option<serde_json::Value> {
        self.input.write_all(line).ok()?;
        self.input.write_all(b"\n").ok()?;
        self.input.flush().ok()?;
        let answer = self.answers.recv_timeout(ANSWER_WITHIN).ok()?;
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
    fn fuzz_scene_file(m in mutations()) {
        fuzz(Target::Scene, 0, &m)?;
    }

    #[test]
    fn fuzz_house_file(m in mutations()) {
        fuzz(Target::House, 0, &m)?;
    }

    #[test]
    fn fuzz_connectivity_file(m in mutations()) {
        fuzz(Target::Connectivity, 0, &m)?;
    }

    /// Half the cases mutate the whole file (header, checksum), half the body only, with the
    /// checksum recomputed.
    #[test]
    fn fuzz_model_file(m in mutations(), body_only in any::<bool>()) {
        fuzz(if body_only { Target::ModelBody } else { Target::Model }, 0, &m)?;
    }

    #[test]
    fn fuzz_trajectories_file(m in mutations()) {
        fuzz(Target::Trajectories, 0, &m)?;
    }

    #[test]
    fn fuzz_episodes_file(m in mutations()) {
        fuzz(Target::Episodes, 0, &m)?;
    }

    #[test]
    fn fuzz_params_file(m in mutations()) {
        fuzz(Target::Params, 0, &m)?;
    }

    /// Mostly after `--ros-args`, where the interesting parsing is; an error quotes what it refuses.
    #[test]
    fn fuzz_ros_args(ros in prop::bool::weighted(0.9), tokens in prop::collection::vec(prop_oneof![
        Just("--ros-args".to_string()), Just("--".to_string()), Just("-p".to_string()), Just("-r".to_string()),
        Just("--params-file".to_string()), Just("--enclave".to_string()), Just("k:=5".to_string()),
        Just("__ns:=/robot".to_string()), Just(":=".to_string()), Just("a:=b:=c".to_string()), "\\PC{0,12}",
    ], 0..10)) {
        let args: Vec<String> = ros.then(|| "--ros-args".to_string()).into_iter().chain(tokens).collect();
        let outcome = Target::RosArgs.check(args.join("\0").as_bytes());
        prop_assert!(outcome.is_ok(), "{}", outcome.unwrap_err());
    }

    /// Raw CDR payloads of every type the node subscribes to, decoded as ros2-client decodes
    /// them, and what decodes handed to the node's message logic.
    #[test]
    fn fuzz_node_messages(kind in 0..MESSAGE_KINDS, m in mutations()) {
        // the kind byte stays: the mutations go to the payload
        let seed = &Target::NodeMessage.seeds()[kind];
        let mut input = vec![seed[0]];
        input.extend(mutate(&seed[1..], &m));
        let outcome = Target::NodeMessage.check(&input);
        prop_assert!(outcome.is_ok(), "{}", outcome.unwrap_err());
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
        prop_assert!(answer.is_some(), "sim-serve ended, hung or answered with something other than JSON, on {:?}", line);
        let answer = answer.unwrap();
        let kind = ["frame", "end", "error"].into_iter().find(|k| answer.get(k).is_some());
        prop_assert!(kind.is_some(), "an answer that is no frame, end or error: {}", answer);
        if let Some(error) = answer.get("error") {
            prop_assert!(error.as_str().is_some_and(|e| e.starts_with("line ")), "the error names the line: {}", error);
        }
    }
}

/// Every seed is valid, so that the mutations start from inputs the loaders accept.
#[test]
fn every_seed_is_valid() {
    let accepted = |name: &str, bytes: &[u8], load: &dyn Fn(&std::path::Path) -> bool| {
        let (_dir, path) = written(name, bytes);
        assert!(load(&path), "the seed {name} is refused");
    };
    let seed = |target: Target| target.seeds().remove(0);
    assert!(Scene::from_json(&HOUSE.to_json(), std::path::Path::new("seed.json")).is_ok());
    accepted("seed.house", &seed(Target::House), &|p| import(p, None, &ImportOptions::default()).is_ok());
    accepted("seed_model.json", &seed(Target::Model), &|p| Model::load(p).is_ok());
    let body = String::from_utf8(seed(Target::ModelBody)).unwrap();
    accepted("seed_body.json", model_file_around(&body).as_bytes(), &|p| Model::load(p).is_ok());
    let (_d, two) = written("two_panoramas.house", TWO_PANORAMAS.as_bytes());
    let (_d, connectivity) = written("seed_connectivity.json", &seed(Target::Connectivity));
    let linked = import(&two, Some(&connectivity), &ImportOptions::default()).expect("the connectivity seed imports");
    assert_eq!(linked.scene.nav.waypoints.len(), 2);
    accepted("seed_episodes.jsonl", &seed(Target::Episodes), &|p| read_episodes(p).is_ok_and(|e| e.len() == 20));
    accepted("seed.jsonl", &seed(Target::Trajectories), &|p| read_jsonl(p).is_ok_and(|t| t.len() == 20));
    accepted("seed_params.yaml", &seed(Target::Params), &|p| {
        resolve_params(&RosArgs::with_params(&[p.to_path_buf()], &[]), "/srgnav").is_ok()
    });
    let args: Vec<String> = String::from_utf8(seed(Target::RosArgs)).unwrap().split('\0').map(str::to_owned).collect();
    assert!(parse_ros_args(&args).is_ok_and(|a| a.enclave.as_deref() == Some("/srgnav/n")));
    assert_eq!(Target::NodeMessage.seeds().len(), MESSAGE_KINDS);
    let mut session = SimServe::start();
    let requests = sim_requests();
    for request in &requests {
        // each command right after a start, so that it reaches a running episode
        let start = session.ask(requests[0].as_bytes()).expect("answered");
        assert!(start.get("frame").is_some(), "{start}");
        let answer = session.ask(request.as_bytes()).expect("answered");
        assert!(answer.get("frame").is_some() || answer.get("end").is_some(), "{request}: {answer}");
    }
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

/// Found in review, not by fuzzing, though one byte of `fuzz_connectivity_file`'s seed makes it
/// (`pano_b` to `pano_a`): a panorama listed twice was refused by the scene's own check, naming
/// the house.
#[test]
fn a_panorama_listed_twice_is_refused_naming_the_connectivity_file() {
    let (_dir, house) = written("two_panoramas.house", TWO_PANORAMAS.as_bytes());
    let (_d, connectivity) = written("twice.json", CONNECTIVITY.replacen("pano_b", "pano_a", 1).as_bytes());
    let error = import(&house, Some(&connectivity), &ImportOptions::default()).expect_err("refused").to_string();
    assert!(error.contains("twice.json: [1].image_id: panorama `pano_a` is listed twice"), "{error}");
}
