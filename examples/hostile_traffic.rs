//! Hostile detection traffic for srgnav_node, beside its normal traffic (#13 item 2): publishes
//! on `/detections` at RATE Hz for SECONDS, on the ROS_DOMAIN_ID of the environment. Used by
//! launch_scripts/bench_hostile.sh, which measures the normal traffic's answers meanwhile.
//!
//!     cargo run --release --example hostile_traffic -- KIND SECONDS RATE_HZ
//!
//! KIND is one of:
//! - `flood`: well-formed 100-object frames (each one a decision for the node);
//! - `broken`: 100-object frames whose every object has NaN or an infinity in a float field;
//! - `at_limit`: frames of exactly max_detections_per_message (500) objects;
//! - `oversized`: frames of 200,000 objects (about 8 MB), 400 times the limit the node reads;
//! - `future`: frames stamped at the last second builtin_interfaces/Time holds (2038);
//! - `past`: frames stamped one second after the epoch (a clock reset, as simulated time has).

use ros2_client::qos::{Durability, History};
use ros2_client::{Context, ContextOptions, MessageTypeName, Name, NodeName, NodeOptions, QosProfile};
use srgnav::ros::msgs::{DetectedObject, DetectedObjectArray, Header, Point, Time};
use std::time::{Duration, Instant};

/// Best effort, as a sensor publishes: a reliable flood would be throttled by the node's reader.
const QOS: QosProfile =
    QosProfile::publisher_default().reliability_best_effort().durability(Durability::Volatile).history(History::KeepLast { depth: 1 });

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (Some(kind), Some(seconds), Some(rate)) =
        (args.first(), args.get(1).and_then(|a| a.parse::<f64>().ok()), args.get(2).and_then(|a| a.parse::<f64>().ok()))
    else {
        eprintln!("usage: hostile_traffic flood|broken|at_limit|oversized|future|past SECONDS RATE_HZ");
        std::process::exit(2);
    };
    let Some(frame) = frame_of(kind) else {
        eprintln!("hostile_traffic: unknown kind `{kind}`");
        std::process::exit(2);
    };
    let domain = std::env::var("ROS_DOMAIN_ID").ok().and_then(|d| d.parse().ok()).unwrap_or(0);
    let context = Context::with_options(ContextOptions::new().domain_id(domain)).expect("DDS context");
    let mut node = context.new_node(NodeName::new("/", "srgnav_hostile").unwrap(), NodeOptions::new()).expect("node");
    let spinner = node.spinner().unwrap();
    std::thread::spawn(move || futures::executor::block_on(spinner.spin()));
    let name = Name::parse("/detections").unwrap();
    let topic = node.create_topic(&name, MessageTypeName::new("srgnav_msgs", "DetectedObjectArray"), &QOS).unwrap();
    let detections = node.create_publisher::<DetectedObjectArray>(&topic, Some(QOS)).unwrap();
    futures::executor::block_on(node.wait_for_subscription("/detections"));
    let (started, period) = (Instant::now(), Duration::from_secs_f64(1.0 / rate));
    let (mut tries, mut sent, mut said) = (0u64, 0u64, 0u64);
    let report = |sent: u64| {
        let elapsed = started.elapsed().as_secs_f64();
        println!("{kind}: sent {sent} in {elapsed:.1} s ({:.0} Hz)", sent as f64 / elapsed);
    };
    while started.elapsed().as_secs_f64() < seconds {
        let mut message = frame.clone();
        if message.header.stamp == Time::default() {
            message.header.stamp = Time::now();
        }
        tries += 1;
        sent += u64::from(detections.publish(message).is_ok());
        // what it sent so far, every second: the bench stops it when it has measured
        if started.elapsed().as_secs() > said {
            said = started.elapsed().as_secs();
            report(sent);
        }
        std::thread::sleep(period.mul_f64(tries as f64).saturating_sub(started.elapsed()));
    }
    report(sent);
}

/// The frame `kind` sends; an unset stamp is replaced by the send time.
fn frame_of(kind: &str) -> Option<DetectedObjectArray> {
    let labels = ["chair", "table", "bed", "sofa", "cabinet", "counter", "towel", "picture", "cushion", "tv_monitor"];
    let object = |i: usize| DetectedObject {
        label: labels[i % labels.len()].into(),
        confidence: 0.9,
        position: Point { x: 20.0 + (i % 20) as f64, y: (i / 20 % 20) as f64, z: 0.5 },
        id: String::new(),
    };
    let objects = |n: usize| (0..n).map(object).collect::<Vec<_>>();
    let broken = |i: usize| {
        let mut o = object(i);
        match i % 4 {
            0 => o.position.x = f64::NAN,
            1 => o.position.y = f64::INFINITY,
            2 => o.position.z = f64::NEG_INFINITY,
            _ => o.confidence = f32::NAN,
        }
        o
    };
    let (objects, stamp) = match kind {
        "flood" => (objects(100), Time::default()),
        "broken" => ((0..100).map(broken).collect(), Time::default()),
        "at_limit" => (objects(500), Time::default()),
        "oversized" => (objects(200_000), Time::default()),
        "future" => (objects(100), Time { sec: i32::MAX, nanosec: 0 }),
        "past" => (objects(100), Time { sec: 1, nanosec: 0 }),
        _ => return None,
    };
    Some(DetectedObjectArray { header: Header { stamp, frame_id: "map".into() }, objects })
}
