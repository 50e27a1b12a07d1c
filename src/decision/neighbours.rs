//! The k nearest detected objects within a distance: the evidence of Algorithm 1 and the edges
//! of the RCN's object graph, found the same way for both.

use kiddo::{ImmutableKdTree, SquaredEuclidean};
use rustc_hash::FxHashMap;
use std::num::NonZeroUsize;

/// Below this many points, a sweep along x (below) beats building and querying a k-d tree
/// (examples/peer_bench.rs times it: at 100 objects about 15 µs against 25, at 1,000 about 400
/// against 880). Beyond it the tree's bound on the work wins: the sweep's worst case, every
/// point at one x, visits all pairs (half a million at this size).
const SWEEP_BELOW: usize = 1024;

/// For each point, up to `k` other points within `max_distance`, nearest first and the lower
/// index first among equally near ones.
pub fn nearest_neighbours(points: &[[f64; 3]], k: usize, max_distance: f64) -> Vec<Vec<usize>> {
    if points.is_empty() || k == 0 {
        return vec![Vec::new(); points.len()];
    }
    let radius_squared = max_distance * max_distance;
    if points.len() < SWEEP_BELOW {
        return sweep(points, k, radius_squared);
    }
    by_tree(points, k, radius_squared)
}

/// The k-d tree search. Points at one position share one entry of the tree, so that a flood
/// of identical detections costs what as many spread ones do; and each search widens until
/// every point as near as the k-th is in hand, so that ties go to the lower index as in the
/// sweep.
fn by_tree(points: &[[f64; 3]], k: usize, radius_squared: f64) -> Vec<Vec<usize>> {
    let mut site_of_position: FxHashMap<[u64; 3], usize> = FxHashMap::default();
    let (mut sites, mut members): (Vec<[f64; 3]>, Vec<Vec<usize>>) = (Vec::new(), Vec::new());
    let site_of: Vec<usize> = points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let site = *site_of_position.entry(p.map(|c| (c + 0.0).to_bits())).or_insert_with(|| {
                sites.push(*p);
                members.push(Vec::new());
                sites.len() - 1
            });
            members[site].push(i); // in index order
            site
        })
        .collect();
    let tree: ImmutableKdTree<f64, 3> = ImmutableKdTree::new_from_slice(&sites);
    (0..points.len())
        .map(|u| {
            let own = site_of[u];
            let mut near: Vec<usize> = members[own].iter().copied().filter(|&v| v != u).take(k).collect();
            if near.len() < k {
                near.extend(nearest_other_sites(&tree, &sites[own], own, &members, k - near.len(), radius_squared));
            }
            near
        })
        .collect()
}

/// The `wanted` nearest points of the sites other than `own`, within the radius: asks the tree
/// for more sites until those strictly nearer than the farthest returned are enough (or the
/// radius holds no more).
fn nearest_other_sites(
    tree: &ImmutableKdTree<f64, 3>,
    point: &[f64; 3],
    own: usize,
    members: &[Vec<usize>],
    wanted: usize,
    radius_squared: f64,
) -> Vec<usize> {
    // own site, `wanted` others, and one more to bound them
    let mut asked = wanted.saturating_add(2);
    loop {
        let quantity = NonZeroUsize::new(asked).expect("asked > 0");
        let found = tree.nearest_n_within::<SquaredEuclidean>(point, radius_squared, quantity, true);
        let complete = found.len() < asked;
        let bound = found.last().map_or(f64::INFINITY, |n| n.distance);
        let mut candidates: Vec<(f64, usize)> = found
            .iter()
            .filter(|n| n.item as usize != own && (complete || n.distance < bound))
            .flat_map(|n| members[n.item as usize].iter().map(move |&v| (n.distance, v)))
            .collect();
        if complete || candidates.len() >= wanted {
            candidates.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            return candidates.into_iter().take(wanted).map(|(_, v)| v).collect();
        }
        asked = asked.saturating_mul(2);
    }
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
            let d = squared_distance(p, q);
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

/// Points kept under stable ids in a grid of square cells over x and y, for a memory that
/// changes a few objects at a time: inserting, moving and removing one costs O(1), and a search
/// visits only the cells near its point (or every point, when there are fewer points than
/// cells to visit). Distances are in three dimensions, as [`nearest_neighbours`] measures them.
#[derive(Clone, Debug)]
pub(crate) struct PointGrid {
    cell: f64,
    cells: FxHashMap<[i64; 2], Vec<(u64, [f64; 3])>>,
    len: usize,
}

impl PointGrid {
    /// `cell`: the side of a cell, metres (positive and finite).
    pub(crate) fn new(cell: f64) -> Self {
        PointGrid { cell, cells: FxHashMap::default(), len: 0 }
    }

    /// The cell of `p`; far-off points share the outermost cells, so that no cell arithmetic
    /// overflows.
    pub(crate) fn cell_of(&self, p: &[f64; 3]) -> [i64; 2] {
        [p[0], p[1]].map(|c| (c / self.cell).floor().clamp(-1e12, 1e12) as i64)
    }

    pub(crate) fn insert(&mut self, id: u64, p: [f64; 3]) {
        self.cells.entry(self.cell_of(&p)).or_default().push((id, p));
        self.len += 1;
    }

    /// Removes `id`, which was inserted at `p`.
    pub(crate) fn remove(&mut self, id: u64, p: &[f64; 3]) {
        let key = self.cell_of(p);
        if let Some(list) = self.cells.get_mut(&key)
            && let Some(at) = list.iter().position(|&(i, _)| i == id)
        {
            list.swap_remove(at);
            self.len -= 1;
            if list.is_empty() {
                self.cells.remove(&key);
            }
        }
    }

    /// Calls `visit` on every point that may lie within `radius` of `p` in x and y (the caller
    /// measures), and on others too when a scan of all is cheaper.
    pub(crate) fn near(&self, p: &[f64; 3], radius: f64, mut visit: impl FnMut(u64, &[f64; 3])) {
        let reach = (radius / self.cell).ceil().min(1e6) as i64;
        if (2 * reach + 1).pow(2) as usize >= self.cells.len() {
            self.cells.values().flatten().for_each(|(id, q)| visit(*id, q));
            return;
        }
        let [cx, cy] = self.cell_of(p);
        for x in cx - reach..=cx + reach {
            for y in cy - reach..=cy + reach {
                self.cells.get(&[x, y]).into_iter().flatten().for_each(|(id, q)| visit(*id, q));
            }
        }
    }

    /// Up to `k` points other than `except` within `max_distance` of `p`, as (squared distance,
    /// id), nearest first and the lower id first among equally near: the order of
    /// [`nearest_neighbours`], when ids follow the order of its points. Rings of cells are
    /// searched outwards until none can hold a nearer point.
    pub(crate) fn nearest(&self, p: &[f64; 3], k: usize, max_distance: f64, except: u64) -> Vec<(f64, u64)> {
        let radius_squared = max_distance * max_distance;
        let mut best: Vec<(f64, u64)> = Vec::with_capacity(k + 1);
        let offer = |best: &mut Vec<(f64, u64)>, id: u64, q: &[f64; 3]| {
            let d = squared_distance(p, q);
            if id == except || d > radius_squared || (best.len() == k && (d, id) >= best[k - 1]) {
                return;
            }
            let at = best.partition_point(|&entry| entry < (d, id));
            best.insert(at, (d, id));
            best.truncate(k);
        };
        if k == 0 {
            return best;
        }
        let rings = (max_distance / self.cell).ceil().min(1e6) as i64;
        if (2 * rings + 1).pow(2) as usize >= self.cells.len() {
            self.cells.values().flatten().for_each(|(id, q)| offer(&mut best, *id, q));
            return best;
        }
        let [cx, cy] = self.cell_of(p);
        for ring in 0..=rings {
            let mut visit_cell = |x: i64, y: i64| {
                self.cells.get(&[x, y]).into_iter().flatten().for_each(|(id, q)| offer(&mut best, *id, q));
            };
            for x in cx - ring..=cx + ring {
                if x == cx - ring || x == cx + ring {
                    (cy - ring..=cy + ring).for_each(|y| visit_cell(x, y));
                } else {
                    visit_cell(x, cy - ring);
                    visit_cell(x, cy + ring);
                }
            }
            // every point outside the rings searched is more than `ring` cells away in x or y
            let beyond = ring as f64 * self.cell;
            if beyond * beyond >= radius_squared {
                break;
            }
            if best.len() == k && best[k - 1].0 <= beyond * beyond {
                break;
            }
        }
        best
    }
}

/// The squared distance, summed in the order every search here sums it (so that equal inputs
/// give bit-equal distances and the same ties).
pub(crate) fn squared_distance(p: &[f64; 3], q: &[f64; 3]) -> f64 {
    (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Points on a lattice of 0.1 m (so that equally near points are common), some repeated.
    fn lattice(n: usize, seed: u64) -> Vec<[f64; 3]> {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let mut points: Vec<[f64; 3]> = (0..n)
            .map(|_| {
                [
                    f64::from(rng.random_range(0..200)) * 0.1,
                    f64::from(rng.random_range(0..150)) * 0.1,
                    f64::from(rng.random_range(0..3)) * 0.5,
                ]
            })
            .collect();
        for i in (0..n).step_by(7) {
            points[i] = points[i / 2];
        }
        points
    }

    #[test]
    fn the_sweep_the_tree_and_the_grid_agree_even_on_ties() {
        for (n, k, d, cell) in [(5, 4, 10.0, 1.25), (300, 4, 3.0, 0.5), (300, 8, 50.0, 2.0), (100, 1, 0.5, 0.25), (2000, 4, 10.0, 1.25)] {
            let points = lattice(n, n as u64);
            let swept = sweep(&points, k, d * d);
            assert_eq!(by_tree(&points, k, d * d), swept, "tree: n {n}, k {k}, d {d}");
            let mut grid = PointGrid::new(cell);
            points.iter().enumerate().for_each(|(i, p)| grid.insert(i as u64, *p));
            let found: Vec<Vec<usize>> = points
                .iter()
                .enumerate()
                .map(|(i, p)| grid.nearest(p, k, d, i as u64).iter().map(|&(_, j)| j as usize).collect())
                .collect();
            assert_eq!(found, swept, "grid: n {n}, k {k}, d {d}");
        }
    }

    #[test]
    fn many_points_at_one_position_are_answered_from_that_position() {
        let mut points = vec![[1.0, 1.0, 0.0]; 5000];
        points.push([1.5, 1.0, 0.0]);
        let near = by_tree(&points, 4, 100.0);
        assert_eq!(near[4999], vec![0, 1, 2, 3]);
        assert_eq!(near[5000], vec![0, 1, 2, 3]);
    }

    #[test]
    fn a_point_removed_from_the_grid_is_not_found() {
        let mut grid = PointGrid::new(1.0);
        grid.insert(0, [0.0, 0.0, 0.0]);
        grid.insert(1, [0.5, 0.0, 0.0]);
        grid.insert(2, [1e300, -1e300, 0.0]);
        grid.remove(1, &[0.5, 0.0, 0.0]);
        assert_eq!(grid.nearest(&[0.4, 0.0, 0.0], 2, 10.0, 9), vec![(0.16000000000000003, 0)]);
        assert_eq!(grid.nearest(&[1e300, -1e300, 0.0], 2, 10.0, 2), vec![], "far-off points do not overflow the cell arithmetic");
    }

    #[test]
    fn identical_positions_give_the_lower_indices_first() {
        let points = vec![[1.0, 1.0, 0.0]; 7];
        assert_eq!(nearest_neighbours(&points, 3, 1.0)[4], vec![0, 1, 2]);
        assert_eq!(nearest_neighbours(&points, 3, 1.0)[0], vec![1, 2, 3]);
    }
}
