//! Training pairs from valid trajectories (method step 3), aggregated by node pair.
//!
//! For a trajectory i1 .. in -> target:
//! - positive: (ix, in) and (ix, ij) for every intermediate x in 2..n-1 and j < x;
//! - positive: (in, target);
//! - negative: for every region before the last, an "invalid prefix" that swaps it for a region
//!   class not on the path; that region is pushed away from the target. (The paper swaps
//!   intermediate regions; we also swap the start so that two-region paths give negatives.)
//!
//! The same node pair recurs across many trajectories, so pairs are summed into counts: a
//! pair's training target is positives / (positives + negatives), its weight their sum.

use super::graph::{GcnNode, NodeSet};
use crate::trajectory::Trajectory;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeMap;

/// One node pair with how often it was drawn as positive and as negative.
#[derive(Clone, Debug, PartialEq)]
pub struct Pair {
    pub a: GcnNode,
    pub b: GcnNode,
    pub positive: f64,
    pub negative: f64,
}

impl Pair {
    /// Share of positive draws, the pair's target similarity in 0..1.
    pub fn target(&self) -> f64 {
        self.positive / (self.positive + self.negative)
    }
    pub fn weight(&self) -> f64 {
        self.positive + self.negative
    }
}

/// Aggregated pairs and the trajectories that could not be used.
#[derive(Clone, Debug, Default)]
pub struct PairSet {
    pub pairs: Vec<Pair>,
    /// Trajectories naming a region or target class the node set lacks.
    pub skipped: usize,
}

/// Builds the pairs; `seed` draws the regions swapped into invalid prefixes.
pub fn training_pairs<'a>(nodes: &NodeSet, trajectories: impl IntoIterator<Item = &'a Trajectory>, seed: u64) -> PairSet {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut counts: BTreeMap<(GcnNode, GcnNode), (f64, f64)> = BTreeMap::new();
    let mut add = |a: GcnNode, b: GcnNode, positive: bool| {
        if a == b {
            return;
        }
        let entry = counts.entry((a.min(b), a.max(b))).or_insert((0.0, 0.0));
        if positive { entry.0 += 1.0 } else { entry.1 += 1.0 }
    };
    let mut skipped = 0;
    for t in trajectories {
        let path: Option<Vec<GcnNode>> = t.regions.iter().map(|r| nodes.region(r)).collect();
        let (Some(path), Some(target)) = (path, nodes.object(&t.target)) else {
            skipped += 1;
            continue;
        };
        let last = *path.last().expect("trajectories have at least one region");
        for x in 1..path.len().saturating_sub(1) {
            add(path[x], last, true);
            for &earlier in &path[..x] {
                add(path[x], earlier, true);
            }
        }
        add(last, target, true);
        let off_path: Vec<GcnNode> = (0..nodes.regions.len()).map(GcnNode).filter(|r| !path.contains(r)).collect();
        if off_path.is_empty() {
            continue;
        }
        for _ in 0..path.len() - 1 {
            let swapped_in = off_path[rng.random_range(0..off_path.len())];
            add(swapped_in, target, false);
        }
    }
    let pairs = counts.into_iter().map(|((a, b), (positive, negative))| Pair { a, b, positive, negative }).collect();
    PairSet { pairs, skipped }
}

/// Mean cosine similarity of the mostly-positive and of the mostly-negative pairs, weighted by
/// how often each was drawn: the held-out check that training separates them.
pub fn pair_similarity(embeddings: &[Vec<f32>], pairs: &[Pair]) -> (Option<f64>, Option<f64>) {
    let mut sums = [(0.0, 0.0); 2];
    for pair in pairs {
        let similarity = cosine(&embeddings[pair.a.index()], &embeddings[pair.b.index()]);
        let side = usize::from(pair.target() < 0.5);
        sums[side].0 += similarity * pair.weight();
        sums[side].1 += pair.weight();
    }
    let mean = |(sum, weight): (f64, f64)| (weight > 0.0).then(|| sum / weight);
    (mean(sums[0]), mean(sums[1]))
}

/// Cosine similarity; 0 when either vector is zero.
pub fn cosine(a: &[f32], b: &[f32]) -> f64 {
    let (mut dot, mut na, mut nb) = (0.0f64, 0.0f64, 0.0f64);
    for (x, y) in a.iter().zip(b) {
        let (x, y) = (f64::from(*x), f64::from(*y));
        dot += x * y;
        na += x * x;
        nb += y * y;
    }
    if na == 0.0 || nb == 0.0 { 0.0 } else { dot / (na.sqrt() * nb.sqrt()) }
}
