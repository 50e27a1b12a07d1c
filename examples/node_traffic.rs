//! Drives srgnav_node for a while: a target, then pose and a 100-object detection message at a
//! fixed rate, on the ROS_DOMAIN_ID of the environment. Used by launch_scripts/bench_node.sh.
//!
//!     cargo run --release --example node_traffic -- SECONDS RATE_HZ

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::{Context, ContextOptions, MessageTypeName, Name, NodeName, NodeOptions, QosProfile};
use srgnav::ros::msgs::{DetectedObject, DetectedObjectArray, Header, Point, Pose, PoseStamped, StringMsg};
use std::time::{Duration, Instant};

const QOS: QosProfile = QosProfile::publisher_default()
    .reliability_reliable(WhenFull::DEFAULT)
    .durability(Durability::Volatile)
    .history(History::KeepLast { depth: 10 });

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let seconds: f64 = args.first().and_then(|a| a.parse().ok()).unwrap_or(60.0);
    let rate: f64 = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(10.0);
    let domain = std::env::var("ROS_DOMAIN_ID").ok().and_then(|d| d.parse().ok()).unwrap_or(0);
    let context = Context::with_options(ContextOptions::new().domain_id(domain)).expect("DDS context");
    let mut node = context.new_node(NodeName::new("/", "srgnav_traffic").unwrap(), NodeOptions::new()).expect("node");
    let spinner = node.spinner().unwrap();
    std::thread::spawn(move || futures::executor::block_on(spinner.spin()));
    let topic = |node: &mut ros2_client::Node, name: &str, package: &str, ty: &str| {
        node.create_topic(&Name::parse(name).unwrap(), MessageTypeName::new(package, ty), &QOS).unwrap()
    };
    let (t, p, d) = (
        topic(&mut node, "/target", "std_msgs", "String"),
        topic(&mut node, "/pose", "geometry_msgs", "PoseStamped"),
        topic(&mut node, "/detections", "srgnav_msgs", "DetectedObjectArray"),
    );
    let target = node.create_publisher::<StringMsg>(&t, Some(QOS)).unwrap();
    let pose = node.create_publisher::<PoseStamped>(&p, Some(QOS)).unwrap();
    let detections = node.create_publisher::<DetectedObjectArray>(&d, Some(QOS)).unwrap();
    futures::executor::block_on(async {
        for name in ["/target", "/pose", "/detections"] {
            node.wait_for_subscription(name).await;
        }
    });
    target.publish(StringMsg { data: "sink".into() }).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let labels = ["chair", "table", "bed", "sofa", "cabinet", "counter", "towel", "picture", "cushion", "tv_monitor"];
    let house: Vec<DetectedObject> = (0..300)
        .map(|_| DetectedObject {
            label: labels[rng.random_range(0..labels.len())].into(),
            confidence: 0.9,
            position: Point { x: rng.random_range(-15.0..15.0), y: rng.random_range(-15.0..15.0), z: 0.5 },
            id: String::new(),
        })
        .collect();
    let (started, period) = (Instant::now(), Duration::from_secs_f64(1.0 / rate));
    let mut sent = 0u64;
    while started.elapsed().as_secs_f64() < seconds {
        let header = Header { frame_id: "map".into(), ..Header::default() };
        pose.publish(PoseStamped { header: header.clone(), pose: Pose::default() }).unwrap();
        let objects = (0..100).map(|_| house[rng.random_range(0..house.len())].clone()).collect();
        detections.publish(DetectedObjectArray { header, objects }).unwrap();
        sent += 1;
        std::thread::sleep(period.saturating_sub(Duration::from_millis(1)));
    }
    println!("sent {sent} detection messages in {:.1} s", started.elapsed().as_secs_f64());
}
