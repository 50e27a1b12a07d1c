//! Where the robot's body may stand: a grid's obstacles grown by the robot's radius, as Nav2's
//! inflation layer marks the cells within the inscribed radius of an obstacle lethal. Unknown
//! cells are traversable, as Nav2's planners take them with `allow_unknown: true` (their
//! default). Obstacles are only ever added, so the costmap is kept up to date cell by cell.

use crate::exploration::{Cell, CellState, GridThresholds, OccupancyGrid};

/// A grid's cells, each either open to the robot's centre or within its radius of an obstacle.
#[derive(Clone, Debug)]
pub struct Costmap {
    resolution: f64,
    origin: [f64; 2],
    width: u32,
    height: u32,
    /// Per cell, how many obstacle cells lie within the radius of it: 0 is open.
    blocking: Vec<u16>,
    /// Cell offsets within the radius of an obstacle cell.
    kernel: Vec<(i32, i32)>,
}

impl Costmap {
    /// The costmap of `grid` for a robot of `radius` metres: an obstacle fills its cell, so a
    /// cell is closed when its centre lies within `radius` of an obstacle cell's edge (its
    /// centre within `radius` plus half a cell).
    pub fn new(grid: &OccupancyGrid, thresholds: &GridThresholds, radius: f64) -> Self {
        let r = grid.resolution();
        let reach = radius.max(0.0) / r + 0.5;
        let span = reach.floor() as i32;
        let kernel = (-span..=span)
            .flat_map(|dc| (-span..=span).map(move |dr| (dc, dr)))
            .filter(|&(dc, dr)| f64::from(dc).hypot(f64::from(dr)) <= reach + 1e-9)
            .collect();
        let mut costmap = Costmap {
            resolution: r,
            origin: grid.origin,
            width: grid.width,
            height: grid.height,
            blocking: vec![0; grid.data.len()],
            kernel,
        };
        for row in 0..grid.height {
            for col in 0..grid.width {
                if grid.state((col, row), thresholds) == CellState::Occupied {
                    costmap.add_obstacle((col, row));
                }
            }
        }
        costmap
    }

    /// Marks `cell` an obstacle (it was not one before).
    pub fn add_obstacle(&mut self, (col, row): Cell) {
        for &(dc, dr) in &self.kernel {
            let (c, r) = (col as i64 + i64::from(dc), row as i64 + i64::from(dr));
            if c >= 0 && r >= 0 && c < i64::from(self.width) && r < i64::from(self.height) {
                let i = r as usize * self.width as usize + c as usize;
                self.blocking[i] = self.blocking[i].saturating_add(1);
            }
        }
    }

    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    pub fn resolution(&self) -> f64 {
        self.resolution
    }

    pub fn index(&self, (col, row): Cell) -> usize {
        row as usize * self.width as usize + col as usize
    }

    /// Whether the robot's centre may be in `cell`.
    pub fn open(&self, cell: Cell) -> bool {
        self.blocking[self.index(cell)] == 0
    }

    /// Whether the robot's centre may be at map point `p` (off the grid it may not).
    pub fn open_at(&self, p: [f64; 2]) -> bool {
        self.cell_at(p).is_some_and(|c| self.open(c))
    }

    /// The cell holding map point `p`, if it is on the grid.
    pub fn cell_at(&self, p: [f64; 2]) -> Option<Cell> {
        let (col, row) = (((p[0] - self.origin[0]) / self.resolution).floor(), ((p[1] - self.origin[1]) / self.resolution).floor());
        (col >= 0.0 && row >= 0.0 && col < f64::from(self.width) && row < f64::from(self.height)).then_some((col as u32, row as u32))
    }

    pub fn center(&self, (col, row): Cell) -> [f64; 2] {
        let r = self.resolution;
        [self.origin[0] + (f64::from(col) + 0.5) * r, self.origin[1] + (f64::from(row) + 0.5) * r]
    }

    /// The open cell nearest `p` within `radius` metres (`p`'s own cell when open).
    pub fn nearest_open(&self, p: [f64; 2], radius: f64) -> Option<Cell> {
        self.nearest_where(p, radius, |_| true)
    }

    /// The open cell nearest `p` within `radius` metres that `wanted` accepts (`p`'s own cell
    /// when it is one).
    pub fn nearest_where(&self, p: [f64; 2], radius: f64, wanted: impl Fn(Cell) -> bool) -> Option<Cell> {
        let fits = |c: Cell| self.open(c) && wanted(c);
        if let Some(c) = self.cell_at(p).filter(|&c| fits(c)) {
            return Some(c);
        }
        let span = (radius / self.resolution).ceil() as i64 + 1;
        let (col, row) =
            (((p[0] - self.origin[0]) / self.resolution).floor() as i64, ((p[1] - self.origin[1]) / self.resolution).floor() as i64);
        let mut best: Option<(f64, Cell)> = None;
        for c in (col - span).max(0)..=(col + span).min(i64::from(self.width) - 1) {
            for r in (row - span).max(0)..=(row + span).min(i64::from(self.height) - 1) {
                let cell = (c as u32, r as u32);
                let q = self.center(cell);
                let d = (q[0] - p[0]).hypot(q[1] - p[1]);
                if d <= radius && best.is_none_or(|(bd, _)| d < bd) && fits(cell) {
                    best = Some((d, cell));
                }
            }
        }
        best.map(|(_, c)| c)
    }

    /// Whether the straight segment from `a` to `b` stays on open cells, sampled every quarter
    /// cell; it may not slip diagonally between two closed cells, as the planner's moves may not.
    pub fn segment_open(&self, a: [f64; 2], b: [f64; 2]) -> bool {
        let length = (b[0] - a[0]).hypot(b[1] - a[1]);
        let samples = (length / (self.resolution / 4.0)).ceil().max(1.0) as usize;
        let mut last: Option<Cell> = None;
        for s in 0..=samples {
            let t = s as f64 / samples as f64;
            let Some(cell) = self.cell_at([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]).filter(|&c| self.open(c)) else {
                return false;
            };
            if let Some(prev) = last
                && prev.0 != cell.0
                && prev.1 != cell.1
                && !(self.open((cell.0, prev.1)) && self.open((prev.0, cell.1)))
            {
                return false;
            }
            last = Some(cell);
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn obstacles_grow_by_the_radius_plus_half_a_cell() {
        // one obstacle cell in the middle of a 9 x 9 grid of 0.1 m cells
        let mut grid = OccupancyGrid::from_text(&["........."; 9], 0.1);
        grid.set((4, 4), 100);
        let costmap = Costmap::new(&grid, &GridThresholds::default(), 0.18);
        // reach 1.8 + 0.5 = 2.3 cells: (6, 4) is 2 cells away, closed; (7, 4) open; the
        // diagonal (6, 6) is 2.83 cells away, open; (6, 5) is 2.24, closed
        assert!(!costmap.open((6, 4)));
        assert!(costmap.open((7, 4)));
        assert!(costmap.open((6, 6)));
        assert!(!costmap.open((6, 5)));
        assert!(!costmap.open_at([0.45, 0.45]), "the obstacle itself");
        // the nearest open cells are the diagonal ones two cells off each axis, 0.283 m away
        let c = costmap.center(costmap.nearest_open([0.45, 0.45], 0.5).unwrap());
        assert!(((c[0] - 0.45).hypot(c[1] - 0.45) - 0.2 * 2f64.sqrt()).abs() < 1e-6, "{c:?}");
        assert_eq!(costmap.nearest_open([0.45, 0.45], 0.25), None);
        assert!(!costmap.segment_open([0.05, 0.45], [0.85, 0.45]));
        assert!(costmap.segment_open([0.05, 0.05], [0.85, 0.05]));
    }

    #[test]
    fn a_segment_does_not_slip_between_two_diagonal_obstacles() {
        // open cells (0, 1) and (1, 0), touching at a corner between the obstacles
        let grid = OccupancyGrid::from_text(&[".#", "#."], 1.0);
        let costmap = Costmap::new(&grid, &GridThresholds::default(), 0.0);
        assert!(!costmap.segment_open([0.5, 1.5], [1.5, 0.5]));
        assert!(costmap.segment_open([1.2, 0.5], [1.8, 0.5]));
    }

    #[test]
    fn unknown_cells_are_open_and_obstacles_can_be_added() {
        let grid = OccupancyGrid::from_text(&["???", "???", "???"], 0.1);
        let mut costmap = Costmap::new(&grid, &GridThresholds::default(), 0.06);
        assert!((0..3).all(|c| (0..3).all(|r| costmap.open((c, r)))));
        costmap.add_obstacle((0, 0));
        // reach 0.6 + 0.5 = 1.1 cells
        assert!(!costmap.open((0, 0)) && !costmap.open((1, 0)) && !costmap.open((0, 1)));
        assert!(costmap.open((1, 1)));
    }
}
