//! Frontier search, after explore_lite's rule (docs/evaluation.md, "Exploring"):
//!
//! - a frontier cell is an unknown cell with a free cell among its 4 neighbours;
//! - the search is breadth-first over free cells (4-connected) from the free cell nearest the
//!   robot, so only frontiers the robot can reach over known free space are found;
//! - frontier cells are grown into frontiers over 8-connectivity; each keeps its size, the mean
//!   of its cells, and its cell nearest the robot;
//! - frontiers shorter than `min_size` metres are dropped, and the rest are ranked by
//!   `potential_scale * distance * resolution - gain_scale * size * resolution`.

use super::grid::{Cell, CellState, GridThresholds, OccupancyGrid};
use crate::error::ParamError;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// One frontier: a connected run of frontier cells.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Frontier {
    /// Number of cells.
    pub size: usize,
    /// Mean of the cells' centres, map frame: the goal explore_lite sends.
    pub centroid: [f64; 2],
    /// The cell nearest the robot, map frame.
    pub nearest: [f64; 2],
    /// Straight-line distance from the robot to `nearest`, metres.
    pub distance: f64,
}

/// How frontiers are found and ranked; the defaults are explore_lite's ROS 2 parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FrontierParams {
    /// Frontiers shorter than this are dropped, metres (explore_lite: 0.75).
    pub min_size: f64,
    /// The weight of the distance in the cost (explore_lite's ROS 2 port: 3.0).
    pub potential_scale: f64,
    /// The weight of the size in the cost (explore_lite: 1.0).
    pub gain_scale: f64,
    /// A frontier whose centroid is within this many cells of a goal given up on is skipped
    /// (explore_lite: 2).
    pub blacklist_cells: f64,
    /// The search starts from the free cell nearest the robot within this distance, metres.
    pub start_search_radius: f64,
}

impl Default for FrontierParams {
    fn default() -> Self {
        FrontierParams { min_size: 0.75, potential_scale: 3.0, gain_scale: 1.0, blacklist_cells: 2.0, start_search_radius: 1.0 }
    }
}

impl FrontierParams {
    pub fn validate(&self) -> Result<(), ParamError> {
        ParamError::check_non_negative(&[
            ("min_size", self.min_size),
            ("potential_scale", self.potential_scale),
            ("gain_scale", self.gain_scale),
            ("blacklist_cells", self.blacklist_cells),
            ("start_search_radius", self.start_search_radius),
        ])
        .map_err(|e| e.within("frontier"))
    }
}

impl FrontierParams {
    /// explore_lite's cost of a frontier: lower goes first.
    pub fn cost(&self, frontier: &Frontier, resolution: f64) -> f64 {
        self.potential_scale * frontier.distance * resolution - self.gain_scale * frontier.size as f64 * resolution
    }
}

/// The frontiers reachable from `robot` (map x, y) over known free space, cheapest first
/// (ties by distance, then position, so the order is deterministic). `None` when the robot is
/// not on the grid's known free space (no free cell within `start_search_radius`).
pub fn find_frontiers(
    grid: &OccupancyGrid,
    thresholds: &GridThresholds,
    params: &FrontierParams,
    robot: [f64; 2],
) -> Option<Vec<Frontier>> {
    let start = nearest_free_cell(grid, thresholds, robot, params.start_search_radius)?;
    let n = grid.data.len();
    let (mut visited, mut in_frontier) = (vec![false; n], vec![false; n]);
    let mut frontiers = Vec::new();
    let mut queue = VecDeque::from([start]);
    visited[grid.index(start)] = true;
    while let Some(cell) = queue.pop_front() {
        for next in grid.neighbours(cell, false) {
            let i = grid.index(next);
            match grid.state(next, thresholds) {
                CellState::Free if !visited[i] => {
                    visited[i] = true;
                    queue.push_back(next);
                }
                CellState::Unknown if !in_frontier[i] => {
                    let frontier = grow_frontier(grid, thresholds, next, robot, &mut in_frontier);
                    if frontier.size as f64 * grid.resolution() >= params.min_size {
                        frontiers.push(frontier);
                    }
                }
                _ => {}
            }
        }
    }
    let r = grid.resolution();
    frontiers.sort_by(|a, b| {
        params
            .cost(a, r)
            .total_cmp(&params.cost(b, r))
            .then(a.distance.total_cmp(&b.distance))
            .then(a.centroid[0].total_cmp(&b.centroid[0]))
            .then(a.centroid[1].total_cmp(&b.centroid[1]))
    });
    Some(frontiers)
}

/// An unknown cell with a free 4-neighbour.
fn is_frontier_cell(grid: &OccupancyGrid, thresholds: &GridThresholds, cell: Cell) -> bool {
    grid.state(cell, thresholds) == CellState::Unknown && grid.neighbours(cell, false).any(|c| grid.state(c, thresholds) == CellState::Free)
}

/// The frontier grown over 8-connected frontier cells from `first`.
fn grow_frontier(grid: &OccupancyGrid, thresholds: &GridThresholds, first: Cell, robot: [f64; 2], in_frontier: &mut [bool]) -> Frontier {
    let (mut size, mut sum) = (0usize, [0.0f64; 2]);
    let (mut nearest, mut distance) = (grid.center(first), f64::INFINITY);
    let mark = |c: Cell| !std::mem::replace(&mut in_frontier[grid.index(c)], true);
    flood_frontier(grid, thresholds, first, mark, |cell| {
        let p = grid.center(cell);
        size += 1;
        sum[0] += p[0];
        sum[1] += p[1];
        let d = (p[0] - robot[0]).hypot(p[1] - robot[1]);
        if d < distance {
            (nearest, distance) = (p, d);
        }
    });
    Frontier { size, centroid: [sum[0] / size as f64, sum[1] / size as f64], nearest, distance }
}

/// The cells of the frontier that holds `cell` (none when it is no frontier cell): for an
/// evaluation that asks what lies beyond a frontier. Costs the frontier's size, not the grid's.
pub fn frontier_cells(grid: &OccupancyGrid, thresholds: &GridThresholds, cell: Cell) -> Vec<Cell> {
    if cell.0 >= grid.width || cell.1 >= grid.height || !is_frontier_cell(grid, thresholds, cell) {
        return Vec::new();
    }
    let mut seen = std::collections::HashSet::new();
    let mut cells = Vec::new();
    flood_frontier(grid, thresholds, cell, |c| seen.insert(c), |c| cells.push(c));
    cells
}

/// Visits every cell of the frontier grown over 8-connected frontier cells from `first` (a
/// frontier cell) once; `mark` marks a cell and says whether it was unmarked.
fn flood_frontier(
    grid: &OccupancyGrid,
    thresholds: &GridThresholds,
    first: Cell,
    mut mark: impl FnMut(Cell) -> bool,
    mut visit: impl FnMut(Cell),
) {
    mark(first);
    let mut queue = VecDeque::from([first]);
    while let Some(cell) = queue.pop_front() {
        visit(cell);
        for next in grid.neighbours(cell, true) {
            if is_frontier_cell(grid, thresholds, next) && mark(next) {
                queue.push_back(next);
            }
        }
    }
}

/// The free cell nearest `point` within `radius` metres (the robot's own cell when free).
fn nearest_free_cell(grid: &OccupancyGrid, thresholds: &GridThresholds, point: [f64; 2], radius: f64) -> Option<Cell> {
    let r = grid.resolution();
    // float-to-int casts saturate, and the sums saturate too: a pose far off the grid is empty
    let reach = (radius / r).ceil() as i64;
    let col = ((point[0] - grid.origin[0]) / r).floor() as i64;
    let row = ((point[1] - grid.origin[1]) / r).floor() as i64;
    let mut best: Option<(f64, Cell)> = None;
    for c in col.saturating_sub(reach).max(0)..=col.saturating_add(reach).min(i64::from(grid.width) - 1) {
        for w in row.saturating_sub(reach).max(0)..=row.saturating_add(reach).min(i64::from(grid.height) - 1) {
            let cell = (c as u32, w as u32);
            if grid.state(cell, thresholds) != CellState::Free {
                continue;
            }
            let p = grid.center(cell);
            let d = (p[0] - point[0]).hypot(p[1] - point[1]);
            if d <= radius.max(r) && best.is_none_or(|(bd, _)| d < bd) {
                best = Some((d, cell));
            }
        }
    }
    best.map(|(_, cell)| cell)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A grid of 1 m cells with the origin at (0, 0).
    fn grid(rows: &[&str]) -> OccupancyGrid {
        OccupancyGrid::from_text(rows, 1.0)
    }

    fn search(g: &OccupancyGrid, robot: [f64; 2]) -> Vec<Frontier> {
        let params = FrontierParams { min_size: 1.0, ..FrontierParams::default() };
        find_frontiers(g, &GridThresholds::default(), &params, robot).expect("the robot is on free space")
    }

    #[test]
    fn a_closed_room_with_one_open_door_has_one_frontier_at_the_door() {
        // the room is columns 1..=4, rows 1..=3; the door is the gap at column 5, row 2
        let g = grid(&[
            "???????", //
            "######?", "#....#?", "#.....?", "#....#?", "######?",
        ]);
        let frontiers = search(&g, [2.5, 2.5]);
        assert_eq!(frontiers.len(), 1, "{frontiers:?}");
        let f = &frontiers[0];
        // the unknown cell beyond the door (6, 2) is the only one with a free 4-neighbour
        assert_eq!(f.size, 1);
        assert_eq!(f.centroid, [6.5, 2.5]);
        assert_eq!(f.nearest, [6.5, 2.5]);
        assert!((f.distance - 4.0).abs() < 1e-12);
    }

    #[test]
    fn a_frontier_with_no_known_free_path_is_skipped() {
        // the right room borders unknown space but a wall cuts it off from the robot
        let g = grid(&[
            "#######", //
            "#..#..?", "#..#..?", "#######",
        ]);
        assert!(search(&g, [1.5, 1.5]).is_empty());
        let from_right = search(&g, [4.5, 1.5]);
        assert_eq!(from_right.len(), 1);
        assert_eq!(from_right[0].size, 2);
        assert_eq!(from_right[0].centroid, [6.5, 2.0]);
    }

    #[test]
    fn cheaper_frontiers_come_first_and_small_ones_are_dropped() {
        // five frontier cells along the top (2 m away) and one to the right (5 m away)
        let g = grid(&[
            "???????", //
            "#.....#", "#.....?", "#######",
        ]);
        let params = FrontierParams { min_size: 1.0, potential_scale: 3.0, gain_scale: 1.0, ..FrontierParams::default() };
        let frontiers = find_frontiers(&g, &GridThresholds::default(), &params, [1.5, 1.5]).unwrap();
        // costs: 3 * 2 - 5 = 1 and 3 * 5 - 1 = 14
        assert_eq!(frontiers.iter().map(|f| f.size).collect::<Vec<_>>(), vec![5, 1]);
        assert_eq!(frontiers[0].centroid, [3.5, 3.5]);
        let big = FrontierParams { min_size: 2.0, ..params };
        assert_eq!(find_frontiers(&g, &GridThresholds::default(), &big, [1.5, 1.5]).unwrap().len(), 1);
    }

    #[test]
    fn a_frontiers_cells_are_the_run_of_frontier_cells_through_the_one_asked_for() {
        // two runs: the three cells above the room, and the one right of the door
        let g = grid(&[
            "?????", //
            "#...#", "#....?", "#####",
        ]);
        // (col, row), row 0 at the bottom
        let mut top = frontier_cells(&g, &GridThresholds::default(), (2, 3));
        top.sort_unstable();
        assert_eq!(top, vec![(1, 3), (2, 3), (3, 3)]);
        assert_eq!(frontier_cells(&g, &GridThresholds::default(), (5, 1)), vec![(5, 1)]);
        // a free cell, an unknown cell with no free neighbour and a cell off the grid are none
        for none in [(2, 1), (0, 3), (9, 9)] {
            assert!(frontier_cells(&g, &GridThresholds::default(), none).is_empty(), "{none:?}");
        }
        let size = search(&g, [2.5, 1.5]).iter().map(|f| f.size).sum::<usize>();
        assert_eq!(size, 4, "the search finds the same cells");
    }

    #[test]
    fn the_robot_off_free_space_starts_from_the_nearest_free_cell() {
        let g = grid(&["#?#", "#.#", "###"]);
        assert_eq!(search(&g, [1.5, 0.6]).len(), 1, "robot in the wall cell below the free one");
        let params = FrontierParams { min_size: 1.0, ..FrontierParams::default() };
        for far in [[40.0, 40.0], [1e300, -1e300]] {
            assert_eq!(find_frontiers(&g, &GridThresholds::default(), &params, far), None, "robot off the grid at {far:?}");
        }
    }
}
