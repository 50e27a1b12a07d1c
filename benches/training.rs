//! GCN training cost: epochs per second on the SRG of 40 generated houses (41 nodes).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use srgnav::scene::generator::{HousePriors, LayoutKind, generate_corpus};
use srgnav::srg::Srg;
use srgnav::training::train;
use srgnav::training::{GcnParams, NodeSet, normalized_adjacency, training_pairs};
use srgnav::trajectory::{TrajectoryOptions, valid_trajectories};

fn training(c: &mut Criterion) {
    let houses = generate_corpus(&HousePriors::builtin(), 1, 40, (6, 14), LayoutKind::Hub).unwrap();
    let trajectories: Vec<_> = houses.iter().flat_map(|h| valid_trajectories(h, &TrajectoryOptions::default())).collect();
    let mut srg = Srg::from_scenes(&houses);
    srg.add_trajectories(&trajectories);
    let nodes = NodeSet::from_srg(&srg);
    let pairs = training_pairs(&nodes, &trajectories, 1).pairs;
    let adjacency = normalized_adjacency(&srg, &nodes, 0.5);
    const EPOCHS: usize = 10;
    let params = GcnParams { epochs: EPOCHS, ..Default::default() };
    let mut group = c.benchmark_group("gcn_training");
    group.sample_size(10);
    group.throughput(Throughput::Elements(EPOCHS as u64));
    group.bench_function(format!("{}_nodes_{}_pairs_{EPOCHS}_epochs", nodes.len(), pairs.len()), |b| {
        b.iter(|| train(&adjacency, nodes.len(), &pairs, &[], &params, |_| {}).unwrap())
    });
    group.finish();
}

criterion_group!(benches, training);
criterion_main!(benches);
