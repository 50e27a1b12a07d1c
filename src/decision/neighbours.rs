//! The k nearest detected objects within a distance: the evidence of Algorithm 1 and the edges
//! of the RCN's object graph, found the same way for both.

use kiddo::{ImmutableKdTree, SquaredEuclidean};
use rustc_hash::FxHashMap;
use std::num::NonZeroUsize;

/// Up to this many points, measuring every pair beats building a grid (the decision bench:
/// at 10 objects the grid cost 14% more than this).
const SCAN_UP_TO: usize = 32;

/// Below this many points, a grid (below) beats building and querying a k-d tree. Beyond it the
/// tree's bound on the work wins: the grid's worst case, a dense cloud in one cell among
/// sparse points, visits all pairs (half a million at this size).
const GRID_BELOW: usize = 1024;

/// For each point, up to `k` other points within `max_distance`, nearest first and the lower
/// index first among equally near ones.
pub fn nearest_neighbours(points: &[[f64; 3]], k: usize, max_distance: f64) -> Vec<Vec<usize>> {
    if points.is_empty() || k == 0 {
        return vec![Vec::new(); points.len()];
    }
    let radius_squared = max_distance * max_distance;
    if points.len() <= SCAN_UP_TO {
        return by_scan(points, k, radius_squared);
    }
    if points.len() < GRID_BELOW {
        return by_grid(points, k, radius_squared);
    }
    by_tree(points, k, radius_squared)
}

/// The k-d tree search. Points at one position share one entry of the tree, so that a flood
/// of identical detections costs what as many spread ones do; and each search widens until
/// every point as near as the k-th is in hand, so that ties go to the lower index as in the
/// grid search.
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
    (0..points.len()).map(|u| nearest_by_sites(&tree, &sites[site_of[u]], u, &members, k, radius_squared)).collect()
}

/// The `k` nearest points other than `u` within the radius, from the tree of sites: asks for
/// more sites until the points of those strictly nearer than the farthest site returned are
/// enough (or the radius holds no more). Each site gives at most `k`, its lowest indices, so a
/// crowd at one site costs O(k).
fn nearest_by_sites(
    tree: &ImmutableKdTree<f64, 3>,
    point: &[f64; 3],
    u: usize,
    members: &[Vec<usize>],
    k: usize,
    radius_squared: f64,
) -> Vec<usize> {
    // its own site, k others, and one more to bound them
    let mut asked = k.saturating_add(2);
    loop {
        let quantity = NonZeroUsize::new(asked).expect("asked > 0");
        let found = tree.nearest_n_within::<SquaredEuclidean>(point, radius_squared, quantity, true);
        let complete = found.len() < asked;
        let bound = found.last().map_or(f64::INFINITY, |n| n.distance);
        let mut candidates: Vec<(f64, usize)> = found
            .iter()
            .filter(|n| complete || n.distance < bound)
            .flat_map(|n| members[n.item as usize].iter().copied().filter(|&v| v != u).take(k).map(move |v| (n.distance, v)))
            .collect();
        if complete || candidates.len() >= k {
            candidates.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            return candidates.into_iter().take(k).map(|(_, v)| v).collect();
        }
        asked = asked.saturating_mul(2);
    }
}

/// Every pair measured: the rule, plainly, and the quickest way for a handful of points.
fn by_scan(points: &[[f64; 3]], k: usize, radius_squared: f64) -> Vec<Vec<usize>> {
    let mut best: Vec<(f64, usize)> = Vec::with_capacity(k.min(points.len()) + 1);
    (0..points.len())
        .map(|u| {
            best.clear();
            for (v, q) in points.iter().enumerate() {
                let d = squared_distance(&points[u], q);
                if v != u && d <= radius_squared {
                    keep_nearest(&mut best, k, (d, v));
                }
            }
            as_evidence(&best)
        })
        .collect()
}

/// The indices found, with room for the object itself in front (Algorithm 1's evidence).
fn as_evidence(best: &[(f64, usize)]) -> Vec<usize> {
    let mut near = Vec::with_capacity(best.len() + 1);
    near.extend(best.iter().map(|&(_, v)| v));
    near
}

/// A grid over the frame's bounding box with about two points per cell, searched in rings of
/// cells outwards from each point until no unsearched cell can hold a nearer one: O(k) per
/// point wherever the points are evenly dense, however many share the frame.
fn by_grid(points: &[[f64; 3]], k: usize, radius_squared: f64) -> Vec<Vec<usize>> {
    let n = points.len();
    let (mut low, mut high) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in points {
        for axis in 0..2 {
            low[axis] = low[axis].min(p[axis]);
            high[axis] = high[axis].max(p[axis]);
        }
    }
    let span = [high[0] - low[0], high[1] - low[1]];
    // about two points per cell of the box, and at most 2n + 1 cells along either side (the
    // product of the spans is not formed, so that vast spans do not overflow)
    let cell = ((span[0] / n as f64).sqrt() * std::f64::consts::SQRT_2 * span[1].sqrt()).max(span[0].max(span[1]) / (2 * n) as f64);
    let cell = match cell {
        0.0 => 1.0, // all at one place: one cell
        // a span past f64's range, or cells so small their squares vanish: the grid's bound on
        // distances would not hold, and the scan's does
        _ if !cell.is_finite() || cell * cell == 0.0 => return by_scan(points, k, radius_squared),
        _ => cell,
    };
    let size = [0, 1].map(|axis| ((span[axis] / cell) as usize).min(2 * n) + 1);
    let cell_of = |p: &[f64; 3]| [0, 1].map(|axis| (((p[axis] - low[axis]) / cell) as usize).min(size[axis] - 1));
    // the points by cell, each cell's in index order (a counting sort)
    let mut start = vec![0usize; size[0] * size[1] + 1];
    let cells: Vec<usize> = points.iter().map(&cell_of).map(|[x, y]| x * size[1] + y).collect();
    cells.iter().for_each(|&c| start[c + 1] += 1);
    (0..size[0] * size[1]).for_each(|c| start[c + 1] += start[c]);
    let mut filled = start.clone();
    let mut sorted = vec![0usize; n];
    for (i, &c) in cells.iter().enumerate() {
        sorted[filled[c]] = i;
        filled[c] += 1;
    }
    // rings beyond the radius (one more, against rounding in the cell arithmetic) or beyond the
    // grid hold nothing to find
    let rings = ((radius_squared.sqrt() / cell).ceil() + 1.0).min(size[0].max(size[1]) as f64) as i64;
    let mut best: Vec<(f64, usize)> = Vec::with_capacity(k.min(n) + 1);
    (0..n)
        .map(|u| {
            let p = &points[u];
            let [cx, cy] = cell_of(p);
            best.clear();
            let bounds = [[0, size[0] as i64 - 1], [0, size[1] as i64 - 1]];
            let to_farthest_edge = (cx.max(size[0] - 1 - cx)).max(cy.max(size[1] - 1 - cy)) as i64;
            for ring in 0..=rings.min(to_farthest_edge) {
                ring_of_cells(cx as i64, cy as i64, ring, bounds, |x, y| {
                    let c = x as usize * size[1] + y as usize;
                    for &v in &sorted[start[c]..start[c + 1]] {
                        let d = squared_distance(p, &points[v]);
                        if v != u && d <= radius_squared {
                            keep_nearest(&mut best, k, (d, v));
                        }
                    }
                });
                if ring_is_enough(ring as usize, cell, radius_squared, best.get(k - 1).map(|b| b.0)) {
                    break;
                }
            }
            as_evidence(&best)
        })
        .collect()
}

/// Calls `visit` on each cell of the ring `ring` cells out from (cx, cy), the border of the
/// square of side 2 ring + 1 (the cell itself for ring 0), that lies within `bounds` (the
/// first and last cell on each axis): a ring mostly off the grid costs only the cells on it.
fn ring_of_cells(cx: i64, cy: i64, ring: i64, bounds: [[i64; 2]; 2], mut visit: impl FnMut(i64, i64)) {
    let [[x_lo, x_hi], [y_lo, y_hi]] = bounds;
    let (x0, x1) = ((cx - ring).max(x_lo), (cx + ring).min(x_hi));
    for y in [cy - ring, cy + ring] {
        if (y_lo..=y_hi).contains(&y) {
            (x0..=x1).for_each(|x| visit(x, y));
        }
        if ring == 0 {
            return;
        }
    }
    let (y0, y1) = ((cy - ring + 1).max(y_lo), (cy + ring - 1).min(y_hi));
    for x in [cx - ring, cx + ring] {
        if (x_lo..=x_hi).contains(&x) {
            (y0..=y1).for_each(|y| visit(x, y));
        }
    }
}

/// Offers `entry` to `best`, the `k` nearest so far in (squared distance, id) order. An
/// insertion by swaps: `best` is a handful long, where `Vec::insert` would call memmove.
fn keep_nearest<Id: Copy + PartialOrd>(best: &mut Vec<(f64, Id)>, k: usize, entry: (f64, Id)) {
    if k == 0 || (best.len() == k && entry >= best[k - 1]) {
        return;
    }
    if best.len() == k {
        best.pop();
    }
    best.push(entry);
    for i in (1..best.len()).rev() {
        if best[i] >= best[i - 1] {
            break;
        }
        best.swap(i, i - 1);
    }
}

/// After searching `ring` rings of cells of side `cell` around a point, whether any point
/// outside them could still be nearer than its k-th nearest (`kth`, once k are found) and within the radius: each is more than
/// `ring` cells away in x or y (less a hair, against rounding in the cell arithmetic).
fn ring_is_enough(ring: usize, cell: f64, radius_squared: f64, kth: Option<f64>) -> bool {
    let beyond = (ring as f64 - 1e-6).max(0.0) * cell;
    beyond * beyond >= radius_squared || kth.is_some_and(|d| d < beyond * beyond)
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
        [grid_cell(p[0], self.cell), grid_cell(p[1], self.cell)]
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
        let mut best: Vec<(f64, u64)> = Vec::with_capacity(k.min(self.len) + 1);
        let offer = |best: &mut Vec<(f64, u64)>, id: u64, q: &[f64; 3]| {
            let d = squared_distance(p, q);
            if id != except && d <= radius_squared {
                keep_nearest(best, k, (d, id));
            }
        };
        if k == 0 {
            return best;
        }
        // one ring more than the radius reaches, against rounding in the cell arithmetic
        let rings = ((max_distance / self.cell).ceil() + 1.0).min(1e6) as i64;
        if (2 * rings + 1).pow(2) as usize >= self.cells.len() {
            self.cells.values().flatten().for_each(|(id, q)| offer(&mut best, *id, q));
            return best;
        }
        let [cx, cy] = self.cell_of(p);
        for ring in 0..=rings {
            ring_of_cells(cx, cy, ring, [[-CELL_LIMIT, CELL_LIMIT]; 2], |x, y| {
                self.cells.get(&[x, y]).into_iter().flatten().for_each(|(id, q)| offer(&mut best, *id, q));
            });
            if ring_is_enough(ring as usize, self.cell, radius_squared, best.get(k - 1).map(|b| b.0)) {
                break;
            }
        }
        best
    }
}

/// The cell of coordinate `c` in cells of side `cell`. Far-off coordinates share the outermost
/// cells, so that no neighbour arithmetic (a cell plus a ring) overflows; every grid here
/// uses it.
pub(crate) fn grid_cell(c: f64, cell: f64) -> i64 {
    (c / cell).floor().clamp(-(CELL_LIMIT as f64), CELL_LIMIT as f64) as i64
}

/// The outermost cell index of the unbounded grids.
const CELL_LIMIT: i64 = 1_000_000_000_000;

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
    fn every_search_finds_what_a_scan_finds_even_on_ties() {
        for (n, k, d, cell) in [(5, 4, 10.0, 1.25), (300, 4, 3.0, 0.5), (300, 8, 50.0, 2.0), (100, 1, 0.5, 0.25), (2000, 4, 10.0, 1.25)] {
            let points = lattice(n, n as u64);
            let swept = by_scan(&points, k, d * d);
            assert_eq!(by_tree(&points, k, d * d), swept, "tree: n {n}, k {k}, d {d}");
            assert_eq!(by_grid(&points, k, d * d), swept, "frame grid: n {n}, k {k}, d {d}");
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
    fn distances_that_square_to_zero_tie_by_index_in_the_tree_too() {
        // 1e-170 squared underflows to 0: point 0 is as near to point 2 as point 1 is
        let mut points = vec![[1e-170, 0.0, 0.0], [0.0; 3], [0.0; 3]];
        points.extend((0..1100).map(|i| [10.0 + f64::from(i), 5.0, 0.0]));
        assert_eq!(by_tree(&points, 1, 100.0)[2], by_scan(&points, 1, 100.0)[2]);
        assert_eq!(by_tree(&points, 1, 100.0)[2], vec![0]);
    }

    #[test]
    fn vast_spans_and_huge_k_cost_no_more_than_the_points_found() {
        // spans whose product overflows, and no point within reach of another
        let points: Vec<[f64; 3]> = (0..1000).map(|i| [f64::from(i) * 1e157, f64::from(i % 7) * 1e157, 0.0]).collect();
        assert!(by_grid(&points, 4, 1e8).iter().all(Vec::is_empty));
        // spans past f64's range (the scan answers), and cells whose squares vanish
        let vast: Vec<[f64; 3]> = (0..1000).map(|i| [f64::from(i - 500) * 3e305, f64::from(i % 50) * 100.0, 0.0]).collect();
        assert_eq!(by_grid(&vast, 4, 1e12), by_scan(&vast, 4, 1e12));
        let tiny: Vec<[f64; 3]> = (0..40).map(|i| [f64::from(i) * 1e-170, 0.0, 0.0]).collect();
        assert_eq!(by_grid(&tiny, 3, 0.0), by_scan(&tiny, 3, 0.0), "squared distances that underflow to 0 are within 0");
        // a line of 1,000 with k above what any point finds: each ring is a cell or two of the grid
        // (walking whole rings, this took some 16 billion cell visits)
        let line: Vec<[f64; 3]> = (0..1000).map(|i| [f64::from(i) * 0.1, 0.0, 0.0]).collect();
        assert_eq!(by_grid(&line, 1000, 200.0 * 200.0)[0].len(), 999);
        // k far above the points: each list holds what was found, not k
        let few: Vec<[f64; 3]> = (0..40).map(|i| [f64::from(i), 0.0, 0.0]).collect();
        let near = nearest_neighbours(&few, 1_000_000, 2.5);
        assert_eq!(near[0], vec![1, 2]);
        assert!(near.iter().all(|n| n.capacity() <= 5), "lists sized by what they hold");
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
        let line: Vec<[f64; 3]> = (0..50).map(|i| [f64::from(i), 0.0, 0.0]).collect();
        assert_eq!(by_grid(&line, 2, 100.0), by_scan(&line, 2, 100.0), "all on one line");
        assert_eq!(by_grid(&[[0.0; 3], [1e150, 0.0, 0.0]], 1, 1e302), vec![vec![1], vec![0]], "far apart");
        assert_eq!(nearest_neighbours(&points, 3, 1.0)[0], vec![1, 2, 3]);
    }
}
