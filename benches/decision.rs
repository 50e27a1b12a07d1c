//! The online decision: Algorithm 1 on frames of 10, 100 and 1,000 detections, and ranking;
//! a frame of 100,000 at one point against 100,000 spread; and one new object in a memory of
//! 1,000 and of 10,000, kept up to date (decision::live) and estimated from scratch.
//! Aims (#14): 100 objects at most 20 µs; 1,000 within 12x of 100; one new object with 10,000
//! in memory within 10x of the same with 1,000; one point no dearer than spread.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use srgnav::decision::nearest_neighbours;
use srgnav::decision::{Change, Detection, EstimatorParams, ObjectId, Ranker, RegionEstimator, RoomEstimator, RoomParams};
use srgnav::navigator::RegionLabeler;
use srgnav::scene::generator::{HousePriors, LayoutKind, generate_corpus};
use srgnav::srg::Srg;
use std::collections::HashMap;
use std::hint::black_box;

/// SRG from 40 generated houses; frames drawn from a held-out house's objects, jittered.
fn setup() -> (RegionEstimator, Ranker, Vec<Detection>) {
    let priors = HousePriors::builtin();
    let houses = generate_corpus(&priors, 1, 40, (6, 14), LayoutKind::Hub).unwrap();
    let srg = Srg::from_scenes(&houses);
    let estimator = RegionEstimator::new(&srg, EstimatorParams::default()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let embedding = |rng: &mut ChaCha8Rng| (0..128).map(|_| rng.random_range(-1.0f32..1.0)).collect::<Vec<f32>>();
    let regions = estimator.region_labels().iter().map(|_| embedding(&mut rng)).collect();
    let objects: HashMap<String, Vec<f32>> = srg.object_labels().into_iter().map(|o| (o, embedding(&mut rng))).collect();
    let ranker = Ranker::new(regions, objects);
    let test = &generate_corpus(&priors, 9_000, 1, (12, 12), LayoutKind::Hub).unwrap()[0];
    let detections = (0..1000)
        .map(|i| {
            let o = &test.objects[i % test.objects.len()];
            let p = o.position;
            Detection {
                label: o.category.clone(),
                position: [p.x + rng.random_range(-0.3..0.3), p.y + rng.random_range(-0.3..0.3), p.z],
                confidence: None,
            }
        })
        .collect();
    (estimator, ranker, detections)
}

fn decision(c: &mut Criterion) {
    let (estimator, ranker, detections) = setup();
    let scores = ranker.target_scores("sink").unwrap();
    let mut group = c.benchmark_group("estimate_and_rank");
    for n in [10, 100, 1000] {
        let frame = &detections[..n];
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::from_parameter(n), frame, |b, frame| {
            b.iter(|| {
                let estimate = estimator.estimate(black_box(frame));
                ranker.rank(&scores, &estimate.regions)
            })
        });
    }
    group.finish();
    // the share of the neighbour search in the 100-object figure
    for n in [100, 1000] {
        let points: Vec<[f64; 3]> = detections[..n].iter().map(|d| d.position).collect();
        c.bench_function(&format!("neighbours_only/{n}"), |b| b.iter(|| nearest_neighbours(black_box(&points), 4, 10.0)));
    }
    let estimate = estimator.estimate(&detections[..100]);
    c.bench_function("rank_only/100_objects", |b| b.iter(|| ranker.rank(black_box(&scores), black_box(&estimate.regions))));
    c.bench_function("target_scores", |b| b.iter(|| ranker.target_scores(black_box("sink"))));
}

/// A memory of `n` objects: generated held-out houses side by side, as a robot's memory of a
/// large building would be, each object jittered.
fn memory(n: usize, rng: &mut ChaCha8Rng) -> Vec<Detection> {
    let houses = generate_corpus(&HousePriors::builtin(), 9_100, 50, (10, 14), LayoutKind::Home).unwrap();
    let mut objects = Vec::with_capacity(n);
    // houses 40 m apart, ten to a row; past the fiftieth, the same houses again further on
    for h in 0.. {
        let (dx, dy) = ((h % 10) as f64 * 40.0, (h / 10) as f64 * 40.0);
        for o in &houses[h % houses.len()].objects {
            let p = o.position;
            objects.push(Detection {
                label: o.category.clone(),
                position: [p.x + dx + rng.random_range(-0.05..0.05), p.y + dy + rng.random_range(-0.05..0.05), p.z],
                confidence: None,
            });
            if objects.len() == n {
                return objects;
            }
        }
    }
    unreachable!("the loop runs until the memory is full")
}

/// One new object added to a kept-up-to-date labelling of `n` objects and then forgotten
/// again (so every iteration starts from the same memory), against labelling the memory with
/// the object from scratch.
fn one_new_object(c: &mut Criterion) {
    let srg = Srg::from_scenes(&generate_corpus(&HousePriors::builtin(), 1, 40, (6, 14), LayoutKind::Home).unwrap());
    let labelers: [(&str, Box<dyn RegionLabeler>); 2] = [
        ("algorithm_1", Box::new(RegionEstimator::new(&srg, EstimatorParams::default()).unwrap())),
        ("rooms", Box::new(RoomEstimator::new(&srg, RoomParams::default()).unwrap())),
    ];
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let memories: Vec<Vec<Detection>> = [1_000, 10_000].into_iter().map(|n| memory(n, &mut rng)).collect();
    for (name, labeler) in &labelers {
        let mut group = c.benchmark_group(format!("one_new_object/{name}"));
        for objects in &memories {
            let n = objects.len();
            let mut live = labeler.live().expect("a live labeler");
            let seen: Vec<Change> = objects.iter().enumerate().map(|(i, d)| Change::Seen(ObjectId(i as u64), d.clone())).collect();
            live.apply(&seen);
            // new objects where the memory's own are, shifted a little
            let mut next = n as u64;
            group.bench_function(BenchmarkId::new("kept_up_to_date", n), |b| {
                b.iter(|| {
                    let mut d = objects[(next as usize * 7919) % n].clone();
                    d.position[0] += 0.3;
                    let id = ObjectId(next);
                    next += 1;
                    black_box(live.apply(&[Change::Seen(id, d)]));
                    black_box(live.apply(&[Change::Forgotten(id)]));
                })
            });
            if n <= 1_000 || *name == "rooms" {
                group.bench_function(BenchmarkId::new("from_scratch", n), |b| b.iter(|| labeler.distributions(black_box(objects))));
            }
        }
        group.finish();
    }
}

/// 100,000 detections at one point against 100,000 spread over a building.
fn degenerate_geometry(c: &mut Criterion) {
    let srg = Srg::from_scenes(&generate_corpus(&HousePriors::builtin(), 1, 40, (6, 14), LayoutKind::Home).unwrap());
    let estimator = RegionEstimator::new(&srg, EstimatorParams::default()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let spread = memory(100_000, &mut rng);
    let at_one_point: Vec<Detection> = spread.iter().map(|d| Detection { position: [1.0, 2.0, 0.5], ..d.clone() }).collect();
    let mut group = c.benchmark_group("estimate_100000");
    group.sample_size(10);
    group.bench_function("spread", |b| b.iter(|| estimator.estimate(black_box(&spread))));
    group.bench_function("at_one_point", |b| b.iter(|| estimator.estimate(black_box(&at_one_point))));
    group.finish();
}

criterion_group!(benches, decision, one_new_object, degenerate_geometry);
criterion_main!(benches);
