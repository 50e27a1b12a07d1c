//! What the simulated robot's range sensor sees of the scene, and the map it builds from it.
//!
//! The true occupancy of a scene is rasterised once: a cell is free when its centre lies on a
//! region's floor (its outline, or its box where the source has none) or on a navigation
//! edge, and occupied otherwise or where a wall passes through it. From each waypoint the
//! sensor casts rays all round, up to the sight range, each stopping at the first occupied
//! cell; a view keeps the cells within the field of view. The robot starts knowing nothing:
//! every cell it has seen is written into its grid as free (0) or occupied (100), and that
//! grid is what the navigator gets, in process as over ROS.

use crate::exploration::OccupancyGrid;
use crate::scene::{Region, Scene, point_in_polygon};
use std::f64::consts::TAU;

/// Cells this close to a navigation edge are free, metres: edges cross doorways and, in
/// Matterport3D scenes, the gaps between room outlines.
const EDGE_CLEARANCE: f64 = 0.3;
/// Free space is framed by this much occupied margin, metres.
const MARGIN: f64 = 1.0;

/// One cell seen from a waypoint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SeenCell {
    pub index: u32,
    pub occupied: bool,
    /// Direction from the waypoint to the cell's centre, radians counter-clockwise from +x.
    pub bearing: f32,
    /// The robot's own cell and its neighbours: seen whatever the heading.
    pub close: bool,
}

/// The true occupancy of a scene, on the grid the robot maps into.
#[derive(Clone, Debug)]
pub struct TruthMap {
    /// 0 free, 100 occupied.
    pub grid: OccupancyGrid,
}

impl TruthMap {
    pub fn new(scene: &Scene, resolution: f32) -> Self {
        let r = f64::from(resolution);
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        let mut extend = |x: f64, y: f64| {
            lo = [lo[0].min(x), lo[1].min(y)];
            hi = [hi[0].max(x), hi[1].max(y)];
        };
        for region in &scene.regions {
            for [x, y] in region.footprint() {
                extend(x, y);
            }
        }
        for w in &scene.nav.waypoints {
            extend(w.position.x, w.position.y);
        }
        if !lo[0].is_finite() {
            (lo, hi) = ([0.0; 2], [0.0; 2]);
        }
        // the origin on a multiple of the resolution keeps cells aligned with axis walls
        let origin = [((lo[0] - MARGIN) / r).floor() * r, ((lo[1] - MARGIN) / r).floor() * r];
        let width = (((hi[0] + MARGIN - origin[0]) / r).ceil() as u32).max(1);
        let height = (((hi[1] + MARGIN - origin[1]) / r).ceil() as u32).max(1);
        let mut grid = OccupancyGrid::unknown(resolution, origin, width, height);
        let floors: Vec<Vec<[f64; 2]>> = scene.regions.iter().map(Region::footprint).collect();
        let edges: Vec<([f64; 2], [f64; 2])> = scene
            .nav
            .edges
            .iter()
            .map(|&[a, b]| {
                let (p, q) = (&scene.nav.waypoints[a].position, &scene.nav.waypoints[b].position);
                ([p.x, p.y], [q.x, q.y])
            })
            .collect();
        for row in 0..height {
            for col in 0..width {
                let c = grid.center((col, row));
                let free = floors.iter().any(|f| point_in_polygon(f, c))
                    || edges.iter().any(|&(a, b)| segment_distance(c, a, b) <= EDGE_CLEARANCE);
                grid.set((col, row), if free { 0 } else { 100 });
            }
        }
        for wall in &scene.walls {
            let length = (wall.to[0] - wall.from[0]).hypot(wall.to[1] - wall.from[1]);
            let samples = (length / (r / 4.0)).ceil().max(1.0) as usize;
            for s in 0..=samples {
                let t = s as f64 / samples as f64;
                let (x, y) = (wall.from[0] + t * (wall.to[0] - wall.from[0]), wall.from[1] + t * (wall.to[1] - wall.from[1]));
                if let Some(cell) = grid.cell_at(x, y) {
                    grid.set(cell, 100);
                }
            }
        }
        // waypoints stand on free cells, whatever the rasterising did to them
        for w in &scene.nav.waypoints {
            if let Some(cell) = grid.cell_at(w.position.x, w.position.y) {
                grid.set(cell, 0);
            }
        }
        TruthMap { grid }
    }

    /// A grid of the same shape with every cell unknown: what the robot knows at the start.
    pub fn blank(&self) -> OccupancyGrid {
        let g = &self.grid;
        OccupancyGrid::unknown(g.resolution, g.origin, g.width, g.height)
    }

    /// Whether the map point `(x, y)` is free (off the grid is not).
    pub fn free_at(&self, x: f64, y: f64) -> bool {
        self.grid.cell_at(x, y).is_some_and(|c| self.grid.value(c) == 0)
    }

    /// The cells a sensor at `(x, y)` sees all round within `range`: rays every `ray_step`
    /// radians, marched in half cells, each ending at the first occupied cell.
    pub fn seen_from(&self, x: f64, y: f64, range: f64) -> Vec<SeenCell> {
        let g = &self.grid;
        let r = g.resolution();
        let ray_step = (r / range.max(r)).min(1f64.to_radians());
        let rays = (TAU / ray_step).ceil() as usize;
        let mut seen = vec![false; g.data.len()];
        let mut out = Vec::new();
        let here = g.cell_at(x, y);
        let mut record = |cell: (u32, u32), out: &mut Vec<SeenCell>| {
            let index = g.index(cell);
            if std::mem::replace(&mut seen[index], true) {
                return;
            }
            let c = g.center(cell);
            let close = here.is_some_and(|(hc, hr)| cell.0.abs_diff(hc) <= 1 && cell.1.abs_diff(hr) <= 1);
            out.push(SeenCell { index: index as u32, occupied: g.value(cell) != 0, bearing: (c[1] - y).atan2(c[0] - x) as f32, close });
        };
        for k in 0..rays {
            let angle = k as f64 * TAU / rays as f64;
            let (dx, dy) = (angle.cos(), angle.sin());
            let mut t = 0.0;
            while t <= range {
                let Some(cell) = g.cell_at(x + t * dx, y + t * dy) else { break };
                record(cell, &mut out);
                if g.value(cell) != 0 {
                    break;
                }
                t += r / 2.0;
            }
        }
        out
    }
}

fn segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let length2 = dx * dx + dy * dy;
    let t = if length2 > 0.0 { (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / length2).clamp(0.0, 1.0) } else { 0.0 };
    (p[0] - a[0] - t * dx).hypot(p[1] - a[1] - t * dy)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Aabb, NavGraph, Point, Wall, Waypoint};

    /// One 4 m x 3 m room at the origin, walled all round, with one waypoint in its middle.
    fn room() -> Scene {
        let region = Region {
            id: 0,
            label: "bedroom".into(),
            level: 0,
            center: Point::new(2.0, 1.5, 0.0),
            bbox: Aabb { min: Point::new(0.0, 0.0, 0.0), max: Point::new(4.0, 3.0, 2.5) },
            floor_polygon: None,
        };
        let corners = [[0.0, 0.0], [4.0, 0.0], [4.0, 3.0], [0.0, 3.0]];
        let walls = (0..4).map(|i| Wall { from: corners[i], to: corners[(i + 1) % 4] }).collect();
        let nav = NavGraph {
            waypoints: vec![Waypoint { name: "w".into(), position: Point::new(2.0, 1.5, 0.0), region: 0 }],
            edges: vec![],
            visible: vec![],
        };
        Scene { name: "room".into(), source: "test".into(), regions: vec![region], objects: vec![], nav, walls }
    }

    #[test]
    fn a_walled_room_is_free_inside_and_its_walls_stop_the_rays() {
        let truth = TruthMap::new(&room(), 0.5);
        let g = &truth.grid;
        assert_eq!(g.origin, [-1.0, -1.0]);
        assert!(truth.free_at(2.2, 1.3));
        assert!(!truth.free_at(-0.5, 1.5), "outside the room");
        assert!(!truth.free_at(0.1, 1.5), "the wall's cell");
        let seen = truth.seen_from(2.0, 1.5, 6.0);
        let seen_free: std::collections::BTreeSet<u32> = seen.iter().filter(|c| !c.occupied).map(|c| c.index).collect();
        // every free cell of the room is seen (nothing blocks the view inside it) ...
        let mut room_free = 0;
        for row in 0..g.height {
            for col in 0..g.width {
                if g.value((col, row)) == 0 {
                    room_free += 1;
                    assert!(seen_free.contains(&(g.index((col, row)) as u32)), "free cell {col},{row} not seen");
                }
            }
        }
        assert_eq!(seen_free.len(), room_free);
        assert!(room_free >= 6 * 5, "the 4 m x 3 m room has at least 30 free 0.5 m cells, got {room_free}");
        // ... and nothing beyond the walls: wall x = 0 and 4 are columns 2 and 10, y = 0 and 3 rows 2 and 8
        for c in &seen {
            let (col, row) = (c.index % g.width, c.index / g.width);
            assert!((2..=10).contains(&col) && (2..=8).contains(&row), "cell {col},{row} seen through a wall");
        }
        assert!(seen.iter().any(|c| c.occupied));
    }
}
