//! What the simulated robot's range sensor sees of the scene, and the map it builds from it.
//!
//! The true occupancy of a scene is rasterised once: a cell is free when its centre lies on a
//! region's floor (its outline, or its box where the source has none) or on a navigation
//! edge, and occupied otherwise, where a wall passes through it, or where its centre lies in
//! the footprint of an object in the way ([`crate::scene::Object::obstructs`]: furniture
//! standing on the floor). From wherever the robot stands the sensor casts rays over its field
//! of view (all round for a look-around), up to the sight range, each stopping at the first
//! occupied cell: a sensor low enough to see the furniture's legs and sides. The robot starts knowing nothing:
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

/// One cell the sensor sees.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SeenCell {
    pub index: u32,
    pub occupied: bool,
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
        grid.data.fill(100);
        for floor in &floors {
            let (lo, hi) = bounds(floor.iter().copied(), 0.0);
            for cell in grid.cells_within(lo, hi) {
                if point_in_polygon(floor, grid.center(cell)) {
                    grid.set(cell, 0);
                }
            }
        }
        for &(a, b) in &edges {
            let (lo, hi) = bounds([a, b].into_iter(), EDGE_CLEARANCE);
            for cell in grid.cells_within(lo, hi) {
                if segment_distance(grid.center(cell), a, b) <= EDGE_CLEARANCE {
                    grid.set(cell, 0);
                }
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
        // waypoints stand on free cells, whatever the rasterising of walls did to them
        for w in &scene.nav.waypoints {
            if let Some(cell) = grid.cell_at(w.position.x, w.position.y) {
                grid.set(cell, 0);
            }
        }
        // furniture last: a generated house's waypoint may lie under a bed
        for object in scene.obstacles() {
            mark_footprint(&mut grid, &object.footprint());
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

    /// The cells a sensor at `(x, y)` sees within `range` and `field` (heading and half-width,
    /// radians; `None` all round): rays every `ray_step` radians, marched in half cells, each
    /// ending at the first occupied cell. The robot's own cell and its neighbours are seen
    /// whatever the field. A cell two rays cross is listed twice: writing it again costs less
    /// than remembering it.
    pub fn seen_from(&self, x: f64, y: f64, range: f64, field: Option<(f64, f64)>) -> Vec<SeenCell> {
        let g = &self.grid;
        let r = g.resolution();
        // rays on one lattice of bearings, so that a view's rays are some of a look-around's
        let rays_all_round = (TAU / (r / range.max(r)).min(1f64.to_radians())).ceil() as i64;
        let ray_step = TAU / rays_all_round as f64;
        let (first, last) = match field {
            Some((heading, half)) if half < TAU / 2.0 => {
                (((heading - half) / ray_step).ceil() as i64, ((heading + half) / ray_step).floor() as i64)
            }
            _ => (0, rays_all_round - 1),
        };
        let mut out = Vec::new();
        let record = |cell: (u32, u32), out: &mut Vec<SeenCell>| {
            // a ray's samples are half a cell apart: each cell once per ray
            let index = g.index(cell) as u32;
            if out.last().is_none_or(|last: &SeenCell| last.index != index) {
                out.push(SeenCell { index, occupied: g.value(cell) != 0 });
            }
        };
        if let Some(here) = g.cell_at(x, y) {
            for cell in std::iter::once(here).chain(g.neighbours(here, true)) {
                record(cell, &mut out);
            }
        }
        for k in first..=last {
            let angle = k as f64 * ray_step;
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

/// Marks occupied every cell whose centre lies in `footprint`.
fn mark_footprint(grid: &mut OccupancyGrid, footprint: &crate::scene::Footprint) {
    let extent = footprint.half[0].hypot(footprint.half[1]);
    for cell in grid.cells_within(footprint.centre.map(|c| c - extent), footprint.centre.map(|c| c + extent)) {
        if footprint.contains(grid.center(cell)) {
            grid.set(cell, 100);
        }
    }
}

/// The box around `points`, grown by `margin`.
fn bounds(points: impl Iterator<Item = [f64; 2]>, margin: f64) -> ([f64; 2], [f64; 2]) {
    points.fold(([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]), |(lo, hi), [x, y]| {
        ([lo[0].min(x - margin), lo[1].min(y - margin)], [hi[0].max(x + margin), hi[1].max(y + margin)])
    })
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
        let seen = truth.seen_from(2.0, 1.5, 6.0, None);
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

    #[test]
    fn furniture_on_the_floor_is_in_the_way_and_a_view_sees_only_its_field() {
        let mut scene = room();
        let object = |id, category: &str, size: [f64; 3], z| crate::scene::Object {
            id,
            category: category.into(),
            position: Point::new(3.25, 1.75, z),
            size,
            region: 0,
            yaw: 0.0,
        };
        scene.objects = vec![object(0, "bed", [1.0, 1.0, 0.6], 0.3), object(1, "cushion", [0.4, 0.4, 0.2], 0.1)];
        let truth = TruthMap::new(&scene, 0.5);
        assert!(!truth.free_at(3.2, 1.7), "the bed's footprint");
        scene.objects.remove(0);
        assert!(TruthMap::new(&scene, 0.5).free_at(3.2, 1.7), "a cushion is no obstacle");
        // facing +x with a 90-degree field: nothing more than a cell behind the robot is seen
        let ahead = truth.seen_from(2.0, 1.5, 6.0, Some((0.0, std::f64::consts::FRAC_PI_4)));
        let g = &truth.grid;
        assert!(ahead.iter().all(|c| g.center((c.index % g.width, c.index / g.width))[0] >= 2.0 - 0.75));
        assert!(ahead.iter().any(|c| c.occupied && truth.grid.center((c.index % g.width, c.index / g.width))[0] < 4.0), "the bed");
    }
}
