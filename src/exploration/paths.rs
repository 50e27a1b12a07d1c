//! Path lengths over known free space: what a goal costs the robot. Dijkstra over the free
//! cells, 8-connected (a diagonal step only between two free orthogonal neighbours, so paths
//! do not cut wall corners). Fine maps are pooled first into cells of at least 0.2 m, so the
//! search itself does not grow with the SLAM resolution (the pooling pass still reads every
//! fine cell once): a coarse cell is free only when it holds a free cell and no occupied one.

use super::grid::{Cell, CellState, GridThresholds, OccupancyGrid};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Coarse cells are at least this large, metres.
const COARSE_CELL: f64 = 0.2;
/// A point is within this many cell widths of its own cell's centre.
const HALF_DIAGONAL: f64 = 0.7072;

/// Path lengths from one point to every reachable free cell.
#[derive(Clone, Debug)]
pub struct PathLengths {
    coarse: OccupancyGrid,
    /// Metres from the start, per coarse cell; infinite where unreachable.
    metres: Vec<f32>,
}

impl PathLengths {
    /// From the free cell nearest `start` within `start_radius` metres; `None` when there is
    /// none (the robot is off the known free space).
    pub fn from(grid: &OccupancyGrid, thresholds: &GridThresholds, start: [f64; 2], start_radius: f64) -> Option<PathLengths> {
        let coarse = pool(grid, thresholds);
        let first = nearest_free(&coarse, start, start_radius)?;
        let metres = dijkstra(&coarse, first);
        Some(PathLengths { coarse, metres })
    }

    /// Metres to the reachable free cell nearest `point` within `radius` (that cell's path
    /// length plus the straight step from it to `point`); `None` when no reachable free cell is
    /// that close.
    pub fn to(&self, point: [f64; 2], radius: f64) -> Option<f64> {
        let r = self.coarse.resolution();
        let reach = (radius / r).ceil() as i64;
        let (col, row) = cell_of(&self.coarse, point);
        let mut best: Option<f64> = None;
        for c in col.saturating_sub(reach).max(0)..=col.saturating_add(reach).min(i64::from(self.coarse.width) - 1) {
            for w in row.saturating_sub(reach).max(0)..=row.saturating_add(reach).min(i64::from(self.coarse.height) - 1) {
                let cell = (c as u32, w as u32);
                let along = f64::from(self.metres[self.coarse.index(cell)]);
                let centre = self.coarse.center(cell);
                let step = (centre[0] - point[0]).hypot(centre[1] - point[1]);
                if along.is_finite() && step <= radius.max(r * HALF_DIAGONAL) {
                    best = Some(best.map_or(along + step, |b: f64| b.min(along + step)));
                }
            }
        }
        best
    }
}

fn cell_of(grid: &OccupancyGrid, point: [f64; 2]) -> (i64, i64) {
    let r = grid.resolution();
    (((point[0] - grid.origin[0]) / r).floor() as i64, ((point[1] - grid.origin[1]) / r).floor() as i64)
}

/// The grid with cells of at least [`COARSE_CELL`] metres, values 0 (free), 100 (occupied) or
/// -1 (unknown).
fn pool(grid: &OccupancyGrid, thresholds: &GridThresholds) -> OccupancyGrid {
    let factor = (COARSE_CELL / grid.resolution()).ceil().max(1.0) as u32;
    let (width, height) = (grid.width.div_ceil(factor), grid.height.div_ceil(factor));
    let mut coarse = OccupancyGrid::unknown(grid.resolution * factor as f32, grid.origin, width, height);
    for row in 0..grid.height {
        for col in 0..grid.width {
            let target = (col / factor, row / factor);
            let value = match (grid.state((col, row), thresholds), coarse.value(target)) {
                (CellState::Occupied, _) | (_, 100) => 100,
                (CellState::Free, _) => 0,
                (CellState::Unknown, v) => v,
            };
            coarse.set(target, value);
        }
    }
    coarse
}

fn nearest_free(grid: &OccupancyGrid, point: [f64; 2], radius: f64) -> Option<Cell> {
    let r = grid.resolution();
    let reach = (radius / r).ceil() as i64;
    let (col, row) = cell_of(grid, point);
    let mut best: Option<(f64, Cell)> = None;
    for c in col.saturating_sub(reach).max(0)..=col.saturating_add(reach).min(i64::from(grid.width) - 1) {
        for w in row.saturating_sub(reach).max(0)..=row.saturating_add(reach).min(i64::from(grid.height) - 1) {
            let cell = (c as u32, w as u32);
            if grid.value(cell) != 0 {
                continue;
            }
            let p = grid.center(cell);
            let d = (p[0] - point[0]).hypot(p[1] - point[1]);
            if d <= radius.max(r * HALF_DIAGONAL) && best.is_none_or(|(bd, _)| d < bd) {
                best = Some((d, cell));
            }
        }
    }
    best.map(|(_, cell)| cell)
}

fn dijkstra(grid: &OccupancyGrid, start: Cell) -> Vec<f32> {
    let r = grid.resolution() as f32;
    let mut metres = vec![f32::INFINITY; grid.data.len()];
    let free = |cell: Cell| grid.value(cell) == 0;
    let mut heap = BinaryHeap::new();
    metres[grid.index(start)] = 0.0;
    // f32 is not Ord: its bits order the same for the non-negative values used here
    heap.push(Reverse((0f32.to_bits(), start)));
    while let Some(Reverse((bits, cell))) = heap.pop() {
        let here = f32::from_bits(bits);
        if here > metres[grid.index(cell)] {
            continue;
        }
        for next in grid.neighbours(cell, true) {
            if !free(next) {
                continue;
            }
            let diagonal = next.0 != cell.0 && next.1 != cell.1;
            if diagonal && !(free((next.0, cell.1)) && free((cell.0, next.1))) {
                continue;
            }
            let step = if diagonal { r * std::f32::consts::SQRT_2 } else { r };
            let i = grid.index(next);
            if here + step < metres[i] {
                metres[i] = here + step;
                heap.push(Reverse(((here + step).to_bits(), next)));
            }
        }
    }
    metres
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(rows: &[&str]) -> OccupancyGrid {
        OccupancyGrid::from_text(rows, 1.0)
    }

    #[test]
    fn path_lengths_go_round_walls_and_not_through_unknown_space() {
        // a wall between the two halves, open only at the top; unknown cells are no path
        let g = grid(&[
            ".......", //
            "...#...", "...#...", "...#??.",
        ]);
        let paths = PathLengths::from(&g, &GridThresholds::default(), [0.5, 0.5], 0.5).unwrap();
        // straight along the bottom row: 2 m to (2.5, 0.5)
        assert!((paths.to([2.5, 0.5], 0.1).unwrap() - 2.0).abs() < 1e-5);
        // to (4.5, 1.5) round the wall's top, no corner cut: 2 diagonals to (2, 2), then up,
        // across the top of the wall and down: 2√2 + 5
        let around = paths.to([4.5, 1.5], 0.1).unwrap();
        assert!((around - (2.0 * 2f64.sqrt() + 5.0)).abs() < 1e-5, "{around}");
        // (4.5, 0.5) is unknown: no free cell within 0.1 m, so no path
        assert_eq!(paths.to([4.5, 0.5], 0.1), None);
        // off the free space: no start
        assert!(PathLengths::from(&g, &GridThresholds::default(), [3.5, 1.5], 0.4).is_none());
    }

    #[test]
    fn fine_maps_are_pooled_and_keep_their_walls() {
        // 0.05 m cells: pooled by 4 into 0.2 m cells; a wall one fine cell thick still blocks
        let mut g = OccupancyGrid::unknown(0.05, [0.0, 0.0], 40, 40);
        for row in 0..40 {
            for col in 0..40 {
                let wall = col == 21 && row < 36;
                g.set((col, row), if wall { 100 } else { 0 });
            }
        }
        let paths = PathLengths::from(&g, &GridThresholds::default(), [0.3, 0.3], 0.3).unwrap();
        let across = paths.to([1.7, 0.3], 0.2).unwrap();
        assert!(across > 2.0 * 1.5, "the wall is walked round, up to its end at 1.8 m: {across}");
    }
}
