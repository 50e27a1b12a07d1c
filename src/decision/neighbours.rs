//! The k nearest detected objects within a distance: the evidence of Algorithm 1 and the edges
//! of the RCN's object graph, found the same way for both.

use kiddo::{ImmutableKdTree, SquaredEuclidean};
use std::num::NonZeroUsize;

/// For each point, up to `k` other points within `max_distance`, nearest first. The immutable
/// k-d tree copes with many points at one position (a flood of identical detections).
pub fn nearest_neighbours(points: &[[f64; 3]], k: usize, max_distance: f64) -> Vec<Vec<usize>> {
    if points.is_empty() || k == 0 {
        return vec![Vec::new(); points.len()];
    }
    let tree: ImmutableKdTree<f64, 3> = ImmutableKdTree::new_from_slice(points);
    let wanted = NonZeroUsize::new(k.saturating_add(1)).expect("k + 1 > 0");
    let radius_squared = max_distance * max_distance;
    points
        .iter()
        .enumerate()
        .map(|(u, point)| {
            tree.nearest_n_within::<SquaredEuclidean>(point, radius_squared, wanted, true)
                .iter()
                .map(|n| n.item as usize)
                .filter(|&v| v != u)
                .take(k)
                .collect()
        })
        .collect()
}
