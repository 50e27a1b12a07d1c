//! Walls derived from region floor outlines, for scenes that come without walls.
//!
//! Matterport3D's `.house` files describe rooms (regions with floor polygons) but no walls, so
//! without help line of sight there falls back to a coarse region rule that sees too much. Here
//! every edge of every region's floor outline becomes a wall, and a door of a given width is cut
//! wherever the navigation graph crosses an outline: the graph's edges are known to be
//! traversable, so where one leaves a room there must be an opening.

use super::{Scene, Wall};

/// Width of the doors cut where navigation edges cross room outlines, metres.
pub const DERIVED_DOOR_WIDTH: f64 = 1.0;

/// Wall pieces shorter than this (metres) are dropped.
const MIN_PIECE: f64 = 0.01;

/// Walls along every edge of every region's floor polygon (closing edge included; the bbox
/// rectangle for a region without a polygon), with a gap of `door_width`, centred on the crossing
/// and along the polygon edge, wherever a navigation edge crosses a polygon edge. Gaps that
/// overlap on one polygon edge merge; pieces shorter than 1 cm are dropped.
///
/// Output order is deterministic: by region, then polygon edge, then along the edge from its
/// first vertex. A boundary shared by two regions gives two coincident walls, one per region.
pub fn walls_from_floors(scene: &Scene, door_width: f64) -> Vec<Wall> {
    let half = door_width.max(0.0) / 2.0;
    let xy = |i: usize| {
        let p = &scene.nav.waypoints[i].position;
        [p.x, p.y]
    };
    let crossings: Vec<([f64; 2], [f64; 2])> = scene.nav.edges.iter().map(|&[a, b]| (xy(a), xy(b))).collect();
    let mut walls = Vec::new();
    for region in &scene.regions {
        let polygon = region.footprint();
        let n = polygon.len();
        for i in 0..n {
            let (p, q) = (polygon[i], polygon[(i + 1) % n]);
            let length = (q[0] - p[0]).hypot(q[1] - p[1]);
            if length < MIN_PIECE {
                continue;
            }
            let mut gaps: Vec<(f64, f64)> =
                crossings.iter().filter_map(|&(a, b)| crossing(p, q, a, b)).map(|t| (t * length - half, t * length + half)).collect();
            gaps.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.total_cmp(&y.1)));
            let at = |s: f64| {
                if s <= 0.0 {
                    p
                } else if s >= length {
                    q
                } else {
                    let f = s / length;
                    [p[0] + (q[0] - p[0]) * f, p[1] + (q[1] - p[1]) * f]
                }
            };
            // Sweep along the edge: `cursor` is where the current wall piece starts; a gap that
            // starts before the cursor extends the previous gap (merging).
            let mut cursor = 0.0_f64;
            for (start, end) in gaps {
                if start - cursor >= MIN_PIECE {
                    walls.push(Wall { from: at(cursor), to: at(start.min(length)) });
                }
                cursor = cursor.max(end);
                if cursor >= length {
                    break;
                }
            }
            if length - cursor >= MIN_PIECE {
                walls.push(Wall { from: at(cursor), to: q });
            }
        }
    }
    walls
}

/// Where segment `a`-`b` crosses segment `p`-`q`, as a fraction along `p`-`q`; `None` when they
/// do not meet or are parallel. Touching at an end counts as crossing.
fn crossing(p: [f64; 2], q: [f64; 2], a: [f64; 2], b: [f64; 2]) -> Option<f64> {
    const EPS: f64 = 1e-9;
    let d = [q[0] - p[0], q[1] - p[1]];
    let e = [b[0] - a[0], b[1] - a[1]];
    let cross = |u: [f64; 2], v: [f64; 2]| u[0] * v[1] - u[1] * v[0];
    let denom = cross(d, e);
    if denom.abs() < EPS * (d[0].hypot(d[1]) * e[0].hypot(e[1])).max(EPS) {
        return None;
    }
    let ap = [a[0] - p[0], a[1] - p[1]];
    let t = cross(ap, e) / denom;
    let u = cross(ap, d) / denom;
    ((-EPS..=1.0 + EPS).contains(&t) && (-EPS..=1.0 + EPS).contains(&u)).then_some(t.clamp(0.0, 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Aabb, NavGraph, Point, Region, Waypoint};

    fn region(id: usize, polygon: Option<Vec<[f64; 2]>>, x0: f64, x1: f64) -> Region {
        Region {
            id,
            label: "room".into(),
            level: 0,
            center: Point::new((x0 + x1) / 2.0, 0.5, 0.0),
            bbox: Aabb { min: Point::new(x0, 0.0, 0.0), max: Point::new(x1, 1.0, 2.5) },
            floor_polygon: polygon,
        }
    }

    /// Room 0 is [0,1]x[0,1], room 1 is [1,2]x[0,1], both counter-clockwise from their
    /// lower-left corner; the shared edge is room 0's second edge, (1,0)->(1,1), and room 1's
    /// closing edge, (1,1)->(1,0). Waypoints as (region, x, y), edges as index pairs.
    fn two_rooms(waypoints: &[(usize, f64, f64)], edges: &[[usize; 2]]) -> Scene {
        Scene {
            name: "two".into(),
            source: "test".into(),
            regions: vec![
                region(0, Some(vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]), 0.0, 1.0),
                region(1, Some(vec![[1.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 1.0]]), 1.0, 2.0),
            ],
            objects: Vec::new(),
            nav: NavGraph {
                waypoints: waypoints
                    .iter()
                    .enumerate()
                    .map(|(i, &(region, x, y))| Waypoint { name: format!("w{i}"), position: Point::new(x, y, 0.0), region })
                    .collect(),
                edges: edges.to_vec(),
                visible: Vec::new(),
            },
            walls: Vec::new(),
        }
    }

    fn assert_walls(actual: &[Wall], expected: &[([f64; 2], [f64; 2])]) {
        assert_eq!(actual.len(), expected.len(), "{actual:?}");
        for (wall, (from, to)) in actual.iter().zip(expected) {
            for (got, want) in wall.from.iter().zip(from).chain(wall.to.iter().zip(to)) {
                assert!((got - want).abs() < 1e-12, "{wall:?} should run {from:?} -> {to:?}");
            }
        }
    }

    /// The eight polygon edges, intact.
    const INTACT: [([f64; 2], [f64; 2]); 8] = [
        ([0.0, 0.0], [1.0, 0.0]),
        ([1.0, 0.0], [1.0, 1.0]),
        ([1.0, 1.0], [0.0, 1.0]),
        ([0.0, 1.0], [0.0, 0.0]),
        ([1.0, 0.0], [2.0, 0.0]),
        ([2.0, 0.0], [2.0, 1.0]),
        ([2.0, 1.0], [1.0, 1.0]),
        ([1.0, 1.0], [1.0, 0.0]),
    ];

    #[test]
    fn a_crossing_cuts_one_door_in_the_shared_edge() {
        // (0.5, 0.5) -> (1.5, 0.5) crosses x = 1 at y = 0.5: a 0.4 m door from y = 0.3 to 0.7.
        let scene = two_rooms(&[(0, 0.5, 0.5), (1, 1.5, 0.5)], &[[0, 1]]);
        let walls = walls_from_floors(&scene, 0.4);
        assert_walls(
            &walls,
            &[
                INTACT[0],
                ([1.0, 0.0], [1.0, 0.3]),
                ([1.0, 0.7], [1.0, 1.0]),
                INTACT[2],
                INTACT[3],
                INTACT[4],
                INTACT[5],
                INTACT[6],
                ([1.0, 1.0], [1.0, 0.7]),
                ([1.0, 0.3], [1.0, 0.0]),
            ],
        );
        // the door is exactly door_width wide in both rooms' copies of the edge
        assert!((walls[2].from[1] - walls[1].to[1] - 0.4).abs() < 1e-12);
        assert!((walls[8].to[1] - walls[9].from[1] - 0.4).abs() < 1e-12);
        let map = crate::scene::WallMap::new(&walls);
        assert!(map.clear([0.5, 0.5], [1.5, 0.5]), "the navigation edge passes the door");
        assert!(!map.clear([0.5, 0.1], [1.5, 0.1]), "beside the door is wall");
    }

    #[test]
    fn an_edge_that_crosses_no_boundary_cuts_nothing() {
        let scene = two_rooms(&[(0, 0.2, 0.5), (0, 0.8, 0.5), (1, 1.3, 0.2), (1, 1.7, 0.9)], &[[0, 1], [2, 3]]);
        assert_walls(&walls_from_floors(&scene, 0.4), &INTACT);
        assert_walls(&walls_from_floors(&two_rooms(&[], &[]), 0.4), &INTACT);
    }

    #[test]
    fn close_crossings_on_one_edge_merge_into_one_door() {
        // crossings at y = 0.4 and y = 0.6, 0.2 m apart with 0.4 m doors: one gap from 0.2 to 0.8
        let scene = two_rooms(&[(0, 0.5, 0.4), (1, 1.5, 0.4), (0, 0.5, 0.6), (1, 1.5, 0.6)], &[[0, 1], [2, 3]]);
        let walls = walls_from_floors(&scene, 0.4);
        assert_walls(
            &walls,
            &[
                INTACT[0],
                ([1.0, 0.0], [1.0, 0.2]),
                ([1.0, 0.8], [1.0, 1.0]),
                INTACT[2],
                INTACT[3],
                INTACT[4],
                INTACT[5],
                INTACT[6],
                ([1.0, 1.0], [1.0, 0.8]),
                ([1.0, 0.2], [1.0, 0.0]),
            ],
        );
    }

    #[test]
    fn slivers_beside_a_door_are_dropped() {
        // crossing at y = 0.795 with a 0.4 m door, from 0.595 to 0.995: in room 0 the 5 mm piece
        // above the door is dropped; in room 1 (edge running down) the 5 mm piece below (1, 1).
        let scene = two_rooms(&[(0, 0.5, 0.795), (1, 1.5, 0.795)], &[[0, 1]]);
        let walls = walls_from_floors(&scene, 0.4);
        let mut expected = INTACT.to_vec();
        expected[1] = ([1.0, 0.0], [1.0, 0.595]);
        expected[7] = ([1.0, 0.595], [1.0, 0.0]);
        assert_walls(&walls, &expected);
    }

    #[test]
    fn regions_without_a_polygon_use_their_bbox_and_output_is_repeatable() {
        let mut scene = two_rooms(&[(0, 0.5, 0.5), (1, 1.5, 0.5)], &[[0, 1]]);
        scene.regions[1].floor_polygon = None;
        let walls = walls_from_floors(&scene, 0.4);
        // the bbox rectangle runs the same way as room 1's polygon, so the walls are the same
        let mut with_polygon = two_rooms(&[(0, 0.5, 0.5), (1, 1.5, 0.5)], &[[0, 1]]);
        with_polygon.walls = walls_from_floors(&with_polygon, 0.4);
        assert_eq!(walls, with_polygon.walls);
        assert_eq!(walls, walls_from_floors(&scene, 0.4));
    }
}
