//! The occupancy grid, laid out as `nav_msgs/OccupancyGrid`: row-major from the cell at
//! `origin` (its lower-left corner), x along rows; each cell -1 (unknown) or 0..=100 (the
//! probability, in percent, that it is occupied).

use serde::{Deserialize, Serialize};

/// A cell index `(column, row)`.
pub type Cell = (u32, u32);

/// What a cell is, after the thresholds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CellState {
    Unknown,
    Free,
    Occupied,
}

/// Where occupancy values turn into free and occupied, as map_server's `free_thresh` and
/// `occupied_thresh` (in percent here, the grid's own unit). Values between are unknown.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GridThresholds {
    /// A cell with a value at or below this is free (map_server: 0.25).
    pub free_max: i8,
    /// A cell with a value at or above this is occupied (map_server: 0.65).
    pub occupied_min: i8,
}

impl Default for GridThresholds {
    fn default() -> Self {
        GridThresholds { free_max: 25, occupied_min: 65 }
    }
}

impl GridThresholds {
    pub fn validate(&self) -> Result<(), GridError> {
        if !(0..=100).contains(&self.free_max) || !(0..=100).contains(&self.occupied_min) || self.free_max >= self.occupied_min {
            return Err(GridError::Thresholds { free_max: self.free_max, occupied_min: self.occupied_min });
        }
        Ok(())
    }

    pub fn state(&self, value: i8) -> CellState {
        if value < 0 {
            CellState::Unknown
        } else if value <= self.free_max {
            CellState::Free
        } else if value >= self.occupied_min {
            CellState::Occupied
        } else {
            CellState::Unknown
        }
    }
}

/// A grid that cannot be used, and why.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GridError {
    #[error("resolution must be a finite number > 0, got {0}")]
    Resolution(f32),
    #[error("origin must be finite, got {0:?}")]
    Origin([f64; 2]),
    #[error("{width} x {height} cells need {expected} values, the data has {actual}")]
    Size { width: u32, height: u32, expected: u64, actual: usize },
    #[error("cell value {value} at index {index} is outside -1..=100")]
    Value { index: usize, value: i8 },
    #[error("thresholds must satisfy 0 <= free_max < occupied_min <= 100, got {free_max} and {occupied_min}")]
    Thresholds { free_max: i8, occupied_min: i8 },
    #[error("a patch of {width} x {height} cells at ({x}, {y}) does not fit in the {grid_width} x {grid_height} grid")]
    PatchOutside { x: i32, y: i32, width: u32, height: u32, grid_width: u32, grid_height: u32 },
}

/// A rectangle of new values for a grid, as `map_msgs/OccupancyGridUpdate` carries one (Nav2's
/// costmaps send them on `costmap_updates` after their first full grid).
#[derive(Clone, Debug, PartialEq)]
pub struct GridPatch {
    /// The patch's lower-left cell.
    pub x: i32,
    pub y: i32,
    pub width: u32,
    pub height: u32,
    /// Row-major values, as the grid's.
    pub data: Vec<i8>,
}

/// An occupancy grid in the map frame. The origin's orientation is taken as the identity, as
/// SLAM and map_server publish it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OccupancyGrid {
    /// Metres per cell; `f32` as in the message, so a grid sent over ROS decides the same.
    pub resolution: f32,
    /// Map-frame position of the lower-left corner of cell (0, 0), metres.
    pub origin: [f64; 2],
    pub width: u32,
    pub height: u32,
    /// Row-major values, -1 unknown or 0..=100.
    pub data: Vec<i8>,
}

impl OccupancyGrid {
    /// A grid of unknown cells.
    pub fn unknown(resolution: f32, origin: [f64; 2], width: u32, height: u32) -> Self {
        OccupancyGrid { resolution, origin, width, height, data: vec![-1; width as usize * height as usize] }
    }

    /// Checks the shape and the values, so later code can index without checks.
    pub fn validate(&self) -> Result<(), GridError> {
        if !(self.resolution.is_finite() && self.resolution > 0.0) {
            return Err(GridError::Resolution(self.resolution));
        }
        if !self.origin.iter().all(|c| c.is_finite()) {
            return Err(GridError::Origin(self.origin));
        }
        let expected = u64::from(self.width) * u64::from(self.height);
        if expected != self.data.len() as u64 {
            return Err(GridError::Size { width: self.width, height: self.height, expected, actual: self.data.len() });
        }
        if let Some((index, &value)) = self.data.iter().enumerate().find(|(_, v)| **v < -1 || **v > 100) {
            return Err(GridError::Value { index, value });
        }
        Ok(())
    }

    /// Writes a patch over the grid; a patch that does not fit, or whose data or values are
    /// wrong, leaves the grid as it was.
    pub fn apply(&mut self, patch: &GridPatch) -> Result<(), GridError> {
        let fits = patch.x >= 0
            && patch.y >= 0
            && u64::from(patch.x as u32) + u64::from(patch.width) <= u64::from(self.width)
            && u64::from(patch.y as u32) + u64::from(patch.height) <= u64::from(self.height);
        if !fits {
            let (grid_width, grid_height) = (self.width, self.height);
            return Err(GridError::PatchOutside {
                x: patch.x,
                y: patch.y,
                width: patch.width,
                height: patch.height,
                grid_width,
                grid_height,
            });
        }
        let expected = u64::from(patch.width) * u64::from(patch.height);
        if expected != patch.data.len() as u64 {
            return Err(GridError::Size { width: patch.width, height: patch.height, expected, actual: patch.data.len() });
        }
        if let Some((index, &value)) = patch.data.iter().enumerate().find(|(_, v)| **v < -1 || **v > 100) {
            return Err(GridError::Value { index, value });
        }
        if patch.width == 0 {
            return Ok(());
        }
        for (row, values) in patch.data.chunks(patch.width as usize).enumerate() {
            let start = self.index((patch.x as u32, patch.y as u32 + row as u32));
            self.data[start..start + values.len()].copy_from_slice(values);
        }
        Ok(())
    }

    /// A grid drawn in text, top row first: `#` occupied, `.` free, anything else unknown; for
    /// examples and tests.
    ///
    /// ```
    /// use srgnav::exploration::{CellState, GridThresholds, OccupancyGrid};
    /// let g = OccupancyGrid::from_text(&["#?", ".."], 1.0);
    /// assert_eq!(g.state((0, 1), &GridThresholds::default()), CellState::Occupied);
    /// assert_eq!(g.state((1, 0), &GridThresholds::default()), CellState::Free);
    /// ```
    pub fn from_text(rows: &[&str], resolution: f32) -> OccupancyGrid {
        let height = rows.len() as u32;
        let width = rows.iter().map(|r| r.chars().count()).max().unwrap_or(0) as u32;
        let mut grid = OccupancyGrid::unknown(resolution, [0.0, 0.0], width, height);
        for (k, line) in rows.iter().enumerate() {
            for (col, ch) in line.chars().enumerate() {
                let value = match ch {
                    '#' => 100,
                    '.' => 0,
                    _ => -1,
                };
                grid.set((col as u32, height - 1 - k as u32), value);
            }
        }
        grid
    }

    pub fn resolution(&self) -> f64 {
        f64::from(self.resolution)
    }

    /// The cell holding map point `(x, y)`, if it is on the grid.
    pub fn cell_at(&self, x: f64, y: f64) -> Option<Cell> {
        let r = self.resolution();
        let (col, row) = (((x - self.origin[0]) / r).floor(), ((y - self.origin[1]) / r).floor());
        (col >= 0.0 && row >= 0.0 && col < f64::from(self.width) && row < f64::from(self.height)).then_some((col as u32, row as u32))
    }

    /// The map point at the centre of a cell.
    pub fn center(&self, (col, row): Cell) -> [f64; 2] {
        let r = self.resolution();
        [self.origin[0] + (f64::from(col) + 0.5) * r, self.origin[1] + (f64::from(row) + 0.5) * r]
    }

    pub fn index(&self, (col, row): Cell) -> usize {
        row as usize * self.width as usize + col as usize
    }

    pub fn value(&self, cell: Cell) -> i8 {
        self.data[self.index(cell)]
    }

    pub fn set(&mut self, cell: Cell, value: i8) {
        let i = self.index(cell);
        self.data[i] = value;
    }

    pub fn state(&self, cell: Cell, thresholds: &GridThresholds) -> CellState {
        thresholds.state(self.value(cell))
    }

    /// The cells of the grid that the box from `lo` to `hi` (map points) overlaps, row by row.
    pub fn cells_within(&self, lo: [f64; 2], hi: [f64; 2]) -> impl Iterator<Item = Cell> + use<> {
        let r = self.resolution();
        let span = |lo: f64, hi: f64, origin: f64, cells: u32| {
            let first = ((lo - origin) / r).floor().max(0.0).min(f64::from(cells)) as u32;
            let last = ((hi - origin) / r).floor().max(-1.0).min(f64::from(cells) - 1.0);
            first..(last + 1.0) as u32
        };
        let cols = span(lo[0], hi[0], self.origin[0], self.width);
        span(lo[1], hi[1], self.origin[1], self.height).flat_map(move |row| cols.clone().map(move |col| (col, row)))
    }

    /// The 4 or 8 neighbours of a cell that lie on the grid.
    pub fn neighbours(&self, (col, row): Cell, eight: bool) -> impl Iterator<Item = Cell> + '_ {
        const STEPS: [(i64, i64); 8] = [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)];
        let count = if eight { 8 } else { 4 };
        STEPS[..count].iter().filter_map(move |&(dc, dr)| {
            let (c, r) = (i64::from(col) + dc, i64::from(row) + dr);
            (c >= 0 && r >= 0 && c < i64::from(self.width) && r < i64::from(self.height)).then_some((c as u32, r as u32))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_patch_writes_its_rectangle_and_a_bad_one_changes_nothing() {
        let mut grid = OccupancyGrid::unknown(0.5, [0.0, 0.0], 4, 3);
        grid.apply(&GridPatch { x: 1, y: 1, width: 2, height: 2, data: vec![0, 100, 50, 0] }).unwrap();
        assert_eq!(grid.data, [-1, -1, -1, -1, -1, 0, 100, -1, -1, 50, 0, -1]);
        let before = grid.clone();
        for bad in [
            GridPatch { x: 3, y: 0, width: 2, height: 1, data: vec![0, 0] },
            GridPatch { x: -1, y: 0, width: 1, height: 1, data: vec![0] },
            GridPatch { x: 0, y: 0, width: 2, height: 1, data: vec![0] },
            GridPatch { x: 0, y: 0, width: 1, height: 1, data: vec![101] },
        ] {
            assert!(grid.apply(&bad).is_err(), "{bad:?}");
        }
        assert_eq!(grid, before);
    }

    #[test]
    fn cells_and_centres_follow_the_message_layout() {
        let grid = OccupancyGrid::unknown(0.5, [-1.0, 2.0], 4, 3);
        assert_eq!(grid.cell_at(-1.0, 2.0), Some((0, 0)));
        assert_eq!(grid.cell_at(0.74, 2.6), Some((3, 1)));
        assert_eq!(grid.cell_at(1.0, 2.0), None, "x = origin + width * resolution is off the grid");
        assert_eq!(grid.cell_at(-1.01, 2.0), None);
        assert_eq!(grid.center((3, 1)), [0.75, 2.75]);
        assert_eq!(grid.index((3, 1)), 7);
        let cells: Vec<Cell> = grid.cells_within([-0.9, 2.4], [-0.4, 2.6]).collect();
        assert_eq!(cells, vec![(0, 0), (1, 0), (0, 1), (1, 1)]);
        assert_eq!(grid.cells_within([-5.0, -5.0], [-4.0, -4.0]).count(), 0, "off the grid");
        assert_eq!(grid.cells_within([-5.0, -5.0], [9.0, 9.0]).count(), 12, "clamped to the grid");
    }

    #[test]
    fn thresholds_split_values_as_map_server_does() {
        let t = GridThresholds::default();
        assert_eq!(
            [-1, 0, 25, 26, 64, 65, 100].map(|v| t.state(v)),
            [
                CellState::Unknown,
                CellState::Free,
                CellState::Free,
                CellState::Unknown,
                CellState::Unknown,
                CellState::Occupied,
                CellState::Occupied
            ]
        );
        assert!(GridThresholds { free_max: 70, occupied_min: 65 }.validate().is_err());
    }

    #[test]
    fn bad_grids_are_named() {
        let mut grid = OccupancyGrid::unknown(0.25, [0.0, 0.0], 3, 2);
        assert!(grid.validate().is_ok());
        grid.data.pop();
        assert_eq!(grid.validate(), Err(GridError::Size { width: 3, height: 2, expected: 6, actual: 5 }));
        grid.data.push(101);
        assert_eq!(grid.validate(), Err(GridError::Value { index: 5, value: 101 }));
        grid.data[5] = 0;
        grid.resolution = f32::NAN;
        assert!(matches!(grid.validate(), Err(GridError::Resolution(_))));
    }
}
