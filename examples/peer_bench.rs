//! srgnav's side of the benchmarks against peers (launch_scripts/bench_peers.sh runs it beside
//! the numpy, PyTorch Geometric and rclpy peers in benches/peers/). Each mode writes its inputs
//! where the peer reads them, so both sides work on the same data, and prints JSON figures.
//!
//!   peer_bench decision --model M --frames-out F.json          Algorithm 1 + ranking, 10/100/1,000 objects
//!   peer_bench memory --model M --sizes 100,1000,...            a decision with N objects in memory
//!   peer_bench train --srg S --trajectories T --inputs-out P    GCN training on the pairs written to P
//!   peer_bench train-scaling --srg S --trajectories T --counts  training cost versus trajectories

use clap::{Parser, Subcommand};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::json;
use srgnav::decision::nearest_neighbours;
use srgnav::decision::{Detection, EstimatorParams, Ranker, RegionEstimator};
use srgnav::model::Model;
use srgnav::navigator::{EmbeddingChooser, Navigator, NavigatorParams, Observation};
use srgnav::scene::generator::{HousePriors, LayoutKind, generate_corpus};
use srgnav::srg::Srg;
use srgnav::training::{GcnParams, NodeSet, Pair, held_out_split, normalized_adjacency, pruned_adjacency, training_pairs};
use srgnav::trajectory::{Trajectory, read_jsonl};
use std::path::PathBuf;
use std::time::Instant;

#[derive(Parser)]
struct Cli {
    #[command(subcommand)]
    mode: Mode,
}

#[derive(Subcommand)]
enum Mode {
    Decision {
        #[arg(long)]
        model: PathBuf,
        #[arg(long)]
        frames_out: PathBuf,
        #[arg(long, default_value = "sink")]
        target: String,
        #[arg(long, value_delimiter = ',', default_value = "10,100,1000")]
        sizes: Vec<usize>,
    },
    Memory {
        #[arg(long)]
        model: PathBuf,
        #[arg(long, value_delimiter = ',')]
        sizes: Vec<usize>,
    },
    Train {
        #[arg(long)]
        srg: PathBuf,
        #[arg(long)]
        trajectories: PathBuf,
        #[arg(long, default_value_t = 300)]
        epochs: usize,
        #[arg(long)]
        inputs_out: PathBuf,
    },
    TrainScaling {
        #[arg(long)]
        srg: PathBuf,
        #[arg(long)]
        trajectories: PathBuf,
        #[arg(long, value_delimiter = ',')]
        counts: Vec<usize>,
        #[arg(long, default_value_t = 300)]
        epochs: usize,
    },
}

fn main() -> anyhow::Result<()> {
    let figures = match Cli::parse().mode {
        Mode::Decision { model, frames_out, target, sizes } => decision(&Model::load(&model)?, &frames_out, &target, &sizes)?,
        Mode::Memory { model, sizes } => memory(&Model::load(&model)?, &sizes),
        Mode::Train { srg, trajectories, epochs, inputs_out } => {
            train(&Srg::load(&srg)?, &read_jsonl(&trajectories)?, epochs, &inputs_out)?
        }
        Mode::TrainScaling { srg, trajectories, counts, epochs } => {
            train_scaling(&Srg::load(&srg)?, &read_jsonl(&trajectories)?, &counts, epochs)?
        }
    };
    println!("{figures}");
    Ok(())
}

/// Median of `reps` timings of `f`, in microseconds.
fn median_us(reps: usize, mut f: impl FnMut()) -> f64 {
    let mut times: Vec<f64> = (0..reps)
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed().as_secs_f64() * 1e6
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

/// Detections of a house the models never saw (seed 9,000), jittered, `count` of them; more
/// than the house holds are laid out as copies of it side by side, 40 m apart.
fn detections(count: usize, seed: u64) -> Vec<Detection> {
    let house = &generate_corpus(&HousePriors::builtin(), 9_000, 1, (12, 12), LayoutKind::Hub).expect("the built-in priors generate")[0];
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..count)
        .map(|i| {
            let o = &house.objects[i % house.objects.len()];
            let copy = (i / house.objects.len()) as f64;
            let (dx, dy) = ((copy % 50.0) * 40.0, (copy / 50.0).floor() * 40.0);
            let p = o.position;
            Detection {
                label: o.category.clone(),
                position: [p.x + dx + rng.random_range(-0.3..0.3), p.y + dy + rng.random_range(-0.3..0.3), p.z],
                confidence: None,
            }
        })
        .collect()
}

fn decision(model: &Model, frames_out: &std::path::Path, target: &str, sizes_wanted: &[usize]) -> anyhow::Result<serde_json::Value> {
    let estimator = RegionEstimator::new(&model.srg, EstimatorParams::default()).map_err(anyhow::Error::msg)?;
    let ranker = Ranker::from_model(model, estimator.region_labels());
    let scores = ranker.target_scores(target).ok_or_else(|| anyhow::anyhow!("the model does not know `{target}`"))?;
    let all = detections(sizes_wanted.iter().copied().max().unwrap_or(0), 3);
    let labels = estimator.region_labels();
    let mut sizes = Vec::new();
    for &n in sizes_wanted {
        let frame = &all[..n];
        let estimate = estimator.estimate(frame);
        let ranking: Vec<_> = ranker.rank(&scores, &estimate.regions).iter().map(|r| json!([r.region.label(labels), r.score])).collect();
        let per_object: Vec<&str> = estimate.objects.iter().map(|o| o.region.label(labels)).collect();
        let reps = 200_000 / n;
        let us = median_us(reps, || {
            let estimate = estimator.estimate(std::hint::black_box(frame));
            std::hint::black_box(ranker.rank(&scores, &estimate.regions));
        });
        let points: Vec<[f64; 3]> = frame.iter().map(|d| d.position).collect();
        let neighbours_us = median_us(reps, || {
            std::hint::black_box(nearest_neighbours(std::hint::black_box(&points), 4, 10.0));
        });
        sizes.push(json!({"objects": n, "median_us": us, "neighbours_us": neighbours_us, "labels": per_object, "ranking": ranking}));
    }
    std::fs::write(frames_out, serde_json::to_string(&json!({"target": target, "detections": all}))?)?;
    Ok(json!({"decision": sizes}))
}

fn memory(model: &Model, sizes: &[usize]) -> serde_json::Value {
    let estimator =
        std::sync::Arc::new(RegionEstimator::new(&model.srg, EstimatorParams::default()).expect("default parameters are valid"));
    let ranker = Ranker::from_model(model, estimator.region_labels());
    let largest = sizes.iter().copied().max().unwrap_or(0);
    let pool = detections(largest + 1000, 5);
    let rows: Vec<_> = sizes
        .iter()
        .map(|&n| {
            let params = NavigatorParams { memory_capacity: n + 1000, ..NavigatorParams::default() };
            let chooser = EmbeddingChooser::new(&ranker, "sink").expect("sink is known");
            let mut navigator = Navigator::new("sink", Box::new(estimator.clone()), Box::new(chooser), params).expect("valid parameters");
            for chunk in pool[..n].chunks(5_000) {
                navigator.decide(&observe(chunk));
            }
            // each timed decision brings 10 objects never seen, so memory is estimated anew
            let mut next = n;
            let us = median_us(5, || {
                navigator.decide(&observe(&pool[next..next + 10]));
                next += 10;
            });
            json!({"objects_in_memory": n, "decision_us": us, "remembered": navigator.memory().objects().len()})
        })
        .collect();
    json!({"memory": rows})
}

fn observe(detections: &[Detection]) -> Observation<'_> {
    Observation { position: [0.0, 0.0, 0.0], detections, steps: 0, seconds: 0.0, map: None }
}

fn pairs_json(pairs: &[Pair]) -> serde_json::Value {
    pairs.iter().map(|p| json!([p.a.index(), p.b.index(), p.target(), p.weight()])).collect()
}

fn train(srg: &Srg, trajectories: &[Trajectory], epochs: usize, inputs_out: &std::path::Path) -> anyhow::Result<serde_json::Value> {
    let params = GcnParams { epochs, ..GcnParams::default() };
    let nodes = NodeSet::from_srg(srg);
    // the last fifth of the scenes held out, as `srgnav train` does
    let (train, held) = held_out_split(trajectories, 0.2);
    let train_pairs = training_pairs(&nodes, train.iter().copied(), params.seed).pairs;
    let held_pairs = training_pairs(&nodes, held.iter().copied(), params.seed ^ 0x5eed).pairs;
    let adjacency = normalized_adjacency(srg, &nodes, params.prune_at);
    // the peer gets the SRG edges kept after pruning, and builds its own normalisation
    let n = nodes.len();
    let mut edges = Vec::new();
    let raw = pruned_adjacency(srg, &nodes, params.prune_at);
    for i in 0..n {
        for j in 0..n {
            if i != j && raw[i * n + j] > 0.0 {
                edges.push(json!([i, j, raw[i * n + j]]));
            }
        }
    }
    std::fs::write(
        inputs_out,
        serde_json::to_string(
            &json!({"nodes": n, "edges": edges, "train_pairs": pairs_json(&train_pairs), "held_out_pairs": pairs_json(&held_pairs), "params": params}),
        )?,
    )?;
    let start = Instant::now();
    let trained = srgnav::training::train(&adjacency, n, &train_pairs, &held_pairs, &params, |_| {})?;
    let seconds = start.elapsed().as_secs_f64();
    Ok(json!({"train": {"nodes": n, "train_pairs": train_pairs.len(), "held_out_pairs": held_pairs.len(), "epochs": epochs,
        "seconds": seconds, "ms_per_epoch": seconds * 1e3 / epochs as f64, "embeddings": trained.embeddings}}))
}

fn train_scaling(srg: &Srg, pool: &[Trajectory], counts: &[usize], epochs: usize) -> anyhow::Result<serde_json::Value> {
    let params = GcnParams { epochs, ..GcnParams::default() };
    let nodes = NodeSet::from_srg(srg);
    let adjacency = normalized_adjacency(srg, &nodes, params.prune_at);
    let mut rows = Vec::new();
    for &count in counts.iter().filter(|&&c| c <= pool.len()) {
        let trajectories = &pool[..count];
        let start = Instant::now();
        let pairs = training_pairs(&nodes, trajectories, params.seed).pairs;
        let pairs_seconds = start.elapsed().as_secs_f64();
        let start = Instant::now();
        srgnav::training::train(&adjacency, nodes.len(), &pairs, &[], &params, |_| {})?;
        let train_seconds = start.elapsed().as_secs_f64();
        rows.push(
            json!({"trajectories": count, "unique_pairs": pairs.len(), "pairs_seconds": pairs_seconds, "train_seconds": train_seconds}),
        );
    }
    Ok(json!({"train_scaling": rows}))
}
