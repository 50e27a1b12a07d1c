//! DDS Security (SROS2, #13 item 6) with two ros2-client participants: the node, built with
//! `--features sros2`, in a secured domain with a keystore from launch_scripts/make_keystore.sh,
//! and a secured peer playing the robot's stack. The Fast DDS inside the rclpy wheels is built
//! without security (its library has none of the builtin security plugins), so the peer is
//! ros2-client, not rclpy. Run with
//! `CARGO_TARGET_DIR=target/sros2 cargo test --release --no-default-features --features sros2 --test sros2`.
#![cfg(feature = "sros2")]

use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::{Context, ContextOptions, MessageTypeName, Name, Node, NodeName, NodeOptions, Publisher, QosProfile, Subscription};
use srgnav::ros::msgs::{DetectedObject, DetectedObjectArray, Header, Point, PoseStamped, RegionSubgoal, StringMsg};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const RELIABLE: QosProfile = QosProfile::publisher_default()
    .reliability_reliable(WhenFull::DEFAULT)
    .durability(Durability::Volatile)
    .history(History::KeepLast { depth: 10 });
const LATCHED_READER: QosProfile = QosProfile::subscription_default()
    .reliability_reliable(WhenFull::DEFAULT)
    .durability(Durability::TransientLocal)
    .history(History::KeepLast { depth: 50 });

fn keystore(dir: &Path) -> PathBuf {
    let keystore = dir.join("keystore");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("launch_scripts/make_keystore.sh");
    let made = Command::new("bash").arg(script).arg(&keystore).output().unwrap();
    assert!(made.status.success(), "make_keystore.sh: {}", String::from_utf8_lossy(&made.stderr));
    keystore
}

struct Secured(Child);

impl Drop for Secured {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// The node in the domain, secured with its enclave (Enforce: no running unsecured).
fn start_node(domain: u16, keystore: &Path, model: &Path) -> Secured {
    let child = Command::new(env!("CARGO_BIN_EXE_srgnav_node"))
        .args(["--ros-args", "-p", &format!("model_path:={}", model.display()), "-p", "policy:=paper", "--enclave", "/srgnav/srgnav_node"])
        .env("ROS_DOMAIN_ID", domain.to_string())
        .env("ROS_SECURITY_ENABLE", "true")
        .env("ROS_SECURITY_STRATEGY", "Enforce")
        .env("ROS_SECURITY_KEYSTORE", keystore)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    Secured(child)
}

/// A participant: secured with `enclave`'s files, or with none.
fn participant(domain: u16, keystore: &Path, enclave: Option<&str>, name: &str) -> Node {
    let mut options = ContextOptions::new().domain_id(domain);
    if let Some(enclave) = enclave {
        options = options.enable_security(keystore.join("enclaves").join(enclave.trim_start_matches('/')), String::new());
    }
    let context = Context::with_options(options).unwrap();
    let mut node = context.new_node(NodeName::new("/", name).unwrap(), NodeOptions::new()).unwrap();
    let spinner = node.spinner().unwrap();
    std::thread::spawn(move || futures::executor::block_on(spinner.spin()));
    node
}

fn publisher<T: serde::Serialize>(node: &mut Node, name: &str, package: &str, ty: &str) -> ros2_client::CreateResult<Publisher<T>> {
    let topic = node.create_topic(&Name::parse(name).unwrap(), MessageTypeName::new(package, ty), &RELIABLE)?;
    node.create_publisher(&topic, Some(RELIABLE))
}

fn subscription<T: 'static + serde::de::DeserializeOwned>(node: &mut Node, name: &str, package: &str, ty: &str) -> Subscription<T> {
    let topic = node.create_topic(&Name::parse(name).unwrap(), MessageTypeName::new(package, ty), &LATCHED_READER).unwrap();
    node.create_subscription(&topic, Some(LATCHED_READER)).unwrap()
}

fn frame(objects: &[(&str, f64, f64)]) -> DetectedObjectArray {
    DetectedObjectArray {
        header: Header { frame_id: "map".into(), ..Header::default() },
        objects: objects
            .iter()
            .map(|&(l, x, y)| DetectedObject { label: l.into(), confidence: 0.9, position: Point { x, y, z: 0.5 }, id: String::new() })
            .collect(),
    }
}

fn here() -> PoseStamped {
    PoseStamped { header: Header { frame_id: "map".into(), ..Header::default() }, ..PoseStamped::default() }
}

fn statuses(sub: &Subscription<StringMsg>, into: &mut Vec<String>) {
    while let Ok(Some((s, _))) = sub.take() {
        into.push(s.data);
    }
}

#[test]
fn the_secured_node_and_a_secured_peer_interoperate_and_a_participant_without_rights_delivers_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let keystore = keystore(dir.path());
    let model = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/default_model.json");
    // below 100: the ports of higher domains fall in Linux's ephemeral range
    let domain = (std::process::id() % 10) as u16 + 85;
    let mut node = start_node(domain, &keystore, &model);

    // the robot's stack, with the world's credentials: gives the target, feeds poses and detections
    let mut world = participant(domain, &keystore, Some("/srgnav/world"), "world");
    let target = publisher::<StringMsg>(&mut world, "/target", "std_msgs", "String").unwrap();
    let pose = publisher::<PoseStamped>(&mut world, "/pose", "geometry_msgs", "PoseStamped").unwrap();
    let detections = publisher::<DetectedObjectArray>(&mut world, "/detections", "srgnav_msgs", "DetectedObjectArray").unwrap();
    let subgoals = subscription::<RegionSubgoal>(&mut world, "/srgnav/subgoal", "srgnav_msgs", "RegionSubgoal");
    let status = subscription::<StringMsg>(&mut world, "/srgnav/status", "std_msgs", "String");
    let kitchen = frame(&[("counter", 6.0, 0.0), ("appliances", 6.5, 0.5), ("cabinet", 6.2, -0.4)]);
    let started = Instant::now();
    let mut exploring = None;
    while exploring.is_none() && started.elapsed() < Duration::from_secs(60) {
        assert!(node.0.try_wait().unwrap().is_none(), "the secured node is running");
        target.publish(StringMsg { data: "sink".into() }).unwrap();
        pose.publish(here()).unwrap();
        detections.publish(kitchen.clone()).unwrap();
        std::thread::sleep(Duration::from_millis(100));
        while let Ok(Some((s, _))) = subgoals.take() {
            if s.mode == RegionSubgoal::EXPLORING && s.target == "sink" {
                exploring = Some(s);
            }
        }
    }
    let exploring = exploring.expect("over the secured domain, the node decided on the world's frames");
    assert!(!exploring.candidates.is_empty());

    // a participant with no credentials, and one whose permissions only let it watch
    let mut intruder = participant(domain, &keystore, None, "intruder");
    let rogue_target = publisher::<StringMsg>(&mut intruder, "/target", "std_msgs", "String").unwrap();
    let rogue_detections = publisher::<DetectedObjectArray>(&mut intruder, "/detections", "srgnav_msgs", "DetectedObjectArray").unwrap();
    let mut observer = participant(domain, &keystore, Some("/srgnav/observer"), "observer");
    let watched = subscription::<StringMsg>(&mut observer, "/srgnav/status", "std_msgs", "String");
    // its permissions give it no writer on target: RustDDS refuses to make one
    let observer_target = publisher::<StringMsg>(&mut observer, "/target", "std_msgs", "String");
    assert!(
        matches!(&observer_target, Err(e) if format!("{e:?}").contains("not allowed by security")),
        "the observer may not write a target"
    );
    // for 8 s the intruder says "find a bed" and shows a sink within reach (which would end the
    // episode as reached), while the world goes on feeding its frames without a target
    let (mut heard, mut observed) = (Vec::new(), Vec::new());
    let window = Instant::now();
    while window.elapsed() < Duration::from_secs(8) {
        rogue_target.publish(StringMsg { data: "bed".into() }).unwrap();
        rogue_detections.publish(frame(&[("sink", 0.3, 0.0)])).unwrap();
        pose.publish(here()).unwrap();
        detections.publish(kitchen.clone()).unwrap();
        std::thread::sleep(Duration::from_millis(100));
        statuses(&status, &mut heard);
        statuses(&watched, &mut observed);
    }
    let got_through = |s: &String| s.contains("find a bed") || s.contains("searching for a bed") || s.starts_with("reached");
    assert!(!heard.iter().any(got_through), "a participant without rights got through: {heard:?}");
    assert!(!observed.is_empty(), "the observer's credentials let it watch the node's status");
    // the same target from the world is heard at once: the check above could have seen it
    let asked = Instant::now();
    while !heard.iter().any(|s| s == "searching for a bed") && asked.elapsed() < Duration::from_secs(20) {
        target.publish(StringMsg { data: "bed".into() }).unwrap();
        std::thread::sleep(Duration::from_millis(100));
        statuses(&status, &mut heard);
    }
    assert!(heard.iter().any(|s| s == "searching for a bed"), "the world, which may, changes the target: {heard:?}");
    assert!(node.0.try_wait().unwrap().is_none(), "the node is still running");
    // the node's log names its enclave
    let _ = Command::new("kill").args(["-TERM", &node.0.id().to_string()]).status();
    let output = std::mem::replace(&mut node.0, Command::new("true").spawn().unwrap()).wait_with_output().unwrap();
    let log = String::from_utf8_lossy(&output.stderr);
    assert!(log.contains("DDS security on, enclave") && log.contains("srgnav_node"), "{log}");
}
