//! The node's processing time per detection message of 100 objects (parse to outputs, no DDS):
//! aim under 200 µs. Resident memory after a 60 s run: `bash launch_scripts/bench_node.sh`.

use criterion::{Criterion, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use srgnav::model::Model;
use srgnav::ros::core::NodeCore;
use srgnav::ros::msgs::{DetectedObject, DetectedObjectArray, Header, Point, Pose, Time};
use srgnav::ros::params::NodeParams;
use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

fn frame(rng: &mut ChaCha8Rng, labels: &[String]) -> DetectedObjectArray {
    DetectedObjectArray {
        header: Header { frame_id: "map".into(), ..Header::default() },
        objects: (0..100)
            .map(|_| DetectedObject {
                label: labels[rng.random_range(0..labels.len())].clone(),
                confidence: 0.9,
                position: Point { x: rng.random_range(-15.0..15.0), y: rng.random_range(-15.0..15.0), z: 0.5 },
                id: String::new(),
            })
            .collect(),
    }
}

fn node(c: &mut Criterion) {
    let model = Model::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("models/default_model.json")).expect("the shipped model");
    let labels: Vec<String> = model.object_labels.iter().filter(|l| l.as_str() != "sink").cloned().collect();
    let mut core =
        NodeCore::new(NodeParams { model_path: "shipped".into(), max_steps: i64::from(u32::MAX), ..NodeParams::default() }, model).unwrap();
    let now = Instant::now();
    core.on_target("sink", now);
    core.on_pose(Time::default(), &Pose::default(), now);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    // steady state: a house of 300 objects, each message 100 of them again with 5 cm of noise
    let house = frame(&mut rng, &labels);
    let house: Vec<DetectedObject> = (0..3).flat_map(|_| frame(&mut rng, &labels).objects).chain(house.objects).take(300).collect();
    let revisits: Vec<DetectedObjectArray> = (0..64)
        .map(|_| {
            let mut f = DetectedObjectArray { header: Header { frame_id: "map".into(), ..Header::default() }, objects: Vec::new() };
            for _ in 0..100 {
                let mut o = house[rng.random_range(0..house.len())].clone();
                o.position.x += rng.random_range(-0.05..0.05);
                o.position.y += rng.random_range(-0.05..0.05);
                f.objects.push(o);
            }
            f
        })
        .collect();
    let mut i = 0;
    c.bench_function("node_detection_message/100_objects_revisited", |b| {
        b.iter(|| {
            i = (i + 1) % revisits.len();
            core.on_detections(black_box(&revisits[i]), now)
        })
    });
    // worst case: every object new, memory at its capacity
    let floods: Vec<DetectedObjectArray> = (0..64).map(|_| frame(&mut rng, &labels)).collect();
    c.bench_function("node_detection_message/100_objects_all_new", |b| {
        b.iter(|| {
            i = (i + 1) % floods.len();
            core.on_detections(black_box(&floods[i]), now)
        })
    });
}

criterion_group!(benches, node);
criterion_main!(benches);
