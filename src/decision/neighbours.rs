//! The k nearest detected objects within a distance: the evidence of Algorithm 1 and the edges
//! of the RCN's object graph, found the same way for both.

use kiddo::{ImmutableKdTree, SquaredEuclidean};
use std::num::NonZeroUsize;

/// Below this many points, a sweep along x (below) beats building and querying a k-d tree
/// (examples/peer_bench.rs times it: at 100 objects about 15 µs against 25, at 1,000 about 400
/// against 880). Beyond it the tree's bound on the work wins: the sweep's worst case, every
/// point at one x, visits all pairs (half a million at this size).
const SWEEP_BELOW: usize = 1024;

/// For each point, up to `k` other points within `max_distance`, nearest first (the lower
/// index first among equally near ones). The immutable k-d tree copes with many points at
/// one position (a flood of identical detections).
pub fn nearest_neighbours(points: &[[f64; 3]], k: usize, max_distance: f64) -> Vec<Vec<usize>> {
    if points.is_empty() || k == 0 {
        return vec![Vec::new(); points.len()];
    }
    let radius_squared = max_distance * max_distance;
    if points.len() < SWEEP_BELOW {
        return sweep(points, k, radius_squared);
    }
    let tree: ImmutableKdTree<f64, 3> = ImmutableKdTree::new_from_slice(points);
    let wanted = NonZeroUsize::new(k.saturating_add(1)).expect("k + 1 > 0");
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

/// The points sorted by x; each one's neighbours are sought outwards from it in that order,
/// and the search stops on a side once the gap in x alone exceeds the k-th distance found. In
/// a room-sized frame that visits a few of the points, where a scan of all would visit every one.
fn sweep(points: &[[f64; 3]], k: usize, radius_squared: f64) -> Vec<Vec<usize>> {
    let n = points.len();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| points[a][0].total_cmp(&points[b][0]));
    let xs: Vec<f64> = order.iter().map(|&i| points[i][0]).collect();
    let mut neighbours = vec![Vec::new(); n];
    let mut best: Vec<(f64, usize)> = Vec::with_capacity(k + 1);
    for (rank, &u) in order.iter().enumerate() {
        let p = &points[u];
        best.clear();
        let mut bound = radius_squared;
        let (mut left, mut right) = (rank, rank + 1);
        loop {
            let gap = |i: usize| (xs[i] - p[0]) * (xs[i] - p[0]);
            let left_gap = if left > 0 { gap(left - 1) } else { f64::INFINITY };
            let right_gap = if right < n { gap(right) } else { f64::INFINITY };
            if left_gap.min(right_gap) > bound {
                break;
            }
            let v = if left_gap <= right_gap {
                left -= 1;
                order[left]
            } else {
                right += 1;
                order[right - 1]
            };
            let q = &points[v];
            let d = (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2);
            if d > bound || (best.len() == k && (d, v) >= best[k - 1]) {
                continue;
            }
            let at = best.partition_point(|&entry| entry < (d, v));
            best.insert(at, (d, v));
            best.truncate(k);
            if best.len() == k {
                bound = best[k - 1].0;
            }
        }
        neighbours[u] = best.iter().map(|&(_, v)| v).collect();
    }
    neighbours
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The k-d tree's answer, for comparison.
    fn by_tree(points: &[[f64; 3]], k: usize, max_distance: f64) -> Vec<Vec<usize>> {
        let tree: ImmutableKdTree<f64, 3> = ImmutableKdTree::new_from_slice(points);
        let wanted = NonZeroUsize::new(k + 1).unwrap();
        points
            .iter()
            .enumerate()
            .map(|(u, p)| {
                tree.nearest_n_within::<SquaredEuclidean>(p, max_distance * max_distance, wanted, true)
                    .iter()
                    .map(|n| n.item as usize)
                    .filter(|&v| v != u)
                    .take(k)
                    .collect()
            })
            .collect()
    }

    #[test]
    fn the_sweep_finds_what_the_tree_finds() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for (n, k, d) in [(2, 4, 10.0), (30, 4, 10.0), (300, 4, 3.0), (300, 8, 50.0), (100, 1, 0.5)] {
            let points: Vec<[f64; 3]> =
                (0..n).map(|_| [rng.random_range(0.0..20.0), rng.random_range(0.0..15.0), rng.random_range(0.0..2.0)]).collect();
            assert_eq!(sweep(&points, k, d * d), by_tree(&points, k, d), "n {n}, k {k}, d {d}");
        }
    }

    #[test]
    fn identical_positions_give_the_lower_indices_first() {
        let points = vec![[1.0, 1.0, 0.0]; 7];
        assert_eq!(nearest_neighbours(&points, 3, 1.0)[4], vec![0, 1, 2]);
        assert_eq!(nearest_neighbours(&points, 3, 1.0)[0], vec![1, 2, 3]);
    }
}
