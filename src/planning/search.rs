//! Shortest paths over a costmap's open cells: A* to one goal, as Nav2's planner server plans
//! (NavFn's `tolerance`: a goal in an obstacle is planned to the nearest open cell within it),
//! and the distance from every cell to a set of cells (the geodesic distance SPL measures).
//! Moves are 8-connected; a diagonal only between two open orthogonal neighbours, so paths do
//! not cut corners. A found path is pulled straight where the costmap allows.

use super::Costmap;
use crate::exploration::Cell;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// A path from the robot to a goal.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// Map points from the start to the end, joined by straight open segments.
    pub points: Vec<[f64; 2]>,
    /// Metres along `points`.
    pub length: f64,
}

/// The cells one move from `cell` with the move's length, metres.
fn moves(costmap: &Costmap, cell: Cell) -> impl Iterator<Item = (Cell, f64)> + '_ {
    const STEPS: [(i64, i64); 8] = [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)];
    let r = costmap.resolution();
    let on = move |c: i64, w: i64| c >= 0 && w >= 0 && c < i64::from(costmap.width()) && w < i64::from(costmap.height());
    STEPS.iter().filter_map(move |&(dc, dr)| {
        let (c, w) = (i64::from(cell.0) + dc, i64::from(cell.1) + dr);
        if !on(c, w) || !costmap.open((c as u32, w as u32)) {
            return None;
        }
        let diagonal = dc != 0 && dr != 0;
        if diagonal && !(costmap.open((c as u32, cell.1)) && costmap.open((cell.0, w as u32))) {
            return None;
        }
        Some(((c as u32, w as u32), if diagonal { r * std::f64::consts::SQRT_2 } else { r }))
    })
}

/// Octile distance between two cells, metres: a lower bound of the path between them.
fn octile(costmap: &Costmap, a: Cell, b: Cell) -> f64 {
    let (dx, dy) = (f64::from(a.0.abs_diff(b.0)), f64::from(a.1.abs_diff(b.1)));
    costmap.resolution() * (dx.max(dy) + (std::f64::consts::SQRT_2 - 1.0) * dx.min(dy))
}

/// Orders f64 keys totally, for the heap; the keys are finite and non-negative.
#[derive(Clone, Copy, PartialEq)]
struct Key(f64);
impl Eq for Key {}
impl PartialOrd for Key {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Key {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

/// A path from `start` to `goal`, or to the open cell nearest it within `tolerance` metres
/// when the goal's own cell is closed. The start's cell may be closed (the robot has come too
/// near an obstacle it has just seen): the search leaves it, as Nav2's planners clear the
/// robot's own cell. `None` when the start is off the grid or no open cell near the goal can
/// be reached.
pub fn plan(costmap: &Costmap, start: [f64; 2], goal: [f64; 2], tolerance: f64) -> Option<Plan> {
    let from = costmap.cell_at(start)?;
    let to = costmap.nearest_open(goal, tolerance)?;
    let cells = a_star(costmap, from, to)?;
    // from where the robot stands, not its cell's centre, which may lie behind it
    let mut points = pull_straight(costmap, start, &cells);
    if costmap.cell_at(goal) == Some(to) {
        points.push(goal);
    }
    points.dedup();
    let length = points.windows(2).map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1])).sum();
    Some(Plan { points, length })
}

fn a_star(costmap: &Costmap, from: Cell, to: Cell) -> Option<Vec<Cell>> {
    let n = costmap.width() as usize * costmap.height() as usize;
    let mut best = vec![f64::INFINITY; n];
    let mut came_from = vec![u32::MAX; n];
    let mut heap = BinaryHeap::new();
    best[costmap.index(from)] = 0.0;
    heap.push(Reverse((Key(octile(costmap, from, to)), from)));
    while let Some(Reverse((Key(f), cell))) = heap.pop() {
        if cell == to {
            return Some(walk_back(costmap, &came_from, to));
        }
        let here = best[costmap.index(cell)];
        if f > here + octile(costmap, cell, to) + 1e-9 {
            continue;
        }
        for (next, step) in moves(costmap, cell) {
            let i = costmap.index(next);
            if here + step < best[i] - 1e-12 {
                best[i] = here + step;
                came_from[i] = costmap.index(cell) as u32;
                heap.push(Reverse((Key(here + step + octile(costmap, next, to)), next)));
            }
        }
    }
    None
}

fn walk_back(costmap: &Costmap, came_from: &[u32], to: Cell) -> Vec<Cell> {
    let width = costmap.width() as usize;
    let mut cells = vec![to];
    let mut i = costmap.index(to);
    while came_from[i] != u32::MAX {
        i = came_from[i] as usize;
        cells.push(((i % width) as u32, (i / width) as u32));
    }
    cells.reverse();
    cells
}

/// `first` (a point in the first cell, where the robot stands) and the other cells' centres,
/// with every run of them that one open straight segment covers replaced by its two ends.
fn pull_straight(costmap: &Costmap, first: [f64; 2], cells: &[Cell]) -> Vec<[f64; 2]> {
    let mut centres: Vec<[f64; 2]> = cells.iter().map(|&c| costmap.center(c)).collect();
    if let Some(c) = centres.first_mut() {
        *c = first;
    }
    let mut points = Vec::new();
    let mut anchor = 0;
    while anchor < centres.len() {
        points.push(centres[anchor]);
        let mut reach = anchor + 1;
        while reach + 1 < centres.len() && costmap.segment_open(centres[anchor], centres[reach + 1]) {
            reach += 1;
        }
        anchor = reach;
    }
    points
}

/// Metres from every cell to the nearest of `sources` along open cells (infinite where none
/// can be reached); the sources count whatever their own cells are.
pub fn distance_field(costmap: &Costmap, sources: impl IntoIterator<Item = Cell>) -> Vec<f32> {
    let n = costmap.width() as usize * costmap.height() as usize;
    let mut metres = vec![f64::INFINITY; n];
    let mut heap = BinaryHeap::new();
    for cell in sources {
        metres[costmap.index(cell)] = 0.0;
        heap.push(Reverse((Key(0.0), cell)));
    }
    while let Some(Reverse((Key(here), cell))) = heap.pop() {
        if here > metres[costmap.index(cell)] {
            continue;
        }
        // moves are symmetric between open cells, so distances to the sources are distances from them
        for (next, step) in moves(costmap, cell) {
            let i = costmap.index(next);
            if here + step < metres[i] {
                metres[i] = here + step;
                heap.push(Reverse((Key(here + step), next)));
            }
        }
    }
    metres.into_iter().map(|m| m as f32).collect()
}

/// From `cell` down `field` to a source (a cell of distance 0), as map points joined by open
/// straight segments: the shortest way the field measures. Empty when `cell` cannot reach one.
pub fn descend(costmap: &Costmap, field: &[f32], cell: Cell) -> Vec<[f64; 2]> {
    let cells = descent(costmap, field, cell);
    if cells.is_empty() { Vec::new() } else { pull_straight(costmap, costmap.center(cell), &cells) }
}

/// The cells from `cell` down `field` to a source: each the neighbour the field's distance came
/// through.
fn descent(costmap: &Costmap, field: &[f32], cell: Cell) -> Vec<Cell> {
    let mut cells = vec![cell];
    let mut here = cell;
    // each move lowers the distance by at least a cell: the walk is bounded by the grid's size
    while field[costmap.index(here)] > 0.0 && field[costmap.index(here)].is_finite() {
        let Some((next, _)) = moves(costmap, here)
            .map(|(next, step)| (next, f64::from(field[costmap.index(next)]) + step))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .filter(|&(next, _)| field[costmap.index(next)] < field[costmap.index(here)])
        else {
            return Vec::new();
        };
        cells.push(next);
        here = next;
    }
    if field[costmap.index(here)].is_finite() { cells } else { Vec::new() }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::exploration::{GridThresholds, OccupancyGrid};

    fn costmap(rows: &[&str]) -> Costmap {
        // a zero radius: each obstacle closes only its own cell
        Costmap::new(&OccupancyGrid::from_text(rows, 1.0), &GridThresholds::default(), 0.0)
    }

    #[test]
    fn a_plan_goes_round_a_wall_without_cutting_its_corner() {
        let c = costmap(&[
            ".....", //
            "..#..", "..#..", "..#..",
        ]);
        let plan = plan(&c, [0.5, 0.5], [4.5, 0.5], 0.0).unwrap();
        // up the left side to the row above the wall, across, and down: pulled straight from
        // (0.5, 0.5) to (1.5, 3.5), to (3.5, 3.5), to the goal
        assert_eq!(plan.points, vec![[0.5, 0.5], [1.5, 3.5], [3.5, 3.5], [4.5, 0.5]]);
        let expected = 2.0 * 10f64.sqrt() + 2.0;
        assert!((plan.length - expected).abs() < 1e-9, "{}", plan.length);
        // from off its cell's centre, the plan starts where the robot stands, not at the centre
        let off = super::plan(&c, [0.8, 0.3], [4.5, 0.5], 0.0).unwrap();
        assert_eq!(off.points[0], [0.8, 0.3]);
        assert_ne!(off.points[1], [0.5, 0.5], "{:?}", off.points);
    }

    #[test]
    fn a_goal_in_an_obstacle_is_planned_to_the_nearest_open_cell_within_tolerance() {
        let c = costmap(&["....#"]);
        let plan = plan(&c, [0.5, 0.5], [4.5, 0.5], 1.0).unwrap();
        assert_eq!(plan.points.last(), Some(&[3.5, 0.5]));
        assert!(super::plan(&c, [0.5, 0.5], [4.5, 0.5], 0.5).is_none(), "no open cell within 0.5 m");
        // walled off
        let shut = costmap(&["..#.."]);
        assert!(super::plan(&shut, [0.5, 0.5], [4.5, 0.5], 0.0).is_none());
    }

    #[test]
    fn the_distance_field_measures_round_walls_and_descends_to_its_source() {
        let c = costmap(&[
            ".....", //
            "..#..", "..#..",
        ]);
        let field = distance_field(&c, [(4, 0)]);
        // from (0, 0): a diagonal and a step up to the top row, two along it, a diagonal and a
        // step down; no diagonal past the wall's corner
        assert!((f64::from(field[c.index((0, 0))]) - (4.0 + 2.0 * std::f64::consts::SQRT_2)).abs() < 1e-5);
        assert!(field[c.index((2, 0))].is_infinite(), "the wall's own cell");
        let cells = descent(&c, &field, (0, 0));
        assert_eq!((cells.first(), cells.last(), cells.len()), (Some(&(0, 0)), Some(&(4, 0)), 7));
        assert!(descent(&c, &field, (2, 0)).is_empty());
        // pulled straight: up to the top row beside the wall, along it, and down
        let path = descend(&c, &field, (0, 0));
        assert_eq!((path.first(), path.last()), (Some(&[0.5, 0.5]), Some(&[4.5, 0.5])));
        let length: f64 = path.windows(2).map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1])).sum();
        assert!(length <= f64::from(field[c.index((0, 0))]) + 1e-5, "{length}");
    }
}
