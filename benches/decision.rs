//! The online decision: Algorithm 1 on frames of 10, 100 and 1,000 detections, and ranking.
//! Aim: a 100-object frame estimated and ranked in under 100 µs (release).

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use srgnav::decision::{Detection, EstimatorParams, Ranker, RegionEstimator};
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
    let estimate = estimator.estimate(&detections[..100]);
    c.bench_function("rank_only/100_objects", |b| b.iter(|| ranker.rank(black_box(&scores), black_box(&estimate.regions))));
    c.bench_function("target_scores", |b| b.iter(|| ranker.target_scores(black_box("sink"))));
}

criterion_group!(benches, decision);
criterion_main!(benches);
